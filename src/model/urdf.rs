//! URDF → [`Model`]: parse (urdf-rs), validate what urdf-rs lets through, merge fixed joints.
//!
//! urdf-rs accepts silently a missing `<inertial>`, a joint naming a missing link, a revolute
//! joint without `<limit>` and NaN numbers, so the document is also read with roxmltree to
//! check those and to name the line of each element in error messages.

use super::{
    Body, Collision, Frame, JointLimits, JointMotion, JointType, Model, PackagePaths, Shape,
};
use crate::collision::Solid;
use crate::dynamics::spatial::{Mat3, Pose, RigidInertia, Vec3};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// How the root of the tree is attached to the world.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BaseMode {
    /// Fixed, unless the URDF itself has a `floating` joint from a massless root (`world`).
    #[default]
    Auto,
    /// Fixed to the world; a URDF `floating` joint is then locked, with a warning.
    Fixed,
    /// The root floats with 6 DOF (a joint named `root_joint` when the URDF has none).
    Floating,
}

#[derive(Clone, Debug, Default)]
pub struct LoadOptions {
    pub base: BaseMode,
    pub package_paths: PackagePaths,
}

/// A loaded model and what the user should be told about it.
#[derive(Clone, Debug)]
pub struct Loaded {
    pub model: Model,
    pub warnings: Vec<String>,
}

/// Errors name the file, the element (with its line) and what is wrong.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    #[error("{file}: cannot read the URDF: {source}")]
    Io {
        file: String,
        source: std::io::Error,
    },
    #[error("{file}:{line}:{col}: malformed XML: {msg}")]
    Xml {
        file: String,
        line: u32,
        col: u32,
        msg: String,
    },
    #[error("{file}{at}: {what}: {msg}")]
    Invalid {
        file: String,
        at: String,
        what: String,
        msg: String,
    },
}

pub fn load_urdf(path: &Path, opts: &LoadOptions) -> Result<Loaded, ModelError> {
    let text = std::fs::read_to_string(path).map_err(|e| ModelError::Io {
        file: path.display().to_string(),
        source: e,
    })?;
    load_urdf_str(&text, path, opts)
}

/// Load from a string; `path` names the file in messages and anchors relative mesh paths.
pub fn load_urdf_str(text: &str, path: &Path, opts: &LoadOptions) -> Result<Loaded, ModelError> {
    let file = path.display().to_string();
    let doc = roxmltree::Document::parse(text).map_err(|e| {
        let p = e.pos();
        ModelError::Xml {
            file: file.clone(),
            line: p.row,
            col: p.col,
            msg: e.to_string(),
        }
    })?;
    let lines = prevalidate(&doc, &file)?;
    let robot = urdf_rs::read_from_string(text).map_err(|e| ModelError::Invalid {
        file: file.clone(),
        at: String::new(),
        what: "robot".into(),
        msg: format!("urdf-rs could not read it: {e}"),
    })?;
    Builder {
        file,
        dir: path.parent().map(Path::to_path_buf).unwrap_or_default(),
        lines,
        robot: &robot,
        opts,
        warnings: Vec::new(),
    }
    .build()
}

/// Line numbers of `link` and `joint` elements, by name.
#[derive(Default)]
struct Lines {
    links: BTreeMap<String, u32>,
    joints: BTreeMap<String, u32>,
}

const NUMERIC_ATTRS: &[&str] = &[
    "xyz",
    "rpy",
    "quat_xyzw",
    "value",
    "ixx",
    "ixy",
    "ixz",
    "iyy",
    "iyz",
    "izz",
    "lower",
    "upper",
    "effort",
    "velocity",
    "damping",
    "friction",
    "radius",
    "length",
    "size",
    "scale",
    "multiplier",
    "offset",
];

fn line_of(doc: &roxmltree::Document, n: &roxmltree::Node) -> u32 {
    doc.text_pos_at(n.range().start).row
}

/// Structural checks on the raw XML, before urdf-rs (which would accept these silently).
fn prevalidate(doc: &roxmltree::Document, file: &str) -> Result<Lines, ModelError> {
    let invalid = |line: u32, what: String, msg: String| ModelError::Invalid {
        file: file.to_string(),
        at: format!(":{line}"),
        what,
        msg,
    };
    let root = doc.root_element();
    if root.tag_name().name() != "robot" {
        return Err(invalid(
            line_of(doc, &root),
            format!("<{}>", root.tag_name().name()),
            "the top element of a URDF must be <robot>".into(),
        ));
    }
    // NaN or infinity in any numeric attribute (infinity is allowed in <limit>: no limit).
    for n in root.descendants().filter(|n| n.is_element()) {
        for a in n.attributes() {
            if !NUMERIC_ATTRS.contains(&a.name()) {
                continue;
            }
            for tok in a.value().split_whitespace() {
                match tok.parse::<f64>() {
                    Ok(x) if x.is_nan() || (x.is_infinite() && n.tag_name().name() != "limit") => {
                        return Err(invalid(
                            line_of(doc, &n),
                            format!("<{} {}=\"{}\">", n.tag_name().name(), a.name(), a.value()),
                            format!("{tok} is not a finite number"),
                        ));
                    }
                    Ok(_) => {}
                    Err(_) => {
                        return Err(invalid(
                            line_of(doc, &n),
                            format!("<{} {}=\"{}\">", n.tag_name().name(), a.name(), a.value()),
                            format!("'{tok}' is not a number"),
                        ));
                    }
                }
            }
        }
    }
    let mut lines = Lines::default();
    for n in root.children().filter(|n| n.has_tag_name("link")) {
        let line = line_of(doc, &n);
        let Some(name) = n.attribute("name") else {
            return Err(invalid(line, "<link>".into(), "has no name".into()));
        };
        if lines.links.insert(name.to_string(), line).is_some() {
            return Err(invalid(
                line,
                format!("link '{name}'"),
                "a link of this name is defined twice".into(),
            ));
        }
    }
    for n in root.children().filter(|n| n.has_tag_name("joint")) {
        let line = line_of(doc, &n);
        let Some(name) = n.attribute("name") else {
            return Err(invalid(line, "<joint>".into(), "has no name".into()));
        };
        let what = format!("joint '{name}'");
        if lines.joints.insert(name.to_string(), line).is_some() {
            return Err(invalid(
                line,
                what,
                "a joint of this name is defined twice".into(),
            ));
        }
        let ty = n.attribute("type").unwrap_or("");
        match ty {
            "revolute" | "continuous" | "prismatic" | "fixed" | "floating" => {}
            "planar" => {
                return Err(invalid(
                    line,
                    what,
                    "planar joints are not supported (model it as two prismatic joints and a \
                     revolute one)"
                        .into(),
                ))
            }
            other => {
                return Err(invalid(
                    line,
                    what,
                    format!(
                        "unknown joint type '{other}' (expected revolute, continuous, prismatic, \
                         fixed or floating)"
                    ),
                ))
            }
        }
        for side in ["parent", "child"] {
            let el = n.children().find(|c| c.has_tag_name(side));
            let link = el.and_then(|e| e.attribute("link"));
            match link {
                None => {
                    return Err(invalid(line, what, format!("has no <{side} link=\"…\"/>")));
                }
                Some(l) if !lines.links.contains_key(l) => {
                    return Err(invalid(
                        line,
                        what,
                        format!("its {side} link '{l}' is not defined in this URDF"),
                    ));
                }
                _ => {}
            }
        }
        if (ty == "revolute" || ty == "prismatic") && !n.children().any(|c| c.has_tag_name("limit"))
        {
            return Err(invalid(
                line,
                what,
                format!("a {ty} joint needs a <limit> (the URDF spec and urdfdom require one)"),
            ));
        }
    }
    Ok(lines)
}

struct Builder<'a> {
    file: String,
    dir: PathBuf,
    lines: Lines,
    robot: &'a urdf_rs::Robot,
    opts: &'a LoadOptions,
    warnings: Vec<String>,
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

fn joint_pose(j: &urdf_rs::Joint) -> Pose {
    Pose::from_xyz_rpy(j.origin.xyz.0, j.origin.rpy.0)
}

impl Builder<'_> {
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

    fn build(mut self) -> Result<Loaded, ModelError> {
        let robot = self.robot;
        let link_index: BTreeMap<&str, usize> = robot
            .links
            .iter()
            .enumerate()
            .map(|(i, l)| (l.name.as_str(), i))
            .collect();
        self.check_inertials()?;

        // Tree structure: each link is the child of at most one joint; exactly one root.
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
            return Err(ModelError::Invalid {
                file: self.file.clone(),
                at: String::new(),
                what: format!("robot '{}'", robot.name),
                msg: "has no links".into(),
            });
        }
        if roots.is_empty() {
            return Err(ModelError::Invalid {
                file: self.file.clone(),
                at: String::new(),
                what: format!("robot '{}'", robot.name),
                msg: "has no root link: its joints form a cycle".into(),
            });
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
        let root = roots[0];

        // Joints checked once, in file order.
        for j in &robot.joints {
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
                && link_index[j.parent.link.as_str()] != root
            {
                return Err(self.joint_err(
                    &j.name,
                    "a floating joint is supported only from the root link (a free base)",
                ));
            }
        }

        // The base: which link floats, if any.
        let floating_joint = child_joints[root]
            .iter()
            .copied()
            .find(|&ji| robot.joints[ji].joint_type == urdf_rs::JointType::Floating);
        if let Some(fj) = floating_joint {
            if child_joints[root].len() > 1 || robot.links[root].inertial.mass.value > 0.0 {
                return Err(self.joint_err(
                    &robot.joints[fj].name,
                    "a floating joint must be the only joint of a massless root link (`world`)",
                ));
            }
        }
        let mode = self.opts.base;
        let mut treat_as_fixed = vec![false; robot.joints.len()];
        for (ji, j) in robot.joints.iter().enumerate() {
            if j.joint_type == urdf_rs::JointType::Fixed {
                treat_as_fixed[ji] = true;
            }
        }
        if let (Some(fj), BaseMode::Fixed) = (floating_joint, mode) {
            treat_as_fixed[fj] = true;
            self.warnings.push(format!(
                "{}: joint '{}': floating joint locked (fixed base requested)",
                self.file, robot.joints[fj].name
            ));
        }

        // Depth-first from the root, children in file order: parents before children.
        let mut bodies: Vec<Body> = Vec::new();
        let mut frames: Vec<Frame> = Vec::new();
        let mut link_frame: Vec<usize> = vec![usize::MAX; robot.links.len()];
        let mut body_of_joint: Vec<Option<usize>> = vec![None; robot.joints.len()];
        // (link, body it belongs to, placement of the link frame in that body)
        // (link, body it belongs to, its placement in that body, parent frame, joint origin)
        let mut stack: Vec<(usize, Option<usize>, Pose, Option<usize>, Pose)> = Vec::new();
        let root_floats = mode == BaseMode::Floating && floating_joint.is_none();
        if root_floats {
            bodies.push(Body {
                link: robot.links[root].name.clone(),
                joint: "root_joint".into(),
                joint_type: JointType::Floating,
                motion: JointMotion::Free,
                parent: None,
                tree: Pose::IDENTITY,
                inertia: rigid_inertia(&robot.links[root]),
                idx_q: 0,
                idx_v: 0,
                limits: JointLimits::NONE,
                damping: 0.0,
                friction: 0.0,
                children: Vec::new(),
            });
            stack.push((root, Some(0), Pose::IDENTITY, None, Pose::IDENTITY));
        } else {
            stack.push((root, None, Pose::IDENTITY, None, Pose::IDENTITY));
        }
        let mut visited = 0usize;
        while let Some((li, body, placement, parent_frame, joint_origin)) = stack.pop() {
            visited += 1;
            let this_frame = frames.len();
            link_frame[li] = this_frame;
            frames.push(Frame {
                name: robot.links[li].name.clone(),
                body,
                placement,
                inertia: rigid_inertia(&robot.links[li]),
                parent: parent_frame,
                joint_origin,
            });
            // Reverse so that the stack pops children in file order.
            for &ji in child_joints[li].iter().rev() {
                let j = &robot.joints[ji];
                let c = link_index[j.child.link.as_str()];
                let origin = placement.compose(&joint_pose(j));
                if treat_as_fixed[ji] {
                    if let Some(b) = body {
                        let add = rigid_inertia(&robot.links[c]).transformed(&origin);
                        bodies[b].inertia = bodies[b].inertia.add(&add);
                    }
                    stack.push((c, body, origin, Some(this_frame), joint_pose(j)));
                    continue;
                }
                let axis = Vec3::from(j.axis.xyz.0).normalize();
                let (joint_type, motion) = match j.joint_type {
                    urdf_rs::JointType::Revolute => {
                        (JointType::Revolute, JointMotion::Revolute { axis })
                    }
                    urdf_rs::JointType::Continuous => {
                        (JointType::Continuous, JointMotion::Revolute { axis })
                    }
                    urdf_rs::JointType::Prismatic => {
                        (JointType::Prismatic, JointMotion::Prismatic { axis })
                    }
                    urdf_rs::JointType::Floating => (JointType::Floating, JointMotion::Free),
                    _ => unreachable!("rejected in prevalidate"),
                };
                let limits = match joint_type {
                    JointType::Revolute | JointType::Prismatic => JointLimits {
                        lower: j.limit.lower,
                        upper: j.limit.upper,
                        effort: j.limit.effort,
                        velocity: j.limit.velocity,
                    },
                    // Continuous joints have no position limit; effort/velocity still apply
                    // when given (0 in a URDF means "not given" in practice).
                    JointType::Continuous => JointLimits {
                        effort: if j.limit.effort > 0.0 {
                            j.limit.effort
                        } else {
                            f64::INFINITY
                        },
                        velocity: if j.limit.velocity > 0.0 {
                            j.limit.velocity
                        } else {
                            f64::INFINITY
                        },
                        ..JointLimits::NONE
                    },
                    JointType::Floating => JointLimits::NONE,
                };
                let (damping, friction) = j
                    .dynamics
                    .as_ref()
                    .map(|d| (d.damping, d.friction))
                    .unwrap_or((0.0, 0.0));
                let bi = bodies.len();
                bodies.push(Body {
                    link: j.child.link.clone(),
                    joint: j.name.clone(),
                    joint_type,
                    motion,
                    parent: body,
                    tree: origin,
                    inertia: rigid_inertia(&robot.links[c]),
                    idx_q: 0,
                    idx_v: 0,
                    limits,
                    damping,
                    friction,
                    children: Vec::new(),
                });
                if let Some(p) = body {
                    bodies[p].children.push(bi);
                }
                body_of_joint[ji] = Some(bi);
                stack.push((c, Some(bi), Pose::IDENTITY, Some(this_frame), joint_pose(j)));
            }
        }
        debug_assert_eq!(visited, robot.links.len());
        // A DFS with a stack visits a parent's children after the parent, but sibling subtrees
        // may interleave; the parent-before-child order is what ABA needs, and holds.

        // q/v layout: floating base first, then movable joints in URDF file order.
        let mut joint_order: Vec<usize> = Vec::new();
        if root_floats {
            joint_order.push(0);
        }
        let free_first: Vec<usize> = robot
            .joints
            .iter()
            .enumerate()
            .filter_map(|(ji, _)| body_of_joint[ji])
            .filter(|&b| bodies[b].motion == JointMotion::Free)
            .collect();
        joint_order.extend(free_first);
        for (ji, _) in robot.joints.iter().enumerate() {
            if let Some(b) = body_of_joint[ji] {
                if bodies[b].motion != JointMotion::Free {
                    joint_order.push(b);
                }
            }
        }
        let (mut nq, mut nv) = (0, 0);
        for &b in &joint_order {
            bodies[b].idx_q = nq;
            bodies[b].idx_v = nv;
            nq += bodies[b].nq();
            nv += bodies[b].nv();
        }

        // Pinocchio's joint order: depth-first, child joints sorted by name.
        let mut pinocchio_order = Vec::new();
        if root_floats {
            pinocchio_order.push(0);
        }
        let mut st = vec![root];
        while let Some(li) = st.pop() {
            let mut kids = child_joints[li].clone();
            kids.sort_by(|&a, &b| {
                robot.joints[a]
                    .name
                    .as_bytes()
                    .cmp(robot.joints[b].name.as_bytes())
            });
            let mut push_links = Vec::new();
            for ji in kids {
                push_links.push(link_index[robot.joints[ji].child.link.as_str()]);
            }
            // Pinocchio recurses into each child before the next sibling.
            for &c in push_links.iter().rev() {
                st.push(c);
            }
            if let Some(ji) = parent_joint[li] {
                if let Some(b) = body_of_joint[ji] {
                    pinocchio_order.push(b);
                }
            }
        }

        // Leaves that move must carry mass, or their joint has nothing to accelerate.
        for b in &bodies {
            if b.children.is_empty() && b.inertia.mass <= 0.0 {
                return Err(self.link_err(
                    &b.link,
                    format!(
                        "moves on joint '{}' but it and the links fixed to it have no mass \
                         (add an <inertial> with mass > 0)",
                        b.joint
                    ),
                ));
            }
        }

        let collisions = self.collisions(&link_frame);
        let mut model = Model {
            name: robot.name.clone(),
            source: PathBuf::from(&self.file),
            bodies,
            frames,
            collisions,
            nq,
            nv,
            gravity: Vec3::new(0.0, 0.0, -9.81),
            joint_damping: true,
            friction_velocity: 1e-3,
            joint_order,
            pinocchio_order,
            flesh: Default::default(),
        };
        // Every joint must see some inertia along its motion, or ABA divides by zero.
        if let Some((b, d)) = crate::dynamics::aba::singular_joint(&model) {
            let body = &model.bodies[b];
            if body.motion == JointMotion::Free {
                return Err(self.joint_err(
                    &body.joint,
                    format!(
                        "the floating base '{}' and what it carries have a singular inertia: some \
                         motion of the base moves no mass (give the root link an <inertial>)",
                        body.link
                    ),
                ));
            }
            return Err(self.joint_err(
                &body.joint,
                format!(
                    "the links it moves have no inertia along its axis (articulated inertia {d:e} \
                     at the zero configuration)"
                ),
            ));
        }
        model.gravity = Vec3::new(0.0, 0.0, -9.81);
        Ok(Loaded {
            model,
            warnings: self.warnings,
        })
    }

    fn check_inertials(&mut self) -> Result<(), ModelError> {
        for l in &self.robot.links {
            let m = l.inertial.mass.value;
            if m < 0.0 {
                return Err(self.link_err(&l.name, format!("negative mass {m} kg")));
            }
            let i = rigid_inertia(l).inertia_com;
            let scale = i.abs().max().max(1e-300);
            let eig = i.symmetric_eigenvalues();
            let min = eig.min();
            if min < -1e-12 * scale {
                return Err(self.link_err(
                    &l.name,
                    format!(
                        "its inertia tensor is not positive semi-definite (eigenvalues {:.3e}, \
                         {:.3e}, {:.3e} kg·m²)",
                        eig[0], eig[1], eig[2]
                    ),
                ));
            }
            // Principal moments of a real body obey the triangle inequality.
            let (a, b, c) = (eig[0].max(0.0), eig[1].max(0.0), eig[2].max(0.0));
            let tol = 1e-9 * scale;
            if a + b < c - tol || b + c < a - tol || a + c < b - tol {
                self.warnings.push(format!(
                    "{}: link '{}': principal moments {a:.3e}, {b:.3e}, {c:.3e} break the \
                     triangle inequality: no real body has this inertia",
                    self.file, l.name
                ));
            }
        }
        Ok(())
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
