//! The node's parameters: `--ros-args -p name:=value` at start, and `ros2 param set` while it
//! runs (checked by the parameter services, applied by the physics loop between steps).

use super::pacing::Rates;
use crate::ros::session::Session;
use ros2_client::ParameterValue;
use std::time::Instant;

/// The node's parameters (`-p name:=value`), with their defaults.
#[derive(Clone, Debug)]
pub struct Params {
    pub rate_hz: f64,
    pub publish_rate_hz: f64,
    pub skin_rate_hz: f64,
    pub realtime_factor: f64,
    pub command_timeout_s: f64,
    pub use_sim_time: bool,
    pub record_path: String,
    /// Given with `-p gravity:=[x, y, z]`; else the scene's.
    pub gravity: Option<[f64; 3]>,
    pub node_name: String,
    pub namespace: String,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            rate_hz: 1000.0,
            publish_rate_hz: 100.0,
            skin_rate_hz: 10.0,
            realtime_factor: 1.0,
            command_timeout_s: 0.5,
            use_sim_time: false,
            record_path: String::new(),
            gravity: None,
            node_name: "soft_skin".into(),
            namespace: "/".into(),
        }
    }
}

/// Parses `--ros-args` (`-p name:=value`, `-r __node:=x`, `-r __ns:=/y`, `--param`,
/// `--remap`); unknown parameters and malformed arguments are errors naming them.
pub fn parse_ros_args(args: &[String]) -> Result<Params, super::NodeError> {
    parse_args(args).map_err(super::NodeError::Setup)
}

fn parse_args(args: &[String]) -> Result<Params, String> {
    let mut p = Params::default();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--ros-args" | "--" => {}
            "-p" | "--param" | "-r" | "--remap" => {
                let kv = it
                    .next()
                    .ok_or_else(|| format!("--ros-args: {a} needs NAME:=VALUE"))?;
                let (k, v) = kv
                    .split_once(":=")
                    .ok_or_else(|| format!("--ros-args: '{kv}' is not NAME:=VALUE"))?;
                let num = |v: &str| -> Result<f64, String> {
                    v.parse::<f64>()
                        .ok()
                        .filter(|x| x.is_finite())
                        .ok_or_else(|| format!("parameter {k}: '{v}' is not a number"))
                };
                let positive = |x: f64| {
                    if x > 0.0 {
                        Ok(x)
                    } else {
                        Err(format!("parameter {k}: must be > 0, got {x}"))
                    }
                };
                match (a.as_str(), k) {
                    ("-r" | "--remap", "__node") => p.node_name = v.to_string(),
                    ("-r" | "--remap", "__ns") => p.namespace = v.to_string(),
                    ("-r" | "--remap", _) => {
                        return Err(format!(
                            "--ros-args: remapping '{k}' is not supported (only __node, __ns)"
                        ))
                    }
                    (_, "rate_hz") => p.rate_hz = positive(num(v)?)?,
                    (_, "publish_rate_hz") => p.publish_rate_hz = positive(num(v)?)?,
                    (_, "skin_rate_hz") => p.skin_rate_hz = positive(num(v)?)?,
                    (_, "realtime_factor") => {
                        let x = num(v)?;
                        if x < 0.0 {
                            return Err(format!("parameter {k}: must be ≥ 0, got {x}"));
                        }
                        p.realtime_factor = x;
                    }
                    (_, "command_timeout_s") => p.command_timeout_s = positive(num(v)?)?,
                    (_, "use_sim_time") => {
                        p.use_sim_time = match v {
                            "true" | "True" => true,
                            "false" | "False" => false,
                            _ => return Err(format!("parameter {k}: '{v}' is not true/false")),
                        }
                    }
                    (_, "record_path") => p.record_path = v.to_string(),
                    (_, "gravity") => {
                        let xs: Vec<f64> = v
                            .trim()
                            .strip_prefix('[')
                            .and_then(|v| v.strip_suffix(']'))
                            .ok_or_else(|| format!("parameter {k}: '{v}' is not [x, y, z]"))?
                            .split(',')
                            .map(|x| num(x.trim()))
                            .collect::<Result<_, _>>()?;
                        let g: [f64; 3] = xs.try_into().map_err(|xs: Vec<f64>| {
                            format!("parameter {k}: needs 3 values [x, y, z], got {}", xs.len())
                        })?;
                        p.gravity = Some(g);
                    }
                    _ => {
                        return Err(format!(
                            "unknown parameter '{k}' (known: {})",
                            PARAMETERS.join(", ")
                        ))
                    }
                }
            }
            other => return Err(format!("--ros-args: unexpected '{other}'")),
        }
    }
    Ok(p)
}

/// The node's parameters, as `ros2 param list` shows them (plus the built-in use_sim_time).
pub const PARAMETERS: [&str; 8] = [
    "rate_hz",
    "publish_rate_hz",
    "skin_rate_hz",
    "realtime_factor",
    "command_timeout_s",
    "gravity",
    "record_path",
    "use_sim_time",
];

/// Whether `ros2 param set` may give `name` this value (the type is checked by ros2-client:
/// a parameter keeps its declared type, so `rate_hz` takes 500.0, not 500).
pub(super) fn check_parameter(
    name: &str,
    value: &ParameterValue,
    record_path: &str,
) -> Result<(), String> {
    match (name, value) {
        ("record_path", ParameterValue::String(p)) if p == record_path => Ok(()),
        (
            "rate_hz" | "publish_rate_hz" | "skin_rate_hz" | "command_timeout_s",
            ParameterValue::Double(x),
        ) => {
            if x.is_finite() && *x > 0.0 {
                Ok(())
            } else {
                Err(format!("{name} must be a finite number > 0, got {x}"))
            }
        }
        ("realtime_factor", ParameterValue::Double(x)) => {
            if x.is_finite() && *x >= 0.0 {
                Ok(())
            } else {
                Err(format!(
                    "realtime_factor must be ≥ 0 (0: as fast as possible), got {x}"
                ))
            }
        }
        ("gravity", ParameterValue::DoubleArray(g)) => {
            if g.len() == 3 && g.iter().all(|x| x.is_finite()) {
                Ok(())
            } else {
                Err(format!(
                    "gravity must be 3 finite numbers [x, y, z] in m/s², got {g:?}"
                ))
            }
        }
        ("record_path", _) => {
            Err("record_path is read at start only (give it with -p record_path:=FILE)".into())
        }
        _ => Err(format!("parameter {name} cannot take {value:?}")),
    }
}

/// A parameter change from the parameter services, applied by the physics loop between steps.
pub(super) fn apply_parameter(
    name: &str,
    value: &ParameterValue,
    session: &mut Session,
    rates: &mut Rates,
) {
    let (world, cmds) = (&mut session.world, &mut session.commands);
    match (name, value) {
        ("rate_hz", ParameterValue::Double(x)) => world.set_dt(1.0 / x),
        ("publish_rate_hz", ParameterValue::Double(x)) => {
            rates.publish_every = 1.0 / x;
            rates.next_pub = (world.t / rates.publish_every).ceil() as u64;
        }
        ("skin_rate_hz", ParameterValue::Double(x)) => {
            rates.skin_every = 1.0 / x;
            rates.next_skin = (world.t / rates.skin_every).ceil() as u64;
        }
        ("realtime_factor", ParameterValue::Double(x)) => {
            // Paced from here on: no catching up on (or waiting out) the time before.
            rates.realtime_factor = *x;
            rates.pace_from = (Instant::now(), world.t);
        }
        ("command_timeout_s", ParameterValue::Double(x)) => cmds.timeout = *x,
        ("gravity", ParameterValue::DoubleArray(g)) if g.len() == 3 => {
            world.set_gravity(crate::dynamics::spatial::Vec3::new(g[0], g[1], g[2]))
        }
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::parse_ros_args;

    fn args(s: &str) -> Vec<String> {
        s.split_whitespace().map(String::from).collect()
    }

    #[test]
    fn ros_args() {
        let p = parse_ros_args(&args(
            "--ros-args -p rate_hz:=500 -p realtime_factor:=0 -r __node:=sim -r __ns:=/robot",
        ))
        .unwrap();
        assert_eq!(p.rate_hz, 500.0);
        assert_eq!(p.realtime_factor, 0.0);
        assert_eq!(p.node_name, "sim");
        assert_eq!(p.namespace, "/robot");
        let g = parse_ros_args(&args("-p gravity:=[0.5,0,-1.62]")).unwrap();
        assert_eq!(g.gravity, Some([0.5, 0.0, -1.62]));
        for bad in [
            "-p gravity:=[0,0]",
            "-p gravity:=-9.81",
            "-p gravity:=[0,0,x]",
            "-p rate_hz:=-1",
            "-p rate_hz:=fast",
            "-p colour:=red",
            "-p rate_hz",
            "-p rate_hz=5",
            "-r /a:=/b",
            "stray",
            "-p use_sim_time:=maybe",
        ] {
            assert!(parse_ros_args(&args(bad)).is_err(), "{bad}");
        }
    }
}
