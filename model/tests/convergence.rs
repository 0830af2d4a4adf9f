//! Mesh convergence "as data" (spec §9: "with consistent mass each f_j falls monotonically to
//! its limit as n grows"), for the lowest 6 modes of the default scenario at the home pose
//! and a tilted pose, n = 4, 6, 8, 10, 14, 20, 28, 40 elements per limb.
//!
//! The reference values live in `tests/reference_values/convergence.json`. They were produced
//! by `generate_convergence_reference` below (ignored; run it deliberately with
//! `cargo test -p covalid-model --test model convergence:: -- --ignored generate_convergence_reference`),
//! which does NOT use the model's eigensolver: it takes the model's assembled K and M, solves
//! with nalgebra (Cholesky of M, SymmetricEigen), refines each of the lowest modes by three
//! steps of shift-and-invert iteration on the original pencil and takes the Rayleigh quotient
//! summed element by element (every contribution is positive semi-definite, so the sum has no
//! cancellation between elements). The generator checks the model's `analyze` against these
//! values before writing them. No serde_json is available to this crate, so the file is read
//! by the minimal JSON reader at the bottom of this file.
//!
//! A deliberate change of the model (element, assembly, mesh rule, parameters) changes these
//! numbers: regenerate the file and say why in the change.

// Mode loops index several parallel per-mode arrays at once; an index reads clearer.
#![allow(clippy::needless_range_loop)]

use std::{f64::consts::PI, fmt::Write as _};

use covalid_model::{
    Assembly, ModalParams, Params, Pose, analyze, assemble, assembly::MatrixKind,
    params::pose_deg_mm,
};
use nalgebra::{DVector, SymmetricEigen};

const LEVELS: [usize; 8] = [4, 6, 8, 10, 14, 20, 28, 40];
const MODES: usize = 6;
const POSES: [(&str, f64, f64, f64); 2] =
    [("home", 0.0, 0.0, 775.0), ("tilted", 30.0, 25.0, 775.0)];
const REFERENCE_PATH: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/reference_values/convergence.json"
);

/// Drift tolerance, relative in frequency, for the model's `analyze` against the table.
///
/// Why 1e-9: the model's eigensolver (Cholesky of K, QR on B = L^-1 M L^-T) was measured
/// against the refined reference at every entry of the table: <= 1e-12 relative for n <= 14,
/// <= 5.3e-11 at n = 40. The intrinsic condition of the eigenvalues against one-ulp
/// perturbations of every matrix entry (eps sum |phi| |K| |phi| / lambda, i.e. what a
/// different but equally exact summation order or platform may change) is <= 8e-10 in
/// frequency at n = 40 and far smaller at coarse meshes. 1e-9 sits above both, so it
/// tolerates cross-platform rounding; the model is deterministic, so nothing like the 1 %
/// fenris allows for its reference data is needed, and any change of the model itself (a
/// coefficient, a node position, a mass) moves these frequencies by far more than 1e-9.
const DRIFT_TOLERANCE: f64 = 1e-9;

fn prototype(n: usize) -> Params {
    let mut p = Params::prototype();
    p.mesh.elements_per_limb = n;
    p
}

fn pose_of(psi: f64, theta: f64, z: f64) -> Pose {
    pose_deg_mm(psi, theta, z)
}

/// Per mesh level n, the 6 frequencies.
type Levels = Vec<(usize, Vec<f64>)>;

/// Reference table: for each pose name, its levels.
struct Table {
    poses: Vec<(String, Levels)>,
}

impl Table {
    fn load() -> Table {
        let text = std::fs::read_to_string(REFERENCE_PATH)
            .unwrap_or_else(|e| panic!("{REFERENCE_PATH}: {e}; run the generator"));
        let json = Json::parse(&text);
        let poses = json
            .get("poses")
            .array()
            .iter()
            .map(|pose| {
                let levels = pose
                    .get("levels")
                    .array()
                    .iter()
                    .map(|l| {
                        let f: Vec<f64> = l.get("f_hz").array().iter().map(Json::number).collect();
                        (l.get("n").number() as usize, f)
                    })
                    .collect();
                (pose.get("name").string().to_owned(), levels)
            })
            .collect();
        Table { poses }
    }

    fn get(&self, pose: &str, n: usize) -> &[f64] {
        let (_, levels) = self
            .poses
            .iter()
            .find(|(name, _)| name == pose)
            .expect("pose in table");
        &levels
            .iter()
            .find(|(m, _)| *m == n)
            .expect("level in table")
            .1
    }
}

/// The model's lowest frequencies at each level.
fn model_frequencies(psi: f64, theta: f64, z: f64) -> Vec<Vec<f64>> {
    LEVELS
        .iter()
        .map(|&n| {
            analyze(
                &prototype(n),
                &pose_of(psi, theta, z),
                &ModalParams { modes: MODES },
            )
            .unwrap()
            .modes
            .frequencies_hz
        })
        .collect()
}

/// Observed order p of convergence of one mode: least-squares slope of
/// log(f_n - f_40) against log(1 / n) over n = 4 .. 20 (f_40 stands in for the limit; at
/// n <= 20 its own error is <= 1/15 of f_n - f_40 for an O(h^4) method).
fn observed_order(f: &[f64]) -> f64 {
    let last = f[LEVELS.len() - 1];
    let pts: Vec<(f64, f64)> = LEVELS
        .iter()
        .zip(f)
        .take(6)
        .map(|(&n, &fj)| ((1.0 / n as f64).ln(), (fj - last).ln()))
        .collect();
    let (mx, my) = pts.iter().fold((0.0, 0.0), |(a, b), (x, y)| (a + x, b + y));
    let (mx, my) = (mx / pts.len() as f64, my / pts.len() as f64);
    let (sxy, sxx) = pts.iter().fold((0.0, 0.0), |(a, b), (x, y)| {
        (a + (x - mx) * (y - my), b + (x - mx).powi(2))
    });
    sxy / sxx
}

/// Checks, at the home pose and at psi = 30 deg, theta = 25 deg (z = 775 mm):
/// (1) the model's lowest 6 frequencies at every level match the committed reference table
///     to `DRIFT_TOLERANCE` (1e-9 relative; reason at the constant);
/// (2) each f_j falls strictly as n grows, at every step of the ladder. No tolerance: the
///     smallest decrement in the table is 2.3e-10 relative (mode 1 of the tilted pose from
///     n = 28 to 40), 4x the largest error of the model's frequencies against the refined
///     reference (5.3e-11 at n = 40), so rounding cannot fake or hide a decrease here;
/// (3) the observed order of convergence (see `observed_order`) lies in [3, 5] for every
///     mode: the consistent-mass Hermite element converges at O(h^4) in frequency
///     (analytical.rs measures 4.0 on a bare beam); here the mesh split n_AB = round(n d/L)
///     makes the element lengths vary irregularly with n, so the successive-difference ratios
///     scatter (printed: 1.6 to 12.9, where a uniform mesh would give 5.9, 3.7, 2.0, 3.7,
///     4.3, 3.7) while the fitted order stays near 4 (measured 3.86 to 4.06).
#[test]
fn mesh_convergence_matches_reference_and_is_monotone() {
    let table = Table::load();
    let mut report = String::new();
    let mut worst_drift = 0.0f64;
    for (name, psi, theta, z) in POSES {
        let f = model_frequencies(psi, theta, z);
        for (i, &n) in LEVELS.iter().enumerate() {
            let reference = table.get(name, n);
            for j in 0..MODES {
                let d = (f[i][j] - reference[j]) / reference[j];
                worst_drift = worst_drift.max(d.abs());
                assert!(
                    d.abs() <= DRIFT_TOLERANCE,
                    "{name} n={n} mode {}: {} Hz vs reference {} Hz (relative {d:.2e})",
                    j + 1,
                    f[i][j],
                    reference[j]
                );
            }
        }
        for j in 0..MODES {
            let col: Vec<f64> = f.iter().map(|level| level[j]).collect();
            for (i, w) in col.windows(2).enumerate() {
                assert!(
                    w[1] < w[0],
                    "{name} mode {}: f rises from n={} ({} Hz) to n={} ({} Hz)",
                    j + 1,
                    LEVELS[i],
                    w[0],
                    LEVELS[i + 1],
                    w[1]
                );
            }
            let diffs: Vec<f64> = col.windows(2).map(|w| w[0] - w[1]).collect();
            let ratios: Vec<String> = diffs
                .windows(2)
                .map(|d| format!("{:.2}", d[0] / d[1]))
                .collect();
            let order = observed_order(&col);
            writeln!(
                report,
                "{name} mode {}: f(n=4) {:.6} Hz -> f(n=40) {:.9} Hz; successive differences \
                 {:.2e} .. {:.2e} Hz; their ratios {ratios:?}; observed order {order:.2}",
                j + 1,
                col[0],
                col[LEVELS.len() - 1],
                diffs[0],
                diffs[diffs.len() - 1]
            )
            .unwrap();
            assert!(
                (3.0..=5.0).contains(&order),
                "{name} mode {}: order {order}",
                j + 1
            );
        }
    }
    println!("{report}largest drift from the table: {worst_drift:.1e} relative");
}

// -------------------------------------------------------------------------------------------
// Generator of the reference table (run deliberately, see the file header).
// -------------------------------------------------------------------------------------------

/// Lowest `count` eigenvalues of the assembled pencil, refined: nalgebra solve on
/// C = L^-1 K L^-T (M = L L^T), then per mode three shift-and-invert steps on (K, M) with
/// the shift 1e-7 above the estimate, and the Rayleigh quotient summed contribution by
/// contribution.
fn refined_eigenvalues(a: &Assembly, count: usize) -> Vec<f64> {
    let (k, m) = (&a.stiffness, &a.mass);
    let l = m.clone().cholesky().expect("M positive definite").l();
    let mut x = k.clone();
    l.solve_lower_triangular_mut(&mut x);
    let mut c = x.transpose();
    l.solve_lower_triangular_mut(&mut c);
    let eig = SymmetricEigen::new((&c + c.transpose()) * 0.5);
    let mut order: Vec<usize> = (0..c.nrows()).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    order[..count]
        .iter()
        .map(|&i| {
            let estimate = eig.eigenvalues[i];
            let mut v = eig.eigenvectors.column(i).into_owned();
            l.transpose().solve_upper_triangular_mut(&mut v);
            let lu = (k - estimate * (1.0 + 1e-7) * m).lu();
            for _ in 0..3 {
                v = lu.solve(&(m * &v)).expect("shifted pencil is regular");
                v /= v.norm();
            }
            let (mut strain, mut kinetic) = (0.0, 0.0);
            for contribution in &a.contributions {
                let local = DVector::from_iterator(
                    contribution.dofs.len(),
                    contribution.dofs.iter().map(|&d| v[d]),
                );
                let q = local.dot(&(&contribution.matrix * &local));
                match contribution.kind {
                    MatrixKind::Stiffness => strain += q,
                    MatrixKind::Mass => kinetic += q,
                    MatrixKind::Damping => {}
                }
            }
            let refined = strain / kinetic;
            // The refinement must stay on the same mode (a shift 1e-7 above it).
            assert!(((refined - estimate) / estimate).abs() < 1e-7);
            refined
        })
        .collect()
}

#[test]
#[ignore = "generator of tests/reference_values/convergence.json; run deliberately"]
fn generate_convergence_reference() {
    let mut out = String::new();
    out.push_str("{\n");
    out.push_str("  \"description\": \"Lowest 6 natural frequencies (Hz) of Params::prototype() (the A3) \
                  (k_r2x as listed, Euler-Bernoulli, consistent mass) per mesh level n (elements \
                  per limb). Generated by model/tests/convergence.rs generate_convergence_reference \
                  from the model's assembled K and M with an independent eigensolver (nalgebra) \
                  refined by shift-and-invert iteration and an element-wise Rayleigh quotient.\",\n");
    out.push_str("  \"poses\": [\n");
    for (p, (name, psi, theta, z)) in POSES.iter().enumerate() {
        let _ = writeln!(
            out,
            "    {{\"name\": \"{name}\", \"psi_deg\": {psi:?}, \"theta_deg\": {theta:?}, \
             \"z_mm\": {z:?}, \"levels\": ["
        );
        for (i, &n) in LEVELS.iter().enumerate() {
            let a = assemble(&prototype(n), &pose_of(*psi, *theta, *z)).unwrap();
            let f: Vec<f64> = refined_eigenvalues(&a, MODES)
                .iter()
                .map(|l| l.sqrt() / (2.0 * PI))
                .collect();
            let model = analyze(
                &prototype(n),
                &pose_of(*psi, *theta, *z),
                &ModalParams { modes: MODES },
            )
            .unwrap();
            for j in 0..MODES {
                let d = (model.modes.frequencies_hz[j] - f[j]) / f[j];
                println!("{name} n={n} mode {}: model vs refined {d:+.1e}", j + 1);
                assert!(
                    d.abs() <= DRIFT_TOLERANCE,
                    "the model disagrees with the reference"
                );
            }
            let list: Vec<String> = f.iter().map(|x| format!("{x:?}")).collect();
            let comma = if i + 1 < LEVELS.len() { "," } else { "" };
            let _ = writeln!(
                out,
                "      {{\"n\": {n}, \"f_hz\": [{}]}}{comma}",
                list.join(", ")
            );
        }
        let comma = if p + 1 < POSES.len() { "," } else { "" };
        let _ = writeln!(out, "    ]}}{comma}");
    }
    out.push_str("  ]\n}\n");
    // The written file must read back to the same numbers.
    std::fs::write(REFERENCE_PATH, &out).unwrap();
    let table = Table::load();
    assert_eq!(table.poses.len(), POSES.len());
    println!("wrote {REFERENCE_PATH}");
}

// -------------------------------------------------------------------------------------------
// A minimal JSON reader (objects, arrays, strings without escapes other than \" and \\,
// numbers, true/false/null), enough for the reference files of this directory.
// -------------------------------------------------------------------------------------------

#[derive(Debug, Clone, PartialEq)]
enum Json {
    Null,
    Bool(bool),
    Number(f64),
    String(String),
    Array(Vec<Json>),
    Object(Vec<(String, Json)>),
}

impl Json {
    fn parse(text: &str) -> Json {
        let bytes = text.as_bytes();
        let mut pos = 0;
        let value = Self::value(bytes, &mut pos);
        Self::skip_ws(bytes, &mut pos);
        assert_eq!(pos, bytes.len(), "trailing characters in JSON");
        value
    }

    fn skip_ws(b: &[u8], pos: &mut usize) {
        while *pos < b.len() && b[*pos].is_ascii_whitespace() {
            *pos += 1;
        }
    }

    fn expect(b: &[u8], pos: &mut usize, c: u8) {
        Self::skip_ws(b, pos);
        assert_eq!(
            b.get(*pos),
            Some(&c),
            "JSON: expected '{}' at byte {}",
            c as char,
            *pos
        );
        *pos += 1;
    }

    fn value(b: &[u8], pos: &mut usize) -> Json {
        Self::skip_ws(b, pos);
        match b.get(*pos).copied() {
            Some(b'{') => {
                *pos += 1;
                let mut fields = Vec::new();
                Self::skip_ws(b, pos);
                if b[*pos] == b'}' {
                    *pos += 1;
                    return Json::Object(fields);
                }
                loop {
                    Self::skip_ws(b, pos);
                    let Json::String(key) = Self::value(b, pos) else {
                        panic!("JSON key")
                    };
                    Self::expect(b, pos, b':');
                    fields.push((key, Self::value(b, pos)));
                    Self::skip_ws(b, pos);
                    *pos += 1;
                    match b[*pos - 1] {
                        b',' => continue,
                        b'}' => return Json::Object(fields),
                        c => panic!("JSON: unexpected '{}' in object", c as char),
                    }
                }
            }
            Some(b'[') => {
                *pos += 1;
                let mut items = Vec::new();
                Self::skip_ws(b, pos);
                if b[*pos] == b']' {
                    *pos += 1;
                    return Json::Array(items);
                }
                loop {
                    items.push(Self::value(b, pos));
                    Self::skip_ws(b, pos);
                    *pos += 1;
                    match b[*pos - 1] {
                        b',' => continue,
                        b']' => return Json::Array(items),
                        c => panic!("JSON: unexpected '{}' in array", c as char),
                    }
                }
            }
            Some(b'"') => {
                *pos += 1;
                let mut s = String::new();
                while b[*pos] != b'"' {
                    if b[*pos] == b'\\' {
                        *pos += 1;
                    }
                    s.push(b[*pos] as char);
                    *pos += 1;
                }
                *pos += 1;
                Json::String(s)
            }
            Some(b't') | Some(b'f') | Some(b'n') => {
                for (word, v) in [
                    ("true", Json::Bool(true)),
                    ("false", Json::Bool(false)),
                    ("null", Json::Null),
                ] {
                    if b[*pos..].starts_with(word.as_bytes()) {
                        *pos += word.len();
                        return v;
                    }
                }
                panic!("JSON: bad literal at byte {}", *pos)
            }
            _ => {
                let start = *pos;
                while *pos < b.len()
                    && matches!(b[*pos], b'-' | b'+' | b'.' | b'e' | b'E' | b'0'..=b'9')
                {
                    *pos += 1;
                }
                let s = std::str::from_utf8(&b[start..*pos]).unwrap();
                Json::Number(
                    s.parse()
                        .unwrap_or_else(|_| panic!("JSON: bad number {s:?}")),
                )
            }
        }
    }

    fn get(&self, key: &str) -> &Json {
        match self {
            Json::Object(fields) => {
                &fields
                    .iter()
                    .find(|(k, _)| k == key)
                    .unwrap_or_else(|| panic!("no {key}"))
                    .1
            }
            _ => panic!("not an object"),
        }
    }

    fn array(&self) -> &[Json] {
        match self {
            Json::Array(items) => items,
            _ => panic!("not an array"),
        }
    }

    fn number(&self) -> f64 {
        match self {
            Json::Number(x) => *x,
            _ => panic!("not a number"),
        }
    }

    fn string(&self) -> &str {
        match self {
            Json::String(s) => s,
            _ => panic!("not a string"),
        }
    }
}

/// The reader itself, on a sample with every construct it claims to handle.
#[test]
fn json_reader_reads_what_the_generator_writes() {
    let j = Json::parse(
        r#" {"a": [1, -2.5e-3, 63.200857646], "b": {"s": "x\"y", "t": true,
        "u": null, "v": []}} "#,
    );
    let a: Vec<f64> = j.get("a").array().iter().map(Json::number).collect();
    assert_eq!(a, vec![1.0, -2.5e-3, 63.200857646]);
    assert_eq!(j.get("b").get("s").string(), "x\"y");
    assert_eq!(j.get("b").get("t"), &Json::Bool(true));
    assert_eq!(j.get("b").get("u"), &Json::Null);
    assert!(j.get("b").get("v").array().is_empty());
}
