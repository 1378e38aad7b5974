//! `soft_skin stability`: where integration methods fail. The bundled 2 kg block (default
//! coating, 6 × 12 cylinders) falls onto the ground at an impact speed; over a grid of flesh
//! stiffness (per cylinder) × step size × impact speed, each method's run is classed as
//! bounded or as blown up: diverged (a non-finite state), tunnelled (the block's centre went
//! below the ground) or energy grew (the energy of skeleton, contacts and free flesh rose above
//! its start by more than `--tolerance` × the impact's kinetic energy: with fixed ground and
//! damped flesh, nothing does work on the block).
//!
//! Methods: the engine as shipped (closed-form flesh with the rollback rule: a step whose
//! energy grew is taken again at half size); the closed form at a fixed step; and the flesh's
//! free motion by explicit Euler, semi-implicit Euler or RK4 at a fixed step. Written as a CSV
//! and a heat map (SVG + PNG), one panel per method and speed, with the free spring's critical
//! step drawn over the fixed-step schemes.

use super::bundled;
use super::plot::{self, HeatMap};
use super::CliError;
use crate::flesh::spring::{critical_step, FleshIntegrator, SpringParams};
use crate::sim::scene::{BodySpec, ObstacleKind, ObstacleSpec, SceneFile};
use crate::sim::world::World;
use anyhow::{anyhow, Context};
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct StabilityArgs {
    /// Flesh stiffness per cylinder, N/m: MIN:MAX:COUNT (log-spaced) or a comma list.
    #[arg(long, default_value = "1e2:1e7:6")]
    pub stiffness: String,
    /// Step sizes, s: MIN:MAX:COUNT or a list.
    #[arg(long, default_value = "1e-5:1e-2:7")]
    pub dt: String,
    /// Impact speeds, m/s: MIN:MAX:COUNT or a list.
    #[arg(long, default_value = "0.1,1,5,20")]
    pub speed: String,
    /// Methods, among closed-form+rollback (the engine as shipped), closed-form,
    /// explicit-euler, semi-implicit-euler, rk4.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "closed-form+rollback,closed-form,explicit-euler,semi-implicit-euler,rk4"
    )]
    pub method: Vec<String>,
    /// Simulated time after touch-down, s (and at least 200 steps).
    #[arg(long, default_value_t = 0.1)]
    pub duration: f64,
    /// The rigid kernel's share of the block's radius (the scene's `kernel`): crushed to it,
    /// the flesh stops the block by an impulse.
    #[arg(long, default_value_t = 0.5)]
    pub kernel: f64,
    /// Energy growth counted as blowing up, as a share of the impact's kinetic energy.
    #[arg(long, default_value_t = 0.1)]
    pub tolerance: f64,
    /// Joint damping over inertia, 1/s, for the joint panel: MIN:MAX:COUNT or a list.
    #[arg(long, default_value = "1e-2:1e9:12")]
    pub joint_damping: String,
    /// The joint panel's skeleton integrators: rk4, euler (damping implicit, as shipped), each
    /// optionally followed by -explicit (damping as a plain torque).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "rk4,euler,rk4-explicit,euler-explicit"
    )]
    pub joint_method: Vec<String>,
    /// Impact speeds of the tunnelling panel, m/s: MIN:MAX:COUNT or a list.
    #[arg(long, default_value = "1:100:5")]
    pub tunnel_speed: String,
    /// Wall thicknesses of the tunnelling panel, m (also the plates' thicknesses).
    #[arg(long, default_value = "0.001,0.004,0.01")]
    pub wall: String,
    /// What the tunnelling panel's ball is thrown at: walls (box obstacles, `--wall` thick),
    /// ground (the plane), plates (coated bodies fixed to the world, `--wall` thick), ball (a
    /// second coated ball at rest, free).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "walls,ground,plates,ball"
    )]
    pub tunnel_targets: Vec<String>,
    /// Which maps: block (flesh stiffness × step × speed), joints (joint damping × step),
    /// tunnel (a ball thrown at walls, the ground, plates and a ball: impact speed × step).
    #[arg(long, value_delimiter = ',', default_value = "block,joints,tunnel")]
    pub panel: Vec<String>,
    /// Where stability.csv, stability.svg and stability.png go (made if missing), and
    /// stability_joints.{csv,svg,png}.
    #[arg(long, value_name = "DIR", default_value = "stability")]
    pub out: PathBuf,
}

/// A method of the map: how the flesh moves freely, and whether the rollback rule is on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Method {
    pub flesh: FleshIntegrator,
    pub rollback: bool,
}

impl Method {
    fn parse(s: &str) -> Result<Method, CliError> {
        let s = s.trim();
        let (flesh, rollback) = match s.strip_suffix("+rollback") {
            Some(f) => (f, true),
            None => (s, false),
        };
        let flesh = flesh
            .parse::<FleshIntegrator>()
            .map_err(|e| anyhow!("--method: '{s}': {e}, optionally followed by +rollback"))?;
        Ok(Method { flesh, rollback })
    }

    pub fn name(&self) -> String {
        format!(
            "{}{}",
            self.flesh.name(),
            if self.rollback { "+rollback" } else { "" }
        )
    }
}

/// What became of one run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    Bounded,
    EnergyGrew,
    Tunnelled,
    Diverged,
}

impl Outcome {
    pub fn name(&self) -> &'static str {
        match self {
            Self::Bounded => "bounded",
            Self::EnergyGrew => "energy grew",
            Self::Tunnelled => "tunnelled",
            Self::Diverged => "diverged",
        }
    }
}

/// One cell of the map.
#[derive(Clone, Debug)]
pub struct Cell {
    pub method: Method,
    pub stiffness: f64,
    pub dt: f64,
    pub speed: f64,
    pub outcome: Outcome,
    /// Largest rise of the energy above its start, over the impact's kinetic energy.
    pub growth: f64,
    pub penetration: f64,
    pub steps: u64,
    pub rollbacks: u64,
    /// Steps the rollback rule accepted with the energy grown (at `dt_min`, or not
    /// converging): where the engine does not claim boundedness.
    pub forced: u64,
    /// The free spring's critical step for this method (none: the closed form).
    pub critical_dt: Option<f64>,
    pub cpu_s: f64,
}

/// `MIN:MAX:COUNT` (log-spaced, both ends included) or a comma list, increasing; every value
/// positive and finite.
pub fn parse_values(name: &str, s: &str) -> Result<Vec<f64>, CliError> {
    let s = s.trim();
    let bad = |why: String| -> CliError { anyhow!("--{name} '{s}': {why}").into() };
    if s.is_empty() {
        return Err(bad("empty: give MIN:MAX:COUNT or a comma list".into()));
    }
    let num = |t: &str| -> Result<f64, CliError> {
        let x: f64 = t
            .trim()
            .parse()
            .map_err(|_| bad(format!("'{}' is not a number", t.trim())))?;
        if !(x > 0.0 && x.is_finite()) {
            return Err(bad(format!("{x} is not positive and finite")));
        }
        Ok(x)
    };
    let v = if s.contains(':') {
        let parts: Vec<&str> = s.split(':').collect();
        let [lo, hi, n] = parts[..] else {
            return Err(bad("a range is MIN:MAX:COUNT".into()));
        };
        let (lo, hi) = (num(lo)?, num(hi)?);
        let n: usize = n
            .trim()
            .parse()
            .map_err(|_| bad(format!("COUNT '{}' is not a whole number", n.trim())))?;
        if n == 0 {
            return Err(bad("empty: COUNT is 0".into()));
        }
        if hi < lo {
            return Err(bad(format!("reversed: MAX {hi} is below MIN {lo}")));
        }
        if n == 1 && hi != lo {
            return Err(bad("COUNT 1 needs MIN = MAX".into()));
        }
        if n > 1 && hi == lo {
            return Err(bad("empty range: MIN = MAX with COUNT > 1".into()));
        }
        (0..n)
            .map(|i| {
                if n == 1 {
                    lo
                } else {
                    lo * (hi / lo).powf(i as f64 / (n - 1) as f64)
                }
            })
            .collect()
    } else {
        let v = s.split(',').map(num).collect::<Result<Vec<f64>, _>>()?;
        if v.windows(2).any(|w| w[1] <= w[0]) {
            return Err(bad(
                "reversed or repeated: list the values increasing".into()
            ));
        }
        v
    };
    Ok(v)
}

/// The bundled block's lowest rest flesh point below its centre, m.
fn lowest_point() -> Result<f64, CliError> {
    let scene = SceneFile {
        bodies: vec![BodySpec {
            floating: true,
            ..bundled::body("block", bundled::BLOCK)
        }],
        ..SceneFile::default()
    };
    let w = World::new(&scene)?;
    let b = &w.bodies[0];
    let mut low = f64::INFINITY;
    for e in &b.model.flesh.elements {
        let pose = b.frame_pose(e.frame);
        for i in 0..e.cylinders() {
            low = low.min(pose.transform_point(&e.point(i, e.rest[i])).z);
        }
    }
    Ok(-low)
}

/// The block's energy: skeleton and contacts (as the engine counts it) plus the free springs'
/// ½ k x² + ½ m x'² (those not held by a contact). `held` is scratch, one flag per cylinder.
fn energy(w: &World, held: &mut [bool]) -> f64 {
    let b = &w.bodies[0];
    held.fill(false);
    for c in &w.contacts {
        held[b.model.flesh.elements[c.element].offset + c.cylinder] = true;
    }
    let mut e = b.now.energy.total();
    for el in &b.model.flesh.elements {
        let p = el.spring;
        for i in 0..el.cylinders() {
            let g = el.offset + i;
            if !held[g] {
                let x = b.now.state.flesh.length[g] - el.rest[i];
                let v = b.now.state.flesh.rate[g];
                e += el.weight[i] * (0.5 * p.stiffness * x * x + 0.5 * p.mass * v * v);
            }
        }
    }
    e
}

/// Gap between the lowest flesh point and the ground at the start, m.
const GAP: f64 = 1e-3;
/// At least this many steps after touch-down: a scheme whose amplification is a little above
/// 1 per step shows it.
const MIN_STEPS: f64 = 200.0;

#[allow(clippy::too_many_arguments)]
fn run_cell(
    a: &StabilityArgs,
    depth: f64,
    method: Method,
    stiffness: f64,
    dt: f64,
    speed: f64,
) -> Result<Cell, CliError> {
    let mut coating = crate::flesh::coating::CoatingFile::default();
    coating.defaults.stiffness = Some(stiffness);
    let t_end = GAP / speed + a.duration.max(MIN_STEPS * dt);
    // As the scene files this map was first made from wrote them: shortest round-trip forms.
    let scene = SceneFile {
        dt,
        duration: t_end,
        adaptive: method.rollback,
        flesh_integrator: method.flesh,
        kernel: a.kernel,
        bodies: vec![BodySpec {
            floating: true,
            coating_settings: Some(coating),
            position: [0.0, 0.0, depth + GAP],
            v0: [("base_vz".to_string(), -speed)].into(),
            ..bundled::body("block", bundled::BLOCK)
        }],
        obstacles: vec![ObstacleSpec::new("ground", ObstacleKind::Plane, [0.0; 3])],
        ..SceneFile::default()
    };
    let mut w = World::new(&scene)?;
    let spring: SpringParams = w.bodies[0].model.flesh.elements[0].spring;
    let mut held = vec![false; w.bodies[0].model.flesh.cylinders];
    let e0 = energy(&w, &mut held);
    let impact = w.bodies[0].now.energy.kinetic;
    let mut outcome = Outcome::Bounded;
    let mut growth: f64 = 0.0;
    let t0 = super::thread_cpu_s();
    while w.t < t_end - 1e-12 {
        if w.step().is_err() {
            outcome = Outcome::Diverged;
            break;
        }
        let e = energy(&w, &mut held);
        if !e.is_finite() {
            outcome = Outcome::Diverged;
            break;
        }
        growth = growth.max((e - e0) / impact);
        let b = &w.bodies[0];
        if b.frame_pose(b.model.flesh.elements[0].frame).trans.z < 0.0 {
            outcome = Outcome::Tunnelled;
            break;
        }
        if growth > a.tolerance {
            outcome = Outcome::EnergyGrew;
            break;
        }
    }
    let cpu_s = super::thread_cpu_s() - t0;
    Ok(Cell {
        method,
        stiffness,
        dt,
        speed,
        outcome,
        growth,
        penetration: w.stats.max_penetration,
        steps: w.stats.steps,
        rollbacks: w.stats.rollbacks,
        forced: w.stats.forced,
        critical_dt: critical_step(method.flesh, &spring),
        cpu_s,
    })
}

fn csv(cells: &[Cell]) -> String {
    let mut s = String::from(
        "method,stiffness_n_per_m,dt_s,speed_m_per_s,outcome,energy_growth,max_penetration_m,\
         steps,rollbacks,forced,critical_dt_s,cpu_s\n",
    );
    for c in cells {
        s.push_str(&format!(
            "{},{:e},{:e},{:e},{},{:e},{:e},{},{},{},{},{:e}\n",
            c.method.name(),
            c.stiffness,
            c.dt,
            c.speed,
            c.outcome.name(),
            c.growth,
            c.penetration,
            c.steps,
            c.rollbacks,
            c.forced,
            c.critical_dt.map_or(String::new(), |d| format!("{d:e}")),
            c.cpu_s
        ));
    }
    s
}

const OUTCOMES: [Outcome; 4] = [
    Outcome::Bounded,
    Outcome::EnergyGrew,
    Outcome::Tunnelled,
    Outcome::Diverged,
];

/// The map's axes (stiffness, step, speed) and methods, checked.
#[allow(clippy::type_complexity)]
fn check_args(a: &StabilityArgs) -> Result<(Vec<f64>, Vec<f64>, Vec<f64>, Vec<Method>), CliError> {
    let ks = parse_values("stiffness", &a.stiffness)?;
    let dts = parse_values("dt", &a.dt)?;
    let speeds = parse_values("speed", &a.speed)?;
    if let Some(&d) = dts.iter().find(|&&d| d > 0.1) {
        return Err(anyhow!("--dt: {d} s is above 0.1 s, longer than the impact itself").into());
    }
    if a.method.is_empty() {
        return Err(anyhow!("--method: none given").into());
    }
    let methods = a
        .method
        .iter()
        .map(|m| Method::parse(m))
        .collect::<Result<Vec<_>, _>>()?;
    if !(a.duration > 0.0 && a.duration <= 10.0) {
        return Err(anyhow!("--duration must be in (0, 10] s, got {}", a.duration).into());
    }
    if !(a.kernel >= 0.0 && a.kernel < 1.0) {
        return Err(anyhow!("--kernel must be in [0, 1), got {}", a.kernel).into());
    }
    if !(a.tolerance > 0.0 && a.tolerance.is_finite()) {
        return Err(anyhow!("--tolerance must be positive, got {}", a.tolerance).into());
    }
    Ok((ks, dts, speeds, methods))
}

pub fn run(a: StabilityArgs) -> Result<(), CliError> {
    let (ks, dts, speeds, methods) = check_args(&a)?;
    let (mut block, mut joints, mut tunnel) = (false, false, false);
    for p in &a.panel {
        match p.trim() {
            "block" => block = true,
            "joints" => joints = true,
            "tunnel" => tunnel = true,
            other => {
                return Err(anyhow!(
                    "--panel: unknown map '{other}' (expected block, joints or tunnel)"
                )
                .into())
            }
        }
    }
    if !(block || joints || tunnel) {
        return Err(anyhow!("--panel: none given (block, joints, tunnel)").into());
    }
    let joint_axes = if joints {
        Some(super::stability_joints::check_args(&a)?)
    } else {
        None
    };
    let tunnel_axes = if tunnel {
        Some(super::stability_tunnel::check_args(&a)?)
    } else {
        None
    };
    // The output directory first: a run that cannot write fails before the work.
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("cannot create the output directory {}", a.out.display()))?;
    drop(
        tempfile::NamedTempFile::new_in(&a.out)
            .with_context(|| format!("cannot write in {}", a.out.display()))?,
    );

    if block {
        run_block(&a, &ks, &dts, &speeds, &methods)?;
    }
    if let Some((ratios, joint_methods)) = joint_axes {
        super::stability_joints::run(&a, &ratios, &joint_methods, &dts)?;
    }
    if let Some(axes) = tunnel_axes {
        super::stability_tunnel::run(&a, &axes, &dts)?;
    }
    Ok(())
}

/// The block map: `stability.{csv,svg,png}`.
fn run_block(
    a: &StabilityArgs,
    ks: &[f64],
    dts: &[f64],
    speeds: &[f64],
    methods: &[Method],
) -> Result<(), CliError> {
    let depth = lowest_point()?;
    let total = methods.len() * ks.len() * dts.len() * speeds.len();
    let bar = indicatif::ProgressBar::new(total as u64);
    let mut cells = Vec::with_capacity(total);
    for &m in methods {
        for &v in speeds {
            for &k in ks {
                for &dt in dts {
                    cells.push(run_cell(a, depth, m, k, dt, v)?);
                    bar.inc(1);
                }
            }
        }
    }
    bar.finish_and_clear();

    // The heat map: rows methods, columns speeds; in each panel stiffness × step.
    let index = |o: Outcome| OUTCOMES.iter().position(|&x| x == o).unwrap_or(0) as u8;
    let map = HeatMap {
        title: format!(
            "2 kg block onto the ground (6x12 cylinders, kernel {}): bounded or blown up",
            a.kernel
        ),
        x_label: "stiffness per cylinder, N/m".into(),
        y_label: "step, s".into(),
        xs: ks.to_vec(),
        ys: dts.to_vec(),
        rows: methods.iter().map(|m| m.name()).collect(),
        cols: speeds.iter().map(|v| format!("{v} m/s")).collect(),
        cells: cells.iter().map(|c| index(c.outcome)).collect(),
        legend: vec![
            ("bounded".into(), (44, 160, 44)),
            ("energy grew".into(), (255, 127, 14)),
            ("tunnelled".into(), (148, 103, 189)),
            ("diverged (NaN)".into(), (214, 39, 40)),
        ],
        curve_label: "free spring's critical step".into(),
        curves: methods
            .iter()
            .map(|m| {
                let pts: Vec<(f64, f64)> = cells
                    .iter()
                    .filter(|c| c.method == *m && c.speed == speeds[0] && c.dt == dts[0])
                    .filter_map(|c| c.critical_dt.map(|d| (c.stiffness, d)))
                    .collect();
                (!pts.is_empty()).then_some(pts)
            })
            .collect(),
    };
    let files = vec![
        ("stability.csv".to_string(), csv(&cells)),
        (
            "stability.svg".to_string(),
            plot::svg(&map).map_err(|e| anyhow!(e))?,
        ),
    ];
    let drawn = vec![("stability.png".to_string(), plot::png(&map, &a.out)?)];
    plot::write_all(&a.out, &files, drawn)?;

    println!(
        "{} runs: stiffness {:e}…{:e} N/m × step {:e}…{:e} s × speed {}…{} m/s",
        cells.len(),
        ks[0],
        ks[ks.len() - 1],
        dts[0],
        dts[dts.len() - 1],
        speeds[0],
        speeds[speeds.len() - 1]
    );
    println!(
        "  {:<30} {:>8} {:>12} {:>10} {:>10}  claimed (no forced step): bounded",
        "method", "bounded", "energy grew", "tunnelled", "diverged"
    );
    for m in methods {
        let mine: Vec<&Cell> = cells.iter().filter(|c| c.method == *m).collect();
        let count = |o: Outcome| mine.iter().filter(|c| c.outcome == o).count();
        let claimed: Vec<&&Cell> = mine.iter().filter(|c| c.forced == 0).collect();
        println!(
            "  {:<30} {:>8} {:>12} {:>10} {:>10}  {}",
            m.name(),
            count(Outcome::Bounded),
            count(Outcome::EnergyGrew),
            count(Outcome::Tunnelled),
            count(Outcome::Diverged),
            if m.rollback {
                format!(
                    "{} of {}",
                    claimed
                        .iter()
                        .filter(|c| c.outcome == Outcome::Bounded)
                        .count(),
                    claimed.len()
                )
            } else {
                "-".into()
            }
        );
    }
    println!(
        "wrote {} (stability.csv, stability.svg, stability.png)",
        a.out.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_and_lists_parse_and_bad_ones_say_why() {
        let v = parse_values("dt", "1e-5:1e-2:4").unwrap();
        assert_eq!(v.len(), 4);
        assert!((v[0] - 1e-5).abs() < 1e-20 && (v[3] - 1e-2).abs() < 1e-15);
        assert!((v[1] - 1e-4).abs() < 1e-15);
        assert_eq!(
            parse_values("speed", "0.1, 1,20").unwrap(),
            vec![0.1, 1.0, 20.0]
        );
        assert_eq!(parse_values("speed", "3:3:1").unwrap(), vec![3.0]);
        for (s, why) in [
            ("", "empty"),
            ("1:2:0", "empty"),
            ("2:2:3", "empty"),
            ("1e-2:1e-5:4", "reversed"),
            ("5,1", "reversed"),
            ("1,1", "repeated"),
            ("0:1:3", "not positive"),
            ("-1,2", "not positive"),
            ("1:nan:3", "not positive"),
            ("1:2", "MIN:MAX:COUNT"),
            ("1:2:x", "whole number"),
            ("a,b", "not a number"),
        ] {
            let e = parse_values("dt", s).unwrap_err();
            assert_eq!(e.status, 2);
            let msg = format!("{:#}", e.error);
            assert!(msg.contains(why) && msg.contains("--dt"), "{s}: {msg}");
        }
    }

    #[test]
    fn methods_parse_by_their_names() {
        let m = Method::parse("closed-form+rollback").unwrap();
        assert!(m.rollback && m.flesh == FleshIntegrator::ClosedForm);
        assert_eq!(m.name(), "closed-form+rollback");
        assert!(!Method::parse("rk4").unwrap().rollback);
        assert!(Method::parse("leapfrog").is_err());
    }
}
