//! Text labels placed beside points so that no two of them overlap.

use std::ops::Range;

/// A label's box in pixels: top-left corner and size.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LabelBox {
    /// Left column.
    pub x: i32,
    /// Top row.
    pub y: i32,
    /// Width.
    pub w: u32,
    /// Height.
    pub h: u32,
}

impl LabelBox {
    fn right(&self) -> i64 {
        i64::from(self.x) + i64::from(self.w)
    }

    fn bottom(&self) -> i64 {
        i64::from(self.y) + i64::from(self.h)
    }

    /// Whether the two boxes share a pixel, or come within `gap` pixels of each other.
    pub fn overlaps(&self, other: &LabelBox, gap: i32) -> bool {
        let gap = i64::from(gap);
        i64::from(self.x) < other.right() + gap
            && i64::from(other.x) < self.right() + gap
            && i64::from(self.y) < other.bottom() + gap
            && i64::from(other.y) < self.bottom() + gap
    }

    fn inside(&self, x: &Range<i32>, y: &Range<i32>) -> bool {
        i64::from(self.x) >= i64::from(x.start)
            && self.right() <= i64::from(x.end)
            && i64::from(self.y) >= i64::from(y.start)
            && self.bottom() <= i64::from(y.end)
    }
}

/// Places labels of `sizes` (width, height) beside their `anchors`, in order: each at the
/// first free place of these, relative to its anchor: `offset` (the preferred top-left
/// corner, e.g. up and to the right), the same mirrored to the left, below, below and to
/// the left, then those moved one, two, … (up to four) label heights further out. A
/// place is free if it lies inside the pixel ranges `x` × `y` and keeps 3 px from every
/// label placed before. A label with no free place is left out (`None`).
pub fn place_labels(
    anchors: &[(i32, i32)],
    sizes: &[(u32, u32)],
    offset: (i32, i32),
    x: Range<i32>,
    y: Range<i32>,
) -> Vec<Option<LabelBox>> {
    const GAP: i32 = 3;
    let mut placed: Vec<LabelBox> = Vec::new();
    anchors
        .iter()
        .zip(sizes)
        .map(|(&(ax, ay), &(w, h))| {
            let (wi, hi) = (
                i32::try_from(w).unwrap_or(i32::MAX),
                i32::try_from(h).unwrap_or(i32::MAX),
            );
            let (dx, dy) = offset;
            // Top-left corners: right or left of the anchor, above or below it.
            let right = ax.saturating_add(dx);
            let left = ax.saturating_sub(dx).saturating_sub(wi);
            let above = ay.saturating_add(dy);
            let below = ay.saturating_sub(dy).saturating_sub(hi);
            let step = hi.saturating_add(GAP);
            let candidates = (0..5).flat_map(|k: i32| {
                let out = step.saturating_mul(k);
                [
                    (right, above.saturating_sub(out)),
                    (left, above.saturating_sub(out)),
                    (right, below.saturating_add(out)),
                    (left, below.saturating_add(out)),
                ]
            });
            let mut chosen = None;
            for (cx, cy) in candidates {
                let b = LabelBox { x: cx, y: cy, w, h };
                if b.inside(&x, &y) && placed.iter().all(|p| !p.overlaps(&b, GAP)) {
                    chosen = Some(b);
                    break;
                }
            }
            if let Some(b) = chosen {
                placed.push(b);
            }
            chosen
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_at_one_point_do_not_overlap() {
        // Three snapshots of a leader that is back where it was (a circle's period).
        let anchors = [(500, 500), (500, 500), (501, 499), (200, 200)];
        let sizes = [(80, 18), (90, 18), (90, 18), (80, 18)];
        let boxes = place_labels(&anchors, &sizes, (18, -40), 0..1000, 0..1000);
        let placed: Vec<LabelBox> = boxes.iter().flatten().copied().collect();
        assert_eq!(placed.len(), 4, "{boxes:?}");
        for (i, a) in placed.iter().enumerate() {
            for b in &placed[i + 1..] {
                assert!(!a.overlaps(b, 0), "{a:?} and {b:?}");
            }
        }
        // The first keeps the preferred place; a lone label too.
        assert_eq!(
            boxes[0],
            Some(LabelBox {
                x: 518,
                y: 460,
                w: 80,
                h: 18
            })
        );
        assert_eq!(
            boxes[3],
            Some(LabelBox {
                x: 218,
                y: 160,
                w: 80,
                h: 18
            })
        );
    }

    #[test]
    fn labels_stay_inside_or_are_left_out() {
        let anchors = [(990, 10); 30];
        let sizes = [(80, 18); 30];
        let boxes = place_labels(&anchors, &sizes, (18, -40), 0..1000, 0..1000);
        let placed: Vec<LabelBox> = boxes.iter().flatten().copied().collect();
        assert!(!placed.is_empty() && placed.len() < 30);
        for b in &placed {
            assert!(b.inside(&(0..1000), &(0..1000)), "{b:?}");
        }
        for (i, a) in placed.iter().enumerate() {
            for b in &placed[i + 1..] {
                assert!(!a.overlaps(b, 0), "{a:?} and {b:?}");
            }
        }
    }
}
