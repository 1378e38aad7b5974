//! Forward kinematics of bodies and frames, energies, momentum.

use super::spatial::{Force, Motion, Pose, Vec3};
use super::{joint_frame_and_velocity, Scratch};
use crate::model::Model;
use nalgebra::DVector;

/// Kinetic, potential (zero at the world origin's height) and mechanical energy, J.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Energy {
    pub kinetic: f64,
    pub potential: f64,
}

impl Energy {
    pub fn mechanical(&self) -> f64 {
        self.kinetic + self.potential
    }
}

/// World velocity of the world point `x` fixed in a body at world pose `pose` moving with body
/// velocity `vel` (body frame).
#[inline]
pub fn point_velocity(pose: &Pose, vel: &Motion, x: &Vec3) -> Vec3 {
    let local = pose.rot.transpose() * (x - pose.trans);
    pose.rot * (vel.v + vel.w.cross(&local))
}

/// Body poses in the world and body velocities (body frame), into `scratch`.
pub fn forward_kinematics(model: &Model, q: &DVector<f64>, v: &DVector<f64>, s: &mut Scratch) {
    let (q, v) = (q.as_slice(), v.as_slice());
    for (i, b) in model.bodies.iter().enumerate() {
        let (up, vj) = joint_frame_and_velocity(b, q, v);
        s.pose_up[i] = up;
        if b.nv() == 1 {
            s.rotor_energy[i] = 0.5 * b.armature * v[b.idx_v] * v[b.idx_v];
        }
        match b.parent {
            Some(p) => {
                s.pose_world[i] = s.pose_world[p].compose(&up);
                s.vel[i] = up.inv_act_motion(&s.vel[p]) + vj;
            }
            None => {
                s.pose_world[i] = up;
                s.vel[i] = vj;
            }
        }
    }
}

/// The world placement of every URDF link frame (merged fixed links included), after
/// [`forward_kinematics`].
pub fn frame_poses(model: &Model, s: &Scratch, out: &mut [Pose]) {
    for (f, o) in model.frames.iter().zip(out.iter_mut()) {
        *o = match f.body {
            Some(b) => s.pose_world[b].compose(&f.placement),
            None => f.placement,
        };
    }
}

/// Energies after [`forward_kinematics`].
pub fn energy(model: &Model, s: &Scratch) -> Energy {
    let mut kinetic = 0.0;
    let mut potential = 0.0;
    for (i, b) in model.bodies.iter().enumerate() {
        let vel: Motion = s.vel[i];
        kinetic += 0.5 * vel.dot(&b.inertia.mul_motion(&vel)) + s.rotor_energy[i];
        let com = s.pose_world[i].transform_point(&b.inertia.com);
        potential -= b.inertia.mass * model.gravity.dot(&com);
    }
    Energy { kinetic, potential }
}

/// Total spatial momentum in world coordinates, about the world origin (angular, linear),
/// after [`forward_kinematics`].
pub fn momentum(model: &Model, s: &Scratch) -> Force {
    let mut h = Force::ZERO;
    for (i, b) in model.bodies.iter().enumerate() {
        h += s.pose_world[i].act_force(&b.inertia.mul_motion(&s.vel[i]));
    }
    h
}

/// The world placement of every URDF link frame at the rest pose the flesh is coated in: the
/// neutral configuration with each limited 1-DOF joint put on the nearest of its limits where
/// 0 lies outside them — where a scene starts it (`sim::world::build`), so that the coating's
/// check that no two links overlap holds where the run begins. (At the neutral configuration,
/// iCub's elbows, whose range starts at 0.096 rad, started 5.5° bent into the pose checked,
/// their hands 14.6 mm inside the thighs' flesh at t = 0.)
pub fn rest_frame_poses(model: &Model) -> Vec<Pose> {
    let mut s = Scratch::new(model);
    let mut st = crate::dynamics::State::new(model);
    model.put_within_limits(st.q.as_mut_slice(), |_, _, _| {});
    forward_kinematics(model, &st.q, &st.v, &mut s);
    let mut world = vec![Pose::IDENTITY; model.frames.len()];
    frame_poses(model, &s, &mut world);
    world
}
