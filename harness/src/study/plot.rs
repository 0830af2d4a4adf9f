//! A study's figures: each output against each parameter (a scatter, drawn by the sweeps'
//! line plot with every point its own run, `maps::plot::sweep_png`), and each output's
//! Sobol' indices as bars with their intervals (plotters, the maps' bundled font).

use std::path::Path;

use covalid_numerics::doe::{Indices, SobolIndices};
use plotters::prelude::*;

use super::evaluate::{DesignRow, OutputColumn};
use super::spec::Study;
use super::summary::output_values;
use crate::maps::figures::{SweepFigure, SweepSeries, series_colour};
use crate::maps::plot::{PlotError, font, refuse_existing, register_font};

/// A file-name form of a field path: `limb.section.w1_mm` -> `limb-section-w1_mm`.
pub fn file_stem(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' {
                c
            } else {
                '-'
            }
        })
        .collect()
}

/// The scatter figures, output by output, parameter by parameter (outputs with indices:
/// the quantities, not their locations); each with its file name under `plots/`.
pub fn scatter_figures(
    study: &Study,
    columns: &[OutputColumn],
    rows: &[DesignRow],
) -> Vec<(String, SweepFigure)> {
    let mut out = Vec::new();
    for (k, c) in columns.iter().enumerate().filter(|(_, c)| c.indices) {
        let y = output_values(rows, k);
        for (j, p) in study.parameters.iter().enumerate() {
            // A point a run: a NaN after every point breaks the line, so only markers show.
            let mut xs = Vec::with_capacity(2 * rows.len());
            let mut ys = Vec::with_capacity(2 * rows.len());
            for (r, &v) in rows.iter().zip(&y) {
                xs.extend([r.values[j], r.values[j]]);
                ys.extend([v, f64::NAN]);
            }
            let fig = SweepFigure {
                title: format!("{} against {}", c.name, p.field.path),
                x_label: format!("{} ({})", p.field.path, p.field.unit),
                y_label: format!("{} ({})", c.name, c.unit),
                log_x: false,
                series: vec![SweepSeries {
                    name: format!("{} designs", study.raw.name),
                    x: xs,
                    y: ys,
                }],
                reference_x: Some(p.nominal),
            };
            if fig.points().next().is_some() {
                out.push((
                    format!("{}-vs-{}.png", file_stem(&c.name), file_stem(&p.field.path)),
                    fig,
                ));
            }
        }
    }
    out
}

/// Size of an indices PNG, px.
pub const INDICES_SIZE_PX: (u32, u32) = (900, 600);

/// The indices of one output as bars, first-order and total side by side for every
/// parameter, each with its interval as a whisker; written to `path` unless it exists and
/// not `force`. An output without indices (constant, too few groups) draws nothing and
/// returns false.
pub fn indices_png(
    study: &Study,
    output: &str,
    s: &SobolIndices,
    path: &Path,
    force: bool,
) -> Result<bool, PlotError> {
    let Indices::Estimated(e) = &s.indices else {
        return Ok(false);
    };
    refuse_existing([path], force)?;
    register_font();
    let d = e.parameters.len();
    let err = |m: &dyn std::fmt::Display| PlotError::Draw {
        path: path.to_path_buf(),
        message: m.to_string(),
    };
    let hi = e
        .parameters
        .iter()
        .flat_map(|p| [p.first[2], p.total[2], p.first[0], p.total[0]])
        .filter(|v| v.is_finite())
        .fold(1.0f64, f64::max)
        // Indices on one scale from 0 to 1 (and a whisker above), with room for the legend.
        * 1.15;
    let lo = e
        .parameters
        .iter()
        .flat_map(|p| [p.first[1], p.total[1]])
        .filter(|v| v.is_finite())
        .fold(0.0f64, f64::min)
        .min(0.0)
        - 0.02;
    let root = BitMapBackend::new(path, INDICES_SIZE_PX).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "Sobol' indices of {output} ({:.0} % intervals, {} base points)",
                100.0 * study.indices.confidence,
                s.groups_used
            ),
            font(20.0),
        )
        .margin(18)
        .x_label_area_size(70)
        .y_label_area_size(64)
        .build_cartesian_2d(-0.5f64..(d as f64 - 0.5), lo..hi)
        .map_err(|e| err(&e))?;
    let names: Vec<String> = study
        .parameters
        .iter()
        .map(|p| p.field.path.clone())
        .collect();
    let x_fmt = |x: &f64| {
        let i = x.round();
        if (x - i).abs() < 1e-9 && i >= 0.0 && (i as usize) < names.len() {
            names[i as usize]
                .rsplit('.')
                .take(2)
                .collect::<Vec<_>>()
                .into_iter()
                .rev()
                .collect::<Vec<_>>()
                .join(".")
        } else {
            String::new()
        }
    };
    chart
        .configure_mesh()
        .x_labels(d.max(1))
        .x_label_formatter(&x_fmt)
        .y_desc("index (dimensionless)")
        .x_desc("parameter")
        .label_style(font(14.0))
        .axis_desc_style(font(16.0))
        .bold_line_style(BLACK.mix(0.12))
        .light_line_style(TRANSPARENT)
        .draw()
        .map_err(|e| err(&e))?;
    let colours = [series_colour(0), series_colour(1)];
    for (which, (label, offset)) in [("first-order S_i", -0.18), ("total ST_i", 0.18)]
        .into_iter()
        .enumerate()
    {
        let c = RGBColor(colours[which][0], colours[which][1], colours[which][2]);
        let w = 0.16;
        let bars = e.parameters.iter().enumerate().filter_map(|(i, p)| {
            let v = if which == 0 { p.first } else { p.total };
            v[0].is_finite().then(|| {
                let x = i as f64 + offset;
                Rectangle::new([(x - w, 0.0), (x + w, v[0])], c.mix(0.8).filled())
            })
        });
        chart
            .draw_series(bars)
            .map_err(|e| err(&e))?
            .label(label)
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 18, y + 6)], c.filled()));
        let whiskers = e.parameters.iter().enumerate().filter_map(|(i, p)| {
            let v = if which == 0 { p.first } else { p.total };
            (v[1].is_finite() && v[2].is_finite()).then(|| {
                let x = i as f64 + offset;
                PathElement::new(vec![(x, v[1]), (x, v[2])], BLACK.stroke_width(2))
            })
        });
        chart.draw_series(whiskers).map_err(|e| err(&e))?;
        let caps = e.parameters.iter().enumerate().flat_map(|(i, p)| {
            let v = if which == 0 { p.first } else { p.total };
            let x = i as f64 + offset;
            [v[1], v[2]]
                .into_iter()
                .filter(|y| y.is_finite())
                .map(move |y| {
                    PathElement::new(vec![(x - 0.05, y), (x + 0.05, y)], BLACK.stroke_width(2))
                })
        });
        chart.draw_series(caps).map_err(|e| err(&e))?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .margin(12)
        .label_font(font(15.0))
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK.mix(0.5))
        .draw()
        .map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))?;
    Ok(true)
}
