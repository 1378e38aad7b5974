//! Kernels that meet: impulses through the articulated bodies where a contact crushed a spring
//! to its rigid kernel.

use super::*;
use crate::dynamics::integrate::{retract, tangent_of_velocity};

/// How far a kernel may stay inside an obstacle before it is moved out, m.
const LIFT_SLOP: f64 = 1e-4;
/// The most a kernel is moved out in one step, m.
const LIFT_MAX: f64 = 2e-3;

impl World {
    /// Kernels that meet: where a contact has crushed a spring to the rigid kernel (`kernel` ×
    /// its rest length), an impulse through the articulated bodies stops the kernels'
    /// approach (restitution `restitution`), so that nothing tunnels. At most one per element
    /// and step: the deepest.
    pub fn kernel_impulses(&mut self) {
        self.lift_work = 0.0;
        let kf = self.options.kernel;
        if kf <= 0.0 {
            return;
        }
        self.kernel_impulses_on_obstacles(kf);
        self.kernel_impulses_between_bodies(kf);
    }

    /// The deepest crushed spring of each element in contact with an obstacle.
    fn kernel_impulses_on_obstacles(&mut self, kf: f64) {
        let mut k = 0;
        while k < self.contacts.len() {
            let c = self.contacts[k];
            // The deepest crushed contact of this element (contacts come grouped by element).
            let mut best: Option<(f64, usize)> = None;
            let pose = link_pose(&self.bodies[c.body], c.element);
            let solid = &self.obstacles[c.obstacle].solid;
            let mut j = k;
            while j < self.contacts.len()
                && self.contacts[j].body == c.body
                && self.contacts[j].element == c.element
                && self.contacts[j].obstacle == c.obstacle
            {
                let cj = self.contacts[j];
                let b = &self.bodies[cj.body];
                let e = &b.model.flesh.elements[cj.element];
                let l = b.now.state.flesh.length[e.offset + cj.cylinder];
                // How far the kernel point went into the obstacle, along its normal (a
                // spring crushed at a slant has its kernel point less deep).
                let axis = pose.rot * e.axes[cj.cylinder];
                let mut crush = (kf * e.rest[cj.cylinder] - l) * (-axis.dot(&cj.normal)).max(0.0);
                if crush > 0.0 {
                    // Against a half-space, the kernel point's own depth (a spring whose anchor
                    // went under is clamped at length 0 and would tell less).
                    let kp = pose.transform_point(&e.point(cj.cylinder, kf * e.rest[cj.cylinder]));
                    if let Some(d) = solid.plane_depth(&kp) {
                        crush = crush.max(d);
                    }
                }
                if crush > 0.0 && best.is_none_or(|(d, _)| crush > d) {
                    best = Some((crush, j));
                }
                j += 1;
            }
            if let Some((crush, jj)) = best {
                let cj = self.contacts[jj];
                let v_obs = self.obstacles[cj.obstacle].path.velocity(self.t);
                let b = &mut self.bodies[cj.body];
                let e = &b.model.flesh.elements[cj.element];
                let w = link_pose(b, cj.element);
                let kp = w.transform_point(&e.point(cj.cylinder, kf * e.rest[cj.cylinder]));
                let frame = b.model.frames[e.frame].body;
                // The kernel meets the obstacle's surface: the impulse is along its normal
                // (along the spring, a slanted spring's impulse left most of the approach:
                // measured, a block at 20 m/s crushed through its kernel into the ground).
                let approach = -(point_velocity(b, cj.element, &kp) - v_obs).dot(&cj.normal);
                if let (Some(bi), true) = (frame, approach > 0.0) {
                    let e_rest = self.options.restitution;
                    let (model, state, imp) = (&b.model, &mut b.now.state, &mut b.scratch.impulses);
                    let (dv, delta) = imp.point_response(model, &state.q, bi, &kp, &cj.normal);
                    if delta > 0.0 {
                        let j = (1.0 + e_rest) * approach / delta;
                        state.v.axpy(j, dv, 1.0);
                        b.refresh_kinematics();
                        self.stats.kernel_impulses += 1;
                    }
                }
                // The kernel is rigid: one that went into the obstacle (gravity on a resting
                // body sinks it by about g dt² a step, and nothing in the velocity impulse
                // brings it back) is moved out along the normal, positions only, as split
                // impulses do; what that lifts against gravity is counted as work.
                if let (Some(bi), true) = (frame, crush > LIFT_SLOP) {
                    let (model, state, sc) = (&b.model, &mut b.now.state, &mut b.scratch);
                    let (dv, delta) = sc
                        .impulses
                        .point_response(model, &state.q, bi, &kp, &cj.normal);
                    if delta > 0.0 {
                        let pe0 = energy(model, &sc.kinematics).potential;
                        tangent_of_velocity(model, &state.q, dv, &mut sc.dq_lift);
                        // Linearised: a deep overlap (a body placed into the ground) comes out
                        // over several steps.
                        let s = (crush - LIFT_SLOP).min(LIFT_MAX) / delta;
                        retract(model, &state.q, &sc.dq_lift, s, &mut sc.q_lift);
                        state.q.copy_from(&sc.q_lift);
                        b.refresh_kinematics();
                        self.lift_work += energy(&b.model, &b.scratch.kinematics).potential - pe0;
                        self.stats.kernel_lifts += 1;
                    }
                }
            }
            k = j;
        }
    }

    /// Flesh against flesh: P's spring crushed to its kernel, or the other element's rest
    /// envelope reaching P's kernel (P's rest segment first inside it at or before the kernel
    /// point: the overlap's length alone missed a plate thinner than the flesh, which a segment
    /// passes through; a ball went through a fixed 1 mm plate at 100 m/s once a segment from an
    /// anchor inside the plate was measured to its exit, not past it). With the
    /// first alone two equal elements never met at a kernel below one half: each spring takes
    /// about half the overlap, and the contact is gone (P's anchor inside the other) before a
    /// spring is crushed: a ball went through a ball at 100 m/s. The second test is made between
    /// bodies only: within one robot, links whose kernel points sit in a neighbour's envelope
    /// at rest (hips, shoulders) got impulses they did not need, and the legged robots' drops
    /// took 12 % more steps and 16 % more forced ones (anymal-kinova 2.5×).
    fn kernel_impulses_between_bodies(&mut self, kf: f64) {
        for k in 0..self.flesh_contacts.len() {
            let fc = self.flesh_contacts[k];
            let (b1, e1, i) = fc.p;
            let (b2, e2) = fc.q;
            let (kp, axis) = {
                let b = &self.bodies[b1];
                let e = &b.model.flesh.elements[e1];
                let l = b.now.state.flesh.length[e.offset + i];
                if !(l < kf * e.rest[i] || (b1 != b2 && fc.entry <= kf)) {
                    continue;
                }
                let w = link_pose(b, e1);
                (
                    w.transform_point(&e.point(i, kf * e.rest[i])),
                    w.rot * e.axes[i],
                )
            };
            let approach = (point_velocity(&self.bodies[b1], e1, &kp)
                - point_velocity(&self.bodies[b2], e2, &kp))
            .dot(&axis);
            if approach <= 0.0 {
                continue;
            }
            // A side welded to the world (a fixed base, a plate fixed in place) has no
            // articulated body: it takes none of the impulse, as an obstacle would (skipping
            // the pair let a ball through a fixed plate's flesh at 100 m/s: `stability --panel
            // tunnel`).
            let (k1, k2) = (
                self.bodies[b1].model.frames[self.bodies[b1].model.flesh.elements[e1].frame].body,
                self.bodies[b2].model.frames[self.bodies[b2].model.flesh.elements[e2].frame].body,
            );
            if let (true, Some(k1), Some(k2)) = (b1 == b2, k1, k2) {
                // One body: both sides through the same articulated body.
                let b = &mut self.bodies[b1];
                let (dv, delta) =
                    b.scratch
                        .impulses
                        .pair_response(&b.model, &b.now.state.q, k1, k2, &kp, &axis);
                if delta > 0.0 {
                    let j = (1.0 + self.options.restitution) * approach / delta;
                    b.now.state.v.axpy(j, dv, 1.0);
                    b.refresh_kinematics();
                    self.stats.kernel_impulses += 1;
                }
                continue;
            }
            // Each moving side's share of how much a unit impulse cuts the approach speed.
            let mut delta = 0.0;
            for (bi, k, dir) in [(b1, k1, -axis), (b2, k2, axis)] {
                if let Some(k) = k {
                    let b = &mut self.bodies[bi];
                    delta += b
                        .scratch
                        .impulses
                        .point_response(&b.model, &b.now.state.q, k, &kp, &dir)
                        .1;
                }
            }
            if delta > 0.0 {
                let j = (1.0 + self.options.restitution) * approach / delta;
                for (bi, k) in [(b1, k1), (b2, k2)] {
                    if k.is_some() {
                        let b = &mut self.bodies[bi];
                        let dv = b.scratch.impulses.last_response();
                        b.now.state.v.axpy(j, dv, 1.0);
                        b.refresh_kinematics();
                    }
                }
                self.stats.kernel_impulses += 1;
            }
        }
    }
}
