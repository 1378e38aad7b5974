//! How closely a coated robot's skin follows its collision geometry at rest: the two-sided
//! distance between the skin (as `coat --mesh` writes it) and the URDF's collision surface (the
//! outer surface of the union of every link's primitives or meshes; a link coated from its
//! inertia box is compared with that box), both sampled uniformly by area.
//!
//! Per link: its skin against its own geometry. For the robot: the outer surface of the union of
//! all skins against that of all geometries (a sample inside another link's skin, or geometry,
//! is not on the outer surface and is left out): where two links meet at a joint, neither the
//! hidden parts of their geometry nor those of their skins count.

use super::tube::link_surface;
use super::*;
use crate::collision::{sample_triangles, triangles_area, MeshSurface};
use crate::dynamics::kinematics::rest_frame_poses;
use crate::flesh::element::Variant;
use crate::flesh::{SkinResolution, Surface, Tessellator};

/// Mean, 95th percentile and largest of a set of distances, mm.
#[derive(Clone, Copy, Debug, Default, Serialize, PartialEq)]
pub struct Distances {
    pub mean: f64,
    pub p95: f64,
    pub max: f64,
}

impl Distances {
    /// Of distances in metres (sorted here).
    pub fn of(d: &mut [f64]) -> Distances {
        if d.is_empty() {
            return Distances::default();
        }
        d.sort_by(f64::total_cmp);
        let n = d.len();
        Distances {
            mean: 1e3 * d.iter().sum::<f64>() / n as f64,
            p95: 1e3 * d[((0.95 * n as f64).ceil() as usize).clamp(1, n) - 1],
            max: 1e3 * d[n - 1],
        }
    }
}

/// A two-sided distance.
#[derive(Clone, Copy, Debug, Default, Serialize, PartialEq)]
pub struct Fidelity {
    /// From points of the skin to the geometry's surface.
    pub skin_to_geometry: Distances,
    /// From points of the geometry's surface to the skin.
    pub geometry_to_skin: Distances,
}

/// Samples per link and side (spread by area, one density for both sides of a link).
const SAMPLES: f64 = 3000.0;

/// One link's skin at rest (one surface per element: a link cut into pieces has several) and its
/// geometry, sampled, in the link's frame.
struct LinkSurfaces {
    skins: Vec<MeshSurface>,
    on_geometry: Vec<Vec3>,
    on_skin: Vec<Vec3>,
}

impl LinkSurfaces {
    /// About `samples` points on each side (the skin's area sets one density for both; a skin
    /// sample inside another piece's skin is not on the link's outer surface and is left out);
    /// `None` when a skin is not a mesh parry takes.
    fn of(
        elements: &[&Element],
        geometry: &Geometry,
        res: SkinResolution,
        samples: f64,
        tess: &mut Tessellator,
        skin: &mut crate::flesh::SkinMesh,
    ) -> Option<LinkSurfaces> {
        let mut skins = Vec::with_capacity(elements.len());
        let mut meshes = Vec::with_capacity(elements.len());
        let mut area = 0.0;
        for e in elements {
            skin.clear();
            tess.tessellate(
                &Surface {
                    element: e,
                    lengths: &e.rest,
                },
                res,
                skin,
            );
            skins.push(MeshSurface::new(&skin.vertices, &skin.triangles).ok()?);
            area += triangles_area(&skin.vertices, &skin.triangles);
            meshes.push(skin.clone());
        }
        let density = samples / area.max(1e-12);
        let mut on_geometry = geometry.union_surface_samples(density);
        // A geometry far larger than its skin (an inertia box of placeholder values, parts
        // the tube does not reach) gets about as many samples, not as many per m².
        if on_geometry.len() as f64 > 2.0 * samples {
            on_geometry =
                geometry.union_surface_samples(density * samples / on_geometry.len() as f64);
        }
        let mut on_skin = Vec::new();
        let mut piece = Vec::new();
        for (k, m) in meshes.iter().enumerate() {
            piece.clear();
            sample_triangles(&m.vertices, &m.triangles, density, &mut piece);
            on_skin.extend(piece.iter().filter(|p| {
                !skins
                    .iter()
                    .enumerate()
                    .any(|(j, s)| j != k && s.contains(p))
            }));
        }
        Some(LinkSurfaces {
            skins,
            on_geometry,
            on_skin,
        })
    }

    /// The distance of skin sample `p` to the geometry (the nearest geometry sample stands in
    /// deep inside overlapping parts).
    fn skin_to_geometry(&self, geometry: &Geometry, p: &Vec3) -> f64 {
        geometry.distance_to_union_surface(p).unwrap_or_else(|| {
            self.on_geometry
                .iter()
                .map(|g| (g - p).norm())
                .fold(f64::INFINITY, f64::min)
        })
    }

    /// Every sample's distance to the other surface: skin to geometry, geometry to skin (the
    /// nearest piece's).
    fn distances(&self, geometry: &Geometry) -> (Vec<f64>, Vec<f64>) {
        (
            self.on_skin
                .iter()
                .map(|p| self.skin_to_geometry(geometry, p))
                .collect(),
            self.on_geometry
                .iter()
                .map(|p| skins_distance(&self.skins, p))
                .collect(),
        )
    }
}

/// The distance from `p` to the nearest of a link's skins.
fn skins_distance(skins: &[MeshSurface], p: &Vec3) -> f64 {
    skins
        .iter()
        .map(|s| s.distance(p))
        .fold(f64::INFINITY, f64::min)
}

/// The fidelity of one link's skin at rest (its elements') to `geometry` (its link's), on
/// about `samples` points per side; `None` when a skin is not a mesh parry takes.
pub(super) fn link_fidelity(
    elements: &[&Element],
    geometry: &Geometry,
    samples: f64,
) -> Option<Fidelity> {
    let (mut tess, mut skin) = Default::default();
    let s = LinkSurfaces::of(
        elements,
        geometry,
        SkinResolution::default(),
        samples,
        &mut tess,
        &mut skin,
    )?;
    let (mut sg, mut gs) = s.distances(geometry);
    Some(Fidelity {
        skin_to_geometry: Distances::of(&mut sg),
        geometry_to_skin: Distances::of(&mut gs),
    })
}

/// One coated link's two surfaces, placed at rest.
struct Side {
    link: String,
    /// World to link frame (the rest pose's inverse).
    to_link: Pose,
    geometry: Geometry,
    skins: Vec<MeshSurface>,
    /// The samples, world frame, and each one's distance to its own link's other surface.
    on_geometry: Vec<Vec3>,
    on_skin: Vec<Vec3>,
    skin_to_own: Vec<f64>,
    geometry_to_own: Vec<f64>,
    /// World boxes of the two surfaces.
    geometry_box: Aabb,
    skin_box: Aabb,
}

impl Side {
    fn geometry_distance(&self, p: &Vec3) -> Option<f64> {
        self.geometry
            .distance_to_union_surface(&self.to_link.transform_point(p))
    }
    fn skin_distance(&self, p: &Vec3) -> f64 {
        skins_distance(&self.skins, &self.to_link.transform_point(p))
    }
    fn skin_holds(&self, p: &Vec3) -> bool {
        self.skin_box.contains(p) && {
            let q = self.to_link.transform_point(p);
            self.skins.iter().any(|s| s.contains(&q))
        }
    }
    fn geometry_holds(&self, p: &Vec3) -> bool {
        self.geometry_box.contains(p) && self.geometry.contains(&self.to_link.transform_point(p))
    }
}

/// Whether a side other than `i` holds `p` (then `p` is not on the union's outer surface).
fn hidden(sides: &[Side], i: usize, p: &Vec3, holds: impl Fn(&Side, &Vec3) -> bool) -> bool {
    sides.iter().enumerate().any(|(j, o)| j != i && holds(o, p))
}

/// The distance from `p` to the nearest of the surfaces `dist` measures: `own`, its distance to
/// the surface of side `i` it belongs to, or that of another side whose box is nearer.
fn nearest(
    sides: &[Side],
    i: usize,
    own: f64,
    p: &Vec3,
    boxes: impl Fn(&Side) -> Aabb,
    dist: impl Fn(&Side, &Vec3) -> Option<f64>,
) -> f64 {
    let mut best = own;
    for (j, s) in sides.iter().enumerate() {
        let b = boxes(s);
        let gap = (b.min - p).sup(&(p - b.max)).sup(&Vec3::zeros()).norm();
        if j == i || gap >= best {
            continue;
        }
        if let Some(d) = dist(s, p) {
            best = best.min(d);
        }
    }
    best
}

/// The fidelity of every coated link of `model` (its flesh coated), by link name in element
/// order (a link of several pieces once, its pieces' skins together), and the robot's (the
/// union's outer surfaces, see the module's doc).
pub fn fidelity(model: &Model, res: SkinResolution) -> (Vec<(String, Fidelity)>, Fidelity) {
    let world = rest_frame_poses(model);
    let mut tess = Tessellator::default();
    let mut skin = crate::flesh::SkinMesh::default();
    let mut sides: Vec<Side> = Vec::new();
    // Each link's elements (its pieces, adjacent in element order), the fine flesh left out.
    let mut links: Vec<Vec<&Element>> = Vec::new();
    for e in &model.flesh.elements {
        if matches!(e.variant, Variant::Fine(_)) {
            continue;
        }
        match links.last_mut() {
            Some(l) if l[0].frame == e.frame => l.push(e),
            _ => links.push(vec![e]),
        }
    }
    for elements in &links {
        let e = elements[0];
        let mut ignored = Vec::new();
        let Ok(surface) = link_surface(model, e.frame, &mut ignored) else {
            continue;
        };
        let geometry = surface.geometry;
        let Some(surfaces) =
            LinkSurfaces::of(elements, &geometry, res, SAMPLES, &mut tess, &mut skin)
        else {
            continue;
        };
        let (skin_to_own, geometry_to_own) = surfaces.distances(&geometry);
        let pose = world[e.frame];
        let place =
            |v: &[Vec3]| -> Vec<Vec3> { v.iter().map(|p| pose.transform_point(p)).collect() };
        let (on_geometry, on_skin) = (place(&surfaces.on_geometry), place(&surfaces.on_skin));
        sides.push(Side {
            link: e.link.clone(),
            to_link: pose.inverse(),
            geometry,
            skins: surfaces.skins,
            skin_to_own,
            geometry_to_own,
            geometry_box: Aabb::of_points(&on_geometry),
            skin_box: Aabb::of_points(&on_skin),
            on_geometry,
            on_skin,
        });
    }
    let mut per_link = Vec::new();
    let (mut robot_sg, mut robot_gs) = (Vec::new(), Vec::new());
    for (i, side) in sides.iter().enumerate() {
        for (p, &own) in side.on_skin.iter().zip(&side.skin_to_own) {
            if !hidden(&sides, i, p, Side::skin_holds) {
                robot_sg.push(nearest(
                    &sides,
                    i,
                    own,
                    p,
                    |s| s.geometry_box,
                    Side::geometry_distance,
                ));
            }
        }
        for (p, &own) in side.on_geometry.iter().zip(&side.geometry_to_own) {
            if !hidden(&sides, i, p, Side::geometry_holds) {
                robot_gs.push(nearest(
                    &sides,
                    i,
                    own,
                    p,
                    |s| s.skin_box,
                    |s, p| Some(s.skin_distance(p)),
                ));
            }
        }
    }
    for mut side in sides {
        per_link.push((
            side.link,
            Fidelity {
                skin_to_geometry: Distances::of(&mut side.skin_to_own),
                geometry_to_skin: Distances::of(&mut side.geometry_to_own),
            },
        ));
    }
    let robot = Fidelity {
        skin_to_geometry: Distances::of(&mut robot_sg),
        geometry_to_skin: Distances::of(&mut robot_gs),
    };
    (per_link, robot)
}
