//! The results table: one row a design (its index, the parameters' values, the outputs, the
//! status and the reason), as Parquet (arrow's writer; the unit and meaning of every column
//! in its field metadata, the study in the file's key-value metadata) and as CSV. A file is
//! written under a temporary name in its own folder and renamed, so a reader (a merge, a
//! second shard) never sees half a file, and an interrupted run leaves none.

use std::{
    collections::HashMap,
    fs::File,
    path::{Path, PathBuf},
    sync::Arc,
};

use arrow_array::{Array, ArrayRef, Float64Array, RecordBatch, StringArray, UInt64Array};
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use parquet::{
    arrow::{ArrowWriter, arrow_reader::ParquetRecordBatchReaderBuilder},
    basic::Compression,
    file::{metadata::KeyValue, properties::WriterProperties},
};

use super::StudyError;
use super::evaluate::{DesignRow, OutputColumn, Status};
use super::spec::Study;

/// Key-value metadata keys of a results file.
pub mod keys {
    /// The study's hash ([`crate::study::spec::study_hash`]).
    pub const HASH: &str = "covalid.study_hash";
    /// The covalid version that computed the rows.
    pub const VERSION: &str = "covalid.version";
    /// The study file's text.
    pub const STUDY: &str = "covalid.study_toml";
    /// The study file's path as given.
    pub const STUDY_PATH: &str = "covalid.study_path";
    /// The scenario's text.
    pub const SCENARIO: &str = "covalid.scenario_toml";
    /// The scenario's source: a built-in's name or a file's path.
    pub const SCENARIO_SOURCE: &str = "covalid.scenario_source";
    /// `I/N` for a shard's part; absent in a whole study's results.
    pub const SHARD: &str = "covalid.shard";
    /// The design rows the file holds, `start..end`.
    pub const ROWS: &str = "covalid.rows";
    /// Wall time of the evaluation, s.
    pub const ELAPSED: &str = "covalid.elapsed_s";
}

fn internal(e: impl std::fmt::Display) -> StudyError {
    StudyError::Internal(e.to_string())
}

fn meta(unit: &str, description: &str) -> HashMap<String, String> {
    HashMap::from([
        ("unit".to_string(), unit.to_string()),
        ("description".to_string(), description.to_string()),
    ])
}

/// The results' arrow schema: `index`, one Float64 a parameter (named by its field), one
/// nullable Float64 an output, `status`, `reason`; each with its `unit` and `description`.
pub fn schema(study: &Study, outputs: &[OutputColumn]) -> SchemaRef {
    let mut f = vec![
        Field::new("index", DataType::UInt64, false)
            .with_metadata(meta("1", "the design's row in the study's design, 0-based")),
    ];
    for p in &study.parameters {
        f.push(
            Field::new(p.field.path.as_str(), DataType::Float64, false).with_metadata(meta(
                p.field.unit,
                &format!("the design's value of the scenario field {}", p.field.path),
            )),
        );
    }
    for c in outputs {
        f.push(
            Field::new(c.name.as_str(), DataType::Float64, true)
                .with_metadata(meta(c.unit, &c.description)),
        );
    }
    f.push(Field::new("status", DataType::Utf8, false).with_metadata(meta(
        "",
        "ok: every output computed; refused: the scenario validation (or an output's pose or cut) refused the design; failed: a solver failed",
    )));
    f.push(
        Field::new("reason", DataType::Utf8, false).with_metadata(meta(
            "",
            "why the design was refused or failed (empty when ok)",
        )),
    );
    Arc::new(Schema::new(f))
}

/// The rows as one arrow batch under `schema`.
fn batch(schema: &SchemaRef, d: usize, rows: &[DesignRow]) -> Result<RecordBatch, StudyError> {
    let n_out = schema.fields().len() - d - 3;
    let mut cols: Vec<ArrayRef> = vec![Arc::new(UInt64Array::from(
        rows.iter().map(|r| r.index as u64).collect::<Vec<_>>(),
    ))];
    for j in 0..d {
        cols.push(Arc::new(Float64Array::from(
            rows.iter().map(|r| r.values[j]).collect::<Vec<_>>(),
        )));
    }
    for k in 0..n_out {
        cols.push(Arc::new(Float64Array::from(
            rows.iter().map(|r| r.outputs[k]).collect::<Vec<_>>(),
        )));
    }
    cols.push(Arc::new(StringArray::from(
        rows.iter().map(|r| r.status.name()).collect::<Vec<_>>(),
    )));
    cols.push(Arc::new(StringArray::from(
        rows.iter().map(|r| r.reason.as_str()).collect::<Vec<_>>(),
    )));
    RecordBatch::try_new(schema.clone(), cols).map_err(internal)
}

/// A temporary name beside `path` (hidden, with the process id), for an atomic write.
fn temporary(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    path.with_file_name(format!(".{name}.tmp-{}", std::process::id()))
}

/// Move the finished `tmp` to `path`: refused if `path` appeared meanwhile and not `force`.
fn publish(tmp: &Path, path: &Path, force: bool) -> Result<(), StudyError> {
    if !force && path.exists() {
        let _ = std::fs::remove_file(tmp);
        return Err(StudyError::Input(format!(
            "{}: already exists; pass --force to replace it",
            path.display()
        )));
    }
    std::fs::rename(tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(tmp);
        internal(format!(
            "moving {} to {}: {e}",
            tmp.display(),
            path.display()
        ))
    })
}

/// Write `rows` to `path` as Parquet with the key-value metadata `kv`, atomically.
pub fn write_parquet(
    path: &Path,
    schema: &SchemaRef,
    d: usize,
    rows: &[DesignRow],
    kv: Vec<(String, String)>,
    force: bool,
) -> Result<(), StudyError> {
    let tmp = temporary(path);
    let result = (|| {
        let file =
            File::create(&tmp).map_err(|e| internal(format!("creating {}: {e}", tmp.display())))?;
        let props = WriterProperties::builder()
            // Snappy: every Parquet reader has it, and the pure-Rust codec builds in seconds.
            .set_compression(Compression::SNAPPY)
            .set_key_value_metadata(Some(
                kv.into_iter()
                    .map(|(key, value)| KeyValue {
                        key,
                        value: Some(value),
                    })
                    .collect(),
            ))
            .build();
        let mut w = ArrowWriter::try_new(file, schema.clone(), Some(props)).map_err(internal)?;
        w.write(&batch(schema, d, rows)?).map_err(internal)?;
        w.close().map_err(internal)?;
        Ok(())
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(e);
    }
    publish(&tmp, path, force)
}

/// A results file read back.
#[derive(Debug, Clone)]
pub struct ResultsFile {
    /// Its key-value metadata.
    pub kv: HashMap<String, String>,
    /// Its schema.
    pub schema: SchemaRef,
    /// Its rows.
    pub rows: Vec<DesignRow>,
}

fn bad(path: &Path, what: impl std::fmt::Display) -> StudyError {
    StudyError::Input(format!("{}: {what}", path.display()))
}

/// Read a results or part file: its metadata, schema and rows (`index`, then Float64
/// parameters until the first nullable column, the nullable outputs, `status`, `reason`).
pub fn read_parquet(path: &Path) -> Result<ResultsFile, StudyError> {
    let file = File::open(path).map_err(|e| bad(path, e))?;
    let builder = ParquetRecordBatchReaderBuilder::try_new(file)
        .map_err(|e| bad(path, format!("not a Parquet file covalid can read: {e}")))?;
    let kv: HashMap<String, String> = builder
        .metadata()
        .file_metadata()
        .key_value_metadata()
        .map(|v| {
            v.iter()
                .filter_map(|k| k.value.clone().map(|v| (k.key.clone(), v)))
                .collect()
        })
        .unwrap_or_default();
    let schema = builder.schema().clone();
    let fields = schema.fields();
    let n = fields.len();
    let shape_ok = n >= 3
        && fields[0].name() == "index"
        && fields[n - 2].name() == "status"
        && fields[n - 1].name() == "reason";
    if !shape_ok {
        return Err(bad(
            path,
            "not a covalid study's results (index ... status, reason)",
        ));
    }
    let d = fields[1..n - 2]
        .iter()
        .take_while(|f| !f.is_nullable())
        .count();
    let reader = builder.build().map_err(|e| bad(path, e))?;
    let mut rows = Vec::new();
    for b in reader {
        let b = b.map_err(|e| bad(path, e))?;
        let f64s = |i: usize| {
            b.column(i)
                .as_any()
                .downcast_ref::<Float64Array>()
                .ok_or_else(|| bad(path, format!("column {} is not Float64", fields[i].name())))
        };
        let strs = |i: usize| {
            b.column(i)
                .as_any()
                .downcast_ref::<StringArray>()
                .ok_or_else(|| bad(path, format!("column {} is not text", fields[i].name())))
        };
        let index = b
            .column(0)
            .as_any()
            .downcast_ref::<UInt64Array>()
            .ok_or_else(|| bad(path, "column index is not UInt64"))?;
        let params: Vec<&Float64Array> = (1..1 + d).map(f64s).collect::<Result<_, _>>()?;
        let outs: Vec<&Float64Array> = (1 + d..n - 2).map(f64s).collect::<Result<_, _>>()?;
        let (status, reason) = (strs(n - 2)?, strs(n - 1)?);
        for r in 0..b.num_rows() {
            let s = status.value(r);
            rows.push(DesignRow {
                index: index.value(r) as usize,
                values: params.iter().map(|a| a.value(r)).collect(),
                outputs: outs
                    .iter()
                    .map(|a| (!a.is_null(r)).then(|| a.value(r)))
                    .collect(),
                status: Status::parse(s).ok_or_else(|| {
                    bad(
                        path,
                        format!("row {r}: status '{s}' is not ok, refused or failed"),
                    )
                })?,
                reason: reason.value(r).to_string(),
            });
        }
    }
    Ok(ResultsFile { kv, schema, rows })
}

/// A value as the CSV writes it: the shortest text that reads back to the same f64 (empty
/// where there is none).
fn cell(v: Option<f64>) -> String {
    v.map_or_else(String::new, |x| format!("{x}"))
}

/// Write the rows as CSV under `schema`'s column names (units are in the names), atomically.
pub fn write_csv(
    path: &Path,
    schema: &SchemaRef,
    rows: &[DesignRow],
    force: bool,
) -> Result<(), StudyError> {
    let tmp = temporary(path);
    let result = (|| {
        let mut w = csv::Writer::from_path(&tmp).map_err(internal)?;
        w.write_record(schema.fields().iter().map(|f| f.name().as_str()))
            .map_err(internal)?;
        for r in rows {
            let mut rec = vec![r.index.to_string()];
            rec.extend(r.values.iter().map(|v| cell(Some(*v))));
            rec.extend(r.outputs.iter().map(|v| cell(*v)));
            rec.push(r.status.name().to_string());
            rec.push(r.reason.clone());
            w.write_record(&rec).map_err(internal)?;
        }
        w.flush().map_err(internal)
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(e);
    }
    publish(&tmp, path, force)
}
