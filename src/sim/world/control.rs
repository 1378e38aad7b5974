//! A body's joint control as a scene sets it: the joint-space hold's gains and reference
//! track (`hold_stiffness`, `hold_damping`, `[[body.waypoint]]`), gravity compensation and
//! the joint-limit springs tuned to the step.

use super::build::SpecError;
use super::*;
use crate::dynamics::integrate::Track;

/// The body of the 1-DOF joint `name` (a floating base has no single gain), for scene key `key`.
pub(super) fn one_dof_joint(
    model: &Model,
    key: &str,
    name: &str,
    serr: SpecError,
) -> Result<usize, SceneError> {
    let one_dof = || model.bodies.iter().filter(|j| j.nv() == 1);
    model
        .bodies
        .iter()
        .position(|j| j.nv() == 1 && j.joint == name)
        .ok_or_else(|| {
            let valid: Vec<&str> = one_dof().map(|j| j.joint.as_str()).collect();
            serr(
                key,
                format!("no 1-DOF joint '{name}'; valid: {}", valid.join(", ")),
            )
        })
}

/// Each limited joint's limit spring and damper: `k = α / (h² m⁻¹)`, with `m⁻¹` the joint's
/// diagonal of `M⁻¹` at the initial `q` (how fast the joint alone accelerates under its own
/// torque, the rest of the robot free), so that the spring's period is a fixed number of
/// nominal steps `h` (ω h = √α), critically damped.
fn limit_springs(
    model: &Model,
    m_inv: &nalgebra::DVector<f64>,
    h: f64,
) -> (nalgebra::DVector<f64>, nalgebra::DVector<f64>) {
    const ALPHA: f64 = 0.25;
    let mut k = nalgebra::DVector::zeros(model.nv);
    let mut c = nalgebra::DVector::zeros(model.nv);
    for j in &model.bodies {
        if !matches!(j.joint_type, JointType::Revolute | JointType::Prismatic) {
            continue;
        }
        if j.limits.range().is_none() {
            continue;
        }
        let m_inv = m_inv[j.idx_v];
        if m_inv > 0.0 {
            k[j.idx_v] = ALPHA / (h * h * m_inv);
            c[j.idx_v] = 2.0 * ALPHA.sqrt() / (h * m_inv);
        }
    }
    (k, c)
}

/// The diagonal of `M⁻¹` at `state.q` (zeros where the mass matrix is singular).
fn inverse_mass_diagonal(model: &Model, state: &State) -> nalgebra::DVector<f64> {
    let mut s = Scratch::new(model);
    crate::dynamics::crba::crba(model, &state.q, &mut s);
    match s.mass_matrix.clone().cholesky().map(|ch| ch.inverse()) {
        Some(inv) => inv.diagonal(),
        None => nalgebra::DVector::zeros(model.nv),
    }
}

/// Gravity compensation and the joint-space hold (`hold_stiffness`, `hold_damping` by joint
/// name, about the initial `q`, carried along the scene's waypoints), and the limit springs.
pub(super) fn joint_control(
    b: &BodySpec,
    model: &Model,
    state: &State,
    dt: f64,
    serr: SpecError,
    warnings: &mut Vec<String>,
) -> Result<JointControl, SceneError> {
    let m_inv = inverse_mass_diagonal(model, state);
    let mut hold_kp = nalgebra::DVector::zeros(model.nv);
    let mut hold_kd = nalgebra::DVector::zeros(model.nv);
    let mut tracks = Vec::new();
    for (name, kp) in &b.hold_stiffness {
        let j = &model.bodies[one_dof_joint(model, "hold_stiffness", name, serr)?];
        hold_kp[j.idx_v] = *kp;
        // The joint's reference: q0 at t = 0, then the waypoints that name it.
        let mut points = vec![(0.0, state.q[j.idx_q])];
        points.extend(
            b.waypoints
                .iter()
                .filter_map(|w| w.q.get(name).map(|q| (w.t, *q))),
        );
        if points.len() > 1 {
            tracks.push(Track {
                iq: j.idx_q,
                iv: j.idx_v,
                points,
            });
        }
    }
    for (name, kd) in &b.hold_damping {
        let j = &model.bodies[one_dof_joint(model, "hold_damping", name, serr)?];
        hold_kd[j.idx_v] = *kd;
        // The hold's damper is explicit: past kd·dt/m = 2 a step turns the joint's motion back
        // instead of stopping it, and the joint diverges (measured: a 15 g Panda finger at
        // kd = 100 N·s/m and 0.5 ms). Said, not changed: the user's gains are theirs.
        let r = kd * dt * m_inv[j.idx_v];
        if r > 2.0 {
            warnings.push(format!(
                "body '{}': hold_damping.{name} = {kd} is too stiff for the step: kd·dt/m = \
                 {r:.2} > 2 (the joint's mass {:.4}, dt {dt} s), and the joint may diverge; use \
                 at most {:.3} or a smaller dt",
                b.name,
                1.0 / m_inv[j.idx_v],
                2.0 / (dt * m_inv[j.idx_v]),
            ));
        }
    }
    // No hold: empty gains (the stepper then skips it).
    let held = !(b.hold_stiffness.is_empty() && b.hold_damping.is_empty());
    let (limit_k, limit_c) = if b.joint_limits {
        limit_springs(model, &m_inv, dt)
    } else {
        Default::default()
    };
    Ok(JointControl {
        tracks,
        limit_k,
        limit_c,
        gravity_compensation: b.gravity_compensation,
        kp: if held { hold_kp } else { Default::default() },
        kd: if held { hold_kd } else { Default::default() },
        q_ref: if held {
            state.q.clone()
        } else {
            Default::default()
        },
    })
}
