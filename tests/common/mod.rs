//! Helpers shared by the integration tests: paths, running the binary.
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::{Command, Output};

pub fn repo(p: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// `../shared/…`, the project's shared folder beside the checkout.
pub fn shared(p: &str) -> PathBuf {
    repo("../shared").join(p)
}

pub fn soft_skin(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_soft_skin"))
        .args(args)
        .output()
        .expect("runs the soft_skin binary")
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// `NAME=VAL,…` with full precision, for --q0/--v0/--torque.
pub fn assignments(pairs: &[(String, f64)]) -> String {
    pairs
        .iter()
        .map(|(n, v)| format!("{n}={v:?}"))
        .collect::<Vec<_>>()
        .join(",")
}
