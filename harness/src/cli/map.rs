//! `covalid map`: the lowest K frequencies over the work plane (the paper's Fig. 8), as a
//! table or JSON on stdout, and as CSV, JSON, one PNG per mode and a recording in a folder.

use std::{path::PathBuf, process::ExitCode, time::Instant};

use covalid_model::workplane::Grid;

use super::{
    Failure,
    record_args::{RecordArgs, record_with},
};
use crate::{
    maps::{
        plot, text,
        workplane::{MapSpec, compute_map, fresh_output_dir, prepare_output, write_output},
    },
    record,
    scenario::{self, Scenario},
};

#[derive(Debug, Clone, clap::Args)]
pub struct MapArgs {
    /// Scenario: a built-in name, a TOML file, or a name under ./scenarios/.
    #[arg(default_value = "a3-prototype")]
    pub scenario: String,
    /// Height of the work plane, mm [default: the scenario's workspace.work_plane_z_mm].
    #[arg(long, value_name = "MM", allow_hyphen_values = true)]
    pub z: Option<f64>,
    /// Largest tilt theta, deg [default: the scenario's workspace.theta_max_deg].
    #[arg(long, value_name = "DEG", allow_hyphen_values = true)]
    pub theta_max: Option<f64>,
    /// Grid points per side: N x N over [-theta_max, theta_max]^2, the disc theta <= theta_max
    /// kept (odd N puts a point on theta = 0).
    #[arg(long, value_name = "N", default_value_t = 41, value_parser = clap::value_parser!(u32).range(3..=401))]
    pub grid: u32,
    /// Lowest modes per pose.
    #[arg(long, value_name = "K", default_value_t = 2, value_parser = clap::value_parser!(u32).range(1..=12))]
    pub modes: u32,
    /// Elements per limb, overriding the scenario's model.elements_per_limb (2 to 200).
    #[arg(long, value_name = "n", value_parser = clap::value_parser!(u32).range(2..=200))]
    pub elements: Option<u32>,
    /// Worker threads [default: one per core].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub threads: Option<u32>,
    /// Leave the poses marked unreachable out of the minima and maxima (they stay in the
    /// files, marked).
    #[arg(long)]
    pub exclude_unreachable: bool,
    /// Map the tool point's dynamic compliance instead of the frequencies: per pose the
    /// largest |H| and the most negative Re H along the tool frame's x, y, z (receptance,
    /// m/N), written as compliance.csv, compliance.json and one PNG per quantity.
    #[arg(long)]
    pub frf: bool,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Folder for map.csv, map.json, map-f<j>.png and map.rrd [default: a new folder
    /// logs/<scenario>-map-z<..>-theta<..>-grid<..>, with -2, -3, ... rather than reuse one].
    #[arg(long, value_name = "DIR", conflicts_with = "no_files")]
    pub out: Option<PathBuf>,
    /// Write no files (the table or JSON only; a recording only if a flag asks for one).
    #[arg(long)]
    pub no_files: bool,
    #[command(flatten)]
    pub record: RecordArgs,
}

/// The plane and grid of a map from the flags and the scenario, validated.
pub(super) fn grid_from(
    scenario: &Scenario,
    z: Option<f64>,
    theta_max: Option<f64>,
    points_per_side: u32,
) -> Result<Grid, Failure> {
    let z_mm = z.unwrap_or(scenario.h_max_m * 1e3);
    let length_mm = scenario
        .params
        .machine
        .limbs
        .iter()
        .map(|l| l.body.length_m)
        .fold(0.0, f64::max)
        * 1e3;
    if !(z_mm.is_finite() && z_mm > 0.0 && z_mm < 2.0 * length_mm) {
        return Err(Failure::input(anyhow::anyhow!(
            "--z = {z_mm} is not allowed: the plane's height must lie between 0 and twice the \
             longest limb's length, {} mm (beyond it no limb reaches)",
            2.0 * length_mm
        )));
    }
    let theta_max_deg = theta_max.unwrap_or(crate::scenario::ranges::deg(scenario.theta_max_rad));
    if !(theta_max_deg.is_finite() && theta_max_deg > 0.0 && theta_max_deg < 90.0) {
        return Err(Failure::input(anyhow::anyhow!(
            "--theta-max = {theta_max_deg} is not allowed: a tilt above 0 and below 90 deg"
        )));
    }
    Ok(Grid {
        z_m: z_mm * 1e-3,
        theta_max_rad: theta_max_deg.to_radians(),
        points_per_side: points_per_side as usize,
    })
}

/// Where a map or sweep writes: its folder (none with `--no-files`), the files in it, and the
/// recording's sink. Every path is checked before any work is done.
pub(super) struct Outputs {
    pub dir: Option<PathBuf>,
    pub files: Vec<PathBuf>,
    pub sink: Option<record::Sink>,
}

/// Plan the outputs: `names` in the folder `out` (or a fresh `logs/<stem>`), `rrd_name` as the
/// default recording there; an existing file is refused without `--force`.
pub(super) fn plan_outputs(
    no_files: bool,
    out: Option<&PathBuf>,
    rec: &RecordArgs,
    stem: &str,
    names: &[String],
    rrd_name: &str,
) -> Result<Outputs, Failure> {
    let dir = (!no_files).then(|| out.cloned().unwrap_or_else(|| fresh_output_dir(stem)));
    let files: Vec<PathBuf> = match &dir {
        None => Vec::new(),
        Some(d) => names.iter().map(|n| d.join(n)).collect(),
    };
    let default_rrd = dir.as_ref().map(|d| d.join(rrd_name));
    if let Some(d) = &dir {
        let mut all = files.clone();
        if rec.rrd.is_none() && !rec.no_rrd {
            all.extend(default_rrd.clone());
        }
        prepare_output(d, &all, rec.force).map_err(|e| Failure::input(anyhow::anyhow!(e)))?;
    }
    let explicit = rec.rrd.is_some() || rec.connect.is_some() || rec.spawn;
    let sink = match &default_rrd {
        Some(p) => rec.sink_or(|| p.clone())?,
        // --no-files: a recording only where a flag sends it (the default is then unused).
        None if explicit => rec.sink_or(|| PathBuf::from(format!("{stem}.rrd")))?,
        None => None,
    };
    Ok(Outputs { dir, files, sink })
}

/// A rayon pool of `threads` workers (default: rayon's, one per core).
pub(super) fn pool(threads: Option<u32>) -> Result<rayon::ThreadPool, Failure> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(t) = threads {
        b = b.num_threads(t as usize);
    }
    b.build().map_err(Failure::internal)
}

/// A progress bar on stderr (drawn only when stderr is a terminal).
pub(super) fn progress_bar(len: u64, what: &str) -> indicatif::ProgressBar {
    progress_bar_of(len, what, "poses")
}

/// A progress bar on stderr counting `unit` (drawn only when stderr is a terminal).
pub(super) fn progress_bar_of(len: u64, what: &str, unit: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len);
    if let Ok(style) = indicatif::ProgressStyle::with_template(&format!(
        "{{msg}} [{{bar:40}}] {{pos}}/{{len}} {unit}, {{elapsed}} (eta {{eta}})"
    )) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message(what.to_string());
    bar
}

pub fn run(args: &MapArgs) -> Result<ExitCode, Failure> {
    let mut scenario = scenario::load(&args.scenario).map_err(Failure::input)?;
    if let Some(n) = args.elements {
        scenario.params.mesh.elements_per_limb = n as usize;
    }
    let grid = grid_from(&scenario, args.z, args.theta_max, args.grid)?;
    if args.frf {
        return run_compliance(args, &scenario, grid);
    }
    let spec = MapSpec {
        grid,
        modes: args.modes as usize,
        exclude_unreachable: args.exclude_unreachable,
    };
    let stem = text::stem(&scenario, "map", &grid);
    let names = text::map_files(spec.modes);
    let Outputs {
        dir: out_dir,
        files,
        sink,
    } = plan_outputs(
        args.no_files,
        args.out.as_ref(),
        &args.record,
        &stem,
        &names,
        "map.rrd",
    )?;

    let pool = pool(args.threads)?;
    let points_total = grid.points().map_err(Failure::input)?.len();
    let bar = progress_bar(points_total as u64, "map");
    let marker = crate::maps::reach::marker(&scenario).map_err(Failure::input)?;
    let started = Instant::now();
    let map = pool
        .install(|| compute_map(&scenario.params, &spec, &marker, &|| bar.inc(1)))
        .map_err(map_failure)?;
    let elapsed = started.elapsed().as_secs_f64();
    bar.finish_and_clear();

    let report = map.report(&scenario, scenario.params.mesh.elements_per_limb);
    let text = if args.json {
        serde_json::to_string_pretty(&report).map_err(Failure::internal)? + "\n"
    } else {
        text::map_table(&scenario, &map, pool.current_num_threads(), elapsed)
    };
    super::emit(&text)?;
    if let Some(dir) = &out_dir {
        let force = args.record.force;
        map.write_csv(&files[0], force).map_err(Failure::internal)?;
        let json = serde_json::to_string_pretty(&report).map_err(Failure::internal)? + "\n";
        write_output(&files[1], &json, force).map_err(Failure::internal)?;
        let figure = map.figure(&scenario.name);
        if map.extremes().is_none() {
            eprintln!("no PNG plots: every pose is marked unreachable and excluded");
        } else {
            for j in 0..spec.modes {
                plot::map_png(&figure, j, &files[2 + j], force).map_err(Failure::internal)?;
            }
        }
        eprintln!("files: {}", dir.display());
    }
    let figure = map.figure(&scenario.name);
    record_with(sink, &format!("covalid map {}", scenario.name), |rec| {
        record::log_metadata(rec, &scenario)?;
        record::record_map(rec, &figure)
    })?;
    Ok(ExitCode::SUCCESS)
}

/// A map that stopped: bad input when the plane reaches an unusable pose, else internal.
fn map_failure(e: crate::maps::workplane::MapError) -> Failure {
    if e.is_input() {
        Failure::input(anyhow::anyhow!(
            "--z / --theta-max: the map reaches an unusable pose: {e}"
        ))
    } else {
        Failure::internal(e)
    }
}

/// `map --frf`: the compliance map.
fn run_compliance(args: &MapArgs, scenario: &Scenario, grid: Grid) -> Result<ExitCode, Failure> {
    use crate::maps::compliance::{self, NAMES};
    if !crate::verification::response::is_damped(scenario) {
        return Err(Failure::input(anyhow::anyhow!(
            "scenario {}: no damping anywhere, so the compliance is infinite at every mode: give \
             the joints' components dampers or the bodies [limb.body_damping] \
             (docs/machine-spec.md §7)",
            scenario.name
        )));
    }
    let stem = text::stem(scenario, "compliance", &grid);
    let names = text::compliance_files();
    let Outputs {
        dir: out_dir,
        files,
        sink,
    } = plan_outputs(
        args.no_files,
        args.out.as_ref(),
        &args.record,
        &stem,
        &names,
        "compliance.rrd",
    )?;
    let pool = pool(args.threads)?;
    let points_total = grid.points().map_err(Failure::input)?.len();
    let bar = progress_bar(points_total as u64, "compliance map");
    let marker = crate::maps::reach::marker(scenario).map_err(Failure::input)?;
    let started = Instant::now();
    let map = pool
        .install(|| {
            compliance::compute(
                &scenario.params,
                grid,
                args.exclude_unreachable,
                &marker,
                &|| bar.inc(1),
            )
        })
        .map_err(map_failure)?;
    let elapsed = started.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let report = map.report(scenario);
    let figure = map.figure(&scenario.name);
    let text = if args.json {
        serde_json::to_string_pretty(&report).map_err(Failure::internal)? + "\n"
    } else {
        text::compliance_table(
            scenario,
            &grid,
            &map,
            &figure,
            pool.current_num_threads(),
            elapsed,
        )
    };
    super::emit(&text)?;
    if let Some(dir) = &out_dir {
        let force = args.record.force;
        map.write_csv(&files[0], force).map_err(Failure::internal)?;
        let json = serde_json::to_string_pretty(&report).map_err(Failure::internal)? + "\n";
        write_output(&files[1], &json, force).map_err(Failure::internal)?;
        for j in 0..NAMES.len() {
            plot::map_png(&figure, j, &files[2 + j], force).map_err(Failure::internal)?;
        }
        eprintln!("files: {}", dir.display());
    }
    record_with(
        sink,
        &format!("covalid map --frf {}", scenario.name),
        |rec| {
            record::log_metadata(rec, scenario)?;
            record::record_map(rec, &figure)
        },
    )?;
    Ok(ExitCode::SUCCESS)
}
