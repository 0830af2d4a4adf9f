//! `covalid measure [SCENARIO] --pose ... --out FILE`: a virtual test campaign on the twin (see
//! [`crate::calibration::virtual_test`]): its frequencies in the measured-frequencies CSV, and with
//! `--sensors` its shapes at the sensors (CSV, and optionally UFF), so that a campaign can be
//! rehearsed before the prototype exists. With `--frf`, the tool point's FRFs from the rapier
//! hammer test instead (see [`crate::calibration::virtual_frf`]), as a universal file.

use std::{path::PathBuf, process::ExitCode};

use super::{Failure, parse_pose};
use crate::{
    calibration::measured,
    calibration::uff,
    calibration::uff58,
    calibration::virtual_frf::{self, FrfCampaign, measure_frf},
    calibration::virtual_test::{self, Campaign, measure},
    scenario::{self, PoseSpec},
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
    virtual_test::campaign_poses(scenario, &args.pose).map_err(Failure::input)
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
        poses,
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
        let (nodes, modes) = virtual_test::twin_uff(&scenario, &campaign, &m)
            .map_err(|e| Failure::input(anyhow::anyhow!(e)))?;
        uff::write(p, &nodes, &modes).map_err(Failure::input)?;
    }
    super::emit(&virtual_test::summary(&scenario, &campaign, &m))?;
    eprintln!("frequencies: {}", args.out.display());
    Ok(ExitCode::SUCCESS)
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
    super::emit(&virtual_frf::summary(&scenario, &measured, &campaign))?;
    eprintln!("FRFs: {}", args.out.display());
    Ok(ExitCode::SUCCESS)
}
