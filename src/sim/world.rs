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
use std::path::Path;

/// One coated robot of the scene.
pub struct Body {
    pub name: String,
    pub model: Model,
    pub state: State,
    pub inputs: Inputs,
    stepper: Stepper,
    free: FreeUpdate,
    aux: Scratch,
    /// Cylinders already deformed this step (by a contact or its propagation).
    locked: Vec<bool>,
    work: Vec<f64>,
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
    pub contacts: Vec<Contact>,
    pub warnings: Vec<String>,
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
            for (n, x) in &b.q0 {
                let k = qn.iter().position(|m| m == n).ok_or_else(|| {
                    serr(
                        "q0",
                        format!("unknown name '{n}'; valid: {}", qn.join(", ")),
                    )
                })?;
                state.q[k] = *x;
            }
            let mut inputs = Inputs::new(&model);
            for (n, x) in &b.v0 {
                let k = vn.iter().position(|m| m == n).ok_or_else(|| {
                    serr(
                        "v0",
                        format!("unknown name '{n}'; valid: {}", vn.join(", ")),
                    )
                })?;
                state.v[k] = *x;
            }
            for (n, x) in &b.torque {
                let k = vn.iter().position(|m| m == n).ok_or_else(|| {
                    serr(
                        "torque",
                        format!("unknown name '{n}'; valid: {}", vn.join(", ")),
                    )
                })?;
                inputs.tau[k] = *x;
            }
            inputs.f_ext = vec![Force::ZERO; model.bodies.len()];
            let n = model.flesh.cylinders;
            bodies.push(Body {
                name: b.name.clone(),
                stepper: Stepper::new(&model, Integrator::Rk4),
                free: FreeUpdate::new(&model.flesh),
                aux: Scratch::new(&model),
                locked: vec![false; n],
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
            contacts: Vec::new(),
            warnings,
        })
    }

    /// One iteration of the five steps.
    pub fn step(&mut self) {
        self.kinematics();
        self.free_update();
        self.flesh_vs_obstacles();
        self.respond_and_integrate();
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
                let reach = e.rest.iter().fold(0.0f64, |m, l| m.max(*l)) * 1.5;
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
                        e.propagate(i, new_len - len, lens, locked, &mut b.work);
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
            let axis_b = frame.placement.rot * e.axes[c.cylinder];
            let p_b = frame.placement.transform_point(&e.point(c.cylinder, l));
            let f_b = -axis_b * push;
            b.inputs.f_ext[body_idx] += Force::new(p_b.cross(&f_b), f_b);
            c.force = b.aux.pose_world[body_idx].rot * f_b;
        }
        let dt = self.dt;
        for b in &mut self.bodies {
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
