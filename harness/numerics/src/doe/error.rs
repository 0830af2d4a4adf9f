//! What a design or an analysis refuses. Each error carries the offending value and says what is
//! allowed; none of these functions panics on a caller's input.

use super::distribution::DistributionError;

/// A design or an analysis that cannot be made from the given arguments.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DoeError {
    /// Fewer points than the design or the estimator needs.
    #[error("{n} points asked for; at least {min} are needed")]
    TooFewPoints {
        /// The number asked for.
        n: usize,
        /// The least allowed.
        min: usize,
    },
    /// More points than the Sobol' sequence holds (`sobol_burley` stops at 2^16).
    #[error("{n} points asked for; the Sobol' sequence holds at most {max}")]
    TooManyPoints {
        /// The number asked for.
        n: usize,
        /// The most allowed.
        max: usize,
    },
    /// A design of no dimension.
    #[error("a design of 0 dimensions asked for; at least 1 is needed")]
    NoDimensions,
    /// More dimensions than the Sobol' sequence has direction numbers for.
    #[error("{dims} dimensions asked for; at most {max} are available")]
    TooManyDimensions {
        /// The number asked for.
        dims: usize,
        /// The most allowed.
        max: usize,
    },
    /// A grid dimension with no level.
    #[error("dimension {dim} of the grid has 0 levels; at least 1 is needed")]
    NoLevels {
        /// The dimension (0-based).
        dim: usize,
    },
    /// A grid whose product of levels exceeds [`crate::doe::grid::MAX_GRID_POINTS`].
    #[error("levels {levels:?} make more than {max} grid points")]
    GridTooLarge {
        /// The levels per dimension.
        levels: Vec<usize>,
        /// The most points allowed.
        max: usize,
    },
    /// As many laws as columns are needed.
    #[error("{got} distributions given for {expected} columns; one a column is needed")]
    DistributionCount {
        /// Laws given.
        got: usize,
        /// Columns of the design.
        expected: usize,
    },
    /// A law that is invalid, or a unit coordinate it cannot map, in one column.
    #[error("column {column}: {error}")]
    Distribution {
        /// The column (parameter, 0-based).
        column: usize,
        /// What is wrong.
        #[source]
        error: DistributionError,
    },
    /// Outputs that do not match the design row for row.
    #[error("{got} outputs given for a design of {expected} rows; one a row is needed")]
    OutputLength {
        /// Outputs given.
        got: usize,
        /// Rows of the design.
        expected: usize,
    },
    /// A bootstrap of no resample.
    #[error("0 bootstrap resamples asked for; at least 1 is needed")]
    NoResamples,
    /// A confidence level outside (0, 1).
    #[error("confidence level {level} asked for; a level strictly between 0 and 1 is needed")]
    ConfidenceLevel {
        /// The level asked for.
        level: f64,
    },
    /// A zero-variance threshold that is negative or not finite.
    #[error("zero-variance threshold {value} asked for; a finite value >= 0 is needed")]
    ZeroVarianceThreshold {
        /// The threshold asked for.
        value: f64,
    },
}
