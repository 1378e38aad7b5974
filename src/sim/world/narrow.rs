//! Stage 4's narrow phase: which springs' rest segments enter which other rest envelopes, and
//! how far (the tests that depend on the links' poses only), with the facets near each
//! segment kept across steps.

use super::*;

/// The floor of |cos| in the overlap's slope (n / |cos| per facet crossed): only keeps a segment
/// parallel to a facet finite. The overlap itself is not floored, so a floor that bites makes
/// the push less than the overlap's gradient: energy from nowhere as a grazing segment goes in,
/// at any step size. Measured on solo12 dropped for 0.6 s: with the obstacles' 0.25, 10 845
/// forced steps of 27 900; 0.02, 485 of 2 763; 1e-3, 2 of 1 968.
const SLOPE_COS_MIN: f64 = 1e-3;

/// Pairs of elements at which the narrow phase takes two threads: below, one is faster (a
/// join costs microseconds; the demo's whole step is about 20).
pub(super) const PARALLEL_JOBS: usize = 8;

/// How far (m, in each coordinate of the other element's frame) the facets kept for a segment
/// reach around it. The facets stay good while both its ends stay within half of this of where
/// they were gathered: at rest for many steps, a limb at 1 m/s against its body for one.
const NEAR_MARGIN: f64 = 2e-3;

/// The most facets kept for one segment (more than these are gathered again at each test).
const SLOT_FACETS: usize = 14;

/// Kept facets per spring: one for each of the last two envelopes it was tested against.
pub(super) const SLOTS_PER_SPRING: usize = 2;

/// What the narrow phase found for one spring: P's rest segment against the other element's
/// rest envelope (see [`crate::collision::segment_inside`]), `grad` and `moment` in the world.
#[derive(Clone, Copy, Debug)]
pub(super) struct SpringHit {
    pub job: u32,
    pub i: u32,
    pub f: f64,
    pub bary: [f64; 3],
    pub tri: [u32; 3],
    pub grad: Vec3,
    pub moment: Vec3,
    pub wholly: bool,
    pub entry: f64,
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
    } = s;
    for &i in candidates.iter() {
        // Narrow phase in e2's frame: the segment's box against the envelope's (tight there:
        // most candidates stop here), then the facets near it (kept from an earlier step, or
        // from the envelope's BVH) give the facets crossed and Möller–Trumbore their fractions
        // and barycentrics.
        let iu = i as usize;
        let (a_2, p_2) = (
            to_2.transform_point(&el.anchor),
            to_2.transform_point(&el.point(iu, el.rest[iu])),
        );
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
        let Some(o) = crate::collision::segment_inside(
            env,
            &body.shape.envelope[e2],
            |v| rest_v[v as usize],
            &a_2,
            &p_2,
            SLOPE_COS_MIN,
            Some(facets),
            segment,
        ) else {
            continue;
        };
        let grad = w2.rot * o.grad;
        hits.push(SpringHit {
            job,
            i,
            f: o.outside,
            bary: o.bary,
            tri: o.triangle,
            grad,
            moment: w2.rot * o.moment + w2.trans.cross(&grad),
            wholly: o.wholly,
            entry: o.entry,
        });
    }
}
