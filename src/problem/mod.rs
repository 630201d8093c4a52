//! Problem files: the JSON a user writes, parsed in two steps (like ripgrep's arguments).
//!
//! 1. [`ProblemFile`] ([`schema`]) mirrors the JSON and only validates its shape: unknown fields are errors
//!    that list the valid names, malformed JSON reports line and column, and a wrong type or an
//!    out-of-range number names the field by its path (`design.weight_kn`).
//! 2. [`Problem`] is the checked, resolved problem the commands act on: terrain presets and
//!    overrides applied, the sprocket resolved, every value inside the model's domain
//!    ([`resolve`]: the file's forms to the model's values).

pub mod design_file;
pub mod resolve;
pub mod schema;

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::io::{parse_json, read_text};
use crate::model::design::Design;
use crate::model::terrain::{preset, preset_names, Preset, Terrain};
use crate::model::{Operating, Variant};
pub use design_file::{design_from_value, read_design_file, DesignFile};
pub use resolve::SpecError;
pub use schema::*;

/// A checked problem, ready to evaluate.
#[derive(Clone, Debug)]
pub struct Problem {
    /// Where the problem was read from (for error messages and relative paths).
    pub file: PathBuf,
    pub name: String,
    pub notes: String,
    pub variant: Variant,
    pub terrain: Terrain,
    /// The preset the terrain started from, if any (its SDs serve uncertainty work).
    pub preset: Option<Preset>,
    pub design: Design,
    pub operating: Operating,
    /// The raw file, for the sections other commands read (solver, sensitivity, …). Its type is
    /// the crate's own: a user reads it as JSON ([`Problem::to_value`]).
    #[cfg(feature = "internal")]
    pub raw: ProblemFile,
    #[cfg(not(feature = "internal"))]
    pub(crate) raw: ProblemFile,
}

/// How a problem read from standard input is named; its folder is the current one.
pub const STDIN_NAME: &str = "<stdin>";

/// How a problem parsed from a string ([`Problem::from_json_str`]) is named.
pub const STRING_NAME: &str = "<string>";

/// How a problem given as a JSON value ([`Problem::from_value`]) is named.
pub const VALUE_NAME: &str = "<value>";

/// Default working slip when a problem file gives none.
pub const DEFAULT_SLIP: f64 = 0.10;

impl Problem {
    /// Reads and checks a problem file: the library's way in (errors carry the file, line and
    /// column, and the field's path).
    ///
    /// ```
    /// let p = trackopt::Problem::from_path("problems/sepang-table6.json").unwrap();
    /// assert_eq!(p.name, "sepang-table6");
    /// let e = trackopt::Problem::from_path("no-such.json").unwrap_err();
    /// assert_eq!(e.exit_code(), 2);
    /// ```
    pub fn from_path(path: impl AsRef<Path>) -> Result<Problem> {
        Problem::from_file(path.as_ref())
    }

    /// Parses and checks problem JSON held in a string, named `<string>` in messages; relative
    /// paths inside it resolve against the current folder.
    pub fn from_json_str(text: &str) -> Result<Problem> {
        Problem::from_json(text, Path::new(STRING_NAME))
    }

    /// Checks a problem given as a JSON value (a notebook's dict), named `<value>` in messages;
    /// relative paths inside it resolve against the current folder. Errors name the field's path;
    /// their line and column count in the value's pretty-printed JSON.
    pub fn from_value(value: &serde_json::Value) -> Result<Problem> {
        let text = serde_json::to_string_pretty(value).expect("a JSON value serialises");
        Problem::from_json(&text, Path::new(VALUE_NAME))
    }

    /// The problem file as read, as a JSON value: the sections as given, no default filled in
    /// (the inverse of [`Problem::from_value`] for a problem read from a value).
    pub fn to_value(&self) -> serde_json::Value {
        serde_json::to_value(&self.raw).expect("a problem file serialises")
    }

    /// Reads and checks a problem file.
    #[cfg_attr(not(feature = "internal"), visibility::make(pub(crate)))]
    pub fn from_file(path: &Path) -> Result<Problem> {
        let text = read_text(path)?;
        Problem::from_json(&text, path)
    }

    /// Reads a problem named on the command line: a file, or `-` for standard input. A problem
    /// read from standard input is named `<stdin>` in messages, and the relative paths inside it
    /// (`terrain.file`, `validation.data`, `calibrate.data`) resolve against the current folder.
    #[cfg_attr(not(feature = "internal"), visibility::make(pub(crate)))]
    pub fn from_arg(path: &Path) -> Result<Problem> {
        if path != Path::new("-") {
            return Problem::from_file(path);
        }
        let name = Path::new(STDIN_NAME);
        let mut text = String::new();
        std::io::Read::read_to_string(&mut std::io::stdin().lock(), &mut text)
            .map_err(|source| Error::Read { path: name.to_path_buf(), source })?;
        Problem::from_json(&text, name)
    }

    /// Parses and checks problem JSON; `file` names it in errors and anchors relative paths. An
    /// HTML report of trackopt (text starting with `<`) gives the problem it embeds
    /// (`<script type="application/json" id="trackopt-problem">`); errors then count lines and
    /// columns in the HTML file.
    #[cfg_attr(not(feature = "internal"), visibility::make(pub(crate)))]
    pub fn from_json(text: &str, file: &Path) -> Result<Problem> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let json = match text.trim_start().starts_with('<') {
            true => embedded_json(text, file)?,
            false => std::borrow::Cow::Borrowed(text),
        };
        let raw: ProblemFile = parse_json(&json, file)?;
        // Shape-valid, so this second parse cannot fail; it walks every string of the file.
        if let Ok(value) = serde_json::from_str::<serde_json::Value>(&json) {
            refuse_control_chars(&value, "", file)?;
        }
        Problem::from_raw(raw, file)
    }

    /// Checks a shape-valid problem file.
    #[cfg_attr(not(feature = "internal"), visibility::make(pub(crate)))]
    pub fn from_raw(raw: ProblemFile, file: &Path) -> Result<Problem> {
        let (terrain, preset) = resolve_terrain(&raw.terrain, file)?;
        terrain.check().map_err(|e| Error::model(file, e))?;
        let design = Design::try_from(&raw.design).map_err(|e| e.in_file(file))?;
        let operating = Operating { slip: raw.operating.as_ref().and_then(|o| o.slip).unwrap_or(DEFAULT_SLIP) };
        operating.check().map_err(|e| Error::model(file, e))?;
        reliability_settings(&raw, file)?;
        Ok(Problem {
            file: file.to_path_buf(),
            // A name from the file name: any control character in it escaped (crate::error::printable).
            name: raw.name.clone().unwrap_or_else(|| {
                file.file_stem().map(|s| crate::error::printable(&s.to_string_lossy()).into_owned()).unwrap_or_default()
            }),
            notes: raw.notes.as_ref().map(Notes::text).unwrap_or_default(),
            variant: raw.model.unwrap_or_default(),
            terrain,
            preset,
            design,
            operating,
            raw,
        })
    }

    /// A path given in the problem file, resolved against the file's folder.
    #[cfg_attr(not(feature = "internal"), visibility::make(pub(crate)))]
    pub fn relative_path(&self, p: &str) -> PathBuf {
        relative_to(&self.file, p)
    }
}

/// Refuses a control character (NUL, BEL, ESC, DEL, C1) in any string of a problem file, naming
/// the field: the strings reach reports, figures (an SVG with one is not well-formed) and the
/// terminal. `notes` may hold line breaks and tabs.
fn refuse_control_chars(value: &serde_json::Value, path: &str, file: &Path) -> Result<()> {
    use serde_json::Value;
    let join = |key: &str| if path.is_empty() { key.to_owned() } else { format!("{path}.{key}") };
    match value {
        Value::String(s) => {
            let text = path == "notes" || path.starts_with("notes[");
            if let Some(c) = s.chars().find(|&c| c.is_control() && !(text && (c == '\n' || c == '\t'))) {
                return Err(Error::input(
                    file,
                    path,
                    format!(
                        "contains the control character U+{:04X}; text is printed in reports, figures and on the \
                         terminal: remove it",
                        c as u32
                    ),
                ));
            }
        }
        Value::Array(a) => {
            for (i, v) in a.iter().enumerate() {
                refuse_control_chars(v, &format!("{path}[{i}]"), file)?;
            }
        }
        Value::Object(m) => {
            for (k, v) in m {
                let key = join(k);
                if crate::error::control_char(k).is_some() {
                    return Err(Error::input(file, &key, "a key with a control character"));
                }
                refuse_control_chars(v, &key, file)?;
            }
        }
        _ => {}
    }
    Ok(())
}

/// The JSON of the problem an HTML report embeds, with the text before it blanked (newlines
/// kept), so that line and column of a JSON error count in the HTML file. The report must hold
/// exactly one embedded problem outside HTML comments (`<!-- … -->`): a block inside a comment is
/// not one, and two or more are refused, never one picked.
fn embedded_json<'a>(html: &'a str, file: &Path) -> Result<std::borrow::Cow<'a, str>> {
    const OPEN: &str = r#"<script type="application/json" id="trackopt-problem">"#;
    // The HTML with every comment blanked byte for byte (newlines kept): positions still count.
    let mut live = String::with_capacity(html.len());
    let mut rest = html;
    while let Some(k) = rest.find("<!--") {
        live.push_str(&rest[..k]);
        let end = rest[k + 4..].find("-->").map_or(rest.len(), |e| k + 4 + e + 3);
        for c in rest[k..end].chars() {
            match c {
                '\n' => live.push('\n'),
                _ => live.extend(std::iter::repeat_n(' ', c.len_utf8())),
            }
        }
        rest = &rest[end..];
    }
    live.push_str(rest);
    let found: Vec<usize> = live.match_indices(OPEN).map(|(k, _)| k).collect();
    let start = match found.as_slice() {
        [] => {
            return Err(Error::Argument(format!(
                "{}: an HTML file without an embedded trackopt problem (a `{OPEN}` element outside comments); give a \
                 problem file, or a report.html written by `trackopt solve --out`",
                file.display()
            )))
        }
        [k] => k + OPEN.len(),
        many => {
            return Err(Error::Argument(format!(
                "{}: {} embedded trackopt problems (`{OPEN}` elements outside comments); a report.html written by \
                 `trackopt solve --out` holds exactly one",
                file.display(),
                many.len()
            )))
        }
    };
    let end = live[start..].find("</script>").map(|k| start + k).ok_or_else(|| {
        Error::Argument(format!("{}: the embedded trackopt problem has no closing `</script>`", file.display()))
    })?;
    let blank: String = html[..start].chars().map(|c| if c == '\n' { '\n' } else { ' ' }).collect();
    Ok(std::borrow::Cow::Owned(blank + &html[start..end]))
}

/// Resolves `p` against the folder of `file`.
pub fn relative_to(file: &Path, p: &str) -> PathBuf {
    let p = Path::new(p);
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        file.parent().unwrap_or_else(|| Path::new(".")).join(p)
    }
}

fn unknown_preset(file: &Path, field: &str, name: &str) -> Error {
    Error::input(file, field, format!("unknown terrain preset `{name}`; valid presets: {}", preset_names().join(", ")))
}

/// Applies a terrain spec: preset or file first, then overrides ([`TerrainFields::over`]); or all
/// fields. Not yet checked against the model's domain ([`Problem::from_raw`] checks the result).
pub fn resolve_terrain(spec: &TerrainSpec, file: &Path) -> Result<(Terrain, Option<Preset>)> {
    let fields = match spec {
        TerrainSpec::Preset(name) => {
            let p = preset(name).ok_or_else(|| unknown_preset(file, "terrain", name))?;
            return Ok((p.terrain, Some(p)));
        }
        TerrainSpec::Fields(f) => f,
    };
    if fields.preset.is_some() && fields.file.is_some() {
        return Err(Error::input(file, "terrain", "give `preset` or `file`, not both"));
    }
    let (base, base_preset) = if let Some(name) = &fields.preset {
        let p = preset(name).ok_or_else(|| unknown_preset(file, "terrain.preset", name))?;
        (Some(p.terrain), Some(p))
    } else if let Some(f) = &fields.file {
        let path = relative_to(file, f);
        let text = read_text(&path)?;
        let inner: TerrainFields = parse_json(&text, &path)?;
        if inner.file.is_some() {
            return Err(Error::input(&path, "file", "a terrain file cannot name another terrain file"));
        }
        let (t, p) = resolve_terrain(&TerrainSpec::Fields(inner), &path)?;
        (Some(t), p)
    } else {
        (None, None)
    };
    let t = fields.over(base.as_ref()).map_err(|e| e.in_file(file))?;
    Ok((t, base_preset))
}

/// Default number of SAA terrain draws of a `reliability` section.
pub const DEFAULT_RELIABILITY_SAMPLES: usize = 20_000;
/// Default seed of the SAA draws.
pub const DEFAULT_RELIABILITY_SEED: u64 = 1;
/// Default number of verification draws.
pub const DEFAULT_VERIFY_SAMPLES: usize = 200_000;
/// Fewest expected failures N·(1 − target) a sample size must give.
pub const MIN_EXPECTED_FAILURES: f64 = 20.0;
/// Most SAA draws (kept in memory for the whole solve).
pub const MAX_SAA_SAMPLES: usize = 1 << 21;
/// Most verification draws (as many as `gsa::reliability` accepts).
pub const MAX_VERIFY_SAMPLES: usize = 1 << 24;

/// The checked `reliability` section, defaults filled in.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct ReliabilitySettings {
    pub target: f64,
    pub samples: usize,
    pub seed: u64,
    pub verify_samples: usize,
    /// Confidence level of the verified probability's Wilson interval (`reliability.confidence`).
    pub confidence: f64,
}

/// The default `reliability.confidence`.
pub const DEFAULT_RELIABILITY_CONFIDENCE: f64 = 0.95;

impl ReliabilitySettings {
    /// Seed of the verification draws.
    pub fn verify_seed(&self) -> u64 {
        self.seed.wrapping_add(1)
    }
    /// The level the SAA enforces first: the target plus two standard errors of its estimate.
    pub fn saa_level(&self) -> f64 {
        let b = self.target;
        (b + 2.0 * (b * (1.0 - b) / self.samples as f64).sqrt()).min(self.max_level())
    }
    /// The highest level the SAA can enforce: 20 allowed exceedances of the N draws.
    pub fn max_level(&self) -> f64 {
        1.0 - MIN_EXPECTED_FAILURES / self.samples as f64
    }
}

/// Checks a problem file's `reliability` section: `None` when there is none.
pub fn reliability_settings(raw: &ProblemFile, file: &Path) -> Result<Option<ReliabilitySettings>> {
    let Some(r) = &raw.reliability else { return Ok(None) };
    if raw.variables.as_ref().is_none_or(|v| v.is_empty()) {
        return Err(Error::input(
            file,
            "reliability",
            "a reliability section needs `variables` to choose a design from; this problem has none",
        ));
    }
    let t = r.target;
    if !(t.is_finite() && t > 0.0 && t < 1.0) {
        return Err(Error::input(
            file,
            "reliability.target",
            format!("reliability.target = {t} is outside the allowed range (0, 1)"),
        ));
    }
    let samples = r.samples.unwrap_or(DEFAULT_RELIABILITY_SAMPLES);
    let verify_samples = r.verify_samples.unwrap_or(DEFAULT_VERIFY_SAMPLES);
    let need = (MIN_EXPECTED_FAILURES / (1.0 - t)).ceil();
    for (name, n, max) in [
        ("reliability.samples", samples, MAX_SAA_SAMPLES),
        ("reliability.verify_samples", verify_samples, MAX_VERIFY_SAMPLES),
    ] {
        if (n as f64) < need || n > max {
            return Err(Error::input(
                file,
                name,
                format!(
                    "{name} = {n} is outside the allowed range [{need}, {max}]: the target {t} needs at least \
                     {MIN_EXPECTED_FAILURES} expected failures, n·(1 − target) ≥ {MIN_EXPECTED_FAILURES}"
                ),
            ));
        }
    }
    let confidence = r.confidence.unwrap_or(DEFAULT_RELIABILITY_CONFIDENCE);
    if !(confidence.is_finite() && confidence > 0.0 && confidence < 1.0) {
        return Err(Error::input(
            file,
            "reliability.confidence",
            format!("reliability.confidence = {confidence} is outside the allowed range (0, 1)"),
        ));
    }
    Ok(Some(ReliabilitySettings {
        target: t,
        samples,
        seed: r.seed.unwrap_or(DEFAULT_RELIABILITY_SEED),
        verify_samples,
        confidence,
    }))
}

/// The metrics of a place (`crate::place`), which `constraints` and `objective` may name only
/// with a `place` section.
pub const PLACE_METRICS: [(&str, &str); 3] = [
    ("go_area_share", "the area share of the place's units whose verified P(GO) is at least `place.confidence`"),
    ("expected_go_share", "the area-weighted mean P(GO) over the place's units"),
    ("min_unit_p_go", "the least P(GO) of any of the place's units"),
];

/// Whether a name is one of [`PLACE_METRICS`].
pub fn place_metric(name: &str) -> bool {
    PLACE_METRICS.iter().any(|(n, _)| *n == name)
}

/// Default `place.confidence`.
pub const DEFAULT_PLACE_CONFIDENCE: f64 = 0.95;
/// Default `place.samples`.
pub const DEFAULT_PLACE_SAMPLES: usize = 4096;
/// Default `place.verify_samples`.
pub const DEFAULT_PLACE_VERIFY_SAMPLES: usize = 16_384;
/// Fewest draws per unit of `place.samples` and `place.verify_samples`.
pub const MIN_PLACE_SAMPLES: usize = 100;
/// Most draws per unit (as many as `map --samples` takes).
pub const MAX_PLACE_SAMPLES: usize = 1 << 20;

/// The checked `place` section, defaults filled in and the units path resolved against the
/// problem file's folder.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct PlaceSettings {
    pub units: std::path::PathBuf,
    pub unit_field: Option<String>,
    pub confidence: f64,
    pub samples: usize,
    pub seed: u64,
    pub verify_samples: usize,
}

impl PlaceSettings {
    /// Seed of the verification draws.
    pub fn verify_seed(&self) -> u64 {
        self.seed.wrapping_add(1)
    }
}

/// Checks a problem file's `place` section: `None` when there is none.
pub fn place_settings(raw: &ProblemFile, file: &Path) -> Result<Option<PlaceSettings>> {
    let Some(p) = &raw.place else { return Ok(None) };
    if p.units.trim().is_empty() {
        return Err(Error::input(
            file,
            "place.units",
            "is empty: give the units file (GeoJSON or CSV) the design must go on",
        ));
    }
    if raw.reliability.is_some() {
        return Err(Error::input(
            file,
            "place",
            "a problem has a `place` or a `reliability` section, not both: a place judges the terrain on its units",
        ));
    }
    if raw.variables.as_ref().is_none_or(|v| v.is_empty()) {
        return Err(Error::input(
            file,
            "place",
            "a place section needs `variables` to choose a design from; this problem has none",
        ));
    }
    let confidence = p.confidence.unwrap_or(DEFAULT_PLACE_CONFIDENCE);
    if !(confidence.is_finite() && confidence > 0.0 && confidence < 1.0) {
        return Err(Error::input(
            file,
            "place.confidence",
            format!("place.confidence = {confidence} is outside the allowed range (0, 1)"),
        ));
    }
    let samples = p.samples.unwrap_or(DEFAULT_PLACE_SAMPLES);
    let verify_samples = p.verify_samples.unwrap_or(DEFAULT_PLACE_VERIFY_SAMPLES);
    for (name, n) in [("place.samples", samples), ("place.verify_samples", verify_samples)] {
        if !(MIN_PLACE_SAMPLES..=MAX_PLACE_SAMPLES).contains(&n) {
            return Err(Error::input(
                file,
                name,
                format!("{name} = {n} is outside the allowed range [{MIN_PLACE_SAMPLES}, {MAX_PLACE_SAMPLES}]"),
            ));
        }
    }
    let units = std::path::Path::new(&p.units);
    let units = if units.is_absolute() {
        units.to_path_buf()
    } else {
        file.parent().map_or_else(|| units.to_path_buf(), |d| d.join(units))
    };
    Ok(Some(PlaceSettings {
        units,
        unit_field: p.unit_field.clone(),
        confidence,
        samples,
        seed: p.seed.unwrap_or(1),
        verify_samples,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    const TABLE6: &str = r#"{
      "terrain": "sepang-undrained-design",
      "design": {"weight_kn": 19.62, "speed_kmh": 10, "transmission_efficiency": 1.0,
        "track_width_m": 0.30, "contact_length_m": 2.00, "grouser_height_m": 0.06,
        "idler_diameter_m": 0.40, "sprocket_pitch_diameter_m": 0.40, "track_pitch_m": 0.10,
        "road_wheels": 7, "road_wheel_diameter_m": 0.22, "road_wheel_gap_m": 0.005,
        "cg_offset_m": 0.20, "cg_height_m": 0.45, "support_rollers": 3, "support_roller_diameter_m": 0.20}
    }"#;

    fn parse(text: &str) -> Result<Problem> {
        Problem::from_json(text, Path::new("p.json"))
    }

    #[test]
    fn table6_parses_to_the_builtin_design() {
        let p = parse(TABLE6).unwrap();
        assert_eq!(p.design, Design::table6());
        assert_eq!(p.operating.slip, 0.10);
        assert_eq!(p.variant, Variant::Default);
    }

    #[test]
    fn unknown_field_lists_valid_names() {
        let e = parse(&TABLE6.replace("\"cg_height_m\"", "\"cg_hieght_m\"")).unwrap_err().to_string();
        assert!(e.contains("design") && e.contains("cg_hieght_m") && e.contains("cg_height_m"), "{e}");
    }

    #[test]
    fn malformed_json_has_line_and_column() {
        let e = parse("{\n  \"terrain\": \"x\",,\n}").unwrap_err();
        match e {
            // Column 18 is the second comma.
            Error::Json { line, column, .. } => assert_eq!((line, column), (2, 18)),
            other => panic!("{other}"),
        }
    }

    #[test]
    fn huge_number_is_named_by_path() {
        let e = parse(&TABLE6.replace("19.62", "1e999")).unwrap_err().to_string();
        assert!(e.contains("design.weight_kn"), "{e}");
    }

    #[test]
    fn negative_value_names_field_value_and_range() {
        let e = parse(&TABLE6.replace("19.62", "-19.62")).unwrap_err().to_string();
        assert!(e.contains("design.weight_kn = -19.62") && e.contains("[0.01, 500]"), "{e}");
    }

    #[test]
    fn terrain_overrides_and_errors() {
        let p = parse(&TABLE6.replace(
            "\"sepang-undrained-design\"",
            r#"{"preset": "sepang-undrained-design", "shear_modulus_m": 0.0119}"#,
        ))
        .unwrap();
        assert_eq!(p.terrain.shear_modulus_m, 0.0119);
        assert_eq!(p.terrain.mat_stiffness_kn_m3, 13.60);
        let e = parse(&TABLE6.replace("sepang-undrained-design", "clay")).unwrap_err().to_string();
        assert!(e.contains("unknown terrain preset `clay`") && e.contains("sepang-drained"), "{e}");
        let e =
            parse(&TABLE6.replace("\"sepang-undrained-design\"", r#"{"cohesion_kpa": 1.0}"#)).unwrap_err().to_string();
        assert!(e.contains("terrain.bulk_density_kn_m3") && e.contains("missing"), "{e}");
        let e = parse(&TABLE6.replace("\"sepang-undrained-design\"", r#"{"preset": "sepang-drained", "cohesion": 1}"#))
            .unwrap_err()
            .to_string();
        assert!(e.contains("terrain") && e.contains("cohesion_kpa"), "{e}");
    }

    #[test]
    fn teeth_resolve_the_sprocket() {
        let p = parse(&TABLE6.replace("\"sprocket_pitch_diameter_m\": 0.40", "\"sprocket_teeth\": 12")).unwrap();
        assert!((p.design.sprocket_pitch_diameter_m - 0.386_370).abs() < 1e-6);
        let e = parse(&TABLE6.replace("\"sprocket_pitch_diameter_m\": 0.40,", "")).unwrap_err().to_string();
        assert!(e.contains("sprocket_pitch_diameter_m") && e.contains("missing"), "{e}");
    }

    #[test]
    fn missing_field_is_named() {
        let e = parse(&TABLE6.replace("\"road_wheels\": 7,", "")).unwrap_err().to_string();
        assert!(e.contains("missing field `road_wheels`"), "{e}");
    }
}
