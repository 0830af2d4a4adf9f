//! Saltelli's design for first-order and total Sobol' indices (Saltelli, Annoni, Azzini,
//! Campolongo, Ratto and Tarantola, "Variance based sensitivity analysis of model output.
//! Design and estimator for the total sensitivity index", Comput. Phys. Commun. 181, 2010,
//! section 3): two independent (N, d) matrices A and B and, for each parameter i, the matrix
//! AB_i, which is A with its column i taken from B. N (d + 2) model evaluations give every
//! first-order and total index.
//!
//! A and B are the first d and the last d coordinates of one 2d-dimensional scrambled Sobol'
//! sequence of N points ([`sobol`](crate::doe::sobol())), so their rows together are a
//! low-discrepancy design in 2d dimensions and A is independent of B in the sense the
//! estimators need. Hence d <= 128 ([`MAX_DIMS`]) and N <= 2^16; powers of two for N keep the
//! Sobol' points balanced.
//!
//! ## Row order
//!
//! The N (d + 2) rows come in N groups of d + 2 consecutive rows, one group for each base
//! point k = 0..N: row k (d + 2) is A_k, rows k (d + 2) + 1 + i (i = 0..d) are AB_i,k, and row
//! k (d + 2) + d + 1 is B_k. It is the order of SALib's `saltelli.sample` with
//! `calc_second_order=False`, so outputs can be compared with SALib's analysis row for row. A
//! group is what the estimators use together and what they drop together when one of its
//! evaluations failed ([`indices`](crate::doe::indices)); a shard of whole groups is also a
//! complete smaller study. [`SaltelliDesign::role`] and [`SaltelliDesign::row`] translate
//! between a row index and its place.
//!
//! The design is a pure function of (N, d, seed): a harness that evaluates rows in shards can
//! rebuild it in each shard and evaluate its range of rows, and hand all outputs back in row
//! order.

use nalgebra::DMatrix;

use super::error::DoeError;
use super::sobol::{self, coordinate};

/// The most parameters: the 2d Sobol' dimensions must exist (256 / 2).
pub const MAX_DIMS: usize = sobol::MAX_DIMS / 2;

/// Which matrix a row of the design comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RowKind {
    /// A row of A.
    A,
    /// A row of AB_i (A with column i from B), the parameter i inside.
    AB(usize),
    /// A row of B.
    B,
}

/// The place of a row: its group (the base point k, 0..N) and its matrix.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct RowRole {
    /// The base point k: the row is row k of its matrix.
    pub group: usize,
    /// Its matrix.
    pub kind: RowKind,
}

/// Saltelli's N (d + 2) evaluations in unit coordinates, rows in the order of the module doc.
#[derive(Debug, Clone, PartialEq)]
pub struct SaltelliDesign {
    seed: u32,
    /// (N, d): the first d Sobol' coordinates.
    a: DMatrix<f64>,
    /// (N, d): the last d Sobol' coordinates.
    b: DMatrix<f64>,
}

impl SaltelliDesign {
    /// The design of `n` base points for `dims` parameters from the 2 `dims`-dimensional
    /// scrambled Sobol' sequence with `seed` (see [the module `sobol`](mod@crate::doe::sobol) for the seed).
    ///
    /// Refuses n < 2 (the estimators need a variance), n > 2^16, dims = 0 and dims >
    /// [`MAX_DIMS`].
    pub fn new(n: usize, dims: usize, seed: u32) -> Result<Self, DoeError> {
        if n < 2 {
            return Err(DoeError::TooFewPoints { n, min: 2 });
        }
        if dims > MAX_DIMS {
            return Err(DoeError::TooManyDimensions {
                dims,
                max: MAX_DIMS,
            });
        }
        sobol::check_size(n, 2 * dims)?;
        Ok(Self {
            seed,
            a: DMatrix::from_fn(n, dims, |k, j| coordinate(k, j, seed)),
            b: DMatrix::from_fn(n, dims, |k, j| coordinate(k, dims + j, seed)),
        })
    }

    /// N, the number of base points (groups).
    pub fn base_points(&self) -> usize {
        self.a.nrows()
    }

    /// d, the number of parameters.
    pub fn dims(&self) -> usize {
        self.a.ncols()
    }

    /// The seed the design was made with.
    pub fn seed(&self) -> u32 {
        self.seed
    }

    /// d + 2, the rows of one group.
    pub fn group_len(&self) -> usize {
        self.dims() + 2
    }

    /// N (d + 2), the rows of the design (the model evaluations it needs).
    pub fn rows(&self) -> usize {
        self.base_points() * self.group_len()
    }

    /// Matrix A, (N, d), unit coordinates.
    pub fn a(&self) -> &DMatrix<f64> {
        &self.a
    }

    /// Matrix B, (N, d), unit coordinates.
    pub fn b(&self) -> &DMatrix<f64> {
        &self.b
    }

    /// The place of `row` (0..N (d + 2)); `None` past the end.
    pub fn role(&self, row: usize) -> Option<RowRole> {
        if row >= self.rows() {
            return None;
        }
        let (group, j) = (row / self.group_len(), row % self.group_len());
        let kind = match j {
            0 => RowKind::A,
            j if j == self.dims() + 1 => RowKind::B,
            j => RowKind::AB(j - 1),
        };
        Some(RowRole { group, kind })
    }

    /// The row index of a place; `None` for a group or a parameter that does not exist.
    pub fn row(&self, role: RowRole) -> Option<usize> {
        if role.group >= self.base_points() {
            return None;
        }
        let j = match role.kind {
            RowKind::A => 0,
            RowKind::AB(i) if i < self.dims() => i + 1,
            RowKind::AB(_) => return None,
            RowKind::B => self.dims() + 1,
        };
        Some(role.group * self.group_len() + j)
    }

    /// The unit coordinates of `row`, d values; `None` past the end.
    pub fn unit_row(&self, row: usize) -> Option<Vec<f64>> {
        let RowRole { group: k, kind } = self.role(row)?;
        Some(
            (0..self.dims())
                .map(|j| match kind {
                    RowKind::A => self.a[(k, j)],
                    RowKind::B => self.b[(k, j)],
                    RowKind::AB(i) if i == j => self.b[(k, j)],
                    RowKind::AB(_) => self.a[(k, j)],
                })
                .collect(),
        )
    }

    /// All rows in order, (N (d + 2), d) unit coordinates, ready for
    /// [`to_parameters`](crate::doe::to_parameters).
    pub fn unit_rows(&self) -> DMatrix<f64> {
        let (g, d) = (self.group_len(), self.dims());
        let mut out = DMatrix::zeros(self.rows(), d);
        for k in 0..self.base_points() {
            for j in 0..d {
                let (a, b) = (self.a[(k, j)], self.b[(k, j)]);
                out[(k * g, j)] = a;
                out[(k * g + d + 1, j)] = b;
                for i in 0..d {
                    out[(k * g + 1 + i, j)] = if i == j { b } else { a };
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn sizes_are_checked() {
        assert_eq!(
            SaltelliDesign::new(1, 2, 0).unwrap_err(),
            DoeError::TooFewPoints { n: 1, min: 2 }
        );
        assert_eq!(
            SaltelliDesign::new(8, 129, 0).unwrap_err(),
            DoeError::TooManyDimensions {
                dims: 129,
                max: 128
            }
        );
        assert_eq!(
            SaltelliDesign::new(8, 0, 0).unwrap_err(),
            DoeError::NoDimensions
        );
        assert!(SaltelliDesign::new(1 << 16, 1, 0).is_ok());
        assert!(matches!(
            SaltelliDesign::new((1 << 16) + 1, 1, 0).unwrap_err(),
            DoeError::TooManyPoints { .. }
        ));
    }

    /// A and B are the two halves of one 2d-dimensional Sobol' design.
    #[test]
    fn a_and_b_are_the_halves_of_one_sobol_design() {
        let s = SaltelliDesign::new(64, 3, 11).unwrap();
        let p = crate::doe::sobol(64, 6, 11).unwrap();
        assert_eq!(*s.a(), p.columns(0, 3).into_owned());
        assert_eq!(*s.b(), p.columns(3, 3).into_owned());
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]
        /// For any size: role and row invert each other over all rows; the rows are A_k, AB_i,k
        /// (A_k with coordinate i of B_k) and B_k in the documented order; unit_rows and
        /// unit_row agree.
        #[test]
        fn rows_are_where_the_order_says(n in 2usize..40, dims in 1usize..9, seed in any::<u32>()) {
            let s = SaltelliDesign::new(n, dims, seed).unwrap();
            prop_assert_eq!(s.rows(), n * (dims + 2));
            let all = s.unit_rows();
            for r in 0..s.rows() {
                let role = s.role(r).unwrap();
                prop_assert_eq!(s.row(role), Some(r));
                prop_assert_eq!(r / (dims + 2), role.group);
                let k = role.group;
                let row = s.unit_row(r).unwrap();
                for j in 0..dims {
                    prop_assert_eq!(all[(r, j)], row[j]);
                    let want = match role.kind {
                        RowKind::A => s.a()[(k, j)],
                        RowKind::B => s.b()[(k, j)],
                        RowKind::AB(i) if i == j => s.b()[(k, j)],
                        RowKind::AB(_) => s.a()[(k, j)],
                    };
                    prop_assert_eq!(row[j], want);
                }
            }
            prop_assert_eq!(s.role(0).unwrap().kind, RowKind::A);
            prop_assert_eq!(s.role(1).unwrap().kind, RowKind::AB(0));
            prop_assert_eq!(s.role(dims + 1).unwrap().kind, RowKind::B);
            prop_assert_eq!(s.role(s.rows()), None);
            prop_assert_eq!(s.row(RowRole { group: n, kind: RowKind::A }), None);
            prop_assert_eq!(s.row(RowRole { group: 0, kind: RowKind::AB(dims) }), None);
        }
    }
}
