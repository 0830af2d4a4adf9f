//! The work plane's dynamic compliance (the damped model projected on the Krylov space grown
//! from the tool point's loads) against the exact superposition of every complex mode of the
//! dense model (itself held to the direct solution in `frf`'s tests), on three machines.

use crate::common::{a3, damp, exechon, params_of};
use covalid_model::{
    DofMap, Params, assemble,
    frf::{self, ComplexModes},
    params::pose_deg_mm,
    structured::Workspace,
    workplane::compliance_at,
};
use nalgebra::Vector3;

/// The map's space (covalid's `maps::compliance::DIMENSION`).
const DIMENSION: usize = 12;

/// The tool `w_m` along the platform's w from A: the suite's tool points are A itself (the
/// prototype: the paper gives no spindle) and a spindle nose 150 mm beyond A
/// (`scenarios/a3-prototype-asymmetric.toml`), where the platform's rotations reach the tool.
fn with_tool(mut p: Params, w_m: f64) -> Params {
    p.machine.platform.tool_point_m = Vector3::new(0.0, 0.0, w_m);
    p
}

/// The suite's spindle nose, m along w.
const NOSE_M: f64 = 0.15;

/// Largest gaps over `poses` at `top` Hz: (peak value, peak frequency of a resonance, most
/// negative real part), values relative to the pose's largest compliance.
fn gaps(params: &Params, poses: &[(f64, f64, f64)], top: f64, dimension: usize) -> [f64; 3] {
    let mut ws = Workspace::new(DofMap::new(&params.machine, params.mesh.elements_per_limb));
    let mut worst = [0.0f64; 3];
    for &(psi, theta, z) in poses {
        let pose = pose_deg_mm(psi, theta, z);
        let a = assemble(params, &pose).unwrap();
        let lever = frf::tool_lever_base_m(&a, &params.machine.platform.tool_point_m);
        let exact = ComplexModes::solve(&a, usize::MAX)
            .unwrap()
            .at_point(&a, &lever, &a.geometry.rotation)
            .unwrap()
            .extremes(top);
        let fast = compliance_at(params, &pose, dimension, top, &mut ws).unwrap();
        let scale = (0..3).map(|d| exact[d].peak.0).fold(0.0, f64::max);
        for d in 0..3 {
            let (e, f) = (exact[d], fast[d]);
            let peak = (f.peak.0 - e.peak.0).abs() / scale;
            let at = (f.peak.1 / e.peak.1 - 1.0).abs();
            let re = (f.min_real.0 - e.min_real.0).abs() / scale;
            eprintln!(
                "({psi}, {theta}, {z}) axis {d}: peak {:.4e} m/N at {:.3} Hz, gaps {peak:.2e} {at:.2e}; min Re {:.4e}, gap {re:.2e}",
                e.peak.0, e.peak.1, e.min_real.0
            );
            // A peak at the band's top is the skirt of a mode above it, not a resonance: its
            // frequency is the band's, not the model's.
            let resonance = e.peak.1 < 0.99 * top;
            worst[0] = worst[0].max(peak);
            worst[1] = worst[1].max(if resonance { at } else { 0.0 });
            worst[2] = worst[2].max(re);
        }
    }
    worst
}

/// With the map's 12 vectors, every peak and every most negative real part within 3e-4 of the
/// pose's largest compliance from the exact value, and a resonance's frequency within 1e-4, at
/// the suite's two tool points (A, and the spindle nose 150 mm beyond it). Measured (worst
/// peak, its frequency, min Re), tool at A: the A3 2.2e-5, 3.5e-6, 1.4e-5; free R axis 2.5e-6,
/// 6.4e-7, 1.4e-6; the Exechon 9.8e-7, 4.4e-6, 5.5e-7; at the 150 mm nose the A3 1.4e-4,
/// 3.5e-5, 9.4e-5 (the nose's lever brings the platform's rotations, which the 12 vectors
/// resolve least well, into the tool's response). The bounds are about twice to three times the
/// worst, far below what a map is read to (a per cent), and tight against a space that misses
/// a mode the tool excites (1e-3 and more at 6 or 9 vectors, measured). The Exechon is damped
/// 3 % at 100 Hz in its joints and 0.2 % in its bodies, as the suite assumes.
#[test]
fn the_compliance_map_point_matches_the_exact_superposition() {
    let a3_poses = [(0.0, 0.0, 775.0), (30.0, 25.0, 775.0), (200.0, 40.0, 700.0)];
    // The Exechon's reach: theta <= 30 deg, z 650 to 775 mm (model/tests/kinematics.rs).
    let exechon_poses = [
        (0.0, 0.0, 700.0),
        (120.0, 20.0, 650.0),
        (250.0, 30.0, 775.0),
    ];
    let exechon = damp(&params_of(exechon()), 0.03, 100.0, 6.4e-6);
    let mut failed = Vec::new();
    for w in [0.0, NOSE_M] {
        for (name, params, poses, top) in [
            ("A3", with_tool(a3(false), w), &a3_poses, 260.0),
            ("A3 free R axis", with_tool(a3(true), w), &a3_poses, 260.0),
            (
                "Exechon",
                with_tool(exechon.clone(), w),
                &exechon_poses,
                300.0,
            ),
        ] {
            let [peak, at, re] = gaps(&params, poses, top, DIMENSION);
            let line = format!(
                "{name}, tool {w} m along w: worst gaps peak {peak:.2e}, its frequency {at:.2e}, \
                 min Re {re:.2e}"
            );
            eprintln!("{line}");
            if !(peak < 3e-4 && at < 1e-4 && re < 3e-4) {
                failed.push(line);
            }
        }
    }
    assert!(failed.is_empty(), "{failed:#?}");
}

/// Fewer vectors miss what the tool excites: at 9 the A3's peaks are off by more than 1e-3,
/// so the test above can fail and the dimension is not larger than it needs to be by much.
#[test]
fn a_smaller_space_misses_the_resonances() {
    let poses = [(30.0, 25.0, 775.0), (200.0, 40.0, 700.0)];
    let [peak, _, _] = gaps(&with_tool(a3(false), NOSE_M), &poses, 260.0, 9);
    assert!(peak > 1e-3, "peak gap {peak:.2e} at 9 vectors");
}
