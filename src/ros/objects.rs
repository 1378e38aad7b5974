//! Obstacles from `/collision_object` (moveit_msgs/CollisionObject), checked and applied to a
//! [`World`] the same way by the node and by `replay`.
//!
//! An object is every obstacle of the world that bears its id, the scene's own included, so
//! that a MOVE or REMOVE can address those too. What each operation does (MoveIt's meaning):
//! - ADD: the object's shapes, placed at `header.frame_id` ∘ `pose` ∘ each shape's pose;
//!   an object of that id is replaced.
//! - APPEND: more shapes for the object (created if new); its pose stays.
//! - MOVE: the object to `header.frame_id` ∘ `pose`, its shapes rigidly with it (geometry in
//!   the message is ignored, with a warning). Two MOVEs at most [`MOVE_GAP_MAX`] apart give a
//!   velocity, Δposition / Δ(sim time of arrival): the object glides on at it for as long as the
//!   two were apart (or until the next MOVE), and the contact response (damping, friction, the
//!   energy check) sees it. Rotations are not extrapolated.
//! - REMOVE: the object; an empty id removes every obstacle.
//!
//! Frames: `""` or `world` (the world), or a robot link as named on /tf: the pose is read in
//! that link's frame at arrival, and the obstacle then stays in the world (it is not attached).
//! Planes `a x + b y + c z + d = 0` are solid on the side where the left side is negative
//! (normal `(a, b, c)` outward). PRISM primitives are not supported.
//!
//! A malformed object (negative or missing dimensions, a mesh index out of range, pose counts
//! that differ from shape counts, NaN, an unknown frame or id) is rejected as a whole, with a
//! warning naming the object id; the world is left as it was.

use super::msg::{self, CollisionObject, SolidPrimitive};
use super::Rejected;
use crate::collision::{Obstacle, Solid};
use crate::dynamics::spatial::{Pose, Vec3};
use crate::sim::world::{ObstaclePath, World};

/// Two MOVEs further apart than this (sim time, s) are a jump, not a motion: no velocity.
pub const MOVE_GAP_MAX: f64 = 1.0;

/// What the objects remember between messages: where each was last MOVEd, and when.
#[derive(Default)]
pub struct CollisionObjects {
    /// (id, world pose of the object's frame, sim time of the last MOVE).
    objects: Vec<(String, Pose, Option<f64>)>,
}

fn pose_of(p: &msg::Pose, what: &str, warn: &mut dyn FnMut(String)) -> Result<Pose, String> {
    let (t, q) = (&p.position, &p.orientation);
    let v = [t.x, t.y, t.z, q.x, q.y, q.z, q.w];
    if v.iter().any(|x| !x.is_finite()) {
        return Err(format!("{what} is not finite: {v:?}"));
    }
    let n = (q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w).sqrt();
    let rot = if n < 1e-9 {
        // MoveIt does the same with an all-zero quaternion.
        warn(format!("{what}: empty quaternion, taken as no rotation"));
        nalgebra::UnitQuaternion::identity()
    } else {
        nalgebra::UnitQuaternion::new_normalize(nalgebra::Quaternion::new(q.w, q.x, q.y, q.z))
    };
    Ok(Pose::from_quaternion(&rot, Vec3::new(t.x, t.y, t.z)))
}

/// The world pose of a frame named on /tf (or the world itself), now.
fn frame_pose(world: &World, frame: &str) -> Option<Pose> {
    let frame = frame.strip_prefix('/').unwrap_or(frame);
    if frame.is_empty() || frame == super::outputs::WORLD_FRAME {
        return Some(Pose::new(nalgebra::Matrix3::identity(), Vec3::zeros()));
    }
    for (bi, b) in world.bodies.iter().enumerate() {
        for (f, fr) in b.model.frames.iter().enumerate() {
            if super::outputs::link_frame(world, bi, &fr.name) == frame {
                return Some(b.frame_pose(f));
            }
        }
    }
    None
}

fn primitive(p: &SolidPrimitive, k: usize) -> Result<Solid, String> {
    let d = &p.dimensions;
    let what = format!("primitive {k}");
    let need = |n: usize, names: &str| -> Result<(), String> {
        if d.len() != n {
            return Err(format!(
                "{what}: needs {n} dimensions ({names}), got {}",
                d.len()
            ));
        }
        if let Some(x) = d.iter().find(|x| !(**x > 0.0 && x.is_finite())) {
            return Err(format!(
                "{what}: dimensions must be positive and finite, got {x} in {d:?}"
            ));
        }
        Ok(())
    };
    Ok(match p.r#type {
        SolidPrimitive::BOX => {
            need(3, "x, y, z")?;
            Solid::Box {
                size: Vec3::new(d[0], d[1], d[2]),
            }
        }
        SolidPrimitive::SPHERE => {
            need(1, "radius")?;
            Solid::Sphere { radius: d[0] }
        }
        SolidPrimitive::CYLINDER => {
            need(2, "height, radius")?;
            Solid::Cylinder {
                radius: d[1],
                length: d[0],
            }
        }
        SolidPrimitive::CONE => {
            need(2, "height, radius")?;
            Solid::Cone {
                radius: d[1],
                length: d[0],
            }
        }
        SolidPrimitive::PRISM => return Err(format!("{what}: PRISM is not supported")),
        t => {
            return Err(format!(
                "{what}: unknown type {t} (BOX 1, SPHERE 2, CYLINDER 3, CONE 4)"
            ))
        }
    })
}

fn mesh(m: &msg::Mesh, k: usize) -> Result<Solid, String> {
    let what = format!("mesh {k}");
    if m.triangles.is_empty() {
        return Err(format!("{what}: no triangles"));
    }
    let vertices: Vec<Vec3> = m
        .vertices
        .iter()
        .map(|p| Vec3::new(p.x, p.y, p.z))
        .collect();
    if let Some(i) = vertices
        .iter()
        .position(|v| !v.iter().all(|x| x.is_finite()))
    {
        return Err(format!("{what}: vertex {i} is not finite"));
    }
    let n = vertices.len();
    let mut triangles = Vec::with_capacity(m.triangles.len());
    for (i, t) in m.triangles.iter().enumerate() {
        if let Some(&v) = t.vertex_indices.iter().find(|&&v| v as usize >= n) {
            return Err(format!(
                "{what}: triangle {i} names vertex {v}, but there are {n} vertices"
            ));
        }
        triangles.push(t.vertex_indices);
    }
    let flat = triangles.iter().all(|t| {
        let [a, b, c] = t.map(|k| vertices[k as usize]);
        (b - a).cross(&(c - a)).norm() < 1e-15
    });
    if flat {
        return Err(format!("{what}: degenerate (no triangle has area)"));
    }
    Ok(Solid::Mesh {
        vertices,
        triangles,
    })
}

/// A plane as a half-space at the origin of the pose it returns (relative to the plane's own).
fn plane(p: &msg::Plane, k: usize) -> Result<(Solid, Pose), String> {
    let [a, b, c, d] = p.coef;
    let n = Vec3::new(a, b, c);
    if !p.coef.iter().all(|x| x.is_finite()) || n.norm() < 1e-12 {
        return Err(format!(
            "plane {k}: coefficients {:?} do not define a plane",
            p.coef
        ));
    }
    let at = Pose::new(nalgebra::Matrix3::identity(), -n * (d / n.norm_squared()));
    Ok((Solid::HalfSpace { normal: n }, at))
}

/// Every shape of an ADD or APPEND (primitives, meshes, planes) with its pose in the object's
/// frame, each checked; `Err` names the first bad one.
fn shapes_of(
    m: &CollisionObject,
    warn: &mut dyn FnMut(String),
) -> Result<Vec<(Solid, Pose)>, String> {
    let counts = [
        ("primitives", m.primitives.len(), m.primitive_poses.len()),
        ("meshes", m.meshes.len(), m.mesh_poses.len()),
        ("planes", m.planes.len(), m.plane_poses.len()),
    ];
    for (what, n, poses) in counts {
        if n != poses {
            return Err(format!("{n} {what} but {poses} poses"));
        }
    }
    let mut shapes: Vec<(Solid, Pose)> = Vec::new();
    for (k, (p, at)) in m.primitives.iter().zip(&m.primitive_poses).enumerate() {
        shapes.push((
            primitive(p, k)?,
            pose_of(at, &format!("primitive pose {k}"), warn)?,
        ));
    }
    for (k, (s, at)) in m.meshes.iter().zip(&m.mesh_poses).enumerate() {
        shapes.push((mesh(s, k)?, pose_of(at, &format!("mesh pose {k}"), warn)?));
    }
    for (k, (s, at)) in m.planes.iter().zip(&m.plane_poses).enumerate() {
        let (solid, off) = plane(s, k)?;
        let at = pose_of(at, &format!("plane pose {k}"), warn)?.compose(&off);
        shapes.push((solid, at));
    }
    if shapes.is_empty() {
        return Err("no shapes (primitives, meshes or planes)".into());
    }
    Ok(shapes)
}

impl CollisionObjects {
    /// Applies one message received at the world's time: the world changes only if the whole
    /// object is good. `Err` says why not, naming the object.
    pub fn apply(
        &mut self,
        world: &mut World,
        m: &CollisionObject,
        warn: &mut dyn FnMut(String),
    ) -> Result<(), Rejected> {
        let name = format!("/collision_object '{}'", m.id);
        self.apply_inner(world, m, &name, warn)
            .map_err(|e| Rejected(format!("{name}: {e}: rejected")))
    }

    fn apply_inner(
        &mut self,
        world: &mut World,
        m: &CollisionObject,
        name: &str,
        warn: &mut dyn FnMut(String),
    ) -> Result<(), String> {
        let t = world.t;
        let op = m.operation;
        if op > CollisionObject::MOVE {
            return Err(format!(
                "unknown operation {op} (ADD 0, REMOVE 1, APPEND 2, MOVE 3)"
            ));
        }
        if op == CollisionObject::REMOVE {
            let remove: Vec<bool> = world
                .obstacles
                .iter()
                .map(|o| m.id.is_empty() || o.name == m.id)
                .collect();
            if !remove.contains(&true) {
                return Err("no such object to remove".into());
            }
            world.remove_obstacles(&remove);
            self.objects.retain(|o| !m.id.is_empty() && o.0 != m.id);
            world.obstacles_changed();
            return Ok(());
        }
        if m.id.is_empty() {
            return Err("an object needs an id".into());
        }
        let frame = frame_pose(world, &m.header.frame_id).ok_or_else(|| {
            format!(
                "unknown frame '{}' (the world '{}', or a robot link as on /tf)",
                m.header.frame_id,
                super::outputs::WORLD_FRAME
            )
        })?;
        let object_pose = frame.compose(&pose_of(&m.pose, "pose", warn)?);
        let existing: Vec<usize> = (0..world.obstacles.len())
            .filter(|&k| world.obstacles[k].name == m.id)
            .collect();
        // Where the object's frame is now: tracked, or (a scene's obstacle) its first shape.
        let tracked = self.objects.iter().position(|o| o.0 == m.id);
        let current = tracked
            .map(|i| self.objects[i].1)
            .or_else(|| existing.first().map(|&k| world.obstacles[k].path.pose(t)));

        if op == CollisionObject::MOVE {
            let Some(from) = current.filter(|_| !existing.is_empty()) else {
                return Err("MOVE of an object that does not exist".into());
            };
            if !(m.primitives.is_empty() && m.meshes.is_empty() && m.planes.is_empty()) {
                warn(format!("{name}: MOVE ignores the geometry in the message"));
            }
            let last = tracked.and_then(|i| self.objects[i].2);
            let (velocity, until) = match last {
                Some(t1) if t > t1 && t - t1 <= MOVE_GAP_MAX => {
                    ((object_pose.trans - from.trans) / (t - t1), t + (t - t1))
                }
                _ => (Vec3::zeros(), f64::INFINITY),
            };
            for &k in &existing {
                let rel = from.inverse().compose(&world.obstacles[k].path.pose(t));
                let p = &mut world.obstacles[k].path;
                *p = ObstaclePath {
                    velocity,
                    t0: t,
                    until,
                    static_friction: p.static_friction,
                    ..ObstaclePath::fixed(object_pose.compose(&rel), p.friction)
                };
            }
            match tracked {
                Some(i) => self.objects[i] = (m.id.clone(), object_pose, Some(t)),
                None => self.objects.push((m.id.clone(), object_pose, Some(t))),
            }
            world.obstacles_changed();
            return Ok(());
        }

        // ADD or APPEND: every shape checked before the world changes.
        let shapes = shapes_of(m, warn)?;
        // An APPEND to an existing object keeps that object's frame.
        let base = match (op, current) {
            (CollisionObject::APPEND, Some(c)) if !existing.is_empty() => c,
            _ => object_pose,
        };
        let mut built = Vec::with_capacity(shapes.len());
        for (k, (solid, at)) in shapes.iter().enumerate() {
            let pose = object_pose.compose(at);
            let o = Obstacle::new(solid, &pose).map_err(|e| format!("shape {k}: {e}"))?;
            built.push((o, pose));
        }
        if op == CollisionObject::ADD && !existing.is_empty() {
            let remove: Vec<bool> = world.obstacles.iter().map(|o| o.name == m.id).collect();
            world.remove_obstacles(&remove);
        }
        for (o, pose) in built {
            world.add_obstacle(&m.id, o, &pose, 0.0);
        }
        let entry = (m.id.clone(), base, None);
        match tracked {
            Some(i) => self.objects[i] = entry,
            None => self.objects.push(entry),
        }
        world.obstacles_changed();
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ros::msg::{Header, Mesh, MeshTriangle, Plane, Point, Quaternion};

    fn pendulum() -> World {
        let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/pendulum.urdf");
        robot(urdf)
    }

    /// One fixed-base robot named "robot", coated, 1 ms steps, no obstacles.
    pub(super) fn robot(urdf: &str) -> World {
        let scene = crate::sim::scene::SceneFile {
            bodies: vec![crate::sim::scene::BodySpec::new("robot", urdf)],
            ..Default::default()
        };
        World::new(&scene).unwrap()
    }

    fn at(x: f64, y: f64, z: f64) -> msg::Pose {
        msg::Pose {
            position: Point { x, y, z },
            orientation: Quaternion::default(),
        }
    }

    fn object(id: &str, frame: &str, op: u8, pose: msg::Pose) -> CollisionObject {
        CollisionObject {
            header: Header {
                frame_id: frame.into(),
                ..Default::default()
            },
            id: id.into(),
            pose,
            operation: op,
            ..Default::default()
        }
    }

    fn sphere(r: f64) -> SolidPrimitive {
        SolidPrimitive {
            r#type: SolidPrimitive::SPHERE,
            dimensions: vec![r],
            ..Default::default()
        }
    }

    fn quiet() -> impl FnMut(String) {
        |_| {}
    }

    #[test]
    fn add_in_a_link_frame_touches_that_link() {
        let mut w = pendulum();
        let mut objs = CollisionObjects::default();
        assert!(w.contacts.is_empty());
        // A ball 6 cm beside the bob's centre (bob r = 5 cm, coated): in the bob's frame.
        let mut m = object("ball", "bob", CollisionObject::ADD, at(0.0, 0.0, -0.5));
        m.primitives.push(sphere(0.02));
        m.primitive_poses.push(at(0.06, 0.0, 0.0));
        objs.apply(&mut w, &m, &mut quiet()).unwrap();
        assert_eq!(w.obstacles.len(), 1);
        assert_eq!(w.obstacles[0].name, "ball");
        // The bob hangs: its centre at (0, 0, 0.5) in the world; the ball's at (0.06, 0, 0.5).
        let b = w.obstacles[0].solid.aabb.unwrap();
        let c = (b.min + b.max) * 0.5;
        assert!((c - Vec3::new(0.06, 0.0, 0.5)).norm() < 1e-12, "{c}");
        assert!(
            !w.contacts.is_empty(),
            "the ball presses into the bob's flesh"
        );
        let out = crate::ros::outputs::contacts(&w);
        assert!(out
            .contacts
            .iter()
            .all(|c| c.link == "bob" && c.other_body == "ball"));
        // Pushed towards −x, away from the ball.
        let f: f64 = w.contacts.iter().map(|c| c.force.x).sum();
        assert!(f < 0.0, "{f}");
        // REMOVE: gone, contacts too.
        let r = object("ball", "", CollisionObject::REMOVE, at(0.0, 0.0, 0.0));
        objs.apply(&mut w, &r, &mut quiet()).unwrap();
        assert!(w.obstacles.is_empty() && w.contacts.is_empty());
    }

    #[test]
    fn successive_moves_give_a_velocity() {
        let mut w = pendulum();
        let mut objs = CollisionObjects::default();
        let mut m = object("box", "world", CollisionObject::ADD, at(1.0, 0.0, 0.0));
        m.primitives.push(SolidPrimitive {
            r#type: SolidPrimitive::BOX,
            dimensions: vec![0.1, 0.2, 0.3],
            ..Default::default()
        });
        m.primitive_poses.push(at(0.0, 0.0, 0.1));
        objs.apply(&mut w, &m, &mut quiet()).unwrap();
        let mv = |x: f64| object("box", "world", CollisionObject::MOVE, at(x, 0.0, 0.0));
        // A first MOVE has no predecessor: a jump, no velocity.
        w.t = 1.0;
        objs.apply(&mut w, &mv(1.1), &mut quiet()).unwrap();
        assert_eq!(w.obstacles[0].path.velocity(1.0), Vec3::zeros());
        assert!((w.obstacles[0].path.pose(1.0).trans - Vec3::new(1.1, 0.0, 0.1)).norm() < 1e-12);
        // 0.1 s later 0.02 m further: 0.2 m/s, gliding for 0.1 s then holding.
        w.t = 1.1;
        objs.apply(&mut w, &mv(1.12), &mut quiet()).unwrap();
        let p = &w.obstacles[0].path;
        assert!((p.velocity(1.15) - Vec3::new(0.2, 0.0, 0.0)).norm() < 1e-9);
        assert!((p.pose(1.15).trans.x - 1.13).abs() < 1e-9);
        assert_eq!(p.velocity(1.25), Vec3::zeros());
        assert!((p.pose(5.0).trans.x - 1.14).abs() < 1e-9);
        // Too long a gap: a jump again.
        w.t = 3.0;
        objs.apply(&mut w, &mv(2.0), &mut quiet()).unwrap();
        assert_eq!(w.obstacles[0].path.velocity(3.0), Vec3::zeros());
    }

    #[test]
    fn malformed_objects_are_rejected_and_change_nothing() {
        let mut w = pendulum();
        let mut objs = CollisionObjects::default();
        let good = {
            let mut m = object("thing", "world", CollisionObject::ADD, at(2.0, 0.0, 0.0));
            m.primitives.push(sphere(0.1));
            m.primitive_poses.push(at(0.0, 0.0, 0.0));
            m
        };
        let mut cases: Vec<(CollisionObject, &str)> = Vec::new();
        let mut m = good.clone();
        m.primitives[0].dimensions = vec![-0.1];
        cases.push((m, "positive"));
        let mut m = good.clone();
        m.primitives[0] = SolidPrimitive {
            r#type: SolidPrimitive::BOX,
            dimensions: vec![0.1, 0.1],
            ..Default::default()
        };
        cases.push((m, "needs 3 dimensions"));
        let mut m = good.clone();
        m.primitives[0].r#type = SolidPrimitive::PRISM;
        cases.push((m, "PRISM"));
        let mut m = good.clone();
        m.primitives[0].r#type = 9;
        cases.push((m, "unknown type 9"));
        let mut m = good.clone();
        m.primitive_poses.clear();
        cases.push((m, "1 primitives but 0 poses"));
        let mut m = good.clone();
        m.primitive_poses[0].position.x = f64::NAN;
        cases.push((m, "not finite"));
        let mut m = good.clone();
        m.header.frame_id = "no_such_link".into();
        cases.push((m, "unknown frame 'no_such_link'"));
        let mut m = good.clone();
        m.id.clear();
        cases.push((m, "needs an id"));
        let mut m = good.clone();
        m.operation = 7;
        cases.push((m, "unknown operation 7"));
        let mut m = good.clone();
        m.operation = CollisionObject::MOVE;
        cases.push((m, "does not exist"));
        let mut m = good.clone();
        m.primitives.clear();
        m.primitive_poses.clear();
        cases.push((m, "no shapes"));
        let mut m = good.clone();
        m.meshes.push(Mesh {
            triangles: vec![MeshTriangle {
                vertex_indices: [0, 1, 3],
            }],
            vertices: vec![Point::default(); 3],
        });
        m.mesh_poses.push(at(0.0, 0.0, 0.0));
        cases.push((m, "triangle 0 names vertex 3, but there are 3 vertices"));
        let mut m = good.clone();
        m.planes.push(Plane {
            coef: [0.0, 0.0, 0.0, 1.0],
        });
        m.plane_poses.push(at(0.0, 0.0, 0.0));
        cases.push((m, "plane 0"));
        let r = object("ghost", "", CollisionObject::REMOVE, at(0.0, 0.0, 0.0));
        cases.push((r, "no such object"));
        for (m, why) in &cases {
            let e = objs.apply(&mut w, m, &mut quiet()).unwrap_err().0;
            assert!(
                e.contains(&format!("'{}'", m.id)) && e.contains(why) && e.ends_with("rejected"),
                "{e} (wanted {why})"
            );
            assert!(w.obstacles.is_empty(), "{why}");
        }
        objs.apply(&mut w, &good, &mut quiet()).unwrap();
        assert_eq!(w.obstacles.len(), 1);
    }

    #[test]
    fn planes_meshes_cones_and_append() {
        let mut w = pendulum();
        let mut objs = CollisionObjects::default();
        // A ceiling solid above z = 0.53, its normal down (−2 z + 1.06 < 0): the bob's kernel
        // (centre 0.5 m, r 5 cm, its flesh inside that) dips into it.
        let mut m = object("floor", "world", CollisionObject::ADD, at(0.0, 0.0, 0.0));
        m.planes.push(Plane {
            coef: [0.0, 0.0, -2.0, 1.06],
        });
        m.plane_poses.push(at(0.0, 0.0, 0.0));
        objs.apply(&mut w, &m, &mut quiet()).unwrap();
        assert!(!w.contacts.is_empty());
        assert!(w.contacts.iter().all(|c| (c.normal.z + 1.0).abs() < 1e-12));
        assert!(w.contacts.iter().all(|c| (c.point.z - 0.53).abs() < 1e-9));
        // APPEND a tetrahedron mesh and a cone to it, far away.
        let mut a = object("floor", "world", CollisionObject::APPEND, at(5.0, 0.0, 0.0));
        a.meshes.push(Mesh {
            triangles: [[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]]
                .map(|vertex_indices| MeshTriangle { vertex_indices })
                .to_vec(),
            vertices: vec![
                Point::default(),
                Point {
                    x: 1.0,
                    y: 0.0,
                    z: 0.0,
                },
                Point {
                    x: 0.0,
                    y: 1.0,
                    z: 0.0,
                },
                Point {
                    x: 0.0,
                    y: 0.0,
                    z: 1.0,
                },
            ],
        });
        a.mesh_poses.push(at(0.0, 0.0, 0.0));
        a.primitives.push(SolidPrimitive {
            r#type: SolidPrimitive::CONE,
            dimensions: vec![0.4, 0.1],
            ..Default::default()
        });
        a.primitive_poses.push(at(0.0, 3.0, 0.0));
        objs.apply(&mut w, &a, &mut quiet()).unwrap();
        assert_eq!(w.obstacles.len(), 3);
        let cone = w.obstacles[1].solid.aabb.unwrap();
        assert!(
            (cone.max - Vec3::new(5.1, 3.1, 0.2)).norm() < 1e-9,
            "{cone:?}"
        );
        // REMOVE with an empty id: everything.
        let r = object("", "", CollisionObject::REMOVE, at(0.0, 0.0, 0.0));
        objs.apply(&mut w, &r, &mut quiet()).unwrap();
        assert!(w.obstacles.is_empty() && w.contacts.is_empty());
    }
}

#[cfg(test)]
mod probe_tests {
    use super::*;

    #[test]
    fn a_ball_on_link2_of_the_double_pendulum() {
        let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/double_pendulum.urdf");
        let mut w = super::tests::robot(urdf);
        let mut objs = CollisionObjects::default();
        let mut m = CollisionObject {
            id: "probe".into(),
            ..Default::default()
        };
        m.header.frame_id = "link2".into();
        // A 2 cm slab beside link2, 5 mm into its 2 cm skin, across two rings of samples.
        m.primitives.push(SolidPrimitive {
            r#type: SolidPrimitive::BOX,
            dimensions: vec![0.02, 0.2, 0.2],
            ..Default::default()
        });
        let mut p = msg::Pose::default();
        p.position.x = 0.025;
        p.position.z = -0.25;
        m.primitive_poses.push(p);
        objs.apply(&mut w, &m, &mut |_| {}).unwrap();
        let c = crate::ros::outputs::contacts(&w);
        assert!(!c.contacts.is_empty());
        assert!(c
            .contacts
            .iter()
            .all(|c| c.link == "link2" && c.other_body == "probe"));
        let fx: f64 = c.contacts.iter().map(|c| c.force.x).sum();
        assert!(fx < 0.0, "{fx}");
    }
}
