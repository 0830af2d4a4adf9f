//! Frequency sensitivities to design parameters (paper Eq. 15 with the spec's correction, §6):
//!
//! `df_j/dv = (phi_j^T dK/dv phi_j - (2 pi f_j)^2 phi_j^T dM/dv phi_j) / (8 pi^2 eta_j f_j)`.
//!
//! The matrix derivatives dK/dv and dM/dv are central differences of the assembled matrices
//! (the semi-analytic method): exact to rounding for the parameters K and M are linear in (E,
//! rho, the masses, the R-joint springs), O(h^2) for the rest. The eigen-derivative itself is
//! Eq. 15, not a difference of eigenvalues. It holds for simple eigenvalues only: a mode that
//! is degenerate with a neighbour has no derivative of its own, and is flagged.
//!
//! [`sensitivity_table`] is the whole job at one pose: the lowest modes, every parameter asked
//! for, and for a degenerate cluster of modes the derivative of the cluster's mean frequency,
//! which is well defined where each mode's own is not.

use std::ops::Range;

use nalgebra::{DMatrix, DVector};

use crate::{
    ModelError,
    assembly::assemble,
    kinematics::Pose,
    modal::{self, ModalParams, ModalSolution},
    params::A3Params,
};

/// A scalar design parameter of [`A3Params`], in SI units.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[allow(missing_docs)]
pub enum Parameter {
    Rp,
    Rb,
    LimbLength,
    W1,
    W2,
    H1,
    H2,
    YoungsModulus,
    PoissonRatio,
    Density,
    Ms,
    Mr,
    Mc,
    PlatformMass,
    Ipu0,
    Ipv0,
    Ipw0,
    /// S-joint component `component` (0 short, 1 long, 2 cross axis) along limb axis `axis`.
    SJoint {
        component: u8,
        axis: u8,
    },
    /// R-joint translational k_r1 along `axis`.
    RJointTranslational {
        axis: u8,
    },
    /// R-joint rotational k_r2 about `axis`.
    RJointRotational {
        axis: u8,
    },
}

impl Parameter {
    /// Every scalar parameter, in a stable order.
    pub fn all() -> Vec<Parameter> {
        use Parameter::*;
        let mut v = vec![
            Rp,
            Rb,
            LimbLength,
            W1,
            W2,
            H1,
            H2,
            YoungsModulus,
            PoissonRatio,
            Density,
            Ms,
            Mr,
            Mc,
            PlatformMass,
            Ipu0,
            Ipv0,
            Ipw0,
        ];
        for component in 0..3 {
            for axis in 0..3 {
                v.push(SJoint { component, axis });
            }
        }
        v.extend((0..3).map(|axis| RJointTranslational { axis }));
        v.extend((0..3).map(|axis| RJointRotational { axis }));
        v
    }

    /// A dotted name, as the scenario file's sections say it, e.g. `s_joint.short_axis.x`.
    pub fn name(self) -> String {
        use Parameter::*;
        let axis = |a: u8| ["x", "y", "z"][a as usize];
        match self {
            Rp => "geometry.rp".into(),
            Rb => "geometry.rb".into(),
            LimbLength => "geometry.limb_length".into(),
            W1 => "section.w1".into(),
            W2 => "section.w2".into(),
            H1 => "section.h1".into(),
            H2 => "section.h2".into(),
            YoungsModulus => "material.youngs_modulus".into(),
            PoissonRatio => "material.poisson_ratio".into(),
            Density => "material.density".into(),
            Ms => "masses.ms".into(),
            Mr => "masses.mr".into(),
            Mc => "masses.mc".into(),
            PlatformMass => "platform.mass".into(),
            Ipu0 => "platform.ipu0".into(),
            Ipv0 => "platform.ipv0".into(),
            Ipw0 => "platform.ipw0".into(),
            SJoint { component, axis: a } => format!(
                "s_joint.{}_axis.{}",
                ["short", "long", "cross"][component as usize],
                axis(a)
            ),
            RJointTranslational { axis: a } => format!("r_joint.translational.{}", axis(a)),
            RJointRotational { axis: a } => format!("r_joint.rotational.{}", axis(a)),
        }
    }

    /// The SI unit of the parameter's value.
    pub fn unit(self) -> &'static str {
        use Parameter::*;
        match self {
            Rp | Rb | LimbLength | W1 | W2 | H1 | H2 => "m",
            YoungsModulus => "Pa",
            PoissonRatio => "1",
            Density => "kg/m^3",
            Ms | Mr | Mc | PlatformMass => "kg",
            Ipu0 | Ipv0 | Ipw0 => "kg m^2",
            SJoint { .. } | RJointTranslational { .. } => "N/m",
            RJointRotational { .. } => "N m/rad",
        }
    }

    fn slot(self, p: &mut A3Params) -> &mut f64 {
        use Parameter::*;
        match self {
            Rp => &mut p.geometry.rp_m,
            Rb => &mut p.geometry.rb_m,
            LimbLength => &mut p.geometry.limb_length_m,
            W1 => &mut p.section.w1_m,
            W2 => &mut p.section.w2_m,
            H1 => &mut p.section.h1_m,
            H2 => &mut p.section.h2_m,
            YoungsModulus => &mut p.material.youngs_modulus_pa,
            PoissonRatio => &mut p.material.poisson_ratio,
            Density => &mut p.material.density_kg_per_m3,
            Ms => &mut p.masses.ms_kg,
            Mr => &mut p.masses.mr_kg,
            Mc => &mut p.masses.mc_kg,
            PlatformMass => &mut p.platform.mass_kg,
            Ipu0 => &mut p.platform.inertia_kg_m2.x,
            Ipv0 => &mut p.platform.inertia_kg_m2.y,
            Ipw0 => &mut p.platform.inertia_kg_m2.z,
            SJoint { component: 0, axis } => &mut p.s_joint.short_axis_n_per_m[axis as usize],
            SJoint { component: 1, axis } => &mut p.s_joint.long_axis_n_per_m[axis as usize],
            SJoint { axis, .. } => &mut p.s_joint.cross_axis_n_per_m[axis as usize],
            RJointTranslational { axis } => &mut p.r_joint.translational_n_per_m[axis as usize],
            RJointRotational { axis } => &mut p.r_joint.rotational_nm_per_rad[axis as usize],
        }
    }

    /// The parameter's value in `params`, SI units.
    pub fn get(self, params: &A3Params) -> f64 {
        let mut copy = *params;
        *self.slot(&mut copy)
    }

    /// Set the parameter's value in `params`, SI units.
    pub fn set(self, params: &mut A3Params, value: f64) {
        *self.slot(params) = value;
    }
}

/// The derivatives of the lowest frequencies with respect to one parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct Sensitivity {
    /// The parameter.
    pub parameter: Parameter,
    /// Its value, SI units.
    pub value: f64,
    /// df_j/dv for each mode j of the solution, Hz per SI unit of the parameter.
    pub dfreq_hz: Vec<f64>,
}

/// Relative gap below which two neighbouring frequencies are treated as one degenerate pair,
/// for which Eq. 15 gives no derivative of each mode alone. 1e-6: far above the eigensolver's
/// rounding (about 1e-12 relative here), far below any physical splitting the model produces
/// away from a symmetric pose.
pub const DEGENERACY_TOLERANCE: f64 = 1e-6;

/// For each mode, whether it is degenerate with a neighbour (Eq. 15 does not apply).
pub fn degenerate_modes(solution: &ModalSolution) -> Vec<bool> {
    let f = &solution.frequencies_hz;
    (0..f.len())
        .map(|j| {
            let close = |k: usize| (f[k] - f[j]).abs() <= DEGENERACY_TOLERANCE * f[j];
            (j > 0 && close(j - 1)) || (j + 1 < f.len() && close(j + 1))
        })
        .collect()
}

fn matrix_derivatives(
    params: &A3Params,
    pose: &Pose,
    parameter: Parameter,
) -> Result<(BlockSum, BlockSum), ModelError> {
    let value = parameter.get(params);
    // Relative step 1e-6: truncation error O(h^2) ~ 1e-12 relative; the rounding of the
    // difference ~ eps / 1e-6 ~ 1e-10 relative. Absolute 1e-6 for a parameter at zero (m_c).
    let h = if value == 0.0 {
        1e-6
    } else {
        1e-6 * value.abs()
    };
    let mut plus = *params;
    parameter.set(&mut plus, value + h);
    let mut minus = *params;
    parameter.set(&mut minus, value - h);
    let (ap, am) = (assemble(&plus, pose)?, assemble(&minus, pose)?);
    let scale = 1.0 / (2.0 * h);
    // The difference block by block where both assemblies have the same blocks on the same
    // DOFs (always, but for a geometry step that moves a mesh node across a rounding of the
    // AB split): only the blocks the parameter reaches survive, so a joint stiffness costs a
    // few 9 x 9 blocks instead of two dense matrices.
    let aligned = ap.contributions.len() == am.contributions.len()
        && ap
            .contributions
            .iter()
            .zip(&am.contributions)
            .all(|(x, y)| x.kind == y.kind && x.dofs == y.dofs);
    if !aligned {
        let all: Vec<usize> = (0..ap.dofs.len()).collect();
        return Ok((
            BlockSum {
                blocks: vec![(all.clone(), (ap.stiffness - am.stiffness) * scale)],
            },
            BlockSum {
                blocks: vec![(all, (ap.mass - am.mass) * scale)],
            },
        ));
    }
    let (mut dk, mut dm) = (BlockSum::default(), BlockSum::default());
    for (x, y) in ap.contributions.iter().zip(&am.contributions) {
        let d = (&x.matrix - &y.matrix) * scale;
        if d.iter().all(|v| *v == 0.0) {
            continue;
        }
        let target = match x.kind {
            crate::assembly::MatrixKind::Stiffness => &mut dk,
            crate::assembly::MatrixKind::Mass => &mut dm,
        };
        target.blocks.push((x.dofs.clone(), d));
    }
    Ok((dk, dm))
}

/// A matrix given as a sum of blocks on global DOFs (a matrix derivative: only the blocks a
/// parameter reaches).
#[derive(Debug, Clone, Default)]
struct BlockSum {
    blocks: Vec<(Vec<usize>, DMatrix<f64>)>,
}

impl BlockSum {
    /// x^T A x.
    fn quadratic(&self, x: &nalgebra::DVectorView<'_, f64>) -> f64 {
        self.blocks
            .iter()
            .map(|(dofs, m)| {
                let local = DVector::from_iterator(dofs.len(), dofs.iter().map(|&d| x[d]));
                local.dot(&(m * &local))
            })
            .sum()
    }
}

/// Eq. 15 for one mode: df/dv, Hz per SI unit, of the mode with shape `phi` (any scaling)
/// and eigenvalue `lambda` = omega^2, given dK/dv and dM/dv.
///
/// Written as `q / (4 pi eta sqrt(lambda))` with `q = phi^T (dK - lambda dM) phi`: the same as
/// the module's form, since `8 pi^2 f = 4 pi sqrt(lambda)`.
fn eq15(
    phi: &DVector<f64>,
    lambda: f64,
    mass: &DMatrix<f64>,
    dk: &DMatrix<f64>,
    dm: &DMatrix<f64>,
) -> f64 {
    let eta = phi.dot(&(mass * phi));
    let q = phi.dot(&(dk * phi)) - lambda * phi.dot(&(dm * phi));
    q / (4.0 * std::f64::consts::PI * eta * lambda.sqrt())
}

/// Eq. 15 for every mode of `solution` (computed from `params` at `pose`) and every parameter
/// in `parameters`.
pub fn frequency_sensitivities(
    params: &A3Params,
    pose: &Pose,
    mass: &DMatrix<f64>,
    solution: &ModalSolution,
    parameters: &[Parameter],
) -> Result<Vec<Sensitivity>, ModelError> {
    // 4 pi eta_j sqrt(lambda_j) per mode, once: the parameters share it.
    let denominators: Vec<f64> = (0..solution.len())
        .map(|j| {
            let phi = solution.shapes.column(j);
            let eta = phi.dot(&(mass * phi));
            4.0 * std::f64::consts::PI * eta * solution.eigenvalues[j].sqrt()
        })
        .collect();
    parameters
        .iter()
        .map(|&parameter| {
            let (dk, dm) = matrix_derivatives(params, pose, parameter)?;
            let dfreq_hz = (0..solution.len())
                .map(|j| {
                    let phi = solution.shapes.column(j);
                    let lambda = solution.eigenvalues[j];
                    (dk.quadratic(&phi) - lambda * dm.quadratic(&phi)) / denominators[j]
                })
                .collect();
            Ok(Sensitivity {
                parameter,
                value: parameter.get(params),
                dfreq_hz,
            })
        })
        .collect()
}

/// The derivative of the mean frequency of a cluster of modes, Hz per SI unit:
/// `d(mean_k f_k)/dv = mean_k phi_k^T (dK - lambda_k dM) phi_k / (4 pi eta_k sqrt(lambda_k))`,
/// the mean of Eq. 15 over the cluster's modes (`shapes` as columns, `eigenvalues` theirs).
///
/// Why it is well defined where each mode's own derivative is not: for an exactly degenerate
/// cluster (one lambda, M-orthonormal Phi over it) it is
/// `trace(Phi^T (dK - lambda dM) Phi) / (m 4 pi sqrt(lambda))`, and a trace does not change
/// when the basis of the cluster's eigenspace is rotated (Phi -> Phi Q, Q orthogonal), which
/// is exactly the freedom an eigensolver has there. The perturbed cluster's eigenvalues are
/// lambda + v mu_k + O(v^2) with mu_k the eigenvalues of `Phi^T (dK - lambda dM) Phi`, so their
/// mean moves by v trace(...) / m: differentiable, while each mode alone has only one-sided
/// derivatives (mu_k reorders as v changes sign). For a cluster of one mode it is Eq. 15.
pub fn cluster_mean_dfreq(
    shapes: &DMatrix<f64>,
    eigenvalues: &[f64],
    mass: &DMatrix<f64>,
    dk: &DMatrix<f64>,
    dm: &DMatrix<f64>,
) -> f64 {
    let m = eigenvalues.len();
    assert_eq!(shapes.ncols(), m, "one eigenvalue per shape column");
    let sum: f64 = (0..m)
        .map(|k| eq15(&shapes.column(k).into_owned(), eigenvalues[k], mass, dk, dm))
        .sum();
    sum / m as f64
}

/// The degenerate clusters of an ascending list of frequencies: maximal runs of neighbours
/// within [`DEGENERACY_TOLERANCE`] of each other (`f[j+1] - f[j] <= tol * f[j]`, the test
/// [`degenerate_modes`] applies to the lower mode of a pair), as 0-based index ranges that
/// cover every index in order; a simple mode is a range of one.
pub fn degenerate_clusters(frequencies_hz: &[f64]) -> Vec<Range<usize>> {
    let mut clusters: Vec<Range<usize>> = Vec::new();
    for j in 0..frequencies_hz.len() {
        match clusters.last_mut() {
            Some(last)
                if (frequencies_hz[j] - frequencies_hz[j - 1]).abs()
                    <= DEGENERACY_TOLERANCE * frequencies_hz[j - 1] =>
            {
                last.end = j + 1
            }
            _ => clusters.push(j..j + 1),
        }
    }
    clusters
}

/// The lowest modes at one pose and their sensitivities to a set of parameters: what
/// [`sensitivity_table`] returns. Per-mode vectors have one entry per mode, ascending.
#[derive(Debug, Clone, PartialEq)]
pub struct SensitivityTable {
    /// The lowest natural frequencies, Hz, ascending.
    pub frequencies_hz: Vec<f64>,
    /// Per mode: whether it belongs to a degenerate cluster (see [`degenerate_clusters`]);
    /// then Eq. 15 has no value of its own and the mode's entries in
    /// [`Self::sensitivities`] are the derivative of the cluster's mean frequency.
    pub degenerate: Vec<bool>,
    /// Per mode: the 0-based modes of its cluster (`j..j + 1` for a simple mode). A cluster may
    /// reach past the last mode asked for: its mean is over all of its modes.
    pub clusters: Vec<Range<usize>>,
    /// Per mode: the mean frequency of its cluster, Hz (the mode's own for a simple mode).
    pub cluster_mean_hz: Vec<f64>,
    /// Per parameter, in the order asked for: its value (SI) and, per mode, df_j/dv in Hz per
    /// SI unit ([`Parameter::unit`]); for a degenerate mode d(cluster mean f)/dv instead,
    /// the same for every mode of the cluster.
    pub sensitivities: Vec<Sensitivity>,
}

/// Eq. 15 at `pose` for the `modes` lowest modes (at most the model's DOFs) and each of
/// `parameters`, with degenerate clusters handled by [`cluster_mean_dfreq`].
///
/// Cost: one assembly and eigen-solution, then two assemblies per parameter (dK/dv and dM/dv
/// by central differences, see the module docs). When the cluster of the last mode asked for
/// continues past it, more modes are solved until it closes.
///
/// Errors: those of [`assemble`] and [`modal::solve`] (an unreachable pose, a matrix that is
/// not positive definite); [`ModelError::InvalidParameter`] for `modes = 0`.
pub fn sensitivity_table(
    params: &A3Params,
    pose: &Pose,
    modes: usize,
    parameters: &[Parameter],
) -> Result<SensitivityTable, ModelError> {
    sensitivity_analysis(params, pose, modes, parameters).map(|(table, _, _)| table)
}

/// [`sensitivity_table`], with the assembly and the modal solution it was computed from (its
/// shapes, for a caller that also needs them: model updating pairs modes by shape).
pub fn sensitivity_analysis(
    params: &A3Params,
    pose: &Pose,
    modes: usize,
    parameters: &[Parameter],
) -> Result<(SensitivityTable, crate::Assembly, ModalSolution), ModelError> {
    if modes == 0 {
        return Err(ModelError::InvalidParameter {
            name: "modes",
            value: 0.0,
            allowed: "at least 1 mode",
        });
    }
    let assembly = assemble(params, pose)?;
    let dofs = assembly.dofs.len();
    let modes = modes.min(dofs);
    // One mode past the last asked for tells whether its cluster continues.
    let mut solved = (modes + 1).min(dofs);
    let (solution, all_clusters) = loop {
        let solution = modal::solve(
            &assembly.stiffness,
            &assembly.mass,
            &ModalParams { modes: solved },
        )?;
        let clusters = degenerate_clusters(&solution.frequencies_hz);
        let last_end = clusters.last().map_or(0, |c| c.end);
        let open = clusters
            .iter()
            .any(|c| c.contains(&(modes - 1)) && c.end == last_end);
        if !open || solved == dofs {
            break (solution, clusters);
        }
        solved = (2 * solved).min(dofs);
    };
    let clusters: Vec<Range<usize>> = (0..modes)
        .map(|j| {
            all_clusters
                .iter()
                .find(|c| c.contains(&j))
                .cloned()
                .unwrap_or(j..j + 1)
        })
        .collect();
    let f = &solution.frequencies_hz;
    let cluster_mean_hz = clusters
        .iter()
        .map(|c| f[c.clone()].iter().sum::<f64>() / c.len() as f64)
        .collect();
    // Eq. 15's modal masses, once a mode (they do not depend on the parameter).
    let etas: Vec<f64> = (0..solution.shapes.ncols())
        .map(|k| {
            let phi = solution.shapes.column(k);
            phi.dot(&(&assembly.mass * phi))
        })
        .collect();
    let sensitivities = parameters
        .iter()
        .map(|&parameter| {
            let (dk, dm) = matrix_derivatives(params, pose, parameter)?;
            let mut dfreq_hz: Vec<f64> = Vec::with_capacity(modes);
            for (j, c) in clusters.iter().enumerate() {
                // A cluster's later modes repeat the value of its first.
                let value = match j.checked_sub(1).map(|i| &clusters[i]) {
                    Some(previous) if previous == c => dfreq_hz[j - 1],
                    _ => {
                        c.clone()
                            .map(|k| {
                                let phi = solution.shapes.column(k);
                                let lambda = solution.eigenvalues[k];
                                (dk.quadratic(&phi) - lambda * dm.quadratic(&phi))
                                    / (4.0 * std::f64::consts::PI * etas[k] * lambda.sqrt())
                            })
                            .sum::<f64>()
                            / c.len() as f64
                    }
                };
                dfreq_hz.push(value);
            }
            Ok(Sensitivity {
                parameter,
                value: parameter.get(params),
                dfreq_hz,
            })
        })
        .collect::<Result<Vec<_>, ModelError>>()?;
    let table = SensitivityTable {
        frequencies_hz: f[..modes].to_vec(),
        degenerate: clusters.iter().map(|c| c.len() > 1).collect(),
        clusters,
        cluster_mean_hz,
        sensitivities,
    };
    Ok((table, assembly, solution))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ModalParams, analyze};
    use nalgebra::{DVector, SymmetricEigen};

    /// Frequencies, Hz, ascending, of K phi = lambda M phi by M's Cholesky factor and
    /// nalgebra's symmetric eigensolver (independent of `modal::solve`).
    fn frequencies(k: &DMatrix<f64>, m: &DMatrix<f64>) -> Vec<f64> {
        let l = m.clone().cholesky().unwrap().l();
        let li = l.try_inverse().unwrap();
        let c = &li * k * li.transpose();
        let mut lambda: Vec<f64> = SymmetricEigen::new((&c + c.transpose()) * 0.5)
            .eigenvalues
            .iter()
            .copied()
            .collect();
        lambda.sort_by(f64::total_cmp);
        lambda
            .iter()
            .map(|l| l.sqrt() / (2.0 * std::f64::consts::PI))
            .collect()
    }

    /// The cluster-mean formula on a 3-DOF problem with an exact double eigenvalue:
    /// M = diag(2, 2, 1), K = diag(8, 8, 9), so lambda = 4, 4, 9, perturbed by a dK and dM that
    /// split the pair. Checks, for M-orthonormal bases of the pair's eigenspace rotated by any
    /// angle:
    /// 1. each mode's Eq. 15 value depends on the angle (so it means nothing alone: the test's
    ///    premise, which also shows the perturbation does split the pair);
    /// 2. `cluster_mean_dfreq` does not (trace invariance), and equals the closed form
    ///    trace(Phi^T (dK - 4 dM) Phi) / (2 * 4 pi sqrt(4)) = -0.125 / (8 pi);
    /// 3. it equals the central difference of the mean of the two lowest frequencies of
    ///    (K + h dK, M + h dM), solved independently, although f1 alone has a kink at h = 0
    ///    (its forward and backward differences disagree).
    #[test]
    fn cluster_mean_derivative_is_basis_free_and_matches_finite_differences() {
        let m = DMatrix::from_diagonal(&DVector::from_vec(vec![2.0, 2.0, 1.0]));
        let k = DMatrix::from_diagonal(&DVector::from_vec(vec![8.0, 8.0, 9.0]));
        let dk = DMatrix::from_row_slice(3, 3, &[1.0, 0.5, 0.2, 0.5, -0.3, 0.1, 0.2, 0.1, 0.7]);
        let dm = DMatrix::from_row_slice(3, 3, &[0.1, 0.05, 0.0, 0.05, 0.2, 0.03, 0.0, 0.03, 0.1]);
        let basis = |a: f64| {
            let s = 1.0 / 2f64.sqrt();
            DMatrix::from_row_slice(
                3,
                2,
                &[
                    a.cos() * s,
                    -a.sin() * s,
                    a.sin() * s,
                    a.cos() * s,
                    0.0,
                    0.0,
                ],
            )
        };
        let expected = -0.125 / (8.0 * std::f64::consts::PI);
        let mut per_mode_first = Vec::new();
        for a in [0.0, 0.3, 1.0, 2.5] {
            let phi = basis(a);
            // Rounding only: a handful of flops on O(1) numbers.
            assert!((phi.transpose() * &m * &phi - DMatrix::identity(2, 2)).norm() < 1e-14);
            let mean = cluster_mean_dfreq(&phi, &[4.0, 4.0], &m, &dk, &dm);
            // Rounding only (O(1) terms, ~1e-16 each).
            assert!(
                (mean - expected).abs() < 1e-14,
                "angle {a}: {mean} vs {expected}"
            );
            per_mode_first.push(eq15(&phi.column(0).into_owned(), 4.0, &m, &dk, &dm));
        }
        let spread = per_mode_first
            .iter()
            .fold(0.0f64, |s, x| s.max((x - per_mode_first[0]).abs()));
        // Mode-alone values are the diagonal of the rotated pair matrix
        // [[0.6, 0.3], [0.3, -1.1]] / 2 over 8 pi, so they range between its eigenvalues over
        // 8 pi, -0.0229 and +0.0130 Hz per unit; over these angles they spread by 0.0185, and a
        // basis-free value would spread by rounding only. 1e-3 separates the two.
        assert!(
            spread > 1e-3,
            "mode-alone values should depend on the basis"
        );

        // h = 1e-5: truncation O(h^2) times O(1) derivatives of this small problem (~1e-10),
        // rounding eps / h ~ 1e-11 (measured difference 2.8e-12); 1e-8 leaves room for both.
        let h = 1e-5;
        let at = |s: f64| frequencies(&(&k + &dk * s), &(&m + &dm * s));
        let (fp, f0, fm) = (at(h), at(0.0), at(-h));
        let fd_mean = ((fp[0] + fp[1]) - (fm[0] + fm[1])) / 2.0 / (2.0 * h);
        assert!((fd_mean - expected).abs() < 1e-8, "{fd_mean} vs {expected}");
        let forward = (fp[0] - f0[0]) / h;
        let backward = (f0[0] - fm[0]) / h;
        // The kink: the one-sided slopes are the two extremes, -0.0229 and +0.0130 Hz per unit
        // (apart by 0.036); 1e-3 is far inside that and far above their O(h) error.
        assert!((forward - backward).abs() > 1e-3, "{forward} {backward}");
    }

    /// `sensitivity_table` on the model at a three-fold symmetric state (home pose, Ipv0 set to
    /// Ipu0, so modes 1 and 2 are an exact pair; see tests/sensitivity_fd.rs): asked for one
    /// mode, it still finds the pair (cluster 0..2 reaches past the mode asked for) and
    /// reports the derivative of (f1 + f2) / 2; asked for two, both modes carry that value.
    /// Checked against the central difference of (f1 + f2) / 2 re-solved at v +- h, h = 1e-4 v,
    /// in S = (v / f) df/dv, with the tolerance of tests/sensitivity_fd.rs (1e-6 in S: its
    /// error budget, truncation <= 3.3e-7, rounding ~1e-9 and Eq. 15's own ~5e-8, applies as
    /// is). Rb keeps the symmetry; Ipu0 breaks it (the pair splits linearly, the mean does
    /// not kink).
    #[test]
    fn table_reports_the_pair_mean_at_a_symmetric_pose() {
        let mut p = A3Params::prototype();
        p.platform.inertia_kg_m2.y = p.platform.inertia_kg_m2.x;
        let home = Pose::from_deg_mm(0.0, 0.0, 775.0);
        let parameters = [Parameter::Rb, Parameter::Ipu0];
        let one = sensitivity_table(&p, &home, 1, &parameters).unwrap();
        assert_eq!(one.clusters, vec![0..2]);
        assert_eq!(one.degenerate, vec![true]);
        let two = sensitivity_table(&p, &home, 2, &parameters).unwrap();
        assert_eq!(two.degenerate, vec![true, true]);
        let mean_f = |q: &A3Params| {
            let f = analyze(q, &home, &ModalParams { modes: 2 })
                .unwrap()
                .modes
                .frequencies_hz;
            (f[0] + f[1]) / 2.0
        };
        let f0 = mean_f(&p);
        assert!((one.cluster_mean_hz[0] - f0).abs() < 1e-12 * f0);
        for (s1, s2) in one.sensitivities.iter().zip(&two.sensitivities) {
            assert_eq!(s1.dfreq_hz[0], s2.dfreq_hz[0]);
            assert_eq!(s2.dfreq_hz[0], s2.dfreq_hz[1]);
            let v = s1.value;
            let h = 1e-4 * v;
            let (mut plus, mut minus) = (p, p);
            s1.parameter.set(&mut plus, v + h);
            s1.parameter.set(&mut minus, v - h);
            let fd = (mean_f(&plus) - mean_f(&minus)) / (2.0 * h);
            let (s_fd, s_15) = (fd * v / f0, s1.dfreq_hz[0] * v / f0);
            assert!(
                (s_fd - s_15).abs() < 1e-6,
                "{}: S(table) {s_15:e}, S(FD) {s_fd:e}",
                s1.parameter.name()
            );
        }
    }

    #[test]
    fn clusters_are_maximal_runs_of_close_neighbours() {
        let f = [10.0, 10.0 + 1e-6, 11.0, 12.0, 12.0, 12.0 + 1e-7, 13.0];
        assert_eq!(degenerate_clusters(&f), vec![0..2, 2..3, 3..6, 6..7]);
        assert!(degenerate_clusters(&[]).is_empty());
    }
}
