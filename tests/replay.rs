//! `soft_skin replay`: commands written by an independent MCAP writer (mcap-ros2-support) drive
//! the simulation as the same torques given by a scene do; the same input gives the same bytes;
//! bad commands and bad files give clear messages, never a crash.

mod common;
use common::*;
use serde_json::{json, Value};
use std::path::Path;

fn write_commands(dir: &Path, name: &str, spec: &Value) -> std::path::PathBuf {
    let spec_path = dir.join(format!("{name}.json"));
    std::fs::write(&spec_path, spec.to_string()).unwrap();
    let out = dir.join(format!("{name}.mcap"));
    // Small chunks (4 KiB), so that a cut file loses only its tail.
    run_py(
        "write_commands.py",
        &[out.to_str().unwrap(), spec_path.to_str().unwrap(), "4096"],
    );
    out
}

fn read(mcap: &Path) -> Value {
    serde_json::from_str(&run_py("read_mcap.py", &[mcap.to_str().unwrap()])).unwrap()
}

fn pendulum_scene(dir: &Path, name: &str, torque: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(
        &p,
        format!(
            "dt = 0.001\nduration = 1.0\n[[body]]\nname = \"arm\"\nurdf = {:?}\ntorque = {{ {torque} }}\n",
            repo("urdf/double_pendulum.urdf").display().to_string()
        ),
    )
    .unwrap();
    p
}

#[test]
fn replayed_commands_act_as_the_same_torques_given_by_a_scene() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // The reference: the scene's own constant torque on joint 1.
    let with = pendulum_scene(d, "with.scene.toml", "joint1 = 0.5");
    let a = d.join("a.mcap");
    let o = soft_skin(&[
        "simulate",
        "--scene",
        with.to_str().unwrap(),
        "--record",
        a.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    // The same torque as commands every 0.1 s (well within the 0.5 s timeout).
    let spec: Vec<Value> = (0..=10)
        .map(|k| json!({"t": k as f64 * 0.1, "topic": "/joint_commands", "name": ["joint1"], "effort": [0.5]}))
        .collect();
    let cmds = write_commands(d, "cmds", &Value::Array(spec));
    let without = pendulum_scene(d, "without.scene.toml", "");
    let (b1, b2) = (d.join("b1.mcap"), d.join("b2.mcap"));
    for b in [&b1, &b2] {
        let o = soft_skin(&[
            "replay",
            "--input",
            cmds.to_str().unwrap(),
            "--scene",
            without.to_str().unwrap(),
            "--output",
            b.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(
            stdout(&o).contains("11 inputs (11 applied, 0 rejected)"),
            "{}",
            stdout(&o)
        );
    }
    // Deterministic: byte for byte.
    assert_eq!(std::fs::read(&b1).unwrap(), std::fs::read(&b2).unwrap());
    let (ja, jb) = (read(&a), read(&b1));
    let (sa, sb) = (
        ja["rosbags"]["/joint_states"].as_array().unwrap(),
        jb["rosbags"]["/joint_states"].as_array().unwrap(),
    );
    assert_eq!(sa.len(), 101);
    assert_eq!(sb.len(), 101);
    for (x, y) in sa.iter().zip(sb) {
        assert_eq!(x["log_time"], y["log_time"]);
        assert_eq!(
            x["msg"]["position"], y["msg"]["position"],
            "at {}",
            x["log_time"]
        );
        assert_eq!(x["msg"]["effort"], y["msg"]["effort"]);
    }
    let q_end = sb[100]["msg"]["position"][0].as_f64().unwrap();
    assert!(q_end.abs() > 0.05, "the torque moved joint 1: {q_end}");
    // The inputs are in the output too, re-logged at sim time.
    assert_eq!(jb["channels"]["/joint_commands"]["count"], 11);
    assert_eq!(
        jb["rosbags"]["/joint_commands"][3]["log_time"]
            .as_u64()
            .unwrap(),
        300_000_000
    );
}

#[test]
fn bad_commands_are_rejected_or_clamped_and_the_replay_goes_on() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let spec = json!([
        {"t": 0.0, "topic": "/joint_commands", "name": ["panda_joint1"], "effort": [200.0]},
        {"t": 0.1, "topic": "/joint_commands", "name": ["elbow"], "effort": [1.0]},
        {"t": 0.2, "topic": "/joint_commands", "name": ["panda_joint2"], "effort": [f64::NAN]},
        {"t": 0.3, "topic": "/effort_controller/commands", "data": [1.0, 2.0]},
        {"t": 0.4, "topic": "/joint_commands", "name": ["panda_joint1", "panda_joint2"], "effort": [1.0]},
        {"t": 0.5, "topic": "/effort_controller/commands", "data": [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]}
    ]);
    // JSON has no NaN: write it by hand.
    let text = spec.to_string().replace("null", "NaN");
    let spec_path = d.join("bad.json");
    std::fs::write(&spec_path, text).unwrap();
    let cmds = d.join("bad.mcap");
    run_py(
        "write_commands.py",
        &[cmds.to_str().unwrap(), spec_path.to_str().unwrap()],
    );
    let out = d.join("out.mcap");
    let o = soft_skin(&[
        "replay",
        "--input",
        cmds.to_str().unwrap(),
        "--scene",
        repo("urdf/panda_box.scene.toml").to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
    ]);
    let e = stderr(&o);
    assert!(o.status.success(), "{e}");
    assert!(!e.contains("panicked"), "{e}");
    for needle in [
        "joint 'panda_joint1' effort 200 beyond its URDF limit 87: clamped",
        "unknown joint 'elbow'",
        "joint 'panda_joint2' has effort NaN: rejected",
        "2 values for 9 joints: rejected",
        "2 names but 1 efforts: rejected",
    ] {
        assert!(e.contains(needle), "expected {needle:?} in {e}");
    }
    assert!(
        stdout(&o).contains("6 inputs (2 applied, 4 rejected)"),
        "{}",
        stdout(&o)
    );
    // The output is whole and readable.
    assert_eq!(read(&out)["channels"]["/joint_states"]["count"], 51);
}

#[test]
fn broken_or_unsuitable_files_give_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let urdf = repo("urdf/double_pendulum.urdf");
    let replay = |input: &Path, out: &Path| {
        soft_skin(&[
            "replay",
            "--input",
            input.to_str().unwrap(),
            "--urdf",
            urdf.to_str().unwrap(),
            "--output",
            out.to_str().unwrap(),
        ])
    };
    // Many commands, then the file cut at 60 %: what is readable is replayed, and it says where
    // it stopped.
    let spec: Vec<Value> = (0..2000)
        .map(|k| json!({"t": k as f64 * 0.001, "topic": "/effort_controller/commands", "data": [0.1, -0.1]}))
        .collect();
    let cmds = write_commands(d, "many", &Value::Array(spec));
    let bytes = std::fs::read(&cmds).unwrap();
    let cut = d.join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() * 6 / 10]).unwrap();
    let out = d.join("cut_out.mcap");
    let o = replay(&cut, &out);
    let e = stderr(&o);
    assert!(o.status.success(), "{e}");
    assert!(e.contains("cut.mcap: stopped reading after"), "{e}");
    let n: u64 = stdout(&o)
        .split_whitespace()
        .nth(1)
        .and_then(|w| w.parse().ok())
        .unwrap();
    assert!(n > 100 && n < 2000, "replayed {n} of 2000");
    assert!(
        read(&out)["channels"]["/joint_states"]["count"]
            .as_u64()
            .unwrap()
            > 1
    );
    // Garbage, and a file with no command topic: exit 2 with a message naming the file.
    let junk = d.join("junk.mcap");
    std::fs::write(&junk, b"definitely not an mcap file, just some bytes").unwrap();
    let o = replay(&junk, &d.join("o1.mcap"));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("junk.mcap"), "{}", stderr(&o));
    assert!(!stderr(&o).contains("panicked"));
    let rec = d.join("outputs_only.mcap");
    let o = soft_skin(&[
        "simulate",
        "--scene",
        repo("urdf/block_drop.scene.toml").to_str().unwrap(),
        "--duration",
        "0.05",
        "--record",
        rec.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let o = replay(&rec, &d.join("o2.mcap"));
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("no /joint_commands") && e.contains("/joint_states"),
        "{e}"
    );
}

/// /collision_object from an independent writer: an ADD on link2 gives contacts on link2 only
/// until a MOVE takes the object away; a malformed object is rejected by id; the single command
/// at t = 0 decays to zero torque after the 0.5 s timeout; the replay repeats byte for byte.
#[test]
fn collision_objects_and_the_command_timeout_in_a_replay() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let spec = json!([
        {"t": 0.0, "topic": "/joint_commands", "name": ["joint1"], "effort": [0.5]},
        // A 2 cm slab beside link2, 5 mm into its skin (link2's frame at arrival).
        {"t": 0.2, "topic": "/collision_object", "id": "probe", "frame": "link2", "operation": 0,
         "boxes": [[0.02, 0.2, 0.2, 0.025, 0.0, -0.25]]},
        {"t": 0.25, "topic": "/collision_object", "id": "bad", "frame": "world", "operation": 0,
         "boxes": [[0.02, -0.2, 0.2, 3.0, 0.0, 0.0]]},
        {"t": 0.4, "topic": "/collision_object", "id": "probe", "frame": "world", "operation": 3,
         "pose": [5.0, 5.0, 5.0]},
        {"t": 0.45, "topic": "/collision_object", "id": "probe", "frame": "world", "operation": 3,
         "pose": [5.01, 5.0, 5.0]},
        {"t": 0.6, "topic": "/collision_object", "id": "probe", "frame": "", "operation": 1}
    ]);
    let input = write_commands(d, "objects", &spec);
    let urdf = repo("urdf/double_pendulum.urdf");
    let replay = |out: &Path| {
        soft_skin(&[
            "replay",
            "--input",
            input.to_str().unwrap(),
            "--urdf",
            urdf.to_str().unwrap(),
            "--output",
            out.to_str().unwrap(),
            "--duration",
            "0.8",
        ])
    };
    let (a, b) = (d.join("a.mcap"), d.join("b.mcap"));
    let o = replay(&a);
    let e = stderr(&o);
    assert!(o.status.success(), "{e}");
    assert!(
        e.contains("/collision_object 'bad': primitive 0: dimensions must be positive"),
        "{e}"
    );
    assert!(
        stdout(&o).contains("6 inputs (5 applied, 1 rejected)"),
        "{}",
        stdout(&o)
    );
    assert!(replay(&b).status.success());
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());

    let j = read(&a);
    assert_eq!(j["agree"], true);
    assert_eq!(j["channels"]["/collision_object"]["count"], 5);
    let t_of = |m: &Value| m["log_time"].as_u64().unwrap() as f64 * 1e-9;
    let mut touching = 0;
    for m in j["rosbags"]["/contacts"].as_array().unwrap() {
        let t = t_of(m);
        let cs = m["msg"]["contacts"].as_array().unwrap();
        if t < 0.2 - 1e-9 || t > 0.4 + 1e-9 {
            assert!(cs.is_empty(), "contacts at {t} s: {cs:?}");
        }
        for c in cs {
            assert_eq!(c["link"], "link2", "at {t}: {c}");
            assert_eq!(c["other_body"], "probe", "at {t}: {c}");
            touching += 1;
        }
    }
    assert!(touching > 0, "the slab never touched link2");
    // The command holds for its 0.5 s, then decays to zero.
    for m in j["rosbags"]["/joint_states"].as_array().unwrap() {
        let t = t_of(m);
        let effort = m["msg"]["effort"][0].as_f64().unwrap();
        if t <= 0.5 - 1e-9 {
            assert_eq!(effort, 0.5, "at {t} s");
        } else if t > 0.5 + 1e-9 {
            assert_eq!(effort, 0.0, "at {t} s");
        }
    }
}

/// The node's own timeline and replay's are the same even when the adaptive step halves (a
/// block lands: 11 rollbacks, steps of 0.25 … 1 ms; the two blocks colliding took none once the
/// pushes ramped over the step, issue 15): the node, unpaced, records a run; its
/// recording (no inputs: the scene on its own, with --duration) replays into the same /tf and
/// /contacts, bit for bit.
#[test]
fn the_node_and_replay_agree_through_rollbacks() {
    let dir = tempfile::tempdir().unwrap();
    let (live, again) = (dir.path().join("live.mcap"), dir.path().join("again.mcap"));
    let scene = repo("urdf/block_drop.scene.toml");
    let o = soft_skin(&[
        "node",
        "--scene",
        scene.to_str().unwrap(),
        "--loopback",
        "--duration",
        "1.0",
        "--record",
        live.to_str().unwrap(),
        "--ros-args",
        "-p",
        "realtime_factor:=0",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary = stdout(&o);
    let rollbacks: u64 = summary
        .split(", ")
        .find_map(|p| p.strip_suffix(" rollbacks"))
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("{summary}"));
    assert!(rollbacks > 0, "the test needs rollbacks: {summary}");
    let o = soft_skin(&[
        "replay",
        "--input",
        live.to_str().unwrap(),
        "--scene",
        scene.to_str().unwrap(),
        "--duration",
        "1.0",
        "--output",
        again.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("the scene runs on its own"),
        "{}",
        stderr(&o)
    );
    let (a, b) = (read(&live), read(&again));
    for topic in ["/tf", "/contacts"] {
        let (x, y) = (
            a["rosbags"][topic].as_array().unwrap(),
            b["rosbags"][topic].as_array().unwrap(),
        );
        assert_eq!(x.len(), 101, "{topic}");
        assert_eq!(x.len(), y.len(), "{topic}");
        for (m, n) in x.iter().zip(y) {
            assert!(m == n, "{topic} differs: live {m}\nreplay {n}");
        }
    }
    println!("node vs replay through {rollbacks} rollbacks: 101 /tf and /contacts identical");
}
