//! Issue 16's grasp: the bundled urdf/panda_grasp.scene.toml (the coated Panda closes its
//! fingers on a 0.2 kg box under effort, its hold carried up 10 cm by waypoints, then held for
//! 3 s) holds the box by friction alone: it slips less than 1 mm against the hand over the hold,
//! and without friction the same scene leaves it on the table. Also the waypoints themselves
//! (a joint follows its reference; bad waypoints are refused by name), and the same grasp
//! through the node's /joint_commands from a Cyclone DDS peer.

mod common;
use common::*;
use soft_skin::dynamics::spatial::Vec3;
use soft_skin::sim::scene::SceneFile;
use soft_skin::sim::world::World;

/// The lift ends at 1.5 s; the hold runs from there to the scene's end, 4.5 s.
const HOLD_FROM: f64 = 1.5;

/// What a run of the grasp scene gave.
struct Grasp {
    /// The box's rise from its start, m, at the end.
    rise: f64,
    /// The largest distance, over the hold, of the box's centre from where it was in the
    /// hand's frame when the hold began, m.
    slip: f64,
    steps: u64,
    rollbacks: u64,
}

fn frame(w: &World, body: usize, name: &str) -> usize {
    w.bodies[body]
        .model
        .frames
        .iter()
        .position(|f| f.name == name)
        .unwrap_or_else(|| panic!("no frame {name}"))
}

fn run(scene: &SceneFile) -> Grasp {
    let mut w = World::new(scene).unwrap();
    let (hand, boxf) = (frame(&w, 0, "panda_hand"), frame(&w, 1, "box"));
    let at = |w: &World| {
        let (h, b) = (w.bodies[0].frame_pose(hand), w.bodies[1].frame_pose(boxf));
        (b.trans, h.rot.transpose() * (b.trans - h.trans))
    };
    let (start, _) = at(&w);
    let mut held: Option<Vec3> = None;
    let mut slip = 0.0f64;
    while w.t < scene.duration - 1e-9 {
        w.step_at_most(scene.duration - w.t).unwrap();
        let (_, rel) = at(&w);
        if w.t >= HOLD_FROM {
            let r0 = *held.get_or_insert(rel);
            slip = slip.max((rel - r0).norm());
        }
    }
    let (end, _) = at(&w);
    Grasp {
        rise: end.z - start.z,
        slip,
        steps: w.stats.steps,
        rollbacks: w.stats.rollbacks,
    }
}

fn bundled() -> SceneFile {
    SceneFile::read(&repo("urdf/panda_grasp.scene.toml")).unwrap()
}

#[test]
fn the_grasp_lifts_the_box_and_holds_it_within_a_millimetre() {
    let g = run(&bundled());
    println!(
        "grasp: box rose {:.2} mm, slipped at most {:.4} mm against the hand over the 3 s hold \
         ({} steps, {} rollbacks)",
        g.rise * 1e3,
        g.slip * 1e3,
        g.steps,
        g.rollbacks
    );
    assert!(g.rise > 0.095 && g.rise < 0.105, "rose {} m", g.rise);
    assert!(g.slip < 1e-3, "slipped {} m", g.slip);
}

#[test]
fn without_friction_the_box_stays_on_the_table() {
    let dir = tempfile::tempdir().unwrap();
    let mut scene = bundled();
    for (b, file) in [
        (0, "panda_grasp.coating.toml"),
        (1, "grasp_box.coating.toml"),
    ] {
        let text = std::fs::read_to_string(repo(&format!("urdf/{file}"))).unwrap();
        let path = dir.path().join(file);
        std::fs::write(&path, text.replace("friction = 1.0", "friction = 0.0")).unwrap();
        scene.bodies[b].coating = Some(path);
    }
    let g = run(&scene);
    println!("frictionless grasp: box rose {:.2} mm", g.rise * 1e3);
    assert!(g.rise.abs() < 0.005, "rose {} m", g.rise);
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
