//! Machines written out as data, for tests and benchmarks of both models: the A3 prototype of
//! the paper's Table (spec §7, docs/machine-spec.md §10). Constants only; the scenario
//! `scenarios/a3-prototype.toml` is the same machine, and a harness test holds the two equal
//! to the last bit.

use nalgebra::Vector3;

use crate::{
    BaseSide, Body, BodyDamping, Dampers, Joint, JointKind, Limb, Machine, Material, Platform,
    Section, Slide, SpringComponent, SpringSet, Station, StationMass,
};

/// N/um to N/m.
const N_PER_UM: f64 = 1e6;
/// N·m/urad to N·m/rad.
const NM_PER_URAD: f64 = 1e6;
/// mm to m.
const MM: f64 = 1e-3;

/// The damping ratio every joint component of the prototype is given (not in the paper:
/// assumed, docs/machines.md), and the frequency it is given at, Hz: the middle of the lowest
/// modes' band (63 to 205 Hz).
const JOINT_DAMPING_RATIO: f64 = 0.03;
const DAMPING_AT_HZ: f64 = 100.0;
/// The limb bodies' damping ratio at the same frequency (steel, welded: assumed).
const BODY_DAMPING_RATIO: f64 = 0.002;

fn xyz(name: &str, x: f64, y: f64, z: f64, unit: f64) -> SpringComponent {
    SpringComponent {
        name: name.to_string(),
        stiffness: [Some(x * unit), Some(y * unit), Some(z * unit)],
        damping: Dampers::Ratio {
            ratio: JOINT_DAMPING_RATIO,
            at_hz: DAMPING_AT_HZ,
        },
    }
}

/// The paper's A3 prototype: three RPS limbs at beta_i = -90, 30, 150 deg, steel bodies, no
/// motor mass, k_r2x as the Table lists it.
pub fn a3_prototype() -> Machine {
    let limb = |angle_deg: f64| Limb {
        angle_rad: angle_deg.to_radians(),
        base: BaseSide::Through {
            joint: Joint {
                kind: JointKind::R,
                point_m: Vector3::new(314.0 * MM, 0.0, 0.0),
                axis: Some(Vector3::new(0.0, 1.0, 0.0)),
                translational: SpringSet {
                    components: vec![xyz("", 380.0, 530.0, 1006.0, N_PER_UM)],
                },
                rotational: SpringSet {
                    components: vec![xyz("", 22.9, 18.9, 55.0, NM_PER_URAD)],
                },
                mass_kg: 92.91,
                range_rad: None,
            },
            slide: Slide {
                actuated: true,
                stroke_m: None,
            },
        },
        body: Body {
            length_m: 1150.0 * MM,
            section: Section::HollowBox {
                w1_m: 220.0 * MM,
                w2_m: 200.0 * MM,
                h1_m: 120.0 * MM,
                h2_m: 100.0 * MM,
                shear_coefficient_x: None,
                shear_coefficient_y: None,
            },
            material: Material {
                youngs_modulus_pa: 210.0 * 1e9,
                poisson_ratio: 0.3,
                density_kg_per_m3: 7850.0,
            },
            damping: BodyDamping::Ratio {
                ratio: BODY_DAMPING_RATIO,
                at_hz: DAMPING_AT_HZ,
            },
        },
        platform_joint: Joint {
            kind: JointKind::S,
            point_m: Vector3::new(250.0 * MM, 0.0, 0.0),
            axis: None,
            translational: SpringSet {
                components: vec![
                    xyz("short_axis", 31.4, 33.3, 436.0, N_PER_UM),
                    xyz("long_axis", 1219.0, 270.0, 588.0, N_PER_UM),
                    xyz("cross_axis", 4000.0, 1818.0, 2174.0, N_PER_UM),
                ],
            },
            rotational: SpringSet::default(),
            mass_kg: 14.61,
            range_rad: None,
        },
        masses: vec![StationMass {
            name: "motor".into(),
            station: Station::Rear,
            mass_kg: 0.0,
        }],
    };
    Machine {
        platform: Platform {
            mass_kg: 157.4,
            centre_of_mass_m: Vector3::zeros(),
            inertia_kg_m2: Vector3::new(3.56, 3.76, 3.74),
            inertia_products_kg_m2: Vector3::zeros(),
            tool_point_m: Vector3::zeros(),
        },
        limbs: vec![limb(-90.0), limb(30.0), limb(150.0)],
    }
}
