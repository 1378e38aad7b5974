//! The flesh layers against independent facts: propagation modes (volume/area), the B-spline
//! skin's continuity and closure, the free update's exactness inside a whole element, and
//! that skipping the cylinders at rest changes nothing.

use soft_skin::dynamics::spatial::Vec3;
use soft_skin::flesh::skin::basis;
use soft_skin::flesh::{
    CoatSource, Element, Flesh, FreeUpdate, PropagationMode, SkinMesh, SkinResolution,
    SpringParams, Surface,
};

/// A cylinder of radius `r` and length `h` along z, anchored at its centre.
fn tube(rings: usize, samples: usize, r: f64, h: f64, mode: PropagationMode) -> Element {
    let mut axes = Vec::new();
    let mut rest = Vec::new();
    for i in 0..rings {
        let z = -0.5 * h + (i as f64 + 0.5) / rings as f64 * h;
        for k in 0..samples {
            let a = k as f64 * std::f64::consts::TAU / samples as f64;
            let p = Vec3::new(r * a.cos(), r * a.sin(), z);
            axes.push(p.normalize());
            rest.push(p.norm());
        }
    }
    let (zone_start, zone_index) = Element::default_zones(rings, samples, 4);
    Element {
        link: "tube".into(),
        frame: 0,
        source: CoatSource::Primitive,
        rings,
        samples,
        offset: 0,
        anchor: Vec3::zeros(),
        axes,
        rest,
        ends: [Vec3::new(0.0, 0.0, -0.5 * h), Vec3::new(0.0, 0.0, 0.5 * h)],
        spring: SpringParams {
            stiffness: 500.0,
            damping: 2.0,
            mass: 0.01,
        },
        mode,
        zone_start,
        zone_index,
        collides: true,
        friction: None,
        static_friction: None,
        variant: soft_skin::flesh::element::Variant::Only,
        weight: vec![1.0; rings * samples],
        modulus: None,
    }
}

/// Push sample `i` in by `frac` of its rest length, propagate, return the lengths.
fn dent(e: &Element, i: usize, frac: f64) -> Vec<f64> {
    let mut len = e.rest.clone();
    let delta = -frac * len[i];
    len[i] += delta;
    let locked = {
        let mut l = vec![false; len.len()];
        l[i] = true;
        l
    };
    let mut work = vec![0.0; len.len()];
    e.propagate(i, delta, &mut len, &locked, &mut work);
    len
}

#[test]
fn intuitive_mode_bulges_with_negative_kappa_and_follows_with_positive() {
    let i = 2 * 16 + 3;
    let bulge = tube(6, 16, 0.05, 0.3, PropagationMode::Intuitive { kappa: -0.5 });
    let follow = tube(6, 16, 0.05, 0.3, PropagationMode::Intuitive { kappa: 0.5 });
    let (lb, lf) = (dent(&bulge, i, 0.1), dent(&follow, i, 0.1));
    for &j in bulge.zone(i) {
        let j = j as usize;
        assert!(lb[j] > bulge.rest[j], "kappa < 0: neighbour {j} bulges out");
        assert!(
            lf[j] < follow.rest[j],
            "kappa > 0: neighbour {j} follows P in"
        );
    }
    // Cylinders outside the zone do not move.
    let far = 5 * 16 + 11;
    assert_eq!(lb[far], bulge.rest[far]);
    // The volume changes less when the neighbours bulge.
    let v0 = bulge.volume(&bulge.rest);
    let (dvb, dvf) = (
        (bulge.volume(&lb) - v0).abs(),
        (follow.volume(&lf) - v0).abs(),
    );
    println!(
        "intuitive: |ΔV|/V = {:.2e} (kappa -0.5), {:.2e} (kappa 0.5)",
        dvb / v0,
        dvf / v0
    );
    assert!(dvb < dvf, "{dvb} vs {dvf}");
}

#[test]
fn geometric_modes_keep_volume_or_area_within_one_percent() {
    let i = 3 * 16 + 7;
    let vol = tube(
        6,
        16,
        0.05,
        0.3,
        PropagationMode::Geometric { area_weight: 0.0 },
    );
    let area = tube(
        6,
        16,
        0.05,
        0.3,
        PropagationMode::Geometric { area_weight: 1.0 },
    );
    let (lv, la) = (dent(&vol, i, 0.1), dent(&area, i, 0.1));
    let (v0, a0) = (vol.volume(&vol.rest), area.area(&area.rest));
    let dv = (vol.volume(&lv) - v0).abs() / v0;
    let da = (area.area(&la) - a0).abs() / a0;
    // Without propagation the dent alone changes them by:
    let mut plain = vol.rest.clone();
    plain[i] *= 0.9;
    let dv_plain = (vol.volume(&plain) - v0).abs() / v0;
    println!("geometric: 10 % dent: |ΔV|/V = {dv:.2e} (constant volume; {dv_plain:.2e} unpropagated), |ΔA|/A = {da:.2e} (constant area)");
    // Constant to rounding (measured ~1e-16): a regression shows.
    assert!(
        dv < 1e-13 && dv_plain > 1e-3,
        "volume {dv} ({dv_plain} unpropagated)"
    );
    assert!(da < 1e-13, "area {da}");
    // And the propagation moved the neighbours (it is not a no-op).
    assert!(vol
        .zone(i)
        .iter()
        .any(|&j| (lv[j as usize] - vol.rest[j as usize]).abs() > 1e-6));
}

#[test]
fn envelope_is_closed_and_outward() {
    let e = tube(5, 12, 0.05, 0.3, PropagationMode::Intuitive { kappa: -0.3 });
    let n = e.cylinders();
    let mut m = SkinMesh::default();
    m.vertices = (0..n).map(|i| e.point(i, e.rest[i])).collect();
    m.vertices.extend(e.ends);
    m.triangles = e.envelope_triangles();
    assert!(m.is_watertight());
    assert!(m.volume() > 0.0);
    assert!((m.volume() - e.volume(&e.rest)).abs() < 1e-15);
}

/// The skin interpolates: it passes through every sample point (at the knot centred on it) and
/// through both end points, on an irregularly deformed element.
#[test]
fn skin_passes_through_every_sample_point() {
    for (rings, samples) in [(1, 3), (5, 10), (6, 12), (9, 7)] {
        let e = tube(
            rings,
            samples,
            0.05,
            0.3,
            PropagationMode::Intuitive { kappa: -0.3 },
        );
        let len: Vec<f64> = e
            .rest
            .iter()
            .enumerate()
            .map(|(i, l)| l * (1.0 + 0.3 * ((i * 7) as f64).sin()))
            .collect();
        let s = Surface {
            element: &e,
            lengths: &len,
        };
        let mut worst: f64 = 0.0;
        for r in 0..rings {
            for k in 0..samples {
                let i = e.index(r, k);
                let at = s.eval((k + samples - 1) % samples, 0.0, r + 2, 0.0)[0];
                worst = worst.max((at - e.point(i, len[i])).norm());
            }
        }
        assert!(worst < 1e-12, "{rings} × {samples}: {worst:e}");
        assert!((s.eval(0, 0.0, 0, 0.0)[0] - e.ends[0]).norm() < 1e-12);
        assert!((s.eval(0, 0.0, rings + 2, 1.0)[0] - e.ends[1]).norm() < 1e-12);
    }
}

#[test]
fn skin_is_watertight_outward_and_c2() {
    let e = tube(5, 10, 0.05, 0.3, PropagationMode::Intuitive { kappa: -0.3 });
    // Deform it irregularly so that the test is not about a symmetric shape.
    let len: Vec<f64> = e
        .rest
        .iter()
        .enumerate()
        .map(|(i, l)| l * (1.0 + 0.2 * ((i * 7) as f64).sin()))
        .collect();
    let s = Surface {
        element: &e,
        lengths: &len,
    };
    for res in [1, 2, 4] {
        let mut m = SkinMesh::default();
        s.tessellate(
            SkinResolution {
                around: res,
                along: res,
            },
            &mut m,
        );
        assert!(m.is_watertight(), "resolution {res}");
        assert!(m.volume() > 0.0, "outward at resolution {res}");
        assert_eq!(m.normals.len(), m.vertices.len());
        // Vertex normals agree with the (outward) faces around them.
        let mut face_sum = vec![Vec3::zeros(); m.vertices.len()];
        for t in &m.triangles {
            let [a, b, c] = t.map(|i| m.vertices[i as usize]);
            let f = (b - a).cross(&(c - a));
            for &i in t {
                face_sum[i as usize] += f;
            }
        }
        let agree = m
            .normals
            .iter()
            .zip(&face_sum)
            .filter(|(n, f)| n.dot(f) > 0.0)
            .count();
        assert_eq!(agree, m.vertices.len(), "resolution {res}");
    }
    // C2 across knot lines: second derivatives from both sides agree, checked numerically by
    // one-sided finite differences of surface points. Their error is O(h), so for a C2
    // surface the jump halves with h; a jump in the second derivative would stay.
    let (su, sv) = s.spans();
    let p = |iu: usize, tu: f64, iv: usize, tv: f64| s.eval(iu, tu, iv, tv)[0];
    let jump = |h: f64| {
        let (mut worst, mut scale): (f64, f64) = (0.0, 0.0);
        for iv in 1..sv - 1 {
            for iu in 0..su {
                // Along v, across the knot between spans iv-1 and iv, at tu = 0.3.
                let l = (p(iu, 0.3, iv - 1, 1.0) - p(iu, 0.3, iv - 1, 1.0 - h) * 2.0
                    + p(iu, 0.3, iv - 1, 1.0 - 2.0 * h))
                    / (h * h);
                let r = (p(iu, 0.3, iv, 2.0 * h) - p(iu, 0.3, iv, h) * 2.0 + p(iu, 0.3, iv, 0.0))
                    / (h * h);
                worst = worst.max((l - r).norm());
                scale = scale.max(l.norm());
                // Around u, across the knot between spans iu and iu+1 (periodic), at tv = 0.6.
                let nu = (iu + 1) % su;
                let l = (p(iu, 1.0, iv, 0.6) - p(iu, 1.0 - h, iv, 0.6) * 2.0
                    + p(iu, 1.0 - 2.0 * h, iv, 0.6))
                    / (h * h);
                let r = (p(nu, 2.0 * h, iv, 0.6) - p(nu, h, iv, 0.6) * 2.0 + p(nu, 0.0, iv, 0.6))
                    / (h * h);
                worst = worst.max((l - r).norm());
                scale = scale.max(l.norm());
            }
        }
        worst / scale
    };
    let (j1, j2) = (jump(2e-3), jump(1e-3));
    println!("skin: relative jump of the second derivative across knots {j1:.2e} (h = 2e-3), {j2:.2e} (h = 1e-3)");
    assert!(
        j2 < 0.6 * j1 && j2 < 1e-2,
        "{j1} -> {j2}: not converging to 0"
    );
    // The basis itself is a partition of unity with continuous second derivatives at knots.
    let (b0, _, dd0) = basis(0.0);
    let (b1, _, dd1) = basis(1.0);
    assert!((b0.iter().sum::<f64>() - 1.0).abs() < 1e-15);
    for k in 0..3 {
        assert!((dd1[k + 1] - dd0[k]).abs() < 1e-15 && (b1[k + 1] - b0[k]).abs() < 1e-15);
    }
}

#[test]
fn free_update_of_an_element_is_exact_at_any_step() {
    let e = tube(4, 8, 0.05, 0.2, PropagationMode::Intuitive { kappa: -0.3 });
    let flesh = Flesh {
        ignored_pairs: Vec::new(),
        cylinders: e.cylinders(),
        elements: vec![e],
    };
    let mut a = flesh.rest_state();
    for (i, l) in a.length.iter_mut().enumerate() {
        *l *= 1.0 + 0.05 * (i as f64).cos();
    }
    let mut b = a.clone();
    let start = a.clone();
    let force: Vec<f64> = (0..flesh.cylinders)
        .map(|i| 0.3 * (i as f64).sin())
        .collect();
    let mut fa = FreeUpdate::new(&flesh);
    let mut fb = FreeUpdate::new(&flesh);
    fa.advance(&flesh, &mut a, &force, 0.02);
    for _ in 0..20 {
        fb.advance(&flesh, &mut b, &force, 0.001);
    }
    for (x, y) in a.length.iter().zip(&b.length) {
        assert!((x - y).abs() < 1e-12 * x.abs(), "{x} vs {y}");
    }
    // And the step did move them: the comparison is not of two states at rest.
    let moved = a
        .length
        .iter()
        .zip(&start.length)
        .map(|(x, l0)| (x - l0).abs())
        .fold(0.0, f64::max);
    let rate = a.rate.iter().map(|v| v.abs()).fold(0.0, f64::max);
    println!(
        "free update over 0.02 s: lengths moved up to {moved:.3e} m, rates up to {rate:.3e} m/s"
    );
    assert!(moved > 1e-4 && rate > 1e-3, "moved {moved}, rate {rate}");
}

/// Sleeping cylinders: with no force, a cylinder exactly at rest stays exactly there under
/// every method, so skipping the resting ones of an element gives the full update bit for bit,
/// and the skipped ones are counted.
#[test]
fn skipping_cylinders_at_rest_changes_nothing() {
    use soft_skin::flesh::FleshIntegrator;
    let e = tube(4, 8, 0.05, 0.2, PropagationMode::Intuitive { kappa: -0.3 });
    let flesh = Flesh {
        ignored_pairs: Vec::new(),
        cylinders: e.cylinders(),
        elements: vec![e],
    };
    let mut a = flesh.rest_state();
    // Every third cylinder deformed, the others (runs of two) exactly at rest.
    for (i, (l, v)) in a.length.iter_mut().zip(a.rate.iter_mut()).enumerate() {
        if i % 3 == 0 {
            *l *= 1.0 + 0.05 * (i as f64).cos();
            *v = 0.1 * (i as f64).sin();
        }
    }
    for method in [
        FleshIntegrator::ClosedForm,
        FleshIntegrator::ExplicitEuler,
        FleshIntegrator::SemiImplicitEuler,
        FleshIntegrator::Rk4,
    ] {
        let (mut full, mut skip) = (a.clone(), a.clone());
        let mut fa = FreeUpdate::with_method(&flesh, method);
        let mut fb = FreeUpdate::with_method(&flesh, method);
        for _ in 0..5 {
            let n_full = fa.advance_some(&flesh, &mut full, &[], 1e-4, &[], &[]);
            let n_skip = fb.advance_some(&flesh, &mut skip, &[], 1e-4, &[true], &[true]);
            assert_eq!(n_full, flesh.cylinders as u64);
            assert_eq!(n_skip, flesh.cylinders.div_ceil(3) as u64, "{method:?}");
        }
        assert_eq!(full.length, skip.length, "{method:?}");
        assert_eq!(full.rate, skip.rate, "{method:?}");
        assert_ne!(full.length, a.length, "{method:?}: the deformed ones moved");
    }
}
