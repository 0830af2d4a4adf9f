//! Typed parameters of the A3 head model, in SI units (m, kg, N/m, N·m/rad, Pa).
//!
//! [`A3Params::prototype`] is the paper's Table (spec §7) with the spec's material and options.
//! The harness builds these from scenario files; the model never reads files.

use nalgebra::Vector3;

/// Geometry of the 3-RPS mechanism (spec §1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geometry {
    /// Platform radius r_p: distance from A to each S-joint centre, m. Prototype 0.250.
    pub rp_m: f64,
    /// Base radius r_b: distance from B to each R-joint centre, m. Prototype 0.314.
    pub rb_m: f64,
    /// Limb body length L, from the S-joint centre A_i to the rear end C_i, m. Prototype 1.150.
    pub limb_length_m: f64,
}

/// Outer and inner dimensions of the hollow rectangular limb section (spec §2). The width
/// lies along the revolute axis x_i, the height along y_i.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SectionDims {
    /// Outer width w1 (along x_i), m. Prototype 0.220.
    pub w1_m: f64,
    /// Inner width w2, m. Prototype 0.200.
    pub w2_m: f64,
    /// Outer height h1 (along y_i), m. Prototype 0.120.
    pub h1_m: f64,
    /// Inner height h2, m. Prototype 0.100.
    pub h2_m: f64,
}

/// Isotropic linear-elastic material of the limb bodies (an assumption: not in the paper).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    /// Young's modulus E, Pa. Default 210e9 (steel).
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio nu; the shear modulus is G = E / (2 (1 + nu)). Default 0.3.
    pub poisson_ratio: f64,
    /// Density rho, kg/m^3. Default 7850.
    pub density_kg_per_m3: f64,
}

impl Material {
    /// Shear modulus G = E / (2 (1 + nu)), Pa.
    pub fn shear_modulus_pa(&self) -> f64 {
        self.youngs_modulus_pa / (2.0 * (1.0 + self.poisson_ratio))
    }
}

/// Lumped translational masses on each limb's nodes (spec §3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LumpedMasses {
    /// S-joint mass m_s at node A_i, kg. Prototype 14.61.
    pub ms_kg: f64,
    /// R-joint mass m_r (closed frame and nut) at node B_i, kg. Prototype 92.91.
    pub mr_kg: f64,
    /// Servomotor mass m_c at the rear end C_i, kg. Not in the paper: default 0.
    pub mc_kg: f64,
}

/// The rigid moving platform (spec §5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlatformParams {
    /// Platform mass m_p with its centre at A, kg. Prototype 157.4.
    pub mass_kg: f64,
    /// Principal inertia (I_pu0, I_pv0, I_pw0) about A in the platform frame A-uvw, kg·m^2.
    /// Prototype (3.56, 3.76, 3.74).
    pub inertia_kg_m2: Vector3<f64>,
}

/// The S joint's three components, each a stiffness per limb-frame axis (x_i, y_i, z_i), N/m.
/// Each axis' joint stiffness is their series combination (spec §4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SJointParams {
    /// Short axis k_S1 (x, y, z), N/m. Prototype (31.4, 33.3, 436) N/um.
    pub short_axis_n_per_m: Vector3<f64>,
    /// Long axis k_S2 (x, y, z), N/m. Prototype (1219, 270, 588) N/um.
    pub long_axis_n_per_m: Vector3<f64>,
    /// Cross axis k_S3 (x, y, z), N/m. Prototype (4000, 1818, 2174) N/um.
    pub cross_axis_n_per_m: Vector3<f64>,
}

impl SJointParams {
    /// Series stiffness per limb-frame axis, 1/k = 1/k_S1 + 1/k_S2 + 1/k_S3, N/m.
    pub fn series_n_per_m(&self) -> Vector3<f64> {
        Vector3::from_fn(|a, _| {
            1.0 / (1.0 / self.short_axis_n_per_m[a]
                + 1.0 / self.long_axis_n_per_m[a]
                + 1.0 / self.cross_axis_n_per_m[a])
        })
    }
}

/// The R joint with its lead-screw assembly: springs from the ground to limb node B_i, in the
/// limb frame (spec §4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RJointParams {
    /// Translational k_r1 along (x_i, y_i, z_i), N/m. Prototype (380, 530, 1006) N/um.
    pub translational_n_per_m: Vector3<f64>,
    /// Rotational k_r2 about (x_i, y_i, z_i), N·m/rad. Prototype (22.9, 18.9, 55) N·m/urad.
    pub rotational_nm_per_rad: Vector3<f64>,
    /// Option: the joint is free about its own revolute axis x_i (k_r2x taken as 0, whatever
    /// `rotational_nm_per_rad.x` says). Default false: k_r2x as the Table lists it.
    pub free_about_revolute_axis: bool,
}

impl RJointParams {
    /// The rotational stiffness the model uses, with the free-axis option applied, N·m/rad.
    pub fn effective_rotational_nm_per_rad(&self) -> Vector3<f64> {
        let mut k = self.rotational_nm_per_rad;
        if self.free_about_revolute_axis {
            k.x = 0.0;
        }
        k
    }
}

/// Which beam theory the limb elements follow (spec §2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BeamTheory {
    /// The 12-DOF Euler-Bernoulli space-frame element with consistent mass (translational terms
    /// plus torsional rotary inertia; bending rotary inertia neglected). The default.
    EulerBernoulli,
    /// Timoshenko element: shear deformation and bending rotary inertia included.
    /// A coefficient left `None` takes the spec's default, which each implementation applies
    /// with its own code (the FE model: [`crate::section::SectionDims::default_shear_coefficients`]),
    /// so that a slip in the default rule cannot move both models together.
    Timoshenko {
        /// Shear coefficient kappa for shear force along x_i (shear area kappa A), dimensionless.
        shear_coefficient_x: Option<f64>,
        /// Shear coefficient kappa for shear force along y_i, dimensionless.
        shear_coefficient_y: Option<f64>,
    },
}

/// Discretisation of each limb body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshParams {
    /// Elements per limb, n >= 2 (so that A_i, B_i and C_i are distinct nodes). Default 10.
    pub elements_per_limb: usize,
    /// The element formulation. Default [`BeamTheory::EulerBernoulli`].
    pub beam_theory: BeamTheory,
}

/// Every parameter of the A3 head FE substructure model, SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct A3Params {
    /// Mechanism geometry.
    pub geometry: Geometry,
    /// Limb cross-section.
    pub section: SectionDims,
    /// Limb material.
    pub material: Material,
    /// Lumped masses on the limb nodes.
    pub masses: LumpedMasses,
    /// The rigid platform.
    pub platform: PlatformParams,
    /// S-joint springs.
    pub s_joint: SJointParams,
    /// R-joint springs.
    pub r_joint: RJointParams,
    /// Limb mesh and element formulation.
    pub mesh: MeshParams,
}

/// N/um to N/m.
pub const N_PER_UM: f64 = 1e6;
/// N·m/urad to N·m/rad.
pub const NM_PER_URAD: f64 = 1e6;

impl A3Params {
    /// The paper's prototype (its Table; spec §7), steel limbs, no motor mass, 10
    /// Euler-Bernoulli elements per limb, k_r2x as listed.
    pub fn prototype() -> Self {
        let mm = 1e-3;
        Self {
            geometry: Geometry {
                rp_m: 250.0 * mm,
                rb_m: 314.0 * mm,
                limb_length_m: 1150.0 * mm,
            },
            section: SectionDims {
                w1_m: 220.0 * mm,
                w2_m: 200.0 * mm,
                h1_m: 120.0 * mm,
                h2_m: 100.0 * mm,
            },
            material: Material {
                youngs_modulus_pa: 210e9,
                poisson_ratio: 0.3,
                density_kg_per_m3: 7850.0,
            },
            masses: LumpedMasses {
                ms_kg: 14.61,
                mr_kg: 92.91,
                mc_kg: 0.0,
            },
            platform: PlatformParams {
                mass_kg: 157.4,
                inertia_kg_m2: Vector3::new(3.56, 3.76, 3.74),
            },
            s_joint: SJointParams {
                short_axis_n_per_m: Vector3::new(31.4, 33.3, 436.0) * N_PER_UM,
                long_axis_n_per_m: Vector3::new(1219.0, 270.0, 588.0) * N_PER_UM,
                cross_axis_n_per_m: Vector3::new(4000.0, 1818.0, 2174.0) * N_PER_UM,
            },
            r_joint: RJointParams {
                translational_n_per_m: Vector3::new(380.0, 530.0, 1006.0) * N_PER_UM,
                rotational_nm_per_rad: Vector3::new(22.9, 18.9, 55.0) * NM_PER_URAD,
                free_about_revolute_axis: false,
            },
            mesh: MeshParams {
                elements_per_limb: 10,
                beam_theory: BeamTheory::EulerBernoulli,
            },
        }
    }
}
