//! The verdict: each of the lowest FE modes paired with one of the twin's eigenmodes by shape,
//! and judged three ways against the scenario's tolerances.
//!
//! 1. **Shapes.** The FE modes and the twin's N-segment eigenmodes are compared on the
//!    coordinates both models have: the platform's 6 DOFs (the displacement of A and its
//!    rotation) and the translations of ten points on each limb (A_i, B_i, C_i and seven more
//!    at equal arc length), weighted by mass (the platform's 6x6 mass matrix; each limb point
//!    by the beam mass of its tributary length plus the lumped mass at it). The pairing
//!    maximises the total MAC within a frequency window (Kuhn-Munkres), so modes that swap
//!    order between the two models' lists still pair correctly. Close or degenerate FE modes
//!    (neighbours within [`CLUSTER_GAP`]) are judged as a subspace: the paired MAC of each of
//!    them is the smallest squared cosine of the principal angles between the FE group's span
//!    and its partners' span.
//! 2. **Frequencies at convergence.** FE against the twin extrapolated to N -> infinity
//!    (Richardson from N, 2N, 4N), which removes the twin's own 1/N^2 lumping bias and leaves
//!    what the two models disagree on.
//! 3. **The time domain.** The rapier twin's response, separated into its modes by the modal
//!    filter, gives one frequency per mode from the FFT, one from ESPRIT and one from the
//!    pLSCF identification of the whole test ([`crate::verification::identified`]); each is
//!    judged against the N-segment twin's own eigenfrequency (what rapier integrates), and the
//!    pLSCF's damping ratio against the twin's complex mode where the test is damped.

use covalid_model::{
    Analysis, Params,
    machine::{BaseSide, Station},
    platform::platform_mass,
};
use nalgebra::{DMatrix, DVector};

pub use crate::report::verdict::{
    Check, ImpulseIdentificationReport, ModeComparison, Rule, ShapeCorrelation, Verdict,
};
use crate::{
    correlation,
    signal::{
        esprit::{Pole, esprit},
        peaks::find_peaks,
        spectrum::{Window, spectra},
    },
    twin::{
        TimeDomain, TwinResult,
        convergence::Convergence,
        lumped::{LumpedTwin, Point},
    },
    verification::identified::{ImpulseIdentification, identify_impulse},
};

/// The impulse test a verdict judges: the rapier run, and the stiffness-proportional damping
/// it ran with (`SimParams::stiffness_damping_s`, beta in c = beta k, s; 0 for an undamped
/// test), which sets the twin's complex modes the identified damping is judged against.
#[derive(Debug, Clone, Copy)]
pub struct ImpulseTest<'a> {
    pub time: &'a TimeDomain,
    pub stiffness_damping_s: f64,
}

/// The scenario's agreement tolerances (`[validation]`), each with its reason in the file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    /// How many of the lowest FE modes are compared.
    pub modes: usize,
    /// Largest |twin extrapolated - FE| / FE, percent.
    pub eigen_vs_fe_pct: f64,
    /// Largest |twin FFT - twin eigen (N)| / twin eigen, percent.
    pub fft_vs_eigen_pct: f64,
    /// Largest |twin ESPRIT - twin eigen (N)| / twin eigen, percent.
    pub esprit_vs_eigen_pct: f64,
    /// Largest |twin pLSCF - twin eigen (N)| / twin eigen, percent.
    pub plscf_vs_eigen_pct: f64,
    /// Largest |twin pLSCF damping ratio - the twin's complex mode's| (a damping ratio, judged
    /// only where the impulse test is damped, `twin.damping_ratio` > 0).
    pub plscf_damping_abs: f64,
    /// Smallest paired MAC (FE mode against its twin partner; close groups as subspaces).
    pub mac_min: f64,
}

/// Relative half-width of the frequency window in which a twin mode may pair with an FE mode,
/// and in which its spectral peak is searched. 5 %: far wider than any gap a passing model
/// shows (under 0.3 % at N = 10 segments), far narrower than the spacing of the distinct modes
/// the MAC could confuse.
pub const PAIRING_WINDOW: f64 = 0.05;

/// FE modes whose neighbours lie within this (relative) are judged as a group. The twin's
/// lumping error at N = 10 (0.06 to 0.23 %) couples modes closer than a few times that
/// strongly enough to turn their individual shapes within their plane; 1 % is five times the
/// largest, and still below the spacing of the prototype's distinct modes.
pub const CLUSTER_GAP: f64 = 0.01;

/// Smallest peak prominence kept, relative to the highest value of the spectrum inside the
/// pairing window. 0.05 (-26 dB): above the Hann window's -31 dB sidelobes.
pub const MIN_PROMINENCE: f64 = 0.05;

/// Block rows of ESPRIT's Hankel matrix, and its model order on one modal coordinate: the
/// mode's complex pair and two more for what the filter leaves of its neighbours (what rapier
/// adds to the linear twin mixes a little of every mode into each coordinate). Of the poles in
/// the window that carry at least [`ESPRIT_MIN_AMPLITUDE`] of the strongest one's amplitude,
/// the nearest to the twin's eigenfrequency is the mode. Measured over the suite's 14 poses
/// (84 modes): order 4 with 30 lags missed one mode (a neighbour 5 % away leaked in and the
/// one pole left fell between them, +3.4 %); orders 8 and 12 left spurious close pole pairs
/// that took the place of the mode (up to 2.5 % off) at 2 to 4 modes; order 6 with 40 lags
/// found every mode within 0.002 % of its FFT peak.
///
/// 40 is the least: the lags span at least [`ESPRIT_PERIODS`] periods of the mode.
const ESPRIT_LAGS: usize = 40;
const ESPRIT_ORDER: usize = 6;
/// The fewest periods of the mode the lags span. Found in issue 14: at the 2UPR-SPR head's
/// (225, 20, 725) the first mode (26.37 Hz) lies 6.5 times below the highest compared one,
/// which sets the sample rate (2187 Hz), so 40 lags spanned 0.48 of its period; a neighbour's
/// leakage 2e-6 as strong (43.5 Hz) was not told apart from it, and order 6 returned one pole
/// at 45.9 Hz with damping 0.056 in place of both (83 lags, one period, found it to 1e-8 Hz).
/// The twin's own test met the same at the A3's (60, 30, 775) at N = 4 with 40 lags spanning
/// 1.8 periods of its mode 3 (a pole 1.6 % off; 60 lags or more, 2.7 periods, found it). Three
/// periods is above both.
const ESPRIT_PERIODS: f64 = 3.0;
/// Poles weaker than this fraction of the strongest in the window are leakage, not the mode.
const ESPRIT_MIN_AMPLITUDE: f64 = 0.1;

/// Points on each limb the shapes are compared at: arc lengths k L / 8 (k = 0..8) and B_i.
const LIMB_POINTS: usize = 9;

/// The coordinates both models have, and their mass weighting.
#[derive(Debug, Clone)]
pub struct CommonCoordinates {
    /// Per limb, the arc lengths of the points compared (from A_i, ascending), m.
    pub limb_arcs_m: Vec<Vec<f64>>,
    /// Per limb: whether its carriage's translation is compared too (a rail limb).
    pub carriages: Vec<bool>,
    /// The weight: the platform's 6x6 mass matrix, then 3 equal diagonal entries per point
    /// (each limb's arcs, then its carriage).
    pub weights: DMatrix<f64>,
}

impl CommonCoordinates {
    /// The points of the FE model's pose and their tributary masses: the beam mass of each
    /// point's tributary length plus the lumped masses at it (a joint's at its station, the
    /// named stations', a carriage's).
    pub fn new(params: &Params, fe: &Analysis) -> Self {
        let g = &fe.assembly.geometry;
        let machine = &params.machine;
        let limb_arcs_m: Vec<Vec<f64>> = machine
            .limbs
            .iter()
            .zip(&g.limbs)
            .map(|(l, lp)| {
                let length = l.body.length_m;
                let mut arcs: Vec<f64> = (0..LIMB_POINTS)
                    .map(|k| length * k as f64 / (LIMB_POINTS - 1) as f64)
                    .collect();
                arcs.push(lp.d_m);
                arcs.sort_by(f64::total_cmp);
                arcs.dedup();
                arcs
            })
            .collect();
        let carriages: Vec<bool> = machine
            .limbs
            .iter()
            .map(|l| matches!(l.base, BaseSide::Rail { .. }))
            .collect();
        let points: usize = limb_arcs_m.iter().map(Vec::len).sum::<usize>()
            + carriages.iter().filter(|c| **c).count();
        let size = 6 + 3 * points;
        let mut weights = DMatrix::zeros(size, size);
        weights
            .view_mut((0, 0), (6, 6))
            .copy_from(&platform_mass(&machine.platform, &g.rotation));
        let mut row = 6;
        let mut put = |row: &mut usize, mass: f64| {
            for a in 0..3 {
                weights[(*row + a, *row + a)] = mass;
            }
            *row += 3;
        };
        for (limb, arcs) in limb_arcs_m.iter().enumerate() {
            let l = &machine.limbs[limb];
            let rho_a = l.body.material.density_kg_per_m3
                * covalid_model::section::properties(&l.body.section).area_m2;
            let (base_joint, carriage) = match &l.base {
                BaseSide::Through { joint, .. } => (joint, None),
                BaseSide::Rail {
                    joint, carriage, ..
                } => (joint, Some(carriage.mass_kg)),
            };
            let station_arc = g.limbs[limb].d_m;
            for (k, &s) in arcs.iter().enumerate() {
                let lo = if k == 0 { s } else { 0.5 * (arcs[k - 1] + s) };
                let hi = if k + 1 == arcs.len() {
                    s
                } else {
                    0.5 * (s + arcs[k + 1])
                };
                let mut mass = rho_a * (hi - lo);
                if k == 0 {
                    mass += l.platform_joint.mass_kg;
                }
                if s == station_arc {
                    mass += base_joint.mass_kg;
                }
                for m in &l.masses {
                    let at = match m.station {
                        Station::Front => k == 0,
                        Station::BaseJoint => s == station_arc,
                        Station::Rear => k + 1 == arcs.len(),
                    };
                    if at {
                        mass += m.mass_kg;
                    }
                }
                put(&mut row, mass);
            }
            if let Some(m) = carriage {
                put(&mut row, m);
            }
        }
        Self {
            limb_arcs_m,
            carriages,
            weights,
        }
    }

    /// The FE modes `0..count` on these coordinates, (size, count).
    pub fn fe_shapes(&self, fe: &Analysis, count: usize) -> DMatrix<f64> {
        let p = fe.assembly.dofs.platform();
        let mut out = DMatrix::zeros(self.weights.nrows(), count);
        for j in 0..count {
            let phi = fe.modes.shapes.column(j);
            for r in 0..6 {
                out[(r, j)] = phi[p + r];
            }
            let mut row = 6;
            for (limb, arcs) in self.limb_arcs_m.iter().enumerate() {
                for &s in arcs {
                    let u = fe.assembly.limb_point_translation(&phi, limb, s);
                    out.fixed_view_mut::<3, 1>(row, j).copy_from(&u);
                    row += 3;
                }
                if self.carriages[limb] {
                    let node = fe.assembly.meshes[limb]
                        .carriage_node()
                        .expect("a rail limb's FE mesh has its carriage node");
                    let first = fe.assembly.dofs.node(limb, node);
                    for a in 0..3 {
                        out[(row + a, j)] = phi[first + a];
                    }
                    row += 3;
                }
            }
        }
        out
    }

    /// The twin's modes (columns of `shapes`, its body DOFs) on these coordinates.
    pub fn twin_shapes(&self, t: &LumpedTwin, shapes: &DMatrix<f64>) -> DMatrix<f64> {
        let mut points: Vec<Point> = Vec::new();
        for (limb, arcs) in self.limb_arcs_m.iter().enumerate() {
            points.extend(arcs.iter().map(|&s| Point::Limb(limb, s)));
            if self.carriages[limb] {
                points.push(Point::Carriage(limb));
            }
        }
        let mut out = DMatrix::zeros(self.weights.nrows(), shapes.ncols());
        out.rows_mut(0, 6).copy_from(&t.platform_motion(shapes));
        out.rows_mut(6, 3 * points.len())
            .copy_from(&t.translations_at(shapes, &points));
        out
    }
}

fn pct(a: f64, b: f64) -> f64 {
    100.0 * (a - b) / b
}

/// ESPRIT's poles on one cluster's coordinates with one number of lags: ((cluster, lags), poles).
type Solved = ((Vec<usize>, usize), Vec<Pole>);

/// The time-domain estimates of twin mode `m`: (FFT peak, ESPRIT pole), from its modal
/// coordinate (the FFT) and from the coordinates of every twin mode within the pairing window
/// of it, `cluster` (`m` among them), together (ESPRIT).
///
/// Why ESPRIT takes the window's modes together. What rapier adds to the linear twin mixes a
/// little of every mode into each modal coordinate, most of the neighbours', and a near-
/// degenerate pair's eigenvectors are defined only to within their plane (a rounding-level
/// change of the model turns them), so one coordinate alone can leave ESPRIT a single pole
/// between the mode and a neighbour. Found in issue 14: a3-prototype-joints-x4 at (0, 40, 775),
/// mode 6 (364.63 Hz) with mode 5 2.6 % below: a 1e-16 change of the twin's section moved its
/// lone pole from +0.004 % to -0.77 % (damping ratio 0.026, against 0.003 of every true mode);
/// at home the near-degenerate pair 5 and 6 (0.0024 % apart) did the same by +0.81 %. With the
/// window's coordinates together each mode of the window has its pole (the same two, 355.130
/// and 364.647 Hz, from both coordinates), whatever the basis of a pair.
///
/// `solved` keeps ESPRIT's poles ([`Solved`]) by (cluster, lags): the members of a close pair share both,
/// and one decomposition serves them all.
fn time_domain(
    time: &TimeDomain,
    f0: f64,
    m: usize,
    cluster: &[usize],
    solved: &mut Vec<Solved>,
) -> (Option<f64>, Option<(f64, f64)>) {
    let q: Vec<f64> = time.modal.coordinates.row(m).iter().copied().collect();
    let fs = time.response.sample_rate_hz;
    let s = spectra(std::slice::from_ref(&q), fs, Window::Hann, 4);
    let mag: Vec<f64> = s.values[0].iter().map(|c| c.norm()).collect();
    let (lo, hi) = (f0 * (1.0 - PAIRING_WINDOW), f0 * (1.0 + PAIRING_WINDOW));
    let in_window: Vec<usize> = (0..s.freqs_hz.len())
        .filter(|&k| s.freqs_hz[k] >= lo && s.freqs_hz[k] <= hi)
        .collect();
    let fft = match (in_window.first(), in_window.last()) {
        (Some(&k0), Some(&k1)) => find_peaks(&s.freqs_hz[k0..=k1], &mag[k0..=k1], MIN_PROMINENCE)
            .into_iter()
            .max_by(|a, b| a.height.total_cmp(&b.height))
            .map(|p| p.freq_hz),
        _ => None,
    };
    let lags = ESPRIT_LAGS.max((ESPRIT_PERIODS * fs / f0).ceil() as usize);
    let key = (cluster.to_vec(), lags);
    let all = match solved.iter().position(|(k, _)| *k == key) {
        Some(at) => &solved[at].1,
        None => {
            let channels: Vec<Vec<f64>> = cluster
                .iter()
                .map(|&k| time.modal.coordinates.row(k).iter().copied().collect())
                .collect();
            // Two more poles for each further mode of the cluster.
            let order = ESPRIT_ORDER + 2 * (cluster.len() - 1);
            solved.push((key, esprit(&channels, fs, lags, order)));
            &solved[solved.len() - 1].1
        }
    };
    let poles: Vec<&Pole> = all
        .iter()
        .filter(|p| (p.freq_hz / f0 - 1.0).abs() <= PAIRING_WINDOW)
        .collect();
    let strongest = poles.iter().map(|p| p.amplitude).fold(0.0, f64::max);
    let pole = poles
        .iter()
        .filter(|p| p.amplitude >= ESPRIT_MIN_AMPLITUDE * strongest)
        .min_by(|a, b| (a.freq_hz - f0).abs().total_cmp(&(b.freq_hz - f0).abs()))
        .map(|p| (p.freq_hz, p.damping_ratio));
    (fft, pole)
}

/// Pair and judge the FE model against the whole twin (its modes and its impulse test, run
/// with the stiffness-proportional damping `stiffness_damping_s`, s).
pub fn compare(
    params: &Params,
    fe: &Analysis,
    twin: &TwinResult,
    tol: &Tolerances,
    stiffness_damping_s: f64,
) -> Verdict {
    compare_with(
        params,
        fe,
        &twin.twin,
        &twin.convergence,
        twin.time.as_ref().map(|time| ImpulseTest {
            time,
            stiffness_damping_s,
        }),
        tol,
    )
}

/// Pair and judge: the shapes and the extrapolated frequencies always, the time domain when an
/// impulse test is given (without one, the FFT and ESPRIT columns stay empty and are not
/// judged: the eigen-only gate).
pub fn compare_with(
    params: &Params,
    fe: &Analysis,
    lumped: &LumpedTwin,
    convergence: &Convergence,
    test: Option<ImpulseTest<'_>>,
    tol: &Tolerances,
) -> Verdict {
    let time = test.map(|t| t.time);
    let count = tol.modes.min(fe.modes.len());
    let coords = CommonCoordinates::new(params, fe);
    let w = &coords.weights;
    let phi = coords.fe_shapes(fe, count);
    let eigen = &convergence.levels[0];
    let psi = coords.twin_shapes(lumped, &eigen.shapes);
    let mac = correlation::mac_matrix(Some(w), &phi, &psi);
    let fe_hz = &fe.modes.frequencies_hz[..count];
    let pairing = correlation::pair(
        &mac,
        fe_hz,
        &eigen.frequencies_hz,
        PAIRING_WINDOW,
        CLUSTER_GAP,
    );
    // The paired MAC of each group: its subspace against its partners'.
    let mut paired_mac = vec![0.0; count];
    let mut group_of = vec![[0, 0]; count];
    for g in &pairing.clusters {
        let partners: Vec<usize> = g.clone().filter_map(|i| pairing.partner[i]).collect();
        let a: Vec<DVector<f64>> = g.clone().map(|i| phi.column(i).into_owned()).collect();
        let b: Vec<DVector<f64>> = partners
            .iter()
            .map(|&j| psi.column(j).into_owned())
            .collect();
        let value = if partners.len() == g.len() {
            correlation::principal_cosines(Some(w), &a, &b)
                .last()
                .map_or(0.0, |c| c * c)
        } else {
            0.0
        };
        for i in g.clone() {
            paired_mac[i] = value;
            group_of[i] = [g.start + 1, g.end];
        }
    }
    let mut solved = Vec::new();
    let identified: Option<ImpulseIdentification> =
        time.map(|t| identify_impulse(t, &eigen.frequencies_hz, count));
    let beta = test.map_or(0.0, |t| t.stiffness_damping_s);
    let modes: Vec<ModeComparison> = (0..count)
        .map(|i| {
            let f = fe_hz[i];
            let partner = pairing.partner[i];
            let track = partner.and_then(|m| convergence.tracks.get(m).copied().flatten());
            let twin_eigen_hz = partner.map(|m| eigen.frequencies_hz[m]);
            let (fft, pole) = match (partner, time) {
                (Some(m), Some(t)) => {
                    let f = &eigen.frequencies_hz;
                    let cluster: Vec<usize> = (0..f.len())
                        .filter(|&k| (f[k] / f[m] - 1.0).abs() <= PAIRING_WINDOW)
                        .collect();
                    time_domain(t, f[m], m, &cluster, &mut solved)
                }
                _ => (None, None),
            };
            let plscf = identified
                .as_ref()
                .zip(twin_eigen_hz)
                .and_then(|(id, f0)| id.nearest(f0, PAIRING_WINDOW));
            // The twin's complex mode under c = beta K: zeta = beta omega / 2 (module notes of
            // `identified`); only a damped test has one to judge against.
            let test_damping = twin_eigen_hz
                .filter(|_| beta > 0.0)
                .map(|f0| 0.5 * beta * std::f64::consts::TAU * f0);
            let eigen_gap_pct = track.map(|t| pct(t.extrapolated_hz, f));
            let extrapolation_error_pct = track.map(|t| 100.0 * t.error_estimate_hz / f);
            let fft_gap_pct = fft.zip(twin_eigen_hz).map(|(a, b)| pct(a, b));
            let esprit_gap_pct = pole.zip(twin_eigen_hz).map(|((a, _), b)| pct(a, b));
            let j = i + 1;
            let unpaired = format!(
                "no twin mode within {} % pairs with FE mode {j}",
                100.0 * PAIRING_WINDOW
            );
            let unfollowed = if partner.is_none() {
                unpaired.clone()
            } else {
                "the twin mode could not be followed to 4N segments".to_string()
            };
            let levels = &convergence.segments;
            let mut checks = vec![
                Check::relative(
                    format!("f{j}: FE vs the twin at convergence"),
                    &format!(
                        "twin extrapolated from N = {}, {}, {}",
                        levels[0], levels[1], levels[2]
                    ),
                    track.map(|t| t.extrapolated_hz),
                    Some(f),
                    tol.eigen_vs_fe_pct,
                    &unfollowed,
                ),
                Check::bound(
                    format!("f{j}: the twin's extrapolation error estimate, %"),
                    "|R2 - R1| of Richardson's extrapolation",
                    extrapolation_error_pct,
                    Rule::AtMost,
                    0.5 * tol.eigen_vs_fe_pct,
                    &unfollowed,
                ),
            ];
            if time.is_some() {
                let source = format!("twin eigen (N = {})", levels[0]);
                let none = |what: &str| {
                    if partner.is_none() {
                        unpaired.clone()
                    } else {
                        format!(
                            "no {what} within {} % of the twin eigenfrequency",
                            100.0 * PAIRING_WINDOW
                        )
                    }
                };
                checks.push(Check::relative(
                    format!("f{j}: twin FFT vs twin eigen"),
                    &source,
                    twin_eigen_hz,
                    fft,
                    tol.fft_vs_eigen_pct,
                    &none("spectral peak"),
                ));
                checks.push(Check::relative(
                    format!("f{j}: twin ESPRIT vs twin eigen"),
                    &source,
                    twin_eigen_hz,
                    pole.map(|p| p.0),
                    tol.esprit_vs_eigen_pct,
                    &none("ESPRIT pole"),
                ));
                let none_identified = match identified.as_ref().map(|id| &id.modes) {
                    Some(Err(e)) if partner.is_some() => {
                        format!("the pLSCF identification of the impulse test failed: {e}")
                    }
                    _ => none("pLSCF mode"),
                };
                checks.push(Check::relative(
                    format!("f{j}: twin pLSCF vs twin eigen"),
                    &source,
                    twin_eigen_hz,
                    plscf.map(|p| p.freq_hz),
                    tol.plscf_vs_eigen_pct,
                    &none_identified,
                ));
                if let Some(zeta) = test_damping {
                    checks.push(Check::bound(
                        format!("zeta{j}: |twin pLSCF - twin complex mode|"),
                        &format!(
                            "twin complex mode at N = {} under c = beta k (zeta = beta omega / 2 \
                             = {zeta:.3e})",
                            levels[0]
                        ),
                        plscf.map(|p| (p.damping_ratio - zeta).abs()),
                        Rule::AtMost,
                        tol.plscf_damping_abs,
                        &none_identified,
                    ));
                }
            }
            checks.push(Check::bound(
                format!("MAC mode {j}: FE vs twin"),
                "1 (identical shapes); close groups as subspaces",
                partner.map(|_| paired_mac[i]),
                Rule::AtLeast,
                tol.mac_min,
                &unpaired,
            ));
            let failures: Vec<String> = checks.iter().filter_map(|c| c.message.clone()).collect();
            ModeComparison {
                mode: i + 1,
                fe_hz: f,
                twin_mode: partner.map(|m| m + 1),
                group: group_of[i],
                twin_eigen_hz,
                twin_levels_hz: track.map(|t| t.level_hz),
                twin_extrapolated_hz: track.map(|t| t.extrapolated_hz),
                twin_extrapolation_error_hz: track.map(|t| t.error_estimate_hz),
                twin_observed_order: track.and_then(|t| t.observed_order),
                twin_fft_hz: fft,
                twin_esprit_hz: pole.map(|p| p.0),
                twin_esprit_damping_ratio: pole.map(|p| p.1),
                twin_plscf_hz: plscf.map(|p| p.freq_hz),
                twin_plscf_damping_ratio: plscf.map(|p| p.damping_ratio),
                twin_plscf_std_hz: plscf.map(|p| p.std_hz),
                twin_plscf_orders: plscf.map(|p| [p.orders.0, p.orders.1]),
                twin_test_damping_ratio: test_damping,
                eigen_gap_pct,
                discretisation_gap_pct: twin_eigen_hz.map(|t| pct(t, f)),
                extrapolation_error_pct,
                fft_gap_pct,
                esprit_gap_pct,
                plscf_gap_pct: plscf.zip(twin_eigen_hz).map(|(p, b)| pct(p.freq_hz, b)),
                plscf_damping_gap: plscf.zip(test_damping).map(|(p, z)| p.damping_ratio - z),
                mac: paired_mac[i],
                pass: failures.is_empty(),
                checks,
                failures,
            }
        })
        .collect();
    let shapes = shape_correlation(w, &phi, &psi, &mac, &pairing, &group_of);
    let pass = modes.iter().all(|m| m.pass);
    Verdict {
        modes,
        shapes,
        impulse_identification: identified.as_ref().map(ImpulseIdentificationReport::of),
        pass,
    }
}

fn shape_correlation(
    w: &DMatrix<f64>,
    phi: &DMatrix<f64>,
    psi: &DMatrix<f64>,
    mac: &DMatrix<f64>,
    pairing: &correlation::Pairing,
    group_of: &[[usize; 2]],
) -> ShapeCorrelation {
    let co = correlation::cross_orthogonality(Some(w), phi, psi);
    let (mut off_mac, mut off_co, mut min_diag) = (0.0f64, 0.0f64, 1.0f64);
    for i in 0..phi.ncols() {
        for (j, partner) in pairing.partner.iter().enumerate() {
            let Some(p) = *partner else { continue };
            if group_of[i] == group_of[j] {
                if i == j && group_of[i][0] == group_of[i][1] {
                    min_diag = min_diag.min(co[(i, p)].abs());
                }
                continue;
            }
            off_mac = off_mac.max(mac[(i, p)]);
            off_co = off_co.max(co[(i, p)].abs());
        }
    }
    ShapeCorrelation {
        mac_matrix: mac
            .row_iter()
            .map(|r| r.iter().copied().collect())
            .collect(),
        largest_off_diagonal_mac: off_mac,
        cross_orthogonality_min_diagonal: min_diag,
        cross_orthogonality_max_off_diagonal: off_co,
    }
}
