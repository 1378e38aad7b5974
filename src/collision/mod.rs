//! Geometric queries on parry3d-f64. Since parry 0.26 does its math in glam, this module is
//! the one place where nalgebra values are converted to glam and back (nalgebra's
//! `convert-glam033`, glamx's `nalgebra` feature); the rest of the crate sees nalgebra only.

use crate::dynamics::spatial::{Pose, Vec3};
use nalgebra::{Isometry3, Rotation3, Translation3, UnitQuaternion};
use parry3d_f64::math::{Pose as PPose, Vector as PVec};
use parry3d_f64::query::Ray;
use parry3d_f64::shape::{SharedShape, TriMesh};

mod envelope;
mod groups;
mod ray_cylinder;
mod surface;
pub use envelope::{
    segment_inside, segment_triangle, Envelope, KnownWinding, Overlap, SegmentScratch,
    SLOPE_COS_MIN, TIGHT_MARGIN,
};
pub use surface::{closed_pieces, sample_triangles, triangles_area, MeshSurface};

#[inline]
fn to_parry(v: &Vec3) -> PVec {
    PVec::new(v.x, v.y, v.z)
}

/// The ray from `origin + reach·dir` back along `-dir` (the outermost surface is its first hit).
fn back_ray(origin: &Vec3, dir: &Vec3, reach: f64) -> Ray {
    Ray::new(to_parry(&(origin + dir * reach)), to_parry(&-dir))
}

/// The ray along segment `a → b` and the segment's length (`None` if it has none).
fn segment_ray(a: &Vec3, b: &Vec3) -> Option<(Ray, f64)> {
    let d = b - a;
    let len = d.norm();
    (len > 0.0).then(|| (Ray::new(to_parry(a), to_parry(&(d / len))), len))
}

/// parry's cylinders run along y, URDF's along z: the pose of a URDF cylinder's parry shape.
fn cylinder_pose(pose: &Pose) -> Pose {
    let to_z = Pose::new(
        *Rotation3::from_euler_angles(std::f64::consts::FRAC_PI_2, 0.0, 0.0).matrix(),
        Vec3::zeros(),
    );
    pose.compose(&to_z)
}

fn pose_to_parry(p: &Pose) -> PPose {
    let rot = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(p.rot));
    Isometry3::from_parts(Translation3::from(p.trans), rot).into()
}

/// An axis-aligned box, for broad-phase rejection.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    pub min: Vec3,
    pub max: Vec3,
}

impl Aabb {
    pub fn contains(&self, p: &Vec3) -> bool {
        (0..3).all(|k| self.min[k] <= p[k] && p[k] <= self.max[k])
    }

    pub fn of_points<'a>(pts: impl IntoIterator<Item = &'a Vec3>) -> Aabb {
        let mut b = Aabb {
            min: Vec3::repeat(f64::INFINITY),
            max: Vec3::repeat(f64::NEG_INFINITY),
        };
        for p in pts {
            b.min = b.min.inf(p);
            b.max = b.max.sup(p);
        }
        b
    }

    pub fn intersects(&self, o: &Aabb) -> bool {
        (0..3).all(|i| self.min[i] <= o.max[i] && o.min[i] <= self.max[i])
    }

    /// The axis-aligned box around this box moved by `pose`.
    pub fn transformed(&self, pose: &Pose) -> Aabb {
        let c = pose.transform_point(&((self.min + self.max) * 0.5));
        // The rotated box's half-extents: |R| h.
        let r = pose.rot.abs() * ((self.max - self.min) * 0.5);
        Aabb {
            min: c - r,
            max: c + r,
        }
    }
}

fn to_parry_box(b: &Aabb) -> parry3d_f64::bounding_volume::Aabb {
    parry3d_f64::bounding_volume::Aabb::new(to_parry(&b.min), to_parry(&b.max))
}

/// Segments fixed in one frame (an element's springs at rest, in its link frame) in a BVH:
/// which of them may meet a box, in O(log n) instead of a test per segment.
pub struct SegmentTree {
    bvh: parry3d_f64::partitioning::Bvh,
}

impl SegmentTree {
    pub fn new(segments: impl Iterator<Item = (Vec3, Vec3)>) -> Self {
        let leaves: Vec<_> = segments
            .map(|(a, b)| {
                to_parry_box(&Aabb {
                    min: a.inf(&b),
                    max: a.sup(&b),
                })
            })
            .collect();
        Self {
            bvh: parry3d_f64::partitioning::Bvh::from_leaves(
                parry3d_f64::partitioning::BvhBuildStrategy::Binned,
                &leaves,
            ),
        }
    }

    /// The segments whose boxes meet `b`, in increasing order, into `out` (cleared first).
    pub fn overlapping(&self, b: &Aabb, out: &mut Vec<u32>) {
        out.clear();
        let q = to_parry_box(b);
        out.extend(self.bvh.intersect_aabb(&q));
        out.sort_unstable();
    }
}

/// A link's collision geometry as parry shapes, for casting rays at it.
#[derive(Clone)]
pub struct Geometry {
    shapes: Vec<(PPose, SharedShape)>,
}

impl Geometry {
    pub fn new() -> Self {
        Self { shapes: Vec::new() }
    }

    /// Add a solid placed at `origin` in the link frame. Errors for degenerate meshes.
    pub fn add(&mut self, origin: &Pose, solid: &Solid) -> Result<(), ShapeError> {
        let (shape, pose) = parry_shape(solid, origin)?;
        self.shapes.push((pose, shape));
        Ok(())
    }

    /// Volume of the union of the parts, estimated on an `n³` grid of cell centres over the
    /// box `[lo, hi]` (overlapping primitives counted once). For closed solids only.
    pub fn union_volume(&self, lo: &Vec3, hi: &Vec3, n: usize) -> f64 {
        let d = (hi - lo) / n as f64;
        let mut inside = 0usize;
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    let p = lo
                        + Vec3::new(
                            (i as f64 + 0.5) * d.x,
                            (j as f64 + 0.5) * d.y,
                            (k as f64 + 0.5) * d.z,
                        );
                    let pp = to_parry(&p);
                    if self
                        .shapes
                        .iter()
                        .any(|(pose, s)| s.contains_point(pose, pp))
                    {
                        inside += 1;
                    }
                }
            }
        }
        inside as f64 * d.x * d.y * d.z
    }

    /// Distance from `origin` along unit `dir` to the outermost surface crossing within
    /// `reach` (a ray cast back from `origin + reach·dir`), or `None` if the ray misses.
    pub fn outermost(&self, origin: &Vec3, dir: &Vec3, reach: f64) -> Option<f64> {
        let ray = back_ray(origin, dir, reach);
        self.shapes
            .iter()
            .filter_map(|(p, s)| match s.as_cylinder() {
                Some(c) => ray_cylinder::cast(p, c, &ray, reach).map(|h| h.0),
                None => s.cast_ray(p, &ray, reach, true),
            })
            .map(|toi| reach - toi)
            .fold(None, |acc: Option<f64>, r| {
                Some(acc.map_or(r, |a| a.max(r)))
            })
    }

    /// [`Self::outermost`] with the outward unit normal of the surface there (`None` where
    /// parry gives none, e.g. exactly on an edge).
    pub fn outermost_normal(
        &self,
        origin: &Vec3,
        dir: &Vec3,
        reach: f64,
    ) -> Option<(f64, Option<Vec3>)> {
        let ray = back_ray(origin, dir, reach);
        self.shapes
            .iter()
            .filter_map(|(p, s)| match s.as_cylinder() {
                Some(c) => ray_cylinder::cast(p, c, &ray, reach),
                None => s
                    .cast_ray_and_get_normal(p, &ray, reach, true)
                    .map(|hit| (hit.time_of_impact, hit.normal)),
            })
            .map(|(toi, n)| {
                let n = Vec3::new(n.x, n.y, n.z);
                (reach - toi, n.try_normalize(1e-12))
            })
            .fold(None, |acc: Option<(f64, Option<Vec3>)>, h| match acc {
                Some(a) if a.0 >= h.0 => Some(a),
                _ => Some(h),
            })
    }
}

impl Default for Geometry {
    fn default() -> Self {
        Self::new()
    }
}

/// Why a solid has no collision shape.
#[derive(Debug, thiserror::Error)]
pub enum ShapeError {
    #[error("the plane's normal is zero")]
    ZeroNormal,
    /// parry's reason (its Debug form, as before: e.g. `EmptyIndices`).
    #[error("{0:?}")]
    Mesh(parry3d_f64::shape::TriMeshBuilderError),
}

/// A rigid solid in its own frame: a link's collision part or an obstacle.
#[derive(Clone, Debug, PartialEq)]
pub enum Solid {
    Sphere {
        radius: f64,
    },
    Box {
        size: Vec3,
    },
    /// Along z, centred.
    Cylinder {
        radius: f64,
        length: f64,
    },
    Capsule {
        radius: f64,
        length: f64,
    },
    /// Along z, its bounding box centred, the tip at +z (shape_msgs' CONE).
    Cone {
        radius: f64,
        length: f64,
    },
    /// The solid half-space below the plane through the origin with this outward normal.
    HalfSpace {
        normal: Vec3,
    },
    Mesh {
        vertices: Vec<Vec3>,
        triangles: Vec<[u32; 3]>,
    },
}

impl Solid {
    /// Points on the surface (corners, rims, poles) in the frame where the solid sits at
    /// `origin`, for axes and extents; none for half-spaces; a mesh's vertices.
    pub fn surface_points(&self, origin: &Pose, out: &mut Vec<Vec3>) {
        let mut push = |p: Vec3| out.push(origin.transform_point(&p));
        match self {
            Solid::Box { size } => {
                for i in 0..8 {
                    let s = |b: usize| if i & (1 << b) != 0 { 0.5 } else { -0.5 };
                    push(Vec3::new(s(0) * size.x, s(1) * size.y, s(2) * size.z));
                }
            }
            Solid::Cylinder { radius, length } | Solid::Capsule { radius, length } => {
                let extra = if matches!(self, Solid::Capsule { .. }) {
                    *radius
                } else {
                    0.0
                };
                for k in 0..16 {
                    let a = k as f64 * std::f64::consts::TAU / 16.0;
                    for z in [-0.5 * length, 0.5 * length] {
                        push(Vec3::new(radius * a.cos(), radius * a.sin(), z));
                    }
                }
                push(Vec3::new(0.0, 0.0, 0.5 * length + extra));
                push(Vec3::new(0.0, 0.0, -0.5 * length - extra));
            }
            Solid::Cone { radius, length } => {
                for k in 0..16 {
                    let a = k as f64 * std::f64::consts::TAU / 16.0;
                    push(Vec3::new(radius * a.cos(), radius * a.sin(), -0.5 * length));
                }
                push(Vec3::new(0.0, 0.0, 0.5 * length));
            }
            Solid::Sphere { radius } => {
                for d in [Vec3::x(), Vec3::y(), Vec3::z()] {
                    push(d * *radius);
                    push(-d * *radius);
                }
            }
            Solid::HalfSpace { .. } => {}
            Solid::Mesh { vertices, .. } => vertices.iter().for_each(|v| push(*v)),
        }
    }

    /// Its volume, m³ (infinite for a half-space; a mesh's is not computed here: 0).
    pub fn volume(&self) -> f64 {
        use std::f64::consts::PI;
        match self {
            Solid::Box { size } => size.x * size.y * size.z,
            Solid::Cylinder { radius, length } => PI * radius * radius * length,
            Solid::Capsule { radius, length } => {
                PI * radius * radius * (length + 4.0 / 3.0 * radius)
            }
            Solid::Cone { radius, length } => PI * radius * radius * length / 3.0,
            Solid::Sphere { radius } => 4.0 / 3.0 * PI * radius.powi(3),
            Solid::HalfSpace { .. } => f64::INFINITY,
            Solid::Mesh { .. } => 0.0,
        }
    }

    /// Every dimension positive (a box side, a radius; a length may be 0).
    pub fn is_proper(&self) -> bool {
        match self {
            Solid::Box { size } => size.iter().all(|x| *x > 0.0),
            Solid::Cylinder { radius, length } => *radius > 0.0 && *length >= 0.0,
            Solid::Capsule { radius, length } => *radius > 0.0 && *length >= 0.0,
            Solid::Cone { radius, length } => *radius > 0.0 && *length > 0.0,
            Solid::Sphere { radius } => *radius > 0.0,
            Solid::HalfSpace { normal } => normal.norm() > 0.0,
            Solid::Mesh { triangles, .. } => !triangles.is_empty(),
        }
    }
}

/// The parry shape of a solid placed at `pose`, and the pose parry needs (its cylinders run
/// along y, URDF's along z).
fn parry_shape(solid: &Solid, pose: &Pose) -> Result<(SharedShape, PPose), ShapeError> {
    let mut at = *pose;
    let shape = match solid {
        Solid::Sphere { radius } => SharedShape::ball(*radius),
        Solid::Box { size } => SharedShape::cuboid(0.5 * size.x, 0.5 * size.y, 0.5 * size.z),
        Solid::Cylinder { radius, length } => {
            at = cylinder_pose(pose);
            SharedShape::cylinder(0.5 * length, *radius)
        }
        Solid::Capsule { radius, length } => SharedShape::capsule_z(0.5 * length, *radius),
        Solid::Cone { radius, length } => {
            at = cylinder_pose(pose);
            SharedShape::cone(0.5 * length, *radius)
        }
        Solid::HalfSpace { normal } => {
            let n = normal.try_normalize(1e-12).ok_or(ShapeError::ZeroNormal)?;
            SharedShape::halfspace(to_parry(&n))
        }
        Solid::Mesh {
            vertices,
            triangles,
        } => {
            let v: Vec<PVec> = vertices.iter().map(to_parry).collect();
            SharedShape::new(TriMesh::new(v, triangles.clone()).map_err(ShapeError::Mesh)?)
        }
    };
    Ok((shape, pose_to_parry(&at)))
}

/// A rigid obstacle placed in the world.
pub struct Obstacle {
    shape: SharedShape,
    pose: PPose,
    /// parry's cylinders run along y: their pose carries a fixed turn (see `cylinder_pose`).
    turned: bool,
    /// `None` for unbounded shapes (half-spaces).
    pub aabb: Option<Aabb>,
    /// A half-space's local outward normal, and its world point and normal (for culling).
    local_normal: Option<Vec3>,
    plane: Option<(Vec3, Vec3)>,
}

impl Obstacle {
    /// A half-space's depth of point `x` below its plane (negative above); `None` for a
    /// bounded solid.
    pub fn plane_depth(&self, x: &Vec3) -> Option<f64> {
        self.plane.map(|(p, n)| -n.dot(&(x - p)))
    }

    /// A half-space's world outward normal; `None` for a bounded solid.
    pub fn plane_normal(&self) -> Option<Vec3> {
        self.plane.map(|(_, n)| n)
    }

    /// Whether both ends of a segment stand clear above a half-space's plane (by far more than
    /// parry's rounding): its ray cast would find nothing, and is not made. Most springs of an
    /// element near the ground are such (a skittle standing on it, a robot lying on it): the
    /// ray casts were a quarter of bowling's time (measured), and skipping them changes no bit.
    #[inline]
    fn segment_clear_of_plane(&self, a: &Vec3, b: &Vec3) -> bool {
        const CLEAR: f64 = 1e-9;
        match self.plane {
            Some((p, n)) => n.dot(&(a - p)) > CLEAR && n.dot(&(b - p)) > CLEAR,
            None => false,
        }
    }

    /// Whether a box lies wholly outside (a half-space) — no spring in it can touch.
    pub fn box_clear_of_plane(&self, b: &Aabb) -> bool {
        match self.plane {
            Some((p, n)) => {
                let c = (b.min + b.max) * 0.5;
                let h = (b.max - b.min) * 0.5;
                n.dot(&(c - p)) - n.abs().dot(&h) > 0.0
            }
            None => false,
        }
    }

    pub fn new(shape: &Solid, pose: &Pose) -> Result<Self, ShapeError> {
        let (s, pp) = parry_shape(shape, pose)?;
        let mut o = Self {
            shape: s,
            pose: pp,
            turned: matches!(shape, Solid::Cylinder { .. } | Solid::Cone { .. }),
            aabb: (!matches!(shape, Solid::HalfSpace { .. })).then_some(Aabb {
                min: Vec3::zeros(),
                max: Vec3::zeros(),
            }),
            local_normal: match shape {
                Solid::HalfSpace { normal } => normal.try_normalize(1e-12),
                _ => None,
            },
            plane: None,
        };
        o.set_pose(pose);
        Ok(o)
    }

    /// Move the obstacle (a scripted path): its pose and its box.
    pub fn set_pose(&mut self, pose: &Pose) {
        let at = if self.turned {
            cylinder_pose(pose)
        } else {
            *pose
        };
        self.pose = pose_to_parry(&at);
        if let Some(n) = self.local_normal {
            self.plane = Some((pose.trans, pose.rot * n));
        }
        if self.aabb.is_some() {
            let b = self.shape.compute_aabb(&self.pose);
            self.aabb = Some(Aabb {
                min: Vec3::new(b.mins.x, b.mins.y, b.mins.z),
                max: Vec3::new(b.maxs.x, b.maxs.y, b.maxs.z),
            });
        }
    }

    /// Where the segment `a → b` enters the obstacle, as a fraction of its length (0 when `a`
    /// is already inside), or `None`.
    pub fn segment_entry(&self, a: &Vec3, b: &Vec3) -> Option<f64> {
        if self.segment_clear_of_plane(a, b) {
            return None;
        }
        let (ray, len) = segment_ray(a, b)?;
        self.shape
            .cast_ray(&self.pose, &ray, len, true)
            .map(|toi| toi / len)
    }

    /// [`Self::segment_entry`] and the obstacle's outward unit normal there (`-(b - a)`'s
    /// direction when `a` is already inside, where the surface normal is undefined).
    pub fn segment_entry_normal(&self, a: &Vec3, b: &Vec3) -> Option<(f64, Vec3)> {
        if self.segment_clear_of_plane(a, b) {
            return None;
        }
        self.cast_segment(a, b)
    }

    /// [`Self::segment_entry_normal`] by parry's ray cast alone.
    fn cast_segment(&self, a: &Vec3, b: &Vec3) -> Option<(f64, Vec3)> {
        let (ray, len) = segment_ray(a, b)?;
        let hit = self
            .shape
            .cast_ray_and_get_normal(&self.pose, &ray, len, true)?;
        let n = Vec3::new(hit.normal.x, hit.normal.y, hit.normal.z);
        let d = (b - a) / len;
        let n = match n.try_normalize(1e-12) {
            Some(n) if hit.time_of_impact > 0.0 && n.dot(&d) < 0.0 => n,
            _ => -d,
        };
        Some((hit.time_of_impact / len, n))
    }
}

/// Broad phase: parry's bounding-volume hierarchy over boxes (one leaf per box, updated in
/// place every step, so nothing is allocated once the tree holds every leaf), and the
/// overlapping pairs it finds, sorted so that what follows does not depend on the tree's shape.
#[derive(Default)]
pub struct BroadPhase {
    bvh: parry3d_f64::partitioning::Bvh,
    workspace: parry3d_f64::partitioning::BvhWorkspace,
    /// Overlapping leaf pairs `(i, j)`, `i < j`, in increasing order.
    pub pairs: Vec<(u32, u32)>,
}

impl BroadPhase {
    /// Set leaf `i` to `boxes[i]` for every `i`, then collect the overlapping pairs.
    pub fn find_pairs(&mut self, boxes: &[Aabb]) {
        let to_bb = to_parry_box;
        if self.bvh.leaf_count() as usize != boxes.len() {
            // First call (or a new leaf count): build a balanced tree once.
            let leaves: Vec<_> = boxes.iter().map(to_bb).collect();
            // Room for every pair (up to 65 536) so that the list does not grow while stepping.
            let n = boxes.len();
            self.pairs
                .reserve((n * n.saturating_sub(1) / 2).min(1 << 16));
            self.bvh = parry3d_f64::partitioning::Bvh::from_leaves(
                parry3d_f64::partitioning::BvhBuildStrategy::Binned,
                &leaves,
            );
        } else {
            for (i, b) in boxes.iter().enumerate() {
                self.bvh.insert_or_update_partially(to_bb(b), i as u32, 0.0);
            }
            self.bvh.refit_without_opt();
        }
        self.pairs.clear();
        let pairs = &mut self.pairs;
        self.bvh
            .traverse_bvtt_single_tree::<false>(&mut self.workspace, &mut |a, b| {
                pairs.push((a.min(b), a.max(b)))
            });
        // The tree's leaf boxes are exact: keep only pairs whose boxes really overlap.
        pairs.retain(|&(a, b)| boxes[a as usize].intersects(&boxes[b as usize]));
        pairs.sort_unstable();
        pairs.dedup();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    proptest::proptest! {
        /// Skipping the ray cast of a segment clear above a plane changes nothing: parry finds
        /// no entry before the segment's end there either (any plane, any segment).
        #[test]
        fn a_segment_clear_of_a_plane_enters_it_nowhere(
            n in proptest::array::uniform3(-1.0f64..1.0),
            origin in proptest::array::uniform3(-2.0f64..2.0),
            a in proptest::array::uniform3(-2.0f64..2.0),
            b in proptest::array::uniform3(-2.0f64..2.0),
            near in 0.0f64..1e-6,
        ) {
            let n = Vec3::from(n);
            proptest::prop_assume!(n.norm() > 1e-3);
            let pose = Pose::new(
                *Rotation3::rotation_between(&Vec3::z(), &n.normalize())
                    .unwrap_or_else(|| Rotation3::from_axis_angle(&Vec3::x_axis(), std::f64::consts::PI))
                    .matrix(),
                Vec3::from(origin),
            );
            let o = Obstacle::new(&Solid::HalfSpace { normal: Vec3::z() }, &pose).unwrap();
            let (a, mut b) = (Vec3::from(a), Vec3::from(b));
            // Some segments end just above the plane, where rounding would matter.
            let (p, normal) = o.plane.unwrap();
            if near > 5e-7 {
                b -= normal * (normal.dot(&(b - p)) - near);
            }
            if o.segment_clear_of_plane(&a, &b) {
                proptest::prop_assert!(o.cast_segment(&a, &b).is_none_or(|(f, _)| f >= 1.0));
            } else {
                proptest::prop_assert_eq!(o.segment_entry_normal(&a, &b), o.cast_segment(&a, &b));
            }
        }
    }
    use crate::dynamics::spatial::Mat3;

    /// shape_msgs' cone: tip at +z, base at −z, bounding box centred.
    #[test]
    fn cone_points_up() {
        let cone = Solid::Cone {
            radius: 0.1,
            length: 0.4,
        };
        let o = Obstacle::new(&cone, &Pose::new(Mat3::identity(), Vec3::zeros())).unwrap();
        let b = o.aabb.unwrap();
        assert!((b.min - Vec3::new(-0.1, -0.1, -0.2)).norm() < 1e-9, "{b:?}");
        assert!((b.max - Vec3::new(0.1, 0.1, 0.2)).norm() < 1e-9, "{b:?}");
        // A horizontal segment near the base at x = ±0.09 meets it; near the tip it does not.
        let cross = |z: f64| o.segment_entry(&Vec3::new(-0.5, 0.0, z), &Vec3::new(-0.09, 0.0, z));
        assert!(cross(-0.19).is_some());
        assert!(cross(0.19).is_none());
        assert!((cone.volume() - std::f64::consts::PI * 0.01 * 0.4 / 3.0).abs() < 1e-12);
    }
}
