//! `soft_skin bench slope`: coated boxes on tilted planes, the figures of sticking friction
//! (issue 16): below the friction angle how far each moves over 2 s once settled, above it
//! its acceleration against Coulomb's `g (sin θ − μ cos θ)`, with steps, forced steps and CPU.

use super::{thread_cpu_s, CliError};
use crate::sim::scene::{BodySpec, ObstacleKind, ObstacleSpec, SceneFile};
use crate::sim::world::World;
use clap::Args;

#[derive(Args, Debug)]
pub struct SlopeArgs {
    /// One JSON object per case instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Instead: the peer chart. Peer engines' CSV (`engine,dt_s,cpu_s_per_sim_s,creep_m`, as
    /// tests/py/peer_slope.py prints for MuJoCo and tests/py/peer_slope_drake.py for Drake):
    /// soft_skin runs the same case (a 0.5 kg brick
    /// flat on a 20° plane, friction 0.8, from 1 mm above) at each step size in it, and the
    /// creep from 0.5 s to 2 s against CPU per simulated second of every engine goes to `--out`
    /// (CSV, SVG and PNG).
    #[arg(long, value_name = "CSV")]
    pub peers: Option<std::path::PathBuf>,
    /// Where the peer chart goes (made if missing).
    #[arg(long, value_name = "DIR", default_value = "chart")]
    pub out: std::path::PathBuf,
}

/// (name, size m, mass kg): a brick, the bundled block, a wide heavy crate.
const BOXES: [(&str, [f64; 3], f64); 3] = [
    ("brick", [0.1, 0.06, 0.04], 0.5),
    ("block", [0.2, 0.2, 0.1], 2.0),
    ("crate", [0.4, 0.3, 0.15], 8.0),
];

fn box_urdf(name: &str, [x, y, z]: [f64; 3], mass: f64) -> String {
    let i = |a: f64, b: f64| mass * (a * a + b * b) / 12.0;
    format!(
        r#"<robot name="{name}"><link name="{name}"><inertial><mass value="{mass}"/>
<inertia ixx="{}" ixy="0" ixz="0" iyy="{}" iyz="0" izz="{}"/></inertial>
<collision><geometry><box size="{x} {y} {z}"/></geometry></collision></link></robot>"#,
        i(y, z),
        i(x, z),
        i(x, y)
    )
}

#[derive(serde::Serialize)]
struct Case {
    r#box: &'static str,
    friction: f64,
    tilt_deg: f64,
    /// tilt / friction angle.
    share: f64,
    /// Below the friction angle: moved between 1 s and 3 s, mm.
    moved_mm: Option<f64>,
    /// Above it: the acceleration from 1.5 s to 2.5 s and Coulomb's, m/s².
    accel: Option<f64>,
    coulomb: Option<f64>,
    steps: u64,
    forced: u64,
    cpu_s: f64,
}

/// A box of `size` (m) and `mass` (kg) lying flat on a plane through the origin tilted by
/// `tilt` about y, `gap` (m) above its rest, friction `mu` on both; `dt` (s), `duration` (s).
struct OnSlope<'a> {
    name: &'a str,
    size: [f64; 3],
    mass: f64,
    mu: f64,
    tilt: f64,
    gap: f64,
    dt: f64,
    duration: f64,
}

impl OnSlope<'_> {
    fn scene(&self) -> SceneFile {
        let n = [self.tilt.sin(), 0.0, self.tilt.cos()];
        let up = self.size[2] / 2.0 + self.gap;
        let mut plane = ObstacleSpec::new("slope", ObstacleKind::Plane, [0.0; 3]);
        plane.normal = Some(n);
        plane.friction = self.mu;
        SceneFile {
            dt: self.dt,
            duration: self.duration,
            bodies: vec![BodySpec {
                floating: true,
                position: [n[0] * up, 0.0, n[2] * up],
                rpy: [0.0, self.tilt, 0.0],
                friction: self.mu,
                urdf_text: Some(box_urdf(self.name, self.size, self.mass)),
                ..BodySpec::new("box", format!("{}.urdf", self.name))
            }],
            obstacles: vec![plane],
            ..SceneFile::default()
        }
    }

    /// Its distance downhill at the times `at` (s, increasing), stepping to each exactly;
    /// the world after, and the stepping's CPU seconds.
    fn downhill(&self, at: &[f64]) -> Result<(Vec<f64>, World, f64), CliError> {
        let mut w = World::new(&self.scene()).map_err(|e| anyhow::anyhow!("{e}"))?;
        let cpu0 = thread_cpu_s();
        let mut marks = Vec::with_capacity(at.len());
        for &t in at {
            while w.t < t - 1e-9 {
                w.step_at_most(t - w.t)
                    .map_err(|e| anyhow::anyhow!("{e}"))?;
            }
            let q = &w.bodies[0].now.state.q;
            marks.push(q[0] * self.tilt.cos() - q[2] * self.tilt.sin());
        }
        let cpu = thread_cpu_s() - cpu0;
        Ok((marks, w, cpu))
    }
}

/// The box 4 mm above its rest at the default step, 3 s; its distance downhill at 1, 1.5, 2,
/// 2.5 and 3 s (it lands, hops on its flesh, and has settled by 1 s).
fn run(
    name: &str,
    size: [f64; 3],
    mass: f64,
    mu: f64,
    tilt: f64,
) -> Result<(Vec<f64>, World, f64), CliError> {
    OnSlope {
        name,
        size,
        mass,
        mu,
        tilt,
        gap: 0.004,
        dt: SceneFile::default().dt,
        duration: 3.0,
    }
    .downhill(&[1.0, 1.5, 2.0, 2.5, 3.0])
}
/// The peer case at step `dt`: the brick's creep downhill from 0.5 s to 2 s, and CPU per
/// simulated second.
fn peer_case(dt: f64) -> Result<(f64, f64), CliError> {
    let case = OnSlope {
        name: "brick",
        size: [0.1, 0.06, 0.04],
        mass: 0.5,
        mu: 0.8,
        tilt: 20f64.to_radians(),
        gap: 0.001,
        dt,
        duration: 2.0,
    };
    let (at, _, cpu) = case.downhill(&[0.5, 2.0])?;
    Ok(((at[1] - at[0]).abs(), cpu / 2.0))
}

/// `--peers`: soft_skin's creep beside the peer's, per step, charted.
fn peers(a: &SlopeArgs, path: &std::path::Path) -> Result<(), CliError> {
    use crate::cli::plot;
    // Steps from 1 µs to 10 ms that land on 0.5 s, where the creep is measured from.
    let rows = crate::cli::chart_peers::read(path, "creep_m", true, |dt| {
        if (1e-6..=1e-2).contains(&dt) && (0.5 / dt - (0.5 / dt).round()).abs() <= 1e-6 {
            Ok(())
        } else {
            Err("want 1 µs … 10 ms, dividing 0.5 s".into())
        }
    })?;
    std::fs::create_dir_all(&a.out).map_err(|e| {
        anyhow::anyhow!(
            "cannot create the output directory {}: {e}",
            a.out.display()
        )
    })?;
    let mut dts: Vec<f64> = rows.iter().map(|r| r.1).collect();
    dts.sort_by(|x, y| y.total_cmp(x));
    dts.dedup();
    let mut all: Vec<(String, f64, f64, f64)> = Vec::new();
    for &dt in &dts {
        let (creep, cpu) = peer_case(dt)?;
        all.push(("soft_skin".into(), dt, cpu, creep));
    }
    all.extend(rows);
    // Creep is floored at 1e-12 m for the log axis (a brick that does not move at all).
    let names: Vec<&'static str> = all
        .iter()
        .map(|r| &*Box::leak(r.0.clone().into_boxed_str()))
        .collect();
    let points: Vec<plot::Point> = all
        .iter()
        .zip(&names)
        .map(|(r, &method)| plot::Point {
            method,
            dt: r.1,
            cost: r.2.max(1e-9),
            error: r.3.max(1e-12),
        })
        .collect();
    let default = all
        .iter()
        .position(|r| r.0 == "soft_skin" && (r.1 - 1e-3).abs() < 1e-12);
    let chart = plot::Chart::of(
        "0.5 kg brick on a 20° slope, μ 0.8: creep from 0.5 s to 2 s".into(),
        "CPU s per simulated s",
        "creep, m (ideal 0)",
        &points,
        &[],
        default,
    );
    let mut csv = String::from("engine,dt_s,cpu_s_per_sim_s,creep_m\n");
    println!(
        "{:<28} {:>9} {:>15} {:>11}",
        "engine", "dt_s", "cpu_s_per_sim_s", "creep_m"
    );
    for r in &all {
        csv += &format!("{},{},{:e},{:e}\n", r.0, r.1, r.2, r.3);
        println!("{:<28} {:>9.2e} {:>15.3e} {:>11.3e}", r.0, r.1, r.2, r.3);
    }
    let svg = plot::svg(&chart).map_err(|e| anyhow::anyhow!("the chart: {e}"))?;
    let drawn = vec![("slope_peers.png".to_string(), plot::png(&chart, &a.out)?)];
    plot::write_all(
        &a.out,
        &[
            ("slope_peers.csv".to_string(), csv),
            ("slope_peers.svg".to_string(), svg),
        ],
        drawn,
    )?;
    println!(
        "wrote {} (slope_peers.csv, slope_peers.svg, slope_peers.png)",
        a.out.display()
    );
    Ok(())
}

pub fn slope(a: SlopeArgs) -> Result<(), CliError> {
    if let Some(p) = a.peers.clone() {
        return peers(&a, &p);
    }
    let mut cases = Vec::new();
    for (name, size, mass) in BOXES {
        for mu in [0.8, 0.3] {
            let angle = f64::atan(mu);
            for share in [0.3, 0.6, 0.9, 1.5] {
                let tilt = share * angle;
                let (d, w, cpu) = run(name, size, mass, mu, tilt)?;
                let (moved, accel, coulomb) = if share < 1.0 {
                    (Some((d[4] - d[0]).abs() * 1e3), None, None)
                } else {
                    let acc = (d[3] - 2.0 * d[2] + d[1]) / 0.25;
                    let g = w.bodies[0].model.gravity.norm();
                    (None, Some(acc), Some(g * (tilt.sin() - mu * tilt.cos())))
                };
                cases.push(Case {
                    r#box: name,
                    friction: mu,
                    tilt_deg: tilt.to_degrees(),
                    share,
                    moved_mm: moved,
                    accel,
                    coulomb,
                    steps: w.stats.steps,
                    forced: w.stats.forced,
                    cpu_s: cpu,
                });
            }
        }
    }
    if a.json {
        for c in &cases {
            println!("{}", serde_json::to_string(c).map_err(anyhow::Error::from)?);
        }
        return Ok(());
    }
    println!(
        "box    μ    tilt°  ×angle  moved mm  accel m/s²  Coulomb   err %   steps  forced  RT"
    );
    for c in &cases {
        let (moved, acc, coul, err) = match (c.moved_mm, c.accel, c.coulomb) {
            (Some(m), _, _) => (format!("{m:.4}"), "-".into(), "-".into(), "-".into()),
            (_, Some(a), Some(g)) => (
                "-".into(),
                format!("{a:.4}"),
                format!("{g:.4}"),
                format!("{:.3}", 100.0 * (a - g).abs() / g),
            ),
            _ => unreachable!("a case is below or above its friction angle"),
        };
        println!(
            "{:<6} {:<4} {:>5.1}  {:>5.2}  {moved:>8}  {acc:>10}  {coul:>7}  {err:>6}  {:>6}  {:>6}  {:.1}",
            c.r#box, c.friction, c.tilt_deg, c.share, c.steps, c.forced, 3.0 / c.cpu_s
        );
    }
    Ok(())
}
