//! The twin's own inverse position for any machine of the description, in absolute (Cartesian)
//! coordinates, and every limb's frames at the pose (docs/machine-spec.md §2 to §4, §6).
//!
//! The FE model closes each limb as a chain of joint variables. The twin does not: it places
//! every body in space by its own pose and writes each joint as geometric conditions between
//! the poses of the two sides it joins, the formulation of multibody codes in absolute
//! coordinates. The unknowns are
//!
//! - the platform's parasitic coordinates with the commanded ones fixed: the horizontal
//!   position (x, y) of A and the torsion sigma, R = Rz(psi) Rx(theta) Rz(sigma - psi) (§2);
//! - per limb, the body's pose: the position P of its front end and its orientation E (columns
//!   e1, e2, e3; e3 the body axis, from the base-side station towards the front end), and on a
//!   rail the carriage's position q along its rail.
//!
//! The equations, one row each (positions in m, directions as dot products of unit vectors,
//! rad to first order):
//!
//! ```text
//! platform joint   P - A_i = 0,  A_i = p + R a_i0                         (3 rows)
//! through station  (B_i - P) . e1 = 0, (B_i - P) . e2 = 0: B_i on the axis line (2 rows)
//! rail station     P - L e3 - (o_i + q_i e_i) = 0: the rear end on the carriage (3 rows)
//! R joint          n . (E w1) = 0, n . (E w2) = 0: its axis n on the mounting side is the
//!                  body's axis u (w1, w2 span u's normal plane, body coordinates) (2 rows)
//! U joint          a1 . (E a2) = 0: the body's second axis a2 stays perpendicular to a1 (1 row)
//! S joint          nothing
//! fixed joint      vee(skew((R L)^T E)) = 0: the body's frame locked to the platform, L its
//!                  frame in the platform's at the reference configuration (3 rows)
//! ```
//!
//! A joint's axis on its mounting side (base, carriage, platform) is the description's, turned
//! into place; the carriage runs on its rail without turning, so its joint's axis is fixed in
//! the base frame. A joint's axis on the body is a constant of the body, taken from the
//! *reference configuration* (platform level, untwisted and centred at the pose's height, each
//! body from its station to its A_i): the limb's reference joint (the base joint if it has an
//! axis, else the platform joint, spec §4) defines the body's frame there (e1 its axis made
//! perpendicular to the body, so an R's body axis is e1 and a U's a2 is e2), and a second
//! joint's body-side axis is where it lies in that frame. For an R the condition includes the
//! axis being perpendicular to the body (n . e3 = 0), which spec §4 states of every closed pose.
//!
//! A limb adds (rows - unknowns) = c_base + c_platform - 1 constraints on the platform, with
//! c = 2 (R), 1 (U), 0 (S), 3 (fixed): 1 for an RPS or PRS limb, 2 for UPR, 0 for UPS. The
//! platform has 3 unknowns, so the machine's rows exceed its unknowns by the redundant
//! constraints (2 for the Exechon, 0 for the A3). Gauss-Newton on the least-squares problem
//! (the step the minimum-norm solution of J dx = -g by SVD, a backtracking halving if the
//! residual grows) solves both the square and the redundant systems, with a central-difference
//! Jacobian; orientations are updated multiplicatively (E <- Rot(dphi) E), so the unknowns of
//! every step are small rotation vectors and no angle set can become singular.

use covalid_machine::{BaseSide, Joint, JointKind, Limb, Machine, Pose};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

use crate::TwinError;

/// Largest closure residual accepted, m (or rad): the spec's 1e-12 (§6). It is far below any
/// length the model resolves (a nanometre on metre-scale positions is 1e-9 relative) and far
/// above rounding (1e-16 m).
pub const RESIDUAL_TOLERANCE_M: f64 = 1e-12;

/// Gauss-Newton iterations allowed. The equations are smooth and the reference configuration
/// is near the solution: measured 2 to 5 to the tolerance (and one polishing step) over the
/// A3's, the 3-PRS's, the Exechon's and a Tricept's poses of the tests; 40 leaves room for a
/// far start without hiding divergence.
const MAX_ITERATIONS: usize = 40;

/// A residual at rounding, m (or rad): ten roundings of metre-scale positions. Below it a
/// polishing step has nothing to gain.
const ROUNDING_M: f64 = 1e-15;

/// Relative step of the central differences: 1e-6 of the unknowns' scale (rad, or the largest
/// limb length in m). The truncation error is of order h^2 relative, 1e-12, the rounding error
/// 1e-16 / 1e-6 = 1e-10 relative of the Jacobian; either only slows Newton's last step from
/// quadratic to a contraction of 1e-10 per step, which the tolerance check absorbs.
const DIFFERENCE_STEP: f64 = 1e-6;

/// Smallest sine between a joint's axis and the body axis for the axis to be made
/// perpendicular to the body (the limb frame's x, a second axis's body direction). Below it the
/// normalisation amplifies rounding by over 1e6 and the frame is not defined: the joint's axis
/// runs along the body, which no R or U of a 1T2R limb does (spec §4: an R is perpendicular to
/// its body at every closed pose).
const MIN_AXIS_SINE: f64 = 1e-6;

/// Smallest ratio of the closure Jacobian's smallest to largest singular value: below it the
/// pose is singular, or a joint or the platform has an idle motion the equations leave
/// undetermined (spec §6, mobility). Measured 0.07 to 0.12 at the tests' poses of the A3, the
/// 3-PRS, the Exechon and a Tricept; 1e-10 is the Jacobian's own accuracy (1e-10 relative, see
/// the central differences' step), below which no rank decision could be made.
pub const MIN_SINGULAR_RATIO: f64 = 1e-10;

/// Singular values at or below this fraction of the largest are dropped from a Gauss-Newton
/// step (the minimum-norm least-squares solution): a guard against a near-singular start, not
/// a rank decision (that is [`MIN_SINGULAR_RATIO`] at the solution).
const STEP_SINGULAR_CUTOFF: f64 = 1e-14;

/// Halvings of a Gauss-Newton step tried when the full step does not lower the residual's
/// norm: 2^-30 = 1e-9 of the step, beyond which no progress can be made in double precision.
const MAX_HALVINGS: usize = 30;

/// One limb of the twin at a pose, base frame, metres.
#[derive(Debug, Clone, PartialEq)]
pub struct TwinLimb {
    /// The base-side station: the base joint's centre B_i (through), or the carriage joint's
    /// centre C_i = o_i + q_i e_i (rail).
    pub b: Vector3<f64>,
    /// The platform joint's centre A_i = p + R a_i0 (the body's front end).
    pub a: Vector3<f64>,
    /// Arc length of the base-side station from A_i: |A_i - B_i| (through), L (rail).
    pub d_m: f64,
    /// Limb frame as columns (x_i, y_i, z_i): z_i the body axis from the station towards A_i,
    /// x_i the limb's reference axis made perpendicular to z_i, y_i = z_i x x_i (spec §4).
    pub frame: Matrix3<f64>,
    /// The base joint's rotation frame, in which its rotational springs act (spec §4).
    pub base_rotation: Matrix3<f64>,
    /// The platform joint's rotation frame.
    pub platform_rotation: Matrix3<f64>,
    /// A rail limb's rail frame (z = e_i, x the base joint's axis made perpendicular to it)
    /// and the carriage's position q_i along the rail, m; `None` for a through limb.
    pub rail: Option<(Matrix3<f64>, f64)>,
    /// The body's length L, m.
    pub length_m: f64,
}

impl TwinLimb {
    /// Unit vector from the base-side station to A_i (the body axis, z_i).
    pub fn axis(&self) -> Vector3<f64> {
        self.frame.column(2).into_owned()
    }
    /// The point at arc length `arc_m` from A_i towards the rear end C_i.
    pub fn at(&self, arc_m: f64) -> Vector3<f64> {
        self.a - arc_m * self.axis()
    }
}

/// The mechanism at a pose, as the twin finds it.
#[derive(Debug, Clone, PartialEq)]
pub struct TwinGeometry {
    /// Platform orientation (platform frame A-uvw to base frame).
    pub rotation: Matrix3<f64>,
    /// Platform reference point A, base frame, m.
    pub p: Vector3<f64>,
    /// The torsion sigma found by the inverse position, rad (the A3's closed form says it is
    /// zero; the twin does not assume it).
    pub twist_rad: f64,
    /// Largest closure residual at the solution, m (or rad).
    pub residual_m: f64,
    /// Gauss-Newton iterations taken (the polishing step included).
    pub iterations: usize,
    /// The closure Jacobian's smallest over largest singular value at the solution: the
    /// twin's distance from a singularity. Its columns are absolute coordinates (positions in
    /// m, small rotations in rad), not the joint variables of spec §6, so its value is the
    /// twin's own, not the spec's condition number.
    pub singular_ratio: f64,
    /// The limbs, in the machine's order.
    pub limbs: Vec<TwinLimb>,
}

/// The placement turn Rz(alpha) (spec §1), written out.
pub fn turn_z(angle_rad: f64) -> Matrix3<f64> {
    let (s, c) = angle_rad.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

fn turn_x(angle_rad: f64) -> Matrix3<f64> {
    let (s, c) = angle_rad.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

/// The platform's orientation R = Rz(psi) Rx(theta) Rz(sigma - psi) (spec §2).
pub fn platform_rotation(pose: &Pose, sigma_rad: f64) -> Matrix3<f64> {
    turn_z(pose.psi_rad) * turn_x(pose.theta_rad) * turn_z(sigma_rad - pose.psi_rad)
}

/// Rotation by the rotation vector `phi` (Rodrigues), exact at zero.
fn rotation_vector(phi: &Vector3<f64>) -> Matrix3<f64> {
    let angle = phi.norm();
    if angle == 0.0 {
        return Matrix3::identity();
    }
    let k = (phi / angle).cross_matrix();
    Matrix3::identity() + k * angle.sin() + k * k * (1.0 - angle.cos())
}

/// `v` made perpendicular to the unit `axis` and normalised, if it is not (nearly) along it.
fn perpendicular(v: &Vector3<f64>, axis: &Vector3<f64>) -> Option<Vector3<f64>> {
    let w = v - v.dot(axis) * axis;
    (w.norm() >= MIN_AXIS_SINE * v.norm()).then(|| w.normalize())
}

/// Two unit vectors completing the unit `u` to an orthonormal basis.
fn complement(u: &Vector3<f64>) -> [Vector3<f64>; 2] {
    // The coordinate axis least aligned with u keeps the cross product well away from zero.
    let a = u.abs();
    let pick = if a.x <= a.y && a.x <= a.z {
        Vector3::x()
    } else if a.y <= a.z {
        Vector3::y()
    } else {
        Vector3::z()
    };
    let w1 = u.cross(&pick).normalize();
    [w1, u.cross(&w1)]
}

/// The frame (x, y = normalise(z_axis x x), x x y) of a joint axis x (spec §4: an R's rotation
/// frame with x its axis; a U's with x = a1 and y = a2).
fn axis_frame(x: &Vector3<f64>, z_axis: &Vector3<f64>) -> Matrix3<f64> {
    let y = z_axis.cross(x).normalize();
    Matrix3::from_columns(&[*x, y, x.cross(&y)])
}

/// A joint as the twin reads it: its kind with its axis, unit, in the placement frame of its
/// mounting side.
#[derive(Debug, Clone, Copy)]
enum Mount {
    R(Vector3<f64>),
    U(Vector3<f64>),
    S,
    Fixed,
}

impl Mount {
    fn axis(&self) -> Option<Vector3<f64>> {
        match *self {
            Mount::R(a) | Mount::U(a) => Some(a),
            Mount::S | Mount::Fixed => None,
        }
    }
}

/// The joint's kind and its axis turned into the side's frame by `placement`, refusing what the
/// description does not allow (an R or U without an axis, a zero-length axis).
fn mount(
    joint: &Joint,
    placement: &Matrix3<f64>,
    limb: usize,
    name: &'static str,
) -> Result<Mount, TwinError> {
    let axis = || {
        let Some(a) = joint.axis else {
            return Err(TwinError::description(
                limb,
                name,
                "an R or U joint needs its axis (`axis`)",
            ));
        };
        let n = a.norm();
        if !(n > 0.0 && n.is_finite()) {
            return Err(TwinError::description(
                limb,
                name,
                "its axis (`axis`) has zero or non-finite length",
            ));
        }
        Ok(placement * (a / n))
    };
    Ok(match joint.kind {
        JointKind::R => Mount::R(axis()?),
        JointKind::U => Mount::U(axis()?),
        JointKind::S => Mount::S,
        JointKind::Fixed => Mount::Fixed,
    })
}

/// Where a limb's body meets the base.
#[derive(Debug, Clone, Copy)]
enum Station {
    /// Through its base joint at B_i, base frame.
    Through { b: Vector3<f64> },
    /// On a carriage at o_i + q e_i (unit e_i), base frame; `x_axis` the rail's own reference
    /// for the rail frame, unit.
    Rail {
        origin: Vector3<f64>,
        direction: Vector3<f64>,
        x_axis: Option<Vector3<f64>>,
    },
}

/// Which axis gives a limb its frame's x (spec §4).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Reference {
    /// The base joint's (R axis, U's a1), fixed in the base frame.
    Base,
    /// The platform joint's (R axis, U's a1), turning with the platform.
    Platform,
    /// A fixed platform joint on an S: the platform placement frame's r axis, turning with the
    /// platform (the spec gives no axis here; see [`solve`]).
    PlatformRadial,
}

/// A joint's condition between the mounting side (frame S: the identity for the base and a
/// carriage, R for the platform) and the body (frame E).
#[derive(Debug, Clone, Copy)]
enum Condition {
    /// S: none.
    Free,
    /// R: the mounted axis (side frame) is the body's axis, whose normal plane `across` spans
    /// (body coordinates).
    Common {
        mounted: Vector3<f64>,
        across: [Vector3<f64>; 2],
    },
    /// U: the mounted first axis a1 (side frame) perpendicular to the body's second axis a2
    /// (body coordinates).
    Perpendicular {
        mounted: Vector3<f64>,
        second: Vector3<f64>,
    },
    /// Fixed: the body's frame in the side's frame.
    Locked { body_in_side: Matrix3<f64> },
}

impl Condition {
    fn rows(&self) -> usize {
        match self {
            Condition::Free => 0,
            Condition::Perpendicular { .. } => 1,
            Condition::Common { .. } => 2,
            Condition::Locked { .. } => 3,
        }
    }

    fn residuals(&self, side: &Matrix3<f64>, body: &Matrix3<f64>, out: &mut Vec<f64>) {
        match self {
            Condition::Free => {}
            Condition::Common { mounted, across } => {
                let n = side * mounted;
                out.extend(across.iter().map(|w| n.dot(&(body * w))));
            }
            Condition::Perpendicular { mounted, second } => {
                out.push((side * mounted).dot(&(body * second)));
            }
            Condition::Locked { body_in_side } => {
                // The small rotation from the locked frame to the body's: vee of the skew part.
                let m = (side * body_in_side).transpose() * body;
                out.push(0.5 * (m[(2, 1)] - m[(1, 2)]));
                out.push(0.5 * (m[(0, 2)] - m[(2, 0)]));
                out.push(0.5 * (m[(1, 0)] - m[(0, 1)]));
            }
        }
    }
}

/// One limb prepared for the closure: the description's numbers turned into place, and the
/// body's constants from the reference configuration.
#[derive(Debug, Clone)]
struct LimbModel {
    base: Mount,
    platform: Mount,
    /// A_i's position in the platform frame, a_i0.
    a0: Vector3<f64>,
    /// The platform placement turn Rz(alpha_i), for the platform radial reference.
    placement: Matrix3<f64>,
    station: Station,
    length: f64,
    reference: Reference,
    base_condition: Condition,
    platform_condition: Condition,
}

/// The body's pose in the closure.
#[derive(Debug, Clone, Copy)]
struct BodyState {
    /// Its front end P, base frame.
    front: Vector3<f64>,
    /// Its orientation: columns e1, e2, e3 (e3 the body axis towards the front end).
    frame: Matrix3<f64>,
    /// A rail limb's carriage position q along the rail, m (0 for a through limb).
    q: f64,
}

#[derive(Debug, Clone)]
struct State {
    x: f64,
    y: f64,
    sigma: f64,
    bodies: Vec<BodyState>,
}

/// The carriage position on the base side of the body with |A - C| = L, C = o + q e: the
/// root of the quadratic with (A - C) . e > 0. Where no root exists (the rail passes farther
/// than L from A) the foot of A on the rail, a start Newton may still move from.
fn carriage_start(a: &Vector3<f64>, origin: &Vector3<f64>, e: &Vector3<f64>, l: f64) -> f64 {
    let r = a - origin;
    let along = r.dot(e);
    let across2 = (r - along * e).norm_squared();
    along - (l * l - across2).max(0.0).sqrt()
}

struct Problem<'a> {
    pose: &'a Pose,
    limbs: Vec<LimbModel>,
    /// Where each limb's unknowns start in the unknown vector (after the platform's 3).
    offsets: Vec<usize>,
    unknowns: usize,
    /// Per residual row: the limb (0-based) and the joint it belongs to.
    labels: Vec<(usize, &'static str)>,
    /// The largest limb length, the scale of positions.
    scale: f64,
}

impl Problem<'_> {
    fn platform(&self, state: &State) -> (Matrix3<f64>, Vector3<f64>) {
        (
            platform_rotation(self.pose, state.sigma),
            Vector3::new(state.x, state.y, self.pose.z_m),
        )
    }

    fn residuals(&self, state: &State) -> DVector<f64> {
        let (r, p) = self.platform(state);
        let mut out = Vec::with_capacity(self.labels.len());
        let identity = Matrix3::identity();
        for (lm, body) in self.limbs.iter().zip(&state.bodies) {
            let a = p + r * lm.a0;
            out.extend((body.front - a).iter());
            let e = &body.frame;
            match lm.station {
                Station::Through { b } => {
                    let rel = b - body.front;
                    out.push(rel.dot(&e.column(0)));
                    out.push(rel.dot(&e.column(1)));
                }
                Station::Rail {
                    origin, direction, ..
                } => {
                    let rear = body.front - lm.length * e.column(2);
                    out.extend((rear - (origin + body.q * direction)).iter());
                }
            }
            lm.base_condition.residuals(&identity, e, &mut out);
            lm.platform_condition.residuals(&r, e, &mut out);
        }
        DVector::from_vec(out)
    }

    /// `state` moved by `step` (the platform's x, y, sigma, then per limb dP, dphi and dq).
    fn apply(&self, state: &State, step: &DVector<f64>) -> State {
        let mut next = state.clone();
        next.x += step[0];
        next.y += step[1];
        next.sigma += step[2];
        for (i, body) in next.bodies.iter_mut().enumerate() {
            let o = self.offsets[i];
            body.front += Vector3::new(step[o], step[o + 1], step[o + 2]);
            let phi = Vector3::new(step[o + 3], step[o + 4], step[o + 5]);
            body.frame = rotation_vector(&phi) * body.frame;
            if matches!(self.limbs[i].station, Station::Rail { .. }) {
                body.q += step[o + 6];
            }
        }
        next
    }

    /// The unknown's scale for its difference step: positions in m scale with the machine,
    /// angles do not.
    fn unknown_scale(&self, k: usize) -> f64 {
        if k < 2 {
            return self.scale;
        }
        if k == 2 {
            return 1.0;
        }
        let limb = self.offsets.iter().rposition(|&o| o <= k).unwrap_or(0);
        match k - self.offsets[limb] {
            0..=2 | 6 => self.scale,
            _ => 1.0,
        }
    }

    fn jacobian(&self, state: &State) -> DMatrix<f64> {
        let mut jac = DMatrix::zeros(self.labels.len(), self.unknowns);
        for k in 0..self.unknowns {
            let h = DIFFERENCE_STEP * self.unknown_scale(k);
            let mut step = DVector::zeros(self.unknowns);
            step[k] = h;
            let up = self.residuals(&self.apply(state, &step));
            step[k] = -h;
            let down = self.residuals(&self.apply(state, &step));
            jac.set_column(k, &((up - down) / (2.0 * h)));
        }
        jac
    }
}

/// The largest residual's size; infinite if any is not finite (a degenerate start), which
/// `amax` alone would pass over.
fn largest(g: &DVector<f64>) -> f64 {
    if g.iter().all(|v| v.is_finite()) {
        g.amax()
    } else {
        f64::INFINITY
    }
}

/// Read one limb of the description and prepare its closure at the reference configuration
/// (platform level, untwisted, A at (0, 0, z)).
fn prepare(limb: &Limb, index: usize, z_m: f64) -> Result<LimbModel, TwinError> {
    let placement = turn_z(limb.angle_rad);
    let length = limb.body.length_m;
    if !(length > 0.0 && length.is_finite()) {
        return Err(TwinError::description(
            index,
            "body",
            "its length (`length_m`) must be positive",
        ));
    }
    let (base_joint, station) = match &limb.base {
        BaseSide::Through { joint, .. } => (
            joint,
            Station::Through {
                b: placement * joint.point_m,
            },
        ),
        BaseSide::Rail { rail, joint, .. } => {
            let n = rail.direction.norm();
            if !(n > 0.0 && n.is_finite()) {
                return Err(TwinError::description(
                    index,
                    "rail",
                    "its direction (`direction`) has zero or non-finite length",
                ));
            }
            let x_axis = match rail.x_axis {
                Some(x) if !(x.norm() > 0.0 && x.norm().is_finite()) => {
                    return Err(TwinError::description(
                        index,
                        "rail",
                        "its `x_axis` has zero or non-finite length",
                    ));
                }
                Some(x) => Some(placement * x.normalize()),
                None => None,
            };
            (
                joint,
                Station::Rail {
                    origin: placement * rail.origin_m,
                    direction: placement * (rail.direction / n),
                    x_axis,
                },
            )
        }
    };
    let base = mount(base_joint, &placement, index, "base joint")?;
    let platform = mount(&limb.platform_joint, &placement, index, "platform joint")?;
    if matches!(base, Mount::Fixed) {
        return Err(TwinError::description(
            index,
            "base joint",
            "a base joint must be R, U or S (spec §3); `fixed` leaves the body no slide or \
             carriage to close on",
        ));
    }
    if let Station::Rail { x_axis: None, .. } = station
        && base.axis().is_none()
    {
        return Err(TwinError::description(
            index,
            "rail",
            "an S joint on the carriage has no axis for the rail frame's x: the rail's \
             `x_axis` is required (spec §4)",
        ));
    }
    let reference = match (base, platform) {
        (Mount::R(_) | Mount::U(_), _) => Reference::Base,
        (_, Mount::R(_) | Mount::U(_)) => Reference::Platform,
        (_, Mount::Fixed) => Reference::PlatformRadial,
        _ => return Err(TwinError::IdleSpin { limb: index + 1 }),
    };

    // The reference configuration: R = I, p = (0, 0, z).
    let a0 = placement * limb.platform_joint.point_m;
    let a_ref = Vector3::new(0.0, 0.0, z_m) + a0;
    let station_ref = match station {
        Station::Through { b } => b,
        Station::Rail {
            origin, direction, ..
        } => origin + carriage_start(&a_ref, &origin, &direction, length) * direction,
    };
    let along = a_ref - station_ref;
    if along.norm() == 0.0 {
        return Err(TwinError::description(
            index,
            "base joint",
            "its centre coincides with the platform joint's at the reference configuration",
        ));
    }
    let z = along.normalize();
    let source = match reference {
        Reference::Base => base.axis(),
        Reference::Platform => platform.axis(),
        Reference::PlatformRadial => Some(placement.column(0).into_owned()),
    }
    .expect("the reference joint has an axis");
    let name = match reference {
        Reference::Base => "base joint",
        _ => "platform joint",
    };
    let along_body = || {
        TwinError::description(
            index,
            name,
            "its axis lies along the body at the reference configuration (spec §4 makes it \
             perpendicular to the body; it cannot be)",
        )
    };
    let e1 = perpendicular(&source, &z).ok_or_else(along_body)?;
    let frame_ref = Matrix3::from_columns(&[e1, z.cross(&e1), z]);

    // A joint's body-side axis in body coordinates: exact unit axes for the reference joint,
    // else where the joint's axis lies in the reference frame.
    let condition = |m: Mount, is_reference: bool, name: &'static str| {
        let along_body = || {
            TwinError::description(
                index,
                name,
                "its axis lies along the body at the reference configuration",
            )
        };
        Ok(match m {
            Mount::S => Condition::Free,
            Mount::Fixed => Condition::Locked {
                body_in_side: frame_ref,
            },
            Mount::R(n) => {
                let u = if is_reference {
                    Vector3::x()
                } else {
                    frame_ref.transpose() * perpendicular(&n, &z).ok_or_else(along_body)?
                };
                Condition::Common {
                    mounted: n,
                    across: if is_reference {
                        [Vector3::y(), Vector3::z()]
                    } else {
                        complement(&u)
                    },
                }
            }
            Mount::U(a1) => {
                let second = if is_reference {
                    Vector3::y()
                } else {
                    let a2 = z.cross(&a1);
                    if a2.norm() < MIN_AXIS_SINE {
                        return Err(along_body());
                    }
                    frame_ref.transpose() * a2.normalize()
                };
                Condition::Perpendicular {
                    mounted: a1,
                    second,
                }
            }
        })
    };
    Ok(LimbModel {
        base,
        platform,
        a0,
        placement,
        station,
        length,
        reference,
        base_condition: condition(base, reference == Reference::Base, "base joint")?,
        platform_condition: condition(
            platform,
            reference == Reference::Platform,
            "platform joint",
        )?,
    })
}

/// The body's start at the platform's start (x = y = sigma = 0 with the commanded tilt): its
/// front end at A_i, its axis from the station to A_i, e1 its reference axis made perpendicular
/// (a locked body: the platform's turn of its reference frame).
fn start(lm: &LimbModel, r: &Matrix3<f64>, p: &Vector3<f64>) -> BodyState {
    let a = p + r * lm.a0;
    let (station, q) = match lm.station {
        Station::Through { b } => (b, 0.0),
        Station::Rail {
            origin, direction, ..
        } => {
            let q = carriage_start(&a, &origin, &direction, lm.length);
            (origin + q * direction, q)
        }
    };
    if let Condition::Locked { body_in_side } = lm.platform_condition {
        return BodyState {
            front: a,
            frame: r * body_in_side,
            q,
        };
    }
    let z = (a - station).normalize();
    let source = match lm.reference {
        Reference::Base => lm.base.axis().expect("the reference joint has an axis"),
        Reference::Platform => r * lm.platform.axis().expect("the reference joint has an axis"),
        Reference::PlatformRadial => r * lm.placement.column(0),
    };
    let frame = match perpendicular(&source, &z) {
        Some(e1) if z.iter().all(|v| v.is_finite()) => {
            Matrix3::from_columns(&[e1, z.cross(&e1), z])
        }
        // A start where the axis runs along the body: the reference frame's, which Newton
        // turns into place.
        _ => Matrix3::identity(),
    };
    BodyState { front: a, frame, q }
}

/// Solve the twin's inverse position of `machine` at `pose` and return every limb's frames.
///
/// Refuses (each naming the limb and the joint): a description the closure cannot read (an R
/// or U without an axis, a zero-length axis or rail, a fixed base joint, an S on a carriage
/// without the rail's `x_axis`); a limb that spins about its own axis (S and S); limbs that
/// leave the platform more than the commanded freedoms (fewer closure rows than unknowns); a
/// closure that does not reach [`RESIDUAL_TOLERANCE_M`], naming the limb and joint of the
/// largest residual; a singular closure Jacobian ([`MIN_SINGULAR_RATIO`]); a through limb with
/// d_i = (A_i - B_i) . z outside (0, L); a carriage on the platform side of its body.
///
/// Decided where the spec is silent: a second joint's body-side axis (a limb with two axes, as
/// the Exechon's UPR) is where that joint's axis lies at the reference configuration; a fixed
/// platform joint locks the body at its reference-configuration orientation relative to the
/// platform, and on an S base the limb frame's x is then the platform placement frame's r axis
/// made perpendicular to the body.
pub fn solve(machine: &Machine, pose: &Pose) -> Result<TwinGeometry, TwinError> {
    let limbs: Vec<LimbModel> = machine
        .limbs
        .iter()
        .enumerate()
        .map(|(i, l)| prepare(l, i, pose.z_m))
        .collect::<Result<_, _>>()?;
    let mut offsets = Vec::with_capacity(limbs.len());
    let mut labels = Vec::new();
    let mut unknowns = 3;
    for (i, lm) in limbs.iter().enumerate() {
        offsets.push(unknowns);
        let (station_rows, station_unknowns) = match lm.station {
            Station::Through { .. } => (2, 6),
            Station::Rail { .. } => (3, 7),
        };
        unknowns += station_unknowns;
        labels.extend(std::iter::repeat_n((i, "platform joint"), 3));
        labels.extend(std::iter::repeat_n(
            (i, "base joint"),
            station_rows + lm.base_condition.rows(),
        ));
        labels.extend(std::iter::repeat_n(
            (i, "platform joint"),
            lm.platform_condition.rows(),
        ));
    }
    if labels.len() < unknowns {
        return Err(TwinError::Mobility {
            rows: labels.len(),
            unknowns,
        });
    }
    let scale = machine
        .limbs
        .iter()
        .map(|l| l.body.length_m)
        .fold(0.0, f64::max);
    let problem = Problem {
        pose,
        limbs,
        offsets,
        unknowns,
        labels,
        scale,
    };

    let mut state = State {
        x: 0.0,
        y: 0.0,
        sigma: 0.0,
        bodies: Vec::new(),
    };
    let (r0, p0) = problem.platform(&state);
    state.bodies = problem.limbs.iter().map(|lm| start(lm, &r0, &p0)).collect();

    let mut g = problem.residuals(&state);
    let mut iterations = 0;
    // Once within the tolerance, one more step: Newton's quadratic convergence takes a residual
    // of 1e-12 to rounding, so the solution does not depend on which side of the tolerance an
    // iterate happened to fall (no step below ROUNDING_M, where there is nothing to gain).
    let mut polished = false;
    loop {
        let within = largest(&g) <= RESIDUAL_TOLERANCE_M;
        if (within && (polished || largest(&g) <= ROUNDING_M)) || iterations == MAX_ITERATIONS {
            break;
        }
        iterations += 1;
        polished = within;
        let jac = problem.jacobian(&state);
        let svd = jac.svd(true, true);
        let cutoff = STEP_SINGULAR_CUTOFF * svd.singular_values.max();
        let Ok(step) = svd.solve(&(-&g), cutoff) else {
            break;
        };
        // Backtracking: the full Gauss-Newton step unless it raises the residual's norm.
        let mut t = 1.0;
        let mut accepted = None;
        for _ in 0..=MAX_HALVINGS {
            let trial = problem.apply(&state, &(&step * t));
            let gt = problem.residuals(&trial);
            if gt.norm() < g.norm() {
                accepted = Some((trial, gt));
                break;
            }
            t *= 0.5;
        }
        let Some((next, gn)) = accepted else {
            break;
        };
        state = next;
        g = gn;
    }
    let residual = largest(&g);
    if residual.is_nan() || residual > RESIDUAL_TOLERANCE_M {
        let worst = g.iamax();
        let (limb, joint) = problem.labels[worst];
        return Err(TwinError::Kinematics {
            limb: limb + 1,
            joint,
            residual_m: residual,
        });
    }
    let singular = problem.jacobian(&state).singular_values();
    let ratio = singular.min() / singular.max();
    if ratio.is_nan() || ratio < MIN_SINGULAR_RATIO {
        return Err(TwinError::Singular { ratio });
    }

    let (rotation, p) = problem.platform(&state);
    let mut out = Vec::with_capacity(problem.limbs.len());
    for (i, (lm, body)) in problem.limbs.iter().zip(&state.bodies).enumerate() {
        out.push(limb_at(lm, i, body, &rotation, &p)?);
    }
    Ok(TwinGeometry {
        rotation,
        p,
        twist_rad: state.sigma,
        residual_m: residual,
        iterations,
        singular_ratio: ratio,
        limbs: out,
    })
}

/// A closed limb's points and frames (spec §4), refusing a pose out of the limb's reach.
fn limb_at(
    lm: &LimbModel,
    index: usize,
    body: &BodyState,
    rotation: &Matrix3<f64>,
    p: &Vector3<f64>,
) -> Result<TwinLimb, TwinError> {
    let a = p + rotation * lm.a0;
    let (b, d, rail) = match lm.station {
        Station::Through { b } => {
            // Signed along the body: B_i behind the front end is d_i > 0 (spec §6's branch).
            let d = (a - b).norm() * (a - b).dot(&body.frame.column(2)).signum();
            if !(d > 0.0 && d < lm.length) {
                return Err(TwinError::Unreachable {
                    limb: index + 1,
                    d_mm: d * 1e3,
                    length_mm: lm.length * 1e3,
                });
            }
            (b, d, None)
        }
        Station::Rail {
            origin, direction, ..
        } => {
            let c = origin + body.q * direction;
            let along = (a - c).dot(&direction);
            if along.is_nan() || along <= 0.0 {
                return Err(TwinError::Branch {
                    limb: index + 1,
                    along_rail_mm: along * 1e3,
                });
            }
            (c, lm.length, Some((direction, body.q)))
        }
    };
    let z = (a - b).normalize();
    let source = match lm.reference {
        Reference::Base => lm.base.axis().expect("the reference joint has an axis"),
        Reference::Platform => {
            rotation * lm.platform.axis().expect("the reference joint has an axis")
        }
        Reference::PlatformRadial => rotation * lm.placement.column(0),
    };
    let name = if lm.reference == Reference::Base {
        "base joint"
    } else {
        "platform joint"
    };
    let x = perpendicular(&source, &z).ok_or_else(|| {
        TwinError::description(
            index,
            name,
            "its axis lies along the body at this pose: the limb frame is not defined",
        )
    })?;
    let frame = Matrix3::from_columns(&[x, z.cross(&x), z]);
    // Rotation frames (spec §4). An R that gives the limb its x has the limb frame itself (its
    // axis is x_i at a closed pose; the spec says so of the base R): the twin uses that very
    // matrix, so that the joint's two frames compare equal and rapier gets one joint.
    let base_rotation = match lm.base {
        Mount::U(a1) => axis_frame(&a1, &z),
        Mount::R(_) | Mount::S | Mount::Fixed => frame,
    };
    let platform_rotation = match lm.platform {
        Mount::R(n) if lm.reference != Reference::Platform => axis_frame(&(rotation * n), &z),
        Mount::U(a1) => axis_frame(&(rotation * a1), &z),
        Mount::R(_) | Mount::S | Mount::Fixed => frame,
    };
    let rail = match (rail, lm.station) {
        (Some((e, q)), Station::Rail { x_axis: rail_x, .. }) => {
            let source = lm.base.axis().or(rail_x).expect("checked in prepare");
            let x = perpendicular(&source, &e).ok_or_else(|| {
                TwinError::description(
                    index,
                    "rail",
                    "the base joint's axis (or the rail's `x_axis`) lies along the rail",
                )
            })?;
            Some((Matrix3::from_columns(&[x, e.cross(&x), e]), q))
        }
        _ => None,
    };
    Ok(TwinLimb {
        b,
        a,
        d_m: d,
        frame,
        base_rotation,
        platform_rotation,
        rail,
        length_m: lm.length,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_machines::{
        ZOPPI_TABLE_1, a3, exechon, exechon_scenario, pose, prs, z3_scenario,
    };
    use covalid_machine::Pose;

    /// Poses written by hand: home, the work plane's edge at three azimuths (one past 180 deg,
    /// one negative), and lower and higher planes with odd angles.
    fn poses() -> Vec<Pose> {
        vec![
            pose(0.0, 0.0, 775.0),
            pose(0.0, 40.0, 775.0),
            pose(60.0, 40.0, 775.0),
            pose(17.0, 23.0, 700.0),
            pose(-135.0, 35.0, 850.0),
            pose(250.0, 12.0, 650.0),
            pose(95.0, 30.0, 775.0),
        ]
    }

    /// The A3's closed form of Eq. 3 (a3-model-spec.md §1): sigma = 0, p_x = r_p (1 - cos
    /// theta) sin(2 psi) / 2, p_y = r_p (1 - cos theta) cos(2 psi) / 2.
    fn closed_form(pose: &Pose) -> (f64, f64) {
        let rp = 0.25;
        let k = rp * (1.0 - pose.theta_rad.cos()) / 2.0;
        (
            k * (2.0 * pose.psi_rad).sin(),
            k * (2.0 * pose.psi_rad).cos(),
        )
    }

    fn assert_orthonormal(m: &Matrix3<f64>, what: &str) {
        let e = (m.transpose() * m - Matrix3::identity()).amax();
        assert!(e < 1e-14, "{what}: not orthonormal by {e:e}");
        assert!(
            (m.determinant() - 1.0).abs() < 1e-14,
            "{what}: not right-handed"
        );
    }

    /// The twin finds the A3's closed form without being told it: the torsion zero and Eq. 3's
    /// parasitic shift to 1e-12 (m, rad), the closure residual under 1e-12, the R-plane
    /// condition (A_i - B_i) . x_i = 0 of the spec to 1e-12, and every frame orthonormal
    /// (1e-14: a few roundings of unit vectors). Measured: 4 to 5 iterations, residuals at
    /// 1e-16.
    #[test]
    fn the_a3_closes_on_its_closed_form() {
        let machine = a3();
        for pose in poses() {
            let g = solve(&machine, &pose).unwrap();
            let (px, py) = closed_form(&pose);
            eprintln!(
                "A3 {pose:?}: {} iterations, residual {:.1e}, sigma {:.1e}, dp ({:.1e}, {:.1e})",
                g.iterations,
                g.residual_m,
                g.twist_rad,
                g.p.x - px,
                g.p.y - py
            );
            assert!(g.residual_m <= RESIDUAL_TOLERANCE_M);
            assert!(g.twist_rad.abs() < 1e-12, "{pose:?}: sigma {}", g.twist_rad);
            assert!((g.p.x - px).abs() < 1e-12 && (g.p.y - py).abs() < 1e-12);
            assert_eq!(g.p.z, pose.z_m);
            assert!(g.iterations <= 8, "{} iterations", g.iterations);
            let r = platform_rotation(&pose, 0.0);
            assert!((g.rotation - r).amax() < 1e-12);
            for (i, l) in g.limbs.iter().enumerate() {
                let revolute = turn_z(machine.limbs[i].angle_rad) * Vector3::y();
                assert!((l.a - l.b).dot(&revolute).abs() < 1e-12, "limb {i}");
                assert!((l.frame.column(0) - revolute).amax() < 1e-12);
                assert!((l.d_m - (l.a - l.b).norm()).abs() < 1e-15);
                assert!(l.d_m > 0.0 && l.d_m < l.length_m);
                assert_orthonormal(&l.frame, "limb frame");
                // The base R's rotation frame is the limb frame itself; the S joint's too.
                assert_eq!(l.base_rotation, l.frame);
                assert_eq!(l.platform_rotation, l.frame);
                assert!(l.rail.is_none());
                assert!((l.at(l.d_m) - l.b).amax() < 1e-15);
            }
        }
    }

    /// The 3-PRS on the A3's r_p (vertical rails at r_b = 314 mm, docs/machines.md, z3-3prs) has the
    /// A3's parasitic motion exactly (docs/machines.md, "3-PRS kinematics": its R-plane condition A_i . x_i = 0
    /// is the A3's), to 1e-12; its carriages sit where the closed form of docs/machines.md puts them,
    /// q_i = A_iz - sqrt(l^2 - (r_b - rho_i)^2) with rho_i = A_i . e_ri, to 1e-12; each link
    /// is L long and the carriage is on the base side.
    #[test]
    fn the_3_prs_has_the_a3s_parasitic_motion() {
        let machine = prs();
        let link = machine.limbs[0].body.length_m;
        for pose in poses() {
            let g = solve(&machine, &pose).unwrap();
            let (px, py) = closed_form(&pose);
            eprintln!(
                "3-PRS {pose:?}: {} iterations, residual {:.1e}",
                g.iterations, g.residual_m
            );
            assert!(g.twist_rad.abs() < 1e-12, "{pose:?}: sigma {}", g.twist_rad);
            assert!((g.p.x - px).abs() < 1e-12 && (g.p.y - py).abs() < 1e-12);
            for (i, l) in g.limbs.iter().enumerate() {
                let place = turn_z(machine.limbs[i].angle_rad);
                let radial = place * Vector3::x();
                let rho = l.a.dot(&radial);
                let q = l.a.z - (link * link - (0.314 - rho).powi(2)).sqrt();
                let (rail_frame, q_twin) = l.rail.unwrap();
                assert!((q_twin - q).abs() < 1e-12, "limb {i}: q {q_twin} vs {q}");
                assert!(((l.a - l.b).norm() - link).abs() < 1e-12);
                assert!((l.b - (0.314 * radial + q * Vector3::z())).amax() < 1e-12);
                assert!((l.a - l.b).dot(&Vector3::z()) > 0.0);
                assert_eq!(l.d_m, link);
                // The rail frame: z up the rail, x the carriage R's axis (tangential).
                assert!((rail_frame.column(2) - Vector3::z()).amax() < 1e-15);
                assert!((rail_frame.column(0) - place * Vector3::y()).amax() < 1e-15);
                assert_orthonormal(&rail_frame, "rail frame");
                assert_orthonormal(&l.frame, "limb frame");
            }
        }
    }

    /// Zoppi's closed forms (docs/machines.md, "Exechon kinematics") at a pose e = (alpha, beta, h) of the Table 1
    /// machine with l12 = 0: the rotation R = Ry(alpha - pi/2) Rx(beta), the reference point
    /// OP, and the leg lengths q_A, q_B, q_C.
    struct Zoppi {
        rotation: Matrix3<f64>,
        op: Vector3<f64>,
        legs: [f64; 3],
    }

    fn zoppi(table: &[f64; 10], alpha: f64, beta: f64, h: f64) -> Zoppi {
        let [d_a, d_b, d_c, p_a, p_b, p_c, h_a, h_c, _, _] = *table;
        let (sa, ca) = alpha.sin_cos();
        let (sb, cb) = beta.sin_cos();
        let ry = |g: f64| {
            let (s, c) = g.sin_cos();
            Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
        };
        let rotation = ry(alpha - std::f64::consts::FRAC_PI_2) * turn_x(beta);
        let inner = h * cb - ca * d_b * sb * sb;
        let op = Vector3::new(-ca * inner, (-h - ca * d_b * cb) * sb, sa * inner);
        let t1 = d_b * sa - p_b;
        let t2 = d_b * ca * cb + h;
        let t3 = d_b * ca - t2 * cb;
        let leg = |d: f64, p: f64, hl: f64| {
            ((t3 - p * sb - hl * cb).powi(2) + (t2 * sb - p * cb + hl * sb + d).powi(2)).sqrt()
        };
        Zoppi {
            rotation,
            op,
            legs: [leg(d_a, p_a, h_a), t1.hypot(t2), leg(d_c, p_c, h_c)],
        }
    }

    /// Our pose (psi, theta, z) of Zoppi's e: the platform normal w = R e_z = (sin psi sin
    /// theta, -cos psi sin theta, cos theta) and the height of the reference point.
    fn our_pose(z: &Zoppi) -> Pose {
        let w = z.rotation.column(2);
        Pose {
            psi_rad: w.x.atan2(-w.y),
            theta_rad: w.z.clamp(-1.0, 1.0).acos(),
            z_m: z.op.z,
        }
    }

    /// The Exechon of Zoppi's Table 1 against Zoppi's closed forms, at home and at poses
    /// around it (alpha 90 deg +- 20, beta +- 25 deg, h 0.9 to 1.3 m): the twin's platform
    /// orientation and position and its three leg lengths d_i equal Zoppi's R, OP and q_L to
    /// 1e-11 (the closure's 1e-12 on lever arms of about a metre, with margin). Its closure
    /// is redundant (23 equations, 21 unknowns) and still closes to 1e-12 by least squares.
    #[test]
    fn the_exechon_matches_zoppis_closed_forms() {
        let machine = exechon();
        let d = f64::to_radians;
        for (alpha, beta, h) in [
            (90.0, 0.0, 1.0),
            (75.0, 0.0, 1.1),
            (90.0, 20.0, 1.0),
            (105.0, -15.0, 1.2),
            (70.0, 25.0, 0.9),
            (110.0, 10.0, 1.3),
        ] {
            let z = zoppi(&ZOPPI_TABLE_1, d(alpha), d(beta), h);
            let g = solve(&machine, &our_pose(&z)).unwrap();
            eprintln!(
                "Exechon alpha {alpha} beta {beta} h {h}: {} iterations, residual {:.1e}, \
                 sigma {:.4} deg",
                g.iterations,
                g.residual_m,
                g.twist_rad.to_degrees()
            );
            assert!(
                (g.rotation - z.rotation).amax() < 1e-11,
                "{alpha} {beta} {h}"
            );
            assert!((g.p - z.op).amax() < 1e-11, "{:?} vs {:?}", g.p, z.op);
            for (l, q) in g.limbs.iter().zip(z.legs) {
                assert!((l.d_m - q).abs() < 1e-11, "d {} vs q {q}", l.d_m);
                assert_orthonormal(&l.frame, "limb frame");
                assert_orthonormal(&l.base_rotation, "base rotation frame");
                assert_orthonormal(&l.platform_rotation, "platform rotation frame");
            }
            // Legs A and C: the base U's rotation frame has x = a1 = jb and y = a2, which is
            // parallel to the platform R axis i (Zoppi's kA2 = kA4); the platform R's frame
            // has x = i. Leg B: the base S's frame is the limb frame, whose x is the platform
            // R's axis j (the limb's reference axis, spec §4), the R's frame the limb frame.
            let i = g.rotation.column(0).into_owned();
            let j = g.rotation.column(1).into_owned();
            for leg in [0, 2] {
                let l = &g.limbs[leg];
                assert!((l.base_rotation.column(0) - Vector3::y()).amax() < 1e-15);
                assert!(l.base_rotation.column(1).cross(&i).amax() < 1e-11);
                assert!((l.platform_rotation.column(0) - i).amax() < 1e-15);
                assert!(l.axis().dot(&i).abs() < 1e-11);
            }
            let b = &g.limbs[1];
            assert!((b.frame.column(0) - j).amax() < 1e-11);
            assert_eq!(b.base_rotation, b.frame);
            assert_eq!(b.platform_rotation, b.frame);
        }
    }

    /// Zoppi's Table 2: for the tool point S = (0.02, 0.7, 1.02) the assembly δ1B = δ2B = +1
    /// (the one of the twin's branch: the platform above the base, turned 4.5 deg about its
    /// normal) has sin alpha = 0.9661, cos alpha = 0.2584, sin beta = -0.5476, cos beta =
    /// 0.8367, h = 1.403, q_B = 1.492. Zoppi's forward map S(alpha, beta, h) = OP + R (hx, 0, hz)
    /// is solved for this S (Newton, from the printed values); the printed values agree with
    /// the solution to their last digit (sines and cosines 1e-4, h and q_B 1.5e-3: the forward
    /// map gives h = 1.404), and the twin at the solution's pose puts the tool point at S to
    /// 1e-10 and leg B at Zoppi's q_B to 1e-11. Legs A and C differ from the Table (its l12 is
    /// not zero); they are held to Zoppi's formula with l12 = 0.
    #[test]
    fn the_exechon_reproduces_zoppis_table_2() {
        let machine = exechon();
        let [.., hz, hx] = ZOPPI_TABLE_1;
        let tool = Vector3::new(hx, 0.0, hz);
        let target = Vector3::new(0.02, 0.7, 1.02);
        let s_of = |e: &Vector3<f64>| {
            let z = zoppi(&ZOPPI_TABLE_1, e.x, e.y, e.z);
            z.op + z.rotation * tool
        };
        let mut e = Vector3::new(0.9661f64.atan2(0.2584), (-0.5476f64).atan2(0.8367), 1.403);
        for _ in 0..20 {
            let g = s_of(&e) - target;
            let jac = Matrix3::from_fn(|r, c| {
                let mut up = e;
                let mut down = e;
                up[c] += 1e-7;
                down[c] -= 1e-7;
                (s_of(&up)[r] - s_of(&down)[r]) / 2e-7
            });
            e -= jac.lu().solve(&g).unwrap();
        }
        assert!((s_of(&e) - target).amax() < 1e-14);
        let (sa, ca) = e.x.sin_cos();
        let (sb, cb) = e.y.sin_cos();
        for (value, printed) in [(sa, 0.9661), (ca, 0.2584), (sb, -0.5476), (cb, 0.8367)] {
            assert!((value - printed).abs() < 1e-4, "{value} vs {printed}");
        }
        assert!((e.z - 1.403).abs() < 1.5e-3, "h {}", e.z);
        let z = zoppi(&ZOPPI_TABLE_1, e.x, e.y, e.z);
        assert!((z.legs[1] - 1.492).abs() < 1.5e-3, "q_B {}", z.legs[1]);
        let g = solve(&machine, &our_pose(&z)).unwrap();
        let s = g.p + g.rotation * tool;
        eprintln!(
            "Zoppi Table 2: alpha {:.4} deg, beta {:.4} deg, h {:.5} m; twin: {} iterations, \
             residual {:.1e}, sigma {:.4} deg, S - target {:.1e}, legs {:.5} {:.5} {:.5}",
            e.x.to_degrees(),
            e.y.to_degrees(),
            e.z,
            g.iterations,
            g.residual_m,
            g.twist_rad.to_degrees(),
            (s - target).amax(),
            g.limbs[0].d_m,
            g.limbs[1].d_m,
            g.limbs[2].d_m
        );
        assert!((s - target).amax() < 1e-10, "{s:?}");
        for (l, q) in g.limbs.iter().zip(z.legs) {
            assert!((l.d_m - q).abs() < 1e-11);
        }
    }

    /// The suite's two new machines, written out by hand from `scenarios/z3-3prs.toml` and
    /// `scenarios/exechon-2upr-spr.toml`, close at every pose their files list (residual under
    /// 1e-12, at most 8 iterations), the 3-PRS on the A3's closed form (1e-12), the Exechon on
    /// Zoppi's closed forms with its symmetric, scaled table (1e-11, as above).
    #[test]
    fn the_suites_machines_close_at_their_poses() {
        let z3 = z3_scenario();
        for p in [
            pose(0.0, 0.0, 775.0),
            pose(0.0, 40.0, 775.0),
            pose(60.0, 40.0, 775.0),
        ] {
            let g = solve(&z3, &p).unwrap();
            let (px, py) = closed_form(&p);
            assert!(g.residual_m <= RESIDUAL_TOLERANCE_M && g.iterations <= 8);
            assert!(g.twist_rad.abs() < 1e-12);
            assert!((g.p.x - px).abs() < 1e-12 && (g.p.y - py).abs() < 1e-12);
        }
        let exechon = exechon_scenario();
        let table = [-0.4, 0.225, 0.4, -0.26, 0.172, 0.26, 0.0, 0.0, 0.0, 0.0];
        for p in [
            pose(0.0, 0.0, 775.0),
            pose(0.0, 25.0, 775.0),
            pose(90.0, 25.0, 775.0),
            pose(225.0, 20.0, 725.0),
        ] {
            let g = solve(&exechon, &p).unwrap();
            assert!(g.residual_m <= RESIDUAL_TOLERANCE_M && g.iterations <= 8);
            // Zoppi's e of the twin's rotation R = Ry(alpha - pi/2) Rx(beta): its column i is
            // (sin alpha, 0, cos alpha), its j's y component cos beta, its k's -sin beta.
            let r = g.rotation;
            let alpha = r[(0, 0)].atan2(r[(2, 0)]);
            let beta = (-r[(1, 2)]).atan2(r[(1, 1)]);
            assert!(
                r[(1, 0)].abs() < 1e-12,
                "the platform's i stays normal to j_b"
            );
            let (sa, sb, cb) = (alpha.sin(), beta.sin(), beta.cos());
            let d_b = table[1];
            // OP's z = sin alpha (h cos beta - cos alpha d_B sin^2 beta), solved for h.
            let h = (p.z_m / sa + alpha.cos() * d_b * sb * sb) / cb;
            let z = zoppi(&table, alpha, beta, h);
            assert!((g.rotation - z.rotation).amax() < 1e-11);
            assert!((g.p - z.op).amax() < 1e-11, "{:?} vs {:?}", g.p, z.op);
            for (l, q) in g.limbs.iter().zip([z.legs[0], z.legs[2], z.legs[1]]) {
                assert!((l.d_m - q).abs() < 1e-11, "d {} vs q {q}", l.d_m);
            }
        }
    }

    /// The refusals name the limb and the joint: an S-S limb spins idly; an R without its
    /// axis; a zero axis; a fixed base joint; too few constraints (three UPS limbs alone leave
    /// the platform six freedoms); a pose out of reach (d >= L).
    #[test]
    fn refusals_name_the_limb_and_joint() {
        let home = pose(0.0, 0.0, 775.0);
        let mut m = a3();
        if let BaseSide::Through { joint, .. } = &mut m.limbs[1].base {
            joint.kind = JointKind::S;
            joint.axis = None;
        }
        assert_eq!(solve(&m, &home), Err(TwinError::IdleSpin { limb: 2 }));

        let mut m = a3();
        if let BaseSide::Through { joint, .. } = &mut m.limbs[2].base {
            joint.axis = None;
        }
        let e = solve(&m, &home).unwrap_err();
        assert!(
            matches!(
                e,
                TwinError::Description {
                    limb: 3,
                    joint: "base joint",
                    ..
                }
            ),
            "{e}"
        );
        if let BaseSide::Through { joint, .. } = &mut m.limbs[2].base {
            joint.axis = Some(Vector3::zeros());
        }
        let e = solve(&m, &home).unwrap_err();
        assert!(e.to_string().contains("zero"), "{e}");
        if let BaseSide::Through { joint, .. } = &mut m.limbs[2].base {
            joint.kind = JointKind::Fixed;
            joint.axis = None;
        }
        assert!(matches!(
            solve(&m, &home),
            Err(TwinError::Description { limb: 3, .. })
        ));

        let mut m = a3();
        for limb in &mut m.limbs {
            if let BaseSide::Through { joint, .. } = &mut limb.base {
                joint.kind = JointKind::U;
            }
        }
        assert_eq!(
            solve(&m, &home),
            Err(TwinError::Mobility {
                rows: 18,
                unknowns: 21
            })
        );

        let e = solve(&a3(), &pose(0.0, 0.0, 1200.0)).unwrap_err();
        assert!(matches!(e, TwinError::Unreachable { limb: 1, .. }), "{e}");
    }

    /// A fixed platform joint on a U base (the Tricept's passive central leg, docs/machines.md,
    /// "Tricept") with three UPS legs: the central leg alone sets the pose (the UPS legs add no
    /// constraint), so the platform never twists and A stays on the leg's line, which is
    /// vertical through the base centre at the reference configuration: with A at the base
    /// centre's vertical, the leg tilts with the platform and A moves on a sphere about B.
    #[test]
    fn a_tricept_central_leg_sets_the_pose() {
        let mut m = a3();
        for limb in &mut m.limbs {
            if let BaseSide::Through { joint, .. } = &mut limb.base {
                joint.kind = JointKind::U;
            }
        }
        let mut central = m.limbs[0].clone();
        if let BaseSide::Through { joint, .. } = &mut central.base {
            joint.point_m = Vector3::zeros();
            joint.kind = JointKind::U;
            joint.axis = Some(Vector3::x());
        }
        central.platform_joint.kind = JointKind::Fixed;
        central.platform_joint.point_m = Vector3::zeros();
        central.angle_rad = 0.0;
        m.limbs.push(central);
        for p in [
            pose(0.0, 0.0, 775.0),
            pose(30.0, 20.0, 775.0),
            pose(-100.0, 35.0, 700.0),
        ] {
            let g = solve(&m, &p).unwrap();
            // The central leg is the platform normal through B = 0: p = d w, so the horizontal
            // offset is z tan(theta) along w's horizontal part.
            let w = g.rotation.column(2).into_owned();
            assert!((g.p - w * (p.z_m / w.z)).amax() < 1e-12, "{:?}", g.p);
            assert!((g.limbs[3].axis() - w).amax() < 1e-12);
            eprintln!(
                "Tricept {p:?}: {} iterations, sigma {:.3e}",
                g.iterations, g.twist_rad
            );
        }
    }
}
