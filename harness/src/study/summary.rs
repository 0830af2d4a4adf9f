//! A study's summary from its rows: each output's spread, the Sobol' indices of Saltelli's
//! design (`covalid_numerics::doe::sobol_indices`; a row that is not ok enters as NaN and
//! drops its whole group), and the JSON report.

use std::collections::BTreeMap;

use covalid_numerics::doe::{Distribution, Indices, SobolIndices, Undefined, sobol_indices};

use super::StudyError;
use super::design::Design;
use super::evaluate::{DesignRow, OutputColumn, Status};
use super::spec::{Method, Study};
use crate::report::study::{
    IndexPairReport, NotOkReport, SamplingReport, SobolDetailsReport, StudyOutputReport,
    StudyParameterReport, StudyReport,
};

/// The most refused or failed designs the summary lists (the results hold them all).
pub const NOT_OK_LISTED: usize = 20;

fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

/// Output `k` of every row, NaN where it is missing or the row is not ok.
pub fn output_values(rows: &[DesignRow], k: usize) -> Vec<f64> {
    rows.iter()
        .map(|r| match (r.status, r.outputs[k]) {
            (Status::Ok, Some(v)) => v,
            _ => f64::NAN,
        })
        .collect()
}

fn spread(c: &OutputColumn, values: &[f64]) -> StudyOutputReport {
    let v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    let n = v.len();
    let mean = (n > 0).then(|| v.iter().sum::<f64>() / n as f64);
    let std = (n > 1).then(|| {
        let m = mean.unwrap_or(0.0);
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
    });
    StudyOutputReport {
        name: c.name.clone(),
        unit: c.unit.to_string(),
        description: c.description.clone(),
        computed: n,
        min: v.iter().copied().reduce(f64::min),
        max: v.iter().copied().reduce(f64::max),
        mean,
        std,
    }
}

/// The Sobol' indices of every output that has them, by output name (Saltelli designs only).
pub fn indices(
    study: &Study,
    design: &Design,
    columns: &[OutputColumn],
    rows: &[DesignRow],
) -> Result<Option<Vec<(String, SobolIndices)>>, StudyError> {
    let Some(saltelli) = &design.saltelli else {
        return Ok(None);
    };
    let mut out = Vec::new();
    for (k, c) in columns.iter().enumerate().filter(|(_, c)| c.indices) {
        let values = output_values(rows, k);
        let s = sobol_indices(saltelli, &values, &study.indices)
            .map_err(|e| StudyError::Internal(format!("the indices of {}: {e}", c.name)))?;
        out.push((c.name.clone(), s));
    }
    Ok(Some(out))
}

fn law_report(p: &super::spec::StudyParameter) -> StudyParameterReport {
    let (distribution, min, max, mean, std) = match p.law {
        Distribution::Uniform { min, max } => ("uniform", Some(min), Some(max), None, None),
        Distribution::LogUniform { min, max } => ("log-uniform", Some(min), Some(max), None, None),
        Distribution::Normal { mean, std } => ("normal", None, None, Some(mean), Some(std)),
        Distribution::LogNormal { mean, std } => ("log-normal", None, None, Some(mean), Some(std)),
    };
    StudyParameterReport {
        field: p.field.path.clone(),
        unit: p.field.unit.to_string(),
        distribution: distribution.to_string(),
        min,
        max,
        mean,
        std,
        nominal: p.nominal,
    }
}

/// The summary of a study's `rows` (all of them, in order), evaluated in `shards` shards in
/// `evaluation_s` seconds of wall time (summed), by covalid `version`.
#[allow(clippy::too_many_arguments)]
pub fn report(
    study: &Study,
    version: &str,
    columns: &[OutputColumn],
    rows: &[DesignRow],
    indices: Option<&[(String, SobolIndices)]>,
    shards: usize,
    evaluation_s: f64,
    files: Vec<String>,
) -> StudyReport {
    let count = |s: Status| rows.iter().filter(|r| r.status == s).count();
    let (sobol, sobol_details) = match indices {
        None => (None, None),
        Some(list) => {
            let mut sobol = BTreeMap::new();
            let mut details = BTreeMap::new();
            for (name, s) in list {
                let (mean, variance, undefined, per) = match &s.indices {
                    Indices::Estimated(e) => {
                        (Some(e.mean), Some(e.variance), None, Some(&e.parameters))
                    }
                    Indices::Undefined(Undefined::ZeroVariance { value, std }) => (
                        Some(*value),
                        None,
                        Some(format!(
                            "the output does not move over the design (value {value}, std {std:e}): every index is 0 / 0"
                        )),
                        None,
                    ),
                    Indices::Undefined(Undefined::TooFewGroups { used, required }) => (
                        None,
                        None,
                        Some(format!(
                            "only {used} base points had every row computed; {required} are needed"
                        )),
                        None,
                    ),
                };
                if let Some(per) = per {
                    let m: BTreeMap<String, IndexPairReport> = study
                        .parameters
                        .iter()
                        .zip(per)
                        .map(|(p, ix)| {
                            (
                                p.field.path.clone(),
                                IndexPairReport {
                                    first: ix.first.map(finite),
                                    total: ix.total.map(finite),
                                },
                            )
                        })
                        .collect();
                    sobol.insert(name.clone(), m);
                }
                details.insert(
                    name.clone(),
                    SobolDetailsReport {
                        groups_used: s.groups_used,
                        groups_dropped: s.dropped_groups.len(),
                        mean: mean.and_then(finite),
                        variance: variance.and_then(finite),
                        undefined,
                    },
                );
            }
            (Some(sobol), Some(details))
        }
    };
    let saltelli = study.method == Method::Saltelli;
    StudyReport {
        schema_version: crate::report::SCHEMA_VERSION,
        study: study.raw.name.clone(),
        description: study.raw.description.clone(),
        scenario: study.scenario.name.clone(),
        machine: crate::report::MachineReport::of(&study.scenario),
        covalid_version: version.to_string(),
        study_hash: study.hash_for(version),
        sampling: SamplingReport {
            method: study.method.name().to_string(),
            rows: study.rows(),
            base_points: saltelli.then_some(study.designs),
            seed: study.seed,
            levels: (study.method == Method::Grid)
                .then(|| study.parameters.iter().map(|p| p.levels).collect()),
            resamples: saltelli.then_some(study.indices.resamples),
            confidence: saltelli.then_some(study.indices.confidence),
        },
        parameters: study.parameters.iter().map(law_report).collect(),
        outputs: columns
            .iter()
            .enumerate()
            .map(|(k, c)| spread(c, &output_values(rows, k)))
            .collect(),
        designs: rows.len(),
        ok: count(Status::Ok),
        refused: count(Status::Refused),
        failed: count(Status::Failed),
        shards,
        evaluation_s,
        designs_per_second: if evaluation_s > 0.0 {
            rows.len() as f64 / evaluation_s
        } else {
            0.0
        },
        not_ok: rows
            .iter()
            .filter(|r| r.status != Status::Ok)
            .take(NOT_OK_LISTED)
            .map(|r| NotOkReport {
                index: r.index,
                status: r.status.name().to_string(),
                reason: r.reason.clone(),
            })
            .collect(),
        sobol,
        sobol_details,
        files,
    }
}
