//! Full factorial grids: every combination of a few levels per dimension, the design an
//! engineer reads as a table (and the one whose extremes are the corners of the box).
//!
//! The levels include both ends: L levels in a dimension sit at k / (L - 1), k = 0..L, so 0 and
//! 1 are always among them and map to the law's `min` and `max` exactly (see
//! [`Distribution`](crate::doe::Distribution)). A design study asks of a grid what happens at
//! the limits of the range, which cell centres would never show. One level sits at 0.5, the
//! middle of the range (the median of the law). Grid ends cannot be mapped through a normal or
//! log-normal law, which has no end; use a Sobol' or Latin hypercube design for those.
//!
//! Rows are in lexicographic order with the last dimension varying fastest (row-major, as
//! numpy's `meshgrid(..., indexing="ij")` flattened, or nested loops over dimensions 0, 1, ...):
//! the point with level indices (k_0, ..., k_{d-1}) is row sum_j k_j prod_{l > j} L_l.

use nalgebra::DMatrix;

use super::error::DoeError;

/// The most points a grid may have, 2^24 (16.8 million, 1.3 GB of coordinates at d = 10): the
/// product of levels grows fast (10 levels in 8 dimensions are 1e8 points), and past this a
/// grid is a slip in the levels, not a study, which should be refused before its allocation
/// exhausts the memory.
pub const MAX_GRID_POINTS: usize = 1 << 24;

/// The unit coordinate of level k of L: k / (L - 1), or 0.5 for a single level.
fn level(k: usize, l: usize) -> f64 {
    if l == 1 {
        0.5
    } else if k + 1 == l {
        // k / (L - 1) for k = L - 1 is exactly 1 anyway; said here so no one has to check.
        1.0
    } else {
        k as f64 / (l - 1) as f64
    }
}

/// The full factorial grid with `levels[j]` levels in dimension j: shape (prod levels, d), one
/// row a point, coordinates in [0, 1] with both ends included, rows in the order of the module
/// doc.
///
/// Refuses no dimension, a dimension of 0 levels and more than [`MAX_GRID_POINTS`] points.
pub fn grid(levels: &[usize]) -> Result<DMatrix<f64>, DoeError> {
    if levels.is_empty() {
        return Err(DoeError::NoDimensions);
    }
    if let Some(dim) = levels.iter().position(|&l| l == 0) {
        return Err(DoeError::NoLevels { dim });
    }
    let too_large = || DoeError::GridTooLarge {
        levels: levels.to_vec(),
        max: MAX_GRID_POINTS,
    };
    let n = levels
        .iter()
        .try_fold(1usize, |acc, &l| acc.checked_mul(l))
        .ok_or_else(too_large)?;
    if n > MAX_GRID_POINTS {
        return Err(too_large());
    }
    let d = levels.len();
    let mut out = DMatrix::zeros(n, d);
    for r in 0..n {
        // Decode the row index into level indices, the last dimension fastest.
        let mut rest = r;
        for j in (0..d).rev() {
            out[(r, j)] = level(rest % levels[j], levels[j]);
            rest /= levels[j];
        }
    }
    Ok(out)
}

/// The full factorial grid with the same number of `levels` in each of `dims` dimensions (see
/// [`grid`]).
pub fn grid_uniform(levels: usize, dims: usize) -> Result<DMatrix<f64>, DoeError> {
    grid(&vec![levels; dims])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::doe::{Distribution, to_parameters};

    /// Levels 3 x 2: the six corners and edge midpoints in row-major order, exactly.
    #[test]
    fn levels_include_the_ends_in_row_major_order() {
        let g = grid(&[3, 2]).unwrap();
        let expected = [
            [0.0, 0.0],
            [0.0, 1.0],
            [0.5, 0.0],
            [0.5, 1.0],
            [1.0, 0.0],
            [1.0, 1.0],
        ];
        assert_eq!(g.nrows(), 6);
        for (r, row) in expected.iter().enumerate() {
            assert_eq!([g[(r, 0)], g[(r, 1)]], *row, "row {r}");
        }
        // Five levels: quarters, ends exact.
        let g = grid_uniform(5, 1).unwrap();
        assert_eq!(g.as_slice(), &[0.0, 0.25, 0.5, 0.75, 1.0]);
        // One level: the middle.
        assert_eq!(grid(&[1, 2]).unwrap().column(0).as_slice(), &[0.5, 0.5]);
        // Seven levels (1/6 is not a binary fraction): the ends are still exact.
        let g = grid_uniform(7, 1).unwrap();
        assert_eq!((g[0], g[6]), (0.0, 1.0));
    }

    /// Mapped through uniform and log-uniform laws, the grid's ends are the laws' min and max
    /// exactly: what an engineer reads in the study's table is what was asked for.
    #[test]
    fn ends_map_to_min_and_max_exactly() {
        let laws = [
            Distribution::Uniform { min: 0.1, max: 0.7 },
            Distribution::LogUniform {
                min: 3.0e6,
                max: 7.0e8,
            },
        ];
        let p = to_parameters(&grid_uniform(4, 2).unwrap(), &laws).unwrap();
        let col = |j: usize| p.column(j).iter().copied().collect::<Vec<f64>>();
        let (lo0, hi0) = (
            col(0).iter().copied().fold(f64::INFINITY, f64::min),
            col(0).iter().copied().fold(f64::NEG_INFINITY, f64::max),
        );
        let (lo1, hi1) = (
            col(1).iter().copied().fold(f64::INFINITY, f64::min),
            col(1).iter().copied().fold(f64::NEG_INFINITY, f64::max),
        );
        assert_eq!((lo0, hi0, lo1, hi1), (0.1, 0.7, 3.0e6, 7.0e8));
    }

    #[test]
    fn sizes_are_checked() {
        assert_eq!(grid(&[]).unwrap_err(), DoeError::NoDimensions);
        assert_eq!(grid(&[2, 0]).unwrap_err(), DoeError::NoLevels { dim: 1 });
        assert!(matches!(
            grid_uniform(10, 8).unwrap_err(),
            DoeError::GridTooLarge {
                max: MAX_GRID_POINTS,
                ..
            }
        ));
        // An overflowing product is refused, not wrapped.
        assert!(matches!(
            grid(&[usize::MAX, 2]).unwrap_err(),
            DoeError::GridTooLarge { .. }
        ));
    }
}
