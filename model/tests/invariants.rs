//! Physics every correct implementation of the A3 model satisfies (spec §9), checked on the
//! assembled model at many poses: kinematic closure (Eq. 3), symmetry and definiteness of
//! K and M, the quality of the eigenpairs, three-fold symmetry, the scaling laws, the refusal
//! of unreachable poses, and the energy bookkeeping. The three-fold symmetry and the scaling
//! laws are checked on the 3-PRS head of `common::three_prs` too (machine-spec §11: they hold
//! for any machine of identical limbs at 120 deg, and for any machine).
//!
//! Tolerances for eigenvalues. The standard reduction of K phi = lambda M phi (LAPACK sygv
//! style: M = L L^T, C = L^-1 K L^-T, symmetric eigensolver) returns eigenvalues with an
//! absolute error of about eps ||C|| (times a modest p(n)), so a rounding unit for eigenvalue
//! j that holds for any backward-stable implementation is U_j = eps ||C||_F / lambda_j,
//! relative. For the A3 model at n = 10, U_1 is 1e-8 to 2e-8 (||C|| is set by the rotational
//! DOFs of the short beam elements, ~1e12, against lambda_1 ~ 1.6e5). Measured: nalgebra's
//! and faer's QR on C agree to within 0.2 U_j for every mode and pose tried; the model's
//! current solver (it reduces through K instead, which makes the lowest modes accurate to
//! ~1e-13 relative) is within 1e-4 U_j of a refined reference. The frequency comparisons
//! below allow U_j in relative frequency (one unit of eigenvalue rounding for each of the two
//! solves compared, since f relative = lambda relative / 2): 10x the worst scatter of a
//! sygv-style solver. An eigensolver that is not backward stable fails them; faer 0.24's
//! divide-and-conquer path, which the model used until it forced QR, gave 7 to 26 U_j at
//! n = 10 and a negative eigenvalue at n = 20.

// Mode loops index several parallel per-mode arrays at once; an index reads clearer.
#![allow(clippy::needless_range_loop)]

use crate::common::{
    a3, a3_joint_points, a3_revolute_axis, params_of, rigid_motion, scale_mass, scale_stiffness,
    set_motor_mass, symmetric, three_prs,
};
use covalid_model::{
    Assembly, Component, ModalParams, ModelError, Params, Pose, analyze, assemble,
    assembly::{Contribution, MatrixKind},
    kinematics::inverse_position,
    modal::energy_shares,
    params::pose_deg_mm,
    section,
};
use nalgebra::{DMatrix, DVector, SymmetricEigen, Vector3};
use proptest::{prelude::*, test_runner::FileFailurePersistence};

const EPS: f64 = f64::EPSILON;

/// Proptest configuration: `cases` cases (modest, for the < 60 s budget: one case is one or
/// two assemblies and solves of 204 DOFs), failures persisted to
/// `model/proptest-regressions/invariants.txt` (cargo runs the tests in `model/`).
fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(
            "proptest-regressions/invariants.txt",
        ))),
        ..ProptestConfig::default()
    }
}

/// The prototype, with the free-axis option or not (`common::a3`).
fn prototype(free_about_revolute_axis: bool) -> Params {
    a3(free_about_revolute_axis)
}

/// The machines the symmetry and scaling laws are checked on: the A3 prototype with k_r2x as
/// listed (0), with the free-axis option (1), and the 3-PRS head of `common::three_prs` (2).
fn machine(which: usize) -> (&'static str, Params) {
    match which {
        0 => ("A3", prototype(false)),
        1 => ("A3 free R axis", prototype(true)),
        _ => ("3-PRS", params_of(three_prs())),
    }
}

/// C = L^-1 K L^-T by nalgebra (Cholesky and two triangular solves), symmetrised.
fn reduced(k: &DMatrix<f64>, m: &DMatrix<f64>) -> DMatrix<f64> {
    let l = m.clone().cholesky().expect("M is positive definite").l();
    let mut x = k.clone();
    l.solve_lower_triangular_mut(&mut x);
    let mut c = x.transpose();
    l.solve_lower_triangular_mut(&mut c);
    (&c + c.transpose()) * 0.5
}

/// eps ||C||_F: the absolute rounding unit of the eigenvalues of the pencil (K, M).
fn eigen_rounding_unit(k: &DMatrix<f64>, m: &DMatrix<f64>) -> f64 {
    EPS * reduced(k, m).norm()
}

/// Relative frequency tolerance per mode when two solves are compared: U_j (see the header).
fn frequency_tolerances(k: &DMatrix<f64>, m: &DMatrix<f64>, eigenvalues: &[f64]) -> Vec<f64> {
    let unit = eigen_rounding_unit(k, m);
    eigenvalues.iter().map(|l| unit / l).collect()
}

fn frequencies(params: &Params, pose: &Pose, modes: usize) -> (Vec<f64>, Vec<f64>) {
    let a = analyze(params, pose, &ModalParams { modes }).expect("reachable pose");
    let tol = frequency_tolerances(
        &a.assembly.stiffness,
        &a.assembly.mass,
        &a.modes.eigenvalues,
    );
    (a.modes.frequencies_hz, tol)
}

fn pose_strategy() -> impl Strategy<Value = Pose> {
    (0.0..360.0f64, 0.0..=40.0f64, 650.0..=900.0f64)
        .prop_map(|(psi, theta, z)| pose_deg_mm(psi, theta, z))
}

/// The prototype's radii r_p, r_b, m (spec §7), for the spec's formulas
/// (`common::a3_joint_points`, which writes §1 out again independently of the model's code).
const RP: f64 = 0.250;
const RB: f64 = 0.314;

// -------------------------------------------------------------------------------------------
// Eq. 3
// -------------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(config(64))]

    /// Eq. 3's residuals (A_i - b_i) . x_i vanish at every pose of the work space, and the
    /// model's joint points, joint distances and limb frames are those of the spec's
    /// formulas (re-derived in `common`) with x_i perpendicular to s_i. The model no longer
    /// has Eq. 3: its generic inverse position (product-of-exponentials chains closed by
    /// Gauss-Newton, `kinematics`) must find it. tests/kinematics.rs holds the solver to the
    /// closed form in more detail (torsion, parasitic offset, its residual and mobility).
    ///
    /// Tolerance 1e-12 m (it was 1e-14 m when the model computed Eq. 3 itself, in closed form,
    /// where only rounding of a few products of cosines entered). Now the solver stops once
    /// the largest closure error is at most 1e-14 m or rad (its `POLISHED`), and an error e in
    /// the closure moves the unknowns by up to the closure Jacobian's condition number (<= 14
    /// over the work space, `mobility`) times e, so up to ~2e-13 m; measured over a 1080-pose
    /// grid: positions within 8e-17 m, rotations within 9e-16, residual (A_i - b_i) . x_i
    /// below 1e-15 m, since Newton's last step lands at rounding. 1e-12 covers the bound; a
    /// wrong parasitic motion (e.g. sin and cos of 2 psi swapped) gives residuals of order
    /// rp (1 - cos theta) ~ 10 mm, ten orders above. The frames' orthonormality is rounding
    /// of a normalised cross product (1e-14, as before).
    #[test]
    fn eq3_constraint_residuals_vanish(pose in pose_strategy()) {
        let m = Params::prototype().machine;
        let pg = inverse_position(&m, &pose).unwrap();
        let spec = a3_joint_points(RP, RB, &pose);
        for (i, limb) in pg.limbs.iter().enumerate() {
            let x = a3_revolute_axis(i);
            let r = (limb.a - limb.b).dot(&x);
            prop_assert!(r.abs() < 1e-12, "limb {}: residual {:e} m", i + 1, r);
            let (b, a) = spec[i];
            prop_assert!((limb.b - b).norm() < 1e-12 && (limb.a - a).norm() < 1e-12);
            prop_assert!((limb.d_m - (a - b).norm()).abs() < 1e-12);
            prop_assert!((limb.x_axis() - x).norm() < 1e-12);
            prop_assert!(limb.x_axis().dot(&limb.s()).abs() < 1e-12);
            let f = limb.frame;
            prop_assert!((f.transpose() * f - nalgebra::Matrix3::identity()).norm() < 1e-14);
            prop_assert!((f.determinant() - 1.0).abs() < 1e-14);
        }
    }
}

// -------------------------------------------------------------------------------------------
// K and M
// -------------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(config(24))]

    /// K and M are symmetric and positive definite at every reachable pose, for both
    /// R-joint options (k_r2x as listed, and free about the revolute axis).
    ///
    /// Symmetry tolerance: max |A - A^T| <= 64 eps max |A|. Each entry is a sum of
    /// contributions T^T A_e T (12-term products) whose rounding is a few eps of the largest
    /// entry (measured 1.2e-16 max |K| before the assembly began to symmetrise each block;
    /// now exactly 0, which the bound does not require). Definiteness: nalgebra's Cholesky
    /// factorisation succeeds (it fails on the first non-positive pivot) -- for K this is the
    /// statement that every rigid-body motion of platform and limbs is restrained by the
    /// joint springs.
    #[test]
    fn mass_and_stiffness_are_symmetric_positive_definite(pose in pose_strategy()) {
        for free in [false, true] {
            let a = assemble(&prototype(free), &pose).unwrap();
            for (name, mat) in [("K", &a.stiffness), ("M", &a.mass)] {
                let asym = (mat - mat.transpose()).abs().max();
                prop_assert!(asym <= 64.0 * EPS * mat.abs().max(), "{} asymmetry {:e}", name, asym);
                prop_assert!(mat.clone().cholesky().is_some(), "{} is not positive definite", name);
            }
        }
    }
}

// -------------------------------------------------------------------------------------------
// Rigid motions and mass bookkeeping
// -------------------------------------------------------------------------------------------

// `common::rigid_motion`: the global DOF vector of a rigid motion of the whole machine.

/// (sum of x_c^T A_c x_c, sum of |x_c|^T |A_c| |x_c|) over contributions of one kind and
/// component class.
fn energy(a: &Assembly, x: &DVector<f64>, pick: impl Fn(&Contribution) -> bool) -> (f64, f64) {
    a.contributions
        .iter()
        .filter(|c| pick(c))
        .fold((0.0, 0.0), |(q, s), c| {
            let local = DVector::from_iterator(c.dofs.len(), c.dofs.iter().map(|&d| x[d]));
            (
                q + c.quadratic_form(x),
                s + local.abs().dot(&(c.matrix.abs() * local.abs())),
            )
        })
}

proptest! {
    #![proptest_config(config(24))]

    /// A rigid motion of the whole head (limbs and platform together; three translations and
    /// three rotations about the base origin) strains neither a limb body nor an S joint:
    /// only the R-joint springs to the ground see it. This checks the node positions of the
    /// limb meshes, the beam transform and, above all, the S joint's lever map
    /// eps_P + xi_P x r_i (Eq. 8): a rigid rotation moves platform point A_i and limb node
    /// A_i alike only if the lever is right. The R joints must carry a positive energy (the
    /// motion is not trivially zero).
    ///
    /// Tolerance: |x^T A_c x| <= 64 eps |x|^T |A_c| |x| per class, the rounding bound of a
    /// quadratic form that cancels exactly (measured <= 3e-17 of that scale); a lever with
    /// the wrong sign strains the S joints by O(1) of that scale.
    #[test]
    fn rigid_motions_strain_only_the_ground_springs(pose in pose_strategy(), free: bool) {
        let a = assemble(&prototype(free), &pose).unwrap();
        for dof in 0..6 {
            let mut axis = Vector3::zeros();
            axis[dof % 3] = 1.0;
            let (t, omega) = if dof < 3 { (axis, Vector3::zeros()) } else { (Vector3::zeros(), axis) };
            let x = rigid_motion(&a, &t, &omega);
            for (name, pick) in [
                ("limb bodies", (|c: &Contribution| matches!(c.component, Component::LimbBody(_))
                    && c.kind == MatrixKind::Stiffness) as fn(&Contribution) -> bool),
                ("S joints", |c: &Contribution| matches!(c.component, Component::PlatformJoint(_))),
            ] {
                let (q, scale) = energy(&a, &x, pick);
                prop_assert!(q.abs() <= 64.0 * EPS * scale,
                    "rigid motion {}: {} strained, {:e} (scale {:e})", dof, name, q, scale);
            }
            let (q, _) = energy(&a, &x, |c| matches!(c.component, Component::BaseJoint(_)));
            prop_assert!(q > 0.0);
        }
    }
}

/// Mass bookkeeping at three poses: a rigid translation of the whole head carries the total
/// mass 3 rho A L + 3 (m_s + m_r + m_c) + m_p (the consistent mass of the Euler-Bernoulli
/// element integrates rho A exactly); a rotation of the platform alone about its body axis
/// R e_k carries its principal inertia I_k0 (spec §5: I_P = R I_P0 R^T, not R^T I_P0 R, a
/// difference the symmetry tests cannot see). m_c = 20 kg so that it counts. Tolerance
/// 1e-12 relative: a sum of ~100 positive terms, rounding ~1e-15. The total is summed here
/// from the machine description limb by limb (section area by `section::properties`, checked
/// by hand in its own unit test).
#[test]
fn rigid_translation_carries_the_total_mass_and_platform_its_inertia() {
    let mut p = Params::prototype();
    set_motor_mass(&mut p, 20.0);
    let total = p.machine.platform.mass_kg
        + p.machine
            .limbs
            .iter()
            .map(|l| {
                let body = &l.body;
                let area = section::properties(&body.section).area_m2;
                let covalid_model::machine::BaseSide::Through { joint, .. } = &l.base else {
                    unreachable!("the A3's limbs slide through their R joints")
                };
                body.material.density_kg_per_m3 * area * body.length_m
                    + l.platform_joint.mass_kg
                    + joint.mass_kg
                    + l.masses.iter().map(|m| m.mass_kg).sum::<f64>()
            })
            .sum::<f64>();
    for (psi, theta, z) in [(0.0, 0.0, 775.0), (30.0, 25.0, 775.0), (250.0, 40.0, 700.0)] {
        let a = assemble(&p, &pose_deg_mm(psi, theta, z)).unwrap();
        for axis in [Vector3::x(), Vector3::y(), Vector3::z()] {
            let x = rigid_motion(&a, &axis, &Vector3::zeros());
            let kinetic = x.dot(&(&a.mass * &x));
            assert!(
                ((kinetic - total) / total).abs() < 1e-12,
                "{kinetic} vs {total} kg"
            );
        }
        let r = a.geometry.rotation;
        for k in 0..3 {
            let mut x = DVector::zeros(a.dofs.len());
            x.fixed_rows_mut::<3>(a.dofs.platform() + 3)
                .copy_from(&r.column(k));
            let inertia = x.dot(&(&a.mass * &x));
            let expected = p.machine.platform.inertia_kg_m2[k];
            assert!(
                ((inertia - expected) / expected).abs() < 1e-12,
                "pose ({psi}, {theta}, {z}): platform inertia about body axis {k}: {inertia} vs \
                 {expected} kg m^2"
            );
        }
    }
}

// -------------------------------------------------------------------------------------------
// Eigenpairs
// -------------------------------------------------------------------------------------------

/// Poses for the deterministic eigenpair checks: home, the edge of the work plane at three
/// precessions, and two other heights.
fn check_poses() -> Vec<Pose> {
    [
        (0.0, 0.0, 775.0),
        (0.0, 40.0, 775.0),
        (120.0, 40.0, 775.0),
        (30.0, 25.0, 775.0),
        (200.0, 15.0, 650.0),
        (300.0, 35.0, 900.0),
    ]
    .iter()
    .map(|&(psi, th, z)| pose_deg_mm(psi, th, z))
    .collect()
}

/// Every returned eigenpair solves K phi = lambda M phi: the residual
/// ||K phi - lambda M phi|| / (||K||_F ||phi||) is at most n eps (n = 204 DOFs), the
/// backward-error level of a stable dense solver (faer's own EVD tests use sqrt(8 n) eps on
/// the reconstruction; the model measures <= 1.5e-17, a sygv-style solve ~1e-15); the shapes
/// are M-orthonormal, max |Phi^T M Phi - I| <= n eps (measured <= 5.3e-15); the Rayleigh
/// quotient of each shape equals its eigenvalue to U_j; the frequencies are positive and
/// ascending.
/// Poses: see `check_poses`, both R-joint options, the lowest 12 modes.
#[test]
fn eigenpairs_solve_the_generalized_problem() {
    let mut failures = Vec::new();
    for free in [false, true] {
        for pose in check_poses() {
            let a = analyze(&prototype(free), &pose, &ModalParams { modes: 12 }).unwrap();
            let (k, m) = (&a.assembly.stiffness, &a.assembly.mass);
            let n = k.nrows() as f64;
            let phi = &a.modes.shapes;
            let tol = frequency_tolerances(k, m, &a.modes.eigenvalues);
            let knorm = k.norm();
            let mut worst_residual = 0.0f64;
            let mut worst_rayleigh = 0.0f64;
            for j in 0..a.modes.len() {
                let v = phi.column(j);
                let lambda = a.modes.eigenvalues[j];
                let r = (k * v - lambda * (m * v)).norm() / (knorm * v.norm());
                worst_residual = worst_residual.max(r);
                let rq = v.dot(&(k * v)) / v.dot(&(m * v));
                worst_rayleigh = worst_rayleigh.max(((rq - lambda) / lambda).abs() / tol[j]);
            }
            let orth = (phi.transpose() * m * phi - DMatrix::identity(phi.ncols(), phi.ncols()))
                .abs()
                .max();
            let f = &a.modes.frequencies_hz;
            let ascending = f[0] > 0.0 && f.windows(2).all(|w| w[0] <= w[1]);
            let line = format!(
                "free={free} pose=({:.0} deg, {:.0} deg, {:.0} mm): residual {worst_residual:.1e} \
                 (allowed {:.1e}), Rayleigh quotient error {worst_rayleigh:.2} U, \
                 M-orthonormality {orth:.1e}, ascending {ascending}",
                pose.psi_rad.to_degrees(),
                pose.theta_rad.to_degrees(),
                pose.z_m * 1e3,
                n * EPS
            );
            println!("{line}");
            if worst_residual > n * EPS || worst_rayleigh > 1.0 || orth > n * EPS || !ascending {
                failures.push(line);
            }
        }
    }
    assert!(
        failures.is_empty(),
        "eigenpairs fail at:\n{}",
        failures.join("\n")
    );
}

proptest! {
    #![proptest_config(config(12))]

    /// The model's eigenvalues agree with an independent dense solver (nalgebra's
    /// SymmetricEigen, implicit QR, on C = L^-1 K L^-T formed here) for the lowest 12 modes:
    /// |lambda_model - lambda_ref| <= 2 eps ||C||_F, i.e. one rounding unit for each solver
    /// (measured agreement of two correct solvers: <= 0.2 of one unit).
    #[test]
    fn eigenvalues_agree_with_an_independent_solver(pose in pose_strategy(), free: bool) {
        let a = analyze(&prototype(free), &pose, &ModalParams { modes: 12 }).unwrap();
        let c = reduced(&a.assembly.stiffness, &a.assembly.mass);
        let unit = EPS * c.norm();
        let mut reference: Vec<f64> = SymmetricEigen::new(c).eigenvalues.iter().copied().collect();
        reference.sort_by(|x, y| x.total_cmp(y));
        for (j, l) in a.modes.eigenvalues.iter().enumerate() {
            let units = (l - reference[j]).abs() / unit;
            prop_assert!(units <= 2.0, "mode {}: {:.3e} vs {:.3e}, {:.1} rounding units",
                j + 1, l, reference[j], units);
        }
    }
}

// -------------------------------------------------------------------------------------------
// Three-fold symmetry
// -------------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(config(16))]

    /// With Ipu0 = Ipv0, the pose (psi + 120 deg, theta, z) is the pose (psi, theta, z)
    /// rotated by 120 deg about the base z axis with the limbs relabelled (1 -> 2 -> 3), so
    /// the lowest 8 frequencies are equal. Tolerance: U_j relative per mode (header), the
    /// limbs' matrices being the same up to rounding but assembled in a different order.
    /// For the A3 (both R-joint options) and the 3-PRS: three identical limbs at 120 deg, so
    /// the argument is the same (machine-spec §11); the 3-PRS adds the carriages and rails.
    #[test]
    fn frequencies_are_three_fold_symmetric(pose in pose_strategy(), which in 0..3usize) {
        let (name, p) = machine(which);
        let p = symmetric(p);
        let (f0, tol0) = frequencies(&p, &pose, 8);
        let turned = Pose { psi_rad: pose.psi_rad + 120f64.to_radians(), ..pose };
        let (f1, tol1) = frequencies(&p, &turned, 8);
        for j in 0..8 {
            let d = ((f1[j] - f0[j]) / f0[j]).abs();
            prop_assert!(d <= tol0[j].max(tol1[j]),
                "{}: mode {}: {} Hz vs {} Hz (relative {:.1e}, allowed {:.1e})",
                name, j + 1, f0[j], f1[j], d, tol0[j].max(tol1[j]));
        }
    }

    /// At theta = 0 (with Ipu0 = Ipv0) the mechanism is three-fold symmetric about the
    /// vertical, so its modes are either symmetric singlets or degenerate pairs. Of the
    /// lowest 12, modes (1, 2), (5, 6), (7, 8), (11, 12) are pairs (the lateral modes: platform
    /// sway and tilt, limb lateral bending), 3, 4, 9, 10 are singlets (heave, twist about z,
    /// ...). Asserted: each pair equal to U_j (the rounding of one solve, both members come
    /// from the same one), each singlet at least 1e-4 relative from its neighbours (the
    /// closest, 9 and 10, is 1.6e-3 apart), and the pattern holds at every height and for
    /// both R-joint options. The 3-PRS has the same pattern (measured: pairs split by 1e-12
    /// at most, singlets 4e-2 or more from their neighbours).
    #[test]
    fn lateral_modes_are_degenerate_pairs_at_zero_tilt(z in 650.0..=900.0f64, which in 0..3usize) {
        let (name, p) = machine(which);
        let p = symmetric(p);
        let (f, tol) = frequencies(&p, &pose_deg_mm(0.0, 0.0, z), 13);
        for (a, b) in [(0, 1), (4, 5), (6, 7), (10, 11)] {
            let d = (f[b] - f[a]) / f[a];
            prop_assert!(d <= tol[a], "{}: modes {} and {} split by {:.1e} (allowed {:.1e})",
                name, a + 1, b + 1, d, tol[a]);
        }
        for s in [2, 3, 8, 9] {
            for nb in [s - 1, s + 1] {
                let d = ((f[nb] - f[s]) / f[s]).abs();
                prop_assert!(d > 1e-4, "{}: mode {} is not a singlet: {:.1e} from mode {}",
                    name, s + 1, d, nb + 1);
            }
        }
    }

    /// The 3-PRS at theta = 0 for any height: its rails are vertical, so raising the platform
    /// by dz moves the carriages up by dz and translates the whole machine without changing
    /// any length or direction; the lowest 8 frequencies (any platform inertia) are those at
    /// z = 775 mm to U_j, the rounding of two solves (header). (The A3 has no such law: its R
    /// joints stay on the base, so its limbs change length and lean.)
    #[test]
    fn three_prs_frequencies_at_zero_tilt_do_not_depend_on_height(z in 600.0..=950.0f64) {
        let p = params_of(three_prs());
        let (f0, tol0) = frequencies(&p, &pose_deg_mm(0.0, 0.0, 775.0), 8);
        let (f1, tol1) = frequencies(&p, &pose_deg_mm(0.0, 0.0, z), 8);
        for j in 0..8 {
            let d = ((f1[j] - f0[j]) / f0[j]).abs();
            prop_assert!(d <= tol0[j].max(tol1[j]), "mode {}: {} Hz at z = {} mm vs {} Hz",
                j + 1, f1[j], z, f0[j]);
        }
    }
}

// -------------------------------------------------------------------------------------------
// Scaling
// -------------------------------------------------------------------------------------------

// `common::scale_stiffness`: every stiffness scaled by `a`: E (G follows, G = E / (2 (1 +
// nu))) and every component of every spring set, joints and rails (the series combination
// is homogeneous of degree 1, so scaling each component scales it). `common::scale_mass`:
// every mass: density, joint, station and carriage masses, carriage inertia, platform mass and
// inertia.

/// Scaling laws: K -> a K gives f -> sqrt(a) f, M -> a M gives f -> f / sqrt(a), for the
/// lowest 8 modes at three poses, both options, a = 3 and 0.37 (not powers of two, so the
/// scaled problems round differently from the original). m_c is set to 20 kg so that it is
/// part of the mass being scaled. Tolerance: U_j relative, as for any two solves. The 3-PRS
/// too (with its motor at 20 kg as well): its rails' springs, carriages' masses and inertias
/// are scaled with the rest.
#[test]
fn frequencies_scale_with_sqrt_of_stiffness_over_mass() {
    let poses = [(0.0, 0.0, 775.0), (30.0, 25.0, 775.0), (250.0, 40.0, 700.0)];
    for which in 0..3 {
        let (name, mut base) = machine(which);
        set_motor_mass(&mut base, 20.0);
        for &(psi, th, z) in &poses {
            let pose = pose_deg_mm(psi, th, z);
            let (f, tol) = frequencies(&base, &pose, 8);
            for a in [3.0, 0.37] {
                for (label, params, factor) in [
                    ("stiffness", scale_stiffness(&base, a), a.sqrt()),
                    ("mass", scale_mass(&base, a), 1.0 / a.sqrt()),
                ] {
                    let (g, _) = frequencies(&params, &pose, 8);
                    for j in 0..8 {
                        let d = (g[j] / (f[j] * factor) - 1.0).abs();
                        assert!(
                            d <= tol[j],
                            "{name} pose ({psi}, {th}, {z}) {label} x {a}: mode {} \
                             off by {d:.1e} (allowed {:.1e})",
                            j + 1,
                            tol[j]
                        );
                    }
                }
            }
        }
    }
}

// -------------------------------------------------------------------------------------------
// Unreachable poses
// -------------------------------------------------------------------------------------------

/// A pose whose d_i leaves (0, L) is refused with `ModelError::Unreachable` naming the limb
/// (1-based), its d and L, by `inverse_position`, `assemble` and `analyze` alike. At
/// z = 1200 mm every limb needs d = 1201.7 mm > L = 1150 mm, and limb 1 is named (the first
/// checked). At a tilted pose where only one limb is too long (found with the spec's formulas
/// in `common`), that limb is named. d and L are reported in mm to 1e-9 mm (rounding of the
/// conversion; the generic inverse position closes to 1e-14 m first, far inside that, and
/// the refusal comes after the closure, from the solved d_i).
#[test]
fn unreachable_poses_name_the_limb() {
    let p = Params::prototype();
    let g = &p.machine;
    let length = g.limbs[0].body.length_m;
    let home_high = pose_deg_mm(0.0, 0.0, 1200.0);
    let d_home = (0.064f64.powi(2) + 1.2f64.powi(2)).sqrt() * 1e3;
    for err in [
        inverse_position(g, &home_high).unwrap_err(),
        assemble(&p, &home_high).unwrap_err(),
        analyze(&p, &home_high, &ModalParams::default()).unwrap_err(),
    ] {
        match err {
            ModelError::Unreachable {
                limb,
                d_mm,
                length_mm,
            } => {
                assert_eq!(limb, 1);
                assert!((d_mm - d_home).abs() < 1e-9, "d = {d_mm} mm");
                assert!((length_mm - 1150.0).abs() < 1e-9);
            }
            other => panic!("expected Unreachable, got {other:?}"),
        }
    }
    // Tilted poses near the top of the range: exactly one limb too long in each.
    let mut seen = [false; 3];
    for psi in (0..360).step_by(10) {
        let pose = pose_deg_mm(psi as f64, 40.0, 1000.0);
        let d: Vec<f64> = a3_joint_points(RP, RB, &pose)
            .iter()
            .map(|(b, a)| (a - b).norm())
            .collect();
        let long: Vec<usize> = (0..3).filter(|&i| d[i] >= length).collect();
        match (long.as_slice(), inverse_position(g, &pose)) {
            ([], Ok(_)) => {}
            (&[i], Err(ModelError::Unreachable { limb, d_mm, .. })) => {
                assert_eq!(limb, i + 1, "psi = {psi}");
                assert!((d_mm - d[i] * 1e3).abs() < 1e-9);
                seen[i] = true;
            }
            (&[i, ..], Err(ModelError::Unreachable { limb, .. })) => assert_eq!(limb, i + 1),
            (l, r) => panic!("psi = {psi}: too-long limbs {l:?} but the model says {r:?}"),
        }
    }
    assert_eq!(
        seen, [true; 3],
        "every limb should be the only unreachable one at some psi"
    );
}

// -------------------------------------------------------------------------------------------
// Energy shares
// -------------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(config(16))]

    /// For every mode (lowest 8), the kinetic shares (platform + 3 limbs) sum to 1 and the
    /// strain shares (3 limb bodies + 3 platform joints + 3 base joints + 3 rails) sum to 1,
    /// each share in [0, 1]; and the bookkeeping is complete: the quadratic forms of the
    /// contributions sum to phi^T K phi and phi^T M phi of the global matrices (so the shares
    /// describe the whole energy, none of K or M is missing from `contributions`). For both
    /// A3 options (whose rail shares are zero: they have no rails) and the 3-PRS (whose
    /// carriages count in their limbs' kinetic shares, its rails in the rail shares).
    ///
    /// Tolerances: sums to 1 within 1e-12 (ratios of sums of the same ~100 quadratic forms,
    /// rounding ~1e-15, measured <= 6.7e-16); shares >= -1e-12 (each contribution is positive
    /// semi-definite, so its quadratic form is >= 0 up to a few eps of its absolute size).
    /// Completeness: |sum_c phi_c^T A_c phi_c - phi^T A phi| <= 64 eps sum_c |phi_c|^T |A_c|
    /// |phi_c|, the rounding bound of the two summation orders (the low modes are nearly
    /// rigid motions of stiff elements, so the absolute-value scale exceeds the energy by
    /// ~1e4 and a fixed relative tolerance would not be a rounding bound).
    #[test]
    fn energy_shares_sum_to_one(pose in pose_strategy(), which in 0..3usize) {
        let (_, p) = machine(which);
        let a = analyze(&p, &pose, &ModalParams { modes: 8 }).unwrap();
        for j in 0..a.modes.len() {
            let phi = a.modes.shape(j);
            let e = energy_shares(&a.assembly, &phi);
            if which < 2 {
                prop_assert_eq!(&e.strain_rail, &vec![0.0; 3]);
            }
            let kinetic = [e.kinetic_platform, e.kinetic_limb[0], e.kinetic_limb[1],
                e.kinetic_limb[2]];
            let strain: Vec<f64> = e.strain_limb_body.iter().chain(&e.strain_platform_joint)
                .chain(&e.strain_base_joint).chain(&e.strain_rail).copied().collect();
            for (name, parts) in [("kinetic", kinetic.to_vec()), ("strain", strain)] {
                let sum: f64 = parts.iter().sum();
                prop_assert!((sum - 1.0).abs() < 1e-12, "mode {} {} sum {}", j + 1, name, sum);
                prop_assert!(parts.iter().all(|&x| (-1e-12..=1.0 + 1e-12).contains(&x)),
                    "mode {} {} shares {:?}", j + 1, name, parts);
            }
            for (kind, global) in [(MatrixKind::Stiffness, &a.assembly.stiffness),
                                   (MatrixKind::Mass, &a.assembly.mass)] {
                let (mut sum, mut scale) = (0.0, 0.0);
                for c in a.assembly.contributions.iter().filter(|c| c.kind == kind) {
                    let local = DVector::from_iterator(c.dofs.len(), c.dofs.iter().map(|&d| phi[d]));
                    sum += c.quadratic_form(&phi);
                    scale += local.abs().dot(&(c.matrix.abs() * local.abs()));
                }
                let total = phi.dot(&(global * &phi));
                prop_assert!((sum - total).abs() <= 64.0 * EPS * scale,
                    "mode {} {:?}: contributions {} vs global {}", j + 1, kind, sum, total);
            }
            // The summaries carry the same shares.
            prop_assert_eq!(&a.summaries[j].energy, &e);
        }
    }
}
