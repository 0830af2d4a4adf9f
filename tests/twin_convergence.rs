//! The twin's discretisation converges to the FE model: the gap between the twin's own
//! eigenfrequencies and the FE frequencies falls as 1/N^2 in the number of rigid segments per
//! limb (halving the segment length divides it by about 4), at the home pose and on the edge of
//! the work plane. Measured gaps at N = 10: 0.06 to 0.13 %; at N = 20: 0.015 to 0.032 %.

use covalid::twin::{linear::linearize, lumped};
use covalid_model::{A3Params, ModalParams, Pose, analyze};

#[test]
fn twin_eigenfrequencies_converge_to_the_fe_model_as_one_over_n_squared() {
    for (psi, theta) in [(0.0, 0.0), (60.0, 40.0)] {
        let params = A3Params::prototype();
        let pose = Pose::from_deg_mm(psi, theta, 775.0);
        let fe = analyze(&params, &pose, &ModalParams { modes: 6 }).unwrap();
        let gap = |n: usize| -> Vec<f64> {
            let twin = lumped::build(&params, &pose, n).unwrap();
            let modes = linearize(&twin).modes(6).unwrap();
            (0..6)
                .map(|j| modes.frequencies_hz[j] / fe.modes.frequencies_hz[j] - 1.0)
                .collect()
        };
        let (g10, g20) = (gap(10), gap(20));
        for j in 0..6 {
            // The lumped twin is stiffer than the converged beam: gaps are positive.
            assert!(
                g10[j] > 0.0 && g20[j] > 0.0,
                "mode {}: {} {}",
                j + 1,
                g10[j],
                g20[j]
            );
            // 1/N^2: a ratio of 4; 3 to 5.5 allows for the pose-dependent mesh split, which
            // puts the R joint at a slightly different relative position at each N.
            let ratio = g10[j] / g20[j];
            assert!((3.0..5.5).contains(&ratio), "mode {}: ratio {ratio}", j + 1);
            // The scenario tolerance must hold with margin at the default N = 10.
            assert!(g10[j] < 0.0015, "mode {}: gap {} at N = 10", j + 1, g10[j]);
        }
    }
}
