//! The animation written, decoded back and looked at: frame count and size, the arms' pixels
//! where the forward kinematics puts the links, the switch flash, and nothing half-written
//! on bad input.

use mms_draw::{Animation, AnimationError, AnimationOptions, Format, animate, check_output, color};
use mms_experiment::{Experiment, Trajectory};
use std::path::Path;

/// The paper's scenario for 20 s (one formation switch, at 15 s), recorded every 10 periods.
fn paper_run() -> (Experiment, Trajectory) {
    let scenario = mms_scenario::Scenario::from_json_with_overrides(
        mms_scenario::PAPER_JSON,
        &["simulation.duration=20".to_owned()],
    )
    .unwrap();
    let experiment = Experiment::new(scenario).unwrap();
    let initial = experiment.scenario().initial_state(1, 0);
    let run = experiment.simulate(&initial, 1, 0, 10);
    (experiment, run.trajectory)
}

/// The frames of a GIF, each composed onto the previous one, as RGB.
fn decode(path: &Path) -> (u32, u32, Vec<Vec<u8>>) {
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options
        .read_info(std::fs::File::open(path).unwrap())
        .unwrap();
    let (w, h) = (usize::from(decoder.width()), usize::from(decoder.height()));
    let mut canvas = vec![255u8; w * h * 3];
    let mut frames = Vec::new();
    while let Some(frame) = decoder.read_next_frame().unwrap() {
        let (left, top) = (usize::from(frame.left), usize::from(frame.top));
        let fw = usize::from(frame.width);
        for (k, px) in frame.buffer.chunks_exact(4).enumerate() {
            if px[3] == 0 {
                continue;
            }
            let (x, y) = (left + k % fw, top + k / fw);
            canvas[(y * w + x) * 3..(y * w + x) * 3 + 3].copy_from_slice(&px[..3]);
        }
        frames.push(canvas.clone());
    }
    (w as u32, h as u32, frames)
}

fn pixel(frame: &[u8], w: u32, (x, y): (i32, i32)) -> [u8; 3] {
    let k = (y as usize * w as usize + x as usize) * 3;
    [frame[k], frame[k + 1], frame[k + 2]]
}

/// Whether a pixel within 2 px of (x, y) has the colour `c`.
fn near(frame: &[u8], (w, h): (u32, u32), (x, y): (i32, i32), c: [u8; 3]) -> bool {
    (-2..=2).any(|dy| {
        (-2..=2).any(|dx| {
            let (px, py) = (x + dx, y + dy);
            px >= 0
                && py >= 0
                && (px as u32) < w
                && (py as u32) < h
                && pixel(frame, w, (px, py)) == c
        })
    })
}

fn save_png(path: &Path, (w, h): (u32, u32), rgb: &[u8]) {
    let file = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let mut encoder = png::Encoder::new(file, w, h);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder
        .write_header()
        .unwrap()
        .write_image_data(rgb)
        .unwrap();
}

#[test]
fn a_gif_of_the_paper_decodes_with_its_frames_and_shows_the_arms() {
    let (experiment, traj) = paper_run();
    let options = AnimationOptions {
        fps: 10,
        duration: Some(4.0),
        ..AnimationOptions::default()
    };
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("paper.gif");
    let summary = animate(&path, &experiment, &traj, &options).unwrap();
    assert_eq!(summary.frames, 40);
    assert_eq!(summary.size, (960, 480));
    assert_eq!(summary.bytes, std::fs::metadata(&path).unwrap().len());
    assert!(summary.bytes < 2_000_000, "{} bytes", summary.bytes);
    assert!((summary.speed - 5.0).abs() < 1e-9, "{}", summary.speed);

    let (w, h, frames) = decode(&path);
    assert_eq!((w, h), (960, 480));
    assert_eq!(frames.len(), 40);

    // Every link of every agent is drawn in the agent's colour: the midpoint of each
    // segment between the pixels of consecutive joints (and the tip) has it within 2 px.
    let animation = Animation::new(&experiment, &traj, &options).unwrap();
    for f in [0, 13, 39] {
        for i in 0..6 {
            let c = color(i);
            let arm = animation.arm_pixels(f, i);
            for pair in arm.windows(2) {
                let mid = ((pair[0].0 + pair[1].0) / 2, (pair[0].1 + pair[1].1) / 2);
                assert!(
                    near(&frames[f], (w, h), mid, [c.0, c.1, c.2]),
                    "frame {f}, agent {i}: no link colour near {mid:?} ({arm:?})"
                );
            }
        }
    }
    // Frame 0 at t = 0, the last at the end of the run; the formation switch at t = 15 s
    // flashes (a red frame border) in the frames just after it and only there.
    assert_eq!(animation.time(0), 0.0);
    assert!((animation.time(39) - 20.0).abs() < 1e-9);
    let red = [230, 0, 0];
    let flashing: Vec<usize> = (0..40)
        .filter(|&f| pixel(&frames[f], w, (1, 240)) == red)
        .collect();
    let expected: Vec<usize> = (0..40).filter(|&f| animation.flashes(f)).collect();
    assert_eq!(flashing, expected);
    assert_eq!(expected.len(), 5, "{expected:?}");
    let first = expected[0];
    assert!(animation.time(first) >= 15.0 && animation.time(first - 1) < 15.0);

    // For a person to look at: MMS_FRAME_PNG=dir writes frames 0 and the first flash.
    if let Some(out) = std::env::var_os("MMS_FRAME_PNG") {
        let out = Path::new(&out);
        save_png(&out.join("frame-0.png"), (w, h), &frames[0]);
        save_png(&out.join("frame-switch.png"), (w, h), &frames[first]);
        save_png(&out.join("frame-last.png"), (w, h), &frames[39]);
    }
}

#[test]
fn bad_requests_are_refused_before_any_work_and_leave_nothing() {
    let (experiment, traj) = paper_run();
    let dir = tempfile::tempdir().unwrap();
    let options = AnimationOptions::default();
    let refused = |path: &Path, options: &AnimationOptions| -> AnimationError {
        let e = animate(path, &experiment, &traj, options).unwrap_err();
        assert!(e.is_bad_input(), "{e}");
        e
    };
    let e = refused(&dir.path().join("a.avi"), &options);
    assert!(e.to_string().contains("expected a .gif or .mp4"), "{e}");
    let e = refused(&dir.path().join("no/such/a.gif"), &options);
    assert!(e.to_string().contains("does not exist"), "{e}");
    let e = refused(dir.path(), &options);
    assert!(e.to_string().contains("expected a .gif"), "{e}");
    let e = refused(
        &dir.path().join("a.gif"),
        &AnimationOptions {
            fps: 0,
            ..AnimationOptions::default()
        },
    );
    assert!(e.to_string().contains("fps 0"), "{e}");
    let e = refused(
        &dir.path().join("a.gif"),
        &AnimationOptions {
            plane: Some((0, 2)),
            ..AnimationOptions::default()
        },
    );
    assert!(e.to_string().contains("plane 0,2"), "{e}");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    assert_eq!(
        check_output(&dir.path().join("x.GIF"), &options, 2).unwrap(),
        Format::Gif
    );
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

/// The distance from (x, y) to the polyline `path`.
fn distance_to(path: &[(i32, i32)], (x, y): (i32, i32)) -> f64 {
    let p = (f64::from(x), f64::from(y));
    path.windows(2)
        .map(|w| {
            let a = (f64::from(w[0].0), f64::from(w[0].1));
            let b = (f64::from(w[1].0), f64::from(w[1].1));
            let (dx, dy) = (b.0 - a.0, b.1 - a.1);
            let len2 = dx * dx + dy * dy;
            let t = if len2 > 0.0 {
                (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            ((p.0 - a.0 - t * dx).powi(2) + (p.1 - a.1 - t * dy).powi(2)).sqrt()
        })
        .fold(f64::INFINITY, f64::min)
}

/// The UR5 team at 10 fps (issue 23: frames 96-99 showed a long thin spike from agent 5's
/// sharply folded wrist, a miter join without a limit): every pixel in an agent's colour in
/// the arms' panel lies within the links' half width (or the tip's disc) of its links.
#[test]
fn sharply_folded_links_paint_nothing_far_from_them() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/ur5-team.json");
    let scenario = mms_scenario::Scenario::from_path_with_overrides(&path, &[]).unwrap();
    let experiment = Experiment::new(scenario).unwrap();
    let seed = experiment.scenario().sweep.seed;
    let initial = experiment.scenario().initial_state(seed, 0);
    // As `mms-cli simulate --animate ur5.gif --fps 10` records it: 100 frames of 2000 periods.
    let run = experiment.simulate(&initial, seed, 0, 20);
    let options = AnimationOptions {
        fps: 10,
        ..AnimationOptions::default()
    };
    let animation = Animation::new(&experiment, &run.trajectory, &options).unwrap();
    assert_eq!(animation.frames(), 100);
    let (w, h) = animation.size();
    let mut rgb = vec![0u8; w as usize * h as usize * 3];
    let panel = (f64::from(w) * 0.6) as i32;
    for f in 80..animation.frames() {
        animation.render(f, &mut rgb).unwrap();
        for i in 0..6 {
            let c = color(i);
            let mut links = vec![animation.base_pixel(i)];
            links.extend_from_slice(animation.arm_pixels(f, i));
            for y in 34..h as i32 {
                for x in 0..panel {
                    if pixel(&rgb, w, (x, y)) == [c.0, c.1, c.2] {
                        let d = distance_to(&links, (x, y));
                        // Links 4 px wide, the tip a disc of radius 4.
                        assert!(
                            d <= 5.0,
                            "frame {f}, agent {i}: ({x}, {y}) is {d:.1} px off"
                        );
                    }
                }
            }
        }
    }
}

/// master-slave.json over `duration` seconds, run 0 of seed 1 recorded every 10 periods.
fn master_run(duration: f64) -> (Experiment, mms_experiment::RecordedRun) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/master-slave.json");
    let overrides = [format!("simulation.duration={duration}")];
    let scenario = mms_scenario::Scenario::from_path_with_overrides(&path, &overrides).unwrap();
    let experiment = Experiment::new(scenario).unwrap();
    let initial = experiment.scenario().initial_state(1, 0);
    let run = experiment.simulate(&initial, 1, 0, 10);
    (experiment, run)
}

#[test]
fn a_master_arm_is_drawn_in_black_after_the_agents_at_its_own_path() {
    let (experiment, run) = master_run(2.0);
    let animation =
        Animation::new(&experiment, &run.trajectory, &AnimationOptions::default()).unwrap();
    assert_eq!(animation.cells(), 7, "six agents and the master");
    let (w, h) = animation.size();
    let mut rgb = vec![0u8; w as usize * h as usize * 3];
    let last = animation.frames() - 1;
    animation.render(last, &mut rgb).unwrap();
    // The master's tip is where q0 puts it: a black disc at its last pixel.
    let tip = *animation.arm_pixels(last, 6).last().unwrap();
    assert!(
        near(&rgb, (w, h), tip, [0, 0, 0]),
        "no master tip at {tip:?}"
    );
    // Its cell differs from every agent's.
    assert!((0..6).all(|i| animation.base_pixel(i) != animation.base_pixel(6)));
    // And it moves: the master turns on the circle.
    assert_ne!(animation.arm_pixels(0, 6), animation.arm_pixels(last, 6));
}

#[test]
fn the_master_is_drawn_where_the_recorded_run_put_it() {
    // A run whose master was pushed (an operator's torque) differs from the drive's path:
    // the animation draws the recorded q0, not the scenario's master.
    let (experiment, run) = master_run(1.0);
    let mut pushed = run.trajectory.clone();
    for q in pushed.master.as_mut().unwrap().q.iter_mut() {
        *q += 0.7;
    }
    let options = AnimationOptions::default();
    let drawn = Animation::new(&experiment, &run.trajectory, &options).unwrap();
    let moved = Animation::new(&experiment, &pushed, &options).unwrap();
    let last = drawn.frames() - 1;
    assert_ne!(drawn.arm_pixels(last, 6), moved.arm_pixels(last, 6));
}
