//! `simulate --urdf`'s default adaptive step: each step covered by substeps sized by RK4's
//! embedded error estimate. On the bundled double pendulum thrown fast (20 and −30 rad/s),
//! 50 ms steps are far too long for a fixed RK4; the adaptive run follows a fixed RK4 at 0.1 ms
//! (the reference) at every row, and a run at rest or slow motion takes `--dt` whole.

mod common;
use common::*;

fn run(dt: &str, extra: &[&str]) -> Vec<Vec<f64>> {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("dp.csv");
    let mut args = vec![
        "simulate",
        "--urdf",
        "urdf/double_pendulum.urdf",
        "--v0",
        "joint1=20,joint2=-30",
        "--no-joint-damping",
        "--duration",
        "2",
        "--dt",
        dt,
        "--output-every",
        "0.05",
        "--csv",
        csv.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let repo_dir = repo("");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_soft_skin"))
        .args(&args)
        .current_dir(&repo_dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let t = soft_skin::cli::csv::Table::read(&csv).unwrap();
    let cols = [t.column("q_joint1").unwrap(), t.column("q_joint2").unwrap()];
    t.rows
        .iter()
        .map(|r| cols.iter().map(|&c| r[c]).collect())
        .collect()
}

fn worst(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .flat_map(|(x, y)| x.iter().zip(y).map(|(p, q)| (p - q).abs()))
        .fold(0.0, f64::max)
}

#[test]
fn the_adaptive_step_follows_a_fine_reference_where_a_fixed_step_cannot() {
    let reference = run("1e-4", &["--fixed-step"]);
    let fixed = run("0.05", &["--fixed-step"]);
    let e_fixed = worst(&fixed, &reference);
    assert!(
        e_fixed > 0.1,
        "the fixed step should be poor here: {e_fixed}"
    );
    // The error follows the tolerance down (the motion is chaotic: a local error grows).
    let mut last = f64::INFINITY;
    for (tol, bound) in [("1e-3", 0.05), ("1e-4", 5e-3), ("1e-6", 1e-4)] {
        let adaptive = run("0.05", &["--tolerance", tol]);
        let e = worst(&adaptive, &reference);
        println!("double pendulum, 50 ms rows: fixed RK4 off by {e_fixed:.3} rad, adaptive at tolerance {tol} by {e:.2e} rad");
        assert!(e < bound && e < last, "tolerance {tol}: {e:e}");
        last = e;
    }
    // Deterministic: the same substeps again, and the default tolerance is 1e-3.
    assert_eq!(run("0.05", &[]), run("0.05", &["--tolerance", "1e-3"]));
    assert_eq!(run("0.05", &[]), run("0.05", &[]));
}

/// `simulate --urdf URDF` 1 s at the defaults with `extra`, into `csv`: the substeps kept and
/// retried that its summary line gives.
fn simulate_for_a_second(
    urdf: &std::path::Path,
    csv: &std::path::Path,
    extra: &[&str],
) -> (u64, u64) {
    let (urdf, csv) = (urdf.to_str().unwrap(), csv.to_str().unwrap());
    let mut args = vec!["simulate", "--urdf", urdf, "--duration", "1", "--csv", csv];
    args.extend_from_slice(extra);
    let o = soft_skin(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    substeps(&stdout(&o))
}

/// The summary line's `adaptive: N substeps (R retried)`.
fn substeps(out: &str) -> (u64, u64) {
    let s = out.split("adaptive: ").nth(1).expect(out);
    let n: u64 = s.split(' ').next().unwrap().parse().unwrap();
    let r: u64 = s
        .split('(')
        .nth(1)
        .unwrap()
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    (n, r)
}

/// Slow motion takes `--dt` whole: the bundled 7-DOF arm swinging down from its own weight
/// (damping and limits as the URDF has them) needs no substep at 1 ms, so the default costs
/// one estimate per step and nothing more.
#[test]
fn slow_motion_runs_at_the_nominal_step() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("arm.csv");
    let (n, r) = simulate_for_a_second(&repo("urdf/arm7.urdf"), &csv, &["--q0", "joint2=0.3"]);
    println!("arm7 1 s at 1 ms: {n} substeps, {r} retried");
    assert_eq!((n, r), (1000, 0));
}

/// A joint held on its limit by gravity is stopped after every substep (an impulse, not part
/// of the estimate): the step stays nominal and the joint stays on its limit. Step doubling,
/// which saw the stop, was driven down to dt/4096 there.
#[test]
fn a_joint_resting_on_its_limit_does_not_shrink_the_step() {
    let dir = tempfile::tempdir().unwrap();
    let urdf = limited_pendulum(dir.path());
    let csv = dir.path().join("stop.csv");
    // Released at 1.2 rad, it swings down onto its lower stop at 0.5 and gravity keeps it there.
    let (n, r) = simulate_for_a_second(&urdf, &csv, &["--q0", "pivot=1.2"]);
    let t = soft_skin::cli::csv::Table::read(&csv).unwrap();
    let c = t.column("q_pivot").unwrap();
    let last = t.rows.last().unwrap()[c];
    println!("held on its limit: {n} substeps, {r} retried; q ends at {last}");
    assert!(n <= 1100, "{n} substeps for 1000 steps");
    assert!((last - 0.5).abs() < 1e-6, "{last}");
}

/// RK4's embedded estimate shrinks as h⁴ (Euler's as h²), as its order says: one step of the
/// thrown double pendulum at h and h/2.
#[test]
fn the_error_estimate_has_the_order_it_claims() {
    use soft_skin::dynamics::{Inputs, Integrator, State, Stepper};
    use soft_skin::model::{load_urdf, LoadOptions};
    let mut model = load_urdf(&repo("urdf/double_pendulum.urdf"), &LoadOptions::default())
        .unwrap()
        .model;
    model.joint_damping = false;
    let inputs = Inputs::new(&model);
    for (integrator, order) in [(Integrator::Rk4, 4), (Integrator::SemiImplicitEuler, 2)] {
        let estimate = |h: f64| {
            let mut s = Stepper::new(&model, integrator);
            s.estimate_error = true;
            let mut state = State::new(&model);
            state.q[0] = 0.7;
            state.v.copy_from_slice(&[3.0, -5.0]);
            s.step(&model, &mut state, &inputs, h);
            s.error_q.norm() + s.error_v.norm()
        };
        let ratio = estimate(2e-3) / estimate(1e-3);
        let expected = f64::from(1u32 << order);
        println!("{integrator:?}: estimate(2h)/estimate(h) = {ratio:.2} (2^{order} = {expected})");
        assert!((ratio / expected - 1.0).abs() < 0.25, "{ratio}");
    }
}

/// The derivative at a step's end is reused as the next step's first (it is the same point):
/// bit for bit what evaluating it again gives, on a floating arm thrown in gravity.
#[test]
fn reusing_the_last_derivative_changes_nothing() {
    use soft_skin::dynamics::{Inputs, Integrator, State, Stepper};
    use soft_skin::model::{load_urdf, BaseMode, LoadOptions};
    let opts = LoadOptions {
        base: BaseMode::Floating,
        ..Default::default()
    };
    let model = load_urdf(&repo("urdf/arm7.urdf"), &opts).unwrap().model;
    let inputs = Inputs::new(&model);
    let start = {
        let mut s = State::new(&model);
        for (k, v) in s.v.iter_mut().enumerate() {
            *v = 0.3 * (k as f64 + 1.0).sin();
        }
        s
    };
    let (mut a, mut b) = (start.clone(), start.clone());
    let mut kept = Stepper::new(&model, Integrator::Rk4);
    kept.estimate_error = true;
    for _ in 0..300 {
        kept.step(&model, &mut a, &inputs, 1e-3);
        let mut fresh = Stepper::new(&model, Integrator::Rk4);
        fresh.estimate_error = true;
        fresh.step(&model, &mut b, &inputs, 1e-3);
        assert_eq!(kept.error_v, fresh.error_v);
    }
    assert_eq!((a.q.clone(), a.v.clone()), (b.q.clone(), b.v.clone()));
    assert!(a.v != start.v);
}

/// A tolerance that is not a positive number, or one given with `--fixed-step`, is refused
/// (exit 2, the flag named) before anything is written.
#[test]
fn a_bad_tolerance_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("x.csv");
    let urdf = repo("urdf/pendulum.urdf");
    for bad in [
        &["--tolerance", "0"][..],
        &["--tolerance", "-1e-3"],
        &["--tolerance", "nan"],
        &["--tolerance", "inf"],
        &["--tolerance", "1e-3", "--fixed-step"],
    ] {
        let mut args = vec![
            "simulate",
            "--urdf",
            urdf.to_str().unwrap(),
            "--csv",
            csv.to_str().unwrap(),
        ];
        args.extend_from_slice(bad);
        let o = soft_skin(&args);
        assert_eq!(o.status.code(), Some(2), "{bad:?}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("--tolerance"),
            "{bad:?}: {}",
            stderr(&o)
        );
        assert!(!csv.exists(), "{bad:?} wrote {}", csv.display());
    }
}
