//! The impulse test identified by the same estimator as `covalid identify` (issue 23, item 3):
//! a third time-domain estimate of the twin's modes beside the FFT peak and the ESPRIT pole,
//! from the same rapier run, so that it costs no second simulation.
//!
//! **The data.** `covalid run` strikes the rapier twin once on the platform and records every
//! body's velocity; the twin's modal filter turns that into one modal velocity q_j(t) a twin
//! mode ([`crate::twin::ModalResponse`]). Each coordinate whose twin mode lies in the band is
//! one output of a single-input FRF set: its windowed Laplace transform (the trapezoid rule over
//! the record, the 0+ sample, q_j(0+) = psi_j^T J, weighted one half, as the hammer test of
//! `covalid_twin::response::hammer` takes it), divided by s to a displacement, under the
//! exponential window exp(-t / tau) that falls to `covalid_twin::response::TRUNCATION` at the
//! record's end. So the FRFs are H at s = 1 / tau + i w, what `covalid measure --frf` writes and
//! `covalid identify` reads, and the window's 1 / tau is removed from every identified pole by
//! the kernel, as `identify` does.
//!
//! **The estimator.** `covalid_numerics::identification::identify` with the kernel's defaults
//! (pLSCF at orders 1 to 40 with one Sanathanan-Koerner reweighting, the stabilisation diagram
//! at 1 % / 5 % / MAC 0.98, the automatic selection, LSFD with the output-error refinement):
//! the model order is not fixed, as ESPRIT's 6 is, but the diagram's: each mode is the
//! representative of a cluster of poles stable over at least 30 % of the orders, and the orders
//! it spans are reported.
//!
//! **What it judges.** The identified frequency |s| / (2 pi) of the mode nearest each compared
//! twin mode (within the pairing window) against the twin's eigenfrequency at N segments: what
//! rapier's integration adds to the linear twin, as the FFT and ESPRIT rows measure it, plus
//! the estimator's own bias. The damping: `run`'s impulse test runs without the machine's
//! dampers (its frequencies are the undamped modes the FE model computes), so its only damping
//! is the scenario's stiffness-proportional `twin.damping_ratio` (c = beta k on every spring,
//! beta = 2 zeta / omega_1). Under c = beta K the twin's real modes diagonalise the damping, and
//! its complex modes are exactly zeta_j = beta omega_j / 2 with |s_j| = omega_j; where beta > 0
//! the identified damping ratio is judged against that. Where the test is undamped (the whole
//! suite: `twin.damping_ratio = 0`) the identified damping ratio is reported, not judged: it is
//! what rapier's integration dissipates plus the estimator's error after the window's 1 / tau
//! (60 to 1000 times larger) is removed.

use covalid_numerics::identification::{
    Band, FrfSet, IdentificationError, IdentificationParams, IdentifiedMode, identify,
};
use nalgebra::{Complex, DMatrix};

use crate::twin::{TimeDomain, response::TRUNCATION};

type C64 = Complex<f64>;

/// Lines of the FRFs over the band: 400, `covalid measure --frf`'s default, at which the
/// estimator's own bias on the twin's hammer test was measured (`identify::twin`: 1e-5 to 4e-4
/// in frequency for the modes the test sees well). The window's half-power bandwidth,
/// 1 / (pi tau), then holds 6 lines or more over the suite's bands (the A3's at home: 9.3 Hz and
/// 0.56 Hz spacing).
pub const LINES: usize = 400;

/// The band's lower end as a fraction of the twin's first eigenfrequency: 0.5, as `measure
/// --frf` and `covalid frf` take it, so that the lowest mode's windowed peak (half-power
/// half-width 1 / (2 pi tau), 7 % of it) lies wholly inside.
pub const BAND_LOW: f64 = 0.5;

/// The band's upper end as a fraction of the highest compared twin mode: 1.25, as `measure
/// --frf` takes it (its windowed peak inside, and below the record's Nyquist frequency, at
/// least 5 times that mode).
pub const BAND_HIGH: f64 = 1.25;

/// One identified mode, as the verdict reads it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IdentifiedPole {
    /// |s| / (2 pi) of the pole with the window's 1 / tau removed, Hz.
    pub freq_hz: f64,
    /// -Re s / |s| of the same pole.
    pub damping_ratio: f64,
    /// The spread of the frequency over the cluster's orders, Hz.
    pub std_hz: f64,
    /// The lowest and highest model order of its cluster.
    pub orders: (usize, usize),
}

impl From<&IdentifiedMode> for IdentifiedPole {
    fn from(m: &IdentifiedMode) -> Self {
        Self {
            freq_hz: m.freq_hz,
            damping_ratio: m.damping_ratio,
            std_hz: m.std_hz,
            orders: m.selection.orders,
        }
    }
}

/// The impulse test identified.
#[derive(Debug, Clone, PartialEq)]
pub struct ImpulseIdentification {
    /// The band, Hz.
    pub band_hz: (f64, f64),
    /// The lines over it.
    pub lines: usize,
    /// The window's time constant, s.
    pub tau_s: f64,
    /// The twin modes (0-based, level N) whose coordinates are the outputs.
    pub channels: Vec<usize>,
    /// The highest model order of the diagram.
    pub max_order: usize,
    /// The identified modes, ascending in frequency (empty when none stabilised), or why the
    /// kernel refused the data.
    pub modes: Result<Vec<IdentifiedPole>, String>,
}

impl ImpulseIdentification {
    /// The identified mode nearest `f_hz` within `window` (relative), if any.
    pub fn nearest(&self, f_hz: f64, window: f64) -> Option<IdentifiedPole> {
        self.modes
            .as_ref()
            .ok()?
            .iter()
            .filter(|m| (m.freq_hz / f_hz - 1.0).abs() <= window)
            .min_by(|a, b| {
                (a.freq_hz - f_hz)
                    .abs()
                    .total_cmp(&(b.freq_hz - f_hz).abs())
            })
            .copied()
    }
}

/// The windowed FRF set of the impulse test: outputs the modal coordinates `channels`, one
/// input, each output scaled to a largest magnitude of 1 over the band. The scaling leaves the
/// common-denominator model's poles as they are (each output's numerator absorbs it) and gives
/// every coordinate the same weight in the least squares: their sizes differ by their
/// excitation psi_j^T J, a thousand times between the lateral pair and a limb mode.
fn frf_set(
    time: &TimeDomain,
    channels: &[usize],
    lines_hz: &[f64],
    tau_s: f64,
) -> Result<FrfSet, IdentificationError> {
    let q = &time.modal.coordinates;
    let dt = 1.0 / time.response.sample_rate_hz;
    let samples = q.ncols();
    let mut h = DMatrix::<C64>::zeros(lines_hz.len(), channels.len());
    for (line, &f) in lines_hz.iter().enumerate() {
        let s = crate::twin::response::s_of(f, Some(tau_s));
        let step = (-s * dt).exp();
        // t = 0+: the impulse's own modal velocity, weighted one half.
        let mut acc: Vec<C64> = channels
            .iter()
            .map(|&j| C64::new(0.5 * time.modal.excitation[j], 0.0))
            .collect();
        let mut e = C64::new(1.0, 0.0);
        for k in 0..samples {
            e *= step;
            for (a, &j) in acc.iter_mut().zip(channels) {
                *a += e * q[(j, k)];
            }
        }
        for (c, a) in acc.iter().enumerate() {
            h[(line, c)] = a * dt / s;
        }
    }
    for c in 0..channels.len() {
        let top = h.column(c).iter().map(|x| x.norm()).fold(0.0, f64::max);
        if top > 0.0 {
            h.column_mut(c).iter_mut().for_each(|x| *x /= top);
        }
    }
    FrfSet::from_matrices(lines_hz.to_vec(), channels.len(), 1, |line, _| {
        DMatrix::from_fn(channels.len(), 1, |o, _| h[(line, o)])
    })
}

/// Identify the impulse test `time` (module notes). `eigen_hz`: the twin's eigenfrequencies at
/// N segments (its modal coordinates' order); `compared`: how many of them the verdict compares.
pub fn identify_impulse(
    time: &TimeDomain,
    eigen_hz: &[f64],
    compared: usize,
) -> ImpulseIdentification {
    let top = eigen_hz[compared.clamp(1, eigen_hz.len()) - 1];
    let band_hz = (BAND_LOW * eigen_hz[0], BAND_HIGH * top);
    let lines_hz: Vec<f64> = (0..LINES)
        .map(|j| band_hz.0 + (band_hz.1 - band_hz.0) * j as f64 / (LINES - 1) as f64)
        .collect();
    let record_s = time.modal.coordinates.ncols() as f64 / time.response.sample_rate_hz;
    let tau_s = record_s / (1.0 / TRUNCATION).ln();
    let channels: Vec<usize> = (0..eigen_hz.len().min(time.modal.coordinates.nrows()))
        .filter(|&j| eigen_hz[j] >= band_hz.0 && eigen_hz[j] <= band_hz.1)
        .collect();
    let params = IdentificationParams {
        band: Band::all(),
        exponential_window_tau_s: Some(tau_s),
        ..IdentificationParams::default()
    };
    let modes = frf_set(time, &channels, &lines_hz, tau_s)
        .and_then(|frf| identify(&frf, &params))
        .map(|id| id.modes.iter().map(IdentifiedPole::from).collect())
        .map_err(|e| e.to_string());
    ImpulseIdentification {
        band_hz,
        lines: LINES,
        tau_s,
        channels,
        max_order: params.plscf.max_order,
        modes,
    }
}

/// The default of `[validation] plscf_vs_eigen_pct`, percent: 0.075. The gap is what rapier
/// adds to the linear twin (what the FFT and ESPRIT rows measure: at most 0.038 % over the
/// suite) plus the estimator's own bias on this test, measured over the suite's 26 impulse
/// tests (156 modes) as its difference from the ESPRIT pole of the same mode: at most 0.031 %,
/// on close pairs (the asymmetric A3's lateral pair at home, 0.1 % apart, comes out +0.039 and
/// -0.020 % where ESPRIT and the FFT say +0.010 and +0.011 %: one input and the window's wide
/// peaks leave the common-denominator model two overlapping poles to place), 0.003 % and less
/// on isolated modes. The largest gap over the suite is 0.0475 % (the A3 with its joints x 4 at
/// (0, 40, 775), mode 1); 0.075 % is that plus half again, as the FFT and ESPRIT tolerances are
/// theirs.
pub const DEFAULT_PLSCF_VS_EIGEN_PCT: f64 = 0.075;

/// The default of `[validation] plscf_damping_abs`: 0.005, a damping ratio, absolute. Judged
/// only where the test is damped (`twin.damping_ratio` > 0; none of the suite is). Rapier's
/// integration dissipates on its own, and the identified damping carries it as an excess:
/// measured on the prototype at (60, 40, 775) with `twin.damping_ratio = 0.002`
/// (`the_impulse_test_identified_with_its_damping` in `harness/tests/identify.rs`), modes 1 to 6
/// (62 to 216 Hz) came out 6.5e-4, 7.0e-4, 9.6e-4, 1.81e-3, 1.97e-3 and 2.18e-3 above the twin's
/// complex modes (0.0020 to 0.0069), and the undamped test identifies the same numbers as its
/// damping (to 2e-5): an excess that grows with the mode's frequency (about 1e-5 a Hz at this
/// step), absolute, not a share of the damping. 0.005 is the largest plus a little more than
/// as much again, and still catches a beta applied twice or not at all (0.002 at the first
/// mode, 0.0069 at the sixth).
pub const DEFAULT_PLSCF_DAMPING_ABS: f64 = 0.005;
