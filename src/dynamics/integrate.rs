//! Time integration of the skeleton on its configuration manifold.
//!
//! Joint coordinates live in a vector space; a floating base's orientation lives on SO(3)
//! (stored as a unit quaternion) and its position in R³ with `p' = R v_lin`. RK4 is the
//! Runge–Kutta–Munthe-Kaas scheme: stage orientations are `R0 exp(u)`, and each stage's body
//! angular velocity is pulled back to `R0`'s Lie algebra with the truncated inverse of `dexp`,
//! which keeps the method fourth order and the quaternion unit.

use super::aba::{aba_parts, ImplicitDamping};
use super::friction::DryFriction;
use super::spatial::{Force, Vec3};
use super::{base_quaternion, passive_forces, Inputs, Scratch, State};
use crate::model::{JointMotion, Model};
use nalgebra::{DVector, UnitQuaternion, Vector3};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Integrator {
    /// Fourth-order Runge–Kutta (Munthe-Kaas on the base orientation).
    #[default]
    Rk4,
    /// Semi-implicit (symplectic) Euler: v += dt a(q, v), then q ⊕= dt v.
    SemiImplicitEuler,
}

impl Integrator {
    /// The name used on the command line.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Rk4 => "rk4",
            Self::SemiImplicitEuler => "euler",
        }
    }
}

impl std::str::FromStr for Integrator {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "rk4" => Ok(Self::Rk4),
            "euler" | "semi-implicit-euler" => Ok(Self::SemiImplicitEuler),
            _ => Err(format!("unknown integrator '{s}' (expected rk4 or euler)")),
        }
    }
}

/// Joint torques that depend on the state, evaluated at every integrator stage (so that RK4
/// stays fourth order with them): gravity compensation (g(q) added on every coordinate, which
/// is gravity cancelled: the dynamics run without it), a joint-space hold
/// `kp (q_ref − q) − kd v` on the 1-DOF joints (gains 0 where unheld), and joint limits as
/// spring–dampers past them (a scene's; stops applied after the step were the alternative: each
/// put-back undid none of the contact work done over the over-travel, the growth that made
/// go1's drop take 8 797 steps instead of 3 230 with the springs, measured).
#[derive(Clone, Debug, Default)]
pub struct JointControl {
    pub gravity_compensation: bool,
    /// Per velocity index; empty: no hold.
    pub kp: DVector<f64>,
    pub kd: DVector<f64>,
    /// Laid out like `q`.
    pub q_ref: DVector<f64>,
    /// Joint limits as one-sided spring–dampers past them, per velocity index (empty: none;
    /// 0 where a joint has no finite limits).
    pub limit_k: DVector<f64>,
    pub limit_c: DVector<f64>,
    /// The hold's reference over time, one per held joint that a scene's waypoints move
    /// (empty: `q_ref` stays where it was set).
    pub tracks: Vec<Track>,
}

/// One held joint's reference over time: straight lines between `(t, q)` points (by rising
/// `t`; the first at t = 0, the joint's `q0`), held at the last point after it and at the first
/// before it. A joint trajectory of positions only, interpolated as ros2_control's
/// JointTrajectoryController interpolates one.
#[derive(Clone, Debug, Default)]
pub struct Track {
    /// The joint's `q` and `v` indices.
    pub iq: usize,
    pub iv: usize,
    pub points: Vec<(f64, f64)>,
}

impl Track {
    /// The reference at time `t`.
    pub fn at(&self, t: f64) -> f64 {
        let p = &self.points;
        // The first point after t (the points are few: a scan).
        match p.iter().position(|&(ti, _)| ti > t) {
            Some(0) => p[0].1,
            Some(k) => {
                let ((t0, q0), (t1, q1)) = (p[k - 1], p[k]);
                q0 + (q1 - q0) * ((t - t0) / (t1 - t0))
            }
            None => p.last().map_or(0.0, |x| x.1),
        }
    }
}

impl JointControl {
    /// Moves `q_ref` along the tracks to time `t` (between steps: the reference is held over
    /// each step, so the energy check sees a fixed spring within it and the reference's own
    /// work falls between steps, as a command's does). Whether anything moved. (The applied
    /// torques reported follow at the step's end, when the detection recomputes them.)
    pub fn follow(&mut self, t: f64) -> bool {
        let mut moved = false;
        for tr in &self.tracks {
            let q = tr.at(t);
            if q != self.q_ref[tr.iq] {
                self.q_ref[tr.iq] = q;
                moved = true;
            }
        }
        moved
    }

    /// Whether a hold is set.
    pub fn holds(&self) -> bool {
        !self.kp.is_empty()
    }

    /// The sum of `f(q index, v index)` over the held (1-DOF) joints; 0 with no hold.
    fn sum_held(&self, model: &Model, f: impl Fn(usize, usize) -> f64) -> f64 {
        if !self.holds() {
            return 0.0;
        }
        model
            .bodies
            .iter()
            .filter(|j| j.nv() == 1)
            .map(|j| f(j.idx_q, j.idx_v))
            .sum()
    }

    /// Adds the hold's torques at `(q, v)` to `tau`.
    pub fn add_hold(&self, model: &Model, q: &[f64], v: &[f64], tau: &mut DVector<f64>) {
        if !self.holds() {
            return;
        }
        for j in model.bodies.iter().filter(|j| j.nv() == 1) {
            let (iq, iv) = (j.idx_q, j.idx_v);
            tau[iv] += self.kp[iv] * (self.q_ref[iq] - q[iq]) - self.kd[iv] * v[iv];
        }
    }

    /// Adds the limit springs' torques at `(q, v)` to `tau` (they only push back in).
    pub fn add_limits(&self, model: &Model, q: &[f64], v: &[f64], tau: &mut DVector<f64>) {
        if self.limit_k.is_empty() {
            return;
        }
        for j in model.bodies.iter().filter(|j| j.nv() == 1) {
            let iv = j.idx_v;
            if self.limit_k[iv] == 0.0 {
                continue;
            }
            let over = j.limits.past(q[j.idx_q]);
            if over == 0.0 {
                continue;
            }
            let t = -self.limit_k[iv] * over - self.limit_c[iv] * v[iv];
            tau[iv] += if over > 0.0 { t.min(0.0) } else { t.max(0.0) };
        }
    }

    /// The limit springs' elastic energy, J.
    pub fn limit_energy(&self, model: &Model, q: &[f64]) -> f64 {
        if self.limit_k.is_empty() {
            return 0.0;
        }
        model
            .bodies
            .iter()
            .filter(|j| j.nv() == 1)
            .map(|j| 0.5 * self.limit_k[j.idx_v] * j.limits.past(q[j.idx_q]).powi(2))
            .sum()
    }

    /// The hold's elastic energy ½ Σ kp (q − q_ref)², J.
    pub fn hold_energy(&self, model: &Model, q: &[f64]) -> f64 {
        self.sum_held(model, |iq, iv| {
            0.5 * self.kp[iv] * (q[iq] - self.q_ref[iq]).powi(2)
        })
    }

    /// The work of the hold's dampers from `(q0, v0)` to `(q1, v1)`, J (≤ 0): −kd v̄ Δq with
    /// v̄ the mean rate, exact to second order.
    pub fn damper_work(
        &self,
        model: &Model,
        q0: &[f64],
        v0: &[f64],
        q1: &[f64],
        v1: &[f64],
    ) -> f64 {
        self.sum_held(model, |iq, iv| {
            -self.kd[iv] * 0.5 * (v0[iv] + v1[iv]) * (q1[iq] - q0[iq])
        })
    }
}

/// `out[i] = f[i] + at · rate[i]` (the world wrenches a stage `at` seconds into the step sees).
fn ramped(f: &[Force], rate: &[Force], at: f64, out: &mut Vec<Force>) {
    out.clear();
    out.extend(f.iter().zip(rate).map(|(f, r)| *f + r.scale(at)));
}

/// Advances a [`State`] over a [`Model`]; holds every buffer a step needs, so that stepping
/// allocates nothing.
#[derive(Clone, Debug)]
pub struct Stepper {
    pub integrator: Integrator,
    /// The joints' damping taken implicitly (the default); false: explicitly, as plain ABA
    /// would (kept for the stability map's comparison).
    pub implicit_damping: bool,
    /// The state-dependent joint torques (none by default).
    pub control: JointControl,
    pub scratch: Scratch,
    q_stage: DVector<f64>,
    v_stage: DVector<f64>,
    tau_total: DVector<f64>,
    passive: DVector<f64>,
    /// The world wrenches at a stage (`f_ext_world` ramped by its rate).
    f_world_stage: Vec<Force>,
    /// The joints' dry friction (a constant torque over the step; impulses that stop them).
    friction: DryFriction,
    /// The positions when the step began (for the joints friction holds).
    q_start: DVector<f64>,
    /// Stage derivatives: `dq` is a tangent vector laid out like `v` (base: world-frame
    /// position rate, then the Lie-algebra increment of the orientation), `dv` the accelerations.
    dq: [DVector<f64>; 4],
    dv: [DVector<f64>; 4],
    /// Compute, at each step, the local error estimate of the smooth step into `error_q` and
    /// `error_v` (costs one more derivative; off by default, the adaptive driver sets it).
    pub estimate_error: bool,
    /// The last step's error estimate on the positions (a tangent, laid out like `v`) and the
    /// velocities: the difference between the step and an embedded lower-order one (RK4: the
    /// third-order `b = (1/6, 1/3, 1/3, 0, 1/6)` using the derivative at the step's end, error
    /// ∝ h⁴; symplectic Euler: the trapezoid, ∝ h²). Friction's impulses and the joint-limit
    /// stops are not in it: they are not smooth, and no step size makes them so.
    pub error_q: DVector<f64>,
    pub error_v: DVector<f64>,
    /// RK4 with the estimate evaluates the derivative at the step's end; the next step starts
    /// there if nothing moved in between (same q, v, inputs, step and gravity compensation; no
    /// friction, no hold), and reuses it (first same as last): bit-identical to evaluating it
    /// again.
    last: LastDerivative,
}

/// Where the derivative left in slot 0 was evaluated (see `Stepper::last`).
#[derive(Clone, Debug)]
struct LastDerivative {
    valid: bool,
    h: f64,
    q: DVector<f64>,
    v: DVector<f64>,
    inputs: Inputs,
    gravity_compensation: bool,
    implicit_damping: bool,
}

impl LastDerivative {
    fn matches(&self, stepper: &Stepper, state: &State, inputs: &Inputs, h: f64) -> bool {
        self.valid
            && stepper.integrator == Integrator::Rk4
            && self.h == h
            && self.implicit_damping == stepper.implicit_damping
            && !stepper.control.holds()
            && self.gravity_compensation == stepper.control.gravity_compensation
            && self.q == state.q
            && self.v == state.v
            && self.inputs.tau == inputs.tau
            && self.inputs.f_ext == inputs.f_ext
            && self.inputs.f_ext_world == inputs.f_ext_world
    }
}

impl Stepper {
    pub fn new(model: &Model, integrator: Integrator) -> Self {
        let z = || DVector::zeros(model.nv);
        Self {
            integrator,
            implicit_damping: true,
            control: JointControl::default(),
            scratch: Scratch::new(model),
            q_stage: DVector::zeros(model.nq),
            v_stage: z(),
            tau_total: z(),
            passive: z(),
            f_world_stage: vec![Force::ZERO; model.bodies.len()],
            friction: DryFriction::new(model),
            q_start: DVector::zeros(model.nq),
            dq: [z(), z(), z(), z()],
            dv: [z(), z(), z(), z()],
            estimate_error: false,
            error_q: z(),
            error_v: z(),
            last: LastDerivative {
                valid: false,
                h: 0.0,
                q: DVector::zeros(model.nq),
                v: z(),
                inputs: Inputs::new(model),
                gravity_compensation: false,
                implicit_damping: true,
            },
        }
    }

    /// How the error estimate shrinks with the step: `error ∝ h^order` (see `error_q`).
    pub fn error_order(&self) -> i32 {
        match self.integrator {
            Integrator::Rk4 => 4,
            Integrator::SemiImplicitEuler => 2,
        }
    }

    /// Divides each damped joint's velocity error by `1 + h·b/d` (`d` its articulated inertia
    /// with armature, from the last derivative): the diagonal of Shampine's filter
    /// `(I − h·J)⁻¹` for the damping's Jacobian `J = −b/d`. A stiff damper's velocity relaxes
    /// within a fraction of the step, which an explicit pair reads as a large error; the
    /// implicit step follows it (that is what it is for), so only the non-stiff error is kept,
    /// unchanged where `h·b/d` is small.
    fn filter_stiff_damping(&mut self, model: &Model, h: f64) {
        if !model.joint_damping || !self.implicit_damping {
            return;
        }
        for (i, b) in model.bodies.iter().enumerate() {
            if b.damping > 0.0 && b.motion != JointMotion::Free {
                let d = self.scratch.d_joint[i];
                if d > 0.0 {
                    self.error_v[b.idx_v] /= 1.0 + h * b.damping / d;
                }
            }
        }
    }

    pub fn with_control(model: &Model, integrator: Integrator, control: JointControl) -> Self {
        Self {
            control,
            ..Self::new(model, integrator)
        }
    }

    /// One step of `dt` seconds with inputs held constant (and `control` evaluated at every
    /// stage).
    pub fn step(&mut self, model: &Model, state: &mut State, inputs: &Inputs, dt: f64) {
        if self.friction.active(model) {
            self.friction.begin(&state.v);
            self.q_start.copy_from(&state.q);
        }
        let reuse = self.last.matches(self, state, inputs, dt);
        self.last.valid = false;
        match self.integrator {
            Integrator::Rk4 => self.step_rk4(model, state, inputs, dt, reuse),
            Integrator::SemiImplicitEuler => self.step_euler(model, state, inputs, dt),
        }
        state.t += dt;
    }

    /// Accelerations at (q, v) into `dv[k]`, configuration rates into `dq[k]`, the joints'
    /// damping taken implicitly over a step `h` (see [`ImplicitDamping`]), `at` seconds into
    /// the step (where the world wrenches have ramped to).
    #[allow(clippy::too_many_arguments)]
    fn derivative(
        &mut self,
        model: &Model,
        k: usize,
        use_stage: bool,
        state: &State,
        inputs: &Inputs,
        h: f64,
        at: f64,
    ) {
        let (q, v) = if use_stage {
            (&self.q_stage, &self.v_stage)
        } else {
            (&state.q, &state.v)
        };
        passive_forces(model, v, &mut self.passive);
        self.tau_total.copy_from(&inputs.tau);
        self.tau_total += &self.passive;
        if self.friction.active(model) {
            self.friction.add_torques(&mut self.tau_total);
        }
        self.control
            .add_hold(model, q.as_slice(), v.as_slice(), &mut self.tau_total);
        self.control
            .add_limits(model, q.as_slice(), v.as_slice(), &mut self.tau_total);
        let gravity = if self.control.gravity_compensation {
            Vec3::zeros()
        } else {
            model.gravity
        };
        let f_world = if at != 0.0 && !inputs.f_ext_world_rate.is_empty() {
            ramped(
                &inputs.f_ext_world,
                &inputs.f_ext_world_rate,
                at,
                &mut self.f_world_stage,
            );
            &self.f_world_stage[..]
        } else {
            &inputs.f_ext_world[..]
        };
        aba_parts(
            model,
            &gravity,
            q.as_slice(),
            v.as_slice(),
            self.tau_total.as_slice(),
            &inputs.f_ext,
            f_world,
            if self.implicit_damping {
                ImplicitDamping {
                    h,
                    blend: self.integrator == Integrator::Rk4,
                }
            } else {
                ImplicitDamping::NONE
            },
            &mut self.scratch,
        );
        self.dv[k].copy_from(&self.scratch.qdd);
        // p' = R v_lin (world); the angular part stays the body rate.
        tangent_of_velocity(model, q, v, &mut self.dq[k]);
    }

    /// `reuse`: slot 0 already holds the derivative at the start (see `Stepper::last`).
    fn step_rk4(
        &mut self,
        model: &Model,
        state: &mut State,
        inputs: &Inputs,
        dt: f64,
        reuse: bool,
    ) {
        let h = dt;
        if !reuse {
            self.derivative(model, 0, false, state, inputs, h, 0.0);
        }
        for (k, c) in [(1usize, 0.5), (2, 0.5), (3, 1.0)] {
            retract(model, &state.q, &self.dq[k - 1], c * h, &mut self.q_stage);
            self.v_stage.copy_from(&state.v);
            self.v_stage.axpy(c * h, &self.dv[k - 1], 1.0);
            self.derivative(model, k, true, state, inputs, h, c * h);
            // Pull the stage's body rate back to R0's algebra: u' = w + u×w/2 + u×(u×w)/12.
            for b in &model.bodies {
                if b.motion == JointMotion::Free {
                    let i = b.idx_v + 3;
                    let u = Vector3::new(
                        self.dq[k - 1][i],
                        self.dq[k - 1][i + 1],
                        self.dq[k - 1][i + 2],
                    ) * (c * h);
                    let w = Vector3::new(self.dq[k][i], self.dq[k][i + 1], self.dq[k][i + 2]);
                    let uw = u.cross(&w);
                    let corrected = w + uw * 0.5 + u.cross(&uw) / 12.0;
                    self.dq[k][i] = corrected.x;
                    self.dq[k][i + 1] = corrected.y;
                    self.dq[k][i + 2] = corrected.z;
                }
            }
        }
        // Weighted sums into slot 0.
        let [d0, d1, d2, d3] = &mut self.dq;
        d0.axpy(2.0, d1, 1.0);
        d0.axpy(2.0, d2, 1.0);
        d0.axpy(1.0, d3, 1.0);
        let [a0, a1, a2, a3] = &mut self.dv;
        a0.axpy(2.0, a1, 1.0);
        a0.axpy(2.0, a2, 1.0);
        a0.axpy(1.0, a3, 1.0);
        retract(model, &state.q, &self.dq[0], h / 6.0, &mut self.q_stage);
        state.q.copy_from(&self.q_stage);
        state.v.axpy(h / 6.0, &self.dv[0], 1.0);
        if self.estimate_error {
            // RK4 minus its embedded third-order pair: h/6 (k4 − k5), k5 the derivative at the
            // step's end (slot 0 is free now). Positions from the velocities themselves (k4's
            // velocity is v_stage), so that a base's rotation needs no change of algebra.
            self.derivative(model, 0, false, state, inputs, h, h);
            self.error_v.copy_from(&self.dv[3]);
            self.error_v -= &self.dv[0];
            self.error_v *= h / 6.0;
            self.filter_stiff_damping(model, h);
            self.error_q.copy_from(&self.v_stage);
            self.error_q -= &state.v;
            self.error_q *= h / 6.0;
            // A hold's gains and targets may change between steps: not compared, not reused.
            if !self.friction.active(model) && !self.control.holds() {
                let last = &mut self.last;
                last.valid = true;
                last.h = h;
                last.q.copy_from(&state.q);
                last.v.copy_from(&state.v);
                last.inputs.tau.copy_from(&inputs.tau);
                last.inputs.f_ext.clone_from(&inputs.f_ext);
                // The derivative at the end saw the world wrenches ramped over the step.
                last.inputs.f_ext_world.clone_from(&inputs.f_ext_world);
                if !inputs.f_ext_world_rate.is_empty() {
                    for (f, r) in last
                        .inputs
                        .f_ext_world
                        .iter_mut()
                        .zip(&inputs.f_ext_world_rate)
                    {
                        *f += r.scale(h);
                    }
                }
                last.gravity_compensation = self.control.gravity_compensation;
                last.implicit_damping = self.implicit_damping;
            }
        }
        // A velocity change from dry friction over the step moves the positions by h/2 of it
        // (exact for a constant force: a joint held at rest does not creep).
        if self.friction.active(model) && self.friction.stick(model, state, h) {
            retract(
                model,
                &state.q,
                &self.friction.dv,
                0.5 * h,
                &mut self.q_stage,
            );
            state.q.copy_from(&self.q_stage);
            self.friction.pin_held(&self.q_start, &mut state.q);
            if self.estimate_error {
                self.friction.project_error(&state.v, &mut self.error_q);
                self.friction.project_error(&state.v, &mut self.error_v);
            }
        }
    }

    fn step_euler(&mut self, model: &Model, state: &mut State, inputs: &Inputs, dt: f64) {
        self.derivative(model, 0, false, state, inputs, dt, 0.0);
        if self.estimate_error {
            self.error_q.copy_from(&state.v);
        }
        state.v.axpy(dt, &self.dv[0], 1.0);
        if self.estimate_error {
            // Against the trapezoid: h/2 (v1 − v0) on the positions (the symplectic step moves
            // them by h v1), h/2 (a(q1, v1) − a0) on the velocities, before friction's stops.
            self.error_q -= &state.v;
            self.error_q *= -0.5 * dt;
            tangent_of_velocity(model, &state.q, &state.v, &mut self.dq[1]);
            retract(model, &state.q, &self.dq[1], dt, &mut self.q_stage);
            self.v_stage.copy_from(&state.v);
            self.derivative(model, 1, true, state, inputs, dt, dt);
            self.error_v.copy_from(&self.dv[1]);
            self.error_v -= &self.dv[0];
            self.error_v *= 0.5 * dt;
            self.filter_stiff_damping(model, dt);
        }
        if self.friction.active(model) {
            self.friction.stick(model, state, dt);
            if self.estimate_error {
                self.friction.project_error(&state.v, &mut self.error_q);
                self.friction.project_error(&state.v, &mut self.error_v);
            }
        }
        // Positions move with the new velocity (the symplectic variant).
        self.v_stage.copy_from(&state.v);
        tangent_of_velocity(model, &state.q, &state.v, &mut self.dq[1]);
        retract(model, &state.q, &self.dq[1], dt, &mut self.q_stage);
        state.q.copy_from(&self.q_stage);
    }
}

/// The tangent `dq` (as [`retract`] takes it) of a velocity `v` at `q`: a floating base's
/// linear part turned from its own frame into the world's, everything else as it is.
pub fn tangent_of_velocity(
    model: &Model,
    q: &DVector<f64>,
    v: &DVector<f64>,
    out: &mut DVector<f64>,
) {
    out.copy_from(v);
    for b in &model.bodies {
        if b.motion == JointMotion::Free {
            let rot = base_quaternion(&q.as_slice()[b.idx_q..b.idx_q + 7]);
            let i = b.idx_v;
            let pd = rot * Vector3::new(v[i], v[i + 1], v[i + 2]);
            out[i] = pd.x;
            out[i + 1] = pd.y;
            out[i + 2] = pd.z;
        }
    }
}

/// `out = q ⊕ (h dq)`: joints add; a base adds its position rate and rotates by `exp(h w)`.
pub fn retract(model: &Model, q: &DVector<f64>, dq: &DVector<f64>, h: f64, out: &mut DVector<f64>) {
    for b in &model.bodies {
        match b.motion {
            JointMotion::Free => {
                let (iq, iv) = (b.idx_q, b.idx_v);
                for k in 0..3 {
                    out[iq + k] = q[iq + k] + h * dq[iv + k];
                }
                let r0 = base_quaternion(&q.as_slice()[iq..iq + 7]);
                let w = Vector3::new(dq[iv + 3], dq[iv + 4], dq[iv + 5]) * h;
                let r1 = r0 * UnitQuaternion::from_scaled_axis(w);
                // Canonical sign (w >= 0) so equal rotations print equal.
                let c = r1.into_inner();
                let s = if c.w < 0.0 { -1.0 } else { 1.0 };
                out[iq + 3] = s * c.i;
                out[iq + 4] = s * c.j;
                out[iq + 5] = s * c.k;
                out[iq + 6] = s * c.w;
            }
            _ => out[b.idx_q] = q[b.idx_q] + h * dq[b.idx_v],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{load_urdf_str, LoadOptions};
    use std::path::Path;

    const PENDULUM: &str = r#"<robot name="p"><link name="base"/>
      <joint name="j" type="continuous"><parent link="base"/><child link="bob"/>
        <axis xyz="0 1 0"/><dynamics damping="0.1"/></joint>
      <link name="bob"><inertial><origin xyz="0 0 -0.5"/><mass value="1"/>
        <inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial></link>
    </robot>"#;

    /// The end derivative is kept for reuse exactly when the next step may start from it: with
    /// the estimate on and no hold; a change of state, step or inputs declines it.
    #[test]
    fn the_last_derivative_is_offered_only_where_it_is_the_next_first() {
        let model = load_urdf_str(PENDULUM, Path::new("p.urdf"), &LoadOptions::default())
            .unwrap()
            .model;
        let inputs = Inputs::new(&model);
        let mut state = State::new(&model);
        state.q[0] = 0.5;
        let mut s = Stepper::new(&model, Integrator::Rk4);
        s.step(&model, &mut state, &inputs, 1e-3);
        assert!(!s.last.valid, "no estimate, nothing kept");
        s.estimate_error = true;
        s.step(&model, &mut state, &inputs, 1e-3);
        assert!(s.last.valid);
        assert!(s.last.matches(&s, &state, &inputs, 1e-3));
        assert!(!s.last.matches(&s, &state, &inputs, 5e-4), "another step");
        let mut moved = state.clone();
        moved.v[0] += 1e-9;
        assert!(!s.last.matches(&s, &moved, &inputs, 1e-3), "another state");
        let mut pushed = Inputs::new(&model);
        pushed.tau[0] = 1e-9;
        assert!(!s.last.matches(&s, &state, &pushed, 1e-3), "other inputs");
        s.control = JointControl {
            kp: DVector::from_element(1, 1.0),
            kd: DVector::zeros(1),
            q_ref: DVector::zeros(1),
            ..Default::default()
        };
        assert!(!s.last.matches(&s, &state, &inputs, 1e-3), "a hold");
        s.step(&model, &mut state, &inputs, 1e-3);
        assert!(!s.last.valid, "not kept under a hold");
    }

    /// A track is straight between its points, held before the first and after the last;
    /// `follow` moves `q_ref` there and says whether anything moved.
    #[test]
    fn a_track_runs_straight_between_its_points_and_follow_moves_the_reference() {
        let tr = Track {
            iq: 0,
            iv: 0,
            points: vec![(0.0, 1.0), (0.5, 1.0), (1.5, 3.0)],
        };
        for (t, want) in [
            (-1.0, 1.0),
            (0.0, 1.0),
            (0.25, 1.0),
            (0.5, 1.0),
            (1.0, 2.0),
            (1.5, 3.0),
            (9.0, 3.0),
        ] {
            assert!((tr.at(t) - want).abs() < 1e-15, "at {t}: {}", tr.at(t));
        }
        let mut c = JointControl {
            kp: DVector::from_element(1, 10.0),
            kd: DVector::zeros(1),
            q_ref: DVector::from_element(1, 1.0),
            tracks: vec![tr],
            ..Default::default()
        };
        assert!(!c.follow(0.3), "nothing moves before 0.5 s");
        assert!(c.follow(1.0) && (c.q_ref[0] - 2.0).abs() < 1e-15);
        assert!(c.follow(2.0) && (c.q_ref[0] - 3.0).abs() < 1e-15);
        assert!(!c.follow(3.0), "held after the last point");
    }
}
