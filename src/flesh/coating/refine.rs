//! Where the automatic coating misses the fidelity target: more rings or samples on the link's
//! tube; where its parts lie apart (a foot's contact spheres), one tube per group of parts;
//! where its one part is no one tube's shape (two motor housings at an arm's ends), tubes cut
//! by planes.

use super::fidelity::link_fidelity;
use super::placement::Placement;
use super::tube::{build_element, covariance, surface_samples, Tube};
use super::*;

/// What the automatic resolution aims at, per link and both ways (skin to geometry, geometry to
/// skin), mm: the 95th percentile and the mean of the distance.
const TARGET_P95_MM: f64 = 5.0;
const TARGET_MEAN_MM: f64 = 2.0;
/// Samples per side of the check (`link_fidelity`; the reported figures take 3000).
const CHECK_SAMPLES: f64 = 1000.0;
/// A refinement that does not meet the target is kept only if it cuts the shortfall to this
/// share or less (doubling the cylinders for a few per cent would cost the step for nothing).
const MIN_GAIN: f64 = 0.75;
/// The most rings and samples per ring a refined tube gets.
const MAX_REFINED_RINGS: usize = 4 * MAX_RINGS;
const MAX_REFINED_SAMPLES: usize = 4 * MAX_SAMPLES;
/// Parts whose boxes come within this of each other, m, are one group (see `split_groups`).
const GROUP_GAP: f64 = 2.5e-3;
/// The most groups a link is split into (one tube each); more (a mesh of many loose pieces)
/// keep one tube.
const MAX_GROUPS: usize = 8;
/// The most threads links are fitted on.
const MAX_THREADS: usize = 8;

/// A link coated as several tubes: the tubes, their elements, and their fidelity together.
type Pieces = (Vec<Tube>, Vec<Element>, Fidelity);

/// How far a fidelity is from the target: its worst figure over the target's (≤ 1: met).
fn shortfall(f: &Fidelity) -> f64 {
    [f.skin_to_geometry, f.geometry_to_skin]
        .iter()
        .map(|d| (d.p95 / TARGET_P95_MM).max(d.mean / TARGET_MEAN_MM))
        .fold(0.0, f64::max)
}

/// Whether a link is coated at the automatic resolution and springs (none of rings, samples,
/// stiffness, damping, mass or zones set): per-cylinder settings belong to the resolution they
/// were chosen at (more cylinders at a set stiffness would be a stiffer material, a set mass a
/// heavier flesh).
fn automatic(s: &LinkSettings) -> bool {
    s.rings.is_none()
        && s.samples.is_none()
        && s.stiffness.is_none()
        && s.damping.is_none()
        && s.mass.is_none()
        && s.zones.is_none()
}

/// Each link at the automatic resolution whose skin misses the fidelity target is coated again
/// with twice the rings, twice the samples per ring, or both, the first that meets it (else
/// the nearest, if it gains `MIN_GAIN`), and again, up to `MAX_REFINED_*`; a link that still
/// misses and whose parts lie apart in groups gets one tube per group, each refined the same
/// way against its own parts, kept if together they meet the target or gain `MIN_GAIN` on the
/// one tube; else one that still misses is cut by planes (`split_by_cuts`). Resolution goes
/// where the shape needs it, not to every link. Links are fitted in parallel (`in_parallel`);
/// a link's pieces stay adjacent in `tubes` and `elements`, in link order. Returns one
/// adjustment line per link changed.
pub(super) fn fit_misfits(
    tubes: &mut Vec<Tube>,
    elements: &mut Vec<Element>,
) -> Result<Vec<String>, CoatError> {
    let work: Vec<(Tube, Element)> = std::mem::take(tubes)
        .into_iter()
        .zip(elements.drain(..))
        .collect();
    let fitted = in_parallel(work, |(tube, element)| fit_link(tube, element));
    let mut lines = Vec::new();
    for r in fitted {
        let (t, e, line) = r?;
        tubes.extend(t);
        elements.extend(e);
        lines.extend(line);
    }
    Ok(lines)
}

/// `f` applied to each item on up to as many threads as the machine has cores (at most
/// `MAX_THREADS`), the results in the items' order: the same whatever the threads' timing.
fn in_parallel<T: Send, R: Send>(items: Vec<T>, f: impl Fn(T) -> R + Sync) -> Vec<R> {
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(MAX_THREADS)
        .min(items.len());
    if threads <= 1 {
        return items.into_iter().map(f).collect();
    }
    let queue = std::sync::Mutex::new(items.into_iter().enumerate());
    let done: Vec<Vec<(usize, R)>> = std::thread::scope(|s| {
        let workers: Vec<_> = (0..threads)
            .map(|_| {
                s.spawn(|| {
                    let mut out = Vec::new();
                    loop {
                        let next = queue.lock().map_or(None, |mut q| q.next());
                        let Some((i, item)) = next else { break };
                        out.push((i, f(item)));
                    }
                    out
                })
            })
            .collect();
        workers
            .into_iter()
            .map(|w| w.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
            .collect()
    });
    let mut done: Vec<(usize, R)> = done.into_iter().flatten().collect();
    done.sort_by_key(|(i, _)| *i);
    done.into_iter().map(|(_, r)| r).collect()
}

/// One link's tube fitted (see `fit_misfits`): its tubes and elements, and the adjustment line.
#[allow(clippy::type_complexity)]
fn fit_link(
    mut tube: Tube,
    mut element: Element,
) -> Result<(Vec<Tube>, Vec<Element>, Option<String>), CoatError> {
    if !automatic(&tube.settings) {
        return Ok((vec![tube], vec![element], None));
    }
    let start = (element.rings, element.samples);
    let Some((f0, refined)) = refine_tube(&mut tube, &mut element)? else {
        return Ok((vec![tube], vec![element], None));
    };
    let score = shortfall(&refined);
    let cut = if score > 1.0 {
        match split_groups(&tube, score)? {
            Some(c) => Some(c),
            None => split_by_cuts(&tube, score)?,
        }
    } else {
        None
    };
    let p95 = |f: &Fidelity| (f.skin_to_geometry.p95, f.geometry_to_skin.p95);
    let ((b0, b1), (a0, a1)) = (p95(&f0), p95(&refined));
    let Some((pieces, piece_elements, f)) = cut else {
        let (r, k) = (element.rings, element.samples);
        let line = if tube.refined.is_some() {
            Some(format!(
                "link '{}': coated at {r} × {k} instead of {} × {}, its skin's distance to its \
                 geometry p95 {a0:.1} / {a1:.1} mm (skin → geometry / back) instead of {b0:.1} \
                 / {b1:.1} (the target: {TARGET_P95_MM} mm, mean {TARGET_MEAN_MM} mm)",
                tube.link, start.0, start.1,
            ))
        } else if tube.placement == Placement::Rings {
            // Kept only where it meets the target: no refinement or cut follows it.
            Some(format!(
                "link '{}': coated at {r} × {k} (its rings placed where its radius changes) \
                 instead of evenly, its skin's distance to \
                 its geometry p95 {a0:.1} / {a1:.1} mm (skin → geometry / back) instead of \
                 {b0:.1} / {b1:.1} (the target: {TARGET_P95_MM} mm, mean {TARGET_MEAN_MM} mm)",
                tube.link,
            ))
        } else if score > 1.0 {
            // Said, so that a user knows which links' flesh stands off their surface.
            Some(format!(
                "link '{}': its skin misses the target at {r} × {k}, p95 {a0:.1} / {a1:.1} mm \
                 (skin → geometry / back; the target: {TARGET_P95_MM} mm, mean \
                 {TARGET_MEAN_MM} mm), and no finer resolution, group or cut gained a quarter: \
                 its surface is not one tube's seen from inside (a recess, a hollow, an open \
                 or flat mesh)",
                tube.link,
            ))
        } else {
            None
        };
        return Ok((vec![tube], vec![element], line));
    };
    let (why, what, of) = if pieces.iter().any(|p| !p.cuts.is_empty()) {
        ("its shape is not one tube's", "cut by planes into", "tubes")
    } else {
        (
            "its parts lie apart, which no one tube follows",
            "one tube for each of its",
            "groups of parts",
        )
    };
    let res: Vec<String> = piece_elements
        .iter()
        .map(|e| format!("{} × {}", e.rings, e.samples))
        .collect();
    let (c0, c1) = p95(&f);
    let line = format!(
        "link '{}': {why} (at best {a0:.1} / {a1:.1} mm p95): {what} {} {of} ({}), its skin's \
         distance to its geometry p95 {c0:.1} / {c1:.1} mm (skin → geometry / back) instead of \
         {b0:.1} / {b1:.1} at {} × {} (the target: {TARGET_P95_MM} mm, mean {TARGET_MEAN_MM} mm)",
        tube.link,
        pieces.len(),
        res.join(", "),
        start.0,
        start.1,
    );
    Ok((pieces, piece_elements, Some(line)))
}

/// Refine one tube against its own geometry (see `fit_misfits`): its fidelity before and after;
/// `None` when its skin cannot be measured.
fn refine_tube(
    tube: &mut Tube,
    element: &mut Element,
) -> Result<Option<(Fidelity, Fidelity)>, CoatError> {
    let Some(f0) = link_fidelity(&[element], &tube.geometry, CHECK_SAMPLES) else {
        return Ok(None);
    };
    let (mut best, mut score) = (f0, shortfall(&f0));
    let start = (element.rings, element.samples);
    // Rings placed by the shape, where that meets the target at the same
    // resolution: tried before any cylinder is added. Only where it meets: a placement that
    // merely comes nearer sends the refinements and cuts below down another path, which ended
    // farther from the target on some links (PR2's shoulders 2.99 → 5.69 × the target).
    if score > 1.0 {
        tube.placement = Placement::Rings;
        let e = build_element(tube)?;
        match link_fidelity(&[&e], &tube.geometry, CHECK_SAMPLES) {
            Some(f) if shortfall(&f) <= 1.0 => {
                *element = e;
                (best, score) = (f, shortfall(&f));
            }
            _ => tube.placement = Placement::Even,
        }
    }
    while score > 1.0 {
        let (r, k) = (element.rings, element.samples);
        let mut trials: Vec<((usize, usize), Element, Fidelity)> = Vec::new();
        for res in [(2 * r, k), (r, 2 * k), (2 * r, 2 * k)] {
            if res.0 > MAX_REFINED_RINGS || res.1 > MAX_REFINED_SAMPLES {
                continue;
            }
            tube.refined = Some(res);
            let e = build_element(tube)?;
            if let Some(f) = link_fidelity(&[&e], &tube.geometry, CHECK_SAMPLES) {
                trials.push((res, e, f));
            }
        }
        tube.refined = Some((r, k)).filter(|&rk| rk != start);
        // The cheapest that meets the target; else the one nearest it.
        let pick = trials
            .iter()
            .position(|x| shortfall(&x.2) <= 1.0)
            .or_else(|| {
                (0..trials.len())
                    .min_by(|&a, &b| shortfall(&trials[a].2).total_cmp(&shortfall(&trials[b].2)))
            });
        let Some(i) = pick.filter(|&i| shortfall(&trials[i].2) < MIN_GAIN * score) else {
            break;
        };
        let (res, e, f) = trials.swap_remove(i);
        tube.refined = Some(res);
        *element = e;
        (best, score) = (f, shortfall(&f));
    }
    Ok(Some((f0, best)))
}

/// A link whose parts lie apart in groups (`Geometry::groups`), one refined tube per group,
/// measured together against the link's geometry: kept if they meet the target or beat `score`
/// (the one tube's shortfall) by `MIN_GAIN`; `None` otherwise, or for a link of one group or of
/// more than `MAX_GROUPS`.
fn split_groups(tube: &Tube, score: f64) -> Result<Option<Pieces>, CoatError> {
    let groups = tube.geometry.groups(GROUP_GAP);
    if groups.len() < 2 || groups.len() > MAX_GROUPS {
        return Ok(None);
    }
    let Some(mut pieces) = groups
        .into_iter()
        .map(|g| tube.part_group(g))
        .collect::<Option<Vec<Tube>>>()
    else {
        return Ok(None);
    };
    // The link's flesh mass shared by the groups' volumes.
    let total: f64 = pieces.iter().map(|p| p.geometry_volume).sum();
    let mut piece_elements = Vec::with_capacity(pieces.len());
    for p in pieces.iter_mut() {
        p.mass = tube.mass * (p.geometry_volume / total.max(1e-300));
        let mut e = build_element(p)?;
        refine_tube(p, &mut e)?;
        piece_elements.push(e);
    }
    let Some((f, s)) = together(&piece_elements, &tube.geometry, CHECK_SAMPLES) else {
        return Ok(None);
    };
    Ok(worth_it(s, score).then_some((pieces, piece_elements, f)))
}

/// Whether several tubes with shortfall `s` are kept in place of one with `score`: they meet
/// the target, or cut the shortfall to `MIN_GAIN` of the one tube's.
fn worth_it(s: f64, score: f64) -> bool {
    s <= 1.0 || s < MIN_GAIN * score
}

/// Where the cut of `split_by_cuts` is tried: at these shares of the link's surface samples
/// along each of its three principal axes.
const CUT_AT: [f64; 3] = [0.3, 0.5, 0.7];
/// The most pieces a link is cut into.
const MAX_CUT_PIECES: usize = 4;
/// Two pieces' skins overlap across their cut by this share of the link's size (so that each
/// piece's flat end lies inside the other's skin, not on the link's outer surface).
const CUT_OVERLAP: f64 = 0.03;
/// The smallest link (its box's diagonal, m) that is cut: four times the target's p95.
const MIN_CUT_SIZE: f64 = 4.0 * TARGET_P95_MM * 1e-3;

/// Samples per side of the checks that choose the cuts (the cut kept is measured with
/// `CHECK_SAMPLES`).
const SEARCH_SAMPLES: f64 = 500.0;

/// The pieces' fidelity together against the link's geometry on about `samples` points per
/// side, and its shortfall.
fn together(elements: &[Element], geometry: &Geometry, samples: f64) -> Option<(Fidelity, f64)> {
    let refs: Vec<&Element> = elements.iter().collect();
    let f = link_fidelity(&refs, geometry, samples)?;
    Some((f, shortfall(&f)))
}

/// A link no one tube follows (two motor housings at right angles, the arms of an X), cut by
/// planes into up to `MAX_CUT_PIECES` tubes: each step tries planes across the three principal
/// axes of each piece's surface samples (`CUT_AT`) and keeps the cut whose pieces together come
/// nearest the target; then each piece's resolution is refined with the others in place. Kept
/// if together they meet the target or beat `score` (the one tube's shortfall) by `MIN_GAIN`;
/// `None` otherwise.
fn split_by_cuts(tube: &Tube, score: f64) -> Result<Option<Pieces>, CoatError> {
    let (v, t) = tube.geometry.triangles();
    let points = surface_samples(&v, &t);
    // A link a few target distances across (a placeholder millimetre cube) is not cut: its
    // pieces would be smaller than what they are to resolve.
    let size = Aabb::of_points(&points);
    if points.len() < 16 || (size.max - size.min).norm() < MIN_CUT_SIZE {
        return Ok(None);
    }
    let mut pieces = vec![tube.clone()];
    pieces[0].refined = None;
    let mut elements = vec![build_element(&pieces[0])?];
    let Some((_, mut best)) = together(&elements, &tube.geometry, SEARCH_SAMPLES) else {
        return Ok(None);
    };
    while best > 1.0 && pieces.len() < MAX_CUT_PIECES {
        let mut found: Option<(usize, [Tube; 2], [Element; 2], f64)> = None;
        for i in 0..pieces.len() {
            let side: Vec<Vec3> = points
                .iter()
                .copied()
                .filter(|p| pieces[i].cuts.iter().all(|(n, d)| n.dot(p) <= *d))
                .collect();
            if side.len() < 16 {
                continue;
            }
            let c = side.iter().sum::<Vec3>() / side.len() as f64;
            let axes = covariance(&side, &c).symmetric_eigen().eigenvectors;
            for k in 0..3 {
                let n: Vec3 = axes.column(k).into_owned();
                let mut along: Vec<f64> = side.iter().map(|p| n.dot(p)).collect();
                along.sort_by(f64::total_cmp);
                let size = along[along.len() - 1] - along[0];
                let overlap = CUT_OVERLAP * size;
                for q in CUT_AT {
                    let at = along[((along.len() - 1) as f64 * q) as usize];
                    let (Some(a), Some(b)) = (
                        pieces[i].cut_piece(&points, n, at + overlap),
                        pieces[i].cut_piece(&points, -n, -(at - overlap)),
                    ) else {
                        continue;
                    };
                    let (ea, eb) = (build_element(&a)?, build_element(&b)?);
                    let mut trial = elements.clone();
                    trial[i] = ea.clone();
                    trial.push(eb.clone());
                    let Some((_, s)) = together(&trial, &tube.geometry, SEARCH_SAMPLES) else {
                        continue;
                    };
                    if found.as_ref().is_none_or(|x| s < x.3) {
                        found = Some((i, [a, b], [ea, eb], s));
                    }
                }
            }
        }
        let Some((i, [a, b], [ea, eb], s)) = found.filter(|x| x.3 < best) else {
            break;
        };
        pieces[i] = a;
        elements[i] = ea;
        pieces.push(b);
        elements.push(eb);
        best = s;
    }
    if pieces.len() < 2 {
        return Ok(None);
    }
    // Refine the pieces' resolutions with the others in place, as `refine_tube` does one tube.
    'refine: while best > 1.0 {
        let mut found: Option<(usize, (usize, usize), Element, f64)> = None;
        for i in 0..pieces.len() {
            let (r, k) = (elements[i].rings, elements[i].samples);
            for res in [(2 * r, k), (r, 2 * k), (2 * r, 2 * k)] {
                if res.0 > MAX_REFINED_RINGS || res.1 > MAX_REFINED_SAMPLES {
                    continue;
                }
                let mut p = pieces[i].clone();
                p.refined = Some(res);
                let e = build_element(&p)?;
                let mut trial = elements.clone();
                trial[i] = e.clone();
                if let Some((_, s)) = together(&trial, &tube.geometry, SEARCH_SAMPLES) {
                    if found.as_ref().is_none_or(|x| s < x.3) {
                        found = Some((i, res, e, s));
                    }
                }
            }
        }
        let Some((i, res, e, s)) = found.filter(|x| x.3 < MIN_GAIN.sqrt() * best) else {
            break 'refine;
        };
        pieces[i].refined = Some(res);
        elements[i] = e;
        best = s;
    }
    let Some((best_f, best)) = together(&elements, &tube.geometry, CHECK_SAMPLES) else {
        return Ok(None);
    };
    if !worth_it(best, score) {
        return Ok(None);
    }
    // The link's flesh mass shared by the pieces' volumes.
    let volumes: Vec<f64> = elements.iter().map(|e| e.volume(&e.rest)).collect();
    let total: f64 = volumes.iter().sum();
    for ((p, e), v) in pieces.iter_mut().zip(elements.iter_mut()).zip(&volumes) {
        p.mass = tube.mass * (v / total.max(1e-300));
        p.geometry_volume = tube.geometry_volume * (v / total.max(1e-300));
        *e = build_element(p)?;
    }
    Ok(Some((pieces, elements, best_f)))
}

#[cfg(test)]
mod tests {
    use super::in_parallel;

    /// The results come back in the items' order whatever the threads' timing (items that
    /// take longer first), as the serial map gives them.
    #[test]
    fn in_parallel_keeps_the_items_order() {
        let items: Vec<u64> = (0..64).collect();
        let f = |i: u64| {
            std::thread::sleep(std::time::Duration::from_micros(64 - i));
            i * i + 1
        };
        let serial: Vec<u64> = items.iter().map(|&i| f(i)).collect();
        assert_eq!(in_parallel(items, f), serial);
        assert!(in_parallel(Vec::<u64>::new(), f).is_empty());
    }
}
