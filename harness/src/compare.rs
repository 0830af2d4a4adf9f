//! The verdict: each of the lowest FE modes paired with the twin's own eigenmode (by order) and
//! with a spectral peak of the impulse test aimed at it (by frequency and by the MAC between
//! the FE mode's motion and the operating shape at the peak), and judged against the
//! scenario's tolerances.
//!
//! The MAC compares the motion of the platform (6 DOFs) and of the three limb tips (the
//! S-joint nodes A_i, 3 translations each): 15 coordinates, weighted by the platform's 6x6 mass
//! matrix M_P and the tip bodies' masses, so every coordinate counts by its kinetic energy:
//! MAC = |phi^T W psi|^2 / ((phi^T W phi)(psi^H W psi)). The tips matter: a limb mode can
//! carry 0.2 % of its energy in the platform (joints x 0.5 at theta = 40 deg, mode 5), and a
//! platform-only MAC then measures the leakage of its neighbours (0.69 measured) rather than
//! the mode. Velocity spectra are i omega times displacement spectra, a scalar the MAC ignores.

use covalid_model::Analysis;
use nalgebra::{DMatrix, DVector, Matrix6, Vector6};
use realfft::num_complex::Complex;
use serde::Serialize;

use crate::{
    signal::{
        esprit::esprit,
        peaks::find_peaks,
        spectrum::{Spectra, Window, spectra},
    },
    twin::{TwinResult, platform_mass, sim::PLATFORM_CHANNELS},
};

/// The scenario's agreement tolerances (`[validation]`), each with its reason in the file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    /// How many of the lowest FE modes are compared.
    pub modes: usize,
    /// Largest |twin eigen - FE| / FE, percent.
    pub eigen_vs_fe_pct: f64,
    /// Largest |twin FFT - twin eigen| / twin eigen, percent.
    pub fft_vs_eigen_pct: f64,
    /// Smallest MAC between the FE mode (platform and limb tips) and the operating shape at its peak.
    pub mac_min: f64,
}

/// Relative half-width of the frequency window in which a peak may pair with an FE mode.
/// 5 %: far wider than any gap a passing model shows (0.3 %), far narrower than the spacing
/// of distinct modes the MAC could confuse.
pub const PAIRING_WINDOW: f64 = 0.05;

/// Smallest peak prominence kept, relative to the highest value of the spectrum inside the
/// pairing window. 0.05 (-26 dB): above the Hann window's -31 dB sidelobes, so a sidelobe of a
/// strong mode is not taken for a peak. Relative to the window, not the whole spectrum, so a
/// limb mode with little platform motion is found beside strong platform modes elsewhere.
pub const MIN_PROMINENCE: f64 = 0.05;

/// One FE mode against the twin.
#[derive(Debug, Clone, Serialize)]
pub struct ModeComparison {
    /// 1-based.
    pub mode: usize,
    pub fe_hz: f64,
    pub twin_eigen_hz: f64,
    /// The paired spectral peak (None: no peak in the window).
    pub twin_fft_hz: Option<f64>,
    /// The ESPRIT pole nearest the twin eigenfrequency (None: none within the window).
    pub twin_esprit_hz: Option<f64>,
    pub twin_esprit_damping_ratio: Option<f64>,
    /// (twin eigen - FE) / FE, percent.
    pub eigen_gap_pct: f64,
    /// (twin FFT - twin eigen) / twin eigen, percent.
    pub fft_gap_pct: Option<f64>,
    /// (twin ESPRIT - twin eigen) / twin eigen, percent.
    pub esprit_gap_pct: Option<f64>,
    /// MAC between the FE mode and the operating shape at the paired peak (platform and tips).
    pub mac: f64,
    /// MAC between the FE and twin-eigen modes (platform and tips).
    pub eigen_mac: f64,
    pub pass: bool,
    /// Why it failed, if it did.
    pub failures: Vec<String>,
}

/// The whole comparison at one pose.
#[derive(Debug, Clone, Serialize)]
pub struct Verdict {
    pub modes: Vec<ModeComparison>,
    pub pass: bool,
}

/// Coordinates the MAC compares: platform (6) then the three limb tips (3 each).
pub const MAC_COORDS: usize = PLATFORM_CHANNELS + 9;

/// The MAC weight: M_P on the platform block, the tip body's mass on each tip block.
fn mac_weight(m: &Matrix6<f64>, tip_mass_kg: f64) -> DMatrix<f64> {
    let mut w = DMatrix::zeros(MAC_COORDS, MAC_COORDS);
    w.view_mut((0, 0), (6, 6)).copy_from(m);
    for i in PLATFORM_CHANNELS..MAC_COORDS {
        w[(i, i)] = tip_mass_kg;
    }
    w
}

fn mac(w: &DMatrix<f64>, phi: &DVector<f64>, psi: &[Complex<f64>]) -> f64 {
    let n = phi.len();
    let wpsi: Vec<Complex<f64>> = (0..n)
        .map(|r| (0..n).map(|c| psi[c] * w[(r, c)]).sum())
        .collect();
    let cross: Complex<f64> = (0..n).map(|r| wpsi[r] * phi[r]).sum();
    let phi_w_phi = phi.dot(&(w * phi));
    let psi_w_psi: f64 = (0..n).map(|r| (psi[r].conj() * wpsi[r]).re).sum();
    if phi_w_phi <= 0.0 || psi_w_psi <= 0.0 {
        return 0.0;
    }
    cross.norm_sqr() / (phi_w_phi * psi_w_psi)
}

/// FE mode j over the MAC coordinates: the platform's 6 DOFs, then each limb's node A_i.
fn fe_mac_shape(fe: &Analysis, j: usize) -> DVector<f64> {
    let dofs = &fe.assembly.dofs;
    DVector::from_fn(MAC_COORDS, |r, _| {
        let dof = if r < 6 {
            dofs.platform() + r
        } else {
            dofs.node((r - 6) / 3, 0) + (r - 6) % 3
        };
        fe.modes.shapes[(dof, j)]
    })
}

/// Twin eigenmode j over the MAC coordinates: the platform body, then each limb's tip body.
fn twin_mac_shape(twin: &TwinResult, j: usize) -> DVector<f64> {
    let t = &twin.twin;
    DVector::from_fn(MAC_COORDS, |r, _| {
        let dof = if r < 6 {
            6 * t.platform + r
        } else {
            6 * t.limb_first[(r - 6) / 3] + (r - 6) % 3
        };
        twin.eigen.shapes[(dof, j)]
    })
}

/// Kinetic-energy-weighted magnitude per bin: the platform channels weighted by the diagonal
/// of M_P, the limb-tip channels by `tip_mass_kg`.
fn weighted_magnitude(s: &Spectra, m: &Matrix6<f64>, tip_mass_kg: f64) -> Vec<f64> {
    (0..s.freqs_hz.len())
        .map(|k| {
            s.values
                .iter()
                .enumerate()
                .map(|(c, x)| {
                    let w = if c < PLATFORM_CHANNELS {
                        m[(c, c)]
                    } else {
                        tip_mass_kg
                    };
                    w * x[k].norm_sqr()
                })
                .sum::<f64>()
                .sqrt()
        })
        .collect()
}

/// The FE mode j's platform motion (displacement of A, rotation).
pub fn fe_platform_shape(fe: &Analysis, j: usize) -> Vector6<f64> {
    let first = fe.assembly.dofs.platform();
    Vector6::from_fn(|r, _| fe.modes.shapes[(first + r, j)])
}

impl ModeComparison {
    /// No spectrum to pair with (the pairing window lies outside the spectrum).
    fn missing(j: usize, fe_hz: f64, twin_eigen_hz: f64, eigen_mac: f64, tol: &Tolerances) -> Self {
        let eigen_gap_pct = pct(twin_eigen_hz, fe_hz);
        let mut failures = vec!["the pairing window lies outside the sampled band".to_string()];
        if eigen_gap_pct.abs() > tol.eigen_vs_fe_pct {
            failures.push(format!("twin eigen {eigen_gap_pct:+.3} % from FE"));
        }
        Self {
            mode: j + 1,
            fe_hz,
            twin_eigen_hz,
            twin_fft_hz: None,
            twin_esprit_hz: None,
            twin_esprit_damping_ratio: None,
            eigen_gap_pct,
            fft_gap_pct: None,
            esprit_gap_pct: None,
            mac: 0.0,
            eigen_mac,
            pass: false,
            failures,
        }
    }
}

fn pct(a: f64, b: f64) -> f64 {
    100.0 * (a - b) / b
}

/// Pair and judge.
pub fn compare(fe: &Analysis, twin: &TwinResult, tol: &Tolerances) -> Verdict {
    let m = platform_mass(&twin.twin);
    let tip_mass = twin.twin.bodies[twin.twin.limb_first[0]].mass_kg;
    let w = mac_weight(&m, tip_mass);
    let modes: Vec<ModeComparison> = (0..tol.modes.min(fe.modes.len()))
        .map(|j| {
            let fe_hz = fe.modes.frequencies_hz[j];
            let phi = fe_mac_shape(fe, j);
            let twin_eigen_hz = twin.eigen.frequencies_hz[j];
            let twin_phi: Vec<Complex<f64>> = twin_mac_shape(twin, j)
                .iter()
                .map(|&x| Complex::new(x, 0.0))
                .collect();
            let eigen_mac = mac(&w, &phi, &twin_phi);

            let run = twin.runs.iter().find(|r| r.target_mode == j);
            let (mut twin_fft_hz, mut best_mac, mut esprit_pole) = (None, 0.0, None);
            if let Some(run) = run {
                let resp = &run.response;
                let s = spectra(&resp.data, resp.sample_rate_hz, Window::Hann, 4);
                let mag = weighted_magnitude(&s, &m, tip_mass);
                let (lo, hi) = (
                    twin_eigen_hz * (1.0 - PAIRING_WINDOW),
                    twin_eigen_hz * (1.0 + PAIRING_WINDOW),
                );
                let in_window: Vec<usize> = (0..s.freqs_hz.len())
                    .filter(|&k| s.freqs_hz[k] >= lo && s.freqs_hz[k] <= hi)
                    .collect();
                let (Some(&k0), Some(&k1)) = (in_window.first(), in_window.last()) else {
                    return ModeComparison::missing(j, fe_hz, twin_eigen_hz, eigen_mac, tol);
                };
                for mut peak in find_peaks(&s.freqs_hz[k0..=k1], &mag[k0..=k1], MIN_PROMINENCE) {
                    peak.bin += k0;
                    let psi: Vec<Complex<f64>> =
                        (0..MAC_COORDS).map(|c| s.values[c][peak.bin]).collect();
                    let value = mac(&w, &phi, &psi);
                    let nearer = twin_fft_hz.is_none_or(|f: f64| {
                        (peak.freq_hz - twin_eigen_hz).abs() < (f - twin_eigen_hz).abs()
                    });
                    if value > best_mac + 1e-3 || ((value - best_mac).abs() <= 1e-3 && nearer) {
                        best_mac = value;
                        twin_fft_hz = Some(peak.freq_hz);
                    }
                }
                // ESPRIT on every channel; model order 2 per expected mode and a margin.
                let order = 2 * (tol.modes + 6);
                esprit_pole = esprit(&resp.data, resp.sample_rate_hz, 30, order)
                    .into_iter()
                    .filter(|p| (p.freq_hz / twin_eigen_hz - 1.0).abs() <= PAIRING_WINDOW)
                    .min_by(|a, b| {
                        (a.freq_hz - twin_eigen_hz)
                            .abs()
                            .total_cmp(&(b.freq_hz - twin_eigen_hz).abs())
                    });
            }
            let eigen_gap_pct = pct(twin_eigen_hz, fe_hz);
            let fft_gap_pct = twin_fft_hz.map(|f| pct(f, twin_eigen_hz));
            let mut failures = Vec::new();
            if eigen_gap_pct.abs() > tol.eigen_vs_fe_pct {
                failures.push(format!(
                    "twin eigen {eigen_gap_pct:+.3} % from FE (tolerance {} %)",
                    tol.eigen_vs_fe_pct
                ));
            }
            match fft_gap_pct {
                None => {
                    failures.push("no spectral peak within 5 % of the twin eigenfrequency".into())
                }
                Some(g) if g.abs() > tol.fft_vs_eigen_pct => failures.push(format!(
                    "twin FFT {g:+.3} % from twin eigen (tolerance {} %)",
                    tol.fft_vs_eigen_pct
                )),
                Some(_) => {}
            }
            if best_mac < tol.mac_min {
                failures.push(format!("MAC {best_mac:.3} below {}", tol.mac_min));
            }
            ModeComparison {
                mode: j + 1,
                fe_hz,
                twin_eigen_hz,
                twin_fft_hz,
                twin_esprit_hz: esprit_pole.map(|p| p.freq_hz),
                twin_esprit_damping_ratio: esprit_pole.map(|p| p.damping_ratio),
                eigen_gap_pct,
                fft_gap_pct,
                esprit_gap_pct: esprit_pole.map(|p| pct(p.freq_hz, twin_eigen_hz)),
                mac: best_mac,
                eigen_mac,
                pass: failures.is_empty(),
                failures,
            }
        })
        .collect();
    let pass = modes.iter().all(|m| m.pass);
    Verdict { modes, pass }
}
