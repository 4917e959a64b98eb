//! Atomic file writes: a temporary sibling, flushed to disk, then renamed over the target, so a reader
//! (or a killed run) never sees a half-written file under a real name.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use crate::error::{RenderError, Result};

/// The hidden temporary file beside `path` (`dir/.name.tmp`) that atomic writers fill before
/// renaming it over `path`.
pub fn temp_path(path: &Path) -> Result<PathBuf> {
    let name = path
        .file_name()
        .ok_or_else(|| RenderError::Picture(format!("{}: not a file path", path.display())))?;
    Ok(path.with_file_name(format!(".{}.tmp", name.to_string_lossy())))
}

/// Writes `bytes` to `path` atomically (its folder created if missing): a temporary file beside it,
/// flushed to disk, then renamed over `path`.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let tmp = temp_path(path)?;
    let write = || -> std::io::Result<()> {
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent)?;
        }
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    };
    write().map_err(|e| RenderError::io(format!("{}: cannot write", path.display()), e))
}
