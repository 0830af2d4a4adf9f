//! The verification rows as `run` and `check` gather them: one pose's rows (the verdict's
//! checks, the golden values, the references at the pose), and a folder's suite of scenarios
//! at every pose they list, with the golden files blessed on request. What is printed and
//! written of them is [`super::text`] and [`super::junit`].

use std::{
    path::{Path, PathBuf},
    time::{Duration, Instant},
};

use anyhow::Context;
use rayon::prelude::*;

use super::{
    golden::{self, Golden},
    pose::{PoseValidation, ValidationError, validate_pose},
    table::{self, ReferenceValue},
    text::describe_row,
};
use crate::{
    failure::Failure,
    report::{
        SCHEMA_VERSION,
        check::{CheckReport, ReferenceType, Row, ScenarioOutcome, Status, Summary},
    },
    scenario::{self, PoseSpec, Quantity, Scenario, Source},
};

/// The golden file of a scenario, if there is one: beside its file, or for a built-in under
/// `./scenarios/golden/`.
pub fn golden_for(scenario: &Scenario) -> Result<Option<Golden>, Failure> {
    let path = match &scenario.source {
        Source::File(p) => golden::path_for(p),
        Source::BuiltIn(name) => {
            golden::path_for(&Path::new("scenarios").join(format!("{name}.toml")))
        }
    };
    golden::load(&path).map_err(|e| Failure::input(anyhow::anyhow!(e)))
}

/// What `run` says when the pose has no golden values (the non-regression rows are then
/// absent, not passed).
pub fn golden_note(scenario: &Scenario, has_file: bool) -> String {
    if has_file {
        format!(
            "golden: {} has no golden values at this pose (they are kept for the scenario's own \
             [[poses]]; `covalid check --bless` records them): no non-regression rows",
            scenario.name
        )
    } else {
        format!(
            "golden: {} has no golden file (`covalid check --bless` on its folder records one): \
             no non-regression rows",
            scenario.name
        )
    }
}

/// The verification rows at one validation's pose.
pub struct PoseRows {
    /// The verdict's checks, the golden values (when the scenario has them at this pose) and
    /// the scenario's references at this pose.
    pub rows: Vec<Row>,
    /// Why there are no non-regression rows, when there are none ([`golden_note`]).
    pub golden_note: Option<String>,
}

/// The verification rows at the validation's pose: the verdict's checks, the golden values
/// (when the scenario has a golden file) and the scenario's references at this pose.
pub fn pose_rows(scenario: &Scenario, v: &PoseValidation, golden: Option<&Golden>) -> PoseRows {
    let mut rows = table::other_code_rows(scenario, v);
    // Golden values exist for the scenario's own poses; at any other pose there is nothing to
    // compare with.
    let has_pose = golden.is_some_and(|g| {
        g.poses.iter().any(|p| {
            p.psi_deg == v.pose.psi_deg && p.theta_deg == v.pose.theta_deg && p.z_mm == v.pose.z_mm
        })
    });
    if has_pose {
        rows.extend(golden::pose_rows(
            &scenario.name,
            golden,
            &table::golden_pose(v),
        ));
    }
    for i in table::references_at(scenario, &v.pose) {
        let reference = &scenario.references[i];
        let value = table::reference_value(scenario, i, reference);
        rows.push(table::reference_row(scenario, reference, &value));
        if let (Ok(value), Some(_)) = (&value, golden) {
            rows.push(golden::reference_row(
                &scenario.name,
                Some(v.pose),
                golden,
                &golden::GoldenReference {
                    index: i,
                    quantity: table::describe(&reference.quantity),
                    computed: value.computed.clone(),
                },
            ));
        }
    }
    PoseRows {
        rows,
        golden_note: (!has_pose).then(|| golden_note(scenario, golden.is_some())),
    }
}

/// The scenario files of a suite's folder (`*.toml`), sorted: bad input when the folder cannot
/// be read or holds none.
pub fn scenario_files(dir: &Path) -> Result<Vec<PathBuf>, Failure> {
    let entries = std::fs::read_dir(dir).map_err(|e| {
        Failure::input(anyhow::anyhow!(
            "DIR = {}: cannot be read as a folder: {e}",
            dir.display()
        ))
    })?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml") && p.is_file())
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(Failure::input(anyhow::anyhow!(
            "DIR = {}: no scenario files (*.toml) in it",
            dir.display()
        )));
    }
    Ok(files)
}

/// How a suite is checked.
#[derive(Debug, Clone, Copy, Default)]
pub struct SuiteOptions {
    /// Rewrite the golden values with this run's (refused for a scenario whose other-code or
    /// analytical rows fail, unless `force`).
    pub bless: bool,
    /// With `bless`: bless even while other-code or analytical rows fail.
    pub force: bool,
}

/// A checked suite: the report, and what blessing did.
pub struct SuiteRun {
    pub report: CheckReport,
    /// Every golden value that moved, and every failing row `force` baked in.
    pub bless_lines: Vec<String>,
    /// Every scenario blessing refused, and why.
    pub bless_refused: Vec<String>,
}

/// A unit of work.
enum Job {
    Pose(usize, PoseSpec),
    Reference(usize, usize),
}

enum Done {
    Pose(Box<Result<PoseValidation, ValidationError>>, Duration),
    Reference(Result<ReferenceValue, String>, Duration),
}

struct Loaded {
    file: PathBuf,
    scenario: Result<Scenario, String>,
    golden: Result<Option<Golden>, String>,
}

/// A suite loaded: its scenarios (or why each cannot be read), their golden files, and the
/// units of work (a pose or a reference each).
pub struct Suite {
    dir: PathBuf,
    loaded: Vec<Loaded>,
    jobs: Vec<Job>,
}

/// Read every scenario of `files` and its golden file; a file that cannot be read is that
/// scenario's error in the report, not the suite's.
pub fn load_suite(dir: &Path, files: &[PathBuf]) -> Suite {
    let loaded: Vec<Loaded> = files
        .iter()
        .map(|f| Loaded {
            file: f.clone(),
            scenario: scenario::load_file(f)
                .and_then(|s| table::check_references(&s).map(|()| s))
                .map_err(|e| e.to_string()),
            golden: golden::load(&golden::path_for(f)),
        })
        .collect();
    let jobs: Vec<Job> = loaded
        .iter()
        .enumerate()
        .filter_map(|(i, l)| l.scenario.as_ref().ok().map(|s| (i, s)))
        .flat_map(|(i, s)| {
            s.poses
                .iter()
                .map(move |p| Job::Pose(i, *p))
                .chain((0..s.references.len()).map(move |r| Job::Reference(i, r)))
        })
        .collect();
    Suite {
        dir: dir.to_path_buf(),
        loaded,
        jobs,
    }
}

impl Suite {
    /// The units of work: every pose and reference of the scenarios that could be read.
    pub fn jobs(&self) -> usize {
        self.jobs.len()
    }

    /// Every scenario at every pose it lists, with its references and golden values, in
    /// parallel on the current rayon pool; `progress` is called once a pose or reference. A
    /// pose that is bad input is its scenario's error in the report (the others still run); an
    /// internal failure stops the suite.
    pub fn check(
        &self,
        options: SuiteOptions,
        progress: &(dyn Fn() + Sync),
    ) -> Result<SuiteRun, Failure> {
        check_loaded(&self.dir, &self.loaded, &self.jobs, options, progress)
    }
}

fn check_loaded(
    dir: &Path,
    loaded: &[Loaded],
    jobs: &[Job],
    options: SuiteOptions,
    progress: &(dyn Fn() + Sync),
) -> Result<SuiteRun, Failure> {
    let done: Vec<Done> = jobs
        .par_iter()
        .map(|job| {
            let t = Instant::now();
            let scenario = |i: usize| {
                loaded[i]
                    .scenario
                    .as_ref()
                    .expect("jobs of loaded scenarios")
            };
            let out = match job {
                Job::Pose(i, pose) => {
                    Done::Pose(Box::new(validate_pose(scenario(*i), pose)), t.elapsed())
                }
                Job::Reference(i, r) => {
                    let s = scenario(*i);
                    Done::Reference(
                        table::reference_value(s, *r, &s.references[*r]),
                        t.elapsed(),
                    )
                }
            };
            progress();
            out
        })
        .collect();

    let mut outcomes = Vec::with_capacity(loaded.len());
    let mut bless_lines = Vec::new();
    let mut bless_refused = Vec::new();
    let mut results = jobs.iter().zip(done);
    for (i, l) in loaded.iter().enumerate() {
        let file = l.file.display().to_string();
        let s = match &l.scenario {
            Ok(s) => s,
            Err(e) => {
                outcomes.push(ScenarioOutcome {
                    file,
                    scenario: None,
                    machine: None,
                    error: Some(e.clone()),
                    rows: Vec::new(),
                    seconds: 0.0,
                });
                continue;
            }
        };
        let mut poses: Vec<(PoseSpec, Result<PoseValidation, ValidationError>)> = Vec::new();
        let mut references: Vec<Result<ReferenceValue, String>> = Vec::new();
        let mut seconds = 0.0;
        for (job, result) in results.by_ref().take(s.poses.len() + s.references.len()) {
            match (job, result) {
                (Job::Pose(k, p), Done::Pose(v, t)) if *k == i => {
                    poses.push((*p, *v));
                    seconds += t.as_secs_f64();
                }
                (Job::Reference(k, _), Done::Reference(v, t)) if *k == i => {
                    references.push(v);
                    seconds += t.as_secs_f64();
                }
                _ => unreachable!("results come in the order of the jobs"),
            }
        }
        let mut errors = Vec::new();
        let mut golden = match &l.golden {
            Ok(g) => g.clone(),
            Err(e) => {
                errors.push(e.clone());
                None
            }
        };
        let valid: Vec<&PoseValidation> = poses
            .iter()
            .filter_map(|(p, v)| match v {
                Ok(v) => Some(v),
                Err(e) => {
                    errors.push(format!(
                        "pose (psi {} deg, theta {} deg, z {} mm): {e}",
                        p.psi_deg, p.theta_deg, p.z_mm
                    ));
                    None
                }
            })
            .collect();
        for (_, v) in &poses {
            if let Err(e) = v
                && let Failure::Internal(e) = crate::failure::validation_failure(e.clone())
            {
                return Err(Failure::Internal(e.context(file.clone())));
            }
        }
        let golden_poses: Vec<_> = valid.iter().map(|v| table::golden_pose(v)).collect();
        let reference_values: Vec<ReferenceValue> =
            references.iter().filter_map(|r| r.clone().ok()).collect();
        // What the models are judged by, before any golden value: the twin and the references.
        let mut judged: Vec<Row> = Vec::new();
        for v in &valid {
            judged.extend(table::other_code_rows(s, v));
        }
        for (r, reference) in s.references.iter().enumerate() {
            judged.push(table::reference_row(s, reference, &references[r]));
        }
        let failing: Vec<&Row> = judged
            .iter()
            .filter(|r| {
                r.status == Status::Fail
                    && matches!(
                        r.reference_type,
                        ReferenceType::OtherCode | ReferenceType::Analytical
                    )
            })
            .collect();
        let refuse = options.bless && !failing.is_empty() && !options.force;
        if refuse {
            bless_refused.push(format!(
                "{file}: not blessed: {} other-code or analytical row(s) fail, and a golden file \
                 must not record a disagreement ({}); fix the model, or bless with --force to \
                 bake them in",
                failing.len(),
                failing
                    .iter()
                    .take(3)
                    .map(|r| describe_row(r))
                    .collect::<Vec<_>>()
                    .join("; ")
            ));
        } else if options.bless && !failing.is_empty() {
            for r in &failing {
                bless_lines.push(format!(
                    "{file}: --force bakes in a failing row: {}",
                    describe_row(r)
                ));
            }
        }
        if options.bless && errors.is_empty() && !refuse {
            let new = golden::keep_rounding(
                golden.as_ref(),
                table::golden_of(s, &golden_poses, &reference_values),
            );
            let path = golden::path_for(&l.file);
            bless_lines.extend(golden::diff(&path, golden.as_ref(), &new));
            golden::save(&path, &new)
                .with_context(|| format!("writing {}", path.display()))
                .map_err(Failure::internal)?;
            golden = Some(new);
        }
        let mut rows = Vec::new();
        for (v, gp) in valid.iter().zip(&golden_poses) {
            rows.extend(table::other_code_rows(s, v));
            rows.extend(golden::pose_rows(&s.name, golden.as_ref(), gp));
            for r in table::references_at(s, &v.pose) {
                rows.extend(reference_rows(s, r, &references[r], golden.as_ref()));
            }
        }
        for (r, reference) in s.references.iter().enumerate() {
            if matches!(reference.quantity, Quantity::WorkPlaneRange { .. })
                || !s.poses.iter().any(|p| {
                    matches!(reference.quantity, Quantity::Frequency { pose, .. } if pose == *p)
                })
            {
                rows.extend(reference_rows(s, r, &references[r], golden.as_ref()));
            }
        }
        outcomes.push(ScenarioOutcome {
            file,
            scenario: Some(s.name.clone()),
            machine: Some(crate::report::MachineReport::of(s)),
            error: (!errors.is_empty()).then(|| errors.join("; ")),
            rows,
            seconds,
        });
    }
    let summary = summarize(&outcomes);
    Ok(SuiteRun {
        report: CheckReport {
            schema_version: SCHEMA_VERSION,
            covalid_version: env!("CARGO_PKG_VERSION").to_string(),
            dir: dir.display().to_string(),
            pass: summary.fail == 0 && summary.errors == 0,
            scenarios: outcomes,
            summary,
        },
        bless_lines,
        bless_refused,
    })
}

/// A reference's row and its golden row.
fn reference_rows(
    s: &Scenario,
    index: usize,
    value: &Result<ReferenceValue, String>,
    golden: Option<&Golden>,
) -> Vec<Row> {
    let reference = &s.references[index];
    let mut rows = vec![table::reference_row(s, reference, value)];
    if let Ok(v) = value {
        let pose = match reference.quantity {
            Quantity::Frequency { pose, .. } => Some(pose),
            Quantity::WorkPlaneRange { .. } => None,
        };
        rows.push(golden::reference_row(
            &s.name,
            pose,
            golden,
            &golden::GoldenReference {
                index,
                quantity: table::describe(&reference.quantity),
                computed: v.computed.clone(),
            },
        ));
    }
    rows
}

fn summarize(outcomes: &[ScenarioOutcome]) -> Summary {
    let rows = outcomes.iter().flat_map(|o| &o.rows);
    let count = |s: Status| rows.clone().filter(|r| r.status == s).count();
    Summary {
        rows: rows.clone().count(),
        pass: count(Status::Pass),
        fail: count(Status::Fail),
        known_deviation: count(Status::KnownDeviation),
        errors: outcomes.iter().filter(|o| o.error.is_some()).count(),
    }
}
