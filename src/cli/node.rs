//! `soft_skin node`: the simulation as a ROS 2 node (ros2-client over RustDDS, no ROS install).
//! A thin shell over the same world step as `simulate` and `replay`: commands in, states out.

use super::{runtime_error, warn_all, CliError};
use crate::ros::inputs::Commands;
use crate::ros::msg::{Clock, CollisionObject, Float64MultiArray, JointState, Time};
use crate::ros::objects::CollisionObjects;
use crate::ros::outputs::{self, RecordedOutputs};
use crate::ros::record::{Qos, RecordSender, Recorder, RecorderThread, Sink};
use anyhow::anyhow;
use clap::Args;
use ros2_client::qos::{Durability, History, Reliability, WhenFull};
use ros2_client::{
    Context, ContextOptions, MessageTypeName, Name, NodeName, NodeOptions, ParameterValue,
    Publisher, QosProfile,
};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

#[derive(Args, Debug)]
pub struct NodeArgs {
    /// The scene to simulate.
    #[arg(long, value_name = "FILE", required_unless_present = "urdf")]
    pub scene: Option<PathBuf>,
    /// Or one fixed-base robot, coated, with no obstacles.
    #[arg(long, value_name = "FILE", conflicts_with = "scene")]
    pub urdf: Option<PathBuf>,
    /// Record every subscribed and published topic to this MCAP file (rosbag2's layout).
    #[arg(long, value_name = "OUT.mcap")]
    pub record: Option<PathBuf>,
    /// Stop after this much sim time (default: run until SIGINT/SIGTERM).
    #[arg(long, value_name = "S")]
    pub duration: Option<f64>,
    /// DDS on the loopback interface only (tests; nothing leaves the machine).
    #[arg(long)]
    pub loopback: bool,
    /// ROS-style arguments: `--ros-args -p name:=value -r __node:=name -r __ns:=/ns`.
    #[arg(long = "ros-args", num_args = 0.., allow_hyphen_values = true, value_name = "ARGS")]
    pub ros_args: Vec<String>,
}

/// The node's parameters (`-p name:=value`), with their defaults.
#[derive(Clone, Debug)]
pub struct Params {
    pub rate_hz: f64,
    pub publish_rate_hz: f64,
    pub skin_rate_hz: f64,
    pub realtime_factor: f64,
    pub command_timeout_s: f64,
    pub use_sim_time: bool,
    pub record_path: String,
    /// Given with `-p gravity:=[x, y, z]`; else the scene's.
    pub gravity: Option<[f64; 3]>,
    pub node_name: String,
    pub namespace: String,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            rate_hz: 1000.0,
            publish_rate_hz: 100.0,
            skin_rate_hz: 10.0,
            realtime_factor: 1.0,
            command_timeout_s: 0.5,
            use_sim_time: false,
            record_path: String::new(),
            gravity: None,
            node_name: "soft_skin".into(),
            namespace: "/".into(),
        }
    }
}

/// Parses `--ros-args` (`-p name:=value`, `-r __node:=x`, `-r __ns:=/y`, `--param`,
/// `--remap`); unknown parameters and malformed arguments are errors naming them.
pub fn parse_ros_args(args: &[String]) -> Result<Params, String> {
    let mut p = Params::default();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--ros-args" | "--" => {}
            "-p" | "--param" | "-r" | "--remap" => {
                let kv = it
                    .next()
                    .ok_or_else(|| format!("--ros-args: {a} needs NAME:=VALUE"))?;
                let (k, v) = kv
                    .split_once(":=")
                    .ok_or_else(|| format!("--ros-args: '{kv}' is not NAME:=VALUE"))?;
                let num = |v: &str| -> Result<f64, String> {
                    v.parse::<f64>()
                        .ok()
                        .filter(|x| x.is_finite())
                        .ok_or_else(|| format!("parameter {k}: '{v}' is not a number"))
                };
                let positive = |x: f64| {
                    if x > 0.0 {
                        Ok(x)
                    } else {
                        Err(format!("parameter {k}: must be > 0, got {x}"))
                    }
                };
                match (a.as_str(), k) {
                    ("-r" | "--remap", "__node") => p.node_name = v.to_string(),
                    ("-r" | "--remap", "__ns") => p.namespace = v.to_string(),
                    ("-r" | "--remap", _) => {
                        return Err(format!(
                            "--ros-args: remapping '{k}' is not supported (only __node, __ns)"
                        ))
                    }
                    (_, "rate_hz") => p.rate_hz = positive(num(v)?)?,
                    (_, "publish_rate_hz") => p.publish_rate_hz = positive(num(v)?)?,
                    (_, "skin_rate_hz") => p.skin_rate_hz = positive(num(v)?)?,
                    (_, "realtime_factor") => {
                        let x = num(v)?;
                        if x < 0.0 {
                            return Err(format!("parameter {k}: must be ≥ 0, got {x}"));
                        }
                        p.realtime_factor = x;
                    }
                    (_, "command_timeout_s") => p.command_timeout_s = positive(num(v)?)?,
                    (_, "use_sim_time") => {
                        p.use_sim_time = match v {
                            "true" | "True" => true,
                            "false" | "False" => false,
                            _ => return Err(format!("parameter {k}: '{v}' is not true/false")),
                        }
                    }
                    (_, "record_path") => p.record_path = v.to_string(),
                    (_, "gravity") => {
                        let xs: Vec<f64> = v
                            .trim()
                            .strip_prefix('[')
                            .and_then(|v| v.strip_suffix(']'))
                            .ok_or_else(|| format!("parameter {k}: '{v}' is not [x, y, z]"))?
                            .split(',')
                            .map(|x| num(x.trim()))
                            .collect::<Result<_, _>>()?;
                        let g: [f64; 3] = xs.try_into().map_err(|xs: Vec<f64>| {
                            format!("parameter {k}: needs 3 values [x, y, z], got {}", xs.len())
                        })?;
                        p.gravity = Some(g);
                    }
                    _ => {
                        return Err(format!(
                            "unknown parameter '{k}' (known: {})",
                            PARAMETERS.join(", ")
                        ))
                    }
                }
            }
            other => return Err(format!("--ros-args: unexpected '{other}'")),
        }
    }
    Ok(p)
}

/// The node's parameters, as `ros2 param list` shows them (plus the built-in use_sim_time).
pub const PARAMETERS: [&str; 8] = [
    "rate_hz",
    "publish_rate_hz",
    "skin_rate_hz",
    "realtime_factor",
    "command_timeout_s",
    "gravity",
    "record_path",
    "use_sim_time",
];

/// Whether `ros2 param set` may give `name` this value (the type is checked by ros2-client:
/// a parameter keeps its declared type, so `rate_hz` takes 500.0, not 500).
fn check_parameter(name: &str, value: &ParameterValue, record_path: &str) -> Result<(), String> {
    match (name, value) {
        ("record_path", ParameterValue::String(p)) if p == record_path => Ok(()),
        (
            "rate_hz" | "publish_rate_hz" | "skin_rate_hz" | "command_timeout_s",
            ParameterValue::Double(x),
        ) => {
            if x.is_finite() && *x > 0.0 {
                Ok(())
            } else {
                Err(format!("{name} must be a finite number > 0, got {x}"))
            }
        }
        ("realtime_factor", ParameterValue::Double(x)) => {
            if x.is_finite() && *x >= 0.0 {
                Ok(())
            } else {
                Err(format!(
                    "realtime_factor must be ≥ 0 (0: as fast as possible), got {x}"
                ))
            }
        }
        ("gravity", ParameterValue::DoubleArray(g)) => {
            if g.len() == 3 && g.iter().all(|x| x.is_finite()) {
                Ok(())
            } else {
                Err(format!(
                    "gravity must be 3 finite numbers [x, y, z] in m/s², got {g:?}"
                ))
            }
        }
        ("record_path", _) => {
            Err("record_path is read at start only (give it with -p record_path:=FILE)".into())
        }
        _ => Err(format!("parameter {name} cannot take {value:?}")),
    }
}

/// A parameter change from the parameter services, applied by the physics loop between steps.
fn apply_parameter(
    name: &str,
    value: &ParameterValue,
    world: &mut crate::sim::world::World,
    cmds: &mut Commands,
    rates: &mut Rates,
) {
    match (name, value) {
        ("rate_hz", ParameterValue::Double(x)) => world.set_dt(1.0 / x),
        ("publish_rate_hz", ParameterValue::Double(x)) => {
            rates.publish_every = 1.0 / x;
            rates.next_pub = (world.t / rates.publish_every).ceil() as u64;
        }
        ("skin_rate_hz", ParameterValue::Double(x)) => {
            rates.skin_every = 1.0 / x;
            rates.next_skin = (world.t / rates.skin_every).ceil() as u64;
        }
        ("realtime_factor", ParameterValue::Double(x)) => {
            // Paced from here on: no catching up on (or waiting out) the time before.
            rates.realtime_factor = *x;
            rates.pace_from = (Instant::now(), world.t);
        }
        ("command_timeout_s", ParameterValue::Double(x)) => cmds.timeout = *x,
        ("gravity", ParameterValue::DoubleArray(g)) if g.len() == 3 => {
            world.set_gravity(crate::dynamics::spatial::Vec3::new(g[0], g[1], g[2]))
        }
        _ => {}
    }
}

/// When to publish, and how to pace: what the rate parameters say now.
struct Rates {
    publish_every: f64,
    next_pub: u64,
    skin_every: f64,
    next_skin: u64,
    realtime_factor: f64,
    /// Wall clock and sim time the pacing counts from.
    pace_from: (Instant, f64),
}

/// Every message waiting on `sub`, into `out`; an unreadable one (garbage, a truncated CDR
/// payload) is a warning naming the topic, and the rest of the queue waits for the next step.
fn take_all<M: 'static + serde::de::DeserializeOwned>(
    sub: &ros2_client::Subscription<M>,
    topic: &str,
    out: &mut Vec<M>,
    warn: &mut dyn FnMut(String),
) {
    loop {
        match sub.take() {
            Ok(Some((m, _))) => out.push(m),
            Ok(None) => break,
            Err(e) => {
                warn(format!("{topic}: unreadable message: {e:?}"));
                break;
            }
        }
    }
}

/// A received command into the recording, as received, at `ns`.
fn record_input<M: serde::Serialize>(
    r: &mut impl Sink,
    ch: crate::ros::record::Channel,
    ns: u64,
    m: &M,
    buf: &mut Vec<u8>,
) -> Result<(), CliError> {
    crate::ros::msg::to_cdr(m, buf).map_err(|e| anyhow!(e))?;
    r.write_raw(ch, ns, buf).map_err(anyhow::Error::from)?;
    Ok(())
}

static STOP: AtomicBool = AtomicBool::new(false);

extern "C" fn on_signal(_: libc::c_int) {
    STOP.store(true, Ordering::SeqCst);
}

fn qos(q: Qos) -> QosProfile {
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

pub fn run(a: NodeArgs) -> Result<(), CliError> {
    // Bad arguments fail before the world is built.
    parse_ros_args(&a.ros_args).map_err(|e| anyhow!(e))?;
    let world = super::world_from(a.scene.as_deref(), a.urdf.as_deref())?;
    serve(world, a)
}

/// The node on a world already built (`a.scene`, `a.urdf` unused).
pub fn serve(mut world: crate::sim::world::World, a: NodeArgs) -> Result<(), CliError> {
    let params = parse_ros_args(&a.ros_args).map_err(|e| anyhow!(e))?;
    warn_all(&world.warnings);
    // The physics step from rate_hz when it was given, else the scene's.
    if a.ros_args.iter().any(|s| s.starts_with("rate_hz:=")) {
        world.set_dt(1.0 / params.rate_hz);
    }
    if let Some(g) = params.gravity {
        world.set_gravity(crate::dynamics::spatial::Vec3::from(g));
    }
    let gravity = world
        .bodies
        .first()
        .map(|b| b.model.gravity)
        .unwrap_or_default();
    let record = a
        .record
        .clone()
        .or_else(|| (!params.record_path.is_empty()).then(|| params.record_path.clone().into()));

    // DDS: the domain from ROS_DOMAIN_ID (ros2-client's Context::new ignores it).
    let domain: u16 = match std::env::var("ROS_DOMAIN_ID") {
        Ok(s) if !s.is_empty() => s
            .parse()
            .ok()
            .filter(|d| *d <= 232)
            .ok_or_else(|| anyhow!("ROS_DOMAIN_ID '{s}' is not a domain id (0 … 232)"))?,
        _ => 0,
    };
    let context = if a.loopback {
        let dp = ros2_client::dds::rustdds::DomainParticipantBuilder::new(domain)
            .with_only_networks([std::net::IpAddr::from([127, 0, 0, 1])])
            .build()
            .map_err(|e| runtime_error(anyhow!("DDS participant: {e:?}")))?;
        Context::from_domain_participant(dp)
    } else {
        Context::with_options(ContextOptions::new().domain_id(domain))
    }
    .map_err(|e| runtime_error(anyhow!("ROS 2 context: {e:?}")))?;
    let (param_tx, param_rx) = std::sync::mpsc::channel::<(String, ParameterValue)>();
    let record_str = record
        .as_ref()
        .map(|p| p.display().to_string())
        .unwrap_or_default();
    let mut node = context
        .new_node(
            NodeName::new(&params.namespace, &params.node_name)
                .map_err(|e| anyhow!("node name/namespace: {e:?}"))?,
            NodeOptions::new()
                .enable_rosout(true)
                .declare_parameter("rate_hz", ParameterValue::Double(1.0 / world.options.dt))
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
                .declare_parameter(
                    "gravity",
                    ParameterValue::DoubleArray(vec![gravity.x, gravity.y, gravity.z]),
                )
                .declare_parameter("record_path", ParameterValue::String(record_str.clone()))
                .parameter_validator(Box::new(move |n, v| check_parameter(n, v, &record_str)))
                .parameter_set_action(Box::new(move |name, value| {
                    // The physics loop applies it between steps.
                    param_tx
                        .send((name.to_string(), value.clone()))
                        .map_err(|_| "the node is stopping".to_string())
                })),
        )
        .map_err(|e| runtime_error(anyhow!("ROS 2 node: {e:?}")))?;
    let _ = node.set_parameter("use_sim_time", ParameterValue::Boolean(params.use_sim_time));
    // ros2-client runs the set action for the declared values too: those are in force already.
    while param_rx.try_recv().is_ok() {}
    // The parameter services (ros2 param list/get/set) run on the node's spinner.
    let spinner = node
        .spinner()
        .map_err(|e| runtime_error(anyhow!("ROS 2 node spinner: {e:?}")))?;
    std::thread::spawn(move || {
        let _ = futures::executor::block_on(spinner.spin());
    });
    macro_rules! topic {
        ($name:expr, $pkg:expr, $ty:expr, $q:expr) => {
            node.create_topic(
                &{
                    let (ns, base) = match $name.rsplit_once('/') {
                        Some((ns, base)) => (format!("/{ns}"), base),
                        None => ("/".to_string(), $name),
                    };
                    Name::new(&ns, base).map_err(|e| anyhow!("topic {}: {e:?}", $name))?
                },
                MessageTypeName::new($pkg, $ty),
                &qos($q),
            )
            .map_err(|e| runtime_error(anyhow!("topic {}: {e:?}", $name)))?
        };
    }
    let t_clock = topic!("clock", "rosgraph_msgs", "Clock", Qos::CLOCK);
    let t_js = topic!("joint_states", "sensor_msgs", "JointState", Qos::DEFAULT);
    let t_tf = topic!("tf", "tf2_msgs", "TFMessage", Qos::TF);
    let t_tf_static = topic!("tf_static", "tf2_msgs", "TFMessage", Qos::TF_STATIC);
    let t_contacts = topic!("contacts", "soft_skin_msgs", "ContactArray", Qos::DEFAULT);
    let t_wrenches = topic!(
        "contact_wrenches",
        "soft_skin_msgs",
        "LinkWrenchArray",
        Qos::DEFAULT
    );
    let t_cmd = topic!("joint_commands", "sensor_msgs", "JointState", Qos::DEFAULT);
    let t_eff = topic!(
        "effort_controller/commands",
        "std_msgs",
        "Float64MultiArray",
        Qos::DEFAULT
    );
    let t_obj = topic!(
        "collision_object",
        "moveit_msgs",
        "CollisionObject",
        Qos::DEFAULT
    );
    let pe = |e| runtime_error(anyhow!("publisher: {e:?}"));
    let p_clock: Publisher<Clock> = node
        .create_publisher(&t_clock, Some(qos(Qos::CLOCK)))
        .map_err(pe)?;
    let p_js: Publisher<JointState> = node
        .create_publisher(&t_js, Some(qos(Qos::DEFAULT)))
        .map_err(pe)?;
    let p_tf = node
        .create_publisher(&t_tf, Some(qos(Qos::TF)))
        .map_err(pe)?;
    let p_tf_static = node
        .create_publisher(&t_tf_static, Some(qos(Qos::TF_STATIC)))
        .map_err(pe)?;
    // Fixed joints once, for late joiners too (transient local).
    let _ = p_tf_static.publish(outputs::static_transforms(&world));
    let p_contacts = node
        .create_publisher(&t_contacts, Some(qos(Qos::DEFAULT)))
        .map_err(pe)?;
    let p_wrenches = node
        .create_publisher(&t_wrenches, Some(qos(Qos::DEFAULT)))
        .map_err(pe)?;
    let se = |e| runtime_error(anyhow!("subscription: {e:?}"));
    let s_cmd = node
        .create_subscription::<JointState>(&t_cmd, Some(qos(Qos::DEFAULT)))
        .map_err(se)?;
    let s_eff = node
        .create_subscription::<Float64MultiArray>(&t_eff, Some(qos(Qos::DEFAULT)))
        .map_err(se)?;
    let s_obj = node
        .create_subscription::<CollisionObject>(&t_obj, Some(qos(Qos::DEFAULT)))
        .map_err(se)?;

    let mut rec = match &record {
        Some(p) => {
            let mut r = Recorder::create(p).map_err(anyhow::Error::from)?;
            // The skin is recorded by the skin thread, not here.
            let o = RecordedOutputs::with_skin_every(&mut r, 0).map_err(anyhow::Error::from)?;
            let c = [
                r.channel(
                    "/joint_commands",
                    "sensor_msgs/msg/JointState",
                    Qos::DEFAULT,
                )
                .map_err(anyhow::Error::from)?,
                r.channel(
                    "/effort_controller/commands",
                    "std_msgs/msg/Float64MultiArray",
                    Qos::DEFAULT,
                )
                .map_err(anyhow::Error::from)?,
                r.channel(
                    "/collision_object",
                    "moveit_msgs/msg/CollisionObject",
                    Qos::DEFAULT,
                )
                .map_err(anyhow::Error::from)?,
            ];
            // Written on its own thread: the physics loop only hands it encoded messages.
            let th = RecorderThread::start(r);
            let tx = th.sender();
            Some((th, o, c, tx))
        }
        None => None,
    };
    let skin_rec: Option<(RecordSender, crate::ros::record::Channel)> = rec
        .as_ref()
        .map(|(th, o, _, _)| (th.sender(), o.skin_channel()));
    // The skin: tessellated and published at skin_rate_hz on its own thread, from snapshots of
    // the flesh lengths; a snapshot is dropped when the thread is still busy, so the physics
    // loop never waits for it. The snapshots' buffers go round (two sets, sent back when
    // drawn): nothing is allocated for them once running.
    // Per body: the flesh lengths, and which elements are in use (automatic resolution).
    type Lengths = Vec<(Vec<f64>, Vec<bool>)>;
    let (skin_tx, skin_rx) = std::sync::mpsc::sync_channel::<(f64, Lengths)>(1);
    let (back_tx, back_rx) = std::sync::mpsc::sync_channel::<Lengths>(2);
    let lengths_set = || -> Lengths {
        world
            .bodies
            .iter()
            .map(|b| (b.state.flesh.length.clone(), b.active().to_vec()))
            .collect()
    };
    let mut spare: Option<Lengths> = Some(lengths_set());
    let _ = back_tx.try_send(lengths_set());
    // Tessellating the skin is the node's largest output cost (ms per message): it is done only
    // while someone subscribes to /skin or the run is recorded.
    let recording_skin = skin_rec.is_some();
    let t_skin = topic!("skin", "visualization_msgs", "MarkerArray", Qos::DEFAULT);
    let p_skin: std::sync::Arc<Publisher<crate::ros::msg::MarkerArray>> = std::sync::Arc::new(
        node.create_publisher(&t_skin, Some(qos(Qos::DEFAULT)))
            .map_err(pe)?,
    );
    let skin_thread = {
        let src = outputs::SkinSource::new(&world);
        let mut skin_rec = skin_rec;
        let p_skin = p_skin.clone();
        std::thread::spawn(move || {
            crate::ros::record::background_priority();
            let mut mesh = crate::flesh::skin::SkinMesh::default();
            while let Ok((t, lengths)) = skin_rx.recv() {
                let l: Vec<&[f64]> = lengths.iter().map(|v| &v.0[..]).collect();
                let act: Vec<&[bool]> = lengths.iter().map(|v| &v.1[..]).collect();
                let m = src.markers(t, &l, &act, Default::default(), &mut mesh);
                drop((l, act));
                let _ = back_tx.try_send(lengths);
                if let Some((r, ch)) = skin_rec.as_mut() {
                    let _ = r.write(*ch, Time::from_secs(t).nanos(), &m);
                }
                let _ = p_skin.publish(m);
            }
        })
    };
    unsafe {
        libc::signal(libc::SIGINT, on_signal as *const () as libc::sighandler_t);
        libc::signal(libc::SIGTERM, on_signal as *const () as libc::sighandler_t);
    }
    let mut cmds = Commands::new(&world, params.command_timeout_s);
    let mut warned = 0usize;
    let mut warn = |m: String| {
        if warned < 20 || warned % 1000 == 0 {
            eprintln!("warning: {m}");
        }
        warned += 1;
    };
    let t0 = Instant::now();
    let mut rates = Rates {
        publish_every: 1.0 / params.publish_rate_hz,
        next_pub: 0,
        skin_every: 1.0 / params.skin_rate_hz,
        next_skin: 0,
        realtime_factor: params.realtime_factor,
        pace_from: (t0, 0.0),
    };
    // Steps that ended more than one step behind the wall clock (real-time pacing only), and
    // the most behind, s.
    let mut late = 0u64;
    let mut worst_lag = 0.0f64;
    // Skin messages handed to the skin thread, and skin times passed over for want of a
    // subscriber (and of a recording).
    let (mut skins_sent, mut skins_skipped) = (0u64, 0u64);
    // Publish times passed over with no recording and no subscriber to any 100 Hz topic.
    let mut outputs_skipped = 0u64;
    let duration = a.duration.unwrap_or(f64::INFINITY);
    eprintln!(
        "soft_skin node {}{} on domain {domain}: {} bodies, {} obstacles, step {} s, publishing \
         at {} Hz, real-time factor {}",
        params.namespace.trim_end_matches('/'),
        format!("/{}", params.node_name),
        world.bodies.len(),
        world.obstacles.len(),
        world.options.dt,
        params.publish_rate_hz,
        params.realtime_factor
    );
    let mut buf = Vec::new();
    let (mut js_in, mut eff_in, mut obj_in) = (Vec::new(), Vec::new(), Vec::new());
    let mut objects = CollisionObjects::default();
    while !STOP.load(Ordering::SeqCst) {
        // Times closer than this are one (sums of steps round).
        let snap = 1e-6 * world.options.dt;
        while let Ok((name, value)) = param_rx.try_recv() {
            eprintln!("parameter {name} = {value:?}");
            apply_parameter(&name, &value, &mut world, &mut cmds, &mut rates);
        }
        // Commands received since the last step: recorded as received, then applied.
        take_all(&s_cmd, "/joint_commands", &mut js_in, &mut warn);
        take_all(
            &s_eff,
            "/effort_controller/commands",
            &mut eff_in,
            &mut warn,
        );
        take_all(&s_obj, "/collision_object", &mut obj_in, &mut warn);
        let now_ns = Time::from_secs(world.t).nanos();
        for m in js_in.drain(..) {
            if let Some((_, _, c, r)) = rec.as_mut() {
                record_input(r, c[0], now_ns, &m, &mut buf)?;
            }
            if let Err(e) = cmds.joint_state(world.t, &m, &mut warn) {
                warn(e);
            }
        }
        for m in eff_in.drain(..) {
            if let Some((_, _, c, r)) = rec.as_mut() {
                record_input(r, c[1], now_ns, &m, &mut buf)?;
            }
            if let Err(e) = cmds.effort_array(world.t, &m, &mut warn) {
                warn(e);
            }
        }
        for m in obj_in.drain(..) {
            if let Some((_, _, c, r)) = rec.as_mut() {
                record_input(r, c[2], now_ns, &m, &mut buf)?;
            }
            if let Err(e) = objects.apply(&mut world, &m, &mut warn) {
                warn(e);
            }
        }
        cmds.apply(&mut world);
        if rates.next_pub as f64 * rates.publish_every <= world.t + snap {
            rates.next_pub += 1;
            // Output work only for someone: without a recording or any subscriber to the
            // 100 Hz topics, their messages are not even built (/clock, 8 bytes, always is:
            // the node's own spinner reads it, and any use_sim_time peer needs it).
            let wanted = rec.is_some()
                || p_js.get_subscription_count(&node) > 0
                || p_tf.get_subscription_count(&node) > 0
                || p_contacts.get_subscription_count(&node) > 0
                || p_wrenches.get_subscription_count(&node) > 0;
            if !wanted {
                outputs_skipped += 1;
                let _ = p_clock.publish(crate::ros::msg::Clock {
                    clock: Time::from_secs(world.t),
                });
            } else {
                // Built once: recorded by reference, then handed to the publishers.
                let out = outputs::Snapshot::of(&world);
                if let Some((_, o, _, r)) = rec.as_mut() {
                    o.write_snapshot(r, &world, &out)
                        .map_err(anyhow::Error::from)?;
                }
                let _ = p_clock.publish(out.clock);
                let _ = p_js.publish(out.joint_states);
                let _ = p_tf.publish(out.tf);
                let _ = p_contacts.publish(out.contacts);
                let _ = p_wrenches.publish(out.wrenches);
            }
        }
        if rates.next_skin as f64 * rates.skin_every <= world.t + snap {
            rates.next_skin += 1;
            if !(recording_skin || p_skin.get_subscription_count(&node) > 0) {
                skins_skipped += 1;
            } else {
                if spare.is_none() {
                    spare = back_rx.try_recv().ok();
                }
                if let Some(mut set) = spare.take() {
                    for (dst, b) in set.iter_mut().zip(&world.bodies) {
                        dst.0.copy_from_slice(&b.state.flesh.length);
                        dst.1.copy_from_slice(b.active());
                    }
                    match skin_tx.try_send((world.t, set)) {
                        Err(std::sync::mpsc::TrySendError::Full((_, set))) => spare = Some(set),
                        _ => skins_sent += 1,
                    }
                }
            }
        }
        if world.t >= duration - snap {
            break;
        }
        // Steps land on the next publish time, the time set exactly to it (as replay does: a
        // recording of this run replays bit for bit).
        let t_out = (rates.next_pub as f64 * rates.publish_every).min(duration);
        let stepped = world.step_at_most((t_out - world.t).max(snap));
        if world.t >= t_out - snap {
            world.t = t_out;
        }
        if let Err(e) = stepped {
            drop(skin_tx);
            let _ = skin_thread.join();
            if let Some((th, ..)) = rec.take() {
                th.finish().map_err(anyhow::Error::from)?;
            }
            return Err(runtime_error(anyhow!("{e}")));
        }
        // Pace to the wall clock (real-time factor 0: as fast as possible).
        if rates.realtime_factor > 0.0 {
            let (wall0, sim0) = rates.pace_from;
            let due = wall0 + Duration::from_secs_f64((world.t - sim0) / rates.realtime_factor);
            let now = Instant::now();
            if due > now {
                std::thread::sleep(due - now);
            } else {
                let lag = (now - due).as_secs_f64();
                worst_lag = worst_lag.max(lag);
                if lag > world.options.dt / rates.realtime_factor {
                    late += 1;
                }
            }
        }
    }
    // The skin thread ends with the channel; then the recording is finished.
    drop(skin_tx);
    let _ = skin_thread.join();
    if let Some((th, ..)) = rec.take() {
        th.finish().map_err(anyhow::Error::from)?;
    }
    let wall = t0.elapsed().as_secs_f64();
    println!(
        "node stopped at t = {:.3} s: {} steps ({late} late by more than a step, at worst {:.2} ms), \
         {} rollbacks, max {} contacts, skin {skins_sent} sent / {skins_skipped} skipped (no \
         subscriber), outputs {outputs_skipped} skipped (no subscriber), {:.3} s wall, real-time factor {:.2}",
        world.t,
        world.stats.steps,
        worst_lag * 1e3,
        world.stats.rollbacks,
        world.stats.max_contacts,
        wall,
        world.t / wall.max(1e-9)
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::parse_ros_args;

    fn args(s: &str) -> Vec<String> {
        s.split_whitespace().map(String::from).collect()
    }

    #[test]
    fn ros_args() {
        let p = parse_ros_args(&args(
            "--ros-args -p rate_hz:=500 -p realtime_factor:=0 -r __node:=sim -r __ns:=/robot",
        ))
        .unwrap();
        assert_eq!(p.rate_hz, 500.0);
        assert_eq!(p.realtime_factor, 0.0);
        assert_eq!(p.node_name, "sim");
        assert_eq!(p.namespace, "/robot");
        let g = parse_ros_args(&args("-p gravity:=[0.5,0,-1.62]")).unwrap();
        assert_eq!(g.gravity, Some([0.5, 0.0, -1.62]));
        for bad in [
            "-p gravity:=[0,0]",
            "-p gravity:=-9.81",
            "-p gravity:=[0,0,x]",
            "-p rate_hz:=-1",
            "-p rate_hz:=fast",
            "-p colour:=red",
            "-p rate_hz",
            "-p rate_hz=5",
            "-r /a:=/b",
            "stray",
            "-p use_sim_time:=maybe",
        ] {
            assert!(parse_ros_args(&args(bad)).is_err(), "{bad}");
        }
    }
}

/// `bench latency`: the node in a child process at 1 kHz (physics and joint states), this
/// process a second ROS 2 participant on loopback that commands a torque and waits for the
/// first /joint_states whose effort shows it.
pub fn latency(a: super::bench::LatencyArgs) -> Result<(), CliError> {
    use std::process::{Command, Stdio};
    if a.commands == 0 {
        return Err(anyhow!("--commands must be ≥ 1").into());
    }
    let exe = std::env::current_exe().map_err(anyhow::Error::from)?;
    let scratch = tempfile::tempdir().map_err(anyhow::Error::from)?;
    let mut cmd = Command::new(exe);
    cmd.arg("node");
    match &a.scene {
        Some(s) => cmd.arg("--scene").arg(s),
        None => cmd.arg("--urdf").arg(&a.urdf),
    };
    if a.record {
        cmd.arg("--record").arg(scratch.path().join("latency.mcap"));
    }
    let child = cmd
        .args([
            "--loopback",
            "--ros-args",
            "-p",
            "publish_rate_hz:=1000",
            "-p",
            "rate_hz:=1000",
            "-p",
            "realtime_factor:=1",
        ])
        .env("ROS_DOMAIN_ID", a.domain.to_string())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .map_err(|e| runtime_error(anyhow!("cannot start the node: {e}")))?;
    let result = (|| -> Result<(Vec<f64>, usize), CliError> {
        let dp = ros2_client::dds::rustdds::DomainParticipantBuilder::new(a.domain)
            .with_only_networks([std::net::IpAddr::from([127, 0, 0, 1])])
            .build()
            .map_err(|e| runtime_error(anyhow!("DDS participant: {e:?}")))?;
        let context = Context::from_domain_participant(dp)
            .map_err(|e| runtime_error(anyhow!("ROS 2 context: {e:?}")))?;
        let mut node = context
            .new_node(
                NodeName::new("/", "soft_skin_latency").map_err(|e| anyhow!("{e:?}"))?,
                NodeOptions::new(),
            )
            .map_err(|e| runtime_error(anyhow!("ROS 2 node: {e:?}")))?;
        let q = qos(Qos::DEFAULT);
        let t_cmd = node
            .create_topic(
                &Name::new("/", "joint_commands").map_err(|e| anyhow!("{e:?}"))?,
                MessageTypeName::new("sensor_msgs", "JointState"),
                &q,
            )
            .map_err(|e| runtime_error(anyhow!("{e:?}")))?;
        let t_js = node
            .create_topic(
                &Name::new("/", "joint_states").map_err(|e| anyhow!("{e:?}"))?,
                MessageTypeName::new("sensor_msgs", "JointState"),
                &q,
            )
            .map_err(|e| runtime_error(anyhow!("{e:?}")))?;
        let pubr: Publisher<JointState> = node
            .create_publisher(&t_cmd, Some(q.clone()))
            .map_err(|e| runtime_error(anyhow!("{e:?}")))?;
        let sub = node
            .create_subscription::<JointState>(&t_js, Some(q))
            .map_err(|e| runtime_error(anyhow!("{e:?}")))?;
        // The first joint state: the node is up and matched.
        let t0 = Instant::now();
        let name = loop {
            if let Ok(Some((m, _))) = sub.take() {
                if let Some(n) = m.name.first() {
                    break n.clone();
                }
            }
            if t0.elapsed() > Duration::from_secs(20) {
                return Err(runtime_error(anyhow!(
                    "no /joint_states from the node in 20 s"
                )));
            }
            std::thread::sleep(Duration::from_millis(1));
        };
        // Let the node's subscription match ours (volatile topics drop earlier samples).
        std::thread::sleep(Duration::from_millis(500));
        // Commands alternate ±0.5 N·m on the first joint; a joint state shows one when its
        // effort moved by the step between them (±1 N·m, within 0.25): the scene's own torques
        // (gravity compensation, a hold) drift far less than that within a few ms.
        let effort_of = |m: &JointState| m.effort.first().copied();
        let send = |x: f64| {
            let _ = pubr.publish(JointState {
                name: vec![name.clone()],
                effort: vec![x],
                ..Default::default()
            });
        };
        send(-0.5);
        std::thread::sleep(Duration::from_millis(200));
        let mut last = None;
        let mut lat = Vec::with_capacity(a.commands);
        let mut lost = 0;
        for k in 0..a.commands {
            let effort = if k % 2 == 0 { 0.5 } else { -0.5 };
            while let Ok(Some((m, _))) = sub.take() {
                last = effort_of(&m).or(last);
            }
            let Some(before) = last else {
                lost += 1;
                continue;
            };
            let sent = Instant::now();
            send(effort);
            let step = 2.0 * effort;
            let got = loop {
                if let Ok(Some((m, _))) = sub.take() {
                    if let Some(e) = effort_of(&m) {
                        last = Some(e);
                        if (e - before - step).abs() < 0.25 {
                            break Some(sent.elapsed());
                        }
                    }
                }
                if sent.elapsed() > Duration::from_millis(200) {
                    break None;
                }
                std::thread::sleep(Duration::from_micros(50));
            };
            match got {
                Some(d) => lat.push(d.as_secs_f64() * 1e3),
                None => lost += 1,
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        Ok((lat, lost))
    })();
    unsafe {
        libc::kill(child.id() as i32, libc::SIGINT);
    }
    let out = child.wait_with_output().map_err(anyhow::Error::from)?;
    let (mut lat, lost) = result?;
    if lat.is_empty() {
        return Err(runtime_error(anyhow!("no command came back")));
    }
    lat.sort_by(f64::total_cmp);
    let pct = |p: f64| lat[((lat.len() as f64 - 1.0) * p).round() as usize];
    let summary = String::from_utf8_lossy(&out.stdout);
    println!(
        "latency_ms median={:.3} p99={:.3} max={:.3} commands={} lost={lost} physics=1000Hz \
         node: {}",
        pct(0.5),
        pct(0.99),
        lat[lat.len() - 1],
        a.commands,
        summary.trim()
    );
    Ok(())
}
