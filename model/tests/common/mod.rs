//! Shared by the integration tests (each test file includes it with `mod common;`): the A3's
//! options written on the machine description, the A3 spec's closed forms written out again
//! from `a3-model-spec.md` §1 (independent of the model's code), machines beyond the A3 built
//! from `covalid-machine` types, and the scaling of every stiffness or every mass of a machine.
//!
//! Nothing here computes what the model computes; the model is what the tests check.

// Each test file uses a part of this module.
#![allow(dead_code)]

use covalid_model::{
    Assembly, Params, Pose,
    machine::{
        BaseSide, Body, BodyDamping, Carriage, Dampers, Joint, JointKind, Limb, Machine, Material,
        Platform, Rail, Section, Slide, SpringComponent, SpringSet, Station, StationMass,
    },
};
use nalgebra::{DVector, Matrix3, Rotation3, Vector3};

/// N/um to N/m.
pub const N_PER_UM: f64 = 1e6;
/// N.m/urad to N.m/rad.
pub const NM_PER_URAD: f64 = 1e6;
/// mm to m.
pub const MM: f64 = 1e-3;

// -------------------------------------------------------------------------------------------
// The A3 and its options
// -------------------------------------------------------------------------------------------

// The model's own accessor (plain data access, no modelling); not every target uses it.
#[allow(unused_imports)]
pub use covalid_model::params::base_joint_mut;

/// The A3's free-axis option (spec §4; docs/machine-spec.md §10: `base_joint.free = ["rx"]`):
/// the base R joint's rotational spring about its own axis freed. On the description that is
/// the x stiffness of every rotational component set to `None` (a component absent on an axis
/// frees it, §7).
pub fn free_r_axis(machine: &mut Machine) {
    for limb in &mut machine.limbs {
        for c in &mut base_joint_mut(limb).rotational.components {
            c.stiffness[0] = None;
        }
    }
}

/// The prototype, with the free-axis option or not (the old `A3Params` with
/// `r_joint.free_about_revolute_axis`).
pub fn a3(free_about_revolute_axis: bool) -> Params {
    let mut p = Params::prototype();
    if free_about_revolute_axis {
        free_r_axis(&mut p.machine);
    }
    p
}

/// `p` with I_pv0 = I_pu0 (platform axially symmetric in inertia), the condition of the
/// three-fold symmetry (spec §9).
pub fn symmetric(mut p: Params) -> Params {
    p.machine.platform.inertia_kg_m2.y = p.machine.platform.inertia_kg_m2.x;
    p
}

/// Every limb's motor (the station mass at the rear end, the A3's m_c) set to `kg`.
pub fn set_motor_mass(p: &mut Params, kg: f64) {
    for limb in &mut p.machine.limbs {
        for m in &mut limb.masses {
            if m.station == Station::Rear {
                m.mass_kg = kg;
            }
        }
    }
}

/// The A3's joint position angle beta_i = 2 pi (i - 1) / 3 - pi / 2 for `limb` = i - 1
/// (spec §1; the old `kinematics::joint_angle_rad`, removed from the library).
pub fn beta(limb: usize) -> f64 {
    2.0 * std::f64::consts::PI * limb as f64 / 3.0 - std::f64::consts::FRAC_PI_2
}

/// The A3 spec's inverse position (§1, Eq. 3), written out again with nalgebra's rotations:
/// R = Rz(psi) Rx(theta) Rz(phi) with phi = -psi, p = (rp (1 - cos theta) sin(2 psi) / 2,
/// rp (1 - cos theta) cos(2 psi) / 2, z). Returns (R, p).
pub fn a3_platform(rp: f64, pose: &Pose) -> (Matrix3<f64>, Vector3<f64>) {
    let (psi, theta) = (pose.psi_rad, pose.theta_rad);
    let rz = |a: f64| Rotation3::from_axis_angle(&Vector3::z_axis(), a);
    let r =
        (rz(psi) * Rotation3::from_axis_angle(&Vector3::x_axis(), theta) * rz(-psi)).into_inner();
    let par = rp * (1.0 - theta.cos()) / 2.0;
    (
        r,
        Vector3::new(par * (2.0 * psi).sin(), par * (2.0 * psi).cos(), pose.z_m),
    )
}

/// The A3 spec's joint points per limb (§1): (b_i, A_i = p + R a_i0), radii `rb`, `rp`.
pub fn a3_joint_points(rp: f64, rb: f64, pose: &Pose) -> [(Vector3<f64>, Vector3<f64>); 3] {
    let (r, p) = a3_platform(rp, pose);
    std::array::from_fn(|i| {
        let u = Vector3::new(beta(i).cos(), beta(i).sin(), 0.0);
        (rb * u, p + r * (rp * u))
    })
}

/// The revolute axis of limb i, x_i = (-sin beta_i, cos beta_i, 0) (spec §1).
pub fn a3_revolute_axis(limb: usize) -> Vector3<f64> {
    Vector3::new(-beta(limb).sin(), beta(limb).cos(), 0.0)
}

// -------------------------------------------------------------------------------------------
// Scaling every stiffness or every mass of any machine (spec §9, machine-spec §11)
// -------------------------------------------------------------------------------------------

fn scale_set(set: &mut SpringSet, a: f64) {
    for c in &mut set.components {
        for k in c.stiffness.iter_mut().flatten() {
            *k *= a;
        }
    }
}

/// Every stiffness scaled by `a`: E (G follows, G = E / (2 (1 + nu))) and every component of
/// every spring set (joints and rails; the series rule is homogeneous of degree 1, so scaling
/// each component scales the joint).
pub fn scale_stiffness(p: &Params, a: f64) -> Params {
    let mut q = p.clone();
    for limb in &mut q.machine.limbs {
        limb.body.material.youngs_modulus_pa *= a;
        scale_set(&mut limb.platform_joint.translational, a);
        scale_set(&mut limb.platform_joint.rotational, a);
        let joint = base_joint_mut(limb);
        scale_set(&mut joint.translational, a);
        scale_set(&mut joint.rotational, a);
        if let BaseSide::Rail { rail, .. } = &mut limb.base {
            scale_set(&mut rail.translational, a);
            scale_set(&mut rail.rotational, a);
        }
    }
    q
}

/// Every joint and rail component given the damping ratio `zeta` at `at_hz`
/// (c = 2 zeta k / (2 pi f), docs/machine-spec.md §7) and every body beta = `body_beta` s:
/// the suite machines' assumed damping, for machines built here without any.
pub fn damp(p: &Params, zeta: f64, at_hz: f64, body_beta: f64) -> Params {
    let mut q = p.clone();
    let damp_set = |set: &mut SpringSet| {
        for c in &mut set.components {
            c.damping = Dampers::Ratio { ratio: zeta, at_hz };
        }
    };
    for limb in &mut q.machine.limbs {
        limb.body.damping = BodyDamping::StiffnessProportional { beta_s: body_beta };
        damp_set(&mut limb.platform_joint.translational);
        damp_set(&mut limb.platform_joint.rotational);
        let joint = base_joint_mut(limb);
        damp_set(&mut joint.translational);
        damp_set(&mut joint.rotational);
        if let BaseSide::Rail { rail, .. } = &mut limb.base {
            damp_set(&mut rail.translational);
            damp_set(&mut rail.rotational);
        }
    }
    q
}

/// Every mass scaled by `a`: density, joint and station masses, carriages (mass and inertia),
/// platform mass and inertia (its products too).
pub fn scale_mass(p: &Params, a: f64) -> Params {
    let mut q = p.clone();
    for limb in &mut q.machine.limbs {
        limb.body.material.density_kg_per_m3 *= a;
        limb.platform_joint.mass_kg *= a;
        base_joint_mut(limb).mass_kg *= a;
        for m in &mut limb.masses {
            m.mass_kg *= a;
        }
        if let BaseSide::Rail { carriage, .. } = &mut limb.base {
            carriage.mass_kg *= a;
            carriage.inertia_kg_m2 *= a;
        }
    }
    let pl = &mut q.machine.platform;
    pl.mass_kg *= a;
    pl.inertia_kg_m2 *= a;
    pl.inertia_products_kg_m2 *= a;
    q
}

// -------------------------------------------------------------------------------------------
// Machines beyond the A3
// -------------------------------------------------------------------------------------------

fn xyz(name: &str, k: [Option<f64>; 3], unit: f64) -> SpringComponent {
    SpringComponent {
        name: name.into(),
        stiffness: k.map(|v| v.map(|v| v * unit)),
        damping: Dampers::PerAxis([0.0; 3]),
    }
}

fn all(x: f64, y: f64, z: f64) -> [Option<f64>; 3] {
    [Some(x), Some(y), Some(z)]
}

fn set(components: Vec<SpringComponent>) -> SpringSet {
    SpringSet { components }
}

/// The A3's S joint springs (spec §7): short, long and cross axis in series, N/m.
fn a3_s_joint_springs() -> SpringSet {
    set(vec![
        xyz("short_axis", all(31.4, 33.3, 436.0), N_PER_UM),
        xyz("long_axis", all(1219.0, 270.0, 588.0), N_PER_UM),
        xyz("cross_axis", all(4000.0, 1818.0, 2174.0), N_PER_UM),
    ])
}

/// The A3's hollow box and steel (spec §2, §7).
fn a3_body(length_m: f64) -> Body {
    Body {
        length_m,
        section: Section::HollowBox {
            w1_m: 220.0 * MM,
            w2_m: 200.0 * MM,
            h1_m: 120.0 * MM,
            h2_m: 100.0 * MM,
            shear_coefficient_x: None,
            shear_coefficient_y: None,
        },
        material: Material {
            youngs_modulus_pa: 210e9,
            poisson_ratio: 0.3,
            density_kg_per_m3: 7850.0,
        },
        damping: BodyDamping::StiffnessProportional { beta_s: 0.0 },
    }
}

/// The A3's platform (spec §5, §7).
fn a3_platform_body() -> Platform {
    Platform {
        mass_kg: 157.4,
        centre_of_mass_m: Vector3::zeros(),
        inertia_kg_m2: Vector3::new(3.56, 3.76, 3.74),
        inertia_products_kg_m2: Vector3::zeros(),
        tool_point_m: Vector3::zeros(),
    }
}

/// Rail radius of the 3-PRS, m: the A3's r_b (docs/machines.md, z3-3prs).
pub const PRS_RB: f64 = 314.0 * MM;
/// Platform radius of the 3-PRS, m: the A3's r_p.
pub const PRS_RP: f64 = 250.0 * MM;
/// Link length of the 3-PRS (R centre to S centre), m: sqrt(775^2 + 64^2) mm rounded, so that
/// at home (theta = 0, z = 775 mm) the carriage sits near q = 0, the A3's R-joint height.
pub const PRS_LINK: f64 = 777.6 * MM;
/// Carriage mass of the 3-PRS, kg (the brief's 40 kg).
pub const PRS_CARRIAGE_KG: f64 = 40.0;

/// A 3-PRS head of the Sprint Z3 family built on the A3's main parameters (docs/machines.md,
/// "3-PRS kinematics" and z3-3prs, every value a documented design, not data): three vertical rails at radius
/// 314 mm along the placement frame's z, at the A3's angles -90, 30, 150 deg; on each a
/// carriage of 40 kg with principal inertia (0.8, 0.6, 0.4) kg m^2 in the rail frame; on the
/// carriage an R joint with a tangential axis; a 777.6 mm link of the A3's section and steel;
/// an S joint at the platform radius 250 mm. Springs from the A3's values:
///
/// - rail (ground to carriage, rail frame x = the R axis, z = up the rail): the A3's k_r1
///   (380, 530, 1006 N/um; the 1006 along the rail is the screw's axial stiffness, as in the
///   A3 it is along the limb) and k_r2 (22.9, 18.9, 55 N.m/urad), the slider on its guide and
///   screw;
/// - the carriage's R joint (carriage to the link's rear node, limb frame / R rotation frame):
///   the A3's k_r1 translational and k_r2y, k_r2z rotational; free about its own axis (a
///   revolute bearing, whose rotation is the limb's freedom);
/// - the S joint: the A3's three components in series, rotations free.
///
/// Masses: S joint 14.61 kg at the link's front node (A3 m_s); R joint and nut 52.91 kg at its
/// rear node, so that carriage and R joint carry the A3's m_r = 92.91 kg together; the
/// platform as the A3's. Rail stroke [-175, 175] mm (a choice, docs/machines.md).
pub fn three_prs() -> Machine {
    let limb = |angle_deg: f64| Limb {
        angle_rad: angle_deg.to_radians(),
        base: BaseSide::Rail {
            rail: Rail {
                origin_m: Vector3::new(PRS_RB, 0.0, 0.0),
                direction: Vector3::new(0.0, 0.0, 1.0),
                x_axis: None,
                actuated: true,
                stroke_m: Some((-175.0 * MM, 175.0 * MM)),
                translational: set(vec![xyz("", all(380.0, 530.0, 1006.0), N_PER_UM)]),
                rotational: set(vec![xyz("", all(22.9, 18.9, 55.0), NM_PER_URAD)]),
            },
            carriage: Carriage {
                mass_kg: PRS_CARRIAGE_KG,
                inertia_kg_m2: Vector3::new(0.8, 0.6, 0.4),
            },
            joint: Joint {
                kind: JointKind::R,
                point_m: Vector3::zeros(),
                axis: Some(Vector3::new(0.0, 1.0, 0.0)),
                translational: set(vec![xyz("", all(380.0, 530.0, 1006.0), N_PER_UM)]),
                rotational: set(vec![xyz("", [None, Some(18.9), Some(55.0)], NM_PER_URAD)]),
                mass_kg: 92.91 - PRS_CARRIAGE_KG,
                range_rad: None,
            },
        },
        body: a3_body(PRS_LINK),
        platform_joint: Joint {
            kind: JointKind::S,
            point_m: Vector3::new(PRS_RP, 0.0, 0.0),
            axis: None,
            translational: a3_s_joint_springs(),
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
        platform: a3_platform_body(),
        limbs: vec![limb(-90.0), limb(30.0), limb(150.0)],
    }
}

/// The 3-PRS carriage height in closed form (docs/machines.md, "3-PRS kinematics"): with rho_i = A_i . e_ri the
/// platform joint's radial coordinate, q_i = A_iz - sqrt(l^2 - (r_b - rho_i)^2) (the carriage
/// on the base side of the platform). `a` is A_i, `limb` 0-based.
pub fn prs_carriage_height(a: &Vector3<f64>, limb: usize) -> f64 {
    let e_r = Vector3::new(beta(limb).cos(), beta(limb).sin(), 0.0);
    let rho = a.dot(&e_r);
    a.z - (PRS_LINK * PRS_LINK - (PRS_RB - rho).powi(2)).sqrt()
}

/// An Exechon-like 2UPR-SPR (docs/machines.md, "Exechon kinematics" and its exechon-2upr-spr table,
/// every value a documented design, not data), written with placement angle 0 and explicit
/// coordinates in the base and platform frames (the two coincide at home: Zoppi's i_b, j_b,
/// k_b with j_b along the common U axis):
///
/// - legs A and C (limbs 1 and 3): a U joint at (0, -/+0.40, 0) m on the base whose first axes
///   are one line, j_b = (0, 1, 0); the body slides through it (actuated); an R joint on the
///   platform at (0, -/+0.13, 0) m with axis i = (1, 0, 0): the two platform axes parallel,
///   not coaxial, and perpendicular to the first U axis and to the legs;
/// - leg B (limb 2): an S joint at (0.225, 0, 0) m on the base; the body slides through it
///   (actuated); an R joint on the platform at (0.086, 0, 0) m with axis j = (0, 1, 0),
///   perpendicular to the A and C platform axes.
///
/// Bodies 1.25 m of the A3's section and steel. Springs (§1.7, mapped from the A3): platform R
/// joints: the A3's S-joint components in series along the limb frame, rotational about the
/// two axes across the R axis (the R rotation frame's y, z) the A3's k_r2y, k_r2z, free about
/// the R axis; base U joints: the A3's k_r1 (1006 N/um along the leg: the drive), rotational
/// only about the direction the U does not release (its frame's z = a1 x a2) the A3's k_r2z;
/// base S of leg B: the A3's k_r1, rotations free. Masses: the A3's m_s at each platform joint,
/// m_r at each base joint, the A3's platform.
pub fn exechon() -> Machine {
    let translational_base = || set(vec![xyz("", all(380.0, 530.0, 1006.0), N_PER_UM)]);
    let platform_r = |point: Vector3<f64>, axis: Vector3<f64>| Joint {
        kind: JointKind::R,
        point_m: point,
        axis: Some(axis),
        translational: a3_s_joint_springs(),
        rotational: set(vec![xyz("", [None, Some(18.9), Some(55.0)], NM_PER_URAD)]),
        mass_kg: 14.61,
        range_rad: None,
    };
    let slide = Slide {
        actuated: true,
        stroke_m: None,
    };
    let leg_ac = |y_base: f64, y_platform: f64| Limb {
        angle_rad: 0.0,
        base: BaseSide::Through {
            joint: Joint {
                kind: JointKind::U,
                point_m: Vector3::new(0.0, y_base, 0.0),
                axis: Some(Vector3::new(0.0, 1.0, 0.0)),
                translational: translational_base(),
                rotational: set(vec![xyz("", [None, None, Some(55.0)], NM_PER_URAD)]),
                mass_kg: 92.91,
                range_rad: None,
            },
            slide,
        },
        body: a3_body(1.25),
        platform_joint: platform_r(Vector3::new(0.0, y_platform, 0.0), Vector3::x()),
        masses: Vec::new(),
    };
    let leg_b = Limb {
        angle_rad: 0.0,
        base: BaseSide::Through {
            joint: Joint {
                kind: JointKind::S,
                point_m: Vector3::new(0.225, 0.0, 0.0),
                axis: None,
                translational: translational_base(),
                rotational: SpringSet::default(),
                mass_kg: 92.91,
                range_rad: None,
            },
            slide,
        },
        body: a3_body(1.25),
        platform_joint: platform_r(Vector3::new(0.086, 0.0, 0.0), Vector3::y()),
        masses: Vec::new(),
    };
    Machine {
        platform: a3_platform_body(),
        limbs: vec![leg_ac(-0.40, -0.13), leg_b, leg_ac(0.40, 0.13)],
    }
}

/// `machine` with the default mesh (10 Euler-Bernoulli elements per body).
pub fn params_of(machine: Machine) -> Params {
    Params {
        machine,
        mesh: Default::default(),
    }
}

// -------------------------------------------------------------------------------------------
// Rigid motions of an assembled machine
// -------------------------------------------------------------------------------------------

/// The global DOF vector of a rigid motion of the whole machine (every limb node, every
/// carriage, the platform) with translation `t` of the base origin and small rotation `omega`:
/// a point x moves by t + omega x x, every rotation DOF is omega. A carriage node sits at its
/// rail point, the carriage joint's centre ([`covalid_model::kinematics::LimbPose::b`]).
pub fn rigid_motion(a: &Assembly, t: &Vector3<f64>, omega: &Vector3<f64>) -> DVector<f64> {
    let mut u = DVector::zeros(a.dofs.len());
    let mut set = |first: usize, x: &Vector3<f64>| {
        u.fixed_rows_mut::<3>(first)
            .copy_from(&(t + omega.cross(x)));
        u.fixed_rows_mut::<3>(first + 3).copy_from(omega);
    };
    for (limb, mesh) in a.meshes.iter().enumerate() {
        for (node, x) in mesh.node_positions_m.iter().enumerate() {
            set(a.dofs.node(limb, node), x);
        }
        if let Some(node) = mesh.carriage_node() {
            set(a.dofs.node(limb, node), &a.geometry.limbs[limb].b);
        }
    }
    set(a.dofs.platform(), &a.geometry.p);
    u
}
