//! Coating every bundled URDF and the real ones in ../shared/urdf: every link with mass (more
//! than a placeholder's) or collision geometry coated, no rest-pose intersection, watertight outward envelopes and skins, mesh files that
//! independent readers (stl_io, tobj) read back closed; volumes reported against the geometry.

mod common;
use common::*;
use serde_json::Value;
use soft_skin::flesh::coating::coat;
use soft_skin::flesh::SkinMesh;
use soft_skin::model::{load_urdf, BaseMode, LoadOptions, PackagePaths};
use std::path::PathBuf;

fn urdfs() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = [
        "pendulum",
        "double_pendulum",
        "arm7",
        "skittle",
        "chain",
        "octopus",
    ]
    .iter()
    .map(|n| repo(&format!("urdf/{n}.urdf")))
    .collect();
    for p in [
        "panda/panda.urdf",
        "panda/panda_collision.urdf",
        "ur5/ur5_robot.urdf",
        "talos/talos_reduced.urdf",
        "double_pendulum/double_pendulum.urdf",
        "double_pendulum/double_pendulum_simple.urdf",
        "double_pendulum/double_pendulum_continuous.urdf",
    ] {
        v.push(shared(&format!("urdf/{p}")));
    }
    v
}

/// A robot of one link `link` (its inner XML `body`) on a revolute joint about `axis` to a
/// massless base, written as `DIR/LINK.urdf`.
fn one_link_robot(dir: &std::path::Path, link: &str, axis: &str, body: &str) -> PathBuf {
    let urdf = dir.join(format!("{link}.urdf"));
    std::fs::write(
        &urdf,
        format!(
            r#"<robot name="{link}">
  <link name="base"/>
  <joint name="j" type="revolute"><parent link="base"/><child link="{link}"/>
    <axis xyz="{axis}"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <link name="{link}">
    {body}
  </link>
</robot>"#
        ),
    )
    .unwrap();
    urdf
}

/// A link body of 1 kg (centre of gravity at `com`, "x y z") whose collision geometry is the
/// mesh `file`.
fn mesh_link_body(file: &str, com: &str) -> String {
    format!(
        r#"<inertial><mass value="1"/><origin xyz="{com}"/>
      <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><mesh filename="{file}"/></geometry></collision>"#
    )
}

/// `soft_skin coat --urdf URDF --json EXTRA…`, which must succeed: its report.
fn coat_json(urdf: &std::path::Path, extra: &[&str]) -> Value {
    let mut args = vec!["coat", "--urdf", urdf.to_str().unwrap(), "--json"];
    args.extend_from_slice(extra);
    let o = soft_skin(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_str(&stdout(&o)).unwrap()
}

/// Link `name`'s row of a coating report.
fn link_row(report: &Value, name: &str) -> Value {
    report["links"]
        .as_array()
        .unwrap()
        .iter()
        .find(|l| l["name"] == name)
        .unwrap_or_else(|| panic!("no link {name}"))
        .clone()
}

/// Whether a link's `fidelity_mm` meets the target: p95 ≤ 5 mm, mean ≤ 2 mm both ways.
fn meets_target(link: &Value) -> bool {
    ["skin_to_geometry", "geometry_to_skin"].iter().all(|way| {
        let d = &link["fidelity_mm"][way];
        d["p95"].as_f64().unwrap() <= 5.0 && d["mean"].as_f64().unwrap() <= 2.0
    })
}

#[test]
fn every_urdf_coats_with_no_rest_intersection_and_closed_envelopes() {
    let pkg = shared("urdf");
    for urdf in urdfs() {
        let o = soft_skin(&[
            "coat",
            "--urdf",
            urdf.to_str().unwrap(),
            "--package-path",
            pkg.to_str().unwrap(),
            "--json",
        ]);
        assert!(o.status.success(), "{}: {}", urdf.display(), stderr(&o));
        let j: Value = serde_json::from_str(&stdout(&o)).unwrap();
        assert_eq!(j["rest_intersections"], 0, "{}", urdf.display());
        // The library's own view: masses from the URDF, envelopes closed.
        let opts = LoadOptions {
            base: BaseMode::Auto,
            package_paths: PackagePaths {
                dirs: vec![pkg.clone()],
            },
            strict: false,
        };
        let model = load_urdf(&urdf, &opts).unwrap().model;
        let coated = coat(&model, None, Default::default()).unwrap();
        let mut ratios = Vec::new();
        for f in &model.frames {
            let rep = j["links"]
                .as_array()
                .unwrap()
                .iter()
                .find(|l| l["name"] == f.name.as_str())
                .unwrap();
            let fi = model.frame_index(&f.name).unwrap();
            let has_geometry = model.collisions.iter().any(|c| c.frame == fi);
            // A link with no geometry and a placeholder's mass (at most 1 g) is a frame.
            assert_eq!(
                rep["coated"].as_bool().unwrap(),
                f.inertia.mass > 1e-3 || has_geometry,
                "{}: {}",
                urdf.display(),
                f.name
            );
            if f.inertia.mass > 0.0 && rep["coated"].as_bool().unwrap() {
                let r = rep["volume_m3"].as_f64().unwrap()
                    / rep["geometry_volume_m3"].as_f64().unwrap();
                ratios.push((
                    f.name.clone(),
                    rep["source"].as_str().unwrap().to_string(),
                    r,
                ));
            }
        }
        for e in &coated.flesh.elements {
            let mut m = SkinMesh::default();
            m.vertices = (0..e.cylinders()).map(|i| e.point(i, e.rest[i])).collect();
            m.vertices.extend(e.ends);
            m.triangles = e.envelope_triangles();
            assert!(m.is_watertight(), "{}: {} envelope", urdf.display(), e.link);
            assert!(
                m.volume() > 0.0,
                "{}: {} envelope inside out",
                urdf.display(),
                e.link
            );
        }
        let lo = ratios.iter().map(|r| r.2).fold(f64::INFINITY, f64::min);
        let hi = ratios.iter().map(|r| r.2).fold(0.0, f64::max);
        let outside: Vec<String> = ratios
            .iter()
            .filter(|r| r.2 < 0.5 || r.2 > 2.0)
            .map(|r| format!("{} ({}) {:.2}", r.0, r.1, r.2))
            .collect();
        println!(
            "{}: {} elements, envelope/geometry volume {:.2}–{:.2}; outside 0.5–2: {}",
            urdf.file_name().unwrap().to_string_lossy(),
            ratios.len(),
            lo,
            hi,
            if outside.is_empty() {
                "none".to_string()
            } else {
                outside.join(", ")
            }
        );
        // Bundled models: within the sensible factor everywhere.
        if urdf.starts_with(repo("urdf")) {
            assert!(outside.is_empty(), "{}: {outside:?}", urdf.display());
        }
    }
}

#[test]
fn skin_mesh_files_read_back_closed_with_independent_readers() {
    let dir = tempfile::tempdir().unwrap();
    let pkg = shared("urdf");
    for (urdf, ext) in [
        (shared("urdf/panda/panda.urdf"), "stl"),
        (repo("urdf/octopus.urdf"), "obj"),
        (repo("urdf/arm7.urdf"), "ply"),
    ] {
        let out = dir.path().join(format!("skin.{ext}"));
        let o = soft_skin(&[
            "coat",
            "--urdf",
            urdf.to_str().unwrap(),
            "--package-path",
            pkg.to_str().unwrap(),
            "--mesh",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let m = match ext {
            "stl" => {
                let mut f = std::fs::File::open(&out).unwrap();
                let s = stl_io::read_stl(&mut f).unwrap();
                SkinMesh {
                    vertices: s
                        .vertices
                        .iter()
                        .map(|v| {
                            soft_skin::dynamics::spatial::Vec3::new(
                                v.0[0] as f64,
                                v.0[1] as f64,
                                v.0[2] as f64,
                            )
                        })
                        .collect(),
                    normals: Vec::new(),
                    triangles: s
                        .faces
                        .iter()
                        .map(|f| f.vertices.map(|i| i as u32))
                        .collect(),
                }
            }
            "obj" => {
                let (models, _) = tobj::load_obj(
                    &out,
                    &tobj::LoadOptions {
                        single_index: true,
                        ..Default::default()
                    },
                )
                .unwrap();
                let mesh = &models[0].mesh;
                SkinMesh {
                    vertices: mesh
                        .positions
                        .chunks(3)
                        .map(|p| {
                            soft_skin::dynamics::spatial::Vec3::new(
                                p[0] as f64,
                                p[1] as f64,
                                p[2] as f64,
                            )
                        })
                        .collect(),
                    normals: Vec::new(),
                    triangles: mesh.indices.chunks(3).map(|t| [t[0], t[1], t[2]]).collect(),
                }
            }
            _ => {
                // PLY: our own ASCII, checked for its header and counts.
                let text = std::fs::read_to_string(&out).unwrap();
                assert!(text.starts_with("ply\nformat ascii 1.0"));
                let nv: usize = text
                    .lines()
                    .find_map(|l| l.strip_prefix("element vertex "))
                    .unwrap()
                    .parse()
                    .unwrap();
                let body: Vec<&str> = text
                    .lines()
                    .skip_while(|l| *l != "end_header")
                    .skip(1)
                    .collect();
                let vertices = body[..nv]
                    .iter()
                    .map(|l| {
                        let x: Vec<f64> = l.split(' ').map(|t| t.parse().unwrap()).collect();
                        soft_skin::dynamics::spatial::Vec3::new(x[0], x[1], x[2])
                    })
                    .collect();
                let triangles = body[nv..]
                    .iter()
                    .map(|l| {
                        let x: Vec<u32> =
                            l.split(' ').skip(1).map(|t| t.parse().unwrap()).collect();
                        [x[0], x[1], x[2]]
                    })
                    .collect();
                SkinMesh {
                    vertices,
                    normals: Vec::new(),
                    triangles,
                }
            }
        };
        assert!(!m.triangles.is_empty());
        assert!(m.volume() > 0.0, "{ext}: outward");
        // STL stores triangle soups: stl_io merges equal vertices, which makes shells that
        // touch at a point share it; closure is checked on every edge being used twice.
        assert!(m.is_watertight(), "{ext}: watertight");
    }
}

/// Only pairs that may touch are kept apart at rest. The bundled Panda at its zero
/// configuration: at the default (`non-adjacent`) no pair of neighbours is split; links 5 and
/// 7, 5 and the hand interleave (a plane would cut most of one away) and are left untested, as
/// MoveIt Setup Assistant does with pairs in collision at the default pose; at `all` the
/// neighbours' overlaps are split too; an SRDF's pairs are neither split nor reported; and every
/// setting ends with no rest intersection among the pairs that may touch.
#[test]
fn only_pairs_that_may_touch_are_separated() {
    let coat_json = |extra: &[&str]| coat_json(std::path::Path::new("urdf/panda.urdf"), extra);
    let pairs = |j: &Value| -> Vec<String> {
        j["ignored_pairs"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| format!("{}-{}", p[0].as_str().unwrap(), p[1].as_str().unwrap()))
            .collect()
    };
    let splits = |j: &Value| -> Vec<String> {
        j["adjustments"]
            .as_array()
            .unwrap()
            .iter()
            .map(|a| a.as_str().unwrap().to_string())
            .filter(|a| a.contains("split by a plane"))
            .collect()
    };
    let default = coat_json(&[]);
    assert_eq!(default["rest_intersections"], 0);
    let ignored = pairs(&default);
    assert!(
        ignored.contains(&"panda_link5-panda_link7".to_string()),
        "{ignored:?}"
    );
    assert!(
        ignored.contains(&"panda_link5-panda_hand".to_string()),
        "{ignored:?}"
    );
    // No split between a link and its parent.
    for s in splits(&default) {
        for k in 0..7 {
            let pair = format!("'panda_link{k}' and 'panda_link{}'", k + 1);
            assert!(!s.contains(&pair), "{s}");
        }
    }
    let all = coat_json(&["--self-collision", "all"]);
    assert_eq!(all["rest_intersections"], 0);
    assert!(
        splits(&all).len() + pairs(&all).len() > splits(&default).len() + ignored.len(),
        "neighbours are separated too at 'all'"
    );
    let none = coat_json(&["--self-collision", "none"]);
    assert!(splits(&none).is_empty() && pairs(&none).is_empty());
    let srdf = coat_json(&["--srdf", "urdf/panda.srdf"]);
    assert_eq!(srdf["rest_intersections"], 0);
    assert!(!pairs(&srdf).contains(&"panda_leftfinger-panda_rightfinger".to_string()));
}

/// An SRDF naming a link the URDF lacks, or a malformed one, is refused naming its file and line.
#[test]
fn a_bad_srdf_names_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.srdf");
    std::fs::write(
        &bad,
        "<robot name=\"panda\">\n  <disable_collisions link1=\"panda_link1\" link2=\"panda_link3\"/>\n  \
         <disable_collisions link1=\"panda_link1\" link2=\"no_such_link\"/>\n</robot>\n",
    )
    .unwrap();
    let coat = || {
        soft_skin(&[
            "coat",
            "--urdf",
            "urdf/panda.urdf",
            "--srdf",
            bad.to_str().unwrap(),
        ])
    };
    let o = coat();
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("bad.srdf:3: <disable_collisions>: the URDF") && e.contains("'no_such_link'"),
        "{e}"
    );
    std::fs::write(&bad, "<robot><disable_collisions link1=\"a\"></robot>").unwrap();
    let o = coat();
    assert!(
        !o.status.success() && stderr(&o).contains("bad.srdf:1:"),
        "{}",
        stderr(&o)
    );
}

/// A link the automatic resolution does not follow closely (a 16 × 10 × 30 cm box: 9 × 16
/// samples leave its corners 6–10 mm off, p95) is coated again more finely until its skin meets
/// the fidelity target (p95 ≤ 5 mm, mean ≤ 2 mm both ways, measured here by `coat --json` on its
/// own 3000 samples per side), and the coating report says so; a coating file that sets the
/// resolution is kept, target or not.
#[test]
fn a_link_the_automatic_resolution_misses_is_coated_more_finely() {
    let dir = tempfile::tempdir().unwrap();
    let urdf = one_link_robot(
        dir.path(),
        "slab",
        "0 0 1",
        r#"<inertial><mass value="2"/><origin xyz="0 0 0.15"/>
      <inertia ixx="0.02" iyy="0.02" izz="0.005" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 0.15"/><geometry><box size="0.16 0.1 0.3"/></geometry></collision>"#,
    );
    let fixed = dir.path().join("fixed.toml");
    std::fs::write(&fixed, "[links.slab]\nrings = 9\nsamples = 16\n").unwrap();
    let slab = |j: &Value| link_row(j, "slab");
    let worst = |l: &Value| -> (f64, f64) {
        let f = &l["fidelity_mm"];
        let side = |k: &str| {
            (
                f[k]["p95"].as_f64().unwrap(),
                f[k]["mean"].as_f64().unwrap(),
            )
        };
        let (a, b) = (side("skin_to_geometry"), side("geometry_to_skin"));
        (a.0.max(b.0), a.1.max(b.1))
    };

    let auto = coat_json(&urdf, &[]);
    let l = slab(&auto);
    let (p95, mean) = worst(&l);
    let samples = l["cylinders"].as_u64().unwrap();
    assert!(
        p95 <= 5.0 && mean <= 2.0,
        "refined: p95 {p95} mm, mean {mean} mm"
    );
    let line = auto["adjustments"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|a| a.as_str())
        .find(|a| a.contains("'slab'") && a.contains("coated at"))
        .unwrap_or_else(|| panic!("no refinement reported: {}", auto["adjustments"]));
    assert!(line.contains("instead of 9 × 16"), "{line}");

    let kept = coat_json(&urdf, &["--coating", fixed.to_str().unwrap()]);
    let l = slab(&kept);
    assert_eq!(l["cylinders"], 9 * 16);
    assert!(samples > 9 * 16);
    let (p95, _) = worst(&l);
    assert!(
        p95 > 5.0,
        "the automatic resolution was expected to miss: p95 {p95} mm"
    );
    assert!(!kept["adjustments"].to_string().contains("coated at"));
}

/// A shaft with a flange (radius 5 cm over its first 10 cm, 4 cm over the next 20): rings at
/// Chebyshev spacing bridge the step with a cone and miss the fidelity target at the automatic
/// 9 × 12; placed where the radius changes, rings stand on either side of it and the same 9 × 12
/// meet it, and the report says so.
#[test]
fn rings_go_where_the_radius_changes() {
    let dir = tempfile::tempdir().unwrap();
    let urdf = one_link_robot(
        dir.path(),
        "flanged",
        "0 0 1",
        r#"<inertial><mass value="1.5"/><origin xyz="0 0 0.1"/>
      <inertia ixx="0.01" iyy="0.01" izz="0.002" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 0.05"/><geometry><cylinder radius="0.05" length="0.1"/></geometry></collision>
    <collision><origin xyz="0 0 0.2"/><geometry><cylinder radius="0.04" length="0.2"/></geometry></collision>"#,
    );
    let auto = coat_json(&urdf, &[]);
    let fitted = link_row(&auto, "flanged");
    // The same resolution set by a coating file: Chebyshev rings.
    let file = dir.path().join("even.toml");
    std::fs::write(&file, "[links.flanged]\nrings = 9\nsamples = 12\n").unwrap();
    let even = link_row(
        &coat_json(&urdf, &["--coating", file.to_str().unwrap()]),
        "flanged",
    );
    assert_eq!(even["placement"], "even");
    assert_eq!(fitted["placement"], "rings_fitted", "{fitted}");
    assert_eq!(fitted["cylinders"], even["cylinders"]);
    assert_eq!(fitted["cylinders"], 9 * 12);
    assert!(meets_target(&fitted), "{fitted}");
    assert!(!meets_target(&even), "{even}");
    let said = auto["adjustments"].to_string();
    assert!(
        said.contains(
            "'flanged': coated at 9 × 12 (its rings placed where its radius changes) \
             instead of evenly"
        ),
        "{said}"
    );
}

/// A link whose parts lie apart (a foot's four contact spheres, 3 cm across at the corners of a
/// 20 × 10 cm sole, as Unitree G1's ankle links have) is coated with one tube per group of
/// parts, not one tube spanning the empty space between them: its skin meets the fidelity
/// target (one tube missed it by 77 mm p95 on G1) and stands on the spheres, the report counts
/// four pieces and says why, and the written skin has four closed shells for the link.
#[test]
fn a_link_of_parts_apart_gets_one_tube_per_group_of_parts() {
    let dir = tempfile::tempdir().unwrap();
    let spheres: String = [(0.1, 0.05), (0.1, -0.05), (-0.1, 0.05), (-0.1, -0.05)]
        .iter()
        .map(|(x, y)| {
            format!(
                "<collision><origin xyz=\"{x} {y} -0.3\"/><geometry><sphere radius=\"0.015\"/>\
                 </geometry></collision>"
            )
        })
        .collect();
    let urdf = one_link_robot(
        dir.path(),
        "foot",
        "0 1 0",
        &format!(
            r#"<inertial><mass value="0.6"/><origin xyz="0 0 -0.29"/>
      <inertia ixx="0.001" iyy="0.002" izz="0.002" ixy="0" ixz="0" iyz="0"/></inertial>
    {spheres}"#
        ),
    );
    let obj = dir.path().join("foot.obj");
    let j = coat_json(&urdf, &["--mesh", obj.to_str().unwrap()]);
    let foot = link_row(&j, "foot");
    assert_eq!(foot["pieces"], 4, "{foot}");
    assert!(meets_target(&foot), "{foot}");
    assert!(
        j["adjustments"]
            .to_string()
            .contains("'foot': its parts lie apart"),
        "{}",
        j["adjustments"]
    );
    // The skin file: one closed shell per piece (split by the file's own vertex indices; each
    // piece closed, or `closed_pieces` gives none), each around one sphere (its box 2-4 cm).
    let (v, t) = soft_skin::flesh::mesh_io::read_mesh(&obj).unwrap();
    let shells = soft_skin::collision::closed_pieces(&v, &t).expect("closed shells");
    assert_eq!(shells.len(), 4, "{} shells", shells.len());
    for (sv, _) in &shells {
        for axis in 0..3 {
            let (lo, hi) = sv
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                    (lo.min(p[axis]), hi.max(p[axis]))
                });
            assert!(hi - lo > 0.02 && hi - lo < 0.04, "shell extent {}", hi - lo);
        }
    }
}

/// A closed mesh (OBJ text) of the union of cubes of side `h` at the integer cells
/// `cells`: their outer faces, vertices shared, each face wound outward.
fn voxel_obj(cells: &[[i32; 3]], h: f64) -> String {
    let filled: std::collections::BTreeSet<[i32; 3]> = cells.iter().copied().collect();
    let mut index: std::collections::BTreeMap<[i32; 3], usize> = Default::default();
    let (mut v, mut f) = (String::new(), String::new());
    let mut vertex = |p: [i32; 3], v: &mut String| {
        let n = index.len() + 1;
        *index.entry(p).or_insert_with(|| {
            v.push_str(&format!(
                "v {} {} {}\n",
                p[0] as f64 * h,
                p[1] as f64 * h,
                p[2] as f64 * h
            ));
            n
        })
    };
    for c in &filled {
        for axis in 0..3 {
            for side in [0, 1] {
                let mut n = *c;
                n[axis] += if side == 1 { 1 } else { -1 };
                if filled.contains(&n) {
                    continue;
                }
                // The face's corners, counter-clockwise seen from outside.
                let (a, b) = ((axis + 1) % 3, (axis + 2) % 3);
                let mut corners = [[0i32; 2]; 4];
                corners.copy_from_slice(&[[0, 0], [1, 0], [1, 1], [0, 1]]);
                if side == 0 {
                    corners.reverse();
                }
                let ids: Vec<usize> = corners
                    .iter()
                    .map(|[i, j]| {
                        let mut p = *c;
                        p[axis] += side;
                        p[a] += i;
                        p[b] += j;
                        vertex(p, &mut v)
                    })
                    .collect();
                f.push_str(&format!("f {} {} {}\n", ids[0], ids[1], ids[2]));
                f.push_str(&format!("f {} {} {}\n", ids[0], ids[2], ids[3]));
            }
        }
    }
    v + &f
}

/// A link whose one closed mesh is an H (a 30 cm bar between two 28 cm uprights, all 4 cm
/// square: two motor housings at the ends of an arm are this shape) is cut by planes into tubes
/// that meet the fidelity target, with fewer cylinders than one tube that misses it at four
/// times as many (its resolution set by a coating file, so neither refined nor cut); the report
/// says why; the skin file has one closed shell per piece.
#[test]
fn a_link_no_one_tube_follows_is_cut_into_tubes_that_do() {
    let dir = tempfile::tempdir().unwrap();
    let mut cells = Vec::new();
    for j in 0..4 {
        for k in 0..4 {
            for i in 0..30 {
                cells.push([i, j, k]); // the bar along x
            }
            for z in (-12..16).filter(|z| !(0..4).contains(z)) {
                cells.push([k, j, z]); // the uprights along z
                cells.push([26 + k, j, z]);
            }
        }
    }
    std::fs::write(dir.path().join("l.obj"), voxel_obj(&cells, 0.01)).unwrap();
    let urdf = one_link_robot(
        dir.path(),
        "l",
        "0 0 1",
        &mesh_link_body("l.obj", "0.15 0.02 0.02"),
    );
    let obj = dir.path().join("skin.obj");
    let report = coat_json(&urdf, &["--mesh", obj.to_str().unwrap()]);
    let (cut, adjustments) = (link_row(&report, "l"), &report["adjustments"]);
    let pieces = cut["pieces"].as_u64().unwrap();
    assert!((2..=4).contains(&pieces), "{cut}");
    assert!(meets_target(&cut), "{cut}");
    assert!(
        adjustments
            .to_string()
            .contains("'l': its shape is not one tube's"),
        "{adjustments}"
    );
    let (v, t) = soft_skin::flesh::mesh_io::read_mesh(&obj).unwrap();
    let shells = soft_skin::collision::closed_pieces(&v, &t).expect("closed shells");
    assert_eq!(shells.len() as u64, pieces);
    let cylinders = cut["cylinders"].as_u64().unwrap();
    // One tube with four times the cylinders, set by a coating file: no cut, a miss (at
    // 32 × 48: 6.5 / 4.2 mm p95; the cut tubes: 3.6 / 3.9 at 384 cylinders).
    let coating = dir.path().join("one.toml");
    std::fs::write(&coating, "[links.l]\nrings = 32\nsamples = 48\n").unwrap();
    let one = link_row(
        &coat_json(&urdf, &["--coating", coating.to_str().unwrap()]),
        "l",
    );
    assert_eq!(one["pieces"], 1);
    assert!(one["cylinders"].as_u64().unwrap() >= 4 * cylinders, "{one}");
    assert!(!meets_target(&one), "{one}");
}

/// A link no tube, group or cut follows (a cup: 10 cm outside, 1 cm walls, open at the top) is
/// said to miss, with its figures, so that a user knows where the flesh stands off the surface.
#[test]
fn a_link_that_still_misses_the_target_is_said_to() {
    let dir = tempfile::tempdir().unwrap();
    let mut cells = Vec::new();
    for i in 0..10 {
        for j in 0..10 {
            for k in 0..10 {
                if k == 0 || i == 0 || i == 9 || j == 0 || j == 9 {
                    cells.push([i, j, k]);
                }
            }
        }
    }
    std::fs::write(dir.path().join("cup.obj"), voxel_obj(&cells, 0.01)).unwrap();
    let urdf = one_link_robot(
        dir.path(),
        "cup",
        "0 0 1",
        &mesh_link_body("cup.obj", "0.05 0.05 0.04"),
    );
    let report = coat_json(&urdf, &[]);
    let cup = link_row(&report, "cup");
    assert!(!meets_target(&cup), "{cup}");
    let said = report["adjustments"].to_string();
    assert!(
        said.contains("'cup': its skin misses the target at"),
        "{said}"
    );
    assert!(said.contains("a recess, a hollow"), "{said}");
    // A link that meets it is not mentioned.
    std::fs::write(dir.path().join("box.obj"), voxel_obj(&[[0, 0, 0]], 0.1)).unwrap();
    let urdf = one_link_robot(
        dir.path(),
        "box",
        "0 0 1",
        &mesh_link_body("box.obj", "0.05 0.05 0.05"),
    );
    let report = coat_json(&urdf, &[]);
    assert!(meets_target(&link_row(&report, "box")));
    assert!(
        !report["adjustments"].to_string().contains("misses"),
        "{report}"
    );
}

/// A box `sx × sy × sz` (m) as a COLLADA document: its unit in centimetres, its one node
/// rotated 90° about z and shifted 5 cm up (placement the reader must apply), Z_UP.
fn box_dae(sx: f64, sy: f64, sz: f64) -> String {
    let (x, y, z) = (50.0 * sx, 50.0 * sy, 50.0 * sz); // half sizes, cm
    let mut pos = String::new();
    for i in 0..8 {
        let s = |b: usize, h: f64| if i >> b & 1 == 1 { h } else { -h };
        pos += &format!("{} {} {} ", s(2, x), s(1, y), s(0, z));
    }
    // Outward quads over corners numbered 4x + 2y + z, two triangles each.
    let quads = [
        [0, 1, 3, 2],
        [4, 6, 7, 5],
        [0, 4, 5, 1],
        [2, 3, 7, 6],
        [0, 2, 6, 4],
        [1, 5, 7, 3],
    ];
    let p: Vec<String> = quads
        .iter()
        .flat_map(|q| [q[0], q[1], q[2], q[0], q[2], q[3]])
        .map(|i| i.to_string())
        .collect();
    format!(
        r##"<?xml version="1.0"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
 <asset><unit name="centimeter" meter="0.01"/><up_axis>Z_UP</up_axis></asset>
 <library_geometries><geometry id="box"><mesh>
  <source id="pos"><float_array id="pa" count="24">{pos}</float_array>
   <technique_common><accessor source="#pa" count="8" stride="3"/></technique_common></source>
  <vertices id="v"><input semantic="POSITION" source="#pos"/></vertices>
  <triangles count="12"><input semantic="VERTEX" source="#v" offset="0"/><p>{}</p></triangles>
 </mesh></geometry></library_geometries>
 <library_visual_scenes><visual_scene id="s"><node id="n">
  <translate>0 0 5</translate><rotate>0 0 1 90</rotate><instance_geometry url="#box"/>
 </node></visual_scene></library_visual_scenes>
 <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>"##,
        p.join(" ")
    )
}

#[test]
fn a_collada_mesh_is_the_links_collision_geometry() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("box.dae"), box_dae(0.3, 0.08, 0.06)).unwrap();
    let body = |file: &str| mesh_link_body(file, "0 0 0");
    let urdf = one_link_robot(dir.path(), "arm", "0 0 1", &body("box.dae"));
    let report = coat_json(&urdf, &[]);
    let arm = link_row(&report, "arm");
    assert_eq!(arm["source"], "mesh", "{arm}");
    let volume = arm["geometry_volume_m3"].as_f64().unwrap();
    assert!((volume - 0.3 * 0.08 * 0.06).abs() < 1e-9, "{volume}");
    assert!(meets_target(&arm), "{arm}");
    // The skin spans the placed box: 30 cm along y (rotated), 6 cm from z = 2 to 8 cm.
    let skin = dir.path().join("skin.obj");
    let o = soft_skin(&[
        "coat",
        "--urdf",
        urdf.to_str().unwrap(),
        "--mesh",
        skin.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for l in std::fs::read_to_string(&skin).unwrap().lines() {
        if let Some(v) = l.strip_prefix("v ") {
            for (k, x) in v
                .split_whitespace()
                .map(|x| x.parse::<f64>().unwrap())
                .enumerate()
            {
                lo[k] = lo[k].min(x);
                hi[k] = hi[k].max(x);
            }
        }
    }
    let span = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
    assert!(
        (span[1] - 0.3).abs() < 0.01 && (span[0] - 0.08).abs() < 0.01,
        "{span:?}"
    );
    assert!(
        (lo[2] - 0.02).abs() < 0.005 && (hi[2] - 0.08).abs() < 0.005,
        "{lo:?} {hi:?}"
    );

    // A broken file: a warning naming it and the line, and the link coated from its inertia.
    std::fs::write(
        dir.path().join("bad.dae"),
        box_dae(0.3, 0.08, 0.06).replace("<p>0 1 3", "<p>0 1 30"),
    )
    .unwrap();
    let urdf = one_link_robot(dir.path(), "arm", "0 0 1", &body("bad.dae"));
    let o = soft_skin(&["coat", "--urdf", urdf.to_str().unwrap(), "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("bad.dae: line 8: index 30 past the 8 positions"),
        "{e}"
    );
    let report: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(link_row(&report, "arm")["source"], "inertia");
    // A device that never ends (it claims 0 bytes) is read up to the bound, then refused.
    #[cfg(unix)]
    {
        let zero = dir.path().join("zero.dae");
        std::os::unix::fs::symlink("/dev/zero", &zero).unwrap();
        let e = soft_skin::flesh::mesh_io::read_mesh(&zero)
            .unwrap_err()
            .to_string();
        assert!(e.contains("zero.dae: a COLLADA file of more than"), "{e}");
    }
}

/// A link's springs start at its centre of gravity only when that lies inside its geometry's
/// box, clear of its faces: a placeholder `<inertial>` on a face (the Panda fingers' sits at
/// the joint, on the pad) would have springs lying along that face, so they start at the
/// geometry's centre, said under `adjustments`; a centre of gravity just inside is kept.
#[test]
fn springs_do_not_start_on_the_geometrys_face() {
    let dir = tempfile::tempdir().unwrap();
    for (com, moved) in [
        ("0 0 0", true),
        ("0 0.0002 0.03", true),
        ("0 0.002 0.03", false),
    ] {
        let urdf = dir.path().join("pad.urdf");
        std::fs::write(
            &urdf,
            format!(
                r#"<robot name="pad"><link name="pad">
    <inertial><mass value="0.015"/><origin xyz="{com}"/>
      <inertia ixx="1e-6" iyy="1e-6" izz="1e-6" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0.015 0.03"/><geometry><box size="0.02 0.03 0.06"/></geometry></collision>
  </link></robot>"#
            ),
        )
        .unwrap();
        let report = coat_json(&urdf, &[]);
        let said = report["adjustments"].as_array().unwrap().iter().any(|a| {
            a.as_str()
                .unwrap()
                .contains("link 'pad': its centre of gravity")
        });
        assert_eq!(
            said, moved,
            "centre of gravity at {com}: {}",
            report["adjustments"]
        );
    }
}

/// Bodies of one URDF and coating in one scene are coated once (a pile of bricks): each gets
/// the model a scene of that body alone gets, to the bit; bodies that differ in what the
/// coating reads (their coating settings, a fixed base's place) are coated apart.
#[test]
fn bodies_of_one_urdf_share_their_coating_and_differ_where_their_inputs_do() {
    use soft_skin::sim::scene::SceneFile;
    use soft_skin::sim::world::World;
    let block = repo("urdf/block.urdf");
    let body = |name: &str, floating: bool, x: f64, extra: &str| {
        format!(
            "[[body]]\nname = \"{name}\"\nurdf = \"{}\"\nfloating = {floating}\n\
             position = [{x}, 0, 0.1]\nrpy = [0, 0, {x}]\n{extra}",
            block.display()
        )
    };
    let world = |bodies: &[String]| {
        let scene: SceneFile =
            toml::from_str(&format!("dt = 0.001\n{}", bodies.join("\n"))).unwrap();
        World::new(&scene).unwrap()
    };
    let dir = tempfile::tempdir().unwrap();
    let fine = dir.path().join("fine.coating.toml");
    std::fs::write(&fine, "[defaults]\nrings = 12\nsamples = 24\n").unwrap();
    let finer = format!("coating = \"{}\"\n", fine.display());
    let finer = finer.as_str();
    let all = world(&[
        body("a", true, 0.0, ""),
        body("b", true, 0.5, ""),
        body("c", true, 1.0, finer),
        body("d", false, 1.5, ""),
        body("e", false, 2.0, ""),
    ]);
    // Each against the same body built alone (a build of its own coats it afresh).
    for (k, (name, floating, x, extra)) in [
        ("a", true, 0.0, ""),
        ("b", true, 0.5, ""),
        ("c", true, 1.0, finer),
        ("d", false, 1.5, ""),
        ("e", false, 2.0, ""),
    ]
    .into_iter()
    .enumerate()
    {
        let alone = world(&[body(name, floating, x, extra)]);
        let (m, m1) = (&all.bodies[k].model, &alone.bodies[0].model);
        let (f, f1) = (&m.flesh.elements, &m1.flesh.elements);
        assert_eq!(f.len(), f1.len(), "{name}");
        for (e, e1) in f.iter().zip(f1) {
            assert_eq!(e.rest, e1.rest, "{name}");
            assert_eq!(e.axes, e1.axes, "{name}");
            assert_eq!(e.anchor, e1.anchor, "{name}");
        }
        assert_eq!(
            format!(
                "{:?}",
                m.frames.iter().map(|f| f.placement).collect::<Vec<_>>()
            ),
            format!(
                "{:?}",
                m1.frames.iter().map(|f| f.placement).collect::<Vec<_>>()
            ),
            "{name}"
        );
    }
    // What differs is kept apart: the finer coating has more springs, the fixed bases their
    // own places.
    let springs = |k: usize| all.bodies[k].model.flesh.cylinders;
    assert!(springs(2) > springs(0), "{} {}", springs(2), springs(0));
    assert_eq!(springs(0), springs(1));
    let root = |k: usize| {
        let m = &all.bodies[k].model;
        // A fixed block is welded to the world: its link's frame carries the place.
        m.frames
            .iter()
            .find(|f| f.body.is_none())
            .unwrap()
            .placement
            .trans
            .x
    };
    assert!((root(3) - 1.5).abs() < 1e-12 && (root(4) - 2.0).abs() < 1e-12);
}

/// A link with no geometry and a placeholder's mass (iCub's `base_link`, 1e-6 kg) is a frame:
/// not coated, said in a warning; a coating file's `coated = true` coats it still; a light link
/// with geometry (a 0.5 g sensor housing) is coated.
#[test]
fn a_placeholder_link_without_geometry_is_not_coated() {
    let dir = tempfile::tempdir().unwrap();
    let urdf = dir.path().join("dummy_root.urdf");
    let inertial = |m: f64| {
        format!(
            "<inertial><mass value=\"{m}\"/><inertia ixx=\"{i}\" ixy=\"0\" ixz=\"0\" iyy=\"{i}\" \
             iyz=\"0\" izz=\"{i}\"/></inertial>",
            i = m * 1e-3
        )
    };
    std::fs::write(
        &urdf,
        format!(
            "<robot name=\"r\"><link name=\"base_link\">{}</link>\
             <link name=\"pelvis\">{}<collision><geometry><box size=\"0.3 0.2 0.1\"/></geometry>\
             </collision></link>\
             <link name=\"sensor\">{}<collision><geometry><box size=\"0.01 0.01 0.01\"/>\
             </geometry></collision></link>\
             <joint name=\"root\" type=\"fixed\"><parent link=\"base_link\"/><child link=\"pelvis\"/></joint>\
             <joint name=\"s\" type=\"fixed\"><parent link=\"pelvis\"/><child link=\"sensor\"/>\
             <origin xyz=\"0 0 0.06\"/></joint></robot>",
            inertial(1e-6),
            inertial(5.0),
            inertial(5e-4)
        ),
    )
    .unwrap();
    let o = soft_skin(&["coat", "--urdf", urdf.to_str().unwrap(), "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("link 'base_link': no collision geometry and a placeholder's mass"),
        "{}",
        stderr(&o)
    );
    let j: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(link_row(&j, "base_link")["coated"], false);
    assert_eq!(link_row(&j, "pelvis")["coated"], true);
    assert_eq!(link_row(&j, "sensor")["coated"], true);
    let file = dir.path().join("c.coating.toml");
    std::fs::write(&file, "[links.base_link]\ncoated = true\n").unwrap();
    let j = coat_json(&urdf, &["--coating", file.to_str().unwrap()]);
    assert_eq!(link_row(&j, "base_link")["coated"], true);
    assert_eq!(link_row(&j, "base_link")["source"], "inertia");
}

/// The coating keeps links apart in the pose a scene starts from: a joint whose range leaves 0
/// out starts on its nearest limit, and there its link overlapped another's (a slider whose
/// range starts 0.305 m in puts its box 5 mm into the base's): split at rest, no contact at
/// t = 0. Coated at the zero configuration, they were clear where the check looked and 5 mm
/// deep where the run began.
#[test]
fn links_are_kept_apart_in_the_pose_a_scene_starts_from() {
    use soft_skin::sim::scene::SceneFile;
    use soft_skin::sim::world::World;
    let dir = tempfile::tempdir().unwrap();
    let urdf = dir.path().join("slider.urdf");
    let inertial = "<inertial><mass value=\"1\"/><inertia ixx=\"0.001\" ixy=\"0\" ixz=\"0\" \
                    iyy=\"0.001\" iyz=\"0\" izz=\"0.001\"/></inertial>";
    let body = |name: &str, size: &str| {
        format!(
            "<link name=\"{name}\">{inertial}<collision><geometry><box size=\"{size}\"/></geometry>\
             </collision></link>"
        )
    };
    std::fs::write(
        &urdf,
        format!(
            "<robot name=\"r\">{}{}{}\
             <joint name=\"turn\" type=\"continuous\"><parent link=\"base\"/><child link=\"arm\"/>\
             <origin xyz=\"0.5 0 0\"/><axis xyz=\"0 0 1\"/></joint>\
             <joint name=\"slide\" type=\"prismatic\"><parent link=\"arm\"/><child link=\"slider\"/>\
             <axis xyz=\"-1 0 0\"/><limit lower=\"0.305\" upper=\"0.35\" effort=\"10\" velocity=\"1\"/>\
             </joint></robot>",
            body("base", "0.2 0.2 0.2"),
            body("arm", "0.04 0.04 0.04"),
            body("slider", "0.2 0.1 0.1"),
        ),
    )
    .unwrap();
    let j = coat_json(&urdf, &[]);
    assert_eq!(j["rest_intersections"], 0);
    let adjustments = j["adjustments"].to_string();
    assert!(
        adjustments.contains("links 'base' and 'slider' overlapped at rest")
            || adjustments.contains("links 'slider' and 'base' overlapped at rest"),
        "{adjustments}"
    );
    let scene: SceneFile = toml::from_str(&format!(
        "dt = 0.001\ngravity = [0, 0, 0]\n[[body]]\nname = \"r\"\nurdf = \"{}\"\n",
        urdf.display()
    ))
    .unwrap();
    let w = World::new(&scene).unwrap();
    assert!(
        w.flesh_contacts.is_empty(),
        "{} contacts at t = 0",
        w.flesh_contacts.len()
    );
}

/// The coating report's `spring_weight_max`: 1 where every cylinder is alike (the default), and
/// with the flesh a material, how far the area weights concentrate a link's stiffness — on the
/// block's broad faces a few times the mean, and more along an elongated rod, whose springs from
/// its centre of gravity meet most of its side at a grazing angle (block 3.56, rod 6.03).
#[test]
fn the_report_says_where_a_materials_stiffness_goes() {
    let dir = tempfile::tempdir().unwrap();
    let block = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("urdf/block.urdf");
    let material = dir.path().join("material.toml");
    std::fs::write(&material, "[defaults]\nstiffness_per_area = 1e6\n").unwrap();
    let m = material.to_str().unwrap();
    let alike = link_row(&coat_json(&block, &[]), "block");
    assert_eq!(alike["spring_weight_max"].as_f64(), Some(1.0), "{alike}");
    let boxy = link_row(&coat_json(&block, &["--coating", m]), "block")["spring_weight_max"]
        .as_f64()
        .unwrap();
    let rod = one_link_robot(
        dir.path(),
        "rod",
        "0 1 0",
        r#"<inertial><mass value="1"/><inertia ixx="0.03" iyy="0.03" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><cylinder radius="0.03" length="0.6"/></geometry></collision>"#,
    );
    let rod = link_row(&coat_json(&rod, &["--coating", m]), "rod")["spring_weight_max"]
        .as_f64()
        .unwrap();
    eprintln!("spring_weight_max: block {boxy:.2}, rod {rod:.2}");
    assert!(boxy > 1.0 && boxy < 5.0, "{boxy}");
    assert!(rod > boxy, "block {boxy}, rod {rod}");
}
