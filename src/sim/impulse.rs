//! Impulses through the articulated bodies: kernels that meet and joints at their limits.
//!
//! The response to an impulse is `Δv = M⁻¹ Jᵀ p`. ABA gives `M⁻¹ (τ + Jᵀ f) - M⁻¹ b(q, 0)` as
//! the difference of two ABA calls at zero velocity (the gravity terms cancel), so no mass
//! matrix is formed and nothing is allocated.

use crate::dynamics::aba::at_rest;
use crate::dynamics::crba::crba;
use crate::dynamics::kinematics::{forward_kinematics, momentum, point_velocity};
use crate::dynamics::spatial::{Force, Vec3};
use crate::dynamics::{Scratch, State};
use crate::model::{JointMotion, JointType, Model};
use nalgebra::{DVector, Matrix6, Vector6};

pub struct Impulses {
    scratch: Scratch,
    zeros: DVector<f64>,
    tau: DVector<f64>,
    f: Vec<Force>,
    a0: DVector<f64>,
    dv: DVector<f64>,
}

impl Impulses {
    pub fn new(model: &Model) -> Self {
        Self {
            scratch: Scratch::new(model),
            zeros: DVector::zeros(model.nv),
            tau: DVector::zeros(model.nv),
            f: vec![Force::ZERO; model.bodies.len()],
            a0: DVector::zeros(model.nv),
            dv: DVector::zeros(model.nv),
        }
    }

    /// `dv = M⁻¹ (tau + Jᵀ f)` for the generalised force in `self.tau` and world wrenches in
    /// `self.f`.
    fn solve(&mut self, model: &Model, q: &DVector<f64>) {
        let (z, s) = (self.zeros.as_slice(), &mut self.scratch);
        at_rest(model, q.as_slice(), z, z, &[], s);
        self.a0.copy_from(&s.qdd);
        at_rest(model, q.as_slice(), z, self.tau.as_slice(), &self.f, s);
        self.dv.copy_from(&s.qdd);
        self.dv -= &self.a0;
    }

    /// World velocity of the world point `x` carried by body `bi` when the joints move at `dv`
    /// (after `kinematics_of_dv`).
    fn point_velocity(&self, bi: usize, x: &Vec3) -> Vec3 {
        point_velocity(&self.scratch.pose_world[bi], &self.scratch.vel[bi], x)
    }

    fn kinematics_of_dv(&mut self, model: &Model, q: &DVector<f64>) {
        forward_kinematics(model, q, &self.dv, &mut self.scratch);
    }

    /// A unit impulse along `dir` at world point `x` of body `bi`: the joint velocity change,
    /// and the change of the point's speed along `dir` (> 0).
    pub fn point_response(
        &mut self,
        model: &Model,
        q: &DVector<f64>,
        bi: usize,
        x: &Vec3,
        dir: &Vec3,
    ) -> (&DVector<f64>, f64) {
        self.tau.fill(0.0);
        self.f.fill(Force::ZERO);
        self.f[bi] = Force::new(x.cross(dir), *dir);
        self.solve(model, q);
        self.kinematics_of_dv(model, q);
        let delta = self.point_velocity(bi, x).dot(dir);
        (&self.dv, delta)
    }

    /// Unit impulses `-axis` on body `k1` and `+axis` on body `k2` of one tree, both at `x`: the
    /// joint velocity change, and how much the approach speed `(v1 - v2)·axis` drops (> 0).
    pub fn pair_response(
        &mut self,
        model: &Model,
        q: &DVector<f64>,
        k1: usize,
        k2: usize,
        x: &Vec3,
        axis: &Vec3,
    ) -> (&DVector<f64>, f64) {
        self.tau.fill(0.0);
        self.f.fill(Force::ZERO);
        self.f[k1] += Force::new(x.cross(&(-axis)), -axis);
        self.f[k2] += Force::new(x.cross(axis), *axis);
        self.solve(model, q);
        self.kinematics_of_dv(model, q);
        let (v1, v2) = (self.point_velocity(k1, x), self.point_velocity(k2, x));
        (&self.dv, -(v1 - v2).dot(axis))
    }

    /// The joint velocity change for the world wrench impulses `f` (per body, about the world
    /// origin).
    pub fn wrench_response(
        &mut self,
        model: &Model,
        q: &DVector<f64>,
        f: &[Force],
    ) -> &DVector<f64> {
        self.tau.fill(0.0);
        self.f.copy_from_slice(f);
        self.solve(model, q);
        &self.dv
    }

    /// The joint velocity change of the last response.
    pub fn last_response(&self) -> &DVector<f64> {
        &self.dv
    }

    /// Joints past their URDF limits go back to the limit, and an impulse on the joint stops
    /// its outward speed (restitution `e`), through the whole articulated body. Returns the
    /// number of stops.
    pub fn joint_limits(&mut self, model: &Model, state: &mut State, e: f64) -> u64 {
        self.stop_at_limits(model, state, e, 0.0, None)
    }

    /// [`Self::joint_limits`] at `margin` beyond each limit (rad or m; at most `margin` times
    /// the joint's range): the backstop of the limit springs, for a joint that a load larger
    /// than its spring holds carried that far past.
    pub fn joint_limits_beyond(
        &mut self,
        model: &Model,
        state: &mut State,
        e: f64,
        margin: f64,
    ) -> u64 {
        self.stop_at_limits(model, state, e, margin, None)
    }

    /// [`Self::joint_limits`], projecting an error estimate of the step (positions and
    /// velocities, laid out like `v`) as the state is: a stopped joint's error is taken out
    /// along the same column of `M⁻¹` (its state is set, not integrated), a joint put back on
    /// its limit has no position error.
    pub fn joint_limits_projecting(
        &mut self,
        model: &Model,
        state: &mut State,
        e: f64,
        error_q: &mut DVector<f64>,
        error_v: &mut DVector<f64>,
    ) -> u64 {
        self.stop_at_limits(model, state, e, 0.0, Some((error_q, error_v)))
    }

    fn stop_at_limits(
        &mut self,
        model: &Model,
        state: &mut State,
        e: f64,
        margin: f64,
        mut error: Option<(&mut DVector<f64>, &mut DVector<f64>)>,
    ) -> u64 {
        let mut stops = 0;
        let root = free_root(model).map(|(_, iv)| iv);
        // A floating robot's momentum before a joint is put back on its limit (see below).
        let mut momentum_before: Option<Vector6<f64>> = None;
        for b in &model.bodies {
            if !matches!(b.joint_type, JointType::Revolute | JointType::Prismatic) {
                continue;
            }
            let Some((lo, hi)) = b.limits.range() else {
                continue;
            };
            let beyond = margin.min(margin * (hi - lo));
            let (lo, hi) = (lo - beyond, hi + beyond);
            let (iq, iv) = (b.idx_q, b.idx_v);
            let q = state.q[iq];
            let (limit, outward) = if q > hi {
                (hi, 1.0)
            } else if q < lo {
                (lo, -1.0)
            } else {
                continue;
            };
            if let (None, Some(iv)) = (momentum_before, root) {
                momentum_before = Some(self.base_momentum(model, state, iv));
            }
            if margin > 0.0 {
                log::debug!(
                    "backstop {}: q {q:.6} -> {limit:.6} (v {:.4e})",
                    b.joint,
                    state.v[iv]
                );
            }
            state.q[iq] = limit;
            if let Some((eq, _)) = error.as_mut() {
                eq[iv] = 0.0;
            }
            let speed = outward * state.v[iv];
            if speed <= 0.0 {
                continue;
            }
            self.tau.fill(0.0);
            self.f.fill(Force::ZERO);
            self.tau[iv] = 1.0;
            self.solve(model, &state.q);
            let delta = self.dv[iv];
            if delta > 0.0 {
                let lambda = -(1.0 + e) * state.v[iv] / delta;
                state.v.axpy(lambda, &self.dv, 1.0);
                if let Some((_, ev)) = error.as_mut() {
                    let mu = -ev[iv] / delta;
                    ev.axpy(mu, &self.dv, 1.0);
                }
                stops += 1;
            }
        }
        if let (Some(before), Some(iv)) = (momentum_before, root) {
            self.restore_momentum(model, state, iv, &before);
        }
        stops
    }

    /// The whole robot's spatial momentum in the frame of its floating base (velocity index
    /// `iv`): the base's rows of `M(q) v` (leaves `M` in the scratch).
    fn base_momentum(&mut self, model: &Model, state: &State, iv: usize) -> Vector6<f64> {
        crba(model, &state.q, &mut self.scratch);
        let m = &self.scratch.mass_matrix;
        // Row by row, without forming vᵀ (a new vector each time: this runs every step now).
        Vector6::from_fn(|r, _| m.row(iv + r).tr_dot(&state.v))
    }

    /// Stops are impulses internal to the articulated body and keep its momentum; putting a
    /// joint back on its limit does not (the same velocities at another configuration carry
    /// another momentum: 8e-4 of it over three stops of a thrown chain). The base's twist
    /// takes the difference back: `Δv_base = M_bb⁻¹ (h_before − h_after)`, all in the base's
    /// frame, which the stops do not move.
    fn restore_momentum(
        &mut self,
        model: &Model,
        state: &mut State,
        iv: usize,
        before: &Vector6<f64>,
    ) {
        let after = self.base_momentum(model, state, iv);
        let m_bb: Matrix6<f64> = self
            .scratch
            .mass_matrix
            .fixed_view::<6, 6>(iv, iv)
            .into_owned();
        if let Some(ch) = m_bb.cholesky() {
            let dv = ch.solve(&(before - after));
            for k in 0..6 {
                state.v[iv + k] += dv[k];
            }
        }
    }
}

/// A floating robot's momentum in the world frame, about the origin, with its mass and centre
/// of mass (what [`Impulses::keep_momentum`] starts from).
#[derive(Clone, Copy, Debug)]
pub struct WorldMomentum {
    pub h: Force,
    pub mass: f64,
    pub com: Vec3,
}

impl Impulses {
    /// `None` for a robot without a floating root.
    pub fn world_momentum(&mut self, model: &Model, state: &State) -> Option<WorldMomentum> {
        free_root(model)?;
        forward_kinematics(model, &state.q, &state.v, &mut self.scratch);
        let (mut mass, mut moment) = (0.0, Vec3::zeros());
        for (i, b) in model.bodies.iter().enumerate() {
            mass += b.inertia.mass;
            moment += self.scratch.pose_world[i].transform_point(&b.inertia.com) * b.inertia.mass;
        }
        Some(WorldMomentum {
            h: momentum(model, &self.scratch),
            mass,
            com: moment / mass.max(1e-300),
        })
    }

    /// After a step of `dt` from `before`, with the world wrench `wrench` (about the origin,
    /// held over the step) and gravity on the robot: its base twist is corrected so that it
    /// carries exactly the momentum they gave it (gravity's moment taken at the mean of the
    /// centre of mass at the two ends, exact in free flight). Internal forces (joint torques,
    /// limit stops, contacts between its own links) change nothing then, and a pair of bodies
    /// pushing each other keeps their total: the integrator's own drift is taken out (RK4's
    /// base twist, combined in the turning base frame, drifted 5e-9 relative in a thrown
    /// chain's 0.6 s at 1 ms steps).
    pub fn keep_momentum(
        &mut self,
        model: &Model,
        state: &mut State,
        before: &WorldMomentum,
        wrench: &Force,
        dt: f64,
    ) {
        let (Some((root, iv)), Some(after)) = (free_root(model), self.world_momentum(model, state))
        else {
            return;
        };
        let weight = model.gravity * before.mass;
        let mid = (before.com + after.com) * 0.5;
        let expected =
            before.h + Force::new(wrench.n + mid.cross(&weight), wrench.f + weight).scale(dt);
        // In the base frame (the scratch holds this state's kinematics), [linear; angular] as
        // the base's rows of M v.
        let hb = self.scratch.pose_world[root].inv_act_force(&expected);
        let target = Vector6::new(hb.f.x, hb.f.y, hb.f.z, hb.n.x, hb.n.y, hb.n.z);
        self.restore_momentum(model, state, iv, &target);
    }
}

/// A model's floating root, if it has one: its body index and velocity index.
fn free_root(model: &Model) -> Option<(usize, usize)> {
    model
        .bodies
        .iter()
        .position(|b| b.parent.is_none() && b.motion == JointMotion::Free)
        .map(|i| (i, model.bodies[i].idx_v))
}
