//! `soft_skin chart` on the double pendulum: the CSVs obey what the methods' theory says (the
//! convergence orders of Euler and RK4, the exactness of the closed-form flesh, explicit
//! Euler's critical step 2ζ/ω), the charts are written, and bad sweeps or an unwritable
//! output directory are clear errors that leave nothing behind.

mod common;
use common::*;

/// (method, dt, cost, error) rows of a chart CSV.
fn rows(csv: &str) -> Vec<(String, f64, f64, f64)> {
    csv.lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (
                f[0].to_string(),
                f[1].parse().unwrap(),
                f[2].parse().unwrap(),
                f[3].parse().unwrap(),
            )
        })
        .collect()
}

#[test]
fn the_charts_follow_the_methods_theory() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("charts");
    let o = soft_skin(&[
        "chart",
        "--urdf",
        repo("urdf/double_pendulum.urdf").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--dt",
        "2e-3,1e-3,5e-4",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    println!("{}", stdout(&o));
    for f in [
        "skeleton.csv",
        "skeleton.svg",
        "skeleton.png",
        "flesh.csv",
        "flesh.svg",
        "flesh.png",
        "contact_force.csv",
        "contact_force.svg",
        "contact_force.png",
        "contact_penetration.csv",
        "contact_penetration.svg",
        "contact_penetration.png",
    ] {
        let len = std::fs::metadata(out.join(f)).unwrap().len();
        assert!(len > 300, "{f}: {len} bytes");
    }
    let svg = std::fs::read_to_string(out.join("skeleton.svg")).unwrap();
    assert!(svg.contains("Pareto front") && svg.contains("default"));

    // Skeleton: halving the step divides RK4's error by ~16 and Euler's by ~2.
    let sk = rows(&std::fs::read_to_string(out.join("skeleton.csv")).unwrap());
    let err = |m: &str, dt: f64| {
        sk.iter()
            .find(|r| r.0 == m && (r.1 - dt).abs() < 1e-12)
            .unwrap()
            .3
    };
    for (m, lo, hi) in [("rk4", 10.0, 20.0), ("euler", 1.7, 2.3)] {
        for dt in [2e-3, 1e-3] {
            let r = err(m, dt) / err(m, dt / 2.0);
            assert!(r > lo && r < hi, "{m} at {dt}: ratio {r}");
        }
    }
    // Flesh: the closed form is exact at every step (to rounding); explicit Euler is stable
    // exactly below 2ζ/ω (ζ = 0.5, ω = 886 rad/s here: 1.13 ms); RK4 converges at 4th order.
    let fl = rows(&std::fs::read_to_string(out.join("flesh.csv")).unwrap());
    // The spring's ζ and ω as the table prints them ("ζ = 0.50, ω = 886 rad/s").
    let table = stdout(&o);
    let num_after = |key: &str| -> f64 {
        let rest = &table[table.find(key).unwrap() + key.len()..];
        rest.split(|c: char| !(c.is_ascii_digit() || c == '.'))
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    let (zeta, omega) = (num_after("ζ = "), num_after("ω = "));
    // Explicit Euler's amplification |1 + dt λ|² = 1 − 2ζω dt + ω² dt²: below 1 iff
    // dt < 2ζ/ω.
    let critical = 2.0 * zeta / omega;
    for r in &fl {
        match r.0.as_str() {
            // The closed form is the sweep's reference, so its error here is zero by
            // construction; its exactness is checked against an independent RK4 at tiny steps
            // in src/flesh/spring.rs.
            "explicit Euler" => {
                assert_eq!(
                    r.3.is_infinite(),
                    r.1 > critical,
                    "{r:?} (critical {critical})"
                );
            }
            _ => {}
        }
        assert!(r.2 > 0.0 && r.2 < 1e3, "cost {r:?}");
    }
    let rk = |dt: f64| {
        fl.iter()
            .find(|r| r.0 == "RK4" && (r.1 - dt).abs() < 1e-12)
            .unwrap()
            .3
    };
    let r = rk(1e-3) / rk(5e-4);
    assert!(r > 12.0 && r < 1e3, "RK4 flesh ratio {r}");
    // Contact, every row of the default sweep (one material at every resolution): the error
    // of the peak force falls with the step over the first two halvings at every resolution
    // (the pushes ramp over the step), and by 0.5 ms it is under 1 % of the ~199 N peak at every
    // resolution (converged in resolution from 4×8: measured 5.4, 2.1, 0.14, 0.58 N at 4×8 for
    // 2 … 0.25 ms, 5.4, 2.0, 0.004, 0.45 N at 12×24; before the flesh was a material, 41.3,
    // 20.8, 14.4, 15.6 N at 4×8 and 8×16's peak set by which samples met the ground first).
    let cf = rows(&std::fs::read_to_string(out.join("contact_force.csv")).unwrap());
    let mut resolutions: Vec<&str> = cf.iter().map(|r| r.0.as_str()).collect();
    resolutions.dedup();
    assert_eq!(resolutions, ["4x8", "6x12", "8x16", "12x24"]);
    let dts = [2e-3, 1e-3, 5e-4, 2.5e-4];
    for res in resolutions {
        let e: Vec<f64> = dts
            .iter()
            .map(|&dt| {
                cf.iter()
                    .find(|r| r.0 == res && (r.1 - dt).abs() < 1e-12)
                    .unwrap()
                    .3
            })
            .collect();
        println!("{res}: peak-force error {e:?} N at {dts:?} s");
        assert!(e[1] < e[0] && e[2] < e[1], "{res}: {e:?}");
        assert!(e[2] < 2.0 && e[3] < 2.0, "{res}: {e:?}");
    }
}

/// `soft_skin chart` on the double pendulum into `out`, with `extra` arguments.
fn chart_into(out: &std::path::Path, extra: &[&str]) -> std::process::Output {
    let urdf = repo("urdf/double_pendulum.urdf");
    let mut args = vec![
        "chart",
        "--urdf",
        urdf.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    soft_skin(&args)
}

#[test]
fn bad_sweeps_and_unwritable_outputs_are_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("charts");
    let run = |extra: &[&str]| chart_into(&out, extra);
    for (args, needle) in [
        (vec!["--dt", "0"], "is not a positive step"),
        (vec!["--dt=-1e-3"], "is not a positive step"),
        (vec!["--dt", "3e-3"], "dividing the 0.01 s sampling period"),
        (vec!["--flesh-dt", "inf"], "is not a positive step"),
        (vec!["--dt", ""], "invalid value"),
        (vec!["--duration", "0"], "--duration must be at least"),
        (vec!["--offset", "nan"], "--offset must be finite"),
        (vec!["--resolution", "6by12"], "is not RINGSxSAMPLES"),
        (vec!["--resolution", "1x12"], "is not RINGSxSAMPLES"),
        (
            vec!["--resolution", "6x12,4x8,6x12"],
            "6x12 is listed twice",
        ),
        (vec!["--dt", "1e-3,2e-3,1e-3"], "0.001 s is listed twice"),
        (
            vec!["--contact-dt", "3e-3"],
            "dividing the 0.002 s sampling period",
        ),
    ] {
        let o = run(&args);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains(needle), "{args:?}: expected {needle:?} in {e}");
        assert!(!out.exists(), "{args:?} left {}", out.display());
    }
    // An output "directory" that is a file: exit 2, and the file untouched.
    std::fs::write(&out, "not a directory").unwrap();
    let o = run(&[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("charts"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "not a directory");
}

/// `bench scaling --chart`: the three sweeps (samples, obstacles, bodies) on one chart, SVG and
/// PNG; a chart path that cannot be written fails before the sweep, leaving nothing.
#[test]
fn the_scaling_chart_is_drawn_with_its_exponents() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("scaling.svg");
    let small = [
        "bench",
        "scaling",
        "--max-samples",
        "1000",
        "--max-obstacles",
        "10",
        "--max-bodies",
        "5",
        "--chart",
    ];
    let mut args = small.to_vec();
    args.push(svg.to_str().unwrap());
    let o = soft_skin(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    for k in [
        "exponent_samples=",
        "exponent_obstacles=",
        "exponent_bodies=",
    ] {
        assert!(out.contains(k), "{out}");
    }
    // More skittles, more time: the bodies exponent is positive.
    let e: f64 = out
        .split("exponent_bodies=")
        .nth(1)
        .and_then(|r| r.split_whitespace().next())
        .and_then(|x| x.parse().ok())
        .unwrap();
    assert!(e > 0.5 && e < 1.5, "bodies exponent {e}");
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.contains("bodies (exponent"),
        "{}",
        &text[..200.min(text.len())]
    );
    assert!(std::fs::metadata(svg.with_extension("png")).unwrap().len() > 1000);

    let missing = dir.path().join("no/such/dir/scaling.svg");
    let mut args = small.to_vec();
    args.push(missing.to_str().unwrap());
    let o = soft_skin(&args);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("cannot write in"), "{}", stderr(&o));
    assert!(
        !stdout(&o).contains("scaling samples"),
        "the sweep ran: {}",
        stdout(&o)
    );
}

/// `chart --peers`: the block drop against MuJoCo 3.3.2 (tests/py/peer_drop.py) and Drake 1.51.1
/// (tests/py/peer_drop_drake.py, hydroelastic), their contacts matched to the spring and damper
/// the chart prints, every engine's peak against that spring-damper's closed form. soft_skin at
/// 0.5 ms within 1 % of it; the peers' rows charted as they come (measured: MuJoCo 1.2–3 % off
/// at 2 … 0.25 ms, its reference dynamics not a spring-damper's; Drake 11–15 % low, its box's
/// pressure field falling off towards the edges). A bad peer file: exit 2 naming its line,
/// nothing written.
#[test]
fn the_block_drop_is_charted_against_mujoco_and_drake() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("charts");
    let chart = |extra: &[&str]| {
        let mut args = vec![
            "--dt",
            "1e-2",
            "--flesh-dt",
            "1e-2",
            "--contact-dt",
            "1e-3,5e-4",
            "--resolution",
            "6x12",
        ];
        args.extend_from_slice(extra);
        chart_into(&out, &args)
    };
    let o = chart(&[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let line = stdout(&o)
        .lines()
        .find(|l| l.starts_with("contact spring for peers"))
        .unwrap()
        .to_string();
    let after = |key: &str| -> String {
        let i = line.find(key).unwrap() + key.len();
        line[i..]
            .split_whitespace()
            .next()
            .unwrap()
            .trim_end_matches(')')
            .to_string()
    };
    let (k, c) = (after("--stiffness "), after("--damping "));
    // Both peers' rows in one file (the second's header dropped).
    let args = ["--stiffness", &k, "--damping", &c, "--dt", "1e-3,5e-4"];
    let drake = run_py("peer_drop_drake.py", &args);
    let peer = dir.path().join("peers.csv");
    std::fs::write(
        &peer,
        run_py("peer_drop.py", &args) + drake.split_once('\n').unwrap().1,
    )
    .unwrap();
    let o = chart(&["--peers", peer.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let exact: f64 = {
        let s = stdout(&o);
        let h = s
            .lines()
            .find(|l| l.starts_with("contact against peers"))
            .unwrap();
        let i = h.find("peak ").unwrap() + 5;
        h[i..].split_whitespace().next().unwrap().parse().unwrap()
    };
    let rows = rows(&std::fs::read_to_string(out.join("contact_peers.csv")).unwrap());
    let find = |m: &str, dt: f64| {
        rows.iter()
            .find(|r| r.0.starts_with(m) && (r.1 - dt).abs() < 1e-12)
            .unwrap_or_else(|| panic!("no {m} at {dt}: {rows:?}"))
            .3
    };
    let (ours, mj, dr) = (
        find("soft_skin 6x12", 5e-4),
        find("mujoco", 5e-4),
        find("drake", 5e-4),
    );
    println!(
        "closed form {exact} N: soft_skin off by {ours:.3} N, MuJoCo by {mj:.3} N, Drake by {dr:.3} N"
    );
    assert!(ours < 0.01 * exact, "{ours}");
    assert!(mj.is_finite() && mj < 0.2 * exact, "{mj}");
    assert!(dr.is_finite() && dr < 0.3 * exact, "{dr}");
    assert!(
        std::fs::metadata(out.join("contact_peers.png"))
            .unwrap()
            .len()
            > 1000
    );
    let bad = dir.path().join("bad.csv");
    std::fs::write(
        &bad,
        "engine,dt_s,cpu_s_per_sim_s,peak_force_n\nx,1e-3,zero,1\n",
    )
    .unwrap();
    let fresh = dir.path().join("fresh");
    let o = chart_into(&fresh, &["--peers", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("line 2"), "{}", stderr(&o));
    assert!(!fresh.exists());
}
