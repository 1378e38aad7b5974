//! soft_skin's COLLADA reader (src/flesh/collada.rs) against two others, on every COLLADA
//! collision mesh of example-robot-data 6.0.0 (Y_UP and Z_UP files, `<triangles>` and
//! `<polylist>`, nodes placed by `<matrix>` or translate / rotate / scale, several instances per
//! file): trimesh's (pycollada) and coal's (assimp; the loader Pinocchio builds collision models
//! with). Triangles, area, bounds and volume agree.

mod common;
use common::*;
use soft_skin::flesh::mesh_io::read_mesh;

/// An open mesh with a 6-triangle sheet placed by a mirroring node (determinant < 0): soft_skin
/// and pycollada turn a mirrored piece's winding back (outward), assimp does not, and the open
/// mesh's signed volume differs by that sheet's share (5e-4) in coal's reading.
const MIRRORED: &[&str] = &["hyq_description/meshes/trunk/trunk.dae"];
/// Files coal reads otherwise than pycollada and soft_skin: iCub's head (a `<polylist>` with
/// more normals than positions) comes out of assimp with 148 of its 343 triangles joining other
/// corners (area 0.42 m² against 0.118; neither reading is closed).
const ASSIMP_DIFFERS: &[&str] = &["upmc/collision/icub_simple_collision_head.dae"];

/// Triangles, area, |signed volume| and bounds of a triangle soup.
fn figures(v: &[nalgebra::Vector3<f64>], t: &[[u32; 3]]) -> (usize, f64, f64, [f64; 3], [f64; 3]) {
    let (mut area, mut volume) = (0.0, 0.0);
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for tri in t {
        let [a, b, c] = tri.map(|i| v[i as usize]);
        area += 0.5 * (b - a).cross(&(c - a)).norm();
        volume += a.dot(&b.cross(&c)) / 6.0;
        for p in [a, b, c] {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
    }
    (t.len(), area, volume.abs(), lo, hi)
}

#[test]
fn every_collada_collision_mesh_reads_as_pycollada_and_coal_read_it() {
    let share = robot_share();
    let rows: Vec<serde_json::Value> = run_py("mesh_peer.py", &[share.to_str().unwrap()])
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert!(rows.len() >= 85, "{} COLLADA collision meshes", rows.len());
    let mut compared = [0; 2];
    for row in &rows {
        let path = std::path::Path::new(row["path"].as_str().unwrap());
        let (v, t) = read_mesh(path).unwrap_or_else(|e| panic!("{e}"));
        let (n, area, volume, lo, hi) = figures(&v, &t);
        let size = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
        let is = |list: &[&str]| list.iter().any(|m| path.ends_with(m));
        for (k, peer) in ["trimesh", "coal"].into_iter().enumerate() {
            if peer == "coal" && is(ASSIMP_DIFFERS) {
                continue;
            }
            compared[k] += 1;
            let p = &row[peer];
            let name = format!("{} ({peer})", path.display());
            assert_eq!(
                n as u64,
                p["triangles"].as_u64().unwrap(),
                "{name}: triangles"
            );
            // coal keeps single precision: agree to its rounding.
            let peer_area = p["area"].as_f64().unwrap();
            assert!(
                (area - peer_area).abs() <= 1e-5 * peer_area,
                "{name}: area {area} against {peer_area}"
            );
            let peer_volume = p["volume"].as_f64().unwrap();
            let tolerance = if peer == "coal" && is(MIRRORED) {
                1e-3
            } else {
                1e-5
            };
            assert!(
                (volume - peer_volume).abs() <= tolerance * peer_volume + 1e-6 * size.powi(3),
                "{name}: volume {volume} against {peer_volume}"
            );
            for k in 0..3 {
                for (ours, theirs) in [(lo[k], &p["min"][k]), (hi[k], &p["max"][k])] {
                    let theirs = theirs.as_f64().unwrap();
                    assert!(
                        (ours - theirs).abs() <= 1e-6 * size,
                        "{name}: bounds {lo:?} {hi:?} against {p}"
                    );
                }
            }
        }
    }
    assert_eq!(compared[0], rows.len());
    assert_eq!(compared[1], rows.len() - ASSIMP_DIFFERS.len());
}
