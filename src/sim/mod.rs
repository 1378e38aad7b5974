//! Scenes ([`scene`]) and the world that steps them ([`world`]: flesh, contacts and skeleton, the
//! paper's five-step iteration), with the articulated impulses they use ([`impulse`]); and
//! [`run`], the skeleton-only loop of `simulate --urdf` and the accuracy benches (a fixed step,
//! inputs held constant, a callback at every output row).

pub mod adaptive;
pub mod impulse;
pub mod scene;
pub mod world;

use crate::dynamics::kinematics::{energy, forward_kinematics};
use crate::dynamics::{Energy, Inputs, Integrator, JointControl, Scratch, State, Stepper};
use crate::model::Model;

/// How a run is stepped.
#[derive(Clone, Copy, Debug)]
pub struct RunConfig {
    pub integrator: Integrator,
    pub dt: f64,
    /// Number of steps.
    pub steps: u64,
    /// One output row every this many steps (and always after the last one).
    pub output_every: u64,
    /// Add the gravity torques g(q) to the commanded torques (at every integrator stage).
    pub gravity_compensation: bool,
    /// Stop joints at their URDF limits after every step (an inelastic impulse through the
    /// articulated body, as a scene body's `joint_limits`).
    pub joint_limits: bool,
    /// Cover each step by substeps sized by an error estimate (see [`adaptive`]); `None`: the
    /// fixed step.
    pub adaptive: Option<adaptive::Tolerance>,
}

/// One step of `h`, then the joints past their limits stopped (inelastically) if `limits`
/// (the fixed step; the adaptive one stops them after each substep it keeps).
fn limited_step(
    model: &Model,
    stepper: &mut Stepper,
    state: &mut State,
    inputs: &Inputs,
    h: f64,
    limits: Option<&mut impulse::Impulses>,
) {
    stepper.step(model, state, inputs, h);
    if let Some(imp) = limits {
        imp.joint_limits(model, state, 0.0);
    }
}

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("the state diverged (NaN or infinity) at t = {t} s, after {rows} output rows")]
    Diverged { t: f64, rows: u64 },
    /// The row callback failed (e.g. its file could not be written).
    #[error("{0}")]
    Output(Box<dyn std::error::Error + Send + Sync>),
}

/// What a [`run`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RunSummary {
    /// Output rows written (t = 0 included).
    pub rows: u64,
    /// The adaptive step's substeps kept and retried, and its shortest substep (s); 0, 0, ∞
    /// with the fixed step.
    pub substeps: u64,
    pub retried: u64,
    pub shortest_substep: f64,
}

/// Steps `state` as configured, calling `on_row(state, energy)` at t = 0 and every output
/// interval.
pub fn run(
    model: &Model,
    state: &mut State,
    inputs: &Inputs,
    cfg: &RunConfig,
    mut on_row: impl FnMut(&State, &Energy) -> Result<(), Box<dyn std::error::Error + Send + Sync>>,
) -> Result<RunSummary, RunError> {
    let control = JointControl {
        gravity_compensation: cfg.gravity_compensation,
        ..Default::default()
    };
    let mut stepper = Stepper::with_control(model, cfg.integrator, control);
    let mut impulses = impulse::Impulses::new(model);
    let mut substeps = cfg.adaptive.map(|tol| adaptive::Adaptive::new(model, tol));
    let mut aux = Scratch::new(model);
    let t0 = state.t;
    let mut row = |state: &State, aux: &mut Scratch| {
        forward_kinematics(model, &state.q, &state.v, aux);
        on_row(state, &energy(model, aux)).map_err(RunError::Output)
    };
    row(state, &mut aux)?;
    let mut rows = 1u64;
    for k in 1..=cfg.steps {
        match substeps.as_mut() {
            Some(a) => {
                let limits = cfg.joint_limits.then_some(&mut impulses);
                a.step(model, &mut stepper, state, inputs, cfg.dt, limits);
            }
            None => {
                let limits = cfg.joint_limits.then_some(&mut impulses);
                limited_step(model, &mut stepper, state, inputs, cfg.dt, limits);
            }
        }
        // Time from the step count, not accumulated, so rows land on exact multiples.
        state.t = t0 + k as f64 * cfg.dt;
        if k % cfg.output_every == 0 || k == cfg.steps {
            if !state.q.iter().chain(state.v.iter()).all(|x| x.is_finite()) {
                return Err(RunError::Diverged { t: state.t, rows });
            }
            row(state, &mut aux)?;
            rows += 1;
        }
    }
    let (substeps, retried, shortest_substep) =
        substeps.map_or((0, 0, f64::INFINITY), |a| (a.kept, a.retried, a.shortest));
    Ok(RunSummary {
        rows,
        substeps,
        retried,
        shortest_substep,
    })
}
