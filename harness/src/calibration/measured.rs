//! Measured modal data: what a hammer test at a few poses gives, read from the files test rigs
//! write (and written by `covalid measure` for a rehearsal).
//!
//! - **Frequencies**, CSV with exactly the columns `psi_deg,theta_deg,z_mm,mode,frequency_hz,
//!   std_hz`: one row per measured mode at a pose (`mode` is the measured mode's own number at
//!   that pose, 1-based; `frequency_hz` from [`MIN_FREQUENCY_HZ`] to [`MAX_FREQUENCY_HZ`];
//!   `std_hz` the measurement's standard deviation, from [`MIN_RELATIVE_STD`] to
//!   [`MAX_RELATIVE_STD`] times the frequency).
//! - **Sensors**, CSV `sensor,node,body,position_1_mm,position_2_mm,position_3_mm,direction_1,
//!   direction_2,direction_3`: one row per measured direction. `body` is `platform` (position
//!   (u, v, w) of the point in the platform frame A-uvw, direction in u, v, w) or `limb1`,
//!   `limb2`, ... (position_1 the arc length from A_i towards C_i, positions 2 and 3 the offsets from
//!   the limb's axis along x_i and y_i; direction in x_i, y_i, z_i). Directions are fixed in
//!   the body, as a glued accelerometer is, so they follow it from pose to pose. `node` is the
//!   point's label (several directions may share one; it is what UFF files key on).
//! - **Shapes**, CSV `psi_deg,theta_deg,z_mm,mode,sensor,value` (one row per pose, mode and
//!   sensor; real mode shapes, any scaling), or a universal file ([`crate::calibration::uff`]).
//!
//! Every refusal names the file, the line, the column and the value.

use std::path::Path;

use nalgebra::Vector3;

use crate::scenario::PoseSpec;

/// Bad measured data: exit 2.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}:{line}: column {column} = {value:?} is not allowed: {allowed}")]
pub struct DataError {
    /// The file.
    pub file: String,
    /// 1-based line (1 is the header; 0 for the file as a whole).
    pub line: usize,
    /// The column (or the record) at fault.
    pub column: String,
    /// The value found.
    pub value: String,
    /// What is allowed.
    pub allowed: String,
}

impl DataError {
    /// The refusal of `value` in `column` at `line` of `file`.
    pub fn new(
        file: &str,
        line: usize,
        column: &str,
        value: impl Into<String>,
        allowed: impl Into<String>,
    ) -> Self {
        Self {
            file: file.to_string(),
            line,
            column: column.to_string(),
            value: value.into(),
            allowed: allowed.into(),
        }
    }
}

/// One measured mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeasuredMode {
    /// The pose.
    pub pose: PoseSpec,
    /// The measured mode's number at that pose, 1-based.
    pub mode: usize,
    /// Its natural frequency, Hz.
    pub frequency_hz: f64,
    /// The measurement's standard deviation, Hz.
    pub std_hz: f64,
}

/// The body a sensor sits on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SensorBody {
    /// The platform.
    Platform,
    /// A limb body, 0-based.
    Limb(usize),
}

/// One measured direction at a point.
#[derive(Debug, Clone, PartialEq)]
pub struct Sensor {
    /// Its name.
    pub name: String,
    /// The point's label.
    pub node: i64,
    /// Where it is mounted.
    pub body: SensorBody,
    /// Platform: (u, v, w) from A in A-uvw; limb: (arc from A_i, offset along x_i, along y_i).
    /// Metres.
    pub position_m: Vector3<f64>,
    /// Unit direction in the body's frame (A-uvw, or the limb frame x_i, y_i, z_i).
    pub direction: Vector3<f64>,
}

/// A measured mode shape: one value per sensor, in the sensor file's order.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasuredShape {
    /// The pose.
    pub pose: PoseSpec,
    /// The measured mode's number at that pose, 1-based (as in the frequencies file).
    pub mode: usize,
    /// Per sensor, in sensor order.
    pub values: Vec<f64>,
}

/// Everything measured.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Measurements {
    /// The frequencies.
    pub modes: Vec<MeasuredMode>,
    /// The sensors (empty: frequencies only).
    pub sensors: Vec<Sensor>,
    /// The shapes (empty: frequencies only).
    pub shapes: Vec<MeasuredShape>,
}

impl Measurements {
    /// The poses measured, in the order they first appear.
    pub fn poses(&self) -> Vec<PoseSpec> {
        let mut out: Vec<PoseSpec> = Vec::new();
        for m in &self.modes {
            if !out.contains(&m.pose) {
                out.push(m.pose);
            }
        }
        out
    }

    /// The modes measured at `pose`, ascending in their number.
    pub fn at(&self, pose: &PoseSpec) -> Vec<MeasuredMode> {
        let mut v: Vec<MeasuredMode> = self
            .modes
            .iter()
            .filter(|m| m.pose == *pose)
            .copied()
            .collect();
        v.sort_by_key(|m| m.mode);
        v
    }

    /// The shape of measured mode `mode` at `pose`, if measured.
    pub fn shape(&self, pose: &PoseSpec, mode: usize) -> Option<&MeasuredShape> {
        self.shapes
            .iter()
            .find(|s| s.pose == *pose && s.mode == mode)
    }
}

/// The lowest measured frequency accepted, Hz: 0.01 Hz, below any structural mode of a
/// machine (a mode there is a rigid-body or suspension mode, which the FE model does not have).
pub const MIN_FREQUENCY_HZ: f64 = 0.01;
/// The highest, Hz: 100 kHz, beyond what modal tests of a machine structure reach (impact
/// hammers excite up to a few kHz, accelerometers stop near 20 kHz).
pub const MAX_FREQUENCY_HZ: f64 = 1e5;
/// The smallest standard deviation of a measured frequency, relative to it: 1e-9, finer than
/// any test's frequency resolution (a residual of 1e300 standard deviations is no datum).
pub const MIN_RELATIVE_STD: f64 = 1e-9;
/// The largest, relative to it: 0.5. A frequency known no better than that has not been
/// located; as a datum it only adds noise to the misfit test.
pub const MAX_RELATIVE_STD: f64 = 0.5;
/// The largest magnitude of a shape value: 1e100, any scaling but squares that stay finite
/// (the MAC multiplies them).
pub const MAX_SHAPE_VALUE: f64 = 1e100;

/// The frequencies file's columns.
pub const FREQUENCY_COLUMNS: [&str; 6] = [
    "psi_deg",
    "theta_deg",
    "z_mm",
    "mode",
    "frequency_hz",
    "std_hz",
];
/// The sensor file's columns.
pub const SENSOR_COLUMNS: [&str; 9] = [
    "sensor",
    "node",
    "body",
    "position_1_mm",
    "position_2_mm",
    "position_3_mm",
    "direction_1",
    "direction_2",
    "direction_3",
];
/// The shapes file's columns.
pub const SHAPE_COLUMNS: [&str; 6] = ["psi_deg", "theta_deg", "z_mm", "mode", "sensor", "value"];

struct Reader {
    file: String,
    records: Vec<(usize, csv::StringRecord)>,
}

impl Reader {
    /// Read a CSV file whose header must be exactly `columns`.
    fn open(path: &Path, columns: &[&str]) -> Result<Self, DataError> {
        let file = path.display().to_string();
        let fail = |line, column: &str, value: String, allowed: String| {
            DataError::new(&file, line, column, value, allowed)
        };
        let text = std::fs::read_to_string(path)
            .map_err(|e| fail(0, "(file)", file.clone(), format!("a readable file: {e}")))?;
        let mut r = csv::ReaderBuilder::new()
            .has_headers(true)
            .trim(csv::Trim::All)
            .flexible(false)
            .from_reader(text.as_bytes());
        let header = r
            .headers()
            .map_err(|e| fail(1, "(header)", String::new(), format!("a CSV header: {e}")))?
            .clone();
        for (i, name) in header.iter().enumerate() {
            if !columns.contains(&name) {
                return Err(fail(
                    1,
                    name,
                    name.to_string(),
                    format!("exactly the columns {}", columns.join(",")),
                ));
            }
            if header.iter().take(i).any(|n| n == name) {
                return Err(fail(1, name, name.to_string(), "each column once".into()));
            }
        }
        if let Some(missing) = columns.iter().find(|c| !header.iter().any(|n| n == **c)) {
            return Err(fail(
                1,
                missing,
                String::new(),
                format!(
                    "exactly the columns {} ({missing} is missing)",
                    columns.join(",")
                ),
            ));
        }
        // Rows in the order of `columns`, whatever the file's order.
        let order: Vec<usize> = columns
            .iter()
            .map(|c| header.iter().position(|n| n == *c).expect("checked above"))
            .collect();
        let mut records = Vec::new();
        for (k, rec) in r.records().enumerate() {
            // The record's own line: the reader's position is where it started looking for
            // the record, before any blank lines it skipped on the way.
            let position = match &rec {
                Ok(rec) => rec.position(),
                Err(e) => e.position(),
            };
            let line = position.map_or(k + 2, |p| {
                let bytes = text.as_bytes();
                let mut byte = (p.byte() as usize).min(bytes.len());
                while byte < bytes.len() && matches!(bytes[byte], b'\n' | b'\r') {
                    byte += 1;
                }
                1 + bytes[..byte].iter().filter(|&&b| b == b'\n').count()
            });
            let rec = rec.map_err(|e| {
                fail(
                    line,
                    "(record)",
                    String::new(),
                    format!("a CSV record of {} fields: {e}", columns.len()),
                )
            })?;
            let ordered: csv::StringRecord = order.iter().map(|&i| &rec[i]).collect();
            records.push((line, ordered));
        }
        Ok(Self { file, records })
    }

    fn fail(&self, line: usize, column: &str, value: &str, allowed: &str) -> DataError {
        DataError::new(&self.file, line, column, value, allowed)
    }

    fn number(
        &self,
        line: usize,
        rec: &csv::StringRecord,
        i: usize,
        columns: &[&str],
    ) -> Result<f64, DataError> {
        let text = &rec[i];
        match text.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(self.fail(line, columns[i], text, "a finite number")),
        }
    }
}

fn pose_of(
    r: &Reader,
    line: usize,
    rec: &csv::StringRecord,
    columns: &[&str],
) -> Result<PoseSpec, DataError> {
    let pose = PoseSpec {
        psi_deg: r.number(line, rec, 0, columns)?,
        theta_deg: r.number(line, rec, 1, columns)?,
        z_mm: r.number(line, rec, 2, columns)?,
    };
    if !(0.0..90.0).contains(&pose.theta_deg) {
        return Err(r.fail(line, columns[1], &rec[1], "from 0 up to (not including) 90"));
    }
    if pose.z_mm <= 0.0 {
        return Err(r.fail(line, columns[2], &rec[2], "a height > 0"));
    }
    Ok(pose)
}

fn mode_of(
    r: &Reader,
    line: usize,
    rec: &csv::StringRecord,
    i: usize,
    columns: &[&str],
) -> Result<usize, DataError> {
    match rec[i].parse::<usize>() {
        Ok(m) if (1..=1000).contains(&m) => Ok(m),
        _ => Err(r.fail(
            line,
            columns[i],
            &rec[i],
            "a whole number from 1 to 1000 (1-based)",
        )),
    }
}

/// Read a frequencies file.
pub fn read_frequencies(path: &Path) -> Result<Vec<MeasuredMode>, DataError> {
    let c = &FREQUENCY_COLUMNS;
    let r = Reader::open(path, c)?;
    let mut out: Vec<MeasuredMode> = Vec::with_capacity(r.records.len());
    for (line, rec) in &r.records {
        let pose = pose_of(&r, *line, rec, c)?;
        let mode = mode_of(&r, *line, rec, 3, c)?;
        let frequency_hz = r.number(*line, rec, 4, c)?;
        if !(MIN_FREQUENCY_HZ..=MAX_FREQUENCY_HZ).contains(&frequency_hz) {
            return Err(r.fail(
                *line,
                c[4],
                &rec[4],
                &format!(
                    "a frequency from {MIN_FREQUENCY_HZ} to {MAX_FREQUENCY_HZ:e} Hz (a \
                     structure's mode as a hammer or shaker test measures it)"
                ),
            ));
        }
        let std_hz = r.number(*line, rec, 5, c)?;
        if !(std_hz > 0.0
            && std_hz >= MIN_RELATIVE_STD * frequency_hz
            && std_hz <= MAX_RELATIVE_STD * frequency_hz)
        {
            return Err(r.fail(
                *line,
                c[5],
                &rec[5],
                &format!(
                    "a standard deviation > 0 from {MIN_RELATIVE_STD:e} to {MAX_RELATIVE_STD} \
                     times the row's frequency ({:e} to {:e} Hz here): below, finer than any \
                     test resolves a frequency; above, a mode not located at all",
                    MIN_RELATIVE_STD * frequency_hz,
                    MAX_RELATIVE_STD * frequency_hz
                ),
            ));
        }
        if out.iter().any(|m| m.pose == pose && m.mode == mode) {
            return Err(r.fail(*line, c[3], &rec[3], "each mode once at a pose"));
        }
        out.push(MeasuredMode {
            pose,
            mode,
            frequency_hz,
            std_hz,
        });
    }
    if out.is_empty() {
        return Err(r.fail(0, "(file)", "", "at least one measured mode"));
    }
    Ok(out)
}

/// Read a sensor file.
pub fn read_sensors(path: &Path) -> Result<Vec<Sensor>, DataError> {
    let c = &SENSOR_COLUMNS;
    let r = Reader::open(path, c)?;
    let mut out: Vec<Sensor> = Vec::with_capacity(r.records.len());
    for (line, rec) in &r.records {
        let name = rec[0].to_string();
        if name.is_empty() || out.iter().any(|s| s.name == name) {
            return Err(r.fail(*line, c[0], &name, "a name, each sensor once"));
        }
        let node = rec[1]
            .parse::<i64>()
            .map_err(|_| r.fail(*line, c[1], &rec[1], "a whole number (the point's label)"))?;
        let body = match &rec[2] {
            "platform" => SensorBody::Platform,
            other => match other
                .strip_prefix("limb")
                .and_then(|n| n.parse::<usize>().ok())
                .filter(|n| (1..=64).contains(n) && other == format!("limb{n}"))
            {
                Some(n) => SensorBody::Limb(n - 1),
                None => {
                    return Err(r.fail(
                        *line,
                        c[2],
                        other,
                        "platform, or limb1, limb2, ... (the limb's number)",
                    ));
                }
            },
        };
        let mut position = Vector3::zeros();
        for a in 0..3 {
            let v = r.number(*line, rec, 3 + a, c)?;
            if v.abs() > 1e5 {
                return Err(r.fail(*line, c[3 + a], &rec[3 + a], "within 100 m (1e5 mm)"));
            }
            position[a] = v * 1e-3;
        }
        let mut direction = Vector3::zeros();
        for a in 0..3 {
            direction[a] = r.number(*line, rec, 6 + a, c)?;
        }
        let norm = direction.norm();
        if norm.is_nan() || norm <= 1e-9 {
            return Err(r.fail(
                *line,
                c[6],
                &rec[6],
                "a direction that is not zero (it is normalised)",
            ));
        }
        out.push(Sensor {
            name,
            node,
            body,
            position_m: position,
            direction: direction / norm,
        });
    }
    if out.is_empty() {
        return Err(r.fail(0, "(file)", "", "at least one sensor"));
    }
    Ok(out)
}

/// Read a shapes file against `sensors`: every (pose, mode) it lists must give a value for
/// every sensor.
pub fn read_shapes(path: &Path, sensors: &[Sensor]) -> Result<Vec<MeasuredShape>, DataError> {
    let c = &SHAPE_COLUMNS;
    let r = Reader::open(path, c)?;
    let mut out: Vec<(MeasuredShape, Vec<bool>, usize)> = Vec::new();
    for (line, rec) in &r.records {
        let pose = pose_of(&r, *line, rec, c)?;
        let mode = mode_of(&r, *line, rec, 3, c)?;
        let Some(k) = sensors.iter().position(|s| s.name == rec[4]) else {
            return Err(r.fail(*line, c[4], &rec[4], "a sensor of the sensor file"));
        };
        let value = r.number(*line, rec, 5, c)?;
        if value.abs() > MAX_SHAPE_VALUE {
            return Err(r.fail(
                *line,
                c[5],
                &rec[5],
                &format!(
                    "a shape value within {MAX_SHAPE_VALUE:e} in magnitude (any scaling, but \
                     squares that stay finite)"
                ),
            ));
        }
        let entry = match out
            .iter_mut()
            .position(|(s, _, _)| s.pose == pose && s.mode == mode)
        {
            Some(i) => &mut out[i],
            None => {
                out.push((
                    MeasuredShape {
                        pose,
                        mode,
                        values: vec![0.0; sensors.len()],
                    },
                    vec![false; sensors.len()],
                    *line,
                ));
                out.last_mut().expect("pushed")
            }
        };
        if entry.1[k] {
            return Err(r.fail(*line, c[4], &rec[4], "each sensor once per pose and mode"));
        }
        entry.0.values[k] = value;
        entry.1[k] = true;
    }
    for (shape, seen, line) in &out {
        if let Some(k) = seen.iter().position(|s| !s) {
            return Err(r.fail(
                *line,
                c[4],
                &sensors[k].name,
                &format!(
                    "a value for every sensor of mode {} at this pose ({} has none)",
                    shape.mode, sensors[k].name
                ),
            ));
        }
    }
    Ok(out.into_iter().map(|(s, _, _)| s).collect())
}

/// Write a frequencies file (refusing to replace one).
pub fn write_frequencies(path: &Path, modes: &[MeasuredMode]) -> anyhow::Result<()> {
    write_frequencies_as(path, modes, false)
}

/// Write a frequencies file, replacing one only when `force` (`covalid identify --force`).
pub fn write_frequencies_as(
    path: &Path,
    modes: &[MeasuredMode],
    force: bool,
) -> anyhow::Result<()> {
    let mut w = csv::Writer::from_writer(crate::maps::workplane::create_output(path, force)?);
    w.write_record(FREQUENCY_COLUMNS)?;
    for m in modes {
        w.write_record([
            format!("{}", m.pose.psi_deg),
            format!("{}", m.pose.theta_deg),
            format!("{}", m.pose.z_mm),
            m.mode.to_string(),
            format!("{:.9}", m.frequency_hz),
            format!("{:.9}", m.std_hz),
        ])?;
    }
    w.flush()?;
    Ok(())
}

/// Write a shapes file (refusing to replace one).
pub fn write_shapes(
    path: &Path,
    sensors: &[Sensor],
    shapes: &[MeasuredShape],
) -> anyhow::Result<()> {
    write_shapes_as(path, sensors, shapes, false)
}

/// Write a shapes file, replacing one only when `force` (`covalid identify --force`).
pub fn write_shapes_as(
    path: &Path,
    sensors: &[Sensor],
    shapes: &[MeasuredShape],
    force: bool,
) -> anyhow::Result<()> {
    let mut w = csv::Writer::from_writer(crate::maps::workplane::create_output(path, force)?);
    w.write_record(SHAPE_COLUMNS)?;
    for s in shapes {
        for (sensor, v) in sensors.iter().zip(&s.values) {
            w.write_record([
                format!("{}", s.pose.psi_deg),
                format!("{}", s.pose.theta_deg),
                format!("{}", s.pose.z_mm),
                s.mode.to_string(),
                sensor.name.clone(),
                format!("{v:.9e}"),
            ])?;
        }
    }
    w.flush()?;
    Ok(())
}
