//! Eq. 15 (`sensitivity::frequency_sensitivities`, the corrected form of spec §6) against
//! central finite differences of the re-solved eigenproblem, for every parameter of the
//! prototype (shared by the three limbs, and of one limb alone), the sum rule of a shared
//! parameter over the limbs, and the degeneracy flag that says where Eq. 15 does not apply.
//!
//! Quantity compared: the normalised sensitivity S_j = (v / f_j) df_j/dv (relative change of
//! f_j per relative change of v; v = 1 in the parameter's unit for a parameter at zero: m_c,
//! a coordinate, a product of inertia).
//! Every |S_j| here is below 1, so one absolute tolerance fits all parameters, including
//! those with no effect on the low modes (see `sensitivities_match_central_differences`).

// Mode loops index several parallel per-mode arrays at once; an index reads clearer.
#![allow(clippy::needless_range_loop)]

use crate::common::a3;
use covalid_model::{
    ModalParams, Params, Pose, analyze,
    params::pose_deg_mm,
    sensitivity::{
        JointRef, LimbScalar, LimbSet, Parameter, degenerate_modes, frequency_sensitivities,
    },
};

const MODES: usize = 6;

/// Relative finite-difference step (absolute 1e-4 for a parameter at zero).
const H_REL: f64 = 1e-4;

fn params(free_about_revolute_axis: bool) -> Params {
    a3(free_about_revolute_axis)
}

/// Frequencies and the mesh split n_AB of each limb at `pose`.
fn solve(p: &Params, pose: &Pose) -> (Vec<f64>, Vec<usize>) {
    let a = analyze(p, pose, &ModalParams { modes: MODES }).unwrap();
    (
        a.modes.frequencies_hz,
        a.assembly.meshes.iter().map(|m| m.elements_ab).collect(),
    )
}

/// The parameters of the comparison: the platform's, every scalar of the limbs shared by all
/// three (`LimbSet(0b111)`: the old A3 parameters such as r_b or k_S1x are these, one value
/// for the three limbs), and every scalar of limb 2 alone (`LimbSet::one(1)`), which breaks
/// the symmetry. Not shared: the placement angle, which the three limbs do not share (one
/// value for all would stack them).
fn parameters(p: &Params) -> Vec<Parameter> {
    let all = Parameter::all(p);
    let shared = all.iter().filter_map(|q| match *q {
        Parameter::Platform(_) => Some(*q),
        Parameter::Limbs { limbs, scalar } if limbs == LimbSet::one(0) => {
            (scalar != LimbScalar::Angle).then_some(Parameter::Limbs {
                limbs: LimbSet(0b111),
                scalar,
            })
        }
        Parameter::Limbs { .. } => None,
    });
    let limb_2 = all
        .iter()
        .copied()
        .filter(|q| matches!(q, Parameter::Limbs { limbs, .. } if *limbs == LimbSet::one(1)));
    shared.chain(limb_2).collect()
}

/// Eq. 15 against central differences of re-solved frequencies for `parameters` at `pose`:
/// per parameter and mode (S(Eq. 15), S(FD)), asserting that the mesh split does not move
/// across the step.
fn compare(p: &Params, pose: &Pose, parameters: &[Parameter]) -> Vec<(Parameter, Vec<(f64, f64)>)> {
    let a = analyze(p, pose, &ModalParams { modes: MODES }).unwrap();
    let f0 = &a.modes.frequencies_hz;
    let split: Vec<usize> = a.assembly.meshes.iter().map(|m| m.elements_ab).collect();
    let sens = frequency_sensitivities(p, pose, &a.assembly.mass, &a.modes, parameters).unwrap();
    sens.iter()
        .map(|s| {
            let v = s.parameter.get(p);
            assert_eq!(s.value, v);
            let v_ref = if v == 0.0 { 1.0 } else { v.abs() };
            let h = H_REL * v_ref;
            let (mut plus, mut minus) = (p.clone(), p.clone());
            s.parameter.set(&mut plus, v + h);
            s.parameter.set(&mut minus, v - h);
            let (fp, split_p) = solve(&plus, pose);
            let (fm, split_m) = solve(&minus, pose);
            assert_eq!(
                (&split_p, &split_m),
                (&split, &split),
                "{:?}: mesh jump",
                s.parameter
            );
            let per_mode = (0..MODES)
                .map(|j| {
                    let s_fd = (fp[j] - fm[j]) / (2.0 * h) * v_ref / f0[j];
                    let s_15 = s.dfreq_hz[j] * v_ref / f0[j];
                    (s_15, s_fd)
                })
                .collect();
            (s.parameter, per_mode)
        })
        .collect()
}

/// At the tilted pose psi = 30 deg, theta = 25 deg, z = 775 mm (the lowest six modes are
/// simple there: `degenerate_modes` flags none, the closest pair is 1.9 % apart), for both
/// R-joint options and every parameter of `parameters` (the platform's 10, the limbs' 32
/// shared by all three, limb 2's 33 alone; one fewer of each limb kind with the free R axis,
/// whose k_r2x is not a parameter then), Eq. 15 agrees with the central difference
/// (f(v + h) - f(v - h)) / 2h of the frequencies re-solved at v +- h, h = 1e-4 v.
///
/// Step and tolerance. Error budget of the comparison, in S (measured values at this pose):
/// - truncation of the central difference, O(h^2): measured by repeating with h = 1e-3 v,
///   where the differences grow 100-fold; at h = 1e-4 v it is <= 3.3e-7 (section.w1, whose
///   effect runs through the thin walls, t = 10 mm: h / t = 2e-3) and <= 1e-7 for the rest;
/// - rounding of the difference: the eigenvalues carry ~1e-13 relative error, divided by
///   2h / v = 2e-4: ~1e-9;
/// - Eq. 15's own rounding: its dK/dv, dM/dv are now exact (unit matrices) for the
///   parameters K and M are linear in (springs, masses, E, rho, platform mass and inertia),
///   and 1e-6-step central differences of the assembled matrices, contracted with phi, for
///   the rest (geometry, section, nu, the platform's centre of mass); floor ~5e-8 for those.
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
    let pose = pose_deg_mm(30.0, 25.0, 775.0);
    // The worst agreement, of the parameters whose matrix derivatives are exact (linear) and
    // of the others.
    let mut worst = [(0.0f64, String::new()), (0.0f64, String::new())];
    let mut failures = Vec::new();
    for free in [false, true] {
        let p = params(free);
        let a = analyze(&p, &pose, &ModalParams { modes: MODES }).unwrap();
        assert_eq!(
            degenerate_modes(&a.modes),
            vec![false; MODES],
            "modes must be simple"
        );
        let list = parameters(&p);
        assert_eq!(list.len(), if free { 10 + 31 + 32 } else { 10 + 32 + 33 });
        for (parameter, per_mode) in compare(&p, &pose, &list) {
            for (j, (s_15, s_fd)) in per_mode.into_iter().enumerate() {
                let err = (s_fd - s_15).abs();
                let line = format!(
                    "free={free} {parameter:?} mode {}: S(Eq. 15) = {s_15:+.6e}, S(FD) = \
                     {s_fd:+.6e}, |diff| = {err:.1e}",
                    j + 1
                );
                let class = usize::from(!parameter.is_linear());
                if err > worst[class].0 {
                    worst[class] = (err, line.clone());
                }
                if err > 1e-6 {
                    failures.push(line);
                }
            }
        }
    }
    println!("worst agreement, exact matrix derivatives: {}", worst[0].1);
    println!(
        "worst agreement, differenced matrix derivatives: {}",
        worst[1].1
    );
    assert!(
        failures.is_empty(),
        "Eq. 15 disagrees with central differences:\n{}",
        failures.join("\n")
    );
}

/// One limb's parameter and a parameter all three share (the A3's short-axis x component of
/// the platform (S) joint, k_S1x: `Spring { joint: Platform, rotational: false, component:
/// 0, axis: 0 }`), at the tilted pose of the test above:
///
/// 1. limb 2's own k_S1x: Eq. 15 against central differences of the frequencies re-solved
///    with limb 2's value alone at v +- h (h = 1e-4 v), to 1e-6 in S, the budget above (its
///    matrix derivative is exact, so the budget is the difference's truncation, <= 1e-7 for
///    the springs, and rounding, ~1e-9);
/// 2. the shared k_S1x (all three limbs' value at once): the same, to the same tolerance;
/// 3. the shared derivative equals the sum of the three per-limb ones: it is, by the chain
///    rule (the shared value enters each limb alone), and in the model the shared unit matrix
///    is the sum of the three limbs' blocks, so Eq. 15's quadratic forms add up: to rounding
///    of a sum of three O(1) terms in S, 1e-12 absolute (measured below 1e-15); a shared
///    parameter that reached one limb only, or one limb twice, would miss by O(S) ~ 0.1.
///
/// Printed: the three per-limb values, their sum and the shared value, per mode.
#[test]
fn a_shared_parameter_is_the_sum_of_the_per_limb_ones() {
    let pose = pose_deg_mm(30.0, 25.0, 775.0);
    let p = params(false);
    let scalar = LimbScalar::Spring {
        joint: JointRef::Platform,
        rotational: false,
        component: 0,
        axis: 0,
    };
    let per_limb: Vec<Parameter> = (0..3)
        .map(|i| Parameter::Limbs {
            limbs: LimbSet::one(i),
            scalar,
        })
        .collect();
    let shared = Parameter::Limbs {
        limbs: LimbSet(0b111),
        scalar,
    };
    let mut list = per_limb.clone();
    list.push(shared);
    let result = compare(&p, &pose, &list);
    // FD against Eq. 15, for limb 2 alone and the shared value (the other two per-limb values
    // are checked as well: they cost nothing more).
    for (parameter, per_mode) in &result {
        for (j, (s_15, s_fd)) in per_mode.iter().enumerate() {
            assert!(
                (s_15 - s_fd).abs() <= 1e-6,
                "{parameter:?} mode {}: S(Eq. 15) {s_15:e}, S(FD) {s_fd:e}",
                j + 1
            );
        }
    }
    let mut worst_sum = 0.0f64;
    for j in 0..MODES {
        let parts: Vec<f64> = result[..3].iter().map(|(_, m)| m[j].0).collect();
        let sum: f64 = parts.iter().sum();
        let total = result[3].1[j].0;
        println!(
            "mode {}: S per limb {:+.6e} {:+.6e} {:+.6e}, sum {sum:+.9e}, shared {total:+.9e} \
             (FD {:+.9e})",
            j + 1,
            parts[0],
            parts[1],
            parts[2],
            result[3].1[j].1
        );
        worst_sum = worst_sum.max((sum - total).abs());
        assert!(
            (sum - total).abs() <= 1e-12,
            "mode {}: sum {sum:e}, shared {total:e}",
            j + 1
        );
    }
    println!("largest |sum of per-limb S - shared S|: {worst_sum:.1e}");
}

/// The 3-PRS of `common::three_prs` (rails, carriages), at the same tilted pose (its lowest
/// six modes simple there: 36.3, 38.2, 73.2, 157.5, 170.0, 171.0 Hz), for every parameter of
/// the platform and every scalar of its limbs shared by all three (the angle excepted, as
/// above; 51 in all): the rails' origins and springs, the carriages' masses and inertias
/// among them. Eq. 15 against central differences to 1e-6 in S, the budget of
/// `sensitivities_match_central_differences` (the rail limbs' meshes are n equal elements, so
/// there is no split to hold). Measured: worst 4.4e-7, the section's w1 again.
#[test]
fn three_prs_sensitivities_match_central_differences() {
    let pose = pose_deg_mm(30.0, 25.0, 775.0);
    let p = crate::common::params_of(crate::common::three_prs());
    let a = analyze(&p, &pose, &ModalParams { modes: MODES }).unwrap();
    assert_eq!(degenerate_modes(&a.modes), vec![false; MODES]);
    let list: Vec<Parameter> = parameters(&p)
        .into_iter()
        .filter(|q| !matches!(q, Parameter::Limbs { limbs, .. } if *limbs == LimbSet::one(1)))
        .collect();
    let mut worst = (0.0f64, String::new());
    let mut failures = Vec::new();
    for (parameter, per_mode) in compare(&p, &pose, &list) {
        for (j, (s_15, s_fd)) in per_mode.into_iter().enumerate() {
            let err = (s_fd - s_15).abs();
            let line = format!(
                "{parameter:?} mode {}: S(Eq. 15) = {s_15:+.6e}, S(FD) = {s_fd:+.6e}, |diff| = \
                 {err:.1e}",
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
    println!(
        "3-PRS, {} parameters; worst agreement: {}",
        list.len(),
        worst.1
    );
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
    let home = pose_deg_mm(0.0, 0.0, 775.0);
    for free in [false, true] {
        let mut p = params(free);
        p.machine.platform.inertia_kg_m2.y = p.machine.platform.inertia_kg_m2.x;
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
            &pose_deg_mm(30.0, 25.0, 775.0),
            &ModalParams { modes: MODES },
        )
        .unwrap();
        assert_eq!(degenerate_modes(&tilted.modes), vec![false; MODES]);
    }
}
