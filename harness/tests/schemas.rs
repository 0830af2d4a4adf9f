//! JSON a CI can rely on: every `--json` output (and the golden files) has a JSON Schema,
//! derived from its report type and checked in under `docs/schemas/`; the checked-in schemas
//! match the types, and every output the binary writes validates against its schema
//! (draft 2020-12, the `jsonschema` crate), for the A3 and for the other machines of the suite
//! (the 3-PRS with its rails, the 2UPR-SPR with its U and R joints): every output carries
//! `schema_version` 3 and the `machine` it is about (its topology and each limb's joint
//! sequence). After a deliberate change of a report type,
//! `COVALID_UPDATE_SCHEMAS=1 cargo test -p covalid --test harness schemas::` rewrites the files.

use std::path::PathBuf;

use crate::common::{covalid_in, root};

fn schema_path(name: &str) -> PathBuf {
    root()
        .join("docs/schemas")
        .join(format!("{name}.schema.json"))
}

#[test]
fn checked_in_schemas_match_the_report_types() {
    let update = std::env::var_os("COVALID_UPDATE_SCHEMAS").is_some();
    let mut stale = Vec::new();
    for (name, schema) in covalid::report::schemas() {
        let text = serde_json::to_string_pretty(&schema).unwrap() + "\n";
        let path = schema_path(name);
        if update {
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            std::fs::write(&path, &text).unwrap();
        } else if std::fs::read_to_string(&path).ok().as_deref() != Some(text.as_str()) {
            stale.push(path.display().to_string());
        }
    }
    assert!(
        stale.is_empty(),
        "out of date (COVALID_UPDATE_SCHEMAS=1 cargo test -p covalid --test harness schemas:: rewrites \
         them): {stale:?}"
    );
}

fn validate(name: &str, instance: &serde_json::Value) {
    let schema: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(schema_path(name)).unwrap()).unwrap();
    let validator = jsonschema::draft202012::new(&schema).expect("the schema compiles");
    let errors: Vec<String> = validator
        .iter_errors(instance)
        .map(|e| format!("{e} at {}", e.instance_path()))
        .collect();
    assert!(errors.is_empty(), "{name}: {errors:#?}");
    assert_eq!(
        instance["schema_version"],
        covalid::report::SCHEMA_VERSION,
        "{name}"
    );
    assert_eq!(covalid::report::SCHEMA_VERSION, 3);
    // The machine: at the top, or per scenario of a check.
    let machines: Vec<&serde_json::Value> = if name == "check" {
        instance["scenarios"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| &s["machine"])
            .collect()
    } else {
        vec![&instance["machine"]]
    };
    assert!(!machines.is_empty(), "{name}");
    for m in machines {
        assert!(m["topology"].is_string(), "{name}: {m}");
        let limbs = m["limbs"].as_array().unwrap();
        assert!(!limbs.is_empty(), "{name}: {m}");
        for (i, l) in limbs.iter().enumerate() {
            assert_eq!(l["limb"], i + 1, "{name}: {m}");
            assert!(
                l["joints"].as_str().is_some_and(|j| j.len() >= 2),
                "{name}: {m}"
            );
        }
    }
}

/// The topology an output names.
fn topology(instance: &serde_json::Value) -> &str {
    instance["machine"]["topology"].as_str().unwrap()
}

fn json_of(args: &[&str]) -> serde_json::Value {
    let logs = tempfile::tempdir().unwrap();
    let o = covalid_in(args, logs.path());
    assert!(
        o.status.code() == Some(0),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{args:?}: {e}"))
}

#[test]
fn every_output_validates_against_its_schema() {
    let analytical = "scenarios/a3-analytical-soft-s-joints.toml";
    validate("modes", &json_of(&["modes", "--json", "--no-rrd"]));
    // Eigen-only, and with the impulse test (two modes keep it short).
    validate("run", &json_of(&["run", analytical, "--json", "--no-rrd"]));
    let dir = tempfile::tempdir().unwrap();
    let two = dir.path().join("two.toml");
    std::fs::write(
        &two,
        std::fs::read_to_string(root().join("scenarios/a3-prototype.toml"))
            .unwrap()
            .replace("modes = 6", "modes = 2"),
    )
    .unwrap();
    validate(
        "run",
        &json_of(&["run", two.to_str().unwrap(), "--json", "--no-rrd"]),
    );
    // A folder with the analytical scenario and its golden values.
    let folder = tempfile::tempdir().unwrap();
    std::fs::create_dir(folder.path().join("golden")).unwrap();
    for (from, to) in [
        (analytical, "a.toml"),
        (
            "scenarios/golden/a3-analytical-soft-s-joints.json",
            "golden/a.json",
        ),
    ] {
        std::fs::copy(root().join(from), folder.path().join(to)).unwrap();
    }
    validate(
        "check",
        &json_of(&["check", folder.path().to_str().unwrap(), "--json"]),
    );
    validate(
        "map",
        &json_of(&["map", "--grid", "5", "--no-files", "--json"]),
    );
    validate(
        "sweep",
        &json_of(&[
            "sweep",
            "--kind",
            "rb",
            "--rb-steps",
            "2",
            "--grid",
            "3",
            "--no-files",
            "--json",
        ]),
    );
    validate(
        "sensitivity",
        &json_of(&["sensitivity", "--json", "--parameter", "limb.section.h1_mm"]),
    );
    // A virtual hammer test at one pose, correlated and updated from.
    let test = tempfile::tempdir().unwrap();
    let (freqs, shapes) = crate::common::measure_into(test.path(), &["60,40,775"], &[]);
    let sensors = crate::common::SENSORS;
    let measured = [
        "--measured",
        &freqs,
        "--sensors",
        sensors,
        "--shapes",
        &shapes,
    ];
    validate(
        "correlate",
        &json_of(&[&["correlate", "--json", "--no-rrd"][..], &measured].concat()),
    );
    validate(
        "update",
        &json_of(&[&["update", "--json", "--no-rrd"][..], &measured].concat()),
    );
}

/// The outputs of the other machines validate too: `modes`, `run` (with the impulse test),
/// `sensitivity` and `map` of the 3-PRS and the 2UPR-SPR, `check` of their analytical limits,
/// and a virtual hammer test of the 2UPR-SPR correlated and updated from.
#[test]
fn the_other_machines_outputs_validate() {
    let dir = tempfile::tempdir().unwrap();
    for (file, expected) in [
        ("scenarios/z3-3prs.toml", "3-PRS"),
        ("scenarios/exechon-2upr-spr.toml", "2UPR-SPR"),
    ] {
        let modes = json_of(&["modes", file, "--json", "--no-rrd"]);
        validate("modes", &modes);
        assert_eq!(topology(&modes), expected);
        // The impulse test on two modes keeps it short.
        let two = dir.path().join(format!("{expected}-two.toml"));
        std::fs::write(
            &two,
            std::fs::read_to_string(root().join(file))
                .unwrap()
                .replace("modes = 6", "modes = 2"),
        )
        .unwrap();
        let run = json_of(&["run", two.to_str().unwrap(), "--json", "--no-rrd"]);
        validate("run", &run);
        assert_eq!(topology(&run), expected);
        // At home: the 2UPR-SPR's sensitivity fails at a tilt (tests/sensitivity.rs, FIXME).
        let sensitivity = json_of(&["sensitivity", file, "--json", "--pose", "0,0,775"]);
        validate("sensitivity", &sensitivity);
        // The committed files cannot be mapped (tests/map.rs, FIXME): a copy with a workspace
        // stroke, which the limbs' own strokes override.
        let text = std::fs::read_to_string(root().join(file)).unwrap();
        let old = text
            .lines()
            .find(|l| l.starts_with("theta_max_deg"))
            .unwrap()
            .to_string();
        let mappable = dir.path().join(format!("{expected}-map.toml"));
        std::fs::write(
            &mappable,
            text.replacen(&old, &format!("{old}\nstroke_mm = 200.0"), 1),
        )
        .unwrap();
        let map = json_of(&[
            "map",
            mappable.to_str().unwrap(),
            "--grid",
            "5",
            "--no-files",
            "--json",
        ]);
        validate("map", &map);
        assert_eq!(topology(&map), expected);
    }
    let folder = tempfile::tempdir().unwrap();
    std::fs::create_dir(folder.path().join("golden")).unwrap();
    for name in [
        "z3-analytical-soft-joints",
        "exechon-analytical-soft-joints",
    ] {
        for (from, to) in [
            (format!("scenarios/{name}.toml"), format!("{name}.toml")),
            (
                format!("scenarios/golden/{name}.json"),
                format!("golden/{name}.json"),
            ),
        ] {
            std::fs::copy(root().join(from), folder.path().join(to)).unwrap();
        }
    }
    let check = json_of(&["check", folder.path().to_str().unwrap(), "--json"]);
    validate("check", &check);
    let topologies: Vec<&str> = check["scenarios"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["machine"]["topology"].as_str().unwrap())
        .collect();
    assert_eq!(topologies, ["2UPR-SPR", "3-PRS"]);

    let test = tempfile::tempdir().unwrap();
    let at = |name: &str| test.path().join(name).display().to_string();
    let (freqs, shapes) = (at("f.csv"), at("s.csv"));
    let exechon = "scenarios/exechon-2upr-spr.toml";
    let sensors = "harness/tests/data/sensors/exechon-hammer-20.csv";
    let logs = tempfile::tempdir().unwrap();
    let o = covalid_in(
        &[
            "measure",
            exechon,
            "--pose",
            "0,25,775",
            "--sensors",
            sensors,
            "--out",
            &freqs,
            "--shapes-out",
            &shapes,
        ],
        logs.path(),
    );
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let measured = [
        "--measured",
        &freqs,
        "--sensors",
        sensors,
        "--shapes",
        &shapes,
    ];
    for command in ["correlate", "update"] {
        let out = json_of(&[&[command, exechon, "--json", "--no-rrd"][..], &measured].concat());
        validate(command, &out);
        assert_eq!(topology(&out), "2UPR-SPR");
    }
}

/// The committed golden files are golden files.
#[test]
fn golden_files_validate() {
    let schema: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(schema_path("golden")).unwrap()).unwrap();
    let validator = jsonschema::draft202012::new(&schema).unwrap();
    let mut count = 0;
    for entry in std::fs::read_dir(root().join("scenarios/golden")).unwrap() {
        let path = entry.unwrap().path();
        let value: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        let errors: Vec<String> = validator
            .iter_errors(&value)
            .map(|e| e.to_string())
            .collect();
        assert!(errors.is_empty(), "{}: {errors:?}", path.display());
        count += 1;
    }
    assert!(count >= 6);
}

/// The response's outputs validate too: `frf` with the twin and its hammer test (the
/// asymmetric A3, whose 150 mm spindle nose gives every entry a value), `map --frf`, and
/// `correlate --frf` of a virtual hammer test written by `measure --frf`.
#[test]
fn the_response_outputs_validate() {
    validate(
        "frf",
        &json_of(&[
            "frf",
            "scenarios/a3-prototype-asymmetric.toml",
            "--pose",
            "30,25,775",
            "--lines",
            "40",
            "--json",
        ]),
    );
    validate(
        "map-frf",
        &json_of(&["map", "--frf", "--grid", "3", "--no-files", "--json"]),
    );
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("hammer.unv");
    let path = file.display().to_string();
    let o = covalid_in(
        &["measure", "--frf", "--out", &path, "--pose", "0,40,775"],
        dir.path(),
    );
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    validate(
        "correlate-frf",
        &json_of(&["correlate", "--frf", &path, "--json"]),
    );
}
