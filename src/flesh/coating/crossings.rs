//! Where elements cross at rest (the coating's check that none do).

use super::*;
use crate::collision::{segment_inside, KnownWinding, SegmentScratch, SLOPE_COS_MIN};

/// An overlap below this (m) is a spring that starts on the other envelope, not a contact.
const MIN_OVERLAP: f64 = 1e-7;

/// A spring of one element that lies partly inside another element's envelope at rest.
#[derive(Clone, Copy, Debug)]
pub struct Crossing {
    pub element: usize,
    pub cylinder: usize,
    pub other: usize,
    /// Where along the spring (anchor → sample point, 0..1) it would enter if it went straight
    /// in (0: wholly inside).
    pub fraction: f64,
}

/// Every spring (anchor → sample point) of each element that lies partly inside the envelope of
/// another element it may touch (`pairs`, less the frame pairs `ignored`) in the rest pose. The
/// others (on one rigid body, or adjacent links at the default setting) never meet in a contact
/// and may overlap.
pub fn rest_crossings(
    model: &Model,
    elements: &[Element],
    world: &[Pose],
    pairs: SelfCollision,
    ignored: &[(usize, usize)],
) -> Vec<Crossing> {
    let placed: Vec<(Vec<Vec3>, Vec3, Vec<Vec3>)> = elements
        .iter()
        .map(|e| {
            let p = world[e.frame];
            let samples: Vec<Vec3> = (0..e.cylinders())
                .map(|i| p.transform_point(&e.point(i, e.rest[i])))
                .collect();
            let mut verts = samples.clone();
            verts.push(p.transform_point(&e.ends[0]));
            verts.push(p.transform_point(&e.ends[1]));
            (samples, p.transform_point(&e.anchor), verts)
        })
        .collect();
    let triangles: Vec<Vec<[u32; 3]>> = elements.iter().map(|e| e.envelope_triangles()).collect();
    let envelopes: Vec<Option<Envelope>> = triangles
        .iter()
        .zip(&placed)
        .map(|(t, (_, _, v))| Envelope::new(v, t).ok())
        .collect();
    let mut scratch = SegmentScratch::default();
    // The springs' boxes, anchor included (an anchor away from the skin, at a centre of
    // gravity outside the geometry, has springs through whatever lies between).
    let boxes: Vec<Aabb> = placed
        .iter()
        .map(|(_, anchor, v)| {
            let b = Aabb::of_points(v);
            Aabb {
                min: b.min.inf(anchor),
                max: b.max.sup(anchor),
            }
        })
        .collect();
    let mut out = Vec::new();
    for a in 0..elements.len() {
        for b in 0..elements.len() {
            let (fa, fb) = (elements[a].frame, elements[b].frame);
            if !pairs.allows(model, fa, fb)
                || ignored.contains(&(fa.min(fb), fa.max(fb)))
                || !boxes[a].intersects(&boxes[b])
            {
                continue;
            }
            let Some(env) = &envelopes[b] else { continue };
            let (samples, anchor, _) = &placed[a];
            let verts = &placed[b].2;
            for (i, p) in samples.iter().enumerate() {
                // The contacts' own test (`segment_inside`, as the narrow phase calls it), so
                // that what is clear here makes no contact at the first step. The first
                // crossing alone missed a spring wholly inside the other (iCub reduced's hand
                // in its thigh: contacts 14.6 mm deep at t = 0 with none reported here, its
                // elbow thrown at 98 rad/s in the first step). A spring that starts on the
                // other envelope (a shared anchor) and leaves it only touches it.
                let overlap = segment_inside(
                    env,
                    &triangles[b],
                    |v| verts[v as usize],
                    anchor,
                    p,
                    SLOPE_COS_MIN,
                    None,
                    &mut KnownWinding::default(),
                    &mut scratch,
                );
                let Some(o) = overlap else { continue };
                if (1.0 - o.outside) * (p - anchor).norm() > MIN_OVERLAP {
                    out.push(Crossing {
                        element: a,
                        cylinder: i,
                        other: b,
                        fraction: o.outside,
                    });
                }
            }
        }
    }
    out
}
