//! Least-squares frequency-domain (LSFD) residues, residual terms and mode shapes for given
//! poles, and the FRFs they synthesise.
//!
//! # The model (receptance)
//!
//! Every FRF H_oj (output o, input j) is fitted on the band's lines by
//!
//! H_oj(w) = sum_r [ R_roj / (i w - s_r) + conj(R_roj) / (i w - conj(s_r)) ]
//!           + LR_oj / (i w)^2 + UR_oj,
//!
//! with complex residues R_roj (FRF units times rad/s) and real residual terms: the lower
//! residual LR_oj / (i w)^2 = -LR_oj / w^2 (FRF units times (rad/s)^2) stands for the modes
//! below the band (their mass-like, inertia-controlled tail), the upper residual UR_oj (FRF
//! units) for the modes above it (their stiffness-like, static tail). Both are real, as those
//! tails of a lightly damped structure are; the stacking below, real and imaginary parts of
//! every line as two real equations with Re R, Im R, LR, UR as real unknowns, keeps them so.
//! This is the receptance form: for mobility or accelerance data the residual terms would be
//! other powers of i w, so the harness converts to receptance first.
//!
//! The design matrix (2 N x (2 n_modes + residual terms)) is the same for every FRF, so one
//! SVD (faer, columns scaled to unit norm) solves all outputs and inputs at once; its
//! condition number is reported, since two poles much closer than their half-power
//! bandwidths make the columns nearly dependent and the residues uncertain.
//!
//! # Shapes
//!
//! Each mode's residue matrix R_r (outputs x inputs) is psi_r l_r^T for a single mode: its
//! dominant left singular vector is the mode shape, its dominant right singular vector the
//! participation, and the ratio of its second singular value to its first says whether it is
//! rank one (`None` with one input, where the matrix is a column). The shape is reported as
//! psi = sigma_1 u_1 (so that R ~ psi l^T, see [`ModeShape`]) and normalised by
//! [`super::shape::normalise_shape`], with MPC and MPD.

use std::f64::consts::PI;

use faer::Mat;
use nalgebra::{Complex, DMatrix};

use super::IdentificationError;
use super::frf_set::{Band, BandData, FrfSet, band_data};
use super::linalg::{ComplexSvd, complex_svd};
use super::refine::{PoleRefinement, refine};
use super::shape::{mpc, mpd_deg, normalise_shape};

/// Which residual terms [`lsfd`] fits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LsfdParams {
    /// Fit the lower residual LR / (i w)^2. Default true: a band rarely starts below the first
    /// mode's influence, and a missing residual biases the residues of the low modes.
    pub lower_residual: bool,
    /// Fit the upper residual UR. Default true: the modes above a band always add a static
    /// tail to its FRFs.
    pub upper_residual: bool,
    /// Refine the poles by the output-error fit of [`super::refine`] before the residues are
    /// computed. Default true: the pLSCF poles carry the linearised estimator's bias under
    /// noise (damping low by several % for the weaker modes at 1 % noise, this module's tests),
    /// which the output-error fit, the maximum-likelihood estimate for white noise, removes.
    pub refine_poles: bool,
    /// The most Levenberg-Marquardt iterations of the refinement. Default 30: it converges in
    /// 3 to 10 from pLSCF poles in this module's tests.
    pub max_refine_iterations: usize,
}

impl Default for LsfdParams {
    fn default() -> Self {
        Self {
            lower_residual: true,
            upper_residual: true,
            refine_poles: true,
            max_refine_iterations: 30,
        }
    }
}

/// A mode's shape from its residue matrix.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeShape {
    /// psi = sigma_1 u_1: the dominant left singular vector of the residue matrix (one entry
    /// an output) times the first singular value, its phase as the SVD gives it; with the
    /// participation l below, R ~ psi l^T (FRF units times rad/s).
    pub raw: Vec<Complex<f64>>,
    /// l = conj(v_1), the dominant right singular vector conjugated (one entry an input, unit
    /// norm), so that R ~ psi l^T.
    pub participation: Vec<Complex<f64>>,
    /// psi rotated to maximise its real part, its largest entry of magnitude 1 with a positive
    /// real part.
    pub complex: Vec<Complex<f64>>,
    /// The real part of `complex`, its largest entry +1.
    pub real: Vec<f64>,
    /// Modal phase collinearity of psi, in [0, 1] (1: a real mode).
    pub mpc: f64,
    /// Mean phase deviation of psi, degrees (0: a real mode).
    pub mpd_deg: f64,
    /// sigma_2 / sigma_1 of the residue matrix; None with one input.
    pub singular_value_ratio: Option<f64>,
    /// The residue matrix's first two singular values (the second 0 with one input), FRF
    /// units times rad/s.
    pub singular_values: (f64, f64),
    /// The Frobenius norm the residue matrix's noise is expected to have, from the LSFD fit's
    /// residual (each FRF's noise variance times diag (P^T P)^-1): a rank-one residue plus
    /// this noise has a second singular value below it.
    pub residue_noise: f64,
}

/// The LSFD model.
#[derive(Debug, Clone, PartialEq)]
pub struct ModalModel {
    /// The poles, rad/s: as given, or as refined when [`LsfdParams::refine_poles`] is set and
    /// the refinement was accepted.
    pub poles: Vec<Complex<f64>>,
    /// The refinement of the poles, when asked for.
    pub refinement: Option<PoleRefinement>,
    /// Each pole's residue matrix (outputs x inputs), FRF units times rad/s.
    pub residues: Vec<DMatrix<Complex<f64>>>,
    /// LR (outputs x inputs), FRF units times (rad/s)^2; zero when not fitted.
    pub lower_residual: DMatrix<f64>,
    /// UR (outputs x inputs), FRF units; zero when not fitted.
    pub upper_residual: DMatrix<f64>,
    /// Each pole's shape.
    pub shapes: Vec<ModeShape>,
    /// The condition number of the column-scaled design matrix.
    pub condition: f64,
    /// The band's lowest and highest line, Hz.
    pub band_hz: (f64, f64),
}

impl ModalModel {
    /// The model's FRF matrix (outputs x inputs) at `freq_hz` (> 0 when LR is fitted).
    pub fn frf_at(&self, freq_hz: f64) -> DMatrix<Complex<f64>> {
        let w = 2.0 * PI * freq_hz;
        let iw = Complex::new(0.0, w);
        let (l, m) = self.lower_residual.shape();
        DMatrix::from_fn(l, m, |o, j| {
            let mut h: Complex<f64> = self
                .poles
                .iter()
                .zip(&self.residues)
                .map(|(s, r)| r[(o, j)] / (iw - s) + r[(o, j)].conj() / (iw - s.conj()))
                .sum();
            if self.lower_residual[(o, j)] != 0.0 {
                h -= self.lower_residual[(o, j)] / (w * w);
            }
            h + self.upper_residual[(o, j)]
        })
    }

    /// The model's FRFs at `freqs_hz`, as an [`FrfSet`].
    pub fn synthesise(&self, freqs_hz: &[f64]) -> Result<FrfSet, IdentificationError> {
        let (l, m) = self.lower_residual.shape();
        FrfSet::from_matrices(freqs_hz.to_vec(), l, m, |_, f| self.frf_at(f))
    }

    /// FRAC of each measured FRF against the model's over the band's lines (outputs x inputs,
    /// [`crate::frf::frac`]).
    pub fn frac(&self, frf: &FrfSet, band: Band) -> Result<DMatrix<f64>, IdentificationError> {
        let bd = band_data(frf, band)?;
        let (l, m) = (bd.outputs, bd.inputs);
        if (l, m) != self.lower_residual.shape() {
            return Err(IdentificationError::LengthMismatch {
                found: l * m,
                expected: self.lower_residual.len(),
                lines: bd.lines(),
                outputs: self.lower_residual.nrows(),
                inputs: self.lower_residual.ncols(),
            });
        }
        let model: Vec<DMatrix<Complex<f64>>> =
            bd.freqs_hz.iter().map(|&f| self.frf_at(f)).collect();
        Ok(DMatrix::from_fn(l, m, |o, j| {
            let a: Vec<Complex<f64>> = (0..bd.lines()).map(|k| bd.at(k, o, j)).collect();
            let b: Vec<Complex<f64>> = model.iter().map(|h| h[(o, j)]).collect();
            crate::frf::frac(&a, &b)
        }))
    }
}

/// The most refinement iterations allowed: Levenberg-Marquardt from pLSCF poles converges in 3
/// to 30 (this module's tests); a thousand would only be a cost, never a better minimum.
const MAX_REFINE_ITERATIONS: usize = 1000;

/// The singular values of the column-scaled design matrix below this share of the largest are
/// dropped from the solution (rounding level of a few thousand lines).
const LSFD_RCOND: f64 = 1e-13;

/// The design matrix of the model at the band's lines, columns scaled to unit norm.
pub(crate) struct Design {
    /// (2 N x unknowns): rows 2k and 2k + 1 are the real and imaginary parts at line k;
    /// columns Re R_r, Im R_r for each pole, then LR, then UR (those fitted).
    pub p: Mat<f64>,
    /// Each column's scale (the unscaled column is the scaled one divided by it).
    pub scale: Vec<f64>,
}

/// The two model columns of pole s at i w: c_a = 1/(iw - s) + 1/(iw - conj s) multiplies
/// Re R, c_b = i (1/(iw - s) - 1/(iw - conj s)) multiplies Im R.
pub(crate) fn pole_columns(iw: Complex<f64>, s: Complex<f64>) -> (Complex<f64>, Complex<f64>) {
    let a = Complex::new(1.0, 0.0) / (iw - s);
    let b = Complex::new(1.0, 0.0) / (iw - s.conj());
    (a + b, Complex::new(0.0, 1.0) * (a - b))
}

impl Design {
    pub(crate) fn new(freqs_hz: &[f64], poles: &[Complex<f64>], params: &LsfdParams) -> Self {
        let n = freqs_hz.len();
        let nr = usize::from(params.lower_residual) + usize::from(params.upper_residual);
        let nu = 2 * poles.len() + nr;
        let mut p = Mat::<f64>::zeros(2 * n, nu);
        for (k, &f) in freqs_hz.iter().enumerate() {
            let w = 2.0 * PI * f;
            let iw = Complex::new(0.0, w);
            for (r, &s) in poles.iter().enumerate() {
                let (ca, cb) = pole_columns(iw, s);
                p[(2 * k, 2 * r)] = ca.re;
                p[(2 * k + 1, 2 * r)] = ca.im;
                p[(2 * k, 2 * r + 1)] = cb.re;
                p[(2 * k + 1, 2 * r + 1)] = cb.im;
            }
            let mut c = 2 * poles.len();
            if params.lower_residual {
                p[(2 * k, c)] = -1.0 / (w * w);
                c += 1;
            }
            if params.upper_residual {
                p[(2 * k, c)] = 1.0;
            }
        }
        let scale: Vec<f64> = (0..nu)
            .map(|c| {
                let norm = (0..2 * n).map(|r| p[(r, c)].powi(2)).sum::<f64>().sqrt();
                if norm > 0.0 { 1.0 / norm } else { 1.0 }
            })
            .collect();
        for (c, sc) in scale.iter().enumerate() {
            for r in 0..2 * n {
                p[(r, c)] *= sc;
            }
        }
        Self { p, scale }
    }

    /// The least-squares solution of `y` (module notes).
    pub(crate) fn solve(&self, y: &Mat<f64>) -> Result<Solution, IdentificationError> {
        let nu = self.scale.len();
        let svd = self
            .p
            .thin_svd()
            .map_err(|_| IdentificationError::NoConvergence {
                what: "SVD of the LSFD design matrix",
                order: 0,
            })?;
        let sv: Vec<f64> = (0..nu).map(|i| svd.S()[i]).collect();
        let smax = sv.iter().copied().fold(0.0, f64::max);
        let smin = sv.iter().copied().fold(f64::INFINITY, f64::min);
        let condition = if smin > 0.0 {
            smax / smin
        } else {
            f64::INFINITY
        };
        let kept: Vec<usize> = (0..nu).filter(|&i| sv[i] > LSFD_RCOND * smax).collect();
        let u = svd.U();
        let basis = Mat::<f64>::from_fn(u.nrows(), kept.len(), |r, c| u[(r, kept[c])]);
        let uty = basis.transpose() * y;
        let v = svd.V();
        let x = Mat::<f64>::from_fn(nu, y.ncols(), |c, col| {
            kept.iter()
                .enumerate()
                .map(|(a, &i)| v[(c, i)] * uty[(a, col)] / sv[i])
                .sum::<f64>()
                * self.scale[c]
        });
        // diag (P^T P)^-1 of the unscaled columns: scale^2 sum_i v_ci^2 / s_i^2.
        let variance_factor = (0..nu)
            .map(|c| {
                kept.iter()
                    .map(|&i| (v[(c, i)] / sv[i]).powi(2))
                    .sum::<f64>()
                    * self.scale[c].powi(2)
            })
            .collect();
        Ok(Solution {
            coef: x,
            basis,
            condition,
            variance_factor,
        })
    }
}

/// A least-squares solution of the LSFD design.
pub(crate) struct Solution {
    /// The coefficients (unknowns x columns of the data), unscaled.
    pub coef: Mat<f64>,
    /// An orthonormal basis of the design's columns (its kept left singular vectors).
    pub basis: Mat<f64>,
    /// The condition number of the column-scaled design.
    pub condition: f64,
    /// Each unknown's variance for unit noise variance a real equation, diag (P^T P)^-1.
    pub variance_factor: Vec<f64>,
}

/// The band's values as real rows (2 N x outputs * inputs; column o m + j), each record
/// divided by its weight scale when `scales` = (input, output) scales are given.
pub(crate) fn data_matrix(bd: &BandData<'_>, scales: Option<(&[f64], &[f64])>) -> Mat<f64> {
    let m = bd.inputs;
    Mat::<f64>::from_fn(2 * bd.lines(), bd.outputs * m, |row, col| {
        let (o, j) = (col / m, col % m);
        let mut v = bd.at(row / 2, o, j);
        if let Some((d, c)) = scales {
            v /= d[j] * c[o];
        }
        if row % 2 == 0 { v.re } else { v.im }
    })
}

/// The LSFD residues and residual terms of `frf` in `band` for `poles` (rad/s, Im s > 0; one
/// of each conjugate pair), and the shapes (module notes). The band's lines must be above
/// 0 Hz when the lower residual is fitted, and at least n_poles + (residual terms) / 2 + 1 (as
/// many real equations as unknowns, and one line more).
pub fn lsfd(
    frf: &FrfSet,
    band: Band,
    poles: &[Complex<f64>],
    params: &LsfdParams,
) -> Result<ModalModel, IdentificationError> {
    if let Some(s) = poles
        .iter()
        .find(|s| !(s.re.is_finite() && s.im.is_finite() && s.im > 0.0))
    {
        return Err(IdentificationError::InvalidParameter {
            name: "lsfd poles (imaginary part)",
            value: if s.im.is_finite() { s.im } else { f64::NAN },
            allowed: "finite poles with Im s > 0 (one of each conjugate pair)",
        });
    }
    if params.refine_poles && !(1..=MAX_REFINE_ITERATIONS).contains(&params.max_refine_iterations) {
        return Err(IdentificationError::InvalidParameter {
            name: "LsfdParams::max_refine_iterations",
            value: params.max_refine_iterations as f64,
            allowed: "from 1 to 1000 when LsfdParams::refine_poles is set (it converges in 3 to 30)",
        });
    }
    let bd = band_data(frf, band)?;
    let (l, m, n) = (bd.outputs, bd.inputs, bd.lines());
    if params.lower_residual
        && let Some(k) = bd.freqs_hz.iter().position(|&f| f <= 0.0)
    {
        return Err(IdentificationError::ZeroFrequencyLine {
            line: bd.first_line + k,
        });
    }
    let nr = usize::from(params.lower_residual) + usize::from(params.upper_residual);
    let nu = 2 * poles.len() + nr;
    let required = nu.div_ceil(2) + 1;
    if n < required {
        return Err(IdentificationError::TooFewLines {
            lines: n,
            required,
            what: "LSFD",
            order: poles.len(),
            outputs: l,
            inputs: m,
        });
    }
    let initial: Vec<Complex<f64>> = poles.to_vec();
    let refinement = if params.refine_poles && !poles.is_empty() {
        Some(refine(&bd, &initial, params))
    } else {
        None
    };
    let poles: Vec<Complex<f64>> = match &refinement {
        Some(r) if r.accepted => r.poles.clone(),
        _ => initial,
    };
    let y = data_matrix(&bd, None);
    let design = Design::new(bd.freqs_hz, &poles, params);
    let sol = design.solve(&y)?;
    let nu = design.scale.len();
    let x = &sol.coef;
    let coef = |c: usize, o: usize, j: usize| x[(c, o * m + j)];
    // Each FRF's noise variance a real equation, from its residual: |y - P x|^2 / (2 N - nu).
    let fit = &sol.basis * (sol.basis.transpose() * &y);
    let noise_var: Vec<f64> = (0..l * m)
        .map(|col| {
            let e: f64 = (0..2 * n)
                .map(|r| (y[(r, col)] - fit[(r, col)]).powi(2))
                .sum();
            e / (2 * n).saturating_sub(nu).max(1) as f64
        })
        .collect();
    let residues: Vec<DMatrix<Complex<f64>>> = (0..poles.len())
        .map(|r| {
            DMatrix::from_fn(l, m, |o, j| {
                Complex::new(coef(2 * r, o, j), coef(2 * r + 1, o, j))
            })
        })
        .collect();
    let mut c = 2 * poles.len();
    let lower_residual = if params.lower_residual {
        c += 1;
        DMatrix::from_fn(l, m, |o, j| coef(c - 1, o, j))
    } else {
        DMatrix::zeros(l, m)
    };
    let upper_residual = if params.upper_residual {
        DMatrix::from_fn(l, m, |o, j| coef(c, o, j))
    } else {
        DMatrix::zeros(l, m)
    };
    let shapes = residues
        .iter()
        .enumerate()
        .map(|(r, res)| {
            // The residue matrix's noise, |N|_F = sqrt(sum_oj var Re R + var Im R).
            let k = sol.variance_factor[2 * r] + sol.variance_factor[2 * r + 1];
            shape_of(res, (noise_var.iter().sum::<f64>() * k).sqrt())
        })
        .collect();
    Ok(ModalModel {
        poles,
        refinement,
        residues,
        lower_residual,
        upper_residual,
        shapes,
        condition: sol.condition,
        band_hz: (bd.freqs_hz[0], bd.freqs_hz[n - 1]),
    })
}

/// The shape of one residue matrix (module notes), whose noise has the Frobenius norm
/// `noise`.
fn shape_of(r: &DMatrix<Complex<f64>>, noise: f64) -> ModeShape {
    // A residue matrix is finite (LSFD's solution of finite data); an SVD that does not
    // converge leaves a zero shape that every indicator reports as such.
    let svd = complex_svd(r).unwrap_or_else(|| ComplexSvd {
        s: vec![0.0; r.nrows().min(r.ncols())],
        u: DMatrix::zeros(r.nrows(), r.nrows().min(r.ncols())),
        v: DMatrix::zeros(r.ncols(), r.nrows().min(r.ncols())),
    });
    let s1 = svd.s.first().copied().unwrap_or(0.0);
    let s2 = svd.s.get(1).copied().unwrap_or(0.0);
    let raw: Vec<Complex<f64>> = (0..r.nrows()).map(|o| svd.u[(o, 0)] * s1).collect();
    // R = s1 u1 v1^H + ..., so R ~ psi l^T with l = conj(v1).
    let participation: Vec<Complex<f64>> = (0..r.ncols()).map(|j| svd.v[(j, 0)].conj()).collect();
    let (complex, real) = normalise_shape(&raw);
    ModeShape {
        mpc: mpc(&raw),
        mpd_deg: mpd_deg(&raw),
        singular_value_ratio: if r.ncols() > 1 && s1 > 0.0 {
            Some(s2 / s1)
        } else {
            None
        },
        singular_values: (s1, s2),
        residue_noise: noise,
        raw,
        participation,
        complex,
        real,
    }
}
