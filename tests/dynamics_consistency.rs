//! ABA, RNEA and CRBA must agree: `M(q) qdd + h(q, v) = tau` (to 1e-9) at random states, on
//! real robots (fixed and floating base), and `rnea(q, v, aba(q, v, tau)) = tau`.

use proptest::prelude::*;
use soft_skin::dynamics::aba::aba;
use soft_skin::dynamics::crba::crba;
use soft_skin::dynamics::rnea::rnea;
use soft_skin::dynamics::spatial::{Force, Vec3};
use soft_skin::dynamics::{Inputs, Scratch, State};
use soft_skin::model::{load_urdf, BaseMode, LoadOptions, Model};
use std::path::PathBuf;

fn shared(p: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../shared")
        .join(p)
}

fn load(p: PathBuf, base: BaseMode) -> Model {
    let opts = LoadOptions {
        base,
        ..Default::default()
    };
    load_urdf(&p, &opts).expect("loads").model
}

fn models() -> Vec<Model> {
    vec![
        load(shared("urdf/panda/panda.urdf"), BaseMode::Auto),
        load(shared("urdf/talos/talos_reduced.urdf"), BaseMode::Floating),
        load(shared("urdf/ur5/ur5_robot.urdf"), BaseMode::Floating),
        load(
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("urdf/arm7.urdf"),
            BaseMode::Auto,
        ),
    ]
}

fn state_from(model: &Model, xs: &[f64]) -> (State, Inputs) {
    let mut it = xs.iter().cycle().copied();
    let mut state = State::new(model);
    for i in 0..model.nq {
        state.q[i] = 2.0 * it.next().unwrap();
    }
    if model.floating_base() {
        let n = state.q.rows(3, 4).norm().max(1e-3);
        let u = state.q.rows(3, 4) / n;
        state.q.rows_mut(3, 4).copy_from(&u);
        if state.q.rows(3, 4).norm() < 0.5 {
            state.q[6] = 1.0;
        }
    }
    let mut inputs = Inputs::new(model);
    for i in 0..model.nv {
        state.v[i] = it.next().unwrap();
        inputs.tau[i] = 3.0 * it.next().unwrap();
    }
    inputs.f_ext = (0..model.bodies.len())
        .map(|_| {
            let a = it.next().unwrap();
            Force::new(Vec3::new(a, -0.5 * a, 0.3), Vec3::new(0.2, a, -a))
        })
        .collect();
    (state, inputs)
}

fn check(model: &Model, xs: &[f64]) -> Result<(), TestCaseError> {
    let (state, inputs) = state_from(model, xs);
    let mut s = Scratch::new(model);
    aba(model, &state, &inputs, &mut s);
    let qdd = s.qdd.clone();
    prop_assert!(qdd.iter().all(|x| x.is_finite()));
    rnea(model, &state.q, &state.v, &qdd, &inputs.f_ext, &mut s);
    let tau_back = s.tau.clone();
    let scale = 1.0 + inputs.tau.amax();
    prop_assert!(
        (&tau_back - &inputs.tau).amax() < 1e-9 * scale,
        "{}: rnea(aba) - tau = {:e}",
        model.name,
        (&tau_back - &inputs.tau).amax()
    );
    crba(model, &state.q, &mut s);
    let m = s.mass_matrix.clone();
    rnea(
        model,
        &state.q,
        &state.v,
        &nalgebra::DVector::zeros(model.nv),
        &inputs.f_ext,
        &mut s,
    );
    let h = s.tau.clone();
    let resid = &m * &qdd + h - &inputs.tau;
    prop_assert!(
        resid.amax() < 1e-9 * scale,
        "{}: M qdd + h - tau = {:e}",
        model.name,
        resid.amax()
    );
    prop_assert!((&m - m.transpose()).amax() < 1e-12);
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn aba_agrees_with_crba_and_rnea(xs in proptest::collection::vec(-1.0f64..1.0, 16..64)) {
        for m in models() {
            check(&m, &xs)?;
        }
    }
}
