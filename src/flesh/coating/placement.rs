//! Where a tube's rings stand along it: at Chebyshev spacing, or where the link's radius
//! changes (chosen among twice as many candidates). Its sample directions stay evenly round it
//! (placed by the shape too, they broke the contacts' passivity: docs/flesh.md).

use super::tube::Tube;
use crate::dynamics::spatial::Vec3;

/// Where a tube's rings stand (see `fit_rays`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Placement {
    /// At Chebyshev spacing.
    Even,
    /// Where the radius changes.
    Rings,
}

impl Placement {
    /// Its name in `coat --json` (`placement`).
    pub(super) fn name(&self) -> &'static str {
        match self {
            Self::Even => "even",
            Self::Rings => "rings_fitted",
        }
    }
}

/// Rings fitted to the shape are chosen among this many candidates between each two
/// Chebyshev positions (plus one).
const CANDIDATES: usize = 2;

/// The rays of rings at `along` (shares of the tube's extent), each ring's centre moved by
/// `Tube::recentre`: the centres, and the radii along `dirs` ring-major (NaN where nothing was
/// found).
fn cast_rings(t: &Tube, along: &[f64], dirs: &[Vec3]) -> (Vec<Vec3>, Vec<f64>) {
    let mut centres = Vec::with_capacity(along.len());
    let mut radii = Vec::with_capacity(along.len() * dirs.len());
    for f in along {
        let c = t.recentre(
            t.origin + t.axis * (t.t_min + f * (t.t_max - t.t_min)),
            dirs,
        );
        centres.push(c);
        for d in dirs {
            radii.push(t.ray(&c, d).unwrap_or_else(|| t.nearest_along(&c, d)));
        }
    }
    (centres, radii)
}

/// Chebyshev spacing of `rings` rings at fractional index `x`: rings crowd towards the ends,
/// where the radius changes fastest (caps, end faces), the first and last close to the ends.
fn chebyshev(x: f64, rings: usize) -> f64 {
    0.5 * (1.0 - (std::f64::consts::PI * (x + 0.5) / rings as f64).cos())
}

/// `count` of `m` candidates along the tube kept: the first and the last, then, one at a time,
/// the one that most misses the net the kept ones make, `miss(a, c, b)` for candidate `c`
/// between kept neighbours `a < c < b`. Ties go to the lower index. Sorted.
fn place(m: usize, count: usize, miss: impl Fn(usize, usize, usize) -> f64) -> Vec<usize> {
    // A gap between kept neighbours: (a, b, its worst candidate and how much that misses).
    type Gap = (usize, usize, Option<(f64, usize)>);
    let worst = |a: usize, b: usize| -> Option<(f64, usize)> {
        (a + 1..b)
            .map(|c| (miss(a, c, b), c))
            .fold(None, |best, x| match best {
                Some(b) if b.0 >= x.0 => Some(b),
                _ => Some(x),
            })
    };
    let mut kept = vec![0, m - 1];
    let mut gaps: Vec<Gap> = vec![(0, m - 1, worst(0, m - 1))];
    while kept.len() < count.min(m) {
        let Some(g) = (0..gaps.len())
            .filter_map(|g| gaps[g].2.map(|w| (g, w.0)))
            .fold(None, |best: Option<(usize, f64)>, x| match best {
                Some(b) if b.1 >= x.1 => Some(b),
                _ => Some(x),
            })
            .map(|(g, _)| g)
        else {
            break;
        };
        let (a, b, Some((_, c))) = gaps[g] else { break };
        kept.push(c);
        gaps[g] = (a, c, worst(a, c));
        gaps.insert(g + 1, (c, b, worst(c, b)));
    }
    kept.sort_unstable();
    kept
}

/// The root mean square over `i < n` of how far point `c` lies from the segment `a`–`b`
/// (`p(i)` gives the three): how far a candidate ring's hits lie from the skin's net without it.
fn rms_miss(n: usize, p: impl Fn(usize) -> (Vec3, Vec3, Vec3)) -> f64 {
    let sum: f64 = (0..n)
        .map(|i| {
            let (c, a, b) = p(i);
            let ab = b - a;
            let s = ((c - a).dot(&ab) / ab.norm_squared().max(1e-300)).clamp(0.0, 1.0);
            (c - (a + ab * s)).norm_squared()
        })
        .sum();
    (sum / n.max(1) as f64).sqrt()
}

/// A tube's sample directions (evenly round it) and rings: at Chebyshev spacing, or, placed by
/// the shape (an automatic tube whose `placement` says so), `rings` of the candidates at
/// `CANDIDATES` between each two Chebyshev positions, each time the one whose hits lie farthest
/// from the net of those kept (root mean square over the directions, times the share of the
/// tube the gap spans): rings where the radius changes (a flange's step, a housing's edge).
/// The directions, the ring centres and the radii, ring-major.
pub(super) fn fit_rays(t: &Tube, rings: usize, samples: usize) -> (Vec<Vec3>, Vec<Vec3>, Vec<f64>) {
    let dirs: Vec<Vec3> = (0..samples)
        .map(|k| {
            let a = k as f64 * std::f64::consts::TAU / samples as f64;
            t.u * a.cos() + t.w * a.sin()
        })
        .collect();
    // (`refine_tube` fits only automatic tubes: a coating file's rings stay where it set them.)
    if t.placement == Placement::Even || rings < 2 {
        let cheb: Vec<f64> = (0..rings).map(|r| chebyshev(r as f64, rings)).collect();
        let (c, r) = cast_rings(t, &cheb, &dirs);
        return (dirs, c, r);
    }
    let along: Vec<f64> = (0..CANDIDATES * (rings - 1) + 1)
        .map(|j| chebyshev(j as f64 / CANDIDATES as f64, rings))
        .collect();
    let (c, r) = cast_rings(t, &along, &dirs);
    let k = dirs.len();
    // NaN radii (nothing found) at the centre.
    let p = |j: usize, i: usize| {
        c[j] + dirs[i] * Some(r[j * k + i]).filter(|x| x.is_finite()).unwrap_or(0.0)
    };
    let picked = place(along.len(), rings, |a, j, b| {
        rms_miss(k, |i| (p(j, i), p(a, i), p(b, i))) * (along[b] - along[a])
    });
    let centres = picked.iter().map(|&j| c[j]).collect();
    let radii = picked
        .iter()
        .flat_map(|&j| r[j * k..(j + 1) * k].iter().copied())
        .collect();
    (dirs, centres, radii)
}

#[cfg(test)]
mod tests {
    use super::{place, rms_miss};
    use crate::dynamics::spatial::Vec3;

    /// Along a tube whose radius steps from 1 to 2 between candidates 9 and 10 of 21, the two
    /// rings added to the ends stand on either side of the step, where the net of four rings is
    /// then exact; evenly spaced rings (0, 7, 14, 20) would bridge the step with a cone.
    #[test]
    fn rings_go_to_either_side_of_a_step() {
        let radius = |j: usize| if j < 10 { 1.0 } else { 2.0 };
        let point = |j: usize| Vec3::new(radius(j), 0.0, 0.05 * j as f64);
        let miss = |a: usize, c: usize, b: usize| {
            rms_miss(1, |_| (point(c), point(a), point(b))) * (b - a) as f64
        };
        let kept = place(21, 4, miss);
        assert_eq!(kept, vec![0, 9, 10, 20]);
        // The net through them misses no candidate.
        for c in 1..20 {
            let (a, b) = if c < 9 { (0, 9) } else { (10, 20) };
            assert!(c == 9 || c == 10 || miss(a, c, b) < 1e-12, "{c}");
        }
    }

    /// The miss is the distance to the segment: a point beside it, one beyond its end.
    #[test]
    fn the_miss_is_the_distance_to_the_segment() {
        let (a, b) = (Vec3::zeros(), Vec3::new(2.0, 0.0, 0.0));
        let beside = rms_miss(1, |_| (Vec3::new(0.5, 0.3, 0.4), a, b));
        assert!((beside - 0.5).abs() < 1e-15, "{beside}");
        let beyond = rms_miss(1, |_| (Vec3::new(3.0, 4.0, 0.0), a, b));
        assert!((beyond - 17f64.sqrt()).abs() < 1e-15, "{beyond}");
        let both = rms_miss(2, |i| {
            (
                if i == 0 {
                    Vec3::new(1.0, 3.0, 0.0)
                } else {
                    Vec3::new(1.0, 4.0, 0.0)
                },
                a,
                b,
            )
        });
        assert!((both - 12.5f64.sqrt()).abs() < 1e-15, "{both}");
    }
}
