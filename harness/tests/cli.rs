//! The `covalid` command line as a user meets it: the default run, `--json`, the export, bad
//! input, the machine form's fields (`limb.`, `limbs.N.`) in its messages, and scenarios of
//! the old form: refused with a pointer to `covalid convert`, which writes the machine form
//! beside them. Bad input must exit with code 2 and name the field, the value and what is
//! allowed; nothing the user made may be overwritten.

use std::{path::Path, process::Output};

use crate::common::{covalid_in, root};

/// Recordings of these tests go to a temporary folder, never to the checkout's logs/.
fn logs_dir() -> &'static Path {
    static DIR: std::sync::OnceLock<tempfile::TempDir> = std::sync::OnceLock::new();
    DIR.get_or_init(|| tempfile::tempdir().unwrap()).path()
}

fn covalid(args: &[&str]) -> Output {
    covalid_in(args, logs_dir())
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The prototype's TOML with one line replaced (the line must exist, so a renamed key fails
/// this helper instead of silently testing nothing).
fn prototype_with(old: &str, new: &str) -> String {
    let text = std::fs::read_to_string(root().join("scenarios/a3-prototype.toml")).unwrap();
    assert!(text.contains(old), "the prototype has no line {old:?}");
    text.replacen(old, new, 1)
}

fn run_with_scenario(text: &str, extra: &[&str]) -> Output {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.toml");
    std::fs::write(&path, text).unwrap();
    let mut args = vec!["modes", path.to_str().unwrap()];
    args.extend_from_slice(extra);
    covalid(&args)
}

#[track_caller]
fn assert_bad_input(o: &Output, needles: &[&str]) {
    assert_eq!(
        o.status.code(),
        Some(2),
        "expected exit 2, stderr: {}",
        stderr(o)
    );
    let err = stderr(o);
    for n in needles {
        assert!(err.contains(n), "stderr does not name {n:?}: {err}");
    }
}

/// The README's main command: no arguments runs `run` on the built-in prototype at its home
/// pose, prints the six paired modes and the verdict, and exits 0 on agreement.
#[test]
fn no_arguments_runs_the_default_scenario() {
    let o = covalid(&[]);
    assert!(o.status.success(), "{}{}", stdout(&o), stderr(&o));
    let out = stdout(&o);
    assert!(
        out.contains("a3-prototype") && out.contains("verdict: agreement"),
        "{out}"
    );
    // The mode table's rows start with the mode number; the verification rows below it.
    let modes = out
        .lines()
        .filter(|l| l.trim_start().starts_with(|c: char| c.is_ascii_digit()) && l.ends_with("pass"))
        .count();
    assert_eq!(modes, 6, "{out}");
    assert!(
        out.contains("other-code") && out.contains("non-regression"),
        "{out}"
    );
}

#[test]
fn modes_prints_six_modes_by_default() {
    let o = covalid(&["modes"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(
        out.contains("a3-prototype") && out.contains("204 DOFs"),
        "{out}"
    );
    let rows = out
        .lines()
        .filter(|l| {
            l.trim_start()
                .split(' ')
                .next()
                .is_some_and(|w| w.parse::<u32>().is_ok())
        })
        .count();
    assert_eq!(rows, 6, "{out}");
}

#[test]
fn json_has_the_documented_fields() {
    let o = covalid(&["modes", "--json", "--pose", "30,20,775", "--modes", "8"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("one JSON object");
    assert_eq!(v["scenario"], "a3-prototype");
    assert_eq!(v["schema_version"], covalid::report::SCHEMA_VERSION);
    assert_eq!(v["machine"]["topology"], "3-RPS");
    let limbs = v["machine"]["limbs"].as_array().unwrap();
    assert_eq!(limbs.len(), 3);
    for (i, l) in limbs.iter().enumerate() {
        assert_eq!(l["limb"], i + 1);
        assert_eq!((&l["joints"], &l["actuated"]), (&"RPS".into(), &"P".into()));
    }
    assert_eq!(v["pose"]["psi_deg"], 30.0);
    assert_eq!(v["pose"]["theta_deg"], 20.0);
    assert_eq!(v["pose"]["z_mm"], 775.0);
    assert_eq!(v["dofs"], 18 * 10 + 24);
    let f: Vec<f64> = v["frequencies_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(f.len(), 8);
    assert!(f.windows(2).all(|w| w[0] <= w[1]), "ascending: {f:?}");
    let modes = v["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 8);
    for (j, m) in modes.iter().enumerate() {
        assert_eq!(m["frequency_hz"].as_f64().unwrap(), f[j]);
        assert!(m["modal_mass"].as_f64().unwrap() > 0.0);
        let k = &m["kinetic_energy_share"];
        let s = &m["strain_energy_share"];
        let sum3 = |x: &serde_json::Value| {
            x.as_array()
                .unwrap()
                .iter()
                .map(|y| y.as_f64().unwrap())
                .sum::<f64>()
        };
        // Shares are fractions of one total: 1 up to rounding of a few dozen additions.
        let kinetic = k["platform"].as_f64().unwrap() + sum3(&k["limbs"]);
        let strain = sum3(&s["limb_bodies"])
            + sum3(&s["platform_joints"])
            + sum3(&s["base_joints"])
            + sum3(&s["rails"]);
        // A machine without rails: their shares are there, one a limb, and zero.
        assert_eq!(s["rails"], serde_json::json!([0.0, 0.0, 0.0]), "{m}");
        assert!(
            (kinetic - 1.0).abs() < 1e-9 && (strain - 1.0).abs() < 1e-9,
            "{m}"
        );
    }
}

#[test]
fn elements_flag_changes_the_mesh() {
    let o = covalid(&["modes", "--json", "--elements", "4"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["dofs"], 18 * 4 + 24);
}

fn frequencies(o: &Output) -> Vec<f64> {
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    v["frequencies_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// The free-axis variant by path: the R joints free about their axes lower the lateral pair
/// from 63.20 to 44.54 Hz at home (tests/physics.rs pins both to 1e-9).
#[test]
fn the_free_axis_scenario_runs_by_path() {
    let o = covalid(&["modes", "scenarios/a3-prototype-free-r-axis.toml", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["scenario"], "a3-prototype-free-r-axis");
    let f = frequencies(&o);
    assert!((f[0] / 44.54204877879945 - 1.0).abs() < 1e-9, "{f:?}");
    let f = frequencies(&covalid(&["modes", "--json"]));
    assert!((f[0] / 63.20085764126251 - 1.0).abs() < 1e-9, "{f:?}");
}

/// The other machines by path: each names its topology and joint sequences, and its DOFs
/// are its own (a rail limb has a carriage node: 3 (11 + 1) 6 + 6 = 222 for the 3-PRS; the
/// 2UPR-SPR's through limbs 3 x 11 x 6 + 6 = 204).
#[test]
fn the_other_machines_run_by_path() {
    for (file, topology, joints, dofs) in [
        (
            "scenarios/z3-3prs.toml",
            "3-PRS",
            ["PRS", "PRS", "PRS"],
            222,
        ),
        (
            "scenarios/exechon-2upr-spr.toml",
            "2UPR-SPR",
            ["UPR", "UPR", "SPR"],
            204,
        ),
    ] {
        let o = covalid(&["modes", file, "--json"]);
        assert!(o.status.success(), "{file}: {}", stderr(&o));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(v["machine"]["topology"], topology);
        let got: Vec<&str> = v["machine"]["limbs"]
            .as_array()
            .unwrap()
            .iter()
            .map(|l| l["joints"].as_str().unwrap())
            .collect();
        assert_eq!(got, joints, "{file}");
        assert_eq!(v["dofs"], dofs, "{file}");
        let rails: f64 = v["modes"]
            .as_array()
            .unwrap()
            .iter()
            .flat_map(|m| {
                m["strain_energy_share"]["rails"]
                    .as_array()
                    .unwrap()
                    .clone()
            })
            .map(|x| x.as_f64().unwrap())
            .sum();
        // Only the 3-PRS has rails, and they strain in its modes.
        assert_eq!(rails > 0.0, topology == "3-PRS", "{file}: {rails}");
    }
}

#[test]
fn export_writes_matrices_that_numpy_can_read_and_never_overwrites() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("export");
    let out_s = out.to_str().unwrap();
    let o = covalid(&["modes", "--export", out_s, "--pose", "0,30,775"]);
    assert!(o.status.success(), "{}", stderr(&o));
    for f in ["K.npy", "M.npy", "dofs.csv", "modes.json"] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let read = |name: &str| {
        let bytes = std::fs::read(out.join(name)).unwrap();
        let npy = npyz::NpyFile::new(&bytes[..]).unwrap();
        assert_eq!(npy.shape(), &[204, 204]);
        npy.into_vec::<f64>().unwrap()
    };
    let k = read("K.npy");
    let m = read("M.npy");
    // Symmetric to the last bit: the assembly adds each symmetric block entry-by-entry.
    for i in 0..204 {
        for j in 0..204 {
            assert_eq!(k[i * 204 + j], k[j * 204 + i]);
            assert_eq!(m[i * 204 + j], m[j * 204 + i]);
        }
    }
    let csv = std::fs::read_to_string(out.join("dofs.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 204, "header plus one row per DOF");
    assert!(csv.lines().last().unwrap().contains("platform"));

    // A second export into the same folder must not replace anything without --force.
    std::fs::write(out.join("K.npy"), b"user data").unwrap();
    let o = covalid(&["modes", "--export", out_s]);
    assert_bad_input(&o, &["K.npy", "--force"]);
    assert_eq!(std::fs::read(out.join("K.npy")).unwrap(), b"user data");
    let o = covalid(&["modes", "--export", out_s, "--force"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_ne!(std::fs::read(out.join("K.npy")).unwrap(), b"user data");
}

/// A rail machine's export lists every DOF of its matrices once: the 3-PRS's carriages add six
/// a limb (222 = 204 + 18), each row named `carriage` at the carriage joint's centre C_i.
#[test]
fn export_of_a_rail_machine_lists_its_carriages() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("export");
    let o = covalid(&[
        "modes",
        "scenarios/z3-3prs.toml",
        "--export",
        out.to_str().unwrap(),
        "--no-rrd",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let bytes = std::fs::read(out.join("K.npy")).unwrap();
    let n = npyz::NpyFile::new(&bytes[..]).unwrap().shape()[0] as usize;
    assert_eq!(n, 222);
    let csv = std::fs::read_to_string(out.join("dofs.csv")).unwrap();
    let mut indices: Vec<usize> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    indices.sort_unstable();
    assert_eq!(indices, (0..n).collect::<Vec<_>>(), "each DOF once");
    let carriage: Vec<&str> = csv.lines().filter(|l| l.contains(",carriage,")).collect();
    assert_eq!(carriage.len(), 18, "{csv}");
    for limb in 1..=3 {
        let c_row = csv
            .lines()
            .find(|l| l.contains(&format!(",limb{limb},")) && l.contains(",C,"))
            .unwrap();
        let xyz = |l: &str| l.split(',').skip(5).take(3).collect::<Vec<_>>().join(",");
        let at = carriage
            .iter()
            .find(|l| l.contains(&format!(",limb{limb},")))
            .unwrap();
        assert_eq!(xyz(at), xyz(c_row), "limb {limb}: the carriage at C_i");
    }
}

#[test]
fn unknown_key_is_refused() {
    let o = run_with_scenario(
        &prototype_with("mass_kg = 14.61", "mass_kg = 14.61\nmx_kg = 3.0"),
        &[],
    );
    assert_bad_input(&o, &["mx_kg", "mass_kg"]);
    // In a per-limb override too.
    let o = run_with_scenario(
        &prototype_with(
            "[limbs.2]",
            "[limbs.2.platform_joint]\nmx_kg = 3.0\n\n[limbs.2]",
        ),
        &[],
    );
    assert_bad_input(&o, &["mx_kg"]);
}

#[test]
fn non_positive_stiffness_is_refused() {
    let text = prototype_with("x_n_per_um = 31.4", "x_n_per_um = -31.4");
    assert_bad_input(
        &run_with_scenario(&text, &[]),
        &[
            "limb.platform_joint.translational.short_axis.x_n_per_um",
            "-31.4",
            "greater than 1e-6",
            "N/um",
        ],
    );
    let text = prototype_with("z_nm_per_urad = 55.0", "z_nm_per_urad = 0.0");
    assert_bad_input(
        &run_with_scenario(&text, &[]),
        &["limb.base_joint.rotational.z_nm_per_urad", "greater than"],
    );
    // A per-limb override is named by its own path.
    let text = prototype_with(
        "[limbs.2]",
        "[limbs.2.base_joint.translational]\nx_n_per_um = -3.0\n\n[limbs.2]",
    );
    assert_bad_input(
        &run_with_scenario(&text, &[]),
        &["limbs.2.base_joint.translational.x_n_per_um", "-3"],
    );
}

#[test]
fn non_positive_mass_and_length_are_refused() {
    // A joint's own mass may be zero (the machine form's default), not negative.
    let text = prototype_with("mass_kg = 14.61", "mass_kg = -1.0");
    assert_bad_input(
        &run_with_scenario(&text, &[]),
        &["limb.platform_joint.mass_kg", "-1", "at least 0"],
    );
    let text = prototype_with("mass_kg = 0.0", "mass_kg = -1.0");
    assert_bad_input(
        &run_with_scenario(&text, &[]),
        &["limb.masses.motor.mass_kg", "at least 0 and at most 1e6"],
    );
    let text = prototype_with("length_mm = 1150.0", "length_mm = -5");
    assert_bad_input(&run_with_scenario(&text, &[]), &["limb.length_mm", "-5"]);
    let text = prototype_with("ipw0_kg_m2 = 3.74", "ipw0_kg_m2 = nan");
    assert_bad_input(
        &run_with_scenario(&text, &[]),
        &["platform.ipw0_kg_m2", "NaN"],
    );
}

#[test]
fn inner_section_must_lie_inside_the_outer() {
    let text = prototype_with("w2_mm = 200.0", "w2_mm = 230.0");
    assert_bad_input(
        &run_with_scenario(&text, &[]),
        &["limb.section.w2_mm", "230", "w1_mm = 220"],
    );
    let text = prototype_with("h2_mm = 100.0", "h2_mm = 120.0");
    assert_bad_input(
        &run_with_scenario(&text, &[]),
        &["limb.section.h2_mm", "120"],
    );
}

#[test]
fn unreachable_poses_are_refused_with_the_limb() {
    let first_pose = "[[poses]]\npsi_deg = 0.0\ntheta_deg = 0.0\nz_mm = 775.0";
    let text = prototype_with(first_pose, &first_pose.replace("775.0", "1400.0"));
    assert_bad_input(
        &run_with_scenario(&text, &[]),
        &["poses[0]", "limb 1", "1150"],
    );
    // A work plane no limb reaches is refused by its own field.
    let text = prototype_with("work_plane_z_mm = 775.0", "work_plane_z_mm = 1400.0");
    assert_bad_input(
        &run_with_scenario(&text, &[]),
        &["workspace.work_plane_z_mm", "limb 1", "1150"],
    );
    assert_bad_input(
        &covalid(&["modes", "--pose", "0,0,1300"]),
        &["--pose", "limb 1", "1301.6"],
    );
    assert_bad_input(
        &covalid(&["modes", "--pose", "0,95,775"]),
        &["--pose.theta_deg", "95"],
    );
}

#[test]
fn malformed_flags_are_refused() {
    assert_bad_input(&covalid(&["modes", "--pose", "0,0"]), &["--pose"]);
    assert_bad_input(
        &covalid(&["modes", "--pose", "a,0,775"]),
        &["PSI_DEG", "'a'"],
    );
    assert_bad_input(&covalid(&["modes", "--modes", "0"]), &["--modes"]);
    assert_bad_input(&covalid(&["modes", "--modes", "500"]), &["--modes", "204"]);
    assert_bad_input(&covalid(&["modes", "--elements", "1"]), &["--elements"]);
    assert_bad_input(
        &covalid(&["modes", "no-such-scenario"]),
        &["no-such-scenario", "a3-prototype"],
    );
}

#[test]
fn bad_model_options_are_refused() {
    let text = prototype_with("elements_per_limb = 10", "elements_per_limb = 1");
    assert_bad_input(
        &run_with_scenario(&text, &[]),
        &["model.elements_per_limb", "2 to 200"],
    );
    let text = prototype_with(
        "beam_theory = \"euler-bernoulli\"",
        "beam_theory = \"bernoulli\"",
    );
    assert_bad_input(
        &run_with_scenario(&text, &[]),
        &["beam_theory", "timoshenko"],
    );
    // Shear coefficients are the section's (docs/machine-spec.md §5).
    let text = prototype_with(
        "beam_theory = \"euler-bernoulli\"",
        "beam_theory = \"timoshenko\"",
    )
    .replacen(
        "h2_mm = 100.0",
        "h2_mm = 100.0\nshear_coefficient_x = 1.5",
        1,
    );
    assert_bad_input(
        &run_with_scenario(&text, &[]),
        &["limb.section.shear_coefficient_x", "1.5", "(0, 1]"],
    );
    let text = prototype_with("poisson_ratio = 0.3", "poisson_ratio = 0.5");
    assert_bad_input(
        &run_with_scenario(&text, &[]),
        &["limb.material.poisson_ratio"],
    );
}

#[test]
fn timoshenko_option_runs_and_lowers_frequencies() {
    let eb = covalid(&["modes", "--json"]);
    let text = prototype_with(
        "beam_theory = \"euler-bernoulli\"",
        "beam_theory = \"timoshenko\"",
    );
    let tim = run_with_scenario(&text, &["--json"]);
    assert!(tim.status.success(), "{}", stderr(&tim));
    // Shear flexibility and rotary inertia both lower every frequency (Rayleigh quotient:
    // more compliance, more inertia).
    for (a, b) in frequencies(&eb).iter().zip(frequencies(&tim)) {
        assert!(b < *a, "Timoshenko {b} not below Euler-Bernoulli {a}");
    }
}

#[test]
fn run_refuses_a_time_step_too_large_for_the_stiffest_spring() {
    let text = prototype_with("substeps = 32 ", "dt_s = 1e-3\nsubsteps = 32 ");
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.toml");
    std::fs::write(&path, text).unwrap();
    let o = covalid(&["run", path.to_str().unwrap()]);
    assert_bad_input(&o, &["twin.dt_s", "limb", "beam element", "dt_s = "]);
}

#[test]
fn twin_and_validation_fields_are_checked() {
    let text = prototype_with("substeps = 32 ", "substeps = 0 ");
    assert_bad_input(
        &run_with_scenario(&text, &[]),
        &["twin.substeps", "1 to 256"],
    );
    let text = prototype_with("mac_min = 0.999", "mac_min = 1.5");
    assert_bad_input(
        &run_with_scenario(&text, &[]),
        &["validation.mac_min", "1.5"],
    );
    let text = prototype_with(
        "segments_per_limb = 10",
        "segments_per_limb = 10\nsegment_count = 3",
    );
    assert_bad_input(&run_with_scenario(&text, &[]), &["segment_count"]);
}

#[test]
fn check_refuses_a_folder_that_is_not_there() {
    assert_bad_input(
        &covalid(&["check", "no/such/folder"]),
        &["DIR", "no/such/folder"],
    );
    let dir = tempfile::tempdir().unwrap();
    assert_bad_input(
        &covalid(&["check", dir.path().to_str().unwrap()]),
        &["no scenario files"],
    );
}

/// `run --json` carries, per mode, the keys the README documents; a pose no scenario lists.
#[test]
fn run_json_has_the_documented_fields() {
    let o = covalid(&["run", "--json", "--pose", "150,20,790"]);
    assert!(o.status.success(), "{}{}", stdout(&o), stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("one JSON object");
    assert_eq!(v["scenario"], "a3-prototype");
    assert_eq!(v["pose"]["psi_deg"], 150.0);
    assert_eq!(v["pass"], true);
    assert_eq!(v["schema_version"], covalid::report::SCHEMA_VERSION);
    assert!(v["twin"]["time_domain"]["dt_s"].as_f64().unwrap() > 0.0);
    assert!(
        v["twin"]["time_domain"]["stiffest_omega_h"]
            .as_f64()
            .unwrap()
            <= 1.5
    );
    assert_eq!(v["twin"]["refinements"], serde_json::json!([10, 20, 40]));
    // The pLSCF identification of the impulse test: its settings and modes, undamped test.
    let id = &v["twin"]["time_domain"]["plscf"];
    assert_eq!(id["lines"], 400, "{id}");
    assert!(id["error"].is_null(), "{id}");
    assert!(id["modes"].as_array().unwrap().len() >= 6, "{id}");
    assert_eq!(v["twin"]["time_domain"]["stiffness_damping_s"], 0.0);
    assert!(!v["rows"].as_array().unwrap().is_empty());
    let modes = v["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 6);
    for m in modes {
        for key in [
            "fe_hz",
            "twin_eigen_hz",
            "twin_fft_hz",
            "twin_esprit_hz",
            "twin_plscf_hz",
            "twin_plscf_damping_ratio",
            "mac",
            "eigen_gap_pct",
            "fft_gap_pct",
            "plscf_gap_pct",
        ] {
            assert!(m[key].as_f64().is_some(), "{key} missing in {m}");
        }
        assert_eq!(m["pass"], true, "{m}");
        // An undamped test: its damping is reported, not judged.
        assert!(m["twin_test_damping_ratio"].is_null(), "{m}");
    }
}

/// A reader that closes its end early (`covalid modes | head -1`) ends the output, not the
/// program: no panic, exit 0.
#[test]
fn an_early_closed_stdout_is_not_a_panic() {
    use std::process::{Command, Stdio};
    let logs = tempfile::tempdir().unwrap();
    for args in [
        vec!["modes", "--no-rrd"],
        vec!["map", "--grid", "5", "--no-files"],
    ] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_covalid"))
            .args(&args)
            .current_dir(crate::common::root())
            .env("COVALID_LOGS_DIR", logs.path())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert_eq!(out.status.code(), Some(0), "{args:?}: {err}");
    }
}

/// What docs/machine-spec.md §9 refuses, at the command line: a topology the limbs' joint
/// sequences do not make, an unknown joint type, a zero-length axis, two limbs on one
/// attachment point, an override of a limb that does not exist; each exits 2 naming the field.
#[test]
fn machine_descriptions_that_are_not_mechanisms_are_refused() {
    let cases: [(&str, &str, &[&str]); 5] = [
        (
            "topology = \"3-RPS\"",
            "topology = \"3-PRS\"",
            &["machine.topology", "3-PRS", "\"3-RPS\"", "RPS, RPS, RPS"],
        ),
        (
            "type = \"R\"",
            "type = \"Q\"",
            &[
                "limb.base_joint.type",
                "\"Q\"",
                "\"R\", \"U\", \"S\" or \"fixed\"",
            ],
        ),
        (
            "axis = [0.0, 1.0, 0.0]",
            "axis = [0.0, 0.0, 0.0]",
            &["limb.base_joint.axis", "non-zero, finite length"],
        ),
        (
            "angle_deg = 30.0",
            "angle_deg = -90.0",
            &[
                "limbs.2.base_joint",
                "limbs 1 and 2 share one base_joint centre",
            ],
        ),
        (
            "[limbs.3]",
            "[limbs.5]\nangle_deg = 10.0\n\n[limbs.3]",
            &["limbs.5", "no limb 5 to override"],
        ),
    ];
    for (old, new, needles) in cases {
        assert_bad_input(&run_with_scenario(&prototype_with(old, new), &[]), needles);
    }
}

/// The old form's A3 scenario (`scenarios/a3-prototype.toml` before machine descriptions,
/// kept as a fixture in `tests/data/legacy/`) copied into a temporary folder.
fn legacy_copy(name: &str) -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(format!("{name}.toml"));
    std::fs::copy(
        root()
            .join("harness/tests/data/legacy")
            .join(format!("{name}.toml")),
        &path,
    )
    .unwrap();
    (dir, path)
}

/// A scenario of the old form is refused by every command that reads one, with exit 2 and a
/// message that names the file, `covalid convert` and where it would write; `check` names it
/// among the folder's files and still runs the others.
#[test]
fn old_form_scenarios_are_refused_naming_covalid_convert() {
    let (dir, path) = legacy_copy("a3-prototype");
    let p = path.to_str().unwrap();
    let target = dir.path().join("a3-prototype-machine.toml");
    let t = target.to_str().unwrap();
    for args in [
        vec!["modes", p],
        vec!["run", p, "--no-rrd"],
        vec!["map", p, "--grid", "3", "--no-files"],
        vec!["check", dir.path().to_str().unwrap()],
    ] {
        let o = covalid(&args);
        assert_bad_input(
            &o,
            &[
                p,
                "form before machine descriptions",
                &format!("covalid convert {p}"),
                t,
            ],
        );
        assert!(!stderr(&o).contains("panicked"), "{args:?}");
    }
    assert!(!target.exists(), "nothing is converted without being asked");
}

/// `covalid convert FILE` writes the machine form to `<stem>-machine.toml` beside it, leaves the
/// old file as it is, refuses to replace its output without `--force`, and refuses a file of
/// the new form; what it writes reads back as the committed machine form of the same A3
/// (`scenarios/a3-prototype.toml`, converted by hand): the same machine to the last bit, the
/// same poses and the same frequencies. The free-axis variant of the old form converts to its
/// option (`free = ["rx"]`, f1 = 44.54 Hz at home).
#[test]
fn convert_writes_the_machine_form_beside_the_old_file() {
    let (dir, path) = legacy_copy("a3-prototype");
    let p = path.to_str().unwrap();
    let old = std::fs::read_to_string(&path).unwrap();
    let o = covalid(&["convert", p]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let target = dir.path().join("a3-prototype-machine.toml");
    let t = target.to_str().unwrap();
    assert!(stdout(&o).contains(t), "{}", stdout(&o));
    assert_eq!(
        std::fs::read_to_string(&path).unwrap(),
        old,
        "the old file is kept"
    );
    let converted = std::fs::read_to_string(&target).unwrap();
    assert!(converted.contains("[limb]") && converted.contains("[limbs.3]"));

    // Not replaced without --force, replaced with it.
    std::fs::write(&target, format!("{converted}# the user's note\n")).unwrap();
    assert_bad_input(&covalid(&["convert", p]), &[t, "--force"]);
    assert!(
        std::fs::read_to_string(&target)
            .unwrap()
            .ends_with("# the user's note\n")
    );
    let o = covalid(&["convert", p, "--force"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&target).unwrap(), converted);
    // A file of the new form has nothing to convert.
    assert_bad_input(&covalid(&["convert", t]), &[t, "nothing to convert"]);
    // --out writes elsewhere.
    let elsewhere = dir.path().join("elsewhere.toml");
    let o = covalid(&["convert", p, "--out", elsewhere.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&elsewhere).unwrap(), converted);

    // It reads back as the committed machine form.
    let back = covalid::scenario::load_file(&target).unwrap();
    let by_hand =
        covalid::scenario::load_file(&root().join("scenarios/a3-prototype.toml")).unwrap();
    assert_eq!(back.name, by_hand.name);
    // The old form had no dampers (the committed file's are an assumption added since):
    // undamped, the two are the same machine.
    assert_eq!(back.params, undamped(&by_hand.params));
    assert_eq!(back.poses, by_hand.poses);
    assert_eq!(back.tolerances, by_hand.tolerances);
    assert_eq!(back.topology, by_hand.topology);
    for pose in ["0,0,775", "60,40,775", "200,27,760"] {
        let f = |file: &str| {
            let o = covalid(&["modes", file, "--json", "--modes", "8", "--pose", pose]);
            assert!(o.status.success(), "{}", stderr(&o));
            frequencies(&o)
        };
        assert_eq!(f(t), f("scenarios/a3-prototype.toml"), "{pose}");
    }

    let (dir, path) = legacy_copy("a3-prototype-free-r-axis");
    let o = covalid(&["convert", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let target = dir.path().join("a3-prototype-free-r-axis-machine.toml");
    let back = covalid::scenario::load_file(&target).unwrap();
    let committed =
        covalid::scenario::load_file(&root().join("scenarios/a3-prototype-free-r-axis.toml"))
            .unwrap();
    assert_eq!(back.params, undamped(&committed.params));
    let o = covalid(&["modes", target.to_str().unwrap(), "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!((frequencies(&o)[0] / 44.54204877879945 - 1.0).abs() < 1e-9);
}

/// `params` with every damper removed: what a scenario of the form before dampers describes.
fn undamped(params: &covalid_model::Params) -> covalid_model::Params {
    use covalid_model::machine::{BodyDamping, Dampers};
    let mut out = params.clone();
    for limb in &mut out.machine.limbs {
        limb.body.damping = BodyDamping::StiffnessProportional { beta_s: 0.0 };
        let base = covalid_model::params::base_joint_mut(limb);
        for set in [&mut base.translational, &mut base.rotational] {
            set.components
                .iter_mut()
                .for_each(|c| c.damping = Dampers::PerAxis([0.0; 3]));
        }
        let platform = &mut limb.platform_joint;
        for set in [&mut platform.translational, &mut platform.rotational] {
            set.components
                .iter_mut()
                .for_each(|c| c.damping = Dampers::PerAxis([0.0; 3]));
        }
    }
    out
}
