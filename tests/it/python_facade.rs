//! The Python binding (python/src/lib.rs) uses only the library's public facade: the crate root's
//! re-exports, `trackopt::api` and `trackopt::model` (issue 34). A path into any other module
//! (`trackopt::map::…`, `trackopt::commands::…`) fails this test, naming the line.

use std::path::Path;

/// The modules below the root the binding may name.
const ALLOWED: [&str; 2] = ["api", "model"];

/// Every `trackopt::NAME::` in `text` whose NAME is a lower-case module not in [`ALLOWED`], with
/// its line number; `trackopt::{…}` groups (over several lines too) are checked item by item.
fn below_the_facade(text: &str) -> Vec<(usize, String)> {
    // The code without its comments, line breaks kept (for the line numbers).
    let code: String = text.lines().map(|l| l.split("//").next().unwrap_or_default()).collect::<Vec<_>>().join("\n");
    let line_of = |offset: usize| code[..offset].matches('\n').count() + 1;
    let mut out = Vec::new();
    for (at, _) in code.match_indices("trackopt::") {
        let rest = &code[at + "trackopt::".len()..];
        let name: String = rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
        let after = &rest[name.len()..];
        if name.is_empty() && after.starts_with('{') {
            // A group: each item that is itself a path (`x::y`) must start in an allowed module.
            let group = &after[1..after.find('}').unwrap_or(after.len())];
            for item in group.split(',').map(str::trim) {
                if let Some((module, _)) = item.split_once("::") {
                    if !ALLOWED.contains(&module) {
                        out.push((line_of(at), format!("trackopt::{{{module}::…}}")));
                    }
                }
            }
            continue;
        }
        let is_module = name.chars().next().is_some_and(|c| c.is_ascii_lowercase()) && after.starts_with("::");
        if is_module && !ALLOWED.contains(&name.as_str()) {
            out.push((line_of(at), format!("trackopt::{name}::")));
        }
    }
    out
}

#[test]
fn the_binding_uses_only_the_facade() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("python/src/lib.rs");
    let text = std::fs::read_to_string(&path).expect("python/src/lib.rs");
    let found = below_the_facade(&text);
    assert!(found.is_empty(), "python/src/lib.rs reaches below the facade: {found:?}");
}

#[test]
fn the_check_finds_a_path_below_the_facade() {
    let text = "use trackopt::map::GoRule;\nuse trackopt::{api::x, gis::Frame, Problem};\nlet a = trackopt::model::METRICS;\n\
                let b = trackopt::evaluate_columns(p);\n// trackopt::commands:: in a comment\nuse trackopt::{\n    Problem,\n    raster::X,\n};\n";
    assert_eq!(
        below_the_facade(text),
        vec![
            (1, "trackopt::map::".to_string()),
            (2, "trackopt::{gis::…}".to_string()),
            (6, "trackopt::{raster::…}".to_string())
        ]
    );
}
