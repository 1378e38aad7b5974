//! Closed forms and conservation laws: a pendulum's small-oscillation period, energy drift of
//! the undamped bundled arm under RK4, momentum of a free-floating robot in zero gravity.

mod common;
use common::*;
use soft_skin::dynamics::kinematics::{energy, forward_kinematics, momentum};
use soft_skin::dynamics::spatial::Vec3;
use soft_skin::dynamics::{Inputs, Integrator, Scratch, State, Stepper};
use soft_skin::model::{load_urdf, BaseMode, LoadOptions, Model};
use soft_skin::sim::{self, RunConfig};

fn bundled(name: &str, base: BaseMode) -> Model {
    let opts = LoadOptions {
        base,
        ..Default::default()
    };
    let mut m = load_urdf(&repo(&format!("urdf/{name}")), &opts)
        .unwrap()
        .model;
    m.joint_damping = false;
    m
}

#[test]
fn simple_pendulum_small_oscillation_period() {
    // Bob: m = 1 kg, sphere r = 0.05 m (I_com = 2/5 m r² = 0.001), 0.5 m below the pivot.
    let (m, d, i_com, g): (f64, f64, f64, f64) = (1.0, 0.5, 0.001, 9.81);
    let t0 = 2.0 * std::f64::consts::PI * ((i_com + m * d * d) / (m * g * d)).sqrt();
    let model = bundled("pendulum.urdf", BaseMode::Auto);
    let mut state = State::new(&model);
    let amp = 1e-3;
    state.q[0] = amp;
    let cfg = RunConfig {
        integrator: Integrator::Rk4,
        dt: 1e-4,
        steps: 100_000,
        output_every: 1,
        gravity_compensation: false,
        joint_limits: false,
        adaptive: None,
    };
    // Downward zero crossings of the angle, linearly interpolated.
    let mut prev: Option<(f64, f64)> = None;
    let mut crossings = Vec::new();
    sim::run(&model, &mut state, &Inputs::new(&model), &cfg, |s, _| {
        let (t, q) = (s.t, s.q[0]);
        if let Some((tp, qp)) = prev {
            if qp > 0.0 && q <= 0.0 {
                crossings.push(tp + (t - tp) * qp / (qp - q));
            }
        }
        prev = Some((t, q));
        Ok(())
    })
    .unwrap();
    assert!(crossings.len() >= 6, "{crossings:?}");
    let n = crossings.len() - 1;
    let period = (crossings[n] - crossings[0]) / n as f64;
    // Finite amplitude lengthens the period by θ₀²/16 (6e-8 here).
    let expected = t0 * (1.0 + amp * amp / 16.0);
    let rel = (period - expected).abs() / expected;
    println!(
        "pendulum: period {period:.12} s, closed form {expected:.12} s, relative error {rel:.2e}"
    );
    // Measured 4e-14: well below the θ₀²/16 correction (6e-8), which this tells from none.
    assert!(
        rel < 5e-12,
        "period {period} s vs {expected} s: rel {rel:e}"
    );
}

#[test]
fn undamped_arm_conserves_energy_under_rk4() {
    // The arm hung from a ceiling (gravity +z in its frame) and let go from a pose 0.5–1.2 rad
    // off its hanging equilibrium: it swings and tumbles (joint rates up to ~80 rad/s) for 10 s.
    // A fall from the upright pose whips the distal links past 100 rad/s; RK4 at 1 ms then
    // drifts by a few 1e-6 (see README).
    let mut model = bundled("arm7.urdf", BaseMode::Auto);
    model.gravity = Vec3::new(0.0, 0.0, 9.81);
    let mut state = State::new(&model);
    for (j, q) in [(1, 1.2), (2, 0.5), (3, -0.5), (5, 1.0)] {
        state.q[j] = q;
    }
    let cfg = RunConfig {
        integrator: Integrator::Rk4,
        dt: 1e-3,
        steps: 10_000,
        output_every: 1,
        gravity_compensation: false,
        joint_limits: false,
        adaptive: None,
    };
    let mut e0 = None;
    let mut worst: f64 = 0.0;
    let mut max_ke: f64 = 0.0;
    sim::run(&model, &mut state, &Inputs::new(&model), &cfg, |_, e| {
        let e_now = e.mechanical();
        let e_start = *e0.get_or_insert(e_now);
        worst = worst.max((e_now - e_start).abs() / e_start.abs());
        max_ke = max_ke.max(e.kinetic);
        Ok(())
    })
    .unwrap();
    println!("arm7: RK4 dt=1e-3, 10 s: max |E - E0| / |E0| = {worst:.2e} (max KE {max_ke:.1} J)");
    assert!(
        max_ke > 10.0,
        "the arm must really move (max KE {max_ke} J)"
    );
    assert!(worst < 1e-6, "relative energy drift {worst:e} over 10 s");
}

#[test]
fn free_floating_robot_keeps_momentum_in_zero_gravity() {
    for (name, urdf) in [
        ("arm7", repo("urdf/arm7.urdf")),
        ("talos", shared("urdf/talos/talos_reduced.urdf")),
    ] {
        let opts = LoadOptions {
            base: BaseMode::Floating,
            ..Default::default()
        };
        let mut model = load_urdf(&urdf, &opts).unwrap().model;
        model.joint_damping = false;
        model.gravity = Vec3::zeros();
        let mut state = State::new(&model);
        state.q[3] = 0.3;
        state.q[6] = (1.0f64 - 0.09).sqrt();
        for k in 0..model.nv {
            state.v[k] = 0.7 * ((k as f64) * 1.3).sin();
        }
        for k in 7..model.nq {
            state.q[k] = 0.4 * ((k as f64) * 0.7).cos();
        }
        let mut s = Scratch::new(&model);
        forward_kinematics(&model, &state.q, &state.v, &mut s);
        let h0 = momentum(&model, &s);
        let e0 = energy(&model, &s).mechanical();
        let mut stepper = Stepper::new(&model, Integrator::Rk4);
        let inputs = Inputs::new(&model);
        let (mut dl, mut da): (f64, f64) = (0.0, 0.0);
        for _ in 0..2000 {
            stepper.step(&model, &mut state, &inputs, 5e-4);
            forward_kinematics(&model, &state.q, &state.v, &mut s);
            let h = momentum(&model, &s);
            dl = dl.max((h.f - h0.f).norm() / h0.f.norm());
            da = da.max((h.n - h0.n).norm() / h0.n.norm());
        }
        let e1 = energy(&model, &s).mechanical();
        println!(
            "{name}: floating, zero gravity, RK4 dt=5e-4, 1 s: linear momentum drift {dl:.2e}, \
             angular {da:.2e}, energy {:.2e} (relative)",
            (e1 - e0).abs() / e0
        );
        assert!(
            h0.f.norm() > 1.0 && h0.n.norm() > 0.1,
            "{name}: a real tumble"
        );
        // About 100× the drifts measured (docs/benchmarks.md: 4e-14 and 1e-14), so that a
        // regression shows.
        assert!(dl < 4e-12, "{name}: linear momentum drift {dl:e}");
        assert!(da < 4e-12, "{name}: angular momentum drift {da:e}");
        assert!((e1 - e0).abs() / e0 < 1e-12, "{name}: energy {e0} -> {e1}");
    }
}

#[test]
fn gravity_compensation_holds_the_arm_still() {
    // RNEA's g(q) added to the torques makes every configuration an equilibrium.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("held.csv");
    let o = soft_skin(&[
        "simulate",
        "--urdf",
        repo("urdf/arm7.urdf").to_str().unwrap(),
        "--q0",
        "joint2=0.8,joint4=-1.1,joint6=0.5",
        "--gravity-compensation",
        "--no-joint-damping",
        "--duration",
        "2",
        "--csv",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let t = soft_skin::cli::csv::Table::read(&out).unwrap();
    // Every joint of the seven stays where it started.
    let start = [0.0, 0.8, 0.0, -1.1, 0.0, 0.5, 0.0];
    let mut worst: f64 = 0.0;
    for (k, q0) in start.iter().enumerate() {
        let c = t.column(&format!("q_joint{}", k + 1)).unwrap();
        for r in &t.rows {
            worst = worst.max((r[c] - q0).abs());
        }
    }
    println!("gravity compensation: every joint within {worst:.2e} rad of its start over 2 s");
    assert!(worst < 1e-12, "a joint moved by {worst:e} rad");
    let q2 = t.column("q_joint2").unwrap();
    // Without it the arm falls.
    let o = soft_skin(&[
        "simulate",
        "--urdf",
        repo("urdf/arm7.urdf").to_str().unwrap(),
        "--q0",
        "joint2=0.8,joint4=-1.1,joint6=0.5",
        "--duration",
        "0.2",
        "--csv",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let t = soft_skin::cli::csv::Table::read(&out).unwrap();
    let last = t.rows.last().unwrap()[q2];
    assert!((last - 0.8).abs() > 1e-2, "{last}");
}

/// Joint-limit stops are internal to the articulated body: the bundled arm, floating, tumbling
/// in zero gravity with its joints slammed into their limits over and over (the skeleton-only
/// loop, fixed and adaptive steps), keeps its momentum as well as without limits (where only
/// RK4's own drift on the base's rotation is left). Putting a joint back on its limit changed
/// it by 8e-4 of it over three stops before the base took the difference back.
#[test]
fn joint_limit_stops_keep_a_floating_robots_momentum() {
    let opts = LoadOptions {
        base: BaseMode::Floating,
        ..Default::default()
    };
    let mut model = load_urdf(&repo("urdf/arm7.urdf"), &opts).unwrap().model;
    model.joint_damping = false;
    model.gravity = Vec3::zeros();
    let tolerance = soft_skin::sim::adaptive::Tolerance {
        rtol: 1e-3,
        atol: 1e-3,
    };
    for adaptive in [None, Some(tolerance)] {
        let mut drift = [(0.0, 0.0); 2];
        for joint_limits in [false, true] {
            let mut state = State::new(&model);
            for k in 0..model.nv {
                state.v[k] = 6.0 * ((k as f64) * 1.7).sin();
            }
            let mut s = Scratch::new(&model);
            forward_kinematics(&model, &state.q, &state.v, &mut s);
            let h0 = momentum(&model, &s);
            let cfg = RunConfig {
                integrator: Integrator::Rk4,
                dt: 1e-3,
                steps: 1000,
                output_every: 1,
                gravity_compensation: false,
                joint_limits,
                adaptive,
            };
            let (mut dl, mut da, mut at_limit): (f64, f64, usize) = (0.0, 0.0, 0);
            sim::run(&model, &mut state, &Inputs::new(&model), &cfg, |st, _| {
                forward_kinematics(&model, &st.q, &st.v, &mut s);
                let h = momentum(&model, &s);
                dl = dl.max((h.f - h0.f).norm() / h0.f.norm());
                da = da.max((h.n - h0.n).norm() / h0.n.norm());
                at_limit += (model.bodies.iter())
                    .filter(|b| {
                        let q = st.q[b.idx_q];
                        b.limits.lower.is_finite() && (q == b.limits.lower || q == b.limits.upper)
                    })
                    .count();
                Ok(())
            })
            .unwrap();
            println!(
                "floating arm7, zero gravity, 1 s, adaptive {}, limits {joint_limits}: \
                 {at_limit} joint-rows on a limit, momentum drift linear {dl:.2e}, angular \
                 {da:.2e} (relative)",
                adaptive.is_some()
            );
            assert_eq!(at_limit > 100, joint_limits, "{at_limit} rows on a limit");
            drift[joint_limits as usize] = (dl, da);
        }
        let ([free_l, free_a], [lim_l, lim_a]) =
            ([drift[0].0, drift[0].1], [drift[1].0, drift[1].1]);
        assert!(lim_l < 1e-9 && lim_a < 1e-8, "{lim_l:e} {lim_a:e}");
        assert!(lim_l < 10.0 * free_l + 1e-11 && lim_a < 10.0 * free_a + 1e-11);
    }
}
