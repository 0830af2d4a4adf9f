//! The committed scenario files: the built-in default is the committed prototype, and the
//! free-R-axis variant differs from it only where it says. The `[reach]` table: optional,
//! its defaults the model's, bad values refused with exit code 2.

mod common;

use common::root;
use covalid::scenario::{self, Source};
use covalid_model::reach::{ReachRules, StrokeRule};

#[test]
fn built_in_default_is_the_committed_prototype() {
    let built_in = scenario::load("a3-prototype").unwrap();
    assert_eq!(built_in.source, Source::BuiltIn("a3-prototype"));
    let file = scenario::load_file(&root().join("scenarios/a3-prototype.toml")).unwrap();
    assert_eq!(built_in.params, file.params);
    assert_eq!(built_in.poses, file.poses);
    assert_eq!(built_in.params, covalid_model::A3Params::prototype());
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
    let flag = |t: &mut toml::Table| {
        t["r_joint"]
            .as_table_mut()
            .unwrap()
            .remove("free_about_revolute_axis")
    };
    assert_eq!(flag(&mut base).and_then(|v| v.as_bool()), Some(false));
    assert_eq!(flag(&mut free).and_then(|v| v.as_bool()), Some(true));
    assert_eq!(base, free);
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
    assert!(count >= 2, "found {count} scenarios");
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
    let range = s.reach_checker().unwrap().stroke_range();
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
                ("geometry.stroke_mm", "650")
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
                "limb_length_mm = 1150",
            ],
        ),
        (
            "r_joint_clearance_mm = 125.0",
            "r_joint_clearance_mm = -1.0",
            &["reach.r_joint_clearance_mm", "-1", "from 0"],
        ),
        (
            "platform_thickness_mm = 102.0",
            "platform_thickness_mm = 0.0",
            &["reach.platform_thickness_mm", "> 0"],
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
        let o = common::covalid_in(&["modes", path.to_str().unwrap()], logs.path());
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{new}: {err}");
        for n in *needles {
            assert!(err.contains(n), "{new}: stderr does not name {n:?}: {err}");
        }
    }
}
