//! `covalid study STUDY.toml` and `covalid study merge DIR`: parse the flags, resolve the
//! shard (flags, Slurm's or Kubernetes' array index), call [`crate::study`] and print.

use std::{path::PathBuf, process::ExitCode};

use super::{Failure, emit, emit_json, map::pool, map::progress_bar_of};
use crate::maps::workplane::fresh_output_dir;
use crate::study::{
    self, StudyError,
    text::{shard_text, summary_text},
};

#[derive(Debug, Clone, clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct StudyArgs {
    #[command(subcommand)]
    pub action: Option<StudyAction>,
    /// The study file (TOML): the scenario, the parameters and their laws, the sampling and
    /// the outputs (README, "covalid study").
    #[arg(required = true, value_name = "STUDY.toml")]
    pub study: Option<PathBuf>,
    /// Output folder [default: a fresh logs/<study>-study; a shard needs it].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Print the summary (or a shard's report) as one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Evaluate only shard I (0-based) of --of N [default: SLURM_ARRAY_TASK_ID, or
    /// JOB_COMPLETION_INDEX, when set].
    #[arg(long, value_name = "I")]
    pub shard: Option<usize>,
    /// The number of shards [default with Slurm: SLURM_ARRAY_TASK_COUNT].
    #[arg(long, value_name = "N")]
    pub of: Option<usize>,
    /// Replace files that exist (a shard's part, the results); without it they are kept.
    #[arg(long)]
    pub force: bool,
    /// Worker threads [default: one per core].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub threads: Option<u32>,
    /// Make no recording (study.rrd).
    #[arg(long)]
    pub no_rrd: bool,
}

#[derive(Debug, Clone, clap::Subcommand)]
pub enum StudyAction {
    /// Merge a folder of shards' parts into the whole study's results, summary and figures.
    Merge(MergeArgs),
}

#[derive(Debug, Clone, clap::Args)]
pub struct MergeArgs {
    /// The folder holding part-I-of-N.parquet for every I below N.
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,
    /// Print the summary as one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Replace merged files that exist.
    #[arg(long)]
    pub force: bool,
    /// Make no recording (study.rrd).
    #[arg(long)]
    pub no_rrd: bool,
}

fn failure(e: StudyError) -> Failure {
    match e {
        StudyError::Input(m) => Failure::input(anyhow::anyhow!(m)),
        StudyError::Internal(m) => Failure::internal(anyhow::anyhow!(m)),
    }
}

pub fn run(args: &StudyArgs) -> Result<ExitCode, Failure> {
    if let Some(StudyAction::Merge(m)) = &args.action {
        return merge(m);
    }
    let Some(path) = &args.study else {
        return Err(Failure::input(anyhow::anyhow!(
            "a study file is needed: covalid study STUDY.toml, or covalid study merge DIR"
        )));
    };
    let study = study::load(path).map_err(failure)?;
    let shard =
        study::resolve_shard(args.shard, args.of, |k| std::env::var(k).ok()).map_err(failure)?;
    // Draw the design before any work: a law that draws outside the field's range is
    // refused here, not after the first shard ran.
    study::design::draw(&study).map_err(failure)?;
    let pool = pool(args.threads)?;
    let threads = pool.current_num_threads();
    match shard {
        Some(shard) => {
            let dir = args.out.clone().ok_or_else(|| {
                Failure::input(anyhow::anyhow!(
                    "shard {} of {}: --out DIR is needed: every shard of a study writes its \
                     part into the same folder, which `covalid study merge DIR` reads",
                    shard.index,
                    shard.count
                ))
            })?;
            let range = shard.rows(study.rows(), study.group_len());
            let bar = progress_bar_of(
                range.len() as u64,
                &format!("{} shard {}/{}", study.raw.name, shard.index, shard.count),
                "designs",
            );
            let r = pool
                .install(|| study::run_shard(&study, shard, &dir, args.force, &|| bar.inc(1)))
                .map_err(failure)?;
            bar.finish_and_clear();
            if args.json {
                emit_json(&r)?;
            } else {
                emit(&shard_text(&r, threads))?;
            }
        }
        None => {
            let dir = args
                .out
                .clone()
                .unwrap_or_else(|| fresh_output_dir(&format!("{}-study", study.raw.name)));
            let record = !args.no_rrd;
            study::prepare(&dir, &study::planned_files(&study, record), args.force)
                .map_err(failure)?;
            let bar = progress_bar_of(study.rows() as u64, &study.raw.name, "designs");
            let r = pool
                .install(|| study::run_whole(&study, &dir, args.force, record, &|| bar.inc(1)))
                .map_err(failure)?;
            bar.finish_and_clear();
            if args.json {
                emit_json(&r)?;
            } else {
                emit(&summary_text(&r, &dir, Some(threads)))?;
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn merge(m: &MergeArgs) -> Result<ExitCode, Failure> {
    let r = study::merge(&m.dir, m.force, !m.no_rrd).map_err(failure)?;
    if m.json {
        emit_json(&r)?;
    } else {
        emit(&summary_text(&r, &m.dir, None))?;
    }
    Ok(ExitCode::SUCCESS)
}
