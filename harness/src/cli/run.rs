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
    twin::TwinError,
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
        | ValidationError::Model(covalid_model::ModelError::Unreachable { .. })
        | ValidationError::Twin(TwinError::Unreachable { .. }) => Failure::input(e),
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
    pub shapes: &'a crate::compare::ShapeCorrelation,
    pub pass: bool,
}

#[derive(Debug, Serialize)]
pub struct TwinReport {
    pub segments_per_limb: usize,
    /// Segments per limb of the linear twin's three refinements (N, 2N, 4N).
    pub refinements: [usize; 3],
    pub dt_s: f64,
    pub substeps: usize,
    pub solver_sweeps: usize,
    pub sample_rate_hz: f64,
    pub duration_s: f64,
    pub impulse_tests: usize,
    pub impulse_linear_n_s: [f64; 3],
    pub impulse_angular_n_m_s: [f64; 3],
    pub stiffest_spring: String,
    pub stiffest_omega_h: f64,
    /// The twin's inverse position: twist about the platform normal (rad) and the largest
    /// R-plane residual (m) at its solution.
    pub twist_rad: f64,
    pub kinematic_residual_m: f64,
}

#[derive(Debug, Serialize)]
pub struct TolerancesReport {
    pub modes: usize,
    pub eigen_vs_fe_pct: f64,
    pub fft_vs_eigen_pct: f64,
    pub esprit_vs_eigen_pct: f64,
    pub mac_min: f64,
    pub pairing_window: f64,
    pub cluster_gap: f64,
}

impl<'a> RunReport<'a> {
    pub fn new(scenario: &'a Scenario, v: &'a PoseValidation) -> Self {
        let sim = &v.config.sim;
        let t = &scenario.tolerances;
        let g = &v.twin.twin.geometry;
        let imp = &v.twin.time.impulse;
        Self {
            scenario: &scenario.name,
            pose: v.pose,
            twin: TwinReport {
                segments_per_limb: v.config.segments_per_limb,
                refinements: v.twin.convergence.segments,
                dt_s: sim.dt_s,
                substeps: sim.substeps,
                solver_sweeps: sim.solver_sweeps,
                sample_rate_hz: sim.sample_rate_hz(),
                duration_s: sim.duration_s,
                impulse_tests: 1,
                impulse_linear_n_s: imp.linear_n_s.into(),
                impulse_angular_n_m_s: imp.angular_n_m_s.into(),
                stiffest_spring: v.config.stiffest_spring.0.clone(),
                stiffest_omega_h: v.config.stiffest_spring.1 * sim.dt_s / sim.substeps as f64,
                twist_rad: g.twist_rad,
                kinematic_residual_m: g.residual_m,
            },
            tolerances: TolerancesReport {
                modes: t.modes,
                eigen_vs_fe_pct: t.eigen_vs_fe_pct,
                fft_vs_eigen_pct: t.fft_vs_eigen_pct,
                esprit_vs_eigen_pct: t.esprit_vs_eigen_pct,
                mac_min: t.mac_min,
                pairing_window: crate::compare::PAIRING_WINDOW,
                cluster_gap: crate::compare::CLUSTER_GAP,
            },
            modes: &v.verdict.modes,
            shapes: &v.verdict.shapes,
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

fn opt_signed(x: Option<f64>, width: usize, prec: usize) -> String {
    x.map_or_else(
        || format!("{:>width$}", "-"),
        |v| format!("{v:>+width$.prec$}"),
    )
}

/// The verdict table for people.
pub fn print_table(scenario: &Scenario, v: &PoseValidation) {
    let sim = &v.config.sim;
    let c = &v.twin.convergence;
    out!(
        "{}: psi {} deg, theta {} deg, z {} mm",
        scenario.name,
        v.pose.psi_deg,
        v.pose.theta_deg,
        v.pose.z_mm
    );
    out!(
        "twin: {} segments per limb (linear twin also at {} and {}, extrapolated), dt {:.3e} s x {} substeps x {} sweeps, {:.0} Hz sampling, {:.3} s after one impulse",
        v.config.segments_per_limb,
        c.segments[1],
        c.segments[2],
        sim.dt_s,
        sim.substeps,
        sim.solver_sweeps,
        sim.sample_rate_hz(),
        sim.duration_s,
    );
    out!();
    out!(
        "{:>4} {:>10} {:>4} {:>10} {:>10} {:>9} {:>8} {:>8} {:>10} {:>8} {:>10} {:>8} {:>7}  verdict",
        "mode",
        "FE Hz",
        "twin",
        "N Hz",
        "inf Hz",
        "+/- Hz",
        "inf-FE%",
        "N-FE%",
        "FFT Hz",
        "FFT-N%",
        "ESPRIT Hz",
        "ESP-N%",
        "MAC"
    );
    for m in &v.verdict.modes {
        out!(
            "{:>4} {:>10.3} {:>4} {} {} {} {} {} {} {} {} {} {:>7.4}  {}",
            m.mode,
            m.fe_hz,
            m.twin_mode.map_or("-".to_string(), |t| t.to_string()),
            opt(m.twin_eigen_hz, 10, 3),
            opt(m.twin_extrapolated_hz, 10, 4),
            opt(m.twin_extrapolation_error_hz, 9, 5),
            opt_signed(m.eigen_gap_pct, 8, 4),
            opt_signed(m.discretisation_gap_pct, 8, 3),
            opt(m.twin_fft_hz, 10, 3),
            opt_signed(m.fft_gap_pct, 8, 4),
            opt(m.twin_esprit_hz, 10, 3),
            opt_signed(m.esprit_gap_pct, 8, 4),
            m.mac,
            if m.pass {
                "pass".to_string()
            } else {
                format!("FAIL: {}", m.failures.join("; "))
            }
        );
    }
    let t = &scenario.tolerances;
    let sh = &v.verdict.shapes;
    out!();
    out!(
        "shapes: largest off-diagonal MAC {:.4}; cross-orthogonality: smallest diagonal {:.4}, largest off-diagonal {:.4}",
        sh.largest_off_diagonal_mac,
        sh.cross_orthogonality_min_diagonal,
        sh.cross_orthogonality_max_off_diagonal
    );
    out!(
        "tolerances: |inf - FE| <= {} %, |FFT - N| <= {} %, |ESPRIT - N| <= {} %, MAC >= {}",
        t.eigen_vs_fe_pct,
        t.fft_vs_eigen_pct,
        t.esprit_vs_eigen_pct,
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
