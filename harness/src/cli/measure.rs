//! `covalid measure [SCENARIO] --pose ... --out FILE`: a virtual test campaign on the twin (see
//! [`crate::calibration::virtual_test`]): its frequencies in the measured-frequencies CSV, and with
//! `--sensors` its shapes at the sensors (CSV, and optionally UFF), so that a campaign can be
//! rehearsed before the prototype exists. With `--frf`, the tool point's FRFs from the rapier
//! hammer test instead (see [`crate::calibration::virtual_frf`]), as a universal file.

use super::out;
use std::{path::PathBuf, process::ExitCode};

use nalgebra::Vector3;

use super::{Failure, parse_pose};
use crate::{
    calibration::measured::{self, SensorBody},
    calibration::sensors,
    calibration::uff::{self, UffMode, UffNode},
    calibration::uff58,
    calibration::virtual_frf::{self, FrfCampaign, measure_frf},
    calibration::virtual_test::{Campaign, measure},
    scenario::{self, PoseSpec},
    verification::pose::twin_modes,
};

#[derive(Debug, Clone, clap::Args)]
pub struct MeasureArgs {
    /// Scenario: a built-in name, a TOML file, or a name under ./scenarios/.
    #[arg(default_value = "a3-prototype")]
    pub scenario: String,
    /// Pose as PSI_DEG,THETA_DEG,Z_MM; repeat for several [default: the scenario's poses].
    #[arg(long, value_name = "PSI_DEG,THETA_DEG,Z_MM", value_parser = parse_pose, allow_hyphen_values = true)]
    pub pose: Vec<PoseSpec>,
    /// The lowest modes measured at each pose (1 to 24).
    #[arg(long, value_name = "K", default_value_t = 6, value_parser = clap::value_parser!(u32).range(1..=24), conflicts_with = "frf")]
    pub modes: u32,
    /// Standard deviation of the frequency noise, Hz (also each mode's std_hz).
    #[arg(
        long,
        value_name = "HZ",
        default_value_t = 0.02,
        conflicts_with = "frf"
    )]
    pub noise_hz: f64,
    /// Standard deviation of the shape noise, relative to each shape's RMS at the sensors.
    #[arg(long, value_name = "X", default_value_t = 0.01, conflicts_with = "frf")]
    pub shape_noise: f64,
    /// Seed of the noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// The sensors (CSV; see `covalid correlate --help`); shapes are measured only with them.
    #[arg(long, value_name = "FILE", conflicts_with = "frf")]
    pub sensors: Option<PathBuf>,
    /// The frequencies, CSV psi_deg,theta_deg,z_mm,mode,frequency_hz,std_hz (a new file); with
    /// --frf the FRFs, a universal file of datasets 164 and 58.
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
    /// The shapes at the sensors, CSV psi_deg,theta_deg,z_mm,mode,sensor,value (a new file).
    #[arg(long, value_name = "FILE", requires = "sensors")]
    pub shapes_out: Option<PathBuf>,
    /// The shapes as a universal file, datasets 164 (mm), 15 and 55 (a new file): each node's
    /// three translations in the base frame, each mode's pose on an ID line.
    #[arg(long, value_name = "FILE", requires = "sensors")]
    pub uff_out: Option<PathBuf>,
    /// Measure the tool point's FRFs instead: the rapier hammer test at each pose, struck and
    /// read along the tool frame's x, y, z, nine receptances (m/N) a pose as UFF dataset 58 in
    /// --out: the exponentially windowed H1 at s = 1 / tau + i w, tau and the pose on ID lines.
    #[arg(long)]
    pub frf: bool,
    /// With --frf, the band LO,HI in Hz [default: half the twin's first mode to 1.25 times the
    /// scenario's last compared mode, at each pose].
    #[arg(long, value_name = "LO_HZ,HI_HZ", value_parser = super::frf::parse_band, requires = "frf")]
    pub band: Option<(f64, f64)>,
    /// With --frf, frequency lines evenly spaced over the band, both ends included (2 to 4000:
    /// a hammer test's usual 400 to 3200; each line costs a sum over the record's samples).
    #[arg(long, default_value_t = 400, value_parser = clap::value_parser!(u32).range(2..=4000), requires = "frf")]
    pub lines: u32,
    /// With --frf, the noise's standard deviation, percent of the peak magnitude of the
    /// strongest record of each hit (complex circular Gaussian; 0 to 100). 1 %: -40 dB, a
    /// hammer test's usual floor.
    #[arg(long, value_name = "PCT", default_value_t = 1.0, requires = "frf")]
    pub noise: f64,
    /// With --frf, overwrite an existing --out.
    #[arg(long, requires = "frf")]
    pub force: bool,
}

/// The poses measured: every `--pose`, checked, or the scenario's.
fn poses(args: &MeasureArgs, scenario: &scenario::Scenario) -> Result<Vec<PoseSpec>, Failure> {
    if args.pose.is_empty() {
        return Ok(scenario.poses.clone());
    }
    args.pose
        .iter()
        .map(|p| scenario::validate_cli_pose(scenario, *p).map_err(Failure::input))
        .collect()
}

pub fn run(args: &MeasureArgs) -> Result<ExitCode, Failure> {
    if args.frf {
        return run_frf(args);
    }
    let scenario = scenario::load(&args.scenario).map_err(Failure::input)?;
    let poses = poses(args, &scenario)?;
    if !(args.noise_hz.is_finite() && args.noise_hz > 0.0 && args.noise_hz <= 100.0) {
        return Err(Failure::input(anyhow::anyhow!(
            "--noise-hz = {}: not allowed: a standard deviation greater than 0 and at most 100 Hz \
             (it is also each mode's std_hz, which must be > 0)",
            args.noise_hz
        )));
    }
    if !(args.shape_noise.is_finite() && (0.0..=1.0).contains(&args.shape_noise)) {
        return Err(Failure::input(anyhow::anyhow!(
            "--shape-noise = {}: not allowed: from 0 to 1 (relative to a shape's RMS)",
            args.shape_noise
        )));
    }
    for (flag, path) in [
        ("--out", Some(&args.out)),
        ("--shapes-out", args.shapes_out.as_ref()),
        ("--uff-out", args.uff_out.as_ref()),
    ] {
        if let Some(p) = path
            && p.exists()
        {
            return Err(Failure::input(anyhow::anyhow!(
                "{flag} = {}: already exists; choose a new file",
                p.display()
            )));
        }
    }
    let sensors = match &args.sensors {
        Some(p) => measured::read_sensors(p).map_err(|e| Failure::input(anyhow::anyhow!(e)))?,
        None => Vec::new(),
    };
    let campaign = Campaign {
        poses: poses.clone(),
        modes: args.modes as usize,
        noise_hz: args.noise_hz,
        shape_noise: args.shape_noise,
        sensors: sensors.clone(),
        seed: args.seed,
    };
    let m = measure(&scenario, &campaign).map_err(super::validation_failure)?;
    // What `correlate` and `update` would refuse is not written: a frequency's standard
    // deviation is at most half of it there.
    if let Some(x) = m
        .modes
        .iter()
        .find(|x| x.std_hz > measured::MAX_RELATIVE_STD * x.frequency_hz)
    {
        return Err(Failure::input(anyhow::anyhow!(
            "--noise-hz = {}: not allowed here: mode {} at ({}, {}, {}) is at {:.4} Hz, and a \
             measured frequency's standard deviation may be at most {} times it (what \
             `correlate` and `update` accept)",
            args.noise_hz,
            x.mode,
            x.pose.psi_deg,
            x.pose.theta_deg,
            x.pose.z_mm,
            x.frequency_hz,
            measured::MAX_RELATIVE_STD
        )));
    }
    measured::write_frequencies(&args.out, &m.modes).map_err(Failure::input)?;
    if let Some(p) = &args.shapes_out {
        measured::write_shapes(p, &sensors, &m.shapes).map_err(Failure::input)?;
    }
    if let Some(p) = &args.uff_out {
        write_uff(p, &scenario, &poses, &campaign, &m).map_err(Failure::input)?;
    }
    out!(
        "{}: virtual test on the twin at {} poses, {} modes each, frequency noise {} Hz{}",
        scenario.name,
        poses.len(),
        args.modes,
        args.noise_hz,
        if sensors.is_empty() {
            String::new()
        } else {
            format!(
                ", {} sensors (shape noise {})",
                sensors.len(),
                args.shape_noise
            )
        }
    );
    for x in &m.modes {
        out!(
            "  ({}, {}, {}) mode {:>2}: {:>10.4} Hz",
            x.pose.psi_deg,
            x.pose.theta_deg,
            x.pose.z_mm,
            x.mode,
            x.frequency_hz
        );
    }
    eprintln!("frequencies: {}", args.out.display());
    Ok(ExitCode::SUCCESS)
}

/// The twin's shapes as a universal file: each sensor node's translation vector in the base
/// frame (the twin's N-segment shape, without noise), node positions at the first pose, mm.
fn write_uff(
    path: &std::path::Path,
    scenario: &scenario::Scenario,
    poses: &[PoseSpec],
    campaign: &Campaign,
    m: &measured::Measurements,
) -> anyhow::Result<()> {
    let mut labels: Vec<i64> = campaign.sensors.iter().map(|s| s.node).collect();
    labels.dedup();
    labels.sort_unstable();
    labels.dedup();
    // Three sensors along base x, y, z at each node's point: the node vector of the twin.
    let point_of = |label: i64| {
        campaign
            .sensors
            .iter()
            .find(|s| s.node == label)
            .expect("a label of the sensors")
            .clone()
    };
    let mut nodes = Vec::new();
    let mut modes = Vec::new();
    for (k, pose) in poses.iter().enumerate() {
        let mut s = scenario.clone();
        s.tolerances.modes = campaign.modes;
        let (twin, convergence) = twin_modes(&s, pose)?;
        let g = &twin.geometry;
        let triads: Vec<measured::Sensor> = labels
            .iter()
            .flat_map(|&l| {
                let base = point_of(l);
                let frame = match base.body {
                    SensorBody::Platform => g.rotation,
                    SensorBody::Limb(limb) => g.limbs[limb].frame,
                };
                // Directions along base x, y, z, written in the body's frame.
                (0..3).map(move |a| measured::Sensor {
                    direction: frame.transpose() * Vector3::ith(a, 1.0),
                    ..base.clone()
                })
            })
            .collect();
        let at = sensors::twin_at_sensors(&twin, &convergence.levels[0].shapes, &triads);
        if k == 0 {
            for (i, &l) in labels.iter().enumerate() {
                let s = point_of(l);
                let position = match s.body {
                    SensorBody::Platform => g.p + g.rotation * s.position_m,
                    SensorBody::Limb(limb) => {
                        let lp = &g.limbs[limb];
                        lp.at(s.position_m.x)
                            + lp.frame.column(0) * s.position_m.y
                            + lp.frame.column(1) * s.position_m.z
                    }
                };
                let _ = i;
                nodes.push(UffNode {
                    label: l,
                    position_mm: position * 1e3,
                });
            }
        }
        for x in m.modes.iter().filter(|x| x.pose == *pose) {
            let j = x.mode - 1;
            let values = labels
                .iter()
                .enumerate()
                .map(|(i, &l)| {
                    (
                        l,
                        Vector3::new(at[(3 * i, j)], at[(3 * i + 1, j)], at[(3 * i + 2, j)]),
                    )
                })
                .collect();
            modes.push(UffMode {
                pose: Some(*pose),
                mode: x.mode,
                frequency_hz: x.frequency_hz,
                modal_mass: 1.0,
                damping_ratio: 0.0,
                values,
            });
        }
    }
    uff::write(path, &nodes, &modes)
}

/// `covalid measure --frf`: the virtual hammer test of the tool point's FRFs
/// ([`crate::calibration::virtual_frf`]).
fn run_frf(args: &MeasureArgs) -> Result<ExitCode, Failure> {
    if args.out.exists() && !args.force {
        return Err(Failure::input(anyhow::anyhow!(
            "--out {} exists: it is kept (say --force to overwrite)",
            args.out.display()
        )));
    }
    if !(args.noise.is_finite() && (0.0..=100.0).contains(&args.noise)) {
        return Err(Failure::input(anyhow::anyhow!(
            "--noise = {}: not allowed: a percentage of each record's peak from 0 to 100",
            args.noise
        )));
    }
    let scenario = scenario::load(&args.scenario).map_err(Failure::input)?;
    let poses = poses(args, &scenario)?;
    if poses.is_empty() {
        return Err(Failure::input(anyhow::anyhow!(
            "scenario {} lists no [[poses]]: give at least one --pose",
            scenario.name
        )));
    }
    let campaign = FrfCampaign {
        poses,
        band_hz: args.band,
        lines: args.lines as usize,
        noise_pct: args.noise,
        seed: args.seed,
    };
    let measured = measure_frf(&scenario, &campaign).map_err(super::validation_failure)?;
    let records = virtual_frf::records(&measured, &campaign);
    let text =
        uff58::to_text58(&args.out.display().to_string(), &records).map_err(Failure::input)?;
    crate::maps::workplane::write_output(&args.out, &text, args.force).map_err(Failure::input)?;
    out!(
        "{}: virtual hammer test of the tool point on the twin at {} poses: 9 receptances (m/N) \
         a pose, struck and read along the tool frame's x, y, z (the platform's u, v, w), the \
         windowed H1 at s = 1 / tau + i w, noise {} % of each record's peak (seed {})",
        scenario.name,
        measured.len(),
        args.noise,
        args.seed
    );
    for p in &measured {
        out!(
            "  node {:>3}: ({}, {}, {}), {} lines {:.3} to {:.3} Hz, window tau {:.5} s, \
             record {:.4} s",
            p.node,
            p.pose.psi_deg,
            p.pose.theta_deg,
            p.pose.z_mm,
            p.lines_hz.len(),
            p.lines_hz[0],
            p.lines_hz[p.lines_hz.len() - 1],
            p.hammer.tau_s,
            p.hammer.record_s
        );
    }
    eprintln!("FRFs: {}", args.out.display());
    Ok(ExitCode::SUCCESS)
}
