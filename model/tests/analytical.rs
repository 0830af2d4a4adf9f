//! The 12-DOF beam element alone (`beam::local_matrices` + `beam::to_global`) against closed
//! forms of straight uniform beams (spec §9, "The element alone reproduces the analytic
//! Euler-Bernoulli cantilever and free-free beam frequencies"), plus the Timoshenko option.
//!
//! Every beam here is assembled by hand in this file from the public element API, so the
//! tests check the element and the frame transform, not the A3 assembly.
//!
//! The reference values are continuum closed forms (Euler-Bernoulli characteristic equations
//! solved by Newton to machine precision, the Timoshenko frequency equation of a simply
//! supported beam) and, for the bar-like families (axial, torsion), the exact *discrete*
//! eigenvalues of linear two-node elements with consistent mass, which the FE model must
//! reproduce to rounding.
//!
//! Tolerances: the FE error of the consistent-mass element against the continuum is not
//! rounding, it is discretisation error with a known sign (Rayleigh-Ritz: from above) and a
//! known order (O(h^4) in frequency for the cubic Hermite bending element, O(h^2) for the
//! linear bar and torsion elements). So each continuum comparison asserts (a) the sign, (b)
//! the size, as a ratio to the known leading error term of the element (with a stated band
//! around the measured ratio), and (c) the order, by halving h. Eigensolver rounding is far
//! below all of these (measured 1e-15 to 2e-11 relative in the discrete bar comparisons).

// Mode loops index several parallel per-mode arrays at once; an index reads clearer.
#![allow(clippy::needless_range_loop)]

use std::f64::consts::PI;

use covalid_model::{
    ModalParams,
    beam::{BeamSection, local_matrices, to_global},
    modal,
};
use nalgebra::{DMatrix, DVector, Matrix3, Rotation3, SymmetricEigen, Vector3};

const E: f64 = 210e9;
const NU: f64 = 0.3;
const RHO: f64 = 7850.0;

/// A thin-walled-box-like section with clearly different I2, I3 and J, so that the bending
/// planes, torsion and the axial family do not coincide in frequency (a coincidence between
/// families would let the eigensolver mix their shapes and spoil the classification).
fn slender_section() -> BeamSection {
    BeamSection {
        youngs_modulus_pa: E,
        shear_modulus_pa: E / (2.0 * (1.0 + NU)),
        density_kg_per_m3: RHO,
        area_m2: 6.4e-3,
        i2_m4: 4.0e-5,
        i3_m4: 1.5e-5,
        torsion_constant_m4: 3.3e-5,
        polar_m4: 5.5e-5,
        shear_coefficients: None,
    }
}

/// An arbitrary proper rotation whose rows are the element axes e1, e2, e3 in global
/// components, far from any coordinate axis, so that every entry of the transform matters.
fn tilted_frame() -> Matrix3<f64> {
    let r = Rotation3::from_euler_angles(0.3, -0.7, 1.1).into_inner();
    // Rows of lambda are e1, e2, e3: take the columns of a rotation as the axes.
    r.transpose()
}

/// Which physical family a DOF of the local element frame belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Family {
    Axial,
    /// Deflection along e2 (v, theta3): bending with I2.
    Bending2,
    /// Deflection along e3 (w, theta2): bending with I3.
    Bending3,
    Torsion,
}

/// Local DOF k (0..6) of a node -> family.
fn family_of(k: usize) -> Family {
    match k {
        0 => Family::Axial,
        1 | 5 => Family::Bending2,
        2 | 4 => Family::Bending3,
        _ => Family::Torsion,
    }
}

/// A straight uniform beam of `n` equal elements of total length `length`, element frame
/// rows `lambda`. Returns (K global, M global, M local) over all 6 (n + 1) DOFs; the local
/// mass is the same beam assembled without the transform, used only to classify modes.
fn straight_beam(
    s: &BeamSection,
    n: usize,
    length: f64,
    lambda: &Matrix3<f64>,
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let size = 6 * (n + 1);
    let (mut k, mut m, mut m_local) = (
        DMatrix::zeros(size, size),
        DMatrix::zeros(size, size),
        DMatrix::zeros(size, size),
    );
    let (ke, me) = local_matrices(s, length / n as f64);
    let (kg, mg) = (to_global(&ke, lambda), to_global(&me, lambda));
    for e in 0..n {
        let o = 6 * e;
        for a in 0..12 {
            for b in 0..12 {
                k[(o + a, o + b)] += kg[(a, b)];
                m[(o + a, o + b)] += mg[(a, b)];
                m_local[(o + a, o + b)] += me[(a, b)];
            }
        }
    }
    (k, m, m_local)
}

/// Delete the rows and columns `fixed` (sorted or not).
fn reduce(a: &DMatrix<f64>, fixed: &[usize]) -> DMatrix<f64> {
    let keep: Vec<usize> = (0..a.nrows()).filter(|i| !fixed.contains(i)).collect();
    DMatrix::from_fn(keep.len(), keep.len(), |i, j| a[(keep[i], keep[j])])
}

/// Re-insert zeros at the fixed DOFs.
fn expand(phi: &DVector<f64>, fixed: &[usize], size: usize) -> DVector<f64> {
    let mut out = DVector::zeros(size);
    let mut it = phi.iter();
    for i in 0..size {
        if !fixed.contains(&i) {
            out[i] = *it.next().unwrap();
        }
    }
    out
}

/// The family of a global mode shape: rotate every node's translations and rotations into the
/// element frame and split the kinetic energy over the families with the local mass matrix.
/// Returns the family and its energy share; the families decouple exactly for a straight
/// uniform beam, so a correct element and transform give a share of 1 to rounding.
fn classify(phi: &DVector<f64>, lambda: &Matrix3<f64>, m_local: &DMatrix<f64>) -> (Family, f64) {
    let nodes = phi.len() / 6;
    let mut local = DVector::zeros(phi.len());
    for node in 0..nodes {
        for block in [0, 3] {
            let o = 6 * node + block;
            let g = Vector3::new(phi[o], phi[o + 1], phi[o + 2]);
            local.fixed_rows_mut::<3>(o).copy_from(&(lambda * g));
        }
    }
    let total = local.dot(&(m_local * &local));
    let mut best = (Family::Axial, f64::NEG_INFINITY);
    for fam in [
        Family::Axial,
        Family::Bending2,
        Family::Bending3,
        Family::Torsion,
    ] {
        let masked = DVector::from_fn(local.len(), |i, _| {
            if family_of(i % 6) == fam {
                local[i]
            } else {
                0.0
            }
        });
        let share = masked.dot(&(m_local * &masked)) / total;
        if share > best.1 {
            best = (fam, share);
        }
    }
    best
}

/// Frequencies (rad/s) per family, ascending, of the beam with `fixed` DOFs removed, solved
/// by `modal::solve` for all its modes, and the largest eigenvalue (the scale of the
/// eigensolver's rounding, eps * lambda_max in absolute terms). Asserts that every mode is
/// pure (one family holds all but 1e-8 of its kinetic energy: the families are exactly
/// decoupled, so only rounding may leak; measured leak < 1e-15).
fn family_frequencies(
    k: &DMatrix<f64>,
    m: &DMatrix<f64>,
    m_local: &DMatrix<f64>,
    fixed: &[usize],
    lambda: &Matrix3<f64>,
) -> (Vec<(Family, f64)>, f64) {
    let (kr, mr) = (reduce(k, fixed), reduce(m, fixed));
    let sol = modal::solve(&kr, &mr, &ModalParams { modes: kr.nrows() }).unwrap();
    let families = (0..sol.len())
        .map(|j| {
            let phi = expand(&sol.shape(j), fixed, k.nrows());
            let (fam, share) = classify(&phi, lambda, m_local);
            assert!(
                share > 1.0 - 1e-8,
                "mode {j} is not pure: {fam:?} holds only {share}"
            );
            (fam, sol.eigenvalues[j].sqrt())
        })
        .collect();
    (families, *sol.eigenvalues.last().unwrap())
}

fn of_family(all: &[(Family, f64)], fam: Family) -> Vec<f64> {
    all.iter()
        .filter(|(f, _)| *f == fam)
        .map(|&(_, w)| w)
        .collect()
}

/// The k-th root (1-based) of `g(x) = cos x cosh x - sign` (sign -1: clamped-free; +1:
/// free-free), by Newton from the asymptotic root (2k - 1) pi / 2 (clamped-free) or
/// (2k + 1) pi / 2 (free-free). g is evaluated as cos x - sign / cosh x to avoid overflow.
fn characteristic_root(k: usize, sign: f64) -> f64 {
    let mut x = if sign < 0.0 {
        (2 * k - 1) as f64
    } else {
        (2 * k + 1) as f64
    } * PI
        / 2.0;
    if sign < 0.0 && k == 1 {
        x = 1.875;
    }
    for _ in 0..60 {
        let g = x.cos() - sign / x.cosh();
        let dg = -x.sin() + sign * x.sinh() / x.cosh().powi(2);
        let step = g / dg;
        x -= step;
        if step.abs() < 1e-15 * x {
            break;
        }
    }
    x
}

/// Exact eigenvalue omega^2 of a chain of linear two-node elements with consistent mass for
/// a wave number `k` (the discrete dispersion relation of the element):
/// omega_h^2 = (6 c^2 / h^2) (1 - cos kh) / (2 + cos kh), c^2 = stiffness / inertia per length.
/// For the fixed-free and fixed-fixed bars the discrete modes are sin(k x_i) with the
/// continuum wave numbers, so this is the FE model's eigenvalue exactly.
fn linear_element_omega(k: f64, h: f64, c2: f64) -> f64 {
    (6.0 * c2 / (h * h) * (1.0 - (k * h).cos()) / (2.0 + (k * h).cos())).sqrt()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b) / b
}

// -------------------------------------------------------------------------------------------
// 1. Euler-Bernoulli cantilever
// -------------------------------------------------------------------------------------------

/// Leading term of the relative frequency error of the consistent-mass cubic Hermite
/// element for a bending wave of wave number beta on elements of length h: (beta h)^4 / 1440
/// (the element's dispersion relation gives omega_h^2 / omega^2 = 1 + (beta h)^4 / 720 +
/// O(h^6)). The measurements below reproduce the coefficient: ratio 0.998 at beta h = 0.094.
fn hermite_leading_error(beta_h: f64) -> f64 {
    beta_h.powi(4) / 1440.0
}

/// Cantilever (node 0 clamped, 6 DOFs removed) of 20 elements in a tilted frame, solved with
/// `modal::solve`.
///
/// Checks, per principal bending plane, the three lowest frequencies against
/// omega = (beta L)^2 sqrt(E I / (rho A L^4)) with beta L the roots of cos cosh = -1
/// (1.8751, 4.6941, 7.8548; computed here to machine precision and checked against those
/// printed digits). Reference: Euler-Bernoulli continuum.
///
/// Tolerance: consistent mass + cubic Hermite is a Rayleigh-Ritz method, so the error is
/// positive, and its leading term is (beta h)^4 / 1440. Measured at N = 20 (L = 1.2 m):
/// +5.36e-8, +2.10e-6, +1.64e-5 for modes 1..3 (identical in both planes: the error depends
/// on beta h only), i.e. 0.998, 0.996, 0.991 times the leading term (the next term is
/// negative). Asserted: err / leading term in [0.95, 1.02] -- this pins the mass matrix, a
/// lumped or mis-weighted mass would change the coefficient by O(1). Order: err(N = 10) /
/// err(N = 20) in [14.5, 16.5] (16 for h^4; measured 15.96, 15.78, 15.55). Rounding is far
/// below the 5e-8 error of mode 1 (see the header).
#[test]
fn cantilever_bending_matches_euler_bernoulli() {
    let s = slender_section();
    let length = 1.2;
    let lambda = tilted_frame();
    let fixed: Vec<usize> = (0..6).collect();
    let mut errors = [[[0.0; 3]; 2]; 2]; // [mesh][plane][mode]
    let mut leading = [[0.0; 3]; 2]; // [mesh][mode]
    for (mesh, n) in [20usize, 10].into_iter().enumerate() {
        let (k, m, m_local) = straight_beam(&s, n, length, &lambda);
        let (all, _) = family_frequencies(&k, &m, &m_local, &fixed, &lambda);
        for (plane, (fam, i)) in [(Family::Bending2, s.i2_m4), (Family::Bending3, s.i3_m4)]
            .into_iter()
            .enumerate()
        {
            let fe = of_family(&all, fam);
            let scale = (E * i / (RHO * s.area_m2 * length.powi(4))).sqrt();
            for mode in 0..3 {
                let bl = characteristic_root(mode + 1, -1.0);
                errors[mesh][plane][mode] = rel(fe[mode], bl * bl * scale);
                leading[mesh][mode] = hermite_leading_error(bl / n as f64);
            }
        }
    }
    // The roots agree with the spec's printed digits.
    for (k, printed) in [(1, 1.8751), (2, 4.6941), (3, 7.8548)] {
        assert!(
            (characteristic_root(k, -1.0) - printed).abs() < 5e-5,
            "root {k}"
        );
    }
    for plane in 0..2 {
        for mode in 0..3 {
            let (e20, e10) = (errors[0][plane][mode], errors[1][plane][mode]);
            let coefficient = e20 / leading[0][mode];
            let ratio = e10 / e20;
            println!(
                "cantilever plane {} mode {}: error N=20 {e20:.3e} ({coefficient:.4} x leading \
                 term), N=10 {e10:.3e}, ratio {ratio:.2}",
                plane + 2,
                mode + 1
            );
            assert!(
                (0.95..1.02).contains(&coefficient),
                "plane {plane} mode {mode}: {e20}"
            );
            assert!(
                (14.5..16.5).contains(&ratio),
                "plane {plane} mode {mode}: ratio {ratio}"
            );
        }
    }
}

/// Same cantilever: the axial (u along e1) and torsional (rotation about e1) families.
/// Reference 1, continuum: omega_k = (2k - 1) pi / (2L) sqrt(E / rho) (axial),
/// (2k - 1) pi / (2L) sqrt(G J / (rho Ip)) (torsion).
/// Reference 2, exact discrete: the linear-element dispersion relation at the same wave
/// numbers, which the FE eigenvalues must equal to rounding.
///
/// Tolerances: continuum error is positive and O(h^2): from the dispersion relation,
/// err = (kh)^2 / 24 (1 + (kh)^2 / 80 + ...); measured at N = 20: 2.57e-4, 2.31e-3, 6.44e-3
/// for k = 1..3, 1.000 to 1.002 times the leading term; asserted err / leading in
/// [1, 1.02] (the discrete check below is the sharp one). Discrete comparison: the
/// eigensolver's absolute error is O(n eps lambda_max), so |lambda - lambda_discrete| <=
/// n eps lambda_max (measured: 7e-15 to 2e-11 relative, against allowed 1e-9 to 1e-7; the
/// torsion modes are the smallest eigenvalues relative to lambda_max).
#[test]
fn cantilever_axial_and_torsion_match_bar_theory() {
    let s = slender_section();
    let (length, n) = (1.2, 20);
    let h = length / n as f64;
    let lambda = tilted_frame();
    let fixed: Vec<usize> = (0..6).collect();
    let (k, m, m_local) = straight_beam(&s, n, length, &lambda);
    let (all, lambda_max) = family_frequencies(&k, &m, &m_local, &fixed, &lambda);
    let rounding = (6 * n) as f64 * f64::EPSILON * lambda_max;
    for (fam, c2) in [
        (Family::Axial, E / RHO),
        (
            Family::Torsion,
            s.shear_modulus_pa * s.torsion_constant_m4 / (RHO * s.polar_m4),
        ),
    ] {
        let fe = of_family(&all, fam);
        for mode in 1..=3 {
            let wave = (2 * mode - 1) as f64 * PI / (2.0 * length);
            let err = rel(fe[mode - 1], wave * c2.sqrt());
            let leading = (wave * h).powi(2) / 24.0;
            let discrete = linear_element_omega(wave, h, c2);
            let gap = (fe[mode - 1].powi(2) - discrete.powi(2)).abs();
            println!(
                "cantilever {fam:?} mode {mode}: continuum error {err:.3e} ({:.3} x leading \
                 term), discrete error {:.1e} (allowed {:.1e})",
                err / leading,
                gap / discrete.powi(2),
                rounding / discrete.powi(2)
            );
            assert!(
                (1.0..1.02).contains(&(err / leading)),
                "{fam:?} mode {mode}: {err}"
            );
            assert!(gap <= rounding, "{fam:?} mode {mode}: discrete gap {gap:e}");
        }
    }
}

// -------------------------------------------------------------------------------------------
// 2. Free-free beam
// -------------------------------------------------------------------------------------------

/// Free-free beam of 20 elements in the tilted frame. `modal::solve` refuses the zero
/// eigenvalues of a free body, so the eigenproblem is solved here directly: M = L L^T
/// (nalgebra Cholesky), C = L^-1 K L^-T, all eigenpairs of C by nalgebra's SymmetricEigen.
///
/// Checks: (a) K annihilates the six exact rigid motions (3 translations, 3 rotations
/// u = omega x r, theta = omega) to rounding; (b) exactly six eigenvalues of C vanish (to
/// rounding) and the seventh does not; (c) the first two elastic bending frequencies in each
/// plane match beta L = 4.7300, 7.8532 (roots of cos cosh = +1, computed to machine
/// precision), and the first free-free torsion and axial frequencies pi/L sqrt(.).
///
/// Tolerances: (a) ||K r|| <= 1e-12 ||K|| ||r||: the rigid motion cancels within every
/// element row, rounding leaves a few eps of the row norm (measured <= 1.1e-17). (b)
/// |lambda_rigid| <= 10 n eps ||C||_F, the backward error of a symmetric eigensolver with a
/// factor 10 (measured <= 1.6e-17 ||C||_F, 6e-5 of the bound), and the seventh eigenvalue is
/// more than 1e3 times that bound (it is 1.5e-7 ||C||_F, 5e5 times the bound). (c) bending as for the cantilever
/// (err / ((beta h)^4 / 1440) in [0.95, 1.02]; measured 0.992, 0.985); axial and torsion
/// error in [1, 1.02] x (kh)^2 / 24 (measured 1.0002) and equal to the discrete dispersion
/// value to n eps lambda_max.
#[test]
fn free_free_beam_has_six_rigid_modes_and_euler_bernoulli_bending() {
    let s = slender_section();
    let (length, n) = (1.2, 20);
    let h = length / n as f64;
    let lambda = tilted_frame();
    let (k, m, m_local) = straight_beam(&s, n, length, &lambda);
    let size = k.nrows();

    // (a) Exact rigid motions, nodes at x_i = i h e1 (global components).
    let e1 = lambda.row(0).transpose();
    let knorm = k.norm();
    for dof in 0..6 {
        let mut r = DVector::zeros(size);
        for node in 0..=n {
            let x = e1 * (node as f64 * h);
            let mut axis = Vector3::zeros();
            axis[dof % 3] = 1.0;
            let (u, th) = if dof < 3 {
                (axis, Vector3::zeros())
            } else {
                (axis.cross(&x), axis)
            };
            r.fixed_rows_mut::<3>(6 * node).copy_from(&u);
            r.fixed_rows_mut::<3>(6 * node + 3).copy_from(&th);
        }
        let res = (&k * &r).norm() / (knorm * r.norm());
        assert!(
            res < 1e-12,
            "rigid motion {dof}: ||K r|| / (||K|| ||r||) = {res:e}"
        );
    }

    // (b) Spectrum of C = L^-1 K L^-T.
    let l = m.clone().cholesky().expect("M is positive definite").l();
    let mut x = k.clone();
    l.solve_lower_triangular_mut(&mut x);
    let mut c = x.transpose();
    l.solve_lower_triangular_mut(&mut c);
    let c = (&c + c.transpose()) * 0.5;
    let cnorm = c.norm();
    let eig = SymmetricEigen::new(c);
    let mut order: Vec<usize> = (0..size).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    let rigid_bound = 10.0 * size as f64 * f64::EPSILON * cnorm;
    let rigid: Vec<f64> = order[..6].iter().map(|&j| eig.eigenvalues[j]).collect();
    println!(
        "free-free: rigid eigenvalues / ||C||_F {:?}; seventh / ||C||_F {:.2e}",
        rigid.iter().map(|v| v / cnorm).collect::<Vec<_>>(),
        eig.eigenvalues[order[6]] / cnorm
    );
    for v in &rigid {
        assert!(v.abs() < rigid_bound, "rigid eigenvalue {v}");
    }
    assert!(
        eig.eigenvalues[order[6]] > 1e3 * rigid_bound,
        "the seventh eigenvalue vanishes"
    );
    let lambda_max = eig.eigenvalues[order[size - 1]];

    // (c) Elastic modes, classified by family.
    let elastic: Vec<(Family, f64)> = order[6..]
        .iter()
        .map(|&j| {
            let mut phi = eig.eigenvectors.column(j).into_owned();
            l.transpose().solve_upper_triangular_mut(&mut phi);
            let (fam, share) = classify(&phi, &lambda, &m_local);
            assert!(share > 1.0 - 1e-8, "elastic mode not pure: {fam:?} {share}");
            (fam, eig.eigenvalues[j].sqrt())
        })
        .collect();
    for (k, printed) in [(1, 4.7300), (2, 7.8532)] {
        assert!(
            (characteristic_root(k, 1.0) - printed).abs() < 5e-5,
            "root {k}"
        );
    }
    for (fam, i) in [(Family::Bending2, s.i2_m4), (Family::Bending3, s.i3_m4)] {
        let fe = of_family(&elastic, fam);
        let scale = (E * i / (RHO * s.area_m2 * length.powi(4))).sqrt();
        for mode in 0..2 {
            let bl = characteristic_root(mode + 1, 1.0);
            let err = rel(fe[mode], bl * bl * scale);
            let coefficient = err / hermite_leading_error(bl / n as f64);
            println!(
                "free-free {fam:?} mode {}: error {err:.3e} ({coefficient:.4} x leading \
                      term)",
                mode + 1
            );
            assert!(
                (0.95..1.02).contains(&coefficient),
                "{fam:?} mode {mode}: {err}"
            );
        }
    }
    let rounding = size as f64 * f64::EPSILON * lambda_max;
    for (fam, c2) in [
        (Family::Axial, E / RHO),
        (
            Family::Torsion,
            s.shear_modulus_pa * s.torsion_constant_m4 / (RHO * s.polar_m4),
        ),
    ] {
        let fe = of_family(&elastic, fam)[0];
        let wave = PI / length;
        let err = rel(fe, wave * c2.sqrt());
        println!("free-free {fam:?} mode 1: error {err:.3e}");
        let leading = (wave * h).powi(2) / 24.0;
        assert!((1.0..1.02).contains(&(err / leading)), "{fam:?}: {err}");
        let discrete = linear_element_omega(wave, h, c2);
        assert!(
            (fe * fe - discrete * discrete).abs() <= rounding,
            "{fam:?} discrete"
        );
    }
}

// -------------------------------------------------------------------------------------------
// 3. Timoshenko
// -------------------------------------------------------------------------------------------

/// A thick solid rectangle, 0.25 m along e2 by 0.15 m along e3, on a 1 m span
/// (L / depth = 4 and 6.7): shear deformation and rotary inertia change the frequencies by
/// percent, far above the discretisation error, so the comparison can tell the theories apart.
fn thick_section(shear: Option<(f64, f64)>) -> BeamSection {
    let (d2, d3) = (0.25, 0.15);
    BeamSection {
        youngs_modulus_pa: E,
        shear_modulus_pa: E / (2.0 * (1.0 + NU)),
        density_kg_per_m3: RHO,
        area_m2: d2 * d3,
        i2_m4: d3 * d2.powi(3) / 12.0,
        i3_m4: d2 * d3.powi(3) / 12.0,
        // Saint-Venant J = beta a b^3 of a rectangle, beta ~ 0.209 for a/b = 1.67; only needs
        // to keep the torsion frequencies clear of the bending ones.
        torsion_constant_m4: 0.209 * d2 * d3.powi(3),
        polar_m4: d2 * d3 * (d2 * d2 + d3 * d3) / 12.0,
        shear_coefficients: shear,
    }
}

/// Smallest root omega^2 of the Timoshenko frequency equation of a simply supported beam for
/// wave number k = n pi / L:
/// EI k^4 - rho A w^2 - (rho I + E I rho / (kappa G)) k^2 w^2 + (rho I rho / (kappa G)) w^4 = 0.
fn timoshenko_omega(s: &BeamSection, i: f64, kappa: f64, k: f64) -> f64 {
    let (e, g, rho, a) = (
        s.youngs_modulus_pa,
        s.shear_modulus_pa,
        s.density_kg_per_m3,
        s.area_m2,
    );
    let qa = rho * i * rho / (kappa * g);
    let qb = rho * a + (rho * i + e * i * rho / (kappa * g)) * k * k;
    let qc = e * i * k.powi(4);
    // Smaller root of qa x^2 - qb x + qc = 0 in the cancellation-free form.
    let w2 = 2.0 * qc / (qb + (qb * qb - 4.0 * qa * qc).sqrt());
    w2.sqrt()
}

/// Simply supported beam: all three translations fixed at both ends, torsion fixed at node 0
/// (otherwise the free rotation about the axis is a zero-frequency mode), bending rotations
/// free. Frame = identity, so the fixed DOFs are the local ones (the transform itself is
/// tested above). Returns the bending frequencies per plane.
fn simply_supported(s: &BeamSection, n: usize, length: f64) -> (Vec<f64>, Vec<f64>) {
    let lambda = Matrix3::identity();
    let (k, m, m_local) = straight_beam(s, n, length, &lambda);
    let last = 6 * n;
    let fixed = [0, 1, 2, 3, last, last + 1, last + 2];
    let (all, _) = family_frequencies(&k, &m, &m_local, &fixed, &lambda);
    (
        of_family(&all, Family::Bending2),
        of_family(&all, Family::Bending3),
    )
}

/// With `shear_coefficients: Some((5/6, 5/6))` (Timoshenko's rectangle value), a simply
/// supported thick beam converges to the exact Timoshenko frequencies for modes n = 1, 2, 3 in
/// both planes (Timoshenko's equation is exact for simple supports: sin(k x) satisfies it
/// mode by mode); the same beam with `None` matches Euler-Bernoulli (n pi / L)^2
/// sqrt(EI / rho A); and the Timoshenko frequencies lie below the Euler-Bernoulli ones by the
/// ratio the closed forms predict (0.911 for mode 1 of the thick plane, 0.61 for its mode 3).
///
/// Tolerances. The Timoshenko element (interdependent interpolation, Przemieniecki /
/// Friedman-Kosmatka consistent mass) has only 4 DOFs per plane for two independent fields
/// (w, psi), so for a thick beam, where the shear parameter per element phi = 12 EI /
/// (kappa G A l^2) is large (78 at N = 20 in plane 2), its frequency error is O(h^2), not
/// O(h^4): measured err(N=10) / err(N=20) = 4.01 to 4.08, errors at N = 20 1.3e-4 to 4.7e-3,
/// positive (Rayleigh-Ritz). So the test asserts (a) err > 0 at N = 10 and 20, (b) the ratio
/// in [3.8, 4.3], and (c) that the limit is the Timoshenko value: the Richardson
/// extrapolation (4 f_20 - f_10) / 3 is within err_20 / 25 of it (measured err_20 / 57 or
/// better: a wrong shear or rotary term would move the limit by O(err) or more).
/// Euler-Bernoulli: error in [0.95, 1.02] x (k h)^4 / 1440, as for the cantilever.
/// "Below EB": t < b for every mode, and the FE ratio t / b equals the exact ratio within
/// 1.2 (err_T + err_EB), the sum of the two measured FE errors with margin.
#[test]
fn simply_supported_thick_beam_matches_timoshenko() {
    let length = 1.0;
    let kappa = 5.0 / 6.0;
    let tim = thick_section(Some((kappa, kappa)));
    let eb = thick_section(None);
    let (t2_10, t3_10) = simply_supported(&tim, 10, length);
    let (t2, t3) = simply_supported(&tim, 20, length);
    let (b2, b3) = simply_supported(&eb, 20, length);
    for (plane, i, t10, t, b) in [
        (2, tim.i2_m4, &t2_10, &t2, &b2),
        (3, tim.i3_m4, &t3_10, &t3, &b3),
    ] {
        for mode in 1..=3 {
            let j = mode - 1;
            let k = mode as f64 * PI / length;
            let exact_t = timoshenko_omega(&tim, i, kappa, k);
            let exact_b = k * k * (E * i / (RHO * tim.area_m2)).sqrt();
            let (et10, et) = (rel(t10[j], exact_t), rel(t[j], exact_t));
            let richardson = rel((4.0 * t[j] - t10[j]) / 3.0, exact_t);
            let eb_err = rel(b[j], exact_b);
            let eb_coefficient = eb_err / hermite_leading_error(k * length / 20.0);
            println!(
                "SS plane {plane} mode {mode}: Timoshenko err N=10 {et10:.3e}, N=20 {et:.3e} \
                 (ratio {:.3}), Richardson {richardson:.2e}; EB err {eb_err:.3e} \
                 ({eb_coefficient:.4} x leading); exact T/EB {:.4}",
                et10 / et,
                exact_t / exact_b
            );
            assert!(
                et10 > 0.0 && et > 0.0,
                "plane {plane} mode {mode}: below the exact value"
            );
            assert!(
                (3.8..4.3).contains(&(et10 / et)),
                "plane {plane} mode {mode}: order"
            );
            assert!(
                richardson.abs() < et / 25.0,
                "plane {plane} mode {mode}: wrong limit"
            );
            assert!(
                (0.95..1.02).contains(&eb_coefficient),
                "EB plane {plane} mode {mode}"
            );
            assert!(exact_t / exact_b < 0.99);
            assert!(
                t[j] < b[j],
                "plane {plane} mode {mode}: Timoshenko not below EB"
            );
            let ratio_err = rel(t[j] / b[j], exact_t / exact_b).abs();
            assert!(
                ratio_err < 1.2 * (et + eb_err),
                "plane {plane} mode {mode}: {ratio_err}"
            );
        }
    }
}

/// The shear coefficient enters as kappa G A, one per plane: with kappa_2 = 1e8 the plane-2
/// bending loses its shear deformation but keeps rotary inertia, so it must match the
/// Rayleigh beam, omega^2 = EI k^4 / (rho A + rho I k^2) (the kappa -> infinity limit of the
/// frequency equation), while plane 3 with kappa_3 = 5/6 must still follow Timoshenko. This
/// separates rotary inertia from shear and pins which coefficient acts in which plane
/// (swapping them would put the 5/6 into the thick plane: a 4 % change).
///
/// Tolerances: plane 2 converges like Euler-Bernoulli (phi ~ 1e-8 per element): error in
/// [0.95, 1.02] x (k h)^4 / 1440 (measured 0.998 to 0.992). Plane 3: error positive and
/// equal to the plane-3 frequency of the (5/6, 5/6) beam to 1e-9 relative (the planes are
/// decoupled, so plane 3 cannot see kappa_2; the two solves differ only by eigensolver
/// rounding, measured <= 6e-16, and 1e-9 is the loosest rounding bound used in this file).
#[test]
fn timoshenko_shear_coefficients_act_in_their_own_plane() {
    let length = 1.0;
    let n = 20;
    let mixed = thick_section(Some((1e8, 5.0 / 6.0)));
    let both = thick_section(Some((5.0 / 6.0, 5.0 / 6.0)));
    let (m2, m3) = simply_supported(&mixed, n, length);
    let (_, b3) = simply_supported(&both, n, length);
    for mode in 1..=3 {
        let j = mode - 1;
        let k = mode as f64 * PI / length;
        let i2 = mixed.i2_m4;
        let rayleigh = (E * i2 * k.powi(4) / (RHO * mixed.area_m2 + RHO * i2 * k * k)).sqrt();
        let coefficient = rel(m2[j], rayleigh) / hermite_leading_error(k * length / n as f64);
        let e3 = rel(m3[j], timoshenko_omega(&mixed, mixed.i3_m4, 5.0 / 6.0, k));
        println!(
            "kappa (1e8, 5/6) mode {mode}: plane 2 vs Rayleigh {coefficient:.4} x leading; \
                  plane 3 vs Timoshenko {e3:.3e}"
        );
        assert!(
            (0.95..1.02).contains(&coefficient),
            "plane 2 mode {mode}: {coefficient}"
        );
        assert!(e3 > 0.0, "plane 3 mode {mode}");
        assert!(
            rel(m3[j], b3[j]).abs() < 1e-9,
            "plane 3 mode {mode} sees kappa_2"
        );
    }
}
