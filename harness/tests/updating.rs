//! Model updating against a machine whose joint stiffnesses the updater is not told: the twin of
//! a scenario with every joint stiffness component scaled by a factor between 0.7 and 1.3
//! stands in for the prototype (`covalid::virtual_test`), measured at three poses (six modes,
//! frequencies with noise, shapes at twenty sensors with noise), and the FE model of the
//! unscaled scenario is updated from what it measured.
//!
//! - The parameters the data determine come back within two posterior standard deviations of
//!   the truth; those they do not are named, and they are the ones the model's structure hides
//!   (the S joint's three series components per axis enter only through their series sum).
//! - The updated model predicts the poses nobody measured: against the twin of the scaled
//!   scenario there, its frequencies are many times closer than the prior model's.
//! - The CLI writes an updated scenario that `covalid run` accepts, and never replaces a file.

use covalid::{
    calibration::{
        correlate::{PairingSettings, correlate},
        measured::{self, Measurements},
        updating::{Prior, UNDETERMINED_BELOW, UpdateError, UpdateOutcome, UpdateSettings, update},
        virtual_test::{Campaign, measure},
    },
    scenario::{self, PoseSpec, Scenario, fields},
};
use covalid_model::{
    ModalParams, Params, analyze,
    sensitivity::{JointRef, LimbScalar, LimbSet, Parameter},
};

/// The truth's factors on the 15 joint stiffness components, in the order of `STIFFNESSES`
/// (S short, long, cross x y z; k_r1 x y z; k_r2 x y z): spread over 0.7 to 1.3 with no
/// pattern the updater could guess.
const FACTORS: [f64; 15] = [
    0.78, 1.21, 0.93, 1.12, 0.85, 1.27, 0.74, 1.05, 1.16, 0.88, 1.3, 0.71, 1.09, 0.82, 1.24,
];

/// The A3's 15 joint stiffness components by their scenario fields, in the order `FACTORS`
/// scales them.
const STIFFNESSES: [&str; 15] = [
    "limb.platform_joint.translational.short_axis.x_n_per_um",
    "limb.platform_joint.translational.short_axis.y_n_per_um",
    "limb.platform_joint.translational.short_axis.z_n_per_um",
    "limb.platform_joint.translational.long_axis.x_n_per_um",
    "limb.platform_joint.translational.long_axis.y_n_per_um",
    "limb.platform_joint.translational.long_axis.z_n_per_um",
    "limb.platform_joint.translational.cross_axis.x_n_per_um",
    "limb.platform_joint.translational.cross_axis.y_n_per_um",
    "limb.platform_joint.translational.cross_axis.z_n_per_um",
    "limb.base_joint.translational.x_n_per_um",
    "limb.base_joint.translational.y_n_per_um",
    "limb.base_joint.translational.z_n_per_um",
    "limb.base_joint.rotational.x_nm_per_urad",
    "limb.base_joint.rotational.y_nm_per_urad",
    "limb.base_joint.rotational.z_nm_per_urad",
];

fn prototype() -> Scenario {
    scenario::load_file(&crate::common::root().join("scenarios/a3-prototype.toml")).unwrap()
}

/// The scenario field of `p`.
fn field_name(s: &Scenario, p: Parameter) -> String {
    fields::field(&s.fields, p).unwrap().path.clone()
}

fn truth(s: &Scenario) -> Scenario {
    let mut t = s.clone();
    let stiffnesses = fields::joint_stiffnesses(&s.fields);
    assert_eq!(stiffnesses.len(), FACTORS.len());
    for (path, f) in STIFFNESSES.into_iter().zip(FACTORS) {
        let p = s
            .fields
            .iter()
            .find(|field| field.path == path)
            .unwrap_or_else(|| panic!("no field {path}"))
            .parameter;
        assert!(stiffnesses.contains(&p), "{path}");
        let v = p.get(&t.params);
        p.set(&mut t.params, v * f);
    }
    t
}

fn pose(psi_deg: f64, theta_deg: f64, z_mm: f64) -> PoseSpec {
    PoseSpec {
        psi_deg,
        theta_deg,
        z_mm,
    }
}

/// The campaign: three poses (the home pose, and the largest tilt at two azimuths), the six
/// lowest modes, 0.05 Hz of frequency noise (0.02 to 0.08 % here: a careful hammer test) and
/// 2 % of each shape's RMS at every sensor.
fn campaign() -> Campaign {
    let sensors =
        measured::read_sensors(&crate::common::root().join("scenarios/sensors/a3-hammer-20.csv"))
            .unwrap();
    Campaign {
        poses: vec![
            pose(0.0, 0.0, 775.0),
            pose(0.0, 40.0, 775.0),
            pose(60.0, 40.0, 775.0),
        ],
        modes: 6,
        noise_hz: 0.05,
        shape_noise: 0.02,
        sensors,
        seed: 2026,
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

fn updated(s: &Scenario, m: &Measurements) -> UpdateOutcome {
    update(&s.params, m, &priors(s), &UpdateSettings::default()).unwrap()
}

/// The six lowest frequencies, ascending, of the FE model of `params` at `pose`.
fn fe_frequencies(params: &Params, pose: &PoseSpec) -> Vec<f64> {
    analyze(params, &pose.to_pose(), &ModalParams { modes: 6 })
        .unwrap()
        .modes
        .frequencies_hz
}

#[test]
fn the_data_recover_what_they_determine_and_name_what_they_do_not() {
    let s = prototype();
    let truth = truth(&s);
    let measurements = measure(&truth, &campaign()).unwrap();
    assert_eq!(measurements.modes.len(), 18);
    let o = updated(&s, &measurements);
    assert!(o.converged, "{} steps", o.iterations);
    eprintln!(
        "chi-square {:.4e} before, {:.2} after, {} steps",
        o.objective_before, o.objective_after, o.iterations
    );
    // The misfit at the optimum is what the noise makes it: 18 data residuals of about one
    // standard deviation each, plus the prior's pull (measured: 12.1, from 5.4e5 before). Three times the
    // data count would mean the model cannot explain the measurements.
    assert!(
        o.objective_after < 3.0 * 18.0,
        "chi-square {} after, {} before",
        o.objective_after,
        o.objective_before
    );
    let mut determined = Vec::new();
    let mut undetermined = Vec::new();
    for (i, prior) in o.priors.iter().enumerate() {
        let name = field_name(&s, prior.parameter);
        let truth_value = prior.parameter.get(&truth.params);
        let z = (o.posterior[i] / truth_value).ln() / o.posterior_log_std[i];
        eprintln!(
            "{name}: truth {truth_value:.4e}, posterior {:.4e} +/- {:.2} %, {z:+.2} sigma, {}",
            o.posterior[i],
            100.0 * o.posterior_log_std[i],
            if o.determined(i) {
                "determined"
            } else {
                "not determined"
            }
        );
        if o.determined(i) {
            // Two posterior standard deviations: the Laplace posterior's 95 % interval.
            assert!(
                z.abs() < 2.0,
                "{name}: posterior {} +/- {:.2} %, truth {truth_value}: {z:.2} sigma",
                o.posterior[i],
                100.0 * o.posterior_log_std[i]
            );
            determined.push(name);
        } else {
            undetermined.push(name);
        }
    }
    // What three poses of six modes determine: the softest S component of the lateral axes and
    // much of the R joint (measured six: the S short axis x and y, k_r1x, k_r1z, k_r2x and k_r2y; each
    // within 0.9 sigma of the truth).
    assert!(
        determined.len() >= 6,
        "determined {determined:?}, not {undetermined:?}"
    );
    // The S joint's three components per axis act in series, 1/k = sum 1/k_i: the data see
    // their sum only, so for each axis two directions of the three are invisible to them
    // whatever is measured. The identifiability analysis must find these six exactly-unseen
    // directions (singular values at rounding level: measured seven of fifteen below 4e-8, the
    // seventh k_r2z, about the limb's own axis z_i: it holds only the limb's spin, which the
    // S joint, passing no moment, does not couple to the platform's modes) and
    // report a basis of everything the data leave to the prior, one direction per singular
    // value below the threshold.
    let largest = o.singular_values[0];
    let unseen = o
        .singular_values
        .iter()
        .filter(|&&s| s < 1e-6 * largest)
        .count();
    assert!(unseen >= 6, "{:?}", o.singular_values);
    let weak = o
        .singular_values
        .iter()
        .filter(|&&s| s < UNDETERMINED_BELOW)
        .count();
    assert_eq!(o.undetermined.len(), weak, "{:?}", o.singular_values);
    for name in &undetermined {
        assert!(
            o.undetermined.iter().any(|u| u
                .combination
                .iter()
                .any(|(i, _)| field_name(&s, o.priors[*i].parameter) == *name)),
            "{name} is not determined but no undetermined direction names it"
        );
    }
    // Every direction reported as undetermined is one along which the posterior keeps more than
    // half the prior's spread.
    assert!(
        o.undetermined
            .iter()
            .all(|u| u.singular_value < UNDETERMINED_BELOW)
    );
}

/// The worst relative error of the six lowest FE frequencies of `params` at two poses the
/// campaign did not visit (another azimuth and tilt, and another height), against the twin
/// of the truth there.
fn worst_at_unused_poses(truth: &Scenario, params: &Params) -> f64 {
    let unused = [pose(120.0, 25.0, 775.0), pose(270.0, 35.0, 700.0)];
    let reference = measure(
        truth,
        &Campaign {
            poses: unused.to_vec(),
            modes: 6,
            noise_hz: 1e-12,
            shape_noise: 0.0,
            sensors: Vec::new(),
            seed: 1,
        },
    )
    .unwrap();
    unused
        .iter()
        .flat_map(|p| {
            let mut twin: Vec<f64> = reference.at(p).iter().map(|m| m.frequency_hz).collect();
            twin.sort_by(f64::total_cmp);
            fe_frequencies(params, p)
                .into_iter()
                .zip(twin)
                .map(|(fe, tw)| ((fe - tw) / tw).abs())
                .collect::<Vec<_>>()
        })
        .fold(0.0f64, f64::max)
}

#[test]
fn the_updated_model_predicts_poses_nobody_measured() {
    let s = prototype();
    let truth = truth(&s);
    let o = updated(&s, &measure(&truth, &campaign()).unwrap());
    let (before, after) = (
        worst_at_unused_poses(&truth, &s.params),
        worst_at_unused_poses(&truth, &o.params),
    );
    eprintln!(
        "worst relative error at unused poses: {:.3} % before, {:.3} % after",
        100.0 * before,
        100.0 * after
    );
    // Before: the prior model is off by the stiffness errors' effect (measured 8.35 %). After:
    // what the updated model leaves is the posterior spread of what these poses see but the
    // measured ones saw less (measured 0.034 %). A tenth of the error before, and under 0.5 %.
    assert!(
        after < 0.1 * before && after < 0.005,
        "worst relative error at unused poses: {:.3} % before, {:.3} % after",
        100.0 * before,
        100.0 * after
    );
}

/// Frequencies alone (no shapes: the quick hammer test), the same truth and poses. Issue 22
/// found this case crossing modes: the frequency pairing maximised a sum of
/// 1 - |ln(f_FE / f_meas)|, which ties whenever the measured modes lie on one side of their
/// partners, so measured 4 took FE 5 and measured 1 FE 2, and the update ended NOT CONVERGED
/// with a chi-square of 1.6e4. Now frequency pairs keep their order (least squared log
/// ratios): the update converges with its pairs settled, the misfit test passes, and the
/// poses nobody measured come within a tenth of the prior model's error.
#[test]
fn frequencies_alone_update_the_model_for_poses_nobody_measured() {
    let s = prototype();
    let truth = truth(&s);
    let quick = Campaign {
        sensors: Vec::new(),
        shape_noise: 0.0,
        ..campaign()
    };
    let measurements = measure(&truth, &quick).unwrap();
    assert_eq!(measurements.modes.len(), 18);
    assert!(measurements.shapes.is_empty());
    let o = updated(&s, &measurements);
    assert!(
        o.converged,
        "{:?} after {} steps; pair warnings {:?}; comparisons {:#?}",
        o.convergence, o.iterations, o.pair_warnings, o.comparisons_after
    );
    assert!(o.pair_warnings.is_empty(), "{:?}", o.pair_warnings);
    assert!(o.unpaired.is_empty(), "{:?}", o.unpaired);
    assert!(
        o.misfit.passed,
        "chi-square {} against {} at nu {}",
        o.misfit.chi_square, o.misfit.threshold, o.misfit.dof
    );
    let (before, after) = (
        worst_at_unused_poses(&truth, &s.params),
        worst_at_unused_poses(&truth, &o.params),
    );
    eprintln!(
        "frequencies alone: chi-square {:.2} (threshold {:.2}), worst relative error at unused \
         poses {:.3} % before, {:.3} % after",
        o.misfit.chi_square,
        o.misfit.threshold,
        100.0 * before,
        100.0 * after
    );
    assert!(
        after < 0.1 * before,
        "worst relative error at unused poses: {:.3} % before, {:.3} % after",
        100.0 * before,
        100.0 * after
    );
}

#[test]
fn correlation_of_the_truth_with_its_own_measurements_pairs_every_mode_by_shape() {
    let s = prototype();
    let truth = truth(&s);
    let measurements = measure(&truth, &campaign()).unwrap();
    let poses = correlate(&truth.params, &measurements, &PairingSettings::default()).unwrap();
    assert_eq!(poses.len(), 3);
    for pc in &poses {
        assert!(pc.by_shape);
        for p in &pc.pairs {
            // The FE model of the truth against the twin of the truth: frequencies within the
            // noise (0.05 Hz, under 0.1 %; five sigma is 0.25 Hz, 0.4 % of f1).
            let fe_hz = p.fe_hz.expect("paired");
            assert!(
                (fe_hz - p.measured.frequency_hz).abs() < 5.0 * p.measured.std_hz,
                "{pc:?}"
            );
            // Shapes with 2 % noise: MAC about 1 - 0.02^2 per sensor-averaged square (0.99).
            assert!(p.mac.unwrap() > 0.98, "{:?}", p);
        }
        // The measured mode j pairs with FE mode j up to the order of near-equal modes.
        let fe: Vec<usize> = pc.pairs.iter().map(|p| p.fe_mode.unwrap()).collect();
        let mut sorted = fe.clone();
        sorted.sort();
        assert_eq!(sorted, (0..6).collect::<Vec<_>>());
        let comac = pc.comac.as_ref().unwrap();
        assert_eq!(comac.len(), 20);
        assert!(comac.iter().all(|c| (0.0..=1.0 + 1e-12).contains(c)));
        let automac = pc.automac.as_ref().unwrap();
        for j in 0..automac.nrows() {
            assert!((automac[(j, j)] - 1.0).abs() < 1e-12);
        }
    }
    // The home pose's two lowest modes are a pair (three-fold symmetry: f1 = f2): frequency
    // alone cannot tell them apart, and without shapes the pairing says so.
    let frequencies_only = Measurements {
        modes: measurements.modes.clone(),
        ..Measurements::default()
    };
    let poses = correlate(
        &truth.params,
        &frequencies_only,
        &PairingSettings::default(),
    )
    .unwrap();
    let home = poses
        .iter()
        .find(|pc| pc.pose.theta_deg == 0.0)
        .expect("home");
    assert!(!home.by_shape);
    assert!(
        home.pairs
            .iter()
            .filter(|p| p.measured.mode <= 2)
            .all(|p| !p.ambiguous_with.is_empty()),
        "{:?}",
        home.pairs
    );
}

/// A component the machine does not have is no parameter: the R joint freed about its own
/// axis (`free = ["rx"]`) has no k_r2x in the model (`Parameter::get` is NaN), so no data can
/// see it. Given a prior on it (with the value the old form wrote, 22.9 N.m/urad), the updater
/// refuses it as a prior it cannot use, alone or beside parameters it can, rather than report a
/// posterior for it. (The old form kept the unused value and this test held that it kept its
/// prior; `updating_honesty.rs` checks the command line's side.)
#[test]
fn a_component_the_model_does_not_have_is_refused_as_a_prior() {
    let free =
        scenario::load_file(&crate::common::root().join("scenarios/a3-prototype-free-r-axis.toml"))
            .unwrap();
    let truth = truth(&free);
    let measurements = measure(&truth, &campaign()).unwrap();
    let freed = Parameter::Limbs {
        limbs: LimbSet(0b111),
        scalar: LimbScalar::Spring {
            joint: JointRef::Base,
            rotational: true,
            component: 0,
            axis: 0,
        },
    };
    assert!(
        freed.get(&free.params).is_nan(),
        "freed: no value in the model"
    );
    let all = priors(&prototype());
    let alone: Vec<Prior> = all
        .iter()
        .copied()
        .filter(|p| p.parameter == freed)
        .collect();
    assert_eq!(alone.len(), 1);
    assert_eq!(alone[0].value, 22.9e6);
    let index = all.iter().position(|p| p.parameter == freed).unwrap();
    for (priors, at) in [(alone, 0), (all, index)] {
        let e = update(
            &free.params,
            &measurements,
            &priors,
            &UpdateSettings::default(),
        )
        .unwrap_err();
        match e {
            UpdateError::Prior { index, .. } => assert_eq!(index, at, "{e}"),
            other => panic!("expected a refused prior, got {other}"),
        }
    }
}

/// The three commands as a user chains them: `measure` plays the hammer test (frequencies,
/// shapes and the same as UFF), `correlate --json` reads them back, `update --out` writes a
/// scenario that `covalid run` accepts; nothing is written over an existing file.
#[test]
fn measure_correlate_update_chain_at_the_command_line() {
    let dir = tempfile::tempdir().unwrap();
    let logs = dir.path().join("logs");
    let at = |name: &str| dir.path().join(name).display().to_string();
    let (freqs, shapes, uff, updated) = (
        at("freqs.csv"),
        at("shapes.csv"),
        at("test.uff"),
        at("updated.toml"),
    );
    let sensors = "scenarios/sensors/a3-hammer-20.csv";
    let measure = [
        "measure",
        "--pose",
        "0,0,775",
        "--pose",
        "60,40,775",
        "--sensors",
        sensors,
        "--out",
        &freqs,
        "--shapes-out",
        &shapes,
        "--uff-out",
        &uff,
        "--seed",
        "7",
    ];
    let out = crate::common::covalid_in(&measure, &logs);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let before = std::fs::read(&freqs).unwrap();
    // Twelve modes (two poses, six each) in the frequency file, a header line first.
    let text = String::from_utf8(before.clone()).unwrap();
    assert_eq!(
        text.lines().filter(|l| !l.trim().is_empty()).count(),
        13,
        "{text}"
    );
    // A second run with the same outputs is refused before anything is written.
    let again = crate::common::covalid_in(&measure, &logs);
    assert_eq!(again.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&again.stderr).contains("already exists"));
    assert_eq!(std::fs::read(&freqs).unwrap(), before);

    // Correlation of the prototype's FE model with its own twin, from the UFF file.
    let out = crate::common::covalid_in(
        &[
            "correlate",
            "--measured",
            &freqs,
            "--sensors",
            sensors,
            "--uff",
            &uff,
            "--json",
            "--no-rrd",
        ],
        &logs,
    );
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let text = report.to_string();
    assert!(text.contains("\"mac\""), "{text}");

    // Update from the CSV files; the updated scenario runs.
    let update = [
        "update",
        "--measured",
        &freqs,
        "--sensors",
        sensors,
        "--shapes",
        &shapes,
        "--out",
        &updated,
        "--no-rrd",
    ];
    let out = crate::common::covalid_in(&update, &logs);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = crate::common::covalid_in(&["run", &updated, "--no-rrd"], &logs);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let written = std::fs::read(&updated).unwrap();
    let out = crate::common::covalid_in(&update, &logs);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(std::fs::read(&updated).unwrap(), written);

    // Settings the update cannot use are refused by name, with what is allowed.
    for (extra, needles) in [
        (
            &["--prior-std", "0"][..],
            &["--prior-std", "at most 1000"][..],
        ),
        (&["--prior-std", "NaN"], &["--prior-std"]),
        (&["--window", "150"], &["--window", "at most 100"]),
        (&["--parameter", "no.such_field"], &["no.such_field"]),
    ] {
        let args = [&["update", "--measured", &freqs, "--no-rrd"][..], extra].concat();
        let out = crate::common::covalid_in(&args, &logs);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        for n in needles {
            assert!(err.contains(n), "{args:?}: {err}");
        }
    }
    let missing = at("missing.csv");
    let out = crate::common::covalid_in(&["update", "--measured", &missing, "--no-rrd"], &logs);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("missing.csv"));
}
