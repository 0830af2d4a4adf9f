//! The figures of an identification, as plain data: the stabilisation chart
//! ([`stabilisation_figure`], drawn by `maps::plot::stabilisation_png`) and the recording's
//! line figures ([`recording_figures`], laid out by `record::record_figure_grid`): per pose the
//! chart, then per reference the measured against the synthesised FRFs (dB magnitude above
//! phase, one column a response), then the shapes.
//!
//! Both FRFs are receptances, m/N, at the records' s (with a window: s = 1 / tau + i w, the
//! data as measured and the LSFD model of them), over the band; dB is re 1 m/N; phases in
//! degrees, time dependence e^{i w t}.

use std::path::{Path, PathBuf};

use covalid_numerics::identification::PoleStatus;

use super::PoseIdentification;
use crate::{
    calibration::frf_ids,
    maps::{
        figures::{SweepFigure, SweepSeries},
        plot::{PoleMark, StabilisationFigure},
    },
};

/// The chart of pose `k` (0-based) of `n`: `base` itself for one pose, else
/// `NAME-pose<k+1>.EXT` beside it.
pub fn chart_path(base: &Path, k: usize, n: usize) -> PathBuf {
    if n == 1 {
        return base.to_path_buf();
    }
    let stem = base
        .file_stem()
        .map_or("chart".into(), |s| s.to_string_lossy().into_owned());
    let ext = base
        .extension()
        .map_or("png".into(), |s| s.to_string_lossy().into_owned());
    base.with_file_name(format!("{stem}-pose{}.{ext}", k + 1))
}

fn mark(s: PoleStatus) -> PoleMark {
    match s {
        PoleStatus::Stable => PoleMark::Stable,
        PoleStatus::FrequencyDamping => PoleMark::FrequencyDamping,
        PoleStatus::FrequencyVector => PoleMark::FrequencyVector,
        PoleStatus::Frequency => PoleMark::Frequency,
        PoleStatus::New => PoleMark::New,
    }
}

/// The band's line indices of `p`.
fn band_lines(p: &PoseIdentification) -> Vec<usize> {
    let (lo, hi) = p.band_hz;
    p.frfs
        .receptance
        .freqs_hz
        .iter()
        .enumerate()
        .filter(|(_, f)| **f >= lo && **f <= hi)
        .map(|(k, _)| k)
        .collect()
}

/// The stabilisation chart of one pose; `title` names the files.
pub fn stabilisation_figure(
    p: &PoseIdentification,
    title: &str,
    max_order: usize,
) -> StabilisationFigure {
    let set = &p.frfs.receptance;
    let summed = band_lines(p)
        .into_iter()
        .map(|k| {
            let s: f64 = (0..set.outputs)
                .flat_map(|o| (0..set.inputs).map(move |i| (o, i)))
                .map(|(o, i)| set.data[set.index(k, o, i)].norm())
                .sum();
            (set.freqs_hz[k], s)
        })
        .collect();
    StabilisationFigure {
        title: format!(
            "{title}: stabilisation at {} ({} x {} FRFs, {} lines)",
            frf_ids::pose_line(&p.frfs.pose),
            set.outputs,
            set.inputs,
            p.band_lines
        ),
        band_hz: p.band_hz,
        max_order,
        poles: p
            .id
            .diagram
            .poles
            .iter()
            .map(|q| (q.freq_hz, q.order, mark(q.status)))
            .collect(),
        summed,
        summed_unit: "m/N".into(),
        modes: p
            .id
            .modes
            .iter()
            .enumerate()
            .map(|(k, m)| {
                (
                    m.selection.pole.freq_hz,
                    format!("{} {:.2} Hz", k + 1, m.freq_hz),
                )
            })
            .collect(),
    }
}

/// The recording's tabs: each its name and its columns of figures (indices), top to bottom.
pub type Tabs = Vec<(String, Vec<Vec<usize>>)>;

/// A series of isolated markers (each point its own run: a NaN between them).
fn markers(name: &str, points: impl Iterator<Item = (f64, f64)>) -> SweepSeries {
    let (mut x, mut y) = (Vec::new(), Vec::new());
    for (a, b) in points {
        x.extend([a, a]);
        y.extend([b, f64::NAN]);
    }
    SweepSeries {
        name: name.into(),
        x,
        y,
    }
}

/// The recording's figures and tabs for `poses` (module notes).
pub fn recording_figures(
    poses: &[PoseIdentification],
    max_order: usize,
) -> (Vec<SweepFigure>, Tabs) {
    let mut figs: Vec<SweepFigure> = Vec::new();
    let mut tabs: Tabs = Vec::new();
    let several = poses.len() > 1;
    for (pk, p) in poses.iter().enumerate() {
        let tag = if several {
            format!("pose {} ", pk + 1)
        } else {
            String::new()
        };
        let pose = frf_ids::pose_line(&p.frfs.pose);
        let set = &p.frfs.receptance;
        let lines = band_lines(p);
        let freqs: Vec<f64> = lines.iter().map(|&k| set.freqs_hz[k]).collect();
        // The chart: the summed magnitude scaled onto the order axis (log), behind the poles.
        let summed: Vec<f64> = lines
            .iter()
            .map(|&k| {
                (0..set.outputs * set.inputs)
                    .map(|oi| set.data[set.index(k, oi / set.inputs, oi % set.inputs)].norm())
                    .sum::<f64>()
            })
            .collect();
        let logs: Vec<f64> = summed
            .iter()
            .map(|s| s.max(f64::MIN_POSITIVE).log10())
            .collect();
        let (lo, hi) = logs
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        let scale = |x: f64| {
            if hi > lo {
                max_order as f64 * (x - lo) / (hi - lo)
            } else {
                0.5 * max_order as f64
            }
        };
        let d = &p.id.diagram;
        let by = |m: PoleStatus| d.poles.iter().filter(move |q| q.status == m);
        let mut series = vec![SweepSeries {
            name: format!(
                "summed |H| (log: {:.1e} to {:.1e} m/N over the order axis)",
                10f64.powf(lo),
                10f64.powf(hi)
            ),
            x: freqs.clone(),
            y: logs.iter().map(|&x| scale(x)).collect(),
        }];
        for (status, name) in [
            (PoleStatus::Stable, "s: stable"),
            (PoleStatus::FrequencyDamping, "d: frequency and damping"),
            (PoleStatus::FrequencyVector, "v: frequency and vector"),
            (PoleStatus::Frequency, "f: frequency only"),
            (PoleStatus::New, "o: new"),
        ] {
            series.push(markers(
                name,
                by(status).map(|q| (q.freq_hz, q.order as f64)),
            ));
        }
        let (mut mx, mut my) = (Vec::new(), Vec::new());
        for m in &p.id.modes {
            let f = m.selection.pole.freq_hz;
            mx.extend([f, f, f]);
            my.extend([0.0, max_order as f64, f64::NAN]);
        }
        series.push(SweepSeries {
            name: "identified modes".into(),
            x: mx,
            y: my,
        });
        let chart = figs.len();
        figs.push(SweepFigure {
            title: format!("{tag}stabilisation at {pose}"),
            x_label: "frequency (Hz)".into(),
            y_label: "model order".into(),
            log_x: false,
            series,
            reference_x: None,
        });
        tabs.push((format!("{tag}stabilisation"), vec![vec![chart]]));
        // Measured against synthesised, one tab a reference.
        let model = p.id.model.synthesise(&freqs);
        for (i, input) in p.frfs.inputs.iter().enumerate() {
            let mut columns = Vec::new();
            for (o, output) in p.frfs.outputs.iter().enumerate() {
                let measured: Vec<_> = lines
                    .iter()
                    .map(|&k| set.data[set.index(k, o, i)])
                    .collect();
                let synth: Vec<_> = match &model {
                    Ok(m) => (0..freqs.len()).map(|k| m.data[m.index(k, o, i)]).collect(),
                    Err(_) => Vec::new(),
                };
                let db = |v: &[nalgebra::Complex<f64>]| -> Vec<f64> {
                    v.iter()
                        .map(|h| 20.0 * h.norm().max(1e-300).log10())
                        .collect()
                };
                let deg = |v: &[nalgebra::Complex<f64>]| -> Vec<f64> {
                    v.iter().map(|h| h.arg().to_degrees()).collect()
                };
                let name = format!("H {} / {}", output.name(), input.name());
                let mut mag = vec![SweepSeries {
                    name: "measured".into(),
                    x: freqs.clone(),
                    y: db(&measured),
                }];
                let mut phase = vec![SweepSeries {
                    name: "measured".into(),
                    x: freqs.clone(),
                    y: deg(&measured),
                }];
                if !synth.is_empty() {
                    mag.push(SweepSeries {
                        name: "identified model".into(),
                        x: freqs.clone(),
                        y: db(&synth),
                    });
                    phase.push(SweepSeries {
                        name: "identified model".into(),
                        x: freqs.clone(),
                        y: deg(&synth),
                    });
                }
                let k = figs.len();
                figs.push(SweepFigure {
                    title: format!("{tag}|{name}|, dB re 1 m/N"),
                    x_label: "frequency (Hz)".into(),
                    y_label: "dB re 1 m/N".into(),
                    log_x: false,
                    series: mag,
                    reference_x: None,
                });
                figs.push(SweepFigure {
                    title: format!("{tag}phase of {name}, deg"),
                    x_label: "frequency (Hz)".into(),
                    y_label: "phase (deg, e^(i w t))".into(),
                    log_x: false,
                    series: phase,
                    reference_x: None,
                });
                columns.push(vec![k, k + 1]);
            }
            tabs.push((format!("{tag}FRFs, reference {}", input.name()), columns));
        }
    }
    // The shapes: one figure a pose, the real shape of each mode against the response.
    let mut columns = Vec::new();
    for (pk, p) in poses.iter().enumerate() {
        if p.id.modes.is_empty() {
            continue;
        }
        let x: Vec<f64> = (1..=p.frfs.outputs.len()).map(|k| k as f64).collect();
        let series =
            p.id.modes
                .iter()
                .enumerate()
                .map(|(k, m)| SweepSeries {
                    name: format!("mode {} {:.3} Hz", k + 1, m.freq_hz),
                    x: x.clone(),
                    y: m.shape.real.clone(),
                })
                .collect();
        columns.push(vec![figs.len()]);
        figs.push(SweepFigure {
            title: format!(
                "shapes at {} (real, largest +1) against the response: {}",
                frf_ids::pose_line(&p.frfs.pose),
                p.frfs
                    .outputs
                    .iter()
                    .enumerate()
                    .map(|(k, d)| format!("{} = {}", k + 1, d.name()))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            x_label: format!("response (1 to {})", p.frfs.outputs.len()),
            y_label: "real shape".into(),
            log_x: false,
            series,
            reference_x: None,
        });
        let _ = pk;
    }
    if !columns.is_empty() {
        tabs.push(("shapes".into(), columns));
    }
    (figs, tabs)
}
