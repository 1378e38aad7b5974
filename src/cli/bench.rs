//! `soft_skin bench dynamics`: ns per ABA, RNEA, CRBA call and per RK4 step, at a fixed random
//! state, timed like Pinocchio's anchor (`../shared/anchors/pin_bench.sh`): thread CPU time,
//! median of repeats, one scratch reused.

use super::bundled;
use super::simulate::load_model;
use super::{thread_cpu_s, CliError};
use crate::dynamics::aba::aba;
use crate::dynamics::crba::crba;
use crate::dynamics::rnea::rnea;
use crate::dynamics::{Inputs, Integrator, Scratch, State, Stepper};
use crate::flesh::coating::CoatingFile;
use crate::model::{JointMotion, Model};
use crate::sim::scene::{BodySpec, ObstacleKind, ObstacleSpec, SceneFile};
use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand};
use nalgebra::DVector;
use rand::{RngExt, SeedableRng};
use std::hint::black_box;
use std::path::{Path, PathBuf};

#[derive(Subcommand, Debug)]
pub enum BenchCommand {
    /// ABA, RNEA, CRBA and RK4-step cost on one robot.
    Dynamics(DynamicsArgs),
    /// Error against reference trajectories (Pinocchio) per integrator and step size.
    Accuracy(super::accuracy::AccuracyArgs),
    /// Flesh: free update per cylinder, skin tessellation and coating time of one robot.
    Flesh(FleshArgs),
    /// The full collision + skeleton step of a scene, and each of its stages.
    Step(StepArgs),
    /// Time per step against the sample count (100 → 100 000) and the obstacle count
    /// (1 → 1 000), with the fitted exponents.
    Scaling(ScalingArgs),
    /// ROS 2 loopback latency: torque command → the first joint state showing it, with the
    /// node at 1 kHz (median, p99), and whether the node held its physics rate.
    Latency(super::latency::LatencyArgs),
    /// What publishing and recording cost: size and build time of one /skin message, of one
    /// set of 100 Hz outputs, and the recording's overhead per physics step.
    Outputs(OutputsArgs),
    /// Level of detail on against off on one scene: CPU per step, the speed-up, and how far
    /// the joint trajectories and contact forces of the two runs differ.
    Lod(LodArgs),
}

#[derive(Args, Debug)]
pub struct LodArgs {
    #[arg(
        long,
        value_name = "FILE",
        default_value = "urdf/panda_demo.scene.toml"
    )]
    pub scene: PathBuf,
    /// Simulated time, s (default: 2 s).
    #[arg(long, default_value_t = 2.0)]
    pub duration: f64,
    /// Runs of each, alternating (the CPU figures are their medians).
    #[arg(long, default_value_t = 3)]
    pub repeats: usize,
}

#[derive(Args, Debug)]
pub struct OutputsArgs {
    #[arg(
        long,
        value_name = "FILE",
        default_value = "urdf/panda_push.scene.toml"
    )]
    pub scene: PathBuf,
    /// Sim time before measuring (to be in contact), s.
    #[arg(long, default_value_t = 0.5)]
    pub warmup: f64,
    /// Physics steps recorded as the node does (outputs every 10 ms, skin every 100 ms).
    #[arg(long, default_value_t = 3000)]
    pub steps: usize,
}

#[derive(Args, Debug)]
pub struct ScalingArgs {
    /// Largest sample count of the sweep (100, 1 000, … up to it).
    #[arg(long, default_value_t = 100_000)]
    pub max_samples: usize,
    /// Largest obstacle count (1, 10, … up to it).
    #[arg(long, default_value_t = 1_000)]
    pub max_obstacles: usize,
    /// Largest body count (1, 2, 5, 10, 20, 50 … up to it): skittles standing on the ground.
    #[arg(long, default_value_t = 50)]
    pub max_bodies: usize,
    /// Write the points as CSV (sweep,count,step_ns,contacts).
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Draw the three sweeps on one chart: this SVG, and a PNG beside it.
    #[arg(long, value_name = "FILE.svg")]
    pub chart: Option<PathBuf>,
}

#[derive(Args, Debug)]
pub struct StepArgs {
    #[arg(long, value_name = "FILE")]
    pub scene: PathBuf,
    /// Steps simulated before timing (to reach contact), s of simulated time.
    #[arg(long, default_value_t = 0.5)]
    pub warmup: f64,
    /// Steps timed.
    #[arg(long, default_value_t = 2000)]
    pub steps: usize,
    /// Also time MuJoCo's mj_step on the same scene (benches/mujoco_step.py, with the same
    /// URDF, torques, obstacles and dt) in this run, and print the ratio.
    #[arg(long)]
    pub mujoco: bool,
    /// The Python with `mujoco` installed (default: target/venv/bin/python, as .ci/run makes
    /// it, else python3).
    #[arg(long, value_name = "EXE")]
    pub python: Option<PathBuf>,
}

#[derive(Args, Debug)]
pub struct FleshArgs {
    #[arg(long, value_name = "FILE")]
    pub urdf: PathBuf,
    #[arg(long, value_name = "DIR")]
    pub package_path: Vec<PathBuf>,
    /// Steps per repeat of the free update.
    #[arg(long, default_value_t = 20_000)]
    pub steps: u64,
    #[arg(long, default_value_t = 5)]
    pub repeats: usize,
}

#[derive(Args, Debug)]
pub struct DynamicsArgs {
    #[arg(long, value_name = "FILE")]
    pub urdf: PathBuf,
    /// Give the root link 6 DOF.
    #[arg(long)]
    pub floating_base: bool,
    #[arg(long, value_name = "DIR")]
    pub package_path: Vec<PathBuf>,
    /// Calls per repeat.
    #[arg(long, default_value_t = 100_000)]
    pub calls: u64,
    /// Repeats; the median is printed.
    #[arg(long, default_value_t = 5)]
    pub repeats: usize,
    /// Time and check at the state of a Pinocchio state file (pin_bench.sh's `<robot>.state.txt`:
    /// q, v, tau, ddq in Pinocchio's joint order) instead of a seeded random state; prints
    /// `check_aba`, the max |ddq - ddq_pinocchio|.
    #[arg(long, value_name = "FILE")]
    pub pin_state: Option<PathBuf>,
}

pub fn run(cmd: BenchCommand) -> Result<(), CliError> {
    match cmd {
        BenchCommand::Dynamics(a) => dynamics(a),
        BenchCommand::Accuracy(a) => super::accuracy::run(a),
        BenchCommand::Flesh(a) => flesh(a),
        BenchCommand::Step(a) => step(a),
        BenchCommand::Scaling(a) => scaling(a),
        BenchCommand::Latency(a) => super::latency::latency(a),
        BenchCommand::Outputs(a) => outputs(a),
        BenchCommand::Lod(a) => lod(a),
    }
}

struct LodRun {
    q: Vec<Vec<f64>>,
    force: Vec<Vec<f64>>,
    cpu: f64,
    stats: crate::sim::world::Stats,
    fine_share: f64,
    /// The skin as the node draws it every 100 ms: CPU s per message, and triangles.
    skin_s: f64,
    skin_triangles: f64,
}

/// One run of `bench lod`: every 10 ms the joint positions (every body's q) and the largest
/// net contact force over those 10 ms (obstacle and flesh contacts, summed per body, N); thread
/// CPU s; the world's counters.
fn lod_run(scene: &std::path::Path, duration: f64, lod: bool) -> Result<LodRun, CliError> {
    use crate::sim::world::World;
    let mut w = World::from_scene(scene)?;
    w.set_level_of_detail(lod);
    let (mut qs, mut fs) = (Vec::new(), Vec::new());
    let n = (duration / 0.01).round() as usize;
    let nb = w.bodies.len();
    let mut cpu = 0.0;
    let (mut fine, mut paired) = (0u64, 0u64);
    let src = crate::ros::outputs::SkinSource::new(&w);
    let mut mesh = crate::flesh::skin::SkinMesh::default();
    let (mut skin_s, mut skin_n, mut tris) = (0.0, 0usize, 0usize);
    for i in 1..=n {
        let mut peak = vec![0.0f64; nb];
        while w.t < i as f64 * 0.01 - 1e-12 {
            let t0 = thread_cpu_s();
            w.step_at_most(i as f64 * 0.01 - w.t)
                .map_err(|e| super::runtime_error(e.into()))?;
            cpu += thread_cpu_s() - t0;
            let mut f = vec![crate::dynamics::spatial::Vec3::zeros(); nb];
            for c in &w.contacts {
                f[c.body] += c.force;
            }
            for c in &w.flesh_contacts {
                f[c.p.0] += c.force;
            }
            for (p, f) in peak.iter_mut().zip(&f) {
                *p = p.max(f.norm());
            }
            // How often a link with two resolutions uses its fine one.
            for b in &w.bodies {
                for (e, on) in b.model.flesh.elements.iter().zip(b.active()) {
                    if let crate::flesh::element::Variant::Fine(_) = e.variant {
                        paired += 1;
                        fine += *on as u64;
                    }
                }
            }
        }
        if i % 10 == 0 {
            let lengths: Vec<&[f64]> = w.bodies.iter().map(|b| &b.state.flesh.length[..]).collect();
            let active: Vec<&[bool]> = w.bodies.iter().map(|b| b.active()).collect();
            let t0 = thread_cpu_s();
            let m = src.markers(w.t, &lengths, &active, Default::default(), &mut mesh);
            skin_s += thread_cpu_s() - t0;
            skin_n += 1;
            tris += m.markers.iter().map(|k| k.points.len() / 3).sum::<usize>();
        }
        qs.push(
            w.bodies
                .iter()
                .flat_map(|b| b.state.q.iter().copied())
                .collect(),
        );
        fs.push(peak);
    }
    Ok(LodRun {
        q: qs,
        force: fs,
        cpu,
        stats: w.stats,
        fine_share: fine as f64 / paired.max(1) as f64,
        skin_s: skin_s / skin_n.max(1) as f64,
        skin_triangles: tris as f64 / skin_n.max(1) as f64,
    })
}

/// `bench lod`: the scene with the level of detail on, then off.
fn lod(a: LodArgs) -> Result<(), CliError> {
    if !(a.duration >= 0.01 && a.duration.is_finite()) {
        return Err(anyhow::anyhow!("--duration must be at least 0.01 s").into());
    }
    if a.repeats == 0 {
        return Err(anyhow::anyhow!("--repeats must be at least 1").into());
    }
    let on = lod_run(&a.scene, a.duration, true)?;
    let off = lod_run(&a.scene, a.duration, false)?;
    let (mut ons, mut offs) = (vec![(on.cpu, on.skin_s)], vec![(off.cpu, off.skin_s)]);
    for _ in 1..a.repeats {
        let r = lod_run(&a.scene, a.duration, true)?;
        ons.push((r.cpu, r.skin_s));
        let r = lod_run(&a.scene, a.duration, false)?;
        offs.push((r.cpu, r.skin_s));
    }
    let median = |v: &[(f64, f64)], k: usize| {
        let mut x: Vec<f64> = v.iter().map(|p| if k == 0 { p.0 } else { p.1 }).collect();
        x.sort_by(f64::total_cmp);
        x[x.len() / 2]
    };
    let (cpu_on, cpu_off) = (median(&ons, 0), median(&offs, 0));
    let (skin_on, skin_off) = (median(&ons, 1), median(&offs, 1));
    let (q_on, f_on, s_on, fine_share) = (&on.q, &on.force, on.stats, on.fine_share);
    let (q_off, f_off, s_off) = (&off.q, &off.force, off.stats);
    let max_diff = |x: &[Vec<f64>], y: &[Vec<f64>]| {
        x.iter()
            .zip(y)
            .flat_map(|(a, b)| a.iter().zip(b).map(|(a, b)| (a - b).abs()))
            .fold(0.0f64, f64::max)
    };
    let peak = f_off
        .iter()
        .flat_map(|v| v.iter().copied())
        .fold(0.0f64, f64::max);
    let asleep = s_on.element_updates_asleep as f64
        / (s_on.element_updates + s_on.element_updates_asleep).max(1) as f64;
    let cylinders_asleep = s_on.cylinder_updates_asleep as f64
        / (s_on.cylinder_updates + s_on.cylinder_updates_asleep).max(1) as f64;
    println!(
        "lod_on_us_per_step={:.2} lod_off_us_per_step={:.2} speedup={:.3} steps_on={} steps_off={} \
         asleep_share={:.3} cylinders_asleep_share={:.3} refinements={} coarsenings={} fine_share={:.3} max_joint_diff={:.3e} \
         max_contact_force_diff_n={:.3e} peak_contact_force_n={:.2} skin_on_ms={:.3} skin_off_ms={:.3} \
         skin_speedup={:.3} skin_triangles_on={:.0} skin_triangles_off={:.0}",
        cpu_on * 1e6 / s_on.steps.max(1) as f64,
        cpu_off * 1e6 / s_off.steps.max(1) as f64,
        cpu_off / cpu_on.max(1e-12),
        s_on.steps,
        s_off.steps,
        asleep,
        cylinders_asleep,
        s_on.refinements,
        s_on.coarsenings,
        fine_share,
        max_diff(q_on, q_off),
        max_diff(f_on, f_off),
        peak,
        skin_on * 1e3,
        skin_off * 1e3,
        skin_off / skin_on.max(1e-12),
        on.skin_triangles,
        off.skin_triangles
    );
    Ok(())
}

/// `bench outputs`: thread CPU time of building and encoding the messages, and of recording
/// them, beside the physics step they ride on.
fn outputs(a: OutputsArgs) -> Result<(), CliError> {
    use crate::ros::msg::to_cdr;
    use crate::ros::outputs::{RecordedOutputs, SkinSource, Snapshot};
    use crate::sim::world::World;
    if a.steps < 100 || !(a.warmup >= 0.0) {
        return Err(anyhow::anyhow!("--steps must be ≥ 100 and --warmup ≥ 0").into());
    }
    let mut world = World::from_scene(&a.scene)?;
    super::warn_all(&world.warnings);
    while world.t < a.warmup - 1e-12 {
        world.step().map_err(|e| super::runtime_error(e.into()))?;
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    // One /skin message: tessellate + MarkerArray, then CDR.
    let src = SkinSource::new(&world);
    let mut mesh = crate::flesh::skin::SkinMesh::default();
    let mut buf = Vec::new();
    let (mut build, mut encode) = (Vec::new(), Vec::new());
    let (mut skin_bytes, mut triangles) = (0, 0);
    for _ in 0..50 {
        let lengths: Vec<&[f64]> = world
            .bodies
            .iter()
            .map(|b| &b.state.flesh.length[..])
            .collect();
        let t0 = thread_cpu_s();
        let m = src.markers(world.t, &lengths, &[], Default::default(), &mut mesh);
        let t1 = thread_cpu_s();
        to_cdr(&m, &mut buf).map_err(|e| anyhow::anyhow!(e))?;
        let t2 = thread_cpu_s();
        build.push((t1 - t0) * 1e6);
        encode.push((t2 - t1) * 1e6);
        skin_bytes = buf.len();
        triangles = m.markers.iter().map(|k| k.points.len() / 3).sum::<usize>();
    }
    // The 100 Hz outputs (clock, joint states, tf, contacts, wrenches): built and encoded.
    let mut snap_us = Vec::new();
    let mut snap_bytes = 0;
    for _ in 0..200 {
        let t0 = thread_cpu_s();
        let s = Snapshot::of(&world);
        let mut n = 0;
        for_each_cdr(&s, &mut buf, &mut |b| n += b.len())?;
        snap_us.push((thread_cpu_s() - t0) * 1e6);
        snap_bytes = n;
    }
    // Recording as the node does: the physics thread writes the outputs every 10th step;
    // the skin thread writes the skin every 100th (timed apart here, on one thread).
    let dir = tempfile::tempdir().map_err(anyhow::Error::from)?;
    let path = dir.path().join("bench.mcap");
    use crate::ros::record::Sink;
    let mut rec = crate::ros::record::Recorder::create(&path).map_err(anyhow::Error::from)?;
    let outs = RecordedOutputs::with_skin_every(&mut rec, 0).map_err(anyhow::Error::from)?;
    let skin_ch = outs.skin_channel();
    let (mut step_us, mut out_us, mut skin_us) = (Vec::with_capacity(a.steps), 0.0, 0.0);
    let t_start = world.t;
    let p_start = process_cpu_s();
    for k in 0..a.steps {
        let t0 = thread_cpu_s();
        world.step().map_err(|e| super::runtime_error(e.into()))?;
        let t1 = thread_cpu_s();
        step_us.push((t1 - t0) * 1e6);
        if k % 10 == 0 {
            outs.write(&mut rec, &world).map_err(anyhow::Error::from)?;
            out_us += (thread_cpu_s() - t1) * 1e6;
        }
        if k % 100 == 0 {
            let t2 = thread_cpu_s();
            let lengths: Vec<&[f64]> = world
                .bodies
                .iter()
                .map(|b| &b.state.flesh.length[..])
                .collect();
            let m = src.markers(world.t, &lengths, &[], Default::default(), &mut mesh);
            rec.write(
                skin_ch,
                crate::ros::msg::Time::from_secs(world.t).nanos(),
                &m,
            )
            .map_err(anyhow::Error::from)?;
            skin_us += (thread_cpu_s() - t2) * 1e6;
        }
    }
    let t0 = thread_cpu_s();
    rec.finish().map_err(anyhow::Error::from)?;
    out_us += (thread_cpu_s() - t0) * 1e6;
    // Everything but the steps, every thread (zstd compresses on worker threads).
    let all_rec_us = (process_cpu_s() - p_start) * 1e6 - step_us.iter().sum::<f64>();
    let file_bytes = std::fs::metadata(&path).map_err(anyhow::Error::from)?.len();
    let sim = world.t - t_start;
    let step_med = median(&mut step_us);
    let step_mean = step_us.iter().sum::<f64>() / step_us.len() as f64;
    let n = a.steps as f64;
    println!(
        "skin_msg_bytes={skin_bytes} skin_triangles={triangles} skin_build_us={:.0} \
         skin_cdr_us={:.0} outputs_msg_bytes={snap_bytes} outputs_build_and_cdr_us={:.1} \
         step_us_median={step_med:.1} step_us_mean={step_mean:.1} \
         recording_outputs_us_per_step={:.2} ({:.1}% of a step, physics thread) \
         recording_skin_us_per_step={:.2} (skin thread; {:.0} us per skin message) \
         recording_all_threads_us_per_step={:.2} ({:.1}% of a step) mcap_bytes_per_sim_s={:.0}",
        median(&mut build),
        median(&mut encode),
        median(&mut snap_us),
        out_us / n,
        100.0 * out_us / n / step_mean,
        skin_us / n,
        skin_us / (n / 100.0).ceil(),
        all_rec_us / n,
        100.0 * all_rec_us / n / step_mean,
        file_bytes as f64 / sim.max(1e-9),
    );
    Ok(())
}

/// Each of a snapshot's messages as CDR, one after the other in `buf`.
fn for_each_cdr(
    s: &crate::ros::outputs::Snapshot,
    buf: &mut Vec<u8>,
    f: &mut dyn FnMut(&[u8]),
) -> Result<(), CliError> {
    use crate::ros::msg::to_cdr;
    let e = |e: String| anyhow::anyhow!(e);
    to_cdr(&s.clock, buf).map_err(e)?;
    f(buf);
    to_cdr(&s.joint_states, buf).map_err(e)?;
    f(buf);
    to_cdr(&s.tf, buf).map_err(e)?;
    f(buf);
    to_cdr(&s.contacts, buf).map_err(e)?;
    f(buf);
    to_cdr(&s.wrenches, buf).map_err(e)?;
    f(buf);
    Ok(())
}

/// Thread CPU time, s (what the Pinocchio anchor measures: descheduled time left out).
/// CPU time of the whole process, every thread, s.
fn process_cpu_s() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes into the timespec we own.
    unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

/// Median ns per call of `f` over `repeats` runs of `calls` calls (after calls/10 warm-up).
pub fn time_ns(calls: u64, repeats: usize, mut f: impl FnMut()) -> f64 {
    for _ in 0..calls / 10 {
        f();
    }
    let mut t: Vec<f64> = (0..repeats.max(1))
        .map(|_| {
            let t0 = thread_cpu_s();
            for _ in 0..calls {
                f();
            }
            (thread_cpu_s() - t0) * 1e9 / calls as f64
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}

/// A seeded state: joints uniform in their limits (±π where unlimited), base at
/// (0.1, -0.2, 0.5) with a random rotation, v and tau uniform in (-1, 1).
pub fn random_state(model: &Model, seed: u64) -> (State, Inputs) {
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut state = State::new(model);
    for b in &model.bodies {
        match b.motion {
            JointMotion::Free => {
                let mut quat = [0.0f64; 4];
                for x in &mut quat {
                    *x = rng.random_range(-1.0..1.0);
                }
                let n = quat.iter().map(|x| x * x).sum::<f64>().sqrt();
                let q = [
                    0.1,
                    -0.2,
                    0.5,
                    quat[0] / n,
                    quat[1] / n,
                    quat[2] / n,
                    quat[3] / n,
                ];
                for (k, x) in q.iter().enumerate() {
                    state.q[b.idx_q + k] = *x;
                }
            }
            _ => {
                let lo = if b.limits.lower.is_finite() {
                    b.limits.lower
                } else {
                    -std::f64::consts::PI
                };
                let hi = if b.limits.upper.is_finite() {
                    b.limits.upper
                } else {
                    std::f64::consts::PI
                };
                state.q[b.idx_q] = if hi > lo {
                    rng.random_range(lo..hi)
                } else {
                    lo
                };
            }
        }
    }
    let mut inputs = Inputs::new(model);
    for k in 0..model.nv {
        state.v[k] = rng.random_range(-1.0..1.0);
        inputs.tau[k] = rng.random_range(-1.0..1.0);
    }
    (state, inputs)
}

/// Read a Pinocchio state file into our layout. Returns state, inputs and Pinocchio's ddq.
pub fn read_pin_state(model: &Model, path: &Path) -> Result<(State, Inputs, DVector<f64>)> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let lines: Vec<Vec<f64>> = text
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            l.split_whitespace()
                .map(|x| x.parse::<f64>())
                .collect::<Result<Vec<_>, _>>()
        })
        .collect::<Result<_, _>>()
        .with_context(|| format!("{}: not a list of numbers", path.display()))?;
    if lines.len() != 4 || lines[0].len() != model.nq || lines[1].len() != model.nv {
        bail!(
            "{}: expected 4 lines (q: {} values, v, tau, ddq: {} values each)",
            path.display(),
            model.nq,
            model.nv
        );
    }
    let mut state = State::new(model);
    let mut inputs = Inputs::new(model);
    let mut ddq = DVector::zeros(model.nv);
    let (mut pq, mut pv) = (0, 0);
    for &b in &model.pinocchio_order {
        let body = &model.bodies[b];
        for k in 0..body.nq() {
            state.q[body.idx_q + k] = lines[0][pq + k];
        }
        for k in 0..body.nv() {
            state.v[body.idx_v + k] = lines[1][pv + k];
            inputs.tau[body.idx_v + k] = lines[2][pv + k];
            ddq[body.idx_v + k] = lines[3][pv + k];
        }
        pq += body.nq();
        pv += body.nv();
    }
    Ok((state, inputs, ddq))
}

fn dynamics(a: DynamicsArgs) -> Result<(), CliError> {
    if a.calls == 0 || a.repeats == 0 {
        return Err(anyhow::anyhow!("--calls and --repeats must be ≥ 1").into());
    }
    let model = load_model(&a.urdf, false, a.floating_base, &a.package_path)?;
    // Pinocchio's benchmark model has no joint damping; compare like with like.
    let mut model = model;
    model.joint_damping = false;
    let (state, inputs, pin_ddq) = match &a.pin_state {
        Some(p) => {
            let (s, i, d) = read_pin_state(&model, p)?;
            (s, i, Some(d))
        }
        None => {
            let (s, i) = random_state(&model, 0x5eed);
            (s, i, None)
        }
    };
    let mut s = Scratch::new(&model);
    let aba_ns = time_ns(a.calls, a.repeats, || {
        aba(&model, black_box(&state), black_box(&inputs), &mut s);
        black_box(&s.qdd);
    });
    aba(&model, &state, &inputs, &mut s);
    let qdd = s.qdd.clone();
    let rnea_ns = time_ns(a.calls, a.repeats, || {
        rnea(
            &model,
            black_box(&state.q),
            black_box(&state.v),
            black_box(&qdd),
            &[],
            &mut s,
        );
        black_box(&s.tau);
    });
    let crba_ns = time_ns(a.calls, a.repeats, || {
        crba(&model, black_box(&state.q), &mut s);
        black_box(&s.mass_matrix);
    });
    let mut stepper = Stepper::new(&model, Integrator::Rk4);
    let mut st = state.clone();
    let step_calls = (a.calls / 4).max(1);
    let step_rk4_ns = time_ns(step_calls, a.repeats, || {
        // Restart from the same state so every step costs the same.
        st.q.copy_from(&state.q);
        st.v.copy_from(&state.v);
        stepper.step(&model, &mut st, black_box(&inputs), 1e-4);
        black_box(&st.q);
    });
    let mut line = format!(
        "robot={} nq={} nv={} aba_ns={aba_ns:.1} rnea_ns={rnea_ns:.1} crba_ns={crba_ns:.1} step_rk4_ns={step_rk4_ns:.1}",
        model.name, model.nq, model.nv
    );
    if let Some(d) = pin_ddq {
        let err = (&qdd - d).amax();
        line.push_str(&format!(" check_aba={err:.1e}"));
    }
    println!("{line}");
    Ok(())
}

fn flesh(a: FleshArgs) -> Result<(), CliError> {
    use crate::flesh::coating::coat;
    use crate::flesh::{FreeUpdate, SkinMesh, SkinResolution, Tessellator};
    if a.steps == 0 || a.repeats == 0 {
        return Err(anyhow::anyhow!("--steps and --repeats must be ≥ 1").into());
    }
    let mut model = load_model(&a.urdf, false, false, &a.package_path)?;
    // Coating: median of a few runs (it is a one-off cost, timed on the wall clock).
    let mut coat_ms = Vec::new();
    let mut coated = None;
    for _ in 0..a.repeats {
        let t0 = std::time::Instant::now();
        let c = coat(&model, None)?;
        coat_ms.push(t0.elapsed().as_secs_f64() * 1e3);
        coated = Some(c);
    }
    coat_ms.sort_by(f64::total_cmp);
    model.flesh = coated.unwrap().flesh;
    let flesh = &model.flesh;
    let n = flesh.cylinders.max(1) as f64;
    let mut state = flesh.rest_state();
    for (i, l) in state.length.iter_mut().enumerate() {
        *l *= 1.0 + 0.01 * (i as f64).sin();
    }
    let mut update = FreeUpdate::new(flesh);
    let free = time_ns(a.steps, a.repeats, || {
        update.advance(flesh, &mut state, &[], black_box(1e-3));
        black_box(&state.length);
    }) / n;
    let force: Vec<f64> = (0..flesh.cylinders)
        .map(|i| 0.1 * (i as f64).cos())
        .collect();
    let forced = time_ns(a.steps, a.repeats, || {
        update.advance(flesh, &mut state, black_box(&force), black_box(1e-3));
        black_box(&state.length);
    }) / n;
    let mut mesh = SkinMesh::default();
    let mut tess = Tessellator::default();
    let res = SkinResolution::default();
    let skin_ns = time_ns((a.steps / 100).max(10), a.repeats, || {
        mesh.clear();
        tess.tessellate_flesh(flesh, &state.length, res, &mut mesh);
        black_box(&mesh.vertices);
    });
    println!(
        "robot={} elements={} cylinders={} free_update_ns_per_cylinder={free:.2} \
         forced_update_ns_per_cylinder={forced:.2} skin_tessellation_us={:.1} skin_triangles={} \
         coating_ms={:.2}",
        model.name,
        flesh.elements.len(),
        flesh.cylinders,
        skin_ns / 1e3,
        mesh.triangles.len(),
        coat_ms[coat_ms.len() / 2]
    );
    Ok(())
}

/// Median thread-CPU ns of a whole step (with the adaptive rule's save and check) and of each
/// stage, over `a.steps` steps each, after a warm-up in simulated time.
fn step(a: StepArgs) -> Result<(), CliError> {
    use crate::sim::world::World;
    if a.steps == 0 || !(a.warmup >= 0.0) {
        return Err(anyhow::anyhow!("--steps must be ≥ 1 and --warmup ≥ 0").into());
    }
    let mut world = World::from_scene(&a.scene)?;
    super::warn_all(&world.warnings);
    while world.t < a.warmup - 1e-12 {
        world.step().map_err(|e| super::runtime_error(e.into()))?;
    }
    let mut whole = Vec::with_capacity(a.steps);
    let mut contacts = 0usize;
    let start = world.stats;
    for _ in 0..a.steps {
        let t0 = thread_cpu_s();
        world.step().map_err(|e| super::runtime_error(e.into()))?;
        whole.push((thread_cpu_s() - t0) * 1e9);
        contacts += world.contacts.len() + world.flesh_contacts.len();
    }
    let rollbacks = world.stats.rollbacks - start.rollbacks;
    // The stages, from the pipeline's own timers over as many further steps (the whole step
    // above is timed with them off).
    use crate::sim::world::{Stage, Timers};
    world.time_stages(true);
    let n = Stage::ALL.len();
    let mut stages: Vec<Vec<f64>> = vec![Vec::with_capacity(a.steps); n + 1];
    let mut last = Timers::default();
    for _ in 0..a.steps {
        world.step().map_err(|e| super::runtime_error(e.into()))?;
        let now = *world.timers().expect("timers on");
        for k in 0..n {
            stages[k].push((now.ns[k] - last.ns[k]) as f64);
        }
        // Response + ABA, as this bench has always reported it: kernel impulses, the response
        // and the integrator.
        let sum = |t: &Timers| {
            [Stage::KernelImpulses, Stage::Respond, Stage::Integrate]
                .map(|s| t.ns(s))
                .iter()
                .sum::<u64>()
        };
        stages[n].push((sum(&now) - sum(&last)) as f64);
        last = now;
    }
    world.time_stages(false);
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let m: Vec<f64> = stages.iter_mut().map(median).collect();
    let samples: usize = world.bodies.iter().map(|b| b.model.flesh.cylinders).sum();
    let step_ns = median(&mut whole);
    let per_stage: Vec<String> = Stage::ALL
        .iter()
        .map(|s| format!("{}_ns={:.0}", s.name(), m[*s as usize]))
        .collect();
    println!(
        "step_ns={:.0} samples={samples} contacts={:.1} rollbacks={rollbacks} {} \
         response_and_aba_ns={:.0}",
        step_ns,
        contacts as f64 / a.steps as f64,
        per_stage.join(" "),
        m[n]
    );
    if a.mujoco {
        let mj = mujoco_step_ns(&a)?;
        println!(
            "mujoco_step_ns={mj:.0} ratio_soft_skin_over_mujoco={:.2}",
            step_ns / mj
        );
    }
    Ok(())
}

/// Runs benches/mujoco_step.py on the scene and returns its median mj_step time, ns.
fn mujoco_step_ns(a: &StepArgs) -> Result<f64, CliError> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let python = a.python.clone().unwrap_or_else(|| {
        let venv = root.join("target/venv/bin/python");
        if venv.is_file() {
            venv
        } else {
            PathBuf::from("python3")
        }
    });
    let script = root.join("benches/mujoco_step.py");
    let out = std::process::Command::new(&python)
        .arg(&script)
        .arg(&a.scene)
        .args([
            "--warmup",
            &a.warmup.to_string(),
            "--steps",
            &a.steps.to_string(),
        ])
        .output()
        .map_err(|e| {
            super::runtime_error(anyhow::anyhow!(
                "--mujoco: cannot run {}: {e} (pip install mujoco==3.3.2 into target/venv, as \
                 .ci/run does, or pass --python)",
                python.display()
            ))
        })?;
    let text = String::from_utf8_lossy(&out.stdout);
    if !out.status.success() {
        return Err(super::runtime_error(anyhow::anyhow!(
            "--mujoco: {} failed: {}",
            script.display(),
            String::from_utf8_lossy(&out.stderr).trim()
        )));
    }
    print!("{text}");
    text.split_whitespace()
        .find_map(|w| w.strip_prefix("mj_step_ns=")?.parse::<f64>().ok())
        .ok_or_else(|| super::runtime_error(anyhow::anyhow!("--mujoco: no mj_step_ns in: {text}")))
}

/// The median cost of a step of `scene` after 0.4 s settling, and the mean contact count.
fn scene_step_cost(scene: &SceneFile, steps: usize) -> Result<(f64, f64)> {
    use crate::sim::world::World;
    let mut world = World::new(scene)?;
    // Settle into contact first.
    while world.t < 0.4 {
        world.step()?;
    }
    let mut times = Vec::with_capacity(steps);
    let mut contacts = 0usize;
    for _ in 0..steps {
        let t0 = thread_cpu_s();
        world.step()?;
        times.push((thread_cpu_s() - t0) * 1e9);
        contacts += world.contacts.len() + world.flesh_contacts.len();
    }
    times.sort_by(f64::total_cmp);
    Ok((times[times.len() / 2], contacts as f64 / steps as f64))
}

/// Least-squares slope of log(y) against log(x).
pub fn loglog_slope(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let (lx, ly): (Vec<f64>, Vec<f64>) = points.iter().map(|(x, y)| (x.ln(), y.ln())).unzip();
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let sxy: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = lx.iter().map(|x| (x - mx) * (x - mx)).sum();
    sxy / sxx
}

fn scaling(a: ScalingArgs) -> Result<(), CliError> {
    if a.max_samples < 100 || a.max_obstacles < 1 || a.max_bodies < 1 {
        return Err(anyhow::anyhow!(
            "--max-samples must be ≥ 100, --max-obstacles and --max-bodies ≥ 1"
        )
        .into());
    }
    // Where the chart goes must take files before the sweep runs.
    if let Some(p) = &a.chart {
        let d = p
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        tempfile::NamedTempFile::new_in(d)
            .with_context(|| format!("--chart {}: cannot write in {}", p.display(), d.display()))?;
    }
    // The bundled 2 kg block, floating, settled for 0.4 s on the ground: it rests on a patch.
    let ground = ObstacleSpec::new("ground", ObstacleKind::Plane, [0.0; 3]);
    let block = |coating: CoatingFile, extra: Vec<ObstacleSpec>| SceneFile {
        adaptive: false,
        bodies: vec![BodySpec {
            floating: true,
            coating_settings: Some(coating),
            position: [0.0, 0.0, 0.05],
            ..bundled::body("block", bundled::BLOCK)
        }],
        obstacles: [vec![ground.clone()], extra].concat(),
        ..SceneFile::default()
    };
    // A grid coordinate as the scene files of this sweep wrote it (3 decimals).
    let mm = |x: f64| format!("{x:.3}").parse::<f64>().unwrap_or(x);
    let mut rows = Vec::new();
    let mut series: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    let mut sweep = |name: &str, counts: Vec<usize>, make: &dyn Fn(usize) -> SceneFile| {
        let mut pts = Vec::new();
        for n in counts {
            let scene = make(n);
            let steps = (2_000_000 / n.max(1)).clamp(20, 400);
            let (ns, contacts) = scene_step_cost(&scene, steps)
                .map_err(|e| super::runtime_error(e.context(format!("{name} = {n}"))))?;
            println!("scaling {name}={n} step_ns={ns:.0} contacts={contacts:.1}");
            rows.push(format!("{name},{n},{ns:.0},{contacts:.1}"));
            pts.push((n as f64, ns));
        }
        let slope = loglog_slope(&pts);
        println!("exponent_{name}={slope:.2}");
        series.push((format!("{name} (exponent {slope:.2})"), pts));
        Ok::<(), CliError>(())
    };
    let mut counts = Vec::new();
    let mut n = 100;
    while n <= a.max_samples {
        counts.push(n);
        n *= 10;
    }
    // rings × samples = n, about square.
    sweep("samples", counts, &|n| {
        let rings = ((n as f64).sqrt() * 0.8).round().max(2.0) as usize;
        let per = n / rings;
        let mut coating = CoatingFile::default();
        coating.defaults.rings = Some(rings);
        coating.defaults.samples = Some(per);
        block(coating, Vec::new())
    })?;
    let mut counts = Vec::new();
    let mut n = 1;
    while n <= a.max_obstacles {
        counts.push(n);
        n *= 10;
    }
    // Spheres on a 0.3 m grid around the block (the first under its edge, in contact).
    sweep("obstacles", counts, &|n| {
        let side = (n as f64).sqrt().ceil() as usize;
        let extra = (0..n)
            .map(|k| {
                let (i, j) = ((k % side) as f64, (k / side) as f64);
                let at = [mm(0.09 + 0.3 * i), mm(0.3 * j), 0.0];
                ObstacleSpec {
                    radius: Some(0.03),
                    ..ObstacleSpec::new(&format!("s{k}"), ObstacleKind::Sphere, at)
                }
            })
            .collect();
        block(CoatingFile::default(), extra)
    })?;
    // Skittles (the paper's, four elements each) standing on the ground, 0.3 m apart.
    let counts: Vec<usize> = [1, 2, 5, 10, 20, 50, 100, 200, 500]
        .into_iter()
        .filter(|&n| n <= a.max_bodies)
        .collect();
    sweep("bodies", counts, &|n| {
        let side = (n as f64).sqrt().ceil() as usize;
        SceneFile {
            adaptive: false,
            obstacles: vec![ground.clone()],
            bodies: (0..n)
                .map(|k| {
                    let (i, j) = ((k % side) as f64, (k / side) as f64);
                    BodySpec {
                        floating: true,
                        position: [mm(0.3 * i), mm(0.3 * j), 0.0],
                        ..bundled::body(&format!("s{k}"), bundled::SKITTLE)
                    }
                })
                .collect(),
            ..SceneFile::default()
        }
    })?;
    drop(sweep);
    if let Some(p) = &a.chart {
        let chart = super::plot::Chart {
            title: "time per step against scene size (fitted log-log exponents)".into(),
            x_label: "samples / obstacles / bodies".into(),
            y_label: "ns per step (median)".into(),
            series: series
                .into_iter()
                .map(|(name, points)| super::plot::Series {
                    name,
                    points,
                    failed: Vec::new(),
                })
                .collect(),
            front: Vec::new(),
            default: None,
        };
        let dir = p
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let name = |ext: &str| {
            p.with_extension(ext)
                .file_name()
                .map(|f| f.to_string_lossy().into_owned())
                .unwrap_or_default()
        };
        let svg = super::plot::svg(&chart).map_err(|e| anyhow::anyhow!(e))?;
        let png = super::plot::png(&chart, dir)?;
        super::plot::write_all(dir, &[(name("svg"), svg)], vec![(name("png"), png)])?;
        println!(
            "wrote {} and {}",
            p.display(),
            p.with_extension("png").display()
        );
    }
    if let Some(p) = &a.csv {
        let mut text = String::from("sweep,count,step_ns,contacts\n");
        for r in &rows {
            text += r;
            text.push('\n');
        }
        std::fs::write(p, text)
            .with_context(|| format!("cannot write {}", p.display()))
            .map_err(super::runtime_error)?;
    }
    Ok(())
}
