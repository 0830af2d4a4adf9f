//! `covalid modes --json`: the FE model's modes at one pose.

use covalid_model::{Analysis, BeamTheory, modal::platform_kinetic_split};
use schemars::JsonSchema;
use serde::Serialize;

use crate::scenario::{PoseSpec, Scenario};

/// A pose with the quantities that follow from it (Eq. 3).
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct PoseReport {
    pub psi_deg: f64,
    pub theta_deg: f64,
    pub z_mm: f64,
    /// Third Euler angle, phi = -psi.
    pub phi_deg: f64,
    /// Parasitic motion of A.
    pub px_mm: f64,
    pub py_mm: f64,
    /// Work-plane coordinates theta (cos psi, sin psi).
    pub theta_x_deg: f64,
    pub theta_y_deg: f64,
}

/// Where each limb stands at the pose.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct LimbReport {
    pub limb: usize,
    /// Distance between the S- and R-joint centres.
    pub d_mm: f64,
    /// Elements between A_i and B_i (the rest run from B_i to C_i).
    pub elements_ab: usize,
}

/// Shares of a mode's peak kinetic energy.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct KineticShares {
    pub platform: f64,
    /// Limb bodies 1 to 3, each with its lumped joint and motor masses.
    pub limbs: [f64; 3],
    /// The platform's part split over translations of A along x, y, z (base frame) and
    /// rotations about its principal axes u, v, w: fractions of the platform's share.
    pub platform_split_xyz_uvw: [f64; 6],
}

/// Shares of a mode's strain energy.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct StrainShares {
    pub limb_bodies: [f64; 3],
    pub s_joints: [f64; 3],
    pub r_joints: [f64; 3],
}

/// One mode.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct ModeReport {
    /// 1-based, ascending frequency.
    pub mode: usize,
    pub frequency_hz: f64,
    /// Modal mass eta = phi^T M phi (Eq. 14), kg, with the shape scaled so that its largest
    /// translation (any limb node or the platform centre) is 1 m.
    pub modal_mass: f64,
    pub kinetic_energy_share: KineticShares,
    pub strain_energy_share: StrainShares,
}

/// `covalid modes --json`.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct ModesReport {
    /// The JSON layout's version ([`super::SCHEMA_VERSION`]).
    pub schema_version: u32,
    pub scenario: String,
    pub scenario_source: String,
    pub covalid_version: &'static str,
    pub pose: PoseReport,
    pub limbs: Vec<LimbReport>,
    pub dofs: usize,
    pub elements_per_limb: usize,
    pub beam_theory: String,
    pub r_joint_free_about_revolute_axis: bool,
    pub modal_mass_normalization: &'static str,
    /// Ascending.
    pub frequencies_hz: Vec<f64>,
    pub modes: Vec<ModeReport>,
}

/// Name a beam theory as scenario files do.
pub fn beam_theory_name(theory: &BeamTheory, section: &covalid_model::SectionDims) -> String {
    match theory {
        BeamTheory::EulerBernoulli => "euler-bernoulli".into(),
        BeamTheory::Timoshenko {
            shear_coefficient_x,
            shear_coefficient_y,
        } => {
            let (dx, dy) = section.default_shear_coefficients();
            let (kx, ky) = (
                shear_coefficient_x.unwrap_or(dx),
                shear_coefficient_y.unwrap_or(dy),
            );
            format!("timoshenko (kappa_x {kx:.4}, kappa_y {ky:.4})")
        }
    }
}

impl ModesReport {
    /// Build the report of one analysis.
    pub fn new(scenario: &Scenario, pose: &PoseSpec, analysis: &Analysis) -> Self {
        let a = &analysis.assembly;
        let g = &a.geometry;
        let (tx, ty) = g.pose.tilt_xy_rad();
        let modes = analysis
            .summaries
            .iter()
            .enumerate()
            .map(|(j, s)| {
                let e = &s.energy;
                ModeReport {
                    mode: j + 1,
                    frequency_hz: s.frequency_hz,
                    modal_mass: s.modal_mass_kg,
                    kinetic_energy_share: KineticShares {
                        platform: e.kinetic_platform,
                        limbs: e.kinetic_limb,
                        platform_split_xyz_uvw: platform_kinetic_split(a, &analysis.modes.shape(j)),
                    },
                    strain_energy_share: StrainShares {
                        limb_bodies: e.strain_limb_body,
                        s_joints: e.strain_s_joint,
                        r_joints: e.strain_r_joint,
                    },
                }
            })
            .collect();
        let params = &scenario.params;
        Self {
            schema_version: super::SCHEMA_VERSION,
            scenario: scenario.name.clone(),
            scenario_source: scenario.source.to_string(),
            covalid_version: env!("CARGO_PKG_VERSION"),
            pose: PoseReport {
                psi_deg: pose.psi_deg,
                theta_deg: pose.theta_deg,
                z_mm: pose.z_mm,
                phi_deg: g.phi_rad.to_degrees(),
                px_mm: g.p.x * 1e3,
                py_mm: g.p.y * 1e3,
                theta_x_deg: tx.to_degrees(),
                theta_y_deg: ty.to_degrees(),
            },
            limbs: (0..3)
                .map(|i| LimbReport {
                    limb: i + 1,
                    d_mm: g.limbs[i].d_m * 1e3,
                    elements_ab: a.meshes[i].elements_ab,
                })
                .collect(),
            dofs: a.dofs.len(),
            elements_per_limb: a.dofs.elements_per_limb,
            beam_theory: beam_theory_name(&params.mesh.beam_theory, &params.section),
            r_joint_free_about_revolute_axis: params.r_joint.free_about_revolute_axis,
            modal_mass_normalization: "shape scaled to a largest nodal translation of 1 m",
            frequencies_hz: analysis.modes.frequencies_hz.clone(),
            modes,
        }
    }
}
