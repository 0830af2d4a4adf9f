//! The reachability check (`reach.rs`) against closed forms: boxes at known distances, the
//! stroke ends from the inverse position written out by hand, the clearance of a limb from the
//! base at the home pose, and poses built to leave the stroke or to interfere; and, new with
//! machines as data, the stroke a machine gives its limbs itself (the 3-PRS's rails), the
//! singularity mark from the closure's condition number, and the joints' ranges.
//!
//! The checker now keeps one stroke range per limb (`stroke_ranges`), each from that limb's
//! own extremes over the discs (`disc_ranges`), where the A3's checker had one range, limb
//! 1's, for all three. By the A3's three-fold symmetry the three ranges are the same up to the
//! search's rounding, which the tests below assert (1e-12 m, as for the closed forms).

use crate::common::{MM, PRS_LINK, PRS_RB, PRS_RP, beta, params_of, three_prs};
use covalid_model::{
    ModelError, Params, PoseGeometry, inverse_position,
    kinematics::{JointRole, mobility},
    params::pose_deg_mm,
    reach::{
        Body, MAX_CONDITION, ReachChecker, ReachRules, STROKE_TOLERANCE_M, StrokeRange, StrokeRule,
        Workspace, disc_ranges,
    },
};
use nalgebra::{Matrix3, Vector3};

/// parry's GJK, between a box and a disc, returns an upper bound of the distance that stops
/// short of converging on the disc's curved rim: up to 5.5 um above the true distance over the
/// prototype's work-plane disc (measured against a convex minimisation of the point-to-disc
/// distance over the box). 20 um covers it with room; a misplaced shape is off by millimetres.
const GJK_ABS: f64 = 2e-5;

fn checker(stroke: StrokeRule) -> ReachChecker {
    let rules = ReachRules {
        stroke,
        ..ReachRules::prototype()
    };
    ReachChecker::new(&Params::prototype(), &Workspace::prototype(), &rules).unwrap()
}

fn at(psi_deg: f64, theta_deg: f64, z_mm: f64) -> PoseGeometry {
    inverse_position(
        &Params::prototype().machine,
        &pose_deg_mm(psi_deg, theta_deg, z_mm),
    )
    .unwrap()
}

/// `c.check` without the singularity mark (no condition number given), as the checks
/// before machines as data were made.
fn check(c: &ReachChecker, g: &PoseGeometry) -> covalid_model::reach::Reach {
    c.check(g, None)
}

/// d_1 of the prototype at psi = 0 (sign = -1) or psi = 180 deg (sign = +1), written out: there
/// limb 1 (beta = -90 deg) stays in its plane x = 0 with A_1 = (0, -r_p cos(theta) + q,
/// z + sign r_p sin(theta)), q = r_p (1 - cos(theta)) / 2 the parasitic p_y (Eq. 3).
fn d1_closed_form(theta: f64, z: f64, sign: f64) -> f64 {
    let (rp, rb) = (0.250, 0.314);
    let q = rp * (1.0 - theta.cos()) / 2.0;
    (rb - rp * theta.cos() + q).hypot(z + sign * rp * theta.sin())
}

/// Every limb's range of d_i over the work-plane disc is limb 1's closed form (limb i's
/// extremes lie at psi = 0 and 180 deg turned by 120 (i - 1) deg, by the three-fold
/// symmetry), each at the disc's rim and at the limb's own psi.
#[test]
fn disc_range_is_at_the_rim_in_closed_form() {
    let theta = 40f64.to_radians();
    let ranges = disc_ranges(&Params::prototype().machine, 0.775, theta).unwrap();
    assert_eq!(ranges.len(), 3);
    for (i, r) in ranges.iter().enumerate() {
        assert_eq!((r.min.limb, r.max.limb), (i + 1, i + 1));
        // The search converges to 1e-8 rad where d is flat to second order, so it lands on
        // the extreme up to rounding of metre-scale values: 1e-12 m is a thousand ulps. (The
        // closure adds its own error, below 1e-14 m: see tests/kinematics.rs.)
        assert!(
            (r.max.d_m - d1_closed_form(theta, 0.775, 1.0)).abs() < 1e-12,
            "limb {}: {r:?}",
            i + 1
        );
        assert!(
            (r.min.d_m - d1_closed_form(theta, 0.775, -1.0)).abs() < 1e-12,
            "limb {}: {r:?}",
            i + 1
        );
        assert!(
            (r.max.pose.theta_rad - theta).abs() < 1e-12
                && (r.min.pose.theta_rad - theta).abs() < 1e-12
        );
        // Limb i's longest d at psi = 180 + 120 (i - 1) deg, its shortest at 120 (i - 1) deg
        // (mod 360). These lie on the search's 5 deg grid, where it starts and stays
        // (measured: within 1e-14 deg). 1e-6 rad would still hold a search started off them:
        // d is flat to second order at its extreme, so the compass stops where a step changes d
        // by no more than rounding, |dpsi| ~ sqrt(eps d / d'') ~ 1e-7 rad.
        let turn = |psi_deg: f64| {
            let d = (psi_deg.to_radians() - (std::f64::consts::PI + beta(i) - beta(0)))
                .rem_euclid(2.0 * std::f64::consts::PI);
            d.min(2.0 * std::f64::consts::PI - d)
        };
        assert!(
            turn(r.max.pose.psi_rad.to_degrees()) < 1e-6,
            "limb {}: {r:?}",
            i + 1
        );
        assert!(
            turn(r.min.pose.psi_rad.to_degrees() + 180.0) < 1e-6,
            "limb {}: {r:?}",
            i + 1
        );
        // The numbers the stroke rules are built on: 632.8 to 947.9 mm, a 315 mm span.
        assert!((r.min.d_m - 0.63276).abs() < 1e-5 && (r.max.d_m - 0.94792).abs() < 1e-5);
    }
}

#[test]
fn stroke_ranges_of_each_rule() {
    let theta = 40f64.to_radians();
    let s = 0.200;
    let top = d1_closed_form(theta, 0.775, 1.0);
    let home = (0.064f64).hypot(0.775);
    // Same closed forms as above: 1e-12 m.
    let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
    // One range per limb now, each the closed form (three-fold symmetry).
    let all = |rule: StrokeRule, expect: &dyn Fn(&StrokeRange) -> bool| {
        let c = checker(rule);
        let ranges = c.stroke_ranges();
        assert_eq!(ranges.len(), 3);
        for (i, r) in ranges.iter().enumerate() {
            assert!(expect(r), "{rule:?} limb {}: {r:?}", i + 1);
        }
    };
    all(StrokeRule::WorkspaceHeight, &|r| {
        close(r.min_m, d1_closed_form(theta, 0.575, -1.0)) && close(r.max_m, top)
    });
    all(StrokeRule::TopAtWorkPlane, &|r| {
        close(r.min_m, top - s) && close(r.max_m, top)
    });
    all(StrokeRule::CentredAtHome, &|r| {
        close(r.min_m, home - s / 2.0) && close(r.max_m, home + s / 2.0)
    });
}

#[test]
fn poses_built_to_leave_the_stroke_are_flagged_and_others_not() {
    let c = checker(StrokeRule::WorkspaceHeight);
    let out =
        |g: &PoseGeometry| -> Vec<usize> { check(&c, g).out_of_stroke().map(|l| l.limb).collect() };
    // Home, and the very pose of the stroke's upper end: inside.
    assert!(out(&at(0.0, 0.0, 775.0)).is_empty());
    assert!(out(&at(180.0, 40.0, 775.0)).is_empty());
    assert!(out(&at(0.0, 40.0, 575.0)).is_empty());
    // 25 mm above the work plane at the same tilt, limb 1 is too long; 25 mm below the
    // workspace's bottom, too short.
    assert_eq!(out(&at(180.0, 40.0, 800.0)), vec![1]);
    assert_eq!(out(&at(0.0, 40.0, 550.0)), vec![1]);
    let r = check(&c, &at(180.0, 40.0, 800.0));
    let l = r.out_of_stroke().next().unwrap();
    assert!(l.d_m > l.allowed.max_m + STROKE_TOLERANCE_M && !r.is_reachable());

    // With a 200 mm stroke of d_i ending at the disc's top, the disc's short limb is out.
    let c = checker(StrokeRule::TopAtWorkPlane);
    assert_eq!(
        check(&c, &at(0.0, 40.0, 775.0))
            .out_of_stroke()
            .map(|l| l.limb)
            .collect::<Vec<_>>(),
        vec![1]
    );
    assert!(
        check(&c, &at(0.0, 0.0, 775.0))
            .out_of_stroke()
            .next()
            .is_none()
    );
}

/// The default rules mark no pose of the paper's disc (z = 775 mm, theta <= 40 deg) by its
/// stroke, so a default map covers all of Fig. 8; a 41 x 41 grid in (theta_x, theta_y).
#[test]
fn default_stroke_rule_covers_the_whole_disc() {
    let c = checker(ReachRules::prototype().stroke);
    let mut poses = 0;
    for i in 0..41 {
        for j in 0..41 {
            let (tx, ty) = (-40.0 + 2.0 * i as f64, -40.0 + 2.0 * j as f64);
            let theta = tx.hypot(ty);
            if theta <= 40.0 {
                poses += 1;
                let r = check(&c, &at(ty.atan2(tx).to_degrees(), theta, 775.0));
                assert!(r.out_of_stroke().next().is_none(), "{r:?}");
            }
        }
    }
    assert_eq!(poses, 1257);
}

/// At the home pose limb i leans inwards by alpha, tan(alpha) = (r_b - r_p) / H, in its
/// plane. The part above the R joint's clearance starts c_R up the axis from B_i; the lowest
/// points of that box are its inner lower corners, c_R cos(alpha) - (h1/2) sin(alpha) above
/// z = 0, radially inside r_b, so they face the base disc's top t_b/2 across a vertical gap.
#[test]
fn limb_clears_the_base_at_home_in_closed_form() {
    let rules = ReachRules::prototype();
    let r = check(&checker(rules.stroke), &at(0.0, 0.0, 775.0));
    let alpha = (0.064f64).atan2(0.775);
    let expected = rules.r_joint_clearance_m * alpha.cos()
        - 0.060 * alpha.sin()
        - rules.base_thickness_m / 2.0;
    for p in r
        .pairs
        .iter()
        .filter(|p| p.second == Body::Base && p.first != Body::Platform)
    {
        assert!(
            (p.distance_m - expected).abs() < GJK_ABS,
            "{p:?}, expected {expected}"
        );
    }
    // The three limbs alike (three-fold symmetry), and nothing interferes at home.
    assert!(r.is_reachable(), "{r:?}");
}

/// Without a clearance a limb touches the plate at its own joint: the exclusion is what keeps
/// the joint itself from counting as interference.
#[test]
fn a_limb_touches_its_own_joints_without_the_clearance() {
    let rules = ReachRules {
        s_joint_clearance_m: 0.0,
        r_joint_clearance_m: 0.0,
        ..ReachRules::prototype()
    };
    let c = ReachChecker::new(&Params::prototype(), &Workspace::prototype(), &rules).unwrap();
    let r = check(&c, &at(0.0, 0.0, 775.0));
    let bad: Vec<_> = r.interfering().map(|p| (p.first, p.second)).collect();
    assert_eq!(bad.len(), 6, "{r:?}");
    for i in 1..=3 {
        assert!(bad.contains(&(Body::Limb(i), Body::Platform)));
        assert!(bad.contains(&(Body::Limb(i), Body::Base)));
    }
    assert_eq!(r.smallest_clearance().distance_m, 0.0);
}

/// A pose of the mechanism rebuilt with limbs 1 and 2 as upright boxes whose rear ends are
/// 2.85 m up (far from the platform and base) and whose front ends differ by `offset`.
fn two_upright_limbs(offset: Vector3<f64>) -> PoseGeometry {
    let mut g = at(0.0, 0.0, 775.0);
    let length = 1.150;
    for (i, a) in [
        (0, Vector3::new(0.0, 0.0, 4.0)),
        (1, Vector3::new(0.0, 0.0, 4.0) + offset),
    ] {
        let l = &mut g.limbs[i];
        l.frame = Matrix3::identity();
        l.a = a;
        l.c = a - length * Vector3::z();
        l.b = a - 0.5 * Vector3::z();
        l.d_m = 0.5;
    }
    g
}

#[test]
fn parallel_boxes_at_known_distances() {
    let c = checker(StrokeRule::WorkspaceHeight);
    let limb_1_2 = |offset: Vector3<f64>| check(&c, &two_upright_limbs(offset)).pairs[0];
    // Side by side along x_i (the width w1 = 0.22 m), along y_i (the height h1 = 0.12 m), and
    // end to end along the axis (length L = 1.15 m, each box without the part within the
    // S-joint clearance 0.125 m of its platform end A_i): each gap is the offset less the
    // box's extent. The box-box query projects onto faces: exact to rounding (1e-15 m).
    for (offset, gap) in [
        (Vector3::new(0.300, 0.0, 0.0), 0.300 - 0.220),
        (Vector3::new(0.0, 0.200, 0.0), 0.200 - 0.120),
        (Vector3::new(0.0, 0.0, 1.200), 1.200 - (1.150 - 0.125)),
        (Vector3::new(0.250, 0.0, 0.3), 0.250 - 0.220),
    ] {
        let p = limb_1_2(offset);
        assert_eq!((p.first, p.second), (Body::Limb(1), Body::Limb(2)));
        assert!((p.distance_m - gap).abs() < 1e-14, "{offset:?}: {p:?}");
        assert!(!p.interfering);
    }
    // Overlapping boxes: distance 0, interfering.
    let p = limb_1_2(Vector3::new(0.200, 0.0, 0.0));
    assert!(p.distance_m == 0.0 && p.interfering, "{p:?}");
}

/// The limbs never come within 150 mm of each other on the prototype's disc, so a near
/// collision is built: two limbs 1 mm apart, judged against a required gap of 2 and 0.5 mm.
#[test]
fn a_near_collision_is_flagged_by_the_required_gap() {
    let g = two_upright_limbs(Vector3::new(0.221, 0.0, 0.0));
    for (min_gap_m, flagged) in [(0.002, true), (0.0005, false)] {
        let rules = ReachRules {
            min_gap_m,
            ..ReachRules::prototype()
        };
        let c = ReachChecker::new(&Params::prototype(), &Workspace::prototype(), &rules).unwrap();
        let r = check(&c, &g);
        let limbs: Vec<_> = r
            .interfering()
            .filter(|p| p.second == Body::Limb(2))
            .collect();
        assert_eq!(limbs.len(), usize::from(flagged), "{r:?}");
        // The smallest clearance is this pair's 1 mm (exact to rounding, see above).
        let s = r.smallest_clearance();
        assert!(
            s.first == Body::Limb(1) && s.second == Body::Limb(2),
            "{s:?}"
        );
        assert!((s.distance_m - 0.001).abs() < 1e-14);
        assert_eq!(r.is_reachable(), !flagged);
    }
}

/// Turning psi by 120 deg turns the mechanism onto itself with the limbs renumbered, so each
/// group of pair distances is the same set.
#[test]
fn clearances_have_the_three_fold_symmetry() {
    let c = checker(StrokeRule::WorkspaceHeight);
    for (psi, theta, z) in [
        (10.0, 35.0, 775.0),
        (75.0, 20.0, 700.0),
        (200.0, 40.0, 600.0),
    ] {
        let a = check(&c, &at(psi, theta, z));
        let b = check(&c, &at(psi + 120.0, theta, z));
        for group in [0..3, 3..6, 6..9, 9..10] {
            let sorted = |r: &covalid_model::reach::Reach| {
                let mut v: Vec<f64> = r.pairs[group.clone()]
                    .iter()
                    .map(|p| p.distance_m)
                    .collect();
                v.sort_by(f64::total_cmp);
                v
            };
            for (x, y) in sorted(&a).iter().zip(sorted(&b)) {
                // Two GJK runs from different starting points: each within GJK_ABS.
                assert!((x - y).abs() <= 2.0 * GJK_ABS, "{psi} {theta} {z}: {x} {y}");
            }
        }
    }
}

#[test]
fn the_checker_can_be_shared_between_threads() {
    fn shared<T: Send + Sync>() {}
    shared::<ReachChecker>();
}

#[test]
fn bad_rules_and_workspaces_are_refused_by_name() {
    let p = Params::prototype();
    let w = Workspace::prototype();
    let name = |rules: ReachRules, w: Workspace| match ReachChecker::new(&p, &w, &rules) {
        Err(ModelError::InvalidParameter { name, .. }) => name,
        other => panic!("{other:?}"),
    };
    let d = ReachRules::prototype();
    let bad = |f: fn(&mut ReachRules)| {
        let mut r = d;
        f(&mut r);
        name(r, w)
    };
    let length = p.machine.limbs[0].body.length_m;
    let at_length = ReachRules {
        s_joint_clearance_m: length,
        ..d
    };
    assert_eq!(name(at_length, w), "s_joint_clearance_m");
    assert_eq!(bad(|r| r.r_joint_clearance_m = -0.1), "r_joint_clearance_m");
    assert_eq!(
        bad(|r| r.platform_thickness_m = -1e-3),
        "platform_thickness_m"
    );
    assert_eq!(bad(|r| r.base_thickness_m = f64::NAN), "base_thickness_m");
    assert_eq!(bad(|r| r.min_gap_m = -1e-3), "min_gap_m");
    assert_eq!(bad(|r| r.max_condition = 1.0), "max_condition");
    assert_eq!(bad(|r| r.max_condition = f64::INFINITY), "max_condition");
    // The workspace-height rule's bottom disc must keep the S joints above the base: 775 -
    // 250 sin(40 deg) = 614.3 mm is the most the stroke may be.
    let tall = Workspace {
        stroke_m: 0.615,
        ..w
    };
    assert_eq!(name(d, tall), "stroke_m");
    let centred = ReachRules {
        stroke: StrokeRule::CentredAtHome,
        ..d
    };
    assert!(ReachChecker::new(&p, &tall, &centred).is_ok());
    let flat = Workspace {
        theta_max_rad: 0.0,
        ..w
    };
    assert_eq!(name(d, flat), "theta_max_rad");
    // A work plane so high that the disc's longest limb would exceed L.
    let high = Workspace { h_max_m: 1.0, ..w };
    assert!(matches!(
        ReachChecker::new(&p, &high, &d),
        Err(ModelError::Unreachable { .. })
    ));
}

/// An independent check of the shapes' placement (the truncated limb box, the platform
/// cylinder's axis along w, its radius and thickness): the distance from a grid of points
/// filling limb i's tested box to the platform disc, taken in the platform's frame. The
/// distance to a convex body is 1-Lipschitz and the box's closest point lies within half a
/// cell's diagonal of a grid point, so the grid's minimum exceeds the true distance by at most
/// that (2.7 mm here) and never falls below it by more than GJK's excess ([`GJK_ABS`]).
#[test]
fn limb_platform_distances_match_a_sampled_box() {
    let rules = ReachRules::prototype();
    let c = checker(rules.stroke);
    let (n_x, n_y, n_z) = (40, 40, 200);
    let (w1, h1, length) = (0.220, 0.120, 1.150);
    let part = length - rules.s_joint_clearance_m;
    let half_cell = (w1 / n_x as f64)
        .hypot(h1 / n_y as f64)
        .hypot(part / n_z as f64)
        / 2.0;
    // Near contacts found on the prototype's disc (3 to 15 mm) and the home pose (74 mm).
    for (psi, theta, limb) in [
        (-150.0, 32.0, 2),
        (30.0, 30.0, 2),
        (30.0, 30.0, 3),
        (0.0, 0.0, 1),
    ] {
        let g = at(psi, theta, 775.0);
        let l = &g.limbs[limb - 1];
        let y = l.frame.column(1).into_owned();
        let mut sampled = f64::INFINITY;
        for a in 0..=n_x {
            for b in 0..=n_y {
                for k in 0..=n_z {
                    let point = l.a
                        - (rules.s_joint_clearance_m + part * k as f64 / n_z as f64) * l.s()
                        + (w1 * a as f64 / n_x as f64 - w1 / 2.0) * l.x_axis()
                        + (h1 * b as f64 / n_y as f64 - h1 / 2.0) * y;
                    let q = g.rotation.transpose() * (point - g.p);
                    let radial = (q.x.hypot(q.y) - 0.250).max(0.0);
                    let axial = (q.z.abs() - rules.platform_thickness_m / 2.0).max(0.0);
                    sampled = sampled.min(radial.hypot(axial));
                }
            }
        }
        let parry = check(&c, &g).pairs[2 + limb].distance_m;
        assert!(
            sampled >= parry - GJK_ABS && sampled <= parry + half_cell,
            "psi {psi} theta {theta} limb {limb}: parry {parry}, sampled {sampled}"
        );
    }
}

/// A machine that gives its limbs their strokes: the 3-PRS's rails carry [-175, 175] mm
/// (docs/machines.md, z3-3prs), so the checker takes them as they are, whatever the stroke rule,
/// and checks each carriage's coordinate q_i (the rail's actuated coordinate, not d_i) against
/// its rail's stroke. q_i in closed form (`common::prs_carriage_height`, note §2.2): over the
/// work plane z = 775 mm, theta <= 40 deg, it spans -148.3 to +173.0 mm, inside the stroke; 25
/// mm higher at psi = 180 deg, theta = 40 deg limb 1's carriage needs 198 mm and leaves it.
/// The carriage coordinates agree with the closed form to 1e-12 m (the closure's error, see
/// tests/kinematics.rs) and the verdicts are the closed form's.
#[test]
fn rails_give_their_own_strokes() {
    let p = params_of(three_prs());
    for rule in [StrokeRule::WorkspaceHeight, StrokeRule::CentredAtHome] {
        let rules = ReachRules {
            stroke: rule,
            ..ReachRules::prototype()
        };
        let c = ReachChecker::new(&p, &Workspace::prototype(), &rules).unwrap();
        for r in c.stroke_ranges() {
            // The very numbers the machine gives (175 mm times 1e-3, as written).
            assert_eq!((r.min_m, r.max_m), (-175.0 * MM, 175.0 * MM), "{rule:?}");
        }
    }
    let c = ReachChecker::new(&p, &Workspace::prototype(), &ReachRules::prototype()).unwrap();
    let mut flagged = 0;
    for (psi, theta, z) in [
        (0.0, 0.0, 775.0),
        (180.0, 40.0, 775.0),
        (0.0, 40.0, 775.0),
        (180.0, 40.0, 800.0),
        (60.0, 40.0, 800.0),
        (300.0, 40.0, 800.0),
        (0.0, 0.0, 960.0),
        (0.0, 0.0, 590.0),
        (100.0, 30.0, 650.0),
    ] {
        let g = inverse_position(&p.machine, &pose_deg_mm(psi, theta, z)).unwrap();
        let r = c.check(&g, None);
        let mut expected = Vec::new();
        for (i, l) in r.limbs.iter().enumerate() {
            let q = crate::common::prs_carriage_height(&g.limbs[i].a, i);
            assert!(
                (l.d_m - q).abs() < 1e-12,
                "limb {}: q {} vs {q}",
                i + 1,
                l.d_m
            );
            if !(-175.0 * MM..=175.0 * MM).contains(&q) {
                expected.push(i + 1);
            }
        }
        let out: Vec<usize> = r.out_of_stroke().map(|l| l.limb).collect();
        assert_eq!(out, expected, "pose ({psi}, {theta}, {z})");
        flagged += out.len();
    }
    // The poses were built to leave the stroke: limb 1 at (180, 40, 800) (q = 198 mm), limb 3
    // at (60, 40, 800), limb 2 at (300, 40, 800), all three at z = 960 mm (185 mm) and at
    // z = 590 mm (-185 mm); and limb 2 at (100, 30, 650) (-238 mm).
    assert_eq!(flagged, 10);
    // The link reaches its S joint: |A_i - C_i| = l, C_i on the rail at radius r_b.
    let g = inverse_position(&p.machine, &pose_deg_mm(30.0, 25.0, 775.0)).unwrap();
    for l in &g.limbs {
        assert!(((l.a - l.b).norm() - PRS_LINK).abs() < 1e-12);
        assert!((l.b.xy().norm() - PRS_RB).abs() < 1e-12);
        assert!(((l.a - g.p).norm() - PRS_RP).abs() < 1e-12);
    }
}

/// The singularity mark: `check` flags a pose whose closure Jacobian's condition number
/// (`kinematics::mobility`) exceeds `ReachRules::max_condition`, and passes the number and
/// the joint through. The A3's condition number is 10.9 at home and at most 13.6 over the
/// work plane (measured on a 1080-pose grid, tests/kinematics.rs), far below the default
/// bound MAX_CONDITION; with a bound of 5 the same pose is marked singular and unreachable.
#[test]
fn a_pose_near_a_singularity_is_marked() {
    let p = Params::prototype();
    let pose = pose_deg_mm(30.0, 25.0, 775.0);
    let (g, m) = mobility(&p.machine, &pose).unwrap();
    assert!(m.condition.is_finite() && m.condition > 1.0 && m.condition < MAX_CONDITION);
    let c = checker(StrokeRule::WorkspaceHeight);
    let r = c.check(&g, Some((m.condition, m.undetermined_joint)));
    assert!(r.singular.is_none() && r.is_reachable(), "{r:?}");
    let strict = ReachRules {
        max_condition: 5.0,
        ..ReachRules::prototype()
    };
    let c = ReachChecker::new(&p, &Workspace::prototype(), &strict).unwrap();
    let r = c.check(&g, Some((m.condition, Some((2, JointRole::Slide)))));
    assert_eq!(r.singular, Some((m.condition, Some((2, JointRole::Slide)))));
    assert!(!r.is_reachable());
    // An infinite condition number (a freedom left) is always marked.
    let r = c.check(&g, Some((f64::INFINITY, None)));
    assert!(r.singular.is_some());
}

/// The joints' ranges (machine-spec §6): an S or U joint's turn is the body axis's angle to
/// its home direction seen from the joint's mounting side, an R joint's its turn about its
/// axis (for the A3's R joint, whose body stays across its axis, the same angle). With a
/// range of 10 deg on every joint of the A3, at poses of the work plane the checker flags
/// exactly the joints whose turn, from the spec's formulas in this file (s_i = (A_i - b_i) /
/// d_i; at home R = I), exceeds 10 deg, and reports their angles to 1e-12 rad (acos of a
/// cosine away from 0, where it is well conditioned, of unit vectors that agree to 1e-12).
#[test]
fn joints_turned_past_their_range_are_flagged() {
    let mut p = Params::prototype();
    let range = 10f64.to_radians();
    for limb in &mut p.machine.limbs {
        limb.platform_joint.range_rad = Some(range);
        crate::common::base_joint_mut(limb).range_rad = Some(range);
    }
    let c = ReachChecker::new(&p, &Workspace::prototype(), &ReachRules::prototype()).unwrap();
    let axis = |pose| -> Vec<Vector3<f64>> {
        crate::common::a3_joint_points(0.250, 0.314, &pose)
            .iter()
            .map(|(b, a)| (a - b).normalize())
            .collect()
    };
    let home = axis(pose_deg_mm(0.0, 0.0, 775.0));
    let mut seen = 0;
    for (psi, theta, z) in [(0.0, 0.0, 775.0), (0.0, 40.0, 775.0), (130.0, 30.0, 700.0)] {
        let pose = pose_deg_mm(psi, theta, z);
        let g = inverse_position(&p.machine, &pose).unwrap();
        let (rotation, _) = crate::common::a3_platform(0.250, &pose);
        let s = axis(pose);
        let mut expected = Vec::new();
        for i in 0..3 {
            let base = s[i].dot(&home[i]).clamp(-1.0, 1.0).acos();
            let platform = (rotation.transpose() * s[i])
                .dot(&home[i])
                .clamp(-1.0, 1.0)
                .acos();
            for (role, turn) in [(JointRole::Base, base), (JointRole::Platform, platform)] {
                if turn > range {
                    expected.push((i + 1, role, turn));
                }
            }
        }
        let turned = check(&c, &g).turned;
        assert_eq!(
            turned.len(),
            expected.len(),
            "({psi}, {theta}, {z}): {turned:?}"
        );
        for (t, (limb, role, angle)) in turned.iter().zip(&expected) {
            assert_eq!((t.limb, t.joint, t.range_rad), (*limb, *role, range));
            assert!((t.angle_rad - angle).abs() < 1e-12, "{t:?} vs {angle}");
        }
        seen += turned.len();
    }
    // The tilted poses turn the S joints by about theta and some R joints beyond 10 deg.
    assert!(seen >= 3, "{seen}");
}
