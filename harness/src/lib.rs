//! # covalid (harness)
//!
//! The only crate that knows formats: scenario TOML in; tables, JSON, CSV and NumPy files out;
//! the `covalid` command line. The numerics live in `covalid-model`.

pub mod analytical;
pub mod cli;
pub mod compare;
pub mod correlation;
pub mod export;
pub mod figures;
pub mod golden;
pub mod plot;
pub mod reach;
pub mod record;
pub mod report;
pub mod scenario;
pub mod signal;
pub mod twin;
pub mod validation;
pub mod verification;
pub mod workplane;
