//! The shell stays thin and layered (ARCHITECTURE.md):
//!
//! * every file of `amb-rig/src` imports only files below it: the graph of
//!   `crate::` and `super::` paths between its files has no cycle;
//! * `amb-rig` holds at most 30 % of the workspace's non-blank Rust lines
//!   outside `tests/`, `benches/` and `examples/` (what a user composes lives
//!   in the library crates).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// A file's module path (`output/figure.rs` -> `["output", "figure"]`,
/// `config/mod.rs` -> `["config"]`, `lib.rs` and `main.rs` -> `[]`).
fn module_of(src: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src).unwrap().with_extension("");
    let mut parts: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if matches!(
        parts.last().map(String::as_str),
        Some("mod" | "lib" | "main")
    ) {
        parts.pop();
    }
    parts
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The text without `//` comments (doc comments name modules freely).
fn code(text: &str) -> String {
    text.lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n")
}

fn ident(s: &str) -> String {
    s.chars()
        .take_while(|c| c.is_alphanumeric() || *c == '_')
        .collect()
}

/// The module paths a file's code names: `crate::a::b::..`, `crate::{a,
/// b::c}` and `super::a`.
fn named_paths(module: &[String], code: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let mut rest = code;
    while let Some(i) = rest.find("crate::") {
        let before = rest[..i].chars().next_back();
        rest = &rest[i + "crate::".len()..];
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue; // e.g. `amb_crate::`
        }
        if let Some(group) = rest.strip_prefix('{') {
            let end = group.find('}').unwrap_or(group.len());
            for item in group[..end].split(',') {
                let item = item.trim().split(" as ").next().unwrap_or("");
                let segs: Vec<String> = item.split("::").map(ident).collect();
                if !segs.is_empty() && !segs[0].is_empty() {
                    out.push(segs);
                }
            }
            continue;
        }
        let mut segs = Vec::new();
        let mut tail = rest;
        loop {
            let s = ident(tail);
            if s.is_empty() {
                break;
            }
            tail = &tail[s.len()..];
            segs.push(s);
            match tail.strip_prefix("::") {
                Some(t) => tail = t,
                None => break,
            }
        }
        out.push(segs);
    }
    let mut rest = code;
    while let Some(i) = rest.find("super::") {
        rest = &rest[i + "super::".len()..];
        let name = ident(rest);
        if !name.is_empty() && !module.is_empty() {
            let mut p = module[..module.len() - 1].to_vec();
            p.push(name);
            out.push(p);
        }
    }
    out
}

/// The file-level import graph of `src`.
fn graph(src: &Path) -> BTreeMap<Vec<String>, BTreeSet<Vec<String>>> {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    let modules: BTreeMap<Vec<String>, PathBuf> = files
        .iter()
        .map(|f| (module_of(src, f), f.clone()))
        .collect();
    let mut g = BTreeMap::new();
    for (m, f) in &modules {
        let text = code(&std::fs::read_to_string(f).unwrap());
        let mut deps = BTreeSet::new();
        for path in named_paths(m, &text) {
            // the longest prefix that is a file of the crate
            for n in (1..=path.len()).rev() {
                if modules.contains_key(&path[..n]) {
                    if path[..n] != m[..] {
                        deps.insert(path[..n].to_vec());
                    }
                    break;
                }
            }
        }
        g.insert(m.clone(), deps);
    }
    g
}

/// A cycle of `g`, if any (depth-first search with colours).
fn find_cycle(g: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>) -> Option<Vec<String>> {
    #[derive(Clone, Copy, PartialEq)]
    enum Mark {
        New,
        Open,
        Done,
    }
    let keys: Vec<&Vec<String>> = g.keys().collect();
    let index = |k: &Vec<String>| keys.iter().position(|x| *x == k).unwrap();
    let mut mark = vec![Mark::New; keys.len()];
    let mut stack: Vec<usize> = Vec::new();
    fn visit(
        v: usize,
        keys: &[&Vec<String>],
        g: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
        index: &dyn Fn(&Vec<String>) -> usize,
        mark: &mut [Mark],
        stack: &mut Vec<usize>,
    ) -> Option<Vec<usize>> {
        mark[v] = Mark::Open;
        stack.push(v);
        for w in &g[keys[v]] {
            let w = index(w);
            match mark[w] {
                Mark::Open => {
                    let at = stack.iter().position(|&x| x == w).unwrap();
                    return Some(stack[at..].to_vec());
                }
                Mark::New => {
                    if let Some(c) = visit(w, keys, g, index, mark, stack) {
                        return Some(c);
                    }
                }
                Mark::Done => {}
            }
        }
        stack.pop();
        mark[v] = Mark::Done;
        None
    }
    for v in 0..keys.len() {
        if mark[v] == Mark::New {
            if let Some(c) = visit(v, &keys, g, &index, &mut mark, &mut stack) {
                return Some(c.iter().map(|&i| keys[i].join("/")).collect());
            }
        }
    }
    None
}

#[test]
fn the_shell_imports_downward_only() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let g = graph(&src);
    assert!(g.len() > 30, "{} files: not the shell's src?", g.len());
    assert!(
        g[&vec!["cli".to_string()]].contains(&vec!["registry".to_string()]),
        "the parser misses the imports of cli.rs"
    );
    if let Some(cycle) = find_cycle(&g) {
        panic!(
            "import circle among amb-rig's files: {} -> back to {}",
            cycle.join(" -> "),
            cycle[0]
        );
    }
}

#[test]
fn the_cycle_finder_finds_a_planted_cycle() {
    let m = |s: &str| s.split('/').map(String::from).collect::<Vec<_>>();
    let mut g = BTreeMap::new();
    g.insert(m("a"), BTreeSet::from([m("b")]));
    g.insert(m("b"), BTreeSet::from([m("c/d")]));
    g.insert(m("c/d"), BTreeSet::new());
    assert!(find_cycle(&g).is_none());
    g.get_mut(&m("c/d")).unwrap().insert(m("a"));
    assert_eq!(find_cycle(&g).unwrap().len(), 3);
    // the parser: groups, nested paths, super, comments
    let text = code(
        "use crate::{config::RigConfig, io};\nuse super::figure::Line;\n// crate::cli\nlet x = crate::rotor::run::f();",
    );
    let paths = named_paths(&m("output/plot"), &text);
    assert!(paths.contains(
        &m("config/RigConfig")
            .iter()
            .map(|s| s.to_string())
            .collect()
    ));
    assert!(paths.contains(&vec!["io".to_string()]));
    assert!(paths.contains(&m("output/figure")));
    assert!(paths.contains(&m("rotor/run/f")));
    assert!(!paths.iter().any(|p| p[0] == "cli"));
}

/// Non-blank lines of the `.rs` files under `dir`, outside `tests`,
/// `benches`, `examples`, `target` and hidden folders.
fn lines(dir: &Path) -> usize {
    let mut n = 0;
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        if p.is_dir() {
            if !matches!(
                name.as_str(),
                "tests" | "benches" | "examples" | "target" | "snapshots" | "data"
            ) && !name.starts_with('.')
            {
                n += lines(&p);
            }
        } else if name.ends_with(".rs") {
            n += std::fs::read_to_string(&p)
                .unwrap()
                .lines()
                .filter(|l| !l.trim().is_empty())
                .count();
        }
    }
    n
}

#[test]
fn the_shell_holds_at_most_30_percent_of_the_lines() {
    let rig = Path::new(env!("CARGO_MANIFEST_DIR"));
    let workspace = rig.parent().unwrap();
    let (shell, all) = (lines(rig), lines(workspace));
    let share = shell as f64 / all as f64;
    assert!(
        share <= 0.30,
        "amb-rig holds {shell} of {all} non-test lines ({:.1} %): new capabilities belong in a library crate",
        100.0 * share
    );
}
