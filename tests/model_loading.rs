//! URDF → model: bases, fixed-joint merging, frames, Pinocchio's joint order, and ABA against
//! Pinocchio at the states `../shared/anchors/pin_bench.sh` draws (kept in tests/data).

mod common;
use common::*;
use soft_skin::dynamics::kinematics::{forward_kinematics, frame_poses};
use soft_skin::dynamics::spatial::Pose;
use soft_skin::dynamics::{Scratch, State};
use soft_skin::model::{load_urdf, load_urdf_str, BaseMode, JointMotion, LoadOptions};
use std::path::Path;

fn opts(base: BaseMode) -> LoadOptions {
    LoadOptions {
        base,
        ..Default::default()
    }
}

#[test]
fn aba_matches_pinocchio_at_its_benchmark_states() {
    for (robot, urdf, floating) in [
        (
            "dpend",
            "urdf/double_pendulum/double_pendulum_simple.urdf",
            false,
        ),
        ("ur5", "urdf/ur5/ur5_robot.urdf", false),
        ("panda", "urdf/panda/panda.urdf", false),
        ("talos", "urdf/talos/talos_reduced.urdf", true),
    ] {
        let state = repo(&format!("tests/data/pinocchio_states/{robot}.state.txt"));
        let mut args = vec![
            "bench",
            "dynamics",
            "--calls",
            "10",
            "--repeats",
            "1",
            "--urdf",
        ];
        let u = shared(urdf);
        args.push(u.to_str().unwrap());
        args.push("--pin-state");
        args.push(state.to_str().unwrap());
        if floating {
            args.push("--floating-base");
        }
        let o = soft_skin(&args);
        assert!(o.status.success(), "{robot}: {}", stderr(&o));
        let out = stdout(&o);
        let check: f64 = out
            .split_whitespace()
            .find_map(|kv| kv.strip_prefix("check_aba="))
            .expect("check_aba printed")
            .parse()
            .unwrap();
        println!("{robot}: max |ddq - ddq_pinocchio| = {check:.2e}");
        // About 10–400× what is measured (2.3e-13 on dpend, 5.3e-15 on the UR5), so that a
        // regression shows.
        assert!(
            check < 2e-12,
            "{robot}: max |ddq - ddq_pinocchio| = {check:e}"
        );
        for key in ["aba_ns=", "rnea_ns=", "crba_ns=", "step_rk4_ns="] {
            assert!(out.contains(key), "{out}");
        }
    }
}

#[test]
fn talos_pinocchio_order_is_depth_first_by_name() {
    let m = load_urdf(
        &shared("urdf/talos/talos_reduced.urdf"),
        &opts(BaseMode::Floating),
    )
    .unwrap()
    .model;
    let order: Vec<&str> = m
        .pinocchio_order
        .iter()
        .map(|&b| m.bodies[b].joint.as_str())
        .collect();
    assert_eq!(order[0], "root_joint");
    assert_eq!(
        &order[1..4],
        &["leg_left_1_joint", "leg_left_2_joint", "leg_left_3_joint"]
    );
    assert_eq!(order[13], "torso_1_joint");
    assert_eq!(order[15], "arm_left_1_joint");
    assert_eq!(order[22], "gripper_left_joint");
    assert_eq!(order[31], "head_1_joint");
    assert_eq!(order.len(), 33);
    assert_eq!(m.nq, 39);
    assert_eq!(m.nv, 38);
    // Our own layout is URDF file order: torso first.
    assert_eq!(m.v_names()[6], "torso_1_joint");
}

#[test]
fn fixed_joints_merge_but_keep_their_frames() {
    let m = load_urdf(&shared("urdf/panda/panda.urdf"), &opts(BaseMode::Auto))
        .unwrap()
        .model;
    assert!(!m.floating_base());
    assert_eq!(m.nv, 9);
    // link0 sits on the world; hand, link8 and tcp are merged into link7.
    let hand = m.frame_index("panda_hand").unwrap();
    let link7 = m.body_index("panda_link7").unwrap();
    assert_eq!(m.frames[hand].body, Some(link7));
    assert_eq!(m.frames[m.frame_index("panda_link0").unwrap()].body, None);
    // At q = 0 the flange (link8) is at x = 0.088, z = 0.333 + 0.316 + 0.384 - 0.107 = 0.926
    // (Franka's published kinematics), pointing down; the TCP is 0.1034 m further down.
    let mut s = Scratch::new(&m);
    let st = State::new(&m);
    forward_kinematics(&m, &st.q, &st.v, &mut s);
    let mut poses = vec![Pose::IDENTITY; m.frames.len()];
    frame_poses(&m, &s, &mut poses);
    let flange = poses[m.frame_index("panda_link8").unwrap()].trans;
    assert!(
        (flange.x - 0.088).abs() < 1e-9 && flange.y.abs() < 1e-9,
        "{flange:?}"
    );
    assert!((flange.z - 0.926).abs() < 1e-9, "{flange:?}");
    let tcp = poses[m.frame_index("panda_hand_tcp").unwrap()].trans;
    assert!(
        (tcp.x - 0.088).abs() < 1e-9 && (tcp.z - (0.926 - 0.1034)).abs() < 1e-9,
        "{tcp:?}"
    );
    // The merged inertia: total mass is every link's mass but link0's (on the world).
    let urdf_mass = 4.970684
        + 0.646926
        + 3.228604
        + 3.587895
        + 1.225946
        + 1.666555
        + 0.735522
        + 0.73
        + 0.015
        + 0.015;
    assert!(
        (m.total_mass() - urdf_mass).abs() < 1e-12,
        "{}",
        m.total_mass()
    );
}

const FLOATING: &str = r#"<robot name="flyer">
  <link name="world"/>
  <joint name="free" type="floating"><parent link="world"/><child link="body"/>
    <origin xyz="0 0 1" rpy="0 0 0"/></joint>
  <link name="body"><inertial><mass value="2"/>
    <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.3"/></inertial></link>
  <joint name="hinge" type="continuous"><parent link="body"/><child link="arm"/>
    <axis xyz="0 0 1"/></joint>
  <link name="arm"><inertial><origin xyz="0.2 0 0"/><mass value="0.5"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
</robot>"#;

#[test]
fn a_urdf_floating_joint_from_world_floats_and_can_be_locked() {
    let p = Path::new("flyer.urdf");
    let m = load_urdf_str(FLOATING, p, &opts(BaseMode::Auto))
        .unwrap()
        .model;
    assert!(m.floating_base());
    assert_eq!((m.nq, m.nv), (8, 7));
    assert_eq!(
        m.q_names()[..7],
        ["base_x", "base_y", "base_z", "base_qx", "base_qy", "base_qz", "base_qw"]
    );
    assert_eq!(m.bodies[0].motion, JointMotion::Free);
    let locked = load_urdf_str(FLOATING, p, &opts(BaseMode::Fixed)).unwrap();
    assert!(!locked.model.floating_base());
    assert_eq!(locked.model.nv, 1);
    assert!(locked
        .warnings
        .iter()
        .any(|w| w.contains("floating joint locked")));
}

#[test]
fn package_paths_resolve_the_panda_meshes() {
    let o = LoadOptions {
        base: BaseMode::Auto,
        package_paths: soft_skin::model::PackagePaths {
            dirs: vec![shared("urdf")],
        },
        strict: false,
    };
    let l = load_urdf(&shared("urdf/panda/panda.urdf"), &o).unwrap();
    let meshes: Vec<_> = l
        .model
        .collisions
        .iter()
        .filter_map(|c| match &c.shape {
            soft_skin::model::Shape::Mesh { path, .. } => Some(path.clone()),
            _ => None,
        })
        .collect();
    assert!(meshes.len() >= 8);
    assert!(
        meshes
            .iter()
            .all(|p| p.as_ref().is_some_and(|p| p.is_file())),
        "{meshes:?}"
    );
    assert!(
        !l.warnings.iter().any(|w| w.contains("not found")),
        "{:?}",
        l.warnings
    );
}
