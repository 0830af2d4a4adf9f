//! Machines for the twin's tests, written out as data: the A3 (the description crate's
//! example), a 3-PRS head on the A3's main parameters (docs/machines.md, z3-3prs, the documented
//! design "z3-a3-equivalent") and the Exechon of Zoppi, Zlatanov, Molfino 2010, Table 1
//! (docs/machines.md, "Exechon kinematics") with true U joints (l12 = 0). Only the geometry of the last two
//! is published or derived; their springs and masses are the A3's, mapped as docs/machines.md tells, so that the lumped twin has something to hold.

use covalid_machine::{
    BaseSide, Carriage, Dampers, Joint, JointKind, Machine, Pose, Rail, Slide, SpringComponent,
    SpringSet, examples::a3_prototype,
};
use nalgebra::Vector3;

/// The A3 prototype of the paper's Table.
pub fn a3() -> Machine {
    a3_prototype()
}

/// A pose from degrees and millimetres.
pub fn pose(psi_deg: f64, theta_deg: f64, z_mm: f64) -> Pose {
    Pose {
        psi_rad: psi_deg.to_radians(),
        theta_rad: theta_deg.to_radians(),
        z_m: z_mm * 1e-3,
    }
}

fn springs(x: f64, y: f64, z: f64) -> SpringSet {
    SpringSet {
        components: vec![SpringComponent {
            name: String::new(),
            stiffness: [Some(x), Some(y), Some(z)],
            damping: Dampers::PerAxis([0.0; 3]),
        }],
    }
}

/// A joint with the A3 R joint's springs (k_r1 along, k_r2 about its axes) and no mass.
pub fn joint(kind: JointKind, point: Vector3<f64>, axis: Option<Vector3<f64>>) -> Joint {
    Joint {
        kind,
        point_m: point,
        axis,
        translational: springs(380e6, 530e6, 1006e6),
        rotational: springs(22.9e6, 18.9e6, 55e6),
        mass_kg: 0.0,
        range_rad: None,
    }
}

/// The 3-PRS head on the A3's main parameters (docs/machines.md, z3-3prs): vertical rails in the
/// radial planes at r_b = 314 mm, the R joint on the carriage tangential, a fixed-length link
/// of sqrt(775^2 + 64^2) mm (so that at home, z = 775 mm, the carriage sits at q = 0, the A3's
/// R-joint height), the A3's S joint, body section and platform. The carriage: 60 kg with an
/// inertia of a 0.3 m steel block's order (an assumption; no source gives one); the R joint's
/// 92.91 kg (the A3's m_r) at the rear node; the rail's springs the A3's k_r1, k_r2, the
/// screw's 1006 N/um along the rail.
pub fn prs() -> Machine {
    let mut m = a3();
    let link = (0.775f64.powi(2) + 0.064f64.powi(2)).sqrt();
    for limb in &mut m.limbs {
        let mut carriage_joint = joint(JointKind::R, Vector3::zeros(), Some(Vector3::y()));
        carriage_joint.mass_kg = 92.91;
        limb.base = BaseSide::Rail {
            rail: Rail {
                origin_m: Vector3::new(0.314, 0.0, 0.0),
                direction: Vector3::z(),
                x_axis: None,
                actuated: true,
                stroke_m: None,
                translational: springs(380e6, 530e6, 1006e6),
                rotational: springs(22.9e6, 18.9e6, 55e6),
            },
            carriage: Carriage {
                mass_kg: 60.0,
                inertia_kg_m2: Vector3::new(0.9, 0.9, 0.6),
            },
            joint: carriage_joint,
        };
        limb.body.length_m = link;
    }
    m
}

/// Zoppi et al. 2010, Table 1 (m): dA, dB, dC, pA, pB, pC, hA, hC, hz, hx.
pub const ZOPPI_TABLE_1: [f64; 10] = [
    -0.4434, 0.3455, 0.7798, -0.1523, 0.1324, 0.2523, 0.04, 0.023, -0.2, 0.2828,
];

/// The Exechon of Zoppi's Table 1 (docs/machines.md, "Exechon kinematics"), limbs in the order A, B, C, all
/// at placement angle 0 (the points are written in Zoppi's frames O ib jb kb and P i j k):
/// legs A and C a base U at (0, d_L, 0) whose first axes are the common line along jb, sliding,
/// and a platform R at (0, p_L, h_L) along the platform's i; leg B a base S at (d_B, 0, 0),
/// sliding, and a platform R at (p_B, 0, 0) along the platform's j. True U joints: Zoppi's
/// offsets l12 (0.1023, 0.1523) are not representable and are set to 0, which changes neither
/// the motion pattern nor leg B (docs/machines.md, "Exechon kinematics"). Body length 2.5 m (Table 2's longest leg
/// is 1.837 m). The tool point S = (hx, 0, hz).
pub fn exechon() -> Machine {
    let [d_a, d_b, d_c, p_a, p_b, p_c, h_a, h_c, hz, hx] = ZOPPI_TABLE_1;
    let mut m = a3();
    let template = m.limbs[0].clone();
    let limb = |base: Joint, platform: Joint| {
        let mut l = template.clone();
        l.angle_rad = 0.0;
        l.base = BaseSide::Through {
            joint: base,
            slide: Slide {
                actuated: true,
                stroke_m: None,
            },
        };
        l.platform_joint = platform;
        l.body.length_m = 2.5;
        l
    };
    let x = Some(Vector3::x());
    let y = Some(Vector3::y());
    m.limbs = vec![
        limb(
            joint(JointKind::U, Vector3::new(0.0, d_a, 0.0), y),
            joint(JointKind::R, Vector3::new(0.0, p_a, h_a), x),
        ),
        limb(
            joint(JointKind::S, Vector3::new(d_b, 0.0, 0.0), None),
            joint(JointKind::R, Vector3::new(p_b, 0.0, 0.0), y),
        ),
        limb(
            joint(JointKind::U, Vector3::new(0.0, d_c, 0.0), y),
            joint(JointKind::R, Vector3::new(0.0, p_c, h_c), x),
        ),
    ];
    m.platform.tool_point_m = Vector3::new(hx, 0.0, hz);
    m
}

fn components(values: &[(&str, [f64; 3])], unit: f64) -> SpringSet {
    SpringSet {
        components: values
            .iter()
            .map(|(name, k)| SpringComponent {
                name: name.to_string(),
                stiffness: k.map(|k| Some(k * unit)),
                damping: Dampers::PerAxis([0.0; 3]),
            })
            .collect(),
    }
}

/// One component with some axes free.
fn partial(k: [Option<f64>; 3], unit: f64) -> SpringSet {
    SpringSet {
        components: vec![SpringComponent {
            name: String::new(),
            stiffness: k.map(|k| k.map(|k| k * unit)),
            damping: Dampers::PerAxis([0.0; 3]),
        }],
    }
}

/// The A3's S joint springs (k_S1, k_S2, k_S3 in series), N/m.
fn a3_s_joint_springs() -> SpringSet {
    components(
        &[
            ("short_axis", [31.4, 33.3, 436.0]),
            ("long_axis", [1219.0, 270.0, 588.0]),
            ("cross_axis", [4000.0, 1818.0, 2174.0]),
        ],
        1e6,
    )
}

/// `scenarios/z3-3prs.toml` written out by hand (the scenario reader is the harness's): the
/// A3's limbs on vertical rails at r_b, a 92.91 kg carriage, an R joint free about its axis.
pub fn z3_scenario() -> Machine {
    let mut m = a3();
    for limb in &mut m.limbs {
        limb.body.length_m = 0.77764;
        limb.masses.clear();
        limb.platform_joint.range_rad = Some(45f64.to_radians());
        limb.base = BaseSide::Rail {
            rail: Rail {
                origin_m: Vector3::new(0.314, 0.0, 0.0),
                direction: Vector3::z(),
                x_axis: None,
                actuated: true,
                stroke_m: Some((-0.175, 0.175)),
                translational: components(&[("", [380.0, 530.0, 1006.0])], 1e6),
                rotational: components(&[("", [22.9, 18.9, 55.0])], 1e6),
            },
            carriage: Carriage {
                mass_kg: 92.91,
                inertia_kg_m2: Vector3::new(0.62, 1.01, 1.01),
            },
            joint: Joint {
                kind: JointKind::R,
                point_m: Vector3::zeros(),
                axis: Some(Vector3::y()),
                translational: components(&[("", [2000.0; 3])], 1e6),
                rotational: partial([None, Some(200.0), Some(200.0)], 1e6),
                mass_kg: 0.0,
                range_rad: None,
            },
        };
    }
    m
}

/// `scenarios/exechon-2upr-spr.toml` written out by hand: Zoppi's arrangement made symmetric
/// and scaled to the A3 (U joints at (0, -+400, 0) mm, the S at (225, 0, 0) mm, platform R
/// joints at (0, -+260, 0) and (172, 0, 0) mm, twice Zoppi's scaled radius so the legs clear
/// one another), the A3's sections (legs A and C with the width
/// along their R axis, hence w and h swapped), masses and springs mapped.
pub fn exechon_scenario() -> Machine {
    let mut m = a3();
    let template = m.limbs[0].clone();
    let leg = |base: Joint, platform_point: Vector3<f64>, axis: Vector3<f64>, swapped: bool| {
        let mut l = template.clone();
        l.angle_rad = 0.0;
        l.masses.clear();
        l.body.length_m = 1.25;
        if swapped {
            l.body.section = covalid_machine::Section::HollowBox {
                w1_m: 0.12,
                w2_m: 0.10,
                h1_m: 0.22,
                h2_m: 0.20,
                shear_coefficient_x: None,
                shear_coefficient_y: None,
            };
        }
        l.base = BaseSide::Through {
            joint: base,
            slide: Slide {
                actuated: true,
                stroke_m: Some((0.55, 1.1)),
            },
        };
        l.platform_joint = Joint {
            kind: JointKind::R,
            point_m: platform_point,
            axis: Some(axis),
            translational: a3_s_joint_springs(),
            rotational: partial([None, Some(18.9), Some(55.0)], 1e6),
            mass_kg: 14.61,
            range_rad: None,
        };
        l
    };
    let base = |kind: JointKind, point: Vector3<f64>, axis: Option<Vector3<f64>>| Joint {
        kind,
        point_m: point,
        axis,
        translational: components(&[("", [380.0, 530.0, 1006.0])], 1e6),
        rotational: if kind == JointKind::U {
            partial([None, None, Some(55.0)], 1e6)
        } else {
            SpringSet::default()
        },
        mass_kg: 92.91,
        range_rad: None,
    };
    let y = Vector3::y();
    m.limbs = vec![
        leg(
            base(JointKind::U, Vector3::new(0.0, -0.4, 0.0), Some(y)),
            Vector3::new(0.0, -0.26, 0.0),
            Vector3::x(),
            true,
        ),
        leg(
            base(JointKind::U, Vector3::new(0.0, 0.4, 0.0), Some(y)),
            Vector3::new(0.0, 0.26, 0.0),
            Vector3::x(),
            true,
        ),
        leg(
            base(JointKind::S, Vector3::new(0.225, 0.0, 0.0), None),
            Vector3::new(0.172, 0.0, 0.0),
            y,
            false,
        ),
    ];
    m
}
