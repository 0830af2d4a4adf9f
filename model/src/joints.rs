//! Joints as lumped springs (paper §3.1 to §3.3, Eqs. 8 to 12; spec §4).

use nalgebra::{Matrix3, SMatrix, Vector3};

/// A spring set acting along the columns of `frame` (a limb frame): `R diag(k) R^T`, the 3x3
/// stiffness in the base frame of three springs with stiffness `k` along the frame's axes.
pub fn spring_in_frame(frame: &Matrix3<f64>, k: &Vector3<f64>) -> Matrix3<f64> {
    frame * Matrix3::from_diagonal(k) * frame.transpose()
}

/// The map D from the platform's 6 DOFs (displacement of A, small rotation xi, base frame) to
/// the displacement of a platform point at lever `r` from A: `eps + xi x r`, i.e.
/// `D = [I, -[r]x]` (Eq. 8, with the lever measured from A). Shape (3, 6).
pub fn platform_point_map(r: &Vector3<f64>) -> SMatrix<f64, 3, 6> {
    let mut d = SMatrix::<f64, 3, 6>::zeros();
    d.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&Matrix3::identity());
    d.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(-r.cross_matrix()));
    d
}

/// The S joint's 9x9 stiffness over (limb node A_i translations, platform 6 DOFs): springs
/// `k_axes` along the limb frame between limb node A_i and platform point A_i (Eqs. 9 to 11).
/// Relative displacement `delta = u_A - D U_P`; energy `delta^T R k R^T delta / 2`.
pub fn s_joint_stiffness(
    frame: &Matrix3<f64>,
    k_axes: &Vector3<f64>,
    r: &Vector3<f64>,
) -> SMatrix<f64, 9, 9> {
    let mut b = SMatrix::<f64, 3, 9>::zeros();
    b.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&Matrix3::identity());
    b.fixed_view_mut::<3, 6>(0, 3)
        .copy_from(&(-platform_point_map(r)));
    b.transpose() * spring_in_frame(frame, k_axes) * b
}

/// The R joint's 6x6 stiffness on limb node B_i (translations, rotations): `k_r1` along and
/// `k_r2` about the limb-frame axes, to the ground (Eq. 12).
pub fn r_joint_stiffness(
    frame: &Matrix3<f64>,
    translational: &Vector3<f64>,
    rotational: &Vector3<f64>,
) -> SMatrix<f64, 6, 6> {
    let mut k = SMatrix::<f64, 6, 6>::zeros();
    k.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&spring_in_frame(frame, translational));
    k.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&spring_in_frame(frame, rotational));
    k
}
