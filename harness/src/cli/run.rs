//! `covalid run`: the FE model and the rapier twin at one pose, paired mode by mode, with a
//! verdict. Exit 0 when every paired mode passes, 1 when one fails.

use super::out;
use std::process::ExitCode;

use anyhow::Context;
use serde::Serialize;

use super::{
    Failure, parse_pose,
    record_args::{RecordArgs, record_with},
};
use crate::{
    compare::ModeComparison,
    scenario::{self, PoseSpec, Scenario},
    validation::{PoseValidation, ValidationError, validate_pose},
};

#[derive(Debug, Clone, clap::Args)]
pub struct RunArgs {
    /// Scenario: a built-in name, a TOML file, or a name under ./scenarios/.
    #[arg(default_value = "a3-prototype")]
    pub scenario: String,
    /// Pose as PSI_DEG,THETA_DEG,Z_MM [default: 0,0,H_max of the scenario].
    #[arg(long, value_name = "PSI_DEG,THETA_DEG,Z_MM", value_parser = parse_pose, allow_hyphen_values = true)]
    pub pose: Option<PoseSpec>,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub record: RecordArgs,
}

impl Default for RunArgs {
    fn default() -> Self {
        Self {
            scenario: "a3-prototype".into(),
            pose: None,
            json: false,
            record: RecordArgs::default(),
        }
    }
}

/// Map a validation error to the exit-code class: a refused time step or an unreachable pose
/// is the user's input; anything else is internal.
pub fn failure(e: ValidationError) -> Failure {
    match e {
        ValidationError::Step(_)
        | ValidationError::Model(covalid_model::ModelError::Unreachable { .. }) => {
            Failure::input(e)
        }
        other => Failure::internal(other),
    }
}

/// `covalid run --json`.
#[derive(Debug, Serialize)]
pub struct RunReport<'a> {
    pub scenario: &'a str,
    pub pose: PoseSpec,
    pub twin: TwinReport,
    pub tolerances: TolerancesReport,
    pub modes: &'a [ModeComparison],
    pub pass: bool,
}

#[derive(Debug, Serialize)]
pub struct TwinReport {
    pub segments_per_limb: usize,
    pub dt_s: f64,
    pub substeps: usize,
    pub solver_sweeps: usize,
    pub sample_rate_hz: f64,
    pub duration_s: f64,
    pub impulse_tests: usize,
    pub stiffest_spring: String,
    pub stiffest_omega_h: f64,
}

#[derive(Debug, Serialize)]
pub struct TolerancesReport {
    pub modes: usize,
    pub eigen_vs_fe_pct: f64,
    pub fft_vs_eigen_pct: f64,
    pub mac_min: f64,
}

impl<'a> RunReport<'a> {
    pub fn new(scenario: &'a Scenario, v: &'a PoseValidation) -> Self {
        let sim = &v.config.sim;
        let t = &scenario.tolerances;
        Self {
            scenario: &scenario.name,
            pose: v.pose,
            twin: TwinReport {
                segments_per_limb: v.config.segments_per_limb,
                dt_s: sim.dt_s,
                substeps: sim.substeps,
                solver_sweeps: sim.solver_sweeps,
                sample_rate_hz: sim.sample_rate_hz(),
                duration_s: sim.duration_s,
                impulse_tests: v.twin.runs.len(),
                stiffest_spring: v.config.stiffest_spring.0.clone(),
                stiffest_omega_h: v.config.stiffest_spring.1 * sim.dt_s / sim.substeps as f64,
            },
            tolerances: TolerancesReport {
                modes: t.modes,
                eigen_vs_fe_pct: t.eigen_vs_fe_pct,
                fft_vs_eigen_pct: t.fft_vs_eigen_pct,
                mac_min: t.mac_min,
            },
            modes: &v.verdict.modes,
            pass: v.verdict.pass,
        }
    }
}

fn opt(x: Option<f64>, width: usize, prec: usize) -> String {
    x.map_or_else(
        || format!("{:>width$}", "-"),
        |v| format!("{v:>width$.prec$}"),
    )
}

/// The verdict table for people.
pub fn print_table(scenario: &Scenario, v: &PoseValidation) {
    let sim = &v.config.sim;
    out!(
        "{}: psi {} deg, theta {} deg, z {} mm",
        scenario.name,
        v.pose.psi_deg,
        v.pose.theta_deg,
        v.pose.z_mm
    );
    out!(
        "twin: {} segments per limb, dt {:.3e} s x {} substeps x {} sweeps, {:.0} Hz sampling, {:.3} s after each of {} impulses",
        v.config.segments_per_limb,
        sim.dt_s,
        sim.substeps,
        sim.solver_sweeps,
        sim.sample_rate_hz(),
        sim.duration_s,
        v.twin.runs.len()
    );
    out!();
    out!(
        "{:>4} {:>10} {:>10} {:>10} {:>10} {:>8} {:>8} {:>8} {:>6}  verdict",
        "mode",
        "FE Hz",
        "eigen Hz",
        "FFT Hz",
        "ESPRIT Hz",
        "eig-FE%",
        "FFT-eig%",
        "ESP-eig%",
        "MAC"
    );
    for m in &v.verdict.modes {
        out!(
            "{:>4} {:>10.3} {:>10.3} {} {} {:>+8.3} {} {} {:>6.3}  {}",
            m.mode,
            m.fe_hz,
            m.twin_eigen_hz,
            opt(m.twin_fft_hz, 10, 3),
            opt(m.twin_esprit_hz, 10, 3),
            m.eigen_gap_pct,
            opt(m.fft_gap_pct, 8, 3),
            opt(m.esprit_gap_pct, 8, 3),
            m.mac,
            if m.pass {
                "pass".to_string()
            } else {
                format!("FAIL: {}", m.failures.join("; "))
            }
        );
    }
    let t = &scenario.tolerances;
    out!();
    out!(
        "tolerances: |eigen - FE| <= {} %, |FFT - eigen| <= {} %, MAC >= {}",
        t.eigen_vs_fe_pct,
        t.fft_vs_eigen_pct,
        t.mac_min
    );
    out!(
        "verdict: {}",
        if v.verdict.pass {
            "agreement"
        } else {
            "DISAGREEMENT"
        }
    );
}

pub fn run(args: &RunArgs) -> Result<ExitCode, Failure> {
    let scenario = scenario::load(&args.scenario).map_err(Failure::input)?;
    let pose = match args.pose {
        Some(p) => scenario::validate_cli_pose(&scenario, p).map_err(Failure::input)?,
        None => scenario.home_pose(),
    };
    let sink = args.record.sink(&scenario.name, &pose)?;
    let v = validate_pose(&scenario, &pose).map_err(failure)?;
    record_with(sink, &scenario.name, |rec| {
        crate::record::record_validation(rec, &scenario, &v)
    })?;
    if args.json {
        let text = serde_json::to_string_pretty(&RunReport::new(&scenario, &v))
            .context("serialising the report")
            .map_err(Failure::internal)?;
        out!("{text}");
    } else {
        print_table(&scenario, &v);
    }
    Ok(if v.verdict.pass {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(super::EXIT_DISAGREEMENT)
    })
}
