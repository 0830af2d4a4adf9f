//! Automatic selection of the physical modes from a stabilisation diagram: the fully stable
//! poles clustered across orders, a cluster kept as a mode when it holds poles from enough of
//! the orders, each mode reported as its representative pole with the spread over orders as
//! its uncertainty.
//!
//! # The clustering
//!
//! Average-linkage agglomerative clustering (UPGMA) of the poles with status
//! [`PoleStatus::Stable`], with the distance
//!
//! d(a, b) = |f_a - f_b| / (freq_rel (f_a + f_b) / 2),
//!
//! so that d <= 1 is the diagram's own frequency test, and two rules:
//!
//! - clusters merge while their average distance is at most 1;
//! - two clusters that hold poles of the same order never merge: the poles of one order are
//!   distinct roots of one polynomial, so two of them are two modes. This is what keeps two
//!   modes closer than `freq_rel` apart (a pair 0.5 % apart under the 1 % limit) in two
//!   clusters, and never lets one mode take two poles of an order.
//!
//! Damping is not in the distance: it has done its work in the status (a pole is fully stable
//! only if its damping agrees with the previous order's within `damping_rel`), and across
//! many orders the damping of a noisy mode drifts by more than 5 % (the least-squares bias
//! shrinks as the order grows), so a distance in damping would split one mode into several
//! clusters by order range.
//!
//! Poles are first split where consecutive frequencies (sorted) are more than `freq_rel`
//! apart: no cluster can span such a gap (its average distance would exceed 1 for the poles
//! either side), and the clustering's cubic cost is then paid per group of close poles only.
//!
//! # The representative and the uncertainty
//!
//! The representative is the cluster's pole closest to its median frequency and median damping
//! ratio, in units of the stability limits (max of |f - f_med| / (freq_rel f_med) and
//! |zeta - zeta_med| / (damping_rel zeta_med)); ties go to the highest order. The spread is the
//! sample standard deviation over the cluster's poles, one a order: an estimate of how much
//! the order moves the result, which covers the noise's scatter when the cluster holds
//! enough orders (it does not see a bias common to all orders).

use super::IdentificationError;
use super::stabilisation::{DiagramPole, PoleStatus, StabilisationDiagram, StabilityCriteria};

/// Parameters of [`select_modes`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SelectionParams {
    /// The least share of the diagram's orders a cluster must hold poles from to be a mode.
    /// Default 0.3: a physical mode is stable at nearly every order above the one that can
    /// hold all the band's modes (typically under half the highest order), while a pole that
    /// models noise or an edge comes and goes and is stable at a few consecutive orders.
    pub min_order_share: f64,
    /// The second singular value of a mode's residue matrix over its first above which the
    /// mode is reported as probably two coincident modes (with two references or more; see
    /// [`super::identify`]). Default 0.1: a single mode's residue psi l^T is rank one up to
    /// the noise (1 % noise on the FRFs gives ratios near 0.01 in this module's tests), while
    /// two modes of comparable size in one residue give a ratio of the order of 1.
    pub coincidence_ratio: f64,
}

impl Default for SelectionParams {
    fn default() -> Self {
        Self {
            min_order_share: 0.3,
            coincidence_ratio: 0.1,
        }
    }
}

/// A mode picked from the diagram.
#[derive(Debug, Clone, PartialEq)]
pub struct SelectedMode {
    /// The representative pole (module notes).
    pub pole: DiagramPole,
    /// The cluster's median frequency, Hz.
    pub median_hz: f64,
    /// The cluster's median damping ratio.
    pub median_damping: f64,
    /// Sample standard deviation of the cluster's frequencies, Hz (0 for one pole).
    pub std_hz: f64,
    /// Sample standard deviation of the cluster's damping ratios (0 for one pole).
    pub std_damping: f64,
    /// The cluster's poles (one a order).
    pub poles: usize,
    /// Their share of the diagram's orders.
    pub order_share: f64,
    /// The lowest and highest order in the cluster.
    pub orders: (usize, usize),
}

/// The modes of `diagram`, ascending in frequency (module notes).
pub fn select_modes(
    diagram: &StabilisationDiagram,
    criteria: &StabilityCriteria,
    params: &SelectionParams,
) -> Result<Vec<SelectedMode>, IdentificationError> {
    criteria.validate()?;
    if !(params.min_order_share > 0.0 && params.min_order_share <= 1.0) {
        return Err(IdentificationError::InvalidParameter {
            name: "SelectionParams::min_order_share",
            value: params.min_order_share,
            allowed: "above 0 and at most 1",
        });
    }
    if !(params.coincidence_ratio > 0.0 && params.coincidence_ratio <= 1.0) {
        return Err(IdentificationError::InvalidParameter {
            name: "SelectionParams::coincidence_ratio",
            value: params.coincidence_ratio,
            allowed: "above 0 and at most 1",
        });
    }
    let mut stable: Vec<&DiagramPole> = diagram
        .poles
        .iter()
        .filter(|p| p.status == PoleStatus::Stable)
        .collect();
    stable.sort_by(|a, b| a.freq_hz.total_cmp(&b.freq_hz));
    let n_orders = diagram.orders.len().max(1);
    let mut modes = Vec::new();
    let mut start = 0;
    while start < stable.len() {
        let mut end = start + 1;
        while end < stable.len()
            && stable[end].freq_hz - stable[end - 1].freq_hz
                <= criteria.freq_rel * stable[end - 1].freq_hz
        {
            end += 1;
        }
        for cluster in cluster(&stable[start..end], criteria.freq_rel) {
            let share = cluster.len() as f64 / n_orders as f64;
            if share >= params.min_order_share {
                modes.push(summarise(&cluster, share, criteria));
            }
        }
        start = end;
    }
    modes.sort_by(|a, b| a.pole.freq_hz.total_cmp(&b.pole.freq_hz));
    Ok(modes)
}

/// Average-linkage clustering of `poles` under the frequency distance, never merging
/// clusters that share an order.
fn cluster<'a>(poles: &[&'a DiagramPole], freq_rel: f64) -> Vec<Vec<&'a DiagramPole>> {
    let n = poles.len();
    let dist = |a: &DiagramPole, b: &DiagramPole| {
        (a.freq_hz - b.freq_hz).abs() / (freq_rel * 0.5 * (a.freq_hz + b.freq_hz))
    };
    let mut members: Vec<Vec<usize>> = (0..n).map(|i| vec![i]).collect();
    let mut orders: Vec<Vec<usize>> = poles.iter().map(|p| vec![p.order]).collect();
    let mut alive = vec![true; n];
    let mut d = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            d[i * n + j] = dist(poles[i], poles[j]);
        }
    }
    loop {
        let mut best: Option<(usize, usize, f64)> = None;
        for i in (0..n).filter(|&i| alive[i]) {
            for j in (i + 1..n).filter(|&j| alive[j]) {
                let dij = d[i * n + j];
                if dij <= 1.0
                    && best.is_none_or(|(_, _, b)| dij < b)
                    && !orders[i].iter().any(|o| orders[j].contains(o))
                {
                    best = Some((i, j, dij));
                }
            }
        }
        let Some((i, j, _)) = best else { break };
        // Lance-Williams for the average linkage.
        let (ni, nj) = (members[i].len() as f64, members[j].len() as f64);
        for k in (0..n).filter(|&k| alive[k] && k != i && k != j) {
            let v = (ni * d[i * n + k] + nj * d[j * n + k]) / (ni + nj);
            d[i * n + k] = v;
            d[k * n + i] = v;
        }
        let moved = std::mem::take(&mut members[j]);
        members[i].extend(moved);
        let moved = std::mem::take(&mut orders[j]);
        orders[i].extend(moved);
        alive[j] = false;
    }
    (0..n)
        .filter(|&i| alive[i])
        .map(|i| members[i].iter().map(|&k| poles[k]).collect())
        .collect()
}

/// The median of `v` (sorted copy; mean of the middle two for an even count).
fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    }
}

/// The sample standard deviation of `v` (0 for fewer than two values).
fn std_dev(v: &[f64]) -> f64 {
    let n = v.len();
    if n < 2 {
        return 0.0;
    }
    let mean = v.iter().sum::<f64>() / n as f64;
    (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
}

fn summarise(cluster: &[&DiagramPole], share: f64, c: &StabilityCriteria) -> SelectedMode {
    let f: Vec<f64> = cluster.iter().map(|p| p.freq_hz).collect();
    let z: Vec<f64> = cluster.iter().map(|p| p.damping_ratio).collect();
    let (f_med, z_med) = (median(&f), median(&z));
    let distance = |p: &DiagramPole| {
        ((p.freq_hz - f_med).abs() / (c.freq_rel * f_med))
            .max((p.damping_ratio - z_med).abs() / (c.damping_rel * z_med))
    };
    let pole = cluster
        .iter()
        .min_by(|a, b| {
            distance(a)
                .total_cmp(&distance(b))
                .then(b.order.cmp(&a.order))
        })
        .map(|p| (*p).clone())
        .expect("a cluster has a pole");
    SelectedMode {
        pole,
        median_hz: f_med,
        median_damping: z_med,
        std_hz: std_dev(&f),
        std_damping: std_dev(&z),
        poles: cluster.len(),
        order_share: share,
        orders: (
            cluster.iter().map(|p| p.order).min().unwrap_or(0),
            cluster.iter().map(|p| p.order).max().unwrap_or(0),
        ),
    }
}
