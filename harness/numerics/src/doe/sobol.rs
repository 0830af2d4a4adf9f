//! The scrambled Sobol' sequence: points of the unit hypercube that fill it far more evenly than
//! random ones (a low-discrepancy sequence; Sobol' 1967), randomised by Owen scrambling so that
//! estimates from it are unbiased and their error can be judged by repetition with other seeds.
//!
//! The points are those of the `sobol_burley` crate (Nathan Vegdahl): Joe and Kuo's direction
//! numbers (new-joe-kuo-6, 256 dimensions), each dimension Owen-scrambled by a hash, and the
//! index shuffled by a nested uniform scramble, as in Burley, "Practical hash-based Owen
//! scrambling", JCGT 9(4), 2020. Owen scrambling keeps the net property: the first 2^m points
//! (any m) put exactly 2^(m - k) points into every dyadic interval [j 2^-k, (j + 1) 2^-k) of
//! each coordinate, and the first two coordinates together form a (0, m, 2)-net.
//!
//! ## The seed
//!
//! `seed` selects one of 2^32 scrambles of the sequence (the crate's `seed` argument): the same
//! seed gives the same points on every machine (the scramble is integer arithmetic), two
//! seeds give statistically independent randomisations of the same sequence. Repeating a study
//! with a few seeds measures the estimator's error.
//!
//! ## Limits and resolution
//!
//! The crate holds at most 2^16 points ([`MAX_POINTS`]) in at most 256 dimensions
//! ([`MAX_DIMS`]), and returns f32 coordinates on a grid of 2^-23. Each coordinate here is the
//! centre of its cell, `f32 value + 2^-24`: this removes the half-cell bias of the crate's
//! truncation and keeps every coordinate inside (0, 1) (between 2^-24 and 1 - 2^-24), so the
//! points map through unbounded laws too; the normal law's tails then reach +-5.3 sigma. A
//! resolution of 1.2e-7 of a parameter's range is far below any tolerance a design study
//! resolves. Powers of two for `n` keep the net property; other counts are allowed.

use nalgebra::DMatrix;

use super::error::DoeError;

/// The most points the sequence holds (the crate's limit, 2^16).
pub const MAX_POINTS: usize = 1 << 16;

/// The most dimensions (Joe and Kuo's direction numbers as the crate ships them).
pub const MAX_DIMS: usize = sobol_burley::NUM_DIMENSIONS as usize;

/// Half the crate's f32 cell, 2^-24: added to centre each coordinate in its cell.
const HALF_CELL: f64 = 1.0 / (1u32 << 24) as f64;

/// Check n in 1..=MAX_POINTS and dims in 1..=MAX_DIMS.
pub(crate) fn check_size(n: usize, dims: usize) -> Result<(), DoeError> {
    if n == 0 {
        return Err(DoeError::TooFewPoints { n, min: 1 });
    }
    if n > MAX_POINTS {
        return Err(DoeError::TooManyPoints { n, max: MAX_POINTS });
    }
    if dims == 0 {
        return Err(DoeError::NoDimensions);
    }
    if dims > MAX_DIMS {
        return Err(DoeError::TooManyDimensions {
            dims,
            max: MAX_DIMS,
        });
    }
    Ok(())
}

/// Coordinate `dim` of point `index` (both already checked against the limits).
pub(crate) fn coordinate(index: usize, dim: usize, seed: u32) -> f64 {
    // Both fit in u32: index < 2^16, dim < 256.
    f64::from(sobol_burley::sample(index as u32, dim as u32, seed)) + HALF_CELL
}

/// The first `n` points of the scrambled Sobol' sequence in `dims` dimensions: shape (n, dims),
/// one row a point, coordinates in (0, 1). Deterministic in `seed` (see the module doc).
///
/// Refuses n = 0, n > [`MAX_POINTS`], dims = 0 and dims > [`MAX_DIMS`].
pub fn sobol(n: usize, dims: usize, seed: u32) -> Result<DMatrix<f64>, DoeError> {
    check_size(n, dims)?;
    Ok(DMatrix::from_fn(n, dims, |i, j| coordinate(i, j, seed)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The crate's unscrambled core is Sobol's sequence. scipy's documentation lists the first
    /// 8 points of `qmc.Sobol(d=2, scramble=False).random_base2(3)` (Joe and Kuo's direction
    /// numbers in Antonov and Saleev's Gray-code order); the crate takes Sobol's original
    /// order, x_i = XOR of the direction numbers v_j over the bits j of i, so its point i is
    /// scipy's point g with Gray code g ^ (g >> 1) = i. Exact dyadic fractions, compared
    /// exactly.
    #[test]
    fn unscrambled_core_is_sobols_sequence() {
        use sobol_burley::parts::{sobol_rev, u32_to_f32_norm};
        let scipy = [
            [0.0, 0.0],
            [0.5, 0.5],
            [0.75, 0.25],
            [0.25, 0.75],
            [0.375, 0.375],
            [0.875, 0.875],
            [0.625, 0.125],
            [0.125, 0.625],
        ];
        for (g, row) in scipy.iter().enumerate() {
            let i = (g ^ (g >> 1)) as u32;
            for (d, &x) in row.iter().enumerate() {
                let v = u32_to_f32_norm(sobol_rev(i.reverse_bits(), d as u32).reverse_bits());
                assert_eq!(f64::from(v), x, "point {i}, dimension {d}");
            }
        }
    }

    /// The net property, exactly (counts, no tolerance): for m = 0..=12, the first 2^m points
    /// put one point into each of the 2^m intervals [j 2^-m, (j+1) 2^-m) of every coordinate
    /// (all 16 dimensions checked), and the first two coordinates put one point into every
    /// dyadic box of area 2^-m (2^k by 2^(m-k) boxes, all k): a (0, m, 2)-net. Three seeds.
    #[test]
    fn scrambled_points_are_stratified() {
        for seed in [0, 1, 0xdead_beef] {
            let p = sobol(1 << 12, 16, seed).unwrap();
            for m in 0..=12u32 {
                let n = 1usize << m;
                for d in 0..16 {
                    let mut seen = vec![0u32; n];
                    for i in 0..n {
                        seen[(p[(i, d)] * n as f64) as usize] += 1;
                    }
                    assert!(seen.iter().all(|&c| c == 1), "seed {seed}, m {m}, dim {d}");
                }
                for k in 0..=m {
                    let (nx, ny) = (1usize << k, 1usize << (m - k));
                    let mut seen = vec![0u32; n];
                    for i in 0..n {
                        let bx = (p[(i, 0)] * nx as f64) as usize;
                        let by = (p[(i, 1)] * ny as f64) as usize;
                        seen[bx * ny + by] += 1;
                    }
                    assert!(seen.iter().all(|&c| c == 1), "seed {seed}, m {m}, k {k}");
                }
            }
        }
    }

    /// The same seed gives the same points, bit for bit; another seed other points; every
    /// coordinate lies inside (0, 1).
    #[test]
    fn seed_decides_the_points() {
        let a = sobol(256, 5, 7).unwrap();
        assert_eq!(a, sobol(256, 5, 7).unwrap());
        let b = sobol(256, 5, 8).unwrap();
        let same = a.iter().zip(b.iter()).filter(|(x, y)| x == y).count();
        // Two independent scrambles agree on a coordinate with probability 2^-23.
        assert_eq!(same, 0);
        assert!(a.iter().all(|&u| u > 0.0 && u < 1.0));
        // A prefix is the start of the longer sequence.
        assert_eq!(sobol(16, 5, 7).unwrap(), a.rows(0, 16).into_owned());
    }

    #[test]
    fn sizes_are_checked() {
        assert_eq!(
            sobol(0, 2, 0).unwrap_err(),
            DoeError::TooFewPoints { n: 0, min: 1 }
        );
        assert_eq!(
            sobol(MAX_POINTS + 1, 2, 0).unwrap_err(),
            DoeError::TooManyPoints {
                n: MAX_POINTS + 1,
                max: MAX_POINTS
            }
        );
        assert_eq!(sobol(4, 0, 0).unwrap_err(), DoeError::NoDimensions);
        assert_eq!(
            sobol(4, 257, 0).unwrap_err(),
            DoeError::TooManyDimensions {
                dims: 257,
                max: 256
            }
        );
    }
}
