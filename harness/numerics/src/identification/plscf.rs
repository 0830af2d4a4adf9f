//! The poly-reference least-squares complex frequency-domain estimator (pLSCF, "PolyMAX"):
//! the poles and participation vectors of FRFs at every model order of a range, from one set
//! of reduced normal equations a order.
//!
//! After P. Guillaume, P. Verboven, S. Vanlanduit, H. Van der Auweraer, B. Peeters, "A
//! poly-reference implementation of the least-squares complex frequency-domain estimator",
//! IMAC XXI (2003), and B. Peeters, H. Van der Auweraer, P. Guillaume, J. Leuridan, "The
//! PolyMAX frequency-domain method: a new standard for modal parameter estimation?", Shock and
//! Vibration 11 (2004) 395-409 (equation numbers below are that paper's).
//!
//! # The model
//!
//! Each output o's row of FRFs (1 x m, m inputs) is a right matrix fraction
//! h_o(w) = b_o(w) A(w)^-1 (Eq. 1), with a matrix denominator A(w) = sum_r z^r alpha_r
//! (alpha_r real, m x m) common to all outputs, and a numerator row b_o(w) = sum_r z^r beta_or
//! (beta_or real, 1 x m), both of polynomial order p, in the z-domain basis
//!
//! z = exp(-i (w - w_shift) dt).
//!
//! The sign is that of the DTFT of a causal impulse response, H = sum_n h[n] z^n: a damped
//! pole s (Re s < 0) is the root z = exp(-(s - i w_shift) dt), outside the unit circle, and
//! s = -ln(z) / dt + i w_shift. With the highest-order coefficient fixed, alpha_p = I (Eq. 8),
//! the least-squares problem is a backward linear prediction, whose noise-fitting roots fall
//! inside the unit circle: mathematical poles come out with negative damping and leave the
//! stabilisation diagram, the property that makes PolyMAX diagrams clear (measured in this
//! module's tests: noisy data give many negative-damping poles and few spurious positive ones).
//!
//! # The band and dt
//!
//! The band's lines (f_lo to f_hi, uniform) are mapped onto the upper half of the unit circle,
//! angle theta = 2 pi (f - f_shift) dt in (0, pi), with the arc extended by `edge_margin` of
//! the band's width B = f_hi - f_lo beyond each edge:
//!
//! f_shift = max(0, f_lo - margin B), dt = 1 / (2 (f_hi + margin B - f_shift)).
//!
//! - Real coefficients make the model conjugate-symmetric about theta = 0: for a band from
//!   near 0 Hz (f_shift = 0) that is the physical H(-w) = conj H(w) and the roots come in the
//!   physical conjugate pairs; for a zoom band the mirror image of a pole sits below f_shift,
//!   outside the data, and is dropped with the other roots outside the arc (arg z >= 0).
//! - No aliasing: every frequency from f_shift to f_hi + margin B has one angle in (0, pi), so
//!   a pole in the band is found at its own frequency and never folded onto another.
//! - The margin keeps the band's edge lines off theta = 0 and pi, where a real-coefficient
//!   model is forced real while the data are not (a mode near the edge would otherwise meet its
//!   own mirror image), and mapping the band onto most of the half circle, not onto the arc
//!   f_lo / f_hi .. 1 of the unshifted basis, keeps the basis z^r well conditioned for zoom
//!   bands (the Gram matrix of z^r, r <= 40, on the arc from 0.5 pi to pi has a condition
//!   number beyond 1e16; on 0.09 pi to 0.91 pi it is near 1e9, and its pseudo-inverse below
//!   handles the rest).
//!
//! # Scaling and weights
//!
//! Each input's column is scaled to unit RMS over the band's lines and outputs, then each
//! output's row to unit RMS over lines and inputs (a right or left diagonal scaling keeps the
//! matrix-fraction form and the poles; the participation vectors are scaled back). So no
//! output and no reference outweighs another by its units or its location, and an output whose
//! noise is a fixed share of its size weighs by its signal-to-noise ratio (the weight
//! 1 / RMS is the maximum-likelihood weight of a noise proportional to each record's level).
//! Every line weighs the same: without coherence or noise estimates there is no better
//! weight, and the uniform weight makes the sums below Toeplitz.
//!
//! # The reduced normal equations
//!
//! With X_o (lines x (p+1)) the basis [z_k^0 .. z_k^p] and Y_o (lines x (p+1)m) the products
//! -[z_k^r h_o(w_k)], the real-part normal matrices are R = Re(X^H X) ((p+1) x (p+1), the same
//! for every output once the data are scaled), S_o = Re(X^H Y_o) ((p+1) x (p+1)m) and
//! T_o = Re(Y_o^H Y_o) ((p+1)m x (p+1)m); all three are Toeplitz in the order index, so every
//! order's matrices are leading blocks of sums z_k^d for lags d <= p_max, computed once
//! (Eqs. 5-6). Eliminating the numerators leaves (Eq. 7)
//!
//! M = sum_o (T_o - S_o^T R^+ S_o)   ((p+1)m x (p+1)m, up to PolyMAX's factor 2),
//!
//! with R^+ the pseudo-inverse of R (eigenvalues below 1e-12 of the largest dropped: numerator
//! directions that have no energy on the band are not fitted), and with alpha_p = I the
//! denominator is alpha_(0..p-1) = -M_aa^-1 M_ab (Eq. 9), M_aa the leading pm x pm block.
//!
//! M_aa is singular when the data are noise-free and the order exceeds what they hold (every
//! A_true(z) Q(z) then fits exactly), so it is solved by Cholesky with a ridge of 1e-14 of its
//! largest diagonal entry, the rounding level of its sums: that picks the smallest-coefficient
//! member of the exact family, and leaves an order the data determine unchanged (its smallest
//! eigenvalue is the noise level, many orders above). A ridge ten times larger is tried when
//! rounding has made the matrix indefinite, up to 1e-9; beyond that the order is refused
//! ([`IdentificationError::IllConditioned`]).
//!
//! # Sanathanan-Koerner reweighting
//!
//! The linearised equation error b_o - h_o A weighs each line by |A(z_k)|^2, which is small
//! near the poles, where the data say most about them, and whose noise term pulls the roots
//! towards the unit circle: the plain estimate's damping comes out low under noise. One
//! Sanathanan-Koerner iteration (Sanathanan and Koerner, IEEE Trans. Automatic Control 8,
//! 1963) solves the order again with each line weighted by |A_prev(z_k)^-1|_F^2, the previous
//! estimate's denominator, mean 1 (a scalar weight a line keeps the sums Toeplitz; the
//! Frobenius norm of the inverse is the matrix form of 1 / |A|^2). Measured in
//! `tests/identification.rs` (5-mass chain, 1 % noise, no refinement): the damping's mean
//! relative error falls from 16 % to 9 % with one iteration, and a second changes it by
//! under 1 %, so one is the default. The final pole refinement ([`super::refine`]) removes the
//! rest of the bias; the iteration matters for the diagram and for the refinement's start.
//!
//! # Poles and participation vectors
//!
//! The roots of det A(z) are the eigenvalues of the (pm x pm) companion matrix whose first
//! block rows shift (I on the block superdiagonal) and whose last block row is
//! [-alpha_0^T .. -alpha_(p-1)^T] (Eq. 13): its eigenvectors are [l; z l; ..; z^(p-1) l] with
//! l^T A(z) = 0, and l is the pole's participation vector (the residue is psi l^T). The
//! eigenvalues come from faer; each l is the null vector of A(z)^T (the right singular vector
//! of its smallest singular value), which costs an m x m SVD instead of the companion's
//! eigenvectors. Poles are kept when arg z < 0, i.e. with frequencies in the arc
//! (f_shift, f_hi + margin B), one of each conjugate pair.

use std::f64::consts::PI;

use faer::linalg::matmul::matmul;
use faer::prelude::Solve;
use faer::{Accum, Mat, Par, Side};
use nalgebra::{Complex, DMatrix};

use super::IdentificationError;
use super::frf_set::{Band, BandData, FrfSet, band_data, record_scales};
use super::linalg::{complex_svd, hermitian_eigenvalues};

/// Parameters of [`plscf`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlscfParams {
    /// The lowest polynomial order p computed. Default 1: the diagram starts where the first
    /// mode can appear (m poles an order, m inputs).
    pub min_order: usize,
    /// The highest polynomial order p. Each order has p x m poles (conjugates included), so
    /// p x m / 2 modes at most. Default 40: with one reference that is 20 pole pairs, room for
    /// the handful of modes a band usually holds and as many mathematical poles to take up
    /// noise and out-of-band modes (over-modelling is what makes physical poles stabilise);
    /// more references need fewer orders.
    pub max_order: usize,
    /// How far the z-domain arc extends beyond each band edge, as a fraction of the band's
    /// width (see the module notes). Default 0.1: the edge lines then sit at 0.083 pi and
    /// 0.917 pi, far enough from the points where the model is forced real, and the arc the
    /// data cover (83 % of the half circle) keeps the basis conditioned for orders to 60.
    pub edge_margin: f64,
    /// Sanathanan-Koerner iterations at each order (module notes): 0 is the plain
    /// least-squares PolyMAX estimate. Default 1: it halves the damping bias under noise, and
    /// a second iteration gains under 1 % for twice the cost. At most 10.
    pub reweighting_iterations: usize,
}

impl Default for PlscfParams {
    fn default() -> Self {
        Self {
            min_order: 1,
            max_order: 40,
            edge_margin: 0.1,
            reweighting_iterations: 1,
        }
    }
}

/// A pole of the pLSCF model.
#[derive(Debug, Clone, PartialEq)]
pub struct EstimatedPole {
    /// The pole s, rad/s: Re s = -zeta w_n, Im s = w_n sqrt(1 - zeta^2) > 0.
    pub s: Complex<f64>,
    /// Undamped natural frequency |s| / (2 pi), Hz.
    pub freq_hz: f64,
    /// Damping ratio -Re(s) / |s| (negative for a growing pole).
    pub damping_ratio: f64,
    /// The participation vector l (one entry an input, l^T A(z) = 0): unit 2-norm, its
    /// largest entry real and positive, in the inputs' own units (the scaling undone).
    pub participation: Vec<Complex<f64>>,
}

impl EstimatedPole {
    /// The frequency and damping ratio of `s`.
    pub fn from_s(s: Complex<f64>, participation: Vec<Complex<f64>>) -> Self {
        let w = s.norm();
        Self {
            s,
            freq_hz: w / (2.0 * PI),
            damping_ratio: if w > 0.0 { -s.re / w } else { 0.0 },
            participation,
        }
    }
}

/// The poles of one model order.
#[derive(Debug, Clone, PartialEq)]
pub struct OrderPoles {
    /// The polynomial order p.
    pub order: usize,
    /// Its poles with arg z < 0 (one of each conjugate pair), every damping, ascending in
    /// frequency.
    pub poles: Vec<EstimatedPole>,
    /// The ridge the denominator's normal equations needed, relative to their largest
    /// diagonal entry (1e-14 unless rounding made them indefinite).
    pub ridge: f64,
}

/// The estimator's output: every order's poles and the mapping they were found with.
#[derive(Debug, Clone, PartialEq)]
pub struct PlscfEstimate {
    /// The z-domain sampling interval dt, s.
    pub dt_s: f64,
    /// The frequency mapped to z = 1, Hz.
    pub shift_hz: f64,
    /// The band's first line in the set.
    pub first_line: usize,
    /// The band's lines.
    pub lines: usize,
    /// The band's lowest and highest line, Hz.
    pub band_hz: (f64, f64),
    /// Each order's poles, ascending in order from `min_order` to `max_order`.
    pub orders: Vec<OrderPoles>,
}

/// The lines order p needs with `outputs` outputs and `inputs` inputs: as many real
/// equations (2 a line and FRF) as real unknowns (p + 1 numerator coefficients a FRF and
/// p m^2 denominator coefficients), N >= ((p + 1) l + p m) / (2 l), rounded up.
pub fn required_lines(order: usize, outputs: usize, inputs: usize) -> usize {
    let l = outputs.max(1);
    ((order + 1) * l + order * inputs).div_ceil(2 * l)
}

/// Eigenvalues of R below this share of its largest are dropped from its pseudo-inverse: the
/// rounding of R's sums (about N eps relative, N lines) is below 1e-12 for N up to 4000.
const GRAM_RCOND: f64 = 1e-12;

/// The first ridge tried on M_aa, relative to its largest diagonal entry (module notes).
const RIDGE_FIRST: f64 = 1e-14;

/// The largest ridge tried: beyond it the ridge, not the data, would set the poles of an order
/// that noise of 1e-4 of the records' RMS already determines (noise contributes its square,
/// 1e-8, to M's eigenvalues).
const RIDGE_MAX: f64 = 1e-9;

/// Inputs whose Gram matrix has a reciprocal condition below this are dependent: records that
/// differ by less than 1e-5 relative (a ratio of 1e-10) are one input as far as a fit goes.
const INPUT_RCOND: f64 = 1e-10;

/// The pLSCF poles of `frf` in `band` at every order from `params.min_order` to
/// `params.max_order` (module notes). The band's lines must be uniform, finite, no record
/// zero throughout, and at least [`required_lines`] of the highest order.
pub fn plscf(
    frf: &FrfSet,
    band: Band,
    params: &PlscfParams,
) -> Result<PlscfEstimate, IdentificationError> {
    if params.max_order == 0 {
        return Err(IdentificationError::InvalidParameter {
            name: "PlscfParams::max_order",
            value: 0.0,
            allowed: "at least 1",
        });
    }
    if params.min_order == 0 || params.min_order > params.max_order {
        return Err(IdentificationError::InvalidParameter {
            name: "PlscfParams::min_order",
            value: params.min_order as f64,
            allowed: "from 1 to PlscfParams::max_order",
        });
    }
    if params.reweighting_iterations > 10 {
        return Err(IdentificationError::InvalidParameter {
            name: "PlscfParams::reweighting_iterations",
            value: params.reweighting_iterations as f64,
            allowed: "from 0 to 10 (one iteration takes most of the gain)",
        });
    }
    if !(0.0..=10.0).contains(&params.edge_margin) {
        return Err(IdentificationError::InvalidParameter {
            name: "PlscfParams::edge_margin",
            value: params.edge_margin,
            allowed: "from 0 to 10 (a share of the band's width)",
        });
    }
    let bd = band_data(frf, band)?;
    let (l, m, n_lines) = (bd.outputs, bd.inputs, bd.lines());
    let required = required_lines(params.max_order, l, m);
    if n_lines < required {
        return Err(IdentificationError::TooFewLines {
            lines: n_lines,
            required,
            what: "pLSCF",
            order: params.max_order,
            outputs: l,
            inputs: m,
        });
    }
    let scaled = Scaled::new(&bd);
    check_inputs(&scaled)?;

    let f_lo = bd.freqs_hz[0];
    let f_hi = bd.freqs_hz[n_lines - 1];
    let width = f_hi - f_lo;
    let shift_hz = (f_lo - params.edge_margin * width).max(0.0);
    let dt_s = 0.5 / (f_hi + params.edge_margin * width - shift_hz);
    let theta: Vec<f64> = bd
        .freqs_hz
        .iter()
        .map(|f| 2.0 * PI * (f - shift_hz) * dt_s)
        .collect();
    let powers = Powers::new(&theta, params.max_order);
    let sums = Sums::new(&scaled, &powers, None, params.max_order);

    let mut orders = Vec::with_capacity(params.max_order + 1 - params.min_order);
    for p in params.min_order..=params.max_order {
        let (mut alpha, mut ridge) = denominator(&sums, p)?;
        for _ in 0..params.reweighting_iterations {
            let w = sk_weights(&alpha, p, m, &powers);
            (alpha, ridge) = denominator(&Sums::new(&scaled, &powers, Some(&w), p), p)?;
        }
        let poles = poles_of(&alpha, p, m, dt_s, shift_hz, &scaled.input_scale)?;
        orders.push(OrderPoles {
            order: p,
            poles,
            ridge,
        });
    }
    Ok(PlscfEstimate {
        dt_s,
        shift_hz,
        first_line: bd.first_line,
        lines: n_lines,
        band_hz: (f_lo, f_hi),
        orders,
    })
}

/// The band's data scaled: inputs to unit RMS, then outputs.
struct Scaled {
    lines: usize,
    outputs: usize,
    inputs: usize,
    /// Line-major as in [`FrfSet`].
    data: Vec<Complex<f64>>,
    /// Each input's scale d_j (the data were divided by it).
    input_scale: Vec<f64>,
}

impl Scaled {
    fn new(bd: &BandData<'_>) -> Self {
        let (n, l, m) = (bd.lines(), bd.outputs, bd.inputs);
        let (input_scale, output_scale) = record_scales(bd);
        let data: Vec<Complex<f64>> = bd
            .data
            .iter()
            .enumerate()
            .map(|(idx, v)| v / (input_scale[idx % m] * output_scale[(idx / m) % l]))
            .collect();
        Self {
            lines: n,
            outputs: l,
            inputs: m,
            data,
            input_scale,
        }
    }

    fn at(&self, k: usize, o: usize, j: usize) -> Complex<f64> {
        self.data[(k * self.outputs + o) * self.inputs + j]
    }
}

/// Refuses inputs whose Gram matrix sum_k H_k^H H_k is singular to working precision.
fn check_inputs(d: &Scaled) -> Result<(), IdentificationError> {
    let m = d.inputs;
    if m < 2 {
        return Ok(());
    }
    let gram = DMatrix::<Complex<f64>>::from_fn(m, m, |i, j| {
        (0..d.lines)
            .flat_map(|k| (0..d.outputs).map(move |o| (k, o)))
            .map(|(k, o)| d.at(k, o, i).conj() * d.at(k, o, j))
            .sum()
    });
    let ev = hermitian_eigenvalues(&gram).ok_or(IdentificationError::NoConvergence {
        what: "eigenvalues of the inputs' Gram matrix",
        order: 0,
    })?;
    let max = ev.iter().copied().fold(0.0, f64::max);
    let min = ev.iter().copied().fold(f64::INFINITY, f64::min);
    let ratio = if max > 0.0 { min / max } else { 0.0 };
    if ratio.is_nan() || ratio < INPUT_RCOND {
        return Err(IdentificationError::DependentInputs {
            reciprocal_condition: ratio,
            min_allowed: INPUT_RCOND,
        });
    }
    Ok(())
}

/// z_k^d for every line k and lag d from 0 to p_max, row-major by line.
struct Powers {
    np: usize,
    z: Vec<Complex<f64>>,
}

impl Powers {
    fn new(theta: &[f64], max_order: usize) -> Self {
        let np = max_order + 1;
        let mut z = Vec::with_capacity(theta.len() * np);
        for &th in theta {
            for d in 0..np {
                let (sin, cos) = (d as f64 * th).sin_cos();
                z.push(Complex::new(cos, -sin));
            }
        }
        Self { np, z }
    }

    /// z_k^0 .. z_k^p_max of line k.
    fn line(&self, k: usize) -> &[Complex<f64>] {
        &self.z[k * self.np..(k + 1) * self.np]
    }
}

/// The Toeplitz sums over the band's lines, each line weighted, for lags 0 to p.
struct Sums {
    outputs: usize,
    inputs: usize,
    /// r[d] = sum_k w_k cos(d theta_k) = Re sum_k w_k z_k^d.
    r: Vec<f64>,
    /// g_plus[(o m + j)(p + 1) + d] = sum_k w_k h_okj z_k^d.
    g_plus: Vec<Complex<f64>>,
    /// g_minus[...] = sum_k w_k h_okj conj(z_k)^d.
    g_minus: Vec<Complex<f64>>,
    /// t[(i m + j)(p + 1) + d] = sum_o sum_k w_k conj(h_oki) h_okj z_k^d.
    t: Vec<Complex<f64>>,
    max_order: usize,
}

impl Sums {
    /// The sums to lag `max_order` with line weights `weights` (None: all 1).
    fn new(d: &Scaled, powers: &Powers, weights: Option<&[f64]>, max_order: usize) -> Self {
        let (l, m) = (d.outputs, d.inputs);
        let np = max_order + 1;
        let mut r = vec![0.0; np];
        let mut g_plus = vec![Complex::new(0.0, 0.0); l * m * np];
        let mut g_minus = g_plus.clone();
        let mut t = vec![Complex::new(0.0, 0.0); m * m * np];
        let mut q = vec![Complex::new(0.0, 0.0); m * m];
        for k in 0..d.lines {
            let wk = weights.map_or(1.0, |w| w[k]);
            let zd = &powers.line(k)[..np];
            for (dd, z) in zd.iter().enumerate() {
                r[dd] += wk * z.re;
            }
            for o in 0..l {
                for j in 0..m {
                    let h = d.at(k, o, j) * wk;
                    let base = (o * m + j) * np;
                    for (dd, z) in zd.iter().enumerate() {
                        g_plus[base + dd] += h * z;
                        g_minus[base + dd] += h * z.conj();
                    }
                }
            }
            q.iter_mut().for_each(|x| *x = Complex::new(0.0, 0.0));
            for o in 0..l {
                for i in 0..m {
                    let hi = d.at(k, o, i).conj() * wk;
                    for j in 0..m {
                        q[i * m + j] += hi * d.at(k, o, j);
                    }
                }
            }
            for (ij, qv) in q.iter().enumerate() {
                let base = ij * np;
                for (dd, z) in zd.iter().enumerate() {
                    t[base + dd] += qv * z;
                }
            }
        }
        Self {
            outputs: l,
            inputs: m,
            r,
            g_plus,
            g_minus,
            t,
            max_order,
        }
    }

    /// sum_k h_okj z_k^lag for any lag in -P..=P.
    fn g(&self, o: usize, j: usize, lag: isize) -> Complex<f64> {
        let base = (o * self.inputs + j) * (self.max_order + 1);
        if lag >= 0 {
            self.g_plus[base + lag as usize]
        } else {
            self.g_minus[base + (-lag) as usize]
        }
    }

    /// Re sum_o sum_k conj(h_oki) h_okj z_k^lag for any lag in -P..=P.
    fn t_re(&self, i: usize, j: usize, lag: isize) -> f64 {
        let np = self.max_order + 1;
        let m = self.inputs;
        if lag >= 0 {
            self.t[(i * m + j) * np + lag as usize].re
        } else {
            // sum conj(h_i) h_j conj(z)^d = conj(sum conj(h_j) h_i z^d).
            self.t[(j * m + i) * np + (-lag) as usize].re
        }
    }
}

/// The denominator coefficients of order `p`, ((p+1) m x m, alpha_p = I last), and the
/// ridge its normal equations needed.
fn denominator(sums: &Sums, p: usize) -> Result<(Mat<f64>, f64), IdentificationError> {
    let (l, m) = (sums.outputs, sums.inputs);
    let np = p + 1;
    let nm = np * m;
    // R^+ = U diag(1 / lambda) U^T over the kept eigenvalues, as P^T P with P = diag(lambda^-1/2) U^T.
    let r = Mat::<f64>::from_fn(np, np, |a, b| sums.r[a.abs_diff(b)]);
    let evd =
        r.self_adjoint_eigen(Side::Lower)
            .map_err(|_| IdentificationError::NoConvergence {
                what: "eigen-decomposition of the basis Gram matrix",
                order: p,
            })?;
    let lambda: Vec<f64> = (0..np).map(|i| evd.S()[i]).collect();
    let lmax = lambda.iter().copied().fold(0.0, f64::max);
    let kept: Vec<usize> = (0..np).filter(|&i| lambda[i] > GRAM_RCOND * lmax).collect();
    let u = evd.U();
    let proj = Mat::<f64>::from_fn(kept.len(), np, |a, b| {
        u[(b, kept[a])] / lambda[kept[a]].sqrt()
    });
    // T summed over outputs.
    let mut big_m = Mat::<f64>::from_fn(nm, nm, |a, b| {
        let (ra, ia) = (a / m, a % m);
        let (rb, ib) = (b / m, b % m);
        sums.t_re(ia, ib, rb as isize - ra as isize)
    });
    // M -= sum_o (P S_o)^T (P S_o).
    let mut s = Mat::<f64>::zeros(np, nm);
    let mut w = Mat::<f64>::zeros(kept.len(), nm);
    for o in 0..l {
        for a in 0..np {
            for b in 0..nm {
                let (rb, jb) = (b / m, b % m);
                s[(a, b)] = -sums.g(o, jb, rb as isize - a as isize).re;
            }
        }
        matmul(
            w.as_mut(),
            Accum::Replace,
            proj.as_ref(),
            s.as_ref(),
            1.0,
            Par::Seq,
        );
        matmul(
            big_m.as_mut(),
            Accum::Add,
            w.transpose(),
            w.as_ref(),
            -1.0,
            Par::Seq,
        );
    }
    let pm = p * m;
    let maa = big_m.submatrix(0, 0, pm, pm).to_owned();
    let mab = big_m.submatrix(0, pm, pm, m).to_owned();
    let (sol, ridge) = solve_ridged(&maa, &mab, p)?;
    let mut alpha = Mat::<f64>::zeros(nm, m);
    for a in 0..pm {
        for b in 0..m {
            alpha[(a, b)] = -sol[(a, b)];
        }
    }
    for b in 0..m {
        alpha[(pm + b, b)] = 1.0;
    }
    Ok((alpha, ridge))
}

/// Solves a (symmetric positive semi-definite) `a x = b` by Cholesky with the smallest ridge
/// from [`RIDGE_FIRST`] up to [`RIDGE_MAX`] that factorises, and returns x and the ridge.
fn solve_ridged(
    a: &Mat<f64>,
    b: &Mat<f64>,
    order: usize,
) -> Result<(Mat<f64>, f64), IdentificationError> {
    let n = a.nrows();
    let dmax = (0..n).map(|i| a[(i, i)]).fold(0.0, f64::max);
    let finite = (0..n).all(|i| (0..n).all(|j| a[(i, j)].is_finite()))
        && (0..n).all(|i| (0..b.ncols()).all(|j| b[(i, j)].is_finite()));
    if !finite || dmax <= 0.0 || !dmax.is_finite() {
        return Err(IdentificationError::IllConditioned {
            order,
            reciprocal_condition: f64::NAN,
            min_allowed: RIDGE_MAX,
        });
    }
    let mut ridge = RIDGE_FIRST;
    while ridge <= RIDGE_MAX * (1.0 + 1e-9) {
        let mut ar = a.clone();
        for i in 0..n {
            ar[(i, i)] += ridge * dmax;
        }
        if let Ok(llt) = ar.llt(Side::Lower) {
            let x = llt.solve(b);
            if (0..n).all(|i| (0..b.ncols()).all(|j| x[(i, j)].is_finite())) {
                return Ok((x, ridge));
            }
        }
        ridge *= 10.0;
    }
    Err(IdentificationError::IllConditioned {
        order,
        reciprocal_condition: 0.0,
        min_allowed: RIDGE_MAX,
    })
}

/// The Sanathanan-Koerner weights of the denominator `alpha` of order `p`: at each line,
/// |A(z_k)^-1|_F^2, scaled to mean 1 (module notes).
fn sk_weights(alpha: &Mat<f64>, p: usize, m: usize, powers: &Powers) -> Vec<f64> {
    let n = powers.z.len() / powers.np;
    let mut w: Vec<f64> = (0..n)
        .map(|k| {
            let zd = powers.line(k);
            let a = DMatrix::<Complex<f64>>::from_fn(m, m, |i, j| {
                (0..=p).map(|r| zd[r] * alpha[(r * m + i, j)]).sum()
            });
            match a.try_inverse() {
                Some(inv) => inv.iter().map(|x| x.norm_sqr()).sum::<f64>(),
                None => f64::INFINITY,
            }
        })
        .collect();
    // A line where A(z) is singular (a pole exactly on the unit circle) takes the largest
    // finite weight: SK's weight there is unbounded, and one line must not hold the fit.
    let max_finite = w
        .iter()
        .copied()
        .filter(|x| x.is_finite())
        .fold(0.0, f64::max);
    for x in &mut w {
        if !x.is_finite() {
            *x = max_finite;
        }
    }
    let mean = w.iter().sum::<f64>() / n as f64;
    if mean > 0.0 && mean.is_finite() {
        w.iter_mut().for_each(|x| *x /= mean);
    } else {
        w.iter_mut().for_each(|x| *x = 1.0);
    }
    w
}

/// The poles of the denominator `alpha` of order `p` with arg z < 0, and their participation
/// vectors (scaled back by the inputs' scales `input_scale`), ascending in frequency.
fn poles_of(
    alpha: &Mat<f64>,
    p: usize,
    m: usize,
    dt_s: f64,
    shift_hz: f64,
    input_scale: &[f64],
) -> Result<Vec<EstimatedPole>, IdentificationError> {
    let pm = p * m;
    let mut c = Mat::<f64>::zeros(pm, pm);
    for blk in 0..p.saturating_sub(1) {
        for i in 0..m {
            c[(blk * m + i, (blk + 1) * m + i)] = 1.0;
        }
    }
    for r in 0..p {
        for i in 0..m {
            for j in 0..m {
                // -alpha_r^T: entry (i, j) of the last block row's r-th block is -alpha_r[j, i].
                c[((p - 1) * m + i, r * m + j)] = -alpha[(r * m + j, i)];
            }
        }
    }
    let z = c
        .eigenvalues()
        .map_err(|_| IdentificationError::NoConvergence {
            what: "eigenvalues of the companion matrix",
            order: p,
        })?;
    let w_shift = 2.0 * PI * shift_hz;
    let mut poles: Vec<EstimatedPole> = z
        .iter()
        .filter(|z| z.im < 0.0 && z.norm() > 0.0 && z.re.is_finite() && z.im.is_finite())
        .map(|&z| {
            let s = -z.ln() / dt_s + Complex::new(0.0, w_shift);
            let participation = participation(alpha, p, m, z, input_scale);
            EstimatedPole::from_s(s, participation)
        })
        .collect();
    poles.sort_by(|a, b| a.freq_hz.total_cmp(&b.freq_hz));
    Ok(poles)
}

/// The null vector l of A(z)^T (l^T A(z) = 0), scaled back to the inputs' units, unit norm,
/// its largest entry real and positive.
fn participation(
    alpha: &Mat<f64>,
    p: usize,
    m: usize,
    z: Complex<f64>,
    input_scale: &[f64],
) -> Vec<Complex<f64>> {
    if m == 1 {
        return vec![Complex::new(1.0, 0.0)];
    }
    // Horner: A(z) = (..(alpha_p z + alpha_(p-1)) z + ..) z + alpha_0.
    let mut a = DMatrix::<Complex<f64>>::zeros(m, m);
    for r in (0..=p).rev() {
        a *= z;
        for i in 0..m {
            for j in 0..m {
                a[(i, j)] += alpha[(r * m + i, j)];
            }
        }
    }
    // l^T A = 0: l is the right singular vector of A^T for its smallest singular value.
    let Some(svd) = complex_svd(&a.transpose()) else {
        return vec![Complex::new(f64::NAN, 0.0); m];
    };
    let last = svd.s.len() - 1;
    let l: Vec<Complex<f64>> = (0..m).map(|j| svd.v[(j, last)] * input_scale[j]).collect();
    normalise(l)
}

/// Unit 2-norm, the largest entry real and positive.
pub(crate) fn normalise(v: Vec<Complex<f64>>) -> Vec<Complex<f64>> {
    let norm = v.iter().map(|x| x.norm_sqr()).sum::<f64>().sqrt();
    let big = v.iter().copied().fold(Complex::new(0.0, 0.0), |a, b| {
        if b.norm() > a.norm() { b } else { a }
    });
    if norm == 0.0 || big.norm() == 0.0 {
        return v;
    }
    let rot = big.conj() / big.norm() / norm;
    v.into_iter().map(|x| x * rot).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The count rule: one output and one input at order 1 need 2 lines (4 real equations for
    /// 2 numerator and 1 denominator unknowns would allow 1.5).
    #[test]
    fn required_lines_counts_real_unknowns() {
        assert_eq!(required_lines(1, 1, 1), 2);
        // 40 orders, 9 outputs, 1 input: (41 * 9 + 40) / 18 = 22.7 -> 23.
        assert_eq!(required_lines(40, 9, 1), 23);
        // 60 orders, 3 x 3: (61 * 3 + 180) / 6 = 60.5 -> 61.
        assert_eq!(required_lines(60, 3, 3), 61);
    }

    /// A matrix that is indefinite beyond the largest ridge is refused, not solved.
    #[test]
    fn indefinite_normal_equations_are_refused() {
        let a = Mat::<f64>::from_fn(2, 2, |i, j| if i == j { [1.0, -1.0][i] } else { 0.0 });
        let b = Mat::<f64>::from_fn(2, 1, |_, _| 1.0);
        assert!(matches!(
            solve_ridged(&a, &b, 3),
            Err(IdentificationError::IllConditioned { order: 3, .. })
        ));
        let nan = Mat::<f64>::from_fn(2, 2, |_, _| f64::NAN);
        assert!(matches!(
            solve_ridged(&nan, &b, 1),
            Err(IdentificationError::IllConditioned { .. })
        ));
    }
}
