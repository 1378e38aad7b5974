//! Every robot of example-robot-data 6.0.0 (PyPI, pinned in tests/py/requirements.txt; 69
//! URDFs with their meshes) loaded, coated and simulated for 2 s at the defaults through
//! `soft_skin bench robots`, as a new user would. `ur3.urdf` (no links) is the one refusal
//! allowed. The robots that still fail a point are listed below, each with why: the test fails
//! when one of them starts to pass too (remove it from its list) as when any other fails.

mod common;
use common::*;

/// Diverge within 2 s with joint limits on (issue 14, open): `human` (ball joints as three
/// revolute ones through massless links: fast near gimbal lock, runs with --dt 1e-4),
/// `icub` (a zero-inertia head on three neck joints: a joint stop's impulse throws the
/// ill-conditioned neck; runs with --no-joint-limits).
const DIVERGING: &[&str] = &["human.urdf", "icub.urdf"];

fn share() -> std::path::PathBuf {
    let py = python();
    let out = std::process::Command::new(&py)
        .args([
            "-c",
            "import sysconfig; print(sysconfig.get_paths()['purelib'])",
        ])
        .output()
        .unwrap();
    let site = String::from_utf8_lossy(&out.stdout).trim().to_string();
    let share = std::path::Path::new(&site).join("cmeel.prefix/share");
    assert!(
        share.join("example-robot-data/robots").is_dir(),
        "example-robot-data is not in the test venv: {}",
        share.display()
    );
    share
}

#[test]
fn every_robot_loads_coats_and_runs_two_seconds() {
    let share = share();
    let robots = share.join("example-robot-data/robots");
    let o = soft_skin(&[
        "bench",
        "robots",
        "--dir",
        robots.to_str().unwrap(),
        "--package-path",
        share.to_str().unwrap(),
        "--duration",
        "2",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rows: Vec<serde_json::Value> = stdout(&o)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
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
    println!(
        "example-robot-data 6.0.0: {passed} of 69 load, coat without rest intersections and run 2 s"
    );
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}
