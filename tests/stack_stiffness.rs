//! Why a frictionless aligned stack of bricks shears apart (issue 16, left open): the contact
//! between two flat flesh faces is the gradient of one energy (its stiffness between the top
//! brick's sideways offset `y` and its tilt `θ` is symmetric), and the coupling is half the load
//! (`∂F_y/∂θ = ∂τ/∂y = −F/2`: half the push comes from the lower brick's springs, along the
//! upper's tilted face and at points that do not move with it). With no sideways stiffness
//! that stiffness is indefinite: the stack diverges at `s = (F/2) / √(m k_θ)` (measured on the
//! 0.5 kg bricks: 2.7/s for one brick on another; docs/scenes.md).

use soft_skin::sim::scene::SceneFile;
use soft_skin::sim::world::World;

/// A 0.5 kg brick (0.1 × 0.06 × 0.04 m) pressed onto a fixed one, offset `y` and tilted `th`
/// about x: the net force (y, z) and moment about x on it, about its centre.
fn wrench(dir: &std::path::Path, y: f64, th: f64) -> (f64, f64, f64) {
    let urdf = dir.join("brick.urdf");
    std::fs::write(
        &urdf,
        r#"<robot name="brick"><link name="brick"><inertial><mass value="0.5"/>
<inertia ixx="2.1667e-4" ixy="0" ixz="0" iyy="4.8333e-4" iyz="0" izz="5.6667e-4"/></inertial>
<collision><geometry><box size="0.1 0.06 0.04"/></geometry></collision></link></robot>"#,
    )
    .unwrap();
    let z = 0.0598;
    let text = format!(
        "dt = 0.001\n[[body]]\nname = \"low\"\nurdf = \"{u}\"\nposition = [0, 0, 0.02]\n\
         [[body]]\nname = \"top\"\nurdf = \"{u}\"\nfloating = true\nposition = [0, {y}, {z}]\n\
         rpy = [{th}, 0, 0]\n",
        u = urdf.display()
    );
    let scene: SceneFile = toml::from_str(&text).unwrap();
    let mut w = World::new(&scene).unwrap();
    w.detect(1e-3);
    let com = nalgebra::Vector3::new(0.0, y, z);
    let (mut fy, mut fz, mut tx) = (0.0, 0.0, 0.0);
    for c in &w.flesh_contacts {
        let f = match (c.p.0, c.q.0) {
            (1, _) => c.force,
            (_, 1) => -c.force,
            _ => continue,
        };
        fy += f.y;
        fz += f.z;
        tx += (c.point - com).cross(&f).x;
    }
    (fy, fz, tx)
}

#[test]
fn flat_flesh_on_flesh_stiffness_is_symmetric_with_half_the_load_as_its_coupling() {
    let dir = tempfile::tempdir().unwrap();
    let (fy0, fz, tx0) = wrench(dir.path(), 0.0, 0.0);
    assert!(
        fz > 1.0 && fy0.abs() < 1e-9 && tx0.abs() < 1e-9,
        "{fy0} {fz} {tx0}"
    );
    let (h, a) = (1e-5, 1e-4);
    let (fy_y, _, tx_y) = wrench(dir.path(), h, 0.0);
    let (fy_t, _, tx_t) = wrench(dir.path(), 0.0, a);
    let (k_yy, k_ty) = ((fy_y - fy0) / h, (tx_y - tx0) / h);
    let (k_yt, k_tt) = ((fy_t - fy0) / a, (tx_t - tx0) / a);
    println!(
        "load {fz:.4} N: dFy/dy {k_yy:.3e}, dFy/dθ {k_yt:.4}, dτ/dy {k_ty:.4}, dτ/dθ {k_tt:.4}"
    );
    // Flat on flat: no sideways stiffness; the pushes are one energy's gradient.
    assert!(k_yy.abs() < 1e-3, "{k_yy}");
    assert!((k_yt - k_ty).abs() < 1e-3 * k_yt.abs(), "{k_yt} {k_ty}");
    // The coupling is half the load, and the stiffness indefinite (k_yy k_θθ < k_yθ²).
    assert!(
        (k_yt + 0.5 * fz).abs() < 0.01 * fz,
        "{k_yt} against −{}",
        0.5 * fz
    );
    assert!(k_yy * k_tt < k_yt * k_ty);
}
