//! For all robots (random chains and branches of random primitives, random joint placements):
//! coating succeeds, leaves no rest-pose intersection, and every envelope is closed, outward and
//! finite; and a scene of the robot, its joints' limits random, starts with no contact between
//! its links (the coating's check is the contacts' own test, in the pose a scene starts from).

use proptest::prelude::*;
use soft_skin::flesh::coating::coat;
use soft_skin::flesh::SkinMesh;
use soft_skin::model::{load_urdf_str, LoadOptions};
use std::path::Path;

#[derive(Clone, Debug)]
struct LinkSpec {
    shape: u8,
    a: f64,
    b: f64,
    c: f64,
    offset: [f64; 3],
    joint: [f64; 3],
    rpy: [f64; 3],
    parent_back: usize,
}

fn link_spec() -> impl Strategy<Value = LinkSpec> {
    (
        0u8..4,
        0.02f64..0.2,
        0.02f64..0.2,
        0.05f64..0.4,
        prop::array::uniform3(-0.1f64..0.1),
        prop::array::uniform3(-0.3f64..0.3),
        prop::array::uniform3(-1.5f64..1.5),
        0usize..3,
    )
        .prop_map(
            |(shape, a, b, c, offset, joint, rpy, parent_back)| LinkSpec {
                shape,
                a,
                b,
                c,
                offset,
                joint,
                rpy,
                parent_back,
            },
        )
}

fn urdf(links: &[LinkSpec]) -> String {
    urdf_limited(links, None)
}

/// With `limits`, each joint is revolute with the range `[lo, lo + 0.6]` (`lo` per joint, so
/// that many leave 0 out: the scene starts those on a limit).
fn urdf_limited(links: &[LinkSpec], limits: Option<&[f64]>) -> String {
    let mut s = String::from("<robot name=\"random\">\n<link name=\"base\"/>\n");
    for (i, l) in links.iter().enumerate() {
        let geom = match l.shape {
            0 => format!("<box size=\"{} {} {}\"/>", l.a, l.b, l.c),
            1 => format!("<cylinder radius=\"{}\" length=\"{}\"/>", l.a, l.c),
            2 => format!("<sphere radius=\"{}\"/>", l.a),
            _ => format!("<capsule radius=\"{}\" length=\"{}\"/>", l.a * 0.5, l.c),
        };
        let [ox, oy, oz] = l.offset;
        let parent = if i == 0 {
            "base".to_string()
        } else {
            format!("l{}", i.saturating_sub(1 + l.parent_back.min(i - 1)))
        };
        let [jx, jy, jz] = l.joint;
        let [r, p, y] = l.rpy;
        let (kind, limit) = match limits {
            Some(lo) => {
                let lo = lo[i % lo.len()];
                let hi = lo + 0.6;
                (
                    "revolute",
                    format!("<limit lower=\"{lo}\" upper=\"{hi}\" effort=\"10\" velocity=\"1\"/>"),
                )
            }
            None => ("continuous", String::new()),
        };
        s += &format!(
            "<joint name=\"j{i}\" type=\"{kind}\"><parent link=\"{parent}\"/><child link=\"l{i}\"/>\
             <origin xyz=\"{jx} {jy} {jz}\" rpy=\"{r} {p} {y}\"/><axis xyz=\"0 1 0\"/>{limit}</joint>\n\
             <link name=\"l{i}\"><inertial><origin xyz=\"{ox} {oy} {oz}\"/><mass value=\"1\"/>\
             <inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial>\
             <collision><origin xyz=\"{ox} {oy} {oz}\"/><geometry>{geom}</geometry></collision></link>\n"
        );
    }
    s + "</robot>\n"
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn coating_never_leaves_a_rest_intersection(links in prop::collection::vec(link_spec(), 2..7)) {
        let text = urdf(&links);
        let model = load_urdf_str(&text, Path::new("random.urdf"), &LoadOptions::default()).unwrap().model;
        let c = coat(&model, None, Default::default()).unwrap();
        prop_assert_eq!(c.report.rest_intersections, 0, "{}", text);
        for e in &c.flesh.elements {
            let mut m = SkinMesh::default();
            m.vertices = (0..e.cylinders()).map(|i| e.point(i, e.rest[i])).collect();
            m.vertices.extend(e.ends);
            m.triangles = e.envelope_triangles();
            prop_assert!(m.vertices.iter().all(|v| v.iter().all(|x| x.is_finite())));
            prop_assert!(m.is_watertight());
            prop_assert!(m.volume() > 0.0, "{} inside out: {}", e.link, text);
            prop_assert!(e.rest.iter().all(|l| *l > 0.0));
        }
    }

    #[test]
    fn a_scene_starts_with_no_contact_between_its_links(
        links in prop::collection::vec(link_spec(), 2..6),
        lows in prop::collection::vec(-1.2f64..1.0, 1..6),
    ) {
        use soft_skin::sim::scene::SceneFile;
        use soft_skin::sim::world::World;
        let text = urdf_limited(&links, Some(&lows));
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("random.urdf");
        std::fs::write(&path, &text).unwrap();
        let scene: SceneFile = toml::from_str(&format!(
            "dt = 0.001\ngravity = [0, 0, 0]\n[[body]]\nname = \"r\"\nurdf = \"{}\"\n",
            path.display()
        ))
        .unwrap();
        let w = World::new(&scene).unwrap();
        let deepest = w.flesh_contacts.iter().map(|c| c.depth).fold(0.0, f64::max);
        prop_assert!(
            w.flesh_contacts.is_empty(),
            "{} contacts at t = 0, deepest {:.3} mm: {}",
            w.flesh_contacts.len(),
            deepest * 1e3,
            text
        );
    }
}
