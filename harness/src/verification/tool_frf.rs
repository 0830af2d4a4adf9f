//! The tool point's frequency response at one pose (`covalid frf`), from the FE model (direct
//! solution, the reference; complex-mode superposition, the fast path) and from the twin (its
//! own linearised receptance; a virtual hammer test in rapier): the report, its figures and its
//! table.
//!
//! Conventions, named in every output: inputs and outputs along the tool frame's x, y, z
//! (the platform's u, v, w axes; base coordinates in `tool_frame_base`), time dependence
//! e^{i w t}, receptance in m/N (mobility m/(s N) = i w H, accelerance m/(s^2 N) = -w^2 H).

use anyhow::anyhow;
use covalid_model::{
    assemble,
    frf::{self, C64, ComplexModes},
};
use nalgebra::{Matrix3, Vector3};

use crate::{
    calibration::virtual_frf,
    failure::Failure,
    report::frf::{Complex, Form, FrfReport, HammerReport, Peak, Source},
    scenario::{self, PoseSpec},
    twin::{linear::linearize, response},
    verification::pose as verify,
};

/// What to compute (the flags of `covalid frf`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrfSpec {
    /// The band, Hz (None: half the first mode to 1.25 times the scenario's last compared
    /// mode).
    pub band: Option<(f64, f64)>,
    /// Lines, evenly spaced over the band including both ends (>= 2).
    pub lines: usize,
    pub form: Form,
    /// The twin's linear receptance and the rapier hammer test too.
    pub twin: bool,
}

/// The FRF report of `scenario` at `pose` (see the module's doc).
pub fn report(
    args: &FrfSpec,
    scenario: &scenario::Scenario,
    pose: PoseSpec,
) -> Result<FrfReport, Failure> {
    let model_pose = pose.to_pose();
    let assembly = assemble(&scenario.params, &model_pose).map_err(Failure::input)?;
    if assembly.damping.iter().all(|&c| c == 0.0) {
        return Err(Failure::input(anyhow!(
            "scenario {}: no damping anywhere (C = 0), so the FRF is infinite at every mode: \
             give the joints' components dampers (x_n_s_per_m, ..., or damping_ratio with \
             damping_at_hz) or the bodies [limb.body_damping] (docs/machine-spec.md §7)",
            scenario.name
        )));
    }
    // The mesh resolves a mode when a mesh twice as fine moves it by under 1 %.
    let count = 3 * scenario.tolerances.modes.max(6);
    let (resolved_up_to_hz, coarse_hz) = crate::machining::stability::resolved_up_to_hz(
        &scenario.params,
        &model_pose,
        &assembly,
        count,
    )
    .map_err(Failure::internal)?;
    let f_top = coarse_hz[scenario.tolerances.modes.min(count) - 1];
    let (lo, hi) = args.band.unwrap_or((0.5 * coarse_hz[0], 1.25 * f_top));
    if hi > resolved_up_to_hz {
        return Err(Failure::input(anyhow!(
            "--band = {lo},{hi} is not allowed: its top lies above {resolved_up_to_hz:.1} Hz, \
             the highest mode this mesh resolves (within 1 % of a mesh twice as fine); lower \
             the band or raise model.elements_per_limb"
        )));
    }
    let n = args.lines;
    let lines: Vec<f64> = (0..n)
        .map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64)
        .collect();
    let rotation = assembly.geometry.rotation;
    let tool = scenario.params.machine.platform.tool_point_m;
    let lever = frf::tool_lever_base_m(&assembly, &tool);
    let s_line = frf::on_lines(&lines);
    let direct = frf::direct(&assembly, &lever, &rotation, &lines);
    let modes = ComplexModes::solve(&assembly, frf::DEFAULT_KEPT).map_err(Failure::internal)?;
    let modal = modes
        .receptance(&assembly, &lever, &rotation, &lines)
        .map_err(Failure::internal)?;
    let source = |method: String, h: &[Matrix3<C64>], s: &[C64]| {
        build_source(method, h, s, &lines, args.form, None)
    };
    let mut twin_source = None;
    let mut twin_frac = None;
    let mut hammer = None;
    if args.twin {
        let (lumped, _) = verify::twin_modes(scenario, &pose).map_err(Failure::input)?;
        let linear = linearize(&lumped);
        // The tool point in the twin's own geometry.
        let (point, axes) = virtual_frf::tool_point(scenario, &lumped);
        let h_twin = response::receptance(&linear, &lumped, &point, &axes, &s_line);
        twin_frac = Some(diagonal_frac(&h_twin, &direct));
        twin_source = Some(source(
            format!(
                "the twin's linearised lumped model at {} segments a limb, its own receptance \
                 (nalgebra LU of the reduced dynamic stiffness)",
                scenario.twin.segments_per_limb
            ),
            &h_twin,
            &s_line,
        ));
        let twin_hz = virtual_frf::twin_frequencies_hz(&lumped, scenario.tolerances.modes)
            .map_err(Failure::internal)?;
        let test = virtual_frf::tool_point_hammer(scenario, &lumped, &twin_hz, &lines)
            .map_err(Failure::input)?;
        let s_window: Vec<C64> = lines
            .iter()
            .map(|&f| response::s_of(f, Some(test.tau_s)))
            .collect();
        let fe_window = frf::direct_at(&assembly, &lever, &rotation, &s_window);
        hammer = Some(HammerReport {
            window_tau_s: test.tau_s,
            record_s: test.record_s,
            sample_interval_s: test.sample_s,
            impulse_n_s: test.impulse_n_s,
            frac_xx_yy_zz: diagonal_frac(&test.h, &fe_window),
            twin_hammer: build_source(
                "rapier twin struck at the tool point along x, y, z in turn: H1 = V / (s J) \
                 with one average, exponential window (windowed)"
                    .into(),
                &test.h,
                &s_window,
                &lines,
                args.form,
                Some(test.tau_s),
            ),
            fe_at_window: build_source(
                "FE direct solution at the window's s = 1 / tau + i w (windowed)".into(),
                &fe_window,
                &s_window,
                &lines,
                args.form,
                Some(test.tau_s),
            ),
        });
    }
    let p = lever * 1e3;
    Ok(FrfReport {
        schema_version: crate::report::SCHEMA_VERSION,
        scenario: scenario.name.clone(),
        covalid_version: env!("CARGO_PKG_VERSION"),
        machine: crate::report::MachineReport::of(scenario),
        pose,
        form: args.form,
        unit: args.form.unit(),
        convention: "h[line][out][in]: outputs and inputs along the tool frame's x, y, z \
                     (tool_frame_base); time dependence e^{i w t}; SI units",
        damping: crate::report::modes::damping_name(&assembly),
        frequencies_hz: lines.clone(),
        tool_point_base_mm: [p.x, p.y, p.z],
        tool_frame_base: [0, 1, 2].map(|c| {
            let v: Vector3<f64> = rotation.column(c).into_owned();
            [v.x, v.y, v.z]
        }),
        resolved_up_to_hz,
        direct: source(
            "FE direct solution of (K - w^2 M + i w C) at every line".into(),
            &direct,
            &s_line,
        ),
        modal: source(
            format!(
                "FE complex-mode superposition ({} of {} real modes kept{})",
                modes.kept,
                modes.total,
                if modes.kept == modes.total {
                    ": exact"
                } else {
                    ", with residual flexibility"
                }
            ),
            &modal,
            &s_line,
        ),
        twin: twin_source,
        twin_frac_xx_yy_zz: twin_frac,
        hammer,
    })
}

fn build_source(
    method: String,
    h: &[Matrix3<C64>],
    s: &[C64],
    lines: &[f64],
    form: Form,
    window_tau_s: Option<f64>,
) -> Source {
    let converted: Vec<Matrix3<C64>> = h
        .iter()
        .zip(s)
        .map(|(m, &s)| m.map(|v| form.of(v, s)))
        .collect();
    let mut peaks = Vec::new();
    for (d, name) in ["xx", "yy", "zz"].iter().enumerate() {
        let magnitude: Vec<f64> = converted.iter().map(|m| m[(d, d)].norm()).collect();
        for p in covalid_numerics::frf::peaks(lines, &magnitude, PEAK_PROMINENCE) {
            peaks.push(Peak {
                entry: (*name).into(),
                frequency_hz: p.frequency_hz,
                compliance: p.magnitude,
                // The window adds 1 / tau to the decay rate zeta w: remove it at the peak.
                damping_ratio: match window_tau_s {
                    None => p.damping_ratio,
                    Some(tau) => p
                        .damping_ratio
                        .map(|z| z - 1.0 / (2.0 * std::f64::consts::PI * p.frequency_hz * tau)),
                },
                windowed_damping_ratio: window_tau_s.and(p.damping_ratio),
            });
        }
    }
    Source {
        method,
        h: converted
            .iter()
            .map(|m| {
                [0, 1, 2].map(|i| {
                    [0, 1, 2].map(|j| Complex {
                        re: m[(i, j)].re,
                        im: m[(i, j)].im,
                    })
                })
            })
            .collect(),
        peaks,
    }
}

/// A peak must stand above its surroundings by this ratio of its height to count (a
/// resonance, not the ripple of a neighbour's skirt): 1.05.
const PEAK_PROMINENCE: f64 = 1.05;

/// FRAC of `a` against `b` for each diagonal entry.
fn diagonal_frac(a: &[Matrix3<C64>], b: &[Matrix3<C64>]) -> [f64; 3] {
    [0, 1, 2].map(|d| {
        let x: Vec<C64> = a.iter().map(|m| m[(d, d)]).collect();
        let y: Vec<C64> = b.iter().map(|m| m[(d, d)]).collect();
        covalid_numerics::frf::frac(&x, &y)
    })
}

/// The recording's line plots: per diagonal entry its magnitude (dB re 1 unit) and phase
/// against frequency and its Nyquist plot (in that order, three a diagonal entry), the FE model's direct solution and the twin's (the superposition
/// equals the direct solution to 1e-9, so it is left out of the recording).
pub fn line_plots(r: &FrfReport) -> Vec<crate::maps::figures::SweepFigure> {
    use crate::maps::figures::{SweepFigure, SweepSeries};
    let mut sources = vec![("FE direct", &r.direct)];
    if let Some(t) = &r.twin {
        sources.push(("twin (linear, N)", t));
    }
    let unit = r.unit;
    let mut figs = Vec::new();
    for (d, name) in ["xx", "yy", "zz"].iter().enumerate() {
        let values = |s: &Source| -> Vec<C64> {
            s.h.iter()
                .map(|m| C64::new(m[d][d].re, m[d][d].im))
                .collect()
        };
        let series = |f: &dyn Fn(C64) -> f64| -> Vec<SweepSeries> {
            sources
                .iter()
                .map(|(label, s)| SweepSeries {
                    name: (*label).into(),
                    x: r.frequencies_hz.clone(),
                    y: values(s).into_iter().map(f).collect(),
                })
                .collect()
        };
        figs.push(SweepFigure {
            title: format!("magnitude of H_{name} at the tool point"),
            x_label: "frequency (Hz)".into(),
            // No '|' in a label: the recording's number tables are markdown. Decibels, so
            // that the resonances below the main peak show (a linear axis hides them).
            y_label: format!("magnitude of H_{name} (dB re 1 {unit})"),
            log_x: false,
            series: series(&|h| 20.0 * h.norm().log10()),
            reference_x: None,
        });
        figs.push(SweepFigure {
            title: format!("phase of H_{name} (e^(i w t))"),
            x_label: "frequency (Hz)".into(),
            y_label: "phase (deg)".into(),
            log_x: false,
            series: series(&|h| h.arg().to_degrees()),
            reference_x: None,
        });
        figs.push(SweepFigure {
            title: format!("Nyquist H_{name}"),
            x_label: format!("Re H_{name} ({unit} x 1e6)"),
            y_label: format!("Im H_{name} ({unit} x 1e6)"),
            log_x: false,
            series: sources
                .iter()
                .map(|(label, s)| {
                    let v = values(s);
                    SweepSeries {
                        name: (*label).into(),
                        x: v.iter().map(|h| h.re * 1e6).collect(),
                        y: v.iter().map(|h| h.im * 1e6).collect(),
                    }
                })
                .collect(),
            reference_x: None,
        });
    }
    figs
}

/// The figure of a report: the direct solution, the superposition and the twin's receptance.
pub fn figure(r: &FrfReport) -> crate::maps::plot::FrfFigure {
    let series = |name: &str, s: &Source| crate::maps::plot::FrfSeries {
        name: name.into(),
        entries: [0, 1, 2].map(|d| {
            s.h.iter()
                .map(|m| C64::new(m[d][d].re, m[d][d].im))
                .collect()
        }),
    };
    let mut all = vec![series("FE direct", &r.direct), series("FE modal", &r.modal)];
    if let Some(t) = &r.twin {
        all.push(series("twin (linear, N)", t));
    }
    crate::maps::plot::FrfFigure {
        title: format!(
            "{}: tool point at psi {} deg, theta {} deg, z {} mm",
            r.scenario, r.pose.psi_deg, r.pose.theta_deg, r.pose.z_mm
        ),
        quantity: format!(
            "{}, {}",
            match r.form {
                Form::Receptance => "receptance",
                Form::Mobility => "mobility",
                Form::Accelerance => "accelerance",
            },
            r.unit
        ),
        lines: r.frequencies_hz.clone(),
        series: all,
    }
}

/// The table for people.
pub fn table(r: &FrfReport) -> String {
    let mut text = String::new();
    macro_rules! out {
        () => { text.push('\n') };
        ($($t:tt)*) => {{ text.push_str(&format!($($t)*)); text.push('\n'); }};
    }
    out!(
        "{}: psi {} deg, theta {} deg, z {} mm; tool point {:.1}, {:.1}, {:.1} mm from A (base \
         frame); {} in {}, {} lines {:.2} to {:.2} Hz",
        r.scenario,
        r.pose.psi_deg,
        r.pose.theta_deg,
        r.pose.z_mm,
        r.tool_point_base_mm[0],
        r.tool_point_base_mm[1],
        r.tool_point_base_mm[2],
        match r.form {
            Form::Receptance => "receptance",
            Form::Mobility => "mobility",
            Form::Accelerance => "accelerance",
        },
        r.unit,
        r.frequencies_hz.len(),
        r.frequencies_hz[0],
        r.frequencies_hz[r.frequencies_hz.len() - 1],
    );
    out!(
        "axes: the tool frame's x, y, z (the platform's u, v, w); damping: {}",
        r.damping
    );
    out!();
    out!(
        "{:<7} {:>5} {:>11} {:>13} {:>8}",
        "source",
        "entry",
        "peak Hz",
        format!("|H| {}", r.unit),
        "zeta %"
    );
    let mut sources = vec![("direct", &r.direct), ("modal", &r.modal)];
    if let Some(t) = &r.twin {
        sources.push(("twin", t));
    }
    if let Some(h) = &r.hammer {
        sources.push(("hammer*", &h.twin_hammer));
        sources.push(("FE@s*", &h.fe_at_window));
    }
    let percent = |z: Option<f64>| z.map_or("-".into(), |z| format!("{:.3}", 100.0 * z));
    for (name, s) in sources {
        for p in &s.peaks {
            out!(
                "{:<7} {:>5} {:>11.3} {:>13.4e} {:>8}{}",
                name,
                p.entry,
                p.frequency_hz,
                p.compliance,
                percent(p.damping_ratio),
                p.windowed_damping_ratio.map_or(String::new(), |z| format!(
                    "  (windowed {})",
                    percent(Some(z))
                ))
            );
        }
    }
    if r.hammer.is_some() {
        out!(
            "* windowed by the hammer test's exp(-t / tau): peaks of H at s = 1 / tau + i w; their \
             zeta is the half-power reading less the window's 1 / (2 pi f tau)"
        );
    }
    out!();
    if let Some(f) = r.twin_frac_xx_yy_zz {
        out!(
            "FRAC twin (linear, N segments) vs FE direct: xx {:.5}, yy {:.5}, zz {:.5}",
            f[0],
            f[1],
            f[2]
        );
    }
    if let Some(h) = &r.hammer {
        out!(
            "FRAC rapier hammer test vs FE at the window's s: xx {:.5}, yy {:.5}, zz {:.5} \
             (exponential window tau {:.4} s, record {:.3} s, samples every {:.3e} s)",
            h.frac_xx_yy_zz[0],
            h.frac_xx_yy_zz[1],
            h.frac_xx_yy_zz[2],
            h.window_tau_s,
            h.record_s,
            h.sample_interval_s
        );
    }
    out!("peaks: local maxima of |H_ii|; zeta by the half-power bandwidth. --json for the FRFs.");
    text
}
