//! # covalid-machine
//!
//! A 1T2R parallel kinematic module as plain data: its limbs (each a body, a base-side joint
//! and a platform joint), their sections, materials, springs and masses, and the platform.
//! SI units (m, kg, N/m, N·m/rad, Pa); the meaning of every field is `docs/machine-spec.md`.
//!
//! **No derivations live here.** Both of covalid's models read these types, the FE
//! substructure model (`covalid-model`) and the independent twin (`covalid-twin`), and each
//! derives everything else with its own code: turning a placement frame, normalising an axis,
//! a series rule, a section's constants, a default shear coefficient. A derivation written
//! once here would move both models together, and the agreement gate between them could not
//! see it; so this crate has types, their fields and nothing that computes.
//! `harness/tests/tidy.rs` fails if a function appears in this crate outside [`examples`],
//! whose machines are constants written out.

#![warn(missing_docs)]

pub mod examples;

use nalgebra::Vector3;

/// A pose of the 1T2R family: the commanded coordinates (docs/machine-spec.md §2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Azimuth psi of the platform normal's tilt, rad.
    pub psi_rad: f64,
    /// Tilt theta of the platform normal from the base's z axis, rad.
    pub theta_rad: f64,
    /// Height z of the platform's reference point A above the base plane, m.
    pub z_m: f64,
}

/// A whole machine: the platform and its limbs.
#[derive(Debug, Clone, PartialEq)]
pub struct Machine {
    /// The rigid moving platform.
    pub platform: Platform,
    /// The limbs, in order (limb 1 first).
    pub limbs: Vec<Limb>,
}

/// The rigid moving platform (§5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Platform {
    /// Mass m_p, kg.
    pub mass_kg: f64,
    /// Centre of mass from A, platform frame A-uvw, m. The A3: at A.
    pub centre_of_mass_m: Vector3<f64>,
    /// Diagonal of the inertia tensor about the centre of mass, along u, v, w, kg·m^2.
    pub inertia_kg_m2: Vector3<f64>,
    /// Off-diagonal entries of the same tensor, (uv, uw, vw), as they stand in the matrix
    /// (that is, the products of inertia with their minus sign), kg·m^2. The A3: zero.
    pub inertia_products_kg_m2: Vector3<f64>,
    /// The tool point from A, platform frame, m.
    pub tool_point_m: Vector3<f64>,
}

/// One limb (§3).
#[derive(Debug, Clone, PartialEq)]
pub struct Limb {
    /// Placement angle alpha about the base's z axis, rad: the limb's points and axes are
    /// written in the base and platform frames turned by it (axes r, t, z).
    pub angle_rad: f64,
    /// How the body is held at the base.
    pub base: BaseSide,
    /// The body: a straight beam from its front end (the platform joint) to its rear end.
    pub body: Body,
    /// The joint between the body's front end and the platform; its centre in the platform
    /// placement frame.
    pub platform_joint: Joint,
    /// Lumped masses at named stations of the body.
    pub masses: Vec<StationMass>,
}

/// How a limb's body is held at the base (§3).
#[derive(Debug, Clone, PartialEq)]
pub enum BaseSide {
    /// The body slides through `joint`, fixed to the base (its centre in the base placement
    /// frame); the joint's station on the body is d = |A_i - B_i|, set by the pose.
    Through {
        /// The joint (R, U or S).
        joint: Joint,
        /// The slide along the body.
        slide: Slide,
    },
    /// The body's rear end sits on `joint` on a carriage that runs on `rail`.
    Rail {
        /// The rail (an actuated P).
        rail: Rail,
        /// The carriage.
        carriage: Carriage,
        /// The joint on the carriage (R, U or S); its centre is the carriage's rail point,
        /// so its `point_m` is unused (zero).
        joint: Joint,
    },
}

/// The prismatic joint of a through limb: the body sliding through its base joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slide {
    /// A drive holds it: the base joint's translational spring along the body (z) is the
    /// drive's stiffness. Otherwise it is free.
    pub actuated: bool,
    /// The range of d = |A_i - B_i| the drive covers, m, if given.
    pub stroke_m: Option<(f64, f64)>,
}

/// The rail of a rail limb, fixed to the base.
#[derive(Debug, Clone, PartialEq)]
pub struct Rail {
    /// The rail's point at q = 0, base placement frame, m.
    pub origin_m: Vector3<f64>,
    /// Its direction (along which q grows), base placement frame; not necessarily unit.
    pub direction: Vector3<f64>,
    /// A reference for the rail frame's x when the base joint has no axis (S), base placement
    /// frame.
    pub x_axis: Option<Vector3<f64>>,
    /// A drive holds the carriage along the rail (the rail frame's translational z spring is
    /// the drive's); otherwise it is free.
    pub actuated: bool,
    /// The range of q the drive covers, m, if given.
    pub stroke_m: Option<(f64, f64)>,
    /// Springs between the ground and the carriage, along the rail frame.
    pub translational: SpringSet,
    /// Springs about the rail frame's axes.
    pub rotational: SpringSet,
}

/// The carriage of a rail limb: a rigid body centred at its rail point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Carriage {
    /// Mass, kg.
    pub mass_kg: f64,
    /// Principal inertia about its centre along the rail frame's x, y, z, kg·m^2.
    pub inertia_kg_m2: Vector3<f64>,
}

/// The kind of a joint (§3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum JointKind {
    /// Revolute: one rotation released, about its axis.
    R,
    /// Universal: rotations about its first axis (on its mounting side) and its second (on
    /// the body) released.
    U,
    /// Spherical: all three rotations released.
    S,
    /// Nothing released.
    Fixed,
}

/// A joint: its place, axis, springs and mass.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// The type.
    pub kind: JointKind,
    /// Its centre in the placement frame of the side it is fixed to (base or platform), m.
    pub point_m: Vector3<f64>,
    /// R: its axis; U: its first axis (fixed to its mounting side). Placement frame of that
    /// side; not necessarily unit. `None` for S and fixed.
    pub axis: Option<Vector3<f64>>,
    /// Springs along the limb frame's x, y, z.
    pub translational: SpringSet,
    /// Springs about the joint's rotation frame's x, y, z (§4).
    pub rotational: SpringSet,
    /// The joint's own mass, lumped (translational) on the body at the joint's station, kg.
    pub mass_kg: f64,
    /// The largest turn from the home pose's configuration the joint allows, rad, if given.
    pub range_rad: Option<f64>,
}

/// Springs along (or about) three axes, as components in series.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SpringSet {
    /// The components, in series per axis; none: every axis free.
    pub components: Vec<SpringComponent>,
}

/// One component of a spring set: a stiffness per axis, or free on that axis.
#[derive(Debug, Clone, PartialEq)]
pub struct SpringComponent {
    /// Its name as the scenario writes it (`short_axis`); empty for a single component.
    pub name: String,
    /// Stiffness along or about x, y, z: N/m or N·m/rad; `None` frees the axis.
    pub stiffness: [Option<f64>; 3],
    /// The viscous dampers beside its springs, as the scenario gives them (docs/machine-spec.md
    /// §7 gives the conversion of a ratio and the series rule that combines components; each
    /// model applies both with its own code).
    pub damping: Dampers,
}

/// The viscous dampers beside one spring component's springs, in the form the scenario gives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Dampers {
    /// A damper per axis x, y, z: N·s/m along, N·m·s/rad about; 0 for none (and on a free
    /// axis).
    PerAxis([f64; 3]),
    /// A damping ratio zeta at a frequency f for every held axis of the component: the damper
    /// c = 2 zeta k / (2 pi f), whose loss factor omega c / k is 2 zeta at f (§7).
    Ratio {
        /// zeta, from 0 to 1.
        ratio: f64,
        /// f, Hz.
        at_hz: f64,
    },
}

/// A body's stiffness-proportional damping (its beam's C = beta K), in the form the scenario
/// gives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BodyDamping {
    /// beta, s; 0 for none.
    StiffnessProportional {
        /// beta, s.
        beta_s: f64,
    },
    /// A damping ratio zeta at a frequency f: beta = 2 zeta / (2 pi f), the ratio a
    /// stiffness-proportional mode at f then has (§7).
    Ratio {
        /// zeta, from 0 to 1.
        ratio: f64,
        /// f, Hz.
        at_hz: f64,
    },
}

/// The body of a limb (§5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body {
    /// Length L from the front end A_i to the rear end C_i, m.
    pub length_m: f64,
    /// Its cross-section.
    pub section: Section,
    /// Its material.
    pub material: Material,
    /// Its stiffness-proportional damping (the beam's C = beta K).
    pub damping: BodyDamping,
}

/// A body's cross-section; its width lies along the limb frame's x.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Section {
    /// Hollow rectangle: outside w1 (along x) by h1 (along y), inside w2 by h2, m.
    HollowBox {
        /// Outer width w1, m.
        w1_m: f64,
        /// Inner width w2, m.
        w2_m: f64,
        /// Outer height h1, m.
        h1_m: f64,
        /// Inner height h2, m.
        h2_m: f64,
        /// Timoshenko shear coefficient for shear along x, if given.
        shear_coefficient_x: Option<f64>,
        /// Timoshenko shear coefficient for shear along y, if given.
        shear_coefficient_y: Option<f64>,
    },
    /// Circular tube of outer and inner diameter, m.
    Tube {
        /// Outer diameter, m.
        outer_diameter_m: f64,
        /// Inner diameter (0 for a solid bar), m.
        inner_diameter_m: f64,
        /// Timoshenko shear coefficient (both directions), if given.
        shear_coefficient: Option<f64>,
    },
    /// Section constants as given.
    Given {
        /// Area, m^2.
        area_m2: f64,
        /// Second moment about the limb frame's x (bending that deflects along y), m^4.
        ix_m4: f64,
        /// Second moment about y, m^4.
        iy_m4: f64,
        /// Saint-Venant torsion constant, m^4.
        torsion_m4: f64,
        /// Polar second moment (torsional rotary inertia per density and length), m^4, if
        /// given (else I_x + I_y).
        polar_m4: Option<f64>,
        /// Timoshenko shear coefficients along x and y; required for the Timoshenko option.
        shear_coefficients: Option<(f64, f64)>,
    },
}

/// Isotropic linear-elastic material.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    /// Young's modulus E, Pa.
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio nu.
    pub poisson_ratio: f64,
    /// Density rho, kg/m^3.
    pub density_kg_per_m3: f64,
}

/// A lumped translational mass at a named station of a body.
#[derive(Debug, Clone, PartialEq)]
pub struct StationMass {
    /// Its name (`motor`, `nut`).
    pub name: String,
    /// Where on the body.
    pub station: Station,
    /// Mass, kg.
    pub mass_kg: f64,
}

/// A station on a limb body.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Station {
    /// The front end A_i (the platform joint's centre).
    Front,
    /// The base joint's station: B_i for a through limb, the rear end for a rail limb.
    BaseJoint,
    /// The rear end C_i.
    Rear,
}

/// The discretisation and element choices of the FE model and the twin, shared settings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BeamTheory {
    /// Euler-Bernoulli, consistent mass (translational terms and torsional rotary inertia).
    EulerBernoulli,
    /// Timoshenko: shear deformation and bending rotary inertia.
    Timoshenko,
}
