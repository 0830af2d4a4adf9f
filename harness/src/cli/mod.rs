//! The `covalid` command line: clap derive, one subcommand a job.
//!
//! Exit codes a CI gate can trust: 0 success (agreement), 1 disagreement, 2 bad input (flags,
//! scenario, pose, paths), 3 an internal failure (a bug, or a solver that did not converge).

mod check;
mod convert;
mod correlate;
mod correlate_frf;
mod frf;
mod identify;
mod lobes;
mod map;
mod measure;
mod measured_args;
mod modes;
mod record_args;
pub mod run;
mod sensitivity;
mod study;
mod sweep;
mod update;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

pub use crate::failure::{Failure, validation_failure};

/// Exit code for a disagreement between the models.
pub const EXIT_DISAGREEMENT: u8 = 1;
/// Exit code for bad input.
pub const EXIT_BAD_INPUT: u8 = 2;
/// Exit code for an internal failure.
pub const EXIT_INTERNAL: u8 = 3;

/// covalid: the FE substructure model of a parallel kinematic module (the A3 spindle head and
/// any machine described like it), and its co-validation against an independent twin.
///
/// With no subcommand, runs `run` on the built-in default scenario (the paper's prototype).
#[derive(Debug, Parser)]
#[command(name = "covalid", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Natural frequencies, modal masses and energy shares of the FE model at one pose.
    Modes(modes::ModesArgs),
    /// The FE model and the rapier twin at one pose, compared mode by mode, with a verdict.
    Run(run::RunArgs),
    /// The tool point's FRF at one pose: FE direct and modal, the twin's, a rapier hammer test.
    Frf(frf::FrfArgs),
    /// Milling stability lobes from the tool point's FRF at one pose, or the absolute
    /// stability limit over the work plane (--map).
    Lobes(lobes::LobesArgs),
    /// Every scenario under a folder, at every pose it lists.
    Check(check::CheckArgs),
    /// The lowest frequencies over the work plane (the paper's Fig. 8).
    Map(map::MapArgs),
    /// f1min over the work plane against r_b, joint stiffness scales (Figs. 9 to 11).
    Sweep(sweep::SweepArgs),
    /// Eq. 15 sensitivities of the lowest frequencies to every scalar scenario parameter.
    Sensitivity(sensitivity::SensitivityArgs),
    /// The FE model against measured modes: pairing, MAC, COMAC, the sensors' autoMAC.
    Correlate(correlate::CorrelateArgs),
    /// Bayesian updating of uncertain parameters from measured modes at several poses.
    Update(update::UpdateArgs),
    /// A virtual test on the twin: its frequencies (and shapes at sensors) as measured files.
    Measure(measure::MeasureArgs),
    /// A scenario of the form before machine descriptions, written in the machine form.
    Convert(convert::ConvertArgs),
    /// A design study: many variants of a scenario by a design of experiments, their outputs
    /// and Sobol' indices, whole or in shards (`study merge DIR` joins the shards).
    Study(study::StudyArgs),
    /// Modal identification of measured FRFs (UFF 58): poles, stabilisation diagram, modes.
    Identify(identify::IdentifyArgs),
}

/// Run the command line; the process's exit code.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::Modes(args)) => modes::run(&args),
        Some(Command::Run(args)) => run::run(&args),
        Some(Command::Frf(args)) => frf::run(&args),
        Some(Command::Lobes(args)) => lobes::run(&args),
        Some(Command::Check(args)) => check::run(&args),
        Some(Command::Map(args)) => map::run(&args),
        Some(Command::Sweep(args)) => sweep::run(&args),
        Some(Command::Sensitivity(args)) => sensitivity::run(&args),
        Some(Command::Correlate(args)) => match &args.frf {
            Some(file) => correlate_frf::run(&args, file),
            None => correlate::run(&args),
        },
        Some(Command::Update(args)) => update::run(&args),
        Some(Command::Measure(args)) => measure::run(&args),
        Some(Command::Convert(args)) => convert::run(&args),
        Some(Command::Study(args)) => study::run(&args),
        Some(Command::Identify(args)) => identify::run(&args),
        None => run::run(&run::RunArgs::default()),
    };
    match result {
        Ok(code) => code,
        Err(Failure::Input(e)) => {
            eprintln!("error: {e:#}");
            ExitCode::from(EXIT_BAD_INPUT)
        }
        Err(Failure::Internal(e)) => {
            eprintln!("internal error: {e:#}");
            ExitCode::from(EXIT_INTERNAL)
        }
    }
}

/// `println!` that does not panic when stdout is closed early (`covalid modes | head`): the
/// rest of the output is dropped, as `head` asked.
macro_rules! out {
    () => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout().lock());
    }};
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout().lock(), $($arg)*);
    }};
}
pub(crate) use out;

/// Write `text` to stdout; a reader that stops early (`| head`) is not an error.
fn emit(text: &str) -> Result<(), Failure> {
    use std::io::Write;
    match std::io::stdout().lock().write_all(text.as_bytes()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(Failure::internal(
            anyhow::Error::new(e).context("writing to stdout"),
        )),
        _ => Ok(()),
    }
}

/// Write a report to stdout as pretty JSON, one object and a newline.
fn emit_json(report: &impl serde::Serialize) -> Result<(), Failure> {
    use anyhow::Context;
    let json = serde_json::to_string_pretty(report)
        .context("serialising the report")
        .map_err(Failure::internal)?;
    emit(&(json + "\n"))
}

/// Parse `PSI_DEG,THETA_DEG,Z_MM` (clap value parser: its errors exit with code 2).
fn parse_pose(text: &str) -> Result<crate::scenario::PoseSpec, String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let [psi, theta, z] = parts.as_slice() else {
        return Err(format!(
            "expected three comma-separated numbers PSI_DEG,THETA_DEG,Z_MM, got {} part(s)",
            parts.len()
        ));
    };
    let num = |name: &str, s: &str| {
        s.parse::<f64>()
            .map_err(|_| format!("{name} = '{s}' is not a number"))
    };
    Ok(crate::scenario::PoseSpec {
        psi_deg: num("PSI_DEG", psi)?,
        theta_deg: num("THETA_DEG", theta)?,
        z_mm: num("Z_MM", z)?,
    })
}
