//! Dry (Coulomb) joint friction, stable at any step and without creep.
//!
//! Over a step, a joint moving one way feels the constant torque `−f·sign(v)` (its sign at the
//! step's start: no stiffness, exact for the step). A joint that was at rest, or whose velocity
//! that torque would reverse (dry friction stops a joint, it never turns it back), is solved
//! instead at the velocity level: bounded impulses `|p| ≤ h·f` that bring it to rest if they
//! can (it sticks: velocity exactly 0), else slow it by `h·f` (it slides with the excess of the
//! torque). The joints couple through `M⁻¹`, so the impulses are found by projected
//! Gauss–Seidel over those joints' Delassus matrix `Kᵢⱼ = (M⁻¹)ᵢⱼ` (exact at convergence, a
//! box-constrained LCP with `K` positive definite), as MuJoCo's frictionloss constraints.
//!
//! `M⁻¹` columns come from ABA at zero velocity (two calls' difference: gravity cancels), for
//! the joints solved only; nothing is allocated per step.

use super::aba::at_rest;
use super::{Scratch, State};
use crate::model::{JointMotion, Model};
use nalgebra::{DMatrix, DVector};

/// Gauss–Seidel sweeps at most; it converges to round-off in a few for a handful of joints.
const SWEEPS: usize = 100;

#[derive(Clone, Debug)]
pub struct DryFriction {
    /// Each joint that has friction: its velocity and position indices, and its friction
    /// (N·m or N).
    joints: Vec<FrictionJoint>,
    /// Per such joint: at rest when the step began and held there by its friction.
    pub(crate) held: Vec<bool>,
    /// Per such joint, the sign of its velocity at the step's start (0: at rest).
    sign: Vec<f64>,
    /// Per such joint: solved this step (then its column of `M⁻¹` is in `columns`).
    solved: Vec<bool>,
    impulse: Vec<f64>,
    columns: DMatrix<f64>,
    /// The velocity change of the impulses (and of undoing the constant torque).
    pub(crate) dv: DVector<f64>,
    tau: DVector<f64>,
    zeros: DVector<f64>,
    a0: DVector<f64>,
    scratch: Scratch,
}

#[derive(Clone, Copy, Debug)]
struct FrictionJoint {
    iv: usize,
    iq: usize,
    friction: f64,
}

impl DryFriction {
    pub fn new(model: &Model) -> Self {
        let joints: Vec<FrictionJoint> = model
            .bodies
            .iter()
            .filter(|b| b.motion != JointMotion::Free && b.friction > 0.0)
            .map(|b| FrictionJoint {
                iv: b.idx_v,
                iq: b.idx_q,
                friction: b.friction,
            })
            .collect();
        let n = joints.len();
        DryFriction {
            held: vec![false; n],
            sign: vec![0.0; n],
            solved: vec![false; n],
            impulse: vec![0.0; n],
            columns: DMatrix::zeros(model.nv, n),
            dv: DVector::zeros(model.nv),
            tau: DVector::zeros(model.nv),
            zeros: DVector::zeros(model.nv),
            a0: DVector::zeros(model.nv),
            scratch: Scratch::new(model),
            joints,
        }
    }

    /// Whether any joint has friction (and the model applies it).
    pub fn active(&self, model: &Model) -> bool {
        model.joint_damping && !self.joints.is_empty()
    }

    /// At the step's start: each joint's direction of motion.
    pub fn begin(&mut self, v: &DVector<f64>) {
        for (s, j) in self.sign.iter_mut().zip(&self.joints) {
            *s = if v[j.iv] > 0.0 {
                1.0
            } else if v[j.iv] < 0.0 {
                -1.0
            } else {
                0.0
            };
        }
    }

    /// Adds the step's constant friction torques `−f·sign(v₀)` to `tau`.
    pub fn add_torques(&self, tau: &mut DVector<f64>) {
        for (&s, j) in self.sign.iter().zip(&self.joints) {
            tau[j.iv] -= j.friction * s;
        }
    }

    /// After the step of `h` (whose velocities `state.v` felt [`Self::add_torques`]): the joints
    /// that were at rest or would be reversed are solved with bounded impulses; `state.v`
    /// changes by `self.dv`, which the caller carries into the positions. Returns whether
    /// anything changed.
    pub fn stick(&mut self, model: &Model, state: &mut State, h: f64) -> bool {
        self.dv.fill(0.0);
        self.held.fill(false);
        self.solved.fill(false);
        self.impulse.fill(0.0);
        let mut any = false;
        // A joint reversed by another's impulse joins the solve: at most once each.
        for _ in 0..=self.joints.len() {
            let mut added = false;
            for k in 0..self.joints.len() {
                let FrictionJoint {
                    iv, friction: f, ..
                } = self.joints[k];
                let s = self.sign[k];
                if self.solved[k] || (s != 0.0 && state.v[iv] * s > 0.0) {
                    continue;
                }
                if !any {
                    let z = self.zeros.as_slice();
                    at_rest(model, state.q.as_slice(), z, z, &[], &mut self.scratch);
                    self.a0.copy_from(&self.scratch.qdd);
                    any = true;
                }
                self.column(model, state, k);
                self.solved[k] = true;
                added = true;
                // Undo the constant torque this step gave it: the impulse replaces it.
                let undo = h * f * s;
                state.v.axpy(undo, &self.columns.column(k), 1.0);
                self.dv.axpy(undo, &self.columns.column(k), 1.0);
            }
            if !added {
                break;
            }
            self.gauss_seidel(state, h);
        }
        any
    }

    /// Column `k` of `M⁻¹` (the velocity change of a unit impulse on joint `k`).
    fn column(&mut self, model: &Model, state: &State, k: usize) {
        self.tau.fill(0.0);
        self.tau[self.joints[k].iv] = 1.0;
        let (q, z) = (state.q.as_slice(), self.zeros.as_slice());
        at_rest(model, q, z, self.tau.as_slice(), &[], &mut self.scratch);
        let mut col = self.columns.column_mut(k);
        col.copy_from(&self.scratch.qdd);
        col -= &self.a0;
    }

    /// Impulses `|pₖ| ≤ h·fₖ` on the solved joints that bring each to rest if they can.
    fn gauss_seidel(&mut self, state: &mut State, h: f64) {
        for _ in 0..SWEEPS {
            let mut change: f64 = 0.0;
            for k in 0..self.joints.len() {
                if !self.solved[k] {
                    continue;
                }
                let FrictionJoint {
                    iv, friction: f, ..
                } = self.joints[k];
                let kk = self.columns[(iv, k)];
                if !(kk > 0.0) {
                    continue;
                }
                let bound = h * f;
                let p = (self.impulse[k] - state.v[iv] / kk).clamp(-bound, bound);
                let d = p - self.impulse[k];
                if d != 0.0 {
                    self.impulse[k] = p;
                    state.v.axpy(d, &self.columns.column(k), 1.0);
                    self.dv.axpy(d, &self.columns.column(k), 1.0);
                    change = change.max((d * kk).abs());
                }
            }
            if change <= 1e-15 * (1.0 + state.v.amax()) {
                break;
            }
        }
        // Those brought to rest are exactly at rest (round-off in the sweeps aside).
        for k in 0..self.joints.len() {
            let FrictionJoint {
                iv, friction: f, ..
            } = self.joints[k];
            if self.solved[k] && self.impulse[k].abs() < h * f {
                self.dv[iv] -= state.v[iv];
                state.v[iv] = 0.0;
                self.held[k] = self.sign[k] == 0.0;
            }
        }
    }

    /// Projects an error estimate (laid out like `v`) as the friction solve projects the
    /// velocities: the joints it brought to rest this step (held, or stopped) have their
    /// velocity set to 0, not integrated, and their impulses move the others through `M⁻¹`. So
    /// the error the result carries is the estimate with those joints' part taken out through
    /// the same columns: `e ← e + M⁻¹ Jᵀ p`, `p` zeroing `e` on them (Gauss–Seidel on their
    /// block of `M⁻¹`, as the impulses are solved).
    pub fn project_error(&self, v: &DVector<f64>, error: &mut DVector<f64>) {
        let rest = |k: usize| self.solved[k] && v[self.joints[k].iv] == 0.0;
        for _ in 0..SWEEPS {
            let mut change: f64 = 0.0;
            for k in 0..self.joints.len() {
                let iv = self.joints[k].iv;
                let kk = self.columns[(iv, k)];
                if !rest(k) || !(kk > 0.0) {
                    continue;
                }
                let p = -error[iv] / kk;
                error.axpy(p, &self.columns.column(k), 1.0);
                error[iv] = 0.0;
                change = change.max((p * kk).abs());
            }
            if change <= 1e-12 * error.amax() {
                break;
            }
        }
    }

    /// Joints held at rest over the whole step stay exactly where they began (`q0`, the
    /// step's start): the h/2 carry is exact for a constant force only, and the forces on a
    /// held joint change with the others' motion.
    pub fn pin_held(&self, q0: &DVector<f64>, q: &mut DVector<f64>) {
        for (j, &held) in self.joints.iter().zip(&self.held) {
            if held {
                q[j.iq] = q0[j.iq];
            }
        }
    }
}
