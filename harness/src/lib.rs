//! # covalid (harness)
//!
//! The only crate that knows formats: scenario TOML in; tables, JSON, CSV, NumPy files and
//! Rerun recordings out; the `covalid` command line. The two models it sets against each other
//! live in their own crates, `covalid-model` (the FE substructure model) and `covalid-twin`
//! (the independent twin), both built from the machine description of `covalid-machine`.
//!
//! One folder a capability, each with a short face in its `mod.rs`:
//!
//! - [`scenario`]: the machine description in files: the TOML read, checked and converted to
//!   SI once (`[limb]` shared, `[limbs.N]` per limb), the old form converted, field names;
//! - [`verification`]: one pose's FE-twin comparison and verdict, the verification table
//!   (analytical, external, other-code and non-regression rows), the golden files;
//! - [`calibration`]: measured modes in (CSV, universal files), correlation, Bayesian model
//!   updating, the virtual test rig;
//! - [`maps`]: work-plane maps and design sweeps, reach marks, their figures and plots;
//! - [`record`]: the Rerun recordings;
//! - [`report`]: every JSON output's types (with their schemas) and the other file exports;
//! - [`study`]: design studies: designs of experiments over scenario fields, evaluated whole
//!   or in shards, Parquet results, Sobol' indices;
//! - [`cli`]: the command line, a file a subcommand: it parses, calls the capabilities and
//!   prints; [`failure::Failure`] tells the user's input from the program's failure.

pub mod calibration;
pub mod cli;
pub mod failure;
pub mod identify;
/// Machining stability: milling stability lobes by the zero-order method ([`machining::lobes`]).
pub mod machining;
pub mod maps;
pub mod record;
pub mod report;
pub mod scenario;
pub mod study;
pub mod verification;

/// The generic numerics the harness shares with the twin (spectra, ESPRIT, MAC, pairing).
pub use covalid_numerics::{correlation, signal};
/// The independent twin.
pub use covalid_twin as twin;
