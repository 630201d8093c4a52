//! The crate's dependency direction, read from the source: no cycle between the library's
//! top-level modules, no library module that imports `commands`, and clap and indicatif only in
//! the binary (`src/main.rs`, `src/cli/`).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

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

/// The source without `//` comments (doc links name modules without depending on them).
fn code(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines().map(|l| l.find("//").map_or(l, |i| &l[..i])).collect::<Vec<_>>().join("\n")
}

/// Every top-level module named after `crate::` (in paths and in `use crate::{a, b::c}` groups).
fn crate_deps(code: &str) -> BTreeSet<String> {
    let mut deps = BTreeSet::new();
    let mut rest = code;
    while let Some(i) = rest.find("crate::") {
        rest = &rest[i + "crate::".len()..];
        if let Some(group) = rest.strip_prefix('{') {
            // A `use crate::{…}` group: the first path segment of each top-level item.
            let (mut depth, mut item, mut end) = (0usize, String::new(), group.len());
            for (k, ch) in group.char_indices() {
                match ch {
                    '{' => depth += 1,
                    '}' if depth == 0 => {
                        end = k;
                        break;
                    }
                    '}' => depth -= 1,
                    _ => {}
                }
                if ch == ',' && depth == 0 {
                    deps.extend(first_segment(&item));
                    item.clear();
                } else {
                    item.push(ch);
                }
            }
            deps.extend(first_segment(&item));
            rest = &group[end..];
        } else {
            deps.extend(first_segment(rest));
        }
    }
    deps
}

fn first_segment(s: &str) -> Option<String> {
    let name: String = s.trim_start().chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
    (!name.is_empty() && name.chars().next().unwrap().is_ascii_lowercase()).then_some(name)
}

/// Library files (not the binary) by their top-level module.
fn library() -> BTreeMap<String, Vec<PathBuf>> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut by_module: BTreeMap<String, Vec<PathBuf>> = BTreeMap::new();
    for f in files {
        let rel = f.strip_prefix(&src).unwrap();
        let top = rel.components().next().unwrap().as_os_str().to_string_lossy().trim_end_matches(".rs").to_string();
        if top == "main" || top == "cli" || top == "lib" {
            continue;
        }
        by_module.entry(top).or_default().push(f);
    }
    by_module
}

#[test]
fn library_modules_form_no_cycle() {
    let lib = library();
    assert!(lib.contains_key("model") && lib.contains_key("commands"), "{:?}", lib.keys());
    let graph: BTreeMap<String, BTreeSet<String>> = lib
        .iter()
        .map(|(m, files)| {
            let deps = files.iter().flat_map(|f| crate_deps(&code(f))).filter(|d| d != m && lib.contains_key(d));
            (m.clone(), deps.collect())
        })
        .collect();
    // Peel off modules whose dependencies are all peeled: what remains holds a cycle.
    let mut done: BTreeSet<String> = BTreeSet::new();
    let mut order = Vec::new();
    while let Some(next) = graph.keys().find(|m| !done.contains(*m) && graph[*m].iter().all(|d| done.contains(d))) {
        done.insert(next.clone());
        order.push(next.clone());
    }
    let left: Vec<_> = graph.iter().filter(|(m, _)| !done.contains(*m)).collect();
    assert!(left.is_empty(), "module cycle among {left:?} (acyclic order so far: {order:?})");
    assert_eq!(order.first().map(String::as_str), Some("model"), "{order:?}");
}

#[test]
fn no_library_module_imports_commands_clap_or_indicatif() {
    for (m, files) in library() {
        for f in files {
            let c = code(&f);
            if m != "commands" {
                assert!(!crate_deps(&c).contains("commands"), "{} imports `commands`", f.display());
            }
            for dep in ["clap", "indicatif"] {
                assert!(!c.contains(&format!("{dep}::")), "{} uses {dep}: only the binary may", f.display());
            }
        }
    }
}

#[test]
fn the_dependency_reader_reads_use_groups() {
    let deps = crate_deps("use crate::{error::Result, model::{a, b}, Error};\nlet x = crate::tol::X;");
    assert_eq!(deps.into_iter().collect::<Vec<_>>(), ["error", "model", "tol"]);
}
