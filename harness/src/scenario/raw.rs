//! The scenario file as written: serde types mirroring the TOML, every key in the paper's units
//! with the unit in its name. Nothing is checked here but the shape of the file (unknown keys
//! are refused); [`super::validate`] turns this into a model whose invariants hold.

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
    pub geometry: RawGeometry,
    pub section: RawSection,
    #[serde(default)]
    pub material: RawMaterial,
    pub masses: RawMasses,
    pub platform: RawPlatform,
    pub s_joint: RawSJoint,
    pub r_joint: RawRJoint,
    #[serde(default)]
    pub model: RawModel,
    #[serde(default)]
    pub twin: RawTwin,
    #[serde(default)]
    pub validation: RawValidation,
    #[serde(default)]
    pub reach: RawReach,
    /// Poses the scenario is checked at; the home pose (0, 0, h_max) when absent.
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
    /// `work-plane-range`: the plane's height (default `h_max_mm`), its largest tilt (default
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

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawGeometry {
    pub rp_mm: f64,
    pub rb_mm: f64,
    /// The work plane: the height of the platform centre the default pose and maps use.
    pub h_max_mm: f64,
    pub limb_length_mm: f64,
    pub stroke_mm: f64,
    pub theta_max_deg: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSection {
    pub w1_mm: f64,
    pub w2_mm: f64,
    pub h1_mm: f64,
    pub h2_mm: f64,
}

/// Not in the paper: steel by default (spec §2).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawMaterial {
    pub youngs_modulus_gpa: f64,
    pub poisson_ratio: f64,
    pub density_kg_per_m3: f64,
}

impl Default for RawMaterial {
    fn default() -> Self {
        Self {
            youngs_modulus_gpa: 210.0,
            poisson_ratio: 0.3,
            density_kg_per_m3: 7850.0,
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawMasses {
    pub ms_kg: f64,
    pub mr_kg: f64,
    /// Servomotor mass at the rear end: not in the paper, default 0.
    #[serde(default)]
    pub mc_kg: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPlatform {
    pub mass_kg: f64,
    pub ipu0_kg_m2: f64,
    pub ipv0_kg_m2: f64,
    pub ipw0_kg_m2: f64,
}

/// A stiffness per limb-frame axis, N/um.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawAxesNPerUm {
    pub x_n_per_um: f64,
    pub y_n_per_um: f64,
    pub z_n_per_um: f64,
}

/// A rotational stiffness per limb-frame axis, N·m/urad.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawAxesNmPerUrad {
    pub x_nm_per_urad: f64,
    pub y_nm_per_urad: f64,
    pub z_nm_per_urad: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSJoint {
    pub short_axis: RawAxesNPerUm,
    pub long_axis: RawAxesNPerUm,
    pub cross_axis: RawAxesNPerUm,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRJoint {
    /// Option: free about the revolute axis (k_r2x = 0), default false.
    #[serde(default)]
    pub free_about_revolute_axis: bool,
    pub translational: RawAxesNPerUm,
    pub rotational: RawAxesNmPerUrad,
}

/// The element formulation of the limb bodies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum RawBeamTheory {
    #[default]
    EulerBernoulli,
    Timoshenko,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawModel {
    pub elements_per_limb: i64,
    pub beam_theory: RawBeamTheory,
    /// Timoshenko only; default: the share of the area in the walls that carry the shear.
    pub shear_coefficient_x: Option<f64>,
    pub shear_coefficient_y: Option<f64>,
}

impl Default for RawModel {
    fn default() -> Self {
        Self {
            elements_per_limb: 10,
            beam_theory: RawBeamTheory::EulerBernoulli,
            shear_coefficient_x: None,
            shear_coefficient_y: None,
        }
    }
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
    pub solver_sweeps: i64,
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
            solver_sweeps: 2,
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
    /// The scenario field, e.g. `r_joint.rotational.x_nm_per_urad`.
    pub field: String,
    /// Its prior relative standard deviation.
    pub relative_std: f64,
}
