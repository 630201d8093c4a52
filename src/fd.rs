//! Finite differences, once for the crate: which points a derivative uses (central where both
//! sides can be evaluated, one-sided of second order at an edge, first order when only one extra
//! point works), the formula that combines them, the step rules, the rounding floor of a
//! difference and the two-step check.
//!
//! The SQP (`opt::sqp`), the calibration's Jacobian (`calibrate::fit`) and the local sensitivity
//! (`sensitivity::local`) all take their derivatives from [`stencil`] and [`Stencil::derivative`].
//! Each keeps its own arithmetic through [`Formula`], so that its numbers stay the same to the
//! last digit.

/// Which side(s) of the point a derivative uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    Central,
    Forward,
    Backward,
}

impl Side {
    /// `central`, `forward` or `backward`, as the reports print it.
    pub fn name(self) -> &'static str {
        match self {
            Side::Central => "central",
            Side::Forward => "forward",
            Side::Backward => "backward",
        }
    }
}

/// Values of a vector function at a point moved by `offset` along one coordinate.
#[derive(Clone, Debug)]
pub struct Point {
    /// The offset actually used (a caller may clamp the requested step to its box).
    pub offset: f64,
    pub values: Vec<f64>,
}

/// The points of one derivative: for a central difference `near` is the `+h` point and `far`
/// the `−h` point; for a one-sided one `near` is at `±h` and `far`, if it could be evaluated, at
/// twice `near`'s offset.
#[derive(Clone, Debug)]
pub struct Stencil {
    pub side: Side,
    pub near: Point,
    pub far: Option<Point>,
}

/// How a caller combines the values of a [`Stencil`] (the formulas agree up to rounding).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Formula {
    /// Nominal step `h`: `(v₊ − v₋)/2h`; one-sided `(∓3v₀ ± 4v₁ ∓ v₂)/2h`, else `±(v₁ − v₀)/h`.
    Values,
    /// Nominal step `h`: `(v₊ − v₋)/2h`; one-sided `±(4(v₁ − v₀) − (v₂ − v₀))/2h`, written in
    /// differences so that a value that does not move gives exactly 0; no first-order fallback.
    Differences,
    /// The actual offsets `a`, `b` of the points (which may differ from the nominal step):
    /// weights `(w₀, w₁, w₂)` of the values at `(0, a, b)` exact for quadratics.
    Offsets,
}

/// The points of a derivative along one coordinate with nominal step `h`: `probe(step)` returns
/// the values at the point moved by `step` (`None` where it leaves the caller's box or domain or
/// cannot be evaluated). `near_allowed(step)` is asked before probing `±h` only. The order of
/// the probes is `+h`, `−h`, then the far one-sided point; `None` when neither side works.
pub fn stencil(
    h: f64,
    near_allowed: impl Fn(f64) -> bool,
    mut probe: impl FnMut(f64) -> Option<Point>,
) -> Option<Stencil> {
    let plus = if near_allowed(h) { probe(h) } else { None };
    let minus = if near_allowed(-h) { probe(-h) } else { None };
    match (plus, minus) {
        (Some(p), Some(m)) => Some(Stencil { side: Side::Central, near: p, far: Some(m) }),
        (Some(near), None) | (None, Some(near)) => {
            let side = if near.offset > 0.0 { Side::Forward } else { Side::Backward };
            let far = probe(2.0 * near.offset);
            Some(Stencil { side, near, far })
        }
        (None, None) => None,
    }
}

impl Stencil {
    /// Weights `(w₀, w₁, w₂)` of the values at offsets `(0, near, far)` ([`Formula::Offsets`]).
    pub fn weights(&self) -> (f64, f64, f64) {
        let a = self.near.offset;
        match (&self.far, self.side) {
            (Some(m), Side::Central) => {
                let d = a - m.offset;
                (0.0, 1.0 / d, -1.0 / d)
            }
            (Some(q), _) => {
                let b = q.offset;
                (-(a + b) / (a * b), b / (a * (b - a)), -a / (b * (b - a)))
            }
            (None, _) => (-1.0 / a, 1.0 / a, 0.0),
        }
    }

    /// The derivative of every component, with `v0` the values at the point itself and `h` the
    /// nominal step; `None` where the formula needs a point the stencil does not have.
    pub fn derivative(&self, v0: &[f64], h: f64, formula: Formula) -> Option<Vec<f64>> {
        let a = &self.near.values;
        let n = a.len();
        let sign = if self.side == Side::Backward { -1.0 } else { 1.0 };
        match (formula, self.side, &self.far) {
            (Formula::Values | Formula::Differences, Side::Central, Some(m)) => {
                Some(a.iter().zip(&m.values).map(|(a, b)| (a - b) / (2.0 * h)).collect())
            }
            (Formula::Values, Side::Forward, Some(b)) => {
                let b = &b.values;
                Some((0..n).map(|k| (-3.0 * v0[k] + 4.0 * a[k] - b[k]) / (2.0 * h)).collect())
            }
            (Formula::Values, Side::Backward, Some(b)) => {
                let b = &b.values;
                Some((0..n).map(|k| (3.0 * v0[k] - 4.0 * a[k] + b[k]) / (2.0 * h)).collect())
            }
            (Formula::Values, Side::Forward, None) => Some(a.iter().zip(v0).map(|(x, y)| (x - y) / h).collect()),
            (Formula::Values, Side::Backward, None) => Some(v0.iter().zip(a).map(|(x, y)| (x - y) / h).collect()),
            (Formula::Differences, _, Some(b)) => {
                let b = &b.values;
                Some((0..n).map(|k| sign * (4.0 * (a[k] - v0[k]) - (b[k] - v0[k])) / (2.0 * h)).collect())
            }
            (Formula::Differences, _, None) => None,
            (Formula::Offsets, _, far) => {
                let w = self.weights();
                let zero = vec![0.0; n];
                let b = far.as_ref().map_or(&zero, |p| &p.values);
                Some((0..n).map(|k| w.0 * v0[k] + w.1 * a[k] + w.2 * b[k]).collect())
            }
            (_, Side::Central, None) => None,
        }
    }

    /// Second derivatives at the point from its three values ([`second_difference`]), NaN per
    /// component without a far point or where rounding noise swamps it.
    pub fn curvature(&self, v0: &[f64]) -> Option<Vec<f64>> {
        let far = self.far.as_ref()?;
        let (a, b) = (self.near.offset, far.offset);
        Some((0..v0.len()).map(|k| second_difference(v0[k], self.near.values[k], far.values[k], a, b)).collect())
    }
}

/// Second derivative at 0 from values at offsets 0, `a`, `b` (distinct, non-zero); NaN unless it
/// stands well above rounding noise.
pub fn second_difference(v0: f64, va: f64, vb: f64, a: f64, b: f64) -> f64 {
    let c = 2.0 * ((va - v0) / a - (vb - v0) / b) / (a - b);
    let scale = v0.abs().max(va.abs()).max(vb.abs());
    let noise = 8.0 * f64::EPSILON * scale / (a.abs() * b.abs());
    if c.is_finite() && c.abs() > 100.0 * noise {
        c
    } else {
        f64::NAN
    }
}

/// A relative step setting made safe: NaN or infinite falls back to `default`, the rest is
/// clamped to `[1e-12, 0.1]`.
pub fn relative_step(setting: f64, default: f64) -> f64 {
    if setting.is_finite() {
        setting.clamp(1e-12, 0.1)
    } else {
        default
    }
}

/// The step of a parameter of typical size `typical` at relative step `relative` (e.g. 1e-5 of a
/// box width or of the value).
pub fn scaled_step(relative: f64, typical: f64) -> f64 {
    relative * typical
}

/// Rounding floor of a central difference of a value of size |f| at step `h`: an error of about
/// ε|f|/h; the factor 2 allows for evaluation rounding somewhat above ε|f|.
pub fn noise_floor(f: f64, h: f64) -> f64 {
    2.0 * f64::EPSILON * (1.0 + f.abs()) / h
}

/// The two-step check: the largest relative disagreement between derivatives `d1` (step h) and
/// `d2` (step 10h) over the components, each relative to the larger of the two and floored at
/// `floors` (one per component; components beyond `floors` are not compared); NaN when either
/// derivative is missing.
pub fn two_step_disagreement(d1: Option<&[f64]>, d2: Option<&[f64]>, floors: &[f64]) -> f64 {
    match (d1, d2) {
        (Some(a), Some(b)) => a
            .iter()
            .zip(b)
            .zip(floors)
            .map(|((a, b), floor)| (a - b).abs() / a.abs().max(b.abs()).max(*floor))
            .fold(0.0, f64::max),
        _ => f64::NAN,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Probes of `f` along one coordinate from `x0` inside `[lo, hi]`.
    fn probe_of(f: fn(f64) -> f64, x0: f64, lo: f64, hi: f64) -> impl FnMut(f64) -> Option<Point> {
        move |s| (lo..=hi).contains(&(x0 + s)).then(|| Point { offset: s, values: vec![f(x0 + s)] })
    }

    #[test]
    fn central_inside_and_one_sided_at_the_edges() {
        let cube = |x: f64| x * x * x;
        let h = 1e-4;
        for (x0, side) in [(0.5, Side::Central), (0.0, Side::Forward), (1.0, Side::Backward)] {
            let s = stencil(h, |_| true, probe_of(cube, x0, 0.0, 1.0)).unwrap();
            assert_eq!(s.side, side);
            let exact = 3.0 * x0 * x0;
            for formula in [Formula::Values, Formula::Differences, Formula::Offsets] {
                let d = s.derivative(&[cube(x0)], h, formula).unwrap()[0];
                assert!((d - exact).abs() < 1e-7, "{side:?} {formula:?}: {d} against {exact}");
            }
            let c = s.curvature(&[cube(x0)]).unwrap()[0];
            assert!((c - 6.0 * x0).abs() < 1e-3 || x0 == 0.0, "{side:?}: curvature {c}");
        }
    }

    #[test]
    fn first_order_only_when_the_far_point_fails() {
        let sq = |x: f64| x * x;
        // The box [0, 1.5e-4] holds +h but not +2h.
        let s = stencil(1e-4, |_| true, probe_of(sq, 0.0, 0.0, 1.5e-4)).unwrap();
        assert!(s.far.is_none());
        assert!((s.derivative(&[0.0], 1e-4, Formula::Values).unwrap()[0] - 1e-4).abs() < 1e-12);
        assert!(s.derivative(&[0.0], 1e-4, Formula::Differences).is_none());
        assert_eq!(s.weights(), (-1e4, 1e4, 0.0));
        assert!(stencil(1e-4, |_| false, probe_of(sq, 0.0, 0.0, 1.0)).is_none());
    }

    #[test]
    fn differences_give_exact_zero_for_a_constant() {
        let s = stencil(1e-3, |_| true, probe_of(|_| 0.1 + 0.2, 0.0, 0.0, 1.0)).unwrap();
        assert_eq!(s.derivative(&[0.1 + 0.2], 1e-3, Formula::Differences).unwrap(), [0.0]);
    }

    #[test]
    fn step_rules_and_checks() {
        assert_eq!(relative_step(f64::NAN, 1e-6), 1e-6);
        assert_eq!(relative_step(1.0, 1e-6), 0.1);
        assert_eq!(relative_step(0.0, 1e-6), 1e-12);
        assert!((noise_floor(1.0, 1e-6) - 4.0 * f64::EPSILON / 1e-6).abs() < 1e-20);
        assert!(two_step_disagreement(Some(&[1.0]), None, &[0.0]).is_nan());
        assert_eq!(two_step_disagreement(Some(&[1.0, 2.0]), Some(&[1.0, 1.0]), &[0.0, 0.0]), 0.5);
        assert_eq!(two_step_disagreement(Some(&[1.0]), Some(&[2.0]), &[4.0]), 0.25);
        assert!(second_difference(1.0, 1.0, 1.0, 1e-3, -1e-3).is_nan());
    }
}
