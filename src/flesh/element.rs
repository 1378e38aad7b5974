//! One deformable element (the flesh of one link): its cylinders, propagation zones and mode,
//! and its collision envelope.
//!
//! Layout of the cylinders: `rings × samples`, ring-major; ring `r` runs from the element's
//! end 0 towards end 1, sample `k` turns counter-clockwise about the direction end 0 → end 1.
//! The envelope is the triangulated net of the sample points, closed by a fan to each end
//! point (paper Fig. 7), outward-oriented.

use super::spring::{Propagator, SpringParams};
use crate::dynamics::spatial::Vec3;

/// How a deformation of one cylinder spreads to its propagation zone (paper §2.2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PropagationMode {
    /// The radial force that moved P, times `kappa` (|kappa| < 1), is shared among the zone and
    /// each neighbour deforms through its own spring. kappa < 0 imitates constant volume
    /// (neighbours bulge), kappa > 0 constant area (neighbours follow P).
    Intuitive { kappa: f64 },
    /// The neighbour displacement keeping the envelope's volume, blended with the one keeping
    /// its area: `(1 - area_weight) δ_volume + area_weight δ_area`.
    Geometric { area_weight: f64 },
}

/// Where an element's shape came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CoatSource {
    Primitive,
    Mesh,
    Inertia,
}

impl CoatSource {
    pub fn name(&self) -> &'static str {
        match self {
            Self::Primitive => "primitive",
            Self::Mesh => "mesh",
            Self::Inertia => "inertia",
        }
    }
}

/// The fixed description of one element.
#[derive(Clone, Debug)]
pub struct Element {
    /// The URDF link it coats, and that link's index in `Model::frames`.
    pub link: String,
    pub frame: usize,
    pub source: CoatSource,
    pub rings: usize,
    pub samples: usize,
    /// First cylinder of this element in the flat per-cylinder arrays of the flesh state.
    pub offset: usize,
    /// Spring anchor: the link's centre of gravity, link frame.
    pub anchor: Vec3,
    /// Unit axis of each cylinder (link frame) and its rest length, m.
    pub axes: Vec<Vec3>,
    pub rest: Vec<f64>,
    /// The two end points closing the envelope (link frame).
    pub ends: [Vec3; 2],
    pub spring: SpringParams,
    pub mode: PropagationMode,
    /// Propagation zone of each cylinder (local indices), as CSR: cylinder i's zone is
    /// `zone_index[zone_start[i]..zone_start[i + 1]]`.
    pub zone_start: Vec<u32>,
    pub zone_index: Vec<u32>,
    /// Whether contacts are tested (the coating file's `collides`).
    pub collides: bool,
    /// The coating file's friction for this link, kinetic and static (`None`: the body's).
    pub friction: Option<f64>,
    pub static_friction: Option<f64>,
    /// Its place in an automatic-resolution pair (the coating file's `auto_resolution`).
    pub variant: Variant,
    /// Each cylinder's share of the springs, mean 1: the skin area it stands for projected on
    /// its slanted spring (`coating/area.rs`). Cylinder i's stiffness, damping and mass are
    /// `spring`'s times `weight[i]`, so that every cylinder has the same free motion (one
    /// propagator for the element) and the flesh pushes back as a material: `modulus` times
    /// the area pressed times the depth.
    pub weight: Vec<f64>,
    /// The flesh's foundation modulus, N/m³ (stiffness per unit of skin area), when the
    /// coating file sets the flesh as a material (`None`: per cylinder, all alike).
    pub modulus: Option<f64>,
}

/// An element on its own, or one of a link's two resolutions (each naming the other's index).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variant {
    Only,
    Coarse(usize),
    Fine(usize),
}

impl Variant {
    /// The element a link's skin and messages are numbered by (the coarse one of a pair).
    pub fn primary(&self, me: usize) -> usize {
        match self {
            Variant::Fine(c) => *c,
            _ => me,
        }
    }
}

impl Element {
    /// This element's lengths and rates from another resolution of the same link: each
    /// cylinder takes the deviation from rest (and the rate) of `src` at its own place on the
    /// tube, bilinear in (ring, angle) — rings sit at (r + ½)/rings along the tube, samples at
    /// k/samples of a turn.
    pub fn resample_from(
        &self,
        src: &Element,
        src_len: &[f64],
        src_rate: &[f64],
        len: &mut [f64],
        rate: &mut [f64],
    ) {
        let (sr, ss) = (src.rings, src.samples);
        for r in 0..self.rings {
            let u = ((r as f64 + 0.5) / self.rings as f64 * sr as f64 - 0.5)
                .clamp(0.0, (sr - 1) as f64);
            let r0 = (u.floor() as usize).min(sr - 1);
            let r1 = (r0 + 1).min(sr - 1);
            let fu = u - r0 as f64;
            for k in 0..self.samples {
                let v = k as f64 / self.samples as f64 * ss as f64;
                let k0 = (v.floor() as usize) % ss;
                let k1 = (k0 + 1) % ss;
                let fv = v - v.floor();
                let at = |f: &dyn Fn(usize) -> f64| {
                    let a = f(r0 * ss + k0) * (1.0 - fv) + f(r0 * ss + k1) * fv;
                    let b = f(r1 * ss + k0) * (1.0 - fv) + f(r1 * ss + k1) * fv;
                    a * (1.0 - fu) + b * fu
                };
                let i = r * self.samples + k;
                len[i] = self.rest[i] + at(&|j| src_len[j] - src.rest[j]);
                rate[i] = at(&|j| src_rate[j]);
            }
        }
    }

    pub fn cylinders(&self) -> usize {
        self.rings * self.samples
    }

    #[inline]
    pub fn index(&self, ring: usize, sample: usize) -> usize {
        ring * self.samples + sample % self.samples
    }

    /// The default zone: previous and next on the ring, same angle on the rings before and
    /// after (fewer at the end rings), up to `size` of them, nearest first.
    pub fn default_zones(rings: usize, samples: usize, size: usize) -> (Vec<u32>, Vec<u32>) {
        let mut start = Vec::with_capacity(rings * samples + 1);
        let mut index = Vec::new();
        for r in 0..rings {
            for k in 0..samples {
                start.push(index.len() as u32);
                let mut cand: Vec<usize> = Vec::new();
                if samples > 1 {
                    cand.push(r * samples + (k + samples - 1) % samples);
                    cand.push(r * samples + (k + 1) % samples);
                }
                if r > 0 {
                    cand.push((r - 1) * samples + k);
                }
                if r + 1 < rings {
                    cand.push((r + 1) * samples + k);
                }
                // Wider zones: further along the ring, alternating sides.
                let mut d = 2;
                while cand.len() < size && d <= samples / 2 {
                    cand.push(r * samples + (k + samples - d % samples) % samples);
                    cand.push(r * samples + (k + d) % samples);
                    d += 1;
                }
                cand.retain(|&c| c != r * samples + k);
                cand.dedup();
                let mut seen = Vec::new();
                for c in cand {
                    if !seen.contains(&c) && seen.len() < size {
                        seen.push(c);
                    }
                }
                index.extend(seen.iter().map(|&c| c as u32));
            }
        }
        start.push(index.len() as u32);
        (start, index)
    }

    pub fn zone(&self, i: usize) -> &[u32] {
        &self.zone_index[self.zone_start[i] as usize..self.zone_start[i + 1] as usize]
    }

    /// Cylinder i's stiffness, N/m.
    #[inline]
    pub fn stiffness(&self, i: usize) -> f64 {
        self.spring.stiffness * self.weight[i]
    }

    /// Cylinder i's damping, N·s/m.
    #[inline]
    pub fn damping(&self, i: usize) -> f64 {
        self.spring.damping * self.weight[i]
    }

    /// Sample point `i` for cylinder length `len`, link frame.
    #[inline]
    pub fn point(&self, i: usize, len: f64) -> Vec3 {
        self.anchor + self.axes[i] * len
    }

    /// Envelope triangles as vertex indices: `0..n` are the sample points, `n` and `n + 1` the
    /// two end points.
    pub fn envelope_triangles(&self) -> Vec<[u32; 3]> {
        let (rn, s) = (self.rings, self.samples);
        let n = (rn * s) as u32;
        let mut t = Vec::with_capacity(2 * rn * s);
        let id = |r: usize, k: usize| (r * s + k % s) as u32;
        for k in 0..s {
            t.push([n, id(0, k + 1), id(0, k)]);
        }
        for r in 0..rn.saturating_sub(1) {
            for k in 0..s {
                t.push([id(r, k), id(r, k + 1), id(r + 1, k + 1)]);
                t.push([id(r, k), id(r + 1, k + 1), id(r + 1, k)]);
            }
        }
        for k in 0..s {
            t.push([n + 1, id(rn - 1, k), id(rn - 1, k + 1)]);
        }
        t
    }

    /// Envelope vertex `v` at rest (link frame).
    #[inline]
    pub fn rest_vertex(&self, v: u32) -> Vec3 {
        self.envelope_vertex(v, &self.rest)
    }

    /// Envelope vertex `v` (see [`Self::envelope_triangles`]) for lengths `len`.
    #[inline]
    fn envelope_vertex(&self, v: u32, len: &[f64]) -> Vec3 {
        let v = v as usize;
        let n = self.cylinders();
        if v < n {
            self.point(v, len[v])
        } else {
            self.ends[v - n]
        }
    }

    /// For each envelope triangle, call `f(a, b, c)` with its vertices at lengths `len`.
    /// Iterates the topology without building it (no allocation).
    fn for_each_triangle(&self, len: &[f64], mut f: impl FnMut(Vec3, Vec3, Vec3)) {
        let (rn, s) = (self.rings, self.samples);
        let n = (rn * s) as u32;
        let id = |r: usize, k: usize| (r * s + k % s) as u32;
        let v = |i: u32| self.envelope_vertex(i, len);
        for k in 0..s {
            f(v(n), v(id(0, k + 1)), v(id(0, k)));
        }
        for r in 0..rn.saturating_sub(1) {
            for k in 0..s {
                let (a, b, c, d) = (
                    v(id(r, k)),
                    v(id(r, k + 1)),
                    v(id(r + 1, k + 1)),
                    v(id(r + 1, k)),
                );
                f(a, b, c);
                f(a, c, d);
            }
        }
        for k in 0..s {
            f(v(n + 1), v(id(rn - 1, k)), v(id(rn - 1, k + 1)));
        }
    }

    /// Signed volume enclosed by the envelope, m³ (positive when outward-oriented).
    pub fn volume(&self, len: &[f64]) -> f64 {
        let o = self.anchor;
        let mut v = 0.0;
        self.for_each_triangle(len, |a, b, c| v += (a - o).dot(&(b - o).cross(&(c - o))));
        v / 6.0
    }

    /// Surface area of the envelope, m².
    pub fn area(&self, len: &[f64]) -> f64 {
        let mut s = 0.0;
        self.for_each_triangle(len, |a, b, c| s += (b - a).cross(&(c - a)).norm());
        s / 2.0
    }

    pub fn propagator(&self, dt: f64) -> Propagator {
        Propagator::new(&self.spring, dt)
    }

    /// Spread a displacement `delta` (m, + outward) that was just applied to cylinder `i` to
    /// its zone, per the element's mode. `len` holds this element's current lengths (with P
    /// already displaced); `locked[j]` marks cylinders already deformed this step, which are
    /// left alone (and so is `i`: propagation never re-enters the cylinder that caused it).
    /// `work` is scratch of at least `len.len()` values (so that nothing is allocated).
    pub fn propagate(
        &self,
        i: usize,
        delta: f64,
        len: &mut [f64],
        locked: &[bool],
        work: &mut [f64],
    ) {
        let zone = self.zone(i);
        let free = zone
            .iter()
            .filter(|&&j| !locked[j as usize] && j as usize != i)
            .count();
        if free == 0 || delta == 0.0 {
            return;
        }
        let shared = match self.mode {
            PropagationMode::Intuitive { kappa } => {
                // Force k_P δ, times kappa, shared equally; each neighbour yields f / k_j. One
                // stiffness per element, so the stiffnesses cancel.
                kappa * delta / free as f64
            }
            PropagationMode::Geometric { area_weight } => {
                // Volume and area before P moved are the targets.
                len[i] -= delta;
                let (v0, a0) = (self.volume(len), self.area(len));
                len[i] += delta;
                let dv = self.solve_uniform(i, len, locked, work, |e, l| e.volume(l), v0);
                let da = self.solve_uniform(i, len, locked, work, |e, l| e.area(l), a0);
                (1.0 - area_weight) * dv + area_weight * da
            }
        };
        for &j in zone {
            let j = j as usize;
            if j != i && !locked[j] {
                len[j] = (len[j] + shared).max(0.0);
            }
        }
    }

    /// The displacement `d`, the same for every free zone member of `i`, that brings
    /// `measure(len + d)` back to `target` (Newton's method with a secant slope).
    fn solve_uniform(
        &self,
        i: usize,
        len: &[f64],
        locked: &[bool],
        work: &mut [f64],
        measure: impl Fn(&Element, &[f64]) -> f64,
        target: f64,
    ) -> f64 {
        let zone = self.zone(i);
        let trial = &mut work[..len.len()];
        trial.copy_from_slice(len);
        let eval = |d: f64, trial: &mut [f64]| {
            for &j in zone {
                let j = j as usize;
                if j != i && !locked[j] {
                    trial[j] = len[j] + d;
                }
            }
            measure(self, trial) - target
        };
        let scale = self.rest.iter().cloned().fold(0.0, f64::max).max(1e-6);
        let h = 1e-7 * scale;
        let mut d = 0.0;
        for _ in 0..8 {
            let r = eval(d, trial);
            let slope = (eval(d + h, trial) - r) / h;
            if !(slope.abs() > 1e-300) {
                break;
            }
            let step = r / slope;
            d -= step;
            if step.abs() < 1e-13 * scale {
                break;
            }
        }
        // A neighbour cannot be pushed through the kernel.
        if d.is_finite() {
            d
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A tube of `rings` × `samples` cylinders of rest length 1 along radial axes.
    fn tube(rings: usize, samples: usize) -> Element {
        let n = rings * samples;
        let (zone_start, zone_index) = Element::default_zones(rings, samples, 4);
        Element {
            link: "l".into(),
            frame: 0,
            source: CoatSource::Primitive,
            rings,
            samples,
            offset: 0,
            anchor: Vec3::zeros(),
            axes: vec![Vec3::x(); n],
            rest: vec![1.0; n],
            ends: [Vec3::zeros(), Vec3::zeros()],
            spring: SpringParams {
                stiffness: 1.0,
                damping: 0.0,
                mass: 1.0,
            },
            mode: PropagationMode::Intuitive { kappa: -0.3 },
            zone_start,
            zone_index,
            collides: true,
            friction: None,
            static_friction: None,
            variant: Variant::Only,
            weight: vec![1.0; n],
            modulus: None,
        }
    }

    /// Resampling carries a uniform deviation over exactly, a deviation linear along the tube
    /// exactly between the outermost rings, and a round trip coarse → fine → coarse of a field
    /// smooth around the tube closely.
    #[test]
    fn resampling_carries_the_deviation_over() {
        let (c, f) = (tube(6, 12), tube(12, 24));
        let (mut fl, mut fr) = (vec![0.0; f.cylinders()], vec![0.0; f.cylinders()]);
        let (cl, cr) = (vec![0.999; c.cylinders()], vec![0.5; c.cylinders()]);
        f.resample_from(&c, &cl, &cr, &mut fl, &mut fr);
        assert!(fl.iter().all(|l| (l - 0.999).abs() < 1e-15));
        assert!(fr.iter().all(|r| (r - 0.5).abs() < 1e-15));
        // Linear in the ring's place along the tube, (r + ½)/rings.
        let along = |e: &Element, i: usize| (i / e.samples) as f64 + 0.5;
        let cl: Vec<f64> = (0..c.cylinders())
            .map(|i| 1.0 + 1e-3 * along(&c, i) / 6.0)
            .collect();
        f.resample_from(&c, &cl, &cr, &mut fl, &mut fr);
        for i in 0..f.cylinders() {
            let x = along(&f, i) / 12.0;
            if x > 0.5 / 6.0 && x < 1.0 - 0.5 / 6.0 {
                assert!((fl[i] - (1.0 + 1e-3 * x)).abs() < 1e-15, "{i}");
            }
        }
        let smooth = |e: &Element, i: usize| {
            1.0 + 1e-3 * (std::f64::consts::TAU * (i % e.samples) as f64 / e.samples as f64).cos()
        };
        let cl: Vec<f64> = (0..c.cylinders()).map(|i| smooth(&c, i)).collect();
        f.resample_from(&c, &cl, &cr, &mut fl, &mut fr);
        let (mut back, mut br) = (vec![0.0; c.cylinders()], vec![0.0; c.cylinders()]);
        c.resample_from(&f, &fl, &fr, &mut back, &mut br);
        for i in 0..c.cylinders() {
            assert!((back[i] - cl[i]).abs() < 1e-4 * 1e-3 * 40.0, "{i}");
        }
    }
}
