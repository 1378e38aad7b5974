//! Stage 4's narrow phase: which springs' rest segments enter which other rest envelopes, and
//! how far, with the facets near each segment kept across steps; and the contact each such
//! spring makes, with the deforms it asks for (what depends on the links' poses and
//! velocities only, in two parts that may run on two threads).

use super::*;
use crate::collision::SLOPE_COS_MIN;

/// Pairs of elements at which the narrow phase takes two threads: below, one is faster (a
/// join costs microseconds; the demo's whole step is about 20).
pub(super) const PARALLEL_JOBS: usize = 8;

/// How far (m, in each coordinate of the other element's frame) the facets kept for a segment
/// reach around it. The facets stay good while both its ends stay within half of this of where
/// they were gathered: at rest for many steps, a limb at 1 m/s against its body for one.
const NEAR_MARGIN: f64 = 2e-3;

/// The most facets kept for one segment (more than these are gathered again at each test).
const SLOT_FACETS: usize = 14;

/// Kept facets per spring: one for each of the last four envelopes it was tested against.
/// With two, a spring of iCub reduced's chest or arms near three or four other links' boxes
/// gave its slot up at almost every test (1.68 M of its drop's 3.73 M tests; with four, 35 k),
/// and the facets and its end's winding number were found again each time.
pub(super) const SLOTS_PER_SPRING: usize = 4;

/// What the narrow phase found for one spring: P's rest segment against the other element's
/// rest envelope (see [`crate::collision::segment_inside`]), the contact made of it, and how
/// it deforms the two flesh layers. All of it depends on the links' poses and velocities only
/// (not on what earlier contacts deformed), so it is found in the parallel part; the deforms
/// are applied in the pairs' order afterwards, each unless its spring was deformed already.
#[derive(Clone, Copy, Debug)]
pub(super) struct SpringHit {
    pub job: u32,
    pub contact: FleshContact,
    /// P's length (at Mc) and rate.
    pub len: f64,
    pub rate: f64,
    /// The facet's sample corners that move along their axes so that the facet passes through
    /// Mc: (cylinder of the other element, its length, its rate). `None`: an end point, or no
    /// move (a segment wholly inside, a facet edge-on to the corners' axes).
    pub corners: [Option<(u32, f64, f64)>; 3],
}

/// What every hit of one job shares: the two links' poses, P's anchor (world) and its speed,
/// and the speed of the other element's anchor.
struct JobAt {
    w1: Pose,
    w2: Pose,
    anchor: Vec3,
    v_anchor1: Vec3,
    v_anchor2: Vec3,
}

/// The facets near one spring's rest segment in another element's frame, from an earlier
/// step. They only save the BVH walk: a test gives the same bits with them or without (every
/// facet the segment can cross is among them, and Möller–Trumbore decides each).
#[derive(Clone, Copy, Debug)]
pub(super) struct FacetSlot {
    /// The other element `(body, element)`; `u32::MAX` when the slot is empty.
    other: (u32, u32),
    /// The segment's ends when the facets were gathered (the other element's frame), and the
    /// margin they were gathered with.
    a: Vec3,
    p: Vec3,
    margin: f64,
    /// The part's test count when last used: of two slots, the older gives way.
    used: u64,
    /// How many facets are kept; `None` when more were near than fit.
    n: Option<u8>,
    facets: [u32; SLOT_FACETS],
    /// The spring's end's winding number about the other envelope, where a test last found it
    /// (see [`crate::collision::KnownWinding`]).
    wound: Option<(Vec3, f64)>,
}

impl FacetSlot {
    const EMPTY: Self = Self {
        other: (u32::MAX, u32::MAX),
        a: Vec3::new(0.0, 0.0, 0.0),
        p: Vec3::new(0.0, 0.0, 0.0),
        margin: 0.0,
        used: 0,
        n: None,
        facets: [0; SLOT_FACETS],
        wound: None,
    };
}

/// One part's scratch for the narrow phase (reserved at build; a buffer that outgrows it grows
/// once and keeps its capacity), and the facets it keeps across steps for the springs of the
/// elements it tests (`SLOTS_PER_SPRING` per spring, from the element's base; see
/// [`World::narrow_home`]).
#[derive(Default)]
pub(super) struct NarrowScratch {
    pub candidates: Vec<u32>,
    pub segment: crate::collision::SegmentScratch,
    pub near: Vec<u32>,
    pub hits: Vec<SpringHit>,
    pub slots: Vec<FacetSlot>,
    /// Stage 5's flesh pushes of this part's contacts, in order, and its stick points moved
    /// this round, one per spring of its elements (see `flesh_push.rs`).
    pub pushes: Vec<super::flesh_push::FleshPush>,
    pub sticks: Vec<(u32, super::sticking::Stick)>,
    pub push_round: u32,
    pub tests: u64,
    /// Tests that used kept facets, and that gathered them (for `bench step`).
    pub kept_used: u64,
    pub gathered: u64,
}

impl NarrowScratch {
    /// Room for the kept facets of `springs` springs, all empty.
    pub fn reset_slots(&mut self, springs: usize) {
        self.slots.clear();
        self.slots
            .resize(springs * SLOTS_PER_SPRING, FacetSlot::EMPTY);
        self.sticks.clear();
        self.sticks.resize(springs, (0, Default::default()));
    }
}

/// `run` on both parts, in the parts' order: the second on the step's helper thread when
/// there is one (see `helper.rs`) while the calling thread makes the first. Returns the second
/// part's thread CPU ns when it ran on the helper (0 otherwise; the first is the calling
/// thread's own), for the caller to count apart, so that CPU figures stay whole.
pub(super) fn both_parts(
    helper: Option<&super::helper::Helper>,
    [s0, s1]: &mut [NarrowScratch; 2],
    run: impl Fn(usize, &mut NarrowScratch) + Sync,
) -> u64 {
    let Some(helper) = helper else {
        run(0, s0);
        run(1, s1);
        return 0;
    };
    let mut cpu = 0;
    helper.both(
        || run(0, s0),
        || {
            let t0 = super::thread_cpu_ns();
            run(1, s1);
            cpu = super::thread_cpu_ns().saturating_sub(t0);
        },
    );
    cpu
}

impl World {
    /// The step's helper thread for a two-part phase of `work` items (pairs, contacts), when
    /// the options ask for two threads and there are at least `least` (a hand-over costs
    /// about a microsecond); started on first use (`None` if it cannot be: one thread then).
    pub(super) fn helper_for(&mut self, work: usize, least: usize) -> bool {
        if self.options.threads < 2 || work < least {
            return false;
        }
        if self.helper.is_none() {
            self.helper = super::helper::Helper::new().ok();
        }
        self.helper.is_some()
    }

    /// CPU ns `helper` that a stage's part spent on another thread ([`both_parts`]), counted
    /// in the run's figures and the stage's timer.
    pub(super) fn count_apart(&mut self, stage: Stage, helper: u64) {
        self.stats.helper_cpu_ns += helper;
        if let Some(t) = self.timers.as_mut() {
            t.ns[stage as usize] += helper;
        }
    }
}

/// The narrow phase of job `job`: element `e1` of body `b1`'s springs against element `e2` of
/// body `b2`'s rest envelope, their hits appended to `s.hits` in spring order. `base` is where
/// e1's springs' kept facets begin in `s.slots`.
pub(super) fn narrow_job(
    bodies: &[Robot],
    job: u32,
    (b1, e1, b2, e2): (usize, usize, usize, usize),
    base: usize,
    s: &mut NarrowScratch,
) {
    let (w1, w2) = (link_pose(&bodies[b1], e1), link_pose(&bodies[b2], e2));
    let at = {
        let anchor = w1.transform_point(&bodies[b1].model.flesh.elements[e1].anchor);
        let anchor2 = w2.transform_point(&bodies[b2].model.flesh.elements[e2].anchor);
        JobAt {
            w1,
            w2,
            anchor,
            v_anchor1: point_velocity(&bodies[b1], e1, &anchor),
            v_anchor2: point_velocity(&bodies[b2], e2, &anchor2),
        }
    };
    // e1's link frame → e2's, where e2's rest envelope is fixed.
    let to_2 = w2.inverse().compose(&w1);
    // Only P's springs that may reach e2's rest envelope: a box query in e1's link frame.
    let body = &bodies[b2];
    let in_1 = body.shape.rest_box[e2].transformed(&to_2.inverse());
    bodies[b1].shape.rest_springs[e1].overlapping(&in_1, &mut s.candidates);
    let el = &bodies[b1].model.flesh.elements[e1];
    let rest_v = &body.shape.rest_vertices[e2];
    let env = &body.shape.rest_envelope[e2];
    let other = (b2 as u32, e2 as u32);
    let NarrowScratch {
        candidates,
        segment,
        near,
        hits,
        slots,
        tests,
        kept_used,
        gathered,
        ..
    } = s;
    let a_2 = to_2.transform_point(&el.anchor);
    for &i in candidates.iter() {
        // Narrow phase in e2's frame: the segment's box against the envelope's (tight there:
        // most candidates stop here), then the facets near it (kept from an earlier step, or
        // from the envelope's BVH) give the facets crossed and Möller–Trumbore their fractions
        // and barycentrics.
        let iu = i as usize;
        let p_2 = to_2.transform_point(&el.point(iu, el.rest[iu]));
        let seg = Aabb {
            min: a_2.inf(&p_2),
            max: a_2.sup(&p_2),
        };
        if !seg.intersects(&body.shape.rest_box[e2]) {
            continue;
        }
        *tests += 1;
        let spring = &mut slots[base + iu * SLOTS_PER_SPRING..][..SLOTS_PER_SPRING];
        let k = (0..SLOTS_PER_SPRING)
            .find(|&k| spring[k].other == other)
            .unwrap_or_else(|| {
                (0..SLOTS_PER_SPRING)
                    .min_by_key(|&k| spring[k].used)
                    .unwrap()
            });
        let slot = &mut spring[k];
        slot.used = *tests;
        let moved = (a_2 - slot.a).amax().max((p_2 - slot.p).amax());
        let same = slot.other == other;
        let kept = same && slot.n.is_some() && moved <= 0.5 * slot.margin;
        if kept {
            *kept_used += 1;
        } else {
            *gathered += 1;
            // A segment moving faster than the margin a step would miss again next time.
            let margin = if same && moved > NEAR_MARGIN {
                // Only what it crosses now.
                crate::collision::TIGHT_MARGIN
            } else {
                NEAR_MARGIN
            };
            env.facets_near(&a_2, &p_2, margin, near);
            if !same {
                slot.wound = None;
            }
            slot.other = other;
            slot.a = a_2;
            slot.p = p_2;
            slot.margin = margin;
            slot.n = (near.len() <= SLOT_FACETS).then_some(near.len() as u8);
            if slot.n.is_some() {
                slot.facets[..near.len()].copy_from_slice(near);
            }
        }
        let facets: &[u32] = match slot.n {
            Some(n) => &slot.facets[..n as usize],
            None => near,
        };
        // The facets stand for every one within the margin of where they were gathered; the
        // end's path from where its winding number is known is within half of it (and the
        // 1 nm slant) when it starts there: so is its end now (kept, or gathered here).
        let mut known = crate::collision::KnownWinding {
            at: slot.wound,
            near_covers: slot
                .wound
                .is_some_and(|(at, _)| (at - slot.p).amax() <= 0.5 * slot.margin),
        };
        let inside = crate::collision::segment_inside(
            env,
            &body.shape.envelope[e2],
            |v| rest_v[v as usize],
            &a_2,
            &p_2,
            SLOPE_COS_MIN,
            Some(facets),
            &mut known,
            segment,
        );
        slot.wound = known.at;
        let Some(o) = inside else {
            continue;
        };
        let grad = w2.rot * o.grad;
        let moment = w2.rot * o.moment + w2.trans.cross(&grad);
        hits.push(spring_hit(
            bodies,
            (job, (b1, e1, b2, e2), iu),
            &at,
            &o,
            grad,
            moment,
        ));
    }
}

/// Step 4's contact from spring `i`'s crossing `o` of the other element's rest envelope: a
/// sample point P of element e1 whose spring crosses element e2's envelope (at I, in facet
/// ABC) meets it by relative stiffness: with `k = kP / (kP + α kA + β kB + γ kC)`, P goes to
/// `Mc = k P + (1 - k) I` and A, B, C move along their axes, in proportion to their compliance,
/// until Mc lies in ABC (see [`World::flesh_vs_flesh`]).
fn spring_hit(
    bodies: &[Robot],
    (job, (b1, e1, b2, e2), i): (u32, (usize, usize, usize, usize), usize),
    at: &JobAt,
    o: &crate::collision::Overlap,
    grad: Vec3,
    moment: Vec3,
) -> SpringHit {
    let (f, bary, tri) = (o.outside, o.bary, o.triangle);
    let (el1, el2) = (
        &bodies[b1].model.flesh.elements[e1],
        &bodies[b2].model.flesh.elements[e2],
    );
    let anchor = at.anchor;
    let rest = el1.rest[i];
    let p = at.w1.transform_point(&el1.point(i, rest));
    let n2c = el2.cylinders();
    let corners: [Option<usize>; 3] = tri.map(|v| ((v as usize) < n2c).then_some(v as usize));
    // The overlap splits between the two flesh layers by their moduli (a material in series
    // with a material; else by their mean cylinders' stiffness): the same share over the whole
    // envelope, so that the push is the gradient of the energy counted. (With the corners' own
    // stiffnesses the share moved across each facet and the pair gained energy: 71 rollbacks
    // in two blocks' collision instead of none, measured. With rigid end points it jumped
    // where a segment moved from a side facet to an end fan: +0.14 J in one step of a pile of
    // blocks.)
    let k2 = corners.map(|c| c.map_or(el2.spring.stiffness, |c| el2.stiffness(c)));
    let k = match (el1.modulus, el2.modulus) {
        (Some(m1), Some(m2)) => m1 / (m1 + m2),
        // Flesh set per cylinder (all alike) on either side: by the mean cylinders (summed
        // over the facet's corners as the paper's α kA + β kB + γ kC).
        _ => {
            let k1 = el1.spring.stiffness;
            k1 / (k1 + (0..3).map(|j| bary[j] * el2.spring.stiffness).sum::<f64>())
        }
    };
    // P moves to Mc along its own spring.
    let frac_mc = k + (1.0 - k) * f;
    let len = frac_mc * rest;
    let mc = anchor + (p - anchor) * frac_mc;
    // Held against the other surface, each spring's end moves with that surface: the
    // cylinder's own speed is absorbed (an inelastic contact of its mass).
    let axis_p = (p - anchor) / rest.max(1e-300);
    let rate = (point_velocity(&bodies[b2], e2, &mc) - at.v_anchor1).dot(&axis_p);
    // The facet's unit normal, turned towards P's body (its sign does not matter to the
    // corners' move below: `need` and `denom` both change sign with it).
    let normal = {
        let rest_v = &bodies[b2].shape.rest_vertices[e2];
        let [a, b, c] = tri.map(|v| at.w2.transform_point(&rest_v[v as usize]));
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
    // A, B, C move along their axes, in proportion to their compliance, so that the facet
    // passes through Mc (not for a segment wholly inside: its facet is only where it would
    // leave).
    let mut moves = [None; 3];
    if !o.wholly {
        let i_pt = anchor + (p - anchor) * f;
        // Mc's speed against the corners' anchor (the same for all three).
        let relative = point_velocity(&bodies[b1], e1, &mc) - at.v_anchor2;
        let (mut rates, mut denom) = ([0.0; 3], 0.0);
        for j in 0..3 {
            if let Some(cj) = corners[j] {
                let u = at.w2.rot * el2.axes[cj];
                rates[j] = relative.dot(&u);
                denom += bary[j] * bary[j] * normal.dot(&u) / k2[j];
            }
        }
        let need = normal.dot(&(mc - i_pt));
        if denom.abs() > 1e-300 {
            let s = need / denom;
            for j in 0..3 {
                if let Some(cj) = corners[j] {
                    let d = s * bary[j] / k2[j];
                    moves[j] = Some((cj as u32, (el2.rest[cj] + d).max(0.0), rates[j]));
                }
            }
        }
    }
    SpringHit {
        job,
        contact: FleshContact {
            p: (b1, e1, i),
            q: (b2, e2),
            point: mc,
            force: Vec3::zeros(),
            depth: (1.0 - f) * rest,
            x_p: rest - len,
            normal,
            grad,
            moment,
            entry: o.entry,
        },
        len,
        rate,
        corners: moves,
    }
}
