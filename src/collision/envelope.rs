//! Segments against closed envelopes (an element's skin placed in the world): the first
//! facet a spring's segment crosses, and how much of the segment lies inside (the overlap of
//! flesh against flesh, with its derivatives).

use super::{segment_ray, to_parry, Aabb, ShapeError};
use crate::dynamics::spatial::Vec3;
use parry3d_f64::math::{Pose as PPose, Vector as PVec};
use parry3d_f64::partitioning::TraversalAction;
use parry3d_f64::query::RayCast;
use parry3d_f64::shape::TriMesh;

/// The margin of [`Envelope::facets_near`] that gathers only what a segment can cross: it
/// covers [`segment_inside`]'s 1 nm slant and rounding, and a move of half of it.
pub const TIGHT_MARGIN: f64 = 1e-8;

/// A closed triangle mesh (an element's envelope, placed in the world) for segment tests.
pub struct Envelope {
    mesh: TriMesh,
    pub aabb: Aabb,
    /// Each facet's outward unit normal (`None`: a degenerate facet), found once: the
    /// crossings read it for every facet they cross.
    normals: Vec<Option<Vec3>>,
}

impl Envelope {
    pub fn new(vertices: &[Vec3], triangles: &[[u32; 3]]) -> Result<Self, ShapeError> {
        let aabb = Aabb::of_points(vertices);
        let normals = triangles
            .iter()
            .map(|t| {
                let [u, v, w] = t.map(|i| vertices[i as usize]);
                facet_normal(&u, &v, &w)
            })
            .collect();
        let v: Vec<PVec> = vertices.iter().map(to_parry).collect();
        let mesh = TriMesh::new(v, triangles.to_vec()).map_err(ShapeError::Mesh)?;
        Ok(Self {
            mesh,
            aabb,
            normals,
        })
    }

    /// The first triangle the segment `a → b` crosses (through the mesh's BVH), if any.
    pub fn first_crossed_triangle(&self, a: &Vec3, b: &Vec3) -> Option<u32> {
        let (ray, len) = segment_ray(a, b)?;
        self.mesh
            .cast_local_ray_and_get_normal(&ray, len, false)
            .map(|hit| hit.subshape)
    }

    /// Every facet whose box, grown by `margin` on each side, the segment `a → b` passes
    /// through, into `out` (one depth-first walk of the BVH; a slab test per node). With a
    /// margin, the facets any segment within `margin` of this one (in each coordinate, at
    /// both ends) can cross: the narrow phase keeps them across steps; with [`TIGHT_MARGIN`],
    /// the facets this segment can cross.
    pub fn facets_near(&self, a: &Vec3, b: &Vec3, margin: f64, out: &mut Vec<u32>) {
        out.clear();
        let d = b - a;
        let inv = d.map(|x| 1.0 / x);
        self.mesh.bvh().traverse(|node| {
            let (lo, hi) = (node.mins(), node.maxs());
            let (mut t0, mut t1) = (0.0f64, 1.0f64);
            for k in 0..3 {
                let (l, h) = (lo[k] - margin, hi[k] + margin);
                if d[k] == 0.0 {
                    if a[k] < l || a[k] > h {
                        return TraversalAction::Prune;
                    }
                    continue;
                }
                let (u, v) = ((l - a[k]) * inv[k], (h - a[k]) * inv[k]);
                t0 = t0.max(u.min(v));
                t1 = t1.min(u.max(v));
            }
            if t0 > t1 {
                return TraversalAction::Prune;
            }
            if let Some(leaf) = node.leaf_data() {
                out.push(leaf);
            }
            TraversalAction::Continue
        });
    }

    /// Where the segment `a → b` first crosses the envelope, as a fraction of its length.
    pub fn segment_crossing(&self, a: &Vec3, b: &Vec3) -> Option<f64> {
        let (ray, len) = segment_ray(a, b)?;
        self.mesh
            .cast_ray(&PPose::IDENTITY, &ray, len, false)
            .map(|toi| toi / len)
    }
}

/// The floor of |cos| in the overlap's slope (n / |cos| per facet crossed): only keeps a segment
/// parallel to a facet finite. The overlap itself is not floored, so a floor that bites makes
/// the push less than the overlap's gradient: energy from nowhere as a grazing segment goes in,
/// at any step size. Measured on solo12 dropped for 0.6 s: with the obstacles' 0.25, 10 845
/// forced steps of 27 900; 0.02, 485 of 2 763; 1e-3, 2 of 1 968. At 1e-3 it still bit where
/// simple_humanoid's 0.69 m torso spring slid along a facet of its shin's envelope: the overlap
/// grew 4.3 times faster than its floored slope said, 3.7 mJ from nowhere in each 1 µs step,
/// 25 steps forced (a throwaway check of each contact's change against its rate); at 1e-4 none.
pub const SLOPE_COS_MIN: f64 = 1e-4;

/// How a segment `a → p` lies inside a closed envelope (its facets `triangles` over vertices
/// `vertex(i)`, with the BVH `env`), from the first facet it crosses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Overlap {
    /// The fraction of `a → p` that is not inside the envelope (so `(1 − outside) |p − a|` is
    /// the overlap): where the segment would enter if it went straight in.
    pub outside: f64,
    /// The barycentric coordinates and the facet of the first crossing.
    pub bary: [f64; 3],
    pub triangle: [u32; 3],
    /// How fast the overlap grows as the envelope moves (in its frame): the sum over the facets
    /// crossed of the outward unit normal over |cos| (the cosine floored at `cos_min`).
    pub grad: Vec3,
    /// How fast it grows as the envelope turns (in its frame, about its origin): the sum over
    /// the facets crossed of the crossing point × its term of `grad`. A force pair along
    /// `grad` then has this moment: applied at the crossings, where the overlap changes, not
    /// at one point of the segment (that gave the pair a torque that did work: energy from
    /// nowhere as two links turned against each other).
    pub moment: Vec3,
    /// The segment crosses nothing and lies wholly inside: `bary` and `triangle` are where
    /// it would leave, going on past `p`.
    pub wholly: bool,
    /// The fraction of `a → p` where the segment is first inside (0 when `a` is): whether the
    /// other surface has reached a point of the segment (a rigid kernel's) even where the
    /// envelope is thinner than the overlap needed to reach it (a plate the segment passes
    /// through).
    pub entry: f64,
}

/// One crossing of a segment with an envelope: its fraction along the segment, barycentric
/// coordinates and facet, the facet's outward unit normal, and +1 leaving / −1 entering.
pub type Crossing = (f64, [f64; 3], [u32; 3], Vec3, f64);

/// What [`segment_inside`] needs between calls: the facets along a segment and every one it
/// crosses (reserve them once: the walks then allocate nothing).
#[derive(Default)]
pub struct SegmentScratch {
    pub facets: Vec<u32>,
    pub hits: Vec<Crossing>,
}

/// A point's winding number about an envelope, known from an earlier test of a segment ending
/// there (a fact about the fixed rest envelope, true however long ago it was found). The next
/// test of a segment ending near it counts the crossings of the short path between the two
/// ends instead of casting a ray out of the envelope's box: a spring beside another link
/// inside its box (a forearm by a chest) asks for it at every step, and the ray through a
/// fine envelope was most of such a test (iCub reduced's drop, callgrind).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct KnownWinding {
    /// The point (with [`segment_inside`]'s slant) and its winding number; `None` unknown.
    pub at: Option<(Vec3, f64)>,
    /// The facets given to the test hold every one the path from `at` to the new end can
    /// cross (else the BVH is walked along it).
    pub near_covers: bool,
}

/// The outward unit normal of the facet `u, v, w` (wound outward), `None` when it has no area.
fn facet_normal(u: &Vec3, v: &Vec3, w: &Vec3) -> Option<Vec3> {
    (v - u).cross(&(w - u)).try_normalize(1e-300)
}

/// The crossings of the ray from `p` along `unit` out of the envelope's box, in order, into
/// `kept` (returns how many, and the signs summed over all of them: `p`'s winding number).
fn crossings_beyond(
    env: &Envelope,
    triangles: &[[u32; 3]],
    vertex: &impl Fn(u32) -> Vec3,
    p: &Vec3,
    unit: &Vec3,
    scratch: &mut SegmentScratch,
    kept: &mut [Crossing; MAX_CROSSINGS],
) -> (usize, f64) {
    let reach = (env.aabb.max - env.aabb.min).norm();
    let beyond = p + unit * reach;
    crossings(env, triangles, vertex, p, &beyond, None, scratch, kept)
}

/// The crossings of `a → p` with the envelope, in order, into `kept` (returns how many, at
/// most `MAX_CROSSINGS`, and the signs summed over all of them). Crossings within 1e-9 of each
/// other are one point found on several facets (an edge, a vertex): it enters or leaves by the
/// sum of their signs, and is none when they cancel (the segment grazing a ridge or a valley);
/// each kept crossing is its first facet of the winning sign. Whether a crossing enters or
/// leaves is read from its facet's winding (outward). Every facet crossed is counted, however
/// many: with the first eight found kept (in the BVH's order, not the segment's), a ray out
/// through a folded trunk (HyQ's) summed to a winding number that came and went as the legs
/// moved, and a leg's springs were wholly inside it and then not, 8–13 J at once at every step
/// size (19 forced steps, measured).
#[allow(clippy::too_many_arguments)]
fn crossings(
    env: &Envelope,
    triangles: &[[u32; 3]],
    vertex: &impl Fn(u32) -> Vec3,
    a: &Vec3,
    p: &Vec3,
    given: Option<&[u32]>,
    scratch: &mut SegmentScratch,
    kept: &mut [Crossing; MAX_CROSSINGS],
) -> (usize, f64) {
    let SegmentScratch { facets, hits } = scratch;
    let facets: &[u32] = match given {
        Some(f) => f,
        None => {
            env.facets_near(a, p, TIGHT_MARGIN, facets);
            facets
        }
    };
    let d = p - a;
    hits.clear();
    for &t in facets {
        let tri = triangles[t as usize];
        let [u, v, w] = tri.map(vertex);
        if let Some((f, bary)) = segment_triangle(a, p, &u, &v, &w) {
            let Some(normal) = env.normals[t as usize] else {
                continue;
            };
            hits.push((f, bary, tri, normal, normal.dot(&d).signum()));
        }
    }
    hits.sort_unstable_by(|x, y| x.0.total_cmp(&y.0).then(x.2.cmp(&y.2)));
    let (mut m, mut i, mut winding) = (0, 0, 0.0);
    while i < hits.len() {
        let mut j = i + 1;
        while j < hits.len() && hits[j].0 <= hits[i].0 + 1e-9 {
            j += 1;
        }
        let net: f64 = hits[i..j].iter().map(|h| h.4).sum();
        if let Some(h) = hits[i..j]
            .iter()
            .find(|h| net != 0.0 && h.4 == net.signum())
        {
            winding += h.4;
            if m < MAX_CROSSINGS {
                kept[m] = *h;
                m += 1;
            }
        }
        i = j;
    }
    (m, winding)
}

/// The part of the segment `a → p` inside the envelope: the length of the stretches between
/// where it enters and where it leaves (through a chamfered corner, past a thin part, a few
/// times at most: the envelopes are near convex), with `a` inside when the first crossing
/// leaves, and all of it when it crosses nothing but `p` is inside. Entering and leaving are
/// read from the facets' winding, not from the crossings' order: a segment grazing a ridge
/// crosses two facets at one point, in and out, and taking crossings by turns after dropping
/// one of the two as an edge's double made the overlap jump (Bolt's drop: a spring's overlap
/// 1.8 → 9.5 cm in a 1 µs step, +0.48 J, at every step size); a segment that went wholly
/// inside had no overlap at all (G1's hand: 3.2 cm of 3.2 to none and back, 3.7 J). So the
/// overlap is continuous as the shapes move: a corner reaching the segment starts it at 0,
/// not at its distance to `p`. `None` when the segment is wholly outside. `near`, when given,
/// holds every facet the segment can cross (from [`Envelope::facets_near`] about a segment
/// within its margin): they are tested instead of walking the BVH, with the same result.
/// `known` is `p`'s winding number where an earlier test found it, and becomes this test's
/// (see [`KnownWinding`]; the same result with it or without).
#[allow(clippy::too_many_arguments)]
pub fn segment_inside(
    env: &Envelope,
    triangles: &[[u32; 3]],
    vertex: impl Fn(u32) -> Vec3,
    a: &Vec3,
    p: &Vec3,
    cos_min: f64,
    near: Option<&[u32]>,
    known: &mut KnownWinding,
    scratch: &mut SegmentScratch,
) -> Option<Overlap> {
    // Every crossing, in order along the segment, from one walk of the BVH (it was one
    // best-first ray cast per crossing, 2 to 7 of them: most of flesh-on-flesh's time in a
    // pile of bricks). The segment is tested 1 nm off where it is, along a fixed slant: a
    // segment that lies in a facet's plane or passes through an edge (as the springs of a leg
    // turning about an axis in its base's side face do, step after step) is then on one side
    // of it, not left to rounding. (Rounding alone decided whether such a spring of a
    // quadruped's leg crossed a chamfer's edge: a 16 mm overlap came and went, 6e-3 J at every
    // step size, measured.)
    let jitter = Vec3::new(0.57, 0.61, 0.55) * 1e-9;
    let (a, p) = (&(a + jitter), &(p + jitter));
    let d = p - a;
    let unit = d.try_normalize(1e-300)?;
    let mut kept = [(0.0, [0.0; 3], [0u32; 3], Vec3::zeros(), 0.0); MAX_CROSSINGS];
    let (m, _) = crossings(env, triangles, &vertex, a, p, near, scratch, &mut kept);
    // `p`'s winding number from the known one, when there is one.
    let prior = *known;
    let from_known = |scratch: &mut SegmentScratch| -> Option<f64> {
        let (at, number) = prior.at?;
        if at == *p {
            return Some(number);
        }
        let path = if prior.near_covers { near } else { None };
        let mut tmp = [(0.0, [0.0; 3], [0u32; 3], Vec3::zeros(), 0.0); MAX_CROSSINGS];
        // Each crossing on the way out (+1) leaves one layer.
        Some(number - crossings(env, triangles, &vertex, &at, p, path, scratch, &mut tmp).1)
    };
    if m == 0 {
        // Wholly inside or wholly outside: inside if its winding number is, the crossings'
        // signs summed going on from `p` out of the envelope's box. All of it overlaps then,
        // and stays so as it moves (no push: the overlap's gradient is zero). (By the first
        // crossing's sign instead, a spring beside a fold of the envelope, where the first
        // crossing lies, came and went whole: Talos's gripper, 1.45 J at once at every step
        // size, 355 forced steps, measured.)
        if !(env.aabb.contains(a) && env.aabb.contains(p)) {
            // Outside the box at one end and crossing nothing: outside at both.
            known.at = Some((*p, 0.0));
            return None;
        }
        if let Some(w) = from_known(scratch) {
            known.at = Some((*p, w));
            if w <= 0.0 {
                return None;
            }
        }
        // Inside (or not known): the ray out gives where it would leave.
        let (m, winding) = crossings_beyond(env, triangles, &vertex, p, &unit, scratch, &mut kept);
        debug_assert!(known.at.is_none_or(|(at, w)| at != *p || w == winding));
        known.at = Some((*p, winding));
        let &(_, bary, tri, _, _) = kept[..m].iter().find(|h| h.4 > 0.0)?;
        return (winding > 0.0).then_some(Overlap {
            outside: 0.0,
            bary,
            triangle: tri,
            grad: Vec3::zeros(),
            moment: Vec3::zeros(),
            wholly: true,
            entry: 0.0,
        });
    }
    let kept = &kept[..m];
    let &(_, bary, tri, _, _) = kept.first()?;
    // Inside at `a` as many times as the crossings leave more often than they enter before
    // any point (never negative); then inside wherever that count is positive.
    let (mut depth, mut lowest) = (0.0f64, 0.0f64);
    for h in kept {
        depth -= h.4;
        lowest = lowest.min(depth);
    }
    let mut level = -lowest;
    if level > 0.0 {
        // The anchor looks inside: its winding number, the signs summed along a ray from it
        // out of the envelope's box (through `p`), says whether it is. Where an envelope
        // folds through itself the first crossings' order lies: a spring clipping such a fold
        // from outside read leave-then-enter and went from no overlap to all of it.
        let at_p: f64 = if !env.aabb.contains(p) {
            0.0
        } else if let Some(w) = from_known(scratch) {
            w
        } else {
            let mut tail = [(0.0, [0.0; 3], [0u32; 3], Vec3::zeros(), 0.0); MAX_CROSSINGS];
            crossings_beyond(env, triangles, &vertex, p, &unit, scratch, &mut tail).1
        };
        known.at = Some((*p, at_p));
        level = at_p - depth;
    }
    let mut entry = if level > 0.0 { Some(0.0) } else { None };
    let (mut inside, mut at) = (0.0, 0.0);
    let (mut grad, mut moment) = (Vec3::zeros(), Vec3::zeros());
    for &(t, _, _, normal, sign) in kept {
        let was_inside = level > 0.0;
        if was_inside {
            inside += t - at;
        }
        level -= sign;
        if level > 0.0 && entry.is_none() {
            entry = Some(t);
        }
        at = t;
        // Each crossing where the segment goes in or out moves with the envelope by n / |cos|
        // along the segment, entering or leaving alike (the overlap grows either way as the
        // envelope moves along n). One where it stays inside (a layer of an envelope folded
        // through itself, crossed from within) moves no end of an inside stretch: counted,
        // Romeo's hip pushed its torso 23 times harder than the overlap changed, 160 W out of
        // nowhere at every step size (96 steps forced at 1 µs, measured).
        if was_inside != (level > 0.0) {
            let slope = normal / normal.dot(&unit).abs().max(cos_min);
            grad += slope;
            moment += (a + d * t).cross(&slope);
        }
    }
    if level > 0.0 {
        inside += 1.0 - at;
    }
    if inside <= 0.0 {
        return None;
    }
    Some(Overlap {
        outside: 1.0 - inside.clamp(0.0, 1.0),
        bary,
        triangle: tri,
        grad,
        moment,
        wholly: false,
        entry: entry.unwrap_or(1.0),
    })
}

/// The most crossings of one segment with one envelope that are kept for its overlap
/// (near-convex envelopes give 1 to 3; the winding number counts them all).
const MAX_CROSSINGS: usize = 8;

/// Where segment `a → b` crosses triangle `(p0, p1, p2)` (either side): the fraction along the
/// segment and the barycentric coordinates `(w0, w1, w2)` of the crossing (Möller–Trumbore).
#[inline]
pub fn segment_triangle(
    a: &Vec3,
    b: &Vec3,
    p0: &Vec3,
    p1: &Vec3,
    p2: &Vec3,
) -> Option<(f64, [f64; 3])> {
    let d = b - a;
    let e1 = p1 - p0;
    let e2 = p2 - p0;
    let h = d.cross(&e2);
    let det = e1.dot(&h);
    if det.abs() < 1e-18 {
        return None;
    }
    let inv = 1.0 / det;
    let s = a - p0;
    let u = inv * s.dot(&h);
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(&e1);
    let v = inv * d.dot(&q);
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = inv * e2.dot(&q);
    (t > 0.0 && t < 1.0).then_some((t, [1.0 - u - v, u, v]))
}

#[cfg(test)]
mod tests;
