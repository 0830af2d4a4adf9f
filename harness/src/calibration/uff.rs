//! The universal file format (UFF/UNV, ASCII) as modal test software writes it. No well-kept
//! Rust crate reads it, so it is read and written here by its fixed-width Fortran records, and
//! tested against pyuff (<https://github.com/ladisk/pyuff>): the reader on files pyuff wrote
//! (`harness/tests/data/uff/`), the writer by pyuff reading back what covalid wrote
//! (`harness/tests/uff_pyuff.rs`).
//!
//! # The layout
//!
//! A dataset sits between two lines whose only text is `-1` in columns 1 to 6; the next line's
//! columns 1 to 6 give its number. Records are Fortran: `I10` an integer right-justified in ten
//! columns, `1PE13.5` a real as ` d.dddddE+xx` right-justified in 13, `1PD25.17` the same with
//! seventeen decimals and `D`.
//!
//! - **164, units**: `I10, 20A1, I10` (units code, description, temperature mode), `3D25.17`
//!   (length, force and temperature factors), `D25.17` (temperature offset). A value in the
//!   file's units divided by its factor is the value in SI: 1000 for a length in mm.
//! - **15, nodes** (single precision): one record a node, `4I10, 1P3E13.5`: label, definition
//!   and displacement coordinate systems, colour, then x, y, z.
//! - **2411, nodes** (double precision): two records a node, `4I10` (label, export and
//!   displacement coordinate systems, colour) and `1P3D25.16` (x, y, z).
//! - **55, data at nodes**, here real normal modes: five 80-column ID lines; record 6, `6I10`
//!   (model type, analysis type 2 for normal modes, data characteristic 2 for three
//!   translations or 3 for six DOFs, specific data type, data type 2 for real, values per
//!   node); record 7, `8I10` (the number of integers NI, from 2, the number of reals NR, then
//!   the integers: load case, mode number); record 8, NR reals `6E13.5` (frequency in Hz, modal
//!   mass, viscous and hysteretic damping ratios); then per node an `I10` label and its values,
//!   six a line.
//!
//! # What is written
//!
//! [`write()`] writes a 164 first: units code 5, `mm (milli newton)`, temperature mode 2,
//! factors 1000 (length, mm), 1000 (force, mN) and 1 (temperature), offset 273.15, as other
//! UNV writers put that system (covalid writes no force or temperature; those fields keep the
//! record complete). Then one 15 of the nodes (positions in mm; coordinate systems 0, colour
//! 1), then a 55 a mode: ID lines `covalid <version> mode <n>`, `virtual test (covalid
//! measure)`, a description of the values, `pose <psi_deg> <theta_deg> <z_mm>` (`NONE` when
//! the mode has no pose) and `NONE`; record 6 `1 2 2 8 2 3` (structural, normal mode, three
//! translations, displacement, real, three values a node), record 7 `2 4 1 <mode>`, record 8
//! frequency, modal mass, viscous damping ratio and 0, then each node's three translations on
//! one line. Reals are `1PE13.5` with a signed two-digit exponent, as Fortran writes them
//! (`2.50000E+02`, `-1.73239E-14`, right-justified in 13 columns); a value below 1e-99 in
//! magnitude is written as 0, one that rounds to 1e100 or more is refused (`fortran_e` says
//! why).
//!
//! # What is read
//!
//! Datasets 164, 15, 2411 and 55 (real normal modes only); any other dataset is skipped and
//! its number kept in [`UffFile::skipped`]. Integer records (164's record 1, 15's and 2411's
//! `4I10`, 55's records 6 and 7) are read by their columns, a field that is not an integer
//! refused with its line and the field's name. Reals are read as written to width (13 or 25
//! columns, so fields that touch are still told apart) or, where a line is not, as
//! whitespace-separated numbers; exponents may be written `E`, `e` or `D`. A record holding
//! more values than it declares, or text that is not a number, is refused with its line.
//!
//! Node positions are returned in mm: divided by the 164's length factor (giving metres) and
//! multiplied by 1000, wherever in the file the 164 stands (test software writes it first).
//! A file without a 164 is taken to be in mm already, the unit covalid's sensor files use. A
//! file with two 164s of different length factors is refused: which data each describes would
//! be a guess. Mode values are not converted: they are shapes of any scaling, and a scale
//! common to a mode changes no MAC. A node's coordinate systems must be the global one (0, or
//! 1 as I-DEAS labels it; there is no reader of 2420, the local systems), else the node is
//! refused with its field; colours are read as integers and not used. Record 6 of a 55 is
//! checked field by field against what a mode shape of a structure is: model type 1 or 0,
//! analysis type 2, data characteristic 2 (three values a node) or 3 (six), the values per node
//! that characteristic holds, specific data type displacement (8), velocity (11), acceleration
//! (12) or unknown (0) (a real mode's three differ by factors common to the mode, which no MAC
//! sees), data type 2 or 4 (real, single or double precision); anything else (a stress, a
//! temperature, complex values) is refused with its field and value. `covalid correlate` takes the sensors' positions from the sensors file
//! and uses only the modes' node values here, by node label.
//!
//! A mode's pose is not part of the format; it is carried, as covalid writes it, by an ID line
//! `pose <psi_deg> <theta_deg> <z_mm>` (any of the five).

use std::path::Path;

use nalgebra::Vector3;

use crate::{
    calibration::measured::{DataError, MAX_FREQUENCY_HZ, MAX_SHAPE_VALUE, MIN_FREQUENCY_HZ},
    scenario::PoseSpec,
};

/// A node of dataset 15 or 2411.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UffNode {
    /// Its label.
    pub label: i64,
    /// Its position, mm (read: converted by the file's dataset 164, see the module's doc).
    pub position_mm: Vector3<f64>,
}

/// A real normal mode of dataset 55.
#[derive(Debug, Clone, PartialEq)]
pub struct UffMode {
    /// The pose from an ID line `pose <psi> <theta> <z>` (None: the file does not say).
    pub pose: Option<PoseSpec>,
    /// The mode number.
    pub mode: usize,
    /// Its frequency, Hz.
    pub frequency_hz: f64,
    /// Modal mass as written.
    pub modal_mass: f64,
    /// Viscous damping ratio as written.
    pub damping_ratio: f64,
    /// Per node: its label and its three translations, as written (six-DOF records give their
    /// first three values; rotations are no sensor reading).
    pub values: Vec<(i64, Vector3<f64>)>,
}

/// Dataset 164, the file's units. A value in the file's units divided by its factor is the
/// value in SI.
#[derive(Debug, Clone, PartialEq)]
pub struct UffUnits {
    /// The units code (1 SI, 2 BG, 3 MG, 4 BA, 5 MM, 6 CM, 7 IN, 8 GM, 9 user defined).
    pub code: i64,
    /// The description, columns 11 to 30, trimmed.
    pub description: String,
    /// Length factor: file units per metre (1000 for mm).
    pub length: f64,
    /// Force factor: file units per newton (1000 for mN).
    pub force: f64,
    /// Temperature factor.
    pub temperature: f64,
    /// Temperature offset.
    pub temperature_offset: f64,
}

/// What a UFF file holds of datasets 164, 15, 2411 and 55 (others are skipped).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct UffFile {
    /// Dataset 164 (None: the file has none, and its lengths are taken as mm).
    pub units: Option<UffUnits>,
    /// Every node of datasets 15 and 2411, positions in mm.
    pub nodes: Vec<UffNode>,
    /// Every real normal mode of dataset 55.
    pub modes: Vec<UffMode>,
    /// The numbers of the datasets skipped.
    pub skipped: Vec<i64>,
}

/// The 164 [`write`] writes: mm and milli-newtons (code 5), the length factor 1000 because
/// covalid's node positions are in mm, and 1000 for force because a mN is 1/1000 N (the
/// definition: a value in file units divided by the factor is in SI). Temperature mode 2,
/// factor 1 and offset 273.15 are what other UNV writers put beside these factors (jCAE's mesh
/// exporter, for one); covalid writes no temperature, they only complete the record.
fn written_units() -> UffUnits {
    UffUnits {
        code: 5,
        description: "mm (milli newton)".to_string(),
        length: 1000.0,
        force: 1000.0,
        temperature: 1.0,
        temperature_offset: 273.15,
    }
}

/// The temperature mode written in 164's record 1 (2, relative; see [`written_units`]).
const WRITTEN_TEMPERATURE_MODE: i64 = 2;

/// The largest exponent an `E13.5` or `D25.17` field holds: its sign and two digits.
const MAX_EXPONENT: i32 = 99;

/// `v` as Fortran writes it with `1PEw.d` (`letter` E) or `1PDw.d` (`letter` D): mantissa
/// `d.` and `digits` decimals (rounded to nearest, ties to even, as Rust rounds the exact
/// binary value), the letter, the exponent's sign and two digits, right-justified in `width`
/// columns (`1PE13.5`: `  2.50000E+02`, ` -1.73239E-14`). Zero and negative zero are written
/// `0.00000E+00`, unsigned.
///
/// An exponent below -99 is written as 0 (the value flushed to zero): Fortran would drop the
/// letter to make room for a third digit (`1.00000-100`), a form pyuff and most readers refuse,
/// and every quantity covalid writes is zero at that size: positions in mm, frequencies from
/// 0.01 Hz, modal masses, and the shapes `covalid measure` writes, whose values at the A3's
/// sensors are at most about 0.1, with round-off near 1e-20 where a value is zero.
/// An exponent above 99 (a magnitude that rounds to 1e100 or more) would be a real value lost,
/// so it is refused, `Err` saying what is allowed; so is a value that is not finite.
pub(super) fn fortran_e(
    v: f64,
    width: usize,
    digits: usize,
    letter: char,
) -> Result<String, String> {
    if !v.is_finite() {
        return Err("a finite number".into());
    }
    let rounded = format!("{:.*e}", digits, v.abs());
    let (mantissa, exponent) = rounded
        .split_once('e')
        .expect("Rust's {:e} writes an exponent");
    let exponent: i32 = exponent
        .parse()
        .expect("Rust's {:e} exponent is an integer");
    let (sign, mantissa, exponent) = if v == 0.0 || exponent < -MAX_EXPONENT {
        ("", format!("{:.*}", digits, 0.0), 0)
    } else if exponent > MAX_EXPONENT {
        return Err(format!(
            "a magnitude that rounds below 1E+{}: {letter}{width}.{digits} has two exponent \
             digits",
            MAX_EXPONENT + 1
        ));
    } else {
        (
            if v < 0.0 { "-" } else { "" },
            mantissa.to_string(),
            exponent,
        )
    };
    let esign = if exponent < 0 { '-' } else { '+' };
    let text = format!("{sign}{mantissa}{letter}{esign}{:02}", exponent.abs());
    Ok(format!("{text:>width$}"))
}

/// A number written with an `E`, `e`, `D` or `d` exponent (or none); finite only.
pub(super) fn number(field: &str) -> Option<f64> {
    let t = field.trim().replace(['D', 'd'], "e");
    t.parse::<f64>().ok().filter(|v| v.is_finite())
}

pub(super) fn integer(field: &str) -> Option<i64> {
    field.trim().parse::<i64>().ok()
}

/// Columns `from + 1` to `to` of `line` (0-based `from..to`, in characters; fewer where the
/// line is short).
pub(super) fn cols(line: &str, from: usize, to: usize) -> String {
    line.chars()
        .skip(from)
        .take(to.saturating_sub(from))
        .collect()
}

/// The real fields of a line whose fields are `widths` wide, repeating (`[13]` for `6E13.5`,
/// `[13, 20, 20]` for `E13.5,2E20.12`): cut by width when the line, trimmed at its end, ends on
/// a field's end and `is_number` accepts every field (fields that touch are still told apart);
/// else whitespace-separated, a sign right after a digit or a point starting the next number
/// (a sign after the exponent letter belongs to the exponent).
pub(super) fn split_reals(
    line: &str,
    widths: &[usize],
    is_number: fn(&str) -> bool,
) -> Vec<String> {
    let trimmed = line.trim_end();
    if !trimmed.is_empty() && trimmed.is_ascii() {
        let mut fields = Vec::new();
        let mut at = 0;
        for &w in widths.iter().cycle() {
            if at >= trimmed.len() {
                break;
            }
            fields.push(trimmed.get(at..at + w).unwrap_or("").trim().to_string());
            at += w;
        }
        if at == trimmed.len() && fields.iter().all(|f| is_number(f)) {
            return fields;
        }
    }
    let mut out = Vec::new();
    for token in trimmed.split_whitespace() {
        let mut start = 0;
        let bytes = token.as_bytes();
        for k in 1..bytes.len() {
            if matches!(bytes[k], b'+' | b'-')
                && (bytes[k - 1].is_ascii_digit() || bytes[k - 1] == b'.')
            {
                out.push(token[start..k].to_string());
                start = k;
            }
        }
        out.push(token[start..].to_string());
    }
    out
}

/// Whether `field` is a [`number`] (the test `split_reals` uses for datasets 15, 55, 164, 2411).
fn is_number(field: &str) -> bool {
    number(field).is_some()
}

/// The lines of one dataset, read in order (shared with [`super::uff58`]).
pub(super) struct Cursor<'a> {
    pub(super) file: &'a str,
    pub(super) lines: Vec<(usize, &'a str)>,
    pub(super) at: usize,
    /// The dataset's header line, for a dataset that ends early.
    pub(super) header: usize,
}

impl<'a> Cursor<'a> {
    /// The cursor at the first line of `d`, `file` naming it in refusals.
    pub(super) fn of(d: &Dataset<'a>, file: &'a str) -> Self {
        Cursor {
            file,
            lines: d.lines.clone(),
            at: 0,
            header: d.header_line,
        }
    }
    pub(super) fn fail(&self, line: usize, column: &str, value: &str, allowed: &str) -> DataError {
        DataError::new(self.file, line, column, value, allowed)
    }
    /// The next line, `what` naming it if the dataset ends first.
    pub(super) fn next(&mut self, what: &str) -> Result<(usize, &'a str), DataError> {
        let line = self.lines.get(self.at).copied().ok_or_else(|| {
            let last = self.lines.last().map_or(self.header, |l| l.0);
            self.fail(last, what, "(end of dataset)", "the dataset's next record")
        })?;
        self.at += 1;
        Ok(line)
    }
    fn done(&self) -> bool {
        self.at >= self.lines.len()
    }
    /// The number of the line `next` would read (the last line's where none is left).
    fn line_number(&self) -> usize {
        self.lines
            .get(self.at)
            .or(self.lines.last())
            .map_or(0, |l| l.0)
    }
    /// `count` reals of `width` columns read across as many lines as they take (as many a line
    /// as the record's format gives when written; any whitespace-separated layout is accepted).
    /// A line holding more values than are still to come, or a field that is not a number, is
    /// refused.
    fn reals(&mut self, count: usize, width: usize, what: &str) -> Result<Vec<f64>, DataError> {
        let mut out = Vec::with_capacity(count);
        while out.len() < count {
            let (n, line) = self.next(what)?;
            let fields = split_reals(line, &[width], is_number);
            if fields.is_empty() {
                return Err(self.fail(
                    n,
                    what,
                    line.trim(),
                    &format!("numbers, {width} columns each as written"),
                ));
            }
            for f in &fields {
                let v = number(f)
                    .ok_or_else(|| self.fail(n, what, f, "a number (E, e or D exponent)"))?;
                out.push(v);
            }
            if out.len() > count {
                let before = out.len() - fields.len();
                return Err(self.fail(
                    n,
                    what,
                    line.trim(),
                    &format!(
                        "{} value(s) on this line: the record declares {count}, {before} read \
                         before it",
                        count - before
                    ),
                ));
            }
        }
        Ok(out)
    }
    /// The I10 fields of the record `line` (number `n`) named `names`, columns 1 to 10, 11 to
    /// 20, ...: the first `required` must be integers, the others integers or blank (None).
    /// With `nothing_after`, text after the last field is refused.
    fn integers(
        &self,
        n: usize,
        line: &str,
        record: &str,
        names: &[&str],
        required: usize,
        nothing_after: bool,
    ) -> Result<Vec<Option<i64>>, DataError> {
        let mut out = Vec::with_capacity(names.len());
        for (k, name) in names.iter().enumerate() {
            let field = cols(line, 10 * k, 10 * k + 10);
            let column = format!(
                "{record}, {name} (columns {} to {})",
                10 * k + 1,
                10 * k + 10
            );
            if field.trim().is_empty() && k >= required {
                out.push(None);
                continue;
            }
            let v = integer(&field)
                .ok_or_else(|| self.fail(n, &column, field.trim(), "an I10 integer"))?;
            out.push(Some(v));
        }
        let rest = cols(line, 10 * names.len(), usize::MAX);
        if nothing_after && !rest.trim().is_empty() {
            return Err(self.fail(
                n,
                &format!("{record} (after column {})", 10 * names.len()),
                rest.trim(),
                &format!("nothing: the record is {}I10", names.len()),
            ));
        }
        Ok(out)
    }
}

/// The pose of an ID line `pose <psi_deg> <theta_deg> <z_mm>` (blanks or commas between).
pub(super) fn parse_pose(id: &str) -> Option<PoseSpec> {
    let rest = id.trim().strip_prefix("pose")?;
    let v: Vec<f64> = rest
        .split(|c: char| c.is_whitespace() || c == ',')
        .filter(|s| !s.is_empty())
        .map(|s| s.parse::<f64>())
        .collect::<Result<_, _>>()
        .ok()?;
    (v.len() == 3).then(|| PoseSpec {
        psi_deg: v[0],
        theta_deg: v[1],
        z_mm: v[2],
    })
}

/// Read a UFF file.
pub fn read(path: &Path) -> Result<UffFile, DataError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| DataError::new(&file, 0, "(file)", &file, format!("a readable file: {e}")))?;
    parse(&text, &file)
}

/// The fields of 15's record and 2411's first record.
const NODE_RECORD: [&str; 4] = [
    "node label",
    "coordinate system",
    "displacement coordinate system",
    "colour",
];

/// A node's definition and displacement coordinate systems must be the global Cartesian one:
/// 0, or 1, the label I-DEAS gives it (blank: the default, 0). Any other is a local system
/// that only a dataset 2420 defines, which covalid does not read: its positions or its mode
/// values would be taken in the wrong frame, so the node is refused, naming the field.
fn global_systems(
    c: &Cursor<'_>,
    line: usize,
    dataset: &str,
    label: i64,
    ints: &[Option<i64>],
) -> Result<(), DataError> {
    for (k, (field, columns)) in [
        ("coordinate system", "columns 11 to 20"),
        ("displacement coordinate system", "columns 21 to 30"),
    ]
    .into_iter()
    .enumerate()
    {
        if let Some(cs) = ints.get(k + 1).copied().flatten()
            && !matches!(cs, 0 | 1)
        {
            return Err(c.fail(
                line,
                &format!("{dataset}, node {label}: {field} ({columns})"),
                &cs.to_string(),
                "0 or 1, the global Cartesian system: local systems (dataset 2420) are not \
                 read, so positions and mode values in one would be taken in the wrong frame",
            ));
        }
    }
    Ok(())
}

/// One dataset of a universal file: its number, its header line and the lines between the
/// header and the closing delimiter, each with its 1-based line number.
pub(super) struct Dataset<'a> {
    pub(super) number: i64,
    pub(super) header_line: usize,
    pub(super) header: &'a str,
    pub(super) lines: Vec<(usize, &'a str)>,
}

/// The datasets of universal-file text in the file's order (`file` names it in refusals):
/// each between two lines whose only text is `-1` in columns 1 to 6, its number in columns 1 to
/// 6 of the line after the first. Blank lines between datasets are passed over; any other text
/// there, a missing number or a missing closing delimiter is refused with its line.
pub(super) fn datasets<'a>(text: &'a str, file: &str) -> Result<Vec<Dataset<'a>>, DataError> {
    let lines: Vec<(usize, &str)> = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim_end_matches('\r')))
        .collect();
    let is_delimiter = |l: &str| cols(l, 0, 6).trim() == "-1" && l.trim() == "-1";
    let fail = |line: usize, column: &str, value: &str, allowed: &str| {
        DataError::new(file, line, column, value, allowed)
    };
    let mut out = Vec::new();
    let mut i = 0;
    while i < lines.len() {
        let (n, l) = lines[i];
        if l.trim().is_empty() {
            i += 1;
            continue;
        }
        if !is_delimiter(l) {
            return Err(fail(
                n,
                "(delimiter)",
                l.trim(),
                "a dataset delimiter `    -1`",
            ));
        }
        let Some(&(hn, header)) = lines.get(i + 1) else {
            return Err(fail(
                n,
                "(dataset)",
                "",
                "a dataset number after the delimiter",
            ));
        };
        let Some(number) = integer(&cols(header, 0, 6)) else {
            return Err(fail(
                hn,
                "dataset number (columns 1 to 6)",
                cols(header, 0, 6).trim(),
                "an I6 dataset number",
            ));
        };
        let end = (i + 2..lines.len())
            .find(|&k| is_delimiter(lines[k].1))
            .ok_or_else(|| {
                fail(
                    hn,
                    "(dataset)",
                    &number.to_string(),
                    "a closing delimiter `    -1`",
                )
            })?;
        out.push(Dataset {
            number,
            header_line: hn,
            header,
            lines: lines[i + 2..end].to_vec(),
        });
        i = end + 1;
    }
    Ok(out)
}

/// Parse UFF text (`file` names it in errors).
pub fn parse(text: &str, file: &str) -> Result<UffFile, DataError> {
    let fail = |line: usize, column: &str, value: &str, allowed: &str| {
        DataError::new(file, line, column, value, allowed)
    };
    let mut out = UffFile::default();
    // The line of the 164 read, for a second one's refusal.
    let mut units_line = 0;
    for d in datasets(text, file)? {
        let (dataset, hn) = (d.number, d.header_line);
        let mut c = Cursor::of(&d, file);
        match dataset {
            164 => {
                // Record 1, I10, 20A1, I10: the description between the two integers is text.
                let (ln, r1) = c.next("record 1")?;
                let code_field = cols(r1, 0, 10);
                let code = integer(&code_field).ok_or_else(|| {
                    c.fail(
                        ln,
                        "record 1, units code (columns 1 to 10)",
                        code_field.trim(),
                        "an I10 integer",
                    )
                })?;
                let mode_field = cols(r1, 30, 40);
                if !mode_field.trim().is_empty() && integer(&mode_field).is_none() {
                    return Err(c.fail(
                        ln,
                        "record 1, temperature mode (columns 31 to 40)",
                        mode_field.trim(),
                        "an I10 integer (1 absolute, 2 relative) or blank",
                    ));
                }
                let rest = cols(r1, 40, usize::MAX);
                if !rest.trim().is_empty() {
                    return Err(c.fail(
                        ln,
                        "record 1 (after column 40)",
                        rest.trim(),
                        "nothing: the record is I10, 20A1, I10",
                    ));
                }
                let first = c.line_number();
                let f = c.reals(
                    4,
                    25,
                    "records 2 and 3: length, force and temperature factors, temperature offset",
                )?;
                if !c.done() {
                    let (extra, text) = c.next("(after record 3)")?;
                    return Err(c.fail(
                        extra,
                        "(after record 3)",
                        text.trim(),
                        "the end of dataset 164 (three records)",
                    ));
                }
                if f[0] <= 0.0 {
                    return Err(c.fail(
                        first,
                        "record 2, length factor",
                        &f[0].to_string(),
                        "a positive number: the file's length unit per metre (1000 for mm)",
                    ));
                }
                let units = UffUnits {
                    code,
                    description: cols(r1, 10, 30).trim().to_string(),
                    length: f[0],
                    force: f[1],
                    temperature: f[2],
                    temperature_offset: f[3],
                };
                match &out.units {
                    Some(u) if u.length != units.length => {
                        return Err(c.fail(
                            first,
                            "record 2, length factor",
                            &units.length.to_string(),
                            &format!(
                                "{}, the length factor of the dataset 164 at line {units_line}: \
                                 a file's lengths in one unit",
                                u.length
                            ),
                        ));
                    }
                    Some(_) => {}
                    None => {
                        out.units = Some(units);
                        units_line = hn;
                    }
                }
            }
            15 => {
                while !c.done() {
                    let (ln, rec) = c.next("node")?;
                    let ints = c.integers(ln, rec, "dataset 15", &NODE_RECORD, 1, false)?;
                    let label = ints[0].expect("a required field");
                    global_systems(&c, ln, "dataset 15", label, &ints)?;
                    let coords = cols(rec, 40, usize::MAX);
                    let fields = split_reals(&coords, &[13], is_number);
                    let xyz: Vec<f64> = fields.iter().filter_map(|f| number(f)).collect();
                    if fields.len() != 3 || xyz.len() != 3 {
                        return Err(c.fail(
                            ln,
                            "x, y, z",
                            coords.trim(),
                            "three E13.5 coordinates in columns 41 to 79",
                        ));
                    }
                    out.nodes.push(UffNode {
                        label,
                        position_mm: Vector3::new(xyz[0], xyz[1], xyz[2]),
                    });
                }
            }
            2411 => {
                while !c.done() {
                    let (ln, rec) = c.next("node")?;
                    let ints = c.integers(ln, rec, "dataset 2411", &NODE_RECORD, 1, true)?;
                    let label = ints[0].expect("a required field");
                    global_systems(&c, ln, "dataset 2411", label, &ints)?;
                    let xyz = c.reals(3, 25, "x, y, z")?;
                    out.nodes.push(UffNode {
                        label,
                        position_mm: Vector3::new(xyz[0], xyz[1], xyz[2]),
                    });
                }
            }
            55 => out.modes.push(mode_55(&mut c)?),
            other => out.skipped.push(other),
        }
    }
    if let Some(u) = &out.units {
        // File units to metres (divide by the factor), then to mm.
        let to_mm = 1e3 / u.length;
        for node in &mut out.nodes {
            node.position_mm *= to_mm;
            if !node.position_mm.iter().all(|x| x.is_finite()) {
                return Err(fail(
                    units_line,
                    "record 2, length factor",
                    &u.length.to_string(),
                    &format!(
                        "a factor that keeps node {}'s position finite in mm",
                        node.label
                    ),
                ));
            }
        }
    }
    Ok(out)
}

/// Record 6 of dataset 55, `6I10`.
const RECORD_6: [&str; 6] = [
    "model type",
    "analysis type",
    "data characteristic",
    "specific data type",
    "data type",
    "values per node",
];

/// Record 7 of dataset 55 for normal modes, `8I10`.
const RECORD_7: [&str; 8] = [
    "number of integers",
    "number of reals",
    "load case",
    "mode number",
    "integer 3",
    "integer 4",
    "integer 5",
    "integer 6",
];

/// The most reals record 8 may declare: six, the one `6E13.5` line normal modes use
/// (frequency, modal mass, two damping ratios and two spare fields).
const MAX_RECORD_8_REALS: i64 = 6;

/// A dataset 55 of a real normal mode, from its first ID line.
fn mode_55(c: &mut Cursor<'_>) -> Result<UffMode, DataError> {
    let mut ids = Vec::with_capacity(5);
    for _ in 0..5 {
        ids.push(c.next("ID line")?.1.to_string());
    }
    let (ln, r6) = c.next("record 6")?;
    let r6: Vec<i64> = c
        .integers(ln, r6, "record 6", &RECORD_6, RECORD_6.len(), true)?
        .into_iter()
        .map(|v| v.expect("required fields"))
        .collect();
    let (model, analysis, characteristic, specific, data_type, per_node) =
        (r6[0], r6[1], r6[2], r6[3], r6[4], r6[5]);
    // Each field of record 6 is checked against what a mode shape of a structure is; the
    // ones that say the values are something else (a temperature, a stress) are refused,
    // never read as displacements.
    if !matches!(model, 0 | 1) {
        return Err(c.fail(
            ln,
            "record 6, model type (columns 1 to 10)",
            &model.to_string(),
            "1 (structural) or 0 (unknown): 2 is heat transfer, 3 fluid flow",
        ));
    }
    if analysis != 2 {
        return Err(c.fail(
            ln,
            "record 6, analysis type (columns 11 to 20)",
            &analysis.to_string(),
            "2 (normal modes)",
        ));
    }
    let wanted = match characteristic {
        2 => 3,
        3 => 6,
        other => {
            return Err(c.fail(
                ln,
                "record 6, data characteristic (columns 21 to 30)",
                &other.to_string(),
                "2 (three translations a node) or 3 (three translations and three rotations): \
                 1 is a scalar, 4 to 6 tensors and stress resultants",
            ));
        }
    };
    // Displacement, velocity or acceleration: a real normal mode's three shapes differ by the
    // factors omega and -omega^2 common to the whole mode, which no MAC (and no COMAC after
    // its scale factor) sees; unknown is taken as one of them.
    if !matches!(specific, 0 | 8 | 11 | 12) {
        return Err(c.fail(
            ln,
            "record 6, specific data type (columns 31 to 40)",
            &specific.to_string(),
            "8 (displacement), 11 (velocity), 12 (acceleration) or 0 (unknown): a mode \
             shape's motion; 1 is general, 2 stress, 3 strain, 5 temperature, ...",
        ));
    }
    // Single or double precision reals; complex modes (5, 6) are not normal modes' shapes.
    if !matches!(data_type, 2 | 4) {
        return Err(c.fail(
            ln,
            "record 6, data type (columns 41 to 50)",
            &data_type.to_string(),
            "2 (real, single precision) or 4 (real, double precision): covalid reads real \
             normal modes (5 and 6 are complex)",
        ));
    }
    if per_node != wanted {
        return Err(c.fail(
            ln,
            "record 6, values per node (columns 51 to 60)",
            &per_node.to_string(),
            &format!(
                "{wanted}, what data characteristic {characteristic} holds ({})",
                if wanted == 3 {
                    "three translations"
                } else {
                    "three translations and three rotations"
                }
            ),
        ));
    }
    // A double's field as written (D25.16 and the like); any whitespace-separated layout is
    // read as well.
    let value_width = if data_type == 4 { 25 } else { 13 };
    let (ln, r7) = c.next("record 7")?;
    let r7 = c.integers(ln, r7, "record 7", &RECORD_7, 4, true)?;
    let (ni, nr, mode) = (
        r7[0].expect("required"),
        r7[1].expect("required"),
        r7[3].expect("required"),
    );
    // 8I10 holds NI + 2 fields; the first two integers are the load case and the mode number.
    if !(2..=6).contains(&ni) {
        return Err(c.fail(
            ln,
            "record 7, number of integers (columns 1 to 10)",
            &ni.to_string(),
            "2 to 6: the load case, the mode number and what else 8I10 holds",
        ));
    }
    if !(1..=MAX_RECORD_8_REALS).contains(&nr) {
        return Err(c.fail(
            ln,
            "record 7, number of reals (columns 11 to 20)",
            &nr.to_string(),
            &format!("1 to {MAX_RECORD_8_REALS}: the frequency first, on one 6E13.5 line"),
        ));
    }
    let mode = usize::try_from(mode)
        .ok()
        .filter(|&m| m >= 1)
        .ok_or_else(|| {
            c.fail(
                ln,
                "record 7, mode number (columns 31 to 40)",
                &mode.to_string(),
                "a mode number from 1",
            )
        })?;
    let r8_line = c.line_number();
    let r8 = c.reals(nr as usize, 13, "record 8")?;
    let frequency_hz = r8[0];
    if !(MIN_FREQUENCY_HZ..=MAX_FREQUENCY_HZ).contains(&frequency_hz) {
        return Err(c.fail(
            r8_line,
            "record 8, frequency",
            &frequency_hz.to_string(),
            &format!(
                "a frequency from {MIN_FREQUENCY_HZ} to {MAX_FREQUENCY_HZ:e} Hz (as in the \
                 frequencies file)"
            ),
        ));
    }
    let mut values = Vec::new();
    while !c.done() {
        let (nl, rec) = c.next("node label")?;
        let label = integer(rec).ok_or_else(|| {
            c.fail(
                nl,
                "node label",
                rec.trim(),
                "an I10 label alone on its line",
            )
        })?;
        let v = c.reals(
            per_node as usize,
            value_width,
            &format!("node {label}'s values ({per_node} declared by record 6)"),
        )?;
        if let Some(x) = v.iter().find(|x| x.abs() > MAX_SHAPE_VALUE) {
            return Err(c.fail(
                nl + 1,
                "node values",
                &x.to_string(),
                &format!(
                    "a shape value within {MAX_SHAPE_VALUE:e} in magnitude (any scaling, but \
                     squares that stay finite)"
                ),
            ));
        }
        values.push((label, Vector3::new(v[0], v[1], v[2])));
    }
    Ok(UffMode {
        pose: ids.iter().find_map(|id| parse_pose(id)),
        mode,
        frequency_hz,
        modal_mass: r8.get(1).copied().unwrap_or(0.0),
        damping_ratio: r8.get(2).copied().unwrap_or(0.0),
        values,
    })
}

/// A file's text line by line, numbering its lines for a refusal (shared with
/// [`super::uff58`]'s writer).
pub(super) struct Text<'a> {
    pub(super) file: &'a str,
    pub(super) text: String,
    pub(super) lines: usize,
}

impl<'a> Text<'a> {
    /// An empty text, `file` naming it in refusals.
    pub(super) fn new(file: &'a str) -> Self {
        Text {
            file,
            text: String::new(),
            lines: 0,
        }
    }
    pub(super) fn push(&mut self, line: &str) {
        self.text.push_str(line);
        self.text.push('\n');
        self.lines += 1;
    }
    /// The refusal of `value` as `what` on the line about to be written.
    pub(super) fn fail(
        &self,
        what: &str,
        value: String,
        allowed: impl Into<String>,
    ) -> anyhow::Error {
        let e = DataError::new(self.file, self.lines + 1, what, value, allowed);
        anyhow::anyhow!("writing {e}")
    }
    /// `v` as `1PEw.d` (`width`, `digits`), refused with `what` when `fortran_e` cannot.
    pub(super) fn e(
        &self,
        v: f64,
        width: usize,
        digits: usize,
        what: &str,
    ) -> anyhow::Result<String> {
        fortran_e(v, width, digits, 'E')
            .map_err(|allowed| self.fail(what, format!("{v:e}"), allowed))
    }
    fn e13(&self, v: f64, what: &str) -> anyhow::Result<String> {
        self.e(v, 13, 5, what)
    }
    fn d25(&self, v: f64, what: &str) -> anyhow::Result<String> {
        fortran_e(v, 25, 17, 'D').map_err(|allowed| self.fail(what, format!("{v:e}"), allowed))
    }
    /// `v` as I10: ten columns hold -999999999 to 9999999999.
    pub(super) fn i10(&self, v: i64, what: &str) -> anyhow::Result<String> {
        if !(-999_999_999..=9_999_999_999).contains(&v) {
            return Err(self.fail(
                what,
                v.to_string(),
                "-999999999 to 9999999999, what an I10 field holds",
            ));
        }
        Ok(format!("{v:10}"))
    }
    /// An 80-column ID line (or dataset header), padded with blanks as pyuff writes them.
    pub(super) fn id(&mut self, line: &str, what: &str) -> anyhow::Result<()> {
        if line.chars().count() > 80 || !line.is_ascii() {
            return Err(self.fail(what, line.to_string(), "at most 80 ASCII characters"));
        }
        self.push(&format!("{line:<80}"));
        Ok(())
    }
    pub(super) fn open(&mut self, dataset: i64) -> anyhow::Result<()> {
        self.push("    -1");
        self.id(&format!("{dataset:6}"), "dataset number")
    }
}

/// Write a UFF file (a new one; an existing file is refused): dataset 164 (mm), one dataset 15
/// of `nodes`, then a dataset 55 a mode, as the module's doc says. Every value is checked
/// before the file is created, so a value that cannot be written (see `fortran_e`, a label
/// wider than I10) leaves no file; the refusal names the line it would have been on.
pub fn write(path: &Path, nodes: &[UffNode], modes: &[UffMode]) -> anyhow::Result<()> {
    write_as(path, nodes, modes, MEASURE_SOURCE, false)
}

/// ID line 2 of each mode [`write`] writes.
const MEASURE_SOURCE: &str = "virtual test (covalid measure)";

/// As [`write`], with `source` on each mode's ID line 2 (what made the modes: `covalid
/// identify` names the FRF files) and an existing file replaced only when `force`.
pub fn write_as(
    path: &Path,
    nodes: &[UffNode],
    modes: &[UffMode],
    source: &str,
    force: bool,
) -> anyhow::Result<()> {
    let text = to_text(&path.display().to_string(), nodes, modes, source)?;
    crate::maps::workplane::write_output(path, &text, force)
}

/// The text [`write`] writes (`file` names it in refusals).
fn to_text(
    file: &str,
    nodes: &[UffNode],
    modes: &[UffMode],
    source: &str,
) -> anyhow::Result<String> {
    let mut t = Text::new(file);
    let u = written_units();
    t.open(164)?;
    t.push(&format!(
        "{:10}{:<20}{:10}",
        u.code, u.description, WRITTEN_TEMPERATURE_MODE
    ));
    let record_2 = format!(
        "{}{}{}",
        t.d25(u.length, "length factor")?,
        t.d25(u.force, "force factor")?,
        t.d25(u.temperature, "temperature factor")?
    );
    t.push(&record_2);
    let record_3 = t.d25(u.temperature_offset, "temperature offset")?;
    t.push(&record_3);
    t.push("    -1");

    t.open(15)?;
    for n in nodes {
        let p = n.position_mm;
        let what = |axis: &str| format!("node {} {axis}, mm", n.label);
        let line = format!(
            "{}{:10}{:10}{:10}{}{}{}",
            t.i10(n.label, "node label")?,
            0,
            0,
            1,
            t.e13(p.x, &what("x"))?,
            t.e13(p.y, &what("y"))?,
            t.e13(p.z, &what("z"))?
        );
        t.push(&line);
    }
    t.push("    -1");

    for m in modes {
        let mode = i64::try_from(m.mode).unwrap_or(i64::MAX);
        t.open(55)?;
        let pose = m.pose.map_or("NONE".to_string(), |p| {
            format!("pose {} {} {}", p.psi_deg, p.theta_deg, p.z_mm)
        });
        for id in [
            format!("covalid {} mode {}", env!("CARGO_PKG_VERSION"), m.mode),
            source.to_string(),
            "mode shape at the nodes: translations x, y, z in the base frame".to_string(),
            pose,
            "NONE".to_string(),
        ] {
            t.id(&id, &format!("mode {} ID line", m.mode))?;
        }
        t.push(&format!("{:10}{:10}{:10}{:10}{:10}{:10}", 1, 2, 2, 8, 2, 3));
        let record_7 = format!("{:10}{:10}{:10}{}", 2, 4, 1, t.i10(mode, "mode number")?);
        t.push(&record_7);
        let what = |field: &str| format!("mode {} {field}", m.mode);
        let record_8 = format!(
            "{}{}{}{}",
            t.e13(m.frequency_hz, &what("frequency, Hz"))?,
            t.e13(m.modal_mass, &what("modal mass"))?,
            t.e13(m.damping_ratio, &what("viscous damping ratio"))?,
            t.e13(0.0, &what("hysteretic damping ratio"))?
        );
        t.push(&record_8);
        for (label, v) in &m.values {
            let line = t.i10(*label, &what("node label"))?;
            t.push(&line);
            let what = |axis: &str| format!("mode {} node {label} {axis}", m.mode);
            let line = format!(
                "{}{}{}",
                t.e13(v.x, &what("x"))?,
                t.e13(v.y, &what("y"))?,
                t.e13(v.z, &what("z"))?
            );
            t.push(&line);
        }
        t.push("    -1");
    }
    Ok(t.text)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `1PE13.5` and `1PD25.17` against strings written by hand from the Fortran edit
    /// descriptors: the exponent always signed with two digits, the mantissa rounded to
    /// nearest (9.999995e5 is exactly 999999.5 in binary and rounds up, carrying into the
    /// exponent), zero unsigned, beyond two exponent digits flushed (small) or refused (large).
    #[test]
    fn fortran_e_writes_what_fortran_writes() {
        let e13 = |v: f64| fortran_e(v, 13, 5, 'E');
        let cases: &[(f64, &str)] = &[
            (0.0, "  0.00000E+00"),
            (-0.0, "  0.00000E+00"),
            (1.0, "  1.00000E+00"),
            (250.0, "  2.50000E+02"),
            (-1.73239e-14, " -1.73239E-14"),
            (-0.5, " -5.00000E-01"),
            (1.0 / 3.0, "  3.33333E-01"),
            (9.999995e5, "  1.00000E+06"),
            (9.9999949e5, "  9.99999E+05"),
            (123456.0, "  1.23456E+05"),
            (-9.99999e99, " -9.99999E+99"),
            // Rounds up into two exponent digits.
            (9.999995e-100, "  1.00000E-99"),
            // Below 1e-99: flushed to zero, whatever the sign.
            (1e-100, "  0.00000E+00"),
            (-1e-300, "  0.00000E+00"),
            (5e-324, "  0.00000E+00"),
        ];
        for &(v, expected) in cases {
            let text = e13(v).unwrap();
            assert_eq!(text, expected, "{v:e}");
        }
        // 9.9999951e99 rounds to 1.00000E+100: a third exponent digit.
        for v in [1e100, -1e100, 9.9999951e99, 1e300, f64::MAX] {
            let e = e13(v).unwrap_err();
            assert!(e.contains("1E+100"), "{v:e}: {e}");
        }
        for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(e13(v).unwrap_err(), "a finite number");
        }
        // 164's factors: seventeen decimals give f64's every digit (273.15 is not exact).
        let d25 = |v: f64| fortran_e(v, 25, 17, 'D').unwrap();
        assert_eq!(d25(1000.0), "  1.00000000000000000D+03");
        assert_eq!(d25(1.0), "  1.00000000000000000D+00");
        assert_eq!(d25(273.15), "  2.73149999999999977D+02");
        assert_eq!(d25(-1.5), " -1.50000000000000000D+00");
    }

    fn example() -> (Vec<UffNode>, Vec<UffMode>) {
        let nodes = vec![UffNode {
            label: 7,
            position_mm: Vector3::new(1.5, -2.25, 775.0),
        }];
        let modes = vec![UffMode {
            pose: Some(PoseSpec {
                psi_deg: 60.0,
                theta_deg: 40.0,
                z_mm: 775.0,
            }),
            mode: 3,
            frequency_hz: 94.35317,
            modal_mass: 1.0,
            damping_ratio: 0.0,
            values: vec![(7, Vector3::new(-1.23456e-3, 4.5e-12, 123456.0))],
        }];
        (nodes, modes)
    }

    /// What `write` writes, line for line as written here by hand from the records' formats,
    /// and what `parse` reads back of it; fields that touch (no blank between two E13.5
    /// values) are split by width.
    #[test]
    fn written_files_read_back() {
        let (nodes, modes) = example();
        let text = to_text("t.uff", &nodes, &modes, MEASURE_SOURCE).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        let blank = |s: &str| format!("{s:<80}");
        let expected_start = [
            "    -1".to_string(),
            blank("   164"),
            "         5mm (milli newton)            2".to_string(),
            "  1.00000000000000000D+03  1.00000000000000000D+03  1.00000000000000000D+00"
                .to_string(),
            "  2.73149999999999977D+02".to_string(),
            "    -1".to_string(),
            "    -1".to_string(),
            blank("    15"),
            "         7         0         0         1  1.50000E+00 -2.25000E+00  7.75000E+02"
                .to_string(),
            "    -1".to_string(),
            "    -1".to_string(),
            blank("    55"),
            blank(&format!("covalid {} mode 3", env!("CARGO_PKG_VERSION"))),
            blank("virtual test (covalid measure)"),
            blank("mode shape at the nodes: translations x, y, z in the base frame"),
            blank("pose 60 40 775"),
            blank("NONE"),
            "         1         2         2         8         2         3".to_string(),
            "         2         4         1         3".to_string(),
            "  9.43532E+01  1.00000E+00  0.00000E+00  0.00000E+00".to_string(),
            "         7".to_string(),
            " -1.23456E-03  4.50000E-12  1.23456E+05".to_string(),
            "    -1".to_string(),
        ];
        assert_eq!(lines, expected_start);
        assert!(!text.contains("units:"), "{text}");

        let back = parse(&text, "t.uff").unwrap();
        assert_eq!(back.units, Some(written_units()));
        // The nodes' E13.5 is exact for these values, and the 164 (1000, mm) leaves them so.
        assert_eq!(back.nodes, nodes);
        assert_eq!(back.modes.len(), 1);
        let m = &back.modes[0];
        assert_eq!(m.pose, modes[0].pose);
        assert_eq!(m.mode, 3);
        // 5e-6: E13.5 keeps six significant digits.
        assert!((m.frequency_hz / 94.35317 - 1.0).abs() < 5e-6);
        let v = m.values[0].1;
        assert!((v.x / -1.23456e-3 - 1.0).abs() < 5e-6 && (v.z / 123456.0 - 1.0).abs() < 5e-6);
        assert_eq!(
            split_reals("-1.23456E-03 4.50000E-12", &[13], is_number),
            vec!["-1.23456E-03", "4.50000E-12"]
        );
        assert_eq!(
            split_reals("-1.23456E-03-4.50000E-12", &[13], is_number),
            vec!["-1.23456E-03", "-4.50000E-12"]
        );

        // Through the file system: a new file, refused when it exists.
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.uff");
        write(&path, &nodes, &modes).unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), text);
        assert!(write(&path, &nodes, &modes).is_err());
    }

    /// A value E13.5 cannot hold, or a label wider than I10, is refused with the line it would
    /// have been on, and no file is left behind.
    #[test]
    fn unwritable_values_are_refused_before_the_file_exists() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.uff");
        let (nodes, modes) = example();
        let mut big = modes.clone();
        big[0].values[0].1.y = 2e100;
        let e = write(&path, &nodes, &big).unwrap_err().to_string();
        // Line 22: the node's values (six lines of 164, four of 15, five ID lines and three
        // records of 55, the label line).
        assert!(
            e.contains("t.uff:22:") && e.contains("mode 3 node 7 y") && e.contains("2e100"),
            "{e}"
        );
        assert!(!path.exists());

        let mut nan = nodes.clone();
        nan[0].position_mm.z = f64::NAN;
        let e = write(&path, &nan, &modes).unwrap_err().to_string();
        assert!(e.contains(":9:") && e.contains("node 7 z, mm"), "{e}");
        assert!(!path.exists());

        let mut wide = nodes.clone();
        wide[0].label = 12_345_678_901;
        let e = write(&path, &wide, &modes).unwrap_err().to_string();
        assert!(e.contains("node label") && e.contains("I10"), "{e}");
        assert!(!path.exists());
    }

    /// One node and no modes, after a 164 in `units` (or none).
    fn nodes_file(units: Option<(f64, &str)>, x: &str) -> String {
        let mut text = String::new();
        if let Some((length, code)) = units {
            text += &format!(
                "    -1\n   164\n{code:>10}{:<20}{:10}\n{}{}{}\n{}\n    -1\n",
                "test",
                2,
                fortran_e(length, 25, 17, 'D').unwrap(),
                fortran_e(1.0, 25, 17, 'D').unwrap(),
                fortran_e(1.0, 25, 17, 'D').unwrap(),
                fortran_e(273.15, 25, 17, 'D').unwrap()
            );
        }
        text + &format!(
            "    -1\n    15\n         1         0         0         1{x:>13}{:>13}{:>13}\n    -1\n",
            "0.00000E+00", "1.00000E-01"
        )
    }

    /// A file in metres (164 code 1, length factor 1), in inches (39.37 a metre) or in mm
    /// (code 5, factor 1000; or no 164) gives the same node positions in mm, to rounding (4e-16
    /// relative: the conversion and the expected value each round twice).
    #[test]
    fn node_positions_follow_dataset_164() {
        let mm = parse(&nodes_file(None, " 2.50000E+02"), "a.uff").unwrap();
        assert_eq!(mm.units, None);
        assert_eq!(mm.nodes[0].position_mm, Vector3::new(250.0, 0.0, 0.1));
        for (units, x) in [
            (Some((1000.0, "5")), " 2.50000E+02"),
            (Some((1.0, "1")), " 2.50000E-01"),
            (Some((1000.0 / 25.4, "7")), " 9.84252E+00"),
        ] {
            let f = parse(&nodes_file(units, x), "b.uff").unwrap();
            assert_eq!(f.units.as_ref().map(|u| u.length), units.map(|u| u.0));
            let p = f.nodes[0].position_mm;
            // 9.84252 in: E13.5's six digits, 5e-6 relative.
            let tol = if x.contains("9.84") { 5e-6 } else { 4e-16 };
            assert!((p.x / 250.0 - 1.0).abs() <= tol, "{x}: {p:?}");
            assert!((p.z / (0.1 * 1000.0 / units.unwrap().0) - 1.0).abs() <= 4e-16);
        }
        // A 164 after the nodes converts them too.
        let text = nodes_file(None, " 2.50000E-01") + &nodes_file(Some((1.0, "1")), " 5.00000E-01");
        let f = parse(&text, "c.uff").unwrap();
        assert_eq!(f.nodes.len(), 2);
        assert!((f.nodes[0].position_mm.x - 250.0).abs() < 1e-12);
        assert!((f.nodes[1].position_mm.x - 500.0).abs() < 1e-12);
    }

    #[test]
    fn a_bad_dataset_164_is_refused() {
        // Two 164s of different lengths: the second's record 2 (line 14) is named, and the
        // first's header line (2).
        let text = nodes_file(Some((1.0, "1")), " 1.00000E+00")
            + &nodes_file(Some((1000.0, "5")), " 1.00000E+00");
        let e = parse(&text, "u.uff").unwrap_err();
        assert_eq!(
            (e.line, e.column.as_str()),
            (14, "record 2, length factor"),
            "{e}"
        );
        assert!(e.allowed.contains("line 2"), "{e}");
        // The same 164 twice is one unit.
        let text = nodes_file(Some((1.0, "1")), " 1.00000E+00")
            + &nodes_file(Some((1.0, "1")), " 1.00000E+00");
        assert_eq!(parse(&text, "u.uff").unwrap().nodes.len(), 2);

        let good = nodes_file(Some((1.0, "1")), " 1.00000E+00");
        let with = |line: usize, new: &str| {
            let mut l: Vec<String> = good.lines().map(str::to_string).collect();
            l[line - 1] = new.to_string();
            parse(&(l.join("\n") + "\n"), "u.uff").unwrap_err()
        };
        let e = with(3, "         xtest                         2");
        assert_eq!(
            (e.line, e.column.as_str(), e.value.as_str()),
            (3, "record 1, units code (columns 1 to 10)", "x"),
            "{e}"
        );
        let e = with(3, "         1test                       2.0");
        assert_eq!(
            e.column, "record 1, temperature mode (columns 31 to 40)",
            "{e}"
        );
        let e = with(
            4,
            "  0.00000000000000000D+00  1.00000000000000000D+00  1.00000000000000000D+00",
        );
        assert_eq!(
            (e.line, e.column.as_str()),
            (4, "record 2, length factor"),
            "{e}"
        );
        // Five values where four are declared.
        let e = with(5, "  2.73149999999999977D+02  2.73149999999999977D+02");
        assert_eq!(e.line, 5, "{e}");
        assert!(e.allowed.contains("declares 4"), "{e}");
    }

    /// A dataset 55 of one node, with records 6 to 8 and the node's values as given.
    fn mode_file(r6: &str, r7: &str, r8: &str, values: &str) -> String {
        format!(
            "    -1\n    55\nid1\nid2\nid3\nid4\nid5\n{r6}\n{r7}\n{r8}\n         1\n{values}\n    -1\n"
        )
    }
    const R6: &str = "         1         2         2         8         2         3";
    const R7: &str = "         2         4         1         1";
    const R8: &str = " 5.75000E+01 1.00000E+00 0.00000E+00 0.00000E+00";
    const VALUES: &str = " 1.00000E+00-2.00000E+00 3.00000E+00";

    #[test]
    fn a_bad_record_names_its_line() {
        let text = "    -1\n    55\nid1\nid2\nid3\nid4\nid5\n         1         3         2         8         2         3\n    -1\n";
        let e = parse(text, "x.uff").unwrap_err();
        assert_eq!(e.line, 8);
        assert!(e.allowed.contains("normal modes"), "{e}");
        let m = parse(&mode_file(R6, R7, R8, VALUES), "x.uff").unwrap();
        assert_eq!(m.modes[0].values, vec![(1, Vector3::new(1.0, -2.0, 3.0))]);
    }

    /// Record 6 says what the values are, and a 55 whose values are not a structure's mode
    /// shape is refused naming the field (issue 22: a file marked "scalar, stress" was read as
    /// displacements); a double-precision one (data type 4) is read, its values as written in
    /// D25.16 or separated by spaces; a velocity or acceleration shape is read as it is.
    #[test]
    fn record_6_fields_say_what_the_values_are() {
        let refused: &[(&str, &str, &str)] = &[
            (
                "         2         2         2         8         2         3",
                "record 6, model type (columns 1 to 10)",
                "2",
            ),
            (
                "         1         2         1         2         2         1",
                "record 6, data characteristic (columns 21 to 30)",
                "1",
            ),
            (
                "         1         2         2         2         2         3",
                "record 6, specific data type (columns 31 to 40)",
                "2",
            ),
            (
                "         1         2         2         8         5         3",
                "record 6, data type (columns 41 to 50)",
                "5",
            ),
            (
                "         1         2         3         8         2         3",
                "record 6, values per node (columns 51 to 60)",
                "3",
            ),
        ];
        for (r6, field, value) in refused {
            let e = parse(&mode_file(r6, R7, R8, VALUES), "x.uff").unwrap_err();
            assert_eq!(
                (e.line, e.column.as_str(), e.value.as_str()),
                (8, *field, *value),
                "{e}"
            );
        }
        let double = mode_file(
            "         1         2         2         8         4         3",
            R7,
            R8,
            "  1.0000000000000000D+00 -2.0000000000000000D+00  3.0000000000000000D+00",
        );
        let m = parse(&double, "x.uff").unwrap();
        assert_eq!(m.modes[0].values, vec![(1, Vector3::new(1.0, -2.0, 3.0))]);
        for specific in ["0", "11", "12"] {
            let r6 = format!("         1         2         2{specific:>10}         2         3");
            assert!(
                parse(&mode_file(&r6, R7, R8, VALUES), "x.uff").is_ok(),
                "{specific}"
            );
        }
    }

    /// A node in a local coordinate system (dataset 15's or 2411's systems other than the
    /// global 0 or 1) is refused naming the node and the field: covalid reads no 2420.
    #[test]
    fn a_node_in_a_local_coordinate_system_is_refused() {
        let node = |cs: &str, disp: &str| {
            format!(
                "    -1\n    15\n         7{cs:>10}{disp:>10}         1  1.00000E+02  0.00000E+00  7.75000E+02\n    -1\n"
            )
        };
        assert!(parse(&node("0", "0"), "x.uff").is_ok());
        assert!(parse(&node("1", "1"), "x.uff").is_ok());
        let e = parse(&node("0", "12"), "x.uff").unwrap_err();
        assert_eq!(e.line, 3);
        assert_eq!(
            e.column,
            "dataset 15, node 7: displacement coordinate system (columns 21 to 30)"
        );
        assert_eq!(e.value, "12");
        let e = parse(&node("4", "0"), "x.uff").unwrap_err();
        assert!(e.column.contains("node 7: coordinate system"), "{e}");
    }

    /// Records 6 and 7 are read by their ten-column fields: a field that is not an integer is
    /// refused with the field's name and columns, and so is a record laid out by whitespace
    /// only (its first ten columns hold several numbers).
    #[test]
    fn records_6_and_7_are_read_by_their_columns() {
        let cases: &[(&str, &str, usize, &str, &str)] = &[
            (
                "         1         2         2       8.0         2         3",
                R7,
                8,
                "record 6, specific data type (columns 31 to 40)",
                "8.0",
            ),
            (
                "1 2 2 8 2 3",
                R7,
                8,
                "record 6, model type (columns 1 to 10)",
                "1 2 2 8 2",
            ),
            (
                "         1         2         2         8         2",
                R7,
                8,
                "record 6, values per node (columns 51 to 60)",
                "",
            ),
            (
                &format!("{R6}         9"),
                R7,
                8,
                "record 6 (after column 60)",
                "9",
            ),
            (
                R6,
                "         2         4         1       one",
                9,
                "record 7, mode number (columns 31 to 40)",
                "one",
            ),
            (
                R6,
                "         2         4         1         1         x",
                9,
                "record 7, integer 3 (columns 41 to 50)",
                "x",
            ),
            (
                R6,
                "         2         0         1         1",
                9,
                "record 7, number of reals (columns 11 to 20)",
                "0",
            ),
            (
                R6,
                "         2 100000000         1         1",
                9,
                "record 7, number of reals (columns 11 to 20)",
                "100000000",
            ),
            (
                R6,
                "         1         4         1         1",
                9,
                "record 7, number of integers (columns 1 to 10)",
                "1",
            ),
        ];
        for (r6, r7, line, column, value) in cases {
            let e = parse(&mode_file(r6, r7, R8, VALUES), "r.uff").unwrap_err();
            assert_eq!(
                (e.line, e.column.as_str(), e.value.as_str()),
                (*line, *column, *value),
                "{e}"
            );
        }
    }

    /// A line with more values than its record declares is refused, naming the line (they
    /// were dropped before); so is a values line that is not numbers.
    #[test]
    fn more_values_than_declared_are_refused() {
        let e = parse(
            &mode_file(
                R6,
                R7,
                " 5.75000E+01 1.00000E+00 0.00000E+00 0.00000E+00 1.00000E+00",
                VALUES,
            ),
            "v.uff",
        )
        .unwrap_err();
        assert_eq!((e.line, e.column.as_str()), (10, "record 8"), "{e}");
        assert!(e.allowed.contains("declares 4"), "{e}");

        let e = parse(
            &mode_file(
                R6,
                R7,
                R8,
                " 1.00000E+00-2.00000E+00 3.00000E+00 4.00000E+00",
            ),
            "v.uff",
        )
        .unwrap_err();
        assert_eq!(e.line, 12, "{e}");
        assert!(
            e.column.contains("node 1") && e.allowed.contains("declares 3"),
            "{e}"
        );

        // Two values on the first line and two on the next: the second line is refused.
        let e = parse(
            &mode_file(
                R6,
                R7,
                R8,
                " 1.00000E+00-2.00000E+00\n 3.00000E+00 4.00000E+00",
            ),
            "v.uff",
        )
        .unwrap_err();
        assert_eq!(e.line, 13, "{e}");
        assert!(e.allowed.contains("2 read before"), "{e}");

        let e = parse(
            &mode_file(R6, R7, R8, " 1.00000E+00 two 3.00000E+00"),
            "v.uff",
        )
        .unwrap_err();
        assert_eq!((e.line, e.value.as_str()), (12, "two"), "{e}");

        // Dataset 15: a coordinate that is not a number, or a fourth one.
        for x in [" 1.00000E+00 abc", " 1.00000E+00 2.00000E+00"] {
            let text = format!(
                "    -1\n    15\n         1         0         0         1 1.00000E+00{x} 3.00000E+00\n    -1\n"
            );
            let e = parse(&text, "n.uff").unwrap_err();
            assert_eq!((e.line, e.column.as_str()), (3, "x, y, z"), "{e}");
        }
    }
}
