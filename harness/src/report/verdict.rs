//! The verdict at one pose: each compared FE mode against the twin, with the checks it was
//! judged by. Built by [`crate::verification::compare`].

use schemars::JsonSchema;
use serde::Serialize;

/// How a check compares its computed value with its reference.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Rule {
    /// |computed / reference - 1| * 100 <= tolerance (percent).
    RelativePct,
    /// computed >= tolerance.
    AtLeast,
    /// computed <= tolerance.
    AtMost,
}

/// One tested quantity of the verdict.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct Check {
    /// What is tested, e.g. `f1: FE vs the twin at convergence`.
    pub quantity: String,
    /// Where the reference value comes from, e.g. `twin extrapolated (N = 10, 20, 40)`.
    pub reference_source: String,
    /// The reference value (absent for an `at-least` or `at-most` check).
    pub reference: Option<f64>,
    /// The computed value (absent: it could not be computed, which fails the check).
    pub computed: Option<f64>,
    /// 100 (computed / reference - 1) for a `relative-pct` check.
    pub difference_pct: Option<f64>,
    pub rule: Rule,
    pub tolerance: f64,
    pub pass: bool,
    /// Why it failed, if it did.
    pub message: Option<String>,
}

impl Check {
    /// A relative check in percent; `computed` or `reference` absent fails with `missing`.
    pub fn relative(
        quantity: String,
        reference_source: &str,
        reference: Option<f64>,
        computed: Option<f64>,
        tolerance_pct: f64,
        missing: &str,
    ) -> Self {
        let difference_pct = reference.zip(computed).map(|(r, c)| 100.0 * (c / r - 1.0));
        let pass = difference_pct.is_some_and(|d| d.abs() <= tolerance_pct);
        let message = match difference_pct {
            None => Some(missing.to_string()),
            Some(d) if !pass => Some(format!(
                "{quantity}: {d:+.4} % (tolerance {tolerance_pct} %)"
            )),
            Some(_) => None,
        };
        Self {
            quantity,
            reference_source: reference_source.to_string(),
            reference,
            computed,
            difference_pct,
            rule: Rule::RelativePct,
            tolerance: tolerance_pct,
            pass,
            message,
        }
    }

    /// A bound: `computed` at least (or at most) `tolerance`.
    pub fn bound(
        quantity: String,
        reference_source: &str,
        computed: Option<f64>,
        rule: Rule,
        tolerance: f64,
        missing: &str,
    ) -> Self {
        let pass = computed.is_some_and(|c| match rule {
            Rule::AtLeast => c >= tolerance,
            Rule::AtMost => c <= tolerance,
            Rule::RelativePct => unreachable!("a bound is at-least or at-most"),
        });
        let message = match computed {
            None => Some(missing.to_string()),
            Some(c) if !pass => Some(format!(
                "{quantity}: {c:.5} is not {} {tolerance}",
                if rule == Rule::AtLeast {
                    "at least"
                } else {
                    "at most"
                }
            )),
            Some(_) => None,
        };
        Self {
            quantity,
            reference_source: reference_source.to_string(),
            reference: None,
            computed,
            difference_pct: None,
            rule,
            tolerance,
            pass,
            message,
        }
    }
}

/// One FE mode against the twin.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct ModeComparison {
    /// 1-based.
    pub mode: usize,
    pub fe_hz: f64,
    /// The twin mode paired with it (1-based, in the twin's ascending list at N segments).
    pub twin_mode: Option<usize>,
    /// The FE modes judged together with this one (1-based, first and last).
    pub group: [usize; 2],
    /// The paired twin mode's eigenfrequency at N segments.
    pub twin_eigen_hz: Option<f64>,
    /// ... at N, 2N and 4N segments.
    pub twin_levels_hz: Option<[f64; 3]>,
    /// Extrapolated to N -> infinity (Richardson), with its error estimate and the observed
    /// order of convergence.
    pub twin_extrapolated_hz: Option<f64>,
    pub twin_extrapolation_error_hz: Option<f64>,
    pub twin_observed_order: Option<f64>,
    /// The twin's spectral peak (FFT of its modal coordinate; None: no peak in the window).
    pub twin_fft_hz: Option<f64>,
    /// The ESPRIT pole of its modal coordinate nearest the twin eigenfrequency.
    pub twin_esprit_hz: Option<f64>,
    pub twin_esprit_damping_ratio: Option<f64>,
    /// The pLSCF identification of the whole impulse test: the identified mode nearest the twin
    /// eigenfrequency (|s| / (2 pi), the window's 1 / tau removed), Hz.
    pub twin_plscf_hz: Option<f64>,
    /// Its damping ratio (-Re s / |s|, the window's 1 / tau removed).
    pub twin_plscf_damping_ratio: Option<f64>,
    /// Its frequency's spread over the stabilisation diagram's orders, Hz.
    pub twin_plscf_std_hz: Option<f64>,
    /// The lowest and highest model order of its cluster in the diagram.
    pub twin_plscf_orders: Option<[usize; 2]>,
    /// The twin's complex mode's damping ratio under the impulse test's own damping
    /// (c = beta k: zeta = beta omega / 2); None for an undamped test, whose damping is not
    /// judged.
    pub twin_test_damping_ratio: Option<f64>,
    /// (twin extrapolated - FE) / FE, percent: the verdict's eigen gap.
    pub eigen_gap_pct: Option<f64>,
    /// (twin at N - FE) / FE, percent: the lumping bias, for reference.
    pub discretisation_gap_pct: Option<f64>,
    /// |extrapolation error estimate| / FE, percent.
    pub extrapolation_error_pct: Option<f64>,
    /// (twin FFT - twin eigen) / twin eigen, percent.
    pub fft_gap_pct: Option<f64>,
    /// (twin ESPRIT - twin eigen) / twin eigen, percent.
    pub esprit_gap_pct: Option<f64>,
    /// (twin pLSCF - twin eigen) / twin eigen, percent.
    pub plscf_gap_pct: Option<f64>,
    /// twin pLSCF damping ratio - the complex mode's (a damped test only).
    pub plscf_damping_gap: Option<f64>,
    /// The paired MAC (smallest squared principal cosine of the group's subspaces).
    pub mac: f64,
    pub pass: bool,
    /// Every check this mode was judged by (the verification table's other-code rows).
    pub checks: Vec<Check>,
    /// Why it failed, if it did: the failed checks' messages.
    pub failures: Vec<String>,
}

/// How the two mode sets relate as a whole.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct ShapeCorrelation {
    /// MAC of each compared FE mode (rows) against every twin mode solved (columns).
    pub mac_matrix: Vec<Vec<f64>>,
    /// The largest MAC of an FE mode against the partner of another FE mode outside its group.
    pub largest_off_diagonal_mac: f64,
    /// The cross-orthogonality of the FE modes against their partners (both at unit
    /// mass-weighted norm): the smallest |diagonal| of the single modes, and the largest
    /// |entry| between modes of different groups.
    pub cross_orthogonality_min_diagonal: f64,
    pub cross_orthogonality_max_off_diagonal: f64,
}

/// The pLSCF identification of the impulse test (`verification::identified`), as it ran.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct ImpulseIdentificationReport {
    /// The band, Hz.
    pub band_hz: [f64; 2],
    /// Lines over the band.
    pub lines: usize,
    /// The exponential window's time constant, s (its 1 / tau removed from every pole).
    pub tau_s: f64,
    /// The twin modes (1-based, at N segments) whose modal coordinates are the outputs.
    pub channels: Vec<usize>,
    /// The highest model order of the stabilisation diagram (orders 1 to it).
    pub max_order: usize,
    /// Every identified mode: frequency (Hz), damping ratio, spread over orders (Hz), the
    /// orders its cluster spans.
    pub modes: Vec<IdentifiedModeReport>,
    /// Why the estimator refused the data, if it did (then `modes` is empty).
    pub error: Option<String>,
}

/// One mode of [`ImpulseIdentificationReport`].
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct IdentifiedModeReport {
    pub frequency_hz: f64,
    pub damping_ratio: f64,
    pub std_hz: f64,
    pub orders: [usize; 2],
}

impl ImpulseIdentificationReport {
    /// The report of one identification.
    pub fn of(id: &crate::verification::identified::ImpulseIdentification) -> Self {
        let (modes, error) = match &id.modes {
            Ok(m) => (
                m.iter()
                    .map(|p| IdentifiedModeReport {
                        frequency_hz: p.freq_hz,
                        damping_ratio: p.damping_ratio,
                        std_hz: p.std_hz,
                        orders: [p.orders.0, p.orders.1],
                    })
                    .collect(),
                None,
            ),
            Err(e) => (Vec::new(), Some(e.clone())),
        };
        Self {
            band_hz: [id.band_hz.0, id.band_hz.1],
            lines: id.lines,
            tau_s: id.tau_s,
            channels: id.channels.iter().map(|c| c + 1).collect(),
            max_order: id.max_order,
            modes,
            error,
        }
    }
}

/// The whole comparison at one pose.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct Verdict {
    pub modes: Vec<ModeComparison>,
    pub shapes: ShapeCorrelation,
    /// The pLSCF identification of the impulse test (None without one).
    pub impulse_identification: Option<ImpulseIdentificationReport>,
    pub pass: bool,
}
