//! The gate in CI, as a CI server runs it: `covalid check` and `covalid run` at the binary.
//! The verification table with its four reference types, JUnit XML read back, golden values
//! that fail when edited and are rewritten by `--bless`, the exit-code contract (0 agreement,
//! 1 disagreement, 2 bad input, 3 internal failure), the refusal of settings the program
//! cannot survive, and a recording failure that does not hide the verdict.

use std::{
    path::{Path, PathBuf},
    process::{Command, Output, Stdio},
};

use crate::common::{covalid_in, root};

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A folder holding copies of the named suite scenarios and their golden files.
fn suite_copy(names: &[&str]) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("golden")).unwrap();
    for name in names {
        std::fs::copy(
            root().join("scenarios").join(format!("{name}.toml")),
            dir.path().join(format!("{name}.toml")),
        )
        .unwrap();
        std::fs::copy(
            root().join("scenarios/golden").join(format!("{name}.json")),
            dir.path().join("golden").join(format!("{name}.json")),
        )
        .unwrap();
    }
    dir
}

const ANALYTICAL: &str = "a3-analytical-soft-s-joints";

fn replace_in(path: &Path, old: &str, new: &str) {
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.contains(old), "{} has no {old:?}", path.display());
    std::fs::write(path, text.replacen(old, new, 1)).unwrap();
}

/// The whole suite: every row passes or is a known deviation (the paper's Fig. 8), exit 0;
/// the JSON carries all four reference types; the JUnit XML has one test case per row, the
/// known deviations skipped, and reads back with quick-junit's own reader.
#[test]
fn the_suite_passes_with_the_papers_rows_as_known_deviations() {
    let logs = tempfile::tempdir().unwrap();
    let junit = logs.path().join("report.xml");
    let o = covalid_in(
        &[
            "check",
            "scenarios",
            "--json",
            "--junit",
            junit.to_str().unwrap(),
        ],
        logs.path(),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(report["pass"], true);
    let rows: Vec<&serde_json::Value> = report["scenarios"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|s| s["rows"].as_array().unwrap())
        .collect();
    for kind in ["analytical", "external", "other-code", "non-regression"] {
        assert!(
            rows.iter().any(|r| r["reference_type"] == kind),
            "no {kind} row"
        );
    }
    let known: Vec<_> = rows
        .iter()
        .filter(|r| r["status"] == "known-deviation")
        .collect();
    // f1 and f2 ranges of the prototype and of the free-axis variant.
    assert_eq!(known.len(), 4, "{known:?}");
    assert!(known.iter().all(|r| r["reference_type"] == "external"
        && r["note"].as_str().unwrap().contains("known deviation")));
    assert_eq!(report["summary"]["fail"], 0);
    // Every scenario of the folder ran, each names its machine, and every machine of the
    // suite is there with its golden values and (for the analytical limits) its closed form.
    let files = std::fs::read_dir(root().join("scenarios"))
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "toml")
        })
        .count();
    let scenarios = report["scenarios"].as_array().unwrap();
    assert_eq!(scenarios.len(), files);
    assert!(files >= 12, "{files}");
    for s in scenarios {
        let name = s["scenario"].as_str().unwrap();
        assert!(s["error"].is_null(), "{name}: {}", s["error"]);
        assert!(s["machine"]["topology"].is_string(), "{name}");
        let kinds: Vec<&str> = s["rows"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r["reference_type"].as_str().unwrap())
            .collect();
        assert!(
            kinds.contains(&"non-regression"),
            "{name}: no golden values"
        );
        assert!(kinds.contains(&"other-code"), "{name}");
        if name.contains("analytical") {
            assert!(kinds.contains(&"analytical"), "{name}");
        }
    }
    for topology in ["3-RPS", "3-PRS", "2UPR-SPR"] {
        assert!(
            scenarios
                .iter()
                .any(|s| s["machine"]["topology"] == topology),
            "no {topology}"
        );
    }

    let xml = std::fs::read_to_string(&junit).unwrap();
    let back = quick_junit::Report::deserialize_from_str(&xml).unwrap();
    let cases: Vec<_> = back
        .test_suites
        .iter()
        .flat_map(|s| &s.test_cases)
        .collect();
    assert_eq!(cases.len(), rows.len());
    assert_eq!(back.failures, 0);
    let skipped = cases
        .iter()
        .filter(|c| matches!(c.status, quick_junit::TestCaseStatus::Skipped { .. }))
        .count();
    assert_eq!(skipped, known.len());
    assert_eq!(
        back.test_suites.len(),
        report["scenarios"].as_array().unwrap().len()
    );
    // The file is not replaced without --force.
    let o = covalid_in(
        &["check", "scenarios", "--junit", junit.to_str().unwrap()],
        logs.path(),
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--force"), "{}", stderr(&o));
}

/// A golden value edited by one part in a million fails the check with exit 1 and names the
/// row; `--bless` rewrites it, printing what moved, and the check passes again.
#[test]
fn an_edited_golden_value_fails_until_blessed() {
    let dir = suite_copy(&[ANALYTICAL]);
    let golden = dir.path().join("golden").join(format!("{ANALYTICAL}.json"));
    let mut g: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&golden).unwrap()).unwrap();
    let f4 = g["poses"][0]["fe_hz"][3].as_f64().unwrap();
    g["poses"][0]["fe_hz"][3] = serde_json::json!(f4 * (1.0 + 1e-6));
    std::fs::write(&golden, serde_json::to_string_pretty(&g).unwrap()).unwrap();
    let logs = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let o = covalid_in(&["check", d], logs.path());
    assert_eq!(o.status.code(), Some(1), "{}{}", stdout(&o), stderr(&o));
    let out = stdout(&o);
    let failing: Vec<&str> = out.lines().filter(|l| l.contains("FAIL")).collect();
    assert_eq!(failing.len(), 1, "{out}");
    assert!(
        failing[0].contains("FE frequencies (golden)") && failing[0].contains("value 4 moved"),
        "{}",
        failing[0]
    );

    let o = covalid_in(&["check", d, "--bless"], logs.path());
    assert_eq!(o.status.code(), Some(0), "{}{}", stdout(&o), stderr(&o));
    assert!(
        stdout(&o)
            .lines()
            .any(|l| l.starts_with("bless:") && l.contains("FE f4")),
        "{}",
        stdout(&o)
    );
    let o = covalid_in(&["check", d, "--bless"], logs.path());
    assert!(
        stdout(&o).contains("no golden value moved"),
        "{}",
        stdout(&o)
    );
    assert_eq!(
        covalid_in(&["check", d], logs.path()).status.code(),
        Some(0)
    );
}

/// The exit-code contract at the binary, for `run` and `check`: 0 agreement, 1 disagreement
/// (a tolerance no model meets), 2 bad input (the other scenarios of the folder still run), 3
/// an internal failure (here: the report cannot be written, stdout is a full device).
#[test]
fn exit_codes_of_run_and_check() {
    let logs = tempfile::tempdir().unwrap();
    let dir = suite_copy(&[ANALYTICAL]);
    let file = dir.path().join(format!("{ANALYTICAL}.toml"));
    let f = file.to_str().unwrap();
    let d = dir.path().to_str().unwrap();
    let code = |args: &[&str]| covalid_in(args, logs.path()).status.code();
    assert_eq!(code(&["run", f, "--no-rrd"]), Some(0));
    assert_eq!(code(&["check", d]), Some(0));

    // Disagreement: a tolerance of 1e-9 % the prototype's twin does not meet (its gaps are
    // 1e-4 %; the soft-joint scenario's platform modes agree to 1e-11 and would pass it).
    let other = suite_copy(&["a3-prototype"]);
    let proto = other.path().join("a3-prototype.toml");
    replace_in(&proto, "eigen_vs_fe_pct = 0.01", "eigen_vs_fe_pct = 1e-9");
    let o = covalid_in(&["run", proto.to_str().unwrap(), "--no-rrd"], logs.path());
    assert_eq!(o.status.code(), Some(1), "{}", stdout(&o));
    assert!(stdout(&o).contains("verdict: DISAGREEMENT"));
    assert_eq!(code(&["check", other.path().to_str().unwrap()]), Some(1));

    // Bad input: in `run`, and in one file of a folder whose others still run.
    std::fs::write(
        dir.path().join("broken.toml"),
        std::fs::read_to_string(root().join("scenarios/a3-prototype.toml"))
            .unwrap()
            .replace("youngs_modulus_gpa = 210.0", "youngs_modulus_gpa = 1e300"),
    )
    .unwrap();
    let broken = dir.path().join("broken.toml");
    let o = covalid_in(&["run", broken.to_str().unwrap(), "--no-rrd"], logs.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("limb.material.youngs_modulus_gpa (as limb 1 inherits it) = 1e300")
    );
    let o = covalid_in(&["check", d, "--json"], logs.path());
    assert_eq!(o.status.code(), Some(2));
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(report["summary"]["errors"], 1);
    assert!(report["summary"]["rows"].as_u64().unwrap() > 0);

    // Internal failure: the report cannot be written.
    std::fs::remove_file(&broken).unwrap();
    let full = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_covalid"))
            .args(args)
            .current_dir(root())
            .env("COVALID_LOGS_DIR", logs.path())
            .stdout(std::fs::File::create("/dev/full").unwrap())
            .stderr(Stdio::piped())
            .output()
            .unwrap()
    };
    for args in [
        vec!["run", f, "--no-rrd", "--json"],
        vec!["check", d, "--json"],
    ] {
        let o = full(&args);
        assert_eq!(o.status.code(), Some(3), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("internal error"), "{}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"));
    }
}

/// Settings the program cannot survive are refused before any work, with the field, the
/// value, the allowed range and why, and exit 2.
#[test]
fn settings_beyond_what_the_program_survives_are_refused() {
    let logs = tempfile::tempdir().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let prototype = std::fs::read_to_string(root().join("scenarios/a3-prototype.toml")).unwrap();
    let cases: [(&str, &str, &[&str]); 9] = [
        (
            "substeps = 32 ",
            "duration_s = 1e20\nsubsteps = 32 ",
            &[
                "twin.duration_s = 1e20",
                "at most 60",
                "a minute of simulated time",
            ],
        ),
        (
            "substeps = 32 ",
            "duration_s = 50.0\nsubsteps = 32 ",
            &[
                "twin.duration_s = 50",
                "units of rapier work",
                "at most 5e8",
            ],
        ),
        (
            "substeps = 32 ",
            "dt_s = 1e-12\nsubsteps = 32 ",
            &["twin.dt_s = 1e-12", "units of rapier work", "at most 5e8"],
        ),
        (
            "youngs_modulus_gpa = 210.0",
            "youngs_modulus_gpa = 1e300",
            &[
                "limb.material.youngs_modulus_gpa (as limb 1 inherits it) = 1e300",
                "at most 2000",
                "diamond",
            ],
        ),
        (
            "density_kg_per_m3 = 7850.0",
            "density_kg_per_m3 = 1e9",
            &[
                "limb.material.density_kg_per_m3 (as limb 1 inherits it) = 1e9",
                "osmium",
            ],
        ),
        (
            "segments_per_limb = 10",
            "segments_per_limb = 25",
            &[
                "twin.segments_per_limb = 25",
                "2 to 20",
                "4 times as many segments",
            ],
        ),
        (
            "impulse_speed_m_per_s = 1e-4",
            "impulse_speed_m_per_s = 1.0",
            &["twin.impulse_speed_m_per_s = 1", "linear"],
        ),
        (
            "length_mm = 1150.0",
            "length_mm = 1e12",
            &["limb.length_mm (as limb 1 inherits it) = 1e12", "100 m"],
        ),
        (
            "mass_kg = 157.4",
            "mass_kg = 1e30",
            &["platform.mass_kg = 1e30", "1000 t"],
        ),
    ];
    for (k, (old, new, needles)) in cases.iter().enumerate() {
        assert!(prototype.contains(old), "{old}");
        let path: PathBuf = dir.path().join(format!("case{k}.toml"));
        std::fs::write(&path, prototype.replacen(old, new, 1)).unwrap();
        let o = covalid_in(&["run", path.to_str().unwrap(), "--no-rrd"], logs.path());
        assert_eq!(o.status.code(), Some(2), "{new}: {}", stderr(&o));
        let err = stderr(&o);
        for n in *needles {
            assert!(err.contains(n), "{new}: {err:?} does not name {n:?}");
        }
        assert!(!err.contains("panicked"));
    }
}

/// A recording that cannot be made does not hide the verdict: it is printed first, the
/// failure follows on stderr, and the exit code says the flag could not be honoured (2).
#[test]
fn a_failed_recording_does_not_hide_the_verdict() {
    let logs = tempfile::tempdir().unwrap();
    let o = covalid_in(
        &[
            "run",
            &format!("scenarios/{ANALYTICAL}.toml"),
            "--connect",
            "rerun+http://127.0.0.1:1/proxy",
        ],
        logs.path(),
    );
    assert!(stdout(&o).contains("verdict: agreement"), "{}", stdout(&o));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--connect"), "{}", stderr(&o));
}

/// Each machine's analytical limit (the A3's S joints, the 3-PRS's and the 2UPR-SPR's platform
/// joints 1e4 times softer) in a folder of their own with their golden values: `check` exits
/// 0, every scenario names its machine, and its closed-form rows (the rigid platform on the
/// joints' springs) are there and pass, beside the twin's and the golden values'.
#[test]
fn every_machines_analytical_limit_passes() {
    let names = [
        ANALYTICAL,
        "z3-analytical-soft-joints",
        "exechon-analytical-soft-joints",
    ];
    let dir = suite_copy(&names);
    let logs = tempfile::tempdir().unwrap();
    let o = covalid_in(
        &["check", dir.path().to_str().unwrap(), "--json"],
        logs.path(),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let scenarios = report["scenarios"].as_array().unwrap();
    let topologies: Vec<&str> = scenarios
        .iter()
        .map(|s| s["machine"]["topology"].as_str().unwrap())
        .collect();
    assert_eq!(topologies, ["3-RPS", "2UPR-SPR", "3-PRS"]);
    for s in scenarios {
        let rows = s["rows"].as_array().unwrap();
        for kind in ["analytical", "other-code", "non-regression"] {
            let of_kind: Vec<_> = rows
                .iter()
                .filter(|r| r["reference_type"] == kind)
                .collect();
            assert!(!of_kind.is_empty(), "{}: no {kind} row", s["scenario"]);
            assert!(
                of_kind.iter().all(|r| r["status"] == "pass"),
                "{}: {of_kind:?}",
                s["scenario"]
            );
        }
    }
}
