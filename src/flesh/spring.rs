//! The radial stiffness layer's cylinder: a damped spring `m x'' + c x' + k x = f` advanced by
//! its exact closed-form solution (f constant over the step), exact at every step size.
//!
//! With `x_eq = f / k`, `y = x - x_eq`, `a = c / (2m)` (decay rate) and `s = k/m - a²`:
//! `y(t) = e^{-a t} [y0 C(t) + (v0 + a y0) S(t)]`, where `C = cos(√s t)`, `S = sin(√s t)/√s`
//! when under-damped (s > 0), `cosh`/`sinh` when over-damped (s < 0), and `C = 1`, `S = t` when
//! critically damped. Near the critical band (|s t²| small) C and S are evaluated by their
//! Taylor series in `s t²`, which has no cancellation; over-damped, the two real roots are
//! used directly (the slow one as `-(k/m)/(a + √-s)`, without cancellation).
//!
//! The solution is linear in (y0, v0), so for one spring and one step size it is a 2x2 matrix
//! [`Propagator`]: computing it once per element and step leaves a few multiply-adds per
//! cylinder.

/// Parameters of one damped spring: stiffness N/m, damping N·s/m, mass kg, rest length m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpringParams {
    pub stiffness: f64,
    pub damping: f64,
    pub mass: f64,
}

impl SpringParams {
    /// Damping ratio ζ = c / (2 √(k m)).
    pub fn damping_ratio(&self) -> f64 {
        self.damping / (2.0 * (self.stiffness * self.mass).sqrt())
    }

    /// Undamped natural angular frequency √(k/m), rad/s.
    pub fn natural_frequency(&self) -> f64 {
        (self.stiffness / self.mass).sqrt()
    }
}

/// The exact map (y0, v0) → (y(dt), v(dt)) of one spring over one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Propagator {
    pub yy: f64,
    pub yv: f64,
    pub vy: f64,
    pub vv: f64,
    pub dt: f64,
}

/// `C(t)` and `S(t)` (see the module doc) times `e^{-a t}`.
fn damped_basis(a: f64, s: f64, t: f64) -> (f64, f64) {
    let x2 = s * t * t;
    if x2.abs() < 1e-2 {
        // Near-critical (or tiny step): series in x2, truncation error < 1e-16 relative.
        let c = 1.0
            + x2 * (-1.0 / 2.0
                + x2 * (1.0 / 24.0 + x2 * (-1.0 / 720.0 + x2 * (1.0 / 40320.0 - x2 / 3628800.0))));
        let st = 1.0
            + x2 * (-1.0 / 6.0
                + x2 * (1.0 / 120.0
                    + x2 * (-1.0 / 5040.0 + x2 * (1.0 / 362880.0 - x2 / 39916800.0))));
        let e = (-a * t).exp();
        (e * c, e * st * t)
    } else if s > 0.0 {
        let w = s.sqrt();
        let (sn, cs) = (w * t).sin_cos();
        let e = (-a * t).exp();
        (e * cs, e * sn / w)
    } else {
        // Over-damped: e^{-a t} cosh(h t) = (e^{r1 t} + e^{r2 t}) / 2, with r1 = -(a - h)
        // computed as -(a² + s)/(a + h) = -(k/m)/(a + h).
        let h = (-s).sqrt();
        let r1 = -(a * a + s) / (a + h);
        let r2 = -(a + h);
        let (e1, e2) = ((r1 * t).exp(), (r2 * t).exp());
        (0.5 * (e1 + e2), 0.5 * (e1 - e2) / h)
    }
}

impl Propagator {
    pub fn new(p: &SpringParams, dt: f64) -> Self {
        let a = p.damping / (2.0 * p.mass);
        let s = p.stiffness / p.mass - a * a;
        let (ec, es) = damped_basis(a, s, dt);
        // y = ec y0 + es (v0 + a y0);  y' = -a y + [-s es y0 + ec (v0 + a y0)].
        let yy = ec + a * es;
        let yv = es;
        let vy = -a * yy - s * es + a * ec;
        let vv = -a * es + ec;
        Self { yy, yv, vy, vv, dt }
    }

    /// Advance one spring: `x = l - l0` and its rate, under constant force `f` (with `inv_k`
    /// = 1/k). Returns the new (x, x').
    #[inline(always)]
    pub fn apply(&self, x: f64, v: f64, f_over_k: f64) -> (f64, f64) {
        let y = x - f_over_k;
        (
            f_over_k + self.yy * y + self.yv * v,
            self.vy * y + self.vv * v,
        )
    }
}

/// How the free motion of the cylinders is advanced over a step. The closed form (default) is
/// exact at any step; the others are the classic fixed-step schemes, kept to show where they
/// fail (`soft_skin stability`, `soft_skin chart`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FleshIntegrator {
    #[default]
    ClosedForm,
    /// x += dt v, v += dt a(x, v): stable only for dt < 2ζ/ω.
    ExplicitEuler,
    /// v += dt a(x, v), then x += dt v: stable for dt < 2/ω (undamped).
    SemiImplicitEuler,
    /// Classic fourth-order Runge–Kutta: stable for dt < 2√2/ω (undamped).
    Rk4,
}

impl FleshIntegrator {
    pub const ALL: [FleshIntegrator; 4] = [
        Self::ClosedForm,
        Self::ExplicitEuler,
        Self::SemiImplicitEuler,
        Self::Rk4,
    ];

    /// The name in scene files and on the command line.
    pub fn name(&self) -> &'static str {
        match self {
            Self::ClosedForm => "closed-form",
            Self::ExplicitEuler => "explicit-euler",
            Self::SemiImplicitEuler => "semi-implicit-euler",
            Self::Rk4 => "rk4",
        }
    }
}

impl std::str::FromStr for FleshIntegrator {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| {
                format!(
                    "unknown flesh integrator '{s}' (expected closed-form, explicit-euler, \
                     semi-implicit-euler or rk4)"
                )
            })
    }
}

/// One step of `dt` of a fixed-step scheme (not the closed form) on `x'' = a_f - k x - c x'`
/// (`k`, `c` per unit mass, `a_f` the force per unit mass): the new (x, x').
#[inline(always)]
pub fn explicit_step(
    m: FleshIntegrator,
    k: f64,
    c: f64,
    a_f: f64,
    dt: f64,
    x: f64,
    v: f64,
) -> (f64, f64) {
    let acc = |x: f64, v: f64| a_f - k * x - c * v;
    match m {
        FleshIntegrator::ClosedForm => unreachable!("the closed form has its propagator"),
        FleshIntegrator::ExplicitEuler => (x + dt * v, v + dt * acc(x, v)),
        FleshIntegrator::SemiImplicitEuler => {
            let v1 = v + dt * acc(x, v);
            (x + dt * v1, v1)
        }
        FleshIntegrator::Rk4 => {
            let (k1x, k1v) = (v, acc(x, v));
            let (k2x, k2v) = (
                v + 0.5 * dt * k1v,
                acc(x + 0.5 * dt * k1x, v + 0.5 * dt * k1v),
            );
            let (k3x, k3v) = (
                v + 0.5 * dt * k2v,
                acc(x + 0.5 * dt * k2x, v + 0.5 * dt * k2v),
            );
            let (k4x, k4v) = (v + dt * k3v, acc(x + dt * k3x, v + dt * k3v));
            (
                x + dt / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x),
                v + dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v),
            )
        }
    }
}

/// The largest step at which `m` keeps the free spring `p` bounded: where the spectral radius
/// of its one-step map reaches 1 (`None` for the closed form, stable at any step; 0 when no
/// step is stable, as explicit Euler undamped).
pub fn critical_step(m: FleshIntegrator, p: &SpringParams) -> Option<f64> {
    if m == FleshIntegrator::ClosedForm {
        return None;
    }
    let (k, c) = (p.stiffness / p.mass, p.damping / p.mass);
    let w = k.sqrt();
    let radius = |dt: f64| {
        // The one-step map's columns: the images of (1, 0) and (0, 1).
        let (a, b) = explicit_step(m, k, c, 0.0, dt, 1.0, 0.0);
        let (cc, d) = explicit_step(m, k, c, 0.0, dt, 0.0, 1.0);
        let (half_tr, det) = (0.5 * (a + d), a * d - cc * b);
        let disc = half_tr * half_tr - det;
        if disc >= 0.0 {
            (half_tr.abs() + disc.sqrt()).max((half_tr.abs() - disc.sqrt()).abs())
        } else {
            det.sqrt()
        }
    };
    let mut lo = 1e-3 / w;
    if radius(lo) > 1.0 {
        return Some(0.0);
    }
    let mut hi = lo;
    while radius(hi) <= 1.0 {
        lo = hi;
        hi *= 1.05;
        if hi > 1e3 / w {
            return Some(f64::INFINITY);
        }
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if radius(mid) <= 1.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(lo)
}

/// [`advance_all`] by a fixed-step scheme, for springs `p`.
pub fn advance_all_explicit(
    m: FleshIntegrator,
    p: &SpringParams,
    dt: f64,
    rest: &[f64],
    length: &mut [f64],
    rate: &mut [f64],
    force: &[f64],
    weight: &[f64],
) {
    let (k, c) = (p.stiffness / p.mass, p.damping / p.mass);
    for (i, ((l, r), l0)) in length.iter_mut().zip(rate.iter_mut()).zip(rest).enumerate() {
        let a_f = force.get(i).map_or(0.0, |f| f / (p.mass * weight[i]));
        let (x, v) = explicit_step(m, k, c, a_f, dt, *l - l0, *r);
        *l = l0 + x;
        *r = v;
    }
}

/// Advance a whole set of springs sharing one propagator (an element's cylinders) in place.
/// `force` may be empty (no external force); spring i's stiffness is `weight[i] /
/// inv_stiffness` (its mass and damping in the same proportion). Straight loops over slices,
/// so it vectorises.
pub fn advance_all(
    prop: &Propagator,
    inv_stiffness: f64,
    rest: &[f64],
    length: &mut [f64],
    rate: &mut [f64],
    force: &[f64],
    weight: &[f64],
) {
    // A spring that has come to rest decays towards 0 through subnormal numbers, which are
    // ~20x slower on x86: deviations below 1e-200 m (or m/s) are flushed to zero.
    let flush = |x: f64| if x.abs() < 1e-200 { 0.0 } else { x };
    if force.is_empty() {
        for ((l, r), l0) in length.iter_mut().zip(rate.iter_mut()).zip(rest) {
            let y = flush(*l - l0);
            let v = flush(*r);
            *l = l0 + prop.yy * y + prop.yv * v;
            *r = prop.vy * y + prop.vv * v;
        }
    } else {
        for ((((l, r), l0), f), w) in length
            .iter_mut()
            .zip(rate.iter_mut())
            .zip(rest)
            .zip(force)
            .zip(weight)
        {
            let (x, v) = prop.apply(flush(*l - l0), flush(*r), f * inv_stiffness / w);
            *l = l0 + x;
            *r = v;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// RK4 on the ODE itself, at a tiny step, as the independent reference.
    fn rk4(p: &SpringParams, x0: f64, v0: f64, f: f64, t: f64, n: usize) -> (f64, f64) {
        let h = t / n as f64;
        let acc = |x: f64, v: f64| (f - p.damping * v - p.stiffness * x) / p.mass;
        let (mut x, mut v) = (x0, v0);
        for _ in 0..n {
            let (k1x, k1v) = (v, acc(x, v));
            let (k2x, k2v) = (v + 0.5 * h * k1v, acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v));
            let (k3x, k3v) = (v + 0.5 * h * k2v, acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v));
            let (k4x, k4v) = (v + h * k3v, acc(x + h * k3x, v + h * k3v));
            x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
            v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        }
        (x, v)
    }

    fn params(zeta: f64) -> SpringParams {
        let (k, m) = (400.0, 0.25);
        SpringParams {
            stiffness: k,
            mass: m,
            damping: zeta * 2.0 * (k * m).sqrt(),
        }
    }

    #[test]
    fn closed_form_matches_rk4_in_every_regime() {
        for zeta in [0.0, 0.05, 0.7, 1.0 - 1e-9, 1.0, 1.0 + 1e-9, 1.3, 8.0] {
            let p = params(zeta);
            for (x0, v0, f) in [(0.01, 0.0, 0.0), (-0.003, 0.4, 2.0), (0.0, -1.0, -5.0)] {
                let t = 0.3;
                let (xr, vr) = rk4(&p, x0, v0, f, t, 200_000);
                let (x, v) = Propagator::new(&p, t).apply(x0, v0, f / p.stiffness);
                let scale_x = xr
                    .abs()
                    .max(1e-3 * (x0.abs() + (f / p.stiffness).abs() + v0.abs() / 40.0));
                let scale_v = vr.abs().max(1e-3 * (v0.abs() + 40.0 * x0.abs()));
                assert!(
                    (x - xr).abs() <= 1e-12 * scale_x.max(1e-12) + 1e-17,
                    "ζ={zeta}: x {x} vs {xr}"
                );
                assert!(
                    (v - vr).abs() <= 1e-11 * scale_v.max(1e-12) + 1e-16,
                    "ζ={zeta}: v {v} vs {vr}"
                );
            }
        }
    }

    #[test]
    fn two_half_steps_equal_one_step() {
        for zeta in [0.0, 0.2, 1.0 - 1e-7, 1.0, 1.0 + 1e-7, 3.0, 50.0] {
            let p = params(zeta);
            for dt in [1e-5, 1e-3, 0.02, 0.5] {
                let (x0, v0, fk) = (0.02, -0.3, 0.004);
                let one = Propagator::new(&p, 2.0 * dt).apply(x0, v0, fk);
                let half = Propagator::new(&p, dt);
                let (x1, v1) = half.apply(x0, v0, fk);
                let two = half.apply(x1, v1, fk);
                let sx = one.0.abs().max(1e-6);
                let sv = one.1.abs().max(1e-4);
                assert!(
                    (one.0 - two.0).abs() <= 1e-12 * sx,
                    "ζ={zeta} dt={dt}: {one:?} {two:?}"
                );
                assert!(
                    (one.1 - two.1).abs() <= 1e-12 * sv.max(1.0),
                    "ζ={zeta} dt={dt}: {one:?} {two:?}"
                );
            }
        }
    }

    #[test]
    fn continuous_across_the_critical_band() {
        // The three formulas meet: no jump at the band's edges.
        let t = 0.05;
        let mut prev: Option<(f64, f64)> = None;
        for i in 0..2001 {
            let zeta = 0.9 + 0.2 * i as f64 / 2000.0;
            let r = Propagator::new(&params(zeta), t).apply(0.01, 0.2, 0.0);
            if let Some(p) = prev {
                assert!(
                    (r.0 - p.0).abs() < 1e-6 && (r.1 - p.1).abs() < 1e-4,
                    "jump at ζ={zeta}"
                );
            }
            prev = Some(r);
        }
    }

    #[test]
    fn paper_formula_light_damping_zero_velocity() {
        // Paper: l(t) = l0 + (l1 - l0) e^{-γ t} cos(√(k/m) t), for light damping, v = 0.
        let p = SpringParams {
            stiffness: 1e4,
            mass: 0.1,
            damping: 0.02,
        };
        let gamma = p.damping / (2.0 * p.mass);
        let (l0, l1, t) = (0.05, 0.045, 0.013);
        let (x, _) = Propagator::new(&p, t).apply(l1 - l0, 0.0, 0.0);
        let paper = (l1 - l0) * (-gamma * t).exp() * (p.natural_frequency() * t).cos();
        // Equal up to the light-damping approximation (ζ = 3e-4).
        assert!((x - paper).abs() < 1e-3 * (l1 - l0).abs(), "{x} vs {paper}");
    }

    /// The critical steps against their closed forms: explicit Euler 2ζ/ω, semi-implicit
    /// Euler 2(√(1+ζ²) − ζ)/ω, RK4 2√2/ω undamped; explicit Euler undamped: none.
    #[test]
    fn critical_steps_match_their_closed_forms() {
        let p = params(0.5);
        let w = p.natural_frequency();
        let rel = |a: f64, b: f64| ((a - b) / b).abs();
        let ee = critical_step(FleshIntegrator::ExplicitEuler, &p).unwrap();
        assert!(rel(ee, 1.0 / w) < 1e-9, "{ee}");
        let se = critical_step(FleshIntegrator::SemiImplicitEuler, &p).unwrap();
        assert!(rel(se, 2.0 * (1.25f64.sqrt() - 0.5) / w) < 1e-9, "{se}");
        let rk = critical_step(FleshIntegrator::Rk4, &params(0.0)).unwrap();
        assert!(rel(rk, 8f64.sqrt() / w) < 1e-9, "{}", rk * w);
        assert_eq!(
            critical_step(FleshIntegrator::ExplicitEuler, &params(0.0)),
            Some(0.0)
        );
        assert_eq!(critical_step(FleshIntegrator::ClosedForm, &p), None);
        // Below the critical step a scheme decays, above it it grows.
        for m in [
            FleshIntegrator::ExplicitEuler,
            FleshIntegrator::SemiImplicitEuler,
            FleshIntegrator::Rk4,
        ] {
            let h = critical_step(m, &p).unwrap();
            let (k, c) = (p.stiffness / p.mass, p.damping / p.mass);
            let run = |dt: f64| {
                let (mut x, mut v) = (1.0, 0.0);
                for _ in 0..2000 {
                    (x, v) = explicit_step(m, k, c, 0.0, dt, x, v);
                }
                x.abs() + v.abs() / w
            };
            assert!(run(0.9 * h) < 1.0, "{m:?} below");
            assert!(!(run(1.1 * h) <= 1.0), "{m:?} above"); // (grown past f64: NaN)
        }
    }
}
