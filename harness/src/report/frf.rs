//! `covalid frf --json`: the tool point's FRF matrix per line from each source, with its
//! conventions named (`docs/schemas/frf.schema.json`).

use covalid_model::frf::C64;
use serde::Serialize;

/// Which form of the FRF to report.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Serialize, schemars::JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum Form {
    /// Displacement per force, m/N.
    Receptance,
    /// Velocity per force, m/(s N).
    Mobility,
    /// Acceleration per force, m/(s^2 N).
    Accelerance,
}

impl Form {
    /// The unit, SI.
    pub fn unit(self) -> &'static str {
        match self {
            Form::Receptance => "m/N",
            Form::Mobility => "m/(s N)",
            Form::Accelerance => "m/(s^2 N)",
        }
    }
    /// The receptance `h` at the Laplace variable `s` in this form.
    pub(crate) fn of(self, h: C64, s: C64) -> C64 {
        match self {
            Form::Receptance => h,
            Form::Mobility => h * s,
            Form::Accelerance => h * s * s,
        }
    }
}

/// One complex value, SI.
#[derive(Debug, Clone, Copy, Serialize, schemars::JsonSchema)]
pub struct Complex {
    pub re: f64,
    pub im: f64,
}

/// A peak of a diagonal entry's magnitude.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct Peak {
    /// "xx", "yy" or "zz".
    pub entry: String,
    pub frequency_hz: f64,
    /// |H| at the peak, in the form's unit.
    pub compliance: f64,
    /// By the half-power bandwidth; absent where a half-power point lies outside the band.
    /// For a windowed FRF (the hammer test's), the window's share is removed:
    /// `windowed_damping_ratio - 1 / (2 pi frequency_hz tau)`, as the window adds 1 / tau to
    /// every decay rate (exact on the pole; the half-power reading is itself approximate).
    pub damping_ratio: Option<f64>,
    /// For a windowed FRF, the half-power ratio as the windowed FRF shows it (the mode's own
    /// plus the window's); None without a window.
    pub windowed_damping_ratio: Option<f64>,
}

/// One source's FRF.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct Source {
    /// What computed it.
    pub method: String,
    /// `h[line][out][in]`, the form's unit.
    pub h: Vec<[[Complex; 3]; 3]>,
    pub peaks: Vec<Peak>,
}

/// The hammer test's settings and its comparison.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct HammerReport {
    /// Exponential window exp(-t / tau) on the response, s; every pole moved by -1 / tau.
    pub window_tau_s: f64,
    pub record_s: f64,
    pub sample_interval_s: f64,
    pub impulse_n_s: f64,
    /// The test measures H at s = 1 / tau + i w: the rapier twin's H1 there.
    pub twin_hammer: Source,
    /// The FE model's direct solution at the same s.
    pub fe_at_window: Source,
    /// FRAC of the rapier H1 against the FE model at the window's s, per diagonal entry.
    pub frac_xx_yy_zz: [f64; 3],
}

/// `covalid frf --json`.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct FrfReport {
    /// The JSON layout's version ([`crate::report::SCHEMA_VERSION`]).
    pub schema_version: u32,
    pub scenario: String,
    pub covalid_version: &'static str,
    /// The machine: its topology and its limbs' joint sequences.
    pub machine: crate::report::MachineReport,
    pub pose: crate::scenario::PoseSpec,
    pub form: Form,
    pub unit: &'static str,
    pub convention: &'static str,
    pub damping: String,
    pub frequencies_hz: Vec<f64>,
    /// The tool point from A, base frame, mm.
    pub tool_point_base_mm: [f64; 3],
    /// The tool frame's x, y, z axes (the platform's u, v, w) in base coordinates.
    pub tool_frame_base: [[f64; 3]; 3],
    /// The highest frequency the FE mesh resolves (modes within 1 % of a mesh twice as fine).
    pub resolved_up_to_hz: f64,
    pub direct: Source,
    pub modal: Source,
    pub twin: Option<Source>,
    /// FRAC of the twin's linear receptance against the direct solution, per diagonal entry.
    pub twin_frac_xx_yy_zz: Option<[f64; 3]>,
    pub hammer: Option<HammerReport>,
}
