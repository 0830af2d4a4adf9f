//! The verification table: every tested quantity of a scenario as a row with its reference
//! value and the reference's type (analytical, external, other-code, non-regression), the
//! computed value, the difference, the tolerance and the status (see [`crate::report::check`]).
//!
//! - other-code rows are the verdict's checks at each pose: the FE model against the
//!   independent twin ([`crate::verification::compare`]);
//! - analytical and external rows come from the scenario's `[[references]]`: a closed form
//!   ([`crate::verification::analytical`]) or a published value, for a mode at a pose or its range over a
//!   work plane;
//! - non-regression rows compare each pose's frequencies, and each reference's computed
//!   value, with the golden file beside the scenario ([`crate::verification::golden`]).

use covalid_model::{ModalParams, analyze, modal::platform_kinetic_split, workplane::Grid};

use crate::{
    maps::workplane::{MapSpec, compute_map},
    report::{
        check::{ReferenceType, Row, Status},
        verdict::Rule,
    },
    scenario::{PoseSpec, Quantity, Reference, ReferenceKind, Scenario},
    verification::analytical,
    verification::golden::{self, Golden, GoldenPose, GoldenReference},
    verification::pose::PoseValidation,
};

/// Whether every analytical reference of `scenario` applies to its machine (a closed form
/// holds at the home pose of machines whose home has no parasitic motion, the A3's scalar forms
/// for a three-fold symmetric RPS head): bad input otherwise, named by the reference.
pub fn check_references(scenario: &Scenario) -> Result<(), crate::scenario::ScenarioError> {
    for (i, r) in scenario.references.iter().enumerate() {
        if let (ReferenceKind::Analytical(form), Quantity::Frequency { pose, .. }) =
            (&r.kind, &r.quantity)
        {
            analytical::applies(*form, &scenario.params, pose.theta_deg, pose.z_mm).map_err(
                |why| crate::scenario::ScenarioError::Invalid {
                    origin: scenario.source.to_string(),
                    field: format!("references[{i}].closed_form"),
                    value: format!("{form:?}"),
                    allowed: why,
                },
            )?;
        }
    }
    Ok(())
}

/// The other-code rows of one pose: the verdict's checks, and the response's.
pub fn other_code_rows(scenario: &Scenario, v: &PoseValidation) -> Vec<Row> {
    v.verdict
        .modes
        .iter()
        .flat_map(|m| m.checks.iter())
        .chain(v.response.iter().flat_map(|r| r.checks.iter()))
        .map(|c| Row {
            scenario: scenario.name.clone(),
            pose: Some(v.pose),
            quantity: c.quantity.clone(),
            unit: match c.rule {
                Rule::RelativePct if c.quantity.starts_with("peak |H") => "m/N".into(),
                Rule::RelativePct if c.quantity.starts_with("zeta") => String::new(),
                Rule::RelativePct => "Hz".into(),
                _ if c.quantity.starts_with("MAC") || c.quantity.starts_with("FRAC") => {
                    String::new()
                }
                _ => "%".into(),
            },
            reference_type: ReferenceType::OtherCode,
            source: c.reference_source.clone(),
            reference: c.reference.map(Some).into_iter().collect(),
            computed: vec![c.computed],
            difference_pct: c.difference_pct.map(Some).into_iter().collect(),
            rule: c.rule,
            tolerance: c.tolerance,
            tolerance_reason: if c.quantity.contains("H_") {
                "harness/src/verification/response.rs (each tolerance's measured reason)".into()
            } else {
                format!("{}: [validation]", scenario.source)
            },
            status: if c.pass { Status::Pass } else { Status::Fail },
            note: c.message.clone(),
        })
        .collect()
}

/// One pose's values in the golden layout.
pub fn golden_pose(v: &PoseValidation) -> GoldenPose {
    let modes = &v.verdict.modes;
    GoldenPose {
        psi_deg: v.pose.psi_deg,
        theta_deg: v.pose.theta_deg,
        z_mm: v.pose.z_mm,
        fe_hz: modes.iter().map(|m| m.fe_hz).collect(),
        twin_n_hz: modes.iter().map(|m| m.twin_eigen_hz).collect(),
        twin_extrapolated_hz: modes.iter().map(|m| m.twin_extrapolated_hz).collect(),
        twin_fft_hz: modes.iter().map(|m| m.twin_fft_hz).collect(),
        twin_esprit_hz: modes.iter().map(|m| m.twin_esprit_hz).collect(),
        twin_plscf_hz: modes.iter().map(|m| m.twin_plscf_hz).collect(),
    }
}

/// What a reference's quantity came out as.
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceValue {
    /// Index in the scenario's references.
    pub index: usize,
    /// The FE model's value(s), Hz: one frequency, or [low, high].
    pub computed: Vec<f64>,
    /// For a frequency: the share of the platform's kinetic energy in each of x, y, z, u, v,
    /// w of that mode.
    pub platform_split: Option<[f64; 6]>,
}

/// How a reference's quantity is described in the table.
pub fn describe(q: &Quantity) -> String {
    match q {
        Quantity::Frequency { mode, .. } => format!("f{mode}"),
        Quantity::WorkPlaneRange {
            z_mm,
            theta_max_deg,
            grid,
            mode,
        } => format!(
            "f{mode} range over the work plane z = {z_mm} mm, theta <= {theta_max_deg} deg \
             ({grid} x {grid} grid)"
        ),
    }
}

/// Compute the FE model's side of reference `index` of `scenario`. Work-plane ranges use the
/// map's structured solver (its 1e-12 agreement with the dense path is tested in
/// `model/tests/structured.rs`).
pub fn reference_value(
    scenario: &Scenario,
    index: usize,
    reference: &Reference,
) -> Result<ReferenceValue, String> {
    let params = &scenario.params;
    match reference.quantity {
        Quantity::Frequency { pose, mode } => {
            let fe = analyze(params, &pose.to_pose(), &ModalParams { modes: mode })
                .map_err(|e| e.to_string())?;
            let f = fe.modes.frequencies_hz[mode - 1];
            let split = platform_kinetic_split(&fe.assembly, &fe.modes.shape(mode - 1));
            Ok(ReferenceValue {
                index,
                computed: vec![f],
                platform_split: Some(split),
            })
        }
        Quantity::WorkPlaneRange {
            z_mm,
            theta_max_deg,
            grid,
            mode,
        } => {
            let spec = MapSpec {
                grid: Grid {
                    z_m: z_mm * 1e-3,
                    theta_max_rad: theta_max_deg.to_radians(),
                    points_per_side: grid,
                },
                modes: mode,
                exclude_unreachable: false,
            };
            let map =
                compute_map(params, &spec, &|_| Vec::new(), &|| {}).map_err(|e| e.to_string())?;
            let values: Vec<f64> = map.frequencies_hz.iter().map(|f| f[mode - 1]).collect();
            let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            Ok(ReferenceValue {
                index,
                computed: vec![lo, hi],
                platform_split: None,
            })
        }
    }
}

const MOTIONS: [&str; 6] = ["x", "y", "z", "u", "v", "w"];

/// The row of one reference, from its computed value (or the error that kept it from being
/// computed).
pub fn reference_row(
    scenario: &Scenario,
    reference: &Reference,
    value: &Result<ReferenceValue, String>,
) -> Row {
    let (reference_type, expected, source) = match &reference.kind {
        ReferenceKind::Analytical(form) => {
            let Quantity::Frequency { pose, mode } = reference.quantity else {
                unreachable!("validated: a closed form is a frequency")
            };
            (
                ReferenceType::Analytical,
                vec![analytical::frequency_hz(
                    *form,
                    &scenario.params,
                    pose.z_mm,
                    mode,
                )],
                format!("{} [{}]", reference.source, analytical::formula(*form)),
            )
        }
        ReferenceKind::External { value_hz, .. } => (
            ReferenceType::External,
            value_hz.clone(),
            reference.source.clone(),
        ),
    };
    let pose = match reference.quantity {
        Quantity::Frequency { pose, .. } => Some(pose),
        Quantity::WorkPlaneRange { .. } => None,
    };
    let mut row = Row {
        scenario: scenario.name.clone(),
        pose,
        quantity: describe(&reference.quantity),
        unit: "Hz".into(),
        reference_type,
        source,
        reference: expected.iter().map(|x| Some(*x)).collect(),
        computed: Vec::new(),
        difference_pct: Vec::new(),
        rule: Rule::RelativePct,
        tolerance: reference.tolerance_pct,
        tolerance_reason: reference.tolerance_reason.clone(),
        status: Status::Pass,
        note: None,
    };
    let value = match value {
        Ok(v) => v,
        Err(e) => {
            row.status = Status::Fail;
            row.note = Some(format!("could not be computed: {e}"));
            return row;
        }
    };
    row.computed = value.computed.iter().map(|x| Some(*x)).collect();
    row.difference_pct = value
        .computed
        .iter()
        .zip(&expected)
        .map(|(c, r)| Some(100.0 * (c / r - 1.0)))
        .collect();
    let mut problems = Vec::new();
    if let Some(d) = row
        .difference_pct
        .iter()
        .flatten()
        .find(|d| d.abs() > reference.tolerance_pct)
    {
        problems.push(format!(
            "{d:+.4} % from the reference (tolerance {} %)",
            reference.tolerance_pct
        ));
    }
    if let (Some(want), Some(split)) = (reference.platform_motion, value.platform_split) {
        let (got, _) = split
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .expect("six shares");
        if got != want {
            problems.push(format!(
                "the mode's platform motion is mostly {} ({:.0} %), not {} as the reference says",
                MOTIONS[got],
                100.0 * split[got],
                MOTIONS[want]
            ));
        }
    }
    if !problems.is_empty() {
        let known = match &reference.kind {
            ReferenceKind::External {
                known_deviation: Some(why),
                ..
            } => Some(why.clone()),
            _ => None,
        };
        match known {
            Some(why) => {
                row.status = Status::KnownDeviation;
                row.note = Some(format!("{}; known deviation: {why}", problems.join("; ")));
            }
            None => {
                row.status = Status::Fail;
                row.note = Some(problems.join("; "));
            }
        }
    }
    row
}

/// The golden layout of a scenario's results, blessed with this covalid.
pub fn golden_of(
    scenario: &Scenario,
    poses: &[GoldenPose],
    references: &[ReferenceValue],
) -> Golden {
    Golden {
        schema_version: golden::GOLDEN_VERSION,
        scenario: scenario.name.clone(),
        blessed_with: format!("covalid {}", env!("CARGO_PKG_VERSION")),
        poses: poses.to_vec(),
        references: references
            .iter()
            .map(|r| GoldenReference {
                index: r.index,
                quantity: describe(&scenario.references[r.index].quantity),
                computed: r.computed.clone(),
            })
            .collect(),
    }
}

/// The references of `scenario` at `pose` (frequencies there), by index.
pub fn references_at(scenario: &Scenario, pose: &PoseSpec) -> Vec<usize> {
    scenario
        .references
        .iter()
        .enumerate()
        .filter(|(_, r)| matches!(r.quantity, Quantity::Frequency { pose: p, .. } if p == *pose))
        .map(|(i, _)| i)
        .collect()
}
