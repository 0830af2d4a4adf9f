//! pyuff reads back what covalid writes: a file written by `covalid::calibration::uff::write`
//! (nodes, two modes at two poses) is read by pyuff 2.5.8 (`pyuff.UFF(path).read_sets()`, the
//! reader test rigs' own scripts use), which must find the datasets covalid meant (164, 15,
//! 55, 55), dataset 164's units, the node labels and coordinates, and each mode's number,
//! frequency, modal mass, damping, pose line and node values, equal to what was written to
//! E13.5's six significant digits; and covalid's own reader must read the same numbers.
//!
//! pyuff may be missing on a developer's machine: then the test prints a note and passes,
//! unless `COVALID_REQUIRE_PYUFF=1` (as `.ci/run` sets, after installing pyuff), when a
//! missing python3 or pyuff fails it.

use crate::common::{floats, python_json, pyuff_present};

use covalid::{
    calibration::uff::{self, UffMode, UffNode},
    scenario::PoseSpec,
};
use nalgebra::Vector3;
use serde_json::Value;

/// Prints, as JSON, every dataset pyuff reads from the file named by its argument.
const READ_SETS: &str = r#"
import json, sys
import pyuff
sets = pyuff.UFF(sys.argv[1]).read_sets()
if isinstance(sets, dict):
    sets = [sets]
def plain(v):
    return v.tolist() if hasattr(v, "tolist") else v
print(json.dumps([{k: plain(v) for k, v in s.items()} for s in sets]))
"#;

fn pose(psi_deg: f64, theta_deg: f64, z_mm: f64) -> PoseSpec {
    PoseSpec {
        psi_deg,
        theta_deg,
        z_mm,
    }
}

/// E13.5 keeps six significant digits: a value read back is within half a unit of the sixth
/// digit, 5e-6 relative at most (a mantissa of 1.00000). A zero must come back zero.
#[track_caller]
fn close(read: &Value, written: f64, what: &str) {
    let read = read
        .as_f64()
        .unwrap_or_else(|| panic!("{what}: {read} is no number"));
    assert!(
        (read - written).abs() <= 5e-6 * written.abs(),
        "{what}: pyuff read {read:e}, covalid wrote {written:e}"
    );
}

#[test]
fn pyuff_reads_what_covalid_writes() {
    if !pyuff_present("pyuff_reads_what_covalid_writes") {
        return;
    }
    // Values that exercise E13.5: negative, zero, tiny, large, one that rounds up into the
    // next exponent (9.999995e5 to 1.00000E+06) and one below 1e-99 that is written as 0.
    let nodes = vec![
        UffNode {
            label: 1,
            position_mm: Vector3::new(250.0, 0.0, 775.0),
        },
        UffNode {
            label: 2,
            position_mm: Vector3::new(-125.0, -216.50635, 775.0),
        },
        UffNode {
            label: 30,
            position_mm: Vector3::new(-1.73239e-14, 9.999995e5, -0.5),
        },
        UffNode {
            label: 1001,
            position_mm: Vector3::new(1.0 / 3.0, 1e-120, 123456.0),
        },
    ];
    let labels: Vec<i64> = nodes.iter().map(|n| n.label).collect();
    let shape = |m: f64| -> Vec<(i64, Vector3<f64>)> {
        labels
            .iter()
            .enumerate()
            .map(|(k, &l)| {
                let k = (k + 1) as f64;
                let v = Vector3::new(
                    (k * m).sin(),
                    -(2.0 * k * m).cos(),
                    1e-3 * (3.0 * k * m).sin(),
                );
                (
                    l,
                    if k == 4.0 {
                        v.component_mul(&Vector3::new(1.0, 1e-110, 1e90))
                    } else {
                        v
                    },
                )
            })
            .collect()
    };
    let modes = vec![
        UffMode {
            pose: Some(pose(0.0, 0.0, 775.0)),
            mode: 1,
            frequency_hz: 61.3,
            modal_mass: 1.0,
            damping_ratio: 0.0,
            values: shape(1.0),
        },
        UffMode {
            pose: Some(pose(60.0, 40.0, 775.0)),
            mode: 4,
            frequency_hz: 94.35317,
            modal_mass: 0.5,
            damping_ratio: 0.02,
            values: shape(4.0),
        },
    ];
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("covalid.uff");
    uff::write(&path, &nodes, &modes).unwrap();

    let sets = python_json(READ_SETS, &path, "pyuff could not read covalid's file");
    let sets = sets.as_array().unwrap();
    let types: Vec<i64> = sets.iter().map(|s| s["type"].as_i64().unwrap()).collect();
    assert_eq!(types, [164, 15, 55, 55]);

    // 164: mm and milli-newtons. D25.17 writes 18 significant digits, more than the 17 that
    // name a double, so the factors come back exactly.
    let units = &sets[0];
    assert_eq!(units["units_code"], 5);
    assert_eq!(units["units_description"], "mm (milli newton)");
    assert_eq!(units["temp_mode"], 2);
    for (key, value) in [
        ("length", 1000.0),
        ("force", 1000.0),
        ("temp", 1.0),
        ("temp_offset", 273.15),
    ] {
        assert_eq!(units[key].as_f64(), Some(value), "{key}");
    }

    // 15: labels (pyuff reads them as floats) and coordinates, mm.
    let ds15 = &sets[1];
    let read_labels = floats(&ds15["node_nums"], "node_nums");
    assert_eq!(
        read_labels,
        labels.iter().map(|&l| l as f64).collect::<Vec<_>>()
    );
    for (axis, key) in ["x", "y", "z"].iter().enumerate() {
        for (k, n) in nodes.iter().enumerate() {
            // 1e-120 is below E13.5's exponents: written, and read, as 0.
            let written = if n.position_mm[axis].abs() < 1e-99 {
                0.0
            } else {
                n.position_mm[axis]
            };
            close(&ds15[key][k], written, &format!("node {} {key}", n.label));
        }
    }

    // covalid's reader reads the numbers pyuff read: the same decimal text, the same doubles.
    let ours = uff::read(&path).unwrap();
    for (k, n) in ours.nodes.iter().enumerate() {
        for (axis, key) in ["x", "y", "z"].iter().enumerate() {
            assert_eq!(
                Some(n.position_mm[axis]),
                ds15[key][k].as_f64(),
                "node {k} {key}"
            );
        }
    }

    // 55: each mode.
    for (j, m) in modes.iter().enumerate() {
        let s = &sets[2 + j];
        let what = |key: &str| format!("mode {} {key}", m.mode);
        for (key, value) in [
            ("analysis_type", 2),
            ("data_type", 2),
            ("data_ch", 2),
            ("n_data_per_node", 3),
            ("load_case", 1),
        ] {
            assert_eq!(s[key], value, "{}", what(key));
        }
        assert_eq!(s["mode_n"].as_u64(), Some(m.mode as u64));
        close(&s["freq"], m.frequency_hz, &what("freq"));
        close(&s["modal_m"], m.modal_mass, &what("modal_m"));
        close(
            &s["modal_damp_vis"],
            m.damping_ratio,
            &what("modal_damp_vis"),
        );
        let p = m.pose.unwrap();
        assert_eq!(
            s["id4"],
            format!("pose {} {} {}", p.psi_deg, p.theta_deg, p.z_mm),
            "{}",
            what("id4")
        );
        let node_nums: Vec<i64> = s["node_nums"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_i64().unwrap())
            .collect();
        assert_eq!(node_nums, labels, "{}", what("node_nums"));
        for (axis, key) in ["r1", "r2", "r3"].iter().enumerate() {
            for (k, (label, v)) in m.values.iter().enumerate() {
                let written = if v[axis].abs() < 1e-99 { 0.0 } else { v[axis] };
                close(
                    &s[key][k],
                    written,
                    &format!("mode {} node {label} {key}", m.mode),
                );
                assert_eq!(
                    Some(ours.modes[j].values[k].1[axis]),
                    s[key][k].as_f64(),
                    "covalid's reader, mode {} node {label} {key}",
                    m.mode
                );
            }
        }
        assert_eq!(ours.modes[j].frequency_hz, s["freq"].as_f64().unwrap());
    }
}
