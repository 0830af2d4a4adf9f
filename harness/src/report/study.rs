//! `covalid study --json` (and `study.json`), `covalid study merge --json`, and a shard's
//! `covalid study --shard I --of N --json`.

use std::collections::BTreeMap;

use schemars::JsonSchema;
use serde::Serialize;

/// A whole study's summary (an unsharded run, or the merge of its shards).
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct StudyReport {
    /// The JSON layout's version ([`super::SCHEMA_VERSION`]).
    pub schema_version: u32,
    /// The study's name.
    pub study: String,
    pub description: String,
    /// The scenario every design varies.
    pub scenario: String,
    /// The machine: its topology and its limbs' joint sequences.
    pub machine: super::MachineReport,
    /// The covalid version that computed the rows.
    pub covalid_version: String,
    /// SHA-256 of the study's canonical content, its scenario's text and the version (hex).
    pub study_hash: String,
    pub sampling: SamplingReport,
    pub parameters: Vec<StudyParameterReport>,
    /// Per output column: its unit and its spread over the designs that computed it.
    pub outputs: Vec<StudyOutputReport>,
    /// Rows of the design (every one is a row of the results).
    pub designs: usize,
    /// Designs with every output.
    pub ok: usize,
    /// Designs the scenario validation (or an output's pose or cut) refused.
    pub refused: usize,
    /// Designs a solver failed on.
    pub failed: usize,
    /// Shards the rows were computed in (1: unsharded).
    pub shards: usize,
    /// Wall time of the evaluation, s (summed over shards).
    pub evaluation_s: f64,
    /// designs / evaluation_s: designs a second on one machine.
    pub designs_per_second: f64,
    /// The first refused or failed designs (at most 20), with their reasons.
    pub not_ok: Vec<NotOkReport>,
    /// Sobol' indices (sensitivity = true): per output, per parameter field, `first` and
    /// `total` each as `[estimate, low, high]` (the bootstrap percentile interval at
    /// `sampling.confidence`); dimensionless; null ends where no resample had a variance.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sobol: Option<BTreeMap<String, BTreeMap<String, IndexPairReport>>>,
    /// Per output: what the indices rest on.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sobol_details: Option<BTreeMap<String, SobolDetailsReport>>,
    /// The files written, relative to the output folder.
    pub files: Vec<String>,
}

/// How the designs were drawn.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct SamplingReport {
    /// `sobol`, `lhs`, `grid` or `saltelli`.
    pub method: String,
    /// Rows of the design.
    pub rows: usize,
    /// Saltelli's base points N (rows = N (d + 2)).
    pub base_points: Option<usize>,
    pub seed: u32,
    /// A grid's levels per parameter.
    pub levels: Option<Vec<usize>>,
    /// The indices' bootstrap resamples (saltelli).
    pub resamples: Option<usize>,
    /// Their intervals' confidence level (saltelli).
    pub confidence: Option<f64>,
}

/// One parameter.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct StudyParameterReport {
    /// The scenario field.
    pub field: String,
    /// Its unit (all values below are in it).
    pub unit: String,
    /// `uniform`, `log-uniform`, `normal` or `log-normal`.
    pub distribution: String,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub mean: Option<f64>,
    pub std: Option<f64>,
    /// Its value in the scenario.
    pub nominal: f64,
}

/// One output column.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct StudyOutputReport {
    /// Its column, unit in the name.
    pub name: String,
    pub unit: String,
    pub description: String,
    /// Designs with a finite value.
    pub computed: usize,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub mean: Option<f64>,
    /// Sample standard deviation.
    pub std: Option<f64>,
}

/// A design that was not ok.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct NotOkReport {
    pub index: usize,
    /// `refused` or `failed`.
    pub status: String,
    pub reason: String,
}

/// One parameter's indices of one output.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct IndexPairReport {
    /// First-order S_i: [estimate, low, high].
    pub first: [Option<f64>; 3],
    /// Total ST_i: [estimate, low, high].
    pub total: [Option<f64>; 3],
}

/// What one output's indices rest on.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct SobolDetailsReport {
    /// Base points whose rows all computed.
    pub groups_used: usize,
    /// Base points dropped because one of their rows did not.
    pub groups_dropped: usize,
    /// The output's mean over the kept A and B rows (output unit).
    pub mean: Option<f64>,
    /// Their variance (output unit squared).
    pub variance: Option<f64>,
    /// Why there are no indices (a constant output, too few groups), when there are none.
    pub undefined: Option<String>,
}

/// One shard's run.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct StudyShardReport {
    /// The JSON layout's version ([`super::SCHEMA_VERSION`]).
    pub schema_version: u32,
    pub study: String,
    pub machine: super::MachineReport,
    pub covalid_version: String,
    pub study_hash: String,
    /// 0-based.
    pub shard: usize,
    pub of: usize,
    /// The design rows of this shard, [start, end).
    pub rows: [usize; 2],
    pub designs: usize,
    pub ok: usize,
    pub refused: usize,
    pub failed: usize,
    /// Wall time, s (0 when skipped).
    pub elapsed_s: f64,
    pub designs_per_second: f64,
    /// The part file written (or found).
    pub part: String,
    /// The part existed and was kept (no --force).
    pub skipped: bool,
}
