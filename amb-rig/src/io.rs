//! Writing files: errors that name the file, and atomic writes (a
//! temporary file beside the target, renamed over it when complete).

use std::path::Path;

use crate::error::RigError;

/// An output error naming the file.
pub fn io_err(path: &Path, source: std::io::Error) -> RigError {
    RigError::Output {
        path: path.to_path_buf(),
        source,
    }
}

/// Writes `path` atomically: `write` fills a temporary file beside it
/// (same extension, so that format-by-extension writers work), which then
/// replaces `path` in one rename; a failed write leaves no partial file and
/// its error names `path`.
pub fn atomic(
    path: &Path,
    write: impl FnOnce(&Path) -> Result<(), RigError>,
) -> Result<(), RigError> {
    let name = path
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    let ext = path
        .extension()
        .map_or_else(String::new, |e| e.to_string_lossy().into_owned());
    let tmp = path.with_file_name(format!(".{name}.tmp-{}.{ext}", std::process::id()));
    let renamed = |e: RigError| match e {
        RigError::Output { source, .. } => RigError::Output {
            path: path.to_path_buf(),
            source,
        },
        RigError::Csv { source, .. } => RigError::Csv {
            path: path.to_path_buf(),
            source,
        },
        RigError::Plot { message, .. } => RigError::Plot {
            path: path.to_path_buf(),
            message,
        },
        other => other,
    };
    if let Err(e) = write(&tmp) {
        let _ = std::fs::remove_file(&tmp);
        return Err(renamed(e));
    }
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        io_err(path, e)
    })
}

/// Writes `text` to `path` atomically.
pub fn write_text(path: &Path, text: &str) -> Result<(), RigError> {
    atomic(path, |tmp| {
        std::fs::write(tmp, text).map_err(|e| io_err(tmp, e))
    })
}

/// A CSV error naming the file.
pub fn csv_err(path: &Path, source: csv::Error) -> RigError {
    RigError::Csv {
        path: path.to_path_buf(),
        source,
    }
}
