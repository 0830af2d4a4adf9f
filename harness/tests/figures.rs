//! The figures of `covalid map` and `covalid sweep` from synthetic data whose answer is known:
//! an analytic field over the work plane (f1 = 60 + theta^2/100 Hz, rising from the centre;
//! f2 = 75 + theta_x/10 Hz, rising to the right) with a block of unreachable points, and two
//! sweeps. The PNGs must decode at their stated size, put the field's colours where the field
//! says, grey out the unreachable cells and refuse to replace a file without `force`; the
//! recordings, read back through rerun's own reader, must hold the entities and a surface with
//! one vertex per reachable point. Everything goes to a temporary folder (set
//! `COVALID_FIGURES_DIR` to a folder to keep a copy for a look).

use std::path::Path;

use covalid::record::sdk as rerun;
use covalid::{
    maps::{
        figures::{MapFigure, MapFigurePoint, SweepFigure, SweepSeries, viridis},
        plot::{MAP_PLOT_PX, MAP_SIZE_PX, PlotError, SWEEP_SIZE_PX, map_png, sweep_png},
    },
    record::{record_map, record_sweep},
};
use re_chunk_store::{ChunkStore, ChunkStoreConfig};
use rerun::external::arrow::array::Array;

const N: usize = 21;
const T: f64 = 40.0;

/// The block of unreachable points: theta_x > 12 and theta_y < -12 deg (a corner of the disc).
fn unreachable(tx: f64, ty: f64) -> bool {
    tx > 12.0 && ty < -12.0
}

fn map_figure() -> MapFigure {
    let h = 2.0 * T / (N - 1) as f64;
    let mut points = Vec::new();
    for j in 0..N {
        for i in 0..N {
            let (tx, ty) = (-T + i as f64 * h, -T + j as f64 * h);
            let theta2 = tx * tx + ty * ty;
            if theta2.sqrt() > T + 1e-9 {
                continue;
            }
            let u = unreachable(tx, ty);
            points.push(MapFigurePoint {
                theta_x_deg: tx,
                theta_y_deg: ty,
                // Out-of-stroke points have no frequencies to give.
                values: if u {
                    vec![f64::NAN; 2]
                } else {
                    vec![60.0 + theta2 / 100.0, 75.0 + tx / 10.0]
                },
                unreachable: u,
            });
        }
    }
    MapFigure {
        scenario: "synthetic".into(),
        z_mm: 775.0,
        theta_max_deg: T,
        grid: N,
        points,
        modes: 2,
        quantity: "lowest 2 natural frequencies".into(),
        names: vec!["f1".into(), "f2".into()],
        unit: "Hz".into(),
        decimals: 2,
        exclude_unreachable: true,
    }
}

fn sweep_figures() -> Vec<SweepFigure> {
    let rb: Vec<f64> = (0..9).map(|k| 250.0 + 20.0 * k as f64).collect();
    let lambda: Vec<f64> = [0.1, 0.2, 0.3, 0.5, 0.7, 1.0, 1.5, 2.0, 3.0, 5.0].into();
    // Saturating stiffness curves, as Fig. 10 has them: f = f_inf lambda / (lambda + c).
    let sat = |f_inf: f64, c: f64| lambda.iter().map(|l| f_inf * l / (l + c)).collect();
    vec![
        SweepFigure {
            title: "f1min against the base radius r_b".into(),
            x_label: "r_b (mm)".into(),
            y_label: "f1min (Hz)".into(),
            log_x: false,
            series: vec![SweepSeries {
                name: "f1min".into(),
                y: rb.iter().map(|r| 48.0 + 0.012 * (r - 250.0)).collect(),
                x: rb,
            }],
            reference_x: Some(314.0),
        },
        SweepFigure {
            title: "f1min against the joint stiffness scale λ".into(),
            x_label: "λ".into(),
            y_label: "f1min (Hz)".into(),
            log_x: true,
            series: vec![
                SweepSeries {
                    name: "S joints".into(),
                    x: lambda.clone(),
                    y: sat(55.0, 0.15),
                },
                SweepSeries {
                    name: "R joints".into(),
                    x: lambda.clone(),
                    y: sat(53.0, 0.05),
                },
            ],
            reference_x: Some(1.0),
        },
    ]
}

fn keep(path: &Path) {
    if let Some(dir) = std::env::var_os("COVALID_FIGURES_DIR") {
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::copy(path, Path::new(&dir).join(path.file_name().unwrap())).unwrap();
    }
}

/// The pixel of a map PNG at (theta_x, theta_y) deg.
fn pixel_at(img: &image::RgbImage, fig: &MapFigure, tx: f64, ty: f64) -> [u8; 3] {
    let e = fig.theta_max_deg + fig.spacing_deg() / 2.0;
    let p = MAP_PLOT_PX;
    let x = p.left as f64 + (tx + e) / (2.0 * e) * p.width as f64;
    let y = p.top as f64 + (e - ty) / (2.0 * e) * p.height as f64;
    img.get_pixel(x.round() as u32, y.round() as u32).0
}

fn luminance(c: [u8; 3]) -> f64 {
    0.2126 * c[0] as f64 + 0.7152 * c[1] as f64 + 0.0722 * c[2] as f64
}

/// Every channel within `tol` levels.
fn near(a: [u8; 3], b: [u8; 3], tol: u8) -> bool {
    a.iter().zip(b).all(|(x, y)| x.abs_diff(y) <= tol)
}

#[test]
fn map_png_draws_the_field_where_it_is() {
    let dir = tempfile::tempdir().unwrap();
    let fig = map_figure();
    let f1 = dir.path().join("map-f1.png");
    let f2 = dir.path().join("map-f2.png");
    map_png(&fig, 0, &f1, false).unwrap();
    map_png(&fig, 1, &f2, false).unwrap();
    keep(&f1);
    keep(&f2);

    let img = image::open(&f1).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), MAP_SIZE_PX);
    // f1 range over the reachable points: 60 Hz at the centre to 76 Hz on the rim.
    let colour = |f: f64| viridis((f - 60.0) / 16.0);
    // Samples away from the centre's min marker, the rim's max markers and the cell edges.
    // The cells are filled with one opaque colour, so the pixel is the colour map's value;
    // 1 level allows for a rounding of the colour in the backend.
    for (tx, ty) in [(0.0, 8.0), (-16.0, 12.0), (32.0, 0.0), (0.0, -28.0)] {
        let f = 60.0 + (tx * tx + ty * ty) / 100.0;
        let got = pixel_at(&img, &fig, tx, ty);
        assert!(
            near(got, colour(f), 1),
            "at ({tx}, {ty}): {got:?}, expected {:?}",
            colour(f)
        );
    }
    // Rising from the centre: brighter out at theta = 32 deg than at 8 deg (by far more than
    // any rounding: viridis gains about 120 levels of luminance between the two).
    assert!(
        luminance(pixel_at(&img, &fig, 32.0, 0.0))
            > luminance(pixel_at(&img, &fig, 0.0, 8.0)) + 50.0
    );
    // Unreachable cells are grey (off the x in their middle), outside the disc is white.
    let grey = pixel_at(&img, &fig, 24.0 + 1.2, -24.0 + 1.2);
    assert!(near(grey, [222, 222, 222], 1), "{grey:?}");
    assert_eq!(pixel_at(&img, &fig, 38.0, 38.0), [255, 255, 255]);
    // The title is drawn (dark glyph pixels in the band above the plot).
    let dark = (0..MAP_SIZE_PX.0)
        .flat_map(|x| (10..40).map(move |y| (x, y)))
        .filter(|&(x, y)| luminance(img.get_pixel(x, y).0) < 100.0)
        .count();
    assert!(dark > 200, "{dark} dark pixels in the title band");

    // f2 rises to the right: the right edge brighter than the left (71.8 against 78.2 Hz of
    // a 71-79 Hz scale; viridis gains over 100 levels of luminance between them).
    let img2 = image::open(&f2).unwrap().to_rgb8();
    let (left, right) = (
        pixel_at(&img2, &fig, -32.0, 4.0),
        pixel_at(&img2, &fig, 32.0, 4.0),
    );
    assert!(
        luminance(right) > luminance(left) + 50.0,
        "{left:?} {right:?}"
    );
}

#[test]
fn plots_keep_existing_files_unless_forced() {
    let dir = tempfile::tempdir().unwrap();
    let fig = map_figure();
    let path = dir.path().join("mine.png");
    std::fs::write(&path, b"the user's file").unwrap();
    let err = map_png(&fig, 0, &path, false).unwrap_err();
    assert!(matches!(err, PlotError::WouldOverwrite(_)), "{err}");
    assert!(err.to_string().contains("--force"), "{err}");
    let sweep = &sweep_figures()[0];
    assert!(matches!(
        sweep_png(sweep, &path, false),
        Err(PlotError::WouldOverwrite(_))
    ));
    assert_eq!(std::fs::read(&path).unwrap(), b"the user's file");
    // With force the file is replaced by a PNG.
    sweep_png(sweep, &path, true).unwrap();
    assert!(image::open(&path).is_ok());

    // Bad input is an error naming the field, not a panic.
    let err = map_png(&fig, 2, &dir.path().join("m.png"), false).unwrap_err();
    assert!(err.to_string().starts_with("mode = 2"), "{err}");
    let mut bad = fig.clone();
    bad.points[3].values.pop();
    let err = map_png(&bad, 0, &dir.path().join("m.png"), false).unwrap_err();
    assert!(err.to_string().contains("points[3].values"), "{err}");
    let mut bad = sweep_figures()[1].clone();
    bad.series[0].x[0] = 0.0;
    let err = sweep_png(&bad, &dir.path().join("s.png"), false).unwrap_err();
    assert!(err.to_string().contains("series[0].x[0] = 0"), "{err}");
    assert!(!dir.path().join("m.png").exists() && !dir.path().join("s.png").exists());
}

#[test]
fn sweep_png_draws_every_series() {
    let dir = tempfile::tempdir().unwrap();
    for (k, fig) in sweep_figures().iter().enumerate() {
        let path = dir.path().join(format!("sweep{}.png", k + 1));
        sweep_png(fig, &path, false).unwrap();
        keep(&path);
        let img = image::open(&path).unwrap().to_rgb8();
        assert_eq!(img.dimensions(), SWEEP_SIZE_PX);
        // Each series' colour (Okabe-Ito blue, then vermillion) covers its line and markers:
        // at least a few hundred pixels at 2 px wide over most of the plot's width.
        for (s, c) in [[0u8, 114, 178], [213, 94, 0]]
            .iter()
            .enumerate()
            .take(fig.series.len())
        {
            let n = img.pixels().filter(|p| near(p.0, *c, 2)).count();
            assert!(n > 300, "figure {k}, series {s}: {n} pixels of {c:?}");
        }
    }
}

/// Per entity path of the recording's data store: rows, and the length of `component`'s
/// values where it is logged.
fn read_back(path: &Path, component: &rerun::ComponentDescriptor) -> Vec<(String, usize, usize)> {
    let mut file = std::fs::File::open(path).unwrap();
    let stores = ChunkStore::from_rrd_reader(&ChunkStoreConfig::ALL_DISABLED, &mut file).unwrap();
    let mut out = Vec::new();
    for (id, store) in &stores {
        if id.kind() != rerun::StoreKind::Recording {
            continue;
        }
        for chunk in store.iter_physical_chunks() {
            let values = chunk
                .raw_component_array(component.component)
                .map_or(0, |a| a.len());
            out.push((chunk.entity_path().to_string(), chunk.num_rows(), values));
        }
    }
    out
}

#[test]
fn recordings_hold_the_surfaces_and_the_sweeps() {
    let dir = tempfile::tempdir().unwrap();
    let fig = map_figure();
    let map_rrd = dir.path().join("map.rrd");
    let rec = rerun::RecordingStreamBuilder::new("covalid-test")
        .save(&map_rrd)
        .unwrap();
    record_map(&rec, &fig).unwrap();
    rec.flush_blocking().unwrap();
    drop(rec);
    keep(&map_rrd);

    let vertices = rerun::Mesh3D::descriptor_vertex_positions();
    let got = read_back(&map_rrd, &vertices);
    let has = |e: &str| got.iter().any(|g| g.0 == e);
    for e in [
        "/map/frame/boundary",
        "/map/summary",
        "/map/mode1/surface",
        "/map/mode1/heat",
        "/map/mode1/heat/extremes",
        "/map/mode1/unreachable",
        "/map/mode2/surface",
        "/map/mode2/info",
    ] {
        assert!(
            has(e),
            "{e} missing; have {:?}",
            got.iter().map(|g| &g.0).collect::<Vec<_>>()
        );
    }
    // One vertex a reachable point with a value, for each mode.
    let reachable = fig.points.iter().filter(|p| !p.unreachable).count();
    let unreachable = fig.points.len() - reachable;
    assert!(
        unreachable > 10 && reachable > 250,
        "{reachable} {unreachable}"
    );
    for mode in [1, 2] {
        let surface = format!("/map/mode{mode}/surface");
        let n: usize = got.iter().filter(|g| g.0 == surface).map(|g| g.2).sum();
        assert_eq!(n, reachable, "{surface}");
    }

    let sweep_rrd = dir.path().join("sweep.rrd");
    let rec = rerun::RecordingStreamBuilder::new("covalid-test")
        .save(&sweep_rrd)
        .unwrap();
    record_sweep(&rec, &sweep_figures()).unwrap();
    rec.flush_blocking().unwrap();
    drop(rec);
    keep(&sweep_rrd);
    let strips = rerun::LineStrips2D::descriptor_strips();
    let got = read_back(&sweep_rrd, &strips);
    let strip_count = |e: &str| -> usize { got.iter().filter(|g| g.0 == e).map(|g| g.2).sum() };
    for e in [
        "/sweep/fig1/plot/frame",
        "/sweep/fig1/plot/reference",
        "/sweep/fig2/plot/series2/markers",
        "/sweep/fig2/table",
    ] {
        assert!(got.iter().any(|g| g.0 == e), "{e} missing");
    }
    // Each series one unbroken line.
    assert_eq!(strip_count("/sweep/fig1/plot/series1"), 1);
    assert_eq!(strip_count("/sweep/fig2/plot/series2"), 1);
}
