//! The twin's own section constants, material law and joint rules, derived from the scenario's
//! plain data with other formulations than the FE model's:
//!
//! - area and second moments from parry3d's mass properties of the hollow box (a solid outer
//!   cuboid minus the inner one), not from the closed forms;
//! - the torsion constant by the Bredt-Batho formula of a thin-walled closed section,
//!   J = 4 A_m^2 / (sum of s / t over the walls), with A_m the area inside the walls' median
//!   line (algebraically the spec's formula, written from its derivation);
//! - G = E / (2 (1 + nu)), and the S joint's series rule 1/k = sum of 1/k_c over its three
//!   components (spec §2, §4).

use covalid_model::{Material, SJointParams, SectionDims};
use nalgebra::Vector3;
use rapier3d_f64::parry::mass_properties::MassProperties;
use rapier3d_f64::prelude::Vector;

/// Section constants of the limb body as the twin uses them, SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwinSection {
    /// Area, m^2.
    pub area_m2: f64,
    /// Second moment about x_i (bending that deflects along y_i), m^4.
    pub i_x_m4: f64,
    /// Second moment about y_i (bending that deflects along x_i), m^4.
    pub i_y_m4: f64,
    /// Polar second moment about the limb axis, m^4 (its torsional rotary inertia per density).
    pub polar_m4: f64,
    /// Saint-Venant torsion constant, m^4.
    pub torsion_m4: f64,
}

/// The hollow box's constants: a slab of the section, `slab` thick along the limb axis, as
/// parry's mass properties at unit density, outer cuboid minus inner cuboid. Its inertia about
/// a transverse axis holds the section's second moment times the slab thickness plus the
/// slab's own length term A slab^3 / 12, which is removed; about the limb axis it is the
/// polar moment times the thickness.
pub fn section(dims: &SectionDims) -> TwinSection {
    let slab = dims.w1_m.max(dims.h1_m);
    let cuboid = |w: f64, h: f64| {
        MassProperties::from_cuboid(1.0, Vector::new(0.5 * w, 0.5 * h, 0.5 * slab))
    };
    let hollow = cuboid(dims.w1_m, dims.h1_m) - cuboid(dims.w2_m, dims.h2_m);
    let area = hollow.mass() / slab;
    // The inertia tensor in the box's own axes (parry re-diagonalises after the difference,
    // so its principal frame may be permuted; the tensor is not).
    let inertia = hollow.reconstruct_inertia_matrix();
    let length_term = area * slab.powi(3) / 12.0;
    let t_side = 0.5 * (dims.w1_m - dims.w2_m); // side walls (height h1) thickness
    let t_flange = 0.5 * (dims.h1_m - dims.h2_m); // flanges (width w1) thickness
    let median_area = (dims.w1_m - t_side) * (dims.h1_m - t_flange);
    // The median line: two flanges of length w1 - t_side and thickness t_flange, two side
    // walls of length h1 - t_flange and thickness t_side.
    let contour = 2.0 * (dims.w1_m - t_side) / t_flange + 2.0 * (dims.h1_m - t_flange) / t_side;
    TwinSection {
        area_m2: area,
        i_x_m4: (inertia.x_axis.x - length_term) / slab,
        i_y_m4: (inertia.y_axis.y - length_term) / slab,
        polar_m4: inertia.z_axis.z / slab,
        torsion_m4: 4.0 * median_area * median_area / contour,
    }
}

/// The spec's default Timoshenko shear coefficients of the box, written again for the twin:
/// the share of the section's area in the walls that carry the shear. Shear along x_i runs in
/// the two flanges (width w1, together w1 (h1 - h2) of area), shear along y_i in the two side
/// walls (height h1, together h1 (w1 - w2)); neither share above 1.
pub fn default_shear_coefficients(dims: &SectionDims, area_m2: f64) -> (f64, f64) {
    let flanges = dims.w1_m * (dims.h1_m - dims.h2_m);
    let side_walls = dims.h1_m * (dims.w1_m - dims.w2_m);
    (
        (flanges / area_m2).min(1.0),
        (side_walls / area_m2).min(1.0),
    )
}

/// Shear modulus of an isotropic material, G = E / (2 (1 + nu)), Pa.
pub fn shear_modulus_pa(material: &Material) -> f64 {
    material.youngs_modulus_pa / (2.0 * (1.0 + material.poisson_ratio))
}

/// The S joint's stiffness per limb-frame axis: its short-, long- and cross-axis components
/// act in series, so their compliances add (spec §4), N/m.
pub fn s_joint_series_n_per_m(s: &SJointParams) -> Vector3<f64> {
    let compliance = s.short_axis_n_per_m.map(|k| 1.0 / k)
        + s.long_axis_n_per_m.map(|k| 1.0 / k)
        + s.cross_axis_n_per_m.map(|k| 1.0 / k);
    compliance.map(|c| 1.0 / c)
}
