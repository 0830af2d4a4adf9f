//! Eq. 15's matrix derivatives: the exact ones (`sensitivity::matrix_derivative(.., exact:
//! true)`, the unit matrix of a parameter assembled on its own DOFs) against central
//! differences of the whole assembly (`exact: false`: K and M re-assembled at v +- h,
//! h = 1e-6 |v|, or 1e-6 for v = 0, with the mesh split held), for every parameter K and M
//! are linear in (`Parameter::is_linear`): every spring component of every joint (through the
//! series rule's derivative, (k / k_c)^2) and rail, every lumped mass (joints, stations,
//! carriages), the carriages' inertias, E, rho, and the platform's mass, inertia and products
//! of inertia. On three machines, so that each kind of block is met: the A3 prototype (S and
//! R joints, its motor at 0 kg), the 3-PRS of `common` (rails, carriages, a node-to-node
//! carriage joint) and the Exechon-like 2UPR-SPR (U and R joints with rotational springs in
//! their own rotation frames), each at a tilted pose, where every frame is oblique.
//!
//! Tolerance, entry by entry. Where K (or M) is affine in v the difference is exact in exact
//! arithmetic; a series spring k = (1/k_c + c)^-1 is not, but its central difference's
//! truncation is h^2 k''' / 6 ~ (h / k_c)^2 = 1e-12 relative. What is left is rounding: each
//! entry of K(v +- h) carries an absolute error of a few eps times the size of the terms it is
//! summed from, A_ij (see `absolute_sums`: the contributions that meet there, most of them,
//! the beams', independent of v, but a changed summand changes the rounding of the sum), so
//! the difference is off by up to c eps A_ij / h. Asserted: |dK_fd - dK_exact|_ij <= 16 eps A_ij / h +
//! 1e-10 |dK_exact|_ij (c = 16 for a sum of a few contributions, each a product of a dozen
//! terms; measured: the largest error is 1.2 eps A_ij / h, the 3-PRS's density, 1.0 the A3's
//! E, 0.9 the Exechon's density; printed). In relative terms the differences are off by up to
//! 5e-5 of the largest exact entry: the A3's S-joint short-axis x component (31.4 N/um, step
//! h = 31.4 N/m) meets beam terms EA / l ~ 1e10 N/m at node A_i, so eps A_ij / h ~ 1e-7
//! against a derivative of (k / k_c)^2 = 0.94. That is the differences' resolution, which the
//! exact derivatives do not have, not a loose test. Also asserted: the exact derivative is
//! not zero (each parameter reaches K or M), and a parameter that is not linear is refused
//! for the exact form.

use crate::common::{exechon, params_of, three_prs};
use covalid_model::{
    ModelError, Params, Pose, assemble,
    params::pose_deg_mm,
    sensitivity::{Parameter, matrix_derivative},
};
use nalgebra::DMatrix;

/// The scale of the rounding of each assembled entry of K and of M: the sum over the
/// assembly's contributions c of sqrt(|c_ii| |c_jj|) (and |c_ij| if larger). Each contribution
/// is positive semi-definite and a product such as R I R^T or T^T k T, whose entries are sums of
/// terms bounded, by Cauchy-Schwarz, by sqrt(c_ii c_jj): an entry that cancels inside its own
/// contribution (an off-diagonal of R I R^T, say) is still computed from terms of that size.
fn absolute_sums(p: &Params, pose: &Pose) -> (DMatrix<f64>, DMatrix<f64>) {
    let a = assemble(p, pose).unwrap();
    let n = a.dofs.len();
    let (mut k, mut m) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
    for c in &a.contributions {
        let target = match c.kind {
            covalid_model::assembly::MatrixKind::Stiffness => &mut k,
            covalid_model::assembly::MatrixKind::Mass => &mut m,
            covalid_model::assembly::MatrixKind::Damping => continue,
        };
        for (r, &dr) in c.dofs.iter().enumerate() {
            for (s, &ds) in c.dofs.iter().enumerate() {
                let diagonal = (c.matrix[(r, r)] * c.matrix[(s, s)]).abs().sqrt();
                target[(dr, ds)] += diagonal.max(c.matrix[(r, s)].abs());
            }
        }
    }
    (k, m)
}

/// The FD step `matrix_derivative` takes (its documented rule).
fn step(v: f64) -> f64 {
    if v == 0.0 { 1e-6 } else { 1e-6 * v.abs() }
}

#[test]
fn exact_matrix_derivatives_match_finite_differences() {
    let pose = pose_deg_mm(30.0, 25.0, 775.0);
    for (name, p) in [
        ("A3", Params::prototype()),
        ("3-PRS", params_of(three_prs())),
        ("Exechon", params_of(exechon())),
    ] {
        let (abs_k, abs_m) = absolute_sums(&p, &pose);
        let linear: Vec<Parameter> = Parameter::all(&p)
            .into_iter()
            .filter(|q| q.is_linear())
            .collect();
        let (mut worst, mut worst_at) = (0.0f64, String::new());
        let mut relative = 0.0f64;
        for &parameter in &linear {
            let h = step(parameter.get(&p));
            let (dk, dm) = matrix_derivative(&p, &pose, parameter, true).unwrap();
            let (fk, fm) = matrix_derivative(&p, &pose, parameter, false).unwrap();
            assert!(
                dk.amax() > 0.0 || dm.amax() > 0.0,
                "{name} {parameter:?}: the exact derivative is zero"
            );
            for (which, exact, fd, abs) in [("K", &dk, &fk, &abs_k), ("M", &dm, &fm, &abs_m)] {
                for i in 0..exact.nrows() {
                    for j in 0..exact.ncols() {
                        let err = (fd[(i, j)] - exact[(i, j)]).abs();
                        let unit = f64::EPSILON * abs[(i, j)] / h;
                        let allowed = 16.0 * unit + 1e-10 * exact[(i, j)].abs();
                        assert!(
                            err <= allowed,
                            "{name} {parameter:?} d{which}/dv ({i}, {j}): exact {:e}, FD {:e}, \
                             error {err:e}, allowed {allowed:e}",
                            exact[(i, j)],
                            fd[(i, j)]
                        );
                        if err > 0.0 {
                            let r = if unit > 0.0 {
                                err / unit
                            } else {
                                f64::INFINITY
                            };
                            if r > worst {
                                worst = r;
                                worst_at = format!("{parameter:?} d{which}/dv ({i}, {j})");
                            }
                        }
                    }
                }
                if exact.amax() > 0.0 {
                    relative = relative.max((fd - exact).amax() / exact.amax());
                }
            }
        }
        println!(
            "{name}: {} linear parameters; largest FD error {worst:.2} x eps A_ij / h (at \
             {worst_at}); largest error relative to max |exact| {relative:.1e}",
            linear.len()
        );
    }
}

/// A parameter K or M is not linear in (a length, a section side, a joint's place, Poisson's
/// ratio, the platform's centre of mass) has no exact form: `exact: true` is refused, by name,
/// and its differences are still available.
#[test]
fn nonlinear_parameters_are_refused_for_the_exact_form() {
    let p = Params::prototype();
    let pose = pose_deg_mm(30.0, 25.0, 775.0);
    let nonlinear: Vec<Parameter> = Parameter::all(&p)
        .into_iter()
        .filter(|q| !q.is_linear())
        .collect();
    assert!(!nonlinear.is_empty());
    for q in nonlinear {
        match matrix_derivative(&p, &pose, q, true) {
            Err(ModelError::InvalidParameter { name, .. }) => assert_eq!(name, "parameter"),
            other => panic!("{q:?}: {other:?}"),
        }
        assert!(matrix_derivative(&p, &pose, q, false).is_ok());
    }
}
