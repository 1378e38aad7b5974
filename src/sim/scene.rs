//! Scenes: bodies, obstacles, gravity and the step, read from TOML (kept next to the models as
//! `urdf/<name>.scene.toml`, paths relative to the file) or built in memory. Every string option
//! is an enum by the time it is deserialised; [`SceneFile::check`] validates the values, whichever
//! way the scene was made.

use crate::collision::Solid;
use crate::dynamics::spatial::Vec3;
use crate::dynamics::Integrator;
use crate::flesh::coating::CoatingFile;
use crate::flesh::FleshIntegrator;
pub use crate::model::SelfCollision;
use serde::{Deserialize, Deserializer};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::str::FromStr;

/// An option given by name (`integrator = "rk4"`): its own `FromStr` says what is valid.
fn by_name<'de, D: Deserializer<'de>, T: FromStr<Err = String>>(d: D) -> Result<T, D::Error> {
    let s = String::deserialize(d)?;
    s.parse().map_err(serde::de::Error::custom)
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// Step size, s.
    pub dt: f64,
    /// Default duration, s.
    #[serde(default = "default_duration")]
    pub duration: f64,
    #[serde(default = "default_gravity")]
    pub gravity: [f64; 3],
    #[serde(default, rename = "body")]
    pub bodies: Vec<BodySpec>,
    #[serde(default, rename = "obstacle")]
    pub obstacles: Vec<ObstacleSpec>,
    /// Adaptive step: after a step, if the energy of the bodies in contact grew by more than
    /// the work done on them plus `energy_tolerance` (relative), the step is taken again with
    /// half the step size, down to `dt_min` (default dt / 1024); it grows back after calm steps.
    #[serde(default = "default_true")]
    pub adaptive: bool,
    pub dt_min: Option<f64>,
    #[serde(default = "default_energy_tolerance")]
    pub energy_tolerance: f64,
    /// How far (relative, of the same energies) the energy produced beyond the work done may
    /// stand above its lowest level so far before a step's growth is held to
    /// `energy_tolerance` again: the integration error of contacts at rest, which halving
    /// does not cure and damping takes out again, is accepted up to it (issue 15). 0 (the
    /// default): every step to `energy_tolerance`. Off by default: at 1e-3 the drops of
    /// example-robot-data's robots took 181 240 steps instead of 250 590, but G1 with hands
    /// went through the ground (docs/scenes.md).
    #[serde(default = "default_energy_band")]
    pub energy_band: f64,
    /// Threads for the flesh-against-flesh tests, 1 (the default) or 2: the pairs are dealt to
    /// two fixed parts, so the results are the same bits either way (issue 15). Two pay in
    /// scenes of many bodies in contact (a pile of bricks); the default keeps one thread, whose
    /// CPU time is the whole cost (the benches measure thread CPU).
    #[serde(default = "default_threads")]
    pub threads: usize,
    /// The rigid kernel's share of every spring's rest length (the flesh is the rest): when a
    /// contact crushes a spring to it, the kernels meet and an impulse stops their approach.
    /// Default 0.25: with none, soft flesh cannot stop a fast body (a 1 kg ball passes through
    /// the ground from 10 m/s, `soft_skin stability --panel tunnel`); with any, nothing passed
    /// up to 100 m/s at steps up to 10 ms.
    #[serde(default = "default_kernel")]
    pub kernel: f64,
    /// Restitution of kernel–kernel impulses and joint-limit stops, 0 … 1.
    #[serde(default)]
    pub restitution: f64,
    /// The skeleton's integrator: `rk4` (default) or `euler` (semi-implicit, one ABA per step,
    /// MuJoCo's default).
    #[serde(default, deserialize_with = "by_name")]
    pub integrator: Integrator,
    /// The flesh cylinders' free motion: `closed-form` (default, exact at any step),
    /// `explicit-euler`, `semi-implicit-euler` or `rk4` (fixed-step schemes, for comparison:
    /// they blow up above their critical steps; see `soft_skin stability`).
    #[serde(default, deserialize_with = "by_name")]
    pub flesh_integrator: FleshIntegrator,
    /// Model no more than the scene needs (default true): elements at rest and untouched
    /// sleep. `false` updates every cylinder every step (for comparison: `soft_skin bench lod`).
    #[serde(default = "default_true")]
    pub level_of_detail: bool,
    /// What error messages name it by: its file, or `(scene)` for one built in memory.
    #[serde(skip)]
    pub origin: String,
}

impl Default for SceneFile {
    /// The defaults a scene file gets for every key it leaves out (with a 1 ms step and no
    /// bodies, which [`SceneFile::check`] refuses until one is added).
    fn default() -> Self {
        SceneFile {
            dt: 1e-3,
            duration: default_duration(),
            gravity: default_gravity(),
            bodies: Vec::new(),
            obstacles: Vec::new(),
            adaptive: true,
            dt_min: None,
            energy_tolerance: default_energy_tolerance(),
            energy_band: default_energy_band(),
            threads: default_threads(),
            kernel: default_kernel(),
            restitution: 0.0,
            integrator: Integrator::default(),
            flesh_integrator: FleshIntegrator::default(),
            level_of_detail: true,
            origin: "(scene)".into(),
        }
    }
}

fn default_true() -> bool {
    true
}
fn default_energy_tolerance() -> f64 {
    1e-6
}
fn default_threads() -> usize {
    1
}

fn default_energy_band() -> f64 {
    0.0
}
fn default_kernel() -> f64 {
    0.25
}

fn default_duration() -> f64 {
    1.0
}
fn default_gravity() -> [f64; 3] {
    [0.0, 0.0, -9.81]
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    pub name: String,
    pub urdf: PathBuf,
    /// The URDF's text given in memory (a `robot_description`, a bundled model): then `urdf`
    /// only names it in messages and anchors its relative mesh paths.
    #[serde(skip)]
    pub urdf_text: Option<String>,
    #[serde(default)]
    pub coating: Option<PathBuf>,
    /// A coating given in memory (instead of a `coating` file).
    #[serde(skip)]
    pub coating_settings: Option<CoatingFile>,
    /// Give the root 6 DOF (else it is fixed at `position`/`rpy`).
    #[serde(default)]
    pub floating: bool,
    #[serde(default)]
    pub position: [f64; 3],
    #[serde(default)]
    pub rpy: [f64; 3],
    /// Initial joint positions and velocities by name (`base_vx`… for a floating base).
    #[serde(default)]
    pub q0: BTreeMap<String, f64>,
    #[serde(default)]
    pub v0: BTreeMap<String, f64>,
    /// Constant joint torques by name.
    #[serde(default)]
    pub torque: BTreeMap<String, f64>,
    /// Add the gravity torques g(q) to `torque` at every integrator stage: the arm holds itself.
    #[serde(default)]
    pub gravity_compensation: bool,
    /// Flesh contacts between this body's own links: `non-adjacent` (the default: links joined
    /// by a joint are not tested, as in MuJoCo, since a URDF's joint limits already bound their
    /// angle), `all` (the paper's angle constraints: neighbours' flesh stops the bend) or `none`.
    #[serde(default)]
    pub self_collision: SelfCollision,
    /// MoveIt's SRDF of the robot: its `<disable_collisions>` pairs are never tested against
    /// each other (relative to the scene file).
    pub srdf: Option<PathBuf>,
    /// The SRDF's text given in memory (`srdf` then only names it).
    #[serde(skip)]
    pub srdf_text: Option<String>,
    #[serde(default)]
    pub package_path: Vec<PathBuf>,
    /// Refuse a URDF that is otherwise repaired with a warning (an inertia tensor that is not
    /// positive semi-definite, a massless link on a movable joint).
    #[serde(default)]
    pub strict: bool,
    /// Coulomb friction coefficient of this body's flesh (a contact uses the larger of its two
    /// sides'; 0, the default, is the paper's frictionless model): the kinetic one, what a
    /// sliding contact carries.
    #[serde(default)]
    pub friction: f64,
    /// The static one: a contact sticks (an anchored tangential spring, docs/scenes.md) until
    /// its tangential force would exceed this times its push. Absent: `friction`.
    #[serde(default)]
    pub static_friction: Option<f64>,
    /// Stop joints at their URDF limits (an inelastic impulse through the articulated body).
    #[serde(default = "default_true")]
    pub joint_limits: bool,
    /// External forces on links over time intervals.
    #[serde(default, rename = "force")]
    pub forces: Vec<ForceSpec>,
    /// A joint-space impedance controller holding joints at their `q0`, by joint name:
    /// `τ += hold_stiffness (q0 - q) - hold_damping v`, on top of `torque` (and gravity
    /// compensation), at every integrator stage, as a robot's own controller would while it
    /// pushes. N·m/rad and N·m·s/rad (N/m, N·s/m for prismatic joints).
    #[serde(default)]
    pub hold_stiffness: BTreeMap<String, f64>,
    #[serde(default)]
    pub hold_damping: BTreeMap<String, f64>,
    /// The hold's reference over time (`[[body.waypoint]]`): each names a time and positions
    /// of held joints; a joint's reference runs in straight lines from its `q0` at t = 0
    /// through the waypoints that name it, and stays at the last (a joint trajectory of
    /// positions, interpolated as ros2_control's JointTrajectoryController does).
    #[serde(default, rename = "waypoint")]
    pub waypoints: Vec<WaypointSpec>,
    /// Rotor inertia reflected through each joint's gearing, by joint name (kg·m² or kg):
    /// added to the joint's diagonal of the mass matrix, as MuJoCo's `armature`.
    #[serde(default)]
    pub armature: BTreeMap<String, f64>,
}

impl BodySpec {
    /// A body as a scene file gets it from `name` and `urdf` alone: fixed base at the origin,
    /// the default coating, joint limits on, everything else zero or off.
    pub fn new(name: &str, urdf: impl Into<PathBuf>) -> BodySpec {
        BodySpec {
            name: name.into(),
            urdf: urdf.into(),
            urdf_text: None,
            coating: None,
            coating_settings: None,
            floating: false,
            position: [0.0; 3],
            rpy: [0.0; 3],
            q0: BTreeMap::new(),
            v0: BTreeMap::new(),
            torque: BTreeMap::new(),
            gravity_compensation: false,
            self_collision: SelfCollision::default(),
            srdf: None,
            srdf_text: None,
            package_path: Vec::new(),
            strict: false,
            friction: 0.0,
            static_friction: None,
            joint_limits: true,
            forces: Vec::new(),
            hold_stiffness: BTreeMap::new(),
            hold_damping: BTreeMap::new(),
            waypoints: Vec::new(),
            armature: BTreeMap::new(),
        }
    }
}

impl BodySpec {
    /// Whether this body's values are in range and its URDF exists (`i`: its place in the
    /// scene, `origin`: the scene, for messages).
    pub fn check(&self, i: usize, origin: &str) -> Result<(), SceneError> {
        let b = self;
        let key = |k: &str| format!("body[{i}] ('{}').{k}", b.name);
        let err = |key: &str, msg: String| SceneError {
            file: origin.into(),
            key: key.into(),
            msg,
        };
        if b.urdf_text.is_none() && !b.urdf.is_file() {
            return Err(err(
                &key("urdf"),
                format!("no such file: {}", b.urdf.display()),
            ));
        }
        let finite = b
            .position
            .iter()
            .chain(&b.rpy)
            .chain(b.q0.values())
            .chain(b.v0.values())
            .chain(b.torque.values())
            .all(|x| x.is_finite());
        if !finite {
            return Err(err(&key("(values)"), "NaN or infinity".into()));
        }
        if !(b.friction >= 0.0) || !b.friction.is_finite() {
            return Err(err(
                &key("friction"),
                format!("must be ≥ 0, got {}", b.friction),
            ));
        }
        check_static_friction(b.friction, b.static_friction)
            .map_err(|m| err(&key("static_friction"), m))?;
        for (name, map) in [
            ("hold_stiffness", &b.hold_stiffness),
            ("hold_damping", &b.hold_damping),
            ("armature", &b.armature),
        ] {
            if let Some((j, x)) = map.iter().find(|(_, x)| !(**x >= 0.0) || !x.is_finite()) {
                return Err(err(
                    &key(&format!("{name}.{j}")),
                    format!("must be a finite gain ≥ 0, got {x}"),
                ));
            }
        }
        let mut last_t = 0.0;
        for (k, w) in b.waypoints.iter().enumerate() {
            let wk = key(&format!("waypoint[{k}]"));
            if !(w.t > last_t) || !w.t.is_finite() {
                return Err(err(
                    &format!("{wk}.t"),
                    format!(
                        "must be finite and after the previous waypoint's ({last_t} s), got {}",
                        w.t
                    ),
                ));
            }
            last_t = w.t;
            if let Some((j, x)) = w.q.iter().find(|(_, x)| !x.is_finite()) {
                return Err(err(
                    &format!("{wk}.q.{j}"),
                    format!("must be finite, got {x}"),
                ));
            }
            if let Some(j) = w.q.keys().find(|j| !b.hold_stiffness.contains_key(*j)) {
                return Err(err(
                    &format!("{wk}.q.{j}"),
                    format!("'{j}' is not held: give it a hold_stiffness to follow waypoints"),
                ));
            }
        }
        for (k, f) in b.forces.iter().enumerate() {
            let fk = key(&format!("force[{k}]"));
            if !f
                .force
                .iter()
                .chain(&f.torque)
                .chain(&f.point)
                .all(|x| x.is_finite())
                || !f.start.is_finite()
                || f.end.is_nan()
            {
                return Err(err(&fk, "NaN or infinity".into()));
            }
            if f.end < f.start {
                return Err(err(
                    &fk,
                    format!("end ({}) is before start ({})", f.end, f.start),
                ));
            }
        }
        Ok(())
    }
}

/// Where the hold's reference is at time `t` (s, > 0), by held joint name.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WaypointSpec {
    pub t: f64,
    pub q: BTreeMap<String, f64>,
}

/// A constant world-frame force (and torque) on a link from `start` to `end` seconds, applied
/// at `point` (link frame).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForceSpec {
    pub link: String,
    #[serde(default)]
    pub force: [f64; 3],
    #[serde(default)]
    pub torque: [f64; 3],
    #[serde(default)]
    pub point: [f64; 3],
    #[serde(default)]
    pub start: f64,
    #[serde(default = "default_end")]
    pub end: f64,
}

fn default_end() -> f64 {
    f64::INFINITY
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    pub name: String,
    /// `plane`, `sphere`, `box`, `cylinder`, `capsule`, `cone` or `mesh`.
    #[serde(rename = "type", deserialize_with = "by_name")]
    pub kind: ObstacleKind,
    #[serde(default)]
    pub position: [f64; 3],
    #[serde(default)]
    pub rpy: [f64; 3],
    pub radius: Option<f64>,
    pub length: Option<f64>,
    pub size: Option<[f64; 3]>,
    /// Plane: outward normal (default +z) through `position`.
    pub normal: Option<[f64; 3]>,
    /// Mesh file (STL/OBJ).
    pub file: Option<PathBuf>,
    /// Scripted motion: `position(t) = position + velocity·t + amplitude·sin(2π·frequency·t)`,
    /// whose velocity is known exactly and enters the contact response.
    #[serde(default)]
    pub velocity: [f64; 3],
    #[serde(default)]
    pub amplitude: [f64; 3],
    #[serde(default)]
    pub frequency: f64,
    /// Coulomb friction coefficients, kinetic and static (see the body's).
    #[serde(default)]
    pub friction: f64,
    #[serde(default)]
    pub static_friction: Option<f64>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ObstacleKind {
    Plane,
    Sphere,
    Box,
    Cylinder,
    Capsule,
    Cone,
    Mesh,
}

impl FromStr for ObstacleKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Ok(match s {
            "plane" => Self::Plane,
            "sphere" => Self::Sphere,
            "box" => Self::Box,
            "cylinder" => Self::Cylinder,
            "capsule" => Self::Capsule,
            "cone" => Self::Cone,
            "mesh" => Self::Mesh,
            other => {
                return Err(format!(
                    "unknown obstacle type '{other}' (plane, sphere, box, cylinder, capsule, cone, mesh)"
                ))
            }
        })
    }
}

impl ObstacleSpec {
    /// An obstacle of `kind` at rest at `position`, frictionless; its sizes are to be set.
    pub fn new(name: &str, kind: ObstacleKind, position: [f64; 3]) -> ObstacleSpec {
        ObstacleSpec {
            name: name.into(),
            kind,
            position,
            rpy: [0.0; 3],
            radius: None,
            length: None,
            size: None,
            normal: None,
            file: None,
            velocity: [0.0; 3],
            amplitude: [0.0; 3],
            frequency: 0.0,
            friction: 0.0,
            static_friction: None,
        }
    }
}

#[derive(Debug, thiserror::Error)]
#[error("{file}: {key}: {msg}")]
pub struct SceneError {
    pub file: String,
    pub key: String,
    pub msg: String,
}

impl SceneFile {
    /// Reads a scene file; its relative paths are resolved against its directory.
    pub fn read(path: &Path) -> Result<SceneFile, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|e| SceneError {
            file: path.display().to_string(),
            key: "(file)".into(),
            msg: format!("cannot read the scene: {e}"),
        })?;
        let dir = path.parent().unwrap_or(Path::new("."));
        Self::parse_named(&text, dir, &path.display().to_string())
    }

    /// A scene from TOML text, its relative paths resolved against `base_dir`. Its values are
    /// checked by [`SceneFile::check`], which [`World::new`](crate::sim::world::World::new)
    /// calls (so that a scene may name models given in memory before it is built).
    pub fn parse(text: &str, base_dir: &Path) -> Result<SceneFile, SceneError> {
        Self::parse_named(text, base_dir, "(scene)")
    }

    fn parse_named(text: &str, dir: &Path, origin: &str) -> Result<SceneFile, SceneError> {
        let mut s: SceneFile = toml::from_str(text).map_err(|e| SceneError {
            file: origin.into(),
            key: "(file)".into(),
            msg: format!("not a valid scene: {}", e.to_string().trim()),
        })?;
        s.origin = origin.into();
        s.resolve(dir);
        Ok(s)
    }

    /// Every relative path (URDFs, coatings, package paths, meshes) made relative to `dir`.
    pub fn resolve(&mut self, dir: &Path) {
        for b in &mut self.bodies {
            b.urdf = dir.join(&b.urdf);
            if let Some(s) = &b.srdf {
                b.srdf = Some(dir.join(s));
            }
            if let Some(c) = &b.coating {
                b.coating = Some(dir.join(c));
            }
            b.package_path = b.package_path.iter().map(|p| dir.join(p)).collect();
        }
        for o in &mut self.obstacles {
            if let Some(f) = &o.file {
                o.file = Some(dir.join(f));
            }
        }
    }

    /// Whether every value is in range and every file named exists: the same checks for a
    /// scene read from a file and one built in memory.
    pub fn check(&self) -> Result<(), SceneError> {
        let s = self;
        let err = |key: &str, msg: String| SceneError {
            file: s.origin.clone(),
            key: key.into(),
            msg,
        };
        if !(s.dt > 0.0) || !s.dt.is_finite() {
            return Err(err(
                "dt",
                format!("must be a positive step in seconds, got {}", s.dt),
            ));
        }
        if !(s.duration >= 0.0) || !s.duration.is_finite() {
            return Err(err(
                "duration",
                format!("must be ≥ 0 s, got {}", s.duration),
            ));
        }
        if s.gravity.iter().any(|g| !g.is_finite()) {
            return Err(err("gravity", "must be finite".into()));
        }
        if let Some(m) = s.dt_min {
            if !(m > 0.0 && m <= s.dt) {
                return Err(err("dt_min", format!("must be in (0, dt], got {m}")));
            }
        }
        if !(s.energy_tolerance >= 0.0) || !s.energy_tolerance.is_finite() {
            return Err(err(
                "energy_tolerance",
                format!("must be ≥ 0, got {}", s.energy_tolerance),
            ));
        }
        if !(s.energy_band >= 0.0) || !s.energy_band.is_finite() {
            return Err(err(
                "energy_band",
                format!("must be ≥ 0, got {}", s.energy_band),
            ));
        }
        if !(1..=2).contains(&s.threads) {
            return Err(err("threads", format!("must be 1 or 2, got {}", s.threads)));
        }
        if !(s.kernel >= 0.0 && s.kernel < 1.0) {
            return Err(err(
                "kernel",
                format!("must be in [0, 1), got {}", s.kernel),
            ));
        }
        if !(s.restitution >= 0.0 && s.restitution <= 1.0) {
            return Err(err(
                "restitution",
                format!("must be in [0, 1], got {}", s.restitution),
            ));
        }
        if s.bodies.is_empty() {
            return Err(err("body", "the scene has no [[body]]".into()));
        }
        let mut names = Vec::new();
        for (i, b) in s.bodies.iter().enumerate() {
            if names.contains(&b.name) {
                let key = format!("body[{i}] ('{}').name", b.name);
                return Err(err(&key, "two bodies have this name".into()));
            }
            names.push(b.name.clone());
            b.check(i, &s.origin)?;
        }
        for (i, o) in s.obstacles.iter().enumerate() {
            let key = |k: &str| format!("obstacle[{i}] ('{}').{k}", o.name);
            let finite = o
                .position
                .iter()
                .chain(&o.rpy)
                .chain(o.size.iter().flatten())
                .chain(o.normal.iter().flatten())
                .chain(o.radius.iter())
                .chain(o.length.iter())
                .chain(&o.velocity)
                .chain(&o.amplitude)
                .chain([&o.frequency, &o.friction])
                .all(|x| x.is_finite());
            if !finite {
                return Err(err(&key("(values)"), "NaN or infinity".into()));
            }
            if o.friction < 0.0 {
                return Err(err(
                    &key("friction"),
                    format!("must be ≥ 0, got {}", o.friction),
                ));
            }
            check_static_friction(o.friction, o.static_friction)
                .map_err(|m| err(&key("static_friction"), m))?;
            if o.frequency < 0.0 {
                return Err(err(
                    &key("frequency"),
                    format!("must be ≥ 0 Hz, got {}", o.frequency),
                ));
            }
        }
        Ok(())
    }

    /// The shape of obstacle `i`, checked.
    pub fn obstacle_shape(&self, i: usize) -> Result<Solid, SceneError> {
        let o = &self.obstacles[i];
        let err = |k: &str, msg: String| SceneError {
            file: self.origin.clone(),
            key: format!("obstacle[{i}] ('{}').{k}", o.name),
            msg,
        };
        let positive = |k: &str, v: Option<f64>| -> Result<f64, SceneError> {
            match v {
                Some(x) if x > 0.0 => Ok(x),
                Some(x) => Err(err(k, format!("must be positive, got {x}"))),
                None => Err(err(k, "is required for this type".into())),
            }
        };
        Ok(match o.kind {
            ObstacleKind::Plane => Solid::HalfSpace {
                normal: Vec3::from(o.normal.unwrap_or([0.0, 0.0, 1.0])),
            },
            ObstacleKind::Sphere => Solid::Sphere {
                radius: positive("radius", o.radius)?,
            },
            ObstacleKind::Box => {
                let s = o
                    .size
                    .ok_or_else(|| err("size", "is required for a box".into()))?;
                if s.iter().any(|x| !(*x > 0.0)) {
                    return Err(err(
                        "size",
                        format!("every side must be positive, got {s:?}"),
                    ));
                }
                Solid::Box {
                    size: Vec3::from(s),
                }
            }
            ObstacleKind::Cylinder => Solid::Cylinder {
                radius: positive("radius", o.radius)?,
                length: positive("length", o.length)?,
            },
            ObstacleKind::Capsule => Solid::Capsule {
                radius: positive("radius", o.radius)?,
                length: positive("length", o.length)?,
            },
            ObstacleKind::Cone => Solid::Cone {
                radius: positive("radius", o.radius)?,
                length: positive("length", o.length)?,
            },
            ObstacleKind::Mesh => {
                let f = o
                    .file
                    .as_ref()
                    .ok_or_else(|| err("file", "is required for a mesh".into()))?;
                let (vertices, triangles) = crate::flesh::mesh_io::read_mesh(f)
                    .map_err(|e| err("file", format!("{e:#}")))?;
                let degenerate = triangles.iter().all(|t| {
                    let [a, b, c] = t.map(|k| vertices[k as usize]);
                    (b - a).cross(&(c - a)).norm() < 1e-15
                });
                if degenerate {
                    return Err(err(
                        "file",
                        "the mesh is degenerate (no triangle has area)".into(),
                    ));
                }
                Solid::Mesh {
                    vertices,
                    triangles,
                }
            }
        })
    }
}

/// A static friction coefficient, where given, is finite and at least the kinetic one (a
/// contact that slid at μ could not have held below it).
fn check_static_friction(kinetic: f64, stat: Option<f64>) -> Result<(), String> {
    match stat {
        Some(s) if !(s.is_finite() && s >= kinetic) => Err(format!(
            "must be finite and ≥ friction ({kinetic}), got {s}"
        )),
        _ => Ok(()),
    }
}
