//! Frequency sensitivities to design parameters (paper Eq. 15 with the spec's correction, §6):
//!
//! `df_j/dv = (phi_j^T dK/dv phi_j - (2 pi f_j)^2 phi_j^T dM/dv phi_j) / (8 pi^2 eta_j f_j)`.
//!
//! The matrix derivatives: **exact** where K or M is linear in the parameter, as the unit
//! matrix of that parameter assembled on its own DOFs (a joint spring component, through the
//! series rule's derivative (k/k_c)^2; a lumped mass; a carriage's or the platform's inertia;
//! the platform's mass; E, which scales every body stiffness; rho, every body mass); central
//! differences of the assembled matrices elsewhere (geometry, sections, nu, the platform's
//! centre of mass), with every through limb's A-B split held at its nominal value so that the
//! mesh does not change across the step. The eigen-derivative itself is Eq. 15, not a
//! difference of eigenvalues. It holds for simple eigenvalues only: a mode that is degenerate
//! with a neighbour has no derivative of its own, and is flagged.
//!
//! A parameter is one scalar of the machine ([`Parameter`]): of the platform, or of a set of
//! limbs that share the value (every limb of a symmetric machine, or one limb alone), so that
//! the derivative of a shared value is the sum over the limbs that take it.
//!
//! [`sensitivity_table`] is the whole job at one pose: the lowest modes, every parameter asked
//! for, and for a degenerate cluster of modes the derivative of the cluster's mean frequency,
//! which is well defined where each mode's own is not.

use std::ops::Range;

use covalid_machine::{BaseSide, Joint, Limb, Section, SpringSet};
use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, Vector3};

use crate::{
    ModelError,
    assembly::{Assembly, Component, LimbMesh, MatrixKind, assemble, assemble_with_split},
    joints,
    modal::{self, ModalParams, ModalSolution},
    params::{Params, Pose, base_joint, base_joint_mut},
};

/// A set of limbs, bit i for limb i (0-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct LimbSet(pub u64);

impl LimbSet {
    /// Limb `i` alone.
    pub fn one(i: usize) -> Self {
        Self(1 << i)
    }
    /// The first `n` limbs (every limb of an `n`-limb machine; `n` at most 64).
    pub fn first_n(n: usize) -> Self {
        Self(if n >= 64 { u64::MAX } else { (1 << n) - 1 })
    }
    /// Whether limb `i` is in the set.
    pub fn contains(self, i: usize) -> bool {
        self.0 >> i & 1 == 1
    }
    /// The limbs, ascending.
    pub fn iter(self) -> impl Iterator<Item = usize> {
        (0..64).filter(move |&i| self.contains(i))
    }
    /// The first limb (the one whose value is read).
    pub fn first(self) -> usize {
        self.0.trailing_zeros() as usize
    }
}

/// Which joint of a limb a scalar belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum JointRef {
    /// The base-side joint (fixed to the base, or on the carriage).
    Base,
    /// The platform joint.
    Platform,
    /// A rail limb's rail.
    Rail,
}

/// A scalar of the platform.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PlatformScalar {
    /// m_p, kg.
    Mass,
    /// Centre of mass along u, v, w, m.
    CentreOfMass(u8),
    /// Inertia about u, v, w, kg m^2.
    Inertia(u8),
    /// Off-diagonal entry uv, uw, vw, kg m^2.
    InertiaProduct(u8),
}

/// A scalar of a limb.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LimbScalar {
    /// Placement angle, rad.
    Angle,
    /// Body length L, m.
    Length,
    /// A section dimension or constant, in the section's own order: hollow box w1, w2, h1, h2;
    /// tube D, d; given A, I_x, I_y, J (then I_p when given).
    Section(u8),
    /// Young's modulus, Pa.
    YoungsModulus,
    /// Poisson's ratio.
    PoissonRatio,
    /// Density, kg/m^3.
    Density,
    /// A joint's centre along r, t, z of its placement frame (the rail's origin for
    /// [`JointRef::Rail`]), m.
    JointPoint {
        /// Which joint.
        joint: JointRef,
        /// 0, 1, 2: r, t, z.
        axis: u8,
    },
    /// One spring component's stiffness on one axis.
    Spring {
        /// Which joint.
        joint: JointRef,
        /// Rotational (about) or translational (along).
        rotational: bool,
        /// The component's index in its spring set.
        component: u8,
        /// 0, 1, 2: x, y, z.
        axis: u8,
    },
    /// A joint's own lumped mass, kg.
    JointMass(JointRef),
    /// A named station mass, kg, by the index of its name among every station mass name of
    /// the machine, sorted ([`station_mass_names`]), so that one index means one name in every
    /// limb: a limb that adds a mass of its own does not shift the shared ones.
    StationMass(u8),
    /// A rail limb's carriage mass, kg.
    CarriageMass,
    /// A carriage's principal inertia along the rail frame's x, y, z, kg m^2.
    CarriageInertia(u8),
}

/// A scalar design parameter of the machine, SI units.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Parameter {
    /// A scalar of the platform.
    Platform(PlatformScalar),
    /// A scalar every limb of the set has (the same value in each).
    Limbs {
        /// The limbs.
        limbs: LimbSet,
        /// The scalar.
        scalar: LimbScalar,
    },
}

fn spring_set(limb: &Limb, joint: JointRef, rotational: bool) -> Option<&SpringSet> {
    fn pick(j: &Joint, rotational: bool) -> &SpringSet {
        if rotational {
            &j.rotational
        } else {
            &j.translational
        }
    }
    match joint {
        JointRef::Base => Some(pick(base_joint(limb), rotational)),
        JointRef::Platform => Some(pick(&limb.platform_joint, rotational)),
        JointRef::Rail => match &limb.base {
            BaseSide::Rail { rail, .. } if rotational => Some(&rail.rotational),
            BaseSide::Rail { rail, .. } => Some(&rail.translational),
            BaseSide::Through { .. } => None,
        },
    }
}

fn section_slot(section: &mut Section, k: u8) -> Option<&mut f64> {
    match section {
        Section::HollowBox {
            w1_m,
            w2_m,
            h1_m,
            h2_m,
            ..
        } => [w1_m, w2_m, h1_m, h2_m].into_iter().nth(k as usize),
        Section::Tube {
            outer_diameter_m,
            inner_diameter_m,
            ..
        } => [outer_diameter_m, inner_diameter_m]
            .into_iter()
            .nth(k as usize),
        Section::Given {
            area_m2,
            ix_m4,
            iy_m4,
            torsion_m4,
            polar_m4,
            ..
        } => match k {
            0 => Some(area_m2),
            1 => Some(ix_m4),
            2 => Some(iy_m4),
            3 => Some(torsion_m4),
            4 => polar_m4.as_mut(),
            _ => None,
        },
    }
}

/// The spring set of `joint` in `limb`, translational or rotational; `None` for a rail on a
/// limb without one.
fn spring_set_mut(limb: &mut Limb, joint: JointRef, rotational: bool) -> Option<&mut SpringSet> {
    fn pick(j: &mut Joint, rotational: bool) -> &mut SpringSet {
        if rotational {
            &mut j.rotational
        } else {
            &mut j.translational
        }
    }
    match joint {
        JointRef::Base => Some(pick(base_joint_mut(limb), rotational)),
        JointRef::Platform => Some(pick(&mut limb.platform_joint, rotational)),
        JointRef::Rail => match &mut limb.base {
            BaseSide::Rail { rail, .. } => Some(if rotational {
                &mut rail.rotational
            } else {
                &mut rail.translational
            }),
            BaseSide::Through { .. } => None,
        },
    }
}

/// Every damper given as a ratio at a frequency replaced by its values per axis at today's
/// stiffness ([`joints::component_dampers`]): what a study that varies stiffness at fixed
/// dampers starts from (a ratio's dampers would follow the stiffness).
pub fn hold_dampers(machine: &mut covalid_machine::Machine) {
    for limb in &mut machine.limbs {
        let mut sets: Vec<&mut SpringSet> = Vec::new();
        match &mut limb.base {
            BaseSide::Through { joint, .. } => {
                sets.extend([&mut joint.translational, &mut joint.rotational]);
            }
            BaseSide::Rail { rail, joint, .. } => sets.extend([
                &mut rail.translational,
                &mut rail.rotational,
                &mut joint.translational,
                &mut joint.rotational,
            ]),
        }
        sets.extend([
            &mut limb.platform_joint.translational,
            &mut limb.platform_joint.rotational,
        ]);
        for set in sets {
            for c in &mut set.components {
                c.damping = covalid_machine::Dampers::PerAxis(joints::component_dampers(c));
            }
        }
    }
}

/// Every station mass name of the machine's limbs, sorted, each once: what
/// [`LimbScalar::StationMass`] indexes.
pub fn station_mass_names(machine: &covalid_machine::Machine) -> Vec<String> {
    let mut names: Vec<String> = machine
        .limbs
        .iter()
        .flat_map(|l| l.masses.iter().map(|m| m.name.clone()))
        .collect();
    names.sort_unstable();
    names.dedup();
    names
}

/// The station mass of `limb` that [`LimbScalar::StationMass`]`(k)` names, given the machine's
/// [`station_mass_names`].
fn station_mass<'a>(
    limb: &'a Limb,
    names: &[String],
    k: u8,
) -> Option<&'a covalid_machine::StationMass> {
    let name = names.get(k as usize)?;
    limb.masses.iter().find(|m| &m.name == name)
}

/// The slot of `scalar` in `limb`, if the limb has it; `names`: the machine's
/// [`station_mass_names`].
fn limb_slot<'a>(limb: &'a mut Limb, scalar: LimbScalar, names: &[String]) -> Option<&'a mut f64> {
    match scalar {
        LimbScalar::Angle => Some(&mut limb.angle_rad),
        LimbScalar::Length => Some(&mut limb.body.length_m),
        LimbScalar::Section(k) => section_slot(&mut limb.body.section, k),
        LimbScalar::YoungsModulus => Some(&mut limb.body.material.youngs_modulus_pa),
        LimbScalar::PoissonRatio => Some(&mut limb.body.material.poisson_ratio),
        LimbScalar::Density => Some(&mut limb.body.material.density_kg_per_m3),
        LimbScalar::JointPoint { joint, axis } => match joint {
            JointRef::Base => match &mut limb.base {
                BaseSide::Through { joint, .. } => Some(&mut joint.point_m[axis as usize]),
                BaseSide::Rail { .. } => None,
            },
            JointRef::Platform => Some(&mut limb.platform_joint.point_m[axis as usize]),
            JointRef::Rail => match &mut limb.base {
                BaseSide::Rail { rail, .. } => Some(&mut rail.origin_m[axis as usize]),
                BaseSide::Through { .. } => None,
            },
        },
        LimbScalar::Spring {
            joint,
            rotational,
            component,
            axis,
        } => spring_set_mut(limb, joint, rotational)?
            .components
            .get_mut(component as usize)?
            .stiffness
            .get_mut(axis as usize)?
            .as_mut(),
        LimbScalar::JointMass(joint) => match joint {
            JointRef::Base => Some(&mut base_joint_mut(limb).mass_kg),
            JointRef::Platform => Some(&mut limb.platform_joint.mass_kg),
            JointRef::Rail => None,
        },
        LimbScalar::StationMass(k) => {
            let name = names.get(k as usize)?;
            limb.masses
                .iter_mut()
                .find(|m| &m.name == name)
                .map(|m| &mut m.mass_kg)
        }
        LimbScalar::CarriageMass => match &mut limb.base {
            BaseSide::Rail { carriage, .. } => Some(&mut carriage.mass_kg),
            BaseSide::Through { .. } => None,
        },
        LimbScalar::CarriageInertia(a) => match &mut limb.base {
            BaseSide::Rail { carriage, .. } => Some(&mut carriage.inertia_kg_m2[a as usize]),
            BaseSide::Through { .. } => None,
        },
    }
}

impl Parameter {
    /// Every scalar of `params`' machine, each limb's on its own (`LimbSet::one`), in a stable
    /// order: the platform's, then limb by limb.
    pub fn all(params: &Params) -> Vec<Parameter> {
        let names = station_mass_names(&params.machine);
        let mut v: Vec<Parameter> = std::iter::once(PlatformScalar::Mass)
            .chain((0..3).map(PlatformScalar::CentreOfMass))
            .chain((0..3).map(PlatformScalar::Inertia))
            .chain((0..3).map(PlatformScalar::InertiaProduct))
            .map(Parameter::Platform)
            .collect();
        for (i, limb) in params.machine.limbs.iter().enumerate() {
            let limbs = LimbSet::one(i);
            let mut scalars = vec![LimbScalar::Angle, LimbScalar::Length];
            scalars.extend((0..5).map(LimbScalar::Section));
            scalars.extend([
                LimbScalar::YoungsModulus,
                LimbScalar::PoissonRatio,
                LimbScalar::Density,
            ]);
            for joint in [JointRef::Base, JointRef::Platform, JointRef::Rail] {
                scalars.extend((0..3).map(|axis| LimbScalar::JointPoint { joint, axis }));
                for rotational in [false, true] {
                    if let Some(set) = spring_set(limb, joint, rotational) {
                        for component in 0..set.components.len() as u8 {
                            scalars.extend((0..3).map(|axis| LimbScalar::Spring {
                                joint,
                                rotational,
                                component,
                                axis,
                            }));
                        }
                    }
                }
                scalars.push(LimbScalar::JointMass(joint));
            }
            scalars.extend(
                names
                    .iter()
                    .enumerate()
                    .filter(|(_, n)| limb.masses.iter().any(|m| &m.name == *n))
                    .map(|(k, _)| LimbScalar::StationMass(k as u8)),
            );
            scalars.push(LimbScalar::CarriageMass);
            scalars.extend((0..3).map(LimbScalar::CarriageInertia));
            let mut probe = params.clone();
            for scalar in scalars {
                let p = Parameter::Limbs { limbs, scalar };
                if p.slot(&mut probe).is_some() {
                    v.push(p);
                }
            }
        }
        v
    }

    fn slot(self, p: &mut Params) -> Option<&mut f64> {
        match self {
            Parameter::Platform(s) => {
                let pl = &mut p.machine.platform;
                Some(match s {
                    PlatformScalar::Mass => &mut pl.mass_kg,
                    PlatformScalar::CentreOfMass(a) => &mut pl.centre_of_mass_m[a as usize],
                    PlatformScalar::Inertia(a) => &mut pl.inertia_kg_m2[a as usize],
                    PlatformScalar::InertiaProduct(a) => &mut pl.inertia_products_kg_m2[a as usize],
                })
            }
            Parameter::Limbs { limbs, scalar } => {
                let names = station_mass_names(&p.machine);
                let limb = p.machine.limbs.get_mut(limbs.first())?;
                limb_slot(limb, scalar, &names)
            }
        }
    }

    /// Whether `params`' machine has this parameter (every limb of the set has the scalar).
    pub fn exists(self, params: &Params) -> bool {
        let mut probe = params.clone();
        let names = station_mass_names(&params.machine);
        match self {
            Parameter::Platform(_) => true,
            Parameter::Limbs { limbs, scalar } => limbs.iter().all(|i| {
                probe
                    .machine
                    .limbs
                    .get_mut(i)
                    .is_some_and(|l| limb_slot(l, scalar, &names).is_some())
            }),
        }
    }

    /// The parameter's value in `params`, SI units (the first limb's of a set); NaN where the
    /// machine does not have it.
    pub fn get(self, params: &Params) -> f64 {
        let mut copy = params.clone();
        self.slot(&mut copy).map_or(f64::NAN, |v| *v)
    }

    /// For a spring component's stiffness on one axis: multiply the viscous dampers beside
    /// that spring (the same component and axis, every limb of the set) by `factor`. Any
    /// other parameter has no damper of its own, and nothing changes.
    pub fn scale_damper(self, params: &mut Params, factor: f64) {
        let Parameter::Limbs {
            limbs,
            scalar:
                LimbScalar::Spring {
                    joint,
                    rotational,
                    component,
                    axis,
                },
        } = self
        else {
            return;
        };
        for i in limbs.iter() {
            if let Some(limb) = params.machine.limbs.get_mut(i)
                && let Some(set) = spring_set_mut(limb, joint, rotational)
                && let Some(c) = set.components.get_mut(component as usize)
            {
                // A ratio's dampers follow their stiffness: hold them at their present values
                // per axis, then scale the one asked for.
                let mut dampers = joints::component_dampers(c);
                if let Some(d) = dampers.get_mut(axis as usize) {
                    *d *= factor;
                }
                c.damping = covalid_machine::Dampers::PerAxis(dampers);
            }
        }
    }

    /// Set the parameter's value in `params` (every limb of the set), SI units.
    pub fn set(self, params: &mut Params, value: f64) {
        match self {
            Parameter::Platform(_) => {
                if let Some(slot) = self.slot(params) {
                    *slot = value;
                }
            }
            Parameter::Limbs { limbs, scalar } => {
                let names = station_mass_names(&params.machine);
                for i in limbs.iter() {
                    if let Some(limb) = params.machine.limbs.get_mut(i)
                        && let Some(slot) = limb_slot(limb, scalar, &names)
                    {
                        *slot = value;
                    }
                }
            }
        }
    }

    /// The SI unit of the parameter's value.
    pub fn unit(self, params: &Params) -> &'static str {
        match self {
            Parameter::Platform(PlatformScalar::Mass) => "kg",
            Parameter::Platform(PlatformScalar::CentreOfMass(_)) => "m",
            Parameter::Platform(_) => "kg m^2",
            Parameter::Limbs { limbs, scalar } => match scalar {
                LimbScalar::Angle => "rad",
                LimbScalar::Length | LimbScalar::JointPoint { .. } => "m",
                LimbScalar::Section(k) => match params
                    .machine
                    .limbs
                    .get(limbs.first())
                    .map(|l| l.body.section)
                {
                    Some(Section::Given { .. }) if k == 0 => "m^2",
                    Some(Section::Given { .. }) => "m^4",
                    _ => "m",
                },
                LimbScalar::YoungsModulus => "Pa",
                LimbScalar::PoissonRatio => "1",
                LimbScalar::Density => "kg/m^3",
                LimbScalar::Spring {
                    rotational: false, ..
                } => "N/m",
                LimbScalar::Spring {
                    rotational: true, ..
                } => "N m/rad",
                LimbScalar::JointMass(_)
                | LimbScalar::StationMass(_)
                | LimbScalar::CarriageMass => "kg",
                LimbScalar::CarriageInertia(_) => "kg m^2",
            },
        }
    }

    /// Whether K and M are linear in the parameter, so that its matrix derivatives are
    /// assembled exactly rather than by differences (see the module docs).
    pub fn is_linear(self) -> bool {
        matches!(
            self,
            Parameter::Platform(PlatformScalar::Mass)
                | Parameter::Platform(PlatformScalar::Inertia(_))
                | Parameter::Platform(PlatformScalar::InertiaProduct(_))
                | Parameter::Limbs {
                    scalar: LimbScalar::Spring { .. }
                        | LimbScalar::JointMass(_)
                        | LimbScalar::StationMass(_)
                        | LimbScalar::CarriageMass
                        | LimbScalar::CarriageInertia(_)
                        | LimbScalar::YoungsModulus
                        | LimbScalar::Density,
                    ..
                }
        )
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

/// The lumped-mass node of a mass parameter in limb `limb`'s own numbering, and its DOF
/// offset (0: translations, 3: rotations).
fn mass_node(limb: &Limb, mesh: &LimbMesh, scalar: LimbScalar, names: &[String]) -> Option<usize> {
    Some(match scalar {
        LimbScalar::JointMass(JointRef::Platform) => LimbMesh::A,
        LimbScalar::JointMass(JointRef::Base) => mesh.b(),
        LimbScalar::StationMass(k) => match station_mass(limb, names, k)?.station {
            covalid_machine::Station::Front => LimbMesh::A,
            covalid_machine::Station::BaseJoint => mesh.b(),
            covalid_machine::Station::Rear => mesh.c(),
        },
        LimbScalar::CarriageMass | LimbScalar::CarriageInertia(_) => mesh.carriage_node()?,
        _ => return None,
    })
}

/// dK/dv and dM/dv assembled exactly, for a parameter K and M are linear in.
fn exact_derivatives(
    params: &Params,
    nominal: &Assembly,
    parameter: Parameter,
) -> (BlockSum, BlockSum) {
    let (mut dk, mut dm) = (BlockSum::default(), BlockSum::default());
    let names = station_mass_names(&params.machine);
    let dofs = &nominal.dofs;
    let range = |first: usize, n: usize| (first..first + n).collect::<Vec<usize>>();
    match parameter {
        Parameter::Platform(s) => {
            let r = nominal.geometry.rotation;
            let mut block = Matrix6::zeros();
            match s {
                PlatformScalar::Mass => {
                    let c = (r * params.machine.platform.centre_of_mass_m).cross_matrix();
                    block
                        .fixed_view_mut::<3, 3>(0, 0)
                        .copy_from(&Matrix3::identity());
                    block.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-c));
                    block.fixed_view_mut::<3, 3>(3, 0).copy_from(&c);
                    block.fixed_view_mut::<3, 3>(3, 3).copy_from(&(-c * c));
                }
                PlatformScalar::Inertia(a) => {
                    let e = r.column(a as usize).into_owned();
                    block
                        .fixed_view_mut::<3, 3>(3, 3)
                        .copy_from(&(e * e.transpose()));
                }
                PlatformScalar::InertiaProduct(k) => {
                    let (i, j) = [(0, 1), (0, 2), (1, 2)][k as usize];
                    let (ei, ej) = (r.column(i).into_owned(), r.column(j).into_owned());
                    block
                        .fixed_view_mut::<3, 3>(3, 3)
                        .copy_from(&(ei * ej.transpose() + ej * ei.transpose()));
                }
                PlatformScalar::CentreOfMass(_) => unreachable!("not linear"),
            }
            dm.push(range(dofs.platform(), 6), &block);
        }
        Parameter::Limbs { limbs, scalar } => {
            for i in limbs.iter() {
                let limb = &params.machine.limbs[i];
                let lp = &nominal.geometry.limbs[i];
                let mesh = &nominal.meshes[i];
                let first = dofs.limb_first(i);
                match scalar {
                    LimbScalar::YoungsModulus | LimbScalar::Density => {
                        let (kind, value, target) = if scalar == LimbScalar::YoungsModulus {
                            (
                                MatrixKind::Stiffness,
                                limb.body.material.youngs_modulus_pa,
                                &mut dk,
                            )
                        } else {
                            (
                                MatrixKind::Mass,
                                limb.body.material.density_kg_per_m3,
                                &mut dm,
                            )
                        };
                        for c in nominal
                            .contributions
                            .iter()
                            .filter(|c| c.kind == kind && c.component == Component::LimbBody(i))
                        {
                            target.blocks.push((c.dofs.clone(), &c.matrix / value));
                        }
                    }
                    LimbScalar::Spring {
                        joint,
                        rotational,
                        component,
                        axis,
                    } => {
                        let Some(set) = spring_set(limb, joint, rotational) else {
                            continue;
                        };
                        let dks = joints::series_derivative(set, component as usize, axis as usize);
                        let unit = Vector3::ith(axis as usize, dks);
                        let zero = Vector3::zeros();
                        let (kt, kr) = if rotational {
                            (zero, unit)
                        } else {
                            (unit, zero)
                        };
                        match joint {
                            JointRef::Platform => {
                                let k = joints::relative_stiffness(
                                    &lp.frame,
                                    &kt,
                                    &lp.platform_rotation,
                                    &kr,
                                );
                                let block = joints::node_to_platform(&k, &lp.r);
                                let mut d = range(first, 6);
                                d.extend(dofs.platform()..dofs.platform() + 6);
                                dk.push(d, &block);
                            }
                            JointRef::Base => {
                                let k = joints::relative_stiffness(
                                    &lp.frame,
                                    &kt,
                                    &lp.base_rotation,
                                    &kr,
                                );
                                match limb.base {
                                    BaseSide::Through { .. } => {
                                        dk.push(range(first + 6 * mesh.b(), 6), &k)
                                    }
                                    BaseSide::Rail { .. } => dk.push(
                                        range(first + 6 * mesh.c(), 12),
                                        &joints::node_to_node(&k),
                                    ),
                                }
                            }
                            JointRef::Rail => {
                                let crate::kinematics::Station::Rail { frame, .. } = lp.station
                                else {
                                    continue;
                                };
                                let k = joints::relative_stiffness(&frame, &kt, &frame, &kr);
                                if let Some(node) = mesh.carriage_node() {
                                    dk.push(range(first + 6 * node, 6), &k);
                                }
                            }
                        }
                    }
                    LimbScalar::CarriageInertia(a) => {
                        let (crate::kinematics::Station::Rail { frame, .. }, Some(node)) =
                            (lp.station, mesh.carriage_node())
                        else {
                            continue;
                        };
                        let e = frame.column(a as usize).into_owned();
                        dm.push(range(first + 6 * node + 3, 3), &(e * e.transpose()));
                    }
                    _ => {
                        if let Some(node) = mass_node(limb, mesh, scalar, &names) {
                            dm.push(range(first + 6 * node, 3), &Matrix3::<f64>::identity());
                        }
                    }
                }
            }
        }
    }
    (dk, dm)
}

fn matrix_derivatives(
    params: &Params,
    pose: &Pose,
    nominal: &Assembly,
    parameter: Parameter,
) -> Result<(BlockSum, BlockSum), ModelError> {
    if parameter.is_linear() {
        return Ok(exact_derivatives(params, nominal, parameter));
    }
    let value = parameter.get(params);
    // Relative step 1e-6: truncation error O(h^2) ~ 1e-12 relative; the rounding of the
    // difference ~ eps / 1e-6 ~ 1e-10 relative, and the closure's own ~1e-14 m over the step
    // (the inverse position goes on to rounding). Absolute 1e-6 for a parameter at zero
    // (an angle, a coordinate).
    let h = if value == 0.0 {
        1e-6
    } else {
        1e-6 * value.abs()
    };
    let mut plus = params.clone();
    parameter.set(&mut plus, value + h);
    let mut minus = params.clone();
    parameter.set(&mut minus, value - h);
    // The mesh held at the nominal split: a node crossing a rounding of n d / L would make
    // the difference meaningless (issue 16).
    let splits: Vec<usize> = nominal.meshes.iter().map(|m| m.elements_ab).collect();
    let (ap, am) = (
        assemble_with_split(&plus, pose, Some(&splits))?,
        assemble_with_split(&minus, pose, Some(&splits))?,
    );
    let scale = 1.0 / (2.0 * h);
    let (mut dk, mut dm) = (BlockSum::default(), BlockSum::default());
    for (x, y) in ap.contributions.iter().zip(&am.contributions) {
        debug_assert!(
            x.kind == y.kind && x.dofs == y.dofs,
            "same mesh, same blocks"
        );
        let d = (&x.matrix - &y.matrix) * scale;
        if d.iter().all(|v| *v == 0.0) {
            continue;
        }
        let target = match x.kind {
            MatrixKind::Stiffness => &mut dk,
            MatrixKind::Mass => &mut dm,
            // Eq. 15 is of the undamped eigenproblem.
            MatrixKind::Damping => continue,
        };
        target.blocks.push((x.dofs.clone(), d));
    }
    Ok((dk, dm))
}

/// dK/dv and dM/dv of `parameter` at `pose` as dense matrices: exact where the model is
/// linear in it, central differences with the mesh split held otherwise (for tests that hold
/// the two against each other, and for callers that want the matrices).
pub fn matrix_derivative(
    params: &Params,
    pose: &Pose,
    parameter: Parameter,
    exact: bool,
) -> Result<(DMatrix<f64>, DMatrix<f64>), ModelError> {
    let nominal = assemble(params, pose)?;
    let (dk, dm) = if exact {
        if !parameter.is_linear() {
            return Err(ModelError::InvalidParameter {
                name: "parameter",
                value: f64::NAN,
                allowed: "a parameter K and M are linear in, for exact derivatives",
            });
        }
        exact_derivatives(params, &nominal, parameter)
    } else {
        // Force the differences, whatever the parameter.
        let value = parameter.get(params);
        let h = if value == 0.0 {
            1e-6
        } else {
            1e-6 * value.abs()
        };
        let splits: Vec<usize> = nominal.meshes.iter().map(|m| m.elements_ab).collect();
        let mut plus = params.clone();
        parameter.set(&mut plus, value + h);
        let mut minus = params.clone();
        parameter.set(&mut minus, value - h);
        let (ap, am) = (
            assemble_with_split(&plus, pose, Some(&splits))?,
            assemble_with_split(&minus, pose, Some(&splits))?,
        );
        return Ok((
            (ap.stiffness - am.stiffness) / (2.0 * h),
            (ap.mass - am.mass) / (2.0 * h),
        ));
    };
    let n = nominal.dofs.len();
    Ok((dk.dense(n), dm.dense(n)))
}

/// A matrix given as a sum of blocks on global DOFs (a matrix derivative: only the blocks a
/// parameter reaches).
#[derive(Debug, Clone, Default)]
struct BlockSum {
    blocks: Vec<(Vec<usize>, DMatrix<f64>)>,
}

impl BlockSum {
    fn push<const D: usize>(&mut self, dofs: Vec<usize>, block: &nalgebra::SMatrix<f64, D, D>) {
        self.blocks
            .push((dofs, DMatrix::from_iterator(D, D, block.iter().copied())));
    }

    fn dense(&self, n: usize) -> DMatrix<f64> {
        let mut out = DMatrix::zeros(n, n);
        for (dofs, m) in &self.blocks {
            for (a, &da) in dofs.iter().enumerate() {
                for (b, &db) in dofs.iter().enumerate() {
                    out[(da, db)] += m[(a, b)];
                }
            }
        }
        out
    }

    /// x^T A x.
    fn quadratic(&self, x: &nalgebra::DVectorView<'_, f64>) -> f64 {
        self.blocks
            .iter()
            .map(|(dofs, m)| {
                let local = DVector::from_iterator(dofs.len(), dofs.iter().map(|&d| x[d]));
                local.dot(&(m * &local))
            })
            .sum()
    }
}

/// Eq. 15 for one mode: df/dv, Hz per SI unit, of the mode with shape `phi` (any scaling)
/// and eigenvalue `lambda` = omega^2, given dK/dv and dM/dv.
///
/// Written as `q / (4 pi eta sqrt(lambda))` with `q = phi^T (dK - lambda dM) phi`: the same as
/// the module's form, since `8 pi^2 f = 4 pi sqrt(lambda)`.
fn eq15(
    phi: &DVector<f64>,
    lambda: f64,
    mass: &DMatrix<f64>,
    dk: &DMatrix<f64>,
    dm: &DMatrix<f64>,
) -> f64 {
    let eta = phi.dot(&(mass * phi));
    let q = phi.dot(&(dk * phi)) - lambda * phi.dot(&(dm * phi));
    q / (4.0 * std::f64::consts::PI * eta * lambda.sqrt())
}

/// Eq. 15 for every mode of `solution` (computed from `params` at `pose`) and every parameter
/// in `parameters`.
pub fn frequency_sensitivities(
    params: &Params,
    pose: &Pose,
    mass: &DMatrix<f64>,
    solution: &ModalSolution,
    parameters: &[Parameter],
) -> Result<Vec<Sensitivity>, ModelError> {
    // 4 pi eta_j sqrt(lambda_j) per mode, once: the parameters share it.
    let denominators: Vec<f64> = (0..solution.len())
        .map(|j| {
            let phi = solution.shapes.column(j);
            let eta = phi.dot(&(mass * phi));
            4.0 * std::f64::consts::PI * eta * solution.eigenvalues[j].sqrt()
        })
        .collect();
    let nominal = assemble(params, pose)?;
    parameters
        .iter()
        .map(|&parameter| {
            let (dk, dm) = matrix_derivatives(params, pose, &nominal, parameter)?;
            let dfreq_hz = (0..solution.len())
                .map(|j| {
                    let phi = solution.shapes.column(j);
                    let lambda = solution.eigenvalues[j];
                    (dk.quadratic(&phi) - lambda * dm.quadratic(&phi)) / denominators[j]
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

/// The derivative of the mean frequency of a cluster of modes, Hz per SI unit:
/// `d(mean_k f_k)/dv = mean_k phi_k^T (dK - lambda_k dM) phi_k / (4 pi eta_k sqrt(lambda_k))`,
/// the mean of Eq. 15 over the cluster's modes (`shapes` as columns, `eigenvalues` theirs).
///
/// Why it is well defined where each mode's own derivative is not: for an exactly degenerate
/// cluster (one lambda, M-orthonormal Phi over it) it is
/// `trace(Phi^T (dK - lambda dM) Phi) / (m 4 pi sqrt(lambda))`, and a trace does not change
/// when the basis of the cluster's eigenspace is rotated (Phi -> Phi Q, Q orthogonal), which
/// is exactly the freedom an eigensolver has there. The perturbed cluster's eigenvalues are
/// lambda + v mu_k + O(v^2) with mu_k the eigenvalues of `Phi^T (dK - lambda dM) Phi`, so their
/// mean moves by v trace(...) / m: differentiable, while each mode alone has only one-sided
/// derivatives (mu_k reorders as v changes sign). For a cluster of one mode it is Eq. 15.
pub fn cluster_mean_dfreq(
    shapes: &DMatrix<f64>,
    eigenvalues: &[f64],
    mass: &DMatrix<f64>,
    dk: &DMatrix<f64>,
    dm: &DMatrix<f64>,
) -> f64 {
    let m = eigenvalues.len();
    assert_eq!(shapes.ncols(), m, "one eigenvalue per shape column");
    let sum: f64 = (0..m)
        .map(|k| eq15(&shapes.column(k).into_owned(), eigenvalues[k], mass, dk, dm))
        .sum();
    sum / m as f64
}

/// The degenerate clusters of an ascending list of frequencies: maximal runs of neighbours
/// within [`DEGENERACY_TOLERANCE`] of each other (`f[j+1] - f[j] <= tol * f[j]`, the test
/// [`degenerate_modes`] applies to the lower mode of a pair), as 0-based index ranges that
/// cover every index in order; a simple mode is a range of one.
pub fn degenerate_clusters(frequencies_hz: &[f64]) -> Vec<Range<usize>> {
    let mut clusters: Vec<Range<usize>> = Vec::new();
    for j in 0..frequencies_hz.len() {
        match clusters.last_mut() {
            Some(last)
                if (frequencies_hz[j] - frequencies_hz[j - 1]).abs()
                    <= DEGENERACY_TOLERANCE * frequencies_hz[j - 1] =>
            {
                last.end = j + 1
            }
            _ => clusters.push(j..j + 1),
        }
    }
    clusters
}

/// The lowest modes at one pose and their sensitivities to a set of parameters: what
/// [`sensitivity_table`] returns. Per-mode vectors have one entry per mode, ascending.
#[derive(Debug, Clone, PartialEq)]
pub struct SensitivityTable {
    /// The lowest natural frequencies, Hz, ascending.
    pub frequencies_hz: Vec<f64>,
    /// Per mode: whether it belongs to a degenerate cluster (see [`degenerate_clusters`]);
    /// then Eq. 15 has no value of its own and the mode's entries in
    /// [`Self::sensitivities`] are the derivative of the cluster's mean frequency.
    pub degenerate: Vec<bool>,
    /// Per mode: the 0-based modes of its cluster (`j..j + 1` for a simple mode). A cluster may
    /// reach past the last mode asked for: its mean is over all of its modes.
    pub clusters: Vec<Range<usize>>,
    /// Per mode: the mean frequency of its cluster, Hz (the mode's own for a simple mode).
    pub cluster_mean_hz: Vec<f64>,
    /// Per parameter, in the order asked for: its value (SI) and, per mode, df_j/dv in Hz per
    /// SI unit ([`Parameter::unit`]); for a degenerate mode d(cluster mean f)/dv instead,
    /// the same for every mode of the cluster.
    pub sensitivities: Vec<Sensitivity>,
}

/// Eq. 15 at `pose` for the `modes` lowest modes (at most the model's DOFs) and each of
/// `parameters`, with degenerate clusters handled by [`cluster_mean_dfreq`].
///
/// Cost: one assembly and eigen-solution, then per parameter its unit matrix (linear ones) or
/// two assemblies (dK/dv and dM/dv by central differences, see the module docs). When the cluster of the last mode asked for
/// continues past it, more modes are solved until it closes.
///
/// Errors: those of [`assemble`] and [`modal::solve`] (an unreachable pose, a matrix that is
/// not positive definite); [`ModelError::InvalidParameter`] for `modes = 0`.
pub fn sensitivity_table(
    params: &Params,
    pose: &Pose,
    modes: usize,
    parameters: &[Parameter],
) -> Result<SensitivityTable, ModelError> {
    sensitivity_analysis(params, pose, modes, parameters).map(|(table, _, _)| table)
}

/// [`sensitivity_table`], with the assembly and the modal solution it was computed from (its
/// shapes, for a caller that also needs them: model updating pairs modes by shape).
pub fn sensitivity_analysis(
    params: &Params,
    pose: &Pose,
    modes: usize,
    parameters: &[Parameter],
) -> Result<(SensitivityTable, crate::Assembly, ModalSolution), ModelError> {
    if modes == 0 {
        return Err(ModelError::InvalidParameter {
            name: "modes",
            value: 0.0,
            allowed: "at least 1 mode",
        });
    }
    let assembly = assemble(params, pose)?;
    let dofs = assembly.dofs.len();
    let modes = modes.min(dofs);
    // One mode past the last asked for tells whether its cluster continues.
    let mut solved = (modes + 1).min(dofs);
    let (solution, all_clusters) = loop {
        let solution = modal::solve(
            &assembly.stiffness,
            &assembly.mass,
            &ModalParams { modes: solved },
        )?;
        let clusters = degenerate_clusters(&solution.frequencies_hz);
        let last_end = clusters.last().map_or(0, |c| c.end);
        let open = clusters
            .iter()
            .any(|c| c.contains(&(modes - 1)) && c.end == last_end);
        if !open || solved == dofs {
            break (solution, clusters);
        }
        solved = (2 * solved).min(dofs);
    };
    let clusters: Vec<Range<usize>> = (0..modes)
        .map(|j| {
            all_clusters
                .iter()
                .find(|c| c.contains(&j))
                .cloned()
                .unwrap_or(j..j + 1)
        })
        .collect();
    let f = &solution.frequencies_hz;
    let cluster_mean_hz = clusters
        .iter()
        .map(|c| f[c.clone()].iter().sum::<f64>() / c.len() as f64)
        .collect();
    // Eq. 15's modal masses, once a mode (they do not depend on the parameter).
    let etas: Vec<f64> = (0..solution.shapes.ncols())
        .map(|k| {
            let phi = solution.shapes.column(k);
            phi.dot(&(&assembly.mass * phi))
        })
        .collect();
    let sensitivities = parameters
        .iter()
        .map(|&parameter| {
            let (dk, dm) = matrix_derivatives(params, pose, &assembly, parameter)?;
            let mut dfreq_hz: Vec<f64> = Vec::with_capacity(modes);
            for (j, c) in clusters.iter().enumerate() {
                // A cluster's later modes repeat the value of its first.
                let value = match j.checked_sub(1).map(|i| &clusters[i]) {
                    Some(previous) if previous == c => dfreq_hz[j - 1],
                    _ => {
                        c.clone()
                            .map(|k| {
                                let phi = solution.shapes.column(k);
                                let lambda = solution.eigenvalues[k];
                                (dk.quadratic(&phi) - lambda * dm.quadratic(&phi))
                                    / (4.0 * std::f64::consts::PI * etas[k] * lambda.sqrt())
                            })
                            .sum::<f64>()
                            / c.len() as f64
                    }
                };
                dfreq_hz.push(value);
            }
            Ok(Sensitivity {
                parameter,
                value: parameter.get(params),
                dfreq_hz,
            })
        })
        .collect::<Result<Vec<_>, ModelError>>()?;
    let table = SensitivityTable {
        frequencies_hz: f[..modes].to_vec(),
        degenerate: clusters.iter().map(|c| c.len() > 1).collect(),
        clusters,
        cluster_mean_hz,
        sensitivities,
    };
    Ok((table, assembly, solution))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ModalParams, analyze};
    use nalgebra::{DVector, SymmetricEigen};

    /// Frequencies, Hz, ascending, of K phi = lambda M phi by M's Cholesky factor and
    /// nalgebra's symmetric eigensolver (independent of `modal::solve`).
    fn frequencies(k: &DMatrix<f64>, m: &DMatrix<f64>) -> Vec<f64> {
        let l = m.clone().cholesky().unwrap().l();
        let li = l.try_inverse().unwrap();
        let c = &li * k * li.transpose();
        let mut lambda: Vec<f64> = SymmetricEigen::new((&c + c.transpose()) * 0.5)
            .eigenvalues
            .iter()
            .copied()
            .collect();
        lambda.sort_by(f64::total_cmp);
        lambda
            .iter()
            .map(|l| l.sqrt() / (2.0 * std::f64::consts::PI))
            .collect()
    }

    /// The cluster-mean formula on a 3-DOF problem with an exact double eigenvalue:
    /// M = diag(2, 2, 1), K = diag(8, 8, 9), so lambda = 4, 4, 9, perturbed by a dK and dM that
    /// split the pair. Checks, for M-orthonormal bases of the pair's eigenspace rotated by any
    /// angle:
    /// 1. each mode's Eq. 15 value depends on the angle (so it means nothing alone: the test's
    ///    premise, which also shows the perturbation does split the pair);
    /// 2. `cluster_mean_dfreq` does not (trace invariance), and equals the closed form
    ///    trace(Phi^T (dK - 4 dM) Phi) / (2 * 4 pi sqrt(4)) = -0.125 / (8 pi);
    /// 3. it equals the central difference of the mean of the two lowest frequencies of
    ///    (K + h dK, M + h dM), solved independently, although f1 alone has a kink at h = 0
    ///    (its forward and backward differences disagree).
    #[test]
    fn cluster_mean_derivative_is_basis_free_and_matches_finite_differences() {
        let m = DMatrix::from_diagonal(&DVector::from_vec(vec![2.0, 2.0, 1.0]));
        let k = DMatrix::from_diagonal(&DVector::from_vec(vec![8.0, 8.0, 9.0]));
        let dk = DMatrix::from_row_slice(3, 3, &[1.0, 0.5, 0.2, 0.5, -0.3, 0.1, 0.2, 0.1, 0.7]);
        let dm = DMatrix::from_row_slice(3, 3, &[0.1, 0.05, 0.0, 0.05, 0.2, 0.03, 0.0, 0.03, 0.1]);
        let basis = |a: f64| {
            let s = 1.0 / 2f64.sqrt();
            DMatrix::from_row_slice(
                3,
                2,
                &[
                    a.cos() * s,
                    -a.sin() * s,
                    a.sin() * s,
                    a.cos() * s,
                    0.0,
                    0.0,
                ],
            )
        };
        let expected = -0.125 / (8.0 * std::f64::consts::PI);
        let mut per_mode_first = Vec::new();
        for a in [0.0, 0.3, 1.0, 2.5] {
            let phi = basis(a);
            // Rounding only: a handful of flops on O(1) numbers.
            assert!((phi.transpose() * &m * &phi - DMatrix::identity(2, 2)).norm() < 1e-14);
            let mean = cluster_mean_dfreq(&phi, &[4.0, 4.0], &m, &dk, &dm);
            // Rounding only (O(1) terms, ~1e-16 each).
            assert!(
                (mean - expected).abs() < 1e-14,
                "angle {a}: {mean} vs {expected}"
            );
            per_mode_first.push(eq15(&phi.column(0).into_owned(), 4.0, &m, &dk, &dm));
        }
        let spread = per_mode_first
            .iter()
            .fold(0.0f64, |s, x| s.max((x - per_mode_first[0]).abs()));
        // Mode-alone values are the diagonal of the rotated pair matrix
        // [[0.6, 0.3], [0.3, -1.1]] / 2 over 8 pi, so they range between its eigenvalues over
        // 8 pi, -0.0229 and +0.0130 Hz per unit; over these angles they spread by 0.0185, and a
        // basis-free value would spread by rounding only. 1e-3 separates the two.
        assert!(
            spread > 1e-3,
            "mode-alone values should depend on the basis"
        );

        // h = 1e-5: truncation O(h^2) times O(1) derivatives of this small problem (~1e-10),
        // rounding eps / h ~ 1e-11 (measured difference 2.8e-12); 1e-8 leaves room for both.
        let h = 1e-5;
        let at = |s: f64| frequencies(&(&k + &dk * s), &(&m + &dm * s));
        let (fp, f0, fm) = (at(h), at(0.0), at(-h));
        let fd_mean = ((fp[0] + fp[1]) - (fm[0] + fm[1])) / 2.0 / (2.0 * h);
        assert!((fd_mean - expected).abs() < 1e-8, "{fd_mean} vs {expected}");
        let forward = (fp[0] - f0[0]) / h;
        let backward = (f0[0] - fm[0]) / h;
        // The kink: the one-sided slopes are the two extremes, -0.0229 and +0.0130 Hz per unit
        // (apart by 0.036); 1e-3 is far inside that and far above their O(h) error.
        assert!((forward - backward).abs() > 1e-3, "{forward} {backward}");
    }

    /// `sensitivity_table` on the model at a three-fold symmetric state (home pose, Ipv0 set to
    /// Ipu0, so modes 1 and 2 are an exact pair; see tests/sensitivity_fd.rs): asked for one
    /// mode, it still finds the pair (cluster 0..2 reaches past the mode asked for) and
    /// reports the derivative of (f1 + f2) / 2; asked for two, both modes carry that value.
    /// Checked against the central difference of (f1 + f2) / 2 re-solved at v +- h, h = 1e-4 v,
    /// in S = (v / f) df/dv, with the tolerance of tests/sensitivity_fd.rs (1e-6 in S: its
    /// error budget, truncation <= 3.3e-7, rounding ~1e-9 and Eq. 15's own ~5e-8, applies as
    /// is). Rb keeps the symmetry; Ipu0 breaks it (the pair splits linearly, the mean does
    /// not kink).
    #[test]
    fn table_reports_the_pair_mean_at_a_symmetric_pose() {
        let mut p = Params::prototype();
        p.machine.platform.inertia_kg_m2.y = p.machine.platform.inertia_kg_m2.x;
        let home = crate::params::pose_deg_mm(0.0, 0.0, 775.0);
        let all_limbs = LimbSet(0b111);
        let rb = Parameter::Limbs {
            limbs: all_limbs,
            scalar: LimbScalar::JointPoint {
                joint: JointRef::Base,
                axis: 0,
            },
        };
        let parameters = [rb, Parameter::Platform(PlatformScalar::Inertia(0))];
        let one = sensitivity_table(&p, &home, 1, &parameters).unwrap();
        assert_eq!(one.clusters, vec![0..2]);
        assert_eq!(one.degenerate, vec![true]);
        let two = sensitivity_table(&p, &home, 2, &parameters).unwrap();
        assert_eq!(two.degenerate, vec![true, true]);
        let mean_f = |q: &Params| {
            let f = analyze(q, &home, &ModalParams { modes: 2 })
                .unwrap()
                .modes
                .frequencies_hz;
            (f[0] + f[1]) / 2.0
        };
        let f0 = mean_f(&p);
        assert!((one.cluster_mean_hz[0] - f0).abs() < 1e-12 * f0);
        for (s1, s2) in one.sensitivities.iter().zip(&two.sensitivities) {
            assert_eq!(s1.dfreq_hz[0], s2.dfreq_hz[0]);
            assert_eq!(s2.dfreq_hz[0], s2.dfreq_hz[1]);
            let v = s1.value;
            let h = 1e-4 * v;
            let (mut plus, mut minus) = (p.clone(), p.clone());
            s1.parameter.set(&mut plus, v + h);
            s1.parameter.set(&mut minus, v - h);
            let fd = (mean_f(&plus) - mean_f(&minus)) / (2.0 * h);
            let (s_fd, s_15) = (fd * v / f0, s1.dfreq_hz[0] * v / f0);
            assert!(
                (s_fd - s_15).abs() < 1e-6,
                "{:?}: S(table) {s_15:e}, S(FD) {s_fd:e}",
                s1.parameter
            );
        }
    }

    #[test]
    fn clusters_are_maximal_runs_of_close_neighbours() {
        let f = [10.0, 10.0 + 1e-6, 11.0, 12.0, 12.0, 12.0 + 1e-7, 13.0];
        assert_eq!(degenerate_clusters(&f), vec![0..2, 2..3, 3..6, 6..7]);
        assert!(degenerate_clusters(&[]).is_empty());
    }

    /// `scale_damper` multiplies the dampers beside one spring component's axis in every limb
    /// of the set and touches nothing else (the other axes and components, the stiffness, the
    /// limbs outside the set); a parameter that is not a spring has no damper and changes
    /// nothing. Exact: one multiplication, compared with `==`.
    #[test]
    fn scale_damper_scales_the_springs_own_dampers_only() {
        let mut base = Params::prototype();
        for (i, limb) in base.machine.limbs.iter_mut().enumerate() {
            for (c, comp) in limb
                .platform_joint
                .translational
                .components
                .iter_mut()
                .enumerate()
            {
                comp.damping =
                    covalid_machine::Dampers::PerAxis([1.0 + i as f64, 10.0 + c as f64, 100.0]);
            }
        }
        let spring = Parameter::Limbs {
            limbs: LimbSet(0b011),
            scalar: LimbScalar::Spring {
                joint: JointRef::Platform,
                rotational: false,
                component: 0,
                axis: 1,
            },
        };
        let mut p = base.clone();
        spring.scale_damper(&mut p, 3.0);
        for (i, (after, before)) in p.machine.limbs.iter().zip(&base.machine.limbs).enumerate() {
            let (a, b) = (
                &after.platform_joint.translational,
                &before.platform_joint.translational,
            );
            for (c, (ca, cb)) in a.components.iter().zip(&b.components).enumerate() {
                assert_eq!(ca.stiffness, cb.stiffness);
                for axis in 0..3 {
                    let factor = if i < 2 && c == 0 && axis == 1 {
                        3.0
                    } else {
                        1.0
                    };
                    assert_eq!(
                        joints::component_dampers(ca)[axis],
                        joints::component_dampers(cb)[axis] * factor,
                        "{i} {c} {axis}"
                    );
                }
            }
        }
        let mut q = base.clone();
        Parameter::Limbs {
            limbs: LimbSet(0b111),
            scalar: LimbScalar::Length,
        }
        .scale_damper(&mut q, 3.0);
        assert_eq!(q.machine, base.machine);
    }
}
