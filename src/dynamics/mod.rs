//! Rigid-body dynamics of the skeleton: spatial algebra, forward kinematics, Featherstone's
//! articulated-body algorithm (ABA), RNEA, CRBA, energies and integrators.
//!
//! `q` layout: a floating base first (`x y z` world position of the base frame, then the unit
//! quaternion `qx qy qz qw` from base to world), then one coordinate per joint in URDF file
//! order. `v`: the base twist in the base frame (linear `vx vy vz`, then angular `wx wy wz`),
//! then one rate per joint. Generalised forces follow `v` (base: force then torque, base frame).
//! These are Pinocchio's conventions, so its states and ours compare entry by entry once the
//! joints are put in the same order.

pub mod aba;
pub mod crba;
pub mod friction;
pub mod integrate;
pub mod kinematics;
pub mod rnea;
pub mod spatial;

pub use integrate::{Integrator, JointControl, Stepper};
pub use kinematics::Energy;

use crate::model::{JointMotion, Model};
use nalgebra::{DMatrix, DVector, UnitQuaternion};
use spatial::{ArticulatedInertia, Force, Motion, Pose, Vec3};

/// The changing part of the skeleton: configuration, velocity, time.
#[derive(Debug, PartialEq)]
pub struct State {
    pub q: DVector<f64>,
    pub v: DVector<f64>,
    pub t: f64,
    /// Lengths and rates of every flesh cylinder (empty for an uncoated model).
    pub flesh: crate::flesh::FleshState,
}

impl Clone for State {
    fn clone(&self) -> Self {
        State {
            q: self.q.clone(),
            v: self.v.clone(),
            t: self.t,
            flesh: self.flesh.clone(),
        }
    }

    /// Copies only, without allocating, when the sizes agree (the same model's states).
    fn clone_from(&mut self, src: &Self) {
        let same = self.q.len() == src.q.len()
            && self.v.len() == src.v.len()
            && self.flesh.length.len() == src.flesh.length.len()
            && self.flesh.rate.len() == src.flesh.rate.len();
        if !same {
            *self = src.clone();
            return;
        }
        self.q.copy_from(&src.q);
        self.v.copy_from(&src.v);
        self.t = src.t;
        self.flesh.length.copy_from_slice(&src.flesh.length);
        self.flesh.rate.copy_from_slice(&src.flesh.rate);
    }
}

impl State {
    /// At the neutral configuration, at rest, at t = 0.
    pub fn new(model: &Model) -> Self {
        Self {
            q: model.neutral_q(),
            v: DVector::zeros(model.nv),
            t: 0.0,
            flesh: model.flesh.rest_state(),
        }
    }
}

/// What drives the skeleton during a step (held constant over it).
#[derive(Clone, Debug)]
pub struct Inputs {
    /// Generalised forces, laid out like `v`.
    pub tau: DVector<f64>,
    /// External spatial force on each body (empty: none). Contact wrenches enter here.
    pub f_ext: Vec<Force>,
    /// `f_ext` is in each body's frame, about its origin, and turns with the body during a
    /// step (a force along a spring fixed in the body). `f_ext_world`, added to it, is in world
    /// coordinates about the world origin and stays fixed in the world during a step, so that
    /// equal and opposite forces between two bodies stay so at every integrator stage
    /// (momentum is conserved). Either may be empty.
    pub f_ext_world: Vec<Force>,
    /// How fast `f_ext_world` changes over the step (per second from the step's start; empty:
    /// held): the integrator applies `f_ext_world + τ · f_ext_world_rate` at each stage. The
    /// contacts' elastic pushes ramp so (a first-order hold), so that a spring compressed over
    /// a step does the work its energy gains, not only its start's push times the travel.
    pub f_ext_world_rate: Vec<Force>,
}

impl Inputs {
    pub fn new(model: &Model) -> Self {
        Self {
            tau: DVector::zeros(model.nv),
            f_ext: Vec::new(),
            f_ext_world: Vec::new(),
            f_ext_world_rate: Vec::new(),
        }
    }
}

/// Buffers the algorithms write into, sized once for a model: nothing is allocated per call.
#[derive(Clone, Debug)]
pub struct Scratch {
    /// Each body's frame in its parent's (after the joint moved).
    pub pose_up: Vec<Pose>,
    /// Each body's frame in the world.
    pub pose_world: Vec<Pose>,
    /// Body velocity and acceleration, body frame.
    pub vel: Vec<Motion>,
    pub acc: Vec<Motion>,
    pub(crate) bias: Vec<Motion>,
    pub(crate) ia: Vec<ArticulatedInertia>,
    pub(crate) composite: Vec<spatial::CompositeInertia>,
    pub(crate) pa: Vec<Force>,
    pub(crate) u_col: Vec<Force>,
    pub(crate) d_inv: Vec<f64>,
    /// Per body, its joint's articulated inertia along the axis with armature, before the
    /// implicit damping's share (the last ABA's; for the adaptive step's error filter).
    pub(crate) d_joint: Vec<f64>,
    pub(crate) u_scalar: Vec<f64>,
    pub(crate) force: Vec<Force>,
    /// Joint accelerations from ABA, laid out like `v`.
    pub qdd: DVector<f64>,
    /// Generalised forces from RNEA.
    pub tau: DVector<f64>,
    /// Joint-space inertia from CRBA (full, symmetric).
    pub mass_matrix: DMatrix<f64>,
    /// Zeros laid out like `v` (for g(q) without allocating).
    pub(crate) zeros: DVector<f64>,
    /// Each joint's rotor kinetic energy ½·armature·v², from forward kinematics.
    pub(crate) rotor_energy: Vec<f64>,
}

impl Scratch {
    pub fn new(model: &Model) -> Self {
        let n = model.bodies.len();
        Self {
            pose_up: vec![Pose::IDENTITY; n],
            pose_world: vec![Pose::IDENTITY; n],
            vel: vec![Motion::ZERO; n],
            acc: vec![Motion::ZERO; n],
            bias: vec![Motion::ZERO; n],
            ia: vec![ArticulatedInertia::ZERO; n],
            composite: model
                .bodies
                .iter()
                .map(|b| spatial::CompositeInertia::from_rigid(&b.inertia))
                .collect(),
            pa: vec![Force::ZERO; n],
            u_col: vec![Force::ZERO; n],
            d_inv: vec![0.0; n],
            d_joint: vec![0.0; n],
            u_scalar: vec![0.0; n],
            force: vec![Force::ZERO; n],
            qdd: DVector::zeros(model.nv),
            tau: DVector::zeros(model.nv),
            mass_matrix: DMatrix::zeros(model.nv, model.nv),
            zeros: DVector::zeros(model.nv),
            rotor_energy: vec![0.0; n],
        }
    }
}

/// Body `b`'s frame in its parent's (`tree` then the joint's motion) and its joint velocity
/// `S qd`: the first thing every recursive algorithm computes per body.
#[inline]
pub(crate) fn joint_frame_and_velocity(
    b: &crate::model::Body,
    q: &[f64],
    v: &[f64],
) -> (Pose, Motion) {
    let up = b
        .tree
        .compose(&joint_pose(&b.motion, &q[b.idx_q..b.idx_q + b.nq()]));
    (up, joint_velocity(&b.motion, &v[b.idx_v..b.idx_v + b.nv()]))
}

/// The joint's own motion: its frame after moving, in its frame before moving.
#[inline]
pub(crate) fn joint_pose(motion: &JointMotion, q: &[f64]) -> Pose {
    match *motion {
        JointMotion::Revolute { axis } => {
            let (s, c) = q[0].sin_cos();
            // Rodrigues: R = c I + s [a]x + (1 - c) a a^T.
            let k = spatial::skew(&axis);
            let rot = spatial::Mat3::identity() * c + k * s + axis * axis.transpose() * (1.0 - c);
            Pose::new(rot, Vec3::zeros())
        }
        JointMotion::Prismatic { axis } => Pose::new(spatial::Mat3::identity(), axis * q[0]),
        JointMotion::Free => {
            let quat = base_quaternion(q);
            Pose::from_quaternion(&quat, Vec3::new(q[0], q[1], q[2]))
        }
    }
}

/// The base quaternion from `q[3..7]` (x, y, z, w), normalised.
#[inline]
pub(crate) fn base_quaternion(q: &[f64]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q[6], q[3], q[4], q[5]))
}

/// Column `k` of a joint's motion subspace (in the body frame), in `v`'s order.
#[inline]
pub(crate) fn dof_motion(motion: &JointMotion, k: usize) -> Motion {
    match *motion {
        JointMotion::Revolute { axis } => Motion::new(axis, Vec3::zeros()),
        JointMotion::Prismatic { axis } => Motion::new(Vec3::zeros(), axis),
        JointMotion::Free => {
            let mut e = Vec3::zeros();
            e[k % 3] = 1.0;
            if k < 3 {
                Motion::new(Vec3::zeros(), e)
            } else {
                Motion::new(e, Vec3::zeros())
            }
        }
    }
}

/// The joint velocity `S qd` of body `b` from `v`.
#[inline]
pub(crate) fn joint_velocity(motion: &JointMotion, v: &[f64]) -> Motion {
    match *motion {
        JointMotion::Revolute { axis } => Motion::new(axis * v[0], Vec3::zeros()),
        JointMotion::Prismatic { axis } => Motion::new(Vec3::zeros(), axis * v[0]),
        JointMotion::Free => Motion::new(Vec3::new(v[3], v[4], v[5]), Vec3::new(v[0], v[1], v[2])),
    }
}

/// Joint viscous damping as generalised forces (added to the commanded `tau`; dry friction is
/// [`friction::DryFriction`]'s).
pub fn passive_forces(model: &Model, v: &DVector<f64>, out: &mut DVector<f64>) {
    out.fill(0.0);
    if !model.joint_damping {
        return;
    }
    for b in &model.bodies {
        if b.motion == JointMotion::Free {
            continue;
        }
        let qd = v[b.idx_v];
        out[b.idx_v] = -b.damping * qd;
    }
}
