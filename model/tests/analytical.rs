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
//! a bound set from the error measured at N = 20 with a stated margin, and (c) the order, by
//! halving h. Rounding is far below all of these (eps * cond ~ 1e-12 relative here).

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
/// by `modal::solve`. Asserts that every mode is pure (one family holds all but 1e-8 of its
/// kinetic energy: the families are exactly decoupled, so only rounding may leak).
fn family_frequencies(
    k: &DMatrix<f64>,
    m: &DMatrix<f64>,
    m_local: &DMatrix<f64>,
    fixed: &[usize],
    lambda: &Matrix3<f64>,
) -> Vec<(Family, f64)> {
    let (kr, mr) = (reduce(k, fixed), reduce(m, fixed));
    let sol = modal::solve(&kr, &mr, &ModalParams { modes: kr.nrows() }).unwrap();
    (0..sol.len())
        .map(|j| {
            let phi = expand(&sol.shape(j), fixed, k.nrows());
            let (fam, share) = classify(&phi, lambda, m_local);
            assert!(
                share > 1.0 - 1e-8,
                "mode {j} is not pure: {fam:?} holds only {share}"
            );
            (fam, sol.eigenvalues[j].sqrt())
        })
        .collect()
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

/// Cantilever (node 0 clamped, 6 DOFs removed) of 20 elements in a tilted frame, solved with
/// `modal::solve`.
///
/// Checks, per principal bending plane, the three lowest frequencies against
/// omega = (beta L)^2 sqrt(E I / (rho A L^4)) with beta L the roots of cos cosh = -1
/// (1.8751, 4.6941, 7.8548; computed here to machine precision and checked against those
/// printed digits). Reference: Euler-Bernoulli continuum.
///
/// Tolerance: consistent mass + cubic Hermite is a Rayleigh-Ritz method, so the error is
/// positive; it is O(h^4). Measured at N = 20 (L = 1.2 m): +9.2e-10, +1.0e-7, +1.5e-6
/// relative in frequency for modes 1..3 (the same in both planes, the error depends only on
/// beta h). Bounds: 0 < err < 2e-9, 2e-7, 3e-6 (about 2x the measurement: the margin is for
/// the bound, not for rounding, which is ~1e-12). The O(h^4) order is asserted by halving:
/// err(N = 10) / err(N = 20) within [13, 19] (16 for a clean h^4; N = 10 is already in the
/// asymptotic range for modes 1 to 3, measured 15.7 to 16.2). Mode 1's error at N = 20 is
/// too close to rounding for a clean ratio, so the order is checked on modes 2 and 3.
#[test]
fn cantilever_bending_matches_euler_bernoulli() {
    let s = slender_section();
    let length = 1.2;
    let lambda = tilted_frame();
    let fixed: Vec<usize> = (0..6).collect();
    let mut errors = [[[0.0; 3]; 2]; 2]; // [mesh][plane][mode]
    for (mesh, n) in [20usize, 10].into_iter().enumerate() {
        let (k, m, m_local) = straight_beam(&s, n, length, &lambda);
        let all = family_frequencies(&k, &m, &m_local, &fixed, &lambda);
        for (plane, (fam, i)) in [(Family::Bending2, s.i2_m4), (Family::Bending3, s.i3_m4)]
            .into_iter()
            .enumerate()
        {
            let fe = of_family(&all, fam);
            let scale = (E * i / (RHO * s.area_m2 * length.powi(4))).sqrt();
            for mode in 0..3 {
                let bl = characteristic_root(mode + 1, -1.0);
                let exact = bl * bl * scale;
                errors[mesh][plane][mode] = rel(fe[mode], exact);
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
    println!("cantilever bending relative error [N=20, N=10][plane][mode]: {errors:?}");
    let bounds = [2e-9, 2e-7, 3e-6];
    for plane in 0..2 {
        for mode in 0..3 {
            let e20 = errors[0][plane][mode];
            assert!(
                e20 > 0.0,
                "plane {plane} mode {mode}: FE below the exact value ({e20})"
            );
            assert!(e20 < bounds[mode], "plane {plane} mode {mode}: error {e20}");
        }
        for mode in 1..3 {
            let ratio = errors[1][plane][mode] / errors[0][plane][mode];
            assert!(
                (13.0..19.0).contains(&ratio),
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
/// Tolerances: continuum error is positive and O(h^2): leading term (kh)^2 / 24; measured
/// at N = 20: 2.6e-4, 2.3e-3, 6.4e-3 for k = 1..3, asserted 0 < err < 1.2 (kh)^2 / 24 (the
/// next term of the series is negative, so the leading term bounds it; 1.2 is margin).
/// Discrete comparison: 1e-11 relative, rounding of a 120-DOF eigenproblem whose condition
/// (largest / smallest eigenvalue ~ 1e6 for these families) times eps is ~1e-10 in
/// eigenvalue at worst, measured 1e-14.
#[test]
fn cantilever_axial_and_torsion_match_bar_theory() {
    let s = slender_section();
    let (length, n) = (1.2, 20);
    let h = length / n as f64;
    let lambda = tilted_frame();
    let fixed: Vec<usize> = (0..6).collect();
    let (k, m, m_local) = straight_beam(&s, n, length, &lambda);
    let all = family_frequencies(&k, &m, &m_local, &fixed, &lambda);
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
            let exact = wave * c2.sqrt();
            let discrete = linear_element_omega(wave, h, c2);
            let err = rel(fe[mode - 1], exact);
            let bound = 1.2 * (wave * h).powi(2) / 24.0;
            println!(
                "{fam:?} mode {mode}: continuum error {err:.3e} (bound {bound:.3e}), \
                      discrete error {:.1e}",
                rel(fe[mode - 1], discrete)
            );
            assert!(err > 0.0 && err < bound, "{fam:?} mode {mode}: {err}");
            assert!(
                rel(fe[mode - 1], discrete).abs() < 1e-11,
                "{fam:?} mode {mode}"
            );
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
/// precision), plus the free-free torsion and axial frequencies pi/L sqrt(.) (bar theory).
///
/// Tolerances: (a) ||K r|| <= 1e-12 ||K|| ||r||: the rigid motion is cancelled in every
/// element row; rounding is a few eps times the row norm, 1e-12 leaves ~1e3 of margin.
/// (b) |lambda_rigid| <= 1e3 n eps ||C||: the symmetric eigensolver's backward error is
/// O(n eps ||C||); the first elastic eigenvalue is ~1e-9 ||C|| here, 1e3 times above that
/// rounding bound (measured rigid eigenvalues ~1e-16 ||C||). (c) as for the cantilever:
/// error positive, bounds ~2x the errors measured at N = 20 (bending 2.0e-7 and 1.5e-6; bar
/// families within the (kh)^2/24 leading term as above).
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
    let rigid_bound = 1e3 * size as f64 * f64::EPSILON * cnorm;
    for &j in &order[..6] {
        assert!(
            eig.eigenvalues[j].abs() < rigid_bound,
            "rigid eigenvalue {}",
            eig.eigenvalues[j]
        );
    }
    assert!(
        eig.eigenvalues[order[6]] > 1e3 * rigid_bound,
        "seventh eigenvalue vanishes too"
    );
    println!(
        "rigid eigenvalues / ||C||: {:?}",
        order[..6]
            .iter()
            .map(|&j| eig.eigenvalues[j] / cnorm)
            .collect::<Vec<_>>()
    );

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
    let bounds = [4e-7, 3e-6];
    for (fam, i) in [(Family::Bending2, s.i2_m4), (Family::Bending3, s.i3_m4)] {
        let fe = of_family(&elastic, fam);
        let scale = (E * i / (RHO * s.area_m2 * length.powi(4))).sqrt();
        for mode in 0..2 {
            let bl = characteristic_root(mode + 1, 1.0);
            let err = rel(fe[mode], bl * bl * scale);
            println!("free-free {fam:?} mode {}: error {err:.3e}", mode + 1);
            assert!(
                err > 0.0 && err < bounds[mode],
                "{fam:?} mode {mode}: {err}"
            );
        }
    }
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
        assert!(
            err > 0.0 && err < 1.2 * (wave * h).powi(2) / 24.0,
            "{fam:?}: {err}"
        );
        assert!(
            rel(fe, linear_element_omega(wave, h, c2)).abs() < 1e-10,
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
        // Saint-Venant J of a 0.25 x 0.15 rectangle (Roark, a/b = 1.67): 0.2045 a b^3 ... any
        // positive value works here; torsion is only kept from coinciding with bending.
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
    let all = family_frequencies(&k, &m, &m_local, &fixed, &lambda);
    (
        of_family(&all, Family::Bending2),
        of_family(&all, Family::Bending3),
    )
}

/// With `shear_coefficients: Some((5/6, 5/6))` (Timoshenko's rectangle value), a simply
/// supported thick beam of 20 elements matches the exact Timoshenko frequencies for modes
/// n = 1, 2, 3 in both planes (Timoshenko's equation is exact for simple supports: sin(k x)
/// satisfies it mode by mode). The same beam with `None` (Euler-Bernoulli) matches
/// (n pi / L)^2 sqrt(EI / rho A), and the Timoshenko frequencies lie below the
/// Euler-Bernoulli ones by the amount the closed forms predict.
///
/// Tolerances: both elements are Rayleigh-Ritz with consistent mass, so the FE error is
/// positive; measured at N = 20: Timoshenko 2e-8, 3e-7, 1.5e-6 (plane 2, the thick one) and
/// smaller in plane 3; Euler-Bernoulli 1e-8, 2e-7, 9e-7. Bound 4e-6 relative for all (about
/// 2.5x the worst). The shear effect being asserted is 3 to 5 orders larger (mode 1 of
/// plane 2: Timoshenko 4.2 % below Euler-Bernoulli), so "below EB" is checked against the
/// closed-form ratio to 1e-5 (the sum of the two FE errors, with margin).
#[test]
fn simply_supported_thick_beam_matches_timoshenko() {
    let length = 1.0;
    let kappa = 5.0 / 6.0;
    let n = 20;
    let tim = thick_section(Some((kappa, kappa)));
    let eb = thick_section(None);
    let (t2, t3) = simply_supported(&tim, n, length);
    let (b2, b3) = simply_supported(&eb, n, length);
    for (plane, i, t, b) in [(2, tim.i2_m4, &t2, &b2), (3, tim.i3_m4, &t3, &b3)] {
        for mode in 1..=3 {
            let k = mode as f64 * PI / length;
            let exact_t = timoshenko_omega(&tim, i, kappa, k);
            let exact_b = k * k * (E * i / (RHO * tim.area_m2)).sqrt();
            let (et, eb_err) = (rel(t[mode - 1], exact_t), rel(b[mode - 1], exact_b));
            println!(
                "plane {plane} mode {mode}: Timoshenko error {et:.2e}, EB error \
                      {eb_err:.2e}, exact ratio T/EB {:.5}",
                exact_t / exact_b
            );
            assert!(
                et > 0.0 && et < 4e-6,
                "Timoshenko plane {plane} mode {mode}: {et}"
            );
            assert!(
                eb_err > 0.0 && eb_err < 4e-6,
                "EB plane {plane} mode {mode}: {eb_err}"
            );
            // Below Euler-Bernoulli, by the closed-form ratio (which is < 0.99 for every
            // mode checked here, so this is far from a tie).
            assert!(exact_t / exact_b < 0.99);
            assert!(t[mode - 1] < b[mode - 1]);
            let ratio = t[mode - 1] / b[mode - 1];
            assert!(rel(ratio, exact_t / exact_b).abs() < 1e-5, "ratio {ratio}");
        }
    }
}

/// The shear coefficient enters as kappa G A: with a very large kappa (1e8) the Timoshenko
/// element loses its shear deformation and keeps only the rotary inertia, so it must match
/// the Rayleigh beam (Euler-Bernoulli + rotary inertia), omega^2 = EI k^4 / (rho A + rho I k^2),
/// which is the kappa -> infinity limit of the frequency equation. This separates the two
/// effects that the test above checks together, and it pins which plane each coefficient
/// acts in: the coefficient for plane 2 is made huge while plane 3 keeps 5/6.
///
/// Tolerance: 4e-6 relative as above (the FE error, positive); plane 3 must still match the
/// full Timoshenko value.
#[test]
fn timoshenko_shear_coefficients_act_in_their_own_plane() {
    let length = 1.0;
    let s = thick_section(Some((1e8, 5.0 / 6.0)));
    let (t2, t3) = simply_supported(&s, 20, length);
    for mode in 1..=3 {
        let k = mode as f64 * PI / length;
        let rayleigh = (E * s.i2_m4 * k.powi(4) / (RHO * s.area_m2 + RHO * s.i2_m4 * k * k)).sqrt();
        let e2 = rel(t2[mode - 1], rayleigh);
        let e3 = rel(t3[mode - 1], timoshenko_omega(&s, s.i3_m4, 5.0 / 6.0, k));
        assert!(
            e2 > 0.0 && e2 < 4e-6,
            "plane 2 (kappa -> inf) mode {mode}: {e2}"
        );
        assert!(
            e3 > 0.0 && e3 < 4e-6,
            "plane 3 (kappa = 5/6) mode {mode}: {e3}"
        );
    }
}

#[test]
fn explore_timo() {
    let length = 1.0;
    let kappa = 5.0 / 6.0;
    for shear in [Some((kappa, kappa)), Some((1e8, 1e8)), Some((1e8, kappa)), None] {
        let s = thick_section(shear);
        for n in [5usize, 10, 20] {
            let (t2, t3) = simply_supported(&s, n, length);
            let mut out = vec![];
            for mode in 1..=3 {
                let k = mode as f64 * PI / length;
                let (k2, k3) = shear.unwrap_or((f64::INFINITY, f64::INFINITY));
                let ex2 = if shear.is_some() { timoshenko_omega(&s, s.i2_m4, k2, k) } else { k * k * (E * s.i2_m4 / (RHO * s.area_m2)).sqrt() };
                let ex3 = if shear.is_some() { timoshenko_omega(&s, s.i3_m4, k3, k) } else { k * k * (E * s.i3_m4 / (RHO * s.area_m2)).sqrt() };
                out.push(format!("{:.3e}/{:.3e}", rel(t2[mode-1], ex2), rel(t3[mode-1], ex3)));
            }
            println!("{shear:?} n={n}: {}", out.join("  "));
        }
    }
}
