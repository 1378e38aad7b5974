//! The skin layer: a uniform bicubic B-spline surface (periodic around the tube, C2) that passes
//! through every sample point, closed at each end of the tube by tripling a row of control
//! points at the element's end point, so that the surface passes through it too. Its control
//! net is solved from the sample points (interpolation: a circulant system around each ring, a
//! tridiagonal one along each column), so the skin stands where the flesh is; with the sample
//! points themselves as control points (the paper's reading) the surface shrinks inside them,
//! by 4.5 % of the radius on a ring of 12. Tessellated into a watertight, outward-oriented
//! triangle mesh with normals.

use super::element::Element;
use crate::dynamics::spatial::Vec3;

/// Tessellation density: vertices per B-spline span around the tube and along it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SkinResolution {
    pub around: usize,
    pub along: usize,
}

impl Default for SkinResolution {
    fn default() -> Self {
        Self {
            around: 2,
            along: 2,
        }
    }
}

/// A triangle mesh (link frame or world frame, as its producer says).
#[derive(Clone, Debug, Default)]
pub struct SkinMesh {
    pub vertices: Vec<Vec3>,
    pub normals: Vec<Vec3>,
    pub triangles: Vec<[u32; 3]>,
}

impl SkinMesh {
    pub fn clear(&mut self) {
        self.vertices.clear();
        self.normals.clear();
        self.triangles.clear();
    }

    /// Signed volume (positive when closed and outward-oriented), m³.
    pub fn volume(&self) -> f64 {
        self.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.vertices[i as usize]);
                a.dot(&b.cross(&c))
            })
            .sum::<f64>()
            / 6.0
    }

    /// Every undirected edge is used by exactly two triangles, once in each direction: closed,
    /// manifold and consistently oriented.
    pub fn is_watertight(&self) -> bool {
        let mut directed: Vec<(u32, u32)> = Vec::with_capacity(self.triangles.len() * 3);
        for t in &self.triangles {
            for e in 0..3 {
                directed.push((t[e], t[(e + 1) % 3]));
            }
        }
        directed.sort_unstable();
        if directed.windows(2).any(|w| w[0] == w[1]) {
            return false;
        }
        directed
            .iter()
            .all(|&(a, b)| directed.binary_search(&(b, a)).is_ok())
    }
}

/// Uniform cubic B-spline basis at `t ∈ [0, 1]` and its first and second derivatives.
#[inline]
pub fn basis(t: f64) -> ([f64; 4], [f64; 4], [f64; 4]) {
    let (t2, t3, s) = (t * t, t * t * t, 1.0 - t);
    (
        [
            s * s * s / 6.0,
            (3.0 * t3 - 6.0 * t2 + 4.0) / 6.0,
            (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) / 6.0,
            t3 / 6.0,
        ],
        [
            -0.5 * s * s,
            1.5 * t2 - 2.0 * t,
            -1.5 * t2 + t + 0.5,
            0.5 * t2,
        ],
        [s, 3.0 * t - 2.0, 1.0 - 3.0 * t, t],
    )
}

/// The skin surface of one element at its current lengths.
pub struct Surface<'a> {
    pub element: &'a Element,
    pub lengths: &'a [f64],
}

impl Surface<'_> {
    /// Spans around (one per sample) and along (rings + 3).
    pub fn spans(&self) -> (usize, usize) {
        (self.element.samples, self.element.rings + 3)
    }

    /// The control net, rows (rings + 6) × samples, row-major, into `net`: rows 0–2 the first
    /// end point, the last three the second, and between them the rows whose surface passes
    /// through the sample points. `scratch` holds the solver's work (allocation-free once warm).
    pub fn control_net(&self, net: &mut Vec<Vec3>, scratch: &mut NetScratch) {
        let e = self.element;
        let (n, rings) = (e.samples, e.rings);
        net.clear();
        net.resize((rings + 6) * n, Vec3::zeros());
        for j in 0..3 {
            net[j * n..(j + 1) * n].fill(e.ends[0]);
            net[(rings + 3 + j) * n..(rings + 4 + j) * n].fill(e.ends[1]);
        }
        // Around each ring: the periodic system (c[k-1] + 4 c[k] + c[k+1]) / 6 = s[k], whose
        // inverse is the circulant with first row w[k] = √3 (λ^k + λ^(n-k)) / (1 - λ^n),
        // λ = √3 - 2. The point at knot k is centred on control point k + 1 (span k starts
        // there), so sample k is the point at knot k - 1.
        // Refilled in place when the sample count changes from one element to the next (no
        // allocation once the longest ring has been seen).
        if scratch.weights.len() != n {
            let l = 3f64.sqrt() - 2.0;
            let ln = l.powi(n as i32);
            scratch.weights.clear();
            scratch.weights.extend(
                (0..n).map(|k| {
                    3f64.sqrt() * (l.powi(k as i32) + l.powi((n - k) as i32)) / (1.0 - ln)
                }),
            );
        }
        for r in 0..rings {
            let row = &mut net[(r + 3) * n..(r + 4) * n];
            for (k, c) in row.iter_mut().enumerate() {
                let mut acc = Vec3::zeros();
                for (m, w) in scratch.weights.iter().enumerate() {
                    let i = e.index(r, (k + m) % n);
                    acc += e.point(i, self.lengths[i]) * *w;
                }
                *c = acc;
            }
        }
        // Along each column: (q[r-1] + 4 q[r] + q[r+1]) / 6 = c[r], q[-1] and q[rings] the end
        // points (Thomas' algorithm; the diagonal dominates).
        scratch.diag.clear();
        let mut d = 4.0;
        for _ in 0..rings {
            scratch.diag.push(d);
            d = 4.0 - 1.0 / d;
        }
        for k in 0..n {
            let at = |r: usize| (r + 3) * n + k;
            // Forward: eliminate the sub-diagonal.
            let mut prev = Vec3::zeros();
            for r in 0..rings {
                let mut rhs = net[at(r)] * 6.0;
                if r == 0 {
                    rhs -= e.ends[0];
                }
                if r + 1 == rings {
                    rhs -= e.ends[1];
                }
                if r > 0 {
                    rhs -= prev / scratch.diag[r - 1];
                }
                net[at(r)] = rhs;
                prev = rhs;
            }
            // Back substitution.
            let mut next = Vec3::zeros();
            for r in (0..rings).rev() {
                let q = (net[at(r)] - next) / scratch.diag[r];
                net[at(r)] = q;
                next = q;
            }
        }
    }

    /// Point and derivatives (d/du, d/dv, d²/du², d²/dv²) in span (iu, iv) at (tu, tv).
    /// Solves the control net each call: for checks, not for loops (see [`Tessellator`]).
    pub fn eval(&self, iu: usize, tu: f64, iv: usize, tv: f64) -> [Vec3; 5] {
        let mut net = Vec::new();
        self.control_net(&mut net, &mut NetScratch::default());
        let n = self.element.samples;
        let (bu, du, ddu) = basis(tu);
        let (bv, dv, ddv) = basis(tv);
        let mut out = [Vec3::zeros(); 5];
        for (j, ((bvj, dvj), ddvj)) in bv.iter().zip(&dv).zip(&ddv).enumerate() {
            for (i, ((bui, dui), ddui)) in bu.iter().zip(&du).zip(&ddu).enumerate() {
                let p = net[(iv + j) * n + (iu + i) % n];
                out[0] += p * (bui * bvj);
                out[1] += p * (dui * bvj);
                out[2] += p * (bui * dvj);
                out[3] += p * (ddui * bvj);
                out[4] += p * (bui * ddvj);
            }
        }
        out
    }

    /// Append the tessellation to `out` (link frame), with outward normals. Allocates its
    /// scratch; repeated tessellation should use a [`Tessellator`].
    pub fn tessellate(&self, res: SkinResolution, out: &mut SkinMesh) {
        Tessellator::default().tessellate(self, res, out);
    }
}

/// The control-net solver's work.
#[derive(Clone, Debug, Default)]
pub struct NetScratch {
    /// First row of the inverse circulant, for the current number of samples.
    weights: Vec<f64>,
    /// Thomas' algorithm's eliminated diagonal, per ring.
    diag: Vec<f64>,
}

/// Scratch for tessellating skins again and again without allocating (once warm).
#[derive(Clone, Debug, Default)]
pub struct Tessellator {
    control: Vec<Vec3>,
    net: NetScratch,
    row: Vec<Vec3>,
    row_dv: Vec<Vec3>,
}

impl Tessellator {
    /// Append the skin of every element of `flesh` at `lengths` (link frames, one shell per
    /// element) to `out`.
    pub fn tessellate_flesh(
        &mut self,
        flesh: &super::Flesh,
        lengths: &[f64],
        res: SkinResolution,
        out: &mut SkinMesh,
    ) {
        for e in &flesh.elements {
            let l = &lengths[e.offset..e.offset + e.cylinders()];
            self.tessellate(
                &Surface {
                    element: e,
                    lengths: l,
                },
                res,
                out,
            );
        }
    }

    /// Append `surface`'s tessellation to `out` (link frame), with outward normals.
    pub fn tessellate(&mut self, surface: &Surface, res: SkinResolution, out: &mut SkinMesh) {
        let e = surface.element;
        let (su, sv) = surface.spans();
        let (au, av) = (res.around.max(1), res.along.max(1));
        let nu = su * au;
        let rows = sv * av + 1;
        // The control net once: rows (rings + 6) × samples.
        surface.control_net(&mut self.control, &mut self.net);
        let base = out.vertices.len() as u32;
        let axis = (e.ends[1] - e.ends[0])
            .try_normalize(1e-15)
            .unwrap_or(Vec3::z());
        out.vertices.push(e.ends[0]);
        out.normals.push(-axis);
        let ubasis: Vec<([f64; 4], [f64; 4])> = (0..au)
            .map(|c| {
                let (b, d, _) = basis(c as f64 / au as f64);
                (b, d)
            })
            .collect();
        for row in 1..rows - 1 {
            let (iv, tv) = (row / av, (row % av) as f64 / av as f64);
            let (bv, dv, _) = basis(tv);
            // Blend the four control rows once per tessellation row.
            self.row.clear();
            self.row_dv.clear();
            for k in 0..su {
                let (mut q, mut dq) = (Vec3::zeros(), Vec3::zeros());
                for j in 0..4 {
                    let c = self.control[(iv + j) * su + k];
                    q += c * bv[j];
                    dq += c * dv[j];
                }
                self.row.push(q);
                self.row_dv.push(dq);
            }
            for col in 0..nu {
                let (iu, (bu, du)) = (col / au, ubasis[col % au]);
                let (mut p, mut pu, mut pv) = (Vec3::zeros(), Vec3::zeros(), Vec3::zeros());
                for i in 0..4 {
                    let k = (iu + i) % su;
                    p += self.row[k] * bu[i];
                    pu += self.row[k] * du[i];
                    pv += self.row_dv[k] * bu[i];
                }
                out.vertices.push(p);
                out.normals
                    .push(pu.cross(&pv).try_normalize(1e-300).unwrap_or(axis));
            }
        }
        out.vertices.push(e.ends[1]);
        out.normals.push(axis);
        let last = base + 1 + ((rows - 2) * nu) as u32;
        let v = |r: usize, c: usize| base + 1 + (r * nu + c % nu) as u32;
        let inner = rows - 2;
        for c in 0..nu {
            out.triangles.push([base, v(0, c + 1), v(0, c)]);
        }
        for r in 0..inner.saturating_sub(1) {
            for c in 0..nu {
                out.triangles.push([v(r, c), v(r, c + 1), v(r + 1, c + 1)]);
                out.triangles.push([v(r, c), v(r + 1, c + 1), v(r + 1, c)]);
            }
        }
        for c in 0..nu {
            out.triangles
                .push([last, v(inner - 1, c), v(inner - 1, c + 1)]);
        }
    }
}
