//! File output helpers shared by the CLI: every output is written to a temporary file in the
//! destination directory and renamed into place, so a failed run never leaves a half-written file
//! nor destroys the previous one; inside an open [`OutputSet`] the file is staged instead and
//! the whole set appears at its commit ([`set`]).

pub mod set;

pub use set::{OutputSet, check_writable, recover, remove_stale_temporaries, staged};

use std::fs;
use std::io::Write;
use std::path::Path;

use anyhow::{Context, Result};

/// The folder a file path lies in: its parent, or `.` for a bare file name.
pub fn parent_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

/// Write `bytes` to `path` atomically (temporary file in the same directory, then rename).
/// Creates the parent directory when missing.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let staged = set::route(path)?;
    if staged != path {
        if let Some(d) = staged.parent() {
            fs::create_dir_all(d)
                .with_context(|| format!("cannot create directory {}", d.display()))?;
        }
        return fs::write(&staged, bytes).with_context(|| {
            format!(
                "cannot write {} (staged for {})",
                staged.display(),
                path.display()
            )
        });
    }
    write_now(path, bytes)
}

/// Write `bytes` to `path` atomically now, outside any open output set (checkpoints, which
/// must be on disk while the run goes on).
pub fn write_now(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = parent_dir(path);
    fs::create_dir_all(dir)
        .with_context(|| format!("cannot create directory {}", dir.display()))?;
    let file_name = path
        .file_name()
        .with_context(|| format!("output path {} has no file name", path.display()))?;
    let tmp = dir.join(format!(
        ".{}.tmp{}",
        file_name.to_string_lossy(),
        std::process::id()
    ));
    {
        let mut f = fs::File::create(&tmp)
            .with_context(|| format!("cannot create temporary file {}", tmp.display()))?;
        if let Err(e) = f.write_all(bytes) {
            drop(f);
            let _ = fs::remove_file(&tmp);
            return Err(e).with_context(|| format!("cannot write {}", tmp.display()));
        }
        f.sync_all().ok();
    }
    fs::rename(&tmp, path).with_context(|| {
        let _ = fs::remove_file(&tmp);
        format!(
            "cannot move {} into place as {}",
            tmp.display(),
            path.display()
        )
    })?;
    Ok(())
}

/// Write a string atomically; see [`write_atomic`].
pub fn write_string_atomic(path: &Path, text: &str) -> Result<()> {
    write_atomic(path, text.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("sub").join("out.txt");
        write_string_atomic(&p, "one").unwrap();
        write_string_atomic(&p, "two").unwrap();
        assert_eq!(fs::read_to_string(&p).unwrap(), "two");
        let n = fs::read_dir(p.parent().unwrap()).unwrap().count();
        assert_eq!(n, 1, "temporary file left behind");
    }
}
