//! An output folder written all at once: a command writes into a hidden
//! sibling folder, which replaces the requested folder only when every
//! file is written. A command that fails (a design error half-way through
//! `reproduce`, a full disk, the time budget) leaves the folder as it was:
//! the earlier complete results, or nothing.

use std::path::{Path, PathBuf};

use crate::error::RigError;
use crate::io::io_err;

/// The file that marks a folder as amb-rig's output.
pub const OUTPUT_MARKER: &str = ".amb-rig-output";

/// Whether `dir` is an earlier amb-rig output: it has the
/// [`OUTPUT_MARKER`], it is a folder `reproduce` wrote (a scenario's or
/// `analysis`, directly in a folder that has the marker: the `out/fig5`
/// before `run fig5 --out out/fig5`), or it holds nothing but such outputs
/// (the `out/` of `run fig5 --out out/fig5` and `analyse --out out/an`,
/// before `reproduce`).
pub(crate) fn is_earlier_output(dir: &Path) -> bool {
    let written_by_reproduce = || {
        let name = dir.file_name().and_then(|n| n.to_str());
        let ours = name.is_some_and(|n| n == "analysis" || crate::registry::names().contains(&n));
        ours && dir
            .parent()
            .is_some_and(|p| p.join(OUTPUT_MARKER).is_file())
    };
    if dir.join(OUTPUT_MARKER).is_file() || written_by_reproduce() {
        return true;
    }
    std::fs::read_dir(dir).is_ok_and(|entries| {
        let mut any = false;
        for e in entries {
            let Ok(e) = e else { return false };
            let p = e.path();
            if !(p.is_dir() && p.join(OUTPUT_MARKER).is_file()) {
                return false;
            }
            any = true;
        }
        any
    })
}

/// Prepares `dir` for a command's output. A new or empty folder is used as
/// it is; a folder that holds an earlier amb-rig output
/// (see `is_earlier_output`) is emptied first, so
/// results never mix; any other non-empty folder is refused unless
/// `force`, then written into as it is (and not marked, so that no later
/// run empties it).
pub fn prepare_out(dir: &Path, force: bool) -> Result<(), RigError> {
    let has_files = std::fs::read_dir(dir).is_ok_and(|mut d| d.next().is_some());
    if has_files {
        if is_earlier_output(dir) {
            std::fs::remove_dir_all(dir).map_err(|e| io_err(dir, e))?;
        } else if force {
            // someone else's folder: write into it, never mark it as ours
            // (a marked folder is emptied by the next run)
            return Ok(());
        } else {
            return Err(RigError::Unsupported(format!(
                "{} is not empty and holds no earlier amb-rig output; choose another --out or pass --force",
                dir.display()
            )));
        }
    }
    std::fs::create_dir_all(dir).map_err(|e| io_err(dir, e))?;
    let marker = dir.join(OUTPUT_MARKER);
    std::fs::write(
        &marker,
        "written by amb-rig; the next amb-rig run into this folder empties it\n",
    )
    .map_err(|e| io_err(&marker, e))
}

/// A folder being written; [`commit`](Self::commit) puts it in place, and
/// dropping it uncommitted removes what was written.
#[derive(Debug)]
pub struct Staged {
    dir: PathBuf,
    work: PathBuf,
    /// Written in place (a `--force`d folder that is not ours, or a path
    /// with no name such as `.`): nothing to move, nothing to remove.
    in_place: bool,
    committed: bool,
}

impl Staged {
    /// Prepares to write `dir`, with the rules of [`prepare_out`]: a new,
    /// empty or earlier amb-rig folder is replaced at the end; any other
    /// non-empty folder is refused unless `force`, and then written into.
    pub fn new(dir: &Path, force: bool) -> Result<Self, RigError> {
        let has_files = std::fs::read_dir(dir).is_ok_and(|mut d| d.next().is_some());
        let ours = is_earlier_output(dir);
        let name = dir.file_name().filter(|n| *n != "." && *n != "..");
        let in_place = (has_files && !ours) || name.is_none();
        if in_place {
            prepare_out(dir, force)?;
            return Ok(Self {
                dir: dir.to_path_buf(),
                work: dir.to_path_buf(),
                in_place,
                committed: false,
            });
        }
        let name = name.map_or_else(String::new, |n| n.to_string_lossy().into_owned());
        let work = dir.with_file_name(format!(".{name}.amb-rig-partial-{}", std::process::id()));
        if work.exists() {
            std::fs::remove_dir_all(&work).map_err(|e| io_err(&work, e))?;
        }
        std::fs::create_dir_all(&work).map_err(|e| io_err(&work, e))?;
        let marker = work.join(OUTPUT_MARKER);
        std::fs::write(
            &marker,
            "written by amb-rig; the next amb-rig run into this folder empties it\n",
        )
        .map_err(|e| io_err(&marker, e))?;
        Ok(Self {
            dir: dir.to_path_buf(),
            work,
            in_place,
            committed: false,
        })
    }

    /// Where to write the files now.
    pub fn path(&self) -> &Path {
        &self.work
    }

    /// The folder the files end up in.
    pub fn target(&self) -> &Path {
        &self.dir
    }

    /// Puts the written folder in place of the target (an earlier amb-rig
    /// output there is removed first) and reports the files written
    /// (relative to the target, sorted) as a `tracing` info event.
    pub fn commit(mut self) -> Result<(), RigError> {
        let mut files = Vec::new();
        list_files(&self.work, Path::new(""), &mut files);
        files.retain(|f| f.as_os_str() != OUTPUT_MARKER);
        files.sort();
        self.committed = true;
        if !self.in_place {
            if self.dir.exists() {
                std::fs::remove_dir_all(&self.dir).map_err(|e| io_err(&self.dir, e))?;
            }
            std::fs::rename(&self.work, &self.dir).map_err(|e| io_err(&self.dir, e))?;
        }
        tracing::info!("{}", wrote_line(&self.dir, &files));
        Ok(())
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if !self.committed && !self.in_place {
            let _ = std::fs::remove_dir_all(&self.work);
        }
    }
}

fn list_files(root: &Path, rel: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(root.join(rel)) else {
        return;
    };
    for e in entries.flatten() {
        let path = rel.join(e.file_name());
        if e.file_type().is_ok_and(|t| t.is_dir()) {
            list_files(root, &path, out);
        } else {
            out.push(path);
        }
    }
}

/// The line a command prints (on standard error) after writing `dir`.
fn wrote_line(dir: &Path, files: &[PathBuf]) -> String {
    let names: Vec<String> = files.iter().map(|f| f.display().to_string()).collect();
    format!(
        "wrote {} files to {}: {}\n",
        files.len(),
        dir.display(),
        names.join(", ")
    )
}
