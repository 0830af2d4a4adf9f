use covalid_model::*;
use nalgebra::{DMatrix, DVector, SymmetricEigen};

fn reduced(k: &DMatrix<f64>, m: &DMatrix<f64>) -> (DMatrix<f64>, DMatrix<f64>) {
    let l = m.clone().cholesky().unwrap().l();
    let mut x = k.clone();
    l.solve_lower_triangular_mut(&mut x);
    let mut c = x.transpose();
    l.solve_lower_triangular_mut(&mut c);
    ((&c + c.transpose()) * 0.5, l)
}

#[test]
fn explore() {
    for (psi, th) in [(0.0, 0.0), (30.0, 25.0)] {
        for ne in [14usize, 20, 24, 28, 32, 36, 40] {
            let mut p = A3Params::prototype();
            p.mesh.elements_per_limb = ne;
            let a = assemble(&p, &Pose::from_deg_mm(psi, th, 775.0)).unwrap();
            let (k, m) = (&a.stiffness, &a.mass);
            let (c, l) = reduced(k, m);
            let e = SymmetricEigen::new(c.clone());
            let mut idx: Vec<usize> = (0..c.nrows()).collect();
            idx.sort_by(|&a, &b| e.eigenvalues[a].total_cmp(&e.eigenvalues[b]));
            let mut out = vec![];
            for j in 0..3 {
                let lam0 = e.eigenvalues[idx[j]];
                let mut v = e.eigenvectors.column(idx[j]).into_owned();
                l.transpose().solve_upper_triangular_mut(&mut v);
                let lu = (k - lam0 * (1.0 + 1e-7) * m).lu();
                for _ in 0..3 {
                    v = lu.solve(&(m * &v)).unwrap();
                    v /= v.norm();
                }
                // element-wise RQ
                let (mut num, mut den, mut absnum) = (0.0, 0.0, 0.0);
                for cb in &a.contributions {
                    let loc = DVector::from_iterator(cb.dofs.len(), cb.dofs.iter().map(|&d| v[d]));
                    let q = loc.dot(&(&cb.matrix * &loc));
                    let qa = loc.abs().dot(&(cb.matrix.abs() * loc.abs()));
                    match cb.kind {
                        covalid_model::assembly::MatrixKind::Stiffness => {
                            num += q;
                            absnum += qa;
                        }
                        _ => den += q,
                    }
                }
                let lam = num / den;
                let f = lam.sqrt() / (2.0 * std::f64::consts::PI);
                out.push(format!(
                    "{f:.10} (nal {:+.1e}, cw {:.1e})",
                    (lam0 - lam) / lam,
                    f64::EPSILON * absnum / num
                ));
            }
            println!("{psi} {th} n={ne}: {}", out.join("  "));
        }
    }
}
