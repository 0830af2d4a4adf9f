//! Measured FRFs of any nodes grouped into one FRF set a pose, converted to receptance.
//!
//! The records are read and grouped by pose by [`crate::calibration::frf_group`], the reading
//! `correlate --frf` shares, under its any-nodes policy: every dataset 58 of every file given
//! is one FRF (form, units and DOFs from the record's own fields, values in SI; pose, window
//! and axes from its ID lines; a file set without pose lines takes one pose from `--pose`, a
//! mixture or a pose line against `--pose` is refused), one set of lines, window and axes a
//! pose, every response-reference pair once, a negative direction flipping the sign. Unlike
//! `correlate --frf`, the responses and references may be at any nodes: identification needs no
//! model.
//!
//! **At one pose** the outputs are the distinct response DOFs (node, X/Y/Z) and the inputs the
//! distinct reference DOFs, each in the order of its first record, and every (output, input)
//! pair must be measured (the poly-reference estimator fits a full matrix a line: a missing
//! FRF is not a zero one). Forms may differ: each record is converted to receptance by its own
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
        frf_group::{self, FrfPoseRecords, GroupedFrf, NodePolicy, lines_text},
        frf_ids::{self, Axes, Window},
        measured::DataError,
        uff58::{FrfForm, FrfRecord},
    },
    scenario::PoseSpec,
    twin::response::s_of,
};

type C64 = Complex<f64>;

pub use crate::calibration::frf_group::{Dof, RecordRef};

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

/// The form's unit, for messages and reports.
pub fn form_unit(form: FrfForm) -> &'static str {
    match form {
        FrfForm::Receptance => "receptance, m/N",
        FrfForm::Mobility => "mobility, m/(s N)",
        FrfForm::Accelerance => "accelerance, m/(s^2 N)",
    }
}

/// Group `files` (each its name and its records, as
/// [`crate::calibration::uff58::read58`] gives them) by pose (module notes); `pose` is the
/// caller's for files without pose lines. Poses in the order of their first record.
pub fn group(
    files: &[(String, Vec<FrfRecord>)],
    pose: Option<PoseSpec>,
) -> Result<Vec<PoseFrfs>, DataError> {
    let files: Vec<(&str, &[FrfRecord])> = files
        .iter()
        .map(|(f, r)| (f.as_str(), r.as_slice()))
        .collect();
    frf_group::group(&files, pose, NodePolicy::AnyNodes)?
        .into_iter()
        .map(pose_set)
        .collect()
}

/// One pose's records as an FRF set (module notes).
fn pose_set(p: FrfPoseRecords) -> Result<PoseFrfs, DataError> {
    let members = &p.frfs;
    let first = p.first();
    let mut outputs: Vec<Dof> = Vec::new();
    let mut inputs: Vec<Dof> = Vec::new();
    for l in members {
        if !outputs.contains(&l.output) {
            outputs.push(l.output);
        }
        if !inputs.contains(&l.input) {
            inputs.push(l.input);
        }
    }
    // Each pair once: the grouping refused a second record of a pair.
    let mut slot: Vec<Vec<Option<&GroupedFrf>>> = vec![vec![None; inputs.len()]; outputs.len()];
    for l in members {
        let o = outputs.iter().position(|d| *d == l.output).expect("listed");
        let i = inputs.iter().position(|d| *d == l.input).expect("listed");
        slot[o][i] = Some(l);
    }
    for (o, row) in slot.iter().enumerate() {
        for (i, s) in row.iter().enumerate() {
            if s.is_none() {
                let by_output = row.iter().flatten().next().expect("an output has a record");
                return Err(DataError::new(
                    &first.at.file,
                    0,
                    &format!("pose {} (records 6)", frf_ids::pose_line(&p.pose)),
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
    let tau = p.window.tau_s();
    let s: Vec<C64> = p.lines_hz.iter().map(|&f| s_of(f, tau)).collect();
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
    let receptance = FrfSet::new(p.lines_hz.clone(), no, ni, data).map_err(|e| {
        first
            .at
            .fail("record 12", lines_text(&p.lines_hz), e.to_string())
    })?;
    Ok(PoseFrfs {
        pose: p.pose,
        window: p.window,
        axes: p.axes,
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
