//! Rerun recordings of both models, for inspection side by side in the viewer.
//!
//! Entity tree (metres, base frame):
//! - `mechanism/{base, joint_axes, limbs, rails, carriages, platform_joints, platform}`: the machine at its pose, limb
//!   bodies as boxes of their real outer section;
//! - `fe/modes/mode{j}/{limbs, platform}` on the `mode_phase` timeline: each FE mode shape as an
//!   animated deformation (one period in 24 steps, its magnification stated in
//!   `fe/modes/mode{j}/info`);
//! - `twin/bodies` on the `sim_time` timeline: every twin body's pose after the impulse (a
//!   small box in its principal frame), displacements and rotations magnified by the factor in
//!   `twin/info`;
//! - `twin/channels/...` on `sim_time`: the platform's and the limb tips' velocities;
//! - `twin/modal/mode{j}` on `sim_time`: the modal coordinate of the twin mode paired with FE
//!   mode j (the modal filter's output);
//! - `twin/spectrum/mode{j}` (its amplitude against frequency), with `fe_mode` and
//!   `picked_peak` marking the FE frequency and the paired peak;
//! - `verdict` (the table as markdown), `metadata/scenario` (the TOML) and
//!   `metadata/version`.

mod maps;
pub mod sdk;
mod updating;
pub use maps::{
    MAP_RELIEF, SWEEP_BOX, record_figure_grid, record_line_plots, record_map, record_sweep,
};
pub use updating::{correlate_markdown, record_correlation, record_update, update_markdown};

use std::path::{Path, PathBuf};

use anyhow::Context;
use covalid_model::{Analysis, Assembly};
use nalgebra::{Matrix3, Vector3};
use sdk as rerun;
use sdk::{RecordingStream, RecordingStreamBuilder};

use crate::{
    scenario::Scenario,
    signal::spectrum::{Window, spectra},
    verification::compare::Verdict,
    verification::pose::PoseValidation,
};

/// Where a recording goes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Sink {
    /// An .rrd file.
    File(PathBuf),
    /// A running viewer, by its gRPC URL (`None`: the default local viewer).
    Connect(Option<String>),
    /// Spawn a viewer (the `rerun` binary on PATH) and stream to it.
    Spawn,
}

/// Steps of the mode-shape animation per period.
pub const MODE_PHASES: usize = 24;
/// Largest displacement a mode shape is drawn with, m.
pub const MODE_SHAPE_AMPLITUDE_M: f64 = 0.1;
/// Largest displacement the twin's motion is drawn with, m.
pub const TWIN_MOTION_AMPLITUDE_M: f64 = 0.05;
/// Frames of the twin's motion per impulse test (the samples are decimated to about this).
pub const TWIN_FRAMES: usize = 160;

/// Open a recording stream to `sink`.
pub fn open(sink: &Sink, recording_name: &str) -> anyhow::Result<RecordingStream> {
    let builder = RecordingStreamBuilder::new("covalid").recording_name(recording_name);
    let rec = match sink {
        Sink::File(path) => builder
            .save(path)
            .with_context(|| format!("creating {}", path.display()))?,
        Sink::Connect(None) => builder.connect_grpc().context("connecting to the viewer")?,
        Sink::Connect(Some(url)) => builder
            .connect_grpc_opts(url.clone())
            .with_context(|| format!("connecting to {url}"))?,
        Sink::Spawn => builder
            .spawn()
            .context("spawning the viewer (is `rerun` on PATH?)")?,
    };
    Ok(rec)
}

fn p32(v: &Vector3<f64>) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

fn quat(frame: &Matrix3<f64>) -> rerun::Quaternion {
    let q = nalgebra::UnitQuaternion::from_rotation_matrix(
        &nalgebra::Rotation3::from_matrix_unchecked(*frame),
    );
    rerun::Quaternion::from_xyzw([q.i as f32, q.j as f32, q.k as f32, q.w as f32])
}

/// The mechanism at its pose, drawn from its description: the base (through its base
/// joints), each limb's body as its section's outline (a box or a round bar) from A_i to C_i,
/// its joint axes (R, U), its rail and carriage, the platform joints and the platform.
pub fn log_mechanism(
    rec: &RecordingStream,
    scenario: &Scenario,
    a: &Assembly,
) -> anyhow::Result<()> {
    use covalid_model::machine::{BaseSide, JointKind, Section};
    let g = &a.geometry;
    let machine = &scenario.params.machine;
    // The base frame B-xyz: z up, normal to the base triangle.
    rec.log_static("/", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())?;
    let base: Vec<[f32; 3]> = g
        .limbs
        .iter()
        .chain(g.limbs.first())
        .map(|l| p32(&l.b))
        .collect();
    rec.log_static(
        "mechanism/base",
        &rerun::LineStrips3D::new([base])
            .with_radii([0.004f32])
            .with_colors([[120, 120, 120]]),
    )?;
    // The joints' axes: each R's, each U's two (the base one fixed to the base, or carriage).
    let mut axes: Vec<(Vector3<f64>, Vector3<f64>)> = Vec::new();
    for (l, lp) in machine.limbs.iter().zip(&g.limbs) {
        let base_kind = covalid_model::params::base_joint(l).kind;
        for (kind, frame, at) in [
            (base_kind, lp.base_rotation, lp.b),
            (l.platform_joint.kind, lp.platform_rotation, lp.a),
        ] {
            let count = match kind {
                JointKind::R => 1,
                JointKind::U => 2,
                _ => 0,
            };
            for k in 0..count {
                axes.push((at, frame.column(k).into_owned()));
            }
        }
    }
    rec.log_static(
        "mechanism/joint_axes",
        &rerun::Arrows3D::from_vectors(axes.iter().map(|(_, v)| p32(&(v * 0.15))))
            .with_origins(axes.iter().map(|(o, v)| p32(&(o - v * 0.075))))
            .with_colors([[230, 160, 40]]),
    )?;
    let labels: Vec<String> = (1..=g.limbs.len())
        .map(|i| format!("limb {i} ({})", scenario.sequences[i - 1].0))
        .collect();
    let centres: Vec<[f32; 3]> = g.limbs.iter().map(|l| p32(&(0.5 * (l.a + l.c)))).collect();
    let halves: Vec<[f32; 3]> = machine
        .limbs
        .iter()
        .map(|l| {
            let (w, h) = match l.body.section {
                Section::HollowBox { w1_m, h1_m, .. } => (w1_m, h1_m),
                Section::Tube {
                    outer_diameter_m, ..
                } => (outer_diameter_m, outer_diameter_m),
                Section::Given { area_m2, .. } => (area_m2.sqrt(), area_m2.sqrt()),
            };
            [
                (w / 2.0) as f32,
                (h / 2.0) as f32,
                (l.body.length_m / 2.0) as f32,
            ]
        })
        .collect();
    rec.log_static(
        "mechanism/limbs",
        &rerun::Boxes3D::from_centers_and_half_sizes(centres, halves)
            .with_quaternions(g.limbs.iter().map(|l| quat(&l.frame)))
            .with_labels(labels)
            .with_colors([[90, 140, 220, 120]]),
    )?;
    // Rails (their stroke, or a body length either side of the carriage) and carriages.
    let mut rails = Vec::new();
    let mut carriages = Vec::new();
    for (l, lp) in machine.limbs.iter().zip(&g.limbs) {
        if let (
            BaseSide::Rail { rail, .. },
            covalid_model::kinematics::Station::Rail { q_m, frame },
        ) = (&l.base, lp.station)
        {
            let e = frame.column(2).into_owned();
            let origin = lp.b - e * q_m;
            let (lo, hi) = rail
                .stroke_m
                .unwrap_or((q_m - l.body.length_m / 2.0, q_m + l.body.length_m / 2.0));
            rails.push(vec![p32(&(origin + e * lo)), p32(&(origin + e * hi))]);
            carriages.push(p32(&lp.b));
        }
    }
    if !rails.is_empty() {
        rec.log_static(
            "mechanism/rails",
            &rerun::LineStrips3D::new(rails)
                .with_radii([0.006f32])
                .with_colors([[150, 150, 150]]),
        )?;
        rec.log_static(
            "mechanism/carriages",
            &rerun::Points3D::new(carriages)
                .with_radii([0.035f32])
                .with_colors([[200, 120, 200]]),
        )?;
    }
    rec.log_static(
        "mechanism/platform_joints",
        &rerun::Points3D::new(g.limbs.iter().map(|l| p32(&l.a)))
            .with_radii([0.02f32])
            .with_colors([[220, 60, 60]]),
    )?;
    let platform: Vec<[f32; 3]> = g
        .limbs
        .iter()
        .chain(g.limbs.first())
        .map(|l| p32(&l.a))
        .collect();
    rec.log_static(
        "mechanism/platform",
        &rerun::LineStrips3D::new([platform])
            .with_radii([0.008f32])
            .with_colors([[60, 180, 90]]),
    )?;
    Ok(())
}

/// Each FE mode as an animated deformation on the `mode_phase` timeline.
pub fn log_fe_modes(rec: &RecordingStream, fe: &Analysis) -> anyhow::Result<()> {
    let a = &fe.assembly;
    let dofs = &a.dofs;
    for (j, summary) in fe.summaries.iter().enumerate() {
        let phi = fe.modes.shape(j);
        let translation = |first: usize| Vector3::new(phi[first], phi[first + 1], phi[first + 2]);
        let platform_eps = translation(dofs.platform());
        let platform_xi = translation(dofs.platform() + 3);
        let platform_at = |r: &Vector3<f64>| platform_eps + platform_xi.cross(r);
        let mut largest = platform_eps.norm();
        for limb in 0..dofs.limbs {
            for node in 0..dofs.limb_nodes(limb) {
                largest = largest.max(translation(dofs.node(limb, node)).norm());
            }
        }
        let scale = MODE_SHAPE_AMPLITUDE_M / largest.max(f64::MIN_POSITIVE);
        let path = format!("fe/modes/mode{}", j + 1);
        let e = &summary.energy;
        rec.log_static(
            format!("{path}/info"),
            &rerun::TextDocument::from_markdown(format!(
                "## FE mode {}: {:.3} Hz\n\nModal mass {:.1} kg (largest nodal translation 1 m).\n\n\
                 Kinetic energy: platform {:.1} %, limbs {:.1} %.\n\n\
                 Strain energy: limb bodies {:.1} %, platform joints {:.1} %, base joints \
                 {:.1} %, rails {:.1} %.\n\n\
                 Drawn magnified: the largest displacement is shown as {:.0} mm (factor {:.3e}).",
                j + 1,
                summary.frequency_hz,
                summary.modal_mass_kg,
                100.0 * e.kinetic_platform,
                100.0 * e.kinetic_limb.iter().sum::<f64>(),
                100.0 * e.strain_limb_body.iter().sum::<f64>(),
                100.0 * e.strain_platform_joint.iter().sum::<f64>(),
                100.0 * e.strain_base_joint.iter().sum::<f64>(),
                100.0 * e.strain_rail.iter().sum::<f64>(),
                MODE_SHAPE_AMPLITUDE_M * 1e3,
                scale
            )),
        )?;
        for k in 0..MODE_PHASES {
            rec.set_time_sequence("mode_phase", k as i64);
            let amp = scale * (2.0 * std::f64::consts::PI * k as f64 / MODE_PHASES as f64).sin();
            let limbs: Vec<Vec<[f32; 3]>> = (0..dofs.limbs)
                .map(|limb| {
                    a.meshes[limb]
                        .node_positions_m
                        .iter()
                        .enumerate()
                        .map(|(node, p)| p32(&(p + amp * translation(dofs.node(limb, node)))))
                        .collect()
                })
                .collect();
            rec.log(
                format!("{path}/limbs"),
                &rerun::LineStrips3D::new(limbs).with_radii([0.006f32]),
            )?;
            let tri: Vec<[f32; 3]> = a
                .geometry
                .limbs
                .iter()
                .chain(a.geometry.limbs.first())
                .map(|l| p32(&(l.a + amp * platform_at(&l.r))))
                .collect();
            rec.log(
                format!("{path}/platform"),
                &rerun::LineStrips3D::new([tri]).with_radii([0.01f32]),
            )?;
        }
    }
    rec.reset_time();
    Ok(())
}

/// Channels drawn as time series: the platform's velocities and the limb tips' (the bodies at
/// A_i), names and rows of the full velocity state.
fn twin_channels(v: &PoseValidation) -> Vec<(String, usize)> {
    let t = &v.twin.twin;
    let p = 6 * t.platform;
    let mut out: Vec<(String, usize)> = ["vx", "vy", "vz", "wx", "wy", "wz"]
        .iter()
        .enumerate()
        .map(|(a, c)| (format!("platform/{c}"), p + a))
        .collect();
    for limb in 0..t.limb_first.len() {
        for (a, c) in ["vx", "vy", "vz"].iter().enumerate() {
            out.push((
                format!("limb{}/tip/{c}", limb + 1),
                6 * t.limb_first[limb] + a,
            ));
        }
    }
    out
}

/// The twin's motion, channels, modal coordinates and their spectra (one impulse test).
pub fn log_twin(rec: &RecordingStream, v: &PoseValidation) -> anyhow::Result<()> {
    let twin = &v.twin;
    let Some(time) = &twin.time else {
        return Ok(());
    };
    let resp = &time.response;
    let n = resp.samples();
    let dt = 1.0 / resp.sample_rate_hz;
    let times: Vec<f64> = (0..n).map(|i| (i + 1) as f64 * dt).collect();
    let time_column = || {
        [rerun::TimeColumn::new_duration_secs(
            "sim_time",
            times.iter().copied(),
        )]
    };
    for (name, row) in twin_channels(v) {
        rec.send_columns(
            format!("twin/channels/{name}"),
            time_column(),
            rerun::Scalars::new(resp.velocities.row(row).iter().copied())
                .columns_of_unit_batches()?,
        )?;
    }
    // Body motion, magnified and decimated.
    let largest = resp
        .displacements_m
        .iter()
        .flat_map(|frame| frame.iter().map(|d| d.norm()))
        .fold(0.0, f64::max);
    let factor = TWIN_MOTION_AMPLITUDE_M / largest.max(f64::MIN_POSITIVE);
    let every = (n / TWIN_FRAMES).max(1);
    for (i, (frame, rotations)) in resp
        .displacements_m
        .iter()
        .zip(&resp.rotations_rad)
        .enumerate()
        .step_by(every)
    {
        rec.set_duration_secs("sim_time", times[i]);
        let bodies = &twin.twin.bodies;
        let centres: Vec<[f32; 3]> = bodies
            .iter()
            .zip(frame)
            .map(|(b, d)| p32(&(b.com_m + factor * d)))
            .collect();
        // Each body as a small box in its principal frame, its rotation magnified by the same
        // factor as its displacement.
        let quats: Vec<rerun::Quaternion> = bodies
            .iter()
            .zip(rotations)
            .map(|(b, r)| {
                let q = nalgebra::Rotation3::from_scaled_axis(factor * r).into_inner() * b.frame;
                quat(&q)
            })
            .collect();
        rec.log(
            "twin/bodies",
            &rerun::Boxes3D::from_centers_and_half_sizes(centres, [[0.03f32, 0.02, 0.012]])
                .with_quaternions(quats)
                .with_colors([[240, 120, 30]]),
        )?;
    }
    rec.reset_time();
    let imp = &time.impulse;
    rec.log_static(
        "twin/info",
        &rerun::TextDocument::from_markdown(format!(
            "## The twin's impulse test\n\nOne impulse on the platform: linear {:.3e} N s, angular \
             {:.3e} N m s, a platform speed in a fixed mix of all six directions. {} bodies, {} \
             springs. Body displacements and rotations drawn magnified {:.3e} times (the largest, \
             {:.3e} m, shown as {:.0} mm). `twin/modal/mode<j>` is the twin mode paired with FE \
             mode j, separated by the modal filter q = psi^T M v.",
            imp.linear_n_s.norm(),
            imp.angular_n_m_s.norm(),
            twin.twin.bodies.len(),
            twin.twin.springs.len(),
            factor,
            largest,
            TWIN_MOTION_AMPLITUDE_M * 1e3
        )),
    )?;
    // Per compared FE mode: its twin partner's modal coordinate and that one's spectrum up to
    // 1.5 times the highest mode compared, marked at the FE frequency and the picked peak.
    let f_top = 1.5 * v.fe.modes.frequencies_hz.last().copied().unwrap_or(100.0);
    for m in &v.verdict.modes {
        let Some(partner) = m.twin_mode else { continue };
        let q: Vec<f64> = time
            .modal
            .coordinates
            .row(partner - 1)
            .iter()
            .copied()
            .collect();
        rec.send_columns(
            format!("twin/modal/mode{}", m.mode),
            time_column(),
            rerun::Scalars::new(q.iter().copied()).columns_of_unit_batches()?,
        )?;
        let s = spectra(
            std::slice::from_ref(&q),
            resp.sample_rate_hz,
            Window::Hann,
            4,
        );
        let bins: Vec<usize> = (0..s.freqs_hz.len())
            .filter(|&k| s.freqs_hz[k] <= f_top)
            .collect();
        let amp: Vec<f64> = bins.iter().map(|&k| s.values[0][k].norm()).collect();
        let freqs: Vec<f64> = bins.iter().map(|&k| s.freqs_hz[k]).collect();
        let top = amp.iter().copied().fold(0.0, f64::max);
        let path = format!("twin/spectrum/mode{}", m.mode);
        rec.log_static(
            path.as_str(),
            &rerun::BarChart::new(amp.clone()).with_abscissa(freqs.clone()),
        )?;
        let mark = |target: Option<f64>| -> Vec<f64> {
            let mut marks = vec![0.0; freqs.len()];
            if let Some(f) = target
                && let Some((k, _)) = freqs
                    .iter()
                    .enumerate()
                    .min_by(|a, b| (a.1 - f).abs().total_cmp(&(b.1 - f).abs()))
            {
                marks[k] = top;
            }
            marks
        };
        rec.log_static(
            format!("{path}/fe_mode"),
            &rerun::BarChart::new(mark(Some(m.fe_hz))).with_abscissa(freqs.clone()),
        )?;
        rec.log_static(
            format!("{path}/picked_peak"),
            &rerun::BarChart::new(mark(m.twin_fft_hz)).with_abscissa(freqs.clone()),
        )?;
    }
    Ok(())
}

/// The verdict table as markdown.
pub fn verdict_markdown(scenario: &Scenario, v: &PoseValidation) -> String {
    let t = &scenario.tolerances;
    let mut s = format!(
        "# {} at psi {} deg, theta {} deg, z {} mm\n\n| mode | FE Hz | twin N Hz | twin inf Hz (+/-) | inf-FE % | N-FE % | FFT Hz | FFT-N % | ESPRIT Hz | ESP-N % | pLSCF Hz | pLS-N % | MAC | verdict |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
        scenario.name, v.pose.psi_deg, v.pose.theta_deg, v.pose.z_mm
    );
    let opt = |x: Option<f64>, p: usize| x.map_or("-".to_string(), |v| format!("{v:.p$}"));
    let sig = |x: Option<f64>, p: usize| x.map_or("-".to_string(), |v| format!("{v:+.p$}"));
    for m in &v.verdict.modes {
        s.push_str(&format!(
            "| {} | {:.3} | {} | {} (+/- {}) | {} | {} | {} | {} | {} | {} | {} | {} | {:.4} | {} |\n",
            m.mode,
            m.fe_hz,
            opt(m.twin_eigen_hz, 3),
            opt(m.twin_extrapolated_hz, 4),
            opt(m.twin_extrapolation_error_hz, 5),
            sig(m.eigen_gap_pct, 4),
            sig(m.discretisation_gap_pct, 3),
            opt(m.twin_fft_hz, 3),
            sig(m.fft_gap_pct, 4),
            opt(m.twin_esprit_hz, 3),
            sig(m.esprit_gap_pct, 4),
            opt(m.twin_plscf_hz, 3),
            sig(m.plscf_gap_pct, 4),
            m.mac,
            if m.pass {
                "pass".into()
            } else {
                format!("FAIL: {}", m.failures.join("; "))
            }
        ));
    }
    let sh = &v.verdict.shapes;
    s.push_str(&format!(
        "\nShapes: largest off-diagonal MAC {:.4}; cross-orthogonality smallest diagonal {:.4}, largest off-diagonal {:.4}.\n\nTolerances: |inf - FE| <= {} %, |FFT - N| <= {} %, |ESPRIT - N| <= {} %, |pLSCF - N| <= {} %, MAC >= {}.\n\n**Verdict: {}**\n",
        sh.largest_off_diagonal_mac,
        sh.cross_orthogonality_min_diagonal,
        sh.cross_orthogonality_max_off_diagonal,
        t.eigen_vs_fe_pct,
        t.fft_vs_eigen_pct,
        t.esprit_vs_eigen_pct,
        t.plscf_vs_eigen_pct,
        t.mac_min,
        verdict_word(&v.verdict)
    ));
    s
}

fn verdict_word(v: &Verdict) -> &'static str {
    if v.pass { "agreement" } else { "DISAGREEMENT" }
}

/// The scenario's TOML and covalid's version, as static text documents.
pub fn log_metadata(rec: &RecordingStream, scenario: &Scenario) -> anyhow::Result<()> {
    rec.log_static(
        "metadata/scenario",
        &rerun::TextDocument::from_markdown(format!(
            "# Scenario {} ({})\n\n```toml\n{}\n```",
            scenario.name, scenario.source, scenario.text
        )),
    )?;
    rec.log_static(
        "metadata/version",
        &rerun::TextDocument::new(format!(
            "covalid {} (rerun SDK 0.36.3)",
            env!("CARGO_PKG_VERSION")
        )),
    )?;
    Ok(())
}

fn send_blueprint(rec: &RecordingStream, modes: usize, twin: bool) -> anyhow::Result<()> {
    use rerun::blueprint::{
        BarChartView, Blueprint, ContainerLike, Horizontal, Spatial3DView, Tabs, TextDocumentView,
        TimeSeriesView, Vertical,
    };
    let mut spatial: Vec<ContainerLike> = (1..=modes)
        .map(|j| {
            Spatial3DView::new(format!("FE mode {j}"))
                .with_origin("/")
                .with_contents(["/mechanism/**".to_string(), format!("/fe/modes/mode{j}/**")])
                .into()
        })
        .collect();
    if twin {
        spatial.insert(
            0,
            Spatial3DView::new("twin motion")
                .with_origin("/")
                .with_contents(["/mechanism/**", "/twin/bodies"])
                .into(),
        );
    }
    let mut right: Vec<ContainerLike> = Vec::new();
    if twin {
        right.push(
            Tabs::new([
                TimeSeriesView::new("platform velocities")
                    .with_origin("/twin/channels/platform")
                    .into(),
                TimeSeriesView::new("modal coordinates")
                    .with_origin("/twin/modal")
                    .into(),
            ])
            .into(),
        );
        let spectra: Vec<ContainerLike> = (1..=modes)
            .map(|j| {
                BarChartView::new(format!("spectrum, mode {j}"))
                    .with_origin(format!("/twin/spectrum/mode{j}"))
                    .into()
            })
            .collect();
        right.push(Tabs::new(spectra).into());
        right.push(
            TextDocumentView::new("verdict")
                .with_origin("/verdict")
                .into(),
        );
    } else {
        right.push(
            TextDocumentView::new("mode 1")
                .with_origin("/fe/modes/mode1/info")
                .into(),
        );
    }
    right.push(
        TextDocumentView::new("scenario")
            .with_origin("/metadata/scenario")
            .into(),
    );
    let root = Horizontal::new([Tabs::new(spatial).into(), Vertical::new(right).into()]);
    send_layout(rec, Blueprint::new(root))
}

/// Send `blueprint` as the recording's active and default layout.
fn send_layout(
    rec: &RecordingStream,
    blueprint: rerun::blueprint::Blueprint,
) -> anyhow::Result<()> {
    blueprint.send(
        rec,
        rerun::blueprint::BlueprintActivation {
            make_active: true,
            make_default: true,
        },
    )?;
    Ok(())
}

/// A whole validation: mechanism, FE modes, twin, verdict, metadata and a layout. The caller
/// flushes (`cli::record_args::record_with` does).
pub fn record_validation(
    rec: &RecordingStream,
    scenario: &Scenario,
    v: &PoseValidation,
) -> anyhow::Result<()> {
    send_blueprint(rec, v.fe.modes.len(), v.twin.time.is_some())?;
    log_metadata(rec, scenario)?;
    log_mechanism(rec, scenario, &v.fe.assembly)?;
    log_fe_modes(rec, &v.fe)?;
    log_twin(rec, v)?;
    rec.log_static(
        "verdict",
        &rerun::TextDocument::from_markdown(verdict_markdown(scenario, v)),
    )?;
    Ok(())
}

/// The FE model alone (`covalid modes`).
pub fn record_modes(
    rec: &RecordingStream,
    scenario: &Scenario,
    fe: &Analysis,
) -> anyhow::Result<()> {
    send_blueprint(rec, fe.modes.len(), false)?;
    log_metadata(rec, scenario)?;
    log_mechanism(rec, scenario, &fe.assembly)?;
    log_fe_modes(rec, fe)?;
    Ok(())
}

/// The default recording path: `<logs>/<scenario>-psi<..>-theta<..>-z<..>.rrd` under the
/// folder `COVALID_LOGS_DIR` names (default `logs`), with `-2`, `-3`, ... added so that a run
/// never replaces an earlier recording.
pub fn default_path(scenario: &str, psi: f64, theta: f64, z: f64) -> PathBuf {
    default_path_named(&format!("{scenario}-psi{psi}-theta{theta}-z{z}"))
}

/// `<logs>/<stem>.rrd`, with `-2`, `-3`, ... added so that it replaces nothing.
pub fn default_path_named(stem: &str) -> PathBuf {
    let dir =
        std::env::var_os("COVALID_LOGS_DIR").map_or_else(|| PathBuf::from("logs"), PathBuf::from);
    let first = dir.join(format!("{stem}.rrd"));
    if !first.exists() {
        return first;
    }
    (2..)
        .map(|k| dir.join(format!("{stem}-{k}.rrd")))
        .find(|p| !p.exists())
        .expect("an unused name")
}

/// Refuse to replace an existing file unless `force`.
pub fn check_path(path: &Path, force: bool) -> Result<(), String> {
    if path.exists() && !force {
        return Err(format!(
            "--rrd = {}: already exists; pass --force to replace it, or choose another path",
            path.display()
        ));
    }
    Ok(())
}

/// A design study's figures (each output against each parameter, and the indices' estimates
/// against the parameter's number) as line plots under `study/`, in a new .rrd at `path`.
pub fn record_study_file(
    path: &Path,
    recording_name: &str,
    figs: &[crate::maps::figures::SweepFigure],
) -> anyhow::Result<()> {
    let rec = open(&Sink::File(path.to_path_buf()), recording_name)?;
    record_line_plots(&rec, "study", figs)?;
    rec.flush_blocking()
        .map_err(|e| anyhow::anyhow!("writing {}: {e}", path.display()))?;
    Ok(())
}
