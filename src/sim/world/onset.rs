//! Contacts that began within the step: the impulse their push would have given.
//!
//! A contact found at a step's end had no push during the step (the pushes are those of the
//! step's start, ramped by their rates): its spring's energy `U` came from nowhere, the
//! commonest growth the energy check saw once the held pushes ramped (a spring touching down
//! mid-step, or a segment of one link sweeping into another's envelope at a grazing angle,
//! where the overlap grows by hundreds of times the motion). Had its push ramped in from zero
//! while the overlap grew at its rate `ḋ`, it would have given the impulse `½ k ḋ t² = U / ḋ`
//! along its wrench, taking `U` out of the motion: that impulse is applied at the step's end,
//! through the articulated bodies (equal and opposite between two bodies: momentum is kept).
//! It vanishes as dt² (U does), so the step converges to what it did without it; at most it
//! stops the approach of the link as a free rigid body (a bound on the true one: joints only
//! add inertia), so it never turns the approach back.

use super::respond::{FreeLink, COS_MIN};
use super::*;

impl World {
    /// The onset impulses of the contacts whose spring had none at the step's start (its
    /// cylinder not held by a contact then). Nothing at a detection of the current state
    /// (`dt` 0).
    pub(super) fn onset_impulses(&mut self, dt: f64) {
        if dt <= 0.0 {
            return;
        }
        let mut any = false;
        for b in &mut self.bodies {
            b.scratch.onset.fill(Force::ZERO);
            b.scratch.onset_any = false;
        }
        for k in 0..self.contacts.len() {
            let c = self.contacts[k];
            let b = &self.bodies[c.body];
            let e = &b.model.flesh.elements[c.element];
            if b.saved.locked[e.offset + c.cylinder] {
                continue;
            }
            let Some(link) = b.link_of(c.element) else {
                continue;
            };
            let axis = link_pose(b, c.element).rot * e.axes[c.cylinder];
            let cos = -axis.dot(&c.normal);
            // The energy and push point `respond` counts (see there).
            let (x, at) = if cos >= COS_MIN {
                (c.depth, c.point)
            } else {
                (c.depth * cos.max(0.0) / COS_MIN, c.point + axis * c.depth)
            };
            let u = 0.5 * e.spring.stiffness * x * x;
            let v_obs = self.obstacles[c.obstacle].path.velocity(self.t);
            let approach = -(point_velocity(b, c.element, &c.point) - v_obs).dot(&c.normal);
            if u <= 0.0 || approach <= 0.0 {
                continue;
            }
            let (moment, force) = (at.cross(&c.normal), c.normal);
            if !any {
                any = true;
                self.refresh_free_links();
            }
            let b = &mut self.bodies[c.body];
            let w = b.scratch.free_links[link].mobility(&moment, &force);
            let j = (u / approach).min(if w > 0.0 { approach / w } else { 0.0 });
            b.scratch.onset[link] += Force::new(moment, force).scale(j);
            b.scratch.onset_any = true;
        }
        for k in 0..self.flesh_contacts.len() {
            let fc = self.flesh_contacts[k];
            let ((b1, e1, i), (b2, e2)) = (fc.p, fc.q);
            let (locked, kp) = {
                let el = &self.bodies[b1].model.flesh.elements[e1];
                (
                    self.bodies[b1].saved.locked[el.offset + i],
                    el.spring.stiffness,
                )
            };
            if locked {
                continue;
            }
            let u = 0.5 * kp * fc.x_p * fc.depth;
            let rate = self.flesh_overlap_rate(k);
            if u <= 0.0 || rate <= 0.0 {
                continue;
            }
            if !any {
                any = true;
                self.refresh_free_links();
            }
            let (l1, l2) = (self.bodies[b1].link_of(e1), self.bodies[b2].link_of(e2));
            let mobility = |b: &Robot, l: Option<usize>| {
                l.map_or(0.0, |l| {
                    b.scratch.free_links[l].mobility(&fc.moment, &fc.grad)
                })
            };
            let w = mobility(&self.bodies[b1], l1) + mobility(&self.bodies[b2], l2);
            let j = (u / rate).min(if w > 0.0 { rate / w } else { 0.0 });
            let g = Force::new(fc.moment, fc.grad).scale(j);
            for (bi, l, s) in [(b1, l1, 1.0), (b2, l2, -1.0)] {
                if let Some(l) = l {
                    let b = &mut self.bodies[bi];
                    b.scratch.onset[l] += g.scale(s);
                    b.scratch.onset_any = true;
                }
            }
        }
        if !any {
            return;
        }
        for b in &mut self.bodies {
            if !b.scratch.onset_any {
                continue;
            }
            let sc = &mut b.scratch;
            let dv = sc
                .impulses
                .wrench_response(&b.model, &b.now.state.q, &sc.onset);
            b.now.state.v += dv;
            b.refresh_kinematics();
            self.stats.onset_impulses += 1;
        }
    }

    /// Every body's links as free rigid bodies at the current state.
    pub(super) fn refresh_free_links(&mut self) {
        for b in &mut self.bodies {
            FreeLink::update(b);
        }
    }
}
