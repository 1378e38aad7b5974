//! The validated URDF as a tree of links → the model's bodies, frames and q/v layout, with
//! fixed joints merged into their parent body.

use super::validate::Lines;
use super::{BaseMode, LoadOptions, Loaded, ModelError};
use crate::collision::Solid;
use crate::dynamics::spatial::{Mat3, Pose, RigidInertia, Vec3};
use crate::model::{Body, Collision, Frame, JointLimits, JointMotion, JointType, Model, Shape};
use std::collections::BTreeMap;
use std::path::PathBuf;

pub(super) struct Builder<'a> {
    pub file: String,
    pub dir: PathBuf,
    pub lines: Lines,
    pub robot: &'a urdf_rs::Robot,
    pub opts: &'a LoadOptions,
    pub warnings: Vec<String>,
    /// Each link's inertia as used: the URDF's, repaired where it is not physical.
    pub inertias: Vec<RigidInertia>,
}

fn rigid_inertia(l: &urdf_rs::Link) -> RigidInertia {
    let i = &l.inertial.inertia;
    let local = Mat3::new(
        i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
    );
    let o = Pose::from_xyz_rpy(l.inertial.origin.xyz.0, l.inertial.origin.rpy.0);
    RigidInertia {
        mass: l.inertial.mass.value,
        com: o.trans,
        inertia_com: o.rot * local * o.rot.transpose(),
    }
}

/// Below this, kg·m², a negative eigenvalue is rounding (a 1 g sphere of water has 1.5e-8).
const INERTIA_NOISE: f64 = 1e-15;

/// The repaired eigenvalues' floor, as a share of the largest.
const INERTIA_FLOOR: f64 = 1e-3;

/// What a massless link on a movable joint is given (MuJoCo's `boundmass`): 1 g, with the
/// inertia of a sphere of water of that mass (radius 6.2 mm), at the joint.
const BOUND_MASS: f64 = 1e-3;
/// The armature (kg·m², or kg on a prismatic joint) given to a joint that moves only a bound
/// mass: a ball joint as three revolute ones through massless links is otherwise ill-
/// conditioned near gimbal lock, where two of its axes align and their difference moves only
/// the 1 g (example-robot-data's `human` diverged at 0.51 s; MuJoCo's models give such joints
/// armature too).
const BOUND_ARMATURE: f64 = 1e-4;

fn bound_inertia() -> RigidInertia {
    let r = (3.0 * BOUND_MASS / (4.0 * std::f64::consts::PI * 1000.0)).cbrt();
    RigidInertia {
        mass: BOUND_MASS,
        com: Vec3::zeros(),
        inertia_com: Mat3::identity() * (0.4 * BOUND_MASS * r * r),
    }
}

fn joint_pose(j: &urdf_rs::Joint) -> Pose {
    Pose::from_xyz_rpy(j.origin.xyz.0, j.origin.rpy.0)
}

impl<'a> Builder<'a> {
    /// An error about element `kind 'name'`, at its line when known.
    fn element_err(
        &self,
        kind: &str,
        lines: &BTreeMap<String, u32>,
        name: &str,
        msg: impl Into<String>,
    ) -> ModelError {
        ModelError::Invalid {
            file: self.file.clone(),
            at: lines.get(name).map(|l| format!(":{l}")).unwrap_or_default(),
            what: format!("{kind} '{name}'"),
            msg: msg.into(),
        }
    }

    fn link_err(&self, link: &str, msg: impl Into<String>) -> ModelError {
        self.element_err("link", &self.lines.links, link, msg)
    }

    fn joint_err(&self, joint: &str, msg: impl Into<String>) -> ModelError {
        self.element_err("joint", &self.lines.joints, joint, msg)
    }

    pub fn build(mut self) -> Result<Loaded, ModelError> {
        self.check_inertials()?;
        let tree = self.tree()?;
        self.check_joints(&tree)?;
        let base = self.base(&tree)?;
        let mut sk = self.skeleton(&tree, &base);
        let (joint_order, nq, nv) = q_layout(self.robot, &mut sk, base.root_floats);
        let pinocchio_order = self.pinocchio_order(&tree, &sk, base.root_floats);
        self.bound_masses(&mut sk.bodies)?;
        let collisions = self.collisions(&sk.link_frame);
        let mut model = Model {
            name: self.robot.name.clone(),
            source: PathBuf::from(&self.file),
            bodies: sk.bodies,
            frames: sk.frames,
            collisions,
            nq,
            nv,
            gravity: Vec3::new(0.0, 0.0, -9.81),
            joint_damping: true,
            joint_order,
            pinocchio_order,
            flesh: Default::default(),
            disabled_pairs: Vec::new(),
        };
        self.bound_singular(&mut model)?;
        Ok(Loaded {
            model,
            warnings: self.warnings,
        })
    }

    fn robot_err(&self, msg: &str) -> ModelError {
        ModelError::Invalid {
            file: self.file.clone(),
            at: String::new(),
            what: format!("robot '{}'", self.robot.name),
            msg: msg.into(),
        }
    }

    /// Each link is the child of at most one joint; exactly one root.
    fn tree(&self) -> Result<Tree<'a>, ModelError> {
        let robot = self.robot;
        let link_index: BTreeMap<&str, usize> = robot
            .links
            .iter()
            .enumerate()
            .map(|(i, l)| (l.name.as_str(), i))
            .collect();
        let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
        let mut child_joints: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
        for (ji, j) in robot.joints.iter().enumerate() {
            let c = link_index[j.child.link.as_str()];
            let p = link_index[j.parent.link.as_str()];
            if let Some(prev) = parent_joint[c] {
                return Err(self.link_err(
                    &j.child.link,
                    format!(
                        "is the child of two joints, '{}' and '{}': a URDF must be a tree",
                        robot.joints[prev].name, j.name
                    ),
                ));
            }
            parent_joint[c] = Some(ji);
            child_joints[p].push(ji);
        }
        let roots: Vec<usize> = (0..robot.links.len())
            .filter(|&i| parent_joint[i].is_none())
            .collect();
        if robot.links.is_empty() {
            return Err(self.robot_err("has no links"));
        }
        if roots.is_empty() {
            return Err(self.robot_err("has no root link: its joints form a cycle"));
        }
        if roots.len() > 1 {
            let names: Vec<&str> = roots
                .iter()
                .map(|&i| robot.links[i].name.as_str())
                .collect();
            return Err(self.link_err(
                names[1],
                format!(
                    "the URDF has {} roots ({}): every link but one must be the child of a joint",
                    roots.len(),
                    names.join(", ")
                ),
            ));
        }
        Ok(Tree {
            link_index,
            parent_joint,
            child_joints,
            root: roots[0],
        })
    }

    /// Joints checked once, in file order.
    fn check_joints(&mut self, tree: &Tree) -> Result<(), ModelError> {
        for j in &self.robot.joints {
            let a = Vec3::from(j.axis.xyz.0);
            let moving = matches!(
                j.joint_type,
                urdf_rs::JointType::Revolute
                    | urdf_rs::JointType::Continuous
                    | urdf_rs::JointType::Prismatic
            );
            if moving && a.norm() < 1e-12 {
                return Err(self.joint_err(&j.name, "its <axis xyz> is zero"));
            }
            if matches!(
                j.joint_type,
                urdf_rs::JointType::Revolute | urdf_rs::JointType::Prismatic
            ) && j.limit.lower > j.limit.upper
            {
                return Err(self.joint_err(
                    &j.name,
                    format!(
                        "<limit lower=\"{}\"> is above upper=\"{}\"",
                        j.limit.lower, j.limit.upper
                    ),
                ));
            }
            if j.limit.effort < 0.0 || j.limit.velocity < 0.0 {
                return Err(self.joint_err(&j.name, "<limit> effort and velocity must be ≥ 0"));
            }
            if let Some(d) = &j.dynamics {
                if d.damping < 0.0 || d.friction < 0.0 {
                    return Err(
                        self.joint_err(&j.name, "<dynamics> damping and friction must be ≥ 0")
                    );
                }
            }
            if j.mimic.is_some() && moving {
                self.warnings.push(format!(
                    "{}: joint '{}': <mimic> is ignored; the joint moves independently",
                    self.file, j.name
                ));
            }
            if j.joint_type == urdf_rs::JointType::Floating
                && tree.link_index[j.parent.link.as_str()] != tree.root
            {
                return Err(self.joint_err(
                    &j.name,
                    "a floating joint is supported only from the root link (a free base)",
                ));
            }
        }
        Ok(())
    }

    /// The base: which link floats, if any, and which joints are merged as fixed.
    fn base(&mut self, tree: &Tree) -> Result<Base, ModelError> {
        let robot = self.robot;
        let root = tree.root;
        let floating_joint = tree.child_joints[root]
            .iter()
            .copied()
            .find(|&ji| robot.joints[ji].joint_type == urdf_rs::JointType::Floating);
        if let Some(fj) = floating_joint {
            if tree.child_joints[root].len() > 1 || robot.links[root].inertial.mass.value > 0.0 {
                return Err(self.joint_err(
                    &robot.joints[fj].name,
                    "a floating joint must be the only joint of a massless root link (`world`)",
                ));
            }
        }
        let mode = self.opts.base;
        let mut treat_as_fixed: Vec<bool> = robot
            .joints
            .iter()
            .map(|j| j.joint_type == urdf_rs::JointType::Fixed)
            .collect();
        if let (Some(fj), BaseMode::Fixed) = (floating_joint, mode) {
            treat_as_fixed[fj] = true;
            self.warnings.push(format!(
                "{}: joint '{}': floating joint locked (fixed base requested)",
                self.file, robot.joints[fj].name
            ));
        }
        Ok(Base {
            treat_as_fixed,
            root_floats: mode == BaseMode::Floating && floating_joint.is_none(),
        })
    }

    /// Bodies and frames, depth-first from the root with children in file order, so parents
    /// come before children (what ABA needs; sibling subtrees may interleave).
    fn skeleton(&self, tree: &Tree, base: &Base) -> Skeleton {
        let robot = self.robot;
        let root = tree.root;
        let mut sk = Skeleton {
            bodies: Vec::new(),
            frames: Vec::new(),
            link_frame: vec![usize::MAX; robot.links.len()],
            body_of_joint: vec![None; robot.joints.len()],
        };
        // (link, body it belongs to, its placement in that body, parent frame, joint origin)
        let mut stack: Vec<(usize, Option<usize>, Pose, Option<usize>, Pose)> = Vec::new();
        if base.root_floats {
            sk.bodies.push(Body {
                link: robot.links[root].name.clone(),
                joint: "root_joint".into(),
                joint_type: JointType::Floating,
                motion: JointMotion::Free,
                parent: None,
                tree: Pose::IDENTITY,
                inertia: self.inertias[root],
                idx_q: 0,
                idx_v: 0,
                limits: JointLimits::NONE,
                damping: 0.0,
                friction: 0.0,
                armature: 0.0,
                children: Vec::new(),
            });
            stack.push((root, Some(0), Pose::IDENTITY, None, Pose::IDENTITY));
        } else {
            stack.push((root, None, Pose::IDENTITY, None, Pose::IDENTITY));
        }
        let mut visited = 0usize;
        while let Some((li, body, placement, parent_frame, joint_origin)) = stack.pop() {
            visited += 1;
            let this_frame = sk.frames.len();
            sk.link_frame[li] = this_frame;
            sk.frames.push(Frame {
                name: robot.links[li].name.clone(),
                body,
                placement,
                inertia: self.inertias[li],
                parent: parent_frame,
                joint_origin,
            });
            // Reverse so that the stack pops children in file order.
            for &ji in tree.child_joints[li].iter().rev() {
                let j = &robot.joints[ji];
                let c = tree.link_index[j.child.link.as_str()];
                let origin = placement.compose(&joint_pose(j));
                if base.treat_as_fixed[ji] {
                    if let Some(b) = body {
                        let add = self.inertias[c].transformed(&origin);
                        sk.bodies[b].inertia = sk.bodies[b].inertia.add(&add);
                    }
                    stack.push((c, body, origin, Some(this_frame), joint_pose(j)));
                    continue;
                }
                let bi = sk.bodies.len();
                sk.bodies
                    .push(moving_body(j, self.inertias[c], body, origin));
                if let Some(p) = body {
                    sk.bodies[p].children.push(bi);
                }
                sk.body_of_joint[ji] = Some(bi);
                stack.push((c, Some(bi), Pose::IDENTITY, Some(this_frame), joint_pose(j)));
            }
        }
        debug_assert_eq!(visited, robot.links.len());
        sk
    }

    /// Pinocchio's joint order: depth-first, child joints sorted by name.
    fn pinocchio_order(&self, tree: &Tree, sk: &Skeleton, root_floats: bool) -> Vec<usize> {
        let robot = self.robot;
        let mut order = Vec::new();
        if root_floats {
            order.push(0);
        }
        let mut st = vec![tree.root];
        while let Some(li) = st.pop() {
            let mut kids = tree.child_joints[li].clone();
            kids.sort_by(|&a, &b| {
                robot.joints[a]
                    .name
                    .as_bytes()
                    .cmp(robot.joints[b].name.as_bytes())
            });
            // Pinocchio recurses into each child before the next sibling.
            for &ji in kids.iter().rev() {
                st.push(tree.link_index[robot.joints[ji].child.link.as_str()]);
            }
            if let Some(b) = tree.parent_joint[li].and_then(|ji| sk.body_of_joint[ji]) {
                order.push(b);
            }
        }
        order
    }

    /// Bodies that move must carry mass, or their joint has nothing to accelerate (a leaf), or
    /// none at some configuration (a link between joints): each massless one is given a
    /// bounded mass (see [`BOUND_MASS`]) with a warning, or refused
    /// when strict.
    fn bound_masses(&mut self, bodies: &mut [Body]) -> Result<(), ModelError> {
        for b in bodies.iter_mut() {
            // A moving body with mass but no inertia at all (iCub's head of 1.34 kg, a point
            // mass turned about its own centre by three neck joints): they see almost nothing
            // to turn, and a joint stop's impulse throws them. Given the inertia of a sphere of
            // water of its mass. (A point mass fixed to a link with inertia, a sensor frame,
            // is left as it is.)
            let m = b.inertia.mass;
            if m > 0.0
                && b.motion != JointMotion::Free
                && b.inertia.inertia_com.abs().max() <= 1e-12 * m
            {
                if self.opts.strict {
                    return Err(self.link_err(
                        &b.link,
                        format!("a mass of {m} kg with a zero inertia tensor (strict)"),
                    ));
                }
                let r = (3.0 * m / (4.0 * std::f64::consts::PI * 1000.0)).cbrt();
                let moment = 0.4 * m * r * r;
                self.warnings.push(format!(
                    "{}: moves on joint '{}' with a mass of {m} kg and a zero inertia tensor: \
                     given the inertia of a sphere of water of that mass ({moment:.3e} kg·m² \
                     about each axis)",
                    self.link_at(&b.link),
                    b.joint
                ));
                b.inertia.inertia_com = Mat3::identity() * moment;
                continue;
            }
            // Leaves, and the massless links between joints (a ball joint as three revolute
            // ones: at gimbal lock the joints between them would see no inertia at all).
            // A floating base that moves no mass is refused instead (`bound_singular`).
            if !(b.inertia.mass <= 0.0) || b.motion == JointMotion::Free {
                continue;
            }
            let what = format!(
                "moves on joint '{}' but it and the links fixed to it have no mass",
                b.joint
            );
            if self.opts.strict {
                return Err(
                    self.link_err(&b.link, format!("{what} (add an <inertial> with mass > 0)"))
                );
            }
            self.warnings.push(format!(
                "{}: {what}: given {} g at the joint (the inertia of a sphere of water) and an \
                 armature of {BOUND_ARMATURE:e} on the joint",
                self.link_at(&b.link),
                BOUND_MASS * 1e3
            ));
            b.inertia = bound_inertia();
            b.armature = b.armature.max(BOUND_ARMATURE);
        }
        Ok(())
    }

    /// Every joint must see some inertia along its motion, or ABA divides by zero: a joint
    /// that sees none has the bounded inertia added to its body, with a warning (refused when
    /// strict); a floating base that sees none is refused.
    fn bound_singular(&mut self, model: &mut Model) -> Result<(), ModelError> {
        // Each repair makes its body's articulated inertia definite: at most one per body.
        for _ in 0..=model.bodies.len() {
            let Some((b, d)) = crate::dynamics::aba::singular_joint(model) else {
                return Ok(());
            };
            let body = &model.bodies[b];
            if body.motion == JointMotion::Free {
                return Err(self.joint_err(
                    &body.joint,
                    format!(
                        "the floating base '{}' and what it carries have a singular inertia: \
                         some motion of the base moves no mass (give the root link an \
                         <inertial>)",
                        body.link
                    ),
                ));
            }
            let what = format!(
                "the links it moves have no inertia along its axis (articulated inertia {d:e} \
                 at the zero configuration)"
            );
            if self.opts.strict {
                return Err(self.joint_err(&body.joint, what));
            }
            self.warnings.push(format!(
                "{}: joint '{}': {what}: its link '{}' given {} g more at the joint",
                self.file,
                body.joint,
                body.link,
                BOUND_MASS * 1e3
            ));
            model.bodies[b].inertia = model.bodies[b].inertia.add(&bound_inertia());
        }
        Ok(())
    }

    /// Each link's inertia, checked: a negative mass is refused; a tensor that is not
    /// positive semi-definite is repaired (its eigenvalues raised to a floor, as MuJoCo's
    /// `boundinertia`; urdfdom and Pinocchio load it as it is) with a warning, or refused when
    /// strict.
    fn check_inertials(&mut self) -> Result<(), ModelError> {
        for l in &self.robot.links {
            let m = l.inertial.mass.value;
            if m < 0.0 {
                return Err(self.link_err(&l.name, format!("negative mass {m} kg")));
            }
            let mut inertia = rigid_inertia(l);
            let i = inertia.inertia_com;
            let eig = i.symmetric_eigen();
            let ev = eig.eigenvalues;
            let largest = ev.max().max(0.0);
            // Rounding in a tensor given to a few digits (and the 1e-20 kg·m² entries some
            // exporters write for zero) stays below this: clamped to zero without a word.
            let noise = 1e-12 * i.abs().max() + INERTIA_NOISE;
            if ev.min() < 0.0 && ev.min() >= -noise {
                let v = eig.eigenvectors;
                inertia.inertia_com =
                    v * Mat3::from_diagonal(&ev.map(|x| x.max(0.0))) * v.transpose();
            } else if ev.min() < -noise {
                let floor = (INERTIA_FLOOR * largest).max(f64::MIN_POSITIVE);
                let fixed = ev.map(|x| x.max(floor));
                let what = format!(
                    "its inertia tensor is not positive semi-definite (eigenvalues {:.3e}, \
                     {:.3e}, {:.3e} kg·m²)",
                    ev[0], ev[1], ev[2]
                );
                if self.opts.strict {
                    return Err(self.link_err(&l.name, format!("{what} (strict)")));
                }
                self.warnings.push(format!(
                    "{}: {what}: repaired to eigenvalues {:.3e}, {:.3e}, {:.3e} kg·m² (those \
                     below {INERTIA_FLOOR:e} of the largest raised to it)",
                    self.link_at(&l.name),
                    fixed[0],
                    fixed[1],
                    fixed[2]
                ));
                let v = eig.eigenvectors;
                inertia.inertia_com = v * Mat3::from_diagonal(&fixed) * v.transpose();
            }
            // Principal moments of a real body obey the triangle inequality.
            let e = inertia.inertia_com.symmetric_eigenvalues();
            let (a, b, c) = (e[0].max(0.0), e[1].max(0.0), e[2].max(0.0));
            let tol = 1e-9 * largest;
            if a + b < c - tol || b + c < a - tol || a + c < b - tol {
                self.warnings.push(format!(
                    "{}: link '{}': principal moments {a:.3e}, {b:.3e}, {c:.3e} break the \
                     triangle inequality: no real body has this inertia",
                    self.file, l.name
                ));
            }
            self.inertias.push(inertia);
        }
        Ok(())
    }

    /// `file:line: link 'name'`, for warnings.
    fn link_at(&self, link: &str) -> String {
        match self.lines.links.get(link) {
            Some(l) => format!("{}:{l}: link '{link}'", self.file),
            None => format!("{}: link '{link}'", self.file),
        }
    }

    fn collisions(&mut self, link_frame: &[usize]) -> Vec<Collision> {
        let mut out = Vec::new();
        let mut unresolved: Vec<String> = Vec::new();
        for (li, l) in self.robot.links.iter().enumerate() {
            for c in &l.collision {
                let shape = match &c.geometry {
                    urdf_rs::Geometry::Box { size } => Shape::Primitive(Solid::Box {
                        size: Vec3::from(size.0),
                    }),
                    urdf_rs::Geometry::Cylinder { radius, length } => {
                        Shape::Primitive(Solid::Cylinder {
                            radius: *radius,
                            length: *length,
                        })
                    }
                    urdf_rs::Geometry::Capsule { radius, length } => {
                        Shape::Primitive(Solid::Capsule {
                            radius: *radius,
                            length: *length,
                        })
                    }
                    urdf_rs::Geometry::Sphere { radius } => {
                        Shape::Primitive(Solid::Sphere { radius: *radius })
                    }
                    urdf_rs::Geometry::Mesh { filename, scale } => {
                        let path = self.opts.package_paths.resolve(filename, &self.dir);
                        if path.is_none() {
                            unresolved.push(format!("{filename} (link '{}')", l.name));
                        }
                        Shape::Mesh {
                            uri: filename.clone(),
                            path,
                            scale: scale.map(|s| Vec3::from(s.0)).unwrap_or(Vec3::repeat(1.0)),
                        }
                    }
                };
                out.push(Collision {
                    frame: link_frame[li],
                    origin: Pose::from_xyz_rpy(c.origin.xyz.0, c.origin.rpy.0),
                    shape,
                });
            }
        }
        if !unresolved.is_empty() {
            let searched = if self.opts.package_paths.dirs.is_empty() {
                "no --package-path given and ROS_PACKAGE_PATH is empty".to_string()
            } else {
                format!(
                    "searched {}",
                    self.opts
                        .package_paths
                        .dirs
                        .iter()
                        .map(|d| d.display().to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            };
            let shown: Vec<&str> = unresolved.iter().take(3).map(String::as_str).collect();
            self.warnings.push(format!(
                "{}: {} collision mesh(es) not found ({searched}): {}{}",
                self.file,
                unresolved.len(),
                shown.join(", "),
                if unresolved.len() > 3 { ", …" } else { "" }
            ));
        }
        out
    }
}

/// The links' tree: each link's parent joint and child joints (file order), and the root.
struct Tree<'a> {
    link_index: BTreeMap<&'a str, usize>,
    parent_joint: Vec<Option<usize>>,
    child_joints: Vec<Vec<usize>>,
    root: usize,
}

/// How the tree is attached: joints merged into their parent, and whether the root floats.
struct Base {
    treat_as_fixed: Vec<bool>,
    root_floats: bool,
}

/// The model's bodies and frames, and where each link and joint went.
struct Skeleton {
    bodies: Vec<Body>,
    frames: Vec<Frame>,
    link_frame: Vec<usize>,
    body_of_joint: Vec<Option<usize>>,
}

/// The body that a movable joint `j` moves: its child link, placed at `origin` in `parent`.
fn moving_body(
    j: &urdf_rs::Joint,
    inertia: RigidInertia,
    parent: Option<usize>,
    origin: Pose,
) -> Body {
    let axis = Vec3::from(j.axis.xyz.0).normalize();
    let (joint_type, motion) = match j.joint_type {
        urdf_rs::JointType::Revolute => (JointType::Revolute, JointMotion::Revolute { axis }),
        urdf_rs::JointType::Continuous => (JointType::Continuous, JointMotion::Revolute { axis }),
        urdf_rs::JointType::Prismatic => (JointType::Prismatic, JointMotion::Prismatic { axis }),
        urdf_rs::JointType::Floating => (JointType::Floating, JointMotion::Free),
        _ => unreachable!("rejected in prevalidate"),
    };
    // Continuous joints have no position limit; effort/velocity still apply when given
    // (0 in a URDF means "not given" in practice).
    let given = |x: f64| if x > 0.0 { x } else { f64::INFINITY };
    let limits = match joint_type {
        JointType::Revolute | JointType::Prismatic => JointLimits {
            lower: j.limit.lower,
            upper: j.limit.upper,
            effort: j.limit.effort,
            velocity: j.limit.velocity,
        },
        JointType::Continuous => JointLimits {
            effort: given(j.limit.effort),
            velocity: given(j.limit.velocity),
            ..JointLimits::NONE
        },
        JointType::Floating => JointLimits::NONE,
    };
    let (damping, friction) = j
        .dynamics
        .as_ref()
        .map(|d| (d.damping, d.friction))
        .unwrap_or((0.0, 0.0));
    Body {
        link: j.child.link.clone(),
        joint: j.name.clone(),
        joint_type,
        motion,
        parent,
        tree: origin,
        inertia,
        idx_q: 0,
        idx_v: 0,
        limits,
        damping,
        friction,
        armature: 0.0,
        children: Vec::new(),
    }
}

/// q/v layout: floating base first, then movable joints in URDF file order.
fn q_layout(
    robot: &urdf_rs::Robot,
    sk: &mut Skeleton,
    root_floats: bool,
) -> (Vec<usize>, usize, usize) {
    let bodies = &mut sk.bodies;
    let mut joint_order: Vec<usize> = Vec::new();
    if root_floats {
        joint_order.push(0);
    }
    let movable = || (0..robot.joints.len()).filter_map(|ji| sk.body_of_joint[ji]);
    joint_order.extend(movable().filter(|&b| bodies[b].motion == JointMotion::Free));
    joint_order.extend(movable().filter(|&b| bodies[b].motion != JointMotion::Free));
    let (mut nq, mut nv) = (0, 0);
    for &b in &joint_order {
        bodies[b].idx_q = nq;
        bodies[b].idx_v = nv;
        nq += bodies[b].nq();
        nv += bodies[b].nv();
    }
    (joint_order, nq, nv)
}
