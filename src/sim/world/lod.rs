//! Level of detail: sleeping flesh (the free update, stage 2) and the automatic resolution
//! per link.

use super::*;

/// A free element whose every cylinder is this close to rest (m, and m/s) sleeps: a nanometre
/// is far below anything the outputs show or the contacts feel (k × 1e-9 m).
pub(super) const SLEEP_LENGTH: f64 = 1e-9;
pub(super) const SLEEP_RATE: f64 = 1e-6;
/// Steps in a row with nothing near before a link's fine flesh gives way to its coarse one.
pub(super) const COARSEN_STEPS: u32 = 50;

impl World {
    /// Automatic resolution, between steps: a link's coarse flesh gives way to its fine one
    /// when something comes near (its box, grown by ten steps of its last step's travel and
    /// 5 mm, meets an obstacle or another element that may touch it); the fine flesh gives way
    /// to the coarse after `COARSEN_STEPS` steps in a row with nothing near. The state is
    /// carried over ([`Element::resample_from`]) and the contacts found again at the new
    /// resolution, so that the next step's energy check starts from them.
    pub(super) fn refine(&mut self) {
        let mut switched = false;
        for k in 0..self.leaves.len() {
            let (bi, ei) = self.leaves[k];
            let b = &self.bodies[bi];
            let variant = b.model.flesh.elements[ei].variant;
            if variant == Variant::Only || !b.active[ei] {
                continue;
            }
            let near = self.near(k);
            let b = &mut self.bodies[bi];
            match variant {
                Variant::Coarse(f) if near => {
                    b.switch_resolution(ei, f);
                    self.stats.refinements += 1;
                    switched = true;
                }
                Variant::Fine(c) => {
                    b.far[ei] = if near { 0 } else { b.far[ei] + 1 };
                    if b.far[ei] >= COARSEN_STEPS {
                        b.switch_resolution(ei, c);
                        self.stats.coarsenings += 1;
                        switched = true;
                    }
                }
                _ => {}
            }
        }
        if switched {
            self.detect(0.0);
        }
    }

    /// Whether anything may reach leaf `k` soon (see [`Self::refine`]).
    pub(super) fn near(&self, k: usize) -> bool {
        let (bi, ei) = self.leaves[k];
        let b = &self.bodies[bi];
        let margin = 10.0 * b.travel(ei) + 5e-3;
        let grown = Aabb {
            min: self.boxes[k].min.add_scalar(-margin),
            max: self.boxes[k].max.add_scalar(margin),
        };
        let fixed_pair =
            |o: usize| self.options.lod && self.welded[k] && !self.obstacles[o].path.moves();
        let obstacle = self.obstacles.iter().enumerate().any(|(o, ob)| {
            let ob = &ob.solid;
            !fixed_pair(o)
                && match ob.aabb {
                    Some(bx) => bx.intersects(&grown),
                    None => !ob.box_clear_of_plane(&grown),
                }
        });
        obstacle
            || (0..self.leaves.len()).any(|j| {
                j != k
                    && self.boxes[j].intersects(&grown)
                    && !(self.welded[k] && self.welded[j])
                    && self.may_touch(self.leaves[k], self.leaves[j])
            })
    }

    /// Turns the level of detail on or off between steps. Off: every link with an automatic
    /// resolution uses its fine flesh, nothing sleeps, every pair is tested.
    pub fn set_level_of_detail(&mut self, on: bool) {
        self.options.lod = on;
        if !on {
            for b in &mut self.bodies {
                for ei in 0..b.model.flesh.elements.len() {
                    if let Variant::Coarse(f) = b.model.flesh.elements[ei].variant {
                        if b.active[ei] {
                            b.switch_resolution(ei, f);
                        }
                    }
                }
            }
        }
        self.detect(0.0);
    }

    /// Step 2: the free motion of every cylinder over the step. With the level of detail on,
    /// a cylinder not in contact at the last detection that is within `SLEEP_LENGTH` of rest
    /// (rate within `SLEEP_RATE`) is put at rest exactly and sleeps: skipped here (at rest
    /// with no force it would stay exactly there) until a contact or its propagation moves it.
    /// An element with no contact and all its cylinders asleep is skipped whole.
    pub fn free_update(&mut self, dt: f64) {
        let lod = self.options.lod;
        for b in &mut self.bodies {
            if !self.options.skin_shape {
                // No skin shown: the springs' lengths are only what their contacts set.
                b.now.locked.fill(false);
                b.now.touched.fill(false);
                b.now.in_contact = false;
                continue;
            }
            if !lod {
                b.now.awake.copy_from_slice(&b.active);
            }
            let mut cylinders = 0;
            for (k, e) in b.model.flesh.elements.iter().enumerate() {
                let r = e.offset..e.offset + e.cylinders();
                b.scratch.resting[k] = false;
                if b.active[k] {
                    cylinders += e.cylinders() as u64;
                }
                if lod && b.now.awake[k] {
                    let len = &mut b.now.state.flesh.length[r.clone()];
                    let rate = &mut b.now.state.flesh.rate[r.clone()];
                    let locked = &b.now.locked[r.clone()];
                    let mut still = 0;
                    for (((l, v), l0), in_contact) in
                        len.iter_mut().zip(rate.iter_mut()).zip(&e.rest).zip(locked)
                    {
                        if !in_contact && (*l - l0).abs() < SLEEP_LENGTH && v.abs() < SLEEP_RATE {
                            *l = *l0;
                            *v = 0.0;
                            still += 1;
                        }
                    }
                    if still == e.cylinders() && !b.now.touched[k] {
                        b.now.awake[k] = false;
                    } else {
                        b.scratch.resting[k] = still > 0;
                    }
                }
                if b.now.awake[k] {
                    b.now.prev_len[r.clone()].copy_from_slice(&b.now.state.flesh.length[r]);
                } else {
                    b.now.prev_len[r].copy_from_slice(&e.rest);
                }
            }
            if dt > 0.0 {
                let n = b.active.iter().filter(|a| **a).count() as u64;
                let awake = b.now.awake.iter().filter(|a| **a).count() as u64;
                self.stats.element_updates += awake;
                self.stats.element_updates_asleep += n - awake;
                let updated = b.free.advance_some(
                    &b.model.flesh,
                    &mut b.now.state.flesh,
                    &[],
                    dt,
                    &b.now.awake,
                    &b.scratch.resting,
                );
                self.stats.cylinder_updates += updated;
                self.stats.cylinder_updates_asleep += cylinders.saturating_sub(updated);
            }
            b.now.locked.fill(false);
            b.now.touched.fill(false);
            b.now.in_contact = false;
        }
    }

    /// Elements with a contact this detection wake (and are marked touched).
    pub fn wake_touched(&mut self) {
        for c in &self.contacts {
            let b = &mut self.bodies[c.body];
            b.now.awake[c.element] = true;
            b.now.touched[c.element] = true;
        }
        for c in &self.flesh_contacts {
            for (bi, ei) in [(c.p.0, c.p.1), c.q] {
                self.bodies[bi].now.awake[ei] = true;
                self.bodies[bi].now.touched[ei] = true;
            }
        }
    }
}

impl Robot {
    /// Element `from` gives way to `to` (the other resolution of its link), which takes its
    /// state.
    pub(super) fn switch_resolution(&mut self, from: usize, to: usize) {
        let els = &self.model.flesh.elements;
        let (a, z) = (&els[from], &els[to]);
        let (ra, rz) = (
            a.offset..a.offset + a.cylinders(),
            z.offset..z.offset + z.cylinders(),
        );
        let fl = &mut self.now.state.flesh;
        // The two ranges do not overlap: split the arrays between them to borrow both (no
        // copy, no allocation).
        let cut = ra.start.max(rz.start);
        let (lo_len, hi_len) = fl.length.split_at_mut(cut);
        let (lo_rate, hi_rate) = fl.rate.split_at_mut(cut);
        let up = |r: &std::ops::Range<usize>| r.start - cut..r.end - cut;
        if ra.start < rz.start {
            let (sl, sr) = (&lo_len[ra.clone()], &lo_rate[ra.clone()]);
            z.resample_from(a, sl, sr, &mut hi_len[up(&rz)], &mut hi_rate[up(&rz)]);
        } else {
            let (sl, sr) = (&hi_len[up(&ra)], &hi_rate[up(&ra)]);
            z.resample_from(a, sl, sr, &mut lo_len[rz.clone()], &mut lo_rate[rz.clone()]);
        }
        fl.length[ra.clone()].copy_from_slice(&a.rest);
        fl.rate[ra.clone()].fill(0.0);
        self.now.prev_len[rz.clone()].copy_from_slice(&fl.length[rz]);
        self.now.prev_len[ra].copy_from_slice(&a.rest);
        self.active[from] = false;
        self.active[to] = true;
        self.now.awake[from] = false;
        self.now.awake[to] = true;
        self.now.touched[to] = self.now.touched[from];
        self.now.touched[from] = false;
        self.far[to] = 0;
    }
}
