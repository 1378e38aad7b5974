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

mod build;
mod control;
mod flesh_flesh;
mod flesh_push;
mod helper;
mod kernel;
mod lod;
mod narrow;
mod obstacles;
mod onset;
mod respond;
mod rollback;
mod stepping;
mod sticking;
mod timers;

pub use obstacles::{ObstacleEntry, ObstaclePath};
use rollback::*;
pub use timers::{thread_cpu_ns, Stage, Timers};

use super::impulse::{Impulses, WorldMomentum};
use super::scene::{BodySpec, SceneError, SceneFile, SelfCollision};
use crate::collision::{Aabb, BroadPhase, Envelope, Obstacle, SegmentTree};
use crate::dynamics::kinematics::{energy, forward_kinematics, momentum};
use crate::dynamics::spatial::{Force, Pose, Vec3};
use crate::dynamics::{Inputs, Integrator, JointControl, Scratch, State, Stepper};
use crate::flesh::coating::{coat, CoatingFile};
use crate::flesh::element::Variant;
use crate::flesh::FreeUpdate;
use crate::model::{load_urdf, BaseMode, JointType, LoadOptions, Model, PackagePaths};
pub(crate) use build::CoatCache;
pub use build::{BodySettings, BuildError};
use std::collections::BTreeMap;
use std::path::Path;

/// Accepted steps after a rollback before the step may grow again: one, Hairer's rule (no
/// growth on the step right after a rejection, which would be taken again where the growth
/// jumps). Four held the step down long after a landing's jump had passed: over
/// example-robot-data's 36 drops 84 020 accepted steps and 6 046 rollbacks, G1 at 1.57× the
/// nominal count; with one 79 989 and 8 689 (fewer tries in all), every robot within 1.45×;
/// with none 78 511 and 13 718 (issue 15, docs/benchmarks.md).
const HOLD_AFTER_ROLLBACK: u32 = 1;
/// The step doubles after one whose energy growth was below this share of what is allowed:
/// the growth falls as dt² (measured: 1.6e-4 J at 125 µs, 3.9e-5 J at 62.5 µs, a quadruped's
/// feet on the ground), so a doubled step is expected within it.
const GROW_BELOW: f64 = 0.25;
/// And quadruples after one below this share (in practice one whose energy fell: damping took
/// out more than the step's error put in), so that the step comes back from a contact's onset
/// in half the steps (with it and `SLOPE_COS_MIN` at 1e-4, example-robot-data's 36 drops took
/// 88 852 steps instead of 94 711, 32 instead of 29 of them within 1.5× nominal: issue 15,
/// docs/benchmarks.md).
const GROW_FOUR_BELOW: f64 = GROW_BELOW / 64.0;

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

/// One coated robot of the scene (the model's rigid bodies are `model::Body`).
pub struct Robot {
    pub name: String,
    pub model: Model,
    /// The state, inputs, energies and flags of the step (what a rollback restores).
    pub now: BodyState,
    /// The commanded torques. Gravity compensation and the joint-space hold (the scene's
    /// `hold_stiffness`, about the initial `q`) are the stepper's `control`, evaluated at every
    /// integrator stage.
    pub torque: nalgebra::DVector<f64>,
    /// The joint torques acting at the current state: commanded + g(q) + hold (what
    /// `/joint_states` reports as effort).
    pub applied: nalgebra::DVector<f64>,
    pub self_collision: SelfCollision,
    /// Per element, the Coulomb friction of its flesh: its coating file's, else the scene
    /// body's `friction` and `static_friction`.
    element_friction: Vec<sticking::Coefficients>,
    pub joint_limits: bool,
    pub forces: Vec<TimedForce>,
    stepper: Stepper,
    free: FreeUpdate,
    scratch: BodyScratch,
    /// Fixed contact geometry of each element (link frame).
    shape: BodyShape,
    /// Per element: in use (one of each automatic-resolution pair is); and, for a fine
    /// element in use, how many steps in a row nothing was near it.
    active: Vec<bool>,
    far: Vec<u32>,
    /// `now` as it was when the step began.
    saved: BodyState,
}

/// A body's scratch space: what a step computes and uses within itself, never read across
/// steps or restored by a rollback (sized once, at build).
struct BodyScratch {
    /// Forward kinematics, RNEA and energies of the current state.
    kinematics: Scratch,
    impulses: Impulses,
    /// One element's worth of cylinders, for the contact propagation.
    propagate: Vec<f64>,
    /// Per element, its link's world pose when the step began.
    start_pose: Vec<Pose>,
    /// A floating body's momentum when the step began (`None`: fixed base, or a body-frame
    /// wrench on it).
    momentum_at_start: Option<WorldMomentum>,
    /// A configuration and a tangent (the kernels' position corrections).
    q_lift: nalgebra::DVector<f64>,
    dq_lift: nalgebra::DVector<f64>,
    /// Per element, this step: some of its cylinders sleep (exactly at rest, not in contact)
    /// and are skipped by the free update.
    resting: Vec<bool>,
    /// Per rigid body (link), this detection: the sum of its flesh contacts' damping times
    /// mobility (1/s), for the damping bound.
    damping_load: Vec<f64>,
    /// Per rigid body, this detection: it as a free rigid body (for the damping bound).
    free_links: Vec<respond::FreeLink>,
    /// Per rigid body, at the last kinematics: its angular velocity and the velocity of the
    /// point of it at the world origin, in the world frame (the spatial velocity about the
    /// origin: a point's velocity is then one cross product, and a pair's relative one too;
    /// it was a tenth of a pile of bricks' step, three rotations a call).
    twist_world: Vec<(Vec3, Vec3)>,
    /// Per rigid body, this detection: the onset impulses of the contacts that began within
    /// the step (world wrench impulses about the origin).
    onset: Vec<Force>,
    /// This detection: the body's onset impulses' fractions of their stopping ones, summed.
    onset_budget: f64,
}

/// Everything of a body that a step changes and a rollback restores (`now.clone_from(&saved)`,
/// allocation-free).
#[derive(Debug)]
pub struct BodyState {
    pub state: State,
    pub inputs: Inputs,
    pub energy: BodyEnergy,
    /// Whether any of its elements touched something at the last detection.
    pub in_contact: bool,
    /// Each cylinder's length at the end of the previous step. A contact propagates only what
    /// it changed since then: the free update's relaxation that the contact undoes every step
    /// is not propagated again (that would pump the neighbours a little more each step).
    pub(super) prev_len: Vec<f64>,
    /// Per element: its cylinders are updated (else asleep: at rest, untouched, skipped by
    /// the free update until a contact wakes it); and it had a contact at the last detection.
    pub(super) awake: Vec<bool>,
    pub(super) touched: Vec<bool>,
    /// Cylinders already deformed this step (by a contact or its propagation); between
    /// detections, those the last detection deformed (in contact: they do not sleep).
    pub(super) locked: Vec<bool>,
    /// Per cylinder, its stick points on an obstacle and on another link's flesh (empty in a
    /// world without friction), and the detection they were set at. Only those of the last
    /// detection's contacts are live, and only they are saved and restored.
    pub(super) stick_obstacle: Vec<sticking::Stick>,
    pub(super) stick_flesh: Vec<sticking::Stick>,
    pub(super) stick_epoch: u32,
}

impl Clone for BodyState {
    fn clone(&self) -> Self {
        BodyState {
            state: self.state.clone(),
            inputs: self.inputs.clone(),
            energy: self.energy,
            in_contact: self.in_contact,
            prev_len: self.prev_len.clone(),
            awake: self.awake.clone(),
            touched: self.touched.clone(),
            locked: self.locked.clone(),
            stick_obstacle: self.stick_obstacle.clone(),
            stick_flesh: self.stick_flesh.clone(),
            stick_epoch: self.stick_epoch,
        }
    }

    /// Into the same model's state: copies only, no allocation (the rollback's restore).
    fn clone_from(&mut self, src: &Self) {
        copy_state(&mut self.state, &src.state);
        copy_inputs(&mut self.inputs, &src.inputs);
        self.energy = src.energy;
        self.in_contact = src.in_contact;
        self.prev_len.copy_from_slice(&src.prev_len);
        self.awake.copy_from_slice(&src.awake);
        self.touched.copy_from_slice(&src.touched);
        self.locked.copy_from_slice(&src.locked);
        // Only the stick points of the contacts are copied, by `World::save` and `restore`:
        // whole, they were an eighth of bowling's CPU (memmove, perf).
        self.stick_epoch = src.stick_epoch;
    }
}

impl BodyState {
    /// Its stick points against obstacles (`true`) or against flesh.
    pub(super) fn sticks(&mut self, on_obstacle: bool) -> &mut Vec<sticking::Stick> {
        if on_obstacle {
            &mut self.stick_obstacle
        } else {
            &mut self.stick_flesh
        }
    }
}

/// A body's contact geometry, fixed once it is coated: per element, in its link frame.
pub(super) struct BodyShape {
    /// Per rigid body, its rotational inertia about its centre of mass inverted, body frame
    /// (`None` where singular): the flesh damping's bound takes each link as a free body.
    pub(super) inv_inertia: Vec<Option<crate::dynamics::spatial::Mat3>>,
    /// Envelope triangles (topology: `0..n` the sample points, `n`, `n + 1` the end points).
    pub(super) envelope: Vec<Vec<[u32; 3]>>,
    /// The rest envelope with its BVH: the narrow phase finds the facet a spring crosses in
    /// O(log facets).
    pub(super) rest_envelope: Vec<Envelope>,
    /// The rest envelope's vertices (sample points, then the two end points): the narrow phase
    /// reads them for every facet it tests.
    pub(super) rest_vertices: Vec<Vec<Vec3>>,
    /// The springs at rest in a BVH, and the box of the rest envelope: the springs of one
    /// element that may cross another's envelope are found by box query.
    pub(super) rest_springs: Vec<SegmentTree>,
    pub(super) rest_box: Vec<Aabb>,
    /// The box of the points up to 1.25 × rest length and the ends.
    pub(super) local_box: Vec<Aabb>,
    /// How far from the link's origin the box reaches, and the shortest rest spring, m (for
    /// the per-step motion bound against tunnelling).
    pub(super) reach: Vec<f64>,
    pub(super) shortest: Vec<f64>,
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
    /// The same for the other element's turning, about the world origin (Σ crossing point ×
    /// its term of `grad`): the push's moment, as if applied where the overlap changes.
    pub moment: Vec3,
    /// The fraction of P's rest segment where it first lies inside the other envelope.
    pub entry: f64,
}

impl FleshContact {
    /// The pair's elastic energy, ½ k_s d², from P's spring's stiffness `k_p` (the pair's
    /// k_s = k_p x_p / d).
    pub fn elastic_energy(&self, k_p: f64) -> f64 {
        0.5 * k_p * self.x_p * self.depth
    }

    /// The share of the overlap P's own spring took, `x_p / d` (0 with no overlap): the
    /// pair's stiffness and damping are P's times it, and the energy splits by it.
    pub fn share(&self) -> f64 {
        if self.depth > 0.0 {
            self.x_p / self.depth
        } else {
            0.0
        }
    }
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

/// Counters over a run.
#[derive(Clone, Copy, Debug, Default)]
pub struct Stats {
    pub steps: u64,
    pub rollbacks: u64,
    /// Steps accepted at `dt_min` although the energy still grew.
    pub forced: u64,
    /// CPU time of the flesh contacts' parts run on another thread (`threads = 2`: the narrow
    /// phase's and the pushes' second parts), ns: not in the stepping thread's own CPU time.
    pub helper_cpu_ns: u64,
    pub dt_min: f64,
    pub dt_max: f64,
    pub max_penetration: f64,
    pub max_contacts: usize,
    /// Most flesh–flesh contacts at once (between bodies or the links of one).
    pub max_flesh_contacts: usize,
    /// Kernel–kernel impulses and joint-limit stops.
    pub kernel_impulses: u64,
    /// Kernels moved out of an obstacle (position corrections).
    pub kernel_lifts: u64,
    /// Bodies given the impulses of contacts that began within a step (one per body and step).
    pub onset_impulses: u64,
    pub limit_stops: u64,
    /// Element updates done and skipped (asleep) by the free update.
    pub element_updates: u64,
    pub element_updates_asleep: u64,
    /// Cylinder updates done and skipped (asleep: in a sleeping element, or at rest and not
    /// in contact in an awake one).
    pub cylinder_updates: u64,
    pub cylinder_updates_asleep: u64,
    /// Flesh-against-flesh segment tests that used facets kept from an earlier step, and that
    /// gathered them from the envelope's BVH.
    pub facets_kept: u64,
    pub facets_gathered: u64,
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

/// How a world is stepped (MuJoCo's mjOption, rapier's IntegrationParameters): set from the
/// scene, changed only between steps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepOptions {
    /// Nominal step and smallest step, s.
    pub dt: f64,
    pub dt_min: f64,
    /// The adaptive step (halving on an energy rise or a possible tunnel, see
    /// [`World::step_at_most`]).
    pub adaptive: bool,
    /// Level of detail: sleeping elements (see [`World::free_update`]). Off, every cylinder is
    /// updated every step.
    pub lod: bool,
    pub energy_tolerance: f64,
    /// How far the energy produced beyond the work may stand above its lowest level (relative;
    /// see [`World::step_at_most`]).
    pub energy_band: f64,
    /// Threads for flesh against flesh (1 or 2; the same bits either way).
    pub threads: usize,
    /// The rigid kernel's share of each spring's rest length, and the restitution of kernel
    /// impulses and joint-limit stops.
    pub kernel: f64,
    pub restitution: f64,
    /// The flesh's own shape is followed: each cylinder's free motion (stage 2) and the spread
    /// of each contact's deformation to its zone. It is what the skin mesh shows, and no force
    /// depends on it (the contacts are found between rest shapes, each spring in contact set
    /// by its own contact): a run that outputs no skin turns it off and gets the same joint
    /// trajectories bit for bit, in less time (`tests/scenes.rs`).
    pub skin_shape: bool,
}

impl StepOptions {
    /// A scene's settings.
    pub fn of(scene: &SceneFile) -> StepOptions {
        StepOptions {
            dt: scene.dt,
            dt_min: scene.dt_min.unwrap_or(scene.dt / 1024.0),
            adaptive: scene.adaptive,
            lod: scene.level_of_detail,
            energy_tolerance: scene.energy_tolerance,
            energy_band: scene.energy_band,
            threads: scene.threads,
            kernel: scene.kernel,
            restitution: scene.restitution,
            skin_shape: true,
        }
    }
}

pub struct World {
    pub bodies: Vec<Robot>,
    pub obstacles: Vec<ObstacleEntry>,
    pub options: StepOptions,
    /// The step the adaptive rule uses now, s.
    pub dt_now: f64,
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
    /// Flesh against flesh: the element pairs to test, both ways, and the two parts' scratch
    /// (reserved likewise).
    narrow_jobs: Vec<(usize, usize, usize, usize)>,
    narrow: [narrow::NarrowScratch; 2],
    /// The thread that makes the second part of those phases, with `threads = 2` (started on
    /// first use).
    helper: Option<helper::Helper>,
    /// Per body, per element: the narrow-phase part that tests its springs, and where their
    /// kept facets begin in that part's slots (set with the leaves).
    narrow_home: Vec<Vec<(u8, u32)>>,
    /// The onset impulses of this detection, before the bodies' budgets (grows once, keeps
    /// its capacity).
    onsets: Vec<onset::Onset>,
    bounded: Vec<usize>,
    /// Per obstacle, at the last response: its velocity and pose (found once, not per contact:
    /// a path's are a sine each).
    obstacle_motion: Vec<(Vec3, Pose)>,
    /// Power the moving obstacles put into the bodies at the last detection, W.
    obstacle_power: f64,
    /// The gravity potential the kernels' position corrections added at the last detection
    /// (work done by the rigid contact, not energy from nowhere: the rollback rule counts it).
    lift_work: f64,
    saved_t: f64,
    saved_obstacle_power: f64,
    saved_contacts: Vec<Contact>,
    saved_flesh_contacts: Vec<FleshContact>,
    /// Accepted steps to go before the step may double (after a rollback).
    hold: u32,
    /// The energy produced beyond the work done, summed over the accepted steps (J), and its
    /// lowest value so far: what `energy_band` measures.
    drift: f64,
    drift_min: f64,
    /// What bodies are built with (for [`World::add_body`]).
    shared: BodySettings,
    /// Per-stage CPU time, while asked for ([`World::time_stages`]).
    timers: Option<Timers>,
}

/// The world pose of element `e`'s link (after step 1's kinematics).
#[inline]
fn link_pose(b: &Robot, e: usize) -> Pose {
    frame_pose(b, b.model.flesh.elements[e].frame)
}

fn frame_pose(b: &Robot, f: usize) -> Pose {
    b.frame_pose(f)
}

impl Robot {
    /// Forward kinematics of the current state into the body's scratch (poses, velocities).
    pub(super) fn refresh_kinematics(&mut self) {
        let s = &mut self.scratch;
        forward_kinematics(
            &self.model,
            &self.now.state.q,
            &self.now.state.v,
            &mut s.kinematics,
        );
        let k = &s.kinematics;
        for ((t, pose), vel) in s.twist_world.iter_mut().zip(&k.pose_world).zip(&k.vel) {
            let w = pose.rot * vel.w;
            *t = (w, pose.rot * vel.v - w.cross(&pose.trans));
        }
    }
}

impl Robot {
    /// Whether g(q) is added to the commanded torques (at every integrator stage).
    pub fn gravity_compensation(&self) -> bool {
        self.stepper.control.gravity_compensation
    }

    /// Gravity compensation and the joint-space hold.
    pub fn control(&self) -> &JointControl {
        &self.stepper.control
    }

    /// The rigid body carrying element `e` (`None`: welded to the world).
    #[inline]
    fn link_of(&self, e: usize) -> Option<usize> {
        self.model.frames[self.model.flesh.elements[e].frame].body
    }

    /// The flesh-contact damping load of element `e`'s link at the last detection (1/s).
    fn damping_load(&self, e: usize) -> f64 {
        self.link_of(e)
            .map_or(0.0, |l| self.scratch.damping_load[l])
    }

    /// How element `e`'s link moved since the step began: its origin's displacement, and the
    /// rotation angle times the element's reach (the most any point moved by the turn). Its
    /// travel, how far any point may have moved, is `|displacement| + turned`; its approach to
    /// a unit direction `n`, `−displacement·n + turned`.
    fn motion(&self, e: usize) -> (Vec3, f64) {
        let (p0, p1) = (self.scratch.start_pose[e], link_pose(self, e));
        let turn = nalgebra::Rotation3::from_matrix_unchecked(p1.rot * p0.rot.transpose()).angle();
        (p1.trans - p0.trans, turn * self.shape.reach[e])
    }

    /// How far any point of element `e` (within its local box) went against the unit
    /// direction `n` since the step began, at most: exact for the chord from start to end, a
    /// linear function of the point and so largest at a corner of the box, plus the arc's
    /// sagitta (reach · θ²/8, the most a turning point leaves its chord). The turn's share of
    /// [`Robot::motion`]'s bound counts the whole turn as approach: a leg swinging over the
    /// ground at 15 rad/s moves its far end 2.3 mm a step along it and none towards it, and
    /// 105 of Solo12's 169 rollbacks (self-collision off, 1 s) were such.
    fn approach(&self, e: usize, n: &Vec3) -> f64 {
        let (p0, p1) = (self.scratch.start_pose[e], link_pose(self, e));
        // A link-frame point x moves by Δt + (R1 − R0) x; against n: −n·Δt − cᵀx.
        let c = (p1.rot - p0.rot).transpose() * n;
        let b = &self.shape.local_box[e];
        let corner: f64 = (0..3)
            .map(|i| (-c[i] * b.min[i]).max(-c[i] * b.max[i]))
            .sum();
        let turn = nalgebra::Rotation3::from_matrix_unchecked(p1.rot * p0.rot.transpose()).angle();
        -(p1.trans - p0.trans).dot(n) + corner + 0.125 * turn * turn * self.shape.reach[e]
    }

    /// How far any point of element `e` may have moved since the step began.
    fn travel(&self, e: usize) -> f64 {
        let (moved, turned) = self.motion(e);
        moved.norm() + turned
    }

    /// Per element: whether it is in use (false for the unused one of an automatic-resolution
    /// pair).
    pub fn active(&self) -> &[bool] {
        &self.active
    }

    /// World pose of URDF frame `f` (a link) at the last detection: the state reached.
    #[inline]
    pub fn frame_pose(&self, f: usize) -> Pose {
        let frame = &self.model.frames[f];
        match frame.body {
            Some(bi) => self.scratch.kinematics.pose_world[bi].compose(&frame.placement),
            None => frame.placement,
        }
    }
}

/// World velocity of the point `x` (world) carried by element `e`'s link (zero on the world).
#[inline]
fn point_velocity(b: &Robot, e: usize, x: &Vec3) -> Vec3 {
    match b.link_of(e) {
        Some(bi) => {
            let (w, v) = &b.scratch.twist_world[bi];
            v + w.cross(x)
        }
        None => Vec3::zeros(),
    }
}

/// The world spatial velocity of element `e`'s link about the world origin: its angular
/// velocity and the velocity of its point at the origin (zero on the world). A point `x`
/// moves at `v + ω × x`.
#[inline]
fn twist(b: &Robot, e: usize) -> (Vec3, Vec3) {
    b.link_of(e).map_or((Vec3::zeros(), Vec3::zeros()), |bi| {
        b.scratch.twist_world[bi]
    })
}

/// World angular velocity of the link carrying element `e`.
#[inline]
fn angular_velocity(b: &Robot, e: usize) -> Vec3 {
    match b.link_of(e) {
        Some(bi) => b.scratch.twist_world[bi].0,
        None => Vec3::zeros(),
    }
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
        self.options.dt_min *= dt / self.options.dt;
        self.options.dt = dt;
        self.dt_now = dt;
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
            t.energy += b.now.energy.total();
            let h = momentum(&b.model, &b.scratch.kinematics);
            t.linear += h.f;
            t.angular += h.n;
        }
        t
    }
}
