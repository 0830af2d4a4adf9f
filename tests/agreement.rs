//! The agreement gate: the FE model against the independent twin's modes, on every scenario of
//! the suite (the A3 and its variants, the asymmetric A3, the 3-PRS and the 2UPR-SPR heads, and
//! each machine's analytical limit) at every pose it lists and at poses no scenario lists, and
//! deliberately wrong models that must be caught. Eigen-only (the twin's linearised modes at N,
//! 2N, 4N segments extrapolated to convergence, and the shapes paired by MAC), so that it runs
//! in seconds and mutation testing (`cargo mutants`, `.cargo/mutants.toml`) can run it for
//! every mutant; the rapier side has its own gate in `time_domain.rs`.
//!
//! The tolerances are the scenarios' own (`[validation]`, each with its reason in the file):
//! |twin extrapolated - FE| <= 0.01 % and a paired MAC of at least 0.999 on the lowest 6 modes.
//!
//! A planted error perturbs the machine one model is given and not the other's (the FE
//! model's, or the twin's lumped springs), and the verdict must fail. Besides the A3's (a
//! stiffness error of 0.05 %, a shape turned by 120 deg, modes that swap order), errors that
//! only a general machine exercises: a carriage's mass, a per-limb override read as the shared
//! value, a U joint's spring in the wrong frame, a platform R axis turned by one degree.

mod common;

use common::{base_joint_mut, scale_stiffness, scenario_file, suite};
use covalid::{
    scenario::{PoseSpec, Scenario},
    twin::{
        self,
        convergence::{Convergence, REFINEMENTS},
        lumped::{self, LumpedTwin, SpringKind},
    },
    verification::{
        compare::{Verdict, compare_with},
        pose::{EigenValidation, fe_modes, twin_pose, validate_eigen},
    },
};
use covalid_model::{
    Analysis, ModalParams, Params, analyze,
    machine::{BaseSide, JointKind, Section},
};
use nalgebra::{Rotation3, Vector3};

fn describe(v: &Verdict) -> String {
    v.modes
        .iter()
        .map(|m| {
            format!(
                "mode {}: FE {:.4}, twin N {:?}, inf {:?} +/- {:?} ({:?} %), MAC {:.5}{}",
                m.mode,
                m.fe_hz,
                m.twin_eigen_hz,
                m.twin_extrapolated_hz,
                m.twin_extrapolation_error_hz,
                m.eigen_gap_pct,
                m.mac,
                if m.pass {
                    String::new()
                } else {
                    format!(" FAIL {:?}", m.failures)
                }
            )
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[track_caller]
fn assert_agrees(s: &Scenario, pose: &PoseSpec, v: &EigenValidation) {
    assert_eq!(v.verdict.modes.len(), s.tolerances.modes);
    assert!(
        v.verdict.pass,
        "{} disagrees at {pose:?}:\n{}",
        s.name,
        describe(&v.verdict)
    );
}

/// The largest |eigen gap| of a verdict, percent.
fn largest_gap_pct(v: &Verdict) -> f64 {
    v.modes
        .iter()
        .filter_map(|m| m.eigen_gap_pct)
        .fold(0.0, |a, g| a.max(g.abs()))
}

/// The FE model of `params` at `pose`, the scenario's compared modes.
fn fe_of(s: &Scenario, params: &Params, pose: &PoseSpec) -> Analysis {
    analyze(
        params,
        &pose.to_pose(),
        &ModalParams {
            modes: s.tolerances.modes,
        },
    )
    .unwrap_or_else(|e| panic!("{} at {pose:?}: {e}", s.name))
}

/// The verdict on a wrong FE model (`wrong`) against the scenario's correct twin at `pose`,
/// with the largest frequency gap (percent) and the smallest paired MAC it shows.
fn judge_wrong_fe(s: &Scenario, wrong: &Params, pose: &PoseSpec) -> Verdict {
    let v = validate_eigen(s, pose).unwrap();
    assert_agrees(s, pose, &v);
    let fe = fe_of(s, wrong, pose);
    compare_with(&s.params, &fe, &v.twin, &v.convergence, None, &s.tolerances)
}

/// The smallest paired MAC of a verdict.
fn smallest_mac(v: &Verdict) -> f64 {
    v.modes.iter().map(|m| m.mac).fold(1.0, f64::min)
}

/// The scenarios this gate must cover: every machine of the suite and its analytical limit.
const MACHINES: [(&str, &str); 6] = [
    ("a3-prototype", "3-RPS"),
    ("a3-prototype-asymmetric", "3-RPS"),
    ("z3-3prs", "3-PRS"),
    ("exechon-2upr-spr", "2UPR-SPR"),
    ("z3-analytical-soft-joints", "3-PRS"),
    ("exechon-analytical-soft-joints", "2UPR-SPR"),
];

#[test]
fn every_scenario_agrees_at_every_pose_it_lists() {
    let suite = suite();
    for (name, topology) in MACHINES {
        let s = suite
            .iter()
            .find(|s| s.name == name)
            .unwrap_or_else(|| panic!("the suite has no {name}"));
        assert_eq!(s.topology, topology, "{name}");
    }
    let mut poses = 0;
    for s in &suite {
        let mut worst: f64 = 0.0;
        for pose in &s.poses {
            let v = validate_eigen(s, pose).unwrap_or_else(|e| panic!("{} {pose:?}: {e}", s.name));
            assert_agrees(s, pose, &v);
            worst = worst.max(largest_gap_pct(&v.verdict));
            poses += 1;
        }
        eprintln!(
            "{} ({}): {} poses, largest gap {worst:.2e} %",
            s.name,
            s.topology,
            s.poses.len()
        );
    }
    eprintln!("{} scenarios, {poses} poses", suite.len());
}

/// Every machine of the suite agrees at poses its scenario does not list: off every symmetry
/// line, at heights other than the work plane's.
#[test]
fn every_machine_agrees_at_a_pose_no_scenario_lists() {
    for (file, psi, theta, z) in [
        ("a3-prototype.toml", 200.0, 27.0, 760.0),
        ("a3-prototype-asymmetric.toml", 200.0, 27.0, 760.0),
        ("z3-3prs.toml", 200.0, 27.0, 760.0),
        ("exechon-2upr-spr.toml", 135.0, 22.0, 760.0),
    ] {
        let s = scenario_file(file);
        let pose = PoseSpec {
            psi_deg: psi,
            theta_deg: theta,
            z_mm: z,
        };
        assert!(!s.poses.contains(&pose));
        let v = validate_eigen(&s, &pose).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert_agrees(&s, &pose, &v);
    }
}

/// Machines a designer brings that the suite does not hold (`harness/tests/data/machines/`,
/// issue 25): the A3 with its limbs at -90, 20 and 160 deg, the 3-PRS with its rails tilted
/// 20 deg, a 3-SPR, and a Tricept-like 3UPS-UP whose passive central leg is written as
/// overrides of the shared UPS leg (a passive slide under the shared drive spring, a fixed
/// platform joint under the shared S, a tube under the shared hollow box). Each agrees with its
/// twin at every pose it lists, to the suite's tolerances.
#[test]
fn machines_outside_the_suite_agree_with_their_twins() {
    let dir = common::scenarios_dir().join("../harness/tests/data/machines");
    for (file, topology) in [
        ("3rps-uneven.toml", "3-RPS"),
        ("3prs-tilted-rails.toml", "3-PRS"),
        ("3spr.toml", "3-SPR"),
        ("tricept-3ups-up.toml", "3UPS-UP"),
    ] {
        let s =
            covalid::scenario::load_file(&dir.join(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert_eq!(s.topology, topology, "{file}");
        let mut worst: f64 = 0.0;
        for pose in &s.poses {
            let v = validate_eigen(&s, pose).unwrap_or_else(|e| panic!("{file} {pose:?}: {e}"));
            assert_agrees(&s, pose, &v);
            worst = worst.max(largest_gap_pct(&v.verdict));
        }
        eprintln!("{} ({topology}): largest gap {worst:.2e} %", s.name);
    }
}

/// An error of a few hundredths of a percent in one model is caught on every machine: every
/// stiffness of the FE model (E, hence G, and every joint and rail spring) times 1.001 moves
/// every FE frequency by +0.05 % exactly (the scaling law), and judged against the correct
/// twin the verdict must fail on the eigen gap and nothing else.
#[test]
fn a_five_hundredths_of_a_percent_frequency_error_in_one_model_fails() {
    for file in [
        "a3-prototype.toml",
        "a3-prototype-asymmetric.toml",
        "z3-3prs.toml",
        "exechon-2upr-spr.toml",
    ] {
        let s = scenario_file(file);
        let a = 1.001;
        let mut wrong = s.params.clone();
        scale_stiffness(&mut wrong.machine, a);
        for pose in &s.poses {
            let v = validate_eigen(&s, pose).unwrap();
            assert_agrees(&s, pose, &v);
            let fe = fe_of(&s, &wrong, pose);
            for (f, g) in fe
                .modes
                .frequencies_hz
                .iter()
                .zip(&v.fe.modes.frequencies_hz)
            {
                // The scaling law to rounding: sqrt(1.001) - 1 = 4.9988e-4.
                assert!((f / g - a.sqrt()).abs() < 1e-10, "{file}: {f} {g}");
            }
            let verdict =
                compare_with(&s.params, &fe, &v.twin, &v.convergence, None, &s.tolerances);
            assert!(
                !verdict.pass,
                "{file}: a 0.05 % FE error passed at {pose:?}:\n{}",
                describe(&verdict)
            );
            for m in &verdict.modes {
                assert!(
                    !m.failures.is_empty()
                        && m.failures.iter().all(|f| f.contains("FE vs the twin")),
                    "{file} mode {}: {:?}",
                    m.mode,
                    m.failures
                );
                assert!(
                    m.mac > 0.999,
                    "{file} mode {}: the shapes did not change",
                    m.mode
                );
            }
        }
    }
}

/// A wrong shape with the right frequencies is caught: with I_pu0 = I_pv0 a machine of three
/// identical limbs 120 deg apart is three-fold symmetric (the A3, and the 3-PRS), so the FE
/// model at (psi + 120 deg, theta) has exactly the frequencies of (psi, theta), but its shapes
/// belong to the machine turned by 120 deg (limb 1's motion is limb 3's). A comparison of
/// frequencies alone would pass it; the pairing by shape must not.
#[test]
fn a_shape_error_with_the_right_frequencies_fails() {
    for file in ["a3-prototype.toml", "z3-3prs.toml"] {
        let mut s = scenario_file(file);
        let inertia = &mut s.params.machine.platform.inertia_kg_m2;
        inertia.y = inertia.x;
        let pose = PoseSpec {
            psi_deg: 20.0,
            theta_deg: 30.0,
            z_mm: 775.0,
        };
        let v = validate_eigen(&s, &pose).unwrap();
        assert_agrees(&s, &pose, &v);
        let turned = PoseSpec {
            psi_deg: pose.psi_deg + 120.0,
            ..pose
        };
        let fe = fe_of(&s, &s.params, &turned);
        for (f, g) in fe
            .modes
            .frequencies_hz
            .iter()
            .zip(&v.fe.modes.frequencies_hz)
        {
            // Three-fold symmetry to rounding (1e-9: the eigen-solution's relative accuracy).
            assert!((f / g - 1.0).abs() < 1e-9, "{file}: {f} {g}");
        }
        let verdict = compare_with(&s.params, &fe, &v.twin, &v.convergence, None, &s.tolerances);
        assert!(
            !verdict.pass,
            "{file}: shapes turned by 120 deg passed:\n{}",
            describe(&verdict)
        );
        // A comparison of frequencies alone would pass: the turned model's ascending list
        // matches the twin's extrapolated list within the tolerance.
        for (j, f) in fe.modes.frequencies_hz.iter().enumerate() {
            let twin_hz = v.convergence.tracks[j].unwrap().extrapolated_hz;
            assert!(
                (twin_hz / f - 1.0).abs() * 100.0 <= s.tolerances.eigen_vs_fe_pct,
                "{file} mode {}: {f} vs {twin_hz}",
                j + 1
            );
        }
        assert!(
            verdict
                .modes
                .iter()
                .any(|m| m.failures.iter().any(|f| f.contains("MAC"))),
            "{file}: {}",
            describe(&verdict)
        );
    }
}

/// Modes that swap order between the two models' lists still pair by shape. At the home pose
/// the machine is three-fold symmetric: its axial mode (mode 4, the platform moving along z)
/// and its pair of limb modes (5 and 6) belong to different symmetry classes and do not
/// couple, so they cross freely as the R joints' k_r1x changes (the axial mode does not depend
/// on it). The twin at N = 10 lifts the axial mode by 0.102 % and the pair by 0.081 %: with the
/// pair set 0.01 % above the axial mode in the FE model (k_r1x scaled by about 0.77), the
/// twin's list has the pair below it. Paired by position, FE mode 4 would meet a limb mode.
#[test]
fn modes_that_swap_order_between_the_two_lists_pair_by_shape() {
    let mut s = scenario_file("a3-prototype.toml");
    let pose = s.home_pose();
    let base = s.params.clone();
    let scale_kr1x = |p: &mut Params, lambda: f64| {
        for limb in &mut p.machine.limbs {
            for c in &mut base_joint_mut(limb).translational.components {
                if let Some(k) = &mut c.stiffness[0] {
                    *k *= lambda;
                }
            }
        }
    };
    // The FE model's (axial, lower of the pair) frequencies at a k_r1x scale.
    let split = |lambda: f64| {
        let mut p = base.clone();
        scale_kr1x(&mut p, lambda);
        let fe = analyze(&p, &pose.to_pose(), &ModalParams { modes: 6 }).unwrap();
        let z = fe.assembly.dofs.platform() + 2;
        let axial = (3..6)
            .max_by(|&a, &b| {
                fe.modes.shapes[(z, a)]
                    .abs()
                    .total_cmp(&fe.modes.shapes[(z, b)].abs())
            })
            .unwrap();
        let pair_low = (3..6)
            .filter(|&j| j != axial)
            .map(|j| fe.modes.frequencies_hz[j])
            .fold(f64::INFINITY, f64::min);
        (pair_low / fe.modes.frequencies_hz[axial] - 1.0, axial)
    };
    // Bisection on the split: negative at 0.7 (the pair below), positive at 1.
    let (mut lo, mut hi) = (0.7, 1.0);
    assert!(split(lo).0 < 0.0 && split(hi).0 > 0.0);
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if split(mid).0 < 1e-4 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let (gap, axial) = split(hi);
    assert!((gap - 1e-4).abs() < 1e-6 && axial == 3, "{gap} {axial}");
    scale_kr1x(&mut s.params, hi);
    let v = validate_eigen(&s, &pose).unwrap();
    // The twin lists the axial mode above the pair: the order swapped.
    let twin_hz = &v.convergence.levels[0].frequencies_hz;
    let m4 = &v.verdict.modes[3];
    assert_eq!(m4.twin_mode, Some(6), "{}", describe(&v.verdict));
    assert!(twin_hz[5] > twin_hz[4] && twin_hz[4] > twin_hz[3]);
    // By position the axial mode would meet a limb mode.
    assert!(v.verdict.shapes.mac_matrix[3][3] < 0.01);
    assert_eq!(v.verdict.modes[4].twin_mode, Some(4));
    assert_eq!(v.verdict.modes[5].twin_mode, Some(5));
    assert_agrees(&s, &pose, &v);
}

// -------------------------------------------------------------------------------------------
// Errors only a general machine exercises
// -------------------------------------------------------------------------------------------

/// Fails at every pose of the scenario, on frequency (the shapes may move too); prints what
/// each pose showed.
#[track_caller]
fn assert_caught_everywhere(s: &Scenario, what: &str, wrong: &Params) {
    for pose in &s.poses {
        let verdict = judge_wrong_fe(s, wrong, pose);
        eprintln!(
            "{} {what} at ({}, {}, {}): largest gap {:.4} %, smallest MAC {:.6}",
            s.name,
            pose.psi_deg,
            pose.theta_deg,
            pose.z_mm,
            largest_gap_pct(&verdict),
            smallest_mac(&verdict)
        );
        assert!(
            !verdict.pass,
            "{}: {what} passed at {pose:?}:\n{}",
            s.name,
            describe(&verdict)
        );
    }
}

/// A carriage's mass 1 % off in the FE model (every carriage of the 3-PRS, 92.91 kg read as
/// 93.84 kg). In the lowest six modes, which the scenario compares, the carriages barely move
/// (their rails hold them at 1006 N/um along the screw): the error moves those frequencies by
/// 0.003 to 0.005 % only, under the gate's 0.01 % (measured; it takes 5 % of carriage mass to
/// move them by 0.016 to 0.024 %). Where the carriages ring on their rails, modes 13 to 18
/// (315 to 357 Hz at home), the same 1 % moves the FE frequencies by 0.35 to 0.42 %: the
/// gate widened to the lowest 18 modes, where both correct models still agree within 0.01 %
/// at every pose, catches it at every pose.
#[test]
fn a_carriage_mass_one_percent_off_in_one_model_fails() {
    let mut s = scenario_file("z3-3prs.toml");
    let mut wrong = s.params.clone();
    let mut carriages = 0;
    for limb in &mut wrong.machine.limbs {
        if let BaseSide::Rail { carriage, .. } = &mut limb.base {
            carriage.mass_kg *= 1.01;
            carriages += 1;
        }
    }
    assert_eq!(carriages, 3);
    for pose in &s.poses {
        let six = judge_wrong_fe(&s, &wrong, pose);
        eprintln!(
            "z3-3prs carriage mass x 1.01, lowest 6 modes, at {pose:?}: largest gap {:.4} %",
            largest_gap_pct(&six)
        );
    }
    s.tolerances.modes = 18;
    assert_caught_everywhere(&s, "carriage mass x 1.01 (18 modes)", &wrong);
    for pose in &s.poses {
        let verdict = judge_wrong_fe(&s, &wrong, pose);
        // The carriages' own modes show it by far the most.
        let carriage_modes = verdict.modes[12..18]
            .iter()
            .filter_map(|m| m.eigen_gap_pct)
            .fold(f64::INFINITY, |a, g| a.min(g.abs()));
        assert!(carriage_modes > 0.1, "{pose:?}: {carriage_modes} %");
    }
}

/// A per-limb override read as the shared value in one model: each of the asymmetric A3's
/// three overrides in turn (limb 1's S joint 30 % softer, limb 2's 25 kg motor, limb 3's R
/// bearing 20 % stiffer along its axis) replaced, in the FE model only, by the shared `[limb]`
/// value that the other limbs carry; and the 2UPR-SPR's limb 2 section (its width turned along
/// its R axis, `limbs.2.section`) read as the shared `[limb.section]`. Each is caught at every
/// pose of its scenario.
#[test]
fn a_per_limb_override_read_as_the_shared_value_fails() {
    let s = scenario_file("a3-prototype-asymmetric.toml");
    let limbs = &s.params.machine.limbs;
    // The overrides are there: each limb differs from the others in its own part only.
    assert_ne!(limbs[0].platform_joint, limbs[1].platform_joint);
    assert_eq!(limbs[1].platform_joint, limbs[2].platform_joint);
    assert_ne!(limbs[1].masses, limbs[0].masses);
    assert_eq!(limbs[0].masses, limbs[2].masses);
    assert_ne!(limbs[2].base, limbs[0].base);
    assert_eq!(limbs[0].base, limbs[1].base);

    let mut wrong = s.params.clone();
    wrong.machine.limbs[0].platform_joint = limbs[1].platform_joint.clone();
    assert_caught_everywhere(&s, "limb 1's S joint read as the shared one", &wrong);

    let mut wrong = s.params.clone();
    wrong.machine.limbs[1].masses = limbs[0].masses.clone();
    assert_caught_everywhere(&s, "limb 2's motor read as the shared 0 kg", &wrong);

    let mut wrong = s.params.clone();
    wrong.machine.limbs[2].base = limbs[0].base.clone();
    assert_caught_everywhere(&s, "limb 3's R bearing read as the shared one", &wrong);

    let e = scenario_file("exechon-2upr-spr.toml");
    let limbs = &e.params.machine.limbs;
    // Limbs 1 and 2 turn the section (w1 120 mm along x), limb 3 keeps the shared one.
    let w1 = |l: &covalid_model::machine::Limb| match l.body.section {
        Section::HollowBox { w1_m, .. } => w1_m,
        _ => unreachable!(),
    };
    assert_eq!((w1(&limbs[1]), w1(&limbs[2])), (0.120, 0.220));
    let mut wrong = e.params.clone();
    wrong.machine.limbs[1].body.section = limbs[2].body.section;
    assert_caught_everywhere(&e, "limb 2's section read as the shared one", &wrong);
}

/// A platform R axis turned by one degree in the FE model: the 2UPR-SPR's leg B (limb 3), its
/// platform R axis (platform j) turned by 1 deg about the platform normal w. Its kinematics
/// (leg B's body keeps its angle to the axis it meets) and the R's rotation frame (its free
/// axis) move with it; caught at every pose.
#[test]
fn a_platform_r_axis_turned_by_one_degree_in_one_model_fails() {
    let s = scenario_file("exechon-2upr-spr.toml");
    let mut wrong = s.params.clone();
    let joint = &mut wrong.machine.limbs[2].platform_joint;
    assert_eq!(joint.kind, JointKind::R);
    let axis = joint.axis.unwrap();
    let turned = Rotation3::from_axis_angle(&Vector3::z_axis(), 1f64.to_radians()) * axis;
    assert!((axis.angle(&turned).to_degrees() - 1.0).abs() < 1e-12);
    joint.axis = Some(turned);
    assert_caught_everywhere(&s, "limb 3's platform R axis turned by 1 deg", &wrong);
}

/// A U joint's rotational spring applied in the limb frame instead of its rotation frame, in
/// the twin: the 2UPR-SPR's legs A and C hold their legs' spin at the base U (55 N.m/urad
/// about the U's a1 x a2, the body axis made perpendicular to the common U axis); about the
/// limb frame's z (the body axis itself, up to 20 deg off it where the leg leans along the U
/// axis) the spring also holds a part of the rotation about a1 the U releases. Planted in the
/// twin's lumped springs at N, 2N and 4N (their rotational axes set to the translational
/// ones), judged against the correct FE model: caught at every pose.
#[test]
fn a_u_joints_spring_in_the_limb_frame_in_one_model_fails() {
    let s = scenario_file("exechon-2upr-spr.toml");
    let u_limbs: Vec<usize> = s
        .params
        .machine
        .limbs
        .iter()
        .enumerate()
        .filter(|(_, l)| common::base_joint(l).kind == JointKind::U)
        .map(|(i, _)| i)
        .collect();
    assert_eq!(u_limbs, [0, 1]);
    let machine = &s.params.machine;
    let theory = s.params.mesh.beam_theory;
    let n = s.twin.segments_per_limb;
    let count = twin::modes_to_solve(s.tolerances.modes);
    for pose in &s.poses {
        let geometry = twin::geometry::solve(machine, &twin_pose(pose)).unwrap();
        let build = |r: usize| lumped::build(machine, theory, &geometry, n, r).unwrap();
        let right: [LumpedTwin; 3] = REFINEMENTS.map(build);
        let mut wrong = right.clone();
        let mut turned: f64 = 0.0;
        for t in &mut wrong {
            for spring in &mut t.springs {
                if matches!(spring.kind, SpringKind::BaseJoint { limb } if u_limbs.contains(&limb))
                {
                    let z = |m: &nalgebra::Matrix3<f64>| m.column(2).into_owned();
                    turned = turned.max(z(&spring.frame).angle(&z(&spring.angular_frame)));
                    spring.angular_frame = spring.frame;
                }
            }
        }
        let convergence = Convergence::of_twins(&wrong, n, count).unwrap();
        let fe = fe_modes(&s, pose).unwrap();
        let verdict = compare_with(&s.params, &fe, &wrong[0], &convergence, None, &s.tolerances);
        eprintln!(
            "exechon U spring in the limb frame ({:.1} deg off) at {pose:?}: largest gap \
             {:.4} %, smallest MAC {:.6}",
            turned.to_degrees(),
            largest_gap_pct(&verdict),
            smallest_mac(&verdict)
        );
        assert!(turned.to_degrees() > 1.0, "the frames coincide at {pose:?}");
        assert!(
            !verdict.pass,
            "a U spring in the limb frame passed at {pose:?}:\n{}",
            describe(&verdict)
        );
    }
}
