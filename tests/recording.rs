//! MCAP recordings (`simulate --scene … --record`) read back by two independent readers:
//! rosbags' AnyReader and mcap + mcap-ros2-support (Python, pinned, in a venv under target/).

mod common;
use common::*;
use soft_skin::cli::csv::Table;
use std::process::Command;

#[test]
fn a_recording_is_decoded_by_independent_readers_with_the_simulated_values() {
    let dir = tempfile::tempdir().unwrap();
    let (mcap, csv) = (dir.path().join("run.mcap"), dir.path().join("run.csv"));
    let o = soft_skin(&[
        "simulate",
        "--scene",
        repo("urdf/panda_box.scene.toml").to_str().unwrap(),
        "--duration",
        "0.3",
        "--csv",
        csv.to_str().unwrap(),
        "--record",
        mcap.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value =
        serde_json::from_str(&run_py("read_mcap.py", &[mcap.to_str().unwrap()])).unwrap();
    assert_eq!(j["profile"], "ros2");
    let expect = [
        ("/clock", "rosgraph_msgs/msg/Clock", "reliability: 2"),
        (
            "/joint_states",
            "sensor_msgs/msg/JointState",
            "reliability: 1",
        ),
        ("/tf", "tf2_msgs/msg/TFMessage", "depth: 100"),
        (
            "/contacts",
            "soft_skin_msgs/msg/ContactArray",
            "reliability: 1",
        ),
        (
            "/contact_wrenches",
            "soft_skin_msgs/msg/LinkWrenchArray",
            "reliability: 1",
        ),
    ];
    for (topic, ty, qos) in expect {
        let c = &j["channels"][topic];
        assert_eq!(c["type"], ty, "{topic}");
        assert_eq!(c["encoding"], "cdr");
        assert_eq!(c["schema_encoding"], "ros2msg");
        assert!(
            c["qos"].as_str().unwrap().contains(qos),
            "{topic}: {}",
            c["qos"]
        );
        // 0 … 0.3 s every 10 ms.
        assert_eq!(c["count"], 31, "{topic}");
    }
    // Fixed joints once on /tf_static, transient local.
    let st = &j["channels"]["/tf_static"];
    assert_eq!(st["count"], 1);
    assert!(
        st["qos"].as_str().unwrap().contains("durability: 1"),
        "{}",
        st["qos"]
    );
    let fixed = j["rosbags"]["/tf_static"][0]["msg"]["transforms"]
        .as_array()
        .unwrap();
    let pairs: Vec<(String, String)> = fixed
        .iter()
        .map(|t| {
            (
                t["header"]["frame_id"].as_str().unwrap().to_string(),
                t["child_frame_id"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    for want in [
        ("world", "panda_link0"),
        ("panda_link7", "panda_link8"),
        ("panda_link8", "panda_hand"),
    ] {
        assert!(
            pairs.contains(&(want.0.to_string(), want.1.to_string())),
            "{want:?} not in {pairs:?}"
        );
    }
    // /tf: each movable link from its parent; the joint's own rotation, in its transform.
    let tf0 = j["rosbags"]["/tf"][0]["msg"]["transforms"]
        .as_array()
        .unwrap();
    assert!(tf0
        .iter()
        .any(|t| t["header"]["frame_id"] == "panda_link0" && t["child_frame_id"] == "panda_link1"));
    assert!(!tf0.iter().any(|t| t["child_frame_id"] == "panda_hand"));
    // The skin at 10 Hz: one TRIANGLE_LIST marker per coated link, in the link's frame.
    assert_eq!(
        j["channels"]["/skin"]["type"],
        "visualization_msgs/msg/MarkerArray"
    );
    let skins = j["rosbags"]["/skin"].as_array().unwrap();
    assert_eq!(skins.len(), 4, "0, 0.1, 0.2, 0.3 s");
    let markers = skins[3]["msg"]["markers"].as_array().unwrap();
    let frames: Vec<&str> = markers
        .iter()
        .map(|m| m["header"]["frame_id"].as_str().unwrap())
        .collect();
    assert_eq!(frames.len(), 9, "{frames:?}");
    assert!(frames.contains(&"panda_hand") && frames.contains(&"panda_link0"));
    for m in markers {
        assert_eq!(m["type"], 11);
        let pts = m["points"].as_array().unwrap();
        assert!(!pts.is_empty() && pts.len() % 3 == 0);
        // Link-frame points: within the arm's reach of the link's origin (link 5's capsule ends
        // 0.40 m from it; the skin passes through points on it).
        for p in pts {
            let r = (p["x"].as_f64().unwrap().powi(2)
                + p["y"].as_f64().unwrap().powi(2)
                + p["z"].as_f64().unwrap().powi(2))
            .sqrt();
            assert!(r < 0.45, "{r}");
        }
    }
    assert_eq!(j["mcap_ros2_count"], 160, "mcap_ros2 decoded every message");
    assert_eq!(j["agree"], true, "the two readers decode the same values");

    // The recorded joint states are the simulated ones, bit for bit, at sim-time log times.
    let t = Table::read(&csv).unwrap();
    let names: Vec<String> = (1..=7).map(|k| format!("panda_joint{k}")).collect();
    let states = j["rosbags"]["/joint_states"].as_array().unwrap();
    let contacts = j["rosbags"]["/contacts"].as_array().unwrap();
    let mut pushing = 0;
    for (k, s) in states.iter().enumerate() {
        let row = &t.rows[k * 10];
        let time = row[0];
        let m = &s["msg"];
        assert_eq!(s["log_time"].as_u64().unwrap(), (time * 1e9).round() as u64);
        let stamp = &m["header"]["stamp"];
        assert_eq!(
            stamp["sec"].as_u64().unwrap() * 1_000_000_000 + stamp["nanosec"].as_u64().unwrap(),
            (time * 1e9).round() as u64
        );
        for (i, n) in names.iter().enumerate() {
            assert_eq!(m["name"][i], n.as_str());
            let q = t.column(&format!("q_{n}")).unwrap();
            assert_eq!(m["position"][i].as_f64().unwrap(), row[q], "{n} at {time}");
        }
        // The contacts' forces add up to the CSV's total normal force on the obstacles.
        let fz: f64 = contacts[k]["msg"]["contacts"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c["force"]["z"].as_f64().unwrap())
            .sum();
        let col = t.column("contact_force_z").unwrap();
        assert!((fz - row[col]).abs() <= 1e-12 * row[col].abs().max(1.0));
        let on_box = contacts[k]["msg"]["contacts"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|c| c["other_body"] == "box" && c["link"] == "panda_hand")
            .count();
        pushing += (on_box > 0) as usize;
    }
    assert!(
        pushing > 20,
        "the hand is on the box in {pushing} of 31 records"
    );
}

#[test]
fn a_recording_cut_short_by_sigkill_keeps_its_completed_chunks() {
    let dir = tempfile::tempdir().unwrap();
    let mcap = dir.path().join("killed.mcap");
    let mut child = Command::new(env!("CARGO_BIN_EXE_soft_skin"))
        .args([
            "simulate",
            "--scene",
            repo("urdf/panda_push.scene.toml").to_str().unwrap(),
            "--duration",
            "10000",
            "--record",
            mcap.to_str().unwrap(),
            "--record-every",
            "0.001",
        ])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Wait until a few chunks (~0.35 MB each compressed, one /skin message and ~10 ticks) are on
    // disk, then SIGKILL.
    let t0 = std::time::Instant::now();
    while std::fs::metadata(&mcap).map(|m| m.len()).unwrap_or(0) < 1_500_000 {
        assert!(t0.elapsed().as_secs() < 60, "the recording does not grow");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let j: serde_json::Value = serde_json::from_str(&run_py(
        "read_mcap.py",
        &[mcap.to_str().unwrap(), "--stream"],
    ))
    .unwrap();
    // What was written before the kill is whole records and one unfinished record at the end;
    // the independent reader decodes every completed chunk and stops only at that tail. (A count
    // of messages would depend on when the kill lands: one /skin message fills a chunk.)
    println!("killed recording: {j}");
    let complete = j["complete_chunks"].as_u64().unwrap();
    assert!(complete >= 2, "{j}");
    assert_eq!(j["stream_chunks"].as_u64(), Some(complete), "{j}");
    // Unfinished: the chunk being written, or the message indexes that follow a chunk (the
    // writes are buffered, so the file may end at any byte).
    let tail = &j["tail"];
    if !tail.is_null() {
        assert!(
            tail["opcode"] == 0x06 || tail["opcode"] == 0x07 || tail["why"] == "header cut off",
            "the unfinished record is a chunk or its index: {j}"
        );
    }
    let topics = &j["topics"];
    let ticks = topics["/clock"].as_u64().unwrap();
    assert!(ticks >= 10, "{j}");
    // A tick's messages may straddle the last chunk boundary: one tick at most is short.
    for topic in ["/joint_states", "/tf", "/contacts"] {
        let n = topics[topic].as_u64().unwrap();
        assert!(n.abs_diff(ticks) <= 1, "{topic}: {j}");
    }
    assert!(topics["/skin"].as_u64().unwrap() >= 1, "{j}");
}

/// The node does output work only when someone needs it: without a subscriber or a recording
/// every skin time and every 100 Hz output (but /clock) is passed over; recorded, the skin goes
/// into the MCAP.
#[test]
fn the_node_draws_the_skin_only_for_a_subscriber_or_a_recording() {
    let dir = tempfile::tempdir().unwrap();
    let mcap = dir.path().join("node.mcap");
    let scene = repo("urdf/block_drop.scene.toml");
    let node = |extra: &[&str]| {
        let mut a = vec![
            "node",
            "--scene",
            scene.to_str().unwrap(),
            "--loopback",
            "--duration",
            "1.0",
        ];
        a.extend_from_slice(extra);
        a.extend_from_slice(&["--ros-args", "-p", "realtime_factor:=0"]);
        let o = soft_skin(&a);
        assert!(o.status.success(), "{}", stderr(&o));
        stdout(&o)
    };
    let counts = |summary: &str| -> (u64, u64) {
        let s = summary
            .split("skin ")
            .nth(1)
            .unwrap_or_else(|| panic!("{summary}"));
        let (sent, rest) = s.split_once(" sent / ").unwrap();
        let skipped = rest.split_once(' ').unwrap().0;
        (sent.parse().unwrap(), skipped.parse().unwrap())
    };
    let outputs_skipped = |summary: &str| -> u64 {
        let s = summary
            .split("outputs ")
            .nth(1)
            .unwrap_or_else(|| panic!("{summary}"));
        s.split_once(' ').unwrap().0.parse().unwrap()
    };
    let alone = node(&[]);
    assert_eq!(counts(&alone), (0, 11), "{alone}"); // t = 0, 0.1, … 1.0
    assert_eq!(outputs_skipped(&alone), 101, "{alone}"); // every 10 ms
    let recorded = node(&["--record", mcap.to_str().unwrap()]);
    let (sent, skipped) = counts(&recorded);
    assert!(sent >= 1 && skipped == 0, "{recorded}");
    assert_eq!(outputs_skipped(&recorded), 0, "{recorded}");
    let j: serde_json::Value =
        serde_json::from_str(&run_py("read_mcap.py", &[mcap.to_str().unwrap()])).unwrap();
    let skins = j["rosbags"]["/skin"].as_array().map_or(0, |v| v.len());
    assert_eq!(skins as u64, sent, "skin messages in the recording");
}
