//! `soft_skin compare`: how far a trajectory CSV is from a reference CSV.

use super::csv::Table;
use super::CliError;
use anyhow::{bail, Result};
use clap::Args;
use std::path::{Path, PathBuf};

#[derive(Args, Debug)]
pub struct CompareArgs {
    /// The trajectory to check (as written by `simulate`).
    pub run: PathBuf,
    /// The reference trajectory, same columns (e.g. ../shared/refs/panda_gravity.csv).
    pub reference: PathBuf,
    /// Only rows with t ≤ this, s.
    #[arg(long, value_name = "S")]
    pub until: Option<f64>,
}

/// Largest absolute differences over rows matched by time.
#[derive(Clone, Debug, PartialEq)]
pub struct Comparison {
    pub rows: usize,
    /// max |Δ| over `q_` columns, and the (column, t) where it occurs.
    pub q_max: f64,
    pub q_at: (String, f64),
    pub v_max: f64,
    pub v_at: (String, f64),
    /// max |Δ mechanical_energy| (J), if both have the column.
    pub energy_max: f64,
}

pub fn compare_csv(run: &Path, reference: &Path, until: Option<f64>) -> Result<Comparison> {
    let a = Table::read(run)?;
    let b = Table::read(reference)?;
    compare_tables(&a, &b, until).map_err(|e| anyhow::anyhow!("{}: {e}", run.display()))
}

/// As [`compare_csv`], on tables in memory: every `q_`, `v_` and `mechanical_energy` column of
/// the reference `b` must be in `a`.
pub fn compare_tables(a: &Table, b: &Table, until: Option<f64>) -> Result<Comparison> {
    let (Some(ta), Some(tb)) = (a.column("t"), b.column("t")) else {
        bail!("both files need a 't' column");
    };
    let mut pairs = Vec::new();
    for col in &b.columns {
        if col.starts_with("q_") || col.starts_with("v_") || col == "mechanical_energy" {
            match a.column(col) {
                Some(ia) => pairs.push((col.clone(), ia, b.column(col).unwrap())),
                None => bail!("no column '{col}' (the reference has it)"),
            }
        }
    }
    let mut c = Comparison {
        rows: 0,
        q_max: 0.0,
        q_at: (String::new(), 0.0),
        v_max: 0.0,
        v_at: (String::new(), 0.0),
        energy_max: 0.0,
    };
    let mut j = 0;
    for rb in &b.rows {
        let t = rb[tb];
        if until.is_some_and(|u| t > u + 1e-12) {
            break;
        }
        while j < a.rows.len() && a.rows[j][ta] < t - 1e-9 {
            j += 1;
        }
        if j >= a.rows.len() || (a.rows[j][ta] - t).abs() > 1e-9 {
            continue;
        }
        let ra = &a.rows[j];
        c.rows += 1;
        for (name, ia, ib) in &pairs {
            let d = (ra[*ia] - rb[*ib]).abs();
            let d = if d.is_nan() { f64::INFINITY } else { d };
            if name.starts_with("q_") && d > c.q_max {
                c.q_max = d;
                c.q_at = (name.clone(), t);
            } else if name.starts_with("v_") && d > c.v_max {
                c.v_max = d;
                c.v_at = (name.clone(), t);
            } else if name == "mechanical_energy" && d > c.energy_max {
                c.energy_max = d;
            }
        }
    }
    if c.rows == 0 {
        bail!("no rows of the two files share a time stamp");
    }
    Ok(c)
}

pub fn run(a: CompareArgs) -> Result<(), CliError> {
    let c = compare_csv(&a.run, &a.reference, a.until)?;
    println!(
        "rows={} q_max_err={:.3e} (at {} t={}) v_max_err={:.3e} (at {} t={}) energy_max_err={:.3e}",
        c.rows, c.q_max, c.q_at.0, c.q_at.1, c.v_max, c.v_at.0, c.v_at.1, c.energy_max
    );
    Ok(())
}
