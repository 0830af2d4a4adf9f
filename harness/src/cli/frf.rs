//! `covalid frf`: the tool point's frequency response at one pose, as a table, JSON, a PNG and
//! a recording; the computation is [`crate::verification::tool_frf`]'s.

use super::out;
use std::{path::PathBuf, process::ExitCode};

use anyhow::{Context, anyhow};

use super::{
    Failure, parse_pose,
    record_args::{RecordArgs, record_with},
};
use crate::{
    report::frf::Form,
    scenario::{self, PoseSpec},
    verification::tool_frf::{FrfSpec, figure, line_plots, report, table},
};

#[derive(Debug, Clone, clap::Args)]
pub struct FrfArgs {
    /// Scenario: a built-in name, a TOML file, or a name under ./scenarios/.
    #[arg(default_value = "a3-prototype")]
    pub scenario: String,
    /// Pose as PSI_DEG,THETA_DEG,Z_MM [default: 0,0,H_max of the scenario].
    #[arg(long, value_name = "PSI_DEG,THETA_DEG,Z_MM", value_parser = parse_pose, allow_hyphen_values = true)]
    pub pose: Option<PoseSpec>,
    /// Band LO,HI in Hz [default: half the first mode to 1.25 times the scenario's last
    /// compared mode].
    #[arg(long, value_name = "LO_HZ,HI_HZ", value_parser = parse_band)]
    pub band: Option<(f64, f64)>,
    /// Frequency lines, evenly spaced over the band including both ends (2 to 100000).
    #[arg(long, default_value_t = 400, value_parser = clap::value_parser!(u32).range(2..=100_000))]
    pub lines: u32,
    /// The FRF's form.
    #[arg(long, value_enum, default_value_t = Form::Receptance)]
    pub form: Form,
    /// Skip the twin (its linear receptance and the rapier hammer test).
    #[arg(long)]
    pub no_twin: bool,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Write the plots (magnitude and phase; Nyquist) as PNG to this path [default: none].
    #[arg(long, value_name = "PNG")]
    pub png: Option<PathBuf>,
    #[command(flatten)]
    pub record: RecordArgs,
}

pub(super) fn parse_band(s: &str) -> Result<(f64, f64), String> {
    let parts: Vec<&str> = s.split(',').collect();
    let [lo, hi] = parts.as_slice() else {
        return Err(format!("{s:?}: expected LO_HZ,HI_HZ, e.g. 20,400"));
    };
    let num = |t: &str| {
        t.trim()
            .parse::<f64>()
            .map_err(|_| format!("{t:?} is not a number (Hz)"))
    };
    let (lo, hi) = (num(lo)?, num(hi)?);
    if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && hi > lo) {
        return Err(format!(
            "{lo},{hi}: a band from LO >= 0 Hz to HI > LO (finite)"
        ));
    }
    Ok((lo, hi))
}

/// The FRFs of one pose.
pub fn run(args: &FrfArgs) -> Result<ExitCode, Failure> {
    if let Some(png) = &args.png
        && png.exists()
        && !args.record.force
    {
        return Err(Failure::input(anyhow!(
            "--png {} exists: it is kept (say --force to overwrite)",
            png.display()
        )));
    }
    let scenario = scenario::load(&args.scenario).map_err(Failure::input)?;
    let pose = match args.pose {
        Some(p) => scenario::validate_cli_pose(&scenario, p).map_err(Failure::input)?,
        None => scenario.home_pose(),
    };
    // The recording's path is checked before any work is done.
    let sink = args.record.sink(&scenario.name, &pose)?;
    let spec = FrfSpec {
        band: args.band,
        lines: args.lines as usize,
        form: args.form,
        twin: !args.no_twin,
    };
    let report = report(&spec, &scenario, pose)?;
    if let Some(png) = &args.png {
        crate::maps::plot::frf_png(&figure(&report), png, args.record.force)
            .map_err(Failure::internal)?;
        if !args.json {
            eprintln!("wrote {}", png.display());
        }
    }
    record_with(sink, &format!("covalid frf {}", report.scenario), |rec| {
        // Magnitude above phase, the three axes side by side; the Nyquist plots on their own.
        crate::record::record_figure_grid(
            rec,
            "frf",
            &line_plots(&report),
            &[
                (
                    "magnitude and phase",
                    vec![vec![0, 1], vec![3, 4], vec![6, 7]],
                ),
                ("Nyquist", vec![vec![2], vec![5], vec![8]]),
            ],
        )
    })?;
    if args.json {
        let text = serde_json::to_string_pretty(&report)
            .context("serialising the report")
            .map_err(Failure::internal)?;
        out!("{text}");
    } else {
        out!("{}", table(&report).trim_end());
    }
    Ok(ExitCode::SUCCESS)
}
