//! FRFs in universal files (dataset 58) against pyuff 2.5.8, both ways:
//!
//! - pyuff reads what covalid writes: FRFs written by `covalid::calibration::uff58::write58`
//!   (an accelerance on even lines, a receptance on uneven lines, a mobility with negative
//!   directions) are read by `pyuff.UFF(path).read_sets()`, which must find the datasets
//!   covalid meant (164, 58, 58, 58), each record's function type (4), its response and
//!   reference nodes and directions, its data types (18 over the abscissa, the form's 8, 11 or
//!   12 over 13), its SI units labels, and every frequency and value: frequencies within
//!   E13.5's 5e-6 relative, each real and imaginary part within 5e-13 relative (half a unit of
//!   E20.12's thirteenth significant digit, as `1PE20.12` writes it); and covalid's own reader
//!   must read the same doubles pyuff read (the same decimal text, both parses correctly
//!   rounded; the even lines both computed as minimum + k increment).
//! - covalid reads what pyuff writes: two accelerances written by pyuff's `write_sets`
//!   (even and uneven spacing, pyuff's own `%20.11e` and `%13.5e`, exponents `0 0 0`) are read
//!   by `parse58`, every value within 5e-12 relative of the one pyuff was given (`%20.11e` keeps
//!   twelve significant digits), the even lines exactly (0.5 Hz steps from 5 Hz are exact in
//!   E13.5), the uneven ones within 5e-6.
//!
//! pyuff may be missing on a developer's machine: then each test prints a note and passes,
//! unless `COVALID_REQUIRE_PYUFF=1` (as `.ci/run` sets, after installing pyuff), when a
//! missing python3 or pyuff fails it.

use crate::common::{floats, python_json, pyuff_present};

use covalid::calibration::uff58::{self, FrfForm, FrfRecord, UffDirection};
use nalgebra::Complex;

/// Prints, as JSON, every dataset pyuff reads from the file named by its argument; complex
/// arrays as `{"re": [...], "im": [...]}`.
const READ_SETS: &str = r#"
import json, sys
import numpy as np
import pyuff
sets = pyuff.UFF(sys.argv[1]).read_sets()
if isinstance(sets, dict):
    sets = [sets]
def plain(v):
    if isinstance(v, np.ndarray) and np.iscomplexobj(v):
        return {"re": v.real.tolist(), "im": v.imag.tolist()}
    return v.tolist() if hasattr(v, "tolist") else v
print(json.dumps([{k: plain(v) for k, v in s.items()} for s in sets]))
"#;

/// Writes two accelerances with pyuff's `write_sets` to the file named by its argument (even
/// lines 5 + 0.5 k Hz, uneven lines 2 * 1.1^k Hz, 40 each) and prints, as JSON, the lines and
/// values it was given.
const WRITE_SETS: &str = r#"
import json, sys
import numpy as np
import pyuff
k = np.arange(40)
f_even = 5.0 + 0.5 * k
f_uneven = 2.0 * 1.1 ** k
def accelerance(f, fn, zeta):
    w = 2 * np.pi * f
    wn = 2 * np.pi * fn
    return -w**2 / (wn**2 - w**2 + 2j * zeta * wn * w)
sets = []
for (x, spacing, rsp, ref, data) in [
    (f_even, 1, (3, 3), (1, -1), accelerance(f_even, 12.3, 0.02)),
    (f_uneven, 0, (12, -2), (7, 2), 1e-3 * accelerance(f_uneven, 40.0, 0.05)),
]:
    sets.append({
        'type': 58, 'binary': 0, 'func_type': 4, 'id1': 'pyuff %d' % rsp[0],
        'rsp_node': rsp[0], 'rsp_dir': rsp[1], 'ref_node': ref[0], 'ref_dir': ref[1],
        'abscissa_spacing': spacing,
        'abscissa_spec_data_type': 18, 'abscissa_axis_units_lab': 'Hz',
        'ordinate_spec_data_type': 12, 'ordinate_axis_units_lab': 'm/s^2',
        'orddenom_spec_data_type': 13, 'orddenom_axis_units_lab': 'N',
        'data': data, 'x': x,
    })
pyuff.UFF(sys.argv[1]).write_sets(sets, mode='overwrite')
print(json.dumps([{'x': s['x'].tolist(), 're': s['data'].real.tolist(),
                   'im': s['data'].imag.tolist()} for s in sets]))
"#;

/// `read` within `relative` of `written`, relative to `written` (a zero must come back zero).
#[track_caller]
fn close(read: f64, written: f64, relative: f64, what: &str) {
    assert!(
        (read - written).abs() <= relative * written.abs(),
        "{what}: read {read:e}, written {written:e}"
    );
}

/// The records covalid writes: an accelerance of a 12.3 Hz mode on even lines, a receptance
/// of a 40 Hz mode on uneven (logarithmic) lines, and a mobility with negative directions and
/// parts across fourteen decades.
fn records() -> Vec<FrfRecord> {
    let sdof = |f: f64, fn_hz: f64, zeta: f64, power: i32| {
        let w = 2.0 * std::f64::consts::PI * f;
        let wn = 2.0 * std::f64::consts::PI * fn_hz;
        Complex::new(0.0, w).powi(power) / Complex::new(wn * wn - w * w, 2.0 * zeta * wn * w)
    };
    let even: Vec<f64> = (0..41).map(|k| 5.0 + 0.5 * k as f64).collect();
    let uneven: Vec<f64> = (0..37).map(|k| 2.0 * 1.1f64.powi(k)).collect();
    let fine: Vec<f64> = (0..25).map(|k| 0.125 * k as f64).collect();
    vec![
        FrfRecord {
            response_node: 3,
            response_direction: UffDirection::PlusZ,
            reference_node: 1,
            reference_direction: UffDirection::PlusX,
            form: FrfForm::Accelerance,
            values: even.iter().map(|&f| sdof(f, 12.3, 0.02, 2)).collect(),
            frequencies_hz: even,
            id: "accelerance 3+Z / 1+X".into(),
            notes: Vec::new(),
        },
        FrfRecord {
            response_node: 120,
            response_direction: UffDirection::PlusY,
            reference_node: 7,
            reference_direction: UffDirection::PlusZ,
            form: FrfForm::Receptance,
            values: uneven
                .iter()
                .map(|&f| sdof(f, 40.0, 0.05, 0) * 1e-4)
                .collect(),
            frequencies_hz: uneven,
            id: "receptance".into(),
            notes: Vec::new(),
        },
        FrfRecord {
            response_node: 1_000_001,
            response_direction: UffDirection::MinusX,
            reference_node: 2,
            reference_direction: UffDirection::MinusY,
            form: FrfForm::Mobility,
            values: fine
                .iter()
                .enumerate()
                .map(|(k, &f)| sdof(f, 1.0, 0.01, 1) * 10f64.powi(k as i32 - 12))
                .collect(),
            frequencies_hz: fine,
            id: String::new(),
            notes: Vec::new(),
        },
    ]
}

#[test]
fn pyuff_reads_the_frfs_covalid_writes() {
    if !pyuff_present("pyuff_reads_the_frfs_covalid_writes") {
        return;
    }
    let records = records();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("covalid58.uff");
    uff58::write58(&path, &records).unwrap();

    let sets = python_json(READ_SETS, &path, "pyuff could not read covalid's file");
    let sets = sets.as_array().unwrap();
    let types: Vec<i64> = sets.iter().map(|s| s["type"].as_i64().unwrap()).collect();
    assert_eq!(types, [164, 58, 58, 58]);
    assert_eq!(sets[0]["units_code"], 1);
    assert_eq!(sets[0]["length"].as_f64(), Some(1.0));
    assert_eq!(sets[0]["force"].as_f64(), Some(1.0));

    let ours = uff58::read58(&path).unwrap();
    assert_eq!(ours.len(), 3);
    for (j, r) in records.iter().enumerate() {
        let s = &sets[1 + j];
        let what = |key: &str| format!("FRF {}: {key}", j + 1);
        for (key, value) in [
            ("func_type", 4),
            ("rsp_node", i64::from(r.response_node)),
            ("rsp_dir", r.response_direction.code()),
            ("ref_node", i64::from(r.reference_node)),
            ("ref_dir", r.reference_direction.code()),
            ("load_case_id", 0),
            ("ord_data_type", 6),
            ("num_pts", r.values.len() as i64),
            ("abscissa_spacing", if j == 1 { 0 } else { 1 }),
            ("abscissa_spec_data_type", 18),
            ("ordinate_spec_data_type", r.form.data_type()),
            ("ordinate_len_unit_exp", 1),
            ("orddenom_spec_data_type", 13),
            ("orddenom_force_unit_exp", 1),
        ] {
            assert_eq!(s[key].as_i64(), Some(value), "{}", what(key));
        }
        let label = match r.form {
            FrfForm::Receptance => "m",
            FrfForm::Mobility => "m/s",
            FrfForm::Accelerance => "m/s^2",
        };
        assert_eq!(s["ordinate_axis_units_lab"], label, "{}", what("units"));
        assert_eq!(s["orddenom_axis_units_lab"], "N", "{}", what("units"));
        assert_eq!(s["abscissa_axis_units_lab"], "Hz", "{}", what("units"));
        let id = if r.id.is_empty() { "NONE" } else { &r.id };
        assert_eq!(s["id1"], id, "{}", what("id1"));

        let x = floats(&s["x"], &what("x"));
        let re = floats(&s["data"]["re"], &what("data re"));
        let im = floats(&s["data"]["im"], &what("data im"));
        assert_eq!(x.len(), r.frequencies_hz.len(), "{}", what("x"));
        assert_eq!(re.len(), r.values.len(), "{}", what("data"));
        for k in 0..x.len() {
            let at = |part: &str| format!("FRF {} line {k} {part}", j + 1);
            close(x[k], r.frequencies_hz[k], 5e-6, &at("frequency"));
            close(re[k], r.values[k].re, 5e-13, &at("real part"));
            close(im[k], r.values[k].im, 5e-13, &at("imaginary part"));
            // covalid's reader: the same doubles as pyuff's.
            assert_eq!(
                ours[j].frequencies_hz[k],
                x[k],
                "{}",
                at("frequency, covalid")
            );
            assert_eq!(
                ours[j].values[k],
                Complex::new(re[k], im[k]),
                "{}",
                at("value, covalid")
            );
        }
        assert_eq!(
            (
                ours[j].response_node,
                ours[j].response_direction,
                ours[j].reference_node,
                ours[j].reference_direction,
                ours[j].form
            ),
            (
                r.response_node,
                r.response_direction,
                r.reference_node,
                r.reference_direction,
                r.form
            )
        );
    }
}

#[test]
fn covalid_reads_the_frfs_pyuff_writes() {
    if !pyuff_present("covalid_reads_the_frfs_pyuff_writes") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("pyuff58.uff");
    let given = python_json(WRITE_SETS, &path, "pyuff could not write");
    let given = given.as_array().unwrap();
    let ours = uff58::read58(&path).unwrap_or_else(|e| {
        panic!(
            "{e}\n{}",
            std::fs::read_to_string(&path).unwrap_or_default()
        )
    });
    assert_eq!(ours.len(), 2);
    let dofs = [
        (3, UffDirection::PlusZ, 1, UffDirection::MinusX),
        (12, UffDirection::MinusY, 7, UffDirection::PlusY),
    ];
    for (j, (r, g)) in ours.iter().zip(given).enumerate() {
        assert_eq!(
            (
                r.response_node,
                r.response_direction,
                r.reference_node,
                r.reference_direction
            ),
            dofs[j]
        );
        assert_eq!(r.form, FrfForm::Accelerance);
        assert_eq!(r.id, format!("pyuff {}", dofs[j].0));
        let x = floats(&g["x"], "x");
        let re = floats(&g["re"], "re");
        let im = floats(&g["im"], "im");
        assert_eq!(r.values.len(), 40);
        for k in 0..40 {
            let at = |part: &str| format!("record {} line {k} {part}", j + 1);
            if j == 0 {
                // 5 + 0.5 k: E13.5 writes 5 and 0.5 exactly, and 5 + 0.5 k is exact in f64.
                assert_eq!(r.frequencies_hz[k], x[k], "{}", at("frequency"));
            } else {
                close(r.frequencies_hz[k], x[k], 5e-6, &at("frequency"));
            }
            close(r.values[k].re, re[k], 5e-12, &at("real part"));
            close(r.values[k].im, im[k], 5e-12, &at("imaginary part"));
        }
    }
}
