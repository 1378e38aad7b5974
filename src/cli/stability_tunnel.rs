//! `soft_skin stability`'s tunnelling panel: where a fast body passes through what it hits. A
//! coated 1 kg ball (radius 5 cm) is thrown, in zero gravity, from 5 cm away at a box wall
//! (1 m × 1 m, `--wall` thick), at the ground plane, at a coated plate of the same sizes (a
//! body fixed to the world: body against body) or at a second coated ball at rest; over a grid of impact speed
//! (`--tunnel-speed`) × step (`--dt`), with no rigid kernel, with the scene default's, and with
//! `--kernel` (the rollback rule on, as scenes have it), each run is classed by where the
//! ball's centre ends, once it has had the time to travel 30 cm past the surface: held (on the
//! near side: stopped or bounced back), inside (within the wall), passed through (beyond it;
//! beyond the target ball's centre, wherever that went), or diverged.

use super::plot::{self, HeatMap};
use super::stability::{parse_values, StabilityArgs};
use super::CliError;
use crate::sim::scene::{BodySpec, ObstacleKind, ObstacleSpec, SceneFile};
use crate::sim::world::World;
use anyhow::anyhow;

const BALL: &str = r#"<robot name="ball"><link name="ball"><inertial><mass value="1"/>
  <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  <collision><geometry><sphere radius="0.05"/></geometry></collision></link></robot>"#;
const RADIUS: f64 = 0.05;
/// Between the ball's surface and the wall's at the start, m.
const GAP: f64 = 0.05;
/// How far past the surface the ball could have gone by the end, m.
const BEYOND: f64 = 0.3;

/// A coated plate of `{T}` m (1 m × 1 m, 10 kg), fixed to the world: a body, not an obstacle.
const PLATE: &str = r#"<robot name="plate"><link name="plate"><inertial><mass value="10"/>
  <inertia ixx="0.8" ixy="0" ixz="0" iyy="0.4" iyz="0" izz="0.4"/></inertial>
  <collision><geometry><box size="{T} 1 1"/></geometry></collision></link></robot>"#;

/// What the ball hits: a wall (an obstacle) this thick (m), the ground plane, a coated plate
/// (another body, fixed to the world) this thick, or a second coated ball at rest (free).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Target {
    Wall(f64),
    Ground,
    Plate(f64),
    Ball,
}

impl Target {
    fn name(&self) -> String {
        match self {
            Target::Wall(t) => format!("wall {} mm", t * 1e3),
            Target::Ground => "ground".into(),
            Target::Plate(t) => format!("plate {} mm", t * 1e3),
            Target::Ball => "ball".into(),
        }
    }

    /// Its thickness along the throw (a ball: its centre is the surface passed).
    fn thickness(&self) -> f64 {
        match self {
            Target::Wall(t) | Target::Plate(t) => *t,
            Target::Ground | Target::Ball => 0.0,
        }
    }
}

/// Where the ball ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fate {
    Held,
    Inside,
    PassedThrough,
    Diverged,
}

impl Fate {
    fn name(&self) -> &'static str {
        match self {
            Fate::Held => "held",
            Fate::Inside => "inside",
            Fate::PassedThrough => "passed through",
            Fate::Diverged => "diverged",
        }
    }
}

#[derive(Clone, Debug)]
pub struct TunnelCell {
    pub kernel: f64,
    pub target: Target,
    pub speed: f64,
    pub dt: f64,
    pub fate: Fate,
    /// The ball centre's depth past the surface at the end, m (negative: on the near side).
    pub depth: f64,
    pub steps: u64,
    pub rollbacks: u64,
    pub cpu_s: f64,
}

/// One throw: the ball at `speed` at `target`, steps of `dt`, the scene's `kernel`.
pub fn run_cell(kernel: f64, target: Target, speed: f64, dt: f64) -> Result<TunnelCell, CliError> {
    let half = 0.5 * target.thickness();
    // From the near surface (a target ball's: its own radius before its centre).
    let near = match target {
        Target::Ball => RADIUS,
        _ => half,
    };
    let start = near + GAP + RADIUS;
    let ball = |name: &str, position: [f64; 3], v0: Option<(&str, f64)>| BodySpec {
        floating: true,
        urdf_text: Some(BALL.into()),
        position,
        v0: v0.map(|(k, v)| (k.to_string(), v)).into_iter().collect(),
        ..BodySpec::new(name, format!("{name}.urdf"))
    };
    // Along +x at a wall, plate or ball (the near face at x = −near), along −z at the ground.
    let (bodies, obstacles) = match target {
        Target::Wall(t) => {
            let mut o = ObstacleSpec::new("wall", ObstacleKind::Box, [0.0; 3]);
            o.size = Some([t, 1.0, 1.0]);
            let thrown = ball("ball", [-start, 0.0, 0.0], Some(("base_vx", speed)));
            (vec![thrown], vec![o])
        }
        Target::Ground => {
            let thrown = ball("ball", [0.0, 0.0, start], Some(("base_vz", -speed)));
            let ground = ObstacleSpec::new("ground", ObstacleKind::Plane, [0.0; 3]);
            (vec![thrown], vec![ground])
        }
        Target::Plate(t) => {
            let plate = BodySpec {
                urdf_text: Some(PLATE.replace("{T}", &t.to_string())),
                ..BodySpec::new("plate", "plate.urdf")
            };
            let thrown = ball("ball", [-start, 0.0, 0.0], Some(("base_vx", speed)));
            (vec![thrown, plate], Vec::new())
        }
        Target::Ball => {
            let thrown = ball("ball", [-start, 0.0, 0.0], Some(("base_vx", speed)));
            (vec![thrown, ball("target", [0.0; 3], None)], Vec::new())
        }
    };
    let duration = (GAP + RADIUS + 2.0 * near + BEYOND) / speed;
    let scene = SceneFile {
        dt,
        duration,
        gravity: [0.0; 3],
        kernel,
        bodies,
        obstacles,
        ..SceneFile::default()
    };
    let mut w = World::new(&scene)?;
    let t0 = super::thread_cpu_s();
    let mut fate = None;
    while w.t < duration - 1e-12 {
        if w.step().is_err() {
            fate = Some(Fate::Diverged);
            break;
        }
    }
    let q = &w.bodies[0].now.state.q;
    // Depth of the centre past the near surface, along the throw; past a ball's centre, which
    // has moved (a target ball is passed through when the thrown one ends beyond it).
    let depth = match target {
        Target::Wall(_) | Target::Plate(_) => q[0] + half,
        Target::Ground => -q[2],
        Target::Ball => q[0] - w.bodies[1].now.state.q[0],
    };
    let fate = fate.unwrap_or(if !depth.is_finite() {
        Fate::Diverged
    } else if depth <= 0.0 {
        Fate::Held
    } else if depth <= 2.0 * half {
        Fate::Inside
    } else {
        Fate::PassedThrough
    });
    Ok(TunnelCell {
        kernel,
        target,
        speed,
        dt,
        fate,
        depth,
        steps: w.stats.steps,
        rollbacks: w.stats.rollbacks,
        cpu_s: super::thread_cpu_s() - t0,
    })
}

fn csv(cells: &[TunnelCell]) -> String {
    let mut s =
        String::from("kernel,target,wall_m,speed_m_s,dt_s,outcome,depth_m,steps,rollbacks,cpu_s\n");
    for c in cells {
        let wall = match c.target {
            Target::Wall(t) | Target::Plate(t) => format!("{t:e}"),
            Target::Ground | Target::Ball => String::new(),
        };
        s.push_str(&format!(
            "{},{},{wall},{:e},{:e},{},{:e},{},{},{:e}\n",
            c.kernel,
            c.target.name(),
            c.speed,
            c.dt,
            c.fate.name(),
            c.depth,
            c.steps,
            c.rollbacks,
            c.cpu_s
        ));
    }
    s
}

/// The panel's axes, checked: speeds, targets, kernels.
pub fn check_args(a: &StabilityArgs) -> Result<(Vec<f64>, Vec<Target>, Vec<f64>), CliError> {
    let speeds = parse_values("tunnel-speed", &a.tunnel_speed)?;
    let walls = parse_values("wall", &a.wall)?;
    let mut targets: Vec<Target> = Vec::new();
    for kind in &a.tunnel_targets {
        match kind.as_str() {
            "walls" => targets.extend(walls.iter().map(|&t| Target::Wall(t))),
            "ground" => targets.push(Target::Ground),
            // The walls' thicknesses as bodies, and a body that moves.
            "plates" => targets.extend(walls.iter().map(|&t| Target::Plate(t))),
            "ball" => targets.push(Target::Ball),
            other => {
                return Err(anyhow!(
                    "--tunnel-targets: '{other}' is not a target (walls, ground, plates, ball)"
                )
                .into())
            }
        }
    }
    if targets.is_empty() {
        return Err(anyhow!("--tunnel-targets: empty: give walls, ground, plates or ball").into());
    }
    // No kernel, the scene default's, and the map's `--kernel` (each once).
    let mut kernels = vec![0.0];
    let scene_default = SceneFile::default().kernel;
    for k in [scene_default, a.kernel] {
        if !kernels.contains(&k) {
            kernels.push(k);
        }
    }
    Ok((speeds, targets, kernels))
}

/// Runs the panel and writes `stability_tunnel.{csv,svg,png}` into `a.out`.
pub fn run(
    a: &StabilityArgs,
    (speeds, targets, kernels): &(Vec<f64>, Vec<Target>, Vec<f64>),
    dts: &[f64],
) -> Result<(), CliError> {
    let total = kernels.len() * targets.len() * speeds.len() * dts.len();
    let bar = indicatif::ProgressBar::new(total as u64);
    let mut cells = Vec::with_capacity(total);
    for &k in kernels {
        for &target in targets {
            for &speed in speeds {
                for &dt in dts {
                    cells.push(run_cell(k, target, speed, dt)?);
                    bar.inc(1);
                }
            }
        }
    }
    bar.finish_and_clear();
    let index = |f: Fate| match f {
        Fate::Held => 0u8,
        Fate::Inside => 1,
        Fate::PassedThrough => 2,
        Fate::Diverged => 3,
    };
    let scene_default = SceneFile::default().kernel;
    let row_name = |k: f64| {
        if k == 0.0 {
            "no kernel".to_string()
        } else if k == scene_default {
            format!("kernel {k} (scene default)")
        } else {
            format!("kernel {k}")
        }
    };
    let map = HeatMap {
        title: "A 1 kg ball thrown at a wall, the ground, a plate or a ball: held or tunnelled"
            .into(),
        x_label: "impact speed, m/s".into(),
        y_label: "step, s".into(),
        xs: speeds.to_vec(),
        ys: dts.to_vec(),
        rows: kernels.iter().map(|&k| row_name(k)).collect(),
        cols: targets.iter().map(|t| t.name()).collect(),
        cells: cells.iter().map(|c| index(c.fate)).collect(),
        legend: vec![
            ("held".into(), (44, 160, 44)),
            ("inside".into(), (255, 127, 14)),
            ("passed through".into(), (148, 103, 189)),
            ("diverged (NaN)".into(), (214, 39, 40)),
        ],
        curve_label: String::new(),
        curves: vec![None; kernels.len()],
    };
    let files = vec![
        ("stability_tunnel.csv".to_string(), csv(&cells)),
        (
            "stability_tunnel.svg".to_string(),
            plot::svg(&map).map_err(|e| anyhow!(e))?,
        ),
    ];
    let drawn = vec![("stability_tunnel.png".to_string(), plot::png(&map, &a.out)?)];
    plot::write_all(&a.out, &files, drawn)?;
    println!(
        "{} throws: speed {:e}…{:e} m/s × step {:e}…{:e} s × {} targets × {} kernels",
        cells.len(),
        speeds[0],
        speeds[speeds.len() - 1],
        dts[0],
        dts[dts.len() - 1],
        targets.len(),
        kernels.len()
    );
    println!(
        "  {:<28} {:<14} {:>5} {:>7} {:>8} {:>9}",
        "kernel", "target", "held", "inside", "through", "diverged"
    );
    for &k in kernels {
        for &t in targets {
            let mine: Vec<&TunnelCell> = (cells.iter())
                .filter(|c| c.kernel == k && c.target == t)
                .collect();
            let count = |f: Fate| mine.iter().filter(|c| c.fate == f).count();
            println!(
                "  {:<28} {:<14} {:>5} {:>7} {:>8} {:>9}",
                row_name(k),
                t.name(),
                count(Fate::Held),
                count(Fate::Inside),
                count(Fate::PassedThrough),
                count(Fate::Diverged)
            );
        }
    }
    println!(
        "wrote {} (stability_tunnel.csv, stability_tunnel.svg, stability_tunnel.png)",
        a.out.display()
    );
    Ok(())
}
