//! `covalid sweep`: the minimum of f1 over the work plane against a design parameter (the
//! paper's Figs. 9 to 11); the computation is `crate::maps::sweep`'s, this parses, calls and
//! prints.

use std::{path::PathBuf, process::ExitCode, time::Instant};

use clap::ValueEnum;

use super::{
    Failure,
    map::{Outputs, grid_from, plan_outputs, pool, progress_bar},
    record_args::{RecordArgs, record_with},
};
use crate::{
    maps::figures::SweepFigure,
    maps::plot,
    maps::sweep::{self, SweepError, SweepKind, SweepSpec},
    maps::workplane::write_output,
    record,
    report::sweep::{FrfDamping, RbRule},
    scenario,
};

#[derive(Debug, Clone, clap::Args)]
pub struct SweepArgs {
    /// Scenario: a built-in name, a TOML file, or a name under ./scenarios/.
    #[arg(default_value = "a3-prototype")]
    pub scenario: String,
    /// Which sweeps.
    #[arg(long, value_enum, default_value_t = SweepKind::All)]
    pub kind: SweepKind,
    /// Grid points per side of each work-plane map (f1min is the minimum over its disc).
    #[arg(long, value_name = "N", default_value_t = 21, value_parser = clap::value_parser!(u32).range(3..=401))]
    pub grid: u32,
    /// Height of the work plane, mm [default: the scenario's workspace.work_plane_z_mm].
    #[arg(long, value_name = "MM", allow_hyphen_values = true)]
    pub z: Option<f64>,
    /// Largest tilt theta, deg [default: the scenario's workspace.theta_max_deg].
    #[arg(long, value_name = "DEG", allow_hyphen_values = true)]
    pub theta_max: Option<f64>,
    /// Smallest lambda.
    #[arg(long, default_value_t = 0.1)]
    pub lambda_min: f64,
    /// Largest lambda.
    #[arg(long, default_value_t = 5.0)]
    pub lambda_max: f64,
    /// Values of lambda, spaced evenly in log lambda (lambda = 1 added when inside).
    #[arg(long, default_value_t = 15, value_parser = clap::value_parser!(u32).range(2..=500))]
    pub lambda_steps: u32,
    /// Smallest r_b, mm.
    #[arg(long, default_value_t = 250.0)]
    pub rb_min: f64,
    /// Largest r_b, mm.
    #[arg(long, default_value_t = 350.0)]
    pub rb_max: f64,
    /// Values of r_b, evenly spaced.
    #[arg(long, default_value_t = 11, value_parser = clap::value_parser!(u32).range(2..=500))]
    pub rb_steps: u32,
    /// How r_p and H follow r_b.
    #[arg(long, value_enum, default_value_t = RbRule::Fixed)]
    pub rb_rule: RbRule,
    /// Elements per limb, overriding the scenario's model.elements_per_limb (2 to 200).
    #[arg(long, value_name = "n", value_parser = clap::value_parser!(u32).range(2..=200))]
    pub elements: Option<u32>,
    /// Worker threads [default: one per core].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub threads: Option<u32>,
    /// Also the largest peak tool-point compliance over each plane, the compliance counterpart
    /// of f1min (`map --frf` on every map; what the dampers do as a lambda sweep scales the
    /// springs is `--frf-damping`).
    #[arg(long)]
    pub frf: bool,
    /// With --frf, the swept joints' dampers: `fixed` keeps them as the scenario gives them (a
    /// joint made stiffer is relatively less damped); `ratio` scales them with sqrt(lambda),
    /// holding each spring-damper's damping ratio. The r_b sweep changes no joint either way.
    #[arg(long, value_enum, default_value_t = FrfDamping::Fixed, requires = "frf")]
    pub frf_damping: FrfDamping,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Folder for sweep.csv, sweep.json, one PNG per figure and sweep.rrd [default: a new
    /// folder logs/<scenario>-sweep-<kind>, with -2, -3, ... rather than reuse one].
    #[arg(long, value_name = "DIR", conflicts_with = "no_files")]
    pub out: Option<PathBuf>,
    /// Write no files (the table or JSON only; a recording only if a flag asks for one).
    #[arg(long)]
    pub no_files: bool,
    #[command(flatten)]
    pub record: RecordArgs,
}

impl SweepArgs {
    fn spec(&self) -> SweepSpec {
        SweepSpec {
            kind: self.kind,
            lambda_min: self.lambda_min,
            lambda_max: self.lambda_max,
            lambda_steps: self.lambda_steps as usize,
            rb_min_mm: self.rb_min,
            rb_max_mm: self.rb_max,
            rb_steps: self.rb_steps as usize,
            rb_rule: self.rb_rule,
            frf: self.frf,
            frf_damping: self.frf_damping,
        }
    }
}

fn failure(e: SweepError) -> Failure {
    match e {
        SweepError::Input(e) => Failure::input(e),
        SweepError::Internal(e) => Failure::internal(e),
    }
}

pub fn run(args: &SweepArgs) -> Result<ExitCode, Failure> {
    let mut scenario = scenario::load(&args.scenario).map_err(Failure::input)?;
    if let Some(n) = args.elements {
        scenario.params.mesh.elements_per_limb = n as usize;
    }
    let grid = grid_from(&scenario, args.z, args.theta_max, args.grid)?;
    let spec = args.spec();
    let curves = sweep::curves(&scenario, grid, &spec).map_err(failure)?;
    let kind = args
        .kind
        .to_possible_value()
        .map_or_else(String::new, |v| v.get_name().to_owned());
    let stem = format!("{}-sweep-{kind}", scenario.name);
    let mut figure_names: Vec<&str> = Vec::new();
    for c in &curves {
        if !figure_names.contains(&c.figure) {
            figure_names.push(c.figure);
        }
    }
    let mut names = vec!["sweep.csv".to_string(), "sweep.json".to_string()];
    for n in &figure_names {
        names.push(format!("sweep-{n}.png"));
        if args.frf {
            names.push(format!("sweep-{n}-compliance.png"));
        }
    }
    if args.frf && !crate::verification::response::is_damped(&scenario) {
        return Err(Failure::input(anyhow::anyhow!(
            "--frf: scenario {} has no damping anywhere, so the compliance is infinite at every \
             mode: give the joints' components dampers or the bodies [limb.body_damping] \
             (docs/machine-spec.md §7)",
            scenario.name
        )));
    }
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
        "sweep.rrd",
    )?;

    let pool = pool(args.threads)?;
    let per_map = grid.points().map_err(Failure::input)?.len();
    let maps: usize = curves.iter().map(|c| c.x.len()).sum::<usize>() + 1;
    let bar = progress_bar(
        (maps * per_map * if args.frf { 2 } else { 1 }) as u64,
        "sweep",
    );
    let started = Instant::now();
    let report = pool
        .install(|| sweep::sweep(&scenario, grid, &spec, &curves, &|| bar.inc(1)))
        .map_err(failure)?;
    let elapsed = started.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let text = if args.json {
        serde_json::to_string_pretty(&report).map_err(Failure::internal)? + "\n"
    } else {
        sweep::table(&report, maps, per_map, elapsed)
    };
    super::emit(&text)?;
    let figs = sweep::figures(&report, &scenario);
    if let Some(dir) = &out_dir {
        let force = args.record.force;
        sweep::write_csv(&report, &files[0], force).map_err(Failure::internal)?;
        let json = serde_json::to_string_pretty(&report).map_err(Failure::internal)? + "\n";
        write_output(&files[1], &json, force).map_err(Failure::internal)?;
        for (i, (_, fig)) in figs.iter().enumerate() {
            plot::sweep_png(fig, &files[2 + i], force).map_err(Failure::internal)?;
        }
        eprintln!("files: {}", dir.display());
    }
    let only: Vec<SweepFigure> = figs.into_iter().map(|(_, f)| f).collect();
    record_with(sink, &format!("covalid sweep {}", scenario.name), |rec| {
        record::log_metadata(rec, &scenario)?;
        record::record_sweep(rec, &only)
    })?;
    Ok(ExitCode::SUCCESS)
}
