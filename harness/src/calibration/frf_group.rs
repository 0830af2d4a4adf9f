//! Measured FRFs grouped by pose: the one reading of a universal file's datasets 58 that
//! `correlate --frf` ([`crate::calibration::frf_correlate`]) and `identify`
//! ([`crate::identify::group`]) share.
//!
//! **A record.** Every dataset 58 of every file is one FRF ([`crate::calibration::uff58`]:
//! form, units and DOFs from the record's own fields, values in SI). Its pose, window and axes
//! come from its ID lines ([`frf_ids`]): a pose line on every record or on none (then the
//! caller's `--pose` gives it; a record's pose line that disagrees with `--pose` is refused), a
//! window line and an axes line on every record. A negative direction flips the record's
//! sign, so every value is along +X, +Y, +Z of the records' axes.
//!
//! **A pose.** The records of one pose, in the order of the files and records, must have the
//! same lines, window and axes (both readers fit or compare a pose's FRFs at one set of lines:
//! one s a line), and no response-reference pair may come twice (+X/+Y and -X/+Y are the same
//! FRF: which of the two holds would be a guess).
//!
//! **The node policy** ([`NodePolicy`]), where the two readers differ:
//!
//! - [`NodePolicy::OnePoint`] (`correlate --frf`): the FE model gives the tool point's own
//!   FRFs, so every record is a driving-point or transfer FRF at one point (response node =
//!   reference node), one node a pose, and one form a pose (CSAC and CSF compare a line's FRFs
//!   as one vector, which mixed forms would make meaningless).
//! - [`NodePolicy::AnyNodes`] (`identify`): responses and references at any nodes, forms
//!   mixed (each record is converted to receptance by its own form: identification needs no
//!   model, and LSFD's residual terms are written for receptance).

use nalgebra::Complex;

use crate::{
    calibration::{
        frf_ids::{self, Axes, Window},
        measured::DataError,
        uff58::{self, FrfForm, FrfRecord, UffDirection},
    },
    scenario::PoseSpec,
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
        format!("{}{}", self.node, self.direction())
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

/// Which nodes a pose's records may have (module notes).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NodePolicy {
    /// One point a pose, response node = reference node, one form a pose (`correlate --frf`).
    OnePoint,
    /// Any responses and references, any forms (`identify`).
    AnyNodes,
}

/// One record, read.
#[derive(Debug, Clone)]
pub struct GroupedFrf {
    /// Where it came from.
    pub at: RecordRef,
    /// Its response DOF, along +X, +Y or +Z.
    pub output: Dof,
    /// Its reference DOF, along +X, +Y or +Z.
    pub input: Dof,
    /// The form it was written in.
    pub form: FrfForm,
    /// Its values along +output / +input, in the record's form, SI.
    pub values: Vec<C64>,
}

/// The records of one pose.
#[derive(Debug, Clone)]
pub struct FrfPoseRecords {
    /// The pose.
    pub pose: PoseSpec,
    /// The window of every record.
    pub window: Window,
    /// The frame of every record's X, Y, Z.
    pub axes: Axes,
    /// The lines of every record, Hz.
    pub lines_hz: Vec<f64>,
    /// The records, in the order of the files and of the records within each.
    pub frfs: Vec<GroupedFrf>,
}

impl FrfPoseRecords {
    /// The first record of the pose.
    pub fn first(&self) -> &GroupedFrf {
        &self.frfs[0]
    }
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

/// "400 lines 20 to 150 Hz", for messages.
pub fn lines_text(f: &[f64]) -> String {
    match f {
        [] => "no lines".into(),
        [a] => format!("1 line at {a} Hz"),
        [a, .., b] => format!("{} lines {a} to {b} Hz", f.len()),
    }
}

/// Group `files` (each its name and its records, as [`uff58::read58`] gives them) by pose
/// under `policy` (module notes); `pose` is the caller's for files without pose lines. Poses in
/// the order of their first record.
pub fn group(
    files: &[(&str, &[FrfRecord])],
    pose: Option<PoseSpec>,
    policy: NodePolicy,
) -> Result<Vec<FrfPoseRecords>, DataError> {
    let mut out: Vec<FrfPoseRecords> = Vec::new();
    // Whether the first record had a pose line, and which record (and file) it was.
    let mut with_pose_line: Option<(bool, RecordRef)> = None;
    for &(file, records) in files {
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
                file: file.to_string(),
                index: k + 1,
                dofs: uff58::dof_name(r),
            };
            let ids =
                frf_ids::read(r).map_err(|(line, allowed)| at.fail("ID line", line, allowed))?;
            let has = ids.pose.is_some();
            let (first_has, first_at) = with_pose_line.get_or_insert((has, at.clone()));
            if *first_has != has {
                return Err(at.fail(
                    "ID lines 3 to 5 (pose)",
                    ids.pose.map_or("(none)".into(), |p| frf_ids::pose_line(&p)),
                    format!(
                        "a pose line on every record or on none (then --pose gives it): {} of {} \
                         {} one, this record {}",
                        first_at.name(),
                        first_at.file,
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
                     (H at s = 1 / T + i w): the two differ by the whole of a light damping",
                )
            })?;
            let axes = ids.axes.ok_or_else(|| {
                at.fail(
                    "ID lines 3 to 5 (axes)",
                    "(none)",
                    "an ID line `axes tool` (X Y Z the platform's u v w) or `axes base`: the \
                     directions X, Y, Z are in that frame",
                )
            })?;
            if policy == NodePolicy::OnePoint && r.response_node != r.reference_node {
                return Err(at.fail(
                    "record 6, reference node",
                    r.reference_node.to_string(),
                    format!(
                        "the response node {}: the FE model gives the tool point's own FRFs \
                         (driving point and transfer at one point)",
                        r.response_node
                    ),
                ));
            }
            let (oa, so) = axis_of(r.response_direction);
            let (ia, si) = axis_of(r.reference_direction);
            let frf = GroupedFrf {
                output: Dof {
                    node: r.response_node,
                    axis: oa,
                },
                input: Dof {
                    node: r.reference_node,
                    axis: ia,
                },
                form: r.form,
                values: r.values.iter().map(|v| v * (so * si)).collect(),
                at,
            };
            match out.iter_mut().find(|p| p.pose == record_pose) {
                None => out.push(FrfPoseRecords {
                    pose: record_pose,
                    window,
                    axes,
                    lines_hz: r.frequencies_hz.clone(),
                    frfs: vec![frf],
                }),
                Some(p) => {
                    join(p, frf, window, axes, &r.frequencies_hz, policy)?;
                }
            }
        }
    }
    Ok(out)
}

/// Add `frf` to its pose `p`, refusing what the pose cannot hold (module notes).
fn join(
    p: &mut FrfPoseRecords,
    frf: GroupedFrf,
    window: Window,
    axes: Axes,
    lines_hz: &[f64],
    policy: NodePolicy,
) -> Result<(), DataError> {
    let first = p.first();
    let rule = match policy {
        NodePolicy::OnePoint => "one point, frame, window, form and set of lines a pose",
        NodePolicy::AnyNodes => {
            "one set of lines, window and axes a pose (the estimator fits every FRF of a pose \
             with one set of poles)"
        }
    };
    let same = |what: &str, value: String, theirs: String| {
        frf.at.fail(
            what,
            value,
            format!(
                "{theirs}, as {} of {} at the same pose has: {rule}",
                first.at.name(),
                first.at.file
            ),
        )
    };
    if policy == NodePolicy::OnePoint && frf.output.node != first.output.node {
        return Err(same(
            "record 6, response node",
            frf.output.node.to_string(),
            first.output.node.to_string(),
        ));
    }
    if lines_hz != p.lines_hz {
        return Err(same(
            "record 12, abscissae",
            lines_text(lines_hz),
            lines_text(&p.lines_hz),
        ));
    }
    if window != p.window {
        return Err(same(
            "ID line (window)",
            frf_ids::window_line(window),
            frf_ids::window_line(p.window),
        ));
    }
    if axes != p.axes {
        return Err(same(
            "ID line (axes)",
            frf_ids::axes_line(axes),
            frf_ids::axes_line(p.axes),
        ));
    }
    if policy == NodePolicy::OnePoint && frf.form != first.form {
        return Err(same(
            "record 9, specific data type",
            frf.form.data_type().to_string(),
            first.form.data_type().to_string(),
        ));
    }
    if let Some(twin) = p
        .frfs
        .iter()
        .find(|f| f.output == frf.output && f.input == frf.input)
    {
        return Err(frf.at.fail(
            "record 6, response and reference directions",
            frf.at.dofs.clone(),
            format!(
                "a response-reference pair measured once a pose: {} of {} is the same FRF (a \
                 sign of direction changes none), and which of the two holds would be a guess",
                twin.at.name(),
                twin.at.file
            ),
        ));
    }
    p.frfs.push(frf);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A receptance record of `response` / `reference` (node, direction) at pose (0, 0, 775),
    /// windowless, in the base frame, values 1 + k i at line k.
    fn record(response: (i32, UffDirection), reference: (i32, UffDirection)) -> FrfRecord {
        FrfRecord {
            response_node: response.0,
            response_direction: response.1,
            reference_node: reference.0,
            reference_direction: reference.1,
            form: FrfForm::Receptance,
            frequencies_hz: vec![10.0, 20.0, 30.0],
            values: (0..3).map(|k| C64::new(1.0, k as f64)).collect(),
            id: "test".into(),
            notes: vec![
                "pose 0 0 775".into(),
                "window none".into(),
                "axes base".into(),
            ],
        }
    }

    /// The one-point policy refuses a transfer FRF between two nodes, naming the record's
    /// field and value; the any-nodes policy groups it, with the sign of a negative direction
    /// applied. Both refuse a pair given twice.
    #[test]
    fn the_two_node_policies() {
        use UffDirection::{MinusX, PlusX, PlusY};
        let records = vec![
            record((1, PlusX), (1, PlusX)),
            record((2, MinusX), (1, PlusY)),
        ];
        let files = [("t.unv", records.as_slice())];
        let e = group(&files, None, NodePolicy::OnePoint).unwrap_err();
        assert_eq!(
            e.column,
            "FRF 2 (response 2-X / reference 1+Y): record 6, reference node"
        );
        assert_eq!(e.value, "1");
        let poses = group(&files, None, NodePolicy::AnyNodes).unwrap();
        assert_eq!(poses.len(), 1);
        let p = &poses[0];
        assert_eq!(p.frfs.len(), 2);
        assert_eq!(p.frfs[1].output, Dof { node: 2, axis: 0 });
        assert_eq!(p.frfs[1].input, Dof { node: 1, axis: 1 });
        assert_eq!(p.frfs[1].values[2], C64::new(-1.0, -2.0));
        let twice = vec![
            record((1, PlusX), (1, PlusY)),
            record((1, MinusX), (1, PlusY)),
        ];
        for policy in [NodePolicy::OnePoint, NodePolicy::AnyNodes] {
            let e = group(&[("t.unv", twice.as_slice())], None, policy).unwrap_err();
            assert!(
                e.column
                    .ends_with("record 6, response and reference directions"),
                "{policy:?}: {e}"
            );
            assert!(
                e.allowed
                    .contains("FRF 1 (response 1+X / reference 1+Y) of t.unv"),
                "{e}"
            );
        }
    }

    /// Records of two files at two poses: poses in the order of their first record, each with
    /// its records in the files' order; a record at one pose with other lines is refused,
    /// naming the pose's first record and its file.
    #[test]
    fn poses_across_files() {
        use UffDirection::{PlusX, PlusY};
        let a = vec![record((1, PlusX), (1, PlusX))];
        let mut b = vec![
            record((1, PlusY), (1, PlusX)),
            record((1, PlusX), (1, PlusX)),
        ];
        b[1].notes[0] = "pose 0 40 775".into();
        let poses = group(
            &[("a.unv", a.as_slice()), ("b.unv", b.as_slice())],
            None,
            NodePolicy::OnePoint,
        )
        .unwrap();
        assert_eq!(poses.len(), 2);
        assert_eq!(poses[0].frfs.len(), 2);
        assert_eq!(poses[0].frfs[1].at.file, "b.unv");
        assert_eq!(poses[1].pose.theta_deg, 40.0);
        b[0].frequencies_hz[2] = 31.0;
        let e = group(
            &[("a.unv", a.as_slice()), ("b.unv", b.as_slice())],
            None,
            NodePolicy::AnyNodes,
        )
        .unwrap_err();
        assert_eq!(e.file, "b.unv");
        assert!(e.column.ends_with("record 12, abscissae"), "{e}");
        assert!(
            e.allowed
                .contains("as FRF 1 (response 1+X / reference 1+X) of a.unv"),
            "{e}"
        );
    }
}
