use rapier3d_f64::prelude::*;
fn run(axis: JointAxis, others_locked: bool, rot: Rotation) -> f64 {
    let mut w = PhysicsWorld::new();
    w.gravity = Vector::ZERO;
    w.integration_parameters.dt = 1e-4;
    w.integration_parameters.num_solver_iterations = 4;
    let g = w.bodies.insert(RigidBodyBuilder::fixed());
    let (m, i) = (5.0, Vector::new(0.02, 0.03, 0.05));
    let b = w.bodies.insert(
        RigidBodyBuilder::dynamic()
            .pose(Pose::from_parts(Vector::new(0.1, 0.2, 0.3), rot))
            .additional_mass_properties(MassProperties::new(Vector::ZERO, m, i))
            .can_sleep(false),
    );
    let all = [
        JointAxis::LinX,
        JointAxis::LinY,
        JointAxis::LinZ,
        JointAxis::AngX,
        JointAxis::AngY,
        JointAxis::AngZ,
    ];
    let mut locked = JointAxesMask::empty();
    if others_locked {
        for a in all {
            if a != axis {
                locked |= a.into();
            }
        }
    }
    let mut j = GenericJointBuilder::new(locked)
        .local_frame1(Pose::from_parts(Vector::new(0.1, 0.2, 0.3), rot))
        .local_frame2(Pose::IDENTITY)
        .build();
    let k = if matches!(axis, JointAxis::AngX | JointAxis::AngY | JointAxis::AngZ) {
        1e3
    } else {
        1e6
    };
    let mut eff = 0.0;
    for a in all {
        if !others_locked || a == axis {
            j.set_motor_model(a, MotorModel::ForceBased);
            j.set_motor(
                a,
                0.0,
                0.0,
                if matches!(a, JointAxis::AngX | JointAxis::AngY | JointAxis::AngZ) {
                    1e3
                } else {
                    1e6
                },
                0.0,
            );
        }
    }
    w.impulse_joints.insert(g, b, j, true);
    w.step();
    let local_axis = |a: JointAxis| match a {
        JointAxis::LinX | JointAxis::AngX => Vector::X,
        JointAxis::LinY | JointAxis::AngY => Vector::Y,
        _ => Vector::Z,
    };
    let dir = rot * local_axis(axis);
    let ang = matches!(axis, JointAxis::AngX | JointAxis::AngY | JointAxis::AngZ);
    if ang {
        w.bodies[b].apply_torque_impulse(dir * 1e-3, true);
        eff = [i.x, i.y, i.z][(axis as usize) - 3];
    } else {
        w.bodies[b].apply_impulse(dir * 1e-3, true);
        eff = m;
    }
    // count zero crossings of velocity along dir
    let mut last = 0.0;
    let mut crossings = vec![];
    for step in 0..20000 {
        w.step();
        let v = if ang {
            w.bodies[b].angvel().dot(dir)
        } else {
            w.bodies[b].linvel().dot(dir)
        };
        if step > 0 && last > 0.0 && v <= 0.0 {
            crossings.push(step as f64 * 1e-4);
        }
        last = v;
    }
    let f = (crossings.len() - 1) as f64 / (crossings[crossings.len() - 1] - crossings[0]);
    let f0 = (k / eff).sqrt() / (2.0 * std::f64::consts::PI);
    println!(
        "{axis:?} locked_others={others_locked}: {f:.3} Hz vs {f0:.3} ({:+.3}%)",
        100.0 * (f / f0 - 1.0)
    );
    f
}
fn main() {
    let rot = Rotation::from_axis_angle(Vector::new(1.0, 2.0, 3.0).normalize(), 0.7);
    for locked in [true, false] {
        for a in [
            JointAxis::LinX,
            JointAxis::LinZ,
            JointAxis::AngX,
            JointAxis::AngY,
            JointAxis::AngZ,
        ] {
            run(a, locked, rot);
        }
    }
}
