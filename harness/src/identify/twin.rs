//! The twin identified by the same method (issue 23): its rapier hammer test at the tool point
//! (`calibration::virtual_frf::tool_point_hammer`, the windowed H1, 3 x 3) through the same
//! estimator as `covalid identify`, against the twin's own modes, to measure the estimator's
//! bias where the truth is known.
//!
//! **The truth.** The twin at N segments (the one struck), linearised with its dampers: its
//! undamped eigenfrequencies (what `update` compares an FE eigenfrequency with) and its complex
//! poles, the eigenvalues of the state matrix [[0, I], [-W^2, -Phi^T C Phi]] over its
//! [`TRUTH_MODES`] lowest real modes Phi. A complex pole's |s| / (2 pi) and -Re s / |s| are
//! what an identification estimates.
//!
//! **Three sources**, so the estimator's share is told from the rig's:
//!
//! - `linear`: the linear twin's exact receptance at the window's s = 1 / tau + i w
//!   (`covalid_twin::response::receptance`), no noise: only the estimator's bias;
//! - `rapier`: the rapier hammer test's H1 at the same lines: the estimator plus rapier's
//!   integration (the time-domain gaps `covalid run` judges, about 0.03 %);
//! - `rapier_noisy`: the same with `covalid measure --frf`'s default noise (1 % of each hit's
//!   top peak, seeded): what `identify` meets on a rehearsed campaign.
//!
//! Each twin pole in the band is paired with the nearest identified mode within
//! [`PAIR_WINDOW`] in frequency; a twin pole without one is reported as missed (the A3's
//! lateral pair at a symmetric pose, 5e-5 apart, is found as one mode flagged probably
//! coincident, and both its twin poles pair with it).

use covalid_numerics::identification::{FrfSet, Multiplicity};
use nalgebra::{Complex, DMatrix};
use rand::{SeedableRng, rngs::StdRng};
use rand_distr::{Distribution, Normal};

use super::{IdentifySettings, PoseFrfs, PoseIdentification, identify_pose};
use crate::{
    calibration::{
        frf_ids::{Axes, Window},
        virtual_frf::{tool_point, tool_point_hammer, twin_frequencies_hz},
    },
    scenario::{PoseSpec, Scenario},
    twin::{linear::linearize, response},
    verification::pose::twin_modes,
};

type C64 = Complex<f64>;

/// An identified mode pairs with a twin pole within this relative distance in frequency: 2 %.
/// The estimator's errors are measured at 1e-4 and below; the suite's closest distinct modes
/// at a pose are about 1.5 % apart (the A3's limb modes at 201.5 and 205.1 Hz), so a wider
/// window would pair a mode with its neighbour.
pub const PAIR_WINDOW: f64 = 0.02;

/// The real modes the twin's complex poles are computed over: 120, as the response verdict's
/// modal twin keeps (`covalid_twin::response::ModalFrf`, the verification's 120 lowest modes,
/// whose receptance it holds to the direct solution). The damping's coupling to the modes left
/// out moves a low pole by the square of that coupling over the modes' frequency gap; a
/// complete basis (hundreds of modes at 40 segments a limb) makes the state matrix's eigen
/// decomposition cost minutes.
pub const TRUTH_MODES: usize = 120;

/// Lines of the test: 400, `measure --frf`'s default.
pub const LINES: usize = 400;

/// One pole of the linear twin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwinPole {
    /// Its undamped eigenfrequency (the real mode of the same rank), Hz.
    pub undamped_hz: f64,
    /// |s| / (2 pi), Hz.
    pub freq_hz: f64,
    /// -Re s / |s|.
    pub damping_ratio: f64,
}

/// One twin pole and its identified partner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pairing {
    /// The twin pole (index into [`TwinCheck::twin`]).
    pub twin: usize,
    /// The identified mode's frequency and damping ratio (None: missed).
    pub identified: Option<(f64, f64)>,
    /// Whether the partner is flagged probably coincident.
    pub coincident: bool,
}

impl Pairing {
    /// (identified - twin) / twin frequency (|s|), or None.
    pub fn freq_error(&self, twin: &[TwinPole]) -> Option<f64> {
        self.identified
            .map(|(f, _)| f / twin[self.twin].freq_hz - 1.0)
    }

    /// (identified - twin) / twin undamped frequency, or None.
    pub fn undamped_error(&self, twin: &[TwinPole]) -> Option<f64> {
        self.identified
            .map(|(f, _)| f / twin[self.twin].undamped_hz - 1.0)
    }

    /// (identified - twin) / twin damping ratio, or None.
    pub fn damping_error(&self, twin: &[TwinPole]) -> Option<f64> {
        self.identified
            .map(|(_, z)| z / twin[self.twin].damping_ratio - 1.0)
    }
}

/// One source identified.
#[derive(Debug, Clone)]
pub struct SourceCheck {
    /// `linear`, `rapier` or `rapier_noisy`.
    pub name: &'static str,
    /// The identification.
    pub identification: PoseIdentification,
    /// Every twin pole in the band with its partner.
    pub pairs: Vec<Pairing>,
    /// Identified modes no twin pole paired with (frequency, Hz).
    pub extra_hz: Vec<f64>,
}

/// The twin at one pose, identified from three sources.
#[derive(Debug, Clone)]
pub struct TwinCheck {
    pub scenario: String,
    pub pose: PoseSpec,
    /// The window's time constant, s.
    pub tau_s: f64,
    /// The band, Hz.
    pub band_hz: (f64, f64),
    /// Whether the twin has any damper.
    pub damped: bool,
    /// The linear twin's poles in the band, ascending.
    pub twin: Vec<TwinPole>,
    pub sources: Vec<SourceCheck>,
}

/// The linear twin's poles, ascending in |s|, each with the undamped frequency of its rank.
fn twin_poles(
    linear: &crate::twin::linear::LinearTwin,
    count: usize,
) -> anyhow::Result<Vec<TwinPole>> {
    let n = linear.basis.ncols().min(TRUTH_MODES);
    let modes = linear.modes(n)?;
    let phi = &modes.shapes;
    let cm = phi.transpose() * (&linear.damping * phi);
    let m = modes.len();
    let mut a = DMatrix::<f64>::zeros(2 * m, 2 * m);
    for j in 0..m {
        a[(j, m + j)] = 1.0;
        a[(m + j, j)] = -(std::f64::consts::TAU * modes.frequencies_hz[j]).powi(2);
        for k in 0..m {
            a[(m + j, m + k)] = -0.5 * (cm[(j, k)] + cm[(k, j)]);
        }
    }
    let mut s: Vec<C64> = a
        .complex_eigenvalues()
        .iter()
        .copied()
        .filter(|s| s.im > 0.0)
        .collect();
    s.sort_by(|x, y| x.norm().total_cmp(&y.norm()));
    Ok(s.iter()
        .take(count)
        .zip(&modes.frequencies_hz)
        .map(|(s, &f)| TwinPole {
            undamped_hz: f,
            freq_hz: s.norm() / std::f64::consts::TAU,
            damping_ratio: -s.re / s.norm(),
        })
        .collect())
}

/// The FRF set of a 3 x 3 test at the tool point (node 1, tool axes).
fn pose_frfs(
    pose: PoseSpec,
    tau_s: f64,
    lines: &[f64],
    h: &[nalgebra::Matrix3<C64>],
) -> anyhow::Result<PoseFrfs> {
    let dofs: Vec<super::Dof> = (0..3).map(|axis| super::Dof { node: 1, axis }).collect();
    let receptance = FrfSet::from_matrices(lines.to_vec(), 3, 3, |k, _| {
        DMatrix::from_fn(3, 3, |o, i| h[k][(o, i)])
    })?;
    Ok(PoseFrfs {
        pose,
        window: Window::Exponential { tau_s },
        axes: Axes::Tool,
        records: (0..3)
            .map(|o| {
                (0..3)
                    .map(|i| super::RecordRef {
                        file: "(twin)".into(),
                        index: 3 * i + o + 1,
                        dofs: format!("response {} / reference {}", dofs[o].name(), dofs[i].name()),
                    })
                    .collect()
            })
            .collect(),
        forms: vec![vec![crate::calibration::uff58::FrfForm::Receptance; 3]; 3],
        outputs: dofs.clone(),
        inputs: dofs,
        receptance,
    })
}

fn pair(twin: &[TwinPole], id: &PoseIdentification) -> (Vec<Pairing>, Vec<f64>) {
    let modes = &id.id.modes;
    let pairs: Vec<Pairing> = twin
        .iter()
        .enumerate()
        .map(|(t, p)| {
            let best = modes
                .iter()
                .filter(|m| (m.freq_hz / p.freq_hz - 1.0).abs() <= PAIR_WINDOW)
                .min_by(|a, b| {
                    (a.freq_hz - p.freq_hz)
                        .abs()
                        .total_cmp(&(b.freq_hz - p.freq_hz).abs())
                });
            Pairing {
                twin: t,
                identified: best.map(|m| (m.freq_hz, m.damping_ratio)),
                coincident: best.is_some_and(|m| {
                    matches!(m.multiplicity, Multiplicity::ProbablyCoincident { .. })
                }),
            }
        })
        .collect();
    let extra = modes
        .iter()
        .filter(|m| {
            !pairs
                .iter()
                .any(|q| q.identified.is_some_and(|(f, _)| f == m.freq_hz))
        })
        .map(|m| m.freq_hz)
        .collect();
    (pairs, extra)
}

/// The twin of `scenario` at `pose` struck at its tool point, identified from the three
/// sources (module notes); `noise_pct` and `seed` as `measure --frf` takes them.
pub fn twin_check(
    scenario: &Scenario,
    pose: &PoseSpec,
    noise_pct: f64,
    seed: u64,
) -> anyhow::Result<TwinCheck> {
    let (twin, _) = twin_modes(scenario, pose)?;
    let count = scenario.tolerances.modes;
    let twin_hz = twin_frequencies_hz(&twin, count)?;
    let (lo, hi) = (
        0.5 * twin_hz[0],
        1.25 * twin_hz[count.min(twin_hz.len()) - 1],
    );
    let lines: Vec<f64> = (0..LINES)
        .map(|j| lo + (hi - lo) * j as f64 / (LINES - 1) as f64)
        .collect();
    let hammer = tool_point_hammer(scenario, &twin, &twin_hz, &lines)?;
    let tau_s = hammer.tau_s;
    let linear = linearize(&twin);
    let damped = linear.damping.iter().any(|&c| c != 0.0);
    let poles = twin_poles(&linear, count + 12)?;
    let in_band: Vec<TwinPole> = poles
        .into_iter()
        .filter(|p| p.freq_hz >= lo && p.freq_hz <= hi)
        .collect();
    let (point, axes) = tool_point(scenario, &twin);
    let s: Vec<C64> = lines
        .iter()
        .map(|&f| response::s_of(f, Some(tau_s)))
        .collect();
    let exact = response::receptance(&linear, &twin, &point, &axes, &s);
    let mut noisy = hammer.h.clone();
    let mut rng = StdRng::seed_from_u64(seed);
    let unit = Normal::new(0.0, 1.0).expect("the standard normal");
    // As `virtual_frf::measure_frf` adds it: a hit's floor from its strongest record.
    for input in 0..3 {
        let peak = noisy
            .iter()
            .flat_map(|m| (0..3).map(move |o| m[(o, input)].norm()))
            .fold(0.0, f64::max);
        let sigma = noise_pct / 100.0 * peak / std::f64::consts::SQRT_2;
        for output in 0..3 {
            for m in &mut noisy {
                m[(output, input)] +=
                    C64::new(sigma * unit.sample(&mut rng), sigma * unit.sample(&mut rng));
            }
        }
    }
    let settings = IdentifySettings::default();
    let mut sources = Vec::new();
    for (name, h) in [
        ("linear", &exact),
        ("rapier", &hammer.h),
        ("rapier_noisy", &noisy),
    ] {
        let frfs = pose_frfs(*pose, tau_s, &lines, h)?;
        let identification =
            identify_pose(frfs, &settings).map_err(|e| anyhow::anyhow!("{name}: {e}"))?;
        let (pairs, extra_hz) = pair(&in_band, &identification);
        sources.push(SourceCheck {
            name,
            identification,
            pairs,
            extra_hz,
        });
    }
    Ok(TwinCheck {
        scenario: scenario.name.clone(),
        pose: *pose,
        tau_s,
        band_hz: (lo, hi),
        damped,
        twin: in_band,
        sources,
    })
}
