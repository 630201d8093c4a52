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
pub mod geometry;
pub mod power;
pub mod resistance;
pub mod sinkage;
pub mod slip;
pub mod terrain;
pub mod thrust;

pub use design::{sprocket_diameter_from_teeth, Design};
pub use error::{ModelError, Range};
pub use terrain::{preset, presets, Preset, ShearLaw, Terrain, TERRAIN_FIELDS};

use serde::{Deserialize, Serialize};

/// Which reading of the paper to evaluate.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Variant {
    /// docs/MODEL.md's fixed reading.
    #[default]
    Default,
    /// The paper as printed: Wong's peak shear law whatever the terrain says, and
    /// i_mp = (i_fi + i_rs)/2 (Eq. 15). Everything else as `default`.
    Literal,
}

impl Variant {
    pub fn name(self) -> &'static str {
        match self {
            Variant::Default => "default",
            Variant::Literal => "literal",
        }
    }
}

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
        #[derive(Clone, Copy, Debug, PartialEq, Serialize)]
        pub struct Performance {
            $( #[doc = $doc] #[doc = ""] #[doc = $eq] pub $field: f64, )*
            /// Steerability margin 2(μ − f_r)/μ_l − L/T (≥ 0 steers); only when the tread is given.
            #[serde(skip_serializing_if = "Option::is_none")]
            pub steerability_margin: Option<f64>,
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
        }

        /// The metrics a problem file can constrain or optimise, in [`Metric`]'s order.
        pub const METRICS: &[MetricInfo] = &[
            $( MetricInfo { id: Metric::$variant, name: stringify!($field), unit: $unit, equation: $eq,
                            description: $doc, get: |p: &Performance| p.$field }, )*
            MetricInfo { id: Metric::SteerabilityMargin, name: "steerability_margin", unit: "-",
                         equation: "Wong: 2(μ − f_r)/μ_l − L/T",
                         description: "steerability margin of skid steering (needs design.tread_m)",
                         get: |p: &Performance| p.steerability_margin.unwrap_or(f64::NAN) },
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

impl std::fmt::Display for Metric {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A name that is no metric: its message says so, suggests the closest name (edit distance at
/// most 2) and lists the valid ones.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{}", unknown_name_message("metric", name, &metric_names()))]
pub struct UnknownMetric {
    pub name: String,
}

/// "unknown KIND `NAME`; did you mean `X`? valid names: a, b, …": the suggestion when one valid
/// name is within an edit distance of 2 (the closest, first in list order on a tie).
pub fn unknown_name_message(kind: &str, name: &str, valid: &[&str]) -> String {
    let close = valid
        .iter()
        .map(|v| (strsim::levenshtein(name, v), *v))
        .filter(|(d, _)| *d <= 2)
        .min_by_key(|(d, _)| *d)
        .map_or(String::new(), |(_, v)| format!(" did you mean `{v}`?"));
    format!("unknown {kind} `{name}`;{close} valid names: {}", valid.join(", "))
}

impl std::str::FromStr for Metric {
    type Err = UnknownMetric;
    fn from_str(name: &str) -> Result<Metric, UnknownMetric> {
        metric(name).map(|m| m.id).ok_or_else(|| UnknownMetric { name: name.to_string() })
    }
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
/// positive (`docs/MODEL.md`, "Edges of the domain"; `tests/properties.rs`).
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
    evaluate_unchecked(design, terrain, operating.slip, variant)
}

/// [`evaluate`] without the up-front checks, for callers that have already checked the inputs
/// (the optimiser's inner loop). Still refuses buried wheels.
pub fn evaluate_unchecked(d: &Design, t: &Terrain, i: f64, variant: Variant) -> Result<Performance, ModelError> {
    // A sprocket given by its teeth follows the track pitch: D_rs = T_p / sin(π/z).
    let d = &d.with_sprocket_resolved();
    let (b, l, w) = (d.track_width_m, d.contact_length_m, d.weight_kn);
    let (m_m, k_p) = (t.mat_stiffness_kn_m3, t.peat_stiffness_kn_m3);
    let r_fi = d.idler_diameter_m / 2.0;
    let r_rs = d.sprocket_pitch_diameter_m / 2.0;

    // Steps 1–5: pressures and end sinkages (Eq. 1–2).
    let sigma = sinkage::mean_pressure_kpa(w, b, l);
    let d_h = sinkage::hydraulic_diameter_m(b, l);
    let (p_fi, p_rs) = sinkage::end_pressures_kpa(sigma, d.cg_offset_m, l);
    let z_fi = sinkage::sinkage_m(p_fi, m_m, k_p, d_h);
    let z_rs = sinkage::sinkage_m(p_rs, m_m, k_p, d_h);
    if z_fi >= r_fi {
        return Err(ModelError::Buried { wheel: "idler", sinkage_m: z_fi, radius_m: r_fi });
    }
    if z_rs >= r_rs {
        return Err(ModelError::Buried { wheel: "sprocket", sinkage_m: z_rs, radius_m: r_rs });
    }

    // Steps 6–8: trim, entry and exit angles, arc lengths (Eq. 5–7). Eq. 5 needs |z_rs − z_fi| < L
    // (a track shorter than the sinkage difference cannot tilt that far), and Eq. 6 a contact
    // angle below 90°, z < R·cos θ_ti (otherwise the track meets the surface above the axle).
    if (z_rs - z_fi).abs() >= l {
        return Err(ModelError::TrimTooSteep { sinkage_difference_m: (z_rs - z_fi).abs(), contact_length_m: l });
    }
    let th_ti = geometry::trim_angle_rad(z_fi, z_rs, l);
    let cos_ti = th_ti.cos();
    let cos_fi = geometry::contact_angle_cos(cos_ti, z_fi, r_fi);
    let cos_rs = geometry::contact_angle_cos(cos_ti, z_rs, r_rs);
    for (wheel, field, cos, z, r) in [
        ("idler", "idler_diameter_m", cos_fi, z_fi, r_fi),
        ("sprocket", "sprocket_pitch_diameter_m", cos_rs, z_rs, r_rs),
    ] {
        if cos <= 0.0 {
            let trim_deg = th_ti.to_degrees();
            return Err(ModelError::SunkPastAxle { wheel, field, sinkage_m: z, limit_m: r * cos_ti, trim_deg });
        }
    }
    let th_fi = cos_fi.acos();
    let th_rs = cos_rs.acos();
    let l_fib = geometry::arc_length_m(r_fi, th_fi, th_ti);
    let l_rsb = geometry::arc_length_m(r_rs, th_rs, th_ti);

    // Step 9: road-wheel sinkage (Eq. 3–4, 35).
    let s_r = sinkage::road_wheel_spacing_m(d.road_wheel_diameter_m, d.road_wheel_gap_m);
    // Floored at 0: with the CG far forward (θ_ti < 0) and many wheels, Eq. 3–4 could place the
    // mean road-wheel sinkage above the surface; a track cannot rise above it (docs/MODEL.md §3,
    // step 9), and a negative sinkage has no meaning for Eq. 22–26.
    let z_mp = sinkage::main_sinkage_m(z_fi, d.road_wheels, s_r, th_ti).max(0.0);

    // Step 10: segment slips (Eq. 8–11).
    let i_fi = slip::arc_slip_bounded(i, th_fi, th_ti, cos_fi, cos_ti);
    let i_rs = slip::arc_slip_bounded(i, th_rs, th_ti, cos_rs, cos_ti);
    let i_mp = match variant {
        Variant::Default => i,
        Variant::Literal => slip::literal_main_slip(i_fi, i_rs),
    };
    let law = match variant {
        Variant::Default => t.shear_law,
        Variant::Literal => ShearLaw::WongPeak,
    };

    // Steps 11–12: thrust (Eq. 12–20).
    let phi = t.friction_angle_deg.to_radians();
    let tan_phi = phi.tan();
    let perim = thrust::shear_perimeter_m(b, d.grouser_height_m);
    let k = t.shear_modulus_m;
    let c = t.cohesion_kpa;
    let f_fi = thrust::segment_thrust_kn(perim, l_fib, p_fi, c, tan_phi, i_fi, k, law);
    let f_mp = thrust::segment_thrust_kn(perim, l, sigma, c, tan_phi, i_mp, k, law);
    let f_rs = thrust::segment_thrust_kn(perim, l_rsb, p_rs, c, tan_phi, i_rs, k, law);
    let f_tt = f_fi + f_mp + f_rs;

    // Step 13: compaction (Eq. 21–23), whole-track D_h.
    let l_mp = (l - l_fib - l_rsb).max(0.0);
    let works = [z_fi, z_mp, z_rs].map(|z| resistance::compaction_work_kn_m(z, m_m, k_p, d_h));
    let r_c = resistance::compaction_kn(b, l, [l_fib, l_mp, l_rsb], works);

    // Step 14: bulldozing (Eq. 24–26).
    let n_phi = resistance::n_phi(phi);
    let [rb_fi, rb_mp, rb_rs] =
        [z_fi, z_mp, z_rs].map(|z| resistance::bulldozing_kn(b, z, t.bulk_density_kn_m3, c, n_phi));
    let r_bull = rb_fi + rb_mp + rb_rs;

    // Steps 15–16: internal and total resistance (Eq. 27–28), drawbar pull.
    let r_in = resistance::internal_kn(w, d.speed_kmh);
    let r_tm = r_c + r_bull + r_in;
    let dp = f_tt - r_tm;

    // Step 17: powers and efficiency (Eq. 30–33).
    let mu_t = d.transmission_efficiency;
    let p_e = power::engine_power_kw(f_tt, d.speed_kmh, mu_t);
    let p_d = power::drawbar_power_kw(dp, d.speed_kmh, i);
    let eta = power::tractive_efficiency(dp, f_tt, i, mu_t);

    // The normal reaction (with Eq. 29) must hold the track on the ground: F_tt sin θ_ti ≤ W.
    let f_n = power::normal_reaction_kn(w, f_tt, th_ti);
    if f_n < 0.0 {
        let trim_deg = th_ti.to_degrees();
        return Err(ModelError::ThrustLiftsTrack {
            cg_offset_m: d.cg_offset_m,
            thrust_kn: f_tt,
            weight_kn: w,
            trim_deg,
        });
    }

    // Step 18: sprocket torque and power (Eq. 29–30).
    let torque = power::sprocket_torque_knm(&power::TorqueInputs {
        thrust_kn: f_tt,
        resistance_kn: r_tm,
        weight_kn: w,
        sprocket_radius_m: r_rs,
        grouser_height_m: d.grouser_height_m,
        cg_height_m: d.cg_height_m,
        contact_length_m: l,
        cg_offset_m: d.cg_offset_m,
        trim_rad: th_ti,
    });
    let n_rs = power::sprocket_speed_rpm(d.speed_kmh, d.sprocket_pitch_diameter_m);

    // Steps 19–21: fluctuation, wheel fit, coefficients, steering.
    let room = geometry::road_wheel_room_m(l, d.sprocket_pitch_diameter_m, d.idler_diameter_m);
    // The supporting rollers must fit on the top run (as `Design::check`), also for the optimiser.
    let rollers_m = f64::from(d.support_rollers) * d.support_roller_diameter_m;
    if rollers_m > room && d.support_rollers > 0 {
        return Err(ModelError::SupportRollersDoNotFit {
            rollers: d.support_rollers,
            needed_m: rollers_m,
            room_m: room,
        });
    }
    let (n_max, _) = geometry::max_road_wheels(room, s_r);
    let mmp = sinkage::mean_maximum_pressure_kpa(w, d.road_wheels, b, d.track_pitch_m, d.road_wheel_diameter_m);
    let mu = f_tt / w;
    let f_r = r_tm / w;

    Ok(Performance {
        slip: i,
        ground_pressure_kpa: sigma,
        pressure_front_kpa: p_fi,
        pressure_rear_kpa: p_rs,
        peak_ground_pressure_kpa: p_fi.max(p_rs),
        mean_maximum_pressure_kpa: mmp,
        hydraulic_diameter_m: d_h,
        sinkage_front_m: z_fi,
        sinkage_main_m: z_mp,
        sinkage_rear_m: z_rs,
        max_sinkage_m: z_fi.max(z_mp).max(z_rs),
        trim_angle_deg: th_ti.to_degrees(),
        entry_angle_deg: th_fi.to_degrees(),
        exit_angle_deg: th_rs.to_degrees(),
        arc_length_front_m: l_fib,
        arc_length_rear_m: l_rsb,
        slip_front: i_fi,
        slip_main: i_mp,
        slip_rear: i_rs,
        grouser_angle_deg: thrust::grouser_angle_rad(d.grouser_height_m, b).to_degrees(),
        thrust_front_kn: f_fi,
        thrust_main_kn: f_mp,
        thrust_rear_kn: f_rs,
        thrust_kn: f_tt,
        compaction_kn: r_c,
        bulldozing_front_kn: rb_fi,
        bulldozing_main_kn: rb_mp,
        bulldozing_rear_kn: rb_rs,
        bulldozing_kn: r_bull,
        internal_kn: r_in,
        resistance_kn: r_tm,
        drawbar_pull_kn: dp,
        engine_power_kw: p_e,
        drawbar_power_kw: p_d,
        tractive_efficiency: eta,
        normal_reaction_kn: f_n,
        sprocket_torque_knm: torque,
        sprocket_speed_rpm: n_rs,
        sprocket_power_kw: power::sprocket_power_kw(torque, n_rs),
        speed_fluctuation: geometry::speed_fluctuation(d.track_pitch_m, d.sprocket_pitch_diameter_m),
        motion_resistance_coeff: f_r,
        drawbar_pull_coeff: dp / w,
        thrust_coeff: mu,
        road_wheel_spacing_m: s_r,
        road_wheel_fit_m: room - f64::from(d.road_wheels) * s_r,
        max_road_wheels: n_max,
        road_wheel_spare_slots: geometry::road_wheel_spare_slots(n_max, d.road_wheels),
        idler_center_y_m: geometry::idler_center_y_m(d.idler_diameter_m, d.sprocket_pitch_diameter_m),
        track_length_m: geometry::track_length_m(l, d.idler_diameter_m, d.sprocket_pitch_diameter_m),
        wheel_spacing_to_pitch: s_r / d.track_pitch_m,
        sprocket_to_pitch: d.sprocket_pitch_diameter_m / d.track_pitch_m,
        footprint_m2: 2.0 * b * l,
        cg_offset_ratio: 6.0 * d.cg_offset_m / l,
        turning_resistance_knm: power::turning_resistance_knm(d.lateral_resistance_coeff, w, l),
        steerability_margin: d
            .tread_m
            .map(|tread| power::steerability_margin(mu, f_r, d.lateral_resistance_coeff, l, tread)),
    })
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
        assert!(
            e.starts_with("unknown metric `drawbar_pul_kn`; did you mean `drawbar_pull_kn`? valid names: slip, "),
            "{e}"
        );
        // Beyond an edit distance of 2: no suggestion, today's text.
        let e = "efficiency".parse::<Metric>().unwrap_err().to_string();
        assert!(e.starts_with("unknown metric `efficiency`; valid names: slip, ground_pressure_kpa, "), "{e}");
        assert!(e.ends_with(&metric_names().last().unwrap().to_string()), "{e}");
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
}
