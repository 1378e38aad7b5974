//! Loading as tolerant as urdfdom and Pinocchio, and honest about it (through the binary):
//! other schemas' elements are not URDF and change nothing; a tensor that is not positive
//! semi-definite and a massless moving link are repaired with a warning naming file, line and
//! link, or refused with `--strict` (and the scene key `strict`).

mod common;
use common::*;

/// The shared two-joint arm with a collision box on each link (so that it is coated from its
/// geometry).
fn arm() -> String {
    let with_box = |size: &str| {
        format!(
            "    </inertial>\n    <collision><origin xyz=\"0 0 0.2\"/><geometry>\
             <box size=\"{size}\"/></geometry></collision>\n  </link>"
        )
    };
    // The first replacement leaves only the second link's closing to match.
    let arm = TWO_JOINTS
        .replacen("    </inertial>\n  </link>", &with_box("0.05 0.05 0.4"), 1)
        .replacen("    </inertial>\n  </link>", &with_box("0.04 0.04 0.4"), 1);
    assert_eq!(arm.matches("<collision>").count(), 2, "{arm}");
    arm
}

/// What Gazebo, ros2_control and exporters put beside the URDF: a `<gazebo>` block with its own
/// `<material>` (a name where URDF has numbers), a `<transmission>`, a `<ros2_control>`, a
/// material's `<texture/>` without a file, and an element urdfdom does not know.
const FOREIGN: &[(&str, &str)] = &[
    (
        "<link name=\"base\"/>",
        "<gazebo reference=\"l1\"><material value=\"PR2/wheel_l\"/><mu1 value=\"high\"/></gazebo>\n\
         <link name=\"base\"/>\n\
         <material name=\"skin\"><color rgba=\"1 0.5 0.5 1\"/><texture/></material>",
    ),
    (
        "</robot>",
        "<transmission name=\"t1\"><type>transmission_interface/SimpleTransmission</type>\
         <joint name=\"j1\"><hardwareInterface>hardware_interface/EffortJointInterface\
         </hardwareInterface></joint><actuator name=\"m1\"><mechanicalReduction>x\
         </mechanicalReduction></actuator></transmission>\n\
         <ros2_control name=\"arm\" type=\"system\"><joint name=\"j1\">\
         <param name=\"p\">not a number</param></joint></ros2_control>\n</robot>",
    ),
    (
        "<geometry><box size=\"0.04 0.04 0.4\"/></geometry>",
        "<geometry><box size=\"0.04 0.04 0.4\"/></geometry><verbose value=\"Yes\"/>",
    ),
];

fn with_foreign(text: &str) -> String {
    FOREIGN
        .iter()
        .fold(text.to_string(), |t, (from, to)| t.replacen(from, to, 1))
}

/// `soft_skin ARGS… --urdf <text written to robot.urdf>`: (exit status, stdout, stderr, path).
fn run(urdf: &str, args: &[&str]) -> (i32, String, String, String) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("robot.urdf");
    std::fs::write(&path, urdf).unwrap();
    let csv = dir.path().join("out.csv");
    let mut all: Vec<&str> = args.to_vec();
    let (p, c) = (path.to_str().unwrap(), csv.to_str().unwrap());
    all.extend_from_slice(&["--urdf", p]);
    if args[0] == "simulate" {
        all.extend_from_slice(&["--duration", "0.2", "--csv", c]);
    }
    let o = soft_skin(&all);
    let err = stderr(&o);
    assert!(!err.contains("panicked"), "{err}");
    let out = if args[0] == "simulate" && o.status.success() {
        std::fs::read_to_string(&csv).unwrap()
    } else {
        stdout(&o)
    };
    (o.status.code().unwrap_or(-1), out, err, p.to_string())
}

#[test]
fn other_schemas_change_nothing() {
    let (code, plain, err, _) = run(&arm(), &["simulate"]);
    assert_eq!(code, 0, "{err}");
    let (code, foreign, err, _) = run(&with_foreign(&arm()), &["simulate"]);
    assert_eq!(code, 0, "{err}");
    assert!(!err.contains("warning"), "nothing to warn about: {err}");
    // The same model: the trajectory is bit for bit the plain URDF's.
    assert_eq!(plain, foreign);
    let (code, plain, _, _) = run(&arm(), &["coat", "--json"]);
    let (code2, foreign, err, _) = run(&with_foreign(&arm()), &["coat", "--json"]);
    assert_eq!((code, code2), (0, 0), "{err}");
    let strip = |s: &str| {
        s.lines()
            .filter(|l| !l.contains("coating_s"))
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(strip(&plain), strip(&foreign));
}

#[test]
fn lines_stay_where_they_were() {
    // Blanking the foreign elements keeps every line: an error below them names its own line.
    let bad = with_foreign(&arm()).replace("<axis xyz=\"0 1 0\"/>", "<axis xyz=\"0 nan 0\"/>");
    let line = 1 + bad.lines().position(|l| l.contains("0 nan 0")).unwrap();
    let (code, _, err, path) = run(&bad, &["simulate"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains(&format!("{path}:{line}:")),
        "line {line}: {err}"
    );
    // URDF's own elements are still checked inside a link.
    let bad = arm().replace("<mass value=\"0.5\"/>", "<mass value=\"heavy\"/>");
    let (code, _, err, _) = run(&bad, &["simulate"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("'heavy' is not a number"), "{err}");
}

/// Eigenvalues of a symmetric 3×3 (Jacobi), to check the printed ones independently.
fn eigenvalues(mut a: [[f64; 3]; 3]) -> [f64; 3] {
    for _ in 0..50 {
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q].abs() < 1e-300 {
                continue;
            }
            let theta = 0.5 * (2.0 * a[p][q]).atan2(a[q][q] - a[p][p]);
            let (c, s) = (theta.cos(), theta.sin());
            let mut r = [[0.0; 3]; 3];
            for (i, row) in r.iter_mut().enumerate() {
                row[i] = 1.0;
            }
            r[p][p] = c;
            r[q][q] = c;
            r[p][q] = s;
            r[q][p] = -s;
            let mut t = [[0.0; 3]; 3];
            for i in 0..3 {
                for j in 0..3 {
                    for k in 0..3 {
                        for l in 0..3 {
                            t[i][j] += r[k][i] * a[k][l] * r[l][j];
                        }
                    }
                }
            }
            a = t;
        }
    }
    let mut e = [a[0][0], a[1][1], a[2][2]];
    e.sort_by(f64::total_cmp);
    e
}

fn numbers_after(s: &str, key: &str) -> Vec<f64> {
    let at = s.find(key).unwrap_or_else(|| panic!("{key:?} in {s}")) + key.len();
    s[at..]
        .split(|c: char| c == ',' || c.is_whitespace() || c == ')')
        .filter(|t| !t.is_empty())
        .take(3)
        .map(|t| t.parse().unwrap_or_else(|_| panic!("{t:?} in {s}")))
        .collect()
}

#[test]
fn a_tensor_that_is_not_positive_semi_definite_is_repaired_or_refused() {
    // TIAGo's antenna links: eigenvalues 9.1e-8, −3.5e-8, 3.5e-8 kg·m².
    let tensor = [
        [3.5e-8, 0.0, 0.0],
        [0.0, 2.8e-8, 6.3e-8],
        [0.0, 6.3e-8, 2.8e-8],
    ];
    let bad = arm().replace(
        "ixx=\"0.005\" ixy=\"0\" ixz=\"0\" iyy=\"0.005\" iyz=\"0\" izz=\"0.002\"",
        "ixx=\"3.5e-8\" ixy=\"0\" ixz=\"0\" iyy=\"2.8e-8\" iyz=\"6.3e-8\" izz=\"2.8e-8\"",
    );
    let line = 1 + bad
        .lines()
        .position(|l| l.contains("<link name=\"l2\">"))
        .unwrap();
    let (code, _, err, path) = run(&bad, &["simulate"]);
    assert_eq!(code, 0, "{err}");
    let w = err
        .lines()
        .find(|l| l.contains("not positive semi-definite"))
        .unwrap_or_else(|| panic!("no warning: {err}"));
    assert!(
        w.starts_with(&format!("warning: {path}:{line}: link 'l2'")),
        "{w}"
    );
    let before = numbers_after(w, "(eigenvalues ");
    let mut sorted = before.clone();
    sorted.sort_by(f64::total_cmp);
    let want = eigenvalues(tensor);
    for (a, b) in sorted.iter().zip(want) {
        assert!(
            (a - b).abs() <= 1e-3 * b.abs() + 1e-11,
            "{sorted:?} vs {want:?}"
        );
    }
    let after = numbers_after(w, "repaired to eigenvalues ");
    let largest = before.iter().copied().fold(f64::MIN, f64::max);
    for (b, a) in before.iter().zip(&after) {
        // Those below the floor raised to it; the others kept.
        let expect = b.max(1e-3 * largest);
        assert!(
            (a - expect).abs() <= 1e-3 * expect,
            "{before:?} → {after:?}"
        );
    }
    // Refused when strict, from the command line and from a scene.
    let (code, _, err, path) = run(&bad, &["simulate", "--strict"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains(&format!("{path}:{line}: link 'l2'")) && err.contains("(strict)"));
    let (code, _, err, _) = run(&bad, &["coat", "--strict"]);
    assert_eq!(code, 2, "{err}");
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("arm.urdf"), &bad).unwrap();
    let scene = dir.path().join("s.scene.toml");
    for (strict, status) in [("false", 0), ("true", 2)] {
        std::fs::write(
            &scene,
            format!(
                "dt = 0.001\n[[body]]\nname = \"arm\"\nurdf = \"arm.urdf\"\nstrict = {strict}\n"
            ),
        )
        .unwrap();
        let csv = dir.path().join("s.csv");
        let o = soft_skin(&[
            "simulate",
            "--scene",
            scene.to_str().unwrap(),
            "--duration",
            "0.01",
            "--csv",
            csv.to_str().unwrap(),
        ]);
        assert_eq!(
            o.status.code(),
            Some(status),
            "strict = {strict}: {}",
            stderr(&o)
        );
    }
}

#[test]
fn rounding_noise_is_not_a_repair() {
    // iCub's exporter writes ±1e-20 kg·m² for zero: no warning, and it runs.
    let noisy = arm().replace(
        "ixx=\"0.005\" ixy=\"0\" ixz=\"0\" iyy=\"0.005\" iyz=\"0\" izz=\"0.002\"",
        "ixx=\"0.005\" ixy=\"1.355e-20\" ixz=\"0\" iyy=\"0.005\" iyz=\"0\" izz=\"0.002\"",
    );
    let (code, _, err, _) = run(&noisy, &["simulate"]);
    assert_eq!(code, 0, "{err}");
    assert!(!err.contains("repaired"), "{err}");
}

#[test]
fn a_massless_moving_link_gets_a_bounded_mass_or_is_refused() {
    let arm = arm();
    let start = arm.find("<link name=\"l2\">").unwrap();
    let end = arm[start..].find("</link>").unwrap() + start + "</link>".len();
    let massless = format!("{}<link name=\"l2\"/>{}", &arm[..start], &arm[end..]);
    let line = 1 + massless
        .lines()
        .position(|l| l.contains("<link name=\"l2\"/>"))
        .unwrap();
    let (code, csv, err, path) = run(&massless, &["simulate"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains(&format!(
            "warning: {path}:{line}: link 'l2': moves on joint 'j2'"
        )) && err.contains("given 1 g"),
        "{err}"
    );
    assert!(!csv.contains("NaN") && !csv.contains("inf"), "finite");
    assert!(
        err.contains("and an armature of 1e-4 on the joint"),
        "{err}"
    );
    let (code, _, err, _) = run(&massless, &["simulate", "--strict"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("link 'l2'") && err.contains("no mass"),
        "{err}"
    );
    // The library's view: the joint carries the armature.
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("m.urdf");
    std::fs::write(&f, &massless).unwrap();
    let m = soft_skin::model::load_urdf(&f, &Default::default())
        .unwrap()
        .model;
    let b = m.body_index("l2").unwrap();
    assert_eq!(m.bodies[b].armature, 1e-4);
}

/// A moving link with mass and an all-zero inertia tensor (iCub's 1.34 kg head: a point mass that
/// three neck joints turn about its own centre) gets the inertia of a sphere of water of its
/// mass, with a warning naming file, line and link; `--strict` refuses it. (A point mass fixed
/// to a link with inertia is left alone: Talos' force-torque frames, which Pinocchio's
/// references include as they are.)
#[test]
fn a_point_mass_gets_the_inertia_of_a_sphere_or_is_refused() {
    let arm = arm();
    let point = arm.replacen(
        "<inertia ixx=\"0.005\" ixy=\"0\" ixz=\"0\" iyy=\"0.005\" iyz=\"0\" izz=\"0.002\"/>",
        "<inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"/>",
        1,
    );
    assert_ne!(point, arm);
    let (code, csv, err, _) = run(&point, &["simulate"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("link 'l2': moves on joint 'j2' with a mass of")
            && err.contains("zero inertia tensor: given the inertia of a sphere of water"),
        "{err}"
    );
    assert!(!csv.contains("NaN") && !csv.contains("inf"), "finite");
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("p.urdf");
    std::fs::write(&f, &point).unwrap();
    let m = soft_skin::model::load_urdf(&f, &Default::default())
        .unwrap()
        .model;
    let b = &m.bodies[m.body_index("l2").unwrap()];
    let mass = b.inertia.mass;
    let r = (3.0 * mass / (4.0 * std::f64::consts::PI * 1000.0)).cbrt();
    let expect = 0.4 * mass * r * r;
    for k in 0..3 {
        assert!((b.inertia.inertia_com[(k, k)] - expect).abs() < 1e-12 * expect.max(1.0));
    }
    let (code, _, err, _) = run(&point, &["simulate", "--strict"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("link 'l2'") && err.contains("zero inertia tensor (strict)"),
        "{err}"
    );
}
