//! Recursive Newton-Euler: inverse dynamics `tau = M(q) qdd + h(q, v) - J^T f_ext`.

use super::spatial::Motion;
use super::{dof_motion, joint_frame_and_velocity, joint_velocity, Scratch};
use crate::model::{JointMotion, Model};
use nalgebra::DVector;

/// Generalised forces that produce accelerations `qdd` at `(q, v)`, under gravity and the
/// external forces `f_ext` (body frames; may be empty), written to `scratch.tau`.
pub fn rnea(
    model: &Model,
    q: &DVector<f64>,
    v: &DVector<f64>,
    qdd: &DVector<f64>,
    f_ext: &[super::spatial::Force],
    s: &mut Scratch,
) {
    let (q, v, qdd) = (q.as_slice(), v.as_slice(), qdd.as_slice());
    let gravity_acc = Motion::new(nalgebra::Vector3::zeros(), -model.gravity);
    for (i, b) in model.bodies.iter().enumerate() {
        let (up, vj) = joint_frame_and_velocity(b, q, v);
        s.pose_up[i] = up;
        let aj = joint_velocity(&b.motion, &qdd[b.idx_v..b.idx_v + b.nv()]);
        let (vel, acc) = match b.parent {
            Some(p) => (
                up.inv_act_motion(&s.vel[p]) + vj,
                up.inv_act_motion(&s.acc[p]),
            ),
            None => (vj, up.inv_act_motion(&gravity_acc)),
        };
        let acc = acc + aj + vel.cross_motion(&vj);
        s.vel[i] = vel;
        s.acc[i] = acc;
        let mut f = b.inertia.mul_motion(&acc) + vel.cross_force(&b.inertia.mul_motion(&vel));
        if let Some(fe) = f_ext.get(i) {
            f -= *fe;
        }
        s.force[i] = f;
    }
    for i in (0..model.bodies.len()).rev() {
        let b = &model.bodies[i];
        let f = s.force[i];
        match b.motion {
            JointMotion::Free => {
                for k in 0..6 {
                    s.tau[b.idx_v + k] = dof_motion(&b.motion, k).dot(&f);
                }
            }
            _ => {
                s.tau[b.idx_v] = dof_motion(&b.motion, 0).dot(&f) + b.armature * qdd[b.idx_v];
            }
        }
        if let Some(p) = b.parent {
            let fp = s.pose_up[i].act_force(&f);
            s.force[p] += fp;
        }
    }
}

/// Gravity torques `g(q)` (what holds the robot still), into `scratch.tau`.
/// Allocates nothing: the zero velocity and acceleration come from the scratch.
pub fn gravity_torques(model: &Model, q: &DVector<f64>, s: &mut Scratch) {
    let z = std::mem::take(&mut s.zeros);
    rnea(model, q, &z, &z, &[], s);
    s.zeros = z;
}
