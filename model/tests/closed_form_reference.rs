//! The A3's frequencies as the model gave them before machines as data, when it computed the
//! inverse position in closed form (Eq. 3, a3-model-spec.md §1) instead of closing generic
//! chains by Gauss-Newton: `tests/reference_values/a3_closed_form_model.txt` holds the lowest
//! 6 frequencies of the prototype, for both R-joint options, at 148 poses each (z = 650, 700,
//! 775, 900 mm; theta = 0 at psi = 0, and theta = 10, 25, 40 deg at psi = 7 + 30 k deg),
//! written by that model (commit 2ec42e9). The generic model must give the same numbers: the machine description of
//! the A3 is the same model (docs/machine-spec.md §10), so only the inverse position's
//! rounding may differ.
//!
//! Tolerance 1e-11 relative. The two inverse positions agree to ~1e-16 m (tests/kinematics.rs
//! measures the generic one against the closed form: 8e-17 m, 9e-16 in R), the meshes are the
//! same (n_AB = round(n d_i / L) with d_i equal to rounding, never near a half-integer at these
//! poses), so K and M differ by rounding only, and the lowest eigenvalues of the K-reduced
//! solve follow them to about 1e-12 (measured: largest difference 2.2e-12, printed). 1e-11
//! leaves a factor 5 and is five orders below any change of the model itself (a different
//! parasitic offset, a wrong frame, a changed mass or spring moves these frequencies by 1e-6
//! or more).

use covalid_model::{ModalParams, analyze, params::pose_deg_mm};

const REFERENCE: &str = include_str!("reference_values/a3_closed_form_model.txt");

#[test]
fn the_generic_model_gives_the_closed_form_models_frequencies() {
    let mut worst = (0.0f64, String::new());
    let mut rows = 0;
    for line in REFERENCE.lines().filter(|l| !l.starts_with('#')) {
        let v: Vec<f64> = line
            .split_whitespace()
            .map(|x| x.parse().unwrap())
            .collect();
        assert_eq!(v.len(), 10, "{line}");
        let free = v[0] == 1.0;
        let pose = pose_deg_mm(v[1], v[2], v[3]);
        let f = analyze(&crate::common::a3(free), &pose, &ModalParams { modes: 6 })
            .unwrap()
            .modes
            .frequencies_hz;
        for j in 0..6 {
            let d = ((f[j] - v[4 + j]) / v[4 + j]).abs();
            if d > worst.0 {
                worst = (d, format!("free={free} pose {:?} mode {}", &v[1..4], j + 1));
            }
            assert!(
                d <= 1e-11,
                "free={free} pose {:?} mode {}: {} Hz vs {} Hz (relative {d:.1e})",
                &v[1..4],
                j + 1,
                f[j],
                v[4 + j]
            );
        }
        rows += 1;
    }
    assert_eq!(rows, 296);
    println!(
        "{rows} poses: largest difference from the closed-form model {:.1e} ({})",
        worst.0, worst.1
    );
}
