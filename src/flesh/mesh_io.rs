//! Triangle meshes in and out: STL (stl_io), OBJ (tobj) and COLLADA (collada.rs) read,
//! STL/OBJ/PLY written.

use crate::dynamics::spatial::Vec3;
use std::io::Write;
use std::path::Path;

/// A mesh file that could not be read or written: what went wrong, naming the file (and the
/// cause, as `what: cause`).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct MeshError(pub String);

type Result<T> = std::result::Result<T, MeshError>;

macro_rules! bail {
    ($($t:tt)*) => {
        return Err(MeshError(format!($($t)*)))
    };
}

/// `what: cause`, as an error's context reads.
fn because(what: String) -> impl FnOnce(std::io::Error) -> MeshError {
    move |e| MeshError(format!("{what}: {e}"))
}

/// The largest COLLADA file read (it is parsed whole, as XML, in memory).
const MAX_DAE_BYTES: u64 = 256 << 20;

/// Read a mesh file (`.stl` ASCII or binary, `.obj`, `.dae`) into vertices and triangles.
pub fn read_mesh(path: &Path) -> Result<(Vec<Vec3>, Vec<[u32; 3]>)> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    let (v, t) = match ext.as_str() {
        "stl" => {
            let mut f = std::fs::File::open(path)
                .map_err(because(format!("cannot open {}", path.display())))?;
            let m = stl_io::read_stl(&mut f)
                .map_err(because(format!("{}: not a valid STL file", path.display())))?;
            let v: Vec<Vec3> = m
                .vertices
                .iter()
                .map(|p| Vec3::new(p.0[0] as f64, p.0[1] as f64, p.0[2] as f64))
                .collect();
            let t = m
                .faces
                .iter()
                .map(|f| f.vertices.map(|i| i as u32))
                .collect();
            (v, t)
        }
        "obj" => {
            let opts = tobj::LoadOptions {
                triangulate: true,
                single_index: true,
                ..Default::default()
            };
            let (models, _) = tobj::load_obj(path, &opts)
                .map_err(|e| MeshError(format!("{}: not a valid OBJ file: {e}", path.display())))?;
            let mut v = Vec::new();
            let mut t = Vec::new();
            for m in models {
                let base = v.len() as u32;
                v.extend(
                    m.mesh
                        .positions
                        .chunks_exact(3)
                        .map(|p| Vec3::new(p[0] as f64, p[1] as f64, p[2] as f64)),
                );
                t.extend(
                    m.mesh
                        .indices
                        .chunks_exact(3)
                        .map(|i| [base + i[0], base + i[1], base + i[2]]),
                );
            }
            (v, t)
        }
        "dae" => {
            // Read through a bound, not by the size the file claims (a device or a pipe
            // claims 0).
            use std::io::Read;
            let f = std::fs::File::open(path)
                .map_err(because(format!("cannot open {}", path.display())))?;
            let mut text = String::new();
            f.take(MAX_DAE_BYTES + 1)
                .read_to_string(&mut text)
                .map_err(because(format!("cannot read {}", path.display())))?;
            if text.len() as u64 > MAX_DAE_BYTES {
                bail!(
                    "{}: a COLLADA file of more than {MAX_DAE_BYTES} bytes (at most that is read)",
                    path.display()
                );
            }
            super::collada::parse(&text)
                .map_err(|e| MeshError(format!("{}: {e}", path.display())))?
        }
        other => bail!(
            "{}: mesh format '{other}' is not supported (STL, OBJ or COLLADA)",
            path.display()
        ),
    };
    if v.is_empty() || t.is_empty() {
        bail!("{}: the mesh has no triangles", path.display());
    }
    if v.iter().any(|p| !p.iter().all(|x| x.is_finite())) {
        bail!(
            "{}: the mesh has non-finite vertex coordinates",
            path.display()
        );
    }
    if t.iter().flatten().any(|&i| i as usize >= v.len()) {
        bail!(
            "{}: a triangle indexes a vertex that does not exist",
            path.display()
        );
    }
    Ok((v, t))
}

/// Write a mesh; the format follows the extension (`.stl` binary, `.obj`, `.ply` ASCII).
pub fn write_mesh(path: &Path, vertices: &[Vec3], triangles: &[[u32; 3]]) -> Result<()> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    if !matches!(ext.as_str(), "stl" | "obj" | "ply") {
        bail!(
            "{}: unknown mesh format '{ext}' (use .stl, .obj or .ply)",
            path.display()
        );
    }
    let tmp = path.with_extension(format!("{ext}.part"));
    let file =
        std::fs::File::create(&tmp).map_err(because(format!("cannot create {}", tmp.display())))?;
    let mut w = std::io::BufWriter::new(file);
    let written = (|| -> std::io::Result<()> {
        match ext.as_str() {
            "stl" => {
                let f32v = |p: &Vec3| stl_io::Vertex::new([p.x as f32, p.y as f32, p.z as f32]);
                let tris: Vec<stl_io::Triangle> = triangles
                    .iter()
                    .map(|t| {
                        let [a, b, c] = t.map(|i| vertices[i as usize]);
                        let n = (b - a)
                            .cross(&(c - a))
                            .try_normalize(1e-300)
                            .unwrap_or(Vec3::z());
                        stl_io::Triangle {
                            normal: stl_io::Normal::new([n.x as f32, n.y as f32, n.z as f32]),
                            vertices: [f32v(&a), f32v(&b), f32v(&c)],
                        }
                    })
                    .collect();
                stl_io::write_stl(&mut w, tris.iter())?;
            }
            "obj" => {
                writeln!(
                    w,
                    "# soft_skin skin mesh: {} vertices, {} triangles",
                    vertices.len(),
                    triangles.len()
                )?;
                for p in vertices {
                    writeln!(w, "v {} {} {}", p.x, p.y, p.z)?;
                }
                for t in triangles {
                    writeln!(w, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1)?;
                }
            }
            "ply" => {
                writeln!(w, "ply\nformat ascii 1.0\ncomment soft_skin skin mesh")?;
                writeln!(
                    w,
                    "element vertex {}\nproperty double x\nproperty double y\nproperty double z",
                    vertices.len()
                )?;
                writeln!(
                    w,
                    "element face {}\nproperty list uchar uint vertex_indices\nend_header",
                    triangles.len()
                )?;
                for p in vertices {
                    writeln!(w, "{} {} {}", p.x, p.y, p.z)?;
                }
                for t in triangles {
                    writeln!(w, "3 {} {} {}", t[0], t[1], t[2])?;
                }
            }
            _ => unreachable!("checked above"),
        }
        w.flush()
    })();
    drop(w);
    if let Err(e) = written {
        let _ = std::fs::remove_file(&tmp);
        return Err(because(format!("cannot write {}", tmp.display()))(e));
    }
    std::fs::rename(&tmp, path).map_err(because(format!("cannot write {}", path.display())))?;
    Ok(())
}
