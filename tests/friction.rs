//! Dry friction with sticking (issue 16): bodies resting on planes tilted below their friction
//! angle stay put, above it they slide with Coulomb's closed form, static above kinetic holds
//! what kinetic alone lets go, and the scene file refuses a static coefficient below the
//! kinetic one.

mod common;
use common::*;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// A box of `size` (m) and `mass` (kg) as a one-link URDF in `dir`.
fn box_urdf(dir: &Path, name: &str, size: [f64; 3], mass: f64) -> PathBuf {
    let [x, y, z] = size;
    let i = |a: f64, b: f64| mass * (a * a + b * b) / 12.0;
    let text = format!(
        r#"<?xml version="1.0"?>
<robot name="{name}">
  <link name="{name}">
    <inertial>
      <mass value="{mass}"/>
      <inertia ixx="{}" ixy="0" ixz="0" iyy="{}" iyz="0" izz="{}"/>
    </inertial>
    <collision><geometry><box size="{x} {y} {z}"/></geometry></collision>
  </link>
</robot>
"#,
        i(y, z),
        i(x, z),
        i(x, y)
    );
    let p = dir.join(format!("{name}.urdf"));
    std::fs::write(&p, text).unwrap();
    p
}

/// A plane through the origin tilted by `tilt` (rad) about y, so that it falls towards +x,
/// with the box lying flat on it, 4 mm above its rest: the scene's text.
fn on_slope(urdf: &Path, height: f64, tilt: f64, body: &str, plane_friction: f64) -> String {
    let n = [tilt.sin(), 0.0, tilt.cos()];
    let up = height / 2.0 + 0.004;
    format!(
        r#"dt = 0.001
duration = 3.0
[[body]]
name = "box"
urdf = "{}"
floating = true
position = [{}, 0, {}]
rpy = [0, {tilt}, 0]
{body}
[[obstacle]]
name = "slope"
type = "plane"
normal = [{}, 0, {}]
friction = {plane_friction}
"#,
        urdf.display(),
        n[0] * up,
        n[2] * up,
        n[0],
        n[2]
    )
}

/// The box's distance downhill (m) at each CSV row, and the rows' times.
fn downhill(table: &soft_skin::cli::csv::Table, tilt: f64) -> Vec<(f64, f64)> {
    let (t, x, z) = (
        table.column("t").unwrap(),
        table.column("q_base_x").unwrap(),
        table.column("q_base_z").unwrap(),
    );
    table
        .rows
        .iter()
        .map(|r| (r[t], r[x] * tilt.cos() - r[z] * tilt.sin()))
        .collect()
}

fn at(path: &[(f64, f64)], t: f64) -> f64 {
    path.iter()
        .find(|(ti, _)| (ti - t).abs() < 1e-9)
        .unwrap_or_else(|| panic!("no row at t = {t}"))
        .1
}

/// (name, size, mass): a brick, the bundled block's proportions at 2 kg, a wide heavy box.
const BOXES: [(&str, [f64; 3], f64); 3] = [
    ("brick", [0.1, 0.06, 0.04], 0.5),
    ("block", [0.2, 0.2, 0.1], 2.0),
    ("crate", [0.4, 0.3, 0.15], 8.0),
];

#[test]
fn a_box_below_its_friction_angle_stays_put() {
    let dir = tempfile::tempdir().unwrap();
    let mut worst: f64 = 0.0;
    for (name, size, mass) in BOXES {
        let urdf = box_urdf(dir.path(), name, size, mass);
        for mu in [0.8, 0.3] {
            for share in [0.3, 0.6, 0.9] {
                let tilt = share * f64::atan(mu);
                let text = on_slope(&urdf, size[2], tilt, &format!("friction = {mu}"), mu);
                let scene = write_scene(dir.path(), "slope.scene.toml", &text);
                let (s, table) = run_scene(&scene, &["--output-every", "0.01"]);
                let path = downhill(&table, tilt);
                // Landed from 4 mm, hopped on its flesh (an 8 kg crate at 0.9 × slides
                // 56 mm so) and settled by 1 s; then 2 s on the slope.
                let creep = (at(&path, 3.0) - at(&path, 1.0)).abs();
                let steps = s["steps"].as_u64().unwrap();
                let forced = s["forced_steps"].as_u64().unwrap();
                println!(
                    "{name} μ {mu} tilt {:.1}° ({share} × the friction angle): moved {:.4} mm \
                     over 2 s, {steps} steps, {forced} forced",
                    tilt * 180.0 / PI,
                    creep * 1e3
                );
                assert!(creep < 0.05e-3, "{name} μ {mu} tilt {tilt}: {creep} m");
                assert!(forced * 100 <= steps, "{forced} forced of {steps}");
                worst = worst.max(creep);
            }
        }
    }
    println!("the most any moved: {:.4} mm", worst * 1e3);
}

#[test]
fn a_box_above_its_friction_angle_slides_at_coulombs_acceleration() {
    let dir = tempfile::tempdir().unwrap();
    for (name, size, mass) in BOXES {
        let urdf = box_urdf(dir.path(), name, size, mass);
        for (mu, deg) in [(0.3, 30.0), (0.5, 40.0), (0.2, 15.0)] {
            let tilt = f64::to_radians(deg);
            let text = on_slope(&urdf, size[2], tilt, &format!("friction = {mu}"), mu);
            let scene = write_scene(dir.path(), "slide.scene.toml", &text);
            let (_, table) = run_scene(&scene, &["--output-every", "0.01"]);
            let path = downhill(&table, tilt);
            // From three positions half a second apart, well after the landing.
            let a = (at(&path, 2.5) - 2.0 * at(&path, 2.0) + at(&path, 1.5)) / 0.25;
            let expected = 9.81 * (tilt.sin() - mu * tilt.cos());
            let err = (a - expected).abs() / expected;
            println!(
                "{name} μ {mu} tilt {deg}°: {a:.5} m/s² against g (sin θ − μ cos θ) = \
                 {expected:.5} ({:.3} %)",
                err * 100.0
            );
            assert!(err < 0.01, "{name} μ {mu} {deg}°: {a} against {expected}");
        }
    }
}

#[test]
fn a_push_inside_the_static_cone_is_held_and_one_beyond_it_slides_at_coulombs_rate() {
    // A 2 kg block settled on flat ground, pushed sideways at its centre by a force ramped
    // over 1 s (40 steps of 1/40, done at 1.475 s) to half its weight, settled by 2 s (at μk
    // 0.4, μs 0.6 some contacts slip as the load spreads: 1.2 mm in all): held at μ 0.6 and at μk 0.4 with μs
    // 0.6, sliding at μ 0.4 with (0.5 − 0.4) g once the ramp is done.
    let dir = tempfile::tempdir().unwrap();
    let urdf = box_urdf(dir.path(), "block", [0.2, 0.2, 0.1], 2.0);
    let n = 40;
    let push: String = (0..n)
        .map(|k| {
            format!(
                "[[body.force]]\nlink = \"block\"\nforce = [{}, 0, 0]\nstart = {}\nend = 9.0\n",
                0.5 * 2.0 * 9.81 / n as f64,
                0.5 + 0.025 * k as f64
            )
        })
        .collect();
    let run = |friction: &str| {
        let text = on_slope(&urdf, 0.1, 0.0, friction, 0.0)
            .replace("duration = 3.0", "duration = 4.0")
            .replace("[[obstacle]]", &format!("{push}[[obstacle]]"));
        let scene = write_scene(dir.path(), "s.scene.toml", &text);
        let (_, table) = run_scene(&scene, &["--output-every", "0.01"]);
        downhill(&table, 0.0)
    };
    let held = run("friction = 0.6");
    let moved = at(&held, 4.0) - at(&held, 2.0);
    // Static above kinetic: held by the static coefficient (the contacts that slip as the
    // load spreads keep nearly their static share while slow: `sticking::STRIBECK_SPEED`).
    let held_static = run("friction = 0.4\nstatic_friction = 0.6");
    let moved_static = at(&held_static, 4.0) - at(&held_static, 2.0);
    let slid = run("friction = 0.4");
    let a = at(&slid, 4.0) - 2.0 * at(&slid, 3.0) + at(&slid, 2.0);
    println!(
        "pushed by 0.5 m g: at μ 0.6 moved {moved:.2e} m from 2 s to 4 s; at μ 0.4 slid at \
         {a:.4} m/s² (Coulomb 0.981)"
    );
    println!("at μk 0.4, μs 0.6 moved {moved_static:.2e} m");
    assert!(moved.abs() < 0.05e-3, "{moved}");
    assert!(moved_static.abs() < 0.05e-3, "{moved_static}");
    assert!((a - 0.1 * 9.81).abs() < 0.01 * 0.981, "{a}");
}

#[test]
fn a_static_coefficient_below_the_kinetic_one_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let urdf = box_urdf(dir.path(), "block", [0.2, 0.2, 0.1], 2.0);
    for (body, plane, key) in [
        (
            "friction = 0.5\nstatic_friction = 0.4",
            0.0,
            "body[0] ('box').static_friction",
        ),
        ("", 0.5, "obstacle[0] ('slope').static_friction"),
    ] {
        let mut text = on_slope(&urdf, 0.1, 0.2, body, plane);
        if plane > 0.0 {
            text.push_str("static_friction = 0.3\n");
        }
        let scene = write_scene(dir.path(), "bad.scene.toml", &text);
        let o = soft_skin(&["simulate", "--scene", scene.to_str().unwrap()]);
        let err = stderr(&o);
        assert!(!o.status.success());
        assert!(err.contains(key) && err.contains("≥ friction"), "{err}");
    }
}

#[test]
fn a_links_coating_friction_holds_where_the_bodys_lets_it_slide() {
    // The brick at 20° (tan 20° = 0.36) with the body's friction 0.1: it slides; with its link
    // given 0.8 in the coating file (the plane at 0.1 too), it stays put.
    let dir = tempfile::tempdir().unwrap();
    let urdf = box_urdf(dir.path(), "brick", [0.1, 0.06, 0.04], 0.5);
    let coating = dir.path().join("grip.coating.toml");
    std::fs::write(&coating, "[links.brick]\nfriction = 0.8\n").unwrap();
    let tilt = f64::to_radians(20.0);
    let moved = |body: &str| {
        let text = on_slope(&urdf, 0.04, tilt, body, 0.1);
        let scene = write_scene(dir.path(), "grip.scene.toml", &text);
        let (_, table) = run_scene(&scene, &["--output-every", "0.01"]);
        let path = downhill(&table, tilt);
        at(&path, 3.0) - at(&path, 1.0)
    };
    let slid = moved("friction = 0.1");
    let held = moved(&format!(
        "friction = 0.1\ncoating = \"{}\"",
        coating.display()
    ));
    println!("20° slope, body friction 0.1: slid {slid:.3} m; its link at 0.8: {held:.2e} m");
    assert!(slid > 1.0, "{slid}");
    assert!(held.abs() < 0.05e-3, "{held}");
}

#[test]
fn bad_friction_in_a_coating_file_is_refused_by_table_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let urdf = box_urdf(dir.path(), "brick", [0.1, 0.06, 0.04], 0.5);
    for (text, key) in [
        ("[links.brick]\nfriction = -0.2\n", "links.brick.friction"),
        (
            "[defaults]\nfriction = 0.5\nstatic_friction = 0.3\n",
            "defaults.static_friction",
        ),
    ] {
        let coating = dir.path().join("bad.coating.toml");
        std::fs::write(&coating, text).unwrap();
        let body = format!("coating = \"{}\"", coating.display());
        let scene = write_scene(
            dir.path(),
            "bad.scene.toml",
            &on_slope(&urdf, 0.04, 0.0, &body, 0.0),
        );
        let o = soft_skin(&["simulate", "--scene", scene.to_str().unwrap()]);
        let err = stderr(&o);
        assert!(!o.status.success());
        assert!(
            err.contains(key) && err.contains("bad.coating.toml"),
            "{err}"
        );
    }
}

/// Five of the bundled 2 kg blocks stacked exactly on each other on the ground, friction 0.5:
/// the stack stands 10 s with every block within 0.1 mm of its start in x and y, and the ground
/// carries 5 m g within 0.1 %. Measured: 1e-9 m, 98.1000 N. (Frictionless, the same stack
/// shears apart within 3 s: `tests/stack_stiffness.rs` says why. Five 0.5 kg bricks of
/// 0.1 × 0.06 × 0.04 m topple even with friction, 0.35 m in 10 s: a column 20 cm high on 6 cm
/// of soft flesh.)
#[test]
fn an_aligned_stack_with_friction_stands() {
    let dir = tempfile::tempdir().unwrap();
    let mut text = String::from("dt = 0.001\nduration = 10.0\n");
    for k in 0..5 {
        text += &format!(
            "[[body]]\nname = \"b{k}\"\nurdf = \"URDF/block.urdf\"\nfloating = true\n\
             friction = 0.5\nposition = [0, 0, {}]\n",
            0.0505 + 0.1 * k as f64
        );
    }
    text += "[[obstacle]]\nname = \"ground\"\ntype = \"plane\"\n";
    let scene = write_scene(dir.path(), "stack.scene.toml", &text);
    let (_, table) = run_scene(&scene, &["--output-every", "0.5"]);
    let mut worst: f64 = 0.0;
    for k in 0..5 {
        for axis in ["x", "y"] {
            let c = table.column(&format!("b{k}/q_base_{axis}")).unwrap();
            for r in &table.rows {
                worst = worst.max(r[c].abs());
            }
        }
    }
    let f = table.column("contact_force_z").unwrap();
    let ground = table.rows.last().unwrap()[f];
    println!("five blocks with friction: drifted at most {worst:.2e} m, ground {ground:.5} N");
    assert!(worst < 0.1e-3, "{worst}");
    assert!(
        (ground - 5.0 * 2.0 * 9.81).abs() < 1e-3 * 5.0 * 2.0 * 9.81,
        "{ground}"
    );
}

/// Against peers: MuJoCo 3.3.2 (tests/py/peer_slope.py) on the same brick, slope and friction
/// reproduces the creep issue 16 measured (2.2 mm with its pyramidal cone, 1.3 mm elliptic, from
/// 0.5 s to 2 s, at every step); Drake 1.51.1 (tests/py/peer_slope_drake.py, hydroelastic, SAP)
/// creeps micrometres; `soft_skin bench slope --peers` runs the same case at the same steps and
/// charts them all. soft_skin's creep is under the issue's 0.05 mm and under a hundredth of
/// MuJoCo's at every step. Measured: soft_skin 1.3–2.1 µm (the brick still settling from its
/// 1 mm drop), Drake 1.1–3.8 µm.
#[test]
fn sticking_friction_creeps_far_less_than_mujocos_soft_contacts() {
    let dir = tempfile::tempdir().unwrap();
    let peer = dir.path().join("mujoco.csv");
    let args = ["--dt", "2e-3,1e-3,5e-4"];
    let drake = run_py("peer_slope_drake.py", &args);
    std::fs::write(
        &peer,
        run_py("peer_slope.py", &args) + drake.split_once('\n').unwrap().1,
    )
    .unwrap();
    let out = dir.path().join("chart");
    let o = soft_skin(&[
        "bench",
        "slope",
        "--peers",
        peer.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(out.join("slope_peers.csv")).unwrap();
    let rows: Vec<(String, f64, f64)> = csv
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (
                f[0].to_string(),
                f[1].parse().unwrap(),
                f[3].parse().unwrap(),
            )
        })
        .collect();
    assert_eq!(rows.len(), 12, "{csv}");
    for dt in [2e-3, 1e-3, 5e-4] {
        let creep = |engine: &str| {
            rows.iter()
                .find(|r| r.0.contains(engine) && (r.1 - dt).abs() < 1e-12)
                .unwrap_or_else(|| panic!("no {engine} row at {dt}: {csv}"))
                .2
        };
        let (ours, pyr, ell) = (creep("soft_skin"), creep("pyramidal"), creep("elliptic"));
        let drake = creep("drake");
        println!(
            "dt {dt}: soft_skin {ours:.2e} m, MuJoCo pyramidal {pyr:.2e}, elliptic {ell:.2e}, \
             Drake {drake:.2e}"
        );
        assert!(drake.is_finite() && drake < 0.05e-3, "{drake}");
        assert!((pyr - 2.2e-3).abs() < 0.2e-3, "{pyr}");
        assert!((ell - 1.3e-3).abs() < 0.2e-3, "{ell}");
        assert!(ours < 0.05e-3 && ours < ell / 100.0, "{ours}");
    }
    for f in ["slope_peers.svg", "slope_peers.png"] {
        assert!(std::fs::metadata(out.join(f)).unwrap().len() > 1000, "{f}");
    }
    // A bad peer file: a clear error naming it and its line.
    std::fs::write(&peer, "engine,dt_s,cpu_s_per_sim_s,creep_m\nx,abc,1,1\n").unwrap();
    let o = soft_skin(&["bench", "slope", "--peers", peer.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("line 2"), "{}", stderr(&o));
}
