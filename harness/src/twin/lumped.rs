//! The twin's lumped description: rigid bodies and the springs between them (the rigid finite
//! element method), built from the scenario's plain data and the twin's own geometry.
//!
//! - Each limb is cut into N segments (the scenario's `twin.segments_per_limb`, times a
//!   refinement factor for the convergence study) with nodes at A_i, B_i and C_i: N_AB =
//!   clamp(round(N d_i / L), 1, N - 1) equal segments from A_i to B_i, the rest equal from B_i
//!   to C_i. A refined twin (factor r) keeps the split of the coarse one, r N_AB and r (N -
//!   N_AB), so every refinement halves every segment and the lumping error keeps one expansion
//!   in h^2 (the FE mesh rule of spec §2 rounds anew at every n and would not).
//! - One rigid body per node. Body k spans from the midpoint of segment k - 1 to the midpoint of
//!   segment k and carries that span's beam mass and the lumped m_s, m_r, m_c of its node. Its
//!   inertia: torsional rho I_p per length, the span's own length inertia rho A s^3 / 12 about
//!   the transverse axes and, for the Timoshenko option only, the section's bending rotary
//!   inertia rho I per length (the spec's Euler-Bernoulli mass neglects it).
//! - Neighbours are joined at the segment midpoints by springs of that segment's axial EA/l,
//!   torsional GJ/l and bending EI/l about x_i and y_i; the two shear directions are locked
//!   (Euler-Bernoulli) or springs kappa G A / l (Timoshenko).
//! - The S joint: springs along the limb frame between the platform and the body at A_i,
//!   rotations free. The R joint: k_r1 and k_r2 in the limb frame between the ground and the
//!   body at B_i. The platform: one body at A with its mass and principal inertia.
//!
//! Everything in the base frame, SI units, nalgebra types; `super::sim` converts to rapier.

use covalid_model::{A3Params, BeamTheory};
use nalgebra::{DMatrix, Matrix3, Vector3};

use super::{
    geometry::TwinGeometry,
    linear::rigid_point_map,
    section::{
        TwinSection, default_shear_coefficients, s_joint_series_n_per_m, section, shear_modulus_pa,
    },
};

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
    /// For a limb body: the limb (0-based) and the arc-length span it covers from A_i, m.
    pub limb_span: Option<(usize, f64, f64)>,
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
    /// The beam between two limb bodies (limb, segment).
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

/// Where a limb's nodes lie.
#[derive(Debug, Clone, PartialEq)]
pub struct LimbLayout {
    /// Segments between A_i and B_i.
    pub segments_ab: usize,
    /// Arc length of every node from A_i, m: A_i first (0), C_i last (L).
    pub node_arcs_m: Vec<f64>,
}

impl LimbLayout {
    /// The node at B_i.
    pub fn b(&self) -> usize {
        self.segments_ab
    }
    /// Segments in all.
    pub fn segments(&self) -> usize {
        self.node_arcs_m.len() - 1
    }
}

/// The node layout of a limb at joint distance `d_m`: `base` segments split at B_i by rounding,
/// then every segment cut into `refinement` equal parts.
pub fn limb_layout(base: usize, refinement: usize, d_m: f64, length_m: f64) -> LimbLayout {
    let ab = ((base as f64 * d_m / length_m).round() as usize).clamp(1, base - 1);
    let (n, n_ab) = (base * refinement, ab * refinement);
    let node_arcs_m = (0..=n)
        .map(|k| {
            if k <= n_ab {
                d_m * k as f64 / n_ab as f64
            } else if k == n {
                length_m
            } else {
                d_m + (length_m - d_m) * (k - n_ab) as f64 / (n - n_ab) as f64
            }
        })
        .collect();
    LimbLayout {
        segments_ab: n_ab,
        node_arcs_m,
    }
}

/// The twin at one pose.
#[derive(Debug, Clone, PartialEq)]
pub struct LumpedTwin {
    /// The mechanism at the pose, as the twin solved it.
    pub geometry: TwinGeometry,
    /// The section constants used.
    pub section: TwinSection,
    /// All bodies: limb 1 nodes A..C, limb 2, limb 3, then the platform (last).
    pub bodies: Vec<Body>,
    /// All springs.
    pub springs: Vec<Spring>,
    /// The limbs' node layouts.
    pub layouts: [LimbLayout; 3],
    /// Body index of node k of limb i is `limb_first[i] + k`.
    pub limb_first: [usize; 3],
    /// Index of the body at B_i for each limb.
    pub r_body: [usize; 3],
    /// Index of the platform body.
    pub platform: usize,
}

impl LumpedTwin {
    /// The body of limb `limb` whose span holds arc length `arc_m` (the nearer one on a
    /// boundary).
    pub fn body_at(&self, limb: usize, arc_m: f64) -> usize {
        let first = self.limb_first[limb];
        let count = self.layouts[limb].node_arcs_m.len();
        (first..first + count)
            .find(|&i| matches!(self.bodies[i].limb_span, Some((_, _, hi)) if arc_m <= hi))
            .unwrap_or(first + count - 1)
    }
}

/// A point of the machine whose motion is read from a twin mode: on the platform (lever from A)
/// or on a limb (arc length from A_i).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Point {
    /// A platform point, its lever from A in the base frame, m.
    Platform(Vector3<f64>),
    /// A limb point: the limb (0-based) and its arc length from A_i, m.
    Limb(usize, f64),
}

impl LumpedTwin {
    /// The translation of `point` in each mode (column) of `shapes` (6 DOFs a body), one row
    /// block of 3 a point: the rigid motion of the body that carries it, u + theta x lever.
    pub fn translations_at(&self, shapes: &DMatrix<f64>, points: &[Point]) -> DMatrix<f64> {
        let mut out = DMatrix::zeros(3 * points.len(), shapes.ncols());
        for (k, point) in points.iter().enumerate() {
            let (body, at) = match *point {
                Point::Platform(lever) => (self.platform, self.geometry.p + lever),
                Point::Limb(limb, arc) => {
                    (self.body_at(limb, arc), self.geometry.limbs[limb].at(arc))
                }
            };
            let map = rigid_point_map(&(at - self.bodies[body].com_m));
            let rows = map * shapes.rows(6 * body, 6);
            out.rows_mut(3 * k, 3).copy_from(&rows);
        }
        out
    }

    /// The platform's 6 DOFs (displacement of A, rotation) of each mode of `shapes`, (6, modes).
    pub fn platform_motion(&self, shapes: &DMatrix<f64>) -> DMatrix<f64> {
        shapes.rows(6 * self.platform, 6).into_owned()
    }
}

struct PointMass {
    arc_m: f64,
    mass_kg: f64,
}

/// Build the twin at `geometry` with `base` segments per limb refined `refinement` times.
pub fn build(
    params: &A3Params,
    geometry: &TwinGeometry,
    base: usize,
    refinement: usize,
) -> LumpedTwin {
    let props = section(&params.section);
    let mat = &params.material;
    let (e, g, rho) = (
        mat.youngs_modulus_pa,
        shear_modulus_pa(mat),
        mat.density_kg_per_m3,
    );
    let rho_a = rho * props.area_m2;
    let length = params.geometry.limb_length_m;
    let k_s = s_joint_series_n_per_m(&params.s_joint);
    let r = &params.r_joint;
    let timoshenko = match params.mesh.beam_theory {
        BeamTheory::EulerBernoulli => None,
        BeamTheory::Timoshenko {
            shear_coefficient_x,
            shear_coefficient_y,
        } => {
            let (dx, dy) = default_shear_coefficients(&params.section, props.area_m2);
            Some((
                shear_coefficient_x.unwrap_or(dx),
                shear_coefficient_y.unwrap_or(dy),
            ))
        }
    };

    let layouts: [LimbLayout; 3] =
        std::array::from_fn(|limb| limb_layout(base, refinement, geometry.limbs[limb].d_m, length));
    let per_limb = layouts[0].node_arcs_m.len();
    let mut bodies = Vec::with_capacity(3 * per_limb + 1);
    let mut springs = Vec::with_capacity(3 * (per_limb + 1));
    let mut limb_first = [0; 3];
    let mut r_body = [0; 3];
    for (limb, lp) in geometry.limbs.iter().enumerate() {
        let layout = &layouts[limb];
        let arcs = &layout.node_arcs_m;
        let n = layout.segments();
        let first = bodies.len();
        limb_first[limb] = first;
        r_body[limb] = first + layout.b();
        for k in 0..=n {
            let lo = if k == 0 {
                0.0
            } else {
                0.5 * (arcs[k - 1] + arcs[k])
            };
            let hi = if k == n {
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
                (layout.b(), params.masses.mr_kg),
                (n, params.masses.mc_kg),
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
            // About the centre of mass: the span's length inertia plus every piece's parallel
            // axis term (the span's own centre and the point masses).
            let transverse = rho_a * span.powi(3) / 12.0
                + points
                    .iter()
                    .map(|p| p.mass_kg * (p.arc_m - com_arc).powi(2))
                    .sum::<f64>();
            let rotary = match timoshenko {
                Some(_) => Vector3::new(rho * props.i_x_m4 * span, rho * props.i_y_m4 * span, 0.0),
                None => Vector3::zeros(),
            };
            bodies.push(Body {
                name: format!("limb{}/node{k}", limb + 1),
                mass_kg: mass,
                com_m: lp.at(com_arc),
                frame: lp.frame,
                principal_inertia_kg_m2: Vector3::new(
                    transverse,
                    transverse,
                    rho * props.polar_m4 * span,
                ) + rotary,
                limb_span: Some((limb, lo, hi)),
            });
        }
        for segment in 0..n {
            let l = arcs[segment + 1] - arcs[segment];
            let k = AxisSpring::Stiffness;
            let shear = |kappa: f64| k(kappa * g * props.area_m2 / l);
            let (shear_x, shear_y) = match timoshenko {
                Some((kx, ky)) => (shear(kx), shear(ky)),
                None => (AxisSpring::Locked, AxisSpring::Locked),
            };
            springs.push(Spring {
                kind: SpringKind::Beam {
                    limb,
                    element: segment,
                },
                a: Side::Body(first + segment),
                b: first + segment + 1,
                anchor_m: lp.at(0.5 * (arcs[segment] + arcs[segment + 1])),
                frame: lp.frame,
                linear: [shear_x, shear_y, k(e * props.area_m2 / l)],
                angular: [
                    k(e * props.i_x_m4 / l),
                    k(e * props.i_y_m4 / l),
                    k(g * props.torsion_m4 / l),
                ],
            });
        }
        let about_revolute_axis = if r.free_about_revolute_axis {
            AxisSpring::Free
        } else {
            AxisSpring::Stiffness(r.rotational_nm_per_rad.x)
        };
        springs.push(Spring {
            kind: SpringKind::RJoint { limb },
            a: Side::Ground,
            b: first + layout.b(),
            anchor_m: lp.b,
            frame: lp.frame,
            linear: r.translational_n_per_m.map(AxisSpring::Stiffness).into(),
            angular: [
                about_revolute_axis,
                AxisSpring::Stiffness(r.rotational_nm_per_rad.y),
                AxisSpring::Stiffness(r.rotational_nm_per_rad.z),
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
        limb_span: None,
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
    LumpedTwin {
        geometry: *geometry,
        section: props,
        bodies,
        springs,
        layouts,
        limb_first,
        r_body,
        platform,
    }
}
