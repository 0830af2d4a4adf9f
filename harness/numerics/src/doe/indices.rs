//! First-order and total Sobol' indices from the outputs of a [`SaltelliDesign`], with bootstrap
//! confidence intervals.
//!
//! With f_A, f_B and f_ABi the outputs at the rows A_k, B_k and AB_i,k of N base points, and V
//! the variance of the 2N values f_A and f_B together:
//!
//! - first order, Saltelli et al. 2010 (Comput. Phys. Commun. 181, table 2, line (b)):
//!   S_i = mean_k( f_B (f_ABi - f_A) ) / V;
//! - total, Jansen 1999 (Comput. Phys. Commun. 117, 35-43; table 2, line (f) of Saltelli et
//!   al. 2010): ST_i = mean_k( (f_A - f_ABi)^2 ) / (2 V).
//!
//! The outputs are first centred on the mean of the f_A and f_B values (SALib's analyser
//! standardises them likewise). Centring changes no expectation, but the first-order estimator
//! is not invariant to a constant added to f: a natural frequency of 500 Hz that moves by 1 Hz
//! would otherwise give S_i an error 500 times the one of the centred output. The indices are
//! then invariant to f -> a f + c. Estimates are not clipped to [0, 1]: a slightly negative
//! S_i is the estimator's noise around an index near 0, and clipping would bias the mean of
//! repeated studies.
//!
//! ## Confidence intervals
//!
//! The N groups (the rows A_k, AB_i,k and B_k of one base point, which the estimators use
//! together) are resampled with replacement [`IndicesParams::resamples`] times, the indices
//! recomputed on each resample (V and the centring included), and the interval is the
//! percentile interval: the (1 - level)/2 and (1 + level)/2 quantiles of the resampled values
//! (linear interpolation between order statistics, Hyndman and Fan's type 7, numpy's default).
//! Resampling treats the Sobol' points as independent, which they are not: their errors are
//! smaller than those of random points, so the intervals are conservative (wider than the
//! estimator's spread over seeds; the Ishigami test measures by how much). The resampling is
//! seeded ([`IndicesParams::seed`], rand's `StdRng` by `seed_from_u64`, reproducible for the
//! pinned rand 0.9).
//!
//! ## Missing evaluations
//!
//! An output that is not finite (NaN or an infinity: the harness's mark for an evaluation that
//! was refused or failed) drops its whole group: the A, B and all AB_i rows of that base point.
//! Every estimate, V and all S_i and ST_i, then uses the same kept base points, so the indices
//! stay those of one design of N' = N - dropped points and cannot disagree with each other for
//! a reason that is not in the model; the bootstrap resamples the kept groups. The cost is the
//! d + 1 good evaluations of a dropped group. [`SobolIndices::dropped_groups`] lists them. If
//! failures cluster in a region of the parameters (an unreachable pose, say), the kept points
//! no longer follow the laws and the indices describe the output where it could be evaluated:
//! a study should report the dropped share, and treat a large one as a failure.
//!
//! Sums of squares hold outputs up to about 1e150 in magnitude (squares past 1e300 overflow);
//! a result in SI units is far inside.
//!
//! ## Zero variance
//!
//! An output that does not move over the design (every f_A and f_B equal, to
//! [`IndicesParams::zero_variance_rel_std`]) has no indices: S_i = 0 / 0. The result says so
//! ([`Undefined::ZeroVariance`]) with the constant value, instead of dividing.

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

use super::error::DoeError;
use super::saltelli::SaltelliDesign;

/// The fewest kept groups that give an estimate: a variance needs two values of each of f_A and
/// f_B.
pub const MIN_GROUPS: usize = 2;

/// How the indices and their intervals are computed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IndicesParams {
    /// Bootstrap resamples, >= 1. Default 1000: each end of a 95 % percentile interval rests on
    /// the 25 resampled values beyond it, and the level it actually reaches varies by
    /// sqrt(0.025 * 0.975 / 1000) = 0.5 % (the ends sit between the 2 % and 3 % quantiles);
    /// Efron and Tibshirani (An introduction to the bootstrap, 1993) ask for about 1000 for
    /// percentile intervals, against 25 to 200 for a standard error (SALib's default of 100
    /// serves its normal-approximation half-widths). It costs about 1.5 s for N = 2^14 and
    /// d = 10 on one core (`benches/doe.rs`), little beside N (d + 2) = 196 608 model
    /// evaluations.
    pub resamples: usize,
    /// Confidence level of the intervals, in (0, 1). Default 0.95: the level engineering
    /// reports and SALib (`conf_level`) use, so intervals compare without conversion.
    pub confidence: f64,
    /// Seed of the resampling. Default 0; any fixed value makes the intervals reproducible.
    pub seed: u32,
    /// The output counts as constant when the standard deviation of the f_A and f_B values is at
    /// most this times their largest magnitude. Default 1e-12: a double-precision model's
    /// rounding (an eigen-solution carries about 1e-13 relative) gives spreads below this, and
    /// indices of rounding noise would look like a real sensitivity. 0 asks for exactly equal
    /// values.
    pub zero_variance_rel_std: f64,
}

impl Default for IndicesParams {
    fn default() -> Self {
        Self {
            resamples: 1000,
            confidence: 0.95,
            seed: 0,
            zero_variance_rel_std: 1e-12,
        }
    }
}

impl IndicesParams {
    /// Check resamples >= 1, confidence in (0, 1) and a finite threshold >= 0.
    pub fn validate(&self) -> Result<(), DoeError> {
        if self.resamples == 0 {
            return Err(DoeError::NoResamples);
        }
        if !(self.confidence > 0.0 && self.confidence < 1.0) {
            return Err(DoeError::ConfidenceLevel {
                level: self.confidence,
            });
        }
        let z = self.zero_variance_rel_std;
        if !(z.is_finite() && z >= 0.0) {
            return Err(DoeError::ZeroVarianceThreshold { value: z });
        }
        Ok(())
    }
}

/// One parameter's indices, each as [estimate, low, high]: the estimate from all kept groups
/// and the bootstrap percentile interval (NaN ends only if no resample had a variance, which
/// needs a handful of groups; see [`Estimates::resamples_used`]). Dimensionless.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParameterIndices {
    /// First-order index S_i: the share of the output's variance that parameter i causes alone.
    pub first: [f64; 3],
    /// Total index ST_i: the share it causes alone and with others (ST_i >= S_i in truth).
    pub total: [f64; 3],
}

/// The estimates of a study whose output moves.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimates {
    /// Mean of the kept f_A and f_B values (output units).
    pub mean: f64,
    /// Their variance V (population, divided by 2N'; output units squared).
    pub variance: f64,
    /// One entry a parameter, in the design's column order.
    pub parameters: Vec<ParameterIndices>,
    /// Resamples that entered the intervals: all but those of zero variance (possible only
    /// with a handful of groups).
    pub resamples_used: usize,
}

/// Why a study has no indices.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Undefined {
    /// The output does not move: its f_A and f_B values are equal (to
    /// [`IndicesParams::zero_variance_rel_std`]), so every index is 0 / 0.
    ZeroVariance {
        /// The constant value (the mean of the kept f_A and f_B).
        value: f64,
        /// Their standard deviation, at most the threshold times their largest magnitude.
        std: f64,
    },
    /// Fewer than [`MIN_GROUPS`] groups had only finite outputs.
    TooFewGroups {
        /// Groups kept.
        used: usize,
        /// Groups needed.
        required: usize,
    },
}

/// The indices, or why there are none.
#[derive(Debug, Clone, PartialEq)]
pub enum Indices {
    /// The output moves: the indices and their intervals.
    Estimated(Estimates),
    /// The indices are undefined.
    Undefined(Undefined),
}

/// What [`sobol_indices`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct SobolIndices {
    /// Groups (base points) whose outputs were all finite and entered the estimates.
    pub groups_used: usize,
    /// Groups dropped for a non-finite output, ascending (group k holds rows k (d + 2) ..
    /// (k + 1) (d + 2)).
    pub dropped_groups: Vec<usize>,
    /// The indices, or why there are none.
    pub indices: Indices,
}

impl SobolIndices {
    /// The estimates, if the indices are defined.
    pub fn estimates(&self) -> Option<&Estimates> {
        match &self.indices {
            Indices::Estimated(e) => Some(e),
            Indices::Undefined(_) => None,
        }
    }
}

/// Running sums over a set of groups of centred outputs (f_A, f_B and d_i = f_ABi - f_A).
struct Sums {
    n: usize,
    a: f64,
    b: f64,
    aa: f64,
    bb: f64,
    /// sum f_B d_i
    bd: Vec<f64>,
    /// sum d_i
    dsum: Vec<f64>,
    /// sum d_i^2
    dd: Vec<f64>,
}

impl Sums {
    fn new(d: usize) -> Self {
        Self {
            n: 0,
            a: 0.0,
            b: 0.0,
            aa: 0.0,
            bb: 0.0,
            bd: vec![0.0; d],
            dsum: vec![0.0; d],
            dd: vec![0.0; d],
        }
    }

    fn reset(&mut self) {
        (self.n, self.a, self.b, self.aa, self.bb) = (0, 0.0, 0.0, 0.0, 0.0);
        self.bd.fill(0.0);
        self.dsum.fill(0.0);
        self.dd.fill(0.0);
    }

    /// Add one group: [f_A, f_AB0, .., f_AB(d-1), f_B].
    fn add(&mut self, group: &[f64]) {
        let d = self.bd.len();
        let (fa, fb) = (group[0], group[d + 1]);
        self.n += 1;
        self.a += fa;
        self.b += fb;
        self.aa += fa * fa;
        self.bb += fb * fb;
        for i in 0..d {
            let di = group[1 + i] - fa;
            self.bd[i] += fb * di;
            self.dsum[i] += di;
            self.dd[i] += di * di;
        }
    }

    /// (mean, V) of the added f_A and f_B.
    fn moments(&self) -> (f64, f64) {
        let m = 2.0 * self.n as f64;
        let mu = (self.a + self.b) / m;
        (mu, (self.aa + self.bb) / m - mu * mu)
    }

    /// S_i and ST_i into `first` and `total`; false when V <= threshold^2 (no indices).
    fn indices(&self, threshold: f64, first: &mut [f64], total: &mut [f64]) -> bool {
        let (mu, v) = self.moments();
        // NaN only from overflowing squares (outputs near 1e154): no usable variance either.
        if v.is_nan() || v <= threshold * threshold {
            return false;
        }
        let n = self.n as f64;
        for i in 0..self.bd.len() {
            // mean((f_B - mu)(f_ABi - f_A)) / V: the resample's own centring.
            first[i] = (self.bd[i] - mu * self.dsum[i]) / n / v;
            total[i] = self.dd[i] / (2.0 * n * v);
        }
        true
    }
}

/// Quantile q of ascending `sorted` by linear interpolation between order statistics (type 7);
/// NaN for an empty slice.
fn quantile_sorted(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let h = (sorted.len() - 1) as f64 * q;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(sorted.len() - 1);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

/// First-order and total Sobol' indices of one output over a [`SaltelliDesign`]: `outputs`
/// holds one value a row, N (d + 2) values in the design's row order (see
/// [`saltelli`](crate::doe::saltelli)); non-finite values mark failed evaluations (see the
/// module doc for what they do).
///
/// Refuses invalid `params` and a count of outputs other than the design's rows. A constant
/// output or too few evaluable groups are results, not errors ([`Indices::Undefined`]).
pub fn sobol_indices(
    design: &SaltelliDesign,
    outputs: &[f64],
    params: &IndicesParams,
) -> Result<SobolIndices, DoeError> {
    params.validate()?;
    if outputs.len() != design.rows() {
        return Err(DoeError::OutputLength {
            got: outputs.len(),
            expected: design.rows(),
        });
    }
    let (g, d) = (design.group_len(), design.dims());
    let (mut kept, mut dropped) = (Vec::new(), Vec::new());
    for (k, group) in outputs.chunks_exact(g).enumerate() {
        if group.iter().all(|v| v.is_finite()) {
            kept.push(k);
        } else {
            dropped.push(k);
        }
    }
    let used = kept.len();
    let result = |indices| SobolIndices {
        groups_used: used,
        dropped_groups: dropped.clone(),
        indices,
    };
    if used < MIN_GROUPS {
        return Ok(result(Indices::Undefined(Undefined::TooFewGroups {
            used,
            required: MIN_GROUPS,
        })));
    }

    // Mean, spread and magnitude of the kept f_A and f_B, two passes. The mean is summed as
    // offsets from the first value: equal values give it exactly (and a spread of exactly 0),
    // and a large common offset does not cost digits.
    let ends = || {
        kept.iter()
            .flat_map(|&k| [outputs[k * g], outputs[k * g + d + 1]])
    };
    let m = 2.0 * used as f64;
    let f0 = outputs[kept[0] * g];
    let mean = f0 + ends().map(|v| v - f0).sum::<f64>() / m;
    let variance = ends().map(|v| (v - mean) * (v - mean)).sum::<f64>() / m;
    let scale = ends().fold(0.0f64, |s, v| s.max(v.abs()));
    let threshold = params.zero_variance_rel_std * scale;
    let zero = Indices::Undefined(Undefined::ZeroVariance {
        value: mean,
        std: variance.sqrt(),
    });
    if variance.sqrt() <= threshold {
        return Ok(result(zero));
    }

    // The kept groups, centred on the mean, one after another.
    let centred: Vec<f64> = kept
        .iter()
        .flat_map(|&k| outputs[k * g..(k + 1) * g].iter().map(|v| v - mean))
        .collect();
    let groups = || centred.chunks_exact(g);

    let mut sums = Sums::new(d);
    let (mut first, mut total) = (vec![0.0; d], vec![0.0; d]);
    groups().for_each(|grp| sums.add(grp));
    if !sums.indices(threshold, &mut first, &mut total) {
        // The one-pass variance of the centred values fell under the threshold that the
        // two-pass one passed: a spread at the edge of rounding, i.e. constant.
        return Ok(result(zero));
    }

    // Bootstrap over the kept groups.
    let mut rng = StdRng::seed_from_u64(u64::from(params.seed));
    let mut boot_first: Vec<Vec<f64>> = vec![Vec::with_capacity(params.resamples); d];
    let mut boot_total: Vec<Vec<f64>> = vec![Vec::with_capacity(params.resamples); d];
    let (mut bf, mut bt) = (vec![0.0; d], vec![0.0; d]);
    let all: Vec<&[f64]> = groups().collect();
    for _ in 0..params.resamples {
        sums.reset();
        for _ in 0..used {
            sums.add(all[rng.random_range(0..used)]);
        }
        if sums.indices(threshold, &mut bf, &mut bt) {
            for i in 0..d {
                boot_first[i].push(bf[i]);
                boot_total[i].push(bt[i]);
            }
        }
    }
    let resamples_used = boot_first[0].len();
    let (q_lo, q_hi) = (
        (1.0 - params.confidence) / 2.0,
        (1.0 + params.confidence) / 2.0,
    );
    let interval = |est: f64, values: &mut Vec<f64>| {
        values.sort_by(f64::total_cmp);
        [
            est,
            quantile_sorted(values, q_lo),
            quantile_sorted(values, q_hi),
        ]
    };
    let parameters = (0..d)
        .map(|i| ParameterIndices {
            first: interval(first[i], &mut boot_first[i]),
            total: interval(total[i], &mut boot_total[i]),
        })
        .collect();
    Ok(result(Indices::Estimated(Estimates {
        mean,
        variance,
        parameters,
        resamples_used,
    })))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn type_7_quantiles() {
        let x = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(quantile_sorted(&x, 0.0), 1.0);
        assert_eq!(quantile_sorted(&x, 1.0), 5.0);
        assert_eq!(quantile_sorted(&x, 0.5), 3.0);
        // numpy.percentile([1,2,3,4,5], 10) = 1.4
        assert!((quantile_sorted(&x, 0.1) - 1.4).abs() < 1e-15);
        assert!(quantile_sorted(&[], 0.5).is_nan());
    }

    #[test]
    fn params_and_lengths_are_checked() {
        let s = SaltelliDesign::new(4, 2, 0).unwrap();
        let y = vec![0.0; s.rows()];
        let p = |f: fn(&mut IndicesParams)| {
            let mut p = IndicesParams::default();
            f(&mut p);
            sobol_indices(&s, &y, &p).unwrap_err()
        };
        assert_eq!(p(|p| p.resamples = 0), DoeError::NoResamples);
        assert_eq!(
            p(|p| p.confidence = 1.0),
            DoeError::ConfidenceLevel { level: 1.0 }
        );
        assert!(matches!(
            p(|p| p.confidence = f64::NAN),
            DoeError::ConfidenceLevel { .. }
        ));
        assert_eq!(
            p(|p| p.zero_variance_rel_std = -1.0),
            DoeError::ZeroVarianceThreshold { value: -1.0 }
        );
        assert_eq!(
            sobol_indices(&s, &y[1..], &IndicesParams::default()).unwrap_err(),
            DoeError::OutputLength {
                got: 15,
                expected: 16
            }
        );
    }
}
