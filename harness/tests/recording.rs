//! Recordings as a user opens them: written by the CLI, read back through rerun's own reader
//! (`ChunkStore::from_rrd_reader`), with the expected entities and row counts; never replacing
//! a file without --force. Everything goes to a temporary folder.

use std::{collections::BTreeMap, path::Path};

use crate::common::{covalid_in as covalid, root};
use covalid::record::sdk as rerun;
use re_chunk_store::{ChunkStore, ChunkStoreConfig};

/// Rows per entity path of the recording's data store (the blueprint store left out).
fn rows_per_entity(path: &Path) -> BTreeMap<String, usize> {
    let mut file = std::fs::File::open(path).unwrap();
    let stores = ChunkStore::from_rrd_reader(&ChunkStoreConfig::ALL_DISABLED, &mut file).unwrap();
    let mut rows = BTreeMap::new();
    for (id, store) in &stores {
        if id.kind() != rerun::StoreKind::Recording {
            continue;
        }
        for chunk in store.iter_physical_chunks() {
            *rows.entry(chunk.entity_path().to_string()).or_insert(0) += chunk.num_rows();
        }
    }
    rows
}

#[test]
fn run_records_both_models_and_the_verdict() {
    let dir = tempfile::tempdir().unwrap();
    // Two modes keep the recording small.
    let text = std::fs::read_to_string(root().join("scenarios/a3-prototype.toml"))
        .unwrap()
        .replace("modes = 6", "modes = 2");
    let scenario = dir.path().join("two-modes.toml");
    std::fs::write(&scenario, text).unwrap();
    let rrd = dir.path().join("run.rrd");
    let o = covalid(
        &[
            "run",
            scenario.to_str().unwrap(),
            "--rrd",
            rrd.to_str().unwrap(),
            "--json",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let time = &report["twin"]["time_domain"];
    let expected_samples = (time["duration_s"].as_f64().unwrap()
        * time["sample_rate_hz"].as_f64().unwrap())
    .round() as usize;
    let rows = rows_per_entity(&rrd);
    for entity in [
        "/mechanism/base",
        "/mechanism/joint_axes",
        "/mechanism/limbs",
        "/mechanism/platform_joints",
        "/mechanism/platform",
        "/fe/modes/mode1/info",
        "/fe/modes/mode2/platform",
        "/twin/info",
        "/twin/spectrum/mode2",
        "/twin/spectrum/mode1/fe_mode",
        "/twin/spectrum/mode1/picked_peak",
        "/twin/modal/mode1",
        "/verdict",
        "/metadata/scenario",
        "/metadata/version",
    ] {
        assert!(
            rows.contains_key(entity),
            "{entity} missing; have {:?}",
            rows.keys()
        );
    }
    // The mode animation: one row per phase step.
    assert_eq!(rows["/fe/modes/mode1/limbs"], covalid::record::MODE_PHASES);
    // Every sampled channel: one row per sample, duration x sample rate (1 of rounding).
    let samples = rows["/twin/channels/platform/vx"];
    assert!(
        samples.abs_diff(expected_samples) <= 1,
        "{samples} samples, expected {expected_samples}"
    );
    for c in [
        "channels/platform/wz",
        "channels/limb3/tip/vz",
        "modal/mode2",
    ] {
        assert_eq!(rows[&format!("/twin/{c}")], samples);
    }
    // The twin's motion, decimated to about TWIN_FRAMES frames.
    let frames = rows["/twin/bodies"];
    assert!(
        (covalid::record::TWIN_FRAMES / 2..=2 * covalid::record::TWIN_FRAMES).contains(&frames),
        "{frames}"
    );

    // The same path again without --force is refused, and the file is kept.
    let before = std::fs::metadata(&rrd).unwrap().len();
    let o = covalid(&["modes", "--rrd", rrd.to_str().unwrap()], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--force"));
    assert_eq!(std::fs::metadata(&rrd).unwrap().len(), before);
}

#[test]
fn default_names_never_collide_and_modes_records_too() {
    let dir = tempfile::tempdir().unwrap();
    for _ in 0..2 {
        let o = covalid(&["modes", "--pose", "0,10,775"], dir.path());
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let first = dir.path().join("a3-prototype-psi0-theta10-z775.rrd");
    let second = dir.path().join("a3-prototype-psi0-theta10-z775-2.rrd");
    assert!(first.is_file() && second.is_file());
    let rows = rows_per_entity(&first);
    assert!(
        rows.contains_key("/fe/modes/mode6/platform"),
        "{:?}",
        rows.keys()
    );
    assert!(!rows.keys().any(|k| k.starts_with("/twin")));
    let o = covalid(&["modes", "--no-rrd", "--pose", "0,10,775"], dir.path());
    assert!(o.status.success());
    assert!(
        !dir.path()
            .join("a3-prototype-psi0-theta10-z775-3.rrd")
            .exists()
    );
}

/// `correlate` and `update` record what they print: per pose the MAC and autoMAC images, the
/// frequencies and residuals one row per measured mode, the parameter changes, the summary.
#[test]
fn correlate_and_update_record_their_tables() {
    let dir = tempfile::tempdir().unwrap();
    let at = |name: &str| dir.path().join(name).display().to_string();
    let (freqs, shapes) =
        crate::common::measure_into(dir.path(), &["0,0,775", "60,40,775"], &["--modes", "4"]);
    let sensors = crate::common::SENSORS;
    let measured = [
        "--measured",
        &freqs,
        "--sensors",
        sensors,
        "--shapes",
        &shapes,
    ];
    let (correlate_rrd, update_rrd) = (at("correlate.rrd"), at("update.rrd"));
    for (command, rrd) in [("correlate", &correlate_rrd), ("update", &update_rrd)] {
        let args = [&[command, "--rrd", rrd.as_str()][..], &measured].concat();
        let o = covalid(&args, dir.path());
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let rows = rows_per_entity(Path::new(&correlate_rrd));
    for pose in 1..=2 {
        for what in ["mac", "automac"] {
            let entity = format!("/correlate/pose{pose}/{what}");
            assert!(rows.contains_key(&entity), "{entity} missing: {rows:?}");
        }
    }
    // Eight measured modes (two poses, four each): one row each, plus the static style row.
    for entity in [
        "/correlate/frequencies/measured_hz",
        "/correlate/frequencies/fe_hz",
    ] {
        assert_eq!(rows.get(entity), Some(&9), "{entity}: {rows:?}");
    }
    assert!(rows.contains_key("/summary"));
    let rows = rows_per_entity(Path::new(&update_rrd));
    for entity in [
        "/update/frequencies/measured_hz",
        "/update/frequencies/before_hz",
        "/update/frequencies/after_hz",
        "/update/normalised_residual/before",
        "/update/normalised_residual/after",
    ] {
        assert_eq!(rows.get(entity), Some(&9), "{entity}: {rows:?}");
    }
    assert!(rows.contains_key("/update/parameters") && rows.contains_key("/summary"));
}

/// The mechanism as the machine has it: the 3-PRS's recording (`covalid modes`) draws its
/// rails and carriages beside the limbs, the platform joints and the joint axes, and its
/// modes; the A3's, a machine without rails, has none.
#[test]
fn a_rail_machine_records_its_rails_and_carriages() {
    let dir = tempfile::tempdir().unwrap();
    let record = |scenario: &str, name: &str| {
        let rrd = dir.path().join(name);
        let o = covalid(
            &["modes", scenario, "--rrd", rrd.to_str().unwrap()],
            dir.path(),
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        rows_per_entity(&rrd)
    };
    let z3 = record("scenarios/z3-3prs.toml", "z3.rrd");
    for entity in [
        "/mechanism/base",
        "/mechanism/joint_axes",
        "/mechanism/limbs",
        "/mechanism/rails",
        "/mechanism/carriages",
        "/mechanism/platform_joints",
        "/mechanism/platform",
        "/fe/modes/mode6/platform",
        "/metadata/scenario",
    ] {
        assert!(
            z3.contains_key(entity),
            "{entity} missing; have {:?}",
            z3.keys()
        );
    }
    let a3 = record("scenarios/a3-prototype.toml", "a3.rrd");
    assert!(a3.contains_key("/mechanism/limbs"));
    assert!(
        !a3.contains_key("/mechanism/rails") && !a3.contains_key("/mechanism/carriages"),
        "{:?}",
        a3.keys()
    );
}

/// Every markdown table of `text`: its rows have as many cells as its header, and its second
/// line is the separator (a row with a cell too many or too few is drawn wrong or not at all).
fn assert_tables_well_formed(text: &str) -> usize {
    let cells = |line: &str| line.trim().trim_matches('|').split('|').count();
    let mut tables = 0;
    let lines: Vec<&str> = text.lines().collect();
    let mut k = 0;
    while k < lines.len() {
        if !lines[k].starts_with('|') {
            k += 1;
            continue;
        }
        let header = cells(lines[k]);
        let separator = lines.get(k + 1).copied().unwrap_or("");
        assert!(
            separator.starts_with('|')
                && separator.trim().trim_matches('|').split('|').all(|c| c
                    .trim()
                    .trim_matches(':')
                    .chars()
                    .all(|ch| ch == '-')),
            "line {}: no separator under the header: {separator:?}",
            k + 2
        );
        assert_eq!(cells(separator), header, "line {}", k + 2);
        k += 2;
        while k < lines.len() && lines[k].starts_with('|') {
            assert_eq!(cells(lines[k]), header, "line {}: {}", k + 1, lines[k]);
            k += 1;
        }
        tables += 1;
    }
    tables
}

/// The summaries the viewer shows are markdown tables it can render: one table of pairs a pose
/// (the correlation), the parameters and the measured modes (the update), every row with its
/// header's cells, the unpaired modes' reasons listed below the table rather than widening it.
/// Data: the asymmetric A3's twin measured and the symmetric prototype correlated and updated
/// (some modes unpaired, the misfit test failed: every branch of the summary).
#[test]
fn the_summaries_are_markdown_tables() {
    use covalid::calibration::{
        correlate::{PairingSettings, correlate},
        measured,
        updating::{Prior, UpdateSettings, update},
        virtual_test::{Campaign, measure},
    };
    use covalid::scenario::{self, PoseSpec, fields};
    let truth =
        scenario::load_file(&root().join("scenarios/a3-prototype-asymmetric.toml")).unwrap();
    let model = scenario::load("a3-prototype").unwrap();
    let pose = |psi_deg, theta_deg| PoseSpec {
        psi_deg,
        theta_deg,
        z_mm: 775.0,
    };
    let campaign = Campaign {
        poses: vec![pose(0.0, 0.0), pose(60.0, 40.0)],
        modes: 6,
        noise_hz: 0.02,
        shape_noise: 0.01,
        sensors: measured::read_sensors(&root().join(crate::common::SENSORS)).unwrap(),
        seed: 1,
    };
    let m = measure(&truth, &campaign).unwrap();
    let settings = PairingSettings::default();
    let poses = correlate(&model.params, &m, &settings).unwrap();
    let r = covalid::calibration::correlate_report::report(
        &model,
        "measured.csv",
        &m,
        &poses,
        &settings,
    );
    assert!(r.unpaired > 0, "the case should leave modes unpaired");
    let text = covalid::record::correlate_markdown(&r);
    assert_eq!(assert_tables_well_formed(&text), 2, "{text}");
    assert_eq!(text.matches("**unpaired**").count(), r.unpaired, "{text}");
    assert_eq!(
        text.matches("\n- measured mode ").count(),
        r.unpaired,
        "{text}"
    );

    let priors: Vec<Prior> = fields::joint_stiffnesses(&model.fields)
        .into_iter()
        .map(|p| Prior {
            parameter: p,
            value: p.get(&model.params),
            relative_std: model.updating.relative_std(p),
        })
        .collect();
    let s = UpdateSettings::default();
    let o = update(&model.params, &m, &priors, &s).unwrap();
    let r = covalid::calibration::update_report::report(&model, "measured.csv", &o, &s, None, 0.0);
    let text = covalid::record::update_markdown(&r);
    assert_eq!(assert_tables_well_formed(&text), 2, "{text}");
    assert!(text.contains("**Verdict: DISAGREEMENT**"), "{text}");
    // One row a parameter and a measured mode, under their headers.
    let rows = text.lines().filter(|l| l.starts_with("| `")).count();
    assert_eq!(rows, r.parameters.len(), "{text}");
}
