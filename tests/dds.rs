//! The node against a real, independent DDS implementation: Eclipse Cyclone DDS (the
//! `cyclonedds` Python package, pinned, in the test venv) speaking ROS 2's DDS topic and type
//! names. A torque commanded on /joint_commands moves that joint in /joint_states; SIGINT stops
//! the node cleanly with its recording finished.
//!
//! Discovery on this machine: `lo` has no MULTICAST flag, so the node runs with `--loopback`
//! (RustDDS on 127.0.0.1 only) and Cyclone with unicast discovery on `lo` (peer 127.0.0.1).

mod common;
use common::*;

/// What one run of the node beside a Cyclone peer gave: the peer's JSON line, the node's
/// stdout and stderr.
struct PeerRun {
    peer: serde_json::Value,
    node_out: String,
    node_err: String,
}

/// The node on the double pendulum (`--loopback`, plus `node_args`) in domain `domain`, the
/// Cyclone peer `script` with `peer_args` beside it; then SIGINT: the node must stop cleanly
/// (its recording finished) and the peer must have succeeded.
fn node_with_peer(domain: &str, node_args: &[&str], script: &str, peer_args: &[&str]) -> PeerRun {
    let urdf = repo("urdf/double_pendulum.urdf");
    let mut args = vec!["node", "--urdf", urdf.to_str().unwrap(), "--loopback"];
    args.extend_from_slice(node_args);
    let (peer, out) = node_beside_peer(&args, domain, script, peer_args);
    let node_err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(
        peer.status.success(),
        "{script} failed: {}\nnode: {node_err}",
        String::from_utf8_lossy(&peer.stderr)
    );
    assert_eq!(out.status.code(), Some(0), "node: {node_err}");
    PeerRun {
        peer: serde_json::from_str(String::from_utf8_lossy(&peer.stdout).trim()).unwrap(),
        node_out: String::from_utf8_lossy(&out.stdout).into_owned(),
        node_err,
    }
}

/// The node's recording `rec` replayed offline (double pendulum), as both MCAP readers decode it.
fn replayed(rec: &std::path::Path) -> serde_json::Value {
    let out = rec.with_file_name("replayed.mcap");
    let o = soft_skin(&[
        "replay",
        "--input",
        rec.to_str().unwrap(),
        "--urdf",
        repo("urdf/double_pendulum.urdf").to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_str(&run_py("read_mcap.py", &[out.to_str().unwrap()])).unwrap()
}

/// How many /joint_states the live recording `live` and its replay share, after checking that
/// they are the same, bit for bit (log time, position, effort). The replay ends at the last
/// input; what both have is compared.
fn same_joint_states(live: &serde_json::Value, replay: &serde_json::Value) -> usize {
    let live = live["rosbags"]["/joint_states"].as_array().unwrap();
    let replay = replay["rosbags"]["/joint_states"].as_array().unwrap();
    let n = replay.len().min(live.len());
    assert!(n > 50, "{n} states to compare");
    for (a, b) in live.iter().zip(replay).take(n) {
        assert_eq!(a["log_time"], b["log_time"]);
        for field in ["position", "effort"] {
            assert_eq!(
                a["msg"][field], b["msg"][field],
                "{field} at {}",
                a["log_time"]
            );
        }
    }
    n
}

fn commanded_motion(
    domain: &str,
    effort: f64,
) -> (
    serde_json::Value,
    String,
    std::path::PathBuf,
    tempfile::TempDir,
) {
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("node.mcap");
    let effort = effort.to_string();
    let r = node_with_peer(
        domain,
        &[
            "--record",
            rec.to_str().unwrap(),
            "--ros-args",
            "-p",
            "realtime_factor:=1",
        ],
        "dds_peer.py",
        &["--joint", "joint1", "--effort", &effort, "--after", "1.0"],
    );
    (r.peer, r.node_out, rec, dir)
}

#[test]
fn a_cyclone_dds_peer_commands_a_joint_and_sees_it_move() {
    let (plus, node_out, rec, _d) = commanded_motion("41", 2.0);
    println!("Cyclone peer, +2 N·m on joint1: {plus}");
    assert!(node_out.contains("node stopped at"), "{node_out}");
    assert_eq!(plus["names"], serde_json::json!(["joint1", "joint2"]));
    assert_eq!(
        plus["effort_seen"], 2.0,
        "the node reports the commanded torque"
    );
    assert_eq!(plus["before"], 0.0);
    let after = plus["after"].as_f64().unwrap();
    assert!(after > 0.1, "+2 N·m for 1 s moved joint1 to {after}");
    // The recording holds what the node received and published.
    let j: serde_json::Value =
        serde_json::from_str(&run_py("read_mcap.py", &[rec.to_str().unwrap()])).unwrap();
    assert!(j["channels"]["/joint_commands"]["count"].as_u64().unwrap() >= 5);
    assert!(j["channels"]["/joint_states"]["count"].as_u64().unwrap() >= 100);
    assert_eq!(j["agree"], true);
    // Live and replay agree: the node's own recording, replayed offline, gives the states the
    // node published, bit for bit.
    let r = replayed(&rec);
    let n = same_joint_states(&j, &r);
    println!("live vs replay: {n} joint states identical");
}

#[test]
fn the_opposite_torque_moves_it_the_other_way() {
    let (minus, _, _, _d) = commanded_motion("42", -2.0);
    println!("Cyclone peer, -2 N·m on joint1: {minus}");
    assert_eq!(minus["effort_seen"], -2.0);
    assert!(minus["after"].as_f64().unwrap() < -0.1, "{minus}");
}

/// Everything else a ROS 2 peer sees: the writers' QoS, garbage and truncated payloads (the
/// node warns and keeps going), an obstacle placed on the arm (contacts on that link, force
/// pushing it away), /tf and /skin values, a MOVE, and commands still obeyed afterwards.
#[test]
fn a_cyclone_peer_sees_qos_tf_skin_and_contacts_from_its_obstacle() {
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("node.mcap");
    // A 2 cm slab beside link2, halfway down, 5 mm into its 2 cm skin from +x (across two
    // rings of the skin's samples).
    let run = node_with_peer(
        "43",
        &["--record", rec.to_str().unwrap()],
        "dds_scene_peer.py",
        &[
            "--link", "link2", "--at", "0.025", "0", "-0.25", "--box", "0.02", "0.2", "0.2",
            "--joint", "joint1",
        ],
    );
    println!("{}", run.node_out.trim());
    let (j, node_err) = (run.peer, run.node_err);
    println!("Cyclone peer saw: {j:#}");

    // QoS as ROS 2 users expect, read from DDS discovery.
    let q = &j["qos"];
    // (DDS discovery does not carry the history depth.)
    let expect = |topic: &str, rel: &str, dur: &str| {
        let t = &q[topic];
        assert_eq!(t["reliability"], rel, "{topic}: {t}");
        assert_eq!(t["durability"], dur, "{topic}: {t}");
    };
    expect("joint_states", "Reliable", "Volatile");
    expect("tf", "Reliable", "Volatile");
    expect("tf_static", "Reliable", "TransientLocal");
    expect("clock", "BestEffort", "Volatile");
    expect("contacts", "Reliable", "Volatile");
    expect("contact_wrenches", "Reliable", "Volatile");
    expect("skin", "Reliable", "Volatile");
    assert_eq!(
        q["joint_states"]["type"],
        "sensor_msgs::msg::dds_::JointState_"
    );

    // Garbage and truncated payloads: warned about, by topic.
    assert!(
        node_err.contains("/joint_commands: unreadable message"),
        "node: {node_err}"
    );

    // The slab touches link2 only, and pushes it towards −x.
    let c = &j["contacts"];
    assert_eq!(c["links"], serde_json::json!(["link2"]), "{c}");
    assert_eq!(c["others"], serde_json::json!(["probe"]), "{c}");
    assert_eq!(c["frame"], "world");
    assert!(c["force"][0].as_f64().unwrap() < 0.0, "{c}");

    // /tf: the tree of the pendulum, link2 hanging 0.5 m below link1's origin.
    let tf = &j["tf"];
    assert_eq!(tf["link1"]["parent"], "base_link");
    assert_eq!(tf["link2"]["parent"], "link1");
    let l2 = tf["link2"]["translation"].as_array().unwrap();
    let l2: Vec<f64> = l2.iter().map(|x| x.as_f64().unwrap()).collect();
    assert!(
        (l2[0].abs() + l2[1].abs() + (l2[2] + 0.5).abs()) < 1e-12,
        "{l2:?}"
    );
    let l1 = tf["link1"]["translation"].as_array().unwrap();
    assert!((l1[2].as_f64().unwrap() - 1.2).abs() < 1e-12, "{l1:?}");

    // /skin: a triangle list per coated link, in the link's frame.
    let skin = j["skin"].as_array().unwrap();
    let frames: Vec<&str> = skin.iter().map(|m| m["frame"].as_str().unwrap()).collect();
    assert_eq!(frames, ["link1", "link2"], "{skin:?}");
    for m in skin {
        assert_eq!(m["type"], 11);
        let n = m["points"].as_u64().unwrap();
        assert!(n > 0 && n % 3 == 0, "{m}");
    }

    // After all that the node still obeys: it applies +2 N·m on joint1 (the slab's kick set
    // the pendulum swinging, so its position says little here; the other tests check motion).
    assert_eq!(j["moved_away"], true);
    let cmd = &j["command"];
    assert_eq!(cmd["effort_seen"], 2.0, "{cmd}");

    // The recording holds the collision objects, decoded by both independent readers.
    let r: serde_json::Value =
        serde_json::from_str(&run_py("read_mcap.py", &[rec.to_str().unwrap()])).unwrap();
    assert_eq!(
        r["channels"]["/collision_object"]["count"], 2,
        "{}",
        r["channels"]
    );
    assert_eq!(r["agree"], true);
    // Live and replay agree with obstacles too: the recording's commands and collision
    // objects, replayed offline, give the states and contacts the node published, bit for bit.
    let p = replayed(&rec);
    let n = same_joint_states(&r, &p);
    let contacts = |j: &serde_json::Value| j["rosbags"]["/contacts"].as_array().unwrap().clone();
    let (cl, cr) = (contacts(&r), contacts(&p));
    let m = cl.len().min(cr.len());
    assert!(
        cl[..m]
            .iter()
            .any(|c| !c["msg"]["contacts"].as_array().unwrap().is_empty()),
        "no contacts to compare"
    );
    for (a, b) in cl.iter().zip(&cr).take(m) {
        assert_eq!(a["msg"], b["msg"], "contacts at {}", a["log_time"]);
    }
    println!("live vs replay with obstacles: {n} joint states and {m} contact messages identical");
}

/// `ros2 param list/get/set` as a Cyclone DDS client does it (rcl_interfaces services): the
/// node's parameters are listed with their values; bad values, wrong types, read-only and
/// unknown parameters are refused with a reason; a new gravity and publish rate take effect.
#[test]
fn parameters_are_listed_read_and_set_through_the_parameter_services() {
    let j = node_with_peer("44", &[], "dds_param_peer.py", &[]).peer;
    println!("parameter client saw: {j:#}");
    let list: Vec<&str> = j["list"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    for p in [
        "rate_hz",
        "publish_rate_hz",
        "skin_rate_hz",
        "realtime_factor",
        "command_timeout_s",
        "gravity",
        "record_path",
        "use_sim_time",
    ] {
        assert!(list.contains(&p), "{p} not in {list:?}");
    }
    let get = &j["get"];
    assert_eq!(get["rate_hz"], 1000.0);
    assert_eq!(get["publish_rate_hz"], 100.0);
    assert_eq!(get["gravity"], serde_json::json!([0.0, 0.0, -9.81]));
    assert_eq!(get["use_sim_time"], false);
    assert_eq!(get["realtime_factor"], 1.0);
    let set = j["set"].as_array().unwrap();
    let ok: Vec<bool> = set.iter().map(|r| r["ok"].as_bool().unwrap()).collect();
    assert_eq!(ok, [false, false, false, false, true, true], "{set:?}");
    let reason = |k: usize| set[k]["reason"].as_str().unwrap().to_string();
    assert!(
        reason(0).contains("rate_hz must be a finite number > 0"),
        "{}",
        reason(0)
    );
    assert!(reason(1).contains("Cannot change type"), "{}", reason(1));
    assert!(reason(2).contains("read at start only"), "{}", reason(2));
    assert!(reason(3).contains("undeclared"), "{}", reason(3));
    let after = &j["after"];
    assert_eq!(after["gravity"], serde_json::json!([9.81, 0.0, 0.0]));
    assert_eq!(after["publish_rate_hz"], 50.0);
    assert_eq!(
        after["rate_hz"], 1000.0,
        "the refused values left it as it was"
    );
    // Sideways gravity swings the hanging pendulum towards +x: joint1 goes negative; states
    // come every 20 ms of sim time now.
    let s = &j["states"];
    assert!(s["last"].as_f64().unwrap() < -0.05, "{s}");
    assert!(
        (s["median_gap"].as_f64().unwrap() - 0.02).abs() < 1e-6,
        "{s}"
    );
}
