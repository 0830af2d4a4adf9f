//! # covalid (harness)
//!
//! The only crate that knows formats: scenario TOML in; tables, JSON, CSV and NumPy files out;
//! the `covalid` command line. The numerics live in `covalid-model`.

pub mod analytical;
pub mod cli;
pub mod compare;
pub mod correlate;
pub mod correlation;
pub mod export;
pub mod fields;
pub mod figures;
pub mod golden;
pub mod measured;
pub mod plot;
pub mod reach;
pub mod record;
pub mod report;
pub mod scenario;
pub mod sensors;
pub mod signal;
pub mod twin;
pub mod uff;
pub mod updating;
pub mod validation;
pub mod verification;
pub mod virtual_test;
pub mod workplane;
