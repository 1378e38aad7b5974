//! Stage 4: flesh against flesh, between bodies and between the links of one.

use super::*;

use super::narrow::{narrow_job, NarrowScratch, SpringHit, PARALLEL_JOBS};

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
        // The tests of P's rest segments against the other rest envelopes depend on the links'
        // poses only (not on what earlier contacts deformed): they are made first, in two
        // fixed parts (on two threads when there are enough pairs), and the contacts are then
        // made from them in the pairs' order. The same bits on one thread or two. A pair goes
        // to the part of P's element (`narrow_home`), which keeps its springs' facets across
        // steps. (The tests were most of a pile of bricks' step: perf.)
        let (bodies, jobs, home) = (&self.bodies, &self.narrow_jobs, &self.narrow_home);
        let [s0, s1] = &mut self.narrow;
        let run = |part: usize, s: &mut NarrowScratch| {
            s.hits.clear();
            for (j, &job) in jobs.iter().enumerate() {
                let (p, base) = home[job.0][job.1];
                if p as usize == part {
                    narrow_job(bodies, j as u32, job, base as usize, s);
                }
            }
        };
        if self.options.threads > 1 && jobs.len() >= PARALLEL_JOBS {
            // Both parts run on rayon's threads while this one waits: their CPU time is
            // counted apart (and in the stage's timer), so that CPU figures stay whole.
            let timed = |part: usize, s: &mut NarrowScratch| {
                let t0 = super::thread_cpu_ns();
                run(part, s);
                super::thread_cpu_ns().saturating_sub(t0)
            };
            let (d0, d1) = rayon::join(|| timed(0, s0), || timed(1, s1));
            self.stats.helper_cpu_ns += d0 + d1;
            if let Some(t) = self.timers.as_mut() {
                t.ns[Stage::FleshVsFlesh as usize] += d0 + d1;
            }
        } else {
            run(0, s0);
            run(1, s1);
        }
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
    /// `range` of part `part`'s narrow phase.
    fn element_pair(
        &mut self,
        (b1, e1, b2, e2): (usize, usize, usize, usize),
        part: usize,
        range: std::ops::Range<usize>,
    ) {
        let (w1, w2) = (
            link_pose(&self.bodies[b1], e1),
            link_pose(&self.bodies[b2], e2),
        );
        let n2c = self.bodies[b2].model.flesh.elements[e2].cylinders();
        // The same for every hit of the pair: P's anchor (world) and its speed, and the speed
        // of the corners' anchor.
        let anchor = w1.transform_point(&self.bodies[b1].model.flesh.elements[e1].anchor);
        let v_anchor1 = point_velocity(&self.bodies[b1], e1, &anchor);
        let anchor2 = w2.transform_point(&self.bodies[b2].model.flesh.elements[e2].anchor);
        let v_anchor2 = point_velocity(&self.bodies[b2], e2, &anchor2);
        for h in range {
            let SpringHit {
                i,
                f,
                bary,
                tri,
                grad,
                moment,
                wholly,
                entry,
                ..
            } = self.narrow[part].hits[h];
            let i = i as usize;
            let (p_l, locked, rest) = {
                let el = &self.bodies[b1].model.flesh.elements[e1];
                (
                    el.point(i, el.rest[i]),
                    self.bodies[b1].now.locked[el.offset + i],
                    el.rest[i],
                )
            };
            let p = w1.transform_point(&p_l);
            let corners: [Option<usize>; 3] =
                tri.map(|v| ((v as usize) < n2c).then_some(v as usize));
            // The overlap splits between the two flesh layers by their moduli (a material in
            // series with a material; else by their mean cylinders' stiffness): the same share
            // over the whole envelope, so that the push is the gradient of the energy counted.
            // (With the corners' own stiffnesses the share moved across each facet and the pair
            // gained energy: 71 rollbacks in two blocks' collision instead of none, measured.
            // With rigid end points it jumped where a segment moved from a side facet to an end
            // fan: +0.14 J in one step of a pile of blocks.)
            let el2 = &self.bodies[b2].model.flesh.elements[e2];
            let k2 = corners.map(|c| c.map_or(el2.spring.stiffness, |c| el2.stiffness(c)));
            let k = {
                let el1 = &self.bodies[b1].model.flesh.elements[e1];
                match (el1.modulus, el2.modulus) {
                    (Some(m1), Some(m2)) => m1 / (m1 + m2),
                    // Flesh set per cylinder (all alike) on either side: by the mean cylinders
                    // (summed over the facet's corners as the paper's α kA + β kB + γ kC).
                    _ => {
                        let k1 = el1.spring.stiffness;
                        k1 / (k1 + (0..3).map(|j| bary[j] * el2.spring.stiffness).sum::<f64>())
                    }
                }
            };
            // P moves to Mc along its own spring.
            let frac_mc = k + (1.0 - k) * f;
            let new_len = frac_mc * rest;
            let mc = anchor + (p - anchor) * frac_mc;
            // Held against the other surface, each spring's end moves with that surface: the
            // cylinder's own speed is absorbed (an inelastic contact of its mass).
            let axis_p = (p - anchor) / rest.max(1e-300);
            let rate_p = (point_velocity(&self.bodies[b2], e2, &mc) - v_anchor1).dot(&axis_p);
            // The shapes follow the paper's rule (a spring deformed this step is not deformed
            // again); the force comes from this contact's geometry either way, so that it is a
            // function of where the links are, not of the order contacts were found in.
            if !locked {
                let b = &mut self.bodies[b1];
                let el = &b.model.flesh.elements[e1];
                b.now
                    .deform(el, i, new_len, rate_p, &mut b.scratch.propagate);
            }
            // The facet's unit normal, turned towards P's body (its sign does not matter to
            // the corners' move below: `need` and `denom` both change sign with it).
            let normal = {
                let rest_v = &self.bodies[b2].shape.rest_vertices[e2];
                let [a, b, c] = tri.map(|v| w2.transform_point(&rest_v[v as usize]));
                let n = (b - a)
                    .cross(&(c - a))
                    .try_normalize(1e-300)
                    .unwrap_or(-axis_p);
                if n.dot(&axis_p) > 0.0 {
                    -n
                } else {
                    n
                }
            };
            // A, B, C move along their axes so that the facet passes through Mc (not for a
            // segment wholly inside: its facet is only where it would leave).
            let i_pt = anchor + (p - anchor) * f;
            if !wholly {
                let v_mc = point_velocity(&self.bodies[b1], e1, &mc);
                let corners_at = Corners {
                    pose: &w2,
                    relative: v_mc - v_anchor2,
                    which: &corners,
                    bary: &bary,
                    k: k2,
                };
                self.move_corners((b2, e2), &corners_at, &mc, &i_pt, &normal);
            }
            self.bodies[b1].now.in_contact = true;
            self.bodies[b2].now.in_contact = true;
            self.flesh_contacts.push(FleshContact {
                p: (b1, e1, i),
                q: (b2, e2),
                point: mc,
                force: Vec3::zeros(),
                depth: (1.0 - f) * rest,
                x_p: rest - new_len,
                normal,
                grad,
                moment,
                entry,
            });
        }
    }

    /// The facet's sample corners A, B, C (element `e2` of body `b2`; `None` for its end
    /// points, which have no spring) move along their axes, in proportion to their compliance,
    /// so that the facet passes through Mc (P's point; `i_pt`, where P's spring crossed the
    /// facet); each then propagates. A spring deformed this step is not deformed again.
    fn move_corners(
        &mut self,
        (b2, e2): (usize, usize),
        at: &Corners,
        mc: &Vec3,
        i_pt: &Vec3,
        normal: &Vec3,
    ) {
        let (mc, w, corners, bary, k2) = (*mc, at.pose, at.which, at.bary, at.k);
        let mut rates = [0.0; 3];
        let el = &self.bodies[b2].model.flesh.elements[e2];
        for j in 0..3 {
            if let Some(cj) = corners[j] {
                rates[j] = at.relative.dot(&(w.rot * el.axes[cj]));
            }
        }
        let body = &mut self.bodies[b2];
        let el = &body.model.flesh.elements[e2];
        let need = normal.dot(&(mc - i_pt));
        let mut denom = 0.0;
        for j in 0..3 {
            if let Some(cj) = corners[j] {
                let u = w.rot * el.axes[cj];
                denom += bary[j] * bary[j] * normal.dot(&u) / k2[j];
            }
        }
        if denom.abs() > 1e-300 {
            let s = need / denom;
            for j in 0..3 {
                if let Some(cj) = corners[j] {
                    let g = el.offset + cj;
                    if body.now.locked[g] {
                        continue;
                    }
                    let d = s * bary[j] / k2[j];
                    let new = (el.rest[cj] + d).max(0.0);
                    body.now
                        .deform(el, cj, new, rates[j], &mut body.scratch.propagate);
                }
            }
        }
    }
}

/// A facet's corners as [`World::move_corners`] moves them: their link's pose, Mc's speed
/// against their anchor, which are sample cylinders (`None`: an end point), Mc's barycentric
/// coordinates and the corners' stiffnesses.
struct Corners<'a> {
    pose: &'a Pose,
    relative: Vec3,
    which: &'a [Option<usize>; 3],
    bary: &'a [f64; 3],
    k: [f64; 3],
}

impl BodyState {
    /// Cylinder `i` of element `el` put at length `len`, moving at `rate`, and locked for this
    /// step; its change since the previous step propagates through the element's zone.
    pub(super) fn deform(
        &mut self,
        el: &crate::flesh::Element,
        i: usize,
        len: f64,
        rate: f64,
        work: &mut Vec<f64>,
    ) {
        let g = el.offset + i;
        self.state.flesh.length[g] = len;
        self.state.flesh.rate[g] = rate;
        self.locked[g] = true;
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
