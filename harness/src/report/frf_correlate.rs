//! `covalid correlate --frf --json`: measured tool-point FRFs against the FE model
//! (`docs/schemas/correlate-frf.schema.json`), pose by pose; `calibration::frf_correlate`
//! fills them in, `calibration::frf_ids` reads and writes a record's window and axes.

use serde::Serialize;

/// `covalid correlate --frf --json`.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct FrfCorrelateReport {
    /// The JSON layout's version ([`super::SCHEMA_VERSION`]).
    pub schema_version: u32,
    pub scenario: String,
    pub covalid_version: &'static str,
    /// The machine: its topology and its limbs' joint sequences.
    pub machine: super::MachineReport,
    /// The universal file read.
    pub measured: String,
    pub convention: &'static str,
    /// What is judged and by how much (each limit's reason: `calibration::frf_correlate`).
    pub tolerances: FrfTolerances,
    /// Every judged quantity outside its limit; empty: the measured FRFs agree.
    pub findings: Vec<FrfFinding>,
    pub poses: Vec<PoseFrfCorrelation>,
}

/// The limits `correlate --frf` judges by (defaults and their reasons:
/// `calibration::frf_correlate::FrfTolerances::default`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, schemars::JsonSchema)]
pub struct FrfTolerances {
    /// The least FRAC of a judged FRF (shape over frequency, blind to scale and sign).
    pub min_frac: f64,
    /// The least median over a pose's lines of CSAC (shape and sign at a line, blind to scale).
    pub min_csac: f64,
    /// The least median over a pose's lines of CSF (shape, sign and amplitude at a line).
    pub min_csf: f64,
    /// The largest |frequency gap| of a judged FE peak and its measured partner, percent.
    pub max_frequency_gap_pct: f64,
    /// The largest |compliance gap| (|H| at the peaks), percent of the FE's.
    pub max_compliance_gap_pct: f64,
    /// The largest |amplitude ratio - 1| of a judged FRF (its root-sum-square level over the
    /// lines against the FE's), percent: a stiffness off moves an FRF's level below and
    /// between its resonances, where the peaks do not show it.
    pub max_amplitude_gap_pct: f64,
    /// An FRF is judged when its FE or its measured peak reaches this share of the pose's
    /// largest FE or measured peak.
    pub judged_share: f64,
}

/// One judged quantity outside its limit.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct FrfFinding {
    /// The pose's 1-based index in `poses`.
    pub pose: usize,
    /// The record (1-based among the file's datasets 58); None for a pose's CSAC or CSF.
    pub record: Option<usize>,
    /// "frac", "sign" (a judged FRF's sign correlation below 0), "amplitude", "csac", "csf",
    /// "frequency_gap", "compliance_gap" or "no_measured_peak".
    pub quantity: &'static str,
    /// Its value (percent for the gaps; NaN where no measured peak was found).
    pub value: f64,
    /// The limit it is outside.
    pub limit: f64,
    /// A sentence for people, naming the FRF and a likely cause.
    pub message: String,
}

/// The window of a record (see the module's doc).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, schemars::JsonSchema)]
#[serde(rename_all = "lowercase", tag = "kind")]
pub enum Window {
    /// H on the frequency axis, s = i w.
    None,
    /// H at s = 1 / tau + i w.
    Exponential {
        /// The window's time constant, s (> 0).
        tau_s: f64,
    },
}

impl Window {
    /// The time constant (None: no window), as `covalid_twin::response::s_of` takes it.
    pub fn tau_s(self) -> Option<f64> {
        match self {
            Window::None => None,
            Window::Exponential { tau_s } => Some(tau_s),
        }
    }
}

/// The frame of a record's X, Y, Z directions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, schemars::JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum Axes {
    /// The tool frame: the platform's u, v, w at the pose.
    Tool,
    /// The base frame.
    Base,
}

/// Minimum and median of a list (both NaN when empty).
#[derive(Debug, Clone, Copy, Serialize, schemars::JsonSchema)]
pub struct Summary {
    pub min: f64,
    pub median: f64,
}

impl Summary {
    pub fn of(v: &[f64]) -> Self {
        let mut s: Vec<f64> = v.to_vec();
        s.sort_by(f64::total_cmp);
        let n = s.len();
        let median = match n {
            0 => f64::NAN,
            _ if n % 2 == 1 => s[n / 2],
            _ => 0.5 * (s[n / 2 - 1] + s[n / 2]),
        };
        Summary {
            min: s.first().copied().unwrap_or(f64::NAN),
            median,
        }
    }
}

/// An FE peak and its measured partner.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct PeakGap {
    pub fe_hz: f64,
    /// |H| of the FE at its peak, the form's unit.
    pub fe_compliance: f64,
    /// The measured partner's (None: no measured peak within `calibration::frf_correlate::PEAK_WINDOW`).
    pub measured_hz: Option<f64>,
    pub measured_compliance: Option<f64>,
    /// (measured - FE) / FE, percent.
    pub frequency_gap_pct: Option<f64>,
    pub compliance_gap_pct: Option<f64>,
}

/// One FRF's comparison.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct FrfPair {
    /// The record's 1-based index among the file's datasets 58.
    pub record: usize,
    /// "x", "y" or "z" of the pose's axes.
    pub output: &'static str,
    pub input: &'static str,
    pub frac: f64,
    /// Re(sum conj(H_FE) H_meas) / (|H_FE| |H_meas|) over the lines, -1 to 1: the sign FRAC
    /// (its square's modulus) hides; near -1 for a record whose direction is reversed.
    pub sign_correlation: f64,
    /// |H_meas| / |H_FE| over the lines (root-sum-square ratio): the scale FRAC hides.
    pub amplitude_ratio: f64,
    /// Its measured peak over the pose's largest measured peak.
    pub peak_share: f64,
    /// Its FE peak over the pose's largest FE peak.
    pub fe_peak_share: f64,
    /// Whether it is judged: its FE or its measured peak share at least the tolerances'
    /// `judged_share`.
    pub judged: bool,
    /// Which share made it judged: "fe", "measured", "both"; "neither" when not judged.
    pub judged_by: &'static str,
    pub peaks: Vec<PeakGap>,
}

/// One pose's comparison.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct PoseFrfCorrelation {
    pub pose: crate::scenario::PoseSpec,
    pub node: i32,
    pub axes: Axes,
    pub window: Window,
    /// "receptance", "mobility" or "accelerance".
    pub form: &'static str,
    pub frequencies_hz: Vec<f64>,
    pub frfs: Vec<FrfPair>,
    /// Per line, over all the pose's FRFs as one vector.
    pub csac: Vec<f64>,
    pub csf: Vec<f64>,
    pub frac_summary: Summary,
    pub csac_summary: Summary,
    pub csf_summary: Summary,
}

impl FrfCorrelateReport {
    /// The tables for people: per pose, each FRF's FRAC, sign, scale and peaks, the pose's
    /// CSAC and CSF; then every finding.
    pub fn table(&self) -> String {
        use std::fmt::Write as _;
        let t = &self.tolerances;
        let mut s = String::new();
        let _ = writeln!(
            s,
            "{}: FRF correlation with {} ({} poses). Judged: FRAC >= {}, sign, level within {} \
             %, median CSAC >= {}, median CSF >= {}, peak frequency within {} %, peak |H| within \
             {} %; an FRF is judged when its FE or measured peak reaches {} of the pose's largest",
            self.scenario,
            self.measured,
            self.poses.len(),
            t.min_frac,
            t.max_amplitude_gap_pct,
            t.min_csac,
            t.min_csf,
            t.max_frequency_gap_pct,
            t.max_compliance_gap_pct,
            t.judged_share
        );
        for p in &self.poses {
            let _ = writeln!(
                s,
                "\n== psi {} deg, theta {} deg, z {} mm: node {}, {} in SI, axes {:?}, {}, {} \
                 lines {:.2} to {:.2} Hz",
                p.pose.psi_deg,
                p.pose.theta_deg,
                p.pose.z_mm,
                p.node,
                p.form,
                p.axes,
                match p.window {
                    Window::None => "no window (s = i w)".to_string(),
                    Window::Exponential { tau_s } => format!(
                        "windowed: exponential tau {tau_s:.5} s (FE at s = 1/tau + i w; every \
                         decay rate is 1/tau = {:.1} /s larger)",
                        1.0 / tau_s
                    ),
                },
                p.frequencies_hz.len(),
                p.frequencies_hz[0],
                p.frequencies_hz[p.frequencies_hz.len() - 1]
            );
            let _ = writeln!(
                s,
                "{:>4} {:>5} {:>9} {:>6} {:>9} {:>7} {:>7} {:>8}  {:>10} {:>10} {:>8} {:>9}",
                "FRF",
                "H",
                "FRAC",
                "sign",
                "scale",
                "share",
                "FE shr",
                "judged",
                "FE pk Hz",
                "meas Hz",
                "df %",
                "d|H| %"
            );
            for f in &p.frfs {
                let head = format!(
                    "{:>4} {:>5} {:>9.5} {:>6.3} {:>9.3e} {:>7.4} {:>7.4} {:>8}",
                    f.record,
                    format!("{}{}", f.output, f.input),
                    f.frac,
                    f.sign_correlation,
                    f.amplitude_ratio,
                    f.peak_share,
                    f.fe_peak_share,
                    if f.judged { f.judged_by } else { "no" }
                );
                if f.peaks.is_empty() {
                    let why = if f.judged {
                        "(no FE peak in the band)"
                    } else {
                        "(not judged: neither the FE nor the test shows this coupling)"
                    };
                    let _ = writeln!(s, "{head}  {why}");
                }
                for (k, g) in f.peaks.iter().enumerate() {
                    let lead = if k == 0 {
                        head.clone()
                    } else {
                        " ".repeat(head.len())
                    };
                    let opt =
                        |v: Option<f64>, d: usize| v.map_or("-".into(), |v| format!("{v:.d$}"));
                    let _ = writeln!(
                        s,
                        "{lead}  {:>10.3} {:>10} {:>8} {:>9}",
                        g.fe_hz,
                        opt(g.measured_hz, 3),
                        opt(g.frequency_gap_pct, 3),
                        opt(g.compliance_gap_pct, 2)
                    );
                }
            }
            let _ = writeln!(
                s,
                "FRAC of the judged FRFs: min {:.5}, median {:.5}; per line over all {} FRFs: \
                 CSAC min {:.5}, median {:.5}; CSF min {:.5}, median {:.5}",
                p.frac_summary.min,
                p.frac_summary.median,
                p.frfs.len(),
                p.csac_summary.min,
                p.csac_summary.median,
                p.csf_summary.min,
                p.csf_summary.median
            );
        }
        let _ = writeln!(s);
        if self.findings.is_empty() {
            let _ = writeln!(s, "every judged quantity within its limit");
        } else {
            for f in &self.findings {
                let _ = writeln!(s, "pose {}: {}", f.pose, f.message);
            }
            let _ = writeln!(
                s,
                "{} judged quantities outside their limits: DISAGREEMENT",
                self.findings.len()
            );
        }
        s
    }
}
