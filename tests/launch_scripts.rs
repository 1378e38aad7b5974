//! launch_scripts/soft_skin_node.sh starts the node as the launch file does, without ROS; the
//! node's ROS-style arguments are checked.

mod common;
use common::*;
use std::process::Command;

#[test]
fn the_node_script_runs_the_node_with_its_parameters() {
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("script.mcap");
    let o = Command::new(repo("launch_scripts/soft_skin_node.sh"))
        .arg(repo("urdf/panda_box.scene.toml"))
        .args(["--duration", "0.3", "--loopback", "--record"])
        .arg(&rec)
        .env("SOFT_SKIN_BIN", env!("CARGO_BIN_EXE_soft_skin"))
        .env("REALTIME_FACTOR", "0")
        .env("PUBLISH_RATE_HZ", "50")
        .env("NODE_NAME", "sim")
        .env("ROS_NAMESPACE", "/robot")
        .output()
        .unwrap();
    let e = stderr(&o);
    assert!(o.status.success(), "{e}");
    assert!(e.contains("soft_skin node /robot/sim"), "{e}");
    assert!(e.contains("publishing at 50 Hz, real-time factor 0"), "{e}");
    assert!(
        stdout(&o).contains("node stopped at t = 0.300 s"),
        "{}",
        stdout(&o)
    );
    let j: serde_json::Value =
        serde_json::from_str(&run_py("read_mcap.py", &[rec.to_str().unwrap()])).unwrap();
    // 0 … 0.3 s at 50 Hz.
    assert_eq!(j["channels"]["/joint_states"]["count"], 16);
}

#[test]
fn bad_ros_arguments_are_errors_naming_them() {
    let urdf = repo("urdf/pendulum.urdf");
    for (args, needle) in [
        (vec!["-p", "colour:=red"], "unknown parameter 'colour'"),
        (vec!["-p", "rate_hz:=-5"], "rate_hz: must be > 0"),
        (
            vec!["-p", "publish_rate_hz:=fast"],
            "publish_rate_hz: 'fast' is not a number",
        ),
        (vec!["-p", "realtime_factor"], "not NAME:=VALUE"),
        (vec!["-r", "/a:=/b"], "remapping '/a' is not supported"),
    ] {
        let mut a = vec![
            "node",
            "--urdf",
            urdf.to_str().unwrap(),
            "--loopback",
            "--ros-args",
        ];
        a.extend(args);
        let o = soft_skin(&a);
        assert_eq!(o.status.code(), Some(2), "{a:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(needle), "{a:?}: {}", stderr(&o));
    }
    let o = Command::new(env!("CARGO_BIN_EXE_soft_skin"))
        .args([
            "node",
            "--urdf",
            urdf.to_str().unwrap(),
            "--loopback",
            "--duration",
            "0.01",
        ])
        .env("ROS_DOMAIN_ID", "banana")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("ROS_DOMAIN_ID 'banana'"),
        "{}",
        stderr(&o)
    );
}
