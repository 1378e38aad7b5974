//! Issue 16's grasp: the bundled urdf/panda_grasp.scene.toml (the coated Panda closes its
//! fingers on a 0.2 kg box under effort, its hold carried up 10 cm by waypoints, then held for
//! 3 s) holds the box by friction alone: it slips less than 1 mm against the hand over the hold,
//! and without friction the same scene leaves it on the table. Also the waypoints themselves
//! (a joint follows its reference; bad waypoints are refused by name), and the same grasp
//! through the node's /joint_commands from a Cyclone DDS peer.

mod common;
use common::*;
use soft_skin::sim::scene::SceneFile;
use soft_skin::sim::world::World;

/// `soft_skin bench grasp --json EXTRA…` on the bundled scene, which must succeed.
fn bench_grasp(extra: &[&str]) -> serde_json::Value {
    let scene = repo("urdf/panda_grasp.scene.toml");
    let mut args = vec![
        "bench",
        "grasp",
        "--json",
        "--scene",
        scene.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let o = soft_skin(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_str(stdout(&o).trim()).unwrap()
}

fn bundled() -> SceneFile {
    SceneFile::read(&repo("urdf/panda_grasp.scene.toml")).unwrap()
}

#[test]
fn the_grasp_lifts_the_box_and_holds_it_within_a_millimetre() {
    let g = bench_grasp(&[]);
    let f = |k: &str| g[k].as_f64().unwrap();
    println!(
        "grasp: box rose {:.2} mm, slipped at most {:.4} mm against the hand over the 3 s hold \
         ({} steps for {} nominal, {} rollbacks, {} forced)",
        f("rise_m") * 1e3,
        f("slip_m") * 1e3,
        g["steps"],
        g["nominal_steps"],
        g["rollbacks"],
        g["forced"]
    );
    assert_eq!((f("hold_from_s"), f("hold_to_s")), (1.5, 4.5));
    assert!(f("rise_m") > 0.095 && f("rise_m") < 0.105, "{g}");
    assert!(f("slip_m") < 1e-3, "{g}");
}

#[test]
fn without_friction_the_box_stays_on_the_table() {
    let g = bench_grasp(&["--frictionless"]);
    println!("frictionless grasp: {g}");
    assert!(g["rise_m"].as_f64().unwrap().abs() < 0.005, "{g}");
}

#[test]
fn a_held_joint_follows_its_waypoints() {
    // The panda alone, its hold carried from the ready pose to the lifted one: joint 4 ends
    // where the last waypoint puts it (within the hold's sag), and is between the two halfway.
    let mut scene = bundled();
    scene.bodies.truncate(1);
    scene.obstacles.clear();
    scene.duration = 2.5;
    let mut w = World::new(&scene).unwrap();
    let j4 = w.bodies[0]
        .model
        .bodies
        .iter()
        .find(|j| j.joint == "panda_joint4")
        .unwrap()
        .idx_q;
    let mut mid = f64::NAN;
    while w.t < scene.duration - 1e-9 {
        w.step().unwrap();
        if (w.t - 1.0).abs() < 1e-9 {
            mid = w.bodies[0].now.state.q[j4];
        }
    }
    let end = w.bodies[0].now.state.q[j4];
    println!("joint 4: {mid} at 1 s, {end} at 2.5 s (reference -2.19185, -2.0277)");
    assert!((end - -2.0277).abs() < 2e-3, "{end}");
    assert!(mid > -2.356 && mid < -2.0277, "{mid}");
    assert!((mid - -2.19185).abs() < 0.02, "{mid}");
}

#[test]
fn bad_waypoints_are_refused_by_name() {
    let base = std::fs::read_to_string(repo("urdf/panda_grasp.scene.toml")).unwrap();
    let dir = repo("urdf");
    for (from, to, want) in [
        ("t = 1.5", "t = 0.5", "waypoint[1].t"),
        ("t = 0.5", "t = -1", "waypoint[0].t"),
        ("t = 1.5", "t = nan", "waypoint[1].t"),
        (
            "q = { panda_joint2 = -0.68574,",
            "q = { panda_finger_joint1 = 0.01, panda_joint2 = -0.68574,",
            "waypoint[1].q.panda_finger_joint1",
        ),
        (
            "q = { panda_joint2 = -0.785,",
            "q = { panda_joint2 = inf,",
            "waypoint[0].q.panda_joint2",
        ),
        ("t = 1.5\n", "t = 1.5\nspeed = 2\n", "speed"),
    ] {
        let text = base.replacen(from, to, 1);
        assert_ne!(text, base, "{from}");
        let e = match SceneFile::parse(&text, &dir) {
            Err(e) => e.to_string(),
            Ok(s) => match World::new(&s) {
                Err(e) => e.to_string(),
                Ok(_) => panic!("accepted {to}"),
            },
        };
        assert!(e.contains(want), "{to}: {e}");
    }
}

/// The same grasp through the node: the scene without its finger torques and its lift 3 s
/// later (time for the peer to be discovered), the node at real time on the loopback, and a
/// Cyclone DDS peer (tests/py/dds_grasp_peer.py) that commands both fingers' 20 N on
/// /joint_commands and composes the hand's and the box's poses from /tf and /tf_static.
#[test]
fn the_grasp_holds_through_joint_commands_from_a_cyclone_peer() {
    let dir = tempfile::tempdir().unwrap();
    let urdf_dir = repo("urdf");
    let mut text = std::fs::read_to_string(urdf_dir.join("panda_grasp.scene.toml")).unwrap();
    let torque = "torque = { panda_finger_joint1 = -20, panda_finger_joint2 = -20 }\n";
    assert!(text.contains(torque));
    text = text.replace(torque, "");
    for (from, to) in [("t = 0.5\n", "t = 3.5\n"), ("t = 1.5\n", "t = 4.5\n")] {
        assert!(text.contains(from));
        text = text.replacen(from, to, 1);
    }
    for key in ["urdf = \"", "srdf = \"", "coating = \""] {
        text = text.replace(key, &format!("{key}{}/", urdf_dir.display()));
    }
    let scene = dir.path().join("grasp.scene.toml");
    std::fs::write(&scene, text).unwrap();
    let (peer, out) = node_beside_peer(
        &[
            "node",
            "--scene",
            scene.to_str().unwrap(),
            "--loopback",
            "--ros-args",
            "-p",
            "realtime_factor:=1",
        ],
        "47",
        "dds_grasp_peer.py",
        &[
            "--joints",
            "panda/panda_finger_joint1",
            "panda/panda_finger_joint2",
            "--effort",
            "-20",
            "--hand",
            "panda/panda_hand",
            "--box",
            "box/box",
            "--hold-from",
            "4.5",
            "--hold-to",
            "7.5",
        ],
    );
    let node_err = String::from_utf8_lossy(&out.stderr);
    assert!(
        peer.status.success(),
        "peer: {}\nnode: {node_err}",
        String::from_utf8_lossy(&peer.stderr)
    );
    assert_eq!(out.status.code(), Some(0), "node: {node_err}");
    let j: serde_json::Value =
        serde_json::from_str(String::from_utf8_lossy(&peer.stdout).trim()).unwrap();
    println!("grasp through /joint_commands: {j}");
    let f = |k: &str| j[k].as_f64().unwrap_or_else(|| panic!("{k}: {j}"));
    // Closed before the lift began, lifted about 10 cm, held within a millimetre.
    assert!(f("closing_from") < 3.0, "{j}");
    let rise = f("box_z_end") - f("box_z_start");
    assert!(rise > 0.09 && rise < 0.105, "rose {rise} m: {j}");
    assert!(f("hold_span") > 2.9 && f("hold_samples") > 100.0, "{j}");
    assert!(f("slip_max") < 1e-3, "{j}");
}

#[test]
fn bench_grasp_names_what_it_cannot_find() {
    let scene = repo("urdf/panda_grasp.scene.toml");
    let scene = scene.to_str().unwrap();
    for (args, want) in [
        (
            vec!["--hand", "panda/nope"],
            "body 'panda' has no link 'nope'",
        ),
        (vec!["--object", "crate/box"], "no body 'crate'"),
        (vec!["--object", "box"], "expected body/link"),
        (vec!["--hold-from", "9"], "within the scene's duration"),
    ] {
        let mut a = vec!["bench", "grasp", "--scene", scene];
        a.extend_from_slice(&args);
        let o = soft_skin(&a);
        assert!(!o.status.success(), "{args:?}");
        assert!(stderr(&o).contains(want), "{args:?}: {}", stderr(&o));
    }
}

/// The grasp over a class of boxes, not one: heavier (0.5 kg), narrower (3 cm) and wider (6 cm)
/// between the fingers (the fingers opened 5 mm more than the box each side), a 4 cm cube of
/// 0.1 kg, and friction 0.5: each lifted about 10 cm and held within a millimetre. And where
/// friction cannot carry it (0.5 kg at friction 0.05: 2 × 0.05 × 20 N = 2 N < 4.9 N) the box is
/// not lifted.
#[test]
fn the_grasp_holds_boxes_of_other_sizes_masses_and_frictions() {
    let dir = tempfile::tempdir().unwrap();
    let urdf = repo("urdf");
    let base = std::fs::read_to_string(urdf.join("panda_grasp.scene.toml")).unwrap();
    let coating = |file: &str, mu: f64| {
        std::fs::read_to_string(urdf.join(file))
            .unwrap()
            .replace("friction = 1.0", &format!("friction = {mu}"))
    };
    // (name, box size, mass, friction, lifted?)
    let cases: [(&str, [f64; 3], f64, f64, bool); 6] = [
        ("heavy", [0.05, 0.04, 0.06], 0.5, 1.0, true),
        ("narrow", [0.05, 0.03, 0.06], 0.2, 1.0, true),
        ("wide", [0.05, 0.06, 0.06], 0.2, 1.0, true),
        ("cube", [0.04, 0.04, 0.04], 0.1, 1.0, true),
        ("mu05", [0.05, 0.04, 0.06], 0.2, 0.5, true),
        ("slippery", [0.05, 0.04, 0.06], 0.5, 0.05, false),
    ];
    let mut report = Vec::new();
    for (name, [sx, sy, sz], m, mu, lifted) in cases {
        let i = |a: f64, b: f64| m * (a * a + b * b) / 12.0;
        let box_urdf = dir.path().join(format!("{name}.urdf"));
        std::fs::write(
            &box_urdf,
            format!(
                r#"<robot name="{name}"><link name="box"><inertial><mass value="{m}"/>
<inertia ixx="{}" ixy="0" ixz="0" iyy="{}" iyz="0" izz="{}"/></inertial>
<collision><geometry><box size="{sx} {sy} {sz}"/></geometry></collision></link></robot>"#,
                i(sy, sz),
                i(sx, sz),
                i(sx, sy)
            ),
        )
        .unwrap();
        let (box_c, hand_c) = (
            dir.path().join(format!("{name}.box.coating.toml")),
            dir.path().join(format!("{name}.hand.coating.toml")),
        );
        std::fs::write(&box_c, coating("grasp_box.coating.toml", mu)).unwrap();
        std::fs::write(&hand_c, coating("panda_grasp.coating.toml", mu)).unwrap();
        let open = sy / 2.0 + 0.005;
        let mut text = base
            .replace(
                "panda_finger_joint1 = 0.025, panda_finger_joint2 = 0.025",
                &format!("panda_finger_joint1 = {open}, panda_finger_joint2 = {open}"),
            )
            .replace(
                "position = [0.307, 0, 0.481]",
                &format!("position = [0.307, 0, {}]", 0.45 + sz / 2.0 + 0.001),
            )
            .replace("grasp_box.urdf", box_urdf.to_str().unwrap())
            .replace("grasp_box.coating.toml", box_c.to_str().unwrap())
            .replace("panda_grasp.coating.toml", hand_c.to_str().unwrap());
        for key in ["urdf = \"panda", "srdf = \"panda"] {
            text = text.replace(key, &key.replace('"', &format!("\"{}/", urdf.display())));
        }
        let scene = dir.path().join(format!("{name}.scene.toml"));
        std::fs::write(&scene, text).unwrap();
        let o = soft_skin(&[
            "bench",
            "grasp",
            "--json",
            "--scene",
            scene.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let g: serde_json::Value = serde_json::from_str(stdout(&o).trim()).unwrap();
        let (rise, slip) = (g["rise_m"].as_f64().unwrap(), g["slip_m"].as_f64().unwrap());
        println!(
            "{name}: {m} kg, {sx} × {sy} × {sz} m, friction {mu}: rose {:.2} mm, slipped {:.4} mm, {} steps",
            rise * 1e3,
            slip * 1e3,
            g["steps"]
        );
        if lifted {
            if !(rise > 0.09 && slip < 1e-3) {
                report.push(format!("{name}: rose {rise} m, slipped {slip} m"));
            }
        } else if rise > 0.05 {
            report.push(format!(
                "{name}: lifted {rise} m by friction that cannot carry it"
            ));
        }
    }
    assert!(report.is_empty(), "{}", report.join("\n"));
}
