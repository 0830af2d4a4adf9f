//! `covalid sensitivity` as a user runs it, checked against central finite differences of
//! the frequencies re-solved with the *scenario file's* field changed: the field's TOML line is
//! edited, the text goes through the scenario parser and validation into the model, and the
//! model is solved again. So the check covers the field names, the units the table states and
//! the conversion to SI, not only Eq. 15 (which model/tests/sensitivity_fd.rs checks alone).
//!
//! The machines: the A3 prototype (its 32 parameters of the paper's Table and the limbs'
//! placement angles), the asymmetric A3 (whose per-limb overrides are parameters of their own,
//! `limbs.N.`), the 3-PRS (rails and carriages); the 2UPR-SPR at home and at a tilt, where the
//! derivative with respect to a U leg's placement angle cannot be had (see the FIXME below).
//!
//! Quantity compared: S = (v_ref / f) df/dv with v_ref = |v| (1 field unit where v = 0,
//! limb.masses.motor.mass_kg, and for a placement angle, whose value is only where its
//! origin lies: 1 deg), the relative change of f per relative change of v. Every |S| here is
//! below 1, so one absolute tolerance fits all parameters, including those with no effect.
//! (With v_ref = |v| for the angles, the step 1e-4 |v| was 0.015 deg for limb 3 at 150 deg:
//! at the prototype's home pose, whose lowest pair is split by only 5.4e-5, one limb's angle
//! splits it at first order and that step left S 3e-3 off; with 1e-4 deg the finite
//! differences converge to the reported derivative, measured by refining the step.)
//!
//! Step and tolerance (the budget of model/tests/sensitivity_fd.rs, measured at the same
//! tilted pose with the same step): relative step h = 1e-4 v_ref. Truncation of the central
//! difference, O(h^2): <= 3.3e-7 in S (section.w1_mm, whose effect runs through the 10 mm
//! walls), <= 1e-7 for the rest; rounding of the difference: the eigenvalues carry ~1e-13
//! relative error, over 2h / v = 2e-4: ~1e-9; Eq. 15's own floor (its dK/dv, dM/dv are 1e-6
//! steps of the assembled matrices): ~5e-8. The file's values are written with Rust's
//! shortest round-trip formatting, so v +- h reach the parser exactly; the mm -> m etc.
//! conversion adds 1e-16 relative, nothing at this step. Tolerance 1e-6 in S: 2.5 times the
//! sum; a wrong unit factor (1e3, 1e6, 1e9), a sign or a factor 2 changes S by O(|S|).
//! Measured here: worst 1.9e-7 (section.w1_mm, mode 1 at (30, 25, 775)); with h = 1e-3 v the
//! same entry differs by 1.8e-5, 100 times more, so the agreement is truncation-limited.

use std::{path::Path, process::Output};

use covalid::scenario::{self, Source};
use covalid_model::{ModalParams, Pose, analyze, params::pose_deg_mm};
use serde_json::Value;

use crate::common::{covalid_in, root};

/// Relative finite-difference step (absolute, in field units, for a field at zero).
const H_REL: f64 = 1e-4;

/// Agreement in S; see the header for the budget.
const TOL_S: f64 = 1e-6;

/// The prototype's parameters: the Table's 32 and the three limbs' placement angles.
const A3_PARAMETERS: usize = 35;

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

fn scenario_text(name: &str) -> String {
    std::fs::read_to_string(root().join("scenarios").join(format!("{name}.toml"))).unwrap()
}

fn prototype() -> String {
    scenario_text("a3-prototype")
}

/// `text` with the field (dotted as the scenario names it, e.g.
/// `limb.platform_joint.translational.short_axis.x_n_per_um`, `limbs.1.section.w1_mm` in an
/// inline table) set to `value`, everything else (comments, layout) as written. Panics when
/// the file has no such field, so a renamed field fails the test instead of testing nothing.
fn set_field(text: &str, field: &str, value: f64) -> String {
    fn in_value(v: &mut toml_edit::Value, parts: &[&str], value: f64) -> bool {
        match parts.split_first() {
            None => {
                let decor = v.decor().clone();
                *v = toml_edit::Value::from(value);
                *v.decor_mut() = decor;
                true
            }
            Some((first, rest)) => v
                .as_inline_table_mut()
                .and_then(|t| t.get_mut(first))
                .is_some_and(|v| in_value(v, rest, value)),
        }
    }
    fn in_item(item: &mut toml_edit::Item, parts: &[&str], value: f64) -> bool {
        match (item, parts.split_first()) {
            (toml_edit::Item::Value(v), _) => in_value(v, parts, value),
            (toml_edit::Item::Table(t), Some((first, rest))) => {
                t.get_mut(first).is_some_and(|i| in_item(i, rest, value))
            }
            _ => false,
        }
    }
    let mut doc: toml_edit::DocumentMut = text.parse().unwrap();
    let parts: Vec<&str> = field.split('.').collect();
    assert!(
        in_item(doc.as_item_mut(), &parts, value),
        "the scenario has no field {field}"
    );
    let out = doc.to_string();
    // Written so that the parser reads the very value back.
    assert_eq!(field_value(&out, field), value, "{field}");
    out
}

/// The field's value as the file says it (through the TOML parser, not our editor).
fn field_value(text: &str, field: &str) -> f64 {
    let table: toml::Table = text.parse().unwrap();
    let mut v = &toml::Value::Table(table);
    for part in field.split('.') {
        v = v.get(part).unwrap_or_else(|| panic!("no {field}"));
    }
    v.as_float()
        .or_else(|| v.as_integer().map(|i| i as f64))
        .unwrap()
}

/// The two lowest frequencies of the scenario text at `pose`, and each limb's mesh split.
fn solve(text: &str, pose: &Pose) -> (Vec<f64>, Vec<usize>) {
    let s = scenario::parse(text, Source::File("test.toml".into())).unwrap();
    let a = analyze(&s.params, pose, &ModalParams { modes: 2 }).unwrap();
    let split = a.assembly.meshes.iter().map(|m| m.elements_ab).collect();
    (a.modes.frequencies_hz, split)
}

/// The finite-difference derivative, per field unit, of `quantity(frequencies)` with respect
/// to `field` of `text` at `pose`. Central where v - h is a valid value; for a motor mass of 0
/// (the file refuses a negative mass) the one-sided second-order difference
/// (-3 q(0) + 4 q(h) - q(2h)) / 2h, also O(h^2) (its truncation term is twice the central
/// one's, still far inside the budget). Asserts that the mesh split does not change, so the
/// difference is of one mesh.
fn finite_difference(
    text: &str,
    field: &str,
    pose: &Pose,
    quantity: impl Fn(&[f64]) -> f64,
) -> (f64, f64) {
    let v = field_value(text, field);
    // A placement angle's value is where its origin happens to lie (-90, 30, 150 deg): its
    // scale is one degree, whatever the value.
    let v_ref = if v == 0.0 || field.ends_with("angle_deg") {
        1.0
    } else {
        v.abs()
    };
    let h = H_REL * v_ref;
    let at = |x: f64| {
        let (f, split) = solve(&set_field(text, field, x), pose);
        (quantity(&f), split)
    };
    let (q0, split0) = at(v);
    let (derivative, splits) = if v == 0.0 {
        let ((q1, s1), (q2, s2)) = (at(h), at(2.0 * h));
        ((-3.0 * q0 + 4.0 * q1 - q2) / (2.0 * h), [s1, s2])
    } else {
        let ((qp, sp), (qm, sm)) = (at(v + h), at(v - h));
        ((qp - qm) / (2.0 * h), [sp, sm])
    };
    for s in &splits {
        assert_eq!(s, &split0, "{field}: the mesh split jumped");
    }
    (derivative, v_ref)
}

/// What is differentiated: a function of the lowest frequencies.
type Quantity = fn(&[f64]) -> f64;

fn run_json(args: &[&str]) -> Value {
    let o = covalid(args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn bools(v: &Value) -> Vec<bool> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_bool().unwrap())
        .collect()
}

/// Checks every parameter of one pose of the JSON against the file and finite differences.
/// `cluster_mean` compares the mean of f1 and f2 (a degenerate pair), else each mode alone.
/// Returns the worst |S(cli) - S(FD)| and where.
fn check_pose(text: &str, pose_json: &Value, cluster_mean: bool, count: usize) -> (f64, String) {
    let pose = pose_deg_mm(
        pose_json["psi_deg"].as_f64().unwrap(),
        pose_json["theta_deg"].as_f64().unwrap(),
        pose_json["z_mm"].as_f64().unwrap(),
    );
    let (f0, _) = solve(text, &pose);
    let reported = floats(&pose_json["frequencies_hz"]);
    assert_eq!(reported.len(), 2);
    for j in 0..2 {
        // The same model and solver: only the JSON round trip (exact) between them.
        assert!((reported[j] - f0[j]).abs() <= 1e-12 * f0[j], "f{}", j + 1);
    }
    let parameters = pose_json["parameters"].as_array().unwrap();
    assert_eq!(parameters.len(), count, "every parameter by default");
    let mut worst = (0.0f64, String::new());
    let mut failures = Vec::new();
    for p in parameters {
        let field = p["field"].as_str().unwrap();
        let value = p["value"].as_f64().unwrap();
        let file_value = field_value(text, field);
        assert!(
            (value - file_value).abs() <= 1e-12 * file_value.abs(),
            "{field}: reported {value}, the file says {file_value}"
        );
        let dfreq = floats(&p["dfreq_per_unit"]);
        let elasticity = floats(&p["elasticity"]);
        let degenerate = bools(&p["degenerate"]);
        assert_eq!(degenerate, vec![cluster_mean; 2], "{field}");
        let quantities: Vec<(usize, Quantity, f64)> = if cluster_mean {
            // Both modes of the pair carry the pair mean's derivative.
            assert_eq!(dfreq[0], dfreq[1], "{field}");
            vec![(0, |f| (f[0] + f[1]) / 2.0, (f0[0] + f0[1]) / 2.0)]
        } else {
            vec![(0, |f| f[0], f0[0]), (1, |f| f[1], f0[1])]
        };
        for (j, quantity, f_ref) in quantities {
            // Elasticity is (v / f) df/dv, 0 at v = 0; the same numbers, rounding only.
            let expected = value * dfreq[j] / f_ref;
            assert!(
                (elasticity[j] - expected).abs() <= 1e-12 * expected.abs().max(1e-300),
                "{field}: elasticity {} vs {expected}",
                elasticity[j]
            );
            let (fd, v_ref) = finite_difference(text, field, &pose, quantity);
            let (s_cli, s_fd) = (dfreq[j] * v_ref / f_ref, fd * v_ref / f_ref);
            let err = (s_cli - s_fd).abs();
            let line = format!(
                "{field} {}: S(cli) = {s_cli:+.6e}, S(FD) = {s_fd:+.6e}, |diff| = {err:.1e}",
                if cluster_mean {
                    "mean of modes 1, 2".to_string()
                } else {
                    format!("mode {}", j + 1)
                }
            );
            if err > worst.0 {
                worst = (err, line.clone());
            }
            if err > TOL_S {
                failures.push(line);
            }
        }
    }
    assert!(
        failures.is_empty(),
        "sensitivity disagrees with finite differences of the scenario:\n{}",
        failures.join("\n")
    );
    worst
}

/// At the tilted, non-symmetric pose (30, 25, 775), where modes 1 and 2 are simple (1.9 %
/// apart), and at the prototype's home pose (0, 0, 775), where they are a near pair split by
/// 5.4e-5 relative by Ipu0 != Ipv0 (above the 1e-6 degeneracy threshold, so each mode has its
/// own derivative and it is reported): every df/dv of modes 1 and 2, for all 35 parameters
/// (the Table's 32 and the three placement angles), against finite differences of the
/// scenario field. Also checks --pose given twice.
#[test]
fn every_parameter_matches_finite_differences_of_the_scenario() {
    let text = prototype();
    let json = run_json(&[
        "sensitivity",
        "--pose",
        "30,25,775",
        "--pose",
        "0,0,775",
        "--json",
    ]);
    assert_eq!(json["scenario"], "a3-prototype");
    let poses = json["poses"].as_array().unwrap();
    assert_eq!(poses.len(), 2);
    for pose in poses {
        assert_eq!(pose["degenerate_clusters"], Value::Array(vec![]));
        let (worst, line) = check_pose(&text, pose, false, A3_PARAMETERS);
        println!(
            "worst agreement at {}: {worst:.1e} ({line})",
            pose["psi_deg"]
        );
    }
}

/// With Ipv0 = Ipu0 the home pose is three-fold symmetric and modes 1 and 2 an exact pair
/// (relative gap ~1e-14, see model/tests/sensitivity_fd.rs): both are flagged degenerate for
/// every parameter and carry the derivative of (f1 + f2) / 2, checked against the finite
/// difference of that mean for all 35 parameters (the mean is smooth even where a parameter,
/// Ipu0 or Ipv0, splits the pair and each mode alone has a kink).
#[test]
fn a_degenerate_pair_reports_the_derivative_of_its_mean() {
    let text = set_field(&prototype(), "platform.ipv0_kg_m2", 3.56);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("symmetric.toml");
    std::fs::write(&path, &text).unwrap();
    let json = run_json(&[
        "sensitivity",
        path.to_str().unwrap(),
        "--pose",
        "0,0,775",
        "--json",
    ]);
    let pose = &json["poses"][0];
    assert_eq!(pose["degenerate_clusters"], serde_json::json!([[1, 2]]));
    let (worst, line) = check_pose(&text, pose, true, A3_PARAMETERS);
    println!("worst agreement of the pair mean: {worst:.1e} ({line})");

    // The table says so too: every value of modes 1 and 2 marked, and the footnote.
    let o = covalid(&["sensitivity", path.to_str().unwrap(), "--pose", "0,0,775"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    let rows: Vec<&str> = out.lines().filter(|l| l.contains("_mm ")).collect();
    assert!(!rows.is_empty(), "{out}");
    for row in rows {
        assert_eq!(row.matches('*').count(), 4, "{row}");
    }
    assert!(out.contains("* modes 1, 2 are degenerate"), "{out}");
}

/// The default run: the built-in prototype at each of its three poses, 35 rows each, the
/// units stated; and --parameter selects by field, in the table's order.
#[test]
fn default_table_and_parameter_selection() {
    let o = covalid(&["sensitivity"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(out.matches("a3-prototype: psi").count(), 3, "{out}");
    assert_eq!(
        out.matches("limb.platform_joint.translational.short_axis.x_n_per_um")
            .count(),
        3
    );
    assert!(out.contains("N.m/urad") && out.contains("GPa") && out.contains("kg m^2"));

    let json = run_json(&[
        "sensitivity",
        "--modes",
        "3",
        "--parameter",
        "limb.platform_joint.mass_kg",
        "--parameter",
        "limb.base_joint.r_mm",
        "--json",
    ]);
    for pose in json["poses"].as_array().unwrap() {
        assert_eq!(floats(&pose["frequencies_hz"]).len(), 3);
        let fields: Vec<&str> = pose["parameters"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["field"].as_str().unwrap())
            .collect();
        assert_eq!(
            fields,
            ["limb.base_joint.r_mm", "limb.platform_joint.mass_kg"]
        );
    }
}

#[track_caller]
fn assert_bad_input(args: &[&str], needles: &[&str]) {
    let o = covalid(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    for n in needles {
        assert!(
            err.contains(n),
            "{args:?}: stderr does not name {n:?}: {err}"
        );
    }
}

#[test]
fn bad_input_exits_2_naming_the_value() {
    assert_bad_input(
        &["sensitivity", "--parameter", "limb.base_joint.rq_mm"],
        &[
            "--parameter",
            "limb.base_joint.rq_mm",
            "limb.base_joint.r_mm",
            "limb.masses.motor.mass_kg",
            "limbs.N.",
        ],
    );
    assert_bad_input(
        &["sensitivity", "--modes", "0"],
        &["--modes", "'0'", "1..=12"],
    );
    assert_bad_input(
        &["sensitivity", "--modes", "13"],
        &["--modes", "'13'", "1..=12"],
    );
    assert_bad_input(
        &["sensitivity", "--pose", "0,0,1300"],
        &["--pose", "1300", "reachable"],
    );
}

/// The scenario fields of one pose of a sensitivity JSON.
fn fields_of(pose: &Value) -> Vec<String> {
    pose["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["field"].as_str().unwrap().to_string())
        .collect()
}

/// The asymmetric A3: its per-limb overrides are parameters of their own, named by the limb
/// (`limbs.1.platform_joint...`, `limbs.2.masses.motor.mass_kg`,
/// `limbs.3.base_joint.translational.x_n_per_um`) beside the shared `limb.` values (which
/// then reach only the limbs that do not override them); every one of the 46 matches the
/// finite differences of its own field in the file, at a tilted pose.
#[test]
fn per_limb_overrides_are_parameters_of_their_own() {
    let name = "a3-prototype-asymmetric";
    let text = scenario_text(name);
    let path = format!("scenarios/{name}.toml");
    let json = run_json(&["sensitivity", &path, "--pose", "30,25,775", "--json"]);
    assert_eq!(json["machine"]["topology"], "3-RPS");
    let pose = &json["poses"][0];
    let fields = fields_of(pose);
    for own in [
        "limbs.1.platform_joint.translational.short_axis.x_n_per_um",
        "limbs.1.platform_joint.translational.cross_axis.z_n_per_um",
        "limbs.2.masses.motor.mass_kg",
        "limbs.3.base_joint.translational.x_n_per_um",
    ] {
        assert!(fields.iter().any(|f| f == own), "{own} not in {fields:?}");
    }
    // Only what a limb overrides is its own.
    assert!(
        !fields
            .iter()
            .any(|f| f.starts_with("limbs.2.platform_joint"))
    );
    let (worst, line) = check_pose(&text, pose, false, 46);
    println!("{name}: worst agreement {worst:.1e} ({line})");
}

/// The 3-PRS: its rails (springs and radius) and carriages are parameters, and all 39 match
/// finite differences of the file at a tilted pose.
#[test]
fn rail_and_carriage_parameters_of_the_3_prs() {
    let name = "z3-3prs";
    let text = scenario_text(name);
    let path = format!("scenarios/{name}.toml");
    let json = run_json(&["sensitivity", &path, "--pose", "30,25,775", "--json"]);
    assert_eq!(json["machine"]["topology"], "3-PRS");
    let pose = &json["poses"][0];
    let fields = fields_of(pose);
    for own in [
        "limb.rail.translational.z_n_per_um",
        "limb.rail.rotational.x_nm_per_urad",
        "limb.rail.r_mm",
        "limb.carriage.mass_kg",
    ] {
        assert!(fields.iter().any(|f| f == own), "{own} not in {fields:?}");
    }
    let (worst, line) = check_pose(&text, pose, false, 39);
    println!("{name}: worst agreement {worst:.1e} ({line})");
}

/// The 2UPR-SPR at a tilt: every parameter but the U legs' placement angles (the section
/// turned in an inline table, the U's spin spring, the joints' offsets along t) against
/// finite differences.
///
/// FIXME (library, `covalid sensitivity` / `covalid_model::sensitivity`): turning leg A's or
/// leg C's placement angle turns its U axis off the axis the two U joints share, which leaves
/// the Exechon's redundant constraints inconsistent: the perturbed machine no longer closes
/// (closure error 4.8e-8 at (0, 25, 775)), and instead of leaving the parameter out or
/// refusing it by name, the command fails as an internal error (exit 3), so the default
/// `covalid sensitivity scenarios/exechon-2upr-spr.toml` fails at every tilted pose. This
/// asserts today's behaviour; once fixed, check the default run here instead.
#[test]
fn the_2upr_spr_at_a_tilt() {
    let name = "exechon-2upr-spr";
    let text = scenario_text(name);
    let path = format!("scenarios/{name}.toml");
    let all = run_json(&["sensitivity", &path, "--pose", "0,0,775", "--json"]);
    let fields = fields_of(&all["poses"][0]);
    assert_eq!(fields.len(), 47);
    let broken = ["limbs.1.angle_deg", "limbs.2.angle_deg"];
    for b in broken {
        let o = covalid(&["sensitivity", &path, "--pose", "0,25,775", "--parameter", b]);
        assert_eq!(o.status.code(), Some(3), "{b}: {}", stderr(&o));
        assert!(stderr(&o).contains("do not close"), "{b}: {}", stderr(&o));
    }
    let o = covalid(&["sensitivity", &path, "--pose", "0,25,775"]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));

    let mut args = vec!["sensitivity", path.as_str(), "--pose", "0,25,775", "--json"];
    for f in fields.iter().filter(|f| !broken.contains(&f.as_str())) {
        args.extend(["--parameter", f.as_str()]);
    }
    let json = run_json(&args);
    assert_eq!(json["machine"]["topology"], "2UPR-SPR");
    let (worst, line) = check_pose(&text, &json["poses"][0], false, 45);
    println!("{name}: worst agreement {worst:.1e} ({line})");
}

/// A shared station mass is resolved per limb by its name: with limb 2 adding a mass whose
/// name sorts before the shared motor's (`a_nut`) and limb 3 one after it (`z_nut`), the
/// shared `limb.masses.motor.mass_kg` still moves the three motors and nothing else (the
/// regression: stored by limb 1's index and reused, it summed the nuts), and each limb's own
/// mass is a parameter of its own; all three against finite differences of the file.
#[test]
fn a_shared_mass_is_found_by_name_beside_a_limbs_own_masses() {
    let mut text = scenario_text("a3-prototype-motor");
    text.push_str(
        "\n[limbs.2.masses.a_nut]\nstation = \"front\"\nmass_kg = 3.0\n\
         \n[limbs.3.masses.z_nut]\nstation = \"base-joint\"\nmass_kg = 2.0\n",
    );
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("nuts.toml");
    std::fs::write(&path, &text).unwrap();
    let path = path.display().to_string();
    let json = run_json(&[
        "sensitivity",
        &path,
        "--pose",
        "30,25,775",
        "--parameter",
        "limb.masses.motor.mass_kg",
        "--parameter",
        "limbs.2.masses.a_nut.mass_kg",
        "--parameter",
        "limbs.3.masses.z_nut.mass_kg",
        "--json",
    ]);
    let pose = &json["poses"][0];
    assert_eq!(
        fields_of(pose),
        [
            "limb.masses.motor.mass_kg",
            "limbs.2.masses.a_nut.mass_kg",
            "limbs.3.masses.z_nut.mass_kg"
        ]
    );
    let (worst, line) = check_pose(&text, pose, false, 3);
    println!("nuts: worst agreement {worst:.1e} ({line})");
}
