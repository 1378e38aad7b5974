//! COLLADA (`.dae`) meshes read as ROS's tools read them: the triangles of every geometry the
//! document's scene instances, placed by its nodes' transforms (`matrix`, `translate`,
//! `rotate`, `scale`, `lookat`, in document order, parents first) and scaled by the asset's
//! `<unit meter>`. `<up_axis>` is not applied: RViz drops assimp's Y-up root rotation, and coal
//! (the loader Pinocchio uses) returns the file's own coordinates, for Y_UP and Z_UP files alike
//! (compared on every collision mesh of example-robot-data: tests/collada_peer.rs). Positions
//! equal to the bit after placement are welded into one vertex, as STL's reader does, so that a
//! closed piece is closed by its indices.
//!
//! Bounded on hostile input: nodes nest at most [`MAX_DEPTH`] deep (`instance_node` cycles end
//! there), at most [`MAX_TRIANGLES`] triangles come out, the nodes visited and numbers read
//! (instancing repeats both) stay under [`MAX_WORK`], and every index is checked.

use crate::dynamics::spatial::Vec3;
use nalgebra::{Matrix4, Rotation3, Unit, Vector3};
use roxmltree::{Document, Node};
use std::collections::HashMap;

/// Deepest node nesting followed (nodes within nodes, `instance_node` references included).
pub const MAX_DEPTH: usize = 64;
/// Most triangles one document may give (instancing can multiply a small file's triangles).
pub const MAX_TRIANGLES: usize = 20_000_000;
/// Most nodes visited plus numbers read for one document: a tree of `instance_node`s that each
/// instance the next twice is 2^64 visits within the depth bound.
pub const MAX_WORK: usize = 200_000_000;
/// A node visit's share of `MAX_WORK` (its transforms and children are read).
const NODE_WORK: usize = 64;

/// The document's triangles, in metres: vertices and indices. Errors say what and where (line).
pub fn parse(text: &str) -> Result<(Vec<Vec3>, Vec<[u32; 3]>), String> {
    let doc = Document::parse(text).map_err(|e| format!("not valid XML: {e}"))?;
    let root = doc.root_element();
    if root.tag_name().name() != "COLLADA" {
        return Err(format!(
            "the root element is <{}>, not <COLLADA>",
            root.tag_name().name()
        ));
    }
    let mut ids = HashMap::new();
    for n in root.descendants().filter(Node::is_element) {
        if let Some(id) = n.attribute("id") {
            ids.entry(id).or_insert(n);
        }
    }
    let unit = match child(root, "asset").and_then(|a| child(a, "unit")) {
        Some(u) => match u.attribute("meter") {
            None => 1.0,
            Some(m) => match m.trim().parse::<f64>() {
                Ok(m) if m.is_finite() && m > 0.0 => m,
                _ => {
                    return Err(format!(
                        "{}: <unit meter=\"{m}\"> is not a positive number",
                        at(&doc, u)
                    ))
                }
            },
        },
        None => 1.0,
    };
    let mut reader = Reader {
        doc: &doc,
        ids,
        vertices: Vec::new(),
        triangles: Vec::new(),
        welded: HashMap::new(),
        work: 0,
    };
    let scale = Matrix4::new_scaling(unit);
    let scene = child(root, "scene")
        .and_then(|s| child(s, "instance_visual_scene"))
        .map(|i| reader.target(i))
        .transpose()?
        .or_else(|| child(root, "library_visual_scenes").and_then(|l| child(l, "visual_scene")));
    match scene {
        Some(scene) => {
            for n in elements(scene).filter(|n| n.tag_name().name() == "node") {
                reader.node(n, &scale, 1)?;
            }
        }
        // No scene: every geometry where it stands.
        None => {
            for l in elements(root).filter(|n| n.tag_name().name() == "library_geometries") {
                for g in elements(l).filter(|n| n.tag_name().name() == "geometry") {
                    reader.geometry(g, &scale)?;
                }
            }
        }
    }
    Ok((reader.vertices, reader.triangles))
}

struct Reader<'a, 'i> {
    doc: &'a Document<'i>,
    ids: HashMap<&'a str, Node<'a, 'i>>,
    vertices: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
    /// A placed position's bits -> its vertex (lookups only: the order is the file's).
    welded: HashMap<[u64; 3], u32>,
    /// Nodes visited and numbers read so far (bounded by `MAX_WORK`).
    work: usize,
}

impl<'a, 'i> Reader<'a, 'i> {
    /// The element a `url` / `source` attribute names (`#id`, within this document).
    fn target(&self, n: Node<'a, 'i>) -> Result<Node<'a, 'i>, String> {
        let attr = if n.has_attribute("url") {
            "url"
        } else {
            "source"
        };
        let url = n.attribute(attr).ok_or_else(|| {
            format!(
                "{}: <{}> has no {attr}",
                at(self.doc, n),
                n.tag_name().name()
            )
        })?;
        let id = url.strip_prefix('#').ok_or_else(|| {
            format!(
                "{}: {attr}=\"{url}\" refers outside this file (not supported)",
                at(self.doc, n)
            )
        })?;
        self.ids.get(id).copied().ok_or_else(|| {
            format!(
                "{}: {attr}=\"{url}\" names no element of this file",
                at(self.doc, n)
            )
        })
    }

    /// Counts `units` of work against `MAX_WORK`.
    fn spend(&mut self, units: usize, n: Node<'a, 'i>) -> Result<(), String> {
        self.work = self.work.saturating_add(units);
        if self.work > MAX_WORK {
            return Err(format!(
                "{}: more than {MAX_WORK} nodes and numbers to read (instancing repeats them)",
                at(self.doc, n)
            ));
        }
        Ok(())
    }

    fn node(&mut self, n: Node<'a, 'i>, parent: &Matrix4<f64>, depth: usize) -> Result<(), String> {
        self.spend(NODE_WORK, n)?;
        if depth > MAX_DEPTH {
            return Err(format!(
                "{}: nodes nest deeper than {MAX_DEPTH} (or instance themselves)",
                at(self.doc, n)
            ));
        }
        let mut m = *parent;
        for c in elements(n) {
            m *= match c.tag_name().name() {
                "matrix" => {
                    let v = floats::<16>(self.doc, c)?;
                    Matrix4::from_row_slice(&v)
                }
                "translate" => Matrix4::new_translation(&Vector3::from(floats::<3>(self.doc, c)?)),
                "scale" => {
                    Matrix4::new_nonuniform_scaling(&Vector3::from(floats::<3>(self.doc, c)?))
                }
                "rotate" => {
                    let [x, y, z, deg] = floats::<4>(self.doc, c)?;
                    match Unit::try_new(Vector3::new(x, y, z), 1e-12) {
                        Some(axis) => {
                            Rotation3::from_axis_angle(&axis, deg.to_radians()).to_homogeneous()
                        }
                        None => Matrix4::identity(),
                    }
                }
                "lookat" => lookat(floats::<9>(self.doc, c)?),
                "skew" => {
                    return Err(format!(
                        "{}: <skew> transforms are not supported",
                        at(self.doc, c)
                    ))
                }
                _ => continue,
            };
        }
        for c in elements(n) {
            match c.tag_name().name() {
                "instance_geometry" => {
                    let g = self.target(c)?;
                    self.geometry(g, &m)?;
                }
                "instance_node" => {
                    let t = self.target(c)?;
                    self.node(t, &m, depth + 1)?;
                }
                "node" => self.node(c, &m, depth + 1)?,
                _ => {}
            }
        }
        Ok(())
    }

    /// A `<geometry>`'s triangles, placed by `m` (other kinds than `<mesh>` have none we read).
    fn geometry(&mut self, g: Node<'a, 'i>, m: &Matrix4<f64>) -> Result<(), String> {
        let Some(mesh) = child(g, "mesh") else {
            return Ok(());
        };
        // Its bytes bound the numbers read (one per two bytes at most), without counting them.
        self.spend(mesh.range().len() / 2 + 1, mesh)?;
        let vertices = child(mesh, "vertices")
            .ok_or_else(|| format!("{}: <mesh> has no <vertices>", at(self.doc, mesh)))?;
        let position = elements(vertices)
            .find(|i| i.tag_name().name() == "input" && i.attribute("semantic") == Some("POSITION"))
            .ok_or_else(|| {
                format!(
                    "{}: <vertices> has no POSITION input",
                    at(self.doc, vertices)
                )
            })?;
        let source = self.target(position)?;
        let positions = self.positions(source)?;
        // A mirroring placement turns the winding inside out: keep normals outward.
        let mirrored = m.fixed_view::<3, 3>(0, 0).determinant() < 0.0;
        let mut index = Vec::with_capacity(positions.len());
        for p in &positions {
            let placed = m.transform_point(&(*p).into()).coords;
            if !placed.iter().all(|x| x.is_finite()) {
                return Err(format!(
                    "{}: a position ({}, {}, {}) is not finite once placed",
                    at(self.doc, source),
                    p.x,
                    p.y,
                    p.z
                ));
            }
            index.push(self.weld(placed));
        }
        for prim in elements(mesh) {
            let kind = prim.tag_name().name();
            if !matches!(
                kind,
                "triangles" | "polylist" | "polygons" | "trifans" | "tristrips"
            ) {
                continue;
            }
            let (mut stride, mut vertex_offset) = (1, None);
            for i in elements(prim).filter(|i| i.tag_name().name() == "input") {
                let offset: usize = i
                    .attribute("offset")
                    .unwrap_or("0")
                    .trim()
                    .parse()
                    .map_err(|_| format!("{}: <input offset> is not an index", at(self.doc, i)))?;
                if offset > 64 {
                    return Err(format!(
                        "{}: <input offset=\"{offset}\"> is absurd",
                        at(self.doc, i)
                    ));
                }
                stride = stride.max(offset + 1);
                if i.attribute("semantic") == Some("VERTEX") {
                    vertex_offset = Some(offset);
                }
            }
            let Some(vo) = vertex_offset else {
                return Err(format!(
                    "{}: <{kind}> has no VERTEX input",
                    at(self.doc, prim)
                ));
            };
            // One polygon (or fan, or strip) per list of vertex indices.
            let doc = self.doc;
            let corners = |p: Node<'a, 'i>| -> Result<Vec<u32>, String> {
                let mut out = Vec::new();
                for (k, tok) in p.text().unwrap_or("").split_ascii_whitespace().enumerate() {
                    if k % stride != vo {
                        continue;
                    }
                    let i: usize = tok
                        .parse()
                        .map_err(|_| format!("{}: '{tok}' is not an index", at(doc, p)))?;
                    let v = index.get(i).ok_or_else(|| {
                        format!(
                            "{}: index {i} past the {} positions",
                            at(doc, p),
                            index.len()
                        )
                    })?;
                    out.push(*v);
                }
                Ok(out)
            };
            let lists = elements(prim).filter(|p| p.tag_name().name() == "p");
            match kind {
                "triangles" => {
                    for p in lists {
                        for t in corners(p)?.chunks_exact(3) {
                            self.push([t[0], t[1], t[2]], mirrored)?;
                        }
                    }
                }
                "polylist" => {
                    let counts = child(prim, "vcount")
                        .map(|v| v.text().unwrap_or(""))
                        .unwrap_or("");
                    let all = match lists.clone().next() {
                        Some(p) => corners(p)?,
                        None => Vec::new(),
                    };
                    let mut start = 0;
                    for tok in counts.split_ascii_whitespace() {
                        let n: usize = tok.parse().map_err(|_| {
                            format!("{}: vcount '{tok}' is not a count", at(self.doc, prim))
                        })?;
                        let poly = all.get(start..start + n).ok_or_else(|| {
                            format!(
                                "{}: <vcount> asks for more indices than <p> has",
                                at(self.doc, prim)
                            )
                        })?;
                        self.fan(poly, mirrored)?;
                        start += n;
                    }
                }
                "polygons" | "trifans" => {
                    for p in lists {
                        let poly = corners(p)?;
                        self.fan(&poly, mirrored)?;
                    }
                    // A polygon with holes: its outer boundary (the holes are filled).
                    for ph in elements(prim).filter(|p| p.tag_name().name() == "ph") {
                        if let Some(p) = child(ph, "p") {
                            let poly = corners(p)?;
                            self.fan(&poly, mirrored)?;
                        }
                    }
                }
                _ => {
                    for p in lists {
                        let strip = corners(p)?;
                        for (k, t) in strip.windows(3).enumerate() {
                            self.push([t[0], t[1], t[2]], mirrored ^ (k % 2 == 1))?;
                        }
                    }
                }
            }
        }
        Ok(())
    }

    /// A `<source>`'s points: the first three values of each of its accessor's `count` items.
    fn positions(&self, source: Node<'a, 'i>) -> Result<Vec<Vector3<f64>>, String> {
        let array = child(source, "float_array")
            .ok_or_else(|| format!("{}: <source> has no <float_array>", at(self.doc, source)))?;
        let values = array
            .text()
            .unwrap_or("")
            .split_ascii_whitespace()
            .map(|t| t.parse::<f64>())
            .collect::<Result<Vec<f64>, _>>()
            .map_err(|e| format!("{}: <float_array>: {e}", at(self.doc, array)))?;
        let accessor = child(source, "technique_common").and_then(|t| child(t, "accessor"));
        let attr = |name: &str, default: usize| -> Result<usize, String> {
            match accessor.and_then(|a| a.attribute(name)) {
                None => Ok(default),
                Some(v) => v.trim().parse().map_err(|_| {
                    format!(
                        "{}: <accessor {name}=\"{v}\"> is not a count",
                        at(self.doc, accessor.unwrap())
                    )
                }),
            }
        };
        let stride = attr("stride", 3)?;
        let offset = attr("offset", 0)?;
        let count = attr("count", values.len() / stride.max(1))?;
        if stride < 3 {
            return Err(format!(
                "{}: positions of fewer than 3 values",
                at(self.doc, source)
            ));
        }
        // The last item's three values must be in the array.
        let fits = count == 0
            || (count - 1)
                .checked_mul(stride)
                .and_then(|n| n.checked_add(offset + 3))
                .is_some_and(|n| n <= values.len());
        if !fits {
            return Err(format!(
                "{}: the accessor wants {count} × {stride} values, the array has {}",
                at(self.doc, source),
                values.len()
            ));
        }
        Ok((0..count)
            .map(|i| {
                let b = offset + i * stride;
                Vector3::new(values[b], values[b + 1], values[b + 2])
            })
            .collect())
    }

    fn weld(&mut self, p: Vector3<f64>) -> u32 {
        // + 0.0 makes -0 and 0 one key.
        let key = [
            (p.x + 0.0).to_bits(),
            (p.y + 0.0).to_bits(),
            (p.z + 0.0).to_bits(),
        ];
        let next = self.vertices.len() as u32;
        *self.welded.entry(key).or_insert_with(|| {
            self.vertices.push(p);
            next
        })
    }

    /// A convex polygon's triangles, fanned from its first corner.
    fn fan(&mut self, poly: &[u32], mirrored: bool) -> Result<(), String> {
        for k in 2..poly.len() {
            self.push([poly[0], poly[k - 1], poly[k]], mirrored)?;
        }
        Ok(())
    }

    fn push(&mut self, t: [u32; 3], mirrored: bool) -> Result<(), String> {
        if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
            return Ok(()); // no area
        }
        if self.triangles.len() >= MAX_TRIANGLES {
            return Err(format!("more than {MAX_TRIANGLES} triangles"));
        }
        self.triangles
            .push(if mirrored { [t[0], t[2], t[1]] } else { t });
        Ok(())
    }
}

/// COLLADA's `<lookat>`: eye, interest, up; the node looks down its −Z axis at the interest.
fn lookat(v: [f64; 9]) -> Matrix4<f64> {
    let eye = Vector3::new(v[0], v[1], v[2]);
    let z = (eye - Vector3::new(v[3], v[4], v[5])).normalize();
    let x = Vector3::new(v[6], v[7], v[8]).cross(&z).normalize();
    let y = z.cross(&x);
    let mut m = Matrix4::identity();
    for r in 0..3 {
        m[(r, 0)] = x[r];
        m[(r, 1)] = y[r];
        m[(r, 2)] = z[r];
        m[(r, 3)] = eye[r];
    }
    if m.iter().all(|x| x.is_finite()) {
        m
    } else {
        Matrix4::identity()
    }
}

fn elements<'a, 'i>(n: Node<'a, 'i>) -> impl Iterator<Item = Node<'a, 'i>> + Clone {
    n.children().filter(Node::is_element)
}

fn child<'a, 'i>(n: Node<'a, 'i>, name: &str) -> Option<Node<'a, 'i>> {
    elements(n).find(|c| c.tag_name().name() == name)
}

/// Exactly `N` numbers in an element's text.
fn floats<const N: usize>(doc: &Document, n: Node) -> Result<[f64; N], String> {
    let mut out = [0.0; N];
    let mut k = 0;
    for tok in n.text().unwrap_or("").split_ascii_whitespace() {
        let v = tok
            .parse::<f64>()
            .map_err(|_| format!("{}: '{tok}' is not a number", at(doc, n)))?;
        if k == N {
            k += 1;
            break;
        }
        out[k] = v;
        k += 1;
    }
    if k != N {
        return Err(format!(
            "{}: <{}> wants {N} numbers",
            at(doc, n),
            n.tag_name().name()
        ));
    }
    Ok(out)
}

/// `line L` of an element, for errors.
fn at(doc: &Document, n: Node) -> String {
    format!("line {}", doc.text_pos_at(n.range().start).row)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit cube as one `<polylist>` of quads, placed by `transforms` in a node.
    fn cube_dae(unit: &str, transforms: &str, prim: &str) -> String {
        let quads = "0 1 3 2  4 6 7 5  0 4 5 1  2 3 7 6  0 2 6 4  1 5 7 3";
        let body = match prim {
            "polylist" => format!(
                r##"<polylist count="6"><input semantic="VERTEX" source="#v" offset="0"/>
                   <input semantic="NORMAL" source="#n" offset="1"/>
                   <vcount>4 4 4 4 4 4</vcount><p>{}</p></polylist>"##,
                quads
                    .split_whitespace()
                    .map(|i| format!("{i} 0"))
                    .collect::<Vec<_>>()
                    .join(" ")
            ),
            _ => {
                let mut tris = String::new();
                let q: Vec<&str> = quads.split_whitespace().collect();
                for f in q.chunks(4) {
                    tris += &format!("{} {} {} {} {} {} ", f[0], f[1], f[2], f[0], f[2], f[3]);
                }
                format!(
                    r##"<triangles count="12"><input semantic="VERTEX" source="#v" offset="0"/><p>{tris}</p></triangles>"##
                )
            }
        };
        format!(
            r##"<?xml version="1.0"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
 <asset><unit meter="{unit}"/><up_axis>Y_UP</up_axis></asset>
 <library_geometries><geometry id="g"><mesh>
  <source id="p"><float_array id="pa" count="24">0 0 0 0 0 1 0 1 0 0 1 1 1 0 0 1 0 1 1 1 0 1 1 1</float_array>
   <technique_common><accessor source="#pa" count="8" stride="3"/></technique_common></source>
  <source id="n"><float_array id="na" count="3">0 0 1</float_array></source>
  <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
  {body}
 </mesh></geometry></library_geometries>
 <library_visual_scenes><visual_scene id="s"><node id="a">{transforms}
   <instance_geometry url="#g"/></node></visual_scene></library_visual_scenes>
 <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>"##
        )
    }

    fn volume(v: &[Vec3], t: &[[u32; 3]]) -> f64 {
        t.iter()
            .map(|t| v[t[0] as usize].dot(&v[t[1] as usize].cross(&v[t[2] as usize])) / 6.0)
            .sum()
    }

    #[test]
    fn a_cube_reads_closed_outward_and_placed() {
        for prim in ["polylist", "triangles"] {
            let (v, t) = parse(&cube_dae("1", "", prim)).unwrap();
            assert_eq!((v.len(), t.len()), (8, 12), "{prim}");
            assert!(
                (volume(&v, &t) - 1.0).abs() < 1e-12,
                "{prim}: {}",
                volume(&v, &t)
            );
        }
        // Units, then the node's transforms in document order: translate after scale.
        let (v, t) = parse(&cube_dae(
            "0.01",
            "<translate>10 0 0</translate><scale>2 2 2</scale>",
            "triangles",
        ))
        .unwrap();
        assert!((volume(&v, &t) - 8e-6).abs() < 1e-15);
        let xmin = v.iter().map(|p| p.x).fold(f64::INFINITY, f64::min);
        assert!((xmin - 0.1).abs() < 1e-12, "{xmin}");
        // A mirror keeps the volume positive (winding turned back outward).
        let (v, t) = parse(&cube_dae("1", "<scale>-1 1 1</scale>", "polylist")).unwrap();
        assert!((volume(&v, &t) - 1.0).abs() < 1e-12);
        // A rotation by 90° about z: x -> y; and a row-major matrix is the same.
        for xf in [
            "<rotate>0 0 1 90</rotate>",
            "<matrix>0 -1 0 0  1 0 0 0  0 0 1 0  0 0 0 1</matrix>",
        ] {
            let (v, _) = parse(&cube_dae("1", xf, "triangles")).unwrap();
            let xmin = v.iter().map(|p| p.x).fold(f64::INFINITY, f64::min);
            let ymax = v.iter().map(|p| p.y).fold(f64::NEG_INFINITY, f64::max);
            assert!(
                (xmin + 1.0).abs() < 1e-12 && (ymax - 1.0).abs() < 1e-12,
                "{xf}"
            );
        }
    }

    #[test]
    fn bad_documents_are_refused_with_where() {
        let good = cube_dae("1", "", "triangles");
        for (bad, says) in [
            (
                good.replace("<p>0 1 3", "<p>0 1 99"),
                "index 99 past the 8 positions",
            ),
            (
                good.replace("count=\"8\"", "count=\"9\""),
                "the accessor wants 9",
            ),
            (
                good.replace("url=\"#g\"", "url=\"other.dae#g\""),
                "refers outside",
            ),
            (
                good.replace("url=\"#g\"", "url=\"#nothing\""),
                "names no element",
            ),
            (
                good.replace("<unit meter=\"1\"/>", "<unit meter=\"-2\"/>"),
                "not a positive number",
            ),
            (good.replace("<p>0", "<p>x"), "not an index"),
            ("<robot/>".to_string(), "not <COLLADA>"),
            ("<COLLADA".to_string(), "not valid XML"),
        ] {
            let e = parse(&bad).unwrap_err();
            assert!(e.contains(says), "{e}");
            if !says.starts_with("not") {
                assert!(e.starts_with("line "), "{e}");
            }
        }
        // A node that instances itself ends at the depth bound, with an error.
        let cyclic = good.replace(
            "<instance_geometry url=\"#g\"/>",
            "<instance_geometry url=\"#g\"/><instance_node url=\"#a\"/>",
        );
        assert!(parse(&cyclic).unwrap_err().contains("nest deeper than 64"));
        // Nodes that each instance the next twice, 60 deep: 2^60 visits (no triangles to
        // bound them), stopped by the work budget.
        let mut nodes = String::new();
        for k in 0..60 {
            nodes += &format!(
                r##"<node id="n{k}"><instance_node url="#n{}"/><instance_node url="#n{}"/></node>"##,
                k + 1,
                k + 1
            );
        }
        nodes += r##"<node id="n60"/>"##;
        let doubling = good
            .replace(
                "<instance_geometry url=\"#g\"/></node>",
                "<instance_node url=\"#n0\"/></node>",
            )
            .replace(
                "<library_visual_scenes>",
                &format!("<library_nodes>{nodes}</library_nodes><library_visual_scenes>"),
            );
        let e = parse(&doubling).unwrap_err();
        assert!(e.contains("nodes and numbers"), "{e}");
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(512))]
        /// Any document made from a good one by cutting it, overwriting bytes or repeating a
        /// stretch reads or is refused, never panics, and what it gives indexes its vertices.
        #[test]
        fn a_mangled_document_reads_or_is_refused(
            cut in 0usize..2000, at in 0usize..2000, with in "[<>/\"#0-9a-z =.-]{0,12}",
            rep in 0usize..2000, len in 0usize..200, times in 1usize..6,
        ) {
            let good = cube_dae("0.5", "<rotate>0 1 0 30</rotate>", if cut % 2 == 0 { "triangles" } else { "polylist" });
            let b = good.as_bytes();
            let mut doc = b[..cut.min(b.len())].to_vec();
            let a = at.min(doc.len());
            doc.splice(a..(a + with.len()).min(doc.len()), with.bytes());
            let r = rep.min(doc.len());
            let piece = doc[r..(r + len).min(doc.len())].to_vec();
            for _ in 0..times {
                doc.splice(r..r, piece.iter().copied());
            }
            if let Ok(text) = std::str::from_utf8(&doc) {
                if let Ok((v, t)) = parse(text) {
                    proptest::prop_assert!(t.iter().flatten().all(|&i| (i as usize) < v.len()));
                    proptest::prop_assert!(v.iter().all(|p| p.iter().all(|x| x.is_finite())));
                }
            }
        }
    }
}
