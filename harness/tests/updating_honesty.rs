//! Model updating that tells the truth (issue 16, items 1 and 2).
//!
//! - **Model-form error.** `covalid measure` plays the hammer test on the twin of
//!   `a3-prototype-motor` (a 25 kg servomotor at each limb's rear end), and the motorless
//!   prototype is updated from it. No joint stiffness can stand in for three missing 25 kg
//!   masses: the misfit test must fire (exit 1, the message on stderr), and no parameter may be
//!   reported as determined, however narrow its Laplace spread.
//! - **No model-form error.** The same campaign on a twin whose joint stiffnesses differ from
//!   the model's by 0.7 to 1.3: the model class is right, so the misfit test passes (it does
//!   not fire on every update) and the determined parameters come back within two posterior
//!   standard deviations.
//! - **A search that does not converge** says so (exit 1, the gradient's norm, what to try).
//! - **Measured values outside physical ranges** are refused with their line (exit 2).
//! - **An unpaired measured mode** is listed with its reason, and the update is a
//!   disagreement, not a silent omission.
//! - **A degenerate cluster** (the home pose's lowest pair) is one comparison: the mean of its
//!   measured frequencies against the FE cluster's mean.
//! - **The prior's spread** is the log-normal's relative standard deviation: s = sqrt(ln(1 +
//!   r^2)), checked by hand in the output.

use std::path::Path;

use covalid::{
    calibration::measured::{self, Measurements},
    calibration::updating::{Prior, UpdateSettings, update},
    calibration::virtual_test::{Campaign, measure},
    scenario::{self, PoseSpec, Scenario, fields},
};
use serde_json::Value;

const POSES: [&str; 3] = ["0,0,775", "0,40,775", "60,40,775"];

fn run(args: &[&str], logs: &Path) -> (Option<i32>, Value, String) {
    let o = crate::common::covalid_in(args, logs);
    let stderr = String::from_utf8_lossy(&o.stderr).to_string();
    let json = serde_json::from_slice(&o.stdout).unwrap_or(Value::Null);
    (o.status.code(), json, stderr)
}

fn update_json(
    extra: &[&str],
    freqs: &str,
    shapes: Option<&str>,
    logs: &Path,
) -> (Option<i32>, Value, String) {
    let mut args = vec!["update", "--measured", freqs, "--json", "--no-rrd"];
    if let Some(shapes) = shapes {
        args.extend(["--sensors", crate::common::SENSORS, "--shapes", shapes]);
    }
    args.extend_from_slice(extra);
    run(&args, logs)
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn a_missing_mass_is_a_misfit_not_a_precisely_identified_joint() {
    let dir = tempfile::tempdir().unwrap();
    let (freqs, shapes) =
        crate::common::measure_into(dir.path(), &POSES, &["scenarios/a3-prototype-motor.toml"]);
    let out = dir.path().join("updated.toml");
    let out_s = out.display().to_string();
    let (code, r, stderr) = update_json(&["--out", &out_s], &freqs, Some(&shapes), dir.path());
    let m = &r["misfit"];
    eprintln!(
        "motor twin -> motorless model: chi-square {:.4e}, nu = {} - {:.3} = {:.3}, threshold \
         {:.3}, p {:e}, Birge ratio {:.1}; {} steps, {}, decrement {:e}",
        f(&m["chi_square"]),
        m["comparisons"],
        f(&m["effective_parameters"]),
        f(&m["dof"]),
        f(&m["threshold"]),
        f(&m["p_value"]),
        f(&m["birge_ratio"]),
        r["iterations"],
        r["convergence"],
        f(&r["decrement"]),
    );
    for p in r["parameters"].as_array().unwrap() {
        eprintln!(
            "  {}: {:+.2} % +/- {:.2} % (scaled {:.0} %), {}",
            p["field"].as_str().unwrap(),
            f(&p["change_pct"]),
            100.0 * f(&p["posterior_relative_std"]),
            100.0 * f(&p["scaled_relative_std"]),
            p["verdict"]
        );
    }
    // The data contradict the model: exit 1, said on stderr, with the test's numbers.
    assert_eq!(code, Some(1), "{stderr}");
    assert!(
        stderr.contains("MISFIT: the data contradict the model"),
        "{stderr}"
    );
    assert_eq!(m["passed"], false);
    assert!(f(&m["chi_square"]) > f(&m["threshold"]));
    // The fit itself converged: the misfit is the model's, not the search's.
    assert_eq!(r["convergence"], "converged", "{stderr}");
    assert!(
        r["problems"]
            .as_array()
            .unwrap()
            .iter()
            .any(|p| p.as_str().unwrap().starts_with("MISFIT"))
    );
    // Nothing is sold as determined; every spread is flagged, and the spread the misfit
    // allows (every standard deviation scaled by sqrt(chi2 / nu)) is at least the Laplace one.
    let birge = f(&m["birge_ratio"]);
    assert!(birge > 2.0, "{birge}");
    for p in r["parameters"].as_array().unwrap() {
        assert_eq!(p["determined"], false, "{p}");
        assert_eq!(p["verdict"], "not trusted", "{p}");
        // A parameter the data do not see keeps its prior's spread either way.
        let scaled = f(&p["scaled_log_std"]);
        assert!(scaled >= f(&p["posterior_log_std"]) * (1.0 - 1e-9), "{p}");
    }
    // The case: the screw's axial stiffness halved to mimic the motors "to 0.4 %";
    // whatever it moved, the report does not claim to know it better than the prior.
    let screw = r["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["field"] == "limb.base_joint.translational.z_n_per_um")
        .expect("the screw's axial stiffness is updated");
    assert!(
        f(&screw["scaled_relative_std"]) > 0.5 * f(&screw["prior_relative_std"]),
        "{screw}"
    );
    // An updated scenario that sells the wrong model is not written.
    assert!(!out.exists());
    assert!(stderr.contains("not written"), "{stderr}");
    // The tables say the same.
    let o = crate::common::covalid_in(
        &[
            "update",
            "--measured",
            &freqs,
            "--sensors",
            crate::common::SENSORS,
            "--shapes",
            &shapes,
            "--no-rrd",
        ],
        dir.path(),
    );
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(1));
    assert!(text.contains("misfit test: chi-square"), "{text}");
    assert!(
        text.contains("FAILED, the data contradict the model"),
        "{text}"
    );
    assert!(text.contains("NOT TRUSTED (misfit"), "{text}");
    assert!(!text.contains("determines it"), "{text}");
    assert!(text.contains("verdict: DISAGREEMENT"), "{text}");
}

/// The truth's factors on the 15 joint stiffness components, in the scenario's field order:
/// spread over 0.7 to 1.3 with no pattern the updater could guess.
const FACTORS: [f64; 15] = [
    0.78, 1.21, 0.93, 1.12, 0.85, 1.27, 0.74, 1.05, 1.16, 0.88, 1.3, 0.71, 1.09, 0.82, 1.24,
];

fn prototype() -> Scenario {
    scenario::load_file(&crate::common::root().join("scenarios/a3-prototype.toml")).unwrap()
}

fn pose(psi_deg: f64, theta_deg: f64, z_mm: f64) -> PoseSpec {
    PoseSpec {
        psi_deg,
        theta_deg,
        z_mm,
    }
}

fn priors(s: &Scenario) -> Vec<Prior> {
    fields::joint_stiffnesses(&s.fields)
        .into_iter()
        .map(|p| Prior {
            parameter: p,
            value: p.get(&s.params),
            relative_std: s.updating.relative_std(p),
        })
        .collect()
}

fn campaign(noise_hz: f64) -> Campaign {
    let sensors =
        measured::read_sensors(&crate::common::root().join(crate::common::SENSORS)).unwrap();
    Campaign {
        poses: vec![
            pose(0.0, 0.0, 775.0),
            pose(0.0, 40.0, 775.0),
            pose(60.0, 40.0, 775.0),
        ],
        modes: 6,
        noise_hz,
        shape_noise: 0.02,
        sensors,
        seed: 2026,
    }
}

#[test]
fn without_model_form_error_the_misfit_test_passes_and_the_truth_is_recovered() {
    let s = prototype();
    let mut truth = s.clone();
    let stiffnesses = fields::joint_stiffnesses(&s.fields);
    assert_eq!(stiffnesses.len(), 15);
    for (p, k) in stiffnesses.iter().zip(FACTORS) {
        let v = p.get(&truth.params);
        p.set(&mut truth.params, v * k);
    }
    let m = measure(&truth, &campaign(0.05)).unwrap();
    assert_eq!(m.modes.len(), 18);
    let o = update(&s.params, &m, &priors(&s), &UpdateSettings::default()).unwrap();
    eprintln!(
        "recovery: chi-square {:.3} over nu = {} - {:.3} = {:.3}, threshold {:.3}, p {:.3}; \
         Phi {:.4e} -> {:.3}; {} steps, decrement {:e}",
        o.misfit.chi_square,
        o.misfit.comparisons,
        o.misfit.effective_parameters,
        o.misfit.dof,
        o.misfit.threshold,
        o.misfit.p_value,
        o.objective_before,
        o.objective_after,
        o.iterations,
        o.decrement
    );
    assert!(
        o.converged,
        "{:?}: decrement {}",
        o.convergence, o.decrement
    );
    assert!(o.decrement <= 1e-3);
    assert!(o.misfit.passed, "{:?}", o.misfit);
    assert!(o.trusted());
    assert!(o.unpaired.is_empty(), "{:?}", o.unpaired);
    assert!(o.pair_warnings.is_empty(), "{:?}", o.pair_warnings);
    // Every measured mode is a comparison of its own (the prototype's I_u != I_v split its
    // lowest pair by 5e-5, which shapes tell apart), all paired, if only after the first fit:
    // the prior's stiffness errors turn two limb modes at (0, 40, 775) below the least MAC
    // (measured 0.78 and 0.64), the model fitted to the rest pairs them again.
    assert_eq!(o.misfit.comparisons, 18);
    assert!(o.pairing_passes >= 2, "{} fits", o.pairing_passes);
    let mut determined = 0;
    for (i, prior) in o.priors.iter().enumerate() {
        let name = &fields::field(&s.fields, prior.parameter).unwrap().path;
        let truth_value = prior.parameter.get(&truth.params);
        let z = (o.posterior[i] / truth_value).ln() / o.posterior_log_std[i];
        eprintln!(
            "  {name}: truth {truth_value:.4e}, posterior {:.4e} +/- {:.2} %, {z:+.2} sigma{}",
            o.posterior[i],
            100.0 * o.posterior_log_std[i],
            if o.reported_determined(i) {
                ", determined"
            } else {
                ""
            }
        );
        if o.reported_determined(i) {
            determined += 1;
            assert!(z.abs() < 2.0, "{name}: {z:.2} sigma from the truth");
        }
    }
    assert!(determined >= 6, "{determined} determined");
}

#[test]
fn a_search_that_runs_out_of_steps_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let (freqs, shapes) = crate::common::measure_into(
        dir.path(),
        &["60,40,775"],
        &["scenarios/a3-prototype-motor.toml"],
    );
    let (code, r, stderr) = update_json(
        &["--max-iterations", "1"],
        &freqs,
        Some(&shapes),
        dir.path(),
    );
    assert_eq!(code, Some(1), "{stderr}");
    assert_eq!(r["converged"], false);
    assert_eq!(r["convergence"], "iteration-limit");
    assert_eq!(r["iterations"], 1);
    assert!(f(&r["gradient_norm"]) > 0.0 && f(&r["decrement"]) > 1e-3);
    assert!(stderr.contains("NOT CONVERGED"), "{stderr}");
    assert!(stderr.contains("gradient's norm"), "{stderr}");
    assert!(stderr.contains("Try: --max-iterations larger"), "{stderr}");
    // Not converged: no spread is trusted, no parameter determined.
    for p in r["parameters"].as_array().unwrap() {
        assert_eq!(p["determined"], false, "{p}");
        assert_eq!(p["verdict"], "not trusted", "{p}");
    }
    // Settings the search cannot use are bad input.
    for (flag, value) in [
        ("--max-iterations", "0"),
        ("--significance", "0"),
        ("--significance", "0.9"),
        ("--min-mac", "1.5"),
    ] {
        let (code, _, stderr) = update_json(&[flag, value], &freqs, None, dir.path());
        assert_eq!(code, Some(2), "{flag} {value}: {stderr}");
        assert!(stderr.contains(flag), "{stderr}");
    }
}

const HEADER: &str = "psi_deg,theta_deg,z_mm,mode,frequency_hz,std_hz\n";

#[test]
fn measured_values_outside_physical_ranges_are_refused_with_their_line() {
    let dir = tempfile::tempdir().unwrap();
    for (row, column) in [
        ("0,0,775,2,1e300,0.02", "frequency_hz"),
        ("0,0,775,2,0.001,0.0001", "frequency_hz"),
        ("0,0,775,2,63.2,1e-300", "std_hz"),
        ("0,0,775,2,63.2,40", "std_hz"),
    ] {
        let path = dir.path().join("f.csv");
        std::fs::write(&path, format!("{HEADER}0,0,775,1,63.2,0.02\n{row}\n")).unwrap();
        let p = path.display().to_string();
        for command in ["correlate", "update"] {
            let (code, _, stderr) = run(&[command, "--measured", &p, "--no-rrd"], dir.path());
            assert_eq!(code, Some(2), "{command} {row}: {stderr}");
            assert!(
                stderr.contains(&format!("{p}:3: column {column}")),
                "{command} {row}: {stderr}"
            );
        }
    }
}

#[test]
fn an_unpaired_measured_mode_is_listed_and_is_a_disagreement() {
    let dir = tempfile::tempdir().unwrap();
    let logs = dir.path();
    let freqs = dir.path().join("f.csv").display().to_string();
    let o = crate::common::covalid_in(&["measure", "--pose", "60,40,775", "--out", &freqs], logs);
    assert_eq!(o.status.code(), Some(0));
    // A seventh "mode" at 9 kHz: a measured peak no FE mode of the model comes near.
    let mut text = std::fs::read_to_string(&freqs).unwrap();
    text.push_str("60,40,775,7,9000,0.02\n");
    std::fs::write(&freqs, text).unwrap();
    let (code, r, stderr) = update_json(&[], &freqs, None, logs);
    assert_eq!(code, Some(1), "{stderr}");
    let unpaired = r["unpaired"].as_array().unwrap();
    assert_eq!(unpaired.len(), 1, "{r}");
    assert_eq!(unpaired[0]["measured_mode"], 7);
    assert!(
        unpaired[0]["reason"]
            .as_str()
            .unwrap()
            .contains("no FE mode within the window"),
        "{unpaired:?}"
    );
    assert!(stderr.contains("UNPAIRED: 1 measured mode(s)"), "{stderr}");
    // It is listed among the residuals, with no FE mode, not dropped.
    let listed = r["residuals_after"]
        .as_array()
        .unwrap()
        .iter()
        .find(|x| x["measured_mode"] == 7)
        .expect("listed");
    assert!(listed["fe_mode"].is_null());
    // The six others agree: the misfit test passes, only the unpaired mode disagrees.
    assert_eq!(r["misfit"]["passed"], true, "{}", r["misfit"]);
    assert_eq!(
        r["problems"].as_array().unwrap().len(),
        1,
        "{}",
        r["problems"]
    );
    // `correlate` is a diagnostic: it lists it and exits 0.
    let o = crate::common::covalid_in(&["correlate", "--measured", &freqs, "--no-rrd"], logs);
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0));
    assert!(
        text.contains("UNPAIRED: no FE mode within the window"),
        "{text}"
    );
    assert!(text.contains("1 measured mode(s) UNPAIRED"), "{text}");
}

/// The prototype with the platform's two lateral inertias made equal: three-fold symmetric,
/// so at home its lowest pair (and its fifth and sixth modes) are degenerate to rounding (the
/// prototype's own I_u = 3.56 and I_v = 3.76 kg m^2 split the pair by 5e-5).
fn symmetric(dir: &Path) -> String {
    let text = std::fs::read_to_string(crate::common::root().join("scenarios/a3-prototype.toml"))
        .unwrap()
        .replace("ipv0_kg_m2 = 3.76", "ipv0_kg_m2 = 3.56")
        .replace("name = \"a3-prototype\"", "name = \"a3-symmetric\"");
    assert!(text.contains("ipv0_kg_m2 = 3.56") && text.contains("a3-symmetric"));
    let path = dir.join("a3-symmetric.toml");
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

#[test]
fn a_degenerate_cluster_is_compared_as_a_cluster() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = symmetric(dir.path());
    let (freqs, shapes) =
        crate::common::measure_into(dir.path(), &["0,0,775"], &[&scenario, "--seed", "3"]);
    let (code, r, stderr) = update_json(&[&scenario], &freqs, Some(&shapes), dir.path());
    assert_eq!(code, Some(0), "{stderr}");
    // Six measured modes, four comparisons: the lateral pair and modes 5 and 6 are each one.
    let comparisons = r["comparisons_before"].as_array().unwrap();
    assert_eq!(comparisons.len(), 4, "{comparisons:?}");
    let pair = &comparisons[0];
    assert_eq!(pair["measured_modes"], serde_json::json!([1, 2]));
    assert_eq!(pair["fe_modes"], serde_json::json!([1, 2]));
    assert_eq!(comparisons[3]["fe_modes"], serde_json::json!([5, 6]));
    assert_eq!(r["misfit"]["comparisons"], 4);
    // Its measured side is the mean of the two measured frequencies, its standard deviation
    // that of the mean; its predicted side the FE cluster's mean.
    let before = r["residuals_before"].as_array().unwrap();
    let (m1, m2) = (&before[0], &before[1]);
    assert_eq!(m1["cluster"], serde_json::json!([1, 2]));
    let mean = 0.5 * (f(&m1["measured_hz"]) + f(&m2["measured_hz"]));
    assert!((f(&pair["measured_hz"]) - mean).abs() < 1e-9);
    let std = (f(&m1["std_hz"]).powi(2) + f(&m2["std_hz"]).powi(2)).sqrt() / 2.0;
    assert!((f(&pair["std_hz"]) - std).abs() < 1e-12);
    let fe_mean = 0.5 * (f(&m1["predicted_hz"]) + f(&m2["predicted_hz"]));
    assert!((f(&pair["predicted_hz"]) - fe_mean).abs() < 1e-9);
    assert!(
        (f(&pair["normalised"]) - (fe_mean - mean) / std).abs() < 1e-6,
        "{pair}"
    );
    // Both members share the cluster's residual and are judged by the MAC with its span,
    // which any mixture of the two FE shapes the eigensolver returns would give alike.
    assert_eq!(m1["normalised"], m2["normalised"]);
    assert!(f(&m1["mac"]) > 0.98 && f(&m2["mac"]) > 0.98, "{m1} {m2}");
    // Its members' labels do not matter: swapping the two measured frequencies changes
    // nothing in the comparison.
    let text = std::fs::read_to_string(&freqs).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let (a, b) = (lines[1].clone(), lines[2].clone());
    let freq = |l: &str| l.split(',').nth(4).unwrap().to_string();
    lines[1] = a.replace(&freq(&a), &freq(&b));
    lines[2] = b.replace(&freq(&b), &freq(&a));
    let swapped = dir.path().join("swapped.csv");
    std::fs::write(&swapped, lines.join("\n") + "\n").unwrap();
    let (code, r2, stderr) = update_json(
        &[&scenario],
        &swapped.display().to_string(),
        None,
        dir.path(),
    );
    assert_eq!(code, Some(0), "{stderr}");
    let pair2 = &r2["comparisons_before"][0];
    assert_eq!(pair2["measured_modes"], serde_json::json!([1, 2]));
    assert!((f(&pair2["normalised"]) - f(&pair["normalised"])).abs() < 1e-6);
}

#[test]
fn the_prior_spread_is_the_log_normals_relative_standard_deviation() {
    let dir = tempfile::tempdir().unwrap();
    let (freqs, shapes) = crate::common::measure_into(dir.path(), &["60,40,775"], &[]);
    // The scenario's default 0.3, and 50 % from the command line: s = sqrt(ln(1 + r^2)).
    for (extra, r, s) in [
        (&[][..], 0.3, (1.0f64 + 0.09).ln().sqrt()),
        (&["--prior-std", "50"][..], 0.5, (1.0f64 + 0.25).ln().sqrt()),
    ] {
        let (code, report, stderr) = update_json(extra, &freqs, Some(&shapes), dir.path());
        assert_eq!(code, Some(0), "{stderr}");
        for p in report["parameters"].as_array().unwrap() {
            assert!((f(&p["prior_relative_std"]) - r).abs() < 1e-15, "{p}");
            assert!((f(&p["prior_log_std"]) - s).abs() < 1e-12, "{p}");
            // The posterior's relative spread from its log spread the same way.
            let ls = f(&p["posterior_log_std"]);
            let rel = ((ls * ls).exp() - 1.0).sqrt();
            assert!(
                (f(&p["posterior_relative_std"]) / rel - 1.0).abs() < 1e-9,
                "{p}"
            );
            // The change in prior standard deviations: ln(posterior / prior) / s.
            let z = (1.0 + f(&p["change_pct"]) / 100.0).ln() / s;
            assert!((f(&p["prior_sigmas"]) - z).abs() < 1e-6, "{p}");
        }
    }
    // By hand: r = 0.3 is s = 0.29356, not ln(1.3) = 0.26236.
    assert!(((1.09f64).ln().sqrt() - 0.293_560).abs() < 1e-6);
}

#[test]
fn pairs_below_the_least_mac_are_not_fitted() {
    // Shapes that are noise: measured at the sensors with a noise as large as the shapes
    // themselves, no FE mode reaches the least MAC; with the least MAC at 0 they pair.
    let s = prototype();
    let mut c = campaign(0.02);
    c.poses = vec![pose(60.0, 40.0, 775.0)];
    c.shape_noise = 1.0;
    let m: Measurements = measure(&s, &c).unwrap();
    let o = update(&s.params, &m, &priors(&s), &UpdateSettings::default());
    let unpaired = match o {
        Ok(o) => o.unpaired.len(),
        Err(e) => {
            // Nothing paired at all.
            assert!(e.to_string().contains("MAC >="), "{e}");
            6
        }
    };
    assert!(unpaired >= 3, "{unpaired} unpaired");
    let mut settings = UpdateSettings::default();
    settings.pairing.min_mac = 0.0;
    let o = update(&s.params, &m, &priors(&s), &settings).unwrap();
    assert!(o.unpaired.is_empty());
}

#[test]
fn a_component_the_machine_does_not_have_is_no_parameter() {
    // The R joint freed about its own axis: k_r2x has no value in the model (NaN), so no
    // data can see it. By default it is left out (the update runs and agrees); named, it is
    // refused as bad input; given to the library, the update refuses it instead of reporting
    // a posterior for it.
    let dir = tempfile::tempdir().unwrap();
    let scenario = "scenarios/a3-prototype-free-r-axis.toml";
    let (freqs, shapes) = crate::common::measure_into(dir.path(), &["60,40,775"], &[scenario]);
    let (code, r, stderr) = update_json(&[scenario], &freqs, Some(&shapes), dir.path());
    assert_eq!(code, Some(0), "{stderr}");
    let fields: Vec<&str> = r["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["field"].as_str().unwrap())
        .collect();
    let freed = "limb.base_joint.rotational.x_nm_per_urad";
    assert!(!fields.contains(&freed) && fields.len() == 14, "{fields:?}");
    let (code, _, stderr) = update_json(
        &[scenario, "--parameter", freed],
        &freqs,
        Some(&shapes),
        dir.path(),
    );
    assert_eq!(code, Some(2), "{stderr}");
    assert!(
        stderr.contains(freed) && stderr.contains("no value"),
        "{stderr}"
    );
    let free = scenario::load_file(&crate::common::root().join(scenario)).unwrap();
    let m = measured::read_frequencies(Path::new(&freqs)).unwrap();
    let m = Measurements {
        modes: m,
        ..Measurements::default()
    };
    let mut p = priors(&prototype());
    p.retain(|x| x.parameter.get(&free.params).is_nan());
    assert_eq!(p.len(), 1);
    let e = update(&free.params, &m, &p, &UpdateSettings::default()).unwrap_err();
    assert!(e.to_string().contains("positive finite"), "{e}");
}
