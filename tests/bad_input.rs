//! Bad input never crashes: each case is a clear error naming the file, the element and what is
//! wrong, with exit status 2 (run through the binary, as a user would).

mod common;
use common::*;
use std::path::Path;

/// A valid two-joint robot; each test breaks one thing in it.
const GOOD: &str = TWO_JOINTS;

/// Run `simulate` on `urdf` text with extra args; return (status, stderr).
fn run_urdf(urdf: &str, extra: &[&str]) -> (i32, String, String) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("robot.urdf");
    std::fs::write(&path, urdf).unwrap();
    let out = dir.path().join("out.csv");
    let mut args = vec![
        "simulate",
        "--urdf",
        path.to_str().unwrap(),
        "--duration",
        "0.01",
        "--csv",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let o = soft_skin(&args);
    let err = stderr(&o);
    assert!(!err.contains("panicked"), "panic: {err}");
    (
        o.status.code().unwrap_or(-1),
        err,
        path.display().to_string(),
    )
}

fn expect_error(urdf: &str, extra: &[&str], needles: &[&str]) {
    let (code, err, path) = run_urdf(urdf, extra);
    assert_eq!(code, 2, "exit status for: {err}");
    assert!(err.contains("error:"), "{err}");
    for n in needles {
        let n = n.replace("{file}", &path);
        assert!(err.contains(&n), "expected {n:?} in: {err}");
    }
}

#[test]
fn the_good_robot_runs() {
    let (code, err, _) = run_urdf(GOOD, &[]);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn malformed_xml() {
    let bad = GOOD.replace("</joint>\n  <link name=\"l1\">", "\n  <link name=\"l1\">");
    expect_error(&bad, &[], &["{file}:", "malformed XML"]);
}

#[test]
fn missing_file() {
    let o = soft_skin(&[
        "simulate",
        "--urdf",
        "/nonexistent/robot.urdf",
        "--csv",
        "/tmp/x.csv",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("/nonexistent/robot.urdf") && e.contains("cannot read"),
        "{e}"
    );
}

#[test]
fn joint_names_a_missing_link() {
    let bad = GOOD.replace("<child link=\"l2\"/>", "<child link=\"l3\"/>");
    expect_error(
        &bad,
        &[],
        &["{file}:", "joint 'j2'", "child link 'l3' is not defined"],
    );
}

#[test]
fn cycle_and_two_roots() {
    // base -> l1 -> l2 -> base: no link is left without a parent.
    let cycle = GOOD.replace(
        "</robot>",
        r#"<joint name="j3" type="fixed"><parent link="l2"/><child link="base"/></joint></robot>"#,
    );
    expect_error(&cycle, &[], &["{file}", "no root link", "cycle"]);
    let two_roots = GOOD.replace("</robot>", r#"<link name="orphan"/></robot>"#);
    expect_error(&two_roots, &[], &["{file}:", "2 roots", "orphan"]);
    // A link that is the child of two joints.
    let two_parents = GOOD.replace(
        "</robot>",
        r#"<joint name="j3" type="fixed"><parent link="base"/><child link="l2"/></joint></robot>"#,
    );
    expect_error(&two_parents, &[], &["link 'l2'", "child of two joints"]);
}

#[test]
fn negative_or_zero_mass() {
    let neg = GOOD.replace("<mass value=\"0.5\"/>", "<mass value=\"-0.5\"/>");
    expect_error(&neg, &[], &["{file}:", "link 'l2'", "negative mass"]);
    let zero = GOOD.replace("<mass value=\"0.5\"/>", "<mass value=\"0\"/>");
    // Repaired with a warning by default (tests/urdf_tolerance.rs); refused when strict.
    expect_error(&zero, &["--strict"], &["link 'l2'", "no mass"]);
    // No <inertial> at all on the leaf is the same thing.
    let start = GOOD.find("<link name=\"l2\">").unwrap();
    let end = GOOD[start..].find("</link>").unwrap() + start + "</link>".len();
    let none = format!("{}<link name=\"l2\"/>{}", &GOOD[..start], &GOOD[end..]);
    expect_error(&none, &["--strict"], &["link 'l2'", "no mass"]);
}

#[test]
fn non_positive_definite_inertia() {
    let bad = GOOD.replace(
        "ixx=\"0.005\" ixy=\"0\" ixz=\"0\" iyy=\"0.005\"",
        "ixx=\"0.005\" ixy=\"0.02\" ixz=\"0\" iyy=\"0.005\"",
    );
    expect_error(
        &bad,
        &["--strict"],
        &[
            "{file}:",
            "link 'l2'",
            "not positive semi-definite",
            "(strict)",
        ],
    );
}

#[test]
fn nan_anywhere() {
    let bad = GOOD.replace("xyz=\"0 0 0.4\"", "xyz=\"0 NaN 0.4\"");
    expect_error(&bad, &[], &["{file}:", "origin", "not a finite number"]);
    let bad = GOOD.replace("<mass value=\"1.0\"/>", "<mass value=\"nan\"/>");
    expect_error(&bad, &[], &["mass", "not a finite number"]);
    let bad = GOOD.replace("izz=\"0.002\"", "izz=\"abc\"");
    expect_error(&bad, &[], &["inertia", "not a number"]);
}

#[test]
fn zero_axis() {
    let bad = GOOD.replacen("<axis xyz=\"0 1 0\"/>", "<axis xyz=\"0 0 0\"/>", 1);
    expect_error(&bad, &[], &["{file}:", "joint 'j1'", "axis", "zero"]);
}

#[test]
fn planar_joint_and_missing_limit() {
    let planar = GOOD.replace("type=\"continuous\"", "type=\"planar\"");
    expect_error(
        &planar,
        &[],
        &["joint 'j2'", "planar joints are not supported"],
    );
    let no_limit = GOOD.replace(
        "<limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"2\"/>",
        "",
    );
    expect_error(&no_limit, &[], &["joint 'j1'", "needs a <limit>"]);
    let unknown = GOOD.replace("type=\"continuous\"", "type=\"hinge\"");
    expect_error(&unknown, &[], &["joint 'j2'", "unknown joint type 'hinge'"]);
}

#[test]
fn bad_step_size_torques_and_names() {
    for dt in ["0", "-1e-3", "nan", "inf"] {
        expect_error(GOOD, &["--dt", dt], &["--dt"]);
    }
    expect_error(GOOD, &["--torque", "j1=nan"], &["--torque", "finite"]);
    expect_error(GOOD, &["--torque", "j1=1e400"], &["--torque", "finite"]);
    expect_error(
        GOOD,
        &["--q0", "elbow=1"],
        &["unknown name 'elbow'", "valid names: j1, j2"],
    );
    expect_error(GOOD, &["--v0", "j1:3"], &["--v0", "NAME=VALUE"]);
    expect_error(GOOD, &["--gravity", "0,0"], &["--gravity"]);
    expect_error(
        GOOD,
        &["--output-every", "0.0015"],
        &["--output-every", "multiple"],
    );
    expect_error(GOOD, &["--integrator", "verlet"], &["verlet"]);
    expect_error(
        GOOD,
        &["--gravity", "0,nan,-9.81"],
        &["--gravity", "finite"],
    );
    expect_error(GOOD, &["--duration", "-1"], &["--duration"]);
    let massive_base = GOOD.replace(
        "<link name=\"base\"/>",
        r#"<link name="base"><inertial><mass value="3"/>
           <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>"#,
    );
    expect_error(
        &massive_base,
        &[
            "--floating-base",
            "--q0",
            "base_qx=0,base_qy=0,base_qz=0,base_qw=0",
        ],
        &["base quaternion", "zero"],
    );
    // A massless root cannot float: rotating it about j1's axis moves nothing.
    expect_error(
        GOOD,
        &["--floating-base"],
        &["joint 'root_joint'", "floating base", "singular"],
    );
    let o = soft_skin(&["simulate", "--urdf", "x.urdf"]);
    assert_eq!(o.status.code(), Some(2), "a missing --csv is a usage error");
}

#[test]
fn unwritable_csv() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("robot.urdf");
    std::fs::write(&path, GOOD).unwrap();
    let o = soft_skin(&[
        "simulate",
        "--urdf",
        path.to_str().unwrap(),
        "--csv",
        "/nonexistent/dir/out.csv",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("/nonexistent/dir/out.csv"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn unresolved_meshes_are_a_warning_not_an_error() {
    let with_mesh = GOOD.replace(
        "  </link>\n  <joint name=\"j2\"",
        "    <collision><geometry><mesh filename=\"package://nowhere/m.stl\"/></geometry></collision>\n  </link>\n  <joint name=\"j2\"",
    );
    let (code, err, _) = run_urdf(&with_mesh, &[]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("warning:") && err.contains("package://nowhere/m.stl"),
        "{err}"
    );
}

#[test]
fn mimic_is_ignored_with_a_warning() {
    let mimic = GOOD.replace(
        "<axis xyz=\"0 1 0\"/>\n  </joint>\n  <link name=\"l2\">",
        "<axis xyz=\"0 1 0\"/>\n    <mimic joint=\"j1\"/>\n  </joint>\n  <link name=\"l2\">",
    );
    let (code, err, _) = run_urdf(&mimic, &[]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("joint 'j2'") && err.contains("<mimic> is ignored"),
        "{err}"
    );
}

#[test]
fn the_state_diverging_is_reported_not_a_panic() {
    // 1e300 N·m on a 1 kg link overflows to infinity within a step.
    let (code, err, _) = run_urdf(GOOD, &["--torque", "j1=1e300,j2=-1e300"]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("diverged"), "{err}");
}

#[test]
fn shared_robots_load_without_error() {
    for p in [
        "urdf/panda/panda.urdf",
        "urdf/panda/panda_collision.urdf",
        "urdf/ur5/ur5_robot.urdf",
        "urdf/talos/talos_reduced.urdf",
        "urdf/double_pendulum/double_pendulum.urdf",
        "urdf/double_pendulum/double_pendulum_simple.urdf",
    ] {
        let urdf = shared(p);
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("o.csv");
        let o = soft_skin(&[
            "simulate",
            "--urdf",
            urdf.to_str().unwrap(),
            "--duration",
            "0.01",
            "--package-path",
            shared("urdf").to_str().unwrap(),
            "--csv",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{p}: {}", stderr(&o));
        assert!(Path::new(&out).exists());
    }
}
