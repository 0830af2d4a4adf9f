//! The complex SVD and Hermitian eigenvalues the identification needs, through faer.
//!
//! nalgebra 0.35's complex SVD is not used: on a rank-one 5 x 2 residue matrix of a complex
//! mode (the dashpot chain of `tests/identification.rs`) its first left singular vector was
//! not proportional to the matrix's columns (MPC 0.958 where the columns' is 0.9995), while
//! its reconstruction of other matrices was exact; faer's is checked here by reconstruction.

use faer::{Mat, Side, c64};
use nalgebra::{Complex, DMatrix};

/// A thin SVD A = U diag(s) V^H, singular values descending.
pub(crate) struct ComplexSvd {
    /// Singular values, descending.
    pub s: Vec<f64>,
    /// Left singular vectors (rows x k), columns in the order of `s`.
    pub u: DMatrix<Complex<f64>>,
    /// Right singular vectors (cols x k), columns in the order of `s`.
    pub v: DMatrix<Complex<f64>>,
}

fn to_faer(a: &DMatrix<Complex<f64>>) -> Mat<c64> {
    Mat::<c64>::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)])
}

/// The thin SVD of `a`, sorted descending; None when it does not converge or `a` is empty.
pub(crate) fn complex_svd(a: &DMatrix<Complex<f64>>) -> Option<ComplexSvd> {
    if a.is_empty() {
        return None;
    }
    let svd = to_faer(a).thin_svd().ok()?;
    let k = a.nrows().min(a.ncols());
    let (fu, fv, fs) = (svd.U(), svd.V(), svd.S());
    let mut order: Vec<usize> = (0..k).collect();
    order.sort_by(|&x, &y| fs[y].re.total_cmp(&fs[x].re));
    Some(ComplexSvd {
        s: order.iter().map(|&i| fs[i].re).collect(),
        u: DMatrix::from_fn(a.nrows(), k, |r, c| fu[(r, order[c])]),
        v: DMatrix::from_fn(a.ncols(), k, |r, c| fv[(r, order[c])]),
    })
}

/// The eigenvalues of the Hermitian `a` (its lower triangle is read), ascending; None when the
/// decomposition does not converge.
pub(crate) fn hermitian_eigenvalues(a: &DMatrix<Complex<f64>>) -> Option<Vec<f64>> {
    let mut ev = to_faer(a).self_adjoint_eigenvalues(Side::Lower).ok()?;
    ev.sort_by(f64::total_cmp);
    Some(ev)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The residue matrix that nalgebra's SVD got wrong: a rank-one psi l^T whose entries are
    /// nearly imaginary. The first left singular vector must be psi's direction, the
    /// reconstruction exact, the second singular value at rounding.
    #[test]
    fn rank_one_complex_matrix() {
        let psi = [
            Complex::new(6.14e-7, -1.573e-5),
            Complex::new(1.398e-6, -3.800e-5),
            Complex::new(1.858e-6, -5.705e-5),
            Complex::new(1.849e-6, -7.603e-5),
            Complex::new(6.97e-7, -9.164e-5),
        ];
        let l = [Complex::new(1.0, 0.0), Complex::new(5.8, 0.3)];
        let a = DMatrix::from_fn(5, 2, |i, j| psi[i] * l[j]);
        let svd = complex_svd(&a).unwrap();
        assert!(svd.s[1] < 1e-15 * svd.s[0], "{:?}", svd.s);
        let ratio = svd.u[(0, 0)] / psi[0];
        for (i, p) in psi.iter().enumerate() {
            assert!((svd.u[(i, 0)] - p * ratio).norm() < 1e-12, "{i}");
        }
        let rec = DMatrix::from_fn(5, 2, |i, j| {
            (0..2)
                .map(|k| svd.u[(i, k)] * svd.s[k] * svd.v[(j, k)].conj())
                .sum::<Complex<f64>>()
        });
        assert!((rec - &a).norm() < 1e-15 * a.norm());
        let h = DMatrix::from_fn(2, 2, |i, j| {
            [
                [Complex::new(2.0, 0.0), Complex::new(0.0, 1.0)],
                [Complex::new(0.0, -1.0), Complex::new(2.0, 0.0)],
            ][i][j]
        });
        let ev = hermitian_eigenvalues(&h).unwrap();
        assert!(
            (ev[0] - 1.0).abs() < 1e-14 && (ev[1] - 3.0).abs() < 1e-14,
            "{ev:?}"
        );
    }
}
