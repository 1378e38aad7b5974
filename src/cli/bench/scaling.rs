//! `bench scaling`: time per step against samples, obstacles and bodies, with the fitted
//! exponents.

use super::*;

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

pub(super) fn scaling(a: ScalingArgs) -> Result<(), CliError> {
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
    let mut rows = Vec::new();
    let mut series: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    let mut sweep = |name: &str, counts: Vec<usize>, make: &dyn Fn(usize) -> SceneFile| {
        let mut pts = Vec::new();
        for n in counts {
            let scene = make(n);
            let steps = (2_000_000 / n.max(1)).clamp(20, 400);
            let (ns, contacts) = scene_step_cost(&scene, steps)
                .map_err(|e| crate::cli::runtime_error(e.context(format!("{name} = {n}"))))?;
            println!("scaling {name}={n} step_ns={ns:.0} contacts={contacts:.1}");
            rows.push(format!("{name},{n},{ns:.0},{contacts:.1}"));
            pts.push((n as f64, ns));
        }
        let slope = loglog_slope(&pts);
        println!("exponent_{name}={slope:.2}");
        series.push((format!("{name} (exponent {slope:.2})"), pts));
        Ok::<(), CliError>(())
    };
    sweep("samples", decades(100, a.max_samples), &samples_scene)?;
    sweep("obstacles", decades(1, a.max_obstacles), &obstacles_scene)?;
    // Skittles (the paper's, four elements each) standing on the ground, 0.3 m apart.
    let counts: Vec<usize> = [1, 2, 5, 10, 20, 50, 100, 200, 500]
        .into_iter()
        .filter(|&n| n <= a.max_bodies)
        .collect();
    sweep("bodies", counts, &bodies_scene)?;
    drop(sweep);
    if let Some(p) = &a.chart {
        write_chart(p, series)?;
    }
    if let Some(p) = &a.csv {
        let mut text = String::from("sweep,count,step_ns,contacts\n");
        for r in &rows {
            text += r;
            text.push('\n');
        }
        std::fs::write(p, text)
            .with_context(|| format!("cannot write {}", p.display()))
            .map_err(crate::cli::runtime_error)?;
    }
    Ok(())
}

/// 1, 10, 100 … from `first` up to `max`.
fn decades(first: usize, max: usize) -> Vec<usize> {
    let mut counts = Vec::new();
    let mut n = first;
    while n <= max {
        counts.push(n);
        n *= 10;
    }
    counts
}

/// A grid coordinate as the scene files of this sweep wrote it (3 decimals).
fn mm(x: f64) -> f64 {
    format!("{x:.3}").parse::<f64>().unwrap_or(x)
}

fn ground() -> ObstacleSpec {
    ObstacleSpec::new("ground", ObstacleKind::Plane, [0.0; 3])
}

/// The bundled 2 kg block, floating, settled for 0.4 s on the ground: it rests on a patch.
fn block_scene(coating: CoatingFile, extra: Vec<ObstacleSpec>) -> SceneFile {
    SceneFile {
        adaptive: false,
        bodies: vec![BodySpec {
            floating: true,
            coating_settings: Some(coating),
            position: [0.0, 0.0, 0.05],
            ..bundled::body("block", bundled::BLOCK)
        }],
        obstacles: [vec![ground()], extra].concat(),
        ..SceneFile::default()
    }
}

/// The block coated with `n` samples: rings × samples = n, about square.
fn samples_scene(n: usize) -> SceneFile {
    let rings = ((n as f64).sqrt() * 0.8).round().max(2.0) as usize;
    let per = n / rings;
    let mut coating = CoatingFile::default();
    coating.defaults.rings = Some(rings);
    coating.defaults.samples = Some(per);
    block_scene(coating, Vec::new())
}

/// The block among `n` spheres on a 0.3 m grid (the first under its edge, in contact).
fn obstacles_scene(n: usize) -> SceneFile {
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
    block_scene(CoatingFile::default(), extra)
}

/// `n` skittles standing on the ground on a 0.3 m grid.
fn bodies_scene(n: usize) -> SceneFile {
    let side = (n as f64).sqrt().ceil() as usize;
    SceneFile {
        adaptive: false,
        obstacles: vec![ground()],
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
}

/// The three sweeps on one log-log chart: `p` (SVG) and a PNG beside it.
fn write_chart(p: &Path, series: Vec<(String, Vec<(f64, f64)>)>) -> Result<(), CliError> {
    let chart = crate::cli::plot::Chart {
        title: "time per step against scene size (fitted log-log exponents)".into(),
        x_label: "samples / obstacles / bodies".into(),
        y_label: "ns per step (median)".into(),
        series: series
            .into_iter()
            .map(|(name, points)| crate::cli::plot::Series {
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
    let svg = crate::cli::plot::svg(&chart).map_err(|e| anyhow::anyhow!(e))?;
    let png = crate::cli::plot::png(&chart, dir)?;
    crate::cli::plot::write_all(dir, &[(name("svg"), svg)], vec![(name("png"), png)])?;
    println!(
        "wrote {} and {}",
        p.display(),
        p.with_extension("png").display()
    );
    Ok(())
}
