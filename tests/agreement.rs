//! The agreement gate: the FE model and the rapier twin must agree, mode by mode, within the
//! scenario's tolerances (`[validation]` in scenarios/a3-prototype.toml: |twin eigen - FE| <=
//! 0.3 %, |twin FFT - twin eigen| <= 0.2 %, MAC >= 0.9 for the lowest 6 modes), and the gate
//! must fail when one model is made wrong. A fast subset of the suite (the whole suite runs
//! with `covalid check`): the home pose, a pose no scenario lists, and the free-R-axis variant
//! on the edge of the work plane.

use covalid::{
    compare::{Verdict, compare},
    scenario::{self, PoseSpec},
    validation::{PoseValidation, validate_pose},
};
use covalid_model::{ModalParams, analyze};

fn scenario_file(name: &str) -> scenario::Scenario {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../scenarios")
        .join(name);
    scenario::load_file(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn describe(v: &Verdict) -> String {
    v.modes
        .iter()
        .map(|m| {
            format!(
                "mode {}: FE {:.3}, eigen {:.3} ({:+.3} %), FFT {:?} ({:?} %), MAC {:.4}{}",
                m.mode,
                m.fe_hz,
                m.twin_eigen_hz,
                m.eigen_gap_pct,
                m.twin_fft_hz,
                m.fft_gap_pct,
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
fn assert_agrees(v: &PoseValidation) {
    assert_eq!(v.verdict.modes.len(), 6);
    assert!(
        v.verdict.pass,
        "disagreement at {:?}:\n{}",
        v.pose,
        describe(&v.verdict)
    );
}

#[test]
fn prototype_agrees_at_home() {
    let s = scenario_file("a3-prototype.toml");
    let v = validate_pose(&s, &s.home_pose()).unwrap();
    assert_agrees(&v);
}

#[test]
fn prototype_agrees_at_a_pose_no_scenario_lists() {
    let s = scenario_file("a3-prototype.toml");
    let pose = PoseSpec {
        psi_deg: 200.0,
        theta_deg: 27.0,
        z_mm: 760.0,
    };
    assert_agrees(&validate_pose(&s, &pose).unwrap());
}

#[test]
fn free_axis_variant_agrees_on_the_edge_of_the_work_plane() {
    let s = scenario_file("a3-prototype-free-r-axis.toml");
    let pose = PoseSpec {
        psi_deg: 60.0,
        theta_deg: 40.0,
        z_mm: 775.0,
    };
    assert_agrees(&validate_pose(&s, &pose).unwrap());
}

/// The gate can fail: every R-joint stiffness scaled by 0.98 in the FE model only (a 2 % slip
/// in one model) moves the FE frequencies by up to about 0.4 %, and the verdict, judged
/// against the same twin run, must fail on the eigen gap; the correct FE model passes.
#[test]
fn the_gate_catches_a_model_change_in_one_model_only() {
    let s = scenario_file("a3-prototype.toml");
    let pose = s.home_pose();
    let v = validate_pose(&s, &pose).unwrap();
    assert_agrees(&v);
    let mut wrong = s.params;
    wrong.r_joint.translational_n_per_m *= 0.98;
    wrong.r_joint.rotational_nm_per_rad *= 0.98;
    let fe_wrong = analyze(&wrong, &pose.to_pose(), &ModalParams { modes: 6 }).unwrap();
    let verdict = compare(&fe_wrong, &v.twin, &s.tolerances);
    assert!(
        !verdict.pass,
        "a 2 % R-joint change in the FE model passed:\n{}",
        describe(&verdict)
    );
    assert!(
        verdict
            .modes
            .iter()
            .any(|m| m.failures.iter().any(|f| f.contains("from FE"))),
        "{}",
        describe(&verdict)
    );
}
