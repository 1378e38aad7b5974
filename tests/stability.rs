//! `soft_skin stability`: the map says what the methods' theory says. The fixed-step flesh
//! schemes blow up above their free spring's critical step (checked against its closed forms
//! in the unit tests), the engine as shipped (closed-form flesh + the rollback rule) stays
//! bounded at the same points, a fixed step tunnels where the rollback rule does not; and bad
//! ranges or an unwritable output directory are clear errors that leave nothing behind.

mod common;
use common::*;

/// One row of stability.csv.
#[derive(Debug)]
struct Row {
    method: String,
    k: f64,
    dt: f64,
    speed: f64,
    outcome: String,
    critical: Option<f64>,
}

fn rows(csv: &str) -> Vec<Row> {
    let mut lines = csv.lines();
    assert!(lines
        .next()
        .unwrap()
        .starts_with("method,stiffness_n_per_m,dt_s,speed_m_per_s,outcome"));
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            assert_eq!(f.len(), 12, "{l}");
            Row {
                method: f[0].into(),
                k: f[1].parse().unwrap(),
                dt: f[2].parse().unwrap(),
                speed: f[3].parse().unwrap(),
                outcome: f[4].into(),
                critical: f[10].parse().ok(),
            }
        })
        .collect()
}

fn cell<'a>(r: &'a [Row], method: &str, k: f64, dt: f64, speed: f64) -> &'a Row {
    let close = |a: f64, b: f64| ((a - b) / b).abs() < 1e-9;
    r.iter()
        .find(|c| c.method == method && close(c.k, k) && close(c.dt, dt) && close(c.speed, speed))
        .unwrap_or_else(|| panic!("no cell {method} {k} {dt} {speed}"))
}

#[test]
fn explicit_schemes_fail_above_their_critical_step_and_the_engine_stays_bounded() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("map");
    let o = soft_skin(&[
        "stability",
        "--stiffness",
        "1e4,1e6",
        "--dt",
        "1e-5:1e-2:4",
        "--speed",
        "1,20",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    println!("{}", stdout(&o));
    for f in ["stability.csv", "stability.svg", "stability.png"] {
        let len = std::fs::metadata(out.join(f)).unwrap().len();
        assert!(len > 300, "{f}: {len} bytes");
    }
    let svg = std::fs::read_to_string(out.join("stability.svg")).unwrap();
    for part in [
        "closed-form+rollback",
        "explicit-euler",
        "energy grew",
        "critical step",
    ] {
        assert!(svg.contains(part), "{part}");
    }
    let r = rows(&std::fs::read_to_string(out.join("stability.csv")).unwrap());
    assert_eq!(r.len(), 5 * 2 * 4 * 2);

    // Every fixed-step scheme fails wherever the step is at least twice its critical step.
    let mut above = 0;
    for m in ["explicit-euler", "semi-implicit-euler", "rk4"] {
        for c in r.iter().filter(|c| c.method == m) {
            let crit = c.critical.expect("a fixed-step scheme has a critical step");
            if c.dt >= 2.0 * crit {
                above += 1;
                assert_ne!(c.outcome, "bounded", "{c:?} is above its critical step");
            }
        }
    }
    assert!(above >= 10, "only {above} cells above a critical step");
    // The critical step of explicit Euler, 2ζ/ω, falls as 1/√k.
    let ee = |k: f64| cell(&r, "explicit-euler", k, 1e-5, 1.0).critical.unwrap();
    assert!((ee(1e4) / ee(1e6) - 10.0).abs() < 1e-9);
    // Well below it, explicit Euler is bounded: the failures are the step's, not the scene's.
    assert_eq!(
        cell(&r, "explicit-euler", 1e4, 1e-5, 1.0).outcome,
        "bounded"
    );

    // The engine as shipped is bounded at every point of this map, among them points where
    // every fixed-step scheme blows up: stiff flesh at 1 and 10 ms, slow and fast impacts.
    for c in r.iter().filter(|c| c.method == "closed-form+rollback") {
        assert_eq!(c.outcome, "bounded", "{c:?}");
    }
    for (k, dt, v) in [(1e6, 1e-3, 1.0), (1e6, 1e-2, 20.0), (1e4, 1e-2, 1.0)] {
        for m in [
            "closed-form",
            "explicit-euler",
            "semi-implicit-euler",
            "rk4",
        ] {
            assert_ne!(
                cell(&r, m, k, dt, v).outcome,
                "bounded",
                "{m} at {k} {dt} {v}"
            );
        }
    }
}

/// At 20 m/s onto soft flesh with a 10 ms step, one fixed step carries the block through the
/// ground; the rollback rule's motion bound takes it in smaller steps and the kernel stops it.
#[test]
fn a_fixed_step_tunnels_where_the_rollback_rule_does_not() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("map");
    let o = soft_skin(&[
        "stability",
        "--stiffness",
        "1e2",
        "--dt",
        "1e-2",
        "--speed",
        "20",
        "--method",
        "closed-form,closed-form+rollback",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let r = rows(&std::fs::read_to_string(out.join("stability.csv")).unwrap());
    assert_eq!(
        cell(&r, "closed-form", 1e2, 1e-2, 20.0).outcome,
        "tunnelled"
    );
    assert_eq!(
        cell(&r, "closed-form+rollback", 1e2, 1e-2, 20.0).outcome,
        "bounded"
    );
}

#[test]
fn bad_ranges_and_unwritable_outputs_are_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("map");
    let run = |extra: &[&str], out: &std::path::Path| {
        let mut args = vec!["stability", "--out", out.to_str().unwrap()];
        args.extend_from_slice(extra);
        soft_skin(&args)
    };
    for (args, needle) in [
        (vec!["--dt="], "empty"),
        (vec!["--dt", "1e-3:1e-2:0"], "empty: COUNT is 0"),
        (vec!["--stiffness", "1e7:1e2:6"], "reversed"),
        (vec!["--speed", "20,1"], "reversed"),
        (vec!["--stiffness", "0:1e3:3"], "not positive"),
        (vec!["--speed=-1,2"], "not positive"),
        (vec!["--dt", "1e-3:1e-2"], "MIN:MAX:COUNT"),
        (vec!["--dt", "1"], "above 0.1 s"),
        (vec!["--method", "leapfrog"], "unknown flesh integrator"),
        (vec!["--duration", "0"], "--duration"),
        (vec!["--kernel", "1"], "--kernel"),
        (
            vec!["--panel", "tunnel", "--tunnel-targets", "moon"],
            "'moon' is not a target",
        ),
        (vec!["--panel", "ball"], "unknown map"),
        (vec!["--joint-method", "leapfrog"], "--joint-method"),
        (vec!["--joint-damping", "0:1:3"], "not positive"),
        (vec!["--panel", "tunnel", "--wall", "0"], "not positive"),
        (
            vec!["--panel", "tunnel", "--tunnel-speed", "100,1"],
            "reversed",
        ),
    ] {
        let o = run(&args, &out);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains(needle), "{args:?}: expected {needle:?} in {e}");
        assert!(!out.exists(), "{args:?} left {}", out.display());
    }
    // An output "directory" that is a file, or below one: exit 2, the file untouched.
    std::fs::write(&out, "not a directory").unwrap();
    for o in [run(&[], &out), run(&[], &out.join("sub"))] {
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains("map"), "{}", stderr(&o));
    }
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "not a directory");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn implicit_joint_damping_is_bounded_at_any_step_and_explicit_fails_above_its_bound() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("map");
    let o = soft_skin(&[
        "stability",
        "--panel",
        "joints",
        "--joint-damping",
        "1e-2,1e1,1e3,1e5,1e9",
        "--dt",
        "1e-4,1e-3,1e-2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    println!("{}", stdout(&o));
    assert!(
        !out.join("stability.csv").exists(),
        "the block map was not asked for"
    );
    for f in [
        "stability_joints.csv",
        "stability_joints.svg",
        "stability_joints.png",
    ] {
        let len = std::fs::metadata(out.join(f)).unwrap().len();
        assert!(len > 300, "{f}: {len} bytes");
    }
    let csv = std::fs::read_to_string(out.join("stability_joints.csv")).unwrap();
    let mut lines = csv.lines();
    assert!(lines
        .next()
        .unwrap()
        .starts_with("method,skeleton,damping_over_inertia_per_s,dt_s,outcome"));
    let (mut n, mut blown) = (0, 0);
    for l in lines {
        let f: Vec<&str> = l.split(',').collect();
        assert_eq!(f.len(), 9, "{l}");
        let (method, ratio, dt, outcome) = (f[0], f[2].parse::<f64>().unwrap(), f[3], f[4]);
        let dt: f64 = dt.parse().unwrap();
        n += 1;
        match f[7].parse::<f64>().ok() {
            // Implicit damping: bounded at every ratio and step (RK4 on both skeletons; the
            // semi-implicit Euler's own energy error on the light chain at 1e-2 s aside).
            None if method == "rk4" || f[1] == "pendulum" || ratio >= 1e1 => {
                assert_eq!(outcome, "bounded", "{l}")
            }
            None => {}
            // Explicit: blown up at twice its critical step, bounded at a fifth of it.
            Some(critical) => {
                if dt >= 2.0 * critical {
                    assert_ne!(outcome, "bounded", "{l}");
                    blown += 1;
                } else if dt <= 0.2 * critical && f[1] == "pendulum" {
                    assert_eq!(outcome, "bounded", "{l}");
                }
            }
        }
    }
    assert_eq!(n, 4 * 2 * 5 * 3);
    assert!(blown >= 20, "{blown} explicit cells past their bound");
}

/// The tunnelling panel: a 1 kg ball thrown at 1 mm and 10 mm walls and at the ground, up to
/// 100 m/s and at steps up to 10 ms. With a rigid kernel (the scene default's quarter of each
/// spring, and half) nothing passes: the rollback rule's motion bound shortens the step near
/// the wall and the kernel impulse stops the approach. Without one, soft flesh cannot stop a
/// fast ball: it passes through (counted, and required at 100 m/s, so that the panel shows
/// what the kernel is for).
#[test]
fn a_ball_with_a_kernel_never_passes_through_a_wall_or_the_ground() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("map");
    let o = soft_skin(&[
        "stability",
        "--panel",
        "tunnel",
        "--tunnel-speed",
        "1,10,100",
        "--wall",
        "0.001,0.01",
        "--tunnel-targets",
        "walls,ground",
        "--dt",
        "1e-5,1e-3,1e-2",
        "--kernel",
        "0.5",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    println!("{}", stdout(&o));
    for f in [
        "stability_tunnel.csv",
        "stability_tunnel.svg",
        "stability_tunnel.png",
    ] {
        let len = std::fs::metadata(out.join(f)).unwrap().len();
        assert!(len > 300, "{f}: {len} bytes");
    }
    assert!(!out.join("stability.csv").exists() && !out.join("stability_joints.csv").exists());
    let csv = std::fs::read_to_string(out.join("stability_tunnel.csv")).unwrap();
    let mut lines = csv.lines();
    assert!(lines
        .next()
        .unwrap()
        .starts_with("kernel,target,wall_m,speed_m_s,dt_s,outcome,depth_m"));
    let (mut with_kernel, mut through) = (0, 0);
    for l in lines {
        let f: Vec<&str> = l.split(',').collect();
        assert_eq!(f.len(), 10, "{l}");
        let depth: f64 = f[6].parse().unwrap();
        if f[0] == "0" {
            through += (f[5] == "passed through") as usize;
            if f[3] == "1e2" {
                assert_eq!(f[5], "passed through", "{l}");
            }
        } else {
            assert!(f[0] == "0.25" || f[0] == "0.5", "{l}");
            with_kernel += 1;
            assert_eq!(f[5], "held", "{l}");
            assert!(depth < 0.0, "{l}");
        }
    }
    // 2 kernels × 3 targets × 3 speeds × 3 steps.
    assert_eq!(with_kernel, 54);
    println!("no kernel: {through} of 27 throws pass through");
}

/// `stability --panel tunnel` with `args` in a temporary directory: the CSV's rows, split.
fn tunnel_rows(args: &[&str]) -> Vec<Vec<String>> {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("map");
    let mut all = vec![
        "stability",
        "--panel",
        "tunnel",
        "--out",
        out.to_str().unwrap(),
    ];
    all.extend_from_slice(args);
    let o = soft_skin(&all);
    assert!(o.status.success(), "{}", stderr(&o));
    println!("{}", stdout(&o));
    let csv = std::fs::read_to_string(out.join("stability_tunnel.csv")).unwrap();
    csv.lines()
        .skip(1)
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

/// Body against body: the ball thrown at a coated plate fixed to the world (a body, not an
/// obstacle) at 31.6 and 100 m/s, 1 to 10 ms steps, is held by a kernel at the scene default
/// (0.25) and at 0.5, 1 and 10 mm thick. Before the kernel impulse took a side welded to the
/// world as immovable (it skipped the pair), the 10 mm plate let the ball through at 100 m/s
/// and 10 ms steps with either kernel.
#[test]
fn a_ball_with_a_kernel_never_passes_through_a_fixed_plate() {
    let rows = tunnel_rows(&[
        "--tunnel-speed",
        "31.6,100",
        "--wall",
        "0.001,0.01",
        "--tunnel-targets",
        "plates",
        "--dt",
        "1e-3,3.16e-3,1e-2",
        "--kernel",
        "0.5",
    ]);
    let mut with_kernel = 0;
    for f in &rows {
        assert!(f[1].starts_with("plate "), "{f:?}");
        if f[0] != "0" {
            with_kernel += 1;
            assert_eq!(f[5], "held", "{f:?}");
        }
    }
    // 2 kernels × 2 plates × 2 speeds × 3 steps.
    assert_eq!(with_kernel, 24);
}

/// Body against an equal body: the ball thrown at a second coated ball at rest at 100 m/s and
/// 0.32 ms steps is held by a kernel at the scene default and at 0.5 (the thrown ball ends on
/// the near side of the other's centre) and goes through without one. With a kernel impulse
/// only for a spring crushed to its kernel, it went through at the default kernel.
#[test]
fn a_ball_with_a_kernel_never_passes_through_an_equal_ball() {
    let rows = tunnel_rows(&[
        "--tunnel-speed",
        "100",
        "--tunnel-targets",
        "ball",
        "--dt",
        "3.1622776601683794e-4",
        "--kernel",
        "0.5",
    ]);
    let fates: Vec<(&str, &str)> = rows.iter().map(|f| (&*f[0], &*f[5])).collect();
    assert_eq!(
        fates,
        [("0", "passed through"), ("0.25", "held"), ("0.5", "held")]
    );
}
