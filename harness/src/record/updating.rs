//! Recordings of test-analysis correlation and model updating.
//!
//! - `correlate/pose<k>/mac`: the MAC matrix (measured modes as rows, FE modes as columns) as
//!   an image, one cell of 40 x 40 pixels a pair, viridis from 0 (dark) to 1 (yellow), with
//!   each value written in its cell and the rows and columns named; `correlate/pose<k>/automac` the FE modes' autoMAC at the
//!   sensors the same way;
//! - `correlate/frequencies/{measured_hz,fe_hz}` and `correlate/difference` against the
//!   `measured_mode` sequence (every measured mode of every pose, in order), as points;
//! - `update/frequencies/{measured_hz,before_hz,after_hz}` and `update/normalised_residual`
//!   the same before and after updating;
//! - `update/parameters`: each parameter's change (percent) as a bar chart;
//! - `summary`: the tables as markdown ([`correlate_markdown`], [`update_markdown`]).

use super::sdk::{self as rerun, RecordingStream};

use crate::{
    maps::figures::viridis,
    report::{correlate::CorrelateReport, update::UpdateReport},
};

/// A matrix cell's side, pixels. The value is written in it in percent ("99"), two or three
/// characters of the viewer's label font, which fit the cell at the view's default zoom (as
/// "0.99" on cells of 24 pixels they overlapped and were hidden).
const CELL: usize = 40;

/// `m` as an image with each value written in its cell in percent, rows labelled `{rows}{i}`
/// on the left and columns `{cols}{j}` on top (1-based).
fn matrix_image(
    rec: &RecordingStream,
    path: &str,
    m: &[Vec<f64>],
    (row_name, col_name): (&str, &str),
) -> anyhow::Result<()> {
    let rows = m.len();
    let cols = m.first().map_or(0, Vec::len);
    if rows == 0 || cols == 0 {
        return Ok(());
    }
    let (w, h) = (cols * CELL, rows * CELL);
    let mut rgba = vec![255u8; 4 * w * h];
    for (i, row) in m.iter().enumerate() {
        for (j, &v) in row.iter().enumerate() {
            let c = if v.is_nan() {
                [230, 230, 230]
            } else {
                viridis(v.clamp(0.0, 1.0))
            };
            for y in i * CELL..(i + 1) * CELL - 1 {
                for x in j * CELL..(j + 1) * CELL - 1 {
                    let at = 4 * (y * w + x);
                    rgba[at..at + 4].copy_from_slice(&[c[0], c[1], c[2], 255]);
                }
            }
        }
    }
    rec.log_static(path, &rerun::Image::from_rgba32(rgba, [w as u32, h as u32]))?;
    let centres: Vec<[f32; 2]> = (0..rows)
        .flat_map(|i| {
            (0..cols).map(move |j| [(j * CELL + CELL / 2) as f32, (i * CELL + CELL / 2) as f32])
        })
        .collect();
    let labels: Vec<String> = m
        .iter()
        .flat_map(|row| {
            row.iter().map(|v| {
                if v.is_nan() {
                    "-".to_string()
                } else {
                    format!("{:.0}", 100.0 * v)
                }
            })
        })
        .collect();
    rec.log_static(
        format!("{path}/values"),
        &rerun::Points2D::new(centres)
            .with_labels(labels)
            .with_radii([rerun::Radius::new_ui_points(0.5)])
            .with_show_labels(true)
            .with_draw_order(10.0),
    )?;
    let half = (CELL / 2) as f32;
    let (mut at, mut names) = (Vec::new(), Vec::new());
    for i in 0..rows {
        at.push([-half, i as f32 * CELL as f32 + half]);
        names.push(format!("{row_name}{}", i + 1));
    }
    for j in 0..cols {
        at.push([j as f32 * CELL as f32 + half, -half]);
        names.push(format!("{col_name}{}", j + 1));
    }
    rec.log_static(
        format!("{path}/axes"),
        &rerun::Points2D::new(at)
            .with_labels(names)
            .with_radii([rerun::Radius::new_ui_points(0.5)])
            .with_show_labels(true),
    )?;
    Ok(())
}

/// The summary as markdown: the viewer renders its tables with their own columns, which wrap
/// by cell rather than by line (the fixed-width text of the terminal wrapped mid-row in the
/// text panel and could not be read).
fn log_summary(rec: &RecordingStream, markdown: String) -> anyhow::Result<()> {
    rec.log_static("summary", &rerun::TextDocument::from_markdown(markdown))?;
    Ok(())
}

/// `v` with `digits` decimals, or a dash.
fn cell(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "-".to_string(), |v| format!("{v:.digits$}"))
}

fn pose_cell(p: &crate::scenario::PoseSpec) -> String {
    format!("({}, {}, {})", p.psi_deg, p.theta_deg, p.z_mm)
}

/// The correlation's summary as markdown: per pose its pairs, then COMAC and the autoMAC.
pub fn correlate_markdown(r: &CorrelateReport) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# {}: correlation with `{}`\n\n{} pose(s), {} sensor(s); a pair within {} % and, with \
         shapes, MAC >= {}; {} measured mode(s) unpaired.\n",
        r.scenario,
        r.measured,
        r.poses.len(),
        r.sensors.len(),
        100.0 * r.window,
        r.min_mac,
        r.unpaired
    );
    for p in &r.poses {
        let _ = writeln!(
            s,
            "## psi {} deg, theta {} deg, z {} mm (paired by {})\n",
            p.pose.psi_deg, p.pose.theta_deg, p.pose.z_mm, p.paired_by
        );
        let _ = writeln!(
            s,
            "| measured | f measured, Hz | std, Hz | FE | f FE, Hz | FE - measured, % | / std | MAC | note |\n|---:|---:|---:|---:|---:|---:|---:|---:|---|"
        );
        let mut reasons = Vec::new();
        for q in &p.pairs {
            let note = match &q.unpaired {
                Some(why) => {
                    // The reason below the table: in a cell it widened the table past the
                    // panel.
                    reasons.push(format!("- measured mode {}: {why}", q.measured_mode));
                    "**unpaired**".to_string()
                }
                None if !q.ambiguous_with.is_empty() => {
                    format!("ambiguous with FE {:?}", q.ambiguous_with)
                }
                None if q.fe_cluster.len() > 1 => format!("cluster FE {:?}", q.fe_cluster),
                None => String::new(),
            };
            let _ = writeln!(
                s,
                "| {} | {:.4} | {:.4} | {} | {} | {} | {} | {} | {} |",
                q.measured_mode,
                q.measured_hz,
                q.std_hz,
                q.fe_mode.map_or_else(|| "-".to_string(), |m| m.to_string()),
                cell(q.fe_hz, 4),
                cell(q.difference_pct, 3),
                cell(q.normalised, 2),
                cell(q.mac, 4),
                note
            );
        }
        if !reasons.is_empty() {
            let _ = writeln!(s, "\nUnpaired:\n\n{}", reasons.join("\n"));
        }
        if let Some(comac) = &p.comac {
            let worst = comac
                .iter()
                .min_by(|a, b| a.comac.total_cmp(&b.comac))
                .map(|c| format!("lowest {} ({:.3})", c.sensor, c.comac))
                .unwrap_or_default();
            // As a line of text: a table of 20 sensor columns would not fit the panel.
            let _ = writeln!(
                s,
                "\nCOMAC per sensor ({worst}): {}",
                comac
                    .iter()
                    .map(|c| format!("{} {:.3}", c.sensor, c.comac))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
        if let Some((v, a, b)) = p.worst_automac {
            let _ = writeln!(
                s,
                "\nautoMAC of the paired FE modes at these sensors: largest {v:.3} (modes {a} and \
                 {b}){}",
                if v > crate::calibration::correlate::AUTOMAC_DISTINCT {
                    ": these sensors hardly tell them apart"
                } else {
                    ": the sensors tell them apart"
                }
            );
        }
        s.push('\n');
    }
    s
}

/// The update's summary as markdown: the verdict first, the parameters, the residuals, the
/// misfit test, convergence and what the data leave undetermined.
pub fn update_markdown(r: &UpdateReport) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(s, "# {}: updated from `{}`\n", r.scenario, r.measured);
    if r.problems.is_empty() {
        let _ = writeln!(
            s,
            "**Verdict: the updated model agrees with the data** (converged, misfit test \
             passed, every measured mode paired).\n"
        );
    } else {
        let _ = writeln!(s, "**Verdict: DISAGREEMENT**\n");
        for p in &r.problems {
            let _ = writeln!(s, "- {p}");
        }
        s.push('\n');
    }
    let _ = writeln!(s, "Misfit test: {}.\n", r.misfit.summary());
    let _ = writeln!(
        s,
        "Convergence: {} after {} Levenberg-Marquardt steps; {}.\n",
        r.convergence,
        r.iterations,
        r.convergence_summary()
    );
    let _ = writeln!(
        s,
        "## Parameters\n\nSpreads: the log-normal's relative standard deviation (std / mean), %; \
         'misfit +/-': the posterior's with every measurement's standard deviation scaled by \
         sqrt(chi2 / nu).\n"
    );
    let _ = writeln!(
        s,
        "| parameter | unit | prior | +/- % | posterior | +/- % | misfit +/- % | change % | / prior std | data |\n|---|---|---:|---:|---:|---:|---:|---:|---:|---|"
    );
    for p in &r.parameters {
        let _ = writeln!(
            s,
            "| `{}` | {} | {:.6} | {:.1} | {:.6} | {:.1} | {} | {:+.2} | {:+.2} | {} |",
            p.field,
            p.unit,
            p.prior,
            100.0 * p.prior_relative_std,
            p.posterior,
            100.0 * p.posterior_relative_std,
            cell(p.scaled_relative_std.map(|v| 100.0 * v), 2),
            p.change_pct,
            p.prior_sigmas,
            p.verdict
        );
    }
    let _ = writeln!(
        s,
        "\n## Measured modes\n\nPose (psi deg, theta deg, z mm); '/ std': (FE - measured) / std.\n"
    );
    let _ = writeln!(
        s,
        "| pose | measured | FE | f measured, Hz | std, Hz | before, Hz | / std | after, Hz | / std | MAC |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
    );
    for (b, a) in r.residuals_before.iter().zip(&r.residuals_after) {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.4} | {:.4} | {} | {} | {} | {} | {} |",
            pose_cell(&b.pose),
            b.measured_mode,
            a.fe_mode
                .map_or_else(|| "unpaired".to_string(), |m| m.to_string()),
            b.measured_hz,
            b.std_hz,
            cell(b.predicted_hz, 4),
            cell(b.normalised, 2),
            cell(a.predicted_hz, 4),
            cell(a.normalised, 2),
            cell(a.mac, 3)
        );
    }
    if !r.unpaired.is_empty() {
        let _ = writeln!(s, "\nUnpaired:\n");
        for u in &r.unpaired {
            let _ = writeln!(
                s,
                "- mode {} at {} ({:.4} Hz): {}",
                u.measured_mode,
                pose_cell(&u.pose),
                u.measured_hz,
                u.reason
            );
        }
    }
    let _ = writeln!(
        s,
        "\n## Identifiability\n\nSingular values of the prior-scaled Jacobian: {}.\n",
        r.singular_values
            .iter()
            .map(|v| format!("{v:.3}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    for u in &r.undetermined {
        let _ = writeln!(
            s,
            "- not determined ({:.3}): {}",
            u.singular_value,
            u.leading_terms()
        );
    }
    s
}

/// Series against the `measured_mode` sequence (every measured mode of every pose, in order):
/// one scalar column per named series (`None` values left out).
fn series(
    rec: &RecordingStream,
    path: &str,
    columns: &[(&str, Vec<Option<f64>>)],
) -> anyhow::Result<()> {
    for (name, values) in columns {
        let (index, values): (Vec<i64>, Vec<f64>) = values
            .iter()
            .enumerate()
            .filter_map(|(k, v)| v.map(|v| (k as i64 + 1, v)))
            .unzip();
        if index.is_empty() {
            continue;
        }
        // Points, not lines: consecutive measured modes (and the last of one pose and the
        // first of the next) are separate quantities, nothing lies between them.
        rec.log_static(
            format!("{path}/{name}"),
            &rerun::SeriesPoints::new()
                .with_names([*name])
                .with_marker_sizes([4.0]),
        )?;
        rec.send_columns(
            format!("{path}/{name}"),
            [rerun::TimeColumn::new_sequence("measured_mode", index)],
            rerun::Scalars::new(values).columns_of_unit_batches()?,
        )?;
    }
    Ok(())
}

/// The correlation's recording.
pub fn record_correlation(rec: &RecordingStream, report: &CorrelateReport) -> anyhow::Result<()> {
    log_summary(rec, correlate_markdown(report))?;
    let (mut measured, mut predicted, mut difference) = (Vec::new(), Vec::new(), Vec::new());
    for (k, p) in report.poses.iter().enumerate() {
        if let Some(mac) = &p.mac_matrix {
            // A mode measured without a shape has no MAC: its row is drawn blank.
            let mac: Vec<Vec<f64>> = mac
                .iter()
                .map(|r| r.iter().map(|v| v.unwrap_or(f64::NAN)).collect())
                .collect();
            matrix_image(
                rec,
                &format!("correlate/pose{}/mac", k + 1),
                &mac,
                ("m", "FE"),
            )?;
        }
        if let Some(a) = &p.automac {
            matrix_image(
                rec,
                &format!("correlate/pose{}/automac", k + 1),
                a,
                ("FE", "FE"),
            )?;
        }
        for pair in &p.pairs {
            measured.push(Some(pair.measured_hz));
            predicted.push(pair.fe_hz);
            difference.push(pair.difference_pct);
        }
    }
    series(
        rec,
        "correlate/frequencies",
        &[("measured_hz", measured), ("fe_hz", predicted)],
    )?;
    series(
        rec,
        "correlate/difference",
        &[("fe_minus_measured_pct", difference)],
    )?;
    send_blueprint(rec, report.poses.len(), false)
}

/// The update's recording.
pub fn record_update(rec: &RecordingStream, report: &UpdateReport) -> anyhow::Result<()> {
    log_summary(rec, update_markdown(report))?;
    let of = |rs: &[crate::report::update::ResidualReport],
              f: fn(&crate::report::update::ResidualReport) -> Option<f64>| {
        rs.iter().map(f).collect::<Vec<_>>()
    };
    series(
        rec,
        "update/frequencies",
        &[
            (
                "measured_hz",
                of(&report.residuals_before, |r| Some(r.measured_hz)),
            ),
            (
                "before_hz",
                of(&report.residuals_before, |r| r.predicted_hz),
            ),
            ("after_hz", of(&report.residuals_after, |r| r.predicted_hz)),
        ],
    )?;
    series(
        rec,
        "update/normalised_residual",
        &[
            ("before", of(&report.residuals_before, |r| r.normalised)),
            ("after", of(&report.residuals_after, |r| r.normalised)),
        ],
    )?;
    rec.log_static(
        "update/parameters",
        &rerun::BarChart::new(
            report
                .parameters
                .iter()
                .map(|p| p.change_pct)
                .collect::<Vec<f64>>(),
        ),
    )?;
    send_blueprint(rec, 0, true)
}

fn send_blueprint(rec: &RecordingStream, poses: usize, update: bool) -> anyhow::Result<()> {
    use rerun::blueprint::{
        BarChartView, Blueprint, ContainerLike, Horizontal, Spatial2DView, Tabs, TextDocumentView,
        TimeSeriesView, Vertical,
    };
    let mut left: Vec<ContainerLike> = Vec::new();
    if update {
        left.push(
            TimeSeriesView::new("residuals / std: before, after, per measured mode")
                .with_origin("/update/normalised_residual")
                .into(),
        );
        left.push(
            BarChartView::new("parameter change, %")
                .with_origin("/update/parameters")
                .into(),
        );
        left.push(
            TimeSeriesView::new("frequencies: measured, before, after (Hz) per measured mode")
                .with_origin("/update/frequencies")
                .into(),
        );
    } else {
        for k in 1..=poses {
            left.push(
                Spatial2DView::new(format!(
                    "pose {k}: MAC, % (rows: measured modes m, columns: FE modes)"
                ))
                .with_origin(format!("/correlate/pose{k}/mac"))
                .into(),
            );
        }
        left.push(
            TimeSeriesView::new("FE - measured, % per measured mode")
                .with_origin("/correlate/difference")
                .into(),
        );
        left.push(
            TimeSeriesView::new("frequencies: measured and FE (Hz) per measured mode")
                .with_origin("/correlate/frequencies")
                .into(),
        );
        for k in 1..=poses {
            left.push(
                Spatial2DView::new(format!(
                    "pose {k}: autoMAC of the FE modes at the sensors, %"
                ))
                .with_origin(format!("/correlate/pose{k}/automac"))
                .into(),
            );
        }
    }
    let root = Horizontal::new([
        Tabs::new(left).into(),
        Vertical::new([TextDocumentView::new("summary")
            .with_origin("/summary")
            .into()])
        .into(),
    ])
    // Half each: the matrices' cells need the width for their values, and the summary's
    // markdown tables wrap by cell.
    .with_column_shares([1.0, 1.0]);
    super::send_layout(rec, Blueprint::new(root))
}
