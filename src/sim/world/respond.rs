//! Stage 5: contact wrenches, joint torques and energies (the response), then ABA and the
//! integrator with joint-limit stops.

use super::flesh_push::overlap_rate;
use super::sticking::{
    friction_at, Coefficients, ContactFrame, FrictionForce, Partner, Tangential,
};
use super::*;

/// A link taken as a free rigid body, at the current state: what `Gᵀ M⁻¹ G` needs.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct FreeLink {
    /// 1 / mass (0: welded to the world or without mass), the world centre of mass and the
    /// world inverse rotational inertia about it.
    inv_mass: f64,
    com: Vec3,
    inv_inertia: crate::dynamics::spatial::Mat3,
}

impl FreeLink {
    /// Every link of `b` at its current pose (after the kinematics).
    pub(super) fn update(b: &mut Robot) {
        for (bi, body) in b.model.bodies.iter().enumerate() {
            let i = &body.inertia;
            let pose = &b.scratch.kinematics.pose_world[bi];
            b.scratch.free_links[bi] = if i.mass > 0.0 {
                FreeLink {
                    inv_mass: 1.0 / i.mass,
                    com: pose.transform_point(&i.com),
                    inv_inertia: b.shape.inv_inertia[bi].map_or(Default::default(), |inv| {
                        pose.rot * inv * pose.rot.transpose()
                    }),
                }
            } else {
                FreeLink::default()
            };
        }
    }

    /// `Gᵀ M⁻¹ G` for the wrench G = (moment about the world origin, force) (1/kg).
    pub(super) fn mobility(&self, moment: &Vec3, force: &Vec3) -> f64 {
        let torque = moment - self.com.cross(force);
        force.norm_squared() * self.inv_mass + torque.dot(&(self.inv_inertia * torque))
    }
}

/// Add a world wrench (about the world origin) to the external wrench of element `e`'s link,
/// ramping at `rate` over the step.
pub(super) fn apply_wrench(b: &mut Robot, e: usize, w: &Force, rate: &Force) {
    let frame = &b.model.frames[b.model.flesh.elements[e].frame];
    let Some(bi) = frame.body else { return };
    b.now.inputs.f_ext_world[bi] += *w;
    b.now.inputs.f_ext_world_rate[bi] += *rate;
}

/// How fast a contact's elastic push `push` grows over the next step, at most `h` long, from
/// its stiffness along the normal `k_normal` and its approach rate (m/s): the first-order hold
/// of [`crate::dynamics::Inputs::f_ext_world_rate`]. Held instead, a spring pressed over a step
/// does `push₀ Δx` of work where its energy gains `push₀ Δx + ½ k Δx²`: the energy check's
/// commonest growth, ∝ dt² a step (a quadruped lying on its legs: 1.5e-3 J at 1 ms, 2.5e-5 J at
/// 125 µs, measured), for which the rule took the step down to a tenth. It never ramps the push
/// below zero within the step: a contact opening ramps to nothing at most.
#[inline]
pub(super) fn push_rate(k_normal: f64, approach: f64, push: f64, h: f64) -> f64 {
    (k_normal * approach).max(-push / h)
}

/// How far past its limit a joint may go on its limit spring (rad or m, at most this share of
/// its range) before a stop puts it back: the springs are tuned to the step, so a light joint
/// under a heavy load (a fingertip under a fallen humanoid's weight) would otherwise go
/// through (Talos's fingertip 0.96 rad past, measured).
const LIMIT_MARGIN: f64 = 0.05;

impl Contact {
    /// The spring's compression `x` (its energy is ½ k x²), where it pushes, and the cosine
    /// between it and the surface normal. A spring meeting the surface at a grazing angle: its
    /// compression is taken as its rest point's depth over COS_MIN, pushed there (the gradient
    /// of that energy); else its own compression, pushed where it meets the surface. Either
    /// way the push is the gradient of the energy counted (with the push floored and the
    /// compression not, the energy grew as a grazing spring went in, at any step size:
    /// measured, 580 forced steps of 1 854 in a quadruped's drop).
    pub(super) fn compression(&self, b: &Robot) -> (f64, Vec3, f64) {
        self.compression_at(b, &link_pose(b, self.element))
    }

    /// [`Contact::compression`] given its link's pose `pose` (found once by the caller).
    pub(super) fn compression_at(&self, b: &Robot, pose: &Pose) -> (f64, Vec3, f64) {
        let e = &b.model.flesh.elements[self.element];
        let axis = pose.rot * e.axes[self.cylinder];
        let cos = -axis.dot(&self.normal);
        if cos >= COS_MIN {
            (self.depth, self.point, cos)
        } else {
            (
                self.depth * cos.max(0.0) / COS_MIN,
                self.point + axis * self.depth,
                cos,
            )
        }
    }
}

/// Springs meeting a surface at a grazing angle are taken as if at this cosine: the normal
/// stiffness of a spring at angle θ is k / cos²θ, which has no bound at grazing incidence.
pub(super) const COS_MIN: f64 = 0.25;

/// The normal push of a spring of stiffness `k` and damping `c` compressed by `x` at angle
/// `cos` to the surface normal, approaching it at `approach` (m/s, normal): the gradient of its
/// elastic energy ½ k x² with respect to the normal distance (x = depth / cos), plus damping.
/// Only the normal part can be carried by a frictionless surface; friction adds the rest.
#[inline]
pub(super) fn normal_push(k: f64, c: f64, x: f64, cos: f64, approach: f64) -> f64 {
    let cos = cos.max(COS_MIN);
    (k * x / cos + c * approach / (cos * cos)).max(0.0)
}

/// The torques for the next step: the commanded ones go to the stepper (which adds gravity
/// compensation and the hold at every stage); `applied` is their sum at the current state.
/// (Gravity compensation's RNEA reuses the scratch.)
pub(super) fn joint_torques(b: &mut Robot) {
    b.now.inputs.tau.copy_from(&b.torque);
    b.applied.copy_from(&b.torque);
    let control = &b.stepper.control;
    if control.gravity_compensation {
        crate::dynamics::rnea::gravity_torques(&b.model, &b.now.state.q, &mut b.scratch.kinematics);
        b.applied += &b.scratch.kinematics.tau;
    }
    control.add_hold(
        &b.model,
        b.now.state.q.as_slice(),
        b.now.state.v.as_slice(),
        &mut b.applied,
    );
}

impl World {
    /// Step 5, first half: contact wrenches from the compressed cylinders, gravity
    /// compensation, external forces; and each body's energy.
    pub fn respond(&mut self) {
        for b in &mut self.bodies {
            b.now.inputs.f_ext.fill(Force::ZERO);
            b.now.inputs.f_ext_world.fill(Force::ZERO);
            b.now.inputs.f_ext_world_rate.fill(Force::ZERO);
            b.now.energy.contact = 0.0;
            b.now.stick_epoch = b.now.stick_epoch.wrapping_add(1);
        }
        // The longest the next step can be: the rule at most doubles the one it is at.
        let h = (2.0 * self.dt_now).min(self.options.dt);
        let t = self.t;
        self.obstacle_motion.clear();
        self.obstacle_motion.extend(
            self.obstacles
                .iter()
                .map(|o| (o.path.velocity(t), o.path.pose(t))),
        );
        // The contacts come grouped by element: its link's pose is found once a group.
        let mut link: Option<((usize, usize), Pose)> = None;
        for c in &mut self.contacts {
            let b = &mut self.bodies[c.body];
            let e = &b.model.flesh.elements[c.element];
            let Some(bi) = b.model.frames[e.frame].body else {
                continue;
            };
            let pose = match link {
                Some((key, pose)) if key == (c.body, c.element) => pose,
                _ => {
                    let pose = link_pose(b, c.element);
                    link = Some(((c.body, c.element), pose));
                    pose
                }
            };
            let (x, at, cos) = c.compression_at(b, &pose);
            let (ke, ce) = (e.stiffness(c.cylinder), e.damping(c.cylinder));
            b.now.energy.contact += 0.5 * ke * x * x;
            let path = &self.obstacles[c.obstacle].path;
            let (v_obs, obstacle_pose) = &self.obstacle_motion[c.obstacle];
            let v_obs = *v_obs;
            let v_rel = point_velocity(b, c.element, &c.point) - v_obs;
            let push = normal_push(ke, ce, x, cos, -v_rel.dot(&c.normal));
            let tangential = Tangential {
                k: ke,
                c: ce,
                mu: b.element_friction[c.element].with(Coefficients {
                    kinetic: path.friction,
                    stat: path.static_friction,
                }),
            };
            let g = e.offset + c.cylinder;
            // No room for stick points: no friction anywhere in the world.
            let fr = match b.now.stick_obstacle.get(g).copied() {
                Some(mut stick) => {
                    let frame = ContactFrame {
                        point: &c.point,
                        normal: &c.normal,
                        body: &pose,
                        partner: obstacle_pose,
                    };
                    let fr = friction_at(
                        &mut stick,
                        b.now.stick_epoch,
                        Partner::Obstacle(c.obstacle as u32),
                        &frame,
                        |p| point_velocity(b, c.element, p) - v_obs,
                        push,
                        &tangential,
                    );
                    b.now.stick_obstacle[g] = stick;
                    fr
                }
                None => FrictionForce::none(c.point),
            };
            b.now.energy.contact += fr.energy;
            let friction = fr.force;
            let f = c.normal * push + friction;
            b.now.inputs.f_ext_world[bi] +=
                Force::new(at.cross(&(c.normal * push)) + fr.at.cross(&friction), f);
            // The elastic push k x / cos, x = depth / cos: k / cos² along the normal.
            let cos_c = cos.max(COS_MIN);
            let k_normal = ke / (cos_c * cos_c);
            let ramp = c.normal * push_rate(k_normal, -v_rel.dot(&c.normal), push, h);
            b.now.inputs.f_ext_world_rate[bi] +=
                Force::new(at.cross(&ramp) + fr.at.cross(&fr.rate), ramp + fr.rate);
            c.force = f;
            self.obstacle_power += f.dot(&v_obs);
        }
        // The flesh contacts' damping, bounded for the explicit step (see `flesh_damping_loads`).
        self.flesh_damping_loads();
        // Flesh against flesh (flesh_push.rs).
        self.flesh_pushes(h);
        for b in &mut self.bodies {
            // The energy first: gravity compensation's RNEA below reuses the scratch (at zero
            // velocity). Measured before this order was fixed: with gravity compensation the
            // energy check saw no kinetic energy and rolled the Panda back 85 000 times in 2 s.
            let en = energy(&b.model, &b.scratch.kinematics);
            b.now.energy.kinetic = en.kinetic;
            b.now.energy.potential = en.potential;
            b.now.energy.hold = b
                .stepper
                .control
                .hold_energy(&b.model, b.now.state.q.as_slice())
                + b.stepper
                    .control
                    .limit_energy(&b.model, b.now.state.q.as_slice());
            joint_torques(b);
            for k in 0..b.forces.len() {
                let f = &b.forces[k];
                if !(t >= f.start && t < f.end) {
                    b.forces[k].at_start = None;
                    continue;
                }
                let pose = frame_pose(b, f.frame);
                let x = pose.transform_point(&f.point);
                let (force, torque, frame) = (f.force, f.torque, f.frame);
                b.forces[k].at_start = Some((x, pose));
                if let Some(bi) = b.model.frames[frame].body {
                    b.now.inputs.f_ext_world[bi] += Force::new(x.cross(&force) + torque, force);
                }
            }
        }
    }

    /// How fast flesh contact `k`'s overlap `d` grows (m/s) as the two links move now: the
    /// rate its wrench works against, from the overlap's gradient for their relative
    /// translation (`grad`) and turning (`moment`, about the world origin), so that the
    /// contact's damping only takes energy out. (From the relative speed at Mc alone,
    /// `−grad·v_rel`, the turning part was missed: where the segment grazes facets far from Mc,
    /// |grad| ≈ 90, the damping pushed while the overlap shrank, 13 W into a Solo12 whose legs
    /// touched its base, forced at the smallest step: measured.)
    pub fn flesh_overlap_rate(&self, k: usize) -> f64 {
        let fc = &self.flesh_contacts[k];
        let ((b1, e1, _), (b2, e2)) = (fc.p, fc.q);
        let (p, q) = (&self.bodies[b1], &self.bodies[b2]);
        let v_rel = point_velocity(p, e1, &fc.point) - point_velocity(q, e2, &fc.point);
        overlap_rate(
            fc,
            &v_rel,
            &(angular_velocity(p, e1) - angular_velocity(q, e2)),
        )
    }

    /// Each flesh contact's damping `c` times the two links' mobility `w` along its wrench
    /// (the rate `d` loses per unit of rate, 1/s, under the damping alone), summed per link.
    /// The contact wrenches are held over the step, so the damping acts as explicit Euler
    /// does: a link whose load times the step exceeds 1 would have its relative motion turned
    /// back, not stopped (the pile at fixed 0.5 ms steps rose 4.6 % in one step, measured,
    /// once the damping took the links' turning). `respond` scales each contact's damping down
    /// so that the more loaded of its links stays at 1 over the longest the next step can be
    /// (the sum over a link bounds the largest rate its contacts take out of it, as a trace
    /// bounds an eigenvalue), much as MuJoCo holds a contact's time constant to at least twice
    /// its step. The mobility is the link's as a free rigid body: joints only add inertia, so
    /// the true one is smaller and the bound safe. (Bounded for the nominal step instead, the
    /// drops lost more damping than they needed: Anymal B 7 495 → 14 507 steps, measured.)
    fn flesh_damping_loads(&mut self) {
        if self.flesh_contacts.is_empty() {
            return;
        }
        for b in &mut self.bodies {
            b.scratch.damping_load.fill(0.0);
        }
        for k in 0..self.flesh_contacts.len() {
            let fc = &self.flesh_contacts[k];
            let ((b1, e1, i), (b2, e2)) = (fc.p, fc.q);
            let c = self.bodies[b1].model.flesh.elements[e1].damping(i) * fc.share();
            let (l1, l2) = (self.bodies[b1].link_of(e1), self.bodies[b2].link_of(e2));
            let mobility = |b: &Robot, l: Option<usize>| {
                l.map_or(0.0, |l| {
                    b.scratch.free_links[l].mobility(&fc.moment, &fc.grad)
                })
            };
            let load = c * (mobility(&self.bodies[b1], l1) + mobility(&self.bodies[b2], l2));
            if let Some(l) = l1 {
                self.bodies[b1].scratch.damping_load[l] += load;
            }
            if let Some(l) = l2 {
                self.bodies[b2].scratch.damping_load[l] += load;
            }
        }
    }

    /// The holds' references moved to the step's start on the scene's waypoints, and the
    /// hold energy with them (before `save`, so that the step's energy check starts from it).
    pub(super) fn follow_references(&mut self) {
        let t = self.t;
        for b in &mut self.bodies {
            let control = &mut b.stepper.control;
            if control.follow(t) {
                let q = b.now.state.q.as_slice();
                b.now.energy.hold =
                    control.hold_energy(&b.model, q) + control.limit_energy(&b.model, q);
            }
        }
    }

    /// Recompute the joint torques to apply from now on (after `torque` changed: a command
    /// arrived), without waiting for the next detection.
    pub fn refresh_torques(&mut self) {
        for b in &mut self.bodies {
            joint_torques(b);
        }
    }

    /// Step 5, second half: ABA with the wrenches and commanded torques held over the step
    /// (gravity compensation and the hold at every stage); integrate;
    /// stop joints at their limits; a floating body's momentum set to what the wrenches gave
    /// it since the step's start (as `save` found it).
    pub fn integrate(&mut self, dt: f64) {
        let e = self.options.restitution;
        for b in &mut self.bodies {
            b.stepper
                .step(&b.model, &mut b.now.state, &b.now.inputs, dt);
            if b.joint_limits {
                self.stats.limit_stops += b.scratch.impulses.joint_limits_beyond(
                    &b.model,
                    &mut b.now.state,
                    e,
                    LIMIT_MARGIN,
                );
            }
            // A floating body's momentum changes by the wrenches on it, exactly (not with the
            // integrator's drift), from what it was when the step began (found once by `save`,
            // whichever try of the step this is).
            if let Some(before) = b.scratch.momentum_at_start {
                // The wrenches ramp over the step (the contacts' first-order hold): their mean.
                let inputs = &b.now.inputs;
                let wrench = inputs.f_ext_world.iter().fold(Force::ZERO, |a, f| a + *f)
                    + inputs
                        .f_ext_world_rate
                        .iter()
                        .fold(Force::ZERO, |a, f| a + *f)
                        .scale(0.5 * dt);
                b.scratch
                    .impulses
                    .keep_momentum(&b.model, &mut b.now.state, &before, &wrench, dt);
            }
        }
    }
}
