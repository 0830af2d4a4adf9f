//! `covalid lobes`: milling stability lobes (zero-order method) from the FE model's
//! tool-point FRF at one pose, or the absolute stability limit over the work plane (`--map`).
//! The work is in `machining::stability` and `machining::stability_map`, the report and the
//! tables in `machining::report`; this file parses, calls and prints.

use std::{path::PathBuf, process::ExitCode, time::Instant};

use anyhow::anyhow;

use super::{Failure, map, parse_pose};
use crate::machining::report::DEFAULT_LOBES;
use crate::{
    machining::{
        cut::CutSpec,
        lobes::LobesError,
        report::{self as lobes_report, LobesRequest},
        stability::{StabilityError, feed_rad},
        stability_map::{LobesMapSpec, lobes_map},
    },
    maps::{
        plot, text,
        workplane::{fresh_output_dir, prepare_output, write_output},
    },
    report::lobes::LobesReport,
    scenario::{self, PoseSpec},
};

#[derive(Debug, Clone, clap::Args)]
pub struct LobesArgs {
    /// Scenario: a built-in name, a TOML file, or a name under ./scenarios/.
    #[arg(default_value = "a3-prototype")]
    pub scenario: String,
    /// Pose as PSI_DEG,THETA_DEG,Z_MM [default: 0,0,H_max of the scenario].
    #[arg(long, value_name = "PSI_DEG,THETA_DEG,Z_MM", value_parser = parse_pose, allow_hyphen_values = true, conflicts_with = "map")]
    pub pose: Option<PoseSpec>,
    /// Teeth of the cutter, evenly pitched (1 to 100).
    #[arg(long, value_name = "N")]
    pub teeth: usize,
    /// Cutter diameter, mm (0.1 to 1000). Cutting data only: the zero-order method takes the
    /// immersion as angles and uses no other geometry of the cutter.
    #[arg(long, value_name = "D", allow_hyphen_values = true)]
    pub diameter_mm: f64,
    /// Tangential cutting coefficient K_t, N/mm^2 (1 to 10000).
    #[arg(long, value_name = "KT", allow_hyphen_values = true)]
    pub kt_n_per_mm2: f64,
    /// Radial-to-tangential coefficient ratio K_r = K_rc / K_tc (0 to 10).
    #[arg(long, value_name = "KR", allow_hyphen_values = true)]
    pub kr: f64,
    /// Entry and exit angles, deg, from the cutter frame's +y (normal to the feed) in the
    /// direction of rotation: 0,180 slotting, 0,90 half-immersion up-milling, 90,180
    /// half-immersion down-milling.
    #[arg(long, value_name = "START_DEG,EXIT_DEG", value_parser = parse_pair, allow_hyphen_values = true)]
    pub immersion: (f64, f64),
    /// Feed direction, deg, from the platform's u axis about w (the tool axis).
    #[arg(
        long,
        value_name = "F",
        default_value_t = 0.0,
        allow_hyphen_values = true
    )]
    pub feed_deg: f64,
    /// Spindle-speed range of the envelope, rev/min [default: 60 f*/(N K) to 1.5 n0*, f* the
    /// chatter frequency of the absolute limit, n0* lobe 0's speed there, K the lobes drawn].
    #[arg(long, value_name = "MIN,MAX", value_parser = parse_pair, allow_hyphen_values = true, conflicts_with = "map")]
    pub rpm: Option<(f64, f64)>,
    /// Lobes drawn, k = 0 .. K-1 (1 to 50).
    #[arg(long, value_name = "K", default_value_t = DEFAULT_LOBES, value_parser = clap::value_parser!(u32).range(1..=50))]
    pub lobes: u32,
    /// Chatter-frequency lines per half-power bandwidth of the narrowest mode in the band
    /// (2 to 1000; the absolute limit reads at most 1/(2 L^2) high: 0.5 % at 10).
    #[arg(long, value_name = "L", default_value_t = 10.0)]
    pub lines_per_bandwidth: f64,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Write the lobes (a_lim mm against rpm) as PNG to this path [default: none].
    #[arg(long, value_name = "FILE", conflicts_with = "map")]
    pub png: Option<PathBuf>,
    /// Overwrite existing files (the PNG, or the map's files).
    #[arg(long)]
    pub force: bool,
    /// The absolute limit at every pose of the work plane instead of one pose's lobes.
    #[arg(long)]
    pub map: bool,
    /// With --map: height of the work plane, mm [default: the scenario's work plane].
    #[arg(long, value_name = "MM", allow_hyphen_values = true, requires = "map")]
    pub z: Option<f64>,
    /// With --map: largest tilt theta, deg [default: the scenario's theta_max_deg].
    #[arg(long, value_name = "DEG", allow_hyphen_values = true, requires = "map")]
    pub theta_max: Option<f64>,
    /// With --map: grid points per side (3 to 401; 11 by default: 97 poses, each solved at
    /// two meshes with some two thousand FRF lines, about 2 s of one core a pose, so some
    /// 3 minutes on two cores).
    #[arg(long, value_name = "N", default_value_t = 11, value_parser = clap::value_parser!(u32).range(3..=401))]
    pub grid: u32,
    /// With --map: elements per limb, overriding the scenario's (2 to 200).
    #[arg(long, value_name = "n", value_parser = clap::value_parser!(u32).range(2..=200))]
    pub elements: Option<u32>,
    /// With --map: worker threads [default: one per core].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub threads: Option<u32>,
    /// With --map: leave the poses marked unreachable out of the extremes.
    #[arg(long, requires = "map")]
    pub exclude_unreachable: bool,
    /// With --map: folder for lobes-map.csv, lobes-map.json, lobes-map.png [default: a new
    /// folder logs/<scenario>-lobes-map-z<..>-theta<..>-grid<..>].
    #[arg(
        long,
        value_name = "DIR",
        requires = "map",
        conflicts_with = "no_files"
    )]
    pub out: Option<PathBuf>,
    /// With --map: write no files.
    #[arg(long, requires = "map")]
    pub no_files: bool,
}

/// Parse `A,B` into two numbers (clap value parser).
fn parse_pair(s: &str) -> Result<(f64, f64), String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let [a, b] = parts.as_slice() else {
        return Err(format!(
            "{s:?}: expected two comma-separated numbers, got {} part(s)",
            parts.len()
        ));
    };
    let num = |t: &str| {
        t.parse::<f64>()
            .map_err(|_| format!("{t:?} is not a number"))
    };
    Ok((num(a)?, num(b)?))
}

fn cut_error(e: LobesError) -> Failure {
    Failure::input(anyhow!(e))
}

fn stability_failure(e: StabilityError) -> Failure {
    if e.is_input() {
        Failure::input(anyhow!(e))
    } else {
        Failure::internal(anyhow!(e))
    }
}

impl LobesArgs {
    /// The flags as the library's request.
    fn request(&self) -> LobesRequest {
        LobesRequest {
            cut: CutSpec {
                teeth: self.teeth,
                diameter_mm: self.diameter_mm,
                kt_n_per_mm2: self.kt_n_per_mm2,
                kr: self.kr,
                start_deg: self.immersion.0,
                exit_deg: self.immersion.1,
            },
            feed_deg: self.feed_deg,
            rpm: self.rpm,
            lobes: self.lobes,
            lines_per_bandwidth: self.lines_per_bandwidth,
        }
    }
}

/// The report of one pose's lobes.
pub fn report(args: &LobesArgs) -> Result<LobesReport, Failure> {
    let request = args.request();
    let checked = request.check().map_err(cut_error)?;
    let scenario = scenario::load(&args.scenario).map_err(Failure::input)?;
    let pose = match args.pose {
        Some(p) => scenario::validate_cli_pose(&scenario, p).map_err(Failure::input)?,
        None => scenario.home_pose(),
    };
    lobes_report::pose_report(&scenario, pose, &request, &checked).map_err(stability_failure)
}

pub fn run(args: &LobesArgs) -> Result<ExitCode, Failure> {
    if args.map {
        return run_map(args);
    }
    if let Some(png) = &args.png
        && png.exists()
        && !args.force
    {
        return Err(Failure::input(anyhow!(
            "--png {} exists: it is kept (say --force to overwrite)",
            png.display()
        )));
    }
    let r = report(args)?;
    if let Some(png) = &args.png {
        plot::lobes_png(&lobes_report::figure(&r), png, args.force).map_err(Failure::internal)?;
        if !args.json {
            eprintln!("wrote {}", png.display());
        }
    }
    if args.json {
        super::emit_json(&r)?;
    } else {
        super::emit(&lobes_report::table(&r))?;
    }
    Ok(ExitCode::SUCCESS)
}

fn run_map(args: &LobesArgs) -> Result<ExitCode, Failure> {
    let request = args.request();
    let checked = request.check().map_err(cut_error)?;
    let mut scenario = scenario::load(&args.scenario).map_err(Failure::input)?;
    if let Some(n) = args.elements {
        scenario.params.mesh.elements_per_limb = n as usize;
    }
    let grid = map::grid_from(&scenario, args.z, args.theta_max, args.grid)?;
    let spec = LobesMapSpec {
        grid,
        feed_rad: feed_rad(args.feed_deg),
        scan: lobes_report::scan_for(&scenario, &checked.scan),
        exclude_unreachable: args.exclude_unreachable,
    };
    let dir = (!args.no_files).then(|| {
        args.out
            .clone()
            .unwrap_or_else(|| fresh_output_dir(&text::stem(&scenario, "lobes-map", &grid)))
    });
    let files: Vec<PathBuf> = dir
        .as_ref()
        .map(|d| lobes_report::MAP_FILES.iter().map(|n| d.join(n)).collect())
        .unwrap_or_default();
    if let Some(d) = &dir {
        prepare_output(d, &files, args.force).map_err(|e| Failure::input(anyhow!(e)))?;
    }

    let pool = map::pool(args.threads)?;
    let total = grid.points().map_err(Failure::input)?.len();
    let bar = map::progress_bar(total as u64, "lobes map");
    let marker = crate::maps::reach::marker(&scenario).map_err(Failure::input)?;
    let started = Instant::now();
    let m = pool
        .install(|| {
            lobes_map(&scenario.params, &checked.cutting, &spec, &marker, &|| {
                bar.inc(1)
            })
        })
        .map_err(|e| {
            if e.source.is_input() {
                Failure::input(anyhow!(e))
            } else {
                Failure::internal(anyhow!(e))
            }
        })?;
    let seconds = started.elapsed().as_secs_f64();
    bar.finish_and_clear();

    let cut = request.cut_report(&checked.cutting);
    let caveat = cut.caveat.clone();
    let report = m.report(&scenario, cut, scenario.params.mesh.elements_per_limb);
    let json = serde_json::to_string_pretty(&report).map_err(Failure::internal)? + "\n";
    if args.json {
        super::emit(&json)?;
    } else {
        super::emit(&lobes_report::map_table(
            &scenario,
            &m,
            caveat.as_deref(),
            pool.current_num_threads(),
            seconds,
        ))?;
    }
    if let Some(d) = &dir {
        m.write_csv(&files[0], args.force)
            .map_err(Failure::internal)?;
        write_output(&files[1], &json, args.force).map_err(Failure::internal)?;
        match plot::map_png(&m.figure(&scenario.name), 0, &files[2], args.force) {
            Ok(()) => {}
            Err(plot::PlotError::Figure(e)) => eprintln!("no PNG: {e}"),
            Err(e) => return Err(Failure::internal(e)),
        }
        eprintln!("files: {}", d.display());
    }
    Ok(ExitCode::SUCCESS)
}
