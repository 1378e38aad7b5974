//! Automatic coating of a URDF skeleton (paper §3): one deformable element per link with mass.
//!
//! For each link a tube of `rings × samples` sample points is swept around its main axis:
//! the line from its joint to the joint of the child that continues its chain (the branching
//! tree is cut into chains, each child with the heaviest subtree continuing its parent's
//! chain, paper §3.3), or, where that segment is degenerate or the link is a leaf, the
//! principal axis of its collision geometry. The tube spans the geometry's extent along that
//! axis; its radius in each direction is where a ray from outside first meets the geometry:
//! `<collision>` primitives, else the meshes when they resolve and parse, else the box with
//! the link's mass and inertia. Each sample point gets a radial cylinder anchored at the
//! link's centre of gravity. Elements must not intersect at rest: offending ends are shortened
//! and radii shrunk, and every change is reported.

use super::element::{CoatSource, Element, PropagationMode};
use super::mesh_io::read_mesh;
use super::spring::SpringParams;
use super::Flesh;
use crate::collision::{Aabb, Envelope, Geometry, Solid};
use crate::dynamics::kinematics::rest_frame_poses;
use crate::dynamics::spatial::{Mat3, Pose, Vec3};
use crate::model::{Model, Shape};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Per-link settings of a coating file; every field optional (defaults below).
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LinkSettings {
    /// Coat this link (default: links with mass).
    pub coated: Option<bool>,
    /// Test this link's flesh for contacts (default true). `false`: the flesh is simulated and
    /// drawn but never touches anything (a link that cannot reach anything in the user's
    /// scene, or whose contacts do not matter to them), and costs no contact tests.
    pub collides: Option<bool>,
    /// Rings along the tube (default 6) and samples per ring (default 12).
    pub rings: Option<usize>,
    pub samples: Option<usize>,
    /// Automatic resolution (default false): the link is also coated at `fine_rings` ×
    /// `fine_samples` (default twice `rings` and `samples`), and the simulation uses that finer
    /// flesh while something is near the link, the coarse one elsewhere (state carried over).
    /// Explicit per-cylinder stiffness, damping and mass are scaled for the fine flesh so that
    /// the link's totals stay the same; explicit `zones` apply to the coarse flesh only.
    pub auto_resolution: Option<bool>,
    pub fine_rings: Option<usize>,
    pub fine_samples: Option<usize>,
    /// Radial stiffness per cylinder, N/m (default: the link's weight on an eighth of its
    /// cylinders compresses them by 5 % of its mean radius).
    pub stiffness: Option<f64>,
    /// Damping per cylinder, N·s/m; or as a ratio of critical (default ratio 0.5).
    pub damping: Option<f64>,
    pub damping_ratio: Option<f64>,
    /// Mass per cylinder, kg (default: 10 % of the link's mass, shared).
    pub mass: Option<f64>,
    /// `intuitive` (default) or `geometric`.
    pub mode: Option<String>,
    /// Intuitive mode's coefficient, |kappa| < 1 (default -0.3: volume-preserving bulge).
    pub kappa: Option<f64>,
    /// Geometric mode's blend, 0 = constant volume … 1 = constant area (default 0).
    pub area_weight: Option<f64>,
    /// Neighbours per propagation zone (default 4).
    pub zone_size: Option<usize>,
    /// Explicit propagation zones: cylinder index (ring × samples + sample, as a string key)
    /// → the cylinders it propagates to; the others keep the default zone.
    pub zones: Option<BTreeMap<String, Vec<usize>>>,
    /// Scale of the sampled radii (default 1).
    pub radius_scale: Option<f64>,
    /// One-sided flesh: a link-frame vector `v`; each sample's radius is scaled by
    /// `1 + max(0, d·v)` (d its radial direction), so the flesh is `1 + |v|` times as thick
    /// on the side `v` points to and unchanged on the other half (default none). Makes a
    /// joint's angle limits differ in its two directions.
    pub thicken: Option<[f64; 3]>,
}

impl LinkSettings {
    /// `self` with the unset fields taken from `base`.
    fn over(&self, base: &LinkSettings) -> LinkSettings {
        macro_rules! pick {
            ($($f:ident),*) => { LinkSettings { $($f: self.$f.clone().or_else(|| base.$f.clone())),* } };
        }
        pick!(
            coated,
            collides,
            rings,
            samples,
            auto_resolution,
            fine_rings,
            fine_samples,
            stiffness,
            damping,
            damping_ratio,
            mass,
            mode,
            kappa,
            area_weight,
            zone_size,
            zones,
            radius_scale,
            thicken
        )
    }
}

/// A coating file (TOML): `[defaults]` then `[links.NAME]` tables.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CoatingFile {
    #[serde(default)]
    pub defaults: LinkSettings,
    #[serde(default)]
    pub links: BTreeMap<String, LinkSettings>,
    /// Where it was read from (for messages).
    #[serde(skip)]
    pub path: PathBuf,
}

#[derive(Debug, thiserror::Error)]
pub enum CoatError {
    #[error("{file}: {msg}")]
    File { file: String, msg: String },
    #[error("{file}: {table}.{field}: {msg}")]
    Field {
        file: String,
        table: String,
        field: String,
        msg: String,
    },
    #[error("link '{link}': {msg}")]
    Link { link: String, msg: String },
}

impl CoatingFile {
    pub fn read(path: &Path) -> Result<CoatingFile, CoatError> {
        let text = std::fs::read_to_string(path).map_err(|e| CoatError::File {
            file: path.display().to_string(),
            msg: format!("cannot read the coating file: {e}"),
        })?;
        Self::parse(&text, path)
    }

    /// A coating from TOML text (`path` names it in messages), checked.
    pub fn parse(text: &str, path: &Path) -> Result<CoatingFile, CoatError> {
        let file = path.display().to_string();
        let mut c: CoatingFile = toml::from_str(text).map_err(|e| CoatError::File {
            file: file.clone(),
            msg: format!("not a valid coating file: {}", e.to_string().trim()),
        })?;
        c.path = path.to_path_buf();
        c.validate()?;
        Ok(c)
    }

    pub fn validate(&self) -> Result<(), CoatError> {
        let file = self.path.display().to_string();
        let tables = std::iter::once(("defaults".to_string(), &self.defaults))
            .chain(self.links.iter().map(|(k, v)| (format!("links.{k}"), v)));
        for (table, s) in tables {
            let err = |field: &str, msg: String| CoatError::Field {
                file: file.clone(),
                table: table.clone(),
                field: field.into(),
                msg,
            };
            let positive = |field: &str, v: Option<f64>| match v {
                Some(x) if !(x > 0.0) || !x.is_finite() => {
                    Err(err(field, format!("must be a positive number, got {x}")))
                }
                _ => Ok(()),
            };
            positive("stiffness", s.stiffness)?;
            positive("mass", s.mass)?;
            positive("radius_scale", s.radius_scale)?;
            if let Some(v) = s.thicken {
                if v.iter().any(|x| !x.is_finite()) {
                    return Err(err("thicken", format!("must be finite, got {v:?}")));
                }
            }
            for (f, v) in [("damping", s.damping), ("damping_ratio", s.damping_ratio)] {
                if let Some(x) = v {
                    if !(x >= 0.0) || !x.is_finite() {
                        return Err(err(f, format!("must be ≥ 0, got {x}")));
                    }
                }
            }
            if let Some(k) = s.kappa {
                if !(k > -1.0 && k < 1.0) {
                    return Err(err("kappa", format!("must be in (-1, 1), got {k}")));
                }
            }
            if let Some(w) = s.area_weight {
                if !(0.0..=1.0).contains(&w) {
                    return Err(err("area_weight", format!("must be in [0, 1], got {w}")));
                }
            }
            if let Some(n) = s.samples {
                if n < 3 {
                    return Err(err("samples", format!("must be at least 3, got {n}")));
                }
            }
            if let Some(n) = s.rings {
                if n < 1 {
                    return Err(err("rings", format!("must be at least 1, got {n}")));
                }
            }
            if let Some(n) = s.fine_samples {
                if n < 3 {
                    return Err(err("fine_samples", format!("must be at least 3, got {n}")));
                }
            }
            if let Some(n) = s.fine_rings {
                if n < 1 {
                    return Err(err("fine_rings", format!("must be at least 1, got {n}")));
                }
            }
            if let Some(m) = &s.mode {
                if m != "intuitive" && m != "geometric" {
                    return Err(err(
                        "mode",
                        format!("'{m}' is not 'intuitive' or 'geometric'"),
                    ));
                }
            }
        }
        Ok(())
    }
}

/// What was coated, per link.
#[derive(Clone, Debug, Serialize)]
pub struct LinkReport {
    pub name: String,
    pub coated: bool,
    /// "primitive", "mesh", "inertia" or "none".
    pub source: String,
    pub rings: usize,
    pub samples_per_ring: usize,
    pub cylinders: usize,
    pub triangles: usize,
    /// Volume enclosed by the envelope at rest.
    pub volume_m3: f64,
    /// Volume of the geometry it was coated from (primitives, mesh or inertia box).
    pub geometry_volume_m3: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct CoatReport {
    pub links: Vec<LinkReport>,
    pub cylinders: usize,
    pub triangles: usize,
    pub rest_intersections: usize,
    pub adjustments: Vec<String>,
}

/// The coated flesh, what was done, and warnings (meshes that fell back to another source).
pub struct Coated {
    pub flesh: Flesh,
    pub report: CoatReport,
    pub warnings: Vec<String>,
}

const DEFAULT_RINGS: usize = 6;
const DEFAULT_SAMPLES: usize = 12;

/// A link's tube before it becomes an element: where it is and how to sample it.
#[derive(Clone)]
struct Tube {
    frame: usize,
    link: String,
    source: CoatSource,
    geometry: Geometry,
    geometry_volume: f64,
    origin: Vec3,
    axis: Vec3,
    u: Vec3,
    w: Vec3,
    t_min: f64,
    t_max: f64,
    reach: f64,
    radius_scale: f64,
    /// See [`LinkSettings::thicken`] (zero: none).
    thicken: Vec3,
    settings: LinkSettings,
    mass: f64,
    anchor: Vec3,
    /// Half-spaces `n · x ≤ d` (link frame) the element must keep to (see `coat`).
    planes: Vec<(Vec3, f64)>,
    /// Centre of the geometry's points, link frame.
    centroid: Vec3,
    /// The coating file its settings came from (for messages).
    coating_file: String,
}

/// Coat every link with mass (or as the coating file says).
pub fn coat(model: &Model, file: Option<&CoatingFile>) -> Result<Coated, CoatError> {
    let mut warnings = Vec::new();
    let empty = CoatingFile::default();
    let file = file.unwrap_or(&empty);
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
        let has_mass = frame.inertia.mass > 0.0;
        if !s.coated.unwrap_or(has_mass) {
            reports.push(LinkReport {
                name: frame.name.clone(),
                coated: false,
                source: "none".into(),
                rings: 0,
                samples_per_ring: 0,
                cylinders: 0,
                triangles: 0,
                volume_m3: 0.0,
                geometry_volume_m3: 0.0,
            });
            continue;
        }
        let mut tube = plan_tube(model, fi, s, &mut warnings)?;
        tube.coating_file = file.path.display().to_string();
        reports.push(LinkReport {
            name: frame.name.clone(),
            coated: true,
            source: tube.source.name().into(),
            rings: 0,
            samples_per_ring: 0,
            cylinders: 0,
            triangles: 0,
            volume_m3: 0.0,
            geometry_volume_m3: tube.geometry_volume,
        });
        tubes.push(tube);
    }

    // World placement of every frame at the zero configuration: the rest pose.
    let world = rest_frame_poses(model);

    let mut elements: Vec<Element> = tubes
        .iter()
        .map(|t| build_element(t))
        .collect::<Result<_, _>>()?;
    let unsplit: Vec<f64> = elements.iter().map(|e| e.volume(&e.rest)).collect();
    let mut adjustments = Vec::new();
    // Elements that overlap at rest are split by the plane halfway between their centres of
    // gravity (their springs' anchors): each keeps to its own side, its sample points and end
    // points pulled in along their springs. An anchor is on its own side, so every spring and
    // every envelope (the hull of its vertices' triangles) then stays there: no spring of one
    // can cross the other's envelope. New overlaps can only involve new pairs, so this ends.
    let mut split: Vec<(usize, usize)> = Vec::new();
    let mut remaining = 0;
    for _round in 0..tubes.len().max(1) {
        let crossings = rest_crossings(model, &elements, &world);
        remaining = crossings.len();
        let mut new_pairs: Vec<(usize, usize)> = crossings
            .iter()
            .map(|c| (c.element.min(c.other), c.element.max(c.other)))
            .filter(|p| !split.contains(p))
            .collect();
        new_pairs.sort_unstable();
        new_pairs.dedup();
        if new_pairs.is_empty() {
            break;
        }
        let mut rebuild: Vec<usize> = Vec::new();
        for &(a, b) in &new_pairs {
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
            let chosen = match (gb - ga).try_normalize(1e-9) {
                Some(n) => {
                    // The plane between the anchors that leaves the smaller of the two the most
                    // of its volume (a fair split of what they share).
                    let margin = (0.01 * gap).min(1e-3);
                    let full = |t: usize| elements[t].volume(&elements[t].rest).max(1e-300);
                    let (va, vb) = (full(a), full(b));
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
                    best.map(|b| b.1)
                }
                None => {
                    // One anchor for both (two fingers closed on each other): split at it,
                    // across the line between the geometries' centres; the springs then only
                    // meet at the anchor itself.
                    let ca = pose_a.transform_point(&tubes[a].centroid);
                    let cb = pose_b.transform_point(&tubes[b].centroid);
                    (cb - ca)
                        .try_normalize(1e-9)
                        .map(|n| planes_for(&n, &ga, 0.0))
                }
            };
            let Some(planes) = chosen else { continue };
            tubes[a].planes.push(planes[0]);
            tubes[b].planes.push(planes[1]);
            rebuild.extend([a, b]);
            split.push((a, b));
        }
        rebuild.sort_unstable();
        rebuild.dedup();
        for t in rebuild {
            elements[t] = build_element(&tubes[t])?;
        }
    }
    let kept = |e: usize| 100.0 * elements[e].volume(&elements[e].rest) / unsplit[e].max(1e-300);
    for &(a, b) in &split {
        adjustments.push(format!(
            "links '{}' and '{}' overlapped at rest: split by a plane between their centres of \
             gravity (they keep {:.0} % and {:.0} % of their volume after all splits)",
            elements[a].link,
            elements[b].link,
            kept(a),
            kept(b)
        ));
    }

    // Automatic resolution: each such link's fine flesh, from the same tube (its split planes
    // included), appended after every coarse element.
    use crate::flesh::element::Variant;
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
        if let Some(r) = reports.iter_mut().find(|r| r.name == e.link) {
            r.rings = e.rings;
            r.samples_per_ring = e.samples;
            r.cylinders = e.cylinders();
            r.triangles = tris;
            r.volume_m3 = e.volume(&e.rest);
        }
    }
    let flesh = Flesh {
        cylinders: offset,
        elements,
    };
    Ok(Coated {
        report: CoatReport {
            links: reports,
            cylinders: offset,
            triangles,
            rest_intersections: remaining,
            adjustments,
        },
        flesh,
        warnings,
    })
}

/// A unit vector orthogonal to `a`.
fn orthogonal(a: &Vec3) -> Vec3 {
    let pick = if a.x.abs() < 0.6 {
        Vec3::x()
    } else if a.y.abs() < 0.6 {
        Vec3::y()
    } else {
        Vec3::z()
    };
    (pick - a * a.dot(&pick)).normalize()
}

/// Decide a link's source, axis and extent.
fn plan_tube(
    model: &Model,
    fi: usize,
    s: LinkSettings,
    warnings: &mut Vec<String>,
) -> Result<Tube, CoatError> {
    let frame = &model.frames[fi];
    let link_err = |msg: String| CoatError::Link {
        link: frame.name.clone(),
        msg,
    };
    let mut geometry = Geometry::new();
    let mut points: Vec<Vec3> = Vec::new();
    let mut volume = 0.0;
    let mut source = None;
    // Primitives first, then meshes.
    for c in model.collisions.iter().filter(|c| c.frame == fi) {
        let Shape::Primitive(part) = &c.shape else {
            continue;
        };
        if !part.is_proper() {
            warnings.push(format!(
                "link '{}': a degenerate collision primitive is ignored",
                frame.name
            ));
            continue;
        }
        geometry.add(&c.origin, part).map_err(link_err)?;
        part.surface_points(&c.origin, &mut points);
        volume += part.volume();
        source = Some(CoatSource::Primitive);
    }
    if source.is_none() {
        for c in model.collisions.iter().filter(|c| c.frame == fi) {
            let Shape::Mesh { uri, path, scale } = &c.shape else {
                continue;
            };
            let Some(path) = path else { continue };
            match read_mesh(path) {
                Ok((v, t)) => {
                    let v: Vec<Vec3> = v.iter().map(|p| p.component_mul(scale)).collect();
                    let mesh_volume = super::SkinMesh {
                        vertices: v.clone(),
                        normals: Vec::new(),
                        triangles: t.clone(),
                    }
                    .volume()
                    .abs();
                    if let Err(e) = geometry.add(
                        &c.origin,
                        &Solid::Mesh {
                            vertices: v.clone(),
                            triangles: t.clone(),
                        },
                    ) {
                        warnings.push(format!(
                            "link '{}': mesh {uri}: {e}; trying the next source",
                            frame.name
                        ));
                        continue;
                    }
                    points.extend(v.iter().map(|p| c.origin.transform_point(p)));
                    volume += mesh_volume;
                    source = Some(CoatSource::Mesh);
                }
                Err(e) => warnings.push(format!(
                    "link '{}': {e:#}; trying the next source",
                    frame.name
                )),
            }
        }
    }
    let inertia = frame.inertia;
    if source.is_none() {
        // The box with the link's mass and inertia, at its CoG along its principal axes.
        let eig = inertia.inertia_com.symmetric_eigen();
        let m = inertia.mass.max(1e-9);
        let i = eig.eigenvalues;
        let mut dims = Vec3::new(
            (6.0 * (i[1] + i[2] - i[0]) / m).max(0.0).sqrt(),
            (6.0 * (i[0] + i[2] - i[1]) / m).max(0.0).sqrt(),
            (6.0 * (i[0] + i[1] - i[2]) / m).max(0.0).sqrt(),
        );
        // A point mass (zero tensor) gets the cube of water of its mass.
        let cube = (m / 1000.0).cbrt();
        for d in dims.iter_mut() {
            *d = d.max(0.25 * cube);
        }
        if dims.max() < 1e-6 {
            dims = Vec3::repeat(cube);
        }
        // Inertias inflated beyond any solid (placeholder values are common: the UR5's wrists
        // have the inertia of a 0.5 m box of 1.2 kg, 9 kg/m³) do not describe the shape: keep
        // the proportions, at the density of water.
        let density = m / (dims.x * dims.y * dims.z);
        if density < 100.0 {
            dims *= (density / 1000.0).cbrt();
            warnings.push(format!(
                "link '{}': its inertia is that of a {:.2} m box at {density:.0} kg/m³, too light for \
                 a solid: coated from a box of the same proportions at 1000 kg/m³ instead",
                frame.name,
                dims.max() * (1000.0 / density).cbrt()
            ));
        }
        let mut rot: Mat3 = eig.eigenvectors;
        if rot.determinant() < 0.0 {
            rot.column_mut(2).neg_mut();
        }
        let pose = Pose::new(rot, inertia.com);
        let solid = Solid::Box { size: dims };
        geometry.add(&pose, &solid).map_err(link_err)?;
        solid.surface_points(&pose, &mut points);
        volume = dims.x * dims.y * dims.z;
        source = Some(CoatSource::Inertia);
    }
    let source = source.unwrap();

    // The main axis: joint to the joint of the child continuing the chain (heaviest subtree).
    let children: Vec<usize> = (0..model.frames.len())
        .filter(|&c| model.frames[c].parent == Some(fi))
        .collect();
    let subtree_mass = |root: usize| -> f64 {
        let mut m = 0.0;
        let mut st = vec![root];
        while let Some(f) = st.pop() {
            m += model.frames[f].inertia.mass;
            st.extend((0..model.frames.len()).filter(|&c| model.frames[c].parent == Some(f)));
        }
        m
    };
    let continuation = children
        .iter()
        .copied()
        .filter(|&c| subtree_mass(c) > 0.0)
        .max_by(|&a, &b| subtree_mass(a).total_cmp(&subtree_mass(b)).then(b.cmp(&a)));
    // Several primitives usually overlap (a capsule made of a cylinder and two spheres): count
    // their union once.
    let primitives = model
        .collisions
        .iter()
        .filter(|c| c.frame == fi && matches!(c.shape, Shape::Primitive(_)))
        .count();
    if source == CoatSource::Primitive && primitives > 1 {
        let b = Aabb::of_points(&points);
        let pad = (b.max - b.min) * 0.02;
        volume = geometry.union_volume(&(b.min - pad), &(b.max + pad), 48);
    }
    let centroid = points.iter().sum::<Vec3>() / points.len().max(1) as f64;
    let size = points
        .iter()
        .map(|p| (p - centroid).norm())
        .fold(0.0, f64::max)
        .max(1e-4);
    let (origin, axis) = match continuation.map(|c| model.frames[c].joint_origin.trans) {
        // The joint-to-joint line, when it is long enough and runs through the geometry.
        Some(d)
            if d.norm() > 0.25 * size && {
                let a = d.normalize();
                (centroid - a * centroid.dot(&a)).norm() < 0.25 * size
            } =>
        {
            (Vec3::zeros(), d.normalize())
        }
        _ => {
            // Principal axis of the geometry's points.
            let mut cov = Mat3::zeros();
            for p in &points {
                let d = p - centroid;
                cov += d * d.transpose();
            }
            let eig = cov.symmetric_eigen();
            let k = eig.eigenvalues.imax();
            (
                centroid,
                eig.eigenvectors.column(k).into_owned().normalize(),
            )
        }
    };
    let (mut t_min, mut t_max) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut reach: f64 = 0.0;
    for p in &points {
        let t = (p - origin).dot(&axis);
        t_min = t_min.min(t);
        t_max = t_max.max(t);
        reach = reach.max(((p - origin) - axis * t).norm());
    }
    if !(t_max - t_min > 1e-6) {
        return Err(link_err("its geometry has no extent along any axis".into()));
    }
    let u = orthogonal(&axis);
    let w = axis.cross(&u);
    Ok(Tube {
        frame: fi,
        link: frame.name.clone(),
        source,
        geometry,
        geometry_volume: volume,
        origin,
        axis,
        u,
        w,
        t_min,
        t_max,
        reach: 2.0 * reach + 1e-3,
        radius_scale: s.radius_scale.unwrap_or(1.0),
        thicken: s.thicken.map(Vec3::from).unwrap_or_else(Vec3::zeros),
        planes: Vec::new(),
        centroid,
        coating_file: String::new(),
        mass: inertia.mass,
        anchor: inertia.com,
        settings: s,
    })
}

impl Tube {
    /// Pull `p` towards the anchor, along its spring, until it is inside every half-space.
    fn clip(&self, p: Vec3) -> Vec3 {
        let g = self.anchor;
        let mut s: f64 = 1.0;
        for (n, d) in &self.planes {
            let (ng, np) = (n.dot(&g), n.dot(&p));
            if np > *d && ng <= *d {
                s = s.min((d - ng) / (np - ng));
            }
        }
        g + (p - g) * s
    }
}

/// Sample a tube into an element.
fn build_element(t: &Tube) -> Result<Element, CoatError> {
    let s = &t.settings;
    let rings = s.rings.unwrap_or(DEFAULT_RINGS);
    let samples = s.samples.unwrap_or(DEFAULT_SAMPLES);
    let n = rings * samples;
    let mut radii = vec![f64::NAN; n];
    let mut centers = Vec::with_capacity(rings);
    let mut dirs = Vec::with_capacity(samples);
    for k in 0..samples {
        let a = k as f64 * std::f64::consts::TAU / samples as f64;
        dirs.push(t.u * a.cos() + t.w * a.sin());
    }
    for r in 0..rings {
        let tt = t.t_min + (r as f64 + 0.5) / rings as f64 * (t.t_max - t.t_min);
        let c = t.origin + t.axis * tt;
        centers.push(c);
        for (k, d) in dirs.iter().enumerate() {
            radii[r * samples + k] = t.geometry.outermost(&c, d, t.reach).unwrap_or(f64::NAN);
        }
    }
    // Rays that missed the geometry take their ring's mean (or the whole tube's).
    let mean = |xs: &[f64]| {
        let v: Vec<f64> = xs
            .iter()
            .copied()
            .filter(|x| x.is_finite() && *x > 0.0)
            .collect();
        (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
    };
    let all = mean(&radii).unwrap_or(0.1 * (t.t_max - t.t_min));
    for r in 0..rings {
        let ring_mean = mean(&radii[r * samples..(r + 1) * samples]).unwrap_or(all);
        for x in &mut radii[r * samples..(r + 1) * samples] {
            if !(x.is_finite() && *x > 0.0) {
                *x = ring_mean;
            }
        }
    }
    let mut axes = Vec::with_capacity(n);
    let mut rest = Vec::with_capacity(n);
    for r in 0..rings {
        for k in 0..samples {
            let side = 1.0 + dirs[k].dot(&t.thicken).max(0.0);
            let p = t.clip(centers[r] + dirs[k] * (radii[r * samples + k] * t.radius_scale * side));
            let d = p - t.anchor;
            let l = d.norm();
            let tiny = 1e-4 * (t.t_max - t.t_min);
            if l > tiny {
                axes.push(d / l);
                rest.push(l);
            } else {
                // Clipped onto the anchor (a split through a shared anchor): a stub pointing
                // into the element's own side.
                let inward = -t.planes.iter().map(|(n, _)| *n).sum::<Vec3>();
                let dir = inward
                    .try_normalize(1e-12)
                    .or_else(|| (centers[r] - t.anchor).try_normalize(1e-12))
                    .unwrap_or(t.axis);
                axes.push(dir);
                rest.push(tiny);
            }
        }
    }
    let ends = [
        t.clip(t.origin + t.axis * t.t_min),
        t.clip(t.origin + t.axis * t.t_max),
    ];
    let mean_radius = radii.iter().sum::<f64>() / n as f64 * t.radius_scale;
    let mass = s.mass.unwrap_or(0.1 * t.mass.max(1e-6) / n as f64);
    let stiffness = s.stiffness.unwrap_or_else(|| {
        let support = (n as f64 / 8.0).max(1.0);
        (t.mass.max(1e-6) * 9.81 / (support * 0.05 * mean_radius.max(1e-4))).max(1.0)
    });
    let damping = s
        .damping
        .unwrap_or_else(|| s.damping_ratio.unwrap_or(0.5) * 2.0 * (stiffness * mass).sqrt());
    let mode = match s.mode.as_deref() {
        Some("geometric") => PropagationMode::Geometric {
            area_weight: s.area_weight.unwrap_or(0.0),
        },
        _ => PropagationMode::Intuitive {
            kappa: s.kappa.unwrap_or(-0.3),
        },
    };
    let (mut zone_start, mut zone_index) =
        Element::default_zones(rings, samples, s.zone_size.unwrap_or(4));
    if let Some(zones) = &s.zones {
        // Rebuild the CSR with the explicit lists in place of the defaults.
        let mut lists: Vec<Vec<u32>> = (0..n)
            .map(|i| zone_index[zone_start[i] as usize..zone_start[i + 1] as usize].to_vec())
            .collect();
        for (key, list) in zones {
            let bad = |msg: String| CoatError::Field {
                file: t.coating_file.clone(),
                table: format!("links.{}", t.link),
                field: format!("zones.{key}"),
                msg,
            };
            let i: usize = key
                .parse()
                .map_err(|_| bad("the key must be a cylinder index".into()))?;
            if i >= n {
                return Err(bad(format!("cylinder {i} does not exist ({n} cylinders)")));
            }
            if let Some(j) = list.iter().find(|&&j| j >= n || j == i) {
                return Err(bad(format!("{j} is not another cylinder of this element")));
            }
            lists[i] = list.iter().map(|&j| j as u32).collect();
        }
        zone_start.clear();
        zone_index.clear();
        for l in &lists {
            zone_start.push(zone_index.len() as u32);
            zone_index.extend_from_slice(l);
        }
        zone_start.push(zone_index.len() as u32);
    }
    Ok(Element {
        link: t.link.clone(),
        frame: t.frame,
        source: t.source,
        rings,
        samples,
        offset: 0,
        anchor: t.anchor,
        axes,
        rest,
        ends,
        spring: SpringParams {
            stiffness,
            damping,
            mass,
        },
        mode,
        zone_start,
        zone_index,
        collides: t.settings.collides.unwrap_or(true),
        variant: crate::flesh::element::Variant::Only,
    })
}

/// A spring of one element that crosses another element's envelope at rest.
#[derive(Clone, Copy, Debug)]
pub struct Crossing {
    pub element: usize,
    pub cylinder: usize,
    pub other: usize,
    /// Where along the spring (anchor → sample point, 0..1) it first enters.
    pub fraction: f64,
}

/// Every spring (anchor → sample point) of each element that crosses another element's
/// envelope in the rest pose. Elements on the same rigid body never move relative to each
/// other and are not tested against each other.
pub fn rest_crossings(model: &Model, elements: &[Element], world: &[Pose]) -> Vec<Crossing> {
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
    let boxes: Vec<Aabb> = placed.iter().map(|(_, _, v)| Aabb::of_points(v)).collect();
    let body = |e: &Element| model.frames[e.frame].body;
    let mut out = Vec::new();
    for a in 0..elements.len() {
        for b in 0..elements.len() {
            if a == b || body(&elements[a]) == body(&elements[b]) || !boxes[a].intersects(&boxes[b])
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
