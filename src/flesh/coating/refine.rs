//! Where the automatic coating misses the fidelity target: more rings or samples on the link's
//! tube, and where its parts lie apart (a foot's contact spheres), one tube per group of parts.

use super::fidelity::link_fidelity;
use super::tube::{build_element, Tube};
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
/// one tube. Resolution goes where the shape needs it, not to
/// every link. A link's pieces stay adjacent in `tubes` and `elements`. Returns one adjustment
/// line per link changed.
pub(super) fn fit_misfits(
    tubes: &mut Vec<Tube>,
    elements: &mut Vec<Element>,
) -> Result<Vec<String>, CoatError> {
    let mut lines = Vec::new();
    let (mut out_tubes, mut out_elements) = (Vec::new(), Vec::new());
    for (mut tube, mut element) in std::mem::take(tubes).into_iter().zip(elements.drain(..)) {
        if !automatic(&tube.settings) {
            out_tubes.push(tube);
            out_elements.push(element);
            continue;
        }
        let start = (element.rings, element.samples);
        let Some((f0, refined)) = refine_tube(&mut tube, &mut element)? else {
            out_tubes.push(tube);
            out_elements.push(element);
            continue;
        };
        let cut = if shortfall(&refined) > 1.0 {
            split_groups(&tube, shortfall(&refined))?
        } else {
            None
        };
        let p95 = |f: &Fidelity| (f.skin_to_geometry.p95, f.geometry_to_skin.p95);
        let ((b0, b1), (a0, a1)) = (p95(&f0), p95(&refined));
        match cut {
            Some((pieces, piece_elements, f)) => {
                let res: Vec<String> = piece_elements
                    .iter()
                    .map(|e| format!("{} × {}", e.rings, e.samples))
                    .collect();
                let (c0, c1) = p95(&f);
                lines.push(format!(
                    "link '{}': its parts lie apart, which no one tube follows (at best {a0:.1} \
                     / {a1:.1} mm p95): one tube for each of its {} groups of parts ({}), \
                     its skin's distance to its geometry p95 {c0:.1} / {c1:.1} mm (skin → \
                     geometry / back) instead of {b0:.1} / {b1:.1} at {} × {} (the target: \
                     {TARGET_P95_MM} mm, mean {TARGET_MEAN_MM} mm)",
                    tube.link,
                    pieces.len(),
                    res.join(", "),
                    start.0,
                    start.1,
                ));
                out_tubes.extend(pieces);
                out_elements.extend(piece_elements);
            }
            None => {
                if tube.refined.is_some() {
                    let (r, k) = (element.rings, element.samples);
                    lines.push(format!(
                        "link '{}': coated at {r} × {k} instead of {} × {}, its skin's distance \
                         to its geometry p95 {a0:.1} / {a1:.1} mm (skin → geometry / back) \
                         instead of {b0:.1} / {b1:.1} (the target: {TARGET_P95_MM} mm, mean \
                         {TARGET_MEAN_MM} mm)",
                        tube.link, start.0, start.1,
                    ));
                }
                out_tubes.push(tube);
                out_elements.push(element);
            }
        }
    }
    *tubes = out_tubes;
    *elements = out_elements;
    Ok(lines)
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
#[allow(clippy::type_complexity)]
fn split_groups(
    tube: &Tube,
    score: f64,
) -> Result<Option<(Vec<Tube>, Vec<Element>, Fidelity)>, CoatError> {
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
    let refs: Vec<&Element> = piece_elements.iter().collect();
    let Some(f) = link_fidelity(&refs, &tube.geometry, CHECK_SAMPLES) else {
        return Ok(None);
    };
    let s = shortfall(&f);
    Ok((s <= 1.0 || s < MIN_GAIN * score).then_some((pieces, piece_elements, f)))
}
