//! Automatic coating of a URDF skeleton (paper §3): one deformable element per link with mass
//! or collision geometry (several where one tube cannot follow it: one per group of parts
//! apart, or tubes cut by planes; `refine`).
//!
//! For each link a tube of `rings × samples` sample points is swept around its main axis:
//! the line from its joint to the joint of the child that continues its chain (the branching
//! tree is cut into chains, each child with the heaviest subtree continuing its parent's
//! chain, paper §3.3), or, where that segment is degenerate or the link is a leaf, the
//! principal axis of its collision geometry. The tube spans the geometry's extent along that
//! axis; its radius in each direction is where a ray from outside first meets the geometry:
//! `<collision>` primitives, else the meshes when they resolve and parse, else the box with
//! the link's mass and inertia. Each sample point gets a radial cylinder anchored at the
//! link's centre of gravity. Elements that may touch (under the robot's self-collision setting)
//! must not intersect at rest: such pairs are split by a plane, and every change is reported;
//! the others (a link and its parent, at the default) may overlap, as the real links do.

use super::element::{CoatSource, Element, PropagationMode, Variant};
use super::mesh_io::read_mesh;
use super::spring::SpringParams;
use super::Flesh;
use crate::collision::{Aabb, Envelope, Geometry, Solid};
use crate::dynamics::kinematics::rest_frame_poses;
use crate::dynamics::spatial::{Mat3, Pose, Vec3};
use crate::model::{Model, SelfCollision, Shape};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

mod area;
mod crossings;
mod fidelity;
mod file;
mod placement;
mod refine;
mod tube;

pub use crossings::{rest_crossings, Crossing};
pub use fidelity::{fidelity, Distances, Fidelity};
pub use file::{CoatError, CoatingFile, LinkSettings, Propagation};
use refine::fit_misfits;
use tube::*;

/// What was coated, per link.
#[derive(Clone, Debug, Serialize)]
pub struct LinkReport {
    pub name: String,
    pub coated: bool,
    /// "primitive", "mesh", "inertia" or "none".
    pub source: String,
    /// Of its (first) tube.
    pub rings: usize,
    pub samples_per_ring: usize,
    /// Where its (first) tube's rings stand: "even" (Chebyshev spacing) or "rings_fitted"
    /// (where its radius changes; see `placement.rs`).
    pub placement: &'static str,
    /// Its elements: 1, or one per group of parts apart or per piece cut by planes (see
    /// `refine`); 0 if not coated.
    pub pieces: usize,
    pub cylinders: usize,
    pub triangles: usize,
    /// Volume enclosed by the envelope at rest.
    pub volume_m3: f64,
    /// Volume of the geometry it was coated from (primitives, mesh or inertia box).
    pub geometry_volume_m3: f64,
    /// Its (first) element's flesh as a material, when the coating file sets it so:
    /// stiffness per unit of skin area, N/m³ (a face of area A pressed d into it carries this
    /// × A × d); and its damping ratio.
    pub stiffness_per_area: Option<f64>,
    pub damping_ratio: f64,
    /// Its (first) element's stiffest cylinder against the mean (1 when all are alike, 0 if
    /// not coated): as a material, where the area weights put the link's stiffness. A spring
    /// standing square to a broad face takes much; one that meets the skin at a grazing
    /// angle (along an elongated link, from the anchor at its centre of gravity) little.
    pub spring_weight_max: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct CoatReport {
    pub links: Vec<LinkReport>,
    pub cylinders: usize,
    pub triangles: usize,
    pub rest_intersections: usize,
    /// Link pairs the self-collision setting allows but that are never tested: they
    /// interleave at rest (see `coat`).
    pub ignored_pairs: Vec<[String; 2]>,
    pub adjustments: Vec<String>,
}

/// The coated flesh, what was done, and warnings (meshes that fell back to another source).
pub struct Coated {
    pub flesh: Flesh,
    pub report: CoatReport,
    pub warnings: Vec<String>,
}

/// The automatic resolution (`Tube::resolution`): target spacing of sample points, m, and the
/// bounds on rings and samples per ring.
const SPACING: f64 = 0.04;
const MIN_RINGS: usize = 6;
const MAX_RINGS: usize = 16;
const MIN_SAMPLES: usize = 12;
const MAX_SAMPLES: usize = 24;

/// Coat every link with mass or collision geometry (or as the coating file says); the elements that may touch under
/// `pairs` (the robot's self-collision setting) are kept apart at rest.
pub fn coat(
    model: &Model,
    file: Option<&CoatingFile>,
    pairs: SelfCollision,
) -> Result<Coated, CoatError> {
    let mut warnings = Vec::new();
    let empty = CoatingFile::default();
    let file = file.unwrap_or(&empty);
    let (mut tubes, mut reports) = plan_tubes(model, file, &mut warnings)?;

    // World placement of every frame at the zero configuration: the rest pose.
    let world = rest_frame_poses(model);
    let mut elements: Vec<Element> = tubes
        .iter()
        .map(|t| build_element(t))
        .collect::<Result<_, _>>()?;
    let refinements = fit_misfits(&mut tubes, &mut elements)?;
    // Backwards, so that a link of several pieces reports its first one's, as its rings do.
    for t in tubes.iter().rev() {
        if let Some(r) = reports.iter_mut().find(|r| r.name == t.link) {
            r.placement = t.placement.name();
        }
    }
    let unsplit: Vec<f64> = elements.iter().map(|e| e.volume(&e.rest)).collect();
    let separation = split_overlaps(model, &world, pairs, &mut tubes, &mut elements)?;
    let kept = |e: usize| 100.0 * elements[e].volume(&elements[e].rest) / unsplit[e].max(1e-300);
    let mut adjustments: Vec<String> = separation
        .split
        .iter()
        .map(|&(a, b)| {
            format!(
                "links '{}' and '{}' overlapped at rest: split by a plane between their centres \
                 of gravity (they keep {:.0} % and {:.0} % of their volume after all splits)",
                elements[a].link,
                elements[b].link,
                kept(a),
                kept(b)
            )
        })
        .collect();
    for t in tubes.iter() {
        if let Some(com) = t.com_outside {
            let c = t.anchor;
            adjustments.push(format!(
                "link '{}': its centre of gravity ({:.3}, {:.3}, {:.3}) m lies outside its \
                 geometry's box or lies on its face: its springs start at \
                 the geometry's centre ({:.3}, {:.3}, {:.3})",
                t.link, com.x, com.y, com.z, c.x, c.y, c.z
            ));
        }
    }
    adjustments.extend(refinements);
    let name = |f: usize| &model.frames[f].name;
    for &((fa, fb), score) in &separation.ignored {
        adjustments.push(format!(
            "links '{}' and '{}' interleave at rest (a plane between them would leave one \
             {:.0} % of its volume): they are not tested against each other, as MoveIt Setup \
             Assistant disables pairs in collision at the default pose",
            name(fa),
            name(fb),
            100.0 * score
        ));
    }
    let ignored_pairs: Vec<(usize, usize)> = separation.ignored.iter().map(|p| p.0).collect();
    let ignored_names: Vec<[String; 2]> = ignored_pairs
        .iter()
        .map(|&(a, b)| [name(a).clone(), name(b).clone()])
        .collect();
    let remaining = separation.remaining;
    add_fine_elements(&tubes, &mut elements)?;

    // Flat offsets, and the report's figures (the coarse flesh of automatic links).
    let mut offset = 0;
    let mut triangles = 0;
    for e in elements.iter_mut() {
        e.offset = offset;
        offset += e.cylinders();
        if matches!(e.variant, Variant::Fine(_)) {
            continue;
        }
        let tris = 2 * e.samples * e.rings;
        triangles += tris;
        // A link cut into pieces: the first piece's resolution, the sums of the rest.
        if let Some(r) = reports.iter_mut().find(|r| r.name == e.link) {
            if r.pieces == 0 {
                r.rings = e.rings;
                r.samples_per_ring = e.samples;
                r.stiffness_per_area = e.modulus;
                r.damping_ratio = e.spring.damping_ratio();
                r.spring_weight_max = e.weight.iter().copied().fold(0.0, f64::max);
            }
            r.pieces += 1;
            r.cylinders += e.cylinders();
            r.triangles += tris;
            r.volume_m3 += e.volume(&e.rest);
        }
    }
    let flesh = Flesh {
        cylinders: offset,
        elements,
        ignored_pairs,
    };
    Ok(Coated {
        report: CoatReport {
            links: reports,
            cylinders: offset,
            triangles,
            rest_intersections: remaining,
            ignored_pairs: ignored_names,
            adjustments,
        },
        flesh,
        warnings,
    })
}

/// Each coated link's tube (its settings over the defaults), and a report row for every link.
fn plan_tubes(
    model: &Model,
    file: &CoatingFile,
    warnings: &mut Vec<String>,
) -> Result<(Vec<Tube>, Vec<LinkReport>), CoatError> {
    for name in file.links.keys() {
        if model.frame_index(name).is_none() {
            return Err(CoatError::Field {
                file: file.path.display().to_string(),
                table: format!("links.{name}"),
                field: "(table)".into(),
                msg: format!("the URDF has no link '{name}'"),
            });
        }
    }
    let mut tubes: Vec<Tube> = Vec::new();
    let mut reports: Vec<LinkReport> = Vec::new();
    for (fi, frame) in model.frames.iter().enumerate() {
        let s = file
            .links
            .get(&frame.name)
            .cloned()
            .unwrap_or_default()
            .over(&file.defaults);
        // A link with mass, and one with collision geometry but none (a fixed base, a sensor
        // housing): obstacles and other robots hit it.
        let has_mass = frame.inertia.mass > 0.0;
        let has_geometry = model.collisions.iter().any(|c| c.frame == fi);
        // A link with no geometry and a placeholder's mass is a frame (a dummy root that KDL
        // wants heavier than zero, a tool point): coated from its inertia it was a speck of
        // flesh a millimetre across, as stiff as a whole link's springs packed into it, that
        // the limbs lying over it met at every step (iCub's `base_link`, 1e-6 kg: 5 286 of
        // its drop's rejected steps).
        let placeholder = has_mass && !has_geometry && frame.inertia.mass <= PLACEHOLDER_MASS;
        if placeholder && s.coated.is_none() {
            warnings.push(format!(
                "link '{}': no collision geometry and a placeholder's mass ({:.3e} kg, at most \
                 {PLACEHOLDER_MASS} kg): not coated (coating file: coated = true to coat it)",
                frame.name, frame.inertia.mass
            ));
        }
        if !s
            .coated
            .unwrap_or((has_mass && !placeholder) || has_geometry)
        {
            reports.push(LinkReport {
                name: frame.name.clone(),
                coated: false,
                source: "none".into(),
                rings: 0,
                samples_per_ring: 0,
                placement: "even",
                pieces: 0,
                cylinders: 0,
                triangles: 0,
                volume_m3: 0.0,
                geometry_volume_m3: 0.0,
                stiffness_per_area: None,
                damping_ratio: 0.0,
                spring_weight_max: 0.0,
            });
            continue;
        }
        let mut tube = plan_tube(model, fi, s, warnings)?;
        tube.coating_file = file.path.display().to_string();
        reports.push(LinkReport {
            name: frame.name.clone(),
            coated: true,
            source: tube.source.name().into(),
            rings: 0,
            samples_per_ring: 0,
            placement: "even",
            pieces: 0,
            cylinders: 0,
            triangles: 0,
            volume_m3: 0.0,
            geometry_volume_m3: tube.geometry_volume,
            stiffness_per_area: None,
            damping_ratio: 0.0,
            spring_weight_max: 0.0,
        });
        tubes.push(tube);
    }
    Ok((tubes, reports))
}

/// A plane that leaves each of two overlapping elements at least this share of its volume
/// (its uncut volume, all its splits counted) separates them; below it they interleave (nested
/// at a joint, closed fingers, a hand inside its safety box) and are not tested against each
/// other instead.
const MIN_KEPT: f64 = 0.9;

/// The mass (kg) at or below which a link without geometry is a frame, not a body to coat:
/// the placeholders URDFs give dummy links (1e-6, 1e-5, 1e-3 kg).
const PLACEHOLDER_MASS: f64 = 1e-3;

/// What `split_overlaps` did.
struct Separation {
    /// Element pairs split by a plane.
    split: Vec<(usize, usize)>,
    /// Frame pairs left untested, with the share a plane would have left the smaller.
    ignored: Vec<((usize, usize), f64)>,
    /// Crossings left.
    remaining: usize,
}

/// Elements that may touch (under `pairs`) and overlap at rest are split by a plane across the
/// line between their centres of gravity (their springs' anchors), where it leaves each the
/// most of its volume: each keeps to its own side, its sample points and end points pulled in
/// along their springs. An anchor is on its own side, so every spring and every envelope (the
/// hull of its vertices' triangles) then stays there: no spring of one can cross the other's
/// envelope. A pair that no plane separates while each keeps `MIN_KEPT` of its uncut volume
/// (after all its splits: eleven fingers inside TIAGo's safety box, each split keeping 95 %
/// of what the last left, left it 59 %) interleaves at rest: as MoveIt Setup Assistant does
/// with pairs in collision at the default pose, it is not tested at all, and keeps its shape.
/// New overlaps can only involve new pairs, so this ends.
fn split_overlaps(
    model: &Model,
    world: &[Pose],
    pairs: SelfCollision,
    tubes: &mut [Tube],
    elements: &mut [Element],
) -> Result<Separation, CoatError> {
    let mut out = Separation {
        split: Vec::new(),
        ignored: Vec::new(),
        remaining: 0,
    };
    let mut ignored: Vec<(usize, usize)> = Vec::new();
    // Each element's volume before any split: what `MIN_KEPT` is a share of.
    let uncut: Vec<f64> = elements
        .iter()
        .map(|e| e.volume(&e.rest).max(1e-300))
        .collect();
    for _round in 0..tubes.len().max(1) {
        let crossings = rest_crossings(model, elements, world, pairs, &ignored);
        out.remaining = crossings.len();
        let mut new_pairs: Vec<(usize, usize)> = crossings
            .iter()
            .map(|c| (c.element.min(c.other), c.element.max(c.other)))
            .filter(|p| !out.split.contains(p))
            .collect();
        new_pairs.sort_unstable();
        new_pairs.dedup();
        if new_pairs.is_empty() {
            break;
        }
        let mut rebuild: Vec<usize> = Vec::new();
        for &(a, b) in &new_pairs {
            // No plane at all: the two share an anchor.
            let (kept, planes) = split_planes(world, tubes, [uncut[a], uncut[b]], a, b)
                .unwrap_or((0.0, Default::default()));
            if kept < MIN_KEPT {
                let (fa, fb) = (elements[a].frame, elements[b].frame);
                let key = (fa.min(fb), fa.max(fb));
                ignored.push(key);
                out.ignored.push((key, kept));
                continue;
            }
            tubes[a].planes.push(planes[0]);
            tubes[b].planes.push(planes[1]);
            rebuild.extend([a, b]);
            out.split.push((a, b));
        }
        rebuild.sort_unstable();
        rebuild.dedup();
        for t in rebuild {
            elements[t] = build_element(&tubes[t])?;
        }
    }
    if !ignored.is_empty() {
        out.remaining = rest_crossings(model, elements, world, pairs, &ignored).len();
    }
    out.ignored.sort_by_key(|p| p.0);
    Ok(out)
}

/// The half-spaces, in the frames of tubes `a` and `b`, that split their overlap, and the share
/// of its `uncut` volume the split (with its earlier ones) leaves the one that keeps less; none
/// when they share an anchor.
fn split_planes(
    world: &[Pose],
    tubes: &mut [Tube],
    uncut: [f64; 2],
    a: usize,
    b: usize,
) -> Option<(f64, [(Vec3, f64); 2])> {
    let ga = world[tubes[a].frame].transform_point(&tubes[a].anchor);
    let gb = world[tubes[b].frame].transform_point(&tubes[b].anchor);
    let gap = (gb - ga).norm();
    // The half-spaces, in each link's frame, for a world plane (n, point) that keeps
    // a on the side n·(x - point) ≤ -margin and b on the other.
    let (pose_a, pose_b) = (world[tubes[a].frame], world[tubes[b].frame]);
    let planes_for = |n: &Vec3, point: &Vec3, margin: f64| {
        [(pose_a, 1.0), (pose_b, -1.0)].map(|(pose, sign)| {
            let nl = pose.rot.transpose() * (n * sign);
            let pl = pose.inverse().transform_point(point);
            (nl, nl.dot(&pl) - margin)
        })
    };
    match (gb - ga).try_normalize(1e-9) {
        Some(n) => {
            // The plane between the anchors that leaves the smaller of the two the most
            // of its volume (a fair split of what they share).
            let margin = (0.01 * gap).min(1e-3);
            let [va, vb] = uncut;
            let mut best: Option<(f64, [(Vec3, f64); 2])> = None;
            for f in [0.15, 0.25, 0.35, 0.5, 0.65, 0.75, 0.85] {
                let planes = planes_for(&n, &(ga + (gb - ga) * f), margin);
                let mut score = f64::INFINITY;
                for (k, t) in [a, b].into_iter().enumerate() {
                    let mut trial = tubes[t].planes.clone();
                    std::mem::swap(&mut tubes[t].planes, &mut trial);
                    tubes[t].planes.push(planes[k]);
                    let e = build_element(&tubes[t]);
                    std::mem::swap(&mut tubes[t].planes, &mut trial);
                    let v = e.map(|e| e.volume(&e.rest)).unwrap_or(0.0);
                    score = score.min(v / if t == a { va } else { vb });
                }
                if best.as_ref().is_none_or(|(s, _)| score > *s) {
                    best = Some((score, planes));
                }
            }
            best
        }
        // One anchor for both (two fingers closed on each other): no plane between them.
        None => None,
    }
}

/// Automatic resolution: each such link's fine flesh, from the same tube (its split planes
/// included), appended after every coarse element.
fn add_fine_elements(tubes: &[Tube], elements: &mut Vec<Element>) -> Result<(), CoatError> {
    let n_coarse = elements.len();
    for t in 0..n_coarse {
        let st = &tubes[t].settings;
        if !st.auto_resolution.unwrap_or(false) {
            continue;
        }
        let (rings, samples) = (elements[t].rings, elements[t].samples);
        let fine_rings = st.fine_rings.unwrap_or(2 * rings);
        let fine_samples = st.fine_samples.unwrap_or(2 * samples);
        if fine_rings * fine_samples <= rings * samples {
            return Err(CoatError::Field {
                file: tubes[t].coating_file.clone(),
                table: format!("links.{} (or defaults)", tubes[t].link),
                field: "fine_rings".into(),
                msg: format!(
                    "the fine flesh ({fine_rings} × {fine_samples}) must have more cylinders \
                     than the coarse ({rings} × {samples})"
                ),
            });
        }
        let mut ft = tubes[t].clone();
        let scale = (rings * samples) as f64 / (fine_rings * fine_samples) as f64;
        let s = &mut ft.settings;
        s.rings = Some(fine_rings);
        s.samples = Some(fine_samples);
        s.stiffness = s.stiffness.map(|k| k * scale);
        s.damping = s.damping.map(|c| c * scale);
        s.mass = s.mass.map(|m| m * scale);
        s.zones = None;
        let mut fine = build_element(&ft)?;
        fine.variant = Variant::Fine(t);
        elements[t].variant = Variant::Coarse(elements.len());
        elements.push(fine);
    }
    Ok(())
}
