//! An output folder written all at once, that never loses data: a command
//! checks `--out` before it runs, writes into a hidden sibling folder, and
//! puts it in place only when every file is written. A command that fails
//! (a design error half-way through `reproduce`, a full disk, the time
//! budget) leaves the folder as it was: the earlier complete results, or
//! nothing.
//!
//! The rules:
//! - `--out` is resolved first (a symbolic link to its target); a
//!   dangling link, a file, a device or any other non-folder is refused,
//!   and so is the working folder or any of its ancestors (`.`, `..`,
//!   `/`): replacing one of those would delete the folder the user works
//!   in.
//! - A new or empty folder is written.
//! - A folder amb-rig wrote is replaced: amb-rig lists every file it
//!   writes in the folder's marker ([`OUTPUT_MARKER`]), and a folder is
//!   its own only while it holds nothing else (files listed in its own or
//!   its parent's marker, or folders that are themselves amb-rig outputs).
//!   The earlier output is moved aside, the new one renamed into place,
//!   and only then is the old one deleted; a failure puts the old one
//!   back.
//! - Any other non-empty folder is refused, unless `--force`, which writes
//!   into it and deletes nothing (files of the same name are replaced), and
//!   does not mark it.

use std::collections::BTreeSet;
use std::path::{Component, Path, PathBuf};

use crate::error::RigError;
use crate::io::io_err;

/// The file that marks a folder as amb-rig's output and lists the files
/// amb-rig wrote there, one relative path per line after its first line.
pub const OUTPUT_MARKER: &str = ".amb-rig-output";

/// The first line of a marker.
const MARKER_HEADER: &str =
    "written by amb-rig; the next amb-rig run into this folder replaces the files listed below (and refuses the folder if it holds any other)";

/// The files a marker lists, or `None` if `dir` has no marker of this
/// format (an older amb-rig's marker lists none: nothing in such a folder
/// is known to be amb-rig's).
fn manifest(dir: &Path) -> Option<BTreeSet<PathBuf>> {
    let text = std::fs::read_to_string(dir.join(OUTPUT_MARKER)).ok()?;
    let mut lines = text.lines();
    if lines.next() != Some(MARKER_HEADER) {
        return None;
    }
    Some(lines.filter(|l| !l.is_empty()).map(PathBuf::from).collect())
}

/// Whether everything under `dir` (at `rel` below the folder whose marker
/// listed `listed`) is amb-rig's: a file listed, or a folder that is an
/// amb-rig output itself or whose files are all listed.
fn all_listed(dir: &Path, rel: &Path, listed: &BTreeSet<PathBuf>) -> bool {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return false;
    };
    for e in entries {
        let Ok(e) = e else { return false };
        let (path, name) = (e.path(), e.file_name());
        let Ok(kind) = e.file_type() else {
            return false;
        };
        if kind.is_dir() {
            let sub_ours = manifest(&path).is_some() && is_earlier_output(&path);
            if !(sub_ours || all_listed(&path, &rel.join(&name), listed)) {
                return false;
            }
        } else if !(name == OUTPUT_MARKER || (kind.is_file() && listed.contains(&rel.join(&name))))
        {
            return false;
        }
    }
    true
}

/// Whether `dir` is an earlier amb-rig output that holds nothing else: it
/// has a marker and holds only what it lists (or nested outputs); or its
/// parent's marker lists everything it holds (`out/fig5` of `reproduce
/// --out out`); or it holds only such outputs (the `out/` of `run fig5
/// --out out/fig5` and `analyse --out out/an`).
pub(crate) fn is_earlier_output(dir: &Path) -> bool {
    if let Some(listed) = manifest(dir) {
        return all_listed(dir, Path::new(""), &listed);
    }
    if dir.join(OUTPUT_MARKER).exists() {
        // a marker of another format: nothing is known to be amb-rig's
        return false;
    }
    if let (Some(parent), Some(name)) = (dir.parent(), dir.file_name()) {
        if let Some(listed) = manifest(parent) {
            if all_listed(dir, Path::new(name), &listed) {
                return true;
            }
        }
    }
    std::fs::read_dir(dir).is_ok_and(|entries| {
        let mut any = false;
        for e in entries {
            let Ok(e) = e else { return false };
            let p = e.path();
            if !(e.file_type().is_ok_and(|t| t.is_dir())
                && manifest(&p).is_some()
                && is_earlier_output(&p))
            {
                return false;
            }
            any = true;
        }
        any
    })
}

fn refused(dir: &Path, why: &str) -> RigError {
    RigError::Unsupported(format!("--out {}: {why}", dir.display()))
}

/// `path` made absolute with `.` and `..` taken out, against the
/// canonical path of its longest existing prefix (so symbolic links in it
/// are resolved).
fn canonical(path: &Path) -> Result<PathBuf, RigError> {
    let abs = std::path::absolute(path).map_err(|e| io_err(path, e))?;
    let mut existing = abs.clone();
    let mut rest = Vec::new();
    while std::fs::symlink_metadata(&existing).is_err() {
        match (existing.file_name(), existing.parent()) {
            (Some(n), Some(p)) => {
                rest.push(n.to_os_string());
                existing = p.to_path_buf();
            }
            _ => break,
        }
    }
    let mut out = std::fs::canonicalize(&existing).map_err(|e| io_err(&existing, e))?;
    for c in rest.iter().rev() {
        match Path::new(c).components().next() {
            Some(Component::ParentDir) => {
                out.pop();
            }
            Some(Component::CurDir) | None => {}
            _ => out.push(c),
        }
    }
    Ok(out)
}

/// What a checked `--out` is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Plan {
    /// A new or empty folder: the staged folder is renamed into place.
    New,
    /// An earlier amb-rig output: replaced by rename.
    Replace,
    /// Someone else's folder with `--force`: written into, nothing deleted.
    InPlace,
}

/// Checks `dir` against the rules of this module before anything is
/// written; returns the folder to write (symbolic links resolved) and how.
fn check(dir: &Path, force: bool) -> Result<(PathBuf, Plan), RigError> {
    if let Ok(meta) = std::fs::symlink_metadata(dir) {
        if meta.file_type().is_symlink() && std::fs::metadata(dir).is_err() {
            return Err(refused(dir, "is a symbolic link to nothing"));
        }
        if !std::fs::metadata(dir).is_ok_and(|m| m.is_dir()) {
            return Err(refused(
                dir,
                "is not a folder (a file, a device or another special file): name a new or an existing folder",
            ));
        }
    }
    let target = canonical(dir)?;
    // every existing ancestor must be a folder
    let mut a = target.parent();
    while let Some(p) = a {
        if let Ok(m) = std::fs::metadata(p) {
            if !m.is_dir() {
                return Err(refused(dir, &format!("{} is not a folder", p.display())));
            }
            break;
        }
        a = p.parent();
    }
    let cwd = std::env::current_dir()
        .and_then(std::fs::canonicalize)
        .map_err(|e| io_err(Path::new("."), e))?;
    if cwd.starts_with(&target) || target.parent().is_none() {
        return Err(refused(
            dir,
            "is the working folder or one of its ancestors, which amb-rig never replaces: name a folder inside it",
        ));
    }
    let has_files = std::fs::read_dir(&target).is_ok_and(|mut d| d.next().is_some());
    let plan = if !has_files {
        Plan::New
    } else if is_earlier_output(&target) {
        Plan::Replace
    } else if force {
        Plan::InPlace
    } else {
        return Err(refused(
            dir,
            "is not empty and holds files amb-rig did not write; choose another --out, or pass --force to write into it (nothing is deleted)",
        ));
    };
    Ok((target, plan))
}

/// Prepares `dir` for a command that writes into it directly, with the
/// rules of this module (an earlier amb-rig output is emptied of the
/// files amb-rig wrote, someone else's folder needs `force` and is not
/// marked).
pub fn prepare_out(dir: &Path, force: bool) -> Result<(), RigError> {
    let (target, plan) = check(dir, force)?;
    match plan {
        Plan::InPlace => Ok(()),
        Plan::Replace => {
            std::fs::remove_dir_all(&target).map_err(|e| io_err(&target, e))?;
            std::fs::create_dir_all(&target).map_err(|e| io_err(&target, e))
        }
        Plan::New => std::fs::create_dir_all(&target).map_err(|e| io_err(&target, e)),
    }
}

/// A folder being written; [`commit`](Self::commit) puts it in place, and
/// dropping it uncommitted removes what was written.
#[derive(Debug)]
pub struct Staged {
    /// The folder asked for, as the user named it.
    asked: PathBuf,
    /// It resolved: where the files end up.
    dir: PathBuf,
    work: PathBuf,
    plan: Plan,
    committed: bool,
}

impl Staged {
    /// Checks `dir` with the rules of this module and prepares to write
    /// it: a new, empty or earlier amb-rig folder is replaced at the end;
    /// any other non-empty folder is refused unless `force`, and then
    /// written into.
    pub fn new(dir: &Path, force: bool) -> Result<Self, RigError> {
        let (target, plan) = check(dir, force)?;
        if plan == Plan::InPlace {
            return Ok(Self {
                asked: dir.to_path_buf(),
                dir: target.clone(),
                work: target,
                plan,
                committed: false,
            });
        }
        let name = target
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
        let parent = target.parent().map(Path::to_path_buf).unwrap_or_default();
        std::fs::create_dir_all(&parent).map_err(|e| io_err(&parent, e))?;
        let work = parent.join(format!(".{name}.amb-rig-partial-{}", std::process::id()));
        if work.exists() {
            std::fs::remove_dir_all(&work).map_err(|e| io_err(&work, e))?;
        }
        std::fs::create_dir(&work).map_err(|e| io_err(&work, e))?;
        Ok(Self {
            asked: dir.to_path_buf(),
            dir: target,
            work,
            plan,
            committed: false,
        })
    }

    /// Where to write the files now.
    pub fn path(&self) -> &Path {
        &self.work
    }

    /// The folder the files end up in (symbolic links resolved).
    pub fn target(&self) -> &Path {
        &self.dir
    }

    /// Puts the written folder in place of the target and reports the
    /// files written (relative to the target, sorted) as a `tracing` info
    /// event. An earlier amb-rig output there is moved aside first and
    /// deleted only once the new one is in place; if the target gained a
    /// file that amb-rig did not write while the command ran, nothing is
    /// replaced and the new output is removed.
    pub fn commit(mut self) -> Result<(), RigError> {
        let mut files = Vec::new();
        list_files(&self.work, Path::new(""), &mut files);
        files.retain(|f| f.as_os_str() != OUTPUT_MARKER);
        files.sort();
        if self.plan != Plan::InPlace {
            let mut marker = String::from(MARKER_HEADER);
            for f in &files {
                marker.push('\n');
                marker.push_str(&f.to_string_lossy());
            }
            marker.push('\n');
            let path = self.work.join(OUTPUT_MARKER);
            std::fs::write(&path, marker).map_err(|e| io_err(&path, e))?;
            self.put_in_place()?;
        }
        self.committed = true;
        tracing::info!("{}", wrote_line(&self.asked, &files));
        Ok(())
    }

    fn put_in_place(&self) -> Result<(), RigError> {
        let has_files = std::fs::read_dir(&self.dir).is_ok_and(|mut d| d.next().is_some());
        if !has_files {
            if self.dir.exists() {
                std::fs::remove_dir(&self.dir).map_err(|e| io_err(&self.dir, e))?;
            }
            return std::fs::rename(&self.work, &self.dir).map_err(|e| io_err(&self.dir, e));
        }
        if !is_earlier_output(&self.dir) {
            return Err(refused(
                &self.asked,
                "gained files amb-rig did not write while the command ran; nothing was replaced",
            ));
        }
        let name = self
            .dir
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
        let old = self
            .dir
            .with_file_name(format!(".{name}.amb-rig-old-{}", std::process::id()));
        std::fs::rename(&self.dir, &old).map_err(|e| io_err(&self.dir, e))?;
        if let Err(e) = std::fs::rename(&self.work, &self.dir) {
            // put the earlier output back
            let _ = std::fs::rename(&old, &self.dir);
            return Err(io_err(&self.dir, e));
        }
        if let Err(e) = std::fs::remove_dir_all(&old) {
            tracing::warn!(
                "the earlier output, moved to {}, could not be removed: {e}",
                old.display()
            );
        }
        Ok(())
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if !self.committed && self.plan != Plan::InPlace {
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
