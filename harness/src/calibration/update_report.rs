//! What `covalid update` tells people: the JSON report of an update outcome, the tables, the
//! list of problems that make it a disagreement, and the updated scenario's text (the fields
//! set to their posterior medians, each marked with its prior and spread). The update itself is
//! [`super::updating`]'s.

use std::fmt::Write as _;

use anyhow::Context;

use crate::{
    calibration::updating::{
        Comparison, Convergence, Residual, UpdateOutcome, UpdateSettings, relative_of_log_std,
    },
    report::{
        SCHEMA_VERSION,
        update::{
            ComparisonReport, MisfitReport, ParameterUpdate, ResidualReport, UndeterminedReport,
            UnpairedReport, UpdateReport, UpdateSettingsReport,
        },
    },
    scenario::Scenario,
    scenario::fields::{self, field},
};

fn residuals(r: &[Residual]) -> Vec<ResidualReport> {
    r.iter()
        .map(|x| ResidualReport {
            pose: x.pose,
            measured_mode: x.mode,
            fe_mode: x.fe_mode,
            measured_hz: x.measured_hz,
            std_hz: x.std_hz,
            predicted_hz: x.predicted_hz,
            normalised: x.normalised,
            mac: x.mac,
            cluster: x.cluster.clone(),
        })
        .collect()
}

fn comparisons(c: &[Comparison]) -> Vec<ComparisonReport> {
    c.iter()
        .map(|x| ComparisonReport {
            pose: x.pose,
            measured_modes: x.measured_modes.clone(),
            fe_modes: x.fe_modes.clone(),
            measured_hz: x.measured_hz,
            std_hz: x.std_hz,
            predicted_hz: x.predicted_hz,
            normalised: x.normalised,
        })
        .collect()
}

/// A value in the file's unit, to 7 significant digits (the conversion's noise removed).
fn in_unit(si: f64, si_per_unit: f64) -> f64 {
    format!("{:.6e}", si / si_per_unit)
        .parse()
        .unwrap_or(si / si_per_unit)
}

/// A percentage to three significant digits (at most one decimal above 10).
fn pct3(x: f64) -> String {
    if x >= 10.0 {
        format!("{x:.1}")
    } else {
        format!("{x:.3}")
    }
}

fn pose_text(p: &crate::scenario::PoseSpec) -> String {
    format!("({}, {}, {})", p.psi_deg, p.theta_deg, p.z_mm)
}

/// Why the outcome is not an agreement of data and model, each with what to try.
pub fn problems(o: &UpdateOutcome, settings: &UpdateSettings) -> Vec<String> {
    let mut out = Vec::new();
    match o.convergence {
        Convergence::Converged => {}
        c => out.push(format!(
            "NOT CONVERGED ({}) after {} Levenberg-Marquardt steps: the gradient's norm is \
             {:.3e} (prior-scaled) and the Newton decrement {:.3e} posterior standard deviations, \
             above the criterion {:e}; the end point is not an optimum. Try: --max-iterations \
             larger, fewer parameters (--parameter), a wider prior (--prior-std), or check the \
             pairs with `covalid correlate`",
            match c {
                Convergence::Stalled => "stalled: no damped step lowers the objective any more",
                _ => "the step budget ran out",
            },
            o.iterations,
            o.gradient_norm,
            o.decrement,
            settings.decrement_tolerance
        )),
    }
    let m = &o.misfit;
    if !m.passed {
        out.push(format!(
            "MISFIT: the data contradict the model: chi-square {:.4e} over {:.2} degrees of \
             freedom is above {:.3}, its upper {:e} quantile (p = {:.2e}; the residuals are \
             {:.1} times their standard deviations on average). No parameter change can make \
             this model explain these measurements: something the parameters do not describe \
             (a mass, a joint, a boundary condition) differs, or the standard deviations are \
             far too small. The posterior spreads are too narrow to trust and no parameter is \
             reported as determined.",
            m.chi_square,
            m.dof,
            m.threshold,
            m.significance,
            m.p_value,
            m.birge_ratio()
        ));
    }
    if !o.pair_warnings.is_empty() {
        out.push(format!(
            "PAIRING NOT SETTLED after {} fit(s): the updated model pairs the measured modes \
             otherwise than the fit did: {}. Try: --min-mac higher or a narrower --window if a \
             pair flips between two FE modes, or check the pairs with `covalid correlate` on \
             an updated scenario",
            o.pairing_passes,
            o.pair_warnings.join("; ")
        ));
    }
    if !o.unpaired.is_empty() {
        let list: Vec<String> = o
            .unpaired
            .iter()
            .map(|u| {
                format!(
                    "mode {} at {} ({:.4} Hz): {}",
                    u.mode,
                    pose_text(&u.pose),
                    u.measured_hz,
                    u.reason
                )
            })
            .collect();
        out.push(format!(
            "UNPAIRED: {} measured mode(s) no FE mode explains, left out of the fit: {}. Try: \
             --window wider, --min-mac lower (if the sensors cannot tell the modes apart), or \
             remove a mode from the file if it is not a structural mode",
            o.unpaired.len(),
            list.join("; ")
        ));
    }
    out
}

/// The JSON report of an update.
pub fn report(
    scenario: &Scenario,
    measured: &str,
    o: &UpdateOutcome,
    settings: &UpdateSettings,
    out: Option<String>,
    seconds: f64,
) -> UpdateReport {
    let field_of = |p: covalid_model::sensitivity::Parameter| {
        field(&scenario.fields, p)
            .expect("every updated parameter comes from the scenario's fields")
    };
    let names: Vec<String> = o
        .priors
        .iter()
        .map(|p| field_of(p.parameter).path.clone())
        .collect();
    let m = &o.misfit;
    UpdateReport {
        schema_version: SCHEMA_VERSION,
        scenario: scenario.name.clone(),
        machine: crate::report::MachineReport::of(scenario),
        measured: measured.to_string(),
        settings: UpdateSettingsReport {
            window: settings.pairing.window,
            min_mac: settings.pairing.min_mac,
            max_iterations: settings.max_iterations,
            decrement_tolerance: settings.decrement_tolerance,
        },
        parameters: o
            .priors
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let f = field_of(p.parameter);
                let verdict = if !o.trusted() {
                    "not trusted"
                } else if o.determined(i) {
                    "determined"
                } else {
                    "not determined"
                };
                ParameterUpdate {
                    field: f.path.clone(),
                    unit: f.unit.to_string(),
                    prior: in_unit(p.value, f.si_per_unit),
                    prior_relative_std: p.relative_std,
                    prior_log_std: p.log_std(),
                    posterior: in_unit(o.posterior[i], f.si_per_unit),
                    posterior_relative_std: relative_of_log_std(o.posterior_log_std[i]),
                    posterior_log_std: o.posterior_log_std[i],
                    scaled_relative_std: o
                        .scaled_log_std
                        .as_ref()
                        .map(|v| relative_of_log_std(v[i])),
                    scaled_log_std: o.scaled_log_std.as_ref().map(|v| v[i]),
                    change_pct: 100.0 * (o.posterior[i] / p.value - 1.0),
                    prior_sigmas: (o.posterior[i] / p.value).ln() / p.log_std(),
                    determined: o.reported_determined(i),
                    determined_if_model_right: o.determined(i),
                    verdict: verdict.into(),
                }
            })
            .collect(),
        correlation: o
            .correlation
            .row_iter()
            .map(|r| r.iter().copied().collect())
            .collect(),
        singular_values: o.singular_values.clone(),
        undetermined: o
            .undetermined
            .iter()
            .map(|u| UndeterminedReport {
                singular_value: u.singular_value,
                combination: u
                    .combination
                    .iter()
                    .map(|(i, w)| (names[*i].clone(), *w))
                    .collect(),
            })
            .collect(),
        residuals_before: residuals(&o.before),
        residuals_after: residuals(&o.after),
        comparisons_before: comparisons(&o.comparisons_before),
        comparisons_after: comparisons(&o.comparisons_after),
        unpaired: o
            .unpaired
            .iter()
            .map(|u| UnpairedReport {
                pose: u.pose,
                measured_mode: u.mode,
                measured_hz: u.measured_hz,
                reason: u.reason.to_string(),
            })
            .collect(),
        objective_before: o.objective_before,
        objective_after: o.objective_after,
        misfit: MisfitReport {
            chi_square: m.chi_square,
            comparisons: m.comparisons,
            effective_parameters: m.effective_parameters,
            dof: m.dof,
            significance: m.significance,
            threshold: m.threshold,
            p_value: m.p_value,
            birge_ratio: m.birge_ratio(),
            passed: m.passed,
        },
        iterations: o.iterations,
        pairing_passes: o.pairing_passes,
        convergence: match o.convergence {
            Convergence::Converged => "converged",
            Convergence::Stalled => "stalled",
            Convergence::IterationLimit => "iteration-limit",
        }
        .into(),
        converged: o.converged,
        gradient_norm: o.gradient_norm,
        decrement: o.decrement,
        pair_warnings: o.pair_warnings.clone(),
        problems: problems(o, settings),
        out,
        seconds,
    }
}

/// The tables for people (also the recording's summary).
pub fn tables(r: &UpdateReport) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: updated from {} ({} measured modes in {} comparisons, {} unpaired; {} \
         Levenberg-Marquardt steps in {} fit(s), {}; {:.2} s)",
        r.scenario,
        r.measured,
        r.residuals_after.len(),
        r.comparisons_after.len(),
        r.unpaired.len(),
        r.iterations,
        r.pairing_passes,
        if r.converged {
            "converged".to_string()
        } else {
            format!("NOT CONVERGED ({})", r.convergence)
        },
        r.seconds
    );
    let trusted = r.converged && r.misfit.passed;
    let _ = writeln!(
        s,
        "\nspreads: the log-normal's relative standard deviation (std / mean){}",
        if r.misfit.passed {
            ""
        } else {
            "; 'misfit +/-': the posterior's with every standard deviation scaled by \
             sqrt(chi2 / nu)"
        }
    );
    let w = r
        .parameters
        .iter()
        .map(|p| p.field.len())
        .max()
        .unwrap_or(0)
        .max(9);
    let _ = writeln!(
        s,
        "{:<w$} {:>9} {:>12} {:>7} {:>12} {:>7} {:>9} {:>7}  data",
        "parameter", "unit", "prior", "+/- %", "posterior", "+/- %", "change %", "/prior"
    );
    for p in &r.parameters {
        let data = if !trusted {
            match (p.scaled_relative_std, p.scaled_log_std) {
                (_, Some(x)) if x >= 0.5 * p.prior_log_std => {
                    "NOT TRUSTED (misfit: prior dominates)".to_string()
                }
                (Some(x), _) => format!("NOT TRUSTED (misfit +/- {} %)", pct3(100.0 * x)),
                _ => "NOT TRUSTED (not converged)".to_string(),
            }
        } else if p.determined {
            "determines it".to_string()
        } else {
            "NOT determined (prior dominates)".to_string()
        };
        let _ = writeln!(
            s,
            "{:<w$} {:>9} {:>12.6} {:>7.1} {:>12.6} {:>7.1} {:>+9.2} {:>+7.2}  {data}",
            p.field,
            p.unit,
            p.prior,
            100.0 * p.prior_relative_std,
            p.posterior,
            100.0 * p.posterior_relative_std,
            p.change_pct,
            p.prior_sigmas,
        );
    }
    let _ = writeln!(
        s,
        "\n{:>24} {:>5} {:>4} {:>11} {:>8} {:>11} {:>9} {:>11} {:>9} {:>6}",
        "pose (psi, theta, z)",
        "meas",
        "FE",
        "f meas Hz",
        "std Hz",
        "before Hz",
        "/std",
        "after Hz",
        "/std",
        "MAC"
    );
    for (b, a) in r.residuals_before.iter().zip(&r.residuals_after) {
        let opt = |v: Option<f64>, w: usize, d: usize| {
            v.map_or(format!("{:>w$}", "-"), |v| format!("{v:>w$.d$}"))
        };
        let note = if a.fe_mode.is_none() {
            "  unpaired".to_string()
        } else if a.cluster.len() > 1 {
            format!("  cluster {:?}: means compared", a.cluster)
        } else {
            String::new()
        };
        let _ = writeln!(
            s,
            "{:>24} {:>5} {:>4} {:>11.4} {:>8.4} {} {} {} {} {}{note}",
            pose_text(&b.pose),
            b.measured_mode,
            a.fe_mode.map_or("-".into(), |j| j.to_string()),
            b.measured_hz,
            b.std_hz,
            opt(b.predicted_hz, 11, 4),
            opt(b.normalised, 9, 2),
            opt(a.predicted_hz, 11, 4),
            opt(a.normalised, 9, 2),
            opt(a.mac, 6, 3),
        );
    }
    for u in &r.unpaired {
        let _ = writeln!(
            s,
            "unpaired: mode {} at {} ({:.4} Hz): {}",
            u.measured_mode,
            pose_text(&u.pose),
            u.measured_hz,
            u.reason
        );
    }
    let _ = writeln!(
        s,
        "\nobjective Phi (chi-square of the data + prior term): {:.4e} before, {:.4e} after",
        r.objective_before, r.objective_after
    );
    let _ = writeln!(s, "misfit test: {}", r.misfit.summary());
    let _ = writeln!(s, "convergence: {}", r.convergence_summary());
    let sv: Vec<String> = r
        .singular_values
        .iter()
        .map(|v| format!("{v:.3}"))
        .collect();
    let _ = writeln!(
        s,
        "identifiability: singular values of the prior-scaled Jacobian {} (below {:.3}, the \
         posterior keeps more than half the prior's spread along that direction)",
        sv.join(" "),
        crate::calibration::updating::UNDETERMINED_BELOW
    );
    for u in &r.undetermined {
        let _ = writeln!(
            s,
            "  not determined ({:.3}): {}",
            u.singular_value,
            u.leading_terms()
        );
    }
    let n = r.parameters.len();
    let mut strong = Vec::new();
    for i in 0..n {
        for j in i + 1..n {
            let c = r.correlation[i][j];
            if c.abs() > 0.8 {
                strong.push(format!(
                    "{} ~ {} {c:+.2}",
                    r.parameters[i].field, r.parameters[j].field
                ));
            }
        }
    }
    if !strong.is_empty() {
        let _ = writeln!(
            s,
            "posterior correlations beyond 0.8: {}",
            strong.join("; ")
        );
    }
    for w in &r.pair_warnings {
        let _ = writeln!(s, "pairing at the posterior: {w}");
    }
    if let Some(out) = &r.out {
        let _ = writeln!(s, "updated scenario: {out}");
    }
    if r.problems.is_empty() {
        let _ = writeln!(
            s,
            "\nverdict: the updated model agrees with the data (converged, misfit test passed, \
             every measured mode paired)"
        );
    } else {
        let _ = writeln!(s, "\nverdict: DISAGREEMENT");
        for p in &r.problems {
            let _ = writeln!(s, "- {p}");
        }
    }
    s
}

/// The scenario's text with the updated fields set to their posteriors (in the file's units),
/// each with a comment of where it came from; the name gains `-updated`.
pub fn updated_text(
    scenario: &Scenario,
    o: &UpdateOutcome,
    measured: &str,
) -> anyhow::Result<String> {
    let mut doc: toml_edit::DocumentMut = scenario
        .text
        .parse()
        .context("the scenario's own text no longer parses")?;
    for (i, p) in o.priors.iter().enumerate() {
        let f = field(&scenario.fields, p.parameter)
            .with_context(|| format!("{:?} is not a field of the scenario", p.parameter))?;
        let item = fields::item_mut(&mut doc, f).map_err(|e| anyhow::anyhow!(e))?;
        let value = in_unit(o.posterior[i], f.si_per_unit);
        let mut v = toml_edit::Value::from(value);
        v.decor_mut().set_suffix(format!(
            "  # covalid update: prior {}, posterior +/- {:.1} % (log-normal std / mean)",
            in_unit(p.value, f.si_per_unit),
            100.0 * relative_of_log_std(o.posterior_log_std[i])
        ));
        *item = toml_edit::Item::Value(v);
    }
    doc["name"] = toml_edit::value(format!("{}-updated", scenario.name));
    Ok(format!(
        "# Updated by covalid {} from {measured}: the fields marked `covalid update` are the\n\
         # posterior medians of a Bayesian update over {} measured modes (see `covalid update`).\n{}",
        env!("CARGO_PKG_VERSION"),
        o.before.len(),
        doc
    ))
}
