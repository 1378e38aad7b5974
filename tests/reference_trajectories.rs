//! Trajectories from `soft_skin simulate` (run as a user would) against trajectories computed by
//! Pinocchio (../shared/refs, and tests/data/talos_freefall.csv for a floating base).
//! RK4 at dt = 1e-4 s must match to ≤ 1e-6 rad and rad/s over 1 s.

mod common;
use common::*;
use serde_json::Value;
use soft_skin::cli::compare_csv;
use std::path::Path;

/// `--q0`, `--v0`, `--torque` arguments of a case in cases.json (Pinocchio layout).
fn pin_case_args(case: &Value) -> (String, String, String) {
    let (mut q, mut v, mut t) = (Vec::new(), Vec::new(), Vec::new());
    for j in case["joints_urdf_order"].as_array().unwrap() {
        let name = j["name"].as_str().unwrap().to_string();
        let iq = j["idx_q"].as_u64().unwrap() as usize;
        let iv = j["idx_v"].as_u64().unwrap() as usize;
        let q0 = &case["q0_pinocchio"];
        let angle = if j["nq"].as_u64() == Some(2) {
            q0[iq + 1].as_f64().unwrap().atan2(q0[iq].as_f64().unwrap())
        } else {
            q0[iq].as_f64().unwrap()
        };
        q.push((name.clone(), angle));
        v.push((name.clone(), case["v0_pinocchio"][iv].as_f64().unwrap()));
        t.push((name, case["tau"][iv].as_f64().unwrap()));
    }
    (assignments(&q), assignments(&v), assignments(&t))
}

fn simulate(
    urdf: &Path,
    extra: &[&str],
    dt: &str,
    integrator: &str,
    out: &Path,
    args: (String, String, String),
) {
    let (q0, v0, tau) = args;
    let urdf = urdf.to_str().unwrap();
    let out_s = out.to_str().unwrap();
    let mut a = vec![
        "simulate",
        "--urdf",
        urdf,
        "--no-joint-damping",
        // Pinocchio's references ignore joint limits.
        "--no-joint-limits",
        // The references are fixed-step runs; so is the comparison.
        "--fixed-step",
        "--dt",
        dt,
        "--integrator",
        integrator,
        "--duration",
        "1",
        "--q0",
        &q0,
        "--v0",
        &v0,
        "--torque",
        &tau,
        "--csv",
        out_s,
    ];
    a.extend_from_slice(extra);
    let o = soft_skin(&a);
    assert!(o.status.success(), "simulate failed: {}", stderr(&o));
}

fn check_case(name: &str) {
    let cases: Value =
        serde_json::from_str(&std::fs::read_to_string(shared("refs/cases.json")).unwrap()).unwrap();
    let case = &cases[name];
    let urdf = shared("refs").join(case["urdf"].as_str().unwrap());
    let reference = shared(&format!("refs/{name}.csv"));
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run.csv");
    simulate(&urdf, &[], "1e-4", "rk4", &out, pin_case_args(case));
    let c = compare_csv(&out, &reference, None).unwrap();
    assert_eq!(c.rows, 1001, "{name}: every reference row matched by time");
    assert!(
        c.q_max <= 1e-6,
        "{name}: q error {:e} at {:?}",
        c.q_max,
        c.q_at
    );
    assert!(
        c.v_max <= 1e-6,
        "{name}: v error {:e} at {:?}",
        c.v_max,
        c.v_at
    );
    // Tight while the fall is not yet chaotic (the refs' README: ~1e-9 up to 0.25 s).
    let early = compare_csv(&out, &reference, Some(0.25)).unwrap();
    assert!(
        early.q_max <= 1e-9 && early.v_max <= 1e-9,
        "{name}: early errors {early:?}"
    );
    // The same at dt = 1e-3 is ~1e4x less accurate (RK4: error ∝ dt⁴) but still close.
    simulate(&urdf, &[], "1e-3", "rk4", &out, pin_case_args(case));
    let coarse = compare_csv(&out, &reference, None).unwrap();
    assert!(
        coarse.q_max > c.q_max && coarse.q_max < 1e-3,
        "{name}: rk4 1e-3 {coarse:?}"
    );
    // Semi-implicit Euler is first order: far worse at the same step.
    simulate(&urdf, &[], "1e-4", "euler", &out, pin_case_args(case));
    let euler = compare_csv(&out, &reference, None).unwrap();
    assert!(euler.q_max > 100.0 * c.q_max, "{name}: euler {euler:?}");
}

#[test]
fn panda_falling_under_gravity_matches_pinocchio() {
    check_case("panda_gravity");
}

#[test]
fn panda_under_half_gravity_torque_matches_pinocchio() {
    check_case("panda_halfgravtorque");
}

#[test]
fn double_pendulum_with_continuous_joints_matches_pinocchio() {
    check_case("dpend_continuous");
}

#[test]
fn floating_talos_in_free_fall_matches_pinocchio() {
    let case: Value = serde_json::from_str(
        &std::fs::read_to_string(repo("tests/data/talos_freefall.json")).unwrap(),
    )
    .unwrap();
    let case = &case["talos_freefall"];
    let named = |k: &str| {
        let m = case[k].as_object().unwrap();
        assignments(
            &m.iter()
                .map(|(n, v)| (n.clone(), v.as_f64().unwrap()))
                .collect::<Vec<_>>(),
        )
    };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("talos.csv");
    let urdf = shared("urdf/talos/talos_reduced.urdf");
    simulate(
        &urdf,
        &["--floating-base", "--output-every", "0.01"],
        "1e-4",
        "rk4",
        &out,
        (named("q0"), named("v0"), String::new()),
    );
    let c = compare_csv(&out, &repo("tests/data/talos_freefall.csv"), None).unwrap();
    assert_eq!(c.rows, 101);
    println!("talos free fall against Pinocchio: {c:?}");
    // About 100× what is measured (q 1.9e-13, v 3.3e-13, energy 2.4e-11 J), so that a
    // regression shows.
    assert!(c.q_max <= 3e-11 && c.v_max <= 3e-11, "{c:?}");
    assert!(c.energy_max <= 2e-9, "{c:?}");
}
