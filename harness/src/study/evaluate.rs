//! One design's outputs: its scenario (or the reason it was refused), then each output the
//! study asks for, through the same library functions the commands use: the work-plane map
//! (`maps::workplane::compute_map`, f1min and where it lies), the reach marks
//! (`maps::reach::marker`), the compliance map (`maps::compliance::compute`), the FE model's
//! `analyze` at listed poses, and the zero-order lobes (`machining::stability::pose_lobes`).
//! Designs run in parallel on the current rayon pool (each map also spreads its poses there).

use covalid_model::{ModalParams, analyze, workplane};
use rayon::prelude::*;

use super::design::{Design, design_scenario};
use super::spec::Study;
use crate::machining::stability::{ScanParams, pose_lobes};
use crate::maps::{compliance, reach, workplane::MapSpec, workplane::compute_map};
use crate::scenario::Scenario;

/// What became of a design.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Every output computed.
    Ok,
    /// The scenario validation refused the design, or an output's pose or cut does not suit
    /// it (an unreachable pose, no damping for a receptance): the design's input is at fault.
    Refused,
    /// A solver failed on a design it accepted.
    Failed,
}

impl Status {
    /// As the results write it.
    pub fn name(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Refused => "refused",
            Status::Failed => "failed",
        }
    }

    /// From the results' text.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "ok" => Some(Status::Ok),
            "refused" => Some(Status::Refused),
            "failed" => Some(Status::Failed),
            _ => None,
        }
    }
}

/// One row of the results.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignRow {
    /// The row of the design, 0-based.
    pub index: usize,
    /// The parameters' values, in the fields' units, in the study's order.
    pub values: Vec<f64>,
    /// The outputs in [`columns`]' order; `None` where not computed.
    pub outputs: Vec<Option<f64>>,
    /// What became of it.
    pub status: Status,
    /// Why it was refused or failed (empty when ok).
    pub reason: String,
}

/// One output column.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputColumn {
    /// Its name in the results, unit in the name (`f1min_hz`).
    pub name: String,
    /// Its unit (`Hz`, `deg`, `m/N`, `mm`, `1`).
    pub unit: &'static str,
    /// What it is.
    pub description: String,
    /// Whether Sobol' indices are computed for it (a quantity, not a location).
    pub indices: bool,
}

fn col(
    name: impl Into<String>,
    unit: &'static str,
    description: impl Into<String>,
    indices: bool,
) -> OutputColumn {
    OutputColumn {
        name: name.into(),
        unit,
        description: description.into(),
        indices,
    }
}

/// The output columns of `study`, in the results' order.
pub fn columns(study: &Study) -> Vec<OutputColumn> {
    let o = &study.outputs;
    let plane = format!(
        "over the work plane ({} x {} grid, theta <= theta_max)",
        o.plane.grid, o.plane.grid
    );
    let mut c = Vec::new();
    if o.f1min {
        c.push(col(
            "f1min_hz",
            "Hz",
            format!("the least first natural frequency {plane}"),
            true,
        ));
        c.push(col(
            "f1min_theta_x_deg",
            "deg",
            "where f1min lies: theta_x of its pose",
            false,
        ));
        c.push(col(
            "f1min_theta_y_deg",
            "deg",
            "where f1min lies: theta_y of its pose",
            false,
        ));
    }
    if o.reachable_share {
        c.push(col(
            "reachable_share",
            "1",
            format!("the share of the grid points {plane} that are reachable (strokes, joint ranges, singularity, interference)"),
            true,
        ));
    }
    if o.peak_compliance {
        c.push(col(
            "peak_compliance_m_per_n",
            "m/N",
            format!(
                "the largest tool-point receptance |H_dd| along the tool frame's x, y, z {plane}"
            ),
            true,
        ));
        c.push(col(
            "peak_compliance_at_hz",
            "Hz",
            "the frequency of that peak",
            false,
        ));
        c.push(col(
            "peak_compliance_theta_x_deg",
            "deg",
            "where that peak lies: theta_x",
            false,
        ));
        c.push(col(
            "peak_compliance_theta_y_deg",
            "deg",
            "where that peak lies: theta_y",
            false,
        ));
    }
    for (i, p) in o.poses.iter().enumerate() {
        for k in 1..=o.modes {
            c.push(col(
                format!("pose{}_f{k}_hz", i + 1),
                "Hz",
                format!(
                    "natural frequency {k} at psi {} deg, theta {} deg, z {} mm",
                    p.psi_deg, p.theta_deg, p.z_mm
                ),
                true,
            ));
        }
    }
    if let Some(ch) = &o.chatter {
        c.push(col(
            "a_lim_min_mm",
            "mm",
            format!(
                "the absolute chatter limit (zero-order lobes) at psi {} deg, theta {} deg, z {} mm, {} teeth, K_t {} N/mm^2, K_r {}, immersion {} to {} deg",
                ch.pose.psi_deg, ch.pose.theta_deg, ch.pose.z_mm, ch.cut.teeth, ch.cut.kt_n_per_mm2, ch.cut.kr, ch.cut.start_deg, ch.cut.exit_deg
            ),
            true,
        ));
        c.push(col(
            "chatter_hz",
            "Hz",
            "the chatter frequency at that limit",
            false,
        ));
    }
    c
}

/// An output that could not be computed: refused (the design's input) or failed (a solver).
struct Stop(Status, String);

/// A solver that stopped: refused where it met the design's own input (a pose the plane or
/// the cut cannot use), failed otherwise.
fn stopped(input: bool, e: impl std::fmt::Display) -> Stop {
    let status = if input {
        Status::Refused
    } else {
        Status::Failed
    };
    Stop(status, e.to_string())
}

fn refused(e: impl std::fmt::Display) -> Stop {
    Stop(Status::Refused, e.to_string())
}

/// The outputs of the validated design `s`, pushed in [`columns`]' order.
fn outputs_of(study: &Study, s: &Scenario, out: &mut Vec<Option<f64>>) -> Result<(), Stop> {
    let o = &study.outputs;
    let grid = o.plane.grid_of(s);
    let none = |_: &workplane::GridPoint| -> Vec<String> { Vec::new() };
    if o.f1min || o.reachable_share {
        let marker = if o.reachable_share {
            Some(reach::marker(s).map_err(refused)?)
        } else {
            None
        };
        let mark: &(dyn Fn(&workplane::GridPoint) -> Vec<String> + Sync) = match &marker {
            Some(m) => m,
            None => &none,
        };
        let (frequencies, marks, points) = if o.f1min {
            let spec = MapSpec {
                grid,
                modes: 1,
                exclude_unreachable: false,
            };
            let map = compute_map(&s.params, &spec, mark, &|| ())
                .map_err(|e| stopped(e.is_input(), e))?;
            (map.frequencies_hz, map.marks, map.points)
        } else {
            let points = grid.points().map_err(refused)?;
            let marks = points.par_iter().map(mark).collect();
            (Vec::new(), marks, points)
        };
        if o.f1min {
            // Every point counts, as `covalid sweep`'s f1min: the plane is the design's
            // workspace whether or not a point is marked.
            let e = workplane::extremes(&frequencies, 0, |_| true)
                .ok_or_else(|| refused("the work plane's grid has no point in its disc"))?;
            let at = &points[e.min.1];
            out.push(Some(e.min.0));
            out.push(Some(at.theta_x_rad.to_degrees()));
            out.push(Some(at.theta_y_rad.to_degrees()));
        }
        if o.reachable_share {
            let reachable = marks.iter().filter(|m: &&Vec<String>| m.is_empty()).count();
            out.push(Some(reachable as f64 / points.len().max(1) as f64));
        }
    }
    if o.peak_compliance {
        let map = compliance::compute(&s.params, grid, false, &none, &|| ())
            .map_err(|e| stopped(e.is_input(), e))?;
        let peak = map
            .largest_peak()
            .ok_or_else(|| refused("the work plane's grid has no point in its disc"))?;
        out.extend([
            Some(peak.peak_max_m_per_n),
            Some(peak.at_hz),
            Some(peak.at.theta_x_deg),
            Some(peak.at.theta_y_deg),
        ]);
    }
    for p in &o.poses {
        let pose = crate::scenario::validate_cli_pose(s, *p).map_err(refused)?;
        let a =
            analyze(&s.params, &pose.to_pose(), &ModalParams { modes: o.modes }).map_err(|e| {
                let input = matches!(
                    e,
                    covalid_model::ModelError::Unreachable { .. }
                        | covalid_model::ModelError::NoClosure { .. }
                        | covalid_model::ModelError::CannotClose { .. }
                        | covalid_model::ModelError::IdleMotion { .. }
                        | covalid_model::ModelError::InvalidParameter { .. }
                );
                Stop(
                    if input {
                        Status::Refused
                    } else {
                        Status::Failed
                    },
                    format!(
                        "psi {} deg, theta {} deg, z {} mm: {e}",
                        p.psi_deg, p.theta_deg, p.z_mm
                    ),
                )
            })?;
        for k in 0..o.modes {
            out.push(a.modes.frequencies_hz.get(k).copied());
        }
    }
    if let Some(ch) = &o.chatter {
        let pose = crate::scenario::validate_cli_pose(s, ch.pose).map_err(refused)?;
        let scan = ScanParams {
            lines_per_bandwidth: ch.lines_per_bandwidth,
            ..ScanParams::default()
        };
        // One lobe: the absolute limit does not depend on how many are drawn.
        let t = pose_lobes(
            &s.params,
            &pose.to_pose(),
            &ch.cutting,
            ch.feed_rad,
            1,
            &scan,
        )
        .map_err(|e| stopped(e.is_input(), e))?;
        out.push(Some(t.lobes.a_lim_min_m * 1e3));
        out.push(Some(t.lobes.at_hz));
    }
    Ok(())
}

/// Evaluate design row `index` (values in the fields' units).
pub fn evaluate_row(study: &Study, index: usize, values: &[f64], n_outputs: usize) -> DesignRow {
    let mut outputs = Vec::with_capacity(n_outputs);
    let (status, reason) = match design_scenario(study, values) {
        Err(reason) => (Status::Refused, reason),
        Ok(s) => match outputs_of(study, &s, &mut outputs) {
            Ok(()) => (Status::Ok, String::new()),
            Err(Stop(status, reason)) => (status, reason),
        },
    };
    outputs.resize(n_outputs, None);
    DesignRow {
        index,
        values: values.to_vec(),
        outputs,
        status,
        reason,
    }
}

/// Evaluate the design's rows `rows` in parallel on the current rayon pool; `progress` is
/// called once a finished design, from any worker. Rows come back in order. A design that
/// is refused or fails is a row with its reason, never dropped.
pub fn evaluate(
    study: &Study,
    design: &Design,
    rows: std::ops::Range<usize>,
    progress: &(dyn Fn() + Sync),
) -> Vec<DesignRow> {
    let n = columns(study).len();
    rows.into_par_iter()
        .map(|i| {
            let values: Vec<f64> = design.values.row(i).iter().copied().collect();
            let r = evaluate_row(study, i, &values, n);
            progress();
            r
        })
        .collect()
}
