//! Invariants of the model over the whole accepted input box (proptest).

use proptest::prelude::*;
use trackopt::model::{evaluate, Design, ModelError, Operating, Performance, ShearLaw, Terrain, Variant, METRICS};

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

fn variant() -> impl Strategy<Value = Variant> {
    prop_oneof![Just(Variant::Default), Just(Variant::Literal)]
}

/// Evaluates, treating a buried wheel as "not this case"; any other error fails the property.
fn eval(d: &Design, t: &Terrain, slip: f64, v: Variant) -> Option<Performance> {
    match evaluate(d, t, &Operating { slip }, v) {
        Ok(p) => Some(p),
        Err(ModelError::Buried { .. }) => None,
        Err(e) => panic!("accepted input refused: {e}"),
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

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
