//! `soft_skin coat`: coat a URDF with flesh and report what was made.

use super::simulate::load_model;
use super::{warn_all, CliError};
use crate::dynamics::kinematics::rest_frame_poses;
use crate::flesh::coating::{coat, fidelity, CoatingFile};
use crate::flesh::mesh_io::write_mesh;
use crate::flesh::{SkinMesh, SkinResolution, Surface, Tessellator};
use crate::model::Model;
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct CoatArgs {
    #[arg(long, value_name = "FILE")]
    pub urdf: PathBuf,
    /// Per-link overrides (TOML: `[defaults]` and `[links.NAME]` tables).
    #[arg(long, value_name = "FILE")]
    pub coating: Option<PathBuf>,
    #[arg(long, value_name = "DIR")]
    pub package_path: Vec<PathBuf>,
    /// Refuse a URDF that is otherwise repaired with a warning (an inertia tensor that is not
    /// positive semi-definite, a massless link on a movable joint).
    #[arg(long)]
    pub strict: bool,
    /// Which link pairs may touch, and so must not overlap at rest: non-adjacent (a link and its
    /// parent may overlap, the scene default), all, none (as the scene's `self_collision`).
    #[arg(long, default_value = "non-adjacent", value_name = "PAIRS")]
    pub self_collision: crate::model::SelfCollision,
    /// MoveIt's SRDF of the robot: its `<disable_collisions>` pairs may overlap at rest.
    #[arg(long, value_name = "FILE")]
    pub srdf: Option<PathBuf>,
    /// Write the tessellated skin of the whole robot at rest (.stl, .obj or .ply).
    #[arg(long, value_name = "OUT")]
    pub mesh: Option<PathBuf>,
    /// Skin vertices per B-spline span (around and along).
    #[arg(long, default_value_t = 2, value_name = "N")]
    pub skin_resolution: usize,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// The skin of every element at rest, in the world frame, as one mesh.
pub fn rest_skin(model: &Model, res: SkinResolution) -> SkinMesh {
    let world = rest_frame_poses(model);
    let mut all = SkinMesh::default();
    let mut one = SkinMesh::default();
    let mut tess = Tessellator::default();
    for e in &model.flesh.elements {
        // A link with an automatic resolution: its coarse flesh, as at the start.
        if matches!(e.variant, crate::flesh::element::Variant::Fine(_)) {
            continue;
        }
        one.clear();
        tess.tessellate(
            &Surface {
                element: e,
                lengths: &e.rest,
            },
            res,
            &mut one,
        );
        let p = world[e.frame];
        let base = all.vertices.len() as u32;
        all.vertices
            .extend(one.vertices.iter().map(|v| p.transform_point(v)));
        all.normals.extend(one.normals.iter().map(|n| p.rot * n));
        all.triangles
            .extend(one.triangles.iter().map(|t| t.map(|i| i + base)));
    }
    all
}

pub fn run(a: CoatArgs) -> Result<(), CliError> {
    if a.skin_resolution == 0 {
        return Err(anyhow::anyhow!("--skin-resolution must be at least 1").into());
    }
    let mut model = load_model(&a.urdf, false, false, &a.package_path, a.strict)?;
    let file = a.coating.as_deref().map(CoatingFile::read).transpose()?;
    if let Some(srdf) = &a.srdf {
        let pairs = crate::model::read_srdf(srdf)?;
        model.disable_collisions(&pairs, &srdf.display().to_string())?;
    }
    let started = std::time::Instant::now();
    let coated = coat(&model, file.as_ref(), a.self_collision)?;
    let coat_s = started.elapsed().as_secs_f64();
    warn_all(&coated.warnings);
    model.flesh = coated.flesh;
    let r = &coated.report;
    let res = SkinResolution {
        around: a.skin_resolution,
        along: a.skin_resolution,
    };
    if let Some(out) = &a.mesh {
        let skin = rest_skin(&model, res);
        write_mesh(out, &skin.vertices, &skin.triangles)?;
        eprintln!(
            "wrote the rest-pose skin ({} vertices, {} triangles) to {}",
            skin.vertices.len(),
            skin.triangles.len(),
            out.display()
        );
    }
    let (per_link, robot) = fidelity(&model, res);
    if a.json {
        let mut v = serde_json::to_value(r)?;
        v["coating_s"] = serde_json::json!(coat_s);
        v["fidelity_mm"] = serde_json::to_value(robot)?;
        for l in v["links"].as_array_mut().into_iter().flatten() {
            if let Some((_, f)) = per_link.iter().find(|(n, _)| l["name"] == n.as_str()) {
                l["fidelity_mm"] = serde_json::to_value(f)?;
            }
        }
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        println!(
            "{:<28} {:>6} {:>9} {:>5} {:>7} {:>9} {:>9} {:>11} {:>11} {:>10}",
            "link",
            "coated",
            "source",
            "rings",
            "samples",
            "cylinders",
            "triangles",
            "volume_m3",
            "geometry_m3",
            "K_N_per_m3"
        );
        for l in &r.links {
            println!(
                "{:<28} {:>6} {:>9} {:>5} {:>7} {:>9} {:>9} {:>11.3e} {:>11.3e} {:>10}",
                l.name,
                l.coated,
                l.source,
                l.rings,
                l.samples_per_ring,
                l.cylinders,
                l.triangles,
                l.volume_m3,
                l.geometry_volume_m3,
                l.stiffness_per_area
                    .map_or("-".to_string(), |k| format!("{k:.3e}"))
            );
        }
        println!(
            "total: {} cylinders, {} envelope triangles, {} rest-pose intersections, coated in {:.3} s",
            r.cylinders, r.triangles, r.rest_intersections, coat_s
        );
        let (sg, gs) = (robot.skin_to_geometry, robot.geometry_to_skin);
        println!(
            "fidelity: skin → geometry mean / p95 / max {:.1} / {:.1} / {:.1} mm, geometry → \
             skin {:.1} / {:.1} / {:.1} mm",
            sg.mean, sg.p95, sg.max, gs.mean, gs.p95, gs.max
        );
        for adj in &r.adjustments {
            println!("adjusted: {adj}");
        }
        for e in &model.flesh.elements {
            if let crate::flesh::element::Variant::Fine(_) = e.variant {
                println!(
                    "automatic resolution: '{}' also at {} × {} ({} cylinders), used while \
                     something is near it",
                    e.link,
                    e.rings,
                    e.samples,
                    e.cylinders()
                );
            }
        }
    }
    Ok(())
}
