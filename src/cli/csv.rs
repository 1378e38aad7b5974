//! Reading and writing the trajectory CSV format (`t, q_…, v_…, energies`).

use anyhow::{bail, Context, Result};
use std::path::Path;

/// Shortest text that reads back to the same f64 (ryu), so CSVs round-trip exactly.
pub fn fmt_f64(x: f64, buf: &mut ryu::Buffer) -> &str {
    if x == 0.0 {
        // ryu writes "0.0"; "0" keeps files short and is what Pinocchio's refs use.
        return if x.is_sign_negative() { "-0" } else { "0" };
    }
    buf.format(x)
}

/// A whole CSV table of numbers with a header.
#[derive(Clone, Debug)]
pub struct Table {
    pub columns: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Table {
    pub fn read(path: &Path) -> Result<Table> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        let mut lines = text.lines();
        let header = lines
            .next()
            .with_context(|| format!("{}: empty file", path.display()))?;
        let columns: Vec<String> = header.split(',').map(|s| s.trim().to_string()).collect();
        let mut rows = Vec::new();
        for (i, line) in lines.enumerate() {
            if line.trim().is_empty() {
                continue;
            }
            let row: Result<Vec<f64>, _> =
                line.split(',').map(|s| s.trim().parse::<f64>()).collect();
            let row = row.map_err(|e| anyhow::anyhow!("{}:{}: {e}", path.display(), i + 2))?;
            if row.len() != columns.len() {
                bail!(
                    "{}:{}: {} values for {} columns",
                    path.display(),
                    i + 2,
                    row.len(),
                    columns.len()
                );
            }
            rows.push(row);
        }
        Ok(Table { columns, rows })
    }

    pub fn column(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }
}
