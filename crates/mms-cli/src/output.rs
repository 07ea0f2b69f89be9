//! Output files, written whole or not at all: into a temporary file in the destination's
//! directory, then renamed over the destination. Paths are checked before any work starts,
//! so a long sweep never ends in "cannot write".

use crate::exit_codes::BadInput;
use anyhow::{Context, Result};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// The directory a file will be created in (`.` for a bare file name).
fn parent_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Checks that `path` can be an output file of `flag`: its directory exists and it is not
/// a directory itself.
pub fn check_output_file(flag: &str, path: &Path) -> Result<()> {
    let dir = parent_dir(path);
    if !dir.is_dir() {
        return Err(BadInput(format!(
            "{flag} {}: directory {} does not exist",
            path.display(),
            dir.display()
        ))
        .into());
    }
    if path.is_dir() {
        return Err(BadInput(format!("{flag} {}: is a directory", path.display())).into());
    }
    Ok(())
}

/// Checks that `dir` can hold output files of `flag`: it is a directory or can be created
/// (its parent exists).
pub fn check_output_dir(flag: &str, dir: &Path) -> Result<()> {
    if dir.exists() && !dir.is_dir() {
        return Err(BadInput(format!("{flag} {}: not a directory", dir.display())).into());
    }
    if !dir.exists() {
        let parent = parent_dir(dir);
        if !parent.is_dir() {
            return Err(BadInput(format!(
                "{flag} {}: directory {} does not exist",
                dir.display(),
                parent.display()
            ))
            .into());
        }
    }
    Ok(())
}

/// Writes `path` atomically: `fill` writes the content into a buffered temporary file in
/// the same directory, which then replaces `path`.
pub fn write_atomic(path: &Path, fill: impl FnOnce(&mut dyn Write) -> Result<()>) -> Result<()> {
    let dir = parent_dir(path);
    let mut builder = tempfile::Builder::new();
    builder.prefix(".mms-").suffix(".tmp");
    // A temporary file is private (0600); the result should be an ordinary file.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o644));
    }
    let tmp = builder
        .tempfile_in(&dir)
        .with_context(|| format!("cannot create a temporary file in {}", dir.display()))?;
    let mut writer = BufWriter::new(tmp);
    fill(&mut writer).with_context(|| format!("writing {}", path.display()))?;
    let tmp = writer
        .into_inner()
        .map_err(|e| e.into_error())
        .with_context(|| format!("writing {}", path.display()))?;
    tmp.as_file()
        .sync_all()
        .with_context(|| format!("writing {}", path.display()))?;
    tmp.persist(path)
        .map_err(|e| e.error)
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}

/// Writes `value` as pretty JSON (f64 written exactly, so it reads back bit for bit).
pub fn write_json<T: serde::Serialize>(path: &Path, value: &T) -> Result<()> {
    write_atomic(path, |w| {
        serde_json::to_writer_pretty(&mut *w, value)?;
        w.write_all(b"\n")?;
        Ok(())
    })
}

/// A CSV cell for an optional number: empty when absent.
pub fn cell(x: Option<f64>) -> String {
    x.map_or_else(String::new, |x| x.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn written_whole_or_not_at_all() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("x.txt");
        write_atomic(&path, |w| Ok(w.write_all(b"first")?)).unwrap();
        let failed = write_atomic(&path, |w| {
            w.write_all(b"partial")?;
            anyhow::bail!("disk on fire")
        });
        assert!(failed.is_err());
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "first");
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 1, "temporary file left: {names:?}");
        assert_eq!(cell(None), "");
        assert_eq!(cell(Some(0.1)), "0.1");
    }

    #[test]
    fn output_paths_are_checked() {
        let dir = tempfile::tempdir().unwrap();
        assert!(check_output_file("--out", &dir.path().join("a.json")).is_ok());
        assert!(check_output_file("--out", dir.path()).is_err());
        assert!(check_output_file("--out", &dir.path().join("no/a.json")).is_err());
        assert!(check_output_dir("--plot", &dir.path().join("figs")).is_ok());
        assert!(check_output_dir("--plot", &dir.path().join("no/figs")).is_err());
        assert!(check_output_file("--out", Path::new("bare-name.json")).is_ok());
    }
}
