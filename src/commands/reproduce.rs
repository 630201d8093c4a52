//! `trackopt reproduce`: every paper number MODEL.md lists (sections 3, 4 and 8), the paper's
//! value beside trackopt's, the difference, and a verdict. Its output is committed as
//! `results/reproduction.md`; a test checks the committed file against a fresh run.

use std::path::Path;

use crate::error::{Error, Result};
use crate::model::{evaluate, geometry, preset, Design, Operating, Performance, Terrain, Variant};
use crate::problem::Problem;
use crate::sweep::peak_efficiency;
use crate::table::{sig, Table};

/// One reproduced number.
struct Check {
    what: String,
    paper: String,
    ours: String,
    diff: String,
    verdict: String,
}

/// Collects checks into tables by section.
#[derive(Default)]
struct Report {
    out: String,
    rows: Vec<Check>,
}

impl Report {
    fn section(&mut self, title: &str, intro: &str) {
        self.flush();
        self.out.push_str(&format!("## {title}\n\n{intro}\n\n"));
    }

    fn flush(&mut self) {
        if self.rows.is_empty() {
            return;
        }
        let mut t = Table::new(&["quantity", "paper", "trackopt", "difference", "verdict"]);
        for c in self.rows.drain(..) {
            t.row([c.what, c.paper, c.ours, c.diff, c.verdict]);
        }
        self.out.push_str(&t.render());
        self.out.push('\n');
    }

    /// A numeric check: reproduced when |ours − paper| ≤ tol, else the reason.
    fn num(&mut self, what: &str, paper: f64, ours: f64, digits: usize, tol: f64, reason: &str) {
        let d = ours - paper;
        let verdict = if d.abs() <= tol { "reproduced".to_string() } else { format!("**not reproduced**: {reason}") };
        self.rows.push(Check {
            what: what.into(),
            paper: sig(paper, digits),
            ours: sig(ours, digits),
            diff: format!("{}{}", if d >= 0.0 { "+" } else { "" }, sig(d, 2)),
            verdict,
        });
    }

    /// A check whose verdict is a statement (a finding or a number with no model behind it).
    fn note(&mut self, what: &str, paper: &str, ours: &str, verdict: &str) {
        self.rows.push(Check {
            what: what.into(),
            paper: paper.into(),
            ours: ours.into(),
            diff: "–".into(),
            verdict: verdict.into(),
        });
    }
}

/// Table 6's geometry rows: the empty wheel slots, the idler's y coordinate and the track's total
/// length L_c under the belt geometry of `geometry::track_length_m`, with the other readings tried.
fn table6_geometry(r: &mut Report, t6: &Design, p: &Performance) {
    r.num("empty road-wheel slots, Eq. 36 quotient − n", 7.11 - 7.0, p.road_wheel_spare_slots, 2, 0.005, "");
    r.num("idler centre, y coordinate (sprocket centre at 0), m", 0.0, p.idler_center_y_m, 2, 1e-12, "");
    let (l, d_fi, d_rs) = (t6.contact_length_m, t6.idler_diameter_m, t6.sprocket_pitch_diameter_m);
    let pitch_line = geometry::track_length_m(l, d_fi, d_rs);
    // Other readings: the 460 mm outside sprocket diameter of Eq. 36's text, and the track's outer
    // (grouser-tip) line, each wheel's radius grown by H.
    let outside = geometry::track_length_m(l, d_fi, 0.46);
    let h = t6.grouser_height_m;
    let tips = geometry::track_length_m(l, d_fi + 2.0 * h, d_rs + 2.0 * h);
    // The top run lifted by the supporting rollers: n_s rollers at even spacing s = L/(n_s + 1),
    // all raised by y above the tangent, lengthen it by 2(√(s² + y²) − s); the y that closes 5.90 m.
    let s = l / f64::from(t6.support_rollers + 1);
    let gap = (5.90 - pitch_line) / 2.0;
    let lift = ((s + gap).powi(2) - s * s).sqrt();
    r.num(
        "track total length per side L_c, m",
        5.90,
        p.track_length_m,
        3,
        0.005,
        &format!(
            "belt on the pitch circles, straight runs on the road wheels and the {} rollers: 2L + π(R_fi + R_rs) = \
             {} m ({} pitches; 5.90 m is {}); 460 mm outside sprocket: {} m; grouser-tip line: {} m; the rollers \
             would have to lift the top run {} m. No sensible geometry gives 5.90 m",
            t6.support_rollers,
            sig(pitch_line, 4),
            sig(pitch_line / t6.track_pitch_m, 3),
            sig(5.90 / t6.track_pitch_m, 3),
            sig(outside, 4),
            sig(tips, 4),
            sig(lift, 2),
        ),
    );
}

fn eval(d: &Design, t: &Terrain, slip: f64, v: Variant) -> Result<Performance> {
    evaluate(d, t, &Operating { slip }, v).map_err(|e| Error::Runtime(format!("reproduce: {e}")))
}

/// Builds the reproduction report. `root` is the repository (for the bundled Kubota problem).
pub fn run(root: &Path) -> Result<String> {
    let terrain = preset("sepang-undrained-design").expect("preset exists").terrain;
    let t6 = Design::table6();
    let level = Design { cg_offset_m: 0.0, ..t6 };
    let at = |d: &Design, s: f64| eval(d, &terrain, s, Variant::Default);
    let peak = |d: &Design| {
        peak_efficiency(d, &terrain, Variant::Default, 0.01, 0.5).map_err(|e| Error::Runtime(e.to_string()))
    };
    let mut r = Report::default();
    r.out.push_str(
        "# Reproduction of the paper's numbers\n\n\
         Made by `trackopt reproduce > results/reproduction.md`; never edited by hand (a test compares this file \
         with a fresh run). Terrain `sepang-undrained-design`, model `default`, design Table 6 (e = +0.20 m) unless \
         a row says otherwise. Paper numbers are as printed; trackopt's are MODEL.md's reading of Eq. 1–36. \
         A row is *reproduced* when the difference is within the paper's own rounding (or the stated tolerance).\n\n",
    );

    // --- Section 3: Table 6 and the design figures ------------------------------------------
    r.section(
        "Table 6 design: pressure, sinkage, resistance, efficiency (MODEL.md section 3)",
        "The paper's performance claims for its chosen design.",
    );
    let p10 = at(&t6, 0.10)?;
    let l10 = at(&level, 0.10)?;
    r.num("mean ground pressure, kPa", 16.35, p10.ground_pressure_kpa, 4, 0.005, "");
    r.num("uniform sinkage (e = 0), mm", 90.0, 1000.0 * l10.max_sinkage_m, 3, 0.5, "");
    for (w, paper) in [(11.77, 61.0), (17.65, 81.8), (21.52, 110.0)] {
        let p = at(&Design { weight_kn: w, ..level }, 0.10)?;
        r.num(
            &format!("uniform sinkage at {w} kN, mm"),
            paper,
            1000.0 * p.max_sinkage_m,
            3,
            0.5,
            "no reading of Eq. 1 gives both these and 90 mm at 19.62 kN (MODEL.md section 8)",
        );
    }
    r.num(
        "internal resistance R_in, kN",
        0.75,
        p10.internal_kn,
        3,
        0.005,
        "0.75 kN needs 3000 kg, the payload counted twice; 19.62 kN is 2000 kg and 0.504 kN",
    );
    for (s, paper) in [(0.05, 7.23), (0.10, 7.9), (0.15, 8.67), (0.20, 10.19)] {
        r.num(
            &format!("motion-resistance coefficient at {:.0} % slip, %", 100.0 * s),
            paper,
            100.0 * at(&t6, s)?.motion_resistance_coeff,
            3,
            0.05,
            "no term of Eq. 21–28 depends on slip, so the model's coefficient is constant",
        );
    }
    r.num(
        "drawbar-pull coefficient at 5 % slip, %",
        25.22,
        100.0 * at(&t6, 0.05)?.drawbar_pull_coeff,
        4,
        0.05,
        "the model's thrust at 5 % slip is lower",
    );
    r.num(
        "drawbar-pull coefficient at 20 % slip, %",
        47.0,
        100.0 * at(&t6, 0.20)?.drawbar_pull_coeff,
        3,
        0.5,
        "the model's thrust at 20 % slip is lower",
    );
    let mut etas = Vec::new();
    for (s, paper, reason) in [
        (0.05, 72.2, "within 1 point; the paper does not print the K it used (0.077 m is inferred from Table 2)"),
        (0.10, 75.5, ""),
        (0.15, 72.5, ""),
        (0.20, 65.98, "past the peak the paper's η falls faster than a Janosi–Hanamoto thrust allows"),
    ] {
        let eta = 100.0 * at(&t6, s)?.tractive_efficiency;
        etas.push(eta);
        r.num(&format!("tractive efficiency at {:.0} % slip (sub-block 1), %", 100.0 * s), paper, eta, 4, 0.5, reason);
    }
    let (lo, hi) = etas.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
    r.note(
        "tractive efficiency over 5–20 % slip (Abstract), %",
        "74–77",
        &format!("{}–{}", sig(lo, 3), sig(hi, 3)),
        if lo >= 73.5 && hi <= 77.5 {
            "reproduced"
        } else {
            "**not reproduced**: the paper's own 5 and 20 % values (72.2, 65.98) are outside its 74–77 % too"
        },
    );
    let (s_pk, p_pk) = peak(&t6)?;
    r.note(
        "slip of peak tractive efficiency",
        "10 % (\"maximum … at 10 % slippage\")",
        &format!("{:.1} % (η = {})", 100.0 * s_pk, sig(p_pk.tractive_efficiency, 4)),
        if (s_pk - 0.10).abs() <= 0.015 {
            "reproduced (within the paper's 5 % slip grid)"
        } else {
            "**not reproduced**"
        },
    );
    r.num("sprocket speed fluctuation (D_rs/T_p = 4), %", 3.17, 100.0 * p10.speed_fluctuation, 3, 0.006, "");
    let (q, n) = geometry::max_road_wheels(geometry::road_wheel_room_m(2.0, 0.40, 0.40), 0.225);
    r.num("road wheels that fit, pitch diameters (Eq. 36)", 7.11, q, 3, 0.005, "");
    r.note("road wheels per side", "7", &n.to_string(), if n == 7 { "reproduced" } else { "**not reproduced**" });
    let (q460, n460) = geometry::max_road_wheels(geometry::road_wheel_room_m(2.0, 0.46, 0.40), 0.225);
    r.note(
        "road wheels with the 460 mm outside sprocket diameter",
        "7 (6.98, rounded)",
        &format!("{} → ⌊⌋ = {n460}", sig(q460, 3)),
        "the paper rounds 6.98 up; a floor (the wheels must fit) gives 6",
    );
    table6_geometry(&mut r, &t6, &p10);

    r.section(
        "Limits at the Table 6 design (a finding the tool reports)",
        "The paper checks its limits at the mean pressure and the uniform sinkage. With the CG 0.20 m behind the \
         mid-point, the linear pressure of a rigid track puts far more under the sprocket.",
    );
    r.note(
        "peak ground pressure (under the sprocket), kPa",
        "16 (\"6 % below 17\")",
        &sig(p10.peak_ground_pressure_kpa, 4),
        if p10.peak_ground_pressure_kpa > 17.0 { "**breaks the 17 kPa limit**" } else { "within 17 kPa" },
    );
    r.note(
        "sinkage under the sprocket, mm",
        "90 (\"10 % less than 100\")",
        &sig(1000.0 * p10.sinkage_rear_m, 4),
        if p10.sinkage_rear_m > 0.1 { "**breaks the 100 mm limit**" } else { "within 100 mm" },
    );
    // Bisection for the CG offset at which the rear sinkage reaches 100 mm.
    let (mut a, mut b) = (0.0, 0.2);
    for _ in 0..60 {
        let m = 0.5 * (a + b);
        if at(&Design { cg_offset_m: m, ..t6 }, 0.1)?.sinkage_rear_m < 0.1 {
            a = m;
        } else {
            b = m;
        }
    }
    r.note(
        "largest CG offset behind the mid-point with rear sinkage ≤ 100 mm, m",
        "–",
        &sig(a, 3),
        "MODEL.md: e ≈ 0.0376 m",
    );

    r.section(
        "Design figures and the centre of gravity (MODEL.md sections 3, 7 and 8)",
        "Numbers the paper reads off its Figs. 4–12.",
    );
    let z100 = geometry::contact_angle_rad(0.0, 0.10, 0.20).to_degrees();
    r.num(
        "entry angle at 100 mm sinkage, 0.40 m idler, deg (Fig. 9)",
        78.0,
        z100,
        3,
        0.5,
        &format!(
            "Eq. 6 gives {}° for a level track; 78° needs z/R = 1 − cos 78° = {}",
            sig(z100, 3),
            sig(1.0 - 78f64.to_radians().cos(), 3)
        ),
    );
    let behind30 = Design { cg_offset_m: 0.30, ..t6 };
    let (s30, p30) = peak(&behind30)?;
    let (s0, p0) = peak(&level)?;
    r.num(
        "peak η, CG 300 mm behind, % (Fig. 12)",
        79.8,
        100.0 * p30.tractive_efficiency,
        3,
        0.5,
        &format!(
            "the model's CG effect is small: {} points from the mid-point to 300 mm behind",
            sig(100.0 * (p30.tractive_efficiency - p0.tractive_efficiency), 2)
        ),
    );
    r.num("slip of that peak, %", 11.0, 100.0 * s30, 3, 1.0, "the model peaks earlier");
    r.num(
        "peak η, CG at the mid-point, % (Fig. 12)",
        70.5,
        100.0 * p0.tractive_efficiency,
        3,
        0.5,
        "the model's level track is almost as efficient as the rear-CG one",
    );
    r.num("slip of that peak, %", 12.0, 100.0 * s0, 3, 1.0, "the model peaks earlier");
    r.num(
        "η gain, CG 200 mm behind vs mid-point, at 10 % slip, %",
        13.2,
        100.0 * (p10.tractive_efficiency / l10.tractive_efficiency - 1.0),
        3,
        0.5,
        &format!(
            "the paper's rear-CG gain (70.5 → 79.8 % peak) is not in Eq. 1–33: the model's peaks are {} → {} %",
            sig(100.0 * p0.tractive_efficiency, 3),
            sig(100.0 * p30.tractive_efficiency, 3)
        ),
    );
    let ahead30 = at(&Design { cg_offset_m: -0.30, ..t6 }, 0.10)?;
    r.num(
        "η, CG 30 cm ahead (Conclusion), at 10 % slip, %",
        73.0,
        100.0 * ahead30.tractive_efficiency,
        3,
        0.5,
        "the Conclusion's CG 30 cm ahead contradicts Table 6's 20 cm behind",
    );
    r.num(
        "η gain, CG 30 cm ahead vs mid-point (Conclusion), %",
        11.75,
        100.0 * (ahead30.tractive_efficiency / l10.tractive_efficiency - 1.0),
        3,
        0.5,
        "moving the CG forward lowers η in the model",
    );
    r.num(
        "η at 18 % slip, entry angle 78°, D_rs = 400 mm, % (Fig. 10)",
        70.5,
        100.0 * at(&t6, 0.18)?.tractive_efficiency,
        3,
        0.5,
        "the model's η at 18 % slip is higher",
    );
    r.num(
        "η at D_rs/T_p = 4, at 10 % slip, % (Fig. 7)",
        71.25,
        100.0 * p10.tractive_efficiency,
        4,
        0.5,
        "the paper does not say at which slip; at 10 % the model gives more",
    );
    r.num(
        "largest motion-resistance coefficient of the 300 × 2000 mm track, %",
        5.4,
        100.0 * p10.motion_resistance_coeff,
        3,
        0.05,
        &format!(
            "contradicts the paper's own 6.8–7.9 %; the model gives {} %",
            sig(100.0 * p10.motion_resistance_coeff, 3)
        ),
    );
    // Fig. 6 trends (uniform pressure, e = 0).
    for (w, paper_b, paper_l) in [(13.73, 18.12, -21.09), (17.65, 16.99, -24.07), (21.58, 24.12, -24.5)] {
        let coeff = |b: f64, l: f64| -> Result<f64> {
            Ok(at(&Design { weight_kn: w, track_width_m: b, contact_length_m: l, ..level }, 0.1)?
                .motion_resistance_coeff)
        };
        let db = 100.0 * (coeff(0.4, 2.0)? / coeff(0.2, 2.0)? - 1.0);
        let dl = 100.0 * (coeff(0.3, 2.2)? / coeff(0.3, 1.3)? - 1.0);
        r.num(
            &format!("motion-resistance coefficient change, B 0.2 → 0.4 m at {w} kN, % (Fig. 6a)"),
            paper_b,
            db,
            4,
            1.0,
            "the model's coefficient falls with width; the paper says it rises",
        );
        r.num(
            &format!("motion-resistance coefficient change, L 1.3 → 2.2 m at {w} kN, % (Fig. 6b)"),
            paper_l,
            dl,
            4,
            1.0,
            "same sign, different size",
        );
    }
    let mr = 0.39 * 19.62 * 2.0 / 4.0;
    r.note(
        "turning-moment resistance μ_l W L/4, N·m (Fig. 7–8)",
        "3800",
        &format!("{:.0}", 1000.0 * mr),
        "by construction: μ_l = 0.39 is chosen to match (MODEL.md section 2)",
    );
    r.note("sprocket torque when turning, N·m", "4900", "–", "not reproducible: the paper gives no turning model");

    r.section(
        "The paper as printed (`literal` variant, Table 1's K = 0.0119 m)",
        "Wong's peak shear law and i_mp = (i_fi + i_rs)/2, with Table 1's K: why the printed equations cannot give the \
         paper's efficiencies.",
    );
    let mut tk = terrain;
    tk.shear_modulus_m = 0.0119;
    let lit = |d: &Design| eval(d, &tk, 0.10, Variant::Literal);
    let lt6 = lit(&t6)?;
    let llv = lit(&level)?;
    r.num(
        "η at 10 % slip, e = +0.20, %",
        75.5,
        100.0 * lt6.tractive_efficiency,
        3,
        0.5,
        "Wong's peak law with K = 1.19 cm has collapsed by 10 % slip on a 2 m track",
    );
    r.num("η at 10 % slip, e = 0, %", 75.5, 100.0 * llv.tractive_efficiency, 3, 0.5, "as above");
    r.note("drawbar pull at 10 % slip, e = 0, kN", "–", &sig(llv.drawbar_pull_kn, 3), "MODEL.md: ≈ 0.773 kN");

    r.section(
        "Inconsistencies inside the paper (MODEL.md section 8)",
        "Numbers the paper gives twice, differently. trackopt uses Table 6 where the two disagree.",
    );
    r.note(
        "CG location",
        "200 mm behind (Table 6) / 300 mm behind (text) / 30 cm ahead (Conclusion)",
        "+0.20 m",
        "Table 6 used",
    );
    r.note("road-wheel diameter, m", "0.22 (Table 6) / 0.24 (Conclusion)", "0.22", "Table 6 used");
    r.note("road-wheel spacing, m", "0.225 (Table 6) / 0.245 (assumptions)", "0.225", "Table 6 used");
    r.note("payload, kN", "9.81 (Table 6) / 5.88, 5.89 (text)", "in W = 19.62", "W is used as a whole");
    r.num(
        "outside sprocket diameter D_rs + H/2 (text: 460 mm), mm",
        460.0,
        1000.0 * (0.40 + 0.06 / 2.0),
        3,
        0.5,
        "D_rs + H/2 = 430 mm; 460 mm would be D_rs + H",
    );

    // --- Section 4: Kubota ----------------------------------------------------------------
    let kubota = Problem::from_file(&root.join("problems/kubota-rc20p.json"))?;
    let v = crate::validate::validation(&kubota)?;
    r.section(
        "Validation against the Kubota RC20P (Tables 2–5; MODEL.md section 4)",
        "Predicted − measured on the cleaned data (`data/kubota_rc20p.csv`). The paper's Table 4 was computed on \
         the printed data with its copy errors; Table 5's on the same data as here.",
    );
    let missing = || Error::Data {
        file: kubota.relative_path(&kubota.raw.validation.as_ref().map_or(String::new(), |s| s.data.clone())),
        row: None,
        column: Some("dp_predicted_kn, te_predicted_pct".into()),
        message: "reproduce needs the paper's predictions beside the measurements".into(),
    };
    let dp = v.drawbar_pull_paper.as_ref().ok_or_else(missing)?;
    let te = v.tractive_efficiency_paper.as_ref().ok_or_else(missing)?;
    r.num(
        "paper's DP prediction: mean difference, kN (Table 4)",
        0.7299,
        dp.mean,
        4,
        0.0005,
        "Table 4 used the printed measured column with its copy errors; this is the cleaned data",
    );
    r.num("paper's DP prediction: SD, kN (Table 4)", 0.6198, dp.sd, 4, 0.0005, "as above");
    r.num("paper's DP prediction: SE, kN (Table 4)", 0.1422, dp.se, 4, 0.0005, "as above");
    r.num("paper's DP prediction: t (Table 4)", 5.133, dp.t, 4, 0.005, "as above");
    r.num("paper's DP prediction: RMSE, kN (MODEL.md)", 0.920, dp.rmse, 3, 0.0005, "");
    r.num("paper's TE prediction: mean difference, points (Table 5)", 1.7698, te.mean, 5, 0.0005, "");
    r.num("paper's TE prediction: SD, points (Table 5)", 2.3788, te.sd, 5, 0.0005, "");
    r.num("paper's TE prediction: SE, points (Table 5)", 0.5457, te.se, 4, 0.0005, "");
    r.num("paper's TE prediction: t (Table 5)", 3.2429, te.t, 5, 0.0005, "");
    r.num("paper's TE prediction: p (Table 5)", 0.0045, te.p_two_sided, 2, 0.00005, "");
    r.num("paper's TE prediction: RMSE, points (MODEL.md)", 2.91, te.rmse, 3, 0.005, "");
    r.num(
        "trackopt DP RMSE, kN (MODEL.md: ≈ 2.8)",
        0.920,
        v.drawbar_pull_trackopt.rmse,
        3,
        0.05,
        "the model's resistance is too high for this vehicle (below)",
    );
    r.num("trackopt TE RMSE, points (MODEL.md: ≈ 15)", 2.91, v.tractive_efficiency_trackopt.rmse, 3, 0.5, "as above");
    // Resistance implied by Tables 2 and 3: η = (1 − i)·DP/F, so R = F − DP = DP((1 − i)/η − 1).
    let implied: Vec<(f64, f64)> = v
        .rows
        .iter()
        .filter_map(|row| Some((row.slip, row.dp_paper_kn? * ((1.0 - row.slip) / (row.te_paper_pct? / 100.0) - 1.0))))
        .collect();
    let low: Vec<String> = implied
        .iter()
        .filter(|(s, _)| *s > 0.015 && *s < 0.045)
        .map(|(s, x)| format!("{} at {:.0} %", sig(*x, 2), 100.0 * s))
        .collect();
    let (min_i, max_i) =
        implied.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (_, x)| (a.min(*x), b.max(*x)));
    r.note(
        "motion resistance implied by Tables 2–3, R = DP((1 − i)/η − 1), kN",
        &format!("{} (range {}–{} over 1–50 %)", low.join(", "), sig(min_i, 2), sig(max_i, 2)),
        &format!("{} at every slip", sig(v.resistance_trackopt_kn, 3)),
        "**not reproduced**: the paper's resistance is several times smaller at low slip and rises with slip; \
         Eq. 21–28 give a constant. MODEL.md quotes ≈ 0.22 kN; this reading of Tables 2–3 gives the values shown.",
    );
    let row1 = &v.rows[0];
    r.note(
        "TE at 1 % slip (Table 3)",
        &format!("{} % predicted", row1.te_paper_pct.map_or("–".into(), |x| sig(x, 3))),
        &format!("{} %", sig(row1.te_trackopt_pct, 3)),
        "the paper's 1 % row contradicts the rest of its table (≈ 60 % at 2 %)",
    );
    r.flush();
    r.out.push_str(
        "The calibration issue fits terrain parameters to the Kubota data; see `results/` for its report when it lands.\n",
    );
    Ok(r.out)
}
