//! Step doubling for the skeleton-only loop: each step of `dt` is covered by substeps whose size
//! follows an error estimate, so that fast motion (a joint stopped at its limit, a chain near a
//! singular configuration) shortens the step instead of diverging.
//!
//! A substep of `h` is taken once whole and once as two halves; their difference estimates the
//! whole step's error (for RK4, 15/16 of it). Within tolerance the two halves are kept (the
//! better result) and the next substep may double, up to `dt`; beyond it the substep is halved
//! and retried, down to `dt / 2^MAX_HALVINGS`, where it is kept whatever the estimate (a
//! discontinuity such as a joint stop never meets a smooth error bound). Deterministic: the
//! same inputs take the same substeps.

use super::{impulse::Impulses, limited_step};
use crate::dynamics::{Inputs, State, Stepper};
use crate::model::Model;

/// The smallest substep is `dt / 2^MAX_HALVINGS`.
pub const MAX_HALVINGS: u32 = 12;

/// Error tolerance per substep: |Δ| ≤ `atol + rtol·|x|` on every q and v.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerance {
    pub rtol: f64,
    pub atol: f64,
}

impl Default for Tolerance {
    fn default() -> Self {
        Tolerance {
            rtol: 1e-6,
            atol: 1e-6,
        }
    }
}

/// The substep driver's buffers and the substep size it carries from one step to the next.
pub struct Adaptive {
    pub tolerance: Tolerance,
    start: State,
    whole: State,
    /// Substep size as a power of two below `dt` (0: the whole step).
    level: u32,
}

impl Adaptive {
    pub fn new(model: &Model, tolerance: Tolerance) -> Self {
        Adaptive {
            tolerance,
            start: State::new(model),
            whole: State::new(model),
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
        // Substeps counted in units of dt / 2^MAX_HALVINGS, so that they tile dt exactly.
        let units = 1u64 << MAX_HALVINGS;
        let mut done = 0u64;
        while done < units {
            let level = self.level;
            let span = (units >> level).min(units - done);
            let h = dt * span as f64 / units as f64;
            self.start.clone_from(state);
            let mut sub = |s: &mut State, h: f64| {
                limited_step(model, stepper, s, inputs, h, limits.as_deref_mut());
            };
            sub(state, h);
            self.whole.clone_from(state);
            state.clone_from(&self.start);
            sub(state, 0.5 * h);
            sub(state, 0.5 * h);
            let err = self.error(&self.whole, state);
            if err > 1.0 && level < MAX_HALVINGS {
                state.clone_from(&self.start);
                self.level += 1;
                continue;
            }
            done += span;
            // Well within tolerance: try a substep twice as long (RK4's error grows as h⁵).
            if err < 1.0 / 32.0 && self.level > 0 && done % (span * 2) == 0 {
                self.level -= 1;
            }
        }
        state.t = t_end;
    }

    /// The largest |whole − halves| over q and v, in units of the tolerance (∞ for NaN).
    fn error(&self, whole: &State, halves: &State) -> f64 {
        let tol = self.tolerance;
        let mut worst: f64 = 0.0;
        let pairs = whole
            .q
            .iter()
            .zip(halves.q.iter())
            .chain(whole.v.iter().zip(halves.v.iter()));
        for (a, b) in pairs {
            let e = (a - b).abs() / (tol.atol + tol.rtol * b.abs());
            if !e.is_finite() {
                return f64::INFINITY;
            }
            worst = worst.max(e);
        }
        worst
    }
}
