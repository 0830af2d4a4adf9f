//! Rerun recordings of work-plane maps and design sweeps (`covalid map`, `covalid sweep`).
//!
//! Map entity tree (theta in degrees as scene units, z up):
//! - `map/frame/{boundary, axes, ticks}`: the disc theta <= theta_max and the theta axes on
//!   the floor, shared by every mode;
//! - `map/mode{j}/{surface, grid_lines, points, unreachable, extremes, floor, hz_axis}`: mode
//!   j as the paper's Fig. 8 draws it, a surface over the disc with height proportional to
//!   the frequency (the scale in `map/mode{j}/info`), coloured by viridis, its grid points,
//!   the unreachable points on the floor, and the same colours as a heat map on the floor;
//! - `map/mode{j}/heat` (an RGBA image, one pixel a grid point, row 0 the largest theta_y)
//!   with `heat/{boundary, unreachable, extremes, ticks}` drawn over it in pixel coordinates;
//! - `map/mode{j}/info` and `map/summary`: extremes and where, as markdown.
//!
//! Sweep entity tree, figure k (1-based) of the slice: `sweep/fig{k}/plot/...`, a line plot
//! drawn as 2D geometry (frame, grid, ticks, reference marker, one `LineStrips2D` and its
//! markers a series, a legend), and `sweep/fig{k}/table`, the numbers as markdown.
//!
//! Why a sweep is drawn as 2D geometry and not as `Scalars` in a time-series view: a time
//! series plots against a timeline, so x would become the sample index (or an integer
//! stand-in for r_b or lambda); uneven and logarithmic spacing, series on different x and the
//! nominal marker would all be lost. Drawn as lines in a 2D view the plot keeps its true x
//! axis, reads like the PNG, and hovering a marker still shows its value.

use std::collections::HashMap;

use super::sdk as rerun;
use rerun::{
    RecordingStream,
    components::{ImageFormat, Radius},
};

use crate::maps::figures::{
    Corner, MapFigure, SweepFigure, colour_range, format_at, grid_decimals, log_ticks, nice_ticks,
    series_colour, tick_decimals, viridis,
};

/// Height of the tallest point of a map surface above its floor, as a fraction of the disc's
/// radius (theta_max): high enough to read the relief, low enough to see over it.
pub const MAP_RELIEF: f64 = 0.8;

const UNREACHABLE: [u8; 3] = [200, 40, 40];
const INK: [u8; 3] = [40, 40, 40];

fn minus(s: String) -> String {
    s.strip_prefix('-')
        .map_or(s.clone(), |r| format!("\u{2212}{r}"))
}

fn circle(cx: f64, cy: f64, r: f64) -> Vec<[f32; 2]> {
    (0..=180)
        .map(|k| {
            let a = (2.0 * k as f64).to_radians();
            [(cx + r * a.cos()) as f32, (cy + r * a.sin()) as f32]
        })
        .collect()
}

/// One mode's surface: the floor value, the height scale and the 3D position of each point.
struct Relief {
    /// The frequency at z = 0, Hz: the nice tick at or below the least value.
    base_hz: f64,
    /// Scene units (deg) of height per Hz.
    deg_per_hz: f64,
    /// The Hz ticks of the height axis.
    ticks: Vec<f64>,
}

impl Relief {
    fn new(fig: &MapFigure, c_lo: f64, c_hi: f64) -> Self {
        let ticks = nice_ticks(c_lo, c_hi, 5);
        let step = match ticks.as_slice() {
            [a, b, ..] => b - a,
            _ => (c_hi - c_lo).max(1e-9),
        };
        let base_hz = (c_lo / step).floor() * step;
        let top = c_hi.max(base_hz + step);
        let mut ticks: Vec<f64> = std::iter::once(base_hz)
            .chain(ticks)
            .filter(|&t| t <= top + 1e-9 * step)
            .collect();
        ticks.dedup_by(|a, b| (*a - *b).abs() < 1e-9 * step);
        Relief {
            base_hz,
            deg_per_hz: MAP_RELIEF * fig.theta_max_deg / (top - base_hz),
            ticks,
        }
    }
    fn z(&self, f: f64) -> f32 {
        ((f - self.base_hz) * self.deg_per_hz) as f32
    }
}

/// A work-plane map: for every mode a 3D surface as in the paper's Fig. 8 and a 2D heat map,
/// with the extremes marked; a summary table; and a layout (one tab a mode) sent as the
/// blueprint. A mode with no reachable value is logged as a note only. The caller flushes.
pub fn record_map(rec: &RecordingStream, fig: &MapFigure) -> anyhow::Result<()> {
    fig.validate()?;
    let t = fig.theta_max_deg;
    let h = fig.spacing_deg();
    let e = t + h / 2.0;
    let n = fig.grid;
    let dec = grid_decimals(fig);
    send_map_blueprint(rec, &fig.names)?;
    // The values' name, unit and decimals as the figure gives them (f1 in Hz, 2; a
    // compliance in um/N, 4).
    let (u, vd) = (fig.unit.as_str(), fig.decimals);
    let (vd1, vd2) = (vd + 1, vd + 2);
    rec.log_static("map", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())?;

    // The frame: disc boundary, theta axes along two floor edges, tick labels.
    let ring: Vec<[f32; 3]> = circle(0.0, 0.0, t)
        .into_iter()
        .map(|[x, y]| [x, y, 0.0])
        .collect();
    rec.log_static(
        "map/frame/boundary",
        &rerun::LineStrips3D::new([ring])
            .with_radii([Radius::new_ui_points(1.5)])
            .with_colors([INK]),
    )?;
    let ef = e as f32;
    rec.log_static(
        "map/frame/axes",
        &rerun::LineStrips3D::new([
            vec![[-ef, -ef, 0.0], [ef, -ef, 0.0]],
            vec![[ef, -ef, 0.0], [ef, ef, 0.0]],
        ])
        .with_radii([Radius::new_ui_points(1.0)])
        .with_colors([INK]),
    )?;
    let ticks = nice_ticks(-t, t, 4);
    let tdec = tick_decimals(&ticks);
    let off = (0.12 * t) as f32;
    let mut tick_pos = Vec::new();
    let mut tick_text = Vec::new();
    for &v in &ticks {
        tick_pos.push([v as f32, -ef - off, 0.0]);
        tick_text.push(minus(format!("{v:.tdec$}°")));
        tick_pos.push([ef + off, v as f32, 0.0]);
        tick_text.push(minus(format!("{v:.tdec$}°")));
    }
    // The axis names between the ticks, so they do not sit on one.
    let between = (ticks.len() / 2).max(1);
    let mid_tick = (ticks[between - 1] + ticks[between.min(ticks.len() - 1)]) as f32 / 2.0;
    tick_pos.push([mid_tick, -ef - 2.2 * off, 0.0]);
    tick_text.push("θx".into());
    tick_pos.push([ef + 2.2 * off, mid_tick, 0.0]);
    tick_text.push("θy".into());
    rec.log_static(
        "map/frame/ticks",
        &rerun::Points3D::new(tick_pos)
            .with_radii([Radius::new_ui_points(0.5)])
            .with_colors([INK])
            .with_labels(tick_text),
    )?;

    let mut summary = format!(
        "**{}: {} over the work plane.** \
         z = {} mm, θ ≤ {}°, a {n} x {n} grid ({}° spacing): {} points in the disc, {} of them \
         unreachable (out of stroke or interference).\n\n\
         | | min {u} | at (θx, θy) | max {u} | at (θx, θy) | max/min |\n|---|---|---|---|---|---|\n",
        fig.scenario,
        fig.quantity,
        fig.z_mm,
        t,
        h,
        fig.points.len(),
        fig.points.iter().filter(|p| p.unreachable).count()
    );

    let index: HashMap<(usize, usize), usize> = fig
        .points
        .iter()
        .enumerate()
        .filter_map(|(k, p)| fig.cell(p).ok().map(|c| (c, k)))
        .collect();

    for mode in 0..fig.modes {
        let j = mode + 1;
        let name = fig
            .names
            .get(mode)
            .cloned()
            .unwrap_or_else(|| format!("f{j}"));
        let path = format!("map/mode{j}");
        let Some((lo, hi)) = fig.extremes(mode) else {
            rec.log_static(
                format!("{path}/info"),
                &rerun::TextDocument::from_markdown(format!(
                    "## {name}\n\nNo reachable grid point has a value: nothing to draw."
                )),
            )?;
            summary.push_str(&format!("| {} | - | - | - | - | - |\n", cell(&name)));
            continue;
        };
        let (c_lo, c_hi) = colour_range(lo.value, hi.value);
        let colour = |f: f64| viridis((f - c_lo) / (c_hi - c_lo));
        let relief = Relief::new(fig, c_lo, c_hi);

        // Surface vertices: the reachable points with a value, in grid order.
        let mut vertex: HashMap<(usize, usize), u32> = HashMap::new();
        let mut positions: Vec<[f32; 3]> = Vec::new();
        let mut colours: Vec<[u8; 3]> = Vec::new();
        let mut labels: Vec<String> = Vec::new();
        for jj in 0..n {
            for ii in 0..n {
                let Some(&k) = index.get(&(ii, jj)) else {
                    continue;
                };
                let p = &fig.points[k];
                let Some(f) = fig.value(p, mode) else {
                    continue;
                };
                vertex.insert((ii, jj), positions.len() as u32);
                positions.push([p.theta_x_deg as f32, p.theta_y_deg as f32, relief.z(f)]);
                colours.push(colour(f));
                labels.push(format!(
                    "{name} = {f:.vd$} {u} at {}",
                    format_at((p.theta_x_deg, p.theta_y_deg), dec)
                ));
            }
        }
        // Two triangles a grid cell whose four corners have values; one where only three do,
        // so the rim of the disc is not left ragged.
        let mut triangles: Vec<[u32; 3]> = Vec::new();
        for jj in 0..n.saturating_sub(1) {
            for ii in 0..n.saturating_sub(1) {
                let c = [(ii, jj), (ii + 1, jj), (ii + 1, jj + 1), (ii, jj + 1)]
                    .map(|q| vertex.get(&q).copied());
                match c {
                    [Some(a), Some(b), Some(cc), Some(d)] => {
                        triangles.push([a, b, cc]);
                        triangles.push([a, cc, d]);
                    }
                    [None, Some(b), Some(cc), Some(d)] => triangles.push([b, cc, d]),
                    [Some(a), None, Some(cc), Some(d)] => triangles.push([a, cc, d]),
                    [Some(a), Some(b), None, Some(d)] => triangles.push([a, b, d]),
                    [Some(a), Some(b), Some(cc), None] => triangles.push([a, b, cc]),
                    _ => {}
                }
            }
        }
        // Vertex normals (area-weighted face normals) so the viewer shades the relief.
        let mut normals = vec![[0f32; 3]; positions.len()];
        for tri in &triangles {
            let [a, b, c] = tri.map(|v| positions[v as usize]);
            let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
            let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
            let nrm = [
                u[1] * v[2] - u[2] * v[1],
                u[2] * v[0] - u[0] * v[2],
                u[0] * v[1] - u[1] * v[0],
            ];
            for &k in tri {
                for (acc, x) in normals[k as usize].iter_mut().zip(nrm) {
                    *acc += x;
                }
            }
        }
        for nrm in &mut normals {
            let len = (nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]).sqrt();
            *nrm = if len > 0.0 {
                nrm.map(|x| x / len)
            } else {
                [0.0, 0.0, 1.0]
            };
        }
        rec.log_static(
            format!("{path}/surface"),
            &rerun::Mesh3D::new(positions.clone())
                .with_triangle_indices(triangles)
                .with_vertex_normals(normals)
                .with_vertex_colors(colours),
        )?;
        // The grid lines over the surface (as a mesh plot), rows then columns; on a grid
        // finer than 21 x 21 only every k-th, through the centre, so the lines do not hide
        // the colours.
        let every = (n - 1).div_ceil(20).max(1);
        let centre = (n - 1) / 2;
        let mut strips: Vec<Vec<[f32; 3]>> = Vec::new();
        for along_x in [true, false] {
            for a in (0..n).filter(|a| a.abs_diff(centre) % every == 0) {
                let mut run = Vec::new();
                for b in 0..n {
                    let q = if along_x { (b, a) } else { (a, b) };
                    match vertex.get(&q) {
                        Some(&v) => run.push(positions[v as usize]),
                        None if run.len() > 1 => strips.push(std::mem::take(&mut run)),
                        None => run.clear(),
                    }
                }
                if run.len() > 1 {
                    strips.push(run);
                }
            }
        }
        rec.log_static(
            format!("{path}/grid_lines"),
            &rerun::LineStrips3D::new(strips)
                .with_radii([Radius::new_ui_points(0.5)])
                .with_colors([[30, 30, 30, 110]]),
        )?;
        rec.log_static(
            format!("{path}/points"),
            &rerun::Points3D::new(positions)
                .with_radii([Radius::new_ui_points(1.2)])
                .with_colors([INK])
                .with_labels(labels)
                .with_show_labels(false),
        )?;
        let unreach: Vec<&crate::maps::figures::MapFigurePoint> = fig
            .points
            .iter()
            .filter(|p| p.unreachable || fig.value(p, mode).is_none())
            .collect();
        rec.log_static(
            format!("{path}/unreachable"),
            &rerun::Points3D::new(
                unreach
                    .iter()
                    .map(|p| [p.theta_x_deg as f32, p.theta_y_deg as f32, 0.0]),
            )
            .with_radii([Radius::new_ui_points(3.5)])
            .with_colors([UNREACHABLE])
            .with_labels(unreach.iter().map(|p| {
                format!(
                    "unreachable at {}",
                    format_at((p.theta_x_deg, p.theta_y_deg), dec)
                )
            }))
            .with_show_labels(false),
        )?;
        let ext = |x: &crate::maps::figures::MapExtreme, word: &str| {
            let at = x.at_deg[0];
            (
                [at.0 as f32, at.1 as f32, relief.z(x.value)],
                format!("{word} {:.vd$} {u} at {}", x.value, format_at(at, dec)),
            )
        };
        let (p_lo, l_lo) = ext(&lo, "min");
        let (p_hi, l_hi) = ext(&hi, "max");
        rec.log_static(
            format!("{path}/extremes"),
            &rerun::Points3D::new([p_lo, p_hi])
                .with_radii([Radius::new_ui_points(6.0)])
                .with_colors([[255, 255, 255], [0, 0, 0]])
                .with_labels([l_lo.clone(), l_hi.clone()]),
        )?;

        // The heat map as an image: one pixel a grid point, row 0 the largest theta_y, white
        // outside the disc (as on paper; the viewer's dark background would swallow the
        // boundary), grey where unreachable.
        let mut rgba = vec![255u8; 4 * n * n];
        for p in &fig.points {
            let Ok((ii, jj)) = fig.cell(p) else { continue };
            let c = match fig.value(p, mode) {
                Some(f) => colour(f),
                None => [222, 222, 222],
            };
            let at = 4 * ((n - 1 - jj) * n + ii);
            rgba[at..at + 4].copy_from_slice(&[c[0], c[1], c[2], 255]);
        }
        // The same on the floor of the 3D view, clear outside the disc (GridMap puts its first
        // row at its lower-left corner, so the rows go the other way round).
        let mut floor = vec![0u8; 4 * n * n];
        for p in &fig.points {
            let Ok((ii, jj)) = fig.cell(p) else { continue };
            let from = 4 * ((n - 1 - jj) * n + ii);
            let to = 4 * (jj * n + ii);
            floor[to..to + 4].copy_from_slice(&rgba[from..from + 4]);
        }
        rec.log_static(
            format!("{path}/floor"),
            &rerun::GridMap::new(floor, ImageFormat::rgba8([n as u32, n as u32]), h as f32)
                .with_translation([-e as f32, -e as f32, -0.01 * t as f32])
                .with_opacity(0.9),
        )?;
        // The height axis at the back-left corner, ticks in the values' unit.
        let zc = [-ef, ef];
        let top = relief.z(*relief.ticks.last().unwrap_or(&relief.base_hz));
        rec.log_static(
            format!("{path}/hz_axis"),
            &rerun::LineStrips3D::new([vec![[zc[0], zc[1], 0.0], [zc[0], zc[1], top]]])
                .with_radii([Radius::new_ui_points(1.0)])
                .with_colors([INK]),
        )?;
        let zdec = tick_decimals(&relief.ticks);
        rec.log_static(
            format!("{path}/hz_axis/ticks"),
            &rerun::Points3D::new(relief.ticks.iter().map(|&f| [zc[0], zc[1], relief.z(f)]))
                .with_radii([Radius::new_ui_points(2.5)])
                .with_colors([INK])
                .with_labels(relief.ticks.iter().map(|f| format!("{f:.zdec$} {u}"))),
        )?;
        rec.log_static(
            format!("{path}/heat"),
            &rerun::Image::from_rgba32(rgba, [n as u32, n as u32]),
        )?;
        // Overlays in pixel coordinates: the centre of grid point (i, j) is at
        // (i + 0.5, n - 1 - j + 0.5).
        let px = |tx: f64, ty: f64| [((tx + t) / h + 0.5) as f32, ((t - ty) / h + 0.5) as f32];
        let mid = n as f64 / 2.0;
        rec.log_static(
            format!("{path}/heat/boundary"),
            &rerun::LineStrips2D::new([circle(mid, mid, t / h)])
                .with_radii([Radius::new_ui_points(1.5)])
                .with_colors([[0, 0, 0]])
                .with_draw_order(20.0),
        )?;
        let crosses: Vec<Vec<[f32; 2]>> = unreach
            .iter()
            .flat_map(|p| {
                let [x, y] = px(p.theta_x_deg, p.theta_y_deg);
                let d = 0.22;
                [
                    vec![[x - d, y - d], [x + d, y + d]],
                    vec![[x - d, y + d], [x + d, y - d]],
                ]
            })
            .collect();
        rec.log_static(
            format!("{path}/heat/unreachable"),
            &rerun::LineStrips2D::new(crosses)
                .with_radii([Radius::new_ui_points(1.0)])
                .with_colors([[110, 110, 110]])
                .with_draw_order(21.0),
        )?;
        let at_lo = lo.at_deg[0];
        let at_hi = hi.at_deg[0];
        rec.log_static(
            format!("{path}/heat/extremes"),
            &rerun::Points2D::new([px(at_lo.0, at_lo.1), px(at_hi.0, at_hi.1)])
                .with_radii([Radius::new_ui_points(5.0)])
                .with_colors([[255, 255, 255], [0, 0, 0]])
                .with_labels([l_lo.clone(), l_hi.clone()])
                .with_draw_order(30.0),
        )?;
        let mut hp = Vec::new();
        let mut ht = Vec::new();
        for &v in &ticks {
            let [x, _] = px(v, 0.0);
            // The viewer sets a label just below its point: x ticks under the image, y ticks
            // raised by about half a label so they sit level with their row.
            let g = n as f32 / 21.0;
            hp.push([x, n as f32 + 0.9 * g]);
            ht.push(minus(format!("{v:.tdec$}°")));
            let [_, y] = px(0.0, v);
            hp.push([-2.2 * g, y - 0.7 * g]);
            ht.push(minus(format!("{v:.tdec$}°")));
        }
        let g = n as f32 / 21.0;
        let [mx, my] = px(mid_tick as f64, mid_tick as f64);
        hp.push([mx, n as f32 + 2.4 * g]);
        ht.push("θx".into());
        hp.push([-4.6 * g, my - 0.7 * g]);
        ht.push("θy".into());
        rec.log_static(
            format!("{path}/heat/ticks"),
            &rerun::Points2D::new(hp)
                .with_radii([Radius::new_ui_points(0.5)])
                .with_colors([INK])
                .with_labels(ht),
        )?;

        let more = |k: usize| {
            if k > 1 {
                format!(" (and {} tied points)", k - 1)
            } else {
                String::new()
            }
        };
        rec.log_static(
            format!("{path}/info"),
            &rerun::TextDocument::from_markdown(format!(
                "## {name} over the work plane\n\n\
                 **min {:.vd1$} {u}** at (θx, θy) = {}{}; **max {:.vd1$} {u}** at {}{}; \
                 max/min = {}.\n\n\
                 Surface height is drawn magnified: z = (value - {:.vd2$} {u}) x {:.4} deg per \
                 {u}, so the floor (z = 0) is {:.vd2$} {u} and the tallest point is {:.0} % of \
                 θmax above it; the ticks on the back-left post are in {u}. Colours: viridis \
                 from {:.vd1$} {u} (dark) to {:.vd1$} {u} (yellow), the same on the floor and in \
                 the heat map.\n\n\
                 Red dots on the floor and an x in the heat map: the {} unreachable points, \
                 {}.",
                lo.value,
                format_at(at_lo, dec),
                more(lo.at_deg.len()),
                hi.value,
                format_at(at_hi, dec),
                more(hi.at_deg.len()),
                ratio(lo.value, hi.value),
                relief.base_hz,
                relief.deg_per_hz,
                relief.base_hz,
                100.0 * relief.z(hi.value) as f64 / t,
                c_lo,
                c_hi,
                unreach.len(),
                if fig.exclude_unreachable {
                    "left out of the surface, the colours and the extremes (grey cells)"
                } else {
                    "kept in the surface, the colours and the extremes, as in the map's table"
                },
            )),
        )?;
        summary.push_str(&format!(
            "| {} | {:.vd1$} | {} | {:.vd1$} | {} | {} |\n",
            cell(&name),
            lo.value,
            format_at(at_lo, dec),
            hi.value,
            format_at(at_hi, dec),
            ratio(lo.value, hi.value)
        ));
    }
    rec.log_static("map/summary", &rerun::TextDocument::from_markdown(summary))?;
    Ok(())
}

/// A name as a markdown table cell: its bars (`peak |H_xx|`) escaped, or they would split it.
fn cell(name: &str) -> String {
    name.replace('|', "\\|")
}

/// max/min to four decimals where both are positive; a dash otherwise (a real part's most
/// negative values have no meaningful ratio).
fn ratio(lo: f64, hi: f64) -> String {
    if lo > 0.0 && hi > 0.0 {
        format!("{:.4}", hi / lo)
    } else {
        "-".into()
    }
}

/// One tab a slot, named as the figure names its values.
fn send_map_blueprint(rec: &RecordingStream, names: &[String]) -> anyhow::Result<()> {
    use rerun::blueprint::{
        Blueprint, ContainerLike, Horizontal, Spatial2DView, Spatial3DView, Tabs, TextDocumentView,
        Vertical,
    };
    let tabs: Vec<ContainerLike> = (1..=names.len())
        .map(|j| {
            let name = &names[j - 1];
            let surface = Spatial3DView::new(format!("{name}: surface over the work plane"))
                .with_origin("/map")
                .with_contents([
                    "/map/frame/**".to_string(),
                    format!("/map/mode{j}/**"),
                    format!("- /map/mode{j}/heat/**"),
                    format!("- /map/mode{j}/info"),
                ]);
            let heat = Spatial2DView::new(format!("{name}: heat map (θx right, θy up)"))
                .with_origin(format!("/map/mode{j}/heat"));
            let info = TextDocumentView::new(format!("{name}: extremes and scales"))
                .with_origin(format!("/map/mode{j}/info"));
            Horizontal::new([
                surface.into(),
                Vertical::new([heat.into(), info.into()])
                    .with_row_shares([3.0, 2.0])
                    .into(),
            ])
            .with_column_shares([3.0, 2.0])
            .with_name(name.clone())
            .into()
        })
        .collect();
    let root = Vertical::new([
        Tabs::new(tabs).into(),
        TextDocumentView::new("summary")
            .with_origin("/map/summary")
            .into(),
    ])
    .with_row_shares([3.0, 1.3]);
    send_static_blueprint(rec, Blueprint::new(root))
}

/// Width and height of a sweep's plot box in 2D scene units (the viewer keeps the aspect).
pub const SWEEP_BOX: (f64, f64) = (160.0, 100.0);

/// Design sweeps: each figure a line plot in its own tab (true x axis, log if asked, the
/// nominal design marked, a legend) beside a table of its numbers. Sends the blueprint.
/// The caller flushes.
pub fn record_sweep(rec: &RecordingStream, figs: &[SweepFigure]) -> anyhow::Result<()> {
    record_line_plots(rec, "sweep", figs)
}

/// Line plots drawn as a sweep's are, under `{prefix}/fig{k}` (a tab each): for any x-y
/// data with a true x axis, such as an FRF's magnitude against frequency.
pub fn record_line_plots(
    rec: &RecordingStream,
    prefix: &str,
    figs: &[SweepFigure],
) -> anyhow::Result<()> {
    for fig in figs {
        fig.validate()?;
    }
    send_sweep_blueprint(rec, prefix, figs)?;
    for (k, fig) in figs.iter().enumerate() {
        draw_line_figure(rec, &format!("{prefix}/fig{}", k + 1), fig)?;
    }
    Ok(())
}

/// Line figures laid out as a test engineer reads them: `tabs` names each tab and its columns
/// of figures (indices into `figs`), stacked top to bottom (magnitude above phase, the axes
/// side by side); a last tab `numbers` holds every figure's table.
pub fn record_figure_grid(
    rec: &RecordingStream,
    prefix: &str,
    figs: &[SweepFigure],
    tabs: &[(&str, Vec<Vec<usize>>)],
) -> anyhow::Result<()> {
    use rerun::blueprint::{
        Blueprint, ContainerLike, Horizontal, Spatial2DView, Tabs, TextDocumentView, Vertical,
    };
    for fig in figs {
        fig.validate()?;
    }
    let mut containers: Vec<ContainerLike> = tabs
        .iter()
        .map(|(name, columns)| {
            Horizontal::new(columns.iter().map(|column| -> ContainerLike {
                Vertical::new(column.iter().map(|&k| -> ContainerLike {
                    Spatial2DView::new(figs[k].title.clone())
                        .with_origin(format!("/{prefix}/fig{}/plot", k + 1))
                        .into()
                }))
                .into()
            }))
            .with_name(*name)
            .into()
        })
        .collect();
    containers.push(
        Tabs::new((0..figs.len()).map(|k| -> ContainerLike {
            TextDocumentView::new(figs[k].title.clone())
                .with_origin(format!("/{prefix}/fig{}/table", k + 1))
                .into()
        }))
        .with_name("numbers")
        .into(),
    );
    send_static_blueprint(rec, Blueprint::new(Tabs::new(containers)))?;
    for (k, fig) in figs.iter().enumerate() {
        draw_line_figure(rec, &format!("{prefix}/fig{}", k + 1), fig)?;
    }
    Ok(())
}

/// One line figure under `base`: its plot (frame, grid, ticks, labels, series, legend) at
/// `base/plot` and its numbers as markdown at `base/table`.
fn draw_line_figure(rec: &RecordingStream, base: &str, fig: &SweepFigure) -> anyhow::Result<()> {
    let (bw, bh) = SWEEP_BOX;
    {
        let plot = format!("{base}/plot");
        let ((x_lo, x_hi), (y_lo, y_hi)) = fig.ranges();
        // Scene coordinates: x to the right, and y up (the 2D view's y points down).
        let sx = |x: f64| -> f32 {
            let u = if fig.log_x {
                (x.ln() - x_lo.ln()) / (x_hi.ln() - x_lo.ln())
            } else {
                (x - x_lo) / (x_hi - x_lo)
            };
            (u * bw) as f32
        };
        let sy = |y: f64| -> f32 { (-(y - y_lo) / (y_hi - y_lo) * bh) as f32 };
        let (w, hh) = (bw as f32, -bh as f32);

        rec.log_static(
            format!("{plot}/frame"),
            &rerun::LineStrips2D::new([vec![[0.0, 0.0], [w, 0.0], [w, hh], [0.0, hh], [0.0, 0.0]]])
                .with_radii([Radius::new_ui_points(1.0)])
                .with_colors([INK])
                .with_draw_order(5.0),
        )?;
        let xt = if fig.log_x {
            log_ticks(x_lo, x_hi)
        } else {
            nice_ticks(x_lo, x_hi, 8)
        };
        let yt = nice_ticks(y_lo, y_hi, 6);
        let mut grid: Vec<Vec<[f32; 2]>> = xt
            .iter()
            .map(|&x| vec![[sx(x), 0.0], [sx(x), hh]])
            .collect();
        grid.extend(yt.iter().map(|&y| vec![[0.0, sy(y)], [w, sy(y)]]));
        rec.log_static(
            format!("{plot}/grid"),
            &rerun::LineStrips2D::new(grid)
                .with_radii([Radius::new_ui_points(0.5)])
                // Opaque light grey: the viewer draws 2D lines without blending.
                .with_colors([[215, 215, 215]])
                .with_draw_order(1.0),
        )?;
        let xdec = if fig.log_x { 0 } else { tick_decimals(&xt) };
        rec.log_static(
            format!("{plot}/x_ticks"),
            &rerun::Points2D::new(xt.iter().map(|&x| [sx(x), 0.05 * bh as f32]))
                .with_radii([Radius::new_ui_points(0.5)])
                .with_colors([INK])
                .with_labels(xt.iter().map(|&x| {
                    if fig.log_x {
                        format!("{}", (x * 1e6).round() / 1e6)
                    } else {
                        minus(format!("{x:.xdec$}"))
                    }
                })),
        )?;
        let ydec = tick_decimals(&yt);
        rec.log_static(
            format!("{plot}/y_ticks"),
            // Raised by half a label: the viewer sets a label just below its point.
            &rerun::Points2D::new(
                yt.iter()
                    .map(|&y| [-0.05 * bw as f32, sy(y) - 0.025 * bh as f32]),
            )
            .with_radii([Radius::new_ui_points(0.5)])
            .with_colors([INK])
            .with_labels(yt.iter().map(|&y| minus(format!("{y:.ydec$}")))),
        )?;
        rec.log_static(
            format!("{plot}/axis_labels"),
            &rerun::Points2D::new([
                [w / 2.0, 0.13 * bh as f32],
                [-0.14 * bw as f32, hh / 2.0],
                [w / 2.0, hh - 0.08 * bh as f32],
            ])
            .with_radii([Radius::new_ui_points(0.5)])
            .with_colors([INK])
            .with_labels([
                fig.x_label.clone(),
                fig.y_label.clone(),
                fig.title.clone(),
            ]),
        )?;
        if let Some(r) = fig.reference_x {
            rec.log_static(
                format!("{plot}/reference"),
                &rerun::LineStrips2D::new([vec![[sx(r), 0.0], [sx(r), hh]]])
                    .with_radii([Radius::new_ui_points(1.2)])
                    .with_colors([[90, 90, 90]])
                    .with_draw_order(8.0),
            )?;
            rec.log_static(
                format!("{plot}/reference/label"),
                &rerun::Points2D::new([[sx(r), hh + 0.02 * bh as f32]])
                    .with_radii([Radius::new_ui_points(0.5)])
                    .with_colors([[90, 90, 90]])
                    .with_labels([format!("nominal {}", (r * 1e6).round() / 1e6)])
                    .with_draw_order(8.0),
            )?;
        }
        for (s_k, s) in fig.series.iter().enumerate() {
            let c = series_colour(s_k);
            let runs = s.runs();
            let strips: Vec<Vec<[f32; 2]>> = runs
                .iter()
                .map(|r| r.iter().map(|&(x, y)| [sx(x), sy(y)]).collect())
                .collect();
            let spath = format!("{plot}/series{}", s_k + 1);
            rec.log_static(
                spath.clone(),
                &rerun::LineStrips2D::new(strips)
                    .with_radii([Radius::new_ui_points(1.5)])
                    .with_colors([c])
                    .with_draw_order(10.0),
            )?;
            let pts: Vec<(f64, f64)> = runs.into_iter().flatten().collect();
            rec.log_static(
                format!("{spath}/markers"),
                &rerun::Points2D::new(pts.iter().map(|&(x, y)| [sx(x), sy(y)]))
                    .with_radii([Radius::new_ui_points(4.0)])
                    .with_colors([c])
                    .with_labels(
                        pts.iter()
                            .map(|(x, y)| format!("{}: x = {x}, y = {y:.3}", s.name)),
                    )
                    .with_show_labels(false)
                    .with_draw_order(11.0),
            )?;
        }
        // The legend: a short line and a labelled dot per series, in the emptiest corner.
        let corner = fig.legend_corner();
        let rows = fig.series.len() as f64;
        let (lx, ly0) = match corner {
            Corner::UpperLeft => (0.0, 0.92),
            Corner::UpperRight => (0.85, 0.92),
            Corner::LowerLeft => (0.0, 0.04 + 0.08 * rows),
            Corner::LowerRight => (0.85, 0.04 + 0.08 * rows),
        };
        let lx = lx as f32;
        let legend_y = |s_k: usize| (-(ly0 - 0.08 * s_k as f64) * bh) as f32;
        rec.log_static(
            format!("{plot}/legend"),
            &rerun::LineStrips2D::new((0..fig.series.len()).map(|s_k| {
                vec![
                    [(lx + 0.03) * w, legend_y(s_k)],
                    [(lx + 0.12) * w, legend_y(s_k)],
                ]
            }))
            .with_radii([Radius::new_ui_points(1.5)])
            .with_colors((0..fig.series.len()).map(series_colour))
            .with_draw_order(12.0),
        )?;
        rec.log_static(
            format!("{plot}/legend/names"),
            &rerun::Points2D::new(
                (0..fig.series.len()).map(|s_k| [(lx + 0.075) * w, legend_y(s_k)]),
            )
            .with_radii([Radius::new_ui_points(4.0)])
            .with_colors((0..fig.series.len()).map(series_colour))
            .with_labels(fig.series.iter().map(|s| s.name.clone()))
            .with_draw_order(13.0),
        )?;

        // The numbers.
        let mut table = format!(
            "## {}\n\n{} against {}{}.\n\n",
            fig.title,
            fig.y_label,
            fig.x_label,
            if fig.log_x { " (log axis)" } else { "" }
        );
        if let Some(r) = fig.reference_x {
            table.push_str(&format!("Nominal design at {r}.\n\n"));
        }
        for s in &fig.series {
            table.push_str(&format!(
                "### {}\n\n| {} | {} |\n|---|---|\n",
                s.name,
                cell(&fig.x_label),
                cell(&fig.y_label)
            ));
            // x to six decimals, as the ticks (a log-spaced lambda is not printed as
            // 0.10000000000000002).
            for (x, y) in s.x.iter().zip(&s.y) {
                table.push_str(&format!("| {} | {y:.3} |\n", (x * 1e6).round() / 1e6));
            }
            table.push('\n');
        }
        rec.log_static(
            format!("{base}/table"),
            &rerun::TextDocument::from_markdown(table),
        )?;
    }
    Ok(())
}

fn send_sweep_blueprint(
    rec: &RecordingStream,
    prefix: &str,
    figs: &[SweepFigure],
) -> anyhow::Result<()> {
    use rerun::blueprint::{
        Blueprint, ContainerLike, Horizontal, Spatial2DView, Tabs, TextDocumentView,
    };
    let tabs: Vec<ContainerLike> = figs
        .iter()
        .enumerate()
        .map(|(k, fig)| {
            let base = format!("/{prefix}/fig{}", k + 1);
            Horizontal::new([
                Spatial2DView::new(fig.title.clone())
                    .with_origin(format!("{base}/plot"))
                    .into(),
                TextDocumentView::new("numbers")
                    .with_origin(format!("{base}/table"))
                    .into(),
            ])
            .with_column_shares([3.0, 1.0])
            .with_name(fig.title.clone())
            .into()
        })
        .collect();
    send_static_blueprint(rec, Blueprint::new(Tabs::new(tabs)))
}

/// Send a layout for static data: the side and time panels collapsed (nothing plays).
fn send_static_blueprint(
    rec: &RecordingStream,
    blueprint: rerun::blueprint::Blueprint,
) -> anyhow::Result<()> {
    use rerun::blueprint::{
        BlueprintActivation, BlueprintPanel, SelectionPanel, TimePanel, components::PanelState,
    };
    blueprint
        .with_blueprint_panel(BlueprintPanel::from_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::from_state(PanelState::Collapsed))
        .with_time_panel(TimePanel::new().with_state(PanelState::Collapsed))
        .send(
            rec,
            BlueprintActivation {
                make_active: true,
                make_default: true,
            },
        )?;
    Ok(())
}
