//! The skeleton-only loop's adaptive step: each step of `dt` is covered by substeps whose size
//! follows the integrator's embedded error estimate ([`Stepper::error_q`]: RK4 against its
//! third-order pair, one more derivative per substep), so that fast motion (a chain flung near a
//! singular configuration, a light link whipped by a heavy one) shortens the step instead of
//! diverging, and slow motion runs at `dt`.
//!
//! A substep beyond tolerance is halved and retried, down to `dt / 2^MAX_HALVINGS`, where it is
//! kept whatever the estimate; one well within it lets the next substep double, up to `dt`.
//! Joint-limit stops and friction's impulses come after each substep and are not part of the
//! estimate: they are not smooth, and no step size would make them so (step doubling, which the
//! first version used, saw them and held a limb on its limit at the smallest substep).
//! Substeps are powers of two below `dt`, so that they tile it exactly. Deterministic: the same
//! inputs take the same substeps.

use super::impulse::Impulses;
use crate::dynamics::{Inputs, State, Stepper};
use crate::model::Model;

/// The smallest substep is `dt / 2^MAX_HALVINGS`.
pub const MAX_HALVINGS: u32 = 12;

/// Kept substeps after a retry before the step may double again.
const HOLD_AFTER_RETRY: u32 = 4;

/// Error tolerance per substep: |Δ| ≤ `atol + rtol·|x|` on every q and v.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerance {
    pub rtol: f64,
    pub atol: f64,
}

impl Default for Tolerance {
    fn default() -> Self {
        Tolerance {
            rtol: 1e-3,
            atol: 1e-3,
        }
    }
}

/// The substep driver's buffers and the substep size it carries from one step to the next.
pub struct Adaptive {
    pub tolerance: Tolerance,
    start: State,
    /// Substeps kept and substeps retried (halved), over every step so far.
    pub kept: u64,
    pub retried: u64,
    /// The shortest substep kept so far, s (∞ before the first).
    pub shortest: f64,
    /// Substep size as a power of two below `dt` (0: the whole step).
    level: u32,
    /// Substeps to keep before the next may double: after a retry the step does not grow
    /// straight back (Hairer's rule; it would be retried again where the estimate jumps).
    hold: u32,
}

impl Adaptive {
    pub fn new(model: &Model, tolerance: Tolerance) -> Self {
        Adaptive {
            tolerance,
            start: State::new(model),
            kept: 0,
            retried: 0,
            shortest: f64::INFINITY,
            hold: 0,
            level: 0,
        }
    }

    /// Advances `state` by exactly `dt` in substeps; `limits` stops joints at their limits
    /// after every (sub)step.
    pub fn step(
        &mut self,
        model: &Model,
        stepper: &mut Stepper,
        state: &mut State,
        inputs: &Inputs,
        dt: f64,
        mut limits: Option<&mut Impulses>,
    ) {
        let t_end = state.t + dt;
        stepper.estimate_error = true;
        // An estimate ∝ h^p grows 2^p-fold when the substep doubles: double only with room left.
        let grow_below = 0.5 / f64::from(1u32 << stepper.error_order());
        // Substeps counted in units of dt / 2^MAX_HALVINGS, so that they tile dt exactly.
        let units = 1u64 << MAX_HALVINGS;
        let mut done = 0u64;
        while done < units {
            let level = self.level;
            let span = (units >> level).min(units - done);
            let h = dt * span as f64 / units as f64;
            self.start.clone_from(state);
            stepper.step(model, state, inputs, h);
            if let Some(imp) = limits.as_deref_mut() {
                let Stepper {
                    error_q, error_v, ..
                } = stepper;
                imp.joint_limits_projecting(model, state, 0.0, error_q, error_v);
            }
            let err = self.error(stepper, state);
            if err > 1.0 && level < MAX_HALVINGS {
                state.clone_from(&self.start);
                self.level += 1;
                self.retried += 1;
                self.hold = HOLD_AFTER_RETRY;
                continue;
            }
            done += span;
            self.kept += 1;
            self.shortest = self.shortest.min(h);
            if self.hold > 0 {
                self.hold -= 1;
            } else if err < grow_below && self.level > 0 && done % (span * 2) == 0 {
                self.level -= 1;
            }
        }
        state.t = t_end;
    }

    /// The largest estimated error in units of the tolerance (∞ for NaN): positions against
    /// `atol` (rad or m), velocities against `atol + rtol·|v|`.
    fn error(&self, stepper: &Stepper, state: &State) -> f64 {
        let tol = self.tolerance;
        let on_q = stepper.error_q.iter().map(|e| e.abs() / tol.atol);
        let on_v = (stepper.error_v.iter().zip(state.v.iter()))
            .map(|(e, v)| e.abs() / (tol.atol + tol.rtol * v.abs()));
        let mut worst: f64 = 0.0;
        for e in on_q.chain(on_v) {
            if !e.is_finite() {
                return f64::INFINITY;
            }
            worst = worst.max(e);
        }
        worst
    }
}
