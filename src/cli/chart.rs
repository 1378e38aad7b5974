//! `soft_skin chart`: speed against accuracy, for the user's own robot or scene. Sweeps the
//! knobs that trade one for the other and writes, per sweep, a CSV and an SVG chart (error
//! against cost, log–log, the Pareto front and the default settings marked), plus a table:
//! - skeleton: integrator × step → joint-angle error against a converged reference (RK4 at a
//!   step 8× below the smallest swept), against CPU seconds per simulated second;
//! - flesh: the closed-form cylinders against explicit Euler, semi-implicit Euler and RK4 on the
//!   same spring → length error against the exact solution, against ns per spring and step;
//! - contact: step × skin resolution on a canonical contact (the bundled 2 kg block dropped
//!   4 cm onto the ground, 0.3 s) → error of the net ground force and of the largest
//!   penetration (peak) against a run at 0.125 ms and 16×32, against CPU seconds per simulated second.

use super::plot;
use super::CliError;
use crate::dynamics::{Integrator, State};
use crate::flesh::spring::{explicit_step, FleshIntegrator, Propagator, SpringParams};
use crate::sim::{self, RunConfig};
use anyhow::{anyhow, Context};
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct ChartArgs {
    /// A scene: its first body, initial pose and torques.
    #[arg(long, value_name = "FILE", required_unless_present = "urdf")]
    pub scene: Option<PathBuf>,
    /// Or one fixed-base robot, coated with the default coating.
    #[arg(long, value_name = "FILE", conflicts_with = "scene")]
    pub urdf: Option<PathBuf>,
    /// Where the CSV and SVG files go (made if missing).
    #[arg(long, value_name = "DIR", default_value = "chart")]
    pub out: PathBuf,
    /// Skeleton step sizes, s (each must divide the 10 ms sampling period).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "1e-2,5e-3,2e-3,1e-3,5e-4,2.5e-4"
    )]
    pub dt: Vec<f64>,
    /// Simulated time of each skeleton run, s.
    #[arg(long, default_value_t = 1.0)]
    pub duration: f64,
    /// Added to every 1-DOF joint's initial position (rad or m), so that a robot resting in
    /// equilibrium moves.
    #[arg(long, default_value_t = 0.3)]
    pub offset: f64,
    /// Contact sweep: step sizes, s (each must divide 2 ms), for the bundled 2 kg block dropped
    /// 4 cm onto the ground.
    #[arg(long, value_delimiter = ',', default_value = "2e-3,1e-3,5e-4,2.5e-4")]
    pub contact_dt: Vec<f64>,
    /// Contact sweep: skin resolutions, rings×samples.
    #[arg(long, value_delimiter = ',', default_value = "4x8,6x12,8x16,12x24")]
    pub resolution: Vec<String>,
    /// Also chart the contact sweep's block drop against a peer engine's: its CSV
    /// (`engine,dt_s,cpu_s_per_sim_s,peak_force_n`, as `tests/py/peer_drop.py` prints for
    /// MuJoCo and `tests/py/peer_drop_drake.py` for Drake, given the spring and damper this
    /// command prints), every engine's peak against the
    /// closed form of that spring-damper (`contact_peers.csv`, `.svg`, `.png`).
    #[arg(long, value_name = "CSV")]
    pub peers: Option<PathBuf>,
    /// Flesh step sizes, s (each must divide the 10 ms sampling period).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "1e-2,5e-3,2e-3,1e-3,5e-4,2e-4,1e-4"
    )]
    pub flesh_dt: Vec<f64>,
}

/// Sampling period of every error measurement: the runs are compared at its multiples.
const SAMPLE: f64 = 0.01;
/// The contact sweep's sampling period (its runs are short and fast).
const CONTACT_SAMPLE: f64 = 0.002;
/// The contact reference: this step, this resolution.
const CONTACT_REF_DT: f64 = 1.25e-4;
const CONTACT_REF_RES: (usize, usize) = (16, 32);
/// The contact sweep's flesh, one material at every resolution (so that resolution is a
/// discretisation, `docs/flesh.md` "The flesh is a material"): the bundled block's default flesh
/// as a modulus, its total stiffness at the default 6 × 36 over `Σ A cos²`, N/m³.
const CONTACT_MODULUS: f64 = 7.25e5;

/// A sweep's values: positive, finite, each dividing the sampling period, none twice. (A
/// sweep is a set of points, charted in order of step: the order given does not matter.)
fn check_steps(name: &str, v: &[f64], period: f64) -> Result<(), CliError> {
    if v.is_empty() {
        return Err(anyhow!("--{name}: no step sizes given").into());
    }
    for (i, &dt) in v.iter().enumerate() {
        if v[..i].contains(&dt) {
            return Err(anyhow!("--{name}: {dt} s is listed twice").into());
        }
        let n = period / dt;
        if !(dt > 0.0 && dt.is_finite()) || (n - n.round()).abs() > 1e-9 {
            return Err(anyhow!(
                "--{name}: {dt} s is not a positive step dividing the {period} s sampling period"
            )
            .into());
        }
    }
    Ok(())
}

/// `RxS` → (rings, samples), each at least 2 and 3, at most 64 and 128, none twice.
fn parse_resolution(v: &[String]) -> Result<Vec<(usize, usize)>, CliError> {
    if v.is_empty() {
        return Err(anyhow!("--resolution: none given").into());
    }
    let parsed = v
        .iter()
        .map(|r| {
            let bad = || anyhow!("--resolution: '{r}' is not RINGSxSAMPLES (2…64 x 3…128)");
            let (a, b) = r.split_once('x').ok_or_else(bad)?;
            let (a, b): (usize, usize) = (
                a.trim().parse().map_err(|_| bad())?,
                b.trim().parse().map_err(|_| bad())?,
            );
            if !(2..=64).contains(&a) || !(3..=128).contains(&b) {
                return Err(bad().into());
            }
            Ok((a, b))
        })
        .collect::<Result<Vec<_>, CliError>>()?;
    for (i, r) in parsed.iter().enumerate() {
        if parsed[..i].contains(r) {
            return Err(anyhow!("--resolution: {}x{} is listed twice", r.0, r.1).into());
        }
    }
    Ok(parsed)
}

/// The block drop's scene at one step and resolution.
fn contact_scene(dt: f64, (rings, samples): (usize, usize)) -> crate::sim::scene::SceneFile {
    use crate::sim::scene::{BodySpec, ObstacleKind, ObstacleSpec, SceneFile};
    let mut coating = crate::flesh::coating::CoatingFile::default();
    coating.defaults.rings = Some(rings);
    coating.defaults.samples = Some(samples);
    coating.defaults.stiffness_per_area = Some(CONTACT_MODULUS);
    SceneFile {
        dt,
        adaptive: false,
        duration: 0.3,
        bodies: vec![BodySpec {
            floating: true,
            coating_settings: Some(coating),
            position: [0.0, 0.0, 0.09],
            ..super::bundled::body("block", super::bundled::BLOCK)
        }],
        obstacles: vec![ObstacleSpec::new("ground", ObstacleKind::Plane, [0.0; 3])],
        ..SceneFile::default()
    }
}

/// One block drop: the largest net ground force in each 2 ms, the largest penetration of its
/// face, CPU s per simulated s, and its flesh's springs (the first element's).
struct DropRun {
    force: Vec<f64>,
    depth: f64,
    cost: f64,
    spring: SpringParams,
}

/// The block drop at one step and resolution.
fn contact_run(dt: f64, resolution: (usize, usize)) -> Result<DropRun, CliError> {
    let mut w = crate::sim::world::World::new(&contact_scene(dt, resolution))?;
    let spring = w.bodies[0].model.flesh.elements[0].spring;
    let per = (CONTACT_SAMPLE / dt).round() as usize;
    let n = (w.duration / CONTACT_SAMPLE).round() as usize;
    let mut force = Vec::with_capacity(n);
    // How deep the block's bottom face went below the ground (its flesh lies on its faces, the
    // face 5 cm below its origin): the drop's own depth. (The run's `max_penetration`, the
    // deepest spring's overlap along its slanted axis, measures the end rings' slant too.)
    let mut depth: f64 = 0.0;
    let t0 = cpu_s();
    for _ in 0..n {
        // The largest net force over the sample's steps (an impact's peak lasts a few ms).
        let mut f = f64::NEG_INFINITY;
        for _ in 0..per {
            if w.step().is_err() {
                return Ok(DropRun {
                    force: vec![f64::INFINITY; n],
                    depth: f64::INFINITY,
                    cost: f64::INFINITY,
                    spring,
                });
            }
            f = f.max(w.contacts.iter().map(|c| c.force.z).sum::<f64>());
            depth = depth.max(0.05 - w.bodies[0].now.state.q[2]);
        }
        force.push(f);
    }
    let cpu = cpu_s() - t0;
    Ok(DropRun {
        force,
        depth,
        cost: cpu / w.duration,
        spring,
    })
}

/// The contact sweep: per (step, resolution), the error of the peak net ground force (N) and
/// of the largest penetration (m) against the reference run.
fn contact(a: &ChartArgs, res: &[(usize, usize)]) -> Result<ContactSweep, CliError> {
    // The peak of the impact, not the force's history: a bounce a little early or late would
    // make a pointwise difference measure the timing, not the force.
    let peak = |f: &[f64]| f.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let reference = contact_run(CONTACT_REF_DT, CONTACT_REF_RES)?;
    let (peak_ref, p_ref) = (peak(&reference.force), reference.depth);
    let mut peaks = Vec::new();
    let bar = indicatif::ProgressBar::new((res.len() * a.contact_dt.len()) as u64);
    let (mut forces, mut depths) = (Vec::new(), Vec::new());
    for &r in res {
        let method: &'static str = Box::leak(format!("{}x{}", r.0, r.1).into_boxed_str());
        for &dt in &a.contact_dt {
            let DropRun {
                force: f,
                depth: p,
                cost,
                ..
            } = contact_run(dt, r)?;
            let rms = (peak(&f) - peak_ref).abs();
            peaks.push((method, dt, cost, peak(&f)));
            let bad = |e: f64| {
                if e.is_finite() {
                    e.max(1e-300)
                } else {
                    f64::INFINITY
                }
            };
            forces.push(Point {
                method,
                dt,
                cost,
                error: bad(rms),
            });
            depths.push(Point {
                method,
                dt,
                cost,
                error: bad((p - p_ref).abs()),
            });
            bar.inc(1);
        }
    }
    bar.finish_and_clear();
    Ok((forces, depths, peak_ref, p_ref, peaks, reference.spring))
}

/// One contact run's (resolution, step, cost, peak ground force).
type Peak = (&'static str, f64, f64, f64);

/// The contact sweep: its peak-force and penetration points, the reference's peak and
/// penetration, every run's peak, and the reference's flesh springs.
type ContactSweep = (Vec<Point>, Vec<Point>, f64, f64, Vec<Peak>, SpringParams);

/// The spring and damper the contact sweep's flesh (springs `s`) makes of the block's face
/// (N/m, N·s/m): the modulus times the face, and its normal damping `2ζ K A / ω` (each
/// cylinder's `c / k`).
fn contact_spring(s: &SpringParams) -> (f64, f64) {
    let k = CONTACT_MODULUS * super::chart_peers::FACE;
    (k, 2.0 * s.damping_ratio() * k / s.natural_frequency())
}

/// Indices of the points no other point beats on both cost and error (finite errors only).
pub fn pareto(points: &[Point]) -> Vec<usize> {
    let ok: Vec<usize> = (0..points.len())
        .filter(|&i| points[i].error.is_finite())
        .collect();
    let mut front: Vec<usize> = ok
        .iter()
        .copied()
        .filter(|&i| {
            !ok.iter().any(|&j| {
                j != i
                    && points[j].cost <= points[i].cost
                    && points[j].error <= points[i].error
                    && (points[j].cost < points[i].cost || points[j].error < points[i].error)
            })
        })
        .collect();
    front.sort_by(|&a, &b| points[a].cost.total_cmp(&points[b].cost));
    front
}

use super::plot::Point;
use super::thread_cpu_s as cpu_s;

/// Joint positions every SAMPLE s of one skeleton run, and its CPU time.
fn skeleton_run(
    body: &crate::sim::world::Robot,
    integrator: Integrator,
    dt: f64,
    a: &ChartArgs,
) -> (Vec<Vec<f64>>, f64) {
    let duration = a.duration;
    let mut state: State = body.now.state.clone();
    state.t = 0.0;
    for j in &body.model.bodies {
        if j.nv() == 1 {
            state.q[j.idx_q] += a.offset;
        }
    }
    let mut inputs = body.now.inputs.clone();
    inputs.tau.copy_from(&body.torque);
    let steps = (duration / dt).round() as u64;
    let cfg = RunConfig {
        integrator,
        dt,
        steps,
        output_every: (SAMPLE / dt).round() as u64,
        gravity_compensation: body.gravity_compensation(),
        // An integrator comparison from an offset pose (fingers past their limits).
        joint_limits: false,
        adaptive: None,
    };
    let mut rows = Vec::new();
    let t0 = cpu_s();
    let r = sim::run(&body.model, &mut state, &inputs, &cfg, |s, _| {
        rows.push(s.q.iter().copied().collect());
        Ok(())
    });
    let cpu = cpu_s() - t0;
    if r.is_err() {
        // Diverged: what was written stands; the error is infinite.
        rows.push(vec![f64::INFINITY; body.now.state.q.len()]);
    }
    (rows, cpu)
}

fn max_diff(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    if a.len() != b.len() {
        return f64::INFINITY;
    }
    let mut e: f64 = 0.0;
    for (x, y) in a.iter().zip(b) {
        for (p, q) in x.iter().zip(y) {
            let d = (p - q).abs();
            if !d.is_finite() {
                return f64::INFINITY;
            }
            e = e.max(d);
        }
    }
    e
}

/// The skeleton sweep, and the reference's own error estimate (it against RK4 at half its step).
fn skeleton(a: &ChartArgs, body: &crate::sim::world::Robot) -> (Vec<Point>, f64) {
    let smallest = a.dt.iter().copied().fold(f64::INFINITY, f64::min);
    let (reference, _) = skeleton_run(body, Integrator::Rk4, smallest / 8.0, a);
    let (finer, _) = skeleton_run(body, Integrator::Rk4, smallest / 16.0, a);
    let ref_error = max_diff(&reference, &finer);
    let bar = indicatif::ProgressBar::new(2 * a.dt.len() as u64);
    let mut points = Vec::new();
    for integrator in [Integrator::SemiImplicitEuler, Integrator::Rk4] {
        for &dt in &a.dt {
            let (rows, cpu) = skeleton_run(body, integrator, dt, a);
            points.push(Point {
                method: integrator.name(),
                dt,
                cost: cpu / a.duration,
                error: max_diff(&rows, &reference),
            });
            bar.inc(1);
        }
    }
    bar.finish_and_clear();
    (points, ref_error)
}

/// The spring methods compared, as the chart labels them.
fn label(m: FleshIntegrator) -> &'static str {
    match m {
        FleshIntegrator::ClosedForm => "closed form",
        FleshIntegrator::ExplicitEuler => "explicit Euler",
        FleshIntegrator::SemiImplicitEuler => "semi-implicit Euler",
        FleshIntegrator::Rk4 => "RK4",
    }
}

/// Advance `x`, `v` (many springs, the same parameters) by `steps` steps of `dt`.
fn spring_steps(
    m: FleshIntegrator,
    p: &SpringParams,
    dt: f64,
    steps: usize,
    x: &mut [f64],
    v: &mut [f64],
) {
    if m == FleshIntegrator::ClosedForm {
        let prop = Propagator::new(p, dt);
        for _ in 0..steps {
            for (x, v) in x.iter_mut().zip(v.iter_mut()) {
                (*x, *v) = prop.apply(*x, *v, 0.0);
            }
        }
        return;
    }
    let (k, c) = (p.stiffness / p.mass, p.damping / p.mass);
    for _ in 0..steps {
        for (x, v) in x.iter_mut().zip(v.iter_mut()) {
            (*x, *v) = explicit_step(m, k, c, 0.0, dt, *x, *v);
        }
    }
}

/// The flesh sweep on spring `p`: from a deflection of 1 mm at rest, 0.1 s; the error is the
/// largest |x − x_exact| at the samples (x_exact from the closed form over the whole time).
fn flesh(a: &ChartArgs, p: &SpringParams) -> Vec<Point> {
    const X0: f64 = 1e-3;
    const T: f64 = 0.1;
    let samples = (T / SAMPLE).round() as usize;
    let exact: Vec<f64> = (1..=samples)
        .map(|i| Propagator::new(p, i as f64 * SAMPLE).apply(X0, 0.0, 0.0).0)
        .collect();
    let methods = FleshIntegrator::ALL;
    let bar = indicatif::ProgressBar::new((methods.len() * a.flesh_dt.len()) as u64);
    let mut points = Vec::new();
    for m in methods {
        for &dt in &a.flesh_dt {
            let per = (SAMPLE / dt).round() as usize;
            let (mut x, mut v) = ([X0], [0.0]);
            let mut error: f64 = 0.0;
            for e in &exact {
                spring_steps(m, p, dt, per, &mut x, &mut v);
                // A damped spring never exceeds its first deflection: beyond 10× it, the
                // method has blown up (the error is then only a measure of how fast).
                error = if x[0].abs() > 10.0 * X0 || !x[0].is_finite() {
                    f64::INFINITY
                } else {
                    error.max((x[0] - e).abs())
                };
            }
            // Cost: 1 024 springs × 20 blocks of 100 steps, restarted from 1 mm at each block
            // (a spring left to decay for long passes through subnormal numbers, ~20× slower,
            // which would time the CPU's slow path, not the method); median of 5 repeats.
            let (n, blocks, steps) = (1024, 20, 100);
            let (mut xs, mut vs) = (vec![X0; n], vec![0.0; n]);
            spring_steps(m, p, dt, steps, &mut xs, &mut vs);
            let mut times: Vec<f64> = (0..5)
                .map(|_| {
                    let t0 = cpu_s();
                    for _ in 0..blocks {
                        xs.fill(X0);
                        vs.fill(0.0);
                        spring_steps(m, p, dt, steps, &mut xs, &mut vs);
                        std::hint::black_box(&xs);
                    }
                    cpu_s() - t0
                })
                .collect();
            times.sort_by(f64::total_cmp);
            let ns = times[2] * 1e9 / (n * blocks * steps) as f64;
            points.push(Point {
                method: label(m),
                dt,
                cost: ns,
                // Exact to the last bit shows as 1e-300 on a log axis.
                error: error.max(1e-300),
            });
            bar.inc(1);
        }
    }
    bar.finish_and_clear();
    points
}

fn csv(points: &[Point], front: &[usize], cost: &str, error: &str) -> String {
    let mut s = format!("method,dt_s,{cost},{error},pareto\n");
    for (i, p) in points.iter().enumerate() {
        s.push_str(&format!(
            "{},{},{},{},{}\n",
            p.method,
            p.dt,
            p.cost,
            p.error,
            front.contains(&i)
        ));
    }
    s
}

fn table(title: &str, points: &[Point], front: &[usize], cost: &str, error: &str) {
    println!("{title}");
    println!(
        "  {:<20} {:>10} {:>14} {:>14}  pareto",
        "method", "dt_s", cost, error
    );
    for (i, p) in points.iter().enumerate() {
        println!(
            "  {:<20} {:>10.3e} {:>14.3e} {:>14.3e}  {}",
            p.method,
            p.dt,
            p.cost,
            p.error,
            if front.contains(&i) { "*" } else { "" }
        );
    }
}

pub fn run(a: ChartArgs) -> Result<(), CliError> {
    let res = check_args(&a)?;
    let peer_rows = match &a.peers {
        Some(p) => Some(super::chart_peers::read(p, "peak_force_n", false, |_| {
            Ok(())
        })?),
        None => None,
    };
    let world = super::world_from(a.scene.as_deref(), a.urdf.as_deref())?;
    super::warn_all(&world.warnings);
    let body = world
        .bodies
        .first()
        .ok_or_else(|| anyhow!("the scene has no body"))?;
    let spring = body
        .model
        .flesh
        .elements
        .first()
        .map(|e| e.spring)
        .ok_or_else(|| anyhow!("body '{}' has no coated link: no flesh to chart", body.name))?;
    // The output directory first: a run that cannot write fails before the work.
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("cannot create the output directory {}", a.out.display()))?;
    let probe = tempfile::NamedTempFile::new_in(&a.out)
        .with_context(|| format!("cannot write in {}", a.out.display()))?;
    drop(probe);

    let (sk, ref_error) = skeleton(&a, body);
    let sk_front = pareto(&sk);
    let fl = flesh(&a, &spring);
    let fl_front = pareto(&fl);
    let (cf, cp, ref_peak, ref_pen, peaks, ref_spring) = contact(&a, &res)?;
    let (spring_k, spring_c) = contact_spring(&ref_spring);
    let v0 = (2.0 * 9.81 * super::chart_peers::DROP).sqrt();
    let exact =
        super::chart_peers::kelvin_voigt_peak(spring_k, spring_c, super::chart_peers::MASS, v0);
    let peer_points = match &peer_rows {
        Some(rows) => super::chart_peers::points(&peaks, rows, exact),
        None => Vec::new(),
    };
    let peer_front = pareto(&peer_points);
    let peer_default = peer_points
        .iter()
        .position(|p| p.method == "soft_skin 6x12" && (p.dt - 1e-3).abs() < 1e-12);
    let (cf_front, cp_front) = (pareto(&cf), pareto(&cp));
    // The default: the default coating (6 rings × 12 samples) at 1 ms, when swept.
    let c_default = cf
        .iter()
        .position(|p| p.method == "6x12" && (p.dt - 1e-3).abs() < 1e-12);
    let sk_default = sk
        .iter()
        .position(|p| p.method == "rk4" && (p.dt - world.options.dt).abs() < 1e-12);
    let fl_default = fl
        .iter()
        .position(|p| p.method == "closed form" && (p.dt - world.options.dt).abs() < 1e-12);

    let cpu = "cpu_s_per_sim_s";
    let contact_title = |what: &str| {
        format!("contact: 2 kg block dropped 4 cm, {what} against 16x32 at {CONTACT_REF_DT} s")
    };
    let contact_x = "CPU s per simulated s (lines: one resolution, steps 2 ms → 0.25 ms)";
    // Each sweep: its files' name, points, front, CSV columns, chart and table.
    let panels = [
        Panel {
            name: "skeleton",
            points: &sk,
            front: &sk_front,
            columns: (cpu, "max_joint_error_rad", "max_joint_error_rad"),
            title: format!(
                "{}: skeleton, {} s from its initial pose + {} per joint",
                body.name, a.duration, a.offset
            ),
            axes: ("CPU s per simulated s", "max joint error, rad"),
            default: sk_default,
            heading: format!(
                "skeleton ({}, {} s; reference RK4 at {:.3e} s, its own error ≈ {:.1e} rad):",
                body.name,
                a.duration,
                a.dt.iter().copied().fold(f64::INFINITY, f64::min) / 8.0,
                ref_error
            ),
        },
        Panel {
            name: "flesh",
            points: &fl,
            front: &fl_front,
            columns: (
                "ns_per_spring_step",
                "max_length_error_m",
                "max_length_error_m",
            ),
            title: format!(
                "flesh spring (k {:.0} N/m, c {:.3} N·s/m, m {:.2e} kg), 1 mm, 0.1 s",
                spring.stiffness, spring.damping, spring.mass
            ),
            axes: ("ns per spring and step", "max length error, m"),
            default: fl_default,
            heading: format!(
                "flesh (one spring of '{}': ζ = {:.2}, ω = {:.0} rad/s):",
                body.model.flesh.elements[0].link,
                spring.damping_ratio(),
                spring.natural_frequency()
            ),
        },
        Panel {
            name: "contact_force",
            points: &cf,
            front: &cf_front,
            columns: (cpu, "peak_force_error_n", "peak_force_n"),
            title: contact_title("peak ground force"),
            axes: (contact_x, "peak ground force error, N"),
            default: c_default,
            heading: format!(
                "contact, peak ground force (2 kg block dropped 4 cm; method = rings x samples; \
                 reference peak {ref_peak:.1} N):"
            ),
        },
        Panel {
            name: "contact_penetration",
            points: &cp,
            front: &cp_front,
            columns: (cpu, "penetration_error_m", "penetration_m"),
            title: contact_title("largest penetration"),
            axes: (contact_x, "largest penetration error, m"),
            default: c_default,
            heading: format!(
                "contact, largest penetration (reference {:.2} mm):",
                ref_pen * 1e3
            ),
        },
        Panel {
            name: "contact_peers",
            points: &peer_points,
            front: &peer_front,
            columns: (cpu, "peak_force_error_n", "peak_force_error_n"),
            title: format!(
                "2 kg block dropped 4 cm: peak ground force against the spring-damper's {exact:.1} N"
            ),
            axes: (contact_x, "peak ground force error, N"),
            default: peer_default,
            heading: format!(
                "contact against peers (the closed form of K = {spring_k:.0} N/m, C = {spring_c:.2} \
                 N·s/m: peak {exact:.2} N):"
            ),
        },
    ];
    println!(
        "contact spring for peers: K = {spring_k:.1} N/m, C = {spring_c:.4} N·s/m \
         (tests/py/peer_drop.py --stiffness {spring_k:.1} --damping {spring_c:.4})"
    );
    let shown = if a.peers.is_some() {
        &panels[..]
    } else {
        &panels[..4]
    };
    write_panels(&a.out, shown)
}

/// Each panel's CSV, SVG and PNG, written whole or not at all, then its table.
fn write_panels(out: &std::path::Path, panels: &[Panel]) -> Result<(), CliError> {
    let mut files: Vec<(String, String)> = Vec::new();
    let mut drawn = Vec::new();
    for p in panels {
        let (cost, error, _) = p.columns;
        let (x, y) = p.axes;
        let chart = plot::Chart::of(p.title.clone(), x, y, p.points, p.front, p.default);
        files.push((
            format!("{}.csv", p.name),
            csv(p.points, p.front, cost, error),
        ));
        files.push((
            format!("{}.svg", p.name),
            plot::svg(&chart).map_err(|e| anyhow!(e))?,
        ));
        drawn.push((format!("{}.png", p.name), plot::png(&chart, out)?));
    }
    // Everything is computed: now the files, each written whole or not at all.
    let names: Vec<String> = files
        .iter()
        .map(|f| f.0.clone())
        .chain(drawn.iter().map(|f| f.0.clone()))
        .collect();
    plot::write_all(out, &files, drawn)?;
    for p in panels {
        let (cost, _, shown) = p.columns;
        table(&p.heading, p.points, p.front, cost, shown);
    }
    println!("wrote {} ({})", out.display(), names.join(", "));
    Ok(())
}

/// One sweep of the chart: what is written (`<name>.csv`, `.svg`, `.png`) and printed.
struct Panel<'a> {
    name: &'static str,
    points: &'a [Point],
    front: &'a [usize],
    /// The CSV's cost and error columns, and the table's error heading.
    columns: (&'static str, &'static str, &'static str),
    /// The chart's title, x and y labels, and the default's point.
    title: String,
    axes: (&'static str, &'static str),
    default: Option<usize>,
    heading: String,
}

/// The sweep's arguments checked; the contact sweep's resolutions.
fn check_args(a: &ChartArgs) -> Result<Vec<(usize, usize)>, CliError> {
    check_steps("dt", &a.dt, SAMPLE)?;
    check_steps("flesh-dt", &a.flesh_dt, SAMPLE)?;
    check_steps("contact-dt", &a.contact_dt, CONTACT_SAMPLE)?;
    let res = parse_resolution(&a.resolution)?;
    if !a.offset.is_finite() {
        return Err(anyhow!("--offset must be finite, got {}", a.offset).into());
    }
    if !(a.duration >= SAMPLE) || !a.duration.is_finite() {
        return Err(anyhow!("--duration must be at least {SAMPLE} s, got {}", a.duration).into());
    }
    Ok(res)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pt(cost: f64, error: f64) -> Point {
        Point {
            method: "m",
            dt: 1.0,
            cost,
            error,
        }
    }

    #[test]
    fn the_pareto_front_keeps_what_nothing_beats() {
        let p = [
            pt(1.0, 1.0),
            pt(2.0, 0.5),
            pt(2.0, 2.0),
            pt(3.0, 0.1),
            pt(0.5, f64::INFINITY),
            pt(4.0, 0.1),
        ];
        assert_eq!(pareto(&p), vec![0, 1, 3]);
    }

    /// The closed form is exact at any step; explicit Euler blows up above its critical step
    /// and converges at first order below it; RK4 converges at fourth order.
    #[test]
    fn spring_methods_behave_as_their_orders_say() {
        let p = SpringParams {
            stiffness: 1e4,
            damping: 2.0,
            mass: 0.01,
        };
        let run = |m: FleshIntegrator, dt: f64| {
            let (mut x, mut v) = ([1e-3], [0.0]);
            spring_steps(m, &p, dt, (0.1 / dt).round() as usize, &mut x, &mut v);
            let exact = Propagator::new(&p, 0.1).apply(1e-3, 0.0, 0.0).0;
            (x[0] - exact).abs()
        };
        assert!(run(FleshIntegrator::ClosedForm, 1e-2) < 1e-15);
        assert!(
            !(run(FleshIntegrator::ExplicitEuler, 1e-2) < 1.0),
            "should blow up"
        );
        let (e1, e2) = (
            run(FleshIntegrator::Rk4, 1e-4),
            run(FleshIntegrator::Rk4, 5e-5),
        );
        assert!(e1 / e2 > 12.0 && e1 / e2 < 20.0, "RK4 ratio {}", e1 / e2);
    }
}
