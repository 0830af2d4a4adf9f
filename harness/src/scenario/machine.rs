//! The machine part of a scenario: `[platform]`, the shared `[limb]` and each `[limbs.N]`
//! merged, every value checked and converted once to SI units (the one step both models
//! share; the golden values watch it), into `covalid_machine`'s plain data
//! (docs/machine-spec.md). Also the catalogue of the machine's scalars as the file names them,
//! for Eq. 15 and model updating.
//!
//! A field is named where the file has it: `limbs.2.base_joint.axis` when limb 2 gives its
//! own, `limb.base_joint.axis` when the shared table does; a field missing altogether is named
//! as the limb's own, with a word that `[limb]` may hold it for every limb.

use std::collections::BTreeMap;

use covalid_machine::{
    BaseSide, Body, BodyDamping, Carriage, Dampers, Joint, JointKind, Limb, Machine, Material,
    Platform, Rail, Section, Slide, SpringComponent, SpringSet, Station, StationMass,
};
use covalid_model::sensitivity::{JointRef, LimbScalar, LimbSet, Parameter, PlatformScalar};
use nalgebra::Vector3;

use super::{
    ScenarioError,
    ranges::{num, plausible_range},
    raw::{
        Merge, RawBodyDamping, RawCarriage, RawJoint, RawLimb, RawMaterial, RawPlatform, RawRail,
        RawScenario, RawSection, RawStationMass,
    },
};

/// A scalar of the machine as the scenario file names it: the field, its unit and the
/// conversion to the model's SI value, and the model parameter it is.
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    /// The TOML field path, e.g. `limb.platform_joint.translational.short_axis.x_n_per_um`.
    pub path: String,
    /// The unit the file uses for it.
    pub unit: &'static str,
    /// SI units per one of the file's units (1e-3 m per mm, ...).
    pub si_per_unit: f64,
    /// The model parameter (a shared field's covers every limb that takes it).
    pub parameter: Parameter,
    /// Written in the file (a shared or a limb's own value), rather than one limb's copy of a
    /// shared value.
    pub written: bool,
}

/// What the validation of the machine part gives.
#[derive(Debug, Clone)]
pub struct MachineSpec {
    /// The machine, SI units.
    pub machine: Machine,
    /// Its topology, derived from its limbs (`3-RPS`), as the file states it.
    pub topology: String,
    /// Each limb's joint sequence, base to platform (`RPS`), and its actuated joint (`P`).
    pub sequences: Vec<(String, String)>,
    /// Every scalar of the machine, as written and per limb.
    pub fields: Vec<Field>,
}

/// The unit and SI factor a field's key ends in.
pub fn unit_of(path: &str) -> (&'static str, f64) {
    let leaf = path.rsplit('.').next().unwrap_or(path);
    let leaf = leaf.split('[').next().unwrap_or(leaf);
    if leaf.ends_with("_n_per_um") {
        ("N/um", covalid_model::params::N_PER_UM)
    } else if leaf.ends_with("_nm_per_urad") {
        ("N.m/urad", covalid_model::params::NM_PER_URAD)
    } else if leaf.ends_with("_mm4") {
        ("mm^4", 1e-12)
    } else if leaf.ends_with("_mm2") {
        ("mm^2", 1e-6)
    } else if leaf.ends_with("_mm") {
        ("mm", 1e-3)
    } else if leaf.ends_with("_deg") {
        ("deg", std::f64::consts::PI / 180.0)
    } else if leaf.ends_with("_gpa") {
        ("GPa", 1e9)
    } else if leaf.ends_with("_kg_m2") {
        ("kg m^2", 1.0)
    } else if leaf.ends_with("_kg_per_m3") {
        ("kg/m^3", 1.0)
    } else if leaf.ends_with("_kg") {
        ("kg", 1.0)
    } else {
        ("1", 1.0)
    }
}

/// Which table of the document a limb's value comes from: the limb's own, or the shared one
/// as this limb inherits it ([`inherited`]).
struct Namer<'a> {
    /// `[limb]` less what this limb's own tables replace.
    shared: &'a toml::Table,
    /// `[limbs.N]`, if the file has it.
    own: Option<&'a toml::Table>,
    limb: usize,
}

impl Namer<'_> {
    fn has(table: Option<&toml::Value>, path: &str) -> bool {
        let mut at = table;
        for key in path.split('.') {
            at = at.and_then(|v| v.as_table()).and_then(|t| t.get(key));
        }
        at.is_some()
    }
    /// The limb's own table has the key.
    fn own(&self, path: &str) -> bool {
        let own = self.own.map(|t| toml::Value::Table(t.clone()));
        Self::has(own.as_ref(), path)
    }
    /// The shared table, as this limb inherits it, has the key.
    fn shared(&self, path: &str) -> bool {
        let shared = toml::Value::Table(self.shared.clone());
        Self::has(Some(&shared), path)
    }
    /// Where the file has the value (or should): the limb's own field, or the shared one.
    fn is_shared(&self, path: &str) -> bool {
        !self.own(path) && self.shared(path)
    }
    /// The field's name where the file has it (or should).
    fn name(&self, path: &str) -> String {
        if self.is_shared(path) {
            format!("limb.{path}")
        } else {
            format!("limbs.{}.{path}", self.limb)
        }
    }
    /// The field's name for a message: a shared field says which limb it was read for.
    fn name_for_message(&self, path: &str) -> String {
        if self.is_shared(path) {
            format!("limb.{path} (as limb {} inherits it)", self.limb)
        } else {
            format!("limbs.{}.{path}", self.limb)
        }
    }
}

/// The keys of a spring component's absolute dampers.
const DAMPER_KEYS: [&str; 6] = [
    "x_n_s_per_m",
    "y_n_s_per_m",
    "z_n_s_per_m",
    "x_nm_s_per_rad",
    "y_nm_s_per_rad",
    "z_nm_s_per_rad",
];

/// The shared `[limb]` table as limb `own` inherits it. A limb's own table takes the place of
/// the shared one key by key, except where it replaces a table whole (docs/machine-spec.md
/// "Shared values and a limb's own"):
/// - any own table with `inherit = false` replaces the shared table at its place;
/// - a section whose `shape` differs from the shared one's (hollow-box when absent), and a
///   joint whose `type` differs, replace the shared section or joint;
/// - a through joint's `slide`, or a rail's `actuated`, that differs from the shared value
///   drops the shared drive spring along the slide (`translational.z_n_per_um` and its damper):
///   a passive slide has no drive, and an actuated one must give its own;
/// - a spring table in the other form (one component's `x/y/z` keys against named components)
///   replaces the shared one; a spring component that gives one form of damper (per axis, or
///   `damping_ratio` with `damping_at_hz`) drops the other form the shared one gives.
pub(super) fn inherited(shared: &toml::Table, own: Option<&toml::Table>) -> toml::Table {
    let mut out = shared.clone();
    if let Some(own) = own {
        prune(&mut out, own, Level::Limb);
    }
    out
}

/// What a table of `[limb]` is, for [`inherited`]'s rules.
#[derive(Clone, Copy, PartialEq)]
enum Level {
    Limb,
    Section,
    Joint,
    Rail,
    Springs,
    SpringComponent,
    Other,
}

fn is_false(t: &toml::Table, key: &str) -> bool {
    t.get(key).and_then(toml::Value::as_bool) == Some(false)
}

/// A spring table in the single-component form (axis keys directly, not named components).
fn single_component(t: &toml::Table) -> bool {
    t.iter().any(|(k, v)| k != "inherit" && !v.is_table())
}

/// Remove from `shared` what `own` replaces (see [`inherited`]); `level` is what both are.
fn prune(shared: &mut toml::Table, own: &toml::Table, level: Level) {
    match level {
        Level::Section => {
            let shape = |t: &toml::Table| {
                t.get("shape")
                    .and_then(toml::Value::as_str)
                    .unwrap_or("hollow-box")
                    .to_string()
            };
            if own.contains_key("shape") && shape(own) != shape(shared) {
                shared.clear();
                return;
            }
        }
        Level::Joint => {
            let differs = |key: &str| {
                own.get(key)
                    .is_some_and(|v| shared.get(key).is_some_and(|s| s != v))
            };
            if differs("type") {
                shared.clear();
                return;
            }
            if differs("slide") {
                drop_drive_spring(shared);
            }
        }
        Level::Rail => {
            let actuated = |t: &toml::Table| t.get("actuated").and_then(toml::Value::as_bool);
            if actuated(own).is_some() && actuated(own) != actuated(shared).or(Some(true)) {
                drop_drive_spring(shared);
            }
        }
        Level::Springs => {
            if single_component(own) != single_component(shared) && !own.is_empty() {
                shared.clear();
                return;
            }
            if single_component(own) {
                prune_dampers(shared, own);
            }
        }
        Level::SpringComponent => prune_dampers(shared, own),
        Level::Limb | Level::Other => {}
    }
    for (key, own_value) in own {
        let Some(own_table) = own_value.as_table() else {
            continue;
        };
        if is_false(own_table, "inherit") {
            shared.remove(key);
            continue;
        }
        let child = match (level, key.as_str()) {
            (Level::Limb, "section") => Level::Section,
            (Level::Limb, "base_joint" | "platform_joint") => Level::Joint,
            (Level::Limb, "rail") => Level::Rail,
            (Level::Joint | Level::Rail, "translational" | "rotational") => Level::Springs,
            (Level::Springs, _) => Level::SpringComponent,
            _ => Level::Other,
        };
        if let Some(toml::Value::Table(shared_table)) = shared.get_mut(key) {
            prune(shared_table, own_table, child);
            if shared_table.is_empty() {
                shared.remove(key);
            }
        }
    }
}

/// Drop a joint's or rail's drive spring along its slide: `translational.z_n_per_um` with its
/// damper, in the single form or in every named component.
fn drop_drive_spring(joint: &mut toml::Table) {
    let Some(toml::Value::Table(t)) = joint.get_mut("translational") else {
        return;
    };
    let strip = |c: &mut toml::Table| {
        c.remove("z_n_per_um");
        c.remove("z_n_s_per_m");
    };
    if single_component(t) {
        strip(t);
    } else {
        for (_, v) in t.iter_mut() {
            if let Some(c) = v.as_table_mut() {
                strip(c);
            }
        }
    }
}

/// One spring component: the form of damper `own` gives drops the other form of `shared`.
fn prune_dampers(shared: &mut toml::Table, own: &toml::Table) {
    let ratio = |t: &toml::Table| RATIO_KEYS.iter().any(|k| t.contains_key(*k));
    let absolute = |t: &toml::Table| DAMPER_KEYS.iter().any(|k| t.contains_key(*k));
    if absolute(own) {
        for k in RATIO_KEYS {
            shared.remove(k);
        }
    }
    if ratio(own) {
        for k in DAMPER_KEYS {
            shared.remove(k);
        }
    }
}

/// Checks and conversions of one limb's values, naming each field where the file has it.
struct LimbChecker<'a> {
    origin: &'a str,
    namer: Namer<'a>,
    /// The scalars met: (path relative to the limb, the model's scalar).
    scalars: Vec<(String, LimbScalar)>,
}

impl LimbChecker<'_> {
    fn fail(&self, path: &str, value: impl ToString, allowed: &str) -> ScenarioError {
        ScenarioError::Invalid {
            origin: self.origin.to_string(),
            field: self.namer.name_for_message(path),
            value: value.to_string(),
            allowed: allowed.to_string(),
        }
    }

    fn missing(&self, path: &str, what: &str) -> ScenarioError {
        ScenarioError::Invalid {
            origin: self.origin.to_string(),
            field: self.namer.name_for_message(path),
            value: "missing".into(),
            allowed: format!(
                "{what} (in [limbs.{}], or in [limb] for every limb)",
                self.namer.limb
            ),
        }
    }

    fn required<T: Copy>(&self, v: Option<T>, path: &str, what: &str) -> Result<T, ScenarioError> {
        v.ok_or_else(|| self.missing(path, what))
    }

    /// A physical value inside its plausible range (the file's units), converted to SI.
    fn value(&self, path: &str, v: f64, lo_excluded: bool) -> Result<f64, ScenarioError> {
        let field = self.namer.name(path);
        let (_, si) = unit_of(path);
        // An array's component is checked as its key (`inertia_kg_m2[1]` as `inertia_kg_m2`).
        let key = field.split('[').next().unwrap_or(&field);
        let (lo, hi, why) = plausible_range(key).unwrap_or((0.0, 1e12, "a finite number"));
        let ok = v.is_finite() && v <= hi && if lo_excluded { v > lo } else { v >= lo };
        if !ok {
            return Err(self.fail(
                path,
                num(v),
                &format!(
                    "a number {} {} and at most {}: {why}",
                    if lo_excluded {
                        "greater than"
                    } else {
                        "of at least"
                    },
                    num(lo),
                    num(hi)
                ),
            ));
        }
        Ok(v * si)
    }

    /// A coordinate (any sign, within 100 m), mm to m.
    fn coordinate(&self, path: &str, v: Option<f64>) -> Result<f64, ScenarioError> {
        let v = v.unwrap_or(0.0);
        if !(v.is_finite() && v.abs() <= 1e5) {
            return Err(self.fail(
                path,
                num(v),
                "a coordinate within 100 m (1e5 mm) of the origin",
            ));
        }
        Ok(v * 1e-3)
    }

    fn direction(&self, path: &str, v: [f64; 3]) -> Result<Vector3<f64>, ScenarioError> {
        let d = Vector3::from(v);
        // Its length must be a finite number too: components of 1e300 are finite, but their
        // length overflows, and the unit vector the models take of it would be no axis at all.
        let length = d.norm();
        if !(d.iter().all(|x| x.is_finite()) && length.is_finite() && length > 1e-9) {
            return Err(self.fail(
                path,
                format!("{v:?}"),
                "a direction of non-zero, finite length (r, t, z components in the placement \
                 frame)",
            ));
        }
        Ok(d)
    }

    fn scalar(&mut self, path: &str, scalar: LimbScalar) {
        self.scalars.push((path.to_string(), scalar));
    }
}

/// The six components of a joint, as the `free` list names them.
const COMPONENTS: [&str; 6] = ["tx", "ty", "tz", "rx", "ry", "rz"];

/// Springs of one side of a joint (`translational` or `rotational`): a table of
/// `x/y/z_<unit>` keys (one component), or of named components, each such a table (in
/// series). `released[a]`: the type (or the slide) frees axis a, so it may be left out;
/// `free[a]`: the joint's `free` list frees it whatever is written.
#[allow(clippy::too_many_arguments)]
fn springs(
    c: &mut LimbChecker<'_>,
    table: Option<&toml::Table>,
    path: &str,
    unit: &str,
    released: [bool; 3],
    free: [bool; 3],
    joint: JointRef,
    rotational: bool,
) -> Result<SpringSet, ScenarioError> {
    let keys: Vec<String> = ["x", "y", "z"]
        .iter()
        .map(|a| format!("{a}_{unit}"))
        .collect();
    let damper_unit = if rotational {
        "nm_s_per_rad"
    } else {
        "n_s_per_m"
    };
    let mut table = table.cloned().unwrap_or_default();
    strip_inherit(c, &mut table, path)?;
    let table = &table;
    let single = table
        .iter()
        .any(|(k, v)| keys.contains(k) || !v.is_table() || RATIO_KEYS.contains(&k.as_str()));
    let components: Vec<(String, &toml::Table)> = if single || table.is_empty() {
        vec![(String::new(), table)]
    } else {
        let mut out = Vec::new();
        for (name, v) in table {
            match v.as_table() {
                Some(t) => out.push((name.clone(), t)),
                None => {
                    return Err(c.fail(
                        &format!("{path}.{name}"),
                        v,
                        &format!(
                            "{}, or named components in series, each a table of them",
                            keys.join(", ")
                        ),
                    ));
                }
            }
        }
        out
    };
    let mut set = SpringSet::default();
    let components: Vec<(String, toml::Table)> = components
        .into_iter()
        .map(|(name, t)| {
            let mut t = t.clone();
            let at = format!("{path}.{name}");
            strip_inherit(c, &mut t, &at).map(|()| (name, t))
        })
        .collect::<Result<_, _>>()?;
    for (k, (name, t)) in components.iter().enumerate() {
        let at = if name.is_empty() {
            path.to_string()
        } else {
            format!("{path}.{name}")
        };
        let damper_keys: Vec<String> = ["x", "y", "z"]
            .iter()
            .map(|a| format!("{a}_{damper_unit}"))
            .collect();
        if let Some(bad) = t.keys().find(|key| {
            !keys.contains(key) && !damper_keys.contains(key) && !RATIO_KEYS.contains(&key.as_str())
        }) {
            return Err(c.fail(
                &format!("{at}.{bad}"),
                "given",
                &format!(
                    "one of {} (a stiffness per axis, in {unit}), {} (a damper beside it, in \
                     {damper_unit}), or damping_ratio with damping_at_hz",
                    keys.join(", "),
                    damper_keys.join(", ")
                ),
            ));
        }
        let mut stiffness = [None; 3];
        for a in 0..3 {
            let key_path = format!("{at}.{}", keys[a]);
            match t.get(&keys[a]) {
                Some(v) => {
                    let x = v.as_float().or_else(|| v.as_integer().map(|i| i as f64));
                    let Some(x) = x else {
                        return Err(c.fail(&key_path, v, "a number"));
                    };
                    let si = c.value(&key_path, x, true)?;
                    c.scalar(
                        &key_path,
                        LimbScalar::Spring {
                            joint,
                            rotational,
                            component: k as u8,
                            axis: a as u8,
                        },
                    );
                    if !free[a] {
                        stiffness[a] = Some(si);
                    }
                }
                None if released[a] || free[a] => {}
                None => {
                    return Err(c.missing(
                        &key_path,
                        &format!(
                            "a stiffness: this component is held (the joint's type and slide \
                             release only {})",
                            {
                                let r: Vec<&str> = (0..3)
                                    .filter(|&b| released[b])
                                    .map(|b| ["x", "y", "z"][b])
                                    .collect();
                                if r.is_empty() {
                                    "nothing on this side".to_string()
                                } else {
                                    format!("{} here", r.join(", "))
                                }
                            }
                        ),
                    ));
                }
            }
        }
        let damping = dampers(c, t, &at, &damper_keys, &stiffness, free)?;
        set.components.push(SpringComponent {
            name: name.clone(),
            stiffness,
            damping,
        });
    }
    // A released axis given in some components and not in others would free it silently.
    for key in &keys {
        let given = set
            .components
            .iter()
            .zip(&components)
            .filter(|(_, (_, t))| t.contains_key(key))
            .count();
        if given != 0 && given != components.len() {
            return Err(c.fail(
                &format!("{path}.{key}"),
                format!("given in {given} of {} components", components.len()),
                "in every component or in none (a component without it would free the axis)",
            ));
        }
    }
    if set.components.len() == 1 && set.components[0].stiffness.iter().all(Option::is_none) {
        set.components.clear();
    }
    Ok(set)
}

/// Take a spring table's `inherit` key out (it only tells how the table was merged), refusing
/// anything but a boolean.
fn strip_inherit(
    c: &LimbChecker<'_>,
    table: &mut toml::Table,
    path: &str,
) -> Result<(), ScenarioError> {
    match table.remove("inherit") {
        None | Some(toml::Value::Boolean(_)) => Ok(()),
        Some(v) => Err(c.fail(
            &format!("{path}.inherit"),
            v,
            "true or false (false: this table replaces the shared one whole)",
        )),
    }
}

/// The keys of the damping-ratio form of a component's dampers.
const RATIO_KEYS: [&str; 2] = ["damping_ratio", "damping_at_hz"];

/// The dampers beside a component's springs (docs/machine-spec.md §7): absolute per axis
/// (`x_n_s_per_m`, `x_nm_s_per_rad`, SI), or a damping ratio zeta at a frequency f for every
/// stiff axis, kept as the file gives it: each model converts it with its own code (the
/// damper whose loss factor omega c / k is 2 zeta at f), so that a slip in the conversion
/// moves one model only. The forms are exclusive; a damper on a free axis is refused (it would
/// carry no force).
fn dampers(
    c: &LimbChecker<'_>,
    t: &toml::Table,
    at: &str,
    damper_keys: &[String],
    stiffness: &[Option<f64>; 3],
    free: [bool; 3],
) -> Result<Dampers, ScenarioError> {
    let number = |key: &str| -> Result<Option<f64>, ScenarioError> {
        match t.get(key) {
            None => Ok(None),
            Some(v) => v
                .as_float()
                .or_else(|| v.as_integer().map(|i| i as f64))
                .map(Some)
                .ok_or_else(|| c.fail(&format!("{at}.{key}"), v, "a number")),
        }
    };
    let ratio = number("damping_ratio")?;
    let at_hz = number("damping_at_hz")?;
    let absolute: Vec<usize> = (0..3)
        .filter(|&a| t.contains_key(&damper_keys[a]))
        .collect();
    let mut out = [0.0; 3];
    match (ratio, at_hz) {
        (None, None) => {}
        (Some(zeta), Some(f)) => {
            if let Some(&a) = absolute.first() {
                return Err(c.fail(
                    &format!("{at}.{}", damper_keys[a]),
                    "given beside damping_ratio",
                    "one form of damper per component: per axis, or damping_ratio at \
                     damping_at_hz",
                ));
            }
            // Up to critical damping; a joint above it is not a spring with a damper.
            if !(zeta.is_finite() && (0.0..=1.0).contains(&zeta)) {
                return Err(c.fail(
                    &format!("{at}.damping_ratio"),
                    num(zeta),
                    "a damping ratio from 0 to 1 (critical)",
                ));
            }
            // Where machine structures resonate: 0.1 Hz to 100 kHz.
            if !(f.is_finite() && f > 0.1 && f <= 1e5) {
                return Err(c.fail(
                    &format!("{at}.damping_at_hz"),
                    num(f),
                    "a frequency greater than 0.1 Hz and at most 1e5 Hz",
                ));
            }
            return Ok(Dampers::Ratio {
                ratio: zeta,
                at_hz: f,
            });
        }
        (Some(_), None) | (None, Some(_)) => {
            let (given, missing) = if ratio.is_some() {
                ("damping_ratio", "damping_at_hz")
            } else {
                ("damping_at_hz", "damping_ratio")
            };
            return Err(c.fail(
                &format!("{at}.{missing}"),
                "missing",
                &format!("given with {given}: a damping ratio is given at a frequency"),
            ));
        }
    }
    for a in absolute {
        let key = &damper_keys[a];
        let path = format!("{at}.{key}");
        let v = number(key)?.unwrap_or(0.0);
        // Up to 1e9 N.s/m: twice critical for 1000 t on 1e13 N/m (the stiffest spring allowed).
        if !(v.is_finite() && (0.0..=1e9).contains(&v)) {
            return Err(c.fail(
                &path,
                num(v),
                &format!(
                    "a damper from 0 to 1e9 {key_unit}",
                    key_unit = unit_label(key)
                ),
            ));
        }
        // The `free` list frees an axis whatever is written, its damper with it.
        if free[a] {
            continue;
        }
        if stiffness[a].is_none() && v != 0.0 {
            return Err(c.fail(
                &path,
                num(v),
                "0 on a free axis: a damper in series with nothing carries no force",
            ));
        }
        out[a] = v;
    }
    Ok(Dampers::PerAxis(out))
}

fn unit_label(key: &str) -> &'static str {
    if key.ends_with("nm_s_per_rad") {
        "N.m.s/rad"
    } else {
        "N.s/m"
    }
}

/// Whether a spring table gives `key`, directly or in any component.
fn has_axis(table: &toml::Table, key: &str) -> bool {
    table.contains_key(key)
        || table
            .values()
            .any(|v| v.as_table().is_some_and(|t| t.contains_key(key)))
}

fn joint_kind(
    c: &LimbChecker<'_>,
    path: &str,
    v: Option<&String>,
) -> Result<JointKind, ScenarioError> {
    match v.map(String::as_str) {
        Some("R") => Ok(JointKind::R),
        Some("U") => Ok(JointKind::U),
        Some("S") => Ok(JointKind::S),
        Some("fixed") => Ok(JointKind::Fixed),
        Some(other) => Err(c.fail(
            &format!("{path}.type"),
            format!("{other:?}"),
            "\"R\", \"U\", \"S\" or \"fixed\" (a P is a through joint's slide or a rail)",
        )),
        None => Err(c.missing(
            &format!("{path}.type"),
            "the joint's type: \"R\", \"U\", \"S\" or \"fixed\"",
        )),
    }
}

/// Which rotations a joint's type releases.
fn released_rotations(kind: JointKind) -> [bool; 3] {
    match kind {
        JointKind::R => [true, false, false],
        JointKind::U => [true, true, false],
        JointKind::S => [true, true, true],
        JointKind::Fixed => [false, false, false],
    }
}

/// One joint: its type, place, axis, springs, mass, range. `slide`: a through joint's
/// slide (its translational z released when passive); `on_carriage`: the joint rides on a
/// carriage (its centre is the rail point, so no r/t/z).
fn joint(
    c: &mut LimbChecker<'_>,
    raw: Option<&RawJoint>,
    path: &str,
    role: JointRef,
    slide_passive: bool,
    on_carriage: bool,
) -> Result<Joint, ScenarioError> {
    let empty = RawJoint::default();
    let raw = raw.unwrap_or(&empty);
    let kind = joint_kind(c, path, raw.kind.as_ref())?;
    if role == JointRef::Base && kind == JointKind::Fixed {
        return Err(c.fail(
            &format!("{path}.type"),
            "\"fixed\"",
            "\"R\", \"U\" or \"S\": a base joint releases a rotation (a body fixed to the base \
             or its carriage would not be a limb)",
        ));
    }
    // A passive slide is free (docs/machine-spec.md §7): no spring on it.
    if slide_passive
        && raw
            .translational
            .as_ref()
            .is_some_and(|t| has_axis(t, "z_n_per_um"))
    {
        return Err(c.fail(
            &format!("{path}.translational.z_n_per_um"),
            "given",
            "no spring along a passive slide: it is free (slide = \"actuated\" for a drive's stiffness)",
        ));
    }
    let released_r = released_rotations(kind);
    let released_t = [false, false, slide_passive];
    let mut free = [false; 6];
    for name in raw.free.iter().flatten() {
        let Some(k) = COMPONENTS.iter().position(|x| x == name) else {
            return Err(c.fail(
                &format!("{path}.free"),
                format!("{name:?}"),
                "components by name: \"tx\", \"ty\", \"tz\" (translations), \"rx\", \"ry\", \"rz\" (rotations)",
            ));
        };
        let released = if k < 3 {
            released_t[k]
        } else {
            released_r[k - 3]
        };
        if !released {
            return Err(c.fail(
                &format!("{path}.free"),
                format!("{name:?}"),
                &format!(
                    "only components the joint's type releases ({:?} releases {}): freeing a \
                     held one would leave the joint without what its type holds",
                    kind,
                    {
                        let r: Vec<&str> = (0..6)
                            .filter(|&j| {
                                if j < 3 {
                                    released_t[j]
                                } else {
                                    released_r[j - 3]
                                }
                            })
                            .map(|j| COMPONENTS[j])
                            .collect();
                        if r.is_empty() {
                            "nothing".to_string()
                        } else {
                            r.join(", ")
                        }
                    }
                ),
            ));
        }
        free[k] = true;
    }
    let axis = match (kind, raw.axis) {
        (JointKind::R | JointKind::U, Some(a)) => Some(c.direction(&format!("{path}.axis"), a)?),
        (JointKind::R | JointKind::U, None) => {
            return Err(c.missing(
                &format!("{path}.axis"),
                "the joint's axis (R: its axis; U: its first axis), [r, t, z] in the placement frame",
            ));
        }
        (_, Some(a)) => {
            return Err(c.fail(
                &format!("{path}.axis"),
                format!("{a:?}"),
                "only for R and U joints (an S or fixed joint has no axis)",
            ));
        }
        (_, None) => None,
    };
    let point_m = if on_carriage {
        for (key, v) in [("r_mm", raw.r_mm), ("t_mm", raw.t_mm), ("z_mm", raw.z_mm)] {
            if v.is_some() {
                return Err(c.fail(
                    &format!("{path}.{key}"),
                    "given",
                    "not for the joint on a carriage: its centre is the carriage's rail point \
                     (give the rail's r_mm, t_mm, z_mm)",
                ));
            }
        }
        Vector3::zeros()
    } else {
        let mut p = Vector3::zeros();
        for (a, (key, v)) in [("r_mm", raw.r_mm), ("t_mm", raw.t_mm), ("z_mm", raw.z_mm)]
            .into_iter()
            .enumerate()
        {
            let at = format!("{path}.{key}");
            p[a] = c.coordinate(&at, v)?;
            if v.is_some() {
                c.scalar(
                    &at,
                    LimbScalar::JointPoint {
                        joint: role,
                        axis: a as u8,
                    },
                );
            }
        }
        p
    };
    let translational = springs(
        c,
        raw.translational.as_ref(),
        &format!("{path}.translational"),
        "n_per_um",
        released_t,
        [free[0], free[1], free[2]],
        role,
        false,
    )?;
    let rotational = springs(
        c,
        raw.rotational.as_ref(),
        &format!("{path}.rotational"),
        "nm_per_urad",
        released_r,
        [free[3], free[4], free[5]],
        role,
        true,
    )?;
    let mass_kg = match raw.mass_kg {
        Some(m) => {
            let at = format!("{path}.mass_kg");
            let v = c.value(&at, m, false)?;
            c.scalar(&at, LimbScalar::JointMass(role));
            v
        }
        None => 0.0,
    };
    let range_rad = match raw.range_deg {
        Some(r) if r.is_finite() && r > 0.0 && r <= 180.0 => Some(r.to_radians()),
        Some(r) => {
            return Err(c.fail(
                &format!("{path}.range_deg"),
                num(r),
                "an angle in (0, 180] deg",
            ));
        }
        None => None,
    };
    Ok(Joint {
        kind,
        point_m,
        axis,
        translational,
        rotational,
        mass_kg,
        range_rad,
    })
}

fn stroke(
    c: &LimbChecker<'_>,
    path: &str,
    v: Option<[f64; 2]>,
) -> Result<Option<(f64, f64)>, ScenarioError> {
    match v {
        None => Ok(None),
        Some([lo, hi])
            if lo.is_finite() && hi.is_finite() && lo < hi && lo.abs().max(hi.abs()) <= 1e5 =>
        {
            Ok(Some((lo * 1e-3, hi * 1e-3)))
        }
        Some(s) => Err(c.fail(
            path,
            format!("{s:?}"),
            "[low, high] in mm, low < high, within 100 m",
        )),
    }
}

fn section(c: &mut LimbChecker<'_>, raw: Option<&RawSection>) -> Result<Section, ScenarioError> {
    let empty = RawSection::default();
    let s = raw.unwrap_or(&empty);
    let shape = s.shape.as_deref().unwrap_or("hollow-box");
    let allowed: &[&str] = match shape {
        "hollow-box" => &[
            "w1_mm",
            "w2_mm",
            "h1_mm",
            "h2_mm",
            "shear_coefficient_x",
            "shear_coefficient_y",
        ],
        "tube" => &[
            "outer_diameter_mm",
            "inner_diameter_mm",
            "shear_coefficient",
        ],
        "given" => &[
            "area_mm2",
            "ix_mm4",
            "iy_mm4",
            "torsion_mm4",
            "polar_mm4",
            "shear_coefficient_x",
            "shear_coefficient_y",
        ],
        other => {
            return Err(c.fail(
                "section.shape",
                format!("{other:?}"),
                "\"hollow-box\" (the default), \"tube\" or \"given\"",
            ));
        }
    };
    let given = [
        ("w1_mm", s.w1_mm),
        ("w2_mm", s.w2_mm),
        ("h1_mm", s.h1_mm),
        ("h2_mm", s.h2_mm),
        ("outer_diameter_mm", s.outer_diameter_mm),
        ("inner_diameter_mm", s.inner_diameter_mm),
        ("area_mm2", s.area_mm2),
        ("ix_mm4", s.ix_mm4),
        ("iy_mm4", s.iy_mm4),
        ("torsion_mm4", s.torsion_mm4),
        ("polar_mm4", s.polar_mm4),
        ("shear_coefficient_x", s.shear_coefficient_x),
        ("shear_coefficient_y", s.shear_coefficient_y),
        ("shear_coefficient", s.shear_coefficient),
    ];
    if let Some((key, _)) = given
        .iter()
        .find(|(k, v)| v.is_some() && !allowed.contains(k))
    {
        return Err(c.fail(
            &format!("section.{key}"),
            "given",
            &format!(
                "not for shape = \"{shape}\": it takes {}",
                allowed.join(", ")
            ),
        ));
    }
    let kappa = |c: &LimbChecker<'_>, key: &str, v: Option<f64>| match v {
        None => Ok(None),
        Some(x) if x.is_finite() && x > 0.0 && x <= 1.0 => Ok(Some(x)),
        Some(x) => Err(c.fail(
            &format!("section.{key}"),
            num(x),
            "a shear coefficient in (0, 1]",
        )),
    };
    Ok(match shape {
        "hollow-box" => {
            let w1 = c.required(s.w1_mm, "section.w1_mm", "the outer width w1 (along x_i)")?;
            let h1 = c.required(s.h1_mm, "section.h1_mm", "the outer height h1 (along y_i)")?;
            let w1_m = c.value("section.w1_mm", w1, true)?;
            let h1_m = c.value("section.h1_mm", h1, true)?;
            let w2 = c.required(s.w2_mm, "section.w2_mm", "the inner width w2")?;
            let h2 = c.required(s.h2_mm, "section.h2_mm", "the inner height h2")?;
            for (key, inner, outer, what) in [
                ("w2_mm", w2, w1, "width section.w1_mm"),
                ("h2_mm", h2, h1, "height section.h1_mm"),
            ] {
                if !(inner.is_finite() && inner > 0.0 && inner < outer) {
                    return Err(c.fail(
                        &format!("section.{key}"),
                        num(inner),
                        &format!("strictly between 0 and the outer {what} = {outer} (the hollow must lie inside)"),
                    ));
                }
            }
            for (k, key) in [
                "section.w1_mm",
                "section.w2_mm",
                "section.h1_mm",
                "section.h2_mm",
            ]
            .iter()
            .enumerate()
            {
                c.scalar(key, LimbScalar::Section(k as u8));
            }
            Section::HollowBox {
                w1_m,
                w2_m: w2 * 1e-3,
                h1_m,
                h2_m: h2 * 1e-3,
                shear_coefficient_x: kappa(c, "shear_coefficient_x", s.shear_coefficient_x)?,
                shear_coefficient_y: kappa(c, "shear_coefficient_y", s.shear_coefficient_y)?,
            }
        }
        "tube" => {
            let d_o = c.required(
                s.outer_diameter_mm,
                "section.outer_diameter_mm",
                "the tube's outer diameter",
            )?;
            let d_o_m = c.value("section.outer_diameter_mm", d_o, true)?;
            let d_i = s.inner_diameter_mm.unwrap_or(0.0);
            if !(d_i.is_finite() && d_i >= 0.0 && d_i < d_o) {
                return Err(c.fail(
                    "section.inner_diameter_mm",
                    num(d_i),
                    &format!("from 0 (a solid bar) up to (not including) the outer diameter {d_o}"),
                ));
            }
            c.scalar("section.outer_diameter_mm", LimbScalar::Section(0));
            if s.inner_diameter_mm.is_some() {
                c.scalar("section.inner_diameter_mm", LimbScalar::Section(1));
            }
            Section::Tube {
                outer_diameter_m: d_o_m,
                inner_diameter_m: d_i * 1e-3,
                shear_coefficient: kappa(c, "shear_coefficient", s.shear_coefficient)?,
            }
        }
        _ => {
            let mut values = [0.0; 4];
            for (k, (key, v, what)) in [
                ("area_mm2", s.area_mm2, "the area"),
                ("ix_mm4", s.ix_mm4, "the second moment about x_i"),
                ("iy_mm4", s.iy_mm4, "the second moment about y_i"),
                ("torsion_mm4", s.torsion_mm4, "the torsion constant"),
            ]
            .into_iter()
            .enumerate()
            {
                let at = format!("section.{key}");
                values[k] = c.value(&at, c.required(v, &at, what)?, true)?;
                c.scalar(&at, LimbScalar::Section(k as u8));
            }
            let polar = match s.polar_mm4 {
                Some(p) => {
                    c.scalar("section.polar_mm4", LimbScalar::Section(4));
                    Some(c.value("section.polar_mm4", p, true)?)
                }
                None => None,
            };
            let shear = match (
                kappa(c, "shear_coefficient_x", s.shear_coefficient_x)?,
                kappa(c, "shear_coefficient_y", s.shear_coefficient_y)?,
            ) {
                (Some(x), Some(y)) => Some((x, y)),
                (None, None) => None,
                _ => {
                    return Err(c.fail(
                        "section.shear_coefficient_x",
                        "one of the two",
                        "both shear_coefficient_x and shear_coefficient_y, or neither",
                    ));
                }
            };
            Section::Given {
                area_m2: values[0],
                ix_m4: values[1],
                iy_m4: values[2],
                torsion_m4: values[3],
                polar_m4: polar,
                shear_coefficients: shear,
            }
        }
    })
}

/// The body's stiffness-proportional damping (C = beta K of its beam): beta given, or a damping
/// ratio zeta at f, kept as the file gives it (each model converts it: beta = 2 zeta / (2 pi f),
/// the ratio a stiffness-proportional mode at f then has). None (beta 0) if absent.
fn body_damping(
    c: &LimbChecker<'_>,
    raw: Option<&RawBodyDamping>,
) -> Result<BodyDamping, ScenarioError> {
    let none = BodyDamping::StiffnessProportional { beta_s: 0.0 };
    let Some(raw) = raw else { return Ok(none) };
    match (
        raw.stiffness_proportional_s,
        raw.damping_ratio,
        raw.damping_at_hz,
    ) {
        (None, None, None) => Ok(none),
        (Some(beta), None, None) => {
            // 1e-2 s: a ratio of 1 at 32 Hz; beyond it no steel or cast structure.
            if !(beta.is_finite() && (0.0..=1e-2).contains(&beta)) {
                return Err(c.fail(
                    "body_damping.stiffness_proportional_s",
                    num(beta),
                    "a beta from 0 to 0.01 s",
                ));
            }
            Ok(BodyDamping::StiffnessProportional { beta_s: beta })
        }
        (None, Some(zeta), Some(f)) => {
            if !(zeta.is_finite() && (0.0..=1.0).contains(&zeta)) {
                return Err(c.fail(
                    "body_damping.damping_ratio",
                    num(zeta),
                    "a damping ratio from 0 to 1 (critical)",
                ));
            }
            if !(f.is_finite() && f > 0.1 && f <= 1e5) {
                return Err(c.fail(
                    "body_damping.damping_at_hz",
                    num(f),
                    "a frequency greater than 0.1 Hz and at most 1e5 Hz",
                ));
            }
            Ok(BodyDamping::Ratio {
                ratio: zeta,
                at_hz: f,
            })
        }
        _ => Err(c.fail(
            "body_damping",
            "an incomplete or mixed form",
            "stiffness_proportional_s alone, or damping_ratio with damping_at_hz",
        )),
    }
}

fn material(c: &mut LimbChecker<'_>, raw: Option<&RawMaterial>) -> Result<Material, ScenarioError> {
    // Not in the paper: steel when absent (a3-model-spec.md §2).
    let e = raw.and_then(|m| m.youngs_modulus_gpa).unwrap_or(210.0);
    let nu = raw.and_then(|m| m.poisson_ratio).unwrap_or(0.3);
    let rho = raw.and_then(|m| m.density_kg_per_m3).unwrap_or(7850.0);
    if !(nu.is_finite() && nu > -1.0 && nu < 0.5) {
        return Err(c.fail(
            "material.poisson_ratio",
            num(nu),
            "strictly between -1 and 0.5 (an isotropic, stable, compressible solid)",
        ));
    }
    for (key, scalar) in [
        ("material.youngs_modulus_gpa", LimbScalar::YoungsModulus),
        ("material.poisson_ratio", LimbScalar::PoissonRatio),
        ("material.density_kg_per_m3", LimbScalar::Density),
    ] {
        c.scalar(key, scalar);
    }
    Ok(Material {
        youngs_modulus_pa: c.value("material.youngs_modulus_gpa", e, true)?,
        poisson_ratio: nu,
        density_kg_per_m3: c.value("material.density_kg_per_m3", rho, true)?,
    })
}

fn rail(c: &mut LimbChecker<'_>, raw: &RawRail) -> Result<Rail, ScenarioError> {
    let mut origin = Vector3::zeros();
    for (a, (key, v)) in [("r_mm", raw.r_mm), ("t_mm", raw.t_mm), ("z_mm", raw.z_mm)]
        .into_iter()
        .enumerate()
    {
        let at = format!("rail.{key}");
        origin[a] = c.coordinate(&at, v)?;
        if v.is_some() {
            c.scalar(
                &at,
                LimbScalar::JointPoint {
                    joint: JointRef::Rail,
                    axis: a as u8,
                },
            );
        }
    }
    let direction = c.direction(
        "rail.direction",
        c.required(
            raw.direction,
            "rail.direction",
            "the rail's direction [r, t, z]",
        )?,
    )?;
    let x_axis = raw
        .x_axis
        .map(|v| c.direction("rail.x_axis", v))
        .transpose()?;
    let actuated = raw.actuated.unwrap_or(true);
    if !actuated
        && raw
            .translational
            .as_ref()
            .is_some_and(|t| has_axis(t, "z_n_per_um"))
    {
        return Err(c.fail(
            "rail.translational.z_n_per_um",
            "given",
            "no spring along a passive rail: the carriage runs free (actuated = true for a drive's stiffness)",
        ));
    }
    let stroke_m = stroke(c, "rail.stroke_mm", raw.stroke_mm)?;
    let translational = springs(
        c,
        raw.translational.as_ref(),
        "rail.translational",
        "n_per_um",
        [false, false, !actuated],
        [false; 3],
        JointRef::Rail,
        false,
    )?;
    let rotational = springs(
        c,
        raw.rotational.as_ref(),
        "rail.rotational",
        "nm_per_urad",
        [false; 3],
        [false; 3],
        JointRef::Rail,
        true,
    )?;
    Ok(Rail {
        origin_m: origin,
        direction,
        x_axis,
        actuated,
        stroke_m,
        translational,
        rotational,
    })
}

fn carriage(c: &mut LimbChecker<'_>, raw: Option<&RawCarriage>) -> Result<Carriage, ScenarioError> {
    let empty = RawCarriage::default();
    let raw = raw.unwrap_or(&empty);
    let mass = c.required(raw.mass_kg, "carriage.mass_kg", "the carriage's mass")?;
    let mass_kg = c.value("carriage.mass_kg", mass, true)?;
    c.scalar("carriage.mass_kg", LimbScalar::CarriageMass);
    let inertia = c.required(
        raw.inertia_kg_m2,
        "carriage.inertia_kg_m2",
        "the carriage's principal inertia [x, y, z] along the rail frame, kg m^2",
    )?;
    let mut i = Vector3::zeros();
    for a in 0..3 {
        let at = format!("carriage.inertia_kg_m2[{a}]");
        i[a] = c.value(&at, inertia[a], true)?;
        c.scalar(&at, LimbScalar::CarriageInertia(a as u8));
    }
    Ok(Carriage {
        mass_kg,
        inertia_kg_m2: i,
    })
}

/// A limb's named masses. `names`: every station mass name of the machine, sorted, each once
/// (what the model's `station_mass_names` gives of the machine these limbs make), so that a
/// mass's scalar is its name's index there, the same in every limb.
fn station_masses(
    c: &mut LimbChecker<'_>,
    raw: Option<&BTreeMap<String, RawStationMass>>,
    names: &[String],
) -> Result<Vec<StationMass>, ScenarioError> {
    let mut out = Vec::new();
    for (name, m) in raw.into_iter().flatten() {
        let at = |key: &str| format!("masses.{name}.{key}");
        let station = match m.station.as_deref() {
            Some("front") => Station::Front,
            Some("base-joint") => Station::BaseJoint,
            Some("rear") => Station::Rear,
            Some(other) => {
                return Err(c.fail(
                    &at("station"),
                    format!("{other:?}"),
                    "\"front\", \"base-joint\" or \"rear\"",
                ));
            }
            None => {
                return Err(c.missing(
                    &at("station"),
                    "where the mass sits: \"front\", \"base-joint\" or \"rear\"",
                ));
            }
        };
        let mass = c.required(m.mass_kg, &at("mass_kg"), "the mass, kg")?;
        let mass_kg = c.value(&at("mass_kg"), mass, false)?;
        let k = names.binary_search(name).map_err(|_| {
            c.fail(
                &at("mass_kg"),
                "not among the machine's station masses",
                "an internal error: report it",
            )
        })?;
        c.scalar(&at("mass_kg"), LimbScalar::StationMass(k as u8));
        out.push(StationMass {
            name: name.clone(),
            station,
            mass_kg,
        });
    }
    Ok(out)
}

/// One limb, merged and checked. Returns it with the scalars met.
fn limb(
    origin: &str,
    namer: Namer<'_>,
    merged: &RawLimb,
    mass_names: &[String],
) -> Result<(Limb, Vec<(String, LimbScalar)>), ScenarioError> {
    let mut c = LimbChecker {
        origin,
        namer,
        scalars: Vec::new(),
    };
    let angle = c.required(
        merged.angle_deg,
        "angle_deg",
        "the limb's placement angle about the base's z axis, deg",
    )?;
    if !(angle.is_finite() && angle.abs() <= 360.0) {
        return Err(c.fail("angle_deg", num(angle), "an angle from -360 to 360 deg"));
    }
    c.scalar("angle_deg", LimbScalar::Angle);
    let length = c.required(
        merged.length_mm,
        "length_mm",
        "the body's length from its front end to its rear end",
    )?;
    let length_m = c.value("length_mm", length, true)?;
    c.scalar("length_mm", LimbScalar::Length);
    let body = Body {
        length_m,
        section: section(&mut c, merged.section.as_ref())?,
        material: material(&mut c, merged.material.as_ref())?,
        damping: body_damping(&c, merged.body_damping.as_ref())?,
    };
    let base = match &merged.rail {
        None => {
            for (key, given) in [("carriage", merged.carriage.is_some())] {
                if given {
                    return Err(c.fail(key, "given", "only for a limb on a rail ([rail])"));
                }
            }
            let raw = merged.base_joint.as_ref();
            let slide = match raw.and_then(|j| j.slide.as_deref()) {
                Some("actuated") => true,
                Some("passive") => false,
                Some(other) => {
                    return Err(c.fail(
                        "base_joint.slide",
                        format!("{other:?}"),
                        "\"actuated\" (a drive holds the body's slide through the joint) or \"passive\"",
                    ));
                }
                None => {
                    return Err(c.missing(
                        "base_joint.slide",
                        "how the body slides through its base joint: \"actuated\" or \"passive\" (a limb on a carriage gives [rail] instead)",
                    ));
                }
            };
            let joint = joint(&mut c, raw, "base_joint", JointRef::Base, !slide, false)?;
            let stroke_m = stroke(&c, "base_joint.stroke_mm", raw.and_then(|j| j.stroke_mm))?;
            BaseSide::Through {
                joint,
                slide: Slide {
                    actuated: slide,
                    stroke_m,
                },
            }
        }
        Some(r) => {
            if merged
                .base_joint
                .as_ref()
                .is_some_and(|j| j.slide.is_some())
            {
                return Err(c.fail(
                    "base_joint.slide",
                    "given",
                    "not on a rail: the body has a fixed length and its rear end sits on the carriage's joint",
                ));
            }
            if merged
                .base_joint
                .as_ref()
                .is_some_and(|j| j.stroke_mm.is_some())
            {
                return Err(c.fail(
                    "base_joint.stroke_mm",
                    "given",
                    "on a rail the stroke is the rail's (rail.stroke_mm)",
                ));
            }
            let rail = rail(&mut c, r)?;
            let carriage = carriage(&mut c, merged.carriage.as_ref())?;
            let joint = joint(
                &mut c,
                merged.base_joint.as_ref(),
                "base_joint",
                JointRef::Base,
                false,
                true,
            )?;
            BaseSide::Rail {
                rail,
                carriage,
                joint,
            }
        }
    };
    if merged
        .platform_joint
        .as_ref()
        .is_some_and(|j| j.slide.is_some() || j.stroke_mm.is_some())
    {
        return Err(c.fail(
            "platform_joint.slide",
            "given",
            "only the base joint of a through limb slides",
        ));
    }
    let platform_joint = joint(
        &mut c,
        merged.platform_joint.as_ref(),
        "platform_joint",
        JointRef::Platform,
        false,
        false,
    )?;
    let masses = station_masses(&mut c, merged.masses.as_ref(), mass_names)?;
    let scalars = std::mem::take(&mut c.scalars);
    Ok((
        Limb {
            angle_rad: angle.to_radians(),
            base,
            body,
            platform_joint,
            masses,
        },
        scalars,
    ))
}

fn letter(kind: JointKind) -> &'static str {
    match kind {
        JointKind::R => "R",
        JointKind::U => "U",
        JointKind::S => "S",
        JointKind::Fixed => "",
    }
}

/// A limb's joint sequence, base to platform (docs/machine-spec.md §3), and its actuated joint.
pub fn sequence(limb: &Limb) -> (String, String) {
    match &limb.base {
        BaseSide::Through { joint, slide } => (
            format!(
                "{}P{}",
                letter(joint.kind),
                letter(limb.platform_joint.kind)
            ),
            if slide.actuated { "P" } else { "" }.to_string(),
        ),
        BaseSide::Rail { rail, joint, .. } => (
            format!(
                "P{}{}",
                letter(joint.kind),
                letter(limb.platform_joint.kind)
            ),
            if rail.actuated { "P" } else { "" }.to_string(),
        ),
    }
}

/// The topology from the limbs' sequences (§3): `3-RPS` for one kind, `2UPR-SPR` for several.
pub fn topology(sequences: &[String]) -> String {
    let mut runs: Vec<(usize, &str)> = Vec::new();
    for s in sequences {
        match runs.iter_mut().find(|(_, t)| *t == s) {
            Some(run) => run.0 += 1,
            None => runs.push((1, s)),
        }
    }
    if runs.len() == 1 {
        format!("{}-{}", runs[0].0, runs[0].1)
    } else {
        runs.iter()
            .map(|(n, s)| {
                if *n == 1 {
                    s.to_string()
                } else {
                    format!("{n}{s}")
                }
            })
            .collect::<Vec<_>>()
            .join("-")
    }
}

/// The platform's values.
fn platform(origin: &str, p: &RawPlatform) -> Result<(Platform, Vec<Field>), ScenarioError> {
    let fail = |field: &str, value: String, allowed: String| ScenarioError::Invalid {
        origin: origin.to_string(),
        field: field.to_string(),
        value,
        allowed,
    };
    let check = |field: &str, v: f64, positive: bool| -> Result<f64, ScenarioError> {
        let (lo, hi, why) = plausible_range(field).unwrap_or((0.0, 1e6, "a mass or inertia"));
        let ok = v.is_finite() && v <= hi && if positive { v > lo } else { v.abs() <= hi };
        if ok {
            Ok(v)
        } else {
            Err(fail(
                field,
                num(v),
                if positive {
                    format!(
                        "a number greater than {} and at most {}: {why}",
                        num(lo),
                        num(hi)
                    )
                } else {
                    format!("a number of magnitude at most {}: {why}", num(hi))
                },
            ))
        }
    };
    let mut fields = Vec::new();
    let mut field = |path: &str, parameter: PlatformScalar| {
        let (unit, si) = unit_of(path);
        fields.push(Field {
            path: path.to_string(),
            unit,
            si_per_unit: si,
            parameter: Parameter::Platform(parameter),
            written: true,
        });
    };
    field("platform.mass_kg", PlatformScalar::Mass);
    field("platform.ipu0_kg_m2", PlatformScalar::Inertia(0));
    field("platform.ipv0_kg_m2", PlatformScalar::Inertia(1));
    field("platform.ipw0_kg_m2", PlatformScalar::Inertia(2));
    for (k, (key, v)) in [
        ("platform.ipuv_kg_m2", p.ipuv_kg_m2),
        ("platform.ipuw_kg_m2", p.ipuw_kg_m2),
        ("platform.ipvw_kg_m2", p.ipvw_kg_m2),
    ]
    .into_iter()
    .enumerate()
    {
        if v.is_some() {
            field(key, PlatformScalar::InertiaProduct(k as u8));
        }
    }
    if p.centre_of_mass_mm.is_some() {
        for a in 0..3 {
            field(
                &format!("platform.centre_of_mass_mm[{a}]"),
                PlatformScalar::CentreOfMass(a as u8),
            );
        }
    }
    let point = |key: &str, v: Option<[f64; 3]>| -> Result<Vector3<f64>, ScenarioError> {
        let v = v.unwrap_or([0.0; 3]);
        if v.iter().all(|x| x.is_finite() && x.abs() <= 1e5) {
            Ok(Vector3::from(v) * 1e-3)
        } else {
            Err(fail(
                key,
                format!("{v:?}"),
                "[u, v, w] in mm, each within 100 m".into(),
            ))
        }
    };
    let products = Vector3::new(
        check("platform.ipuv_kg_m2", p.ipuv_kg_m2.unwrap_or(0.0), false)?,
        check("platform.ipuw_kg_m2", p.ipuw_kg_m2.unwrap_or(0.0), false)?,
        check("platform.ipvw_kg_m2", p.ipvw_kg_m2.unwrap_or(0.0), false)?,
    );
    let inertia = Vector3::new(
        check("platform.ipu0_kg_m2", p.ipu0_kg_m2, true)?,
        check("platform.ipv0_kg_m2", p.ipv0_kg_m2, true)?,
        check("platform.ipw0_kg_m2", p.ipw0_kg_m2, true)?,
    );
    // The tensor must be positive definite: a CAD's products beyond that are a typo.
    let tensor = nalgebra::Matrix3::new(
        inertia.x, products.x, products.y, products.x, inertia.y, products.z, products.y,
        products.z, inertia.z,
    );
    if tensor.cholesky().is_none() {
        return Err(fail(
            "platform.ipuv_kg_m2",
            format!("{products:?}"),
            "products of inertia that leave the inertia tensor positive definite (with the principal values given)".into(),
        ));
    }
    Ok((
        Platform {
            mass_kg: check("platform.mass_kg", p.mass_kg, true)?,
            centre_of_mass_m: point("platform.centre_of_mass_mm", p.centre_of_mass_mm)?,
            inertia_kg_m2: inertia,
            inertia_products_kg_m2: products,
            tool_point_m: point("platform.tool_point_mm", p.tool_point_mm)?,
        },
        fields,
    ))
}

/// The machine part of `raw` (`doc` is the same file as a TOML table, to name fields).
pub(super) fn machine(
    origin: &str,
    raw: &RawScenario,
    doc: &toml::Table,
) -> Result<MachineSpec, ScenarioError> {
    let fail = |field: &str, value: String, allowed: String| ScenarioError::Invalid {
        origin: origin.to_string(),
        field: field.to_string(),
        value,
        allowed,
    };
    let n = raw.limbs.len();
    if n == 0 || n > 64 {
        return Err(fail(
            "limbs",
            format!("{n} limbs"),
            "[limbs.1], [limbs.2], ...: from 1 to 64 limbs".into(),
        ));
    }
    for key in raw.limbs.keys() {
        let ok = key
            .parse::<usize>()
            .is_ok_and(|k| (1..=n).contains(&k) && key == &k.to_string());
        if !ok {
            return Err(fail(
                &format!("limbs.{key}"),
                "given".into(),
                format!(
                    "limbs numbered 1 to {n} without a gap ([limbs.1] to [limbs.{n}]): there is \
                     no limb {key} to override"
                ),
            ));
        }
    }
    let (platform, mut fields) = platform(origin, &raw.platform)?;
    // Each limb's view of [limb]: what its own tables replace taken out (`inherited`).
    let empty = toml::Table::new();
    let shared_doc = doc
        .get("limb")
        .and_then(toml::Value::as_table)
        .unwrap_or(&empty);
    let own_doc = |number: usize| {
        doc.get("limbs")
            .and_then(toml::Value::as_table)
            .and_then(|l| l.get(&number.to_string()))
            .and_then(toml::Value::as_table)
    };
    let shared_views: Vec<toml::Table> = (1..=n)
        .map(|number| inherited(shared_doc, own_doc(number)))
        .collect();
    let mut merged: Vec<RawLimb> = Vec::with_capacity(n);
    for (k, view) in shared_views.iter().enumerate() {
        // [limb] was read as a RawLimb already; a part of it reads the same way.
        let shared: RawLimb =
            toml::Value::Table(view.clone())
                .try_into()
                .map_err(|e: toml::de::Error| ScenarioError::Parse {
                    origin: origin.to_string(),
                    message: format!("[limb] as limb {} inherits it: {e}", k + 1),
                })?;
        let own = raw.limbs.get(&(k + 1).to_string());
        merged.push(RawLimb::merge(Some(&shared), own).unwrap_or_default());
    }
    let namer = |limb: usize| Namer {
        shared: &shared_views[limb - 1],
        own: own_doc(limb),
        limb,
    };
    // Station masses are parameters by name (LimbScalar::StationMass indexes this list).
    let mut mass_names: Vec<String> = merged
        .iter()
        .flat_map(|l| l.masses.iter().flat_map(|m| m.keys().cloned()))
        .collect();
    mass_names.sort_unstable();
    mass_names.dedup();
    if mass_names.len() > usize::from(u8::MAX) + 1 {
        return Err(fail(
            "limb.masses",
            format!("{} distinct station mass names", mass_names.len()),
            "at most 256 names over the machine's limbs".into(),
        ));
    }
    let mut limbs = Vec::with_capacity(n);
    let mut per_limb_scalars = Vec::with_capacity(n);
    for (k, merged) in merged.iter().enumerate() {
        let number = k + 1;
        let (l, scalars) = limb(origin, namer(number), merged, &mass_names)?;
        limbs.push(l);
        per_limb_scalars.push(scalars);
    }
    // Two limbs on one attachment point would put two bodies through one joint.
    let q = |l: &Limb| covalid_model::kinematics::placement(l.angle_rad);
    let mut seen_base: Vec<(usize, Vector3<f64>)> = Vec::new();
    let mut seen_platform: Vec<(usize, Vector3<f64>)> = Vec::new();
    for (i, l) in limbs.iter().enumerate() {
        let base_point = match &l.base {
            BaseSide::Through { joint, .. } => Some(q(l) * joint.point_m),
            BaseSide::Rail { .. } => None,
        };
        let platform_point = q(l) * l.platform_joint.point_m;
        for (list, point, what) in [
            (&mut seen_base, base_point, "base_joint"),
            (&mut seen_platform, Some(platform_point), "platform_joint"),
        ] {
            let Some(point) = point else { continue };
            if let Some((j, _)) = list.iter().find(|(_, p)| (p - point).norm() < 1e-6) {
                return Err(fail(
                    &format!("limbs.{}.{what}", i + 1),
                    format!("the point of limb {}", j + 1),
                    format!(
                        "a point of its own: limbs {} and {} share one {what} centre (within 1 um)",
                        j + 1,
                        i + 1
                    ),
                ));
            }
            list.push((i, point));
        }
    }
    let sequences: Vec<(String, String)> = limbs.iter().map(sequence).collect();
    let derived = topology(&sequences.iter().map(|s| s.0.clone()).collect::<Vec<_>>());
    if raw.machine.topology.trim() != derived {
        return Err(fail(
            "machine.topology",
            format!("{:?}", raw.machine.topology),
            format!(
                "{derived:?}, what the limbs' joint sequences ({}) make",
                sequences
                    .iter()
                    .map(|s| s.0.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        ));
    }
    // The catalogue: each scalar as written (a shared one covering the limbs that take it)
    // and each limb's own copy.
    let mut shared: BTreeMap<String, (LimbScalar, u64)> = BTreeMap::new();
    for (i, scalars) in per_limb_scalars.iter().enumerate() {
        let nm = namer(i + 1);
        for (path, scalar) in scalars {
            let written = nm.name(path);
            if written.starts_with("limb.") {
                let entry = shared.entry(written.clone()).or_insert((*scalar, 0));
                // One shared field must be one scalar in every limb that takes it (a station
                // mass by its name, a spring component by its place in the shared table).
                if entry.0 != *scalar {
                    return Err(fail(
                        &written,
                        format!(
                            "limb {} reads it as {scalar:?}, another as {:?}",
                            i + 1,
                            entry.0
                        ),
                        "one value for every limb that inherits it: an internal error, report it"
                            .into(),
                    ));
                }
                entry.1 |= 1 << i;
            }
        }
    }
    for (path, (scalar, set)) in &shared {
        let (unit, si) = unit_of(path);
        fields.push(Field {
            path: path.clone(),
            unit,
            si_per_unit: si,
            parameter: Parameter::Limbs {
                limbs: LimbSet(*set),
                scalar: *scalar,
            },
            written: true,
        });
    }
    for (i, scalars) in per_limb_scalars.iter().enumerate() {
        let nm = namer(i + 1);
        for (path, scalar) in scalars {
            let own = format!("limbs.{}.{path}", i + 1);
            let (unit, si) = unit_of(path);
            fields.push(Field {
                written: nm.own(path),
                path: own,
                unit,
                si_per_unit: si,
                parameter: Parameter::Limbs {
                    limbs: LimbSet::one(i),
                    scalar: *scalar,
                },
            });
        }
    }
    Ok(MachineSpec {
        machine: Machine { platform, limbs },
        topology: derived,
        sequences,
        fields,
    })
}
