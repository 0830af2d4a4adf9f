//! The twin's frequencies at convergence: its linearised modes at N, 2N and 4N segments per
//! limb (every segment halved at each step, see [`super::lumped`]), each mode followed across
//! the three by its shape, and Richardson's extrapolation to N -> infinity under the twin's
//! measured 1/N^2 law.
//!
//! With h = 1/N and f(h) = f_inf + c h^2 + d h^4 + ..., the extrapolations from the coarse and
//! the fine pair are R_1 = (4 f(h/2) - f(h)) / 3 and R_2 = (4 f(h/4) - f(h/2)) / 3. R_2 is the
//! estimate; its error is d h^4 / 64 = (R_2 - R_1) / 15 while the h^4 term dominates. The
//! reported error estimate is |R_2 - R_1| itself, fifteen times that, a margin for a mode whose
//! observed order strays from 2. The observed order is
//! log2((f(h) - f(h/2)) / (f(h/2) - f(h/4))).

use covalid_model::A3Params;
use nalgebra::DMatrix;

use super::{
    TwinError,
    geometry::TwinGeometry,
    linear::{TwinModes, linearize},
    lumped::{self, LumpedTwin, Point},
};
use crate::correlation;

/// The refinements solved: N, 2N and 4N segments per limb.
pub const REFINEMENTS: [usize; 3] = [1, 2, 4];

/// Relative half-width of the window in which a mode at one refinement may pair with one at
/// the next: refining moves the lowest modes by under 0.3 % (the lumping error at N = 10 is
/// 0.06 to 0.23 %), so 2 % never misses a partner and never reaches a distinct mode's.
pub const TRACKING_WINDOW: f64 = 0.02;

/// Neighbours closer than this (relative) are followed as a group, in frequency order: their
/// individual shapes mix under the smallest change. 1e-3 is above the split of the prototype's
/// near-degenerate lateral pair (5e-5) and below the spacing of its distinct modes (over 1 %).
pub const TRACKING_CLUSTER_GAP: f64 = 1e-3;

/// The lowest modes solved when a caller does not say.
pub const MODES_DEFAULT: usize = 12;

/// One twin mode (of the N-segment twin) followed to convergence.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Track {
    /// Index of the mode in each refinement's list (the first is its own index at N).
    pub indices: [usize; 3],
    /// Its frequency at N, 2N and 4N segments, Hz.
    pub level_hz: [f64; 3],
    /// The MAC between its shapes at N and 2N, and at 2N and 4N (platform and limb points).
    pub tracking_mac: [f64; 2],
    /// Richardson's extrapolation from the two finest, R_2, Hz.
    pub extrapolated_hz: f64,
    /// The extrapolation from the two coarsest, R_1, Hz.
    pub coarse_extrapolated_hz: f64,
    /// |R_2 - R_1|, Hz (see the module's header).
    pub error_estimate_hz: f64,
    /// log2((f_N - f_2N) / (f_2N - f_4N)); `None` when the differences do not shrink in step
    /// (a sign change: converged to rounding, or not in the asymptotic range).
    pub observed_order: Option<f64>,
}

/// The twin's modes at the three refinements and each N-mode followed through them.
#[derive(Debug, Clone)]
pub struct Convergence {
    /// Segments per limb at each refinement.
    pub segments: [usize; 3],
    /// The modes at each refinement (the first is the rapier twin's, N segments).
    pub levels: [TwinModes; 3],
    /// One track per mode at N (`None` where a mode could not be followed to 4N).
    pub tracks: Vec<Option<Track>>,
}

/// Points the tracking compares: the three S-joint centres on the platform, and on each limb
/// A_i, B_i, C_i and eight points between A_i and C_i at equal arc length.
fn tracking_points(twin: &LumpedTwin, length_m: f64) -> Vec<Point> {
    let g = &twin.geometry;
    let mut points: Vec<Point> = g.limbs.iter().map(|l| Point::Platform(l.a - g.p)).collect();
    for (limb, l) in g.limbs.iter().enumerate() {
        points.extend((0..=8).map(|k| Point::Limb(limb, length_m * k as f64 / 8.0)));
        points.push(Point::Limb(limb, l.d_m));
    }
    points
}

/// Extrapolate one mode's three frequencies (N, 2N, 4N): (R_2, R_1, observed order).
pub fn richardson(f: [f64; 3]) -> (f64, f64, Option<f64>) {
    let r1 = (4.0 * f[1] - f[0]) / 3.0;
    let r2 = (4.0 * f[2] - f[1]) / 3.0;
    let (d1, d2) = (f[0] - f[1], f[1] - f[2]);
    let order = (d1 * d2 > 0.0 && d2 != 0.0).then(|| (d1 / d2).log2());
    (r2, r1, order)
}

impl Convergence {
    /// Solve the lowest `count` modes at N, 2N and 4N segments (`base` = N) and follow each
    /// N-mode through them.
    pub fn solve(
        params: &A3Params,
        geometry: &TwinGeometry,
        base: usize,
        count: usize,
    ) -> Result<Self, TwinError> {
        let twins: Vec<LumpedTwin> = REFINEMENTS
            .iter()
            .map(|&r| lumped::build(params, geometry, base, r))
            .collect();
        // The finer twins get a few more modes so that a mode the coarse twin lists last can
        // still find its partner.
        let levels: Vec<TwinModes> = twins
            .iter()
            .enumerate()
            .map(|(k, t)| linearize(t).modes(count + 2 * k))
            .collect::<Result<_, _>>()?;
        let points = tracking_points(&twins[0], params.geometry.limb_length_m);
        let at: Vec<DMatrix<f64>> = twins
            .iter()
            .zip(&levels)
            .map(|(t, m)| t.translations_at(&m.shapes, &points))
            .collect();
        // Follow N -> 2N -> 4N.
        let step = |from: usize| {
            let mac = correlation::mac_matrix(None, &at[from], &at[from + 1]);
            let p = correlation::pair(
                &mac,
                &levels[from].frequencies_hz,
                &levels[from + 1].frequencies_hz,
                TRACKING_WINDOW,
                TRACKING_CLUSTER_GAP,
            );
            (p, mac)
        };
        let (p01, mac01) = step(0);
        let (p12, mac12) = step(1);
        let tracks = (0..levels[0].len())
            .map(|j| {
                let k = p01.partner[j]?;
                let l = *p12.partner.get(k)?.as_ref()?;
                let f = [
                    levels[0].frequencies_hz[j],
                    levels[1].frequencies_hz[k],
                    levels[2].frequencies_hz[l],
                ];
                let (r2, r1, order) = richardson(f);
                Some(Track {
                    indices: [j, k, l],
                    level_hz: f,
                    tracking_mac: [mac01[(j, k)], mac12[(k, l)]],
                    extrapolated_hz: r2,
                    coarse_extrapolated_hz: r1,
                    error_estimate_hz: (r2 - r1).abs(),
                    observed_order: order,
                })
            })
            .collect();
        Ok(Self {
            segments: REFINEMENTS.map(|r| r * base),
            levels: levels.try_into().expect("three refinements"),
            tracks,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// f = 10 + 3 h^2 + 5 h^4 at h, h/2, h/4: R_2 errs by -5 h^4 / 64, R_2 - R_1 is -15 times
    /// that, and the observed order lies a little above 2 (the h^4 term, 1.7 % of the h^2 term
    /// at h = 0.1, raises it by about 0.02).
    #[test]
    fn richardson_removes_the_h_squared_term() {
        let f = |h: f64| 10.0 + 3.0 * h * h + 5.0 * h.powi(4);
        let h = 0.1;
        let (r2, r1, order) = richardson([f(h), f(h / 2.0), f(h / 4.0)]);
        let err = r2 - 10.0;
        // 1e-15: rounding of numbers near 10.
        assert!((err + 5.0 * h.powi(4) / 64.0).abs() < 1e-15, "{err}");
        // 1e-6: err is 8e-6, known to 1e-15 absolute.
        assert!(((r2 - r1) / err + 15.0).abs() < 1e-6, "{}", (r2 - r1) / err);
        let p = order.unwrap();
        assert!(p > 2.0 && p < 2.05, "{p}");
    }
}
