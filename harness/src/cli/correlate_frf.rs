//! `covalid correlate --frf FILE [SCENARIO] [--pose P] [--min-frac F] [--min-csac C]
//! [--min-csf C] [--max-frequency-gap-pct P] [--max-compliance-gap-pct P]
//! [--max-amplitude-gap-pct P] [--judged-share S]
//! [--json]`: measured
//! tool-point FRFs (UFF dataset 58) against the FE model's, pose by pose (see
//! [`crate::calibration::frf_correlate`]). Exit 1 when a judged quantity is outside its
//! limit (`calibration::frf_correlate::judge`), 2 on bad input. It makes no recording.

use super::out;
use std::{path::Path, process::ExitCode};

use super::{EXIT_DISAGREEMENT, Failure, correlate::CorrelateArgs};
use crate::{
    calibration::{
        frf_correlate::{self, FrfTolerances},
        uff58,
    },
    report::{SCHEMA_VERSION, frf_correlate::FrfCorrelateReport},
    scenario,
};

pub fn run(args: &CorrelateArgs, file: &Path) -> Result<ExitCode, Failure> {
    let tolerances = FrfTolerances {
        min_frac: args.min_frac,
        min_csac: args.min_csac,
        min_csf: args.min_csf,
        max_frequency_gap_pct: args.max_frequency_gap_pct,
        max_compliance_gap_pct: args.max_compliance_gap_pct,
        max_amplitude_gap_pct: args.max_amplitude_gap_pct,
        judged_share: args.judged_share,
    };
    if let Some((flag, value, allowed)) = tolerances.invalid() {
        return Err(Failure::input(anyhow::anyhow!(
            "{flag} = {value}: not allowed: {allowed}"
        )));
    }
    let scenario = scenario::load(&args.scenario).map_err(Failure::input)?;
    let name = file.display().to_string();
    let data = |e: crate::calibration::measured::DataError| Failure::input(anyhow::anyhow!(e));
    let records = uff58::read58(file).map_err(data)?;
    let poses = frf_correlate::group(&records, &name, args.pose).map_err(data)?;
    for p in &poses {
        scenario::validate_cli_pose(&scenario, p.pose)
            .map_err(|e| Failure::input(anyhow::anyhow!("{name}: a measured pose: {e}")))?;
    }
    // `group` returns at least one pose; C is the same at every pose (joint and body dampers).
    {
        let assembly = covalid_model::assemble(&scenario.params, &poses[0].pose.to_pose())
            .map_err(Failure::input)?;
        if assembly.damping.iter().all(|&c| c == 0.0) {
            return Err(Failure::input(anyhow::anyhow!(
                "scenario {}: no damping anywhere (C = 0), so the FE FRF is infinite at every \
                 mode: give the joints' components dampers or the bodies [limb.body_damping] \
                 (docs/machine-spec.md §7)",
                scenario.name
            )));
        }
    }
    let result = frf_correlate::correlate_frf(&scenario.params, &poses, tolerances.judged_share)
        .map_err(|(p, e)| super::correlate::pose_failure(p, e))?;
    let findings = frf_correlate::judge(&result, &tolerances);
    let report = FrfCorrelateReport {
        schema_version: SCHEMA_VERSION,
        scenario: scenario.name.clone(),
        covalid_version: env!("CARGO_PKG_VERSION"),
        machine: crate::report::MachineReport::of(&scenario),
        measured: name,
        convention: "FRFs along +x, +y, +z of each pose's axes (a record's negative direction \
                     flips its sign); time dependence e^{i w t}; SI units; the FE at each \
                     record's s = 1 / tau + i w (s = i w without a window)",
        tolerances,
        findings,
        poses: result,
    };
    if args.json {
        super::emit_json(&report)?;
    } else {
        out!("{}", report.table());
    }
    if report.findings.is_empty() {
        Ok(ExitCode::SUCCESS)
    } else {
        for f in &report.findings {
            let p = &report.poses[f.pose - 1].pose;
            eprintln!(
                "disagreement: pose ({}, {}, {}), {}",
                p.psi_deg, p.theta_deg, p.z_mm, f.message
            );
        }
        Ok(ExitCode::from(EXIT_DISAGREEMENT))
    }
}
