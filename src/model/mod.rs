//! The fixed part of a simulation: the kinematic tree built once from a URDF.
//!
//! A [`Model`] holds what never changes during a run (tree, joint axes, inertias, frames,
//! collision geometry). What changes lives in [`crate::dynamics::State`].

mod paths;
mod srdf;
mod urdf;

pub use paths::PackagePaths;
pub use srdf::{parse_srdf, read_srdf, DisabledPair};
pub use urdf::{load_urdf, load_urdf_str, BaseMode, LoadOptions, Loaded, ModelError};

use crate::dynamics::spatial::{Pose, RigidInertia, Vec3};
use std::path::PathBuf;

/// How a body moves relative to its parent (motion subspace in the body frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum JointMotion {
    /// 6-DOF floating base: position (world) + unit quaternion, twist in the base frame.
    Free,
    /// Rotation about a unit axis (URDF revolute and continuous).
    Revolute { axis: Vec3 },
    /// Translation along a unit axis.
    Prismatic { axis: Vec3 },
}

/// The URDF joint type a body hangs on, kept for output and for what limits mean.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointType {
    Floating,
    Revolute,
    Continuous,
    Prismatic,
}

/// URDF `<limit>`; infinite where the URDF gives none (continuous joints, floating base).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimits {
    pub lower: f64,
    pub upper: f64,
    pub effort: f64,
    pub velocity: f64,
}

impl JointLimits {
    pub const NONE: JointLimits = JointLimits {
        lower: f64::NEG_INFINITY,
        upper: f64::INFINITY,
        effort: f64::INFINITY,
        velocity: f64::INFINITY,
    };

    /// The position range `(lower, upper)` when both ends are finite and ordered (the joints
    /// that limits, limit springs and stops apply to); `None` otherwise.
    pub fn range(&self) -> Option<(f64, f64)> {
        (self.lower.is_finite() && self.upper.is_finite() && self.lower < self.upper)
            .then_some((self.lower, self.upper))
    }

    /// How far position `x` is past the limits (signed: > 0 above the upper, < 0 below the
    /// lower), 0 within them.
    pub fn past(&self, x: f64) -> f64 {
        if x > self.upper {
            x - self.upper
        } else if x < self.lower {
            x - self.lower
        } else {
            0.0
        }
    }
}

/// One rigid body of the tree: a movable URDF link with every link fixed to it merged in.
#[derive(Clone, Debug)]
pub struct Body {
    /// The URDF link this body starts from.
    pub link: String,
    /// The joint that moves it (`root_joint` for a floating base made by `--floating-base`).
    pub joint: String,
    pub joint_type: JointType,
    pub motion: JointMotion,
    /// Parent body index; `None` is the world. Parents always come before children.
    pub parent: Option<usize>,
    /// The joint frame at zero motion, in the parent body's frame.
    pub tree: Pose,
    /// Inertia in the body frame, including the links merged through fixed joints.
    pub inertia: RigidInertia,
    /// Offset of this joint's coordinates in `q` and in `v`.
    pub idx_q: usize,
    pub idx_v: usize,
    pub limits: JointLimits,
    /// URDF `<dynamics damping friction>` (N·m·s/rad or N·s/m; N·m or N).
    pub damping: f64,
    pub friction: f64,
    /// Rotor inertia reflected through the joint's gearing (kg·m² or kg), added to the joint's
    /// diagonal of the mass matrix, as MuJoCo's and Pinocchio's `armature` (0 unless set).
    pub armature: f64,
    /// Bodies whose parent is this one.
    pub children: Vec<usize>,
}

impl Body {
    pub fn nq(&self) -> usize {
        match self.motion {
            JointMotion::Free => 7,
            _ => 1,
        }
    }

    pub fn nv(&self) -> usize {
        match self.motion {
            JointMotion::Free => 6,
            _ => 1,
        }
    }
}

/// A URDF link's frame: attached to a body (or the world) at a fixed placement.
#[derive(Clone, Debug)]
pub struct Frame {
    pub name: String,
    /// `None`: fixed to the world.
    pub body: Option<usize>,
    pub placement: Pose,
    /// The link's own `<inertial>` (before merging), in the link frame.
    pub inertia: RigidInertia,
    /// The parent link's frame and the joint between them (its origin, at zero motion, in
    /// the parent link's frame); `None` for the root link.
    pub parent: Option<usize>,
    pub joint_origin: Pose,
}

/// A collision shape of a link, in the link's frame.
#[derive(Clone, Debug)]
pub enum Shape {
    /// A URDF primitive: box, cylinder (along z), capsule or sphere.
    Primitive(crate::collision::Solid),
    /// `path` is `None` when the URI could not be resolved (a warning was given).
    Mesh {
        uri: String,
        path: Option<PathBuf>,
        scale: Vec3,
    },
}

#[derive(Clone, Debug)]
pub struct Collision {
    /// Index into [`Model::frames`] of the link that owns it.
    pub frame: usize,
    pub origin: Pose,
    pub shape: Shape,
}

/// Which pairs of one robot's links may touch (each other's flesh): as MoveIt's allowed
/// collision matrix from an SRDF that disables adjacent links, the default. Links on one rigid
/// body (joined by fixed joints) never do, nor the pairs an SRDF disables
/// ([`Model::disabled_pairs`]).
#[derive(Clone, Copy, Debug, Default, serde::Deserialize, serde::Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum SelfCollision {
    /// Every pair except a link and its parent (the paper's angle constraints left out).
    #[default]
    NonAdjacent,
    /// Every pair of different bodies (the paper's angle constraints).
    All,
    /// No pair.
    None,
}

impl SelfCollision {
    /// Whether frames `a` and `b` of `model` may touch.
    pub fn allows(self, model: &Model, a: usize, b: usize) -> bool {
        let (k1, k2) = (model.frames[a].body, model.frames[b].body);
        if a == b
            || k1 == k2
            || model
                .disabled_pairs
                .binary_search(&(a.min(b), a.max(b)))
                .is_ok()
        {
            return false;
        }
        let adjacent = |a: Option<usize>, b: Option<usize>| match a {
            Some(a) => model.bodies[a].parent == b,
            None => false,
        };
        match self {
            SelfCollision::None => false,
            SelfCollision::NonAdjacent => !(adjacent(k1, k2) || adjacent(k2, k1)),
            SelfCollision::All => true,
        }
    }
}

impl std::str::FromStr for SelfCollision {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "non-adjacent" => Ok(Self::NonAdjacent),
            "all" => Ok(Self::All),
            "none" => Ok(Self::None),
            _ => Err(format!(
                "'{s}' is not a self-collision setting (non-adjacent, all, none)"
            )),
        }
    }
}

/// The whole fixed model.
#[derive(Clone, Debug)]
pub struct Model {
    pub name: String,
    /// The URDF it was read from (for messages).
    pub source: PathBuf,
    pub bodies: Vec<Body>,
    pub frames: Vec<Frame>,
    pub collisions: Vec<Collision>,
    pub nq: usize,
    pub nv: usize,
    /// World-frame gravity, m/s².
    pub gravity: Vec3,
    /// Apply URDF joint damping and friction (off: the ideal, conservative model).
    pub joint_damping: bool,
    /// Bodies of the movable joints in URDF file order (floating base, if any, first): the
    /// order of `q`, `v` and of the CSV columns.
    pub joint_order: Vec<usize>,
    /// Bodies in Pinocchio's joint order (depth-first from the root, child joints, fixed ones
    /// included, visited in byte-wise order of their names, as urdfdom's `std::map` does). Used
    /// to read states written by Pinocchio.
    pub pinocchio_order: Vec<usize>,
    /// The deformable flesh coating the links (empty until coated).
    pub flesh: crate::flesh::Flesh,
    /// Frame pairs `(a, b)`, `a < b`, sorted, never tested against each other (an SRDF's
    /// `<disable_collisions>`, see [`Model::disable_collisions`]).
    pub disabled_pairs: Vec<(usize, usize)>,
}

impl Model {
    /// Each limited 1-DOF joint of `q` whose value lies outside its limits put on the nearest
    /// one (where a scene starts it, and the pose the flesh is coated in); `moved(joint, from,
    /// to)` is told of each.
    pub fn put_within_limits(&self, q: &mut [f64], mut moved: impl FnMut(&Body, f64, f64)) {
        for j in self.bodies.iter().filter(|j| j.nv() == 1) {
            let Some((lo, hi)) = j.limits.range() else {
                continue;
            };
            let from = q[j.idx_q];
            let to = from.clamp(lo, hi);
            if to != from {
                q[j.idx_q] = to;
                moved(j, from, to);
            }
        }
    }

    pub fn floating_base(&self) -> bool {
        self.bodies
            .first()
            .is_some_and(|b| b.motion == JointMotion::Free)
    }

    /// Names of the scalar coordinates of `q`, in order, as used in CSV columns without the
    /// `q_` prefix (`base_x … base_qw`, then joint names).
    pub fn q_names(&self) -> Vec<String> {
        let mut names = Vec::with_capacity(self.nq);
        for &b in &self.joint_order {
            match self.bodies[b].motion {
                JointMotion::Free => {
                    for s in ["x", "y", "z", "qx", "qy", "qz", "qw"] {
                        names.push(format!("base_{s}"));
                    }
                }
                _ => names.push(self.bodies[b].joint.clone()),
            }
        }
        names
    }

    /// Names of the scalar coordinates of `v` (and of torques), in order.
    pub fn v_names(&self) -> Vec<String> {
        let mut names = Vec::with_capacity(self.nv);
        for &b in &self.joint_order {
            match self.bodies[b].motion {
                JointMotion::Free => {
                    for s in ["vx", "vy", "vz", "wx", "wy", "wz"] {
                        names.push(format!("base_{s}"));
                    }
                }
                _ => names.push(self.bodies[b].joint.clone()),
            }
        }
        names
    }

    /// The neutral configuration: zero joint angles, base at the origin with identity rotation.
    pub fn neutral_q(&self) -> nalgebra::DVector<f64> {
        let mut q = nalgebra::DVector::zeros(self.nq);
        if self.floating_base() {
            q[6] = 1.0;
        }
        q
    }

    pub fn body_index(&self, link: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.link == link)
    }

    pub fn frame_index(&self, name: &str) -> Option<usize> {
        self.frames.iter().position(|f| f.name == name)
    }

    /// Place the whole robot at `pose` in the world: root joints and world-fixed frames move
    /// with it (a floating base's pose is set through `q` instead).
    pub fn place_root(&mut self, pose: &Pose) {
        for b in self.bodies.iter_mut().filter(|b| b.parent.is_none()) {
            b.tree = pose.compose(&b.tree);
        }
        for f in self.frames.iter_mut().filter(|f| f.body.is_none()) {
            f.placement = pose.compose(&f.placement);
        }
    }

    /// Total mass of all bodies.
    pub fn total_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.inertia.mass).sum()
    }
}
