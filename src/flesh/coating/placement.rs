//! Where a tube's rings and sample directions stand: evenly (rings at Chebyshev spacing,
//! directions evenly round), or fitted to the link's shape — rings where the radius changes,
//! directions where the cross-section turns — chosen among twice as many candidates.

use super::tube::Tube;
use crate::dynamics::spatial::Vec3;

/// Where a tube's rings and sample directions stand (see `fit_rays`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Placement {
    /// Rings at Chebyshev spacing, directions evenly round.
    Even,
    /// Rings where the radius changes, directions evenly round.
    Rings,
    /// Rings where the radius changes, directions where the cross-section turns.
    RingsAndDirections,
}

impl Placement {
    /// Its name in `coat --json` (`placement`).
    pub(super) fn name(&self) -> &'static str {
        match self {
            Self::Even => "even",
            Self::Rings => "rings_fitted",
            Self::RingsAndDirections => "rings_and_directions_fitted",
        }
    }

    /// How the coating report says it (empty for the even placement).
    pub(super) fn said(&self) -> &'static str {
        match self {
            Self::Even => "",
            Self::Rings => " (its rings placed where its radius changes)",
            Self::RingsAndDirections => {
                " (its rings placed where its radius changes, its sample directions where its \
                 cross-section turns)"
            }
        }
    }
}

/// An automatic tube's rings and sample directions are chosen among this many times their
/// number of candidates (`place`).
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

/// `count` of `m` candidates (a sequence, `cyclic` for directions round the tube) kept: `first`,
/// then, one at a time, the one that most misses the net the kept ones make, `miss(a, c, b)`
/// for candidate `c` between kept neighbours `a < c < b` (indices unwrapped: modulo `m` for a
/// cyclic sequence). Ties go to the lower index. Sorted.
fn place(
    m: usize,
    count: usize,
    first: &[usize],
    cyclic: bool,
    miss: impl Fn(usize, usize, usize) -> f64,
) -> Vec<usize> {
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
    let mut kept: Vec<usize> = first.to_vec();
    let mut gaps: Vec<Gap> = first
        .windows(2)
        .map(|w| (w[0], w[1]))
        .chain(cyclic.then(|| (first[first.len() - 1], first[0] + m)))
        .map(|(a, b)| (a, b, worst(a, b)))
        .collect();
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
        kept.push(c % m);
        gaps[g] = (a, c, worst(a, c));
        gaps.insert(g + 1, (c, b, worst(c, b)));
    }
    kept.sort_unstable();
    kept
}

/// The root mean square over `i < n` of how far point `c` lies from the segment `a`–`b`
/// (`p(i)` gives the three): how far a candidate ray's hit lies from the skin's net without it.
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

/// The point of a ray: NaN radii (nothing found) at the centre.
fn at(c: &Vec3, d: &Vec3, r: f64) -> Vec3 {
    c + d * if r.is_finite() { r } else { 0.0 }
}

/// An automatic tube's sample directions and rings fitted to its shape: `samples` of
/// `CANDIDATES × samples` directions round it (cast on the Chebyshev rings), then `rings` of
/// `CANDIDATES` between each two Chebyshev positions, each time the candidate that most misses
/// the net of those kept (its root mean square miss over the other index times the gap it
/// splits): directions where the cross-section turns (a box's corners), rings where the radius
/// changes (a flange's step, a housing's edge). Else the uniform directions and the Chebyshev
/// rings. The directions, the ring centres and the radii, ring-major.
pub(super) fn fit_rays(t: &Tube, rings: usize, samples: usize) -> (Vec<Vec3>, Vec<Vec3>, Vec<f64>) {
    let round = |n: usize| -> Vec<Vec3> {
        (0..n)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / n as f64;
                t.u * a.cos() + t.w * a.sin()
            })
            .collect()
    };
    let cheb: Vec<f64> = (0..rings).map(|r| chebyshev(r as f64, rings)).collect();
    // A coating file's rings and samples stand where they were chosen for.
    let placement = if super::refine::automatic(&t.settings) {
        t.placement
    } else {
        Placement::Even
    };
    if placement == Placement::Even {
        let dirs = round(samples);
        let (c, r) = cast_rings(t, &cheb, &dirs);
        return (dirs, c, r);
    }
    let dirs = if placement == Placement::RingsAndDirections {
        // Directions among twice as many, cast on the Chebyshev rings; the four quarters first
        // (the skin spans every side).
        let m = CANDIDATES * samples;
        let all = round(m);
        let (c, r) = cast_rings(t, &cheb, &all);
        let quarters: Vec<usize> = (0..4).map(|q| q * m / 4).collect();
        let p = |j: usize, i: usize| at(&c[j], &all[i], r[j * m + i]);
        place(m, samples, &quarters, true, |a, k, b| {
            let gap = (b - a) as f64;
            let (a, k, b) = (a % m, k % m, b % m);
            rms_miss(rings, |j| (p(j, k), p(j, a), p(j, b))) * gap
        })
        .iter()
        .map(|&i| all[i])
        .collect()
    } else {
        round(samples)
    };
    let along: Vec<f64> = (0..CANDIDATES * (rings - 1) + 1)
        .map(|j| chebyshev(j as f64 / CANDIDATES as f64, rings))
        .collect();
    let (c, r) = cast_rings(t, &along, &dirs);
    let k = dirs.len();
    let p = |j: usize, i: usize| at(&c[j], &dirs[i], r[j * k + i]);
    let picked = place(
        along.len(),
        rings,
        &[0, along.len() - 1],
        false,
        |a, j, b| rms_miss(k, |i| (p(j, i), p(a, i), p(b, i))) * (along[b] - along[a]),
    );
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
        let kept = place(21, 4, &[0, 20], false, |a, c, b| {
            let s = (c - a) as f64 / (b - a) as f64;
            let lerp = radius(a) * (1.0 - s) + radius(b) * s;
            (radius(c) - lerp).abs() * (b - a) as f64
        });
        assert_eq!(kept, vec![0, 9, 10, 20]);
    }

    /// Round a square of half-side 1, 24 candidate directions 15° apart, the four face
    /// centres kept first: the next four kept are the corners (45° + k·90°), through which the
    /// polygon of the eight is the square itself (no candidate misses it); twelve even
    /// directions (30° apart) have no corner and cut each by 0.30.
    #[test]
    fn directions_go_to_the_corners_of_a_square() {
        let m = 24;
        let point = |i: usize| {
            let a = (i % m) as f64 * std::f64::consts::TAU / m as f64;
            let (s, c) = a.sin_cos();
            Vec3::new(c, s, 0.0) / c.abs().max(s.abs())
        };
        let miss = |a: usize, k: usize, b: usize| {
            rms_miss(1, |_| (point(k), point(a), point(b))) * (b - a) as f64
        };
        let kept = place(m, 8, &[0, 6, 12, 18], true, miss);
        assert_eq!(kept, vec![0, 3, 6, 9, 12, 15, 18, 21]);
        // Every other candidate lies on the polygon's sides.
        for k in 0..m {
            let a = 3 * (k / 3);
            assert!(miss(a, k.max(a + 1), a + 3) < 1e-12, "{k}");
        }
        // With evenly spaced directions the corner is cut by (2 − (1 + tan 30°)) / √2.
        let even = |i: usize| point(2 * i);
        let cut = rms_miss(1, |_| (point(3), even(1), even(2)));
        let closed_form = (2.0 - (1.0 + 30f64.to_radians().tan())) / 2f64.sqrt();
        assert!((cut - closed_form).abs() < 1e-12, "{cut} {closed_form}");
    }
}
