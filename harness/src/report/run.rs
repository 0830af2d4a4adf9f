//! `covalid run --json`: one pose's validation.

use schemars::JsonSchema;
use serde::Serialize;

use super::{
    check::Row,
    verdict::{ImpulseIdentificationReport, ModeComparison, ShapeCorrelation},
};
use crate::{
    scenario::{PoseSpec, Scenario},
    verification::pose::PoseValidation,
};

/// `covalid run --json`.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct RunReport {
    /// The JSON layout's version ([`super::SCHEMA_VERSION`]).
    pub schema_version: u32,
    pub scenario: String,
    /// The machine: its topology and its limbs' joint sequences.
    pub machine: super::MachineReport,
    pub pose: PoseSpec,
    pub twin: TwinReport,
    pub tolerances: TolerancesReport,
    /// Per compared FE mode, the comparison and its checks.
    pub modes: Vec<ModeComparison>,
    pub shapes: ShapeCorrelation,
    /// The verification table's rows at this pose: the checks above and the scenario's
    /// analytical, external and non-regression references there.
    pub rows: Vec<Row>,
    /// The verdict: every mode passes.
    pub pass: bool,
}

/// The twin as it ran.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct TwinReport {
    pub segments_per_limb: usize,
    /// Segments per limb of the linear twin's three refinements (N, 2N, 4N).
    pub refinements: [usize; 3],
    /// The twin's inverse position: twist about the platform normal (rad) and the largest
    /// R-plane residual (m) at its solution.
    pub twist_rad: f64,
    pub kinematic_residual_m: f64,
    /// The impulse test (absent with `[validation] time_domain = false`).
    pub time_domain: Option<TimeDomainReport>,
}

/// The rapier twin's impulse test as it ran.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct TimeDomainReport {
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
    /// The test's stiffness-proportional damping beta (c = beta k), s; 0: undamped.
    pub stiffness_damping_s: f64,
    /// The test identified by pLSCF (`verification::identified`): band, lines, window,
    /// outputs, orders and every identified mode.
    pub plscf: Option<ImpulseIdentificationReport>,
}

/// The tolerances the verdict used.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct TolerancesReport {
    pub modes: usize,
    pub eigen_vs_fe_pct: f64,
    pub fft_vs_eigen_pct: f64,
    pub esprit_vs_eigen_pct: f64,
    pub plscf_vs_eigen_pct: f64,
    pub plscf_damping_abs: f64,
    pub mac_min: f64,
    pub pairing_window: f64,
    pub cluster_gap: f64,
}

impl RunReport {
    /// The report of one validation, with its verification rows.
    pub fn new(scenario: &Scenario, v: &PoseValidation, rows: Vec<Row>) -> Self {
        let t = &scenario.tolerances;
        let g = &v.twin.twin.geometry;
        let time_domain = v
            .config
            .as_ref()
            .zip(v.twin.time.as_ref())
            .map(|(c, time)| {
                let sim = &c.sim;
                TimeDomainReport {
                    dt_s: sim.dt_s,
                    substeps: sim.substeps,
                    solver_sweeps: sim.solver_sweeps,
                    sample_rate_hz: sim.sample_rate_hz(),
                    duration_s: sim.duration_s,
                    impulse_tests: 1,
                    impulse_linear_n_s: time.impulse.linear_n_s.into(),
                    impulse_angular_n_m_s: time.impulse.angular_n_m_s.into(),
                    stiffest_spring: c.stiffest_spring.0.clone(),
                    stiffest_omega_h: c.stiffest_spring.1 * sim.dt_s / sim.substeps as f64,
                    stiffness_damping_s: sim.stiffness_damping_s,
                    plscf: v.verdict.impulse_identification.clone(),
                }
            });
        Self {
            schema_version: super::SCHEMA_VERSION,
            scenario: scenario.name.clone(),
            machine: super::MachineReport::of(scenario),
            pose: v.pose,
            twin: TwinReport {
                segments_per_limb: scenario.twin.segments_per_limb,
                refinements: v.twin.convergence.segments,
                twist_rad: g.twist_rad,
                kinematic_residual_m: g.residual_m,
                time_domain,
            },
            tolerances: TolerancesReport {
                modes: t.modes,
                eigen_vs_fe_pct: t.eigen_vs_fe_pct,
                fft_vs_eigen_pct: t.fft_vs_eigen_pct,
                esprit_vs_eigen_pct: t.esprit_vs_eigen_pct,
                plscf_vs_eigen_pct: t.plscf_vs_eigen_pct,
                plscf_damping_abs: t.plscf_damping_abs,
                mac_min: t.mac_min,
                pairing_window: crate::verification::compare::PAIRING_WINDOW,
                cluster_gap: crate::verification::compare::CLUSTER_GAP,
            },
            modes: v.verdict.modes.clone(),
            shapes: v.verdict.shapes.clone(),
            rows,
            pass: v.verdict.pass,
        }
    }
}
