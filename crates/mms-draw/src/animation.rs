//! The animation of a recorded run: frames at evenly spaced instants of the run (the
//! nearest recorded sample each), drawn with plotters into an RGB buffer and written as a GIF
//! or an MP4 ([`crate::encode`]).

use crate::encode::{Sink, find_ffmpeg, parent_dir, temporary_beside};
use crate::series::series;
use crate::stroke::RoundJoins;
use crate::style::{FAMILY, color, extremes, padded, register_font};
use crate::ticks::tick_format;
use mms_experiment::{Experiment, Trajectory};
use mms_scenario::AnyArm;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;
use std::path::{Path, PathBuf};

/// The file formats an animation can be written in, by the file name's extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// `.gif`, written by mms itself.
    Gif,
    /// `.mp4`, encoded by `ffmpeg` (which must be on `PATH`).
    Mp4,
}

impl Format {
    /// The format of `path` by its extension (case-insensitive).
    pub fn of(path: &Path) -> Result<Format, AnimationError> {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("gif") => Ok(Format::Gif),
            Some("mp4") => Ok(Format::Mp4),
            _ => Err(AnimationError::Extension {
                path: path.to_path_buf(),
            }),
        }
    }
}

/// Why an animation cannot be made or written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum AnimationError {
    /// A file name that is neither `.gif` nor `.mp4`.
    #[error("{}: expected a .gif or .mp4 file name", path.display())]
    Extension {
        /// The file asked for.
        path: PathBuf,
    },
    /// An `.mp4` asked for, but there is no `ffmpeg` on `PATH`.
    #[error(
        "{}: writing .mp4 needs ffmpeg, which is not on PATH (install it, or write a .gif)",
        path.display()
    )]
    NoFfmpeg {
        /// The file asked for.
        path: PathBuf,
    },
    /// The file's directory does not exist.
    #[error("{}: directory {} does not exist", path.display(), dir.display())]
    NoDirectory {
        /// The file asked for.
        path: PathBuf,
        /// Its directory.
        dir: PathBuf,
    },
    /// The file is a directory.
    #[error("{}: is a directory", path.display())]
    IsDirectory {
        /// The file asked for.
        path: PathBuf,
    },
    /// No file can be created in the file's directory.
    #[error("{}: cannot write in {}: {source}", path.display(), dir.display())]
    NotWritable {
        /// The file asked for.
        path: PathBuf,
        /// Its directory.
        dir: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// An option out of its range (the message names it and the range).
    #[error("{0}")]
    Option(String),
    /// The trajectory has no samples.
    #[error("the trajectory has no samples to animate")]
    Empty,
    /// Writing failed.
    #[error("writing {}: {source}", path.display())]
    Io {
        /// The file being written.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// Drawing a frame failed.
    #[error("drawing frame {frame}: {message}")]
    Draw {
        /// The frame (0-based).
        frame: usize,
        /// plotters' message.
        message: String,
    },
    /// ffmpeg could not start or failed.
    #[error("{message}")]
    Ffmpeg {
        /// What happened, with ffmpeg's own message.
        message: String,
    },
}

impl AnimationError {
    /// Whether the request itself was wrong (a file name, an option, a missing ffmpeg, a
    /// directory that cannot be written), rather than the writing failing on the way.
    pub fn is_bad_input(&self) -> bool {
        matches!(
            self,
            AnimationError::Extension { .. }
                | AnimationError::NoFfmpeg { .. }
                | AnimationError::NoDirectory { .. }
                | AnimationError::IsDirectory { .. }
                | AnimationError::NotWritable { .. }
                | AnimationError::Option(_)
                | AnimationError::Empty
        )
    }
}

/// How an animation looks and how long it lasts.
#[derive(Clone, Debug, PartialEq)]
pub struct AnimationOptions {
    /// Frames per second, 1 to 50 (a GIF's frame delay is a whole number of centiseconds:
    /// 100 / fps, rounded).
    pub fps: u32,
    /// The animation's length in seconds (> 0, at most 600); `None`: the run's length
    /// clamped to [3, 10] s. The frames sample the run evenly from its first to its last
    /// recorded instant.
    pub duration: Option<f64>,
    /// Width × height in pixels, each 240 to 4096 (even for MP4).
    pub size: (u32, u32),
    /// The two joints (0-based, distinct, below m) of the joint-space panel; `None`: the
    /// first two, or q_1 against t for arms with one joint.
    pub plane: Option<(usize, usize)>,
}

impl Default for AnimationOptions {
    fn default() -> Self {
        AnimationOptions {
            fps: 20,
            duration: None,
            size: (960, 480),
            plane: None,
        }
    }
}

impl AnimationOptions {
    /// The number of frames for a run lasting `run_seconds`: the duration times the frame
    /// rate, at least 1.
    pub fn frames(&self, run_seconds: f64) -> usize {
        let duration = self.duration.unwrap_or_else(|| {
            if run_seconds.is_finite() {
                run_seconds.clamp(3.0, 10.0)
            } else {
                3.0
            }
        });
        let frames = (duration * f64::from(self.fps)).round();
        if frames.is_finite() && frames >= 1.0 {
            // Bounded by the checked options: 600 s × 50 fps.
            frames.min(30_000.0) as usize
        } else {
            1
        }
    }

    /// Checks the options against the arms' joint count m and the format.
    pub fn check(&self, joints: usize, format: Format) -> Result<(), AnimationError> {
        if !(1..=50).contains(&self.fps) {
            return Err(AnimationError::Option(format!(
                "fps {}: expected 1 to 50 frames per second",
                self.fps
            )));
        }
        if let Some(d) = self.duration
            && !(d > 0.0 && d <= 600.0)
        {
            return Err(AnimationError::Option(format!(
                "duration {d}: expected more than 0 and at most 600 seconds"
            )));
        }
        let (w, h) = self.size;
        if !(240..=4096).contains(&w) || !(240..=4096).contains(&h) {
            return Err(AnimationError::Option(format!(
                "size {w}x{h}: expected a width and a height of 240 to 4096 pixels"
            )));
        }
        if format == Format::Mp4 && (w % 2 == 1 || h % 2 == 1) {
            return Err(AnimationError::Option(format!(
                "size {w}x{h}: an MP4's width and height must be even"
            )));
        }
        if let Some((i, j)) = self.plane
            && (i == j || i >= joints || j >= joints)
        {
            return Err(AnimationError::Option(format!(
                "plane {i},{j}: expected two distinct joints below the arms' {joints}"
            )));
        }
        Ok(())
    }
}

/// Checks, before any work, that an animation can be written to `path` with `options`
/// for arms of `joints` joints: the extension, ffmpeg for an MP4, the options, a directory
/// that exists and takes a new file. Returns the format.
pub fn check_output(
    path: &Path,
    options: &AnimationOptions,
    joints: usize,
) -> Result<Format, AnimationError> {
    let format = Format::of(path)?;
    options.check(joints, format)?;
    if format == Format::Mp4 && find_ffmpeg().is_none() {
        return Err(AnimationError::NoFfmpeg {
            path: path.to_path_buf(),
        });
    }
    let dir = parent_dir(path);
    if !dir.is_dir() {
        return Err(AnimationError::NoDirectory {
            path: path.to_path_buf(),
            dir,
        });
    }
    if path.is_dir() {
        return Err(AnimationError::IsDirectory {
            path: path.to_path_buf(),
        });
    }
    // A file can be created there (and is removed again at once).
    temporary_beside(path, ".probe")
        .map(drop)
        .map_err(|source| AnimationError::NotWritable {
            path: path.to_path_buf(),
            dir,
            source,
        })?;
    Ok(format)
}

/// What was written.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AnimationSummary {
    /// The file's format.
    pub format: Format,
    /// Number of frames.
    pub frames: usize,
    /// Width × height in pixels.
    pub size: (u32, u32),
    /// Frames per second.
    pub fps: u32,
    /// The file's size in bytes.
    pub bytes: u64,
    /// Seconds of the run per second of the animation.
    pub speed: f64,
}

/// One frame's facts besides the drawn positions.
#[derive(Clone, Debug)]
struct FrameFacts {
    t: f64,
    /// The dwell interval (formation) and the graph piece in force, 0-based.
    interval: usize,
    graph: usize,
    /// A switch at or just before this frame: what to say.
    flash: Option<String>,
}

/// The panel of the joint-space view: q_i,I against q_i,J, or q_i,1 against t.
#[derive(Clone, Copy, Debug, PartialEq)]
enum JointView {
    Plane(usize, usize),
    Time,
}

/// A run prepared for drawing: every frame's arm positions in pixels and its joint-space
/// points. [`animate`] makes one and writes it; [`Animation::render`] draws one frame.
#[derive(Clone, Debug)]
pub struct Animation {
    title: String,
    size: (u32, u32),
    fps: u32,
    speed: f64,
    n: usize,
    /// A master arm leads the team: drawn in a cell after the agents', at q0 = x0.
    master: bool,
    /// Points per arm (m joints and the tip).
    points: usize,
    frames: Vec<FrameFacts>,
    /// Per frame, arm (the agents', then the master's) and point: the arm's pixels at q_i ...
    arms: Vec<(i32, i32)>,
    /// ... and at its target x0 + η_i.
    ghosts: Vec<(i32, i32)>,
    /// Per agent, the pixel of its base and of its label (at the bottom of its cell).
    bases: Vec<(i32, i32)>,
    label_at: Vec<(i32, i32)>,
    /// Per frame: n agents' joint-space points, then n targets, then the leader.
    joint_points: Vec<(f64, f64)>,
    x_range: (f64, f64),
    y_range: (f64, f64),
    intervals: usize,
    graphs: usize,
    /// The joint-space panel's axis labels.
    labels: (String, String),
}

/// Height of the header (title, time, switches), pixels.
const HEADER: i32 = 34;
/// Share of the width taken by the arms' panel.
const ARMS_SHARE: f64 = 0.6;
/// Frames of the trail behind each agent in the joint-space panel.
const TRAIL: usize = 40;

/// The arm's point projected to the drawing's (right, up) plane: a planar arm's own plane;
/// a spatial arm's x–z side view with y receding up and to the right (cabinet projection).
fn project(planar: bool, p: [f64; 3]) -> (f64, f64) {
    if planar {
        (p[0], p[1])
    } else {
        let depth = 0.5 * core::f64::consts::FRAC_1_SQRT_2;
        (p[0] + depth * p[1], p[2] + depth * p[1])
    }
}

/// The grid of cells for n arms in a panel of w × h: the column count that gives the
/// largest square in a cell.
fn grid(n: usize, w: f64, h: f64) -> (usize, usize) {
    (1..=n.max(1))
        .map(|cols| (cols, n.max(1).div_ceil(cols)))
        .max_by(|a, b| {
            let side = |(c, r): (usize, usize)| (w / c as f64).min(h / r as f64);
            side(*a).total_cmp(&side(*b))
        })
        .unwrap_or((1, 1))
}

impl Animation {
    /// Prepares the animation of `traj`, a recorded run of `experiment`'s scenario (its `t`
    /// and `q` are read, and a master arm's recorded `q0` where it has one), with `options`
    /// (checked here too).
    pub fn new(
        experiment: &Experiment,
        traj: &Trajectory,
        options: &AnimationOptions,
    ) -> Result<Animation, AnimationError> {
        let scenario = experiment.scenario();
        let (n, m) = (traj.agents, traj.joints);
        options.check(m, Format::Gif)?;
        if traj.is_empty() || traj.q.len() < traj.len() * n * m {
            return Err(AnimationError::Empty);
        }
        let mut arms: Vec<AnyArm> = (0..n)
            .map(|i| AnyArm::from_spec(scenario.agents.arm(i)))
            .collect::<Result<_, _>>()
            .map_err(AnimationError::Option)?;
        if let mms_scenario::LeaderSpec::Arm { arm, .. } = &scenario.leader {
            arms.push(AnyArm::from_spec(arm).map_err(AnimationError::Option)?);
        }
        let master = arms.len() > n;
        let cells = arms.len();
        let (t0, t1) = (traj.t[0], traj.t[traj.len() - 1]);
        let count = options.frames(t1 - t0);
        let times: Vec<f64> = (0..count)
            .map(|f| {
                if count == 1 {
                    t0
                } else {
                    t0 + (t1 - t0) * f as f64 / (count - 1) as f64
                }
            })
            .collect();
        let view = match options.plane {
            Some((i, j)) => JointView::Plane(i, j),
            None if m >= 2 => JointView::Plane(0, 1),
            None => JointView::Time,
        };

        // Positions in the arms' own frames, projected; the targets from the leader and the
        // formation at the frame's instant (a throwaway run of the scenario answers both).
        let reference = experiment.start_run(0, 0);
        let points = m + 1;
        let mut world = Vec::with_capacity(count * n * points);
        let mut ghost_world = Vec::with_capacity(count * n * points);
        let mut joint_points = Vec::with_capacity(count * (2 * n + 1));
        let mut eta = vec![0.0; n * m];
        let mut target = vec![0.0; m];
        for &t in &times {
            let s = traj.t.partition_point(|&x| x < t).min(traj.len() - 1);
            let s = if s > 0 && (t - traj.t[s - 1]) < (traj.t[s] - t) {
                s - 1
            } else {
                s
            };
            let q = traj.sample(&traj.q, s);
            reference.formation_at(t, &mut eta);
            // A master arm's recorded path (pushed by an operator, maybe), else the leader.
            let x0 = match &traj.master {
                Some(master) if master.q.len() >= (s + 1) * m => {
                    master.q[s * m..(s + 1) * m].to_vec()
                }
                _ => reference.leader_at(t).position,
            };
            let pick = |v: &[f64]| match view {
                JointView::Plane(i, j) => (v[i], v[j]),
                JointView::Time => (t, v[0]),
            };
            for (i, arm) in arms.iter().enumerate() {
                // The master stands at q0 = x0, its own target.
                let qi = if i < n {
                    &q[i * m..(i + 1) * m]
                } else {
                    &x0[..m]
                };
                for (k, x) in target.iter_mut().enumerate() {
                    *x = x0[k] + if i < n { eta[i * m + k] } else { 0.0 };
                }
                let planar = arm.is_planar();
                world.extend(
                    arm.forward_kinematics(qi)
                        .into_iter()
                        .map(|p| project(planar, p)),
                );
                ghost_world.extend(
                    arm.forward_kinematics(&target)
                        .into_iter()
                        .map(|p| project(planar, p)),
                );
                if i < n {
                    joint_points.push(pick(qi));
                }
            }
            for i in 0..n {
                for (k, x) in target.iter_mut().enumerate() {
                    *x = x0[k] + eta[i * m + k];
                }
                joint_points.push(pick(&target));
            }
            joint_points.push(pick(&x0[..m]));
        }

        // The arms' panel: a grid of cells, one arm at the centre of each, one scale for all
        // (the largest reach seen fills 45 % of a cell's side).
        let (w, h) = (f64::from(options.size.0), f64::from(options.size.1));
        let panel = (w * ARMS_SHARE, h - f64::from(HEADER));
        let (cols, rows) = grid(cells, panel.0, panel.1);
        let (cw, ch) = (panel.0 / cols as f64, panel.1 / rows as f64);
        // The box every arm and ghost stays in, relative to its base (which is in it), over
        // the whole run: centred in each cell above the label, one scale for all agents.
        let inside = world
            .iter()
            .chain(&ghost_world)
            .copied()
            .chain([(0.0, 0.0)]);
        let (u0, u1) = extremes(inside.clone().map(|p| p.0));
        let (v0, v1) = extremes(inside.map(|p| p.1));
        let label = 18.0;
        let scale = 0.9 * (cw / (u1 - u0).max(1e-9)).min((ch - label) / (v1 - v0).max(1e-9));
        let bases: Vec<(i32, i32)> = (0..cells)
            .map(|i| {
                let (c, r) = (i % cols, i / cols);
                let x = (c as f64 + 0.5) * cw - scale * 0.5 * (u0 + u1);
                let y = f64::from(HEADER)
                    + r as f64 * ch
                    + 0.5 * (ch - label)
                    + scale * 0.5 * (v0 + v1);
                (x.round() as i32, y.round() as i32)
            })
            .collect();
        let label_at = (0..cells)
            .map(|i| {
                let (c, r) = (i % cols, i / cols);
                let x = (c as f64 + 0.5) * cw - 22.0;
                let y = f64::from(HEADER) + (r + 1) as f64 * ch - label;
                (x as i32, y as i32)
            })
            .collect();
        let pixel = |k: usize, (u, v): (f64, f64)| -> (i32, i32) {
            let (bx, by) = bases[(k / points) % cells];
            let px = f64::from(bx) + scale * u;
            let py = f64::from(by) - scale * v;
            // Non-finite (a diverged run): parked on the base.
            if px.is_finite() && py.is_finite() {
                (px.round() as i32, py.round() as i32)
            } else {
                (bx, by)
            }
        };
        let arms_px = world
            .iter()
            .enumerate()
            .map(|(k, &p)| pixel(k, p))
            .collect();
        let ghosts = ghost_world
            .iter()
            .enumerate()
            .map(|(k, &p)| pixel(k, p))
            .collect();

        let (x0, x1) = extremes(joint_points.iter().map(|p| p.0));
        let (y0, y1) = extremes(joint_points.iter().map(|p| p.1));
        let (x_range, y_range) = (padded(x0, x1), padded(y0, y1));
        let labels = match view {
            JointView::Plane(i, j) => (format!("q_i,{}", i + 1), format!("q_i,{}", j + 1)),
            JointView::Time => ("t (s)".to_owned(), "q_i,1".to_owned()),
        };

        // Switch instants inside the run, and the frames that flash for them (half a second
        // of animation from the first frame at or after each).
        let dwell = scenario.dwell_intervals();
        let untils: Vec<f64> = scenario.graph.iter().filter_map(|g| g.until).collect();
        let mut switches: Vec<(f64, String)> = dwell
            .iter()
            .skip(1)
            .map(|iv| (iv.start, format!("formation switch at t = {} s", iv.start)))
            .chain(
                untils
                    .iter()
                    .map(|&u| (u, format!("graph switch at t = {u} s"))),
            )
            .filter(|(s, _)| *s > t0 && *s <= t1)
            .collect();
        switches.sort_by(|a, b| a.0.total_cmp(&b.0));
        let flash_frames = usize::try_from(options.fps.div_ceil(2)).unwrap_or(1).max(1);
        let frames = times
            .iter()
            .enumerate()
            .map(|(f, &t)| {
                // The switches in (t_(f − k), t_f]: the k frames from the first at or after each.
                let before = times[f.saturating_sub(flash_frames)];
                let said: Vec<&str> = switches
                    .iter()
                    .filter(|(s, _)| f > 0 && *s > before && *s <= t)
                    .map(|(_, label)| label.as_str())
                    .collect();
                FrameFacts {
                    t,
                    interval: dwell.iter().rposition(|iv| iv.start <= t).unwrap_or(0),
                    graph: untils.iter().filter(|&&u| u <= t).count(),
                    flash: (!said.is_empty()).then(|| said.join("; ")),
                }
            })
            .collect();
        let speed = if count > 1 {
            (t1 - t0) / (count as f64 / f64::from(options.fps))
        } else {
            0.0
        };
        Ok(Animation {
            title: scenario.name.clone(),
            size: options.size,
            fps: options.fps,
            speed,
            n,
            master,
            points,
            frames,
            arms: arms_px,
            ghosts,
            bases,
            label_at,
            joint_points,
            x_range,
            y_range,
            intervals: dwell.len().max(1),
            graphs: untils.len() + 1,
            labels,
        })
    }

    /// Arms drawn: the n agents, and the master after them where it leads.
    pub fn cells(&self) -> usize {
        self.n + usize::from(self.master)
    }

    /// Number of frames.
    pub fn frames(&self) -> usize {
        self.frames.len()
    }

    /// Width × height in pixels.
    pub fn size(&self) -> (u32, u32) {
        self.size
    }

    /// The run's instant shown in frame `f`.
    pub fn time(&self, f: usize) -> f64 {
        self.frames[f].t
    }

    /// Whether frame `f` marks a switch of the formation or the graph.
    pub fn flashes(&self, f: usize) -> bool {
        self.frames[f].flash.is_some()
    }

    /// The pixels of agent i's joints and tip in frame `f` (the arm is drawn through them
    /// in [`crate::color`]`(i)`).
    pub fn arm_pixels(&self, f: usize, i: usize) -> &[(i32, i32)] {
        let start = (f * self.cells() + i) * self.points;
        &self.arms[start..start + self.points]
    }

    /// The pixel of agent i's base (its links are drawn from there through
    /// [`Animation::arm_pixels`]).
    pub fn base_pixel(&self, i: usize) -> (i32, i32) {
        self.bases[i]
    }

    /// Draws frame `f` into `rgb` (width × height × 3 bytes, rows top to bottom).
    pub fn render(&self, f: usize, rgb: &mut [u8]) -> Result<(), AnimationError> {
        let fail = |e: &dyn std::fmt::Display| AnimationError::Draw {
            frame: f,
            message: e.to_string(),
        };
        register_font().map_err(|e| fail(&e))?;
        // Wide lines with round joins: plotters' own spike where a link folds back sharply.
        let root = RoundJoins(BitMapBackend::with_buffer(rgb, self.size)).into_drawing_area();
        self.draw(&root, f).map_err(|e| fail(&e))?;
        root.present().map_err(|e| fail(&e))?;
        Ok(())
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        f: usize,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        root.fill(&WHITE)?;
        let facts = &self.frames[f];
        let (w, h) = (self.size.0 as i32, self.size.1 as i32);
        let text = |size: i32| (FAMILY, size).into_font().color(&BLACK);
        root.draw(&Text::new(
            format!("{}    t = {:.2} s", self.title, facts.t),
            (10, 8),
            text(18),
        ))?;
        root.draw(&Text::new(
            format!(
                "formation {}/{}   graph {}/{}   ({:.1}× real time)",
                facts.interval + 1,
                self.intervals,
                facts.graph + 1,
                self.graphs,
                self.speed
            ),
            ((f64::from(w) * ARMS_SHARE) as i32 + 10, 10),
            text(14),
        ))?;

        // The arms: ghost at the target, base, links, joints, tip, label; the master (its
        // own target) in black, after the agents.
        let grey = RGBColor(170, 170, 170);
        for i in 0..self.cells() {
            let start = (f * self.cells() + i) * self.points;
            let (bx, by) = self.bases[i];
            let is_master = i == self.n;
            if !is_master {
                let ghost = &self.ghosts[start..start + self.points];
                let ghost: Vec<(i32, i32)> = std::iter::once((bx, by))
                    .chain(ghost.iter().copied())
                    .collect();
                root.draw(&PathElement::new(ghost, grey.stroke_width(1)))?;
            }
            let tint = if is_master { BLACK } else { color(i) };
            root.draw(&Rectangle::new(
                [(bx - 7, by), (bx + 7, by + 6)],
                RGBColor(85, 85, 85).filled(),
            ))?;
            let arm = self.arm_pixels(f, i);
            // From the base (a URDF arm's first joint may sit above it) through the joints.
            let links: Vec<(i32, i32)> = std::iter::once((bx, by))
                .chain(arm.iter().copied())
                .collect();
            root.draw(&PathElement::new(links, tint.stroke_width(4)))?;
            for &p in &arm[..arm.len() - 1] {
                root.draw(&Circle::new(p, 3, BLACK.filled()))?;
            }
            root.draw(&Circle::new(arm[arm.len() - 1], 4, tint.filled()))?;
            let label = if is_master {
                "master".to_owned()
            } else {
                format!("agent {i}")
            };
            root.draw(&Text::new(label, self.label_at[i], text(12)))?;
        }

        // The joint-space panel.
        let left = (f64::from(w) * ARMS_SHARE) as i32;
        let panel = root
            .clone()
            .shrink((left, HEADER), ((w - left).max(1), (h - HEADER).max(1)));
        let mut chart = ChartBuilder::on(&panel)
            .margin(8)
            .x_label_area_size(32)
            .y_label_area_size(44)
            .build_cartesian_2d(
                self.x_range.0..self.x_range.1,
                self.y_range.0..self.y_range.1,
            )?;
        chart
            .configure_mesh()
            .light_line_style(WHITE)
            .x_desc(self.labels.0.as_str())
            .y_desc(self.labels.1.as_str())
            .x_label_formatter(&tick_format(self.x_range.0, self.x_range.1))
            .y_label_formatter(&tick_format(self.y_range.0, self.y_range.1))
            .label_style((FAMILY, 12))
            .draw()?;
        let stride = 2 * self.n + 1;
        let at = |g: usize, k: usize| self.joint_points[g * stride + k];
        series(
            &mut chart,
            (0..self.frames()).map(|g| at(g, 2 * self.n)),
            RGBColor(204, 204, 204).stroke_width(1),
            None,
        )?;
        for i in 0..self.n {
            let from = f.saturating_sub(TRAIL);
            series(
                &mut chart,
                (from..=f).map(|g| at(g, i)),
                color(i).stroke_width(1),
                None,
            )?;
            chart.draw_series(std::iter::once(Circle::new(
                at(f, self.n + i),
                6,
                color(i).stroke_width(2),
            )))?;
            chart.draw_series(std::iter::once(Circle::new(at(f, i), 4, color(i).filled())))?;
        }
        chart.draw_series(std::iter::once(Cross::new(
            at(f, 2 * self.n),
            6,
            BLACK.stroke_width(2),
        )))?;

        if let Some(label) = &facts.flash {
            let red = RGBColor(230, 0, 0);
            for k in 0..4 {
                root.draw(&Rectangle::new([(k, k), (w - 1 - k, h - 1 - k)], red))?;
            }
            root.draw(&Text::new(
                label.clone(),
                (10, HEADER - 2),
                (FAMILY, 16).into_font().style(FontStyle::Bold).color(&red),
            ))?;
        }
        Ok(())
    }

    /// Writes every frame to `path` in `format`, whole or not at all.
    pub fn write(&self, path: &Path, format: Format) -> Result<AnimationSummary, AnimationError> {
        let (w, h) = self.size;
        let mut rgb = vec![255u8; w as usize * h as usize * 3];
        let mut sink = Sink::create(path, format, self.size, self.fps)?;
        for f in 0..self.frames() {
            self.render(f, &mut rgb)?;
            sink.push(&rgb, path)?;
        }
        let bytes = sink.finish(path)?;
        Ok(AnimationSummary {
            format,
            frames: self.frames(),
            size: self.size,
            fps: self.fps,
            bytes,
            speed: self.speed,
        })
    }
}

/// Animates `traj`, a recorded run of `experiment`'s scenario, into `path` (`.gif`, or
/// `.mp4` through ffmpeg), written whole or not at all (a temporary file beside it, renamed
/// at the end, removed on any error).
pub fn animate(
    path: &Path,
    experiment: &Experiment,
    traj: &Trajectory,
    options: &AnimationOptions,
) -> Result<AnimationSummary, AnimationError> {
    let format = check_output(path, options, traj.joints)?;
    Animation::new(experiment, traj, options)?.write(path, format)
}
