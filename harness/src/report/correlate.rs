//! `covalid correlate --json`: the FE model against measured modes, pose by pose.

use schemars::JsonSchema;
use serde::Serialize;

use crate::scenario::PoseSpec;

/// One measured mode and its FE partner.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct PairReport {
    /// The measured mode's number at the pose.
    pub measured_mode: usize,
    pub measured_hz: f64,
    pub std_hz: f64,
    /// The FE partner (1-based), if any within the window.
    pub fe_mode: Option<usize>,
    pub fe_hz: Option<f64>,
    /// (FE - measured) / measured, percent.
    pub difference_pct: Option<f64>,
    /// (FE - measured) / standard deviation.
    pub normalised: Option<f64>,
    /// The pair's MAC at the sensors (its shape measured).
    pub mac: Option<f64>,
    /// "shape" (its shape measured: by MAC, at least the least MAC) or "frequency" (its shape
    /// not measured: by frequency, in order, among the FE modes the shapes left).
    pub paired_by: String,
    /// FE modes (1-based) frequency alone cannot tell from the partner (pairing by frequency).
    pub ambiguous_with: Vec<usize>,
    /// The partner's degenerate cluster of FE modes (1-based; empty for a simple mode): its
    /// MAC is the measured shape's with the cluster's span.
    pub fe_cluster: Vec<usize>,
    /// Why there is no partner (none: paired).
    pub unpaired: Option<String>,
}

/// COMAC of one sensor.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct SensorComac {
    pub sensor: String,
    pub comac: f64,
}

/// One pose's correlation.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct PoseCorrelationReport {
    pub pose: PoseSpec,
    /// "shape" (every mode by MAC), "frequency" (no shape measured) or "mixed" (each pair
    /// says how it was paired).
    pub paired_by: String,
    /// The FE modes considered, Hz.
    pub fe_hz: Vec<f64>,
    pub pairs: Vec<PairReport>,
    /// MAC of each measured mode (rows) against each FE mode considered; null in the row of
    /// a mode measured without a shape.
    pub mac_matrix: Option<Vec<Vec<Option<f64>>>>,
    pub comac: Option<Vec<SensorComac>>,
    /// The FE modes' autoMAC at the sensors.
    pub automac: Option<Vec<Vec<f64>>>,
    /// The largest autoMAC between two paired FE modes, and which (1-based).
    pub worst_automac: Option<(f64, usize, usize)>,
}

/// `covalid correlate --json`.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct CorrelateReport {
    /// The JSON layout's version ([`super::SCHEMA_VERSION`]).
    pub schema_version: u32,
    pub scenario: String,
    /// The machine: its topology and its limbs' joint sequences.
    pub machine: super::MachineReport,
    pub measured: String,
    pub sensors: Vec<String>,
    /// Relative half-width of the pairing window.
    pub window: f64,
    /// The least MAC of a pair (shapes measured).
    pub min_mac: f64,
    pub poses: Vec<PoseCorrelationReport>,
    /// How many measured modes have no partner (each says why in its pair).
    pub unpaired: usize,
}
