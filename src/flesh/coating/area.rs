//! The skin area each sample stands for, so that the flesh is a material: each cylinder's
//! spring is the foundation modulus (N/m³) times that area, projected on its slanted spring.

use super::tube::Tube;
use crate::dynamics::spatial::Vec3;

/// The smallest share of the element's mean a cylinder keeps: one whose spring is almost
/// tangent to its skin (or stands for almost no area) stays a spring, not a singular one.
const MIN_WEIGHT: f64 = 1e-2;

/// Rays cast in each gap between two samples of a ring to find the surface between them.
const SUB_RAYS: usize = 8;

/// Per cylinder (ring-major), `A cos²`: the area of the geometry's surface it stands for,
/// projected on the plane normal to the surface there (`A`), times the squared cosine between
/// its spring and that normal. Pushed a depth `δ` along the surface normal, a spring of
/// stiffness `K A cos²` pushes back `K A δ` (the spring shortens `δ / cos` and its force acts
/// `cos` along the normal), so a flat face pressed `δ` into the layer carries `K A_face δ`
/// whatever the resolution.
///
/// The patch of sample `(r, k)`: along the tube, from halfway to the ring before to halfway to
/// the one after (the end rings reach the tube's ends); round it, the geometry's surface
/// between it and its neighbours, found by `SUB_RAYS` rays in each gap, each piece going to
/// whichever of the gap's two samples faces most as it does, projected on that sample's normal
/// (or, between two samples facing apart by more than 30°, split along their two faces): a
/// box's face up to its edge goes to the samples on that face, not to one round the corner.
/// An end's cap (the fan to the end point, which has no spring) is carried by its rim's
/// springs as they stand, not counted: one spring cannot stand for two faces (with the caps
/// counted on the end rings, the block's bottom face carried 1.9 times `K A d`, measured). `points` are the samples' rest points, `axes` their springs' unit axes,
/// `centres` the rings' centres and `dirs` the sample directions.
pub(super) fn projected_areas(
    t: &Tube,
    dirs: &[Vec3],
    centres: &[Vec3],
    points: &[Vec3],
    axes: &[Vec3],
) -> Vec<f64> {
    let (rings, samples) = (centres.len(), dirs.len());
    let along: Vec<f64> = centres
        .iter()
        .map(|c| (c - t.origin).dot(&t.axis))
        .collect();
    let bound = |r: usize| -> f64 {
        match r {
            0 => t.t_min.min(along[0]),
            r if r == rings => t.t_max.max(along[rings - 1]),
            r => 0.5 * (along[r - 1] + along[r]),
        }
    };
    let turn = std::f64::consts::TAU / samples as f64;
    // The skin's point along direction `d` from centre `c` (as the samples are placed), or
    // `None` where the ray finds nothing.
    let hit = |c: &Vec3, d: &Vec3| -> Option<Vec3> {
        let l = t.ray(c, d).filter(|l| l.is_finite() && *l > 0.0)?;
        let side = 1.0 + d.dot(&t.thicken).max(0.0);
        Some(t.clip(c + d * (l * t.radius_scale * side)))
    };
    let mut out = vec![0.0; rings * samples];
    let mut normals = vec![Vec3::zeros(); samples];
    for r in 0..rings {
        let length = bound(r + 1) - bound(r);
        let c = centres[r];
        let point = |k: usize| points[r * samples + k % samples];
        // Each sample's outward normal: the geometry's there, else its neighbours' chord's.
        for k in 0..samples {
            let chord = point(k + 1) - point(k + samples - 1);
            normals[k] = t
                .geometry
                .outermost_normal(&c, &dirs[k], t.reach)
                .and_then(|(_, n)| n)
                .filter(|n| n.dot(&dirs[k]) > 0.0)
                .or_else(|| t.axis.cross(&chord).try_normalize(1e-300))
                .map(|n| if n.dot(&dirs[k]) < 0.0 { -n } else { n })
                .unwrap_or(dirs[k]);
        }
        for k in 0..samples {
            let (k2, a0) = ((k + 1) % samples, k as f64 * turn);
            let mut from = point(k);
            for j in 1..=SUB_RAYS {
                let to = if j == SUB_RAYS {
                    point(k2)
                } else {
                    let a = a0 + j as f64 / SUB_RAYS as f64 * turn;
                    let d = t.u * a.cos() + t.w * a.sin();
                    hit(&c, &d).unwrap_or_else(|| {
                        let f = j as f64 / SUB_RAYS as f64;
                        point(k) * (1.0 - f) + point(k2) * f
                    })
                };
                let step = to - from;
                let piece = (t.axis * length).cross(&step);
                from = to;
                // Two samples facing apart (a box's corner between them): the piece splits
                // along their two faces (its run along each sample's tangent), so that a piece
                // across the corner counts on both faces. (Given whole to one, a box's bottom
                // at 4 × 8 lost 6.6 % of its area, measured.)
                let (t1, t2) = (t.axis.cross(&normals[k]), t.axis.cross(&normals[k2]));
                let det = t1.cross(&t2).dot(&t.axis);
                if det.abs() > 0.5 {
                    let run = step - t.axis * step.dot(&t.axis);
                    let a1 = run.cross(&t2).dot(&t.axis) / det;
                    let a2 = t1.cross(&run).dot(&t.axis) / det;
                    for (owner, a) in [(k, a1), (k2, a2)] {
                        let i = r * samples + owner;
                        let cos = axes[i].dot(&normals[owner]);
                        out[i] += length * a.abs() * cos * cos;
                    }
                    continue;
                }
                let Some(n) = piece.try_normalize(1e-300) else {
                    continue;
                };
                // The piece's normal faces out (its radial side), whichever way it ran.
                let radial = 0.5 * (normals[k] + normals[k2]);
                let n = if n.dot(&radial) < 0.0 { -n } else { n };
                let (f1, f2) = (n.dot(&normals[k]), n.dot(&normals[k2]));
                let (owner, facing) = if f1 > f2 || (f1 == f2 && 2 * j <= SUB_RAYS) {
                    (k, f1)
                } else {
                    (k2, f2)
                };
                let i = r * samples + owner;
                let cos = axes[i].dot(&normals[owner]);
                out[i] += piece.norm() * facing.max(0.0) * cos * cos;
            }
        }
    }
    out
}

/// Weights of mean 1 from `raw` (each at least `MIN_WEIGHT`), and the sum of `raw` they were
/// taken from (all 1 and the count where `raw` sums to nothing).
pub(super) fn weights(raw: &[f64]) -> (Vec<f64>, f64) {
    let n = raw.len() as f64;
    let sum: f64 = raw.iter().filter(|x| x.is_finite()).sum();
    if !(sum > 0.0) {
        return (vec![1.0; raw.len()], n);
    }
    let w: Vec<f64> = raw
        .iter()
        .map(|x| (if x.is_finite() { x * n / sum } else { 0.0 }).max(MIN_WEIGHT))
        .collect();
    // Floored, the mean is back at 1.
    let mean = w.iter().sum::<f64>() / n;
    (w.iter().map(|x| x / mean).collect(), sum)
}

#[cfg(test)]
mod tests {
    use super::weights;

    #[test]
    fn weights_have_mean_one_and_a_floor() {
        let (w, sum) = weights(&[1.0, 3.0, 0.0, 4.0]);
        assert_eq!(sum, 8.0);
        let mean = w.iter().sum::<f64>() / 4.0;
        assert!((mean - 1.0).abs() < 1e-15, "{mean}");
        assert!(w[2] > 0.0 && w[2] < 0.02, "{w:?}");
        assert!((w[1] / w[0] - 3.0).abs() < 1e-12, "{w:?}");
        let (w, sum) = weights(&[0.0, 0.0]);
        assert_eq!((w, sum), (vec![1.0, 1.0], 2.0));
    }
}
