//! A scene in motion: coated bodies and rigid obstacles advanced by the paper's five-step
//! iteration (§4.2), each step its own function:
//! 1. [`World::kinematics`]: link poses and velocities;
//! 2. [`World::free_update`]: every cylinder follows its exact free motion;
//! 3. [`World::flesh_vs_obstacles`]: a sample point whose spring enters an obstacle is put at the
//!    entry point, and the deformation propagates;
//! 4. [`World::flesh_vs_flesh`]: sample points inside another element's envelope meet it by
//!    relative stiffness;
//! 5. [`World::respond`] then [`World::integrate`]: each compressed cylinder pushes with its
//!    spring and damper along its axis; the wrenches enter ABA with torques, gravity and
//!    external forces; integrate.
//!
//! [`World::step`] runs 5 (integrate) then 1–4 and 5 (respond) at the new state, so that after
//! a step the contacts, forces and energy all belong to the state it reached; that is what the
//! adaptive step checks before it accepts a step (or goes back and halves it).

use super::impulse::Impulses;
use super::scene::{SceneError, SceneFile, SelfCollision};
use crate::collision::{Aabb, BroadPhase, Envelope, Obstacle, SegmentTree};
use crate::dynamics::kinematics::{self, energy, forward_kinematics, momentum};
use crate::dynamics::spatial::{Force, Pose, Vec3};
use crate::dynamics::{Inputs, Integrator, JointControl, Scratch, State, Stepper};
use crate::flesh::coating::{coat, CoatingFile};
use crate::flesh::element::Variant;
use crate::flesh::FreeUpdate;
use crate::model::{load_urdf, BaseMode, JointType, LoadOptions, Model, PackagePaths};
use std::collections::BTreeMap;
use std::path::Path;

/// Below this tangential speed Coulomb friction is scaled down smoothly (m/s), so that a
/// sticking contact does not chatter.
const FRICTION_SPEED: f64 = 0.01;
/// Calm steps before a halved step is doubled again.
const CALM_STEPS: u32 = 16;
/// A free element whose every cylinder is this close to rest (m, and m/s) sleeps: a nanometre
/// is far below anything the outputs show or the contacts feel (k × 1e-9 m).
const SLEEP_LENGTH: f64 = 1e-9;
const SLEEP_RATE: f64 = 1e-6;
/// Steps in a row with nothing near before a link's fine flesh gives way to its coarse one.
const COARSEN_STEPS: u32 = 50;

/// A force on a link over a time interval (world frame, at a link-frame point).
#[derive(Clone, Debug)]
pub struct TimedForce {
    pub frame: usize,
    pub force: Vec3,
    pub torque: Vec3,
    pub point: Vec3,
    pub start: f64,
    pub end: f64,
    /// Where the point was, and the link's orientation, at the last detection (if the force
    /// was on), and the same when the step began (for its work over the step).
    at_start: Option<(Vec3, Pose)>,
    at_step_start: Option<(Vec3, Pose)>,
}

/// Energy of one body: skeleton kinetic and potential, and the elastic energy of its springs
/// that are in contact. (A spring out of contact exerts no force on the skeleton: its free
/// oscillation is the closed-form damped cylinder, passive by construction, and not counted.)
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BodyEnergy {
    pub kinetic: f64,
    pub potential: f64,
    pub contact: f64,
    /// The joint-space hold's springs, ½ Σ kp (q − q_ref)².
    pub hold: f64,
}

impl BodyEnergy {
    /// Skeleton kinetic + gravity potential + the springs in contact.
    pub fn total(&self) -> f64 {
        self.kinetic + self.potential + self.contact
    }

    /// What the rollback rule checks: with gravity compensation gravity does no net work (it
    /// is cancelled), so its potential is left out; the hold's springs are in.
    fn checked(&self, gravity_compensation: bool) -> f64 {
        let potential = if gravity_compensation {
            0.0
        } else {
            self.potential
        };
        self.kinetic + potential + self.contact + self.hold
    }
}

/// What a rollback restores: a body as it was when the step began.
#[derive(Clone, Debug)]
struct Saved {
    state: State,
    prev_len: Vec<f64>,
    inputs: Inputs,
    energy: BodyEnergy,
    in_contact: bool,
    awake: Vec<bool>,
    touched: Vec<bool>,
    locked: Vec<bool>,
}

/// One coated robot of the scene.
pub struct Body {
    pub name: String,
    pub model: Model,
    pub state: State,
    pub inputs: Inputs,
    /// The commanded torques. Gravity compensation and the joint-space hold (the scene's
    /// `hold_stiffness`, about the initial `q`) are the stepper's `control`, evaluated at every
    /// integrator stage.
    pub torque: nalgebra::DVector<f64>,
    /// The joint torques acting at the current state: commanded + g(q) + hold (what
    /// `/joint_states` reports as effort).
    pub applied: nalgebra::DVector<f64>,
    pub self_collision: SelfCollision,
    pub friction: f64,
    pub joint_limits: bool,
    pub forces: Vec<TimedForce>,
    pub energy: BodyEnergy,
    /// Whether any of its elements touched something at the last detection.
    pub in_contact: bool,
    stepper: Stepper,
    free: FreeUpdate,
    aux: Scratch,
    impulses: Impulses,
    /// Cylinders already deformed this step (by a contact or its propagation); between
    /// detections, those the last detection deformed (in contact: they do not sleep).
    locked: Vec<bool>,
    work: Vec<f64>,
    /// Envelope triangles of each element (topology, fixed: `0..n` its sample points, `n`,
    /// `n + 1` its end points).
    envelope: Vec<Vec<[u32; 3]>>,
    /// Each element's rest envelope in its link frame with its BVH: the narrow phase finds
    /// the facet a spring crosses in O(log facets).
    rest_envelope: Vec<Envelope>,
    /// Each element's springs at rest (link frame) in a BVH, and the box of its rest envelope:
    /// the springs of one element that may cross another's envelope are found by box query.
    rest_springs: Vec<SegmentTree>,
    rest_box: Vec<Aabb>,
    /// Each cylinder's length at the end of the previous step. A contact propagates only what
    /// it changed since then: the free update's relaxation that the contact undoes every step
    /// is not propagated again (that would pump the neighbours a little more each step).
    prev_len: Vec<f64>,
    /// Per element, the link-frame box of its points up to 1.25 × rest length and its ends.
    local_box: Vec<Aabb>,
    /// Per element: how far from its link's origin its box reaches, and its shortest rest
    /// spring, m (for the per-step motion bound against tunnelling).
    reach: Vec<f64>,
    shortest: Vec<f64>,
    /// Per element, its link's world pose when the step began.
    start_pose: Vec<Pose>,
    /// Per element: its cylinders are updated (else asleep: at rest, untouched, skipped by
    /// the free update until a contact wakes it); and it had a contact at the last detection.
    awake: Vec<bool>,
    touched: Vec<bool>,
    /// Per element, this step: some of its cylinders sleep (exactly at rest, not in contact)
    /// and are skipped by the free update.
    resting: Vec<bool>,
    /// Per element: in use (one of each automatic-resolution pair is); and, for a fine
    /// element in use, how many steps in a row nothing was near it.
    active: Vec<bool>,
    far: Vec<u32>,
    saved: Saved,
}

/// A sample point of one element that entered another element's envelope, this step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FleshContact {
    /// (body, element, cylinder) of the sample point P.
    pub p: (usize, usize, usize),
    /// (body, element) entered.
    pub q: (usize, usize),
    /// World point where P was put (Mc), and the force body `p.0` receives there, N.
    pub point: Vec3,
    pub force: Vec3,
    /// How much of P's rest segment (anchor → rest point) lies inside the other element's rest
    /// envelope, m (`d`; from the first entry to P when P is inside, less any stretch outside),
    /// and how much of it P's own spring took (`x_p`, the rest went to A, B, C).
    pub depth: f64,
    pub x_p: f64,
    /// The facet's unit normal, turned towards P's body.
    pub normal: Vec3,
    /// How the overlap d grows as the other element moves (world; Σ n / |cos| over the
    /// facets the segment crosses, outward normals): the push on P's body is k d along it, the
    /// gradient of ½ k d². Just n / cos when the segment only enters.
    pub grad: Vec3,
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
    /// The obstacle's outward unit normal at the contact.
    pub normal: Vec3,
}

/// An obstacle's path: `position(t) = p0 + velocity·(clamp(t, t0, until) − t0) +
/// amplitude·sin(2π f t)`. A scene's scripted obstacles start at t0 = 0 and never stop; an
/// obstacle driven by `/collision_object` MOVEs glides from its last pose at the velocity
/// estimated from the last two, for as long as they were apart, then holds.
#[derive(Clone, Copy, Debug)]
pub struct ObstaclePath {
    pub pose0: Pose,
    pub velocity: Vec3,
    pub amplitude: Vec3,
    pub frequency: f64,
    pub friction: f64,
    pub t0: f64,
    pub until: f64,
}

impl ObstaclePath {
    /// Resting at `pose` for ever.
    pub fn fixed(pose: Pose, friction: f64) -> Self {
        ObstaclePath {
            pose0: pose,
            velocity: Vec3::zeros(),
            amplitude: Vec3::zeros(),
            frequency: 0.0,
            friction,
            t0: 0.0,
            until: f64::INFINITY,
        }
    }
    pub fn moves(&self) -> bool {
        self.velocity != Vec3::zeros() || (self.amplitude != Vec3::zeros() && self.frequency > 0.0)
    }
    pub fn pose(&self, t: f64) -> Pose {
        let w = 2.0 * std::f64::consts::PI * self.frequency;
        let glide = t.clamp(self.t0, self.until) - self.t0;
        Pose::new(
            self.pose0.rot,
            self.pose0.trans + self.velocity * glide + self.amplitude * (w * t).sin(),
        )
    }
    pub fn velocity(&self, t: f64) -> Vec3 {
        let w = 2.0 * std::f64::consts::PI * self.frequency;
        let v = if t >= self.t0 && t < self.until {
            self.velocity
        } else {
            Vec3::zeros()
        };
        v + self.amplitude * (w * (w * t).cos())
    }
}

/// Counters over a run.
#[derive(Clone, Copy, Debug, Default)]
pub struct Stats {
    pub steps: u64,
    pub rollbacks: u64,
    /// Steps accepted at `dt_min` although the energy still grew.
    pub forced: u64,
    pub dt_min: f64,
    pub dt_max: f64,
    pub max_penetration: f64,
    pub max_contacts: usize,
    /// Most flesh–flesh contacts at once (between bodies or the links of one).
    pub max_flesh_contacts: usize,
    /// Kernel–kernel impulses and joint-limit stops.
    pub kernel_impulses: u64,
    pub limit_stops: u64,
    /// Element updates done and skipped (asleep) by the free update.
    pub element_updates: u64,
    pub element_updates_asleep: u64,
    /// Cylinder updates done and skipped (asleep: in a sleeping element, or at rest and not
    /// in contact in an awake one).
    pub cylinder_updates: u64,
    pub cylinder_updates_asleep: u64,
    /// Automatic resolution: switches to the fine flesh and back.
    pub refinements: u64,
    pub coarsenings: u64,
}

impl Stats {
    /// The smallest and largest step taken; `nominal` for both before any step.
    pub fn dt_range(&self, nominal: f64) -> (f64, f64) {
        if self.steps > 0 {
            (self.dt_min, self.dt_max)
        } else {
            (nominal, nominal)
        }
    }
}

#[derive(Debug, thiserror::Error)]
#[error("body '{body}' diverged (NaN or infinity) at step {step}, t = {t} s, even at the smallest step {dt_min} s")]
pub struct Diverged {
    pub body: String,
    pub step: u64,
    pub t: f64,
    pub dt_min: f64,
}

pub struct World {
    pub bodies: Vec<Body>,
    pub obstacles: Vec<Obstacle>,
    pub obstacle_names: Vec<String>,
    pub paths: Vec<ObstaclePath>,
    /// Nominal step, smallest step, and the step the adaptive rule uses now, s.
    pub dt: f64,
    pub dt_min: f64,
    pub dt_now: f64,
    pub adaptive: bool,
    /// Level of detail: sleeping elements (see [`World::free_update`]). Off, every cylinder is
    /// updated every step.
    pub lod: bool,
    pub energy_tolerance: f64,
    pub kernel: f64,
    pub restitution: f64,
    /// Simulated time, s, and the scene's duration.
    pub t: f64,
    pub duration: f64,
    pub contacts: Vec<Contact>,
    pub flesh_contacts: Vec<FleshContact>,
    pub warnings: Vec<String>,
    pub stats: Stats,
    broad: BroadPhase,
    /// Broad-phase leaves: every element `(body, element)`, then every bounded obstacle.
    leaves: Vec<(usize, usize)>,
    /// Per leaf: its link is welded to the world (no joint moves it). Such an element and a
    /// fixed obstacle, or two such elements, can never change each other's motion: their pair
    /// is not tested.
    welded: Vec<bool>,
    boxes: Vec<Aabb>,
    /// Scratch for the narrow phase's candidate springs (reserved: no allocation per step).
    candidates: Vec<u32>,
    bounded: Vec<usize>,
    /// Power the moving obstacles put into the bodies at the last detection, W.
    obstacle_power: f64,
    saved_t: f64,
    saved_obstacle_power: f64,
    saved_contacts: Vec<Contact>,
    saved_flesh_contacts: Vec<FleshContact>,
    calm: u32,
}

/// The world pose of element `e`'s link (after step 1's kinematics).
fn link_pose(b: &Body, e: usize) -> Pose {
    frame_pose(b, b.model.flesh.elements[e].frame)
}

fn frame_pose(b: &Body, f: usize) -> Pose {
    b.frame_pose(f)
}

impl Body {
    /// Whether g(q) is added to the commanded torques (at every integrator stage).
    pub fn gravity_compensation(&self) -> bool {
        self.stepper.control.gravity_compensation
    }

    /// Gravity compensation and the joint-space hold.
    pub fn control(&self) -> &JointControl {
        &self.stepper.control
    }

    /// Element `from` gives way to `to` (the other resolution of its link), which takes its
    /// state.
    fn switch_resolution(&mut self, from: usize, to: usize) {
        let els = &self.model.flesh.elements;
        let (a, z) = (&els[from], &els[to]);
        let (ra, rz) = (
            a.offset..a.offset + a.cylinders(),
            z.offset..z.offset + z.cylinders(),
        );
        let fl = &mut self.state.flesh;
        // The two ranges do not overlap: split the arrays between them to borrow both (no
        // copy, no allocation).
        let cut = ra.start.max(rz.start);
        let (lo_len, hi_len) = fl.length.split_at_mut(cut);
        let (lo_rate, hi_rate) = fl.rate.split_at_mut(cut);
        let up = |r: &std::ops::Range<usize>| r.start - cut..r.end - cut;
        if ra.start < rz.start {
            let (sl, sr) = (&lo_len[ra.clone()], &lo_rate[ra.clone()]);
            z.resample_from(a, sl, sr, &mut hi_len[up(&rz)], &mut hi_rate[up(&rz)]);
        } else {
            let (sl, sr) = (&hi_len[up(&ra)], &hi_rate[up(&ra)]);
            z.resample_from(a, sl, sr, &mut lo_len[rz.clone()], &mut lo_rate[rz.clone()]);
        }
        fl.length[ra.clone()].copy_from_slice(&a.rest);
        fl.rate[ra.clone()].fill(0.0);
        self.prev_len[rz.clone()].copy_from_slice(&fl.length[rz]);
        self.prev_len[ra].copy_from_slice(&a.rest);
        self.active[from] = false;
        self.active[to] = true;
        self.awake[from] = false;
        self.awake[to] = true;
        self.touched[to] = self.touched[from];
        self.touched[from] = false;
        self.far[to] = 0;
    }

    /// How far any point of element `e` may have moved since the step began: its link
    /// origin's travel plus the rotation angle times the element's reach.
    fn travel(&self, e: usize) -> f64 {
        let (p0, p1) = (self.start_pose[e], link_pose(self, e));
        let turn = nalgebra::Rotation3::from_matrix_unchecked(p1.rot * p0.rot.transpose()).angle();
        (p1.trans - p0.trans).norm() + turn * self.reach[e]
    }

    /// Per element: whether it is in use (false for the unused one of an automatic-resolution
    /// pair).
    pub fn active(&self) -> &[bool] {
        &self.active
    }

    /// World pose of URDF frame `f` (a link) at the last detection: the state reached.
    pub fn frame_pose(&self, f: usize) -> Pose {
        let frame = &self.model.frames[f];
        match frame.body {
            Some(bi) => self.aux.pose_world[bi].compose(&frame.placement),
            None => frame.placement,
        }
    }
}

/// World velocity of the point `x` (world) carried by element `e`'s link (zero on the world).
fn point_velocity(b: &Body, e: usize, x: &Vec3) -> Vec3 {
    match b.model.frames[b.model.flesh.elements[e].frame].body {
        Some(bi) => kinematics::point_velocity(&b.aux.pose_world[bi], &b.aux.vel[bi], x),
        None => Vec3::zeros(),
    }
}

/// Coulomb friction opposing the tangential part (to `n`) of the sliding velocity `v_rel`,
/// for a normal push `push`.
fn friction_force(mu: f64, push: f64, n: &Vec3, v_rel: &Vec3) -> Vec3 {
    if mu == 0.0 || push == 0.0 {
        return Vec3::zeros();
    }
    let vt = v_rel - n * n.dot(v_rel);
    let s = vt.norm();
    -vt * (mu * push / (s * s + FRICTION_SPEED * FRICTION_SPEED).sqrt())
}

/// Add a world force at a world point to the external wrench of element `e`'s link (world
/// coordinates, about the world origin).
fn apply_force(b: &mut Body, e: usize, x: &Vec3, f: &Vec3) {
    let frame = &b.model.frames[b.model.flesh.elements[e].frame];
    let Some(bi) = frame.body else { return };
    b.inputs.f_ext_world[bi] += Force::new(x.cross(f), *f);
}

/// Springs meeting a surface at a grazing angle are taken as if at this cosine: the normal
/// stiffness of a spring at angle θ is k / cos²θ, which has no bound at grazing incidence.
const COS_MIN: f64 = 0.25;

/// The normal push of a spring of stiffness `k` and damping `c` compressed by `x` at angle
/// `cos` to the surface normal, approaching it at `approach` (m/s, normal): the gradient of its
/// elastic energy ½ k x² with respect to the normal distance (x = depth / cos), plus damping.
/// Only the normal part can be carried by a frictionless surface; friction adds the rest.
#[inline]
fn normal_push(k: f64, c: f64, x: f64, cos: f64, approach: f64) -> f64 {
    let cos = cos.max(COS_MIN);
    (k * x / cos + c * approach / (cos * cos)).max(0.0)
}

/// The torques for the next step: the commanded ones go to the stepper (which adds gravity
/// compensation and the hold at every stage); `applied` is their sum at the current state.
/// (Gravity compensation's RNEA reuses the scratch.)
fn joint_torques(b: &mut Body) {
    b.inputs.tau.copy_from(&b.torque);
    b.applied.copy_from(&b.torque);
    let control = &b.stepper.control;
    if control.gravity_compensation {
        crate::dynamics::rnea::gravity_torques(&b.model, &b.state.q, &mut b.aux);
        b.applied += &b.aux.tau;
    }
    control.add_hold(
        &b.model,
        b.state.q.as_slice(),
        b.state.v.as_slice(),
        &mut b.applied,
    );
}

/// `dst = src` for two states of one model, without allocating.
fn copy_state(dst: &mut State, src: &State) {
    dst.q.copy_from(&src.q);
    dst.v.copy_from(&src.v);
    dst.t = src.t;
    dst.flesh.length.copy_from_slice(&src.flesh.length);
    dst.flesh.rate.copy_from_slice(&src.flesh.rate);
}

fn copy_inputs(dst: &mut Inputs, src: &Inputs) {
    dst.tau.copy_from(&src.tau);
    dst.f_ext.copy_from_slice(&src.f_ext);
    dst.f_ext_world.copy_from_slice(&src.f_ext_world);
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
            // Held joints: 1-DOF joints only (a floating base is not held).
            let joint_names: Vec<String> = model
                .bodies
                .iter()
                .map(|j| {
                    if j.nv() == 1 {
                        j.joint.clone()
                    } else {
                        String::new()
                    }
                })
                .collect();
            let mut hold_kp = nalgebra::DVector::zeros(model.nv);
            let mut hold_kd = nalgebra::DVector::zeros(model.nv);
            for (key, map, gains) in [
                ("hold_stiffness", &b.hold_stiffness, &mut hold_kp),
                ("hold_damping", &b.hold_damping, &mut hold_kd),
            ] {
                for (n, x) in map {
                    let j = joint_names
                        .iter()
                        .position(|m| !m.is_empty() && m == n)
                        .ok_or_else(|| {
                            serr(
                                key,
                                format!(
                                    "no 1-DOF joint '{n}'; valid: {}",
                                    joint_names
                                        .iter()
                                        .filter(|m| !m.is_empty())
                                        .cloned()
                                        .collect::<Vec<_>>()
                                        .join(", ")
                                ),
                            )
                        })?;
                    gains[model.bodies[j].idx_v] = *x;
                }
            }
            // No hold: empty gains (the stepper then skips it).
            let held = !(b.hold_stiffness.is_empty() && b.hold_damping.is_empty());
            let control = JointControl {
                gravity_compensation: b.gravity_compensation,
                kp: if held { hold_kp } else { Default::default() },
                kd: if held { hold_kd } else { Default::default() },
                q_ref: if held {
                    state.q.clone()
                } else {
                    Default::default()
                },
            };
            let mut forces = Vec::new();
            for (k, f) in b.forces.iter().enumerate() {
                let frame = model
                    .frames
                    .iter()
                    .position(|fr| fr.name == f.link)
                    .ok_or_else(|| {
                        serr(
                            &format!("force[{k}].link"),
                            format!("no link '{}' in {}", f.link, b.urdf.display()),
                        )
                    })?;
                forces.push(TimedForce {
                    frame,
                    force: Vec3::from(f.force),
                    torque: Vec3::from(f.torque),
                    point: Vec3::from(f.point),
                    start: f.start,
                    end: f.end,
                    at_start: None,
                    at_step_start: None,
                });
            }
            inputs.f_ext = vec![Force::ZERO; model.bodies.len()];
            inputs.f_ext_world = vec![Force::ZERO; model.bodies.len()];
            let n = model.flesh.cylinders;
            let rest_envelope = model
                .flesh
                .elements
                .iter()
                .map(|e| {
                    e.rest_envelope().map_err(|m| SceneError {
                        file: path.display().to_string(),
                        key: format!("body[{i}] ('{}')", b.name),
                        msg: format!(
                            "link '{}': its flesh envelope is not a valid mesh: {m}",
                            e.link
                        ),
                    })
                })
                .collect::<Result<Vec<_>, _>>()?;
            let local_box: Vec<Aabb> = model
                .flesh
                .elements
                .iter()
                .map(|e| {
                    let mut pts: Vec<Vec3> = (0..e.cylinders())
                        .map(|i| e.point(i, 1.25 * e.rest[i]))
                        .collect();
                    pts.extend_from_slice(&e.ends);
                    pts.push(e.anchor);
                    Aabb::of_points(&pts)
                })
                .collect();
            let saved = Saved {
                state: state.clone(),
                prev_len: state.flesh.length.clone(),
                inputs: inputs.clone(),
                energy: BodyEnergy::default(),
                in_contact: false,
                awake: vec![true; model.flesh.elements.len()],
                touched: vec![false; model.flesh.elements.len()],
                locked: vec![false; state.flesh.length.len()],
            };
            bodies.push(Body {
                name: b.name.clone(),
                torque: inputs.tau.clone(),
                applied: inputs.tau.clone(),
                self_collision: b.self_collision,
                friction: b.friction,
                joint_limits: b.joint_limits,
                forces,
                energy: BodyEnergy::default(),
                in_contact: false,
                stepper: Stepper::with_control(
                    &model,
                    scene.integrator.parse::<Integrator>().unwrap_or_default(),
                    control,
                ),
                free: FreeUpdate::with_method(
                    &model.flesh,
                    scene.flesh_integrator.parse().unwrap_or_default(),
                ),
                aux: Scratch::new(&model),
                impulses: Impulses::new(&model),
                locked: vec![false; n],
                envelope: model
                    .flesh
                    .elements
                    .iter()
                    .map(|e| e.envelope_triangles())
                    .collect(),
                rest_envelope,
                rest_springs: model
                    .flesh
                    .elements
                    .iter()
                    .map(|e| {
                        SegmentTree::new(
                            (0..e.cylinders()).map(|i| (e.anchor, e.point(i, e.rest[i]))),
                        )
                    })
                    .collect(),
                rest_box: model
                    .flesh
                    .elements
                    .iter()
                    .map(|e| {
                        Aabb::of_points(
                            &(0..e.cylinders() as u32 + 2)
                                .map(|v| e.rest_vertex(v))
                                .collect::<Vec<_>>(),
                        )
                    })
                    .collect(),
                prev_len: state.flesh.length.clone(),
                reach: local_box
                    .iter()
                    .map(|b| b.min.abs().sup(&b.max.abs()).norm())
                    .collect(),
                shortest: model
                    .flesh
                    .elements
                    .iter()
                    .map(|e| e.rest.iter().copied().fold(f64::INFINITY, f64::min))
                    .collect(),
                start_pose: vec![Pose::IDENTITY; model.flesh.elements.len()],
                awake: model
                    .flesh
                    .elements
                    .iter()
                    .map(|e| !matches!(e.variant, Variant::Fine(_)))
                    .collect(),
                touched: vec![false; model.flesh.elements.len()],
                resting: vec![false; model.flesh.elements.len()],
                active: model
                    .flesh
                    .elements
                    .iter()
                    .map(|e| !matches!(e.variant, Variant::Fine(_)))
                    .collect(),
                far: vec![0; model.flesh.elements.len()],
                local_box,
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
                saved,
                model,
                state,
                inputs,
            });
        }
        let mut obstacles = Vec::new();
        let mut paths = Vec::new();
        for (i, o) in scene.obstacles.iter().enumerate() {
            let shape = scene.obstacle_shape(i, path)?;
            let pose = Pose::from_xyz_rpy(o.position, o.rpy);
            obstacles.push(Obstacle::new(&shape, &pose).map_err(|e| SceneError {
                file: path.display().to_string(),
                key: format!("obstacle[{i}] ('{}')", o.name),
                msg: e,
            })?);
            paths.push(ObstaclePath {
                velocity: Vec3::from(o.velocity),
                amplitude: Vec3::from(o.amplitude),
                frequency: o.frequency,
                ..ObstaclePath::fixed(pose, o.friction)
            });
        }
        let mut leaves: Vec<(usize, usize)> = Vec::new();
        let mut welded = Vec::new();
        for (bi, b) in bodies.iter().enumerate() {
            for (ei, e) in b.model.flesh.elements.iter().enumerate() {
                // Only elements that can touch something: not those the coating file says
                // never collide.
                if e.collides {
                    leaves.push((bi, ei));
                    welded.push(b.model.frames[e.frame].body.is_none());
                }
            }
        }
        let bounded: Vec<usize> = (0..obstacles.len())
            .filter(|&k| obstacles[k].aabb.is_some())
            .collect();
        let n_leaves = leaves.len() + bounded.len();
        let dt_min = scene.dt_min.unwrap_or(scene.dt / 1024.0);
        let springs: usize = bodies.iter().map(|b| b.model.flesh.cylinders).sum();
        let mut world = World {
            bodies,
            obstacle_names: scene.obstacles.iter().map(|o| o.name.clone()).collect(),
            obstacles,
            paths,
            dt: scene.dt,
            dt_min,
            dt_now: scene.dt,
            adaptive: scene.adaptive,
            lod: scene.level_of_detail,
            energy_tolerance: scene.energy_tolerance,
            kernel: scene.kernel,
            restitution: scene.restitution,
            t: 0.0,
            duration: scene.duration,
            // Room for one contact per spring, and one flesh contact per spring, from the start:
            // the lists then do not grow (allocate) inside the stepping loop when a collision
            // first brings that many.
            contacts: Vec::with_capacity(springs),
            flesh_contacts: Vec::with_capacity(springs),
            warnings,
            stats: Stats {
                dt_min: f64::INFINITY,
                ..Stats::default()
            },
            broad: BroadPhase::default(),
            leaves,
            welded,
            boxes: vec![
                Aabb {
                    min: Vec3::zeros(),
                    max: Vec3::zeros()
                };
                n_leaves
            ],
            candidates: Vec::with_capacity(springs),
            bounded,
            obstacle_power: 0.0,
            saved_t: 0.0,
            saved_obstacle_power: 0.0,
            saved_contacts: Vec::with_capacity(springs),
            saved_flesh_contacts: Vec::with_capacity(springs),
            calm: 0,
        };
        if !world.lod {
            world.set_level_of_detail(false);
        }
        // The contacts, forces and energy of the initial state.
        world.detect(0.0);
        world.stats.max_contacts = 0;
        world.stats.max_flesh_contacts = 0;
        world.stats.max_penetration = 0.0;
        Ok(world)
    }

    /// One accepted step (of `dt_now`, or less if the adaptive rule halves it).
    pub fn step(&mut self) -> Result<f64, Diverged> {
        self.step_at_most(f64::INFINITY)
    }

    /// One accepted step no longer than `max_dt` (to land on an output time).
    pub fn step_at_most(&mut self, max_dt: f64) -> Result<f64, Diverged> {
        if self.lod {
            self.refine();
        }
        self.save();
        let mut last_excess: Option<f64> = None;
        loop {
            // A `max_dt` that falls short of the step by rounding only (time landing on an
            // output time after sums of steps, or on an input's log time rounded to the ns)
            // takes the whole step: the steps then do not depend on where the caller lands, so
            // a replay repeats a run bit for bit.
            let dt = if max_dt >= self.dt_now - (1e-6 * self.dt_now).max(1e-9) {
                self.dt_now
            } else {
                max_dt
            };
            self.integrate(dt);
            self.t = self.saved_t + dt;
            self.move_obstacles();
            self.detect(dt);
            let bad = self.bodies.iter().position(|b| {
                !b.state
                    .q
                    .iter()
                    .chain(b.state.v.iter())
                    .chain(&b.state.flesh.length)
                    .all(|x| x.is_finite())
            });
            let excess = if bad.is_none() && self.adaptive {
                self.energy_excess(dt)
            } else {
                0.0
            };
            // A step that carried some element near something farther than half its flesh is
            // taken again at half size whatever the energy says: the contact test looks at where
            // the step ends, and a surface carried through a thin obstacle (or all the way
            // through the ground) leaves no contact to see.
            if bad.is_none()
                && self.adaptive
                && dt > self.dt_min * (1.0 + 1e-9)
                && self.may_tunnel()
            {
                self.restore();
                self.stats.rollbacks += 1;
                self.dt_now = (dt * 0.5).max(self.dt_min);
                self.calm = 0;
                continue;
            }
            let grew = excess > 0.0;
            // Halving cures what the step size causes (the excess then falls like a power of
            // dt); a growth that does not fall is a jump of the contact set, which no step
            // size removes: accept it rather than halve down to dt_min for nothing.
            let converging = last_excess.is_none_or(|e: f64| excess < 0.7 * e);
            last_excess = Some(excess);
            let can_halve = self.adaptive && dt > self.dt_min * (1.0 + 1e-9) && converging;
            if bad.is_none() && (!grew || !can_halve) {
                if grew {
                    self.stats.forced += 1;
                }
                self.accept(dt);
                return Ok(dt);
            }
            if let Some(bi) = bad {
                if !(self.adaptive && dt > self.dt_min * (1.0 + 1e-9)) {
                    return Err(Diverged {
                        body: self.bodies[bi].name.clone(),
                        step: self.stats.steps + 1,
                        t: self.t,
                        dt_min: self.dt_min,
                    });
                }
            }
            self.restore();
            self.stats.rollbacks += 1;
            self.dt_now = (dt * 0.5).max(self.dt_min);
            self.calm = 0;
        }
    }

    fn accept(&mut self, dt: f64) {
        let s = &mut self.stats;
        s.steps += 1;
        s.dt_min = s.dt_min.min(dt);
        s.dt_max = s.dt_max.max(dt);
        self.calm += 1;
        if self.calm >= CALM_STEPS && self.dt_now < self.dt {
            self.dt_now = (self.dt_now * 2.0).min(self.dt);
            self.calm = 0;
        }
    }

    /// By how much the energy of the bodies in contact (at either end of the step) grew beyond
    /// the work done on them (joint torques, external forces, moving obstacles) plus the
    /// tolerance (> 0: too much).
    fn energy_excess(&self, dt: f64) -> f64 {
        let (mut before, mut after, mut scale, mut work) = (0.0, 0.0, 1e-12, 0.0);
        let mut any = false;
        for b in &self.bodies {
            if !(b.in_contact || b.saved.in_contact) {
                continue;
            }
            any = true;
            let gc = b.stepper.control.gravity_compensation;
            before += b.saved.energy.checked(gc);
            after += b.energy.checked(gc);
            scale += b.saved.energy.kinetic
                + b.saved.energy.contact
                + b.energy.kinetic
                + b.energy.contact;
            // Commanded torques held over the step: their work is τ·Δq on every 1-DOF joint;
            // the hold's dampers take energy out.
            for j in &b.model.bodies {
                if j.joint_type != JointType::Floating {
                    work += b.saved.inputs.tau[j.idx_v]
                        * (b.state.q[j.idx_q] - b.saved.state.q[j.idx_q]);
                }
            }
            let (s0, s1) = (&b.saved.state, &b.state);
            work += b.stepper.control.damper_work(
                &b.model,
                s0.q.as_slice(),
                s0.v.as_slice(),
                s1.q.as_slice(),
                s1.v.as_slice(),
            );
            for f in &b.forces {
                if let Some((x0, pose0)) = f.at_step_start {
                    let pose1 = frame_pose(b, f.frame);
                    work += f.force.dot(&(pose1.transform_point(&f.point) - x0));
                    // The small rotation over the step, pose0 → pose1.
                    let dr = pose1.rot * pose0.rot.transpose();
                    let angle = nalgebra::Rotation3::from_matrix_unchecked(dr).scaled_axis();
                    work += f.torque.dot(&angle);
                }
            }
        }
        if !any {
            return 0.0;
        }
        work += 0.5 * (self.saved_obstacle_power + self.obstacle_power) * dt;
        let excess = after - before - work - self.energy_tolerance * scale;
        if excess > 0.0 && std::env::var_os("SOFT_SKIN_DEBUG").is_some() {
            eprintln!(
                "t={:.6} dt={dt:.3e} before={before:.9e} after={after:.9e} work={work:.3e} scale={scale:.3e} contacts={}",
                self.t,
                self.contacts.len() + self.flesh_contacts.len()
            );
        }
        excess
    }

    /// Automatic resolution, between steps: a link's coarse flesh gives way to its fine one
    /// when something comes near (its box, grown by ten steps of its last step's travel and
    /// 5 mm, meets an obstacle or another element that may touch it); the fine flesh gives way
    /// to the coarse after `COARSEN_STEPS` steps in a row with nothing near. The state is
    /// carried over ([`Element::resample_from`]) and the contacts found again at the new
    /// resolution, so that the next step's energy check starts from them.
    fn refine(&mut self) {
        let mut switched = false;
        for k in 0..self.leaves.len() {
            let (bi, ei) = self.leaves[k];
            let b = &self.bodies[bi];
            let variant = b.model.flesh.elements[ei].variant;
            if variant == Variant::Only || !b.active[ei] {
                continue;
            }
            let near = self.near(k);
            let b = &mut self.bodies[bi];
            match variant {
                Variant::Coarse(f) if near => {
                    b.switch_resolution(ei, f);
                    self.stats.refinements += 1;
                    switched = true;
                }
                Variant::Fine(c) => {
                    b.far[ei] = if near { 0 } else { b.far[ei] + 1 };
                    if b.far[ei] >= COARSEN_STEPS {
                        b.switch_resolution(ei, c);
                        self.stats.coarsenings += 1;
                        switched = true;
                    }
                }
                _ => {}
            }
        }
        if switched {
            self.detect(0.0);
        }
    }

    /// Whether anything may reach leaf `k` soon (see [`Self::refine`]).
    fn near(&self, k: usize) -> bool {
        let (bi, ei) = self.leaves[k];
        let b = &self.bodies[bi];
        let margin = 10.0 * b.travel(ei) + 5e-3;
        let grown = Aabb {
            min: self.boxes[k].min.add_scalar(-margin),
            max: self.boxes[k].max.add_scalar(margin),
        };
        let fixed_pair = |o: usize| self.lod && self.welded[k] && !self.paths[o].moves();
        let obstacle = self.obstacles.iter().enumerate().any(|(o, ob)| {
            !fixed_pair(o)
                && match ob.aabb {
                    Some(bx) => bx.intersects(&grown),
                    None => !ob.box_clear_of_plane(&grown),
                }
        });
        obstacle
            || (0..self.leaves.len()).any(|j| {
                j != k
                    && self.boxes[j].intersects(&grown)
                    && !(self.welded[k] && self.welded[j])
                    && self.may_touch(self.leaves[k], self.leaves[j])
            })
    }

    /// Turns the level of detail on or off between steps. Off: every link with an automatic
    /// resolution uses its fine flesh, nothing sleeps, every pair is tested.
    pub fn set_level_of_detail(&mut self, on: bool) {
        self.lod = on;
        if !on {
            for b in &mut self.bodies {
                for ei in 0..b.model.flesh.elements.len() {
                    if let Variant::Coarse(f) = b.model.flesh.elements[ei].variant {
                        if b.active[ei] {
                            b.switch_resolution(ei, f);
                        }
                    }
                }
            }
        }
        self.detect(0.0);
    }

    /// Whether an element moved, over the step just taken, by more than half its thinnest
    /// flesh (rest length above the kernel) while near an obstacle or another body: its
    /// box, grown by that motion, meets one. The motion bound: the link origin's travel plus
    /// the rotation angle times the element's reach.
    fn may_tunnel(&self) -> bool {
        let n = self.leaves.len();
        for (k, &(bi, ei)) in self.leaves.iter().enumerate() {
            let b = &self.bodies[bi];
            if !b.active[ei] {
                continue;
            }
            let travel = b.travel(ei);
            let flesh = b.shortest[ei] * (1.0 - self.kernel);
            if !(travel > 0.5 * flesh) {
                continue;
            }
            let grown = Aabb {
                min: self.boxes[k].min.add_scalar(-travel),
                max: self.boxes[k].max.add_scalar(travel),
            };
            let near_obstacle = self.obstacles.iter().any(|ob| match ob.aabb {
                Some(bx) => bx.intersects(&grown),
                None => !ob.box_clear_of_plane(&grown),
            });
            let near_body =
                (0..n).any(|j| self.leaves[j].0 != bi && self.boxes[j].intersects(&grown));
            if near_obstacle || near_body {
                return true;
            }
        }
        false
    }

    fn save(&mut self) {
        for b in &mut self.bodies {
            let s = &mut b.saved;
            copy_state(&mut s.state, &b.state);
            s.prev_len.copy_from_slice(&b.prev_len);
            copy_inputs(&mut s.inputs, &b.inputs);
            s.energy = b.energy;
            s.in_contact = b.in_contact;
            s.awake.copy_from_slice(&b.awake);
            s.touched.copy_from_slice(&b.touched);
            s.locked.copy_from_slice(&b.locked);
            for f in &mut b.forces {
                f.at_step_start = f.at_start;
            }
            for e in 0..b.start_pose.len() {
                b.start_pose[e] = link_pose(b, e);
            }
        }
        self.saved_t = self.t;
        self.saved_obstacle_power = self.obstacle_power;
        self.saved_contacts.clone_from(&self.contacts);
        self.saved_flesh_contacts.clone_from(&self.flesh_contacts);
    }

    /// Back to the step's start. (Link poses and obstacle poses are not restored: the retry
    /// integrates, moves the obstacles and runs the kinematics before anything reads them.)
    fn restore(&mut self) {
        for b in &mut self.bodies {
            let s = &b.saved;
            copy_state(&mut b.state, &s.state);
            b.prev_len.copy_from_slice(&s.prev_len);
            copy_inputs(&mut b.inputs, &s.inputs);
            b.energy = s.energy;
            b.in_contact = s.in_contact;
            b.awake.copy_from_slice(&s.awake);
            b.touched.copy_from_slice(&s.touched);
            b.locked.copy_from_slice(&s.locked);
        }
        self.t = self.saved_t;
        self.obstacle_power = self.saved_obstacle_power;
        self.contacts.clone_from(&self.saved_contacts);
        self.flesh_contacts.clone_from(&self.saved_flesh_contacts);
    }

    /// A new obstacle at rest at `pose` (between steps; then [`Self::obstacles_changed`]).
    pub fn add_obstacle(&mut self, name: &str, obstacle: Obstacle, pose: &Pose, friction: f64) {
        self.obstacles.push(obstacle);
        self.obstacle_names.push(name.to_string());
        self.paths.push(ObstaclePath::fixed(*pose, friction));
    }

    /// Removes the obstacles `remove` says (indices of the others shift down, in order).
    pub fn remove_obstacles(&mut self, remove: &[bool]) {
        let mut k = 0;
        self.obstacles.retain(|_| {
            k += 1;
            !remove[k - 1]
        });
        k = 0;
        self.obstacle_names.retain(|_| {
            k += 1;
            !remove[k - 1]
        });
        k = 0;
        self.paths.retain(|_| {
            k += 1;
            !remove[k - 1]
        });
    }

    /// After obstacles were added, removed or moved between steps: the broad phase's leaves
    /// again, and the contacts, forces and energies at the current state, so that the next
    /// step's energy check starts from what the change made (it is work done from outside).
    pub fn obstacles_changed(&mut self) {
        self.bounded = (0..self.obstacles.len())
            .filter(|&k| self.obstacles[k].aabb.is_some())
            .collect();
        let n = self.leaves.len() + self.bounded.len();
        self.boxes.resize(
            n,
            Aabb {
                min: Vec3::zeros(),
                max: Vec3::zeros(),
            },
        );
        self.move_obstacles();
        self.detect(0.0);
    }

    pub fn move_obstacles(&mut self) {
        for (o, p) in self.obstacles.iter_mut().zip(&self.paths) {
            if p.moves() {
                o.set_pose(&p.pose(self.t));
            }
        }
    }

    /// Stages 1–4 and the response at the current state: kinematics, the free update over the
    /// step just taken (`dt`; 0 for the initial state), contacts, kernel impulses, contact
    /// forces and energies.
    pub fn detect(&mut self, dt: f64) {
        self.kinematics();
        self.free_update(dt);
        self.broad_phase();
        self.flesh_vs_obstacles();
        self.flesh_vs_flesh();
        self.wake_touched();
        self.kernel_impulses();
        self.respond();
        let n = self.contacts.len() + self.flesh_contacts.len();
        self.stats.max_contacts = self.stats.max_contacts.max(n);
        self.stats.max_flesh_contacts =
            self.stats.max_flesh_contacts.max(self.flesh_contacts.len());
        for c in &self.contacts {
            self.stats.max_penetration = self.stats.max_penetration.max(c.depth);
        }
        for c in &self.flesh_contacts {
            self.stats.max_penetration = self.stats.max_penetration.max(c.depth);
        }
    }

    /// Step 1: poses and velocities of every link.
    pub fn kinematics(&mut self) {
        for b in &mut self.bodies {
            forward_kinematics(&b.model, &b.state.q, &b.state.v, &mut b.aux);
        }
    }

    /// Step 2: the free motion of every cylinder over the step. With the level of detail on,
    /// a cylinder not in contact at the last detection that is within `SLEEP_LENGTH` of rest
    /// (rate within `SLEEP_RATE`) is put at rest exactly and sleeps: skipped here (at rest
    /// with no force it would stay exactly there) until a contact or its propagation moves it.
    /// An element with no contact and all its cylinders asleep is skipped whole.
    pub fn free_update(&mut self, dt: f64) {
        let lod = self.lod;
        for b in &mut self.bodies {
            if !lod {
                b.awake.copy_from_slice(&b.active);
            }
            let mut cylinders = 0;
            for (k, e) in b.model.flesh.elements.iter().enumerate() {
                let r = e.offset..e.offset + e.cylinders();
                b.resting[k] = false;
                if b.active[k] {
                    cylinders += e.cylinders() as u64;
                }
                if lod && b.awake[k] {
                    let len = &mut b.state.flesh.length[r.clone()];
                    let rate = &mut b.state.flesh.rate[r.clone()];
                    let locked = &b.locked[r.clone()];
                    let mut still = 0;
                    for (((l, v), l0), in_contact) in
                        len.iter_mut().zip(rate.iter_mut()).zip(&e.rest).zip(locked)
                    {
                        if !in_contact && (*l - l0).abs() < SLEEP_LENGTH && v.abs() < SLEEP_RATE {
                            *l = *l0;
                            *v = 0.0;
                            still += 1;
                        }
                    }
                    if still == e.cylinders() && !b.touched[k] {
                        b.awake[k] = false;
                    } else {
                        b.resting[k] = still > 0;
                    }
                }
                if b.awake[k] {
                    b.prev_len[r.clone()].copy_from_slice(&b.state.flesh.length[r]);
                } else {
                    b.prev_len[r].copy_from_slice(&e.rest);
                }
            }
            if dt > 0.0 {
                let n = b.active.iter().filter(|a| **a).count() as u64;
                let awake = b.awake.iter().filter(|a| **a).count() as u64;
                self.stats.element_updates += awake;
                self.stats.element_updates_asleep += n - awake;
                let updated = b.free.advance_some(
                    &b.model.flesh,
                    &mut b.state.flesh,
                    &[],
                    dt,
                    &b.awake,
                    &b.resting,
                );
                self.stats.cylinder_updates += updated;
                self.stats.cylinder_updates_asleep += cylinders.saturating_sub(updated);
            }
            b.locked.fill(false);
            b.touched.fill(false);
            b.in_contact = false;
        }
    }

    /// Elements with a contact this detection wake (and are marked touched).
    pub fn wake_touched(&mut self) {
        for c in &self.contacts {
            let b = &mut self.bodies[c.body];
            b.awake[c.element] = true;
            b.touched[c.element] = true;
        }
        for c in &self.flesh_contacts {
            for (bi, ei) in [(c.p.0, c.p.1), c.q] {
                self.bodies[bi].awake[ei] = true;
                self.bodies[bi].touched[ei] = true;
            }
        }
    }

    /// The world box of every element and bounded obstacle, and the pairs that overlap.
    pub fn broad_phase(&mut self) {
        for (k, &(bi, ei)) in self.leaves.iter().enumerate() {
            let b = &self.bodies[bi];
            if !b.active[ei] {
                // An unused resolution: an empty box, which meets nothing.
                self.boxes[k] = Aabb {
                    min: Vec3::repeat(f64::INFINITY),
                    max: Vec3::repeat(f64::NEG_INFINITY),
                };
                continue;
            }
            let w = link_pose(b, ei);
            let lb = &b.local_box[ei];
            self.boxes[k] = lb.transformed(&w);
        }
        let n = self.leaves.len();
        for (j, &o) in self.bounded.iter().enumerate() {
            self.boxes[n + j] = self.obstacles[o].aabb.expect("bounded obstacle");
        }
        self.broad.find_pairs(&self.boxes);
    }

    /// Step 3: springs that enter an obstacle put their sample point at the entry point (the
    /// obstacle is rigid), then the deformation propagates through the element's zone. The
    /// spring segment is tested at its rest length.
    pub fn flesh_vs_obstacles(&mut self) {
        self.contacts.clear();
        self.obstacle_power = 0.0;
        let n = self.leaves.len();
        // Bounded obstacles from the broad phase, then half-spaces against every element.
        for k in 0..self.broad.pairs.len() {
            let (a, b) = self.broad.pairs[k];
            let (a, b) = (a as usize, b as usize);
            if a < n && b >= n {
                let (bi, ei) = self.leaves[a];
                let o = self.bounded[b - n];
                if !(self.lod && self.welded[a] && !self.paths[o].moves()) {
                    self.element_obstacle(bi, ei, o);
                }
            }
        }
        for o in 0..self.obstacles.len() {
            if self.obstacles[o].aabb.is_none() {
                let fixed = self.lod && !self.paths[o].moves();
                for k in 0..n {
                    let (bi, ei) = self.leaves[k];
                    if !self.bodies[bi].active[ei]
                        || (fixed && self.welded[k])
                        || self.obstacles[o].box_clear_of_plane(&self.boxes[k])
                    {
                        continue;
                    }
                    let (bi, ei) = self.leaves[k];
                    self.element_obstacle(bi, ei, o);
                }
            }
        }
    }

    fn element_obstacle(&mut self, bi: usize, ei: usize, oi: usize) {
        let mut candidates = std::mem::take(&mut self.candidates);
        self.element_obstacle_with(bi, ei, oi, &mut candidates);
        self.candidates = candidates;
    }

    fn element_obstacle_with(
        &mut self,
        bi: usize,
        ei: usize,
        oi: usize,
        candidates: &mut Vec<u32>,
    ) {
        let b = &mut self.bodies[bi];
        let e = &b.model.flesh.elements[ei];
        let frame = &b.model.frames[e.frame];
        let Some(body_idx) = frame.body else { return };
        let link_world = b.aux.pose_world[body_idx].compose(&frame.placement);
        let anchor_w = link_world.transform_point(&e.anchor);
        let o = &self.obstacles[oi];
        let path = &self.paths[oi];
        let v_obs = path.velocity(self.t);
        // Velocity of the anchor against the obstacle, body frame, for the spring's rate.
        let anchor_b = frame.placement.transform_point(&e.anchor);
        let vel = b.aux.vel[body_idx];
        let rot_w = b.aux.pose_world[body_idx].rot;
        let v_anchor_b = vel.v + vel.w.cross(&anchor_b) - rot_w.transpose() * v_obs;
        let range = e.offset..e.offset + e.cylinders();
        // A bounded obstacle: only the springs whose rest boxes meet its box (a query of the
        // element's spring tree in its link frame); a half-space: all of them.
        match o.aabb {
            Some(bx) => {
                b.rest_springs[ei].overlapping(&bx.transformed(&link_world.inverse()), candidates)
            }
            None => {
                candidates.clear();
                candidates.extend(0..e.cylinders() as u32);
            }
        }
        for &i in candidates.iter() {
            let i = i as usize;
            let g = e.offset + i;
            // Tested at its rest length, like flesh against flesh: the contact's elastic energy
            // then starts from zero as the surface reaches the rest skin, whatever the free
            // oscillation has done to the spring (a retracted spring tested where it was
            // snapped onto the surface with energy from nowhere: measured, 0.05 J at once).
            let len = e.rest[i];
            let p_w = link_world.transform_point(&e.point(i, len));
            if let Some(bx) = o.aabb {
                let seg = Aabb {
                    min: anchor_w.inf(&p_w),
                    max: anchor_w.sup(&p_w),
                };
                if !seg.intersects(&bx) {
                    continue;
                }
            }
            let Some((f, normal)) = o
                .segment_entry_normal(&anchor_w, &p_w)
                .filter(|(f, _)| *f < 1.0)
            else {
                continue;
            };
            let new_len = f * len;
            b.in_contact = true;
            // The shape: a spring deformed this step (by another obstacle) is not deformed
            // again. The force below comes from each contact's own depth either way.
            if !b.locked[g] {
                b.state.flesh.length[g] = new_len;
                let axis_b = frame.placement.rot * e.axes[i];
                // Held on the obstacle's surface, the spring shortens as fast as its anchor
                // moves towards it.
                b.state.flesh.rate[g] = -v_anchor_b.dot(&axis_b);
                b.locked[g] = true;
                let lens = &mut b.state.flesh.length[range.clone()];
                let locked = &b.locked[range.clone()];
                e.propagate(i, new_len - b.prev_len[g], lens, locked, &mut b.work);
            }
            self.contacts.push(Contact {
                body: bi,
                element: ei,
                cylinder: i,
                obstacle: oi,
                point: link_world.transform_point(&e.point(i, new_len)),
                force: Vec3::zeros(),
                depth: (len - new_len).max(0.0),
                normal,
            });
        }
    }

    /// Whether two elements may touch (elements of one rigid body never; links joined by a
    /// joint as the body's `self_collision` says).
    fn may_touch(&self, (b1, e1): (usize, usize), (b2, e2): (usize, usize)) -> bool {
        if b1 != b2 {
            return true;
        }
        let body = &self.bodies[b1];
        let m = &body.model;
        let (f1, f2) = (m.flesh.elements[e1].frame, m.flesh.elements[e2].frame);
        let (k1, k2) = (m.frames[f1].body, m.frames[f2].body);
        if e1 == e2 || k1 == k2 {
            return false;
        }
        let adjacent = |a: Option<usize>, b: Option<usize>| match a {
            Some(a) => m.bodies[a].parent == b,
            None => false,
        };
        match body.self_collision {
            SelfCollision::None => false,
            SelfCollision::NonAdjacent => !(adjacent(k1, k2) || adjacent(k2, k1)),
            SelfCollision::All => true,
        }
    }

    /// Step 4: a sample point P of one element whose spring crosses another element's envelope
    /// (at I, in facet ABC) meets it by relative stiffness: with `k = kP / (kP + α kA + β kB + γ
    /// kC)`, P goes to `Mc = k P + (1 - k) I` and A, B, C move along their axes, in proportion
    /// to their compliance, until Mc lies in ABC; then both propagate. A spring deformed this
    /// step is not deformed again.
    ///
    /// The test is made between rest shapes (P at its rest length, the other envelope at rest),
    /// so that the contact force is a function of where the two links are. Testing against the
    /// deformed envelopes fed each step's compression back into the next one and gained energy
    /// (+46 % over one collision of two blocks, not shrinking with the step; measured).
    ///
    /// Passive by construction, up to the integration error: the overlap `d` is the length of
    /// P's segment inside the other envelope (continuous as the links move), P's share of it is
    /// the same over the whole envelope, and the push is the gradient of ½ k d² (see
    /// [`FleshContact::grad`]). Measured on a pile of three damped blocks with the adaptive
    /// step off: every one-step rise below 1e-4 relative, 3.9e-4 J in all over the run (it was
    /// 1.6e-2 and 1.3 J with the adaptive step on, before these three changes).
    pub fn flesh_vs_flesh(&mut self) {
        self.flesh_contacts.clear();
        let n = self.leaves.len();
        for k in 0..self.broad.pairs.len() {
            let (a, b) = self.broad.pairs[k];
            let (a, b) = (a as usize, b as usize);
            if b >= n {
                continue;
            }
            let (la, lb) = (self.leaves[a], self.leaves[b]);
            if (self.lod && self.welded[a] && self.welded[b]) || !self.may_touch(la, lb) {
                continue;
            }
            self.element_pair(la.0, la.1, lb.0, lb.1);
            self.element_pair(lb.0, lb.1, la.0, la.1);
        }
    }

    fn element_pair(&mut self, b1: usize, e1: usize, b2: usize, e2: usize) {
        let (w1, w2) = (
            link_pose(&self.bodies[b1], e1),
            link_pose(&self.bodies[b2], e2),
        );
        // e1's link frame → e2's, where e2's rest envelope is fixed.
        let to_2 = w2.inverse().compose(&w1);
        // Only P's springs that may reach e2's rest envelope: a box query in e1's link frame.
        let mut candidates = std::mem::take(&mut self.candidates);
        {
            let in_1 = self.bodies[b2].rest_box[e2].transformed(&to_2.inverse());
            self.bodies[b1].rest_springs[e1].overlapping(&in_1, &mut candidates);
        }
        for &i in &candidates {
            let i = i as usize;
            // Gather what the test needs (copies: the two bodies may be the same).
            let (anchor_l, p_l, g1, k1, locked, rest) = {
                let el = &self.bodies[b1].model.flesh.elements[e1];
                (
                    el.anchor,
                    el.point(i, el.rest[i]),
                    el.offset + i,
                    el.spring.stiffness,
                    self.bodies[b1].locked[el.offset + i],
                    el.rest[i],
                )
            };
            // Narrow phase in e2's frame: the segment's box against the envelope's (tight
            // there: most candidates stop here), then the envelope's BVH gives the first facet
            // crossed and Möller–Trumbore its fraction and barycentrics.
            let (a_2, p_2) = (to_2.transform_point(&anchor_l), to_2.transform_point(&p_l));
            let (hit, n2c) = {
                let body = &self.bodies[b2];
                let el = &body.model.flesh.elements[e2];
                let seg = Aabb {
                    min: a_2.inf(&p_2),
                    max: a_2.sup(&p_2),
                };
                if !seg.intersects(&body.rest_box[e2]) {
                    continue;
                }
                let env = &body.rest_envelope[e2];
                let crossing = |from: f64| {
                    let start = a_2 + (p_2 - a_2) * from;
                    env.first_crossed_triangle(&start, &p_2).and_then(|t| {
                        let tri = body.envelope[e2][t as usize];
                        let [a, b, c] = tri.map(|v| el.rest_vertex(v));
                        crate::collision::segment_triangle(&a_2, &p_2, &a, &b, &c)
                            .map(|(f, w)| (f, w, tri))
                    })
                };
                // The overlap is the length of segment inside the envelope: from the entry to
                // P, less the stretches outside when the segment leaves and comes back (through
                // a chamfered corner, past a thin part). Continuous as the shapes move: a corner
                // reaching the segment starts a contact at 0, not at its distance to P (which
                // made contacts start centimetres deep: +1.6e-2 of a pile's energy in one step).
                // Each crossing's outward unit normal over |cos| (e2's frame): their sum is how
                // fast the inside length grows as e2 moves (the gradient the push follows).
                let slope = |tri: [u32; 3]| {
                    let [a, b, c] = tri.map(|v| el.rest_vertex(v));
                    let n = (b - a).cross(&(c - a)).try_normalize(1e-300)?;
                    let d = (p_2 - a_2).try_normalize(1e-300)?;
                    Some(n / n.dot(&d).abs().max(COS_MIN))
                };
                let hit = crossing(0.0).map(|(f, w, tri)| {
                    let mut inside = 1.0 - f;
                    let mut grad = slope(tri).unwrap_or_else(Vec3::zeros);
                    let mut at = f;
                    // Out and in again, a few times at most (the envelopes are near convex).
                    for _ in 0..3 {
                        let Some((out, _, t_out)) = crossing(at + 1e-9).filter(|h| h.0 > at) else {
                            break;
                        };
                        grad += slope(t_out).unwrap_or_else(Vec3::zeros);
                        match crossing(out + 1e-9).filter(|h| h.0 > out) {
                            Some((back, _, t_back)) => {
                                inside -= back - out;
                                grad += slope(t_back).unwrap_or_else(Vec3::zeros);
                                at = back;
                            }
                            None => {
                                inside -= 1.0 - out;
                                break;
                            }
                        }
                    }
                    (1.0 - inside.max(0.0), w, tri, w2.rot * grad)
                });
                (hit, el.cylinders())
            };
            let (anchor, p) = (w1.transform_point(&anchor_l), w1.transform_point(&p_l));
            let Some((f, bary, tri, grad)) = hit else {
                continue;
            };
            let k2 = self.bodies[b2].model.flesh.elements[e2].spring.stiffness;
            // The end points (which have no spring) count as compliant as the facet's other
            // corners for the split: the split is then the same over the whole envelope. With
            // rigid end points it jumped when a segment moved from a side facet to an end fan
            // (P's share of the overlap from ½ to all of it: +0.14 J in one step of a pile of
            // blocks, measured). They are still not moved.
            let corners: [Option<usize>; 3] =
                tri.map(|v| ((v as usize) < n2c).then_some(v as usize));
            let denom = k1 + (0..3).map(|j| bary[j] * k2).sum::<f64>();
            let k = k1 / denom;
            // P moves to Mc along its own spring.
            let frac_mc = k + (1.0 - k) * f;
            let new_len = frac_mc * rest;
            let mc = anchor + (p - anchor) * frac_mc;
            // Held against the other surface, each spring's end moves with that surface: the
            // cylinder's own speed is absorbed (an inelastic contact of its mass).
            let axis_p = (p - anchor) / rest.max(1e-300);
            let rate_p = (point_velocity(&self.bodies[b2], e2, &mc)
                - point_velocity(&self.bodies[b1], e1, &anchor))
            .dot(&axis_p);
            // The shapes follow the paper's rule (a spring deformed this step is not deformed
            // again); the force comes from this contact's geometry either way, so that it is a
            // function of where the links are, not of the order contacts were found in.
            if !locked {
                let body = &mut self.bodies[b1];
                body.state.flesh.length[g1] = new_len;
                body.state.flesh.rate[g1] = rate_p;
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
            // The facet's unit normal, turned towards P's body (its sign does not matter to
            // the corners' move below: `need` and `denom` both change sign with it).
            let normal = {
                let el = &self.bodies[b2].model.flesh.elements[e2];
                let [a, b, c] = tri.map(|v| w2.transform_point(&el.rest_vertex(v)));
                let n = (b - a)
                    .cross(&(c - a))
                    .try_normalize(1e-300)
                    .unwrap_or(-axis_p);
                if n.dot(&axis_p) > 0.0 {
                    -n
                } else {
                    n
                }
            };
            // A, B, C move along their axes so that the facet passes through Mc.
            {
                let w = link_pose(&self.bodies[b2], e2);
                let mut rates = [0.0; 3];
                for j in 0..3 {
                    if let Some(cj) = corners[j] {
                        let el = &self.bodies[b2].model.flesh.elements[e2];
                        let a_w = w.transform_point(&el.anchor);
                        rates[j] = (point_velocity(&self.bodies[b1], e1, &mc)
                            - point_velocity(&self.bodies[b2], e2, &a_w))
                        .dot(&(w.rot * el.axes[cj]));
                    }
                }
                let body = &mut self.bodies[b2];
                let el = &body.model.flesh.elements[e2];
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
                            let new = (el.rest[cj] + d).max(0.0);
                            body.state.flesh.length[g] = new;
                            body.state.flesh.rate[g] = rates[j];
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
            self.bodies[b1].in_contact = true;
            self.bodies[b2].in_contact = true;
            self.flesh_contacts.push(FleshContact {
                p: (b1, e1, i),
                q: (b2, e2),
                point: mc,
                force: Vec3::zeros(),
                depth: (1.0 - f) * rest,
                x_p: rest - new_len,
                normal,
                grad,
            });
        }
        self.candidates = candidates;
    }

    /// Kernels that meet: where a contact has crushed a spring to the rigid kernel (`kernel` ×
    /// its rest length), an impulse through the articulated bodies stops the kernels'
    /// approach (restitution `restitution`), so that nothing tunnels. At most one per element
    /// and step: the deepest.
    pub fn kernel_impulses(&mut self) {
        let kf = self.kernel;
        if kf <= 0.0 {
            return;
        }
        // Obstacles.
        let mut k = 0;
        while k < self.contacts.len() {
            let c = self.contacts[k];
            // The deepest crushed contact of this element (contacts come grouped by element).
            let mut best: Option<(f64, usize)> = None;
            let rot = link_pose(&self.bodies[c.body], c.element).rot;
            let mut j = k;
            while j < self.contacts.len()
                && self.contacts[j].body == c.body
                && self.contacts[j].element == c.element
                && self.contacts[j].obstacle == c.obstacle
            {
                let cj = self.contacts[j];
                let b = &self.bodies[cj.body];
                let e = &b.model.flesh.elements[cj.element];
                let l = b.state.flesh.length[e.offset + cj.cylinder];
                // How far the kernel point went into the obstacle, along its normal (a
                // spring crushed at a slant has its kernel point less deep).
                let axis = rot * e.axes[cj.cylinder];
                let crush = (kf * e.rest[cj.cylinder] - l) * (-axis.dot(&cj.normal)).max(0.0);
                if crush > 0.0 && best.is_none_or(|(d, _)| crush > d) {
                    best = Some((crush, j));
                }
                j += 1;
            }
            if let Some((_, jj)) = best {
                let cj = self.contacts[jj];
                let v_obs = self.paths[cj.obstacle].velocity(self.t);
                let b = &mut self.bodies[cj.body];
                let e = &b.model.flesh.elements[cj.element];
                let w = link_pose(b, cj.element);
                let kp = w.transform_point(&e.point(cj.cylinder, kf * e.rest[cj.cylinder]));
                let frame = b.model.frames[e.frame].body;
                // The kernel meets the obstacle's surface: the impulse is along its normal
                // (along the spring, a slanted spring's impulse left most of the approach:
                // measured, a block at 20 m/s crushed through its kernel into the ground).
                let approach = -(point_velocity(b, cj.element, &kp) - v_obs).dot(&cj.normal);
                if let (Some(bi), true) = (frame, approach > 0.0) {
                    let e_rest = self.restitution;
                    let (model, state, imp) = (&b.model, &mut b.state, &mut b.impulses);
                    let (dv, delta) = imp.point_response(model, &state.q, bi, &kp, &cj.normal);
                    if delta > 0.0 {
                        let j = (1.0 + e_rest) * approach / delta;
                        state.v.axpy(j, dv, 1.0);
                        forward_kinematics(&b.model, &b.state.q, &b.state.v, &mut b.aux);
                        self.stats.kernel_impulses += 1;
                    }
                }
            }
            k = j;
        }
        // Flesh against flesh: P's spring crushed to its kernel.
        for k in 0..self.flesh_contacts.len() {
            let fc = self.flesh_contacts[k];
            let (b1, e1, i) = fc.p;
            let (b2, e2) = fc.q;
            let (kp, axis, crushed) = {
                let b = &self.bodies[b1];
                let e = &b.model.flesh.elements[e1];
                let w = link_pose(b, e1);
                let l = b.state.flesh.length[e.offset + i];
                (
                    w.transform_point(&e.point(i, kf * e.rest[i])),
                    w.rot * e.axes[i],
                    l < kf * e.rest[i],
                )
            };
            if !crushed {
                continue;
            }
            let approach = (point_velocity(&self.bodies[b1], e1, &kp)
                - point_velocity(&self.bodies[b2], e2, &kp))
            .dot(&axis);
            if approach <= 0.0 {
                continue;
            }
            let (Some(k1), Some(k2)) = (
                self.bodies[b1].model.frames[self.bodies[b1].model.flesh.elements[e1].frame].body,
                self.bodies[b2].model.frames[self.bodies[b2].model.flesh.elements[e2].frame].body,
            ) else {
                continue;
            };
            if b1 == b2 {
                // One body: both sides through the same articulated body.
                let b = &mut self.bodies[b1];
                let (dv, delta) = b
                    .impulses
                    .pair_response(&b.model, &b.state.q, k1, k2, &kp, &axis);
                if delta > 0.0 {
                    let j = (1.0 + self.restitution) * approach / delta;
                    b.state.v.axpy(j, dv, 1.0);
                    forward_kinematics(&b.model, &b.state.q, &b.state.v, &mut b.aux);
                    self.stats.kernel_impulses += 1;
                }
                continue;
            }
            let d1 = {
                let b = &mut self.bodies[b1];
                b.impulses
                    .point_response(&b.model, &b.state.q, k1, &kp, &(-axis))
                    .1
            };
            let d2 = {
                let b = &mut self.bodies[b2];
                b.impulses
                    .point_response(&b.model, &b.state.q, k2, &kp, &axis)
                    .1
            };
            // Each side's share of how much a unit impulse cuts the approach speed.
            let delta = d1 + d2;
            if delta > 0.0 {
                let j = (1.0 + self.restitution) * approach / delta;
                for bi in [b1, b2] {
                    let b = &mut self.bodies[bi];
                    let dv = b.impulses.last_response();
                    b.state.v.axpy(j, dv, 1.0);
                    forward_kinematics(&b.model, &b.state.q, &b.state.v, &mut b.aux);
                }
                self.stats.kernel_impulses += 1;
            }
        }
    }

    /// Step 5, first half: contact wrenches from the compressed cylinders, gravity
    /// compensation, external forces; and each body's energy.
    pub fn respond(&mut self) {
        for b in &mut self.bodies {
            b.inputs.f_ext.fill(Force::ZERO);
            b.inputs.f_ext_world.fill(Force::ZERO);
            b.energy.contact = 0.0;
        }
        for c in &mut self.contacts {
            let b = &mut self.bodies[c.body];
            let e = &b.model.flesh.elements[c.element];
            let Some(bi) = b.model.frames[e.frame].body else {
                continue;
            };
            let x = c.depth;
            b.energy.contact += 0.5 * e.spring.stiffness * x * x;
            let axis = link_pose(b, c.element).rot * e.axes[c.cylinder];
            let path = &self.paths[c.obstacle];
            let v_obs = path.velocity(self.t);
            let v_rel = point_velocity(b, c.element, &c.point) - v_obs;
            let push = normal_push(
                e.spring.stiffness,
                e.spring.damping,
                x,
                -axis.dot(&c.normal),
                -v_rel.dot(&c.normal),
            );
            let mu = b.friction.max(path.friction);
            let f = c.normal * push + friction_force(mu, push, &c.normal, &v_rel);
            b.inputs.f_ext_world[bi] += Force::new(c.point.cross(&f), f);
            c.force = f;
            self.obstacle_power += f.dot(&v_obs);
        }
        // Flesh against flesh: one push per contact along the facet's normal, from P's spring
        // (in series with A, B, C's: the same force), equal and opposite on the other body.
        for k in 0..self.flesh_contacts.len() {
            let fc = self.flesh_contacts[k];
            let (b1, e1, _) = fc.p;
            let (b2, e2) = fc.q;
            let (kp, cp) = {
                let e = &self.bodies[b1].model.flesh.elements[e1];
                (e.spring.stiffness, e.spring.damping)
            };
            let v_rel = point_velocity(&self.bodies[b1], e1, &fc.point)
                - point_velocity(&self.bodies[b2], e2, &fc.point);
            // P's spring carries a share x_p / d of the overlap: the pair's stiffness is
            // k_P x_p / d, and its damping in the same proportion.
            let share = if fc.depth > 0.0 {
                fc.x_p / fc.depth
            } else {
                0.0
            };
            // The gradient of ½ k_s d² for both links' motion, plus damping of d's rate.
            let g = fc.grad;
            let s = (kp * share * fc.depth - cp * share * v_rel.dot(&g)).max(0.0);
            let (push, n) = match g.try_normalize(1e-300) {
                Some(n) => (s * g.norm(), n),
                None => (0.0, fc.normal),
            };
            let mu = self.bodies[b1].friction.max(self.bodies[b2].friction);
            let f = n * push + friction_force(mu, push, &n, &v_rel);
            apply_force(&mut self.bodies[b1], e1, &fc.point, &f);
            apply_force(&mut self.bodies[b2], e2, &fc.point, &(-f));
            self.flesh_contacts[k].force = f;
            // ½ k_s d², split between the two bodies as the overlap is.
            let u = 0.5 * kp * fc.x_p * fc.depth;
            self.bodies[b1].energy.contact += u * share;
            self.bodies[b2].energy.contact += u * (1.0 - share);
        }
        let t = self.t;
        for b in &mut self.bodies {
            // The energy first: gravity compensation's RNEA below reuses the scratch (at zero
            // velocity). Measured before this order was fixed: with gravity compensation the
            // energy check saw no kinetic energy and rolled the Panda back 85 000 times in 2 s.
            let en = energy(&b.model, &b.aux);
            b.energy.kinetic = en.kinetic;
            b.energy.potential = en.potential;
            b.energy.hold = b
                .stepper
                .control
                .hold_energy(&b.model, b.state.q.as_slice());
            joint_torques(b);
            for k in 0..b.forces.len() {
                let f = &b.forces[k];
                if !(t >= f.start && t < f.end) {
                    b.forces[k].at_start = None;
                    continue;
                }
                let pose = frame_pose(b, f.frame);
                let x = pose.transform_point(&f.point);
                let (force, torque, frame) = (f.force, f.torque, f.frame);
                b.forces[k].at_start = Some((x, pose));
                if let Some(bi) = b.model.frames[frame].body {
                    b.inputs.f_ext_world[bi] += Force::new(x.cross(&force) + torque, force);
                }
            }
        }
    }

    /// Recompute the joint torques to apply from now on (after `torque` changed: a command
    /// arrived), without waiting for the next detection.
    /// New gravity for every body, m/s² (between steps): the energies and torques (gravity
    /// compensation) again at the current state, so that the energy check starts from them.
    pub fn set_gravity(&mut self, g: Vec3) {
        for b in &mut self.bodies {
            b.model.gravity = g;
        }
        self.detect(0.0);
        self.refresh_torques();
    }

    /// A new nominal step, s (between steps); the smallest step keeps its ratio to it.
    pub fn set_dt(&mut self, dt: f64) {
        self.dt_min *= dt / self.dt;
        self.dt = dt;
        self.dt_now = dt;
    }

    pub fn refresh_torques(&mut self) {
        for b in &mut self.bodies {
            joint_torques(b);
        }
    }

    /// Step 5, second half: ABA with the wrenches and commanded torques held over the step
    /// (gravity compensation and the hold at every stage); integrate;
    /// stop joints at their limits.
    pub fn integrate(&mut self, dt: f64) {
        let e = self.restitution;
        for b in &mut self.bodies {
            b.stepper.step(&b.model, &mut b.state, &b.inputs, dt);
            if b.joint_limits {
                self.stats.limit_stops += b.impulses.joint_limits(&b.model, &mut b.state, e);
            }
        }
    }

    /// Energy (skeleton kinetic + potential, plus the elastic energy of the springs in
    /// contact) and momentum, at the current state (as the last detection left it: after
    /// `from_scene` and after every step).
    pub fn totals(&self) -> Totals {
        let mut t = Totals {
            energy: 0.0,
            linear: Vec3::zeros(),
            angular: Vec3::zeros(),
        };
        for b in &self.bodies {
            t.energy += b.energy.total();
            let h = momentum(&b.model, &b.aux);
            t.linear += h.f;
            t.angular += h.n;
        }
        t
    }
}
