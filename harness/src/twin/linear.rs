//! The twin's own modal analysis: its rigid-body mass matrix and spring stiffness linearised at
//! the pose, the locked (shear) axes eliminated through the null space of their constraint
//! rows, and the same eigensolver as the FE model. This separates the discretisation gap
//! (twin eigen vs FE) from the integration and extraction gap (twin FFT vs twin eigen).
//!
//! DOFs: per body (in [`LumpedTwin::bodies`] order) the displacement of its centre of mass and
//! its small rotation, base frame: `6 * bodies` in all.

use covalid_model::{ModalParams, ModalSolution, ModelError, modal};
use nalgebra::{DMatrix, Matrix3, SMatrix};

use super::lumped::{AxisSpring, LumpedTwin, Side};

/// The twin linearised at its pose.
#[derive(Debug, Clone)]
pub struct LinearTwin {
    /// Mass matrix, (6 b, 6 b).
    pub mass: DMatrix<f64>,
    /// Stiffness matrix of the springs, (6 b, 6 b).
    pub stiffness: DMatrix<f64>,
    /// Basis of the motions the locked axes allow, (6 b, 6 b - locked rows); orthonormal.
    pub basis: DMatrix<f64>,
}

/// Displacement of `point` on a body with reference `com`: `u + theta x (point - com)`,
/// i.e. `[I, -[r]x] q`. Shape (3, 6).
fn point_map(point: &nalgebra::Vector3<f64>, com: &nalgebra::Vector3<f64>) -> SMatrix<f64, 3, 6> {
    covalid_model::joints::platform_point_map(&(point - com))
}

/// Assemble the linearised twin.
pub fn linearize(twin: &LumpedTwin) -> LinearTwin {
    let n = 6 * twin.bodies.len();
    let mut mass = DMatrix::zeros(n, n);
    for (i, b) in twin.bodies.iter().enumerate() {
        for a in 0..3 {
            mass[(6 * i + a, 6 * i + a)] = b.mass_kg;
        }
        mass.view_mut((6 * i + 3, 6 * i + 3), (3, 3))
            .copy_from(&b.inertia_world());
    }
    let mut stiffness = DMatrix::zeros(n, n);
    let mut constraints: Vec<nalgebra::RowDVector<f64>> = Vec::new();
    for s in &twin.springs {
        // Relative translation at the anchor and relative rotation, as rows over the global
        // DOFs: delta = B q (6 rows: 3 translation, 3 rotation), b side minus a side.
        let mut rel = DMatrix::<f64>::zeros(6, n);
        let mut add = |body: usize, sign: f64| {
            let com = twin.bodies[body].com_m;
            let map = point_map(&s.anchor_m, &com) * sign;
            let mut translation = rel.view_mut((0, 6 * body), (3, 6));
            translation += map;
            let mut rotation = rel.view_mut((3, 6 * body + 3), (3, 3));
            rotation += Matrix3::<f64>::identity() * sign;
        };
        add(s.b, 1.0);
        if let Side::Body(a) = s.a {
            add(a, -1.0);
        }
        // Into the spring's axes.
        let mut local = DMatrix::<f64>::zeros(6, n);
        local
            .rows_mut(0, 3)
            .copy_from(&(s.frame.transpose() * rel.rows(0, 3)));
        local
            .rows_mut(3, 3)
            .copy_from(&(s.frame.transpose() * rel.rows(3, 3)));
        for (axis, spring) in s.linear.iter().chain(s.angular.iter()).enumerate() {
            let row = local.row(axis);
            match *spring {
                AxisSpring::Free => {}
                AxisSpring::Stiffness(k) => stiffness += row.transpose() * row * k,
                AxisSpring::Locked => constraints.push(row.into_owned()),
            }
        }
    }
    let basis = if constraints.is_empty() {
        DMatrix::identity(n, n)
    } else {
        let g = DMatrix::from_rows(&constraints);
        null_space(&g)
    };
    LinearTwin {
        mass,
        stiffness,
        basis,
    }
}

/// Orthonormal basis of the null space of `g` (rows independent): the orthogonal complement of
/// its row space, by completing the thin Q of `g^T` with projected unit vectors (two passes of
/// Gram-Schmidt, enough for orthogonality to rounding).
fn null_space(g: &DMatrix<f64>) -> DMatrix<f64> {
    let (rows, cols) = g.shape();
    let q = g.transpose().qr().q(); // (cols, rows): orthonormal basis of the row space.
    let mut basis: Vec<nalgebra::DVector<f64>> = Vec::with_capacity(cols - rows);
    for e in 0..cols {
        let mut v = nalgebra::DVector::<f64>::zeros(cols);
        v[e] = 1.0;
        for _ in 0..2 {
            let proj = &q * (q.transpose() * &v);
            v -= proj;
            for b in &basis {
                let d = b.dot(&v);
                v -= b * d;
            }
        }
        let norm = v.norm();
        if norm > 1e-8 {
            basis.push(v / norm);
            if basis.len() == cols - rows {
                break;
            }
        }
    }
    DMatrix::from_columns(&basis)
}

impl LinearTwin {
    /// The lowest modes of the constrained twin; shapes returned in the full body DOFs.
    pub fn modes(&self, count: usize) -> Result<ModalSolution, ModelError> {
        let t = &self.basis;
        let k = t.transpose() * &self.stiffness * t;
        let m = t.transpose() * &self.mass * t;
        let mut sol = modal::solve(&k, &m, &ModalParams { modes: count })?;
        sol.shapes = t * &sol.shapes;
        Ok(sol)
    }
}
