//! The twin's own inverse position: the platform pose from the three R-plane constraints,
//! solved numerically, and every limb's frame.
//!
//! The FE model uses the closed form of Eq. 3 (phi = -psi and the parasitic p_x, p_y). The twin
//! does not: it takes from the pose only what the spec defines it by, the direction of the
//! platform normal w = Rz(psi) Rx(theta) e_z and the height z of A, and finds the remaining three
//! coordinates, a twist gamma about w and the horizontal position (p_x, p_y) of A, from the
//! mechanism itself: each S-joint centre A_i must lie in the plane of its revolute joint, the
//! plane through B_i normal to the revolute axis x_i (spec §1), so
//!
//! ```text
//! g_i(gamma, p_x, p_y) = (A_i - b_i) . x_i = 0,   i = 1, 2, 3,
//! A_i = p + Rot(w, gamma) T(theta, psi) a_i0,
//! ```
//!
//! with T the tilt that turns e_z into w about the horizontal axis e_z x w (Rodrigues'
//! formula). Newton's method with a central-difference Jacobian solves the three equations from
//! gamma = 0, p = (0, 0, z), the untwisted, unshifted platform.

use covalid_model::Geometry;
use nalgebra::{Matrix3, Vector3};

use super::TwinError;

/// Largest residual |g_i| accepted, m: far below any length the model resolves (a nanometre
/// on metre-scale positions is 1e-9 relative) and far above rounding (1e-16 m).
pub const RESIDUAL_TOLERANCE_M: f64 = 1e-12;

/// Newton iterations allowed; the equations are smooth and the start is close, so a handful
/// suffice (measured: 3 to 4 over the work plane).
const MAX_ITERATIONS: usize = 30;

/// The twin's pose input, SI units: the spec's Euler angles psi (precession) and theta
/// (nutation), and the height of A.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwinPose {
    /// Precession psi, rad.
    pub psi_rad: f64,
    /// Nutation (tilt) theta, rad.
    pub theta_rad: f64,
    /// Height of the platform centre A above the base plane, m.
    pub z_m: f64,
}

impl TwinPose {
    /// From scenario units: degrees and millimetres.
    pub fn from_deg_mm(psi_deg: f64, theta_deg: f64, z_mm: f64) -> Self {
        Self {
            psi_rad: psi_deg.to_radians(),
            theta_rad: theta_deg.to_radians(),
            z_m: z_mm * 1e-3,
        }
    }
}

/// One limb of the twin at a pose, base frame, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwinLimb {
    /// R-joint centre B_i.
    pub b: Vector3<f64>,
    /// S-joint centre A_i.
    pub a: Vector3<f64>,
    /// Distance |A_i - B_i|.
    pub d_m: f64,
    /// Limb frame as columns (x_i, y_i, z_i): x_i the revolute axis, z_i from B_i to A_i,
    /// y_i = z_i x x_i.
    pub frame: Matrix3<f64>,
}

impl TwinLimb {
    /// Unit vector from B_i to A_i (the limb axis).
    pub fn axis(&self) -> Vector3<f64> {
        self.frame.column(2).into_owned()
    }
    /// The point at arc length `arc_m` from A_i towards the rear end C_i.
    pub fn at(&self, arc_m: f64) -> Vector3<f64> {
        self.a - arc_m * self.axis()
    }
}

/// The mechanism at a pose, as the twin finds it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwinGeometry {
    /// Platform orientation (platform frame A-uvw to base frame).
    pub rotation: Matrix3<f64>,
    /// Platform centre A, base frame, m.
    pub p: Vector3<f64>,
    /// Twist about the platform normal found by Newton's method, rad (the spec's Eq. 3 says it
    /// is zero for this parametrisation; the twin does not assume it).
    pub twist_rad: f64,
    /// Largest |(A_i - b_i) . x_i| at the solution, m.
    pub residual_m: f64,
    /// The three limbs.
    pub limbs: [TwinLimb; 3],
}

/// Position angle of joint i (0-based): beta_i = 2 pi i / 3 - pi / 2 (spec §1).
fn beta(limb: usize) -> f64 {
    std::f64::consts::TAU * limb as f64 / 3.0 - std::f64::consts::FRAC_PI_2
}

/// Rotation by `angle` about the unit `axis` (Rodrigues).
fn rodrigues(axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let k = axis.cross_matrix();
    Matrix3::identity() + k * angle.sin() + k * k * (1.0 - angle.cos())
}

/// The platform normal w = Rz(psi) Rx(theta) e_z of the spec's z-x-z angles.
fn platform_normal(pose: &TwinPose) -> Vector3<f64> {
    let (sp, cp) = pose.psi_rad.sin_cos();
    let (st, ct) = pose.theta_rad.sin_cos();
    Vector3::new(sp * st, -cp * st, ct)
}

struct Problem {
    tilt: Matrix3<f64>,
    normal: Vector3<f64>,
    z_m: f64,
    /// Per limb: b_i, a_i0, x_i.
    joints: [(Vector3<f64>, Vector3<f64>, Vector3<f64>); 3],
}

impl Problem {
    fn rotation(&self, gamma: f64) -> Matrix3<f64> {
        rodrigues(&self.normal, gamma) * self.tilt
    }
    fn residuals(&self, x: &Vector3<f64>) -> Vector3<f64> {
        let r = self.rotation(x[0]);
        let p = Vector3::new(x[1], x[2], self.z_m);
        Vector3::from_fn(|i, _| {
            let (b, a0, axis) = &self.joints[i];
            (p + r * a0 - b).dot(axis)
        })
    }
}

/// Solve the twin's inverse position at `pose`. Refuses a pose where a limb's |A_i - B_i| is
/// not strictly between 0 and the limb length.
pub fn solve(geometry: &Geometry, pose: &TwinPose) -> Result<TwinGeometry, TwinError> {
    let normal = platform_normal(pose);
    let horizontal = Vector3::z().cross(&normal);
    let tilt = if horizontal.norm() > 0.0 {
        rodrigues(&horizontal.normalize(), horizontal.norm().atan2(normal.z))
    } else {
        Matrix3::identity()
    };
    let joints = std::array::from_fn(|i| {
        let (s, c) = beta(i).sin_cos();
        (
            geometry.rb_m * Vector3::new(c, s, 0.0),
            geometry.rp_m * Vector3::new(c, s, 0.0),
            Vector3::new(-s, c, 0.0),
        )
    });
    let problem = Problem {
        tilt,
        normal,
        z_m: pose.z_m,
        joints,
    };
    let mut x = Vector3::zeros();
    let mut g = problem.residuals(&x);
    let scale = geometry.rp_m.max(geometry.rb_m);
    for _ in 0..MAX_ITERATIONS {
        if g.amax() <= RESIDUAL_TOLERANCE_M {
            break;
        }
        // Central differences: h of 1e-6 of the unknowns' scale (radians, metres) leaves a
        // truncation error of h^2 relative, 1e-12, which Newton's contraction absorbs.
        let steps = [1e-6, 1e-6 * scale, 1e-6 * scale];
        let mut jac = Matrix3::zeros();
        for k in 0..3 {
            let mut up = x;
            let mut down = x;
            up[k] += steps[k];
            down[k] -= steps[k];
            jac.set_column(
                k,
                &((problem.residuals(&up) - problem.residuals(&down)) / (2.0 * steps[k])),
            );
        }
        let Some(dx) = jac.lu().solve(&(-g)) else {
            return Err(TwinError::Kinematics {
                residual_m: g.amax(),
            });
        };
        x += dx;
        g = problem.residuals(&x);
    }
    // NaN residuals (a degenerate start) fail too.
    if g.amax().is_nan() || g.amax() > RESIDUAL_TOLERANCE_M {
        return Err(TwinError::Kinematics {
            residual_m: g.amax(),
        });
    }
    let rotation = problem.rotation(x[0]);
    let p = Vector3::new(x[1], x[2], pose.z_m);
    let mut limbs = [None; 3];
    for (i, slot) in limbs.iter_mut().enumerate() {
        let (b, a0, axis) = problem.joints[i];
        let a = p + rotation * a0;
        let d = (a - b).norm();
        if !(d > 0.0 && d < geometry.limb_length_m) {
            return Err(TwinError::Unreachable {
                limb: i + 1,
                d_mm: d * 1e3,
                length_mm: geometry.limb_length_m * 1e3,
            });
        }
        // z_i is perpendicular to the revolute axis x_i to the residual (1e-12 relative).
        let z = (a - b) / d;
        let y = z.cross(&axis).normalize();
        *slot = Some(TwinLimb {
            b,
            a,
            d_m: d,
            frame: Matrix3::from_columns(&[axis, y, z]),
        });
    }
    Ok(TwinGeometry {
        rotation,
        p,
        twist_rad: x[0],
        residual_m: g.amax(),
        limbs: limbs.map(|l| l.expect("every limb is set in the loop above")),
    })
}
