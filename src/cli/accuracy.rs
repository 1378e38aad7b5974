//! `soft_skin bench accuracy`: our trajectories against reference trajectories computed by an
//! independent library (Pinocchio), for each integrator and step size.
//!
//! A case file is JSON shaped like `../shared/refs/cases.json`: one entry per case, its
//! reference CSV `<case>.csv` beside the file. The initial state is given either by name
//! (`q0`, `v0`, `tau`: objects NAME → value) or in Pinocchio's layout (`q0_pinocchio`,
//! `v0_pinocchio`, `tau` lists with `joints_urdf_order` giving each joint's `idx_q`/`idx_v`).

use super::compare::compare_tables;
use super::csv::Table;
use super::simulate::{csv_header, load_model};
use super::CliError;
use crate::dynamics::spatial::Vec3;
use crate::dynamics::{Inputs, Integrator, State};
use crate::model::Model;
use crate::sim::{self, RunConfig};
use anyhow::{bail, Context, Result};
use clap::Args;
use serde_json::Value;
use std::path::{Path, PathBuf};

#[derive(Args, Debug)]
pub struct AccuracyArgs {
    /// Case files (repeatable), e.g. ../shared/refs/cases.json tests/data/talos_freefall.json.
    #[arg(long = "cases", value_name = "FILE", required = true)]
    pub cases: Vec<PathBuf>,
    /// Step sizes to try, s.
    #[arg(long, value_delimiter = ',', default_value = "1e-4,1e-3")]
    pub dt: Vec<f64>,
    /// Also report the error up to this time (the refs are sensitive to the initial state:
    /// errors grow 1e3–1e4× by 1 s), s.
    #[arg(long, default_value_t = 0.25)]
    pub early: f64,
}

/// One case: a model, its initial state and inputs, and the reference trajectory.
pub struct Case {
    pub name: String,
    pub model: Model,
    pub state: State,
    pub inputs: Inputs,
    pub duration: f64,
    pub output_every: f64,
    pub reference: Table,
}

fn num(v: &Value, what: &str) -> Result<f64> {
    v.as_f64().with_context(|| format!("{what}: not a number"))
}

/// Set `target[name] = value` for each entry of a JSON object, by name.
fn by_name(
    obj: &Value,
    names: &[String],
    target: &mut nalgebra::DVector<f64>,
    what: &str,
) -> Result<()> {
    let Some(map) = obj.as_object() else {
        bail!("{what}: expected an object NAME → value");
    };
    for (k, v) in map {
        let i = names
            .iter()
            .position(|n| n == k)
            .with_context(|| format!("{what}: unknown name '{k}'"))?;
        target[i] = num(v, what)?;
    }
    Ok(())
}

/// Read every case of a case file.
pub fn read_cases(path: &Path) -> Result<Vec<Case>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let root: Value =
        serde_json::from_str(&text).with_context(|| format!("{}: not JSON", path.display()))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let Some(entries) = root.as_object() else {
        bail!("{}: expected an object of cases", path.display());
    };
    let mut out = Vec::new();
    for (name, c) in entries {
        let ctx = format!("{}: case '{name}'", path.display());
        let urdf = dir.join(
            c["urdf"]
                .as_str()
                .with_context(|| format!("{ctx}: no 'urdf'"))?,
        );
        let floating = c["floating_base"].as_bool().unwrap_or(false);
        let mut model = load_model(&urdf, !floating, floating, &[], false).map_err(|e| e.error)?;
        model.joint_damping = false;
        if let Some(g) = c["gravity"].as_array() {
            model.gravity = Vec3::new(num(&g[0], &ctx)?, num(&g[1], &ctx)?, num(&g[2], &ctx)?);
        }
        let mut state = State::new(&model);
        let mut inputs = Inputs::new(&model);
        let (qn, vn) = (model.q_names(), model.v_names());
        if c["q0"].is_object() {
            by_name(&c["q0"], &qn, &mut state.q, &ctx)?;
            if c["v0"].is_object() {
                by_name(&c["v0"], &vn, &mut state.v, &ctx)?;
            }
            if c["tau"].is_object() {
                by_name(&c["tau"], &vn, &mut inputs.tau, &ctx)?;
            }
        } else {
            let joints = c["joints_urdf_order"]
                .as_array()
                .with_context(|| format!("{ctx}: no 'q0' and no 'joints_urdf_order'"))?;
            for j in joints {
                let jn = j["name"]
                    .as_str()
                    .with_context(|| format!("{ctx}: joint without name"))?;
                let iq = j["idx_q"]
                    .as_u64()
                    .with_context(|| format!("{ctx}: {jn}: idx_q"))?
                    as usize;
                let iv = j["idx_v"]
                    .as_u64()
                    .with_context(|| format!("{ctx}: {jn}: idx_v"))?
                    as usize;
                let q_i = qn
                    .iter()
                    .position(|n| n == jn)
                    .with_context(|| format!("{ctx}: unknown joint {jn}"))?;
                let v_i = vn.iter().position(|n| n == jn).unwrap();
                // Pinocchio stores a continuous joint as (cos, sin): nq = 2.
                state.q[q_i] = if j["nq"].as_u64() == Some(2) {
                    let (cos, sin) = (
                        num(&c["q0_pinocchio"][iq], &ctx)?,
                        num(&c["q0_pinocchio"][iq + 1], &ctx)?,
                    );
                    sin.atan2(cos)
                } else {
                    num(&c["q0_pinocchio"][iq], &ctx)?
                };
                state.v[v_i] = num(&c["v0_pinocchio"][iv], &ctx)?;
                inputs.tau[v_i] = c["tau"]
                    .get(iv)
                    .map(|x| num(x, &ctx))
                    .transpose()?
                    .unwrap_or(0.0);
            }
        }
        let reference = Table::read(&dir.join(format!("{name}.csv")))?;
        out.push(Case {
            name: name.clone(),
            model,
            state,
            inputs,
            duration: c["T"].as_f64().unwrap_or(1.0),
            output_every: c["output_every_s"].as_f64().unwrap_or(1e-3),
            reference,
        });
    }
    Ok(out)
}

/// Simulate a case and return its trajectory as a table (same columns as `simulate`'s CSV).
pub fn simulate_case(case: &Case, integrator: Integrator, dt: f64) -> Result<Table> {
    let every = (case.output_every / dt).round().max(1.0) as u64;
    let cfg = RunConfig {
        integrator,
        dt,
        steps: (case.duration / dt).round() as u64,
        output_every: every,
        gravity_compensation: false,
        // Pinocchio's references ignore limits.
        joint_limits: false,
        adaptive: None,
    };
    let mut state = case.state.clone();
    let mut rows = Vec::new();
    sim::run(&case.model, &mut state, &case.inputs, &cfg, |s, e| {
        let mut r = Vec::with_capacity(1 + s.q.len() + s.v.len() + 3);
        r.push(s.t);
        r.extend(s.q.iter());
        r.extend(s.v.iter());
        r.extend([e.kinetic, e.potential, e.mechanical()]);
        rows.push(r);
        Ok(())
    })?;
    Ok(Table {
        columns: csv_header(&case.model),
        rows,
    })
}

pub fn run(a: AccuracyArgs) -> Result<(), CliError> {
    for &dt in &a.dt {
        if !(dt > 0.0) || !dt.is_finite() {
            return Err(anyhow::anyhow!("--dt: {dt} is not a positive step size").into());
        }
    }
    for file in &a.cases {
        for case in read_cases(file)? {
            for integrator in [Integrator::Rk4, Integrator::SemiImplicitEuler] {
                for &dt in &a.dt {
                    let t0 = std::time::Instant::now();
                    let table = match simulate_case(&case, integrator, dt) {
                        Ok(t) => t,
                        Err(e) => {
                            println!(
                                "case={} integrator={} dt={dt:e} failed: {e}",
                                case.name,
                                integrator.name()
                            );
                            continue;
                        }
                    };
                    let wall = t0.elapsed().as_secs_f64();
                    let all = compare_tables(&table, &case.reference, None)?;
                    let early = compare_tables(&table, &case.reference, Some(a.early))?;
                    println!(
                        "case={} integrator={} dt={dt:e} q_err={:.2e} v_err={:.2e} \
                         q_err_{}s={:.2e} v_err_{}s={:.2e} energy_err={:.2e} wall_s={wall:.3}",
                        case.name,
                        integrator.name(),
                        all.q_max,
                        all.v_max,
                        a.early,
                        early.q_max,
                        a.early,
                        early.v_max,
                        all.energy_max
                    );
                }
            }
        }
    }
    Ok(())
}
