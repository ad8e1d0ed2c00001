//! `--out` never deletes what amb-rig did not write (issue 36, item 1):
//! the working folder and its ancestors, links to nothing, files, devices
//! and FIFOs are refused before the run; an earlier output that gained a
//! file of the user's is refused and left whole; a link to an earlier
//! output replaces the folder it points to; `export` writes regular files
//! only (through a link to one).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn amb_rig(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_amb-rig"))
        .current_dir(dir)
        .args(args)
        .output()
        .unwrap()
}

fn base(name: &str) -> PathBuf {
    let b = std::env::temp_dir().join(format!("amb-out-folders-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&b);
    std::fs::create_dir_all(&b).unwrap();
    b
}

fn refused(out: &Output, says: &str) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains(says), "{err}");
}

/// Nothing but the marker and what it lists: the files of a finished
/// output (hidden staging or old folders left behind are failures).
fn siblings(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn the_working_folder_and_its_ancestors_are_refused() {
    let b = base("cwd");
    let inner = b.join("o3");
    std::fs::create_dir_all(&inner).unwrap();
    assert!(amb_rig(&inner, &["run", "fig3", "-q", "--out", "."])
        .status
        .code()
        .is_some_and(|c| c == 1));
    // an earlier output as the working folder, with a file of the user's
    assert!(amb_rig(&b, &["run", "fig3", "-q", "--out", "o3/r"])
        .status
        .success());
    let r = inner.join("r");
    std::fs::write(r.join("mine.txt"), "keep me").unwrap();
    for out in [".", "..", "../..", "/", "./"] {
        refused(
            &amb_rig(&r, &["run", "fig3", "-q", "--out", out]),
            "working folder",
        );
    }
    assert!(r.join("mine.txt").is_file() && r.join("fig3_noisy.csv").is_file());
    assert_eq!(siblings(&inner), ["r"]);
    let _ = std::fs::remove_dir_all(&b);
}

#[test]
fn links_to_nothing_files_and_special_files_are_refused_before_the_run() {
    let b = base("special");
    std::os::unix::fs::symlink(b.join("nothing"), b.join("dangling")).unwrap();
    std::fs::write(b.join("afile"), "x").unwrap();
    let fifo = Command::new("mkfifo").arg(b.join("fifo")).status();
    let cases: &[(&str, &str)] = &[
        ("dangling", "symbolic link to nothing"),
        ("afile", "is not a folder"),
        ("afile/sub", "is not a folder"),
    ];
    for (out, says) in cases {
        refused(&amb_rig(&b, &["run", "fig3", "-q", "--out", out]), says);
        refused(&amb_rig(&b, &["analyse", "--out", out]), says);
    }
    if fifo.is_ok_and(|s| s.success()) {
        refused(
            &amb_rig(&b, &["run", "fig3", "-q", "--out", "fifo"]),
            "is not a folder",
        );
        // export would block on opening a FIFO, or replace it by a rename
        refused(&amb_rig(&b, &["export", "--out", "fifo"]), "special file");
    }
    refused(
        &amb_rig(&b, &["export", "--out", "dangling"]),
        "symbolic link to nothing",
    );
    // nothing was staged beside them
    let mut names = siblings(&b);
    names.retain(|n| n.starts_with('.'));
    assert!(names.is_empty(), "{names:?}");
    assert_eq!(std::fs::read_to_string(b.join("afile")).unwrap(), "x");
    let _ = std::fs::remove_dir_all(&b);
}

#[test]
fn an_earlier_output_with_a_file_of_the_users_is_left_whole() {
    let b = base("earlier");
    assert!(amb_rig(&b, &["run", "fig3", "-q", "--out", "o"])
        .status
        .success());
    let o = b.join("o");
    let before = siblings(&o);
    std::fs::write(o.join("mine.txt"), "keep me").unwrap();
    refused(
        &amb_rig(&b, &["run", "fig4", "-q", "--out", "o"]),
        "did not write",
    );
    let mut now = siblings(&o);
    now.retain(|n| n != "mine.txt");
    assert_eq!(now, before);
    // with --force: written into, nothing deleted
    assert!(amb_rig(&b, &["run", "fig4", "-q", "--out", "o", "--force"])
        .status
        .success());
    assert!(o.join("mine.txt").is_file() && o.join("fig3_noisy.csv").is_file());
    assert!(o.join("fig4_0.3_A.csv").is_file());
    // a folder of the user's inside an output makes it the user's
    assert!(amb_rig(&b, &["run", "fig3", "-q", "--out", "p"])
        .status
        .success());
    std::fs::create_dir_all(b.join("p/notes")).unwrap();
    std::fs::write(b.join("p/notes/n.txt"), "keep me").unwrap();
    refused(
        &amb_rig(&b, &["run", "fig3", "-q", "--out", "p"]),
        "did not write",
    );
    assert!(b.join("p/notes/n.txt").is_file());
    let _ = std::fs::remove_dir_all(&b);
}

#[test]
fn a_link_to_an_earlier_output_replaces_what_it_points_to() {
    let b = base("link");
    assert!(amb_rig(&b, &["run", "fig4", "-q", "--out", "real"])
        .status
        .success());
    std::os::unix::fs::symlink(b.join("real"), b.join("link")).unwrap();
    assert!(amb_rig(&b, &["run", "fig3", "-q", "--out", "link"])
        .status
        .success());
    assert!(std::fs::symlink_metadata(b.join("link"))
        .unwrap()
        .file_type()
        .is_symlink());
    assert!(b.join("real/fig3_noisy.csv").is_file() && !b.join("real/fig4_0.3_A.csv").exists());
    // no staging or old folder left
    assert_eq!(siblings(&b), ["link", "real"]);
    // export through a link writes the file it points to
    assert!(amb_rig(&b, &["export", "--out", "d.json"]).status.success());
    std::os::unix::fs::symlink(b.join("d.json"), b.join("l.json")).unwrap();
    assert!(
        amb_rig(&b, &["export", "--format", "bin", "--out", "l.json"])
            .status
            .success()
    );
    assert!(std::fs::symlink_metadata(b.join("l.json"))
        .unwrap()
        .file_type()
        .is_symlink());
    assert!(std::fs::read(b.join("d.json"))
        .unwrap()
        .starts_with(b"AMBD"));
    let _ = std::fs::remove_dir_all(&b);
}
