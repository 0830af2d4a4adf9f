//! `covalid measure --frf` and `covalid correlate --frf` as a user runs them (issue 15 item 6).
//!
//! One virtual hammer test of the prototype at two suite poses, (0, 0, 775) and (0, 40, 775),
//! with the default 1 % noise and seed, is measured once and shared by the tests:
//!
//! - the same scenario's FE model against it: every judged FRAC within 0.998 to 0.9995
//!   (measured this round: 0.99869 to 0.99884, 0.99931 for the weaker zz at home). Not 1: the
//!   noise (1 - FRAC grows as its square: the same test without noise gave 0.99961 to 0.99965
//!   at (0, 40, 775)) and the twin's lumping bias at N = 10 segments a limb (at N = 20 the
//!   noiseless test gave a median of 0.99997 at that pose), on top of rapier's integration.
//!   The upper bound shows the two models really differ; exactly 1 would mean the file was
//!   compared with itself.
//! - a planted change, the base joints' three translational stiffnesses x 0.9 in a modified
//!   scenario file: the home pose's zz FRAC falls from 0.99931 to 0.99355 and every pose's least
//!   FRAC falls (0.99883 to 0.99355 at home, 0.99869 to 0.99839 at (0, 40, 775), this round);
//!   asserted: zz at home under 0.997 and each pose's minimum lower; the defaults exit 1 on
//!   zz's level (0.9908 of the FE's unchanged, 0.9375 planted), and FRAC alone at
//!   `--min-frac 0.997`. The joints' dampers x 1.1 would not do: under the test's exponential
//!   window (1 / tau = 58 /s against the lowest modes' own decay zeta w of about 5 /s) the
//!   least FRACs moved by 3e-5 or less, inside the noise (README).
//! - scale and sign, which FRAC cannot see: values 1000 times too large fail on level, CSF and
//!   peak compliance; a reversed reference direction fails on its record's sign;
//! - which FRFs are judged, from both sides: a coupling the FE predicts and the test lacks is
//!   judged by the FE's share and fails;
//! - pyuff reads the measured file: 164 then 18 datasets 58, each with covalid's nodes,
//!   directions, ID lines and values (to E20.12's 5e-13 relative).
//! - bad input exits 2 naming the field: a missing file, a file without dataset 58, a pair of
//!   directions given twice at a pose, a record without its window line, --pose against the
//!   file's pose lines; an existing --out is kept without --force.

use std::{path::PathBuf, process::Output, sync::OnceLock};

use crate::common::{covalid_in, floats, python_json, pyuff_present, root};
use covalid::calibration::uff58;
use serde_json::Value;

const POSES: [&str; 2] = ["0,0,775", "0,40,775"];

/// The shared test file, measured once (with --force over an existing file, which must then be
/// replaced).
fn measured() -> &'static PathBuf {
    static FILE: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    &FILE
        .get_or_init(|| {
            let dir = tempfile::tempdir().unwrap();
            let out = dir.path().join("test.unv");
            std::fs::write(&out, "an earlier file\n").unwrap();
            let path = out.display().to_string();
            let mut args = vec!["measure", "--frf", "--out", &path, "--force"];
            for p in POSES {
                args.extend(["--pose", p]);
            }
            let o = covalid_in(&args, dir.path());
            assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
            (dir, out)
        })
        .1
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn correlate(extra: &[&str]) -> Output {
    let dir = tempfile::tempdir().unwrap();
    let file = measured().display().to_string();
    let mut args = vec!["correlate", "--frf", &file];
    args.extend_from_slice(extra);
    covalid_in(&args, dir.path())
}

fn json(o: &Output) -> Value {
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{e}: {}", text(&o.stderr)))
}

/// (FRF name, FRAC) of every judged FRF, pose by pose.
fn judged(r: &Value) -> Vec<Vec<(String, f64)>> {
    r["poses"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            p["frfs"]
                .as_array()
                .unwrap()
                .iter()
                .filter(|f| f["judged"].as_bool().unwrap())
                .map(|f| {
                    (
                        format!(
                            "{}{}",
                            f["output"].as_str().unwrap(),
                            f["input"].as_str().unwrap()
                        ),
                        f["frac"].as_f64().unwrap(),
                    )
                })
                .collect()
        })
        .collect()
}

fn least(pose: &[(String, f64)]) -> f64 {
    pose.iter().map(|x| x.1).fold(f64::INFINITY, f64::min)
}

#[test]
fn the_same_scenario_correlates_near_but_not_at_one() {
    let o = correlate(&["--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let r = json(&o);
    let poses = judged(&r);
    assert_eq!(poses.len(), 2);
    // Home: the three driving points judged (the symmetric pose's transfer FRFs vanish);
    // (0, 40, 775): the tilt couples y and z.
    assert_eq!(poses[0].len(), 3, "{:?}", poses[0]);
    assert!(poses[1].len() >= 3, "{:?}", poses[1]);
    for (name, f) in poses.iter().flatten() {
        assert!((0.998..0.9995).contains(f), "{name}: FRAC {f}");
    }
    // CSF per line sees amplitude: its median stays near 1 (measured 0.978 and 0.986: the
    // vanishing transfer records' noise, 1 % of each hit's strongest record, weighs where
    // every record is small), and above the default limit 0.9.
    for p in r["poses"].as_array().unwrap() {
        let median = p["csf_summary"]["median"].as_f64().unwrap();
        assert!((0.95..1.0).contains(&median), "CSF median {median}");
        assert!(p["window"]["tau_s"].as_f64().unwrap() > 0.0);
    }
}

#[test]
fn a_planted_stiffness_change_lowers_frac() {
    let base = correlate(&["--json"]);
    let unchanged = judged(&json(&base));
    let text_s = std::fs::read_to_string(root().join("scenarios/a3-prototype.toml")).unwrap();
    let old = "x_n_per_um = 380.0\ny_n_per_um = 530.0\nz_n_per_um = 1006.0";
    assert!(
        text_s.contains(old),
        "the prototype's base-joint stiffnesses moved"
    );
    let planted = text_s.replace(
        old,
        "x_n_per_um = 342.0\ny_n_per_um = 477.0\nz_n_per_um = 905.4",
    );
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("k09.toml");
    std::fs::write(&scenario, planted).unwrap();
    let s = scenario.display().to_string();
    // The defaults catch it (exit 1), by what 10 % softer base joints move most: the level of
    // H zz at home, whose mode lies above the band (0.9908 of the FE's unchanged, 0.9375
    // planted, this round), beyond the 3 % limit.
    let o = correlate(&[&s, "--json"]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));
    let changed_json = json(&o);
    let quantities: Vec<&str> = changed_json["findings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["quantity"].as_str().unwrap())
        .collect();
    assert!(quantities.contains(&"amplitude"), "{quantities:?}");
    let changed = judged(&changed_json);
    let zz = |p: &[(String, f64)]| p.iter().find(|x| x.0 == "zz").unwrap().1;
    assert!(zz(&changed[0]) < 0.997, "zz at home: {}", zz(&changed[0]));
    assert!(
        zz(&unchanged[0]) > 0.998,
        "zz at home: {}",
        zz(&unchanged[0])
    );
    for (u, c) in unchanged.iter().zip(&changed) {
        assert!(
            least(c) < least(u),
            "least FRAC {} -> {}",
            least(u),
            least(c)
        );
    }
    // FRAC alone between the two: the gate sees it with the other limits opened wide.
    let wide = [
        "--min-csac",
        "0",
        "--min-csf",
        "0",
        "--max-frequency-gap-pct",
        "100",
        "--max-compliance-gap-pct",
        "1000",
        "--max-amplitude-gap-pct",
        "1000",
    ];
    let o = correlate(&[&[s.as_str(), "--min-frac", "0.997"][..], &wide[..]].concat());
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));
    assert!(text(&o.stderr).contains("FRAC"), "{}", text(&o.stderr));
    let o = correlate(&[&["--min-frac", "0.997"][..], &wide[..]].concat());
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
}

/// The records of the shared test with `change` applied, written to a new file, and
/// `correlate --frf` of it (with `extra`) as JSON with its exit code.
fn correlate_changed(change: impl Fn(&mut Vec<uff58::FrfRecord>), extra: &[&str]) -> (i32, Value) {
    let dir = tempfile::tempdir().unwrap();
    let mut records = uff58::read58(measured()).unwrap();
    change(&mut records);
    let file = dir.path().join("changed.unv");
    uff58::write58(&file, &records).unwrap();
    let file = file.display().to_string();
    let mut args = vec!["correlate", "--frf", &file, "--json"];
    args.extend_from_slice(extra);
    let o = covalid_in(&args, dir.path());
    (o.status.code().unwrap(), json(&o))
}

fn findings(r: &Value) -> Vec<(String, Option<i64>)> {
    r["findings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| {
            (
                f["quantity"].as_str().unwrap().to_string(),
                f["record"].as_i64(),
            )
        })
        .collect()
}

/// Scale and sign, which FRAC cannot see: every value 1000 times too large (millimetres
/// written under a metre label) fails on every judged FRF's level, on CSF and on every judged
/// peak's compliance; one record whose reference direction is reversed fails on its sign
/// (its sign correlation near -1) and lowers the pose's CSAC. FRAC passes both, as the issue
/// that asked for this found.
#[test]
fn scale_and_sign_are_judged() {
    let (code, r) = correlate_changed(
        |rs| {
            for x in rs.iter_mut() {
                for v in &mut x.values {
                    *v *= 1000.0;
                }
            }
        },
        &[],
    );
    assert_eq!(code, 1);
    let f = findings(&r);
    for q in ["amplitude", "csf", "compliance_gap"] {
        assert!(f.iter().any(|x| x.0 == q), "{q}: {f:?}");
    }
    assert!(
        !f.iter().any(|x| x.0 == "frac"),
        "FRAC is blind to scale: {f:?}"
    );

    let (_, unchanged) = correlate_changed(|_| {}, &[]);
    // Record 5 is H yy at home; its reference said -Y while the values stay those of +Y.
    let (code, r) = correlate_changed(
        |rs| rs[4].reference_direction = uff58::UffDirection::MinusY,
        &[],
    );
    assert_eq!(code, 1);
    let f = findings(&r);
    // Its sign, and the pose's CSAC and CSF (a sign is shape and amplitude at every line).
    for x in [("sign", Some(5)), ("csac", None), ("csf", None)] {
        assert!(f.contains(&(x.0.to_string(), x.1)), "{x:?}: {f:?}");
    }
    assert!(
        !f.iter().any(|x| x.0 == "frac"),
        "FRAC is blind to sign: {f:?}"
    );
    let yy = &r["poses"][0]["frfs"][4];
    assert_eq!(
        (yy["output"].as_str(), yy["input"].as_str()),
        (Some("y"), Some("y"))
    );
    assert!(yy["sign_correlation"].as_f64().unwrap() < -0.99, "{yy}");
    let csac = |r: &Value| r["poses"][0]["csac_summary"]["median"].as_f64().unwrap();
    assert!(
        csac(&r) < csac(&unchanged) - 0.05,
        "CSAC median {} against {}",
        csac(&r),
        csac(&unchanged)
    );
}

/// Which FRFs are judged is decided from both sides: at home the symmetric transfer FRFs
/// vanish in the FE and are noise in the test (neither judged); a record the FE predicts and
/// the test lacks (H zz shrunk below the noise floor) is judged by the FE's share and fails.
#[test]
fn a_coupling_the_test_lacks_is_judged() {
    let (code, r) = correlate_changed(|_| {}, &[]);
    assert_eq!(code, 0, "{:?}", findings(&r));
    let home = r["poses"][0]["frfs"].as_array().unwrap();
    let by = |o: &str, i: &str| {
        home.iter()
            .find(|f| f["output"] == o && f["input"] == i)
            .unwrap()["judged_by"]
            .as_str()
            .unwrap()
            .to_string()
    };
    assert_eq!(by("x", "x"), "both");
    assert_eq!(by("z", "x"), "neither");
    // Record 9 is H zz at home: its values shrunk to a thousandth, below the test's noise
    // floor (1 % of the hit's strongest record), which the FE predicts at 8.5 % of it.
    let (code, r) = correlate_changed(
        |rs| {
            for v in &mut rs[8].values {
                *v *= 1e-3;
            }
        },
        &[],
    );
    assert_eq!(code, 1);
    let zz = &r["poses"][0]["frfs"][8];
    assert_eq!(zz["judged_by"], "fe", "{zz}");
    // Its level fails (FRAC does not: the record, noise and all, kept its shape).
    assert!(
        findings(&r).contains(&("amplitude".to_string(), Some(9))),
        "{:?}",
        findings(&r)
    );
}

/// Prints what pyuff reads of the file: per dataset its type, and for 58 the fields covalid
/// wrote.
const READ_SETS: &str = r#"
import json, sys, pyuff
out = []
for s in pyuff.UFF(sys.argv[1]).read_sets():
    d = {'type': int(s['type'])}
    if d['type'] == 58:
        for k in ['rsp_node', 'rsp_dir', 'ref_node', 'ref_dir', 'func_type',
                  'ordinate_spec_data_type', 'orddenom_spec_data_type']:
            d[k] = int(s[k])
        for k in ['id1', 'id3', 'id4', 'id5', 'ordinate_axis_units_lab']:
            d[k] = s[k].strip()
        d['x'] = [float(v) for v in s['x']]
        d['re'] = [float(v.real) for v in s['data']]
        d['im'] = [float(v.imag) for v in s['data']]
    out.append(d)
print(json.dumps(out))
"#;

#[test]
fn pyuff_reads_the_measured_frfs() {
    if !pyuff_present("pyuff_reads_the_measured_frfs") {
        return;
    }
    let path = measured();
    let sets = python_json(READ_SETS, path, "pyuff could not read the measured file");
    let sets = sets.as_array().unwrap();
    let ours = uff58::read58(path).unwrap();
    assert_eq!(sets.len(), 1 + 9 * POSES.len());
    assert_eq!(sets[0]["type"], 164);
    for (k, (s, r)) in sets[1..].iter().zip(&ours).enumerate() {
        let (pose, input, output) = (k / 9, (k % 9) / 3, k % 3);
        // The tool point is one node at every pose (`virtual_frf::TOOL_POINT_NODE`): the pose
        // ID line tells the poses apart, and a sensor file names the tool point once.
        let node = i64::from(covalid::calibration::virtual_frf::TOOL_POINT_NODE);
        assert_eq!(s["type"], 58);
        assert_eq!(s["func_type"], 4);
        assert_eq!(
            (s["rsp_node"].as_i64(), s["ref_node"].as_i64()),
            (Some(node), Some(node))
        );
        assert_eq!(
            s["rsp_dir"].as_i64(),
            Some(output as i64 + 1),
            "record {}",
            k + 1
        );
        assert_eq!(
            s["ref_dir"].as_i64(),
            Some(input as i64 + 1),
            "record {}",
            k + 1
        );
        assert_eq!(
            (
                s["ordinate_spec_data_type"].as_i64(),
                s["orddenom_spec_data_type"].as_i64()
            ),
            (Some(8), Some(13))
        );
        assert_eq!(s["ordinate_axis_units_lab"], "m");
        assert_eq!(s["id3"], format!("pose {}", POSES[pose].replace(',', " ")));
        assert!(
            s["id4"]
                .as_str()
                .unwrap()
                .starts_with("window exponential tau_s "),
            "{}",
            s["id4"]
        );
        assert!(
            s["id5"].as_str().unwrap().starts_with("axes tool"),
            "{}",
            s["id5"]
        );
        let (x, re, im) = (
            floats(&s["x"], "x"),
            floats(&s["re"], "re"),
            floats(&s["im"], "im"),
        );
        assert_eq!(x.len(), r.frequencies_hz.len());
        for (j, v) in r.values.iter().enumerate() {
            assert!((x[j] - r.frequencies_hz[j]).abs() <= 5e-6 * r.frequencies_hz[j]);
            // E20.12: half a unit of the thirteenth digit, of the value's own magnitude.
            assert!(
                (re[j] - v.re).abs() <= 5e-13 * v.re.abs(),
                "{} vs {}",
                re[j],
                v.re
            );
            assert!(
                (im[j] - v.im).abs() <= 5e-13 * v.im.abs(),
                "{} vs {}",
                im[j],
                v.im
            );
        }
    }
}

/// `correlate --frf` of `file` with `extra`: exit 2, stderr naming `field`.
#[track_caller]
fn refused(file: &str, extra: &[&str], field: &str) {
    let dir = tempfile::tempdir().unwrap();
    let mut args = vec!["correlate", "--frf", file];
    args.extend_from_slice(extra);
    let o = covalid_in(&args, dir.path());
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains(field), "{field} not named: {err}");
}

#[test]
fn bad_input_is_refused_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let at = |name: &str| dir.path().join(name).display().to_string();
    refused(&at("missing.unv"), &[], "a readable file");

    // A universal file of modes (datasets 164, 15, 55): no FRF.
    let modes = at("modes.unv");
    covalid::calibration::uff::write(std::path::Path::new(&modes), &[], &[]).unwrap();
    refused(&modes, &[], "at least one dataset 58");

    let records = uff58::read58(measured()).unwrap();
    // The second record (H yx) said to be the first's pair with its sign flipped: -X / +X.
    let mut twice = records.clone();
    twice[1].response_direction = uff58::UffDirection::MinusX;
    let file = at("twice.unv");
    uff58::write58(std::path::Path::new(&file), &twice).unwrap();
    refused(&file, &[], "response and reference directions");

    // Without its window line.
    let mut no_window = records.clone();
    no_window[4].notes.retain(|n| !n.starts_with("window"));
    let file = at("no-window.unv");
    uff58::write58(std::path::Path::new(&file), &no_window).unwrap();
    refused(&file, &[], "(window)");

    // A force window the exponential line cannot stand beside.
    let mut transient = records.clone();
    for n in &mut transient[2].notes {
        if n.starts_with("window") {
            n.push_str(" force transient");
        }
    }
    let file = at("transient.unv");
    uff58::write58(std::path::Path::new(&file), &transient).unwrap();
    refused(&file, &[], "force windowed");
    // ... and one it can: the same line saying the hit was an impulse reads.
    let mut impulse = records.clone();
    for r in &mut impulse {
        for n in &mut r.notes {
            if n.starts_with("window") {
                n.push_str(" force impulse");
            }
        }
    }
    let file = at("impulse.unv");
    uff58::write58(std::path::Path::new(&file), &impulse).unwrap();
    let o = covalid_in(&["correlate", "--frf", &file], dir.path());
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));

    // --pose against the file's own pose lines.
    let file = measured().display().to_string();
    refused(&file, &["--pose", "30,25,775"], "(pose)");

    // Pose lines on some records only.
    let mut some = records;
    some[0].notes.retain(|n| !n.starts_with("pose"));
    let file = at("some-poses.unv");
    uff58::write58(std::path::Path::new(&file), &some).unwrap();
    refused(&file, &[], "(pose)");
}

#[test]
fn an_existing_out_is_kept_without_force() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("kept.unv");
    std::fs::write(&out, "a user's file\n").unwrap();
    let path = out.display().to_string();
    let o = covalid_in(
        &["measure", "--frf", "--out", &path, "--pose", "0,0,775"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    assert!(text(&o.stderr).contains("--force"), "{}", text(&o.stderr));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "a user's file\n");
    // The shared measurement was written with --force over an earlier file.
    let replaced = std::fs::read_to_string(measured()).unwrap();
    assert!(replaced.contains("window exponential tau_s"));
}
