//! PNG figures with plotters: a heat map of one mode over the work plane (`map_png`, the
//! paper's Fig. 8 seen from above) and a line plot of a sweep (`sweep_png`, Figs. 9-11).
//!
//! Text is set in DejaVu Sans, compiled in (`assets/DejaVuSans.ttf`, licence beside it), so a
//! machine without fonts draws the same figure. A file already at the path is kept unless the
//! caller passes `force`, as `export` does.

use std::{
    path::{Path, PathBuf},
    sync::Once,
};

use plotters::{
    coord::Shift,
    prelude::*,
    style::{FontStyle, text_anchor::*},
};

use crate::maps::figures::{
    Corner, FigureError, MapFigure, SweepFigure, colour_range, format_at, grid_decimals,
    nice_ticks, series_colour, tick_decimals, viridis,
};

/// Size of a map PNG, px (width, height).
pub const MAP_SIZE_PX: (u32, u32) = (900, 800);
/// Size of a sweep PNG, px (width, height).
pub const SWEEP_SIZE_PX: (u32, u32) = (900, 600);

/// A rectangle of a PNG in pixels, left/top inclusive, right/bottom exclusive.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PixelRect {
    /// Left edge, px from the image's left.
    pub left: i32,
    /// Top edge, px from the image's top.
    pub top: i32,
    /// Width, px.
    pub width: i32,
    /// Height, px.
    pub height: i32,
}

/// Where a map PNG's square plotting area lies: `[-t - h/2, t + h/2]` in both theta_x (left
/// to right) and theta_y (bottom to top), t = theta_max and h the grid spacing.
pub const MAP_PLOT_PX: PixelRect = PixelRect {
    left: 78,
    top: 92,
    width: 640,
    height: 640,
};

/// What can go wrong drawing a figure.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The figure's data cannot be drawn.
    #[error(transparent)]
    Figure(#[from] FigureError),
    /// A file (the user's or an earlier plot) is in the way.
    #[error("{0}: already exists; pass --force to replace it, or choose another path")]
    WouldOverwrite(PathBuf),
    /// plotters failed (its errors are generic over the backend, so kept as text).
    #[error("drawing {path}: {message}")]
    Draw {
        /// The file being drawn.
        path: PathBuf,
        /// plotters' message.
        message: String,
    },
}

/// Refuse to draw over files that exist unless `force`: check every path a command will write
/// before it writes any, so a refused run leaves nothing half done.
pub fn refuse_existing<'a>(
    paths: impl IntoIterator<Item = &'a Path>,
    force: bool,
) -> Result<(), PlotError> {
    if force {
        return Ok(());
    }
    match paths.into_iter().find(|p| p.exists()) {
        Some(p) => Err(PlotError::WouldOverwrite(p.to_path_buf())),
        None => Ok(()),
    }
}

static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");
const FAMILY: &str = "sans-serif";

/// Register the bundled font once (every figure's text is set in it).
pub(crate) fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bytes are a valid TrueType font (checked by every plot test); if a corrupted
        // asset ever slipped in, text would fail to draw with a Draw error, not a panic.
        let _ = plotters::style::register_font(FAMILY, FontStyle::Normal, FONT);
    });
}

/// The bundled font at `size` px, black.
pub(crate) fn font(size: f64) -> TextStyle<'static> {
    (FAMILY, size).into_font().color(&BLACK)
}

fn draw_err(path: &Path) -> impl Fn(&dyn std::fmt::Display) -> PlotError + '_ {
    move |e| PlotError::Draw {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

macro_rules! tryd {
    ($e:expr, $path:expr) => {
        $e.map_err(|e| draw_err($path)(&e))?
    };
}

fn rgb(c: [u8; 3]) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

/// Cells with no drawable value: unreachable poses.
const UNREACHABLE_FILL: RGBColor = RGBColor(222, 222, 222);
const UNREACHABLE_MARK: RGBColor = RGBColor(110, 110, 110);

/// Draw `text` with a white box behind it, anchored at `pos` (pixels) by `h`/`v`.
fn boxed_text(
    root: &DrawingArea<BitMapBackend, Shift>,
    path: &Path,
    text: &str,
    pos: (i32, i32),
    h: HPos,
    v: VPos,
    size: f64,
) -> Result<(), PlotError> {
    let style = font(size);
    let (w, ht) = tryd!(root.estimate_text_size(text, &style), path);
    let (w, ht) = (w as i32, ht as i32);
    let x0 = match h {
        HPos::Left => pos.0,
        HPos::Center => pos.0 - w / 2,
        HPos::Right => pos.0 - w,
    };
    let y0 = match v {
        VPos::Top => pos.1,
        VPos::Center => pos.1 - ht / 2,
        VPos::Bottom => pos.1 - ht,
    };
    let pad = 3;
    tryd!(
        root.draw(&Rectangle::new(
            [(x0 - pad, y0 - pad), (x0 + w + pad, y0 + ht + pad)],
            WHITE.mix(0.85).filled(),
        )),
        path
    );
    tryd!(
        root.draw(&Rectangle::new(
            [(x0 - pad, y0 - pad), (x0 + w + pad, y0 + ht + pad)],
            BLACK.stroke_width(1),
        )),
        path
    );
    tryd!(
        root.draw(&Text::new(
            text.to_string(),
            (x0, y0),
            style.pos(Pos::new(HPos::Left, VPos::Top))
        )),
        path
    );
    Ok(())
}

/// A heat map of mode `mode` (0-based) of `fig` over (theta_x, theta_y) in degrees, written
/// to `path` as a PNG of [`MAP_SIZE_PX`]: the disc filled with one square cell a grid point
/// (the rim cells stretched or cut to the boundary), coloured by viridis over the reachable
/// range, with a colour bar in the figure's unit, the disc boundary, unreachable points
/// grey with a small x, and the least and greatest value marked and labelled. Equal aspect:
/// a degree is as long across as up. An existing file is kept unless `force`.
pub fn map_png(fig: &MapFigure, mode: usize, path: &Path, force: bool) -> Result<(), PlotError> {
    let (lo, hi) = fig.mode_extremes(mode)?;
    refuse_existing([path], force)?;
    register_font();
    let (c_lo, c_hi) = colour_range(lo.value, hi.value);
    let t = fig.theta_max_deg;
    let h = fig.spacing_deg();
    let e = t + h / 2.0;
    let dec = grid_decimals(fig);
    let name = fig
        .names
        .get(mode)
        .cloned()
        .unwrap_or_else(|| format!("f{}", mode + 1));
    let (unit, vd) = (fig.unit.as_str(), fig.decimals);

    let root = BitMapBackend::new(path, MAP_SIZE_PX).into_drawing_area();
    tryd!(root.fill(&WHITE), path);

    // Title: what, where; then the extremes.
    let more = |n: usize| match n {
        1 => String::new(),
        2 => " and 1 other point".to_string(),
        n => format!(" and {} other points", n - 1),
    };
    let line1 = format!(
        "{}: {name} over the work plane z = {} mm, θ ≤ {}°",
        fig.scenario, fig.z_mm, fig.theta_max_deg
    );
    let line2 = format!(
        "min {:.vd$} {unit} at (θx, θy) = {}{};  max {:.vd$} {unit} at {}{}",
        lo.value,
        format_at(lo.at_deg[0], dec),
        more(lo.at_deg.len()),
        hi.value,
        format_at(hi.at_deg[0], dec),
        more(hi.at_deg.len()),
    );
    let cx = MAP_SIZE_PX.0 as i32 / 2;
    tryd!(
        root.draw(&Text::new(
            line1,
            (cx, 14),
            font(22.0).pos(Pos::new(HPos::Center, VPos::Top))
        )),
        path
    );
    tryd!(
        root.draw(&Text::new(
            line2,
            (cx, 46),
            font(16.0).pos(Pos::new(HPos::Center, VPos::Top))
        )),
        path
    );

    // The square plotting area and its axes.
    let p = MAP_PLOT_PX;
    let y_label_px = 64;
    let x_label_px = 52;
    let area = root.clone().shrink(
        (p.left - y_label_px, p.top),
        (
            (p.width + y_label_px) as u32,
            (p.height + x_label_px) as u32,
        ),
    );
    let mut chart = tryd!(
        ChartBuilder::on(&area)
            .x_label_area_size(x_label_px)
            .y_label_area_size(y_label_px)
            .build_cartesian_2d(-e..e, -e..e),
        path
    );
    let ticks = nice_ticks(-t, t, 8);
    let tick_dec = tick_decimals(&ticks);
    let tick_fmt = |v: &f64| {
        let s = format!("{v:.tick_dec$}");
        s.strip_prefix('-')
            .map_or(s.clone(), |r| format!("\u{2212}{r}"))
    };
    tryd!(
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(ticks.len())
            .y_labels(ticks.len())
            .x_label_formatter(&tick_fmt)
            .y_label_formatter(&tick_fmt)
            .x_desc("θx (deg)")
            .y_desc("θy (deg)")
            .label_style(font(15.0))
            .axis_desc_style(font(17.0))
            .draw(),
        path
    );

    // The disc filled pixel by pixel with the value of the nearest grid point in it: the
    // grid's square cells inside, stretched out to the boundary at the rim (where the nearest
    // point may be a neighbour of the rounded index, hence the small search).
    let index: std::collections::HashMap<(usize, usize), usize> = fig
        .points
        .iter()
        .enumerate()
        .filter_map(|(k, pt)| fig.cell(pt).ok().map(|c| (c, k)))
        .collect();
    let n = fig.grid as i64;
    for py in p.top..p.top + p.height {
        for px in p.left..p.left + p.width {
            let tx = -e + (px - p.left) as f64 / p.width as f64 * 2.0 * e;
            let ty = e - (py - p.top) as f64 / p.height as f64 * 2.0 * e;
            if tx.hypot(ty) > t {
                continue;
            }
            let (ui, uj) = ((tx + t) / h, (ty + t) / h);
            let nearest = (-1..=1)
                .flat_map(|di| (-1..=1).map(move |dj| (di, dj)))
                .filter_map(|(di, dj)| {
                    let (i, j) = (ui.round() as i64 + di, uj.round() as i64 + dj);
                    if i < 0 || j < 0 || i >= n || j >= n {
                        return None;
                    }
                    let k = *index.get(&(i as usize, j as usize))?;
                    Some(((ui - i as f64).hypot(uj - j as f64), k))
                })
                .min_by(|a, b| a.0.total_cmp(&b.0));
            let Some((_, k)) = nearest else { continue };
            let c = match fig.value(&fig.points[k], mode) {
                Some(f) => rgb(viridis((f - c_lo) / (c_hi - c_lo))),
                None => UNREACHABLE_FILL,
            };
            tryd!(root.draw_pixel((px, py), &c), path);
        }
    }
    // Unreachable: a small x in the cell (a third of the cell across, at least 3 px).
    let cell_px = (p.width as f64 * h / (2.0 * e)).round() as i32;
    let x_px = (cell_px / 6).max(3);
    let unreachable = fig
        .points
        .iter()
        .filter(|pt| pt.unreachable || fig.value(pt, mode).is_none())
        .map(|pt| {
            Cross::new(
                (pt.theta_x_deg, pt.theta_y_deg),
                x_px,
                UNREACHABLE_MARK.stroke_width(2),
            )
        });
    tryd!(chart.draw_series(unreachable), path);

    // The disc boundary theta = theta_max.
    let disc = disc_polygon(t);
    let ring: Vec<(f64, f64)> = disc.iter().copied().chain(disc.first().copied()).collect();
    tryd!(
        chart.draw_series(LineSeries::new(ring, BLACK.stroke_width(2))),
        path
    );

    // Extremes: every tied point marked, the first labelled.
    let marker = (cell_px / 4).clamp(4, 9);
    let min_marks = lo.at_deg.iter().map(|&at| {
        EmptyElement::at(at)
            + Circle::new((0, 0), marker, WHITE.filled())
            + Circle::new((0, 0), marker, BLACK.stroke_width(2))
    });
    tryd!(chart.draw_series(min_marks), path);
    let max_marks = hi.at_deg.iter().map(|&at| {
        EmptyElement::at(at)
            + TriangleMarker::new((0, 0), marker + 2, WHITE.filled())
            + TriangleMarker::new((0, 0), marker + 2, BLACK.stroke_width(2))
    });
    tryd!(chart.draw_series(max_marks), path);
    let label = |text: String, at: (f64, f64)| -> Result<(), PlotError> {
        let (px, py) = chart.backend_coord(&at);
        // Put the label on the side of the point nearer the plot's centre so it stays inside.
        let right = px <= p.left + p.width / 2;
        let dx = if right { marker + 6 } else { -(marker + 6) };
        let hp = if right { HPos::Left } else { HPos::Right };
        boxed_text(&root, path, &text, (px + dx, py), hp, VPos::Center, 15.0)
    };
    label(format!("min {:.vd$} {unit}", lo.value), lo.at_deg[0])?;
    if hi.value > lo.value {
        label(format!("max {:.vd$} {unit}", hi.value), hi.at_deg[0])?;
    }

    // Colour bar beside the plot, as tall as it.
    let bar_left = p.left + p.width + 34;
    let bar_w = 26;
    let (top, bottom) = (p.top, p.top + p.height);
    let y_of = |f: f64| bottom - ((f - c_lo) / (c_hi - c_lo) * (p.height as f64)).round() as i32;
    for y in top..bottom {
        let f = c_lo + (bottom - y) as f64 / p.height as f64 * (c_hi - c_lo);
        tryd!(
            root.draw(&Rectangle::new(
                [(bar_left, y), (bar_left + bar_w, y + 1)],
                rgb(viridis((f - c_lo) / (c_hi - c_lo))).filled(),
            )),
            path
        );
    }
    tryd!(
        root.draw(&Rectangle::new(
            [(bar_left, top), (bar_left + bar_w, bottom)],
            BLACK.stroke_width(1),
        )),
        path
    );
    let bar_ticks = nice_ticks(c_lo, c_hi, 8);
    let bar_dec = tick_decimals(&bar_ticks);
    for f in bar_ticks {
        let y = y_of(f);
        tryd!(
            root.draw(&PathElement::new(
                [(bar_left + bar_w, y), (bar_left + bar_w + 6, y)],
                BLACK.stroke_width(1),
            )),
            path
        );
        tryd!(
            root.draw(&Text::new(
                format!("{f:.bar_dec$}"),
                (bar_left + bar_w + 9, y),
                font(15.0).pos(Pos::new(HPos::Left, VPos::Center))
            )),
            path
        );
    }
    tryd!(
        root.draw(&Text::new(
            format!("{name} ({unit})"),
            (bar_left + bar_w / 2, top - 10),
            font(16.0).pos(Pos::new(HPos::Center, VPos::Bottom))
        )),
        path
    );

    // Key to the marks, under the colour bar.
    let key_y = bottom + 22;
    let key_x = bar_left - 8;
    let sq = 14;
    tryd!(
        root.draw(&Rectangle::new(
            [(key_x, key_y - sq / 2), (key_x + sq, key_y + sq / 2)],
            UNREACHABLE_FILL.filled()
        )),
        path
    );
    tryd!(
        root.draw(&Cross::new(
            (key_x + sq / 2, key_y),
            4,
            UNREACHABLE_MARK.stroke_width(2)
        )),
        path
    );
    tryd!(
        root.draw(&Text::new(
            "unreachable",
            (key_x + sq + 6, key_y),
            font(14.0).pos(Pos::new(HPos::Left, VPos::Center))
        )),
        path
    );
    tryd!(
        root.draw(&Text::new(
            "(stroke, interference)",
            (key_x, key_y + 20),
            font(12.0).pos(Pos::new(HPos::Left, VPos::Center))
        )),
        path
    );

    tryd!(root.present(), path);
    Ok(())
}

/// The disc theta <= `t` as a counter-clockwise polygon of 360 vertices, deg.
fn disc_polygon(t: f64) -> Vec<(f64, f64)> {
    (0..360)
        .map(|k| {
            let a = (k as f64).to_radians();
            (t * a.cos(), t * a.sin())
        })
        .collect()
}

/// The marker of series `k`: filled circle, triangle, square, then hollow ones, a cross.
fn series_marker<DB: DrawingBackend>(
    k: usize,
    at: (i32, i32),
    colour: RGBColor,
) -> DynElement<'static, DB, (i32, i32)> {
    let s = 5;
    match k % 7 {
        0 => Circle::new(at, s, colour.filled()).into_dyn(),
        1 => TriangleMarker::new(at, s + 1, colour.filled()).into_dyn(),
        2 => Rectangle::new(
            [(at.0 - s, at.1 - s), (at.0 + s, at.1 + s)],
            colour.filled(),
        )
        .into_dyn(),
        3 => Circle::new(at, s, colour.stroke_width(2)).into_dyn(),
        4 => TriangleMarker::new(at, s + 1, colour.stroke_width(2)).into_dyn(),
        5 => Rectangle::new(
            [(at.0 - s, at.1 - s), (at.0 + s, at.1 + s)],
            colour.stroke_width(2),
        )
        .into_dyn(),
        _ => Cross::new(at, s, colour.stroke_width(2)).into_dyn(),
    }
}

/// The dash of series `k`: solid, dashed, dotted (so a grey print still tells them apart, as
/// the paper's Fig. 10 does with solid and dashed).
fn series_dash(k: usize) -> Option<(u32, u32)> {
    match k % 3 {
        0 => None,
        1 => Some((10, 6)),
        _ => Some((3, 4)),
    }
}

/// Decimals that print plotters' own key points of `lo..hi` (at most `n` of them) alike.
fn key_decimals(lo: f64, hi: f64, n: usize) -> usize {
    let keys = plotters::coord::types::RangedCoordf64::from(lo..hi).key_points(n);
    tick_decimals(&keys)
}

/// Label a log-axis key point only at mantissas 1, 2 and 5 (the others keep their grid line).
fn log_label(v: f64) -> String {
    let m = v / 10f64.powf(v.log10().floor());
    let mr = m.round();
    if (m - mr).abs() < 1e-6 && [1.0, 2.0, 5.0, 10.0].contains(&mr) {
        format!("{}", (v * 1e6).round() / 1e6)
    } else {
        String::new()
    }
}

/// A line plot of `fig` written to `path` as a PNG of [`SWEEP_SIZE_PX`]: every series with
/// its own colour, marker and dash, a legend in the emptiest corner, an optional log x axis
/// and a dashed vertical marker at `reference_x`. An existing file is kept unless `force`.
pub fn sweep_png(fig: &SweepFigure, path: &Path, force: bool) -> Result<(), PlotError> {
    fig.validate()?;
    refuse_existing([path], force)?;
    register_font();

    let ((x_lo, x_hi), (y_lo, y_hi)) = fig.ranges();

    let root = BitMapBackend::new(path, SWEEP_SIZE_PX).into_drawing_area();
    tryd!(root.fill(&WHITE), path);
    let mut builder = ChartBuilder::on(&root);
    builder
        .caption(&fig.title, font(22.0))
        .margin(18)
        .margin_right(30)
        .x_label_area_size(54)
        .y_label_area_size(74);

    // The two axis kinds have different coordinate types; the drawing is shared.
    if fig.log_x {
        let mut chart = tryd!(
            builder.build_cartesian_2d((x_lo..x_hi).log_scale(), y_lo..y_hi),
            path
        );
        let fmt = |v: &f64| log_label(*v);
        let y_dec = key_decimals(y_lo, y_hi, 8);
        let y_fmt = |v: &f64| format!("{v:.y_dec$}");
        tryd!(
            chart
                .configure_mesh()
                .x_labels(30)
                .x_label_formatter(&fmt)
                .y_labels(8)
                .y_label_formatter(&y_fmt)
                .x_desc(&fig.x_label)
                .y_desc(&fig.y_label)
                .label_style(font(15.0))
                .axis_desc_style(font(17.0))
                .bold_line_style(BLACK.mix(0.12))
                .light_line_style(TRANSPARENT)
                .draw(),
            path
        );
        draw_sweep(&root, &mut chart, fig, (y_lo, y_hi), path)
    } else {
        let mut chart = tryd!(builder.build_cartesian_2d(x_lo..x_hi, y_lo..y_hi), path);
        let (x_dec, y_dec) = (key_decimals(x_lo, x_hi, 10), key_decimals(y_lo, y_hi, 8));
        let x_fmt = |v: &f64| format!("{v:.x_dec$}");
        let y_fmt = |v: &f64| format!("{v:.y_dec$}");
        tryd!(
            chart
                .configure_mesh()
                .x_labels(10)
                .x_label_formatter(&x_fmt)
                .y_labels(8)
                .y_label_formatter(&y_fmt)
                .x_desc(&fig.x_label)
                .y_desc(&fig.y_label)
                .label_style(font(15.0))
                .axis_desc_style(font(17.0))
                .bold_line_style(BLACK.mix(0.12))
                .light_line_style(TRANSPARENT)
                .draw(),
            path
        );
        draw_sweep(&root, &mut chart, fig, (y_lo, y_hi), path)
    }?;
    tryd!(root.present(), path);
    Ok(())
}

fn draw_sweep<'a, X>(
    root: &DrawingArea<BitMapBackend<'a>, Shift>,
    chart: &mut ChartContext<
        'a,
        BitMapBackend<'a>,
        Cartesian2d<X, plotters::coord::types::RangedCoordf64>,
    >,
    fig: &SweepFigure,
    (y_lo, y_hi): (f64, f64),
    path: &Path,
) -> Result<(), PlotError>
where
    X: Ranged<ValueType = f64>,
{
    // The nominal design first, under the data.
    if let Some(r) = fig.reference_x {
        tryd!(
            chart.draw_series(DashedLineSeries::new(
                [(r, y_lo), (r, y_hi)],
                7,
                5,
                RGBColor(90, 90, 90).stroke_width(2),
            )),
            path
        );
        let (px, py) = chart.backend_coord(&(r, y_hi));
        tryd!(
            root.draw(&Text::new(
                format!("nominal {}", (r * 1e6).round() / 1e6),
                (px + 6, py + 6),
                font(14.0)
                    .color(&RGBColor(60, 60, 60))
                    .pos(Pos::new(HPos::Left, VPos::Top))
            )),
            path
        );
    }
    for (k, s) in fig.series.iter().enumerate() {
        let c = rgb(series_colour(k));
        let style = c.stroke_width(2);
        for run in s.runs() {
            match series_dash(k) {
                None => tryd!(chart.draw_series(LineSeries::new(run.clone(), style)), path),
                Some((dash, gap)) => tryd!(
                    chart.draw_series(DashedLineSeries::new(run.clone(), dash, gap, style)),
                    path
                ),
            };
            tryd!(
                chart.draw_series(
                    run.iter()
                        .map(|&p| EmptyElement::at(p) + series_marker(k, (0, 0), c))
                ),
                path
            );
        }
        // The legend entry: a short stretch of the line with its marker. Drawn once per
        // series, as a zero-length series so that an empty run list still gets its entry.
        let entry = tryd!(
            chart.draw_series(std::iter::empty::<EmptyElement<(f64, f64), BitMapBackend>>()),
            path
        );
        let dash = series_dash(k);
        entry.label(s.name.clone()).legend(move |(x, y)| {
            let line: DynElement<BitMapBackend, (i32, i32)> = match dash {
                None => PathElement::new([(x, y), (x + 30, y)], style).into_dyn(),
                Some((d, g)) => plotters::element::DashedPathElement::new(
                    [(x, y), (x + 30, y)],
                    d / 2 + 1,
                    g / 2 + 1,
                    style,
                )
                .into_dyn(),
            };
            EmptyElement::at((0, 0)) + line + series_marker(k, (x + 15, y), c)
        });
    }
    if fig.series.iter().any(|s| !s.name.is_empty()) {
        let corner = match fig.legend_corner() {
            Corner::UpperLeft => SeriesLabelPosition::UpperLeft,
            Corner::UpperRight => SeriesLabelPosition::UpperRight,
            Corner::LowerLeft => SeriesLabelPosition::LowerLeft,
            Corner::LowerRight => SeriesLabelPosition::LowerRight,
        };
        tryd!(
            chart
                .configure_series_labels()
                .position(corner)
                .margin(12)
                .legend_area_size(40)
                .label_font(font(15.0))
                .background_style(WHITE.mix(0.9))
                .border_style(BLACK.mix(0.5))
                .draw(),
            path
        );
    }
    Ok(())
}

/// Size of an FRF PNG, px (width, height): three columns (xx, yy, zz), three rows (magnitude,
/// phase, Nyquist).
pub const FRF_SIZE_PX: (u32, u32) = (1500, 1250);

/// One source's diagonal FRF entries on the figure's lines.
#[derive(Debug, Clone)]
pub struct FrfSeries {
    /// The legend's name.
    pub name: String,
    /// `entries[d][line]`: H_xx, H_yy, H_zz.
    pub entries: [Vec<nalgebra::Complex<f64>>; 3],
}

/// The plain data of an FRF figure.
#[derive(Debug, Clone)]
pub struct FrfFigure {
    /// Its title (scenario, pose).
    pub title: String,
    /// The form and unit, e.g. "receptance, m/N".
    pub quantity: String,
    /// Frequencies, Hz.
    pub lines: Vec<f64>,
    /// The sources, drawn in order (the reference first).
    pub series: Vec<FrfSeries>,
}

/// Draw `fig` to `path`: per diagonal entry its magnitude (log), phase (deg) and Nyquist plot.
pub fn frf_png(fig: &FrfFigure, path: &Path, force: bool) -> Result<(), PlotError> {
    refuse_existing([path], force)?;
    register_font();
    const COLOURS: [RGBColor; 4] = [
        RGBColor(0, 0, 0),
        RGBColor(230, 120, 0),
        RGBColor(0, 90, 200),
        RGBColor(200, 0, 80),
    ];
    let root = BitMapBackend::new(path, FRF_SIZE_PX).into_drawing_area();
    tryd!(root.fill(&WHITE), path);
    let (title, body) = root.split_vertically(60);
    tryd!(
        title.draw(&Text::new(
            format!("{} ({})", fig.title, fig.quantity),
            (20, 18),
            font(22.0)
        )),
        path
    );
    let cells = body.split_evenly((3, 3));
    let (f_lo, f_hi) = (fig.lines[0], fig.lines[fig.lines.len() - 1]);
    for d in 0..3 {
        let entry = ["xx", "yy", "zz"][d];
        let all = || fig.series.iter().flat_map(|s| s.entries[d].iter());
        let mags: Vec<f64> = all().map(|h| h.norm()).filter(|m| *m > 0.0).collect();
        let m_hi = mags.iter().copied().fold(f64::MIN_POSITIVE, f64::max) * 1.5;
        let m_lo = mags
            .iter()
            .copied()
            .fold(f64::MAX, f64::min)
            .max(m_hi * 1e-4)
            / 1.5;
        // Magnitude.
        let mut chart = tryd!(
            ChartBuilder::on(&cells[d])
                .caption(format!("|H_{entry}|"), font(18.0))
                .margin(10)
                .x_label_area_size(40)
                .y_label_area_size(80)
                .build_cartesian_2d(f_lo..f_hi, (m_lo..m_hi).log_scale()),
            path
        );
        let y_fmt = |v: &f64| format!("{v:.1e}");
        tryd!(
            chart
                .configure_mesh()
                .x_desc("frequency, Hz")
                .y_desc(fig.quantity.as_str())
                .y_label_formatter(&y_fmt)
                .label_style(font(13.0))
                .axis_desc_style(font(14.0))
                .bold_line_style(BLACK.mix(0.12))
                .light_line_style(TRANSPARENT)
                .draw(),
            path
        );
        for (k, s) in fig.series.iter().enumerate() {
            let colour = COLOURS[k % COLOURS.len()];
            let points = fig
                .lines
                .iter()
                .zip(&s.entries[d])
                .map(|(&f, h)| (f, h.norm().max(m_lo)));
            let drawn = tryd!(
                chart.draw_series(LineSeries::new(
                    points,
                    colour.stroke_width(2 + (k == 0) as u32)
                )),
                path
            );
            drawn.label(s.name.clone()).legend(move |(x, y)| {
                PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(3))
            });
        }
        tryd!(
            chart
                .configure_series_labels()
                .label_font(font(13.0))
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK.mix(0.3))
                .position(SeriesLabelPosition::UpperRight)
                .draw(),
            path
        );
        // Phase.
        let mut chart = tryd!(
            ChartBuilder::on(&cells[3 + d])
                .caption(format!("phase of H_{entry}, deg (e^(i w t))"), font(18.0))
                .margin(10)
                .x_label_area_size(40)
                .y_label_area_size(80)
                .build_cartesian_2d(f_lo..f_hi, -180.0..180.0),
            path
        );
        tryd!(
            chart
                .configure_mesh()
                .x_desc("frequency, Hz")
                .y_desc("deg")
                .label_style(font(13.0))
                .axis_desc_style(font(14.0))
                .bold_line_style(BLACK.mix(0.12))
                .light_line_style(TRANSPARENT)
                .draw(),
            path
        );
        for (k, s) in fig.series.iter().enumerate() {
            let colour = COLOURS[k % COLOURS.len()];
            let points = fig
                .lines
                .iter()
                .zip(&s.entries[d])
                .map(|(&f, h)| (f, h.arg().to_degrees()));
            tryd!(
                chart.draw_series(points.map(|p| Circle::new(p, 1, colour.filled()))),
                path
            );
        }
        // Nyquist.
        let re_im: Vec<(f64, f64)> = all().map(|h| (h.re, h.im)).collect();
        let r = re_im
            .iter()
            .map(|(a, b)| a.abs().max(b.abs()))
            .fold(f64::MIN_POSITIVE, f64::max)
            * 1.1;
        let mut chart = tryd!(
            ChartBuilder::on(&cells[6 + d])
                .caption(format!("Nyquist H_{entry}"), font(18.0))
                .margin(10)
                .x_label_area_size(40)
                .y_label_area_size(80)
                .build_cartesian_2d(-r..r, -r..r),
            path
        );
        let fmt = |v: &f64| format!("{v:.1e}");
        tryd!(
            chart
                .configure_mesh()
                .x_desc(format!("Re, {}", fig.quantity))
                .y_desc("Im")
                .x_label_formatter(&fmt)
                .y_label_formatter(&fmt)
                .x_labels(5)
                .label_style(font(13.0))
                .axis_desc_style(font(14.0))
                .bold_line_style(BLACK.mix(0.12))
                .light_line_style(TRANSPARENT)
                .draw(),
            path
        );
        for (k, s) in fig.series.iter().enumerate() {
            let colour = COLOURS[k % COLOURS.len()];
            let points = s.entries[d].iter().map(|h| (h.re, h.im));
            tryd!(
                chart.draw_series(LineSeries::new(points, colour.stroke_width(2))),
                path
            );
        }
    }
    tryd!(root.present(), path);
    Ok(())
}

/// Size of a lobes PNG, px (width, height).
pub const LOBES_SIZE_PX: (u32, u32) = (1000, 650);

/// The plain data of a stability-lobe figure (`covalid lobes --png`).
#[derive(Debug, Clone)]
pub struct LobesFigure {
    /// Its title (scenario, pose, cut).
    pub title: String,
    /// The speed range drawn, rev/min.
    pub rpm_range: (f64, f64),
    /// Each lobe: its number k and its points (rpm, a_lim mm), in scan order.
    pub lobes: Vec<(usize, Vec<(f64, f64)>)>,
    /// The envelope: (rpm, a_lim mm), `None` where no lobe covers the speed.
    pub envelope: Vec<(f64, Option<f64>)>,
    /// The absolute limit, mm (`None`: nothing chatters in the band).
    pub a_lim_min_mm: Option<f64>,
}

/// A's ceiling of the lobes plot, mm: the envelope's greatest value over the range, but at
/// most six times the absolute limit (the lobes rise to asymptotes where the depth is
/// unbounded; six times keeps the pockets between the five default lobes readable, as the
/// book's figures show them), and at least 1.5 times it.
fn lobes_ceiling(fig: &LobesFigure) -> f64 {
    let top = fig
        .envelope
        .iter()
        .filter_map(|e| e.1)
        .fold(f64::NAN, f64::max);
    match fig.a_lim_min_mm {
        Some(a) if top.is_finite() => top.clamp(1.5 * a, 6.0 * a),
        Some(a) => 6.0 * a,
        None if top.is_finite() => top,
        None => 1.0,
    }
}

/// The lobes of `fig` written to `path` as a PNG of [`LOBES_SIZE_PX`]: critical depth (mm)
/// against spindle speed (rev/min), each lobe in its number's colour over the envelope in grey,
/// the absolute limit as a dashed red line. An existing file is kept unless `force`.
pub fn lobes_png(fig: &LobesFigure, path: &Path, force: bool) -> Result<(), PlotError> {
    let (x_lo, x_hi) = fig.rpm_range;
    if !(x_lo.is_finite() && x_hi > x_lo) {
        return Err(PlotError::Figure(FigureError::Field {
            field: "rpm_range".into(),
            value: format!("{x_lo},{x_hi}"),
            allowed: "finite, ascending".into(),
        }));
    }
    refuse_existing([path], force)?;
    register_font();
    let y_hi = lobes_ceiling(fig) * 1.05;
    let root = BitMapBackend::new(path, LOBES_SIZE_PX).into_drawing_area();
    tryd!(root.fill(&WHITE), path);
    let mut chart = tryd!(
        ChartBuilder::on(&root)
            .caption(&fig.title, font(18.0))
            .margin(18)
            .margin_right(30)
            .x_label_area_size(54)
            .y_label_area_size(74)
            .build_cartesian_2d(x_lo..x_hi, 0.0..y_hi),
        path
    );
    let (x_dec, y_dec) = (key_decimals(x_lo, x_hi, 10), key_decimals(0.0, y_hi, 8));
    let x_fmt = |v: &f64| format!("{v:.x_dec$}");
    let y_fmt = |v: &f64| format!("{v:.y_dec$}");
    tryd!(
        chart
            .configure_mesh()
            .x_labels(10)
            .x_label_formatter(&x_fmt)
            .y_labels(8)
            .y_label_formatter(&y_fmt)
            .x_desc("spindle speed (rev/min)")
            .y_desc("critical axial depth a_lim (mm)")
            .label_style(font(15.0))
            .axis_desc_style(font(17.0))
            .bold_line_style(BLACK.mix(0.12))
            .light_line_style(TRANSPARENT)
            .draw(),
        path
    );
    // The envelope first, wide and light, so that the lobes it follows show on top; broken
    // where no lobe covers the speed or it leaves the plot.
    let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for &(x, a) in &fig.envelope {
        match a {
            Some(a) if a <= y_hi => runs.last_mut().expect("one run").push((x, a)),
            _ if runs.last().is_some_and(|r| !r.is_empty()) => runs.push(Vec::new()),
            _ => {}
        }
    }
    let grey = RGBColor(150, 150, 150);
    let mut first = true;
    for r in runs.into_iter().filter(|r| r.len() > 1) {
        let s = tryd!(
            chart.draw_series(LineSeries::new(r, grey.stroke_width(7))),
            path
        );
        if first {
            s.label("envelope (least over the lobes)")
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 30, y)], grey.stroke_width(7))
                });
            first = false;
        }
    }
    // Lobes: clipped to the plot by hand (plotters draws a line segment that leaves the area).
    let inside = |&(x, y): &(f64, f64)| x >= x_lo && x <= x_hi && y <= y_hi;
    let mut labelled = std::collections::BTreeSet::new();
    for (k, points) in &fig.lobes {
        let c = rgb(series_colour(*k));
        let mut run: Vec<(f64, f64)> = Vec::new();
        let mut runs = Vec::new();
        for p in points {
            if inside(p) {
                run.push(*p);
            } else if !run.is_empty() {
                runs.push(std::mem::take(&mut run));
            }
        }
        runs.push(run);
        for r in runs.into_iter().filter(|r| r.len() > 1) {
            let series = tryd!(
                chart.draw_series(LineSeries::new(r, c.stroke_width(2))),
                path
            );
            if labelled.insert(*k) {
                series.label(format!("lobe k = {k}")).legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 30, y)], c.stroke_width(2))
                });
            }
        }
    }
    if let Some(a) = fig.a_lim_min_mm {
        let red = RGBColor(200, 30, 30);
        tryd!(
            chart.draw_series(DashedLineSeries::new(
                [(x_lo, a), (x_hi, a)],
                9,
                6,
                red.stroke_width(2),
            )),
            path
        )
        .label(format!("absolute limit {a:.3} mm"))
        .legend(move |(x, y)| PathElement::new([(x, y), (x + 30, y)], red.stroke_width(2)));
    }
    tryd!(
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .margin(12)
            .legend_area_size(40)
            .label_font(font(15.0))
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK.mix(0.5))
            .draw(),
        path
    );
    tryd!(root.present(), path);
    Ok(())
}

/// Size of a stabilisation chart PNG, px (width, height).
pub const STABILISATION_SIZE_PX: (u32, u32) = (1200, 800);

/// How a pole of a stabilisation chart agrees with the previous order (PolyMAX's markers).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PoleMark {
    /// `s`: frequency, damping and participation vector.
    Stable,
    /// `d`: frequency and damping.
    FrequencyDamping,
    /// `v`: frequency and vector.
    FrequencyVector,
    /// `f`: frequency only.
    Frequency,
    /// `o`: none (or the first order).
    New,
}

/// The plain data of a stabilisation chart (`covalid identify --png`).
#[derive(Debug, Clone)]
pub struct StabilisationFigure {
    /// Its title (files, pose).
    pub title: String,
    /// The band, Hz.
    pub band_hz: (f64, f64),
    /// The highest model order.
    pub max_order: usize,
    /// Every pole: (frequency Hz, order, mark).
    pub poles: Vec<(f64, usize, PoleMark)>,
    /// The FRFs' summed magnitude at each line: (frequency Hz, sum of |H|), drawn on a log
    /// axis behind the poles.
    pub summed: Vec<(f64, f64)>,
    /// The summed magnitude's unit, e.g. "m/N".
    pub summed_unit: String,
    /// The identified modes: (frequency in the chart, Hz; the label).
    pub modes: Vec<(f64, String)>,
}

/// Draw `fig` to `path`: model order against frequency, each pole marked by its status
/// (stable a filled dot; frequency and damping a triangle; frequency and vector a square;
/// frequency only and new small grey marks), the identified modes as dashed vertical lines
/// with their labels, and the FRFs' summed magnitude on a log axis (right) behind. An existing
/// file is kept unless `force`.
pub fn stabilisation_png(
    fig: &StabilisationFigure,
    path: &Path,
    force: bool,
) -> Result<(), PlotError> {
    let (f_lo, f_hi) = fig.band_hz;
    if !(f_lo.is_finite() && f_hi > f_lo) {
        return Err(PlotError::Figure(FigureError::Field {
            field: "band_hz".into(),
            value: format!("{f_lo},{f_hi}"),
            allowed: "finite, ascending".into(),
        }));
    }
    refuse_existing([path], force)?;
    register_font();
    let mags: Vec<f64> = fig
        .summed
        .iter()
        .map(|p| p.1)
        .filter(|m| m.is_finite() && *m > 0.0)
        .collect();
    let m_hi = mags.iter().copied().fold(f64::MIN_POSITIVE, f64::max) * 2.0;
    let m_lo = (mags.iter().copied().fold(f64::MAX, f64::min) / 2.0).min(m_hi / 10.0);
    let y_hi = fig.max_order as f64 + 1.0;
    let root = BitMapBackend::new(path, STABILISATION_SIZE_PX).into_drawing_area();
    tryd!(root.fill(&WHITE), path);
    let chart = tryd!(
        ChartBuilder::on(&root)
            .caption(&fig.title, font(18.0))
            .margin(18)
            .x_label_area_size(54)
            .y_label_area_size(64)
            .right_y_label_area_size(84)
            .build_cartesian_2d(f_lo..f_hi, 0.0..y_hi),
        path
    );
    let mut chart = chart.set_secondary_coord(f_lo..f_hi, (m_lo..m_hi).log_scale());
    let x_dec = key_decimals(f_lo, f_hi, 10);
    let x_fmt = |v: &f64| format!("{v:.x_dec$}");
    let y_fmt = |v: &f64| format!("{v:.0}");
    tryd!(
        chart
            .configure_mesh()
            .x_labels(10)
            .x_label_formatter(&x_fmt)
            .y_labels(10)
            .y_label_formatter(&y_fmt)
            .x_desc("frequency (Hz)")
            .y_desc("model order")
            .label_style(font(15.0))
            .axis_desc_style(font(17.0))
            .bold_line_style(BLACK.mix(0.12))
            .light_line_style(TRANSPARENT)
            .draw(),
        path
    );
    let m_fmt = |v: &f64| format!("{v:.0e}");
    tryd!(
        chart
            .configure_secondary_axes()
            .y_desc(format!("summed |H| ({}, log)", fig.summed_unit))
            .y_label_formatter(&m_fmt)
            .label_style(font(14.0))
            .axis_desc_style(font(16.0))
            .draw(),
        path
    );
    let grey = RGBColor(160, 160, 160);
    let s = tryd!(
        chart.draw_secondary_series(LineSeries::new(
            fig.summed
                .iter()
                .filter(|p| p.1.is_finite() && p.1 > 0.0)
                .copied(),
            grey.stroke_width(2),
        )),
        path
    );
    s.label("summed |H| of the FRFs (right axis)")
        .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], grey.stroke_width(2)));
    for (k, (f, label)) in fig.modes.iter().enumerate() {
        let c = RGBColor(90, 90, 90);
        let dashes: Vec<(f64, f64)> = (0..=40)
            .map(|k| k as f64 * y_hi / 40.0)
            .collect::<Vec<_>>()
            .chunks(2)
            .flat_map(|c| c.iter().map(|&y| (*f, y)).collect::<Vec<_>>())
            .collect();
        for pair in dashes.chunks(2).filter(|p| p.len() == 2) {
            tryd!(
                chart.draw_series(LineSeries::new(pair.iter().copied(), c.stroke_width(1))),
                path
            );
        }
        tryd!(
            chart.draw_series(std::iter::once(Text::new(
                label.clone(),
                // Staggered, so that the labels of two close modes do not overlap.
                (*f, y_hi * (0.985 - 0.035 * (k % 2) as f64)),
                font(13.0).pos(Pos::new(HPos::Left, VPos::Top))
            ))),
            path
        );
    }
    let blue = rgb(series_colour(1));
    let orange = rgb(series_colour(0));
    let green = rgb(series_colour(2));
    let light = RGBColor(175, 175, 175);
    let pick = |m: PoleMark| {
        fig.poles
            .iter()
            .filter(move |p| p.2 == m)
            .map(|p| (p.0, p.1 as f64))
    };
    let s = tryd!(
        chart.draw_series(pick(PoleMark::Frequency).map(|p| Circle::new(p, 2, light.filled()))),
        path
    );
    s.label("f: frequency only")
        .legend(move |(x, y)| Circle::new((x + 10, y), 2, light.filled()));
    let s = tryd!(
        chart.draw_series(pick(PoleMark::New).map(|p| Cross::new(p, 3, light.stroke_width(1)))),
        path
    );
    s.label("o: new")
        .legend(move |(x, y)| Cross::new((x + 10, y), 3, light.stroke_width(1)));
    let s = tryd!(
        chart.draw_series(pick(PoleMark::FrequencyVector).map(|p| Circle::new(
            p,
            4,
            green.stroke_width(1)
        ))),
        path
    );
    s.label("v: frequency and vector")
        .legend(move |(x, y)| Circle::new((x + 10, y), 4, green.stroke_width(1)));
    let s = tryd!(
        chart.draw_series(
            pick(PoleMark::FrequencyDamping).map(|p| TriangleMarker::new(
                p,
                4,
                orange.stroke_width(1)
            ))
        ),
        path
    );
    s.label("d: frequency and damping")
        .legend(move |(x, y)| TriangleMarker::new((x + 10, y), 4, orange.stroke_width(1)));
    let s = tryd!(
        chart.draw_series(pick(PoleMark::Stable).map(|p| Circle::new(p, 4, blue.filled()))),
        path
    );
    s.label("s: stable (frequency, damping, vector)")
        .legend(move |(x, y)| Circle::new((x + 10, y), 4, blue.filled()));
    tryd!(
        chart
            .configure_series_labels()
            .label_font(font(13.0))
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK.mix(0.3))
            .position(SeriesLabelPosition::LowerRight)
            .draw(),
        path
    );
    tryd!(root.present(), path);
    Ok(())
}
