//! The numerical kernel of design studies: points in the unit hypercube, the laws that map a
//! unit coordinate to a parameter's value, Saltelli's design for variance-based sensitivity and
//! the Sobol' indices estimated from its outputs.
//!
//! Nothing here evaluates a model. A study draws unit points ([`sobol()`], [`lhs()`],
//! [`grid()`]), maps them to parameter values through one [`Distribution`] a column
//! ([`to_parameters`]) and evaluates the rows wherever it likes. Every design is a pure
//! function of its arguments and its seed: a shard that rebuilds a design with the same
//! arguments holds the same points.
//!
//! - [`sobol`](mod@sobol): the Owen-scrambled Sobol' sequence of the `sobol_burley`
//!   crate (Burley, "Practical hash-based Owen scrambling", JCGT 2020; Joe and Kuo's
//!   direction numbers);
//! - [`lhs`](mod@lhs): Latin hypercube sampling (McKay, Beckman and Conover 1979);
//! - [`grid`](mod@grid): full factorial grids that include both ends;
//! - [`distribution`]: uniform, log-uniform, normal and log-normal laws by their quantile
//!   functions;
//! - [`error`]: what a design or an analysis refuses, with the value and what is allowed.

pub mod distribution;
pub mod error;
pub mod grid;
pub mod lhs;
pub mod sobol;

pub use distribution::{Distribution, DistributionError, to_parameters};
pub use error::DoeError;
pub use grid::{grid, grid_uniform};
pub use lhs::lhs;
pub use sobol::sobol;
