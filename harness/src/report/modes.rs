//! `covalid modes --json`: the FE model's modes at one pose.

use std::fmt::Write as _;

use covalid_model::{Analysis, BeamTheory, machine::Section, modal::platform_kinetic_split};
use schemars::JsonSchema;
use serde::Serialize;

use crate::scenario::{PoseSpec, Scenario};

/// A pose with the quantities that follow from it (Eq. 3).
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct PoseReport {
    pub psi_deg: f64,
    pub theta_deg: f64,
    pub z_mm: f64,
    /// Third Euler angle of the z-x-z rotation Rz(psi) Rx(theta) Rz(phi), phi = sigma - psi
    /// (the A3's Eq. 3: -psi).
    pub phi_deg: f64,
    /// The torsion sigma the inverse position found (parasitic; 0 for the A3).
    pub torsion_deg: f64,
    /// Parasitic motion of A.
    pub px_mm: f64,
    pub py_mm: f64,
    /// Work-plane coordinates theta (cos psi, sin psi).
    pub theta_x_deg: f64,
    pub theta_y_deg: f64,
}

/// Where each limb stands at the pose.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct LimbReport {
    pub limb: usize,
    /// Arc length from the platform joint's centre A_i to the base-side station (through: the
    /// base joint's centre B_i; rail: the rear end, the body's length).
    pub d_mm: f64,
    /// The actuated coordinate: d for a through limb, the carriage's position along its rail
    /// for a rail limb.
    pub actuated_mm: f64,
    /// Elements between A_i and the base-side station (the rest run on to C_i).
    pub elements_ab: usize,
}

/// Shares of a mode's peak kinetic energy.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct KineticShares {
    pub platform: f64,
    /// Each limb (its body, lumped joint and station masses, carriage), in limb order.
    pub limbs: Vec<f64>,
    /// The platform's part split over translations of A along x, y, z (base frame) and
    /// rotations about its principal axes u, v, w: fractions of the platform's share.
    pub platform_split_xyz_uvw: [f64; 6],
}

/// Shares of a mode's strain energy.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct StrainShares {
    /// Each limb body's beam elements.
    pub limb_bodies: Vec<f64>,
    /// Each limb's platform joint (the A3's S joints).
    pub platform_joints: Vec<f64>,
    /// Each limb's base joint (the A3's R joints).
    pub base_joints: Vec<f64>,
    /// Each limb's rail (zero for a through limb).
    pub rails: Vec<f64>,
}

/// One mode.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct ModeReport {
    /// 1-based, ascending frequency.
    pub mode: usize,
    pub frequency_hz: f64,
    /// Modal mass eta = phi^T M phi (Eq. 14), kg, with the shape scaled so that its largest
    /// translation (any limb node or the platform centre) is 1 m.
    pub modal_mass: f64,
    pub kinetic_energy_share: KineticShares,
    pub strain_energy_share: StrainShares,
    /// The damped model's complex mode this mode has become (absent without damping, or when
    /// the damping mixes it beyond one partner).
    pub damped: Option<DampedMode>,
}

/// A mode of the damped model (`M u'' + C u' + K u = 0`): its pole lambda = -zeta w_n + i w_d.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct DampedMode {
    /// Damped frequency Im lambda / (2 pi), Hz.
    pub damped_frequency_hz: f64,
    /// Damping ratio zeta = -Re lambda / |lambda|.
    pub damping_ratio: f64,
    /// |lambda| / (2 pi), Hz.
    pub pole_natural_frequency_hz: f64,
}

/// `covalid modes --json`.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct ModesReport {
    /// The JSON layout's version ([`super::SCHEMA_VERSION`]).
    pub schema_version: u32,
    pub scenario: String,
    pub scenario_source: String,
    pub covalid_version: &'static str,
    pub machine: super::MachineReport,
    pub pose: PoseReport,
    pub limbs: Vec<LimbReport>,
    pub dofs: usize,
    pub elements_per_limb: usize,
    pub beam_theory: String,
    pub modal_mass_normalization: &'static str,
    /// What damps the model: "none", or the joints' dampers and the bodies' beta.
    pub damping: String,
    /// Ascending.
    pub frequencies_hz: Vec<f64>,
    pub modes: Vec<ModeReport>,
}

/// Name a beam theory as scenario files do, with the shear coefficients each limb's section
/// takes under Timoshenko (its own, or the spec's default).
pub fn beam_theory_name(theory: &BeamTheory, sections: &[Section]) -> String {
    match theory {
        BeamTheory::EulerBernoulli => "euler-bernoulli".into(),
        BeamTheory::Timoshenko => {
            let mut kappas: Vec<String> = sections
                .iter()
                .map(|s| match covalid_model::section::shear_coefficients(s) {
                    Some((kx, ky)) => format!("kappa_x {kx:.4}, kappa_y {ky:.4}"),
                    None => "kappa not given".into(),
                })
                .collect();
            kappas.dedup();
            format!("timoshenko ({})", kappas.join("; "))
        }
    }
}

/// How the model is damped, for reports.
pub fn damping_name(assembly: &covalid_model::Assembly) -> String {
    if assembly.damping.iter().all(|&c| c == 0.0) {
        "none (C = 0: undamped)".into()
    } else {
        "viscous: the joints' dampers beside their springs and the bodies' beta K \
         (docs/machine-spec.md §7); complex modes of the state (u, u')"
            .into()
    }
}

impl ModesReport {
    /// Build the report of one analysis.
    pub fn new(
        scenario: &Scenario,
        pose: &PoseSpec,
        analysis: &Analysis,
        damped: Option<&covalid_model::frf::ComplexModes>,
    ) -> Self {
        let partners = damped.map(|c| c.partners(&analysis.assembly, &analysis.modes));
        let a = &analysis.assembly;
        let g = &a.geometry;
        let (tx, ty) = covalid_model::params::tilt_xy_rad(&g.pose);
        let modes = analysis
            .summaries
            .iter()
            .enumerate()
            .map(|(j, s)| {
                let e = &s.energy;
                ModeReport {
                    mode: j + 1,
                    frequency_hz: s.frequency_hz,
                    modal_mass: s.modal_mass_kg,
                    kinetic_energy_share: KineticShares {
                        platform: e.kinetic_platform,
                        limbs: e.kinetic_limb.clone(),
                        platform_split_xyz_uvw: platform_kinetic_split(a, &analysis.modes.shape(j)),
                    },
                    strain_energy_share: StrainShares {
                        limb_bodies: e.strain_limb_body.clone(),
                        platform_joints: e.strain_platform_joint.clone(),
                        base_joints: e.strain_base_joint.clone(),
                        rails: e.strain_rail.clone(),
                    },
                    damped: damped.zip(partners.as_ref()).and_then(|(c, p)| {
                        p[j].map(|r| {
                            let m = &c.modes[r];
                            DampedMode {
                                damped_frequency_hz: m.damped_hz,
                                damping_ratio: m.damping_ratio,
                                pole_natural_frequency_hz: m.natural_hz,
                            }
                        })
                    }),
                }
            })
            .collect();
        let params = &scenario.params;
        Self {
            schema_version: super::SCHEMA_VERSION,
            scenario: scenario.name.clone(),
            scenario_source: scenario.source.to_string(),
            covalid_version: env!("CARGO_PKG_VERSION"),
            machine: super::MachineReport::of(scenario),
            pose: PoseReport {
                psi_deg: pose.psi_deg,
                theta_deg: pose.theta_deg,
                z_mm: pose.z_mm,
                phi_deg: g.phi_rad.to_degrees(),
                torsion_deg: g.torsion_rad.to_degrees(),
                px_mm: g.p.x * 1e3,
                py_mm: g.p.y * 1e3,
                theta_x_deg: tx.to_degrees(),
                theta_y_deg: ty.to_degrees(),
            },
            limbs: (0..g.limbs.len())
                .map(|i| LimbReport {
                    limb: i + 1,
                    d_mm: g.limbs[i].d_m * 1e3,
                    actuated_mm: g.limbs[i].actuated_m() * 1e3,
                    elements_ab: a.meshes[i].elements_ab,
                })
                .collect(),
            dofs: a.dofs.len(),
            elements_per_limb: a.dofs.elements_per_limb,
            beam_theory: beam_theory_name(
                &params.mesh.beam_theory,
                &params
                    .machine
                    .limbs
                    .iter()
                    .map(|l| l.body.section)
                    .collect::<Vec<_>>(),
            ),
            modal_mass_normalization: "shape scaled to a largest nodal translation of 1 m",
            damping: damping_name(&analysis.assembly),
            frequencies_hz: analysis.modes.frequencies_hz.clone(),
            modes,
        }
    }
}

fn pct(x: f64) -> String {
    format!("{:5.1}", 100.0 * x)
}

/// The platform motion that carries most of the platform's kinetic energy, e.g. "z" or "rot u".
fn dominant_platform_motion(split: &[f64; 6]) -> String {
    const NAMES: [&str; 6] = ["x", "y", "z", "rot u", "rot v", "rot w"];
    let mut order: Vec<usize> = (0..6).collect();
    order.sort_by(|&a, &b| split[b].total_cmp(&split[a]));
    let parts: Vec<String> = order
        .iter()
        .take_while(|&&i| split[i] >= 0.2)
        .map(|&i| format!("{} {:.0}%", NAMES[i], 100.0 * split[i]))
        .collect();
    if parts.is_empty() {
        "-".into()
    } else {
        parts.join(", ")
    }
}

impl ModesReport {
    /// The modes for people: the pose, one line a mode (frequency, damping, modal mass, the
    /// energy shares, the platform's motion), and what each column means.
    pub fn table(&self) -> String {
        let r = self;
        let mut s = String::new();
        let _ = writeln!(
            s,
            "{} ({}): psi {} deg, theta {} deg, z {} mm  ({} DOFs, {} {} elements per limb)",
            r.scenario,
            r.machine.topology,
            r.pose.psi_deg,
            r.pose.theta_deg,
            r.pose.z_mm,
            r.dofs,
            r.elements_per_limb,
            r.beam_theory,
        );
        let _ = writeln!(
            s,
            "parasitic: x {:.3} mm, y {:.3} mm, torsion {:.4} deg; limb d (mm, platform joint to \
         base station): {}",
            r.pose.px_mm,
            r.pose.py_mm,
            r.pose.torsion_deg,
            r.limbs
                .iter()
                .map(|l| format!("{:.2}", l.d_mm))
                .collect::<Vec<_>>()
                .join(", ")
        );
        let _ = writeln!(s);
        let _ = writeln!(
            s,
            "{:>4} {:>10} {:>7} {:>9}  {:>14} {:>6}  {:>6} {:>6} {:>6} {:>6}  platform motion",
            "mode",
            "freq Hz",
            "zeta %",
            "modal kg",
            "kinetic %: plat",
            "limbs",
            "bodies",
            "P jnt",
            "B jnt",
            "rails"
        );
        for m in &r.modes {
            let k = &m.kinetic_energy_share;
            let se = &m.strain_energy_share;
            let sum = |v: &[f64]| v.iter().sum::<f64>();
            let _ = writeln!(
                s,
                "{:>4} {:>10.3} {:>7} {:>9.1}  {:>15} {:>6}  {:>6} {:>6} {:>6} {:>6}  {}",
                m.mode,
                m.frequency_hz,
                m.damped.as_ref().map_or("-".to_string(), |d| format!(
                    "{:.3}",
                    100.0 * d.damping_ratio
                )),
                m.modal_mass,
                pct(k.platform),
                pct(sum(&k.limbs)),
                pct(sum(&se.limb_bodies)),
                pct(sum(&se.platform_joints)),
                pct(sum(&se.base_joints)),
                pct(sum(&se.rails)),
                dominant_platform_motion(&k.platform_split_xyz_uvw),
            );
        }
        let _ = writeln!(s);
        let _ = writeln!(
            s,
            "freq: undamped natural frequency; zeta: damping ratio of its complex mode (damping: {}); \
         kinetic energy: platform / limbs (with their lumped masses); strain energy: limb bodies / \
         platform joints (P jnt) / base joints (B jnt) / rails.",
            r.damping
        );
        let _ = writeln!(
            s,
            "modal mass: shape scaled to a largest nodal translation of 1 m. --json for per-limb shares."
        );
        s
    }
}
