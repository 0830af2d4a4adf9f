//! Machine-readable reports: every `--json` output's types, together, as serde types with
//! JSON Schemas (schemars). Units are in the key names. Every top-level report carries
//! [`SCHEMA_VERSION`] as `schema_version`; the schemas are checked in under `docs/schemas/`
//! (one file per output, [`schemas`]), and a test fails when a type and its schema drift apart
//! or when an output does not validate.

pub mod check;
pub mod correlate;
pub mod map;
pub mod modes;
pub mod run;
pub mod sensitivity;
pub mod sweep;
pub mod update;
pub mod verdict;

pub use modes::*;

/// The version of the JSON outputs' layout. Bumped when a field is renamed, removed or changes
/// meaning (added fields do not bump it). 2: covalid 0.2 (the verdict's pairing by shape,
/// extrapolated twin, verification table).
pub const SCHEMA_VERSION: u32 = 2;

/// Every output's schema, by the name of its file under `docs/schemas/` (without
/// `.schema.json`).
pub fn schemas() -> Vec<(&'static str, schemars::Schema)> {
    vec![
        ("modes", schemars::schema_for!(modes::ModesReport)),
        ("run", schemars::schema_for!(run::RunReport)),
        ("check", schemars::schema_for!(check::CheckReport)),
        ("map", schemars::schema_for!(map::MapReport)),
        ("sweep", schemars::schema_for!(sweep::SweepReport)),
        (
            "sensitivity",
            schemars::schema_for!(sensitivity::SensitivityReport),
        ),
        (
            "correlate",
            schemars::schema_for!(correlate::CorrelateReport),
        ),
        ("update", schemars::schema_for!(update::UpdateReport)),
        ("golden", schemars::schema_for!(crate::golden::Golden)),
    ]
}
