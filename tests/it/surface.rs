//! The library's public surface, read from the source and compared with the list below
//! (`SURFACE`): the test fails when an item is added to or removed from the API without the list
//! being changed with it.
//!
//! Public are: `src/lib.rs`'s own items (its `pub mod`s and `pub use`s), the front door
//! (`src/api.rs` and its files `src/api/*.rs`) and the model (`src/model/`). Every other module
//! is `pub(crate)` (`internal_modules!` in `src/lib.rs`), and no `pub use` lifts one of its
//! modules into the API. Each `pub` item (`fn` including methods, `struct`, `enum`, `trait`,
//! `const`, `static`, `type`, `mod`, and each name of a `pub use`) outside the files' test
//! modules counts once, as `file: kind name`. A type that the API re-exports from an inner module
//! brings its `pub` fields and the `pub fn`s of its inherent `impl` blocks, counted the same way
//! in the file that defines it.

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The files whose `pub` items are the API.
fn public_files() -> Vec<PathBuf> {
    let src = root().join("src");
    let mut files = vec![src.join("lib.rs"), src.join("api.rs")];
    for dir in ["api", "model"] {
        rust_files(&src.join(dir), &mut files);
    }
    files
}

/// The source before its test module, without `//` comments and without the body of
/// `internal_modules!` (whose modules are not public).
fn code(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    let text = text.find("#[cfg(test)]").map_or(text.as_str(), |i| &text[..i]);
    let lines: Vec<&str> = text.lines().map(|l| l.find("//").map_or(l, |i| &l[..i])).collect();
    let mut out = Vec::new();
    let mut in_macro = false;
    for l in lines {
        if l.starts_with("macro_rules! internal_modules") || l.starts_with("internal_modules!(") {
            in_macro = true;
        }
        if !in_macro {
            out.push(l);
        }
        if in_macro && (l.starts_with('}') || l.starts_with(");")) {
            in_macro = false;
        }
    }
    out.join("\n")
}

/// The names a `use` tree brings in: `a::{b, c::{d, e as f}}` → b, d, f.
fn use_names(tree: &str) -> Vec<String> {
    let tree = tree.trim();
    match tree.find('{') {
        Some(open) => {
            let inner = &tree[open + 1..tree.rfind('}').unwrap()];
            let (mut depth, mut start, mut names) = (0, 0, Vec::new());
            for (i, c) in inner.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        names.extend(use_names(&inner[start..i]));
                        start = i + 1;
                    }
                    _ => {}
                }
            }
            names.extend(use_names(&inner[start..]));
            names
        }
        None if tree.is_empty() => Vec::new(),
        None => {
            let last = tree.rsplit("::").next().unwrap();
            vec![last.rsplit(" as ").next().unwrap().trim().to_string()]
        }
    }
}

/// The text from `open` (a `{`) to its matching `}`, exclusive, skipping string literals.
fn block(text: &str, open: usize) -> &str {
    let (mut depth, mut in_str, mut prev) = (0usize, false, ' ');
    for (i, c) in text[open..].char_indices() {
        match c {
            '"' if prev != '\\' => in_str = !in_str,
            '{' if !in_str => depth += 1,
            '}' if !in_str => {
                depth -= 1;
                if depth == 0 {
                    return &text[open + 1..open + i];
                }
            }
            _ => {}
        }
        prev = c;
    }
    &text[open + 1..]
}

/// The items of `c` that are `pub` at its top level of nesting: `file: kind name`.
fn pub_items(rel: &str, c: &str, items: &mut Vec<String>) {
    let mut rest = c;
    while let Some(i) = rest.find("pub ") {
        let before = rest[..i].chars().last();
        // An item made `pub(crate)` without the feature `internal` is not in the API.
        let gated = rest[..i].trim_end().lines().last().is_some_and(|l| l.contains("visibility::make(pub(crate))"));
        rest = &rest[i + 4..];
        if gated || before.is_some_and(|b| b.is_alphanumeric() || b == '_' || b == '(') {
            continue;
        }
        let words: Vec<&str> = rest.split_whitespace().take(3).collect();
        let (kind, name_at) = match words.as_slice() {
            ["const", "fn", ..] | ["unsafe", "fn", ..] | ["async", "fn", ..] => ("fn", 2),
            [k @ ("fn" | "struct" | "enum" | "trait" | "const" | "static" | "type" | "mod"), ..] => (*k, 1),
            ["use", ..] => {
                let end = rest.find(';').unwrap();
                for n in use_names(&rest["use".len()..end]) {
                    items.push(format!("{rel}: use {n}"));
                }
                continue;
            }
            _ => continue,
        };
        let name: String = words[name_at].chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
        items.push(format!("{rel}: {kind} {name}"));
    }
}

/// Where `c` declares `pub struct NAME` or `pub enum NAME` (the whole word), after the name.
fn declaration(c: &str, name: &str) -> Option<usize> {
    ["pub struct ", "pub enum "].iter().find_map(|kw| {
        let decl = format!("{kw}{name}");
        c.match_indices(&decl)
            .map(|(i, _)| i + decl.len())
            .find(|&e| !c[e..].starts_with(|ch: char| ch.is_alphanumeric() || ch == '_'))
    })
}

/// The `pub` fields of the type `name` and the `pub fn`s of its inherent `impl` blocks in `c`.
fn members(rel: &str, c: &str, name: &str, items: &mut Vec<String>) {
    if let Some(end) = declaration(c, name) {
        let after = &c[end..];
        if let Some(open) = after.find('{').filter(|o| !after[..*o].contains(';')) {
            for l in block(after, open).lines() {
                if let Some(f) = l.trim().strip_prefix("pub ") {
                    let field: String = f.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
                    items.push(format!("{rel}: field {name}.{field}"));
                }
            }
        }
    }
    let mut rest = c;
    while let Some(i) = rest.find("\nimpl") {
        rest = &rest[i + 5..];
        let head = &rest[..rest.find('{').unwrap_or(rest.len())];
        let target = head.trim().trim_start_matches(|ch: char| ch != ' ' && head.trim().starts_with('<') && ch != '>');
        let ty: String =
            target.trim_start_matches('>').trim().chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
        if ty == name && !head.contains(" for ") {
            let body = block(rest, head.len());
            let mut methods = Vec::new();
            pub_items(rel, body, &mut methods);
            items.extend(methods.into_iter().map(|m| m.replacen(": fn ", &format!(": fn {name}::"), 1)));
        }
    }
}

/// Every public item of the API, as `file: kind name`.
fn surface() -> Vec<String> {
    let mut items = Vec::new();
    let mut defined = Vec::new();
    for f in public_files() {
        let rel = f.strip_prefix(root()).unwrap().display().to_string();
        pub_items(&rel, &code(&f), &mut items);
        defined.push(f);
    }
    // The types re-exported from inner modules, with their members.
    let mut inner = Vec::new();
    rust_files(&root().join("src"), &mut inner);
    // The faces (`commands`, `cli`) are never re-exported; their types may share a name.
    inner.retain(|f| {
        !defined.contains(f) && !f.starts_with(root().join("src/commands")) && !f.starts_with(root().join("src/cli"))
    });
    let public_code: String = defined.iter().map(|f| code(f)).collect();
    let reexported: Vec<String> = items
        .iter()
        .filter_map(|i| i.split_once(": use ").map(|(_, n)| n.to_string()))
        .filter(|n| n.starts_with(char::is_uppercase))
        .filter(|n| declaration(&public_code, n).is_none())
        .collect();
    for name in reexported {
        for f in &inner {
            let c = code(f);
            let rel = f.strip_prefix(root()).unwrap().display().to_string();
            members(&rel, &c, &name, &mut items);
        }
    }
    items.sort();
    items.dedup();
    items
}

#[test]
fn the_public_surface_is_the_list() {
    let found = surface();
    let listed: Vec<String> = SURFACE.lines().map(str::trim).filter(|l| !l.is_empty()).map(String::from).collect();
    let added: Vec<&String> = found.iter().filter(|i| !listed.contains(i)).collect();
    let removed: Vec<&String> = listed.iter().filter(|i| !found.contains(i)).collect();
    assert!(
        added.is_empty() && removed.is_empty(),
        "the public API changed: {} item(s) added {added:#?}, {} removed {removed:#?}.\n\
         If that is meant, replace SURFACE in tests/it/surface.rs with:\n{}",
        added.len(),
        removed.len(),
        found.join("\n")
    );
}

#[test]
fn only_the_front_door_and_the_model_are_public_modules() {
    let lib = code(&root().join("src/lib.rs"));
    let public_mods: Vec<&str> =
        lib.lines().filter_map(|l| l.trim().strip_prefix("pub mod ")).map(|m| m.trim_end_matches(';')).collect();
    assert_eq!(public_mods, ["model", "api"], "src/lib.rs declares other public modules");
    // No `pub use` re-exports a whole inner module (`pub use opt;`, `pub use crate::opt::*`).
    for f in public_files() {
        let c = code(&f);
        for (k, l) in c.lines().enumerate() {
            assert!(!l.contains("pub use") || !l.contains("::*"), "{}:{}: a glob re-export: {l}", f.display(), k + 1);
        }
    }
}

#[test]
fn the_reader_finds_items_methods_and_use_groups() {
    assert_eq!(use_names("api::{a, b::{c, d as e}, f}"), ["a", "c", "e", "f"]);
    assert_eq!(use_names(" crate::x::Y"), ["Y"]);
    let s = surface();
    assert!(s.contains(&"src/api.rs: fn solve".to_string()), "{s:?}");
    assert!(s.contains(&"src/lib.rs: use Solver".to_string()), "{s:?}");
    assert!(!s.iter().any(|i| i.ends_with(" commands") || i.ends_with(" opt")), "{s:?}");
}

/// The API, as [`surface`] reads it.
const SURFACE: &str = "
src/api.rs: fn calibrate
src/api.rs: fn design
src/api.rs: fn evaluate
src/api.rs: fn infeasibility
src/api.rs: fn objective
src/api.rs: fn parse_result
src/api.rs: fn performance
src/api.rs: fn reachable
src/api.rs: fn read
src/api.rs: fn read_result
src/api.rs: fn reason
src/api.rs: fn result
src/api.rs: fn sensitivity
src/api.rs: fn solve
src/api.rs: fn status
src/api.rs: fn status_reason
src/api.rs: fn sweep
src/api.rs: fn wall_time
src/api.rs: struct CalibrateOptions
src/api.rs: struct Conflict
src/api.rs: struct EvalOptions
src/api.rs: struct Evaluation
src/api.rs: struct GivenDesign
src/api.rs: struct LocalSensitivity
src/api.rs: struct Peak
src/api.rs: struct Reach
src/api.rs: struct RoundedDesign
src/api.rs: struct SensitivityOptions
src/api.rs: struct Solution
src/api.rs: struct SolveObjective
src/api.rs: struct SolveOptions
src/api.rs: struct SolveResult
src/api.rs: struct Sweep
src/api.rs: struct SweepLimit
src/api.rs: struct SweepOptions
src/api.rs: use AxisSpec
src/api.rs: use BundledProblem
src/api.rs: use Cell
src/api.rs: use CellOptions
src/api.rs: use CellPGo
src/api.rs: use Cells
src/api.rs: use CheckNumbers
src/api.rs: use ColumnEvaluation
src/api.rs: use ColumnField
src/api.rs: use ColumnOptions
src/api.rs: use CoverageFront
src/api.rs: use Crs
src/api.rs: use DEFAULT_CONFIDENCE
src/api.rs: use DEFAULT_SAMPLES
src/api.rs: use DEFAULT_SEED
src/api.rs: use DesignFile
src/api.rs: use FEASIBILITY_TOL
src/api.rs: use Frame
src/api.rs: use FrameColumn
src/api.rs: use FrameMap
src/api.rs: use FrameOptions
src/api.rs: use FrameShapes
src/api.rs: use FreeVariable
src/api.rs: use Goal
src/api.rs: use Limit
src/api.rs: use LimitCheck
src/api.rs: use LimitColumn
src/api.rs: use MAX_COLUMN_ROWS
src/api.rs: use MAX_SAMPLES
src/api.rs: use MapDesign
src/api.rs: use MapField
src/api.rs: use MapOptions
src/api.rs: use MapResult
src/api.rs: use MetricEntry
src/api.rs: use Metrics
src/api.rs: use ObjectiveSummary
src/api.rs: use Optimisation
src/api.rs: use P_GO_LEVEL
src/api.rs: use PaperCheck
src/api.rs: use PlaceMetricEntry
src/api.rs: use Reproduction
src/api.rs: use ReproductionSection
src/api.rs: use SlipColumn
src/api.rs: use Solver
src/api.rs: use Status
src/api.rs: use StatusReason
src/api.rs: use StopReason
src/api.rs: use UnitResult
src/api.rs: use VALUE_NAME
src/api.rs: use Validation
src/api.rs: use Warning
src/api.rs: use bundled_problems
src/api.rs: use check_confidence
src/api.rs: use column_field
src/api.rs: use column_fields
src/api.rs: use design_from_json
src/api.rs: use evaluate_columns
src/api.rs: use excerpt
src/api.rs: use frame_columns
src/api.rs: use map
src/api.rs: use map_frame
src/api.rs: use metric_by_name
src/api.rs: use metrics
src/api.rs: use optimisation
src/api.rs: use p_go_of_cells
src/api.rs: use parse_json_text
src/api.rs: use problem_file_schema
src/api.rs: use read_design
src/api.rs: use reproduce
src/api.rs: use row_scale
src/api.rs: use tidy
src/api.rs: use unknown_field_message
src/api.rs: use validate
src/api.rs: use write_bundled
src/api/bundled.rs: fn bundled_problems
src/api/bundled.rs: fn write_bundled
src/api/bundled.rs: struct BundledProblem
src/api/cells.rs: fn p_go_of_cells
src/api/cells.rs: struct CellOptions
src/api/cells.rs: struct CellPGo
src/api/columns.rs: const FEASIBILITY_TOL
src/api/columns.rs: const MAX_COLUMN_ROWS
src/api/columns.rs: enum SlipColumn
src/api/columns.rs: fn column_field
src/api/columns.rs: fn column_fields
src/api/columns.rs: fn evaluate_columns
src/api/columns.rs: fn metric_by_name
src/api/columns.rs: fn row_scale
src/api/columns.rs: fn unknown_field_message
src/api/columns.rs: struct ColumnEvaluation
src/api/columns.rs: struct ColumnField
src/api/columns.rs: struct ColumnOptions
src/api/columns.rs: struct LimitColumn
src/api/formulation.rs: enum Goal
src/api/formulation.rs: fn optimisation
src/api/formulation.rs: struct FreeVariable
src/api/formulation.rs: struct Limit
src/api/formulation.rs: struct ObjectiveSummary
src/api/formulation.rs: struct Optimisation
src/api/frame.rs: fn map_frame
src/api/frame.rs: struct FrameMap
src/api/frame.rs: struct FrameOptions
src/api/frame.rs: use Cell
src/api/frame.rs: use Cells
src/api/frame.rs: use Crs
src/api/frame.rs: use DEFAULT_SEED
src/api/frame.rs: use Frame
src/api/frame.rs: use FrameColumn
src/api/frame.rs: use FrameShapes
src/api/frame.rs: use MAX_SAMPLES
src/api/frame.rs: use P_GO_LEVEL
src/api/frame.rs: use UnitResult
src/api/frame.rs: use check_confidence
src/api/frame.rs: use frame_columns
src/api/inputs.rs: fn design_from_json
src/api/inputs.rs: fn parse_json_text
src/api/inputs.rs: fn problem_file_schema
src/api/inputs.rs: fn read_design
src/api/inputs.rs: use DesignFile
src/api/inputs.rs: use StopReason
src/api/inputs.rs: use VALUE_NAME
src/api/inputs.rs: use Validation
src/api/inputs.rs: use excerpt
src/api/inputs.rs: use tidy
src/api/inputs.rs: use validate
src/api/mapping.rs: fn map
src/api/mapping.rs: use AxisSpec
src/api/mapping.rs: use DEFAULT_CONFIDENCE
src/api/mapping.rs: use DEFAULT_SAMPLES
src/api/mapping.rs: use MapDesign
src/api/mapping.rs: use MapField
src/api/mapping.rs: use MapOptions
src/api/metrics.rs: fn metrics
src/api/metrics.rs: struct MetricEntry
src/api/metrics.rs: struct Metrics
src/api/metrics.rs: struct PlaceMetricEntry
src/api/reproduce.rs: fn reproduce
src/api/reproduce.rs: use CheckNumbers
src/api/reproduce.rs: use PaperCheck
src/api/reproduce.rs: use Reproduction
src/api/reproduce.rs: use ReproductionSection
src/api/solver.rs: fn new
src/api/solver.rs: fn options
src/api/solver.rs: fn progress
src/api/solver.rs: fn seed
src/api/solver.rs: fn solve
src/api/solver.rs: fn time_limit
src/api/solver.rs: struct Solver
src/calibrate/mod.rs: field Calibration.condition_number
src/calibrate/mod.rs: field Calibration.correlation
src/calibrate/mod.rs: field Calibration.data
src/calibrate/mod.rs: field Calibration.design
src/calibrate/mod.rs: field Calibration.dof
src/calibrate/mod.rs: field Calibration.dominant_rows
src/calibrate/mod.rs: field Calibration.held_correlation
src/calibrate/mod.rs: field Calibration.method
src/calibrate/mod.rs: field Calibration.model
src/calibrate/mod.rs: field Calibration.name
src/calibrate/mod.rs: field Calibration.no_effect
src/calibrate/mod.rs: field Calibration.notes
src/calibrate/mod.rs: field Calibration.parameters
src/calibrate/mod.rs: field Calibration.points
src/calibrate/mod.rs: field Calibration.quantities
src/calibrate/mod.rs: field Calibration.reference
src/calibrate/mod.rs: field Calibration.residual_variance
src/calibrate/mod.rs: field Calibration.residuals
src/calibrate/mod.rs: field Calibration.resistance
src/calibrate/mod.rs: field Calibration.rows
src/calibrate/mod.rs: field Calibration.schema_version
src/calibrate/mod.rs: field Calibration.selection
src/calibrate/mod.rs: field Calibration.ssr
src/calibrate/mod.rs: field Calibration.start_design
src/calibrate/mod.rs: field Calibration.start_terrain
src/calibrate/mod.rs: field Calibration.terrain
src/calibrate/mod.rs: field Calibration.tradeoff
src/calibrate/mod.rs: field Calibration.unused_columns
src/calibrate/mod.rs: field Calibration.variant
src/calibrate/mod.rs: field Calibration.verdict
src/calibrate/mod.rs: field Calibration.warnings
src/calibrate/mod.rs: field Calibration.weakest_direction
src/error.rs: fn Error::exit_code
src/error.rs: fn Error::message
src/error.rs: fn Error::model
src/error.rs: fn Error::parameter
src/error.rs: fn Error::renamed
src/gis.rs: fn Crs::is_lon_lat
src/gis.rs: fn Crs::label
src/gis.rs: fn Crs::of_epsg
src/gis.rs: fn Crs::of_flag
src/gis.rs: fn Crs::of_member
src/gis.rs: fn Crs::of_name
src/gis/frame.rs: field Frame.cells
src/gis/frame.rs: field Frame.names
src/gis/frame.rs: field Frame.rows
src/gis/frame.rs: field Frame.shapes
src/gis/frame.rs: field Frame.unit_field
src/gis/frame.rs: fn Cells::is_empty
src/gis/frame.rs: fn Cells::len
src/gis/frame.rs: fn Cells::number
src/lib.rs: mod api
src/lib.rs: mod model
src/lib.rs: use AxisSpec
src/lib.rs: use BundledProblem
src/lib.rs: use CalibrateOptions
src/lib.rs: use Calibration
src/lib.rs: use Cell
src/lib.rs: use CellOptions
src/lib.rs: use CellPGo
src/lib.rs: use Cells
src/lib.rs: use CheckNumbers
src/lib.rs: use ColumnEvaluation
src/lib.rs: use ColumnField
src/lib.rs: use ColumnOptions
src/lib.rs: use CoverageFront
src/lib.rs: use Crs
src/lib.rs: use DEFAULT_CONFIDENCE
src/lib.rs: use DEFAULT_SAMPLES
src/lib.rs: use DEFAULT_SEED
src/lib.rs: use DesignChoice
src/lib.rs: use DesignFile
src/lib.rs: use Error
src/lib.rs: use EvalOptions
src/lib.rs: use Evaluation
src/lib.rs: use FEASIBILITY_TOL
src/lib.rs: use Frame
src/lib.rs: use FrameColumn
src/lib.rs: use FrameMap
src/lib.rs: use FrameOptions
src/lib.rs: use FrameShapes
src/lib.rs: use FreeVariable
src/lib.rs: use Goal
src/lib.rs: use Limit
src/lib.rs: use LimitColumn
src/lib.rs: use MAX_COLUMN_ROWS
src/lib.rs: use MAX_SAMPLES
src/lib.rs: use MapDesign
src/lib.rs: use MapField
src/lib.rs: use MapOptions
src/lib.rs: use MapResult
src/lib.rs: use MetricEntry
src/lib.rs: use Metrics
src/lib.rs: use ObjectiveSummary
src/lib.rs: use Optimisation
src/lib.rs: use P_GO_LEVEL
src/lib.rs: use PaperCheck
src/lib.rs: use PlaceMetricEntry
src/lib.rs: use Problem
src/lib.rs: use Progress
src/lib.rs: use Quiet
src/lib.rs: use Reproduction
src/lib.rs: use ReproductionSection
src/lib.rs: use Result
src/lib.rs: use SCHEMA_VERSION
src/lib.rs: use SchemaVersion
src/lib.rs: use Sensitivity
src/lib.rs: use SensitivityOptions
src/lib.rs: use SlipColumn
src/lib.rs: use Solution
src/lib.rs: use SolveOptions
src/lib.rs: use SolveResult
src/lib.rs: use Solver
src/lib.rs: use Status
src/lib.rs: use StatusReason
src/lib.rs: use StopReason
src/lib.rs: use Sweep
src/lib.rs: use SweepOptions
src/lib.rs: use UnitResult
src/lib.rs: use VALUE_NAME
src/lib.rs: use Validation
src/lib.rs: use bundled_problems
src/lib.rs: use calibrate
src/lib.rs: use check_confidence
src/lib.rs: use cli_main
src/lib.rs: use column_field
src/lib.rs: use column_fields
src/lib.rs: use design_from_json
src/lib.rs: use evaluate
src/lib.rs: use evaluate_columns
src/lib.rs: use excerpt
src/lib.rs: use frame_columns
src/lib.rs: use map
src/lib.rs: use map_frame
src/lib.rs: use metric_by_name
src/lib.rs: use metrics
src/lib.rs: use optimisation
src/lib.rs: use p_go_of_cells
src/lib.rs: use parse_json_text
src/lib.rs: use parse_result
src/lib.rs: use problem_file_schema
src/lib.rs: use read_design
src/lib.rs: use read_result
src/lib.rs: use reproduce
src/lib.rs: use row_scale
src/lib.rs: use sensitivity
src/lib.rs: use solve
src/lib.rs: use sweep
src/lib.rs: use tidy
src/lib.rs: use unknown_field_message
src/lib.rs: use validate
src/lib.rs: use write_bundled
src/map.rs: field AxisSpec.field
src/map.rs: field AxisSpec.range
src/map.rs: field MapDesign.design
src/map.rs: field MapDesign.label
src/map.rs: field MapDesign.slip
src/map.rs: fn AxisSpec::field
src/map.rs: fn AxisSpec::parse
src/map.rs: fn MapField::get
src/map.rs: fn MapField::name
src/map.rs: fn MapField::parse
src/map.rs: fn MapField::range
src/map/result.rs: field MapResult.compared
src/map/result.rs: field MapResult.first
src/map/result.rs: field MapResult.go_rule
src/map/result.rs: field MapResult.model
src/map/result.rs: field MapResult.name
src/map/result.rs: field MapResult.samples
src/map/result.rs: field MapResult.schema_version
src/map/result.rs: field MapResult.seed
src/map/result.rs: field MapResult.x
src/map/result.rs: field MapResult.y
src/map/units.rs: field UnitResult.area_ha
src/map/units.rs: field UnitResult.broken_at_mean
src/map/units.rs: field UnitResult.go_at_mean
src/map/units.rs: field UnitResult.most_broken
src/map/units.rs: field UnitResult.most_broken_share
src/map/units.rs: field UnitResult.p_go
src/map/units.rs: field UnitResult.p_go_high
src/map/units.rs: field UnitResult.p_go_low
src/map/units.rs: field UnitResult.p_go_se
src/map/units.rs: field UnitResult.unit
src/mapping.rs: field MapOptions.confidence
src/mapping.rs: field MapOptions.crs
src/mapping.rs: field MapOptions.designs
src/mapping.rs: field MapOptions.samples
src/mapping.rs: field MapOptions.seed
src/mapping.rs: field MapOptions.unit_field
src/mapping.rs: field MapOptions.units
src/mapping.rs: field MapOptions.x
src/mapping.rs: field MapOptions.y
src/model/design.rs: const DEFAULT_LATERAL_RESISTANCE_COEFF
src/model/design.rs: const DESIGN_FIELDS
src/model/design.rs: const ROAD_WHEELS_RANGE
src/model/design.rs: const SPROCKET_TEETH_RANGE
src/model/design.rs: const SUPPORT_ROLLERS_RANGE
src/model/design.rs: const SUPPORT_ROLLER_DIAMETER_RANGE
src/model/design.rs: const TREAD_RANGE
src/model/design.rs: enum DesignError
src/model/design.rs: fn check
src/model/design.rs: fn field
src/model/design.rs: fn sprocket_diameter_from_teeth
src/model/design.rs: fn table6
src/model/design.rs: fn with_sprocket_resolved
src/model/design.rs: struct Design
src/model/design.rs: struct DesignField
src/model/design.rs: struct DesignSpec
src/model/error.rs: const METRES_HINT
src/model/error.rs: enum Bound
src/model/error.rs: enum ModelError
src/model/error.rs: fn check_range
src/model/error.rs: fn closed
src/model/error.rs: fn closed_open
src/model/error.rs: fn compact
src/model/error.rs: fn contains
src/model/error.rs: fn field
src/model/error.rs: fn key
src/model/error.rs: fn metres_hint
src/model/error.rs: fn name
src/model/error.rs: fn open
src/model/error.rs: fn open_closed
src/model/error.rs: struct Range
src/model/evaluation.rs: fn at
src/model/evaluation.rs: fn max_sinkage_m
src/model/evaluation.rs: fn new
src/model/evaluation.rs: fn traction
src/model/evaluation.rs: struct SlipFree
src/model/evaluation.rs: struct Traction
src/model/geometry.rs: fn arc_length_m
src/model/geometry.rs: fn contact_angle_cos
src/model/geometry.rs: fn contact_angle_rad
src/model/geometry.rs: fn idler_center_y_m
src/model/geometry.rs: fn max_road_wheels
src/model/geometry.rs: fn road_wheel_room_m
src/model/geometry.rs: fn road_wheel_spare_slots
src/model/geometry.rs: fn speed_fluctuation
src/model/geometry.rs: fn track_length_m
src/model/geometry.rs: fn trim_angle_rad
src/model/mod.rs: const METRICS
src/model/mod.rs: const SUGGEST_MAX_EDITS
src/model/mod.rs: enum Metric
src/model/mod.rs: fn check
src/model/mod.rs: fn evaluate
src/model/mod.rs: fn evaluate_unchecked
src/model/mod.rs: fn info
src/model/mod.rs: fn metric
src/model/mod.rs: fn metric_names
src/model/mod.rs: fn name
src/model/mod.rs: fn of
src/model/mod.rs: fn suggest_metric
src/model/mod.rs: fn suggest_name
src/model/mod.rs: fn unknown_metric_message
src/model/mod.rs: mod design
src/model/mod.rs: mod error
src/model/mod.rs: mod evaluation
src/model/mod.rs: mod geometry
src/model/mod.rs: mod power
src/model/mod.rs: mod resistance
src/model/mod.rs: mod sinkage
src/model/mod.rs: mod slip
src/model/mod.rs: mod terrain
src/model/mod.rs: mod thrust
src/model/mod.rs: mod variant
src/model/mod.rs: struct MetricInfo
src/model/mod.rs: struct Operating
src/model/mod.rs: struct Performance
src/model/mod.rs: struct UnknownMetric
src/model/mod.rs: use Bound
src/model/mod.rs: use Bulldozing
src/model/mod.rs: use Design
src/model/mod.rs: use InternalResistance
src/model/mod.rs: use ModelError
src/model/mod.rs: use Preset
src/model/mod.rs: use Range
src/model/mod.rs: use Reading
src/model/mod.rs: use ShearLaw
src/model/mod.rs: use SlipFree
src/model/mod.rs: use SlipResistance
src/model/mod.rs: use Terrain
src/model/mod.rs: use TerrainField
src/model/mod.rs: use Traction
src/model/mod.rs: use UnknownTerrainField
src/model/mod.rs: use VARIANT_PARAMETERS
src/model/mod.rs: use Variant
src/model/mod.rs: use preset
src/model/mod.rs: use presets
src/model/mod.rs: use sprocket_diameter_from_teeth
src/model/names.rs: fn excerpt
src/model/power.rs: fn drawbar_power_kw
src/model/power.rs: fn engine_power_kw
src/model/power.rs: fn normal_reaction_kn
src/model/power.rs: fn sprocket_power_kw
src/model/power.rs: fn sprocket_speed_rpm
src/model/power.rs: fn sprocket_torque_knm
src/model/power.rs: fn steerability_margin
src/model/power.rs: fn tractive_efficiency
src/model/power.rs: fn turning_resistance_knm
src/model/power.rs: struct TorqueInputs
src/model/resistance.rs: const G_M_S2
src/model/resistance.rs: fn bulldozing_kn
src/model/resistance.rs: fn compaction_kn
src/model/resistance.rs: fn compaction_work_kn_m
src/model/resistance.rs: fn internal_kn
src/model/resistance.rs: fn n_phi
src/model/resistance.rs: fn slip_resistance_kn
src/model/resistance.rs: fn slip_sinkage_m
src/model/resistance.rs: fn thrust_internal_kn
src/model/sinkage.rs: fn end_pressures_kpa
src/model/sinkage.rs: fn hydraulic_diameter_m
src/model/sinkage.rs: fn main_sinkage_m
src/model/sinkage.rs: fn mean_maximum_pressure_kpa
src/model/sinkage.rs: fn mean_pressure_kpa
src/model/sinkage.rs: fn road_wheel_sinkage_m
src/model/sinkage.rs: fn road_wheel_spacing_m
src/model/sinkage.rs: fn sinkage_m
src/model/slip.rs: fn arc_slip
src/model/slip.rs: fn arc_slip_bounded
src/model/slip.rs: fn literal_main_slip
src/model/slip.rs: fn new
src/model/slip.rs: fn slip
src/model/slip.rs: struct Arc
src/model/terrain.rs: const ALL
src/model/terrain.rs: const DESIGN_SHEAR_MODULUS_M
src/model/terrain.rs: enum ShearLaw
src/model/terrain.rs: enum TerrainField
src/model/terrain.rs: fn by_column
src/model/terrain.rs: fn by_name
src/model/terrain.rs: fn check
src/model/terrain.rs: fn column_names
src/model/terrain.rs: fn description
src/model/terrain.rs: fn get
src/model/terrain.rs: fn get_mut
src/model/terrain.rs: fn index
src/model/terrain.rs: fn name
src/model/terrain.rs: fn preset
src/model/terrain.rs: fn preset_names
src/model/terrain.rs: fn presets
src/model/terrain.rs: fn range
src/model/terrain.rs: fn unit
src/model/terrain.rs: fn unknown_terrain_field_message
src/model/terrain.rs: fn values
src/model/terrain.rs: fn with_values
src/model/terrain.rs: struct Preset
src/model/terrain.rs: struct Terrain
src/model/terrain.rs: struct UnknownTerrainField
src/model/thrust.rs: fn grouser_angle_rad
src/model/thrust.rs: fn mean_shear_ratio
src/model/thrust.rs: fn segment_thrust_kn
src/model/thrust.rs: fn shear_perimeter_m
src/model/variant.rs: const Default
src/model/variant.rs: const Literal
src/model/variant.rs: const RUNNING_GEAR_LOSS_RANGE
src/model/variant.rs: const SLIP_RESISTANCE_RANGE
src/model/variant.rs: const SLIP_SINKAGE_RANGE
src/model/variant.rs: const VARIANT_PARAMETERS
src/model/variant.rs: enum Bulldozing
src/model/variant.rs: enum InternalResistance
src/model/variant.rs: enum Reading
src/model/variant.rs: enum SlipResistance
src/model/variant.rs: fn check
src/model/variant.rs: fn describe
src/model/variant.rs: fn is_reading_only
src/model/variant.rs: fn name
src/model/variant.rs: fn parameter
src/model/variant.rs: fn parameter_index
src/model/variant.rs: fn parameter_mut
src/model/variant.rs: fn reading
src/model/variant.rs: fn uses
src/model/variant.rs: struct Variant
src/opt/given.rs: field LimitCheck.holds
src/opt/given.rs: field LimitCheck.lower
src/opt/given.rs: field LimitCheck.margin
src/opt/given.rs: field LimitCheck.name
src/opt/given.rs: field LimitCheck.unit
src/opt/given.rs: field LimitCheck.upper
src/opt/given.rs: field LimitCheck.value
src/opt/solution.rs: fn Status::word
src/opt/warnings.rs: field Warning.message
src/opt/warnings.rs: field Warning.name
src/opt/warnings.rs: field Warning.value
src/place/coverage.rs: field CoverageFront.confidence
src/place/coverage.rs: field CoverageFront.deterministic
src/place/coverage.rs: field CoverageFront.given
src/place/coverage.rs: field CoverageFront.name
src/place/coverage.rs: field CoverageFront.objective
src/place/coverage.rs: field CoverageFront.order
src/place/coverage.rs: field CoverageFront.points
src/place/coverage.rs: field CoverageFront.requirement
src/place/coverage.rs: field CoverageFront.schema_version
src/place/coverage.rs: field CoverageFront.sense
src/place/coverage.rs: field CoverageFront.unit
src/place/coverage.rs: field CoverageFront.work
src/problem/design_file.rs: field DesignFile.design
src/problem/design_file.rs: field DesignFile.file
src/problem/design_file.rs: field DesignFile.slip
src/problem/design_file.rs: fn Problem::with_design
src/problem/design_file.rs: fn Problem::with_design_of
src/problem/mod.rs: field Problem.design
src/problem/mod.rs: field Problem.file
src/problem/mod.rs: field Problem.name
src/problem/mod.rs: field Problem.notes
src/problem/mod.rs: field Problem.operating
src/problem/mod.rs: field Problem.preset
src/problem/mod.rs: field Problem.raw
src/problem/mod.rs: field Problem.terrain
src/problem/mod.rs: field Problem.variant
src/problem/mod.rs: fn Problem::from_json_str
src/problem/mod.rs: fn Problem::from_path
src/problem/mod.rs: fn Problem::from_value
src/problem/mod.rs: fn Problem::to_value
src/report/doc.rs: field Cell.broken
src/report/doc.rs: field Cell.text
src/report/doc.rs: fn Cell::broken
src/reproduce.rs: field CheckNumbers.difference
src/reproduce.rs: field CheckNumbers.paper
src/reproduce.rs: field CheckNumbers.reproduced
src/reproduce.rs: field CheckNumbers.tolerance
src/reproduce.rs: field CheckNumbers.trackopt
src/reproduce.rs: field PaperCheck.numbers
src/reproduce.rs: field PaperCheck.paper
src/reproduce.rs: field PaperCheck.quantity
src/reproduce.rs: field PaperCheck.trackopt
src/reproduce.rs: field PaperCheck.verdict
src/reproduce.rs: field Reproduction.schema_version
src/reproduce.rs: field Reproduction.sections
src/reproduce.rs: field ReproductionSection.checks
src/reproduce.rs: field ReproductionSection.intro
src/reproduce.rs: field ReproductionSection.title
src/reproduce.rs: fn Reproduction::checks
src/sensitivity/analyse.rs: field DesignChoice.design
src/sensitivity/analyse.rs: field DesignChoice.source
src/sensitivity/analyse.rs: field Sensitivity.accepted_chosen
src/sensitivity/analyse.rs: field Sensitivity.accepted_given
src/sensitivity/analyse.rs: field Sensitivity.design
src/sensitivity/analyse.rs: field Sensitivity.design_source
src/sensitivity/analyse.rs: field Sensitivity.distributions
src/sensitivity/analyse.rs: field Sensitivity.local
src/sensitivity/analyse.rs: field Sensitivity.metrics
src/sensitivity/analyse.rs: field Sensitivity.model_evaluations
src/sensitivity/analyse.rs: field Sensitivity.morris
src/sensitivity/analyse.rs: field Sensitivity.morris_trajectories
src/sensitivity/analyse.rs: field Sensitivity.name
src/sensitivity/analyse.rs: field Sensitivity.objective_field
src/sensitivity/analyse.rs: field Sensitivity.one_at_a_time
src/sensitivity/analyse.rs: field Sensitivity.reliability
src/sensitivity/analyse.rs: field Sensitivity.reliability_all_chosen
src/sensitivity/analyse.rs: field Sensitivity.reliability_all_given
src/sensitivity/analyse.rs: field Sensitivity.reliability_samples
src/sensitivity/analyse.rs: field Sensitivity.samples
src/sensitivity/analyse.rs: field Sensitivity.schema_version
src/sensitivity/analyse.rs: field Sensitivity.seed
src/sensitivity/analyse.rs: field Sensitivity.shadow_prices
src/sensitivity/analyse.rs: field Sensitivity.slip
src/sensitivity/analyse.rs: field Sensitivity.sobol
src/sensitivity/analyse.rs: field Sensitivity.sobol_sampling
src/sensitivity/analyse.rs: field Sensitivity.terrain_independent
src/sensitivity/analyse.rs: fn DesignChoice::from_file
src/validate.rs: field Validation.data
src/validate.rs: field Validation.drawbar_pull_paper
src/validate.rs: field Validation.drawbar_pull_trackopt
src/validate.rs: field Validation.model
src/validate.rs: field Validation.name
src/validate.rs: field Validation.resistance_trackopt_kn
src/validate.rs: field Validation.rows
src/validate.rs: field Validation.schema_version
src/validate.rs: field Validation.tractive_efficiency_paper
src/validate.rs: field Validation.tractive_efficiency_trackopt
src/version.rs: const CURRENT
src/version.rs: const UNVERSIONED
src/version.rs: field SchemaVersion.major
src/version.rs: field SchemaVersion.minor
src/version.rs: fn SchemaVersion::check_value
src/version.rs: fn SchemaVersion::parse
";
