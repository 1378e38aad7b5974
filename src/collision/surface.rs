//! Surfaces as point sets and distances to them: how far a coating's skin stands from the
//! link's collision geometry (`coating::fidelity`).

use super::{to_parry, Geometry, PVec};
use crate::dynamics::spatial::Vec3;
use parry3d_f64::query::{PointQuery, Ray, RayCast};
use parry3d_f64::shape::{SharedShape, TriMesh};

/// Points spread over triangles in proportion to their area, `density` per m², at the R2
/// low-discrepancy sequence's barycentric coordinates: deterministic, without a generator. The
/// fractional remainder carries from one triangle to the next, so small triangles get their
/// share too.
#[derive(Clone, Copy, Debug)]
pub struct TriangleSampler {
    carry: f64,
    k: u64,
}

impl Default for TriangleSampler {
    fn default() -> Self {
        Self { carry: 0.5, k: 0 }
    }
}

impl TriangleSampler {
    pub fn triangle(&mut self, [a, b, c]: [Vec3; 3], density: f64, out: &mut Vec<Vec3>) {
        let (g1, g2) = (0.754_877_666_246_692_8, 0.569_840_290_998_053_2);
        self.carry += 0.5 * (b - a).cross(&(c - a)).norm() * density;
        while self.carry >= 1.0 {
            self.carry -= 1.0;
            self.k += 1;
            let (mut u, mut v) = ((self.k as f64 * g1).fract(), (self.k as f64 * g2).fract());
            if u + v > 1.0 {
                (u, v) = (1.0 - u, 1.0 - v);
            }
            out.push(a + (b - a) * u + (c - a) * v);
        }
    }
}

/// Points over a whole triangle mesh (see `TriangleSampler`).
pub fn sample_triangles(
    vertices: &[Vec3],
    triangles: &[[u32; 3]],
    density: f64,
    out: &mut Vec<Vec3>,
) {
    let mut s = TriangleSampler::default();
    for t in triangles {
        s.triangle(t.map(|i| vertices[i as usize]), density, out);
    }
}

/// The total area of triangles over `vertices`, m².
pub fn triangles_area(vertices: &[Vec3], triangles: &[[u32; 3]]) -> f64 {
    triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| vertices[i as usize]);
            0.5 * (b - a).cross(&(c - a)).norm()
        })
        .sum()
}

/// The root of `a` in a union-find forest (`parent[i] == i` at a root), halving the path.
pub(super) fn find_root(parent: &mut [usize], mut a: usize) -> usize {
    while parent[a] != a {
        parent[a] = parent[parent[a]];
        a = parent[a];
    }
    a
}

/// The connected pieces of a triangle mesh (by shared vertex indices), each re-indexed, when
/// there are several and each is closed (every edge in exactly two triangles): CAD exports make
/// a link's collision mesh of solids that pass through each other, and only their union's
/// outer surface is the link's. `None` otherwise (one piece, an open piece, or more than 64).
pub fn closed_pieces(
    vertices: &[Vec3],
    triangles: &[[u32; 3]],
) -> Option<Vec<(Vec<Vec3>, Vec<[u32; 3]>)>> {
    let n = vertices.len();
    let mut parent: Vec<usize> = (0..n).collect();
    for t in triangles {
        if t.iter().any(|&i| i as usize >= n) {
            return None;
        }
        let r = find_root(&mut parent, t[0] as usize);
        for &i in &t[1..] {
            let ri = find_root(&mut parent, i as usize);
            parent[ri] = r;
        }
    }
    let mut roots: Vec<usize> = triangles
        .iter()
        .map(|t| find_root(&mut parent, t[0] as usize))
        .collect();
    let mut distinct = roots.clone();
    distinct.sort_unstable();
    distinct.dedup();
    if distinct.len() < 2 || distinct.len() > 64 {
        return None;
    }
    let mut pieces = Vec::with_capacity(distinct.len());
    for &root in &distinct {
        let mut remap = vec![u32::MAX; n];
        let (mut v, mut t) = (Vec::new(), Vec::new());
        for (tri, _) in triangles
            .iter()
            .zip(&mut roots)
            .filter(|(_, r)| **r == root)
        {
            t.push(tri.map(|i| {
                let slot = &mut remap[i as usize];
                if *slot == u32::MAX {
                    *slot = v.len() as u32;
                    v.push(vertices[i as usize]);
                }
                *slot
            }));
        }
        let mut edges: Vec<(u32, u32)> = t
            .iter()
            .flat_map(|x| (0..3).map(move |e| (x[e].min(x[(e + 1) % 3]), x[e].max(x[(e + 1) % 3]))))
            .collect();
        edges.sort_unstable();
        let closed = edges.chunk_by(|a, b| a == b).all(|c| c.len() == 2);
        if !closed {
            return None;
        }
        // Outward, whatever the file's winding: a piece turned inside out would hold the world.
        let volume: f64 = t
            .iter()
            .map(|x| v[x[0] as usize].dot(&v[x[1] as usize].cross(&v[x[2] as usize])))
            .sum();
        if volume < 0.0 {
            t.iter_mut().for_each(|x| x.swap(1, 2));
        }
        pieces.push((v, t));
    }
    Some(pieces)
}

/// How far outward a surface sample is stepped to tell a face two parts share (interior)
/// from an outer one, m.
const NUDGE: f64 = 1e-3;

impl Geometry {
    /// Points on the outer surface of the union of the parts, about `density` per m²: each part's
    /// surface (primitives tessellated finely, then projected back onto the exact surface),
    /// less what lies inside another part.
    pub fn union_surface_samples(&self, density: f64) -> Vec<Vec3> {
        let mut out = Vec::new();
        let mut part = Vec::new();
        for (k, (pose, shape)) in self.shapes.iter().enumerate() {
            let Some((v, t)) = local_mesh(shape) else {
                continue;
            };
            let v: Vec<Vec3> = v.iter().map(|p| Vec3::new(p.x, p.y, p.z)).collect();
            let exact = shape.as_trimesh().is_none();
            let mut sampler = TriangleSampler::default();
            for tri in &t {
                let [a, b, c] = tri.map(|i| v[i as usize]);
                part.clear();
                sampler.triangle([a, b, c], density, &mut part);
                let normal = (b - a)
                    .cross(&(c - a))
                    .try_normalize(1e-300)
                    .unwrap_or_else(Vec3::z);
                for p in &part {
                    let mut q = to_parry(p);
                    if exact {
                        // Onto the true surface (the tessellation's facets lie inside it).
                        q = shape.project_local_point(q, false).point;
                    }
                    let w = pose.transform_point(q);
                    let n = pose.rotation * to_parry(&normal);
                    // Covered by another part: inside it, or on a face where two parts meet
                    // (a step outward lands inside the other).
                    let covered = (0..self.shapes.len()).any(|j| {
                        j != k && (self.part_contains(j, w) || self.part_contains(j, w + n * NUDGE))
                    });
                    if !covered {
                        out.push(Vec3::new(w.x, w.y, w.z));
                    }
                }
            }
        }
        out
    }

    /// Whether part `k` holds `p` (world point of the link frame): parry's exact test for a
    /// primitive, the winding number for a mesh (robust to its winding and to slivers).
    fn part_contains(&self, k: usize, p: PVec) -> bool {
        let (pose, s) = &self.shapes[k];
        match s.as_trimesh() {
            Some(m) => {
                let q = pose.inverse_transform_point(p);
                m.local_aabb().contains_local_point(q) && parity_inside(m, q)
            }
            None => s.contains_point(pose, p),
        }
    }

    /// Whether `p` is inside a part.
    pub fn contains(&self, p: &Vec3) -> bool {
        let q = to_parry(p);
        (0..self.shapes.len()).any(|k| self.part_contains(k, q))
    }

    /// A lower bound on `distance_to_union_surface(p)`: the distance from `p` to the nearest
    /// part's box (0 inside one).
    pub fn distance_lower_bound(&self, p: &Vec3) -> f64 {
        let q = to_parry(p);
        (0..self.shapes.len())
            .map(|k| self.box_distance(k, q))
            .fold(f64::INFINITY, f64::min)
    }

    /// Distance from `q` to part `k`'s box in the link frame (0 inside it): a lower bound on
    /// the distance to the part.
    fn box_distance(&self, k: usize, q: PVec) -> f64 {
        let (pose, s) = &self.shapes[k];
        let b = s.compute_aabb(pose);
        (b.mins - q).max(q - b.maxs).max(PVec::ZERO).length()
    }

    /// Distance from `p` to the outer surface of the union of the parts: outside, to the
    /// nearest part; inside, to the nearest point of a part's surface that no other part
    /// covers (`None` when every such projection is covered: deep in an overlap).
    pub fn distance_to_union_surface(&self, p: &Vec3) -> Option<f64> {
        let q = to_parry(p);
        let inside = self.shapes.len() >= 2 && self.contains(p);
        // Parts in the order of their boxes' distances: a part whose box lies farther than the
        // best distance found (less a margin for rounding) cannot hold a nearer point, and is
        // not projected onto. The same minimum as projecting onto every part.
        let mut order: Vec<(f64, usize)> = (0..self.shapes.len())
            .map(|k| (self.box_distance(k, q), k))
            .collect();
        order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut best: Option<f64> = None;
        for (bound, k) in order {
            if best.is_some_and(|d| bound > d * (1.0 + 1e-9) + 1e-12) {
                break;
            }
            let (pose, s) = &self.shapes[k];
            let x = s.project_point(pose, q, false).point;
            let d = (x - q).length();
            if best.is_some_and(|b| d >= b) {
                continue;
            }
            // Inside: a projection onto part k is on the union's surface unless another part
            // holds it (a nudge away from p tells a shared face: inward from p is where p is).
            if inside {
                let out = (x - q).normalize_or_zero() * NUDGE;
                if (0..self.shapes.len()).any(|j| j != k && self.part_contains(j, x + out)) {
                    continue;
                }
            }
            best = Some(best.map_or(d, |b| b.min(d)));
        }
        best
    }
}

/// A part's surface as triangles in its own frame (primitives tessellated finely); `None` for
/// unbounded shapes.
pub(super) fn local_mesh(shape: &SharedShape) -> Option<(Vec<PVec>, Vec<[u32; 3]>)> {
    Some(if let Some(s) = shape.as_ball() {
        s.to_trimesh(48, 24)
    } else if let Some(s) = shape.as_cuboid() {
        s.to_trimesh()
    } else if let Some(s) = shape.as_capsule() {
        s.to_trimesh(48, 24)
    } else if let Some(s) = shape.as_cylinder() {
        s.to_trimesh(48)
    } else if let Some(s) = shape.as_cone() {
        s.to_trimesh(48)
    } else if let Some(s) = shape.as_trimesh() {
        (s.vertices().to_vec(), s.indices().to_vec())
    } else {
        return None;
    })
}

/// Whether `p` is inside a closed triangle mesh: the parity of the crossings along each of three
/// skew rays (through the mesh's BVH), by majority, so that a ray grazing an edge or a vertex is
/// outvoted.
fn parity_inside(mesh: &TriMesh, p: PVec) -> bool {
    const DIRS: [[f64; 3]; 3] = [
        [0.577_350_3, 0.577_340_1, 0.577_360_5],
        [-0.267_261_2, 0.534_522_5, 0.801_783_7],
        [0.872_871_6, -0.218_217_9, 0.436_435_8],
    ];
    let mut votes = 0;
    for (k, d) in DIRS.iter().enumerate() {
        // Two rays that agree are the majority: the third is not cast.
        if k == 2 && votes != 1 {
            break;
        }
        let dir = PVec::new(d[0], d[1], d[2]).normalize();
        let (mut origin, mut crossings) = (p, 0u32);
        // Bounded: no ray crosses a mesh more often than it has triangles.
        for _ in 0..=mesh.indices().len() {
            match mesh.cast_local_ray(&Ray::new(origin, dir), f64::MAX, false) {
                Some(toi) => {
                    crossings += 1;
                    origin += dir * (toi + 1e-9);
                }
                None => break,
            }
        }
        votes += (crossings % 2) as u32;
    }
    votes >= 2
}

/// A closed triangle mesh, for distances to its surface and whether it holds a point.
pub struct MeshSurface {
    mesh: TriMesh,
}

impl MeshSurface {
    pub fn new(vertices: &[Vec3], triangles: &[[u32; 3]]) -> Result<Self, super::ShapeError> {
        let v: Vec<PVec> = vertices.iter().map(to_parry).collect();
        let mesh = TriMesh::new(v, triangles.to_vec()).map_err(super::ShapeError::Mesh)?;
        Ok(Self { mesh })
    }

    /// Whether `p` is inside (the winding number).
    pub fn contains(&self, p: &Vec3) -> bool {
        let q = to_parry(p);
        self.mesh.local_aabb().contains_local_point(q) && parity_inside(&self.mesh, q)
    }

    /// Distance from `p` to the surface.
    pub fn distance(&self, p: &Vec3) -> f64 {
        let q = to_parry(p);
        (self.mesh.project_local_point(q, false).point - q).length()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collision::Solid;
    use crate::dynamics::spatial::Pose;

    #[test]
    fn union_samples_lie_on_the_outer_surface() {
        // Two unit-radius balls 1 apart: samples on either sphere, none inside the other.
        let mut g = Geometry::new();
        for x in [0.0, 1.0] {
            let at = Pose::new(nalgebra::Matrix3::identity(), Vec3::new(x, 0.0, 0.0));
            g.add(&at, &Solid::Sphere { radius: 1.0 }).unwrap();
        }
        let s = g.union_surface_samples(2000.0);
        // The union's area: two spheres less two caps of height 0.5: 2 (4π − π) = 6π.
        let area = s.len() as f64 / 2000.0;
        assert!(
            (area / (6.0 * std::f64::consts::PI) - 1.0).abs() < 0.02,
            "{area}"
        );
        for p in &s {
            let d0 = p.norm();
            let d1 = (p - Vec3::new(1.0, 0.0, 0.0)).norm();
            // On one sphere and not inside the other (but for the seam, within the nudge).
            let on = |d: f64| (d - 1.0).abs() < 1e-9;
            assert!(
                (on(d0) && d1 >= 1.0 - 1e-5) || (on(d1) && d0 >= 1.0 - 1e-5),
                "{p:?}"
            );
        }
    }

    /// The box bound is a lower bound of the distance to the union's surface at every point of
    /// a grid around a sphere, a box and a mesh cube (0 inside a part's box), so that
    /// `nearest_along` may skip a point on it.
    #[test]
    fn the_box_bound_never_exceeds_the_distance_to_the_surface() {
        /// `distance_to_union_surface` by its definition: every part projected onto.
        fn union_distance_by_every_part(g: &Geometry, p: &Vec3) -> Option<f64> {
            let q = to_parry(p);
            let inside = g.shapes.len() >= 2 && g.contains(p);
            g.shapes
                .iter()
                .enumerate()
                .filter_map(|(k, (pose, s))| {
                    let x = s.project_point(pose, q, false).point;
                    let out = (x - q).normalize_or_zero() * NUDGE;
                    let covered = inside
                        && (0..g.shapes.len()).any(|j| j != k && g.part_contains(j, x + out));
                    (!covered).then(|| (x - q).length())
                })
                .reduce(f64::min)
        }
        let at =
            |x: f64, y: f64, z: f64| Pose::new(nalgebra::Matrix3::identity(), Vec3::new(x, y, z));
        let mut g = Geometry::new();
        g.add(&at(0.0, 0.0, 0.0), &Solid::Sphere { radius: 0.1 })
            .unwrap();
        g.add(
            &at(0.15, 0.0, 0.0),
            &Solid::Box {
                size: Vec3::new(0.1, 0.05, 0.2),
            },
        )
        .unwrap();
        let c = [
            [0, 0, 0],
            [1, 0, 0],
            [1, 1, 0],
            [0, 1, 0],
            [0, 0, 1],
            [1, 0, 1],
            [1, 1, 1],
            [0, 1, 1],
        ];
        let vertices: Vec<Vec3> = c
            .iter()
            .map(|v| Vec3::new(v[0] as f64, v[1] as f64, v[2] as f64) * 0.08)
            .collect();
        let triangles = vec![
            [0, 2, 1],
            [0, 3, 2],
            [4, 5, 6],
            [4, 6, 7],
            [0, 1, 5],
            [0, 5, 4],
            [2, 3, 7],
            [2, 7, 6],
            [1, 2, 6],
            [1, 6, 5],
            [0, 4, 7],
            [0, 7, 3],
        ];
        g.add(
            &at(-0.2, 0.05, -0.1),
            &Solid::Mesh {
                vertices,
                triangles,
            },
        )
        .unwrap();
        // A ball through the box's far end: an overlap, where a projection may be covered.
        g.add(&at(0.2, 0.0, 0.05), &Solid::Sphere { radius: 0.06 })
            .unwrap();
        let (mut checked, mut inside) = (0, 0);
        for i in 0..=12 {
            for j in 0..=12 {
                for k in 0..=12 {
                    let p = Vec3::new(-0.4, -0.3, -0.3)
                        + Vec3::new(i as f64, j as f64, k as f64) * 0.055;
                    let bound = g.distance_lower_bound(&p);
                    // The parts pruned by their boxes change nothing, to the bit.
                    assert_eq!(
                        g.distance_to_union_surface(&p).map(f64::to_bits),
                        union_distance_by_every_part(&g, &p).map(f64::to_bits),
                        "{p:?}"
                    );
                    if let Some(d) = g.distance_to_union_surface(&p) {
                        assert!(bound <= d + 1e-12, "{p:?}: bound {bound} > distance {d}");
                        checked += 1;
                    }
                    if g.contains(&p) {
                        assert_eq!(bound, 0.0, "{p:?} is inside a part");
                        inside += 1;
                    }
                }
            }
        }
        assert!(
            checked > 2000 && inside > 20,
            "{checked} checked, {inside} inside"
        );
    }
}
