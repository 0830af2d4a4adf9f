//! Step two of scenario parsing: every value checked, with the field, the value and the allowed
//! range in the message; then converted to SI units for the model.

use covalid_model::{
    A3Params, BeamTheory, Geometry, LumpedMasses, Material, MeshParams, ModelError, PlatformParams,
    Pose, RJointParams, SJointParams, SectionDims, inverse_position,
    reach::{ReachRules, StrokeRule},
};
use nalgebra::Vector3;

use super::{
    Scenario, ScenarioError, Source, TwinSpec,
    raw::{RawAxesNPerUm, RawBeamTheory, RawReach, RawScenario, RawStrokeRule},
};

/// The most elements per limb a scenario may ask for. The dense eigen-solution grows as
/// (18 n + 24)^3: n = 200 is already 3624 DOFs, about 20 s and 200 MB here.
pub const MAX_ELEMENTS_PER_LIMB: i64 = 200;

/// A pose in scenario units.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PoseSpec {
    /// Precession psi, degrees.
    pub psi_deg: f64,
    /// Nutation (tilt) theta, degrees.
    pub theta_deg: f64,
    /// Height of the platform centre, mm.
    pub z_mm: f64,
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
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(self.fail(field, v, "a finite number > 0"))
        }
    }

    fn non_negative(&self, field: &str, v: f64) -> Result<f64, ScenarioError> {
        if v.is_finite() && v >= 0.0 {
            Ok(v)
        } else {
            Err(self.fail(field, v, "a finite number >= 0"))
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
        mc_kg: c.non_negative("masses.mc_kg", raw.masses.mc_kg)?,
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
            let (dx, dy) = section.default_shear_coefficients();
            let kappa = |field: &str, v: Option<f64>, default: f64| match v {
                None => Ok(default),
                Some(v) if v.is_finite() && v > 0.0 && v <= 1.0 => Ok(v),
                Some(v) => Err(c.fail(field, v, "a number in (0, 1]")),
            };
            BeamTheory::Timoshenko {
                shear_coefficient_x: kappa(
                    "model.shear_coefficient_x",
                    model.shear_coefficient_x,
                    dx,
                )?,
                shear_coefficient_y: kappa(
                    "model.shear_coefficient_y",
                    model.shear_coefficient_y,
                    dy,
                )?,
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
    if !(2..=MAX_ELEMENTS_PER_LIMB).contains(&t.segments_per_limb) {
        return Err(c.fail(
            "twin.segments_per_limb",
            t.segments_per_limb,
            &format!("a whole number from 2 to {MAX_ELEMENTS_PER_LIMB}"),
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
    Ok(Scenario {
        twin,
        tolerances,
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
