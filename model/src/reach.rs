//! Reachability of a pose beyond the inverse position: does every limb's joint distance d_i lie
//! within its stroke, and do the limb bodies, the platform and the base keep clear of one
//! another?
//!
//! The paper gives the working stroke (s = 200 mm) but not where it lies along d_i, so the
//! stroke's position is a rule, [`StrokeRule`], chosen in [`ReachRules`]. The bodies are simple
//! stated shapes (parry3d's `Cuboid` and `Cylinder`), built once by [`ReachChecker::new`]:
//!
//! - each limb body: a box of the real outer section, w1 along the revolute axis x_i, h1 along
//!   y_i, length L from A_i back to C_i along -s_i (the FE model's limb, [`LimbPose`]);
//! - the platform: a disc of radius r_p (out to the S-joint centres) and thickness
//!   [`ReachRules::platform_thickness_m`], its mid-plane through the S-joint centres, normal w;
//! - the base: a disc of radius r_b (out to the R-joint centres) and thickness
//!   [`ReachRules::base_thickness_m`], its mid-plane z = 0 (the plane of the R-joint axes).
//!
//! A limb necessarily meets the platform at its own S joint and the base at its own R joint:
//! there the joint's own hardware (the spherical bearing's housing, the closed frame) is the
//! contact, not interference. So a limb is tested against the platform without the part of its
//! body within [`ReachRules::s_joint_clearance_m`] of A_i along its axis, and against the base
//! without the part within [`ReachRules::r_joint_clearance_m`] of B_i (on both sides: the body
//! runs through the R joint). Limb bodies are tested against each other whole.
//!
//! [`ReachChecker::check`] is cheap (at most 13 parry distance queries, no allocation: about
//! 20 us a pose in a release build) and takes `&self`, so a map can call it from many threads.

use nalgebra::{Matrix3, Vector3};
use parry3d_f64::{
    bounding_volume::Aabb,
    math::{Matrix as PMatrix, Pose as PPose, Rotation as PRotation, Vector as PVector},
    query,
    shape::{Cuboid, Cylinder, Shape},
};

use crate::{
    A3Params, ModelError, Pose, PoseGeometry,
    kinematics::{LimbPose, inverse_position},
    params::Geometry,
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
    /// more over the prototype's work-plane disc.
    pub base_thickness_m: f64,
    /// A pair of bodies interferes when their distance is at most this, m. Default 0: touching
    /// or overlapping.
    pub min_gap_m: f64,
}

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
        }
    }

    /// Check every field against `params` (the limb length bounds the clearances).
    pub fn validate(&self, params: &A3Params) -> Result<(), ModelError> {
        let length = params.geometry.limb_length_m;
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
                    "from 0 up to (not including) the limb length L",
                ));
            }
        }
        for (name, value) in [
            ("platform_thickness_m", self.platform_thickness_m),
            ("base_thickness_m", self.base_thickness_m),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(invalid(name, value, "a finite number > 0"));
            }
        }
        if !(self.min_gap_m.is_finite() && self.min_gap_m >= 0.0) {
            return Err(invalid("min_gap_m", self.min_gap_m, "a finite number >= 0"));
        }
        Ok(())
    }
}

/// An extreme of d_i over a disc of poses: its value, the pose and the limb.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimbExtreme {
    /// The joint distance d_i, m.
    pub d_m: f64,
    /// The pose where it occurs.
    pub pose: Pose,
    /// The limb, 1 to 3.
    pub limb: usize,
}

/// The smallest and the largest d_i over a disc of poses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscRange {
    /// The smallest d_i.
    pub min: LimbExtreme,
    /// The largest d_i.
    pub max: LimbExtreme,
}

/// The range of d_i over all limbs and the disc z = `z_m`, theta in [0, `theta_max_rad`], all
/// psi: a 1 deg by theta_max/40 grid, each extreme then refined by a compass search to 1e-10
/// rad. Errors if a pose on the way is unreachable ([`ModelError::Unreachable`]).
pub fn disc_range(
    geometry: &Geometry,
    z_m: f64,
    theta_max_rad: f64,
) -> Result<DiscRange, ModelError> {
    let limb_d = |psi: f64, theta: f64| -> Result<[f64; 3], ModelError> {
        let pose = Pose {
            psi_rad: psi,
            theta_rad: theta.clamp(0.0, theta_max_rad),
            z_m,
        };
        Ok(inverse_position(geometry, &pose)?.limbs.map(|l| l.d_m))
    };
    let extreme = |psi: f64, theta: f64, limb: usize| LimbExtreme {
        d_m: f64::NAN,
        pose: Pose {
            psi_rad: psi,
            theta_rad: theta,
            z_m,
        },
        limb: limb + 1,
    };
    let mut lo = extreme(0.0, 0.0, 0);
    let mut hi = lo;
    lo.d_m = f64::INFINITY;
    hi.d_m = f64::NEG_INFINITY;
    const THETA_STEPS: usize = 40;
    for it in 0..=THETA_STEPS {
        let theta = theta_max_rad * it as f64 / THETA_STEPS as f64;
        for ip in 0..360 {
            let psi = (ip as f64).to_radians();
            for (limb, d) in limb_d(psi, theta)?.into_iter().enumerate() {
                if d < lo.d_m {
                    lo = LimbExtreme {
                        d_m: d,
                        ..extreme(psi, theta, limb)
                    };
                }
                if d > hi.d_m {
                    hi = LimbExtreme {
                        d_m: d,
                        ..extreme(psi, theta, limb)
                    };
                }
            }
        }
    }
    // Refine by a compass search in (psi, theta), theta kept in [0, theta_max]: d_i is smooth,
    // so the grid's best point is within a step of the extreme. `sign` = 1 maximises.
    let refine = |start: LimbExtreme, sign: f64| -> Result<LimbExtreme, ModelError> {
        let mut best = start;
        let mut step = 1f64.to_radians();
        while step > 1e-10 {
            let mut moved = false;
            for (dpsi, dtheta) in [(step, 0.0), (-step, 0.0), (0.0, step), (0.0, -step)] {
                let psi = best.pose.psi_rad + dpsi;
                let theta = (best.pose.theta_rad + dtheta).clamp(0.0, theta_max_rad);
                let d = limb_d(psi, theta)?[best.limb - 1];
                if sign * (d - best.d_m) > 0.0 {
                    best.d_m = d;
                    best.pose.psi_rad = psi;
                    best.pose.theta_rad = theta;
                    moved = true;
                }
            }
            if !moved {
                step /= 2.0;
            }
        }
        Ok(best)
    };
    Ok(DiscRange {
        min: refine(lo, -1.0)?,
        max: refine(hi, 1.0)?,
    })
}

/// The allowed interval of d_i, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrokeRange {
    /// Shortest allowed d_i, m.
    pub min_m: f64,
    /// Longest allowed d_i, m.
    pub max_m: f64,
}

impl StrokeRange {
    /// How far `d_m` lies outside the range, m: positive outside, zero or negative inside.
    pub fn excess_m(&self, d_m: f64) -> f64 {
        (self.min_m - d_m).max(d_m - self.max_m)
    }
}

/// d_i may leave its stroke by this much and still count as inside, m: the stroke ends are
/// extremes found to 1e-10 rad, where d_i is flat to second order (an error far below 1e-12 m),
/// and a map's pose on an extreme reproduces it up to rounding (1e-16 of a metre); 1 nm is far
/// above both and far below anything mechanical.
pub const STROKE_TOLERANCE_M: f64 = 1e-9;

/// One limb's stroke at a pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimbStroke {
    /// The limb, 1 to 3.
    pub limb: usize,
    /// Its joint distance d_i, m.
    pub d_m: f64,
    /// The allowed range of d_i.
    pub allowed: StrokeRange,
}

impl LimbStroke {
    /// True when d_i lies in its stroke (within [`STROKE_TOLERANCE_M`]).
    pub fn in_stroke(&self) -> bool {
        self.allowed.excess_m(self.d_m) <= STROKE_TOLERANCE_M
    }
}

/// A body of the interference check.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Body {
    /// A limb body, numbered 1 to 3.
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
    /// left (a clearance longer than the limb on both sides of B_i). Between two limbs exact
    /// to rounding; against a disc, GJK's upper bound, which stops short of converging on the
    /// curved rim: up to 5.5 um above the true distance over the prototype's work-plane disc.
    pub distance_m: f64,
    /// True when `distance_m` <= [`ReachRules::min_gap_m`].
    pub interfering: bool,
}

/// Number of pairs [`ReachChecker::check`] reports: limb-limb (3), limb-platform (3),
/// limb-base (3) and platform-base (1).
pub const PAIRS: usize = 10;

/// The reachability verdict at one pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reach {
    /// Each limb's d_i against its stroke, limbs 1 to 3.
    pub limbs: [LimbStroke; 3],
    /// Every checked pair, in the order limb 1-2, 1-3, 2-3, limbs 1 to 3 with the platform,
    /// limbs 1 to 3 with the base, platform-base.
    pub pairs: [PairClearance; PAIRS],
}

impl Reach {
    /// The limbs whose d_i leaves the stroke.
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

    /// True when every limb is in its stroke and no pair interferes.
    pub fn is_reachable(&self) -> bool {
        self.out_of_stroke().next().is_none() && self.interfering().next().is_none()
    }
}

/// The reachability check, built once per parameter set: the stroke range and the bodies'
/// shapes. `check` takes `&self` and holds no interior mutability, so one checker serves many
/// threads.
#[derive(Debug, Clone)]
pub struct ReachChecker {
    rules: ReachRules,
    stroke: StrokeRange,
    limb_length_m: f64,
    section_half: (f64, f64),
    limb_box: Cuboid,
    limb_box_for_platform: Cuboid,
    platform: Cylinder,
    base: Cylinder,
    base_aabb: Aabb,
    /// Takes parry's cylinder axis (local y) to local z.
    y_to_z: PRotation,
}

impl ReachChecker {
    /// Validate `workspace` and `rules` and build the checker for `params`.
    ///
    /// Errors: [`ModelError::InvalidParameter`] for a bad field (`h_max_m`, `stroke_m`,
    /// `theta_max_rad`, a [`ReachRules`] field, or a non-positive radius or section side); [`ModelError::Unreachable`] if a pose of
    /// the disc(s) the stroke rule reads is unreachable.
    pub fn new(
        params: &A3Params,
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
        if !(stroke_m.is_finite() && stroke_m > 0.0) {
            return Err(invalid("stroke_m", stroke_m, "a finite number > 0"));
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
        let g = &params.geometry;
        let s = &params.section;
        for (name, value) in [
            ("rp_m", g.rp_m),
            ("rb_m", g.rb_m),
            ("w1_m", s.w1_m),
            ("h1_m", s.h1_m),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(invalid(name, value, "a finite number > 0"));
            }
        }
        let stroke = match rules.stroke {
            StrokeRule::WorkspaceHeight => {
                // d_i grows with z wherever A_i is above the base plane (d d_i / dz =
                // (A_i)_z / d_i), so the extremes lie on the bottom and top discs, provided
                // the lowest A_i, at z - r_p sin(theta_max), stays above z = 0.
                let z_low = h_max_m - stroke_m;
                if z_low - g.rp_m * theta_max_rad.sin() <= 0.0 {
                    return Err(invalid(
                        "stroke_m",
                        stroke_m,
                        "less than H_max - r_p sin(theta_max) (the bottom of the workspace must \
                         keep every S joint above the base plane)",
                    ));
                }
                StrokeRange {
                    min_m: disc_range(g, z_low, theta_max_rad)?.min.d_m,
                    max_m: disc_range(g, h_max_m, theta_max_rad)?.max.d_m,
                }
            }
            StrokeRule::TopAtWorkPlane => {
                let top = disc_range(g, h_max_m, theta_max_rad)?.max.d_m;
                StrokeRange {
                    min_m: top - stroke_m,
                    max_m: top,
                }
            }
            StrokeRule::CentredAtHome => {
                let home = Pose {
                    psi_rad: 0.0,
                    theta_rad: 0.0,
                    z_m: h_max_m,
                };
                let home = inverse_position(g, &home)?;
                let d = home.limbs[0].d_m;
                StrokeRange {
                    min_m: d - stroke_m / 2.0,
                    max_m: d + stroke_m / 2.0,
                }
            }
        };
        let (hw, hh) = (s.w1_m / 2.0, s.h1_m / 2.0);
        let base = Cylinder::new(rules.base_thickness_m / 2.0, g.rb_m);
        let y_to_z = PRotation::from_rotation_x(std::f64::consts::FRAC_PI_2);
        let length = g.limb_length_m;
        Ok(Self {
            rules: *rules,
            stroke,
            limb_length_m: length,
            section_half: (hw, hh),
            limb_box: Cuboid::new(PVector::new(hw, hh, length / 2.0)),
            limb_box_for_platform: Cuboid::new(PVector::new(
                hw,
                hh,
                (length - rules.s_joint_clearance_m) / 2.0,
            )),
            platform: Cylinder::new(rules.platform_thickness_m / 2.0, g.rp_m),
            base,
            base_aabb: base.compute_aabb(&PPose::from_rotation(y_to_z)),
            y_to_z,
        })
    }

    /// The allowed range of d_i the stroke rule gives.
    pub fn stroke_range(&self) -> StrokeRange {
        self.stroke
    }

    /// The rules the checker was built with.
    pub fn rules(&self) -> &ReachRules {
        &self.rules
    }

    /// Check a pose. `geometry` must come from [`inverse_position`] with the same parameters
    /// the checker was built from.
    pub fn check(&self, geometry: &PoseGeometry) -> Reach {
        let limbs: [LimbStroke; 3] = std::array::from_fn(|i| LimbStroke {
            limb: i + 1,
            d_m: geometry.limbs[i].d_m,
            allowed: self.stroke,
        });
        let rotations = geometry.limbs.map(|l| quat(&l.frame));
        // The box of limb i from `front` to `back` metres behind A_i, with its pose.
        let segment_pose = |i: usize, front: f64, back: f64| {
            let l: &LimbPose = &geometry.limbs[i];
            let centre = l.a - (front + back) / 2.0 * l.s();
            PPose::from_parts(vec(&centre), rotations[i])
        };
        let full = [0, 1, 2].map(|i| segment_pose(i, 0.0, self.limb_length_m));
        let gap = |p1: &PPose, g1: &dyn Shape, p2: &PPose, g2: &dyn Shape| {
            query::distance(p1, g1, p2, g2)
                .expect("parry3d supports every cuboid and cylinder pair")
                .distance
        };
        let platform_pose =
            PPose::from_parts(vec(&geometry.p), quat(&geometry.rotation) * self.y_to_z);
        let base_pose = PPose::from_rotation(self.y_to_z);
        let c_s = self.rules.s_joint_clearance_m;
        let c_r = self.rules.r_joint_clearance_m;
        let (hw, hh) = self.section_half;

        let mut d = [f64::INFINITY; PAIRS];
        d[0] = gap(&full[0], &self.limb_box, &full[1], &self.limb_box);
        d[1] = gap(&full[0], &self.limb_box, &full[2], &self.limb_box);
        d[2] = gap(&full[1], &self.limb_box, &full[2], &self.limb_box);
        for i in 0..3 {
            let front = segment_pose(i, c_s, self.limb_length_m);
            d[3 + i] = gap(
                &front,
                &self.limb_box_for_platform,
                &platform_pose,
                &self.platform,
            );
            // The body on each side of B_i, outside the R joint's clearance; a side shorter
            // than the clearance has nothing to test. The side whose bounding box is nearer
            // the base's goes first, and the other is skipped when its bounding boxes' gap (a
            // lower bound of its distance) is no smaller than the first's distance: the
            // minimum stays exact, for about half the cost.
            let d_i = geometry.limbs[i].d_m;
            let mut sides =
                [(0.0, d_i - c_r), (d_i + c_r, self.limb_length_m)].map(|(from, to)| {
                    (to > from).then(|| {
                        let part = Cuboid::new(PVector::new(hw, hh, (to - from) / 2.0));
                        let pose = segment_pose(i, from, to);
                        let bound = aabb_gap(&part.compute_aabb(&pose), &self.base_aabb);
                        (bound, part, pose)
                    })
                });
            let key = |side: &Option<(f64, Cuboid, PPose)>| side.as_ref().map_or(0.0, |s| s.0);
            sides.sort_by(|a, b| key(a).total_cmp(&key(b)));
            for (bound, part, pose) in sides.iter().flatten() {
                if *bound < d[6 + i] {
                    d[6 + i] = d[6 + i].min(gap(pose, part, &base_pose, &self.base));
                }
            }
        }
        d[9] = gap(&platform_pose, &self.platform, &base_pose, &self.base);

        const BODIES: [(Body, Body); PAIRS] = [
            (Body::Limb(1), Body::Limb(2)),
            (Body::Limb(1), Body::Limb(3)),
            (Body::Limb(2), Body::Limb(3)),
            (Body::Limb(1), Body::Platform),
            (Body::Limb(2), Body::Platform),
            (Body::Limb(3), Body::Platform),
            (Body::Limb(1), Body::Base),
            (Body::Limb(2), Body::Base),
            (Body::Limb(3), Body::Base),
            (Body::Platform, Body::Base),
        ];
        let pairs = std::array::from_fn(|k| PairClearance {
            first: BODIES[k].0,
            second: BODIES[k].1,
            distance_m: d[k],
            interfering: d[k] <= self.rules.min_gap_m,
        });
        Reach { limbs, pairs }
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
