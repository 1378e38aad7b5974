//! Where elements cross at rest (the coating's check that none do).

use super::*;

/// A spring of one element that crosses another element's envelope at rest.
#[derive(Clone, Copy, Debug)]
pub struct Crossing {
    pub element: usize,
    pub cylinder: usize,
    pub other: usize,
    /// Where along the spring (anchor → sample point, 0..1) it first enters.
    pub fraction: f64,
}

/// Every spring (anchor → sample point) of each element that crosses the envelope of another
/// element it may touch (`pairs`, less the frame pairs `ignored`) in the rest pose. The others
/// (on one rigid body, or adjacent links at the default setting) never meet in a contact and
/// may overlap.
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
    let envelopes: Vec<Option<Envelope>> = elements
        .iter()
        .zip(&placed)
        .map(|(e, (_, _, v))| Envelope::new(v, &e.envelope_triangles()).ok())
        .collect();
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
            for (i, p) in samples.iter().enumerate() {
                // A spring that starts on the other envelope (a shared anchor) only touches it.
                if let Some(fraction) = env.segment_crossing(anchor, p).filter(|f| *f > 1e-9) {
                    out.push(Crossing {
                        element: a,
                        cylinder: i,
                        other: b,
                        fraction,
                    });
                }
            }
        }
    }
    out
}
