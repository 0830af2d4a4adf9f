//! The twin's lumped description: rigid bodies and the springs between them, built from the
//! same parameters and pose as the FE model (the rigid finite element method).
//!
//! - One rigid body per node of a limb mesh (the FE's node layout with `segments` elements per
//!   limb, so A_i, B_i and C_i sit on their own bodies). Body k spans from the midpoint of
//!   element k - 1 to the midpoint of element k; it carries that span's beam mass and the
//!   lumped m_s, m_r, m_c of its node. Its inertia: torsional rho (Ix + Iy) per length, and the
//!   span's own length inertia rho A s^3 / 12 about the transverse axes, but no cross-section
//!   rotary inertia in bending (the FE's consistent mass has none).
//! - Neighbours are joined at the element midpoints by springs of that element's axial EA/l,
//!   torsional GJ/l and bending E I/l about x_i and y_i; the two shear directions are locked.
//! - The S joint: springs k_s along the limb frame between the platform and body 0 at A_i,
//!   rotations free. The R joint: k_r1 and k_r2 in the limb frame between the ground and the
//!   body at B_i. The platform: one body at A with its mass and inertia.
//!
//! Everything is in the base frame, SI units, nalgebra types. `super::sim` converts to rapier.

use covalid_model::{A3Params, ModelError, Pose, assembly::limb_mesh, inverse_position};
use nalgebra::{Matrix3, Vector3};

/// Stiffness of one spring axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AxisSpring {
    /// Free: no force.
    Free,
    /// A linear spring, N/m or N·m/rad.
    Stiffness(f64),
    /// Locked: a rigid constraint.
    Locked,
}

/// A rigid body of the twin.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Human-readable name, e.g. `limb2/node4` or `platform`.
    pub name: String,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Centre of mass, base frame, m. The body's reference point.
    pub com_m: Vector3<f64>,
    /// Body orientation: columns are its principal axes in the base frame.
    pub frame: Matrix3<f64>,
    /// Principal inertia about the centre of mass, along `frame`'s columns, kg·m^2.
    pub principal_inertia_kg_m2: Vector3<f64>,
}

impl Body {
    /// Inertia tensor about the centre of mass, base frame.
    pub fn inertia_world(&self) -> Matrix3<f64> {
        self.frame * Matrix3::from_diagonal(&self.principal_inertia_kg_m2) * self.frame.transpose()
    }
}

/// What a spring connects its first side to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// The fixed ground.
    Ground,
    /// A body, by index in [`LumpedTwin::bodies`].
    Body(usize),
}

/// What a spring models (for messages and energy accounting).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpringKind {
    /// The beam between two limb bodies (limb, element).
    Beam { limb: usize, element: usize },
    /// A limb's S joint.
    SJoint { limb: usize },
    /// A limb's R joint.
    RJoint { limb: usize },
}

impl std::fmt::Display for SpringKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SpringKind::Beam { limb, element } => {
                write!(f, "limb {} beam element {}", limb + 1, element + 1)
            }
            SpringKind::SJoint { limb } => write!(f, "limb {} S joint", limb + 1),
            SpringKind::RJoint { limb } => write!(f, "limb {} R joint", limb + 1),
        }
    }
}

/// A six-axis spring between two sides at one anchor point.
#[derive(Debug, Clone, PartialEq)]
pub struct Spring {
    /// What it models.
    pub kind: SpringKind,
    /// First side (the ground, or a body).
    pub a: Side,
    /// Second side (always a body).
    pub b: usize,
    /// Anchor point, base frame, m.
    pub anchor_m: Vector3<f64>,
    /// Spring axes as columns (a limb frame), base frame.
    pub frame: Matrix3<f64>,
    /// Translational axes along `frame`'s columns.
    pub linear: [AxisSpring; 3],
    /// Rotational axes about `frame`'s columns.
    pub angular: [AxisSpring; 3],
}

/// The twin at one pose.
#[derive(Debug, Clone, PartialEq)]
pub struct LumpedTwin {
    /// All bodies: limb 1 nodes A..C, limb 2, limb 3, then the platform (last).
    pub bodies: Vec<Body>,
    /// All springs.
    pub springs: Vec<Spring>,
    /// Body index of node k of limb i is `limb_first[i] + k`.
    pub limb_first: [usize; 3],
    /// Index of the body at B_i for each limb.
    pub r_body: [usize; 3],
    /// Index of the platform body.
    pub platform: usize,
}

struct PointMass {
    arc_m: f64,
    mass_kg: f64,
}

/// Build the lumped twin with `segments` elements per limb.
pub fn build(params: &A3Params, pose: &Pose, segments: usize) -> Result<LumpedTwin, ModelError> {
    let geometry = inverse_position(&params.geometry, pose)?;
    let props = params.section.properties();
    let mat = &params.material;
    let (e, g, rho) = (
        mat.youngs_modulus_pa,
        mat.shear_modulus_pa(),
        mat.density_kg_per_m3,
    );
    let rho_a = rho * props.area_m2;
    let length = params.geometry.limb_length_m;
    let k_s = params.s_joint.series_n_per_m();
    let k_r1 = params.r_joint.translational_n_per_m;
    let k_r2 = params.r_joint.rotational_nm_per_rad;

    let mut bodies = Vec::with_capacity(3 * (segments + 1) + 1);
    let mut springs = Vec::with_capacity(3 * (segments + 2));
    let mut limb_first = [0; 3];
    let mut r_body = [0; 3];
    for (limb, lp) in geometry.limbs.iter().enumerate() {
        let s = lp.s();
        let mesh = limb_mesh(segments, length, lp.d_m, &lp.a, &s);
        let arcs = &mesh.node_arc_m;
        let first = bodies.len();
        limb_first[limb] = first;
        r_body[limb] = first + mesh.b();
        let at = |arc: f64| lp.a - arc * s;
        for k in 0..=segments {
            let lo = if k == 0 {
                0.0
            } else {
                0.5 * (arcs[k - 1] + arcs[k])
            };
            let hi = if k == segments {
                length
            } else {
                0.5 * (arcs[k] + arcs[k + 1])
            };
            let span = hi - lo;
            let mut points = vec![PointMass {
                arc_m: 0.5 * (lo + hi),
                mass_kg: rho_a * span,
            }];
            for (node, m) in [
                (0, params.masses.ms_kg),
                (mesh.b(), params.masses.mr_kg),
                (segments, params.masses.mc_kg),
            ] {
                if node == k && m > 0.0 {
                    points.push(PointMass {
                        arc_m: arcs[k],
                        mass_kg: m,
                    });
                }
            }
            let mass: f64 = points.iter().map(|p| p.mass_kg).sum();
            let com_arc = points.iter().map(|p| p.mass_kg * p.arc_m).sum::<f64>() / mass;
            // Transverse inertia about the centre of mass: the span's length inertia plus the
            // parallel-axis terms of every piece (the span's own centre and the point masses).
            let transverse = rho_a * span.powi(3) / 12.0
                + points
                    .iter()
                    .map(|p| p.mass_kg * (p.arc_m - com_arc).powi(2))
                    .sum::<f64>();
            let axial = rho * props.polar_m4() * span;
            bodies.push(Body {
                name: format!("limb{}/node{k}", limb + 1),
                mass_kg: mass,
                com_m: at(com_arc),
                frame: lp.frame,
                principal_inertia_kg_m2: Vector3::new(transverse, transverse, axial),
            });
        }
        for element in 0..segments {
            let l = arcs[element + 1] - arcs[element];
            let k = AxisSpring::Stiffness;
            springs.push(Spring {
                kind: SpringKind::Beam { limb, element },
                a: Side::Body(first + element),
                b: first + element + 1,
                anchor_m: at(0.5 * (arcs[element] + arcs[element + 1])),
                frame: lp.frame,
                linear: [
                    AxisSpring::Locked,
                    AxisSpring::Locked,
                    k(e * props.area_m2 / l),
                ],
                angular: [
                    k(e * props.ix_m4 / l),
                    k(e * props.iy_m4 / l),
                    k(g * props.torsion_constant_m4 / l),
                ],
            });
        }
        let r_angular_x = if params.r_joint.free_about_revolute_axis {
            AxisSpring::Free
        } else {
            AxisSpring::Stiffness(k_r2.x)
        };
        springs.push(Spring {
            kind: SpringKind::RJoint { limb },
            a: Side::Ground,
            b: first + mesh.b(),
            anchor_m: lp.b,
            frame: lp.frame,
            linear: k_r1.map(AxisSpring::Stiffness).into(),
            angular: [
                r_angular_x,
                AxisSpring::Stiffness(k_r2.y),
                AxisSpring::Stiffness(k_r2.z),
            ],
        });
    }
    let platform = bodies.len();
    bodies.push(Body {
        name: "platform".into(),
        mass_kg: params.platform.mass_kg,
        com_m: geometry.p,
        frame: geometry.rotation,
        principal_inertia_kg_m2: params.platform.inertia_kg_m2,
    });
    for (limb, lp) in geometry.limbs.iter().enumerate() {
        springs.push(Spring {
            kind: SpringKind::SJoint { limb },
            a: Side::Body(platform),
            b: limb_first[limb],
            anchor_m: lp.a,
            frame: lp.frame,
            linear: k_s.map(AxisSpring::Stiffness).into(),
            angular: [AxisSpring::Free; 3],
        });
    }
    Ok(LumpedTwin {
        bodies,
        springs,
        limb_first,
        r_body,
        platform,
    })
}
