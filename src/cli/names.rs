//! `NAME=VAL,NAME=VAL` arguments (`--q0`, `--v0`, `--torque`), checked against the model.

use anyhow::{bail, Result};

/// Parse `items` (each possibly comma-separated) into `(index, value)` pairs, where the index is
/// the position of NAME in `valid`. Unknown names, repeated names and non-finite values are
/// errors that say which names are valid.
pub fn parse_assignments(
    flag: &str,
    items: &[String],
    valid: &[String],
) -> Result<Vec<(usize, f64)>> {
    let mut out: Vec<(usize, f64)> = Vec::new();
    for item in items {
        for part in item.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            let Some((name, val)) = part.split_once('=') else {
                bail!("{flag}: '{part}' is not NAME=VALUE");
            };
            let name = name.trim();
            let Some(idx) = valid.iter().position(|v| v == name) else {
                bail!(
                    "{flag}: unknown name '{name}'; valid names: {}",
                    valid.join(", ")
                );
            };
            let value: f64 = val
                .trim()
                .parse()
                .map_err(|_| anyhow::anyhow!("{flag}: {name}={val}: '{val}' is not a number"))?;
            if !value.is_finite() {
                bail!("{flag}: {name}={val}: the value must be a finite number");
            }
            if out.iter().any(|(i, _)| *i == idx) {
                bail!("{flag}: '{name}' is given twice");
            }
            out.push((idx, value));
        }
    }
    Ok(out)
}

/// Parse `X,Y,Z`.
pub fn parse_vec3(flag: &str, s: &str) -> Result<[f64; 3]> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        bail!("{flag}: expected X,Y,Z, got '{s}'");
    }
    let mut v = [0.0f64; 3];
    for (k, p) in parts.iter().enumerate() {
        v[k] = p
            .parse()
            .map_err(|_| anyhow::anyhow!("{flag}: '{p}' is not a number"))?;
        if !v[k].is_finite() {
            bail!("{flag}: '{p}' must be finite");
        }
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names() -> Vec<String> {
        vec!["j1".into(), "j2".into()]
    }

    #[test]
    fn parses_lists_and_repeats() {
        let got = parse_assignments("--q0", &["j1=0.5, j2=-1".into()], &names()).unwrap();
        assert_eq!(got, vec![(0, 0.5), (1, -1.0)]);
    }

    #[test]
    fn unknown_name_lists_valid_ones() {
        let e = parse_assignments("--q0", &["j3=1".into()], &names()).unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains("unknown name 'j3'") && msg.contains("j1, j2"),
            "{msg}"
        );
    }

    #[test]
    fn rejects_nan_and_garbage() {
        assert!(parse_assignments("--torque", &["j1=NaN".into()], &names()).is_err());
        assert!(parse_assignments("--torque", &["j1=inf".into()], &names()).is_err());
        assert!(parse_assignments("--torque", &["j1=abc".into()], &names()).is_err());
        assert!(parse_assignments("--torque", &["j1".into()], &names()).is_err());
        assert!(parse_assignments("--torque", &["j1=1,j1=2".into()], &names()).is_err());
    }
}
