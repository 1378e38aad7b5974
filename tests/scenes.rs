//! Scenes through the binary: a coated block settles on the ground under its weight; bad scene
//! files are clear errors (exit 2) naming the file and the key.

mod common;
use common::*;
use soft_skin::cli::csv::Table;

#[test]
fn a_coated_block_settles_on_the_ground_carrying_its_weight() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("drop.csv");
    let summary = dir.path().join("drop.json");
    let o = soft_skin(&[
        "simulate",
        "--scene",
        repo("urdf/block_drop.scene.toml").to_str().unwrap(),
        "--duration",
        "8",
        "--csv",
        csv.to_str().unwrap(),
        "--summary",
        summary.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let t = Table::read(&csv).unwrap();
    let fz = t.column("contact_force_z").unwrap();
    let last: Vec<&Vec<f64>> = t.rows.iter().filter(|r| r[0] >= 7.5).collect();
    let mean = last.iter().map(|r| r[fz]).sum::<f64>() / last.len() as f64;
    let weight = 2.0 * 9.81;
    println!("block at rest: mean normal force {mean:.4} N, weight {weight:.4} N");
    assert!((mean - weight).abs() < 0.01 * weight, "{mean} vs {weight}");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    for k in [
        "steps",
        "rollbacks",
        "dt_min",
        "dt_max",
        "max_penetration_m",
        "max_contacts",
        "energy_start",
        "energy_end",
        "energy_max",
        "wall_s",
        "realtime_factor",
        "momentum_start",
        "momentum_end",
        "bodies",
    ] {
        assert!(s.get(k).is_some(), "summary lacks {k}");
    }
    // Penetration below the flesh's thickness (the block's flesh is 5 cm deep below its kernel).
    let depth = s["max_penetration_m"].as_f64().unwrap();
    assert!(depth > 0.0 && depth < 0.05, "{depth}");
    // Energy only decreases overall (damped flesh), and the block ends at rest.
    assert!(s["energy_end"].as_f64().unwrap() < s["energy_start"].as_f64().unwrap());
    let vz = s["bodies"]["block"]["v"]["base_vz"].as_f64().unwrap();
    assert!(vz.abs() < 1e-3, "{vz}");
}

fn scene_error(text: &str, needles: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.scene.toml");
    let text = text.replace("BLOCK", repo("urdf/block.urdf").to_str().unwrap());
    std::fs::write(&path, text).unwrap();
    let o = soft_skin(&["simulate", "--scene", path.to_str().unwrap()]);
    let e = stderr(&o);
    assert!(!e.contains("panicked"), "{e}");
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains("bad.scene.toml"), "names the file: {e}");
    for n in needles {
        assert!(e.contains(n), "expected {n:?} in {e}");
    }
}

const GOOD: &str = "dt = 0.001\n[[body]]\nname = \"b\"\nurdf = \"BLOCK\"\nfloating = true\nposition = [0, 0, 0.2]\n[[obstacle]]\nname = \"ground\"\ntype = \"plane\"\n";

#[test]
fn bad_scene_files() {
    scene_error(
        &GOOD.replace("BLOCK", "/nonexistent.urdf"),
        &["body[0] ('b').urdf", "no such file"],
    );
    scene_error(&GOOD.replace("dt = 0.001", "dt = 0"), &["dt", "positive"]);
    scene_error(&GOOD.replace("dt = 0.001", "dt = -1"), &["dt"]);
    scene_error(&GOOD.replace("dt = 0.001", "dt = nan"), &["dt"]);
    scene_error(
        &GOOD.replace("position = [0, 0, 0.2]", "position = [0, nan, 0.2]"),
        &["body[0]", "NaN"],
    );
    scene_error(
        &(GOOD.to_string() + "q0 = { elbow = 1.0 }\n")
            .replace("[[obstacle]]\nname = \"ground\"\ntype = \"plane\"\n", ""),
        &["q0", "unknown name 'elbow'"],
    );
    scene_error(
        &(GOOD.to_string() + "[[obstacle]]\nname = \"s\"\ntype = \"sphere\"\nradius = -1\n"),
        &["obstacle[1] ('s').radius", "positive"],
    );
    scene_error(
        &(GOOD.to_string() + "[[obstacle]]\nname = \"w\"\ntype = \"box\"\nsize = [1, 0, 1]\n"),
        &["obstacle[1] ('w').size"],
    );
    scene_error(
        &(GOOD.to_string() + "[[obstacle]]\nname = \"x\"\ntype = \"torus\"\n"),
        // Named by its line in the file (the type is an enum when the scene is read).
        &[
            "not a valid scene",
            "type = \"torus\"",
            "unknown obstacle type 'torus'",
        ],
    );
    scene_error(
        &GOOD.replace("name = \"ground\"", "name = \"ground\"\ncolor = 3"),
        &["not a valid scene", "color"],
    );
    scene_error("dt = 0.001\n", &["body", "no [[body]]"]);
    // The collision loop's own keys.
    scene_error(
        &GOOD.replace("dt = 0.001", "dt = 0.001\ndt_min = 0.01"),
        &["dt_min"],
    );
    scene_error(
        &GOOD.replace("dt = 0.001", "dt = 0.001\nkernel = 1.5"),
        &["kernel"],
    );
    scene_error(
        &GOOD.replace("dt = 0.001", "dt = 0.001\nrestitution = -1"),
        &["restitution"],
    );
    scene_error(
        &GOOD.replace("dt = 0.001", "dt = 0.001\nenergy_band = -1e-3"),
        &["energy_band", "must be ≥ 0"],
    );
    for n in ["0", "3"] {
        scene_error(
            &GOOD.replace("dt = 0.001", &format!("dt = 0.001\nthreads = {n}")),
            &["threads", "must be 1 or 2"],
        );
    }
    scene_error(
        &GOOD.replace("dt = 0.001", "dt = 0.001\nflesh_integrator = \"leapfrog\""),
        &["flesh_integrator", "unknown flesh integrator 'leapfrog'"],
    );
    scene_error(
        &GOOD.replace("type = \"plane\"", "type = \"plane\"\nfriction = -0.5"),
        &["obstacle[0] ('ground').friction"],
    );
    scene_error(
        &GOOD.replace(
            "position = [0, 0, 0.2]",
            "position = [0, 0, 0.2]\n[[body.force]]\nlink = \"block\"\nstart = 1.0\nend = 0.5",
        ),
        &["body[0] ('b').force[0]", "before start"],
    );
    scene_error(
        &GOOD.replace(
            "position = [0, 0, 0.2]",
            "position = [0, 0, 0.2]\n[[body.force]]\nlink = \"wing\"",
        ),
        &["force[0].link", "no link 'wing'"],
    );
    // The joint-space hold: gains ≥ 0 and finite, on 1-DOF joints that exist.
    scene_error(
        &GOOD.replace(
            "position = [0, 0, 0.2]",
            "position = [0, 0, 0.2]\nhold_stiffness = { j = -1.0 }",
        ),
        &["body[0] ('b').hold_stiffness.j", "finite gain"],
    );
    scene_error(
        &GOOD.replace(
            "position = [0, 0, 0.2]",
            "position = [0, 0, 0.2]\nhold_damping = { elbow = nan }",
        ),
        &["hold_damping.elbow"],
    );
    scene_error(
        &GOOD.replace(
            "position = [0, 0, 0.2]",
            "position = [0, 0, 0.2]\nhold_damping = { base_vx = 1.0 }",
        ),
        &["hold_damping", "no 1-DOF joint 'base_vx'"],
    );
    // A degenerate mesh obstacle.
    let dir = tempfile::tempdir().unwrap();
    let mesh = dir.path().join("flat.obj");
    std::fs::write(&mesh, "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n").unwrap();
    scene_error(
        &(GOOD.to_string()
            + &format!(
                "[[obstacle]]\nname = \"m\"\ntype = \"mesh\"\nfile = \"{}\"\n",
                mesh.display()
            )),
        &["obstacle[1] ('m').file", "degenerate"],
    );
}

#[test]
fn colliding_coated_bodies_keep_momentum_in_zero_gravity() {
    // Flesh against flesh: every spring force acts equally and oppositely on both bodies and is
    // held fixed in the world over a step, so momentum is conserved to round-off.
    let dir = tempfile::tempdir().unwrap();
    let summary = dir.path().join("c.json");
    let csv = dir.path().join("c.csv");
    let o = soft_skin(&[
        "simulate",
        "--scene",
        repo("urdf/blocks_collide.scene.toml").to_str().unwrap(),
        "--summary",
        summary.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    let (m0, m1) = momenta(&s);
    // Each block carries 2 kg·m/s: the scale of the linear momentum; angular as given.
    let lin = (0..3).map(|k| (m1[k] - m0[k]).abs()).fold(0.0, f64::max) / 2.0;
    let ang = (0..3)
        .map(|k| (m1[k + 3] - m0[k + 3]).abs())
        .fold(0.0, f64::max)
        / m0[5].abs();
    println!("blocks collide: momentum drift linear {lin:.2e}, angular {ang:.2e} (relative)");
    assert!(lin < 1e-9 && ang < 1e-9, "{lin} {ang}");
    // They did collide and bounce: both end back beyond where they started (world x).
    let xl = s["bodies"]["left"]["q"]["base_x"].as_f64().unwrap();
    let xr = s["bodies"]["right"]["q"]["base_x"].as_f64().unwrap();
    assert!(xl < -0.3 && xr > 0.3, "no bounce: {xl} {xr}");
    assert!(s["max_contacts"].as_u64().unwrap() > 0);
}

/// Two free bodies in zero gravity, one articulated: a 3-link chain (revolute joints limited
/// to ±0.4 rad) thrown bending and tumbling, hit off-centre by a ball. Contacts, kernel
/// impulses and the joint limits (springs past them, stops beyond; with stops alone, 594 of
/// them) are all internal to the pair: linear and angular momentum hold to 1e-9 relative
/// (before the stops gave the base the momentum back, 5.9e-4
/// over three stops).
#[test]
fn joint_limit_stops_in_a_collision_keep_momentum() {
    let dir = tempfile::tempdir().unwrap();
    let link = |n: &str| {
        format!(
            r#"<link name="{n}"><inertial><origin xyz="0 0 0.1"/><mass value="0.5"/><inertia ixx="0.0018" ixy="0" ixz="0" iyy="0.0018" iyz="0" izz="0.0002"/></inertial><collision><origin xyz="0 0 0.1"/><geometry><cylinder radius="0.03" length="0.2"/></geometry></collision></link>"#
        )
    };
    let joint = |n: &str, p: &str, c: &str, axis: &str| {
        format!(
            r#"<joint name="{n}" type="revolute"><parent link="{p}"/><child link="{c}"/><origin xyz="0 0 0.2"/><axis xyz="{axis}"/><limit lower="-0.4" upper="0.4" effort="1" velocity="10"/></joint>"#
        )
    };
    let chain = format!(
        "<robot name=\"chain3\">{}{}{}{}{}</robot>",
        link("l1"),
        joint("j1", "l1", "l2", "1 0 0"),
        link("l2"),
        joint("j2", "l2", "l3", "0 1 0"),
        link("l3")
    );
    std::fs::write(dir.path().join("chain3.urdf"), chain).unwrap();
    std::fs::write(
        dir.path().join("ball.urdf"),
        r#"<robot name="ball"><link name="ball"><inertial><mass value="1"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial><collision><geometry><sphere radius="0.05"/></geometry></collision></link></robot>"#,
    )
    .unwrap();
    let scene = dir.path().join("hit.scene.toml");
    std::fs::write(
        &scene,
        "dt = 0.001\nduration = 0.6\ngravity = [0, 0, 0]\n\
         [[body]]\nname = \"chain\"\nurdf = \"chain3.urdf\"\nfloating = true\n\
         v0 = { j1 = 4.0, j2 = -3.0, base_wx = 0.5 }\n\
         [[body]]\nname = \"ball\"\nurdf = \"ball.urdf\"\nfloating = true\n\
         position = [0.3, 0.0, 0.3]\nv0 = { base_vx = -3.0 }\n",
    )
    .unwrap();
    let summary = dir.path().join("hit.json");
    let o = soft_skin(&[
        "simulate",
        "--scene",
        scene.to_str().unwrap(),
        "--summary",
        summary.to_str().unwrap(),
        "--csv",
        dir.path().join("hit.csv").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    let (m0, m1) = momenta(&s);
    let rel = |r: std::ops::Range<usize>| {
        let scale = r.clone().map(|k| m0[k] * m0[k]).sum::<f64>().sqrt();
        r.map(|k| (m1[k] - m0[k]).abs()).fold(0.0, f64::max) / scale
    };
    let (lin, ang) = (rel(0..3), rel(3..6));
    let stops = s["joint_limit_stops"].as_u64().unwrap();
    // The limits are springs past them (and stops beyond, the backstop): output rows with a
    // joint past its limit say they were hit.
    let t = Table::read(&dir.path().join("hit.csv")).unwrap();
    let (c1, c2) = (
        t.column("chain/q_j1").unwrap(),
        t.column("chain/q_j2").unwrap(),
    );
    let past = t
        .rows
        .iter()
        .filter(|r| r[c1].abs() > 0.4 || r[c2].abs() > 0.4)
        .count();
    println!(
        "chain hit by a ball, zero gravity: {past} of {} output rows with a joint past its \
         limit, {stops} joint-limit stops, {} contacts at most, momentum drift linear \
         {lin:.2e}, angular {ang:.2e} (relative)",
        t.rows.len(),
        s["max_contacts"]
    );
    assert!(past > 5, "{past} rows past a limit");
    assert!(s["max_contacts"].as_u64().unwrap() > 0, "no contact");
    assert!(lin < 1e-9 && ang < 1e-9, "{lin:e} {ang:e}");
}

/// Issue 15's step rule on every bundled scene (the ten-brick pile among them): at most 1 % of
/// the accepted steps forced at the smallest step with the energy still growing, and at most
/// 1.5 times the nominal step count; a damped scene without torques never gains energy.
#[test]
fn every_bundled_scene_takes_few_steps_beyond_the_nominal_ones() {
    let dir = tempfile::tempdir().unwrap();
    let mut scenes: Vec<_> = std::fs::read_dir(repo("urdf"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.to_string_lossy().ends_with(".scene.toml"))
        .collect();
    scenes.sort();
    assert!(scenes.iter().any(|p| p.ends_with("brick_pile.scene.toml")));
    let mut problems = Vec::new();
    for scene in &scenes {
        let name = scene.file_name().unwrap().to_string_lossy().to_string();
        let summary = dir.path().join(format!("{name}.json"));
        let o = soft_skin(&[
            "simulate",
            "--scene",
            scene.to_str().unwrap(),
            "--output-every",
            "0.01",
            "--summary",
            summary.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
        let file: toml::Value = toml::from_str(&std::fs::read_to_string(scene).unwrap()).unwrap();
        let dt = file["dt"].as_float().unwrap();
        let duration = file
            .get("duration")
            .and_then(|d| d.as_float())
            .unwrap_or(1.0);
        let nominal = (duration / dt).round();
        let (steps, forced) = (
            s["steps"].as_f64().unwrap(),
            s["forced_steps"].as_f64().unwrap(),
        );
        println!(
            "{name}: {steps} steps ({:.2} × nominal), {} rollbacks, {forced} forced, real-time factor {:.1}",
            steps / nominal,
            s["rollbacks"],
            s["realtime_factor"].as_f64().unwrap()
        );
        if forced > 0.01 * steps {
            problems.push(format!("{name}: {forced} of {steps} steps forced"));
        }
        if steps > 1.5 * nominal {
            problems.push(format!("{name}: {steps} steps for {nominal} nominal"));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// Joint limits in scenes are one-sided spring–dampers tuned to the step, `k = 0.25 / (dt²
/// M⁻¹)`, with a stop 0.05 rad beyond as the backstop, and a joint set past a limit starts on
/// it. The pendulum (1 kg bob 0.5 m below the pivot, I = 0.251 kg m²) resting on its lower
/// limit at 0.5 rad under gravity sits below it by the statics' closed form `k δ = m g d
/// sin(0.5 − δ)`; pressed by a torque far beyond its spring, it stops at the backstop.
#[test]
fn a_joint_rests_on_its_limit_spring_as_the_statics_say() {
    use soft_skin::sim::world::World;
    let dir = tempfile::tempdir().unwrap();
    let urdf = limited_pendulum(dir.path());
    let run = |q0: f64, torque: f64| {
        let scene = dir.path().join("stop.scene.toml");
        std::fs::write(
            &scene,
            format!(
                "dt = 0.001\nduration = 1\n[[body]]\nname = \"p\"\nurdf = \"{}\"\n\
                 q0 = {{ pivot = {q0} }}\ntorque = {{ pivot = {torque} }}\n",
                urdf.display()
            ),
        )
        .unwrap();
        let mut w = World::from_scene(&scene).unwrap();
        let start = w.bodies[0].now.state.q[0];
        let warnings = w.warnings.clone();
        while w.t < 1.0 - 1e-9 {
            w.step().unwrap();
        }
        (start, w.bodies[0].now.state.q[0], warnings)
    };
    let (m, g, d, i) = (1.0, 9.81, 0.5, 0.001 + 0.25);
    let k = 0.25 * i / 1e-6;
    let mut delta = 0.0;
    for _ in 0..20 {
        delta = m * g * d * (0.5f64 - delta).sin() / k;
    }
    let (start, q, warnings) = run(1.2, 0.0);
    println!(
        "on its limit: q = {q:.9}, closed form {:.9} (k = {k} N m/rad)",
        0.5 - delta
    );
    assert_eq!(start, 1.2);
    assert!(warnings.is_empty(), "{warnings:?}");
    assert!(
        ((0.5 - q) - delta).abs() < 1e-3 * delta,
        "{q} vs {}",
        0.5 - delta
    );
    // 10 kN m on a spring that holds 3.1 kN m at 0.05 rad: the stop holds it at 0.45.
    let (_, q, _) = run(1.2, -1e4);
    println!("pressed far beyond its spring: q = {q:.9}");
    assert!((q - 0.45).abs() < 1e-3, "{q}");
    // Set below its lower limit: started on it, and said.
    let (start, _, warnings) = run(0.2, 0.0);
    assert_eq!(start, 0.5);
    assert!(
        warnings
            .iter()
            .any(|w| w.contains("'pivot'") && w.contains("q0")),
        "{warnings:?}"
    );
}

/// The skin's own shape (the cylinders' free motion, each contact's spread through its zone) is
/// only followed when a recording shows it: no force depends on it, so the joint trajectories,
/// energies and contact forces are the same bit for bit without it, on the paper's octopus
/// (self-contact and the ground) and the ten-brick pile (flesh on flesh, friction).
#[test]
fn a_run_without_a_skin_output_skips_the_skins_shape_and_keeps_every_bit() {
    let dir = tempfile::tempdir().unwrap();
    for (scene, duration) in [("octopus", "0.4"), ("brick_pile", "0.5")] {
        let run = |record: bool| {
            let csv = dir.path().join(format!("{scene}.{record}.csv"));
            let summary = dir.path().join(format!("{scene}.{record}.json"));
            let mcap = dir.path().join(format!("{scene}.mcap"));
            let file = repo(&format!("urdf/{scene}.scene.toml"));
            let mut args = vec![
                "simulate",
                "--scene",
                file.to_str().unwrap(),
                "--duration",
                duration,
                "--output-every",
                "0.005",
                "--csv",
                csv.to_str().unwrap(),
                "--summary",
                summary.to_str().unwrap(),
            ];
            if record {
                args.extend(["--record", mcap.to_str().unwrap()]);
            }
            let o = soft_skin(&args);
            assert!(o.status.success(), "{}", stderr(&o));
            let updates = common::summary(&summary)["cylinder_updates"]
                .as_u64()
                .unwrap();
            (std::fs::read(&csv).unwrap(), updates)
        };
        let (shown, shown_updates) = run(true);
        let (hidden, hidden_updates) = run(false);
        println!("{scene}: cylinder updates {shown_updates} recorded, {hidden_updates} not");
        assert!(
            shown_updates > 0,
            "{scene}: the recording's skin was not followed"
        );
        assert_eq!(
            hidden_updates, 0,
            "{scene}: the skin was followed with nothing to show"
        );
        assert!(shown == hidden, "{scene}: the trajectories differ");
    }
}
