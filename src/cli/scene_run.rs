//! `soft_skin simulate --scene FILE`: the collision + skeleton loop over a scene.

use super::csv::fmt_f64;
use super::simulate::SimulateArgs;
use super::{runtime_error, warn_all, CliError};
use crate::ros::session::Session;
use crate::sim::world::{Totals, World};
use anyhow::Context;
use serde_json::json;
use std::io::Write;
use std::path::Path;

pub fn run(scene: &Path, a: &SimulateArgs) -> Result<(), CliError> {
    let mut world = World::from_scene(scene)?;
    warn_all(&world.warnings);
    // Only a recording shows the skin: without one its shape is not followed (the same joint
    // trajectories, bit for bit).
    world.options.skin_shape = a.record.is_some();
    let duration = a.duration.unwrap_or(world.duration);
    if !(duration >= 0.0) || !duration.is_finite() {
        return Err(anyhow::anyhow!("--duration must be ≥ 0 s, got {duration}").into());
    }
    let dt = world.options.dt;
    let every = a.output_every.max(1e-12);
    let mut out = match &a.csv {
        Some(p) => {
            let f = std::fs::File::create(p)
                .with_context(|| format!("cannot create {}", p.display()))?;
            let mut w = std::io::BufWriter::new(f);
            writeln!(w, "{}", csv_header(&world))?;
            Some(w)
        }
        None => None,
    };
    let (mut rec, stride) = recording(a, every)?;
    let mut rows_written = 0u64;
    let mut buf = ryu::Buffer::new();
    let start = world.totals();
    let mut e_max = start.energy;
    let t0 = std::time::Instant::now();
    let bar = progress_bar(duration);
    let mut bar_shown = false;
    let mut row =
        |world: &mut World, w: &mut Option<std::io::BufWriter<std::fs::File>>, rec: &mut Rec| {
            let tot = world.totals();
            e_max = e_max.max(tot.energy);
            if let Some((r, o)) = rec.as_mut() {
                if rows_written % stride == 0 {
                    o.write(r, world)?;
                }
            }
            rows_written += 1;
            if let Some(w) = w.as_mut() {
                write_row(w, world, tot.energy, &mut buf)?;
            }
            Ok::<(), anyhow::Error>(())
        };
    // No inputs: the scene on its own, through the node's and replay's stepping driver.
    let mut session = Session::new(world, f64::INFINITY);
    row(&mut session.world, &mut out, &mut rec)?;
    let mut next_row = 1u64;
    // Time ends on the duration and on every output time exactly: steps are shortened to land
    // there.
    while !session.reached(duration) {
        let next_t = (next_row as f64 * every).min(duration);
        if let Err(e) = session.advance_to(next_t, next_t) {
            if let Some(w) = out.as_mut() {
                w.flush()?;
            }
            // The recording is closed properly: it ends with the last good state.
            if let Some((r, _)) = rec.take() {
                r.finish().map_err(anyhow::Error::from)?;
            }
            return Err(runtime_error(anyhow::anyhow!(
                "{e} (try a smaller dt or dt_min)"
            )));
        }
        if session.world.stats.steps % 256 == 0 {
            if !bar_shown && t0.elapsed().as_secs_f64() > 2.0 {
                bar.set_draw_target(indicatif::ProgressDrawTarget::stderr());
                bar_shown = true;
            }
            bar.set_position((session.world.t * 1e3) as u64);
        }
        if session.reached(next_t) {
            row(&mut session.world, &mut out, &mut rec)?;
            next_row += 1;
        }
    }
    let world = session.world;
    bar.finish_and_clear();
    if let Some(w) = out.as_mut() {
        w.flush()?;
    }
    if let Some((r, _)) = rec.take() {
        r.finish().map_err(anyhow::Error::from)?;
    }
    let wall = t0.elapsed().as_secs_f64();
    let end = world.totals();
    let simulated = world.t;
    let st = world.stats;
    let (dt_lo, dt_hi) = st.dt_range(dt);
    println!(
        "{} steps ({} rollbacks, dt {}…{} s) over {simulated} s, max {} contacts, max penetration \
         {:.2} mm; {wall:.3} s wall, real-time factor {:.2}",
        st.steps,
        st.rollbacks,
        dt_lo,
        dt_hi,
        st.max_contacts,
        st.max_penetration * 1e3,
        simulated / wall.max(1e-9)
    );
    if let Some(p) = &a.summary {
        let timing = (wall, simulated / wall.max(1e-9));
        let summary = summary_json(&world, (&start, &end, e_max), (dt_lo, dt_hi), timing);
        std::fs::write(p, serde_json::to_string_pretty(&summary)?)
            .with_context(|| format!("cannot write {}", p.display()))?;
    }
    Ok(())
}

type Rec = Option<(
    crate::ros::record::Recorder,
    crate::ros::outputs::RecordedOutputs,
)>;

/// `--record`: the recorder and every how many output rows it records (the stride must make
/// `--record-every` a whole multiple of `--output-every`).
fn recording(a: &SimulateArgs, every: f64) -> Result<(Rec, u64), CliError> {
    let stride = (a.record_every / every).round();
    if a.record.is_some() && !(stride >= 1.0 && (stride * every - a.record_every).abs() < 1e-9) {
        return Err(anyhow::anyhow!(
            "--record-every {} s must be a positive multiple of --output-every {} s",
            a.record_every,
            every
        )
        .into());
    }
    let rec = match &a.record {
        Some(p) => {
            let mut r = crate::ros::record::Recorder::create(p).map_err(anyhow::Error::from)?;
            let o =
                crate::ros::outputs::RecordedOutputs::new(&mut r).map_err(anyhow::Error::from)?;
            Some((r, o))
        }
        None => None,
    };
    Ok((rec, stride.max(1.0) as u64))
}

/// A progress bar in simulated ms, hidden until shown (on a terminal only, once a run has
/// taken more than two seconds).
fn progress_bar(duration: f64) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::hidden();
    bar.set_length((duration * 1e3).round() as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} ms simulated, {eta} left")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}

/// The CSV's columns: `t`, each body's `q_` and `v_` (prefixed `<body>/` when there are
/// several), then contacts, the net vertical contact force and the energy.
fn csv_header(world: &World) -> String {
    let several = world.bodies.len() > 1;
    let mut header = vec!["t".to_string()];
    for b in &world.bodies {
        let pre = if several {
            format!("{}/", b.name)
        } else {
            String::new()
        };
        header.extend(b.model.q_names().iter().map(|n| format!("{pre}q_{n}")));
        header.extend(b.model.v_names().iter().map(|n| format!("{pre}v_{n}")));
    }
    header.extend(["contacts", "contact_force_z", "energy"].map(String::from));
    header.join(",")
}

/// One CSV row of the world now (shortest round-trip numbers).
fn write_row(
    w: &mut impl Write,
    world: &World,
    energy: f64,
    buf: &mut ryu::Buffer,
) -> std::io::Result<()> {
    write!(w, "{}", fmt_f64(world.t, buf))?;
    for b in &world.bodies {
        for x in b.now.state.q.iter().chain(b.now.state.v.iter()) {
            write!(w, ",{}", fmt_f64(*x, buf))?;
        }
    }
    let fz: f64 = world.contacts.iter().map(|c| c.force.z).sum();
    write!(
        w,
        ",{},{}",
        world.contacts.len() + world.flesh_contacts.len(),
        fmt_f64(fz, buf)
    )?;
    writeln!(w, ",{}", fmt_f64(energy, buf))
}

/// `--summary`: the run's counters, energies (start, end, max), momenta, the final state by
/// name, and (`timing`) wall seconds and the real-time factor.
fn summary_json(
    world: &World,
    (start, end, e_max): (&Totals, &Totals, f64),
    (dt_lo, dt_hi): (f64, f64),
    timing: (f64, f64),
) -> serde_json::Value {
    let st = world.stats;
    let bodies: serde_json::Map<String, serde_json::Value> = world
        .bodies
        .iter()
        .map(|b| {
            let named = |names: Vec<String>, values: &nalgebra::DVector<f64>| {
                names
                    .into_iter()
                    .zip(values.iter())
                    .map(|(n, x)| (n, json!(x)))
                    .collect::<serde_json::Map<_, _>>()
            };
            let (q, v) = (&b.now.state.q, &b.now.state.v);
            let body =
                json!({ "q": named(b.model.q_names(), q), "v": named(b.model.v_names(), v) });
            (b.name.clone(), body)
        })
        .collect();
    let m = |t: &Totals| {
        json!([
            t.linear.x,
            t.linear.y,
            t.linear.z,
            t.angular.x,
            t.angular.y,
            t.angular.z
        ])
    };
    json!({
        "steps": st.steps,
        "rollbacks": st.rollbacks,
        "forced_steps": st.forced,
        "kernel_impulses": st.kernel_impulses,
        "onset_impulses": st.onset_impulses,
        "joint_limit_stops": st.limit_stops,
        "dt_min": dt_lo,
        "dt_max": dt_hi,
        "max_penetration_m": st.max_penetration,
        "max_contacts": st.max_contacts,
        "max_flesh_contacts": st.max_flesh_contacts,
        // The flesh's free updates (none when the skin's shape is not followed).
        "cylinder_updates": st.cylinder_updates,
        "energy_start": start.energy,
        "energy_end": end.energy,
        "energy_max": e_max,
        "wall_s": timing.0,
        "realtime_factor": timing.1,
        "momentum_start": m(&start),
        "momentum_end": m(&end),
        "bodies": bodies,
    })
}
