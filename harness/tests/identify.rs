//! `covalid identify` (issue 23, harness side): the twin identified by the same estimator
//! against its own modes, the command as a user runs it, its files read back by `correlate`'s
//! and `update`'s readers, bad input, and a whole campaign (measure, identify, update).

use std::path::{Path, PathBuf};

use covalid::{
    identify::twin::{TwinCheck, twin_check},
    scenario,
};

use crate::common::{covalid_in, root};

/// The largest |relative error| over the paired twin poles `which` of a source.
fn worst(
    c: &TwinCheck,
    source: &str,
    which: &dyn Fn(usize) -> bool,
    err: &dyn Fn(
        &covalid::identify::twin::Pairing,
        &[covalid::identify::twin::TwinPole],
    ) -> Option<f64>,
) -> (f64, usize) {
    let s = c.sources.iter().find(|s| s.name == source).unwrap();
    let mut w: f64 = 0.0;
    let mut missed = 0;
    for p in s.pairs.iter().filter(|p| which(p.twin)) {
        match err(p, &c.twin) {
            Some(e) => w = w.max(e.abs()),
            None => missed += 1,
        }
    }
    (w, missed)
}

fn show(c: &TwinCheck) {
    eprintln!(
        "== {} at {:?}: tau {:.5} s, band {:.2} to {:.2} Hz, damped {}",
        c.scenario, c.pose, c.tau_s, c.band_hz.0, c.band_hz.1, c.damped
    );
    for (k, t) in c.twin.iter().enumerate() {
        let row: Vec<String> = c
            .sources
            .iter()
            .map(|s| {
                let p = &s.pairs[k];
                match (p.freq_error(&c.twin), p.damping_error(&c.twin)) {
                    (Some(df), Some(dz)) => format!(
                        "{}: df {df:+.2e} dz {dz:+.2e}{}",
                        s.name,
                        if p.coincident { " (2?)" } else { "" }
                    ),
                    _ => format!("{}: missed", s.name),
                }
            })
            .collect();
        eprintln!(
            "  twin {k}: {:.4} Hz (undamped {:.4}), zeta {:.5} | {}",
            t.freq_hz,
            t.undamped_hz,
            t.damping_ratio,
            row.join(" | ")
        );
    }
}

/// The bias survey over the suite (one pose a scenario: its last, off the symmetric home).
#[test]
fn the_twin_by_the_same_estimator() {
    let dir = root().join("scenarios");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        // The analytical limiting cases put the first mode near 1 Hz (soft joints): a record
        // of ten periods is then minutes of rapier time, for scenarios that exist to meet a
        // closed form, not to be hammered.
        .filter(|p| !p.to_string_lossy().contains("analytical"))
        .collect();
    files.sort();
    for f in files {
        let s = scenario::load(f.to_str().unwrap()).unwrap();
        let pose = *s.poses.last().unwrap();
        let t0 = std::time::Instant::now();
        let c = match twin_check(&s, &pose, 1.0, 1) {
            Ok(c) => c,
            Err(e) => {
                eprintln!("== {}: {e}", s.name);
                continue;
            }
        };
        show(&c);
        eprintln!("  ({:.1} s)", t0.elapsed().as_secs_f64());
        let low = |t: usize| t < 2;
        let (df, missed) = worst(&c, "linear", &low, &|p, t| p.freq_error(t));
        let (dz, _) = worst(&c, "linear", &low, &|p, t| p.damping_error(t));
        assert_eq!(
            missed, 0,
            "{}: a lowest pole missed from the exact receptance",
            c.scenario
        );
        assert!(df < 1e-3, "{}: {df:e}", c.scenario);
        assert!(dz < 0.06, "{}: {dz:e}", c.scenario);
        let first = |t: usize| t == 0;
        let (df, missed) = worst(&c, "rapier", &first, &|p, t| p.freq_error(t));
        if c.scenario.starts_with("a3-") {
            assert_eq!(missed, 0, "{}", c.scenario);
            assert!(df < 1e-2, "{}: {df:e}", c.scenario);
        } else if c.scenario == "z3-3prs" {
            // FIXME: the 3-PRS's rapier hammer test gives no pole within 2 % of its three
            // lowest. Found this round: its poles move by tens of percent with rapier's
            // Gauss-Seidel sweeps: at the 2 this test's rig takes the lowest identified mode is
            // 51.20 Hz (22 % above the twin's 41.80 Hz at (60, 40, 775)); at 4, 31.63, 34.91
            // and 61.33 Hz (24 to 28 % below the twin's 41.80, 46.34, 85.59 Hz). Not the band,
            // the window, tau, the lines or the record: the exact receptance on the same lines
            // under the same window gives them within 1.3e-3. Not the step: `run`'s impulse
            // test of the same twin at the same step, without the machine's dampers, rings
            // within 0.3 % at 2 sweeps and 0.016 % at 4. So the velocity solver has not
            // converged on the damped springs (c = 2 zeta k / omega at 100 Hz on every joint
            // and rail: c / k = 9.5e-5 s, 63 times the substep); whether more sweeps converge
            // it was not measured this round. `measure --frf` and `frf`'s hammer test of the
            // 3-PRS share it.
            let (_, missed) = worst(&c, "rapier", &|t| t < 3, &|p, t| p.freq_error(t));
            assert_eq!(missed, 3, "{}: fixed? then assert its errors", c.scenario);
            let rapier = c.sources.iter().find(|s| s.name == "rapier").unwrap();
            let lowest = rapier.identification.id.modes[0].freq_hz;
            assert!(
                (lowest / c.twin[0].freq_hz - 1.0).abs() > 0.2,
                "{}: the lowest rapier mode {lowest} Hz is no longer 20 % or more from the \
                 twin's {} Hz: fixed?",
                c.scenario,
                c.twin[0].freq_hz
            );
        }
        assert!(
            c.damped,
            "{}: the suite's machines all have dampers",
            c.scenario
        );
    }
}

/// `run`'s impulse test identified by the same estimator, where the test is damped
/// (`verification::identified`): the prototype at (60, 40, 775) with the twin's
/// stiffness-proportional damping `twin.damping_ratio = 0.002` at its first mode (the suite's
/// tests are undamped). Each compared mode's reference is the twin's complex mode under
/// c = beta k, zeta_j = beta omega_j / 2 exactly; its pLSCF frequency and damping rows must be
/// there and pass the scenario's tolerances (the damping's absolute: rapier dissipates of its
/// own, which the identified damping must show as a positive excess), and the undamped default
/// must have no damping row (its damping is reported, not judged).
#[test]
fn the_impulse_test_identified_with_its_damping() {
    use covalid::verification::pose::validate_pose;
    let mut s = scenario::load("a3-prototype").unwrap();
    let pose = covalid::scenario::PoseSpec {
        psi_deg: 60.0,
        theta_deg: 40.0,
        z_mm: 775.0,
    };
    let undamped = validate_pose(&s, &pose).unwrap();
    s.twin.damping_ratio = 0.002;
    let v = validate_pose(&s, &pose).unwrap();
    let beta = v.config.as_ref().unwrap().sim.stiffness_damping_s;
    assert!(beta > 0.0);
    let pairs: Vec<_> = v
        .verdict
        .modes
        .iter()
        .zip(&undamped.verdict.modes)
        .collect();
    // Every mode's numbers first (the README and the tolerance's reason quote them).
    for (m, u) in &pairs {
        eprintln!(
            "mode {}: f {:.3} Hz: zeta {:.6}, pLSCF {:?} (gap {:?}), f gap {:?} % | undamped \
             test: zeta {:?}, f gap {:?} %",
            m.mode,
            m.twin_eigen_hz.unwrap(),
            m.twin_test_damping_ratio.unwrap(),
            m.twin_plscf_damping_ratio,
            m.plscf_damping_gap,
            m.plscf_gap_pct,
            u.twin_plscf_damping_ratio,
            u.plscf_gap_pct,
        );
    }
    for (m, u) in pairs {
        let f0 = m.twin_eigen_hz.unwrap();
        let zeta = m.twin_test_damping_ratio.unwrap();
        assert!((zeta / (0.5 * beta * std::f64::consts::TAU * f0) - 1.0).abs() < 1e-12);
        for q in [
            format!("f{}: twin pLSCF", m.mode),
            format!("zeta{}: |twin pLSCF", m.mode),
        ] {
            let c = m.checks.iter().find(|c| c.quantity.starts_with(&q));
            assert!(c.is_some_and(|c| c.pass), "{q}: {c:?}");
        }
        // The identified damping sits above the twin's own, by what rapier dissipates.
        assert!(m.plscf_damping_gap.unwrap() > 0.0, "mode {}", m.mode);
        assert!(
            !u.checks.iter().any(|c| c.quantity.starts_with("zeta")),
            "an undamped test's damping is not judged: {:?}",
            u.checks
        );
        assert!(u.twin_test_damping_ratio.is_none());
    }
}

// ---- The command on closed-form FRFs ----

use covalid::calibration::uff58::{self, FrfForm, FrfRecord, UffDirection};
use nalgebra::Complex;

/// Three modes of unit modal mass at node 1 (X, Y, Z): frequencies, damping ratios, shapes.
const F_HZ: [f64; 3] = [50.0, 80.0, 120.0];
const ZETA: [f64; 3] = [0.01, 0.02, 0.015];
const PHI: [[f64; 3]; 3] = [[1.0, 0.3, -0.2], [-0.4, 1.0, 0.5], [0.2, -0.6, 1.0]];

/// The receptance H_oi at the Laplace variable s.
fn h(o: usize, i: usize, s: Complex<f64>) -> Complex<f64> {
    (0..3)
        .map(|r| {
            let w = std::f64::consts::TAU * F_HZ[r];
            PHI[r][o] * PHI[r][i] / (s * s + 2.0 * ZETA[r] * w * s + w * w)
        })
        .sum()
}

/// The nine records at `lines`, in `form` (receptance, mobility s H or accelerance s^2 H at s =
/// 1 / tau + i w), with the pose, window and axes lines.
fn records(lines: &[f64], tau_s: Option<f64>, form: FrfForm, pose: bool) -> Vec<FrfRecord> {
    let dir = [
        UffDirection::PlusX,
        UffDirection::PlusY,
        UffDirection::PlusZ,
    ];
    let mut out = Vec::new();
    for i in 0..3 {
        for o in 0..3 {
            let values = lines
                .iter()
                .map(|&f| {
                    let s = Complex::new(tau_s.map_or(0.0, |t| 1.0 / t), std::f64::consts::TAU * f);
                    let k = match form {
                        FrfForm::Receptance => Complex::new(1.0, 0.0),
                        FrfForm::Mobility => s,
                        FrfForm::Accelerance => s * s,
                    };
                    h(o, i, s) * k
                })
                .collect();
            let mut notes = vec![
                match tau_s {
                    None => "window none".to_string(),
                    Some(t) => format!("window exponential tau_s {t:e}"),
                },
                "axes base".to_string(),
            ];
            if pose {
                notes.insert(0, "pose 0 0 775".to_string());
            }
            out.push(FrfRecord {
                response_node: 1,
                response_direction: dir[o],
                reference_node: 1,
                reference_direction: dir[i],
                form,
                frequencies_hz: lines.to_vec(),
                values,
                id: format!("closed form H{o}{i}"),
                notes,
            });
        }
    }
    out
}

fn lines(n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| 20.0 + 130.0 * k as f64 / (n - 1) as f64)
        .collect()
}

fn write(dir: &Path, name: &str, r: &[FrfRecord]) -> String {
    let p = dir.join(name);
    uff58::write58(&p, r).unwrap();
    p.display().to_string()
}

fn run(args: &[&str], dir: &Path) -> (Option<i32>, String, String) {
    let o = covalid_in(args, dir);
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// The closed form identified through the command: frequencies and damping ratios, the
/// frequencies file as `update` reads it, the shapes at sensors (CSV and UFF) against the
/// closed-form shapes, the JSON against its schema; mobility and accelerance records and an
/// exponential window give the same modes.
#[test]
fn closed_form_modes_through_the_command() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let f = lines(601);
    let rec = write(d, "h.unv", &records(&f, None, FrfForm::Receptance, true));
    let sensors = d.join("sensors.csv");
    std::fs::write(
        &sensors,
        "sensor,node,body,position_1_mm,position_2_mm,position_3_mm,direction_1,direction_2,direction_3\n\
         x,1,platform,0,0,0,1,0,0\ny,1,platform,0,0,0,0,1,0\nz,1,platform,0,0,0,0,0,1\n",
    )
    .unwrap();
    let at = |n: &str| d.join(n).display().to_string();
    let (code, stdout, stderr) = run(
        &[
            "identify",
            &rec,
            "a3-prototype",
            "--json",
            "--out",
            &at("f.csv"),
            "--sensors",
            sensors.to_str().unwrap(),
            "--shapes-out",
            &at("s.csv"),
            "--uff-out",
            &at("m.unv"),
            "--png",
            &at("chart.png"),
            "--no-rrd",
        ],
        d,
    );
    assert_eq!(code, Some(0), "{stderr}");
    let json: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let modes = json["poses"][0]["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 3, "{modes:#?}");
    for (r, m) in modes.iter().enumerate() {
        let fr = m["frequency_hz"].as_f64().unwrap();
        let z = m["damping_ratio"].as_f64().unwrap();
        eprintln!(
            "mode {r}: {:.3e} {:.3e}",
            fr / F_HZ[r] - 1.0,
            z / ZETA[r] - 1.0
        );
        // The universal file writes the abscissae to six digits (E13.5: the minimum and the
        // increment each within 5e-6 of themselves), which moves the lines and so the poles.
        assert!((fr / F_HZ[r] - 1.0).abs() < 5e-6, "{fr}");
        assert!((z / ZETA[r] - 1.0).abs() < 1e-4, "{z}");
        assert!(m["mpc"].as_f64().unwrap() > 1.0 - 1e-9);
        assert_eq!(m["written"], true);
    }
    assert_eq!(json["identified"], true);
    assert!(json["convention"].as_str().unwrap().contains("m/N"));
    assert_eq!(json["poses"][0]["window_removed"]["shift_per_s"], 0.0);
    // The schema.
    let schema: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("docs/schemas/identify.schema.json")).unwrap(),
    )
    .unwrap();
    let v = jsonschema::draft202012::new(&schema).unwrap();
    let errors: Vec<String> = v.iter_errors(&json).map(|e| e.to_string()).collect();
    assert!(errors.is_empty(), "{errors:#?}");
    // The frequencies file as `correlate` and `update` read it.
    let read = covalid::calibration::measured::read_frequencies(&d.join("f.csv")).unwrap();
    assert_eq!(read.len(), 3);
    for (m, want) in read.iter().zip(F_HZ) {
        assert!((m.frequency_hz / want - 1.0).abs() < 5e-6);
        // Noise-free but for the six-digit abscissae: between the floor (1e-6 of the frequency)
        // and 1e-4 of it (measured 1e-5 at 50 Hz; 1 % noise on the twin gives 3e-3).
        eprintln!("std {:.3e} of the frequency", m.std_hz / want);
        assert!(
            m.std_hz >= 1e-6 * want * (1.0 - 1e-9) && m.std_hz < 1e-4 * want,
            "{}",
            m.std_hz
        );
    }
    // The shapes at the sensors (CSV) and at the node (UFF 55, base frame), against PHI.
    let s = covalid::calibration::measured::read_sensors(&sensors).unwrap();
    let shapes = covalid::calibration::measured::read_shapes(&d.join("s.csv"), &s).unwrap();
    let uff = covalid::calibration::uff::read(&d.join("m.unv")).unwrap();
    assert_eq!(uff.modes.len(), 3);
    for r in 0..3 {
        let mac = |v: &[f64]| {
            let dot: f64 = v.iter().zip(PHI[r]).map(|(a, b)| a * b).sum();
            dot * dot
                / (v.iter().map(|a| a * a).sum::<f64>() * PHI[r].iter().map(|a| a * a).sum::<f64>())
        };
        assert!(mac(&shapes[r].values) > 1.0 - 1e-9, "{:?}", shapes[r]);
        let (label, v) = uff.modes[r].values[0];
        assert_eq!(label, 1);
        assert!(mac(&[v.x, v.y, v.z]) > 1.0 - 1e-9, "{v:?}");
    }
    assert!(d.join("chart.png").is_file());
    // The same modes from accelerance records under an exponential window (and mobility).
    for (form, tau) in [
        (FrfForm::Accelerance, Some(0.05)),
        (FrfForm::Mobility, None),
    ] {
        let name = format!("{form:?}.unv");
        let rec = write(d, &name, &records(&f, tau, form, false));
        let (code, stdout, stderr) = run(
            &["identify", &rec, "--pose", "0,0,775", "--json", "--no-rrd"],
            d,
        );
        assert_eq!(code, Some(0), "{stderr}");
        let json: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        let modes = json["poses"][0]["modes"].as_array().unwrap();
        assert_eq!(modes.len(), 3, "{form:?}");
        for (r, m) in modes.iter().enumerate() {
            let fr = m["frequency_hz"].as_f64().unwrap();
            let z = m["damping_ratio"].as_f64().unwrap();
            eprintln!(
                "{form:?} mode {r}: {:.3e} {:.3e}",
                fr / F_HZ[r] - 1.0,
                z / ZETA[r] - 1.0
            );
            assert!((fr / F_HZ[r] - 1.0).abs() < 5e-6, "{form:?} {fr}");
            assert!((z / ZETA[r] - 1.0).abs() < 1e-4, "{form:?} {z}");
        }
    }
}

/// Bad input exits 2 naming the file, the record, the field and the value; an existing output
/// is kept; data with no mode in them exit 1 and write nothing.
#[test]
fn bad_input_and_no_modes() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let f = lines(601);
    let good = records(&f, None, FrfForm::Receptance, true);
    let expect2 = |args: &[&str], words: &[&str]| {
        let (code, _, stderr) = run(args, d);
        assert_eq!(code, Some(2), "{args:?}: {stderr}");
        for w in words {
            assert!(stderr.contains(w), "{args:?}: {w:?} not in {stderr}");
        }
    };
    // A missing pair.
    let p = write(d, "missing.unv", &good[..8]);
    expect2(
        &["identify", &p, "--no-rrd"],
        &["missing.unv", "no FRF of response 1+Z to reference 1+Z"],
    );
    // Different abscissas within a pose.
    let mut other = good.clone();
    other[4].frequencies_hz = lines(600);
    other[4].values.pop();
    let p = write(d, "lines.unv", &other);
    expect2(
        &["identify", &p, "--no-rrd"],
        &["FRF 5", "record 12, abscissae", "600 lines"],
    );
    // An all-zero record.
    let mut zero = good.clone();
    zero[2]
        .values
        .iter_mut()
        .for_each(|v| *v = Complex::new(0.0, 0.0));
    let p = write(d, "zero.unv", &zero);
    expect2(
        &["identify", &p, "--no-rrd"],
        &["zero.unv", "FRF 3", "= 0 at every line"],
    );
    let ok = write(d, "ok.unv", &good);
    // A band with no lines; fewer lines than the order needs; an order out of range.
    expect2(
        &["identify", &ok, "--band", "500,600", "--no-rrd"],
        &["--band 500,600", "holds lines"],
    );
    expect2(
        &["identify", &ok, "--band", "20,22", "--no-rrd"],
        &["--band 20,22", "lines", "--max-order"],
    );
    expect2(
        &["identify", &ok, "--max-order", "1", "--no-rrd"],
        &["--max-order = 1"],
    );
    // No pose line and no --pose; a pose line against --pose.
    let p = write(
        d,
        "nopose.unv",
        &records(&f, None, FrfForm::Receptance, false),
    );
    expect2(
        &["identify", &p, "--no-rrd"],
        &["nopose.unv", "FRF 1", "(pose)", "--pose"],
    );
    expect2(
        &["identify", &ok, "--pose", "0,10,775", "--no-rrd"],
        &["ok.unv", "disagree"],
    );
    // An existing output is kept.
    let out = d.join("kept.csv");
    std::fs::write(&out, "mine\n").unwrap();
    expect2(
        &["identify", &ok, "--out", out.to_str().unwrap(), "--no-rrd"],
        &["kept.csv", "--force"],
    );
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "mine\n");
    // Noise alone: no pole stabilises; exit 1 and nothing written.
    let mut noise = good.clone();
    let mut x: u64 = 7;
    let mut next = || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x as f64 / u64::MAX as f64) - 0.5
    };
    for r in &mut noise {
        for v in &mut r.values {
            *v = Complex::new(next(), next()) * 1e-6;
        }
    }
    let p = write(d, "noise.unv", &noise);
    let fresh = d.join("none.csv");
    let (code, stdout, stderr) = run(
        &["identify", &p, "--out", fresh.to_str().unwrap(), "--no-rrd"],
        d,
    );
    assert_eq!(code, Some(1), "{stdout}\n{stderr}");
    assert!(stderr.contains("no mode identified"), "{stderr}");
    assert!(!fresh.exists());
}

/// The README's campaign: the twin of the prototype with every joint stiffness halved
/// (`a3-prototype-joints-x0.5`, the truth) struck at the tool point at three tilted poses with
/// the default 1 % noise (seed 1), identified, the nominal prototype updated from the
/// identified frequencies alone, and the updated model's two lowest frequencies at three poses
/// that were not measured against the truth's twin at convergence. Measured this round: the
/// nominal model is 27 to 29 % high; the updated one within 0.21 to 0.54 % for f1 and 0.54 to
/// 2.75 % for f2 (the lateral pair's second member, which the tool point's 1 % noise and the
/// rapier test's bias of up to 0.5 % determine least). Asserted: before above 20 %, after
/// under 4 % (the worst measured, 2.75 %, with room for another seed's noise).
#[test]
fn campaign_measure_identify_update() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let at = |n: &str| d.join(n).display().to_string();
    let truth = "scenarios/a3-prototype-joints-x0.5.toml";
    let (code, _, e) = run(
        &[
            "measure",
            "--frf",
            truth,
            "--pose",
            "0,40,775",
            "--pose",
            "120,40,775",
            "--pose",
            "240,40,775",
            "--seed",
            "1",
            "--out",
            &at("soft.unv"),
        ],
        d,
    );
    assert_eq!(code, Some(0), "{e}");
    let (code, stdout, e) = run(
        &[
            "identify",
            &at("soft.unv"),
            "--out",
            &at("soft.csv"),
            "--no-rrd",
        ],
        d,
    );
    assert_eq!(code, Some(0), "{e}");
    eprintln!("{stdout}");
    let (code, _, e) = run(
        &[
            "update",
            "scenarios/a3-prototype.toml",
            "--measured",
            &at("soft.csv"),
            "--out",
            &at("updated.toml"),
            "--no-rrd",
        ],
        d,
    );
    assert_eq!(code, Some(0), "{e}");
    let unmeasured = ["0,0,775", "60,25,775", "300,30,750"];
    let mut args = vec!["measure", truth, "--modes", "2", "--noise-hz", "1e-6"];
    for p in unmeasured {
        args.extend(["--pose", p]);
    }
    let t = at("truth.csv");
    args.extend(["--out", &t]);
    let (code, _, e) = run(&args, d);
    assert_eq!(code, Some(0), "{e}");
    let truth = covalid::calibration::measured::read_frequencies(Path::new(&t)).unwrap();
    let fe = |scenario: &str, pose: &str| -> Vec<f64> {
        let (code, stdout, e) = run(
            &[
                "modes", scenario, "--pose", pose, "--modes", "2", "--json", "--no-rrd",
            ],
            d,
        );
        assert_eq!(code, Some(0), "{e}");
        let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        crate::common::floats(&v["frequencies_hz"], "frequencies_hz")
    };
    let updated = at("updated.toml");
    for (k, pose) in unmeasured.iter().enumerate() {
        let before = fe("scenarios/a3-prototype.toml", pose);
        let after = fe(&updated, pose);
        for j in 0..2 {
            let f = truth[2 * k + j].frequency_hz;
            let (b, a) = (before[j] / f - 1.0, after[j] / f - 1.0);
            eprintln!(
                "{pose} f{}: truth {f:.3} Hz, nominal {:+.2} %, updated {:+.2} %",
                j + 1,
                100.0 * b,
                100.0 * a
            );
            assert!(b.abs() > 0.2, "{pose} f{}: {b}", j + 1);
            assert!(a.abs() < 0.04, "{pose} f{}: {a}", j + 1);
        }
    }
}

/// The MAC of every pair of a `correlate --json` report, pose by pose: (pose's psi, measured
/// mode, FE mode or its cluster, MAC).
fn pair_macs(report: &serde_json::Value) -> Vec<(f64, u64, Vec<u64>, f64)> {
    let mut out = Vec::new();
    for p in report["poses"].as_array().unwrap() {
        for x in p["pairs"].as_array().unwrap() {
            assert_eq!(x["paired_by"], "shape", "{x:#}");
            let fe = match x["fe_cluster"].as_array().unwrap().as_slice() {
                [] => vec![x["fe_mode"].as_u64().expect("paired")],
                c => c.iter().map(|m| m.as_u64().unwrap()).collect(),
            };
            out.push((
                p["pose"]["psi_deg"].as_f64().unwrap(),
                x["measured_mode"].as_u64().unwrap(),
                fe,
                x["mac"].as_f64().expect("a MAC: the shape was measured"),
            ));
        }
    }
    out
}

/// Issue 23 item 1, the shapes where `correlate` reads them, end to end: the prototype's twin
/// struck at the tool point at two tilted poses (`measure --frf`, 1 % noise, seed 1; the tool
/// point is node 1 at both, as `scenarios/sensors/tool-point.csv` names it), identified with
/// that sensor set (`identify --sensors --shapes-out --uff-out`), and correlated with the FE
/// model of the same scenario through the shapes CSV and through the universal file.
///
/// Asserted: both routes read (before this round the second pose's records were node 2, and
/// `identify` refused the sensor set there); every located mode pairs by shape; the lateral
/// pair's two modes pair with the FE's two lowest, one each, at a MAC of at least
/// [`LATERAL_MIN_MAC`]; the two routes give the same MACs to 1e-4 (the universal file's six
/// digits). The tool point's three directions are all the sensors there are, so a MAC here
/// tells the platform's lateral modes apart (their shapes at the tool point are nearly
/// orthogonal) but says little of modes the tool point barely moves.
#[test]
fn campaign_with_shapes_measure_identify_correlate() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let at = |n: &str| d.join(n).display().to_string();
    let sensors = "scenarios/sensors/tool-point.csv";
    let (code, _, e) = run(
        &[
            "measure",
            "--frf",
            "a3-prototype",
            "--pose",
            "0,40,775",
            "--pose",
            "120,40,775",
            "--seed",
            "1",
            "--out",
            &at("t.unv"),
        ],
        d,
    );
    assert_eq!(code, Some(0), "{e}");
    let (code, stdout, e) = run(
        &[
            "identify",
            &at("t.unv"),
            "a3-prototype",
            "--sensors",
            sensors,
            "--out",
            &at("f.csv"),
            "--shapes-out",
            &at("s.csv"),
            "--uff-out",
            &at("m.unv"),
            "--no-rrd",
        ],
        d,
    );
    assert_eq!(code, Some(0), "{e}");
    eprintln!("{stdout}");
    let freqs = at("f.csv");
    let correlate = |shapes: &[&str]| -> serde_json::Value {
        let mut args = vec![
            "correlate",
            "a3-prototype",
            "--measured",
            &freqs,
            "--sensors",
            sensors,
            "--json",
            "--no-rrd",
        ];
        args.extend_from_slice(shapes);
        let (code, stdout, e) = run(&args, d);
        assert_eq!(code, Some(0), "{e}");
        serde_json::from_str(&stdout).unwrap()
    };
    let csv = pair_macs(&correlate(&["--shapes", &at("s.csv")]));
    let uff = pair_macs(&correlate(&["--uff", &at("m.unv")]));
    assert_eq!(csv.len(), uff.len());
    let measured =
        covalid::calibration::measured::read_frequencies(Path::new(&at("f.csv"))).unwrap();
    assert_eq!(csv.len(), measured.len(), "every located mode pairs");
    for (a, b) in csv.iter().zip(&uff) {
        eprintln!(
            "psi {} measured mode {}: FE {:?}, MAC {:.6} (CSV), {:.6} (UFF)",
            a.0, a.1, a.2, a.3, b.3
        );
        assert_eq!((a.0, a.1, &a.2), (b.0, b.1, &b.2));
        assert!((a.3 - b.3).abs() < 1e-4, "{a:?} {b:?}");
    }
    for psi in [0.0, 120.0] {
        let lateral: Vec<_> = csv.iter().filter(|x| x.0 == psi && x.1 <= 2).collect();
        assert_eq!(lateral.len(), 2, "psi {psi}: {csv:?}");
        assert_eq!(lateral[0].2, vec![1], "psi {psi}: {lateral:?}");
        assert_eq!(lateral[1].2, vec![2], "psi {psi}: {lateral:?}");
        for x in lateral {
            assert!(x.3 >= LATERAL_MIN_MAC, "{x:?}");
        }
    }
}

/// The least MAC of an identified lateral mode with its FE partner through the tool point's
/// three directions: 0.999. Measured this round (1 % noise, seed 1): 0.99993 and 0.99978 at
/// (0, 40, 775), 0.99996 and 0.99996 at (120, 40, 775), CSV and UFF alike; the two FE lateral
/// modes' autoMAC there is 0.000, so a mode paired with its sibling would score near 0, and
/// 0.999 leaves about four times the worst measured shortfall (2.2e-4) for another seed's
/// noise. (The tool point cannot tell the first lateral mode from the third FE mode, 87 Hz:
/// their autoMAC at it is 1.000; the window in frequency does.)
const LATERAL_MIN_MAC: f64 = 0.999;
