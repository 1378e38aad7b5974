//! The adaptive step's rule: what a step saves and a rollback restores, the energy check, and
//! the motion bound against tunnelling.

use super::*;

/// `dst = src` for two states of one model, without allocating.
pub(super) fn copy_state(dst: &mut State, src: &State) {
    dst.q.copy_from(&src.q);
    dst.v.copy_from(&src.v);
    dst.t = src.t;
    dst.flesh.length.copy_from_slice(&src.flesh.length);
    dst.flesh.rate.copy_from_slice(&src.flesh.rate);
}

pub(super) fn copy_inputs(dst: &mut Inputs, src: &Inputs) {
    dst.tau.copy_from(&src.tau);
    dst.f_ext.copy_from_slice(&src.f_ext);
    dst.f_ext_world.copy_from_slice(&src.f_ext_world);
    dst.f_ext_world_rate.copy_from_slice(&src.f_ext_world_rate);
}

/// What the energy check found over a step: by how much the energy grew beyond what it may
/// (> 0: too much), and what it may (J).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Excess {
    pub excess: f64,
    pub allowed: f64,
    /// The energy the step produced beyond the work done (J; 0 with nothing in contact).
    pub growth: f64,
}

impl Excess {
    /// No body was in contact: nothing to check.
    pub const NONE: Excess = Excess {
        excess: f64::NEG_INFINITY,
        allowed: 0.0,
        growth: 0.0,
    };

    /// The growth in units of what is allowed (≤ 1: accepted; negative when damping took out
    /// more than the step's error put in; −∞ with nothing in contact).
    pub fn ratio(&self) -> f64 {
        if self.allowed > 0.0 {
            (self.excess + self.allowed) / self.allowed
        } else if self.excess > 0.0 {
            f64::INFINITY
        } else {
            f64::NEG_INFINITY
        }
    }
}

impl World {
    /// By how much the energy of the bodies in contact (at either end of the step) grew beyond
    /// the work done on them (joint torques, external forces, moving obstacles) plus the
    /// tolerance (> 0: too much).
    pub(super) fn energy_excess(&self, dt: f64) -> Excess {
        let (mut before, mut after, mut scale, mut work) = (0.0, 0.0, 1e-12, 0.0);
        let mut any = false;
        for b in &self.bodies {
            if !(b.now.in_contact || b.saved.in_contact) {
                continue;
            }
            any = true;
            let gc = b.stepper.control.gravity_compensation;
            before += b.saved.energy.checked(gc);
            after += b.now.energy.checked(gc);
            scale += b.saved.energy.kinetic
                + b.saved.energy.contact
                + b.now.energy.kinetic
                + b.now.energy.contact;
            // Commanded torques held over the step: their work is τ·Δq on every 1-DOF joint;
            // the hold's dampers take energy out.
            for j in &b.model.bodies {
                if j.joint_type != JointType::Floating {
                    work += b.saved.inputs.tau[j.idx_v]
                        * (b.now.state.q[j.idx_q] - b.saved.state.q[j.idx_q]);
                }
            }
            let (s0, s1) = (&b.saved.state, &b.now.state);
            work += b.stepper.control.damper_work(
                &b.model,
                s0.q.as_slice(),
                s0.v.as_slice(),
                s1.q.as_slice(),
                s1.v.as_slice(),
            );
            for f in &b.forces {
                if let Some((x0, pose0)) = f.at_step_start {
                    let pose1 = frame_pose(b, f.frame);
                    work += f.force.dot(&(pose1.transform_point(&f.point) - x0));
                    // The small rotation over the step, pose0 → pose1.
                    let dr = pose1.rot * pose0.rot.transpose();
                    let angle = nalgebra::Rotation3::from_matrix_unchecked(dr).scaled_axis();
                    work += f.torque.dot(&angle);
                }
            }
        }
        if !any {
            return Excess::NONE;
        }
        work += 0.5 * (self.saved_obstacle_power + self.obstacle_power) * dt + self.lift_work;
        // A step may make up to the band above the lowest the produced energy has been (the
        // band is refilled by what damping and friction take out), and `energy_tolerance`
        // beyond it. At rest the contacts' integration error is a growth of 1e-4 J a step at
        // 1 ms in a pile of bricks (0.34 J of kinetic and contact energy, so 3.4e-7 J
        // allowed) that only steps of 0.5 ms and less kept under, that the flesh's damping
        // took out again, and for which the pile took 345 rollbacks to end 0.2 mJ above where
        // fixed 1 ms steps end (measured).
        let growth = after - before - work;
        let allowed = (self.options.energy_tolerance * scale)
            .max(self.drift_min + self.options.energy_band * scale - self.drift);
        let excess = growth - allowed;
        if excess > 0.0 && log::log_enabled!(log::Level::Debug) {
            // Shown by the binary with SOFT_SKIN_DEBUG set, with the parts' changes (kinetic,
            // potential, contact, hold and limit springs) over the bodies in contact.
            let mut parts = [0.0; 4];
            for b in self
                .bodies
                .iter()
                .filter(|b| b.now.in_contact || b.saved.in_contact)
            {
                let (e0, e1) = (&b.saved.energy, &b.now.energy);
                parts[0] += e1.kinetic - e0.kinetic;
                parts[1] += e1.potential - e0.potential;
                parts[2] += e1.contact - e0.contact;
                parts[3] += e1.hold - e0.hold;
            }
            log::debug!(
                "t={:.6} (from {:.6}) dt={dt:.3e} before={before:.9e} after={after:.9e} work={work:.3e} scale={scale:.3e} contacts={} dK={:.3e} dV={:.3e} dU={:.3e} dHold={:.3e}",
                self.t,
                self.saved_t,
                self.contacts.len() + self.flesh_contacts.len(),
                parts[0],
                parts[1],
                parts[2],
                parts[3],
            );
            self.log_contact_pairs();
        }
        Excess {
            excess,
            allowed,
            growth,
        }
    }

    /// With a rejected step's debug line: the three pairs (P's link → the link or obstacle it
    /// entered) whose contacts' elastic energy changed most over the step, with their counts
    /// and deepest overlaps at its start and end, so that a burst of small steps names the
    /// links that make it. The energy is ½ k d² by each contact's own depth (a flesh pair's,
    /// P's share of its stiffness; an obstacle's before its grazing floor). Debug only: it
    /// allocates.
    fn log_contact_pairs(&self) {
        // Keyed by (P's body, element, the other body or `None` for an obstacle, its element
        // or obstacle); index 0 is the step's start, 1 its end.
        #[derive(Default)]
        struct Ends {
            energy: [f64; 2],
            count: [usize; 2],
            deepest: [f64; 2],
        }
        impl Ends {
            fn add(&mut self, end: usize, energy: f64, depth: f64) {
                self.energy[end] += energy;
                self.count[end] += 1;
                self.deepest[end] = self.deepest[end].max(depth);
            }
            fn change(&self) -> f64 {
                self.energy[1] - self.energy[0]
            }
        }
        let mut pairs: std::collections::BTreeMap<(usize, usize, Option<usize>, usize), Ends> =
            Default::default();
        for (end, list) in [(0, &self.saved_contacts), (1, &self.contacts)] {
            for c in list.iter() {
                let k = self.bodies[c.body].model.flesh.elements[c.element].stiffness(c.cylinder);
                pairs
                    .entry((c.body, c.element, None, c.obstacle))
                    .or_default()
                    .add(end, 0.5 * k * c.depth * c.depth, c.depth);
            }
        }
        for (end, list) in [(0, &self.saved_flesh_contacts), (1, &self.flesh_contacts)] {
            for fc in list.iter() {
                let (b1, e1, i) = fc.p;
                let k = self.bodies[b1].model.flesh.elements[e1].stiffness(i);
                pairs
                    .entry((b1, e1, Some(fc.q.0), fc.q.1))
                    .or_default()
                    .add(end, fc.elastic_energy(k), fc.depth);
            }
        }
        let name = |b: usize, e: usize| {
            let m = &self.bodies[b].model;
            format!(
                "{}/{}",
                self.bodies[b].name, m.frames[m.flesh.elements[e].frame].name
            )
        };
        let mut by_change: Vec<_> = pairs.into_iter().collect();
        by_change.sort_by(|x, y| y.1.change().abs().total_cmp(&x.1.change().abs()));
        for ((b, e, other, oe), r) in by_change.into_iter().take(3) {
            let other = match other {
                Some(ob) => name(ob, oe),
                None => format!("obstacle {}", self.obstacles[oe].name),
            };
            log::debug!(
                "  {} -> {other}: dU={:.3e} J ({:.3e} -> {:.3e}), {} -> {} contacts, deepest {:.2} -> {:.2} mm",
                name(b, e),
                r.change(),
                r.energy[0],
                r.energy[1],
                r.count[0],
                r.count[1],
                r.deepest[0] * 1e3,
                r.deepest[1] * 1e3
            );
        }
    }

    /// Whether an element moved, over the step just taken, by more than half its thinnest
    /// flesh (rest length above the kernel) while near an obstacle or another body: its
    /// box, grown by that motion, meets one. The motion bound: the link origin's travel plus
    /// the rotation angle times the element's reach.
    pub(super) fn may_tunnel(&self) -> bool {
        let n = self.leaves.len();
        for (k, &(bi, ei)) in self.leaves.iter().enumerate() {
            let b = &self.bodies[bi];
            if !b.active[ei] {
                continue;
            }
            let (moved, turned) = b.motion(ei);
            let travel = moved.norm() + turned;
            let flesh = b.shape.shortest[ei] * (1.0 - self.options.kernel);
            // In contact (at either end of the step) the flesh may be pressed most of the way to
            // the kernel already: against what is thin (a bounded obstacle, another body) a
            // quarter of it is what the bound leaves. (With the whole of it, a ball at 100 m/s
            // crushed its flesh over a few steps and its kernel then went through a 1 mm wall in
            // one, at the steps issue 15's growth on evidence takes: `stability --panel
            // tunnel`.) A half-space cannot be passed through that way, and a robot standing on
            // the ground is not slowed (30–40 % more steps in the drops, measured, when it was).
            let touched = b.now.touched[ei] || b.saved.touched[ei];
            let thin_only = if travel > 0.5 * flesh {
                false
            } else if touched && travel > 0.125 * flesh {
                true
            } else {
                continue;
            };
            let grown = Aabb {
                min: self.boxes[k].min.add_scalar(-travel),
                max: self.boxes[k].max.add_scalar(travel),
            };
            // A half-space is only passed into by moving towards it, and only by going wholly
            // under it: what goes partly under is still in contact, and the energy check sees
            // it. So an element whose motion against its normal (its points' largest:
            // [`Robot::approach`]) came to at most its whole flesh is not taken again, whatever
            // its travel along the ground (a leg swinging past it, a body lifting off): Solo12's
            // drop took 907 of its 1 930 rollbacks for such motion (8 051 steps; 6 794 with the
            // origin's motion and the whole turn as the bound), measured. (Twice the default
            // kernel's flesh let a ball at 100 m/s through the ground at 3 ms steps in
            // `stability --panel tunnel`; this bound passes none.)
            let near_obstacle = self.obstacles.iter().any(|ob| match ob.solid.aabb {
                Some(bx) => bx.intersects(&grown),
                None => {
                    !thin_only
                        && ob
                            .solid
                            .plane_normal()
                            .is_none_or(|n| b.approach(ei, &n) > flesh)
                        && !ob.solid.box_clear_of_plane(&grown)
                }
            });
            let near_body =
                (0..n).any(|j| self.leaves[j].0 != bi && self.boxes[j].intersects(&grown));
            if near_obstacle || near_body {
                return true;
            }
        }
        false
    }

    /// The step's start, for a rollback to come back to and for [`World::integrate`]'s
    /// momentum.
    pub(super) fn save(&mut self) {
        for b in &mut self.bodies {
            b.saved.clone_from(&b.now);
            // Body-frame wrenches turn with the body over the step and are not counted: with
            // any, its momentum is left to the integrator.
            let inputs = &b.now.inputs;
            b.scratch.momentum_at_start = if inputs.f_ext.iter().all(|f| *f == Force::ZERO) {
                b.scratch.impulses.world_momentum(&b.model, &b.now.state)
            } else {
                None
            };
            for f in &mut b.forces {
                f.at_step_start = f.at_start;
            }
            for e in 0..b.scratch.start_pose.len() {
                b.scratch.start_pose[e] = link_pose(b, e);
            }
        }
        // The live stick points: those of the contacts.
        for_each_stick(
            &mut self.bodies,
            &self.contacts,
            &self.flesh_contacts,
            |b, g, on| {
                let (now, saved) = (b.now.sticks(on), b.saved.sticks(on));
                if let Some(&s) = now.get(g) {
                    saved[g] = s;
                }
            },
        );
        self.saved_t = self.t;
        self.saved_obstacle_power = self.obstacle_power;
        // Kept by swapping, not copied: the step's detection clears both lists before it reads
        // them (a copy of the pile's 1 100 flesh contacts was 4.7 % of its critical path,
        // callgrind). A rollback copies them back.
        std::mem::swap(&mut self.saved_contacts, &mut self.contacts);
        std::mem::swap(&mut self.saved_flesh_contacts, &mut self.flesh_contacts);
    }

    /// Back to the step's start. (Link poses and obstacle poses are not restored: the retry
    /// integrates, moves the obstacles and runs the kinematics before anything reads them.)
    pub(super) fn restore(&mut self) {
        for b in &mut self.bodies {
            b.now.clone_from(&b.saved);
        }
        // The stick points the failed try set are let go (else one left where the retry has
        // no contact would count as held at the next detection), then the step's start's put
        // back.
        for_each_stick(
            &mut self.bodies,
            &self.contacts,
            &self.flesh_contacts,
            |b, g, on| {
                if let Some(s) = b.now.sticks(on).get_mut(g) {
                    *s = Default::default();
                }
            },
        );
        let (contacts, flesh) = (&self.saved_contacts, &self.saved_flesh_contacts);
        for_each_stick(&mut self.bodies, contacts, flesh, |b, g, on| {
            let (now, saved) = (b.now.sticks(on), b.saved.sticks(on));
            if let Some(&s) = saved.get(g) {
                now[g] = s;
            }
        });
        self.t = self.saved_t;
        self.obstacle_power = self.saved_obstacle_power;
        self.contacts.clone_from(&self.saved_contacts);
        self.flesh_contacts.clone_from(&self.saved_flesh_contacts);
    }
}

/// `f(body, cylinder, against_obstacle)` for the stick point of each of `contacts` (against
/// obstacles) and `flesh` (flesh against flesh, P's cylinder).
fn for_each_stick(
    bodies: &mut [Robot],
    contacts: &[Contact],
    flesh: &[FleshContact],
    mut f: impl FnMut(&mut Robot, usize, bool),
) {
    for c in contacts {
        let b = &mut bodies[c.body];
        let g = b.model.flesh.elements[c.element].offset + c.cylinder;
        f(b, g, true);
    }
    for fc in flesh {
        let (bi, e, cyl) = fc.p;
        let b = &mut bodies[bi];
        let g = b.model.flesh.elements[e].offset + cyl;
        f(b, g, false);
    }
}
