//! The rigid moving platform (paper §3.2, Eq. 7; spec §5).

use nalgebra::{Matrix3, SMatrix};

use crate::params::PlatformParams;

/// The platform's 6x6 mass matrix over (displacement of A, small rotation), base frame:
/// `diag(m_p I, R I_P0 R^T)`, with its centre of mass at A and products of inertia neglected.
pub fn platform_mass(params: &PlatformParams, rotation: &Matrix3<f64>) -> SMatrix<f64, 6, 6> {
    let mut m = SMatrix::<f64, 6, 6>::zeros();
    m.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(params.mass_kg * Matrix3::identity()));
    let inertia = rotation * Matrix3::from_diagonal(&params.inertia_kg_m2) * rotation.transpose();
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(&inertia);
    m
}
