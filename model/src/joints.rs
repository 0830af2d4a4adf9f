//! Joints as lumped springs (paper §3.1 to §3.3, Eqs. 8 to 12; docs/machine-spec.md §7).
//!
//! A joint is six springs on the relative motion of its two sides at its centre: three along
//! the limb frame's axes (translations), three about the joint's rotation frame's axes. Each
//! axis' stiffness is the series combination of the joint's components on it.

use covalid_machine::{BodyDamping, Dampers, SpringComponent, SpringSet};
use nalgebra::{Matrix3, Matrix6, SMatrix, Vector3};

/// The series stiffness of `set` per axis, 1/k = sum of 1/k_c over its components; 0 (free)
/// where a component frees the axis or there is no component, N/m or N·m/rad.
pub fn series(set: &SpringSet) -> Vector3<f64> {
    Vector3::from_fn(|a, _| {
        if set.components.is_empty() {
            return 0.0;
        }
        let mut compliance = 0.0;
        for c in &set.components {
            match c.stiffness[a] {
                Some(k) => compliance += 1.0 / k,
                None => return 0.0,
            }
        }
        1.0 / compliance
    })
}

/// A component's dampers per axis, N·s/m or N·m·s/rad: as given, or from a damping ratio zeta
/// at f on each held axis, c = 2 zeta k_c / (2 pi f), the damper whose loss factor
/// omega c / k_c is 2 zeta at f (docs/machine-spec.md §7); 0 on a free axis.
pub fn component_dampers(component: &SpringComponent) -> [f64; 3] {
    match component.damping {
        Dampers::PerAxis(c) => c,
        Dampers::Ratio { ratio, at_hz } => std::array::from_fn(|a| {
            component.stiffness[a].map_or(0.0, |k| {
                2.0 * ratio * k / (2.0 * std::f64::consts::PI * at_hz)
            })
        }),
    }
}

/// A body's beta (its beam's C = beta K), s: as given, or beta = 2 zeta / (2 pi f) from a
/// ratio zeta at f, the ratio a stiffness-proportional mode at f has (docs/machine-spec.md §7).
pub fn body_beta(damping: &BodyDamping) -> f64 {
    match *damping {
        BodyDamping::StiffnessProportional { beta_s } => beta_s,
        BodyDamping::Ratio { ratio, at_hz } => 2.0 * ratio / (2.0 * std::f64::consts::PI * at_hz),
    }
}

/// The dampers of `set` per axis, combined as its components are in series: each component
/// a spring k_c with a damper c_c beside it, the chain one spring k (its [`series`]) and one
/// damper `c = k^2 sum c_c / k_c^2` (docs/machine-spec.md §7). The rule: under a force F the
/// component deflects F / k_c and dissipates c_c (omega F / k_c)^2 / 2 a cycle's mean; the one
/// damper must dissipate the sum under the chain's deflection F / k. Exact to first order in
/// the loss factors omega c_c / k_c (a chain of Kelvin-Voigt elements is not one; its
/// impedance is, to that order). 0 where the axis is free. N·s/m or N·m·s/rad.
pub fn series_damping(set: &SpringSet) -> Vector3<f64> {
    let k = series(set);
    Vector3::from_fn(|a, _| {
        if k[a] == 0.0 {
            return 0.0;
        }
        let sum: f64 = set
            .components
            .iter()
            .map(|c| c.stiffness[a].map_or(0.0, |kc| component_dampers(c)[a] / (kc * kc)))
            .sum();
        k[a] * k[a] * sum
    })
}

/// d k_series / d k_c for component `component` on `axis` of `set`: (k_series / k_c)^2; 0
/// where the axis is free.
pub fn series_derivative(set: &SpringSet, component: usize, axis: usize) -> f64 {
    let k = series(set)[axis];
    match set.components[component].stiffness[axis] {
        Some(kc) if k > 0.0 => (k / kc).powi(2),
        _ => 0.0,
    }
}

/// A spring set acting along the columns of `frame`: `F diag(k) F^T`, the 3x3 stiffness in the
/// base frame of three springs with stiffness `k` along the frame's axes.
pub fn spring_in_frame(frame: &Matrix3<f64>, k: &Vector3<f64>) -> Matrix3<f64> {
    frame * Matrix3::from_diagonal(k) * frame.transpose()
}

/// The joint's 6x6 stiffness on the relative motion (translation, small rotation) of its two
/// sides at its centre, base frame: `k_t` along the columns of `translational`, `k_r` about
/// those of `rotational`.
pub fn relative_stiffness(
    translational: &Matrix3<f64>,
    k_t: &Vector3<f64>,
    rotational: &Matrix3<f64>,
    k_r: &Vector3<f64>,
) -> Matrix6<f64> {
    let mut k = Matrix6::zeros();
    k.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&spring_in_frame(translational, k_t));
    k.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&spring_in_frame(rotational, k_r));
    k
}

/// The map D from the platform's 6 DOFs (displacement of A, small rotation xi, base frame) to
/// the motion of a platform point at lever `r` from A: translation `eps + xi x r` and rotation
/// `xi`, i.e. `D = [I, -[r]x; 0, I]` (Eq. 8, with the lever measured from A). Shape (6, 6).
pub fn platform_point_map(r: &Vector3<f64>) -> Matrix6<f64> {
    let mut d = Matrix6::identity();
    d.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(-r.cross_matrix()));
    d
}

/// A joint between a limb node (at the joint's centre) and the platform point at lever `r`:
/// the 12x12 stiffness over (node's 6 DOFs, platform's 6), relative motion `u_node - D U_P`
/// (Eqs. 9 to 11 for the S joint, whose rotations are free).
pub fn node_to_platform(k: &Matrix6<f64>, r: &Vector3<f64>) -> SMatrix<f64, 12, 12> {
    let mut b = SMatrix::<f64, 6, 12>::zeros();
    b.fixed_view_mut::<6, 6>(0, 0)
        .copy_from(&Matrix6::identity());
    b.fixed_view_mut::<6, 6>(0, 6)
        .copy_from(&(-platform_point_map(r)));
    b.transpose() * k * b
}

/// A joint between two nodes at the same point (the carriage joint of a rail limb): the 12x12
/// stiffness over (first node's 6 DOFs, second's 6), relative motion `u_2 - u_1`.
pub fn node_to_node(k: &Matrix6<f64>) -> SMatrix<f64, 12, 12> {
    let mut out = SMatrix::<f64, 12, 12>::zeros();
    out.fixed_view_mut::<6, 6>(0, 0).copy_from(k);
    out.fixed_view_mut::<6, 6>(6, 6).copy_from(k);
    out.fixed_view_mut::<6, 6>(0, 6).copy_from(&(-k));
    out.fixed_view_mut::<6, 6>(6, 0).copy_from(&(-k));
    out
}
