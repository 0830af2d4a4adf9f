//! Machines beyond the A3, built in `common` from `covalid-machine` types, through the FE
//! model: the 3-PRS head (three rail limbs with carriages, `common::three_prs`) and the
//! Exechon-like 2UPR-SPR (U and S joints at the base, R joints at the platform, two redundant
//! constraints, `common::exechon`); and descriptions that are not 1T2R mechanisms, which the
//! model must refuse or report (docs/machine-spec.md §6, §9).
//!
//! What is checked here: K and M symmetric positive definite at every pose of the work spaces
//! (with the Exechon's redundant constraints); rigid motions of the whole machine strain only
//! the springs to the ground (the 3-PRS's rails, the Exechon's base joints), which checks the
//! carriage nodes' place and the platform joints' levers on these new joint kinds; the mass
//! bookkeeping with carriages; the frequencies at home (printed) and the structured path's
//! agreement with the dense one there; the refusals. Elsewhere: the closed forms of their
//! inverse positions and their mobility (tests/kinematics.rs), the structured path over
//! several poses and variants (tests/structured.rs), exact against differenced matrix
//! derivatives (tests/matrix_derivatives.rs), the 3-PRS's three-fold symmetry and scaling
//! laws (tests/invariants.rs).

use crate::common::{exechon, params_of, rigid_motion, three_prs};
use covalid_model::{
    Assembly, Component, DofMap, ModalParams, ModelError, Params, Pose, analyze, assemble,
    assembly::{Contribution, MatrixKind},
    kinematics::{JointRole, Station, inverse_position, mobility},
    machine::{BaseSide, JointKind, Machine},
    params::pose_deg_mm,
    section,
    structured::{KrylovParams, Workspace, lowest_modes},
};
use nalgebra::{DVector, Vector3};
use proptest::{prelude::*, test_runner::FileFailurePersistence};

const EPS: f64 = f64::EPSILON;

fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(
            "proptest-regressions/machines.txt",
        ))),
        ..ProptestConfig::default()
    }
}

/// The 3-PRS's poses: the A3's work space (every psi, theta <= 40 deg, z 650 to 900 mm).
fn prs_pose() -> impl Strategy<Value = Pose> {
    (0.0..360.0f64, 0.0..=40.0f64, 650.0..=900.0f64)
        .prop_map(|(psi, theta, z)| pose_deg_mm(psi, theta, z))
}

/// The Exechon's poses: theta <= 30 deg and z 650 to 775 mm (its 1.25 m legs reach that far
/// at every psi; tests/kinematics.rs).
fn exechon_pose() -> impl Strategy<Value = Pose> {
    (0.0..360.0f64, 0.0..=30.0f64, 650.0..=775.0f64)
        .prop_map(|(psi, theta, z)| pose_deg_mm(psi, theta, z))
}

/// K and M symmetric to rounding and positive definite (nalgebra's Cholesky factorisation
/// succeeds: it fails on the first non-positive pivot). Symmetry tolerance 64 eps max |A|, as
/// in tests/invariants.rs (the assembly symmetrises every block, so it is exactly 0 here).
fn assert_spd(a: &Assembly) -> Result<(), TestCaseError> {
    for (name, mat) in [("K", &a.stiffness), ("M", &a.mass)] {
        let asym = (mat - mat.transpose()).abs().max();
        prop_assert!(
            asym <= 64.0 * EPS * mat.abs().max(),
            "{} asymmetry {:e}",
            name,
            asym
        );
        prop_assert!(
            mat.clone().cholesky().is_some(),
            "{} is not positive definite",
            name
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(config(24))]

    /// The 3-PRS: K and M symmetric positive definite at every pose of its work space: every
    /// motion of the platform, the links and the carriages is held by a spring (the rails
    /// hold the carriages, the carriage R joints free about their axes, the S joints free in
    /// rotation, and the links' spin about their own axes held by the R joints' rotational z
    /// springs).
    #[test]
    fn three_prs_matrices_are_symmetric_positive_definite(pose in prs_pose()) {
        assert_spd(&assemble(&params_of(three_prs()), &pose).unwrap())?;
    }

    /// The Exechon-like 2UPR-SPR: K and M symmetric positive definite at every pose of its
    /// work space, although its limbs impose two constraints twice (the closure's redundancy
    /// is kinematic; as springs, every joint adds stiffness and none is singular).
    #[test]
    fn exechon_matrices_are_symmetric_positive_definite(pose in exechon_pose()) {
        assert_spd(&assemble(&params_of(exechon()), &pose).unwrap())?;
    }
}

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

/// A rigid motion of the whole machine (three translations and three rotations about the base
/// origin; limbs, carriages and platform together) strains neither a limb body, nor a
/// platform joint, nor a joint between two moving parts (the 3-PRS's carriage joints): only
/// the springs to the ground see it, the 3-PRS's rails and the Exechon's base joints, and
/// they carry a positive energy. This checks the carriage nodes' place (at the rail point,
/// with the link's rear node), the node-to-node block of the carriage joint, and the platform
/// joints' lever map eps + xi x r_i for the R joints' rotational springs too. Tolerance
/// |x^T A_c x| <= 64 eps |x|^T |A_c| |x| per class, the rounding bound of a quadratic form
/// that cancels exactly (tests/invariants.rs).
#[test]
fn rigid_motions_strain_only_the_ground_springs() {
    let prs_poses = [(0.0, 0.0, 775.0), (30.0, 25.0, 775.0), (250.0, 40.0, 700.0)];
    let exechon_poses = [(0.0, 0.0, 775.0), (30.0, 25.0, 775.0), (250.0, 20.0, 700.0)];
    for (name, machine, poses) in [
        ("3-PRS", three_prs(), prs_poses),
        ("Exechon", exechon(), exechon_poses),
    ] {
        let rail = name == "3-PRS";
        for (psi, theta, z) in poses {
            let a = assemble(&params_of(machine.clone()), &pose_deg_mm(psi, theta, z)).unwrap();
            for dof in 0..6 {
                let mut axis = Vector3::zeros();
                axis[dof % 3] = 1.0;
                let (t, omega) = if dof < 3 {
                    (axis, Vector3::zeros())
                } else {
                    (Vector3::zeros(), axis)
                };
                let x = rigid_motion(&a, &t, &omega);
                let ground = |c: &Contribution| match c.component {
                    Component::Rail(_) => true,
                    Component::BaseJoint(_) => !rail,
                    _ => false,
                };
                let (q, scale) = energy(&a, &x, |c| c.kind == MatrixKind::Stiffness && !ground(c));
                assert!(
                    q.abs() <= 64.0 * EPS * scale,
                    "{name} ({psi}, {theta}, {z}) rigid motion {dof}: {q:e} (scale {scale:e})"
                );
                let (q, _) = energy(&a, &x, ground);
                assert!(
                    q > 0.0,
                    "{name} rigid motion {dof}: the ground springs see nothing"
                );
            }
        }
    }
}

/// The 3-PRS's mass bookkeeping: a rigid translation of the whole machine carries its total
/// mass, limbs (rho A l, the S joint's 14.61 kg, the R joint's 52.91 kg) and carriages
/// (40 kg each) and platform (157.4 kg), 597.2 kg with the motors at 0 (the links of 777.6 mm
/// weigh 39.1 kg each); a rotation of one
/// carriage node alone about its rail frame's axis k carries the carriage's inertia about
/// that axis. Tolerance 1e-12 relative: sums of ~100 positive terms (tests/invariants.rs).
#[test]
fn three_prs_carries_its_carriages_masses_and_inertias() {
    let p = params_of(three_prs());
    let mut total = p.machine.platform.mass_kg;
    for l in &p.machine.limbs {
        let BaseSide::Rail {
            carriage, joint, ..
        } = &l.base
        else {
            unreachable!("the 3-PRS's limbs run on rails")
        };
        let area = section::properties(&l.body.section).area_m2;
        total += l.body.material.density_kg_per_m3 * area * l.body.length_m
            + l.platform_joint.mass_kg
            + joint.mass_kg
            + carriage.mass_kg
            + l.masses.iter().map(|m| m.mass_kg).sum::<f64>();
    }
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
        for (i, l) in p.machine.limbs.iter().enumerate() {
            let BaseSide::Rail { carriage, .. } = &l.base else {
                unreachable!()
            };
            let Station::Rail { frame, .. } = a.geometry.limbs[i].station else {
                panic!("limb {} is a rail limb", i + 1)
            };
            let node = a.meshes[i].carriage_node().expect("a carriage node");
            for k in 0..3 {
                let mut x = DVector::zeros(a.dofs.len());
                x.fixed_rows_mut::<3>(a.dofs.node(i, node) + 3)
                    .copy_from(&frame.column(k));
                let inertia = x.dot(&(&a.mass * &x));
                let expected = carriage.inertia_kg_m2[k];
                assert!(
                    ((inertia - expected) / expected).abs() < 1e-12,
                    "limb {} axis {k}: {inertia} vs {expected} kg m^2",
                    i + 1
                );
            }
        }
    }
    assert!((total - 597.16).abs() < 0.01, "{total} kg");
}

/// The lowest modes at home and at a tilted pose of both machines: the dense solution
/// (`analyze`) and the structured fast path (`structured::lowest_modes`, default settings)
/// give the same frequencies to 1e-10 relative (tests/structured.rs: both are accurate to
/// about 1e-13 here, and a missed or spurious mode shows at 1e-2 or more), every frequency is
/// positive, and the energy shares of each mode sum to 1 (1e-12, tests/invariants.rs).
/// Printed: the six lowest frequencies and where mode 1's energy is.
#[test]
fn frequencies_at_home_dense_and_structured() {
    for (name, machine, tilted) in [
        ("3-PRS", three_prs(), pose_deg_mm(30.0, 25.0, 775.0)),
        ("Exechon", exechon(), pose_deg_mm(30.0, 25.0, 775.0)),
    ] {
        let p = params_of(machine);
        for (label, pose) in [("home", pose_deg_mm(0.0, 0.0, 775.0)), ("tilted", tilted)] {
            let a = analyze(&p, &pose, &ModalParams { modes: 6 }).unwrap();
            let mut ws = Workspace::new(DofMap::new(&p.machine, p.mesh.elements_per_limb));
            let fast = lowest_modes(&p, &pose, 6, &KrylovParams::default(), &mut ws).unwrap();
            let f = &a.modes.frequencies_hz;
            for (j, (x, y)) in fast.frequencies_hz.iter().zip(f).enumerate() {
                assert!(*y > 0.0);
                assert!(
                    ((x - y) / y).abs() <= 1e-10,
                    "{name} {label} mode {}: {x} vs {y}",
                    j + 1
                );
            }
            let e = &a.summaries[0].energy;
            for s in &a.summaries {
                let e = &s.energy;
                let kinetic = e.kinetic_platform + e.kinetic_limb.iter().sum::<f64>();
                let strain: f64 = [
                    &e.strain_limb_body,
                    &e.strain_platform_joint,
                    &e.strain_base_joint,
                    &e.strain_rail,
                ]
                .iter()
                .map(|v| v.iter().sum::<f64>())
                .sum();
                assert!((kinetic - 1.0).abs() < 1e-12 && (strain - 1.0).abs() < 1e-12);
            }
            let sum = |v: &Vec<f64>| v.iter().sum::<f64>();
            println!(
                "{name} {label}: f = {:.3?} Hz; mode 1: kinetic {:.0} % platform; strain {:.0} % \
                 platform joints, {:.0} % base joints, {:.0} % rails, {:.0} % bodies",
                f,
                100.0 * e.kinetic_platform,
                100.0 * sum(&e.strain_platform_joint),
                100.0 * sum(&e.strain_base_joint),
                100.0 * sum(&e.strain_rail),
                100.0 * sum(&e.strain_limb_body),
            );
        }
    }
}

// -------------------------------------------------------------------------------------------
// Descriptions that are not 1T2R mechanisms
// -------------------------------------------------------------------------------------------

/// The A3 with limb `limb`'s base joint made `kind` (no axis).
fn a3_with_base_joint(limb: usize, kind: JointKind) -> Machine {
    let mut m = Params::prototype().machine;
    let BaseSide::Through { joint, .. } = &mut m.limbs[limb].base else {
        unreachable!()
    };
    joint.kind = kind;
    joint.axis = None;
    m
}

/// An idle spin: an S-P-S limb (the A3's limb 2 with an S joint at the base) spins freely
/// about its own axis, which leaves K singular; the model refuses the machine at any pose,
/// by `inverse_position`, `mobility` and `assemble` alike, with `ModelError::IdleMotion` naming
/// the limb (2) and its base joint. So does a rail limb whose carriage joint and platform
/// joint are both S (the 3-PRS's limb 3).
#[test]
fn an_idle_spin_is_refused_naming_the_limb() {
    let m = a3_with_base_joint(1, JointKind::S);
    let home = pose_deg_mm(0.0, 0.0, 775.0);
    let named = |e: ModelError| match e {
        ModelError::IdleMotion { limb, joint, .. } => (limb, joint),
        other => panic!("expected IdleMotion, got {other:?}"),
    };
    for pose in [home, pose_deg_mm(30.0, 25.0, 775.0)] {
        assert_eq!(
            named(inverse_position(&m, &pose).unwrap_err()),
            (2, "base joint".into())
        );
        assert_eq!(
            named(mobility(&m, &pose).unwrap_err()),
            (2, "base joint".into())
        );
        let e = assemble(&params_of(m.clone()), &pose).unwrap_err();
        assert_eq!(named(e), (2, "base joint".into()));
    }
    let mut m = three_prs();
    let BaseSide::Rail { joint, .. } = &mut m.limbs[2].base else {
        unreachable!()
    };
    joint.kind = JointKind::S;
    joint.axis = None;
    assert_eq!(
        named(mobility(&m, &home).unwrap_err()),
        (3, "base joint".into())
    );
}

/// A wrong mobility is reported by `mobility` (the harness refuses a machine on these counts,
/// naming the field):
///
/// - RPS limbs whose R axes point radially (the base joints moved to r = r_p so the limbs
///   stand vertical and close at home): each RPS limb still constrains one freedom, a force
///   along its R axis through its S joint, but the three forces now meet at the platform's
///   centre and cannot hold its turn about w: 4 platform freedoms, 1 with the drives held,
///   the torsion undetermined by the commanded coordinates (a limb's platform joint named
///   as dominating that motion) and an infinite condition number; away from home the limbs
///   cannot follow a commanded tilt and the pose does not close;
/// - RPS limbs cannot make the platform rigid (one constraint each, whatever the R axis);
///   R-P-U limbs can over-constrain it (the A3 with U joints on the platform whose platform
///   axis is tangential): each limb holds a force along its R axis and a couple about its
///   body axis, the three couples and forces leave only the vertical translation: 1 platform
///   freedom instead of 3;
/// - four RPS limbs (at -90, 0, 90, 180 deg): at home the first-order count cannot see it
///   (every RPS constraint force is then horizontal, in the platform's plane, and four of
///   them span only Fx, Fy and Mz: 3 freedoms, a consistent redundancy), but no tilted pose
///   closes: the fourth limb's plane misses its S joint by a centimetre, and the refusal is
///   `NoClosure` with that residual.
#[test]
fn a_wrong_mobility_is_reported() {
    let home = pose_deg_mm(0.0, 0.0, 775.0);
    let tilted = pose_deg_mm(30.0, 25.0, 775.0);

    let mut radial = Params::prototype().machine;
    for l in &mut radial.limbs {
        let BaseSide::Through { joint, .. } = &mut l.base else {
            unreachable!()
        };
        joint.axis = Some(Vector3::x());
        joint.point_m = Vector3::new(0.250, 0.0, 0.0);
    }
    let (_, m) = mobility(&radial, &home).unwrap();
    assert_eq!(m.platform_freedoms, 4, "{m:?}");
    assert_eq!(m.with_drives_held, 1, "{m:?}");
    assert_eq!(m.undetermined, 1, "{m:?}");
    assert!(
        matches!(m.undetermined_joint, Some((1..=3, JointRole::Platform))),
        "{m:?}"
    );
    assert_eq!(m.condition, f64::INFINITY);
    assert!(matches!(
        inverse_position(&radial, &tilted),
        Err(ModelError::NoClosure { .. })
    ));

    let mut rpu = Params::prototype().machine;
    for l in &mut rpu.limbs {
        l.platform_joint.kind = JointKind::U;
        l.platform_joint.axis = Some(Vector3::y());
    }
    let (_, m) = mobility(&rpu, &home).unwrap();
    assert_eq!(m.platform_freedoms, 1, "{m:?}");
    assert!(m.idle.is_empty());

    let mut four = Params::prototype().machine;
    let limb = four.limbs[0].clone();
    four.limbs = [-90.0f64, 0.0, 90.0, 180.0]
        .iter()
        .map(|a| {
            let mut l = limb.clone();
            l.angle_rad = a.to_radians();
            l
        })
        .collect();
    let (_, m) = mobility(&four, &home).unwrap();
    assert_eq!(m.platform_freedoms, 3, "{m:?}");
    match inverse_position(&four, &tilted) {
        Err(ModelError::NoClosure { residual, .. }) => {
            assert!(residual > 1e-3, "{residual}")
        }
        other => panic!("expected NoClosure, got {other:?}"),
    }
}
