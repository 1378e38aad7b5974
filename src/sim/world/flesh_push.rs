//! Stage 5's flesh-against-flesh pushes: each contact's wrench, its ramp, its friction and its
//! energy from the links' poses and velocities (in the narrow phase's two parts, on two
//! threads when there are enough contacts), then applied in the contacts' order: the same
//! bits on one thread or two.

use super::narrow::{both_parts, NarrowScratch, SLOTS_PER_SPRING};
use super::respond::{apply_wrench, push_rate};
use super::sticking::{friction_at, ContactFrame, FrictionForce, Partner, Stick, Tangential};
use super::*;

/// Flesh contacts at which the pushes take two threads (a join costs microseconds).
const PARALLEL_PUSHES: usize = 64;

/// One flesh contact's push, as [`World::flesh_pushes`] applies it: the wrench on P's link
/// (about the world origin; the other link takes its opposite) and its rate over the step, the
/// force on P's body, each side's share of the contact energy, and P's stick point after it
/// (`None`: no friction in the world).
#[derive(Clone, Copy, Debug)]
pub(super) struct FleshPush {
    wrench: Force,
    ramp: Force,
    force: Vec3,
    energy_p: f64,
    energy_q: f64,
    stick: Option<Stick>,
}

/// What the flesh contacts of one element pair share: the pair (b1, e1, b2, e2), the two
/// links' poses, their relative spatial velocity about the world origin (angular, and of the
/// point at the origin: P's link's point `x` moves against the other's at `moving + turning
/// × x`) and the pair's damping bound.
#[derive(Clone, Copy)]
struct PairAt {
    key: (usize, usize, usize, usize),
    poses: [Pose; 2],
    turning: Vec3,
    moving: Vec3,
    bound: f64,
}

impl PairAt {
    /// P's link's velocity against the other's at the world point `x`.
    #[inline]
    fn relative(&self, x: &Vec3) -> Vec3 {
        self.moving + self.turning.cross(x)
    }
}

/// How fast flesh contact `fc`'s overlap grows, given the links' relative velocity at Mc and
/// their relative angular velocity `turning` (see [`World::flesh_overlap_rate`]).
#[inline]
pub(super) fn overlap_rate(fc: &FleshContact, v_rel: &Vec3, turning: &Vec3) -> f64 {
    -v_rel.dot(&fc.grad) - (fc.moment - fc.point.cross(&fc.grad)).dot(turning)
}

impl World {
    /// Flesh against flesh: one push per contact along the overlap's gradient, from P's spring
    /// (in series with A, B, C's: the same force), equal and opposite on the other body, with
    /// friction. `h` is the longest the next step can be. Each part's contacts (those of P's
    /// elements in it, so a spring's contacts are all in one part, in order) are worked out
    /// from the links' state alone; then applied in the contacts' order, as one loop would.
    pub(super) fn flesh_pushes(&mut self, h: f64) {
        let two = self.helper_for(self.flesh_contacts.len(), PARALLEL_PUSHES);
        let (bodies, contacts, home) = (&self.bodies, &self.flesh_contacts, &self.narrow_home);
        let parts = &mut self.narrow;
        let run =
            |part: usize, s: &mut NarrowScratch| part_pushes(bodies, contacts, home, part, h, s);
        let helper = both_parts(self.helper.as_ref().filter(|_| two), parts, run);
        self.count_apart(Stage::Respond, helper);
        let mut at = [0usize; 2];
        for k in 0..self.flesh_contacts.len() {
            let fc = self.flesh_contacts[k];
            let ((b1, e1, i), (b2, e2)) = (fc.p, fc.q);
            let part = self.narrow_home[b1][e1].0 as usize;
            let p = self.narrow[part].pushes[at[part]];
            at[part] += 1;
            if let Some(stick) = p.stick {
                let g1 = self.bodies[b1].model.flesh.elements[e1].offset + i;
                self.bodies[b1].now.stick_flesh[g1] = stick;
            }
            apply_wrench(&mut self.bodies[b1], e1, &p.wrench, &p.ramp);
            apply_wrench(&mut self.bodies[b2], e2, &(-p.wrench), &(-p.ramp));
            self.flesh_contacts[k].force = p.force;
            self.bodies[b1].now.energy.contact += p.energy_p;
            self.bodies[b2].now.energy.contact += p.energy_q;
        }
    }
}

/// The pushes of part `part`'s flesh contacts, in order, into `s.pushes`. A stick point moved
/// by an earlier contact of the same spring is read from the part's overlay (`s.sticks`,
/// valid at `s.push_round`), as the one loop would read it from the body.
fn part_pushes(
    bodies: &[Robot],
    contacts: &[FleshContact],
    home: &[Vec<(u8, u32)>],
    part: usize,
    h: f64,
    s: &mut NarrowScratch,
) {
    s.pushes.clear();
    s.push_round = s.push_round.wrapping_add(1);
    if s.push_round == 0 {
        s.sticks.fill((0, Stick::default()));
        s.push_round = 1;
    }
    let mut pair: Option<PairAt> = None;
    for fc in contacts {
        let ((b1, e1, i), (b2, e2)) = (fc.p, fc.q);
        let (p_part, base) = home[b1][e1];
        if p_part as usize != part {
            continue;
        }
        let (p, q) = (&bodies[b1], &bodies[b2]);
        let at = match pair {
            Some(at) if at.key == (b1, e1, b2, e2) => at,
            _ => {
                let load = p.damping_load(e1).max(q.damping_load(e2));
                let ((w1, v1), (w2, v2)) = (twist(p, e1), twist(q, e2));
                let at = PairAt {
                    key: (b1, e1, b2, e2),
                    poses: [link_pose(p, e1), link_pose(q, e2)],
                    turning: w1 - w2,
                    moving: v1 - v2,
                    bound: if load * h > 1.0 {
                        1.0 / (load * h)
                    } else {
                        1.0
                    },
                };
                pair = Some(at);
                at
            }
        };
        let (kp, cp) = {
            let e = &p.model.flesh.elements[e1];
            (e.stiffness(i), e.damping(i))
        };
        let rate = overlap_rate(fc, &at.relative(&fc.point), &at.turning);
        // P's spring carries a share x_p / d of the overlap: the pair's stiffness is
        // k_P x_p / d, and its damping in the same proportion.
        let share = fc.share();
        // The gradient of ½ k_s d² for both links' motion, plus damping of d's rate.
        let g = fc.grad;
        let bound = at.bound;
        let push_s = (kp * share * fc.depth + cp * share * bound * rate).max(0.0);
        let (push, n) = match g.try_normalize(1e-300) {
            Some(n) => (push_s * g.norm(), n),
            None => (0.0, fc.normal),
        };
        let tangential = Tangential {
            k: kp * share,
            c: cp * share * bound,
            mu: p.element_friction[e1].with(q.element_friction[e2]),
        };
        let g1 = p.model.flesh.elements[e1].offset + i;
        let slot = base as usize / SLOTS_PER_SPRING + i;
        let held = match s.sticks[slot] {
            (round, stick) if round == s.push_round => Some(stick),
            _ => p.now.stick_flesh.get(g1).copied(),
        };
        let (fr, stick) = match held {
            Some(mut stick) => {
                let frame = ContactFrame {
                    point: &fc.point,
                    normal: &n,
                    body: &at.poses[0],
                    partner: &at.poses[1],
                };
                let fr = friction_at(
                    &mut stick,
                    p.now.stick_epoch,
                    Partner::Flesh(b2 as u32, e2 as u32),
                    &frame,
                    |x| at.relative(x),
                    push,
                    &tangential,
                );
                s.sticks[slot] = (s.push_round, stick);
                (fr, Some(stick))
            }
            None => (FrictionForce::none(fc.point), None),
        };
        let friction = fr.force;
        // The push with the overlap's own moment (exactly the gradient of ½ k d² as the links
        // move and turn); friction at Mc.
        let wrench = Force::new(
            fc.moment * push_s + fr.at.cross(&friction),
            g * push_s + friction,
        );
        // The elastic part k_s d ramps with d's rate (see `push_rate`), and so does a sticking
        // tangential spring.
        let ramp = Force::new(fc.moment, g).scale(push_rate(kp * share, rate, push_s, h))
            + Force::new(fr.at.cross(&fr.rate), fr.rate);
        // ½ k_s d², split between the two bodies as the overlap is.
        let u = fc.elastic_energy(kp);
        s.pushes.push(FleshPush {
            wrench,
            ramp,
            force: g * push_s + friction,
            energy_p: u * share + fr.energy,
            energy_q: u * (1.0 - share),
            stick,
        });
    }
}
