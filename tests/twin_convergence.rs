//! The twin's discretisation converges to the FE model as 1/N^2 in the number of rigid segments
//! per limb, and Richardson's extrapolation removes that bias: at the home pose and on the edge
//! of the work plane, for the lowest six modes of the prototype,
//! - the gap between the twin's eigenfrequencies and the FE model's is positive (the lumped
//!   twin is stiffer) and falls by a factor close to 4 from N = 10 to 20 and from 20 to 40
//!   (the refined twins halve every segment, so the ratio is clean: 3.7 to 4.3 allows for the
//!   h^4 term at N = 10);
//! - the observed order is 2 within 0.15;
//! - the extrapolated frequency lies within 0.005 % of the FE model's, several times closer
//!   than the N = 40 twin, and within a few error estimates.

use covalid::{scenario::PoseSpec, twin, validation};
use covalid_model::{A3Params, ModalParams, analyze};

#[test]
fn twin_eigenfrequencies_converge_to_the_fe_model_as_one_over_n_squared() {
    let params = A3Params::prototype();
    for (psi, theta) in [(0.0, 0.0), (60.0, 40.0)] {
        let pose = PoseSpec {
            psi_deg: psi,
            theta_deg: theta,
            z_mm: 775.0,
        };
        let fe = analyze(&params, &pose.to_pose(), &ModalParams { modes: 6 }).unwrap();
        let geometry =
            twin::geometry::solve(&params.geometry, &validation::twin_pose(&pose)).unwrap();
        let c = twin::convergence::Convergence::solve(&params, &geometry, 10, 12).unwrap();
        for j in 0..6 {
            let t = c.tracks[j].unwrap();
            let f = fe.modes.frequencies_hz[j];
            let gap = t.level_hz.map(|x| x / f - 1.0);
            assert!(gap.iter().all(|&g| g > 0.0), "mode {}: gaps {gap:?}", j + 1);
            for k in 0..2 {
                let ratio = gap[k] / gap[k + 1];
                assert!(
                    (3.7..4.3).contains(&ratio),
                    "mode {}: ratio {ratio} at step {k}",
                    j + 1
                );
            }
            let order = t.observed_order.unwrap();
            assert!((order - 2.0).abs() < 0.15, "mode {}: order {order}", j + 1);
            let extrapolated = t.extrapolated_hz / f - 1.0;
            assert!(
                extrapolated.abs() < 5e-5 && extrapolated.abs() < gap[2] / 4.0,
                "mode {}: extrapolated {extrapolated}, N = 40 {}",
                j + 1,
                gap[2]
            );
        }
    }
}
