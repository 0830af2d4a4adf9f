//! The twin's own section constants, material law and spring rules, derived from the
//! description's plain data with other formulations than the FE model's:
//!
//! - the hollow box's area and second moments from parry3d's mass properties (a solid outer
//!   cuboid minus the inner one), not from the closed forms; its torsion constant by the
//!   Bredt-Batho formula of a thin-walled closed section, J = 4 A_m^2 / (sum of s / t over the
//!   walls), with A_m the area inside the walls' median line (algebraically the spec's formula,
//!   written from its derivation);
//! - the tube's from parry's cylinder mass properties (outer minus inner), and its torsion
//!   constant equal to its polar moment: a circular tube's sections stay plane under torsion
//!   (no warping), so Saint-Venant's J is the polar moment exactly; Bredt's thin-wall formula
//!   does not apply to a thick tube or a solid bar;
//! - a given section as given, its polar moment I_x + I_y when absent (spec §5);
//! - the default Timoshenko shear coefficients (spec §5): the box's wall-area shares, the
//!   tube's 0.5, a given section's as stated (required);
//! - G = E / (2 (1 + nu)), and the series rule of a spring set: per axis 1/k = sum of 1/k_c
//!   over its components, an absent component freeing the axis (spec §7).

use covalid_machine::{BodyDamping, Dampers, Material, Section, SpringComponent, SpringSet};
use rapier3d_f64::parry::mass_properties::MassProperties;
use rapier3d_f64::prelude::Vector;

/// Section constants of a limb body as the twin uses them, SI units.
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
/// parry's mass properties at unit density of the outer cuboid and of the inner one, the one's
/// principal inertia less the other's (both cuboids are axis-aligned, so their inertia
/// tensors are diagonal in the box's own axes and subtract entry by entry). Its inertia about a
/// transverse axis holds the section's second moment times the slab thickness plus the slab's
/// own length term A slab^3 / 12, which is removed; about the limb axis it is the polar moment
/// times the thickness.
///
/// Regression (found by the agreement gate, issue 14, on the Exechon scenario's legs, whose
/// boxes are taller than wide): parry's difference of two mass properties (`outer - inner`)
/// re-diagonalises the difference, and where two principal moments coincide (a slab as thick
/// as the box is tall) its eigenvectors come out so that the reconstructed tensor swaps I_x and
/// I_y; the frequencies of that machine's limb modes then sat 1 to 3 % off the FE model's.
fn hollow_box(w1: f64, w2: f64, h1: f64, h2: f64) -> TwinSection {
    let slab = w1.max(h1);
    let cuboid = |w: f64, h: f64| {
        MassProperties::from_cuboid(1.0, Vector::new(0.5 * w, 0.5 * h, 0.5 * slab))
    };
    let (outer, inner) = (cuboid(w1, h1), cuboid(w2, h2));
    let area = (outer.mass() - inner.mass()) / slab;
    let inertia = outer.principal_inertia() - inner.principal_inertia();
    let length_term = area * slab.powi(3) / 12.0;
    let t_side = 0.5 * (w1 - w2); // side walls (height h1) thickness
    let t_flange = 0.5 * (h1 - h2); // flanges (width w1) thickness
    let median_area = (w1 - t_side) * (h1 - t_flange);
    // The median line: two flanges of length w1 - t_side and thickness t_flange, two side
    // walls of length h1 - t_flange and thickness t_side.
    let contour = 2.0 * (w1 - t_side) / t_flange + 2.0 * (h1 - t_flange) / t_side;
    TwinSection {
        area_m2: area,
        i_x_m4: (inertia.x - length_term) / slab,
        i_y_m4: (inertia.y - length_term) / slab,
        polar_m4: inertia.z / slab,
        torsion_m4: 4.0 * median_area * median_area / contour,
    }
}

/// The tube's constants: a slab of the tube, `slab` long, as parry's mass properties of the
/// outer cylinder minus the inner one at unit density. Parry's cylinder runs along its y axis:
/// the inertia about y is the polar moment times the slab, about x the transverse second moment
/// times the slab plus the slab's length term A slab^3 / 12, removed. A solid bar (inner
/// diameter 0) subtracts nothing.
fn tube(outer_diameter: f64, inner_diameter: f64) -> TwinSection {
    let slab = outer_diameter;
    let cylinder = |d: f64| MassProperties::from_cylinder(1.0, 0.5 * slab, 0.5 * d);
    let solid = cylinder(outer_diameter);
    // Both cylinders axis-aligned: their principal inertias subtract entry by entry (parry's
    // difference would re-diagonalise, see `hollow_box`).
    let (mass, inertia) = if inner_diameter > 0.0 {
        let hole = cylinder(inner_diameter);
        (
            solid.mass() - hole.mass(),
            solid.principal_inertia() - hole.principal_inertia(),
        )
    } else {
        (solid.mass(), solid.principal_inertia())
    };
    let area = mass / slab;
    let length_term = area * slab.powi(3) / 12.0;
    let bending = (inertia.x - length_term) / slab;
    let polar = inertia.y / slab;
    TwinSection {
        area_m2: area,
        i_x_m4: bending,
        i_y_m4: bending,
        polar_m4: polar,
        torsion_m4: polar,
    }
}

/// The section's constants (spec §5): width along x_i, height along y_i.
pub fn section(section: &Section) -> TwinSection {
    match *section {
        Section::HollowBox {
            w1_m,
            w2_m,
            h1_m,
            h2_m,
            ..
        } => hollow_box(w1_m, w2_m, h1_m, h2_m),
        Section::Tube {
            outer_diameter_m,
            inner_diameter_m,
            ..
        } => tube(outer_diameter_m, inner_diameter_m),
        Section::Given {
            area_m2,
            ix_m4,
            iy_m4,
            torsion_m4,
            polar_m4,
            ..
        } => TwinSection {
            area_m2,
            i_x_m4: ix_m4,
            i_y_m4: iy_m4,
            polar_m4: polar_m4.unwrap_or(ix_m4 + iy_m4),
            torsion_m4,
        },
    }
}

/// The Timoshenko shear coefficients (along x_i, along y_i) of `section`: the stated ones, else
/// the spec's defaults written again for the twin (§5). The box: the share of the section's
/// area in the walls that carry the shear; shear along x_i runs in the two flanges (width w1,
/// together w1 (h1 - h2) of area), shear along y_i in the two side walls (height h1, together
/// h1 (w1 - w2)); neither share above 1. The tube: 0.5, the thin-walled circular tube's
/// (the shear stress peaks at the neutral axis at twice the mean). A given section has no
/// default: `None` when it states none.
pub fn shear_coefficients(section: &Section, area_m2: f64) -> Option<(f64, f64)> {
    match *section {
        Section::HollowBox {
            w1_m,
            w2_m,
            h1_m,
            h2_m,
            shear_coefficient_x,
            shear_coefficient_y,
        } => {
            let flanges = w1_m * (h1_m - h2_m);
            let side_walls = h1_m * (w1_m - w2_m);
            Some((
                shear_coefficient_x.unwrap_or((flanges / area_m2).min(1.0)),
                shear_coefficient_y.unwrap_or((side_walls / area_m2).min(1.0)),
            ))
        }
        Section::Tube {
            shear_coefficient, ..
        } => {
            let k = shear_coefficient.unwrap_or(0.5);
            Some((k, k))
        }
        Section::Given {
            shear_coefficients, ..
        } => shear_coefficients,
    }
}

/// Shear modulus of an isotropic material, G = E / (2 (1 + nu)), Pa.
pub fn shear_modulus_pa(material: &Material) -> f64 {
    material.youngs_modulus_pa / (2.0 * (1.0 + material.poisson_ratio))
}

/// A spring set's stiffness per axis (spec §7): its components act in series, so their
/// compliances add, 1/k = sum of 1/k_c; a component with no stiffness on an axis frees it
/// (`None`), and so does a set with no components. A single component is its own stiffness,
/// exactly (not 1 / (1 / k), which can differ by a rounding).
pub fn series(set: &SpringSet) -> [Option<f64>; 3] {
    std::array::from_fn(|axis| {
        let mut components = set.components.iter().map(|c| c.stiffness[axis]);
        let first = components.next()??;
        let mut compliance: Option<f64> = None;
        for k in components {
            let k = k?;
            compliance = Some(compliance.unwrap_or(1.0 / first) + 1.0 / k);
        }
        Some(compliance.map_or(first, |c| 1.0 / c))
    })
}

/// One component's damper on `axis`, N·s/m or N·m·s/rad: the file's value, or from its damping
/// ratio zeta at f: the damper whose loss factor w c / k is 2 zeta at f, c = zeta k / (pi f)
/// (docs/machine-spec.md §7). 0 on a free axis.
pub fn damper(c: &SpringComponent, axis: usize) -> f64 {
    match (c.damping, c.stiffness[axis]) {
        (Dampers::PerAxis(d), _) => d[axis],
        (Dampers::Ratio { ratio, at_hz }, Some(k)) => ratio * k / (std::f64::consts::PI * at_hz),
        (Dampers::Ratio { .. }, None) => 0.0,
    }
}

/// A body's stiffness-proportional beta, s: the file's, or from its ratio zeta at f: a mode at
/// w = 2 pi f of C = beta K has the ratio beta w / 2, so beta = zeta / (pi f)
/// (docs/machine-spec.md §7).
pub fn body_beta(damping: BodyDamping) -> f64 {
    match damping {
        BodyDamping::StiffnessProportional { beta_s } => beta_s,
        BodyDamping::Ratio { ratio, at_hz } => ratio / (std::f64::consts::PI * at_hz),
    }
}

/// The dampers of a spring set per axis, N·s/m or N·m·s/rad: each component a spring k_c
/// with a damper c_c beside it, the chain one damper that dissipates what the components do
/// under the force they share (F / k_c each): `c = (sum c_c / k_c^2) / (sum 1 / k_c)^2`
/// (docs/machine-spec.md §7). 0 where the axis is free.
pub fn series_damping(set: &SpringSet) -> [f64; 3] {
    std::array::from_fn(|axis| {
        let mut compliance = 0.0;
        let mut dissipation = 0.0;
        for c in &set.components {
            let Some(k) = c.stiffness[axis] else {
                return 0.0;
            };
            compliance += 1.0 / k;
            dissipation += damper(c, axis) / (k * k);
        }
        if compliance == 0.0 {
            0.0
        } else {
            dissipation / (compliance * compliance)
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use covalid_machine::SpringComponent;
    use std::f64::consts::PI;

    /// The box against the A3 spec's closed forms (§2), 220 x 120 outside, 200 x 100 inside:
    /// A = w1 h1 - w2 h2, I_x = (w1 h1^3 - w2 h2^3) / 12, I_y = (h1 w1^3 - h2 w2^3) / 12, and
    /// the spec's thin-walled J. 1e-12 relative: parry's difference of two cuboids loses
    /// about 10 digits' worth of nothing at these sizes (the measured gap is 1e-15).
    /// A box taller than wide (the Exechon scenario's legs: w1 = 120, h1 = 220 mm) by hand:
    /// I_x = (w1 h1^3 - w2 h2^3) / 12 = (0.12 * 0.22^3 - 0.1 * 0.2^3) / 12 = 3.98133e-5 m^4 (the
    /// height along y_i: stiff in bending about x_i), I_y = (h1 w1^3 - h2 w2^3) / 12 =
    /// 1.50133e-5 m^4. The regression of `hollow_box`'s header: parry's re-diagonalised
    /// difference swapped the two.
    #[test]
    fn a_box_taller_than_wide_keeps_its_second_moments_in_place() {
        let s = hollow_box(0.12, 0.10, 0.22, 0.20);
        let ix = (0.12 * 0.22f64.powi(3) - 0.1 * 0.2f64.powi(3)) / 12.0;
        let iy = (0.22 * 0.12f64.powi(3) - 0.2 * 0.1f64.powi(3)) / 12.0;
        // 1e-12: the same cuboid moments in another order of operations.
        assert!((s.i_x_m4 / ix - 1.0).abs() < 1e-12, "{} vs {ix}", s.i_x_m4);
        assert!((s.i_y_m4 / iy - 1.0).abs() < 1e-12, "{} vs {iy}", s.i_y_m4);
        let square = hollow_box(0.2, 0.18, 0.2, 0.18);
        assert!((square.i_x_m4 / square.i_y_m4 - 1.0).abs() < 1e-12);
    }

    #[test]
    fn the_box_matches_the_closed_forms() {
        let (w1, w2, h1, h2) = (0.22, 0.2, 0.12, 0.1);
        let s = hollow_box(w1, w2, h1, h2);
        let (t, t1) = ((w1 - w2) / 2.0, (h1 - h2) / 2.0);
        let j = 2.0 * t * t1 * (w1 - t).powi(2) * (h1 - t1).powi(2)
            / (w1 * t + h1 * t1 - t * t - t1 * t1);
        let rel = |a: f64, b: f64| ((a - b) / b).abs();
        assert!(rel(s.area_m2, w1 * h1 - w2 * h2) < 1e-12);
        assert!(rel(s.i_x_m4, (w1 * h1.powi(3) - w2 * h2.powi(3)) / 12.0) < 1e-12);
        assert!(rel(s.i_y_m4, (h1 * w1.powi(3) - h2 * w2.powi(3)) / 12.0) < 1e-12);
        assert!(rel(s.polar_m4, s.i_x_m4 + s.i_y_m4) < 1e-12);
        assert!(rel(s.torsion_m4, j) < 1e-12, "{} vs {j}", s.torsion_m4);
    }

    /// The tube against spec §5: A = pi (D^2 - d^2) / 4, I = pi (D^4 - d^4) / 64, J = 2 I; and
    /// the solid bar (d = 0). 1e-12 relative, as for the box.
    #[test]
    fn the_tube_matches_the_closed_forms() {
        for (big, small) in [(0.16, 0.12), (0.1, 0.0)] {
            let s = tube(big, small);
            let rel = |a: f64, b: f64| ((a - b) / b).abs();
            let i = PI * (big.powi(4) - small.powi(4)) / 64.0;
            assert!(rel(s.area_m2, PI * (big * big - small * small) / 4.0) < 1e-12);
            assert!(rel(s.i_x_m4, i) < 1e-12, "{} vs {i}", s.i_x_m4);
            assert!(rel(s.i_y_m4, i) < 1e-12);
            assert!(rel(s.polar_m4, 2.0 * i) < 1e-12);
            assert_eq!(s.torsion_m4, s.polar_m4);
        }
    }

    /// A given section is taken as given; its polar moment defaults to I_x + I_y; it has no
    /// default shear coefficient.
    #[test]
    fn a_given_section_is_as_given() {
        let given = Section::Given {
            area_m2: 1e-2,
            ix_m4: 2e-5,
            iy_m4: 3e-5,
            torsion_m4: 4e-5,
            polar_m4: None,
            shear_coefficients: None,
        };
        let s = section(&given);
        assert_eq!(s.polar_m4, 5e-5);
        assert_eq!(s.torsion_m4, 4e-5);
        assert_eq!(shear_coefficients(&given, s.area_m2), None);
        let tube = Section::Tube {
            outer_diameter_m: 0.1,
            inner_diameter_m: 0.08,
            shear_coefficient: None,
        };
        assert_eq!(shear_coefficients(&tube, 1.0), Some((0.5, 0.5)));
    }

    /// The box's default shear coefficients are the A3 prototype scenario's documented
    /// (0.6875, 0.375): flanges 0.22 x 0.02 and side walls 0.12 x 0.02 over A = 0.0064.
    #[test]
    fn the_box_shear_defaults_are_the_wall_shares() {
        let b = Section::HollowBox {
            w1_m: 0.22,
            w2_m: 0.2,
            h1_m: 0.12,
            h2_m: 0.1,
            shear_coefficient_x: None,
            shear_coefficient_y: None,
        };
        let (kx, ky) = shear_coefficients(&b, 0.0064).unwrap();
        assert!((kx - 0.6875).abs() < 1e-12 && (ky - 0.375).abs() < 1e-12);
    }

    /// Series: three components add compliances; a single one is itself; an absent component
    /// frees its axis; no components free every axis.
    #[test]
    fn springs_in_series() {
        let c = |x: Option<f64>, y: Option<f64>, z: Option<f64>| SpringComponent {
            name: String::new(),
            stiffness: [x, y, z],
            damping: Dampers::PerAxis([0.0; 3]),
        };
        let three = SpringSet {
            components: vec![
                c(Some(1.0), Some(2.0), Some(3.0)),
                c(Some(1.0), None, Some(6.0)),
                c(Some(2.0), Some(2.0), Some(6.0)),
            ],
        };
        let k = series(&three);
        assert!((k[0].unwrap() - 0.4).abs() < 1e-15);
        assert_eq!(k[1], None);
        assert!((k[2].unwrap() - 1.5).abs() < 1e-15);
        let one = SpringSet {
            components: vec![c(Some(0.1 + 0.2), None, Some(7.0))],
        };
        assert_eq!(series(&one), [Some(0.1 + 0.2), None, Some(7.0)]);
        assert_eq!(series(&SpringSet::default()), [None; 3]);
    }
}
