//! `soft_skin stability`'s joint-damping panel: where the skeleton's integrators fail on stiff
//! joint damping. A pendulum and a three-link chain (1 kg, 0.1 kg, 0.01 kg: a finger's spread of
//! inertias) start horizontal at rest under gravity; over a grid of damping/inertia ratio
//! `b / I` (each joint's damping over its own link's inertia about it) × step size, each
//! integrator's run is classed as bounded, energy grew (kinetic + potential rose above the start
//! by more than `--tolerance` × `m g l`: a damped chain only loses energy) or diverged.
//!
//! Methods: `rk4` and `euler` (semi-implicit) as shipped, damping taken implicitly in ABA's
//! articulated inertia; `rk4-explicit` and `euler-explicit`, damping as a plain torque. The
//! explicit damper's critical step (`2.785 I / b` for RK4, `2 I / b` for Euler) is drawn over
//! the explicit panels.

use super::plot::{self, HeatMap};
use super::stability::{parse_values, Outcome, StabilityArgs};
use super::CliError;
use crate::dynamics::kinematics::{energy, forward_kinematics};
use crate::dynamics::{Inputs, Integrator, Scratch, State, Stepper};
use crate::model::{load_urdf_str, LoadOptions, Model};
use anyhow::anyhow;
use std::path::Path;

/// A skeleton integrator and how it takes joint damping.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointMethod {
    pub integrator: Integrator,
    pub implicit: bool,
}

impl JointMethod {
    pub fn parse(s: &str) -> Result<JointMethod, CliError> {
        let s = s.trim();
        let (name, implicit) = match s.strip_suffix("-explicit") {
            Some(n) => (n, false),
            None => (s, true),
        };
        let integrator = name
            .parse::<Integrator>()
            .map_err(|e| anyhow!("--joint-method: '{s}': {e}, optionally followed by -explicit"))?;
        Ok(JointMethod {
            integrator,
            implicit,
        })
    }

    pub fn name(&self) -> String {
        format!(
            "{}{}",
            self.integrator.name(),
            if self.implicit { "" } else { "-explicit" }
        )
    }

    /// The step above which an explicit damper of ratio `b / I` blows up (none: implicit).
    fn critical_step(&self, ratio: f64) -> Option<f64> {
        if self.implicit {
            return None;
        }
        // |amplification| = 1 at h r = 2.785 (RK4's real-axis bound) and 2 (Euler).
        Some(
            match self.integrator {
                Integrator::Rk4 => 2.785,
                Integrator::SemiImplicitEuler => 2.0,
            } / ratio,
        )
    }
}

/// One of the panel's skeletons: links (mass kg, CoG distance m) on revolute joints about y.
#[derive(Clone, Copy, Debug)]
pub struct Chain {
    pub name: &'static str,
    pub links: &'static [(f64, f64)],
}

pub const CHAINS: [Chain; 2] = [
    Chain {
        name: "pendulum",
        links: &[(1.0, 0.5)],
    },
    Chain {
        name: "3-link chain",
        links: &[(1.0, 0.3), (0.1, 0.2), (0.01, 0.1)],
    },
];

/// Each link's own inertia about its joint, kg·m² (a point mass plus a small sphere's).
fn own_inertia(mass: f64, l: f64) -> (f64, f64) {
    let icm = 0.4 * mass * (0.1 * l).powi(2);
    (icm, mass * l * l + icm)
}

/// The chain as a URDF, each joint damped at `ratio` × its link's own inertia; `m g l` of the
/// whole (the energy scale).
fn chain_model(chain: &Chain, ratio: f64) -> Result<(Model, f64), CliError> {
    let mut urdf = String::from(r#"<robot name="chain"><link name="l0"/>"#);
    let mut parent_z = 0.0;
    let mut scale = 0.0;
    for (i, &(m, l)) in chain.links.iter().enumerate() {
        let (icm, i_axis) = own_inertia(m, l);
        urdf.push_str(&format!(
            r#"<joint name="j{k}" type="revolute"><parent link="l{i}"/><child link="l{k}"/>
              <origin xyz="0 0 {z}"/><axis xyz="0 1 0"/>
              <limit lower="-1000" upper="1000" effort="1e9" velocity="1e9"/>
              <dynamics damping="{b:e}"/></joint>
            <link name="l{k}"><inertial><origin xyz="0 0 {c}"/><mass value="{m}"/>
              <inertia ixx="{icm:e}" ixy="0" ixz="0" iyy="{icm:e}" iyz="0" izz="{icm:e}"/>
            </inertial></link>"#,
            k = i + 1,
            z = parent_z,
            b = ratio * i_axis,
            c = -l,
        ));
        parent_z = -2.0 * l;
        scale += m * 9.81 * l;
    }
    urdf.push_str("</robot>");
    let model = load_urdf_str(&urdf, Path::new("chain.urdf"), &LoadOptions::default())
        .map_err(|e| anyhow!("the stability chain: {e}"))?
        .model;
    Ok((model, scale))
}

/// One cell of the joint panel.
#[derive(Clone, Debug)]
pub struct JointCell {
    pub method: JointMethod,
    pub chain: &'static str,
    pub ratio: f64,
    pub dt: f64,
    pub outcome: Outcome,
    /// Largest rise of the energy above its start, over `m g l`.
    pub growth: f64,
    pub steps: u64,
    pub critical_dt: Option<f64>,
    pub cpu_s: f64,
}

/// Simulated time per run, s (and at least this many steps).
const DURATION: f64 = 0.2;
const MIN_STEPS: f64 = 200.0;

pub fn run_cell(
    method: JointMethod,
    chain: &Chain,
    ratio: f64,
    dt: f64,
    tolerance: f64,
) -> Result<JointCell, CliError> {
    let (model, scale) = chain_model(chain, ratio)?;
    let mut stepper = Stepper::new(&model, method.integrator);
    stepper.implicit_damping = method.implicit;
    let mut state = State::new(&model);
    // Horizontal: the first joint a quarter turn, the others straight.
    state.q[0] = std::f64::consts::FRAC_PI_2;
    let inputs = Inputs::new(&model);
    let mut scratch = Scratch::new(&model);
    let mut measure = |s: &State| {
        forward_kinematics(&model, &s.q, &s.v, &mut scratch);
        {
            let e = energy(&model, &scratch);
            e.kinetic + e.potential
        }
    };
    let e0 = measure(&state);
    let steps = (DURATION / dt).max(MIN_STEPS).ceil() as u64;
    let (mut outcome, mut growth, mut taken) = (Outcome::Bounded, 0.0f64, 0);
    let t0 = super::thread_cpu_s();
    for _ in 0..steps {
        stepper.step(&model, &mut state, &inputs, dt);
        taken += 1;
        let e = measure(&state);
        if !e.is_finite() || state.v.iter().any(|v| !v.is_finite()) {
            outcome = Outcome::Diverged;
            break;
        }
        growth = growth.max((e - e0) / scale);
        if growth > tolerance {
            outcome = Outcome::EnergyGrew;
            break;
        }
    }
    Ok(JointCell {
        method,
        chain: chain.name,
        ratio,
        dt,
        outcome,
        growth,
        steps: taken,
        critical_dt: method.critical_step(ratio),
        cpu_s: super::thread_cpu_s() - t0,
    })
}

fn csv(cells: &[JointCell]) -> String {
    let mut s = String::from(
        "method,skeleton,damping_over_inertia_per_s,dt_s,outcome,energy_growth,steps,\
         critical_dt_s,cpu_s\n",
    );
    for c in cells {
        s.push_str(&format!(
            "{},{},{:e},{:e},{},{:e},{},{},{:e}\n",
            c.method.name(),
            c.chain,
            c.ratio,
            c.dt,
            c.outcome.name(),
            c.growth,
            c.steps,
            c.critical_dt.map_or(String::new(), |d| format!("{d:e}")),
            c.cpu_s
        ));
    }
    s
}

/// The panel's axes and methods, checked.
pub fn check_args(a: &StabilityArgs) -> Result<(Vec<f64>, Vec<JointMethod>), CliError> {
    let ratios = parse_values("joint-damping", &a.joint_damping)?;
    if a.joint_method.is_empty() {
        return Err(anyhow!("--joint-method: none given").into());
    }
    let methods = a
        .joint_method
        .iter()
        .map(|m| JointMethod::parse(m))
        .collect::<Result<Vec<_>, _>>()?;
    Ok((ratios, methods))
}

/// Runs the panel over `ratios` × `dts` (from [`check_args`]) and writes
/// `stability_joints.{csv,svg,png}` into `a.out`.
pub fn run(
    a: &StabilityArgs,
    ratios: &[f64],
    methods: &[JointMethod],
    dts: &[f64],
) -> Result<(), CliError> {
    let total = methods.len() * CHAINS.len() * ratios.len() * dts.len();
    let bar = indicatif::ProgressBar::new(total as u64);
    let mut cells = Vec::with_capacity(total);
    for &m in methods {
        for chain in &CHAINS {
            for &r in ratios {
                for &dt in dts {
                    cells.push(run_cell(m, chain, r, dt, a.tolerance)?);
                    bar.inc(1);
                }
            }
        }
    }
    bar.finish_and_clear();

    let index = |o: Outcome| match o {
        Outcome::Bounded => 0u8,
        Outcome::EnergyGrew | Outcome::Tunnelled => 1,
        Outcome::Diverged => 2,
    };
    let map = HeatMap {
        title: "Damped joints from horizontal at rest: bounded or blown up".into(),
        x_label: "joint damping / inertia, 1/s".into(),
        y_label: "step, s".into(),
        xs: ratios.to_vec(),
        ys: dts.to_vec(),
        rows: methods.iter().map(|m| m.name()).collect(),
        cols: CHAINS.iter().map(|c| c.name.to_string()).collect(),
        cells: cells.iter().map(|c| index(c.outcome)).collect(),
        legend: vec![
            ("bounded".into(), (44, 160, 44)),
            ("energy grew".into(), (255, 127, 14)),
            ("diverged (NaN)".into(), (214, 39, 40)),
        ],
        curve_label: "explicit damper's critical step".into(),
        curves: methods
            .iter()
            .map(|m| {
                let pts: Vec<(f64, f64)> = ratios
                    .iter()
                    .filter_map(|&r| m.critical_step(r).map(|d| (r, d)))
                    .collect();
                (!pts.is_empty()).then_some(pts)
            })
            .collect(),
    };
    let files = vec![
        ("stability_joints.csv".to_string(), csv(&cells)),
        (
            "stability_joints.svg".to_string(),
            plot::svg(&map).map_err(|e| anyhow!(e))?,
        ),
    ];
    let drawn = vec![("stability_joints.png".to_string(), plot::png(&map, &a.out)?)];
    plot::write_all(&a.out, &files, drawn)?;

    println!(
        "{} joint runs: damping/inertia {:e}…{:e} 1/s × step {:e}…{:e} s × {} skeletons",
        cells.len(),
        ratios[0],
        ratios[ratios.len() - 1],
        dts[0],
        dts[dts.len() - 1],
        CHAINS.len()
    );
    println!(
        "  {:<30} {:>8} {:>12} {:>10}",
        "method", "bounded", "energy grew", "diverged"
    );
    for m in methods {
        let mine: Vec<&JointCell> = cells.iter().filter(|c| c.method == *m).collect();
        let count = |o: Outcome| mine.iter().filter(|c| c.outcome == o).count();
        println!(
            "  {:<30} {:>8} {:>12} {:>10}",
            m.name(),
            count(Outcome::Bounded),
            count(Outcome::EnergyGrew),
            count(Outcome::Diverged)
        );
    }
    println!(
        "wrote {} (stability_joints.csv, stability_joints.svg, stability_joints.png)",
        a.out.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn implicit_damping_is_bounded_where_the_explicit_damper_blows_up() {
        let rk4 = JointMethod::parse("rk4").unwrap();
        let explicit = JointMethod::parse("rk4-explicit").unwrap();
        assert!(rk4.implicit && !explicit.implicit);
        assert_eq!(explicit.name(), "rk4-explicit");
        assert!(JointMethod::parse("leapfrog-explicit").is_err());
        for chain in &CHAINS {
            // h b / I = 1e7: far beyond any explicit bound.
            let c = run_cell(rk4, chain, 1e9, 1e-2, 0.01).unwrap();
            assert_eq!(c.outcome, Outcome::Bounded, "{}: {c:?}", chain.name);
            let c = run_cell(explicit, chain, 1e9, 1e-2, 0.01).unwrap();
            assert_ne!(c.outcome, Outcome::Bounded, "{}: {c:?}", chain.name);
            // Just inside the explicit bound, the explicit damper holds too.
            let c = run_cell(explicit, chain, 1e2, 1e-2, 0.01).unwrap();
            assert_eq!(c.outcome, Outcome::Bounded, "{}: {c:?}", chain.name);
        }
    }
}
