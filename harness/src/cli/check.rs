//! `covalid check [DIR]`: the verification table of every scenario under a folder, at every
//! pose it lists: the twin's rows (other-code), the scenario's analytical and external
//! references, and its golden values (non-regression). Poses run in parallel, with a progress
//! bar on a terminal. Exit 0 when every row passes (known deviations included), 1 when one
//! fails, 2 when a scenario or pose is bad input (the others still run).

use std::{
    path::{Path, PathBuf},
    process::ExitCode,
    time::Instant,
};

use super::{
    EXIT_BAD_INPUT, EXIT_DISAGREEMENT, Failure,
    map::{pool, progress_bar},
};
use crate::verification::{
    junit::write_junit,
    suite::{SuiteOptions, SuiteRun, load_suite, scenario_files},
    text,
};

#[derive(Debug, Clone, clap::Args)]
pub struct CheckArgs {
    /// Folder of scenario TOML files (their golden values under DIR/golden/).
    #[arg(default_value = "scenarios")]
    pub dir: PathBuf,
    /// Print the table as one JSON object instead.
    #[arg(long)]
    pub json: bool,
    /// Also write the table as JUnit XML to FILE (one test case per row), for CI servers.
    #[arg(long, value_name = "FILE")]
    pub junit: Option<PathBuf>,
    /// Rewrite the golden values (DIR/golden/*.json) with this run's, printing what moved.
    /// Refused for a scenario while any of its other-code or analytical rows fails (a broken
    /// model must not become the non-regression reference), unless --force.
    #[arg(long)]
    pub bless: bool,
    /// Let --junit replace a file that exists; with --bless, bless even while other-code or
    /// analytical rows fail, printing every failing row it bakes in.
    #[arg(long)]
    pub force: bool,
    /// Worker threads (default: one a core).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=256))]
    pub threads: Option<u32>,
}

pub fn run(args: &CheckArgs) -> Result<ExitCode, Failure> {
    let start = Instant::now();
    let files: Vec<PathBuf> = scenario_files(&args.dir)?;
    if let Some(path) = &args.junit {
        check_output(path, args.force)?;
    }
    let pool = pool(args.threads)?;
    let suite = load_suite(&args.dir, &files);
    let bar = progress_bar(suite.jobs() as u64, "poses and references");
    let options = SuiteOptions {
        bless: args.bless,
        force: args.force,
    };
    let SuiteRun {
        report,
        bless_lines,
        bless_refused,
    } = pool.install(|| suite.check(options, &|| bar.inc(1)))?;
    bar.finish_and_clear();
    let summary = &report.summary;
    for line in &bless_lines {
        super::emit(&format!("bless: {line}\n"))?;
    }
    for line in &bless_refused {
        eprintln!("bless: {line}");
    }
    if args.bless && bless_lines.is_empty() && bless_refused.is_empty() {
        super::emit("bless: no golden value moved\n")?;
    }
    if args.json {
        super::emit_json(&report)?;
    } else {
        super::emit(&text::check_table(&report))?;
        super::emit(&text::check_summary(
            summary,
            start.elapsed().as_secs_f64(),
            pool.current_num_threads(),
        ))?;
    }
    for o in &report.scenarios {
        if let Some(e) = &o.error {
            eprintln!("error: {}: {e}", o.file);
        }
    }
    if let Some(path) = &args.junit {
        write_junit(path, &report, args.force)?;
        eprintln!("junit: {}", path.display());
    }
    Ok(if summary.errors > 0 {
        ExitCode::from(EXIT_BAD_INPUT)
    } else if summary.fail > 0 {
        ExitCode::from(EXIT_DISAGREEMENT)
    } else {
        ExitCode::SUCCESS
    })
}

/// Refuse an output file that exists (unless `force`) or whose folder does not.
fn check_output(path: &Path, force: bool) -> Result<(), Failure> {
    if path.exists() && !force {
        return Err(Failure::input(anyhow::anyhow!(
            "--junit = {}: already exists; pass --force to replace it, or choose another path",
            path.display()
        )));
    }
    if let Some(dir) = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty() && !d.is_dir())
    {
        return Err(Failure::input(anyhow::anyhow!(
            "--junit = {}: not allowed: its folder {} does not exist",
            path.display(),
            dir.display()
        )));
    }
    Ok(())
}
