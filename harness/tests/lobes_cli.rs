//! `covalid lobes` as a user runs it, on the built-in prototype (issue 15 item 5):
//!
//! - the JSON's fields are there and agree with one another: the envelope never dips below
//!   the absolute limit, the chatter frequency lies in the scanned band, the cut is echoed;
//! - the depths scale with 1/K_t exactly (Λ of (Z6) does not depend on K_t, so (Z7) divides
//!   by it and nothing else moves);
//! - turning the feed by 180 deg changes nothing (x and y both flip, H_xy keeps its sign);
//! - the scan's density: the limit at 10 lines a half-power bandwidth within the bound
//!   1/(2 L²) of the module docs of one at 40;
//! - the work-plane map at a 3 x 3 grid: its files, its extremes, and its centre equal to
//!   the single-pose run at home;
//! - bad cutting data refused with exit 2, naming the field, the value and the range;
//! - an existing PNG kept without --force.

use std::path::Path;

use crate::common::covalid_in;
use serde_json::Value;

const CUT: [&str; 10] = [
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
];

fn lobes(extra: &[&str], logs: &Path) -> std::process::Output {
    let mut args = vec!["lobes"];
    args.extend_from_slice(&CUT);
    args.extend_from_slice(extra);
    covalid_in(&args, logs)
}

fn json(extra: &[&str], logs: &Path) -> Value {
    let mut args = extra.to_vec();
    args.push("--json");
    let o = lobes(&args, logs);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).expect("one JSON object")
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("{v} is not a number"))
}

/// Every field of the README is there; the envelope is ≥ a_lim_min everywhere it is defined
/// (to 1e-12 relative: linear interpolation between lobe points never undershoots them, so
/// only the mm conversion's rounding is left); its least value is within 2 % of it (the
/// 2001 speeds step about 1 rev/min past a lobe minimum flat to second order); the chatter
/// frequency of the limit lies in the scan; the speeds ascend.
#[test]
fn prototype_json_is_complete_and_consistent() {
    let tmp = tempfile::tempdir().unwrap();
    let r = json(&[], tmp.path());
    for key in [
        "schema_version",
        "scenario",
        "machine",
        "pose",
        "method",
        "frf_source",
        "cutter_frame_base",
        "tool_point_base_mm",
        "cut",
        "scan",
        "resolved_up_to_hz",
        "a_lim_min_mm",
        "chatter_hz_at_a_lim_min",
        "rpm_rule",
        "spindle_rpm",
        "a_lim_mm",
        "lobes",
        "curves",
    ] {
        assert!(r.get(key).is_some(), "no {key}");
    }
    let cut = &r["cut"];
    assert_eq!(cut["teeth"], 4);
    assert_eq!(f(&cut["kt_n_per_mm2"]), 796.0);
    assert_eq!(f(&cut["kr"]), 0.212);
    assert_eq!(f(&cut["diameter_mm"]), 20.0);
    assert_eq!(f(&cut["immersion_start_deg"]), 90.0);
    assert_eq!(f(&cut["immersion_exit_deg"]), 180.0);
    assert_eq!(f(&cut["feed_deg"]), 0.0);
    // Half immersion with four teeth: one tooth in the cut, so the zero-order caveat is given.
    assert_eq!(f(&cut["teeth_in_cut"]), 1.0);
    assert_eq!(
        cut["caveat"].as_str(),
        Some(covalid::machining::lobes::FEW_TEETH_CAVEAT)
    );

    let a_min = f(&r["a_lim_min_mm"]);
    let at = f(&r["chatter_hz_at_a_lim_min"]);
    let scan = &r["scan"];
    assert!(f(&scan["lo_hz"]) <= at && at <= f(&scan["hi_hz"]), "{at}");
    assert_eq!(f(&scan["hi_hz"]), f(&r["resolved_up_to_hz"]));
    let spacing = f(&scan["spacing_hz"]);
    let want = f(&scan["narrowest_half_power_hz"]) / f(&scan["lines_per_bandwidth"]);
    assert!(spacing <= want * (1.0 + 1e-12), "{spacing} vs {want}");

    let rpm: Vec<f64> = r["spindle_rpm"].as_array().unwrap().iter().map(f).collect();
    let env = r["a_lim_mm"].as_array().unwrap();
    assert_eq!(rpm.len(), 2001);
    assert_eq!(env.len(), rpm.len());
    assert!(rpm.windows(2).all(|w| w[1] > w[0]));
    let covered: Vec<f64> = env.iter().filter_map(Value::as_f64).collect();
    assert!(!covered.is_empty());
    for a in &covered {
        assert!(*a >= a_min * (1.0 - 1e-12), "{a} < {a_min}");
    }
    let least = covered.iter().copied().fold(f64::INFINITY, f64::min);
    eprintln!(
        "prototype at home: a_lim_min {a_min:.4} mm at {at:.2} Hz; envelope least {least:.4} mm \
         over {:.0}..{:.0} rev/min; {} lines",
        rpm[0],
        rpm[rpm.len() - 1],
        scan["lines"]
    );
    assert!(least <= a_min * 1.02, "{least} vs {a_min}");
    // Lobe 0 is the fastest at every frequency, and lobes 0..K-1 are all there.
    let ks: std::collections::BTreeSet<u64> = r["curves"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["k"].as_u64().unwrap())
        .collect();
    assert_eq!(ks, (0..5).collect());
}

/// Doubling K_t halves every depth, to 1e-12 relative (one division's rounding, and the mm
/// conversion's; any other dependence on K_t, e.g. in the speeds, would be O(1)); the speeds
/// of the envelope's grid are the same given --rpm, and so is the chatter frequency.
#[test]
fn depths_scale_with_one_over_kt_exactly() {
    let tmp = tempfile::tempdir().unwrap();
    let base = json(&["--rpm", "300,2000"], tmp.path());
    let mut args: Vec<&str> = CUT.to_vec();
    args[5] = "1592";
    let mut full = vec!["lobes"];
    full.extend_from_slice(&args);
    full.extend(["--rpm", "300,2000", "--json"]);
    let o = covalid_in(&full, tmp.path());
    assert_eq!(o.status.code(), Some(0));
    let double: Value = serde_json::from_slice(&o.stdout).unwrap();
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    let (a1, a2) = (f(&base["a_lim_min_mm"]), f(&double["a_lim_min_mm"]));
    assert!(rel(a1, 2.0 * a2) < 1e-12, "{a1} vs 2 x {a2}");
    assert_eq!(
        base["chatter_hz_at_a_lim_min"],
        double["chatter_hz_at_a_lim_min"]
    );
    assert_eq!(base["spindle_rpm"], double["spindle_rpm"]);
    let (e1, e2) = (
        base["a_lim_mm"].as_array().unwrap(),
        double["a_lim_mm"].as_array().unwrap(),
    );
    for (x, y) in e1.iter().zip(e2) {
        match (x.as_f64(), y.as_f64()) {
            (Some(x), Some(y)) => assert!(rel(x, 2.0 * y) < 1e-12, "{x} vs 2 x {y}"),
            (None, None) => {}
            _ => panic!("covered differently: {x} vs {y}"),
        }
    }
}

/// The feed turned by 180 deg flips the cutter frame's x and y: H_xx, H_yy and H_xy are
/// unchanged, so the limit must be to rounding (1e-9 relative: the FRF solved along other
/// axes rounds differently, at 1e-15 of O(1) entries, amplified by the lightly damped peak).
/// The lines-per-bandwidth density: at L = 10 the limit reads at most 1/(2L²) = 0.5 % high
/// against the true extremum; at L = 40 at most 0.03 %; so the two differ by < 0.55 %.
#[test]
fn feed_reversal_changes_nothing_and_density_bound_holds() {
    let tmp = tempfile::tempdir().unwrap();
    let a0 = f(&json(&[], tmp.path())["a_lim_min_mm"]);
    let a180 = f(&json(&["--feed-deg", "180"], tmp.path())["a_lim_min_mm"]);
    assert!((a0 - a180).abs() < 1e-9 * a0, "{a0} vs {a180}");
    let a90 = f(&json(&["--feed-deg", "90"], tmp.path())["a_lim_min_mm"]);
    let fine = f(&json(&["--lines-per-bandwidth", "40"], tmp.path())["a_lim_min_mm"]);
    eprintln!(
        "a_lim_min: feed 0 {a0:.6} mm, 180 {a180:.6} mm, 90 {a90:.6} mm; L = 40: {fine:.6} mm \
         ({:+.4} % at L = 10)",
        100.0 * (a0 / fine - 1.0)
    );
    assert!((a0 / fine - 1.0).abs() < 0.0055, "{a0} vs {fine}");
}

/// The work plane at a 3 x 3 grid (5 poses in the disc): CSV, JSON and PNG written; the
/// least and greatest are the points' extremes; the centre (theta = 0) is the home pose,
/// whose limit must equal the single-pose command's (the same computation: equality to
/// 1e-12 relative, the JSON's decimal round trip).
#[test]
fn work_plane_map_at_a_small_grid() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("m");
    let out_s = out.display().to_string();
    let o = lobes(
        &["--map", "--grid", "3", "--json", "--out", &out_s],
        tmp.path(),
    );
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let m: Value = serde_json::from_slice(&o.stdout).unwrap();
    let points = m["points"].as_array().unwrap();
    assert_eq!(points.len(), 5);
    let values: Vec<f64> = points.iter().map(|p| f(&p["a_lim_min_mm"])).collect();
    let least = values.iter().copied().fold(f64::INFINITY, f64::min);
    let greatest = values.iter().copied().fold(0.0, f64::max);
    assert_eq!(f(&m["least"]["a_lim_min_mm"]), least);
    assert_eq!(f(&m["greatest"]["a_lim_min_mm"]), greatest);
    eprintln!("map 3 x 3: a_lim_min {least:.4} to {greatest:.4} mm: {values:?}");
    let centre = points
        .iter()
        .find(|p| f(&p["pose"]["theta_deg"]) == 0.0)
        .expect("the centre");
    let home = json(&[], tmp.path());
    let (a, b) = (f(&centre["a_lim_min_mm"]), f(&home["a_lim_min_mm"]));
    assert!((a - b).abs() <= 1e-12 * b, "{a} vs {b}");
    let csv = std::fs::read_to_string(out.join("lobes-map.csv")).unwrap();
    assert_eq!(csv.lines().count(), 6, "{csv}");
    assert!(csv.starts_with("theta_x_deg,theta_y_deg,psi_deg,theta_deg,a_lim_min_mm,"));
    let png = std::fs::read(out.join("lobes-map.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let file: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("lobes-map.json")).unwrap())
            .unwrap();
    assert_eq!(file, m);
    // A second run into the same folder keeps the files.
    let again = lobes(&["--map", "--grid", "3", "--out", &out_s], tmp.path());
    assert_eq!(again.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&again.stderr).contains("already exists"));
}

/// Each field out of its physical range: exit 2, the message naming the field, the value
/// and the range.
#[test]
fn bad_cutting_data_is_refused_naming_the_field() {
    let tmp = tempfile::tempdir().unwrap();
    let cases: [(usize, &str, &str); 12] = [
        (
            1,
            "0",
            "teeth = 0 is out of range: allowed an integer in [1, 100]",
        ),
        (1, "101", "teeth = 101 is out of range"),
        (
            3,
            "0.01",
            "diameter_mm = 0.01 is out of range: allowed [0.1, 1000] mm",
        ),
        (3, "2000", "diameter_mm = 2000 is out of range"),
        (
            5,
            "0.5",
            "kt_n_per_mm2 = 0.5 is out of range: allowed [1, 10000] N/mm^2",
        ),
        (5, "796e6", "kt_n_per_mm2 = 796000000 is out of range"),
        (7, "-0.1", "kr = -0.1 is out of range: allowed [0, 10]"),
        (7, "12", "kr = 12 is out of range"),
        (
            9,
            "-10,90",
            "immersion start_deg = -10 is out of range: allowed [0, 180] deg",
        ),
        (
            9,
            "0,200",
            "immersion exit_deg = 200 is out of range: allowed [0, 180] deg",
        ),
        (
            9,
            "120,90",
            "immersion exit_deg = 90 is out of range: allowed above start_deg",
        ),
        (9, "90,90", "immersion exit_deg = 90 is out of range"),
    ];
    for (index, value, message) in cases {
        let mut args: Vec<&str> = vec!["lobes"];
        let mut cut = CUT;
        cut[index] = value;
        args.extend_from_slice(&cut);
        let o = covalid_in(&args, tmp.path());
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{value}: {err}");
        assert!(err.contains(message), "{value}: {err:?} lacks {message:?}");
    }
    for (extra, message) in [
        (
            ["--rpm", "0,1000"],
            "rpm min = 0 is out of range: allowed a finite speed > 0",
        ),
        (
            ["--rpm", "2000,1000"],
            "rpm max = 1000 is out of range: allowed a finite speed above rpm min",
        ),
        (
            ["--lines-per-bandwidth", "1"],
            "lines_per_bandwidth = 1 is out of range: allowed [2, 1000]",
        ),
        (
            ["--feed-deg", "1000"],
            "feed_deg = 1000 is out of range: allowed [-360, 360] deg",
        ),
    ] {
        let o = lobes(&extra, tmp.path());
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {err}");
        assert!(
            err.contains(message),
            "{extra:?}: {err:?} lacks {message:?}"
        );
    }
}

/// An existing file at --png is kept (exit 2, untouched) unless --force, which replaces it
/// with the figure.
#[test]
fn an_existing_png_is_kept_without_force() {
    let tmp = tempfile::tempdir().unwrap();
    let png = tmp.path().join("lobes.png");
    std::fs::write(&png, "keep me").unwrap();
    let p = png.display().to_string();
    let o = lobes(&["--png", &p], tmp.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--force"));
    assert_eq!(std::fs::read_to_string(&png).unwrap(), "keep me");
    let o = lobes(&["--png", &p, "--force"], tmp.path());
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(&std::fs::read(&png).unwrap()[..8], b"\x89PNG\r\n\x1a\n");
}
