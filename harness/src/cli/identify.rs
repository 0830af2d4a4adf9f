//! `covalid identify FILE.unv... [SCENARIO]`: modal identification of measured FRFs (see
//! [`crate::identify`]): parse, identify every pose, print, write the files asked for.

use std::{
    path::{Path, PathBuf},
    process::ExitCode,
};

use super::{Failure, out, parse_pose, record_args::RecordArgs};
use crate::{
    calibration::{
        frf_ids, measured,
        uff58::{self},
    },
    identify::{self, IdentifyError, IdentifySettings, PoseIdentification, figures, json, outputs},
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

/// The PNG of pose `k` of `n`.
fn png_path(base: &Path, k: usize, n: usize) -> PathBuf {
    if n == 1 {
        return base.to_path_buf();
    }
    let stem = base
        .file_stem()
        .map_or("chart".into(), |s| s.to_string_lossy().into_owned());
    let ext = base
        .extension()
        .map_or("png".into(), |s| s.to_string_lossy().into_owned());
    base.with_file_name(format!("{stem}-pose{}.{ext}", k + 1))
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
    // Every output is checked before any work, so a refused run leaves nothing half done.
    let mut planned: Vec<(&str, PathBuf)> = Vec::new();
    for (flag, p) in [
        ("--out", &args.out),
        ("--shapes-out", &args.shapes_out),
        ("--uff-out", &args.uff_out),
    ] {
        if let Some(p) = p {
            planned.push((flag, p.clone()));
        }
    }
    for (flag, p) in &planned {
        if p.exists() && !force {
            return Err(Failure::input(anyhow::anyhow!(
                "{flag} {}: already exists; it is kept (pass --force to replace it)",
                p.display()
            )));
        }
    }
    let sensors = match &args.sensors {
        Some(p) => {
            let s = measured::read_sensors(p).map_err(|e| Failure::input(anyhow::anyhow!(e)))?;
            if let Some(sc) = &scenario {
                outputs::check_sensors(sc, &p.display().to_string(), &s)
                    .map_err(|e| Failure::input(anyhow::anyhow!(e)))?;
            }
            s
        }
        None => Vec::new(),
    };
    let mut read = Vec::with_capacity(files.len());
    for f in &files {
        let records =
            uff58::read58(Path::new(f)).map_err(|e| Failure::input(anyhow::anyhow!(e)))?;
        read.push((f.clone(), records));
    }
    let grouped =
        identify::group(&read, args.pose).map_err(|e| Failure::input(anyhow::anyhow!(e)))?;
    if let Some(png) = &args.png {
        let paths: Vec<PathBuf> = (0..grouped.len())
            .map(|k| png_path(png, k, grouped.len()))
            .collect();
        plot::refuse_existing(paths.iter().map(PathBuf::as_path), force).map_err(Failure::input)?;
    }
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
    let mut poses: Vec<PoseIdentification> = Vec::with_capacity(grouped.len());
    for g in grouped {
        let p = identify::identify_pose(g, &settings).map_err(|e| match e {
            IdentifyError::Input(m) => Failure::input(anyhow::anyhow!(m)),
            IdentifyError::Internal(m) => Failure::internal(anyhow::anyhow!(m)),
        })?;
        poses.push(p);
    }
    let report = json::report(&files, scenario.as_ref(), args.max_order, &poses);
    if args.json {
        super::emit_json(&report)?;
    } else {
        print_table(&files, &poses);
    }
    let failed: Vec<String> = poses
        .iter()
        .filter(|p| !p.id.modes.iter().any(identify::locatable))
        .map(|p| frf_ids::pose_line(&p.frfs.pose))
        .collect();
    let title = files.join(", ");
    if let Some(png) = &args.png {
        for (k, p) in poses.iter().enumerate() {
            let path = png_path(png, k, poses.len());
            plot::stabilisation_png(
                &figures::stabilisation_figure(p, &title, args.max_order),
                &path,
                force,
            )
            .map_err(Failure::internal)?;
            eprintln!("stabilisation chart: {}", path.display());
        }
    }
    if !failed.is_empty() {
        eprintln!(
            "no mode identified at {}: no pole was stable (frequency, damping and vector \
             agreeing with the previous order) over at least {} of the orders, or none that was \
             located to half its frequency; nothing is written as measured modes. Try a wider \
             band, a higher --max-order, or look at the chart (--png)",
            failed.join("; "),
            covalid_numerics::identification::SelectionParams::default().min_order_share
        );
    } else {
        write_outputs(args, scenario.as_ref(), &sensors, &files, &poses, force)?;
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

fn write_outputs(
    args: &IdentifyArgs,
    scenario: Option<&scenario::Scenario>,
    sensors: &[measured::Sensor],
    files: &[String],
    poses: &[PoseIdentification],
    force: bool,
) -> Result<(), Failure> {
    let sensor_file = args
        .sensors
        .as_ref()
        .map_or(String::new(), |p| p.display().to_string());
    // Everything computed first, so a refusal (a sensor's node not measured) writes nothing.
    let shapes = match (&args.shapes_out, scenario) {
        (Some(_), Some(s)) => Some(
            outputs::sensor_shapes(poses, s, sensors, &sensor_file)
                .map_err(|e| Failure::input(anyhow::anyhow!(e)))?,
        ),
        _ => None,
    };
    let uff = match (&args.uff_out, scenario) {
        (Some(_), Some(s)) => Some(
            outputs::uff_modes(poses, s, sensors, &sensor_file)
                .map_err(|e| Failure::input(anyhow::anyhow!(e)))?,
        ),
        _ => None,
    };
    if let Some(p) = &args.out {
        measured::write_frequencies_as(p, &outputs::measured_modes(poses), force)
            .map_err(Failure::input)?;
        eprintln!("frequencies: {}", p.display());
    }
    if let (Some(p), Some(shapes)) = (&args.shapes_out, shapes) {
        measured::write_shapes_as(p, sensors, &shapes, force).map_err(Failure::input)?;
        eprintln!("shapes: {}", p.display());
    }
    if let (Some(p), Some((nodes, modes))) = (&args.uff_out, uff) {
        crate::calibration::uff::write_as(
            p,
            &nodes,
            &modes,
            &format!("identified (covalid identify {})", files.join(" ")),
            force,
        )
        .map_err(Failure::input)?;
        eprintln!("shapes (universal file): {}", p.display());
    }
    Ok(())
}

fn multiplicity(m: &covalid_numerics::identification::IdentifiedMode) -> String {
    use covalid_numerics::identification::Multiplicity as M;
    match m.multiplicity {
        M::Single {
            singular_value_ratio,
        } => format!("single ({singular_value_ratio:.3})"),
        M::ProbablyCoincident {
            singular_value_ratio,
        } => format!("TWO? ({singular_value_ratio:.3})"),
        M::Undetermined => "- (1 ref)".into(),
    }
}

fn print_table(files: &[String], poses: &[PoseIdentification]) {
    out!(
        "{}: {} pose(s), receptance (m/N) at each record's s, e^(i w t)",
        files.join(", "),
        poses.len()
    );
    for p in poses {
        let f = &p.frfs;
        let s = &f.receptance;
        out!();
        out!(
            "== {}: {} responses x {} references ({}), {} lines {:.3} to {:.3} Hz, axes {}",
            frf_ids::pose_line(&f.pose),
            s.outputs,
            s.inputs,
            f.outputs
                .iter()
                .map(|d| d.name())
                .collect::<Vec<_>>()
                .join(" "),
            p.band_lines,
            p.band_hz.0,
            p.band_hz.1,
            match f.axes {
                frf_ids::Axes::Tool => "tool",
                frf_ids::Axes::Base => "base",
            }
        );
        out!("window: {}", identify::window_sentence(f.window));
        let d = &p.id.diagram;
        out!(
            "diagram: orders {} to {}, {} poles kept ({} stable), {} dropped as not physical",
            d.orders.first().copied().unwrap_or(0),
            d.orders.last().copied().unwrap_or(0),
            d.poles.len(),
            d.poles
                .iter()
                .filter(|q| q.status == covalid_numerics::identification::PoleStatus::Stable)
                .count(),
            d.dropped
        );
        if p.id.modes.is_empty() {
            out!("no mode identified: no pole stabilised over enough orders");
            continue;
        }
        out!(
            "mode    freq Hz     std Hz  zeta %   +/- %     MPC  MPD deg  orders (share)   multiplicity"
        );
        for (k, m) in p.id.modes.iter().enumerate() {
            out!(
                "{:>4} {:>10.4} {:>10.2e} {:>7.3} {:>7.3} {:>7.4} {:>8.2}  {:>3}-{:<3} ({:.2})   {}",
                k + 1,
                m.freq_hz,
                identify::measurement_std_hz(m),
                100.0 * m.damping_ratio,
                100.0 * m.fit_std_damping.unwrap_or(m.std_damping),
                m.shape.mpc,
                m.shape.mpd_deg,
                m.selection.orders.0,
                m.selection.orders.1,
                m.selection.order_share,
                multiplicity(m)
            );
        }
        let loose: Vec<String> =
            p.id.modes
                .iter()
                .enumerate()
                .filter(|(_, m)| !identify::locatable(m))
                .map(|(k, m)| {
                    format!(
                        "{} ({:.3} Hz +/- {:.3})",
                        k + 1,
                        m.freq_hz,
                        identify::measurement_std_hz(m)
                    )
                })
                .collect();
        if !loose.is_empty() {
            out!(
                "not located (std over half the frequency; not written to the files): {}",
                loose.join(", ")
            );
        }
        let fr: Vec<f64> = p.id.frac.iter().copied().collect();
        let (lo, hi) = fr
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        out!("FRAC of the FRFs against the identified model: {lo:.5} to {hi:.5}");
    }
    out!();
    out!(
        "std Hz: the spread over the orders and the fit's standard deviation in quadrature (at \
         least 1e-6 of the frequency), as written to --out; zeta and +/- in percent; TWO?: the \
         residue matrix is not rank one (probably two coincident modes)."
    );
}
