//! The scenario file as written: serde types mirroring the TOML, every key in the paper's units
//! with the unit in its name. Nothing is checked here but the shape of the file (unknown keys
//! are refused, with their line); [`super::validate`] and [`super::machine`] turn this into a
//! model whose invariants hold.
//!
//! A machine's limbs are written once in `[limb]` (the values every limb shares) and per limb
//! in `[limbs.N]` (N = 1, 2, ...: the limb's own values, which take the place of the shared
//! ones key by key). Both are [`RawLimb`], every key optional; [`Merge`] lays a limb's own over
//! the shared, and validation then asks for what is still missing, naming the field as the
//! file would (`limbs.2.base_joint.axis`, or `limb.base_joint.axis` when the shared table
//! should have it).

use std::collections::BTreeMap;

use serde::Deserialize;

/// A whole scenario file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawScenario {
    /// Short name, used in reports and file names.
    pub name: String,
    /// One line or paragraph on what the scenario is.
    #[serde(default)]
    pub description: String,
    pub machine: RawMachine,
    pub platform: RawPlatform,
    pub workspace: RawWorkspace,
    /// The values every limb shares.
    #[serde(default)]
    pub limb: RawLimb,
    /// Each limb's own values, by its number "1", "2", ...
    pub limbs: BTreeMap<String, RawLimb>,
    #[serde(default)]
    pub model: RawModel,
    #[serde(default)]
    pub twin: RawTwin,
    #[serde(default)]
    pub validation: RawValidation,
    #[serde(default)]
    pub reach: RawReach,
    /// Poses the scenario is checked at; the home pose (0, 0, work_plane_z) when absent.
    #[serde(default)]
    pub poses: Vec<RawPose>,
    /// Priors of model updating (`covalid update`).
    #[serde(default)]
    pub updating: RawUpdating,
    /// Reference values the check compares with (analytical and external; the other-code rows
    /// come from `[validation]`, the non-regression rows from `scenarios/golden/`).
    #[serde(default)]
    pub references: Vec<RawReference>,
}

/// What the machine is.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawMachine {
    /// Its topology as the literature names it (`3-RPS`), checked against its limbs.
    pub topology: String,
    /// The commanded coordinates, as the pose keys name them.
    pub commanded: Option<Vec<String>>,
    /// Where the machine's numbers come from.
    #[serde(default)]
    pub source: String,
}

/// The rigid platform.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPlatform {
    pub mass_kg: f64,
    pub ipu0_kg_m2: f64,
    pub ipv0_kg_m2: f64,
    pub ipw0_kg_m2: f64,
    /// Off-diagonal entries of the inertia tensor (with their sign as in the matrix).
    pub ipuv_kg_m2: Option<f64>,
    pub ipuw_kg_m2: Option<f64>,
    pub ipvw_kg_m2: Option<f64>,
    /// The centre of mass from A, platform frame (u, v, w); default A.
    pub centre_of_mass_mm: Option<[f64; 3]>,
    /// The tool point from A, platform frame (u, v, w); default A.
    pub tool_point_mm: Option<[f64; 3]>,
}

/// The workspace: its work plane and height.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawWorkspace {
    /// The work plane: the height of A the default pose and maps use.
    pub work_plane_z_mm: f64,
    /// The largest tilt.
    pub theta_max_deg: f64,
    /// The working stroke (what the reach rules read), if the machine has one.
    pub stroke_mm: Option<f64>,
}

/// A limb's values, shared (`[limb]`) or its own (`[limbs.N]`); every key optional here.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawLimb {
    /// Placement angle about the base's z axis.
    pub angle_deg: Option<f64>,
    /// The body's length, front end (platform joint) to rear end.
    pub length_mm: Option<f64>,
    pub section: Option<RawSection>,
    pub material: Option<RawMaterial>,
    /// The body's stiffness-proportional damping.
    pub body_damping: Option<RawBodyDamping>,
    pub base_joint: Option<RawJoint>,
    pub platform_joint: Option<RawJoint>,
    pub rail: Option<RawRail>,
    pub carriage: Option<RawCarriage>,
    /// Named station masses.
    pub masses: Option<BTreeMap<String, RawStationMass>>,
}

/// A body's stiffness-proportional damping: beta, or a damping ratio at a frequency.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawBodyDamping {
    /// In a limb's own table: `false` replaces the shared table here whole instead of
    /// overriding it key by key (docs/machine-spec.md, "Shared values and a limb's own").
    pub inherit: Option<bool>,
    pub stiffness_proportional_s: Option<f64>,
    pub damping_ratio: Option<f64>,
    pub damping_at_hz: Option<f64>,
}

/// A body's section.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSection {
    /// In a limb's own table: `false` replaces the shared table here whole instead of
    /// overriding it key by key (docs/machine-spec.md, "Shared values and a limb's own").
    pub inherit: Option<bool>,
    /// "hollow-box", "tube" or "given".
    pub shape: Option<String>,
    pub w1_mm: Option<f64>,
    pub w2_mm: Option<f64>,
    pub h1_mm: Option<f64>,
    pub h2_mm: Option<f64>,
    pub outer_diameter_mm: Option<f64>,
    pub inner_diameter_mm: Option<f64>,
    pub area_mm2: Option<f64>,
    pub ix_mm4: Option<f64>,
    pub iy_mm4: Option<f64>,
    pub torsion_mm4: Option<f64>,
    pub polar_mm4: Option<f64>,
    pub shear_coefficient_x: Option<f64>,
    pub shear_coefficient_y: Option<f64>,
    pub shear_coefficient: Option<f64>,
}

/// A body's material.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawMaterial {
    /// In a limb's own table: `false` replaces the shared table here whole instead of
    /// overriding it key by key (docs/machine-spec.md, "Shared values and a limb's own").
    pub inherit: Option<bool>,
    pub youngs_modulus_gpa: Option<f64>,
    pub poisson_ratio: Option<f64>,
    pub density_kg_per_m3: Option<f64>,
}

/// A joint.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawJoint {
    /// In a limb's own table: `false` replaces the shared table here whole instead of
    /// overriding it key by key (docs/machine-spec.md, "Shared values and a limb's own").
    pub inherit: Option<bool>,
    /// "R", "U", "S" or "fixed".
    #[serde(rename = "type")]
    pub kind: Option<String>,
    /// A through joint's slide: "actuated" or "passive".
    pub slide: Option<String>,
    /// Its centre in the placement frame of the side it is fixed to: radial, tangential, up.
    pub r_mm: Option<f64>,
    pub t_mm: Option<f64>,
    pub z_mm: Option<f64>,
    /// R: its axis; U: its first axis (on its mounting side); placement frame (r, t, z).
    pub axis: Option<[f64; 3]>,
    pub mass_kg: Option<f64>,
    /// A through joint's slide stroke: [shortest, longest] d.
    pub stroke_mm: Option<[f64; 2]>,
    /// The largest turn from its home configuration.
    pub range_deg: Option<f64>,
    /// Components made free whatever values are written ("rx", ...).
    pub free: Option<Vec<String>>,
    /// Springs along the limb frame: x/y/z_n_per_um, or named components in series.
    pub translational: Option<toml::Table>,
    /// Springs about the joint's rotation frame: x/y/z_nm_per_urad, or named components.
    pub rotational: Option<toml::Table>,
}

/// A rail limb's rail.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRail {
    /// In a limb's own table: `false` replaces the shared table here whole instead of
    /// overriding it key by key (docs/machine-spec.md, "Shared values and a limb's own").
    pub inherit: Option<bool>,
    /// Its origin (q = 0) in the base placement frame.
    pub r_mm: Option<f64>,
    pub t_mm: Option<f64>,
    pub z_mm: Option<f64>,
    /// Its direction, base placement frame.
    pub direction: Option<[f64; 3]>,
    /// The rail frame's x reference when the base joint has no axis.
    pub x_axis: Option<[f64; 3]>,
    /// A drive holds the carriage (default true).
    pub actuated: Option<bool>,
    /// [lowest, highest] q.
    pub stroke_mm: Option<[f64; 2]>,
    pub translational: Option<toml::Table>,
    pub rotational: Option<toml::Table>,
}

/// A rail limb's carriage.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawCarriage {
    /// In a limb's own table: `false` replaces the shared table here whole instead of
    /// overriding it key by key (docs/machine-spec.md, "Shared values and a limb's own").
    pub inherit: Option<bool>,
    pub mass_kg: Option<f64>,
    /// Principal inertia along the rail frame's x, y, z.
    pub inertia_kg_m2: Option<[f64; 3]>,
}

/// A named lumped mass on a body.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawStationMass {
    /// In a limb's own table: `false` replaces the shared table here whole instead of
    /// overriding it key by key (docs/machine-spec.md, "Shared values and a limb's own").
    pub inherit: Option<bool>,
    /// "front", "base-joint" or "rear".
    pub station: Option<String>,
    pub mass_kg: Option<f64>,
}

/// Lay a limb's own values over the shared ones, key by key.
pub trait Merge: Sized {
    /// `own` where given, `shared` elsewhere.
    fn merge(shared: Option<&Self>, own: Option<&Self>) -> Option<Self>;
}

macro_rules! leaf_merge {
    ($($t:ty),*) => {$(
        impl Merge for $t {
            fn merge(shared: Option<&Self>, own: Option<&Self>) -> Option<Self> {
                own.or(shared).cloned()
            }
        }
    )*};
}
leaf_merge!(f64, bool, String, [f64; 2], [f64; 3], Vec<String>);

impl Merge for toml::Table {
    /// Key by key, tables within tables merged again (a spring component the limb gives
    /// replaces the shared one's keys it names, and keeps the others).
    fn merge(shared: Option<&Self>, own: Option<&Self>) -> Option<Self> {
        match (shared, own) {
            (None, None) => None,
            (Some(s), None) => Some(s.clone()),
            (None, Some(o)) => Some(o.clone()),
            (Some(s), Some(o)) => {
                let mut out = s.clone();
                for (k, v) in o {
                    let merged = match (out.get(k), v) {
                        (Some(toml::Value::Table(a)), toml::Value::Table(b)) => toml::Value::Table(
                            toml::Table::merge(Some(a), Some(b)).unwrap_or_default(),
                        ),
                        _ => v.clone(),
                    };
                    out.insert(k.clone(), merged);
                }
                Some(out)
            }
        }
    }
}

impl<T: Merge + Clone> Merge for BTreeMap<String, T> {
    fn merge(shared: Option<&Self>, own: Option<&Self>) -> Option<Self> {
        if shared.is_none() && own.is_none() {
            return None;
        }
        let mut out = BTreeMap::new();
        let keys: std::collections::BTreeSet<&String> = shared
            .into_iter()
            .flat_map(|m| m.keys())
            .chain(own.into_iter().flat_map(|m| m.keys()))
            .collect();
        for k in keys {
            if let Some(v) = T::merge(shared.and_then(|m| m.get(k)), own.and_then(|m| m.get(k))) {
                out.insert(k.clone(), v);
            }
        }
        Some(out)
    }
}

macro_rules! struct_merge {
    ($t:ty { $($f:ident),* }) => {
        impl Merge for $t {
            fn merge(shared: Option<&Self>, own: Option<&Self>) -> Option<Self> {
                if shared.is_none() && own.is_none() {
                    return None;
                }
                Some(Self {
                    $($f: Merge::merge(
                        shared.and_then(|s| s.$f.as_ref()),
                        own.and_then(|o| o.$f.as_ref()),
                    ),)*
                })
            }
        }
    };
}
struct_merge!(RawLimb {
    angle_deg,
    length_mm,
    section,
    material,
    body_damping,
    base_joint,
    platform_joint,
    rail,
    carriage,
    masses
});
struct_merge!(RawSection {
    inherit,
    shape,
    w1_mm,
    w2_mm,
    h1_mm,
    h2_mm,
    outer_diameter_mm,
    inner_diameter_mm,
    area_mm2,
    ix_mm4,
    iy_mm4,
    torsion_mm4,
    polar_mm4,
    shear_coefficient_x,
    shear_coefficient_y,
    shear_coefficient
});
struct_merge!(RawBodyDamping {
    inherit,
    stiffness_proportional_s,
    damping_ratio,
    damping_at_hz
});
struct_merge!(RawMaterial {
    inherit,
    youngs_modulus_gpa,
    poisson_ratio,
    density_kg_per_m3
});
struct_merge!(RawJoint {
    inherit,
    kind,
    slide,
    r_mm,
    t_mm,
    z_mm,
    axis,
    mass_kg,
    stroke_mm,
    range_deg,
    free,
    translational,
    rotational
});
struct_merge!(RawRail {
    inherit,
    r_mm,
    t_mm,
    z_mm,
    direction,
    x_axis,
    actuated,
    stroke_mm,
    translational,
    rotational
});
struct_merge!(RawCarriage {
    inherit,
    mass_kg,
    inertia_kg_m2
});
struct_merge!(RawStationMass {
    inherit,
    station,
    mass_kg
});

/// The element formulation of the limb bodies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum RawBeamTheory {
    #[default]
    EulerBernoulli,
    Timoshenko,
}

/// The FE model's discretisation; the shear coefficients are the sections' now.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawModel {
    pub elements_per_limb: i64,
    pub beam_theory: RawBeamTheory,
}

impl Default for RawModel {
    fn default() -> Self {
        Self {
            elements_per_limb: 10,
            beam_theory: RawBeamTheory::EulerBernoulli,
        }
    }
}

/// What kind of reference a `[[references]]` entry is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RawReferenceType {
    Analytical,
    External,
    OtherCode,
    NonRegression,
}

/// The quantity a reference gives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RawQuantity {
    /// One mode's frequency at a pose.
    Frequency,
    /// One mode's lowest and highest frequency over the work plane.
    WorkPlaneRange,
}

/// A closed form the harness evaluates from the scenario's parameters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RawClosedForm {
    /// The rigid platform translating along z on the three S joints, limbs held: at home.
    PlatformAxialOnSJoints,
    /// The rigid platform turning about its normal on the three S joints, limbs held: at home.
    PlatformTwistOnSJoints,
    /// Rigid limbs, carriages and platform on the joint springs: at home, any machine whose
    /// home pose has no parasitic motion.
    RigidLimbsOnJointSprings,
}

/// A platform motion a mode must be dominated by.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RawMotion {
    X,
    Y,
    Z,
    U,
    V,
    W,
}

/// A reference value: one number, or a range [low, high].
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum RawValue {
    One(f64),
    Range(Vec<f64>),
}

/// One `[[references]]` entry.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawReference {
    #[serde(rename = "type")]
    pub kind: RawReferenceType,
    pub quantity: RawQuantity,
    /// The FE mode, 1-based.
    pub mode: i64,
    /// `frequency`: the pose; default the scenario's first pose.
    pub pose: Option<RawPose>,
    /// `work-plane-range`: the plane's height (default `workspace.work_plane_z_mm`), its largest tilt (default
    /// `theta_max_deg`) and the points per side of its grid (default 41).
    pub z_mm: Option<f64>,
    pub theta_max_deg: Option<f64>,
    pub grid: Option<i64>,
    /// `external`: the published value, Hz (a number, or [low, high] for a range).
    pub value_hz: Option<RawValue>,
    /// `analytical`: the closed form.
    pub closed_form: Option<RawClosedForm>,
    /// Optional: the mode must be dominated by this platform motion (x, y, z: translations of
    /// A; u, v, w: rotations about the platform's axes), so a reordering cannot go unseen.
    pub platform_motion: Option<RawMotion>,
    /// The tolerance, percent, and why.
    pub tolerance_pct: f64,
    pub tolerance_reason: String,
    /// Where the reference comes from.
    pub source: String,
    /// A known deviation: shown with this reason, never failing the check.
    pub known_deviation: Option<String>,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPose {
    pub psi_deg: f64,
    pub theta_deg: f64,
    pub z_mm: f64,
}

/// The rapier twin. Absent timing fields are derived from the model at run time.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawTwin {
    pub segments_per_limb: i64,
    pub dt_s: Option<f64>,
    pub substeps: i64,
    /// Absent: derived (see `verification::pose::validate_pose`).
    pub solver_sweeps: Option<i64>,
    pub duration_s: Option<f64>,
    pub sample_rate_hz: Option<f64>,
    pub damping_ratio: f64,
    pub impulse_speed_m_per_s: f64,
}

impl Default for RawTwin {
    fn default() -> Self {
        Self {
            segments_per_limb: 10,
            dt_s: None,
            substeps: 32,
            solver_sweeps: None,
            duration_s: None,
            sample_rate_hz: None,
            damping_ratio: 0.0,
            impulse_speed_m_per_s: 1e-4,
        }
    }
}

/// Agreement tolerances of the verdict.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawValidation {
    pub modes: i64,
    /// Run the rapier twin's impulse test (false: the twin's modes only).
    pub time_domain: bool,
    pub eigen_vs_fe_pct: f64,
    pub fft_vs_eigen_pct: f64,
    pub esprit_vs_eigen_pct: f64,
    pub plscf_vs_eigen_pct: f64,
    /// An absolute damping-ratio difference (not a percent).
    pub plscf_damping_abs: f64,
    pub mac_min: f64,
}

impl Default for RawValidation {
    fn default() -> Self {
        Self {
            modes: 6,
            time_domain: true,
            eigen_vs_fe_pct: 0.01,
            fft_vs_eigen_pct: 0.06,
            esprit_vs_eigen_pct: 0.06,
            // The reasons for these two defaults: `verification::identified`'s
            // DEFAULT_PLSCF_VS_EIGEN_PCT and DEFAULT_PLSCF_DAMPING_ABS.
            plscf_vs_eigen_pct: crate::verification::identified::DEFAULT_PLSCF_VS_EIGEN_PCT,
            plscf_damping_abs: crate::verification::identified::DEFAULT_PLSCF_DAMPING_ABS,
            mac_min: 0.999,
        }
    }
}

/// Where the limbs' working stroke lies along d_i (`covalid_model::reach::StrokeRule`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RawStrokeRule {
    WorkspaceHeight,
    TopAtWorkPlane,
    CentredAtHome,
}

/// Reachability marks on maps: the stroke rule and the bodies of the interference check.
/// An absent key takes its value from `covalid_model::reach::ReachRules::prototype()`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawReach {
    pub stroke_rule: Option<RawStrokeRule>,
    pub s_joint_clearance_mm: Option<f64>,
    pub r_joint_clearance_mm: Option<f64>,
    pub platform_thickness_mm: Option<f64>,
    pub base_thickness_mm: Option<f64>,
    pub min_gap_mm: Option<f64>,
    /// The closure's condition number above which a pose is marked as near a singularity.
    pub max_condition: Option<f64>,
}

/// Model updating's priors: every parameter's median is the scenario's value, its relative
/// standard deviation `prior_relative_std`, or the one `[[updating.prior]]` gives it.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawUpdating {
    pub prior_relative_std: f64,
    pub prior: Vec<RawPrior>,
}

impl Default for RawUpdating {
    fn default() -> Self {
        Self {
            prior_relative_std: 0.3,
            prior: Vec::new(),
        }
    }
}

/// One parameter's own prior spread.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPrior {
    /// The scenario field, e.g. `limb.base_joint.rotational.x_nm_per_urad`.
    pub field: String,
    /// Its prior relative standard deviation.
    pub relative_std: f64,
}
