//! Non-regression references: golden values of a named covalid version, one JSON file per
//! scenario file under `<scenario folder>/golden/<file stem>.json`, kept under version control.
//! `covalid check --bless` rewrites them (and prints what moved); without it a value that moves
//! beyond its tolerance fails the check. A change that both models follow (a parameter, a slip
//! in the shared scenario conversion) leaves the twin agreeing with the FE model; the golden
//! values still show it.

use std::path::{Path, PathBuf};

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::{
    report::{
        check::{ReferenceType, Row, Status},
        verdict::Rule,
    },
    scenario::PoseSpec,
};

/// The golden files' layout version.
pub const GOLDEN_VERSION: u32 = 1;

/// Relative tolerance of the FE model's golden frequencies: the model is deterministic (the
/// same binary gives the same bits); across machines its dense eigensolver's vectorised paths
/// differ at 1e-13. 1e-7 is a million times that, and ten times tighter than the 1e-6 the gate
/// must not exceed, so a change both models follow still shows.
pub const FE_TOLERANCE: f64 = 1e-7;

/// Relative tolerance of the twin's eigenfrequencies (N, and extrapolated): deterministic as
/// the FE model's (nalgebra's dense QR), with the same reasoning.
pub const TWIN_EIGEN_TOLERANCE: f64 = 1e-7;

/// Relative tolerance of the twin's FFT and ESPRIT frequencies: rapier's run is deterministic
/// for a given build (one world per run, no threads inside), but the peak refinement and the
/// ESPRIT pole amplify rounding of 1e-16 in the samples to about 1e-12; 1e-6 leaves a margin
/// for a different compiler's float contraction and still shows any change to the integration.
/// The pLSCF identification's frequencies take it too: its least squares and eigenvalues are
/// conditioned as ESPRIT's on the same samples (the refined poles move by rounding only).
pub const TWIN_TIME_TOLERANCE: f64 = 1e-6;

/// Relative tolerance of the references' computed values (frequencies of the FE model, or its
/// work-plane ranges from the structured solver, whose residual tolerance leaves 1e-12).
pub const REFERENCE_TOLERANCE: f64 = 1e-7;

/// One pose's golden values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GoldenPose {
    pub psi_deg: f64,
    pub theta_deg: f64,
    pub z_mm: f64,
    /// The FE model's compared frequencies, Hz.
    pub fe_hz: Vec<f64>,
    /// Per FE mode, its twin partner's frequency at N segments, Hz (null: unpaired).
    pub twin_n_hz: Vec<Option<f64>>,
    /// ... extrapolated.
    pub twin_extrapolated_hz: Vec<Option<f64>>,
    /// ... from the FFT and ESPRIT of the impulse test (null: no time domain).
    pub twin_fft_hz: Vec<Option<f64>>,
    pub twin_esprit_hz: Vec<Option<f64>>,
    /// ... from the pLSCF identification of the impulse test (absent in files blessed before
    /// it: read as an empty list, which fails until `--bless` records it).
    #[serde(default)]
    pub twin_plscf_hz: Vec<Option<f64>>,
}

/// One reference's computed value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GoldenReference {
    /// Its index in the scenario's `[[references]]`.
    pub index: usize,
    /// What it is (for people reading the file).
    pub quantity: String,
    /// The value(s) computed, Hz.
    pub computed: Vec<f64>,
}

/// A scenario file's golden values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Golden {
    pub schema_version: u32,
    /// The scenario's name.
    pub scenario: String,
    /// The covalid version that computed them, e.g. `covalid 0.2.0`.
    pub blessed_with: String,
    pub poses: Vec<GoldenPose>,
    pub references: Vec<GoldenReference>,
}

/// Where the golden file of the scenario file `scenario` lives.
pub fn path_for(scenario: &Path) -> PathBuf {
    let dir = scenario.parent().unwrap_or(Path::new("."));
    let stem = scenario
        .file_stem()
        .map_or_else(|| "scenario".into(), |s| s.to_string_lossy().into_owned());
    dir.join("golden").join(format!("{stem}.json"))
}

/// Read a golden file; `Ok(None)` when there is none.
pub fn load(path: &Path) -> Result<Option<Golden>, String> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(format!("{}: cannot be read: {e}", path.display())),
    };
    let golden: Golden = serde_json::from_str(&text)
        .map_err(|e| format!("{}: not a golden file of covalid: {e}", path.display()))?;
    if golden.schema_version != GOLDEN_VERSION {
        return Err(format!(
            "{}: schema_version = {} is not allowed: {GOLDEN_VERSION} (run covalid check \
             --bless to rewrite it)",
            path.display(),
            golden.schema_version
        ));
    }
    Ok(Some(golden))
}

/// Write a golden file (its folder created if needed).
pub fn save(path: &Path, golden: &Golden) -> anyhow::Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let mut text = serde_json::to_string_pretty(golden)?;
    text.push('\n');
    std::fs::write(path, text)?;
    Ok(())
}

fn same_pose(a: &GoldenPose, p: &PoseSpec) -> bool {
    a.psi_deg == p.psi_deg && a.theta_deg == p.theta_deg && a.z_mm == p.z_mm
}

/// One list compared with its golden counterpart as a row.
fn list_row(
    scenario: &str,
    pose: Option<PoseSpec>,
    quantity: &str,
    blessed_with: &str,
    golden: Option<&[Option<f64>]>,
    now: &[Option<f64>],
    tolerance: f64,
) -> Row {
    let mut row = Row {
        scenario: scenario.to_string(),
        pose,
        quantity: format!("{quantity} (golden)"),
        unit: "Hz".into(),
        reference_type: ReferenceType::NonRegression,
        source: blessed_with.to_string(),
        reference: Vec::new(),
        computed: now.to_vec(),
        difference_pct: Vec::new(),
        rule: Rule::RelativePct,
        tolerance: 100.0 * tolerance,
        tolerance_reason: "covalid::golden: the models are deterministic; see the constant's \
                           reason"
            .into(),
        status: Status::Pass,
        note: None,
    };
    let Some(golden) = golden else {
        row.status = Status::Fail;
        row.note = Some(
            "no golden value for this pose: run `covalid check --bless` to record them".into(),
        );
        return row;
    };
    row.reference = golden.to_vec();
    if golden.len() != now.len() {
        row.status = Status::Fail;
        row.note = Some(format!(
            "{} golden values, {} computed (the modes compared changed?)",
            golden.len(),
            now.len()
        ));
        return row;
    }
    let mut worst: Option<(usize, f64)> = None;
    for (k, (g, c)) in golden.iter().zip(now).enumerate() {
        let d = match (g, c) {
            (Some(g), Some(c)) => Some(100.0 * (c / g - 1.0)),
            (None, None) => Some(0.0),
            _ => None,
        };
        row.difference_pct.push(d);
        let size = d.map_or(f64::INFINITY, f64::abs);
        // NaN and missing values count as beyond the tolerance.
        let beyond = size.is_nan() || size > 100.0 * tolerance;
        if beyond && worst.is_none_or(|(_, w)| size > w) {
            worst = Some((k, size));
        }
    }
    if let Some((k, d)) = worst {
        row.status = Status::Fail;
        row.note = Some(format!(
            "value {} moved {d:.3e} % from its golden value (tolerance {:.0e} %)",
            k + 1,
            100.0 * tolerance
        ));
    }
    row
}

/// The non-regression rows of one pose: `now` against the golden file's entry for the pose.
pub fn pose_rows(scenario: &str, golden: Option<&Golden>, now: &GoldenPose) -> Vec<Row> {
    let pose = PoseSpec {
        psi_deg: now.psi_deg,
        theta_deg: now.theta_deg,
        z_mm: now.z_mm,
    };
    let old = golden.and_then(|g| g.poses.iter().find(|p| same_pose(p, &pose)));
    let by = golden.map_or("no golden file", |g| g.blessed_with.as_str());
    let some = |v: &[f64]| v.iter().map(|x| Some(*x)).collect::<Vec<_>>();
    type List = Vec<Option<f64>>;
    let lists: [(&str, Option<List>, List, f64); 6] = [
        (
            "FE frequencies",
            old.map(|p| some(&p.fe_hz)),
            some(&now.fe_hz),
            FE_TOLERANCE,
        ),
        (
            "twin frequencies at N",
            old.map(|p| p.twin_n_hz.clone()),
            now.twin_n_hz.clone(),
            TWIN_EIGEN_TOLERANCE,
        ),
        (
            "twin frequencies extrapolated",
            old.map(|p| p.twin_extrapolated_hz.clone()),
            now.twin_extrapolated_hz.clone(),
            TWIN_EIGEN_TOLERANCE,
        ),
        (
            "twin FFT frequencies",
            old.map(|p| p.twin_fft_hz.clone()),
            now.twin_fft_hz.clone(),
            TWIN_TIME_TOLERANCE,
        ),
        (
            "twin ESPRIT frequencies",
            old.map(|p| p.twin_esprit_hz.clone()),
            now.twin_esprit_hz.clone(),
            TWIN_TIME_TOLERANCE,
        ),
        (
            "twin pLSCF frequencies",
            old.map(|p| p.twin_plscf_hz.clone()),
            now.twin_plscf_hz.clone(),
            TWIN_TIME_TOLERANCE,
        ),
    ];
    // A quantity this run did not compute (no impulse test: no FFT or ESPRIT) has no row when
    // the golden file holds none either; a golden list that exists but holds nothing, or golden
    // values that this run no longer computes, fail (they would hide a regression).
    lists
        .into_iter()
        .filter(|(_, old, now, _)| {
            now.iter().any(Option::is_some)
                || old.as_ref().is_some_and(|o| o.iter().any(Option::is_some))
        })
        .map(|(q, old, now, tol)| {
            let mut row = list_row(scenario, Some(pose), q, by, old.as_deref(), &now, tol);
            if let Some(o) = &old
                && o.is_empty()
            {
                row.status = Status::Fail;
                row.note = Some(
                    "the golden file holds an empty list for this pose: it records nothing to \
                     compare with (covalid check --bless rewrites it)"
                        .into(),
                );
            }
            row
        })
        .collect()
}

/// The non-regression row of one reference's computed value.
pub fn reference_row(
    scenario: &str,
    pose: Option<PoseSpec>,
    golden: Option<&Golden>,
    now: &GoldenReference,
) -> Row {
    let old = golden.and_then(|g| g.references.iter().find(|r| r.index == now.index));
    let by = golden.map_or("no golden file", |g| g.blessed_with.as_str());
    let some = |v: &[f64]| v.iter().map(|x| Some(*x)).collect::<Vec<_>>();
    list_row(
        scenario,
        pose,
        &format!("references[{}]: {}", now.index, now.quantity),
        by,
        old.map(|r| some(&r.computed)).as_deref(),
        &some(&now.computed),
        REFERENCE_TOLERANCE,
    )
}

/// Values that moved by no more than this (relative) between two runs are rounding: the same
/// binary's results differ by an ulp or two when the dense solvers' threads split the work
/// differently.
pub const ROUNDING: f64 = 1e-12;

/// `new` with every value that moved from `old` by rounding only ([`ROUNDING`]) kept at its
/// old value, so that blessing twice leaves the file as it was.
pub fn keep_rounding(old: Option<&Golden>, mut new: Golden) -> Golden {
    let Some(old) = old else { return new };
    let close = |a: f64, b: f64| (b / a - 1.0).abs() <= ROUNDING;
    let keep = |o: &[Option<f64>], n: &mut [Option<f64>]| {
        if o.len() == n.len() {
            for (a, b) in o.iter().zip(n.iter_mut()) {
                if let (Some(a), Some(bv)) = (a, *b)
                    && close(*a, bv)
                {
                    *b = Some(*a);
                }
            }
        }
    };
    for p in &mut new.poses {
        let pose = PoseSpec {
            psi_deg: p.psi_deg,
            theta_deg: p.theta_deg,
            z_mm: p.z_mm,
        };
        let Some(o) = old.poses.iter().find(|q| same_pose(q, &pose)) else {
            continue;
        };
        if o.fe_hz.len() == p.fe_hz.len() {
            for (a, b) in o.fe_hz.iter().zip(p.fe_hz.iter_mut()) {
                if close(*a, *b) {
                    *b = *a;
                }
            }
        }
        keep(&o.twin_n_hz, &mut p.twin_n_hz);
        keep(&o.twin_extrapolated_hz, &mut p.twin_extrapolated_hz);
        keep(&o.twin_fft_hz, &mut p.twin_fft_hz);
        keep(&o.twin_esprit_hz, &mut p.twin_esprit_hz);
        keep(&o.twin_plscf_hz, &mut p.twin_plscf_hz);
    }
    for r in &mut new.references {
        if let Some(o) = old.references.iter().find(|q| q.index == r.index)
            && o.computed.len() == r.computed.len()
        {
            for (a, b) in o.computed.iter().zip(r.computed.iter_mut()) {
                if close(*a, *b) {
                    *b = *a;
                }
            }
        }
    }
    new
}

/// What moved between two golden files, for `--bless` to print: one line per value that
/// changed (all of them for a new file).
pub fn diff(path: &Path, old: Option<&Golden>, new: &Golden) -> Vec<String> {
    let Some(old) = old else {
        return vec![format!(
            "{}: new ({} poses, {} references)",
            path.display(),
            new.poses.len(),
            new.references.len()
        )];
    };
    let mut out = Vec::new();
    let fmt = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v:.9}"));
    for p in &new.poses {
        let pose = PoseSpec {
            psi_deg: p.psi_deg,
            theta_deg: p.theta_deg,
            z_mm: p.z_mm,
        };
        let label = format!("psi {} theta {} z {}", p.psi_deg, p.theta_deg, p.z_mm);
        let Some(o) = old.poses.iter().find(|q| same_pose(q, &pose)) else {
            out.push(format!("{}: {label}: new pose", path.display()));
            continue;
        };
        let some = |v: &[f64]| v.iter().map(|x| Some(*x)).collect::<Vec<_>>();
        for (name, a, b) in [
            ("FE", some(&o.fe_hz), some(&p.fe_hz)),
            ("twin N", o.twin_n_hz.clone(), p.twin_n_hz.clone()),
            (
                "twin extrapolated",
                o.twin_extrapolated_hz.clone(),
                p.twin_extrapolated_hz.clone(),
            ),
            ("twin FFT", o.twin_fft_hz.clone(), p.twin_fft_hz.clone()),
            (
                "twin ESPRIT",
                o.twin_esprit_hz.clone(),
                p.twin_esprit_hz.clone(),
            ),
            (
                "twin pLSCF",
                o.twin_plscf_hz.clone(),
                p.twin_plscf_hz.clone(),
            ),
        ] {
            let n = a.len().max(b.len());
            for k in 0..n {
                let (x, y) = (a.get(k).copied().flatten(), b.get(k).copied().flatten());
                if x != y {
                    let rel = x.zip(y).map_or(String::new(), |(x, y)| {
                        format!(" ({:+.3e} relative)", y / x - 1.0)
                    });
                    out.push(format!(
                        "{}: {label}: {name} f{}: {} -> {}{rel}",
                        path.display(),
                        k + 1,
                        fmt(x),
                        fmt(y)
                    ));
                }
            }
        }
    }
    for r in &new.references {
        let o = old.references.iter().find(|q| q.index == r.index);
        if o.map(|o| &o.computed) != Some(&r.computed) {
            out.push(format!(
                "{}: references[{}] ({}): {:?} -> {:?}",
                path.display(),
                r.index,
                r.quantity,
                o.map(|o| o.computed.clone()),
                r.computed
            ));
        }
    }
    if old.blessed_with != new.blessed_with {
        out.push(format!(
            "{}: blessed with {} -> {}",
            path.display(),
            old.blessed_with,
            new.blessed_with
        ));
    }
    out
}
