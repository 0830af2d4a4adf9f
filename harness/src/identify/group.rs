//! Measured FRFs of any nodes grouped into one FRF set a pose, converted to receptance.
//!
//! Every dataset 58 of every file given is one FRF ([`crate::calibration::uff58`]: form, units
//! and DOFs from the record's own fields, values in SI); its pose, window and axes come from its
//! ID lines ([`crate::calibration::frf_ids`]). As `correlate --frf` groups them
//! ([`crate::calibration::frf_correlate::group`]), a file set without pose lines takes one pose
//! from the caller (`--pose`), and a set where some records give a pose and others do not is
//! refused, as is a pose line that disagrees with `--pose`. Unlike `correlate --frf`, the
//! responses and references may be at any nodes: identification needs no model.
//!
//! **At one pose** the outputs are the distinct response DOFs (node, X/Y/Z) and the inputs the
//! distinct reference DOFs, each in the order of its first record; a negative direction flips
//! the record's sign, so every value is along +X, +Y, +Z of the records' axes. Every (output,
//! input) pair must be measured exactly once (the poly-reference estimator fits a full matrix
//! a line: a missing FRF is not a zero one), and every record of the pose must have the same
//! lines, window and axes. Forms may differ: each record is converted to receptance by its own
//! form at its own s (below), so that the residual terms of LSFD, which are written for
//! receptance, hold.
//!
//! **The conversion.** A record is H at s = i w (`window none`) or at s = 1 / tau + i w
//! (`window exponential tau_s tau`: the windowed response's transform; `covalid_twin::response`
//! and `frf_ids` say why). Mobility is s H and accelerance s^2 H at that same s (the transform of
//! a derivative from rest), so receptance = mobility / s = accelerance / s^2, exactly, windowed
//! or not. At a 0 Hz line of an unwindowed record s = 0 and the quotient is infinite; that line
//! is refused only if the band holds it.

use std::collections::BTreeSet;

use covalid_numerics::identification::FrfSet;
use nalgebra::Complex;

use crate::{
    calibration::{
        frf_ids::{self, Axes, Window},
        measured::DataError,
        uff58::{self, FrfForm, FrfRecord, UffDirection},
    },
    scenario::PoseSpec,
    twin::response::s_of,
};

type C64 = Complex<f64>;

/// A translational DOF: a node and an axis (0, 1, 2 for X, Y, Z of the records' frame).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Dof {
    /// The node's label (record 6).
    pub node: i32,
    /// 0, 1, 2: +X, +Y, +Z.
    pub axis: usize,
}

impl Dof {
    /// "3+Y", as the universal file's directions are named.
    pub fn name(&self) -> String {
        format!("{}{}", self.node, ["+X", "+Y", "+Z"][self.axis])
    }

    /// "+X", "+Y" or "+Z".
    pub fn direction(&self) -> &'static str {
        ["+X", "+Y", "+Z"][self.axis]
    }
}

/// Where a record came from: its file and its 1-based index among that file's datasets 58.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RecordRef {
    /// The file, as given.
    pub file: String,
    /// 1-based among the file's datasets 58.
    pub index: usize,
    /// "response 1+X / reference 1+Y".
    pub dofs: String,
}

impl RecordRef {
    /// "FRF 4 (response 1+X / reference 1+Y)", as refusals name a record.
    pub fn name(&self) -> String {
        format!("FRF {} ({})", self.index, self.dofs)
    }

    /// The refusal of `value` in `field` of this record.
    pub fn fail(
        &self,
        field: &str,
        value: impl Into<String>,
        allowed: impl Into<String>,
    ) -> DataError {
        DataError::new(
            &self.file,
            0,
            &format!("{}: {field}", self.name()),
            value,
            allowed,
        )
    }
}

/// The measured FRFs of one pose, as one FRF set in receptance.
#[derive(Debug, Clone)]
pub struct PoseFrfs {
    /// The pose.
    pub pose: PoseSpec,
    /// The window of every record of the pose.
    pub window: Window,
    /// The frame of every record's X, Y, Z.
    pub axes: Axes,
    /// The responses, in the order of their first record.
    pub outputs: Vec<Dof>,
    /// The references, in the order of their first record.
    pub inputs: Vec<Dof>,
    /// `records[o][i]`: the record of output o and input i.
    pub records: Vec<Vec<RecordRef>>,
    /// `forms[o][i]`: the form the record was written in (converted to receptance here).
    pub forms: Vec<Vec<FrfForm>>,
    /// The receptances, m/N, at each record's s ([`FrfSet`]: lines x outputs x inputs).
    pub receptance: FrfSet,
}

impl PoseFrfs {
    /// The record of output `o` and input `i`.
    pub fn record(&self, o: usize, i: usize) -> &RecordRef {
        &self.records[o][i]
    }

    /// Every node that responds, ascending.
    pub fn response_nodes(&self) -> Vec<i32> {
        self.outputs
            .iter()
            .map(|d| d.node)
            .collect::<BTreeSet<_>>()
            .into_iter()
            .collect()
    }
}

/// One record read, before grouping.
struct Loose {
    at: RecordRef,
    pose: PoseSpec,
    window: Window,
    axes: Axes,
    output: Dof,
    input: Dof,
    form: FrfForm,
    lines_hz: Vec<f64>,
    /// Along +output / +input, in the record's form, SI.
    values: Vec<C64>,
}

fn axis_of(d: UffDirection) -> (usize, f64) {
    match d {
        UffDirection::PlusX => (0, 1.0),
        UffDirection::PlusY => (1, 1.0),
        UffDirection::PlusZ => (2, 1.0),
        UffDirection::MinusX => (0, -1.0),
        UffDirection::MinusY => (1, -1.0),
        UffDirection::MinusZ => (2, -1.0),
    }
}

/// The form's unit, for messages and reports.
pub fn form_unit(form: FrfForm) -> &'static str {
    match form {
        FrfForm::Receptance => "receptance, m/N",
        FrfForm::Mobility => "mobility, m/(s N)",
        FrfForm::Accelerance => "accelerance, m/(s^2 N)",
    }
}

fn lines_text(f: &[f64]) -> String {
    match f {
        [] => "no lines".into(),
        [a] => format!("1 line at {a} Hz"),
        [a, .., b] => format!("{} lines {a} to {b} Hz", f.len()),
    }
}

/// Group `files` (each its name and its records, as [`uff58::read58`] gives them) by pose
/// (module notes); `pose` is the caller's for files without pose lines. Poses in the order of
/// their first record.
pub fn group(
    files: &[(String, Vec<FrfRecord>)],
    pose: Option<PoseSpec>,
) -> Result<Vec<PoseFrfs>, DataError> {
    let mut loose: Vec<Loose> = Vec::new();
    let mut with_pose_line: Option<(bool, String)> = None;
    for (file, records) in files {
        if records.is_empty() {
            return Err(DataError::new(
                file,
                0,
                "(datasets)",
                "no dataset 58",
                "a universal file of FRFs: at least one dataset 58 (function type 4)",
            ));
        }
        for (k, r) in records.iter().enumerate() {
            let at = RecordRef {
                file: file.clone(),
                index: k + 1,
                dofs: uff58::dof_name(r),
            };
            let ids =
                frf_ids::read(r).map_err(|(line, allowed)| at.fail("ID line", line, allowed))?;
            let has = ids.pose.is_some();
            let (first_has, first_at) = with_pose_line.get_or_insert((has, at.name()));
            if *first_has != has {
                return Err(at.fail(
                    "ID lines 3 to 5 (pose)",
                    ids.pose.map_or("(none)".into(), |p| frf_ids::pose_line(&p)),
                    format!(
                        "a pose line on every record or on none (then --pose gives it): {} of {} \
                         {} one, this record {}",
                        first_at.clone(),
                        files[0].0,
                        if *first_has {
                            "has"
                        } else {
                            "has none and others have"
                        },
                        if has { "has one" } else { "has none" }
                    ),
                ));
            }
            let record_pose = match (ids.pose, pose) {
                (Some(p), Some(q)) if p != q => {
                    return Err(at.fail(
                        "ID lines 3 to 5 (pose)",
                        frf_ids::pose_line(&p),
                        format!(
                            "the pose --pose gives, {}: a record's pose comes from its ID lines \
                             or from --pose, and they disagree",
                            frf_ids::pose_line(&q)
                        ),
                    ));
                }
                (Some(p), _) | (None, Some(p)) => p,
                (None, None) => {
                    return Err(at.fail(
                        "ID lines 3 to 5 (pose)",
                        "(none)",
                        "an ID line `pose <psi_deg> <theta_deg> <z_mm>`, or --pose for files \
                         measured at one pose",
                    ));
                }
            };
            let window = ids.window.ok_or_else(|| {
                at.fail(
                    "ID lines 3 to 5 (window)",
                    "(none)",
                    "an ID line `window none` (H at s = i w) or `window exponential tau_s <T>` \
                     (H at s = 1 / T + i w): the two differ by the whole of a light damping, \
                     which the identified damping would then carry",
                )
            })?;
            let axes = ids.axes.ok_or_else(|| {
                at.fail(
                    "ID lines 3 to 5 (axes)",
                    "(none)",
                    "an ID line `axes tool` (X Y Z the platform's u v w) or `axes base`: the \
                     shapes' directions are in that frame",
                )
            })?;
            let (oa, so) = axis_of(r.response_direction);
            let (ia, si) = axis_of(r.reference_direction);
            loose.push(Loose {
                at,
                pose: record_pose,
                window,
                axes,
                output: Dof {
                    node: r.response_node,
                    axis: oa,
                },
                input: Dof {
                    node: r.reference_node,
                    axis: ia,
                },
                form: r.form,
                lines_hz: r.frequencies_hz.clone(),
                values: r.values.iter().map(|v| v * (so * si)).collect(),
            });
        }
    }
    let mut poses: Vec<PoseSpec> = Vec::new();
    for l in &loose {
        if !poses.contains(&l.pose) {
            poses.push(l.pose);
        }
    }
    poses
        .into_iter()
        .map(|p| pose_set(loose.iter().filter(|l| l.pose == p).collect()))
        .collect()
}

/// One pose's records as an FRF set (module notes).
fn pose_set(members: Vec<&Loose>) -> Result<PoseFrfs, DataError> {
    let first = members[0];
    let same = |l: &Loose, what: &str, value: String, theirs: String| {
        l.at.fail(
            what,
            value,
            format!(
                "{theirs}, as {} of {} at the same pose has: one set of lines, window and axes a \
                 pose (the estimator fits every FRF of a pose with one set of poles)",
                first.at.name(),
                first.at.file
            ),
        )
    };
    let mut outputs: Vec<Dof> = Vec::new();
    let mut inputs: Vec<Dof> = Vec::new();
    for l in &members {
        if l.lines_hz != first.lines_hz {
            return Err(same(
                l,
                "record 12, abscissae",
                lines_text(&l.lines_hz),
                lines_text(&first.lines_hz),
            ));
        }
        if l.window != first.window {
            return Err(same(
                l,
                "ID line (window)",
                frf_ids::window_line(l.window),
                frf_ids::window_line(first.window),
            ));
        }
        if l.axes != first.axes {
            return Err(same(
                l,
                "ID line (axes)",
                frf_ids::axes_line(l.axes),
                frf_ids::axes_line(first.axes),
            ));
        }
        if !outputs.contains(&l.output) {
            outputs.push(l.output);
        }
        if !inputs.contains(&l.input) {
            inputs.push(l.input);
        }
    }
    let mut slot: Vec<Vec<Option<&Loose>>> = vec![vec![None; inputs.len()]; outputs.len()];
    for l in &members {
        let o = outputs.iter().position(|d| *d == l.output).expect("listed");
        let i = inputs.iter().position(|d| *d == l.input).expect("listed");
        if let Some(twin) = slot[o][i] {
            return Err(l.at.fail(
                "record 6, response and reference",
                format!("{} / {}", l.output.name(), l.input.name()),
                format!(
                    "a response-reference pair measured once a pose: {} of {} is the same FRF (a \
                     sign of direction changes none), and which of the two holds would be a guess",
                    twin.at.name(),
                    twin.at.file
                ),
            ));
        }
        slot[o][i] = Some(l);
    }
    for (o, row) in slot.iter().enumerate() {
        for (i, s) in row.iter().enumerate() {
            if s.is_none() {
                let by_output = row.iter().flatten().next().expect("an output has a record");
                return Err(DataError::new(
                    &first.at.file,
                    0,
                    &format!("pose {} (records 6)", frf_ids::pose_line(&first.pose)),
                    format!(
                        "no FRF of response {} to reference {}",
                        outputs[o].name(),
                        inputs[i].name()
                    ),
                    format!(
                        "every response measured for every reference at the pose (the \
                         poly-reference estimator fits the whole {} x {} matrix a line; a \
                         missing FRF is not a zero one): response {} has {} for reference {}, \
                         and reference {} is hit in {}",
                        outputs.len(),
                        inputs.len(),
                        outputs[o].name(),
                        by_output.at.name(),
                        by_output.input.name(),
                        inputs[i].name(),
                        members
                            .iter()
                            .find(|l| l.input == inputs[i])
                            .map_or("no record".into(), |l| l.at.name())
                    ),
                ));
            }
        }
    }
    let tau = first.window.tau_s();
    let s: Vec<C64> = first.lines_hz.iter().map(|&f| s_of(f, tau)).collect();
    let (no, ni) = (outputs.len(), inputs.len());
    let mut data = Vec::with_capacity(s.len() * no * ni);
    for (k, &sk) in s.iter().enumerate() {
        for row in &slot {
            for l in row.iter().flatten() {
                let v = l.values[k];
                data.push(match l.form {
                    FrfForm::Receptance => v,
                    FrfForm::Mobility => v / sk,
                    FrfForm::Accelerance => v / (sk * sk),
                });
            }
        }
    }
    let receptance = FrfSet::new(first.lines_hz.clone(), no, ni, data).map_err(|e| {
        first
            .at
            .fail("record 12", lines_text(&first.lines_hz), e.to_string())
    })?;
    Ok(PoseFrfs {
        pose: first.pose,
        window: first.window,
        axes: first.axes,
        records: slot
            .iter()
            .map(|r| r.iter().flatten().map(|l| l.at.clone()).collect())
            .collect(),
        forms: slot
            .iter()
            .map(|r| r.iter().flatten().map(|l| l.form).collect())
            .collect(),
        outputs,
        inputs,
        receptance,
    })
}
