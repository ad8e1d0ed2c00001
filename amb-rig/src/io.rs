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

/// The regular file `path` names: itself, or where a symbolic link to a
/// regular file points. A device, a folder, a dangling link or any other
/// special file is refused (a rename over it would replace, say,
/// `/dev/full` with a file).
fn regular_target(path: &Path) -> Result<std::path::PathBuf, RigError> {
    let refuse = |why: &str| {
        RigError::Unsupported(format!(
            "{}: {why}; amb-rig writes regular files only",
            path.display()
        ))
    };
    match std::fs::symlink_metadata(path) {
        Err(_) => Ok(path.to_path_buf()),
        Ok(m) if m.file_type().is_symlink() => match std::fs::canonicalize(path) {
            Ok(real) if std::fs::metadata(&real).is_ok_and(|m| m.is_file()) => Ok(real),
            Ok(_) => Err(refuse(
                "is a symbolic link to something other than a regular file",
            )),
            Err(_) => Err(refuse("is a symbolic link to nothing")),
        },
        Ok(m) if m.is_file() => Ok(path.to_path_buf()),
        Ok(m) if m.is_dir() => Err(refuse("is a folder")),
        Ok(_) => Err(refuse("is a device or another special file")),
    }
}

/// Writes `path` atomically: `write` fills a temporary file beside it
/// (same extension, so that format-by-extension writers work), which then
/// replaces `path` in one rename; a failed write leaves no partial file and
/// its error names `path`. Only a regular file is written (a symbolic link
/// to one is followed); a device or other special file is refused.
pub fn atomic(
    path: &Path,
    write: impl FnOnce(&Path) -> Result<(), RigError>,
) -> Result<(), RigError> {
    let asked = path;
    let real = regular_target(path)?;
    let path = real.as_path();
    let name = path
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    let ext = path
        .extension()
        .map_or_else(String::new, |e| e.to_string_lossy().into_owned());
    let tmp = path.with_file_name(format!(".{name}.tmp-{}.{ext}", std::process::id()));
    let renamed = |e: RigError| match e {
        RigError::Output { source, .. } => RigError::Output {
            path: asked.to_path_buf(),
            source,
        },
        RigError::Csv { source, .. } => RigError::Csv {
            path: asked.to_path_buf(),
            source,
        },
        RigError::Plot { message, .. } => RigError::Plot {
            path: asked.to_path_buf(),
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
        io_err(asked, e)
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

/// One number of a CSV file, in one form everywhere: the shortest text
/// that reads back to the same `f64`, as a plain decimal for magnitudes
/// in `[1e-4, 1e7)` and zero (`0`, `-0.0005`, `1234.5`), else in
/// scientific form (`1.25e-6`); `NaN`, `inf`, `-inf` for the others.
pub fn csv_number(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 {
        "0".into()
    } else if !v.is_finite() || (1e-4..1e7).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}
