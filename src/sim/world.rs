//! A scene in motion: coated bodies and rigid obstacles advanced by the paper's five-step
//! iteration (§4.2), each step its own function:
//! 1. [`World::kinematics`]: link poses and velocities;
//! 2. [`World::free_update`]: every cylinder follows its exact free motion;
//! 3. [`World::flesh_vs_obstacles`]: a sample point whose spring enters an obstacle is put at the
//!    entry point, and the deformation propagates;
//! 4. flesh vs flesh: not yet (see the issue notes);
//! 5. [`World::respond_and_integrate`]: each compressed cylinder pushes with its spring and damper
//!    along its axis; the wrenches enter ABA with torques and gravity; integrate.

use super::scene::{SceneError, SceneFile};
use crate::collision::Obstacle;
use crate::dynamics::kinematics::{energy, forward_kinematics, momentum};
use crate::dynamics::spatial::{Force, Pose, Vec3};
use crate::dynamics::{Inputs, Integrator, Scratch, State, Stepper};
use crate::flesh::coating::{coat, CoatingFile};
use crate::flesh::FreeUpdate;
use crate::model::{load_urdf, BaseMode, LoadOptions, Model, PackagePaths};
use std::collections::BTreeMap;
use std::path::Path;

/// One coated robot of the scene.
pub struct Body {
    pub name: String,
    pub model: Model,
    pub state: State,
    pub inputs: Inputs,
    /// The commanded torques, and whether g(q) is added to them every step.
    pub torque: nalgebra::DVector<f64>,
    pub gravity_compensation: bool,
    pub self_collision: super::scene::SelfCollision,
    stepper: Stepper,
    free: FreeUpdate,
    aux: Scratch,
    /// Cylinders already deformed this step (by a contact or its propagation).
    locked: Vec<bool>,
    work: Vec<f64>,
    /// Envelope triangles of each element (topology, fixed), and this step's world points of
    /// every element (its samples, then its two end points: `offset + 2·element` onwards).
    envelope: Vec<Vec<[u32; 3]>>,
    points_w: Vec<Vec3>,
    /// Each cylinder's length at the end of the previous step. A contact propagates only what
    /// it changed since then: the free update's relaxation that the contact undoes every step
    /// is not propagated again (that would pump the neighbours a little more each step).
    prev_len: Vec<f64>,
    /// Per element, 1.5 × its longest spring: the radius of the box tested against obstacles.
    reach: Vec<f64>,
}

/// A sample point of one element that entered another element's envelope, this step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FleshContact {
    /// (body, element, cylinder) of the sample point P.
    pub p: (usize, usize, usize),
    /// (body, element) entered, and the cylinders of the facet's corners (None: an end point).
    pub q: (usize, usize),
    pub corners: [Option<usize>; 3],
}

/// A contact of one cylinder with an obstacle, this step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    pub body: usize,
    pub element: usize,
    pub cylinder: usize,
    pub obstacle: usize,
    /// World point (the sample point, held at the obstacle's surface) and the force the body
    /// receives there, N.
    pub point: Vec3,
    pub force: Vec3,
    /// How far the free sample point was inside the obstacle, m.
    pub depth: f64,
}

pub struct World {
    pub bodies: Vec<Body>,
    pub obstacles: Vec<Obstacle>,
    pub obstacle_names: Vec<String>,
    pub dt: f64,
    /// The scene's duration, s.
    pub duration: f64,
    pub contacts: Vec<Contact>,
    pub flesh_contacts: Vec<FleshContact>,
    pub warnings: Vec<String>,
}

/// The world pose of element `e`'s link (after step 1's kinematics).
fn link_pose(b: &Body, e: usize) -> Pose {
    let frame = &b.model.frames[b.model.flesh.elements[e].frame];
    match frame.body {
        Some(bi) => b.aux.pose_world[bi].compose(&frame.placement),
        None => frame.placement,
    }
}

/// An element's spring `i` in the world: anchor, unit axis, sample point, length, rest length,
/// stiffness, damping.
fn spring_world(b: &Body, e: usize, i: usize) -> (Vec3, Vec3, Vec3, f64, f64, f64, f64) {
    let el = &b.model.flesh.elements[e];
    let w = link_pose(b, e);
    let l = b.state.flesh.length[el.offset + i];
    (
        w.transform_point(&el.anchor),
        w.rot * el.axes[i],
        w.transform_point(&el.point(i, l)),
        l,
        el.rest[i],
        el.spring.stiffness,
        el.spring.damping,
    )
}

/// World velocity of the point `x` (world) carried by element `e`'s link (zero on the world).
fn point_velocity(b: &Body, e: usize, x: &Vec3) -> Vec3 {
    let frame = &b.model.frames[b.model.flesh.elements[e].frame];
    let Some(bi) = frame.body else {
        return Vec3::zeros();
    };
    let pose = b.aux.pose_world[bi];
    let vel = b.aux.vel[bi];
    let local = pose.rot.transpose() * (x - pose.trans);
    pose.rot * (vel.v + vel.w.cross(&local))
}

/// Spring `(body, element, cylinder)`, pressed against element `(body, element)` of another
/// link: its spring-and-damper push (contacts only push) on its own kernel, along its axis, and
/// the equal and opposite force on the other link at the sample point.
fn spring_push(bodies: &mut [Body], (b, e, i): (usize, usize, usize), (ob, oe): (usize, usize)) {
    let (anchor, axis, p_w, l, l0, k, c) = spring_world(&bodies[b], e, i);
    let rate = -(point_velocity(&bodies[b], e, &anchor) - point_velocity(&bodies[ob], oe, &p_w))
        .dot(&axis);
    let push = (-k * (l - l0) - c * rate).max(0.0);
    apply_force(&mut bodies[b], e, &p_w, &(-axis * push));
    apply_force(&mut bodies[ob], oe, &p_w, &(axis * push));
}

/// Add a world force at a world point to the external wrench of element `e`'s link (world
/// coordinates, about the world origin).
fn apply_force(b: &mut Body, e: usize, x: &Vec3, f: &Vec3) {
    let frame = &b.model.frames[b.model.flesh.elements[e].frame];
    let Some(bi) = frame.body else { return };
    b.inputs.f_ext_world[bi] += Force::new(x.cross(f), *f);
}

/// Totals over every body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Totals {
    pub energy: f64,
    /// World-frame linear and angular momentum about the origin.
    pub linear: Vec3,
    pub angular: Vec3,
}

impl World {
    /// Build a world from a scene file: load, place and coat every body, build obstacles.
    pub fn from_scene(path: &Path) -> Result<World, anyhow::Error> {
        let scene = SceneFile::read(path)?;
        let mut warnings = Vec::new();
        let mut bodies = Vec::new();
        for (i, b) in scene.bodies.iter().enumerate() {
            let key = |k: &str| format!("body[{i}] ('{}').{k}", b.name);
            let serr = |k: &str, msg: String| SceneError {
                file: path.display().to_string(),
                key: key(k),
                msg,
            };
            let opts = LoadOptions {
                base: if b.floating {
                    BaseMode::Floating
                } else {
                    BaseMode::Auto
                },
                package_paths: PackagePaths::new(&b.package_path),
            };
            let loaded = load_urdf(&b.urdf, &opts)?;
            warnings.extend(loaded.warnings);
            let mut model = loaded.model;
            model.gravity = Vec3::from(scene.gravity);
            let pose = Pose::from_xyz_rpy(b.position, b.rpy);
            if !model.floating_base() {
                model.place_root(&pose);
            }
            let file = b.coating.as_deref().map(CoatingFile::read).transpose()?;
            let coated = coat(&model, file.as_ref())?;
            warnings.extend(coated.warnings);
            model.flesh = coated.flesh;
            let mut state = State::new(&model);
            if model.floating_base() {
                let q = nalgebra::UnitQuaternion::from_euler_angles(b.rpy[0], b.rpy[1], b.rpy[2]);
                let c = q.into_inner();
                for (k, x) in [
                    b.position[0],
                    b.position[1],
                    b.position[2],
                    c.i,
                    c.j,
                    c.k,
                    c.w,
                ]
                .iter()
                .enumerate()
                {
                    state.q[k] = *x;
                }
            }
            let (qn, vn) = (model.q_names(), model.v_names());
            let mut inputs = Inputs::new(&model);
            let set = |key: &str,
                       values: &BTreeMap<String, f64>,
                       names: &[String],
                       target: &mut nalgebra::DVector<f64>| {
                for (n, x) in values {
                    let k = names.iter().position(|m| m == n).ok_or_else(|| {
                        serr(
                            key,
                            format!("unknown name '{n}'; valid: {}", names.join(", ")),
                        )
                    })?;
                    target[k] = *x;
                }
                Ok::<(), SceneError>(())
            };
            set("q0", &b.q0, &qn, &mut state.q)?;
            set("v0", &b.v0, &vn, &mut state.v)?;
            set("torque", &b.torque, &vn, &mut inputs.tau)?;
            inputs.f_ext = vec![Force::ZERO; model.bodies.len()];
            inputs.f_ext_world = vec![Force::ZERO; model.bodies.len()];
            let n = model.flesh.cylinders;
            bodies.push(Body {
                name: b.name.clone(),
                torque: inputs.tau.clone(),
                gravity_compensation: b.gravity_compensation,
                self_collision: b.self_collision,
                stepper: Stepper::new(&model, Integrator::Rk4),
                free: FreeUpdate::new(&model.flesh),
                aux: Scratch::new(&model),
                locked: vec![false; n],
                envelope: model
                    .flesh
                    .elements
                    .iter()
                    .map(|e| e.envelope_triangles())
                    .collect(),
                points_w: vec![Vec3::zeros(); n + 2 * model.flesh.elements.len()],
                prev_len: state.flesh.length.clone(),
                reach: model
                    .flesh
                    .elements
                    .iter()
                    .map(|e| 1.5 * e.rest.iter().fold(0.0f64, |m, l| m.max(*l)))
                    .collect(),
                work: vec![
                    0.0;
                    model
                        .flesh
                        .elements
                        .iter()
                        .map(|e| e.cylinders())
                        .max()
                        .unwrap_or(0)
                ],
                model,
                state,
                inputs,
            });
        }
        let mut obstacles = Vec::new();
        for (i, o) in scene.obstacles.iter().enumerate() {
            let shape = scene.obstacle_shape(i, path)?;
            let pose = Pose::from_xyz_rpy(o.position, o.rpy);
            obstacles.push(Obstacle::new(&shape, &pose).map_err(|e| SceneError {
                file: path.display().to_string(),
                key: format!("obstacle[{i}] ('{}')", o.name),
                msg: e,
            })?);
        }
        Ok(World {
            bodies,
            obstacle_names: scene.obstacles.iter().map(|o| o.name.clone()).collect(),
            obstacles,
            dt: scene.dt,
            duration: scene.duration,
            contacts: Vec::new(),
            flesh_contacts: Vec::new(),
            warnings,
        })
    }

    /// One iteration of the five steps.
    pub fn step(&mut self) {
        self.kinematics();
        self.free_update();
        self.flesh_vs_obstacles();
        self.flesh_vs_flesh();
        self.respond_and_integrate();
    }

    /// World position of every element's vertices (after the contacts so far).
    fn place_points(&mut self) {
        for b in &mut self.bodies {
            for ei in 0..b.model.flesh.elements.len() {
                let w = link_pose(b, ei);
                let e = &b.model.flesh.elements[ei];
                let base = e.offset + 2 * ei;
                for i in 0..e.cylinders() {
                    b.points_w[base + i] =
                        w.transform_point(&e.point(i, b.state.flesh.length[e.offset + i]));
                }
                b.points_w[base + e.cylinders()] = w.transform_point(&e.ends[0]);
                b.points_w[base + e.cylinders() + 1] = w.transform_point(&e.ends[1]);
            }
        }
    }

    /// Step 4: a sample point P of one element whose spring crosses another element's envelope
    /// (at I, in facet ABC) meets it by relative stiffness: with `k = kP / (kP + α kA + β kB + γ
    /// kC)`, P goes to `Mc = k P + (1 - k) I` and A, B, C move along their axes, in proportion
    /// to their compliance, until Mc lies in ABC; then both propagate. A spring deformed this
    /// step is not deformed again. Elements of one rigid body are not tested against each other.
    pub fn flesh_vs_flesh(&mut self) {
        self.flesh_contacts.clear();
        self.place_points();
        let nb = self.bodies.len();
        for b1 in 0..nb {
            for b2 in 0..nb {
                let (n1, n2) = (
                    self.bodies[b1].model.flesh.elements.len(),
                    self.bodies[b2].model.flesh.elements.len(),
                );
                for e1 in 0..n1 {
                    for e2 in 0..n2 {
                        if b1 == b2 {
                            let body = &self.bodies[b1];
                            let m = &body.model;
                            let (f1, f2) = (m.flesh.elements[e1].frame, m.flesh.elements[e2].frame);
                            let (k1, k2) = (m.frames[f1].body, m.frames[f2].body);
                            if e1 == e2 || k1 == k2 {
                                continue;
                            }
                            let adjacent = |a: Option<usize>, b: Option<usize>| match a {
                                Some(a) => m.bodies[a].parent == b,
                                None => false,
                            };
                            match body.self_collision {
                                super::scene::SelfCollision::None => continue,
                                super::scene::SelfCollision::NonAdjacent
                                    if adjacent(k1, k2) || adjacent(k2, k1) =>
                                {
                                    continue
                                }
                                _ => {}
                            }
                        }
                        self.element_pair(b1, e1, b2, e2);
                    }
                }
            }
        }
    }

    fn element_pair(&mut self, b1: usize, e1: usize, b2: usize, e2: usize) {
        // Broad phase: the boxes of the two elements' points.
        let (box1, box2) = {
            let (m1, m2) = (&self.bodies[b1], &self.bodies[b2]);
            let (el1, el2) = (&m1.model.flesh.elements[e1], &m2.model.flesh.elements[e2]);
            let r1 = el1.offset + 2 * e1..el1.offset + 2 * e1 + el1.cylinders() + 2;
            let r2 = el2.offset + 2 * e2..el2.offset + 2 * e2 + el2.cylinders() + 2;
            (
                crate::collision::Aabb::of_points(&m1.points_w[r1]),
                crate::collision::Aabb::of_points(&m2.points_w[r2]),
            )
        };
        if !box1.intersects(&box2) {
            return;
        }
        let n1 = self.bodies[b1].model.flesh.elements[e1].cylinders();
        for i in 0..n1 {
            // Gather what the test needs (copies: the two bodies may be the same).
            let (anchor, p, g1, k1, locked) = {
                let body = &self.bodies[b1];
                let el = &body.model.flesh.elements[e1];
                let w = link_pose(body, e1);
                (
                    w.transform_point(&el.anchor),
                    body.points_w[el.offset + 2 * e1 + i],
                    el.offset + i,
                    el.spring.stiffness,
                    body.locked[el.offset + i],
                )
            };
            if locked {
                continue;
            }
            // Narrow phase: the spring segment against the other envelope's facets, each first
            // against the segment's box (most springs point away from the other element).
            let seg = crate::collision::Aabb {
                min: anchor.inf(&p),
                max: anchor.sup(&p),
            };
            if !seg.intersects(&box2) {
                continue;
            }
            let (hit, n2c) = {
                let body = &self.bodies[b2];
                let el = &body.model.flesh.elements[e2];
                let base = el.offset + 2 * e2;
                let mut best: Option<(f64, [f64; 3], [u32; 3])> = None;
                for t in &body.envelope[e2] {
                    let [a, b, c] = t.map(|v| body.points_w[base + v as usize]);
                    let tmin = a.inf(&b).inf(&c);
                    let tmax = a.sup(&b).sup(&c);
                    if (0..3).any(|k| tmax[k] < seg.min[k] || tmin[k] > seg.max[k]) {
                        continue;
                    }
                    if let Some((f, w)) =
                        crate::collision::segment_triangle(&anchor, &p, &a, &b, &c)
                    {
                        if best.is_none_or(|(bf, _, _)| f < bf) {
                            best = Some((f, w, *t));
                        }
                    }
                }
                (best, el.cylinders())
            };
            let Some((f, bary, tri)) = hit else { continue };
            let k2 = self.bodies[b2].model.flesh.elements[e2].spring.stiffness;
            // End points are rigid: no compliance.
            let corners: [Option<usize>; 3] =
                tri.map(|v| ((v as usize) < n2c).then_some(v as usize));
            let denom = k1
                + (0..3)
                    .map(|j| {
                        if corners[j].is_some() {
                            bary[j] * k2
                        } else {
                            bary[j] * 1e12 * k2
                        }
                    })
                    .sum::<f64>();
            let k = k1 / denom;
            // P moves to Mc along its own spring.
            let len = self.bodies[b1].state.flesh.length[g1];
            let frac_mc = k * 1.0 + (1.0 - k) * f;
            let new_len = frac_mc * len;
            let mc = anchor + (p - anchor) * frac_mc;
            {
                let body = &mut self.bodies[b1];
                body.state.flesh.length[g1] = new_len;
                body.locked[g1] = true;
                let el = &body.model.flesh.elements[e1];
                let r = el.offset..el.offset + el.cylinders();
                let since = new_len - body.prev_len[g1];
                el.propagate(
                    i,
                    since,
                    &mut body.state.flesh.length[r.clone()],
                    &body.locked[r],
                    &mut body.work,
                );
            }
            // A, B, C move along their axes so that the facet passes through Mc.
            {
                let w = link_pose(&self.bodies[b2], e2);
                let body = &mut self.bodies[b2];
                let el = &body.model.flesh.elements[e2];
                let base = el.offset + 2 * e2;
                let [a, b, c] = tri.map(|v| body.points_w[base + v as usize]);
                let normal = (b - a)
                    .cross(&(c - a))
                    .try_normalize(1e-300)
                    .unwrap_or(Vec3::z());
                let i_pt = anchor + (p - anchor) * f;
                let need = normal.dot(&(mc - i_pt));
                let mut denom = 0.0;
                for j in 0..3 {
                    if let Some(cj) = corners[j] {
                        let u = w.rot * el.axes[cj];
                        denom += bary[j] * bary[j] * normal.dot(&u) / k2;
                    }
                }
                if denom.abs() > 1e-300 {
                    let s = need / denom;
                    for j in 0..3 {
                        if let Some(cj) = corners[j] {
                            let g = el.offset + cj;
                            if body.locked[g] {
                                continue;
                            }
                            let d = s * bary[j] / k2;
                            let old = body.state.flesh.length[g];
                            let new = (old + d).max(0.0);
                            body.state.flesh.length[g] = new;
                            body.locked[g] = true;
                            let r = el.offset..el.offset + el.cylinders();
                            let since = new - body.prev_len[g];
                            el.propagate(
                                cj,
                                since,
                                &mut body.state.flesh.length[r.clone()],
                                &body.locked[r],
                                &mut body.work,
                            );
                        }
                    }
                }
            }
            self.flesh_contacts.push(FleshContact {
                p: (b1, e1, i),
                q: (b2, e2),
                corners,
            });
        }
    }

    /// Step 1: poses and velocities of every link.
    pub fn kinematics(&mut self) {
        for b in &mut self.bodies {
            forward_kinematics(&b.model, &b.state.q, &b.state.v, &mut b.aux);
        }
    }

    /// Step 2: the free motion of every cylinder over the step.
    pub fn free_update(&mut self) {
        let dt = self.dt;
        for b in &mut self.bodies {
            b.prev_len.copy_from_slice(&b.state.flesh.length);
            b.free.advance(&b.model.flesh, &mut b.state.flesh, &[], dt);
            b.locked.fill(false);
        }
    }

    /// Step 3: springs that enter an obstacle put their sample point at the entry point (the
    /// obstacle is rigid), then the deformation propagates through the element's zone.
    pub fn flesh_vs_obstacles(&mut self) {
        self.contacts.clear();
        for (bi, b) in self.bodies.iter_mut().enumerate() {
            for (ei, e) in b.model.flesh.elements.iter().enumerate() {
                let frame = &b.model.frames[e.frame];
                let Some(body_idx) = frame.body else { continue };
                let link_world = b.aux.pose_world[body_idx].compose(&frame.placement);
                let anchor_w = link_world.transform_point(&e.anchor);
                let reach = b.reach[ei];
                let sphere_box = crate::collision::Aabb {
                    min: anchor_w - Vec3::repeat(reach),
                    max: anchor_w + Vec3::repeat(reach),
                };
                // Velocity of the anchor, body frame, for the spring's rate against the obstacle.
                let anchor_b = frame.placement.transform_point(&e.anchor);
                let vel = b.aux.vel[body_idx];
                let v_anchor_b = vel.v + vel.w.cross(&anchor_b);
                let range = e.offset..e.offset + e.cylinders();
                for (oi, o) in self.obstacles.iter().enumerate() {
                    if o.aabb.is_some_and(|bx| !bx.intersects(&sphere_box)) {
                        continue;
                    }
                    for i in 0..e.cylinders() {
                        let g = e.offset + i;
                        if b.locked[g] {
                            continue;
                        }
                        let len = b.state.flesh.length[g];
                        let p_w = link_world.transform_point(&e.point(i, len));
                        let Some(f) = o.segment_entry(&anchor_w, &p_w).filter(|f| *f < 1.0) else {
                            continue;
                        };
                        let new_len = f * len;
                        b.state.flesh.length[g] = new_len;
                        let axis_b = frame.placement.rot * e.axes[i];
                        // Held on a static surface, the spring shortens as fast as its anchor
                        // moves towards it.
                        b.state.flesh.rate[g] = -v_anchor_b.dot(&axis_b);
                        b.locked[g] = true;
                        let lens = &mut b.state.flesh.length[range.clone()];
                        let locked = &b.locked[range.clone()];
                        e.propagate(i, new_len - b.prev_len[g], lens, locked, &mut b.work);
                        self.contacts.push(Contact {
                            body: bi,
                            element: ei,
                            cylinder: i,
                            obstacle: oi,
                            point: link_world.transform_point(&e.point(i, new_len)),
                            force: Vec3::zeros(),
                            depth: len - new_len,
                        });
                    }
                }
            }
        }
    }

    /// Step 5: contact wrenches from the compressed cylinders, then ABA and integration.
    pub fn respond_and_integrate(&mut self) {
        for b in &mut self.bodies {
            b.inputs.f_ext.fill(Force::ZERO);
            b.inputs.f_ext_world.fill(Force::ZERO);
        }
        for c in &mut self.contacts {
            let b = &mut self.bodies[c.body];
            let e = &b.model.flesh.elements[c.element];
            let frame = &b.model.frames[e.frame];
            let Some(body_idx) = frame.body else { continue };
            let g = e.offset + c.cylinder;
            let (l, ld) = (b.state.flesh.length[g], b.state.flesh.rate[g]);
            // Outward push of the compressed spring and damper; contacts only push.
            let push =
                (-e.spring.stiffness * (l - e.rest[c.cylinder]) - e.spring.damping * ld).max(0.0);
            // Along the spring, which is fixed in the body: a body-frame force.
            let axis_b = frame.placement.rot * e.axes[c.cylinder];
            let p_b = frame.placement.transform_point(&e.point(c.cylinder, l));
            let f_b = -axis_b * push;
            b.inputs.f_ext[body_idx] += Force::new(p_b.cross(&f_b), f_b);
            c.force = b.aux.pose_world[body_idx].rot * f_b;
        }
        // Flesh against flesh: each compressed spring pushes along its axis on its own kernel,
        // and equally and oppositely on the other body at the same point.
        for fc in &self.flesh_contacts {
            let (b1, e1, i) = fc.p;
            let (b2, e2) = fc.q;
            spring_push(&mut self.bodies, (b1, e1, i), (b2, e2));
            for cj in fc.corners.iter().flatten() {
                spring_push(&mut self.bodies, (b2, e2, *cj), (b1, e1));
            }
        }
        let dt = self.dt;
        for b in &mut self.bodies {
            if b.gravity_compensation {
                crate::dynamics::rnea::gravity_torques(&b.model, &b.state.q, &mut b.aux);
                b.inputs.tau.copy_from(&b.torque);
                b.inputs.tau += &b.aux.tau;
            }
            b.stepper.step(&b.model, &mut b.state, &b.inputs, dt);
        }
    }

    /// Energy (skeleton kinetic + potential, plus the flesh's elastic energy) and momentum.
    pub fn totals(&mut self) -> Totals {
        let mut t = Totals {
            energy: 0.0,
            linear: Vec3::zeros(),
            angular: Vec3::zeros(),
        };
        for b in &mut self.bodies {
            forward_kinematics(&b.model, &b.state.q, &b.state.v, &mut b.aux);
            t.energy += energy(&b.model, &b.aux).mechanical();
            for e in &b.model.flesh.elements {
                for i in 0..e.cylinders() {
                    let x = b.state.flesh.length[e.offset + i] - e.rest[i];
                    t.energy += 0.5 * e.spring.stiffness * x * x;
                }
            }
            let h = momentum(&b.model, &b.aux);
            t.linear += h.f;
            t.angular += h.n;
        }
        t
    }
}
