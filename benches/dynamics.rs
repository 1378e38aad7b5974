//! ns per ABA, RNEA, CRBA call and per RK4 step on the Panda and on Talos (floating base), at
//! the same seeded random state `soft_skin bench dynamics` uses. The URDFs come from
//! `../shared/urdf/`; `soft_skin bench dynamics` prints the same figures from the binary.

use criterion::{criterion_group, criterion_main, Criterion};
use soft_skin::cli::bench::random_state;
use soft_skin::dynamics::aba::aba;
use soft_skin::dynamics::crba::crba;
use soft_skin::dynamics::rnea::rnea;
use soft_skin::dynamics::{Integrator, Scratch, Stepper};
use soft_skin::model::{load_urdf, BaseMode, LoadOptions};
use std::hint::black_box;
use std::path::PathBuf;

fn robots() -> Vec<(&'static str, PathBuf, BaseMode)> {
    let shared = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/urdf");
    vec![
        ("panda", shared.join("panda/panda.urdf"), BaseMode::Auto),
        (
            "talos",
            shared.join("talos/talos_reduced.urdf"),
            BaseMode::Floating,
        ),
        (
            "arm7",
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("urdf/arm7.urdf"),
            BaseMode::Auto,
        ),
    ]
}

fn dynamics(c: &mut Criterion) {
    for (name, urdf, base) in robots() {
        let opts = LoadOptions {
            base,
            ..Default::default()
        };
        let mut model = match load_urdf(&urdf, &opts) {
            Ok(l) => l.model,
            Err(e) => {
                eprintln!("skipping {name}: {e}");
                continue;
            }
        };
        model.joint_damping = false;
        let (state, inputs) = random_state(&model, 0x5eed);
        let mut s = Scratch::new(&model);
        let mut g = c.benchmark_group(name);
        g.bench_function("aba", |b| {
            b.iter(|| aba(&model, black_box(&state), black_box(&inputs), &mut s))
        });
        aba(&model, &state, &inputs, &mut s);
        let qdd = s.qdd.clone();
        g.bench_function("rnea", |b| {
            b.iter(|| {
                rnea(
                    &model,
                    black_box(&state.q),
                    black_box(&state.v),
                    &qdd,
                    &[],
                    &mut s,
                )
            })
        });
        g.bench_function("crba", |b| {
            b.iter(|| crba(&model, black_box(&state.q), &mut s))
        });
        let mut stepper = Stepper::new(&model, Integrator::Rk4);
        let mut st = state.clone();
        g.bench_function("step_rk4", |b| {
            b.iter(|| {
                st.q.copy_from(&state.q);
                st.v.copy_from(&state.v);
                stepper.step(&model, &mut st, black_box(&inputs), 1e-4);
            })
        });
        g.finish();
    }
}

criterion_group!(benches, dynamics);
criterion_main!(benches);
