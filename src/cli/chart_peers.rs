//! `soft_skin chart --peers`: the contact sweep's block drop against a peer engine's (issue 16),
//! every engine's peak ground force against the closed form of the contact it stands for, a
//! Kelvin–Voigt spring-damper (the flesh's modulus times the block's face, its normal damping),
//! on the same axes as the sweep.

use super::plot::Point;
use super::CliError;
use anyhow::anyhow;
use std::path::Path;

/// The block's mass (kg), the face it lands on (m²) and how far it falls (m).
pub const MASS: f64 = 2.0;
pub const FACE: f64 = 0.2 * 0.2;
pub const DROP: f64 = 0.04;

/// The peak of `K x + C x'` for a mass `m` landing at `v0` on a spring `k` and damper `c` under
/// gravity (`m x'' = m g − k x − c x'` while in contact), by RK4 at 0.1 µs.
pub fn kelvin_voigt_peak(k: f64, c: f64, m: f64, v0: f64) -> f64 {
    let g = 9.81;
    let acc = |x: f64, v: f64| g - (k * x + c * v) / m;
    let (mut x, mut v, h, mut peak) = (0.0f64, v0, 1e-7, 0.0f64);
    // Until the spring lets go or the velocity has turned and the force is falling.
    for _ in 0..10_000_000 {
        let (k1x, k1v) = (v, acc(x, v));
        let (k2x, k2v) = (v + 0.5 * h * k1v, acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v));
        let (k3x, k3v) = (v + 0.5 * h * k2v, acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v));
        let (k4x, k4v) = (v + h * k3v, acc(x + h * k3x, v + h * k3v));
        x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        let f = k * x + c * v;
        if f < peak && v < 0.0 {
            break;
        }
        peak = peak.max(f);
    }
    peak
}

/// A peer engine's rows, `engine,dt_s,cpu_s_per_sim_s,<last>` (the header must say so): each
/// (engine, step s, CPU s per simulated s, last value), every number finite and positive (the
/// CPU and the last also 0 where `zero_ok`), and each step accepted by `step_ok` (`Err`: why not). An error
/// names the file and the line. (Read by `chart --peers` and `bench slope --peers`.)
pub(crate) fn read(
    path: &Path,
    last: &str,
    zero_ok: bool,
    step_ok: impl Fn(f64) -> Result<(), String>,
) -> Result<Vec<(String, f64, f64, f64)>, CliError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| anyhow!("--peers {}: cannot read it: {e}", path.display()))?;
    let header = format!("engine,dt_s,cpu_s_per_sim_s,{last}");
    let mut lines = text.lines().enumerate();
    if lines.next().map(|(_, h)| h.trim()) != Some(header.as_str()) {
        return Err(anyhow!("--peers {}: line 1 must be `{header}`", path.display()).into());
    }
    let mut rows = Vec::new();
    for (i, line) in lines.filter(|(_, l)| !l.trim().is_empty()) {
        let bad = |why: String| anyhow!("--peers {} line {}: {why}", path.display(), i + 1);
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 4 || f[0].trim().is_empty() {
            return Err(bad("want 4 fields, an engine's name first".into()).into());
        }
        let mut num = [0.0; 3];
        for (k, x) in num.iter_mut().enumerate() {
            let zero = zero_ok && k > 0;
            let floor_ok = |x: f64| x > 0.0 || (zero && x == 0.0);
            *x = f[k + 1]
                .trim()
                .parse::<f64>()
                .ok()
                .filter(|&x| x.is_finite() && floor_ok(x))
                .ok_or_else(|| {
                    let want = if zero {
                        "a number ≥ 0"
                    } else {
                        "a positive number"
                    };
                    bad(format!("field {} is not {want}: {:?}", k + 2, f[k + 1]))
                })?;
        }
        step_ok(num[0]).map_err(|why| bad(format!("step {} s: {why}", num[0])))?;
        rows.push((f[0].trim().to_string(), num[0], num[1], num[2]));
    }
    if rows.is_empty() {
        return Err(anyhow!("--peers {}: no rows", path.display()).into());
    }
    Ok(rows)
}

/// Every engine's points: soft_skin's `runs` (resolution, step, cost, peak) and the peer's
/// `rows`, each error the peak's distance to `exact`.
pub fn points(
    runs: &[(&'static str, f64, f64, f64)],
    rows: &[(String, f64, f64, f64)],
    exact: f64,
) -> Vec<Point> {
    let soft = runs.iter().map(|&(res, dt, cost, peak)| Point {
        method: Box::leak(format!("soft_skin {res}").into_boxed_str()),
        dt,
        cost,
        error: if peak.is_finite() {
            (peak - exact).abs().max(1e-300)
        } else {
            f64::INFINITY
        },
    });
    let peer = rows.iter().map(|(name, dt, cost, peak)| Point {
        method: Box::leak(name.clone().into_boxed_str()),
        dt: *dt,
        cost: *cost,
        error: (peak - exact).abs().max(1e-300),
    });
    soft.chain(peer).collect()
}

#[cfg(test)]
mod tests {
    use super::kelvin_voigt_peak;

    /// Undamped, the peak is the static force plus the amplitude's: `m g + √((m g)² + k m v0²)`.
    #[test]
    fn the_undamped_peak_is_the_energy_balance() {
        let (k, m, v0): (f64, f64, f64) = (3e4, 2.0, 0.8);
        let w = m * 9.81;
        let exact = w + (w * w + k * m * v0 * v0).sqrt();
        let p = kelvin_voigt_peak(k, 0.0, m, v0);
        assert!((p - exact).abs() < 1e-6 * exact, "{p} {exact}");
    }
}
