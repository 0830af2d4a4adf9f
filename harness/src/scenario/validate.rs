//! Step two of scenario parsing: every value checked, with the field, the value and the allowed
//! range in the message; then converted to SI units for the model.

use covalid_model::{
    BeamTheory, MeshParams, ModelError, Params,
    kinematics::{JointRole, mobility},
    params::pose_deg_mm,
    reach::{ReachRules, StrokeRule},
};

use super::{
    ClosedForm, Quantity, Reference, ReferenceKind, Scenario, ScenarioError, Source, TwinSpec,
    machine::machine,
    ranges::{num, plausible_range},
    raw::{
        RawBeamTheory, RawClosedForm, RawMotion, RawQuantity, RawReach, RawReference,
        RawReferenceType, RawScenario, RawStrokeRule, RawValue,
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
    let doc: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| ScenarioError::Parse {
            origin: origin.clone(),
            message: e.to_string().trim_end().to_string(),
        })?;
    if let Some(commanded) = &raw.machine.commanded {
        let expected = ["z_mm", "psi_deg", "theta_deg"];
        let mut given: Vec<&str> = commanded.iter().map(String::as_str).collect();
        given.sort_unstable();
        let mut want = expected.to_vec();
        want.sort_unstable();
        if given != want {
            return Err(c.fail(
                "machine.commanded",
                format!("{commanded:?}"),
                "[\"z_mm\", \"psi_deg\", \"theta_deg\"]: the 1T2R family's height and tilt \
                 (tilt-and-torsion angles; x, y and the torsion are parasitic, docs/machine-spec.md \
                 §2), the only commanded set covalid supports",
            ));
        }
    }
    let spec = machine(&origin, &raw, &doc)?;
    let w = &raw.workspace;
    let h_max_m = c.positive("workspace.work_plane_z_mm", w.work_plane_z_mm)? * mm;
    let stroke_m = match w.stroke_mm {
        Some(s) => Some(c.positive("workspace.stroke_mm", s)? * mm),
        None => None,
    };
    let theta_max_deg = c.within(
        "workspace.theta_max_deg",
        w.theta_max_deg,
        0.0,
        90.0,
        "strictly between 0 and 90",
    )?;
    let model = &raw.model;
    if !(2..=MAX_ELEMENTS_PER_LIMB).contains(&model.elements_per_limb) {
        return Err(c.fail(
            "model.elements_per_limb",
            model.elements_per_limb,
            &format!("a whole number from 2 to {MAX_ELEMENTS_PER_LIMB}"),
        ));
    }
    let beam_theory = match model.beam_theory {
        RawBeamTheory::EulerBernoulli => BeamTheory::EulerBernoulli,
        RawBeamTheory::Timoshenko => {
            // Sections of given constants have no default shear coefficient.
            for (i, l) in spec.machine.limbs.iter().enumerate() {
                if let covalid_machine::Section::Given {
                    shear_coefficients: None,
                    ..
                } = l.body.section
                {
                    return Err(c.fail(
                        &format!("limbs.{}.section.shear_coefficient_x", i + 1),
                        "missing",
                        "with model.beam_theory = \"timoshenko\", a section of given constants \
                         states its shear coefficients (there is no default for it)",
                    ));
                }
            }
            BeamTheory::Timoshenko
        }
    };
    let mesh = MeshParams {
        elements_per_limb: model.elements_per_limb as usize,
        beam_theory,
    };
    let params = Params {
        machine: spec.machine.clone(),
        mesh,
    };
    check_mobility(&params, h_max_m, &origin)?;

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
            "workspace.work_plane_z_mm (the home pose)",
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
        ("twin.solver_sweeps", t.solver_sweeps.unwrap_or(2)),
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
        solver_sweeps: t.solver_sweeps.map(|v| v as usize),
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
    let dofs = covalid_model::DofMap::new(&params.machine, mesh.elements_per_limb).len() as i64;
    if !(1..=dofs.min(24)).contains(&v.modes) {
        return Err(c.fail(
            "validation.modes",
            v.modes,
            &format!("a whole number from 1 to {}", dofs.min(24)),
        ));
    }
    let tolerances = crate::verification::compare::Tolerances {
        modes: v.modes as usize,
        eigen_vs_fe_pct: c.positive("validation.eigen_vs_fe_pct", v.eigen_vs_fe_pct)?,
        fft_vs_eigen_pct: c.positive("validation.fft_vs_eigen_pct", v.fft_vs_eigen_pct)?,
        esprit_vs_eigen_pct: c.positive("validation.esprit_vs_eigen_pct", v.esprit_vs_eigen_pct)?,
        plscf_vs_eigen_pct: c.positive("validation.plscf_vs_eigen_pct", v.plscf_vs_eigen_pct)?,
        plscf_damping_abs: c.positive("validation.plscf_damping_abs", v.plscf_damping_abs)?,
        mac_min: c.within(
            "validation.mac_min",
            v.mac_min,
            0.0,
            1.0,
            "strictly between 0 and 1",
        )?,
    };
    let shortest_mm = params
        .machine
        .limbs
        .iter()
        .map(|l| l.body.length_m)
        .fold(f64::INFINITY, f64::min)
        / mm;
    let reach = reach_rules(&c, &raw.reach, shortest_mm)?;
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
        let parameter = crate::scenario::fields::select(
            &spec.fields,
            std::slice::from_ref(&p.field),
            &format!("{at}.field"),
        )
        .map_err(|e| ScenarioError::Invalid {
            origin: origin.clone(),
            field: format!("{at}.field"),
            value: format!("{:?}", p.field),
            allowed: e,
        })?[0];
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
        topology: spec.topology,
        sequences: spec.sequences,
        fields: spec.fields,
        machine_source: raw.machine.source.trim().to_string(),
        h_max_m,
        stroke_m,
        theta_max_rad: theta_max_deg.to_radians(),
        poses,
    })
}

/// Limbs that must leave the platform the three commanded freedoms (docs/machine-spec.md §6):
/// counted at the home pose, where the machine must close.
fn check_mobility(params: &Params, h_max_m: f64, origin: &str) -> Result<(), ScenarioError> {
    let home = pose_deg_mm(0.0, 0.0, h_max_m * 1e3);
    let fail = |field: String, value: String, allowed: String| ScenarioError::Invalid {
        origin: origin.to_string(),
        field,
        value,
        allowed,
    };
    let joint_field = |limb: usize, role: JointRole| {
        format!(
            "limbs.{limb}.{}",
            match role {
                JointRole::Base => "base_joint",
                JointRole::Slide => "base_joint.slide",
                JointRole::Rail => "rail",
                JointRole::Platform => "platform_joint",
            }
        )
    };
    let (_, m) = match mobility(&params.machine, &home) {
        Ok(x) => x,
        Err(ModelError::CannotClose { limb, why })
        | Err(ModelError::IdleMotion { limb, why, .. }) => {
            return Err(fail(
                format!("limbs.{limb}"),
                "this limb".into(),
                format!("a limb that closes: it {why}"),
            ));
        }
        Err(e) => {
            return Err(fail(
                "workspace.work_plane_z_mm".into(),
                format!("{} (the home pose)", num(h_max_m * 1e3)),
                format!("a height at which every limb closes: {e}"),
            ));
        }
    };
    if let Some(&(limb, role)) = m.idle.first() {
        return Err(fail(
            joint_field(limb, role),
            "an idle motion".into(),
            "joints that move only together with the platform: this limb's joints can move \
             without moving anything (a body spinning freely about its own axis, say), which \
             leaves K singular; give one of its joints an axis (R or U)"
                .into(),
        ));
    }
    if m.platform_freedoms != 3 {
        return Err(fail(
            "machine.topology".into(),
            format!(
                "limbs leaving the platform {} freedom(s)",
                m.platform_freedoms
            ),
            format!(
                "a 1T2R mechanism: with the drives free its limbs must leave the platform exactly \
                 the 3 commanded freedoms; these {}",
                if m.platform_freedoms < 3 {
                    "constrain it too much (check the joints' types and axes)"
                } else {
                    "leave it under-constrained (a limb's joints release too much)"
                }
            ),
        ));
    }
    if m.undetermined > 0 {
        let at = m.undetermined_joint.map_or_else(
            || "machine.commanded".to_string(),
            |(l, r)| joint_field(l, r),
        );
        return Err(fail(
            at,
            "undetermined".into(),
            "a machine whose commanded coordinates (z, psi, theta) fix its pose: at home these \
             leave a motion undetermined"
                .into(),
        ));
    }
    // A first-order count at home alone can pass an over-constrained machine whose constraints
    // happen to be dependent there (four RPS limbs: at the level home pose their four
    // constraint forces lie in one plane and leave 3 freedoms; tilted, none closes): the limbs
    // must also close, with 3 freedoms, at a tilted pose off every symmetry line.
    let tilted = covalid_model::params::pose_deg_mm(17.0, 7.0, h_max_m * 1e3);
    match mobility(&params.machine, &tilted) {
        Ok((_, t)) if t.platform_freedoms == 3 && t.undetermined == 0 => {}
        Ok((_, t)) => {
            return Err(fail(
                "machine.topology".into(),
                format!(
                    "{} freedom(s) at (psi 17, theta 7 deg, z {} mm)",
                    t.platform_freedoms,
                    num(h_max_m * 1e3)
                ),
                "a 1T2R mechanism: 3 freedoms at home and when tilted (at home its constraints \
                 are dependent, tilted they are not)"
                    .into(),
            ));
        }
        Err(ModelError::NoClosure { residual, .. }) => {
            return Err(fail(
                "machine.topology".into(),
                format!(
                    "limbs that do not close at (psi 17, theta 7 deg, z {} mm): closure error {residual:.2e}",
                    num(h_max_m * 1e3)
                ),
                "a 1T2R mechanism whose limbs leave the platform its 3 commanded freedoms at \
                 every pose (at home its constraints are dependent, so it moves there alone; \
                 a limb too many, or a joint's axis where it over-constrains)"
                    .into(),
            ));
        }
        // Beyond a limb's reach a small tilt off home may be: that is the workspace's affair.
        Err(_) => {}
    }
    if m.with_drives_held > 0 {
        return Err(fail(
            "machine.topology".into(),
            format!("{} freedom(s) with every drive held", m.with_drives_held),
            "actuated joints that hold the platform: mark the sliding joints or rails that \
             carry a drive (slide = \"actuated\", rail.actuated = true)"
                .into(),
        ));
    }
    Ok(())
}

/// The points per side of a work-plane range's grid when the reference does not say.
pub const DEFAULT_RANGE_GRID: usize = 41;

/// One `[[references]]` entry checked: its type and quantity consistent, its pose reachable,
/// its numbers in range.
fn reference(
    c: &Checker<'_>,
    r: &RawReference,
    i: usize,
    params: &Params,
    first_pose: PoseSpec,
    (h_max_mm, theta_max_deg): (f64, f64),
) -> Result<Reference, ScenarioError> {
    let at = |key: &str| format!("references[{i}].{key}");
    let max_mode = 24
        .min(covalid_model::DofMap::new(&params.machine, params.mesh.elements_per_limb).len())
        as i64;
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
                    "\"rigid-limbs-on-joint-springs\" (any machine), \"platform-axial-on-s-joints\" \
                     or \"platform-twist-on-s-joints\" (a three-fold symmetric RPS head)",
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
            let form = match form {
                RawClosedForm::PlatformAxialOnSJoints => ClosedForm::PlatformAxialOnSJoints,
                RawClosedForm::PlatformTwistOnSJoints => ClosedForm::PlatformTwistOnSJoints,
                RawClosedForm::RigidLimbsOnJointSprings => ClosedForm::RigidLimbsOnJointSprings,
            };
            ReferenceKind::Analytical(form)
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
                    "from 0 up to (not including) the shortest limb's length, {limb_length_mm} \
                     mm (a limb must keep a part outside its joint to check)"
                ),
            ))
        }
    };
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
            &non_negative,
        )?,
        base_thickness_m: value(
            "reach.base_thickness_mm",
            raw.base_thickness_mm,
            d.base_thickness_m,
            &non_negative,
        )?,
        min_gap_m: value(
            "reach.min_gap_mm",
            raw.min_gap_mm,
            d.min_gap_m,
            &non_negative,
        )?,
        max_condition: match raw.max_condition {
            None => d.max_condition,
            Some(v) if v.is_finite() && v > 1.0 && v <= 1e12 => v,
            Some(v) => {
                return Err(c.fail(
                    "reach.max_condition",
                    num(v),
                    "a condition number greater than 1 and at most 1e12",
                ));
            }
        },
    })
}

/// Check a pose's values and its reachability; `field` names it in messages (`poses[2]`,
/// `--pose`).
pub(super) fn check_pose(
    params: &Params,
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
    let model_pose = pose_deg_mm(pose.psi_deg, pose.theta_deg, pose.z_mm);
    let shown = format!(
        "(psi {} deg, theta {} deg, z {} mm)",
        pose.psi_deg, pose.theta_deg, pose.z_mm
    );
    match covalid_model::inverse_position(&params.machine, &model_pose) {
        Ok(_) => Ok(pose),
        Err(ModelError::Unreachable {
            limb,
            d_mm,
            length_mm,
        }) => Err(c.fail(
            field,
            shown,
            &format!(
                "a reachable pose: limb {limb} would need d = {d_mm:.1} mm between its platform \
                 and base joints, which must lie strictly between 0 and its length {length_mm:.1} mm"
            ),
        )),
        Err(other) => Err(c.fail(field, shown, &format!("a pose where the limbs close: {other}"))),
    }
}
