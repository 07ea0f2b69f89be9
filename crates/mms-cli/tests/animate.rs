//! `mms-cli simulate --animate`: the file decodes with the asked-for frames and size; an MP4
//! goes through ffmpeg (a stand-in script here) whole or not at all; bad
//! requests (an unknown extension, an .mp4 without ffmpeg, a path that cannot be written,
//! options out of range) exit 2 before the run and write nothing.

use assert_cmd::Command;
use std::path::{Path, PathBuf};

fn paper() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper.json")
}

fn simulate(extra: &[&str]) -> Command {
    let mut cmd = Command::cargo_bin("mms-cli").unwrap();
    cmd.arg("simulate")
        .arg(paper())
        .args(["--set", "simulation.duration=4"])
        .args(extra);
    cmd
}

/// Frame count and size of a GIF.
fn gif_frames(path: &Path) -> (usize, (u16, u16)) {
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::Indexed);
    let mut decoder = options
        .read_info(std::fs::File::open(path).unwrap())
        .unwrap();
    let size = (decoder.width(), decoder.height());
    let mut frames = 0;
    while decoder.read_next_frame().unwrap().is_some() {
        frames += 1;
    }
    (frames, size)
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn a_gif_with_the_asked_for_frames_and_size() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.gif");
    let out = simulate(&["--fps", "8", "--duration", "2.5", "--size", "640x360"])
        .arg("--animate")
        .arg(&path)
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let out = String::from_utf8(out).unwrap();
    assert!(
        out.contains("run.gif: 20 frames of 640x360 at 8 fps (2.5 s, 1.6x the run's speed)"),
        "{out}"
    );
    assert_eq!(gif_frames(&path), (20, (640, 360)));
    assert_eq!(files_in(dir.path()), ["run.gif"]);

    // By default: 960 × 480, 20 fps, the 4 s run as a 4 s animation.
    let path = dir.path().join("default.GIF");
    simulate(&[]).arg("--animate").arg(&path).assert().success();
    assert_eq!(gif_frames(&path), (80, (960, 480)));
}

/// Runs a request that must be refused; returns stderr.
fn refused(cmd: &mut Command) -> String {
    let assert = cmd.assert().code(2);
    String::from_utf8(assert.get_output().stderr.clone()).unwrap()
}

#[test]
fn bad_requests_exit_2_before_the_run_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let at = |name: &str| d.join(name).to_string_lossy().into_owned();

    let text = refused(&mut simulate(&["--animate", &at("run.avi")]));
    assert!(
        text.contains("run.avi: expected a .gif or .mp4 file name"),
        "{text}"
    );
    assert_eq!(text.trim().lines().count(), 1, "one message: {text}");
    let text = refused(&mut simulate(&["--animate", &at("run")]));
    assert!(text.contains("expected a .gif or .mp4"), "{text}");

    // An .mp4 with no ffmpeg on PATH (an empty PATH: the binary is started by its path).
    let text = refused(simulate(&["--animate", &at("run.mp4")]).env("PATH", d));
    assert!(
        text.contains("run.mp4: writing .mp4 needs ffmpeg, which is not on PATH"),
        "{text}"
    );

    // Paths that cannot be written: no such directory, under a file, a directory itself.
    let text = refused(&mut simulate(&["--animate", &at("no/such/run.gif")]));
    assert!(text.contains("does not exist"), "{text}");
    std::fs::write(d.join("file"), "x").unwrap();
    let text = refused(&mut simulate(&["--animate", &at("file/run.gif")]));
    assert!(text.contains("does not exist"), "{text}");
    std::fs::create_dir(d.join("figs.gif")).unwrap();
    let text = refused(&mut simulate(&["--animate", &at("figs.gif")]));
    assert!(text.contains("is a directory"), "{text}");

    // Options out of range or without --animate (clap names the flag).
    for (flags, says) in [
        (&["--fps", "0"][..], "--fps"),
        (&["--fps", "51"][..], "--fps"),
        (&["--duration", "0"][..], "--duration"),
        (&["--duration", "x"][..], "--duration"),
        (&["--size", "960"][..], "--size"),
        (&["--size", "100x100"][..], "--size"),
        (&["--plane", "0,5"][..], "--plane 0,5"),
    ] {
        let text = refused(simulate(flags).args(["--animate", &at("ok.gif")]));
        assert!(text.contains(says), "{flags:?}: {text}");
    }
    let text = refused(&mut simulate(&["--fps", "10"]));
    assert!(text.contains("--animate"), "{text}");

    assert_eq!(files_in(d), ["figs.gif", "file"]);
}

#[cfg(target_os = "linux")]
#[test]
fn a_directory_without_write_permission_is_refused() {
    // /proc holds no new files, whoever runs the test (root ignores permission bits).
    let text = refused(&mut simulate(&["--animate", "/proc/mms-run.gif"]));
    assert!(
        text.contains("/proc/mms-run.gif: cannot write in /proc"),
        "{text}"
    );
}

/// A stand-in for ffmpeg on PATH: a shell script that copies its input (the raw frames) to
/// its last argument, or fails with a message.
#[cfg(unix)]
fn fake_ffmpeg(dir: &Path, body: &str) -> PathBuf {
    use std::os::unix::fs::PermissionsExt;
    let bin = dir.join("bin");
    std::fs::create_dir_all(&bin).unwrap();
    let path = bin.join("ffmpeg");
    std::fs::write(&path, format!("#!/bin/sh\n{body}\n")).unwrap();
    std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).unwrap();
    bin
}

#[cfg(unix)]
#[test]
fn an_mp4_is_piped_to_ffmpeg_and_renamed_or_nothing_is_left() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    let path = out.join("run.mp4");
    // Raw RGB in: 10 frames of 320 × 240 × 3 bytes, all of them.
    let bin = fake_ffmpeg(
        dir.path(),
        r#"for last; do :; done; exec /bin/cat > "$last""#,
    );
    simulate(&["--fps", "5", "--duration", "2", "--size", "320x240"])
        .arg("--animate")
        .arg(&path)
        .env("PATH", &bin)
        .assert()
        .success();
    assert_eq!(std::fs::metadata(&path).unwrap().len(), 10 * 320 * 240 * 3);
    assert_eq!(files_in(&out), ["run.mp4"]);

    // ffmpeg failing: its message, exit 1 (the request was fine), the old file untouched and
    // no temporary file left.
    let bin = fake_ffmpeg(
        dir.path(),
        "/bin/cat > /dev/null; echo 'no encoder' >&2; exit 3",
    );
    let assert = simulate(&["--fps", "5", "--duration", "2", "--size", "320x240"])
        .arg("--animate")
        .arg(&path)
        .env("PATH", &bin)
        .assert()
        .code(1);
    let text = String::from_utf8(assert.get_output().stderr.clone()).unwrap();
    assert!(
        text.contains("ffmpeg failed") && text.contains("no encoder"),
        "{text}"
    );
    assert_eq!(std::fs::metadata(&path).unwrap().len(), 10 * 320 * 240 * 3);
    assert_eq!(files_in(&out), ["run.mp4"]);

    // An odd size cannot be an MP4.
    let text = refused(
        simulate(&["--size", "321x240"])
            .arg("--animate")
            .arg(&path)
            .env("PATH", &bin),
    );
    assert!(text.contains("must be even"), "{text}");
}
