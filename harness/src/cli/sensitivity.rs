//! `covalid sensitivity`: Eq. 15 (with the spec's correction) for the lowest K frequencies at
//! each pose, to every scalar parameter of the scenario, in the units the scenario file uses.
//!
//! The report is [`crate::maps::sensitivity`]'s; this file parses, calls and prints.

use std::process::ExitCode;

use anyhow::Context;

use super::{Failure, parse_pose};
use crate::{
    maps::sensitivity::{report, select, tables, work_plane_minimum},
    scenario::{self, PoseSpec},
};

/// The most modes `--modes` allows: the table is for the lowest few.
pub const MAX_MODES: u32 = 12;

#[derive(Debug, Clone, clap::Args)]
pub struct SensitivityArgs {
    /// Scenario: a built-in name, a TOML file, or a name under ./scenarios/.
    #[arg(default_value = "a3-prototype")]
    pub scenario: String,
    /// Pose as PSI_DEG,THETA_DEG,Z_MM; repeat for several [default: the scenario's poses].
    #[arg(long, value_name = "PSI_DEG,THETA_DEG,Z_MM", value_parser = parse_pose, allow_hyphen_values = true)]
    pub pose: Vec<PoseSpec>,
    /// Number of lowest modes K (1 to 12).
    #[arg(long, value_name = "K", default_value_t = 2, value_parser = clap::value_parser!(u32).range(1..=MAX_MODES as i64))]
    pub modes: u32,
    /// Only this parameter, by its scenario field (e.g. limb.base_joint.r_mm,
    /// limb.platform_joint.translational.short_axis.x_n_per_um, or one limb's copy of a shared
    /// value: limbs.2.platform_joint.translational.short_axis.x_n_per_um); repeat for several
    /// [default: every field as the file writes it: a shared value once, for every limb that
    /// takes it].
    #[arg(long = "parameter", value_name = "FIELD")]
    pub parameters: Vec<String>,
    /// Every scalar of every limb on its own (limbs.N.*), besides the platform's.
    #[arg(long, conflicts_with = "parameters")]
    pub per_limb: bool,
    /// Print one JSON object instead of the tables.
    #[arg(long)]
    pub json: bool,
    /// The sensitivity of f1min, the minimum of f1 over the work plane (z = H_max,
    /// theta <= theta_max, a --grid x --grid map): Eq. 15 at the map's minimum, which is the
    /// derivative of the minimum while the minimum stays at that grid point. Replaces --pose.
    #[arg(long, conflicts_with = "pose")]
    pub f1min: bool,
    /// Grid points per side of the --f1min map.
    #[arg(long, value_name = "N", default_value_t = 41, value_parser = clap::value_parser!(u32).range(3..=401), requires = "f1min")]
    pub grid: u32,
}

pub fn run(args: &SensitivityArgs) -> Result<ExitCode, Failure> {
    let scenario = scenario::load(&args.scenario).map_err(Failure::input)?;
    let parameters = select(&scenario, &args.parameters, args.per_limb)?;
    let minimum = if args.f1min {
        Some(work_plane_minimum(&scenario, args.grid)?)
    } else {
        None
    };
    let poses = if let Some((_, pose)) = minimum {
        vec![pose]
    } else if args.pose.is_empty() {
        scenario.poses.clone()
    } else {
        args.pose
            .iter()
            .map(|p| scenario::validate_cli_pose(&scenario, *p))
            .collect::<Result<Vec<_>, _>>()
            .map_err(Failure::input)?
    };
    let report = report(
        &scenario,
        &parameters,
        &poses,
        args.modes as usize,
        minimum.map(|(m, _)| m),
    )?;
    let text = if args.json {
        let mut text = serde_json::to_string_pretty(&report)
            .context("serialising the report")
            .map_err(Failure::internal)?;
        text.push('\n');
        text
    } else {
        tables(&report)
    };
    super::emit(&text)?;
    Ok(ExitCode::SUCCESS)
}
