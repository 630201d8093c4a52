//! docs/MODEL.md §3: the numbers the default model must give for the Table 6 design on the
//! `sepang-undrained-design` terrain, to 4 significant figures.

use trackopt::model::{evaluate, preset, Design, Operating, Performance, Variant};

fn design_terrain() -> trackopt::model::Terrain {
    preset("sepang-undrained-design").unwrap().terrain
}

fn eval(e: f64, slip: f64) -> Performance {
    let d = Design { cg_offset_m: e, ..Design::table6() };
    evaluate(&d, &design_terrain(), &Operating { slip }, Variant::Default).unwrap()
}

/// Asserts agreement to 4 significant figures. The reference values are themselves rounded to 4
/// figures by an independent implementation, so a value that sits on a rounding edge (η at 15 %
/// slip: 0.728049 here, printed 0.7281 there) may differ by one unit of the 4th figure.
#[track_caller]
fn sig4(actual: f64, expected: f64) {
    let tol = 10f64.powf(expected.abs().log10().floor() - 3.0);
    assert!((actual - expected).abs() <= tol, "got {actual}, expected {expected} (±{tol})");
}

#[test]
fn level_cg_at_ten_percent() {
    let p = eval(0.0, 0.10);
    sig4(p.ground_pressure_kpa, 16.35);
    sig4(p.hydraulic_diameter_m, 0.52174);
    for z in [p.sinkage_front_m, p.sinkage_main_m, p.sinkage_rear_m] {
        sig4(z, 0.09035);
    }
    assert_eq!(p.trim_angle_deg, 0.0);
    sig4(p.entry_angle_deg, 56.75);
    sig4(p.exit_angle_deg, 56.75);
    sig4(p.slip_front, 0.2401);
    sig4(p.slip_rear, 0.2401);
    sig4(p.thrust_kn, 7.699);
    sig4(p.compaction_kn, 0.4355);
    sig4(p.bulldozing_kn, 0.3920);
    sig4(p.internal_kn, 0.504);
    sig4(p.motion_resistance_coeff, 0.06786);
    sig4(p.drawbar_pull_kn, 6.368);
    sig4(p.drawbar_pull_coeff, 0.3245);
    sig4(p.tractive_efficiency, 0.7444);
    sig4(p.engine_power_kw, 21.39);
    sig4(p.drawbar_power_kw, 15.92);
    sig4(p.speed_fluctuation, 0.03175);
}

#[test]
fn table6_cg_behind_at_ten_percent() {
    let p = eval(0.20, 0.10);
    sig4(p.sinkage_front_m, 0.03728);
    sig4(p.sinkage_main_m, 0.08373);
    sig4(p.sinkage_rear_m, 0.1405);
    sig4(p.trim_angle_deg, 2.958);
    sig4(p.entry_angle_deg, 35.68);
    sig4(p.exit_angle_deg, 72.77);
    sig4(p.slip_front, 0.1590);
    sig4(p.slip_rear, 0.3362);
    sig4(p.thrust_kn, 8.086);
    sig4(p.compaction_kn, 0.4454);
    sig4(p.bulldozing_kn, 0.3880);
    sig4(p.internal_kn, 0.504);
    sig4(p.motion_resistance_coeff, 0.06816);
    sig4(p.drawbar_pull_kn, 6.748);
    sig4(p.drawbar_pull_coeff, 0.3439);
    sig4(p.tractive_efficiency, 0.7511);
    sig4(p.engine_power_kw, 22.46);
    sig4(p.drawbar_power_kw, 16.87);
    sig4(p.speed_fluctuation, 0.03175);
    // The finding: 26.2 kPa and 140 mm under the sprocket break the 17 kPa and 100 mm limits.
    sig4(p.pressure_rear_kpa, 26.16);
    assert!(p.max_sinkage_m > 0.100 && p.peak_ground_pressure_kpa > 17.0);
}

#[test]
fn slip_sweep_cg_behind() {
    for (slip, eta) in [(0.05, 0.7290), (0.10, 0.7511), (0.15, 0.7281), (0.20, 0.6936)] {
        sig4(eval(0.20, slip).tractive_efficiency, eta);
    }
    sig4(eval(0.20, 0.05).drawbar_pull_coeff, 0.2249);
    sig4(eval(0.20, 0.20).drawbar_pull_coeff, 0.4443);
}

/// Golden-section search of η over slip (a different method from the tool's sweep).
fn peak(e: f64) -> (f64, f64) {
    let (mut a, mut b) = (0.02, 0.30);
    let r = (5f64.sqrt() - 1.0) / 2.0;
    for _ in 0..100 {
        let (c, d) = (b - r * (b - a), a + r * (b - a));
        if eval(e, c).tractive_efficiency > eval(e, d).tractive_efficiency {
            b = d;
        } else {
            a = c;
        }
    }
    let s = (a + b) / 2.0;
    (s, eval(e, s).tractive_efficiency)
}

#[test]
fn peak_efficiency_over_slip() {
    for (e, eta, slip) in [(0.20, 0.7528, 0.087), (0.0, 0.7451, 0.091), (0.30, 0.7563, 0.083)] {
        let (s, v) = peak(e);
        sig4(v, eta);
        assert!((s - slip).abs() < 0.0015, "e = {e}: peak at {s}, expected ≈ {slip}");
    }
}

#[test]
fn uniform_sinkage_against_weight() {
    for (w, mm) in [(11.77, 55.3), (17.65, 81.7), (19.62, 90.4), (21.52, 98.6)] {
        let d = Design { weight_kn: w, cg_offset_m: 0.0, ..Design::table6() };
        let p = evaluate(&d, &design_terrain(), &Operating { slip: 0.1 }, Variant::Default).unwrap();
        assert!((p.max_sinkage_m * 1000.0 - mm).abs() <= 0.05, "{w} kN: {}", p.max_sinkage_m);
    }
}

#[test]
fn rear_sinkage_reaches_100_mm_at_e_0_0376() {
    // Bisection on e for z_rs = 0.100 m.
    let (mut a, mut b) = (0.0, 0.2);
    for _ in 0..60 {
        let m = (a + b) / 2.0;
        if eval(m, 0.1).sinkage_rear_m < 0.1 {
            a = m;
        } else {
            b = m;
        }
    }
    assert!((a - 0.0376).abs() < 0.00005, "{a}");
}

#[test]
fn literal_variant_with_table1_k() {
    let mut t = design_terrain();
    t.shear_modulus_m = 0.0119;
    let run = |e: f64| {
        let d = Design { cg_offset_m: e, ..Design::table6() };
        evaluate(&d, &t, &Operating { slip: 0.1 }, Variant::Literal).unwrap()
    };
    assert!((run(0.20).tractive_efficiency - 0.240).abs() < 0.0005);
    let p = run(0.0);
    assert!((p.tractive_efficiency - 0.331).abs() < 0.0005);
    assert!((p.drawbar_pull_kn - 0.773).abs() < 0.0005);
}
