//! Scene files (TOML, kept next to the models as `urdf/<name>.scene.toml`): bodies, obstacles,
//! gravity and the step. Paths are relative to the scene file.

use crate::collision::Solid;
use crate::dynamics::spatial::Vec3;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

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
    /// The rigid kernel's share of every spring's rest length (the flesh is the rest): when a
    /// contact crushes a spring to it, the kernels meet and an impulse stops their approach.
    #[serde(default = "default_kernel")]
    pub kernel: f64,
    /// Restitution of kernel–kernel impulses and joint-limit stops, 0 … 1.
    #[serde(default)]
    pub restitution: f64,
    /// The skeleton's integrator: `rk4` (default) or `euler` (semi-implicit, one ABA per step,
    /// MuJoCo's default).
    #[serde(default = "default_integrator")]
    pub integrator: String,
    /// The flesh cylinders' free motion: `closed-form` (default, exact at any step),
    /// `explicit-euler`, `semi-implicit-euler` or `rk4` (fixed-step schemes, for comparison:
    /// they blow up above their critical steps; see `soft_skin stability`).
    #[serde(default = "default_flesh_integrator")]
    pub flesh_integrator: String,
    /// Model no more than the scene needs (default true): elements at rest and untouched
    /// sleep. `false` updates every cylinder every step (for comparison: `soft_skin bench lod`).
    #[serde(default = "default_true")]
    pub level_of_detail: bool,
}

fn default_flesh_integrator() -> String {
    "closed-form".into()
}

fn default_integrator() -> String {
    "rk4".into()
}

fn default_true() -> bool {
    true
}
fn default_energy_tolerance() -> f64 {
    1e-6
}
fn default_kernel() -> f64 {
    0.0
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
    #[serde(default)]
    pub coating: Option<PathBuf>,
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
    #[serde(default)]
    pub package_path: Vec<PathBuf>,
    /// Coulomb friction coefficient of this body's flesh (a contact uses the larger of its two
    /// sides'; 0, the default, is the paper's frictionless model).
    #[serde(default)]
    pub friction: f64,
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

#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum SelfCollision {
    #[default]
    NonAdjacent,
    All,
    None,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    pub name: String,
    /// `plane`, `sphere`, `box`, `cylinder`, `capsule` or `mesh`.
    #[serde(rename = "type")]
    pub kind: String,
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
    /// Coulomb friction coefficient (see the body's).
    #[serde(default)]
    pub friction: f64,
}

#[derive(Debug, thiserror::Error)]
#[error("{file}: {key}: {msg}")]
pub struct SceneError {
    pub file: String,
    pub key: String,
    pub msg: String,
}

impl SceneFile {
    pub fn read(path: &Path) -> Result<SceneFile, SceneError> {
        let file = path.display().to_string();
        let err = |key: &str, msg: String| SceneError {
            file: file.clone(),
            key: key.into(),
            msg,
        };
        let text = std::fs::read_to_string(path)
            .map_err(|e| err("(file)", format!("cannot read the scene: {e}")))?;
        let mut s: SceneFile = toml::from_str(&text).map_err(|e| {
            err(
                "(file)",
                format!("not a valid scene: {}", e.to_string().trim()),
            )
        })?;
        let dir = path.parent().unwrap_or(Path::new("."));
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
        if let Err(m) = s.flesh_integrator.parse::<crate::flesh::FleshIntegrator>() {
            return Err(err("flesh_integrator", m));
        }
        if let Err(m) = s.integrator.parse::<crate::dynamics::Integrator>() {
            return Err(err("integrator", m));
        }
        if s.bodies.is_empty() {
            return Err(err("body", "the scene has no [[body]]".into()));
        }
        let mut names = Vec::new();
        for (i, b) in s.bodies.iter_mut().enumerate() {
            let key = |k: &str| format!("body[{i}] ('{}').{k}", b.name);
            if names.contains(&b.name) {
                return Err(err(&key("name"), "two bodies have this name".into()));
            }
            names.push(b.name.clone());
            b.urdf = dir.join(&b.urdf);
            if !b.urdf.is_file() {
                return Err(err(
                    &key("urdf"),
                    format!("no such file: {}", b.urdf.display()),
                ));
            }
            if let Some(c) = &b.coating {
                b.coating = Some(dir.join(c));
            }
            b.package_path = b.package_path.iter().map(|p| dir.join(p)).collect();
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
            for (name, map) in [
                ("hold_stiffness", &b.hold_stiffness),
                ("hold_damping", &b.hold_damping),
            ] {
                if let Some((j, x)) = map.iter().find(|(_, x)| !(**x >= 0.0) || !x.is_finite()) {
                    return Err(err(
                        &key(&format!("{name}.{j}")),
                        format!("must be a finite gain ≥ 0, got {x}"),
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
        }
        for (i, o) in s.obstacles.iter_mut().enumerate() {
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
            if o.frequency < 0.0 {
                return Err(err(
                    &key("frequency"),
                    format!("must be ≥ 0 Hz, got {}", o.frequency),
                ));
            }
            if let Some(f) = &o.file {
                o.file = Some(dir.join(f));
            }
        }
        Ok(s)
    }

    /// The shape of obstacle `i`, checked.
    pub fn obstacle_shape(&self, i: usize, file: &Path) -> Result<Solid, SceneError> {
        let o = &self.obstacles[i];
        let err = |k: &str, msg: String| SceneError {
            file: file.display().to_string(),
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
        Ok(match o.kind.as_str() {
            "plane" => Solid::HalfSpace {
                normal: Vec3::from(o.normal.unwrap_or([0.0, 0.0, 1.0])),
            },
            "sphere" => Solid::Sphere {
                radius: positive("radius", o.radius)?,
            },
            "box" => {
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
            "cylinder" => Solid::Cylinder {
                radius: positive("radius", o.radius)?,
                length: positive("length", o.length)?,
            },
            "capsule" => Solid::Capsule {
                radius: positive("radius", o.radius)?,
                length: positive("length", o.length)?,
            },
            "cone" => Solid::Cone {
                radius: positive("radius", o.radius)?,
                length: positive("length", o.length)?,
            },
            "mesh" => {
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
            other => {
                return Err(err(
                    "type",
                    format!(
                    "unknown obstacle type '{other}' (plane, sphere, box, cylinder, capsule, cone, mesh)"
                ),
                ))
            }
        })
    }
}
