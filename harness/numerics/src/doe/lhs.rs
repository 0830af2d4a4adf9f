//! Latin hypercube sampling (McKay, Beckman and Conover, Technometrics 21, 1979): each of the
//! d coordinates is cut into n equal strata [k/n, (k+1)/n), and the n points hold exactly one
//! point in each stratum of each coordinate, the strata of different coordinates paired by
//! independent random permutations and each point placed uniformly at random inside its
//! stratum. Every one-dimensional projection is then as even as n points can be, whatever d.
//!
//! Hand-written: the method is a shuffle and a jitter per coordinate, a few lines that a crate
//! would not make safer. The randomness is the workspace's `rand`.
//!
//! ## The seed
//!
//! `seed` seeds rand's `StdRng` (`seed_from_u64`); the coordinates are drawn one after another,
//! each as a permutation (Fisher-Yates, `SliceRandom::shuffle`) and then n jitters. The same
//! seed gives the same points for the pinned rand 0.9 (rand documents `StdRng`'s stream as
//! free to change between its releases, so a rand upgrade may change the points, not their
//! properties).

use nalgebra::DMatrix;
use rand::distr::Open01;
use rand::rngs::StdRng;
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};

use super::error::DoeError;

/// `n` points of a Latin hypercube in `dims` dimensions: shape (n, dims), one row a point, row
/// i holding in coordinate j a value in stratum [p/n, (p+1)/n) for a permutation p of 0..n per
/// coordinate; every coordinate inside (0, 1). Deterministic in `seed` (see the module doc).
///
/// Refuses n = 0 and dims = 0.
pub fn lhs(n: usize, dims: usize, seed: u32) -> Result<DMatrix<f64>, DoeError> {
    if n == 0 {
        return Err(DoeError::TooFewPoints { n, min: 1 });
    }
    if dims == 0 {
        return Err(DoeError::NoDimensions);
    }
    let mut rng = StdRng::seed_from_u64(u64::from(seed));
    let mut out = DMatrix::zeros(n, dims);
    let nf = n as f64;
    let mut perm: Vec<usize> = (0..n).collect();
    for j in 0..dims {
        perm.shuffle(&mut rng);
        for (i, &p) in perm.iter().enumerate() {
            // A jitter in the open (0, 1): the first stratum's point is never 0.
            let jitter: f64 = rng.sample(Open01);
            let (lo, hi) = (p as f64 / nf, (p + 1) as f64 / nf);
            // (p + jitter) / n rounds onto the stratum's upper edge for a jitter within an ulp
            // of 1; the clamp keeps the point inside [lo, hi), the stratum as the edges are
            // computed (and so below 1).
            out[(i, j)] = ((p as f64 + jitter) / nf).clamp(lo, hi.next_down());
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Exactly one point per stratum in every coordinate, for any n, dims and seed (the
    /// defining property, checked by counts against the strata's edges as computed in f64).
    fn assert_latin(p: &DMatrix<f64>) {
        let n = p.nrows();
        for j in 0..p.ncols() {
            let mut seen = vec![0u32; n];
            for i in 0..n {
                let u = p[(i, j)];
                assert!(u > 0.0 && u < 1.0, "{u}");
                let k = ((u * n as f64) as usize).min(n - 1);
                // The stratum by its edges: step down where u * n rounded up onto k.
                let k = if u < k as f64 / n as f64 { k - 1 } else { k };
                assert!(k as f64 / n as f64 <= u && u < (k + 1) as f64 / n as f64);
                seen[k] += 1;
            }
            assert!(seen.iter().all(|&c| c == 1), "column {j}: {seen:?}");
        }
    }

    #[test]
    fn one_point_per_stratum() {
        assert_latin(&lhs(1000, 7, 42).unwrap());
        assert_latin(&lhs(1, 3, 0).unwrap());
    }

    /// Same seed, same points, bit for bit; another seed, other points everywhere (two
    /// independent jitters agree with probability about 2^-52).
    #[test]
    fn seed_decides_the_points() {
        let a = lhs(64, 4, 1).unwrap();
        assert_eq!(a, lhs(64, 4, 1).unwrap());
        let b = lhs(64, 4, 2).unwrap();
        assert!(a.iter().zip(b.iter()).all(|(x, y)| x != y));
    }

    #[test]
    fn sizes_are_checked() {
        assert_eq!(
            lhs(0, 2, 0).unwrap_err(),
            DoeError::TooFewPoints { n: 0, min: 1 }
        );
        assert_eq!(lhs(3, 0, 0).unwrap_err(), DoeError::NoDimensions);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// The Latin property for any size and seed.
        #[test]
        fn latin_for_any_size(n in 1usize..300, dims in 1usize..6, seed in any::<u32>()) {
            assert_latin(&lhs(n, dims, seed).unwrap());
        }
    }
}
