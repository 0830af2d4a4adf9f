//! Closed forms of the machine: analytical references the check compares the FE model with
//! (`[[references]]` of type `analytical`). Written from the spec by hand, sharing nothing with
//! either model.
//!
//! Both hold at the home pose (theta = 0), where the mechanism is three-fold symmetric, in the
//! limit of limbs much stiffer than the S joints, so that the platform is a rigid body on the
//! three S-joint springs with their other ends held:
//!
//! - **Axial**: the platform translating along z. At home A_i - B_i = (r_p - r_b)(cos b_i,
//!   sin b_i, 0) + (0, 0, z), so the limb axis z_i has the vertical component z / d and y_i =
//!   z_i x x_i has (r_p - r_b) / d (x_i is horizontal). The S joint's springs k_y and k_z (each
//!   the series combination of its three components) then resist a vertical displacement with
//!   k_y ((r_p - r_b) / d)^2 + k_z (z / d)^2 each, and
//!   f = (1 / 2 pi) sqrt(3 (k_y (r_p - r_b)^2 + k_z z^2) / (d^2 m_p)).
//!   By the symmetry, this motion couples with no other.
//! - **Twist**: the platform turning about its normal. Each A_i moves along the tangent of its
//!   circle, which at home is the revolute axis x_i itself, so only k_x acts, at lever r_p:
//!   f = (1 / 2 pi) sqrt(3 r_p^2 k_x / I_pw0).
//!
//! The limbs' own compliance acts in series with the joints: with k_s / k_limb = e the closed
//! form lies above the model by about e / 2 relative, which a scenario's tolerance must cover.

use covalid_model::A3Params;

use crate::scenario::{ClosedForm, PoseSpec};

/// The S joint's stiffness per limb-frame axis (x, y, z), N/m: 1/k = sum of 1/k_c.
fn s_joint_series(params: &A3Params) -> [f64; 3] {
    let s = &params.s_joint;
    std::array::from_fn(|a| {
        1.0 / (1.0 / s.short_axis_n_per_m[a]
            + 1.0 / s.long_axis_n_per_m[a]
            + 1.0 / s.cross_axis_n_per_m[a])
    })
}

/// The closed form's frequency, Hz, at `pose` (which must have theta = 0).
pub fn frequency_hz(form: ClosedForm, params: &A3Params, pose: &PoseSpec) -> f64 {
    let [kx, ky, kz] = s_joint_series(params);
    let g = &params.geometry;
    let tau = std::f64::consts::TAU;
    match form {
        ClosedForm::PlatformAxialOnSJoints => {
            let z = pose.z_mm * 1e-3;
            let radial = g.rp_m - g.rb_m;
            let d2 = radial * radial + z * z;
            (3.0 * (ky * radial * radial + kz * z * z) / (d2 * params.platform.mass_kg)).sqrt()
                / tau
        }
        ClosedForm::PlatformTwistOnSJoints => {
            (3.0 * g.rp_m * g.rp_m * kx / params.platform.inertia_kg_m2.z).sqrt() / tau
        }
    }
}

/// How the closed form is written, for the table's source column.
pub fn formula(form: ClosedForm) -> &'static str {
    match form {
        ClosedForm::PlatformAxialOnSJoints => {
            "f = sqrt(3 (k_y (r_p - r_b)^2 + k_z z^2) / (d^2 m_p)) / 2 pi (rigid platform along z on the S joints)"
        }
        ClosedForm::PlatformTwistOnSJoints => {
            "f = sqrt(3 r_p^2 k_x / I_pw0) / 2 pi (rigid platform about its normal on the S joints)"
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The prototype's numbers by hand: k_y = 1/(1/33.3 + 1/270 + 1/1818) N/um = 29.1683 N/um,
    /// k_z = 1/(1/436 + 1/588 + 1/2174) N/um = 224.505 N/um, r_p - r_b = -64 mm, z = 775 mm:
    /// k_eff = 3 (29.1683 * 64^2 + 224.505 * 775^2) / (64^2 + 775^2) = 669.546 N/um, and
    /// f = sqrt(669.546e6 / 157.4) / 2 pi = 328.253 Hz. Twist: k_x = 1/(1/31.4 + 1/1219 +
    /// 1/4000) = 30.3790 N/um, f = sqrt(3 * 0.25^2 * 30.3790e6 / 3.74) / 2 pi = 196.414 Hz.
    #[test]
    fn prototype_closed_forms_by_hand() {
        let p = A3Params::prototype();
        let home = PoseSpec {
            psi_deg: 0.0,
            theta_deg: 0.0,
            z_mm: 775.0,
        };
        let axial = frequency_hz(ClosedForm::PlatformAxialOnSJoints, &p, &home);
        let twist = frequency_hz(ClosedForm::PlatformTwistOnSJoints, &p, &home);
        // 1e-5: the hand values above carry six digits.
        assert!((axial / 328.253 - 1.0).abs() < 1e-5, "{axial}");
        assert!((twist / 196.414 - 1.0).abs() < 1e-5, "{twist}");
    }
}
