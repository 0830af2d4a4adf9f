//! Inverse position of any machine of the description (docs/machine-spec.md §6), by the
//! FE model's own formulation: every limb a serial chain of one-freedom joints (revolutes and
//! prismatics, products of exponentials), closed on the platform; the parasitic coordinates
//! and every joint variable found together by Gauss-Newton on the limbs' closure errors.
//!
//! A limb's chain, base to platform: a through limb's base joint (R: one revolute about its
//! axis; U: its first axis, then its second; S: three revolutes about the limb frame's axes)
//! and its slide along the body; or a rail limb's rail and its base joint on the carriage;
//! then the platform joint (S: three revolutes; R: its axis; U: the body-side axis, then the
//! platform-side one; fixed: none). The chain is written at a reference configuration, the
//! platform level and untwisted at the pose's own height, so that Newton's method starts
//! close and the branch it finds is the one nearest that configuration (§6).
//!
//! The closure error of limb i is the chain's end frame against the platform's attachment
//! frame: position p_end - (p + R a_i0), m, and orientation log(R_end (R R_att)^T), rad. Its
//! Jacobian is analytic: the joints' spatial twists at the current configuration. With the
//! commanded coordinates fixed the unknowns are the joint variables and (x, y, sigma); where
//! there are more equations than unknowns (redundant constraints, the Exechon's) the steps
//! are least squares, and a consistent machine closes to rounding all the same.
//!
//! The A3's closed form (Eq. 3: sigma = 0, p_x and p_y) is a test of this solver, not a part
//! of it.

use covalid_machine::{BaseSide, JointKind, Limb, Machine, Pose};
use nalgebra::{DMatrix, DVector, Matrix3, Rotation3, Vector3};

use crate::ModelError;

/// Largest closure error accepted at a solution: 1e-12 m on metre-scale positions, 1e-12 rad
/// on directions; far below anything the model resolves, far above rounding (1e-16).
pub const CLOSURE_TOLERANCE: f64 = 1e-12;

/// The closure error Newton's method goes on to once it has met [`CLOSURE_TOLERANCE`]: the
/// rounding floor of metre-scale positions through a few products (a few 1e-16), with room.
const POLISHED: f64 = 1e-14;

/// Gauss-Newton iterations allowed. The closure is smooth and the start is level at the
/// pose's height: measured 4 to 6 iterations over the suite's work planes (theta <= 40 deg).
const MAX_ITERATIONS: usize = 40;

/// Singular values below this fraction of the largest count as zero when the mobility is
/// counted. The closure Jacobian is scaled to order one (lengths over the largest limb length),
/// so a true freedom leaves a singular value of rounding size (1e-16) and a constrained
/// direction one of order 1e-3 or more even near the work plane's edge: 1e-9 sits between.
pub const RANK_TOLERANCE: f64 = 1e-9;

/// Which joint of a limb a chain variable belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum JointRole {
    /// The base-side joint (fixed to the base, or on the carriage of a rail limb).
    Base,
    /// The slide of a through limb (the body along its own axis).
    Slide,
    /// The rail of a rail limb.
    Rail,
    /// The platform joint.
    Platform,
}

impl std::fmt::Display for JointRole {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            JointRole::Base => "base joint",
            JointRole::Slide => "slide",
            JointRole::Rail => "rail",
            JointRole::Platform => "platform joint",
        })
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Primitive {
    /// Rotation about the unit `axis` through `point` (reference configuration, base frame).
    Revolute {
        axis: Vector3<f64>,
        point: Vector3<f64>,
    },
    /// Translation along the unit `direction`.
    Prismatic { direction: Vector3<f64> },
}

/// The rigid motion (R, t) of a primitive at variable `q`: x -> R x + t.
fn exp(p: &Primitive, q: f64) -> (Matrix3<f64>, Vector3<f64>) {
    match *p {
        Primitive::Revolute { axis, point } => {
            let r =
                Rotation3::from_axis_angle(&nalgebra::Unit::new_unchecked(axis), q).into_inner();
            (r, point - r * point)
        }
        Primitive::Prismatic { direction } => (Matrix3::identity(), direction * q),
    }
}

/// The turn Rz(angle) of a placement frame.
pub fn placement(angle_rad: f64) -> Matrix3<f64> {
    let (s, c) = angle_rad.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// The platform orientation R = Rz(psi) Rx(theta) Rz(sigma - psi) (§2).
pub fn orientation(psi: f64, theta: f64, sigma: f64) -> Matrix3<f64> {
    let (st, ct) = theta.sin_cos();
    let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, ct, -st, 0.0, st, ct);
    placement(psi) * rx * placement(sigma - psi)
}

/// The rotation vector (axis times angle, rad) of a rotation matrix near the identity: the
/// closure's orientation error.
///
/// Not nalgebra's `Rotation3::scaled_axis`: it takes the angle as acos((tr R - 1) / 2), which
/// near the identity (where Newton's method ends) resolves the angle only to sqrt(eps) ~ 1e-8
/// rad and returns NaN as soon as rounding puts the trace above 3; both were seen, as
/// closures stalling near 2e-8 rad and as NaN residuals, refusing 334 of 1080 A3 poses of a
/// work-space grid (z = 775 mm, theta = 10 deg, psi = 120 deg among them; tests/kinematics.rs,
/// `every_pose_of_the_work_spaces_closes`). Here the angle is atan2(|v|, (tr R - 1) / 2) with
/// v the skew part, sin(angle) times the axis, exact to rounding for every angle below pi.
fn rotation_log(r: &Matrix3<f64>) -> Vector3<f64> {
    let v = Vector3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    ) / 2.0;
    let sin = v.norm();
    let cos = (r.trace() - 1.0) / 2.0;
    if sin == 0.0 {
        return Vector3::zeros();
    }
    v * (sin.atan2(cos) / sin)
}

/// `v` made perpendicular to the unit `z` and normalised; `None` if (nearly) parallel.
fn perpendicular(v: &Vector3<f64>, z: &Vector3<f64>) -> Option<Vector3<f64>> {
    let p = v - z * v.dot(z);
    let n = p.norm();
    (n > 1e-9 * v.norm()).then(|| p / n)
}

fn unit(v: &Vector3<f64>) -> Vector3<f64> {
    v / v.norm()
}

/// One limb's chain at its reference configuration.
#[derive(Debug, Clone)]
struct Chain {
    primitives: Vec<(Primitive, JointRole)>,
    /// Primitives before the body (its frame follows them).
    body_after: usize,
    /// The body frame (x, y, z as columns) and its front end at the reference.
    frame0: Matrix3<f64>,
    front0: Vector3<f64>,
    /// The platform joint's centre in the platform frame, and the attachment orientation
    /// (the end frame's orientation in the platform frame at the reference).
    a0: Vector3<f64>,
    attach: Matrix3<f64>,
    /// The base joint's centre (through) or the rail (origin, unit direction).
    base_point: Vector3<f64>,
    rail: Option<(Vector3<f64>, Vector3<f64>)>,
}

/// Where the body's base-side station is at a solution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Station {
    /// A through limb: the base joint's centre B_i on the body, at arc `d_m` from A_i.
    Through,
    /// A rail limb: the carriage at `q_m` along its rail, the body's rear end on it.
    Rail {
        /// Carriage position along the rail from its origin, m.
        q_m: f64,
        /// The rail frame (x, y, z = the rail direction as columns), base frame.
        frame: Matrix3<f64>,
    },
}

/// One limb at a pose, base frame, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimbPose {
    /// The base-side station's point: B_i (through) or the carriage joint's centre C_i (rail).
    pub b: Vector3<f64>,
    /// The front end A_i (the platform joint's centre), p + R a_i0.
    pub a: Vector3<f64>,
    /// Lever from the platform centre A to A_i: r_i = A_i - p.
    pub r: Vector3<f64>,
    /// The rear end C_i = A_i - L z_i.
    pub c: Vector3<f64>,
    /// Arc length of the base-side station from A_i, m: d_i = |A_i - B_i|, or L on a rail.
    pub d_m: f64,
    /// Limb frame as columns (x_i, y_i, z_i) (§4).
    pub frame: Matrix3<f64>,
    /// The base joint's rotation frame (§4), columns.
    pub base_rotation: Matrix3<f64>,
    /// The platform joint's rotation frame, columns.
    pub platform_rotation: Matrix3<f64>,
    /// Through or rail, with the rail's data.
    pub station: Station,
}

impl LimbPose {
    /// The limb frame's x_i (the reference axis), base frame.
    pub fn x_axis(&self) -> Vector3<f64> {
        self.frame.column(0).into_owned()
    }
    /// The body axis z_i, from the base-side station towards A_i, base frame.
    pub fn s(&self) -> Vector3<f64> {
        self.frame.column(2).into_owned()
    }
    /// The actuated coordinate: d_i for a through limb, q_i on a rail, m.
    pub fn actuated_m(&self) -> f64 {
        match self.station {
            Station::Through => self.d_m,
            Station::Rail { q_m, .. } => q_m,
        }
    }
}

/// The mechanism at a pose: the limbs closed (§6).
#[derive(Debug, Clone, PartialEq)]
pub struct PoseGeometry {
    /// The pose asked for.
    pub pose: Pose,
    /// The torsion sigma found, rad (zero for the A3 by its symmetry).
    pub torsion_rad: f64,
    /// The A3 spec's third Euler angle phi = sigma - psi, rad.
    pub phi_rad: f64,
    /// Platform orientation R (platform frame A-uvw to base frame).
    pub rotation: Matrix3<f64>,
    /// Position p of the platform centre A, m, with its parasitic x and y.
    pub p: Vector3<f64>,
    /// The limbs.
    pub limbs: Vec<LimbPose>,
    /// The largest closure error at the solution, m or rad.
    pub residual: f64,
    /// Gauss-Newton iterations taken.
    pub iterations: usize,
}

/// The closure's structure at a solution: its freedoms and its conditioning (§6).
#[derive(Debug, Clone, PartialEq)]
pub struct Mobility {
    /// Freedoms the limbs leave the platform with the actuated joints free (3 for the 1T2R
    /// family).
    pub platform_freedoms: usize,
    /// Freedoms left with the actuated joints held (0 for a machine its drives fix).
    pub with_drives_held: usize,
    /// Per limb, the joint whose variable dominates each idle motion of that limb alone (a
    /// motion of its joints that moves nothing), 1-based limbs.
    pub idle: Vec<(usize, JointRole)>,
    /// Freedoms left with the commanded coordinates fixed (0: the pose determines everything).
    pub undetermined: usize,
    /// The joint that dominates the first undetermined motion, if any.
    pub undetermined_joint: Option<(usize, JointRole)>,
    /// Condition number of the closure Jacobian with the commanded coordinates fixed (scaled as
    /// in the module's header); infinite where a freedom is left.
    pub condition: f64,
}

/// The machine's largest body length, the length scale of the closure's unknowns and errors.
fn length_scale(machine: &Machine) -> f64 {
    machine
        .limbs
        .iter()
        .map(|l| l.body.length_m)
        .fold(0.0, f64::max)
}

/// The reference axis of a joint in the base frame at the reference configuration (the
/// platform level and untwisted: the platform placement frame turned only by the limb's angle).
fn joint_axis(joint: &covalid_machine::Joint, q: &Matrix3<f64>) -> Option<Vector3<f64>> {
    match joint.kind {
        JointKind::R | JointKind::U => joint.axis.map(|a| unit(&(q * a))),
        JointKind::S | JointKind::Fixed => None,
    }
}

/// Build one limb's chain at the reference configuration for height `z_m`.
fn chain(limb: &Limb, index: usize, z_m: f64) -> Result<Chain, ModelError> {
    let q = placement(limb.angle_rad);
    let a0 = q * limb.platform_joint.point_m;
    let a_ref = Vector3::new(0.0, 0.0, z_m) + a0;
    let length = limb.body.length_m;
    let cannot_close = |why: String| ModelError::CannotClose {
        limb: index + 1,
        why,
    };
    let mut primitives = Vec::new();
    let (base_joint, base_point, rail, z0, front0) = match &limb.base {
        BaseSide::Through { joint, .. } => {
            let b = q * joint.point_m;
            let mut z0 = a_ref - b;
            if joint.kind == JointKind::R
                && let Some(axis) = joint_axis(joint, &q)
            {
                z0 -= axis * z0.dot(&axis);
            }
            let d0 = z0.norm();
            // NaN counts as no distance (clippy's neg_cmp_op_on_partial_ord: written out).
            if d0.is_nan() || d0 <= 0.0 {
                return Err(cannot_close(
                    "its base joint's centre is where its platform joint would be".into(),
                ));
            }
            let z0 = z0 / d0;
            (joint, b, None, z0, b + z0 * d0)
        }
        BaseSide::Rail { rail, joint, .. } => {
            let o = q * rail.origin_m;
            let e = unit(&(q * rail.direction));
            // The carriage below the platform point, at distance L from it (§6's branch).
            let w = a_ref - o;
            let t = w.dot(&e);
            let r2 = w.norm_squared() - t * t;
            if r2 >= length * length {
                return Err(cannot_close(format!(
                    "its rail passes {:.1} mm from its platform joint's centre at the home \
                     height, farther than its body's length {:.1} mm",
                    r2.sqrt() * 1e3,
                    length * 1e3
                )));
            }
            let c0 = o + e * (t - (length * length - r2).sqrt());
            let mut z0 = a_ref - c0;
            if joint.kind == JointKind::R
                && let Some(axis) = joint_axis(joint, &q)
            {
                z0 -= axis * z0.dot(&axis);
            }
            let z0 = unit(&z0);
            primitives.push((Primitive::Prismatic { direction: e }, JointRole::Rail));
            (joint, c0, Some((o, e)), z0, c0 + z0 * length)
        }
    };
    // The limb frame's reference axis (§4): the base joint's, else the platform joint's, else,
    // where a fixed platform joint holds the body (an S at the base), the platform placement
    // frame's r axis, which turns with the platform. Only a limb that nothing holds about its
    // own axis (S and S) spins: a fixed joint, like an R or a U, stops the spin.
    let platform_axis = joint_axis(&limb.platform_joint, &q);
    let platform_fixed = limb.platform_joint.kind == JointKind::Fixed;
    let reference = joint_axis(base_joint, &q)
        .or(platform_axis)
        .or_else(|| platform_fixed.then(|| q.column(0).into_owned()));
    let x0 = reference
        .and_then(|a| perpendicular(&a, &z0))
        .ok_or_else(|| ModelError::IdleMotion {
            limb: index + 1,
            joint: JointRole::Base.to_string(),
            why: if reference.is_some() {
                "its reference axis lies along the body at the reference configuration (spec \
                 §4 makes it perpendicular to the body)"
                    .into()
            } else {
                "neither of its joints holds it about its own axis (S at both ends), so its \
                 body spins freely (give the base or the platform joint type R, U or fixed)"
                    .into()
            },
        })?;
    let y0 = z0.cross(&x0);
    for (joint, role) in [
        (base_joint, JointRole::Base),
        (&limb.platform_joint, JointRole::Platform),
    ] {
        if joint.kind == JointKind::U
            && let Some(a1) = joint_axis(joint, &q)
            && perpendicular(&a1, &z0).is_none()
        {
            return Err(cannot_close(format!(
                "its {role}'s first axis lies along the body at the home pose, where a U joint \
                 has no second axis"
            )));
        }
    }
    let revolutes = |kind: JointKind,
                     axis: Option<Vector3<f64>>,
                     at: Vector3<f64>,
                     platform_side: bool|
     -> Vec<Primitive> {
        let rev = |axis: Vector3<f64>| Primitive::Revolute { axis, point: at };
        match (kind, axis) {
            (JointKind::R, Some(a)) => vec![rev(a)],
            (JointKind::U, Some(a1)) => {
                // a1 along the body was refused before (the caller checks the cross product).
                let a2 = unit(&z0.cross(&a1));
                // Base to platform: the mounting side's axis first on the base, last on the
                // platform.
                if platform_side {
                    vec![rev(a2), rev(a1)]
                } else {
                    vec![rev(a1), rev(a2)]
                }
            }
            (JointKind::S, _) => vec![rev(x0), rev(y0), rev(z0)],
            _ => Vec::new(),
        }
    };
    for p in revolutes(
        base_joint.kind,
        joint_axis(base_joint, &q),
        base_point,
        false,
    ) {
        primitives.push((p, JointRole::Base));
    }
    if rail.is_none() {
        primitives.push((Primitive::Prismatic { direction: z0 }, JointRole::Slide));
    }
    let body_after = primitives.len();
    for p in revolutes(limb.platform_joint.kind, platform_axis, front0, true) {
        primitives.push((p, JointRole::Platform));
    }
    let frame0 = Matrix3::from_columns(&[x0, y0, z0]);
    Ok(Chain {
        primitives,
        body_after,
        frame0,
        front0,
        a0,
        // The platform's reference orientation is the identity.
        attach: frame0,
        base_point,
        rail,
    })
}

/// Forward kinematics of a chain at `q`: the body's frame and front end, the end frame, and
/// each primitive's spatial axis and point (or direction) at the configuration.
struct Forward {
    body_rotation: Matrix3<f64>,
    front: Vector3<f64>,
    end_rotation: Matrix3<f64>,
    /// Per primitive: (axis or direction, point; `None` for a prismatic).
    twists: Vec<(Vector3<f64>, Option<Vector3<f64>>)>,
}

fn forward(chain: &Chain, q: &[f64]) -> Forward {
    let (mut r, mut t) = (Matrix3::identity(), Vector3::zeros());
    let mut twists = Vec::with_capacity(chain.primitives.len());
    let mut body_rotation = Matrix3::identity();
    let mut front = chain.front0;
    for (k, ((p, _), &qk)) in chain.primitives.iter().zip(q).enumerate() {
        if k == chain.body_after {
            body_rotation = r;
            front = r * chain.front0 + t;
        }
        twists.push(match *p {
            Primitive::Revolute { axis, point } => (r * axis, Some(r * point + t)),
            Primitive::Prismatic { direction } => (r * direction, None),
        });
        let (re, te) = exp(p, qk);
        t += r * te;
        r *= re;
    }
    if chain.body_after == chain.primitives.len() {
        body_rotation = r;
        front = r * chain.front0 + t;
    }
    Forward {
        body_rotation,
        front,
        end_rotation: r,
        twists,
    }
}

/// The inverse-position problem of a machine at one pose.
struct Problem<'a> {
    machine: &'a Machine,
    chains: Vec<Chain>,
    /// First unknown of each limb's joint variables.
    offsets: Vec<usize>,
    joints: usize,
    pose: Pose,
    scale: f64,
}

impl<'a> Problem<'a> {
    fn new(machine: &'a Machine, pose: &Pose) -> Result<Self, ModelError> {
        let chains = machine
            .limbs
            .iter()
            .enumerate()
            .map(|(i, l)| chain(l, i, pose.z_m))
            .collect::<Result<Vec<_>, _>>()?;
        let mut offsets = Vec::with_capacity(chains.len());
        let mut joints = 0;
        for c in &chains {
            offsets.push(joints);
            joints += c.primitives.len();
        }
        Ok(Self {
            machine,
            chains,
            offsets,
            joints,
            pose: *pose,
            scale: length_scale(machine),
        })
    }

    /// Platform position and orientation from the parasitic unknowns (x, y, sigma).
    fn platform(&self, x: &[f64]) -> (Vector3<f64>, Matrix3<f64>) {
        (
            Vector3::new(x[0], x[1], self.pose.z_m),
            orientation(self.pose.psi_rad, self.pose.theta_rad, x[2]),
        )
    }

    /// Closure errors (scaled: positions over the length scale) and their Jacobian: columns
    /// the joint variables (prismatics over the length scale), then the platform's 6
    /// motions (translation of A over the length scale, rotation about the base axes).
    fn linearise(&self, u: &DVector<f64>, jacobian: bool) -> (DVector<f64>, DMatrix<f64>) {
        let rows = 6 * self.chains.len();
        let mut e = DVector::zeros(rows);
        let mut j = DMatrix::zeros(if jacobian { rows } else { 0 }, self.joints + 6);
        let l = self.scale;
        let (p, rot) = self.platform(&u.as_slice()[self.joints..]);
        let q_si: Vec<f64> = self
            .chains
            .iter()
            .zip(&self.offsets)
            .flat_map(|(c, &o)| {
                c.primitives.iter().enumerate().map(move |(k, (prim, _))| {
                    let v = u[o + k];
                    match prim {
                        Primitive::Prismatic { .. } => v * l,
                        Primitive::Revolute { .. } => v,
                    }
                })
            })
            .collect();
        for (i, (c, &o)) in self.chains.iter().zip(&self.offsets).enumerate() {
            let f = forward(c, &q_si[o..o + c.primitives.len()]);
            let lever = rot * c.a0;
            let target = p + lever;
            let pos = (f.front - target) / l;
            // The end frame against the platform's attachment frame: R_end R0 = exp(e) R R_att.
            let err = f.end_rotation * c.frame0 * (rot * c.attach).transpose();
            let rot_err = rotation_log(&err);
            e.fixed_rows_mut::<3>(6 * i).copy_from(&pos);
            e.fixed_rows_mut::<3>(6 * i + 3).copy_from(&rot_err);
            if !jacobian {
                continue;
            }
            for (k, (axis, point)) in f.twists.iter().enumerate() {
                let col = o + k;
                let (dp, dw) = match point {
                    Some(at) => (axis.cross(&(f.front - at)) / l, *axis),
                    None => (*axis, Vector3::zeros()),
                };
                j.fixed_view_mut::<3, 1>(6 * i, col).copy_from(&dp);
                j.fixed_view_mut::<3, 1>(6 * i + 3, col).copy_from(&dw);
            }
            // The platform's motions: the target moves by delta + omega x lever.
            for a in 0..3 {
                j[(6 * i + a, self.joints + a)] = -1.0;
                let w = Vector3::ith(a, 1.0);
                let dp = -w.cross(&lever) / l;
                j.fixed_view_mut::<3, 1>(6 * i, self.joints + 3 + a)
                    .copy_from(&dp);
                j[(6 * i + 3 + a, self.joints + 3 + a)] = -1.0;
            }
        }
        (e, j)
    }

    /// The Jacobian's columns for the unknowns (joints, x, y, sigma) from the platform's 6:
    /// x and y are translations, sigma a rotation about the platform normal w.
    fn reduced(&self, j6: &DMatrix<f64>, normal: &Vector3<f64>) -> DMatrix<f64> {
        let rows = j6.nrows();
        let mut j = DMatrix::zeros(rows, self.joints + 3);
        j.columns_mut(0, self.joints)
            .copy_from(&j6.columns(0, self.joints));
        j.column_mut(self.joints).copy_from(&j6.column(self.joints));
        j.column_mut(self.joints + 1)
            .copy_from(&j6.column(self.joints + 1));
        let rot = j6.columns(self.joints + 3, 3) * normal;
        j.column_mut(self.joints + 2).copy_from(&rot);
        j
    }

    /// The largest closure error in SI units (m for positions, rad for directions).
    fn residual(&self, e: &DVector<f64>) -> f64 {
        e.iter()
            .enumerate()
            .map(|(r, v)| {
                if r % 6 < 3 {
                    v.abs() * self.scale
                } else {
                    v.abs()
                }
            })
            .fold(0.0, |m, v| {
                if v.is_nan() || m.is_nan() {
                    f64::NAN
                } else {
                    m.max(v)
                }
            })
    }

    fn role_of(&self, column: usize) -> (usize, JointRole) {
        let limb = self.offsets.iter().rposition(|&o| o <= column).unwrap_or(0);
        let k = column - self.offsets[limb];
        (limb + 1, self.chains[limb].primitives[k].1)
    }
}

/// Inverse position (§6): the parasitic coordinates and every limb's frames at `pose`.
///
/// Refuses a pose at which the limbs do not close ([`ModelError::NoClosure`]) and one whose
/// through limb would need d_i outside (0, L) ([`ModelError::Unreachable`]).
pub fn inverse_position(machine: &Machine, pose: &Pose) -> Result<PoseGeometry, ModelError> {
    solve(machine, pose).map(|(g, _)| g)
}

/// The solution and the problem it came from (for the mobility count).
fn solve<'a>(
    machine: &'a Machine,
    pose: &Pose,
) -> Result<(PoseGeometry, (Problem<'a>, DVector<f64>)), ModelError> {
    let problem = Problem::new(machine, pose)?;
    let n = problem.joints + 3;
    let mut u = DVector::zeros(n);
    let mut iterations = 0;
    let mut residual = f64::INFINITY;
    for it in 0..=MAX_ITERATIONS {
        let (e, j6) = problem.linearise(&u, true);
        let previous = residual;
        residual = problem.residual(&e);
        iterations = it;
        // Newton's convergence is quadratic: go on to rounding (POLISHED), or until a step no
        // longer halves the error; the finite differences of Eq. 15 across a geometry step
        // divide the closure error by the step (about 1e-7 m).
        let stalled = residual > 0.5 * previous && residual <= CLOSURE_TOLERANCE;
        if residual <= POLISHED || stalled || it == MAX_ITERATIONS || residual.is_nan() {
            break;
        }
        let (_, rot) = problem.platform(&u.as_slice()[problem.joints..]);
        let normal = rot.column(2).into_owned();
        let j = problem.reduced(&j6, &normal);
        // Least squares through the normal equations: J has full column rank wherever the
        // machine is determined (Mobility says where it is not), and its scaling keeps the
        // squared condition far inside double precision.
        let jt = j.transpose();
        let Some(chol) = (&jt * &j).cholesky() else {
            break;
        };
        let step = chol.solve(&(-(jt * e)));
        // x and y were scaled by the length scale; sigma is an angle.
        let mut delta = step;
        delta[problem.joints] *= problem.scale;
        delta[problem.joints + 1] *= problem.scale;
        u += delta;
    }
    // A NaN residual is no closure.
    if residual.is_nan() || residual > CLOSURE_TOLERANCE {
        return Err(ModelError::NoClosure {
            residual,
            psi_deg: pose.psi_rad.to_degrees(),
            theta_deg: pose.theta_rad.to_degrees(),
            z_mm: pose.z_m * 1e3,
        });
    }
    let geometry = geometry_at(&problem, &u, residual, iterations)?;
    Ok((geometry, (problem, u)))
}

fn geometry_at(
    problem: &Problem<'_>,
    u: &DVector<f64>,
    residual: f64,
    iterations: usize,
) -> Result<PoseGeometry, ModelError> {
    let (p, rot) = problem.platform(&u.as_slice()[problem.joints..]);
    let sigma = u[problem.joints + 2];
    let l = problem.scale;
    let mut limbs = Vec::with_capacity(problem.chains.len());
    for (i, (c, &o)) in problem.chains.iter().zip(&problem.offsets).enumerate() {
        let limb = &problem.machine.limbs[i];
        let q: Vec<f64> = c
            .primitives
            .iter()
            .enumerate()
            .map(|(k, (prim, _))| match prim {
                Primitive::Prismatic { .. } => u[o + k] * l,
                Primitive::Revolute { .. } => u[o + k],
            })
            .collect();
        let f = forward(c, &q);
        let a = p + rot * c.a0;
        let length = limb.body.length_m;
        let qp = placement(limb.angle_rad);
        let (b, z, d, station) = match c.rail {
            None => {
                let b = c.base_point;
                let d = (a - b).norm();
                if !(d > 0.0 && d < length) {
                    return Err(ModelError::Unreachable {
                        limb: i + 1,
                        d_mm: d * 1e3,
                        length_mm: length * 1e3,
                    });
                }
                (b, (a - b) / d, d, Station::Through)
            }
            Some((origin, e)) => {
                // The rail's variable moves the carriage from its reference position.
                let carriage = c.base_point + e * q[0];
                let q_m = (carriage - origin).dot(&e);
                let z = unit(&(a - carriage));
                let BaseSide::Rail { rail, joint, .. } = &limb.base else {
                    unreachable!("a chain with a rail comes from a rail limb");
                };
                let x_ref = joint_axis(joint, &qp).or_else(|| rail.x_axis.map(|v| qp * v));
                let x = x_ref.and_then(|v| perpendicular(&v, &e)).ok_or(
                    ModelError::InvalidParameter {
                        name: "rail.x_axis",
                        value: f64::NAN,
                        allowed: "an axis not along the rail: the rail frame's x (§4) needs the \
                                  base joint's axis or the rail's x_axis",
                    },
                )?;
                let frame = Matrix3::from_columns(&[x, e.cross(&x), e]);
                (carriage, z, length, Station::Rail { q_m, frame })
            }
        };
        // §4: x_i the reference axis made perpendicular to z_i. The base joint's axis is fixed
        // in the base (or carriage); the platform joint's turns with the platform.
        let base_joint = crate::params::base_joint(limb);
        let base_axis = joint_axis(base_joint, &qp);
        let platform_axis = limb
            .platform_joint
            .axis
            .filter(|_| matches!(limb.platform_joint.kind, JointKind::R | JointKind::U))
            .map(|v| unit(&(rot * qp * v)));
        let x = base_axis
            .or(platform_axis)
            .and_then(|v| perpendicular(&v, &z))
            .unwrap_or_else(|| f.body_rotation * c.frame0.column(0));
        let frame = Matrix3::from_columns(&[x, z.cross(&x), z]);
        let rotation_frame = |kind: JointKind, axis: Option<Vector3<f64>>| match (kind, axis) {
            (JointKind::R, Some(a)) => {
                let y = unit(&z.cross(&a));
                Matrix3::from_columns(&[a, y, a.cross(&y)])
            }
            (JointKind::U, Some(a1)) => {
                let a2 = unit(&z.cross(&a1));
                Matrix3::from_columns(&[a1, a2, a1.cross(&a2)])
            }
            _ => frame,
        };
        limbs.push(LimbPose {
            b,
            a,
            r: a - p,
            c: a - z * length,
            d_m: d,
            frame,
            base_rotation: rotation_frame(base_joint.kind, base_axis),
            platform_rotation: rotation_frame(limb.platform_joint.kind, platform_axis),
            station,
        });
    }
    Ok(PoseGeometry {
        pose: problem.pose,
        torsion_rad: sigma,
        phi_rad: sigma - problem.pose.psi_rad,
        rotation: rot,
        p,
        limbs,
        residual,
        iterations,
    })
}

/// Count the closure's freedoms at `pose` (§6): what the limbs leave the platform, what
/// their drives hold, idle motions, and the conditioning with the commanded coordinates fixed.
pub fn mobility(machine: &Machine, pose: &Pose) -> Result<(PoseGeometry, Mobility), ModelError> {
    let (geometry, (problem, u)) = solve(machine, pose)?;
    let (_, j6) = problem.linearise(&u, true);
    // (nullity, a null vector, condition number) by the SVD; a wide matrix is padded with
    // zero rows so that V is square and every null direction has its singular vector.
    let nullity = |m: &DMatrix<f64>| -> (usize, Option<DVector<f64>>, f64) {
        if m.ncols() == 0 {
            return (0, None, 1.0);
        }
        let mut square = DMatrix::zeros(m.nrows().max(m.ncols()), m.ncols());
        square.rows_mut(0, m.nrows()).copy_from(m);
        let svd = square.svd(false, true);
        let s = &svd.singular_values;
        let max = s.max();
        let rank = s.iter().filter(|&&v| v > RANK_TOLERANCE * max).count();
        let v_t = svd.v_t.as_ref().expect("asked for V^T");
        let k = (0..s.len())
            .min_by(|&a, &b| s[a].total_cmp(&s[b]))
            .unwrap_or(0);
        let null = (rank < m.ncols()).then(|| v_t.row(k).transpose());
        let condition = if rank < m.ncols() {
            f64::INFINITY
        } else {
            max / s[k]
        };
        (m.ncols() - rank, null, condition)
    };
    let dominant = |v: &DVector<f64>, columns: &[usize]| -> Option<(usize, JointRole)> {
        (0..v.len())
            .filter(|&k| k < columns.len())
            .max_by(|&a, &b| v[a].abs().total_cmp(&v[b].abs()))
            .map(|k| problem.role_of(columns[k]))
    };
    // Idle motions: a limb's joints alone (its own rows and columns).
    let mut idle = Vec::new();
    let mut idle_total = 0;
    for (i, c) in problem.chains.iter().enumerate() {
        let o = problem.offsets[i];
        let cols: Vec<usize> = (o..o + c.primitives.len()).collect();
        let block = j6.view((6 * i, o), (6, c.primitives.len())).into_owned();
        let (k, null, _) = nullity(&block);
        idle_total += k;
        if k > 0
            && let Some(v) = null
            && let Some(role) = dominant(&v, &cols)
        {
            idle.push(role);
        }
    }
    let (full, _, _) = nullity(&j6);
    let platform_freedoms = full.saturating_sub(idle_total);
    // The drives held: drop the actuated columns.
    let mut actuated = Vec::new();
    for (i, (c, &o)) in problem.chains.iter().zip(&problem.offsets).enumerate() {
        for (k, (_, role)) in c.primitives.iter().enumerate() {
            let driven = match (&machine.limbs[i].base, role) {
                (BaseSide::Through { slide, .. }, JointRole::Slide) => slide.actuated,
                (BaseSide::Rail { rail, .. }, JointRole::Rail) => rail.actuated,
                _ => false,
            };
            if driven {
                actuated.push(o + k);
            }
        }
    }
    let keep: Vec<usize> = (0..j6.ncols()).filter(|c| !actuated.contains(c)).collect();
    let held = DMatrix::from_fn(j6.nrows(), keep.len(), |r, c| j6[(r, keep[c])]);
    let (held_nullity, _, _) = nullity(&held);
    let normal = geometry.rotation.column(2).into_owned();
    let reduced = problem.reduced(&j6, &normal);
    let (undetermined, null, condition) = nullity(&reduced);
    let columns: Vec<usize> = (0..problem.joints).collect();
    let undetermined_joint = null.as_ref().and_then(|v| dominant(v, &columns));
    Ok((
        geometry,
        Mobility {
            platform_freedoms,
            with_drives_held: held_nullity.saturating_sub(idle_total),
            idle,
            undetermined,
            undetermined_joint,
            condition,
        },
    ))
}
