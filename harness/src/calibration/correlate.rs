//! Test-analysis correlation at each measured pose: the FE model's modes paired with the
//! measured ones, by MAC where shapes were measured (Kuhn-Munkres within a frequency window,
//! each pair at least [`PairingSettings::min_mac`], a degenerate FE cluster by its span),
//! else by frequency (with the FE modes that frequency alone cannot tell apart reported);
//! every measured mode left without a partner with its reason ([`Unpaired`]); the
//! frequency differences; the MAC matrix; COMAC per sensor; and the sensor set's autoMAC, which
//! says whether these sensors can tell the modes apart at all.

use covalid_model::{
    Analysis, ModalParams, ModelError, Params, analyze, sensitivity::degenerate_clusters,
};
use nalgebra::{DMatrix, DVector};

use crate::{
    calibration::measured::{MeasuredMode, Measurements},
    calibration::sensors,
    correlation,
    scenario::PoseSpec,
};

/// Settings of the pairing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairingSettings {
    /// Relative half-width of the window a measured mode may pair within.
    pub window: f64,
    /// FE modes closer than this (relative) to a paired one are reported as ones frequency
    /// alone cannot tell apart from it.
    pub ambiguity: f64,
    /// How many FE modes beyond the highest measured mode number are considered.
    pub extra_modes: usize,
    /// The least MAC at the sensors a pair may have (shapes measured); a measured mode whose
    /// best partner within the window falls below it is left unpaired, and said so.
    pub min_mac: f64,
}

/// The default least MAC of a pair: 0.8, between what the same mode and two different modes
/// reach. Measured with the 20-sensor set (`scenarios/sensors/a3-hammer-20.csv`) at (0, 0,
/// 775), (0, 40, 775) and (60, 40, 775), six modes, 1 % shape noise: the prototype's twin
/// against its FE model pairs at 0.9999 and above; two different modes reach 0.375 at most
/// (a measured mode against any other of the 12 FE modes considered; the FE modes' own
/// autoMAC, 0.374). Against the twin of `a3-prototype-motor`, which the motorless model
/// lacks 25 kg at each rear end for, the three platform modes of each pose still pair at 0.999
/// and the limb modes fall to 0.85 to 0.91 where they are recognisably the same and to 0.05 to
/// 0.52 where the motors changed them into other shapes: pairs that would fit a frequency of
/// one shape to another's.
pub const DEFAULT_MIN_MAC: f64 = 0.8;

/// The largest autoMAC of two FE modes at the sensors for the sensor set to tell them apart:
/// 0.3. Below it the two modes' projections on the sensors share under 30 % of their squared
/// length, so their MACs against one measured shape differ by far more than 1 % shape noise
/// moves a MAC; the 20-sensor set reaches 0.033 to 0.040 on the prototype's six modes.
pub const AUTOMAC_DISTINCT: f64 = 0.3;

impl Default for PairingSettings {
    /// A window of 25 %: a model before updating may be off by that much (the paper's f1 and
    /// ours differ by 26 %), and where shapes decide, a wide window costs nothing; 2 % for
    /// ambiguity, twice the largest frequency change a joint stiffness error of 30 % makes in
    /// most modes here; 6 modes to spare; [`DEFAULT_MIN_MAC`].
    fn default() -> Self {
        Self {
            window: 0.25,
            ambiguity: 0.02,
            extra_modes: 6,
            min_mac: DEFAULT_MIN_MAC,
        }
    }
}

impl PairingSettings {
    /// How many FE modes to solve for a pose whose highest measured mode number is `highest`:
    /// `extra_modes` beyond it, at most every DOF of the model.
    pub fn modes_to_solve(&self, highest: usize, params: &Params) -> usize {
        let dofs = covalid_model::DofMap::new(&params.machine, params.mesh.elements_per_limb).len();
        (highest + self.extra_modes).min(dofs)
    }
}

/// Why a measured mode has no FE partner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Unpaired {
    /// No FE mode within the window; the nearest (0-based) and its frequency.
    OutsideWindow { nearest: usize, nearest_hz: f64 },
    /// FE modes within the window, but none with a MAC of at least the least allowed: the
    /// best (0-based) and its MAC.
    BelowMinMac { best: usize, mac: f64, min_mac: f64 },
    /// Every FE mode it could pair with went to another measured mode that matches it better:
    /// its best (0-based) and the measured mode (its number) that took it.
    Taken { best: usize, by: usize },
}

impl std::fmt::Display for Unpaired {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Unpaired::OutsideWindow {
                nearest,
                nearest_hz,
            } => write!(
                f,
                "no FE mode within the window (the nearest, FE mode {}, is at {nearest_hz:.4} Hz)",
                nearest + 1
            ),
            Unpaired::BelowMinMac { best, mac, min_mac } => write!(
                f,
                "no FE mode within the window has MAC >= {min_mac} (the best, FE mode {}, has \
                 {mac:.3})",
                best + 1
            ),
            Unpaired::Taken { best, by } => write!(
                f,
                "its best partner, FE mode {}, pairs better with measured mode {by}",
                best + 1
            ),
        }
    }
}

/// One measured mode and its FE partner.
#[derive(Debug, Clone, PartialEq)]
pub struct ModePair {
    /// The measured mode.
    pub measured: MeasuredMode,
    /// Its FE partner (0-based), if any within the window.
    pub fe_mode: Option<usize>,
    /// The partner's frequency, Hz.
    pub fe_hz: Option<f64>,
    /// (FE - measured) / measured, percent.
    pub difference_pct: Option<f64>,
    /// The pair's MAC at the sensors (shapes measured). For a partner in a degenerate cluster
    /// of FE modes, the MAC of the measured shape with the cluster's span at the sensors (the
    /// largest MAC with any shape of the cluster: within it, an eigensolver's basis is
    /// arbitrary).
    pub mac: Option<f64>,
    /// Paired by its measured shape (MAC); otherwise, its shape not measured, by frequency.
    pub by_shape: bool,
    /// FE modes (0-based) frequency alone cannot tell from the partner: within the ambiguity
    /// of it (reported when the pairing is by frequency).
    pub ambiguous_with: Vec<usize>,
    /// The partner's degenerate cluster, 0-based FE modes (empty for a simple mode; see
    /// [`covalid_model::sensitivity::degenerate_clusters`]); for a mode paired by frequency,
    /// also the FE modes closer to the partner than [`RESOLVED_SIGMAS`] of its standard
    /// deviation, which its frequency cannot tell apart.
    pub fe_cluster: Vec<usize>,
    /// Why there is no partner.
    pub unpaired: Option<Unpaired>,
}

/// A pose's measured shapes (None for a mode measured without one) and the FE shapes at the
/// sensors (sensors x FE modes).
pub type MeasuredShapes<'a> = (&'a [Option<DVector<f64>>], &'a DMatrix<f64>);

/// FE modes closer than this many of a measured frequency's standard deviations form one
/// cluster for a mode paired by frequency alone: 3. Two modes that far apart, each measured with
/// that spread, come out in the wrong order 1.7 % of the time (their difference has the spread
/// sqrt(2) sigma: Phi(-3 / sqrt 2)); nearer, the measured order is mostly noise.
pub const RESOLVED_SIGMAS: f64 = 3.0;

/// The correlation at one pose.
#[derive(Debug, Clone)]
pub struct PoseCorrelation {
    /// The pose.
    pub pose: PoseSpec,
    /// The FE modes considered, Hz.
    pub fe_hz: Vec<f64>,
    /// Whether every measured mode was paired by shape (MAC); each pair says how it was
    /// ([`ModePair::by_shape`]).
    pub by_shape: bool,
    /// One entry per measured mode, in its order.
    pub pairs: Vec<ModePair>,
    /// The MAC of each measured mode (rows) against each FE mode considered (shapes measured).
    pub mac: Option<DMatrix<f64>>,
    /// COMAC per sensor over the paired modes (shapes measured).
    pub comac: Option<Vec<f64>>,
    /// The FE modes' autoMAC at the sensors (sensors given): off-diagonal values near 1 mean
    /// the sensors cannot tell those modes apart.
    pub automac: Option<DMatrix<f64>>,
    /// The FE solution.
    pub fe: Analysis,
}

impl PoseCorrelation {
    /// The largest off-diagonal autoMAC among the FE modes paired, and the pair (0-based).
    pub fn worst_automac(&self) -> Option<(f64, usize, usize)> {
        let a = self.automac.as_ref()?;
        let paired: Vec<usize> = self.pairs.iter().filter_map(|p| p.fe_mode).collect();
        let mut worst: Option<(f64, usize, usize)> = None;
        for (x, &i) in paired.iter().enumerate() {
            for &j in &paired[x + 1..] {
                if worst.is_none_or(|w| a[(i, j)] > w.0) {
                    worst = Some((a[(i, j)], i, j));
                }
            }
        }
        worst
    }
}

/// The MAC of the shape `y` with the span of the columns `c` (the largest MAC of `y` with any
/// combination of them; for one column, their MAC), plain inner product.
pub fn subspace_mac(y: &DVector<f64>, c: &[DVector<f64>]) -> f64 {
    correlation::principal_cosines(None, std::slice::from_ref(y), c)
        .first()
        .map_or(0.0, |v| v * v)
}

/// Pair the measured modes at `pose` with the modes of `fe` (frequencies `fe_hz`), each mode
/// by what was measured of it: `shapes`, when sensors were given, holds each measured mode's
/// shape at the sensors (`None` for a mode measured without one) and the FE modes' shapes
/// there (sensors x FE modes).
///
/// The modes with a shape pair first, by MAC: Kuhn-Munkres within the window, each pair at
/// least `settings.min_mac`, an FE mode of a degenerate cluster counting with the cluster's
/// span (see [`ModePair::mac`]). The modes without one then pair by frequency with the FE
/// modes left, measured pairs with FE pairs first, keeping their order and minimising the
/// squared log ratios ([`pair_by_frequency`], [`correlation::pair_in_order`]). Each FE mode goes to one measured mode at most. Every
/// measured mode without a partner carries the reason ([`Unpaired`]); a mode whose shape was
/// measured is never paired by frequency instead, however its MAC falls. The MAC matrix
/// returned has a row per measured mode, NaN where that mode has no shape.
pub fn pair_modes(
    measured: &[MeasuredMode],
    fe_hz: &[f64],
    shapes: Option<MeasuredShapes>,
    settings: &PairingSettings,
) -> (Vec<ModePair>, Option<DMatrix<f64>>) {
    let meas_hz: Vec<f64> = measured.iter().map(|m| m.frequency_hz).collect();
    let clusters = degenerate_clusters(fe_hz);
    let cluster_of = |j: usize| {
        clusters
            .iter()
            .find(|c| c.contains(&j))
            .cloned()
            .unwrap_or(j..j + 1)
    };
    let within = |i: usize, j: usize| (fe_hz[j] / meas_hz[i] - 1.0).abs() <= settings.window;
    let has_shape = |i: usize| shapes.is_some_and(|(m, _)| m.get(i).is_some_and(Option::is_some));
    // The MAC of each measured shape with each FE mode, and (a degenerate cluster's members
    // carrying the MAC with the cluster's span) what a pair is judged by; NaN rows for the
    // modes without a shape.
    let (mac, judged) = match shapes {
        Some((measured_shapes, fe_shapes)) => {
            let mut mac = DMatrix::from_element(meas_hz.len(), fe_hz.len(), f64::NAN);
            let mut judged = mac.clone();
            for (i, y) in measured_shapes.iter().enumerate().take(meas_hz.len()) {
                let Some(y) = y else { continue };
                for j in 0..fe_hz.len() {
                    let phi = fe_shapes.column(j).into_owned();
                    mac[(i, j)] = correlation::mac(None, y, &phi);
                    let c = cluster_of(j);
                    judged[(i, j)] = if c.len() == 1 {
                        mac[(i, j)]
                    } else {
                        let cols: Vec<DVector<f64>> =
                            c.map(|k| fe_shapes.column(k).into_owned()).collect();
                        subspace_mac(y, &cols)
                    };
                }
            }
            (Some(mac), Some(judged))
        }
        None => (None, None),
    };
    let mut partner: Vec<Option<usize>> = vec![None; meas_hz.len()];
    // By shape: Kuhn-Munkres on the modes with a shape. Pairs below the least MAC get no
    // weight: they never take a partner another measured mode could use (they are refused
    // after the assignment anyway).
    let with_shape: Vec<usize> = (0..meas_hz.len()).filter(|&i| has_shape(i)).collect();
    if let Some(judged) = &judged
        && !with_shape.is_empty()
    {
        let weights = DMatrix::from_fn(with_shape.len(), fe_hz.len(), |r, j| {
            let v = judged[(with_shape[r], j)];
            if v >= settings.min_mac { v } else { 0.0 }
        });
        let hz: Vec<f64> = with_shape.iter().map(|&i| meas_hz[i]).collect();
        // No cluster handling among the measured modes: they are told apart by their shapes,
        // the FE clusters were handled above.
        let by_shape = correlation::pair(&weights, &hz, fe_hz, settings.window, 0.0).partner;
        for (r, p) in by_shape.into_iter().enumerate() {
            let i = with_shape[r];
            partner[i] = p.filter(|&j| judged[(i, j)] >= settings.min_mac);
        }
    }
    // By frequency: the modes without a shape, with the FE modes the shapes left.
    let without: Vec<usize> = (0..meas_hz.len()).filter(|&i| !has_shape(i)).collect();
    if !without.is_empty() {
        let mut available = vec![true; fe_hz.len()];
        for j in partner.iter().flatten() {
            available[*j] = false;
        }
        let sigma = without
            .iter()
            .map(|&i| measured[i].std_hz)
            .fold(0.0, f64::max);
        for (r, p) in pair_by_frequency(&without, &meas_hz, fe_hz, &available, sigma, settings)
            .into_iter()
            .enumerate()
        {
            partner[without[r]] = p;
        }
    }
    let reason = |i: usize, partner: &[Option<usize>]| -> Unpaired {
        let nearest = (0..fe_hz.len()).min_by(|&a, &b| {
            let d = |j: usize| (fe_hz[j] / meas_hz[i]).ln().abs();
            d(a).total_cmp(&d(b))
        });
        let candidates: Vec<usize> = (0..fe_hz.len()).filter(|&j| within(i, j)).collect();
        let best = match &judged {
            Some(judged) if has_shape(i) => candidates
                .iter()
                .copied()
                .max_by(|&a, &b| judged[(i, a)].total_cmp(&judged[(i, b)])),
            _ => candidates.first().copied().and(nearest),
        };
        match best {
            None => {
                let nearest = nearest.unwrap_or(0);
                Unpaired::OutsideWindow {
                    nearest,
                    nearest_hz: fe_hz.get(nearest).copied().unwrap_or(f64::NAN),
                }
            }
            Some(best) => match &judged {
                Some(judged) if has_shape(i) && judged[(i, best)] < settings.min_mac => {
                    Unpaired::BelowMinMac {
                        best,
                        mac: judged[(i, best)],
                        min_mac: settings.min_mac,
                    }
                }
                _ => {
                    // Within a cluster, any member stands for the cluster.
                    let c = cluster_of(best);
                    let by = partner
                        .iter()
                        .position(|p| p.is_some_and(|j| c.contains(&j)))
                        .map_or(0, |k| measured[k].mode);
                    Unpaired::Taken { best, by }
                }
            },
        }
    };
    let pairs = measured
        .iter()
        .enumerate()
        .map(|(i, m)| {
            let fe_mode = partner[i];
            let fe = fe_mode.map(|j| fe_hz[j]);
            let ambiguous_with = match fe_mode {
                Some(j) if !has_shape(i) => (0..fe_hz.len())
                    .filter(|&k| k != j && (fe_hz[k] / fe_hz[j] - 1.0).abs() <= settings.ambiguity)
                    .collect(),
                _ => Vec::new(),
            };
            // By frequency alone, FE neighbours closer than RESOLVED_SIGMAS of the measured
            // mode's spread are a cluster too: which of them the mode is, the frequency cannot
            // say (the symmetric A3's lateral pair, 5e-5 apart, under 0.05 Hz of noise), and
            // pairing it to one would let the fit chase the noise's order.
            let fe_cluster = fe_mode
                .map(|j| {
                    let c = cluster_of(j);
                    if has_shape(i) {
                        return c;
                    }
                    let close = RESOLVED_SIGMAS * m.std_hz;
                    let (mut lo, mut hi) = (c.start, c.end);
                    while lo > 0 && fe_hz[lo] - fe_hz[lo - 1] < close {
                        lo -= 1;
                    }
                    while hi < fe_hz.len() && fe_hz[hi] - fe_hz[hi - 1] < close {
                        hi += 1;
                    }
                    lo..hi
                })
                .filter(|c| c.len() > 1)
                .map_or_else(Vec::new, |c| c.collect());
            ModePair {
                measured: *m,
                fe_mode,
                fe_hz: fe,
                difference_pct: fe.map(|f| 100.0 * (f / m.frequency_hz - 1.0)),
                mac: fe_mode
                    .zip(judged.as_ref())
                    .map(|(j, judged)| judged[(i, j)])
                    .filter(|v| !v.is_nan()),
                by_shape: has_shape(i),
                ambiguous_with,
                fe_cluster,
                unpaired: fe_mode.is_none().then(|| reason(i, &partner)),
            }
        })
        .collect();
    (pairs, mac)
}

/// Runs of neighbours closer than `close` in an ascending list of frequencies (indices into
/// it), each run in order.
fn runs(hz: &[f64], close: f64) -> Vec<Vec<usize>> {
    let mut out: Vec<Vec<usize>> = Vec::new();
    for k in 0..hz.len() {
        match out.last_mut() {
            Some(run) if hz[k] - hz[run[run.len() - 1]] < close => run.push(k),
            _ => out.push(vec![k]),
        }
    }
    out
}

/// The frequency pairing of the measured modes `modes` (indices into `meas_hz`) with the FE
/// modes still `available`: each mode's partner, in `modes`' order.
///
/// Frequency alone knows the order of modes and their multiplicity: a measured pair closer
/// than [`RESOLVED_SIGMAS`] times `sigma` (the symmetric A3's lateral pairs) is one physical
/// pair, whose partner is an FE pair as close, not a single FE mode and its neighbour. So the
/// measured runs of each multiplicity pair first with the FE runs of the same multiplicity,
/// in order by their mean frequencies ([`correlation::pair_in_order`]), members in order
/// within; the modes this leaves then pair in order with the FE modes left. Where a single
/// mode and a pair cross between the prior model and the truth (at the A3's home pose, the
/// prior's fourth mode is a single below a pair and the stiffer truth's is a pair below a
/// single), order alone would pair the measured pair's upper member with the FE single;
/// multiplicity keeps the pair a pair.
fn pair_by_frequency(
    modes: &[usize],
    meas_hz: &[f64],
    fe_hz: &[f64],
    available: &[bool],
    sigma: f64,
    settings: &PairingSettings,
) -> Vec<Option<usize>> {
    let close = RESOLVED_SIGMAS * sigma;
    let mut order: Vec<usize> = (0..modes.len()).collect();
    order.sort_by(|&a, &b| meas_hz[modes[a]].total_cmp(&meas_hz[modes[b]]));
    let sorted_hz: Vec<f64> = order.iter().map(|&k| meas_hz[modes[k]]).collect();
    // Measured runs, as positions in `modes`.
    let measured_runs: Vec<Vec<usize>> = runs(&sorted_hz, close)
        .into_iter()
        .map(|r| r.into_iter().map(|k| order[k]).collect())
        .collect();
    let free: Vec<usize> = (0..fe_hz.len()).filter(|&j| available[j]).collect();
    let free_hz: Vec<f64> = free.iter().map(|&j| fe_hz[j]).collect();
    let fe_runs: Vec<Vec<usize>> = runs(&free_hz, close)
        .into_iter()
        .map(|r| r.into_iter().map(|k| free[k]).collect())
        .collect();
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let mut partner: Vec<Option<usize>> = vec![None; modes.len()];
    let mut taken = vec![false; fe_hz.len()];
    let mut sizes: Vec<usize> = measured_runs.iter().map(Vec::len).collect();
    sizes.sort_unstable();
    sizes.dedup();
    for size in sizes.into_iter().rev().filter(|&n| n > 1) {
        let ours: Vec<&Vec<usize>> = measured_runs.iter().filter(|r| r.len() == size).collect();
        let theirs: Vec<&Vec<usize>> = fe_runs.iter().filter(|r| r.len() == size).collect();
        if theirs.is_empty() {
            continue;
        }
        let ours_hz: Vec<f64> = ours
            .iter()
            .map(|r| mean(&r.iter().map(|&k| meas_hz[modes[k]]).collect::<Vec<_>>()))
            .collect();
        let theirs_hz: Vec<f64> = theirs
            .iter()
            .map(|r| mean(&r.iter().map(|&j| fe_hz[j]).collect::<Vec<_>>()))
            .collect();
        let all = vec![true; theirs.len()];
        let runs_paired = correlation::pair_in_order(&ours_hz, &theirs_hz, settings.window, &all);
        for (r, p) in runs_paired.into_iter().enumerate() {
            let Some(q) = p else { continue };
            for (&k, &j) in ours[r].iter().zip(theirs[q]) {
                partner[k] = Some(j);
                taken[j] = true;
            }
        }
    }
    // The rest, in order, with the FE modes left.
    let rest: Vec<usize> = (0..modes.len()).filter(|&k| partner[k].is_none()).collect();
    if !rest.is_empty() {
        let left: Vec<bool> = (0..fe_hz.len())
            .map(|j| available[j] && !taken[j])
            .collect();
        let hz: Vec<f64> = rest.iter().map(|&k| meas_hz[modes[k]]).collect();
        for (r, p) in correlation::pair_in_order(&hz, fe_hz, settings.window, &left)
            .into_iter()
            .enumerate()
        {
            partner[rest[r]] = p;
        }
    }
    partner
}

/// The measured shape of each of the modes at `pose` (`None` for a mode measured without
/// one), when the measurements have sensors.
pub fn measured_shapes(
    measurements: &Measurements,
    pose: &PoseSpec,
    modes: &[MeasuredMode],
) -> Option<Vec<Option<DVector<f64>>>> {
    if measurements.sensors.is_empty() {
        return None;
    }
    Some(
        modes
            .iter()
            .map(|m| {
                measurements
                    .shape(pose, m.mode)
                    .map(|s| DVector::from_column_slice(&s.values))
            })
            .collect(),
    )
}

/// Correlate the FE model of `params` with the measurements at every measured pose.
pub fn correlate(
    params: &Params,
    measurements: &Measurements,
    settings: &PairingSettings,
) -> Result<Vec<PoseCorrelation>, (PoseSpec, ModelError)> {
    measurements
        .poses()
        .into_iter()
        .map(|pose| {
            let measured = measurements.at(&pose);
            let highest = measured.iter().map(|m| m.mode).max().unwrap_or(1);
            let count = settings.modes_to_solve(highest, params);
            let fe = analyze(params, &pose.to_pose(), &ModalParams { modes: count })
                .map_err(|e| (pose, e))?;
            let fe_hz = fe.modes.frequencies_hz.clone();
            let sensors = &measurements.sensors;
            let at_sensors =
                (!sensors.is_empty()).then(|| sensors::fe_at_sensors(&fe, sensors, fe_hz.len()));
            let shapes = measured_shapes(measurements, &pose, &measured);
            let (pairs, mac) = pair_modes(
                &measured,
                &fe_hz,
                shapes.as_deref().zip(at_sensors.as_ref()),
                settings,
            );
            let comac = shapes.as_ref().zip(at_sensors.as_ref()).and_then(|(m, f)| {
                // COMAC over the pairs made by shape (a mode without one has nothing to add).
                let paired: Vec<(usize, usize, &DVector<f64>)> = pairs
                    .iter()
                    .enumerate()
                    .filter_map(|(i, p)| Some((i, p.fe_mode?, m[i].as_ref()?)))
                    .collect();
                (!paired.is_empty()).then(|| {
                    let a = DMatrix::from_columns(
                        &paired
                            .iter()
                            .map(|&(_, j, _)| f.column(j).into_owned())
                            .collect::<Vec<_>>(),
                    );
                    let b = DMatrix::from_columns(
                        &paired
                            .iter()
                            .map(|&(_, _, y)| y.clone())
                            .collect::<Vec<_>>(),
                    );
                    correlation::comac(&a, &b)
                })
            });
            let automac = at_sensors
                .as_ref()
                .map(|f| correlation::mac_matrix(None, f, f));
            Ok(PoseCorrelation {
                pose,
                fe_hz,
                by_shape: pairs.iter().all(|p| p.by_shape),
                pairs,
                mac,
                comac,
                automac,
                fe,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mode(mode: usize, frequency_hz: f64) -> MeasuredMode {
        MeasuredMode {
            pose: PoseSpec {
                psi_deg: 0.0,
                theta_deg: 0.0,
                z_mm: 775.0,
            },
            mode,
            frequency_hz,
            std_hz: 0.02,
        }
    }

    /// Each column of `m` as one measured mode's shape.
    fn columns(m: &DMatrix<f64>) -> Vec<Option<DVector<f64>>> {
        (0..m.ncols())
            .map(|j| Some(m.column(j).into_owned()))
            .collect()
    }

    /// One mode of a pose measured without its shape (issue 22): the others still pair by
    /// shape, each held to the least MAC (two shapes no FE mode has stay unpaired, with their
    /// MACs, instead of the whole pose falling back to frequency), and the shapeless one
    /// pairs by frequency with an FE mode the shapes left.
    #[test]
    fn a_mode_without_a_shape_pairs_by_frequency_and_the_others_keep_the_least_mac() {
        let fe_hz = [60.0, 80.0, 100.0];
        let fe = DMatrix::from_row_slice(
            3,
            3,
            &[
                1.0, 0.0, 0.0, //
                0.0, 1.0, 0.0, //
                0.0, 0.0, 1.0,
            ],
        );
        let y = |v: [f64; 3]| Some(DVector::from_column_slice(&v));
        // Mode 1 like FE 1; mode 2 without a shape; mode 3 at FE 3's frequency with a shape
        // half like FE 2 (MAC 0.5 with it, 0.5 with FE 3: below the least MAC).
        let measured = [mode(1, 60.2), mode(2, 79.0), mode(3, 100.3)];
        let shapes = vec![y([1.0, 0.0, 0.0]), None, y([0.0, 1.0, 1.0])];
        let (pairs, mac) = pair_modes(
            &measured,
            &fe_hz,
            Some((&shapes, &fe)),
            &PairingSettings::default(),
        );
        assert_eq!(pairs[0].fe_mode, Some(0));
        assert!(pairs[0].by_shape);
        assert_eq!(pairs[1].fe_mode, Some(1));
        assert!(!pairs[1].by_shape && pairs[1].mac.is_none());
        assert_eq!(pairs[2].fe_mode, None);
        assert!(
            matches!(pairs[2].unpaired, Some(Unpaired::BelowMinMac { mac, .. }) if (mac - 0.5).abs() < 1e-12),
            "{:?}",
            pairs[2]
        );
        let mac = mac.unwrap();
        assert!(mac.row(1).iter().all(|v| v.is_nan()));
        assert!((mac[(2, 2)] - 0.5).abs() < 1e-12);
    }

    /// By frequency alone a measured pair pairs with an FE pair: the A3's home pose, where the
    /// prior's fourth mode is a single below a lateral pair and the stiffer truth's a pair
    /// below a single (the numbers of `harness/tests/updating.rs`' frequency-only campaign).
    /// Order alone would give measured 5 the FE pair's lower member and measured 6 its upper
    /// one, with measured 4 on the FE single; multiplicity keeps the pairs whole, and the
    /// first pair, whose measured order the noise reversed, is one cluster.
    #[test]
    fn by_frequency_a_pair_pairs_with_a_pair() {
        let fe_hz = [63.2009, 63.2043, 94.3532, 201.5066, 205.0629, 205.0651];
        let hz = [61.2920, 61.2744, 87.6400, 194.6135, 194.6187, 213.6430];
        let measured: Vec<MeasuredMode> = hz
            .iter()
            .enumerate()
            .map(|(k, &f)| MeasuredMode {
                std_hz: 0.05,
                ..mode(k + 1, f)
            })
            .collect();
        let (pairs, _) = pair_modes(&measured, &fe_hz, None, &PairingSettings::default());
        let partners: Vec<Option<usize>> = pairs.iter().map(|p| p.fe_mode).collect();
        assert_eq!(
            partners,
            [Some(1), Some(0), Some(2), Some(4), Some(5), Some(3)],
            "{pairs:#?}"
        );
        assert_eq!(pairs[0].fe_cluster, vec![0, 1]);
        assert_eq!(pairs[3].fe_cluster, vec![4, 5]);
        assert!(pairs[5].fe_cluster.is_empty());
        // Order alone (a measured spread too large to tell the pairs): in order, crossing.
        let loose: Vec<MeasuredMode> = measured
            .iter()
            .map(|m| MeasuredMode { std_hz: 1e-4, ..*m })
            .collect();
        let (pairs, _) = pair_modes(&loose, &fe_hz, None, &PairingSettings::default());
        assert_eq!(pairs[5].fe_mode, Some(5));
    }

    #[test]
    fn every_measured_mode_without_a_partner_says_why() {
        // Three FE modes at four sensors, the first two a degenerate pair.
        let fe_hz = [60.0, 60.0, 100.0];
        let fe = DMatrix::from_row_slice(
            4,
            3,
            &[
                1.0, 0.0, 0.0, //
                0.0, 1.0, 0.0, //
                0.0, 0.0, 1.0, //
                0.0, 0.0, 0.0,
            ],
        );
        // Measured: a mixture of the pair (its MAC with either member alone is 0.5, with their
        // span 1), a second shape like the third FE mode, a shape no FE mode has (only the
        // fourth sensor moves), and a mode far from every FE frequency.
        let measured = [mode(1, 60.1), mode(2, 99.0), mode(3, 61.0), mode(4, 500.0)];
        let shapes = DMatrix::from_row_slice(
            4,
            4,
            &[
                1.0, 0.0, 0.0, 0.0, //
                1.0, 0.0, 0.0, 0.0, //
                0.0, 1.0, 0.1, 1.0, //
                0.0, 0.0, 1.0, 0.0,
            ],
        );
        let shapes = columns(&shapes);
        let settings = PairingSettings::default();
        let (pairs, mac) = pair_modes(&measured, &fe_hz, Some((&shapes, &fe)), &settings);
        let mac = mac.unwrap();
        assert!((mac[(0, 0)] - 0.5).abs() < 1e-12 && (mac[(0, 1)] - 0.5).abs() < 1e-12);
        // The mixture pairs with the cluster, judged by its span.
        assert!(pairs[0].fe_mode.is_some_and(|j| j < 2), "{:?}", pairs[0]);
        assert_eq!(pairs[0].fe_cluster, vec![0, 1]);
        assert!((pairs[0].mac.unwrap() - 1.0).abs() < 1e-12);
        assert_eq!(pairs[1].fe_mode, Some(2));
        // No FE mode has the third one's shape: MAC 0.01 with FE mode 3, 0 with the pair.
        match pairs[2].unpaired {
            Some(Unpaired::BelowMinMac { mac, min_mac, .. }) => {
                assert!(mac < 0.02 && min_mac == DEFAULT_MIN_MAC, "{mac}");
            }
            other => panic!("{other:?}"),
        }
        assert_eq!(pairs[2].fe_mode, None);
        match pairs[3].unpaired {
            Some(Unpaired::OutsideWindow {
                nearest,
                nearest_hz,
            }) => assert!(nearest == 2 && nearest_hz == 100.0),
            other => panic!("{other:?}"),
        }
        // With no least MAC the third pairs with the cluster's other member.
        let loose = PairingSettings {
            min_mac: 0.0,
            ..settings
        };
        let (pairs, _) = pair_modes(&measured, &fe_hz, Some((&shapes, &fe)), &loose);
        assert!(pairs[2].fe_mode.is_some());
        // By frequency, two measured modes near one FE mode: the closer takes it, the other
        // is told which one did.
        let measured = [mode(1, 100.5), mode(2, 99.0)];
        let (pairs, _) = pair_modes(&measured, &[100.0, 300.0], None, &settings);
        assert_eq!(pairs[0].fe_mode, Some(0));
        assert_eq!(pairs[1].unpaired, Some(Unpaired::Taken { best: 0, by: 1 }));
        assert!(
            pairs[1]
                .unpaired
                .unwrap()
                .to_string()
                .contains("pairs better with measured mode 1")
        );
    }

    #[test]
    fn the_mac_with_a_span_is_the_best_mac_of_any_combination() {
        let y = DVector::from_row_slice(&[1.0, 2.0, 0.5]);
        let c = [
            DVector::from_row_slice(&[1.0, 0.0, 0.0]),
            DVector::from_row_slice(&[0.0, 1.0, 0.0]),
        ];
        // The projection onto the span keeps 1 + 4 of 5.25.
        assert!((subspace_mac(&y, &c) - 5.0 / 5.25).abs() < 1e-12);
        // One column: the plain MAC.
        let plain = correlation::mac(None, &y, &c[1]);
        assert!((subspace_mac(&y, &c[1..]) - plain).abs() < 1e-12);
    }
}
