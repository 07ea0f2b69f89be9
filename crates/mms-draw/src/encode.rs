//! Frames out, whole or not at all: into a temporary file in the destination's directory,
//! renamed over the destination once the last frame is in, and removed on any error.
//!
//! - GIF (the `gif` crate): one global palette of the drawing's colours (white, greys, the
//!   agent colours and their blends with white, a 6 × 6 × 6 cube for the rest), each pixel
//!   mapped to its nearest entry through a 32 × 32 × 32 table; after the first frame, each
//!   frame is only the rectangle that changed, unchanged pixels in it transparent, so a run
//!   where little moves is small.
//! - MP4: raw RGB frames piped to `ffmpeg` (found on `PATH`), which encodes them.

use crate::animation::{AnimationError, Format};
use crate::style::COLORS;
use std::borrow::Cow;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::OnceLock;
use tempfile::NamedTempFile;

/// The palette index that marks an unchanged pixel of a GIF frame.
const TRANSPARENT: u8 = 255;

/// The directory a file will be created in (`.` for a bare file name).
pub(crate) fn parent_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// A temporary file in `path`'s directory, readable like an ordinary file once renamed.
pub(crate) fn temporary_beside(path: &Path, suffix: &str) -> std::io::Result<NamedTempFile> {
    let mut builder = tempfile::Builder::new();
    builder.prefix(".mms-").suffix(suffix);
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o644));
    }
    builder.tempfile_in(parent_dir(path))
}

/// `ffmpeg` on `PATH`, if there is one (an executable file).
pub(crate) fn find_ffmpeg() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|dir| dir.join("ffmpeg"))
        .find(|candidate| is_executable(candidate))
}

fn is_executable(path: &Path) -> bool {
    let Ok(meta) = std::fs::metadata(path) else {
        return false;
    };
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        meta.is_file() && meta.permissions().mode() & 0o111 != 0
    }
    #[cfg(not(unix))]
    {
        meta.is_file()
    }
}

/// The GIF palette (RGB triples) and the nearest-entry table of 5-bit-per-channel colours.
struct Palette {
    rgb: Vec<u8>,
    nearest: Vec<u8>,
}

fn palette() -> &'static Palette {
    static PALETTE: OnceLock<Palette> = OnceLock::new();
    PALETTE.get_or_init(|| {
        let mut colors: Vec<[u8; 3]> = (0..16u8).map(|k| [k * 17; 3]).collect();
        for c in COLORS {
            colors.push([c.0, c.1, c.2]);
            let half = |x: u8| u8::try_from((u16::from(x) + 255) / 2).unwrap_or(255);
            colors.push([half(c.0), half(c.1), half(c.2)]);
        }
        colors.push([230, 0, 0]);
        for r in 0..6u8 {
            for g in 0..6u8 {
                for b in 0..6u8 {
                    colors.push([r * 51, g * 51, b * 51]);
                }
            }
        }
        debug_assert!(colors.len() < usize::from(TRANSPARENT));
        let distance = |a: [u8; 3], b: [i32; 3]| -> i32 {
            (0..3).map(|k| (i32::from(a[k]) - b[k]).pow(2)).sum()
        };
        let nearest = (0..32 * 32 * 32)
            .map(|cell: i32| {
                let centre = [
                    (cell >> 10) * 8 + 4,
                    ((cell >> 5) & 31) * 8 + 4,
                    (cell & 31) * 8 + 4,
                ];
                let best = (0..colors.len())
                    .min_by_key(|&k| distance(colors[k], centre))
                    .unwrap_or(0);
                u8::try_from(best).unwrap_or(0)
            })
            .collect();
        let mut rgb: Vec<u8> = colors.concat();
        rgb.resize(256 * 3, 255);
        Palette { rgb, nearest }
    })
}

/// Where the frames go.
pub(crate) enum Sink {
    Gif(GifSink),
    Mp4(Mp4Sink),
}

pub(crate) struct GifSink {
    encoder: gif::Encoder<BufWriter<NamedTempFile>>,
    width: usize,
    height: usize,
    delay: u16,
    previous: Option<Vec<u8>>,
    current: Vec<u8>,
    out: Vec<u8>,
}

pub(crate) struct Mp4Sink {
    child: Option<Child>,
    stdin: Option<ChildStdin>,
    /// ffmpeg's output (taken when it is complete).
    tmp: Option<NamedTempFile>,
}

impl Drop for Mp4Sink {
    /// An unfinished encoding is stopped; its temporary file goes with `tmp`.
    fn drop(&mut self) {
        self.stdin.take();
        if let Some(mut child) = self.child.take() {
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}

fn io_error(path: &Path) -> impl Fn(std::io::Error) -> AnimationError + '_ {
    move |source| AnimationError::Io {
        path: path.to_path_buf(),
        source,
    }
}

impl Sink {
    /// A sink for `path` in `format`, frames of `size` at `fps`.
    pub(crate) fn create(
        path: &Path,
        format: Format,
        size: (u32, u32),
        fps: u32,
    ) -> Result<Sink, AnimationError> {
        let err = io_error(path);
        let (w, h) = size;
        match format {
            Format::Gif => {
                let tmp = temporary_beside(path, ".gif.tmp").map_err(&err)?;
                let width = u16::try_from(w).unwrap_or(u16::MAX);
                let height = u16::try_from(h).unwrap_or(u16::MAX);
                let gif_error = |e: gif::EncodingError| AnimationError::Io {
                    path: path.to_path_buf(),
                    source: std::io::Error::other(e),
                };
                let mut encoder =
                    gif::Encoder::new(BufWriter::new(tmp), width, height, &palette().rgb)
                        .map_err(gif_error)?;
                encoder
                    .set_repeat(gif::Repeat::Infinite)
                    .map_err(gif_error)?;
                let delay = u16::try_from((100 + fps / 2) / fps.max(1)).unwrap_or(5);
                Ok(Sink::Gif(GifSink {
                    encoder,
                    width: usize::from(width),
                    height: usize::from(height),
                    delay,
                    previous: None,
                    current: Vec::new(),
                    out: Vec::new(),
                }))
            }
            Format::Mp4 => {
                let ffmpeg = find_ffmpeg().ok_or_else(|| AnimationError::NoFfmpeg {
                    path: path.to_path_buf(),
                })?;
                let tmp = temporary_beside(path, ".mp4.tmp").map_err(&err)?;
                let mut child = Command::new(ffmpeg)
                    .args([
                        "-loglevel",
                        "error",
                        "-y",
                        "-f",
                        "rawvideo",
                        "-pix_fmt",
                        "rgb24",
                    ])
                    .args(["-s", &format!("{w}x{h}"), "-r", &fps.to_string(), "-i", "-"])
                    .args(["-pix_fmt", "yuv420p", "-f", "mp4"])
                    .arg(tmp.path())
                    .stdin(Stdio::piped())
                    .stdout(Stdio::null())
                    .stderr(Stdio::piped())
                    .spawn()
                    .map_err(|e| AnimationError::Ffmpeg {
                        message: format!("cannot start ffmpeg: {e}"),
                    })?;
                let stdin = child.stdin.take();
                Ok(Sink::Mp4(Mp4Sink {
                    child: Some(child),
                    stdin,
                    tmp: Some(tmp),
                }))
            }
        }
    }

    /// One frame, RGB rows top to bottom (width × height × 3 bytes).
    pub(crate) fn push(&mut self, rgb: &[u8], path: &Path) -> Result<(), AnimationError> {
        match self {
            Sink::Gif(gif) => gif.push(rgb).map_err(|source| AnimationError::Io {
                path: path.to_path_buf(),
                source,
            }),
            Sink::Mp4(mp4) => {
                let written = mp4
                    .stdin
                    .as_mut()
                    .map_or(Ok(()), |stdin| stdin.write_all(rgb));
                match written {
                    Ok(()) => Ok(()),
                    // ffmpeg stopped reading: its own message says why.
                    Err(_) => Err(mp4.wait_failed()),
                }
            }
        }
    }

    /// The last frame is in: the file replaces `path`. Returns its size in bytes.
    pub(crate) fn finish(self, path: &Path) -> Result<u64, AnimationError> {
        let err = io_error(path);
        let tmp = match self {
            Sink::Gif(gif) => {
                let writer = gif.encoder.into_inner().map_err(&err)?;
                writer.into_inner().map_err(|e| err(e.into_error()))?
            }
            Sink::Mp4(mut mp4) => {
                mp4.stdin.take();
                let child = mp4.child.take();
                let output = child
                    .map(Child::wait_with_output)
                    .transpose()
                    .map_err(&err)?;
                if let Some(output) = output
                    && !output.status.success()
                {
                    return Err(AnimationError::Ffmpeg {
                        message: format!(
                            "ffmpeg failed ({}): {}",
                            output.status,
                            String::from_utf8_lossy(&output.stderr).trim()
                        ),
                    });
                }
                mp4.tmp.take().ok_or_else(|| AnimationError::Ffmpeg {
                    message: "the encoding was already finished".to_owned(),
                })?
            }
        };
        tmp.as_file().sync_all().map_err(&err)?;
        let file = tmp.persist(path).map_err(|e| err(e.error))?;
        Ok(file.metadata().map_err(&err)?.len())
    }
}

impl Mp4Sink {
    /// ffmpeg quit early: wait for it and report what it said.
    fn wait_failed(&mut self) -> AnimationError {
        self.stdin.take();
        let message = match self.child.take().map(Child::wait_with_output) {
            Some(Ok(output)) => format!(
                "ffmpeg stopped ({}): {}",
                output.status,
                String::from_utf8_lossy(&output.stderr).trim()
            ),
            Some(Err(e)) => format!("ffmpeg stopped: {e}"),
            None => "ffmpeg is not running".to_owned(),
        };
        AnimationError::Ffmpeg { message }
    }
}

impl GifSink {
    fn push(&mut self, rgb: &[u8]) -> std::io::Result<()> {
        let table = &palette().nearest;
        self.current.clear();
        self.current.extend(rgb.chunks_exact(3).map(|p| {
            let cell = (usize::from(p[0] >> 3) << 10)
                | (usize::from(p[1] >> 3) << 5)
                | usize::from(p[2] >> 3);
            table[cell]
        }));
        let (w, h) = (self.width, self.height);
        // The rectangle that changed since the previous frame (all of the first one).
        let (left, top, width, height) = match &self.previous {
            None => (0, 0, w, h),
            Some(prev) => {
                let (mut x0, mut y0, mut x1, mut y1) = (w, h, 0, 0);
                for y in 0..h {
                    let row = y * w..(y + 1) * w;
                    let (a, b) = (&prev[row.clone()], &self.current[row]);
                    if a == b {
                        continue;
                    }
                    let first = a.iter().zip(b).position(|(p, c)| p != c).unwrap_or(0);
                    let last = a.iter().zip(b).rposition(|(p, c)| p != c).unwrap_or(0);
                    (x0, x1) = (x0.min(first), x1.max(last + 1));
                    (y0, y1) = (y0.min(y), y + 1);
                }
                if x1 == 0 {
                    (0, 0, 1, 1)
                } else {
                    (x0, y0, x1 - x0, y1 - y0)
                }
            }
        };
        self.out.clear();
        for y in top..top + height {
            for x in left..left + width {
                let k = y * w + x;
                let unchanged = self
                    .previous
                    .as_ref()
                    .is_some_and(|p| p[k] == self.current[k]);
                self.out.push(if unchanged {
                    TRANSPARENT
                } else {
                    self.current[k]
                });
            }
        }
        let narrow = |v: usize| u16::try_from(v).unwrap_or(u16::MAX);
        let frame = gif::Frame {
            delay: self.delay,
            dispose: gif::DisposalMethod::Keep,
            transparent: self.previous.as_ref().map(|_| TRANSPARENT),
            left: narrow(left),
            top: narrow(top),
            width: narrow(width),
            height: narrow(height),
            buffer: Cow::Borrowed(&self.out),
            ..gif::Frame::default()
        };
        self.encoder
            .write_frame(&frame)
            .map_err(std::io::Error::other)?;
        let previous = self.previous.get_or_insert_with(Vec::new);
        std::mem::swap(previous, &mut self.current);
        Ok(())
    }
}
