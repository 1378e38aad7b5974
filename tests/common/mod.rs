//! Helpers shared by the integration tests: paths, running the binary.
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::{Command, Output};

pub fn repo(p: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// `../shared/…`, the project's shared folder beside the checkout.
pub fn shared(p: &str) -> PathBuf {
    repo("../shared").join(p)
}

pub fn soft_skin(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_soft_skin"))
        .args(args)
        .output()
        .expect("runs the soft_skin binary")
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// `NAME=VAL,…` with full precision, for --q0/--v0/--torque.
pub fn assignments(pairs: &[(String, f64)]) -> String {
    pairs
        .iter()
        .map(|(n, v)| format!("{n}={v:?}"))
        .collect::<Vec<_>>()
        .join(",")
}

/// The Python peers the tests use (independent MCAP readers, Cyclone DDS), pinned:
/// tests/py/requirements.txt
/// (which .ci/run installs the same way).
pub const PY_REQUIREMENTS: &str = include_str!("../py/requirements.txt");

/// A venv under target/pyenv with [`PY_REQUIREMENTS`], made on first use (by whichever test gets there
/// first; the others wait). Panics, loudly, if it cannot be made: the tests never skip.
pub fn python() -> PathBuf {
    let dir = repo("target/pyenv");
    let py = dir.join("bin/python");
    let ready = dir.join("ready");
    let lock = repo("target/pyenv.lock");
    // Ready, with these very requirements (a changed pin remakes it).
    let is_ready = || std::fs::read_to_string(&ready).is_ok_and(|r| r == PY_REQUIREMENTS);
    loop {
        if is_ready() {
            return py;
        }
        if std::fs::create_dir(&lock).is_ok() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(200));
    }
    // We hold the lock: make the venv (again, if a run was cut short).
    let run = |c: &mut Command| {
        let o = c.output().expect("runs python3");
        assert!(
            o.status.success(),
            "making the test venv failed ({c:?}): {}",
            String::from_utf8_lossy(&o.stderr)
        );
    };
    if !is_ready() {
        run(Command::new("python3")
            .args(["-m", "venv", "--clear"])
            .arg(&dir));
        run(Command::new(&py)
            .args(["-m", "pip", "install", "--quiet", "-r"])
            .arg(repo("tests/py/requirements.txt")));
        std::fs::write(&ready, PY_REQUIREMENTS).unwrap();
    }
    let _ = std::fs::remove_dir(&lock);
    py
}

/// Runs `script` (under tests/py/) with the test venv's Python; its stdout, or a panic with
/// its stderr.
pub fn run_py(script: &str, args: &[&str]) -> String {
    let o = Command::new(python())
        .arg(repo("tests/py").join(script))
        .args(args)
        .output()
        .expect("runs the venv's python");
    assert!(
        o.status.success(),
        "{script} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// A valid two-joint arm (a revolute shoulder, a continuous elbow, no collision geometry):
/// the base that the URDF tests break or extend.
pub const TWO_JOINTS: &str = r#"<?xml version="1.0"?>
<robot name="two_links">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="l1"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="2"/>
  </joint>
  <link name="l1">
    <inertial>
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.005"/>
    </inertial>
  </link>
  <joint name="j2" type="continuous">
    <parent link="l1"/>
    <child link="l2"/>
    <origin xyz="0 0 0.4" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <link name="l2">
    <inertial>
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.002"/>
    </inertial>
  </link>
</robot>
"#;

/// A summary's `momentum_start` and `momentum_end` (world frame: linear, then angular about the
/// origin).
#[allow(dead_code)]
pub fn momenta(summary: &serde_json::Value) -> (Vec<f64>, Vec<f64>) {
    let m = |k: &str| -> Vec<f64> {
        summary[k]
            .as_array()
            .unwrap_or_else(|| panic!("no {k} in the summary"))
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    (m("momentum_start"), m("momentum_end"))
}

/// example-robot-data's share directory in the test venv (its robots and their meshes).
pub fn robot_share() -> std::path::PathBuf {
    let py = python();
    let out = std::process::Command::new(&py)
        .args([
            "-c",
            "import sysconfig; print(sysconfig.get_paths()['purelib'])",
        ])
        .output()
        .unwrap();
    let site = String::from_utf8_lossy(&out.stdout).trim().to_string();
    let share = std::path::Path::new(&site).join("cmeel.prefix/share");
    assert!(
        share.join("example-robot-data/robots").is_dir(),
        "example-robot-data is not in the test venv: {}",
        share.display()
    );
    share
}

/// The bundled pendulum with its pivot limited to [0.5, 2] rad, written as `stop.urdf` in `dir`.
pub fn limited_pendulum(dir: &std::path::Path) -> PathBuf {
    let urdf = dir.join("stop.urdf");
    let text = std::fs::read_to_string(repo("urdf/pendulum.urdf"))
        .unwrap()
        .replacen(
            r#"<joint name="pivot" type="continuous">"#,
            r#"<joint name="pivot" type="revolute"><limit lower="0.5" upper="2" effort="10" velocity="10"/>"#,
            1,
        );
    std::fs::write(&urdf, text).unwrap();
    urdf
}

/// A scene file `name` in `dir` from `text`, its `URDF/` standing for the bundled models.
pub fn write_scene(dir: &std::path::Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    let urdf = repo("urdf");
    std::fs::write(&p, text.replace("URDF/", &format!("{}/", urdf.display()))).unwrap();
    p
}

/// A run's summary JSON.
pub fn summary(p: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

/// `simulate --scene` with `extra` arguments: its summary and CSV (written beside the scene).
pub fn run_scene(
    scene: &std::path::Path,
    extra: &[&str],
) -> (serde_json::Value, soft_skin::cli::csv::Table) {
    let dir = scene.parent().unwrap();
    let (s, c) = (dir.join("out.json"), dir.join("out.csv"));
    let mut args = vec![
        "simulate",
        "--scene",
        scene.to_str().unwrap(),
        "--summary",
        s.to_str().unwrap(),
        "--csv",
        c.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let o = soft_skin(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    (summary(&s), soft_skin::cli::csv::Table::read(&c).unwrap())
}

/// Cyclone DDS on the loopback without multicast: `lo` has no MULTICAST flag here, so the node
/// runs with `--loopback` (RustDDS on 127.0.0.1) and Cyclone with unicast discovery on `lo`.
pub const CYCLONE_LOOPBACK: &str =
    "<General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces>\
<AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto\
</ParticipantIndex><Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery>";

/// `soft_skin NODE_ARGS…` in ROS domain `domain` beside the Cyclone DDS peer
/// `tests/py/SCRIPT PEER_ARGS…`; when the peer is done the node gets SIGINT. The peer's output
/// and the node's.
pub fn node_beside_peer(
    node_args: &[&str],
    domain: &str,
    script: &str,
    peer_args: &[&str],
) -> (Output, Output) {
    use std::process::Stdio;
    let node = Command::new(env!("CARGO_BIN_EXE_soft_skin"))
        .args(node_args)
        .env("ROS_DOMAIN_ID", domain)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let peer = Command::new(python())
        .arg(repo(&format!("tests/py/{script}")))
        .args(peer_args)
        .env("ROS_DOMAIN_ID", domain)
        .env("CYCLONEDDS_URI", CYCLONE_LOOPBACK)
        .output()
        .unwrap();
    unsafe {
        libc::kill(node.id() as i32, libc::SIGINT);
    }
    (peer, node.wait_with_output().unwrap())
}
