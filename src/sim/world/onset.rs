//! Contacts that began within the step: the impulse their push would have given.
//!
//! A contact found at a step's end had no push during the step (the pushes are those of the
//! step's start, ramped by their rates): its spring's energy `U` came from nowhere (a spring
//! touching down mid-step, or a segment of one link sweeping into another's envelope at a
//! grazing angle, where the overlap grows by hundreds of times the motion). Had its push ramped
//! in from zero while the overlap grew at its rate `ḋ`, it would have given the impulse
//! `½ k ḋ t² = U / ḋ` along its wrench, taking `U` out of the motion: that impulse is applied
//! at the step's end through the articulated bodies (equal and opposite between two bodies:
//! momentum is kept). It vanishes as dt² (as U does), so the step converges to what it did
//! without it.
//!
//! It never gives energy: each impulse `J` is a fraction `f = J w / ḋ` of the one that would
//! stop its approach (`w` the mobility along its wrench, from the links as free rigid bodies,
//! an upper bound: joints only add inertia), and where a body's fractions sum past 1 all of its
//! impulses are scaled down to 1. Then, by Cauchy–Schwarz, their joint kinetic energy is at
//! most half the energy they take out. (Capped one by one only, the 70 contacts that reached
//! iCub's leg in one step together threw it: +0.9 J in a 0.5 ms step, measured.)

use super::respond::FreeLink;
use super::*;

/// One contact's onset impulse before the bodies' budgets: its magnitude, its unit wrench (on
/// `b1`'s link `l1`; minus it on `b2`'s link `l2`, if any), and its fraction of the stopping
/// impulse.
#[derive(Clone, Copy, Debug)]
pub(super) struct Onset {
    j: f64,
    wrench: Force,
    fraction: f64,
    b1: usize,
    l1: usize,
    other: Option<(usize, usize)>,
}

impl World {
    /// The onset impulses of the contacts whose spring had none at the step's start (its
    /// cylinder not held by a contact then). Nothing at a detection of the current state
    /// (`dt` 0).
    pub(super) fn onset_impulses(&mut self, dt: f64) {
        self.onsets.clear();
        if dt <= 0.0 {
            return;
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
            // The energy and push point `respond` counts.
            let (x, at, _) = c.compression(b);
            let u = 0.5 * e.stiffness(c.cylinder) * x * x;
            let v_obs = self.obstacles[c.obstacle].path.velocity(self.t);
            let approach = -(point_velocity(b, c.element, &c.point) - v_obs).dot(&c.normal);
            if u <= 0.0 || approach <= 0.0 {
                continue;
            }
            let wrench = Force::new(at.cross(&c.normal), c.normal);
            let w = self.bodies[c.body].scratch.free_links[link].mobility(&wrench.n, &wrench.f);
            self.push_onset(u, approach, w, wrench, (c.body, link), None);
        }
        for k in 0..self.flesh_contacts.len() {
            let fc = self.flesh_contacts[k];
            let ((b1, e1, i), (b2, e2)) = (fc.p, fc.q);
            let (locked, kp) = {
                let el = &self.bodies[b1].model.flesh.elements[e1];
                let locked = self.bodies[b1].saved.locked[el.offset + i];
                (locked, el.stiffness(i))
            };
            if locked {
                continue;
            }
            let u = 0.5 * kp * fc.x_p * fc.depth;
            let rate = self.flesh_overlap_rate(k);
            if u <= 0.0 || rate <= 0.0 {
                continue;
            }
            let (l1, l2) = (self.bodies[b1].link_of(e1), self.bodies[b2].link_of(e2));
            let mobility = |b: &Robot, l: Option<usize>| {
                l.map_or(0.0, |l| {
                    b.scratch.free_links[l].mobility(&fc.moment, &fc.grad)
                })
            };
            let w = mobility(&self.bodies[b1], l1) + mobility(&self.bodies[b2], l2);
            let wrench = Force::new(fc.moment, fc.grad);
            match (l1, l2) {
                (Some(l1), l2) => {
                    self.push_onset(u, rate, w, wrench, (b1, l1), l2.map(|l| (b2, l)))
                }
                (None, Some(l2)) => self.push_onset(u, rate, w, -wrench, (b2, l2), None),
                (None, None) => {}
            }
        }
        if self.onsets.is_empty() {
            return;
        }
        // Each body's budget: its contacts' fractions summed, scaled down to 1.
        for b in &mut self.bodies {
            b.scratch.onset.fill(Force::ZERO);
            b.scratch.onset_budget = 0.0;
        }
        for o in &self.onsets {
            self.bodies[o.b1].scratch.onset_budget += o.fraction;
            if let Some((b2, _)) = o.other {
                if b2 != o.b1 {
                    self.bodies[b2].scratch.onset_budget += o.fraction;
                }
            }
        }
        for k in 0..self.onsets.len() {
            let o = self.onsets[k];
            let mut most = self.bodies[o.b1].scratch.onset_budget;
            if let Some((b2, _)) = o.other {
                most = most.max(self.bodies[b2].scratch.onset_budget);
            }
            let g = o.wrench.scale(o.j / most.max(1.0));
            self.bodies[o.b1].scratch.onset[o.l1] += g;
            if let Some((b2, l2)) = o.other {
                self.bodies[b2].scratch.onset[l2] -= g;
            }
        }
        for b in &mut self.bodies {
            if b.scratch.onset_budget <= 0.0 {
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

    /// A contact's onset impulse `U / ḋ` (at most the stopping one, `ḋ / w`), kept for the
    /// bodies' budgets.
    fn push_onset(
        &mut self,
        u: f64,
        rate: f64,
        w: f64,
        wrench: Force,
        (b1, l1): (usize, usize),
        other: Option<(usize, usize)>,
    ) {
        if w <= 0.0 {
            return;
        }
        let j = (u / rate).min(rate / w);
        self.onsets.push(Onset {
            j,
            wrench,
            fraction: j * w / rate,
            b1,
            l1,
            other,
        });
    }

    /// Every body's links as free rigid bodies at the current state, once per detection with
    /// contacts (the onset impulses and the flesh damping's bound both read them).
    pub(super) fn refresh_free_links(&mut self) {
        if self.contacts.is_empty() && self.flesh_contacts.is_empty() {
            return;
        }
        for b in &mut self.bodies {
            FreeLink::update(b);
        }
    }
}
