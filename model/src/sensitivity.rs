//! Frequency sensitivities to design parameters (paper Eq. 15 with the spec's correction, §6):
//!
//! `df_j/dv = (phi_j^T dK/dv phi_j - (2 pi f_j)^2 phi_j^T dM/dv phi_j) / (8 pi^2 eta_j f_j)`.
//!
//! The matrix derivatives dK/dv and dM/dv are central differences of the assembled matrices
//! (the semi-analytic method): exact to rounding for the parameters K and M are linear in (E,
//! rho, the masses, the R-joint springs), O(h^2) for the rest. The eigen-derivative itself is
//! Eq. 15, not a difference of eigenvalues. It holds for simple eigenvalues only: a mode that
//! is degenerate with a neighbour has no derivative of its own, and is flagged.

use nalgebra::DMatrix;

use crate::{
    ModelError, assembly::assemble, kinematics::Pose, modal::ModalSolution, params::A3Params,
};

/// A scalar design parameter of [`A3Params`], in SI units.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[allow(missing_docs)]
pub enum Parameter {
    Rp,
    Rb,
    LimbLength,
    W1,
    W2,
    H1,
    H2,
    YoungsModulus,
    PoissonRatio,
    Density,
    Ms,
    Mr,
    Mc,
    PlatformMass,
    Ipu0,
    Ipv0,
    Ipw0,
    /// S-joint component `component` (0 short, 1 long, 2 cross axis) along limb axis `axis`.
    SJoint {
        component: u8,
        axis: u8,
    },
    /// R-joint translational k_r1 along `axis`.
    RJointTranslational {
        axis: u8,
    },
    /// R-joint rotational k_r2 about `axis`.
    RJointRotational {
        axis: u8,
    },
}

impl Parameter {
    /// Every scalar parameter, in a stable order.
    pub fn all() -> Vec<Parameter> {
        use Parameter::*;
        let mut v = vec![
            Rp,
            Rb,
            LimbLength,
            W1,
            W2,
            H1,
            H2,
            YoungsModulus,
            PoissonRatio,
            Density,
            Ms,
            Mr,
            Mc,
            PlatformMass,
            Ipu0,
            Ipv0,
            Ipw0,
        ];
        for component in 0..3 {
            for axis in 0..3 {
                v.push(SJoint { component, axis });
            }
        }
        v.extend((0..3).map(|axis| RJointTranslational { axis }));
        v.extend((0..3).map(|axis| RJointRotational { axis }));
        v
    }

    /// A dotted name, as the scenario file's sections say it, e.g. `s_joint.short_axis.x`.
    pub fn name(self) -> String {
        use Parameter::*;
        let axis = |a: u8| ["x", "y", "z"][a as usize];
        match self {
            Rp => "geometry.rp".into(),
            Rb => "geometry.rb".into(),
            LimbLength => "geometry.limb_length".into(),
            W1 => "section.w1".into(),
            W2 => "section.w2".into(),
            H1 => "section.h1".into(),
            H2 => "section.h2".into(),
            YoungsModulus => "material.youngs_modulus".into(),
            PoissonRatio => "material.poisson_ratio".into(),
            Density => "material.density".into(),
            Ms => "masses.ms".into(),
            Mr => "masses.mr".into(),
            Mc => "masses.mc".into(),
            PlatformMass => "platform.mass".into(),
            Ipu0 => "platform.ipu0".into(),
            Ipv0 => "platform.ipv0".into(),
            Ipw0 => "platform.ipw0".into(),
            SJoint { component, axis: a } => format!(
                "s_joint.{}_axis.{}",
                ["short", "long", "cross"][component as usize],
                axis(a)
            ),
            RJointTranslational { axis: a } => format!("r_joint.translational.{}", axis(a)),
            RJointRotational { axis: a } => format!("r_joint.rotational.{}", axis(a)),
        }
    }

    /// The SI unit of the parameter's value.
    pub fn unit(self) -> &'static str {
        use Parameter::*;
        match self {
            Rp | Rb | LimbLength | W1 | W2 | H1 | H2 => "m",
            YoungsModulus => "Pa",
            PoissonRatio => "1",
            Density => "kg/m^3",
            Ms | Mr | Mc | PlatformMass => "kg",
            Ipu0 | Ipv0 | Ipw0 => "kg m^2",
            SJoint { .. } | RJointTranslational { .. } => "N/m",
            RJointRotational { .. } => "N m/rad",
        }
    }

    fn slot(self, p: &mut A3Params) -> &mut f64 {
        use Parameter::*;
        match self {
            Rp => &mut p.geometry.rp_m,
            Rb => &mut p.geometry.rb_m,
            LimbLength => &mut p.geometry.limb_length_m,
            W1 => &mut p.section.w1_m,
            W2 => &mut p.section.w2_m,
            H1 => &mut p.section.h1_m,
            H2 => &mut p.section.h2_m,
            YoungsModulus => &mut p.material.youngs_modulus_pa,
            PoissonRatio => &mut p.material.poisson_ratio,
            Density => &mut p.material.density_kg_per_m3,
            Ms => &mut p.masses.ms_kg,
            Mr => &mut p.masses.mr_kg,
            Mc => &mut p.masses.mc_kg,
            PlatformMass => &mut p.platform.mass_kg,
            Ipu0 => &mut p.platform.inertia_kg_m2.x,
            Ipv0 => &mut p.platform.inertia_kg_m2.y,
            Ipw0 => &mut p.platform.inertia_kg_m2.z,
            SJoint { component: 0, axis } => &mut p.s_joint.short_axis_n_per_m[axis as usize],
            SJoint { component: 1, axis } => &mut p.s_joint.long_axis_n_per_m[axis as usize],
            SJoint { axis, .. } => &mut p.s_joint.cross_axis_n_per_m[axis as usize],
            RJointTranslational { axis } => &mut p.r_joint.translational_n_per_m[axis as usize],
            RJointRotational { axis } => &mut p.r_joint.rotational_nm_per_rad[axis as usize],
        }
    }

    /// The parameter's value in `params`, SI units.
    pub fn get(self, params: &A3Params) -> f64 {
        let mut copy = *params;
        *self.slot(&mut copy)
    }

    /// Set the parameter's value in `params`, SI units.
    pub fn set(self, params: &mut A3Params, value: f64) {
        *self.slot(params) = value;
    }
}

/// The derivatives of the lowest frequencies with respect to one parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct Sensitivity {
    /// The parameter.
    pub parameter: Parameter,
    /// Its value, SI units.
    pub value: f64,
    /// df_j/dv for each mode j of the solution, Hz per SI unit of the parameter.
    pub dfreq_hz: Vec<f64>,
}

/// Relative gap below which two neighbouring frequencies are treated as one degenerate pair,
/// for which Eq. 15 gives no derivative of each mode alone. 1e-6: far above the eigensolver's
/// rounding (about 1e-12 relative here), far below any physical splitting the model produces
/// away from a symmetric pose.
pub const DEGENERACY_TOLERANCE: f64 = 1e-6;

/// For each mode, whether it is degenerate with a neighbour (Eq. 15 does not apply).
pub fn degenerate_modes(solution: &ModalSolution) -> Vec<bool> {
    let f = &solution.frequencies_hz;
    (0..f.len())
        .map(|j| {
            let close = |k: usize| (f[k] - f[j]).abs() <= DEGENERACY_TOLERANCE * f[j];
            (j > 0 && close(j - 1)) || (j + 1 < f.len() && close(j + 1))
        })
        .collect()
}

fn matrix_derivatives(
    params: &A3Params,
    pose: &Pose,
    parameter: Parameter,
) -> Result<(DMatrix<f64>, DMatrix<f64>), ModelError> {
    let value = parameter.get(params);
    // Relative step 1e-6: truncation error O(h^2) ~ 1e-12 relative; the rounding of the
    // difference ~ eps / 1e-6 ~ 1e-10 relative. Absolute 1e-6 for a parameter at zero (m_c).
    let h = if value == 0.0 {
        1e-6
    } else {
        1e-6 * value.abs()
    };
    let mut plus = *params;
    parameter.set(&mut plus, value + h);
    let mut minus = *params;
    parameter.set(&mut minus, value - h);
    let (ap, am) = (assemble(&plus, pose)?, assemble(&minus, pose)?);
    let scale = 1.0 / (2.0 * h);
    Ok((
        (ap.stiffness - am.stiffness) * scale,
        (ap.mass - am.mass) * scale,
    ))
}

/// Eq. 15 for every mode of `solution` (computed from `params` at `pose`) and every parameter
/// in `parameters`.
pub fn frequency_sensitivities(
    params: &A3Params,
    pose: &Pose,
    mass: &DMatrix<f64>,
    solution: &ModalSolution,
    parameters: &[Parameter],
) -> Result<Vec<Sensitivity>, ModelError> {
    let two_pi = 2.0 * std::f64::consts::PI;
    parameters
        .iter()
        .map(|&parameter| {
            let (dk, dm) = matrix_derivatives(params, pose, parameter)?;
            let dfreq_hz = (0..solution.len())
                .map(|j| {
                    let phi = solution.shape(j);
                    let f = solution.frequencies_hz[j];
                    let eta = phi.dot(&(mass * &phi));
                    let omega2 = (two_pi * f).powi(2);
                    (phi.dot(&(&dk * &phi)) - omega2 * phi.dot(&(&dm * &phi)))
                        / (2.0 * two_pi * two_pi * eta * f)
                })
                .collect();
            Ok(Sensitivity {
                parameter,
                value: parameter.get(params),
                dfreq_hz,
            })
        })
        .collect()
}
