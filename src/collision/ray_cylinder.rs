//! Rays against parry's cylinders in closed form. parry casts them by GJK on the support map
//! (`minkowski_ray_cast`), which was most of a coating's time on primitive robots (the
//! sample rays and the area patches' sub-rays all end on the links' cylinders).

use parry3d_f64::math::{Pose as PPose, Vector as PVec};
use parry3d_f64::query::Ray;
use parry3d_f64::shape::Cylinder;

/// The first hit within `max` of `ray` (world) on the solid cylinder `c` at `pose`, and the
/// outward normal there (world; zero where the ray starts inside, as parry gives it).
pub(super) fn cast(pose: &PPose, c: &Cylinder, ray: &Ray, max: f64) -> Option<(f64, PVec)> {
    let local = ray.inverse_transform_by(pose);
    let (o, d) = (local.origin, local.dir);
    let (r, h) = (c.radius, c.half_height);
    // Across the axis (y): the interval inside the infinite cylinder, and the side's normal
    // where it enters.
    let a = d.x * d.x + d.z * d.z;
    let b = o.x * d.x + o.z * d.z;
    let q = o.x * o.x + o.z * o.z - r * r;
    let (mut t_in, mut t_out, mut normal) = if a <= 1e-300 {
        if q > 0.0 {
            return None;
        }
        (f64::NEG_INFINITY, f64::INFINITY, PVec::ZERO)
    } else {
        let disc = b * b - a * q;
        if disc < 0.0 {
            return None;
        }
        let s = disc.sqrt();
        let t0 = (-b - s) / a;
        let side = PVec::new(o.x + t0 * d.x, 0.0, o.z + t0 * d.z) / r;
        (t0, (-b + s) / a, side)
    };
    // Along the axis: the slab between the two caps.
    if d.y.abs() <= 1e-300 {
        if o.y.abs() > h {
            return None;
        }
    } else {
        let (ta, tb) = ((-h - o.y) / d.y, (h - o.y) / d.y);
        let (enter, exit, cap) = if d.y > 0.0 {
            (ta, tb, PVec::new(0.0, -1.0, 0.0))
        } else {
            (tb, ta, PVec::new(0.0, 1.0, 0.0))
        };
        if enter > t_in {
            t_in = enter;
            normal = cap;
        }
        t_out = t_out.min(exit);
    }
    if t_in > t_out || t_out < 0.0 {
        return None;
    }
    if t_in <= 0.0 {
        return Some((0.0, PVec::ZERO));
    }
    (t_in <= max).then(|| (t_in, pose.rotation * normal))
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry3d_f64::query::RayCast;

    /// Against parry's own (GJK) cast, over rays from every side, through the caps, the side
    /// and the rim, and rays that miss: the same hits; parry's times of impact within 1e-6 of
    /// ours (its GJK's are off by about 1e-8 here); ours on the face to 1e-9, with the face's
    /// own normal (parry's are off by up to about 1e-4).
    #[test]
    fn the_closed_form_agrees_with_parrys_cast() {
        let c = Cylinder::new(0.3, 0.1);
        let pose = PPose::from_parts(
            PVec::new(0.1, -0.2, 0.05),
            parry3d_f64::math::Rot3::from_euler(glamx::EulerRot::XYZ, 0.3, -0.7, 1.1),
        );
        let (mut hits, mut misses) = (0, 0);
        let mut seed = 12345u64;
        let mut rand = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for _ in 0..20000 {
            let from = PVec::new(rand(), rand(), rand()) * 1.0;
            let to = pose.translation + PVec::new(rand(), rand(), rand()) * 0.35;
            let dir = (to - from).normalize();
            let ray = Ray::new(from, dir);
            let ours = cast(&pose, &c, &ray, 10.0);
            let theirs = c.cast_ray_and_get_normal(&pose, &ray, 10.0, true);
            match (ours, theirs) {
                (None, None) => misses += 1,
                (Some((t, n)), Some(hit)) => {
                    hits += 1;
                    assert!((t - hit.time_of_impact).abs() < 1e-6, "{t} against {hit:?}");
                    if t == 0.0 {
                        continue;
                    }
                    // Ours is the face's own normal where the ray lands: radial on the side,
                    // along the axis on a cap (either on the rim).
                    let p = pose.inverse_transform_point(ray.point_at(t));
                    let nl = pose.rotation.inverse() * n;
                    let radial = PVec::new(p.x, 0.0, p.z) / 0.1;
                    let on_side = ((p.x * p.x + p.z * p.z).sqrt() - 0.1).abs() < 1e-9;
                    let on_cap = (p.y.abs() - 0.3).abs() < 1e-9;
                    let side_ok = on_side && (nl - radial).length() < 1e-9;
                    let cap_ok =
                        on_cap && (nl - PVec::new(0.0, p.y.signum(), 0.0)).length() < 1e-12;
                    assert!(side_ok || cap_ok, "{nl:?} at {p:?}");
                    // parry's (GJK) normals are within 1e-3 of it, off the rim.
                    assert!(
                        (on_side && on_cap) || (n - hit.normal).length() < 1e-3,
                        "{n:?} against {hit:?}"
                    );
                }
                (a, b) => {
                    // Grazing rays: within parry's tolerance of the surface.
                    let t = a.map(|x| x.0).or(b.map(|h| h.time_of_impact)).unwrap();
                    let p = pose.inverse_transform_point(ray.point_at(t));
                    let off = ((p.x * p.x + p.z * p.z).sqrt() - 0.1)
                        .abs()
                        .min((p.y.abs() - 0.3).abs());
                    assert!(off < 1e-7, "{a:?} against {b:?}");
                }
            }
        }
        assert!(hits > 5000 && misses > 2000, "{hits} hits, {misses} misses");
    }
}
