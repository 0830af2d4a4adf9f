//! One validation: the FE model and the twin at one pose of a scenario, and the verdict.
//! Twin settings the scenario leaves open are derived from the twin's own modes here.

use covalid_model::{Analysis, ModalParams, ModelError, analyze};

use crate::{
    scenario::{PoseSpec, Scenario},
    twin::{
        self, StepTooLarge, TwinConfig, TwinError, TwinResult, convergence::Convergence, lumped,
        sim::SimParams,
    },
    verification::compare::{self, Verdict},
};

/// Why a validation could not run.
#[derive(Debug, Clone, thiserror::Error)]
pub enum ValidationError {
    /// The FE model refused (unreachable pose, not positive definite, ...).
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The twin refused.
    #[error("the twin: {0}")]
    Twin(#[from] TwinError),
    /// The twin's settings ask for more work or memory than one pose may take.
    #[error("{0}")]
    Budget(String),
    /// The scenario's time step is too large for its stiffest spring.
    #[error(
        "twin.dt_s is too large for the twin's stiffest spring, {}: its local frequency \
         {:.3e} rad/s needs omega h <= {} (h = dt / substeps); a step that would do is \
         dt_s = {:.3e} or less",
        .0.spring, .0.omega_rad_s, .0.bound, .0.dt_max_s
    )]
    Step(StepTooLarge),
}

impl From<crate::verification::response::ResponseError> for ValidationError {
    fn from(e: crate::verification::response::ResponseError) -> Self {
        match e {
            crate::verification::response::ResponseError::Model(e) => Self::Model(e),
            crate::verification::response::ResponseError::Twin(e) => Self::Twin(e),
        }
    }
}

/// Everything one pose's validation produced.
#[derive(Debug, Clone)]
pub struct PoseValidation {
    /// The pose.
    pub pose: PoseSpec,
    /// The FE model's solution.
    pub fe: Analysis,
    /// The twin's settings as used (`None`: no impulse test, `[validation] time_domain =
    /// false`).
    pub config: Option<TwinConfig>,
    /// The twin's results.
    pub twin: TwinResult,
    /// The comparison.
    pub verdict: Verdict,
    /// The response at the tool point against the twin's (a damped machine only).
    pub response: Option<crate::verification::response::ResponseVerdict>,
}

/// Largest rapier work one impulse test may ask for, counted as steps x substeps x (bodies +
/// springs). The prototype's default run is 2013 x 32 x 70 = 4.5e6 (about 1.3 s here); 5e8,
/// about a hundred times that, is two to three minutes.
pub const MAX_TWIN_WORK: f64 = 5e8;

/// Largest samples x bodies one impulse test may record: each sample keeps 12 numbers a body
/// (its velocities, displacement and rotation), so 2e6 is about 200 MB. The prototype's run
/// records 671 x 34 = 2.3e4.
pub const MAX_TWIN_SAMPLES: f64 = 2e6;

/// Largest sample interval as a fraction of the period of the highest mode compared: 10
/// samples a period keeps the spectrum's band of interest far below Nyquist.
const SAMPLES_PER_PERIOD: f64 = 10.0;

/// Resolve the twin's settings: the scenario's where given, else derived from the twin.
///
/// - dt: 90 % of the largest step the stiffest spring allows ([`twin::max_omega_h`]).
/// - sample rate: at least [`SAMPLES_PER_PERIOD`] samples per period of the highest twin mode
///   compared, as a whole number of steps per sample.
/// - duration: 20 periods of the twin's first mode, within 0.25 to 2 s, so that the FFT's
///   resolution 1 / T is a small fraction of the first frequency.
/// - damping: stiffness-proportional, beta = 2 zeta / omega_1 (zeta at the first mode).
pub fn resolve_config(
    scenario: &Scenario,
    twin_hz: &[f64],
    twin: &lumped::LumpedTwin,
) -> Result<TwinConfig, ValidationError> {
    let spec = &scenario.twin;
    let stiffest = twin::stiffest_spring(twin);
    let omega = stiffest.1;
    let substeps = spec.substeps;
    let bound = twin::max_omega_h(twin);
    let dt_s = spec.dt_s.unwrap_or(0.9 * bound / omega * substeps as f64);
    let compared = scenario.tolerances.modes.min(twin_hz.len()).max(1);
    let f_top = twin_hz[compared - 1];
    let sample_every = match spec.sample_rate_hz {
        Some(fs) => ((1.0 / (fs * dt_s)).round() as usize).max(1),
        None => ((1.0 / (SAMPLES_PER_PERIOD * f_top * dt_s)).floor() as usize).max(1),
    };
    let duration_s = spec
        .duration_s
        .unwrap_or((20.0 / twin_hz[0]).clamp(0.25, 2.0));
    let omega_1 = 2.0 * std::f64::consts::PI * twin_hz[0];
    let sim = SimParams {
        dt_s,
        substeps,
        duration_s,
        sample_every,
        solver_sweeps: spec.solver_sweeps.unwrap_or(FIRST_SWEEPS),
        stiffness_damping_s: 2.0 * spec.damping_ratio / omega_1,
        dampers: false,
    };
    twin::check_step(&stiffest, &sim, bound).map_err(ValidationError::Step)?;
    let given = |field: &str, v: Option<f64>| {
        format!(
            "{field} = {}",
            v.map_or_else(|| "(derived)".to_string(), crate::scenario::num)
        )
    };
    let steps = (duration_s / dt_s).ceil();
    let work = steps * substeps as f64 * (twin.bodies.len() + twin.springs.len()) as f64;
    if work.is_nan() || work > MAX_TWIN_WORK {
        return Err(ValidationError::Budget(format!(
            "{}, {} (dt {dt_s:.3e} s) and twin.substeps = {substeps} ask for {steps:.3e} steps x \
             {substeps} substeps x {} bodies and springs = {work:.3e} units of rapier work; \
             allowed at most {MAX_TWIN_WORK:e} (two to three minutes here): shorten the \
             duration or lengthen the step",
            given("twin.duration_s", spec.duration_s),
            given("twin.dt_s", spec.dt_s),
            twin.bodies.len() + twin.springs.len()
        )));
    }
    let samples = sim.samples() as f64 * twin.bodies.len() as f64;
    if samples.is_nan() || samples > MAX_TWIN_SAMPLES {
        return Err(ValidationError::Budget(format!(
            "{} with {} (sample rate {:.3e} Hz) records {:.3e} samples x {} bodies = \
             {samples:.3e}; allowed at most {MAX_TWIN_SAMPLES:e} (about 200 MB): lower the \
             sample rate or shorten the duration",
            given("twin.duration_s", spec.duration_s),
            given("twin.sample_rate_hz", spec.sample_rate_hz),
            sim.sample_rate_hz(),
            sim.samples() as f64,
            twin.bodies.len()
        )));
    }
    Ok(TwinConfig {
        segments_per_limb: spec.segments_per_limb,
        sim,
        impulse_speed_m_per_s: spec.impulse_speed_m_per_s,
        stiffest_spring: stiffest,
    })
}

/// The twin's pose input from the scenario's: the plain pose, SI units (the twin derives
/// the rest itself).
pub fn twin_pose(pose: &PoseSpec) -> covalid_model::machine::Pose {
    pose.to_pose()
}

/// The twin's lumped model (N segments) and its modes at N, 2N, 4N at `pose`, solving the
/// compared modes and a margin.
pub fn twin_modes(
    scenario: &Scenario,
    pose: &PoseSpec,
) -> Result<(lumped::LumpedTwin, Convergence), ValidationError> {
    let machine = &scenario.params.machine;
    let theory = scenario.params.mesh.beam_theory;
    let geometry = twin::geometry::solve(machine, &twin_pose(pose))?;
    let n = scenario.twin.segments_per_limb;
    let convergence = Convergence::solve(
        machine,
        theory,
        &geometry,
        n,
        twin::modes_to_solve(scenario.tolerances.modes),
    )?;
    Ok((
        lumped::build(machine, theory, &geometry, n, 1)?,
        convergence,
    ))
}

/// The FE model against the twin's modes alone (no impulse test): shapes and extrapolated
/// frequencies. A fraction of a second a pose; what the agreement gate and the mutation runs
/// use to judge the FE model.
#[derive(Debug, Clone)]
pub struct EigenValidation {
    /// The FE model's solution.
    pub fe: Analysis,
    /// The twin at N segments.
    pub twin: lumped::LumpedTwin,
    /// Its modes at N, 2N, 4N.
    pub convergence: Convergence,
    /// The comparison (FFT and ESPRIT columns empty).
    pub verdict: Verdict,
}

/// The FE model's modes at `pose` (the compared ones).
pub fn fe_modes(scenario: &Scenario, pose: &PoseSpec) -> Result<Analysis, ValidationError> {
    Ok(analyze(
        &scenario.params,
        &pose.to_pose(),
        &ModalParams {
            modes: scenario.tolerances.modes,
        },
    )?)
}

/// Compare the FE model with the twin's modes at `pose`, without the impulse test.
pub fn validate_eigen(
    scenario: &Scenario,
    pose: &PoseSpec,
) -> Result<EigenValidation, ValidationError> {
    let fe = fe_modes(scenario, pose)?;
    let (twin, convergence) = twin_modes(scenario, pose)?;
    let verdict = compare::compare_with(
        &scenario.params,
        &fe,
        &twin,
        &convergence,
        None,
        &scenario.tolerances,
    );
    Ok(EigenValidation {
        fe,
        twin,
        convergence,
        verdict,
    })
}

/// The Gauss-Seidel sweeps per substep an impulse test starts with when the scenario leaves
/// them open: the prototype's, which its whole suite of 3-RPS variants passes with (time-domain
/// gaps up to 0.038 %).
pub const FIRST_SWEEPS: usize = 2;

/// The most sweeps the derivation goes to: 16, eight times the first (the gaps fall about ten
/// times a doubling; none of the suite needs more than 4).
pub const MAX_DERIVED_SWEEPS: usize = 16;

/// The share of the time-domain tolerances (`[validation] fft_vs_eigen_pct`,
/// `esprit_vs_eigen_pct`) the derived sweeps must bring every gap under: two thirds, a third of
/// the tolerance kept as margin for what more sweeps do not remove (the substep's own error).
pub const SWEEP_TARGET: f64 = 2.0 / 3.0;

/// Run the FE model and the twin at `pose` and compare them.
///
/// The Gauss-Seidel sweeps of rapier's velocity solver, when the scenario leaves them open,
/// are derived here rather than tuned by hand: the impulse test runs with [`FIRST_SWEEPS`],
/// and as long as a compared mode's FFT or ESPRIT frequency lies further from the linear
/// twin's than [`SWEEP_TARGET`] of its tolerance, again with twice the sweeps (up to
/// [`MAX_DERIVED_SWEEPS`]). Why by measurement: the sweeps a machine needs follow from how its
/// heavy bodies sit among stiff springs (the 25 kg motors at the limbs' ends need 4, the 3-PRS's
/// 93 kg carriages between its rails and stiff R joints too), and no simple ratio of masses or
/// stiffnesses predicted it: measured at (0, 40, 775) the largest FFT gap at 1, 2, 4, 8 sweeps
/// was 0.111, 0.020, 0.0022, 0.0006 % for the prototype, 0.620, 0.088, 0.014, 0.0014 % with
/// the motors, 1.09, 0.301, 0.015, 0.001 % for the 3-PRS, 0.327, 0.033, 0.0044, 0.0019 % with
/// the joints x 4; the spectral radius of a Gauss-Seidel sweep on the twin's constraint system
/// (0.41, 0.51, 0.39 for the prototype, the motors and x 4) did not order them. The gaps fall
/// about ten times a doubling, and rapier converges to the linear twin: a gap that does not
/// fall is the rapier world's error, not the solver's, and stays for the verdict to judge.
pub fn validate_pose(
    scenario: &Scenario,
    pose: &PoseSpec,
) -> Result<PoseValidation, ValidationError> {
    let params = &scenario.params;
    let fe = fe_modes(scenario, pose)?;
    let (lumped, convergence) = twin_modes(scenario, pose)?;
    let response = if crate::verification::response::is_damped(scenario) {
        Some(crate::verification::response::compare_response(
            scenario, params, &fe, pose,
        )?)
    } else {
        None
    };
    if !scenario.time_domain {
        let twin = TwinResult {
            twin: lumped,
            convergence,
            time: None,
        };
        let verdict = compare::compare(params, &fe, &twin, &scenario.tolerances, 0.0);
        return Ok(PoseValidation {
            pose: *pose,
            fe,
            config: None,
            twin,
            verdict,
            response,
        });
    }
    let mut config = resolve_config(scenario, &convergence.levels[0].frequencies_hz, &lumped)?;
    let tol = &scenario.tolerances;
    loop {
        let twin = twin::run(lumped.clone(), convergence.clone(), &config);
        let verdict = compare::compare(params, &fe, &twin, tol, config.sim.stiffness_damping_s);
        let converged = verdict.modes.iter().all(|m| {
            m.fft_gap_pct
                .is_none_or(|g| g.abs() <= SWEEP_TARGET * tol.fft_vs_eigen_pct)
                && m.esprit_gap_pct
                    .is_none_or(|g| g.abs() <= SWEEP_TARGET * tol.esprit_vs_eigen_pct)
        });
        let sweeps = config.sim.solver_sweeps;
        if scenario.twin.solver_sweeps.is_some() || converged || 2 * sweeps > MAX_DERIVED_SWEEPS {
            return Ok(PoseValidation {
                pose: *pose,
                fe,
                config: Some(config),
                twin,
                verdict,
                response,
            });
        }
        config.sim.solver_sweeps = 2 * sweeps;
    }
}
