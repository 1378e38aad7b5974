//! Dry friction with sticking: a cylinder in contact keeps a stick point on what it touches
//! (an obstacle, or the link whose flesh it entered), and a tangential spring–damper pulls it
//! back there; when the spring's force would leave the friction cone (`static_friction` ×
//! push) the contact slides, at `friction` × push once faster than [`STRIBECK_SPEED`], and the
//! stick point follows it (the paper's spring vocabulary; Hayward & Armstrong's stick-slip
//! spring). Regularised Coulomb friction, which
//! this replaces, let anything held by friction alone creep at a share of its 1 cm/s
//! tolerance (a brick on a 20° slope at μ 0.8: 5 mm/s, measured, issue 16).
//!
//! The tangential spring's energy ½ k_t |δ|² is counted with the contact's, after any slip
//! (a slip only ever lowers it), so the energy check still sees every step's growth.

use super::*;

/// The sliding speed below which a contact's friction is still mostly static (m/s; the
/// Stribeck speed). Only matters where `static_friction` exceeds `friction`. Measured on a
/// 2 kg block pushed sideways by a force ramped over 1 s (40 steps) at μk 0.4, μs 0.6: at
/// 1 mm/s it held 0.41 m g (the ramp's steps set its contacts vibrating at about 1 mm/s, and
/// the lightly pressed ones, slipping, dropped to kinetic), at 1 cm/s 0.5 m g but not
/// 0.56 m g, at 3 cm/s both.
pub const STRIBECK_SPEED: f64 = 1e-2;

/// What a stick point is on: nothing, an obstacle (its index), or a body's element.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Partner {
    #[default]
    None,
    Obstacle(u32),
    Flesh(u32, u32),
}

/// One cylinder's stick point (a rollback restores it: it is state): a material point of the
/// partner and the body's material point it holds, each in its own frame. The spring's
/// stretch is between the two material points, so its force does exactly the work its
/// energy takes as both move rigidly (from the contact point instead, which slides along a
/// tilted spring's axis as the flesh is pressed in, a brick landing on a slope gained 6 W).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Stick {
    partner: Partner,
    /// The stick point in the partner's frame (the obstacle's pose, or the link's).
    on_partner: Vec3,
    /// The body's point held there, in its link's frame.
    on_body: Vec3,
    /// The detection that last set it: it is held only from one detection to the next, so a
    /// contact that opened starts afresh where it closes again.
    epoch: u32,
    /// It slid at the last detection: the sliding cone (between the kinetic and the static
    /// one, by speed) holds it until its spring falls inside that (the contact has stopped
    /// sliding). Let go at the kinetic level and held again at once by the static cone, a
    /// sliding contact alternated between the two, and a block pushed by half its weight at
    /// μk 0.4, μs 0.6 slid away (measured).
    sliding: bool,
}

/// Coulomb coefficients, kinetic and static (static ≥ kinetic).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Coefficients {
    pub kinetic: f64,
    pub stat: f64,
}

impl Coefficients {
    /// A contact's: the larger of its two sides', each.
    pub fn with(self, other: Coefficients) -> Coefficients {
        Coefficients {
            kinetic: self.kinetic.max(other.kinetic),
            stat: self.stat.max(other.stat),
        }
    }
}

/// A contact's tangential spring and its friction cone.
#[derive(Clone, Copy, Debug)]
pub(super) struct Tangential {
    /// Stiffness and damping of the tangential spring (N/m, N·s/m).
    pub k: f64,
    pub c: f64,
    pub mu: Coefficients,
}

/// What friction does at a contact over the next step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct FrictionForce {
    /// The tangential force on the body (N) at the body's held point `at` (world), how fast
    /// it changes over the step (N/s, the first-order hold: a sticking spring stretched by
    /// the sliding velocity), and the spring's energy (J).
    pub force: Vec3,
    pub at: Vec3,
    pub rate: Vec3,
    pub energy: f64,
}

impl FrictionForce {
    pub fn none(at: Vec3) -> FrictionForce {
        FrictionForce {
            force: Vec3::zeros(),
            at,
            rate: Vec3::zeros(),
            energy: 0.0,
        }
    }
}

/// Where a contact is: its world point and unit normal (towards the body), the body's link
/// pose and the partner's.
pub(super) struct ContactFrame<'a> {
    pub point: &'a Vec3,
    pub normal: &'a Vec3,
    pub body: &'a Pose,
    pub partner: &'a Pose,
}

/// The friction at a contact `at`, for the normal push `push`; `velocity` gives the body's
/// velocity relative to the partner at a world point. `epoch` is this detection's; `stick` is
/// updated (kept, placed afresh, or moved by a slip).
pub(super) fn friction_at(
    stick: &mut Stick,
    epoch: u32,
    partner: Partner,
    at: &ContactFrame,
    velocity: impl Fn(&Vec3) -> Vec3,
    push: f64,
    t: &Tangential,
) -> FrictionForce {
    if !(push > 0.0) || t.mu.stat == 0.0 || t.k == 0.0 {
        stick.partner = Partner::None;
        return FrictionForce::none(*at.point);
    }
    let held = stick.partner == partner && stick.epoch == epoch.wrapping_sub(1);
    if !held {
        stick.partner = partner;
        stick.on_partner = to_local(at.partner, at.point);
        stick.on_body = to_local(at.body, at.point);
        stick.sliding = false;
    }
    stick.epoch = epoch;
    let n = at.normal;
    let tangent = |v: Vec3| v - n * n.dot(&v);
    let p_body = at.body.transform_point(&stick.on_body);
    let stretch = tangent(p_body - at.partner.transform_point(&stick.on_partner));
    let vt = tangent(velocity(&p_body));
    // The spring alone decides between sticking and sliding (with its damper, any contact
    // moving fast over a short transient would slide: a block pushed by half its weight at
    // μk 0.4, μs 0.6 let go). Past its cone it slides, and the stick point follows just far
    // enough that the spring carries the sliding force: set to that outright, a contact
    // sliding while its push grew had its spring's energy raised from nothing.
    // A sliding contact's coefficient falls from the static to the kinetic one as it speeds up
    // (Stribeck's curve): dropped to kinetic at any speed, the lightly pressed springs of a
    // flat patch, which slip first, let go of their share as the load grew, and the patch
    // held little more than the kinetic force (a block ramped to half its weight at μk 0.4,
    // μs 0.6 slid away; held at 0.41 of it).
    let (kinetic, stat) = (t.mu.kinetic, t.mu.stat);
    let sliding_mu = if stat > kinetic {
        let slow = vt.norm_squared() / (STRIBECK_SPEED * STRIBECK_SPEED);
        kinetic + (stat - kinetic) * (-slow).exp()
    } else {
        kinetic
    };
    let sliding_force = sliding_mu * push;
    let limit = if stick.sliding {
        sliding_force
    } else {
        stat * push
    };
    let mut stretch = stretch;
    let s2 = stretch.norm_squared();
    if s2 * t.k * t.k > limit * limit {
        stick.sliding = true;
        stretch *= sliding_force / (t.k * s2.sqrt());
    } else if s2 * t.k * t.k <= sliding_force * sliding_force * (1.0 + 1e-9) {
        // Within the sliding cone: no longer sliding (or never was).
        stick.sliding = false;
    }
    // The partner's point where the spring (after any slip) ends, in the tangent plane: kept
    // off it, the offset's normal part (the body pressed in since the point was set) turned
    // tangential as the normal jumped between an envelope's facets, and the spring gained
    // energy from nothing (a pile of three blocks with friction 0.5: 2e-3 to 9e-3 J in a step
    // at any step size).
    stick.on_partner = to_local(at.partner, &(p_body - stretch));
    // The spring and its damper, within the cone the contact is in.
    let limit = if stick.sliding {
        sliding_force
    } else {
        stat * push
    };
    let mut f = -stretch * t.k - vt * t.c;
    let f_norm = f.norm();
    if f_norm > limit {
        f *= limit / f_norm;
    }
    FrictionForce {
        force: f,
        at: p_body,
        rate: if stick.sliding {
            Vec3::zeros()
        } else {
            -vt * t.k
        },
        energy: 0.5 * t.k * stretch.norm_squared(),
    }
}

/// `p` (world) in `frame`'s coordinates.
fn to_local(frame: &Pose, p: &Vec3) -> Vec3 {
    frame.rot.transpose() * (p - frame.trans)
}

#[cfg(test)]
mod tests {
    use super::*;

    const T: Tangential = Tangential {
        k: 1000.0,
        c: 0.0,
        mu: Coefficients {
            kinetic: 0.5,
            stat: 0.6,
        },
    };

    /// The friction on a body translated to `x` (its link frame at x), moving at `v` and
    /// touching at `x` a fixed partner, at detection `epoch`.
    fn at_speed(s: &mut Stick, epoch: u32, x: Vec3, v: Vec3, push: f64) -> FrictionForce {
        let body = Pose::new(Pose::IDENTITY.rot, x);
        let frame = ContactFrame {
            point: &x,
            normal: &Vec3::z(),
            body: &body,
            partner: &Pose::IDENTITY,
        };
        friction_at(s, epoch, Partner::Obstacle(2), &frame, |_| v, push, &T)
    }

    fn at(s: &mut Stick, epoch: u32, x: Vec3, push: f64) -> FrictionForce {
        at_speed(s, epoch, x, Vec3::zeros(), push)
    }

    #[test]
    fn a_held_stick_point_pulls_back_by_the_stretch_and_a_new_one_does_not() {
        let mut s = Stick::default();
        assert_eq!(at(&mut s, 1, Vec3::zeros(), 10.0).force, Vec3::zeros());
        let f1 = at(&mut s, 2, Vec3::new(1e-3, 0.0, 0.0), 10.0);
        assert!((f1.force - Vec3::new(-1.0, 0.0, 0.0)).norm() < 1e-12);
        assert!((f1.energy - 0.5e-3).abs() < 1e-15);
        // Skipped a detection (the contact opened): placed afresh.
        let f2 = at(&mut s, 4, Vec3::new(1e-3, 0.0, 0.0), 10.0);
        assert_eq!(f2.force, Vec3::zeros());
    }

    #[test]
    fn beyond_the_static_cone_it_slides_at_the_kinetic_force_and_the_point_follows() {
        let mut s = Stick::default();
        at(&mut s, 1, Vec3::zeros(), 10.0);
        // 7 mm: 7 N > 0.6 × 10 N, sliding fast (50 Stribeck speeds): the kinetic 5 N.
        let (x, v) = (Vec3::new(0.0, 7e-3, 0.0), Vec3::new(0.0, 0.5, 0.0));
        let f = at_speed(&mut s, 2, x, v, 10.0);
        assert!((f.force - Vec3::new(0.0, -5.0, 0.0)).norm() < 1e-9, "{f:?}");
        // The next detection at the same place, at rest: 5 mm stretch, inside the kinetic
        // cone, held (and sticking again).
        let f = at(&mut s, 3, x, 10.0);
        assert!((f.force - Vec3::new(0.0, -5.0, 0.0)).norm() < 1e-9);
        assert!((f.energy - 0.5 * 1000.0 * 25e-6).abs() < 1e-12);
        assert!(!s.sliding);
        // Normal motion stretches nothing.
        let f = at(&mut s, 4, x + Vec3::z() * 1e-3, 10.0);
        assert!((f.force - Vec3::new(0.0, -5.0, 0.0)).norm() < 1e-9);
        // Slipping slowly (a tenth of the Stribeck speed) it keeps nearly the static force.
        let f = at_speed(&mut s, 5, Vec3::new(0.0, 9e-3, 0.0), v * 2e-3, 10.0);
        let mu = 0.5 + 0.1 * f64::exp(-1e-2);
        assert!((f.force.norm() - mu * 10.0).abs() < 1e-9, "{f:?}");
    }

    #[test]
    fn no_push_no_friction_and_the_point_is_let_go() {
        let mut s = Stick::default();
        at(&mut s, 1, Vec3::zeros(), 10.0);
        let f = at(&mut s, 2, Vec3::x(), 0.0);
        assert_eq!(f.force, Vec3::zeros());
        assert_eq!(s.partner, Partner::None);
    }
}
