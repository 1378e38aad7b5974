//! A link's tube: its axis and extent fitted to the link's geometry (`plan_tube`), then sampled
//! into a flesh element (`build_element`).

use super::placement::{fit_rays, Placement};
use super::*;
use crate::collision::{sample_triangles, triangles_area};
use crate::dynamics::spatial::RigidInertia;

/// How far inside its geometry's box, as a share of the box's size on each axis, a link's
/// centre of gravity must be for its springs to start there: enough to move a placeholder
/// `<inertial>` on a face (measured at 5 %, the reduced iCub's drop took 8 850 steps instead
/// of 4 828).
pub(super) const COM_CLEARANCE: f64 = 0.01;

/// A link's tube before it becomes an element: where it is and how to sample it.
#[derive(Clone)]
pub(super) struct Tube {
    pub(super) frame: usize,
    pub(super) link: String,
    pub(super) source: CoatSource,
    pub(super) geometry: Geometry,
    pub(super) geometry_volume: f64,
    pub(super) origin: Vec3,
    pub(super) axis: Vec3,
    pub(super) u: Vec3,
    pub(super) w: Vec3,
    pub(super) t_min: f64,
    pub(super) t_max: f64,
    pub(super) reach: f64,
    pub(super) radius_scale: f64,
    /// See [`LinkSettings::thicken`] (zero: none).
    pub(super) thicken: Vec3,
    pub(super) settings: LinkSettings,
    pub(super) mass: f64,
    /// The weight the flesh is sized to carry, kg (at least `mass`): a floating robot's whole
    /// mass (it stands, lands or lies on any of its links), else the link's own.
    pub(super) load: f64,
    /// Its centre of gravity, when that lies outside its geometry's box less
    /// [`COM_CLEARANCE`] of its size at each face (the anchor is then the
    /// geometry's centre; said in the coating report's adjustments).
    pub(super) com_outside: Option<Vec3>,
    pub(super) anchor: Vec3,
    /// Half-spaces `n · x ≤ d` (link frame) the element must keep to (see `coat`).
    pub(super) planes: Vec<(Vec3, f64)>,
    /// Half-spaces `n · x ≤ d` of a piece of a link cut by planes (`Tube::cut_piece`): its rays
    /// stop at them, so that a piece's skin ends where the next piece's begins.
    pub(super) cuts: Vec<(Vec3, f64)>,
    /// The coating file its settings came from (for messages).
    pub(super) coating_file: String,
    /// Rings and samples per ring chosen by `refine::refine_tube` (or a piece's refinement), in
    /// place of the automatic ones (`None`: those).
    pub(super) refined: Option<(usize, usize)>,
    /// Where its rings stand (`placement::fit_rays`); fitted to its shape by
    /// `refine::refine_tube` where that meets the fidelity target.
    pub(super) placement: Placement,
}

/// A unit vector orthogonal to `a`.
pub(super) fn orthogonal(a: &Vec3) -> Vec3 {
    let pick = if a.x.abs() < 0.6 {
        Vec3::x()
    } else if a.y.abs() < 0.6 {
        Vec3::y()
    } else {
        Vec3::z()
    };
    (pick - a * a.dot(&pick)).normalize()
}

/// What a link's flesh is fitted to: its collision geometry, points on its surface, its volume
/// and where it came from.
pub(super) struct LinkSurface {
    pub(super) geometry: Geometry,
    points: Vec<Vec3>,
    volume: f64,
    source: CoatSource,
}

/// The link's collision primitives; else its meshes that load; else the box of its inertia.
pub(super) fn link_surface(
    model: &Model,
    fi: usize,
    warnings: &mut Vec<String>,
) -> Result<LinkSurface, CoatError> {
    let frame = &model.frames[fi];
    let link_err = |msg: String| CoatError::Link {
        link: frame.name.clone(),
        msg,
    };
    let mut geometry = Geometry::new();
    let mut points: Vec<Vec3> = Vec::new();
    let mut volume = 0.0;
    let mut source = None;
    // Primitives first, then meshes.
    for c in model.collisions.iter().filter(|c| c.frame == fi) {
        let Shape::Primitive(part) = &c.shape else {
            continue;
        };
        if !part.is_proper() {
            warnings.push(format!(
                "link '{}': a degenerate collision primitive is ignored",
                frame.name
            ));
            continue;
        }
        geometry
            .add(&c.origin, part)
            .map_err(|e| link_err(e.to_string()))?;
        part.surface_points(&c.origin, &mut points);
        volume += part.volume();
        source = Some(CoatSource::Primitive);
    }
    if source.is_none() {
        for c in model.collisions.iter().filter(|c| c.frame == fi) {
            let Shape::Mesh { uri, path, scale } = &c.shape else {
                continue;
            };
            let Some(path) = path else { continue };
            match read_mesh(path) {
                Ok((v, t)) => {
                    let v: Vec<Vec3> = v.iter().map(|p| p.component_mul(scale)).collect();
                    let mesh_volume = crate::flesh::SkinMesh {
                        vertices: v.clone(),
                        normals: Vec::new(),
                        triangles: t.clone(),
                    }
                    .volume()
                    .abs();
                    // Solids that pass through each other: one part each (see closed_pieces).
                    let pieces = crate::collision::closed_pieces(&v, &t)
                        .unwrap_or_else(|| vec![(v.clone(), t.clone())]);
                    let mut added = Vec::new();
                    for (pv, pt) in pieces {
                        let part = Solid::Mesh {
                            vertices: pv,
                            triangles: pt,
                        };
                        match geometry.add(&c.origin, &part) {
                            Ok(()) => added.push(()),
                            Err(e) => warnings.push(format!(
                                "link '{}': mesh {uri}: {e}; trying the next source",
                                frame.name
                            )),
                        }
                    }
                    if added.is_empty() {
                        continue;
                    }
                    points.extend(v.iter().map(|p| c.origin.transform_point(p)));
                    volume += mesh_volume;
                    source = Some(CoatSource::Mesh);
                }
                Err(e) => warnings.push(format!(
                    "link '{}': {e:#}; trying the next source",
                    frame.name
                )),
            }
        }
    }
    // Several primitives usually overlap (a capsule made of a cylinder and two spheres): count
    // their union once.
    let primitives = model
        .collisions
        .iter()
        .filter(|c| c.frame == fi && matches!(c.shape, Shape::Primitive(_)))
        .count();
    if source == Some(CoatSource::Primitive) && primitives > 1 {
        let b = Aabb::of_points(&points);
        let pad = (b.max - b.min) * 0.02;
        volume = geometry.union_volume(&(b.min - pad), &(b.max + pad), 48);
    }
    if let Some(source) = source {
        return Ok(LinkSurface {
            geometry,
            points,
            volume,
            source,
        });
    }
    let (pose, solid) = inertia_box(&frame.name, &frame.inertia, warnings);
    geometry
        .add(&pose, &solid)
        .map_err(|e| link_err(e.to_string()))?;
    solid.surface_points(&pose, &mut points);
    Ok(LinkSurface {
        geometry,
        points,
        volume: match solid {
            Solid::Box { size } => size.x * size.y * size.z,
            _ => unreachable!(),
        },
        source: CoatSource::Inertia,
    })
}

/// The box with the link's mass and inertia, at its CoG along its principal axes.
fn inertia_box(link: &str, inertia: &RigidInertia, warnings: &mut Vec<String>) -> (Pose, Solid) {
    // The box with the link's mass and inertia, at its CoG along its principal axes.
    let eig = inertia.inertia_com.symmetric_eigen();
    let m = inertia.mass.max(1e-9);
    let i = eig.eigenvalues;
    let mut dims = Vec3::new(
        (6.0 * (i[1] + i[2] - i[0]) / m).max(0.0).sqrt(),
        (6.0 * (i[0] + i[2] - i[1]) / m).max(0.0).sqrt(),
        (6.0 * (i[0] + i[1] - i[2]) / m).max(0.0).sqrt(),
    );
    // A point mass (zero tensor) gets the cube of water of its mass.
    let cube = (m / 1000.0).cbrt();
    for d in dims.iter_mut() {
        *d = d.max(0.25 * cube);
    }
    if dims.max() < 1e-6 {
        dims = Vec3::repeat(cube);
    }
    // Inertias inflated beyond any solid (placeholder values are common: the UR5's wrists
    // have the inertia of a 0.5 m box of 1.2 kg, 9 kg/m³) do not describe the shape: keep
    // the proportions, at the density of water.
    let density = m / (dims.x * dims.y * dims.z);
    if density < 100.0 {
        dims *= (density / 1000.0).cbrt();
        warnings.push(format!(
            "link '{}': its inertia is that of a {:.2} m box at {density:.0} kg/m³, too light for \
             a solid: coated from a box of the same proportions at 1000 kg/m³ instead",
            link,
            dims.max() * (1000.0 / density).cbrt()
        ));
    }
    let mut rot: Mat3 = eig.eigenvectors;
    if rot.determinant() < 0.0 {
        rot.column_mut(2).neg_mut();
    }
    (Pose::new(rot, inertia.com), Solid::Box { size: dims })
}

/// The most a floating robot's link flesh is sized to carry, in multiples of the mass of the
/// rigid body it is on: springs stiff enough for the whole robot on a link of a few grams
/// between two joints whip it round faster than any step follows (G1's 70 g ankle pitch link
/// under 35 kg).
const MAX_LOAD_RATIO: f64 = 100.0;

/// Decide a link's source, axis and extent.
pub(super) fn plan_tube(
    model: &Model,
    fi: usize,
    s: LinkSettings,
    warnings: &mut Vec<String>,
) -> Result<Tube, CoatError> {
    let frame = &model.frames[fi];
    let link_err = |msg: String| CoatError::Link {
        link: frame.name.clone(),
        msg,
    };
    let LinkSurface {
        geometry,
        points,
        volume,
        source,
    } = link_surface(model, fi, warnings)?;
    let inertia = frame.inertia;

    let centroid = points.iter().sum::<Vec3>() / points.len().max(1) as f64;
    let size = points
        .iter()
        .map(|p| (p - centroid).norm())
        .fold(0.0, f64::max)
        .max(1e-4);
    // The main axis: joint to the joint of the child continuing the chain (heaviest subtree).
    let (origin, axis) = match continuation(model, fi).map(|c| model.frames[c].joint_origin.trans) {
        // The joint-to-joint line, when it is long enough and runs through the geometry.
        Some(d)
            if d.norm() > 0.25 * size && {
                let a = d.normalize();
                (centroid - a * centroid.dot(&a)).norm() < 0.25 * size
            } =>
        {
            (Vec3::zeros(), d.normalize())
        }
        _ => (centroid, principal_axis(&points, &centroid)),
    };
    let (t_min, t_max, reach) = extent(&points, &origin, &axis);
    if !(t_max - t_min > 1e-6) {
        return Err(link_err("its geometry has no extent along any axis".into()));
    }
    let u = orthogonal(&axis);
    let w = axis.cross(&u);
    // The springs start at the centre of gravity when it lies within the geometry's box,
    // `COM_CLEARANCE` of its size clear of each face; one outside it (a placeholder `<inertial>` at the
    // link's origin, the geometry elsewhere) would have springs through whatever lies between,
    // and one on a face springs along that face (the Panda's fingers have their `<inertial>`
    // at the joint, on the pad's face: a spring lying in the pad entered a grasped box 14 mm
    // deep at once as the pad touched, measured): the geometry's centre instead.
    let (lo, hi) = points.iter().fold(
        (Vec3::repeat(f64::INFINITY), Vec3::repeat(f64::NEG_INFINITY)),
        |(lo, hi), p| (lo.inf(p), hi.sup(p)),
    );
    let clear = (hi - lo) * COM_CLEARANCE;
    let com_inside = inertia.mass > 0.0
        && (0..3).all(|k| {
            inertia.com[k] >= lo[k] + clear[k] - 1e-9 && inertia.com[k] <= hi[k] - clear[k] + 1e-9
        });
    // A massless link: its springs' parameters those of a link of water of its geometry's
    // volume.
    let mass = if inertia.mass > 0.0 {
        inertia.mass
    } else {
        1000.0 * volume
    };
    Ok(Tube {
        frame: fi,
        link: frame.name.clone(),
        source,
        geometry,
        geometry_volume: volume,
        origin,
        axis,
        u,
        w,
        t_min,
        t_max,
        reach: 2.0 * reach + 1e-3,
        radius_scale: s.radius_scale.unwrap_or(1.0),
        thicken: s.thicken.map(Vec3::from).unwrap_or_else(Vec3::zeros),
        planes: Vec::new(),
        cuts: Vec::new(),
        coating_file: String::new(),
        refined: None,
        placement: Placement::Even,
        mass,
        load: if model.floating_base() {
            // The rigid body's mass: a sole or a sensor frame welded to a foot is the foot.
            let body = frame.body.map_or(0.0, |b| model.bodies[b].inertia.mass);
            model
                .total_mass()
                .min(MAX_LOAD_RATIO * body.max(inertia.mass).max(1000.0 * volume))
                .max(mass)
        } else {
            mass
        },
        com_outside: (inertia.mass > 0.0 && !com_inside).then_some(inertia.com),
        anchor: if com_inside { inertia.com } else { centroid },
        settings: s,
    })
}

/// The principal axis of `points` about `centroid` (their covariance's largest eigenvector).
fn principal_axis(points: &[Vec3], centroid: &Vec3) -> Vec3 {
    let eig = covariance(points, centroid).symmetric_eigen();
    let k = eig.eigenvalues.imax();
    eig.eigenvectors.column(k).into_owned().normalize()
}

/// The covariance of `points` about `centroid` (unnormalised: its eigenvectors are the
/// principal axes).
pub(super) fn covariance(points: &[Vec3], centroid: &Vec3) -> Mat3 {
    let mut cov = Mat3::zeros();
    for p in points {
        let d = p - centroid;
        cov += d * d.transpose();
    }
    cov
}

/// The extent of `points` along the line `origin + t·axis` (`t_min`, `t_max`) and the farthest
/// any lies from it.
fn extent(points: &[Vec3], origin: &Vec3, axis: &Vec3) -> (f64, f64, f64) {
    let (mut t_min, mut t_max) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut reach: f64 = 0.0;
    for p in points {
        let t = (p - origin).dot(axis);
        t_min = t_min.min(t);
        t_max = t_max.max(t);
        reach = reach.max(((p - origin) - axis * t).norm());
    }
    (t_min, t_max, reach)
}

/// Surface samples taken on a group of parts or a link to fit a piece's tube.
const PIECE_SAMPLES: f64 = 2000.0;

/// About `PIECE_SAMPLES` points spread by area on triangles (`Geometry::triangles`), and their
/// vertices.
pub(super) fn surface_samples(v: &[Vec3], t: &[[u32; 3]]) -> Vec<Vec3> {
    let area = triangles_area(v, t);
    let mut points = Vec::new();
    sample_triangles(v, t, PIECE_SAMPLES / area.max(1e-12), &mut points);
    points.extend_from_slice(v);
    points
}

impl Tube {
    /// The tube of one group of this link's parts (`group`, link frame; see
    /// `Geometry::groups`): along the group's principal axis, ray-cast onto its parts alone,
    /// its springs anchored at their centroid, `geometry_volume` the group's own. Its `mass`
    /// is still the link's: the caller shares it out before building. `None` for a group with
    /// no extent.
    pub(super) fn part_group(&self, group: Geometry) -> Option<Tube> {
        let (v, t) = group.triangles();
        let points = surface_samples(&v, &t);
        let volume = crate::flesh::SkinMesh {
            vertices: v,
            normals: Vec::new(),
            triangles: t,
        }
        .volume()
        .abs();
        Some(Tube {
            geometry: group,
            geometry_volume: volume,
            ..self.fitted_to(&points)?
        })
    }

    /// The piece of this link (or piece) on the side `n · x ≤ d` of a plane (link frame), fitted
    /// to `points` (the link's surface samples) on that side, its rays and skin stopped at the
    /// plane; the geometry stays the link's (the rays see it whole, the cut closes it). `mass`
    /// and `geometry_volume` are still the link's: the caller shares them out. `None` for a
    /// side with no extent.
    pub(super) fn cut_piece(&self, points: &[Vec3], n: Vec3, d: f64) -> Option<Tube> {
        let side: Vec<Vec3> = points
            .iter()
            .copied()
            .filter(|p| n.dot(p) <= d && self.cuts.iter().all(|(m, e)| m.dot(p) <= *e))
            .collect();
        if side.len() < 8 {
            return None;
        }
        let mut piece = self.fitted_to(&side)?;
        piece.cuts.push((n, d));
        Some(piece)
    }

    /// This tube refitted to `points` (a group's or a piece's surface samples): along their
    /// principal axis over their extent, its springs anchored at their centroid, its resolution
    /// the automatic one; `None` for points with no extent.
    fn fitted_to(&self, points: &[Vec3]) -> Option<Tube> {
        let centroid = points.iter().sum::<Vec3>() / points.len().max(1) as f64;
        let axis = principal_axis(points, &centroid);
        let (t_min, t_max, reach) = extent(points, &centroid, &axis);
        if !(t_max - t_min > 1e-6) || !centroid.iter().all(|x| x.is_finite()) {
            return None;
        }
        let u = orthogonal(&axis);
        Some(Tube {
            origin: centroid,
            axis,
            u,
            w: axis.cross(&u),
            t_min,
            t_max,
            reach: 2.0 * reach + 1e-3,
            com_outside: None,
            anchor: centroid,
            refined: None,
            ..self.clone()
        })
    }

    /// Rings and samples per ring where the coating file sets none: one sample every
    /// `SPACING` of the tube's length and of its widest girth, within the bounds below (a
    /// fingertip gets the fewest, a forearm more; see docs/flesh.md for the fidelity this buys).
    pub(super) fn resolution(&self) -> (usize, usize) {
        if let Some(r) = self.refined {
            return r;
        }
        let girth = std::f64::consts::PI * (self.reach - 1e-3);
        let rings = ((self.t_max - self.t_min) / SPACING).ceil() as usize + 1;
        let samples = 2 * ((girth / SPACING / 2.0).ceil() as usize);
        (
            rings.clamp(MIN_RINGS, MAX_RINGS),
            samples.clamp(MIN_SAMPLES, MAX_SAMPLES),
        )
    }

    /// The ring centre `c` moved, in its plane, to the middle of the geometry's extent there
    /// (twice: the extent seen from the new centre), so that an offset part of the link (a
    /// motor housing beside the axis) is seen from inside rather than missed. Unchanged where
    /// fewer than three rays hit.
    pub(super) fn recentre(&self, mut c: Vec3, dirs: &[Vec3]) -> Vec3 {
        for _ in 0..2 {
            let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
            let mut hits = 0;
            for d in dirs {
                if let Some(r) = self.ray(&c, d) {
                    let p = d * r;
                    for (k, e) in [self.u, self.w].iter().enumerate() {
                        lo[k] = lo[k].min(p.dot(e));
                        hi[k] = hi[k].max(p.dot(e));
                    }
                    hits += 1;
                }
            }
            if hits < 3 {
                break;
            }
            c += self.u * (0.5 * (lo[0] + hi[0])) + self.w * (0.5 * (lo[1] + hi[1]));
        }
        c
    }

    /// For a ray from `c` along `d` that meets no geometry: the distance along it of the point
    /// nearest the geometry's surface (scanned at 32 steps up to the reach), so that the skin
    /// there stands by the link rather than in empty space.
    pub(super) fn nearest_along(&self, c: &Vec3, d: &Vec3) -> f64 {
        let mut best = (f64::INFINITY, f64::NAN);
        for i in 1..=32 {
            let r = self.reach * i as f64 / 32.0;
            let q = c + d * r;
            // No nearer than the nearest part's box: not nearer than the best so far.
            if self.geometry.distance_lower_bound(&q) >= best.0 {
                continue;
            }
            if let Some(dist) = self.geometry.distance_to_union_surface(&q) {
                if dist < best.0 {
                    best = (dist, r);
                }
            }
        }
        best.1
    }

    /// The distance along unit `d` from `c` to the outermost surface of the geometry within
    /// the reach, stopped at the piece's cuts (those `c` is inside of).
    pub(super) fn ray(&self, c: &Vec3, d: &Vec3) -> Option<f64> {
        let r = self.geometry.outermost(c, d, self.reach)?;
        Some(self.cuts.iter().fold(r, |r, (n, off)| {
            let (nc, nd) = (n.dot(c), n.dot(d));
            if nc <= *off && nd > 1e-12 {
                r.min((off - nc) / nd)
            } else {
                r
            }
        }))
    }

    /// Pull `p` towards the anchor, along its spring, until it is inside every half-space.
    pub(super) fn clip(&self, p: Vec3) -> Vec3 {
        let g = self.anchor;
        let mut s: f64 = 1.0;
        for (n, d) in self.planes.iter().chain(&self.cuts) {
            let (ng, np) = (n.dot(&g), n.dot(&p));
            if np > *d && ng <= *d {
                s = s.min((d - ng) / (np - ng));
            }
        }
        g + (p - g) * s
    }
}

/// The child frame continuing the chain from frame `fi`: the one with the heaviest subtree.
fn continuation(model: &Model, fi: usize) -> Option<usize> {
    let children: Vec<usize> = (0..model.frames.len())
        .filter(|&c| model.frames[c].parent == Some(fi))
        .collect();
    let subtree_mass = |root: usize| -> f64 {
        let mut m = 0.0;
        let mut st = vec![root];
        while let Some(f) = st.pop() {
            m += model.frames[f].inertia.mass;
            st.extend((0..model.frames.len()).filter(|&c| model.frames[c].parent == Some(f)));
        }
        m
    };
    children
        .iter()
        .copied()
        .filter(|&c| subtree_mass(c) > 0.0)
        .max_by(|&a, &b| subtree_mass(a).total_cmp(&subtree_mass(b)).then(b.cmp(&a)))
}

/// Sample a tube into a flesh element: rings × samples rays cast outward onto its geometry.
pub(super) fn build_element(t: &Tube) -> Result<Element, CoatError> {
    let s = &t.settings;
    let (auto_rings, auto_samples) = t.resolution();
    let rings = s.rings.unwrap_or(auto_rings);
    let samples = s.samples.unwrap_or(auto_samples);
    let n = rings * samples;
    let (dirs, centers, mut radii) = fit_rays(t, rings, samples);
    // Rays that found nothing at all take their ring's mean (or the whole tube's).
    let mean = |xs: &[f64]| {
        let v: Vec<f64> = xs
            .iter()
            .copied()
            .filter(|x| x.is_finite() && *x > 0.0)
            .collect();
        (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
    };
    let all = mean(&radii).unwrap_or(0.1 * (t.t_max - t.t_min));
    for r in 0..rings {
        let ring_mean = mean(&radii[r * samples..(r + 1) * samples]).unwrap_or(all);
        for x in &mut radii[r * samples..(r + 1) * samples] {
            if !(x.is_finite() && *x > 0.0) {
                *x = ring_mean;
            }
        }
    }
    let mut axes = Vec::with_capacity(n);
    let mut rest = Vec::with_capacity(n);
    for r in 0..rings {
        for k in 0..samples {
            let side = 1.0 + dirs[k].dot(&t.thicken).max(0.0);
            let p = t.clip(centers[r] + dirs[k] * (radii[r * samples + k] * t.radius_scale * side));
            let d = p - t.anchor;
            let l = d.norm();
            let tiny = 1e-4 * (t.t_max - t.t_min);
            if l > tiny {
                axes.push(d / l);
                rest.push(l);
            } else {
                // Clipped onto the anchor (a split through a shared anchor): a stub pointing
                // into the element's own side.
                let inward = -t.planes.iter().map(|(n, _)| *n).sum::<Vec3>();
                let dir = inward
                    .try_normalize(1e-12)
                    .or_else(|| (centers[r] - t.anchor).try_normalize(1e-12))
                    .unwrap_or(t.axis);
                axes.push(dir);
                rest.push(tiny);
            }
        }
    }
    // Each end closes on the geometry: from the end ring's centre along the axis to the
    // outermost surface there (else to the extent's plane).
    let end = |c: Vec3, dir: Vec3, t_end: f64| {
        let plane = c + t.axis * (t_end - (c - t.origin).dot(&t.axis));
        let reach = 2.0 * (plane - c).norm() + 1e-3;
        let d = t.geometry.outermost(&c, &dir, reach);
        t.clip(d.map_or(plane, |d| c + dir * d))
    };
    let ends = [
        end(centers[0], -t.axis, t.t_min),
        end(centers[rings - 1], t.axis, t.t_max),
    ];
    let mean_radius = radii.iter().sum::<f64>() / n as f64 * t.radius_scale;
    let mass = s.mass.unwrap_or(0.1 * t.mass.max(1e-6) / n as f64);
    // As a material, each cylinder's share of the springs is the skin area it stands for, as
    // its spring sees it, `A cos²` (see `area.rs`); set per cylinder (the default), all alike.
    let (weight, stiffness, modulus) = match s.modulus() {
        Some(modulus) => {
            let points: Vec<Vec3> = (0..n).map(|i| t.anchor + axes[i] * rest[i]).collect();
            let (weight, projected) = super::area::weights(&super::area::projected_areas(
                t, &dirs, &centers, &points, &axes,
            ));
            (weight, modulus * projected / n as f64, Some(modulus))
        }
        None => {
            let k = s.stiffness.unwrap_or_else(|| {
                let support = (n as f64 / 8.0).max(1.0);
                (t.load.max(1e-6) * 9.81 / (support * 0.05 * mean_radius.max(1e-4))).max(1.0)
            });
            (vec![1.0; n], k, None)
        }
    };
    let damping = s
        .damping
        .unwrap_or_else(|| s.damping_ratio.unwrap_or(0.5) * 2.0 * (stiffness * mass).sqrt());
    let mode = match s.mode {
        Some(Propagation::Geometric) => PropagationMode::Geometric {
            area_weight: s.area_weight.unwrap_or(0.0),
        },
        _ => PropagationMode::Intuitive {
            kappa: s.kappa.unwrap_or(-0.3),
        },
    };
    let (zone_start, zone_index) = zones(t, rings, samples)?;
    Ok(Element {
        link: t.link.clone(),
        frame: t.frame,
        source: t.source,
        rings,
        samples,
        offset: 0,
        anchor: t.anchor,
        axes,
        rest,
        ends,
        spring: SpringParams {
            stiffness,
            damping,
            mass,
        },
        mode,
        zone_start,
        zone_index,
        collides: t.settings.collides.unwrap_or(true),
        friction: t.settings.friction,
        static_friction: t.settings.static_friction,
        variant: crate::flesh::element::Variant::Only,
        weight,
        modulus,
    })
}

/// The element's zones as CSR: the default neighbourhoods, with the coating file's explicit
/// lists in their place.
fn zones(t: &Tube, rings: usize, samples: usize) -> Result<(Vec<u32>, Vec<u32>), CoatError> {
    let s = &t.settings;
    let n = rings * samples;
    let (mut zone_start, mut zone_index) =
        Element::default_zones(rings, samples, s.zone_size.unwrap_or(4));
    if let Some(zones) = &s.zones {
        // Rebuild the CSR with the explicit lists in place of the defaults.
        let mut lists: Vec<Vec<u32>> = (0..n)
            .map(|i| zone_index[zone_start[i] as usize..zone_start[i + 1] as usize].to_vec())
            .collect();
        for (key, list) in zones {
            let bad = |msg: String| CoatError::Field {
                file: t.coating_file.clone(),
                table: format!("links.{}", t.link),
                field: format!("zones.{key}"),
                msg,
            };
            let i: usize = key
                .parse()
                .map_err(|_| bad("the key must be a cylinder index".into()))?;
            if i >= n {
                return Err(bad(format!("cylinder {i} does not exist ({n} cylinders)")));
            }
            if let Some(j) = list.iter().find(|&&j| j >= n || j == i) {
                return Err(bad(format!("{j} is not another cylinder of this element")));
            }
            lists[i] = list.iter().map(|&j| j as u32).collect();
        }
        zone_start.clear();
        zone_index.clear();
        for l in &lists {
            zone_start.push(zone_index.len() as u32);
            zone_index.extend_from_slice(l);
        }
        zone_start.push(zone_index.len() as u32);
    }
    Ok((zone_start, zone_index))
}
