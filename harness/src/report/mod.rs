//! Machine-readable reports: every `--json` output's types, together, as serde types with
//! JSON Schemas (schemars). Units are in the key names. Every top-level report carries
//! [`SCHEMA_VERSION`] as `schema_version`; the schemas are checked in under `docs/schemas/`
//! (one file per output, [`schemas`]), and a test fails when a type and its schema drift apart
//! or when an output does not validate.

pub mod check;
pub mod compliance;
pub mod correlate;
pub mod export;
pub mod frf;
pub mod frf_correlate;
pub mod identify;
pub mod lobes;
pub mod map;
pub mod modes;
pub mod run;
pub mod sensitivity;
pub mod study;
pub mod sweep;
pub mod update;
pub mod verdict;

pub use modes::*;

use schemars::JsonSchema;
use serde::Serialize;

/// The version of the JSON outputs' layout. Bumped when a field is renamed, removed or changes
/// meaning (added fields do not bump it). 2: covalid 0.2 (the verdict's pairing by shape,
/// extrapolated twin, verification table). 3: machines as data (every output names its
/// machine; per-limb lists of any length; platform and base joints instead of S and R joints;
/// scenario fields under `limb.` and `limbs.N.`).
pub const SCHEMA_VERSION: u32 = 3;

/// The machine an output is about: its topology and its limbs' joint sequences.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct MachineReport {
    /// As the literature names it: `3-RPS`, `3-PRS`, `2UPR-SPR`.
    pub topology: String,
    /// Each limb's joints, base to platform.
    pub limbs: Vec<LimbJointsReport>,
    /// Where the machine's numbers come from, as the scenario says.
    pub source: String,
}

/// One limb's joint sequence.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct LimbJointsReport {
    /// 1-based.
    pub limb: usize,
    /// Base to platform, e.g. `RPS`.
    pub joints: String,
    /// The actuated joint, e.g. `P` (empty for a passive limb).
    pub actuated: String,
}

impl MachineReport {
    /// The machine of `scenario`.
    pub fn of(scenario: &crate::scenario::Scenario) -> Self {
        Self {
            topology: scenario.topology.clone(),
            limbs: scenario
                .sequences
                .iter()
                .enumerate()
                .map(|(i, (joints, actuated))| LimbJointsReport {
                    limb: i + 1,
                    joints: joints.clone(),
                    actuated: actuated.clone(),
                })
                .collect(),
            source: scenario.machine_source.clone(),
        }
    }
}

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
        ("frf", schemars::schema_for!(frf::FrfReport)),
        (
            "correlate-frf",
            schemars::schema_for!(frf_correlate::FrfCorrelateReport),
        ),
        (
            "map-frf",
            schemars::schema_for!(compliance::ComplianceReport),
        ),
        ("lobes", schemars::schema_for!(lobes::LobesReport)),
        ("identify", schemars::schema_for!(identify::IdentifyReport)),
        ("lobes-map", schemars::schema_for!(lobes::LobesMapReport)),
        ("study", schemars::schema_for!(study::StudyReport)),
        (
            "study-shard",
            schemars::schema_for!(study::StudyShardReport),
        ),
        (
            "golden",
            schemars::schema_for!(crate::verification::golden::Golden),
        ),
    ]
}
