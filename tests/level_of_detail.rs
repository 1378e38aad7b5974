//! Level of detail: the automatic resolution (coarse flesh where nothing is near, fine where
//! something is) and sleeping cylinders, which change no trajectory.

mod common;
use common::*;
use soft_skin::sim::world::World;

/// Automatic resolution: a block coated at 6×12 and 12×24 (`auto_resolution`) uses its fine
/// flesh before it first touches the ground, its coarse flesh again once it has flown clear,
/// and its fine flesh again before it lands; the state of the flesh goes along. With the level
/// of detail off (12×24 throughout, nothing asleep) the trajectory is the same to the bit: the
/// coarse flesh is only ever used where nothing is near. The skin has one marker for the link.
#[test]
fn automatic_resolution_refines_before_contact_and_changes_no_trajectory() {
    use soft_skin::flesh::element::Variant;
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("auto.toml"),
        "[defaults]\nauto_resolution = true\nrings = 6\nsamples = 12\n",
    )
    .unwrap();
    let scene = write_scene(
        dir.path(),
        "auto.scene.toml",
        "dt = 0.001\nduration = 2.0\n[[body]]\nname = \"block\"\nurdf = \"URDF/block.urdf\"\n\
         floating = true\ncoating = \"auto.toml\"\nposition = [0, 0, 0.06]\nv0 = { base_vz = 3.0 }\n\
         [[obstacle]]\nname = \"ground\"\ntype = \"plane\"\n",
    );
    let mut on = World::from_scene(&scene).unwrap();
    let mut off = World::from_scene(&scene).unwrap();
    off.set_level_of_detail(false);
    let els = &on.bodies[0].model.flesh.elements;
    assert_eq!(els.len(), 2);
    assert_eq!((els[0].rings, els[0].samples), (6, 12));
    assert_eq!((els[1].rings, els[1].samples), (12, 24));
    assert_eq!(
        (els[0].variant, els[1].variant),
        (Variant::Coarse(1), Variant::Fine(0))
    );
    // Totals kept: the fine flesh has 4× the cylinders at about a quarter of the stiffness.
    let total = |i: usize| els[i].spring.stiffness * els[i].cylinders() as f64;
    assert!(
        (total(1) / total(0) - 1.0).abs() < 0.05,
        "{} vs {}",
        total(1),
        total(0)
    );
    assert_eq!(off.bodies[0].active(), &[false, true]);

    let mut contacts_while_coarse = 0;
    let mut max_diff: f64 = 0.0;
    let mut was_fine = on.bodies[0].active()[1];
    let mut switches = 0;
    while on.t < 2.0 - 1e-9 {
        on.step().unwrap();
        off.step().unwrap();
        assert_eq!(on.t, off.t, "the two take the same steps");
        let fine = on.bodies[0].active()[1];
        switches += (fine != was_fine) as u32;
        was_fine = fine;
        if !fine && !on.contacts.is_empty() {
            contacts_while_coarse += 1;
        }
        for (a, b) in on.bodies[0]
            .now
            .state
            .q
            .iter()
            .zip(&off.bodies[0].now.state.q)
        {
            max_diff = max_diff.max((a - b).abs());
        }
    }
    let s = on.stats;
    println!(
        "auto resolution: {} refinements, {} coarsenings, max |Δq| {max_diff:e} against LOD off",
        s.refinements, s.coarsenings
    );
    assert_eq!(contacts_while_coarse, 0, "a contact met the coarse flesh");
    assert!(s.refinements >= 2 && s.coarsenings >= 1, "{s:?}");
    assert!(switches >= 3);
    assert_eq!(max_diff, 0.0);
    assert_eq!(off.stats.refinements + off.stats.coarsenings, 0);

    // One skin marker for the link, numbered by its coarse element, drawn at the resolution in
    // use.
    let src = soft_skin::ros::outputs::SkinSource::new(&on);
    let lengths = [&on.bodies[0].now.state.flesh.length[..]];
    let active = [on.bodies[0].active()];
    let mut mesh = Default::default();
    let m = src.markers(on.t, &lengths, &active, Default::default(), &mut mesh);
    assert_eq!(m.markers.len(), 1);
    assert_eq!(m.markers[0].id, 0);
}

/// `bench lod` on the bundled Panda demo with the automatic resolution: it prints its figures,
/// the two runs agree to the bit, links switched resolution and flesh slept.
#[test]
fn bench_lod_prints_the_same_trajectories_on_and_off() {
    let o = soft_skin(&[
        "bench",
        "lod",
        "--scene",
        repo("urdf/panda_demo_auto.scene.toml").to_str().unwrap(),
        "--duration",
        "0.3",
        "--repeats",
        "1",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    let field = |k: &str| -> f64 {
        out.split_whitespace()
            .find_map(|w| w.strip_prefix(&format!("{k}=")))
            .unwrap_or_else(|| panic!("{k} in {out}"))
            .parse()
            .unwrap()
    };
    assert_eq!(field("max_joint_diff"), 0.0, "{out}");
    assert_eq!(field("max_contact_force_diff_n"), 0.0, "{out}");
    assert!(field("peak_contact_force_n") > 1.0, "{out}");
    assert!(
        field("refinements") >= 1.0 && field("asleep_share") > 0.5,
        "{out}"
    );
    assert!(
        field("skin_triangles_on") < field("skin_triangles_off"),
        "{out}"
    );
    let bad = soft_skin(&["bench", "lod", "--duration", "0"]);
    assert_eq!(bad.status.code(), Some(2), "{}", stderr(&bad));
}

/// Sleeping per cylinder: a block resting on the ground keeps its element awake (it touches the
/// ground every step), but its cylinders away from the ground come to rest and are not updated;
/// kicked over, it lands on another face, whose cylinders (asleep until then) take the contact.
/// The run with the level of detail off gives the same trajectory: a sleeping cylinder is
/// within 1 nm of rest and nothing touches it.
#[test]
fn cylinders_at_rest_and_untouched_sleep_until_a_contact_moves_them() {
    let scene = repo("urdf/block_drop.scene.toml");
    let mut on = World::from_scene(&scene).unwrap();
    let mut off = World::from_scene(&scene).unwrap();
    off.set_level_of_detail(false);
    let mut max_diff: f64 = 0.0;
    let run = |on: &mut World, off: &mut World, until: f64, max_diff: &mut f64| {
        while on.t < until - 1e-9 {
            on.step().unwrap();
            off.step().unwrap();
            assert_eq!(on.t, off.t, "the two take the same steps");
            for (a, b) in on.bodies[0]
                .now
                .state
                .q
                .iter()
                .zip(&off.bodies[0].now.state.q)
            {
                *max_diff = max_diff.max((a - b).abs());
            }
        }
    };
    run(&mut on, &mut off, 1.0, &mut max_diff);
    let settled = on.stats;
    run(&mut on, &mut off, 1.5, &mut max_diff);
    let rested = on.stats;
    assert!(!on.contacts.is_empty(), "it rests on the ground");
    // Over the last 0.5 s: the element is never asleep, most of its cylinders are.
    let (done, asleep) = (
        rested.cylinder_updates - settled.cylinder_updates,
        rested.cylinder_updates_asleep - settled.cylinder_updates_asleep,
    );
    println!(
        "resting: {asleep} of {} cylinder updates asleep",
        done + asleep
    );
    assert_eq!(
        rested.element_updates_asleep,
        settled.element_updates_asleep
    );
    assert!(asleep > done, "{asleep} asleep, {done} done");
    assert_eq!(off.stats.cylinder_updates_asleep, 0);
    // The sleepers are exactly at rest, and none is in contact.
    let e = &on.bodies[0].model.flesh.elements[0];
    let fl = &on.bodies[0].now.state.flesh;
    let sleepers: Vec<usize> = (0..e.cylinders())
        .filter(|&i| fl.length[e.offset + i] == e.rest[i] && fl.rate[e.offset + i] == 0.0)
        .collect();
    assert!(
        sleepers.len() > e.cylinders() / 2,
        "{} of {}",
        sleepers.len(),
        e.cylinders()
    );
    assert!(on.contacts.iter().all(|c| !sleepers.contains(&c.cylinder)));

    // Kicked up and spun about x, it tumbles: the sleepers meet the ground, and the run with
    // the level of detail off still gives the same trajectory.
    let names = on.bodies[0].model.v_names();
    for w in [&mut on, &mut off] {
        let v = &mut w.bodies[0].now.state.v;
        v[names.iter().position(|n| n == "base_vz").unwrap()] = 1.5;
        v[names.iter().position(|n| n == "base_wx").unwrap()] = 12.0;
    }
    let mut woken = std::collections::BTreeSet::new();
    // 2.5 s after the kick (1.5 s left it still rocking on an edge, 4 cm/s, since issue 15's
    // contact changes).
    while on.t < 4.0 - 1e-9 {
        let next = on.t + 1e-3;
        run(&mut on, &mut off, next, &mut max_diff);
        woken.extend(
            on.contacts
                .iter()
                .map(|c| c.cylinder)
                .filter(|i| sleepers.contains(i)),
        );
    }
    println!(
        "kicked: {} of {} sleepers met the ground, max |Δq| against LOD off {max_diff:e}",
        woken.len(),
        sleepers.len()
    );
    assert!(woken.len() > 10, "{woken:?}");
    assert!(!on.contacts.is_empty(), "it rests on the ground again");
    assert!(max_diff < 1e-9, "{max_diff:e}");
}
