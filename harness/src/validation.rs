//! One validation: the FE model and the twin at one pose of a scenario, and the verdict.
//! Twin settings the scenario leaves open are derived from the model here.

use covalid_model::{Analysis, ModalParams, ModelError, analyze};

use crate::{
    compare::{self, Verdict},
    scenario::{PoseSpec, Scenario},
    twin::{self, StepTooLarge, TwinConfig, TwinResult, lumped, sim::SimParams},
};

/// Why a validation could not run.
#[derive(Debug, Clone, thiserror::Error)]
pub enum ValidationError {
    /// The model refused (unreachable pose, not positive definite, ...).
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The scenario's time step is too large for its stiffest spring.
    #[error(
        "twin.dt_s is too large for the twin's stiffest spring, {}: its local frequency \
         {:.3e} rad/s needs omega h <= {} (h = dt / substeps); a step that would do is \
         dt_s = {:.3e} or less",
        .0.spring, .0.omega_rad_s, twin::MAX_OMEGA_H, .0.dt_max_s
    )]
    Step(StepTooLarge),
}

/// Everything one pose's validation produced.
#[derive(Debug, Clone)]
pub struct PoseValidation {
    /// The pose.
    pub pose: PoseSpec,
    /// The FE model's solution.
    pub fe: Analysis,
    /// The twin's settings as used.
    pub config: TwinConfig,
    /// The twin's results.
    pub twin: TwinResult,
    /// The comparison.
    pub verdict: Verdict,
}

/// Largest sample interval as a fraction of the period of the highest mode compared: 10
/// samples a period keeps the spectrum's band of interest far below Nyquist.
const SAMPLES_PER_PERIOD: f64 = 10.0;

/// Resolve the twin's settings: the scenario's where given, else derived from the model.
///
/// - dt: 90 % of the largest step the stiffest spring allows ([`twin::MAX_OMEGA_H`]).
/// - sample rate: at least [`SAMPLES_PER_PERIOD`] samples per period of the highest FE mode
///   compared, as a whole number of steps per sample.
/// - duration: 20 periods of the first FE mode, within 0.25 to 2 s, so that the FFT's
///   resolution 1 / T is a small fraction of the first frequency.
/// - damping: stiffness-proportional, beta = 2 zeta / omega_1 (zeta at the first FE mode).
pub fn resolve_config(
    scenario: &Scenario,
    fe: &Analysis,
    twin: &lumped::LumpedTwin,
) -> Result<TwinConfig, ValidationError> {
    let spec = &scenario.twin;
    let stiffest = twin::stiffest_spring(twin);
    let omega = stiffest.1;
    let substeps = spec.substeps;
    let dt_s = spec
        .dt_s
        .unwrap_or(0.9 * twin::MAX_OMEGA_H / omega * substeps as f64);
    let f = &fe.modes.frequencies_hz;
    let f_top = f[f.len() - 1];
    let sample_every = match spec.sample_rate_hz {
        Some(fs) => ((1.0 / (fs * dt_s)).round() as usize).max(1),
        None => ((1.0 / (SAMPLES_PER_PERIOD * f_top * dt_s)).floor() as usize).max(1),
    };
    let duration_s = spec.duration_s.unwrap_or((20.0 / f[0]).clamp(0.25, 2.0));
    let omega_1 = 2.0 * std::f64::consts::PI * f[0];
    let sim = SimParams {
        dt_s,
        substeps,
        duration_s,
        sample_every,
        solver_sweeps: spec.solver_sweeps,
        stiffness_damping_s: 2.0 * spec.damping_ratio / omega_1,
    };
    twin::check_step(&stiffest, &sim).map_err(ValidationError::Step)?;
    Ok(TwinConfig {
        segments_per_limb: spec.segments_per_limb,
        sim,
        impulse_speed_m_per_s: spec.impulse_speed_m_per_s,
        stiffest_spring: stiffest,
    })
}

/// Run the FE model and the twin at `pose` and compare them.
pub fn validate_pose(
    scenario: &Scenario,
    pose: &PoseSpec,
) -> Result<PoseValidation, ValidationError> {
    let params = &scenario.params;
    let model_pose = pose.to_pose();
    let fe = analyze(
        params,
        &model_pose,
        &ModalParams {
            modes: scenario.tolerances.modes,
        },
    )?;
    let lumped = lumped::build(params, &model_pose, scenario.twin.segments_per_limb)?;
    let config = resolve_config(scenario, &fe, &lumped)?;
    let shapes: Vec<_> = (0..fe.modes.len())
        .map(|j| compare::fe_platform_shape(&fe, j))
        .collect();
    let twin = twin::run(lumped, &config, &shapes, params.geometry.rp_m)?;
    let verdict = compare::compare(&fe, &twin, &scenario.tolerances);
    Ok(PoseValidation {
        pose: *pose,
        fe,
        config,
        twin,
        verdict,
    })
}
