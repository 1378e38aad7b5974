//! The node as a library module: built in-process on a world made in memory, run unpaced on
//! loopback; stopped by its duration, or by its stop flag from another thread; its recording
//! read back by independent readers (rosbags, mcap).

mod common;
use common::*;
use soft_skin::ros::node::{NodeOptions, Params, SimNode};
use soft_skin::sim::scene::{BodySpec, SceneFile};
use soft_skin::sim::world::World;
use std::sync::atomic::{AtomicBool, Ordering};

fn pendulum() -> World {
    let scene = SceneFile {
        bodies: vec![BodySpec {
            q0: [("joint1".to_string(), 0.3)].into(),
            ..BodySpec::new("robot", repo("urdf/double_pendulum.urdf"))
        }],
        ..SceneFile::default()
    };
    World::new(&scene).unwrap()
}

fn unpaced() -> Params {
    Params {
        realtime_factor: 0.0,
        ..Params::default()
    }
}

#[test]
fn a_node_runs_in_process_for_its_duration_and_records_it() {
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("node.mcap");
    let options = NodeOptions {
        record: Some(rec.clone()),
        duration: Some(0.3),
        loopback: true,
        domain: 91,
        rate_given: false,
    };
    let node = SimNode::new(pendulum(), unpaced(), options).unwrap();
    assert_eq!(node.world().bodies.len(), 1);
    let summary = node.run(&AtomicBool::new(false)).unwrap();
    println!("{summary}");
    assert_eq!(summary.steps, 300);
    assert_eq!(summary.t, 0.3);
    assert_eq!(summary.rollbacks, 0);
    let j: serde_json::Value =
        serde_json::from_str(&run_py("read_mcap.py", &[rec.to_str().unwrap()])).unwrap();
    assert_eq!(j["agree"], true, "the two readers disagree");
    // 100 Hz over 0.3 s, both ends: 31 of each output.
    for topic in [
        "/clock",
        "/joint_states",
        "/tf",
        "/contacts",
        "/contact_wrenches",
    ] {
        assert_eq!(j["channels"][topic]["count"], 31, "{topic}");
    }
    let last = j["rosbags"]["/joint_states"]
        .as_array()
        .unwrap()
        .last()
        .unwrap();
    assert_eq!(last["msg"]["header"]["stamp"]["sec"], 0);
    assert_eq!(last["msg"]["header"]["stamp"]["nanosec"], 300_000_000);
}

#[test]
fn a_node_without_a_duration_stops_when_told() {
    let options = NodeOptions {
        loopback: true,
        domain: 92,
        ..NodeOptions::default()
    };
    let node = SimNode::new(pendulum(), unpaced(), options).unwrap();
    let stop = AtomicBool::new(false);
    let summary = std::thread::scope(|s| {
        let running = s.spawn(|| node.run(&stop));
        std::thread::sleep(std::time::Duration::from_millis(300));
        stop.store(true, Ordering::SeqCst);
        running.join().unwrap()
    })
    .unwrap();
    println!("{summary}");
    assert!(summary.steps > 0 && summary.t > 0.0, "{summary}");
    // Nobody subscribed and nothing recorded: the 100 Hz outputs were not even built.
    assert!(summary.outputs_skipped > 0, "{summary}");
}
