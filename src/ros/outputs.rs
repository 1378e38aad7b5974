//! What the simulation publishes, as ROS 2 messages built from a [`World`]: joint states, the
//! links' transforms, the contacts and the net contact wrench per link. The same builders serve
//! the node, `simulate --record` and `replay`.

use super::msg::*;
use super::record::{Channel, Qos, RecordError, Recorder, Sink};
use crate::dynamics::spatial::Vec3;
use crate::sim::world::World;

/// The world frame every pose is given in (REP 105's fixed frame of a simulation).
pub const WORLD_FRAME: &str = "world";

/// A link's frame name on /tf: the link's name, prefixed `<body>/` when the scene has several
/// bodies (five skittles share their link names).
pub fn link_frame(world: &World, body: usize, link: &str) -> String {
    if world.bodies.len() > 1 {
        format!("{}/{link}", world.bodies[body].name)
    } else {
        link.to_string()
    }
}

fn header(t: f64) -> Header {
    Header {
        stamp: Time::from_secs(t),
        frame_id: WORLD_FRAME.into(),
    }
}

/// Every 1-DOF joint: position, velocity and the torque applied over the last step (names
/// prefixed `<body>/` when there are several bodies).
pub fn joint_states(world: &World) -> JointState {
    let mut m = JointState {
        header: header(world.t),
        ..Default::default()
    };
    m.header.frame_id.clear();
    for (bi, b) in world.bodies.iter().enumerate() {
        for j in &b.model.bodies {
            if j.nv() != 1 {
                continue;
            }
            m.name.push(link_frame(world, bi, &j.joint));
            m.position.push(b.now.state.q[j.idx_q]);
            m.velocity.push(b.now.state.v[j.idx_v]);
            m.effort.push(b.applied[j.idx_v]);
        }
    }
    m
}

/// Whether URDF frame `f` of body `b` hangs on a fixed joint (or is a root fixed to the world):
/// its transform from its parent never changes, so it goes on /tf_static.
fn is_static(world: &World, b: usize, f: usize) -> bool {
    let frames = &world.bodies[b].model.frames;
    match frames[f].parent {
        Some(p) => frames[p].body == frames[f].body,
        None => frames[f].body.is_none(),
    }
}

/// Each link's transform from its parent link (from `world` for a root), as a tree: the moving
/// ones (`static_ == false`: movable joints, floating roots) for /tf, the fixed ones for
/// /tf_static.
pub fn transforms_of(world: &World, static_: bool) -> TFMessage {
    let mut m = TFMessage::default();
    for (bi, b) in world.bodies.iter().enumerate() {
        for (f, frame) in b.model.frames.iter().enumerate() {
            if is_static(world, bi, f) != static_ {
                continue;
            }
            let pose = b.frame_pose(f);
            let (parent, rel) = match frame.parent {
                Some(p) => (
                    link_frame(world, bi, &b.model.frames[p].name),
                    b.frame_pose(p).inverse().compose(&pose),
                ),
                None => (WORLD_FRAME.to_string(), pose),
            };
            m.transforms.push(TransformStamped {
                header: Header {
                    stamp: Time::from_secs(world.t),
                    frame_id: parent,
                },
                child_frame_id: link_frame(world, bi, &frame.name),
                transform: Transform {
                    translation: Vector3::from(&rel.trans),
                    rotation: Quaternion::from(&rel.rot),
                },
            });
        }
    }
    m
}

/// /tf: the links on movable joints and the floating roots.
pub fn transforms(world: &World) -> TFMessage {
    transforms_of(world, false)
}

/// /tf_static: the links on fixed joints and the roots fixed to the world (published once,
/// transient local).
pub fn static_transforms(world: &World) -> TFMessage {
    transforms_of(world, true)
}

/// Every contact, as each coated side feels it (a flesh–flesh contact appears once per side).
pub fn contacts(world: &World) -> ContactArray {
    let mut m = ContactArray {
        header: header(world.t),
        contacts: Vec::new(),
    };
    let link_of = |b: usize, e: usize| world.bodies[b].model.flesh.elements[e].link.clone();
    for c in &world.contacts {
        m.contacts.push(Contact {
            body: world.bodies[c.body].name.clone(),
            link: link_of(c.body, c.element),
            other_body: world.obstacles[c.obstacle].name.clone(),
            other_link: String::new(),
            position: Point::from(&c.point),
            normal: Vector3::from(&c.normal),
            depth: c.depth,
            force: Vector3::from(&c.force),
        });
    }
    for c in &world.flesh_contacts {
        let (b1, e1, _) = c.p;
        let (b2, e2) = c.q;
        for (me, mine, other, theirs, sign) in [(b1, e1, b2, e2, 1.0), (b2, e2, b1, e1, -1.0)] {
            m.contacts.push(Contact {
                body: world.bodies[me].name.clone(),
                link: link_of(me, mine),
                other_body: world.bodies[other].name.clone(),
                other_link: link_of(other, theirs),
                position: Point::from(&c.point),
                normal: Vector3::from(&(c.normal * sign)),
                depth: c.depth,
                force: Vector3::from(&(c.force * sign)),
            });
        }
    }
    m
}

/// The net contact wrench on each link in contact: force, and torque about the link frame's
/// origin, world frame. Links in the order of the contacts that first touch them.
pub fn contact_wrenches(world: &World) -> LinkWrenchArray {
    wrenches_of(world, &contacts(world))
}

/// The net wrench per link of the contacts `cs` (this step's, from [`contacts`]).
pub fn wrenches_of(world: &World, cs: &ContactArray) -> LinkWrenchArray {
    let mut m = LinkWrenchArray {
        header: cs.header.clone(),
        wrenches: Vec::new(),
    };
    for c in &cs.contacts {
        let Some(bi) = world.bodies.iter().position(|b| b.name == c.body) else {
            continue;
        };
        let b = &world.bodies[bi];
        let Some(f) = b.model.frame_index(&c.link) else {
            continue;
        };
        let origin = b.frame_pose(f).trans;
        let x = Vec3::new(c.position.x, c.position.y, c.position.z) - origin;
        let force = Vec3::new(c.force.x, c.force.y, c.force.z);
        let torque = x.cross(&force);
        let w = match m
            .wrenches
            .iter_mut()
            .find(|w| w.body == c.body && w.link == c.link)
        {
            Some(w) => w,
            None => {
                m.wrenches.push(LinkWrench {
                    body: c.body.clone(),
                    link: c.link.clone(),
                    wrench: Wrench::default(),
                });
                m.wrenches.last_mut().unwrap()
            }
        };
        w.wrench.force.x += force.x;
        w.wrench.force.y += force.y;
        w.wrench.force.z += force.z;
        w.wrench.torque.x += torque.x;
        w.wrench.torque.y += torque.y;
        w.wrench.torque.z += torque.z;
    }
    m
}

/// What the skin markers need of a world, apart from it (the node builds them on another
/// thread): per body its name and elements, and each element's /tf frame name.
#[derive(Clone)]
pub struct SkinSource {
    bodies: Vec<(String, Vec<crate::flesh::element::Element>, Vec<String>)>,
}

impl SkinSource {
    pub fn new(world: &World) -> SkinSource {
        SkinSource {
            bodies: world
                .bodies
                .iter()
                .enumerate()
                .map(|(bi, b)| {
                    let els = b.model.flesh.elements.clone();
                    let frames = els.iter().map(|e| link_frame(world, bi, &e.link)).collect();
                    (b.name.clone(), els, frames)
                })
                .collect(),
        }
    }

    /// The deformed skin at time `t` with each body's flesh lengths: one TRIANGLE_LIST marker
    /// per coated link, in the link's frame (RViz and Foxglove place it by /tf and draw it as
    /// is). `mesh` is scratch.
    pub fn markers(
        &self,
        t: f64,
        lengths: &[&[f64]],
        active: &[&[bool]],
        res: crate::flesh::skin::SkinResolution,
        mesh: &mut crate::flesh::skin::SkinMesh,
    ) -> MarkerArray {
        let mut m = MarkerArray::default();
        for (bi, ((name, els, frames), len)) in self.bodies.iter().zip(lengths).enumerate() {
            for (ei, e) in els.iter().enumerate() {
                // One marker per link: the resolution in use (numbered by the coarse one).
                if !active.get(bi).is_none_or(|a| a[ei]) {
                    continue;
                }
                mesh.clear();
                crate::flesh::skin::Surface {
                    element: e,
                    lengths: &len[e.offset..e.offset + e.cylinders()],
                }
                .tessellate(res, mesh);
                let mut points = Vec::with_capacity(3 * mesh.triangles.len());
                for tri in &mesh.triangles {
                    for &v in tri {
                        points.push(Point::from(&mesh.vertices[v as usize]));
                    }
                }
                m.markers.push(Marker {
                    header: Header {
                        stamp: Time::from_secs(t),
                        frame_id: frames[ei].clone(),
                    },
                    ns: name.clone(),
                    id: e.variant.primary(ei) as i32,
                    r#type: Marker::TRIANGLE_LIST,
                    scale: Vector3 {
                        x: 1.0,
                        y: 1.0,
                        z: 1.0,
                    },
                    color: ColorRGBA {
                        r: 0.93,
                        g: 0.72,
                        b: 0.6,
                        a: 1.0,
                    },
                    points,
                    ..Default::default()
                });
            }
        }
        m
    }
}

/// Everything the world publishes at one time, built once for the publishers and the recorder.
pub struct Snapshot {
    pub clock: Clock,
    pub joint_states: JointState,
    pub tf: TFMessage,
    pub contacts: ContactArray,
    pub wrenches: LinkWrenchArray,
}

impl Snapshot {
    pub fn of(world: &World) -> Snapshot {
        let contacts = contacts(world);
        Snapshot {
            clock: Clock {
                clock: Time::from_secs(world.t),
            },
            joint_states: joint_states(world),
            tf: transforms(world),
            wrenches: wrenches_of(world, &contacts),
            contacts,
        }
    }
}

/// The simulation's output topics in a recording.
pub struct RecordedOutputs {
    skin: Channel,
    /// The skin every `skin_stride`-th record (10 Hz at the default 100 Hz), and the count.
    skin_stride: u64,
    written: std::cell::Cell<u64>,
    skin_mesh: std::cell::RefCell<crate::flesh::skin::SkinMesh>,
    /// Made at the first skin written (the elements, once).
    skin_src: std::cell::OnceCell<SkinSource>,
    tf_static: Channel,
    static_written: std::cell::Cell<bool>,
    clock: Channel,
    joint_states: Channel,
    tf: Channel,
    contacts: Channel,
    wrenches: Channel,
}

impl RecordedOutputs {
    pub fn new(rec: &mut Recorder) -> Result<Self, RecordError> {
        Self::with_skin_every(rec, 10)
    }

    /// With the skin recorded every `skin_stride`-th time (0: never).
    pub fn with_skin_every(rec: &mut Recorder, skin_stride: u64) -> Result<Self, RecordError> {
        Ok(Self {
            skin: rec.channel("/skin", "visualization_msgs/msg/MarkerArray", Qos::DEFAULT)?,
            skin_stride,
            written: std::cell::Cell::new(0),
            skin_mesh: Default::default(),
            skin_src: std::cell::OnceCell::new(),
            tf_static: rec.channel("/tf_static", "tf2_msgs/msg/TFMessage", Qos::TF_STATIC)?,
            static_written: std::cell::Cell::new(false),
            clock: rec.channel("/clock", "rosgraph_msgs/msg/Clock", Qos::CLOCK)?,
            joint_states: rec.channel(
                "/joint_states",
                "sensor_msgs/msg/JointState",
                Qos::DEFAULT,
            )?,
            tf: rec.channel("/tf", "tf2_msgs/msg/TFMessage", Qos::TF)?,
            contacts: rec.channel("/contacts", "soft_skin_msgs/msg/ContactArray", Qos::DEFAULT)?,
            wrenches: rec.channel(
                "/contact_wrenches",
                "soft_skin_msgs/msg/LinkWrenchArray",
                Qos::DEFAULT,
            )?,
        })
    }

    /// The /skin channel (for a writer on another thread).
    pub fn skin_channel(&self) -> Channel {
        self.skin
    }

    /// Everything the world publishes now, logged at its sim time.
    pub fn write(&self, rec: &mut impl Sink, world: &World) -> Result<(), RecordError> {
        self.write_snapshot(rec, world, &Snapshot::of(world))
    }

    /// `snap` (the world's outputs now, already built), logged at the world's sim time.
    pub fn write_snapshot(
        &self,
        rec: &mut impl Sink,
        world: &World,
        snap: &Snapshot,
    ) -> Result<(), RecordError> {
        let ns = Time::from_secs(world.t).nanos();
        if !self.static_written.replace(true) {
            rec.write(self.tf_static, ns, &static_transforms(world))?;
        }
        rec.write(self.clock, ns, &snap.clock)?;
        rec.write(self.joint_states, ns, &snap.joint_states)?;
        rec.write(self.tf, ns, &snap.tf)?;
        rec.write(self.contacts, ns, &snap.contacts)?;
        let k = self.written.get();
        self.written.set(k + 1);
        if self.skin_stride > 0 && k % self.skin_stride == 0 {
            let lengths: Vec<&[f64]> = world
                .bodies
                .iter()
                .map(|b| &b.now.state.flesh.length[..])
                .collect();
            let active: Vec<&[bool]> = world.bodies.iter().map(|b| b.active()).collect();
            let m = self
                .skin_src
                .get_or_init(|| SkinSource::new(world))
                .markers(
                    world.t,
                    &lengths,
                    &active,
                    Default::default(),
                    &mut self.skin_mesh.borrow_mut(),
                );
            rec.write(self.skin, ns, &m)?;
        }
        rec.write(self.wrenches, ns, &snap.wrenches)
    }
}
