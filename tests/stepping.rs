//! The step function allocates nothing and is deterministic (bit-identical reruns), and RK4 is
//! fourth order on the floating base's manifold.

mod common;
use common::*;
use soft_skin::dynamics::spatial::{Force, Vec3};
use soft_skin::dynamics::{Inputs, Integrator, State, Stepper};
use soft_skin::model::{load_urdf, BaseMode, LoadOptions, Model};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

/// Counts allocations made by the counting thread only (while its COUNTING is on): the test
/// harness's own thread allocates as other tests finish, and once made this count flaky
/// (seen in a full run).
struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    static COUNTING_HERE: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Turns counting on (`fetch_add`) or off (`fetch_sub`) for the calling thread.
struct ThreadSwitch;
static COUNTING: ThreadSwitch = ThreadSwitch;

impl ThreadSwitch {
    fn fetch_add(&self, _: usize, _: Ordering) {
        COUNTING_HERE.with(|c| c.set(true));
    }
    fn fetch_sub(&self, _: usize, _: Ordering) {
        COUNTING_HERE.with(|c| c.set(false));
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        if COUNTING_HERE.try_with(|c| c.get()).unwrap_or(false) {
            ALLOCS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The tests of this file run one at a time, so that the count is this test's alone.
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn talos() -> Model {
    let opts = LoadOptions {
        base: BaseMode::Floating,
        ..Default::default()
    };
    load_urdf(&shared("urdf/talos/talos_reduced.urdf"), &opts)
        .unwrap()
        .model
}

fn tumbling(model: &Model) -> (State, Inputs) {
    let mut state = State::new(model);
    state.q[2] = 1.0;
    state.q[4] = 0.2;
    state.q[6] = (1.0f64 - 0.04).sqrt();
    for k in 0..model.nv {
        state.v[k] = 0.8 * ((k as f64) * 0.9 + 0.3).sin();
    }
    let mut inputs = Inputs::new(model);
    for k in 6..model.nv {
        inputs.tau[k] = 0.5 * ((k as f64) * 1.7).cos();
    }
    inputs.f_ext =
        vec![Force::new(Vec3::new(0.1, 0.0, 0.2), Vec3::new(1.0, -2.0, 3.0)); model.bodies.len()];
    (state, inputs)
}

#[test]
fn stepping_allocates_nothing_and_is_deterministic() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let model = talos();
    let (state0, inputs) = tumbling(&model);
    for integrator in [Integrator::Rk4, Integrator::SemiImplicitEuler] {
        let mut stepper = Stepper::new(&model, integrator);
        let mut a = state0.clone();
        stepper.step(&model, &mut a, &inputs, 1e-3); // warm
        COUNTING.fetch_add(1, Ordering::SeqCst);
        let before = ALLOCS.load(Ordering::SeqCst);
        for _ in 0..200 {
            stepper.step(&model, &mut a, &inputs, 1e-3);
        }
        let allocs = ALLOCS.load(Ordering::SeqCst) - before;
        COUNTING.fetch_sub(1, Ordering::SeqCst);
        assert_eq!(
            allocs, 0,
            "{integrator:?}: {allocs} allocations in 200 steps"
        );
        // A second stepper from the same start lands on exactly the same bits.
        let mut stepper2 = Stepper::new(&model, integrator);
        let mut b = state0.clone();
        for _ in 0..201 {
            stepper2.step(&model, &mut b, &inputs, 1e-3);
        }
        assert!(a
            .q
            .iter()
            .zip(b.q.iter())
            .all(|(x, y)| x.to_bits() == y.to_bits()));
        assert!(a
            .v
            .iter()
            .zip(b.v.iter())
            .all(|(x, y)| x.to_bits() == y.to_bits()));
    }
}

#[test]
fn rk4_is_fourth_order_on_the_floating_base() {
    // Error at t = 0.2 s against a fine run: halving the step divides it by ~16. The bundled
    // arm, floating and tumbling (Talos' light grippers need steps below 1 ms for RK4 to be in
    // its asymptotic range).
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let opts = LoadOptions {
        base: BaseMode::Floating,
        ..Default::default()
    };
    let mut model = load_urdf(&repo("urdf/arm7.urdf"), &opts).unwrap().model;
    // The manifold's order, without the joints' damping: taken partly implicitly where it is
    // stiff, it adds an O(h⁵) term that at 4 ms is not yet below RK4's own error (ratio 59);
    // damping's own order is tested in tests/joint_friction.rs.
    model.joint_damping = false;
    let (state0, inputs) = tumbling(&model);
    let run = |dt: f64, steps: usize| {
        let mut s = state0.clone();
        let mut st = Stepper::new(&model, Integrator::Rk4);
        for _ in 0..steps {
            st.step(&model, &mut s, &inputs, dt);
        }
        s
    };
    let fine = run(2.5e-5, 8000);
    let err = |s: &State| (&s.q - &fine.q).amax().max((&s.v - &fine.v).amax());
    let e1 = err(&run(4e-3, 50));
    let e2 = err(&run(2e-3, 100));
    let ratio = e1 / e2;
    println!("RK4 error at 0.2 s: dt=4e-3 {e1:.2e}, dt=2e-3 {e2:.2e}, ratio {ratio:.1}");
    assert!(ratio > 12.0 && ratio < 20.0, "ratio {ratio}");
    // The quaternion stays unit.
    let s = run(4e-3, 50);
    assert!((s.q.rows(3, 4).norm() - 1.0).abs() < 1e-14);
}

#[test]
fn the_flesh_free_update_allocates_nothing() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let opts = LoadOptions::default();
    let mut model = load_urdf(&repo("urdf/octopus.urdf"), &opts).unwrap().model;
    model.flesh = soft_skin::flesh::coating::coat(&model, None, Default::default())
        .unwrap()
        .flesh;
    let mut state = State::new(&model);
    assert_eq!(state.flesh.length.len(), model.flesh.cylinders);
    let force = vec![0.1; model.flesh.cylinders];
    let mut update = soft_skin::flesh::FreeUpdate::new(&model.flesh);
    update.advance(&model.flesh, &mut state.flesh, &force, 1e-3);
    COUNTING.fetch_add(1, Ordering::SeqCst);
    let before = ALLOCS.load(Ordering::SeqCst);
    for k in 0..100 {
        let dt = if k % 2 == 0 { 1e-3 } else { 5e-4 };
        update.advance(&model.flesh, &mut state.flesh, &force, dt);
    }
    let allocs = ALLOCS.load(Ordering::SeqCst) - before;
    COUNTING.fetch_sub(1, Ordering::SeqCst);
    assert_eq!(allocs, 0);
}

#[test]
fn a_scene_step_allocates_nothing_once_warm() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let mut world =
        soft_skin::sim::world::World::from_scene(&repo("urdf/blocks_collide.scene.toml")).unwrap();
    // Warm up through the collision, so that the contact lists have grown to their size.
    for _ in 0..360 {
        world.step().unwrap();
    }
    COUNTING.fetch_add(1, Ordering::SeqCst);
    let before = ALLOCS.load(Ordering::SeqCst);
    let mut touching = 0;
    for _ in 0..20 {
        world.step().unwrap();
        touching += world.flesh_contacts.len();
    }
    let allocs = ALLOCS.load(Ordering::SeqCst) - before;
    COUNTING.fetch_sub(1, Ordering::SeqCst);
    assert!(touching > 0, "the counted steps were not in contact");
    assert_eq!(allocs, 0);
}
