//! The twin's lumped description: rigid bodies and the springs between them (the rigid finite
//! element method), built from the machine's plain data and the twin's own geometry.
//!
//! - Each limb body is cut into N segments (the scenario's `twin.segments_per_limb`, times a
//!   refinement factor for the convergence study). A through limb has nodes at A_i, B_i and
//!   C_i: N_AB = clamp(round(N d_i / L), 1, N - 1) equal segments from A_i to B_i, the rest
//!   equal from B_i to C_i. A refined twin (factor r) keeps the split of the coarse one, r N_AB
//!   and r (N - N_AB), so every refinement halves every segment and the lumping error keeps one
//!   expansion in h^2 (the FE mesh rule of spec §8 rounds anew at every n and would not). A
//!   rail limb's body is cut into N equal segments; its base-side station is its rear node.
//! - One rigid body per node. Body k spans from the midpoint of segment k - 1 to the midpoint of
//!   segment k and carries that span's beam mass and the lumped masses of its node: the
//!   platform joint's at A_i, the base joint's at its station, the named station masses at
//!   `front`, `base-joint` or `rear` (spec §5). Its inertia: torsional rho I_p per length, the
//!   span's own length inertia rho A s^3 / 12 about the transverse axes and, for the Timoshenko
//!   option only, the section's bending rotary inertia rho I per length (the Euler-Bernoulli
//!   mass of the spec neglects it).
//! - A rail limb's carriage is one more body after the limb's nodes: its mass and principal
//!   inertia in the rail frame, at the carriage joint's centre.
//! - Neighbours are joined at the segment midpoints by springs of that segment's axial EA/l,
//!   torsional GJ/l and bending EI/l about x_i and y_i; the two shear directions are locked
//!   (Euler-Bernoulli) or springs kappa G A / l (Timoshenko).
//! - Joints are springs at the joint's centre (spec §7), translational along the limb frame,
//!   rotational about the joint's rotation frame: a through limb's base joint between the
//!   ground and the station node (its slide along z_i free unless actuated), a rail limb's
//!   base joint between the carriage and the rear node, the rail between the ground and the
//!   carriage in the rail frame (its z free unless actuated), the platform joint between the
//!   platform and node 0. A component the description leaves without stiffness is free.
//! - The platform: one body at its centre of mass with its mass and inertia (the tensor
//!   diagonalised when it has products of inertia).
//!
//! Order, which rapier's Gauss-Seidel sweeps depend on: per limb its nodes A..C, then its
//! carriage; after every limb the platform. Springs: per limb its beam segments, its base
//! joint, then its rail; after the last limb the platform joints in limb order. For the A3
//! this is the order of the twin before machines became data, so its golden values stand.
//!
//! Everything in the base frame, SI units, nalgebra types; [`crate::sim`] converts to rapier.

use covalid_machine::{BaseSide, BeamTheory, Machine, Station};
use nalgebra::{DMatrix, Matrix3, SMatrix, SymmetricEigen, Vector3};

use crate::{
    TwinError,
    geometry::TwinGeometry,
    section::{
        TwinSection, body_beta, section, series, series_damping, shear_coefficients,
        shear_modulus_pa,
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
    /// Human-readable name, e.g. `limb2/node4`, `limb1/carriage` or `platform`.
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
    /// The beam between two limb bodies (limb, segment; 0-based).
    Beam {
        /// The limb, 0-based.
        limb: usize,
        /// The segment from A_i, 0-based.
        element: usize,
    },
    /// A limb's platform joint (limb 0-based).
    PlatformJoint {
        /// The limb, 0-based.
        limb: usize,
    },
    /// A limb's base joint: to the ground (through), or to its carriage (rail).
    BaseJoint {
        /// The limb, 0-based.
        limb: usize,
    },
    /// A rail limb's rail, between the ground and the carriage.
    Rail {
        /// The limb, 0-based.
        limb: usize,
    },
}

impl std::fmt::Display for SpringKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SpringKind::Beam { limb, element } => {
                write!(f, "limb {} beam element {}", limb + 1, element + 1)
            }
            SpringKind::PlatformJoint { limb } => write!(f, "limb {} platform joint", limb + 1),
            SpringKind::BaseJoint { limb } => write!(f, "limb {} base joint", limb + 1),
            SpringKind::Rail { limb } => write!(f, "limb {} rail", limb + 1),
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
    /// Translational spring axes as columns (a limb frame, or the rail frame), base frame.
    pub frame: Matrix3<f64>,
    /// Rotational spring axes as columns (the joint's rotation frame), base frame; the very
    /// same matrix as `frame` wherever the two coincide (beams, S joints, an R that gives its
    /// limb its frame, the rail).
    pub angular_frame: Matrix3<f64>,
    /// Translational axes along `frame`'s columns.
    pub linear: [AxisSpring; 3],
    /// Rotational axes about `angular_frame`'s columns.
    pub angular: [AxisSpring; 3],
    /// A viscous damper beside each translational axis, N·s/m (0: none).
    pub linear_damping: [f64; 3],
    /// Beside each rotational axis, N·m·s/rad.
    pub angular_damping: [f64; 3],
}

/// Where a limb's nodes lie.
#[derive(Debug, Clone, PartialEq)]
pub struct LimbLayout {
    /// Segments between A_i and the base-side station (B_i; a rail limb's rear end: all).
    pub segments_ab: usize,
    /// Arc length of every node from A_i, m: A_i first (0), C_i last (L).
    pub node_arcs_m: Vec<f64>,
}

impl LimbLayout {
    /// The node at the base-side station (B_i, or a rail limb's rear end).
    pub fn b(&self) -> usize {
        self.segments_ab
    }
    /// Segments in all.
    pub fn segments(&self) -> usize {
        self.node_arcs_m.len() - 1
    }
}

/// The node layout of a through limb at joint distance `d_m`: `base` segments split at B_i by
/// rounding, then every segment cut into `refinement` equal parts. `base` must be at least 2
/// (one segment on either side of B_i).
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

/// The node layout of a rail limb: `base` times `refinement` equal segments, the station at
/// the rear end.
pub fn rail_layout(base: usize, refinement: usize, length_m: f64) -> LimbLayout {
    let n = base * refinement;
    LimbLayout {
        segments_ab: n,
        node_arcs_m: (0..=n)
            .map(|k| {
                if k == n {
                    length_m
                } else {
                    length_m * k as f64 / n as f64
                }
            })
            .collect(),
    }
}

/// The twin at one pose.
#[derive(Debug, Clone, PartialEq)]
pub struct LumpedTwin {
    /// The mechanism at the pose, as the twin solved it.
    pub geometry: TwinGeometry,
    /// The section constants used, one a limb.
    pub sections: Vec<TwinSection>,
    /// All bodies: per limb its nodes A..C and its carriage (rail limbs), then the platform
    /// (last).
    pub bodies: Vec<Body>,
    /// All springs.
    pub springs: Vec<Spring>,
    /// The limbs' node layouts.
    pub layouts: Vec<LimbLayout>,
    /// Body index of node k of limb i is `limb_first[i] + k`.
    pub limb_first: Vec<usize>,
    /// Index of the body at each limb's base-side station (B_i, or a rail limb's rear end).
    pub r_body: Vec<usize>,
    /// Index of each rail limb's carriage body (`None` for a through limb).
    pub carriages: Vec<Option<usize>>,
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
    /// A rail limb's carriage (limb 0-based), at its centre (the carriage joint's).
    Carriage(usize),
}

impl LumpedTwin {
    /// The translation of `point` in each mode (column) of `shapes` (6 DOFs a body), one row
    /// block of 3 a point: the rigid motion of the body that carries it, u + theta x lever.
    /// Panics on a [`Point::Carriage`] of a through limb (it has none).
    pub fn translations_at(&self, shapes: &DMatrix<f64>, points: &[Point]) -> DMatrix<f64> {
        let mut out = DMatrix::zeros(3 * points.len(), shapes.ncols());
        for (k, point) in points.iter().enumerate() {
            let (body, at) = match *point {
                Point::Platform(lever) => (self.platform, self.geometry.p + lever),
                Point::Limb(limb, arc) => {
                    (self.body_at(limb, arc), self.geometry.limbs[limb].at(arc))
                }
                Point::Carriage(limb) => {
                    let body = self.carriages[limb].unwrap_or_else(|| {
                        panic!("limb {} has no carriage: it is a through limb", limb + 1)
                    });
                    (body, self.bodies[body].com_m)
                }
            };
            let map = rigid_point_map(&(at - self.bodies[body].com_m));
            let rows = map * shapes.rows(6 * body, 6);
            out.rows_mut(3 * k, 3).copy_from(&rows);
        }
        out
    }

    /// The platform's 6 DOFs (displacement of A, rotation) of each mode of `shapes`, (6, modes).
    /// The platform body's own DOFs are its centre of mass's; where that is not A, the
    /// displacement of A is the rigid motion u + theta x (A - c).
    pub fn platform_motion(&self, shapes: &DMatrix<f64>) -> DMatrix<f64> {
        let rows = shapes.rows(6 * self.platform, 6).into_owned();
        let lever = self.geometry.p - self.bodies[self.platform].com_m;
        if lever == Vector3::zeros() {
            return rows;
        }
        let mut out = rows.clone();
        out.rows_mut(0, 3)
            .copy_from(&(rigid_point_map(&lever) * &rows));
        out
    }
}

struct PointMass {
    arc_m: f64,
    mass_kg: f64,
}

/// An axis spring's stiffness (0 when free or locked: a locked axis is a constraint, and
/// nothing of it is damped).
fn stiffness_of(a: AxisSpring) -> f64 {
    match a {
        AxisSpring::Stiffness(k) => k,
        AxisSpring::Free | AxisSpring::Locked => 0.0,
    }
}

/// A spring set per axis as the twin's axis springs: a stiffness, or free.
fn axes(k: [Option<f64>; 3]) -> [AxisSpring; 3] {
    k.map(|k| k.map_or(AxisSpring::Free, AxisSpring::Stiffness))
}

/// A joint's translational and rotational springs (spec §7) and their dampers; `slide_free`
/// frees the translation along the limb frame's z (a passive slide), its damper with it.
struct JointSprings {
    linear: [AxisSpring; 3],
    angular: [AxisSpring; 3],
    linear_damping: [f64; 3],
    angular_damping: [f64; 3],
}

fn joint_springs(
    translational: &covalid_machine::SpringSet,
    rotational: &covalid_machine::SpringSet,
    slide_free: bool,
) -> JointSprings {
    let mut linear = axes(series(translational));
    let mut linear_damping = series_damping(translational);
    if slide_free {
        linear[2] = AxisSpring::Free;
        linear_damping[2] = 0.0;
    }
    JointSprings {
        linear,
        angular: axes(series(rotational)),
        linear_damping,
        angular_damping: series_damping(rotational),
    }
}

/// The platform's principal axes in the base frame and its principal inertia: R I_P0 R^T with
/// I_P0 the description's tensor about the centre of mass in A-uvw. With no products of inertia
/// the axes are the platform frame itself.
fn platform_inertia(machine: &Machine, rotation: &Matrix3<f64>) -> (Matrix3<f64>, Vector3<f64>) {
    let p = &machine.platform;
    let products = p.inertia_products_kg_m2;
    if products == Vector3::zeros() {
        return (*rotation, p.inertia_kg_m2);
    }
    let d = p.inertia_kg_m2;
    let tensor = Matrix3::new(
        d.x, products.x, products.y, //
        products.x, d.y, products.z, //
        products.y, products.z, d.z,
    );
    let eig = SymmetricEigen::new(tensor);
    let mut axes = eig.eigenvectors;
    // A right-handed frame (a rotation for rapier).
    if axes.determinant() < 0.0 {
        axes.column_mut(2).neg_mut();
    }
    (rotation * axes, eig.eigenvalues)
}

/// Build the twin at `geometry` with `base` segments per limb refined `refinement` times.
///
/// Refuses a given section without shear coefficients under the Timoshenko option (spec §5:
/// they must be stated).
pub fn build(
    machine: &Machine,
    theory: BeamTheory,
    geometry: &TwinGeometry,
    base: usize,
    refinement: usize,
) -> Result<LumpedTwin, TwinError> {
    let count = machine.limbs.len();
    let mut bodies = Vec::new();
    let mut springs = Vec::new();
    let mut sections = Vec::with_capacity(count);
    let mut layouts = Vec::with_capacity(count);
    let mut limb_first = Vec::with_capacity(count);
    let mut r_body = Vec::with_capacity(count);
    let mut carriages = Vec::with_capacity(count);
    for (limb, (data, lp)) in machine.limbs.iter().zip(&geometry.limbs).enumerate() {
        let props = section(&data.body.section);
        let mat = &data.body.material;
        let (e, g, rho) = (
            mat.youngs_modulus_pa,
            shear_modulus_pa(mat),
            mat.density_kg_per_m3,
        );
        let rho_a = rho * props.area_m2;
        let beta = body_beta(data.body.damping);
        let length = lp.length_m;
        let timoshenko = match theory {
            BeamTheory::EulerBernoulli => None,
            BeamTheory::Timoshenko => Some(
                shear_coefficients(&data.body.section, props.area_m2).ok_or_else(|| {
                    TwinError::description(
                        limb,
                        "body",
                        "the Timoshenko option needs the given section's shear coefficients \
                         (`shear_coefficients`; spec §5 has no default for a given section)",
                    )
                })?,
            ),
        };
        let (layout, base_joint) = match &data.base {
            BaseSide::Through { joint, .. } => {
                (limb_layout(base, refinement, lp.d_m, length), joint)
            }
            BaseSide::Rail { joint, .. } => (rail_layout(base, refinement, length), joint),
        };
        let arcs = &layout.node_arcs_m;
        let n = layout.segments();
        let station = layout.b();
        let first = bodies.len();
        limb_first.push(first);
        r_body.push(first + station);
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
            let stations = data.masses.iter().map(|m| {
                let node = match m.station {
                    Station::Front => 0,
                    Station::BaseJoint => station,
                    Station::Rear => n,
                };
                (node, m.mass_kg)
            });
            for (node, m) in [
                (0, data.platform_joint.mass_kg),
                (station, base_joint.mass_kg),
            ]
            .into_iter()
            .chain(stations)
            {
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
        let carriage = match (&data.base, lp.rail) {
            (BaseSide::Rail { carriage, .. }, Some((rail_frame, _))) => {
                bodies.push(Body {
                    name: format!("limb{}/carriage", limb + 1),
                    mass_kg: carriage.mass_kg,
                    com_m: lp.b,
                    frame: rail_frame,
                    principal_inertia_kg_m2: carriage.inertia_kg_m2,
                    limb_span: None,
                });
                Some(bodies.len() - 1)
            }
            _ => None,
        };
        carriages.push(carriage);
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
                angular_frame: lp.frame,
                linear: [shear_x, shear_y, k(e * props.area_m2 / l)],
                angular: [
                    k(e * props.i_x_m4 / l),
                    k(e * props.i_y_m4 / l),
                    k(g * props.torsion_m4 / l),
                ],
                // The body's beta on every spring of its beam: C = beta K.
                linear_damping: [shear_x, shear_y, k(e * props.area_m2 / l)]
                    .map(|a| beta * stiffness_of(a)),
                angular_damping: [
                    e * props.i_x_m4 / l,
                    e * props.i_y_m4 / l,
                    g * props.torsion_m4 / l,
                ]
                .map(|k| beta * k),
            });
        }
        match &data.base {
            BaseSide::Through { joint, slide } => {
                let j = joint_springs(&joint.translational, &joint.rotational, !slide.actuated);
                springs.push(Spring {
                    kind: SpringKind::BaseJoint { limb },
                    a: Side::Ground,
                    b: first + station,
                    anchor_m: lp.b,
                    frame: lp.frame,
                    angular_frame: lp.base_rotation,
                    linear: j.linear,
                    angular: j.angular,
                    linear_damping: j.linear_damping,
                    angular_damping: j.angular_damping,
                });
            }
            BaseSide::Rail { rail, joint, .. } => {
                let carriage = carriage.expect("a rail limb's geometry has its rail");
                let j = joint_springs(&joint.translational, &joint.rotational, false);
                springs.push(Spring {
                    kind: SpringKind::BaseJoint { limb },
                    a: Side::Body(carriage),
                    b: first + station,
                    anchor_m: lp.b,
                    frame: lp.frame,
                    angular_frame: lp.base_rotation,
                    linear: j.linear,
                    angular: j.angular,
                    linear_damping: j.linear_damping,
                    angular_damping: j.angular_damping,
                });
                let rail_frame = lp.rail.expect("a rail limb's geometry has its rail").0;
                let r = joint_springs(&rail.translational, &rail.rotational, !rail.actuated);
                springs.push(Spring {
                    kind: SpringKind::Rail { limb },
                    a: Side::Ground,
                    b: carriage,
                    anchor_m: lp.b,
                    frame: rail_frame,
                    angular_frame: rail_frame,
                    linear: r.linear,
                    angular: r.angular,
                    linear_damping: r.linear_damping,
                    angular_damping: r.angular_damping,
                });
            }
        }
        sections.push(props);
        layouts.push(layout);
    }
    let platform = bodies.len();
    let (frame, principal) = platform_inertia(machine, &geometry.rotation);
    let c = machine.platform.centre_of_mass_m;
    bodies.push(Body {
        name: "platform".into(),
        mass_kg: machine.platform.mass_kg,
        com_m: if c == Vector3::zeros() {
            geometry.p
        } else {
            geometry.p + geometry.rotation * c
        },
        frame,
        principal_inertia_kg_m2: principal,
        limb_span: None,
    });
    for (limb, (data, lp)) in machine.limbs.iter().zip(&geometry.limbs).enumerate() {
        let j = joint_springs(
            &data.platform_joint.translational,
            &data.platform_joint.rotational,
            false,
        );
        springs.push(Spring {
            kind: SpringKind::PlatformJoint { limb },
            a: Side::Body(platform),
            b: limb_first[limb],
            anchor_m: lp.a,
            frame: lp.frame,
            angular_frame: lp.platform_rotation,
            linear: j.linear,
            angular: j.angular,
            linear_damping: j.linear_damping,
            angular_damping: j.angular_damping,
        });
    }
    Ok(LumpedTwin {
        geometry: geometry.clone(),
        sections,
        bodies,
        springs,
        layouts,
        limb_first,
        r_body,
        carriages,
        platform,
    })
}

/// The displacement of a point `lever` from a body's centre of mass under the body motion
/// (u, theta): u + theta x lever, i.e. the row block `[I, -[lever]x]`, (3, 6).
pub fn rigid_point_map(lever: &Vector3<f64>) -> SMatrix<f64, 3, 6> {
    let mut map = SMatrix::<f64, 3, 6>::zeros();
    map.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&Matrix3::identity());
    // theta x r = -r x theta = -[r]x theta.
    map.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(-lever.cross_matrix()));
    map
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{
        geometry::solve,
        linear::linearize,
        test_machines::{a3, exechon, pose, prs},
    };
    use covalid_machine::{Pose, Section};

    fn twin(machine: &Machine, pose: &Pose, theory: BeamTheory) -> LumpedTwin {
        build(machine, theory, &solve(machine, pose).unwrap(), 10, 1).unwrap()
    }

    fn frequencies(t: &LumpedTwin, count: usize) -> Vec<f64> {
        linearize(t).modes(count).unwrap().frequencies_hz
    }

    /// The A3's bodies and springs keep the order of the twin before machines became data
    /// (rapier's Gauss-Seidel sweeps, and with them the golden FFT values, depend on it), and
    /// every spring's two frames are one matrix, so rapier builds one joint a spring as before.
    #[test]
    fn the_a3_keeps_its_order_and_one_frame_a_spring() {
        let t = twin(&a3(), &pose(60.0, 40.0, 775.0), BeamTheory::EulerBernoulli);
        let names: Vec<&str> = t.bodies.iter().map(|b| b.name.as_str()).collect();
        let mut expected: Vec<String> = (1..=3)
            .flat_map(|l| (0..=10).map(move |k| format!("limb{l}/node{k}")))
            .collect();
        expected.push("platform".into());
        assert_eq!(names, expected);
        assert_eq!(t.platform, 33);
        assert_eq!(t.limb_first, [0, 11, 22]);
        assert_eq!(t.carriages, [None; 3]);
        let kinds: Vec<SpringKind> = t.springs.iter().map(|s| s.kind).collect();
        let mut expected = Vec::new();
        for limb in 0..3 {
            expected.extend((0..10).map(|element| SpringKind::Beam { limb, element }));
            expected.push(SpringKind::BaseJoint { limb });
        }
        expected.extend((0..3).map(|limb| SpringKind::PlatformJoint { limb }));
        assert_eq!(kinds, expected);
        for s in &t.springs {
            assert_eq!(s.angular_frame, s.frame, "{}", s.kind);
        }
        for (limb, s) in t
            .springs
            .iter()
            .filter(|s| matches!(s.kind, SpringKind::BaseJoint { .. }))
            .enumerate()
        {
            assert_eq!(s.a, Side::Ground);
            assert_eq!(s.b, t.r_body[limb]);
            assert_eq!(s.b, t.limb_first[limb] + t.layouts[limb].b());
            assert_eq!(s.linear, [380e6, 530e6, 1006e6].map(AxisSpring::Stiffness));
        }
        assert_eq!(
            t.springs.last().unwrap().kind.to_string(),
            "limb 3 platform joint"
        );
        assert_eq!(t.springs[10].kind.to_string(), "limb 1 base joint");
        assert_eq!(t.springs[12].kind.to_string(), "limb 2 beam element 2");
    }

    /// A rail limb: N equal segments, its station the rear node, its carriage the body right
    /// after its nodes (at C_i, in the rail frame, with the carriage's mass and inertia), its
    /// base joint between the carriage and the rear node after its beam springs, then its rail
    /// between the ground and the carriage in the rail frame (one frame: one rapier joint).
    #[test]
    fn a_rail_limb_has_its_carriage_after_its_nodes() {
        let m = prs();
        let t = twin(&m, &pose(30.0, 25.0, 775.0), BeamTheory::EulerBernoulli);
        assert_eq!(t.bodies.len(), 3 * 12 + 1);
        assert_eq!(t.limb_first, [0, 12, 24]);
        for limb in 0..3 {
            let first = t.limb_first[limb];
            let carriage = t.carriages[limb].unwrap();
            assert_eq!(carriage, first + 11);
            assert_eq!(t.r_body[limb], first + 10);
            let layout = &t.layouts[limb];
            let l = t.geometry.limbs[limb].length_m;
            for (k, arc) in layout.node_arcs_m.iter().enumerate() {
                assert!((arc - l * k as f64 / 10.0).abs() < 1e-15);
            }
            let c = &t.bodies[carriage];
            let (rail_frame, _) = t.geometry.limbs[limb].rail.unwrap();
            assert_eq!(c.name, format!("limb{}/carriage", limb + 1));
            assert_eq!(c.com_m, t.geometry.limbs[limb].b);
            assert_eq!(c.frame, rail_frame);
            assert_eq!(c.mass_kg, 60.0);
            assert_eq!(c.limb_span, None);
            // body_at never returns the carriage.
            assert_eq!(t.body_at(limb, l), first + 10);
            let springs: Vec<&Spring> = t
                .springs
                .iter()
                .filter(|s| match s.kind {
                    SpringKind::Beam { limb: i, .. }
                    | SpringKind::BaseJoint { limb: i }
                    | SpringKind::Rail { limb: i } => i == limb,
                    SpringKind::PlatformJoint { .. } => false,
                })
                .collect();
            assert_eq!(springs.len(), 12);
            let base = springs[10];
            assert_eq!(base.kind, SpringKind::BaseJoint { limb });
            assert_eq!((base.a, base.b), (Side::Body(carriage), first + 10));
            assert_eq!(base.angular_frame, base.frame);
            let rail = springs[11];
            assert_eq!(rail.kind, SpringKind::Rail { limb });
            assert_eq!((rail.a, rail.b), (Side::Ground, carriage));
            assert_eq!(rail.frame, rail_frame);
            assert_eq!(rail.angular_frame, rail_frame);
            assert_eq!(rail.linear[2], AxisSpring::Stiffness(1006e6));
        }
        // A passive rail frees the carriage along it.
        let mut passive = m.clone();
        for limb in &mut passive.limbs {
            if let BaseSide::Rail { rail, .. } = &mut limb.base {
                rail.actuated = false;
            }
        }
        let t = twin(&passive, &pose(0.0, 0.0, 775.0), BeamTheory::EulerBernoulli);
        let rail = t
            .springs
            .iter()
            .find(|s| matches!(s.kind, SpringKind::Rail { .. }))
            .unwrap();
        assert_eq!(rail.linear[2], AxisSpring::Free);
    }

    /// Every kilogram is somewhere: the bodies' masses add up to the beams' rho A L, the
    /// joints', station and carriage masses and the platform's (1e-12 relative: sums of a few
    /// dozen terms), for the A3 with a motor, the 3-PRS and the Exechon.
    #[test]
    fn mass_is_conserved() {
        let mut motor = a3();
        for limb in &mut motor.limbs {
            limb.masses[0].mass_kg = 25.0;
        }
        let exechon_pose = pose(10.0, 15.0, 1000.0);
        for (m, p) in [
            (motor, pose(120.0, 30.0, 700.0)),
            (prs(), pose(-40.0, 35.0, 775.0)),
            (exechon(), exechon_pose),
        ] {
            let t = twin(&m, &p, BeamTheory::EulerBernoulli);
            let total: f64 = t.bodies.iter().map(|b| b.mass_kg).sum();
            let mut expected = m.platform.mass_kg;
            for (limb, s) in m.limbs.iter().zip(&t.sections) {
                expected += limb.body.material.density_kg_per_m3 * s.area_m2 * limb.body.length_m;
                expected += limb.platform_joint.mass_kg;
                expected += limb.masses.iter().map(|s| s.mass_kg).sum::<f64>();
                expected += match &limb.base {
                    BaseSide::Through { joint, .. } => joint.mass_kg,
                    BaseSide::Rail {
                        joint, carriage, ..
                    } => joint.mass_kg + carriage.mass_kg,
                };
            }
            assert!(
                (total / expected - 1.0).abs() < 1e-12,
                "{total} vs {expected}"
            );
        }
    }

    /// The 3-PRS with I_pu = I_pv is three-fold symmetric (spec §11): its frequencies at
    /// (psi + 120 deg, theta) equal those at (psi, theta), and at theta = 0 the lateral modes
    /// come in degenerate pairs. 1e-9 relative: the two twins are built from different
    /// rounding of the same geometry (measured 1e-13 and below).
    #[test]
    fn the_3_prs_is_three_fold_symmetric() {
        let mut m = prs();
        m.platform.inertia_kg_m2.y = m.platform.inertia_kg_m2.x;
        let f = |p: Pose| frequencies(&twin(&m, &p, BeamTheory::EulerBernoulli), 12);
        let a = f(pose(20.0, 30.0, 775.0));
        let b = f(pose(140.0, 30.0, 775.0));
        eprintln!("3-PRS at (20, 30, 775): {a:?}");
        for (x, y) in a.iter().zip(&b) {
            assert!((x / y - 1.0).abs() < 1e-9, "{x} vs {y}");
        }
        let home = f(pose(0.0, 0.0, 775.0));
        eprintln!("3-PRS at home: {home:?}");
        assert!((home[0] / home[1] - 1.0).abs() < 1e-9, "{home:?}");
    }

    /// Spec §11's scaling: every stiffness (E and every spring of every joint and rail) times
    /// 4 doubles every frequency; every mass (density, joint, station, carriage and platform
    /// masses and inertias) times 4 halves them. 1e-9 relative, on the 3-PRS (carriages, rails)
    /// and the Exechon (U and R joints with their own rotation frames).
    #[test]
    fn frequencies_scale_with_stiffness_and_mass() {
        fn springs(m: &mut Machine, a: f64) {
            let scale = |s: &mut covalid_machine::SpringSet| {
                for c in &mut s.components {
                    for k in c.stiffness.iter_mut().flatten() {
                        *k *= a;
                    }
                }
            };
            for limb in &mut m.limbs {
                limb.body.material.youngs_modulus_pa *= a;
                scale(&mut limb.platform_joint.translational);
                scale(&mut limb.platform_joint.rotational);
                match &mut limb.base {
                    BaseSide::Through { joint, .. } => {
                        scale(&mut joint.translational);
                        scale(&mut joint.rotational);
                    }
                    BaseSide::Rail { rail, joint, .. } => {
                        scale(&mut joint.translational);
                        scale(&mut joint.rotational);
                        scale(&mut rail.translational);
                        scale(&mut rail.rotational);
                    }
                }
            }
        }
        fn masses(m: &mut Machine, a: f64) {
            m.platform.mass_kg *= a;
            m.platform.inertia_kg_m2 *= a;
            for limb in &mut m.limbs {
                limb.body.material.density_kg_per_m3 *= a;
                limb.platform_joint.mass_kg *= a;
                for s in &mut limb.masses {
                    s.mass_kg *= a;
                }
                match &mut limb.base {
                    BaseSide::Through { joint, .. } => joint.mass_kg *= a,
                    BaseSide::Rail {
                        joint, carriage, ..
                    } => {
                        joint.mass_kg *= a;
                        carriage.mass_kg *= a;
                        carriage.inertia_kg_m2 *= a;
                    }
                }
            }
        }
        for (m, p) in [
            (prs(), pose(50.0, 30.0, 775.0)),
            (exechon(), pose(10.0, 15.0, 1000.0)),
        ] {
            let base = frequencies(&twin(&m, &p, BeamTheory::EulerBernoulli), 8);
            let mut stiff = m.clone();
            springs(&mut stiff, 4.0);
            let mut heavy = m.clone();
            masses(&mut heavy, 4.0);
            let s = frequencies(&twin(&stiff, &p, BeamTheory::EulerBernoulli), 8);
            let h = frequencies(&twin(&heavy, &p, BeamTheory::EulerBernoulli), 8);
            for j in 0..8 {
                assert!(
                    (s[j] / base[j] - 2.0).abs() < 2e-9,
                    "{} vs {}",
                    s[j],
                    base[j]
                );
                assert!(
                    (h[j] / base[j] - 0.5).abs() < 1e-9,
                    "{} vs {}",
                    h[j],
                    base[j]
                );
            }
        }
    }

    /// The Exechon's joints: a U base spring acts about the U's rotation frame (x = a1 along
    /// jb, y = a2 along the platform's i), not the limb frame, so its spring has two frames;
    /// its platform R's frame is the limb frame turned to x = i; leg B's (S base, R platform)
    /// springs have one frame. Its twin has positive, finite modes.
    #[test]
    fn the_exechon_springs_act_in_their_joints_frames() {
        let m = exechon();
        let t = twin(&m, &pose(10.0, 15.0, 1000.0), BeamTheory::EulerBernoulli);
        let joint = |kind: SpringKind| t.springs.iter().find(|s| s.kind == kind).unwrap();
        for limb in [0, 2] {
            let base = joint(SpringKind::BaseJoint { limb });
            assert_ne!(base.angular_frame, base.frame);
            assert_eq!(base.angular_frame, t.geometry.limbs[limb].base_rotation);
            assert!((base.angular_frame.column(0) - Vector3::y()).amax() < 1e-15);
            let platform = joint(SpringKind::PlatformJoint { limb });
            assert_eq!(
                platform.angular_frame,
                t.geometry.limbs[limb].platform_rotation
            );
        }
        let b = joint(SpringKind::BaseJoint { limb: 1 });
        assert_eq!(b.angular_frame, b.frame);
        let f = frequencies(&t, 12);
        eprintln!("Exechon (Zoppi Table 1, A3 springs): {f:?}");
        assert!(f.iter().all(|f| f.is_finite() && *f > 0.0));
    }

    /// A platform whose centre of mass is off A and whose tensor has products of inertia: the
    /// body sits at p + R c with the tensor R I_P0 R^T (1e-12), and `platform_motion` returns
    /// the displacement of A, u_c + theta x (A - c), not that of the centre of mass.
    #[test]
    fn a_platform_off_its_reference_point() {
        let mut m = a3();
        m.platform.centre_of_mass_m = Vector3::new(0.01, -0.02, 0.08);
        m.platform.inertia_products_kg_m2 = Vector3::new(0.1, -0.05, 0.2);
        let p = pose(40.0, 25.0, 775.0);
        let t = twin(&m, &p, BeamTheory::EulerBernoulli);
        let g = &t.geometry;
        let body = &t.bodies[t.platform];
        assert!((body.com_m - (g.p + g.rotation * m.platform.centre_of_mass_m)).amax() < 1e-15);
        let (d, o) = (m.platform.inertia_kg_m2, m.platform.inertia_products_kg_m2);
        let i0 = Matrix3::new(d.x, o.x, o.y, o.x, d.y, o.z, o.y, o.z, d.z);
        let expected = g.rotation * i0 * g.rotation.transpose();
        assert!((body.inertia_world() - expected).amax() < 1e-12);
        assert!((body.frame.determinant() - 1.0).abs() < 1e-12);
        let mut shapes = DMatrix::zeros(6 * t.bodies.len(), 1);
        let (u, theta) = (Vector3::new(1.0, 2.0, 3.0), Vector3::new(-0.5, 0.25, 2.0));
        for k in 0..3 {
            shapes[(6 * t.platform + k, 0)] = u[k];
            shapes[(6 * t.platform + 3 + k, 0)] = theta[k];
        }
        let motion = t.platform_motion(&shapes);
        let at_a = u + theta.cross(&(g.p - body.com_m));
        for k in 0..3 {
            assert!((motion[(k, 0)] - at_a[k]).abs() < 1e-15);
            assert_eq!(motion[(3 + k, 0)], theta[k]);
        }
    }

    /// The Timoshenko option needs a given section's shear coefficients; a tube has its own.
    #[test]
    fn timoshenko_needs_a_given_sections_shear_coefficients() {
        let mut m = a3();
        m.limbs[1].body.section = Section::Given {
            area_m2: 0.0064,
            ix_m4: 1.0e-5,
            iy_m4: 2.0e-5,
            torsion_m4: 1.5e-5,
            polar_m4: None,
            shear_coefficients: None,
        };
        let home = pose(0.0, 0.0, 775.0);
        let g = solve(&m, &home).unwrap();
        assert!(build(&m, BeamTheory::EulerBernoulli, &g, 10, 1).is_ok());
        let e = build(&m, BeamTheory::Timoshenko, &g, 10, 1).unwrap_err();
        assert!(
            matches!(
                e,
                TwinError::Description {
                    limb: 2,
                    joint: "body",
                    ..
                }
            ),
            "{e}"
        );
        m.limbs[1].body.section = Section::Tube {
            outer_diameter_m: 0.16,
            inner_diameter_m: 0.13,
            shear_coefficient: None,
        };
        let t = build(&m, BeamTheory::Timoshenko, &g, 10, 1).unwrap();
        assert!(frequencies(&t, 6).iter().all(|f| *f > 0.0));
    }
}
