//! The numerical kernel of design studies: points in the unit hypercube, the laws that map a
//! unit coordinate to a parameter's value, Saltelli's design for variance-based sensitivity and
//! the Sobol' indices estimated from its outputs.
//!
//! Nothing here evaluates a model. A study draws unit points ([`sobol()`], [`lhs()`],
//! [`grid()`], or a [`SaltelliDesign`]), maps them to parameter values through one
//! [`Distribution`] a column ([`to_parameters`]), evaluates the rows wherever it likes (in
//! shards, in any order) and hands the outputs back in row order ([`sobol_indices`]).
//! Every design is a pure function of its arguments and its seed: a shard that rebuilds a
//! design with the same arguments holds the same points.
//!
//! - [`sobol`](mod@sobol): the Owen-scrambled Sobol' sequence of the `sobol_burley`
//!   crate (Burley, "Practical hash-based Owen scrambling", JCGT 2020; Joe and Kuo's
//!   direction numbers);
//! - [`lhs`](mod@lhs): Latin hypercube sampling (McKay, Beckman and Conover 1979);
//! - [`grid`](mod@grid): full factorial grids that include both ends;
//! - [`distribution`]: uniform, log-uniform, normal and log-normal laws by their quantile
//!   functions;
//! - [`saltelli`]: the A, B and AB_i matrices of Saltelli et al. (2010) and the order of their
//!   rows;
//! - [`indices`]: first-order (Saltelli et al. 2010) and total (Jansen 1999) Sobol' indices with
//!   bootstrap percentile intervals, and what happens to failed evaluations;
//! - [`error`]: what a design or an analysis refuses, with the value and what is allowed.

pub mod distribution;
pub mod error;
pub mod grid;
pub mod indices;
pub mod lhs;
pub mod saltelli;
pub mod sobol;

#[cfg(test)]
mod reference_tests;

pub use distribution::{Distribution, DistributionError, to_parameters};
pub use error::DoeError;
pub use grid::{grid, grid_uniform};
pub use indices::{
    Estimates, Indices, IndicesParams, ParameterIndices, SobolIndices, Undefined, sobol_indices,
};
pub use lhs::lhs;
pub use saltelli::{RowKind, RowRole, SaltelliDesign};
pub use sobol::sobol;
