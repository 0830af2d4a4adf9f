//! Step two of scenario parsing: every value checked, with the field, the value and the allowed
//! range in the message; then converted to SI units for the model.

use covalid_model::{
    A3Params, BeamTheory, Geometry, LumpedMasses, Material, MeshParams, ModelError, PlatformParams,
    Pose, RJointParams, SJointParams, SectionDims, inverse_position,
    reach::{ReachRules, StrokeRule},
};
use nalgebra::Vector3;

use super::{
    ClosedForm, Quantity, Reference, ReferenceKind, Scenario, ScenarioError, Source, TwinSpec,
    raw::{
        RawAxesNPerUm, RawBeamTheory, RawClosedForm, RawMotion, RawQuantity, RawReach,
        RawReference, RawReferenceType, RawScenario, RawStrokeRule, RawValue,
    },
};

/// The most elements per limb a scenario may ask for. The dense eigen-solution grows as
/// (18 n + 24)^3: n = 200 is already 3624 DOFs, about 20 s and 200 MB here.
pub const MAX_ELEMENTS_PER_LIMB: i64 = 200;

/// The most rigid segments per limb the twin may be asked for (see the refusal's message).
pub const MAX_TWIN_SEGMENTS: i64 = 20;

/// A pose in scenario units.
#[derive(
    Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
pub struct PoseSpec {
    /// Precession psi, degrees.
    pub psi_deg: f64,
    /// Nutation (tilt) theta, degrees.
    pub theta_deg: f64,
    /// Height of the platform centre, mm.
    pub z_mm: f64,
}

/// Plausible ranges of the scenario's physical values, in the file's units: (field pattern, low
/// (excluded), high (included), why). A value outside is refused before any work, so that no
/// number the model cannot survive (1e300 GPa, a limb of a light year) reaches it. A pattern
/// ending in `*` covers every field with that prefix.
pub const PLAUSIBLE: &[(&str, f64, f64, &str)] = &[
    ("geometry.rp_mm", 0.0, 1e5, "a mechanism up to 100 m across"),
    ("geometry.rb_mm", 0.0, 1e5, "a mechanism up to 100 m across"),
    (
        "geometry.h_max_mm",
        0.0,
        1e5,
        "a mechanism up to 100 m tall",
    ),
    (
        "geometry.limb_length_mm",
        0.0,
        1e5,
        "a limb up to 100 m long",
    ),
    ("geometry.stroke_mm", 0.0, 1e5, "a stroke up to 100 m"),
    ("section.w1_mm", 0.0, 1e4, "a limb section up to 10 m wide"),
    ("section.h1_mm", 0.0, 1e4, "a limb section up to 10 m high"),
    (
        "material.youngs_modulus_gpa",
        0.01,
        2000.0,
        "from soft polymers (0.01 GPa) to beyond the stiffest solids (diamond, 1220 GPa)",
    ),
    (
        "material.density_kg_per_m3",
        10.0,
        30000.0,
        "from foams (10 kg/m^3) to beyond the densest metals (osmium, 22590 kg/m^3)",
    ),
    ("masses.ms_kg", 0.0, 1e6, "a joint of up to 1000 t"),
    ("masses.mr_kg", 0.0, 1e6, "a joint of up to 1000 t"),
    ("platform.mass_kg", 0.0, 1e6, "a platform of up to 1000 t"),
    (
        "platform.ip*",
        0.0,
        1e6,
        "a principal inertia up to 1e6 kg m^2 (1000 t at 30 m)",
    ),
    (
        "s_joint.*",
        1e-6,
        1e7,
        "a joint spring from 1 N/m to 1e13 N/m (1e-6 to 1e7 N/um)",
    ),
    (
        "r_joint.translational.*",
        1e-6,
        1e7,
        "a joint spring from 1 N/m to 1e13 N/m (1e-6 to 1e7 N/um)",
    ),
    (
        "r_joint.rotational.*",
        1e-9,
        1e6,
        "a rotational spring from 1e-3 to 1e12 N.m/rad (1e-9 to 1e6 N.m/urad)",
    ),
    ("twin.dt_s", 0.0, 1.0, "a time step under a second"),
    (
        "twin.duration_s",
        0.0,
        60.0,
        "up to a minute of simulated time (the default is 20 periods of the first mode)",
    ),
    ("twin.sample_rate_hz", 0.0, 1e7, "up to 10 MHz"),
    (
        "twin.impulse_speed_m_per_s",
        0.0,
        0.01,
        "up to 10 mm/s: the twin must stay linear (1e-4 m/s moves the platform about 0.2 um)",
    ),
];

/// A number as messages show it: plain between 1e-3 and 1e6, in exponent form beyond (so that
/// 1e300 does not print three hundred digits).
pub fn num(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-3..1e6).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// The plausible range of `field`, if it has one.
pub fn plausible_range(field: &str) -> Option<(f64, f64, &'static str)> {
    PLAUSIBLE.iter().find_map(|&(pattern, lo, hi, why)| {
        let hit = match pattern.strip_suffix('*') {
            Some(prefix) => field.starts_with(prefix),
            None => field == pattern,
        };
        hit.then_some((lo, hi, why))
    })
}

struct Checker<'a> {
    origin: &'a str,
}

impl Checker<'_> {
    fn fail(&self, field: &str, value: impl ToString, allowed: &str) -> ScenarioError {
        ScenarioError::Invalid {
            origin: self.origin.to_string(),
            field: field.to_string(),
            value: value.to_string(),
            allowed: allowed.to_string(),
        }
    }

    fn positive(&self, field: &str, v: f64) -> Result<f64, ScenarioError> {
        if let Some((lo, hi, why)) = plausible_range(field) {
            return if v.is_finite() && v > lo && v <= hi {
                Ok(v)
            } else {
                Err(self.fail(
                    field,
                    num(v),
                    &format!(
                        "a number greater than {} and at most {}: {why}",
                        num(lo),
                        num(hi)
                    ),
                ))
            };
        }
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(self.fail(field, num(v), "a finite number > 0"))
        }
    }

    fn non_negative(&self, field: &str, v: f64) -> Result<f64, ScenarioError> {
        if v.is_finite() && v >= 0.0 {
            Ok(v)
        } else {
            Err(self.fail(field, v, "a finite number >= 0"))
        }
    }

    fn mass_or_zero(&self, field: &str, v: f64) -> Result<f64, ScenarioError> {
        if v.is_finite() && (0.0..=1e6).contains(&v) {
            Ok(v)
        } else {
            Err(self.fail(field, v, "a number from 0 to 1e6: a mass of up to 1000 t"))
        }
    }

    fn within(
        &self,
        field: &str,
        v: f64,
        lo: f64,
        hi: f64,
        allowed: &str,
    ) -> Result<f64, ScenarioError> {
        if v.is_finite() && v > lo && v < hi {
            Ok(v)
        } else {
            Err(self.fail(field, v, allowed))
        }
    }

    fn axes(&self, field: &str, a: &RawAxesNPerUm) -> Result<Vector3<f64>, ScenarioError> {
        Ok(Vector3::new(
            self.positive(&format!("{field}.x_n_per_um"), a.x_n_per_um)?,
            self.positive(&format!("{field}.y_n_per_um"), a.y_n_per_um)?,
            self.positive(&format!("{field}.z_n_per_um"), a.z_n_per_um)?,
        ) * covalid_model::params::N_PER_UM)
    }
}

pub(super) fn validate(
    raw: RawScenario,
    text: String,
    source: Source,
) -> Result<Scenario, ScenarioError> {
    let origin = source.to_string();
    let c = Checker { origin: &origin };
    if raw.name.trim().is_empty()
        || !raw
            .name
            .chars()
            .all(|ch| ch.is_ascii_alphanumeric() || "-_.".contains(ch))
    {
        return Err(c.fail(
            "name",
            format!("{:?}", raw.name),
            "a non-empty name of letters, digits, '-', '_' and '.' (it names output files)",
        ));
    }
    let mm = 1e-3;
    let g = &raw.geometry;
    let geometry = Geometry {
        rp_m: c.positive("geometry.rp_mm", g.rp_mm)? * mm,
        rb_m: c.positive("geometry.rb_mm", g.rb_mm)? * mm,
        limb_length_m: c.positive("geometry.limb_length_mm", g.limb_length_mm)? * mm,
    };
    let h_max_m = c.positive("geometry.h_max_mm", g.h_max_mm)? * mm;
    let stroke_m = c.positive("geometry.stroke_mm", g.stroke_mm)? * mm;
    let theta_max_deg = c.within(
        "geometry.theta_max_deg",
        g.theta_max_deg,
        0.0,
        90.0,
        "strictly between 0 and 90",
    )?;

    let s = &raw.section;
    let w1 = c.positive("section.w1_mm", s.w1_mm)?;
    let h1 = c.positive("section.h1_mm", s.h1_mm)?;
    let w2 = c.within("section.w2_mm", s.w2_mm, 0.0, w1, &format!(
        "strictly between 0 and the outer width section.w1_mm = {w1} (the hollow must lie inside)"
    ))?;
    let h2 = c.within("section.h2_mm", s.h2_mm, 0.0, h1, &format!(
        "strictly between 0 and the outer height section.h1_mm = {h1} (the hollow must lie inside)"
    ))?;
    let section = SectionDims {
        w1_m: w1 * mm,
        w2_m: w2 * mm,
        h1_m: h1 * mm,
        h2_m: h2 * mm,
    };

    let m = &raw.material;
    let material = Material {
        youngs_modulus_pa: c.positive("material.youngs_modulus_gpa", m.youngs_modulus_gpa)? * 1e9,
        poisson_ratio: c.within(
            "material.poisson_ratio",
            m.poisson_ratio,
            -1.0,
            0.5,
            "strictly between -1 and 0.5 (an isotropic, stable, compressible solid)",
        )?,
        density_kg_per_m3: c.positive("material.density_kg_per_m3", m.density_kg_per_m3)?,
    };

    let masses = LumpedMasses {
        ms_kg: c.positive("masses.ms_kg", raw.masses.ms_kg)?,
        mr_kg: c.positive("masses.mr_kg", raw.masses.mr_kg)?,
        mc_kg: c.mass_or_zero("masses.mc_kg", raw.masses.mc_kg)?,
    };
    let p = &raw.platform;
    let platform = PlatformParams {
        mass_kg: c.positive("platform.mass_kg", p.mass_kg)?,
        inertia_kg_m2: Vector3::new(
            c.positive("platform.ipu0_kg_m2", p.ipu0_kg_m2)?,
            c.positive("platform.ipv0_kg_m2", p.ipv0_kg_m2)?,
            c.positive("platform.ipw0_kg_m2", p.ipw0_kg_m2)?,
        ),
    };
    let s_joint = SJointParams {
        short_axis_n_per_m: c.axes("s_joint.short_axis", &raw.s_joint.short_axis)?,
        long_axis_n_per_m: c.axes("s_joint.long_axis", &raw.s_joint.long_axis)?,
        cross_axis_n_per_m: c.axes("s_joint.cross_axis", &raw.s_joint.cross_axis)?,
    };
    let r = &raw.r_joint;
    let rot = &r.rotational;
    let r_joint = RJointParams {
        translational_n_per_m: c.axes("r_joint.translational", &r.translational)?,
        rotational_nm_per_rad: Vector3::new(
            c.positive("r_joint.rotational.x_nm_per_urad", rot.x_nm_per_urad)?,
            c.positive("r_joint.rotational.y_nm_per_urad", rot.y_nm_per_urad)?,
            c.positive("r_joint.rotational.z_nm_per_urad", rot.z_nm_per_urad)?,
        ) * covalid_model::params::NM_PER_URAD,
        free_about_revolute_axis: r.free_about_revolute_axis,
    };

    let model = &raw.model;
    if !(2..=MAX_ELEMENTS_PER_LIMB).contains(&model.elements_per_limb) {
        return Err(c.fail(
            "model.elements_per_limb",
            model.elements_per_limb,
            &format!("a whole number from 2 to {MAX_ELEMENTS_PER_LIMB}"),
        ));
    }
    let beam_theory = match model.beam_theory {
        RawBeamTheory::EulerBernoulli => {
            for (field, v) in [
                ("model.shear_coefficient_x", model.shear_coefficient_x),
                ("model.shear_coefficient_y", model.shear_coefficient_y),
            ] {
                if let Some(v) = v {
                    return Err(c.fail(field, v, "only with model.beam_theory = \"timoshenko\""));
                }
            }
            BeamTheory::EulerBernoulli
        }
        RawBeamTheory::Timoshenko => {
            // An absent coefficient stays absent: each model applies the spec's default
            // itself (the twin with its own code), so the default rule is under the gate.
            let kappa = |field: &str, v: Option<f64>| match v {
                None => Ok(None),
                Some(v) if v.is_finite() && v > 0.0 && v <= 1.0 => Ok(Some(v)),
                Some(v) => Err(c.fail(field, v, "a number in (0, 1]")),
            };
            BeamTheory::Timoshenko {
                shear_coefficient_x: kappa("model.shear_coefficient_x", model.shear_coefficient_x)?,
                shear_coefficient_y: kappa("model.shear_coefficient_y", model.shear_coefficient_y)?,
            }
        }
    };
    let mesh = MeshParams {
        elements_per_limb: model.elements_per_limb as usize,
        beam_theory,
    };
    let params = A3Params {
        geometry,
        section,
        material,
        masses,
        platform,
        s_joint,
        r_joint,
        mesh,
    };

    let mut poses = Vec::with_capacity(raw.poses.len().max(1));
    for (i, rp) in raw.poses.iter().enumerate() {
        let pose = PoseSpec {
            psi_deg: rp.psi_deg,
            theta_deg: rp.theta_deg,
            z_mm: rp.z_mm,
        };
        poses.push(check_pose(&params, pose, &origin, &format!("poses[{i}]"))?);
    }
    if poses.is_empty() {
        let home = PoseSpec {
            psi_deg: 0.0,
            theta_deg: 0.0,
            z_mm: h_max_m * 1e3,
        };
        poses.push(check_pose(
            &params,
            home,
            &origin,
            "geometry.h_max_mm (the home pose)",
        )?);
    }
    let t = &raw.twin;
    if !(2..=MAX_TWIN_SEGMENTS).contains(&t.segments_per_limb) {
        return Err(c.fail(
            "twin.segments_per_limb",
            t.segments_per_limb,
            &format!(
                "a whole number from 2 to {MAX_TWIN_SEGMENTS}: the linear twin also runs at 4 \
                 times as many segments, whose dense eigen-solution grows as (12 N)^3 (N = 20: \
                 about 1000 DOFs, several seconds a pose)"
            ),
        ));
    }
    for (field, v) in [
        ("twin.substeps", t.substeps),
        ("twin.solver_sweeps", t.solver_sweeps),
    ] {
        if !(1..=256).contains(&v) {
            return Err(c.fail(field, v, "a whole number from 1 to 256"));
        }
    }
    let optional_positive = |field: &str, v: Option<f64>| match v {
        Some(x) => c.positive(field, x).map(Some),
        None => Ok(None),
    };
    let twin = TwinSpec {
        segments_per_limb: t.segments_per_limb as usize,
        dt_s: optional_positive("twin.dt_s", t.dt_s)?,
        substeps: t.substeps as usize,
        solver_sweeps: t.solver_sweeps as usize,
        duration_s: optional_positive("twin.duration_s", t.duration_s)?,
        sample_rate_hz: optional_positive("twin.sample_rate_hz", t.sample_rate_hz)?,
        damping_ratio: if t.damping_ratio.is_finite() && (0.0..0.2).contains(&t.damping_ratio) {
            t.damping_ratio
        } else {
            return Err(c.fail(
                "twin.damping_ratio",
                t.damping_ratio,
                "from 0 up to 0.2 (light damping)",
            ));
        },
        impulse_speed_m_per_s: c.positive("twin.impulse_speed_m_per_s", t.impulse_speed_m_per_s)?,
    };
    let v = &raw.validation;
    let dofs = 18 * mesh.elements_per_limb as i64 + 24;
    if !(1..=dofs.min(24)).contains(&v.modes) {
        return Err(c.fail(
            "validation.modes",
            v.modes,
            &format!("a whole number from 1 to {}", dofs.min(24)),
        ));
    }
    let tolerances = crate::compare::Tolerances {
        modes: v.modes as usize,
        eigen_vs_fe_pct: c.positive("validation.eigen_vs_fe_pct", v.eigen_vs_fe_pct)?,
        fft_vs_eigen_pct: c.positive("validation.fft_vs_eigen_pct", v.fft_vs_eigen_pct)?,
        esprit_vs_eigen_pct: c.positive("validation.esprit_vs_eigen_pct", v.esprit_vs_eigen_pct)?,
        mac_min: c.within(
            "validation.mac_min",
            v.mac_min,
            0.0,
            1.0,
            "strictly between 0 and 1",
        )?,
    };
    let reach = reach_rules(&c, &raw.reach, g.limb_length_mm)?;
    let references = raw
        .references
        .iter()
        .enumerate()
        .map(|(i, r)| reference(&c, r, i, &params, poses[0], (h_max_m * 1e3, theta_max_deg)))
        .collect::<Result<Vec<_>, _>>()?;
    let u = &raw.updating;
    let spread = |field: &str, r: f64| {
        if r.is_finite() && r > 0.0 && r <= 10.0 {
            Ok(r)
        } else {
            Err(c.fail(
                field,
                num(r),
                "a relative standard deviation greater than 0 and at most 10 (a prior spread \
                 of up to a factor of 11)",
            ))
        }
    };
    let mut priors = Vec::with_capacity(u.prior.len());
    for (i, p) in u.prior.iter().enumerate() {
        let at = format!("updating.prior[{i}]");
        let parameter =
            crate::fields::select(std::slice::from_ref(&p.field), &format!("{at}.field")).map_err(
                |e| ScenarioError::Invalid {
                    origin: origin.clone(),
                    field: format!("{at}.field"),
                    value: format!("{:?}", p.field),
                    allowed: e,
                },
            )?[0];
        if priors.iter().any(|(q, _)| *q == parameter) {
            return Err(c.fail(
                &format!("{at}.field"),
                format!("{:?}", p.field),
                "each field once",
            ));
        }
        priors.push((
            parameter,
            spread(&format!("{at}.relative_std"), p.relative_std)?,
        ));
    }
    let updating = super::UpdatingSpec {
        prior_relative_std: spread("updating.prior_relative_std", u.prior_relative_std)?,
        priors,
    };
    Ok(Scenario {
        twin,
        tolerances,
        time_domain: v.time_domain,
        references,
        updating,
        reach,
        name: raw.name,
        description: raw.description,
        source,
        text,
        params,
        h_max_m,
        stroke_m,
        theta_max_rad: theta_max_deg.to_radians(),
        poses,
    })
}

/// The points per side of a work-plane range's grid when the reference does not say.
pub const DEFAULT_RANGE_GRID: usize = 41;

/// One `[[references]]` entry checked: its type and quantity consistent, its pose reachable,
/// its numbers in range.
fn reference(
    c: &Checker<'_>,
    r: &RawReference,
    i: usize,
    params: &A3Params,
    first_pose: PoseSpec,
    (h_max_mm, theta_max_deg): (f64, f64),
) -> Result<Reference, ScenarioError> {
    let at = |key: &str| format!("references[{i}].{key}");
    let max_mode = 24.min(18 * params.mesh.elements_per_limb + 24) as i64;
    if !(1..=max_mode).contains(&r.mode) {
        return Err(c.fail(
            &at("mode"),
            r.mode,
            &format!("a whole number from 1 to {max_mode} (1-based, ascending frequency)"),
        ));
    }
    let mode = r.mode as usize;
    let tolerance_pct = c.positive(&at("tolerance_pct"), r.tolerance_pct)?;
    for (key, text) in [
        ("tolerance_reason", &r.tolerance_reason),
        ("source", &r.source),
    ] {
        if text.trim().is_empty() {
            return Err(c.fail(
                &at(key),
                "\"\"",
                "a sentence: every reference says where it comes from and why its tolerance is what it is",
            ));
        }
    }
    let quantity = match r.quantity {
        RawQuantity::Frequency => {
            for (key, set) in [
                ("z_mm", r.z_mm.is_some()),
                ("theta_max_deg", r.theta_max_deg.is_some()),
                ("grid", r.grid.is_some()),
            ] {
                if set {
                    return Err(c.fail(
                        &at(key),
                        "given",
                        "only with quantity = \"work-plane-range\"",
                    ));
                }
            }
            let pose = match r.pose {
                Some(p) => check_pose(
                    params,
                    PoseSpec {
                        psi_deg: p.psi_deg,
                        theta_deg: p.theta_deg,
                        z_mm: p.z_mm,
                    },
                    c.origin,
                    &at("pose"),
                )?,
                None => first_pose,
            };
            Quantity::Frequency { pose, mode }
        }
        RawQuantity::WorkPlaneRange => {
            if r.pose.is_some() {
                return Err(c.fail(&at("pose"), "given", "only with quantity = \"frequency\""));
            }
            let z_mm = match r.z_mm {
                Some(z) => c.positive(&at("z_mm"), z)?,
                None => h_max_mm,
            };
            let theta = match r.theta_max_deg {
                Some(t) => c.within(
                    &at("theta_max_deg"),
                    t,
                    0.0,
                    90.0,
                    "strictly between 0 and 90",
                )?,
                None => theta_max_deg,
            };
            let grid = match r.grid {
                None => DEFAULT_RANGE_GRID,
                Some(n) if (3..=201).contains(&n) => n as usize,
                Some(n) => {
                    return Err(c.fail(
                        &at("grid"),
                        n,
                        "a whole number from 3 to 201 (points per side of the work-plane grid)",
                    ));
                }
            };
            Quantity::WorkPlaneRange {
                z_mm,
                theta_max_deg: theta,
                grid,
                mode,
            }
        }
    };
    let expected_values = match quantity {
        Quantity::Frequency { .. } => 1,
        Quantity::WorkPlaneRange { .. } => 2,
    };
    let kind = match r.kind {
        RawReferenceType::External => {
            if r.closed_form.is_some() {
                return Err(c.fail(
                    &at("closed_form"),
                    "given",
                    "only with type = \"analytical\"",
                ));
            }
            let values: Vec<f64> = match &r.value_hz {
                None => {
                    return Err(c.fail(
                        &at("value_hz"),
                        "missing",
                        "the published value, Hz: a number, or [low, high] for a work-plane range",
                    ));
                }
                Some(RawValue::One(x)) => vec![*x],
                Some(RawValue::Range(v)) => v.clone(),
            };
            if values.len() != expected_values
                || !values.iter().all(|x| x.is_finite() && *x > 0.0)
                || (values.len() == 2 && values[0] > values[1])
            {
                return Err(c.fail(
                    &at("value_hz"),
                    format!("{values:?}"),
                    if expected_values == 1 {
                        "one frequency > 0, Hz, for quantity = \"frequency\""
                    } else {
                        "[low, high], 0 < low <= high, Hz, for quantity = \"work-plane-range\""
                    },
                ));
            }
            ReferenceKind::External {
                value_hz: values,
                known_deviation: r.known_deviation.clone(),
            }
        }
        RawReferenceType::Analytical => {
            if r.value_hz.is_some() {
                return Err(c.fail(
                    &at("value_hz"),
                    "given",
                    "not with type = \"analytical\": the closed form gives the value",
                ));
            }
            let Some(form) = r.closed_form else {
                return Err(c.fail(
                    &at("closed_form"),
                    "missing",
                    "\"platform-axial-on-s-joints\" or \"platform-twist-on-s-joints\"",
                ));
            };
            let Quantity::Frequency { pose, .. } = quantity else {
                return Err(c.fail(
                    &at("quantity"),
                    "\"work-plane-range\"",
                    "\"frequency\" for a closed form",
                ));
            };
            if pose.theta_deg != 0.0 {
                return Err(c.fail(
                    &at("pose"),
                    format!(
                        "(psi {}, theta {}, z {})",
                        pose.psi_deg, pose.theta_deg, pose.z_mm
                    ),
                    "a pose with theta = 0: the closed forms hold at the symmetric home pose",
                ));
            }
            if r.known_deviation.is_some() {
                return Err(c.fail(
                    &at("known_deviation"),
                    "given",
                    "only with type = \"external\": a closed form of the model must hold",
                ));
            }
            ReferenceKind::Analytical(match form {
                RawClosedForm::PlatformAxialOnSJoints => ClosedForm::PlatformAxialOnSJoints,
                RawClosedForm::PlatformTwistOnSJoints => ClosedForm::PlatformTwistOnSJoints,
            })
        }
        RawReferenceType::OtherCode | RawReferenceType::NonRegression => {
            return Err(c.fail(
                &at("type"),
                format!("{:?}", r.kind),
                "\"analytical\" or \"external\": the other-code rows come from [validation] \
                 (the twin, at every pose), the non-regression rows from scenarios/golden/ \
                 (covalid check --bless)",
            ));
        }
    };
    Ok(Reference {
        kind,
        quantity,
        platform_motion: r.platform_motion.map(|m| match m {
            RawMotion::X => 0,
            RawMotion::Y => 1,
            RawMotion::Z => 2,
            RawMotion::U => 3,
            RawMotion::V => 4,
            RawMotion::W => 5,
        }),
        tolerance_pct,
        tolerance_reason: r.tolerance_reason.trim().to_string(),
        source: r.source.trim().to_string(),
    })
}

/// The `[reach]` table: each key checked on its own (and the clearances against the limb
/// length); an absent key takes `ReachRules::prototype()`'s value. Whether the workspace suits
/// the stroke rule is checked when a map builds its checker
/// ([`super::Scenario::reach_checker`]), so a scenario for one pose need not satisfy it.
fn reach_rules(
    c: &Checker<'_>,
    raw: &RawReach,
    limb_length_mm: f64,
) -> Result<ReachRules, ScenarioError> {
    let d = ReachRules::prototype();
    let mm = 1e-3;
    // A key's value in SI: the given millimetres checked and converted, or the default (whose
    // millimetres are checked too: a clearance must fit the scenario's own limb).
    let value = |field: &str,
                 v: Option<f64>,
                 default_m: f64,
                 check: &dyn Fn(&str, f64) -> Result<f64, ScenarioError>| match v {
        Some(v) => Ok(check(field, v)? * mm),
        None => check(field, default_m / mm).map(|_| default_m),
    };
    let clearance = |field: &str, v: f64| {
        if v.is_finite() && v >= 0.0 && v < limb_length_mm {
            Ok(v)
        } else {
            Err(c.fail(
                field,
                v,
                &format!(
                    "from 0 up to (not including) the limb length geometry.limb_length_mm = \
                     {limb_length_mm} (a limb must keep a part outside its joint to check)"
                ),
            ))
        }
    };
    let positive = |field: &str, v: f64| c.positive(field, v);
    let non_negative = |field: &str, v: f64| c.non_negative(field, v);
    Ok(ReachRules {
        stroke: match raw.stroke_rule {
            None => d.stroke,
            Some(RawStrokeRule::WorkspaceHeight) => StrokeRule::WorkspaceHeight,
            Some(RawStrokeRule::TopAtWorkPlane) => StrokeRule::TopAtWorkPlane,
            Some(RawStrokeRule::CentredAtHome) => StrokeRule::CentredAtHome,
        },
        s_joint_clearance_m: value(
            "reach.s_joint_clearance_mm",
            raw.s_joint_clearance_mm,
            d.s_joint_clearance_m,
            &clearance,
        )?,
        r_joint_clearance_m: value(
            "reach.r_joint_clearance_mm",
            raw.r_joint_clearance_mm,
            d.r_joint_clearance_m,
            &clearance,
        )?,
        platform_thickness_m: value(
            "reach.platform_thickness_mm",
            raw.platform_thickness_mm,
            d.platform_thickness_m,
            &positive,
        )?,
        base_thickness_m: value(
            "reach.base_thickness_mm",
            raw.base_thickness_mm,
            d.base_thickness_m,
            &positive,
        )?,
        min_gap_m: value(
            "reach.min_gap_mm",
            raw.min_gap_mm,
            d.min_gap_m,
            &non_negative,
        )?,
    })
}

/// Check a pose's values and its reachability; `field` names it in messages (`poses[2]`,
/// `--pose`).
pub(super) fn check_pose(
    params: &A3Params,
    pose: PoseSpec,
    origin: &str,
    field: &str,
) -> Result<PoseSpec, ScenarioError> {
    let c = Checker { origin };
    if !pose.psi_deg.is_finite() {
        return Err(c.fail(
            &format!("{field}.psi_deg"),
            pose.psi_deg,
            "a finite angle in degrees",
        ));
    }
    if !(pose.theta_deg.is_finite() && (0.0..90.0).contains(&pose.theta_deg)) {
        return Err(c.fail(
            &format!("{field}.theta_deg"),
            pose.theta_deg,
            "from 0 up to (not including) 90",
        ));
    }
    c.positive(&format!("{field}.z_mm"), pose.z_mm)?;
    let model_pose = Pose::from_deg_mm(pose.psi_deg, pose.theta_deg, pose.z_mm);
    match inverse_position(&params.geometry, &model_pose) {
        Ok(_) => Ok(pose),
        Err(ModelError::Unreachable {
            limb,
            d_mm,
            length_mm,
        }) => Err(c.fail(
            field,
            format!(
                "(psi {} deg, theta {} deg, z {} mm)",
                pose.psi_deg, pose.theta_deg, pose.z_mm
            ),
            &format!(
                "a reachable pose: limb {limb} would need d = {d_mm:.1} mm between its S and R \
                 joints, which must lie strictly between 0 and the limb length {length_mm:.1} mm"
            ),
        )),
        Err(other) => Err(c.fail(field, format!("{pose:?}"), &other.to_string())),
    }
}
