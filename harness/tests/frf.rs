//! `covalid frf` as a user runs it: the JSON's fields and conventions, the sources against
//! each other, the PNG, and the refusals (exit 2 naming the field).

use std::process::Output;

use crate::common::{covalid_in, root};
use serde_json::Value;

fn covalid(args: &[&str]) -> Output {
    let logs = tempfile::tempdir().unwrap();
    covalid_in(args, logs.path())
}

fn json(o: &Output) -> Value {
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

fn entry(source: &Value, line: usize, out: usize, inp: usize) -> (f64, f64) {
    let e = &source["h"][line][out][inp];
    (e["re"].as_f64().unwrap(), e["im"].as_f64().unwrap())
}

/// The asymmetric A3 (a 150 mm spindle nose) at a tilted pose: every field the issue names,
/// the tool frame orthonormal, the tool point at its lever, direct = modal to 1e-9 of the
/// largest entry (every complex mode kept), reciprocity, the twin's FRAC and the hammer's.
#[test]
fn the_json_names_its_conventions_and_the_sources_agree() {
    let v = json(&covalid(&[
        "frf",
        "scenarios/a3-prototype-asymmetric.toml",
        "--pose",
        "30,25,775",
        "--lines",
        "120",
        "--json",
    ]));
    assert_eq!(v["unit"], "m/N");
    assert_eq!(v["form"], "receptance");
    let lines = v["frequencies_hz"].as_array().unwrap().len();
    assert_eq!(lines, 120);
    let axes: Vec<[f64; 3]> = (0..3)
        .map(|i| {
            let a = &v["tool_frame_base"][i];
            [0, 1, 2].map(|k| a[k].as_f64().unwrap())
        })
        .collect();
    for i in 0..3 {
        for j in 0..3 {
            let dot: f64 = (0..3).map(|k| axes[i][k] * axes[j][k]).sum();
            assert!((dot - f64::from(u8::from(i == j))).abs() < 1e-12);
        }
    }
    // The tool point is 150 mm from A along the platform's w axis.
    let p: Vec<f64> = (0..3)
        .map(|k| v["tool_point_base_mm"][k].as_f64().unwrap())
        .collect();
    for k in 0..3 {
        assert!((p[k] - 150.0 * axes[2][k]).abs() < 1e-9, "{p:?}");
    }
    let (direct, modal) = (&v["direct"], &v["modal"]);
    let mut largest: f64 = 0.0;
    let mut gap: f64 = 0.0;
    for l in 0..lines {
        for o in 0..3 {
            for i in 0..3 {
                let (a, b) = (entry(direct, l, o, i), entry(modal, l, o, i));
                largest = largest.max(a.0.hypot(a.1));
                gap = gap.max((a.0 - b.0).hypot(a.1 - b.1));
                // Reciprocity (Maxwell-Betti), to rounding of the line's largest entry.
                let t = entry(direct, l, i, o);
                let line_max = (0..9)
                    .map(|k| {
                        let e = entry(direct, l, k / 3, k % 3);
                        e.0.hypot(e.1)
                    })
                    .fold(0.0, f64::max);
                assert!((a.0 - t.0).hypot(a.1 - t.1) <= 1e-10 * line_max);
                // Passive: the driving-point receptance dissipates, Im H_ii <= 0.
                if o == i {
                    assert!(a.1 <= 0.0);
                }
            }
        }
    }
    assert!(
        gap < 1e-9 * largest,
        "direct vs modal {gap:e} of {largest:e}"
    );
    assert!(!direct["peaks"].as_array().unwrap().is_empty());
    for f in v["twin_frac_xx_yy_zz"].as_array().unwrap() {
        // The twin at N = 10 against the FE: its lumping bias keeps FRAC under 1 (measured
        // 0.998 on this machine); 0.99 fails a resonance moved by a tenth of its bandwidth.
        assert!(f.as_f64().unwrap() > 0.99, "{f}");
    }
    for f in v["hammer"]["frac_xx_yy_zz"].as_array().unwrap() {
        // The rapier hammer test against the FE at the window's s: measured 0.9997 and above
        // on the prototype; 0.999 leaves the trapezoid's and the integrator's share.
        assert!(f.as_f64().unwrap() > 0.999, "{f}");
    }
}

/// Mobility is i w times the receptance, accelerance -w^2 times it, line by line.
#[test]
fn the_forms_are_the_receptance_times_i_omega() {
    let run = |form: &str| {
        json(&covalid(&[
            "frf",
            "--pose",
            "0,20,775",
            "--lines",
            "9",
            "--no-twin",
            "--form",
            form,
            "--json",
        ]))
    };
    let (h, y, a) = (run("receptance"), run("mobility"), run("accelerance"));
    assert_eq!(y["unit"], "m/(s N)");
    assert_eq!(a["unit"], "m/(s^2 N)");
    let f: Vec<f64> = h["frequencies_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    for (l, f) in f.iter().enumerate() {
        let w = std::f64::consts::TAU * f;
        let (hr, hi) = entry(&h["direct"], l, 0, 0);
        let (yr, yi) = entry(&y["direct"], l, 0, 0);
        let (ar, ai) = entry(&a["direct"], l, 0, 0);
        let scale = hr.hypot(hi);
        assert!(
            (yr + w * hi).abs() <= 1e-12 * w * scale && (yi - w * hr).abs() <= 1e-12 * w * scale
        );
        assert!((ar + w * w * hr).abs() <= 1e-12 * w * w * scale);
        assert!((ai + w * w * hi).abs() <= 1e-12 * w * w * scale);
    }
}

/// Refusals: a band above what the mesh resolves, zero lines, a scenario without damping, an
/// existing PNG kept without --force.
#[test]
fn bad_input_is_refused_with_the_field() {
    let bad = |args: &[&str], needle: &str| {
        let o = covalid(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(e.contains(needle), "{args:?}: {e}");
    };
    bad(&["frf", "--band", "10,50000", "--no-twin"], "--band");
    bad(&["frf", "--lines", "0"], "--lines");
    bad(&["frf", "--band", "300,100"], "--band");
    let undamped = root().join("scenarios/a3-analytical-soft-s-joints.toml");
    bad(
        &["frf", undamped.to_str().unwrap(), "--no-twin"],
        "no damping",
    );
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("user.png");
    std::fs::write(&png, b"the user's").unwrap();
    bad(
        &[
            "frf",
            "--no-twin",
            "--lines",
            "5",
            "--png",
            png.to_str().unwrap(),
        ],
        "kept",
    );
    assert_eq!(std::fs::read(&png).unwrap(), b"the user's");
}
