//! `bench outputs`: what building, encoding and recording the node's outputs cost.

use super::*;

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

/// `bench outputs`: thread CPU time of building and encoding the messages, and of recording
/// them, beside the physics step they ride on.
pub(super) fn outputs(a: OutputsArgs) -> Result<(), CliError> {
    use crate::ros::msg::to_cdr;
    use crate::ros::outputs::{RecordedOutputs, SkinSource, Snapshot};
    if a.steps < 100 || !(a.warmup >= 0.0) {
        return Err(anyhow::anyhow!("--steps must be ≥ 100 and --warmup ≥ 0").into());
    }
    let mut world = warmed_up(&a.scene, a.warmup)?;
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
            .map(|b| &b.now.state.flesh.length[..])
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
        world
            .step()
            .map_err(|e| crate::cli::runtime_error(e.into()))?;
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
                .map(|b| &b.now.state.flesh.length[..])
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
    let e = |e: crate::ros::msg::CdrError| anyhow::anyhow!(e);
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
