//! `covalid map` and `covalid sweep` as a user runs them: what they compute (held to the dense
//! FE solution and to physics), what they write, and how they refuse bad input; and a map of
//! the 3-PRS head (rails, carriages, their strokes).

use crate::common::{covalid_in, root};
use covalid_model::{ModalParams, Params, analyze, params::pose_deg_mm};
use serde_json::Value;

fn json(out: &std::process::Output) -> Value {
    assert!(
        out.status.success(),
        "exit {:?}: {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON on stdout")
}

fn f64s(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// An 11 x 11 grid keeps the 81 points with i^2 + j^2 <= 25 (i, j = -5..5; Gauss's circle
/// count), every frequency is the dense FE solution's at that pose, and the reported extremes
/// are the extremes of the points.
#[test]
fn map_points_are_the_fe_frequencies() {
    let logs = tempfile::tempdir().unwrap();
    let out = covalid_in(
        &[
            "map",
            "--grid",
            "11",
            "--modes",
            "3",
            "--json",
            "--no-files",
        ],
        logs.path(),
    );
    let doc = json(&out);
    let points = doc["points"].as_array().unwrap();
    assert_eq!(points.len(), 81);
    assert_eq!(doc["grid"], 11);
    let params = Params::prototype();
    for (k, p) in points.iter().enumerate() {
        let (psi, theta) = (
            p["psi_deg"].as_f64().unwrap(),
            p["theta_deg"].as_f64().unwrap(),
        );
        let (tx, ty) = (
            p["theta_x_deg"].as_f64().unwrap(),
            p["theta_y_deg"].as_f64().unwrap(),
        );
        // The plot coordinates are theta (cos psi, sin psi) (spec §1).
        assert!((tx - theta * psi.to_radians().cos()).abs() < 1e-9);
        assert!((ty - theta * psi.to_radians().sin()).abs() < 1e-9);
        assert!(theta <= 40.0 + 1e-9);
        let f = f64s(&p["frequencies_hz"]);
        // Every seventh point and the symmetric centre against the dense path (all 81 take a
        // few seconds unoptimised).
        if k % 7 == 0 || theta == 0.0 {
            let dense = analyze(
                &params,
                &pose_deg_mm(psi, theta, 775.0),
                &ModalParams { modes: 3 },
            )
            .unwrap();
            // Both solvers are accurate to about 1e-12 relative (model/tests/structured.rs);
            // the JSON carries full precision.
            for (j, (fj, g)) in f.iter().zip(&dense.modes.frequencies_hz).enumerate() {
                assert!(
                    ((fj - g) / g).abs() < 1e-9,
                    "point {k} mode {j}: {fj} vs {g}"
                );
            }
        }
    }
    for e in doc["extremes"].as_array().unwrap() {
        let j = e["mode"].as_u64().unwrap() as usize - 1;
        let values: Vec<f64> = points
            .iter()
            .map(|p| f64s(&p["frequencies_hz"])[j])
            .collect();
        let min = values.iter().copied().fold(f64::INFINITY, f64::min);
        let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(e["min_hz"].as_f64().unwrap(), min);
        assert_eq!(e["max_hz"].as_f64().unwrap(), max);
    }
}

/// The default run writes its CSV, JSON, PNGs and recording into a fresh folder under the logs
/// folder, and a second run does not reuse it.
#[test]
fn map_writes_every_output_and_never_reuses_a_folder() {
    let logs = tempfile::tempdir().unwrap();
    for (run, folder) in [
        (1, "a3-prototype-map-z775-theta40-grid9"),
        (2, "a3-prototype-map-z775-theta40-grid9-2"),
    ] {
        let out = covalid_in(&["map", "--grid", "9"], logs.path());
        assert!(
            out.status.success(),
            "run {run}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let dir = logs.path().join(folder);
        for f in ["map.csv", "map.json", "map-f1.png", "map-f2.png", "map.rrd"] {
            let meta = std::fs::metadata(dir.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
            assert!(meta.len() > 0, "{f} is empty");
        }
        let png = std::fs::read(dir.join("map-f1.png")).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        let csv = std::fs::read_to_string(dir.join("map.csv")).unwrap();
        // 9 x 9 grid: i^2 + j^2 <= 16 for i, j = -4..4 keeps 49 points, plus the header.
        assert_eq!(csv.lines().count(), 50);
        assert!(csv.starts_with("theta_x_deg,theta_y_deg,psi_deg,theta_deg,f1_hz,f2_hz,reachable"));
    }
}

/// Bad input exits with code 2 and names the flag, the value and what is allowed; an existing
/// output is not replaced without --force.
#[test]
fn map_refuses_bad_input_and_keeps_existing_files() {
    let logs = tempfile::tempdir().unwrap();
    for (args, needle) in [
        (
            vec!["map", "--theta-max", "95", "--no-files"],
            "--theta-max = 95",
        ),
        (
            vec!["map", "--z", "2000", "--no-files"],
            "--z / --theta-max",
        ),
        (vec!["map", "--z", "2000", "--no-files"], "z = 2000 mm"),
        (vec!["map", "--z", "1140", "--no-files"], "unreachable"),
        (vec!["map", "--grid", "1", "--no-files"], "--grid"),
        // 2 x 2 has no point inside the disc.
        (vec!["map", "--grid", "2", "--no-files"], "--grid"),
        (
            vec!["sweep", "--lambda-max", "1e4", "--no-files"],
            "--lambda-max = 10000",
        ),
        (vec!["map", "--modes", "0", "--no-files"], "--modes"),
        (
            vec!["sweep", "--lambda-min", "0", "--no-files"],
            "--lambda-min = 0",
        ),
        (
            vec!["sweep", "--rb-min", "400", "--rb-max", "300", "--no-files"],
            "--rb-min = 400",
        ),
    ] {
        let out = covalid_in(&args, logs.path());
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
    let dir = logs.path().join("mine");
    std::fs::create_dir(&dir).unwrap();
    std::fs::write(dir.join("map.csv"), "my own data").unwrap();
    let out = covalid_in(
        &["map", "--grid", "5", "--out", dir.to_str().unwrap()],
        logs.path(),
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--force"));
    assert_eq!(
        std::fs::read_to_string(dir.join("map.csv")).unwrap(),
        "my own data"
    );
}

/// f1min against a stiffness scale: stiffer joints can only raise the frequencies (Rayleigh's
/// quotient is monotone in K), the curve passes through the nominal design at lambda = 1, and
/// f1min is the minimum of the map on the same grid.
#[test]
fn sweep_is_monotone_in_stiffness_and_meets_the_map() {
    let logs = tempfile::tempdir().unwrap();
    let out = covalid_in(
        &[
            "sweep",
            "--kind",
            "joints",
            "--grid",
            "7",
            "--lambda-steps",
            "4",
            "--json",
            "--no-files",
        ],
        logs.path(),
    );
    let doc = json(&out);
    let nominal = doc["nominal_f1min_hz"].as_f64().unwrap();
    let curves = doc["curves"].as_array().unwrap();
    assert_eq!(curves.len(), 2);
    for c in curves {
        let pts = c["points"].as_array().unwrap();
        // 4 log-spaced values from 0.1 to 5, and lambda = 1 added.
        assert_eq!(pts.len(), 5);
        let f: Vec<f64> = pts
            .iter()
            .map(|p| p["f1min_hz"].as_f64().unwrap())
            .collect();
        for w in f.windows(2) {
            assert!(w[1] > w[0], "{}: not increasing: {f:?}", c["name"]);
        }
        let at_one = pts
            .iter()
            .find(|p| p["x"].as_f64().unwrap() == 1.0)
            .expect("lambda = 1 is in the sweep");
        assert_eq!(at_one["f1min_hz"].as_f64().unwrap(), nominal);
    }
    let map = json(&covalid_in(
        &["map", "--grid", "7", "--modes", "1", "--json", "--no-files"],
        logs.path(),
    ));
    assert_eq!(map["extremes"][0]["min_hz"].as_f64().unwrap(), nominal);
}

/// The sensitivity of f1min: Eq. 15 at the map's minimum equals the central difference of
/// the whole map's minimum, for a geometry parameter (the minimum's pose itself moves the
/// limbs) and a joint stiffness. Step 1e-4 relative: truncation O(h^2) ~ 1e-8 of the
/// derivative, rounding ~ 1e-13 / 1e-4 = 1e-9; the minimum stays at its grid point over
/// +-h, so the difference of minima is the difference of f1 there. 1e-5 relative leaves room
/// for both and for Eq. 15's own semi-analytic matrix derivatives (sensitivity_fd.rs).
#[test]
fn f1min_sensitivity_is_the_derivative_of_the_map_minimum() {
    use covalid_model::{
        sensitivity::{JointRef, LimbScalar, LimbSet, Parameter},
        structured::KrylovParams,
        workplane::{Grid, frequencies},
    };
    let logs = tempfile::tempdir().unwrap();
    let doc = json(&covalid_in(
        &[
            "sensitivity",
            "--f1min",
            "--grid",
            "9",
            "--modes",
            "1",
            "--json",
            "--parameter",
            "limb.base_joint.r_mm",
            "--parameter",
            "limb.platform_joint.translational.short_axis.x_n_per_um",
        ],
        logs.path(),
    ));
    let min = &doc["work_plane_minimum"];
    let grid = Grid {
        z_m: 0.775,
        theta_max_rad: 40f64.to_radians(),
        points_per_side: 9,
    };
    let points = grid.points().unwrap();
    let f1min = |p: &Params| {
        frequencies(p, &points, 1, &KrylovParams::frequencies_only(), &|| {})
            .unwrap()
            .iter()
            .map(|f| f[0])
            .fold(f64::INFINITY, f64::min)
    };
    let base = Params::prototype();
    let every = LimbSet(0b111);
    // The same solver on the same grid: identical to the last bit.
    assert_eq!(min["f1min_hz"].as_f64().unwrap(), f1min(&base));
    let params = doc["poses"][0]["parameters"].as_array().unwrap();
    // (parameter, SI units per the field's unit)
    for (k, (parameter, si_per_unit)) in [
        (
            Parameter::Limbs {
                limbs: every,
                scalar: LimbScalar::JointPoint {
                    joint: JointRef::Base,
                    axis: 0,
                },
            },
            1e-3,
        ),
        (
            Parameter::Limbs {
                limbs: every,
                scalar: LimbScalar::Spring {
                    joint: JointRef::Platform,
                    rotational: false,
                    component: 0,
                    axis: 0,
                },
            },
            1e6,
        ),
    ]
    .into_iter()
    .enumerate()
    {
        let v = parameter.get(&base);
        let h = 1e-4 * v;
        let (mut plus, mut minus) = (base.clone(), base.clone());
        parameter.set(&mut plus, v + h);
        parameter.set(&mut minus, v - h);
        let fd = (f1min(&plus) - f1min(&minus)) / (2.0 * h) * si_per_unit;
        let reported = params[k]["dfreq_per_unit"][0].as_f64().unwrap();
        assert!(
            ((reported - fd) / fd).abs() < 1e-5,
            "{}: Eq. 15 {reported} vs FD of the minimum {fd}",
            params[k]["field"]
        );
    }
}

/// Marked poses are reported with their reasons, counted, and left out of the extremes only
/// when asked: the minima over the reachable points are then the minima of those points.
#[test]
fn unreachable_poses_are_marked_and_can_be_excluded() {
    let logs = tempfile::tempdir().unwrap();
    let run = |extra: &[&str]| {
        let mut args = vec!["map", "--grid", "11", "--json", "--no-files"];
        args.extend_from_slice(extra);
        json(&covalid_in(&args, logs.path()))
    };
    let all = run(&[]);
    let points = all["points"].as_array().unwrap();
    let marked: Vec<&Value> = points.iter().filter(|p| p["reachable"] == false).collect();
    assert_eq!(
        all["unreachable_count"].as_u64().unwrap() as usize,
        marked.len()
    );
    // The prototype's default [reach] rules mark limb-platform interference at large tilts
    // (ARCHITECTURE.md, "Reachability"); each marked point says why.
    assert!(!marked.is_empty());
    for p in &marked {
        assert!(!p["marks"].as_array().unwrap().is_empty());
        // The platform plate is reached only at large tilts: theta >= 30 deg on the 41 x 41
        // grid; 20 deg leaves room for this coarser grid's points, and a mark near home
        // would be a wrong one.
        assert!(p["theta_deg"].as_f64().unwrap() >= 20.0);
    }
    let excluded = run(&["--exclude-unreachable"]);
    for (j, e) in excluded["extremes"].as_array().unwrap().iter().enumerate() {
        let reachable: Vec<f64> = points
            .iter()
            .filter(|p| p["reachable"] == true)
            .map(|p| f64s(&p["frequencies_hz"])[j])
            .collect();
        let min = reachable.iter().copied().fold(f64::INFINITY, f64::min);
        assert_eq!(e["min_hz"].as_f64().unwrap(), min);
    }
}

/// The r_b sweep changes r_b and, under the proportional rule, r_p and H with it: at the
/// nominal r_b both rules give the nominal design's f1min exactly, and away from it they
/// differ (the proportional rule moves the plane).
#[test]
fn rb_sweep_applies_its_rule() {
    let logs = tempfile::tempdir().unwrap();
    let run = |rule: &str| {
        json(&covalid_in(
            &[
                "sweep",
                "--kind",
                "rb",
                "--rb-min",
                "314",
                "--rb-max",
                "350",
                "--rb-steps",
                "2",
                "--rb-rule",
                rule,
                "--grid",
                "5",
                "--json",
                "--no-files",
            ],
            logs.path(),
        ))
    };
    let (fixed, prop) = (run("fixed"), run("proportional"));
    let points = |d: &Value| d["curves"][0]["points"].as_array().unwrap().clone();
    for d in [&fixed, &prop] {
        assert_eq!(
            points(d)[0]["f1min_hz"].as_f64().unwrap(),
            d["nominal_f1min_hz"].as_f64().unwrap()
        );
    }
    assert_eq!(points(&fixed)[1]["z_mm"].as_f64().unwrap(), 775.0);
    // H scales with r_b: 775 * 350 / 314.
    let z = points(&prop)[1]["z_mm"].as_f64().unwrap();
    assert!((z - 775.0 * 350.0 / 314.0).abs() < 1e-9, "{z}");
    assert_ne!(points(&fixed)[1]["f1min_hz"], points(&prop)[1]["f1min_hz"]);
}

/// A map of the 3-PRS head (its rails' strokes given per limb, `limb.rail.stroke_mm`): every
/// frequency is the dense FE solution of the scenario's machine at that pose, the extremes are
/// the points', and the carriages stay within their strokes over the whole work plane (it asks
/// q from -148.4 to +173.0 mm of the rails' -175 to +175, docs/machines.md), so no point is
/// marked for its stroke.
///
/// The scenario gives no `[workspace] stroke_mm`: every limb has its own, and the workspace's
/// stroke rule is not needed.
#[test]
fn a_map_of_the_3_prs() {
    let logs = tempfile::tempdir().unwrap();
    let path = root().join("scenarios/z3-3prs.toml");
    let scenario = covalid::scenario::load_file(&path).unwrap();
    assert!(
        scenario.stroke_m.is_none(),
        "the scenario should rely on its limbs' own strokes"
    );
    let doc = json(&covalid_in(
        &[
            "map",
            path.to_str().unwrap(),
            "--grid",
            "11",
            "--modes",
            "2",
            "--json",
            "--no-files",
        ],
        logs.path(),
    ));
    assert_eq!(doc["machine"]["topology"], "3-PRS");
    let points = doc["points"].as_array().unwrap();
    assert_eq!(points.len(), 81);
    for (k, p) in points.iter().enumerate() {
        let marks: Vec<&str> = p["marks"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| m.as_str().unwrap())
            .collect();
        assert!(
            !marks.iter().any(|m| m.contains("stroke")),
            "point {k}: {marks:?}"
        );
        assert_eq!(p["reachable"] == true, marks.is_empty(), "point {k}");
        if k % 7 == 0 || p["theta_deg"] == 0.0 {
            let (psi, theta) = (
                p["psi_deg"].as_f64().unwrap(),
                p["theta_deg"].as_f64().unwrap(),
            );
            let dense = analyze(
                &scenario.params,
                &pose_deg_mm(psi, theta, 775.0),
                &ModalParams { modes: 2 },
            )
            .unwrap();
            for (j, (f, g)) in f64s(&p["frequencies_hz"])
                .iter()
                .zip(&dense.modes.frequencies_hz)
                .enumerate()
            {
                assert!(((f - g) / g).abs() < 1e-9, "point {k} mode {j}: {f} vs {g}");
            }
        }
    }
    for e in doc["extremes"].as_array().unwrap() {
        let j = e["mode"].as_u64().unwrap() as usize - 1;
        let values: Vec<f64> = points
            .iter()
            .map(|p| f64s(&p["frequencies_hz"])[j])
            .collect();
        assert_eq!(
            e["min_hz"].as_f64().unwrap(),
            values.iter().copied().fold(f64::INFINITY, f64::min)
        );
        assert_eq!(
            e["max_hz"].as_f64().unwrap(),
            values.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        );
    }
    // The lateral pair is highest at home and falls with the tilt (as the A3's does): f1 from
    // 43.86 Hz at home to 39.18 Hz at the rim (psi 0).
    let max = &doc["extremes"][0]["max_at"];
    assert_eq!(max["theta_deg"], 0.0);
}
