//! Model updating from measured modes over several poses: Bayesian, with a log-normal prior on
//! each uncertain parameter, Levenberg-Marquardt on the log parameters with the analytic Eq. 15
//! Jacobian, the Laplace posterior, what the data do not determine, and a misfit test that
//! says when the data contradict the model.
//!
//! **The prior.** With theta_i = ln(p_i / p_i0) (p_i0 the scenario's value, the prior median),
//! theta_i ~ N(0, s_i^2): p_i is log-normal. Its spread is given as the log-normal's relative
//! standard deviation r_i (its coefficient of variation, std / mean: `relative_std`, 0.3 for
//! 30 %), so s_i = sqrt(ln(1 + r_i^2)) ([`log_std_of_relative`]); r = 0.3 gives s = 0.2936.
//! Posterior spreads are reported the same way, r = sqrt(exp(sigma^2) - 1)
//! ([`relative_of_log_std`]). The maximum a posteriori estimate minimises
//!
//! ```text
//! Phi(theta) = chi2(theta) + sum_i (theta_i / s_i)^2,   chi2 = sum_k ((f_k(theta) - y_k) / sigma_k)^2
//! ```
//!
//! over the comparisons k ([`Comparison`]): a measured mode (frequency y_k, standard deviation
//! sigma_k) against its FE partner, or the measured modes paired into a degenerate cluster of
//! FE modes, their mean against the cluster's mean (whose derivative, unlike each member's,
//! exists: [`covalid_model::sensitivity::cluster_mean_dfreq`]).
//!
//! **Pairs** are formed at the prior model ([`crate::calibration::correlate::pair_modes`],
//! with its least MAC); a measured mode without a partner is reported with the reason, never
//! dropped silently. While Levenberg-Marquardt runs they are fixed: each comparison's FE modes
//! are followed by their shapes (the mass-weighted MAC with the same modes at the last accepted
//! point, at least [`TRACKING_MAC`]), so a partner neither changes nor leaves when modes change
//! order, and a step that would lose one is refused like a step that raises Phi. Only at a
//! converged fit are the pairs formed again by the same rules (the hysteresis: never during a
//! descent); where they differ the fit runs again from there, until the pairs its model gives
//! are the ones fitted ([`update`]).
//!
//! **Convergence** is a stated criterion: the Newton decrement delta = sqrt(g^T H^-1 g) (g the
//! gradient of Phi / 2, H = J^T J + diag(1 / s^2)) at most [`UpdateSettings::decrement_tolerance`]
//! (1e-3). delta is the length, in posterior standard deviations, of the Gauss-Newton step still
//! to take, so it bounds both the gradient and the step: no parameter is further than 1e-3 of
//! its posterior spread from the local optimum, and Phi could fall by at most delta^2 more.
//! When no damped step lowers Phi any more and delta is larger, the search has stalled
//! ([`Convergence::Stalled`]); when the step budget runs out, [`Convergence::IterationLimit`].
//! Either is a failure the caller must report.
//!
//! **The posterior.** At the optimum the Laplace approximation gives C = H^-1 for theta; its
//! factorisation failing is an internal error ([`UpdateError::Posterior`]), never a table of
//! parameters. Identifiability: the singular values of the data rows scaled by the prior,
//! J diag(s): a direction whose singular value is below [`UNDETERMINED_BELOW`] is one the data
//! leave mostly to the prior.
//!
//! **The misfit test** ([`Misfit`]): chi2 at the optimum against the chi-square law with nu =
//! N - p_eff degrees of freedom (N comparisons, p_eff = sum sv^2 / (1 + sv^2) the parameters the
//! data effectively determine), failed above its upper `significance` quantile (1e-3). For a
//! linear model with Gaussian noise chi2 is a sum of nu-weighted squares with weights at most 1
//! (mean nu), so this quantile is a conservative bound. A failed test means the model class
//! cannot explain the data (a missing mass, a wrong joint model, a noise estimate far too
//! small): the posterior spreads are then too narrow to trust, and no parameter is reported as
//! determined ([`UpdateOutcome::reported_determined`]).

use covalid_model::{
    Analysis, ModalParams, ModelError, Params, assemble, modal,
    sensitivity::{Parameter, frequency_sensitivities},
};
use nalgebra::{DMatrix, DVector};

use crate::{
    calibration::chi_square,
    calibration::correlate::{
        ModePair, PairingSettings, Unpaired, measured_shapes, pair_modes, subspace_mac,
    },
    calibration::measured::{MeasuredMode, Measurements},
    calibration::sensors,
    correlation,
    scenario::PoseSpec,
};

/// The largest change of one log parameter in a step (see [`update`]).
pub const MAX_LOG_STEP: f64 = 0.3;

/// The least mass-weighted MAC between an FE mode (or a cluster's span) at the last accepted
/// point and its continuation at a trial point: 0.9. Within one step (at most a factor
/// e^0.3 on a parameter) a mode's full shape changes far less than that away from a veering;
/// two different modes are orthogonal in this inner product (MAC 0). A trial below it is
/// refused and the step shortened, so a comparison always follows the same physical mode.
pub const TRACKING_MAC: f64 = 0.9;

/// The log-normal's standard deviation in log space for a relative standard deviation
/// (coefficient of variation) `r`: s = sqrt(ln(1 + r^2)).
pub fn log_std_of_relative(r: f64) -> f64 {
    (r * r).ln_1p().sqrt()
}

/// The log-normal's relative standard deviation (coefficient of variation) for a standard
/// deviation `s` in log space: r = sqrt(exp(s^2) - 1), the inverse of [`log_std_of_relative`].
pub fn relative_of_log_std(s: f64) -> f64 {
    (s * s).exp_m1().sqrt()
}

/// One uncertain parameter's prior: log-normal, median `value`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Prior {
    /// The parameter.
    pub parameter: Parameter,
    /// Its prior median, SI units (the scenario's value).
    pub value: f64,
    /// The log-normal prior's relative standard deviation, std / mean (0.3: 30 %).
    pub relative_std: f64,
}

impl Prior {
    /// The prior's standard deviation in log space, s = sqrt(ln(1 + r^2)).
    pub fn log_std(&self) -> f64 {
        log_std_of_relative(self.relative_std)
    }
}

/// Iteration and test settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UpdateSettings {
    /// The pairing of measured with FE modes.
    pub pairing: PairingSettings,
    /// Most Levenberg-Marquardt steps, over all stages of the continuation together (200: the
    /// 15-parameter cases here converge in 10 to 60).
    pub max_iterations: usize,
    /// Converged when the Newton decrement is at most this (1e-3 posterior standard
    /// deviations; see the module's documentation).
    pub decrement_tolerance: f64,
    /// The misfit test's significance: the probability that a model that is right fails it
    /// (1e-3).
    pub significance: f64,
}

impl Default for UpdateSettings {
    fn default() -> Self {
        Self {
            pairing: PairingSettings::default(),
            max_iterations: 200,
            decrement_tolerance: 1e-3,
            significance: 1e-3,
        }
    }
}

/// One measured mode's residual (per measured mode, for tables and recordings; the fit's own
/// rows are the [`Comparison`]s).
#[derive(Debug, Clone, PartialEq)]
pub struct Residual {
    /// The pose.
    pub pose: PoseSpec,
    /// The measured mode's number.
    pub mode: usize,
    /// The FE mode it is compared with (1-based), if paired.
    pub fe_mode: Option<usize>,
    /// Measured and predicted (its FE mode's) frequencies, Hz.
    pub measured_hz: f64,
    pub predicted_hz: Option<f64>,
    /// Its comparison's (predicted - measured) / standard deviation: for a cluster, of the
    /// means, shared by its members.
    pub normalised: Option<f64>,
    /// The measurement's standard deviation, Hz.
    pub std_hz: f64,
    /// The MAC at the sensors with its FE mode (a cluster's span), if shapes were measured.
    pub mac: Option<f64>,
    /// The measured modes compared together with it as one degenerate cluster (their numbers,
    /// itself included; empty for a mode compared alone).
    pub cluster: Vec<usize>,
}

/// One row of the fit.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// The pose.
    pub pose: PoseSpec,
    /// The measured modes compared (their numbers; several for a degenerate cluster).
    pub measured_modes: Vec<usize>,
    /// The FE modes compared (1-based, at this point of the fit).
    pub fe_modes: Vec<usize>,
    /// The measured modes' mean frequency, Hz.
    pub measured_hz: f64,
    /// The standard deviation of that mean, sqrt(sum sigma_k^2) / k, Hz.
    pub std_hz: f64,
    /// The FE modes' mean frequency, Hz.
    pub predicted_hz: f64,
    /// (predicted - measured) / std_hz.
    pub normalised: f64,
}

/// A measured mode no FE mode explains.
#[derive(Debug, Clone, PartialEq)]
pub struct UnpairedMode {
    /// The pose.
    pub pose: PoseSpec,
    /// The measured mode.
    pub mode: usize,
    /// Its frequency, Hz.
    pub measured_hz: f64,
    /// Why.
    pub reason: Unpaired,
}

/// A direction of the parameters the data do not determine.
#[derive(Debug, Clone, PartialEq)]
pub struct Undetermined {
    /// The data's constraint along it, |J_s v| with the data rows scaled by the prior (below
    /// [`UNDETERMINED_BELOW`]: the posterior keeps more than half the prior's spread along it;
    /// 0: the data do not see it at all).
    pub singular_value: f64,
    /// The combination of the log parameters, largest components first: (index, weight).
    pub combination: Vec<(usize, f64)>,
}

/// How the search ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Convergence {
    /// The Newton decrement is within [`UpdateSettings::decrement_tolerance`].
    Converged,
    /// No damped step lowers Phi (or keeps every pair), and the decrement is not small.
    Stalled,
    /// The step budget ran out first.
    IterationLimit,
}

/// The misfit test: chi-square of the data at the optimum against its degrees of freedom.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Misfit {
    /// chi2 = sum of the squared normalised residuals of the comparisons.
    pub chi_square: f64,
    /// N, the comparisons.
    pub comparisons: usize,
    /// p_eff = sum sv^2 / (1 + sv^2) over the prior-scaled Jacobian's singular values.
    pub effective_parameters: f64,
    /// nu = N - p_eff.
    pub dof: f64,
    /// The significance of the test.
    pub significance: f64,
    /// chi-square's upper `significance` quantile at nu.
    pub threshold: f64,
    /// P(chi-square_nu > chi2).
    pub p_value: f64,
    /// chi2 at most the threshold.
    pub passed: bool,
}

impl Misfit {
    /// sqrt(chi2 / nu) (1 on average for a right model): the factor by which the standard
    /// deviations would have to grow to explain the misfit as noise.
    pub fn birge_ratio(&self) -> f64 {
        (self.chi_square / self.dof).sqrt()
    }

    fn of(chi_square: f64, comparisons: usize, singular_values: &[f64], significance: f64) -> Self {
        let effective_parameters: f64 = singular_values.iter().map(|s| s * s / (1.0 + s * s)).sum();
        // p_eff < rank <= N: nu > 0 whenever there is a comparison.
        let dof = (comparisons as f64 - effective_parameters).max(f64::MIN_POSITIVE);
        let threshold = chi_square::upper_quantile(dof, significance);
        Self {
            chi_square,
            comparisons,
            effective_parameters,
            dof,
            significance,
            threshold,
            p_value: chi_square::upper_tail(dof, chi_square),
            passed: chi_square <= threshold,
        }
    }
}

/// What an update found.
#[derive(Debug, Clone)]
pub struct UpdateOutcome {
    /// The priors.
    pub priors: Vec<Prior>,
    /// The posterior medians, SI units.
    pub posterior: Vec<f64>,
    /// The posterior standard deviations of the log parameters.
    pub posterior_log_std: Vec<f64>,
    /// When the misfit test failed: the posterior log spreads with every measurement's
    /// standard deviation scaled by the Birge ratio sqrt(chi2 / nu), (J^T J / B^2 +
    /// diag(1 / s^2))^-1: what the spreads would be if the misfit were noise the standard
    /// deviations left out (a parameter the data do not see keeps its prior's). A model-form
    /// error is not noise, so even these are no confidence intervals; they show how little
    /// the data can say.
    pub scaled_log_std: Option<Vec<f64>>,
    /// The posterior correlations of the log parameters.
    pub correlation: DMatrix<f64>,
    /// The singular values of the prior-scaled data Jacobian, descending.
    pub singular_values: Vec<f64>,
    /// The directions the data leave to the prior (singular value below [`UNDETERMINED_BELOW`]).
    pub undetermined: Vec<Undetermined>,
    /// Residuals before (prior) and after (posterior), one per measured mode (unpaired ones
    /// with no FE mode).
    pub before: Vec<Residual>,
    pub after: Vec<Residual>,
    /// The fit's rows before and after.
    pub comparisons_before: Vec<Comparison>,
    pub comparisons_after: Vec<Comparison>,
    /// The measured modes no FE mode explains (not in the fit).
    pub unpaired: Vec<UnpairedMode>,
    /// Phi (chi2 + prior term) before and after.
    pub objective_before: f64,
    pub objective_after: f64,
    /// The misfit test at the end point.
    pub misfit: Misfit,
    /// Levenberg-Marquardt steps taken, over all fits.
    pub iterations: usize,
    /// Fits run (the pairs formed anew after each converged one that changed them).
    pub pairing_passes: usize,
    /// How the search ended.
    pub convergence: Convergence,
    /// Whether it converged ([`Convergence::Converged`]).
    pub converged: bool,
    /// The norm of the gradient of Phi / 2 in prior-scaled coordinates (theta_i / s_i) at the
    /// end point.
    pub gradient_norm: f64,
    /// The Newton decrement there, posterior standard deviations.
    pub decrement: f64,
    /// Where the pairs the posterior model gives (by the same rules) differ from the ones
    /// fitted: empty when the pairing settled.
    pub pair_warnings: Vec<String>,
    /// The updated parameters.
    pub params: Params,
}

/// The singular value of the prior-scaled Jacobian below which a direction counts as not
/// determined: sqrt(3). In prior-scaled coordinates the Laplace posterior's variance along a
/// right singular vector is 1 / (1 + s^2), so s < sqrt(3) is exactly "the posterior keeps more
/// than half the prior's standard deviation", the criterion [`UpdateOutcome::determined`]
/// applies to each parameter. With one threshold for both, a parameter that is not determined
/// always has a share in the undetermined directions (its posterior variance is a weighted mean
/// of 1 / (1 + s^2) over the directions, weighted by its shares).
pub const UNDETERMINED_BELOW: f64 = 1.732_050_807_568_877_2;

impl UpdateOutcome {
    /// Whether parameter `i`'s posterior spread is less than half its prior's, *if the model
    /// is right* (see [`UNDETERMINED_BELOW`]); what a user is told is
    /// [`Self::reported_determined`].
    pub fn determined(&self, i: usize) -> bool {
        self.posterior_log_std[i] < 0.5 * self.priors[i].log_std()
    }

    /// Whether the posterior spreads can be trusted: the search converged and the misfit test
    /// passed.
    pub fn trusted(&self) -> bool {
        self.converged && self.misfit.passed
    }

    /// Whether parameter `i` is reported as determined by the data: [`Self::determined`] and
    /// [`Self::trusted`].
    pub fn reported_determined(&self, i: usize) -> bool {
        self.trusted() && self.determined(i)
    }
}

/// Why an update could not run.
#[derive(Debug, Clone, thiserror::Error)]
pub enum UpdateError {
    /// The model failed at a pose.
    #[error(
        "at pose (psi {psi} deg, theta {theta} deg, z {z} mm): {error}",
        psi = .0.psi_deg,
        theta = .0.theta_deg,
        z = .0.z_mm,
        error = .1
    )]
    Model(PoseSpec, ModelError),
    /// No measured mode paired with any FE mode.
    #[error("no measured mode pairs with an FE mode; nothing to update from ({0})")]
    Nothing(String),
    /// A prior the update cannot use: its median is not a positive finite value (a component
    /// the machine does not have, such as a spring of a joint freed about that axis), or its
    /// spread is not a positive finite one.
    #[error("prior {index}: median {value}, relative standard deviation {relative_std}: {why}")]
    Prior {
        index: usize,
        value: f64,
        relative_std: f64,
        why: &'static str,
    },
    /// The posterior (or a Newton decrement's) Hessian could not be factorised: a bug, since
    /// the prior makes it positive definite.
    #[error(
        "the posterior's Hessian J^T J + diag(1/s^2) could not be factorised ({0}); no posterior to report"
    )]
    Posterior(String),
}

/// One comparison's pairing: its measured modes and its FE modes at the current point.
#[derive(Debug, Clone)]
struct Unit {
    /// Ascending in frequency.
    measured: Vec<MeasuredMode>,
    /// 0-based, ascending in frequency.
    fe: Vec<usize>,
    /// Paired by frequency (no measured shape): the data know its mode by its place in the
    /// order of frequencies alone.
    by_frequency: bool,
}

impl Unit {
    fn measured_hz(&self) -> f64 {
        self.measured.iter().map(|m| m.frequency_hz).sum::<f64>() / self.measured.len() as f64
    }
    fn std_hz(&self) -> f64 {
        self.measured
            .iter()
            .map(|m| m.std_hz * m.std_hz)
            .sum::<f64>()
            .sqrt()
            / self.measured.len() as f64
    }
    fn predicted_hz(&self, fe: &[f64]) -> f64 {
        self.fe.iter().map(|&j| fe[j]).sum::<f64>() / self.fe.len() as f64
    }
}

/// One measured pose in the fit.
#[derive(Debug, Clone)]
struct PoseFit {
    pose: PoseSpec,
    /// FE modes solved.
    count: usize,
    /// Its measured modes, ascending in number.
    measured: Vec<MeasuredMode>,
    units: Vec<Unit>,
}

fn solve_at(params: &Params, pose: &PoseSpec, count: usize) -> Result<Analysis, ModelError> {
    let assembly = assemble(params, &pose.to_pose())?;
    let modes = modal::solve(
        &assembly.stiffness,
        &assembly.mass,
        &ModalParams { modes: count },
    )?;
    Ok(Analysis {
        assembly,
        modes,
        summaries: Vec::new(),
    })
}

fn with_theta(base: &Params, priors: &[Prior], theta: &DVector<f64>) -> Params {
    let mut p = base.clone();
    for (prior, t) in priors.iter().zip(theta.iter()) {
        prior.parameter.set(&mut p, prior.value * t.exp());
    }
    p
}

/// A least-squares problem in the log parameters as the optimiser sees it: normalised data
/// residuals at a trial point, and the Jacobian at an accepted one.
trait Problem {
    /// The residuals at `theta`, or `None` when the point is refused (a mode lost, the model
    /// failing there); the point is kept as the pending trial.
    fn trial(&mut self, theta: &DVector<f64>) -> Result<Option<DVector<f64>>, UpdateError>;
    /// Accept the pending trial; the Jacobian of the residuals there.
    fn accept(&mut self) -> Result<DMatrix<f64>, UpdateError>;
}

/// Where the search ended.
struct Fit {
    theta: DVector<f64>,
    residuals: DVector<f64>,
    jacobian: DMatrix<f64>,
    iterations: usize,
    convergence: Convergence,
    gradient_norm: f64,
    decrement: f64,
}

/// Where the continuation starts: the data weighted so that the largest residual counts as this
/// many (inflated) standard deviations.
const CONTINUATION_START: f64 = 3.0;
/// How fast the weights come down, stage by stage.
const CONTINUATION_FACTOR: f64 = 10.0;
/// The decrement an intermediate stage of the continuation stops at: it only brings the search
/// near the next stage's optimum.
const STAGE_DECREMENT: f64 = 0.1;
/// Or when a step lowers Phi by less than this share of it.
const STAGE_DECREASE: f64 = 1e-3;
/// The damping beyond which no step is left to try.
const MAX_DAMPING: f64 = 1e12;

fn objective(r: &DVector<f64>, theta: &DVector<f64>, s: &DVector<f64>, scale: f64) -> f64 {
    r.norm_squared() / (scale * scale) + theta.component_div(s).norm_squared()
}

/// Gradient of Phi / 2, the Gauss-Newton Hessian and the Newton decrement at one point, the
/// data weights divided by `scale`.
fn local_model(
    r: &DVector<f64>,
    jac: &DMatrix<f64>,
    theta: &DVector<f64>,
    s: &DVector<f64>,
    scale: f64,
) -> Result<(DVector<f64>, DMatrix<f64>, f64), UpdateError> {
    let w = 1.0 / (scale * scale);
    let precision = s.map(|x| 1.0 / (x * x));
    let h = jac.transpose() * jac * w + DMatrix::from_diagonal(&precision);
    let g = jac.transpose() * r * w + theta.component_mul(&precision);
    let chol = h.clone().cholesky().ok_or_else(|| {
        UpdateError::Posterior(format!("Cholesky failed; largest |H_ij| {:e}", h.amax()))
    })?;
    let decrement = g.dot(&chol.solve(&g)).max(0.0).sqrt();
    if !decrement.is_finite() {
        return Err(UpdateError::Posterior(format!(
            "the Newton decrement is {decrement}"
        )));
    }
    Ok((g, h, decrement))
}

/// Levenberg-Marquardt with a continuation in the data's weights (see [`update`]), from
/// `theta0` with residuals `r0` and Jacobian `j0` there.
fn minimise(
    problem: &mut impl Problem,
    theta0: DVector<f64>,
    r0: DVector<f64>,
    j0: DMatrix<f64>,
    s: &DVector<f64>,
    settings: &UpdateSettings,
) -> Result<Fit, UpdateError> {
    let mut theta = theta0;
    let (mut r, mut jac) = (r0, j0);
    // Continuation: the data's standard deviations are first inflated so that the prior
    // keeps the search near it while the model is far from the measurements (residuals of
    // hundreds of standard deviations make the misfit's landscape rugged: started at full
    // weight, the search stopped in a local minimum with residuals of 10 sigma), then brought
    // down stage by stage to their true size.
    let worst = r.amax();
    let mut scale = (worst / CONTINUATION_START).max(1.0);
    let mut iterations = 0;
    let convergence = loop {
        let last = scale <= 1.0;
        let tolerance = if last {
            settings.decrement_tolerance
        } else {
            STAGE_DECREMENT
        };
        let mut phi = objective(&r, &theta, s, scale);
        let mut mu = 1e-3;
        let mut slow = false;
        let stage = loop {
            let (g, h, decrement) = local_model(&r, &jac, &theta, s, scale)?;
            // An intermediate stage also ends when its steps barely lower Phi any more (a
            // large misfit's zig-zag): the next stage's weights change the landscape anyway.
            if decrement <= tolerance || (!last && slow) {
                break Convergence::Converged;
            }
            if iterations >= settings.max_iterations {
                break Convergence::IterationLimit;
            }
            iterations += 1;
            let mut accepted = false;
            while mu < MAX_DAMPING {
                let damped = &h + DMatrix::from_diagonal(&h.diagonal()) * mu;
                let Some(mut step) = damped.cholesky().map(|c| c.solve(&(-&g))) else {
                    mu *= 10.0;
                    continue;
                };
                // A trust region in log space: no parameter moves by more than a factor e^0.3
                // in one step. Far from the optimum the linear model overshoots (the first step
                // from a prior 300 standard deviations off moved one stiffness by a factor 40).
                let largest = step.amax();
                if largest > MAX_LOG_STEP {
                    step *= MAX_LOG_STEP / largest;
                }
                let trial = &theta + &step;
                if let Some(trial_r) = problem.trial(&trial)? {
                    let trial_phi = objective(&trial_r, &trial, s, scale);
                    if trial_phi <= phi {
                        slow = phi - trial_phi <= STAGE_DECREASE * phi;
                        jac = problem.accept()?;
                        theta = trial;
                        r = trial_r;
                        phi = trial_phi;
                        mu = (mu / 10.0).max(1e-9);
                        accepted = true;
                        break;
                    }
                }
                mu *= 10.0;
            }
            if !accepted {
                break Convergence::Stalled;
            }
        };
        if last {
            break stage;
        }
        if stage == Convergence::IterationLimit {
            break stage;
        }
        // An intermediate stage that stalled only hands a worse start to the next.
        scale = (scale / CONTINUATION_FACTOR).max(1.0);
    };
    let (g, _, decrement) = local_model(&r, &jac, &theta, s, 1.0)?;
    let convergence = match convergence {
        // A stage cut short by the budget, seen at full weight, may be converged after all.
        _ if decrement <= settings.decrement_tolerance => Convergence::Converged,
        Convergence::Converged => Convergence::IterationLimit,
        other => other,
    };
    Ok(Fit {
        gradient_norm: g.component_mul(s).norm(),
        theta,
        residuals: r,
        jacobian: jac,
        iterations,
        convergence,
        decrement,
    })
}

/// The FE model as the optimiser's problem: every measured pose solved, each comparison's FE
/// modes followed by shape.
struct FeProblem<'a> {
    base: &'a Params,
    priors: &'a [Prior],
    poses: Vec<PoseFit>,
    /// At the accepted point.
    params: Params,
    solutions: Vec<Analysis>,
    /// The trial point waiting to be accepted: its parameters, solutions and tracked units.
    pending: Option<(Params, Vec<Analysis>, Vec<Vec<Unit>>)>,
}

impl FeProblem<'_> {
    fn residuals(&self, solutions: &[Analysis], units: &[Vec<Unit>]) -> DVector<f64> {
        let values: Vec<f64> = solutions
            .iter()
            .zip(units)
            .flat_map(|(sol, us)| {
                us.iter().map(move |u| {
                    (u.predicted_hz(&sol.modes.frequencies_hz) - u.measured_hz()) / u.std_hz()
                })
            })
            .collect();
        DVector::from_vec(values)
    }

    fn jacobian(&self) -> Result<DMatrix<f64>, UpdateError> {
        let parameters: Vec<Parameter> = self.priors.iter().map(|p| p.parameter).collect();
        let mut rows: Vec<Vec<f64>> = Vec::new();
        for (pf, sol) in self.poses.iter().zip(&self.solutions) {
            let sens = frequency_sensitivities(
                &self.params,
                &pf.pose.to_pose(),
                &sol.assembly.mass,
                &sol.modes,
                &parameters,
            )
            .map_err(|e| UpdateError::Model(pf.pose, e))?;
            for u in &pf.units {
                // d(mean of the unit's FE frequencies)/d ln p: the mean of Eq. 15 over the
                // unit's modes, well defined for a degenerate cluster as a whole.
                rows.push(
                    sens.iter()
                        .map(|s| {
                            let d = u.fe.iter().map(|&j| s.dfreq_hz[j]).sum::<f64>()
                                / u.fe.len() as f64;
                            s.value * d / u.std_hz()
                        })
                        .collect(),
                );
            }
        }
        Ok(DMatrix::from_fn(rows.len(), self.priors.len(), |r, c| {
            rows[r][c]
        }))
    }
}

/// Follow each unit's FE modes from `reference` to `trial` by the mass-weighted MAC with their
/// span; `None` when one falls below [`TRACKING_MAC`].
fn track(units: &[Unit], reference: &Analysis, trial: &Analysis) -> Option<Vec<Unit>> {
    let mass = &trial.assembly.mass;
    let modes = &trial.modes;
    let count = modes.len();
    // One row per slot (a unit has as many slots as FE modes), one column per trial mode.
    let mut slots: Vec<(usize, f64)> = Vec::new();
    let mut rows: Vec<Vec<f64>> = Vec::new();
    for (k, u) in units.iter().enumerate() {
        let span: Vec<DVector<f64>> = u.fe.iter().map(|&j| reference.modes.shape(j)).collect();
        let row: Vec<f64> = (0..count)
            .map(|j| {
                let c = correlation::principal_cosines(Some(mass), &[modes.shape(j)], &span);
                c.first().map_or(0.0, |v| v * v)
            })
            .collect();
        for &j in &u.fe {
            slots.push((k, reference.modes.frequencies_hz[j]));
            rows.push(row.clone());
        }
    }
    let weights = DMatrix::from_fn(rows.len(), count, |i, j| rows[i][j]);
    let slot_hz: Vec<f64> = slots.iter().map(|s| s.1).collect();
    // Any frequency (the window is a factor of 2): the shapes decide.
    let partner = correlation::pair(&weights, &slot_hz, &modes.frequencies_hz, 1.0, 0.0).partner;
    let mut out: Vec<Unit> = units
        .iter()
        .map(|u| Unit {
            measured: u.measured.clone(),
            fe: Vec::new(),
            by_frequency: u.by_frequency,
        })
        .collect();
    for (i, p) in partner.iter().enumerate() {
        let j = (*p)?;
        if weights[(i, j)] < TRACKING_MAC {
            return None;
        }
        out[slots[i].0].fe.push(j);
    }
    for u in &mut out {
        u.fe.sort_unstable();
    }
    // The single modes paired by frequency keep their order: measured only as frequencies,
    // two of them whose FE partners cross during the search (a stiffness that moves one past
    // the other) are told apart by nothing but their order, so they trade partners where the
    // shapes would hold them to the prior's identity and the search would chase a crossing the
    // data cannot see. The set of FE modes they use is still the one the shapes follow.
    let single: Vec<usize> = (0..out.len())
        .filter(|&k| out[k].by_frequency && out[k].fe.len() == 1 && out[k].measured.len() == 1)
        .collect();
    let mut fe: Vec<usize> = single.iter().map(|&k| out[k].fe[0]).collect();
    fe.sort_by(|&a, &b| modes.frequencies_hz[a].total_cmp(&modes.frequencies_hz[b]));
    let mut by_measured = single;
    by_measured.sort_by(|&a, &b| {
        out[a].measured[0]
            .frequency_hz
            .total_cmp(&out[b].measured[0].frequency_hz)
    });
    for (k, j) in by_measured.into_iter().zip(fe) {
        out[k].fe = vec![j];
    }
    Some(out)
}

impl Problem for FeProblem<'_> {
    fn trial(&mut self, theta: &DVector<f64>) -> Result<Option<DVector<f64>>, UpdateError> {
        let params = with_theta(self.base, self.priors, theta);
        let mut solutions = Vec::with_capacity(self.poses.len());
        let mut units = Vec::with_capacity(self.poses.len());
        for (pf, reference) in self.poses.iter().zip(&self.solutions) {
            // A parameter set the model cannot solve is a point the search may not go to.
            let Ok(sol) = solve_at(&params, &pf.pose, pf.count) else {
                return Ok(None);
            };
            let Some(tracked) = track(&pf.units, reference, &sol) else {
                return Ok(None);
            };
            solutions.push(sol);
            units.push(tracked);
        }
        let r = self.residuals(&solutions, &units);
        if r.iter().any(|x| !x.is_finite()) {
            return Ok(None);
        }
        self.pending = Some((params, solutions, units));
        Ok(Some(r))
    }

    fn accept(&mut self) -> Result<DMatrix<f64>, UpdateError> {
        let (params, solutions, units) = self.pending.take().expect("a trial to accept");
        self.params = params;
        self.solutions = solutions;
        for (pf, u) in self.poses.iter_mut().zip(units) {
            pf.units = u;
        }
        self.jacobian()
    }
}

/// The comparisons of a pairing: each degenerate FE cluster with the measured modes paired
/// into it, each other pair alone; and the measured modes left without a partner.
fn units_of(pairs: &[ModePair]) -> (Vec<Unit>, Vec<(MeasuredMode, Unpaired)>) {
    let mut units: Vec<Unit> = Vec::new();
    let mut unpaired = Vec::new();
    for p in pairs {
        let Some(j) = p.fe_mode else {
            if let Some(reason) = p.unpaired {
                unpaired.push((p.measured, reason));
            }
            continue;
        };
        let fe = if p.fe_cluster.is_empty() {
            vec![j]
        } else {
            p.fe_cluster.clone()
        };
        match units.iter_mut().find(|u| u.fe == fe) {
            Some(u) => u.measured.push(p.measured),
            None => units.push(Unit {
                measured: vec![p.measured],
                fe,
                by_frequency: !p.by_shape,
            }),
        }
    }
    for u in &mut units {
        u.measured
            .sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    }
    units.sort_by_key(|u| u.fe[0]);
    (units, unpaired)
}

/// The measured shapes of one pose's modes (`None` for a mode measured without one) and the FE
/// shapes at the sensors, if the measurements have sensors.
#[allow(clippy::type_complexity)]
fn shapes_at(
    measurements: &Measurements,
    pf: &PoseFit,
    sol: &Analysis,
) -> Option<(Vec<Option<DVector<f64>>>, DMatrix<f64>)> {
    let shapes = measured_shapes(measurements, &pf.pose, &pf.measured)?;
    let at = sensors::fe_at_sensors(sol, &measurements.sensors, sol.modes.len());
    Some((shapes, at))
}

/// The rows of the fit and the per-mode residuals at the accepted point.
fn describe(
    problem: &FeProblem<'_>,
    measurements: &Measurements,
    r: &DVector<f64>,
    unpaired: &[UnpairedMode],
) -> (Vec<Comparison>, Vec<Residual>) {
    let mut comparisons = Vec::new();
    let mut residuals = Vec::new();
    let mut k = 0;
    for (pf, sol) in problem.poses.iter().zip(&problem.solutions) {
        let fe_hz = &sol.modes.frequencies_hz;
        let shapes = shapes_at(measurements, pf, sol);
        let mut per_mode: Vec<Residual> = Vec::new();
        for u in &pf.units {
            let normalised = r[k];
            k += 1;
            let mut numbers: Vec<usize> = u.measured.iter().map(|m| m.mode).collect();
            numbers.sort_unstable();
            comparisons.push(Comparison {
                pose: pf.pose,
                measured_modes: numbers.clone(),
                fe_modes: u.fe.iter().map(|j| j + 1).collect(),
                measured_hz: u.measured_hz(),
                std_hz: u.std_hz(),
                predicted_hz: u.predicted_hz(fe_hz),
                normalised,
            });
            let cluster: Vec<usize> = if u.fe.len() > 1 || u.measured.len() > 1 {
                numbers
            } else {
                Vec::new()
            };
            // Members in ascending frequency against the cluster's modes in ascending
            // frequency (within a degenerate cluster any order is as good).
            for (rank, m) in u.measured.iter().enumerate() {
                let j = u.fe[rank.min(u.fe.len() - 1)];
                let mac = shapes.as_ref().and_then(|(meas, at)| {
                    let col = pf
                        .measured
                        .iter()
                        .position(|x| x.mode == m.mode)
                        .expect("a measured mode of the pose");
                    let span: Vec<DVector<f64>> =
                        u.fe.iter().map(|&j| at.column(j).into_owned()).collect();
                    Some(subspace_mac(meas[col].as_ref()?, &span))
                });
                per_mode.push(Residual {
                    pose: pf.pose,
                    mode: m.mode,
                    fe_mode: Some(j + 1),
                    measured_hz: m.frequency_hz,
                    predicted_hz: Some(fe_hz[j]),
                    normalised: Some(normalised),
                    std_hz: m.std_hz,
                    mac,
                    cluster: cluster.clone(),
                });
            }
        }
        for x in unpaired.iter().filter(|x| x.pose == pf.pose) {
            let m = pf
                .measured
                .iter()
                .find(|m| m.mode == x.mode)
                .expect("a measured mode of the pose");
            per_mode.push(Residual {
                pose: pf.pose,
                mode: m.mode,
                fe_mode: None,
                measured_hz: m.frequency_hz,
                predicted_hz: None,
                normalised: None,
                std_hz: m.std_hz,
                mac: None,
                cluster: Vec::new(),
            });
        }
        per_mode.sort_by_key(|x| x.mode);
        residuals.extend(per_mode);
    }
    (comparisons, residuals)
}

/// The comparisons of every pose by the pairing rules at the accepted point, and the measured
/// modes left without a partner.
fn pair_all(
    problem: &FeProblem<'_>,
    measurements: &Measurements,
    settings: &PairingSettings,
) -> (Vec<Vec<Unit>>, Vec<UnpairedMode>) {
    let mut units = Vec::new();
    let mut unpaired = Vec::new();
    for (pf, sol) in problem.poses.iter().zip(&problem.solutions) {
        let shapes = shapes_at(measurements, pf, sol);
        let (pairs, _) = pair_modes(
            &pf.measured,
            &sol.modes.frequencies_hz,
            shapes.as_ref().map(|(m, f)| (m.as_slice(), f)),
            settings,
        );
        let (u, lost) = units_of(&pairs);
        units.push(u);
        unpaired.extend(lost.into_iter().map(|(m, reason)| UnpairedMode {
            pose: pf.pose,
            mode: m.mode,
            measured_hz: m.frequency_hz,
            reason,
        }));
    }
    (units, unpaired)
}

/// Where the pairing at the accepted point (`units`) differs from the one fitted.
fn pairing_changes(problem: &FeProblem<'_>, units: &[Vec<Unit>]) -> Vec<String> {
    let key = |u: &Unit| {
        (
            u.measured.iter().map(|m| m.mode).collect::<Vec<_>>(),
            u.fe.iter().map(|j| j + 1).collect::<Vec<_>>(),
        )
    };
    let mut out = Vec::new();
    for (pf, new) in problem.poses.iter().zip(units) {
        for m in &pf.measured {
            let find = |us: &[Unit]| {
                us.iter()
                    .find(|u| u.measured.iter().any(|x| x.mode == m.mode))
                    .map(key)
            };
            let (fitted, now) = (find(&pf.units), find(new));
            if fitted != now {
                let say = |k: &Option<(Vec<usize>, Vec<usize>)>| match k {
                    None => "no FE mode".to_string(),
                    Some((meas, fe)) if meas.len() > 1 => {
                        format!("FE modes {fe:?} (with measured modes {meas:?})")
                    }
                    Some((_, fe)) => format!("FE mode(s) {fe:?}"),
                };
                out.push(format!(
                    "at pose ({}, {}, {}) measured mode {} was fitted against {}, but the \
                     model there pairs it with {}",
                    pf.pose.psi_deg,
                    pf.pose.theta_deg,
                    pf.pose.z_mm,
                    m.mode,
                    say(&fitted),
                    say(&now)
                ));
            }
        }
    }
    out
}

/// The most fits of one update: the pairs of the first come from the prior model, each later
/// one's from where the last converged, until the pairs stay as they are.
pub const MAX_PAIRING_PASSES: usize = 3;

/// Update `params`' `priors` from `measurements`.
///
/// The pairs come from the prior model; they stay fixed while Levenberg-Marquardt runs (each
/// comparison following its FE modes by shape). At a converged fit they are formed again by
/// the same rules; if they differ (a pair the prior model could not make, such as a mode whose
/// shape the prior's stiffness errors had changed beyond the least MAC, or one that no longer
/// holds), the fit runs again from there with the new pairs, at most [`MAX_PAIRING_PASSES`]
/// fits in all. What is reported is a fit whose pairs are the ones its own model gives, or the
/// differences ([`UpdateOutcome::pair_warnings`]).
pub fn update(
    params: &Params,
    measurements: &Measurements,
    priors: &[Prior],
    settings: &UpdateSettings,
) -> Result<UpdateOutcome, UpdateError> {
    let n = priors.len();
    for (index, p) in priors.iter().enumerate() {
        let fail = |why| UpdateError::Prior {
            index,
            value: p.value,
            relative_std: p.relative_std,
            why,
        };
        let in_model = p.parameter.get(params);
        if !(p.value.is_finite() && p.value > 0.0 && in_model.is_finite() && in_model > 0.0) {
            return Err(fail(
                "the median and the model's value must be positive finite values (a component \
                 the machine does not have, such as a spring of a joint freed about that axis, \
                 cannot be updated)",
            ));
        }
        if !(p.relative_std.is_finite() && p.relative_std > 0.0) {
            return Err(fail("the spread must be a positive finite value"));
        }
    }
    let s: DVector<f64> = DVector::from_iterator(n, priors.iter().map(Prior::log_std));
    let mut poses = Vec::new();
    let mut solutions = Vec::new();
    for pose in measurements.poses() {
        let measured = measurements.at(&pose);
        let highest = measured.iter().map(|m| m.mode).max().unwrap_or(1);
        let count = settings.pairing.modes_to_solve(highest, params);
        solutions.push(solve_at(params, &pose, count).map_err(|e| UpdateError::Model(pose, e))?);
        poses.push(PoseFit {
            pose,
            count,
            measured,
            units: Vec::new(),
        });
    }
    let mut problem = FeProblem {
        base: params,
        priors,
        poses,
        params: params.clone(),
        solutions,
        pending: None,
    };
    // The pairs, at the prior model.
    let (units, mut unpaired) = pair_all(&problem, measurements, &settings.pairing);
    if units.iter().all(Vec::is_empty) {
        let reasons: Vec<String> = unpaired
            .iter()
            .take(3)
            .map(|u| format!("mode {} at {} Hz: {}", u.mode, u.measured_hz, u.reason))
            .collect();
        return Err(UpdateError::Nothing(reasons.join("; ")));
    }
    for (pf, u) in problem.poses.iter_mut().zip(units) {
        pf.units = u;
    }
    let current = |problem: &FeProblem<'_>| {
        problem.residuals(
            &problem.solutions,
            &problem
                .poses
                .iter()
                .map(|p| p.units.clone())
                .collect::<Vec<_>>(),
        )
    };
    let r0 = current(&problem);
    if r0.iter().any(|x| !x.is_finite()) {
        return Err(UpdateError::Posterior(
            "a residual at the prior is not finite".into(),
        ));
    }
    let j0 = problem.jacobian()?;
    let (comparisons_before, before) = describe(&problem, measurements, &r0, &unpaired);
    let objective_before = r0.norm_squared();
    let (mut theta0, mut r, mut j) = (DVector::zeros(n), r0, j0);
    let mut iterations = 0;
    let mut passes = 0;
    let (fit, pair_warnings) = loop {
        passes += 1;
        let budget = UpdateSettings {
            max_iterations: settings.max_iterations.saturating_sub(iterations),
            ..*settings
        };
        let fit = minimise(&mut problem, theta0, r, j, &s, &budget)?;
        iterations += fit.iterations;
        let (units, lost) = pair_all(&problem, measurements, &settings.pairing);
        let changes = pairing_changes(&problem, &units);
        if changes.is_empty()
            || fit.convergence != Convergence::Converged
            || passes >= MAX_PAIRING_PASSES
            || units.iter().all(Vec::is_empty)
        {
            break (fit, changes);
        }
        // Pair anew and fit again from here.
        for (pf, u) in problem.poses.iter_mut().zip(units) {
            pf.units = u;
        }
        unpaired = lost;
        theta0 = fit.theta;
        r = current(&problem);
        j = problem.jacobian()?;
    };
    let (jac, theta) = (&fit.jacobian, &fit.theta);
    // Laplace: the posterior covariance of theta at the end point.
    let (_, h, _) = local_model(&fit.residuals, jac, theta, &s, 1.0)?;
    let cov = h
        .clone()
        .cholesky()
        .map(|c| c.inverse())
        .ok_or_else(|| UpdateError::Posterior("Cholesky failed at the end point".into()))?;
    if cov.iter().any(|x| !x.is_finite()) || (0..n).any(|i| cov[(i, i)] <= 0.0) {
        return Err(UpdateError::Posterior(
            "the covariance has a non-finite or non-positive variance".into(),
        ));
    }
    let posterior_log_std: Vec<f64> = (0..n).map(|i| cov[(i, i)].sqrt()).collect();
    let correlation = DMatrix::from_fn(n, n, |i, j| {
        cov[(i, j)] / (posterior_log_std[i] * posterior_log_std[j])
    });
    // Identifiability: the data rows scaled by the prior.
    let scaled = jac * DMatrix::from_diagonal(&s);
    let svd = scaled.clone().svd(false, true);
    let mut singular_values: Vec<f64> = svd.singular_values.iter().copied().collect();
    singular_values.sort_by(|a, b| b.total_cmp(a));
    let misfit = Misfit::of(
        fit.residuals.norm_squared(),
        fit.residuals.len(),
        &singular_values,
        settings.significance,
    );
    let scaled_log_std = if misfit.passed {
        None
    } else {
        let b = misfit.birge_ratio().max(1.0);
        let (_, h, _) = local_model(&fit.residuals, jac, theta, &s, b)?;
        let c = h
            .cholesky()
            .map(|c| c.inverse())
            .ok_or_else(|| UpdateError::Posterior("Cholesky failed, data scaled".into()))?;
        Some((0..n).map(|i| c[(i, i)].max(0.0).sqrt()).collect())
    };
    // Fewer data rows than parameters: the rest of the space is not seen at all.
    singular_values.resize(n, 0.0);
    let v_t = svd.v_t.expect("requested");
    let undetermined = undetermined_basis(&scaled, &v_t, &svd.singular_values);
    let (comparisons_after, after) = describe(&problem, measurements, &fit.residuals, &unpaired);
    let objective_after = objective(&fit.residuals, theta, &s, 1.0);
    Ok(UpdateOutcome {
        priors: priors.to_vec(),
        posterior: priors
            .iter()
            .zip(theta.iter())
            .map(|(p, t)| p.value * t.exp())
            .collect(),
        posterior_log_std,
        scaled_log_std,
        correlation,
        singular_values,
        undetermined,
        before,
        after,
        comparisons_before,
        comparisons_after,
        unpaired,
        objective_before,
        objective_after,
        misfit,
        iterations,
        pairing_passes: passes,
        converged: fit.convergence == Convergence::Converged,
        convergence: fit.convergence,
        gradient_norm: fit.gradient_norm,
        decrement: fit.decrement,
        pair_warnings,
        params: problem.params,
    })
}

/// A basis of what the data do not determine: the span U of the right singular vectors of the
/// prior-scaled data rows `scaled` whose singular values are below [`UNDETERMINED_BELOW`], and of the null space
/// beyond their rank, written out so that it does not depend on the SVD's arbitrary choice of
/// basis within a repeated (here, mostly zero) singular value. The projector P = U U^T is
/// unique; its columns are taken by pivoted Gram-Schmidt, the parameter with the largest
/// unseen share P_ii first, so that a parameter the data do not see at all comes out as itself
/// and a trade-off as the few parameters that make it. Each direction carries |J_s v|, the
/// data's constraint along it.
fn undetermined_basis(
    scaled: &DMatrix<f64>,
    v_t: &DMatrix<f64>,
    singular_values: &DVector<f64>,
) -> Vec<Undetermined> {
    let n = scaled.ncols();
    let mut projector = DMatrix::<f64>::identity(n, n);
    for (k, &sv) in singular_values.iter().enumerate() {
        if sv >= UNDETERMINED_BELOW {
            let v = v_t.row(k).transpose();
            projector -= &v * v.transpose();
        }
    }
    // The unseen subspace's dimension: P's trace, to rounding.
    let dimension = projector.trace().round() as usize;
    let mut residual = projector;
    let mut out = Vec::with_capacity(dimension);
    for _ in 0..dimension {
        let pivot = (0..n)
            .max_by(|&a, &b| residual[(a, a)].total_cmp(&residual[(b, b)]))
            .expect("n > 0");
        let d = residual[(pivot, pivot)];
        if d <= 1e-9 {
            break;
        }
        let column = residual.column(pivot) / d.sqrt();
        residual -= &column * column.transpose();
        let v = column.normalize();
        let seen = (scaled * &v).norm();
        out.push(combination(v.iter().copied(), seen));
    }
    out
}

/// A direction's largest components (those above a tenth of the largest), largest first.
fn combination(v: impl Iterator<Item = f64>, singular_value: f64) -> Undetermined {
    let v: Vec<f64> = v.collect();
    let top = v.iter().map(|x| x.abs()).fold(0.0, f64::max);
    let mut parts: Vec<(usize, f64)> = v
        .iter()
        .enumerate()
        .filter(|(_, x)| x.abs() >= 0.1 * top)
        .map(|(i, x)| (i, *x))
        .collect();
    parts.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
    Undetermined {
        singular_value,
        combination: parts,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_prior_spread_is_the_log_normals_relative_standard_deviation() {
        // r = 0.3: s = sqrt(ln 1.09) = 0.293560..., not ln 1.3 = 0.262364...
        let s = log_std_of_relative(0.3);
        assert!((s - 1.09f64.ln().sqrt()).abs() < 1e-15, "{s}");
        assert!((s - 0.293_560_379_208_524_5).abs() < 1e-12, "{s}");
        // The inverse, and the log-normal's own moments: for X = exp(theta), theta ~ N(0,
        // s^2), mean exp(s^2 / 2) and variance (exp(s^2) - 1) exp(s^2), so std / mean =
        // sqrt(exp(s^2) - 1) = r.
        for r in [1e-4, 0.05, 0.3, 1.0, 10.0] {
            let s = log_std_of_relative(r);
            assert!((relative_of_log_std(s) / r - 1.0).abs() < 1e-12, "{r}");
            let mean = (s * s / 2.0).exp();
            let var = (s * s).exp_m1() * (s * s).exp();
            assert!((var.sqrt() / mean / r - 1.0).abs() < 1e-12, "{r}");
        }
        // A narrow prior: r and s agree to first order.
        assert!((log_std_of_relative(1e-3) / 1e-3 - 1.0).abs() < 1e-6);
    }

    /// A problem given by closures: residuals r(theta) and Jacobian J(theta).
    struct Closure<R, J> {
        r: R,
        j: J,
        pending: Option<DVector<f64>>,
    }

    impl<R, J> Problem for Closure<R, J>
    where
        R: Fn(&DVector<f64>) -> DVector<f64>,
        J: Fn(&DVector<f64>) -> DMatrix<f64>,
    {
        fn trial(&mut self, theta: &DVector<f64>) -> Result<Option<DVector<f64>>, UpdateError> {
            self.pending = Some(theta.clone());
            Ok(Some((self.r)(theta)))
        }
        fn accept(&mut self) -> Result<DMatrix<f64>, UpdateError> {
            Ok((self.j)(self.pending.as_ref().expect("a trial")))
        }
    }

    fn linear() -> (DMatrix<f64>, DVector<f64>) {
        let a = DMatrix::from_row_slice(4, 2, &[3.0, 1.0, -1.0, 2.0, 0.5, 0.5, 2.0, -3.0]);
        let y = DVector::from_row_slice(&[1.0, -2.0, 0.3, 4.0]);
        (a, y)
    }

    #[test]
    fn a_linear_problem_converges_to_its_closed_form() {
        let (a, y) = linear();
        let s = DVector::from_row_slice(&[0.5, 2.0]);
        let a2 = a.clone();
        let y2 = y.clone();
        let mut p = Closure {
            r: move |t: &DVector<f64>| &a2 * t - &y2,
            j: {
                let a = a.clone();
                move |_: &DVector<f64>| a.clone()
            },
            pending: None,
        };
        let fit = minimise(
            &mut p,
            DVector::zeros(2),
            -&y,
            a.clone(),
            &s,
            &UpdateSettings::default(),
        )
        .unwrap();
        assert_eq!(fit.convergence, Convergence::Converged);
        assert!(fit.decrement <= 1e-3);
        // The MAP estimate: (A^T A + diag(1/s^2)) theta = A^T y.
        let h = a.transpose() * &a + DMatrix::from_diagonal(&s.map(|x| 1.0 / (x * x)));
        let exact = h.clone().cholesky().unwrap().solve(&(a.transpose() * &y));
        // The criterion's meaning: for a linear problem the decrement is exactly the distance
        // to the optimum in posterior standard deviations, sqrt(d^T H d).
        let d = &fit.theta - exact;
        let distance = d.dot(&(&h * &d)).sqrt();
        assert!(
            (distance - fit.decrement).abs() < 1e-9,
            "{distance} {}",
            fit.decrement
        );
        assert!(distance <= 1e-3, "{distance}");
    }

    #[test]
    fn a_step_budget_that_runs_out_is_not_convergence() {
        let (a, y) = linear();
        let y = y * 1e3;
        let s = DVector::from_row_slice(&[0.5, 2.0]);
        let a2 = a.clone();
        let y2 = y.clone();
        let mut p = Closure {
            r: move |t: &DVector<f64>| &a2 * t - &y2,
            j: {
                let a = a.clone();
                move |_: &DVector<f64>| a.clone()
            },
            pending: None,
        };
        let settings = UpdateSettings {
            max_iterations: 1,
            ..UpdateSettings::default()
        };
        let fit = minimise(&mut p, DVector::zeros(2), -&y, a, &s, &settings).unwrap();
        assert_eq!(fit.convergence, Convergence::IterationLimit);
        assert_eq!(fit.iterations, 1);
        assert!(fit.decrement > 1e-3 && fit.gradient_norm > 0.0);
    }

    #[test]
    fn a_jacobian_that_points_the_wrong_way_stalls_and_says_so() {
        // The residuals r = theta - 1, but a Jacobian of the wrong sign: every damped step
        // climbs, so no step is ever accepted.
        let s = DVector::from_row_slice(&[1.0]);
        let mut p = Closure {
            r: |t: &DVector<f64>| t.map(|x| 10.0 * (x - 1.0)),
            j: |_: &DVector<f64>| DMatrix::from_element(1, 1, -10.0),
            pending: None,
        };
        let fit = minimise(
            &mut p,
            DVector::zeros(1),
            DVector::from_element(1, -10.0),
            DMatrix::from_element(1, 1, -10.0),
            &s,
            &UpdateSettings::default(),
        )
        .unwrap();
        assert_eq!(fit.convergence, Convergence::Stalled);
        assert!(fit.gradient_norm > 1.0 && fit.decrement > 1e-3);
    }

    #[test]
    fn a_hessian_that_cannot_be_factorised_is_an_error_not_a_posterior() {
        let r = DVector::from_row_slice(&[1.0, 2.0]);
        let jac = DMatrix::from_row_slice(2, 1, &[f64::NAN, 1.0]);
        let s = DVector::from_row_slice(&[0.3]);
        let e = local_model(&r, &jac, &DVector::zeros(1), &s, 1.0).unwrap_err();
        assert!(matches!(e, UpdateError::Posterior(_)), "{e}");
        assert!(e.to_string().contains("could not be factorised"), "{e}");
    }

    #[test]
    fn the_misfit_test_counts_effective_parameters() {
        // Two well determined parameters (sv 100: p_eff about 2) and one the data do not see:
        // nu = 10 - 2 = 8, threshold 26.12 at 1e-3.
        let m = Misfit::of(20.0, 10, &[100.0, 100.0, 0.0], 1e-3);
        assert!((m.effective_parameters - 2.0).abs() < 1e-3);
        assert!((m.dof - 8.0).abs() < 1e-3);
        assert!((m.threshold - 26.124).abs() < 5e-3, "{}", m.threshold);
        assert!(m.passed);
        let m = Misfit::of(30.0, 10, &[100.0, 100.0, 0.0], 1e-3);
        assert!(!m.passed && m.p_value < 1e-3);
        assert!((m.birge_ratio() - (30.0f64 / m.dof).sqrt()).abs() < 1e-12);
    }
}
