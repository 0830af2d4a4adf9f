//! Inverse position of the 3-RPS mechanism (paper §2.3, Eqs. 1 to 3; spec §1).

use nalgebra::{Matrix3, Vector3};

use crate::{ModelError, params::Geometry};

/// A pose of the platform: the two free Euler angles and the height of A.
/// The third angle and the parasitic motions follow from Eq. 3.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Precession psi, rad.
    pub psi_rad: f64,
    /// Nutation theta (tilt of the platform), rad.
    pub theta_rad: f64,
    /// Height p_z of the platform centre A above the base plane, m.
    pub z_m: f64,
}

impl Pose {
    /// A pose from degrees and millimetres, the units of scenario files.
    pub fn from_deg_mm(psi_deg: f64, theta_deg: f64, z_mm: f64) -> Self {
        Self {
            psi_rad: psi_deg.to_radians(),
            theta_rad: theta_deg.to_radians(),
            z_m: z_mm * 1e-3,
        }
    }

    /// Work-plane plot coordinates (theta_x, theta_y) = theta (cos psi, sin psi), rad (Fig. 8).
    pub fn tilt_xy_rad(&self) -> (f64, f64) {
        (
            self.theta_rad * self.psi_rad.cos(),
            self.theta_rad * self.psi_rad.sin(),
        )
    }
}

/// Joint position angle beta_i = 2 pi (i - 1) / 3 - pi / 2, for `limb` = 0, 1, 2 (i = limb + 1).
pub fn joint_angle_rad(limb: usize) -> f64 {
    2.0 * std::f64::consts::PI * limb as f64 / 3.0 - std::f64::consts::FRAC_PI_2
}

/// The z-x-z Euler rotation R = Rz(psi) Rx(theta) Rz(phi) (the paper's matrix).
pub fn euler_zxz(psi: f64, theta: f64, phi: f64) -> Matrix3<f64> {
    let rz = |a: f64| {
        let (s, c) = a.sin_cos();
        Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
    };
    let (s, c) = theta.sin_cos();
    let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c);
    rz(psi) * rx * rz(phi)
}

/// One limb at a pose, all vectors in the base frame B-xyz, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimbPose {
    /// R-joint centre B_i = b_i.
    pub b: Vector3<f64>,
    /// S-joint centre A_i = p + R a_i0.
    pub a: Vector3<f64>,
    /// Lever from the platform centre A to A_i: r_i = R a_i0.
    pub r: Vector3<f64>,
    /// Rear end of the limb body, C_i = A_i - L s_i.
    pub c: Vector3<f64>,
    /// Distance d_i = |A_i - B_i|, m.
    pub d_m: f64,
    /// Limb frame as columns (x_i, y_i, z_i): x_i the revolute axis, z_i = s_i the unit
    /// vector from B_i to A_i, y_i = z_i x x_i.
    pub frame: Matrix3<f64>,
}

impl LimbPose {
    /// Revolute axis x_i (base frame).
    pub fn x_axis(&self) -> Vector3<f64> {
        self.frame.column(0).into_owned()
    }
    /// Limb direction s_i = z_i, from B_i towards A_i (base frame).
    pub fn s(&self) -> Vector3<f64> {
        self.frame.column(2).into_owned()
    }
}

/// The mechanism at a pose: Eqs. 1 to 3 solved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseGeometry {
    /// The pose asked for.
    pub pose: Pose,
    /// Third Euler angle phi = -psi, rad.
    pub phi_rad: f64,
    /// Platform orientation R (platform frame A-uvw to base frame).
    pub rotation: Matrix3<f64>,
    /// Position p of the platform centre A, m, including the parasitic p_x, p_y of Eq. 3.
    pub p: Vector3<f64>,
    /// The three limbs.
    pub limbs: [LimbPose; 3],
}

impl PoseGeometry {
    /// Eq. 3's constraint residuals (A_i - b_i) . x_i, m: zero for every pose, up to rounding.
    pub fn constraint_residuals_m(&self) -> [f64; 3] {
        self.limbs.map(|l| (l.a - l.b).dot(&l.x_axis()))
    }
}

/// Inverse position: the platform pose and every limb's joint distance and frame.
///
/// Refuses a pose whose d_i leaves (0, L) for any limb ([`ModelError::Unreachable`]).
pub fn inverse_position(geometry: &Geometry, pose: &Pose) -> Result<PoseGeometry, ModelError> {
    let Pose {
        psi_rad: psi,
        theta_rad: theta,
        z_m,
    } = *pose;
    let phi = -psi;
    let rotation = euler_zxz(psi, theta, phi);
    let parasitic = geometry.rp_m * (1.0 - theta.cos()) / 2.0;
    let p = Vector3::new(
        parasitic * (2.0 * psi).sin(),
        parasitic * (2.0 * psi).cos(),
        z_m,
    );
    let length = geometry.limb_length_m;

    let mut limbs = [None; 3];
    for (i, slot) in limbs.iter_mut().enumerate() {
        let beta = joint_angle_rad(i);
        let (sb, cb) = beta.sin_cos();
        let b = geometry.rb_m * Vector3::new(cb, sb, 0.0);
        let r = rotation * (geometry.rp_m * Vector3::new(cb, sb, 0.0));
        let a = p + r;
        let d = (a - b).norm();
        if !(d > 0.0 && d < length) {
            return Err(ModelError::Unreachable {
                limb: i + 1,
                d_mm: d * 1e3,
                length_mm: length * 1e3,
            });
        }
        let z = (a - b) / d;
        let x = Vector3::new(-sb, cb, 0.0);
        let y = z.cross(&x);
        let frame = Matrix3::from_columns(&[x, y, z]);
        *slot = Some(LimbPose {
            b,
            a,
            r,
            c: a - length * z,
            d_m: d,
            frame,
        });
    }
    Ok(PoseGeometry {
        pose: *pose,
        phi_rad: phi,
        rotation,
        p,
        limbs: limbs.map(|l| l.expect("every limb is set in the loop above")),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn home_pose_is_symmetric_and_level() {
        let g = Geometry {
            rp_m: 0.25,
            rb_m: 0.314,
            limb_length_m: 1.15,
        };
        let pg = inverse_position(&g, &Pose::from_deg_mm(0.0, 0.0, 775.0)).unwrap();
        let expected = (0.064f64.powi(2) + 0.775f64.powi(2)).sqrt();
        for l in &pg.limbs {
            // 1e-15 m: a few ulps of metre-scale coordinates.
            assert!((l.d_m - expected).abs() < 1e-15);
            assert!((l.frame.transpose() * l.frame - Matrix3::identity()).norm() < 1e-14);
            assert!((l.frame.determinant() - 1.0).abs() < 1e-14);
        }
    }

    #[test]
    fn unreachable_pose_names_the_limb() {
        let g = Geometry {
            rp_m: 0.25,
            rb_m: 0.314,
            limb_length_m: 1.15,
        };
        let err = inverse_position(&g, &Pose::from_deg_mm(0.0, 0.0, 1200.0)).unwrap_err();
        assert!(
            matches!(err, ModelError::Unreachable { limb: 1, .. }),
            "{err:?}"
        );
    }
}
