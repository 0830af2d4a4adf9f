//! Eq. 15 (`sensitivity::frequency_sensitivities`, the corrected form of spec §6) against
//! central finite differences of the re-solved eigenproblem, for every parameter of
//! `Parameter::all()`, and the degeneracy flag that says where Eq. 15 does not apply.
//!
//! Quantity compared: the normalised sensitivity S_j = (v / f_j) df_j/dv (relative change of
//! f_j per relative change of v; v = 1 in the parameter's unit for a parameter at zero, m_c).
//! Every |S_j| here is below 1, so one absolute tolerance fits all parameters, including
//! those with no effect on the low modes (see `sensitivities_match_central_differences`).

// Mode loops index several parallel per-mode arrays at once; an index reads clearer.
#![allow(clippy::needless_range_loop)]

use covalid_model::{
    A3Params, ModalParams, Pose, analyze,
    sensitivity::{Parameter, degenerate_modes, frequency_sensitivities},
};

const MODES: usize = 6;

/// Relative finite-difference step (absolute 1e-4 for a parameter at zero).
const H_REL: f64 = 1e-4;

fn params(free_about_revolute_axis: bool) -> A3Params {
    let mut p = A3Params::prototype();
    p.r_joint.free_about_revolute_axis = free_about_revolute_axis;
    p
}

/// Frequencies and the mesh split n_AB of each limb at `pose`.
fn solve(p: &A3Params, pose: &Pose) -> (Vec<f64>, Vec<usize>) {
    let a = analyze(p, pose, &ModalParams { modes: MODES }).unwrap();
    (
        a.modes.frequencies_hz,
        a.assembly.meshes.iter().map(|m| m.elements_ab).collect(),
    )
}

/// At the tilted pose psi = 30 deg, theta = 25 deg, z = 775 mm (the lowest six modes are
/// simple there: `degenerate_modes` flags none, the closest pair is 1.9 % apart), for both
/// R-joint options and every parameter of `Parameter::all()` (32), Eq. 15 agrees with the
/// central difference (f(v + h) - f(v - h)) / 2h of the frequencies re-solved at v +- h,
/// h = 1e-4 v.
///
/// Step and tolerance. Error budget of the comparison, in S (measured values at this pose):
/// - truncation of the central difference, O(h^2): measured by repeating with h = 1e-3 v,
///   where the differences grow 100-fold; at h = 1e-4 v it is <= 3.3e-7 (section.w1, whose
///   effect runs through the thin walls, t = 10 mm: h / t = 2e-3) and <= 1e-7 for the rest;
/// - rounding of the difference: the eigenvalues carry ~1e-13 relative error, divided by
///   2h / v = 2e-4: ~1e-9;
/// - Eq. 15's own rounding: its dK/dv, dM/dv are 1e-6-step differences of the assembled
///   matrices, contracted with phi; floor ~5e-8 (seen as the h-independent part, e.g. for
///   the S-joint springs and E).
///
/// Tolerance 1e-6 absolute in S: above the sum (<= 4e-7) with 2.5x margin; below 1e-6 the
/// two methods cannot be told apart at this step. A sign error, a missing omega^2 on the
/// mass term (the paper's typo) or a factor 2 changes S by O(|S|) ~ 1e-3 to 0.8.
///
/// The geometric parameters also move the mesh split n_AB = round(n d_i / L); the test
/// asserts that it is the same at v + h, v and v - h for every limb, so the difference is of
/// one mesh (it is: n d / L = 5.99, 6.75, 7.57 here, the nearest half-integer 0.07 away,
/// while a relative step of 1e-4 moves n d / L by less than 1e-3).
///
/// Observation (not a defect): material.poisson_ratio and r_joint.rotational.z have S ~ 0
/// (1e-9, 5e-11) for all six modes. G enters only the limbs' torsion, and torsion about the
/// limb axis is decoupled from everything else in this model (S joint free in rotation,
/// R-joint springs diagonal in the limb frame, no rotary inertia in the lumped masses), so no
/// low mode strains it. Both methods agree on that zero.
#[test]
fn sensitivities_match_central_differences() {
    let pose = Pose::from_deg_mm(30.0, 25.0, 775.0);
    let mut worst = (0.0f64, String::new());
    let mut failures = Vec::new();
    for free in [false, true] {
        let p = params(free);
        let a = analyze(&p, &pose, &ModalParams { modes: MODES }).unwrap();
        assert_eq!(
            degenerate_modes(&a.modes),
            vec![false; MODES],
            "modes must be simple"
        );
        let f0 = &a.modes.frequencies_hz;
        let split: Vec<usize> = a.assembly.meshes.iter().map(|m| m.elements_ab).collect();
        let all = Parameter::all();
        assert_eq!(all.len(), 32);
        let sens = frequency_sensitivities(&p, &pose, &a.assembly.mass, &a.modes, &all).unwrap();
        for s in &sens {
            let v = s.parameter.get(&p);
            assert_eq!(s.value, v);
            let v_ref = if v == 0.0 { 1.0 } else { v.abs() };
            let h = H_REL * v_ref;
            let (mut plus, mut minus) = (p, p);
            s.parameter.set(&mut plus, v + h);
            s.parameter.set(&mut minus, v - h);
            let (fp, split_p) = solve(&plus, &pose);
            let (fm, split_m) = solve(&minus, &pose);
            assert_eq!(
                (&split_p, &split_m),
                (&split, &split),
                "{}: mesh jump",
                s.parameter.name()
            );
            for j in 0..MODES {
                let s_fd = (fp[j] - fm[j]) / (2.0 * h) * v_ref / f0[j];
                let s_15 = s.dfreq_hz[j] * v_ref / f0[j];
                let err = (s_fd - s_15).abs();
                let line = format!(
                    "free={free} {} mode {}: S(Eq. 15) = {s_15:+.6e}, S(FD) = {s_fd:+.6e}, \
                     |diff| = {err:.1e}",
                    s.parameter.name(),
                    j + 1
                );
                if err > worst.0 {
                    worst = (err, line.clone());
                }
                if err > 1e-6 {
                    failures.push(line);
                }
            }
        }
    }
    println!("worst agreement: {}", worst.1);
    assert!(
        failures.is_empty(),
        "Eq. 15 disagrees with central differences:\n{}",
        failures.join("\n")
    );
}

/// `degenerate_modes` flags exactly the degenerate pairs. At theta = 0 with Ipu0 = Ipv0 the
/// head is three-fold symmetric and modes (1, 2) and (5, 6) are exact pairs (relative gap
/// ~1e-14), modes 3 and 4 are singlets (gaps > 1e-2): flags [T, T, F, F, T, T], for both
/// R-joint options. With the prototype's Ipu0 != Ipv0 (3.56 vs 3.76 kg m^2) pair (1, 2)
/// splits by 5.4e-5 (5.1e-5 with the free R axis) relative, far above the flag's documented
/// 1e-6 threshold, so it is not flagged; pair (5, 6) splits by 1.1e-5 with k_r2x as listed
/// (not flagged) but by 2.5e-8 with the free R axis (flagged). At the tilted pose of the
/// test above nothing is flagged.
#[test]
fn degenerate_modes_are_flagged_at_the_symmetric_pose() {
    let home = Pose::from_deg_mm(0.0, 0.0, 775.0);
    for free in [false, true] {
        let mut p = params(free);
        p.platform.inertia_kg_m2.y = p.platform.inertia_kg_m2.x;
        let a = analyze(&p, &home, &ModalParams { modes: MODES }).unwrap();
        assert_eq!(
            degenerate_modes(&a.modes),
            vec![true, true, false, false, true, true],
            "free={free}: frequencies {:?}",
            a.modes.frequencies_hz
        );

        let a = analyze(&params(free), &home, &ModalParams { modes: MODES }).unwrap();
        let f = &a.modes.frequencies_hz;
        let gaps: Vec<f64> = f.windows(2).map(|w| (w[1] - w[0]) / w[0]).collect();
        let gaps_txt: Vec<String> = gaps.iter().map(|g| format!("{g:.1e}")).collect();
        println!("free={free}: prototype at home, relative gaps {gaps_txt:?}");
        // Pair (1, 2) is split well beyond the threshold in both options; pair (5, 6) only
        // with k_r2x as listed: with the R joint free about its axis that pair is a limb
        // mode in which the platform hardly moves, so its inertia asymmetry splits it by
        // 2.5e-8 only, and it stays flagged.
        assert!(gaps[0] > 10.0 * covalid_model::sensitivity::DEGENERACY_TOLERANCE);
        let expected = if free {
            vec![false, false, false, false, true, true]
        } else {
            vec![false; MODES]
        };
        assert_eq!(degenerate_modes(&a.modes), expected, "free={free}: {f:?}");

        let tilted = analyze(
            &params(free),
            &Pose::from_deg_mm(30.0, 25.0, 775.0),
            &ModalParams { modes: MODES },
        )
        .unwrap();
        assert_eq!(degenerate_modes(&tilted.modes), vec![false; MODES]);
    }
}
