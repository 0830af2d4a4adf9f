//! The study file: [`RawStudy`] mirrors the TOML (serde, `deny_unknown_fields`), [`Study`] is
//! the checked study whose every parameter is a field of the scenario with a valid law inside
//! the field's plausible range, whose design can be drawn and whose outputs can be computed.
//! Errors name the study's field (`parameters[1].max`), the value and what is allowed.

use std::path::{Path, PathBuf};

use covalid_model::workplane::Grid;
use covalid_numerics::doe::{Distribution, IndicesParams};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::machining::{cut::CutSpec, lobes::CuttingParams, stability::feed_rad};
use crate::scenario::{self, Field, PoseSpec, Scenario, Source, fields, num, plausible_range};

use super::StudyError;

/// The most rows a study may have: 2^16, the Sobol' sequence's length (`sobol_burley`), and
/// for every method a bound that keeps a study's rows (held in memory and written as one
/// table) to some megabytes; a larger study is several studies of other seeds.
pub const MAX_ROWS: usize = 1 << 16;

/// The most grid points per side of the work plane a study's outputs may use: every design
/// solves a map of about 0.8 N^2 poses, so 41 (the map's default, 1257 poses) is already a
/// few tenths of a second a design; past 101 a study is a slip, not a plan.
pub const MAX_PLANE_GRID: usize = 101;

/// The study file as written.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawStudy {
    /// The study's name (folders and recordings are named after it).
    pub name: String,
    /// What it asks.
    #[serde(default)]
    pub description: String,
    /// The scenario every design varies: a built-in name (`a3-prototype`) or a path relative
    /// to the study file.
    pub scenario: String,
    /// How the designs are drawn.
    pub sampling: RawSampling,
    /// The parameters, each a scalar field of the scenario.
    pub parameters: Vec<RawParameter>,
    /// What is computed for every design.
    pub outputs: RawOutputs,
}

/// `[sampling]`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawSampling {
    /// `sobol`, `lhs`, `grid` or `saltelli`.
    pub method: String,
    /// Designs (sobol, lhs); base points N (saltelli, or sensitivity = true: N (d + 2) rows);
    /// for a grid, optional and then the product of the levels.
    pub designs: Option<usize>,
    /// Levels of every parameter of a grid (a parameter's own `levels` wins).
    pub levels: Option<usize>,
    /// Seed of the design (and of the bootstrap).
    #[serde(default)]
    pub seed: u32,
    /// Sobol' indices: the Saltelli design of `designs` base points.
    #[serde(default)]
    pub sensitivity: bool,
    /// Bootstrap resamples of the indices' intervals.
    pub resamples: Option<usize>,
    /// Confidence level of the intervals.
    pub confidence: Option<f64>,
}

/// One `[[parameters]]` entry.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawParameter {
    /// The scenario field, as `covalid sensitivity --parameter` names it.
    pub field: String,
    /// `uniform` (default), `log-uniform`, `normal` or `log-normal`.
    pub distribution: Option<String>,
    /// Lower bound (uniform, log-uniform), in the field's unit.
    pub min: Option<f64>,
    /// Upper bound (uniform, log-uniform), in the field's unit.
    pub max: Option<f64>,
    /// Mean (normal, log-normal), in the field's unit.
    pub mean: Option<f64>,
    /// Standard deviation (normal, log-normal), in the field's unit.
    pub std: Option<f64>,
    /// Grid levels of this parameter.
    pub levels: Option<usize>,
}

/// `[outputs]`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawOutputs {
    /// The minimum of f1 over the work plane and where it lies.
    #[serde(default)]
    pub f1min: bool,
    /// The share of the work plane's grid points that are reachable.
    #[serde(default)]
    pub reachable_share: bool,
    /// The largest tool-point receptance over the plane.
    #[serde(default)]
    pub peak_compliance: bool,
    /// The work plane of the three outputs above.
    pub work_plane: Option<RawPlane>,
    /// The lowest frequencies at listed poses.
    pub frequencies: Option<RawFrequencies>,
    /// The absolute chatter limit for a stated cut at one pose.
    pub chatter: Option<RawChatter>,
}

/// `[outputs.work_plane]`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawPlane {
    /// Grid points per side.
    pub grid: Option<usize>,
    /// Height, mm (default: the design's `workspace.work_plane_z_mm`).
    pub z_mm: Option<f64>,
    /// Largest tilt, deg (default: the design's `workspace.theta_max_deg`).
    pub theta_max_deg: Option<f64>,
}

/// `[outputs.frequencies]`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawFrequencies {
    /// Poses as `[psi_deg, theta_deg, z_mm]`.
    pub poses: Vec<[f64; 3]>,
    /// Lowest modes a pose.
    pub modes: usize,
}

/// `[outputs.chatter]`: the cut as `covalid lobes` takes it.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawChatter {
    /// `[psi_deg, theta_deg, z_mm]`.
    pub pose: [f64; 3],
    /// Teeth.
    pub teeth: usize,
    /// Cutter diameter, mm.
    pub diameter_mm: f64,
    /// K_t, N/mm^2.
    pub kt_n_per_mm2: f64,
    /// K_r.
    pub kr: f64,
    /// `[start_deg, exit_deg]`.
    pub immersion_deg: [f64; 2],
    /// Feed direction from the platform's u about w, deg.
    #[serde(default)]
    pub feed_deg: f64,
    /// Lines in the narrowest half-power bandwidth (default 10, as `covalid lobes`).
    pub lines_per_bandwidth: Option<f64>,
}

/// How the designs are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Owen-scrambled Sobol' points.
    Sobol,
    /// Latin hypercube.
    Lhs,
    /// Full factorial grid, ends included.
    Grid,
    /// Saltelli's design for Sobol' indices: N groups of d + 2 rows.
    Saltelli,
}

impl Method {
    /// As the file writes it.
    pub fn name(self) -> &'static str {
        match self {
            Method::Sobol => "sobol",
            Method::Lhs => "lhs",
            Method::Grid => "grid",
            Method::Saltelli => "saltelli",
        }
    }
}

/// One parameter of a study.
#[derive(Debug, Clone)]
pub struct StudyParameter {
    /// The scenario field (its path, unit and model parameter).
    pub field: Field,
    /// Its law, in the field's unit.
    pub law: Distribution,
    /// Its grid levels (grids only; 0 otherwise).
    pub levels: usize,
    /// Its value in the scenario, in the field's unit.
    pub nominal: f64,
}

/// The plane of the work-plane outputs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneSpec {
    /// Grid points per side. Default 9 (61 poses in the disc): a study's f1min is a design
    /// comparison, and on the prototype the 9 x 9 minimum lies within 0.1 % of the 41 x 41
    /// one (the minimum sits on the rim, which both grids hold at the tilt's ends).
    pub grid: usize,
    /// Height, m; `None`: each design's own H_max.
    pub z_m: Option<f64>,
    /// Largest tilt, rad; `None`: each design's own theta_max.
    pub theta_max_rad: Option<f64>,
}

/// The default plane grid (see [`PlaneSpec::grid`]).
pub const DEFAULT_PLANE_GRID: usize = 9;

impl PlaneSpec {
    /// The grid of design `s`.
    pub fn grid_of(&self, s: &Scenario) -> Grid {
        Grid {
            z_m: self.z_m.unwrap_or(s.h_max_m),
            theta_max_rad: self.theta_max_rad.unwrap_or(s.theta_max_rad),
            points_per_side: self.grid,
        }
    }
}

/// The chatter output's cut.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChatterSpec {
    /// The pose.
    pub pose: PoseSpec,
    /// The cut as given (for reports).
    pub cut: CutSpec,
    /// The cut, SI.
    pub cutting: CuttingParams,
    /// The feed direction, rad.
    pub feed_rad: f64,
    /// Lines per half-power bandwidth.
    pub lines_per_bandwidth: f64,
}

/// What each design computes.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputSpec {
    /// f1min over the plane and where it lies.
    pub f1min: bool,
    /// The plane's reachable share.
    pub reachable_share: bool,
    /// The plane's largest tool-point receptance.
    pub peak_compliance: bool,
    /// The plane of the three above.
    pub plane: PlaneSpec,
    /// Poses for f_k.
    pub poses: Vec<PoseSpec>,
    /// Modes a pose.
    pub modes: usize,
    /// The chatter limit's cut.
    pub chatter: Option<ChatterSpec>,
}

/// A checked study.
#[derive(Debug, Clone)]
pub struct Study {
    /// The file as read.
    pub raw: RawStudy,
    /// The study file's text.
    pub text: String,
    /// Where the study file is (as given).
    pub path: PathBuf,
    /// The scenario every design varies.
    pub scenario: Scenario,
    /// The parameters, in the file's order (the design's columns).
    pub parameters: Vec<StudyParameter>,
    /// How the designs are drawn.
    pub method: Method,
    /// Designs (sobol, lhs), base points (saltelli) or grid points.
    pub designs: usize,
    /// The seed.
    pub seed: u32,
    /// The indices' bootstrap.
    pub indices: IndicesParams,
    /// What each design computes.
    pub outputs: OutputSpec,
}

fn input(msg: impl Into<String>) -> StudyError {
    StudyError::Input(msg.into())
}

/// The study's hash: SHA-256 of its canonical content (the parsed file written as JSON, so
/// comments, spacing and key order do not count), the scenario's text (a changed scenario
/// changes every result) and the covalid version that computes the rows. Hex.
pub fn study_hash(raw: &RawStudy, scenario_text: &str, version: &str) -> String {
    let mut h = Sha256::new();
    h.update(serde_json::to_string(raw).unwrap_or_default().as_bytes());
    h.update(b"\n--scenario--\n");
    h.update(scenario_text.as_bytes());
    h.update(b"\n--covalid--\n");
    h.update(version.as_bytes());
    h.finalize()
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect::<String>()
}

/// Read and check the study file at `path`; its scenario is found by name or relative to it.
pub fn load(path: &Path) -> Result<Study, StudyError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| input(format!("study file {}: {e}", path.display())))?;
    let raw = parse_raw(&text, path)?;
    let scenario = load_scenario(&raw.scenario, path)?;
    check(raw, text, path.to_path_buf(), scenario)
}

/// Parse the study's text.
pub fn parse_raw(text: &str, path: &Path) -> Result<RawStudy, StudyError> {
    toml::from_str(text).map_err(|e| {
        input(format!(
            "study file {}: {}",
            path.display(),
            e.to_string().trim_end()
        ))
    })
}

/// The scenario a study names: a built-in name, else a path relative to the study file.
fn load_scenario(spec: &str, study_path: &Path) -> Result<Scenario, StudyError> {
    if let Some((name, text)) = scenario::BUILT_IN.iter().find(|(n, _)| *n == spec) {
        return scenario::parse(text, Source::BuiltIn(name))
            .map_err(|e| input(format!("scenario = '{spec}': {e}")));
    }
    let base = study_path.parent().unwrap_or(Path::new(""));
    let path = base.join(spec);
    if !path.is_file() {
        let builtins: Vec<&str> = scenario::BUILT_IN.iter().map(|(n, _)| *n).collect();
        return Err(input(format!(
            "scenario = '{spec}': not allowed: neither a built-in ({}) nor a file relative to \
             the study file ({} does not exist)",
            builtins.join(", "),
            path.display()
        )));
    }
    scenario::load_file(&path).map_err(|e| input(format!("scenario = '{spec}': {e}")))
}

/// Rebuild a study from the texts a results file keeps (`covalid study merge`).
pub fn from_texts(
    study_text: &str,
    study_path: &Path,
    scenario_text: &str,
    scenario_source: &str,
) -> Result<Study, StudyError> {
    let raw = parse_raw(study_text, study_path)?;
    let source = match scenario::BUILT_IN
        .iter()
        .find(|(n, _)| *n == scenario_source)
    {
        Some((n, _)) => Source::BuiltIn(n),
        None => Source::File(PathBuf::from(scenario_source)),
    };
    let scenario = scenario::parse(scenario_text, source)
        .map_err(|e| input(format!("the scenario the results were computed from: {e}")))?;
    check(
        raw,
        study_text.to_string(),
        study_path.to_path_buf(),
        scenario,
    )
}

/// How a scenario's source is kept in a results file: a built-in's name, or the file's path.
pub fn source_key(s: &Source) -> String {
    match s {
        Source::BuiltIn(n) => n.to_string(),
        Source::File(p) => p.display().to_string(),
    }
}

fn law_of(j: usize, p: &RawParameter) -> Result<Distribution, StudyError> {
    let at = |key: &str| format!("parameters[{j}].{key}");
    let kind = p.distribution.as_deref().unwrap_or("uniform");
    let need = |key: &str, v: Option<f64>| {
        v.ok_or_else(|| {
            input(format!(
                "{}: missing: a {kind} law needs min and max, or mean and std as its kind says",
                at(key)
            ))
        })
    };
    let refuse = |keys: &[(&str, Option<f64>)]| -> Result<(), StudyError> {
        match keys.iter().find(|(_, v)| v.is_some()) {
            Some((k, _)) => Err(input(format!(
                "{}: not allowed with distribution = \"{kind}\" (uniform and log-uniform take \
                 min and max; normal and log-normal take mean and std)",
                at(k)
            ))),
            None => Ok(()),
        }
    };
    let law = match kind {
        "uniform" | "log-uniform" => {
            refuse(&[("mean", p.mean), ("std", p.std)])?;
            let (min, max) = (need("min", p.min)?, need("max", p.max)?);
            if kind == "uniform" {
                Distribution::Uniform { min, max }
            } else {
                Distribution::LogUniform { min, max }
            }
        }
        "normal" | "log-normal" => {
            refuse(&[("min", p.min), ("max", p.max)])?;
            let (mean, std) = (need("mean", p.mean)?, need("std", p.std)?);
            if kind == "normal" {
                Distribution::Normal { mean, std }
            } else {
                Distribution::LogNormal { mean, std }
            }
        }
        other => {
            return Err(input(format!(
                "{} = \"{other}\": not allowed: \"uniform\", \"log-uniform\", \"normal\" or \
                 \"log-normal\"",
                at("distribution")
            )));
        }
    };
    law.validate()
        .map_err(|e| input(format!("parameters[{j}] (field {}): {e}", p.field)))?;
    Ok(law)
}

/// Check a parsed study against its scenario.
pub fn check(
    raw: RawStudy,
    text: String,
    path: PathBuf,
    scenario: Scenario,
) -> Result<Study, StudyError> {
    if raw.name.trim().is_empty()
        || raw
            .name
            .contains(|c: char| c == '/' || c == '\\' || c.is_control())
    {
        return Err(input(format!(
            "name = '{}': not allowed: a non-empty name without slashes (folders are named \
             after it)",
            raw.name
        )));
    }
    if raw.parameters.is_empty() {
        return Err(input(
            "parameters: none given; at least one [[parameters]] entry with a field is needed",
        ));
    }
    let method = match raw.sampling.method.as_str() {
        "sobol" => Method::Sobol,
        "lhs" => Method::Lhs,
        "grid" => Method::Grid,
        "saltelli" => Method::Saltelli,
        other => {
            return Err(input(format!(
                "sampling.method = \"{other}\": not allowed: \"sobol\", \"lhs\", \"grid\" or \
                 \"saltelli\""
            )));
        }
    };
    let method = match (method, raw.sampling.sensitivity) {
        (Method::Sobol | Method::Saltelli, true) => Method::Saltelli,
        (m @ (Method::Lhs | Method::Grid), true) => {
            return Err(input(format!(
                "sampling.sensitivity = true with sampling.method = \"{}\": not allowed: the \
                 indices need Saltelli's design, which is drawn from Sobol' points (method = \
                 \"sobol\" or \"saltelli\")",
                m.name()
            )));
        }
        (m, false) => m,
    };

    let mut parameters: Vec<StudyParameter> = Vec::new();
    for (j, p) in raw.parameters.iter().enumerate() {
        let flag = format!("parameters[{j}].field");
        let chosen = fields::select(&scenario.fields, std::slice::from_ref(&p.field), &flag)
            .map_err(input)?;
        let field = scenario
            .fields
            .iter()
            .find(|f| f.path == p.field && chosen.contains(&f.parameter))
            .cloned()
            .ok_or_else(|| {
                input(format!(
                    "{flag} = '{}': not a field of the scenario",
                    p.field
                ))
            })?;
        if parameters.iter().any(|q| q.field.path == field.path) {
            return Err(input(format!(
                "{flag} = '{}': not allowed: the field is already parameter {}; each field once",
                p.field,
                parameters
                    .iter()
                    .position(|q| q.field.path == field.path)
                    .unwrap_or(0)
            )));
        }
        let law = law_of(j, p)?;
        let nominal = field.parameter.get(&scenario.params) / field.si_per_unit;
        if !nominal.is_finite() {
            return Err(input(format!(
                "{flag} = '{}': not allowed: the model has no value for it (a component of a \
                 joint the scenario frees about that axis), so varying it changes nothing",
                p.field
            )));
        }
        // The file's plausible range: a bounded law's bounds must lie in it; an unbounded
        // law's sampled values are checked once the design is drawn.
        if let Some((lo, hi, why)) = plausible_range(&field.path) {
            let ends: Vec<(&str, f64)> = match law {
                Distribution::Uniform { min, max } | Distribution::LogUniform { min, max } => {
                    vec![("min", min), ("max", max)]
                }
                Distribution::Normal { mean, .. } | Distribution::LogNormal { mean, .. } => {
                    vec![("mean", mean)]
                }
            };
            for (key, v) in ends {
                if !(v > lo && v <= hi) {
                    return Err(input(format!(
                        "parameters[{j}].{key} = {} ({} of {}): not allowed: the field's \
                         plausible range is ({}, {}] {} ({why})",
                        num(v),
                        field.unit,
                        field.path,
                        num(lo),
                        num(hi),
                        field.unit
                    )));
                }
            }
        }
        let levels = match (method, p.levels.or(raw.sampling.levels)) {
            (Method::Grid, Some(0)) => {
                return Err(input(format!(
                    "parameters[{j}].levels (or sampling.levels) = 0: not allowed: at least 1"
                )));
            }
            (Method::Grid, Some(l)) => l,
            (Method::Grid, None) => {
                return Err(input(format!(
                    "parameters[{j}].levels: missing: a grid needs sampling.levels or each \
                     parameter's levels"
                )));
            }
            (_, Some(_)) if p.levels.is_some() => {
                return Err(input(format!(
                    "parameters[{j}].levels: not allowed with sampling.method = \"{}\" (only \
                     a grid has levels)",
                    method.name()
                )));
            }
            _ => 0,
        };
        parameters.push(StudyParameter {
            field,
            law,
            levels,
            nominal,
        });
    }

    let d = parameters.len();
    let designs = match method {
        Method::Grid => {
            let product = parameters
                .iter()
                .try_fold(1usize, |acc, p| acc.checked_mul(p.levels))
                .filter(|&n| n <= MAX_ROWS)
                .ok_or_else(|| {
                    input(format!(
                        "the grid's levels make more than {MAX_ROWS} designs; allowed: at most \
                         {MAX_ROWS}"
                    ))
                })?;
            if let Some(n) = raw.sampling.designs
                && n != product
            {
                return Err(input(format!(
                    "sampling.designs = {n}: not allowed for this grid: its levels make \
                     {product} designs (leave designs out, or give that number)"
                )));
            }
            product
        }
        _ => {
            let n = raw.sampling.designs.ok_or_else(|| {
                input("sampling.designs: missing: the number of designs (base points for saltelli)")
            })?;
            let (min, max, what) = match method {
                Method::Saltelli => (2, MAX_ROWS / (d + 2), "base points (N (d + 2) rows)"),
                _ => (1, MAX_ROWS, "designs"),
            };
            if n < min || n > max {
                return Err(input(format!(
                    "sampling.designs = {n}: not allowed: from {min} to {max} {what}"
                )));
            }
            n
        }
    };

    let mut indices = IndicesParams {
        seed: raw.sampling.seed,
        ..IndicesParams::default()
    };
    if let Some(r) = raw.sampling.resamples {
        if !(1..=100_000).contains(&r) {
            return Err(input(format!(
                "sampling.resamples = {r}: not allowed: from 1 to 100000"
            )));
        }
        indices.resamples = r;
    }
    if let Some(c) = raw.sampling.confidence {
        if !(c > 0.0 && c < 1.0) {
            return Err(input(format!(
                "sampling.confidence = {c}: not allowed: a level strictly between 0 and 1"
            )));
        }
        indices.confidence = c;
    }

    let outputs = check_outputs(&raw.outputs, &scenario)?;
    let seed = raw.sampling.seed;
    Ok(Study {
        raw,
        text,
        path,
        scenario,
        parameters,
        method,
        designs,
        seed,
        indices,
        outputs,
    })
}

fn pose_of(at: &str, p: [f64; 3], scenario: &Scenario) -> Result<PoseSpec, StudyError> {
    let pose = PoseSpec {
        psi_deg: p[0],
        theta_deg: p[1],
        z_mm: p[2],
    };
    scenario::validate_cli_pose(scenario, pose).map_err(|e| input(format!("{at}: {e}")))
}

fn check_outputs(o: &RawOutputs, scenario: &Scenario) -> Result<OutputSpec, StudyError> {
    let plane_raw = o.work_plane.clone().unwrap_or(RawPlane {
        grid: None,
        z_mm: None,
        theta_max_deg: None,
    });
    let grid = plane_raw.grid.unwrap_or(DEFAULT_PLANE_GRID);
    if !(3..=MAX_PLANE_GRID).contains(&grid) {
        return Err(input(format!(
            "outputs.work_plane.grid = {grid}: not allowed: from 3 to {MAX_PLANE_GRID} points \
             per side"
        )));
    }
    if let Some(z) = plane_raw.z_mm
        && !(z.is_finite() && z > 0.0 && z <= 1e5)
    {
        return Err(input(format!(
            "outputs.work_plane.z_mm = {}: not allowed: a height in (0, 1e5] mm",
            num(z)
        )));
    }
    if let Some(t) = plane_raw.theta_max_deg
        && !(t.is_finite() && t > 0.0 && t < 90.0)
    {
        return Err(input(format!(
            "outputs.work_plane.theta_max_deg = {}: not allowed: a tilt in (0, 90) deg",
            num(t)
        )));
    }
    let plane = PlaneSpec {
        grid,
        z_m: plane_raw.z_mm.map(|z| z * 1e-3),
        theta_max_rad: plane_raw.theta_max_deg.map(f64::to_radians),
    };
    let (poses, modes) = match &o.frequencies {
        None => (Vec::new(), 0),
        Some(f) => {
            if f.poses.is_empty() {
                return Err(input(
                    "outputs.frequencies.poses: empty: at least one [psi_deg, theta_deg, z_mm]",
                ));
            }
            if !(1..=12).contains(&f.modes) {
                return Err(input(format!(
                    "outputs.frequencies.modes = {}: not allowed: from 1 to 12",
                    f.modes
                )));
            }
            let poses = f
                .poses
                .iter()
                .enumerate()
                .map(|(i, p)| pose_of(&format!("outputs.frequencies.poses[{i}]"), *p, scenario))
                .collect::<Result<Vec<_>, _>>()?;
            (poses, f.modes)
        }
    };
    let chatter = match &o.chatter {
        None => None,
        Some(c) => {
            let cut = CutSpec {
                teeth: c.teeth,
                diameter_mm: c.diameter_mm,
                kt_n_per_mm2: c.kt_n_per_mm2,
                kr: c.kr,
                start_deg: c.immersion_deg[0],
                exit_deg: c.immersion_deg[1],
            };
            let cutting = cut
                .validate()
                .map_err(|e| input(format!("outputs.chatter: {e}")))?;
            if !(c.feed_deg.is_finite() && c.feed_deg.abs() <= 360.0) {
                return Err(input(format!(
                    "outputs.chatter.feed_deg = {}: not allowed: within +-360 deg",
                    num(c.feed_deg)
                )));
            }
            let l = c.lines_per_bandwidth.unwrap_or(10.0);
            if !(l.is_finite() && (2.0..=1000.0).contains(&l)) {
                return Err(input(format!(
                    "outputs.chatter.lines_per_bandwidth = {}: not allowed: from 2 to 1000",
                    num(l)
                )));
            }
            Some(ChatterSpec {
                pose: pose_of("outputs.chatter.pose", c.pose, scenario)?,
                cut,
                cutting,
                feed_rad: feed_rad(c.feed_deg),
                lines_per_bandwidth: l,
            })
        }
    };
    let spec = OutputSpec {
        f1min: o.f1min,
        reachable_share: o.reachable_share,
        peak_compliance: o.peak_compliance,
        plane,
        poses,
        modes,
        chatter,
    };
    if !(spec.f1min
        || spec.reachable_share
        || spec.peak_compliance
        || !spec.poses.is_empty()
        || spec.chatter.is_some())
    {
        return Err(input(
            "outputs: none asked for; allowed: f1min, reachable_share, peak_compliance = true, \
             [outputs.frequencies] or [outputs.chatter]",
        ));
    }
    Ok(spec)
}

impl Study {
    /// The hash of this study computed by `version` (see [`study_hash`]).
    pub fn hash_for(&self, version: &str) -> String {
        study_hash(&self.raw, &self.scenario.text, version)
    }

    /// The hash of this study computed by this covalid.
    pub fn hash(&self) -> String {
        self.hash_for(env!("CARGO_PKG_VERSION"))
    }

    /// Rows of the design: designs, or N (d + 2) for Saltelli's.
    pub fn rows(&self) -> usize {
        match self.method {
            Method::Saltelli => self.designs * (self.parameters.len() + 2),
            _ => self.designs,
        }
    }

    /// Rows that a shard keeps together: a Saltelli group (d + 2), else 1.
    pub fn group_len(&self) -> usize {
        match self.method {
            Method::Saltelli => self.parameters.len() + 2,
            _ => 1,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const STUDY: &str = "name = \"s\"\nscenario = \"a3-prototype\"\n[sampling]\nmethod = \"sobol\"\n\
        designs = 4\nseed = 1\n[[parameters]]\nfield = \"limb.section.w1_mm\"\nmin = 205.0\n\
        max = 260.0\n[outputs]\nf1min = true\n";

    /// The hash is of the content: comments, spacing and the order of keys do not move it;
    /// a value, the scenario's text and the covalid version do.
    #[test]
    fn the_hash_follows_the_content_not_the_layout() {
        let p = Path::new("s.toml");
        let raw = parse_raw(STUDY, p).unwrap();
        let h = study_hash(&raw, "scenario", "0.1.0");
        let relaid = "# a comment\nscenario = \"a3-prototype\"   # built in\nname = \"s\"\n\
            [outputs]\nf1min = true\n[sampling]\nseed = 1\ndesigns = 4\nmethod = \"sobol\"\n\
            [[parameters]]\nmax = 260.0\nmin = 205.0\nfield = \"limb.section.w1_mm\"\n";
        assert_eq!(
            study_hash(&parse_raw(relaid, p).unwrap(), "scenario", "0.1.0"),
            h
        );
        let seed2 = parse_raw(&STUDY.replace("seed = 1", "seed = 2"), p).unwrap();
        assert_ne!(study_hash(&seed2, "scenario", "0.1.0"), h);
        assert_ne!(study_hash(&raw, "scenario ", "0.1.0"), h);
        assert_ne!(study_hash(&raw, "scenario", "0.1.1"), h);
        assert_eq!(h.len(), 64);
    }
}
