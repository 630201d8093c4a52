//! The paper's numbers reproduced: every number docs/MODEL.md lists (§3, §7 and §8), the paper's
//! value beside trackopt's, the difference, and a verdict ([`reproduce`], a typed
//! [`Reproduction`]). `trackopt reproduce` prints it as a report (committed as
//! `results/reproduction.md`; a test checks the committed file against a fresh run) or as JSON.
//!
//! The checks are data (`SECTIONS`): each row holds the paper's value, how trackopt computes
//! its own from the numbers of one context of computed results, and its verdict rule; [`reproduce`]
//! is one loop over them.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::model::{evaluate, geometry, preset, Design, Operating, Performance, Terrain, Variant};
use crate::problem::Problem;
use crate::sweep::peak_efficiency;
use crate::table::sig;
use crate::validate::{Scores, Validation};
use crate::version::SchemaVersion;

/// Text of a check: fixed, or made from the computed numbers.
#[derive(Clone, Copy)]
enum Text {
    Fixed(&'static str),
    Made(fn(&Ctx) -> String),
}

impl Text {
    fn get(self, c: &Ctx) -> String {
        match self {
            Text::Fixed(s) => s.to_string(),
            Text::Made(f) => f(c),
        }
    }
}

/// One check of a paper number.
#[derive(Clone, Copy)]
enum Check {
    /// A number: *reproduced* when |trackopt − paper| ≤ `tol`, else "**not reproduced**: " and
    /// `reason`. Both values are printed to `digits` significant figures.
    Num { what: &'static str, paper: f64, digits: usize, tol: f64, ours: fn(&Ctx) -> f64, reason: Text },
    /// A statement: the paper's text, trackopt's, and a verdict worked out from the numbers.
    Note { what: Text, paper: Text, ours: Text, verdict: Text },
}

/// A section of the report: a title, an introduction and its checks.
struct Section {
    title: &'static str,
    intro: &'static str,
    checks: &'static [Check],
}

const fn num(
    what: &'static str,
    paper: f64,
    digits: usize,
    tol: f64,
    ours: fn(&Ctx) -> f64,
    reason: &'static str,
) -> Check {
    Check::Num { what, paper, digits, tol, ours, reason: Text::Fixed(reason) }
}

const fn note(what: &'static str, paper: &'static str, ours: fn(&Ctx) -> String, verdict: fn(&Ctx) -> String) -> Check {
    Check::Note {
        what: Text::Fixed(what),
        paper: Text::Fixed(paper),
        ours: Text::Made(ours),
        verdict: Text::Made(verdict),
    }
}

const fn fixed(what: &'static str, paper: &'static str, ours: &'static str, verdict: &'static str) -> Check {
    Check::Note {
        what: Text::Fixed(what),
        paper: Text::Fixed(paper),
        ours: Text::Fixed(ours),
        verdict: Text::Fixed(verdict),
    }
}

/// Everything the checks read: the model's numbers at the designs and slips the paper reports.
struct Ctx {
    /// The paper's Table 6 design.
    t6: Design,
    /// Table 6 at 10 % slip, and the same with the CG at the mid-point (e = 0).
    p10: Performance,
    l10: Performance,
    /// Uniform sinkage (e = 0) at 11.77, 17.65 and 21.52 kN, mm.
    sinkage_w_mm: [f64; 3],
    /// At 5, 10, 15 and 20 % slip: motion-resistance coefficient, drawbar-pull coefficient and η, %.
    resistance_pct: [f64; 4],
    drawbar_pct: [f64; 4],
    eta_pct: [f64; 4],
    /// Slip and η of Table 6's peak efficiency, of the CG 0.30 m behind and of the level track.
    peak_t6: (f64, f64),
    peak_behind30: (f64, f64),
    peak_level: (f64, f64),
    /// Eq. 36 on Table 6: the real quotient and the wheels, then with a 460 mm sprocket.
    wheels: (f64, u32),
    wheels_460: (f64, u32),
    /// Largest CG offset with rear sinkage ≤ 100 mm, m.
    cg_limit_m: f64,
    /// Entry angle at 100 mm sinkage, 0.40 m idler, level track, deg (Eq. 6).
    entry_100_deg: f64,
    /// η at 10 % slip with the CG 0.30 m ahead, and η at 18 % slip.
    eta_ahead30: f64,
    eta_18: f64,
    /// Fig. 6: motion-resistance coefficient change, B 0.2 → 0.4 m and L 1.3 → 2.2 m, %, at
    /// 13.73, 17.65 and 21.58 kN.
    fig6: [(f64, f64); 3],
    /// The `literal` variant with Table 1's K at 10 % slip: Table 6 and the level track.
    literal_t6: Performance,
    literal_level: Performance,
    /// The Kubota validation, and the paper's own DP and TE predictions scored.
    kubota: Validation,
    dp_paper: Scores,
    te_paper: Scores,
}

const WEIGHTS_FIG6_KN: [f64; 3] = [13.73, 17.65, 21.58];

fn eval(d: &Design, t: &Terrain, slip: f64, v: Variant) -> Result<Performance> {
    evaluate(d, t, &Operating { slip }, v).map_err(|e| Error::Runtime(format!("reproduce: {e}")))
}

impl Ctx {
    /// Computes every number of the report. `kubota_problem` is the bundled
    /// `problems/kubota-rc20p.json` (Tables 2–5 beside its data).
    fn new(kubota_problem: &Problem) -> Result<Ctx> {
        let terrain = preset("sepang-undrained-design").expect("preset exists").terrain;
        let t6 = Design::table6();
        let level = Design { cg_offset_m: 0.0, ..t6 };
        let at = |d: &Design, s: f64| eval(d, &terrain, s, Variant::Default);
        let peak = |d: &Design| -> Result<(f64, f64)> {
            let (s, p) =
                peak_efficiency(d, &terrain, Variant::Default, 0.01, 0.5).map_err(|e| Error::Runtime(e.to_string()))?;
            Ok((s, p.tractive_efficiency))
        };
        let slips = [0.05, 0.10, 0.15, 0.20];
        let mut by_slip = [(0.0, 0.0, 0.0); 4];
        for (k, s) in slips.iter().enumerate() {
            let p = at(&t6, *s)?;
            by_slip[k] =
                (100.0 * p.motion_resistance_coeff, 100.0 * p.drawbar_pull_coeff, 100.0 * p.tractive_efficiency);
        }
        let mut sinkage_w_mm = [0.0; 3];
        for (k, w) in [11.77, 17.65, 21.52].iter().enumerate() {
            sinkage_w_mm[k] = 1000.0 * at(&Design { weight_kn: *w, ..level }, 0.10)?.max_sinkage_m;
        }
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
        let mut fig6 = [(0.0, 0.0); 3];
        for (k, w) in WEIGHTS_FIG6_KN.iter().enumerate() {
            let coeff = |b: f64, l: f64| -> Result<f64> {
                let d = Design { weight_kn: *w, track_width_m: b, contact_length_m: l, ..level };
                Ok(at(&d, 0.1)?.motion_resistance_coeff)
            };
            fig6[k] = (
                100.0 * (coeff(0.4, 2.0)? / coeff(0.2, 2.0)? - 1.0),
                100.0 * (coeff(0.3, 2.2)? / coeff(0.3, 1.3)? - 1.0),
            );
        }
        let mut tk = terrain;
        tk.shear_modulus_m = 0.0119;
        let kubota = crate::validate::validation(kubota_problem)?;
        let missing = || Error::Data {
            file: kubota_problem
                .relative_path(&kubota_problem.raw.validation.as_ref().map_or(String::new(), |s| s.data.clone())),
            row: None,
            column: Some("dp_predicted_kn, te_predicted_pct".into()),
            message: "reproduce needs the paper's predictions beside the measurements".into(),
        };
        Ok(Ctx {
            t6,
            p10: at(&t6, 0.10)?,
            l10: at(&level, 0.10)?,
            sinkage_w_mm,
            resistance_pct: by_slip.map(|x| x.0),
            drawbar_pct: by_slip.map(|x| x.1),
            eta_pct: by_slip.map(|x| x.2),
            peak_t6: peak(&t6)?,
            peak_behind30: peak(&Design { cg_offset_m: 0.30, ..t6 })?,
            peak_level: peak(&level)?,
            wheels: geometry::max_road_wheels(geometry::road_wheel_room_m(2.0, 0.40, 0.40), 0.225),
            wheels_460: geometry::max_road_wheels(geometry::road_wheel_room_m(2.0, 0.46, 0.40), 0.225),
            cg_limit_m: a,
            entry_100_deg: geometry::contact_angle_rad(0.0, 0.10, 0.20).to_degrees(),
            eta_ahead30: at(&Design { cg_offset_m: -0.30, ..t6 }, 0.10)?.tractive_efficiency,
            eta_18: at(&t6, 0.18)?.tractive_efficiency,
            fig6,
            literal_t6: eval(&t6, &tk, 0.10, Variant::Literal)?,
            literal_level: eval(&level, &tk, 0.10, Variant::Literal)?,
            dp_paper: kubota.drawbar_pull_paper.clone().ok_or_else(missing)?,
            te_paper: kubota.tractive_efficiency_paper.clone().ok_or_else(missing)?,
            kubota,
        })
    }

    /// The lowest and highest η over 5–20 % slip, %.
    fn eta_range(&self) -> (f64, f64) {
        self.eta_pct.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)))
    }

    /// Motion resistance implied by Tables 2 and 3: η = (1 − i)·DP/F, so R = F − DP = DP((1 − i)/η − 1).
    fn implied_resistance(&self) -> Vec<(f64, f64)> {
        let rows = self.kubota.rows.iter();
        rows.filter_map(|r| Some((r.slip, r.dp_paper_kn? * ((1.0 - r.slip) / (r.te_paper_pct? / 100.0) - 1.0))))
            .collect()
    }
}

/// Why Table 6's L_c = 5.90 m is not reproduced: the belt geometry of `geometry::track_length_m`
/// with the other readings tried.
fn track_length_reason(c: &Ctx) -> String {
    let t6 = &c.t6;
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
    format!(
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
    )
}

fn reproduced_if(ok: bool) -> String {
    if ok { "reproduced" } else { "**not reproduced**" }.to_string()
}

/// The report's sections and their checks, in order.
const SECTIONS: &[Section] = &[
    Section {
        title: "Table 6 design: pressure, sinkage, resistance, efficiency (docs/MODEL.md §3)",
        intro: "The paper's performance claims for its chosen design.",
        checks: &[
            num("mean ground pressure, kPa", 16.35, 4, 0.005, |c| c.p10.ground_pressure_kpa, ""),
            num("uniform sinkage (e = 0), mm", 90.0, 3, 0.5, |c| 1000.0 * c.l10.max_sinkage_m, ""),
            num("uniform sinkage at 11.77 kN, mm", 61.0, 3, 0.5, |c| c.sinkage_w_mm[0], SINKAGE_REASON),
            num("uniform sinkage at 17.65 kN, mm", 81.8, 3, 0.5, |c| c.sinkage_w_mm[1], SINKAGE_REASON),
            num("uniform sinkage at 21.52 kN, mm", 110.0, 3, 0.5, |c| c.sinkage_w_mm[2], SINKAGE_REASON),
            num(
                "internal resistance R_in, kN",
                0.75,
                3,
                0.005,
                |c| c.p10.internal_kn,
                "0.75 kN needs 3000 kg, the payload counted twice; 19.62 kN is 2000 kg and 0.504 kN",
            ),
            num("motion-resistance coefficient at 5 % slip, %", 7.23, 3, 0.05, |c| c.resistance_pct[0], CONSTANT_R),
            num("motion-resistance coefficient at 10 % slip, %", 7.9, 3, 0.05, |c| c.resistance_pct[1], CONSTANT_R),
            num("motion-resistance coefficient at 15 % slip, %", 8.67, 3, 0.05, |c| c.resistance_pct[2], CONSTANT_R),
            num("motion-resistance coefficient at 20 % slip, %", 10.19, 3, 0.05, |c| c.resistance_pct[3], CONSTANT_R),
            num(
                "drawbar-pull coefficient at 5 % slip, %",
                25.22,
                4,
                0.05,
                |c| c.drawbar_pct[0],
                "the model's thrust at 5 % slip is lower",
            ),
            num(
                "drawbar-pull coefficient at 20 % slip, %",
                47.0,
                3,
                0.5,
                |c| c.drawbar_pct[3],
                "the model's thrust at 20 % slip is lower",
            ),
            num(
                "tractive efficiency at 5 % slip (sub-block 1), %",
                72.2,
                4,
                0.5,
                |c| c.eta_pct[0],
                "within 1 point; the paper does not print the K it used (0.077 m is inferred from Table 2)",
            ),
            num("tractive efficiency at 10 % slip (sub-block 1), %", 75.5, 4, 0.5, |c| c.eta_pct[1], ""),
            num("tractive efficiency at 15 % slip (sub-block 1), %", 72.5, 4, 0.5, |c| c.eta_pct[2], ""),
            num(
                "tractive efficiency at 20 % slip (sub-block 1), %",
                65.98,
                4,
                0.5,
                |c| c.eta_pct[3],
                "past the peak the paper's η falls faster than a Janosi–Hanamoto thrust allows",
            ),
            note(
                "tractive efficiency over 5–20 % slip (Abstract), %",
                "74–77",
                |c| format!("{}–{}", sig(c.eta_range().0, 3), sig(c.eta_range().1, 3)),
                |c| {
                    let (lo, hi) = c.eta_range();
                    if lo >= 73.5 && hi <= 77.5 {
                        "reproduced".into()
                    } else {
                        "**not reproduced**: the paper's own 5 and 20 % values (72.2, 65.98) are outside its 74–77 % too"
                            .into()
                    }
                },
            ),
            note(
                "slip of peak tractive efficiency",
                "10 % (\"maximum … at 10 % slippage\")",
                |c| format!("{:.1} % (η = {})", 100.0 * c.peak_t6.0, sig(c.peak_t6.1, 4)),
                |c| {
                    if (c.peak_t6.0 - 0.10).abs() <= 0.015 {
                        "reproduced (within the paper's 5 % slip grid)".into()
                    } else {
                        "**not reproduced**".into()
                    }
                },
            ),
            num(
                "sprocket speed fluctuation (D_rs/T_p = 4), %",
                3.17,
                3,
                0.006,
                |c| 100.0 * c.p10.speed_fluctuation,
                "",
            ),
            num("road wheels that fit, pitch diameters (Eq. 36)", 7.11, 3, 0.005, |c| c.wheels.0, ""),
            note("road wheels per side", "7", |c| c.wheels.1.to_string(), |c| reproduced_if(c.wheels.1 == 7)),
            note(
                "road wheels with the 460 mm outside sprocket diameter",
                "7 (6.98, rounded)",
                |c| format!("{} → ⌊⌋ = {}", sig(c.wheels_460.0, 3), c.wheels_460.1),
                |_| "the paper rounds 6.98 up; a floor (the wheels must fit) gives 6".into(),
            ),
            num(
                "empty road-wheel slots, Eq. 36 quotient − n",
                7.11 - 7.0,
                2,
                0.005,
                |c| c.p10.road_wheel_spare_slots,
                "",
            ),
            num("idler centre, y coordinate (sprocket centre at 0), m", 0.0, 2, 1e-12, |c| c.p10.idler_center_y_m, ""),
            Check::Num {
                what: "track total length per side L_c, m",
                paper: 5.90,
                digits: 3,
                tol: 0.005,
                ours: |c| c.p10.track_length_m,
                reason: Text::Made(track_length_reason),
            },
        ],
    },
    Section {
        title: "Limits at the Table 6 design (a finding the tool reports)",
        intro:
            "The paper checks its limits at the mean pressure and the uniform sinkage. With the CG 0.20 m behind the \
                mid-point, the linear pressure of a rigid track puts far more under the sprocket.",
        checks: &[
            note(
                "peak ground pressure (under the sprocket), kPa",
                "16 (\"6 % below 17\")",
                |c| sig(c.p10.peak_ground_pressure_kpa, 4),
                |c| {
                    if c.p10.peak_ground_pressure_kpa > 17.0 { "**breaks the 17 kPa limit**" } else { "within 17 kPa" }
                        .into()
                },
            ),
            note(
                "sinkage under the sprocket, mm",
                "90 (\"10 % less than 100\")",
                |c| sig(1000.0 * c.p10.sinkage_rear_m, 4),
                |c| if c.p10.sinkage_rear_m > 0.1 { "**breaks the 100 mm limit**" } else { "within 100 mm" }.into(),
            ),
            note(
                "largest CG offset behind the mid-point with rear sinkage ≤ 100 mm, m",
                "–",
                |c| sig(c.cg_limit_m, 3),
                |_| "docs/MODEL.md: e ≈ 0.0376 m".into(),
            ),
        ],
    },
    Section {
        title: "Design figures and the centre of gravity (docs/MODEL.md §3 and §8)",
        intro: "Numbers the paper reads off its Figs. 4–12.",
        checks: FIGURE_CHECKS,
    },
    Section {
        title: "The paper as printed (`literal` variant, Table 1's K = 0.0119 m)",
        intro:
            "Wong's peak shear law and i_mp = (i_fi + i_rs)/2, with Table 1's K: why the printed equations cannot give \
                the paper's efficiencies.",
        checks: &[
            num(
                "η at 10 % slip, e = +0.20, %",
                75.5,
                3,
                0.5,
                |c| 100.0 * c.literal_t6.tractive_efficiency,
                "Wong's peak law with K = 1.19 cm has collapsed by 10 % slip on a 2 m track",
            ),
            num("η at 10 % slip, e = 0, %", 75.5, 3, 0.5, |c| 100.0 * c.literal_level.tractive_efficiency, "as above"),
            note(
                "drawbar pull at 10 % slip, e = 0, kN",
                "–",
                |c| sig(c.literal_level.drawbar_pull_kn, 3),
                |_| "docs/MODEL.md: ≈ 0.773 kN".into(),
            ),
        ],
    },
    Section {
        title: "Inconsistencies inside the paper (docs/MODEL.md §8)",
        intro: "Numbers the paper gives twice, differently. trackopt uses Table 6 where the two disagree.",
        checks: &[
            fixed(
                "CG location",
                "200 mm behind (Table 6) / 300 mm behind (text) / 30 cm ahead (Conclusion)",
                "+0.20 m",
                "Table 6 used",
            ),
            fixed("road-wheel diameter, m", "0.22 (Table 6) / 0.24 (Conclusion)", "0.22", "Table 6 used"),
            fixed("road-wheel spacing, m", "0.225 (Table 6) / 0.245 (assumptions)", "0.225", "Table 6 used"),
            fixed("payload, kN", "9.81 (Table 6) / 5.88, 5.89 (text)", "in W = 19.62", "W is used as a whole"),
            num(
                "outside sprocket diameter D_rs + H/2 (text: 460 mm), mm",
                460.0,
                3,
                0.5,
                |_| 1000.0 * (0.40 + 0.06 / 2.0),
                "D_rs + H/2 = 430 mm; 460 mm would be D_rs + H",
            ),
        ],
    },
    Section {
        title: "Validation against the Kubota RC20P (Tables 2–5; docs/MODEL.md §7)",
        intro:
            "Predicted − measured on the cleaned data (`data/kubota_rc20p.csv`). The paper's Table 4 was computed on \
                the printed data with its copy errors; Table 5's on the same data as here.",
        checks: KUBOTA_CHECKS,
    },
];

const SINKAGE_REASON: &str = "no reading of Eq. 1 gives both these and 90 mm at 19.62 kN (docs/MODEL.md §8)";
const CONSTANT_R: &str = "no term of Eq. 21–28 depends on slip, so the model's coefficient is constant";
const FIG6A: &str = "the model's coefficient falls with width; the paper says it rises";
const FIG6B: &str = "same sign, different size";
const TABLE4: &str = "Table 4 used the printed measured column with its copy errors; this is the cleaned data";

/// The checks of the design figures and the centre of gravity (Figs. 4–12, the Conclusion).
const FIGURE_CHECKS: &[Check] = &[
    Check::Num {
        what: "entry angle at 100 mm sinkage, 0.40 m idler, deg (Fig. 9)",
        paper: 78.0,
        digits: 3,
        tol: 0.5,
        ours: |c| c.entry_100_deg,
        reason: Text::Made(|c| {
            format!(
                "Eq. 6 gives {}° for a level track; 78° needs z/R = 1 − cos 78° = {}",
                sig(c.entry_100_deg, 3),
                sig(1.0 - 78f64.to_radians().cos(), 3)
            )
        }),
    },
    Check::Num {
        what: "peak η, CG 300 mm behind, % (Fig. 12)",
        paper: 79.8,
        digits: 3,
        tol: 0.5,
        ours: |c| 100.0 * c.peak_behind30.1,
        reason: Text::Made(|c| {
            format!(
                "the model's CG effect is small: {} points from the mid-point to 300 mm behind",
                sig(100.0 * (c.peak_behind30.1 - c.peak_level.1), 2)
            )
        }),
    },
    num("slip of that peak, %", 11.0, 3, 1.0, |c| 100.0 * c.peak_behind30.0, "the model peaks earlier"),
    num(
        "peak η, CG at the mid-point, % (Fig. 12)",
        70.5,
        3,
        0.5,
        |c| 100.0 * c.peak_level.1,
        "the model's level track is almost as efficient as the rear-CG one",
    ),
    num("slip of that peak, %", 12.0, 3, 1.0, |c| 100.0 * c.peak_level.0, "the model peaks earlier"),
    Check::Num {
        what: "η gain, CG 200 mm behind vs mid-point, at 10 % slip, %",
        paper: 13.2,
        digits: 3,
        tol: 0.5,
        ours: |c| 100.0 * (c.p10.tractive_efficiency / c.l10.tractive_efficiency - 1.0),
        reason: Text::Made(|c| {
            format!(
                "the paper's rear-CG gain (70.5 → 79.8 % peak) is not in Eq. 1–33: the model's peaks are {} → {} %",
                sig(100.0 * c.peak_level.1, 3),
                sig(100.0 * c.peak_behind30.1, 3)
            )
        }),
    },
    num(
        "η, CG 30 cm ahead (Conclusion), at 10 % slip, %",
        73.0,
        3,
        0.5,
        |c| 100.0 * c.eta_ahead30,
        "the Conclusion's CG 30 cm ahead contradicts Table 6's 20 cm behind",
    ),
    num(
        "η gain, CG 30 cm ahead vs mid-point (Conclusion), %",
        11.75,
        3,
        0.5,
        |c| 100.0 * (c.eta_ahead30 / c.l10.tractive_efficiency - 1.0),
        "moving the CG forward lowers η in the model",
    ),
    num(
        "η at 18 % slip, entry angle 78°, D_rs = 400 mm, % (Fig. 10)",
        70.5,
        3,
        0.5,
        |c| 100.0 * c.eta_18,
        "the model's η at 18 % slip is higher",
    ),
    num(
        "η at D_rs/T_p = 4, at 10 % slip, % (Fig. 7)",
        71.25,
        4,
        0.5,
        |c| 100.0 * c.p10.tractive_efficiency,
        "the paper does not say at which slip; at 10 % the model gives more",
    ),
    Check::Num {
        what: "largest motion-resistance coefficient of the 300 × 2000 mm track, %",
        paper: 5.4,
        digits: 3,
        tol: 0.05,
        ours: |c| 100.0 * c.p10.motion_resistance_coeff,
        reason: Text::Made(|c| {
            format!(
                "contradicts the paper's own 6.8–7.9 %; the model gives {} %",
                sig(100.0 * c.p10.motion_resistance_coeff, 3)
            )
        }),
    },
    // Fig. 6 trends (uniform pressure, e = 0), at the weights of WEIGHTS_FIG6_KN.
    num(
        "motion-resistance coefficient change, B 0.2 → 0.4 m at 13.73 kN, % (Fig. 6a)",
        18.12,
        4,
        1.0,
        |c| c.fig6[0].0,
        FIG6A,
    ),
    num(
        "motion-resistance coefficient change, L 1.3 → 2.2 m at 13.73 kN, % (Fig. 6b)",
        -21.09,
        4,
        1.0,
        |c| c.fig6[0].1,
        FIG6B,
    ),
    num(
        "motion-resistance coefficient change, B 0.2 → 0.4 m at 17.65 kN, % (Fig. 6a)",
        16.99,
        4,
        1.0,
        |c| c.fig6[1].0,
        FIG6A,
    ),
    num(
        "motion-resistance coefficient change, L 1.3 → 2.2 m at 17.65 kN, % (Fig. 6b)",
        -24.07,
        4,
        1.0,
        |c| c.fig6[1].1,
        FIG6B,
    ),
    num(
        "motion-resistance coefficient change, B 0.2 → 0.4 m at 21.58 kN, % (Fig. 6a)",
        24.12,
        4,
        1.0,
        |c| c.fig6[2].0,
        FIG6A,
    ),
    num(
        "motion-resistance coefficient change, L 1.3 → 2.2 m at 21.58 kN, % (Fig. 6b)",
        -24.5,
        4,
        1.0,
        |c| c.fig6[2].1,
        FIG6B,
    ),
    note(
        "turning-moment resistance μ_l W L/4, N·m (Fig. 7–8)",
        "3800",
        |_| format!("{:.0}", 1000.0 * 0.39 * 19.62 * 2.0 / 4.0),
        |_| "by construction: μ_l = 0.39 is chosen to match (docs/MODEL.md §3)".into(),
    ),
    fixed("sprocket torque when turning, N·m", "4900", "–", "not reproducible: the paper gives no turning model"),
];

/// The checks of the Kubota validation (Tables 2–5).
const KUBOTA_CHECKS: &[Check] = &[
    num("paper's DP prediction: mean difference, kN (Table 4)", 0.7299, 4, 0.0005, |c| c.dp_paper.mean, TABLE4),
    num("paper's DP prediction: SD, kN (Table 4)", 0.6198, 4, 0.0005, |c| c.dp_paper.sd, "as above"),
    num("paper's DP prediction: SE, kN (Table 4)", 0.1422, 4, 0.0005, |c| c.dp_paper.se, "as above"),
    num("paper's DP prediction: t (Table 4)", 5.133, 4, 0.005, |c| c.dp_paper.t, "as above"),
    num("paper's DP prediction: RMSE, kN (docs/MODEL.md)", 0.920, 3, 0.0005, |c| c.dp_paper.rmse, ""),
    num("paper's TE prediction: mean difference, points (Table 5)", 1.7698, 5, 0.0005, |c| c.te_paper.mean, ""),
    num("paper's TE prediction: SD, points (Table 5)", 2.3788, 5, 0.0005, |c| c.te_paper.sd, ""),
    num("paper's TE prediction: SE, points (Table 5)", 0.5457, 4, 0.0005, |c| c.te_paper.se, ""),
    num("paper's TE prediction: t (Table 5)", 3.2429, 5, 0.0005, |c| c.te_paper.t, ""),
    num("paper's TE prediction: p (Table 5)", 0.0045, 2, 0.00005, |c| c.te_paper.p_two_sided, ""),
    num("paper's TE prediction: RMSE, points (docs/MODEL.md)", 2.91, 3, 0.005, |c| c.te_paper.rmse, ""),
    num(
        "trackopt DP RMSE, kN (docs/MODEL.md: ≈ 2.8)",
        0.920,
        3,
        0.05,
        |c| c.kubota.drawbar_pull_trackopt.rmse,
        "the model's resistance is too high for this vehicle (below)",
    ),
    num(
        "trackopt TE RMSE, points (docs/MODEL.md: ≈ 15)",
        2.91,
        3,
        0.5,
        |c| c.kubota.tractive_efficiency_trackopt.rmse,
        "as above",
    ),
    Check::Note {
        what: Text::Fixed("motion resistance implied by Tables 2–3, R = DP((1 − i)/η − 1), kN"),
        paper: Text::Made(|c| {
            let implied = c.implied_resistance();
            let low: Vec<String> = implied
                .iter()
                .filter(|(s, _)| *s > 0.015 && *s < 0.045)
                .map(|(s, x)| format!("{} at {:.0} %", sig(*x, 2), 100.0 * s))
                .collect();
            let (lo, hi) =
                implied.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (_, x)| (a.min(*x), b.max(*x)));
            format!("{} (range {}–{} over 1–50 %)", low.join(", "), sig(lo, 2), sig(hi, 2))
        }),
        ours: Text::Made(|c| format!("{} at every slip", sig(c.kubota.resistance_trackopt_kn, 3))),
        verdict: Text::Fixed(
            "**not reproduced**: the paper's resistance is several times smaller at low slip and rises with slip; \
             Eq. 21–28 give a constant. An earlier reading quoted ≈ 0.22 kN; this reading of Tables 2–3 gives the values shown.",
        ),
    },
    Check::Note {
        what: Text::Fixed("TE at 1 % slip (Table 3)"),
        paper: Text::Made(|c| {
            format!("{} % predicted", c.kubota.rows[0].te_paper_pct.map_or("–".into(), |x| sig(x, 3)))
        }),
        ours: Text::Made(|c| format!("{} %", sig(c.kubota.rows[0].te_trackopt_pct, 3))),
        verdict: Text::Fixed("the paper's 1 % row contradicts the rest of its table (≈ 60 % at 2 %)"),
    },
];

/// The result of one check.
fn outcome(check: &Check, c: &Ctx) -> PaperCheck {
    match *check {
        Check::Num { what, paper, digits, tol, ours, reason } => {
            let ours = ours(c);
            let d = ours - paper;
            let reproduced = d.abs() <= tol;
            let verdict =
                if reproduced { "reproduced".to_string() } else { format!("**not reproduced**: {}", reason.get(c)) };
            PaperCheck {
                quantity: what.to_string(),
                paper: sig(paper, digits),
                trackopt: sig(ours, digits),
                verdict,
                numbers: Some(CheckNumbers { paper, trackopt: ours, difference: d, tolerance: tol, reproduced }),
            }
        }
        Check::Note { what, paper, ours, verdict } => PaperCheck {
            quantity: what.get(c),
            paper: paper.get(c),
            trackopt: ours.get(c),
            verdict: verdict.get(c),
            numbers: None,
        },
    }
}

/// The numbers of a check that compares one number: the paper's, trackopt's, their difference
/// (trackopt − paper), the tolerance (the paper's own rounding, or the stated one) and whether
/// the difference is within it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct CheckNumbers {
    pub paper: f64,
    pub trackopt: f64,
    pub difference: f64,
    pub tolerance: f64,
    pub reproduced: bool,
}

/// One paper number or statement checked: the quantity, the paper's value and trackopt's as
/// printed (to the paper's significant figures), and the verdict (`reproduced`, or
/// `**not reproduced**:` and why). A check of one number also has its [`CheckNumbers`]; a
/// statement (a range, a claim) has its verdict in words only.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct PaperCheck {
    pub quantity: String,
    pub paper: String,
    pub trackopt: String,
    pub verdict: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub numbers: Option<CheckNumbers>,
}

/// A section of the reproduction: its title, what it checks, and its checks.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ReproductionSection {
    pub title: String,
    pub intro: String,
    pub checks: Vec<PaperCheck>,
}

/// Every paper number docs/MODEL.md lists, checked (`trackopt reproduce --format json`). Terrain
/// `sepang-undrained-design`, model `default`, design Table 6 (e = +0.20 m) unless a check says
/// otherwise.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Reproduction {
    /// The version of this JSON (`crate::version`).
    #[serde(default)]
    pub schema_version: SchemaVersion,
    pub sections: Vec<ReproductionSection>,
}

impl Reproduction {
    /// Every check, in order.
    pub fn checks(&self) -> impl Iterator<Item = &PaperCheck> {
        self.sections.iter().flat_map(|s| s.checks.iter())
    }
}

/// Reproduces the paper's numbers. `kubota_problem` is the bundled `problems/kubota-rc20p.json`
/// (the Kubota validation of Tables 2–5, with the paper's predictions beside the measurements).
pub fn reproduce(kubota_problem: &Problem) -> Result<Reproduction> {
    let c = Ctx::new(kubota_problem)?;
    Ok(Reproduction {
        schema_version: SchemaVersion::CURRENT,
        sections: SECTIONS
            .iter()
            .map(|s| ReproductionSection {
                title: s.title.to_string(),
                intro: s.intro.to_string(),
                checks: s.checks.iter().map(|check| outcome(check, &c)).collect(),
            })
            .collect(),
    })
}
