//! The flesh as a material (issue 16): each cylinder's spring is the foundation modulus times
//! the skin area it stands for, so that a flat face pressed into the flesh carries `K·A·d`
//! whatever the resolution, and a flat drop's peak force is the damped oscillator's closed
//! form; the coating file's ways of setting the material are checked.

use soft_skin::flesh::coating::{CoatingFile, LinkSettings};
use soft_skin::sim::scene::{BodySpec, ObstacleKind, ObstacleSpec, SceneFile};
use soft_skin::sim::world::World;

const BLOCK: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/block.urdf");
/// The bundled block: 2 kg, 0.2 × 0.2 × 0.1 m (its flesh on its faces).
const MASS: f64 = 2.0;
const FACE: f64 = 0.2 * 0.2;
const G: f64 = 9.81;

/// The block flat above the ground with its bottom `gap` (m) up, at `rings × samples`.
fn block_scene(settings: LinkSettings, dt: f64, gap: f64) -> SceneFile {
    let coating = CoatingFile {
        defaults: settings,
        ..CoatingFile::default()
    };
    SceneFile {
        dt,
        adaptive: false,
        duration: 1.0,
        bodies: vec![BodySpec {
            floating: true,
            coating_settings: Some(coating),
            position: [0.0, 0.0, 0.05 + gap],
            ..BodySpec::new("block", BLOCK)
        }],
        obstacles: vec![ObstacleSpec::new("ground", ObstacleKind::Plane, [0.0; 3])],
        ..SceneFile::default()
    }
}

fn resolution(rings: usize, samples: usize, modulus: Option<f64>) -> LinkSettings {
    LinkSettings {
        rings: Some(rings),
        samples: Some(samples),
        stiffness_per_area: modulus,
        ..LinkSettings::default()
    }
}

/// Resting on the ground, the block sinks `d` with `K·A·d = m g` within 1 % (A its bottom
/// face), at every resolution from 4 × 8 to 16 × 32, at moduli set by `stiffness_per_area` and by
/// `young_modulus` / `thickness`.
#[test]
fn a_flat_face_pressed_into_the_flesh_carries_modulus_times_area_times_depth() {
    let ways = [
        LinkSettings {
            stiffness_per_area: Some(7.5e5),
            ..LinkSettings::default()
        },
        LinkSettings {
            stiffness_per_area: Some(2e6),
            ..LinkSettings::default()
        },
        LinkSettings {
            young_modulus: Some(5e4),
            thickness: Some(0.01),
            ..LinkSettings::default()
        },
    ];
    let mut worst: f64 = 0.0;
    for way in &ways {
        for (rings, samples) in [(4, 8), (6, 12), (8, 16), (12, 24), (16, 32)] {
            let s = LinkSettings {
                rings: Some(rings),
                samples: Some(samples),
                ..way.clone()
            };
            let mut w = World::new(&block_scene(s, 5e-4, 0.0)).unwrap();
            let k = w.bodies[0].model.flesh.elements[0].modulus.unwrap();
            if let Some(e) = way.young_modulus {
                assert!((k - e / 0.01).abs() < 1e-6 * k, "{k}");
            }
            if let Some(m) = way.stiffness_per_area {
                assert_eq!(k, m);
            }
            // Settle (the flesh's damping), then read the sink.
            for _ in 0..4000 {
                w.step().unwrap();
            }
            let z = w.bodies[0].now.state.q[2];
            let d = 0.05 - z;
            let carried = k * FACE * d;
            let err = (carried - MASS * G).abs() / (MASS * G);
            worst = worst.max(err);
            assert!(
                err < 0.01,
                "{rings}x{samples}, K {k:.4e}: K·A·d = {carried:.4} N against m g = {:.4} N",
                MASS * G
            );
        }
    }
    eprintln!("worst |K·A·d − m g| / m g: {worst:.2e}");
}

/// The damped oscillator a flat drop is: mass `m` on a spring `K A` with the flesh's damping
/// along the normal, `C = 2 ζ K A / ω` (each cylinder's `c / k = 2 ζ / ω`, `ω` the flesh's own
/// frequency): the peak of `K A x + C x'` after landing at `v0`, by RK4 at 0.1 µs.
fn oscillator_peak(k: f64, zeta: f64, omega: f64, v0: f64) -> f64 {
    let ka = k * FACE;
    let c = 2.0 * zeta * ka / omega;
    let acc = |x: f64, v: f64| G - (ka * x + c * v) / MASS;
    let (mut x, mut v, h, mut peak) = (0.0f64, v0, 1e-7, 0.0f64);
    for _ in 0..500_000 {
        let (k1x, k1v) = (v, acc(x, v));
        let (k2x, k2v) = (v + 0.5 * h * k1v, acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v));
        let (k3x, k3v) = (v + 0.5 * h * k2v, acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v));
        let (k4x, k4v) = (v + h * k3v, acc(x + h * k3x, v + h * k3v));
        x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        peak = peak.max(ka * x + c * v);
    }
    peak
}

/// The block dropped flat from 2 cm at 0.125 ms (`soft_skin chart` drops it from 4 cm): the peak
/// net ground force against the damped oscillator's, per resolution. Measured: 4.5e-4 to
/// 4.9e-4 from 4 × 8 to 12 × 24 (the face's `K A` exact at each, the rest the step's).
#[test]
fn a_flat_drop_peaks_at_the_damped_oscillators_force() {
    let k = 7.5e5;
    let v0 = (2.0 * G * 0.02f64).sqrt();
    let mut errors = Vec::new();
    for (rings, samples) in [(4, 8), (6, 12), (8, 16), (12, 24)] {
        let mut w = World::new(&block_scene(
            resolution(rings, samples, Some(k)),
            1.25e-4,
            0.02,
        ))
        .unwrap();
        let spring = w.bodies[0].model.flesh.elements[0].spring;
        let exact = oscillator_peak(k, spring.damping_ratio(), spring.natural_frequency(), v0);
        let mut peak: f64 = 0.0;
        for _ in 0..1200 {
            w.step().unwrap();
            peak = peak.max(w.contacts.iter().map(|c| c.force.z).sum::<f64>());
        }
        let err = (peak - exact).abs() / exact;
        eprintln!("{rings}x{samples}: peak {peak:.3} N, closed form {exact:.3} N, {err:.2e}");
        errors.push(err);
    }
    // Converged from the coarsest: every resolution within 0.2 % (the issue asks 2 % at 12 × 24).
    for (i, e) in errors.iter().enumerate() {
        assert!(*e < 2e-3, "resolution {i}: {errors:?}");
    }
}

/// The coating file sets the material one way per table, and Young's modulus only with a
/// thickness: a clear error naming the table and key otherwise. A link's table that sets the
/// stiffness another way than `[defaults]` takes its own.
#[test]
fn the_material_is_set_one_way_and_named_when_wrong() {
    let p = std::path::Path::new("c.toml");
    let bad = [
        (
            "[defaults]\nstiffness = 500\nstiffness_per_area = 1e6\n",
            "defaults.stiffness_per_area",
        ),
        ("[links.a]\nyoung_modulus = 1e5\n", "links.a.young_modulus"),
        ("[links.a]\nthickness = 0.01\n", "links.a.thickness"),
        (
            "[defaults]\nstiffness_per_area = -3\n",
            "defaults.stiffness_per_area",
        ),
        (
            "[defaults]\nyoung_modulus = 1e5\nthickness = 0\n",
            "defaults.thickness",
        ),
    ];
    for (text, key) in bad {
        let e = CoatingFile::parse(text, p).unwrap_err().to_string();
        assert!(e.contains(key), "{text:?}: {e}");
    }
    let c = CoatingFile::parse(
        "[defaults]\nstiffness_per_area = 1e6\n[links.block]\nyoung_modulus = 1e5\nthickness = 0.02\n",
        p,
    )
    .unwrap();
    let mut scene = block_scene(LinkSettings::default(), 1e-3, 0.0);
    scene.bodies[0].coating_settings = Some(c);
    let w = World::new(&scene).unwrap();
    let k = w.bodies[0].model.flesh.elements[0].modulus.unwrap();
    assert!((k - 5e6).abs() < 1e-3, "{k}");
    // Per cylinder (no material key): no modulus, every cylinder alike.
    let w = World::new(&block_scene(resolution(6, 12, None), 1e-3, 0.0)).unwrap();
    let el = &w.bodies[0].model.flesh.elements[0];
    assert!(el.modulus.is_none() && el.weight.iter().all(|&x| x == 1.0));
}
