//! The terramechanics model of the paper, as `docs/MODEL.md` reads it: pure functions over typed
//! inputs, no I/O.
//!
//! One module per physical piece, each formula with its paper equation number:
//! [`sinkage`] (Eq. 1–4), [`geometry`] (Eq. 5–7, 34–36), [`slip`] (Eq. 8–11), [`thrust`]
//! (Eq. 12–20), [`resistance`] (Eq. 21–28), [`power`] (Eq. 29–33). [`evaluate`] chains them.
//!
//! Units inside: kN, kPa, m, rad. At the boundary: friction angle in degrees, speed in km/h, slip
//! and efficiencies as fractions. Every field name carries its unit.
//!
//! # References
//! - Ataur Rahman et al., "Design Parameters Optimization Simulation of a Prototype Segmented
//!   Rubber Track Vehicle for Sepang Peat in Malaysia" (the paper; equation numbers are its own).
//! - J.Y. Wong, *Theory of Ground Vehicles*, 3rd ed., Wiley, 2001.
//! - J.Y. Wong, "Optimization of design parameters of rigid-link track systems using an advanced
//!   computer aided method", Proc. IMechE Part D 212 (1998) 153–167.

pub mod design;
pub mod error;
pub mod evaluation;
pub mod geometry;
pub(crate) mod names;
pub mod power;
pub mod resistance;
pub mod sinkage;
pub mod slip;
pub mod terrain;
pub mod thrust;
pub mod variant;

pub use design::{sprocket_diameter_from_teeth, Design};
pub use error::{Bound, ModelError, Range};
pub use evaluation::{SlipFree, Traction};
pub use terrain::{preset, presets, Preset, ShearLaw, Terrain, TerrainField, UnknownTerrainField};
pub use variant::{Bulldozing, InternalResistance, Reading, SlipResistance, Variant, VARIANT_PARAMETERS};

use serde::{Deserialize, Serialize};

/// The operating point.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Operating {
    /// i, vehicle slip, fraction in (0, 1).
    pub slip: f64,
}

impl Operating {
    pub fn check(&self) -> Result<(), ModelError> {
        if self.slip.is_finite() && self.slip > 0.0 && self.slip < 1.0 {
            Ok(())
        } else {
            Err(ModelError::Slip { slip: self.slip })
        }
    }
}

/// One named scalar output of the model: its unit, its equation and how to read it.
#[derive(Clone, Copy)]
pub struct MetricInfo {
    /// Its typed name.
    pub id: Metric,
    pub name: &'static str,
    pub unit: &'static str,
    pub equation: &'static str,
    pub description: &'static str,
    pub get: fn(&Performance) -> f64,
}

impl std::fmt::Debug for MetricInfo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name)
    }
}

macro_rules! performance {
    ($( $variant:ident $field:ident : $unit:literal, $eq:literal, $doc:literal; )*) => {
        /// Every quantity the model computes for one design at one slip. Names carry units.
        #[derive(Clone, Copy, Debug, PartialEq, Serialize, serde::Deserialize, schemars::JsonSchema)]
        pub struct Performance {
            $( #[doc = $doc] #[doc = ""] #[doc = $eq] pub $field: f64, )*
            /// Steerability margin 2(μ − f_r)/μ_l − L/T (≥ 0 steers); only when the tread is given.
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub steerability_margin: Option<f64>,
            /// Slip resistance R_s = f_s·i·W, kN, included in `resistance_kn`; only with the
            /// `slip_resistance = linear` variant (docs/MODEL.md §3, "Opt-in model variants").
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub slip_resistance_kn: Option<f64>,
        }

        /// A metric by its typed name: one per numeric field of [`Performance`], plus
        /// `steerability_margin`. Its text form is the field's name ([`Metric::name`],
        /// [`std::str::FromStr`]); [`Metric::info`] gives its unit, equation and description.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        #[non_exhaustive]
        pub enum Metric {
            $( #[doc = $doc] $variant, )*
            /// steerability margin of skid steering (needs design.tread_m)
            SteerabilityMargin,
            /// slip resistance, included in resistance_kn (0 unless slip_resistance = linear)
            SlipResistanceKn,
        }

        /// The metrics a problem file can constrain or optimise, in [`Metric`]'s order: one per
        /// numeric field of [`Performance`], plus `steerability_margin` and `slip_resistance_kn`.
        pub const METRICS: &[MetricInfo] = &[
            $( MetricInfo { id: Metric::$variant, name: stringify!($field), unit: $unit, equation: $eq,
                            description: $doc, get: |p: &Performance| p.$field }, )*
            MetricInfo { id: Metric::SteerabilityMargin, name: "steerability_margin", unit: "-",
                         equation: "Wong: 2(μ − f_r)/μ_l − L/T",
                         description: "steerability margin of skid steering (needs design.tread_m)",
                         get: |p: &Performance| p.steerability_margin.unwrap_or(f64::NAN) },
            MetricInfo { id: Metric::SlipResistanceKn, name: "slip_resistance_kn", unit: "kN", equation: "R_s = f_s·i·W (variant)",
                         description: "slip resistance, included in resistance_kn (0 unless slip_resistance = linear)",
                         get: |p: &Performance| p.slip_resistance_kn.unwrap_or(0.0) },
        ];
    };
}

performance! {
    Slip slip: "-", "operating point", "vehicle slip i";
    GroundPressureKpa ground_pressure_kpa: "kPa", "σ = W/(2BL)", "mean ground pressure";
    PressureFrontKpa pressure_front_kpa: "kPa", "p_fi = σ(1 − 6e/L)", "pressure under the idler";
    PressureRearKpa pressure_rear_kpa: "kPa", "p_rs = σ(1 + 6e/L)", "pressure under the sprocket";
    PeakGroundPressureKpa peak_ground_pressure_kpa: "kPa", "max(p_fi, p_rs)", "peak ground pressure";
    MeanMaximumPressureKpa mean_maximum_pressure_kpa: "kPa", "Rowland 1972: 1.26 W/(2nB√(T_p D_r))", "mean maximum pressure (Rowland)";
    HydraulicDiameterM hydraulic_diameter_m: "m", "D_h = 4BL/(2(L + B)) (Eq. 1)", "hydraulic diameter of the contact";
    SinkageFrontM sinkage_front_m: "m", "Eq. 1", "sinkage under the idler z_fi";
    SinkageMainM sinkage_main_m: "m", "Eq. 3–4", "mean sinkage of the main straight part z_mp";
    SinkageRearM sinkage_rear_m: "m", "Eq. 2", "sinkage under the sprocket z_rs";
    MaxSinkageM max_sinkage_m: "m", "max(z_fi, z_mp, z_rs)", "largest sinkage";
    TrimAngleDeg trim_angle_deg: "deg", "Eq. 5", "trim angle θ_ti";
    EntryAngleDeg entry_angle_deg: "deg", "Eq. 6", "track entry angle at the idler θ_fi";
    ExitAngleDeg exit_angle_deg: "deg", "Eq. 6 mirrored (Eq. 7)", "track exit angle at the sprocket θ_rs";
    ArcLengthFrontM arc_length_front_m: "m", "L_fib = R_fi(θ_fi + θ_ti)", "idler arc contact length";
    ArcLengthRearM arc_length_rear_m: "m", "L_rsb = R_rs(θ_rs + θ_ti)", "sprocket arc contact length";
    SlipFront slip_front: "-", "Eq. 9", "slip of the idler arc i_fi";
    SlipMain slip_main: "-", "i (default) or (i_fi + i_rs)/2 (literal, Eq. 15)", "slip of the main part i_mp";
    SlipRear slip_rear: "-", "Eq. 9 form with θ_rs (replaces Eq. 11)", "slip of the sprocket arc i_rs";
    GrouserAngleDeg grouser_angle_deg: "deg", "Eq. 17: α = π/2 − H/B", "grouser-side angle α";
    ThrustFrontKn thrust_front_kn: "kN", "Eq. 14 + 17", "thrust of the idler arc (bottom and sides)";
    ThrustMainKn thrust_main_kn: "kN", "Eq. 15 + 18", "thrust of the main part (bottom and sides)";
    ThrustRearKn thrust_rear_kn: "kN", "Eq. 16 + 19", "thrust of the sprocket arc (bottom and sides)";
    ThrustKn thrust_kn: "kN", "Eq. 20", "total thrust F_tt";
    CompactionKn compaction_kn: "kN", "Eq. 21–23", "compaction resistance R_c";
    BulldozingFrontKn bulldozing_front_kn: "kN", "Eq. 24", "bulldozing resistance at the idler";
    BulldozingMainKn bulldozing_main_kn: "kN", "Eq. 25", "bulldozing resistance of the main part";
    BulldozingRearKn bulldozing_rear_kn: "kN", "Eq. 26", "bulldozing resistance at the sprocket";
    BulldozingKn bulldozing_kn: "kN", "Eq. 24–26, summed as Eq. 28", "total bulldozing resistance R_bull";
    InternalKn internal_kn: "kN", "Eq. 27", "internal resistance R_in";
    ResistanceKn resistance_kn: "kN", "Eq. 28", "total motion resistance R_tm";
    DrawbarPullKn drawbar_pull_kn: "kN", "Eq. 32: DP = F_tt − R_tm", "drawbar pull";
    EnginePowerKw engine_power_kw: "kW", "Eq. 31", "engine power P_e";
    DrawbarPowerKw drawbar_power_kw: "kW", "Eq. 32", "drawbar power P_d";
    TractiveEfficiency tractive_efficiency: "-", "Eq. 33", "tractive efficiency η = P_d/P_e";
    NormalReactionKn normal_reaction_kn: "kN", "with Eq. 29", "normal reaction F_n";
    SprocketTorqueKnm sprocket_torque_knm: "kN·m", "Eq. 29", "sprocket torque Q (whole vehicle)";
    SprocketSpeedRpm sprocket_speed_rpm: "rpm", "N_rs = v_t/(π D_rs)", "sprocket speed";
    SprocketPowerKw sprocket_power_kw: "kW", "Eq. 30", "effective sprocket power P_es";
    SpeedFluctuation speed_fluctuation: "-", "Eq. 34", "sprocket speed fluctuation δ";
    MotionResistanceCoeff motion_resistance_coeff: "-", "R_tm/W", "motion-resistance coefficient";
    DrawbarPullCoeff drawbar_pull_coeff: "-", "DP/W", "drawbar-pull coefficient";
    ThrustCoeff thrust_coeff: "-", "F_tt/W", "thrust coefficient μ";
    RoadWheelSpacingM road_wheel_spacing_m: "m", "Eq. 35: s_r = D_r + G", "road-wheel spacing";
    RoadWheelFitM road_wheel_fit_m: "m", "Eq. 35–36: L − (D_rs + D_fi)/2 − n s_r", "road-wheel fit slack";
    MaxRoadWheels max_road_wheels: "-", "Eq. 36: (L − (D_rs + D_fi)/2)/s_r", "road wheels that fit (real quotient)";
    RoadWheelSpareSlots road_wheel_spare_slots: "-", "Eq. 36 quotient − n", "empty road-wheel slots (< 1: filled)";
    IdlerCenterYM idler_center_y_m: "m", "y_cfi = R_fi − R_rs", "idler centre above the sprocket centre";
    TrackLengthM track_length_m: "m", "2L + π(R_fi + R_rs) + 2ΔR asin(ΔR/C)", "total track length per side L_c";
    WheelSpacingToPitch wheel_spacing_to_pitch: "-", "s_r/T_p", "road-wheel spacing to track pitch";
    SprocketToPitch sprocket_to_pitch: "-", "D_rs/T_p", "sprocket pitch diameter to track pitch";
    FootprintM2 footprint_m2: "m²", "2BL", "ground-contact area of both tracks";
    CgOffsetRatio cg_offset_ratio: "-", "6e/L (within ±1: no lift-off)", "CG offset ratio";
    TurningResistanceKnm turning_resistance_knm: "kN·m", "Wong: μ_l W L/4", "turning-moment resistance";
}

/// Looks a metric up by name.
pub fn metric(name: &str) -> Option<&'static MetricInfo> {
    METRICS.iter().find(|m| m.name == name)
}

/// Names of all metrics.
pub fn metric_names() -> Vec<&'static str> {
    METRICS.iter().map(|m| m.name).collect()
}

impl Metric {
    /// The metric's unit, equation, description and accessor.
    pub fn info(self) -> &'static MetricInfo {
        &METRICS[self as usize]
    }

    /// Its name in problem files and reports (`tractive_efficiency`).
    pub fn name(self) -> &'static str {
        self.info().name
    }

    /// Its value in an evaluation.
    pub fn of(self, p: &Performance) -> f64 {
        (self.info().get)(p)
    }
}

impl Serialize for Metric {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

names::by_name!(Metric, "metric", |n| metric(n).map(|m| m.id), metric_names());

impl std::fmt::Display for Metric {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A name that is no metric: its message says so, suggests the closest name (edit distance at
/// most 2) and lists the valid ones.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{}", unknown_metric_message(name))]
pub struct UnknownMetric {
    pub name: String,
}

impl std::str::FromStr for Metric {
    type Err = UnknownMetric;
    fn from_str(name: &str) -> Result<Metric, UnknownMetric> {
        metric(name).map(|m| m.id).ok_or_else(|| UnknownMetric { name: name.to_string() })
    }
}

/// Largest edit distance (Levenshtein) at which an unknown metric name gets a suggestion.
pub const SUGGEST_MAX_EDITS: usize = 2;

/// The metric a mistyped `name` most likely means: the nearest metric name by edit distance
/// (Levenshtein, the first in table order on ties), when at most [`SUGGEST_MAX_EDITS`] edits away.
///
/// ```
/// assert_eq!(trackopt::model::suggest_metric("drawbar_pul_kn"), Some("drawbar_pull_kn"));
/// assert_eq!(trackopt::model::suggest_metric("efficiency"), None);
/// ```
pub fn suggest_metric(name: &str) -> Option<&'static str> {
    suggest_name(name, METRICS.iter().map(|m| m.name))
}

/// The name among `candidates` that a mistyped `name` most likely means: the nearest by edit
/// distance (Levenshtein, the first on ties), when at most [`SUGGEST_MAX_EDITS`] edits away. The
/// helper of [`suggest_metric`] and of [`TerrainField`]'s "did you mean".
pub fn suggest_name<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    candidates
        .into_iter()
        .map(|c| (strsim::levenshtein(name, c), c))
        .filter(|(d, _)| *d <= SUGGEST_MAX_EDITS)
        .min_by_key(|(d, _)| *d)
        .map(|(_, n)| n)
}

/// The message for an unknown metric name: "did you mean `X`?" first when a metric is within
/// [`SUGGEST_MAX_EDITS`] edits, then every valid name. (Error messages shorten a long echoed
/// name: `crate::error::tidy`.)
pub fn unknown_metric_message(name: &str) -> String {
    let hint = suggest_metric(name).map_or(String::new(), |m| format!(" did you mean `{m}`?"));
    format!(
        "unknown metric `{name}`;{hint} valid names (`trackopt metrics` describes each): {}",
        metric_names().join(", ")
    )
}

/// Evaluates one design on one terrain at one slip (docs/MODEL.md §3, step 1–21).
///
/// Every input is checked first ([`Design::check`], [`Terrain::check`], [`Operating::check`]).
/// Then the design is refused where the model's geometry or statics break down: a sinkage at or
/// beyond the idler or sprocket radius ([`ModelError::Buried`]) or past its axle on the trimmed
/// track ([`ModelError::SunkPastAxle`]), a sinkage difference not below the contact length
/// ([`ModelError::TrimTooSteep`]), or a thrust that lifts the track ([`ModelError::ThrustLiftsTrack`]).
/// For an accepted input every output is finite, every segment slip is in [0, 1], sinkages, arc
/// lengths and the normal reaction are ≥ 0, and η is in [0, 1] whenever the drawbar pull is
/// positive (`docs/MODEL.md`, "Edges of the domain"; `tests/it/properties.rs`).
///
/// ```
/// use trackopt::model::{evaluate, preset, Design, Operating, Variant};
/// let terrain = preset("sepang-undrained-design").unwrap().terrain;
/// let p = evaluate(&Design::table6(), &terrain, &Operating { slip: 0.10 }, Variant::Default).unwrap();
/// assert!((p.tractive_efficiency - 0.7511).abs() < 5e-5);
/// ```
pub fn evaluate(
    design: &Design,
    terrain: &Terrain,
    operating: &Operating,
    variant: Variant,
) -> Result<Performance, ModelError> {
    design.check()?;
    terrain.check()?;
    operating.check()?;
    variant.check()?;
    evaluate_unchecked(design, terrain, operating.slip, variant)
}

/// [`evaluate`] without the up-front checks, for callers that have already checked the inputs
/// (the optimiser's inner loop). Still refuses buried wheels. The same as
/// [`SlipFree::new`] then [`SlipFree::at`], which evaluate one design at many slips.
pub fn evaluate_unchecked(d: &Design, t: &Terrain, i: f64, variant: Variant) -> Result<Performance, ModelError> {
    SlipFree::new(d, t, variant)?.at(i)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metric_names_parse_to_their_variant_and_back() {
        for (k, m) in METRICS.iter().enumerate() {
            assert_eq!(m.id as usize, k, "{}", m.name);
            assert_eq!(m.name.parse::<Metric>(), Ok(m.id));
            assert_eq!(m.id.name(), m.name);
            assert_eq!(serde_json::to_value(m.id).unwrap(), m.name);
        }
        assert_eq!(
            Metric::TractiveEfficiency.of(&evaluate(
                &Design::table6(),
                &preset("sepang-undrained-design").unwrap().terrain,
                &Operating { slip: 0.1 },
                Variant::Default
            )
            .unwrap()),
            evaluate(
                &Design::table6(),
                &preset("sepang-undrained-design").unwrap().terrain,
                &Operating { slip: 0.1 },
                Variant::Default
            )
            .unwrap()
            .tractive_efficiency
        );
    }

    #[test]
    fn an_unknown_metric_suggests_the_closest_name() {
        let e = "drawbar_pul_kn".parse::<Metric>().unwrap_err().to_string();
        assert!(e.starts_with("unknown metric `drawbar_pul_kn`; did you mean `drawbar_pull_kn`? valid names"), "{e}");
        // Beyond an edit distance of 2: no suggestion.
        let e = "efficiency".parse::<Metric>().unwrap_err().to_string();
        assert!(e.starts_with("unknown metric `efficiency`; valid names"), "{e}");
        assert!(e.ends_with(metric_names().last().unwrap()), "{e}");
    }

    #[test]
    fn metric_table_reads_fields() {
        let t = preset("sepang-undrained-design").unwrap().terrain;
        let p = evaluate(&Design::table6(), &t, &Operating { slip: 0.1 }, Variant::Default).unwrap();
        assert_eq!((metric("thrust_kn").unwrap().get)(&p), p.thrust_kn);
        assert_eq!((metric("footprint_m2").unwrap().get)(&p), 1.2);
        assert!(metric("nonsense").is_none());
        assert!(metric_names().contains(&"steerability_margin"));
    }

    #[test]
    fn suggestions_within_two_edits() {
        assert_eq!(suggest_metric("drawbar_pull_kn"), Some("drawbar_pull_kn"));
        assert_eq!(suggest_metric("drawbar_pul_kn"), Some("drawbar_pull_kn"));
        assert_eq!(suggest_metric("drawbarpull_kn"), Some("drawbar_pull_kn"));
        assert_eq!(suggest_metric("max_sinkage_mm"), Some("max_sinkage_m"));
        // Three edits away: no guess.
        assert_eq!(suggest_metric("drawbr_pl_kn"), None);
        assert_eq!(suggest_metric("nonsense"), None);
        let m = unknown_metric_message("drawbar_pul_kn");
        let hint = m.find("did you mean `drawbar_pull_kn`?").expect("suggestion");
        assert!(hint < m.find("valid names").unwrap(), "the suggestion comes before the list: {m}");
        assert!(!unknown_metric_message("zzz").contains("did you mean"));
    }

    #[test]
    fn buried_sprocket_is_an_error() {
        let t = preset("sepang-undrained-design").unwrap().terrain;
        let d = Design { sprocket_pitch_diameter_m: 0.25, ..Design::table6() };
        let e = evaluate(&d, &t, &Operating { slip: 0.1 }, Variant::Default).unwrap_err();
        assert!(matches!(e, ModelError::Buried { wheel: "sprocket", .. }), "{e}");
    }

    #[test]
    fn bad_slip_is_an_error() {
        let t = preset("sepang-undrained-design").unwrap().terrain;
        for s in [0.0, 1.0, -0.1, f64::NAN] {
            assert!(evaluate(&Design::table6(), &t, &Operating { slip: s }, Variant::Default).is_err());
        }
    }

    /// Table 6 on `sepang-undrained-design` at 10 % slip with one switch on. The hand values take
    /// the default reading's printed intermediate numbers (F_tt = 8.085510, R_c = 0.445384,
    /// R_bull = 0.387965 of which 0.049648 at the idler, R_in = 0.504 kN) and apply the switch by
    /// calculator.
    fn table6_with(v: Variant) -> Performance {
        let t = preset("sepang-undrained-design").unwrap().terrain;
        evaluate(&Design::table6(), &t, &Operating { slip: 0.1 }, v).unwrap()
    }

    #[test]
    fn running_gear_loss_replaces_eq27() {
        let v = Variant {
            internal_resistance: InternalResistance::Thrust,
            running_gear_loss_fraction: 0.2,
            ..Variant::Default
        };
        let p = table6_with(v);
        // R_in = 0.2·8.085510 = 1.617102; R_tm = 0.445384 + 0.387965 + 1.617102 = 2.450451;
        // DP = 5.635059; η = 0.9·5.635059/8.085510 = 0.627240.
        assert!((p.thrust_kn - 8.085_510).abs() < 1e-6, "the thrust does not change");
        assert!((p.internal_kn - 1.617_102).abs() < 1e-6);
        assert!((p.resistance_kn - 2.450_451).abs() < 1e-6);
        assert!((p.drawbar_pull_kn - 5.635_059).abs() < 1e-6);
        assert!((p.tractive_efficiency - 0.627_240).abs() < 1e-6);
        assert_eq!(p.slip_resistance_kn, None);
    }

    #[test]
    fn front_only_bulldozing_keeps_the_idler_term() {
        let p = table6_with(Variant { bulldozing: Bulldozing::Front, ..Variant::Default });
        // R_bull = 0.049648 (the idler's); R_tm = 0.445384 + 0.049648 + 0.504 = 0.999032; DP = 7.086479.
        assert!((p.bulldozing_kn - 0.049_648).abs() < 1e-6);
        assert_eq!((p.bulldozing_main_kn, p.bulldozing_rear_kn), (0.0, 0.0));
        assert!((p.resistance_kn - 0.999_032).abs() < 1e-6);
        assert!((p.drawbar_pull_kn - 7.086_479).abs() < 1e-6);
    }

    #[test]
    fn linear_slip_resistance_adds_fs_i_w() {
        let v = Variant { slip_resistance: SlipResistance::Linear, slip_resistance_coeff: 0.1, ..Variant::Default };
        let p = table6_with(v);
        // R_s = 0.1·0.1·19.62 = 0.1962; R_tm = 1.337349 + 0.1962 = 1.533549; DP = 6.551961.
        assert!((p.slip_resistance_kn.unwrap() - 0.1962).abs() < 1e-12);
        assert!((p.resistance_kn - 1.533_549).abs() < 1e-6);
        assert!((p.drawbar_pull_kn - 6.551_961).abs() < 1e-6);
        assert_eq!((metric("slip_resistance_kn").unwrap().get)(&p), p.slip_resistance_kn.unwrap());
        assert_eq!((metric("slip_resistance_kn").unwrap().get)(&table6_with(Variant::Default)), 0.0);
    }

    #[test]
    fn slip_sinkage_enters_compaction_and_bulldozing_only() {
        let v = Variant { slip_resistance: SlipResistance::SlipSinkage, slip_sinkage_coeff: 1.0, ..Variant::Default };
        let p = table6_with(v);
        let d = table6_with(Variant::Default);
        // Each segment's z times 1.1 in C(z) = k_p z²/2 + 4m_m z³/(3D_h) (Eq. 23, the printed arc
        // lengths) and in R_b(z) = 2B(γ_d z² N_φ + c z √N_φ): R_c = 0.541034, R_bull = 0.433444;
        // R_tm = 1.478478; DP = 6.607033.
        assert!((p.compaction_kn - 0.541_034).abs() < 1e-6);
        assert!((p.bulldozing_kn - 0.433_444).abs() < 1e-6);
        assert!((p.resistance_kn - 1.478_478).abs() < 1e-6);
        assert!((p.drawbar_pull_kn - 6.607_033).abs() < 1e-6);
        // Geometry, sinkage metrics and thrust keep Eq. 1–20's static sinkage.
        assert_eq!(
            (p.max_sinkage_m, p.entry_angle_deg, p.thrust_kn),
            (d.max_sinkage_m, d.entry_angle_deg, d.thrust_kn)
        );
    }

    #[test]
    fn every_switch_off_is_the_reading_to_the_bit() {
        for reading in [Reading::Default, Reading::Literal] {
            let zeroed = Variant {
                internal_resistance: InternalResistance::Eq27,
                running_gear_loss_fraction: 0.0,
                ..Variant::reading(reading)
            };
            assert_eq!(table6_with(zeroed), table6_with(Variant::reading(reading)));
        }
        // f_s = 0 and k_s = 0 give the reading's numbers except the reported zero slip resistance.
        let lin0 = table6_with(Variant { slip_resistance: SlipResistance::Linear, ..Variant::Default });
        assert_eq!(lin0.slip_resistance_kn, Some(0.0));
        assert_eq!(Performance { slip_resistance_kn: None, ..lin0 }, table6_with(Variant::Default));
        let ks0 = table6_with(Variant { slip_resistance: SlipResistance::SlipSinkage, ..Variant::Default });
        assert_eq!(ks0, table6_with(Variant::Default));
    }

    #[test]
    fn a_variant_parameter_out_of_range_is_a_typed_error() {
        let t = preset("sepang-undrained-design").unwrap().terrain;
        let v = Variant { slip_resistance: SlipResistance::Linear, slip_resistance_coeff: 0.5, ..Variant::Default };
        let e = evaluate(&Design::table6(), &t, &Operating { slip: 0.1 }, v).unwrap_err();
        assert_eq!(e.to_string(), "model.slip_resistance_coeff = 0.5 is outside the allowed range [0, 0.3]");
    }
}
