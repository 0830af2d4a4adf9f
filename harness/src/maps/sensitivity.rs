//! Eq. 15 (with the spec's correction) for the lowest K frequencies at each pose, to every
//! scalar parameter of the scenario, in the units the scenario file uses (`covalid
//! sensitivity`). The numbers come from `covalid_model::sensitivity::sensitivity_table` (SI);
//! this names each parameter by its TOML field, converts to the field's unit and tabulates.

use std::fmt::Write as _;

use covalid_model::{
    ModelError,
    sensitivity::{DEGENERACY_TOLERANCE, Parameter, SensitivityTable, sensitivity_table},
};

use crate::{
    failure::Failure,
    report::sensitivity::{
        MinimumReport, ParameterReport, SensitivityPoseReport, SensitivityReport,
    },
    scenario::fields::{self, field},
    scenario::{PoseSpec, Scenario},
};

/// The parameters `--parameter` names; the fields as written when none is named (every limb's
/// own with `per_limb`).
pub fn select(
    scenario: &Scenario,
    names: &[String],
    per_limb: bool,
) -> Result<Vec<Parameter>, Failure> {
    if per_limb {
        return Ok(scenario
            .fields
            .iter()
            .filter(|f| {
                matches!(f.parameter, Parameter::Platform(_)) || f.path.starts_with("limbs.")
            })
            .map(|f| f.parameter)
            .collect());
    }
    if names.is_empty() {
        return Ok(fields::written(&scenario.fields));
    }
    fields::select(&scenario.fields, names, "--parameter")
        .map_err(|e| Failure::input(anyhow::anyhow!(e)))
}

/// A value converted between units, with the 1e-16 relative noise of the conversion rounded
/// off (12 significant digits), so that 0.314 m prints as the file's 314 mm.
fn tidy(x: f64) -> f64 {
    format!("{x:.11e}").parse().unwrap_or(x)
}

fn pose_report(
    scenario: &Scenario,
    pose: &PoseSpec,
    table: &SensitivityTable,
) -> SensitivityPoseReport {
    let parameters = table
        .sensitivities
        .iter()
        .map(|s| {
            let f = field(&scenario.fields, s.parameter)
                .expect("every parameter asked for comes from the scenario's fields");
            ParameterReport {
                unit: f.unit,
                value: tidy(s.value / f.si_per_unit),
                dfreq_per_unit: s.dfreq_hz.iter().map(|d| d * f.si_per_unit).collect(),
                elasticity: s
                    .dfreq_hz
                    .iter()
                    .zip(&table.cluster_mean_hz)
                    .map(|(d, f_ref)| {
                        if s.value == 0.0 {
                            0.0
                        } else {
                            s.value * d / f_ref
                        }
                    })
                    .collect(),
                degenerate: table.degenerate.clone(),
                field: f.path.clone(),
            }
        })
        .collect();
    let mut degenerate_clusters: Vec<Vec<usize>> = Vec::new();
    for c in &table.clusters {
        let modes: Vec<usize> = (c.start + 1..=c.end).collect();
        if c.len() > 1 && degenerate_clusters.last() != Some(&modes) {
            degenerate_clusters.push(modes);
        }
    }
    SensitivityPoseReport {
        psi_deg: pose.psi_deg,
        theta_deg: pose.theta_deg,
        z_mm: pose.z_mm,
        frequencies_hz: table.frequencies_hz.clone(),
        degenerate_clusters,
        parameters,
    }
}

/// The minimum of f1 over the scenario's work plane on a `grid` x `grid` map, and its pose.
pub fn work_plane_minimum(
    scenario: &Scenario,
    grid: u32,
) -> Result<(MinimumReport, PoseSpec), Failure> {
    let g = covalid_model::workplane::Grid {
        z_m: scenario.h_max_m,
        theta_max_rad: scenario.theta_max_rad,
        points_per_side: grid as usize,
    };
    let (f1min_hz, at) = crate::maps::workplane::work_plane_f1min(&scenario.params, g, &|| {})
        .map_err(|e| {
            if e.is_input() {
                Failure::input(e)
            } else {
                Failure::internal(e)
            }
        })?;
    Ok((
        MinimumReport {
            grid: g.points_per_side,
            z_mm: g.z_m * 1e3,
            theta_max_deg: crate::scenario::ranges::deg(g.theta_max_rad),
            f1min_hz,
            theta_x_deg: at.theta_x_deg,
            theta_y_deg: at.theta_y_deg,
        },
        PoseSpec {
            psi_deg: at.psi_deg,
            theta_deg: at.theta_deg,
            z_mm: g.z_m * 1e3,
        },
    ))
}

/// An elasticity to 4 decimals, without a sign when it rounds to zero.
fn elasticity_cell(x: f64) -> String {
    let text = format!("{x:+.4}");
    if text[1..] == *"0.0000" {
        "0.0000".into()
    } else {
        text
    }
}

/// The report as tables for people, one a pose. (`write!` to a `String` cannot fail.)
pub fn tables(r: &SensitivityReport) -> String {
    let mut out = String::new();
    if let Some(m) = &r.work_plane_minimum {
        let _ = writeln!(
            out,
            "f1min = {:.3} Hz over the work plane z = {} mm, theta <= {} deg ({} x {} grid), at \
             (theta_x, theta_y) = ({:.1}, {:.1}) deg: its sensitivities are Eq. 15's for f1 there\n",
            m.f1min_hz, m.z_mm, m.theta_max_deg, m.grid, m.grid, m.theta_x_deg, m.theta_y_deg
        );
        if r.poses
            .first()
            .is_some_and(|p| p.degenerate_clusters.iter().any(|c| c.contains(&1)))
        {
            let _ = writeln!(
                out,
                "note: f1 is degenerate there; the values below are the derivative of the \
                 cluster's mean, not of f1min, whose derivative is one-sided\n"
            );
        }
    }
    for (i, pose) in r.poses.iter().enumerate() {
        if i > 0 {
            out.push('\n');
        }
        let _ = writeln!(
            out,
            "{}: psi {} deg, theta {} deg, z {} mm",
            r.scenario, pose.psi_deg, pose.theta_deg, pose.z_mm
        );
        let freqs: Vec<String> = pose
            .frequencies_hz
            .iter()
            .enumerate()
            .map(|(j, f)| format!("f{} {f:.3} Hz", j + 1))
            .collect();
        let _ = writeln!(out, "{}\n", freqs.join(", "));
        let width = pose
            .parameters
            .iter()
            .map(|p| p.field.len())
            .max()
            .unwrap_or(5)
            .max(5);
        let _ = write!(out, "{:<width$} {:>9}  {:<8}", "field", "value", "unit");
        for j in 1..=pose.frequencies_hz.len() {
            let _ = write!(out, " {:>11} {:>9}", format!("df{j}/dv"), format!("S{j}"));
        }
        out.push('\n');
        for p in &pose.parameters {
            let mut line = format!("{:<width$} {:>9}  {:<8}", p.field, p.value, p.unit);
            for j in 0..p.dfreq_per_unit.len() {
                let mark = if p.degenerate[j] { "*" } else { " " };
                let _ = write!(
                    line,
                    " {:>+10.3e}{mark} {:>8}{mark}",
                    p.dfreq_per_unit[j],
                    elasticity_cell(p.elasticity[j])
                );
            }
            let _ = writeln!(out, "{}", line.trim_end());
        }
        for c in &pose.degenerate_clusters {
            let modes: Vec<String> = c.iter().map(|m| m.to_string()).collect();
            let names: Vec<String> = c.iter().map(|m| format!("f{m}")).collect();
            let _ = writeln!(
                out,
                "* modes {} are degenerate (within {DEGENERACY_TOLERANCE:e} relative): none of \
                 them has a derivative of its own; * marks the derivative of their mean \
                 ({}) / {}.",
                modes.join(", "),
                names.join(" + "),
                c.len()
            );
        }
    }
    let _ = writeln!(
        out,
        "\ndf/dv: Hz per unit of the field as the scenario file writes it. S = (v / f) df/dv: \
         the relative change of f per relative change of v (0 where v = 0, e.g. a motor mass \
         of 0). A shared field (limb.*) is the sum over the limbs that take it; limbs.N.* one \
         limb's own (--per-limb lists every limb's)."
    );
    out
}

/// The sensitivity report of `parameters` at `poses` for the lowest `modes` frequencies, each
/// parameter by its field and in its unit; `minimum`, where f1min over the work plane chose
/// the pose.
pub fn report(
    scenario: &Scenario,
    parameters: &[Parameter],
    poses: &[PoseSpec],
    modes: usize,
    minimum: Option<MinimumReport>,
) -> Result<SensitivityReport, Failure> {
    let mut reports = Vec::with_capacity(poses.len());
    for pose in poses {
        let table = sensitivity_table(&scenario.params, &pose.to_pose(), modes, parameters)
            .map_err(|e| match e {
                ModelError::Unreachable { .. } | ModelError::InvalidParameter { .. } => {
                    Failure::input(e)
                }
                other => Failure::internal(other),
            })?;
        reports.push(pose_report(scenario, pose, &table));
    }
    Ok(SensitivityReport {
        schema_version: crate::report::SCHEMA_VERSION,
        scenario: scenario.name.clone(),
        machine: crate::report::MachineReport::of(scenario),
        work_plane_minimum: minimum,
        poses: reports,
    })
}
