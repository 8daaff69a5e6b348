//! The house rules, read from the core's sources: each top-level module of `src/` names only
//! modules below it (`crate::x` paths outside tests), within a folder no two files name each
//! other through `super::`, no file holds more than 800 lines before its tests and no
//! function more than 150. `shadow_dm/ARCHITECTURE.md`'s module graph is this order and names
//! every file there is.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The top-level modules, from the ground up: each may use only those before it.
const LAYERS: &[&str] = &[
    "geom",
    "model",
    "scene",
    "volumes",
    "order",
    "tiling",
    "reference",
    "cells",
    "mesh",
    "illum",
    "dm",
    "eval",
];

fn src() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// Every `.rs` file under `dir`, recursively.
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

/// The file's code before its test module, without line comments.
fn code(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    let body = match text.find("#[cfg(test)]\nmod tests") {
        Some(i) => &text[..i],
        None => match text.find("#[cfg(test)]\npub(super) mod tests") {
            Some(i) => &text[..i],
            None => &text,
        },
    };
    body.lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The names `prefix` is followed by in `code` (`crate::` -> `geom`, `dm`, ...).
fn names_after<'a>(code: &'a str, prefix: &str) -> Vec<&'a str> {
    code.match_indices(prefix)
        .map(|(i, _)| {
            let rest = &code[i + prefix.len()..];
            let end = rest
                .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
                .unwrap_or(rest.len());
            &rest[..end]
        })
        .collect()
}

#[test]
fn top_level_modules_use_only_those_below_them() {
    let root = src();
    let mut files = Vec::new();
    rust_files(&root, &mut files);
    let mut up: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for f in &files {
        let rel = f.strip_prefix(&root).unwrap();
        let top = rel
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_string_lossy();
        let top = top.trim_end_matches(".rs").to_string();
        let Some(level) = LAYERS.iter().position(|&m| m == top) else {
            assert!(
                top == "lib",
                "{} is in no layer: add it to LAYERS",
                rel.display()
            );
            continue;
        };
        for used in names_after(&code(f), "crate::") {
            if let Some(l) = LAYERS.iter().position(|&m| m == used)
                && l > level
            {
                up.entry(format!("{} ({})", top, rel.display()))
                    .or_default()
                    .push(used.to_string());
            }
        }
    }
    assert!(up.is_empty(), "modules that use one above them: {up:?}");
}

#[test]
fn files_of_a_folder_do_not_name_each_other_both_ways() {
    let root = src();
    for dir in std::fs::read_dir(&root).unwrap() {
        let dir = dir.unwrap().path();
        if !dir.is_dir() {
            continue;
        }
        let mut names: BTreeMap<String, Vec<String>> = BTreeMap::new();
        for e in std::fs::read_dir(&dir).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "rs") {
                let stem = p.file_stem().unwrap().to_string_lossy().to_string();
                let mut used: Vec<String> = names_after(&code(&p), "super::")
                    .into_iter()
                    .map(str::to_string)
                    .collect();
                used.sort();
                used.dedup();
                names.insert(stem, used);
            }
        }
        for (a, used) in &names {
            for b in used {
                let back = names.get(b).is_some_and(|u| u.contains(a));
                assert!(
                    !back || a == "mod" || b == "mod",
                    "{}: {a}.rs and {b}.rs name each other",
                    dir.display()
                );
            }
        }
    }
}

/// The longest a file may be before its tests, and a function.
const MAX_FILE_LINES: usize = 800;
const MAX_FN_LINES: usize = 150;

#[test]
fn no_file_or_function_is_too_long() {
    let root = src();
    let mut files = Vec::new();
    rust_files(&root, &mut files);
    let mut long = Vec::new();
    for f in &files {
        let body = code(f);
        let lines: Vec<&str> = body.lines().collect();
        if lines.len() > MAX_FILE_LINES {
            long.push(format!("{}: {} lines", f.display(), lines.len()));
        }
        // A function runs from its `fn` line to the first line at its indentation that
        // closes a brace.
        for (i, l) in lines.iter().enumerate() {
            let t = l.trim_start();
            let is_fn = ["fn ", "pub fn ", "pub(crate) fn ", "pub(super) fn "]
                .iter()
                .any(|p| t.starts_with(p));
            if !is_fn || t.ends_with(';') {
                continue;
            }
            let indent = l.len() - t.len();
            let end = lines[i + 1..]
                .iter()
                .position(|m| {
                    m.len() > indent && m[..indent].trim().is_empty() && &m[indent..] == "}"
                        || m.len() == indent + 1
                            && m.ends_with('}')
                            && m[..indent].trim().is_empty()
                })
                .map_or(lines.len(), |k| i + 1 + k);
            if end - i + 1 > MAX_FN_LINES {
                long.push(format!(
                    "{}:{}: {} ({} lines)",
                    f.display(),
                    i + 1,
                    t,
                    end - i + 1
                ));
            }
        }
    }
    assert!(long.is_empty(), "too long: {long:#?}");
}

/// The files `ARCHITECTURE.md`'s module graph names, as paths under `src/` (a folder's
/// children are indented two spaces under it; `order/bsp.rs` names a folder and its file).
fn graph_files() -> Vec<String> {
    let doc = std::fs::read_to_string(src().join("../ARCHITECTURE.md")).unwrap();
    let graph = doc
        .split("## Module graph")
        .nth(1)
        .expect("a module graph section");
    let block = graph
        .split("```")
        .nth(1)
        .expect("the graph in a code block");
    let mut stack: Vec<(usize, String)> = Vec::new();
    let mut files = Vec::new();
    for line in block.lines() {
        let depth = line.len() - line.trim_start().len();
        let Some(name) = line.split_whitespace().next() else {
            continue;
        };
        if !(name.ends_with('/') || name.ends_with(".rs")) {
            continue; // a description's continuation line
        }
        stack.retain(|(d, _)| *d < depth);
        let dir: String = stack.iter().map(|(_, n)| n.as_str()).collect();
        if name.ends_with('/') {
            stack.push((depth, name.to_string()));
        } else {
            files.push(format!("{dir}{name}"));
        }
    }
    files
}

#[test]
fn the_module_graph_names_every_file_and_only_files_that_exist() {
    let mut actual = Vec::new();
    rust_files(&src(), &mut actual);
    let actual: Vec<String> = actual
        .iter()
        .map(|p| {
            p.strip_prefix(src())
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/")
        })
        .collect();
    let named = graph_files();
    let missing: Vec<&String> = actual
        .iter()
        .filter(|f| !f.ends_with("mod.rs") && !named.contains(f))
        .collect();
    let stale: Vec<&String> = named.iter().filter(|f| !actual.contains(f)).collect();
    assert!(
        missing.is_empty(),
        "ARCHITECTURE.md's graph lacks {missing:?}"
    );
    assert!(
        stale.is_empty(),
        "ARCHITECTURE.md's graph names missing files {stale:?}"
    );
    let mut tops: Vec<&str> = Vec::new();
    for f in &named {
        let top = f.split('/').next().unwrap().trim_end_matches(".rs");
        if LAYERS.contains(&top) && tops.last() != Some(&top) {
            tops.push(top);
        }
    }
    assert_eq!(tops, LAYERS, "the graph's top-level order is the layers'");
}
