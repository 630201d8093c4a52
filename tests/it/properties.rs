//! Invariants of the model over the whole accepted input box (proptest).

use proptest::prelude::*;
use trackopt::model::design::{DESIGN_FIELDS, TREAD_RANGE};
use trackopt::model::{
    evaluate, Bulldozing, Design, InternalResistance, ModelError, Operating, Performance, Reading, ShearLaw,
    SlipResistance, Terrain, Variant, METRICS,
};

fn design() -> impl Strategy<Value = Design> {
    (
        (1.0..100.0f64, 1.0..30.0f64, 0.5..=1.0f64, 0.1..1.0f64, 0.8..5.0f64, 0.0..0.1f64),
        (0.2..0.8f64, 0.2..0.8f64, 0.05..0.15f64, 1u32..12, 0.1..0.4f64, 0.0..0.02f64),
        (-1.0..=1.0f64, 0.2..1.0f64),
    )
        .prop_map(|((w, v, mu, b, l, h), (dfi, drs, tp, n, dr, g), (e_frac, hcg))| Design {
            weight_kn: w,
            speed_kmh: v,
            transmission_efficiency: mu,
            track_width_m: b,
            contact_length_m: l,
            grouser_height_m: h,
            idler_diameter_m: dfi,
            sprocket_pitch_diameter_m: drs,
            track_pitch_m: tp,
            road_wheels: n,
            road_wheel_diameter_m: dr,
            road_wheel_gap_m: g,
            cg_offset_m: e_frac * l / 6.0,
            cg_height_m: hcg,
            support_rollers: 0,
            support_roller_diameter_m: 0.0,
            ..Design::table6()
        })
}

fn terrain() -> impl Strategy<Value = Terrain> {
    (0.0..5.0f64, 0.0..10.0f64, 0.0..50.0f64, 0.002..0.3f64, 0.0..100.0f64, 20.0..800.0f64, any::<bool>()).prop_map(
        |(g, c, phi, k, m, kp, wong)| Terrain {
            bulk_density_kn_m3: g,
            cohesion_kpa: c,
            friction_angle_deg: phi,
            shear_modulus_m: k,
            mat_stiffness_kn_m3: m,
            peat_stiffness_kn_m3: kp,
            shear_law: if wong { ShearLaw::WongPeak } else { ShearLaw::JanosiHanamoto },
        },
    )
}

/// Every reading and every opt-in switch (docs/MODEL.md §3), each parameter over its whole range.
fn variant() -> impl Strategy<Value = Variant> {
    (
        prop_oneof![Just(Reading::Default), Just(Reading::Literal)],
        prop_oneof![Just(InternalResistance::Eq27), Just(InternalResistance::Thrust)],
        prop_oneof![Just(Bulldozing::All), Just(Bulldozing::Front)],
        prop_oneof![Just(SlipResistance::None), Just(SlipResistance::Linear), Just(SlipResistance::SlipSinkage)],
        (0.0..=0.3f64, 0.0..=0.3f64, 0.0..=3.0f64),
    )
        .prop_map(|(reading, internal_resistance, bulldozing, slip_resistance, (c_t, f_s, k_s))| {
            let mut v = Variant { internal_resistance, bulldozing, slip_resistance, ..Variant::reading(reading) };
            // A parameter whose switch is off stays 0, as a problem file leaves it.
            if v.uses(0) {
                v.running_gear_loss_fraction = c_t;
            }
            if v.uses(1) {
                v.slip_resistance_coeff = f_s;
            }
            if v.uses(2) {
                v.slip_sinkage_coeff = k_s;
            }
            v
        })
}

/// Evaluates, treating a refusal of the model's geometry or statics (a buried wheel, a trim
/// beyond the track, a thrust that lifts it) as "not this case"; an input error fails the property.
fn eval(d: &Design, t: &Terrain, slip: f64, v: Variant) -> Option<Performance> {
    match evaluate(d, t, &Operating { slip }, v) {
        Ok(p) => Some(p),
        Err(
            ModelError::Buried { .. }
            | ModelError::SunkPastAxle { .. }
            | ModelError::TrimTooSteep { .. }
            | ModelError::ThrustLiftsTrack { .. },
        ) => None,
        Err(e) => panic!("accepted input refused: {e}"),
    }
}

/// The physical invariants of an accepted evaluation (issue 12): every output finite, segment
/// slips in [0, 1], sinkages, arc lengths, thrusts, resistances and the normal reaction ≥ 0, and
/// η in [0, μ_t] ⊂ [0, 1] whenever the drawbar pull is positive.
fn physical(p: &Performance, d: &Design, slip: f64) -> Result<(), String> {
    for m in METRICS.iter().filter(|m| m.name != "steerability_margin") {
        if !(m.get)(p).is_finite() {
            return Err(format!("{} = {}", m.name, (m.get)(p)));
        }
    }
    if let Some(s) = p.steerability_margin {
        if !s.is_finite() {
            return Err(format!("steerability_margin = {s}"));
        }
    }
    let unit = [("slip_front", p.slip_front), ("slip_main", p.slip_main), ("slip_rear", p.slip_rear)];
    for (name, v) in unit {
        if !(0.0..=1.0).contains(&v) {
            return Err(format!("{name} = {v} outside [0, 1]"));
        }
    }
    let non_negative = [
        ("sinkage_front_m", p.sinkage_front_m),
        ("sinkage_main_m", p.sinkage_main_m),
        ("sinkage_rear_m", p.sinkage_rear_m),
        ("max_sinkage_m", p.max_sinkage_m),
        ("arc_length_front_m", p.arc_length_front_m),
        ("arc_length_rear_m", p.arc_length_rear_m),
        ("normal_reaction_kn", p.normal_reaction_kn),
        ("thrust_front_kn", p.thrust_front_kn),
        ("thrust_main_kn", p.thrust_main_kn),
        ("thrust_rear_kn", p.thrust_rear_kn),
        ("compaction_kn", p.compaction_kn),
        ("bulldozing_kn", p.bulldozing_kn),
        ("resistance_kn", p.resistance_kn),
        ("internal_kn", p.internal_kn),
        ("slip_resistance_kn", p.slip_resistance_kn.unwrap_or(0.0)),
        ("mean_maximum_pressure_kpa", p.mean_maximum_pressure_kpa),
        ("track_length_m", p.track_length_m),
    ];
    for (name, v) in non_negative {
        if v < 0.0 {
            return Err(format!("{name} = {v} < 0"));
        }
    }
    // R_tm is the sum of its parts under every variant (Eq. 28 plus the slip resistance).
    let parts = p.compaction_kn + p.bulldozing_kn + p.internal_kn + p.slip_resistance_kn.unwrap_or(0.0);
    if (p.resistance_kn - parts).abs() > 1e-12 * (1.0 + parts) {
        return Err(format!("resistance_kn = {} but its parts sum to {parts}", p.resistance_kn));
    }
    if p.drawbar_pull_kn > 0.0 {
        let eta = p.tractive_efficiency;
        if !(0.0..=1.0).contains(&eta) || eta > d.transmission_efficiency * (1.0 - slip) * (1.0 + 1e-12) {
            return Err(format!("η = {eta} with DP = {} > 0", p.drawbar_pull_kn));
        }
    }
    Ok(())
}

/// 10^u for u uniform in [lo, hi]: log-uniform over decades.
fn log_uniform(lo_exp: f64, hi_exp: f64) -> impl Strategy<Value = f64> {
    (lo_exp..=hi_exp).prop_map(|u| 10f64.powf(u))
}

/// A non-negative field: 0 now and then, else log-uniform.
fn log_uniform_or_zero(lo_exp: f64, hi_exp: f64) -> impl Strategy<Value = f64> {
    prop_oneof![1 => Just(0.0), 9 => log_uniform(lo_exp, hi_exp)]
}

/// Designs over a box of exponents: each length 10^[len.0, len.1] m, the weight 10^[w.0, w.1] kN.
/// With the wide box most draws are refused by the ranges; the rest reach every corner of the
/// domain, far outside the plausible box above.
fn design_box(len: (f64, f64), w: (f64, f64), speed: (f64, f64), mu: (f64, f64)) -> impl Strategy<Value = Design> {
    (
        (log_uniform(w.0, w.1), log_uniform(speed.0, speed.1), log_uniform(mu.0, mu.1.min(0.0))),
        (log_uniform(len.0, len.1), log_uniform(len.0, len.1), log_uniform_or_zero(len.0, len.1)),
        (log_uniform(len.0, len.1), log_uniform(len.0, len.1), log_uniform(len.0, len.1)),
        (1u32..=60, log_uniform(len.0, len.1), log_uniform_or_zero(len.0, len.1)),
        (-1.05..=1.05f64, log_uniform_or_zero(len.0, len.1), prop::option::of(log_uniform(len.0, len.1))),
    )
        .prop_map(|((w, v, mu), (b, l, h), (dfi, drs, tp), (n, dr, g), (e_frac, hcg, tread))| Design {
            weight_kn: w,
            speed_kmh: v,
            transmission_efficiency: mu,
            track_width_m: b,
            contact_length_m: l,
            grouser_height_m: h,
            idler_diameter_m: dfi,
            sprocket_pitch_diameter_m: drs,
            track_pitch_m: tp,
            road_wheels: n,
            road_wheel_diameter_m: dr,
            road_wheel_gap_m: g,
            cg_offset_m: e_frac * l / 6.0,
            cg_height_m: hcg,
            tread_m: tread,
            support_rollers: 0,
            support_roller_diameter_m: 0.0,
            ..Design::table6()
        })
}

/// Terrains over several decades of every field (K and k_p down to 1e-9, m_m up to 1e7).
fn wide_terrain() -> impl Strategy<Value = Terrain> {
    (
        log_uniform_or_zero(-6.0, 2.0),
        log_uniform_or_zero(-6.0, 3.0),
        0.0..70.0f64,
        log_uniform(-9.0, 1.0),
        log_uniform_or_zero(-6.0, 7.0),
        log_uniform(-9.0, 8.0),
        any::<bool>(),
    )
        .prop_map(|(g, c, phi, k, m, kp, wong)| Terrain {
            bulk_density_kn_m3: g,
            cohesion_kpa: c,
            friction_angle_deg: phi,
            shear_modulus_m: k,
            mat_stiffness_kn_m3: m,
            peat_stiffness_kn_m3: kp,
            shear_law: if wong { ShearLaw::WongPeak } else { ShearLaw::JanosiHanamoto },
        })
}

/// Terrains log-uniform over the model's accepted ranges, edges included.
fn domain_terrain() -> impl Strategy<Value = Terrain> {
    (
        log_uniform_or_zero(-4.0, 30f64.log10()),
        log_uniform_or_zero(-4.0, 200f64.log10()),
        0.0..60.0f64,
        log_uniform(-6.0, 2f64.log10()),
        log_uniform_or_zero(-4.0, 5.0),
        log_uniform(-6.0, 6.0),
        any::<bool>(),
    )
        .prop_map(|(g, c, phi, k, m, kp, wong)| Terrain {
            bulk_density_kn_m3: g,
            cohesion_kpa: c,
            friction_angle_deg: phi,
            shear_modulus_m: k,
            mat_stiffness_kn_m3: m,
            peat_stiffness_kn_m3: kp,
            shear_law: if wong { ShearLaw::WongPeak } else { ShearLaw::JanosiHanamoto },
        })
}

/// Slips from 1e-6 to 1 − 1e-6, log-uniform near 0 and uniform elsewhere.
fn any_slip() -> impl Strategy<Value = f64> {
    prop_oneof![log_uniform(-6.0, -1.0), 1e-6..(1.0 - 1e-6)]
}

/// The wide box of issue 12: each length 1e-6..1e3 m, the weight 1e-6..1e6 kN.
fn wide_design() -> impl Strategy<Value = Design> {
    design_box((-6.0, 3.0), (-6.0, 6.0), (-4.0, 3.0), (-4.0, 0.0))
}

/// The model's accepted box: every continuous field log-uniform over its own accepted range in
/// `DESIGN_FIELDS` (a field that may be 0: 0 one time in ten, else log-uniform over six decades
/// below its upper bound), the CG anywhere up to 5 % beyond lift-off, and 1–50 wheels.
fn domain_design() -> impl Strategy<Value = Design> {
    (prop::array::uniform16(0.0..=1.0f64), 1u32..=50, -1.05..=1.05f64).prop_map(|(u, n, e_frac)| {
        let mut d = Design { road_wheels: n, support_rollers: 0, support_roller_diameter_m: 0.0, ..Design::table6() };
        for (k, f) in DESIGN_FIELDS.iter().enumerate() {
            let (lo, hi) = (f.range.lo, f.range.hi);
            let v = if lo > 0.0 {
                lo * (hi / lo).powf(u[k])
            } else if u[k] < 0.1 {
                0.0
            } else {
                hi * 1e-6f64.powf((1.0 - u[k]) / 0.9)
            };
            (f.set)(&mut d, v);
        }
        d.cg_offset_m = e_frac * d.contact_length_m / 6.0;
        d.tread_m =
            if u[14] < 0.5 { None } else { Some(TREAD_RANGE.lo * (TREAD_RANGE.hi / TREAD_RANGE.lo).powf(u[15])) };
        d
    })
}

/// Checks one draw: accepted ⇒ physical; refused ⇒ a typed error with a message.
fn accepted_is_physical(d: &Design, t: &Terrain, slip: f64, v: Variant) -> Result<bool, String> {
    match evaluate(d, t, &Operating { slip }, v) {
        Ok(p) => physical(&p, d, slip).map(|_| true).map_err(|e| format!("{e}\n{d:?}\n{t:?}\nslip {slip}")),
        Err(e) => {
            if e.to_string().is_empty() {
                return Err("empty error message".into());
            }
            Ok(false)
        }
    }
}

#[test]
fn the_domain_box_is_mostly_accepted_and_always_physical() {
    // Not vacuous: a fixed stream of draws from the accepted box, counted. Every accepted one must
    // be physical, and a fair share must be accepted (measured: see the assertion's message).
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;
    let mut runner = TestRunner::deterministic();
    let strategy = (domain_design(), domain_terrain(), any_slip(), variant());
    let (mut accepted, n) = (0, 20_000);
    let mut refused = std::collections::BTreeMap::<String, usize>::new();
    for _ in 0..n {
        let (d, t, slip, v) = strategy.new_tree(&mut runner).unwrap().current();
        if accepted_is_physical(&d, &t, slip, v).unwrap() {
            accepted += 1;
        } else {
            let e = evaluate(&d, &t, &Operating { slip }, v).unwrap_err();
            let kind = format!("{e:?}").split([' ', '{', '(']).next().unwrap_or_default().to_string();
            *refused.entry(format!("{kind} {}", e.field().unwrap_or_default())).or_default() += 1;
        }
    }
    eprintln!("domain box: {accepted} of {n} accepted; refused: {refused:?}");
    assert!(
        accepted >= n / 10,
        "only {accepted} of {n} draws from the accepted box were evaluated; refused: {refused:?}"
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    // Draws over many decades beyond the accepted ranges: almost all are refused, and each
    // refusal must carry a message (the accepted ones are covered, counted, by the domain box
    // test above, whose box is log-uniform over every field's whole accepted range).
    #[test]
    fn wide_box_draws_are_refused_with_a_message_or_physical(d in wide_design(), t in wide_terrain(), slip in any_slip(), v in variant()) {
        let r = accepted_is_physical(&d, &t, slip, v);
        prop_assert!(r.is_ok(), "{}", r.unwrap_err());
    }

    #[test]
    fn domain_box_accepted_designs_are_physical(d in domain_design(), t in domain_terrain(), slip in any_slip(), v in variant()) {
        let r = accepted_is_physical(&d, &t, slip, v);
        prop_assert!(r.is_ok(), "{}", r.unwrap_err());
    }

    #[test]
    fn plausible_box_designs_are_physical(d in design(), t in terrain(), slip in 0.001..0.999f64, v in variant()) {
        if let Some(p) = eval(&d, &t, slip, v) {
            let r = physical(&p, &d, slip);
            prop_assert!(r.is_ok(), "{}", r.unwrap_err());
        }
    }

    #[test]
    fn every_output_is_finite(d in design(), t in terrain(), slip in 0.001..0.999f64, v in variant()) {
        if let Some(p) = eval(&d, &t, slip, v) {
            for m in METRICS.iter().filter(|m| m.name != "steerability_margin") {
                prop_assert!((m.get)(&p).is_finite(), "{} = {}", m.name, (m.get)(&p));
            }
        }
    }

    #[test]
    fn efficiency_is_within_zero_and_transmission(d in design(), t in terrain(), slip in 0.001..0.999f64, v in variant()) {
        if let Some(p) = eval(&d, &t, slip, v) {
            if p.drawbar_pull_kn >= 0.0 {
                prop_assert!(p.tractive_efficiency >= 0.0);
                prop_assert!(p.tractive_efficiency <= d.transmission_efficiency * (1.0 + 1e-12));
            } else {
                prop_assert!(p.tractive_efficiency < 0.0);
            }
        }
    }

    #[test]
    fn new_metrics_match_independent_formulas(d in design(), t in terrain(), slip in 0.001..0.999f64) {
        if let Some(p) = eval(&d, &t, slip, Variant::Default) {
            // Eq. 36 in millimetres, as the paper computes it, less the wheels fitted.
            let mm = |m: f64| m * 1000.0;
            let slots = (mm(d.contact_length_m) - (mm(d.sprocket_pitch_diameter_m) + mm(d.idler_diameter_m)) / 2.0)
                / (mm(d.road_wheel_diameter_m) + mm(d.road_wheel_gap_m)) - f64::from(d.road_wheels);
            prop_assert!((p.road_wheel_spare_slots - slots).abs() < 1e-9 * (1.0 + slots.abs()));
            // Rowland in newtons and millimetres (N/mm² = MPa), per wheel: 1.26·(W/2n)/(B√(T_p D_r)).
            let per_wheel_n = d.weight_kn * 1000.0 / (2.0 * f64::from(d.road_wheels));
            let mpa = 1.26 * per_wheel_n / (mm(d.track_width_m) * (mm(d.track_pitch_m) * mm(d.road_wheel_diameter_m)).sqrt());
            prop_assert!((p.mean_maximum_pressure_kpa - 1000.0 * mpa).abs() < 1e-9 * p.mean_maximum_pressure_kpa);
            // The belt: bottom run L, top run L, wraps π ± 2β around the larger and smaller wheel.
            let (r1, r2) = (d.idler_diameter_m / 2.0, d.sprocket_pitch_diameter_m / 2.0);
            let beta = ((r1 - r2).abs() / d.contact_length_m.hypot(r1 - r2)).asin();
            let (big, small) = (r1.max(r2), r1.min(r2));
            let belt = 2.0 * d.contact_length_m + big * (std::f64::consts::PI + 2.0 * beta) + small * (std::f64::consts::PI - 2.0 * beta);
            prop_assert!((p.track_length_m - belt).abs() < 1e-12 * belt, "{} vs {}", p.track_length_m, belt);
        }
    }

    #[test]
    fn sinkage_grows_with_weight(d in design(), t in terrain(), extra in 1.0..50.0f64) {
        let heavier = Design { weight_kn: d.weight_kn + extra, ..d };
        if let (Some(a), Some(b)) = (eval(&d, &t, 0.1, Variant::Default), eval(&heavier, &t, 0.1, Variant::Default)) {
            prop_assert!(b.sinkage_front_m >= a.sinkage_front_m);
            prop_assert!(b.sinkage_rear_m > a.sinkage_rear_m);
            prop_assert!(b.max_sinkage_m > a.max_sinkage_m);
            prop_assert!(b.ground_pressure_kpa > a.ground_pressure_kpa);
        }
    }

    #[test]
    fn janosi_thrust_grows_with_slip(d in design(), mut t in terrain(), s in 0.001..0.9f64, ds in 0.001..0.09f64) {
        t.shear_law = ShearLaw::JanosiHanamoto;
        if let (Some(a), Some(b)) = (eval(&d, &t, s, Variant::Default), eval(&d, &t, s + ds, Variant::Default)) {
            prop_assert!(b.thrust_kn > a.thrust_kn, "{} !> {}", b.thrust_kn, a.thrust_kn);
        }
    }

    #[test]
    fn literal_differs_only_in_thrust(d in design(), mut t in terrain(), slip in 0.001..0.999f64) {
        // The literal variant changes the shear law and the main-part slip, nothing else: every
        // quantity upstream of the thrust is identical; with Wong's law in the terrain, so are
        // the arc thrusts.
        t.shear_law = ShearLaw::WongPeak;
        if let (Some(a), Some(b)) = (eval(&d, &t, slip, Variant::Default), eval(&d, &t, slip, Variant::Literal)) {
            for name in ["ground_pressure_kpa", "sinkage_front_m", "sinkage_main_m", "sinkage_rear_m", "trim_angle_deg",
                         "entry_angle_deg", "exit_angle_deg", "slip_front", "slip_rear", "compaction_kn", "bulldozing_kn",
                         "internal_kn", "resistance_kn", "thrust_front_kn", "thrust_rear_kn", "speed_fluctuation"] {
                let m = trackopt::model::metric(name).unwrap();
                prop_assert_eq!((m.get)(&a), (m.get)(&b), "{}", name);
            }
            prop_assert_eq!(b.slip_main, (b.slip_front + b.slip_rear) / 2.0);
            prop_assert_eq!(a.slip_main, slip);
        }
    }

    #[test]
    fn anything_finite_gives_a_result_or_a_typed_error(
        w in -10.0..1000.0f64, b in -1.0..4.0f64, l in -1.0..12.0f64, h in -0.1..2.0f64,
        e in -6.0..6.0f64, drs in -0.1..6.0f64, tp in -0.1..1.5f64, n in 0u32..60,
        m in -10.0..2e5f64, kp in -10.0..2e6f64, k in -0.1..3.0f64, phi in -5.0..70.0f64, slip in -0.5..1.5f64,
    ) {
        let d = Design { weight_kn: w, track_width_m: b, contact_length_m: l, grouser_height_m: h, cg_offset_m: e,
                         sprocket_pitch_diameter_m: drs, track_pitch_m: tp, road_wheels: n, ..Design::table6() };
        let t = Terrain { mat_stiffness_kn_m3: m, peat_stiffness_kn_m3: kp, shear_modulus_m: k, friction_angle_deg: phi,
                          ..trackopt::model::preset("sepang-undrained-design").unwrap().terrain };
        if let Ok(p) = evaluate(&d, &t, &Operating { slip }, Variant::Default) {
            for mi in METRICS.iter().filter(|m| m.name != "steerability_margin") {
                prop_assert!((mi.get)(&p).is_finite(), "{} = {}", mi.name, (mi.get)(&p));
            }
        }
    }
}

/// A problem file of one design and terrain at one slip, with the Kubota data for the validation
/// figure.
fn problem_json(d: &Design, t: &Terrain, slip: f64) -> String {
    let data = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/kubota_rc20p.csv");
    let mut design = serde_json::to_value(d).unwrap();
    design.as_object_mut().unwrap().retain(|_, v| !v.is_null());
    serde_json::json!({
        "terrain": serde_json::to_value(t).unwrap(),
        "design": design,
        "operating": {"slip": slip},
        "validation": {"data": data.to_str().unwrap()},
    })
    .to_string()
}

#[test]
fn every_plot_kind_renders_accepted_wide_box_designs() {
    // The same as the box tests above, for the figures: over the model's accepted box
    // (log-uniform over every field's accepted range, which spans many decades), every design the model accepts is drawn in every kind without a panic and without a NaN or
    // an infinity in the SVG. A fixed stream of draws, counted, so that the test is not vacuous.
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;
    use trackopt::commands::plot::{plot, PlotOptions};
    use trackopt::plot::Kind;
    use trackopt::problem::Problem;
    let dir = tempfile::tempdir().unwrap();
    let mut runner = TestRunner::deterministic();
    let strategy = (domain_design(), domain_terrain(), any_slip());
    let (mut accepted, mut drawn, mut figures) = (0, 0, 0);
    let opts = PlotOptions { out: None, cg_offsets: None, weights: None };
    let kinds = [Kind::Slip, Kind::Design, Kind::Idler, Kind::Validation, Kind::Tornado, Kind::Tradeoff];
    while accepted < 96 && drawn < 200_000 {
        drawn += 1;
        let (d, t, slip) = strategy.new_tree(&mut runner).unwrap().current();
        if evaluate(&d, &t, &Operating { slip }, Variant::Default).is_err() {
            continue;
        }
        let file = dir.path().join("p.json");
        let problem = match Problem::from_json(&problem_json(&d, &t, slip), &file) {
            Ok(p) => p,
            Err(e) => panic!("an accepted design is refused as a problem file: {e}"),
        };
        accepted += 1;
        for kind in kinds {
            if let Ok(drawing) = plot(&problem, kind, &opts) {
                let svg = drawing.svg;
                assert!(
                    !svg.contains("NaN") && !svg.contains("inf"),
                    "{} of {d:?} {t:?} slip {slip}: a NaN or an infinity in the SVG",
                    kind.name()
                );
                figures += 1;
            }
        }
    }
    eprintln!("plots over the accepted box: {accepted} accepted designs of {drawn} draws, {figures} figures drawn");
    assert_eq!(accepted, 96, "only {accepted} of {drawn} draws were accepted");
    assert!(figures >= accepted * 2, "only {figures} figures drawn for {accepted} designs");
}
