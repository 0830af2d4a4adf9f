//! The committed scenario files: the built-in default is the committed prototype (and the
//! machine crate's written-out A3, to the last bit), the free-R-axis variant differs from it
//! only where it says, the suite holds every machine, and the asymmetric A3's per-limb
//! overrides land on their own limbs only. The `[reach]` table: optional, its defaults the
//! model's, bad values refused with exit code 2.

use crate::common::root;
use covalid::scenario::{self, Source};
use covalid_model::{
    Params,
    machine::BaseSide,
    reach::{ReachRules, StrokeRule},
};

#[test]
fn built_in_default_is_the_committed_prototype() {
    let built_in = scenario::load("a3-prototype").unwrap();
    assert_eq!(built_in.source, Source::BuiltIn("a3-prototype"));
    let file = scenario::load_file(&root().join("scenarios/a3-prototype.toml")).unwrap();
    assert_eq!(built_in.params, file.params);
    assert_eq!(built_in.poses, file.poses);
    assert_eq!(built_in.params, Params::prototype());
    assert_eq!(built_in.topology, "3-RPS");
    assert_eq!(
        built_in.sequences,
        vec![("RPS".to_string(), "P".to_string()); 3]
    );
}

#[test]
fn free_axis_variant_differs_only_in_the_option() {
    let read = |name: &str| -> toml::Table {
        toml::from_str(&std::fs::read_to_string(root().join("scenarios").join(name)).unwrap())
            .unwrap()
    };
    let mut base = read("a3-prototype.toml");
    let mut free = read("a3-prototype-free-r-axis.toml");
    for t in [&mut base, &mut free] {
        t.remove("name");
        t.remove("description");
        // The paper's Fig. 8 as known deviations, explained per variant.
        assert!(t.remove("references").is_some());
    }
    // FIXME: the variant, written by `covalid convert` from the old form, has no `[machine]
    // source` (convert writes none), which its header does not list among its differences.
    // This asserts today's files; once the variant says where its numbers come from, remove
    // the key from both instead.
    let source = |t: &mut toml::Table| t["machine"].as_table_mut().unwrap().remove("source");
    assert!(source(&mut base).is_some());
    assert!(source(&mut free).is_none());
    let flag = |t: &mut toml::Table| {
        t["limb"]["base_joint"]
            .as_table_mut()
            .unwrap()
            .remove("free")
    };
    assert_eq!(flag(&mut base), None);
    assert_eq!(
        flag(&mut free),
        Some(toml::Value::Array(vec![toml::Value::String("rx".into())]))
    );
    assert_eq!(base, free);
    // Read by the reader, the option frees the rotational spring about every R axis and
    // nothing else.
    let base = scenario::load_file(&root().join("scenarios/a3-prototype.toml")).unwrap();
    let free =
        scenario::load_file(&root().join("scenarios/a3-prototype-free-r-axis.toml")).unwrap();
    let mut expected = base.params.machine.clone();
    for limb in &mut expected.limbs {
        let BaseSide::Through { joint, .. } = &mut limb.base else {
            unreachable!()
        };
        for c in &mut joint.rotational.components {
            assert!(c.stiffness[0].is_some());
            c.stiffness[0] = None;
            // Its damper goes with it (a ratio's damper on a free axis is none: both models
            // convert it on held axes only).
        }
    }
    assert_eq!(free.params.machine, expected);
}

#[test]
fn every_committed_scenario_validates() {
    let mut count = 0;
    for entry in std::fs::read_dir(root().join("scenarios")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let s = scenario::load_file(&path).unwrap_or_else(|e| panic!("{e}"));
            assert!(!s.poses.is_empty());
            count += 1;
        }
    }
    assert!(count >= 12, "found {count} scenarios");
}

/// The suite holds every machine the documentation lists (docs/machines.md), each with the
/// topology its limbs' joint sequences give.
#[test]
fn the_suite_holds_every_machine() {
    for (name, topology, sequences) in [
        ("a3-prototype", "3-RPS", ["RPS", "RPS", "RPS"]),
        ("a3-prototype-asymmetric", "3-RPS", ["RPS", "RPS", "RPS"]),
        ("z3-3prs", "3-PRS", ["PRS", "PRS", "PRS"]),
        ("exechon-2upr-spr", "2UPR-SPR", ["UPR", "UPR", "SPR"]),
        ("z3-analytical-soft-joints", "3-PRS", ["PRS", "PRS", "PRS"]),
        (
            "exechon-analytical-soft-joints",
            "2UPR-SPR",
            ["UPR", "UPR", "SPR"],
        ),
    ] {
        let s = scenario::load_file(&root().join(format!("scenarios/{name}.toml")))
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(s.name, name);
        assert_eq!(s.topology, topology, "{name}");
        let joints: Vec<&str> = s.sequences.iter().map(|(j, _)| j.as_str()).collect();
        assert_eq!(joints, sequences, "{name}");
        assert!(s.sequences.iter().all(|(_, a)| a == "P"), "{name}");
        assert!(!s.machine_source.is_empty(), "{name}");
    }
}

/// The asymmetric A3's `[limbs.N]` overrides land on their own limb only: read by the reader,
/// its machine is the prototype's with limb 1's S joint components times 0.7, a 25 kg motor at
/// limb 2's rear end, limb 3's k_r1x 456 N/um and a 150 mm spindle nose, and nothing else
/// changed.
#[test]
fn per_limb_overrides_land_on_their_limb_only() {
    let s = scenario::load_file(&root().join("scenarios/a3-prototype-asymmetric.toml")).unwrap();
    let mut expected = Params::prototype().machine;
    let limbs = &mut expected.limbs;
    // The dampers are given as a ratio at a frequency, kept so in the description (each
    // model converts it), so they follow the stiffness without being written again.
    for c in &mut limbs[0].platform_joint.translational.components {
        for k in c.stiffness.iter_mut().flatten() {
            *k *= 0.7;
        }
    }
    limbs[1].masses[0].mass_kg = 25.0;
    let BaseSide::Through { joint, .. } = &mut limbs[2].base else {
        unreachable!()
    };
    joint.translational.components[0].stiffness[0] = Some(456.0e6);
    // Its spindle nose, 150 mm beyond A along w (the lever its tool-point response needs).
    expected.platform.tool_point_m = nalgebra::Vector3::new(0.0, 0.0, 0.15);
    let got = &s.params.machine;
    assert_eq!(got.platform, expected.platform);
    for (i, (g, e)) in got.limbs.iter().zip(&expected.limbs).enumerate() {
        // The file writes the 0.7 times rounded to the Table's digits: 1e-12 relative.
        let close = |a: &covalid_model::machine::SpringSet,
                     b: &covalid_model::machine::SpringSet| {
            a.components.len() == b.components.len()
                && a.components.iter().zip(&b.components).all(|(x, y)| {
                    x.name == y.name
                        && x.damping == y.damping
                        && x.stiffness
                            .iter()
                            .zip(&y.stiffness)
                            .all(|(p, q)| match (p, q) {
                                (Some(p), Some(q)) => ((p - q) / q).abs() < 1e-12,
                                (None, None) => true,
                                _ => false,
                            })
                })
        };
        assert!(
            close(
                &g.platform_joint.translational,
                &e.platform_joint.translational
            ),
            "limb {}: {:?}",
            i + 1,
            g.platform_joint.translational
        );
        let mut g = g.clone();
        g.platform_joint.translational = e.platform_joint.translational.clone();
        assert_eq!(&g, e, "limb {}", i + 1);
    }
}

/// The prototype's text with one line replaced (the line must exist, so a renamed key fails
/// here instead of silently testing nothing).
fn prototype_with(old: &str, new: &str) -> String {
    let text = std::fs::read_to_string(root().join("scenarios/a3-prototype.toml")).unwrap();
    assert!(text.contains(old), "the prototype has no line {old:?}");
    text.replacen(old, new, 1)
}

fn parse(text: &str) -> Result<scenario::Scenario, scenario::ScenarioError> {
    scenario::parse(text, Source::File("test.toml".into()))
}

/// The prototype's text without its `[reach]` table (from its header to the next table).
fn prototype_without_reach() -> String {
    let text = std::fs::read_to_string(root().join("scenarios/a3-prototype.toml")).unwrap();
    let start = text
        .find("\n[reach]")
        .expect("the prototype has a [reach] table");
    let end = start + 1 + text[start + 1..].find("\n[[poses]]").unwrap();
    format!("{}{}", &text[..start], &text[end..])
}

#[test]
fn reach_table_is_the_model_default_written_out_and_optional() {
    let built_in = scenario::load("a3-prototype").unwrap();
    assert_eq!(built_in.reach, ReachRules::prototype());
    let without = parse(&prototype_without_reach()).unwrap();
    assert!(!without.text.contains("[reach]"));
    assert_eq!(without.reach, ReachRules::prototype());
    // One key given, the others default.
    let text = prototype_with(
        "stroke_rule = \"workspace-height\"",
        "stroke_rule = \"centred-at-home\"",
    );
    let text = text.replacen(
        "s_joint_clearance_mm = 125.0",
        "s_joint_clearance_mm = 150.0",
        1,
    );
    let s = parse(&text).unwrap();
    assert_eq!(s.reach.stroke, StrokeRule::CentredAtHome);
    assert_eq!(s.reach.s_joint_clearance_m, 150.0 * 1e-3);
    assert_eq!(
        s.reach.r_joint_clearance_m,
        ReachRules::prototype().r_joint_clearance_m
    );
}

#[test]
fn the_scenario_builds_its_reach_checker() {
    let s = scenario::load("a3-prototype").unwrap();
    let ranges = s.reach_checker().unwrap().stroke_ranges().to_vec();
    // One range a limb; the A3's three limbs are alike.
    assert_eq!(ranges.len(), 3);
    assert!(ranges.iter().all(|r| *r == ranges[0]));
    let range = ranges[0];
    // The workspace-height rule on the prototype: 441.2 to 947.9 mm (model/tests/reach.rs has
    // the closed forms); 0.1 mm is the precision of these printed values.
    assert!((range.min_m - 0.4412).abs() < 1e-4 && (range.max_m - 0.9479).abs() < 1e-4);
    // A stroke too tall for the workspace-height rule is refused by its field, at map time.
    let tall = parse(&prototype_with("stroke_mm = 200.0", "stroke_mm = 650.0")).unwrap();
    match tall.reach_checker() {
        Err(scenario::ScenarioError::Invalid {
            field,
            value,
            allowed,
            ..
        }) => {
            assert_eq!(
                (field.as_str(), value.as_str()),
                ("workspace.stroke_mm", "650")
            );
            assert!(allowed.contains("614.3"), "{allowed}");
        }
        other => panic!("{other:?}"),
    }
    // The same stroke with another rule is fine.
    let text = prototype_with("stroke_mm = 200.0", "stroke_mm = 650.0").replacen(
        "stroke_rule = \"workspace-height\"",
        "stroke_rule = \"top-at-work-plane\"",
        1,
    );
    assert!(parse(&text).unwrap().reach_checker().is_ok());
}

/// Bad `[reach]` values: `covalid modes` on the file exits 2 and names the field, the value
/// and what is allowed.
#[test]
fn bad_reach_values_exit_2_naming_the_field() {
    let logs = tempfile::tempdir().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.toml");
    let cases: &[(&str, &str, &[&str])] = &[
        (
            "stroke_rule = \"workspace-height\"",
            "stroke_rule = \"middle\"",
            &[
                "stroke_rule",
                "middle",
                "workspace-height",
                "top-at-work-plane",
            ],
        ),
        (
            "s_joint_clearance_mm = 125.0",
            "s_joint_clearance_mm = 1150.0",
            &[
                "reach.s_joint_clearance_mm",
                "1150",
                "shortest limb's length, 1150 mm",
            ],
        ),
        (
            "r_joint_clearance_mm = 125.0",
            "r_joint_clearance_mm = -1.0",
            &["reach.r_joint_clearance_mm", "-1", "from 0"],
        ),
        (
            "platform_thickness_mm = 102.0",
            // 0 is allowed (a machine without a plate there: not tested); below is not.
            "platform_thickness_mm = -1.0",
            &["reach.platform_thickness_mm", "-1", ">= 0"],
        ),
        (
            "base_thickness_mm = 100.0",
            "base_thickness_mm = nan",
            &["reach.base_thickness_mm", "NaN"],
        ),
        (
            "min_gap_mm = 0.0",
            "min_gap_mm = -0.5",
            &["reach.min_gap_mm", "-0.5", ">= 0"],
        ),
        (
            "min_gap_mm = 0.0",
            "min_gap_mm = 0.0\nclearance_mm = 3.0",
            &["clearance_mm"],
        ),
    ];
    for (old, new, needles) in cases {
        std::fs::write(&path, prototype_with(old, new)).unwrap();
        let o = crate::common::covalid_in(&["modes", path.to_str().unwrap()], logs.path());
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{new}: {err}");
        for n in *needles {
            assert!(err.contains(n), "{new}: stderr does not name {n:?}: {err}");
        }
    }
}

/// The reach's disc search (a 5 deg grid, its local extremes refined) against a brute force
/// written here, the search it replaced: a 1 deg by theta_max / 40 grid, its single best point
/// refined by a compass search to 1e-10 rad. On every suite scenario and the test machines,
/// at the work plane and at the workspace's bottom, every limb's extremes agree to 1e-9 m
/// (the stroke check's tolerance, `reach::STROKE_TOLERANCE_M`: what the ranges are for).
#[test]
fn the_disc_search_finds_what_a_brute_force_finds() {
    use covalid_model::{
        Pose, inverse_position,
        reach::{STROKE_TOLERANCE_M, disc_ranges},
    };
    let brute = |machine: &covalid_model::machine::Machine, z_m: f64, theta_max: f64| {
        let d = |psi: f64, theta: f64| -> Vec<f64> {
            let pose = Pose {
                psi_rad: psi,
                theta_rad: theta.clamp(0.0, theta_max),
                z_m,
            };
            inverse_position(machine, &pose)
                .unwrap()
                .limbs
                .iter()
                .map(|l| l.actuated_m())
                .collect()
        };
        let n = machine.limbs.len();
        let mut out = Vec::new();
        for limb in 0..n {
            for sign in [-1.0, 1.0] {
                let mut best = (0.0, 0.0, -sign * f64::INFINITY);
                for it in 0..=40 {
                    let theta = theta_max * it as f64 / 40.0;
                    for ip in 0..360 {
                        let psi = (ip as f64).to_radians();
                        let v = d(psi, theta)[limb];
                        if sign * (v - best.2) > 0.0 {
                            best = (psi, theta, v);
                        }
                        if it == 0 {
                            break;
                        }
                    }
                }
                let mut step = 1f64.to_radians();
                while step > 1e-10 {
                    let mut moved = false;
                    for (dp, dt) in [(step, 0.0), (-step, 0.0), (0.0, step), (0.0, -step)] {
                        let (p, t) = (best.0 + dp, (best.1 + dt).clamp(0.0, theta_max));
                        let v = d(p, t)[limb];
                        if sign * (v - best.2) > 0.0 {
                            best = (p, t, v);
                            moved = true;
                        }
                    }
                    if !moved {
                        step /= 2.0;
                    }
                }
                out.push(best.2);
            }
        }
        out
    };
    let mut files: Vec<_> = std::fs::read_dir(root().join("scenarios"))
        .unwrap()
        .chain(std::fs::read_dir(root().join("harness/tests/data/machines")).unwrap())
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 12, "{files:?}");
    for file in files {
        let s = scenario::load_file(&file).unwrap();
        let w = s.workspace();
        let machine = &s.params.machine;
        for z in [w.h_max_m, w.h_max_m - w.stroke_m] {
            // A disc below the reachable workspace (a machine with strokes of its own) is
            // not searched by the rules either.
            let Ok(fast) = disc_ranges(machine, z, w.theta_max_rad) else {
                continue;
            };
            let slow = brute(machine, z, w.theta_max_rad);
            for (i, r) in fast.iter().enumerate() {
                for (k, got) in [r.min.d_m, r.max.d_m].into_iter().enumerate() {
                    let want = slow[2 * i + k];
                    assert!(
                        (got - want).abs() < STROKE_TOLERANCE_M,
                        "{}: z {z} limb {} {}: {got} against the brute force's {want}",
                        file.display(),
                        i + 1,
                        ["min", "max"][k]
                    );
                }
            }
        }
    }
}
