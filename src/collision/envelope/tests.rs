use super::*;

/// The unit cube [0, 1]³ as an envelope, facets wound outward.
fn cube() -> (Envelope, Vec<Vec3>, Vec<[u32; 3]>) {
    let v: Vec<Vec3> = (0..8)
        .map(|i| Vec3::new((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64))
        .collect();
    let quads = [
        [0, 2, 3, 1], // z = 0, normal −z
        [4, 5, 7, 6], // z = 1, +z
        [0, 1, 5, 4], // y = 0, −y
        [2, 6, 7, 3], // y = 1, +y
        [0, 4, 6, 2], // x = 0, −x
        [1, 3, 7, 5], // x = 1, +x
    ];
    let t: Vec<[u32; 3]> = quads
        .iter()
        .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
        .collect();
    (Envelope::new(&v, &t).unwrap(), v, t)
}

/// `a → p` against the envelope of facets `t` over vertices `v` (its BVH walked).
fn walked(env: &Envelope, v: &[Vec3], t: &[[u32; 3]], a: Vec3, p: Vec3) -> Option<Overlap> {
    let mut scratch = SegmentScratch::default();
    let mut known = KnownWinding::default();
    segment_inside(
        env,
        t,
        |i| v[i as usize],
        &a,
        &p,
        0.25,
        None,
        &mut known,
        &mut scratch,
    )
}

fn inside(a: Vec3, p: Vec3) -> Option<Overlap> {
    let (env, v, t) = cube();
    walked(&env, &v, &t, a, p)
}

/// The unit cube with more cubes in it, each `(scale, corner)`, wound outward or, `flip`,
/// inward (an envelope folded through itself); and `a → p` against it.
fn with_shells(shells: &[(f64, Vec3)], flip: bool, a: Vec3, p: Vec3) -> Option<Overlap> {
    let (_, mut v, mut t) = cube();
    let (base, faces) = (v.clone(), t.clone());
    for &(scale, corner) in shells {
        let n = v.len() as u32;
        v.extend(base.iter().map(|x| x * scale + corner));
        t.extend(faces.iter().map(|f| {
            let f = f.map(|i| i + n);
            if flip {
                [f[0], f[2], f[1]]
            } else {
                f
            }
        }));
    }
    walked(&Envelope::new(&v, &t).unwrap(), &v, &t, a, p)
}

/// The segment (0.1 → 0.3, 0.5, 0.5) inside the unit cube with `shells` (outward) ahead of
/// it, crossing none of their facets: wholly inside, all of it overlapping.
fn assert_wholly_inside(shells: &[(f64, Vec3)]) {
    let (a, p) = (Vec3::new(0.1, 0.5, 0.5), Vec3::new(0.3, 0.5, 0.5));
    let o = with_shells(shells, false, a, p).expect("inside by its winding number");
    assert!(o.wholly && o.outside == 0.0, "{o:?}");
}

/// A segment from outside through a pocket whose facets are wound inward (an envelope
/// folded through itself, as a coated torso's is where its mesh folds: iCub's) reads
/// leave-then-enter; the anchor is outside by its winding number, so nothing overlaps.
/// (Read from the first crossing's sign, the anchor was inside and nearly all of it
/// overlapped: a spring went from no overlap to all of its 72 mm, 29.5 J in one 1 µs step
/// of iCub's drop, measured.) Through the unit cube itself, the same segment still counts.
#[test]
fn a_segment_through_an_inverted_pocket_does_not_overlap() {
    let pocket = [(0.2, Vec3::new(2.0, 0.0, 0.0))];
    let o = with_shells(
        &pocket,
        true,
        Vec3::new(1.9, 0.1, 0.1),
        Vec3::new(2.3, 0.1, 0.1),
    );
    assert!(o.is_none(), "{o:?}");
    let o = with_shells(
        &pocket,
        true,
        Vec3::new(-0.5, 0.1, 0.1),
        Vec3::new(0.5, 0.1, 0.1),
    );
    let o = o.unwrap();
    assert!((o.outside - 0.5).abs() < 1e-9, "{o:?}");
}

/// A segment wholly inside an envelope folded through itself (a second, outward-wound
/// shell overlapping the first, ahead of it): the ray beyond it first enters the fold,
/// but its winding number says inside, and all of it overlaps. (By the first crossing's
/// sign it was outside, and came and went whole as the fold moved past: Talos's gripper,
/// 1.45 J at once at every step size, measured.)
#[test]
fn a_segment_wholly_inside_beside_a_fold_overlaps_by_all_of_it() {
    let fold = [(0.2, Vec3::new(0.6, 0.4, 0.4))];
    assert_wholly_inside(&fold);
}

/// A segment wholly inside the unit cube with six small shells ahead of it: the ray
/// beyond it crosses thirteen facets, and every one counts towards its winding number (1:
/// inside). Counting the first eight the BVH gave, the number was 0 or 2 by the BVH's
/// order, and a spring came and went whole (HyQ's legs in its trunk, 8–13 J at once).
#[test]
fn a_winding_number_counts_every_crossing_however_many() {
    let shells: Vec<(f64, Vec3)> = (0..6)
        .map(|k| (0.05, Vec3::new(0.35 + 0.1 * k as f64, 0.475, 0.475)))
        .collect();
    assert_wholly_inside(&shells);
}

#[test]
fn a_segment_ending_inside_overlaps_by_its_inside_length() {
    // From x = −1 to x = 0.3 through the x = 0 face: 0.3 of 1.3 inside.
    let o = inside(Vec3::new(-1.0, 0.4, 0.6), Vec3::new(0.3, 0.4, 0.6)).unwrap();
    // (To the segment's 1 nm offset.)
    assert!((o.outside - (1.0 - 0.3 / 1.3)).abs() < 1e-9, "{o:?}");
    assert!((o.grad - Vec3::new(-1.0, 0.0, 0.0)).norm() < 1e-12, "{o:?}");
    assert!((o.bary.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    // At a slant of 60° to the face normal the overlap's rate is 1/cos = 2.
    let (c, s) = (0.5, 0.75f64.sqrt());
    let p = Vec3::new(0.1, 0.5, 0.5);
    let o = inside(p - Vec3::new(c, s, 0.0) * 0.4, p).unwrap();
    assert!((o.grad.norm() - 2.0).abs() < 1e-9, "{o:?}");
    assert!(((1.0 - o.outside) * 0.4 - 0.1 / c).abs() < 1e-8, "{o:?}");
}

#[test]
fn a_segment_through_and_out_counts_only_what_is_inside() {
    // Through the whole cube: 1 of 3 inside; the two faces' normals cancel.
    let o = inside(Vec3::new(-1.0, 0.5, 0.5), Vec3::new(2.0, 0.5, 0.5)).unwrap();
    assert!((o.outside - 2.0 / 3.0).abs() < 1e-9, "{o:?}");
    assert!(o.grad.norm() < 1e-12, "{o:?}");
    // Missing it, or wholly outside: none.
    assert!(inside(Vec3::new(-1.0, 2.0, 0.5), Vec3::new(2.0, 2.0, 0.5)).is_none());
    assert!(inside(Vec3::new(-2.0, 0.5, 0.5), Vec3::new(-1.0, 0.5, 0.5)).is_none());
}

/// A segment from inside out overlaps by the stretch up to where it leaves, and the overlap
/// is continuous as its start crosses the surface (it was the stretch outside).
#[test]
fn a_segment_from_inside_out_counts_up_to_its_exit() {
    // From x = 0.8 to x = 2: 0.2 of 1.2 inside.
    let o = inside(Vec3::new(0.8, 0.4, 0.6), Vec3::new(2.0, 0.4, 0.6)).unwrap();
    assert!((o.outside - (1.0 - 0.2 / 1.2)).abs() < 1e-9, "{o:?}");
    assert!((o.grad - Vec3::new(1.0, 0.0, 0.0)).norm() < 1e-12, "{o:?}");
    // Its start on either side of the x = 0 face, the end beyond x = 1: 1 ± 1e-7 inside.
    let len = |x: f64| {
        let (a, p) = (Vec3::new(x, 0.5, 0.5), Vec3::new(2.0, 0.5, 0.5));
        (1.0 - inside(a, p).unwrap().outside) * (p - a).norm()
    };
    assert!((len(-1e-7) - 1.0).abs() < 3e-9 && (len(1e-7) - (1.0 - 1e-7)).abs() < 3e-9);
}

/// A segment passing through the envelope is first inside where it enters, however little
/// of it is inside (the kernel's test between bodies: a ball's kernel meeting a plate
/// thinner than its flesh, which the overlap's length alone never showed); from inside, at
/// its start.
#[test]
fn a_segment_is_first_inside_where_it_enters() {
    // From x = -2 to x = 3 through the unit cube: enters at 2/5, 1/5 of it inside.
    let o = inside(Vec3::new(-2.0, 0.4, 0.6), Vec3::new(3.0, 0.4, 0.6)).unwrap();
    assert!(
        (o.entry - 0.4).abs() < 1e-9 && (o.outside - 0.8).abs() < 1e-9,
        "{o:?}"
    );
    let o = inside(Vec3::new(0.5, 0.4, 0.6), Vec3::new(3.0, 0.4, 0.6)).unwrap();
    assert!(o.entry == 0.0, "{o:?}");
    let o = inside(Vec3::new(0.2, 0.4, 0.6), Vec3::new(0.8, 0.4, 0.6)).unwrap();
    assert!(o.wholly && o.entry == 0.0, "{o:?}");
}

/// A segment wholly inside overlaps by all of it, with no push, continuing the overlap of
/// one that leaves near its end.
#[test]
fn a_segment_wholly_inside_overlaps_by_all_of_it() {
    let o = inside(Vec3::new(0.2, 0.4, 0.6), Vec3::new(0.8, 0.4, 0.6)).unwrap();
    assert!(
        o.wholly && o.outside == 0.0 && o.grad == Vec3::zeros(),
        "{o:?}"
    );
    let leaving = inside(Vec3::new(0.2, 0.4, 0.6), Vec3::new(1.0 + 1e-6, 0.4, 0.6)).unwrap();
    assert!(!leaving.wholly && leaving.outside < 1e-5, "{leaving:?}");
}

/// A segment grazing an edge crosses two facets at one point, in through one and out through
/// the other: no overlap, in whichever order the two are found; just off the edge, none or
/// the little it cuts.
#[test]
fn a_segment_grazing_an_edge_does_not_overlap() {
    // Touching the x = 0, z = 0 edge at (0, 0.5, 0) from outside.
    for (a, p) in [
        (Vec3::new(-1.0, 0.5, 1.0), Vec3::new(1.0, 0.5, -1.0)),
        (Vec3::new(1.0, 0.5, -1.0), Vec3::new(-1.0, 0.5, 1.0)),
    ] {
        let o = inside(a, p);
        assert!(o.is_none_or(|o| o.outside == 1.0), "{o:?}");
        // Moved 1e-6 into the cube: it cuts the corner by about 2e-6 of its 2.8 m.
        let e = Vec3::new(1e-6, 0.0, 1e-6);
        let o = inside(a + e, p + e).unwrap();
        let cut = (1.0 - o.outside) * (p - a).norm();
        assert!(cut > 0.0 && cut < 1e-5, "{cut} {o:?}");
    }
}

/// `grad` and `moment` are the overlap's derivatives as the envelope moves and turns
/// (central differences; moving the segment the opposite way is the same): the contact's
/// push and its moment are then exactly the gradient of its energy.
#[test]
fn grad_and_moment_are_the_overlaps_derivatives() {
    let overlap = |a: Vec3, p: Vec3| {
        let o = inside(a, p).expect("crosses");
        ((1.0 - o.outside) * (p - a).norm(), o)
    };
    for (a, p) in [
        // Entering at slants through one face, through a top face, and through and out.
        (Vec3::new(-0.3, 0.4, 0.6), Vec3::new(0.2, 0.5, 0.7)),
        (Vec3::new(-0.3, 0.4, 0.6), Vec3::new(0.05, 0.9, 0.7)),
        (Vec3::new(0.3, 0.4, 1.3), Vec3::new(0.35, 0.5, 0.95)),
        (Vec3::new(-0.3, 0.4, 0.6), Vec3::new(1.3, 0.5, 0.7)),
    ] {
        assert_derivatives(&overlap, a, p);
    }
}

/// `overlap(a, p)`'s `grad` and `moment` against central differences of its length: the
/// segment moved by ∓e is the envelope moved by ±e; turned by ∓e about the origin, the
/// envelope turned by ±e.
fn assert_derivatives(overlap: &impl Fn(Vec3, Vec3) -> (f64, Overlap), a: Vec3, p: Vec3) {
    let (_, o) = overlap(a, p);
    let h = 1e-6;
    let (mut fd_grad, mut fd_moment) = (Vec3::zeros(), Vec3::zeros());
    for k in 0..3 {
        let mut e = Vec3::zeros();
        e[k] = h;
        let shift = |s: f64| overlap(a - e * s, p - e * s).0;
        fd_grad[k] = (shift(1.0) - shift(-1.0)) / (2.0 * h);
        let turn = |s: f64| {
            let r = |x: Vec3| x - (e * s).cross(&x);
            overlap(r(a), r(p)).0
        };
        fd_moment[k] = (turn(1.0) - turn(-1.0)) / (2.0 * h);
    }
    assert!((o.grad - fd_grad).norm() < 1e-6, "{o:?} vs {fd_grad:?}");
    assert!(
        (o.moment - fd_moment).norm() < 1e-6,
        "{o:?} vs {fd_moment:?}"
    );
}

/// Through an envelope folded through itself (a second, outward-wound shell overlapping
/// the unit cube and reaching out of it), a segment goes in, crosses the shell's face and
/// the cube's from within, and goes out: only the two crossings that begin and end its
/// inside stretch move the overlap, and `grad` and `moment` are still its derivatives.
/// (With the two inner crossings counted, Romeo's hip pushed its torso 23 times harder
/// than the overlap changed: 160 W from nowhere, 96 steps forced at 1 µs, measured.)
#[test]
fn crossings_within_a_fold_do_not_move_the_overlap() {
    let fold = [(0.5, Vec3::new(0.7, 0.45, 0.3))];
    let overlap = |a: Vec3, p: Vec3| {
        let o = with_shells(&fold, false, a, p).expect("crosses");
        ((1.0 - o.outside) * (p - a).norm(), o)
    };
    let (a, p) = (Vec3::new(-0.3, 0.2, 0.5), Vec3::new(1.5, 0.6, 0.55));
    let (d, o) = overlap(a, p);
    // In at x = 0, out of the shell at x = 1.2: the cube's exit at x = 1 is within it.
    assert!((d - 1.2 / 1.8 * (p - a).norm()).abs() < 1e-6, "{d} {o:?}");
    assert_derivatives(&overlap, a, p);
}

/// A closed sphere of radius 1 as `rings × around` quads (two triangles each, poles
/// fanned), wound outward: a curved envelope with many facets.
fn sphere(rings: usize, around: usize) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let mut v = vec![Vec3::new(0.0, 0.0, -1.0)];
    for r in 1..rings {
        let th = std::f64::consts::PI * r as f64 / rings as f64;
        for k in 0..around {
            let ph = std::f64::consts::TAU * k as f64 / around as f64;
            v.push(Vec3::new(
                th.sin() * ph.cos(),
                th.sin() * ph.sin(),
                -th.cos(),
            ));
        }
    }
    v.push(Vec3::new(0.0, 0.0, 1.0));
    let (n, top) = (around as u32, v.len() as u32 - 1);
    let at = |r: u32, k: u32| 1 + (r - 1) * n + k % n;
    let mut t = Vec::new();
    for k in 0..n {
        t.push([0, at(1, k + 1), at(1, k)]);
        t.push([top, at(rings as u32 - 1, k), at(rings as u32 - 1, k + 1)]);
        for r in 1..rings as u32 - 1 {
            let (a, b, c, d) = (at(r, k), at(r, k + 1), at(r + 1, k + 1), at(r + 1, k));
            t.push([a, b, c]);
            t.push([a, c, d]);
        }
    }
    (v, t)
}

proptest::proptest! {
    /// The facets near a segment, gathered with a margin, stand for the BVH walk of any
    /// segment whose ends have moved less than half the margin: the overlap is the same to
    /// the bit (the narrow phase keeps them across steps on that ground). Margins of
    /// millimetres, as kept between steps, and of 1e-8 m, as for a segment moving fast.
    #[test]
    fn facets_gathered_with_a_margin_give_the_same_overlap_as_the_walk(
        a in proptest::array::uniform3(-1.5f64..1.5),
        p in proptest::array::uniform3(-1.2f64..1.2),
        da in proptest::array::uniform3(-1.0f64..1.0),
        dp in proptest::array::uniform3(-1.0f64..1.0),
        margin in proptest::prop_oneof![1e-4f64..0.1, 1e-8f64..1e-7],
    ) {
        let (v, t) = sphere(12, 24);
        let env = Envelope::new(&v, &t).unwrap();
        let (a, p) = (Vec3::from(a), Vec3::from(p));
        let mut near = Vec::new();
        env.facets_near(&a, &p, margin, &mut near);
        let (a2, p2) = (a + Vec3::from(da) * 0.5 * margin, p + Vec3::from(dp) * 0.5 * margin);
        let mut scratch = SegmentScratch::default();
        let vertex = |i: u32| v[i as usize];
        let none = || KnownWinding::default();
        let walked = segment_inside(&env, &t, vertex, &a2, &p2, 1e-3, None, &mut none(), &mut scratch);
        let kept =
            segment_inside(&env, &t, vertex, &a2, &p2, 1e-3, Some(&near), &mut none(), &mut scratch);
        proptest::prop_assert_eq!(walked, kept);
        // And the margin keeps few: not the whole envelope for a short move.
        proptest::prop_assert!(near.len() < t.len());
    }

    /// A segment moved step by step (a spring beside another link, in and out of it) gives
    /// the same overlap to the bit with its end's winding number carried from test to test
    /// (the short path's crossings counted, over kept facets or the BVH) as with a ray cast
    /// at each test: on a sphere, and on a cube folded through itself (shells wound
    /// inward and outward, winding numbers 0 to 2).
    #[test]
    fn a_known_winding_number_gives_the_same_overlap_as_the_ray(
        a in proptest::array::uniform3(-0.2f64..1.2),
        p in proptest::array::uniform3(-0.2f64..1.2),
        moves in proptest::collection::vec(proptest::array::uniform3(-0.05f64..0.05), 1..24),
        folded in proptest::bool::ANY,
        walk in proptest::bool::ANY,
        margin in proptest::prop_oneof![1e-3f64..0.05, 1e-8f64..1e-7],
    ) {
        let (v, t) = if folded {
            let (_, mut v, mut t) = cube();
            let (base, faces) = (v.clone(), t.clone());
            for (k, &(scale, corner, flip)) in [
                (0.3, Vec3::new(0.2, 0.2, 0.2), true),
                (0.25, Vec3::new(0.55, 0.5, 0.45), false),
            ].iter().enumerate() {
                let n = v.len() as u32;
                v.extend(base.iter().map(|x| x * scale + corner + Vec3::repeat(0.01 * k as f64)));
                t.extend(faces.iter().map(|f| {
                    let f = f.map(|i| i + n);
                    if flip { [f[0], f[2], f[1]] } else { f }
                }));
            }
            (v, t)
        } else {
            let (v, t) = sphere(10, 20);
            (v.iter().map(|x| x * 0.5 + Vec3::repeat(0.5)).collect(), t)
        };
        let env = Envelope::new(&v, &t).unwrap();
        let vertex = |i: u32| v[i as usize];
        let mut scratch = SegmentScratch::default();
        let (mut a, mut p) = (Vec3::from(a), Vec3::from(p));
        // Kept facets and where they were gathered, as the narrow phase keeps them.
        let (mut near, mut ga, mut gp) = (Vec::new(), a, p);
        env.facets_near(&a, &p, margin, &mut near);
        let mut wound = None;
        for d in moves {
            let d = Vec3::from(d);
            (a, p) = (a + d * 0.3, p + d);
            if (a - ga).amax().max((p - gp).amax()) > 0.5 * margin {
                env.facets_near(&a, &p, margin, &mut near);
                (ga, gp) = (a, p);
            }
            let near_given = (!walk).then_some(&near[..]);
            let mut known = KnownWinding {
                at: wound,
                near_covers: near_given.is_some()
                    && wound.is_some_and(|(w, _): (Vec3, f64)| (w - gp).amax() <= 0.5 * margin),
            };
            let (a0, p0) = (a, p);
            let carried = segment_inside(&env, &t, vertex, &a0, &p0, 1e-3, near_given, &mut known, &mut scratch);
            wound = known.at;
            let cast = segment_inside(
                &env, &t, vertex, &a0, &p0, 1e-3, None, &mut KnownWinding::default(), &mut scratch,
            );
            proptest::prop_assert_eq!(carried, cast);
        }
    }
}
