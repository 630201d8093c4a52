//! `trackopt map --units FILE.geojson` (issue 30): the GeoJSON written back keeps every geometry,
//! property and the CRS and adds P(GO); areas agree with hand values (planar in UTM, geodesic in
//! lon/lat, holes subtracted); every bad input exits 2 naming the file, the feature and the field,
//! and writes nothing; P(GO) of a polygon agrees with an independent Monte Carlo; a QGIS CSV with
//! `fid` and `WKT` columns is read; the map page renders in headless Chromium.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::{json, Value};
use trackopt::commands::map::{compute, MapOptions};
use trackopt::gsa::{self, Input};
use trackopt::model::{evaluate, Design, Operating, TerrainField, Variant};
use trackopt::problem::{read_design_file, Problem};

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn s(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

fn run(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_trackopt")).current_dir(cwd).args(args).output().expect("the binary runs")
}

fn problem() -> String {
    s(&repo("problems/sepang-buildable.json"))
}

fn result() -> String {
    s(&repo("results/sepang-buildable/result.json"))
}

/// A rectangle ring (counter-clockwise, closed) from (x, y) of size w × h.
fn rect(x: f64, y: f64, w: f64, h: f64) -> Value {
    json!([[x, y], [x + w, y], [x + w, y + h], [x, y + h], [x, y]])
}

const UTM: &str = "urn:ogc:def:crs:EPSG::32647";

fn collection(crs: Option<&str>, features: Vec<Value>) -> Value {
    let mut c = json!({"type": "FeatureCollection", "name": "test layer", "features": features});
    if let Some(name) = crs {
        c["crs"] = json!({"type": "name", "properties": {"name": name}});
    }
    c
}

fn feature(props: Value, geometry: Value) -> Value {
    json!({"type": "Feature", "properties": props, "geometry": geometry})
}

fn polygon(rings: Vec<Value>) -> Value {
    json!({"type": "Polygon", "coordinates": rings})
}

fn write(dir: &Path, name: &str, v: &Value) -> String {
    let p = dir.join(name);
    std::fs::write(&p, serde_json::to_string_pretty(v).unwrap()).unwrap();
    s(&p)
}

/// Three UTM blocks: one plain with odd properties of every JSON type, one with a hole, one
/// MultiPolygon; each with its own terrain.
fn estate() -> Value {
    collection(
        Some(UTM),
        vec![
            feature(
                json!({"unit": "N1", "fid": 7, "owner": "Ladang <Sepang> & Co", "tags": ["a", 1, null],
                       "meta": {"k": true}, "planted": null, "flag": false, "ratio": 0.25,
                       "mat_stiffness_kn_m3": 41.79, "peat_stiffness_kn_m3": 356.8, "cohesion_kpa": 2.73,
                       "mat_stiffness_kn_m3_sd": 13.37}),
                polygon(vec![rect(800_000.0, 300_000.0, 500.0, 400.0)]),
            ),
            feature(
                json!({"unit": "N2", "mat_stiffness_kn_m3": 20.0, "peat_stiffness_kn_m3": 200.0}),
                polygon(vec![
                    rect(800_600.0, 300_000.0, 600.0, 500.0),
                    json!([
                        [800_700.0, 300_100.0],
                        [800_700.0, 300_300.0],
                        [800_900.0, 300_300.0],
                        [800_900.0, 300_100.0],
                        [800_700.0, 300_100.0]
                    ]),
                ]),
            ),
            feature(
                json!({"unit": "N3", "area_ha": 12.5}),
                json!({"type": "MultiPolygon", "coordinates": [[rect(801_300.0, 300_000.0, 200.0, 300.0)], [rect(801_550.0, 300_000.0, 100.0, 300.0)]]}),
            ),
        ],
    )
}

#[test]
fn the_geojson_round_trip_keeps_geometry_properties_and_crs() {
    let dir = tempfile::tempdir().unwrap();
    let input = estate();
    let units = write(dir.path(), "estate.geojson", &input);
    let out = dir.path().join("out.geojson");
    let o = run(
        &["map", &problem(), "--design", &result(), "--units", &units, "--samples", "512", "--out", &s(&out)],
        dir.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    let back: Value = serde_json::from_str(&text).unwrap();
    assert_eq!(back["crs"], input["crs"], "the CRS member is kept");
    assert_eq!(back["name"], input["name"]);
    assert_eq!(back["type"], "FeatureCollection");
    let (fi, fo) = (input["features"].as_array().unwrap(), back["features"].as_array().unwrap());
    assert_eq!(fi.len(), fo.len());
    for (a, b) in fi.iter().zip(fo) {
        assert_eq!(a["geometry"], b["geometry"], "geometry unchanged");
        let (pa, pb) = (a["properties"].as_object().unwrap(), b["properties"].as_object().unwrap());
        for (k, v) in pa {
            assert_eq!(&pb[k], v, "property {k} passed through unchanged");
        }
        for k in ["p_go", "p_go_low", "p_go_high", "most_broken_share", "area_ha"] {
            assert!(pb[k].is_f64(), "{k} is a number: {:?}", pb[k]);
        }
        let (p, lo, hi) =
            (pb["p_go"].as_f64().unwrap(), pb["p_go_low"].as_f64().unwrap(), pb["p_go_high"].as_f64().unwrap());
        assert!(lo < hi && lo <= p && p <= hi && (0.0..=1.0).contains(&lo) && hi <= 1.0, "{lo} {p} {hi}");
        assert!(pb["go_at_mean"].is_boolean());
        assert!(pb["most_broken"].is_string() || pb["most_broken"].is_null());
    }
    // Areas: planar in metres, the hole subtracted, a given area_ha kept.
    let area = |k: usize| fo[k]["properties"]["area_ha"].as_f64().unwrap();
    let source = |k: usize| fo[k]["properties"]["area_source"].as_str().unwrap().to_string();
    assert!((area(0) - 20.0).abs() < 1e-9, "500 m × 400 m = 20 ha: {}", area(0));
    assert!((area(1) - (30.0 - 4.0)).abs() < 1e-9, "600 × 500 less a 200 × 200 hole: {}", area(1));
    assert_eq!(area(2), 12.5);
    assert_eq!((source(0), source(2)), ("planar EPSG:32647".to_string(), "area_ha".to_string()));
    // The same output on standard output; one feature a line.
    let o = run(
        &["map", &problem(), "--design", &result(), "--units", &units, "--samples", "512", "--format", "geojson"],
        dir.path(),
    );
    assert!(o.status.success());
    assert_eq!(String::from_utf8(o.stdout).unwrap(), text);
    assert_eq!(text.lines().filter(|l| l.starts_with("{\"geometry\"")).count(), 3);
}

#[test]
fn two_designs_get_suffixed_fields() {
    let dir = tempfile::tempdir().unwrap();
    let units = write(dir.path(), "estate.geojson", &estate());
    let table6 = s(&repo("problems/sepang-table6.json"));
    let o = run(
        &[
            "map",
            &problem(),
            "--design",
            &result(),
            "--design",
            &table6,
            "--units",
            &units,
            "--samples",
            "256",
            "--format",
            "geojson",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let back: Value = serde_json::from_slice(&o.stdout).unwrap();
    let p = &back["features"][0]["properties"];
    for k in ["p_go_1", "p_go_2", "p_go_low_1", "p_go_high_2", "most_broken_1", "go_at_mean_2"] {
        assert!(!p[k].is_null() || k.starts_with("most_broken"), "{k}: {p}");
    }
    assert!(p.get("p_go").is_none());
    let help = run(&["map", "--help"], dir.path());
    assert!(String::from_utf8_lossy(&help.stdout).contains("_1, _2"));
}

#[test]
fn a_lon_lat_area_is_geodesic() {
    // A 0.01° × 0.01° cell at 2.7° N: by hand, the meridian radius M and the prime-vertical N of
    // WGS84 give about M·Δφ × N·cos φ·Δλ (the cell is small: the error of this is below 1e-6).
    let dir = tempfile::tempdir().unwrap();
    let (lon, lat, d) = (101.7, 2.7, 0.01);
    let layer = collection(None, vec![feature(json!({"unit": "L"}), polygon(vec![rect(lon, lat, d, d)]))]);
    let units = write(dir.path(), "ll.geojson", &layer);
    let o = run(&["map", &problem(), "--units", &units, "--samples", "64", "--format", "geojson"], dir.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let back: Value = serde_json::from_slice(&o.stdout).unwrap();
    let got = back["features"][0]["properties"]["area_ha"].as_f64().unwrap();
    let (a, f) = (6_378_137.0f64, 1.0 / 298.257_223_563);
    let e2 = f * (2.0 - f);
    let phi = (lat + d / 2.0).to_radians();
    let w = (1.0 - e2 * phi.sin().powi(2)).sqrt();
    let (m, n) = (a * (1.0 - e2) / w.powi(3), a / w);
    let hand = m * d.to_radians() * n * phi.cos() * d.to_radians() / 1e4;
    assert!(((got - hand) / hand).abs() < 1e-5, "geodesic {got} ha against {hand} ha by hand");
    assert_eq!(back["features"][0]["properties"]["area_source"], "geodesic WGS84");
    assert!(back.get("crs").is_none(), "no crs member added to an RFC 7946 file");
}

#[test]
fn every_bad_input_exits_2_naming_file_feature_and_field_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let good = |props: Value| feature(props, polygon(vec![rect(800_000.0, 300_000.0, 100.0, 100.0)]));
    let one = |f: Value| collection(Some(UTM), vec![good(json!({"unit": "OK"})), f]);
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        ("broken.geojson", "{\"type\": \"FeatureCollection\", \"features\": [".into(), vec!["broken.geojson:1:", "not JSON"]),
        ("nan.geojson", "{\"type\": \"FeatureCollection\", \"features\": [{\"type\": \"Feature\", \"properties\": {}, \"geometry\": {\"type\": \"Polygon\", \"coordinates\": [[[NaN, 0], [1, 0], [1, 1], [NaN, 0]]]}}]}".into(), vec!["nan.geojson:1:", "not JSON"]),
        ("point.geojson", one(feature(json!({"unit": "P"}), json!({"type": "Point", "coordinates": [800000.0, 300000.0]}))).to_string(), vec!["feature 2 (`P`), field geometry", "a Point"]),
        ("open.geojson", one(feature(json!({"unit": "O"}), polygon(vec![json!([[800000.0, 300000.0], [800100.0, 300000.0], [800100.0, 300100.0], [800000.0, 300100.0]])]))).to_string(), vec!["feature 2 (`O`), field geometry", "not closed"]),
        ("bow.geojson", one(feature(json!({"unit": "X"}), polygon(vec![json!([[0.0, 0.0], [10.0, 10.0], [10.0, 0.0], [0.0, 10.0], [0.0, 0.0]])]))).to_string(), vec!["feature 2 (`X`), field geometry", "self-intersection"]),
        ("hole-out.geojson", one(feature(json!({"unit": "H"}), polygon(vec![rect(0.0, 0.0, 10.0, 10.0), json!([[20.0, 20.0], [20.0, 30.0], [30.0, 30.0], [30.0, 20.0], [20.0, 20.0]])]))).to_string(), vec!["feature 2 (`H`), field geometry", "interior"]),
        ("lonlat.geojson", collection(None, vec![feature(json!({"unit": "far"}), polygon(vec![rect(179.5, 10.0, 1.0, 1.0)]))]).to_string(), vec!["feature 1 (`far`), field geometry", "outside lon −180…180"]),
        ("unknown-crs.geojson", collection(Some("urn:ogc:def:crs:EPSG::2056"), vec![good(json!({"unit": "A", "area_ha": 1.0})), good(json!({"unit": "B"}))]).to_string(), vec!["feature 2 (`B`), field area_ha", "EPSG:2056", "cannot tell"]),
        ("string.geojson", one(good(json!({"unit": "S", "cohesion_kpa": "2.1"}))).to_string(), vec!["feature 2 (`S`), field cohesion_kpa", "not a string"]),
        ("range.geojson", one(good(json!({"unit": "R", "friction_angle_deg": 75.0}))).to_string(), vec!["feature 2 (`R`), field friction_angle_deg", "outside the allowed range"]),
        ("dup.geojson", one(good(json!({"unit": "OK"}))).to_string(), vec!["feature 2 (`OK`), field unit", "also feature 1"]),
        ("typo.geojson", one(good(json!({"unit": "T", "cohesion_kpa_sdd": 1.0}))).to_string(), vec!["feature 2 (`T`), field cohesion_kpa_sdd", "did you mean `cohesion_kpa_sd`"]),
        ("crs.geojson", json!({"type": "FeatureCollection", "crs": {"type": "link", "properties": {}}, "features": []}).to_string(), vec!["crs.geojson:column crs", "only `name` and `EPSG`"]),
        ("line.geojson", json!({"type": "LineString", "coordinates": []}).to_string(), vec!["line.geojson", "must be a FeatureCollection"]),
    ];
    for (name, text, needles) in cases {
        std::fs::write(d.join(name), &text).unwrap();
        for out in ["o.geojson", "o.html"] {
            let o = run(&["map", &problem(), "--units", name, "--out", out, "--samples", "16"], d);
            let err = String::from_utf8_lossy(&o.stderr).replace('\n', " ");
            assert_eq!(o.status.code(), Some(2), "{name}: {err}");
            for n in &needles {
                assert!(err.contains(n), "{name}: `{n}` not in {err}");
            }
            assert!(!d.join(out).exists(), "{name}: nothing written");
        }
    }
    // A unit named by --unit-field that a feature lacks.
    let f = write(
        d,
        "field.geojson",
        &collection(Some(UTM), vec![good(json!({"block": "B1"})), good(json!({"unit": "x"}))]),
    );
    let o = run(&["map", &problem(), "--units", &f, "--unit-field", "block", "--samples", "16"], d);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2));
    assert!(err.contains("feature 2, field block: no `block` property"), "{err}");
    // A GeoJSON output without GeoJSON units.
    let o = run(&["map", &problem(), "--units", &s(&repo("data/sepang-units.csv")), "--out", "x.geojson"], d);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("give --units FILE.geojson"));
    // An unknown CRS is accepted when every feature gives its area.
    let f = write(d, "given.geojson", &collection(Some("EPSG:2056"), vec![good(json!({"unit": "A", "area_ha": 3.0}))]));
    let o = run(&["map", &problem(), "--units", &f, "--samples", "16", "--format", "geojson"], d);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// GO by an independent reading of the rule (as tests/map.rs): the checked model, the sinkage
/// limit with the solver's tolerance, a drawbar pull not below 0 beyond it; a refusal is NO-GO.
fn go_by_hand(d: &Design, t: &trackopt::model::Terrain, slip: f64) -> bool {
    evaluate(d, t, &Operating { slip }, Variant::Default)
        .is_ok_and(|p| p.max_sinkage_m <= 0.1 + 1e-7 * 0.1 && p.drawbar_pull_kn >= -1e-7 * 1e-2)
}

#[test]
fn p_go_of_polygons_agrees_with_an_independent_monte_carlo() {
    let dir = tempfile::tempdir().unwrap();
    let units = write(dir.path(), "estate.geojson", &estate());
    let problem = Problem::from_file(&repo("problems/sepang-buildable.json")).unwrap();
    let opts = MapOptions {
        designs: vec![repo("results/sepang-buildable/result.json")],
        x: Some("mat_stiffness_kn_m3=5:60:2".into()),
        y: Some("peat_stiffness_kn_m3=100:300:2".into()),
        units: Some(PathBuf::from(&units)),
        samples: Some(8192),
        ..MapOptions::default()
    };
    let data = compute(&problem, &opts).unwrap();
    let res = &data.layers[0].units;
    let design = read_design_file(&repo("results/sepang-buildable/result.json")).unwrap().design;
    let dists = trackopt::uncertainty::distributions(&problem).unwrap();
    let t0 = problem.terrain;
    // N2 from the file by hand: its two means, every other field and every SD the problem's.
    let mut mean: Vec<f64> = TerrainField::ALL.iter().map(|f| t0.get(*f)).collect();
    mean[TerrainField::MatStiffnessKnM3.index()] = 20.0;
    mean[TerrainField::PeatStiffnessKnM3.index()] = 200.0;
    let u = res.iter().find(|u| u.unit == "N2").unwrap();
    assert!(u.p_go > 0.05 && u.p_go < 0.99, "N2: {}", u.p_go);
    let inputs: Vec<Input> = (0..6)
        .map(|k| Input::trunc_normal(format!("t{k}"), mean[k], dists[k].sd, dists[k].lower, dists[k].upper).unwrap())
        .collect();
    let n = 20_000;
    let go = gsa::draw(&inputs, n, 424_242, 0)
        .unwrap()
        .iter()
        .filter(|x| {
            let mut t = t0;
            for (f, v) in TerrainField::ALL.into_iter().zip(x.iter()) {
                *t.get_mut(f) = *v;
            }
            go_by_hand(&design, &t, 0.1)
        })
        .count();
    let p = go as f64 / n as f64;
    let se = (p * (1.0 - p) / n as f64).sqrt();
    let z = (u.p_go - p) / (se * se + u.p_go_se * u.p_go_se).sqrt();
    assert!(z.abs() < 3.0, "N2: map {} ± {}, independent {p} ± {se}", u.p_go, u.p_go_se);
    // The Wilson interval holds the independent estimate's own interval's centre, as 95 % should.
    assert!(u.p_go_low < p + 3.0 * se && u.p_go_high > p - 3.0 * se);
    // Shares by hand over the areas computed from the polygons (20, 26 and the given 12.5 ha).
    let s = &data.layers[0].summary;
    let areas = [20.0, 26.0, 12.5];
    let total: f64 = areas.iter().sum();
    let share = |f: &dyn Fn(&trackopt::map::UnitResult) -> bool| {
        res.iter().zip(areas).filter(|(u, _)| f(u)).map(|(_, a)| a).sum::<f64>() / total
    };
    assert!((s.area_go_share.unwrap() - share(&|u| u.p_go >= 0.95)).abs() < 1e-9);
    assert!((s.area_go_share_low.unwrap() - share(&|u| u.p_go_low >= 0.95)).abs() < 1e-9);
    assert!(s.area_go_share_low.unwrap() <= s.area_go_share.unwrap());
}

#[test]
fn a_qgis_csv_keeps_its_columns_and_reads_its_wkt() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let csv = "fid,unit,WKT,owner,mat_stiffness_kn_m3\n\
               1,A,\"POLYGON ((800000 300000,800500 300000,800500 300400,800000 300400,800000 300000))\",\"Estate, north\",30\n\
               2,B,\"MULTIPOLYGON (((800600 300000,800700 300000,800700 300100,800600 300100,800600 300000)))\",south,\n";
    std::fs::write(d.join("q.csv"), csv).unwrap();
    // Without --crs: no area (a CSV names no CRS), the columns passed through.
    let o = run(&["map", &problem(), "--units", "q.csv", "--samples", "64", "--format", "csv"], d);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8(o.stdout).unwrap();
    let mut r = csv::Reader::from_reader(out.as_bytes());
    let h: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    for c in ["fid", "WKT", "owner", "p_go_low", "p_go_high", "area_source"] {
        assert!(h.contains(&c.to_string()), "{c} in {h:?}");
    }
    let rows: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
    let col = |name: &str| h.iter().position(|x| x == name).unwrap();
    assert_eq!(&rows[0][col("owner")], "Estate, north");
    assert!(rows[0][col("WKT")].starts_with("POLYGON ((800000 300000"));
    assert_eq!(&rows[1][col("area_source")], "none");
    // With --crs the areas come from the polygons.
    let o =
        run(&["map", &problem(), "--units", "q.csv", "--crs", "EPSG:32647", "--samples", "64", "--format", "csv"], d);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8(o.stdout).unwrap();
    let rows: Vec<csv::StringRecord> = csv::Reader::from_reader(out.as_bytes()).records().map(|x| x.unwrap()).collect();
    assert_eq!(&rows[0][col("area_ha")], "20");
    assert_eq!(&rows[1][col("area_ha")], "1");
    assert_eq!(&rows[0][col("area_source")], "planar EPSG:32647");
    // A bad WKT names the row and the column.
    std::fs::write(d.join("bad.csv"), "unit,WKT\nA,\"POINT (1 2)\"\n").unwrap();
    let o = run(&["map", &problem(), "--units", "bad.csv"], d);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("bad.csv:row 2, column WKT: a POINT geometry"));
}

// ---- the map page in a browser ----

fn chromium() -> PathBuf {
    std::env::var_os("TRACKOPT_CHROMIUM").map(PathBuf::from).unwrap_or_else(|| PathBuf::from("chromium"))
}

fn browser(profile: &Path, page: &Path, extra: &[String]) -> Output {
    Command::new(chromium())
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--hide-scrollbars",
            "--enable-logging=stderr",
            "--v=0",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(extra)
        .arg(format!("file://{}", page.canonicalize().unwrap().display()))
        .output()
        .expect("chromium runs (apt-get install chromium, or set TRACKOPT_CHROMIUM)")
}

fn ink(png: &Path) -> f64 {
    let p = resvg::tiny_skia::Pixmap::load_png(png).expect("a PNG screenshot");
    let px = p.pixels();
    px.iter().filter(|c| c.red() < 240 || c.green() < 240 || c.blue() < 240).count() as f64 / px.len() as f64
}

/// The scroll and client widths of `page` (in folder `dir`) in a 390 px wide frame.
fn frame_widths(profile: &Path, dir: &Path, page: &str) -> Vec<u32> {
    let probe = dir.join(format!("probe-{page}"));
    std::fs::write(
        &probe,
        format!(
            "<!DOCTYPE html><html><head><title>probe</title></head><body style=\"margin:0\">\
             <iframe id=\"f\" src=\"{page}\" width=\"390\" height=\"900\" style=\"border:0\"></iframe><script>\
             document.getElementById('f').addEventListener('load',()=>{{const e=document.getElementById('f')\
             .contentDocument.documentElement;document.title='W'+e.scrollWidth+'/'+e.clientWidth;}});</script></body></html>"
        ),
    )
    .unwrap();
    let o = browser(profile, &probe, &["--dump-dom".into(), "--allow-file-access-from-files".into()]);
    let dom = String::from_utf8_lossy(&o.stdout);
    let at = dom.find("<title>W").expect("the probe ran") + 8;
    dom[at..dom[at..].find('<').unwrap() + at].split('/').map(|x| x.parse().unwrap()).collect()
}

#[test]
fn the_map_page_renders_escaped_and_fits_a_phone() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut layer = estate();
    let evil = "<b>x</b>&\"'<script>";
    layer["features"][0]["properties"]["unit"] = evil.into();
    let units = write(d, "estate.geojson", &layer);
    let table6 = s(&repo("problems/sepang-table6.json"));
    let page = d.join("map.html");
    let o = run(
        &[
            "map",
            &problem(),
            "--design",
            &result(),
            "--design",
            &table6,
            "--units",
            &units,
            "--samples",
            "256",
            "--out",
            &s(&page),
        ],
        d,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let src = std::fs::read_to_string(&page).unwrap();
    let doc = scraper::Html::parse_document(&src);
    assert!(doc.errors.is_empty(), "{:?}", doc.errors);
    let sel = |q: &str| scraper::Selector::parse(q).unwrap();
    assert_eq!(doc.select(&sel("b")).count(), 0, "markup in a unit name is text");
    assert_eq!(doc.select(&sel("script")).count(), 0);
    assert!(doc.select(&sel(r#"meta[http-equiv="Content-Security-Policy"]"#)).next().is_some());
    // Two designs side by side, each with every unit drawn and titled.
    assert_eq!(doc.select(&sel(".designs > section")).count(), 2);
    let paths: Vec<_> = doc.select(&sel("svg.plantation path.unit")).collect();
    assert_eq!(paths.len(), 6);
    let titles: Vec<String> = doc.select(&sel("svg.plantation path.unit title")).map(|t| t.text().collect()).collect();
    assert!(titles[0].starts_with(&format!("{evil}: P(GO) ")), "{}", titles[0]);
    assert!(titles.iter().all(|t| t.contains("95 %")), "{titles:?}");
    assert!(src.contains("@media print"));

    // In Chromium: no console message, the units in the DOM, a screenshot with ink.
    let profile = tempfile::tempdir().unwrap();
    let o = browser(profile.path(), &page, &["--dump-dom".into()]);
    assert!(o.status.success());
    let console: Vec<String> =
        String::from_utf8_lossy(&o.stderr).lines().filter(|l| l.contains(":CONSOLE")).map(String::from).collect();
    assert!(console.is_empty(), "{console:?}");
    let dom = scraper::Html::parse_document(&String::from_utf8_lossy(&o.stdout));
    let cells: Vec<String> = dom.select(&sel("table td:first-child")).map(|t| t.text().collect()).collect();
    assert_eq!(cells, vec![evil.to_string(), "N2".into(), "N3".into()]);
    let shot = profile.path().join("shot.png");
    let o =
        browser(profile.path(), &page, &[format!("--screenshot={}", shot.display()), "--window-size=1100,1400".into()]);
    assert!(o.status.success());
    assert!(ink(&shot) > 0.05, "screenshot nearly blank: {}", ink(&shot));

    // At phone width (390 px) nothing scrolls sideways: the page as written, in a 390 px frame of
    // a probe page that writes the frame's scroll and client widths into its title. A page with
    // an 800 px block is the negative control.
    std::fs::write(d.join("wide.html"), "<!DOCTYPE html><html><body><div style=\"width:800px\">x</div></body></html>")
        .unwrap();
    let (control, widths) = (frame_widths(profile.path(), d, "wide.html"), frame_widths(profile.path(), d, "map.html"));
    assert!(control[0] > control[1], "the probe sees a sideways scroll: {control:?}");
    assert_eq!(widths[1], 390, "the frame is phone-wide");
    assert!(widths[0] <= widths[1], "the page scrolls sideways at 390 px: {widths:?}");
    // It prints: Chromium makes a PDF of it.
    let pdf = profile.path().join("map.pdf");
    let o =
        browser(profile.path(), &page, &["--no-pdf-header-footer".into(), format!("--print-to-pdf={}", pdf.display())]);
    assert!(o.status.success());
    assert!(std::fs::read(&pdf).unwrap().windows(10).any(|w| w == b"/Type /Pag"), "a printed page");
    let phone = profile.path().join("phone.png");
    let o =
        browser(profile.path(), &page, &[format!("--screenshot={}", phone.display()), "--window-size=390,1200".into()]);
    assert!(o.status.success());
    assert!(ink(&phone) > 0.05, "phone screenshot nearly blank");
}

#[test]
fn the_committed_plantation_results_are_current() {
    // As scripts/make-results.sh makes them, from the repository root.
    let root = repo(".");
    let dir = tempfile::tempdir().unwrap();
    for (out, file) in [("p-go.geojson", "map.md"), ("map.html", "")] {
        let target = dir.path().join(out);
        let mut args = vec![
            "map",
            "problems/sepang-buildable.json",
            "--design",
            "results/sepang-buildable/result.json",
            "--design",
            "problems/sepang-table6.json",
            "--units",
            "data/sepang-plantation.geojson",
            "--unit-field",
            "block",
        ];
        if !file.is_empty() {
            args.push("--wide");
        }
        let t = s(&target);
        args.extend(["--out", t.as_str()]);
        let o = run(&args, &root);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let hint = "stale: regenerate with scripts/make-results.sh";
        let committed =
            |name: &str| std::fs::read_to_string(root.join("results/sepang-plantation").join(name)).unwrap();
        assert!(std::fs::read_to_string(&target).unwrap() == committed(out), "results/sepang-plantation/{out} {hint}");
        if !file.is_empty() {
            assert!(String::from_utf8(o.stdout).unwrap() == committed(file), "results/sepang-plantation/{file} {hint}");
        }
    }
}

#[test]
fn a_default_axis_follows_a_terrain_override_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let mut p: Value =
        serde_json::from_str(&std::fs::read_to_string(repo("problems/sepang-buildable.json")).unwrap()).unwrap();
    p["terrain"] = json!({"preset": "sepang-undrained-design", "mat_stiffness_kn_m3": 40.0});
    let f = write(dir.path(), "ov.json", &p);
    let o = run(&["map", &f, "--format", "json"], dir.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let xs: Vec<f64> = v["x"]["values"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    // 40 ± 3 × 13.47 (the preset's SD), clipped at 0.
    assert_eq!(xs[0], 0.0);
    assert!((xs[40] - (40.0 + 3.0 * 13.47)).abs() < 1e-9, "{}", xs[40]);
    let text = String::from_utf8(run(&["map", &f], dir.path()).stdout).unwrap();
    assert!(
        text.contains("The default axis of `mat_stiffness_kn_m3` is centred on the problem's terrain value"),
        "{text}"
    );
    // Without the override, no such sentence.
    let plain = String::from_utf8(run(&["map", &problem()], dir.path()).stdout).unwrap();
    assert!(!plain.contains("The default axis of"));
}
