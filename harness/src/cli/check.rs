//! `covalid check [DIR]`: every scenario under a folder, at every pose it lists, with one line
//! per pose and a summary. Exit 0 when all agree, 1 when one disagrees, 2 when a scenario or
//! the folder is bad input (the others still run).

use super::out;
use std::{path::PathBuf, process::ExitCode};

use super::{EXIT_BAD_INPUT, EXIT_DISAGREEMENT, Failure, run::failure};
use crate::{scenario, validation::validate_pose};

#[derive(Debug, Clone, clap::Args)]
pub struct CheckArgs {
    /// Folder of scenario TOML files.
    #[arg(default_value = "scenarios")]
    pub dir: PathBuf,
}

pub fn run(args: &CheckArgs) -> Result<ExitCode, Failure> {
    let entries = std::fs::read_dir(&args.dir).map_err(|e| {
        Failure::input(anyhow::anyhow!(
            "DIR = {}: cannot be read as a folder: {e}",
            args.dir.display()
        ))
    })?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(Failure::input(anyhow::anyhow!(
            "DIR = {}: no scenario files (*.toml) in it",
            args.dir.display()
        )));
    }
    let (mut agree, mut disagree, mut bad) = (0, 0, 0);
    for file in &files {
        let scenario = match scenario::load_file(file) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("error: {e}");
                bad += 1;
                continue;
            }
        };
        for pose in &scenario.poses {
            let label = format!(
                "{} at psi {} deg, theta {} deg, z {} mm",
                scenario.name, pose.psi_deg, pose.theta_deg, pose.z_mm
            );
            match validate_pose(&scenario, pose) {
                Ok(v) => {
                    let worst = |f: fn(&crate::compare::ModeComparison) -> f64| {
                        v.verdict.modes.iter().map(f).fold(0.0, f64::max)
                    };
                    out!(
                        "{:<12} {label}: max |inf-FE| {:.4} %, max |FFT-N| {:.4} %, max |ESPRIT-N| {:.4} %, min MAC {:.4}",
                        if v.verdict.pass { "agree" } else { "DISAGREE" },
                        worst(|m| m.eigen_gap_pct.map_or(f64::INFINITY, f64::abs)),
                        worst(|m| m.fft_gap_pct.map_or(f64::INFINITY, f64::abs)),
                        worst(|m| m.esprit_gap_pct.map_or(f64::INFINITY, f64::abs)),
                        v.verdict.modes.iter().map(|m| m.mac).fold(1.0, f64::min),
                    );
                    if v.verdict.pass {
                        agree += 1;
                    } else {
                        disagree += 1;
                    }
                }
                Err(e) => match failure(e) {
                    Failure::Input(e) => {
                        eprintln!("error: {label}: {e:#}");
                        bad += 1;
                    }
                    internal => return Err(internal),
                },
            }
        }
    }
    out!(
        "check: {agree} of {} scenario poses agree, {disagree} disagree, {bad} could not run (bad input)",
        agree + disagree + bad
    );
    Ok(if bad > 0 {
        ExitCode::from(EXIT_BAD_INPUT)
    } else if disagree > 0 {
        ExitCode::from(EXIT_DISAGREEMENT)
    } else {
        ExitCode::SUCCESS
    })
}
