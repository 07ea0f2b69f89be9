//! Streaming settle times (docs/model.md#errors-and-settle-times) against a brute force over the stored sequence: for each
//! dwell interval, scan backwards for the last violation.

use mms_core::SettleDetector;
use proptest::prelude::*;

/// One recorded instant: dwell interval, its start, the time, the five errors.
type Sample = (usize, f64, f64, [f64; 5]);

/// Brute force over stored samples, per interval that occurs.
fn brute_force(samples: &[Sample], tol: &[f64; 5], intervals: usize) -> Vec<[Option<f64>; 5]> {
    let mut out = vec![[None; 5]; intervals];
    for (s, slot) in out.iter_mut().enumerate() {
        let inside: Vec<&Sample> = samples.iter().filter(|x| x.0 == s).collect();
        let Some(first) = inside.first() else {
            continue;
        };
        let start = first.1;
        for (m, settle) in slot.iter_mut().enumerate() {
            // A NaN is a violation.
            let last_violation = inside
                .iter()
                .rposition(|x| x.3[m].is_nan() || x.3[m] > tol[m]);
            *settle = match last_violation {
                None => Some(inside[0].2 - start),
                Some(v) if v + 1 < inside.len() => Some(inside[v + 1].2 - start),
                Some(_) => None,
            };
        }
    }
    out
}

fn streaming(samples: &[Sample], tol: &[f64; 5], intervals: usize) -> Vec<[Option<f64>; 5]> {
    let mut out = vec![[None; 5]; intervals];
    let mut det = SettleDetector::new(*tol);
    for &(s, start, t, e) in samples {
        det.observe(s, start, t, &e, &mut out);
    }
    det.finish(&mut out);
    out
}

/// A random recorded sequence: times k·h, interval boundaries at random steps (some
/// intervals skipped entirely), errors decaying with noise so that settling and re-violation
/// both happen, the odd NaN.
fn sequence() -> impl Strategy<Value = (Vec<Sample>, [f64; 5], usize)> {
    (
        1usize..400,
        proptest::collection::vec((1usize..60, 1usize..3), 1..8),
        proptest::collection::vec(
            prop_oneof![
                20 => 0.0f64..2.0,
                1 => Just(f64::NAN),
                1 => Just(0.5),
            ],
            5 * 400,
        ),
        proptest::array::uniform5(0.05f64..1.0),
        1e-3f64..0.5,
    )
        .prop_map(|(n, bounds, noise, tol, h)| {
            // Interval s covers the next `len` samples; `skip` 2 leaves an interval empty.
            let mut samples = Vec::with_capacity(n);
            let (mut s, mut left, mut b) = (0usize, bounds[0].0, 0usize);
            let mut start = 0.0;
            for k in 0..n {
                if left == 0 {
                    b = (b + 1) % bounds.len();
                    s += bounds[b].1;
                    left = bounds[b].0;
                    start = k as f64 * h - 0.5 * h;
                }
                left -= 1;
                let t = (k + 1) as f64 * h;
                let decay = 1.0 / (1.0 + (k % 50) as f64 * 0.2);
                let mut e = [0.0; 5];
                for (m, v) in e.iter_mut().enumerate() {
                    *v = noise[5 * k + m] * decay;
                }
                samples.push((s, start, t, e));
            }
            let intervals = samples.last().map_or(0, |x| x.0 + 1);
            (samples, tol, intervals)
        })
}

proptest! {
    #[test]
    fn streaming_settle_times_match_brute_force(seq in sequence()) {
        let (samples, tol, intervals) = seq;
        let expected = brute_force(&samples, &tol, intervals);
        let got = streaming(&samples, &tol, intervals);
        prop_assert_eq!(got, expected);
    }
}

#[test]
fn settle_time_examples() {
    let tol = [1.0; 5];
    let e = |v: f64| [v; 5];
    // Interval 0 from 0: violations until t = 0.2, then in band from 0.3.
    // Interval 1 from 1.0: in band throughout, settles at its first instant.
    // Interval 2 from 2.0: in band, then out at its last instant: not settled.
    let samples: Vec<Sample> = vec![
        (0, 0.0, 0.1, e(3.0)),
        (0, 0.0, 0.2, e(1.5)),
        (0, 0.0, 0.3, e(1.0)),
        (0, 0.0, 0.4, e(0.2)),
        (1, 1.0, 1.0, e(0.1)),
        (1, 1.0, 1.1, e(0.1)),
        (2, 2.0, 2.1, e(0.1)),
        (2, 2.0, 2.2, e(5.0)),
    ];
    let out = streaming(&samples, &tol, 3);
    assert_eq!(out[0], [Some(0.3); 5]);
    assert_eq!(out[1], [Some(0.0); 5]);
    assert_eq!(out[2], [None; 5]);
    assert_eq!(brute_force(&samples, &tol, 3), out);
}
