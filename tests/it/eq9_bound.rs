//! docs/MODEL.md §4, "Edges of the domain", item 2: how often the bound on Eq. 9 acts, measured on
//! 300 random plausible designs (issue 24 item 12). The document states the figures this test
//! measures; a change of the model that moves them fails here.

use rand::{Rng, SeedableRng};
use trackopt::model::{evaluate_unchecked, preset, Design, Terrain, Variant};

/// Eq. 9 as printed, without the bound: [θ − (1 − i)(sin(θ + θ_ti) − sin θ_ti)] / (θ + θ_ti).
fn eq9(i: f64, th: f64, ti: f64) -> f64 {
    (th - (1.0 - i) * ((th + ti).sin() - ti.sin())) / (th + ti)
}

/// Where the designs are drawn: terrains (one drawn per design) and the slip range.
struct Sample {
    terrains: Vec<Terrain>,
    slips: (f64, f64),
}

#[derive(Debug, PartialEq)]
struct Measured {
    /// Designs the model refuses (a buried or sunk wheel).
    refused: usize,
    /// Designs where the bound changes an arc slip: any, on the idler arc, on the sprocket arc.
    changed: usize,
    changed_front: usize,
    changed_rear: usize,
    /// Changed sprocket arcs with the CG ahead of the mid-point (e < 0), idler arcs with it aft.
    rear_cg_ahead: usize,
    front_cg_aft: usize,
    /// Largest relative change of an arc slip, |Eq. 9 − bounded| / bounded, in percent (rounded).
    largest_change_pct: u32,
    /// Smallest |6e/L| among the changed designs, in hundredths (rounded down).
    smallest_ratio_pct: u32,
}

const DESIGNS: usize = 300;

/// `DESIGNS` designs drawn uniformly in sepang-max-te's variable box (B 0.2–0.4 m, L 1.3–2.2 m,
/// H 0.02–0.06 m, D_fi 0.3–0.6 m, T_p 0.08–0.15 m, D_r 0.15–0.35 m, 4–9 wheels, 9–16 teeth), the
/// CG with 6e/L uniform in [−0.9, 0.9], the rest Table 6 (19.62 kN), seed 24.
fn measure(sample: &Sample) -> Measured {
    let mut rng = rand::rngs::StdRng::seed_from_u64(24);
    let mut m = Measured {
        refused: 0,
        changed: 0,
        changed_front: 0,
        changed_rear: 0,
        rear_cg_ahead: 0,
        front_cg_aft: 0,
        largest_change_pct: 0,
        smallest_ratio_pct: 100,
    };
    let mut largest = 0.0f64;
    let mut smallest = f64::INFINITY;
    for _ in 0..DESIGNS {
        let l: f64 = rng.random_range(1.3..=2.2);
        let ratio: f64 = rng.random_range(-0.9..=0.9);
        let d = Design {
            track_width_m: rng.random_range(0.2..=0.4),
            contact_length_m: l,
            grouser_height_m: rng.random_range(0.02..=0.06),
            idler_diameter_m: rng.random_range(0.3..=0.6),
            track_pitch_m: rng.random_range(0.08..=0.15),
            road_wheel_diameter_m: rng.random_range(0.15..=0.35),
            road_wheels: rng.random_range(4..=9),
            sprocket_teeth: Some(rng.random_range(9..=16)),
            cg_offset_m: ratio * l / 6.0,
            ..Design::table6()
        }
        .with_sprocket_resolved();
        let terrain = sample.terrains[rng.random_range(0..sample.terrains.len())];
        let (lo, hi) = sample.slips;
        let i: f64 = if hi > lo { rng.random_range(lo..=hi) } else { lo };
        let p = match d.check().ok().and_then(|()| evaluate_unchecked(&d, &terrain, i, Variant::Default).ok()) {
            Some(p) => p,
            None => {
                m.refused += 1;
                continue;
            }
        };
        let ti = p.trim_angle_deg.to_radians();
        let arcs = [
            (eq9(i, p.entry_angle_deg.to_radians(), ti), p.slip_front),
            (eq9(i, p.exit_angle_deg.to_radians(), ti), p.slip_rear),
        ];
        let changed = arcs.map(|(raw, bounded)| (raw - bounded).abs() > 1e-12);
        if changed.iter().any(|&c| c) {
            m.changed += 1;
            m.changed_front += usize::from(changed[0]);
            m.changed_rear += usize::from(changed[1]);
            m.front_cg_aft += usize::from(changed[0] && d.cg_offset_m > 0.0);
            m.rear_cg_ahead += usize::from(changed[1] && d.cg_offset_m < 0.0);
            smallest = smallest.min(ratio.abs());
            for ((raw, bounded), c) in arcs.iter().zip(changed) {
                if c {
                    largest = largest.max((raw - bounded).abs() / bounded);
                }
            }
        }
    }
    m.largest_change_pct = (100.0 * largest).round() as u32;
    m.smallest_ratio_pct = if smallest.is_finite() { (100.0 * smallest).floor() as u32 } else { 100 };
    m
}

fn terrain(name: &str) -> Terrain {
    preset(name).unwrap().terrain
}

#[test]
fn the_eq9_bound_acts_as_docs_model_md_says() {
    // The three presets, slips 0.01–0.50: the figures of docs/MODEL.md §4.
    let all = Sample {
        terrains: vec![terrain("sepang-undrained"), terrain("sepang-drained"), terrain("sepang-undrained-design")],
        slips: (0.01, 0.50),
    };
    let m = measure(&all);
    let expected = Measured {
        refused: 16,
        changed: 48,
        changed_front: 28,
        changed_rear: 20,
        rear_cg_ahead: 20,
        front_cg_aft: 28,
        largest_change_pct: 28,
        smallest_ratio_pct: 47,
    };
    assert_eq!(m, expected);
    // sepang-max-te's own setting: the design terrain at 10 % slip.
    let own = Sample { terrains: vec![terrain("sepang-undrained-design")], slips: (0.10, 0.10) };
    let o = measure(&own);
    let expected_own = Measured {
        refused: 27,
        changed: 1,
        changed_front: 1,
        changed_rear: 0,
        rear_cg_ahead: 0,
        front_cg_aft: 1,
        largest_change_pct: 2,
        smallest_ratio_pct: 89,
    };
    assert_eq!(o, expected_own);
    // The sentence of docs/MODEL.md that states them.
    let doc = std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/MODEL.md")).unwrap();
    let doc = doc.split_whitespace().collect::<Vec<_>>().join(" ");
    for claim in [
        format!(
            "the model accepts {} and the bound changes an arc slip on {} of them, by up to {} %",
            DESIGNS - m.refused,
            m.changed,
            m.largest_change_pct
        ),
        format!(
            "the idler arc with the CG aft ({}), the sprocket arc with the CG ahead ({})",
            m.front_cg_aft, m.rear_cg_ahead
        ),
        format!("at |6e/L| down to 0.{}", m.smallest_ratio_pct),
        format!(
            "it acts on {} of {} accepted designs, by {} %, at |6e/L| = 0.{}",
            o.changed,
            DESIGNS - o.refused,
            o.largest_change_pct,
            o.smallest_ratio_pct
        ),
    ] {
        assert!(doc.contains(&claim), "docs/MODEL.md should say: {claim}");
    }
}

#[test]
fn the_bundled_optima_are_inside_the_bound() {
    // `solve --out`'s problem.json: the problem with the optimum as its design.
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    for name in ["sepang-max-te", "sepang-min-footprint", "sepang-buildable", "sepang-robust"] {
        let p = trackopt::problem::Problem::from_file(&root.join(format!("results/{name}/problem.json"))).unwrap();
        let i = p.operating.slip;
        let perf = evaluate_unchecked(&p.design, &p.terrain, i, Variant::Default).unwrap();
        let ti = perf.trim_angle_deg.to_radians();
        assert!((eq9(i, perf.entry_angle_deg.to_radians(), ti) - perf.slip_front).abs() < 1e-12, "{name}");
        assert!((eq9(i, perf.exit_angle_deg.to_radians(), ti) - perf.slip_rear).abs() < 1e-12, "{name}");
    }
}
