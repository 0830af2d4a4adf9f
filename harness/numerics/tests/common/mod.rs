//! Synthetic structures for the identification tests, from their own closed forms: chains of
//! masses and springs with viscous damping, their exact poles and residues, their FRFs, and a
//! seeded complex Gaussian noise. Nothing here uses the identification code.

#![allow(dead_code)]

use std::f64::consts::PI;

use covalid_numerics::identification::FrfSet;
use nalgebra::{Complex, DMatrix, DVector};

/// A linear structure M x'' + C x' + K x = f (kg, N s/m, N/m).
#[derive(Debug, Clone)]
pub struct Structure {
    pub m: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub k: DMatrix<f64>,
}

/// A grounded chain: spring `k[0]` from the ground to mass 0, spring `k[i]` from mass i-1 to
/// mass i; no damping yet.
pub fn chain(masses_kg: &[f64], springs_n_per_m: &[f64]) -> Structure {
    let n = masses_kg.len();
    assert_eq!(springs_n_per_m.len(), n);
    let m = DMatrix::from_diagonal(&DVector::from_column_slice(masses_kg));
    let mut k = DMatrix::zeros(n, n);
    for (i, &ki) in springs_n_per_m.iter().enumerate() {
        k[(i, i)] += ki;
        if i > 0 {
            k[(i - 1, i - 1)] += ki;
            k[(i - 1, i)] -= ki;
            k[(i, i - 1)] -= ki;
        }
    }
    Structure {
        c: DMatrix::zeros(n, n),
        m,
        k,
    }
}

impl Structure {
    /// With Rayleigh damping C = a M + b K (a in 1/s, b in s).
    pub fn rayleigh(mut self, a: f64, b: f64) -> Self {
        self.c = &self.m * a + &self.k * b;
        self
    }

    /// With a dashpot `c_n_s_per_m` added between DOF `i` and the ground.
    pub fn dashpot(mut self, i: usize, c_n_s_per_m: f64) -> Self {
        self.c[(i, i)] += c_n_s_per_m;
        self
    }

    /// The undamped modes: natural frequencies (Hz, ascending) and mass-normalised shapes
    /// (columns), from the symmetric form of K phi = w^2 M phi.
    pub fn real_modes(&self) -> (Vec<f64>, DMatrix<f64>) {
        let n = self.m.nrows();
        let mi = DMatrix::from_fn(n, n, |i, j| {
            if i == j {
                1.0 / self.m[(i, i)].sqrt()
            } else {
                0.0
            }
        });
        assert!(
            (0..n).all(|i| (0..n).all(|j| i == j || self.m[(i, j)] == 0.0)),
            "diagonal mass"
        );
        let a = &mi * &self.k * &mi;
        let eig = a.symmetric_eigen();
        let mut idx: Vec<usize> = (0..n).collect();
        idx.sort_by(|&x, &y| eig.eigenvalues[x].total_cmp(&eig.eigenvalues[y]));
        let f = idx
            .iter()
            .map(|&i| eig.eigenvalues[i].sqrt() / (2.0 * PI))
            .collect();
        let shapes = DMatrix::from_fn(n, n, |r, c| (&mi * eig.eigenvectors.column(idx[c]))[r]);
        (f, shapes)
    }

    /// The exact poles with Im s > 0, ascending in Im s: the eigenvalues of the 2n state
    /// matrix [[0, I], [-M^-1 K, -M^-1 C]].
    pub fn poles(&self) -> Vec<Complex<f64>> {
        let n = self.m.nrows();
        let minv = self.m.clone().try_inverse().expect("M invertible");
        let mut a = DMatrix::zeros(2 * n, 2 * n);
        a.view_mut((0, n), (n, n))
            .copy_from(&DMatrix::identity(n, n));
        a.view_mut((n, 0), (n, n)).copy_from(&(-&minv * &self.k));
        a.view_mut((n, n), (n, n)).copy_from(&(-&minv * &self.c));
        let mut s: Vec<Complex<f64>> = a
            .complex_eigenvalues()
            .iter()
            .copied()
            .filter(|s| s.im > 0.0)
            .collect();
        s.sort_by(|a, b| a.im.total_cmp(&b.im));
        // Polish each eigenvalue by Newton on det(s^2 M + s C + K) through the smallest
        // singular value's null vector (the state matrix's eigenvalues are accurate to about
        // 1e-13 relative, the polish takes them to rounding).
        s.into_iter().map(|s| self.polish(s)).collect()
    }

    fn dynamic(&self, s: Complex<f64>) -> DMatrix<Complex<f64>> {
        let c = |x: &DMatrix<f64>| x.map(|v| Complex::new(v, 0.0));
        c(&self.m) * (s * s) + c(&self.c) * s + c(&self.k)
    }

    /// The right null vector of s^2 M + s C + K.
    fn null_vector(&self, s: Complex<f64>) -> DVector<Complex<f64>> {
        let d = self.dynamic(s);
        let n = d.ncols();
        let svd = d.svd(false, true);
        let v_t = svd.v_t.unwrap();
        let (imin, _) =
            svd.singular_values
                .iter()
                .enumerate()
                .fold(
                    (0, f64::INFINITY),
                    |a, (i, &x)| if x < a.1 { (i, x) } else { a },
                );
        DVector::from_fn(n, |j, _| v_t[(imin, j)].conj())
    }

    fn polish(&self, mut s: Complex<f64>) -> Complex<f64> {
        let cm = |x: &DMatrix<f64>| x.map(|v| Complex::new(v, 0.0));
        for _ in 0..3 {
            // Rayleigh-quotient step for the quadratic eigenproblem (symmetric matrices:
            // the left null vector is the right one, unconjugated).
            let v = self.null_vector(s);
            let d = self.dynamic(s);
            let num = (v.transpose() * &d * &v)[(0, 0)];
            let dd = cm(&self.m) * (s * 2.0) + cm(&self.c);
            let den = (v.transpose() * dd * &v)[(0, 0)];
            s -= num / den;
        }
        s
    }

    /// The residue matrix (n x n) of the receptance at pole `s`:
    /// psi psi^T / (psi^T (2 s M + C) psi), psi the null vector of s^2 M + s C + K, so that
    /// H(i w) = sum_r [R_r / (i w - s_r) + conj(R_r) / (i w - conj(s_r))].
    pub fn residue(&self, s: Complex<f64>) -> DMatrix<Complex<f64>> {
        let cm = |x: &DMatrix<f64>| x.map(|v| Complex::new(v, 0.0));
        let v = self.null_vector(s);
        let a = (v.transpose() * (cm(&self.m) * (s * 2.0) + cm(&self.c)) * &v)[(0, 0)];
        &v * v.transpose() / a
    }

    /// The receptance (K - w^2 M + i w C)^-1 at the complex frequency `s` = i w (or any s),
    /// rows `outputs`, columns `inputs`.
    pub fn receptance_at(
        &self,
        s: Complex<f64>,
        outputs: &[usize],
        inputs: &[usize],
    ) -> DMatrix<Complex<f64>> {
        let h = self.dynamic(s).lu().try_inverse().expect("not at a pole");
        DMatrix::from_fn(outputs.len(), inputs.len(), |o, i| {
            h[(outputs[o], inputs[i])]
        })
    }

    /// The receptance FRFs at `freqs_hz`.
    pub fn frf(&self, freqs_hz: &[f64], outputs: &[usize], inputs: &[usize]) -> FrfSet {
        FrfSet::from_matrices(freqs_hz.to_vec(), outputs.len(), inputs.len(), |_, f| {
            self.receptance_at(Complex::new(0.0, 2.0 * PI * f), outputs, inputs)
        })
        .expect("valid set")
    }
}

/// Frequency and damping ratio of a pole: |s| / 2 pi, -Re s / |s|.
pub fn freq_damping(s: Complex<f64>) -> (f64, f64) {
    (s.norm() / (2.0 * PI), -s.re / s.norm())
}

/// Lines `first_hz + k step_hz`, k = 0..n.
pub fn lines(first_hz: f64, step_hz: f64, n: usize) -> Vec<f64> {
    (0..n).map(|k| first_hz + k as f64 * step_hz).collect()
}

/// A seeded generator of standard normal deviates: xorshift64* and Box-Muller.
pub struct Gauss {
    state: u64,
    spare: Option<f64>,
}

impl Gauss {
    pub fn new(seed: u64) -> Self {
        Self {
            state: seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1,
            spare: None,
        }
    }

    fn uniform(&mut self) -> f64 {
        self.state ^= self.state >> 12;
        self.state ^= self.state << 25;
        self.state ^= self.state >> 27;
        let x = self.state.wrapping_mul(0x2545_f491_4f6c_dd1d);
        ((x >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    pub fn normal(&mut self) -> f64 {
        if let Some(x) = self.spare.take() {
            return x;
        }
        let (u, v) = (self.uniform(), self.uniform());
        let r = (-2.0 * u.ln()).sqrt();
        let (s, c) = (2.0 * PI * v).sin_cos();
        self.spare = Some(r * s);
        r * c
    }

    /// A circular complex Gaussian of standard deviation `sigma` (sigma^2 / 2 a part).
    pub fn complex(&mut self, sigma: f64) -> Complex<f64> {
        let a = sigma / 2f64.sqrt();
        Complex::new(a * self.normal(), a * self.normal())
    }
}

/// `frf` with complex Gaussian noise of `share` times each record's peak magnitude added to
/// every value of that record.
pub fn with_noise(frf: &FrfSet, share: f64, seed: u64) -> FrfSet {
    let mut g = Gauss::new(seed);
    let mut out = frf.clone();
    for o in 0..frf.outputs {
        for i in 0..frf.inputs {
            let peak = frf
                .record(o, i)
                .unwrap()
                .iter()
                .map(|v| v.norm())
                .fold(0.0, f64::max);
            for k in 0..frf.lines() {
                let idx = frf.index(k, o, i);
                out.data[idx] += g.complex(share * peak);
            }
        }
    }
    out
}
