//! Generic modal correlation: MAC matrices in a weighted inner product, subspaces of close modes
//! compared by their principal angles, and the pairing of two mode sets that maximises the total
//! MAC within a frequency window (Kuhn-Munkres, from the `pathfinding` crate).
//!
//! Plain numerics on shapes given as columns over one set of coordinates; what the coordinates
//! are (platform motion, limb points, sensors) is the caller's business. Both the verdict and
//! the twin's own convergence study use it.

use std::ops::Range;

use nalgebra::{DMatrix, DVector};
use pathfinding::prelude::{Matrix, kuhn_munkres};

/// The weighted inner product x^T W y (W symmetric positive semi-definite; `None`: identity).
fn inner(w: Option<&DMatrix<f64>>, x: &DVector<f64>, y: &DVector<f64>) -> f64 {
    match w {
        Some(w) => x.dot(&(w * y)),
        None => x.dot(y),
    }
}

/// MAC of two real shapes in the inner product W: (x^T W y)^2 / ((x^T W x)(y^T W y)); 0 when
/// either has no norm.
pub fn mac(w: Option<&DMatrix<f64>>, x: &DVector<f64>, y: &DVector<f64>) -> f64 {
    let (xx, yy) = (inner(w, x, x), inner(w, y, y));
    if xx <= 0.0 || yy <= 0.0 {
        return 0.0;
    }
    let xy = inner(w, x, y);
    (xy * xy / (xx * yy)).clamp(0.0, 1.0)
}

/// The MAC matrix of the columns of `a` (rows of the result) against those of `b`.
pub fn mac_matrix(w: Option<&DMatrix<f64>>, a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    let a_cols: Vec<DVector<f64>> = a.column_iter().map(|c| c.into_owned()).collect();
    let b_cols: Vec<DVector<f64>> = b.column_iter().map(|c| c.into_owned()).collect();
    DMatrix::from_fn(a_cols.len(), b_cols.len(), |i, j| {
        mac(w, &a_cols[i], &b_cols[j])
    })
}

/// The cross-orthogonality of the columns of `a` against those of `b`, each scaled to unit
/// W-norm: C_ij = a_i^T W b_j / (|a_i|_W |b_j|_W). Its squares are the MAC values; its signs
/// and its off-diagonal size say how orthogonal the paired sets are to each other.
pub fn cross_orthogonality(
    w: Option<&DMatrix<f64>>,
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
) -> DMatrix<f64> {
    let norm = |x: &DVector<f64>| inner(w, x, x).max(0.0).sqrt();
    let a_cols: Vec<DVector<f64>> = a.column_iter().map(|c| c.into_owned()).collect();
    let b_cols: Vec<DVector<f64>> = b.column_iter().map(|c| c.into_owned()).collect();
    DMatrix::from_fn(a_cols.len(), b_cols.len(), |i, j| {
        let d = norm(&a_cols[i]) * norm(&b_cols[j]);
        if d > 0.0 {
            inner(w, &a_cols[i], &b_cols[j]) / d
        } else {
            0.0
        }
    })
}

/// W-orthonormal basis of the span of `x`'s columns (modified Gram-Schmidt, twice); columns
/// with no norm left are dropped.
fn orthonormal(w: Option<&DMatrix<f64>>, x: &[DVector<f64>]) -> Vec<DVector<f64>> {
    let mut basis: Vec<DVector<f64>> = Vec::with_capacity(x.len());
    for v in x {
        let scale = inner(w, v, v).max(0.0).sqrt();
        let mut v = v.clone();
        for _ in 0..2 {
            for b in &basis {
                let d = inner(w, b, &v);
                v -= b * d;
            }
        }
        let n = inner(w, &v, &v).max(0.0).sqrt();
        if n > 1e-10 * scale && n > 0.0 {
            basis.push(v / n);
        }
    }
    basis
}

/// Cosines of the principal angles between the spans of `a` and `b` (W inner product),
/// largest first: the singular values of Qa^T W Qb for W-orthonormal bases Qa, Qb. For two
/// single shapes the one cosine squared is their MAC; for two pairs of close modes, the
/// smallest cosine squared says how well one pair's plane matches the other's, whichever way
/// each model happened to split it.
pub fn principal_cosines(
    w: Option<&DMatrix<f64>>,
    a: &[DVector<f64>],
    b: &[DVector<f64>],
) -> Vec<f64> {
    let qa = orthonormal(w, a);
    let qb = orthonormal(w, b);
    if qa.is_empty() || qb.is_empty() {
        return vec![0.0; a.len().min(b.len())];
    }
    let c = DMatrix::from_fn(qa.len(), qb.len(), |i, j| inner(w, &qa[i], &qb[j]));
    let mut s: Vec<f64> = c
        .svd(false, false)
        .singular_values
        .iter()
        .map(|v| v.clamp(0.0, 1.0))
        .collect();
    s.sort_by(|x, y| y.total_cmp(x));
    // A basis that lost a column (dependent shapes) matches nothing in its place.
    s.resize(a.len().min(b.len()), 0.0);
    s
}

/// Consecutive runs of ascending `freqs_hz` whose neighbours lie within `gap` relative of each
/// other (|f_k+1 / f_k - 1| <= gap): the close or degenerate groups, singletons included.
pub fn clusters(freqs_hz: &[f64], gap: f64) -> Vec<Range<usize>> {
    let mut out = Vec::new();
    let mut start = 0;
    for k in 1..=freqs_hz.len() {
        if k == freqs_hz.len() || (freqs_hz[k] / freqs_hz[k - 1] - 1.0).abs() > gap {
            out.push(start..k);
            start = k;
        }
    }
    out
}

/// The pairing of set `a` (rows) with set `b` (columns).
#[derive(Debug, Clone, PartialEq)]
pub struct Pairing {
    /// For each mode of `a`, its partner in `b` (`None`: none within the frequency window).
    pub partner: Vec<Option<usize>>,
    /// The clusters of `a` (close modes, see [`clusters`]).
    pub clusters: Vec<Range<usize>>,
}

/// A pair inside a cluster is told apart by its shape when its MAC is at least this and its
/// MAC with every other partner in the cluster at most [`UNAMBIGUOUS_MAC_OTHER`]: two modes of
/// different symmetry that cross (MAC near 1 on the diagonal, near 0 off it). Members that are
/// not (the mixed shapes of a degenerate pair) are paired in ascending frequency among
/// themselves.
pub const UNAMBIGUOUS_MAC: f64 = 0.9;
/// See [`UNAMBIGUOUS_MAC`].
pub const UNAMBIGUOUS_MAC_OTHER: f64 = 0.1;

/// Scale of the integer weights handed to Kuhn-Munkres (it needs an ordered type): MAC values
/// are kept to 1e-9, far below any difference that decides a pairing.
const WEIGHT_SCALE: f64 = 1e9;

/// Pair each mode of `a` with a distinct mode of `b` so that the sum of their MAC values is
/// largest, counting only pairs whose frequencies lie within `window` relative of each other
/// (|f_b / f_a - 1| <= window). Within each cluster of `a` (neighbours within `cluster_gap`),
/// the members whose shapes do not tell them apart (see [`UNAMBIGUOUS_MAC`]) take their
/// partners in ascending frequency: a degenerate pair's individual shapes are arbitrary
/// mixtures, its frequencies are not.
pub fn pair(
    mac: &DMatrix<f64>,
    freqs_a_hz: &[f64],
    freqs_b_hz: &[f64],
    window: f64,
    cluster_gap: f64,
) -> Pairing {
    let (rows, cols) = mac.shape();
    let admissible = |i: usize, j: usize| (freqs_b_hz[j] / freqs_a_hz[i] - 1.0).abs() <= window;
    let mut partner = vec![None; rows];
    if rows > 0 && cols > 0 {
        // Kuhn-Munkres wants rows <= columns; pad with columns nobody wants.
        let width = cols.max(rows);
        let weights = Matrix::from_fn(rows, width, |(i, j)| {
            if j < cols && admissible(i, j) {
                (mac[(i, j)] * WEIGHT_SCALE).round() as i64 + 1
            } else {
                0
            }
        });
        let (_, assignment) = kuhn_munkres(&weights);
        for (i, &j) in assignment.iter().enumerate() {
            if j < cols && admissible(i, j) {
                partner[i] = Some(j);
            }
        }
    }
    let groups = clusters(freqs_a_hz, cluster_gap);
    for g in &groups {
        if g.clone().any(|i| partner[i].is_none()) {
            continue;
        }
        let clear = |i: usize| {
            let p = partner[i].expect("checked above");
            mac[(i, p)] >= UNAMBIGUOUS_MAC
                && g.clone()
                    .filter(|&k| k != i)
                    .all(|k| mac[(i, partner[k].expect("checked above"))] <= UNAMBIGUOUS_MAC_OTHER)
        };
        let unclear: Vec<usize> = g.clone().filter(|&i| !clear(i)).collect();
        let mut found: Vec<usize> = unclear.iter().filter_map(|&i| partner[i]).collect();
        found.sort_by(|&x, &y| freqs_b_hz[x].total_cmp(&freqs_b_hz[y]));
        for (&i, j) in unclear.iter().zip(found) {
            partner[i] = Some(j);
        }
    }
    Pairing {
        partner,
        clusters: groups,
    }
}

/// Pair modes by frequency alone, keeping their order: each mode of `a` takes at most one mode
/// of `b` (only those with `available[j]`), within `window` relative (|f_b / f_a - 1| <=
/// window), with no two pairs crossing (a lower mode of `a` never takes a higher mode of `b`
/// than a higher mode of `a` does), as many pairs as the window allows and, among those, the
/// least sum of squared log ratios ln(f_b / f_a)^2. Where shapes cannot tell modes apart
/// their order is what frequency knows: a sum of |ln(f_b / f_a)| instead ties whenever the
/// modes of `a` lie on one side of their partners (every crossing assignment then sums to the
/// same) and lets an assignment cross; the squared cost is strictly convex, so a crossing
/// always costs more, and the order is kept by construction besides. Dynamic programming over
/// the two lists sorted by frequency, O(|a| |b|). Returns each mode of `a`'s partner.
pub fn pair_in_order(
    freqs_a_hz: &[f64],
    freqs_b_hz: &[f64],
    window: f64,
    available: &[bool],
) -> Vec<Option<usize>> {
    let mut a: Vec<usize> = (0..freqs_a_hz.len()).collect();
    a.sort_by(|&x, &y| freqs_a_hz[x].total_cmp(&freqs_a_hz[y]));
    let mut b: Vec<usize> = (0..freqs_b_hz.len())
        .filter(|&j| available.get(j).copied().unwrap_or(false))
        .collect();
    b.sort_by(|&x, &y| freqs_b_hz[x].total_cmp(&freqs_b_hz[y]));
    let (n, m) = (a.len(), b.len());
    // best[i][j]: (pairs, cost) over the first i of a and the first j of b; more pairs first,
    // then the smaller cost.
    let better = |x: (usize, f64), y: (usize, f64)| x.0 > y.0 || (x.0 == y.0 && x.1 < y.1);
    let mut best = vec![vec![(0usize, 0.0f64); m + 1]; n + 1];
    for i in 1..=n {
        for j in 1..=m {
            let mut cell = best[i - 1][j];
            if better(best[i][j - 1], cell) {
                cell = best[i][j - 1];
            }
            let (fa, fb) = (freqs_a_hz[a[i - 1]], freqs_b_hz[b[j - 1]]);
            if (fb / fa - 1.0).abs() <= window {
                let d = (fb / fa).ln();
                let take = (best[i - 1][j - 1].0 + 1, best[i - 1][j - 1].1 + d * d);
                if better(take, cell) {
                    cell = take;
                }
            }
            best[i][j] = cell;
        }
    }
    let mut partner = vec![None; freqs_a_hz.len()];
    let (mut i, mut j) = (n, m);
    while i > 0 && j > 0 {
        if best[i][j] == best[i - 1][j] {
            i -= 1;
        } else if best[i][j] == best[i][j - 1] {
            j -= 1;
        } else {
            partner[a[i - 1]] = Some(b[j - 1]);
            i -= 1;
            j -= 1;
        }
    }
    partner
}

/// COMAC per coordinate (row) of paired shapes: `a` and `b` hold the pairs as matching
/// columns. Each `b` column is first scaled onto its `a` partner by the modal scale factor
/// (a^T b / b^T b), so that sign and size agree; then COMAC_r = max(0, sum_j a_rj b_rj)^2 /
/// (sum_j a_rj^2 sum_j b_rj^2): 1 where the coordinate moves alike in every pair, low where
/// it disagrees (a misplaced sensor), 0 where it moves against its partner in every pair (a
/// reversed sensor). The sum is signed on purpose: the textbook form with |a_rj b_rj| cannot
/// see a reversed sensor at all, and after the scale factor has aligned each pair the signs
/// carry exactly that information.
pub fn comac(a: &DMatrix<f64>, b: &DMatrix<f64>) -> Vec<f64> {
    let mut scaled = b.clone();
    for j in 0..b.ncols() {
        let (x, y) = (a.column(j), b.column(j));
        let yy = y.dot(&y);
        let msf = if yy > 0.0 { x.dot(&y) / yy } else { 0.0 };
        scaled.set_column(j, &(y * msf));
    }
    (0..a.nrows())
        .map(|r| {
            let num: f64 = (0..a.ncols())
                .map(|j| a[(r, j)] * scaled[(r, j)])
                .sum::<f64>()
                .max(0.0);
            let aa: f64 = (0..a.ncols()).map(|j| a[(r, j)].powi(2)).sum();
            let bb: f64 = (0..a.ncols()).map(|j| scaled[(r, j)].powi(2)).sum();
            if aa > 0.0 && bb > 0.0 {
                num * num / (aa * bb)
            } else {
                0.0
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    /// Frequency pairing keeps the order where every measured mode lies on one side of its
    /// partner (the case a sum of |ln| ratios ties on and may cross: issue 22), takes as many
    /// pairs as the window allows, skips unavailable modes, and picks the nearer of two
    /// candidates.
    #[test]
    fn frequency_pairing_keeps_the_order_and_the_most_pairs() {
        let all = [true; 6];
        // Every measured mode 5 % below its partner: the in-order assignment, not a crossing.
        let fe = [63.0, 63.01, 85.0, 95.0, 150.0, 205.0];
        let meas: Vec<f64> = fe.iter().map(|f| f / 1.05).collect();
        assert_eq!(
            pair_in_order(&meas, &fe, 0.25, &all),
            (0..6).map(Some).collect::<Vec<_>>()
        );
        // Reversed input order: the pairs follow the frequencies, not the list order.
        let rev: Vec<f64> = meas.iter().rev().copied().collect();
        assert_eq!(
            pair_in_order(&rev, &fe, 0.25, &all),
            (0..6).rev().map(Some).collect::<Vec<_>>()
        );
        // A mode outside every window is left alone; the others still pair.
        assert_eq!(
            pair_in_order(&[10.0, 85.5], &fe, 0.1, &all),
            vec![None, Some(2)]
        );
        // An unavailable mode is never taken: the nearest available one is.
        let mut some = all;
        some[2] = false;
        assert_eq!(pair_in_order(&[85.5], &fe, 0.25, &some), vec![Some(3)]);
        // Of two candidates, the nearer in log ratio.
        assert_eq!(pair_in_order(&[90.5], &fe, 0.25, &all), vec![Some(3)]);
        // More measured modes than partners: the best in-order subset.
        assert_eq!(
            pair_in_order(&[62.0, 63.005, 64.0], &[63.0], 0.25, &[true]),
            vec![None, Some(0), None]
        );
    }

    use super::*;

    /// Two modes that swap order between the lists pair by shape, not by position.
    #[test]
    fn crossing_modes_pair_by_shape() {
        let a = DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 0.0, 1.0, 0.1, 0.1]);
        let b = DMatrix::from_row_slice(3, 2, &[0.0, 1.0, 1.0, 0.0, 0.1, 0.1]);
        let m = mac_matrix(None, &a, &b);
        let p = pair(&m, &[10.0, 10.05], &[10.01, 10.04], 0.05, 1e-4);
        assert_eq!(p.partner, vec![Some(1), Some(0)]);
        // Outside the window nothing pairs.
        let p = pair(&m, &[10.0, 10.05], &[20.0, 20.0], 0.05, 1e-4);
        assert_eq!(p.partner, vec![None, None]);
    }

    /// A plane spanned two ways has principal cosines of 1; orthogonal planes of 0.
    #[test]
    fn principal_angles_of_a_rotated_basis() {
        let e = |v: [f64; 4]| DVector::from_column_slice(&v);
        let a = [e([1.0, 0.0, 0.0, 0.0]), e([0.0, 1.0, 0.0, 0.0])];
        let (c, s) = (0.6f64, 0.8f64);
        let b = [e([c, s, 0.0, 0.0]), e([-s, c, 0.0, 0.0])];
        let cos = principal_cosines(None, &a, &b);
        // 1e-12: a few rounding steps of Gram-Schmidt and the SVD on unit vectors.
        assert!(cos.iter().all(|&x| (x - 1.0).abs() < 1e-12), "{cos:?}");
        let b = [e([0.0, 0.0, 1.0, 0.0]), e([0.0, 0.0, 0.0, 1.0])];
        assert!(principal_cosines(None, &a, &b).iter().all(|&x| x < 1e-12));
    }

    /// In a cluster, a mode told apart by its shape keeps its partner across a crossing, while
    /// a degenerate pair with mixed shapes pairs in frequency order.
    #[test]
    fn a_cluster_keeps_clear_pairs_and_orders_mixed_ones() {
        // a: modes 0 (A), 1 and 2 (a mixed degenerate pair). b: the pair first, then A.
        let r = 0.5f64.sqrt();
        let a = DMatrix::from_row_slice(3, 3, &[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
        let b = DMatrix::from_row_slice(3, 3, &[0.0, 0.0, 1.0, r, r, 0.0, -r, r, 0.0]);
        let m = mac_matrix(None, &a, &b);
        let p = pair(
            &m,
            &[100.0, 100.01, 100.02],
            &[100.03, 100.04, 100.05],
            0.05,
            0.01,
        );
        assert_eq!(p.clusters, vec![0..3]);
        assert_eq!(p.partner, vec![Some(2), Some(0), Some(1)]);
    }

    /// COMAC is 1 where every pair agrees and drops where one coordinate is reversed.
    #[test]
    fn comac_finds_a_reversed_coordinate() {
        let a = DMatrix::from_row_slice(3, 2, &[1.0, 0.5, 0.5, 1.0, 0.3, -0.7]);
        let mut b = a.clone() * -2.0;
        assert!(comac(&a, &b).iter().all(|&c| (c - 1.0).abs() < 1e-12));
        b[(2, 0)] = -b[(2, 0)];
        let c = comac(&a, &b);
        // Row 0 only feels the changed scale factor of mode 0 (0.9964); row 2 loses
        // (0.4^2 / 0.58^2 = 0.48).
        assert!(c[0] > 0.99 && c[2] < 0.8, "{c:?}");
        // A sensor wired backwards reverses its coordinate in every mode.
        b[(2, 1)] = -b[(2, 1)];
        assert_eq!(comac(&a, &b)[2], 0.0);
    }

    #[test]
    fn clusters_group_close_neighbours() {
        assert_eq!(
            clusters(&[63.2, 63.2001, 94.0, 201.0, 205.0, 205.00001], 1e-3),
            vec![0..2, 2..3, 3..4, 4..6]
        );
    }
}
