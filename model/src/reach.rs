//! Reachability of a pose beyond the inverse position (docs/machine-spec.md §6): does every
//! limb's actuated coordinate lie within its stroke, is every joint within its range, is the
//! pose clear of a singularity, and do the limb bodies, the platform and the base keep clear
//! of one another?
//!
//! A limb's stroke is its own where the machine gives one; otherwise a rule, [`StrokeRule`],
//! chosen in [`ReachRules`] (the A3's paper gives the working stroke s = 200 mm but not where
//! it lies along d_i). The bodies are simple stated shapes (parry3d's `Cuboid` and
//! `Cylinder`), built once by [`ReachChecker::new`]:
//!
//! - each limb body: a box of the real outer section (w1 along x_i, h1 along y_i) or a round
//!   bar (a tube's outer diameter; for given constants the solid bar of the same polar
//!   moment), length L from A_i back to C_i along -z_i (the FE model's limb, [`LimbPose`]);
//! - the platform: a disc out to the farthest platform joint and of thickness
//!   [`ReachRules::platform_thickness_m`], its mid-plane through the platform joints' mean
//!   height in A-uvw, normal w;
//! - the base: a disc out to the farthest base joint (or rail origin) and of thickness
//!   [`ReachRules::base_thickness_m`], its mid-plane z = 0.
//!
//! Rails and carriages are not tested for interference.
//!
//! A limb necessarily meets the platform at its own platform joint and the base at its own
//! base joint: there the joint's own hardware is the contact, not interference. So a limb is
//! tested against the platform without the part of its body within
//! [`ReachRules::s_joint_clearance_m`] of A_i along its axis, and against the base without the
//! part within [`ReachRules::r_joint_clearance_m`] of its base station (on both sides: a
//! through limb's body runs through its joint). Limb bodies are tested against each other
//! whole.
//!
//! [`ReachChecker::check`] is cheap (a parry distance query a pair, about 20 us a pose for the
//! A3 in a release build) and takes `&self`, so a map can call it from many threads.

use nalgebra::{Matrix3, Vector3};
use parry3d_f64::{
    bounding_volume::Aabb,
    math::{Matrix as PMatrix, Pose as PPose, Rotation as PRotation, Vector as PVector},
    query,
    shape::{Cuboid, Cylinder, Shape},
};

use covalid_machine::{BaseSide, Machine, Section};

use crate::{
    ModelError, Params, Pose, PoseGeometry,
    kinematics::{JointRole, LimbPose, inverse_position},
};

/// Where the working stroke s lies along each limb's joint distance d_i = |A_i - B_i|.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StrokeRule {
    /// s is the height of the workspace: the platform centre moves over
    /// z in [H_max - s, H_max] with every tilt theta <= theta_max (a cylinder in (psi, theta,
    /// z)), and each limb's actuator covers what that cylinder needs, d_i from its smallest
    /// value on the bottom disc (z = H_max - s) to its largest on the work plane (z = H_max).
    ///
    /// The default, because it is the one reading under which the paper's own Fig. 8 is
    /// reachable: the work-plane disc alone (z = 775 mm, theta <= 40 deg) asks for d_i from
    /// 632.8 to 947.9 mm, a span of 315 mm, which no 200 mm stroke of d_i can cover. The
    /// paper's nomenclature calls H_max the "maximum distance between platform and base", the
    /// top of a range of heights, and s fits as that range's length. With this rule no pose of the workspace cylinder is
    /// marked by its stroke; poses above H_max or below H_max - s may be.
    WorkspaceHeight,
    /// s is a stroke of d_i whose upper end is the largest d_i over the work-plane disc
    /// (z = H_max, theta <= theta_max, all psi): H_max read as the highest plane on which the
    /// whole tilt disc is used, so the stroke spans [d_top - s, d_top]. For the prototype
    /// (747.9 to 947.9 mm) this marks every pose of the disc whose shortest limb falls below
    /// d_top - s: 1195 of the 1257 poses of a 41 x 41 grid at z = 775 mm, all of them from
    /// z = 700 mm down.
    TopAtWorkPlane,
    /// s is a stroke of d_i centred on d_i at the home pose (0, 0, H_max):
    /// [d_home - s/2, d_home + s/2]. The naive reading (the home pose mid-stroke); for the
    /// prototype (677.6 to 877.6 mm) it marks the disc's outer part at both ends of the
    /// stroke: 763 of the 1257 grid poses at z = 775 mm, 1217 at z = 700 mm.
    CentredAtHome,
}

/// The workspace the stroke rules refer to, SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Workspace {
    /// Work-plane height H_max of the platform centre, m. Prototype 0.775.
    pub h_max_m: f64,
    /// Working stroke s, m. Prototype 0.200.
    pub stroke_m: f64,
    /// Largest tilt theta_max, rad. Prototype 40 deg.
    pub theta_max_rad: f64,
}

impl Workspace {
    /// The paper's Table: H_max = 775 mm, s = 200 mm, theta_max = 40 deg.
    pub fn prototype() -> Self {
        let mm = 1e-3;
        Self {
            h_max_m: 775.0 * mm,
            stroke_m: 200.0 * mm,
            theta_max_rad: 40f64.to_radians(),
        }
    }
}

/// The reachability rules: the stroke's position and the bodies' stated dimensions, SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReachRules {
    /// Where the stroke lies along d_i. Default [`StrokeRule::WorkspaceHeight`].
    pub stroke: StrokeRule,
    /// Length of the limb body, from A_i backwards, that is not tested against the platform,
    /// m. Default 0.125, an assumption (the paper draws no joint): the S joint's hardware (the
    /// spherical bearing and its housing, which the limb's end carries) reaches back from the
    /// joint centre about as far as the section it sits in is wide, the section's
    /// half-diagonal sqrt(w1^2 + h1^2) / 2 = 125.3 mm for the prototype.
    pub s_joint_clearance_m: f64,
    /// Length of the limb body on each side of B_i that is not tested against the base, m.
    /// Default 0.125, for the R joint's closed frame around the limb, by the same reasoning.
    pub r_joint_clearance_m: f64,
    /// Thickness of the platform disc, m. Default 0.102: a solid steel disc of radius r_p =
    /// 250 mm with the platform's mass of 157.4 kg (the paper gives neither its shape nor its
    /// size; the spindle it carries is not modelled). Conservative near the S joints, where a
    /// real platform holds the joint in a bracket rather than a full-thickness rim; with these
    /// defaults the platform reaches into a limb at 285 of the 1257 grid poses of the
    /// prototype's work-plane disc (theta >= 30 deg), none at s_joint_clearance_m = 0.175.
    pub platform_thickness_m: f64,
    /// Thickness of the base disc, m. Default 0.100: not in the paper; the order of the bearing
    /// blocks that carry the R joints' half-shafts in z = 0. The limbs clear it by 57 mm or
    /// more over the prototype's work-plane disc. 0: the machine has no base plate at its base
    /// joints (a frame, columns carrying rails) and nothing is tested against one; likewise 0
    /// for the platform.
    pub base_thickness_m: f64,
    /// A pair of bodies interferes when their distance is at most this, m. Default 0: touching
    /// or overlapping.
    pub min_gap_m: f64,
    /// A pose whose closure Jacobian (commanded coordinates fixed, scaled as in
    /// [`crate::kinematics`]) has a condition number above this is marked as near a
    /// singularity. Default [`MAX_CONDITION`].
    pub max_condition: f64,
}

/// The default [`ReachRules::max_condition`]: 1e4. Measured over the work-plane discs of the
/// suite's machines (41 x 41 grids): the A3 prototype's condition numbers run 10.9 to 13.6,
/// the 3-PRS head's 7.6 to 9.5, the 2UPR-SPR head's 7.3 to 10.4. 1e4 is some 700 times the
/// largest of them, so a well-conditioned design is never marked, and a pose above it has a
/// closure that loses four of its sixteen digits (a platform error of 1e4 times a joint
/// error): a singularity is close, however stiff the joints, and the frequencies there depend
/// on what the model leaves out.
pub const MAX_CONDITION: f64 = 1e4;

impl Default for ReachRules {
    fn default() -> Self {
        Self::prototype()
    }
}

impl ReachRules {
    /// The defaults documented on each field.
    pub fn prototype() -> Self {
        // Millimetres times 1e-3, as the scenario files convert them, so a file that repeats
        // these values gives these very bits.
        let mm = 1e-3;
        Self {
            stroke: StrokeRule::WorkspaceHeight,
            s_joint_clearance_m: 125.0 * mm,
            r_joint_clearance_m: 125.0 * mm,
            platform_thickness_m: 102.0 * mm,
            base_thickness_m: 100.0 * mm,
            min_gap_m: 0.0,
            max_condition: MAX_CONDITION,
        }
    }

    /// Check every field against `params` (the shortest limb length bounds the clearances).
    pub fn validate(&self, params: &Params) -> Result<(), ModelError> {
        let length = params
            .machine
            .limbs
            .iter()
            .map(|l| l.body.length_m)
            .fold(f64::INFINITY, f64::min);
        let invalid = |name, value, allowed| ModelError::InvalidParameter {
            name,
            value,
            allowed,
        };
        for (name, value) in [
            ("s_joint_clearance_m", self.s_joint_clearance_m),
            ("r_joint_clearance_m", self.r_joint_clearance_m),
        ] {
            if !(value.is_finite() && value >= 0.0 && value < length) {
                return Err(invalid(
                    name,
                    value,
                    "from 0 up to (not including) the shortest limb length L",
                ));
            }
        }
        for (name, value) in [
            ("platform_thickness_m", self.platform_thickness_m),
            ("base_thickness_m", self.base_thickness_m),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(invalid(
                    name,
                    value,
                    "a finite number >= 0 (0: no such plate, not tested)",
                ));
            }
        }
        if !(self.min_gap_m.is_finite() && self.min_gap_m >= 0.0) {
            return Err(invalid("min_gap_m", self.min_gap_m, "a finite number >= 0"));
        }
        if !(self.max_condition.is_finite() && self.max_condition > 1.0) {
            return Err(invalid(
                "max_condition",
                self.max_condition,
                "a finite number > 1",
            ));
        }
        Ok(())
    }
}

/// An extreme of one limb's actuated coordinate over a disc of poses: its value and pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimbExtreme {
    /// The actuated coordinate (d_i, or q_i on a rail), m.
    pub d_m: f64,
    /// The pose where it occurs.
    pub pose: Pose,
    /// The limb, 1-based.
    pub limb: usize,
}

/// The smallest and the largest of one limb's actuated coordinate over a disc of poses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscRange {
    /// The smallest.
    pub min: LimbExtreme,
    /// The largest.
    pub max: LimbExtreme,
}

/// The range of every limb's actuated coordinate over the disc z = `z_m`, theta in [0,
/// `theta_max_rad`], all psi. One range a limb. Errors if a pose on the way does not close.
///
/// A coarse polar grid first ([`DISC_PSI_STEPS`] by [`DISC_THETA_STEPS`]), then every grid
/// point that is a local extreme of a limb's coordinate among its grid neighbours (the best
/// [`DISC_CANDIDATES`] a limb and sense) refined by a compass search in (psi, theta), theta
/// kept in [0, theta_max], from half a grid step to [`DISC_STEP_RAD`]; the best refined point
/// is the extreme. The coordinate is smooth over the disc, so each of its local extremes lies
/// within a grid step of a grid local extreme, and keeping several candidates guards against
/// two extremes of nearly equal value (the grid's own error, half the curvature times a
/// step squared, is about 1 mm). Poses are evaluated in parallel (rayon). `model/tests/reach.rs`
/// holds this against a brute-force search (a 1 deg grid refined to 1e-10 rad) on every
/// suite machine.
pub fn disc_ranges(
    machine: &Machine,
    z_m: f64,
    theta_max_rad: f64,
) -> Result<Vec<DiscRange>, ModelError> {
    use rayon::prelude::*;
    let limb_d = |psi: f64, theta: f64| -> Result<Vec<f64>, ModelError> {
        let pose = Pose {
            psi_rad: psi,
            theta_rad: theta.clamp(0.0, theta_max_rad),
            z_m,
        };
        Ok(inverse_position(machine, &pose)?
            .limbs
            .iter()
            .map(|l| l.actuated_m())
            .collect())
    };
    let n = machine.limbs.len();
    let psi_step = 2.0 * std::f64::consts::PI / DISC_PSI_STEPS as f64;
    // Grid point 0 is the centre; ring r (1..=THETA_STEPS) point k is 1 + (r - 1) PSI + k.
    let grid: Vec<(f64, f64)> = std::iter::once((0.0, 0.0))
        .chain((1..=DISC_THETA_STEPS).flat_map(|r| {
            (0..DISC_PSI_STEPS).map(move |k| {
                (
                    k as f64 * psi_step,
                    theta_max_rad * r as f64 / DISC_THETA_STEPS as f64,
                )
            })
        }))
        .collect();
    let values: Vec<Vec<f64>> = grid
        .par_iter()
        .map(|&(psi, theta)| limb_d(psi, theta))
        .collect::<Result<_, _>>()?;
    let index = |r: usize, k: usize| 1 + (r - 1) * DISC_PSI_STEPS + k % DISC_PSI_STEPS;
    let neighbours = |g: usize| -> Vec<usize> {
        if g == 0 {
            return (0..DISC_PSI_STEPS).map(|k| index(1, k)).collect();
        }
        let (r, k) = (1 + (g - 1) / DISC_PSI_STEPS, (g - 1) % DISC_PSI_STEPS);
        let mut v = vec![
            index(r, k + 1),
            index(r, k + DISC_PSI_STEPS - 1),
            if r == 1 { 0 } else { index(r - 1, k) },
        ];
        if r < DISC_THETA_STEPS {
            v.push(index(r + 1, k));
        }
        v
    };
    // Per (limb, sense): the grid's local extremes, best first. `sign` = 1 maximises.
    let jobs: Vec<(usize, f64, usize)> = (0..n)
        .flat_map(|limb| [(limb, -1.0), (limb, 1.0)])
        .flat_map(|(limb, sign)| {
            let mut local: Vec<usize> = (0..grid.len())
                .filter(|&g| {
                    neighbours(g)
                        .iter()
                        .all(|&h| sign * values[g][limb] >= sign * values[h][limb])
                })
                .collect();
            local.sort_by(|&a, &b| (sign * values[b][limb]).total_cmp(&(sign * values[a][limb])));
            local.truncate(DISC_CANDIDATES);
            local.into_iter().map(move |g| (limb, sign, g))
        })
        .collect();
    let refine =
        |&(limb, sign, g): &(usize, f64, usize)| -> Result<(usize, f64, LimbExtreme), ModelError> {
            let (mut psi, mut theta) = grid[g];
            let mut d = values[g][limb];
            let mut step = psi_step / 2.0;
            while step > DISC_STEP_RAD {
                let mut moved = false;
                for (dpsi, dtheta) in [(step, 0.0), (-step, 0.0), (0.0, step), (0.0, -step)] {
                    let p = psi + dpsi;
                    let t = (theta + dtheta).clamp(0.0, theta_max_rad);
                    let v = limb_d(p, t)?[limb];
                    if sign * (v - d) > 0.0 {
                        (psi, theta, d) = (p, t, v);
                        moved = true;
                    }
                }
                if !moved {
                    step /= 2.0;
                }
            }
            let extreme = LimbExtreme {
                d_m: d,
                pose: Pose {
                    psi_rad: psi.rem_euclid(2.0 * std::f64::consts::PI),
                    theta_rad: theta,
                    z_m,
                },
                limb: limb + 1,
            };
            Ok((limb, sign, extreme))
        };
    let refined: Vec<(usize, f64, LimbExtreme)> =
        jobs.par_iter().map(refine).collect::<Result<_, _>>()?;
    let best = |limb: usize, sign: f64| {
        refined
            .iter()
            .filter(|r| r.0 == limb && r.1 == sign)
            .map(|r| r.2)
            .max_by(|a, b| (sign * a.d_m).total_cmp(&(sign * b.d_m)))
            .expect("every limb has a grid extreme in each sense: the grid's best point")
    };
    Ok((0..n)
        .map(|i| DiscRange {
            min: best(i, -1.0),
            max: best(i, 1.0),
        })
        .collect())
}

/// [`disc_ranges`]' grid in psi: 72 steps of 5 deg. Fine enough that a limb's coordinate,
/// near sinusoidal in psi on a ring, has one grid local extreme a true one (its lobes are
/// 180 deg wide); the suite machines' extremes are found from it to 1e-12 m of the brute
/// force (`model/tests/reach.rs`).
pub const DISC_PSI_STEPS: usize = 72;

/// [`disc_ranges`]' grid in theta: 8 rings out to theta_max (and the centre).
pub const DISC_THETA_STEPS: usize = 8;

/// [`disc_ranges`] refines this many grid local extremes a limb and sense: 3, for machines
/// whose coordinate has more than one extreme of nearly equal value over the disc.
pub const DISC_CANDIDATES: usize = 3;

/// [`disc_ranges`]' last compass step, rad: 1e-8. The coordinate is flat to second order at
/// an interior extreme (an error of 1e-8 rad costs about 1e-16 m at a metre's curvature) and
/// an extreme on the rim has theta at the clamp exactly; far below the stroke check's
/// tolerance [`STROKE_TOLERANCE_M`] either way.
pub const DISC_STEP_RAD: f64 = 1e-8;

/// The allowed interval of an actuated coordinate, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrokeRange {
    /// Smallest allowed value, m.
    pub min_m: f64,
    /// Largest allowed value, m.
    pub max_m: f64,
}

impl StrokeRange {
    /// How far `d_m` lies outside the range, m: positive outside, zero or negative inside.
    pub fn excess_m(&self, d_m: f64) -> f64 {
        (self.min_m - d_m).max(d_m - self.max_m)
    }
}

/// An actuated coordinate may leave its stroke by this much and still count as inside, m: the
/// stroke ends are extremes found to 1e-10 rad, where the coordinate is flat to second order
/// (an error far below 1e-12 m), and a map's pose on an extreme reproduces it up to the
/// closure's rounding (1e-14 m); 1 nm is far above both and far below anything mechanical.
pub const STROKE_TOLERANCE_M: f64 = 1e-9;

/// One limb's stroke at a pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimbStroke {
    /// The limb, 1-based.
    pub limb: usize,
    /// Its actuated coordinate (d_i, or q_i on a rail), m.
    pub d_m: f64,
    /// The allowed range.
    pub allowed: StrokeRange,
}

impl LimbStroke {
    /// True when the coordinate lies in its stroke (within [`STROKE_TOLERANCE_M`]).
    pub fn in_stroke(&self) -> bool {
        self.allowed.excess_m(self.d_m) <= STROKE_TOLERANCE_M
    }
}

/// A joint turned past its range at a pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointTurn {
    /// The limb, 1-based.
    pub limb: usize,
    /// Which joint.
    pub joint: JointRole,
    /// How far it has turned from its home configuration, rad.
    pub angle_rad: f64,
    /// Its range, rad.
    pub range_rad: f64,
}

/// A body of the interference check.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Body {
    /// A limb body, 1-based.
    Limb(usize),
    /// The platform disc.
    Platform,
    /// The base disc.
    Base,
}

impl std::fmt::Display for Body {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Body::Limb(i) => write!(f, "limb {i}"),
            Body::Platform => write!(f, "platform"),
            Body::Base => write!(f, "base"),
        }
    }
}

/// One checked pair of bodies at a pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairClearance {
    /// The first body.
    pub first: Body,
    /// The second body.
    pub second: Body,
    /// Their distance, m (parry3d's `distance`): the gap between them, 0 when they touch or
    /// overlap (how deep an overlap is would need parry's EPA, which its `alloc` feature
    /// carries and the model does not enable). For a limb against the platform or the base,
    /// without the part of the limb at its own joint ([`ReachRules`]); infinite if no part is
    /// left. Between two limbs exact to rounding; against a disc, GJK's upper bound, which
    /// stops short of converging on the curved rim: up to 5.5 um above the true distance over
    /// the prototype's work-plane disc.
    pub distance_m: f64,
    /// True when `distance_m` <= [`ReachRules::min_gap_m`].
    pub interfering: bool,
}

/// The reachability verdict at one pose.
#[derive(Debug, Clone, PartialEq)]
pub struct Reach {
    /// Each limb's actuated coordinate against its stroke, in limb order.
    pub limbs: Vec<LimbStroke>,
    /// Every checked pair, in the order: limb pairs (1-2, 1-3, ..., 2-3, ...), each limb with
    /// the platform, each limb with the base, platform-base.
    pub pairs: Vec<PairClearance>,
    /// The joints turned past their range.
    pub turned: Vec<JointTurn>,
    /// The closure Jacobian's condition number where it exceeds
    /// [`ReachRules::max_condition`] (a pose near a singularity), with the joint whose
    /// variable its weakest direction moves most.
    pub singular: Option<(f64, Option<(usize, JointRole)>)>,
}

impl Reach {
    /// The limbs whose actuated coordinate leaves the stroke.
    pub fn out_of_stroke(&self) -> impl Iterator<Item = &LimbStroke> {
        self.limbs.iter().filter(|l| !l.in_stroke())
    }

    /// The pairs that interfere.
    pub fn interfering(&self) -> impl Iterator<Item = &PairClearance> {
        self.pairs.iter().filter(|p| p.interfering)
    }

    /// The pair with the smallest distance (the first such in [`Reach::pairs`] order).
    pub fn smallest_clearance(&self) -> &PairClearance {
        self.pairs.iter().fold(&self.pairs[0], |a, b| {
            if b.distance_m < a.distance_m { b } else { a }
        })
    }

    /// True when every limb is in its stroke, every joint in its range, no pair interferes
    /// and the pose is not near a singularity.
    pub fn is_reachable(&self) -> bool {
        self.out_of_stroke().next().is_none()
            && self.interfering().next().is_none()
            && self.turned.is_empty()
            && self.singular.is_none()
    }
}

/// A limb body's shape for the interference check, in the limb frame.
#[derive(Debug, Clone, Copy)]
enum Profile {
    /// A box of half-width (along x_i) and half-height (along y_i).
    Box(f64, f64),
    /// A round bar of this radius.
    Round(f64),
}

/// The reachability check, built once per parameter set: the stroke ranges, the home
/// configuration (for the joints' ranges) and the bodies' shapes. `check` takes `&self` and
/// holds no interior mutability, so one checker serves many threads.
#[derive(Debug, Clone)]
pub struct ReachChecker {
    rules: ReachRules,
    machine: Machine,
    strokes: Vec<StrokeRange>,
    /// Per limb: the body axis at home in the base frame and in the platform frame.
    home_axes: Vec<(Vector3<f64>, Vector3<f64>)>,
    profiles: Vec<Profile>,
    platform: Cylinder,
    platform_mid_w: f64,
    base: Cylinder,
    base_aabb: Aabb,
    /// Takes parry's cylinder axis (local y) to local z.
    y_to_z: PRotation,
}

impl ReachChecker {
    /// Validate `workspace` and `rules` and build the checker for `params`.
    ///
    /// Errors: [`ModelError::InvalidParameter`] for a bad field (`h_max_m`, `stroke_m`,
    /// `theta_max_rad`, a [`ReachRules`] field, or a non-positive section side); the inverse
    /// position's errors if a pose of the disc(s) the stroke rule reads does not close.
    pub fn new(
        params: &Params,
        workspace: &Workspace,
        rules: &ReachRules,
    ) -> Result<Self, ModelError> {
        rules.validate(params)?;
        let invalid = |name, value, allowed| ModelError::InvalidParameter {
            name,
            value,
            allowed,
        };
        let Workspace {
            h_max_m,
            stroke_m,
            theta_max_rad,
        } = *workspace;
        if !(h_max_m.is_finite() && h_max_m > 0.0) {
            return Err(invalid("h_max_m", h_max_m, "a finite number > 0"));
        }
        if !(theta_max_rad.is_finite()
            && theta_max_rad > 0.0
            && theta_max_rad < std::f64::consts::FRAC_PI_2)
        {
            return Err(invalid(
                "theta_max_rad",
                theta_max_rad,
                "strictly between 0 and pi/2",
            ));
        }
        let machine = &params.machine;
        let q = |l: &covalid_machine::Limb| crate::kinematics::placement(l.angle_rad);
        let platform_radius = machine
            .limbs
            .iter()
            .map(|l| (q(l) * l.platform_joint.point_m).xy().norm())
            .fold(0.0, f64::max);
        let base_radius = machine
            .limbs
            .iter()
            .map(|l| match &l.base {
                BaseSide::Through { joint, .. } => (q(l) * joint.point_m).xy().norm(),
                BaseSide::Rail { rail, .. } => (q(l) * rail.origin_m).xy().norm(),
            })
            .fold(0.0, f64::max);
        let profiles: Vec<Profile> = machine
            .limbs
            .iter()
            .map(|l| match l.body.section {
                Section::HollowBox { w1_m, h1_m, .. } => Profile::Box(w1_m / 2.0, h1_m / 2.0),
                Section::Tube {
                    outer_diameter_m, ..
                } => Profile::Round(outer_diameter_m / 2.0),
                // Given constants have no outline: a solid round bar of the same polar moment,
                // I_p = pi r^4 / 2.
                Section::Given {
                    ix_m4,
                    iy_m4,
                    polar_m4,
                    ..
                } => Profile::Round(
                    (2.0 * polar_m4.unwrap_or(ix_m4 + iy_m4) / std::f64::consts::PI).powf(0.25),
                ),
            })
            .collect();
        for (name, value) in [
            ("platform radius", platform_radius),
            ("base radius", base_radius),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(invalid(name, value, "a finite number > 0"));
            }
        }
        let lowest_joint = machine
            .limbs
            .iter()
            .map(|l| l.platform_joint.point_m.xy().norm())
            .fold(0.0, f64::max);
        // A limb's own stroke, where the machine gives one; the rule's otherwise.
        let given: Vec<Option<(f64, f64)>> = machine
            .limbs
            .iter()
            .map(|l| match &l.base {
                BaseSide::Through { slide, .. } => slide.stroke_m,
                BaseSide::Rail { rail, .. } => rail.stroke_m,
            })
            .collect();
        let needs_rule = given.iter().any(Option::is_none);
        // The workspace's stroke matters only to the rule, for limbs without a stroke of their own.
        if needs_rule && !(stroke_m.is_finite() && stroke_m > 0.0) {
            return Err(invalid("stroke_m", stroke_m, "a finite number > 0"));
        }
        let ruled: Vec<StrokeRange> = if !needs_rule {
            Vec::new()
        } else {
            match rules.stroke {
                StrokeRule::WorkspaceHeight => {
                    // The coordinate's extremes over the workspace cylinder lie on its bottom
                    // and top discs where it is monotone in z (d_i grows with z wherever A_i
                    // is above the base plane), provided the lowest platform joint stays above
                    // z = 0; both discs are searched.
                    let z_low = h_max_m - stroke_m;
                    if z_low - lowest_joint * theta_max_rad.sin() <= 0.0 {
                        return Err(invalid(
                            "stroke_m",
                            stroke_m,
                            "less than H_max - r_p sin(theta_max) (the bottom of the workspace \
                             must keep every platform joint above the base plane)",
                        ));
                    }
                    let bottom = disc_ranges(machine, z_low, theta_max_rad)?;
                    let top = disc_ranges(machine, h_max_m, theta_max_rad)?;
                    bottom
                        .iter()
                        .zip(&top)
                        .map(|(b, t)| StrokeRange {
                            min_m: b.min.d_m.min(t.min.d_m),
                            max_m: b.max.d_m.max(t.max.d_m),
                        })
                        .collect()
                }
                StrokeRule::TopAtWorkPlane => disc_ranges(machine, h_max_m, theta_max_rad)?
                    .iter()
                    .map(|r| StrokeRange {
                        min_m: r.max.d_m - stroke_m,
                        max_m: r.max.d_m,
                    })
                    .collect(),
                StrokeRule::CentredAtHome => {
                    let home = Pose {
                        psi_rad: 0.0,
                        theta_rad: 0.0,
                        z_m: h_max_m,
                    };
                    inverse_position(machine, &home)?
                        .limbs
                        .iter()
                        .map(|l| StrokeRange {
                            min_m: l.actuated_m() - stroke_m / 2.0,
                            max_m: l.actuated_m() + stroke_m / 2.0,
                        })
                        .collect()
                }
            }
        };
        let strokes = given
            .iter()
            .enumerate()
            .map(|(i, g)| match g {
                Some((lo, hi)) => StrokeRange {
                    min_m: *lo,
                    max_m: *hi,
                },
                None => ruled[i],
            })
            .collect();
        let home = inverse_position(
            machine,
            &Pose {
                psi_rad: 0.0,
                theta_rad: 0.0,
                z_m: h_max_m,
            },
        )?;
        let home_axes = home
            .limbs
            .iter()
            .map(|l| (l.s(), home.rotation.transpose() * l.s()))
            .collect();
        let platform_mid_w = machine
            .limbs
            .iter()
            .map(|l| l.platform_joint.point_m.z)
            .sum::<f64>()
            / machine.limbs.len() as f64;
        let base = Cylinder::new(rules.base_thickness_m / 2.0, base_radius);
        let y_to_z = PRotation::from_rotation_x(std::f64::consts::FRAC_PI_2);
        Ok(Self {
            rules: *rules,
            machine: machine.clone(),
            strokes,
            home_axes,
            profiles,
            platform: Cylinder::new(rules.platform_thickness_m / 2.0, platform_radius),
            platform_mid_w,
            base,
            base_aabb: base.compute_aabb(&PPose::from_rotation(y_to_z)),
            y_to_z,
        })
    }

    /// The allowed range of each limb's actuated coordinate.
    pub fn stroke_ranges(&self) -> &[StrokeRange] {
        &self.strokes
    }

    /// The rules the checker was built with.
    pub fn rules(&self) -> &ReachRules {
        &self.rules
    }

    /// The joints of `geometry` turned past their ranges.
    fn turned(&self, geometry: &PoseGeometry) -> Vec<JointTurn> {
        let mut out = Vec::new();
        for (i, (limb, lp)) in self.machine.limbs.iter().zip(&geometry.limbs).enumerate() {
            let (home_base, home_platform) = self.home_axes[i];
            let base_joint = crate::params::base_joint(limb);
            let angle = |a: Vector3<f64>, b: Vector3<f64>| a.dot(&b).clamp(-1.0, 1.0).acos();
            let seen_from_platform = geometry.rotation.transpose() * lp.s();
            for (joint, role, turn) in [
                (base_joint, JointRole::Base, angle(lp.s(), home_base)),
                (
                    &limb.platform_joint,
                    JointRole::Platform,
                    angle(seen_from_platform, home_platform),
                ),
            ] {
                if let Some(range) = joint.range_rad
                    && turn > range
                {
                    out.push(JointTurn {
                        limb: i + 1,
                        joint: role,
                        angle_rad: turn,
                        range_rad: range,
                    });
                }
            }
        }
        out
    }

    /// Check a pose. `geometry` must come from [`inverse_position`] with the same parameters
    /// the checker was built from; `condition` is the closure's condition number at the pose
    /// ([`crate::kinematics::mobility`]) and its weakest joint, if known.
    pub fn check(
        &self,
        geometry: &PoseGeometry,
        condition: Option<(f64, Option<(usize, JointRole)>)>,
    ) -> Reach {
        let limbs: Vec<LimbStroke> = geometry
            .limbs
            .iter()
            .enumerate()
            .map(|(i, l)| LimbStroke {
                limb: i + 1,
                d_m: l.actuated_m(),
                allowed: self.strokes[i],
            })
            .collect();
        let n = geometry.limbs.len();
        let rotations: Vec<PRotation> = geometry.limbs.iter().map(|l| quat(&l.frame)).collect();
        // The body of limb i from `front` to `back` metres behind A_i, with its pose.
        let segment_pose = |i: usize, front: f64, back: f64| {
            let l: &LimbPose = &geometry.limbs[i];
            let centre = l.a - (front + back) / 2.0 * l.s();
            PPose::from_parts(vec(&centre), rotations[i])
        };
        let shape = |i: usize, from: f64, to: f64| -> Box<dyn Shape> {
            let half = (to - from) / 2.0;
            match self.profiles[i] {
                Profile::Box(hw, hh) => Box::new(Cuboid::new(PVector::new(hw, hh, half))),
                // parry's cylinder runs along its local y; the limb's axis is its frame's z.
                Profile::Round(r) => Box::new(Cylinder::new(half, r)),
            }
        };
        // Round bars need their y axis turned onto the limb's z.
        let oriented = |i: usize, pose: PPose| match self.profiles[i] {
            Profile::Box(..) => pose,
            Profile::Round(_) => PPose::from_parts(pose.translation, pose.rotation * self.y_to_z),
        };
        let length = |i: usize| self.machine.limbs[i].body.length_m;
        let gap = |p1: &PPose, g1: &dyn Shape, p2: &PPose, g2: &dyn Shape| {
            query::distance(p1, g1, p2, g2)
                .expect("parry3d supports every cuboid and cylinder pair")
                .distance
        };
        let platform_centre = geometry.p + geometry.rotation.column(2) * self.platform_mid_w;
        let platform_pose = PPose::from_parts(
            vec(&platform_centre),
            quat(&geometry.rotation) * self.y_to_z,
        );
        let base_pose = PPose::from_rotation(self.y_to_z);
        let c_s = self.rules.s_joint_clearance_m;
        let c_r = self.rules.r_joint_clearance_m;

        let mut pairs = Vec::with_capacity(n * (n - 1) / 2 + 2 * n + 1);
        let mut record = |first: Body, second: Body, d: f64| {
            pairs.push(PairClearance {
                first,
                second,
                distance_m: d,
                interfering: d <= self.rules.min_gap_m,
            })
        };
        // Limbs against each other without the part at their platform joints (within the
        // platform-joint clearance of the front end): there the joints' hardware holds them
        // apart, as it holds a limb off the platform (the Exechon's legs meet the platform 156
        // mm apart, closer than their sections' half-diagonals add up to).
        let whole: Vec<(Box<dyn Shape>, PPose)> = (0..n)
            .map(|i| {
                let from = c_s.min(length(i));
                (
                    shape(i, from, length(i)),
                    oriented(i, segment_pose(i, from, length(i))),
                )
            })
            .collect();
        for i in 0..n {
            for j in i + 1..n {
                let d = gap(&whole[i].1, &*whole[i].0, &whole[j].1, &*whole[j].0);
                record(Body::Limb(i + 1), Body::Limb(j + 1), d);
            }
        }
        for i in (0..n).filter(|_| self.rules.platform_thickness_m > 0.0) {
            let d = if c_s < length(i) {
                let part = shape(i, c_s, length(i));
                let pose = oriented(i, segment_pose(i, c_s, length(i)));
                gap(&pose, &*part, &platform_pose, &self.platform)
            } else {
                f64::INFINITY
            };
            record(Body::Limb(i + 1), Body::Platform, d);
        }
        for i in (0..n).filter(|_| self.rules.base_thickness_m > 0.0) {
            // The body on each side of its base station, outside the base joint's clearance;
            // a side shorter than the clearance has nothing to test. The side whose bounding
            // box is nearer the base's goes first, and the other is skipped when its bounding
            // boxes' gap (a lower bound of its distance) is no smaller than the first's
            // distance: the minimum stays exact, for about half the cost.
            let d_i = geometry.limbs[i].d_m;
            let mut sides: Vec<(f64, Box<dyn Shape>, PPose)> =
                [(0.0, d_i - c_r), (d_i + c_r, length(i))]
                    .into_iter()
                    .filter(|(from, to)| to > from)
                    .map(|(from, to)| {
                        let part = shape(i, from, to);
                        let pose = oriented(i, segment_pose(i, from, to));
                        let bound = aabb_gap(&part.compute_aabb(&pose), &self.base_aabb);
                        (bound, part, pose)
                    })
                    .collect();
            sides.sort_by(|a, b| a.0.total_cmp(&b.0));
            let mut d = f64::INFINITY;
            for (bound, part, pose) in &sides {
                if *bound < d {
                    d = d.min(gap(pose, &**part, &base_pose, &self.base));
                }
            }
            record(Body::Limb(i + 1), Body::Base, d);
        }
        if self.rules.platform_thickness_m > 0.0 && self.rules.base_thickness_m > 0.0 {
            record(
                Body::Platform,
                Body::Base,
                gap(&platform_pose, &self.platform, &base_pose, &self.base),
            );
        }
        // A NaN condition number counts as singular.
        let singular = condition.filter(|(c, _)| c.is_nan() || *c > self.rules.max_condition);
        Reach {
            limbs,
            pairs,
            turned: self.turned(geometry),
            singular,
        }
    }
}

/// The distance between two axis-aligned boxes: a lower bound of their contents' distance.
fn aabb_gap(a: &Aabb, b: &Aabb) -> f64 {
    let below = a.mins - b.maxs;
    let above = b.mins - a.maxs;
    below.max(above).max(PVector::ZERO).length()
}

/// The one place nalgebra meets parry's glam types: a point or vector.
fn vec(v: &Vector3<f64>) -> PVector {
    PVector::new(v.x, v.y, v.z)
}

/// A rotation matrix (columns: the rotated frame's axes) as parry's quaternion.
fn quat(m: &Matrix3<f64>) -> PRotation {
    let col = |j: usize| PVector::new(m[(0, j)], m[(1, j)], m[(2, j)]);
    PRotation::from_mat3(&PMatrix::from_cols(col(0), col(1), col(2)))
}
