//! Refinement of given poles by the output-error fit of the modal model to the FRFs: the
//! poles that minimise
//!
//! sum_(o, j, k) |H_model,oj(w_k) - H_oj(w_k)|^2 / (c_o d_j)^2
//!
//! over all FRFs and lines of the band, the model being [`super::lsfd`]'s (residues and
//! residual terms, linear, eliminated: variable projection, Golub and Pereyra 1973), with each
//! record weighed by the scales of [`super::plscf`] (c_o, d_j the output's and the input's
//! RMS). For complex Gaussian noise of a level proportional to each record's size that is
//! the maximum-likelihood estimate, which the linearised pLSCF estimator is not: its equation
//! error b - h A weighs each line by |A(w)|^2, which vanishes near the poles, and its noise
//! term sum_k |n_k A(w_k)|^2 pulls the roots towards the unit circle, so its damping comes out
//! low under noise (by 25 % for the weakest mode of this module's tests at 1 % noise, where
//! this fit errs by about 1 %).
//!
//! The fit is Levenberg-Marquardt on (Re s, Im s) of every pole, with Kaufman's Jacobian of
//! the projected residual, J_k = -(I - Q Q^T) (dP / d theta_k) c (Q an orthonormal basis of
//! the design matrix's columns, c the coefficients), Marquardt's diagonal scaling, and steps
//! accepted only when the cost falls.
//!
//! The result is accepted when every pole stays stable (damping ratio in (0, 1)) and within
//! [`MAX_FREQ_MOVE`] of its start in frequency: a pole that moves farther has gone to another
//! minimum (a neighbouring mode's, or noise's) and the starting poles are kept, with the
//! refinement marked not accepted.
//!
//! Its standard deviations are the linearised ones, sigma^2 (J^T J)^-1 with
//! sigma^2 = cost / (values - unknowns), mapped to frequency and damping ratio: the scatter a
//! repeated measurement with the same noise would show, not a bias of the model (a missing
//! mode, a wrong residual form).

use std::f64::consts::PI;

use faer::Mat;
use nalgebra::{Complex, DMatrix, DVector};

use super::frf_set::{BandData, record_scales};
use super::lsfd::{Design, LsfdParams, data_matrix};

/// The largest relative change of a pole's frequency the refinement may make: the
/// stabilisation diagram's 1 % limit, beyond which the pole would be another one.
pub const MAX_FREQ_MOVE: f64 = 0.01;

/// The refinement's outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct PoleRefinement {
    /// The refined poles, rad/s (the starting ones when not accepted).
    pub poles: Vec<Complex<f64>>,
    /// The starting poles, rad/s.
    pub initial_poles: Vec<Complex<f64>>,
    /// Whether the refined poles are used (module notes).
    pub accepted: bool,
    /// Levenberg-Marquardt iterations made.
    pub iterations: usize,
    /// The weighted cost at the start and at the end (dimensionless: the data are scaled).
    pub cost: (f64, f64),
    /// Linearised standard deviation of each refined pole's frequency, Hz.
    pub std_hz: Vec<f64>,
    /// Linearised standard deviation of each refined pole's damping ratio.
    pub std_damping: Vec<f64>,
}

/// One evaluation of the projected problem at `poles`.
struct Eval {
    cost: f64,
    /// Residual y - P c (2 N x records).
    residual: Mat<f64>,
    /// The coefficients (unknowns x records), unscaled.
    coef: Mat<f64>,
    /// The orthonormal basis of the design's columns.
    basis: Mat<f64>,
}

fn evaluate(
    freqs_hz: &[f64],
    poles: &[Complex<f64>],
    y: &Mat<f64>,
    params: &LsfdParams,
) -> Option<Eval> {
    let design = Design::new(freqs_hz, poles, params);
    let sol = design.solve(y).ok()?;
    let (coef, basis) = (sol.coef, sol.basis);
    let proj = basis.transpose() * y;
    let residual = y - &basis * &proj;
    let cost = (0..residual.nrows())
        .map(|r| {
            (0..residual.ncols())
                .map(|c| residual[(r, c)].powi(2))
                .sum::<f64>()
        })
        .sum::<f64>();
    cost.is_finite().then_some(Eval {
        cost,
        residual,
        coef,
        basis,
    })
}

/// Kaufman's Jacobian of the flattened residual (2 N records x 2 poles) at `ev`.
fn jacobian(freqs_hz: &[f64], poles: &[Complex<f64>], ev: &Eval) -> DMatrix<f64> {
    let (rows, cols) = (ev.residual.nrows(), ev.residual.ncols());
    let mut jac = DMatrix::<f64>::zeros(rows * cols, 2 * poles.len());
    let mut d = Mat::<f64>::zeros(rows, cols);
    for (r, &s) in poles.iter().enumerate() {
        for part in 0..2 {
            // d/d(Re s) and d/d(Im s) of the model, all records at once.
            for (k, &f) in freqs_hz.iter().enumerate() {
                let iw = Complex::new(0.0, 2.0 * PI * f);
                let a2 = Complex::new(1.0, 0.0) / ((iw - s) * (iw - s));
                let b2 = Complex::new(1.0, 0.0) / ((iw - s.conj()) * (iw - s.conj()));
                let i = Complex::new(0.0, 1.0);
                let (dca, dcb) = if part == 0 {
                    (a2 + b2, i * (a2 - b2))
                } else {
                    (i * (a2 - b2), -(a2 + b2))
                };
                for c in 0..cols {
                    let v = dca * ev.coef[(2 * r, c)] + dcb * ev.coef[(2 * r + 1, c)];
                    d[(2 * k, c)] = v.re;
                    d[(2 * k + 1, c)] = v.im;
                }
            }
            let proj = ev.basis.transpose() * &d;
            let perp = &d - &ev.basis * &proj;
            let col = 2 * r + part;
            for c in 0..cols {
                for row in 0..rows {
                    jac[(c * rows + row, col)] = -perp[(row, c)];
                }
            }
        }
    }
    jac
}

fn flatten(m: &Mat<f64>) -> DVector<f64> {
    let (rows, cols) = (m.nrows(), m.ncols());
    DVector::from_fn(rows * cols, |i, _| m[(i % rows, i / rows)])
}

fn poles_of(theta: &DVector<f64>) -> Vec<Complex<f64>> {
    (0..theta.len() / 2)
        .map(|r| Complex::new(theta[2 * r], theta[2 * r + 1]))
        .collect()
}

fn plausible(poles: &[Complex<f64>], start: &[Complex<f64>]) -> bool {
    poles.iter().zip(start).all(|(s, s0)| {
        let zeta = -s.re / s.norm();
        s.im > 0.0
            && zeta > 0.0
            && zeta < 1.0
            && (s.norm() - s0.norm()).abs() <= MAX_FREQ_MOVE * s0.norm()
    })
}

/// Refines `initial` (module notes).
pub(crate) fn refine(
    bd: &BandData<'_>,
    initial: &[Complex<f64>],
    params: &LsfdParams,
) -> PoleRefinement {
    let (input, output) = record_scales(bd);
    let y = data_matrix(bd, Some((&input, &output)));
    let freqs = bd.freqs_hz;
    let reject = |iterations, cost: (f64, f64)| PoleRefinement {
        poles: initial.to_vec(),
        initial_poles: initial.to_vec(),
        accepted: false,
        iterations,
        cost,
        std_hz: vec![f64::NAN; initial.len()],
        std_damping: vec![f64::NAN; initial.len()],
    };
    let Some(mut ev) = evaluate(freqs, initial, &y, params) else {
        return reject(0, (f64::NAN, f64::NAN));
    };
    let cost0 = ev.cost;
    let mut theta = DVector::from_fn(2 * initial.len(), |i, _| {
        let s = initial[i / 2];
        if i % 2 == 0 { s.re } else { s.im }
    });
    let mut lambda = 1e-3;
    let mut iterations = 0;
    let mut converged = false;
    while !converged && iterations < params.max_refine_iterations {
        iterations += 1;
        let jac = jacobian(freqs, &poles_of(&theta), &ev);
        let r = flatten(&ev.residual);
        let jtj = jac.transpose() * &jac;
        let g = jac.transpose() * r;
        let mut improved = false;
        while lambda < 1e12 {
            let mut a = jtj.clone();
            for i in 0..a.nrows() {
                a[(i, i)] += lambda * jtj[(i, i)].max(f64::MIN_POSITIVE);
            }
            let Some(step) = a.cholesky().map(|c| c.solve(&(-&g))) else {
                lambda *= 4.0;
                continue;
            };
            let trial = &theta + &step;
            let trial_poles = poles_of(&trial);
            if plausible(&trial_poles, initial)
                && let Some(e) = evaluate(freqs, &trial_poles, &y, params)
                && e.cost < ev.cost
            {
                let gain = (ev.cost - e.cost) / ev.cost;
                theta = trial;
                ev = e;
                lambda = (lambda / 3.0).max(1e-12);
                improved = true;
                // Converged when a step gains less than the rounding of the cost's sum.
                converged = gain < 1e-12;
                break;
            }
            lambda *= 4.0;
        }
        if !improved {
            break;
        }
    }
    let poles = poles_of(&theta);
    if !plausible(&poles, initial) {
        return reject(iterations, (cost0, ev.cost));
    }
    // Linearised covariance sigma^2 (J^T J)^-1 at the solution.
    let jac = jacobian(freqs, &poles, &ev);
    let jtj = jac.transpose() * &jac;
    let values = y.nrows() * y.ncols();
    let unknowns = ev.coef.nrows() * ev.coef.ncols() + theta.len();
    let sigma2 = ev.cost / values.saturating_sub(unknowns).max(1) as f64;
    let cov = jtj.clone().try_inverse().map(|inv| inv * sigma2);
    let (mut std_hz, mut std_damping) = (Vec::new(), Vec::new());
    for (r, s) in poles.iter().enumerate() {
        let w = s.norm();
        // Gradients of f = |s| / 2 pi and zeta = -Re s / |s| in (Re s, Im s).
        let gf = [s.re / (2.0 * PI * w), s.im / (2.0 * PI * w)];
        let gz = [-(s.im * s.im) / w.powi(3), s.re * s.im / w.powi(3)];
        let var = |g: [f64; 2]| {
            cov.as_ref().map_or(f64::NAN, |c| {
                let (i, j) = (2 * r, 2 * r + 1);
                g[0] * g[0] * c[(i, i)] + 2.0 * g[0] * g[1] * c[(i, j)] + g[1] * g[1] * c[(j, j)]
            })
        };
        std_hz.push(var(gf).max(0.0).sqrt());
        std_damping.push(var(gz).max(0.0).sqrt());
    }
    PoleRefinement {
        poles,
        initial_poles: initial.to_vec(),
        accepted: true,
        iterations,
        cost: (cost0, ev.cost),
        std_hz,
        std_damping,
    }
}
