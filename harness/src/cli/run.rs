//! `covalid run`: the FE model and the twin at one pose, paired mode by mode, with a verdict
//! and the verification table's rows at the pose. Exit 0 when every row passes, 1 when one
//! fails. The table is printed before the recording is made: a recording that fails does not
//! hide it (exit 2 when the viewer asked for could not be reached or started, 3 when the file
//! could not be written; a disagreement's 1 stands either way).

use std::process::ExitCode;

use super::{
    Failure, parse_pose,
    record_args::{RecordArgs, record_with},
};
use crate::{
    report::{check::Status, run::RunReport},
    scenario::{self, PoseSpec},
    verification::{
        pose::validate_pose,
        suite::{PoseRows, golden_for, pose_rows},
        table, text,
    },
};

#[derive(Debug, Clone, clap::Args)]
pub struct RunArgs {
    /// Scenario: a built-in name, a TOML file, or a name under ./scenarios/.
    #[arg(default_value = "a3-prototype")]
    pub scenario: String,
    /// Pose as PSI_DEG,THETA_DEG,Z_MM [default: 0,0,H_max of the scenario].
    #[arg(long, value_name = "PSI_DEG,THETA_DEG,Z_MM", value_parser = parse_pose, allow_hyphen_values = true)]
    pub pose: Option<PoseSpec>,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub record: RecordArgs,
}

impl Default for RunArgs {
    fn default() -> Self {
        Self {
            scenario: "a3-prototype".into(),
            pose: None,
            json: false,
            record: RecordArgs::default(),
        }
    }
}

pub fn run(args: &RunArgs) -> Result<ExitCode, Failure> {
    let scenario = scenario::load(&args.scenario).map_err(Failure::input)?;
    table::check_references(&scenario).map_err(Failure::input)?;
    let pose = match args.pose {
        Some(p) => scenario::validate_cli_pose(&scenario, p).map_err(Failure::input)?,
        None => scenario.home_pose(),
    };
    let golden = golden_for(&scenario)?;
    let sink = args.record.sink(&scenario.name, &pose)?;
    let v = validate_pose(&scenario, &pose).map_err(super::validation_failure)?;
    let PoseRows { rows, golden_note } = pose_rows(&scenario, &v, golden.as_ref());
    if let Some(note) = golden_note {
        eprintln!("{note}");
    }
    let pass = v.verdict.pass && rows.iter().all(|r| r.status != Status::Fail);
    if args.json {
        super::emit_json(&RunReport::new(&scenario, &v, rows))?;
    } else {
        super::emit(&text::verdict_table(&scenario, &v))?;
        super::emit(&text::rows_text(
            &scenario.name,
            &scenario.source.to_string(),
            &rows,
        ))?;
    }
    let code = if pass {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(super::EXIT_DISAGREEMENT)
    };
    // The verdict is out; a recording that fails now does not hide it.
    match record_with(sink, &scenario.name, |rec| {
        crate::record::record_validation(rec, &scenario, &v)
    }) {
        Ok(()) => Ok(code),
        Err(e) if pass => Err(e),
        Err(Failure::Input(e) | Failure::Internal(e)) => {
            eprintln!("error: the recording failed (the verdict above stands): {e:#}");
            Ok(code)
        }
    }
}
