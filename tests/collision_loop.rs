//! The collision loop's physical facts: passivity, momentum with friction, no tunnelling,
//! stiff flesh at large steps, angle constraints, and the paper's two animations.

mod common;
use common::*;
use soft_skin::sim::world::World;
use std::path::Path;

/// With fixed steps, what the energy may gain: integration error of the contacts, which falls
/// with the step, not energy from nowhere (each push is the exact gradient of its energy:
/// collision's `grad_and_moment_are_the_overlaps_derivatives`; it ramps over the step, and a
/// contact that began within the step gets the impulse its push would have given:
/// `respond::push_rate`, `world::onset`). Measured with the blocks coated at 6 × 36: largest
/// one-step rise 9.1e-7 relative at 0.5 ms, 6.7e-5 at 0.25 ms (one contact's onset, 10 → 11
/// contacts at t = 0.16 s), 1.9e-11 at 0.125 ms; the rises summed 1.6e-5, 1.2e-3 and 1.7e-9 J
/// over 1.5 s, against 11 J lost to damping. The pile's path differs at each step size (it
/// settles differently), so one halving's gain is noisy; two halvings are compared. (With the
/// pushes held over the step, before the ramp and the onset impulses: 8.1e-4, 2.2e-4 and
/// 2.0e-5 relative, 1.4e-2, 3.9e-3 and 2.8e-4 J; before the damping's bound, 4.6e-2 and 0.60 J
/// at 0.5 ms.)
const WORST_FIXED: f64 = 1e-4;
const RISE_FIXED: f64 = 1e-3;
/// Any step size of the three: one event's rise at most.
const WORST_ANY: f64 = 1e-3;
/// The least the rises fall by over two halvings of the step (an error of the step's square per
/// step: 16; RK4's order: 256; energy from nowhere: 1).
const TWO_HALVINGS_GAIN: f64 = 16.0;

/// Three damped coated blocks dropped onto the ground and onto each other, no torques.
const PILE: &str = r#"dt = 0.0005
duration = 1.5
energy_tolerance = 1e-10
energy_band = 0
[[body]]
name = "a"
urdf = "URDF/block.urdf"
floating = true
position = [0, 0, 0.1]
[[body]]
name = "b"
urdf = "URDF/block.urdf"
floating = true
position = [0.05, 0.02, 0.3]
rpy = [0.2, 0.1, 0.3]
[[body]]
name = "c"
urdf = "URDF/block.urdf"
floating = true
position = [-0.06, -0.03, 0.5]
rpy = [-0.1, 0.3, 0]
v0 = { base_vx = 0.5 }
[[obstacle]]
name = "ground"
type = "plane"
"#;

#[test]
fn energy_never_increases_in_a_damped_collision_rich_run() {
    // Three damped coated blocks dropped onto the ground and onto each other, no torques: the
    // total energy (skeleton + the springs in contact) may only fall, step after step.
    passive_pile(PILE, "pile");
}

#[test]
fn energy_never_increases_with_sticking_friction() {
    // The same pile with friction 0.5 on every block and the ground: the tangential springs'
    // energy is counted, and a slip only lowers it.
    let text = PILE
        .replace("floating = true", "floating = true\nfriction = 0.5")
        .replace("type = \"plane\"", "type = \"plane\"\nfriction = 0.5");
    assert_eq!(text.matches("friction = 0.5").count(), 4);
    passive_pile(&text, "pile with friction 0.5");
}

fn passive_pile(text: &str, what: &str) {
    let dir = tempfile::tempdir().unwrap();
    let scene = write_scene(dir.path(), "pile.scene.toml", text);
    let mut w = World::from_scene(&scene).unwrap();
    let mut e = w.totals().energy;
    let (mut worst, mut steps, mut flesh) = (f64::NEG_INFINITY, 0, 0usize);
    while w.t < 1.5 {
        w.step().unwrap();
        let e1 = w.totals().energy;
        worst = worst.max((e1 - e) / e.abs());
        e = e1;
        steps += 1;
        flesh = flesh.max(w.flesh_contacts.len());
    }
    println!(
        "{what}: {steps} steps, {} rollbacks, {} forced, largest relative energy rise per step {worst:.2e}, \
         up to {flesh} flesh contacts",
        w.stats.rollbacks, w.stats.forced
    );
    assert!(flesh > 0, "the blocks never touched each other");
    assert!(worst < 1e-9, "energy rose by {worst:.3e} in one step");
    assert!(w.stats.rollbacks > 0);
    // At most the one step measured was accepted with its energy still growing (a jump of the
    // contact set that halving does not cure): the bound above is the contacts' passivity,
    // not the guard accepting whatever it could not halve away.
    assert!(w.stats.forced <= 1, "{} forced steps", w.stats.forced);
}

/// The flesh contacts' damping works against the overlap's own rate: `flesh_overlap_rate` is
/// each contact's d(overlap)/dt, checked against a finite difference over a 1e-8 s step, with
/// one block spinning fast against another. It was `−grad·v_rel` at Mc, which misses the
/// links' turning: where a segment grazes facets far from Mc the damping pushed while the
/// overlap shrank (13 W into a Solo12 whose legs touched its base, 1 134 forced steps of its
/// drop; 6 with the rate, measured).
#[test]
fn the_flesh_damping_works_against_the_overlaps_rate() {
    let dir = tempfile::tempdir().unwrap();
    let text = r#"dt = 0.0005
duration = 0.5
gravity = [0, 0, 0]
[[body]]
name = "spinning"
urdf = "URDF/block.urdf"
floating = true
position = [-0.12, 0, 0]
rpy = [0.3, 0.2, 0.1]
v0 = { base_vx = 0.5, base_wx = 6.0, base_wz = 9.0 }
[[body]]
name = "still"
urdf = "URDF/block.urdf"
floating = true
position = [0.12, 0.02, 0.01]
"#;
    let scene = write_scene(dir.path(), "spin.scene.toml", text);
    let mut w = World::from_scene(&scene).unwrap();
    let (mut checked, mut agree, mut turning) = (0usize, 0usize, 0.0f64);
    let mut worst = (0.0f64, 0.0, 0.0);
    while w.t < 0.5 && checked < 2000 {
        w.step().unwrap();
        let before: Vec<_> = (0..w.flesh_contacts.len())
            .map(|k| {
                let c = &w.flesh_contacts[k];
                (c.p, c.q, c.depth, w.flesh_overlap_rate(k))
            })
            .collect();
        if before.is_empty() {
            continue;
        }
        let t0 = w.t;
        w.step_at_most(1e-8).unwrap();
        let h = w.t - t0;
        for (p, q, d0, rate) in before {
            let Some(c) = w.flesh_contacts.iter().find(|c| c.p == p && c.q == q) else {
                continue;
            };
            let fd = (c.depth - d0) / h;
            let err = (fd - rate).abs();
            checked += 1;
            if err <= 1e-3 * fd.abs().max(1e-3) {
                agree += 1;
            } else if err > worst.0 {
                worst = (err, fd, rate);
            }
            turning = turning.max(rate.abs());
        }
    }
    println!(
        "{checked} contacts checked, {agree} agree; fastest overlap rate {turning:.3} m/s; \
         worst disagreement {:.3e} m/s (finite difference {:.4e}, rate {:.4e})",
        worst.0, worst.1, worst.2
    );
    assert!(checked >= 100, "only {checked} contacts to check");
    // A segment moving onto another facet within the 1e-8 s step changes its overlap's
    // derivative there: a few may disagree, not more.
    assert!(
        agree as f64 >= 0.98 * checked as f64,
        "{agree} of {checked} agree"
    );
}

/// The energy band's guarantee (issue 15): with `energy_band = 1e-3` the pile's energy (no work
/// is done on it) never stands more than the band, 1e-3 of the kinetic and contact energy, above the
/// lowest it has been (the rule allows `energy_tolerance` a step beyond that too: the test
/// holds it to the band alone); and the steps it saves are real: fewer rollbacks than the
/// strict rule (`energy_band = 0`) takes. Measured: largest rise above the running minimum
/// 3.7e-3 J against 1.5e-2 J (the band at the impacts); 3 007 steps / 3 rollbacks, band 0
/// 3 037 / 16.
#[test]
fn the_energy_band_bounds_what_the_contacts_make() {
    let dir = tempfile::tempdir().unwrap();
    let run = |band: &str| {
        let text = PILE.replace("energy_tolerance = 1e-10\nenergy_band = 0\n", band);
        let scene = write_scene(dir.path(), "pile_band.scene.toml", &text);
        let mut w = World::from_scene(&scene).unwrap();
        let e0 = w.totals().energy;
        let (mut lowest, mut above, mut allowed) = (e0, 0.0f64, 0.0f64);
        while w.t < 1.5 {
            w.step().unwrap();
            let e = w.totals().energy;
            lowest = lowest.min(e);
            above = above.max(e - lowest);
            // The band of the energies it is measured on (each body's kinetic + contact
            // energy, counted at both ends of a step: at most twice the pile's).
            let scale: f64 = w
                .bodies
                .iter()
                .map(|b| b.now.energy.kinetic + b.now.energy.contact)
                .sum();
            allowed = allowed.max(2.0 * 1e-3 * scale);
        }
        (
            above,
            allowed,
            w.stats.steps,
            w.stats.rollbacks,
            w.stats.forced,
        )
    };
    let (above, allowed, steps, rollbacks, forced) = run("energy_band = 1e-3\n");
    let (_, _, steps0, rollbacks0, _) = run("energy_tolerance = 1e-6\nenergy_band = 0\n");
    println!(
        "pile, band 1e-3: rise above the lowest {above:.2e} J (allowed {allowed:.2e}), \
         {steps} steps, {rollbacks} rollbacks, {forced} forced; band 0: {steps0} steps, \
         {rollbacks0} rollbacks"
    );
    assert!(
        above <= allowed,
        "{above:.3e} J above the lowest, {allowed:.3e} allowed"
    );
    assert!(
        rollbacks * 2 < rollbacks0,
        "{rollbacks} rollbacks, {rollbacks0} without the band"
    );
    assert!(
        steps <= steps0 && forced == 0,
        "{steps} steps ({forced} forced), {steps0}"
    );
}

/// The pile with the adaptive step off at fixed step `dt`: (largest relative one-step rise,
/// rises summed in J).
fn fixed_step_pile(dir: &std::path::Path, dt: &str) -> (f64, f64) {
    let text = PILE
        .replace(
            "energy_tolerance = 1e-10\nenergy_band = 0",
            "adaptive = false",
        )
        .replace("dt = 0.0005", &format!("dt = {dt}"));
    let scene = write_scene(dir, &format!("pile_fixed_{dt}.scene.toml"), &text);
    let mut w = World::from_scene(&scene).unwrap();
    let mut e = w.totals().energy;
    let e_start = e;
    let (mut worst, mut rise, mut flesh) = (f64::NEG_INFINITY, 0.0, 0usize);
    while w.t < 1.5 {
        w.step().unwrap();
        let e1 = w.totals().energy;
        worst = worst.max((e1 - e) / e.abs());
        rise += (e1 - e).max(0.0);
        e = e1;
        flesh = flesh.max(w.flesh_contacts.len());
    }
    println!(
        "pile, fixed steps of {dt} s: {} steps, largest relative one-step rise {worst:.2e}, \
         rises summed {rise:.2e} J, energy {e_start:.4} -> {e:.4} J, up to {flesh} flesh contacts",
        w.stats.steps
    );
    assert_eq!(w.stats.rollbacks, 0);
    assert!(flesh > 0, "the blocks never touched each other");
    assert!(
        e < e_start,
        "a damped pile must lose energy: {e_start} -> {e}"
    );
    (worst, rise)
}

/// The same pile with the adaptive step off (fixed steps, no rollback to hide a rise): the
/// contacts themselves are passive up to the integration error, which falls with the step.
#[test]
fn the_contacts_are_passive_with_the_adaptive_step_off() {
    let dir = tempfile::tempdir().unwrap();
    let (worst, rise) = fixed_step_pile(dir.path(), "0.0005");
    let (worst_half, rise_half) = fixed_step_pile(dir.path(), "0.00025");
    let (worst_quarter, rise_quarter) = fixed_step_pile(dir.path(), "0.000125");
    assert!(
        worst < WORST_FIXED,
        "energy rose by {worst:.3e} in one step"
    );
    assert!(rise < RISE_FIXED, "rises summed {rise:.3e} J");
    assert!(
        worst_half < WORST_ANY && rise_half < 10.0 * RISE_FIXED,
        "at half the step: energy rose by {worst_half:.3e} in one step, {rise_half:.3e} J in all"
    );
    assert!(
        worst / worst_quarter > TWO_HALVINGS_GAIN && rise / rise_quarter > TWO_HALVINGS_GAIN,
        "a quarter of the step cut the largest rise {:.1}× and their sum {:.1}×: not \
         integration error",
        worst / worst_quarter,
        rise / rise_quarter
    );
}

#[test]
fn momentum_is_kept_with_friction() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(repo("urdf/blocks_collide.scene.toml"))
        .unwrap()
        .replace(
            "urdf = \"block.urdf\"",
            "urdf = \"URDF/block.urdf\"\nfriction = 0.8",
        );
    let scene = write_scene(dir.path(), "f.scene.toml", &text);
    let (s, _) = run_scene(&scene, &[]);
    let (m0, m1) = momenta(&s);
    let lin = (0..3).map(|k| (m1[k] - m0[k]).abs()).fold(0.0, f64::max) / 2.0;
    let ang = (3..6).map(|k| (m1[k] - m0[k]).abs()).fold(0.0, f64::max) / m0[5].abs();
    println!(
        "blocks collide with friction 0.8: momentum drift linear {lin:.2e}, angular {ang:.2e}"
    );
    assert!(lin < 1e-9 && ang < 1e-9, "{lin} {ang}");
    // Friction did something: the spin of the left block changed.
    let wz = s["bodies"]["left"]["v"]["base_wz"].as_f64().unwrap();
    assert!((wz - 0.5).abs() > 1e-3, "{wz}");
}

#[test]
fn a_fast_body_does_not_pass_through_a_thin_wall() {
    // 10 m/s at a 1 cm wall in zero gravity: the flesh slows it, the kernel impulse (the
    // scene default's kernel, a quarter of each spring) stops it.
    let dir = tempfile::tempdir().unwrap();
    let scene = write_scene(
        dir.path(),
        "wall.scene.toml",
        r#"dt = 0.001
duration = 0.2
gravity = [0, 0, 0]
[[body]]
name = "block"
urdf = "URDF/block.urdf"
floating = true
position = [-0.3, 0, 0]
v0 = { base_vx = 10.0 }
[[obstacle]]
name = "wall"
type = "box"
size = [0.01, 1.0, 1.0]
"#,
    );
    let (s, t) = run_scene(&scene, &["--output-every", "0.001"]);
    let x = t.column("q_base_x").unwrap();
    let x_max = t
        .rows
        .iter()
        .map(|r| r[x])
        .fold(f64::NEG_INFINITY, f64::max);
    // World-frame speed over the last row (the summary's twist is in the base's frame, and an
    // off-centre kernel impulse sets the block spinning).
    let (a, b) = (&t.rows[t.rows.len() - 2], &t.rows[t.rows.len() - 1]);
    let vx = (b[x] - a[x]) / 0.001;
    println!(
        "wall: deepest centre x {x_max:.4} m (wall face at -0.005), final vx {vx:.3} m/s (world), {} rollbacks, {} kernel impulses",
        s["rollbacks"], s["kernel_impulses"]
    );
    assert!(
        x_max < -0.005,
        "the block's centre reached the wall: {x_max}"
    );
    assert!(vx < 0.0, "it did not bounce back: {vx}");
    assert!(s["rollbacks"].as_u64().unwrap() > 0);
}

#[test]
fn stiff_flesh_at_large_steps_stays_bounded() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("stiff.toml"),
        "[defaults]\nstiffness = 1e6\n",
    )
    .unwrap();
    let scene = write_scene(
        dir.path(),
        "stiff.scene.toml",
        r#"dt = 0.01
duration = 2.0
[[body]]
name = "block"
urdf = "URDF/block.urdf"
coating = "stiff.toml"
floating = true
position = [0, 0, 0.3]
[[obstacle]]
name = "ground"
type = "plane"
"#,
    );
    let (s, t) = run_scene(&scene, &["--output-every", "0.01"]);
    assert!(t.rows.iter().flatten().all(|x| x.is_finite()));
    let z = t.column("q_base_z").unwrap();
    let (e0, e1) = (
        s["energy_start"].as_f64().unwrap(),
        s["energy_max"].as_f64().unwrap(),
    );
    println!(
        "stiff k=1e6 dt=10ms: {} steps, {} rollbacks, dt_min {}, energy start {e0:.4} max {e1:.4}, final z {:.4}",
        s["steps"], s["rollbacks"], s["dt_min"], t.rows.last().unwrap()[z]
    );
    assert!(e1 <= e0 * (1.0 + 1e-3), "{e1} vs {e0}");
    assert!(t.rows.iter().all(|r| r[z] > 0.0 && r[z] < 0.31));
}

/// The largest bend of joint2 of the coated double pendulum (fixed, no gravity, no joint
/// limits) under a constant torque.
fn bend(dir: &Path, coating: &str, torque: f64) -> f64 {
    std::fs::write(dir.join("c.toml"), coating).unwrap();
    let scene = write_scene(
        dir,
        "bend.scene.toml",
        &format!(
            r#"dt = 0.0005
duration = 0.8
gravity = [0, 0, 0]
[[body]]
name = "arm"
urdf = "URDF/double_pendulum.urdf"
coating = "c.toml"
self_collision = "all"
torque = {{ joint2 = {torque} }}
"#
        ),
    );
    let (_, t) = run_scene(&scene, &["--output-every", "0.005"]);
    let q = t.column("q_joint2").unwrap();
    t.rows.iter().map(|r| r[q].abs()).fold(0.0, f64::max)
}

#[test]
fn flesh_between_links_makes_angle_constraints() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let thin = bend(d, "[defaults]\n", 3.0);
    let thick = bend(d, "[defaults]\nradius_scale = 2.0\n", 3.0);
    // One-sided flesh: twice as thick on the links' -x side, which leads when joint2 turns
    // positively about +y (link2, hanging along -z, swings towards -x), unchanged on +x.
    let one_sided = "[defaults]\nthicken = [-1.0, 0.0, 0.0]\n";
    let towards_thick = bend(d, one_sided, 3.0);
    let towards_thin = bend(d, one_sided, -3.0);
    let thin_back = bend(d, "[defaults]\n", -3.0);
    println!(
        "angle limits under 3 N·m: default flesh {thin:.3} rad (other way {thin_back:.3}), thick \
         flesh {thick:.3} rad; one-sided flesh {towards_thick:.3} rad towards its thick side, \
         {towards_thin:.3} rad the other way"
    );
    assert!(thin < 3.0, "the flesh did not stop the bend: {thin}");
    assert!(thick < thin, "{thick} vs {thin}");
    // The default coating is symmetric: the same limit both ways.
    assert!(
        (thin - thin_back).abs() < 0.02 * thin,
        "{thin} vs {thin_back}"
    );
    assert!(
        towards_thick < towards_thin - 0.05,
        "one-sided flesh: {towards_thick} vs {towards_thin}"
    );
}

#[test]
fn bowling_the_head_on_skittle_stops_the_chain() {
    // With and without the head-on skittle: the chain's swing speed 0.2 s after the hit.
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(repo("urdf/bowling.scene.toml"))
        .unwrap()
        .replace("urdf = \"", "urdf = \"URDF/");
    let with = write_scene(dir.path(), "bowling.scene.toml", &text);
    let without_text = text.replace(
        "name = \"head_on\"\nurdf = \"URDF/skittle.urdf\"\nfloating = true\nposition = [0, 0.0, 0.0]",
        "name = \"head_on\"\nurdf = \"URDF/skittle.urdf\"\nfloating = true\nposition = [0, 5.0, 0.0]",
    );
    assert_ne!(text, without_text);
    let speed_at = |scene: &Path| {
        let (_, t) = run_scene(scene, &["--duration", "0.45", "--output-every", "0.01"]);
        let v = t.column("chain/v_anchor_joint").unwrap();
        let at = |time: f64| t.rows.iter().find(|r| (r[0] - time).abs() < 1e-6).unwrap()[v];
        (at(0.15), at(0.4))
    };
    let (before, hit) = speed_at(&with);
    let without = write_scene(dir.path(), "free.scene.toml", &without_text);
    let (_, free) = speed_at(&without);
    let drop = 1.0 - hit.abs() / free.abs();
    println!(
        "bowling: chain at {before:.2} rad/s before the hit; 0.2 s after it {hit:.2} rad/s, \
         {free:.2} rad/s without the head-on skittle: {:.0} % slower",
        100.0 * drop
    );
    assert!(drop > 0.8, "{drop}");
}

#[test]
fn octopus_tentacles_collide_and_it_falls() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(repo("urdf/octopus.scene.toml"))
        .unwrap()
        .replace("urdf = \"", "urdf = \"URDF/");
    let scene = write_scene(dir.path(), "octopus.scene.toml", &text);
    // The scene's 1.2 s: its tentacle tips, with flesh sized for the whole octopus since issue
    // 14, bounce it once off the ground (0.42 m at 0.5 s, back up to 0.61 m) before it settles.
    let (s, t) = run_scene(&scene, &["--output-every", "0.01"]);
    let z = t.column("q_base_z").unwrap();
    let top = t
        .rows
        .iter()
        .map(|r| r[z])
        .fold(f64::NEG_INFINITY, f64::max);
    let end = t.rows.last().unwrap()[z];
    println!(
        "octopus: up to {} flesh contacts, base from 0.6 m up to {top:.3} m, down to {end:.3} m",
        s["max_flesh_contacts"]
    );
    assert!(s["max_flesh_contacts"].as_u64().unwrap() > 0);
    assert!(top > 0.7 && end < 0.4, "{top} {end}");
}

/// The coated Panda pressing its hand into a box (urdf/panda_box.scene.toml): it comes to rest
/// against the box, and the box's push balances the joint-1 torques. Statics about joint 1's
/// axis (world z through the base): τ_cmd + k (q1_ref - q1) + Σ (x × f)·z = 0, with the
/// contact forces and points the loop reports. Gravity has no moment about a vertical axis.
#[test]
fn panda_pushing_a_box_balances_its_torque() {
    let mut w = World::from_scene(&repo("urdf/panda_box.scene.toml")).unwrap();
    let samples: usize = w.bodies[0].model.flesh.cylinders;
    assert!(samples >= 2000, "{samples} sample points");
    while w.t < 1.5 {
        w.step().unwrap();
    }
    assert!(!w.contacts.is_empty(), "the hand is off the box");
    let b = &w.bodies[0];
    let q1 = b.now.state.q[0];
    let hold = b.control().kp[0] * (b.control().q_ref[0] - q1);
    let cmd = b.torque[0];
    let contact: f64 = w.contacts.iter().map(|c| c.point.cross(&c.force).z).sum();
    let v = b.now.state.v.amax();
    println!(
        "panda on the box: q1 {q1:.5} rad, command {cmd} N·m, hold {hold:.4} N·m, contacts \
         {contact:.4} N·m ({} springs), |v| max {v:.1e}, {} steps, {} rollbacks",
        w.contacts.len(),
        w.stats.steps,
        w.stats.rollbacks
    );
    assert!(v < 1e-3, "not at rest: {v}");
    let residual = cmd + hold + contact;
    assert!(
        residual.abs() < 0.01 * cmd.abs(),
        "joint 1 statics: {cmd} + {hold} + {contact} = {residual}"
    );
    assert!(
        contact > 0.3 * cmd.abs(),
        "the box carries the push: {contact}"
    );
}

/// The energy the adaptive rule checks is the skeleton's, also with gravity compensation (whose
/// RNEA runs at zero velocity in the same scratch: the kinetic energy was once read from there
/// as zero, and every contact step of the Panda looked like an energy gain).
#[test]
fn checked_energy_is_the_skeletons_with_gravity_compensation() {
    use soft_skin::dynamics::kinematics::{energy, forward_kinematics};
    let mut w = World::from_scene(&repo("urdf/panda_push.scene.toml")).unwrap();
    while w.t < 0.05 {
        w.step().unwrap();
    }
    let b = &w.bodies[0];
    let mut s = soft_skin::dynamics::Scratch::new(&b.model);
    forward_kinematics(&b.model, &b.now.state.q, &b.now.state.v, &mut s);
    let e = energy(&b.model, &s);
    println!(
        "kinetic {:.6e} J (checked {:.6e})",
        e.kinetic, b.now.energy.kinetic
    );
    assert!(e.kinetic > 1e-6, "the arm moves: {}", e.kinetic);
    assert!((b.now.energy.kinetic - e.kinetic).abs() <= 1e-12 * e.kinetic);
    assert!((b.now.energy.potential - e.potential).abs() <= 1e-12 * e.potential.abs());
}

/// Only elements that can touch something are tested: a link whose coating says
/// `collides = false` falls through the ground (its flesh still simulated), and a link welded
/// to the world is not tested against a fixed obstacle (nothing there can move) while the same
/// block, free, is.
#[test]
fn links_that_cannot_or_may_not_touch_are_not_tested() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("ghost.toml"),
        "[defaults]\ncollides = false\n",
    )
    .unwrap();
    let scene = |coating: &str, floating: bool| {
        write_scene(
            dir.path(),
            "s.scene.toml",
            &format!(
                "dt = 0.001\nduration = 0.3\n[[body]]\nname = \"block\"\nurdf = \"URDF/block.urdf\"\n\
                 floating = {floating}\n{coating}position = [0, 0, 0.04]\n\
                 [[obstacle]]\nname = \"ground\"\ntype = \"plane\"\n"
            ),
        )
    };
    let (s, t) = run_scene(&scene("", true), &[]);
    assert!(s["max_contacts"].as_u64().unwrap() > 0);
    let z = t.column("q_base_z").unwrap();
    assert!(t.rows.last().unwrap()[z] > 0.03, "it stands on its flesh");

    let (s, t) = run_scene(&scene("coating = \"ghost.toml\"\n", true), &[]);
    assert_eq!(s["max_contacts"].as_u64().unwrap(), 0);
    let z_end = t.rows.last().unwrap()[z];
    assert!(
        (z_end - (0.04 - 0.5 * 9.81 * 0.09)).abs() < 1e-6,
        "free fall: {z_end}"
    );

    let (s, _) = run_scene(&scene("", false), &[]);
    assert_eq!(
        s["max_contacts"].as_u64().unwrap(),
        0,
        "welded block against fixed ground"
    );
}

/// Gravity compensation and the joint hold are evaluated at every integrator stage, so RK4
/// stays fourth order on a held, compensated arm: the Panda (no obstacles, hold, a torque on
/// joint 1, an initial swing) at 2, 1 and 0.5 ms against 1/16 ms. (With them computed once per
/// step and held, RK4 was first order: 0.045 rad in 1 s at 1 ms.) The fingers are held off
/// their limits and self-collision is off: a stop or a contact is not smooth (links 1 and 3's
/// capsules touch in this pose, as MoveIt's Panda SRDF knows).
#[test]
fn rk4_stays_fourth_order_with_gravity_compensation_and_a_hold() {
    let dir = tempfile::tempdir().unwrap();
    let at = |dt: f64| {
        let scene = write_scene(
            dir.path(),
            &format!("held_{dt}.scene.toml"),
            &format!(
                "dt = {dt}\nadaptive = false\nduration = 0.5\n[[body]]\nname = \"panda\"\n\
                 urdf = \"URDF/panda.urdf\"\ngravity_compensation = true\n\
                 self_collision = \"none\"\n\
                 q0 = {{ panda_joint2 = -0.785, panda_joint4 = -2.356, panda_joint6 = 1.571, \
                 panda_finger_joint1 = 0.02, panda_finger_joint2 = 0.02 }}\n\
                 v0 = {{ panda_joint1 = 0.5, panda_joint4 = 0.8 }}\n\
                 hold_stiffness = {{ panda_joint1 = 50, panda_joint2 = 600, panda_joint4 = 600, \
                 panda_joint6 = 150, panda_finger_joint1 = 100, panda_finger_joint2 = 100 }}\n\
                 hold_damping = {{ panda_joint1 = 10, panda_joint2 = 30, panda_joint4 = 20, \
                 panda_joint6 = 3, panda_finger_joint1 = 2, panda_finger_joint2 = 2 }}\n\
                 torque = {{ panda_joint1 = -5.0 }}\n"
            ),
        );
        let mut w = World::from_scene(&scene).unwrap();
        while w.t < 0.5 - 1e-9 {
            w.step().unwrap();
        }
        assert!(w.contacts.is_empty() && w.flesh_contacts.is_empty());
        assert_eq!(
            w.stats.limit_stops, 0,
            "no joint reaches a limit (a stop is not smooth)"
        );
        w.bodies[0].now.state.q.clone()
    };
    let reference = at(1.0 / 16_000.0);
    let err = |dt: f64| (at(dt) - &reference).amax();
    let (e2, e1, e05) = (err(2e-3), err(1e-3), err(5e-4));
    println!("held Panda, RK4: error {e2:.3e} / {e1:.3e} / {e05:.3e} rad at 2 / 1 / 0.5 ms");
    assert!(e1 < 1e-7, "{e1}");
    assert!(e2 / e1 > 10.0 && e1 / e05 > 10.0, "{e2} {e1} {e05}");
}

/// An SRDF's `<disable_collisions>` pairs are never tested in the world: the bundled Panda in
/// MoveIt's "ready" pose has links 1 and 3 overlapping (its capsules are fat), a self-contact
/// at the default `non-adjacent`, gone with `urdf/panda.srdf`, which disables that pair as
/// MoveIt's panda config does.
#[test]
fn srdf_pairs_are_never_in_contact() {
    let dir = tempfile::tempdir().unwrap();
    let at = |srdf: bool| {
        let scene = write_scene(
            dir.path(),
            &format!("ready_{srdf}.scene.toml"),
            &format!(
                "dt = 1e-3\nduration = 0.01\n[[body]]\nname = \"panda\"\n\
                 urdf = \"URDF/panda.urdf\"\n{}gravity_compensation = true\n\
                 q0 = {{ panda_joint2 = -0.785, panda_joint4 = -2.356, panda_joint6 = 1.571, \
                 panda_joint7 = 0.785 }}\n",
                if srdf {
                    "srdf = \"URDF/panda.srdf\"\n"
                } else {
                    ""
                }
            ),
        );
        let mut w = World::from_scene(&scene).unwrap();
        let mut most = 0;
        while w.t < 0.01 - 1e-9 {
            w.step().unwrap();
            most = most.max(w.flesh_contacts.len());
        }
        most
    };
    assert!(at(false) > 0, "links 1 and 3 overlap in the ready pose");
    assert_eq!(at(true), 0);
}

/// A body whose flesh is too soft to carry it rests on its rigid kernel: the kernel stays at the
/// ground (within the 0.1 mm slop and one step's sinking, g dt², once it has landed) for seconds and does not sink
/// a little more each step, as a velocity impulse alone lets it (gravity's g dt of approach is
/// removed every step, but the g dt²/2 it moved is not).
#[test]
fn a_body_resting_on_its_kernel_does_not_sink() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("soft.coating.toml"),
        "[defaults]\nstiffness = 1.0\n",
    )
    .unwrap();
    let scene = write_scene(
        dir.path(),
        "rest.scene.toml",
        r#"dt = 0.001
duration = 3.0
kernel = 0.5
[[body]]
name = "block"
urdf = "URDF/block.urdf"
coating = "soft.coating.toml"
floating = true
position = [0, 0, 0.06]
[[obstacle]]
name = "ground"
type = "plane"
normal = [0, 0, 1]
"#,
    );
    let mut w = World::new(&soft_skin::sim::scene::SceneFile::read(&scene).unwrap()).unwrap();
    let kf = w.options.kernel;
    let lowest_kernel = |w: &World| {
        let b = &w.bodies[0];
        let mut low = f64::INFINITY;
        for e in &b.model.flesh.elements {
            let pose = b.frame_pose(e.frame);
            for i in 0..e.cylinders() {
                low = low.min(pose.transform_point(&e.point(i, kf * e.rest[i])).z);
            }
        }
        low
    };
    let (mut deepest, mut deepest_at_rest, mut z_at_1s) = (f64::INFINITY, f64::INFINITY, 0.0);
    while w.t < 3.0 - 1e-9 {
        w.step().unwrap();
        deepest = deepest.min(lowest_kernel(&w));
        if w.t > 1.0 {
            deepest_at_rest = deepest_at_rest.min(lowest_kernel(&w));
        }
        if (w.t - 1.0).abs() < 5e-4 {
            z_at_1s = w.bodies[0].now.state.q[2];
        }
    }
    let z_end = w.bodies[0].now.state.q[2];
    println!(
        "deepest kernel point {:.3} mm (after 1 s: {:.3} mm), centre {:.4} m at 1 s, {:.4} m at 3 s, {} lifts",
        deepest * 1e3,
        deepest_at_rest * 1e3,
        z_at_1s,
        z_end,
        w.stats.kernel_lifts
    );
    assert!(w.stats.kernel_lifts > 0, "the flesh did carry it: no test");
    // Landing: the slop and one step's travel at about 0.5 m/s; at rest: the slop and g dt².
    assert!(deepest > -1e-3, "deepest kernel {deepest}");
    assert!(
        deepest_at_rest > -(1e-4 + 9.81 * 1e-6) - 1e-6,
        "deepest kernel at rest {deepest_at_rest}"
    );
    assert!(
        (z_end - z_at_1s).abs() < 1e-4,
        "sank {} m in 2 s",
        z_at_1s - z_end
    );
}

/// The flesh-against-flesh tests on two threads (`threads = 2`) give the same bits as on one:
/// the ten-brick pile while it lands and settles (thousands of flesh contacts between bodies),
/// every coordinate, velocity and spring length, and the step sizes taken.
#[test]
fn two_threads_give_the_same_bits_as_one() {
    let run = |threads: usize| {
        let mut scene =
            soft_skin::sim::scene::SceneFile::read(&repo("urdf/brick_pile.scene.toml")).unwrap();
        scene.threads = threads;
        let mut w = World::new(&scene).unwrap();
        while w.t < 0.4 {
            w.step().unwrap();
        }
        let mut bits: Vec<u64> = Vec::new();
        for b in &w.bodies {
            let s = &b.now.state;
            bits.extend(s.q.iter().chain(s.v.iter()).map(|x| x.to_bits()));
            bits.extend(
                s.flesh
                    .length
                    .iter()
                    .chain(&s.flesh.rate)
                    .map(|x| x.to_bits()),
            );
        }
        (
            bits,
            w.stats.steps,
            w.stats.rollbacks,
            w.stats.max_flesh_contacts,
            w.stats.helper_cpu_ns,
        )
    };
    let (one, two) = (run(1), run(2));
    assert!(one.3 > 500, "{} flesh contacts at most", one.3);
    assert_eq!(one.4, 0, "one thread counted helper CPU");
    assert!(two.4 > 0, "two threads never ran the tests apart");
    assert_eq!((one.1, one.2), (two.1, two.2), "steps and rollbacks");
    assert!(one.0 == two.0, "the states differ");
    println!(
        "{} steps, {} rollbacks, the same bits; helper CPU {} ms",
        one.1,
        one.2,
        two.4 / 1_000_000
    );
}

/// A 2 kg block thrown flat at the ground at 3 m/s in zero gravity, for `duration` s.
fn thrown_block(dir: &Path, duration: f64) -> std::path::PathBuf {
    let text = format!(
        "dt = 0.001\nduration = {duration}\ngravity = [0, 0, 0]\n[[body]]\nname = \"a\"\n\
         urdf = \"URDF/block.urdf\"\nfloating = true\nposition = [0, 0, 0.1]\n\
         v0 = {{ base_vz = -3.0 }}\n[[obstacle]]\nname = \"ground\"\ntype = \"plane\"\n"
    );
    write_scene(dir, "throw.scene.toml", &text)
}

/// With `SOFT_SKIN_DEBUG` set, each rejected step's line is followed by the pairs whose
/// contacts' energy changed most over it, so that a burst of small steps names the links that
/// make it: a block thrown flat at the ground names its link and the ground, and its one pair
/// carries the whole change of contact energy the step's line reports.
#[test]
fn a_rejected_steps_debug_lines_name_the_pairs_that_made_it() {
    let dir = tempfile::tempdir().unwrap();
    let scene = thrown_block(dir.path(), 0.05);
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_soft_skin"))
        .env("SOFT_SKIN_DEBUG", "1")
        .args(["simulate", "--scene", scene.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    let err = stderr(&out);
    let lines: Vec<&str> = err.lines().collect();
    let du = |l: &str| -> f64 {
        let v = l
            .split(" dU=")
            .nth(1)
            .unwrap()
            .split([' ', ','])
            .next()
            .unwrap();
        v.parse().unwrap()
    };
    let mut rejected = 0;
    for (k, l) in lines.iter().enumerate() {
        if !(l.starts_with("t=") && l.contains(" dU=")) {
            continue;
        }
        rejected += 1;
        let pair = lines.get(k + 1).copied().unwrap_or_default();
        assert!(
            pair.starts_with("  a/block -> obstacle ground: dU="),
            "{l}\n{pair}"
        );
        let (step, of_pair) = (du(l), du(pair));
        assert!(
            (step - of_pair).abs() <= 1e-3 * step.abs() + 1e-12,
            "{l}\n{pair}"
        );
    }
    assert!(rejected > 0, "no step was rejected: {err}");
}

/// After a contact's onset has cut the step, a step whose energy fell lets the next one
/// quadruple, not just double: a block thrown flat at the ground comes back from its impact's
/// small steps in 4× jumps, each after a step that made no energy, and every step stays a
/// power-of-two part of the nominal one (so that steps tile output times exactly).
#[test]
fn the_step_quadruples_back_after_a_step_whose_energy_fell() {
    let dir = tempfile::tempdir().unwrap();
    let scene = thrown_block(dir.path(), 0.1);
    let mut w = World::from_scene(&scene).unwrap();
    let (mut last_dt, mut last_rise, mut quadrupled, mut smallest) = (0.0, 0.0, 0, 1.0f64);
    let mut e = w.totals().energy;
    while w.t < 0.1 - 1e-9 {
        let dt = w.step().unwrap();
        let e1 = w.totals().energy;
        let halvings = (1e-3 / dt).log2();
        assert!(
            (halvings - halvings.round()).abs() < 1e-9,
            "t = {}: dt {dt}",
            w.t
        );
        if last_dt > 0.0 && dt > 2.5 * last_dt {
            assert_eq!(dt, 4.0 * last_dt, "t = {}", w.t);
            assert!(
                last_rise <= 0.0,
                "t = {}: quadrupled after a step that made {last_rise:e} J",
                w.t
            );
            quadrupled += 1;
        }
        smallest = smallest.min(dt);
        last_rise = e1 - e;
        e = e1;
        last_dt = dt;
    }
    println!("thrown block: {quadrupled} quadruplings, smallest step {smallest:e} s");
    assert!(
        smallest <= 2.5e-4,
        "the impact did not cut the step: {smallest}"
    );
    assert!(quadrupled > 0, "the step never quadrupled");
}
