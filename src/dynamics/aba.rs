//! Featherstone's articulated-body algorithm: forward dynamics in O(n).
//!
//! Body-coordinate form (Featherstone 2008, Table 7.1): three passes over the tree, parents
//! before children. The floating base is a 6-DOF joint whose articulated inertia is solved
//! directly (6x6 Cholesky).

use super::spatial::{Force, Motion, Vec3};
use super::{joint_frame_and_velocity, Inputs, Scratch, State};
use crate::model::{JointMotion, Model};
use nalgebra::{Matrix6, Vector6};

/// How much of each joint's viscous damping `b` ABA takes implicitly over a step `h`: it adds
/// `h·b·w` to the joint's articulated inertia along its axis (as armature is added), which
/// solves `(M + h·B·W) a = τ − c − B v`: MuJoCo's implicit damping, exact in O(n) because `B` is
/// diagonal in joint space. `w = 1` for every joint (semi-implicit Euler), or, with `blend`,
/// `w = s⁴/(1 + s⁴)`, `s = r/2`, with `r = h·b/d` the joint's stiffness (`d` its articulated
/// inertia): ~0 where the damping is not stiff (RK4 keeps its order: the change is O(h⁵)),
/// → 1 where it is. The damping's effective `h·λ = r/(1 + r·w)` then stays below 1.1 for every
/// `r`, inside RK4's stability interval (2.78), with margin for the joints' coupling (`s = r/4`,
/// whose bound is 1.9, let TIAGo and the reduced iCub diverge).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImplicitDamping {
    pub h: f64,
    pub blend: bool,
}

impl ImplicitDamping {
    /// Damping explicit (as the plain dynamics).
    pub const NONE: ImplicitDamping = ImplicitDamping {
        h: 0.0,
        blend: false,
    };

    /// What is added to a joint's articulated inertia `d` for damping `b`.
    #[inline]
    fn added(&self, b: f64, d: f64) -> f64 {
        let hb = self.h * b;
        if !(hb > 0.0) {
            return 0.0;
        }
        if !self.blend {
            return hb;
        }
        let r = 0.5 * hb / d;
        let r4 = (r * r) * (r * r);
        hb * if r4.is_finite() { r4 / (1.0 + r4) } else { 1.0 }
    }
}

/// Joint accelerations for state `(q, v)`, generalised forces `inputs.tau` and external forces
/// `inputs.f_ext`, written to `scratch.qdd` (laid out like `v`). Gravity is `model.gravity`.
/// Also leaves body poses (`pose_up`), velocities and accelerations in `scratch`.
pub fn aba(model: &Model, state: &State, inputs: &Inputs, scratch: &mut Scratch) {
    aba_parts(
        model,
        &model.gravity,
        state.q.as_slice(),
        state.v.as_slice(),
        inputs.tau.as_slice(),
        &inputs.f_ext,
        &inputs.f_ext_world,
        ImplicitDamping::NONE,
        scratch,
    )
}

/// [`aba`] on slices, with gravity `gravity` (the model's, or zero where gravity compensation
/// cancels it on every coordinate), and damping taken implicitly as `implicit` says (the
/// damping torques themselves are in `tau`).
pub(crate) fn aba_parts(
    model: &Model,
    gravity: &Vec3,
    q: &[f64],
    v: &[f64],
    tau: &[f64],
    f_ext: &[Force],
    f_ext_world: &[Force],
    implicit: ImplicitDamping,
    s: &mut Scratch,
) {
    let n = model.bodies.len();
    let gravity_acc = Motion::new(nalgebra::Vector3::zeros(), -gravity);
    // Pass 1: kinematics and bias terms, root to leaves.
    for i in 0..n {
        let b = &model.bodies[i];
        let (up, vj) = joint_frame_and_velocity(b, q, v);
        s.pose_up[i] = up;
        let vel = match b.parent {
            Some(p) => up.inv_act_motion(&s.vel[p]) + vj,
            None => vj,
        };
        s.vel[i] = vel;
        // S is constant in the body frame, so the bias is v x (S qd) (zero for a free root).
        s.bias[i] = vel.cross_motion(&vj);
        s.ia[i] = b.inertia.to_articulated();
        let mut pa = vel.cross_force(&b.inertia.mul_motion(&vel));
        if let Some(fe) = f_ext.get(i) {
            pa -= *fe;
        }
        if let Some(fw) = f_ext_world.get(i) {
            // World poses only when needed: one composition per body.
            let world = match b.parent {
                Some(p) => s.pose_world[p].compose(&up),
                None => up,
            };
            s.pose_world[i] = world;
            pa -= world.inv_act_force(fw);
        }
        s.pa[i] = pa;
    }
    // Pass 2: articulated inertias and bias forces, leaves to root.
    for i in (0..n).rev() {
        let b = &model.bodies[i];
        let ia = s.ia[i];
        let pa = s.pa[i];
        let (u_col, d, u) = match b.motion {
            JointMotion::Revolute { axis } => {
                let un = ia.a * axis;
                let uf = ia.b.tr_mul(&axis);
                (
                    Force::new(un, uf),
                    axis.dot(&un),
                    tau[b.idx_v] - axis.dot(&pa.n),
                )
            }
            JointMotion::Prismatic { axis } => {
                let un = ia.b * axis;
                let uf = ia.c * axis;
                (
                    Force::new(un, uf),
                    axis.dot(&uf),
                    tau[b.idx_v] - axis.dot(&pa.f),
                )
            }
            // A free body is a root: nothing to project, solved in pass 3.
            JointMotion::Free => continue,
        };
        let damping = if model.joint_damping { b.damping } else { 0.0 };
        let d_inv = 1.0 / (d + b.armature + implicit.added(damping, d));
        s.d_joint[i] = d + b.armature;
        s.u_col[i] = u_col;
        s.d_inv[i] = d_inv;
        s.u_scalar[i] = u;
        if let Some(p) = b.parent {
            let mut ia_a = ia;
            ia_a.sub_rank1(&u_col, d_inv);
            let pa_a = pa + ia_a.mul_motion(&s.bias[i]) + u_col.scale(u * d_inv);
            let up = s.pose_up[i];
            let to_parent = ia_a.to_parent(&up);
            s.ia[p].add_assign(&to_parent);
            s.pa[p] += up.act_force(&pa_a);
        }
    }
    // Pass 3: accelerations, root to leaves.
    for i in 0..n {
        let b = &model.bodies[i];
        let up = s.pose_up[i];
        let a_in = match b.parent {
            Some(p) => up.inv_act_motion(&s.acc[p]),
            None => up.inv_act_motion(&gravity_acc),
        } + s.bias[i];
        match b.motion {
            JointMotion::Revolute { axis } => {
                let qdd = (s.u_scalar[i] - s.u_col[i].n.dot(&a_in.w) - s.u_col[i].f.dot(&a_in.v))
                    * s.d_inv[i];
                s.qdd[b.idx_v] = qdd;
                s.acc[i] = Motion::new(a_in.w + axis * qdd, a_in.v);
            }
            JointMotion::Prismatic { axis } => {
                let qdd = (s.u_scalar[i] - s.u_col[i].n.dot(&a_in.w) - s.u_col[i].f.dot(&a_in.v))
                    * s.d_inv[i];
                s.qdd[b.idx_v] = qdd;
                s.acc[i] = Motion::new(a_in.w, a_in.v + axis * qdd);
            }
            JointMotion::Free => {
                // IA a = tau_base - pA, with tau_base (force, torque) in the base frame.
                let k = b.idx_v;
                let rhs = Vector6::new(
                    tau[k + 3] - s.pa[i].n.x,
                    tau[k + 4] - s.pa[i].n.y,
                    tau[k + 5] - s.pa[i].n.z,
                    tau[k] - s.pa[i].f.x,
                    tau[k + 1] - s.pa[i].f.y,
                    tau[k + 2] - s.pa[i].f.z,
                );
                let m: Matrix6<f64> = s.ia[i].to_matrix6();
                let a = match m.cholesky() {
                    Some(ch) => ch.solve(&rhs),
                    None => Vector6::repeat(f64::NAN),
                };
                let acc = Motion::new(a.fixed_rows::<3>(0).into(), a.fixed_rows::<3>(3).into());
                s.acc[i] = acc;
                // The base's own coordinates: acceleration relative to free fall's frame term.
                s.qdd[k] = acc.v.x - a_in.v.x;
                s.qdd[k + 1] = acc.v.y - a_in.v.y;
                s.qdd[k + 2] = acc.v.z - a_in.v.z;
                s.qdd[k + 3] = acc.w.x - a_in.w.x;
                s.qdd[k + 4] = acc.w.y - a_in.w.y;
                s.qdd[k + 5] = acc.w.z - a_in.w.z;
            }
        }
    }
}

/// Joint accelerations at rest (zero velocity, gravity in) under `tau` and world wrenches
/// `f_world`, into `s.qdd`. Minus those of `tau = 0` it is `M⁻¹ (τ + Jᵀ f)`: the response to
/// an impulse, with no mass matrix formed (the gravity terms cancel). `zeros`: `nv` zeros.
pub(crate) fn at_rest(
    model: &Model,
    q: &[f64],
    zeros: &[f64],
    tau: &[f64],
    f_world: &[Force],
    s: &mut Scratch,
) {
    let g = &model.gravity;
    aba_parts(
        model,
        g,
        q,
        zeros,
        tau,
        &[],
        f_world,
        ImplicitDamping::NONE,
        s,
    );
}

/// The first joint (body index) whose articulated inertia along its axis is not positive at the
/// neutral configuration, with that inertia: ABA would divide by it.
pub fn singular_joint(model: &Model) -> Option<(usize, f64)> {
    let mut s = Scratch::new(model);
    let q = model.neutral_q();
    let z = vec![0.0; model.nv];
    aba_parts(
        model,
        &model.gravity,
        q.as_slice(),
        &z,
        &z,
        &[],
        &[],
        ImplicitDamping::NONE,
        &mut s,
    );
    for (i, b) in model.bodies.iter().enumerate() {
        if b.motion == JointMotion::Free {
            let m = s.ia[i].to_matrix6();
            if m.cholesky().is_none() {
                return Some((i, 0.0));
            }
            continue;
        }
        let d = 1.0 / s.d_inv[i];
        // Below 1e-14 kg·m² (or kg) is round-off, not a real link.
        if !(d > 1e-14) || !d.is_finite() {
            return Some((i, d));
        }
    }
    None
}
