//! Design studies (`covalid study`): many variants of one scenario, drawn by a design of
//! experiments over some of its scalar fields, each evaluated for the outputs a study names,
//! on one machine or in shards on many, with variance-based (Sobol') sensitivity indices.
//!
//! - [`spec`]: the study file (TOML) read and checked against its scenario, and its hash;
//! - [`design`]: the design drawn (`covalid_numerics::doe`), each row written into the
//!   scenario's text and validated as a scenario, and a shard's share of the rows;
//! - [`evaluate`]: one design's outputs through the maps', the model's and the lobes'
//!   library functions, in parallel over designs;
//! - [`results`]: the rows as Parquet (units in the field metadata, the study in the
//!   key-value metadata) and CSV, written atomically;
//! - [`summary`]: spreads, Sobol' indices and the JSON report;
//! - [`plot`]: the PNG figures;
//! - [`text`]: a shard's line and a study's summary for people.
//!
//! This face runs a whole study, one shard, or the merge of a folder of shards, and writes
//! the same files for a whole study and a merge: `results.parquet`, `results.csv`,
//! `study.json`, `plots/*.png` and `study.rrd`.

pub mod design;
pub mod evaluate;
pub mod plot;
pub mod results;
pub mod spec;
pub mod summary;
pub mod text;

use std::{
    collections::BTreeMap,
    path::{Path, PathBuf},
    time::Instant,
};

pub use design::{Design, Shard, resolve_shard};
pub use evaluate::{DesignRow, OutputColumn, Status, columns};
pub use spec::{Study, load};

use crate::maps::figures::{SweepFigure, SweepSeries};
use crate::report::study::{StudyReport, StudyShardReport};
use results::keys;

/// What a study refuses (bad input: exit 2) or fails at (exit 3).
#[derive(Debug, Clone, thiserror::Error)]
pub enum StudyError {
    /// The study file, a flag, a folder or a part file is wrong.
    #[error("{0}")]
    Input(String),
    /// Something failed inside (a file that cannot be written after its folder was checked).
    #[error("{0}")]
    Internal(String),
}

/// The results' file names in an output folder.
pub const RESULTS_PARQUET: &str = "results.parquet";
/// The CSV twin of the results.
pub const RESULTS_CSV: &str = "results.csv";
/// The JSON summary.
pub const SUMMARY_JSON: &str = "study.json";
/// The recording.
pub const RECORDING: &str = "study.rrd";
/// The figures' folder.
pub const PLOTS: &str = "plots";

/// The files a whole study (or a merge) writes, relative to its folder, in order.
pub fn planned_files(study: &Study, record: bool) -> Vec<String> {
    let cols = columns(study);
    let mut f = vec![
        RESULTS_PARQUET.to_string(),
        RESULTS_CSV.to_string(),
        SUMMARY_JSON.to_string(),
    ];
    for c in cols.iter().filter(|c| c.indices) {
        for p in &study.parameters {
            f.push(format!(
                "{PLOTS}/{}-vs-{}.png",
                plot::file_stem(&c.name),
                plot::file_stem(&p.field.path)
            ));
        }
        if study.method == spec::Method::Saltelli {
            f.push(format!("{PLOTS}/sobol-{}.png", plot::file_stem(&c.name)));
        }
    }
    if record {
        f.push(RECORDING.to_string());
    }
    f
}

/// Refuse, before any work, to write over a file of `planned` in `dir` unless `force`;
/// create `dir` and its plots folder.
pub fn prepare(dir: &Path, planned: &[String], force: bool) -> Result<(), StudyError> {
    let files: Vec<PathBuf> = planned.iter().map(|f| dir.join(f)).collect();
    crate::maps::workplane::prepare_output(dir, &files, force).map_err(StudyError::Input)?;
    std::fs::create_dir_all(dir.join(PLOTS))
        .map_err(|e| StudyError::Input(format!("creating {}: {e}", dir.join(PLOTS).display())))
}

fn kv(study: &Study, version: &str) -> Vec<(String, String)> {
    vec![
        (keys::HASH.into(), study.hash_for(version)),
        (keys::VERSION.into(), version.to_string()),
        (keys::STUDY.into(), study.text.clone()),
        (keys::STUDY_PATH.into(), study.path.display().to_string()),
        (keys::SCENARIO.into(), study.scenario.text.clone()),
        (
            keys::SCENARIO_SOURCE.into(),
            spec::source_key(&study.scenario.source),
        ),
    ]
}

/// A whole study: every row evaluated here (`progress` once a design), then [`finish`]ed
/// into `dir` (checked beforehand with [`prepare`]).
pub fn run_whole(
    study: &Study,
    dir: &Path,
    force: bool,
    record: bool,
    progress: &(dyn Fn() + Sync),
) -> Result<StudyReport, StudyError> {
    let design = design::draw(study)?;
    let start = Instant::now();
    let rows = evaluate::evaluate(study, &design, 0..study.rows(), progress);
    let elapsed = start.elapsed().as_secs_f64();
    finish(
        study,
        env!("CARGO_PKG_VERSION"),
        &design,
        &rows,
        1,
        elapsed,
        dir,
        force,
        record,
    )
}

/// Write a study's results, summary, figures and recording into `dir`; the summary.
#[allow(clippy::too_many_arguments)]
pub fn finish(
    study: &Study,
    version: &str,
    design: &Design,
    rows: &[DesignRow],
    shards: usize,
    evaluation_s: f64,
    dir: &Path,
    force: bool,
    record: bool,
) -> Result<StudyReport, StudyError> {
    let cols = columns(study);
    let schema = results::schema(study, &cols);
    let d = study.parameters.len();
    let mut meta = kv(study, version);
    meta.push((keys::ROWS.into(), format!("0..{}", rows.len())));
    meta.push((keys::ELAPSED.into(), format!("{evaluation_s}")));
    results::write_parquet(&dir.join(RESULTS_PARQUET), &schema, d, rows, meta, force)?;
    results::write_csv(&dir.join(RESULTS_CSV), &schema, rows, force)?;
    let indices = summary::indices(study, design, &cols, rows)?;

    let mut files = vec![RESULTS_PARQUET.to_string(), RESULTS_CSV.to_string()];
    let plot_err = |e: crate::maps::plot::PlotError| StudyError::Internal(e.to_string());
    let scatter = plot::scatter_figures(study, &cols, rows);
    for (name, fig) in &scatter {
        let rel = format!("{PLOTS}/{name}");
        crate::maps::plot::sweep_png(fig, &dir.join(&rel), force).map_err(plot_err)?;
        files.push(rel);
    }
    let mut figs: Vec<SweepFigure> = scatter.into_iter().map(|(_, f)| f).collect();
    if let Some(list) = &indices {
        for (name, s) in list {
            let rel = format!("{PLOTS}/sobol-{}.png", plot::file_stem(name));
            if plot::indices_png(study, name, s, &dir.join(&rel), force).map_err(plot_err)? {
                files.push(rel);
            }
            if let Some(e) = s.estimates() {
                let x: Vec<f64> = (1..=d).map(|i| i as f64).collect();
                let pick = |f: fn(&covalid_numerics::doe::ParameterIndices) -> f64| {
                    // A point a run, as the scatters: the parameters are categories.
                    let mut xs = Vec::new();
                    let mut ys = Vec::new();
                    for (xi, p) in x.iter().zip(&e.parameters) {
                        xs.extend([*xi, *xi]);
                        ys.extend([f(p), f64::NAN]);
                    }
                    (xs, ys)
                };
                let (x1, y1) = pick(|p| p.first[0]);
                let (x2, y2) = pick(|p| p.total[0]);
                figs.push(SweepFigure {
                    title: format!(
                        "Sobol' indices of {name} against the parameter's number ({})",
                        study
                            .parameters
                            .iter()
                            .enumerate()
                            .map(|(i, p)| format!("{}: {}", i + 1, p.field.path))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                    x_label: "parameter (number)".into(),
                    y_label: "index (dimensionless)".into(),
                    log_x: false,
                    series: vec![
                        SweepSeries {
                            name: "first-order S_i".into(),
                            x: x1,
                            y: y1,
                        },
                        SweepSeries {
                            name: "total ST_i".into(),
                            x: x2,
                            y: y2,
                        },
                    ],
                    reference_x: None,
                });
            }
        }
    }
    if record && !figs.is_empty() {
        let path = dir.join(RECORDING);
        if !force && path.exists() {
            return Err(StudyError::Input(format!(
                "{}: already exists; pass --force to replace it",
                path.display()
            )));
        }
        crate::record::record_study_file(&path, &format!("study {}", study.raw.name), &figs)
            .map_err(|e| StudyError::Internal(format!("{e:#}")))?;
        files.push(RECORDING.to_string());
    }
    files.insert(2, SUMMARY_JSON.to_string());
    let report = summary::report(
        study,
        version,
        &cols,
        rows,
        indices.as_deref(),
        shards,
        evaluation_s,
        files,
    );
    let json = serde_json::to_string_pretty(&report)
        .map_err(|e| StudyError::Internal(e.to_string()))?
        + "\n";
    crate::maps::workplane::write_output(&dir.join(SUMMARY_JSON), &json, force)
        .map_err(|e| StudyError::Internal(format!("{e:#}")))?;
    Ok(report)
}

/// One shard: its rows evaluated and written to `dir/part-I-of-N.parquet` (atomically); a
/// part that exists is kept (`skipped`) unless `force`.
pub fn run_shard(
    study: &Study,
    shard: Shard,
    dir: &Path,
    force: bool,
    progress: &(dyn Fn() + Sync),
) -> Result<StudyShardReport, StudyError> {
    let design = design::draw(study)?;
    let range = shard.rows(study.rows(), study.group_len());
    let part = dir.join(shard.part_name());
    let version = env!("CARGO_PKG_VERSION");
    let mut report = StudyShardReport {
        schema_version: crate::report::SCHEMA_VERSION,
        study: study.raw.name.clone(),
        machine: crate::report::MachineReport::of(&study.scenario),
        covalid_version: version.to_string(),
        study_hash: study.hash(),
        shard: shard.index,
        of: shard.count,
        rows: [range.start, range.end],
        designs: range.len(),
        ok: 0,
        refused: 0,
        failed: 0,
        elapsed_s: 0.0,
        designs_per_second: 0.0,
        part: part.display().to_string(),
        skipped: false,
    };
    if dir.exists() && !dir.is_dir() {
        return Err(StudyError::Input(format!(
            "--out = {}: not allowed: it exists and is not a folder",
            dir.display()
        )));
    }
    if part.exists() && !force {
        report.skipped = true;
        return Ok(report);
    }
    std::fs::create_dir_all(dir)
        .map_err(|e| StudyError::Input(format!("creating {}: {e}", dir.display())))?;
    let start = Instant::now();
    let rows = evaluate::evaluate(study, &design, range.clone(), progress);
    let elapsed = start.elapsed().as_secs_f64();
    let cols = columns(study);
    let mut meta = kv(study, version);
    meta.push((
        keys::SHARD.into(),
        format!("{}/{}", shard.index, shard.count),
    ));
    meta.push((keys::ROWS.into(), format!("{}..{}", range.start, range.end)));
    meta.push((keys::ELAPSED.into(), format!("{elapsed}")));
    results::write_parquet(
        &part,
        &results::schema(study, &cols),
        study.parameters.len(),
        &rows,
        meta,
        force,
    )?;
    let count = |s: Status| rows.iter().filter(|r| r.status == s).count();
    report.ok = count(Status::Ok);
    report.refused = count(Status::Refused);
    report.failed = count(Status::Failed);
    report.elapsed_s = elapsed;
    report.designs_per_second = if elapsed > 0.0 {
        rows.len() as f64 / elapsed
    } else {
        0.0
    };
    Ok(report)
}

/// `part-I-of-N.parquet` -> (I, N).
fn parse_part_name(name: &str) -> Option<(usize, usize)> {
    let rest = name.strip_prefix("part-")?.strip_suffix(".parquet")?;
    let (i, n) = rest.split_once("-of-")?;
    Some((i.parse().ok()?, n.parse().ok()?))
}

/// The parts of `dir`, checked, and the study they rebuild: every part `part-I-of-N.parquet`
/// for one N present exactly once, all of one study (hash) and schema, each holding exactly
/// its shard's rows. Returns the study, the version that computed it, its rows in order,
/// the shard count and the summed evaluation time.
pub fn read_parts(dir: &Path) -> Result<(Study, String, Vec<DesignRow>, usize, f64), StudyError> {
    let input = StudyError::Input;
    let entries =
        std::fs::read_dir(dir).map_err(|e| input(format!("merge {}: {e}", dir.display())))?;
    let mut parts: Vec<((usize, usize), PathBuf)> = Vec::new();
    for e in entries {
        let e = e.map_err(|e| input(format!("merge {}: {e}", dir.display())))?;
        let name = e.file_name().to_string_lossy().into_owned();
        if !(name.starts_with("part-") && name.ends_with(".parquet")) {
            continue;
        }
        let (i, n) = parse_part_name(&name).ok_or_else(|| {
            input(format!(
                "{}: not allowed: a part's name is part-I-of-N.parquet with whole numbers I < N",
                e.path().display()
            ))
        })?;
        parts.push(((i, n), e.path()));
    }
    if parts.is_empty() {
        return Err(input(format!(
            "merge {}: no part files (part-I-of-N.parquet) in it",
            dir.display()
        )));
    }
    parts.sort();
    let count = parts[0].0.1;
    if let Some((_, p)) = parts.iter().find(|((_, n), _)| *n != count) {
        return Err(input(format!(
            "{}: a part of a study in a different number of shards than {} (of {count}); \
             allowed: one count for every part",
            p.display(),
            parts[0].1.display()
        )));
    }
    Shard::new(0, count, &format!("{}", parts[0].1.display()))?;
    let mut by_index: BTreeMap<usize, &PathBuf> = BTreeMap::new();
    for ((i, _), p) in &parts {
        if *i >= count {
            return Err(input(format!(
                "{}: shard index {i} of {count}: not allowed: an index from 0 to {}",
                p.display(),
                count - 1
            )));
        }
        if let Some(first) = by_index.insert(*i, p) {
            return Err(input(format!(
                "{} and {}: shard {i} of {count} is there twice; allowed: each part once",
                first.display(),
                p.display()
            )));
        }
    }
    let missing: Vec<String> = (0..count)
        .filter(|i| !by_index.contains_key(i))
        .map(|i| format!("part-{i}-of-{count}.parquet"))
        .collect();
    if !missing.is_empty() {
        return Err(input(format!(
            "merge {}: missing {} of {count} parts: {} (run those shards, then merge)",
            dir.display(),
            missing.len(),
            missing.join(", ")
        )));
    }
    let files: Vec<(PathBuf, results::ResultsFile)> = by_index
        .values()
        .map(|p| results::read_parquet(p).map(|f| ((*p).clone(), f)))
        .collect::<Result<_, _>>()?;
    let get = |p: &Path, f: &results::ResultsFile, k: &str| {
        f.kv.get(k).cloned().ok_or_else(|| {
            input(format!(
                "{}: no {k} in its metadata: not a part covalid study wrote",
                p.display()
            ))
        })
    };
    let (p0, f0) = &files[0];
    let hash = get(p0, f0, keys::HASH)?;
    let version = get(p0, f0, keys::VERSION)?;
    for (p, f) in &files {
        let h = get(p, f, keys::HASH)?;
        if h != hash {
            return Err(input(format!(
                "{}: a part of another study (hash {h}, not {hash} as {}): not allowed: every \
                 part from the same study file, scenario and covalid version",
                p.display(),
                p0.display()
            )));
        }
    }
    let study = spec::from_texts(
        &get(p0, f0, keys::STUDY)?,
        Path::new(&get(p0, f0, keys::STUDY_PATH)?),
        &get(p0, f0, keys::SCENARIO)?,
        &get(p0, f0, keys::SCENARIO_SOURCE)?,
    )?;
    if study.hash_for(&version) != hash {
        return Err(input(format!(
            "{}: the study its metadata holds does not give its hash {hash}: a damaged part",
            p0.display()
        )));
    }
    let schema = results::schema(&study, &columns(&study));
    let mut rows = Vec::with_capacity(study.rows());
    let mut elapsed = 0.0;
    for (i, (p, f)) in files.into_iter().enumerate() {
        if f.schema.fields() != schema.fields() {
            return Err(input(format!(
                "{}: its columns differ from the study's (a different schema): not allowed",
                p.display()
            )));
        }
        let range = Shard { index: i, count }.rows(study.rows(), study.group_len());
        let indices: Vec<usize> = f.rows.iter().map(|r| r.index).collect();
        if indices != range.clone().collect::<Vec<_>>() {
            return Err(input(format!(
                "{}: holds rows other than shard {i}'s {}..{}",
                p.display(),
                range.start,
                range.end
            )));
        }
        elapsed +=
            f.kv.get(keys::ELAPSED)
                .and_then(|s| s.parse::<f64>().ok())
                .unwrap_or(0.0);
        rows.extend(f.rows);
    }
    Ok((study, version, rows, count, elapsed))
}

/// Merge the parts of `dir` into the whole study's files (in `dir`, checked with
/// [`prepare`] first); the summary.
pub fn merge(dir: &Path, force: bool, record: bool) -> Result<StudyReport, StudyError> {
    let (study, version, rows, count, elapsed) = read_parts(dir)?;
    prepare(dir, &planned_files(&study, record), force)?;
    let design = design::draw(&study)?;
    finish(
        &study, &version, &design, &rows, count, elapsed, dir, force, record,
    )
}
