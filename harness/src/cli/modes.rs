//! `covalid modes`: the FE model's lowest modes at one pose, as a table or JSON, optionally
//! with K, M and the DOF map exported.

use std::{path::PathBuf, process::ExitCode};

use covalid_model::{ModalParams, ModelError, analyze};

use super::{
    Failure, parse_pose,
    record_args::{RecordArgs, record_with},
};
use crate::{
    report::ModesReport,
    report::export,
    scenario::{self, PoseSpec},
};

#[derive(Debug, Clone, clap::Args)]
pub struct ModesArgs {
    /// Scenario: a built-in name, a TOML file, or a name under ./scenarios/.
    #[arg(default_value = "a3-prototype")]
    pub scenario: String,
    /// Pose as PSI_DEG,THETA_DEG,Z_MM [default: 0,0,H_max of the scenario].
    #[arg(long, value_name = "PSI_DEG,THETA_DEG,Z_MM", value_parser = parse_pose, allow_hyphen_values = true)]
    pub pose: Option<PoseSpec>,
    /// Number of lowest modes to report.
    #[arg(long, default_value_t = 6, value_parser = clap::value_parser!(u32).range(1..))]
    pub modes: u32,
    /// Elements per limb, overriding the scenario's model.elements_per_limb (2 to 200).
    #[arg(long, value_name = "n", value_parser = clap::value_parser!(u32).range(2..=200))]
    pub elements: Option<u32>,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Write K.npy, M.npy, C.npy, dofs.csv and modes.json to DIR.
    #[arg(long, value_name = "DIR")]
    pub export: Option<PathBuf>,
    #[command(flatten)]
    pub record: RecordArgs,
}

impl Default for ModesArgs {
    fn default() -> Self {
        Self {
            scenario: "a3-prototype".into(),
            pose: None,
            modes: 6,
            elements: None,
            json: false,
            export: None,
            record: RecordArgs::default(),
        }
    }
}

pub fn run(args: &ModesArgs) -> Result<ExitCode, Failure> {
    let mut scenario = scenario::load(&args.scenario).map_err(Failure::input)?;
    if let Some(n) = args.elements {
        scenario.params.mesh.elements_per_limb = n as usize;
    }
    let pose = match args.pose {
        Some(p) => scenario::validate_cli_pose(&scenario, p).map_err(Failure::input)?,
        None => scenario.home_pose(),
    };
    let dofs = covalid_model::DofMap::new(
        &scenario.params.machine,
        scenario.params.mesh.elements_per_limb,
    )
    .len();
    if args.modes as usize > dofs {
        return Err(Failure::input(anyhow::anyhow!(
            "--modes = {} is not allowed: from 1 to the model's {dofs} DOFs",
            args.modes
        )));
    }
    let sink = args.record.sink(&scenario.name, &pose)?;
    let analysis = analyze(
        &scenario.params,
        &pose.to_pose(),
        &ModalParams {
            modes: args.modes as usize,
        },
    )
    .map_err(|e| match e {
        ModelError::Unreachable { .. }
        | ModelError::NoClosure { .. }
        | ModelError::InvalidParameter { .. } => Failure::input(e),
        other => Failure::internal(other),
    })?;
    let damped = if analysis.assembly.damping.iter().any(|&c| c != 0.0) {
        Some(
            covalid_model::frf::ComplexModes::solve(
                &analysis.assembly,
                covalid_model::frf::DEFAULT_KEPT,
            )
            .map_err(Failure::internal)?,
        )
    } else {
        None
    };
    let report = ModesReport::new(&scenario, &pose, &analysis, damped.as_ref());
    if let Some(dir) = &args.export {
        let written = export::export_model(dir, &analysis.assembly, &report, args.record.force)
            .map_err(|e| match e {
                export::ExportError::WouldOverwrite { .. }
                | export::ExportError::NotADirectory(_) => Failure::input(e),
                other => Failure::internal(other),
            })?;
        if !args.json {
            for path in &written {
                eprintln!("wrote {}", path.display());
            }
        }
    }
    record_with(sink, &scenario.name, |rec| {
        crate::record::record_modes(rec, &scenario, &analysis)
    })?;
    if args.json {
        super::emit_json(&report)?;
    } else {
        super::emit(&report.table())?;
    }
    Ok(ExitCode::SUCCESS)
}
