//! The structured path (block-arrow assembly, block elimination, block Krylov) against the
//! dense reference (`assemble` + the full eigen-solution of `modal::solve`), for the A3 in its
//! variants and for the two machines beyond it of `common` (the 3-PRS, whose carriages are a
//! node more per limb inside its band, and the Exechon-like 2UPR-SPR, whose platform R joints
//! couple rotations as well as translations of node A_i to the platform).

use crate::common::{a3, exechon, params_of, set_motor_mass, three_prs};
use covalid_model::{
    BeamTheory, DofMap, ModalParams, Params, Pose, assemble,
    machine::Section,
    modal,
    params::pose_deg_mm,
    structured::{BlockArrow, KrylovParams, Workspace, assemble_into, lowest_modes},
};

fn variants() -> Vec<(&'static str, Params)> {
    let proto = Params::prototype();
    let free = a3(true);
    let mut timo = proto.clone();
    timo.mesh.beam_theory = BeamTheory::Timoshenko;
    // The shear coefficients are the section's now (machine-spec §5).
    for limb in &mut timo.machine.limbs {
        if let Section::HollowBox {
            shear_coefficient_x,
            shear_coefficient_y,
            ..
        } = &mut limb.body.section
        {
            *shear_coefficient_x = Some(0.45);
            *shear_coefficient_y = Some(0.5);
        }
    }
    set_motor_mass(&mut timo, 25.0);
    let mut fine = proto.clone();
    fine.mesh.elements_per_limb = 20;
    let mut coarse = proto.clone();
    coarse.mesh.elements_per_limb = 3;
    let mut prs_timo = params_of(three_prs());
    prs_timo.mesh.beam_theory = BeamTheory::Timoshenko;
    prs_timo.mesh.elements_per_limb = 6;
    vec![
        ("prototype", proto),
        ("free R axis", free),
        ("timoshenko + motor", timo),
        ("n = 20", fine),
        ("n = 3", coarse),
        ("3-PRS", params_of(three_prs())),
        ("3-PRS timoshenko n = 6", prs_timo),
        ("Exechon", params_of(exechon())),
    ]
}

/// The poses of the A3's variants and the 3-PRS: the 3-PRS's rails are long enough for all
/// of them, its FE model does not read the stroke.
fn a3_poses() -> Vec<Pose> {
    vec![
        pose_deg_mm(0.0, 0.0, 775.0),
        pose_deg_mm(0.0, 40.0, 775.0),
        pose_deg_mm(37.0, 23.0, 775.0),
        pose_deg_mm(-100.0, 40.0, 650.0),
        pose_deg_mm(200.0, 5.0, 900.0),
    ]
}

/// The poses of `name`: the Exechon's legs (1.25 m) reach tilts up to 30 deg or so at z =
/// 775 mm (at 40 deg one leg needs more than its length), so it takes tilts up to 30 deg.
fn poses(name: &str) -> Vec<Pose> {
    if name == "Exechon" {
        vec![
            pose_deg_mm(0.0, 0.0, 775.0),
            pose_deg_mm(0.0, 30.0, 775.0),
            pose_deg_mm(37.0, 23.0, 775.0),
            pose_deg_mm(-100.0, 25.0, 700.0),
            pose_deg_mm(200.0, 5.0, 900.0),
        ]
    } else {
        a3_poses()
    }
}

/// The block-arrow assembly is the dense assembly: the same element matrices, summed in
/// another order, so they agree to rounding (1e-13 of the largest entry; a wrong block or
/// sign shows at O(1)).
#[test]
fn block_assembly_equals_the_dense_assembly() {
    for (name, params) in variants() {
        let mut blocks =
            BlockArrow::new(DofMap::new(&params.machine, params.mesh.elements_per_limb));
        let mut worst = 0.0f64;
        for pose in poses(name) {
            assemble_into(&params, &pose, &mut blocks).unwrap();
            let (k, m) = blocks.to_dense();
            let reference = assemble(&params, &pose).unwrap();
            let dk = (&k - &reference.stiffness).amax() / reference.stiffness.amax();
            let dm = (&m - &reference.mass).amax() / reference.mass.amax();
            assert!(
                dk <= 1e-13 && dm <= 1e-13,
                "{name} {pose:?}: dK {dk:e}, dM {dm:e}"
            );
            worst = worst.max(dk).max(dm);
        }
        println!("{name}: block vs dense assembly, largest difference {worst:.1e} of max |A|");
    }
}

/// The structured eigensolver finds the same lowest modes as the dense full solution: the
/// frequencies to 1e-10 relative (both solvers are accurate to about 1e-13 here; 1e-10
/// leaves room for the dense path's rounding over a spectrum spanning 1e9, and a missed or
/// spurious mode shows at 1e-2 or more), the shapes spanning the same space (for a degenerate
/// pair only the pair's span is defined).
#[test]
fn lowest_modes_match_the_dense_solution() {
    for (name, params) in variants() {
        let mut ws = Workspace::new(DofMap::new(&params.machine, params.mesh.elements_per_limb));
        let mut worst = 0.0f64;
        for pose in poses(name) {
            for k in [1, 2, 4] {
                let fast = lowest_modes(&params, &pose, k, &KrylovParams::default(), &mut ws)
                    .unwrap_or_else(|e| panic!("{name} {pose:?} K={k}: {e}"));
                let a = assemble(&params, &pose).unwrap();
                let dense =
                    modal::solve(&a.stiffness, &a.mass, &ModalParams { modes: k + 1 }).unwrap();
                for j in 0..k {
                    let (f, g) = (fast.frequencies_hz[j], dense.frequencies_hz[j]);
                    worst = worst.max(((f - g) / g).abs());
                    assert!(
                        ((f - g) / g).abs() <= 1e-10,
                        "{name} {pose:?} K={k} mode {}: {f} vs {g}",
                        j + 1
                    );
                }
                // Shapes: M-orthonormal, and each inside the span of the dense modes within
                // 1e-6 relative in frequency of it (its cluster).
                let m = &a.mass;
                for j in 0..k {
                    let x = fast.shapes.column(j);
                    let eta = (x.transpose() * m * x)[0];
                    assert!((eta - 1.0).abs() <= 1e-9, "{name}: modal mass {eta}");
                    let fj = fast.frequencies_hz[j];
                    let projection: f64 = (0..k + 1)
                        .filter(|&i| (dense.frequencies_hz[i] - fj).abs() <= 1e-6 * fj)
                        .map(|i| (dense.shapes.column(i).transpose() * m * x)[0].powi(2))
                        .sum();
                    // 1 - |P x|^2 is the squared sine of the angle to the cluster's span:
                    // 1e-8 means an angle under 1e-4 rad; a wrong mode gives O(1).
                    assert!(
                        1.0 - projection <= 1e-8,
                        "{name} {pose:?} mode {}: projection {projection}",
                        j + 1
                    );
                }
            }
        }
        println!("{name}: structured vs dense frequencies, largest difference {worst:.1e}");
    }
}

/// An unreachable pose is refused as the dense assembly refuses it.
#[test]
fn unreachable_pose_is_refused() {
    let params = Params::prototype();
    let mut ws = Workspace::new(DofMap::new(&params.machine, params.mesh.elements_per_limb));
    let pose = pose_deg_mm(0.0, 0.0, 1300.0);
    let fast = lowest_modes(&params, &pose, 2, &KrylovParams::default(), &mut ws).unwrap_err();
    assert_eq!(fast, assemble(&params, &pose).unwrap_err());
}

/// The map's settings (residual 1e-6, the shift from its first point, the platform start)
/// give the dense solution's frequencies at every point of a grid, for the prototype and for
/// the soft variant whose f1 varies by 20 % over the plane (where the shift can exceed a
/// point's omega_1^2 and the solver must fall back), and for the 3-PRS. 1e-10: the frequencies' error goes as
/// the residual squared (1e-12); a wrong or missed mode shows at 1e-2.
#[test]
fn map_frequencies_match_the_dense_solution() {
    use covalid_model::workplane::{Grid, frequencies};
    for (name, params) in variants()
        .into_iter()
        .filter(|(name, _)| ["prototype", "free R axis", "3-PRS"].contains(name))
    {
        for z_m in [0.775, 0.6] {
            let points = Grid {
                z_m,
                theta_max_rad: 40f64.to_radians(),
                points_per_side: 9,
            }
            .points()
            .unwrap();
            let map = frequencies(
                &params,
                &points,
                3,
                &KrylovParams::frequencies_only(),
                &|| {},
            )
            .unwrap();
            for (p, f) in points.iter().zip(&map) {
                let a = assemble(&params, &p.pose).unwrap();
                let dense = modal::solve(&a.stiffness, &a.mass, &ModalParams { modes: 3 }).unwrap();
                for (j, (fj, g)) in f.iter().zip(&dense.frequencies_hz).enumerate() {
                    assert!(
                        ((fj - g) / g).abs() <= 1e-10,
                        "{name} {p:?} mode {}: {fj} vs {g}",
                        j + 1
                    );
                }
            }
        }
    }
}

/// Designs where the start block could miss a mode or the shift could pass the first
/// eigenvalue: an exactly symmetric platform (I_pu0 = I_pv0) whose torsion about w is the
/// lowest mode (a heavy I_pw0), at the symmetric home pose, for K = 1 and 2 with the map's
/// settings; a shift forced above omega_1^2 (1.5 times, and just above it); and K = 1 at the
/// prototype's home pose, where modes 1 and 2 are 5.4e-5 apart. Each against the dense path
/// to 1e-10 (see `lowest_modes_match_the_dense_solution`).
#[test]
fn symmetric_designs_and_bad_shifts_still_give_the_lowest_modes() {
    let mut torsion = Params::prototype();
    torsion.machine.platform.inertia_kg_m2 = nalgebra::Vector3::new(3.7, 3.7, 400.0);
    let proto = Params::prototype();
    let home = pose_deg_mm(0.0, 0.0, 775.0);
    let dense = |p: &Params, k: usize| {
        let a = assemble(p, &home).unwrap();
        modal::solve(&a.stiffness, &a.mass, &ModalParams { modes: k }).unwrap()
    };
    let reference = dense(&torsion, 3);
    // The case must be what it claims: torsion (platform rotation about z) is mode 1.
    let p = DofMap::new(&torsion.machine, torsion.mesh.elements_per_limb).platform();
    let shape = reference.shape(0);
    assert!(shape[p + 5].abs() > 10.0 * shape[p].abs().max(shape[p + 1].abs()));
    let w1 = reference.eigenvalues[0];
    let proto_w1 = dense(&proto, 1).eigenvalues[0];
    let cases: Vec<(&str, Params, usize, KrylovParams)> = vec![
        (
            "torsion K=1",
            torsion.clone(),
            1,
            KrylovParams::frequencies_only(),
        ),
        (
            "torsion K=2",
            torsion.clone(),
            2,
            KrylovParams::frequencies_only(),
        ),
        (
            "shift 1.5 w1^2",
            torsion,
            2,
            KrylovParams {
                shift: 1.5 * w1,
                ..KrylovParams::frequencies_only()
            },
        ),
        (
            "shift just above w1^2",
            proto.clone(),
            2,
            KrylovParams {
                shift: proto_w1 * (1.0 + 1e-9),
                ..KrylovParams::frequencies_only()
            },
        ),
        ("prototype K=1", proto, 1, KrylovParams::frequencies_only()),
    ];
    for (name, params, k, settings) in cases {
        let mut ws = Workspace::new(DofMap::new(&params.machine, params.mesh.elements_per_limb));
        let fast = lowest_modes(&params, &home, k, &settings, &mut ws).unwrap();
        let d = dense(&params, k);
        for (j, (f, g)) in fast
            .frequencies_hz
            .iter()
            .zip(&d.frequencies_hz)
            .enumerate()
        {
            assert!(
                ((f - g) / g).abs() <= 1e-10,
                "{name} mode {}: {f} vs {g}",
                j + 1
            );
        }
    }
}
