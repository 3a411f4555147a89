//! Output files (docs/case-format.md, Outputs): final.csv, summary.json, VTK snapshots and the
//! ParaView series, profile.csv, PNG pictures, animation.gif. Every file is written
//! atomically: to a temporary name in the same folder, then renamed, so a crash never leaves a
//! half-written file.

pub mod animation;
pub mod chart;
pub mod csv;
pub mod gif_file;
pub mod plot;
pub mod summary;
pub mod vtk;

use std::path::Path;

use crate::base::error::{Error, Result};

/// Writes `bytes` to `path` through a temporary file and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp"));
    std::fs::write(&tmp, bytes).map_err(|e| Error::io(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| Error::io(path, e))
}

/// Creates the output folder, with a clear error when it cannot be.
pub fn create_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))
}
