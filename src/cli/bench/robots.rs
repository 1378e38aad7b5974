//! `bench robots`: every URDF under a directory loaded, coated and simulated at the defaults,
//! as a new user would (`coat`, then `simulate --urdf --duration 2`), with its figures.

use super::*;
use crate::flesh::coating::coat;
use crate::model::{load_urdf, LoadOptions, PackagePaths};
use crate::sim::{run as run_skeleton, RunConfig};
use serde::Serialize;

#[derive(Args, Debug)]
pub struct RobotsArgs {
    /// Searched recursively for `*.urdf` (e.g. example-robot-data's `robots/`).
    #[arg(long, value_name = "DIR")]
    pub dir: PathBuf,
    /// Directories searched for package:// URIs (e.g. the `share/` above `example-robot-data`).
    #[arg(long, value_name = "DIR")]
    pub package_path: Vec<PathBuf>,
    /// Simulated time of each robot, s (RK4 at 1 ms, joint limits on, fixed base unless the
    /// URDF floats).
    #[arg(long, default_value_t = 2.0)]
    pub duration: f64,
    /// Print one JSON object per robot instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// One robot's row.
#[derive(Debug, Default, Serialize)]
pub struct RobotRow {
    pub urdf: String,
    /// `None` when it loaded; else the error.
    pub load_error: Option<String>,
    pub warnings: usize,
    pub dof: usize,
    pub coat_error: Option<String>,
    pub samples: usize,
    pub rest_intersections: usize,
    pub coating_ms: f64,
    /// Empty when it ran the whole duration; else the error (a divergence's time).
    pub simulate_error: Option<String>,
    pub step_us: f64,
}

fn urdfs(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut paths: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
    paths.sort();
    for p in paths {
        if p.is_dir() {
            urdfs(&p, out);
        } else if p.extension().is_some_and(|e| e == "urdf") {
            out.push(p);
        }
    }
}

/// One robot through load, coat and a run of `duration` s.
pub fn robot_row(urdf: &Path, package_path: &[PathBuf], duration: f64) -> RobotRow {
    let mut row = RobotRow {
        urdf: urdf.display().to_string(),
        ..Default::default()
    };
    let opts = LoadOptions {
        package_paths: PackagePaths::new(package_path),
        ..Default::default()
    };
    let loaded = match load_urdf(urdf, &opts) {
        Ok(l) => l,
        Err(e) => {
            row.load_error = Some(e.to_string());
            return row;
        }
    };
    let mut model = loaded.model;
    row.warnings = loaded.warnings.len();
    row.dof = model.nv;
    let t0 = thread_cpu_s();
    match coat(&model, None, Default::default()) {
        Ok(c) => {
            row.coating_ms = (thread_cpu_s() - t0) * 1e3;
            row.samples = c.report.cylinders;
            row.rest_intersections = c.report.rest_intersections;
            row.warnings += c.warnings.len();
            model.flesh = c.flesh;
        }
        Err(e) => row.coat_error = Some(e.to_string()),
    }
    let mut state = State::new(&model);
    let inputs = Inputs::new(&model);
    let steps = (duration / 1e-3).round() as u64;
    let cfg = RunConfig {
        integrator: Integrator::Rk4,
        dt: 1e-3,
        steps,
        // Checked for divergence at every row: every 10 ms.
        output_every: 10,
        gravity_compensation: false,
        joint_limits: true,
        adaptive: None,
    };
    let t0 = thread_cpu_s();
    let r = run_skeleton(&model, &mut state, &inputs, &cfg, |_, _| Ok(()));
    row.step_us = (thread_cpu_s() - t0) / steps.max(1) as f64 * 1e6;
    if let Err(e) = r {
        row.simulate_error = Some(e.to_string());
    }
    row
}

pub fn robots(a: RobotsArgs) -> Result<(), CliError> {
    let mut files = Vec::new();
    urdfs(&a.dir, &mut files);
    if files.is_empty() {
        return Err(anyhow::anyhow!("no *.urdf under {}", a.dir.display()).into());
    }
    if !(a.duration >= 0.0 && a.duration.is_finite()) {
        return Err(anyhow::anyhow!("--duration must be ≥ 0 s, got {}", a.duration).into());
    }
    if !a.json {
        println!(
            "{:<34} {:>5} {:>4} {:>7} {:>5} {:>9} {:>8}  result",
            "urdf", "warn", "dof", "samples", "rest∩", "coat_ms", "step_us"
        );
    }
    let (mut ok, mut n) = (0, 0);
    for f in &files {
        let r = robot_row(f, &a.package_path, a.duration);
        n += 1;
        let result = match (&r.load_error, &r.coat_error, &r.simulate_error) {
            (Some(e), _, _) => format!("refused: {e}"),
            (None, Some(e), _) => format!("coating failed: {e}"),
            (None, None, Some(e)) => format!("simulation: {e}"),
            _ => {
                ok += 1;
                "ok".to_string()
            }
        };
        if a.json {
            println!("{}", serde_json::to_string(&r)?);
        } else {
            let name = f
                .file_name()
                .map(|s| s.to_string_lossy())
                .unwrap_or_default();
            println!(
                "{:<34} {:>5} {:>4} {:>7} {:>5} {:>9.1} {:>8.1}  {}",
                name,
                r.warnings,
                r.dof,
                r.samples,
                r.rest_intersections,
                r.coating_ms,
                r.step_us,
                result.chars().take(100).collect::<String>()
            );
        }
    }
    if !a.json {
        println!("{ok} of {n} load, coat and simulate {} s", a.duration);
    }
    Ok(())
}
