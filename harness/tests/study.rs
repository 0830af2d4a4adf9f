//! `covalid study`: design studies as a user runs them. The example study writes every file
//! with units; a design the scenario validation refuses is a row with its reason; bad input
//! exits 2 naming the field; shards merged equal the unsharded run row for row (Saltelli
//! groups kept whole, the indices equal too); the merge refuses missing, duplicated and
//! foreign parts; at ranges of +-1 % the Sobol' first-order indices agree with what the
//! local Eq. 15 sensitivities predict for a linear model; and a real Slurm (when installed)
//! runs the example as a four-task job array.

use std::{
    io::Write as _,
    path::{Path, PathBuf},
    process::{Child, Command, Stdio},
    time::{Duration, Instant},
};

use crate::common::{covalid_in, root};

const EXAMPLE: &str = "scenarios/studies/a3-sections.toml";

/// pyarrow's view of a results file: rows, each column's unit, the study's hash, f1min and
/// the status.
const PYARROW_READ: &str = r#"
import json, sys
import pyarrow.parquet as pq
path = sys.argv[1]
t = pq.read_table(path)
kv = {k.decode(): v.decode() for k, v in (pq.read_metadata(path).metadata or {}).items()}
units = {f.name: (f.metadata or {}).get(b"unit", b"").decode() for f in t.schema}
print(json.dumps({
    "rows": t.num_rows,
    "units": units,
    "hash": kv.get("covalid.study_hash"),
    "f1min_hz": t.column("f1min_hz").to_pylist(),
    "status": t.column("status").to_pylist(),
}))
"#;

fn ok_json(args: &[&str], logs: &Path) -> serde_json::Value {
    let o = covalid_in(args, logs);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{args:?}: {e}"))
}

/// `covalid` with `args`, expecting exit 2; its stderr.
fn refused(args: &[&str], logs: &Path) -> String {
    let o = covalid_in(args, logs);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    err
}

/// A study file in `dir` from the example's text with `edits` (from, to) applied.
fn study_file(dir: &Path, name: &str, edits: &[(&str, &str)]) -> PathBuf {
    let mut text = std::fs::read_to_string(root().join(EXAMPLE)).unwrap();
    for (from, to) in edits {
        assert!(text.contains(from), "{from}");
        text = text.replace(from, to);
    }
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn validate_schema(name: &str, instance: &serde_json::Value) {
    let path = root().join(format!("docs/schemas/{name}.schema.json"));
    let schema: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let v = jsonschema::draft202012::new(&schema).expect("the schema compiles");
    let errors: Vec<String> = v.iter_errors(instance).map(|e| e.to_string()).collect();
    assert!(errors.is_empty(), "{name}: {errors:#?}");
}

/// The example: 32 Sobol' designs, every one computed, every file written, units in the
/// Parquet fields' metadata, the rows' values inside the laws' ranges, the summary valid
/// against its schema; a second run into the folder without --force is refused and leaves
/// the files as they were.
#[test]
fn example_study_writes_results_with_units() {
    let logs = tempfile::tempdir().unwrap();
    let out = logs.path().join("out");
    let r = ok_json(&["study", EXAMPLE, "--out", s(&out), "--json"], logs.path());
    validate_schema("study", &r);
    assert_eq!(r["designs"], 32);
    assert_eq!(r["ok"], 32, "{r:#}");
    assert!(r["designs_per_second"].as_f64().unwrap() > 0.0);
    let f1 = r["outputs"]
        .as_array()
        .unwrap()
        .iter()
        .find(|o| o["name"] == "f1min_hz")
        .unwrap();
    assert_eq!(f1["unit"], "Hz");
    // These designs' f1min lies between 44.8 and 67.9 Hz (measured; the prototype's is
    // 63.2 Hz); the band only guards against a unit slip (rad/s, kHz).
    let (lo, hi) = (f1["min"].as_f64().unwrap(), f1["max"].as_f64().unwrap());
    assert!(lo > 20.0 && hi < 150.0 && lo < hi, "{lo} {hi}");
    for f in r["files"].as_array().unwrap() {
        assert!(out.join(f.as_str().unwrap()).is_file(), "{f}");
    }
    for f in ["results.parquet", "results.csv", "study.json", "study.rrd"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    assert!(
        out.join("plots/f1min_hz-vs-limb-section-w1_mm.png")
            .is_file()
    );

    let file = covalid::study::results::read_parquet(&out.join("results.parquet")).unwrap();
    assert_eq!(file.rows.len(), 32);
    let unit = |name: &str| {
        file.schema
            .field_with_name(name)
            .unwrap()
            .metadata()
            .get("unit")
            .cloned()
            .unwrap()
    };
    assert_eq!(unit("limb.section.w1_mm"), "mm");
    assert_eq!(
        unit("limb.platform_joint.translational.short_axis.x_n_per_um"),
        "N/um"
    );
    assert_eq!(unit("f1min_hz"), "Hz");
    assert_eq!(unit("f1min_theta_x_deg"), "deg");
    assert_eq!(unit("reachable_share"), "1");
    assert_eq!(
        file.kv["covalid.study_hash"],
        r["study_hash"].as_str().unwrap()
    );
    for (k, row) in file.rows.iter().enumerate() {
        assert_eq!(row.index, k);
        assert!((205.0..=260.0).contains(&row.values[0]), "{row:?}");
        assert!((105.0..=150.0).contains(&row.values[1]), "{row:?}");
        assert!((15.0..=60.0).contains(&row.values[2]), "{row:?}");
        let share = row.outputs[3].unwrap();
        assert!((0.0..=1.0).contains(&share), "{row:?}");
    }
    // Another reader: pyarrow sees the same rows, units and hash.
    if crate::common::peer_present(
        "study::example_study_writes_results_with_units (pyarrow part)",
        "pyarrow",
        "pyarrow==26.0.1",
    ) {
        let py = crate::common::python_json(
            PYARROW_READ,
            &out.join("results.parquet"),
            "pyarrow reads results.parquet",
        );
        assert_eq!(py["rows"], 32);
        assert_eq!(py["units"]["limb.section.h1_mm"], "mm");
        assert_eq!(py["units"]["f1min_hz"], "Hz");
        assert_eq!(py["hash"], r["study_hash"]);
        let f1: Vec<f64> = file.rows.iter().map(|r| r.outputs[0].unwrap()).collect();
        assert_eq!(crate::common::floats(&py["f1min_hz"], "f1min_hz"), f1);
        assert_eq!(py["status"], serde_json::json!(vec!["ok"; 32]));
    }
    let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
    assert_eq!(csv.lines().count(), 33);
    assert!(csv.starts_with("index,limb.section.w1_mm,"), "{csv}");

    let before = std::fs::read(out.join("results.csv")).unwrap();
    let err = refused(&["study", EXAMPLE, "--out", s(&out)], logs.path());
    assert!(
        err.contains("already exists") && err.contains("--force"),
        "{err}"
    );
    assert_eq!(std::fs::read(out.join("results.csv")).unwrap(), before);
}

/// A w1 range reaching below the section's inner width (w2 = 200 mm) holds designs the
/// scenario validation refuses: each is a row, status refused, with the validation's reason
/// naming the field; the others are computed.
#[test]
fn refused_designs_are_rows_with_their_reason() {
    let logs = tempfile::tempdir().unwrap();
    let study = study_file(
        logs.path(),
        "narrow.toml",
        &[
            ("min = 205.0", "min = 150.0"),
            ("designs = 32", "designs = 8"),
            ("grid = 7", "grid = 3"),
        ],
    );
    let out = logs.path().join("out");
    let r = ok_json(
        &["study", s(&study), "--out", s(&out), "--json", "--no-rrd"],
        logs.path(),
    );
    let file = covalid::study::results::read_parquet(&out.join("results.parquet")).unwrap();
    let mut refused_rows = 0;
    for row in &file.rows {
        if row.values[0] <= 200.0 {
            refused_rows += 1;
            assert_eq!(row.status, covalid::study::Status::Refused, "{row:?}");
            assert!(row.reason.contains("w1_mm"), "{}", row.reason);
            assert!(row.outputs.iter().all(Option::is_none), "{row:?}");
        } else {
            assert_eq!(row.status, covalid::study::Status::Ok, "{row:?}");
        }
    }
    assert!(refused_rows > 0, "the range should hold refused designs");
    assert_eq!(r["refused"], refused_rows);
    assert_eq!(r["designs"], 8);
}

/// Bad input exits 2 and names the field, the value and what is allowed.
#[test]
fn bad_studies_are_refused_naming_the_field() {
    let logs = tempfile::tempdir().unwrap();
    let d = logs.path();
    let cases: Vec<(PathBuf, Vec<&str>, &[&str])> = vec![
        (
            study_file(
                d,
                "unknown-field.toml",
                &[(
                    "field = \"limb.section.h1_mm\"",
                    "field = \"limb.section.h9_mm\"",
                )],
            ),
            vec![],
            &["parameters[1].field", "limb.section.h9_mm", "not allowed"],
        ),
        (
            study_file(d, "range.toml", &[("max = 260.0", "max = 26000.0")]),
            vec![],
            &["parameters[0].max", "26000", "plausible range"],
        ),
        (
            study_file(d, "zero.toml", &[("designs = 32", "designs = 0")]),
            vec![],
            &["sampling.designs = 0", "not allowed"],
        ),
        (
            study_file(d, "key.toml", &[("seed = 1", "seed = 1\nsamples = 3")]),
            vec![],
            &["samples"],
        ),
        (
            study_file(
                d,
                "lhs.toml",
                &[("method = \"sobol\"", "method = \"lhs\"\nsensitivity = true")],
            ),
            vec![],
            &["sampling.sensitivity", "lhs"],
        ),
        (
            study_file(
                d,
                "method.toml",
                &[("method = \"sobol\"", "method = \"halton\"")],
            ),
            vec![],
            &["sampling.method = \"halton\"", "not allowed"],
        ),
        (
            root().join(EXAMPLE),
            vec!["--shard", "4", "--of", "4"],
            &["shard index 4 of 4", "0 to 3"],
        ),
        (
            root().join(EXAMPLE),
            vec!["--shard", "1", "--of", "4"],
            &["--out DIR is needed"],
        ),
    ];
    for (study, extra, words) in cases {
        let mut args = vec!["study", s(&study)];
        args.extend(extra);
        let err = refused(&args, d);
        for w in words {
            assert!(err.contains(w), "{study:?}: '{w}' not in: {err}");
        }
    }
}

/// A small study with Saltelli's design: 4 base points of 2 parameters (16 rows), reach
/// and f1min on a 3 x 3 plane.
fn small_saltelli(dir: &Path, name: &str, seed: u32) -> PathBuf {
    let seed_line = format!("seed = {seed}");
    study_file(
        dir,
        name,
        &[
            ("designs = 32", "designs = 4\nsensitivity = true"),
            ("seed = 1", seed_line.as_str()),
            ("grid = 7", "grid = 3"),
            (
                "[[parameters]]\nfield = \"limb.platform_joint.translational.short_axis.x_n_per_um\"\ndistribution = \"log-uniform\"     # a joint stiffness known to a factor\nmin = 15.0\nmax = 60.0\n",
                "",
            ),
        ],
    )
}

/// Shards 0 to 2 of 3 (by flags, by Slurm's variables and by Kubernetes' index), merged,
/// equal the unsharded run row for row: the same CSV to the byte, the same Parquet rows,
/// the same Sobol' indices (each shard holds whole Saltelli groups). A shard whose part
/// exists is skipped and its part kept.
#[test]
fn sharded_study_merges_to_the_unsharded_rows() {
    let logs = tempfile::tempdir().unwrap();
    let d = logs.path();
    let study = small_saltelli(d, "small.toml", 3);
    let whole = d.join("whole");
    let w = ok_json(
        &["study", s(&study), "--out", s(&whole), "--json", "--no-rrd"],
        d,
    );
    assert_eq!(w["designs"], 16);

    let shards = d.join("shards");
    let bin = env!("CARGO_BIN_EXE_covalid");
    let run = |envs: &[(&str, &str)], extra: &[&str]| {
        let mut c = Command::new(bin);
        c.args(["study", s(&study), "--out", s(&shards), "--json"])
            .args(extra)
            .current_dir(root())
            .env("COVALID_LOGS_DIR", d)
            .env_remove("SLURM_ARRAY_TASK_ID")
            .env_remove("SLURM_ARRAY_TASK_COUNT")
            .env_remove("JOB_COMPLETION_INDEX");
        for (k, v) in envs {
            c.env(k, v);
        }
        let o = c.output().unwrap();
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        validate_schema("study-shard", &r);
        r
    };
    let r0 = run(&[], &["--shard", "0", "--of", "3"]);
    let r1 = run(
        &[
            ("SLURM_ARRAY_TASK_ID", "1"),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
        ],
        &[],
    );
    let r2 = run(&[("JOB_COMPLETION_INDEX", "2")], &["--of", "3"]);
    // 4 groups of 4 rows in 3 shards: 1, 1 and 2 groups.
    assert_eq!(
        (r0["rows"].clone(), r1["rows"].clone(), r2["rows"].clone()),
        (
            serde_json::json!([0, 4]),
            serde_json::json!([4, 8]),
            serde_json::json!([8, 16])
        )
    );
    let part1 = shards.join("part-1-of-3.parquet");
    let before = std::fs::read(&part1).unwrap();
    let again = run(&[], &["--shard", "1", "--of", "3"]);
    assert_eq!(again["skipped"], true);
    assert_eq!(std::fs::read(&part1).unwrap(), before);

    let m = ok_json(&["study", "merge", s(&shards), "--json", "--no-rrd"], d);
    validate_schema("study", &m);
    assert_eq!(m["shards"], 3);
    assert_eq!(
        std::fs::read_to_string(whole.join("results.csv")).unwrap(),
        std::fs::read_to_string(shards.join("results.csv")).unwrap()
    );
    let a = covalid::study::results::read_parquet(&whole.join("results.parquet")).unwrap();
    let b = covalid::study::results::read_parquet(&shards.join("results.parquet")).unwrap();
    assert_eq!(a.rows, b.rows);
    assert_eq!(a.schema.fields(), b.schema.fields());
    for key in ["sobol", "outputs", "study_hash", "ok", "refused", "designs"] {
        assert_eq!(w[key], m[key], "{key}");
    }
    assert!(
        m["sobol"]["f1min_hz"]["limb.section.w1_mm"]["first"].is_array(),
        "{m:#}"
    );
}

/// The merge refuses a folder with a part missing, a part twice, or a part of another
/// study (another seed), exit 2, naming the file; the parts are left as they were.
#[test]
fn merge_refuses_missing_duplicated_and_foreign_parts() {
    let logs = tempfile::tempdir().unwrap();
    let d = logs.path();
    let study = small_saltelli(d, "small.toml", 3);
    let other = small_saltelli(d, "other.toml", 4);
    let shards = d.join("shards");
    let foreign = d.join("foreign");
    for i in 0..2 {
        let i = i.to_string();
        for (st, dir) in [(&study, &shards), (&other, &foreign)] {
            ok_json(
                &[
                    "study",
                    s(st),
                    "--out",
                    s(dir),
                    "--shard",
                    &i,
                    "--of",
                    "2",
                    "--json",
                ],
                d,
            );
        }
    }
    let part = |dir: &Path, i: usize| dir.join(format!("part-{i}-of-2.parquet"));
    let kept = std::fs::read(part(&shards, 0)).unwrap();

    std::fs::rename(part(&shards, 1), d.join("aside.parquet")).unwrap();
    let err = refused(&["study", "merge", s(&shards)], d);
    assert!(
        err.contains("missing") && err.contains("part-1-of-2.parquet"),
        "{err}"
    );

    std::fs::copy(part(&shards, 0), shards.join("part-01-of-2.parquet")).unwrap();
    std::fs::copy(d.join("aside.parquet"), part(&shards, 1)).unwrap();
    let err = refused(&["study", "merge", s(&shards)], d);
    assert!(err.contains("twice"), "{err}");
    std::fs::remove_file(shards.join("part-01-of-2.parquet")).unwrap();

    std::fs::copy(part(&foreign, 1), part(&shards, 1)).unwrap();
    let err = refused(&["study", "merge", s(&shards)], d);
    assert!(
        err.contains("another study") && err.contains("part-1-of-2.parquet"),
        "{err}"
    );

    assert_eq!(std::fs::read(part(&shards, 0)).unwrap(), kept);
    assert!(!shards.join("results.parquet").exists());
    std::fs::copy(d.join("aside.parquet"), part(&shards, 1)).unwrap();
    ok_json(&["study", "merge", s(&shards), "--json", "--no-rrd"], d);
}

/// At ranges of +-1 % the model is linear in its parameters to about 1 % of its change
/// (the second-order terms are some (0.01)^2 of the value), so a variance-based first-order
/// index must be what the local slopes give: with g_i = df/dv_i (Eq. 15, `covalid
/// sensitivity`) and sigma_i = the uniform law's std, (max - min) / sqrt(12),
/// S_i = (g_i sigma_i)^2 / sum_j (g_j sigma_j)^2, and ST_i = S_i.
///
/// 256 base points of 3 parameters (1280 eigen-solutions at one pose). Measured here: every
/// index within 0.0052 of its prediction. The tolerance, 0.03 absolute, is six times that,
/// and still fails a slope 7 % off for either leading parameter (0.49 of the variance each:
/// a slope 1.07 times the true one moves its predicted index by 0.034); the bootstrap
/// interval of every index must also hold the predicted value.
#[test]
fn sobol_indices_agree_with_local_sensitivities_at_small_ranges() {
    let logs = tempfile::tempdir().unwrap();
    let d = logs.path();
    let params = [
        (
            "limb.platform_joint.translational.short_axis.x_n_per_um",
            31.4,
        ),
        ("limb.base_joint.rotational.x_nm_per_urad", 22.9),
        ("limb.base_joint.translational.x_n_per_um", 380.0),
    ];
    let pose = "30,25,775";
    let mut text = String::from(
        "name = \"local\"\nscenario = \"a3-prototype\"\n\n[sampling]\nmethod = \"saltelli\"\n\
         designs = 256\nseed = 7\n\n[outputs.frequencies]\nposes = [[30.0, 25.0, 775.0]]\n\
         modes = 1\n",
    );
    for (field, v) in params {
        text.push_str(&format!(
            "\n[[parameters]]\nfield = \"{field}\"\nmin = {}\nmax = {}\n",
            0.99 * v,
            1.01 * v
        ));
    }
    let study = d.join("local.toml");
    std::fs::write(&study, text).unwrap();
    let r = ok_json(
        &[
            "study",
            s(&study),
            "--out",
            s(&d.join("out")),
            "--json",
            "--no-rrd",
        ],
        d,
    );
    assert_eq!(r["ok"], 256 * 5);

    let mut args = vec!["sensitivity", "--pose", pose, "--modes", "1", "--json"];
    for (field, _) in params {
        args.extend(["--parameter", field]);
    }
    let local = ok_json(&args, d);
    let slopes: Vec<(String, f64)> = local["poses"][0]["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            (
                p["field"].as_str().unwrap().to_string(),
                p["dfreq_per_unit"][0].as_f64().unwrap(),
            )
        })
        .collect();
    let var: Vec<(String, f64)> = params
        .iter()
        .map(|(field, v)| {
            let g = slopes.iter().find(|(f, _)| f == field).unwrap().1;
            let sigma = 0.02 * v / 12f64.sqrt();
            (field.to_string(), (g * sigma).powi(2))
        })
        .collect();
    let total: f64 = var.iter().map(|v| v.1).sum();
    let sobol = &r["sobol"]["pose1_f1_hz"];
    let mut report = String::new();
    for (field, v) in &var {
        let predicted = v / total;
        let ix = &sobol[field.as_str()];
        let first: Vec<f64> = (0..3).map(|k| ix["first"][k].as_f64().unwrap()).collect();
        let tot: Vec<f64> = (0..3).map(|k| ix["total"][k].as_f64().unwrap()).collect();
        report.push_str(&format!(
            "{field}: predicted {predicted:.4}, S {:.4} [{:.4}, {:.4}], ST {:.4} [{:.4}, {:.4}]\n",
            first[0], first[1], first[2], tot[0], tot[1], tot[2]
        ));
        assert!((first[0] - predicted).abs() < 0.03, "{report}");
        assert!((tot[0] - predicted).abs() < 0.03, "{report}");
        assert!(first[1] <= predicted && predicted <= first[2], "{report}");
        assert!(tot[1] <= predicted && predicted <= tot[2], "{report}");
    }
    let _ = std::io::stderr()
        .write_all(format!("\nSobol' against Eq. 15 at +-1 %:\n{report}").as_bytes());
}

/// At the nominal design (a one-level grid sits at the middle of a range centred on the
/// scenario's value, so the design is the scenario itself) every output equals what its own
/// command gives: f1min and its place (`map`), the peak compliance (`map --frf`), f_k at a
/// pose (`modes`) and a_lim,min (`lobes`). The study calls the same library functions, so
/// the values agree to the commands' printed digits: 1e-9 relative, and the lobes' 1e-3 mm
/// rounding.
#[test]
fn outputs_at_the_nominal_design_equal_their_commands() {
    let logs = tempfile::tempdir().unwrap();
    let d = logs.path();
    let text = "name = \"nominal\"\nscenario = \"a3-prototype\"\n[sampling]\nmethod = \"grid\"\n\
        levels = 1\n[[parameters]]\nfield = \"limb.section.w1_mm\"\nmin = 200.0\nmax = 240.0\n\
        [outputs]\nf1min = true\npeak_compliance = true\n[outputs.work_plane]\ngrid = 5\n\
        [outputs.frequencies]\nposes = [[30.0, 25.0, 775.0]]\nmodes = 3\n[outputs.chatter]\n\
        pose = [0.0, 0.0, 775.0]\nteeth = 4\ndiameter_mm = 20.0\nkt_n_per_mm2 = 796.0\n\
        kr = 0.212\nimmersion_deg = [90.0, 180.0]\n";
    let study = d.join("nominal.toml");
    std::fs::write(&study, text).unwrap();
    let out = d.join("out");
    let r = ok_json(
        &["study", s(&study), "--out", s(&out), "--json", "--no-rrd"],
        d,
    );
    assert_eq!(
        (r["designs"].clone(), r["ok"].clone()),
        (serde_json::json!(1), serde_json::json!(1)),
        "{r:#}"
    );
    let file = covalid::study::results::read_parquet(&out.join("results.parquet")).unwrap();
    let row = &file.rows[0];
    assert_eq!(row.values, vec![220.0]);
    let names: Vec<String> = file
        .schema
        .fields()
        .iter()
        .map(|f| f.name().clone())
        .collect();
    let get = |name: &str| {
        let k = names.iter().position(|n| n == name).unwrap() - 2;
        row.outputs[k].unwrap()
    };
    let close = |a: f64, b: f64, what: &str| {
        assert!(
            (a - b).abs() <= 1e-9 * b.abs(),
            "{what}: study {a}, command {b}"
        );
    };

    let map = ok_json(
        &["map", "--grid", "5", "--modes", "1", "--no-files", "--json"],
        d,
    );
    let e = &map["extremes"][0];
    close(get("f1min_hz"), e["min_hz"].as_f64().unwrap(), "f1min");
    assert_eq!(
        get("f1min_theta_x_deg"),
        e["min_at"]["theta_x_deg"].as_f64().unwrap()
    );
    assert_eq!(
        get("f1min_theta_y_deg"),
        e["min_at"]["theta_y_deg"].as_f64().unwrap()
    );

    let frf = ok_json(&["map", "--frf", "--grid", "5", "--no-files", "--json"], d);
    let peak = frf["points"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|p| crate::common::floats(&p["peak_m_per_n"], "peak"))
        .fold(0.0f64, f64::max);
    close(get("peak_compliance_m_per_n"), peak, "peak compliance");

    let modes = ok_json(
        &[
            "modes",
            "--pose",
            "30,25,775",
            "--modes",
            "3",
            "--json",
            "--no-rrd",
        ],
        d,
    );
    for k in 1..=3 {
        close(
            get(&format!("pose1_f{k}_hz")),
            modes["frequencies_hz"][k - 1].as_f64().unwrap(),
            &format!("f{k}"),
        );
    }

    let lobes = ok_json(
        &[
            "lobes",
            "--teeth",
            "4",
            "--diameter-mm",
            "20",
            "--kt-n-per-mm2",
            "796",
            "--kr",
            "0.212",
            "--immersion",
            "90,180",
            "--json",
        ],
        d,
    );
    let a = get("a_lim_min_mm");
    let b = lobes["a_lim_min_mm"].as_f64().unwrap();
    assert!(
        (a - b).abs() <= 1e-3,
        "a_lim,min: study {a} mm, lobes {b} mm"
    );
}

/// A daemon of the test's own Slurm, stopped (by its own process) when dropped.
struct Daemon(Child);

impl Drop for Daemon {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn which(program: &str) -> Option<PathBuf> {
    ["/usr/sbin", "/usr/bin", "/usr/local/sbin", "/usr/local/bin"]
        .iter()
        .map(|d| Path::new(d).join(program))
        .find(|p| p.is_file())
}

/// The example study as a four-task Slurm job array (`scenarios/studies/slurm-array.sh`,
/// `sbatch --array=0-3`) on a Slurm of the test's own, configured on localhost in a temporary
/// folder (slurmctld and slurmd as this user, auth/none, no munge: Debian's slurm-wlm 22.05),
/// then merged: the same rows as the example run unsharded. Skipped, with a SKIPPED line, when
/// Slurm is not installed, unless COVALID_REQUIRE_SLURM=1.
#[test]
fn slurm_job_array_runs_the_example_in_four_shards() {
    let tools: Vec<Option<PathBuf>> = ["slurmctld", "slurmd", "sbatch", "squeue", "sinfo"]
        .iter()
        .map(|t| which(t))
        .collect();
    let root_user = Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0");
    if tools.iter().any(Option::is_none) || !root_user {
        let why = if root_user {
            "Slurm is not installed (apt-get install slurm-wlm)"
        } else {
            "slurmd must run as root to start jobs"
        };
        if std::env::var("COVALID_REQUIRE_SLURM").as_deref() == Ok("1") {
            panic!("{why}; COVALID_REQUIRE_SLURM=1 requires it");
        }
        let _ = std::io::stderr().write_all(
            format!(
                "\nSKIPPED study::slurm_job_array_runs_the_example_in_four_shards: it checked \
                 nothing: {why} (COVALID_REQUIRE_SLURM=1 makes this a failure)\n"
            )
            .as_bytes(),
        );
        return;
    }
    let [ctld, slurmd, sbatch, squeue, sinfo] = [0, 1, 2, 3, 4].map(|i| tools[i].clone().unwrap());
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    for sub in ["state", "spool", "out"] {
        std::fs::create_dir_all(t.join(sub)).unwrap();
    }
    // Ports of this run's own (two tests at once, or a Slurm already on 6817, do not meet).
    let port = 20000 + (std::process::id() % 20000) as u16;
    let conf = t.join("slurm.conf");
    let p = |s: &str| t.join(s).display().to_string();
    std::fs::write(
        &conf,
        format!(
            "ClusterName=covalid\nSlurmctldHost=localhost\nAuthType=auth/none\nCredType=cred/none\n\
             SlurmUser=root\nSlurmdUser=root\nSlurmctldPort={port}\nSlurmdPort={}\n\
             StateSaveLocation={}\nSlurmdSpoolDir={}\nSlurmctldPidFile={}\nSlurmdPidFile={}\n\
             ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\n\
             JobAcctGatherType=jobacct_gather/none\nSelectType=select/cons_tres\n\
             SelectTypeParameters=CR_Core\nReturnToService=2\nMpiDefault=none\n\
             SwitchType=switch/none\nJobCompType=jobcomp/none\n\
             AccountingStorageType=accounting_storage/none\nSlurmctldLogFile={}\n\
             SlurmdLogFile={}\nNodeName=localhost CPUs=2 State=UNKNOWN\n\
             PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP\n",
            port + 1,
            p("state"),
            p("spool"),
            p("slurmctld.pid"),
            p("slurmd.pid"),
            p("slurmctld.log"),
            p("slurmd.log"),
        ),
    )
    .unwrap();
    let daemon = |bin: &Path, args: &[&str]| {
        Daemon(
            Command::new(bin)
                .args(args)
                .arg("-f")
                .arg(&conf)
                .env("SLURM_CONF", &conf)
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn()
                .unwrap(),
        )
    };
    let _ctld = daemon(&ctld, &["-D", "-i"]);
    let _d = daemon(&slurmd, &["-D"]);
    let logs = || {
        format!(
            "slurmctld.log:\n{}\nslurmd.log:\n{}",
            std::fs::read_to_string(t.join("slurmctld.log")).unwrap_or_default(),
            std::fs::read_to_string(t.join("slurmd.log")).unwrap_or_default()
        )
    };
    let slurm = |bin: &Path, args: &[&str]| {
        Command::new(bin)
            .args(args)
            .env("SLURM_CONF", &conf)
            .current_dir(root())
            .output()
            .unwrap()
    };
    let start = Instant::now();
    // Up within 30 s: here both daemons answer in about 2 s.
    loop {
        let o = slurm(&sinfo, &["-h", "-o", "%T"]);
        if String::from_utf8_lossy(&o.stdout).trim() == "idle" {
            break;
        }
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "Slurm did not come up:\n{}",
            logs()
        );
        std::thread::sleep(Duration::from_millis(300));
    }
    let out = t.join("shards");
    let o = slurm(
        &sbatch,
        &[
            "--parsable",
            "--array=0-3",
            "--cpus-per-task=1",
            &format!("--output={}/slurm-%a.out", p("out")),
            &format!("--export=ALL,COVALID={}", env!("CARGO_BIN_EXE_covalid")),
            "scenarios/studies/slurm-array.sh",
            EXAMPLE,
            s(&out),
        ],
    );
    assert!(
        o.status.success(),
        "sbatch: {}\n{}",
        String::from_utf8_lossy(&o.stderr),
        logs()
    );
    let job = String::from_utf8_lossy(&o.stdout).trim().to_string();
    // Four tasks of 8 designs, two at a time on 2 CPUs: seconds each (dev build).
    let start = Instant::now();
    loop {
        let q = slurm(&squeue, &["-h", "-j", &job]);
        if q.status.success() && String::from_utf8_lossy(&q.stdout).trim().is_empty() {
            break;
        }
        assert!(
            start.elapsed() < Duration::from_secs(300),
            "the array did not finish:\n{}",
            logs()
        );
        std::thread::sleep(Duration::from_millis(500));
    }
    let task_logs = || {
        (0..4)
            .map(|i| {
                std::fs::read_to_string(t.join(format!("out/slurm-{i}.out"))).unwrap_or_default()
            })
            .collect::<Vec<_>>()
            .join("\n")
    };
    for i in 0..4 {
        assert!(
            out.join(format!("part-{i}-of-4.parquet")).is_file(),
            "task {i}: {}\n{}",
            task_logs(),
            logs()
        );
    }
    let m = ok_json(&["study", "merge", s(&out), "--json", "--no-rrd"], t);
    assert_eq!(
        (m["designs"].clone(), m["shards"].clone()),
        (serde_json::json!(32), serde_json::json!(4))
    );
    let whole = t.join("whole");
    ok_json(
        &["study", EXAMPLE, "--out", s(&whole), "--json", "--no-rrd"],
        t,
    );
    assert_eq!(
        std::fs::read_to_string(whole.join("results.csv")).unwrap(),
        std::fs::read_to_string(out.join("results.csv")).unwrap()
    );
    let _ = std::io::stderr().write_all(
        format!(
            "\nstudy::slurm: job {job}, four tasks finished and merged in {:.1} s\n",
            start.elapsed().as_secs_f64()
        )
        .as_bytes(),
    );
}
