//! The node's DDS side: the ROS 2 context on a domain, the node with its declared parameters,
//! and every publisher and subscription, named.

use super::params::{check_parameter, Params};
use super::NodeError;
use crate::ros::msg::{
    Clock, CollisionObject, ContactArray, Float64MultiArray, JointState, LinkWrenchArray,
    MarkerArray, TFMessage,
};
use crate::ros::record::Qos;
use crate::ros::session::Input;
use ros2_client::qos::{Durability, History, Reliability, WhenFull};
use ros2_client::{
    Context, ContextOptions, MessageTypeName, Name, Node, NodeName, NodeOptions, ParameterValue,
    Publisher, QosProfile, Subscription,
};
use std::sync::mpsc::{Receiver, Sender};
use std::sync::Arc;

pub fn qos(q: Qos) -> QosProfile {
    let r = if q.reliable {
        Reliability::Reliable {
            when_full: WhenFull::DEFAULT,
        }
    } else {
        Reliability::BestEffort
    };
    QosProfile::publisher_default()
        .reliability(r)
        .durability(if q.transient_local {
            Durability::TransientLocal
        } else {
            Durability::Volatile
        })
        .history(History::KeepLast {
            depth: q.depth as usize,
        })
}

fn dds(what: &str) -> impl Fn(String) -> NodeError + '_ {
    move |e| NodeError::Dds(format!("{what}: {e}"))
}

/// A ROS 2 context on `domain` (on the loopback interface only, for tests: nothing leaves the
/// machine).
pub fn context(domain: u16, loopback: bool) -> Result<Context, NodeError> {
    if loopback {
        let dp = ros2_client::dds::rustdds::DomainParticipantBuilder::new(domain)
            .with_only_networks([std::net::IpAddr::from([127, 0, 0, 1])])
            .build()
            .map_err(|e| dds("DDS participant")(format!("{e:?}")))?;
        Context::from_domain_participant(dp)
    } else {
        Context::with_options(ContextOptions::new().domain_id(domain))
    }
    .map_err(|e| dds("ROS 2 context")(format!("{e:?}")))
}

/// The node's topics: what it publishes and what it takes.
pub(super) struct Io {
    pub(super) node: Node,
    pub(super) clock: Publisher<Clock>,
    pub(super) joint_states: Publisher<JointState>,
    pub(super) tf: Publisher<TFMessage>,
    pub(super) tf_static: Publisher<TFMessage>,
    pub(super) contacts: Publisher<ContactArray>,
    pub(super) wrenches: Publisher<LinkWrenchArray>,
    /// Shared with the skin thread, which publishes on it.
    pub(super) skin: Arc<Publisher<MarkerArray>>,
    joint_commands: Subscription<JointState>,
    effort_commands: Subscription<Float64MultiArray>,
    collision_objects: Subscription<CollisionObject>,
}

impl Io {
    /// The node (named and namespaced as `params` say) with its parameters declared (their
    /// changes go to `changes`, for the physics loop), its parameter services spinning on a
    /// thread of their own, and its topics.
    /// The node's publishers and subscriptions on `node`; `pending` holds the parameter sets
    /// of the declared values, which are in force already.
    pub(super) fn new(
        mut node: Node,
        pending: &Receiver<(String, ParameterValue)>,
    ) -> Result<Io, NodeError> {
        // ros2-client runs the set action for the declared values too: those are in force.
        while pending.try_recv().is_ok() {}
        // The parameter services (ros2 param list/get/set) run on the node's spinner.
        let spinner = node
            .spinner()
            .map_err(|e| dds("ROS 2 node spinner")(format!("{e:?}")))?;
        std::thread::spawn(move || {
            let _ = futures::executor::block_on(spinner.spin());
        });
        let topic = |name: &str, pkg: &str, ty: &str, q: Qos| {
            let (ns, base) = match name.rsplit_once('/') {
                Some((ns, base)) => (format!("/{ns}"), base),
                None => ("/".to_string(), name),
            };
            let n = Name::new(&ns, base)
                .map_err(|e| NodeError::Setup(format!("topic {name}: {e:?}")))?;
            node.create_topic(&n, MessageTypeName::new(pkg, ty), &qos(q))
                .map_err(|e| dds("topic")(format!("{name}: {e:?}")))
        };
        // (name, package, type, QoS) of every topic, publishers first.
        let [t_clock, t_js, t_tf, t_tf_static, t_contacts, t_wrenches, t_cmd, t_eff, t_obj, t_skin] =
            [
                ("clock", "rosgraph_msgs", "Clock", Qos::CLOCK),
                ("joint_states", "sensor_msgs", "JointState", Qos::DEFAULT),
                ("tf", "tf2_msgs", "TFMessage", Qos::TF),
                ("tf_static", "tf2_msgs", "TFMessage", Qos::TF_STATIC),
                ("contacts", "soft_skin_msgs", "ContactArray", Qos::DEFAULT),
                (
                    "contact_wrenches",
                    "soft_skin_msgs",
                    "LinkWrenchArray",
                    Qos::DEFAULT,
                ),
                ("joint_commands", "sensor_msgs", "JointState", Qos::DEFAULT),
                (
                    "effort_controller/commands",
                    "std_msgs",
                    "Float64MultiArray",
                    Qos::DEFAULT,
                ),
                (
                    "collision_object",
                    "moveit_msgs",
                    "CollisionObject",
                    Qos::DEFAULT,
                ),
                ("skin", "visualization_msgs", "MarkerArray", Qos::DEFAULT),
            ]
            .map(|(name, pkg, ty, q)| topic(name, pkg, ty, q));
        let (t_clock, t_js, t_tf, t_tf_static, t_contacts, t_wrenches) = (
            t_clock?,
            t_js?,
            t_tf?,
            t_tf_static?,
            t_contacts?,
            t_wrenches?,
        );
        let (t_cmd, t_eff, t_obj, t_skin) = (t_cmd?, t_eff?, t_obj?, t_skin?);
        let pe = |e| dds("publisher")(format!("{e:?}"));
        let se = |e| dds("subscription")(format!("{e:?}"));
        let d = Some(qos(Qos::DEFAULT));
        Ok(Io {
            clock: node
                .create_publisher(&t_clock, Some(qos(Qos::CLOCK)))
                .map_err(pe)?,
            joint_states: node.create_publisher(&t_js, d.clone()).map_err(pe)?,
            tf: node
                .create_publisher(&t_tf, Some(qos(Qos::TF)))
                .map_err(pe)?,
            tf_static: node
                .create_publisher(&t_tf_static, Some(qos(Qos::TF_STATIC)))
                .map_err(pe)?,
            contacts: node.create_publisher(&t_contacts, d.clone()).map_err(pe)?,
            wrenches: node.create_publisher(&t_wrenches, d.clone()).map_err(pe)?,
            joint_commands: node.create_subscription(&t_cmd, d.clone()).map_err(se)?,
            effort_commands: node.create_subscription(&t_eff, d.clone()).map_err(se)?,
            collision_objects: node.create_subscription(&t_obj, d.clone()).map_err(se)?,
            skin: Arc::new(node.create_publisher(&t_skin, d).map_err(pe)?),
            node,
        })
    }

    /// Whether anyone subscribes to a 100 Hz output topic.
    pub(super) fn outputs_wanted(&self) -> bool {
        let n = &self.node;
        self.joint_states.get_subscription_count(n) > 0
            || self.tf.get_subscription_count(n) > 0
            || self.contacts.get_subscription_count(n) > 0
            || self.wrenches.get_subscription_count(n) > 0
    }

    pub(super) fn skin_wanted(&self) -> bool {
        self.skin.get_subscription_count(&self.node) > 0
    }

    /// Every message received since the last call, in `out`: joint commands, then effort
    /// arrays, then collision objects (each topic in arrival order).
    pub(super) fn take_inputs(&self, out: &mut Vec<Input>, warn: &mut dyn FnMut(String)) {
        take_all(
            &self.joint_commands,
            "/joint_commands",
            out,
            Input::JointCommands,
            warn,
        );
        take_all(
            &self.effort_commands,
            "/effort_controller/commands",
            out,
            Input::EffortCommands,
            warn,
        );
        take_all(
            &self.collision_objects,
            "/collision_object",
            out,
            Input::CollisionObject,
            warn,
        );
    }
}

/// Every message waiting on `sub`, into `out`; an unreadable one (garbage, a truncated CDR
/// payload) is a warning naming the topic, and the rest of the queue waits for the next step.
fn take_all<M: 'static + serde::de::DeserializeOwned>(
    sub: &Subscription<M>,
    topic: &str,
    out: &mut Vec<Input>,
    wrap: fn(M) -> Input,
    warn: &mut dyn FnMut(String),
) {
    loop {
        match sub.take() {
            Ok(Some((m, _))) => out.push(wrap(m)),
            Ok(None) => break,
            Err(e) => {
                warn(format!("{topic}: unreadable message: {e:?}"));
                break;
            }
        }
    }
}

/// The ROS 2 node with its parameters declared; a parameter set is checked, then sent on
/// `changes` for the physics loop to apply between steps.
pub(super) fn ros_node(
    context: &Context,
    params: &Params,
    dt: f64,
    gravity: [f64; 3],
    record_path: &str,
    changes: Sender<(String, ParameterValue)>,
) -> Result<Node, NodeError> {
    let record_str = record_path.to_string();
    let node = context
        .new_node(
            NodeName::new(&params.namespace, &params.node_name)
                .map_err(|e| NodeError::Setup(format!("node name/namespace: {e:?}")))?,
            NodeOptions::new()
                .enable_rosout(true)
                .declare_parameter("rate_hz", ParameterValue::Double(1.0 / dt))
                .declare_parameter(
                    "publish_rate_hz",
                    ParameterValue::Double(params.publish_rate_hz),
                )
                .declare_parameter("skin_rate_hz", ParameterValue::Double(params.skin_rate_hz))
                .declare_parameter(
                    "realtime_factor",
                    ParameterValue::Double(params.realtime_factor),
                )
                .declare_parameter(
                    "command_timeout_s",
                    ParameterValue::Double(params.command_timeout_s),
                )
                .declare_parameter("gravity", ParameterValue::DoubleArray(gravity.to_vec()))
                .declare_parameter("record_path", ParameterValue::String(record_str.clone()))
                .parameter_validator(Box::new(move |n, v| check_parameter(n, v, &record_str)))
                .parameter_set_action(Box::new(move |name, value| {
                    // The physics loop applies it between steps.
                    changes
                        .send((name.to_string(), value.clone()))
                        .map_err(|_| "the node is stopping".to_string())
                })),
        )
        .map_err(|e| dds("ROS 2 node")(format!("{e:?}")))?;
    let _ = node.set_parameter("use_sim_time", ParameterValue::Boolean(params.use_sim_time));
    Ok(node)
}
