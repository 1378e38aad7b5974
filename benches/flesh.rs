//! The flesh's free update (all cylinders of the coated Panda, one step), the skin's
//! tessellation and the coating of Talos. `soft_skin bench flesh` prints the same figures.

use criterion::{criterion_group, criterion_main, Criterion};
use soft_skin::flesh::coating::coat;
use soft_skin::flesh::{FreeUpdate, SkinMesh, SkinResolution, Tessellator};
use soft_skin::model::{load_urdf, BaseMode, LoadOptions, PackagePaths};
use std::hint::black_box;
use std::path::PathBuf;

fn flesh(c: &mut Criterion) {
    let shared = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/urdf");
    let opts = LoadOptions {
        base: BaseMode::Auto,
        package_paths: PackagePaths {
            dirs: vec![shared.clone()],
        },
        strict: false,
    };
    let Ok(panda) = load_urdf(&shared.join("panda/panda.urdf"), &opts) else {
        eprintln!("skipping: ../shared/urdf/panda not found");
        return;
    };
    let mut model = panda.model;
    model.flesh = coat(&model, None, Default::default()).unwrap().flesh;
    let flesh = &model.flesh;
    let mut state = flesh.rest_state();
    for (i, l) in state.length.iter_mut().enumerate() {
        *l *= 1.0 + 0.01 * (i as f64).sin();
    }
    let mut update = FreeUpdate::new(flesh);
    c.bench_function(
        &format!("panda/free_update_{}_cylinders", flesh.cylinders),
        |b| b.iter(|| update.advance(flesh, &mut state, &[], black_box(1e-3))),
    );
    let mut mesh = SkinMesh::default();
    let mut tess = Tessellator::default();
    c.bench_function("panda/skin_tessellation", |b| {
        b.iter(|| {
            mesh.clear();
            tess.tessellate_flesh(flesh, &state.length, SkinResolution::default(), &mut mesh);
        })
    });
    if let Ok(talos) = load_urdf(&shared.join("talos/talos_reduced.urdf"), &opts) {
        c.bench_function("talos/coating", |b| {
            b.iter(|| coat(black_box(&talos.model), None, Default::default()).unwrap())
        });
    }
}

criterion_group!(benches, flesh);
criterion_main!(benches);
