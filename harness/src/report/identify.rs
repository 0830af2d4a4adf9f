//! `covalid identify --json` (`docs/schemas/identify.schema.json`): the modes identified from
//! measured FRFs, pose by pose, with the stabilisation diagram, each FRF's FRAC against the
//! identified model and what was done about the window. `identify` fills them in.

use serde::Serialize;

use crate::scenario::PoseSpec;

pub use super::frf_correlate::{Axes, Window};

/// `covalid identify --json`.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct IdentifyReport {
    /// The JSON layout's version ([`super::SCHEMA_VERSION`]).
    pub schema_version: u32,
    pub covalid_version: &'static str,
    /// The universal files read, as given.
    pub files: Vec<String>,
    /// The scenario given (for the sensors' frames and node positions), if any.
    pub scenario: Option<String>,
    /// Its machine, if a scenario was given: identification itself needs no model.
    pub machine: Option<super::MachineReport>,
    /// Units and conventions of every number below.
    pub convention: &'static str,
    /// The stabilisation and selection limits (the kernel's defaults; their reasons are on
    /// `covalid_numerics::identification::{StabilityCriteria, SelectionParams}`).
    pub criteria: CriteriaReport,
    /// The highest pLSCF model order asked for.
    pub max_order: usize,
    /// True when every pose has at least one identified mode located to half its frequency
    /// (exit 0); false: some pose's diagram had no stable pole that held over enough orders,
    /// or none located (exit 1, no file written).
    pub identified: bool,
    /// One object a pose, in the order of its first record.
    pub poses: Vec<PoseIdentifyReport>,
}

/// The limits a pole must meet to be stable and a cluster to be a mode.
#[derive(Debug, Clone, Copy, Serialize, schemars::JsonSchema)]
pub struct CriteriaReport {
    /// Frequency agreement with the previous order, relative.
    pub freq_rel: f64,
    /// Damping-ratio agreement with the previous order, relative.
    pub damping_rel: f64,
    /// Least MAC of the participation vectors with the previous order's.
    pub mac_min: f64,
    /// Largest damping ratio of a physically possible pole.
    pub max_damping: f64,
    /// Least share of the diagram's orders a cluster of stable poles must hold to be a mode.
    pub min_order_share: f64,
    /// sigma_2 / sigma_1 of a residue matrix above which a mode is probably two.
    pub coincidence_ratio: f64,
}

/// A translational DOF of the records.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct DofReport {
    /// Node label (record 6).
    pub node: i32,
    /// "+X", "+Y" or "+Z" of the records' axes.
    pub direction: &'static str,
}

/// One pose.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct PoseIdentifyReport {
    pub pose: PoseSpec,
    /// The frame of the records' X, Y, Z.
    pub axes: Axes,
    /// The records' window.
    pub window: Window,
    /// The window's share removed from the poles.
    pub window_removed: WindowRemoved,
    /// Responses (the rows of every line's FRF matrix), in the order of their first record.
    pub outputs: Vec<DofReport>,
    /// References (its columns).
    pub inputs: Vec<DofReport>,
    /// The band identified: its lowest and highest line, Hz.
    pub band_hz: [f64; 2],
    /// Lines in the band.
    pub band_lines: usize,
    /// The identified modes, ascending in frequency (empty: no pole stabilised).
    pub modes: Vec<ModeReport>,
    /// The stabilisation diagram (poles of the data as measured: with a window, before its
    /// share is removed).
    pub stabilisation: StabilisationReport,
    /// FRAC of each FRF against the identified model over the band (1: the model reproduces
    /// the record's shape over frequency).
    pub frac: Vec<FracReport>,
    /// The LSFD design matrix's condition number (column-scaled).
    pub lsfd_condition: f64,
    /// Whether the output-error refinement of the poles was accepted (it lowered the misfit).
    pub poles_refined: bool,
}

/// What was done about the window.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct WindowRemoved {
    /// The window's time constant, s (None: no window).
    pub tau_s: Option<f64>,
    /// The shift added back to every mode's pole's real part, 1/s (0 without a window).
    pub shift_per_s: f64,
    /// In words.
    pub sentence: String,
}

/// One identified mode.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct ModeReport {
    /// 1-based at the pose, ascending in frequency (the frequencies file's `mode`).
    pub mode: usize,
    /// Undamped natural frequency |s| / (2 pi) of the window-corrected pole, Hz.
    pub frequency_hz: f64,
    /// The standard deviation written to the frequencies file, Hz: the spread over the
    /// orders and the fit's standard deviation in quadrature, at least 1e-6 of the frequency.
    pub std_hz: f64,
    /// Written to the frequencies file (and the shapes files): false when `std_hz` exceeds
    /// half the frequency, which `correlate` and `update` refuse as a mode not located.
    pub written: bool,
    /// Sample standard deviation of the frequency over the cluster's orders, Hz.
    pub order_spread_hz: f64,
    /// The refined pole's linearised standard deviation of frequency, Hz (None without an
    /// accepted refinement).
    pub fit_std_hz: Option<f64>,
    /// Damping ratio -Re s / |s| of the window-corrected pole (fraction, not percent).
    pub damping_ratio: f64,
    /// Spread of the damping ratio over the cluster's orders.
    pub damping_order_spread: f64,
    /// The refined pole's linearised standard deviation of damping ratio.
    pub fit_std_damping: Option<f64>,
    /// The window-corrected pole, rad/s: `[re, im]`.
    pub pole_rad_per_s: [f64; 2],
    /// Modal phase collinearity of the complex shape, 0 to 1 (1: a real mode).
    pub mpc: f64,
    /// Mean phase deviation of the complex shape, degrees (0: a real mode).
    pub mpd_deg: f64,
    /// One mode, or probably two coincident ones.
    pub multiplicity: MultiplicityReport,
    /// The complex shape, rotated to its best real line and scaled to a largest entry of
    /// magnitude 1, one entry a response.
    pub shape: Vec<ShapeEntry>,
    /// The cluster's poles (one an order), its share of the orders and its lowest and highest
    /// order.
    pub cluster_poles: usize,
    pub order_share: f64,
    pub orders: [usize; 2],
}

/// One response's entry of a shape.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct ShapeEntry {
    pub node: i32,
    /// "+X", "+Y" or "+Z" of the records' axes.
    pub direction: &'static str,
    pub re: f64,
    pub im: f64,
}

/// Whether a mode is one or probably two.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum MultiplicityReport {
    /// The residue matrix is rank one.
    Single { singular_value_ratio: f64 },
    /// The residue matrix is not rank one: probably two coincident modes, reported as one.
    ProbablyCoincident { singular_value_ratio: f64 },
    /// One reference: the diagram cannot tell one mode from two coincident ones.
    Undetermined,
}

/// The stabilisation diagram.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct StabilisationReport {
    /// The model orders, ascending.
    pub orders: Vec<usize>,
    /// Every physically possible pole kept, by order then frequency.
    pub poles: Vec<DiagramPoleReport>,
    /// Poles dropped as not physical (damping at or below 0 or above `max_damping`, or
    /// outside the band).
    pub dropped: usize,
}

/// A pole of the diagram.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct DiagramPoleReport {
    pub order: usize,
    /// |s| / (2 pi), Hz (of the data as measured).
    pub frequency_hz: f64,
    /// -Re s / |s| (of the data as measured).
    pub damping_ratio: f64,
    /// "stable" (frequency, damping and vector agree with the previous order), "frequency_damping",
    /// "frequency_vector", "frequency" or "new".
    pub status: &'static str,
    /// The PolyMAX marker: s, d, v, f or o.
    pub marker: char,
}

/// FRAC of one FRF against the identified model.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct FracReport {
    /// The record's file and its 1-based index among the file's datasets 58.
    pub file: String,
    pub record: usize,
    pub output: DofReport,
    pub input: DofReport,
    pub frac: f64,
}
