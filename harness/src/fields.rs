//! The model's scalar parameters as scenario files name them: the TOML field, its unit and the
//! conversion to the model's SI units. Shared by `sensitivity` and `update`.

use covalid_model::{
    params::{N_PER_UM, NM_PER_URAD},
    sensitivity::Parameter,
};

/// A model parameter as the scenario file writes it.
pub struct Field {
    /// The TOML field path, e.g. `s_joint.short_axis.x_n_per_um`.
    pub path: String,
    /// The unit the file uses for it.
    pub unit: &'static str,
    /// SI units per one of the file's units (1e-3 m per mm, ...).
    pub si_per_unit: f64,
}

/// The scenario field of a model parameter.
pub fn field(p: Parameter) -> Field {
    use Parameter::*;
    let xyz = |a: u8| ["x", "y", "z"][a as usize];
    let (path, unit, si_per_unit) = match p {
        Rp => ("geometry.rp_mm".to_string(), "mm", 1e-3),
        Rb => ("geometry.rb_mm".into(), "mm", 1e-3),
        LimbLength => ("geometry.limb_length_mm".into(), "mm", 1e-3),
        W1 => ("section.w1_mm".into(), "mm", 1e-3),
        W2 => ("section.w2_mm".into(), "mm", 1e-3),
        H1 => ("section.h1_mm".into(), "mm", 1e-3),
        H2 => ("section.h2_mm".into(), "mm", 1e-3),
        YoungsModulus => ("material.youngs_modulus_gpa".into(), "GPa", 1e9),
        PoissonRatio => ("material.poisson_ratio".into(), "1", 1.0),
        Density => ("material.density_kg_per_m3".into(), "kg/m^3", 1.0),
        Ms => ("masses.ms_kg".into(), "kg", 1.0),
        Mr => ("masses.mr_kg".into(), "kg", 1.0),
        Mc => ("masses.mc_kg".into(), "kg", 1.0),
        PlatformMass => ("platform.mass_kg".into(), "kg", 1.0),
        Ipu0 => ("platform.ipu0_kg_m2".into(), "kg m^2", 1.0),
        Ipv0 => ("platform.ipv0_kg_m2".into(), "kg m^2", 1.0),
        Ipw0 => ("platform.ipw0_kg_m2".into(), "kg m^2", 1.0),
        SJoint { component, axis } => (
            format!(
                "s_joint.{}_axis.{}_n_per_um",
                ["short", "long", "cross"][component as usize],
                xyz(axis)
            ),
            "N/um",
            N_PER_UM,
        ),
        RJointTranslational { axis } => (
            format!("r_joint.translational.{}_n_per_um", xyz(axis)),
            "N/um",
            N_PER_UM,
        ),
        RJointRotational { axis } => (
            format!("r_joint.rotational.{}_nm_per_urad", xyz(axis)),
            "N.m/urad",
            NM_PER_URAD,
        ),
    };
    Field {
        path,
        unit,
        si_per_unit,
    }
}

/// The parameters named (by scenario field, or by the model's name), in `Parameter::all()`
/// order, each once. `flag` names the option in the message.
pub fn select(names: &[String], flag: &str) -> Result<Vec<Parameter>, String> {
    let all = Parameter::all();
    let mut wanted = Vec::new();
    for name in names {
        let found = all
            .iter()
            .find(|p| field(**p).path == *name || p.name() == *name)
            .ok_or_else(|| {
                let fields: Vec<String> = all.iter().map(|p| field(*p).path).collect();
                format!(
                    "{flag} = '{name}' is not allowed: one of the scenario fields {}",
                    fields.join(", ")
                )
            })?;
        wanted.push(*found);
    }
    Ok(all.into_iter().filter(|p| wanted.contains(p)).collect())
}

/// Every joint stiffness component: the nine S-joint components, k_r1 and k_r2 (15).
pub fn joint_stiffnesses() -> Vec<Parameter> {
    Parameter::all()
        .into_iter()
        .filter(|p| {
            matches!(
                p,
                Parameter::SJoint { .. }
                    | Parameter::RJointTranslational { .. }
                    | Parameter::RJointRotational { .. }
            )
        })
        .collect()
}
