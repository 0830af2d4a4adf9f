//! A study's design: the unit points of its method mapped through each parameter's law to
//! values in the fields' units; each row written into the scenario's TOML text (toml_edit,
//! comments kept) and read back by the scenario module, so a design is a scenario the
//! validation accepts, or is refused with the validation's reason; and a shard's share of
//! the rows.

use covalid_numerics::doe::{self, DoeError, SaltelliDesign};
use nalgebra::DMatrix;

use super::StudyError;
use super::spec::{Method, Study};
use crate::scenario::{self, Scenario, fields, num, plausible_range};

/// The drawn design.
#[derive(Debug, Clone)]
pub struct Design {
    /// (rows, d): each row a design's parameter values, in the fields' units.
    pub values: DMatrix<f64>,
    /// Saltelli's design, when the study has one (its rows are `values`' rows).
    pub saltelli: Option<SaltelliDesign>,
}

fn doe_error(study: &Study, e: DoeError) -> StudyError {
    match e {
        DoeError::Distribution { column, error } => StudyError::Input(format!(
            "parameters[{column}] (field {}): {error}",
            study.parameters[column].field.path
        )),
        other => StudyError::Input(format!("sampling: {other}")),
    }
}

/// Draw the study's design: a pure function of the study (method, counts, seed, laws), so
/// every shard draws the same one.
pub fn draw(study: &Study) -> Result<Design, StudyError> {
    let d = study.parameters.len();
    let (unit, saltelli) = match study.method {
        Method::Sobol => (doe::sobol(study.designs, d, study.seed), None),
        Method::Lhs => (doe::lhs(study.designs, d, study.seed), None),
        Method::Grid => {
            let levels: Vec<usize> = study.parameters.iter().map(|p| p.levels).collect();
            (doe::grid(&levels), None)
        }
        Method::Saltelli => {
            let s = SaltelliDesign::new(study.designs, d, study.seed)
                .map_err(|e| doe_error(study, e))?;
            (Ok(s.unit_rows()), Some(s))
        }
    };
    let unit = unit.map_err(|e| doe_error(study, e))?;
    let laws: Vec<_> = study.parameters.iter().map(|p| p.law).collect();
    let values = doe::to_parameters(&unit, &laws).map_err(|e| doe_error(study, e))?;
    // Unbounded laws: the values drawn must lie in the field's plausible range too.
    for (j, p) in study.parameters.iter().enumerate() {
        if let Some((lo, hi, why)) = plausible_range(&p.field.path) {
            let col = values.column(j);
            if let Some(v) = col.iter().copied().find(|v| !(*v > lo && *v <= hi)) {
                return Err(StudyError::Input(format!(
                    "parameters[{j}] (field {}): the law draws {} {}, outside the field's \
                     plausible range ({}, {}] {} ({why}); narrow the law",
                    p.field.path,
                    num(v),
                    p.field.unit,
                    num(lo),
                    num(hi),
                    p.field.unit
                )));
            }
        }
    }
    Ok(Design { values, saltelli })
}

/// The scenario's text with each parameter set to its value in `row` (fields' units).
pub fn design_text(study: &Study, row: &[f64]) -> Result<String, String> {
    let mut doc: toml_edit::DocumentMut = study
        .scenario
        .text
        .parse()
        .map_err(|e| format!("the scenario's own text no longer parses: {e}"))?;
    for (p, &v) in study.parameters.iter().zip(row) {
        let item = fields::item_mut(&mut doc, &p.field)?;
        *item = toml_edit::value(v);
    }
    Ok(doc.to_string())
}

/// The design `row` as a validated scenario, or the validation's reason for refusing it.
pub fn design_scenario(study: &Study, row: &[f64]) -> Result<Scenario, String> {
    let text = design_text(study, row)?;
    scenario::parse(&text, study.scenario.source.clone()).map_err(|e| e.to_string())
}

/// The most shards: a study's most rows ([`super::spec::MAX_ROWS`]), so that every shard can
/// hold a design (and a block's bounds stay far from overflowing).
pub const MAX_SHARDS: usize = super::spec::MAX_ROWS;

/// Which shard of how many.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 0-based index, below `count`.
    pub index: usize,
    /// Shards in all, at least 1.
    pub count: usize,
}

impl Shard {
    /// Check index < count and count >= 1; `what` says where they came from.
    pub fn new(index: usize, count: usize, what: &str) -> Result<Self, StudyError> {
        if count == 0 || count > MAX_SHARDS {
            return Err(StudyError::Input(format!(
                "{what}: a count of {count} shards: not allowed: from 1 to {MAX_SHARDS}"
            )));
        }
        if index >= count {
            return Err(StudyError::Input(format!(
                "{what}: shard index {index} of {count}: not allowed: an index from 0 to {}",
                count - 1
            )));
        }
        Ok(Self { index, count })
    }

    /// The rows this shard evaluates: a contiguous block of whole groups (Saltelli's d + 2
    /// rows of a base point stay together, so a shard's rows are a complete smaller study),
    /// the blocks of shards 0, 1, ... following each other; sizes differ by at most a group.
    pub fn rows(&self, rows: usize, group_len: usize) -> std::ops::Range<usize> {
        let groups = rows / group_len.max(1);
        let at = |i: usize| (i * groups / self.count) * group_len;
        at(self.index)..at(self.index + 1)
    }

    /// The part file's name: `part-I-of-N.parquet`.
    pub fn part_name(&self) -> String {
        format!("part-{}-of-{}.parquet", self.index, self.count)
    }
}

/// The shard to run: `--shard I --of N` when given; else Slurm's array task
/// (`SLURM_ARRAY_TASK_ID`, and `SLURM_ARRAY_TASK_COUNT` unless `--of` is given); else a
/// Kubernetes indexed Job's `JOB_COMPLETION_INDEX` with the count from `--of`; else none
/// (the whole study). `env` reads a variable (the process's environment, or a test's).
pub fn resolve_shard(
    index: Option<usize>,
    of: Option<usize>,
    env: impl Fn(&str) -> Option<String>,
) -> Result<Option<Shard>, StudyError> {
    let parse = |name: &str, v: String| {
        v.trim().parse::<usize>().map_err(|_| {
            StudyError::Input(format!(
                "{name} = '{v}': not allowed: a whole number from 0"
            ))
        })
    };
    if let Some(i) = index {
        let n = of.ok_or_else(|| {
            StudyError::Input("--shard: needs --of N, the number of shards".into())
        })?;
        return Shard::new(i, n, "--shard/--of").map(Some);
    }
    if let Some(id) = env("SLURM_ARRAY_TASK_ID") {
        let i = parse("SLURM_ARRAY_TASK_ID", id)?;
        let n = match of {
            Some(n) => n,
            None => {
                let count = env("SLURM_ARRAY_TASK_COUNT").ok_or_else(|| {
                    StudyError::Input(
                        "SLURM_ARRAY_TASK_ID is set but SLURM_ARRAY_TASK_COUNT is not: give \
                         the number of shards with --of N"
                            .into(),
                    )
                })?;
                parse("SLURM_ARRAY_TASK_COUNT", count)?
            }
        };
        // An array --array=0-3 has ids 0..3 and a count of 4; other ranges (1-4, 0-6:2) do
        // not number shards from 0, which the index check below refuses.
        return Shard::new(i, n, "SLURM_ARRAY_TASK_ID/SLURM_ARRAY_TASK_COUNT").map(Some);
    }
    if let Some(id) = env("JOB_COMPLETION_INDEX") {
        let i = parse("JOB_COMPLETION_INDEX", id)?;
        let n = of.ok_or_else(|| {
            StudyError::Input(
                "JOB_COMPLETION_INDEX is set (a Kubernetes indexed Job): give the number of \
                 shards, the Job's completions, with --of N"
                    .into(),
            )
        })?;
        return Shard::new(i, n, "JOB_COMPLETION_INDEX/--of").map(Some);
    }
    if of.is_some() {
        return Err(StudyError::Input(
            "--of: needs --shard I (or SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX in the \
             environment)"
                .into(),
        ));
    }
    Ok(None)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The shards' blocks tile the rows, in order, each of whole groups.
    #[test]
    fn shard_blocks_tile_the_rows_in_whole_groups() {
        for (rows, group) in [(10, 1), (7, 1), (5 * 12, 12), (3 * 5, 5)] {
            for count in 1..=6 {
                let mut next = 0;
                for index in 0..count {
                    let r = Shard { index, count }.rows(rows, group);
                    assert_eq!(r.start, next, "{rows} {group} {count}");
                    assert_eq!(r.start % group, 0);
                    assert_eq!(r.end % group, 0);
                    next = r.end;
                }
                assert_eq!(next, rows);
            }
        }
    }

    /// Flags win over the environment; Slurm's array variables and Kubernetes' index are
    /// read; an index not below the count is refused.
    #[test]
    fn shards_from_flags_and_environment() {
        let none = |_: &str| None;
        assert_eq!(resolve_shard(None, None, none).unwrap(), None);
        assert_eq!(
            resolve_shard(Some(1), Some(4), none).unwrap(),
            Some(Shard { index: 1, count: 4 })
        );
        assert!(resolve_shard(Some(4), Some(4), none).is_err());
        assert!(resolve_shard(Some(0), None, none).is_err());
        assert!(resolve_shard(None, Some(4), none).is_err());
        let slurm = |k: &str| match k {
            "SLURM_ARRAY_TASK_ID" => Some("2".to_string()),
            "SLURM_ARRAY_TASK_COUNT" => Some("4".to_string()),
            _ => None,
        };
        assert_eq!(
            resolve_shard(None, None, slurm).unwrap(),
            Some(Shard { index: 2, count: 4 })
        );
        let k8s = |k: &str| (k == "JOB_COMPLETION_INDEX").then(|| "3".to_string());
        assert!(resolve_shard(None, None, k8s).is_err());
        assert_eq!(
            resolve_shard(None, Some(5), k8s).unwrap(),
            Some(Shard { index: 3, count: 5 })
        );
        let msg = resolve_shard(None, Some(3), k8s).unwrap_err().to_string();
        assert!(msg.contains("index 3 of 3"), "{msg}");
    }
}
