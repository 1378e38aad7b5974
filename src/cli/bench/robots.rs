//! `bench robots`: every URDF under a directory loaded, coated and simulated at the defaults,
//! as a new user would (`coat`, then `simulate --urdf --duration 2`), with its figures: the
//! skin's fidelity to the collision geometry, and, for the robots named with `--drop`, a drop
//! onto a ground plane with the flesh on.

use super::*;
use crate::dynamics::spatial::Vec3;
use crate::flesh::coating::{coat, fidelity, Fidelity};
use crate::flesh::SkinResolution;
use crate::model::{load_urdf, LoadOptions, PackagePaths, SelfCollision};
use crate::sim::adaptive::Tolerance;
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
    /// Write each robot's skin at rest (`NAME.obj`, shells in link order) and its coating
    /// report (`NAME.json`, as `coat --json`) into this directory; NAME is the URDF's path
    /// under `--dir`, without `.urdf`, with `__` for `/`.
    #[arg(long, value_name = "DIR")]
    pub mesh_dir: Option<PathBuf>,
    /// URDF file names (e.g. `solo12.urdf`) to drop, floating, from 5 cm onto a ground plane
    /// for `--drop-duration` s with their flesh, at the scene defaults.
    #[arg(long, value_delimiter = ',', value_name = "NAMES")]
    pub drop: Vec<String>,
    #[arg(long, default_value_t = 2.0, value_name = "S")]
    pub drop_duration: f64,
    /// Only the robots named in `--drop`.
    #[arg(long)]
    pub only_drop: bool,
    /// The drops' `energy_band` (the scene key; default 0, as a scene's).
    #[arg(long, default_value_t = 0.0, value_name = "X")]
    pub energy_band: f64,
    /// The drops' `energy_tolerance` (the scene key: the relative energy growth a step may
    /// make; default 1e-6, as a scene's): a sweep of it shows whether the rejected steps are
    /// near the rule's bar or far above it.
    #[arg(long, value_name = "X")]
    pub energy_tolerance: Option<f64>,
    /// The drops' `threads` (the scene key: 1 or 2; the same bits either way).
    #[arg(long, default_value_t = 1, value_name = "N", value_parser = clap::value_parser!(u8).range(1..=2))]
    pub threads: u8,
    /// The drops' `self_collision` (the scene key: `non-adjacent`, the default, `all` or
    /// `none`): with `none` a drop's steps are the ground's alone.
    /// Parsed by `SelfCollision`'s `FromStr`, as `coat --self-collision` is.
    #[arg(long, default_value = "non-adjacent", value_name = "PAIRS")]
    pub self_collision: SelfCollision,
}

/// A drop onto the ground: how it ended.
#[derive(Debug, Default, Serialize)]
pub struct DropRow {
    /// The step error, if it stopped.
    pub error: Option<String>,
    /// Over the run, m above the ground: the lowest centre of a link (its centre of gravity, or
    /// its geometry's centre where the centre of gravity lies outside the geometry, as the
    /// springs' anchor does), and the lowest point of a rigid kernel (every spring at `kernel`
    /// × its rest length). A frame's origin is not used: many lie on the skin (soles) or
    /// outside every geometry (sensors).
    pub lowest_com_m: f64,
    pub lowest_kernel_m: f64,
    /// The link of the lowest centre, when it was lowest.
    pub lowest_com_link: String,
    pub lowest_com_t: f64,
    /// The deepest spring pressed in by the ground, m.
    pub ground_penetration_m: f64,
    pub max_penetration_m: f64,
    /// The farthest any joint went past its URDF limits from 0.1 s on (rad or m; a robot at
    /// `q = 0` may start past them), and which.
    pub past_limit: f64,
    pub past_limit_joint: String,
    /// Accepted steps, steps taken again at a smaller size, and steps accepted at the
    /// smallest size although the energy still grew (the step-size rule's record).
    pub steps: u64,
    pub rollbacks: u64,
    pub forced: u64,
    pub cpu_s: f64,
    /// Simulated time over the CPU time of the run (the build excluded).
    pub realtime_factor: f64,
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
    /// CPU per 1 ms step (all its substeps), µs.
    pub step_us: f64,
    /// The adaptive step's substeps kept per 1 ms step (1: it ran at the nominal step).
    pub substeps_per_step: f64,
    /// The skin against the collision geometry at rest (robot: the unions' outer surfaces), mm.
    pub fidelity_mm: Option<Fidelity>,
    /// For a robot named in `--drop`.
    pub drop: Option<DropRow>,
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

/// Options of [`robot_row`] beyond the file.
#[derive(Clone, Debug, Default)]
pub struct RowOptions {
    pub package_path: Vec<PathBuf>,
    pub duration: f64,
    /// Where to write its skin and report, and the file stem to write them as.
    pub mesh_dir: Option<(PathBuf, String)>,
    /// Drop it for this long (s), with this `energy_band` and `energy_tolerance` (`None`: the
    /// scene default).
    pub drop: Option<f64>,
    pub energy_band: f64,
    pub energy_tolerance: Option<f64>,
    /// The drop's `threads` (0 taken as 1) and `self_collision`.
    pub threads: u8,
    pub self_collision: SelfCollision,
}

/// One robot through load, coat and a run of `duration` s.
pub fn robot_row(urdf: &Path, o: &RowOptions) -> RobotRow {
    let (package_path, duration) = (&o.package_path[..], o.duration);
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
    // The process's CPU: the coating fits links on worker threads.
    let t0 = super::process_cpu_s();
    match coat(&model, None, Default::default()) {
        Ok(c) => {
            row.coating_ms = (super::process_cpu_s() - t0) * 1e3;
            row.samples = c.report.cylinders;
            row.rest_intersections = c.report.rest_intersections;
            row.warnings += c.warnings.len();
            model.flesh = c.flesh;
            row.fidelity_mm = Some(fidelity(&model, SkinResolution::default()).1);
            if let Some((dir, stem)) = &o.mesh_dir {
                let skin = crate::cli::coat::rest_skin(&model, SkinResolution::default());
                let obj = dir.join(format!("{stem}.obj"));
                if let Err(e) =
                    crate::flesh::mesh_io::write_mesh(&obj, &skin.vertices, &skin.triangles)
                {
                    row.coat_error = Some(format!("{}: {e:#}", obj.display()));
                }
                let report = serde_json::to_string(&c.report).unwrap_or_default();
                if let Err(e) = std::fs::write(dir.join(format!("{stem}.json")), report) {
                    row.coat_error = Some(format!("{}: {e}", dir.display()));
                }
            }
        }
        Err(e) => row.coat_error = Some(e.to_string()),
    }
    if let (Some(t), None) = (o.drop, &row.coat_error) {
        row.drop = Some(drop_onto_ground(urdf, o, t));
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
        // `simulate --urdf`'s default.
        adaptive: Some(Tolerance::default()),
    };
    let t0 = thread_cpu_s();
    let r = run_skeleton(&model, &mut state, &inputs, &cfg, |_, _| Ok(()));
    row.step_us = (thread_cpu_s() - t0) / steps.max(1) as f64 * 1e6;
    match r {
        Ok(summary) => row.substeps_per_step = summary.substeps as f64 / steps.max(1) as f64,
        Err(e) => row.simulate_error = Some(e.to_string()),
    }
    row
}

/// The robot, floating, its lowest skin point 5 cm above a ground plane, let fall for `t` s.
fn drop_onto_ground(urdf: &Path, o: &RowOptions, t: f64) -> DropRow {
    use crate::sim::scene::{BodySpec, ObstacleKind, ObstacleSpec, SceneFile};
    use crate::sim::world::World;
    let mut row = DropRow::default();
    let started = thread_cpu_s();
    let spec = |z: f64, ground: bool| SceneFile {
        duration: t,
        bodies: vec![BodySpec {
            floating: true,
            position: [0.0, 0.0, z],
            package_path: o.package_path.clone(),
            self_collision: o.self_collision,
            ..BodySpec::new("robot", urdf)
        }],
        obstacles: if ground {
            vec![ObstacleSpec::new("ground", ObstacleKind::Plane, [0.0; 3])]
        } else {
            Vec::new()
        },
        energy_band: o.energy_band,
        energy_tolerance: o
            .energy_tolerance
            .unwrap_or(SceneFile::default().energy_tolerance),
        threads: o.threads.max(1) as usize,
        ..SceneFile::default()
    };
    // The lowest of the points at `share` × each rest length (1: the skin at rest; the kernel's
    // share: the rigid kernel), of the elements in use (an automatic-resolution pair's other one
    // is not: its lengths are not kept).
    let lowest_at = |w: &World, share: f64| {
        let b = &w.bodies[0];
        let mut low = f64::INFINITY;
        for (ei, e) in b.model.flesh.elements.iter().enumerate() {
            if !b.active()[ei] {
                continue;
            }
            let pose = b.frame_pose(e.frame);
            for i in 0..e.cylinders() {
                low = low.min(pose.transform_point(&e.point(i, share * e.rest[i])).z);
            }
        }
        low
    };
    let lowest_skin = |w: &World| lowest_at(w, 1.0);
    let lowest_kernel = |w: &World| lowest_at(w, w.options.kernel);
    // Each link's centre: its centre of gravity, or, where that lies outside the link's
    // geometry (a placeholder <inertial>, a simplified collision box), the geometry's centre,
    // where its springs start: a point off the body says nothing of where the body is. Found
    // once per link (frame, point in its frame); placed at every step.
    let centres = |w: &World| -> Vec<(usize, Vec3)> {
        let m = &w.bodies[0].model;
        (0..m.frames.len())
            .filter(|&f| m.frames[f].inertia.mass > 0.0)
            .map(|f| {
                let anchor = m
                    .flesh
                    .elements
                    .iter()
                    .find(|e| e.frame == f)
                    .map(|e| e.anchor);
                (f, anchor.unwrap_or(m.frames[f].inertia.com))
            })
            .collect()
    };
    let lowest_com = |w: &World, centres: &[(usize, Vec3)]| {
        let b = &w.bodies[0];
        centres
            .iter()
            .map(|&(f, c)| (b.frame_pose(f).transform_point(&c).z, f))
            .fold((f64::INFINITY, 0), |a, x| if x.0 < a.0 { x } else { a })
    };
    // Placed once at the origin to find its lowest point, then 5 cm above the ground: coated
    // once, the second build taking the first's coated model (the same bits).
    let mut coated = crate::sim::world::CoatCache::new();
    let mut w = match World::new_sharing(&spec(0.0, false), &mut coated).and_then(|w| {
        let z = 0.05 - lowest_skin(&w);
        World::new_sharing(&spec(z, true), &mut coated)
    }) {
        Ok(w) => w,
        Err(e) => {
            row.error = Some(e.to_string());
            return row;
        }
    };
    // No skin is shown: its shape is not followed (the same trajectories; see `skin_shape`).
    w.options.skin_shape = false;
    // The lowest points reached, from the start on.
    let centres = centres(&w);
    let observe = |row: &mut DropRow, w: &World| {
        let (z, f) = lowest_com(w, &centres);
        if z < row.lowest_com_m {
            row.lowest_com_m = z;
            row.lowest_com_link = w.bodies[0].model.frames[f].name.clone();
            row.lowest_com_t = w.t;
        }
        row.lowest_kernel_m = row.lowest_kernel_m.min(lowest_kernel(w));
        let m = &w.bodies[0].model;
        let q = &w.bodies[0].now.state.q;
        for j in m.bodies.iter().filter(|j| j.nv() == 1 && w.t >= 0.1) {
            if j.limits.range().is_none() {
                continue;
            }
            let past = j.limits.past(q[j.idx_q]).abs();
            if past > row.past_limit {
                row.past_limit = past;
                row.past_limit_joint = j.joint.clone();
            }
        }
        for c in &w.contacts {
            row.ground_penetration_m = row.ground_penetration_m.max(c.depth);
        }
    };
    row.lowest_com_m = f64::INFINITY;
    row.lowest_kernel_m = f64::INFINITY;
    observe(&mut row, &w);
    let run_started = thread_cpu_s();
    while w.t < t - 1e-9 {
        if let Err(e) = w.step() {
            row.error = Some(e.to_string());
            break;
        }
        row.steps += 1;
        observe(&mut row, &w);
    }
    row.max_penetration_m = w.stats.max_penetration;
    row.rollbacks = w.stats.rollbacks;
    row.forced = w.stats.forced;
    let now = thread_cpu_s();
    row.cpu_s = now - started;
    row.realtime_factor = w.t / (now - run_started).max(1e-9);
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
            "{:<34} {:>5} {:>4} {:>7} {:>5} {:>9} {:>8} {:>6}  result",
            "urdf", "warn", "dof", "samples", "rest∩", "coat_ms", "step_us", "sub/st"
        );
    }
    if let Some(dir) = &a.mesh_dir {
        std::fs::create_dir_all(dir)
            .map_err(|e| anyhow::anyhow!("cannot create {}: {e}", dir.display()))?;
    }
    let (mut ok, mut n) = (0, 0);
    for f in &files {
        let name = f
            .file_name()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_default();
        if a.only_drop && !a.drop.contains(&name) {
            continue;
        }
        let o = RowOptions {
            package_path: a.package_path.clone(),
            duration: a.duration,
            // Named by the path under --dir (two robots may share a file name).
            mesh_dir: a.mesh_dir.clone().map(|d| {
                let rel = f.strip_prefix(&a.dir).unwrap_or(f).with_extension("");
                let stem = rel.to_string_lossy().replace(['/', '\\'], "__");
                (d, stem)
            }),
            drop: a.drop.contains(&name).then_some(a.drop_duration),
            energy_band: a.energy_band,
            energy_tolerance: a.energy_tolerance,
            threads: a.threads,
            self_collision: a.self_collision,
        };
        let r = robot_row(f, &o);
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
                "{:<34} {:>5} {:>4} {:>7} {:>5} {:>9.1} {:>8.1} {:>6.2}  {}",
                name,
                r.warnings,
                r.dof,
                r.samples,
                r.rest_intersections,
                r.coating_ms,
                r.step_us,
                r.substeps_per_step,
                result.chars().take(100).collect::<String>()
            );
            if let Some(d) = &r.drop {
                println!(
                    "{:<34} drop: lowest centre {:.1} mm, lowest kernel {:.1} mm, ground {:.1} mm in, deepest {:.1} mm, past a limit {:.4} ({}), {} steps ({} rollbacks, {} forced), {:.1} s CPU, real-time factor {:.2}{}",
                    "",
                    d.lowest_com_m * 1e3,
                    d.lowest_kernel_m * 1e3,
                    d.ground_penetration_m * 1e3,
                    d.max_penetration_m * 1e3,
                    d.past_limit,
                    d.past_limit_joint,
                    d.steps,
                    d.rollbacks,
                    d.forced,
                    d.cpu_s,
                    d.realtime_factor,
                    d.error.as_ref().map_or(String::new(), |e| format!(", stopped: {e}"))
                );
            }
        }
    }
    if !a.json {
        println!("{ok} of {n} load, coat and simulate {} s", a.duration);
    }
    Ok(())
}
