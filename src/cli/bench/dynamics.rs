//! `bench dynamics` (ABA, RNEA, CRBA, an RK4 step at a fixed random or Pinocchio state, timed
//! like Pinocchio's anchor `../shared/anchors/pin_bench.sh`) and `bench flesh`.

use super::*;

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

pub(super) fn dynamics(a: DynamicsArgs) -> Result<(), CliError> {
    if a.calls == 0 || a.repeats == 0 {
        return Err(anyhow::anyhow!("--calls and --repeats must be ≥ 1").into());
    }
    let model = load_model(&a.urdf, false, a.floating_base, &a.package_path, false)?;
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

pub(super) fn flesh(a: FleshArgs) -> Result<(), CliError> {
    use crate::flesh::coating::coat;
    use crate::flesh::{FreeUpdate, SkinMesh, SkinResolution, Tessellator};
    if a.steps == 0 || a.repeats == 0 {
        return Err(anyhow::anyhow!("--steps and --repeats must be ≥ 1").into());
    }
    let mut model = load_model(&a.urdf, false, false, &a.package_path, false)?;
    // Coating: median of a few runs (it is a one-off cost, timed on the wall clock).
    let mut coat_ms = Vec::new();
    let mut coated = None;
    for _ in 0..a.repeats {
        let t0 = std::time::Instant::now();
        let c = coat(&model, None, Default::default())?;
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
