//! Modal identification of measured FRFs (`covalid identify`): universal files of dataset 58
//! grouped by pose ([`group`]), each pose's FRFs identified by the poly-reference estimator of
//! `covalid_numerics::identification` (pLSCF poles over the orders, the stabilisation diagram,
//! the automatic selection, LSFD residues with the output-error pole refinement, the window's
//! 1 / tau removed), and the modes handed on in the files `correlate` and `update` read
//! ([`outputs`]), with figures ([`figures`]) and the table people read ([`table`]); [`twin`]
//! identifies the twin's rapier hammer test
//! by the same method, to measure the estimator's bias against the twin's own modes.
//!
//! Everything here is SI: Hz, s, m/N. The kernel's defaults are used throughout (their reasons
//! are on `StabilityCriteria`, `SelectionParams`, `PlscfParams` and `LsfdParams`); what a user
//! chooses is the band and the highest model order ([`IdentifySettings`]).

pub mod errors;
pub mod figures;
pub mod group;
pub mod json;
pub mod outputs;
pub mod table;
pub mod twin;

use covalid_numerics::identification::{
    Band, Identification, IdentificationParams, IdentifiedMode, PlscfParams, identify,
};

use crate::{
    calibration::{frf_ids::Window, measured::DataError, uff58},
    scenario::PoseSpec,
};

pub use errors::IdentifyError;
pub use group::{Dof, PoseFrfs, RecordRef, group};

/// The highest model order by default: the kernel's own default (`PlscfParams::max_order`, 40),
/// whose reason is written there: with one reference 20 pole pairs, room for a band's handful
/// of modes and as many mathematical poles to take up noise and the modes outside the band.
pub const DEFAULT_MAX_ORDER: usize = 40;

/// The highest model order a user may ask for: 100. The z-domain basis is measured well
/// conditioned to order 60 (`PlscfParams::edge_margin`), and the cost grows with the cube of
/// order x references; 100 leaves room above 60 for a band with many modes and refuses a
/// typed 4000 before it runs for minutes.
pub const MAX_MAX_ORDER: usize = 100;

/// The least model order a user may ask for: 2, so that the diagram has two orders to compare.
pub const MIN_MAX_ORDER: usize = 2;

/// The floor of a written frequency's standard deviation, relative to it: 1e-6. Universal files
/// write the abscissae to six significant digits (E13.5, each line rounded by up to 5e-6 of
/// itself), so an identified frequency is not known to better than about that much of itself
/// whatever the fit says; a noise-free fit's spread (1e-13) would also print as 0 in the
/// frequencies file's nine decimals, which `update` refuses.
pub const MIN_RELATIVE_STD: f64 = 1e-6;

/// What the user chooses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IdentifySettings {
    /// The band, Hz (None: every line).
    pub band_hz: Option<(f64, f64)>,
    /// The highest pLSCF order, from [`MIN_MAX_ORDER`] to [`MAX_MAX_ORDER`].
    pub max_order: usize,
}

impl Default for IdentifySettings {
    fn default() -> Self {
        Self {
            band_hz: None,
            max_order: DEFAULT_MAX_ORDER,
        }
    }
}

impl IdentifySettings {
    /// The kernel's parameters for records taken under `window`.
    pub fn params(&self, window: Window) -> IdentificationParams {
        IdentificationParams {
            band: self
                .band_hz
                .map_or(Band::all(), |(lo, hi)| Band::new(lo, hi)),
            plscf: PlscfParams {
                max_order: self.max_order,
                ..PlscfParams::default()
            },
            exponential_window_tau_s: window.tau_s(),
            ..IdentificationParams::default()
        }
    }
}

/// One pose identified.
#[derive(Debug, Clone)]
pub struct PoseIdentification {
    /// The FRFs it was identified from.
    pub frfs: PoseFrfs,
    /// The kernel's result (modes empty when no pole stabilised).
    pub id: Identification,
    /// The band's lowest and highest line, Hz.
    pub band_hz: (f64, f64),
    /// Lines in the band.
    pub band_lines: usize,
}

/// Read the universal files `files` (their datasets 58) and group their records by pose
/// ([`group`]); `pose` is `--pose`, for files without pose lines. Poses in the order of their
/// first record.
pub fn read_files(files: &[String], pose: Option<PoseSpec>) -> Result<Vec<PoseFrfs>, DataError> {
    let mut read = Vec::with_capacity(files.len());
    for f in files {
        read.push((f.clone(), uff58::read58(std::path::Path::new(f))?));
    }
    group(&read, pose)
}

/// Identify every pose of `grouped`, in order ([`identify_pose`]); the first refusal ends it.
pub fn identify_poses(
    grouped: Vec<PoseFrfs>,
    settings: &IdentifySettings,
) -> Result<Vec<PoseIdentification>, IdentifyError> {
    grouped
        .into_iter()
        .map(|g| identify_pose(g, settings))
        .collect()
}

/// The poses (their ID lines) at which no mode is [`locatable`]: what makes `identify` exit 1
/// and write no file.
pub fn unidentified_poses(poses: &[PoseIdentification]) -> Vec<String> {
    poses
        .iter()
        .filter(|p| !p.id.modes.iter().any(locatable))
        .map(|p| crate::calibration::frf_ids::pose_line(&p.frfs.pose))
        .collect()
}

/// What is said when [`unidentified_poses`] lists `failed`.
pub fn no_mode_message(failed: &[String]) -> String {
    format!(
        "no mode identified at {}: no pole was stable (frequency, damping and vector agreeing \
         with the previous order) over at least {} of the orders, or none that was located to \
         half its frequency; nothing is written as measured modes. Try a wider band, a higher \
         --max-order, or look at the chart (--png)",
        failed.join("; "),
        covalid_numerics::identification::SelectionParams::default().min_order_share
    )
}

/// Identify one pose's FRFs; a refusal names the file, the record or the flag.
pub fn identify_pose(
    frfs: PoseFrfs,
    settings: &IdentifySettings,
) -> Result<PoseIdentification, IdentifyError> {
    if !(MIN_MAX_ORDER..=MAX_MAX_ORDER).contains(&settings.max_order) {
        return Err(IdentifyError::Input(format!(
            "--max-order = {}: not allowed: from {MIN_MAX_ORDER} (two orders to compare) to \
             {MAX_MAX_ORDER} (the basis is measured conditioned to 60; the cost grows as the \
             order's cube)",
            settings.max_order
        )));
    }
    let params = settings.params(frfs.window);
    let id =
        identify(&frfs.receptance, &params).map_err(|e| errors::explain(&e, &frfs, settings))?;
    let f = &frfs.receptance.freqs_hz;
    let inside: Vec<f64> = f
        .iter()
        .copied()
        .filter(|&x| x >= params.band.min_hz && x <= params.band.max_hz)
        .collect();
    let band_hz = (
        inside.first().copied().unwrap_or(f64::NAN),
        inside.last().copied().unwrap_or(f64::NAN),
    );
    Ok(PoseIdentification {
        band_lines: inside.len(),
        frfs,
        id,
        band_hz,
    })
}

/// The standard deviation written for a mode's frequency, Hz: the spread over the diagram's
/// orders and the refined pole's linearised standard deviation (the noise's share) in
/// quadrature, for they are two independent sources (the model order and the noise), and at
/// least [`MIN_RELATIVE_STD`] of the frequency.
pub fn measurement_std_hz(m: &IdentifiedMode) -> f64 {
    let fit = m.fit_std_hz.unwrap_or(0.0);
    (m.std_hz.powi(2) + fit.powi(2))
        .sqrt()
        .max(MIN_RELATIVE_STD * m.freq_hz)
}

/// Whether a mode's frequency is located well enough to be written as measured: its
/// [`measurement_std_hz`] at most `measured::MAX_RELATIVE_STD` (0.5) of its frequency, what
/// `correlate` and `update` accept (above it, "a mode not located at all"). Two poles of one
/// coincident pair fitted apart by LSFD have residues that cancel and fit spreads of the order
/// of the frequency (the A3's lateral pair at home under the hammer test's window: 52 Hz at
/// 63 Hz); they stay in the report and the figures.
pub fn locatable(m: &IdentifiedMode) -> bool {
    measurement_std_hz(m) <= crate::calibration::measured::MAX_RELATIVE_STD * m.freq_hz
}

/// The sentence that says what was done about the window.
pub fn window_sentence(window: Window) -> String {
    match window {
        Window::None => "no window: the records are H at s = i w, and the poles are the \
                         estimator's as found"
            .into(),
        Window::Exponential { tau_s } => format!(
            "exponential window exp(-t / tau), tau = {tau_s:.6e} s: the records are H at \
             s = 1 / tau + i w, so every pole was found {:.4} 1/s further left; each mode's pole \
             is shifted back by +1 / tau and its frequency |s| / (2 pi) and damping -Re s / |s| \
             computed from the shifted pole (the residues and the diagram stay those of the \
             windowed data)",
            1.0 / tau_s
        ),
    }
}
