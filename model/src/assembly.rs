//! Assembly of the global mass and stiffness matrices by the compatibility conditions
//! (paper §3.3 to §3.4, Eqs. 8 to 13; spec §2 to §6).
//!
//! Global DOF order (spec §6): limb 1 nodes A..C, limb 2, limb 3, then the platform; every
//! limb node carries 3 translations then 3 rotations, the platform the displacement of A then
//! its small rotation, all in the base frame B-xyz. `18 n + 24` DOFs for n elements per limb.

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

use crate::{
    ModelError,
    beam::{self, BeamSection},
    joints,
    kinematics::{self, Pose, PoseGeometry},
    params::{A3Params, BeamTheory},
    platform,
};

/// Which physical part of the machine a matrix contribution belongs to. Limbs are 0-based.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Component {
    /// The rigid platform's mass.
    Platform,
    /// A limb body's beam elements (mass and stiffness).
    LimbBody(usize),
    /// The lumped masses m_s, m_r, m_c on a limb's nodes A_i, B_i, C_i.
    LimbMasses(usize),
    /// A limb's S-joint springs.
    SJoint(usize),
    /// A limb's R-joint springs.
    RJoint(usize),
}

/// Whether a contribution adds to M or to K.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MatrixKind {
    /// The global mass matrix M.
    Mass,
    /// The global stiffness matrix K.
    Stiffness,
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

/// Where a limb's nodes lie along the limb body (spec §2, "Mesh").
#[derive(Debug, Clone, PartialEq)]
pub struct LimbMesh {
    /// Elements between A_i and B_i: `clamp(round(n d_i / L), 1, n - 1)`.
    pub elements_ab: usize,
    /// Arc length of every node from A_i towards C_i, m; `n + 1` values, 0 first, L last.
    pub node_arc_m: Vec<f64>,
    /// Node positions in the base frame, m.
    pub node_positions_m: Vec<Vector3<f64>>,
}

impl LimbMesh {
    /// Index of node A_i (always 0).
    pub const A: usize = 0;
    /// Index of node B_i.
    pub fn b(&self) -> usize {
        self.elements_ab
    }
    /// Index of node C_i.
    pub fn c(&self) -> usize {
        self.node_arc_m.len() - 1
    }
}

/// The global DOF numbering for n elements per limb.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DofMap {
    /// Elements per limb, n.
    pub elements_per_limb: usize,
}

impl DofMap {
    /// Total number of DOFs, 18 n + 24.
    pub fn len(&self) -> usize {
        18 * self.elements_per_limb + 24
    }
    /// Never empty (there is always the platform); present for clippy's `len` rule.
    pub fn is_empty(&self) -> bool {
        false
    }
    /// DOFs of one limb, 6 (n + 1).
    pub fn limb_len(&self) -> usize {
        6 * (self.elements_per_limb + 1)
    }
    /// First DOF of node `node` of limb `limb` (both 0-based); translations then rotations.
    pub fn node(&self, limb: usize, node: usize) -> usize {
        limb * self.limb_len() + 6 * node
    }
    /// First DOF of the platform (the displacement of A, then its rotation).
    pub fn platform(&self) -> usize {
        3 * self.limb_len()
    }
}

/// The assembled model at one pose.
#[derive(Debug, Clone)]
pub struct Assembly {
    /// Inverse position at the pose.
    pub geometry: PoseGeometry,
    /// The DOF numbering.
    pub dofs: DofMap,
    /// The three limb meshes.
    pub meshes: [LimbMesh; 3],
    /// Global mass matrix M, shape (18n+24, 18n+24), kg and kg·m^2 (Eq. 13).
    pub mass: DMatrix<f64>,
    /// Global stiffness matrix K, shape (18n+24, 18n+24), N/m, N, N·m/rad (Eq. 13).
    pub stiffness: DMatrix<f64>,
    /// The element-level pieces that sum to `mass` and `stiffness`.
    pub contributions: Vec<Contribution>,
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
        let lp = &self.geometry.limbs[limb];
        let (e1, e2) = (-lp.s(), lp.x_axis());
        let lambda =
            Matrix3::from_rows(&[e1.transpose(), e2.transpose(), e1.cross(&e2).transpose()]);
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

/// The element section of the limb body in the element frame (e1 along the limb from A_i
/// towards C_i, e2 = x_i, e3 = e1 x e2 = -y_i).
pub(crate) fn limb_beam_section(params: &A3Params) -> BeamSection {
    let props = params.section.properties();
    let shear_coefficients = match params.mesh.beam_theory {
        BeamTheory::EulerBernoulli => None,
        BeamTheory::Timoshenko {
            shear_coefficient_x,
            shear_coefficient_y,
        } => {
            let (dx, dy) = params.section.default_shear_coefficients();
            Some((
                shear_coefficient_x.unwrap_or(dx),
                shear_coefficient_y.unwrap_or(dy),
            ))
        }
    };
    BeamSection {
        youngs_modulus_pa: params.material.youngs_modulus_pa,
        shear_modulus_pa: params.material.shear_modulus_pa(),
        density_kg_per_m3: params.material.density_kg_per_m3,
        area_m2: props.area_m2,
        // Deflection along e2 = x_i is bending about y_i.
        i2_m4: props.iy_m4,
        // Deflection along e3 = -y_i is bending about x_i.
        i3_m4: props.ix_m4,
        torsion_constant_m4: props.torsion_constant_m4,
        polar_m4: props.polar_m4(),
        shear_coefficients,
    }
}

/// Node layout of one limb at its joint distance `d` (spec §2, "Mesh").
pub fn limb_mesh(
    elements_per_limb: usize,
    limb_length_m: f64,
    d_m: f64,
    a: &Vector3<f64>,
    s: &Vector3<f64>,
) -> LimbMesh {
    let n = elements_per_limb;
    let n_ab = ((n as f64 * d_m / limb_length_m).round() as usize).clamp(1, n - 1);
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
    }
}

pub(crate) fn check_params(params: &A3Params) -> Result<(), ModelError> {
    let n = params.mesh.elements_per_limb;
    if n < 2 {
        return Err(ModelError::InvalidParameter {
            name: "mesh.elements_per_limb",
            value: n as f64,
            allowed: "at least 2, so that A_i, B_i and C_i are distinct nodes",
        });
    }
    Ok(())
}

/// Assemble M and K at `pose` (Eqs. 4 to 13).
pub fn assemble(params: &A3Params, pose: &Pose) -> Result<Assembly, ModelError> {
    check_params(params)?;
    let geometry = kinematics::inverse_position(&params.geometry, pose)?;
    let n = params.mesh.elements_per_limb;
    let dofs = DofMap {
        elements_per_limb: n,
    };
    let section = limb_beam_section(params);
    let k_s = params.s_joint.series_n_per_m();
    let k_r1 = params.r_joint.translational_n_per_m;
    let k_r2 = params.r_joint.effective_rotational_nm_per_rad();
    let length = params.geometry.limb_length_m;
    let platform_dof = dofs.platform();

    let mut contributions = Vec::with_capacity(3 * (2 * n + 5) + 1);
    let meshes = std::array::from_fn(|limb| {
        let lp = &geometry.limbs[limb];
        let mesh = limb_mesh(n, length, lp.d_m, &lp.a, &lp.s());
        // Element frame rows: e1 = -s_i (A towards C), e2 = x_i, e3 = e1 x e2.
        let e1 = -lp.s();
        let e2 = lp.x_axis();
        let lambda =
            Matrix3::from_rows(&[e1.transpose(), e2.transpose(), e1.cross(&e2).transpose()]);
        for e in 0..n {
            let l = mesh.node_arc_m[e + 1] - mesh.node_arc_m[e];
            let (k_local, m_local) = beam::local_matrices(&section, l);
            let first = dofs.node(limb, e);
            let element_dofs: Vec<usize> = (first..first + 12).collect();
            for (kind, local) in [
                (MatrixKind::Stiffness, k_local),
                (MatrixKind::Mass, m_local),
            ] {
                let global = beam::to_global(&local, &lambda);
                contributions.push(Contribution {
                    component: Component::LimbBody(limb),
                    kind,
                    dofs: element_dofs.clone(),
                    matrix: DMatrix::from_iterator(12, 12, global.iter().copied()),
                });
            }
        }
        // Lumped translational masses at A_i, B_i, C_i (spec §3).
        let m = &params.masses;
        for (node, mass) in [
            (LimbMesh::A, m.ms_kg),
            (mesh.b(), m.mr_kg),
            (mesh.c(), m.mc_kg),
        ] {
            if mass != 0.0 {
                let first = dofs.node(limb, node);
                contributions.push(Contribution {
                    component: Component::LimbMasses(limb),
                    kind: MatrixKind::Mass,
                    dofs: (first..first + 3).collect(),
                    matrix: DMatrix::identity(3, 3) * mass,
                });
            }
        }
        // S joint: limb node A_i translations to the platform (Eqs. 9 to 11).
        let a_first = dofs.node(limb, LimbMesh::A);
        let ks = joints::s_joint_stiffness(&lp.frame, &k_s, &lp.r);
        contributions.push(Contribution {
            component: Component::SJoint(limb),
            kind: MatrixKind::Stiffness,
            dofs: (a_first..a_first + 3)
                .chain(platform_dof..platform_dof + 6)
                .collect(),
            matrix: DMatrix::from_iterator(9, 9, ks.iter().copied()),
        });
        // R joint: limb node B_i to the ground (Eq. 12).
        let b_first = dofs.node(limb, mesh.b());
        let kr = joints::r_joint_stiffness(&lp.frame, &k_r1, &k_r2);
        contributions.push(Contribution {
            component: Component::RJoint(limb),
            kind: MatrixKind::Stiffness,
            dofs: (b_first..b_first + 6).collect(),
            matrix: DMatrix::from_iterator(6, 6, kr.iter().copied()),
        });
        mesh
    });
    let mp = platform::platform_mass(&params.platform, &geometry.rotation);
    contributions.push(Contribution {
        component: Component::Platform,
        kind: MatrixKind::Mass,
        dofs: (platform_dof..platform_dof + 6).collect(),
        matrix: DMatrix::from_iterator(6, 6, mp.iter().copied()),
    });

    let size = dofs.len();
    let mut mass = DMatrix::zeros(size, size);
    let mut stiffness = DMatrix::zeros(size, size);
    for c in &mut contributions {
        // Blocks such as T^T k T are symmetric only up to rounding; make each exactly
        // symmetric so that M and K are symmetric to the last bit.
        c.matrix = (&c.matrix + c.matrix.transpose()) * 0.5;
        let target = match c.kind {
            MatrixKind::Mass => &mut mass,
            MatrixKind::Stiffness => &mut stiffness,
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
        contributions,
    })
}
