//! `bench lod`: the level of detail on against off, on one scene.

use super::*;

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
                .map_err(|e| crate::cli::runtime_error(e.into()))?;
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
            let lengths: Vec<&[f64]> = w
                .bodies
                .iter()
                .map(|b| &b.now.state.flesh.length[..])
                .collect();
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
                .flat_map(|b| b.now.state.q.iter().copied())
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
pub(super) fn lod(a: LodArgs) -> Result<(), CliError> {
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
