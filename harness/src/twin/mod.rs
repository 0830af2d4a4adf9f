//! The independent time-domain twin: the A3 head as a lumped multibody model (rigid bodies and
//! springs) in rapier, struck by impulses on the platform, plus its own linearised modal
//! analysis.
//!
//! [`run`] builds the twin at a pose, solves its linearised modes, and runs one impulse test per
//! FE mode to compare: the impulse on the platform is that mode's platform motion weighted by
//! the platform's mass (`J = M_P phi_P`), which excites that mode most and its neighbours by
//! their platform-mass overlap only. The tests run in parallel.

pub mod convert;
pub mod linear;
pub mod lumped;
pub mod sim;

use covalid_model::{ModalSolution, ModelError};
use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;

use lumped::{AxisSpring, LumpedTwin, Side};
use sim::{Impulse, Response, SimParams};

/// Settings of the twin (the scenario's `[twin]` table), SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct TwinConfig {
    /// Rigid segments (elements) per limb, N.
    pub segments_per_limb: usize,
    /// Integration and sampling.
    pub sim: SimParams,
    /// Largest platform speed (of A, or r_p times its angular speed) the impulse gives, m/s.
    pub impulse_speed_m_per_s: f64,
    /// The stiffest spring, which bounds the step: its name and local frequency, rad/s.
    pub stiffest_spring: (String, f64),
}

/// Largest `omega_s h` the twin accepts for its stiffest spring, where omega_s is the spring's
/// local frequency on the two bodies it joins and h = dt / substeps. Rapier solves the springs
/// implicitly but by Gauss-Seidel sweeps: measured on the prototype at home, omega_s h = 1.4
/// (h = 6.25 us, 2 sweeps) kept the first modes within 0.03 to 0.15 % of the twin's own
/// eigenfrequencies, 2.75 gave -0.38 %, 5.5 gave -29 %.
pub const MAX_OMEGA_H: f64 = 1.5;

/// A spring axis too stiff for the time step.
#[derive(Debug, Clone, PartialEq)]
pub struct StepTooLarge {
    /// The spring, e.g. "limb 1 beam element 3, rotation about x".
    pub spring: String,
    /// Its local angular frequency, rad/s.
    pub omega_rad_s: f64,
    /// The largest dt (s) that would do with the configured substeps.
    pub dt_max_s: f64,
}

/// The stiffest spring axis of `twin` and its local angular frequency, rad/s: for each axis,
/// sqrt(k / m_eff) with m_eff the reduced mass (or reduced moment of inertia about the axis) of
/// the two sides (the ground is infinitely heavy).
pub fn stiffest_spring(twin: &LumpedTwin) -> (String, f64) {
    let mut worst = (String::new(), 0.0);
    let names = [
        "along x", "along y", "along z", "about x", "about y", "about z",
    ];
    for s in &twin.springs {
        for (axis, spring) in s.linear.iter().chain(&s.angular).enumerate() {
            let AxisSpring::Stiffness(k) = *spring else {
                continue;
            };
            let dir = s.frame.column(axis % 3).into_owned();
            let inertia_of = |i: usize| {
                let b = &twin.bodies[i];
                if axis < 3 {
                    b.mass_kg
                } else {
                    dir.dot(&(b.inertia_world() * dir))
                }
            };
            let inv = |side: Side| match side {
                Side::Ground => 0.0,
                Side::Body(i) => 1.0 / inertia_of(i),
            };
            let omega = (k * (inv(s.a) + inv(Side::Body(s.b)))).sqrt();
            if omega > worst.1 {
                worst = (format!("{}, {}", s.kind, names[axis]), omega);
            }
        }
    }
    worst
}

/// Check the time step against [`MAX_OMEGA_H`] for the twin's stiffest spring (as
/// [`stiffest_spring`] gives it: its name and local angular frequency, rad/s).
pub fn check_step(stiffest: &(String, f64), sim: &SimParams) -> Result<(), StepTooLarge> {
    let (spring, omega) = (&stiffest.0, stiffest.1);
    let h = sim.dt_s / sim.substeps as f64;
    if omega * h > MAX_OMEGA_H {
        return Err(StepTooLarge {
            spring: spring.clone(),
            omega_rad_s: omega,
            dt_max_s: MAX_OMEGA_H / omega * sim.substeps as f64,
        });
    }
    Ok(())
}

/// One impulse test and what it was for.
#[derive(Debug, Clone)]
pub struct ImpulseRun {
    /// The FE mode (0-based) whose platform motion shaped the impulse.
    pub target_mode: usize,
    /// The impulse.
    pub impulse: Impulse,
    /// The response.
    pub response: Response,
}

/// The twin solved and tested at one pose.
#[derive(Debug, Clone)]
pub struct TwinResult {
    /// The lumped model.
    pub twin: LumpedTwin,
    /// Its linearised modes (shapes over the body DOFs: 6 per body, platform last).
    pub eigen: ModalSolution,
    /// One impulse test per FE mode compared.
    pub runs: Vec<ImpulseRun>,
}

/// The platform's 6x6 mass matrix in the base frame (displacement of A, rotation).
pub fn platform_mass(twin: &LumpedTwin) -> nalgebra::Matrix6<f64> {
    let p = &twin.bodies[twin.platform];
    let mut m = nalgebra::Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * p.mass_kg));
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(&p.inertia_world());
    m
}

/// Build, solve and test the twin. `fe_platform_shapes[j]` is FE mode j's platform motion
/// (displacement of A, rotation); `rp_m` scales rotations into speeds for the impulse size.
pub fn run(
    twin: LumpedTwin,
    config: &TwinConfig,
    fe_platform_shapes: &[nalgebra::Vector6<f64>],
    rp_m: f64,
) -> Result<TwinResult, ModelError> {
    let linear = linear::linearize(&twin);
    let eigen = linear.modes(fe_platform_shapes.len().max(1) + 2)?;
    let mp = platform_mass(&twin);
    let runs = fe_platform_shapes
        .par_iter()
        .enumerate()
        .map(|(j, phi)| {
            let speed = Vector3::new(phi[0], phi[1], phi[2])
                .norm()
                .max(rp_m * Vector3::new(phi[3], phi[4], phi[5]).norm());
            let scale = if speed > 0.0 {
                config.impulse_speed_m_per_s / speed
            } else {
                0.0
            };
            let j_vec = mp * phi * scale;
            let impulse = Impulse {
                linear_n_s: Vector3::new(j_vec[0], j_vec[1], j_vec[2]),
                angular_n_m_s: Vector3::new(j_vec[3], j_vec[4], j_vec[5]),
            };
            let response = sim::impulse_test(&twin, &config.sim, &impulse);
            ImpulseRun {
                target_mode: j,
                impulse,
                response,
            }
        })
        .collect();
    Ok(TwinResult { twin, eigen, runs })
}
