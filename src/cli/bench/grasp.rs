//! `soft_skin bench grasp`: a grasp scene run to its end: how far the held object rose, how far
//! it moved against the hand while held (the slip), and what the run cost; with
//! `--frictionless` the same scene with the hand's and the object's friction set to zero, the
//! control (nothing then carries the object; the table keeps its own).

use super::*;
use crate::sim::world::World;

#[derive(Args, Debug)]
pub struct GraspArgs {
    /// The scene (the bundled grasp by default: run from the checkout).
    #[arg(long, default_value = "urdf/panda_grasp.scene.toml")]
    pub scene: PathBuf,
    /// The hand, `body/link`: the slip is measured in its frame.
    #[arg(long, default_value = "panda/panda_hand")]
    pub hand: String,
    /// The held object, `body/link`.
    #[arg(long, default_value = "box/box")]
    pub object: String,
    /// When the hold begins, s (the bundled scene's lift ends at 1.5 s); it ends with the scene.
    #[arg(long, default_value_t = 1.5)]
    pub hold_from: f64,
    /// The hand's body and the object's body frictionless (their `friction` and every table of
    /// their coating files set to 0; the obstacles keep theirs).
    #[arg(long)]
    pub frictionless: bool,
    /// One JSON object instead of the lines.
    #[arg(long)]
    pub json: bool,
}

/// What a grasp run gave.
#[derive(Clone, Copy, Debug)]
pub struct GraspRun {
    /// The object's rise from its start to the end, m.
    pub rise: f64,
    /// The largest distance over the hold of the object's origin from where it was in the
    /// hand's frame when the hold began, m.
    pub slip: f64,
    pub steps: u64,
    pub rollbacks: u64,
    pub forced: u64,
    /// Thread CPU seconds of the stepping, and simulated seconds per CPU second.
    pub cpu_s: f64,
    pub realtime_factor: f64,
}

/// `(body, frame)` of `body/link` in `w`.
fn find(w: &World, what: &str, arg: &str) -> Result<(usize, usize), CliError> {
    let (body, link) = what
        .split_once('/')
        .ok_or_else(|| anyhow::anyhow!("--{arg} {what}: expected body/link"))?;
    let bi = w
        .bodies
        .iter()
        .position(|b| b.name == body)
        .ok_or_else(|| anyhow::anyhow!("--{arg} {what}: no body '{body}' in the scene"))?;
    let fi = w.bodies[bi]
        .model
        .frames
        .iter()
        .position(|f| f.name == link)
        .ok_or_else(|| anyhow::anyhow!("--{arg} {what}: body '{body}' has no link '{link}'"))?;
    Ok((bi, fi))
}

/// The scene with the friction of the bodies named in `bodies` zeroed: theirs and their coating
/// files' (every table).
fn without_friction(scene: &mut SceneFile, bodies: &[&str]) -> Result<(), CliError> {
    for b in scene
        .bodies
        .iter_mut()
        .filter(|b| bodies.contains(&b.name.as_str()))
    {
        b.friction = 0.0;
        b.static_friction = None;
        let mut file = match (&b.coating_settings, &b.coating) {
            (Some(c), _) => c.clone(),
            (None, Some(p)) => CoatingFile::read(p).map_err(|e| anyhow::anyhow!("{e}"))?,
            (None, None) => continue,
        };
        for t in std::iter::once(&mut file.defaults).chain(file.links.values_mut()) {
            t.friction = t.friction.map(|_| 0.0);
            t.static_friction = t.static_friction.map(|_| 0.0);
        }
        b.coating_settings = Some(file);
    }
    Ok(())
}

/// Runs `scene` to its end, the slip measured from `hold_from`.
pub fn run_grasp(
    scene: &SceneFile,
    hand: &str,
    object: &str,
    hold_from: f64,
) -> Result<GraspRun, CliError> {
    let mut w = World::new(scene)?;
    let (hb, hf) = find(&w, hand, "hand")?;
    let (ob, of) = find(&w, object, "object")?;
    let at = |w: &World| {
        let (h, o) = (w.bodies[hb].frame_pose(hf), w.bodies[ob].frame_pose(of));
        (o.trans, h.rot.transpose() * (o.trans - h.trans))
    };
    let (start, _) = at(&w);
    let mut held = None;
    let mut slip: f64 = 0.0;
    let t0 = thread_cpu_s();
    while w.t < scene.duration - 1e-9 {
        w.step_at_most(scene.duration - w.t)?;
        if w.t >= hold_from {
            let (_, rel) = at(&w);
            let r0 = *held.get_or_insert(rel);
            slip = slip.max((rel - r0).norm());
        }
    }
    let cpu_s = thread_cpu_s() - t0;
    let (end, _) = at(&w);
    Ok(GraspRun {
        rise: end.z - start.z,
        slip,
        steps: w.stats.steps,
        rollbacks: w.stats.rollbacks,
        forced: w.stats.forced,
        cpu_s,
        realtime_factor: scene.duration / cpu_s.max(1e-12),
    })
}

pub fn grasp(a: GraspArgs) -> Result<(), CliError> {
    let mut scene = SceneFile::read(&a.scene)?;
    if !(a.hold_from >= 0.0 && a.hold_from < scene.duration) {
        return Err(anyhow::anyhow!(
            "--hold-from {}: must be within the scene's duration (0 to {} s)",
            a.hold_from,
            scene.duration
        )
        .into());
    }
    if a.frictionless {
        let body = |s: &str| {
            s.split_once('/')
                .map_or(String::new(), |(b, _)| b.to_string())
        };
        let (h, o) = (body(&a.hand), body(&a.object));
        without_friction(&mut scene, &[&h, &o])?;
    }
    let r = run_grasp(&scene, &a.hand, &a.object, a.hold_from)?;
    if a.json {
        println!(
            "{}",
            serde_json::json!({
                "scene": a.scene.display().to_string(),
                "frictionless": a.frictionless,
                "hold_from_s": a.hold_from,
                "hold_to_s": scene.duration,
                "rise_m": r.rise,
                "slip_m": r.slip,
                "steps": r.steps,
                "nominal_steps": (scene.duration / scene.dt).round(),
                "rollbacks": r.rollbacks,
                "forced": r.forced,
                "cpu_s": r.cpu_s,
                "realtime_factor": r.realtime_factor,
            })
        );
    } else {
        println!(
            "{}{}: {} rose {:.2} mm; slipped at most {:.4} mm against {} from {} s to {} s",
            a.scene.display(),
            if a.frictionless {
                " (frictionless)"
            } else {
                ""
            },
            a.object,
            r.rise * 1e3,
            r.slip * 1e3,
            a.hand,
            a.hold_from,
            scene.duration
        );
        println!(
            "{} steps for {} nominal ({} rollbacks, {} forced), {:.3} s CPU, real-time factor {:.2}",
            r.steps,
            (scene.duration / scene.dt).round(),
            r.rollbacks,
            r.forced,
            r.cpu_s,
            r.realtime_factor
        );
    }
    Ok(())
}
