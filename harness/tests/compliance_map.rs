//! `covalid map --frf` and `covalid sweep --frf` as a user runs them (issue 15, item 4): the
//! map's numbers against the FE model's direct solution on a fine line grid (independent of the
//! map's Krylov reduction), its files and recording, the sweep's compliance counterpart of
//! f1min against the map, and the refusal of an undamped scenario.

use crate::common::{covalid_in, root};
use covalid_model::{
    assemble,
    frf::{self, C64},
    params::pose_deg_mm,
};
use serde_json::Value;

const SCENARIO: &str = "scenarios/a3-prototype-asymmetric.toml";

fn json_of(args: &[&str]) -> Value {
    let logs = tempfile::tempdir().unwrap();
    let o = covalid_in(args, logs.path());
    assert_eq!(
        o.status.code(),
        Some(0),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// Lines of the whole-band scan that finds each extreme without the map's help.
const SCAN: usize = 401;

/// Every pose of a 5 x 5 map of the asymmetric A3 (its 150 mm spindle nose lets the
/// platform's rotations reach the tool): each axis' peak |H_dd| and most negative Re H_dd
/// against the direct solution of (K - w^2 M + i w C), searched over the whole band, to 3e-4 of the pose's largest peak (the reduction's measured
/// 6e-5 of model/tests/compliance.rs, five times over), and a resonance's frequency to 1e-4
/// (the reduction's 5e-6 and the searches' 4e-7, with room: a peak is flat to second order,
/// so its frequency is the loosest of the three).
#[test]
fn the_map_matches_the_direct_solution_at_every_pose() {
    let v = json_of(&[
        "map",
        SCENARIO,
        "--frf",
        "--grid",
        "5",
        "--no-files",
        "--json",
    ]);
    assert_eq!(v["unit"], "m/N");
    assert_eq!(v["form"], "receptance");
    let z_mm = v["z_mm"].as_f64().unwrap();
    let band = [
        v["band_hz"][0].as_f64().unwrap(),
        v["band_hz"][1].as_f64().unwrap(),
    ];
    let top = band[1];
    let scenario = covalid::scenario::load(&root().join(SCENARIO).display().to_string()).unwrap();
    let params = &scenario.params;
    let points = v["points"].as_array().unwrap();
    assert_eq!(points.len(), 13, "the 5 x 5 grid's disc");
    for p in points {
        let (psi, theta) = (
            p["pose"]["psi_deg"].as_f64().unwrap(),
            p["pose"]["theta_deg"].as_f64().unwrap(),
        );
        let a = assemble(params, &pose_deg_mm(psi, theta, z_mm)).unwrap();
        let lever = frf::tool_lever_base_m(&a, &params.machine.platform.tool_point_m);
        let peak = floats(&p["peak_m_per_n"]);
        let peak_at = floats(&p["peak_at_hz"]);
        let min_re = floats(&p["min_real_m_per_n"]);
        let scale = peak.iter().copied().fold(0.0, f64::max);
        let scan: Vec<f64> = (0..SCAN)
            .map(|k| band[0] + (band[1] - band[0]) * k as f64 / (SCAN - 1) as f64)
            .collect();
        let scanned = frf::direct(&a, &lever, &a.geometry.rotation, &scan);
        for d in 0..3 {
            // The largest `g` of H_dd over the whole band, found without the map's answer: a
            // scan at `SCAN` lines (0.65 Hz apart on the A3's band, a third of its lightest
            // resonance's half-power width), then each of the scan's two best local maxima
            // zoomed by 21 lines between its neighbours, three times over (a resolution of
            // 1e-5 of a line spacing); the better of the two. The map's frequency `f` is not
            // used: a map that found the wrong resonance fails here.
            let search = |g: &dyn Fn(C64) -> f64| -> (f64, f64) {
                let at = |lines: &[f64]| -> Vec<f64> {
                    frf::direct(&a, &lever, &a.geometry.rotation, lines)
                        .iter()
                        .map(|h| g(h[(d, d)]))
                        .collect()
                };
                let n = scan.len();
                let value = |k: usize| g(scanned[k][(d, d)]);
                let mut local: Vec<usize> = (0..n)
                    .filter(|&k| {
                        (k == 0 || value(k) >= value(k - 1))
                            && (k + 1 == n || value(k) >= value(k + 1))
                    })
                    .collect();
                local.sort_by(|&i, &j| value(j).total_cmp(&value(i)));
                local
                    .iter()
                    .take(2)
                    .map(|&k| {
                        let (mut lo, mut hi) =
                            (scan[k.saturating_sub(1)], scan[(k + 1).min(n - 1)]);
                        let mut best = (scan[k], value(k));
                        for _ in 0..3 {
                            let lines: Vec<f64> =
                                (0..=20).map(|j| lo + (hi - lo) * j as f64 / 20.0).collect();
                            let v = at(&lines);
                            let j = (0..=20).max_by(|&i, &j| v[i].total_cmp(&v[j])).unwrap();
                            if v[j] > best.1 {
                                best = (lines[j], v[j]);
                            }
                            (lo, hi) = (lines[j.saturating_sub(1)], lines[(j + 1).min(20)]);
                        }
                        best
                    })
                    .max_by(|x, y| x.1.total_cmp(&y.1))
                    .unwrap()
            };
            let (best_at, best) = search(&|h| h.norm());
            let (_, lowest) = search(&|h| -h.re);
            let lowest = -lowest;
            let context = format!("({psi:.1}, {theta:.1}) axis {d}");
            // A peak at the band's end is the skirt of a mode past it: its value is checked,
            // its frequency is the band's.
            let inside = best_at < 0.999 * top;
            assert!(
                (peak[d] - best).abs() <= 3e-4 * scale,
                "{context}: map {:.6e}, direct {best:.6e}",
                peak[d]
            );
            if inside {
                assert!(
                    (best_at / peak_at[d] - 1.0).abs() <= 1e-4,
                    "{context}: map at {} Hz, direct at {best_at} Hz",
                    peak_at[d]
                );
            }
            assert!(
                (min_re[d] - lowest).abs() <= 3e-4 * scale,
                "{context}: min Re map {:.6e}, direct {lowest:.6e}",
                min_re[d]
            );
        }
    }
}

/// The files a user keeps: CSV, JSON (the same numbers as `--json`), one PNG a quantity and
/// the recording, in a new folder; a second run does not overwrite them.
#[test]
fn the_map_writes_its_files_and_recording() {
    let logs = tempfile::tempdir().unwrap();
    let out = logs.path().join("compliance");
    let out_s = out.display().to_string();
    let args = ["map", "--frf", "--grid", "3", "--out", &out_s];
    let o = covalid_in(&args, logs.path());
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    for want in [
        "compliance.csv",
        "compliance.json",
        "compliance.rrd",
        "compliance-peak-hxx.png",
        "compliance-min-re-hzz.png",
    ] {
        assert!(
            names.iter().any(|n| n == want),
            "{want} missing from {names:?}"
        );
    }
    let rrd = std::fs::metadata(out.join("compliance.rrd")).unwrap().len();
    assert!(
        rrd > 10_000,
        "the recording holds the surfaces: {rrd} bytes"
    );
    let csv = std::fs::read_to_string(out.join("compliance.csv")).unwrap();
    assert!(
        csv.lines().next().unwrap().contains("peak_hxx_m_per_n"),
        "{csv}"
    );
    let before = std::fs::read(out.join("compliance.json")).unwrap();
    let again = covalid_in(&args, logs.path());
    assert_eq!(
        again.status.code(),
        Some(2),
        "an existing file is not replaced"
    );
    assert_eq!(std::fs::read(out.join("compliance.json")).unwrap(), before);
}

/// `sweep --frf`: each value carries the largest peak compliance over its plane; the nominal
/// design's equals the largest peak of `map --frf` on the same grid, and the r_b values'
/// differ from it (the sweep changes the machine).
#[test]
fn the_sweep_carries_the_compliance_counterpart_of_f1min() {
    let v = json_of(&[
        "sweep",
        SCENARIO,
        "--kind",
        "rb",
        "--rb-steps",
        "2",
        "--grid",
        "3",
        "--frf",
        "--no-files",
        "--json",
    ]);
    let map = json_of(&[
        "map",
        SCENARIO,
        "--frf",
        "--grid",
        "3",
        "--no-files",
        "--json",
    ]);
    let largest = map["points"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|p| floats(&p["peak_m_per_n"]))
        .fold(0.0, f64::max);
    let nominal = v["nominal_compliance"]["peak_max_m_per_n"]
        .as_f64()
        .unwrap();
    assert_eq!(nominal, largest, "the same computation on the same plane");
    let points = v["curves"][0]["points"].as_array().unwrap();
    assert_eq!(points.len(), 2);
    for p in points {
        let h = p["compliance"]["peak_max_m_per_n"].as_f64().unwrap();
        assert!(h > 0.0 && (h / nominal - 1.0).abs() > 1e-6, "{p}");
        assert!(["x", "y", "z"].contains(&p["compliance"]["axis"].as_str().unwrap()));
    }
    // Without --frf the field is absent.
    let plain = json_of(&[
        "sweep",
        SCENARIO,
        "--kind",
        "rb",
        "--rb-steps",
        "2",
        "--grid",
        "3",
        "--no-files",
        "--json",
    ]);
    assert!(plain["nominal_compliance"].is_null());
    assert!(plain["curves"][0]["points"][0].get("compliance").is_none());
}

/// `sweep --frf --frf-damping ratio`: the JSON names the rule; at lambda = 1 nothing is
/// scaled, so every curve's point there equals the fixed rule's exactly; at lambda = 2 the
/// swept springs' dampers are sqrt(2) times the fixed rule's and at 0.5 sqrt(0.5) times, so
/// the largest peak is lower and higher respectively (a lightly damped peak falls as its
/// damping grows). Without --frf the flag is refused by the parser (exit 2).
#[test]
fn the_sweep_can_hold_the_joints_damping_ratio() {
    let run = |rule: &str| {
        json_of(&[
            "sweep",
            SCENARIO,
            "--kind",
            "joints",
            "--lambda-min",
            "0.5",
            "--lambda-max",
            "2",
            "--lambda-steps",
            "2",
            "--grid",
            "3",
            "--frf",
            "--frf-damping",
            rule,
            "--no-files",
            "--json",
        ])
    };
    let (fixed, ratio) = (run("fixed"), run("ratio"));
    assert_eq!(fixed["frf_damping"], "fixed");
    assert_eq!(ratio["frf_damping"], "ratio");
    let peak = |v: &Value, curve: usize, lambda: f64| {
        v["curves"][curve]["points"]
            .as_array()
            .unwrap()
            .iter()
            .find(|p| (p["x"].as_f64().unwrap() - lambda).abs() < 1e-12)
            .map(|p| p["compliance"]["peak_max_m_per_n"].as_f64().unwrap())
            .unwrap()
    };
    for curve in 0..2 {
        assert_eq!(peak(&ratio, curve, 1.0), peak(&fixed, curve, 1.0));
        assert!(
            peak(&ratio, curve, 2.0) < peak(&fixed, curve, 2.0),
            "curve {curve}"
        );
        assert!(
            peak(&ratio, curve, 0.5) > peak(&fixed, curve, 0.5),
            "curve {curve}"
        );
    }
    let logs = tempfile::tempdir().unwrap();
    let o = covalid_in(
        &["sweep", SCENARIO, "--frf-damping", "ratio", "--no-files"],
        logs.path(),
    );
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// An undamped scenario has no finite compliance: refused with exit 2, naming the damping.
#[test]
fn an_undamped_scenario_is_refused() {
    let logs = tempfile::tempdir().unwrap();
    let undamped = logs.path().join("undamped.toml");
    std::fs::write(
        &undamped,
        std::fs::read_to_string(root().join("scenarios/a3-analytical-soft-s-joints.toml")).unwrap(),
    )
    .unwrap();
    let u = undamped.display().to_string();
    for args in [
        vec!["map", u.as_str(), "--frf", "--grid", "3", "--no-files"],
        vec![
            "sweep",
            u.as_str(),
            "--kind",
            "rb",
            "--rb-steps",
            "2",
            "--grid",
            "3",
            "--frf",
            "--no-files",
        ],
    ] {
        let o = covalid_in(&args, logs.path());
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("damping"), "{args:?}: {err}");
    }
}
