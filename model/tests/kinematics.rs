//! The generic inverse position (`kinematics::inverse_position`, `kinematics::mobility`:
//! product-of-exponentials chains closed by Gauss-Newton, docs/machine-spec.md §6) against
//! closed forms it does not use:
//!
//! - the A3 (3-RPS) against its spec's Eq. 3 (a3-model-spec.md §1): torsion sigma = 0 (the
//!   third Euler angle phi = -psi), p_x = r_p (1 - cos theta) sin(2 psi) / 2,
//!   p_y = r_p (1 - cos theta) cos(2 psi) / 2, the joint points, d_i and the limb frames;
//! - the 3-PRS of `common::three_prs` against the same closed form (docs/machines.md, "3-PRS kinematics": its
//!   constraint A_i . x_i = 0 is the A3's, so its parasitic motion depends on r_p alone) and
//!   its carriage heights q_i = A_iz - sqrt(l^2 - (r_b - rho_i)^2);
//! - the Exechon-like 2UPR-SPR of `common::exechon` against Zoppi, Zlatanov, Molfino (2010)
//!   §4, Eqs. 6 to 11 (docs/machines.md, "Exechon kinematics"): its orientation R = Ry(alpha - pi/2) Rx(beta), the
//!   reference point in the plane pi_alpha of legs A and C, its one parasitic offset l =
//!   -d_B sin(beta) cos(alpha) along the platform's j, and the three leg lengths q_A, q_B, q_C;
//!
//! and the solver's own report: the closure residual below `CLOSURE_TOLERANCE`, the Newton
//! iterations, and the mobility count (3 platform freedoms, none with the drives held, no idle
//! motion, nothing undetermined, a finite condition number).
//!
//! Tolerance 1e-12 (m for points and lengths, rad or dimensionless for angles and frame
//! entries) throughout: the solver stops once its largest closure error is at most 1e-14 m or
//! rad, and an error e in the closure moves the unknowns by at most the closure Jacobian's
//! condition number (below 14 over these work spaces, measured here) times e: ~2e-13.
//! Measured: 8e-17 m in p, 9e-16 in R, 5e-16 rad in sigma. The closed forms themselves are a
//! few products of cosines (rounding 1e-16). A wrong parasitic motion, a swapped sign or a
//! wrong branch shows at 1e-3 or more.

use crate::common::{
    MM, PRS_LINK, a3_platform, a3_revolute_axis, beta, exechon, prs_carriage_height, three_prs,
};
use covalid_model::{
    Params, Pose,
    kinematics::{CLOSURE_TOLERANCE, PoseGeometry, Station, inverse_position, mobility},
    machine::Machine,
    params::pose_deg_mm,
    reach::MAX_CONDITION,
};
use nalgebra::{Matrix3, Vector3};
use proptest::{prelude::*, test_runner::FileFailurePersistence};

const TOL: f64 = 1e-12;

/// Newton iterations allowed: from the level start the closure converges quadratically in 4
/// to 6 iterations over these work spaces (measured maximum 6, the Exechon at the edge of its
/// reach; 5 for the A3 and the 3-PRS); a Jacobian with a wrong column would converge linearly
/// at best and need dozens, or stop at the solver's limit of 40.
const MAX_ITERATIONS: usize = 8;

fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(
            "proptest-regressions/kinematics.txt",
        ))),
        ..ProptestConfig::default()
    }
}

/// Poses of the work-plane region: every psi, theta up to theta_max = 40 deg, heights from
/// 650 to 900 mm around the work plane's 775 mm.
fn pose_strategy() -> impl Strategy<Value = Pose> {
    (0.0..360.0f64, 0.0..=40.0f64, 650.0..=900.0f64)
        .prop_map(|(psi, theta, z)| pose_deg_mm(psi, theta, z))
}

/// The mobility a 1T2R machine must have at every pose of its work space (§6), and the
/// geometry of `mobility` the same as `inverse_position`'s.
fn assert_mobility(machine: &Machine, pose: &Pose, g: &PoseGeometry) -> f64 {
    let (g2, m) = mobility(machine, pose).unwrap();
    assert_eq!(&g2, g, "mobility solves the same closure");
    assert_eq!(m.platform_freedoms, 3, "{m:?}");
    assert_eq!(m.with_drives_held, 0, "{m:?}");
    assert!(m.idle.is_empty(), "{m:?}");
    assert_eq!((m.undetermined, m.undetermined_joint), (0, None), "{m:?}");
    assert!(
        m.condition.is_finite() && m.condition >= 1.0 && m.condition < MAX_CONDITION,
        "{m:?}"
    );
    m.condition
}

/// The solver's report at a solution: a residual within the tolerance, a quadratic
/// convergence's iteration count.
fn assert_closed(g: &PoseGeometry) {
    assert!(g.residual <= CLOSURE_TOLERANCE, "residual {:e}", g.residual);
    assert!(
        g.iterations <= MAX_ITERATIONS,
        "{} iterations",
        g.iterations
    );
}

/// The platform of `g` against the A3's closed form (Eq. 3, r_p = 250 mm).
fn assert_a3_platform(g: &PoseGeometry, pose: &Pose) {
    let (r, p) = a3_platform(0.250, pose);
    assert!(g.torsion_rad.abs() < TOL, "sigma {:e}", g.torsion_rad);
    assert!((g.phi_rad + pose.psi_rad).abs() < TOL, "phi {}", g.phi_rad);
    assert!((g.p - p).amax() < TOL, "p {:?} vs {:?}", g.p, p);
    assert!((g.rotation - r).amax() < TOL, "R {} vs {}", g.rotation, r);
}

proptest! {
    #![proptest_config(config(64))]

    /// The A3 against Eq. 3 and the spec's limb frames (§1: z_i = (A_i - b_i) / d_i, x_i the
    /// revolute axis, y_i = z_i x x_i; the R joint's rotation frame is the limb frame, and so
    /// is the S joint's, machine-spec §4), C_i = A_i - L z_i, r_i = A_i - p; the closure's
    /// residual and iterations; the mobility.
    #[test]
    fn a3_inverse_position_is_the_closed_form(pose in pose_strategy()) {
        let machine = Params::prototype().machine;
        let g = inverse_position(&machine, &pose).unwrap();
        assert_closed(&g);
        assert_a3_platform(&g, &pose);
        let (r, p) = a3_platform(0.250, &pose);
        for (i, l) in g.limbs.iter().enumerate() {
            let u = Vector3::new(beta(i).cos(), beta(i).sin(), 0.0);
            let (b, a) = (0.314 * u, p + r * (0.250 * u));
            let d = (a - b).norm();
            let z = (a - b) / d;
            let x = a3_revolute_axis(i);
            let frame = Matrix3::from_columns(&[x, z.cross(&x), z]);
            prop_assert!((l.b - b).amax() < TOL && (l.a - a).amax() < TOL, "limb {}", i + 1);
            prop_assert!((l.r - (a - p)).amax() < TOL);
            prop_assert!((l.d_m - d).abs() < TOL && (l.actuated_m() - d).abs() < TOL);
            prop_assert!((l.c - (a - 1.150 * z)).amax() < TOL);
            prop_assert!((l.frame - frame).amax() < TOL, "limb {}: {} vs {}", i + 1, l.frame, frame);
            prop_assert!((l.base_rotation - frame).amax() < TOL);
            prop_assert!((l.platform_rotation - frame).amax() < TOL);
            prop_assert_eq!(l.station, Station::Through);
            // Eq. 3 itself: the body in the plane of its R joint.
            prop_assert!((a - b).dot(&x).abs() < TOL);
        }
        assert_mobility(&machine, &pose, &g);
    }

    /// The 3-PRS's parasitic motion is the A3's (same r_p = 250 mm: its closure A_i . x_i = 0
    /// is the A3's, docs/machines.md, "3-PRS kinematics"), whatever its rail radius, link length or carriage;
    /// its carriages sit at the closed-form heights, the link of length l from the carriage's
    /// R joint (on the rail: at radius r_b) to the S joint; the rail frame (machine-spec §4):
    /// z up the rail, x the R axis (tangential), y = z x x; the limb frame's x the R axis.
    #[test]
    fn three_prs_inverse_position_is_the_a3_closed_form(pose in pose_strategy()) {
        let machine = three_prs();
        let g = inverse_position(&machine, &pose).unwrap();
        assert_closed(&g);
        assert_a3_platform(&g, &pose);
        for (i, l) in g.limbs.iter().enumerate() {
            let x = a3_revolute_axis(i);
            let q = prs_carriage_height(&l.a, i);
            let u = Vector3::new(beta(i).cos(), beta(i).sin(), 0.0);
            prop_assert!((l.b - (0.314 * u + q * Vector3::z())).amax() < TOL, "limb {}", i + 1);
            prop_assert!((l.actuated_m() - q).abs() < TOL);
            prop_assert!((l.d_m - PRS_LINK).abs() < TOL && (l.c - l.b).amax() < TOL);
            prop_assert!((l.x_axis() - x).amax() < TOL);
            prop_assert!((l.s() - (l.a - l.b) / PRS_LINK).amax() < TOL);
            let Station::Rail { q_m, frame } = l.station else {
                panic!("limb {} is a rail limb", i + 1);
            };
            prop_assert_eq!(q_m, l.actuated_m());
            let expected = Matrix3::from_columns(&[x, Vector3::z().cross(&x), Vector3::z()]);
            prop_assert!((frame - expected).amax() < TOL);
        }
        assert_mobility(&machine, &pose, &g);
    }
}

/// Zoppi's quantities of an Exechon pose (docs/machines.md, "Exechon kinematics"), read off the model's solution:
/// the unit vectors i = k_A4 = (s_a, 0, c_a), j = k_B5 = (-s_b c_a, c_b, s_b s_a) and k = e_h
/// are the platform's axes, h = p . e_h, l = p . j; then t1 = d_B s_a - p_B,
/// t2 = d_B c_a c_b + h, t3 = d_B c_a - t2 c_b and (with l12 = h_L = 0)
/// q_B = sqrt(t1^2 + t2^2), q_L = sqrt((t3 - p_L s_b)^2 + (t2 s_b - p_L c_b + d_L)^2).
struct Zoppi {
    /// The y component of i: 0 when R = Ry(alpha - pi/2) Rx(beta) (i is across the common U
    /// axis j_b).
    i_y: f64,
    /// p . i: 0 when the reference point lies in the plane pi_alpha.
    p_dot_i: f64,
    /// s_a^2 + c_a^2 - 1 and s_b^2 + c_b^2 - 1: i and j have the form of Eq. 6.
    unit: (f64, f64),
    /// l = p . j and its closed form -d_B s_b c_a.
    l: (f64, f64),
    /// q_A, q_B, q_C of Eqs. 10, 11.
    q: [f64; 3],
    /// The torsion in tilt-and-torsion angles, docs/machines.md, "Exechon kinematics":
    /// sigma = atan2(-s_g s_b, c_g + c_b), gamma = alpha - pi/2.
    sigma: f64,
}

fn zoppi(g: &PoseGeometry) -> Zoppi {
    let (d_a, d_b, d_c, p_a, p_b, p_c) = (-0.40, 0.225, 0.40, -0.13, 0.086, 0.13);
    let r = g.rotation;
    let (i, j, k) = (r * Vector3::x(), r * Vector3::y(), r * Vector3::z());
    let (sa, ca) = (i.x, i.z);
    let cb = j.y;
    // From j = (-s_b c_a, c_b, s_b s_a): s_b = j_z s_a - j_x c_a.
    let sb = j.z * sa - j.x * ca;
    let h = g.p.dot(&k);
    let t1 = d_b * sa - p_b;
    let t2 = d_b * ca * cb + h;
    let t3 = d_b * ca - t2 * cb;
    let q_l =
        |p_l: f64, d_l: f64| ((t3 - p_l * sb).powi(2) + (t2 * sb - p_l * cb + d_l).powi(2)).sqrt();
    // gamma = alpha - pi/2: s_g = -c_a, c_g = s_a.
    let (sg, cg) = (-ca, sa);
    Zoppi {
        i_y: i.y,
        p_dot_i: g.p.dot(&i),
        unit: (sa * sa + ca * ca - 1.0, sb * sb + cb * cb - 1.0),
        l: (g.p.dot(&j), -d_b * sb * ca),
        q: [q_l(p_a, d_a), t1.hypot(t2), q_l(p_c, d_c)],
        sigma: (-sg * sb).atan2(cg + cb),
    }
}

/// The Exechon-like 2UPR-SPR against Zoppi et al.'s inverse kinematics (docs/machines.md, "Exechon kinematics")
/// over its work space: psi every 15 deg, theta up to 30 deg (the legs of 1.25 m reach about
/// that far at z = 775 mm), heights 700 to 850 mm. The solution's orientation is of the
/// form Ry(alpha - pi/2) Rx(beta) (its i axis has no component along the common U axis j_b),
/// the reference point lies in the plane of legs A and C, its offset along the platform's j is
/// l = -d_B sin(beta) cos(alpha), its torsion is the tilt-and-torsion one of docs/machines.md, and the three leg lengths are
/// q_A, q_B, q_C of Eqs. 10 and 11; the redundant constraints close (residual below the
/// tolerance, mobility 3). Tolerance 1e-12 (header); measured: printed.
#[test]
fn exechon_inverse_position_is_zoppis() {
    let machine = exechon();
    let mut worst = 0.0f64;
    let mut condition = (f64::INFINITY, 0.0f64);
    let mut poses = 0;
    for z in [700.0, 775.0, 850.0] {
        for theta in [0.0, 10.0, 20.0, 30.0] {
            for k in 0..24 {
                let pose = pose_deg_mm(15.0 * k as f64, theta, z);
                let g = inverse_position(&machine, &pose)
                    .unwrap_or_else(|e| panic!("({}, {theta}, {z}): {e}", 15 * k));
                assert_closed(&g);
                let c = assert_mobility(&machine, &pose, &g);
                condition = (condition.0.min(c), condition.1.max(c));
                let zp = zoppi(&g);
                let errors = [
                    zp.i_y,
                    zp.p_dot_i,
                    zp.unit.0,
                    zp.unit.1,
                    zp.l.0 - zp.l.1,
                    zp.q[0] - g.limbs[0].d_m,
                    zp.q[1] - g.limbs[1].d_m,
                    zp.q[2] - g.limbs[2].d_m,
                    zp.sigma - g.torsion_rad,
                ];
                for (n, e) in errors.iter().enumerate() {
                    assert!(
                        e.abs() < TOL,
                        "({}, {theta}, {z}) quantity {n}: {e:e}",
                        15 * k
                    );
                    worst = worst.max(e.abs());
                }
                poses += 1;
            }
        }
    }
    println!(
        "Exechon: {poses} poses, largest difference from Zoppi's closed forms {worst:.1e}; \
         condition number {:.2} to {:.2}",
        condition.0, condition.1
    );
}

/// What the solver reports over a grid of the three machines' work spaces, printed for the
/// record and asserted: every pose closes below `CLOSURE_TOLERANCE` within `MAX_ITERATIONS`,
/// with mobility 3 and a finite condition number. The grid: psi every 10 deg; theta 0, 5, 10,
/// 20, 30, 40 deg; z = 575, 650, 700, 775, 900 mm; for the Exechon theta up to 30 deg and z up
/// to 775 mm (its 1.25 m legs: at z = 900 mm, theta = 30 deg a leg needs 1258 mm).
///
/// It is also the regression test of a fix in `kinematics`: the orientation error of the
/// closure was nalgebra's `Rotation3::scaled_axis`, whose angle is acos((tr R - 1) / 2); near
/// the solution rounding put the trace above 3 and the residual became NaN, or the angle was
/// resolved to sqrt(eps) only and Newton stalled near 2e-8 rad. Of this grid's poses 334 of
/// the A3's 1080 were refused that way (254 with a NaN residual; z = 775 mm, theta = 10 deg,
/// psi = 120 deg among them), 567 of the 3-PRS's 1080 and 534 of the Exechon's 720; now none
/// is.
#[test]
fn every_pose_of_the_work_spaces_closes() {
    for (name, machine, theta_max, z_max) in [
        ("A3", Params::prototype().machine, 40.0, 900.0),
        ("3-PRS", three_prs(), 40.0, 900.0),
        ("Exechon", exechon(), 30.0, 775.0),
    ] {
        let (mut residual, mut iterations, mut poses) = (0.0f64, 0usize, 0usize);
        let mut condition = (f64::INFINITY, 0.0f64);
        for z in [575.0, 650.0, 700.0, 775.0, 900.0] {
            for theta in [0.0, 5.0, 10.0, 20.0, 30.0, 40.0] {
                if theta > theta_max || z > z_max {
                    continue;
                }
                for k in 0..36 {
                    let pose = pose_deg_mm(10.0 * k as f64, theta, z);
                    let g = inverse_position(&machine, &pose)
                        .unwrap_or_else(|e| panic!("{name} ({}, {theta}, {z}): {e}", 10 * k));
                    assert_closed(&g);
                    let c = assert_mobility(&machine, &pose, &g);
                    residual = residual.max(g.residual);
                    iterations = iterations.max(g.iterations);
                    condition = (condition.0.min(c), condition.1.max(c));
                    poses += 1;
                }
            }
        }
        println!(
            "{name}: {poses} poses; largest closure residual {residual:.1e} m or rad, at most \
             {iterations} iterations, condition number {:.2} to {:.2}",
            condition.0, condition.1
        );
    }
}

/// At the home pose (level, untwisted: the reference configuration the chains are written
/// at) every machine closes without a Newton step, with a zero torsion and no offset; the
/// A3's and the 3-PRS's carriages and joint distances are the hand values (d_i =
/// sqrt(775^2 + 64^2) mm for the A3; q_i = 775 - sqrt(777.6^2 - 64^2) mm = 0.038 mm for the
/// 3-PRS).
#[test]
fn the_home_pose_is_the_reference_configuration() {
    let home = pose_deg_mm(0.0, 0.0, 775.0);
    for (name, machine) in [
        ("A3", Params::prototype().machine),
        ("3-PRS", three_prs()),
        ("Exechon", exechon()),
    ] {
        let g = inverse_position(&machine, &home).unwrap();
        assert_eq!(g.iterations, 0, "{name}");
        assert!(g.residual <= CLOSURE_TOLERANCE, "{name}");
        assert_eq!(g.torsion_rad, 0.0, "{name}");
        assert!(g.p.xy().norm() < TOL, "{name}: {:?}", g.p);
        assert!((g.rotation - Matrix3::identity()).amax() < TOL, "{name}");
    }
    let g = inverse_position(&Params::prototype().machine, &home).unwrap();
    for l in &g.limbs {
        assert!((l.d_m - (775.0f64).hypot(64.0) * MM).abs() < TOL);
    }
    let g = inverse_position(&three_prs(), &home).unwrap();
    for l in &g.limbs {
        let q = 775.0 * MM - (PRS_LINK * PRS_LINK - (64.0 * MM).powi(2)).sqrt();
        assert!(
            (l.actuated_m() - q).abs() < TOL,
            "{} vs {q}",
            l.actuated_m()
        );
    }
}
