//! `bench step`: a whole step and each stage (from the pipeline's own timers), and MuJoCo's
//! `mj_step` on the same scene.

use super::*;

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

/// Median thread-CPU ns of a whole step (with the adaptive rule's save and check) and of each
/// stage, over `a.steps` steps each, after a warm-up in simulated time.
pub(super) fn step(a: StepArgs) -> Result<(), CliError> {
    if a.steps == 0 || !(a.warmup >= 0.0) {
        return Err(anyhow::anyhow!("--steps must be ≥ 1 and --warmup ≥ 0").into());
    }
    let mut world = warmed_up(&a.scene, a.warmup)?;
    let mut whole = Vec::with_capacity(a.steps);
    let mut contacts = 0usize;
    let start = world.stats;
    for _ in 0..a.steps {
        let (t0, h0) = (thread_cpu_s(), world.stats.helper_cpu_ns);
        world
            .step()
            .map_err(|e| crate::cli::runtime_error(e.into()))?;
        // With `threads = 2`, the CPU of the flesh tests on the other threads too.
        let helper = (world.stats.helper_cpu_ns - h0) as f64;
        whole.push((thread_cpu_s() - t0) * 1e9 + helper);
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
        world
            .step()
            .map_err(|e| crate::cli::runtime_error(e.into()))?;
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
    // The share of flesh-against-flesh tests that used facets kept from an earlier step.
    let st = &world.stats;
    let (k, g) = (
        st.facets_kept - start.facets_kept,
        st.facets_gathered - start.facets_gathered,
    );
    let kept = k as f64 / (k + g).max(1) as f64;
    println!(
        "step_ns={:.0} samples={samples} contacts={:.1} rollbacks={rollbacks} {} \
         response_and_aba_ns={:.0} facets_kept={kept:.3}",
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
            crate::cli::runtime_error(anyhow::anyhow!(
                "--mujoco: cannot run {}: {e} (pip install mujoco==3.3.2 into target/venv, as \
                 .ci/run does, or pass --python)",
                python.display()
            ))
        })?;
    let text = String::from_utf8_lossy(&out.stdout);
    if !out.status.success() {
        return Err(crate::cli::runtime_error(anyhow::anyhow!(
            "--mujoco: {} failed: {}",
            script.display(),
            String::from_utf8_lossy(&out.stderr).trim()
        )));
    }
    print!("{text}");
    text.split_whitespace()
        .find_map(|w| w.strip_prefix("mj_step_ns=")?.parse::<f64>().ok())
        .ok_or_else(|| {
            crate::cli::runtime_error(anyhow::anyhow!("--mujoco: no mj_step_ns in: {text}"))
        })
}
