//! Joint friction and damping against closed forms: dry friction stops a joint and holds it
//! exactly (no creep), lets it slide with the excess torque, and leaves a pendulum inside its
//! band; a mass on a spring with dry friction loses 2f/k of amplitude per half period; viscous
//! damping taken implicitly is bounded at any damping/inertia ratio and keeps RK4's order
//! where it is not stiff.

use soft_skin::dynamics::{Inputs, Integrator, JointControl, State, Stepper};
use soft_skin::model::{load_urdf_str, LoadOptions, Model};
use std::path::Path;

/// One link on a joint of `kind` about/along y, its CoG `l` from the axis, with `<dynamics>`.
fn one_joint(kind: &str, mass: f64, l: f64, inertia: f64, damping: f64, friction: f64) -> Model {
    let urdf = format!(
        r#"<robot name="one"><link name="base"/>
        <joint name="j" type="{kind}"><parent link="base"/><child link="l"/>
          <axis xyz="0 1 0"/><limit lower="-100" upper="100" effort="1e9" velocity="1e9"/>
          <dynamics damping="{damping}" friction="{friction}"/></joint>
        <link name="l"><inertial><origin xyz="0 0 {z}"/><mass value="{mass}"/>
          <inertia ixx="{inertia}" ixy="0" ixz="0" iyy="{inertia}" iyz="0" izz="{inertia}"/>
        </inertial></link></robot>"#,
        z = -l
    );
    load_urdf_str(&urdf, Path::new("one.urdf"), &LoadOptions::default())
        .unwrap()
        .model
}

struct Run {
    model: Model,
    stepper: Stepper,
    state: State,
    inputs: Inputs,
}

impl Run {
    fn new(model: Model, integrator: Integrator, gravity: bool) -> Run {
        let mut model = model;
        if !gravity {
            model.gravity = soft_skin::dynamics::spatial::Vec3::zeros();
        }
        Run {
            stepper: Stepper::new(&model, integrator),
            state: State::new(&model),
            inputs: Inputs::new(&model),
            model,
        }
    }
    fn step(&mut self, h: f64) {
        self.stepper
            .step(&self.model, &mut self.state, &self.inputs, h);
    }
}

#[test]
fn below_its_friction_a_joint_stays_exactly_at_rest() {
    for integrator in [Integrator::Rk4, Integrator::SemiImplicitEuler] {
        // 0.5 kg·m² about the axis; 2 N·m of friction, 1.9 N·m applied.
        let mut r = Run::new(
            one_joint("revolute", 1.0, 0.0, 0.5, 0.0, 2.0),
            integrator,
            false,
        );
        r.inputs.tau[0] = 1.9;
        for _ in 0..1000 {
            r.step(1e-3);
            assert_eq!(r.state.v[0], 0.0, "{integrator:?}: no creep");
            assert_eq!(r.state.q[0], 0.0, "{integrator:?}: no creep");
        }
    }
}

#[test]
fn above_its_friction_a_joint_accelerates_with_the_excess() {
    let (i, f, tau) = (0.5, 2.0, 3.0);
    let a = (tau - f) / i;
    for (integrator, h) in [
        (Integrator::Rk4, 1e-3),
        (Integrator::SemiImplicitEuler, 1e-3),
    ] {
        let mut r = Run::new(
            one_joint("revolute", 1.0, 0.0, i, 0.0, f),
            integrator,
            false,
        );
        r.inputs.tau[0] = tau;
        let n = 1000;
        for _ in 0..n {
            r.step(h);
        }
        let t = n as f64 * h;
        let v_err = (r.state.v[0] - a * t).abs() / (a * t);
        assert!(
            v_err < 1e-12,
            "{integrator:?}: v {} vs {}",
            r.state.v[0],
            a * t
        );
        if integrator == Integrator::Rk4 {
            // RK4 and the h/2 carry are exact for a constant torque.
            let q_err = (r.state.q[0] - 0.5 * a * t * t).abs() / (0.5 * a * t * t);
            assert!(q_err < 1e-12, "q {} vs {}", r.state.q[0], 0.5 * a * t * t);
        }
        // And the other way.
        let mut r = Run::new(
            one_joint("prismatic", i, 0.0, 1.0, 0.0, f),
            integrator,
            false,
        );
        r.inputs.tau[0] = -tau;
        for _ in 0..n {
            r.step(h);
        }
        assert!(
            (r.state.v[0] + a * t).abs() < 1e-12 * a * t,
            "{}",
            r.state.v[0]
        );
    }
}

#[test]
fn a_pendulum_with_dry_friction_stops_inside_its_band() {
    // m g l sin θ ≤ f at rest: with m = 1, l = 0.5, f = 1.5 the band is |θ| ≤ 0.3102 rad.
    let (m, l, f): (f64, f64, f64) = (1.0, 0.5, 1.5);
    let band = (f / (m * 9.81 * l)).asin();
    for integrator in [Integrator::Rk4, Integrator::SemiImplicitEuler] {
        let mut r = Run::new(
            one_joint("continuous", m, l, 1e-3, 0.0, f),
            integrator,
            true,
        );
        r.state.q[0] = 1.2;
        let mut stopped = false;
        for n in 0..20_000 {
            r.step(1e-3);
            assert!(r.state.v[0].is_finite());
            stopped |= r.state.v[0] == 0.0 && n > 10;
        }
        assert!(stopped, "{integrator:?}: it stops");
        let q_end = r.state.q[0];
        assert_eq!(r.state.v[0], 0.0, "{integrator:?}: at rest at the end");
        assert!(
            q_end.abs() <= band * (1.0 + 1e-9),
            "{integrator:?}: {q_end} outside ±{band}"
        );
        // It moved, and it stays where it stopped.
        assert!(q_end != 1.2);
        let before = r.state.q[0];
        for _ in 0..1000 {
            r.step(1e-3);
        }
        assert_eq!(r.state.q[0], before, "{integrator:?}: stuck, no creep");
    }
}

#[test]
fn a_spring_with_dry_friction_loses_two_f_over_k_per_half_period() {
    // Prismatic mass m on a spring k (the stepper's joint-space hold about 0), friction f:
    // every half period the amplitude drops by exactly 2 f / k, until |k x| ≤ f at a turn.
    let (m, k, f, a0): (f64, f64, f64, f64) = (2.0, 800.0, 3.0, 0.05);
    let model = one_joint("prismatic", m, 0.0, 1.0, 0.0, f);
    let mut r = Run::new(model, Integrator::Rk4, false);
    r.stepper.control = JointControl {
        gravity_compensation: false,
        kp: nalgebra::DVector::from_element(1, k),
        kd: nalgebra::DVector::zeros(1),
        q_ref: nalgebra::DVector::zeros(1),
        ..Default::default()
    };
    r.state.q[0] = a0;
    let h = 1e-5;
    let mut turns = vec![a0];
    let mut prev_v = 0.0f64;
    for _ in 0..400_000 {
        r.step(h);
        let v = r.state.v[0];
        // A turn: the velocity was nonzero and is now at rest or reversed.
        if prev_v != 0.0 && (v == 0.0 || v.signum() != prev_v.signum()) {
            turns.push(r.state.q[0]);
        }
        prev_v = v;
    }
    let drop = 2.0 * f / k;
    let expected: Vec<f64> = (0..turns.len())
        .map(|n| (a0 - n as f64 * drop) * if n % 2 == 0 { 1.0 } else { -1.0 })
        .collect();
    assert!(turns.len() >= 6, "turns {turns:?}");
    for (n, (got, want)) in turns.iter().zip(&expected).enumerate() {
        let err = (got - want).abs() / a0;
        assert!(err < 1e-6, "turn {n}: {got} vs {want} (rel {err:e})");
    }
    // It ends inside the band, at rest.
    assert_eq!(r.state.v[0], 0.0);
    assert!(
        (k * r.state.q[0]).abs() <= f * (1.0 + 1e-9),
        "{}",
        r.state.q[0]
    );
}

#[test]
fn stiff_damping_is_bounded_at_any_ratio() {
    // A 10 ms step, damping/inertia ratios up to 1e9 s⁻¹: |v| never grows and ends at rest.
    for integrator in [Integrator::Rk4, Integrator::SemiImplicitEuler] {
        for ratio in [1e0, 1e2, 1e4, 1e6, 1e9] {
            let i = 1e-5;
            let mut r = Run::new(
                one_joint("revolute", 1e-3, 0.0, i, ratio * i, 0.0),
                integrator,
                false,
            );
            r.state.v[0] = 1.0;
            let mut last = 1.0f64;
            for _ in 0..1000 {
                r.step(1e-2);
                let v = r.state.v[0];
                assert!(
                    v.is_finite() && v.abs() <= last,
                    "{integrator:?} b/I {ratio:e}: {v}"
                );
                last = v.abs();
            }
            assert!(
                last < 1e-3 || ratio < 1e2,
                "{integrator:?} b/I {ratio:e}: {last}"
            );
        }
    }
}

#[test]
fn rk4_keeps_its_order_where_damping_is_not_stiff() {
    // v' = −(b/I) v exactly: v = v0 e^(−bt/I). Halving h divides RK4's error by ~16.
    let (i, b) = (0.5, 0.5);
    let err = |h: f64| {
        let mut r = Run::new(
            one_joint("revolute", 1.0, 0.0, i, b, 0.0),
            Integrator::Rk4,
            false,
        );
        r.state.v[0] = 1.0;
        let n = (1.0 / h).round() as usize;
        for _ in 0..n {
            r.step(h);
        }
        (r.state.v[0] - (-b / i * 1.0f64).exp()).abs()
    };
    let (e1, e2) = (err(0.02), err(0.01));
    let order = (e1 / e2).log2();
    assert!(order > 3.8, "order {order:.2} ({e1:e}, {e2:e})");
    assert!(e2 < 1e-9, "{e2:e}");
}

#[test]
fn armature_adds_to_the_joints_inertia_everywhere() {
    // A rotor of 0.3 kg·m² on a joint of 0.5: τ = 1 N·m gives 1/0.8 rad/s², and CRBA, RNEA and
    // the energy agree.
    let mut model = one_joint("revolute", 1.0, 0.0, 0.5, 0.0, 0.0);
    model.gravity = soft_skin::dynamics::spatial::Vec3::zeros();
    model.bodies[0].armature = 0.3;
    let mut s = soft_skin::dynamics::Scratch::new(&model);
    let mut state = State::new(&model);
    let mut inputs = Inputs::new(&model);
    inputs.tau[0] = 1.0;
    soft_skin::dynamics::aba::aba(&model, &state, &inputs, &mut s);
    assert!((s.qdd[0] - 1.0 / 0.8).abs() < 1e-15, "{}", s.qdd[0]);
    soft_skin::dynamics::crba::crba(&model, &state.q, &mut s);
    assert!((s.mass_matrix[(0, 0)] - 0.8).abs() < 1e-15);
    let qdd = s.qdd.clone();
    soft_skin::dynamics::rnea::rnea(&model, &state.q, &state.v, &qdd, &[], &mut s);
    assert!((s.tau[0] - 1.0).abs() < 1e-15, "{}", s.tau[0]);
    state.v[0] = 2.0;
    soft_skin::dynamics::kinematics::forward_kinematics(&model, &state.q, &state.v, &mut s);
    let e = soft_skin::dynamics::kinematics::energy(&model, &s);
    assert!((e.kinetic - 0.5 * 0.8 * 4.0).abs() < 1e-14, "{}", e.kinetic);
}

#[test]
fn a_scene_sets_armature_by_joint_name() {
    use soft_skin::sim::scene::SceneFile;
    use soft_skin::sim::world::World;
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("p.urdf"),
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/pendulum.urdf"))
            .unwrap(),
    )
    .unwrap();
    let urdf = std::fs::read_to_string(dir.path().join("p.urdf")).unwrap();
    let joint = urdf
        .split("<joint name=\"")
        .nth(1)
        .and_then(|s| s.split('"').next())
        .unwrap()
        .to_string();
    let scene = |extra: &str| {
        SceneFile::parse(
            &format!("dt = 0.001\n[[body]]\nname = \"p\"\nurdf = \"p.urdf\"\n{extra}\n"),
            dir.path(),
        )
    };
    let w = World::new(&scene(&format!("armature = {{ {joint} = 0.25 }}")).unwrap()).unwrap();
    let b = w.bodies[0]
        .model
        .bodies
        .iter()
        .find(|b| b.joint == joint)
        .unwrap();
    assert_eq!(b.armature, 0.25);
    let e = World::new(&scene("armature = { nope = 0.25 }").unwrap())
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("armature") && e.contains("no 1-DOF joint 'nope'"),
        "{e}"
    );
    let e = scene(&format!("armature = {{ {joint} = -1 }}")).and_then(|s| s.check().map(|_| s));
    assert!(e.is_err(), "a negative armature is refused");
}
