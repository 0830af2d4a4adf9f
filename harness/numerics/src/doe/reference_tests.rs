//! Closed-form references for the Sobol' indices: the Ishigami function, a linear additive
//! function, and the rules for failed evaluations and constant outputs. The whole chain is
//! exercised: Saltelli design, mapping through the laws, the estimators and the bootstrap.
//!
//! The tolerances come from the estimators' error measured over independent scrambles (seeds
//! 0..40 for Ishigami, 0..20 for the linear function), quoted in each test's header.

use std::f64::consts::PI;

use proptest::prelude::*;

use super::*;

/// The Ishigami function with a = 7, b = 0.1 (Ishigami and Homma 1990).
fn ishigami(x: &[f64]) -> f64 {
    let (a, b) = (7.0, 0.1);
    x[0].sin() + a * x[1].sin().powi(2) + b * x[2].powi(4) * x[0].sin()
}

/// Its closed-form indices for x_i uniform on [-pi, pi] (Saltelli et al., Global sensitivity
/// analysis: the primer, 2008, section 4.10; Sobol' and Levitan 1999):
/// V = a^2/8 + b pi^4/5 + b^2 pi^8/18 + 1/2, V1 = (1 + b pi^4/5)^2 / 2, V2 = a^2/8, V3 = 0,
/// V13 = b^2 pi^8 (1/18 - 1/50), VT1 = V1 + V13, VT2 = V2, VT3 = V13.
/// Returns ([S1, S2, S3], [ST1, ST2, ST3]).
fn ishigami_truth() -> ([f64; 3], [f64; 3]) {
    let (a, b): (f64, f64) = (7.0, 0.1);
    let v = a * a / 8.0 + b * PI.powi(4) / 5.0 + b * b * PI.powi(8) / 18.0 + 0.5;
    let v1 = 0.5 * (1.0 + b * PI.powi(4) / 5.0).powi(2);
    let v2 = a * a / 8.0;
    let v13 = b * b * PI.powi(8) * (1.0 / 18.0 - 1.0 / 50.0);
    ([v1 / v, v2 / v, 0.0], [(v1 + v13) / v, v2 / v, v13 / v])
}

/// The Ishigami outputs of a Saltelli design of `n` base points, x uniform on [-pi, pi].
fn ishigami_study(n: usize, seed: u32) -> (SaltelliDesign, Vec<f64>) {
    let s = SaltelliDesign::new(n, 3, seed).unwrap();
    let laws = [Distribution::Uniform { min: -PI, max: PI }; 3];
    let x = to_parameters(&s.unit_rows(), &laws).unwrap();
    let y = (0..x.nrows())
        .map(|r| ishigami(&[x[(r, 0)], x[(r, 1)], x[(r, 2)]]))
        .collect();
    (s, y)
}

fn estimates(r: &SobolIndices) -> &Estimates {
    r.estimates().expect("indices defined")
}

/// The closed forms give the published values (S1 0.3139, S2 0.4424, S3 0, ST1 0.5576, ST2
/// 0.4424, ST3 0.2437; to the 4 digits published).
#[test]
fn ishigami_closed_forms_give_the_published_values() {
    let (s, st) = ishigami_truth();
    let published = [0.3139, 0.4424, 0.0, 0.5576, 0.4424, 0.2437];
    let ours = [s[0], s[1], s[2], st[0], st[1], st[2]];
    for (o, p) in ours.iter().zip(published) {
        assert!((o - p).abs() < 5e-5, "{ours:?}");
    }
}

/// Ishigami at N = 2^13 (40 960 evaluations), seed 0, 1000 resamples: every estimate within
/// 0.01 of its closed form, and every 95 % interval covering the truth. Over seeds 0..40 the
/// largest error of any of the six estimates was 0.0043 (S3) and the largest RMS 0.0015 (S3;
/// S1 0.0013, S2 0.0009, ST1 0.0009, ST2 0.0003, ST3 0.0003): 0.01 is 2.3 times the worst of
/// 40 scrambles. The intervals covered the truth in 240 of 240 cases; their half-widths
/// (0.0095 for ST3 to 0.031 for ST1) are 14 to 54 times the RMS error, since resampling counts
/// the Sobol' points as random ones (see the indices module).
#[test]
fn ishigami_indices_match_the_closed_forms() {
    let (s, st) = ishigami_truth();
    let (design, y) = ishigami_study(1 << 13, 0);
    let r = sobol_indices(&design, &y, &IndicesParams::default()).unwrap();
    assert_eq!((r.groups_used, r.dropped_groups.len()), (1 << 13, 0));
    let e = estimates(&r);
    assert_eq!(e.resamples_used, 1000);
    for i in 0..3 {
        let p = e.parameters[i];
        for (name, est, truth) in [("S", p.first, s[i]), ("ST", p.total, st[i])] {
            let [value, low, high] = est;
            assert!(
                (value - truth).abs() < 0.01,
                "{name}{}: {value} against {truth}",
                i + 1
            );
            assert!(
                low <= truth && truth <= high,
                "{name}{}: [{low}, {high}] misses {truth}",
                i + 1
            );
        }
    }
}

/// The error shrinks with N: the RMS over seeds 0..8 of all six estimates' errors falls from
/// N = 2^10 to N = 2^14 by more than 4, the factor of Monte Carlo's N^-1/2 over 16 times the
/// points. Over these 8 seeds the RMS is 0.0069 and 0.00043, a factor 16 (over 40 seeds 0.0071
/// and 0.00051, a factor 14, about N^-0.95: the scrambled Sobol' points beat random ones).
#[test]
fn ishigami_error_shrinks_with_n() {
    let (s, st) = ishigami_truth();
    let truth = [s[0], st[0], s[1], st[1], s[2], st[2]];
    let params = IndicesParams {
        resamples: 1,
        ..Default::default()
    };
    let rms = |n: usize| {
        let mut sq = 0.0f64;
        for seed in 0..8 {
            let (design, y) = ishigami_study(n, seed);
            let r = sobol_indices(&design, &y, &params).unwrap();
            let e = estimates(&r);
            for i in 0..3 {
                let p = e.parameters[i];
                sq += (p.first[0] - truth[2 * i]).powi(2) + (p.total[0] - truth[2 * i + 1]).powi(2);
            }
        }
        (sq / 48.0).sqrt()
    };
    let (coarse, fine) = (rms(1 << 10), rms(1 << 14));
    assert!(coarse / fine > 4.0, "RMS {coarse} at 2^10, {fine} at 2^14");
}

/// f = sum c_i x_i with x_i uniform: additive, so S_i = ST_i = c_i^2 / sum c_j^2 exactly
/// (uniform laws of equal width; c = 1, 2, -3, 0.5). At N = 2^16 the estimates are near-exact:
/// over seeds 0..20 the largest error of S_i was 4.4e-6, of ST_i 3.3e-6, of sum S_i - 1 4.3e-6
/// (at 2^10: 1.3e-3, at 2^13: 1.9e-4; the error falls as N^-1.8 on this smooth function).
/// 2e-5 is 4.5 times the worst of 20 scrambles. Different laws' widths enter as c_i w_i.
#[test]
fn linear_additive_indices_are_near_exact() {
    let c = [1.0f64, 2.0, -3.0, 0.5];
    let w = [1.0f64, 1.0, 1.0, 2.0];
    let laws = [
        Distribution::Uniform { min: 0.0, max: 1.0 },
        Distribution::Uniform {
            min: -5.0,
            max: -4.0,
        },
        Distribution::Uniform {
            min: 100.0,
            max: 101.0,
        },
        Distribution::Uniform { min: 1.0, max: 3.0 },
    ];
    let sum: f64 = (0..4).map(|i| (c[i] * w[i]).powi(2)).sum();
    let design = SaltelliDesign::new(1 << 16, 4, 0).unwrap();
    let x = to_parameters(&design.unit_rows(), &laws).unwrap();
    let y: Vec<f64> = (0..x.nrows())
        .map(|r| (0..4).map(|j| c[j] * x[(r, j)]).sum())
        .collect();
    let params = IndicesParams {
        resamples: 100,
        ..Default::default()
    };
    let r = sobol_indices(&design, &y, &params).unwrap();
    let e = estimates(&r);
    let mut total_first = 0.0f64;
    for i in 0..4 {
        let truth = (c[i] * w[i]).powi(2) / sum;
        let p = e.parameters[i];
        assert!(
            (p.first[0] - truth).abs() < 2e-5,
            "S{i}: {:?} vs {truth}",
            p.first
        );
        assert!(
            (p.total[0] - truth).abs() < 2e-5,
            "ST{i}: {:?} vs {truth}",
            p.total
        );
        total_first += p.first[0];
    }
    assert!((total_first - 1.0).abs() < 2e-5, "sum S = {total_first}");
}

/// The estimators written out plainly, over the groups `kept`: V of the f_A and f_B values,
/// S_i = mean((f_B - mean) (f_ABi - f_A)) / V, ST_i = mean((f_A - f_ABi)^2) / (2 V).
fn plain_estimates(y: &[f64], d: usize, kept: &[usize]) -> (Vec<f64>, Vec<f64>) {
    let g = d + 2;
    let fa = |k: usize| y[k * g];
    let fb = |k: usize| y[k * g + d + 1];
    let fab = |k: usize, i: usize| y[k * g + 1 + i];
    let n = kept.len() as f64;
    let mean = kept.iter().map(|&k| fa(k) + fb(k)).sum::<f64>() / (2.0 * n);
    let v = kept
        .iter()
        .map(|&k| (fa(k) - mean).powi(2) + (fb(k) - mean).powi(2))
        .sum::<f64>()
        / (2.0 * n);
    let first = (0..d)
        .map(|i| {
            kept.iter()
                .map(|&k| (fb(k) - mean) * (fab(k, i) - fa(k)))
                .sum::<f64>()
                / n
                / v
        })
        .collect();
    let total = (0..d)
        .map(|i| {
            kept.iter()
                .map(|&k| (fa(k) - fab(k, i)).powi(2))
                .sum::<f64>()
                / (2.0 * n * v)
        })
        .collect();
    (first, total)
}

/// The missing-evaluation rule: a NaN in row AB_2 of group 5, an infinity in row B of group
/// 17 and a NaN in row A of group 40 drop exactly those three groups, whole. The estimates
/// then equal the plain formulas over the other 61 groups (1e-12 relative: one-pass against
/// two-pass sums), and the result, intervals included, is the same bit for bit as when every
/// row of those groups failed: no good value of a failed group enters anything.
#[test]
fn failed_evaluations_drop_their_whole_group() {
    let (design, y) = ishigami_study(64, 3);
    let g = design.group_len();
    let mut failed = y.clone();
    failed[5 * g + 3] = f64::NAN;
    failed[17 * g + 4] = f64::INFINITY;
    failed[40 * g] = f64::NAN;
    let params = IndicesParams {
        resamples: 200,
        ..Default::default()
    };
    let r = sobol_indices(&design, &failed, &params).unwrap();
    assert_eq!(r.dropped_groups, vec![5, 17, 40]);
    assert_eq!(r.groups_used, 61);
    let kept: Vec<usize> = (0..64).filter(|k| ![5, 17, 40].contains(k)).collect();
    let (first, total) = plain_estimates(&failed, 3, &kept);
    let e = estimates(&r);
    for i in 0..3 {
        let p = e.parameters[i];
        assert!((p.first[0] - first[i]).abs() < 1e-12 * first[i].abs().max(1.0));
        assert!((p.total[0] - total[i]).abs() < 1e-12 * total[i].abs().max(1.0));
    }
    let mut all_failed = y.clone();
    for k in [5, 17, 40] {
        all_failed[k * g..(k + 1) * g].fill(f64::NAN);
    }
    assert_eq!(sobol_indices(&design, &all_failed, &params).unwrap(), r);
    // With every group but one failed there is nothing to estimate.
    let mut one_left = vec![f64::NAN; y.len()];
    one_left[..g].copy_from_slice(&y[..g]);
    let r = sobol_indices(&design, &one_left, &params).unwrap();
    assert_eq!(r.groups_used, 1);
    assert_eq!(r.dropped_groups.len(), 63);
    assert_eq!(
        r.indices,
        Indices::Undefined(Undefined::TooFewGroups {
            used: 1,
            required: 2
        })
    );
}

/// An output that does not move has no indices, and says so with its value: exactly constant,
/// and constant to a relative 1e-14 (rounding noise, below the default 1e-12); a spread of
/// 1e-9 relative is a real (if small) variation and has indices.
#[test]
fn constant_output_has_undefined_indices() {
    let design = SaltelliDesign::new(32, 2, 0).unwrap();
    let params = IndicesParams::default();
    let y = vec![3.7; design.rows()];
    let r = sobol_indices(&design, &y, &params).unwrap();
    assert_eq!(
        r.indices,
        Indices::Undefined(Undefined::ZeroVariance {
            value: 3.7,
            std: 0.0
        })
    );
    let x = design.unit_rows();
    let noisy = |rel: f64| -> Vec<f64> {
        (0..x.nrows())
            .map(|r| 3.7 * (1.0 + rel * (x[(r, 0)] - 0.5)))
            .collect()
    };
    let r = sobol_indices(&design, &noisy(1e-14), &params).unwrap();
    assert!(
        matches!(r.indices, Indices::Undefined(Undefined::ZeroVariance { value, .. }) if (value - 3.7).abs() < 1e-12),
        "{r:?}"
    );
    let r = sobol_indices(&design, &noisy(1e-9), &params).unwrap();
    // Only x_0 moves the output: S_0 near 1, S_1 near 0.
    let e = estimates(&r);
    assert!((e.parameters[0].total[0] - 1.0).abs() < 0.05, "{e:?}");
    assert!(e.parameters[1].total[0].abs() < 1e-6, "{e:?}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]
    /// The indices and their intervals do not change when the output is scaled and shifted,
    /// f -> a f + c (either sign of a, shifts up to 1e4 times the scale): centring on the mean
    /// makes the first-order estimator invariant, and the resampling draws the same groups.
    /// 1e-9: the shift's rounding, 1e4 ulp of the output's size, relative to a spread of 1.
    #[test]
    fn indices_are_invariant_to_affine_maps_of_the_output(
        log_a in -3.0f64..3.0,
        negative in any::<bool>(),
        shift in -1e4f64..1e4,
        seed in 0u32..1000,
    ) {
        let (design, y) = ishigami_study(128, seed);
        let a = if negative { -(10f64.powf(log_a)) } else { 10f64.powf(log_a) };
        let c = shift * a.abs();
        let z: Vec<f64> = y.iter().map(|v| a * v + c).collect();
        let params = IndicesParams { resamples: 20, seed, ..Default::default() };
        let r0 = sobol_indices(&design, &y, &params).unwrap();
        let r1 = sobol_indices(&design, &z, &params).unwrap();
        let (e0, e1) = (estimates(&r0), estimates(&r1));
        for (p0, p1) in e0.parameters.iter().zip(&e1.parameters) {
            for k in 0..3 {
                prop_assert!((p0.first[k] - p1.first[k]).abs() < 1e-9, "{p0:?} {p1:?}");
                prop_assert!((p0.total[k] - p1.total[k]).abs() < 1e-9, "{p0:?} {p1:?}");
            }
        }
    }
}
