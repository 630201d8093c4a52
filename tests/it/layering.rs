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
    // The model is at the bottom: it uses no other library module (leaf helpers such as `fd` may
    // sit beside it).
    assert!(graph["model"].is_empty(), "`model` uses {:?}", graph["model"]);
}

/// The library's layers, bottom first, as `src/lib.rs` lists them: each module uses only modules
/// listed before it.
const LAYERS: &[&str] = &[
    "model",
    "error",
    "tol",
    "fd",
    "io",
    "version",
    "geotiff",
    "progress",
    "table",
    "stats",
    "problem",
    "control",
    "data",
    "sweep",
    "gsa",
    "uncertainty",
    "opt",
    "map",
    "raster",
    "gis",
    "place",
    "mapping",
    "sensitivity",
    "validate",
    "reproduce",
    "calibrate",
    "report",
    "plot",
    "api",
    "commands",
];

#[test]
fn each_module_uses_only_the_layers_listed_before_it() {
    let lib = library();
    let listed: BTreeSet<&str> = LAYERS.iter().copied().collect();
    let modules: BTreeSet<&str> = lib.keys().map(String::as_str).collect();
    assert_eq!(listed, modules, "LAYERS and src/ disagree: list every top-level module once");
    let mut upward = Vec::new();
    for (k, m) in LAYERS.iter().enumerate() {
        for f in &lib[*m] {
            for d in crate_deps(&code(f)) {
                if let Some(j) = LAYERS.iter().position(|l| *l == d) {
                    if j > k {
                        upward.push(format!("{} uses `{d}`, listed above `{m}`", f.display()));
                    }
                }
            }
        }
    }
    assert!(upward.is_empty(), "a module uses a layer above it:\n{}", upward.join("\n"));
    // lib.rs documents the same order.
    let doc = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("src/lib.rs")).unwrap();
    // A module whose name a front-door function shares is linked as `mod@name`.
    let documented: Vec<&str> = doc
        .lines()
        .filter_map(|l| l.strip_prefix("//! - [`").or_else(|| l.strip_prefix("//! - `")))
        .filter_map(|l| l.split('`').next())
        .map(|name| name.strip_prefix("mod@").unwrap_or(name))
        .collect();
    assert_eq!(documented, LAYERS, "src/lib.rs lists the layers in another order");
}

/// The source before its `#[cfg(test)]` module (tests may use any module).
fn code_outside_tests(path: &Path) -> String {
    let c = code(path);
    c.find("#[cfg(test)]").map_or(c.clone(), |i| c[..i].to_string())
}

/// The sibling modules that a module of a folder uses (`super::x`, `crate::FOLDER::x`).
fn sibling_deps(code: &str, folder: &str, siblings: &BTreeSet<String>) -> BTreeSet<String> {
    let mut deps = BTreeSet::new();
    for prefix in ["super::".to_string(), format!("crate::{folder}::")] {
        let mut rest = code;
        while let Some(i) = rest.find(&prefix) {
            rest = &rest[i + prefix.len()..];
            let groups: Vec<&str> = match rest.strip_prefix('{') {
                Some(g) => g[..g.find('}').unwrap_or(g.len())].split(',').collect(),
                None => vec![rest],
            };
            for g in groups {
                if let Some(name) = first_segment(g).filter(|n| siblings.contains(n)) {
                    deps.insert(name);
                }
            }
        }
    }
    deps
}

#[test]
fn no_module_circle_inside_a_folder() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    for folder in ["opt", "model", "problem", "calibrate", "plot", "commands", "sensitivity"] {
        let dir = src.join(folder);
        let mut files = Vec::new();
        rust_files(&dir, &mut files);
        let name = |f: &PathBuf| f.file_stem().unwrap().to_string_lossy().into_owned();
        let siblings: BTreeSet<String> = files.iter().map(name).filter(|n| n != "mod").collect();
        let graph: BTreeMap<String, BTreeSet<String>> = files
            .iter()
            .filter(|f| name(f) != "mod")
            .map(|f| {
                let mut d = sibling_deps(&code_outside_tests(f), folder, &siblings);
                d.remove(&name(f));
                (name(f), d)
            })
            .collect();
        let mut done: BTreeSet<String> = BTreeSet::new();
        while let Some(next) = graph.keys().find(|m| !done.contains(*m) && graph[*m].iter().all(|d| done.contains(d))) {
            done.insert(next.clone());
        }
        let left: Vec<_> = graph.iter().filter(|(m, _)| !done.contains(*m)).collect();
        assert!(left.is_empty(), "module circle inside src/{folder}: {left:?}");
    }
}

#[test]
fn the_sibling_reader_finds_super_and_crate_paths() {
    let siblings: BTreeSet<String> = ["a", "b", "c"].iter().map(|s| s.to_string()).collect();
    let deps = sibling_deps("use super::{a::X, b};\nlet y = crate::opt::c::f();", "opt", &siblings);
    assert_eq!(deps.into_iter().collect::<Vec<_>>(), ["a", "b", "c"]);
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

/// Each `fn` in `text` with its name and its length in lines (the `fn` line to the closing brace).
/// Strings, character literals and comments are skipped when matching braces.
fn function_lengths(text: &str) -> Vec<(String, usize)> {
    let lines: Vec<&str> = text.lines().collect();
    let starts = lines.iter().enumerate().filter_map(|(i, l)| fn_name(l).map(|n| (i, n)));
    starts.filter_map(|(i, name)| body_end(&lines, i).map(|end| (name, end - i + 1))).collect()
}

/// The name of the function a line declares, if it does (`pub(crate) const unsafe fn name<…>(`).
fn fn_name(line: &str) -> Option<String> {
    let mut rest = line.trim_start();
    if rest.starts_with("//") {
        return None;
    }
    for word in ["pub(crate) ", "pub(super) ", "pub ", "const ", "async ", "unsafe ", "extern \"C\" "] {
        rest = rest.strip_prefix(word).unwrap_or(rest);
    }
    let name: String = rest.strip_prefix("fn ")?.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
    (!name.is_empty()).then_some(name)
}

/// The line of the brace closing the body opened after line `start`; `None` for a declaration
/// without a body (`fn f();` in a trait).
fn body_end(lines: &[&str], start: usize) -> Option<usize> {
    let (mut depth, mut parens, mut opened) = (0usize, 0usize, false);
    let mut block_comment = 0usize;
    // Inside a string literal: whether it is raw and how many `#` close it.
    let mut string: Option<(bool, usize)> = None;
    for (i, line) in lines.iter().enumerate().skip(start) {
        let c: Vec<char> = line.chars().collect();
        let mut k = 0;
        while k < c.len() {
            if let Some((raw, hashes)) = string {
                if !raw && c[k] == '\\' {
                    k += 2;
                    continue;
                }
                if c[k] == '"' && c.len() >= k + 1 + hashes && c[k + 1..k + 1 + hashes].iter().all(|&x| x == '#') {
                    string = None;
                    k += hashes;
                }
                k += 1;
                continue;
            }
            if block_comment > 0 {
                if c[k] == '*' && c.get(k + 1) == Some(&'/') {
                    block_comment -= 1;
                    k += 1;
                } else if c[k] == '/' && c.get(k + 1) == Some(&'*') {
                    block_comment += 1;
                    k += 1;
                }
                k += 1;
                continue;
            }
            match c[k] {
                '/' if c.get(k + 1) == Some(&'/') => break,
                '/' if c.get(k + 1) == Some(&'*') => {
                    block_comment += 1;
                    k += 1;
                }
                '"' => {
                    let hashes = c[..k].iter().rev().take_while(|&&x| x == '#').count();
                    let raw = k > hashes && c[k - hashes - 1] == 'r';
                    string = Some((raw, if raw { hashes } else { 0 }));
                }
                // A character literal ('x', '\n', '\u{..}'), not a lifetime ('a).
                '\'' if c.get(k + 1) == Some(&'\\') => {
                    k += 2;
                    while k < c.len() && c[k] != '\'' {
                        k += 1;
                    }
                }
                '\'' if c.get(k + 2) == Some(&'\'') => k += 2,
                '(' | '[' => parens += 1,
                ')' | ']' => parens = parens.saturating_sub(1),
                '{' => {
                    depth += 1;
                    opened = true;
                }
                '}' => {
                    depth = depth.saturating_sub(1);
                    if opened && depth == 0 {
                        return Some(i);
                    }
                }
                ';' if !opened && depth == 0 && parens == 0 => return None,
                _ => {}
            }
            k += 1;
        }
    }
    None
}

#[test]
fn no_function_in_src_exceeds_150_lines() {
    const LIMIT: usize = 150;
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    let mut long = Vec::new();
    for f in &files {
        let rel = f.strip_prefix(&src).unwrap().to_string_lossy().replace('\\', "/");
        for (name, len) in function_lengths(&std::fs::read_to_string(f).unwrap()) {
            // The model's straight-line pipeline reads as the paper's sequence of equations.
            if len > LIMIT && name != "evaluate_unchecked" {
                long.push(format!("src/{rel}: `{name}` is {len} lines"));
            }
        }
    }
    assert!(long.is_empty(), "over {LIMIT} lines: split into named steps:\n{}", long.join("\n"));
}

#[test]
fn the_function_measure_counts_bodies_and_skips_strings_and_comments() {
    let text = "fn a(x: [u8; 2]) {\n    let s = \"}\"; // }\n    let c = '}';\n    let r = r#\"{\"#;\n    let m = \"{\n\";\n}\nfn b<'x>(v: &'x str) -> &'x str { v }\n    fn c();\n";
    assert_eq!(function_lengths(text), [("a".to_string(), 7), ("b".to_string(), 1)]);
}

/// Lines of a file before its `#[cfg(test)]` module (the whole file when it has none).
fn lines_outside_tests(text: &str) -> usize {
    text.lines().take_while(|l| l.trim_start() != "#[cfg(test)]").count()
}

#[test]
fn no_file_in_src_holds_more_than_900_lines_outside_its_tests() {
    const LIMIT: usize = 900;
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    let long: Vec<String> = files
        .iter()
        .filter_map(|f| {
            let n = lines_outside_tests(&std::fs::read_to_string(f).unwrap());
            (n > LIMIT).then(|| format!("{}: {n} lines", f.strip_prefix(&src).unwrap().display()))
        })
        .collect();
    assert!(long.is_empty(), "over {LIMIT} lines outside the tests: split by job:\n{}", long.join("\n"));
}

#[test]
fn the_file_measure_stops_at_the_test_module() {
    assert_eq!(lines_outside_tests("a\nb\n#[cfg(test)]\nmod tests {}\n"), 2);
    assert_eq!(lines_outside_tests("a\nb\nc"), 3);
}

/// Every path named after `crate::`, with `use` groups expanded (`crate::a::{b::C, d as e}` →
/// `a::b::C`, `a::d`); a glob (`crate::a::*`) names its module (`a`).
fn crate_paths(code: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = code;
    while let Some(i) = rest.find("crate::") {
        let after = &rest[i + "crate::".len()..];
        let used = use_tree(after, &mut Vec::new(), &mut out);
        rest = &after[used..];
    }
    out
}

/// Reads one use tree (or expression path) at the start of `s` below `prefix` into `out`; returns
/// the bytes read.
fn use_tree(s: &str, prefix: &mut Vec<String>, out: &mut Vec<String>) -> usize {
    let depth = prefix.len();
    let mut i = 0;
    let skip_ws = |i: &mut usize| {
        while s[*i..].starts_with(char::is_whitespace) {
            *i += s[*i..].chars().next().unwrap().len_utf8();
        }
    };
    loop {
        skip_ws(&mut i);
        if s[i..].starts_with('{') {
            i += 1;
            loop {
                let read = use_tree(&s[i..], prefix, out);
                i += read;
                skip_ws(&mut i);
                if s[i..].starts_with(',') {
                    i += 1;
                    skip_ws(&mut i);
                }
                if s[i..].starts_with('}') || i >= s.len() {
                    i = (i + 1).min(s.len());
                    break;
                }
                if read == 0 {
                    // Not a use tree after all: step on.
                    i += s[i..].chars().next().map_or(1, char::len_utf8);
                }
            }
            prefix.truncate(depth);
            return i;
        }
        let name: String = s[i..].chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
        i += name.len();
        if name.is_empty() || name == "self" {
            // A glob names the module it is in.
            i += usize::from(name.is_empty() && s[i..].starts_with('*'));
            break;
        }
        prefix.push(name);
        if s[i..].starts_with("::") {
            i += 2;
        } else {
            break;
        }
    }
    // `x as y`: the alias names nothing new.
    let mut j = i;
    skip_ws(&mut j);
    if s[j..].starts_with("as ") {
        j += 3;
        skip_ws(&mut j);
        i = j + s[j..].chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').count();
    }
    out.push(prefix.join("::"));
    prefix.truncate(depth);
    i
}

/// What the drawing layers may use freely: the model's types (not its evaluation, see
/// [`RUNS_THE_MODEL`]), the problem, errors, formatting and writing, and each other.
const DRAWING_MAY_USE: &[&str] = &["model", "error", "tol", "io", "version", "table", "problem", "plot", "report"];

/// What the drawing layers may name from an analysis module: its result and spec types and the
/// constants of its grids, each a path from `crate::` (a longer path below one counts: a variant,
/// an associated item).
const DRAWN_RESULTS: &[&str] = &[
    "sweep::curves::Overlay",
    "sweep::curves::SlipCurve",
    "sweep::curves::SlipPeak",
    "sweep::curves::MAX_OVERLAID",
    "sweep::diameters::DiameterScan",
    "sweep::diameters::Refusal",
    "sweep::diameters::WheelScans",
    "sweep::diameters::DIAMETER_RANGE",
    "sweep::diameters::ENTRY_ANGLE_SLIPS",
    "sweep::size::SizeScan",
    "sweep::size::OwnOffset",
    "sweep::size::DEFAULT_WEIGHTS",
    "sweep::size::LENGTH_RANGE",
    "sweep::size::WIDTH_RANGE",
    "sensitivity::Tornado",
    "sensitivity::TornadoEnd",
    "sensitivity::TornadoRow",
    "opt::front::GridFront",
    "opt::front::FrontPoint",
    "opt::front::FOOTPRINT_STEP_M2",
    "opt::front::LENGTHS",
    "opt::front::MAX_GROUND_PRESSURE_KPA",
    "opt::front::MAX_SINKAGE_M",
    "opt::front::OFFSETS",
    "opt::front::WIDTHS",
    "opt::given::Given",
    "opt::reliability::Curve",
    "opt::solve::Optimum",
    "opt::solve::Status",
    "opt::spec::OptSpec",
    "opt::spec::Sense",
    "validate::ModelCurve",
    "validate::Scores",
    "validate::Validation",
    "calibrate::Calibration",
    "calibrate::FitCurves",
    "calibrate::Point",
    "calibrate::QuantityFit",
    "calibrate::CONDITION_WARNING",
    "calibrate::CORRELATION_WARNING",
    "calibrate::multistart::SCREEN_ROWS",
    "calibrate::spec::Quantity",
    "calibrate::spec::QUANTITIES",
    "map::Axis",
    "map::GoRule",
    "map::MapCell",
    "map::MapDesign",
    "map::MapField",
    "map::Summary",
    "map::UnitResult",
    "place::CoverageFront",
    "gis::AreaSource",
    "gis::Crs",
    "stats::ErrorStats",
];

/// An identifier that runs the model: `evaluate`, `evaluate_unchecked`, `evaluate_at`, … (a
/// function of the model or a method such as `SlipPoint::evaluate`).
const RUNS_THE_MODEL: &str = "evaluate";

/// Why a file of the drawing layers computes: each path it names that is neither of
/// [`DRAWING_MAY_USE`] nor one of [`DRAWN_RESULTS`], and each identifier that runs the model.
fn computes(code: &str) -> Vec<String> {
    let mut why = Vec::new();
    for path in crate_paths(code) {
        let top = path.split("::").next().unwrap_or("");
        let result = DRAWN_RESULTS.iter().any(|r| path == *r || path.starts_with(&format!("{r}::")));
        if !DRAWING_MAY_USE.contains(&top) && !result {
            why.push(format!("names `crate::{path}`"));
        }
    }
    let idents = code.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'));
    for id in idents.filter(|w| *w == RUNS_THE_MODEL || w.starts_with(&format!("{RUNS_THE_MODEL}_"))) {
        why.push(format!("calls `{id}`"));
    }
    why
}

#[test]
fn figures_and_reports_draw_results_and_compute_none() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    for dir in ["plot", "report"] {
        rust_files(&src.join(dir), &mut files);
    }
    files.sort();
    assert!(files.len() > 10, "{files:?}");
    let found: Vec<String> = files
        .iter()
        .flat_map(|f| {
            let rel = f.strip_prefix(&src).unwrap().display().to_string();
            computes(&code_outside_tests(f)).into_iter().map(move |w| format!("src/{rel} {w}"))
        })
        .collect();
    assert!(
        found.is_empty(),
        "src/plot and src/report draw results computed in the analysis layers (sweep, sensitivity, opt, \
         validate, calibrate, …) and run no model; name the result type in DRAWN_RESULTS, or move the \
         computation down:\n{}",
        found.join("\n")
    );
}

#[test]
fn the_path_reader_expands_use_trees_and_finds_model_runs() {
    let code = "use crate::{sweep::{curves::{Overlay, slip_curves as s}, self}, model::*};\n\
                let p = crate::opt::spec::Sense::Maximize;\nlet x = evaluate_unchecked(d);";
    assert_eq!(
        crate_paths(code),
        ["sweep::curves::Overlay", "sweep::curves::slip_curves", "sweep", "model", "opt::spec::Sense::Maximize"]
    );
    assert_eq!(
        computes(code),
        ["names `crate::sweep::curves::slip_curves`", "names `crate::sweep`", "calls `evaluate_unchecked`"]
    );
    assert!(computes("use crate::sensitivity::{Tornado, TornadoEnd};\nlet e = t.evaluated;").is_empty());
}
