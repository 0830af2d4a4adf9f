//! The agreement gate: the FE model against the independent twin's modes, on every scenario of
//! the suite at every pose it lists and at a pose no scenario lists, and deliberately wrong FE
//! models that must be caught. Eigen-only (the twin's linearised modes at N, 2N, 4N segments
//! extrapolated to convergence, and the shapes paired by MAC), so that it runs in seconds and
//! mutation testing (`cargo mutants`, `.cargo/mutants.toml`) can run it for every mutant; the
//! rapier side has its own gate in `time_domain.rs`.
//!
//! The tolerances are the scenarios' own (`[validation]`, each with its reason in the file):
//! |twin extrapolated - FE| <= 0.01 % and a paired MAC of at least 0.999 on the lowest 6 modes.

use covalid::{
    compare::{Verdict, compare_with},
    scenario::{self, PoseSpec, Scenario},
    validation::{EigenValidation, validate_eigen},
};
use covalid_model::{ModalParams, analyze};

fn scenario_file(name: &str) -> Scenario {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../scenarios")
        .join(name);
    scenario::load_file(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn suite() -> Vec<Scenario> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    files
        .iter()
        .map(|p| scenario::load_file(p).unwrap_or_else(|e| panic!("{e}")))
        .collect()
}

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

#[test]
fn every_scenario_agrees_at_every_pose_it_lists() {
    for s in suite() {
        for pose in &s.poses {
            assert_agrees(&s, pose, &validate_eigen(&s, pose).unwrap());
        }
    }
}

#[test]
fn prototype_agrees_at_a_pose_no_scenario_lists() {
    let s = scenario_file("a3-prototype.toml");
    let pose = PoseSpec {
        psi_deg: 200.0,
        theta_deg: 27.0,
        z_mm: 760.0,
    };
    assert_agrees(&s, &pose, &validate_eigen(&s, &pose).unwrap());
}

/// An error of a few hundredths of a percent in one model is caught: every stiffness of the
/// FE model (E, hence G, and every joint spring) times 1.001 moves every FE frequency by
/// +0.05 % exactly (the scaling law), and judged against the correct twin the verdict must fail
/// on the eigen gap and nothing else.
#[test]
fn a_five_hundredths_of_a_percent_frequency_error_in_one_model_fails() {
    let s = scenario_file("a3-prototype.toml");
    for pose in &s.poses {
        let v = validate_eigen(&s, pose).unwrap();
        assert_agrees(&s, pose, &v);
        let mut wrong = s.params;
        let a = 1.001;
        wrong.material.youngs_modulus_pa *= a;
        for k in [
            &mut wrong.s_joint.short_axis_n_per_m,
            &mut wrong.s_joint.long_axis_n_per_m,
            &mut wrong.s_joint.cross_axis_n_per_m,
            &mut wrong.r_joint.translational_n_per_m,
            &mut wrong.r_joint.rotational_nm_per_rad,
        ] {
            *k *= a;
        }
        let fe = analyze(&wrong, &pose.to_pose(), &ModalParams { modes: 6 }).unwrap();
        for (f, g) in fe
            .modes
            .frequencies_hz
            .iter()
            .zip(&v.fe.modes.frequencies_hz)
        {
            // The scaling law to rounding: sqrt(1.001) - 1 = 4.9988e-4.
            assert!((f / g - a.sqrt()).abs() < 1e-10, "{f} {g}");
        }
        let verdict = compare_with(&s.params, &fe, &v.twin, &v.convergence, None, &s.tolerances);
        assert!(
            !verdict.pass,
            "a 0.05 % FE error passed at {pose:?}:\n{}",
            describe(&verdict)
        );
        for m in &verdict.modes {
            assert!(
                !m.failures.is_empty() && m.failures.iter().all(|f| f.contains("FE vs the twin")),
                "mode {}: {:?}",
                m.mode,
                m.failures
            );
            assert!(m.mac > 0.999, "mode {}: the shapes did not change", m.mode);
        }
    }
}

/// A wrong shape with the right frequencies is caught: with I_pu0 = I_pv0 the machine is
/// three-fold symmetric, so the FE model at (psi + 120 deg, theta) has exactly the frequencies
/// of (psi, theta), but its shapes belong to the machine turned by 120 deg (limb 1's motion is
/// limb 3's). A comparison of frequencies alone would pass it; the pairing by shape must not.
#[test]
fn a_shape_error_with_the_right_frequencies_fails() {
    let mut s = scenario_file("a3-prototype.toml");
    s.params.platform.inertia_kg_m2.y = s.params.platform.inertia_kg_m2.x;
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
    let fe = analyze(&s.params, &turned.to_pose(), &ModalParams { modes: 6 }).unwrap();
    for (f, g) in fe
        .modes
        .frequencies_hz
        .iter()
        .zip(&v.fe.modes.frequencies_hz)
    {
        // Three-fold symmetry to rounding (1e-9: the eigen-solution's relative accuracy).
        assert!((f / g - 1.0).abs() < 1e-9, "{f} {g}");
    }
    let verdict = compare_with(&s.params, &fe, &v.twin, &v.convergence, None, &s.tolerances);
    assert!(
        !verdict.pass,
        "shapes turned by 120 deg passed:\n{}",
        describe(&verdict)
    );
    // A comparison of frequencies alone would pass: the turned model's ascending list matches
    // the twin's extrapolated list within the tolerance.
    for (j, f) in fe.modes.frequencies_hz.iter().enumerate() {
        let twin_hz = v.convergence.tracks[j].unwrap().extrapolated_hz;
        assert!(
            (twin_hz / f - 1.0).abs() * 100.0 <= s.tolerances.eigen_vs_fe_pct,
            "mode {}: {f} vs {twin_hz}",
            j + 1
        );
    }
    assert!(
        verdict
            .modes
            .iter()
            .any(|m| m.failures.iter().any(|f| f.contains("MAC"))),
        "{}",
        describe(&verdict)
    );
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
    let base = s.params;
    // The FE model's (axial, lower of the pair) frequencies at a k_r1x scale.
    let split = |lambda: f64| {
        let mut p = base;
        p.r_joint.translational_n_per_m.x *= lambda;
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
    s.params.r_joint.translational_n_per_m.x *= hi;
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
