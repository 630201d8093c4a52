//! The calibration report as a [`Doc`].

use crate::calibrate::{Calibration, QuantityFit, CONDITION_WARNING, CORRELATION_WARNING};
use crate::report::{terrain_table, Doc, Item, Table};
use crate::table::{num, sig};
use crate::validate::Scores;

fn opt(x: Option<f64>, digits: usize) -> String {
    x.map_or("–".to_string(), |v| sig(v, digits))
}

fn scores_row(t: &mut Table, q: &QuantityFit, who: &str, s: &Scores) {
    crate::report::scores_row(t, &format!("{} ({})", q.name, q.unit), who, s);
}

/// The whole report: its sections in order, the verdict first.
pub fn doc(c: &Calibration) -> Doc {
    let mut d = Doc::new(format!("trackopt calibrate: {} (model `{}`, data `{}`)", c.name, c.model, c.data));
    for part in [
        verdict,
        intro,
        selection,
        parameters,
        correlation,
        fit_quality,
        residuals,
        resistance,
        tradeoff,
        warnings,
        terrain,
    ] {
        part(&mut d, c);
    }
    d
}

/// The report as Markdown (`report.md`).
pub fn render(c: &Calibration) -> String {
    doc(c).markdown()
}

/// The title, the notes and what was fitted how.
fn intro(d: &mut Doc, c: &Calibration) {
    for line in c.notes.lines().filter(|l| !l.trim().is_empty()) {
        d.paragraph(format!("Note: {line}"));
    }
    let weights: Vec<String> = c.quantities.iter().map(|q| format!("`{}` {}", q.name, num(q.weight))).collect();
    d.paragraph(format!(
        "{} parameters fitted to {} weighted residuals from {} rows by bounded least squares ({}); best of {} \
         deterministic starts (the problem's values, then a scrambled Sobol sequence), {} of which reached the best \
         SSR within 1e-6 relative; status `{}` after {} iterations, {} evaluations of the residual vector over all starts. The weighted residual \
         is weight × row weight × (predicted − measured) in model units (kN, fraction, m); weights: {}.\n\n",
        c.parameters.len(),
        c.residuals,
        c.rows,
        c.method.algorithm,
        c.method.starts,
        c.method.reached_best,
        serde_json::to_value(c.method.status).ok().and_then(|v| v.as_str().map(str::to_owned)).unwrap_or_default(),
        c.method.iterations,
        c.method.evaluations,
        weights.join(", ")
    ));
    if let Some(k) = c.method.screened_rows {
        d.paragraph(format!(
            "The starts were screened on {k} of the {} rows (every {}-th row in file order); the best screened end \
             point was then refined on all rows (the status and iterations above are that refinement's).",
            c.rows,
            c.rows.div_ceil(crate::calibrate::multistart::SCREEN_ROWS)
        ));
    }
    if !c.unused_columns.is_empty() {
        d.paragraph(format!("Data columns not read: {}.\n\n", c.unused_columns.join(", ")));
    }
}

/// The verdict and the structural evidence behind it.
fn verdict(d: &mut Doc, c: &Calibration) {
    if let Some(v) = &c.verdict {
        d.heading(3, "Verdict");
        d.paragraph(v.statement.clone());
        if !v.evidence.is_empty() {
            d.paragraph("What in the model's structure stands in the way (each point computed from this calibration):");
            d.list(v.evidence.iter().map(|e| Item::new(e.clone())));
        }
        if !v.caveats.is_empty() {
            d.paragraph("What the data do not support (each point computed from this calibration):");
            d.list(v.caveats.iter().map(|e| Item::new(e.clone())));
        }
    }
}

/// The fitted parameters with their standard errors and leave-one-out ranges.
fn parameters(d: &mut Doc, c: &Calibration) {
    d.heading(3, "Fitted parameters");
    d.paragraph(format!(
        "SE from cov = s²(JᵀWJ)⁻¹, s² = SSR/(n − p) = {}/{} = {}. LOO range: the smallest and largest value over the \
         {} leave-one-out fits.\n\n",
        sig(c.ssr, 4),
        c.dof,
        sig(c.residual_variance, 4),
        c.rows
    ));
    let mut t = Table::plain(&["parameter", "kind", "start", "fitted", "SE", "min", "max", "LOO range", "note"]);
    for p in &c.parameters {
        t.row([
            format!("`{}`", p.name),
            p.kind.to_string(),
            sig(p.start, 4),
            sig(p.value, 4),
            if p.standard_error.is_finite() { sig(p.standard_error, 2) } else { "–".to_string() },
            num(p.min),
            num(p.max),
            format!("{} … {}", sig(p.loo_min, 4), sig(p.loo_max, 4)),
            p.on_bound.map_or(String::new(), |b| format!("on {} bound", b.key())),
        ]);
    }
    d.table(t);
}

/// The correlation of the estimates and the condition number.
fn correlation(d: &mut Doc, c: &Calibration) {
    d.heading(3, "Correlation of the estimates");
    match &c.correlation {
        Some(corr) => {
            let mut header = vec![String::new()];
            header.extend(c.parameters.iter().map(|p| format!("`{}`", p.name)));
            let mut t = Table::plain(&header);
            for (i, p) in c.parameters.iter().enumerate() {
                let mut row = vec![format!("`{}`", p.name)];
                row.extend(corr[i].iter().map(|x| format!("{x:.3}")));
                t.row(row);
            }
            d.table(t);
        }
        None => {
            d.paragraph("JᵀWJ is singular: no correlations.");
        }
    }
    d.paragraph(format!(
        "\nCondition number of JᵀWJ scaled to unit diagonal: {} (warning above {CONDITION_WARNING}; |correlation| \
         warning above {CORRELATION_WARNING}).\n",
        sig(c.condition_number, 4)
    ));
}

/// The prediction statistics per quantity: start, fitted, leave-one-out, reference.
fn fit_quality(d: &mut Doc, c: &Calibration) {
    let reference = c.reference.as_deref().unwrap_or("reference");
    d.heading(3, "Fit quality: predicted − measured");
    d.paragraph(
        "Unweighted, per quantity, in report units (efficiency in percentage points). `start`: the problem's own \
         terrain and design; `fitted`: in-sample; `LOO-CV`: each row predicted by a fit without it.\n\n",
    );
    let mut t = crate::report::scores_header();
    for q in &c.quantities {
        if let Some(s) = &q.start {
            scores_row(&mut t, q, "start", s);
        }
        scores_row(&mut t, q, "fitted", &q.fitted);
        scores_row(&mut t, q, "LOO-CV", &q.loo);
        if let Some(s) = &q.reference {
            scores_row(&mut t, q, reference, s);
        }
    }
    d.table(t);
}

/// The runs test on the residuals and the residuals against slip, row by row.
fn residuals(d: &mut Doc, c: &Calibration) {
    d.heading(3, "Residuals against slip");
    let mut t = Table::plain(&[
        "quantity",
        "signs by slip",
        "positive",
        "negative",
        "runs",
        "expected runs",
        "z",
        "p (two-sided)",
    ]);
    for q in &c.quantities {
        t.row([
            q.name.to_string(),
            format!("`{}`", q.runs.signs),
            q.runs.positive.to_string(),
            q.runs.negative.to_string(),
            q.runs.runs.to_string(),
            sig(q.runs.expected_runs, 3),
            sig(q.runs.z, 3),
            sig(q.runs.p_two_sided, 3),
        ]);
    }
    d.paragraph(
        "Wald–Wolfowitz runs test on the signs of the fitted residuals in slip order (normal approximation): few \
         runs mean the residuals follow the slip, which refitting cannot remove.",
    );
    d.table(t);
    let mut header = vec!["slip".to_string()];
    for q in &c.quantities {
        header.extend([format!("{} measured", q.name), "fitted".into(), "LOO".into(), "fitted − measured".into()]);
    }
    let has_implied = c.points.iter().any(|p| p.implied_resistance_kn.is_some());
    if has_implied {
        header.extend(["implied R, kN".to_string(), "model R, kN".to_string()]);
    }
    let mut t = Table::plain(&header);
    let mut points: Vec<&crate::calibrate::Point> = c.points.iter().collect();
    points.sort_by(|a, b| a.slip.total_cmp(&b.slip));
    for p in points {
        let mut row = vec![num(p.slip)];
        for q in &c.quantities {
            match p.values.iter().find(|v| v.name == q.name) {
                Some(v) => {
                    row.extend([sig(v.measured, 4), sig(v.fitted, 4), sig(v.loo, 4), sig(v.fitted - v.measured, 3)])
                }
                None => row.extend(["–".to_string(), "–".into(), "–".into(), "–".into()]),
            }
        }
        if has_implied {
            row.extend([opt(p.implied_resistance_kn, 3), sig(p.model_resistance_kn, 4)]);
        }
        t.row(row);
    }
    d.table(t);
}

/// The model's motion resistance against the resistance the measurements imply.
fn resistance(d: &mut Doc, c: &Calibration) {
    let r = &c.resistance;
    d.heading(3, "Motion resistance");
    d.paragraph(format!(
        "The fitted model's motion resistance is {} kN at every slip (compaction {}, bulldozing {}, internal {}; \
         Eq. 21–28 have no slip term). The internal part R_in = m(222 + 3v)/10⁶ (Eq. 27) depends only on weight and \
         speed, so no terrain parameter can take the resistance below {} kN.",
        sig(r.model_kn, 4),
        sig(r.compaction_kn, 4),
        sig(r.bulldozing_kn, 4),
        sig(r.internal_kn, 4),
        sig(r.internal_kn, 4)
    ));
    if let (Some(lo), Some(hi)) = (r.implied.first(), r.implied.last()) {
        let min = r.implied.iter().map(|x| x.1).fold(f64::INFINITY, f64::min);
        let max = r.implied.iter().map(|x| x.1).fold(f64::NEG_INFINITY, f64::max);
        d.paragraph(format!(
            " The measured drawbar pull and efficiency imply R = DP·(μ_t(1 − i)/η − 1) (Eq. 33 solved for the \
             thrust, fitted μ_t = {}): {} kN at slip {}, {} kN at slip {}, between {} and {} kN in all.",
            num(c.design.transmission_efficiency),
            sig(lo.1, 3),
            num(lo.0),
            sig(hi.1, 3),
            num(hi.0),
            sig(min, 3),
            sig(max, 3)
        ));
    }
}

/// The trade-off between the quantities' weights.
fn tradeoff(d: &mut Doc, c: &Calibration) {
    if let Some(tr) = &c.tradeoff {
        d.heading(3, "Trade-off between the quantities");
        d.paragraph(format!(
            "Each row is a separate multi-start fit with the weight of `{}` \
             changed (other weights as above), scored in-sample and by leave-one-out cross-validation (warm-started from that fit).\n\n",
            tr.quantity
        ));
        let mut header = vec![format!("weight of {}", tr.quantity)];
        for q in &c.quantities {
            header.push(format!("{} RMSE, {}", q.name, q.unit));
            header.push("LOO-CV".to_string());
        }
        header.extend(["below the reference: in-sample".to_string(), "LOO-CV".to_string(), "on a bound".to_string()]);
        let yes = |b: Option<bool>| b.map_or("–".to_string(), |b| if b { "yes".into() } else { "no".into() });
        let mut t = Table::plain(&header);
        for r in &tr.rows {
            let mut row = vec![num(r.weight)];
            for (a, b) in r.rmse.iter().zip(&r.loo_rmse) {
                row.push(sig(a.1, 4));
                row.push(sig(b.1, 4));
            }
            row.push(yes(r.beats_reference));
            row.push(yes(r.loo_beats_reference));
            row.push(r.on_bounds.join(", "));
            t.row(row);
        }
        d.table(t);
    }
}

/// The calibration's warnings.
fn warnings(d: &mut Doc, c: &Calibration) {
    d.heading(3, "Warnings");
    if c.warnings.is_empty() {
        d.paragraph("None.");
    } else {
        d.list(c.warnings.iter().map(|w| Item::new(w.clone())));
    }
}

/// The calibrated terrain and the fitted design fields.
fn terrain(d: &mut Doc, c: &Calibration) {
    d.heading(3, "Calibrated terrain");
    d.paragraph(
        "`calibrated.json` (written by `--out DIR`) holds it; a problem file uses it as \
         `\"terrain\": {\"file\": \"calibrated.json\"}`.\n\n",
    );
    d.table(terrain_table(&c.terrain));
    let design: Vec<String> = c
        .parameters
        .iter()
        .filter(|p| p.kind == "design")
        .map(|p| format!("`{}` = {}", p.name, sig(p.value, 4)))
        .collect();
    if !design.is_empty() {
        d.paragraph(format!(
            "\nFitted design fields (not part of the terrain; put them into the problem's `design`): {}.\n",
            design.join(", ")
        ));
    }
    if !c.variant.is_reading_only() {
        d.paragraph(format!(
            "\nFitted model variant (not part of the terrain; put it into the problem's `model`; result.json's \
             `variant` is the object): {}.\n",
            c.variant.describe()
        ));
    }
}

/// The selection-aware cross-validation, when the problem asks for it.
fn selection(d: &mut Doc, c: &Calibration) {
    let Some(s) = &c.selection else { return };
    d.heading(3, "Selection-aware cross-validation");
    d.paragraph(
        "Each candidate variant is fitted to all rows (the same multi-start) and refitted without each row from that \
         optimum; in each fold the candidate with the smallest AICc = n ln(SSR/n) + 2k + 2k(k + 1)/(n − k − 1) on \
         the fold's training residuals (k = parameters + 1) predicts the left-out row.\n\n",
    );
    d.list(s.candidates.iter().enumerate().map(|(i, k)| Item::new(format!("{}. `{}`", i + 1, k.model))));
    let names: Vec<&str> = s.loo_rmse.iter().map(|x| x.0).collect();
    let mut header = vec!["candidate".to_string(), "parameters".into(), "AICc, all rows".into()];
    header.extend(names.iter().map(|n| format!("LOO RMSE {n}")));
    header.push("chosen in folds".into());
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    let mut t = Table::plain(&header);
    let get = |v: &[(&str, f64)], n: &str| v.iter().find(|x| x.0 == n).map_or(f64::NAN, |x| x.1);
    for (i, k) in s.candidates.iter().enumerate() {
        let mut row = vec![(i + 1).to_string(), k.parameters.to_string(), sig(k.aicc, 5)];
        row.extend(names.iter().map(|n| sig(get(&k.loo_rmse, n), 3)));
        row.push(k.chosen_in_folds.to_string());
        t.row(row);
    }
    let mut row = vec!["AICc per fold".to_string(), "–".into(), "–".into()];
    row.extend(names.iter().map(|n| format!("**{}**", sig(get(&s.loo_rmse, n), 3))));
    row.push(s.chosen_per_fold.len().to_string());
    t.row(row);
    d.table(t);
    d.paragraph(format!("\nAICc on all rows prefers `{}`.\n\n", s.chosen_on_all_rows));
}
