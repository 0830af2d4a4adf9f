//! The committed scenario files: the built-in default is the committed prototype, and the
//! free-R-axis variant differs from it only where it says.

use std::path::Path;

use covalid::scenario::{self, Source};

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
}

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
