//! `covalid correlate [SCENARIO] --measured FILE [--sensors FILE --shapes FILE | --uff FILE]`:
//! the FE model against measured modes, pose by pose (see [`crate::calibration::correlate`]).
//! A diagnostic: it exits 0 whatever the pairs (an unpaired measured mode is listed with its
//! reason); `covalid update` is the command that judges.

use super::out;
use std::{path::PathBuf, process::ExitCode};

use super::{
    Failure,
    measured_args::MeasuredArgs,
    record_args::{RecordArgs, record_with},
};
use crate::{
    calibration::correlate::{DEFAULT_MIN_MAC, PairingSettings, correlate},
    calibration::correlate_report::{report, tables},
    calibration::frf_correlate::FrfTolerances,
    scenario,
};

#[derive(Debug, Clone, clap::Args)]
pub struct CorrelateArgs {
    /// Scenario: a built-in name, a TOML file, or a name under ./scenarios/.
    #[arg(default_value = "a3-prototype")]
    pub scenario: String,
    #[command(flatten)]
    pub measured: Option<MeasuredArgs>,
    /// Relative half-width of the window a measured mode pairs within, percent.
    #[arg(
        long,
        value_name = "PCT",
        default_value_t = 25.0,
        conflicts_with = "frf"
    )]
    pub window: f64,
    /// The least MAC a pair of measured and FE mode may have (shapes measured); the default
    /// lies above what two different modes reach at the 20-sensor set.
    #[arg(long, value_name = "MAC", default_value_t = DEFAULT_MIN_MAC, conflicts_with = "frf")]
    pub min_mac: f64,
    /// Measured tool-point FRFs instead: a universal file of datasets 58, each record's pose,
    /// window and axes on its ID lines as `covalid measure --frf` writes them; compared with
    /// the FE direct solution at each record's s (FRAC, CSAC, CSF, peaks).
    #[arg(long, value_name = "FILE", conflicts_with_all = ["measured", "sensors", "shapes", "uff", "rrd", "connect", "spawn"])]
    pub frf: Option<PathBuf>,
    /// With --frf, the pose of a file whose records carry no pose line.
    #[arg(long, value_name = "PSI_DEG,THETA_DEG,Z_MM", value_parser = super::parse_pose, allow_hyphen_values = true, requires = "frf")]
    pub pose: Option<crate::scenario::PoseSpec>,
    /// With --frf, the least FRAC every judged FRF must reach, else exit 1 (default and reason:
    /// `FrfTolerances::default`, README `covalid correlate --frf`).
    #[arg(long, value_name = "FRAC", default_value_t = FrfTolerances::default().min_frac, requires = "frf")]
    pub min_frac: f64,
    /// With --frf, the least median CSAC of a pose (shape and sign at a line), else exit 1.
    #[arg(long, value_name = "CSAC", default_value_t = FrfTolerances::default().min_csac, requires = "frf")]
    pub min_csac: f64,
    /// With --frf, the least median CSF of a pose (shape, sign and amplitude), else exit 1.
    #[arg(long, value_name = "CSF", default_value_t = FrfTolerances::default().min_csf, requires = "frf")]
    pub min_csf: f64,
    /// With --frf, the largest |frequency gap| of a judged peak, percent, else exit 1.
    #[arg(long, value_name = "PCT", default_value_t = FrfTolerances::default().max_frequency_gap_pct, requires = "frf")]
    pub max_frequency_gap_pct: f64,
    /// With --frf, the largest |gap| of a judged peak's |H|, percent of the FE's, else exit 1.
    #[arg(long, value_name = "PCT", default_value_t = FrfTolerances::default().max_compliance_gap_pct, requires = "frf")]
    pub max_compliance_gap_pct: f64,
    /// With --frf, the largest |level ratio - 1| of a judged FRF against the FE's, percent
    /// (its root-sum-square over the lines), else exit 1.
    #[arg(long, value_name = "PCT", default_value_t = FrfTolerances::default().max_amplitude_gap_pct, requires = "frf")]
    pub max_amplitude_gap_pct: f64,
    /// With --frf, an FRF is judged when its FE or measured peak reaches this share of its
    /// pose's largest.
    #[arg(long, value_name = "SHARE", default_value_t = FrfTolerances::default().judged_share, requires = "frf")]
    pub judged_share: f64,
    /// Print one JSON object instead of the tables.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub record: RecordArgs,
}

/// The FE model's failure at a measured pose: bad input when the pose is unreachable.
pub(super) fn pose_failure(p: crate::scenario::PoseSpec, e: covalid_model::ModelError) -> Failure {
    let msg = anyhow::anyhow!(
        "at measured pose (psi {} deg, theta {} deg, z {} mm): {e}",
        p.psi_deg,
        p.theta_deg,
        p.z_mm
    );
    match e {
        covalid_model::ModelError::Unreachable { .. } => Failure::input(msg),
        _ => Failure::internal(msg),
    }
}

/// Measured modes against the FE model (`--frf` goes to `correlate_frf`, from `cli/mod.rs`).
pub fn run(args: &CorrelateArgs) -> Result<ExitCode, Failure> {
    let Some(measured) = &args.measured else {
        return Err(Failure::input(anyhow::anyhow!(
            "command line: --measured (measured modes) or --frf (measured FRFs) is required"
        )));
    };
    let scenario = scenario::load(&args.scenario).map_err(Failure::input)?;
    if !(args.window.is_finite() && args.window > 0.0 && args.window <= 100.0) {
        return Err(Failure::input(anyhow::anyhow!(
            "--window = {}: not allowed: a percentage greater than 0 and at most 100",
            args.window
        )));
    }
    let measurements = measured.load(&scenario)?;
    let sink = args
        .record
        .sink_or(|| crate::record::default_path_named(&format!("{}-correlate", scenario.name)))?;
    if !(args.min_mac.is_finite() && (0.0..=1.0).contains(&args.min_mac)) {
        return Err(Failure::input(anyhow::anyhow!(
            "--min-mac = {}: not allowed: a MAC from 0 to 1",
            args.min_mac
        )));
    }
    let settings = PairingSettings {
        window: args.window / 100.0,
        min_mac: args.min_mac,
        ..PairingSettings::default()
    };
    let poses = correlate(&scenario.params, &measurements, &settings)
        .map_err(|(p, e)| pose_failure(p, e))?;
    let r = report(
        &scenario,
        &measured.measured.display().to_string(),
        &measurements,
        &poses,
        &settings,
    );
    let text = tables(&r);
    if args.json {
        super::emit_json(&r)?;
    } else {
        out!("{text}");
    }
    record_with(sink, &scenario.name, |rec| {
        crate::record::record_correlation(rec, &r)
    })?;
    Ok(ExitCode::SUCCESS)
}
