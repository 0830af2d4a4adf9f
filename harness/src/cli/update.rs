//! `covalid update [SCENARIO] --measured FILE [--parameter FIELD]... [--out FILE]`: Bayesian
//! updating of the scenario's uncertain parameters (default: every joint stiffness component)
//! from measured modes at several poses (see [`crate::calibration::updating`]), and an updated
//! scenario.
//!
//! Exit codes: 0 when the update agrees with the data (converged, misfit test passed, every
//! measured mode paired); 1 for a disagreement: a search that stalled or ran out of steps, a
//! failed misfit test, an unpaired measured mode, a pairing that did not settle (each named
//! on stderr with what to try; the
//! tables are printed and `--out` is not written); 2 bad input (flags, files, unreachable
//! poses, nothing paired at all); 3 an internal failure (a posterior that cannot be
//! factorised, a model that fails at a measured pose).

use super::out;
use std::{path::PathBuf, process::ExitCode, time::Instant};

use anyhow::Context;

use super::{
    Failure,
    measured_args::MeasuredArgs,
    record_args::{RecordArgs, record_with},
};
use crate::{
    calibration::correlate::{DEFAULT_MIN_MAC, PairingSettings},
    calibration::update_report::{problems, report, tables, updated_text},
    calibration::updating::{Prior, UpdateError, UpdateSettings, update},
    scenario,
    scenario::fields::{self, field},
};

#[derive(Debug, Clone, clap::Args)]
pub struct UpdateArgs {
    /// Scenario: a built-in name, a TOML file, or a name under ./scenarios/.
    #[arg(default_value = "a3-prototype")]
    pub scenario: String,
    #[command(flatten)]
    pub measured: MeasuredArgs,
    /// A parameter to update, by its scenario field; repeat for several [default: every joint
    /// stiffness component, 15].
    #[arg(long = "parameter", value_name = "FIELD")]
    pub parameters: Vec<String>,
    /// Write the updated scenario to FILE (a new file: an existing one is refused). Written
    /// only when the update agrees with the data (exit 0).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Relative half-width of the window a measured mode pairs within, percent.
    #[arg(long, value_name = "PCT", default_value_t = 25.0)]
    pub window: f64,
    /// The least MAC a pair of measured and FE mode may have (shapes measured); the default
    /// lies above what two different modes reach at the 20-sensor set.
    #[arg(long, value_name = "MAC", default_value_t = DEFAULT_MIN_MAC)]
    pub min_mac: f64,
    /// Every updated parameter's prior relative standard deviation, percent: the log-normal
    /// prior's std / mean (its log has std sqrt(ln(1 + r^2))), instead of what the scenario's
    /// [updating] section gives (a wide prior lets the data speak alone).
    #[arg(long, value_name = "PCT")]
    pub prior_std: Option<f64>,
    /// Most Levenberg-Marquardt steps in all.
    #[arg(long, value_name = "N", default_value_t = 200)]
    pub max_iterations: usize,
    /// The misfit test's significance: the chance that a right model fails it.
    #[arg(long, value_name = "ALPHA", default_value_t = 1e-3)]
    pub significance: f64,
    /// Print one JSON object instead of the tables.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub record: RecordArgs,
}

pub fn run(args: &UpdateArgs) -> Result<ExitCode, Failure> {
    let start = Instant::now();
    let scenario = scenario::load(&args.scenario).map_err(Failure::input)?;
    if !(args.window.is_finite() && args.window > 0.0 && args.window <= 100.0) {
        return Err(Failure::input(anyhow::anyhow!(
            "--window = {}: not allowed: a percentage greater than 0 and at most 100",
            args.window
        )));
    }
    if !(args.min_mac.is_finite() && (0.0..=1.0).contains(&args.min_mac)) {
        return Err(Failure::input(anyhow::anyhow!(
            "--min-mac = {}: not allowed: a MAC from 0 to 1",
            args.min_mac
        )));
    }
    // The scenario's own bound on a prior spread (a factor of 11), in percent.
    if let Some(pct) = args.prior_std
        && !(pct.is_finite() && pct > 0.0 && pct <= 1000.0)
    {
        return Err(Failure::input(anyhow::anyhow!(
            "--prior-std = {pct}: not allowed: a percentage greater than 0 and at most 1000"
        )));
    }
    if !(1..=100_000).contains(&args.max_iterations) {
        return Err(Failure::input(anyhow::anyhow!(
            "--max-iterations = {}: not allowed: from 1 to 100000",
            args.max_iterations
        )));
    }
    if !(args.significance.is_finite() && args.significance > 0.0 && args.significance <= 0.5) {
        return Err(Failure::input(anyhow::anyhow!(
            "--significance = {}: not allowed: a probability greater than 0 and at most 0.5",
            args.significance
        )));
    }
    // A component the machine does not have (a spring of a joint freed about that axis: no
    // value in the model) is no parameter to update: left out of the default set, refused
    // when named.
    let has_value = |p: &covalid_model::sensitivity::Parameter| {
        let v = p.get(&scenario.params);
        v.is_finite() && v > 0.0
    };
    let parameters = if args.parameters.is_empty() {
        fields::joint_stiffnesses(&scenario.fields)
            .into_iter()
            .filter(has_value)
            .collect()
    } else {
        let chosen = fields::select(&scenario.fields, &args.parameters, "--parameter")
            .map_err(|e| Failure::input(anyhow::anyhow!(e)))?;
        if let Some(p) = chosen.iter().find(|p| !has_value(p)) {
            let name = field(&scenario.fields, *p).map_or("?", |f| f.path.as_str());
            return Err(Failure::input(anyhow::anyhow!(
                "--parameter = '{name}' is not allowed: the model has no value for it (a \
                 component of a joint the scenario frees about that axis), so no data can \
                 update it"
            )));
        }
        chosen
    };
    if let Some(path) = args.out.as_ref().filter(|p| p.exists()) {
        return Err(Failure::input(anyhow::anyhow!(
            "--out = {}: already exists; choose a new file (an updated scenario never \
             replaces one)",
            path.display()
        )));
    }
    let measurements = args.measured.load(&scenario)?;
    let sink = args
        .record
        .sink_or(|| crate::record::default_path_named(&format!("{}-update", scenario.name)))?;
    let priors: Vec<Prior> = parameters
        .iter()
        .map(|&p| Prior {
            parameter: p,
            value: p.get(&scenario.params),
            relative_std: args
                .prior_std
                .map_or_else(|| scenario.updating.relative_std(p), |pct| pct / 100.0),
        })
        .collect();
    let settings = UpdateSettings {
        pairing: PairingSettings {
            window: args.window / 100.0,
            min_mac: args.min_mac,
            ..PairingSettings::default()
        },
        max_iterations: args.max_iterations,
        significance: args.significance,
        ..UpdateSettings::default()
    };
    let outcome =
        update(&scenario.params, &measurements, &priors, &settings).map_err(|e| match e {
            UpdateError::Nothing(_) | UpdateError::Prior { .. } => {
                Failure::input(anyhow::anyhow!(e))
            }
            UpdateError::Model(
                _,
                covalid_model::ModelError::Unreachable { .. }
                | covalid_model::ModelError::NoClosure { .. },
            ) => Failure::input(anyhow::anyhow!(e)),
            other => Failure::internal(anyhow::anyhow!(other)),
        })?;
    let measured = args.measured.measured.display().to_string();
    let mut disagreement = !problems(&outcome, &settings).is_empty();
    let mut written = None;
    if let Some(path) = &args.out {
        if disagreement {
            eprintln!(
                "--out = {}: not written: the update disagrees with the data (see the verdict)",
                path.display()
            );
        } else {
            let text = updated_text(&scenario, &outcome, &measured).map_err(Failure::internal)?;
            // The file must parse as a scenario before it is written.
            scenario::parse(&text, scenario::Source::File(path.clone()))
                .context("the updated scenario does not validate")
                .map_err(Failure::internal)?;
            crate::maps::workplane::write_output(path, &text, false).map_err(Failure::input)?;
            written = Some(path.display().to_string());
        }
    }
    let r = report(
        &scenario,
        &measured,
        &outcome,
        &settings,
        written,
        start.elapsed().as_secs_f64(),
    );
    disagreement |= !r.problems.is_empty();
    let text = tables(&r);
    if args.json {
        super::emit_json(&r)?;
    } else {
        out!("{text}");
    }
    if disagreement {
        for p in &r.problems {
            eprintln!("disagreement: {p}");
        }
    }
    let code = if disagreement {
        ExitCode::from(super::EXIT_DISAGREEMENT)
    } else {
        ExitCode::SUCCESS
    };
    // The verdict is out; a recording that fails now does not hide a disagreement.
    match record_with(sink, &scenario.name, |rec| {
        crate::record::record_update(rec, &r)
    }) {
        Ok(()) => Ok(code),
        Err(e) if !disagreement => Err(e),
        Err(Failure::Input(e) | Failure::Internal(e)) => {
            eprintln!("error: the recording failed (the verdict above stands): {e:#}");
            Ok(code)
        }
    }
}
