//! The response gate: the FE model's tool-point receptance against the twin's
//! (`covalid::verification::response`) on every damped scenario of the suite at every pose it
//! lists, and wrong models that must be caught: a joint's dampers 10 % off in one model, the
//! tool point's lever arm 10 % off in one model.

mod common;

use common::{scenario_file, suite};
use covalid::scenario::Scenario;
use covalid::verification::{
    pose::fe_modes,
    response::{ResponseVerdict, compare_response, is_damped},
};
use covalid_model::{ModalParams, Params, analyze};

fn verdict(
    s: &Scenario,
    fe_params: &Params,
    pose: &covalid::scenario::PoseSpec,
) -> ResponseVerdict {
    let fe = analyze(
        fe_params,
        &pose.to_pose(),
        &ModalParams {
            modes: s.tolerances.modes,
        },
    )
    .unwrap();
    compare_response(s, fe_params, &fe, pose).unwrap()
}

fn describe(v: &ResponseVerdict) -> String {
    v.checks
        .iter()
        .map(|c| {
            format!(
                "{}: {:?} vs {:?} ({:?} %){}",
                c.quantity,
                c.computed,
                c.reference,
                c.difference_pct,
                if c.pass { "" } else { "  FAIL" }
            )
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn every_damped_scenario_agrees_at_every_pose_it_lists() {
    let mut worst = (0.0f64, 0.0f64, 1.0f64);
    for s in suite().iter().filter(|s| is_damped(s)) {
        for pose in &s.poses {
            let _ = fe_modes(s, pose).unwrap();
            let v = verdict(s, &s.params, pose);
            for c in &v.checks {
                if c.quantity.starts_with("peak |H") {
                    worst.0 = worst.0.max(c.difference_pct.unwrap().abs());
                } else if c.quantity.starts_with("peak frequency") {
                    worst.1 = worst.1.max(c.difference_pct.unwrap().abs());
                } else {
                    worst.2 = worst.2.min(c.computed.unwrap());
                }
            }
            eprintln!("{} {pose:?}\n{}", s.name, describe(&v));
            assert!(v.pass, "{} {pose:?}:\n{}", s.name, describe(&v));
        }
    }
    eprintln!(
        "worst: peak {:.5} %, frequency {:.5} %, FRAC {:.6}",
        worst.0, worst.1, worst.2
    );
}

/// One model's machine with limb 1's platform-joint dampers 10 % high (the other's as the
/// scenario gives): the peaks that joint dissipates in must move past the tolerance.
#[test]
fn one_joints_dampers_ten_percent_off_in_one_model_fail() {
    use covalid_model::machine::Dampers;
    let s = scenario_file("a3-prototype-asymmetric.toml");
    let mut wrong = s.params.clone();
    for c in &mut wrong.machine.limbs[0]
        .platform_joint
        .translational
        .components
    {
        c.damping = match c.damping {
            Dampers::PerAxis(d) => Dampers::PerAxis(d.map(|d| d * 1.1)),
            Dampers::Ratio { ratio, at_hz } => Dampers::Ratio {
                ratio: ratio * 1.1,
                at_hz,
            },
        };
    }
    for pose in &s.poses {
        let v = verdict(&s, &wrong, pose);
        let worst = v
            .checks
            .iter()
            .filter(|c| c.quantity.starts_with("peak |H"))
            .map(|c| c.difference_pct.unwrap().abs())
            .fold(0.0, f64::max);
        eprintln!("{pose:?}: largest peak gap {worst:.4} %");
        assert!(!v.pass, "{pose:?} not caught:\n{}", describe(&v));
    }
}

/// One model's tool point 10 % farther from A (165 mm instead of 150): the rotations reach
/// the tool through a longer lever, and the peaks must move past the tolerance.
#[test]
fn a_lever_arm_ten_percent_off_in_one_model_fails() {
    let s = scenario_file("a3-prototype-asymmetric.toml");
    assert!(s.params.machine.platform.tool_point_m.norm() > 0.1);
    let mut wrong = s.params.clone();
    wrong.machine.platform.tool_point_m *= 1.1;
    for pose in &s.poses {
        let v = verdict(&s, &wrong, pose);
        assert!(!v.pass, "{pose:?} not caught:\n{}", describe(&v));
    }
}

/// The damping-ratio forms of the description against values worked by hand: the asymmetric
/// A3's limb 3 base joint, k_r1x = 456 N/um with zeta = 0.03 at 100 Hz, has the damper
/// c = 2 zeta k / (2 pi f) = 2.736e7 / 628.3185 = 43544.79243 N s/m, and the bodies'
/// zeta = 0.002 at 100 Hz is beta = 2 zeta / (2 pi f) = 6.366198e-6 s. The scenario keeps the
/// ratio; each model converts it with its own code, and both must give these numbers (to
/// 1e-9 and 1e-6, the digits the hand values carry).
#[test]
fn both_models_turn_a_damping_ratio_into_the_hand_worked_dampers() {
    use covalid_model::machine::{BaseSide, Dampers};

    let s = scenario_file("a3-prototype-asymmetric.toml");
    let limb = &s.params.machine.limbs[2];
    let BaseSide::Through { joint, .. } = &limb.base else {
        panic!("the A3's limbs are through limbs")
    };
    let component = &joint.translational.components[0];
    assert_eq!(component.stiffness[0], Some(456.0e6));
    assert_eq!(
        component.damping,
        Dampers::Ratio {
            ratio: 0.03,
            at_hz: 100.0
        },
        "the description keeps what the file says"
    );
    let hand_c = 43544.79243;
    let fe = covalid_model::joints::component_dampers(component)[0];
    let twin = covalid::twin::section::damper(component, 0);
    for (who, c) in [("FE", fe), ("twin", twin)] {
        assert!(
            (c / hand_c - 1.0).abs() < 1e-9,
            "{who}: {c} N s/m, by hand {hand_c}"
        );
    }
    let hand_beta = 6.366198e-6;
    let fe = covalid_model::joints::body_beta(&limb.body.damping);
    let twin = covalid::twin::section::body_beta(limb.body.damping);
    for (who, b) in [("FE", fe), ("twin", twin)] {
        assert!(
            (b / hand_beta - 1.0).abs() < 1e-6,
            "{who}: {b} s, by hand {hand_beta}"
        );
    }
}
