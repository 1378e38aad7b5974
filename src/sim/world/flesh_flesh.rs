//! Stage 4: flesh against flesh, between bodies and between the links of one.

use super::*;

use super::narrow::{both_parts, narrow_job, NarrowScratch, PARALLEL_JOBS};

impl World {
    /// Whether two elements may touch (elements of one rigid body never; links joined by a
    /// joint as the body's `self_collision` says).
    pub(super) fn may_touch(&self, (b1, e1): (usize, usize), (b2, e2): (usize, usize)) -> bool {
        if b1 != b2 {
            return true;
        }
        let body = &self.bodies[b1];
        let m = &body.model;
        let (f1, f2) = (m.flesh.elements[e1].frame, m.flesh.elements[e2].frame);
        e1 != e2 && body.self_collision.allows(m, f1, f2) && !m.flesh.ignores(f1, f2)
    }

    /// Step 4: a sample point P of one element whose spring crosses another element's envelope
    /// (at I, in facet ABC) meets it by relative stiffness: with `k = kP / (kP + α kA + β kB + γ
    /// kC)`, P goes to `Mc = k P + (1 - k) I` and A, B, C move along their axes, in proportion
    /// to their compliance, until Mc lies in ABC; then both propagate. A spring deformed this
    /// step is not deformed again.
    ///
    /// The test is made between rest shapes (P at its rest length, the other envelope at rest),
    /// so that the contact force is a function of where the two links are. Testing against the
    /// deformed envelopes fed each step's compression back into the next one and gained energy
    /// (+46 % over one collision of two blocks, not shrinking with the step; measured).
    ///
    /// Passive by construction, up to the integration error: the overlap `d` is the length of
    /// P's segment inside the other envelope (continuous as the links move), P's share of it is
    /// the same over the whole envelope, and the push is the gradient of ½ k d² (see
    /// [`FleshContact::grad`]). Measured on a pile of three damped blocks with the adaptive
    /// step off: every one-step rise below 1e-4 relative, 3.9e-4 J in all over the run (it was
    /// 1.6e-2 and 1.3 J with the adaptive step on, before these three changes).
    pub fn flesh_vs_flesh(&mut self) {
        self.flesh_contacts.clear();
        self.narrow_jobs.clear();
        let n = self.leaves.len();
        for k in 0..self.broad.pairs.len() {
            let (a, b) = self.broad.pairs[k];
            let (a, b) = (a as usize, b as usize);
            if b >= n {
                continue;
            }
            let (la, lb) = (self.leaves[a], self.leaves[b]);
            if (self.options.lod && self.welded[a] && self.welded[b]) || !self.may_touch(la, lb) {
                continue;
            }
            self.narrow_jobs.push((la.0, la.1, lb.0, lb.1));
            self.narrow_jobs.push((lb.0, lb.1, la.0, la.1));
        }
        // The tests of P's rest segments against the other rest envelopes, and the contacts
        // made of them, depend on the links' poses and velocities only (not on what earlier
        // contacts deformed): they are made first, in two fixed parts (on two threads when
        // there are enough pairs), and the deforms are then applied in the pairs' order. The
        // same bits on one thread or two. A pair goes to the part of P's element
        // (`narrow_home`), which keeps its springs' facets across steps. (The tests were most
        // of a pile of bricks' step: perf.)
        let two = self.helper_for(self.narrow_jobs.len(), PARALLEL_JOBS);
        let (bodies, jobs, home) = (&self.bodies, &self.narrow_jobs, &self.narrow_home);
        let parts = &mut self.narrow;
        let run = |part: usize, s: &mut NarrowScratch| {
            s.hits.clear();
            for (j, &job) in jobs.iter().enumerate() {
                let (p, base) = home[job.0][job.1];
                if p as usize == part {
                    narrow_job(bodies, j as u32, job, base as usize, s);
                }
            }
        };
        let helper = both_parts(self.helper.as_ref().filter(|_| two), parts, run);
        self.count_apart(Stage::FleshVsFlesh, helper);
        for s in &mut self.narrow {
            self.stats.facets_kept += std::mem::take(&mut s.kept_used);
            self.stats.facets_gathered += std::mem::take(&mut s.gathered);
        }
        let mut at = [0usize; 2];
        for j in 0..self.narrow_jobs.len() {
            let (b1, e1, ..) = self.narrow_jobs[j];
            let part = self.narrow_home[b1][e1].0 as usize;
            let from = at[part];
            let hits = &self.narrow[part].hits;
            let mut to = from;
            while to < hits.len() && hits[to].job as usize == j {
                to += 1;
            }
            at[part] = to;
            if to > from {
                let job = self.narrow_jobs[j];
                self.element_pair(job, part, from..to);
            }
        }
    }

    /// The contacts of element `e1` of body `b1` with element `e2` of body `b2`, from the hits
    /// `range` of part `part`'s narrow phase: P's spring and the facet's corners deformed as
    /// each hit says, in order, each unless already deformed this step (the paper's rule); the
    /// contact as found (its force comes from the hit's geometry either way, so that it is a
    /// function of where the links are, not of the order contacts were found in).
    fn element_pair(
        &mut self,
        (b1, e1, b2, e2): (usize, usize, usize, usize),
        part: usize,
        range: std::ops::Range<usize>,
    ) {
        let shape = self.options.skin_shape;
        for h in range {
            let hit = self.narrow[part].hits[h];
            let i = hit.contact.p.2;
            {
                let b = &mut self.bodies[b1];
                let el = &b.model.flesh.elements[e1];
                if !b.now.locked[el.offset + i] {
                    b.now
                        .deform(el, (i, hit.len, hit.rate), shape, &mut b.scratch.propagate);
                }
            }
            // Then each corner, in proportion to its compliance (computed with the hit).
            let body = &mut self.bodies[b2];
            let el = &body.model.flesh.elements[e2];
            for (cj, len, rate) in hit.corners.into_iter().flatten() {
                let cj = cj as usize;
                if !body.now.locked[el.offset + cj] {
                    body.now
                        .deform(el, (cj, len, rate), shape, &mut body.scratch.propagate);
                }
            }
            self.bodies[b1].now.in_contact = true;
            self.bodies[b2].now.in_contact = true;
            self.flesh_contacts.push(hit.contact);
        }
    }
}

impl BodyState {
    /// Cylinder `i` of element `el` put at length `len`, moving at `rate`, and locked for this
    /// step; its change since the previous step propagates through the element's zone (when
    /// the skin's shape is followed, `shape`).
    pub(super) fn deform(
        &mut self,
        el: &crate::flesh::Element,
        (i, len, rate): (usize, f64, f64),
        shape: bool,
        work: &mut Vec<f64>,
    ) {
        let g = el.offset + i;
        self.state.flesh.length[g] = len;
        self.state.flesh.rate[g] = rate;
        self.locked[g] = true;
        if !shape {
            return;
        }
        let r = el.offset..el.offset + el.cylinders();
        let since = len - self.prev_len[g];
        el.propagate(
            i,
            since,
            &mut self.state.flesh.length[r.clone()],
            &self.locked[r],
            work,
        );
    }
}
