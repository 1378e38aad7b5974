//! `simulate --urdf --adaptive`: each step covered by substeps sized by step doubling. On the
//! bundled double pendulum thrown fast (20 and −30 rad/s), 50 ms steps are far too long for a
//! fixed RK4; the adaptive run follows a fixed RK4 at 0.1 ms (the reference) at every row.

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
    let reference = run("1e-4", &[]);
    let fixed = run("0.05", &[]);
    let adaptive = run("0.05", &["--adaptive"]);
    let (e_fixed, e_adaptive) = (worst(&fixed, &reference), worst(&adaptive, &reference));
    println!("double pendulum, 50 ms rows: fixed RK4 off by {e_fixed:.3} rad, adaptive by {e_adaptive:.2e} rad");
    assert!(
        e_fixed > 0.1,
        "the fixed step should be poor here: {e_fixed}"
    );
    assert!(e_adaptive < 1e-4, "{e_adaptive:e}");
    // Deterministic: the same substeps again.
    assert_eq!(adaptive, run("0.05", &["--adaptive"]));
}
