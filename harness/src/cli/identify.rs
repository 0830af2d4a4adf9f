//! `covalid identify FILE.unv... [SCENARIO]`: modal identification of measured FRFs (see
//! [`crate::identify`]): parse, call the library (read and group, identify, the table or
//! JSON, the charts, the files), print.

use std::{
    path::{Path, PathBuf},
    process::ExitCode,
};

use super::{Failure, parse_pose, record_args::RecordArgs};
use crate::{
    calibration::measured,
    identify::{
        self, IdentifyError, IdentifySettings, figures, json,
        outputs::{self, OutputFiles, SensorSet},
        table,
    },
    maps::plot,
    scenario::{self, PoseSpec},
};

#[derive(Debug, Clone, clap::Args)]
pub struct IdentifyArgs {
    /// Universal files of FRFs (dataset 58: any responses and references; pose, window and
    /// axes on ID lines, as `covalid measure --frf` writes them), then optionally the
    /// scenario: the last argument is read as SCENARIO when it ends in .toml or names a
    /// built-in scenario or one under ./scenarios/. The scenario is needed only to place
    /// sensors (--shapes-out, --uff-out); identification needs no model.
    #[arg(required = true, value_name = "FILE.unv... [SCENARIO]")]
    pub inputs: Vec<String>,
    /// The band LO,HI in Hz [default: every line of the records].
    #[arg(long, value_name = "LO_HZ,HI_HZ", value_parser = super::frf::parse_band)]
    pub band: Option<(f64, f64)>,
    /// The highest pLSCF model order (2 to 100; each order has N x references poles).
    #[arg(long, value_name = "N", default_value_t = identify::DEFAULT_MAX_ORDER)]
    pub max_order: usize,
    /// The pose PSI_DEG,THETA_DEG,Z_MM of files without pose ID lines.
    #[arg(long, value_name = "PSI_DEG,THETA_DEG,Z_MM", value_parser = parse_pose, allow_hyphen_values = true)]
    pub pose: Option<PoseSpec>,
    /// Print one JSON object (schema docs/schemas/identify.schema.json) instead of the table.
    #[arg(long)]
    pub json: bool,
    /// The identified frequencies, CSV psi_deg,theta_deg,z_mm,mode,frequency_hz,std_hz (what
    /// `correlate --measured` and `update --measured` read).
    #[arg(long, value_name = "FREQS.csv")]
    pub out: Option<PathBuf>,
    /// The sensors (CSV, see `covalid correlate --help`) whose nodes the shapes are read at;
    /// needed by --shapes-out and --uff-out.
    #[arg(long, value_name = "FILE")]
    pub sensors: Option<PathBuf>,
    /// The real shapes at the sensors, CSV psi_deg,theta_deg,z_mm,mode,sensor,value (what
    /// `--shapes` reads).
    #[arg(long, value_name = "SHAPES.csv", requires = "sensors")]
    pub shapes_out: Option<PathBuf>,
    /// The real shapes at the sensors' nodes as a universal file (164 mm, 15, 55; node vectors
    /// in the base frame, each mode's pose on an ID line; what `--uff` reads).
    #[arg(long, value_name = "MODES.unv", requires = "sensors")]
    pub uff_out: Option<PathBuf>,
    /// The stabilisation chart as a PNG (with several poses, one a pose: NAME-pose<k>.png).
    #[arg(long, value_name = "CHART.png")]
    pub png: Option<PathBuf>,
    #[command(flatten)]
    pub record: RecordArgs,
}

/// Whether `arg` names a scenario rather than a universal file.
fn is_scenario(arg: &str) -> bool {
    arg.ends_with(".toml")
        || scenario::BUILT_IN.iter().any(|(n, _)| *n == arg)
        || (!arg.contains(['/', '\\'])
            && Path::new("scenarios").join(format!("{arg}.toml")).is_file())
}

pub fn run(args: &IdentifyArgs) -> Result<ExitCode, Failure> {
    let mut files: Vec<String> = args.inputs.clone();
    let scenario = match files.last() {
        Some(last) if files.len() > 1 && is_scenario(last) => {
            let s = scenario::load(last).map_err(Failure::input)?;
            files.pop();
            Some(s)
        }
        Some(last) if is_scenario(last) => {
            return Err(Failure::input(anyhow::anyhow!(
                "{last}: a scenario, but no universal file of FRFs was given before it"
            )));
        }
        _ => None,
    };
    if (args.shapes_out.is_some() || args.uff_out.is_some()) && scenario.is_none() {
        return Err(Failure::input(anyhow::anyhow!(
            "--shapes-out and --uff-out need SCENARIO after the files: the sensors are placed on \
             the machine's platform and limbs at each pose by its inverse position"
        )));
    }
    let force = args.record.force;
    let outputs = OutputFiles {
        frequencies: args.out.clone(),
        shapes: args.shapes_out.clone(),
        uff: args.uff_out.clone(),
    };
    // Every output is checked before any work, so a refused run leaves nothing half done.
    for (flag, p) in outputs.named() {
        if p.exists() && !force {
            return Err(Failure::input(anyhow::anyhow!(
                "{flag} {}: already exists; it is kept (pass --force to replace it)",
                p.display()
            )));
        }
    }
    let sensor_file = args
        .sensors
        .as_ref()
        .map_or(String::new(), |p| p.display().to_string());
    let sensors = match &args.sensors {
        Some(p) => {
            let s = measured::read_sensors(p).map_err(|e| Failure::input(anyhow::anyhow!(e)))?;
            if let Some(sc) = &scenario {
                outputs::check_sensors(sc, &sensor_file, &s)
                    .map_err(|e| Failure::input(anyhow::anyhow!(e)))?;
            }
            s
        }
        None => Vec::new(),
    };
    let grouped =
        identify::read_files(&files, args.pose).map_err(|e| Failure::input(anyhow::anyhow!(e)))?;
    let charts: Vec<PathBuf> = match &args.png {
        Some(png) => (0..grouped.len())
            .map(|k| figures::chart_path(png, k, grouped.len()))
            .collect(),
        None => Vec::new(),
    };
    plot::refuse_existing(charts.iter().map(PathBuf::as_path), force).map_err(Failure::input)?;
    let stem = Path::new(&files[0])
        .file_stem()
        .map_or("frfs".into(), |s| s.to_string_lossy().into_owned());
    let sink = args
        .record
        .sink_or(|| crate::record::default_path_named(&format!("{stem}-identify")))?;
    let settings = IdentifySettings {
        band_hz: args.band,
        max_order: args.max_order,
    };
    let poses = identify::identify_poses(grouped, &settings).map_err(|e| match e {
        IdentifyError::Input(m) => Failure::input(anyhow::anyhow!(m)),
        IdentifyError::Internal(m) => Failure::internal(anyhow::anyhow!(m)),
    })?;
    if args.json {
        super::emit_json(&json::report(
            &files,
            scenario.as_ref(),
            args.max_order,
            &poses,
        ))?;
    } else {
        super::emit(&table::table(&files, &poses))?;
    }
    let failed = identify::unidentified_poses(&poses);
    let title = files.join(", ");
    for (p, path) in poses.iter().zip(&charts) {
        plot::stabilisation_png(
            &figures::stabilisation_figure(p, &title, args.max_order),
            path,
            force,
        )
        .map_err(Failure::internal)?;
        eprintln!("stabilisation chart: {}", path.display());
    }
    if !failed.is_empty() {
        eprintln!("{}", identify::no_mode_message(&failed));
    } else {
        outputs::write_outputs(
            &outputs,
            scenario.as_ref(),
            SensorSet {
                file: &sensor_file,
                sensors: &sensors,
            },
            &files,
            &poses,
            force,
            &mut |what, p| eprintln!("{what}: {}", p.display()),
        )
        .map_err(Failure::input)?;
    }
    let (figs, tabs) = figures::recording_figures(&poses, args.max_order);
    let tabs: Vec<(&str, Vec<Vec<usize>>)> =
        tabs.iter().map(|(n, c)| (n.as_str(), c.clone())).collect();
    super::record_args::record_with(sink, &format!("covalid identify {title}"), |rec| {
        crate::record::record_figure_grid(rec, "identify", &figs, &tabs)
    })?;
    Ok(if failed.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(super::EXIT_DISAGREEMENT)
    })
}
