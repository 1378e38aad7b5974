//! Bad coating input: each a clear error naming the file and field, exit status 2, no panic;
//! an unreadable mesh falls back to the next source with a warning.

mod common;
use common::*;

fn coat_with(coating: &str) -> (i32, String) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("coating.toml");
    std::fs::write(&path, coating).unwrap();
    let o = soft_skin(&[
        "coat",
        "--urdf",
        repo("urdf/arm7.urdf").to_str().unwrap(),
        "--coating",
        path.to_str().unwrap(),
    ]);
    let e = stderr(&o);
    assert!(!e.contains("panicked"), "{e}");
    (o.status.code().unwrap_or(-1), e)
}

fn expect(coating: &str, needles: &[&str]) {
    let (code, e) = coat_with(coating);
    assert_eq!(code, 2, "{e}");
    assert!(e.contains("coating.toml"), "names the file: {e}");
    for n in needles {
        assert!(e.contains(n), "expected {n:?} in {e}");
    }
}

#[test]
fn a_good_coating_file_is_applied() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("coating.toml");
    std::fs::write(
        &path,
        "[defaults]\nrings = 4\nsamples = 8\n[links.link3]\ncoated = false\n[links.link5]\nmode = \"geometric\"\narea_weight = 0.5\nstiffness = 2000\n",
    )
    .unwrap();
    let o = soft_skin(&[
        "coat",
        "--urdf",
        repo("urdf/arm7.urdf").to_str().unwrap(),
        "--coating",
        path.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let link = |n: &str| {
        j["links"]
            .as_array()
            .unwrap()
            .iter()
            .find(|l| l["name"] == n)
            .unwrap()
            .clone()
    };
    assert_eq!(link("link3")["coated"], false);
    assert_eq!(link("link1")["rings"], 4);
    assert_eq!(link("link1")["samples_per_ring"], 8);
    assert_eq!(j["cylinders"], 7 * 32);
}

#[test]
fn missing_link_negative_values_kappa_and_zero_samples() {
    expect(
        "[links.elbow]\nrings = 3\n",
        &["links.elbow", "no link 'elbow'"],
    );
    expect(
        "[links.link2]\nstiffness = -5\n",
        &["links.link2.stiffness", "positive"],
    );
    expect(
        "[links.link2]\nthicken = [0.0, nan, 1.0]\n",
        &["links.link2.thicken", "finite"],
    );
    expect("[defaults]\nmass = -0.1\n", &["defaults.mass", "positive"]);
    expect(
        "[links.link2]\nkappa = 1.0\n",
        &["links.link2.kappa", "(-1, 1)"],
    );
    expect("[links.link2]\nkappa = -1.5\n", &["kappa"]);
    expect(
        "[defaults]\nsamples = 0\n",
        &["defaults.samples", "at least 3"],
    );
    expect("[defaults]\nrings = 0\n", &["defaults.rings"]);
    expect(
        "[defaults]\nfine_samples = 2\n",
        &["defaults.fine_samples", "at least 3"],
    );
    expect(
        "[defaults]\nauto_resolution = true\nfine_rings = 3\nfine_samples = 6\n",
        &["fine_rings", "must have more cylinders than the coarse"],
    );
    expect(
        "[defaults]\nmode = \"springy\"\n",
        // An enum when the file is read: named by its line.
        &[
            "mode = \"springy\"",
            "'springy' is not 'intuitive' or 'geometric'",
        ],
    );
    expect(
        "[defaults]\nstiffnes = 3\n",
        &["not a valid coating file", "stiffnes"],
    );
    expect("this is [not toml", &["not a valid coating file"]);
    let o = soft_skin(&[
        "coat",
        "--urdf",
        repo("urdf/arm7.urdf").to_str().unwrap(),
        "--coating",
        "/nonexistent.toml",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("/nonexistent.toml"));
}

#[test]
fn a_mesh_that_does_not_parse_falls_back_with_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("broken.stl"),
        b"solid nothing here\nendsolid\n garbage",
    )
    .unwrap();
    std::fs::write(dir.path().join("empty.obj"), b"# no faces\n").unwrap();
    let urdf = r#"<robot name="m">
  <link name="base"/>
  <joint name="j" type="continuous"><parent link="base"/><child link="a"/><axis xyz="0 1 0"/></joint>
  <link name="a">
    <inertial><origin xyz="0 0 0.1"/><mass value="1"/><inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.001"/></inertial>
    <collision><geometry><mesh filename="broken.stl"/></geometry></collision>
  </link>
  <joint name="k" type="continuous"><parent link="a"/><child link="b"/><origin xyz="0 0 0.2"/><axis xyz="0 1 0"/></joint>
  <link name="b">
    <inertial><origin xyz="0 0 0.1"/><mass value="1"/><inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.001"/></inertial>
    <collision><geometry><mesh filename="empty.obj"/></geometry></collision>
  </link>
</robot>"#;
    let path = dir.path().join("m.urdf");
    std::fs::write(&path, urdf).unwrap();
    let o = soft_skin(&["coat", "--urdf", path.to_str().unwrap(), "--json"]);
    let e = stderr(&o);
    assert!(o.status.success(), "{e}");
    assert!(
        e.contains("broken.stl") && e.contains("trying the next source"),
        "{e}"
    );
    assert!(e.contains("empty.obj"), "{e}");
    let j: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    for l in j["links"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|l| l["name"] != "base")
    {
        assert_eq!(l["source"], "inertia", "{l}");
    }
}

#[test]
fn bad_mesh_output_and_resolution() {
    let o = soft_skin(&[
        "coat",
        "--urdf",
        repo("urdf/arm7.urdf").to_str().unwrap(),
        "--mesh",
        "/tmp/skin.xyz",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("unknown mesh format"), "{}", stderr(&o));
    assert!(
        !std::path::Path::new("/tmp/skin.xyz.part").exists(),
        "nothing half-written left"
    );
    let o = soft_skin(&[
        "coat",
        "--urdf",
        repo("urdf/arm7.urdf").to_str().unwrap(),
        "--mesh",
        "/nonexistent/dir/skin.stl",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let o = soft_skin(&[
        "coat",
        "--urdf",
        repo("urdf/arm7.urdf").to_str().unwrap(),
        "--skin-resolution",
        "0",
    ]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn explicit_zones_are_checked() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("coating.toml");
    std::fs::write(&path, "[links.link2.zones]\n0 = [1, 12, 13]\n5 = [4]\n").unwrap();
    let o = soft_skin(&[
        "coat",
        "--urdf",
        repo("urdf/arm7.urdf").to_str().unwrap(),
        "--coating",
        path.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for (bad, needle) in [
        ("0 = [0]", "not another cylinder"),
        ("999 = [1]", "does not exist"),
        ("x = [1]", "cylinder index"),
    ] {
        std::fs::write(&path, format!("[links.link2.zones]\n{bad}\n")).unwrap();
        let o = soft_skin(&[
            "coat",
            "--urdf",
            repo("urdf/arm7.urdf").to_str().unwrap(),
            "--coating",
            path.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(2), "{bad}");
        let e = stderr(&o);
        assert!(
            e.contains("coating.toml") && e.contains("links.link2.zones.") && e.contains(needle),
            "{e}"
        );
    }
}
