//! The contacts' accuracy at the default step: a coated block dropped onto the ground bounces
//! as the converged solution does (the pushes ramp over the step: `respond::push_rate`).

mod common;
use common::*;

/// A 2 kg coated block, tilted, dropped from 30 cm onto the ground.
const BOUNCE: &str = r#"dt = DT
duration = 0.6
adaptive = ADAPTIVE
[[body]]
name = "block"
urdf = "URDF/block.urdf"
floating = true
position = [0, 0, 0.3]
rpy = [0.3, 0.2, 0]
[[obstacle]]
name = "ground"
type = "plane"
"#;

/// The highest the block's origin comes after its first bounce, and the energy at the end.
fn bounce(dir: &std::path::Path, dt: &str, adaptive: bool) -> (f64, f64) {
    let text = BOUNCE
        .replace("DT", dt)
        .replace("ADAPTIVE", &adaptive.to_string());
    let scene = write_scene(dir, &format!("bounce-{dt}.scene.toml"), &text);
    let (s, table) = run_scene(&scene, &["--output-every", "0.01"]);
    let (t, z) = (
        table.column("t").unwrap(),
        table.column("q_base_z").unwrap(),
    );
    let apex = table
        .rows
        .iter()
        .filter(|r| r[t] > 0.3)
        .map(|r| r[z])
        .fold(f64::MIN, f64::max);
    (apex, s["energy_end"].as_f64().unwrap())
}

/// At the default 1 ms step (adaptive), the rebound's apex is within 3 % of fixed 20 µs steps'
/// and the energy left within 8 %. Measured: 1.2 % and 5.7 %; with the pushes held over the
/// step instead of ramped, 9.8 % and 43 % (the held push of a spring being pressed does less
/// work than its energy gains, and of one being released more: the block bounced higher).
#[test]
fn a_block_bounces_as_the_converged_solution_at_the_default_step() {
    let dir = tempfile::tempdir().unwrap();
    let (apex, energy) = bounce(dir.path(), "0.001", true);
    let (apex_ref, energy_ref) = bounce(dir.path(), "0.00002", false);
    let e_apex = (apex - apex_ref).abs() / apex_ref;
    let e_energy = (energy - energy_ref).abs() / energy_ref;
    assert!(
        e_apex < 0.03 && e_energy < 0.08,
        "apex {apex} vs {apex_ref} ({e_apex:.3}), energy {energy} vs {energy_ref} ({e_energy:.3})"
    );
}

/// A block dropped flat from 25 cm.
const FLAT: &str = r#"dt = 0.001
duration = 0.25
adaptive = false
[[body]]
name = "block"
urdf = "URDF/block.urdf"
floating = true
position = [0, 0, 0.25]
[[obstacle]]
name = "ground"
type = "plane"
"#;

/// At fixed 1 ms steps, the step in which a flat block's 78 ground springs begin to touch takes
/// their energy out of its motion (the onset impulse, `world::onset`): its energy rises by at
/// most 1e-6 of itself over that step. Measured: 4.5e-9; without the onset impulses, 1.2e-4
/// (the springs' ½ k d² from nowhere, the pushes having been zero through the step).
#[test]
fn a_contact_that_begins_within_a_step_takes_its_energy_from_the_motion() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write_scene(dir.path(), "flat.scene.toml", FLAT);
    let (_, table) = run_scene(&scene, &["--output-every", "0.001"]);
    let (e, c) = (
        table.column("energy").unwrap(),
        table.column("contacts").unwrap(),
    );
    let landing = table
        .rows
        .windows(2)
        .find(|w| w[0][c] == 0.0 && w[1][c] > 0.0)
        .expect("the block lands");
    let rise = (landing[1][e] - landing[0][e]) / landing[0][e];
    assert!(
        landing[1][c] >= 50.0,
        "a flat landing: {} contacts",
        landing[1][c]
    );
    assert!(
        rise < 1e-6,
        "the landing step's energy rose by {rise:.3e} of it"
    );
}
