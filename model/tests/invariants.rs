use covalid_model::*;
use faer::{Mat, MatRef, Side};
use nalgebra::{DMatrix, SymmetricEigen};

fn to_faer(a: &DMatrix<f64>) -> Mat<f64> {
    MatRef::from_column_major_slice(a.as_slice(), a.nrows(), a.ncols()).to_owned()
}
fn from_faer(a: &Mat<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)])
}

fn check(name: &str, c: &DMatrix<f64>) {
    let n = c.nrows();
    let cn = c.norm();
    let eig = to_faer(c).self_adjoint_eigen(Side::Lower).unwrap();
    let s: Vec<f64> = (0..n).map(|i| eig.S()[i]).collect();
    let u = from_faer(&eig.U().to_owned());
    let rec =
        (&u * DMatrix::from_diagonal(&nalgebra::DVector::from_vec(s.clone())) * u.transpose() - c)
            .norm()
            / cn;
    let sv = to_faer(c).self_adjoint_eigenvalues(Side::Lower).unwrap();
    let ec = SymmetricEigen::new(c.clone());
    let mut ev: Vec<f64> = ec.eigenvalues.iter().copied().collect();
    ev.sort_by(|a, b| a.total_cmp(b));
    let d1 = (0..n).map(|i| (s[i] - ev[i]).abs()).fold(0.0, f64::max) / cn;
    let d2 = (0..n).map(|i| (sv[i] - ev[i]).abs()).fold(0.0, f64::max) / cn;
    println!(
        "{name} n={n}: reconstruct {rec:e}; |S_faer - S_nal|/||C|| {d1:e}; eigenvalues-only {d2:e}; ratio {:e}",
        ev[n - 1] / ev[0]
    );
}

#[test]
fn explore() {
    for ne in [2usize, 3, 4, 6, 10, 20] {
        let mut p = A3Params::prototype();
        p.mesh.elements_per_limb = ne;
        let a = assemble(&p, &Pose::from_deg_mm(120.0, 40.0, 775.0)).unwrap();
        let (k, m) = (&a.stiffness, &a.mass);
        let l = m.clone().cholesky().unwrap().l();
        let li = l.clone().try_inverse().unwrap();
        let c = &li * k * li.transpose();
        let c = (&c + c.transpose()) * 0.5;
        check(&format!("C ne={ne}"), &c);
        if ne == 10 {
            check("K", k);
            // random orthogonal similarity of a graded diagonal
            let n = c.nrows();
            let q = nalgebra::linalg::QR::new(DMatrix::from_fn(n, n, |i, j| {
                (((i * 31 + j * 17) % 23) as f64 - 11.0) + if i == j { 0.5 } else { 0.0 }
            }))
            .q();
            let d = DMatrix::from_diagonal(&nalgebra::DVector::from_fn(n, |i, _| {
                10f64.powf(7.0 * i as f64 / n as f64)
            }));
            let g = &q * d * q.transpose();
            let g = (&g + g.transpose()) * 0.5;
            check("Q graded Q^T", &g);
        }
    }
}
