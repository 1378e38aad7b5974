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

/// The box lying flat on a plane through the origin tilted by `tilt` about y, 4 mm above its
/// rest; its distance downhill at 1, 1.5, 2, 2.5 and 3 s (it lands, hops on its
/// flesh, and has settled by 1 s).
fn run(
    name: &str,
    size: [f64; 3],
    mass: f64,
    mu: f64,
    tilt: f64,
) -> Result<(Vec<f64>, World, f64), CliError> {
    let n = [tilt.sin(), 0.0, tilt.cos()];
    let up = size[2] / 2.0 + 0.004;
    let mut plane = ObstacleSpec::new("slope", ObstacleKind::Plane, [0.0; 3]);
    plane.normal = Some(n);
    plane.friction = mu;
    let scene = SceneFile {
        duration: 3.0,
        bodies: vec![BodySpec {
            floating: true,
            position: [n[0] * up, 0.0, n[2] * up],
            rpy: [0.0, tilt, 0.0],
            friction: mu,
            urdf_text: Some(box_urdf(name, size, mass)),
            ..BodySpec::new("box", format!("{name}.urdf"))
        }],
        obstacles: vec![plane],
        ..SceneFile::default()
    };
    let mut w = World::new(&scene).map_err(|e| anyhow::anyhow!("{e}"))?;
    let cpu0 = thread_cpu_s();
    let mut marks = Vec::new();
    for k in 2..=6 {
        let t = 0.5 * k as f64;
        while w.t < t - 1e-9 {
            w.step_at_most(t - w.t)
                .map_err(|e| anyhow::anyhow!("{e}"))?;
        }
        let q = &w.bodies[0].now.state.q;
        marks.push(q[0] * tilt.cos() - q[2] * tilt.sin());
    }
    let cpu = thread_cpu_s() - cpu0;
    Ok((marks, w, cpu))
}

pub fn slope(a: SlopeArgs) -> Result<(), CliError> {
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
