//! Every robot of example-robot-data 6.0.0 (PyPI, pinned in tests/py/requirements.txt; 69
//! URDFs with their meshes) loaded, coated (no rest intersection, every skin shell a closed
//! 2-manifold by trimesh) and simulated for 2 s at the defaults through `soft_skin bench
//! robots`, as a new user would. `ur3.urdf` (no links) is the one refusal allowed. The robots
//! that still fail a point are listed below, each with why: the test fails when one of them
//! starts to pass too (remove it from its list) as when any other fails. And the skin's
//! fidelity to the collision geometry, measured again with Pinocchio and trimesh.

mod common;
use common::*;

/// Diverge within 2 s with joint limits on: none (`human`, ball joints as three revolute ones
/// through massless links, ran since those joints get an armature; `icub`, a point-mass head on
/// three neck joints, since a zero tensor gets a sphere's inertia).
const DIVERGING: &[&str] = &[];

/// tests/py/skin_fidelity.py with `args`: its stdout (it must succeed).
fn skin_check(args: &[&std::ffi::OsStr]) -> String {
    let check = std::process::Command::new(python())
        .arg(repo("tests/py/skin_fidelity.py"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        check.status.success(),
        "{}",
        String::from_utf8_lossy(&check.stderr)
    );
    String::from_utf8_lossy(&check.stdout).into_owned()
}

/// `soft_skin bench robots --json` over the whole set with `extra`: one row per robot.
fn bench_robots(extra: &[&str]) -> Vec<serde_json::Value> {
    let share = robot_share();
    let robots = share.join("example-robot-data/robots");
    let mut args = vec![
        "bench",
        "robots",
        "--dir",
        robots.to_str().unwrap(),
        "--package-path",
        share.to_str().unwrap(),
        "--json",
    ];
    args.extend_from_slice(extra);
    let o = soft_skin(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    stdout(&o)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

#[test]
fn every_robot_loads_coats_and_runs_two_seconds() {
    let skins = tempfile::tempdir().unwrap();
    let rows = bench_robots(&[
        "--duration",
        "2",
        "--mesh-dir",
        skins.path().to_str().unwrap(),
    ]);
    assert_eq!(rows.len(), 69, "example-robot-data 6.0.0 ships 69 URDFs");
    let name = |r: &serde_json::Value| {
        let u = r["urdf"].as_str().unwrap();
        u.rsplit('/').next().unwrap().to_string()
    };
    let mut problems = Vec::new();
    let mut passed = 0;
    for r in &rows {
        let n = name(r);
        let load = r["load_error"].as_str();
        if n == "ur3.urdf" {
            if !load.is_some_and(|e| e.contains("has no links")) {
                problems.push(format!(
                    "{n}: should be refused for having no links: {load:?}"
                ));
            }
            continue;
        }
        if let Some(e) = load {
            problems.push(format!("{n}: refused: {e}"));
            continue;
        }
        if let Some(e) = r["coat_error"].as_str() {
            problems.push(format!("{n}: coating failed: {e}"));
        }
        let diverged = r["simulate_error"].as_str();
        match (diverged, DIVERGING.contains(&n.as_str())) {
            (Some(e), false) => problems.push(format!("{n}: {e}")),
            (None, true) => problems.push(format!("{n} runs now: take it off DIVERGING")),
            _ => {}
        }
        let crossings = r["rest_intersections"].as_u64().unwrap();
        if crossings > 0 {
            problems.push(format!("{n}: {crossings} rest intersections"));
        }
        if diverged.is_none() && crossings == 0 && r["coat_error"].is_null() {
            passed += 1;
        }
    }
    // Every skin shell closed, manifold, outward (trimesh), one per coated link (per group of
    // parts where a link has several tubes: `pieces`).
    let closed = skin_check(&["--closed-only".as_ref(), skins.path().as_os_str()]);
    let mut checked = 0;
    for l in closed.lines() {
        let j: serde_json::Value = serde_json::from_str(l).unwrap();
        checked += 1;
        if j["shells"] != j["coated"] || !j["not_closed"].as_array().unwrap().is_empty() {
            problems.push(format!("{}: skin shells not all closed: {j}", j["robot"]));
        }
    }
    assert_eq!(checked, 68, "every robot but ur3");
    // A split at rest leaves each link at least 90 % of its uncut volume, all its splits
    // counted (`coat --json`'s adjustments say how much; TIAGo's safety box kept 59 % when each
    // of its eleven finger splits was measured against what the last had left).
    let mut reports = 0;
    for f in std::fs::read_dir(skins.path()).unwrap() {
        let path = f.unwrap().path();
        if path.extension().is_none_or(|e| e != "json") {
            continue;
        }
        reports += 1;
        let j: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        for a in j["adjustments"].as_array().unwrap() {
            let a = a.as_str().unwrap();
            let Some(shares) = a.split("they keep ").nth(1) else {
                continue;
            };
            for share in shares.split(" % ").take(2) {
                let share = share.trim_start_matches("and ");
                let kept: f64 = share.parse().unwrap_or_else(|_| panic!("{a}"));
                if kept < 90.0 {
                    problems.push(format!("{}: {a}", path.display()));
                }
            }
        }
    }
    assert_eq!(reports, 68, "a coating report per robot but ur3");
    // The skin follows the collision geometry (the robot's figures: p95 ≤ 5 mm and mean ≤ 2 mm
    // both ways) on at least as many robots as measured: 49 of 68 (50 while placeholder links
    // were coated: TIAGo without its hand's six camera frames, 1 cm boxes of 1 g that its skin
    // followed to 0.6 mm, took its p95 from 5.03 to 4.56 mm, its real links the same; 22 before
    // links that miss were coated more finely, 44 before links no one tube follows were cut, 54
    // before COLLADA meshes were read: 13 robots' `.dae` links had been compared with their
    // inertia boxes).
    let follows = |f: &serde_json::Value| {
        ["skin_to_geometry", "geometry_to_skin"].iter().all(|w| {
            f[w]["p95"].as_f64().is_some_and(|x| x <= 5.0)
                && f[w]["mean"].as_f64().is_some_and(|x| x <= 2.0)
        })
    };
    let following = rows.iter().filter(|r| follows(&r["fidelity_mm"])).count();
    if following < 49 {
        problems.push(format!(
            "the skin follows the geometry on {following} robots of 68, was 49"
        ));
    }
    println!(
        "example-robot-data 6.0.0: {passed} of 69 load, coat without rest intersections and run 2 s; \
         {checked} skins checked closed by trimesh; {following} meet the fidelity target"
    );
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// The skin stands where the robot's collision surface is: on the bundled Panda, UR5 and
/// Solo12 at the default coating, the two-sided distance between the skin (`coat --mesh`) and
/// the URDF's collision surface placed by Pinocchio, measured by trimesh
/// (tests/py/skin_fidelity.py): p95 ≤ 5 mm and mean ≤ 2 mm both ways; and soft_skin's own
/// `fidelity_mm` agrees with it (same definitions, other code).
#[test]
fn the_skin_follows_the_collision_geometry() {
    let share = robot_share();
    let robots = share.join("example-robot-data/robots");
    let dir = tempfile::tempdir().unwrap();
    for urdf in [
        repo("urdf/panda.urdf"),
        robots.join("ur_description/urdf/ur5_robot.urdf"),
        robots.join("solo_description/robots/solo12.urdf"),
    ] {
        let obj = dir.path().join("skin.obj");
        let o = soft_skin(&[
            "coat",
            "--urdf",
            urdf.to_str().unwrap(),
            "--package-path",
            share.to_str().unwrap(),
            "--mesh",
            obj.to_str().unwrap(),
            "--json",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let ours: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
        let report = dir.path().join("coat.json");
        std::fs::write(&report, stdout(&o)).unwrap();
        let out = skin_check(&[
            urdf.as_os_str(),
            obj.as_os_str(),
            report.as_os_str(),
            share.as_os_str(),
        ]);
        let theirs: serde_json::Value = serde_json::from_str(&out).unwrap();
        let name = urdf.file_name().unwrap().to_string_lossy().to_string();
        assert!(
            theirs["not_closed"].as_array().unwrap().is_empty(),
            "{name}: {theirs}"
        );
        for way in ["skin_to_geometry", "geometry_to_skin"] {
            let t = &theirs["robot"][way];
            let u = &ours["fidelity_mm"][way];
            let f = |v: &serde_json::Value, k: &str| v[k].as_f64().unwrap();
            println!(
                "{name} {way}: trimesh mean {:.2} p95 {:.2} max {:.1} mm; soft_skin {:.2} / {:.2} / {:.1}",
                f(t, "mean"), f(t, "p95"), f(t, "max"), f(u, "mean"), f(u, "p95"), f(u, "max")
            );
            assert!(
                f(t, "p95") <= 5.0 && f(t, "mean") <= 2.0,
                "{name} {way}: {t}"
            );
            assert!(
                (f(t, "mean") - f(u, "mean")).abs() < 0.3,
                "{name} {way}: {t} vs {u}"
            );
            assert!(
                (f(t, "p95") - f(u, "p95")).abs() < 0.5,
                "{name} {way}: {t} vs {u}"
            );
        }
    }
}

/// The floating-base robots of the set: legged, humanoid and flying (example-robot-data's
/// loaders give these a free-flyer), 35 URDFs, 36 robots (`anymal.urdf` is ANYmal B and C). In
/// two lists of about 110 and 80 s of CPU each (measured), one test each, so that the two run side by
/// side.
const FLOATING_A: &[&str] = &[
    "anymal.urdf",
    "b1-z1.urdf",
    "b1.urdf",
    "centauro.urdf",
    "g1_29dof_with_hand_rev_1_0.urdf",
    "go1.urdf",
    "go2.urdf",
    "hextilt_flying_arm_5.urdf",
    "human.urdf",
    "hyq_no_sensors.urdf",
    "iris.urdf",
    "laikago.urdf",
    "quadrotor_base.urdf",
    "quadruped.urdf",
    "romeo.urdf",
    "romeo_small.urdf",
    "solo.urdf",
    "talos_reduced_corrected.urdf",
];

const FLOATING_B: &[&str] = &[
    "a1.urdf",
    "alexander_v1.lowerBodyOnly.urdf",
    "anymal-kinova.urdf",
    "bolt.urdf",
    "borinot_flying_arm_2.urdf",
    "g1_29dof_rev_1_0.urdf",
    "icub.urdf",
    "icub_reduced.urdf",
    "iris_simple.urdf",
    "romeo_laas_small.urdf",
    "simple_humanoid.urdf",
    "simple_humanoid_classical.urdf",
    "solo12.urdf",
    "talos_full_v2.urdf",
    "talos_full_v2_box.urdf",
    "talos_reduced.urdf",
    "talos_reduced_box.urdf",
];

/// Every floating-base robot of the set, its lowest skin point 5 cm above a ground plane, falls
/// for 2 s at the scene defaults, its joints unactuated (it lands and folds up): no NaN, no
/// link's centre below the ground (its centre of gravity, or its geometry's centre where the
/// centre of gravity lies off the geometry), no spring anchor below it.
#[test]
fn the_first_half_of_the_floating_robots_lands_on_its_flesh() {
    drop_robots(FLOATING_A, 1);
}

#[test]
fn the_second_half_of_the_floating_robots_lands_on_its_flesh() {
    // anymal.urdf (two robots) is in the first half.
    drop_robots(FLOATING_B, 0);
}

/// Drops `names` (file names; `twice` of them name two robots) with `bench robots --drop`.
fn drop_robots(names: &[&str], twice: usize) {
    let rows = bench_robots(&["--duration", "0", "--drop", &names.join(","), "--only-drop"]);
    assert_eq!(rows.len(), names.len() + twice, "{names:?}");
    let mut problems = Vec::new();
    let (mut cpu, mut steps) = (0.0, 0);
    for r in &rows {
        let n = r["urdf"].as_str().unwrap().rsplit('/').next().unwrap();
        let d = &r["drop"];
        if d.is_null() {
            problems.push(format!("{n}: not dropped: {r}"));
            continue;
        }
        let mm = |k: &str| d[k].as_f64().unwrap() * 1e3;
        println!(
            "{n}: lowest centre {:.1} mm, lowest anchor {:.1} mm, ground {:.1} mm in, {} steps \
             ({} rollbacks, {} forced), {:.1} s CPU, real-time factor {:.2}",
            mm("lowest_com_m"),
            mm("lowest_kernel_m"),
            mm("ground_penetration_m"),
            d["steps"],
            d["rollbacks"],
            d["forced"],
            d["cpu_s"],
            d["realtime_factor"]
        );
        cpu += d["cpu_s"].as_f64().unwrap();
        steps += d["steps"].as_u64().unwrap();
        if let Some(e) = d["error"].as_str() {
            problems.push(format!("{n}: stopped: {e}"));
        }
        if !(mm("lowest_com_m") > 0.0) {
            problems.push(format!("{n}: a link's centre went below the ground: {d}"));
        }
        if !(mm("lowest_kernel_m") > -1.0) {
            problems.push(format!("{n}: a spring anchor went below the ground: {d}"));
        }
        // Issue 15: forced steps at most 1 % of the accepted (at most 0.23 %, ANYmal-Kinova's
        // 6 of 2 605, measured) and accepted steps at most 1.5× the nominal count (at most
        // 1.45×, Talos full with boxes' 2 907; docs/benchmarks.md).
        let (robot_steps, forced) = (d["steps"].as_u64().unwrap(), d["forced"].as_u64().unwrap());
        if forced * 100 > robot_steps {
            problems.push(format!("{n}: {forced} of {robot_steps} steps forced"));
        }
        if robot_steps > 3000 {
            problems.push(format!(
                "{n}: {robot_steps} steps, over 1.5× the nominal 2 000"
            ));
        }
    }
    println!(
        "{} robots dropped: {steps} steps, {cpu:.0} s CPU",
        rows.len()
    );
    assert!(problems.is_empty(), "{}", problems.join("\n"));
    // The step rule's cost, against a regression: measured 1.10 and 1.12 times the nominal
    // 2 000 steps per robot on average for the two halves (1.17 and 1.16 with the step held
    // four steps after a rollback, not one; 1.17 and 1.26 before the coating kept links apart
    // in the pose a scene starts from and left placeholder links uncoated; 4.9 and 3.4 before
    // the flesh overlap was made continuous where it jumped; 125–207 times before issue 15).
    let per_robot = steps as f64 / rows.len() as f64 / 2000.0;
    assert!(
        per_robot < 1.2,
        "{per_robot:.1} × the nominal steps per robot"
    );
}

/// Solo12's drop row for `seconds` s, with the `bench robots` arguments `extra`.
fn solo12_drop(seconds: &str, extra: &[&str]) -> serde_json::Value {
    let mut args = vec![
        "--duration",
        "0",
        "--drop",
        "solo12.urdf",
        "--only-drop",
        "--drop-duration",
        seconds,
    ];
    args.extend_from_slice(extra);
    let rows = bench_robots(&args);
    assert_eq!(rows.len(), 1);
    rows[0]["drop"].clone()
}

/// `bench robots --self-collision` sets the drops' scene key: Solo12 dropped for 1 s folds onto
/// itself (its deepest contact, flesh on flesh, is deeper than the ground's), and with `none`
/// its deepest contact is the ground's. A value that is not a scene key's is refused by name.
#[test]
fn the_drops_take_the_self_collision_key() {
    let drop = |pairs: &str| {
        let d = solo12_drop("1", &["--self-collision", pairs]);
        assert!(d["error"].is_null(), "{d}");
        let mm = |k: &str| d[k].as_f64().unwrap() * 1e3;
        (mm("max_penetration_m"), mm("ground_penetration_m"))
    };
    let (deepest, ground) = drop("non-adjacent");
    assert!(
        deepest > ground + 1.0,
        "{deepest} mm deepest, {ground} mm into the ground"
    );
    let (deepest, ground) = drop("none");
    assert!(
        deepest == ground,
        "{deepest} mm deepest, {ground} mm into the ground"
    );
    let share = robot_share();
    let o = soft_skin(&[
        "bench",
        "robots",
        "--dir",
        share.join("example-robot-data/robots").to_str().unwrap(),
        "--self-collision",
        "adjacent",
    ]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("'adjacent' is not a self-collision setting (non-adjacent, all, none)"),
        "{}",
        stderr(&o)
    );
}

/// `bench robots --energy-tolerance` sets the drops' scene key: Solo12 dropped for 0.5 s takes
/// the same steps with 1e-6 named as with none (the scene default), fewer rollbacks with a
/// looser 1e-3, and a value the scene refuses stops the drop with the key's name.
#[test]
fn the_drops_take_the_energy_tolerance_key() {
    let drop = |extra: &[&str]| solo12_drop("0.5", extra);
    let count = |d: &serde_json::Value, k: &str| d[k].as_u64().unwrap();
    let default = drop(&[]);
    let named = drop(&["--energy-tolerance", "1e-6"]);
    let loose = drop(&["--energy-tolerance", "1e-3"]);
    for d in [&default, &named, &loose] {
        assert!(d["error"].is_null(), "{d}");
    }
    assert_eq!(count(&default, "steps"), count(&named, "steps"));
    assert_eq!(count(&default, "rollbacks"), count(&named, "rollbacks"));
    assert!(
        count(&loose, "rollbacks") < count(&default, "rollbacks"),
        "{loose} against {default}"
    );
    let bad = drop(&["--energy-tolerance", "NaN"]);
    assert!(
        bad["error"]
            .as_str()
            .is_some_and(|e| e.contains("energy_tolerance: must be ≥ 0, got NaN")),
        "{bad}"
    );
}
