//! Closed forms of a machine: analytical references the check compares the FE model with
//! (`[[references]]` of type `analytical`). Written from the specs by hand, sharing nothing
//! with either model: this module finds the home geometry itself (no inverse position of
//! either model), turns placement frames itself, and sums series springs itself.
//!
//! All hold at the home pose (theta = 0), in the limit of limbs much stiffer than the joints
//! (the limbs' own compliance acts in series: with k_joint / k_limb = e the closed form lies
//! above the model by about e / 2 relative, which a scenario's tolerance must cover); the A3's
//! two scalar forms also with its R joints much stiffer than its S joints (the limbs held).
//!
//! - **Rigid limbs on joint springs** (any machine whose home pose has no parasitic motion: the
//!   platform level, untwisted, A on the base's axis): each limb's body axis at home is found
//!   by hand (a through limb's from its base joint's centre to A_i; a rail limb's carriage at
//!   distance L below A_i on its rail), its frame and its joints' rotation frames by
//!   docs/machine-spec.md §4. Every body is rigid: the platform (its mass matrix about A), each
//!   limb (its beam mass and lumped masses as a rod and points about A_i, its torsional
//!   inertia), each carriage; every joint is its springs between the two bodies at its centre
//!   (k_t along the limb frame, k_r about the rotation frame, released components free; the
//!   rail in its own frame). K = sum D^T K_joint D with D = [I, -[r]x; 0, I] the motion of the
//!   joint's centre on each body; `mode` k is the k-th lowest frequency of (K, M). The limit:
//!   limbs much stiffer than the joints (their bending, axial and torsional compliance in
//!   series with the joints' shifts the frequencies by about half the ratio). In the limit of
//!   stiff base joints too, its platform modes are the rigid platform on the platform joints
//!   alone.
//! - **Axial** (a three-fold symmetric RPS head, the A3): the platform translating along z. At
//!   home A_i - B_i = (r_p - r_b)(cos b_i, sin b_i, 0) + (0, 0, z), so the limb axis z_i has
//!   the vertical component z / d and y_i = z_i x x_i has (r_p - r_b) / d (x_i is
//!   horizontal). The S joint's springs k_y and k_z (each the series combination of its
//!   three components) then resist a vertical displacement with k_y ((r_p - r_b) / d)^2 +
//!   k_z (z / d)^2 each, and f = (1 / 2 pi) sqrt(3 (k_y (r_p - r_b)^2 + k_z z^2) / (d^2 m_p)).
//!   By the symmetry, this motion couples with no other.
//! - **Twist** (the same head): the platform turning about its normal. Each A_i moves along
//!   the tangent of its circle, which at home is the revolute axis x_i itself, so only k_x
//!   acts, at lever r_p: f = (1 / 2 pi) sqrt(3 r_p^2 k_x / I_pw0).

use covalid_model::Params;
use covalid_model::machine::{BaseSide, JointKind, Limb, Machine, SpringSet};
use nalgebra::{Matrix3, Matrix6, Vector3};

pub use crate::scenario::ClosedForm;

/// The series stiffness of a spring set per axis, N/m or N·m/rad: 1/k = sum of 1/k_c over its
/// components; 0 for a free axis.
fn series(set: &SpringSet) -> [f64; 3] {
    std::array::from_fn(|a| {
        let mut compliance = 0.0;
        for c in &set.components {
            match c.stiffness[a] {
                Some(k) => compliance += 1.0 / k,
                None => return 0.0,
            }
        }
        if set.components.is_empty() {
            0.0
        } else {
            1.0 / compliance
        }
    })
}

/// The base frame turned by `angle` about z, applied to `v`.
fn turned(angle: f64, v: &Vector3<f64>) -> Vector3<f64> {
    let (s, c) = angle.sin_cos();
    Vector3::new(c * v.x - s * v.y, s * v.x + c * v.y, v.z)
}

/// One limb at the home pose by hand: A_i, the body axis z_i (towards A_i) and the limb frame.
struct HomeLimb {
    a: Vector3<f64>,
    frame: Matrix3<f64>,
    platform_rotation: Matrix3<f64>,
}

/// `v` made perpendicular to the unit `z`, normalised.
fn across(v: &Vector3<f64>, z: &Vector3<f64>) -> Option<Vector3<f64>> {
    let p = v - z * v.dot(z);
    (p.norm() > 1e-9 * v.norm()).then(|| p.normalize())
}

fn home_limb(limb: &Limb, z_m: f64) -> Result<HomeLimb, String> {
    let a = Vector3::new(0.0, 0.0, z_m) + turned(limb.angle_rad, &limb.platform_joint.point_m);
    let (station, base_joint) = match &limb.base {
        BaseSide::Through { joint, .. } => (turned(limb.angle_rad, &joint.point_m), joint),
        BaseSide::Rail { rail, joint, .. } => {
            let o = turned(limb.angle_rad, &rail.origin_m);
            let e = turned(limb.angle_rad, &rail.direction).normalize();
            let w = a - o;
            let along = w.dot(&e);
            let off = w.norm_squared() - along * along;
            let l = limb.body.length_m;
            if off >= l * l {
                return Err("a rail limb's body does not reach its platform joint at home".into());
            }
            (o + e * (along - (l * l - off).sqrt()), joint)
        }
    };
    let z = (a - station).normalize();
    let axis_of = |kind: JointKind, axis: Option<Vector3<f64>>| match kind {
        JointKind::R | JointKind::U => axis.map(|v| turned(limb.angle_rad, &v).normalize()),
        _ => None,
    };
    let base_axis = axis_of(base_joint.kind, base_joint.axis);
    let platform_axis = axis_of(limb.platform_joint.kind, limb.platform_joint.axis);
    // An R's axis must be perpendicular to the body at a closed pose: the home pose has no
    // parasitic motion only if the hand geometry closes.
    for (kind, axis) in [
        (base_joint.kind, base_axis),
        (limb.platform_joint.kind, platform_axis),
    ] {
        if let (JointKind::R, Some(x)) = (kind, axis)
            && x.dot(&z).abs() > 1e-9
        {
            return Err(format!(
                "the closed form needs a home pose without parasitic motion, and at the level, \
                 untwisted home pose this limb's R axis is not perpendicular to its body \
                 (cos = {:.2e}): the machine moves parasitically there",
                x.dot(&z)
            ));
        }
    }
    let x = base_axis
        .or(platform_axis)
        .and_then(|v| across(&v, &z))
        .ok_or("a limb without a joint axis")?;
    let frame = Matrix3::from_columns(&[x, z.cross(&x), z]);
    let platform_rotation = match (limb.platform_joint.kind, platform_axis) {
        (JointKind::R, Some(r)) => {
            let y = z.cross(&r).normalize();
            Matrix3::from_columns(&[r, y, r.cross(&y)])
        }
        (JointKind::U, Some(a1)) => {
            let a2 = z.cross(&a1).normalize();
            Matrix3::from_columns(&[a1, a2, a1.cross(&a2)])
        }
        _ => frame,
    };
    Ok(HomeLimb {
        a,
        frame,
        platform_rotation,
    })
}

/// Whether `form` applies to `params` at `pose`; why not, if it does not.
pub fn applies(form: ClosedForm, params: &Params, theta_deg: f64, z_mm: f64) -> Result<(), String> {
    if theta_deg != 0.0 {
        return Err("a pose with theta = 0: the closed forms hold at the home pose".into());
    }
    let machine = &params.machine;
    for limb in &machine.limbs {
        home_limb(limb, z_mm * 1e-3).map(|_| ())?;
    }
    match form {
        // Every limb closed by hand at the level, untwisted home (checked above): the home
        // pose has no parasitic motion.
        ClosedForm::RigidLimbsOnJointSprings => Ok(()),
        ClosedForm::PlatformAxialOnSJoints | ClosedForm::PlatformTwistOnSJoints => {
            let three_fold =
                machine.limbs.len() == 3 && machine.limbs.iter().all(|l| {
                    matches!(&l.base, BaseSide::Through { joint, .. } if joint.kind == JointKind::R)
                        && l.platform_joint.kind == JointKind::S
                        && *l
                            == Limb {
                                angle_rad: l.angle_rad,
                                ..machine.limbs[0].clone()
                            }
                }) && (0..3).all(|i| {
                    let d = machine.limbs[i].angle_rad - machine.limbs[0].angle_rad;
                    ((d - std::f64::consts::TAU * i as f64 / 3.0).sin()).abs() < 1e-12
                });
            // The forms' lever arms are r_p and r_b: every joint centre on its limb's radial
            // line, in the base's and the platform's planes. An offset along the tangent t
            // (placement y) or the normal z moves the lever and couples the platform's axial
            // and twist motions with its tilts, which the scalar forms leave out.
            let radial = |p: &Vector3<f64>| p.y == 0.0 && p.z == 0.0;
            let off_line = machine.limbs.iter().enumerate().find_map(|(i, l)| {
                let base = match &l.base {
                    BaseSide::Through { joint, .. } => joint.point_m,
                    BaseSide::Rail { .. } => Vector3::zeros(),
                };
                [("platform", l.platform_joint.point_m), ("base", base)]
                    .into_iter()
                    .find(|(_, p)| !radial(p))
                    .map(|(side, p)| (i + 1, side, p))
            });
            if let (true, Some((limb, side, p))) = (three_fold, off_line) {
                Err(format!(
                    "joint centres on their limbs' radial lines in the base and platform planes: \
                     limb {limb}'s {side} joint is offset along t by {:.4} m and along z by \
                     {:.4} m (placement frame), which moves the forms' lever arms; use \
                     \"rigid-limbs-on-joint-springs\", which takes the geometry as it is",
                    p.y, p.z
                ))
            } else if three_fold {
                Ok(())
            } else {
                Err(
                    "a three-fold symmetric 3-RPS head (three identical RPS limbs 120 deg apart); \
                     for any other machine use \"rigid-limbs-on-joint-springs\""
                        .into(),
                )
            }
        }
    }
}

/// A rigid body of the rigid-limb model: its 6x6 mass matrix about its reference point (base
/// frame; u the displacement of the point, theta the small rotation) and the point.
struct RigidBody {
    point: Vector3<f64>,
    mass: Matrix6<f64>,
}

/// The mass matrix of point masses (m_k at r_k from the reference point) and a rod along the
/// unit `axis` from the point back to `length` (line density `rho_a`, torsional inertia
/// `rho_ip` per length): KE = 1/2 sum m |u + theta x r|^2 gives
/// `[m I, -m [c]x; m [c]x, sum m (|r|^2 I - r r^T)]` with c the first moment over m; the rod's
/// integrals are rho_a L (its mass), rho_a L^2 / 2 (first moment, along -axis) and
/// rho_a L^3 / 3 (I - axis axis^T) plus rho_ip L axis axis^T about the point.
fn rigid_mass(
    points: &[(f64, Vector3<f64>)],
    rod: Option<(Vector3<f64>, f64, f64, f64)>,
) -> Matrix6<f64> {
    let mut m = 0.0;
    let mut first = Vector3::zeros();
    let mut inertia = Matrix3::zeros();
    for (mk, r) in points {
        m += mk;
        first += *mk * r;
        inertia += *mk * (Matrix3::identity() * r.norm_squared() - r * r.transpose());
    }
    if let Some((axis, length, rho_a, rho_ip)) = rod {
        m += rho_a * length;
        first -= axis * (rho_a * length * length / 2.0);
        let zz = axis * axis.transpose();
        inertia +=
            (Matrix3::identity() - zz) * (rho_a * length.powi(3) / 3.0) + zz * (rho_ip * length);
    }
    let c = first.cross_matrix();
    let mut out = Matrix6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * m));
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-c));
    out.fixed_view_mut::<3, 3>(3, 0).copy_from(&c);
    out.fixed_view_mut::<3, 3>(3, 3).copy_from(&inertia);
    out
}

/// The motion (translation, rotation) at `at` of a body whose reference point is `point`:
/// `[I, -[at - point]x; 0, I]`.
fn point_map(at: &Vector3<f64>, point: &Vector3<f64>) -> Matrix6<f64> {
    let mut d = Matrix6::identity();
    d.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(-(at - point).cross_matrix()));
    d
}

/// A spring of the rigid-limb model: its first body (`None`: the ground), its second body,
/// the joint's centre and its 6x6 stiffness about that centre.
type Spring = (Option<usize>, usize, Vector3<f64>, Matrix6<f64>);

/// The lowest frequencies of the machine at home with rigid limbs (and carriages) on its joint
/// springs, Hz, ascending: every body rigid, every joint its springs (translational along the
/// limb frame, rotational about the joint's rotation frame, the rail in its own frame;
/// released components free), the masses where the description puts them. The FE model tends
/// to it as its limbs' bending, axial and torsional stiffness grows against the joints'.
pub fn rigid_limbs_hz(machine: &Machine, z_m: f64) -> Result<Vec<f64>, String> {
    let p = Vector3::new(0.0, 0.0, z_m);
    let pl = &machine.platform;
    let (dg, o) = (pl.inertia_kg_m2, pl.inertia_products_kg_m2);
    let inertia = Matrix3::new(dg.x, o.x, o.y, o.x, dg.y, o.z, o.y, o.z, dg.z);
    let c = pl.centre_of_mass_m;
    let cx = c.cross_matrix();
    let mut platform_mass = Matrix6::zeros();
    platform_mass
        .fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * pl.mass_kg));
    platform_mass
        .fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(-pl.mass_kg * cx));
    platform_mass
        .fixed_view_mut::<3, 3>(3, 0)
        .copy_from(&(pl.mass_kg * cx));
    platform_mass
        .fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&(inertia - pl.mass_kg * cx * cx));
    let mut bodies = vec![RigidBody {
        point: p,
        mass: platform_mass,
    }];
    let mut springs: Vec<Spring> = Vec::new();
    let six = |ft: &Matrix3<f64>, kt: [f64; 3], fr: &Matrix3<f64>, kr: [f64; 3]| {
        let mut k = Matrix6::zeros();
        k.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(ft * Matrix3::from_diagonal(&Vector3::from(kt)) * ft.transpose()));
        k.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(fr * Matrix3::from_diagonal(&Vector3::from(kr)) * fr.transpose()));
        k
    };
    for limb in &machine.limbs {
        let h = home_limb(limb, z_m)?;
        let z = h.frame.column(2).into_owned();
        let body = &limb.body;
        let area = match body.section {
            covalid_model::machine::Section::HollowBox {
                w1_m,
                w2_m,
                h1_m,
                h2_m,
                ..
            } => w1_m * h1_m - w2_m * h2_m,
            covalid_model::machine::Section::Tube {
                outer_diameter_m,
                inner_diameter_m,
                ..
            } => std::f64::consts::PI * (outer_diameter_m.powi(2) - inner_diameter_m.powi(2)) / 4.0,
            covalid_model::machine::Section::Given { area_m2, .. } => area_m2,
        };
        let polar = match body.section {
            covalid_model::machine::Section::HollowBox {
                w1_m,
                w2_m,
                h1_m,
                h2_m,
                ..
            } => {
                (w1_m * h1_m.powi(3) - w2_m * h2_m.powi(3) + h1_m * w1_m.powi(3)
                    - h2_m * w2_m.powi(3))
                    / 12.0
            }
            covalid_model::machine::Section::Tube {
                outer_diameter_m,
                inner_diameter_m,
                ..
            } => {
                std::f64::consts::PI * (outer_diameter_m.powi(4) - inner_diameter_m.powi(4)) / 32.0
            }
            covalid_model::machine::Section::Given {
                ix_m4,
                iy_m4,
                polar_m4,
                ..
            } => polar_m4.unwrap_or(ix_m4 + iy_m4),
        };
        let rho = body.material.density_kg_per_m3;
        let (station_arc, base_joint, rail) = match &limb.base {
            BaseSide::Through { joint, .. } => {
                let b = turned(limb.angle_rad, &joint.point_m);
                ((h.a - b).norm(), joint, None)
            }
            BaseSide::Rail {
                rail,
                carriage,
                joint,
            } => (body.length_m, joint, Some((rail, carriage))),
        };
        let station = h.a - z * station_arc;
        let mut points = vec![
            (limb.platform_joint.mass_kg, Vector3::zeros()),
            (base_joint.mass_kg, -z * station_arc),
        ];
        for m in &limb.masses {
            let arc = match m.station {
                covalid_model::machine::Station::Front => 0.0,
                covalid_model::machine::Station::BaseJoint => station_arc,
                covalid_model::machine::Station::Rear => body.length_m,
            };
            points.push((m.mass_kg, -z * arc));
        }
        let index = bodies.len();
        bodies.push(RigidBody {
            point: h.a,
            mass: rigid_mass(&points, Some((z, body.length_m, rho * area, rho * polar))),
        });
        springs.push((
            Some(0),
            index,
            h.a,
            six(
                &h.frame,
                series(&limb.platform_joint.translational),
                &h.platform_rotation,
                series(&limb.platform_joint.rotational),
            ),
        ));
        let base_rotation = rotation_frame(base_joint, limb.angle_rad, &z, &h.frame);
        let base_k = six(
            &h.frame,
            series(&base_joint.translational),
            &base_rotation,
            series(&base_joint.rotational),
        );
        match rail {
            None => springs.push((None, index, station, base_k)),
            Some((rail, carriage)) => {
                let e = turned(limb.angle_rad, &rail.direction).normalize();
                let axis = match base_joint.kind {
                    JointKind::R | JointKind::U => base_joint.axis,
                    _ => rail.x_axis,
                }
                .map(|v| turned(limb.angle_rad, &v))
                .ok_or("a rail frame without an axis")?;
                let x = across(&axis, &e).ok_or("a rail along its base joint's axis")?;
                let frame = Matrix3::from_columns(&[x, e.cross(&x), e]);
                let ci = bodies.len();
                let mut cm = Matrix6::zeros();
                cm.fixed_view_mut::<3, 3>(0, 0)
                    .copy_from(&(Matrix3::identity() * carriage.mass_kg));
                cm.fixed_view_mut::<3, 3>(3, 3).copy_from(
                    &(frame * Matrix3::from_diagonal(&carriage.inertia_kg_m2) * frame.transpose()),
                );
                bodies.push(RigidBody {
                    point: station,
                    mass: cm,
                });
                springs.push((Some(ci), index, station, base_k));
                springs.push((
                    None,
                    ci,
                    station,
                    six(
                        &frame,
                        series(&rail.translational),
                        &frame,
                        series(&rail.rotational),
                    ),
                ));
            }
        }
    }
    let n = 6 * bodies.len();
    let mut k = nalgebra::DMatrix::zeros(n, n);
    let mut m = nalgebra::DMatrix::zeros(n, n);
    for (i, b) in bodies.iter().enumerate() {
        m.view_mut((6 * i, 6 * i), (6, 6)).copy_from(&b.mass);
    }
    for (a, b, at, ks) in &springs {
        // Relative motion at the joint: the second body's minus the first's (or the ground's).
        let mut sides = vec![(*b, point_map(at, &bodies[*b].point))];
        if let Some(a) = a {
            sides.push((*a, -point_map(at, &bodies[*a].point)));
        }
        for (i, di) in &sides {
            for (j, dj) in &sides {
                let block = di.transpose() * ks * dj;
                let mut target = k.view_mut((6 * i, 6 * j), (6, 6));
                target += block;
            }
        }
    }
    let k = (&k + k.transpose()) * 0.5;
    let m = (&m + m.transpose()) * 0.5;
    let l = m
        .cholesky()
        .ok_or("the rigid bodies' mass matrix is not positive definite")?;
    let li = l.l().try_inverse().ok_or("a singular mass factor")?;
    let a = &li * k * li.transpose();
    let mut lambda: Vec<f64> = nalgebra::SymmetricEigen::new((&a + a.transpose()) * 0.5)
        .eigenvalues
        .iter()
        .copied()
        .collect();
    lambda.sort_by(f64::total_cmp);
    if lambda[0] <= 1e-9 * lambda[lambda.len() - 1] {
        return Err("the joints leave a rigid body a free motion".into());
    }
    Ok(lambda
        .iter()
        .map(|l| l.sqrt() / std::f64::consts::TAU)
        .collect())
}

/// A joint's rotation frame at home (docs/machine-spec.md §4), from its own axis.
fn rotation_frame(
    joint: &covalid_model::machine::Joint,
    angle: f64,
    z: &Vector3<f64>,
    frame: &Matrix3<f64>,
) -> Matrix3<f64> {
    let axis = joint.axis.map(|v| turned(angle, &v).normalize());
    match (joint.kind, axis) {
        (JointKind::R, Some(r)) => {
            let y = z.cross(&r).normalize();
            Matrix3::from_columns(&[r, y, r.cross(&y)])
        }
        (JointKind::U, Some(a1)) => {
            let a2 = z.cross(&a1).normalize();
            Matrix3::from_columns(&[a1, a2, a1.cross(&a2)])
        }
        _ => *frame,
    }
}

/// The closed form's frequency, Hz, of FE mode `mode` (1-based) at the home pose of height
/// `z_mm` (theta = 0, checked by [`applies`] when the scenario was read).
pub fn frequency_hz(form: ClosedForm, params: &Params, z_mm: f64, mode: usize) -> f64 {
    let machine = &params.machine;
    let z = z_mm * 1e-3;
    let tau = std::f64::consts::TAU;
    match form {
        ClosedForm::RigidLimbsOnJointSprings => rigid_limbs_hz(machine, z)
            .ok()
            .and_then(|f| f.get(mode - 1).copied())
            .unwrap_or(f64::NAN),
        ClosedForm::PlatformAxialOnSJoints | ClosedForm::PlatformTwistOnSJoints => {
            let limb = &machine.limbs[0];
            let [kx, ky, kz] = series(&limb.platform_joint.translational);
            let rp = limb.platform_joint.point_m.xy().norm();
            let rb = match &limb.base {
                BaseSide::Through { joint, .. } => joint.point_m.xy().norm(),
                BaseSide::Rail { .. } => f64::NAN,
            };
            if form == ClosedForm::PlatformAxialOnSJoints {
                let radial = rp - rb;
                let d2 = radial * radial + z * z;
                (3.0 * (ky * radial * radial + kz * z * z) / (d2 * machine.platform.mass_kg)).sqrt()
                    / tau
            } else {
                (3.0 * rp * rp * kx / machine.platform.inertia_kg_m2.z).sqrt() / tau
            }
        }
    }
}

/// How the closed form is written, for the table's source column.
pub fn formula(form: ClosedForm) -> &'static str {
    match form {
        ClosedForm::PlatformAxialOnSJoints => {
            "f = sqrt(3 (k_y (r_p - r_b)^2 + k_z z^2) / (d^2 m_p)) / 2 pi (rigid platform along z on the S joints)"
        }
        ClosedForm::PlatformTwistOnSJoints => {
            "f = sqrt(3 r_p^2 k_x / I_pw0) / 2 pi (rigid platform about its normal on the S joints)"
        }
        ClosedForm::RigidLimbsOnJointSprings => {
            "f_k = sqrt(lambda_k(K, M)) / 2 pi of rigid limbs, carriages and platform on the joint springs (K = sum D^T K_joint D, M of each rigid body)"
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The prototype's numbers by hand: k_y = 1/(1/33.3 + 1/270 + 1/1818) N/um = 29.1683 N/um,
    /// k_z = 1/(1/436 + 1/588 + 1/2174) N/um = 224.505 N/um, r_p - r_b = -64 mm, z = 775 mm:
    /// k_eff = 3 (29.1683 * 64^2 + 224.505 * 775^2) / (64^2 + 775^2) = 669.546 N/um, and
    /// f = sqrt(669.546e6 / 157.4) / 2 pi = 328.253 Hz. Twist: k_x = 1/(1/31.4 + 1/1219 +
    /// 1/4000) = 30.3790 N/um, f = sqrt(3 * 0.25^2 * 30.3790e6 / 3.74) / 2 pi = 196.414 Hz.
    #[test]
    fn prototype_closed_forms_by_hand() {
        let p = Params::prototype();
        let axial = frequency_hz(ClosedForm::PlatformAxialOnSJoints, &p, 775.0, 4);
        let twist = frequency_hz(ClosedForm::PlatformTwistOnSJoints, &p, 775.0, 3);
        // 1e-5: the hand values above carry six digits.
        assert!((axial / 328.253 - 1.0).abs() < 1e-5, "{axial}");
        assert!((twist / 196.414 - 1.0).abs() < 1e-5, "{twist}");
    }

    /// Joints off their radial lines (10 mm along t, or along z) void the scalar
    /// forms, which say so by limb and side; the rigid-limb form still applies (it builds its
    /// matrices from the joints' actual centres).
    #[test]
    fn offset_joints_refuse_the_scalar_forms() {
        for offset in [Vector3::new(0.0, 0.01, 0.0), Vector3::new(0.0, 0.0, 0.01)] {
            let mut p = Params::prototype();
            // Both sides alike, so that the body stays perpendicular to its R axis and the
            // home pose closes without parasitic motion.
            for l in &mut p.machine.limbs {
                l.platform_joint.point_m += offset;
                if let BaseSide::Through { joint, .. } = &mut l.base {
                    joint.point_m += offset;
                }
            }
            for form in [
                ClosedForm::PlatformAxialOnSJoints,
                ClosedForm::PlatformTwistOnSJoints,
            ] {
                let e = applies(form, &p, 0.0, 775.0).unwrap_err();
                assert!(e.contains("limb 1's platform joint is offset"), "{e}");
            }
            assert!(applies(ClosedForm::RigidLimbsOnJointSprings, &p, 0.0, 775.0).is_ok());
        }
        let p = Params::prototype();
        assert!(applies(ClosedForm::PlatformAxialOnSJoints, &p, 0.0, 775.0).is_ok());
    }

    /// The rigid-limb form with joints off their radial lines, checked against the FE model
    /// in its limit: the prototype with every joint spring 1e4 times softer (the limbs then
    /// rigid against them, as in exechon-analytical-soft-joints.toml) and each joint moved
    /// 40 mm along t (both sides alike, so the body stays perpendicular to its tangential R
    /// axis and home closes without parasitic motion), the S joints 30 mm below the platform's
    /// plane and the R joints 20 mm above the base's. The six lowest frequencies agree to
    /// 1e-4 relative: the limbs' compliance in series with the softened joints puts the FE
    /// below the hand model by about half their stiffness ratio (measured here 0.8e-5 to
    /// 2.8e-5 below, f1 the largest; 1e-4 is 3.5 times that). The test has power: the same
    /// machine without the offsets is 3.3 to 6.1 % away (measured), so a form that dropped
    /// the offsets (took the joints on their radial lines) would fail it 300 times over.
    #[test]
    fn the_rigid_limb_form_follows_offset_joints() {
        use crate::scenario::PoseSpec;
        let soft = |p: &mut Params| {
            for l in &mut p.machine.limbs {
                let mut sets = vec![
                    &mut l.platform_joint.translational,
                    &mut l.platform_joint.rotational,
                ];
                if let BaseSide::Through { joint, .. } = &mut l.base {
                    sets.push(&mut joint.translational);
                    sets.push(&mut joint.rotational);
                }
                for set in sets {
                    for c in &mut set.components {
                        for k in c.stiffness.iter_mut().flatten() {
                            *k *= 1e-4;
                        }
                    }
                }
            }
        };
        let mut plain = Params::prototype();
        soft(&mut plain);
        let mut offset = plain.clone();
        for l in &mut offset.machine.limbs {
            l.platform_joint.point_m += Vector3::new(0.0, 0.04, -0.03);
            if let BaseSide::Through { joint, .. } = &mut l.base {
                joint.point_m += Vector3::new(0.0, 0.04, 0.02);
            }
        }
        let home = PoseSpec {
            psi_deg: 0.0,
            theta_deg: 0.0,
            z_mm: 775.0,
        }
        .to_pose();
        let fe = covalid_model::analyze(&offset, &home, &covalid_model::ModalParams { modes: 6 })
            .unwrap();
        let hand = rigid_limbs_hz(&offset.machine, 0.775).unwrap();
        let without = rigid_limbs_hz(&plain.machine, 0.775).unwrap();
        let mut moved: f64 = 0.0;
        for (k, f) in fe.modes.frequencies_hz.iter().enumerate() {
            let gap = f / hand[k] - 1.0;
            eprintln!(
                "f{}: FE {f:.6} Hz, hand {:.6} Hz ({gap:+.2e}); without the offsets {:.6} Hz",
                k + 1,
                hand[k],
                without[k]
            );
            assert!(gap.abs() < 1e-4, "f{}: {gap:e}", k + 1);
            moved = moved.max((f / without[k] - 1.0).abs());
        }
        // 100 times the tolerance, a third of what the offsets move: a form blind to them fails.
        assert!(moved > 1e-2, "the offsets moved no mode: {moved:e}");
    }

    /// The rigid-limb form contains both scalar forms for the A3 when its limbs are held (R
    /// joints 1e6 times stiffer): its axial and twist frequencies are among its lowest (the
    /// symmetric machine decouples them), to the held limbs' residual compliance in series
    /// (S joints at 30 N/um against R joints at 3.8e8 N/um: 1e-7) plus rounding.
    #[test]
    fn the_rigid_limb_form_holds_the_a3_forms() {
        let p = Params::prototype();
        // The R joints 1e6 times stiffer: the limbs held, as the scalar forms assume.
        let mut held = p.clone();
        for l in &mut held.machine.limbs {
            if let BaseSide::Through { joint, .. } = &mut l.base {
                for set in [&mut joint.translational, &mut joint.rotational] {
                    for c in &mut set.components {
                        for k in c.stiffness.iter_mut().flatten() {
                            *k *= 1e6;
                        }
                    }
                }
            }
        }
        let six = rigid_limbs_hz(&held.machine, 0.775).unwrap();
        for form in [
            ClosedForm::PlatformAxialOnSJoints,
            ClosedForm::PlatformTwistOnSJoints,
        ] {
            let f = frequency_hz(form, &p, 775.0, 1);
            // 1e-6: the compliance in series above, 1e-7, with a margin.
            assert!(
                six.iter().any(|g| (g / f - 1.0).abs() < 1e-6),
                "{form:?}: {f} not among {six:?}"
            );
        }
    }
}
