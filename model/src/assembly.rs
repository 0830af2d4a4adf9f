//! Assembly of the global mass and stiffness matrices by the compatibility conditions
//! (paper §3.3 to §3.4, Eqs. 8 to 13; docs/machine-spec.md §7 and §8).
//!
//! Global DOF order: limb 1's body nodes from A_i to C_i (and, on a rail, its carriage), limb
//! 2, ..., then the platform; every node carries 3 translations then 3 rotations, the platform
//! the displacement of A then its small rotation, all in the base frame B-xyz. For the A3
//! (three through limbs, n elements each) that is `18 n + 24` DOFs (spec §6).

use covalid_machine::{BaseSide, Limb, Station};
use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, SMatrix, Vector3};

use crate::{
    ModelError,
    beam::{self, BeamSection},
    joints,
    kinematics::{self, LimbPose, PoseGeometry},
    params::{BeamTheory, MeshParams, Params, Pose},
    platform, section,
};

/// Which physical part of the machine a matrix contribution belongs to. Limbs are 0-based.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Component {
    /// The rigid platform's mass.
    Platform,
    /// A limb body's beam elements (mass and stiffness).
    LimbBody(usize),
    /// The lumped masses of a limb: its joints', its stations', its carriage.
    LimbMasses(usize),
    /// A limb's platform joint springs.
    PlatformJoint(usize),
    /// A limb's base joint springs (fixed to the base, or on its carriage).
    BaseJoint(usize),
    /// A rail limb's rail springs (ground to carriage).
    Rail(usize),
}

/// Whether a contribution adds to M or to K.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MatrixKind {
    /// The global mass matrix M.
    Mass,
    /// The global stiffness matrix K.
    Stiffness,
    /// The global damping matrix C.
    Damping,
}

/// One element-level matrix and the global DOFs it acts on. The global matrices are the sum
/// of these; energy shares per component come from them.
#[derive(Debug, Clone, PartialEq)]
pub struct Contribution {
    /// The part of the machine it models.
    pub component: Component,
    /// M or K.
    pub kind: MatrixKind,
    /// Global DOF indices, in the order of the rows of `matrix`.
    pub dofs: Vec<usize>,
    /// Symmetric block, shape (dofs.len(), dofs.len()), SI units.
    pub matrix: DMatrix<f64>,
}

impl Contribution {
    /// `x^T A x` over this contribution's DOFs of a global vector `x` (twice the energy).
    pub fn quadratic_form(&self, x: &DVector<f64>) -> f64 {
        let local = DVector::from_iterator(self.dofs.len(), self.dofs.iter().map(|&d| x[d]));
        local.dot(&(&self.matrix * &local))
    }
}

/// Where a limb's nodes lie along the limb body (§8).
#[derive(Debug, Clone, PartialEq)]
pub struct LimbMesh {
    /// The node at the base-side station: B_i (through, `clamp(round(n d_i / L), 1, n - 1)`)
    /// or C_i (rail: n).
    pub elements_ab: usize,
    /// Arc length of every body node from A_i towards C_i, m; `n + 1` values, 0 first, L last.
    pub node_arc_m: Vec<f64>,
    /// Body node positions in the base frame, m.
    pub node_positions_m: Vec<Vector3<f64>>,
    /// Whether a carriage node follows the body's nodes (a rail limb).
    pub carriage: bool,
}

impl LimbMesh {
    /// Index of node A_i (always 0).
    pub const A: usize = 0;
    /// Index of the base-side station's node (B_i; C_i on a rail).
    pub fn b(&self) -> usize {
        self.elements_ab
    }
    /// Index of node C_i, the rear end.
    pub fn c(&self) -> usize {
        self.node_arc_m.len() - 1
    }
    /// Index of the carriage's node, if any.
    pub fn carriage_node(&self) -> Option<usize> {
        self.carriage.then_some(self.node_arc_m.len())
    }
}

/// The global DOF numbering: n elements per limb body, and which limbs carry a carriage node.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DofMap {
    /// Elements per limb body, n.
    pub elements_per_limb: usize,
    /// Number of limbs.
    pub limbs: usize,
    /// Bit i set: limb i has a carriage node after its body's nodes.
    pub carriages: u64,
}

impl DofMap {
    /// The numbering of `machine` with `n` elements per limb body.
    pub fn new(machine: &covalid_machine::Machine, n: usize) -> Self {
        let carriages = machine
            .limbs
            .iter()
            .enumerate()
            .filter(|(_, l)| matches!(l.base, BaseSide::Rail { .. }))
            .fold(0u64, |m, (i, _)| m | (1 << i));
        Self {
            elements_per_limb: n,
            limbs: machine.limbs.len(),
            carriages,
        }
    }
    /// Total number of DOFs.
    pub fn len(&self) -> usize {
        self.platform() + 6
    }
    /// Never empty (there is always the platform); present for clippy's `len` rule.
    pub fn is_empty(&self) -> bool {
        false
    }
    /// Nodes of limb `limb`: its body's n + 1 and its carriage.
    pub fn limb_nodes(&self, limb: usize) -> usize {
        self.elements_per_limb + 1 + usize::from(self.carriages >> limb & 1 == 1)
    }
    /// DOFs of limb `limb`.
    pub fn limb_len(&self, limb: usize) -> usize {
        6 * self.limb_nodes(limb)
    }
    /// First DOF of limb `limb`.
    pub fn limb_first(&self, limb: usize) -> usize {
        (0..limb).map(|l| self.limb_len(l)).sum()
    }
    /// First DOF of node `node` of limb `limb` (both 0-based); translations then rotations.
    pub fn node(&self, limb: usize, node: usize) -> usize {
        self.limb_first(limb) + 6 * node
    }
    /// First DOF of the platform (the displacement of A, then its rotation).
    pub fn platform(&self) -> usize {
        self.limb_first(self.limbs)
    }
}

/// The assembled model at one pose.
#[derive(Debug, Clone)]
pub struct Assembly {
    /// Inverse position at the pose.
    pub geometry: PoseGeometry,
    /// The DOF numbering.
    pub dofs: DofMap,
    /// The limb meshes.
    pub meshes: Vec<LimbMesh>,
    /// Global mass matrix M, kg and kg·m^2 (Eq. 13).
    pub mass: DMatrix<f64>,
    /// Global stiffness matrix K, N/m, N, N·m/rad (Eq. 13).
    pub stiffness: DMatrix<f64>,
    /// Global viscous damping matrix C, N·s/m, N·s, N·m·s/rad: the joints' dampers beside
    /// their springs and each body's beta K, assembled as K is (docs/machine-spec.md §7).
    pub damping: DMatrix<f64>,
    /// The element-level pieces that sum to `mass`, `stiffness` and `damping`.
    pub contributions: Vec<Contribution>,
}

/// The element frame's rows (e1 along the limb from A_i towards C_i, e2 = x_i, e3 = e1 x e2 =
/// -y_i) of a limb at a pose.
pub(crate) fn element_frame(lp: &LimbPose) -> Matrix3<f64> {
    let e1 = -lp.s();
    let e2 = lp.x_axis();
    Matrix3::from_rows(&[e1.transpose(), e2.transpose(), e1.cross(&e2).transpose()])
}

impl Assembly {
    /// The translation (base frame) of the limb point at arc length `arc_m` from A_i under the
    /// global DOF vector `phi`, interpolated within its element by the element's own shape
    /// functions ([`beam::interpolate_translation`]). Arcs outside [0, L] take the nearer end.
    pub fn limb_point_translation(
        &self,
        phi: &nalgebra::DVectorView<'_, f64>,
        limb: usize,
        arc_m: f64,
    ) -> Vector3<f64> {
        let arcs = &self.meshes[limb].node_arc_m;
        let n = arcs.len() - 1;
        let e = (0..n).find(|&e| arc_m <= arcs[e + 1]).unwrap_or(n - 1);
        let l = arcs[e + 1] - arcs[e];
        let xi = ((arc_m - arcs[e]) / l).clamp(0.0, 1.0);
        let lambda = element_frame(&self.geometry.limbs[limb]);
        let mut local = [0.0; 12];
        for node in 0..2 {
            let first = self.dofs.node(limb, e + node);
            for (block, offset) in [(0, 0), (1, 3)] {
                let g = Vector3::new(
                    phi[first + offset],
                    phi[first + offset + 1],
                    phi[first + offset + 2],
                );
                let v = lambda * g;
                for c in 0..3 {
                    local[6 * node + 3 * block + c] = v[c];
                }
            }
        }
        lambda.transpose() * beam::interpolate_translation(&local, l, xi)
    }

    /// The small rotation (base frame) of the limb cross-section at arc length `arc_m` under
    /// `phi`: the element's nodal rotations interpolated linearly (what a sensor mounted off
    /// the limb's axis turns with; exact at the nodes).
    pub fn limb_point_rotation(
        &self,
        phi: &nalgebra::DVectorView<'_, f64>,
        limb: usize,
        arc_m: f64,
    ) -> Vector3<f64> {
        let arcs = &self.meshes[limb].node_arc_m;
        let n = arcs.len() - 1;
        let e = (0..n).find(|&e| arc_m <= arcs[e + 1]).unwrap_or(n - 1);
        let xi = ((arc_m - arcs[e]) / (arcs[e + 1] - arcs[e])).clamp(0.0, 1.0);
        let at = |node: usize| {
            let first = self.dofs.node(limb, node) + 3;
            Vector3::new(phi[first], phi[first + 1], phi[first + 2])
        };
        at(e) * (1.0 - xi) + at(e + 1) * xi
    }
}

/// The element section of a limb body in the element frame (e1 along the limb from A_i
/// towards C_i, e2 = x_i, e3 = e1 x e2 = -y_i).
pub(crate) fn limb_beam_section(limb: &Limb, theory: BeamTheory) -> BeamSection {
    let body = &limb.body;
    let props = section::properties(&body.section);
    let shear_coefficients = match theory {
        BeamTheory::EulerBernoulli => None,
        // A section without coefficients under Timoshenko is refused by the harness; the
        // model's own guard is [`check_params`].
        BeamTheory::Timoshenko => section::shear_coefficients(&body.section),
    };
    let m = &body.material;
    BeamSection {
        youngs_modulus_pa: m.youngs_modulus_pa,
        shear_modulus_pa: m.youngs_modulus_pa / (2.0 * (1.0 + m.poisson_ratio)),
        density_kg_per_m3: m.density_kg_per_m3,
        area_m2: props.area_m2,
        // Deflection along e2 = x_i is bending about y_i.
        i2_m4: props.iy_m4,
        // Deflection along e3 = -y_i is bending about x_i.
        i3_m4: props.ix_m4,
        torsion_constant_m4: props.torsion_constant_m4,
        polar_m4: props.polar_m4,
        shear_coefficients,
    }
}

/// Node layout of one limb at its base-side station `d_m` (§8): through limbs split at B_i,
/// rail limbs (`split` false) in equal elements. `fixed_ab` holds the split instead of
/// rounding it anew (the finite differences of Eq. 15 across a geometry step).
pub fn limb_mesh(
    elements_per_limb: usize,
    limb_length_m: f64,
    d_m: f64,
    a: &Vector3<f64>,
    s: &Vector3<f64>,
    through: bool,
    fixed_ab: Option<usize>,
) -> LimbMesh {
    let n = elements_per_limb;
    let n_ab = if through {
        fixed_ab
            .unwrap_or_else(|| ((n as f64 * d_m / limb_length_m).round() as usize).clamp(1, n - 1))
    } else {
        n
    };
    let node_arc_m: Vec<f64> = (0..=n)
        .map(|k| {
            if k <= n_ab {
                k as f64 * d_m / n_ab as f64
            } else if k == n {
                limb_length_m
            } else {
                d_m + (k - n_ab) as f64 * (limb_length_m - d_m) / (n - n_ab) as f64
            }
        })
        .collect();
    let node_positions_m = node_arc_m.iter().map(|&t| a - t * s).collect();
    LimbMesh {
        elements_ab: n_ab,
        node_arc_m,
        node_positions_m,
        carriage: !through,
    }
}

pub(crate) fn check_params(params: &Params) -> Result<(), ModelError> {
    let n = params.mesh.elements_per_limb;
    if n < 2 {
        return Err(ModelError::InvalidParameter {
            name: "mesh.elements_per_limb",
            value: n as f64,
            allowed: "at least 2, so that A_i, B_i and C_i are distinct nodes",
        });
    }
    if params.machine.limbs.is_empty() || params.machine.limbs.len() > 64 {
        return Err(ModelError::InvalidParameter {
            name: "machine.limbs",
            value: params.machine.limbs.len() as f64,
            allowed: "from 1 to 64 limbs",
        });
    }
    if params.mesh.beam_theory == BeamTheory::Timoshenko
        && params
            .machine
            .limbs
            .iter()
            .any(|l| section::shear_coefficients(&l.body.section).is_none())
    {
        return Err(ModelError::InvalidParameter {
            name: "section.shear_coefficients",
            value: f64::NAN,
            allowed: "given for every section of given constants under the Timoshenko option",
        });
    }
    Ok(())
}

/// A lumped mass (translational, or a carriage's inertia) on a node: DOFs from `first`.
pub(crate) struct Lumped {
    /// First DOF of the node within its limb.
    pub node: usize,
    /// Translational mass, kg.
    pub mass_kg: f64,
    /// Rotational inertia in the base frame (carriages only), kg·m^2.
    pub inertia: Option<Matrix3<f64>>,
}

/// What one limb contributes at a pose, in the limb's own DOF numbering (node k's DOFs start
/// at 6 k): the beam elements, the lumped masses, the joints' springs. The one description of
/// a limb both the dense and the structured assembly add up.
pub(crate) struct LimbBlocks {
    pub mesh: LimbMesh,
    /// The element matrices (stiffness, mass) in the base frame, one per element.
    pub elements: Vec<(beam::Matrix12, beam::Matrix12)>,
    pub masses: Vec<Lumped>,
    /// The platform joint's 12x12 over (node A_i, platform).
    pub platform_joint: SMatrix<f64, 12, 12>,
    /// The base joint: to the ground at the station node (through), or between node C_i and
    /// the carriage node (rail, 12x12).
    pub base_joint: BaseJointBlock,
    /// A rail limb's rail: 6x6 from the ground to the carriage node.
    pub rail: Option<Matrix6<f64>>,
    /// The same three with the joints' dampers in place of their springs.
    pub dampers: Dampers,
    /// The body's beta: its elements' damping is beta times their stiffness, s.
    pub body_beta: f64,
}

/// A limb's joint dampers, laid out as its springs are (see [`LimbBlocks`]).
pub(crate) struct Dampers {
    pub platform_joint: SMatrix<f64, 12, 12>,
    pub base_joint: BaseJointBlock,
    pub rail: Option<Matrix6<f64>>,
}

// The 12x12 variant is four times the 6x6 one; there is one value per limb and assembly, so
// boxing it would only add an allocation (clippy's large_enum_variant).
#[allow(clippy::large_enum_variant)]
pub(crate) enum BaseJointBlock {
    Ground {
        node: usize,
        k: Matrix6<f64>,
    },
    NodeToNode {
        first: usize,
        k: SMatrix<f64, 12, 12>,
    },
}

/// The station node of a lumped station mass.
fn station_node(mesh: &LimbMesh, station: Station) -> usize {
    match station {
        Station::Front => LimbMesh::A,
        Station::BaseJoint => mesh.b(),
        Station::Rear => mesh.c(),
    }
}

/// One limb's blocks at its pose. `fixed_ab`: hold the A-B split (see [`limb_mesh`]).
pub(crate) fn limb_blocks(
    limb: &Limb,
    lp: &LimbPose,
    mesh_params: &MeshParams,
    fixed_ab: Option<usize>,
    transform_cache: bool,
) -> LimbBlocks {
    let n = mesh_params.elements_per_limb;
    let through = matches!(limb.base, BaseSide::Through { .. });
    let mesh = limb_mesh(
        n,
        limb.body.length_m,
        lp.d_m,
        &lp.a,
        &lp.s(),
        through,
        fixed_ab,
    );
    let section = limb_beam_section(limb, mesh_params.beam_theory);
    let lambda = element_frame(lp);
    // Elements of one segment (A..B or B..C) share their length: transform each once.
    let mut cached: Option<(f64, beam::Matrix12, beam::Matrix12)> = None;
    let mut elements = Vec::with_capacity(n);
    for e in 0..n {
        let l = mesh.node_arc_m[e + 1] - mesh.node_arc_m[e];
        let pair = match &cached {
            Some((lc, kg, mg)) if transform_cache && *lc == l => (*kg, *mg),
            _ => {
                let (k_local, m_local) = beam::local_matrices(&section, l);
                let kg = beam::to_global(&k_local, &lambda);
                let mg = beam::to_global(&m_local, &lambda);
                cached = Some((l, kg, mg));
                (kg, mg)
            }
        };
        elements.push(pair);
    }
    let base_joint = crate::params::base_joint(limb);
    // Lumped masses (spec §3): the platform joint's at A_i, the base joint's at its station,
    // the named stations', a carriage's.
    let mut masses = Vec::new();
    masses.push(Lumped {
        node: LimbMesh::A,
        mass_kg: limb.platform_joint.mass_kg,
        inertia: None,
    });
    masses.push(Lumped {
        node: mesh.b(),
        mass_kg: base_joint.mass_kg,
        inertia: None,
    });
    for m in &limb.masses {
        masses.push(Lumped {
            node: station_node(&mesh, m.station),
            mass_kg: m.mass_kg,
            inertia: None,
        });
    }
    // The joints' springs (`joints::series`) and, laid out the same, their dampers.
    let k_of = |joint: &covalid_machine::Joint,
                rotation: &Matrix3<f64>,
                rule: fn(&covalid_machine::SpringSet) -> Vector3<f64>| {
        joints::relative_stiffness(
            &lp.frame,
            &rule(&joint.translational),
            rotation,
            &rule(&joint.rotational),
        )
    };
    let platform_joint = joints::node_to_platform(
        &k_of(&limb.platform_joint, &lp.platform_rotation, joints::series),
        &lp.r,
    );
    let platform_damper = joints::node_to_platform(
        &k_of(
            &limb.platform_joint,
            &lp.platform_rotation,
            joints::series_damping,
        ),
        &lp.r,
    );
    let (base_block, rail, base_damper, rail_damper) = match (&limb.base, lp.station) {
        (BaseSide::Rail { rail, carriage, .. }, kinematics::Station::Rail { frame, .. }) => {
            let carriage_node = mesh
                .carriage_node()
                .expect("a rail limb's mesh has a carriage");
            masses.push(Lumped {
                node: carriage_node,
                mass_kg: carriage.mass_kg,
                inertia: Some(
                    frame * Matrix3::from_diagonal(&carriage.inertia_kg_m2) * frame.transpose(),
                ),
            });
            let rail_of = |rule: fn(&covalid_machine::SpringSet) -> Vector3<f64>| {
                joints::relative_stiffness(
                    &frame,
                    &rule(&rail.translational),
                    &frame,
                    &rule(&rail.rotational),
                )
            };
            let carriage_joint = |rule| BaseJointBlock::NodeToNode {
                first: mesh.c(),
                k: joints::node_to_node(&k_of(base_joint, &lp.base_rotation, rule)),
            };
            (
                carriage_joint(joints::series),
                Some(rail_of(joints::series)),
                carriage_joint(joints::series_damping),
                Some(rail_of(joints::series_damping)),
            )
        }
        _ => {
            let ground = |rule| BaseJointBlock::Ground {
                node: mesh.b(),
                k: k_of(base_joint, &lp.base_rotation, rule),
            };
            (
                ground(joints::series),
                None,
                ground(joints::series_damping),
                None,
            )
        }
    };
    LimbBlocks {
        mesh,
        elements,
        masses,
        platform_joint,
        base_joint: base_block,
        rail,
        dampers: Dampers {
            platform_joint: platform_damper,
            base_joint: base_damper,
            rail: rail_damper,
        },
        body_beta: joints::body_beta(&limb.body.damping),
    }
}

fn push<const D: usize>(
    out: &mut Vec<Contribution>,
    component: Component,
    kind: MatrixKind,
    dofs: Vec<usize>,
    block: &SMatrix<f64, D, D>,
) {
    out.push(Contribution {
        component,
        kind,
        dofs,
        matrix: DMatrix::from_iterator(D, D, block.iter().copied()),
    });
}

/// Assemble M and K at `pose` (Eqs. 4 to 13).
pub fn assemble(params: &Params, pose: &Pose) -> Result<Assembly, ModelError> {
    assemble_with_split(params, pose, None)
}

/// [`assemble`] with each through limb's A-B split held at `splits[limb]` (for finite
/// differences that must not see the mesh change).
pub fn assemble_with_split(
    params: &Params,
    pose: &Pose,
    splits: Option<&[usize]>,
) -> Result<Assembly, ModelError> {
    check_params(params)?;
    let machine = &params.machine;
    let geometry = kinematics::inverse_position(machine, pose)?;
    let dofs = DofMap::new(machine, params.mesh.elements_per_limb);
    let platform_dof = dofs.platform();
    let range = |first: usize, count: usize| (first..first + count).collect::<Vec<usize>>();

    let mut contributions = Vec::new();
    let mut meshes = Vec::with_capacity(machine.limbs.len());
    for (limb, (l, lp)) in machine.limbs.iter().zip(&geometry.limbs).enumerate() {
        let blocks = limb_blocks(l, lp, &params.mesh, splits.map(|s| s[limb]), false);
        let first = dofs.limb_first(limb);
        for (e, (kg, mg)) in blocks.elements.iter().enumerate() {
            for (kind, global) in [(MatrixKind::Stiffness, kg), (MatrixKind::Mass, mg)] {
                push(
                    &mut contributions,
                    Component::LimbBody(limb),
                    kind,
                    range(first + 6 * e, 12),
                    global,
                );
            }
            if blocks.body_beta != 0.0 {
                push(
                    &mut contributions,
                    Component::LimbBody(limb),
                    MatrixKind::Damping,
                    range(first + 6 * e, 12),
                    &(kg * blocks.body_beta),
                );
            }
        }
        for m in &blocks.masses {
            if m.mass_kg != 0.0 {
                push(
                    &mut contributions,
                    Component::LimbMasses(limb),
                    MatrixKind::Mass,
                    range(first + 6 * m.node, 3),
                    &(Matrix3::identity() * m.mass_kg),
                );
            }
            if let Some(inertia) = m.inertia {
                push(
                    &mut contributions,
                    Component::LimbMasses(limb),
                    MatrixKind::Mass,
                    range(first + 6 * m.node + 3, 3),
                    &inertia,
                );
            }
        }
        // The joints, springs then dampers laid out alike.
        let d = &blocks.dampers;
        for (kind, platform_joint, base_joint, rail) in [
            (
                MatrixKind::Stiffness,
                &blocks.platform_joint,
                &blocks.base_joint,
                &blocks.rail,
            ),
            (
                MatrixKind::Damping,
                &d.platform_joint,
                &d.base_joint,
                &d.rail,
            ),
        ] {
            let skip = |m: &[f64]| kind == MatrixKind::Damping && m.iter().all(|&x| x == 0.0);
            // The platform joint: limb node A_i to the platform (Eqs. 9 to 11).
            if !skip(platform_joint.as_slice()) {
                push(
                    &mut contributions,
                    Component::PlatformJoint(limb),
                    kind,
                    range(first, 6)
                        .into_iter()
                        .chain(platform_dof..platform_dof + 6)
                        .collect(),
                    platform_joint,
                );
            }
            // The base joint (Eq. 12): to the ground, or to the carriage.
            match base_joint {
                BaseJointBlock::Ground { node, k } if !skip(k.as_slice()) => push(
                    &mut contributions,
                    Component::BaseJoint(limb),
                    kind,
                    range(first + 6 * node, 6),
                    k,
                ),
                BaseJointBlock::NodeToNode { first: node, k } if !skip(k.as_slice()) => push(
                    &mut contributions,
                    Component::BaseJoint(limb),
                    kind,
                    range(first + 6 * node, 12),
                    k,
                ),
                _ => {}
            }
            if let (Some(k), Some(node)) = (rail, blocks.mesh.carriage_node())
                && !skip(k.as_slice())
            {
                push(
                    &mut contributions,
                    Component::Rail(limb),
                    kind,
                    range(first + 6 * node, 6),
                    k,
                );
            }
        }
        meshes.push(blocks.mesh);
    }
    let mp = platform::platform_mass(&machine.platform, &geometry.rotation);
    push(
        &mut contributions,
        Component::Platform,
        MatrixKind::Mass,
        range(platform_dof, 6),
        &mp,
    );

    let size = dofs.len();
    let mut mass = DMatrix::zeros(size, size);
    let mut stiffness = DMatrix::zeros(size, size);
    let mut damping = DMatrix::zeros(size, size);
    for c in &mut contributions {
        // Blocks such as T^T k T are symmetric only up to rounding; make each exactly
        // symmetric so that M and K are symmetric to the last bit.
        c.matrix = (&c.matrix + c.matrix.transpose()) * 0.5;
        let target = match c.kind {
            MatrixKind::Mass => &mut mass,
            MatrixKind::Stiffness => &mut stiffness,
            MatrixKind::Damping => &mut damping,
        };
        for (a, &da) in c.dofs.iter().enumerate() {
            for (b, &db) in c.dofs.iter().enumerate() {
                target[(da, db)] += c.matrix[(a, b)];
            }
        }
    }
    Ok(Assembly {
        geometry,
        dofs,
        meshes,
        mass,
        stiffness,
        damping,
        contributions,
    })
}
