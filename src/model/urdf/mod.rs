//! URDF → [`Model`]: parse (urdf-rs), validate what urdf-rs lets through, merge fixed joints.
//!
//! urdf-rs accepts silently a missing `<inertial>`, a joint naming a missing link, a revolute
//! joint without `<limit>` and NaN numbers, so the document is also read with roxmltree to
//! check those and to name the line of each element in error messages.

mod build;
mod validate;

use super::{Model, PackagePaths};
use build::Builder;
use std::path::Path;
use validate::prevalidate;

/// How the root of the tree is attached to the world.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BaseMode {
    /// Fixed, unless the URDF itself has a `floating` joint from a massless root (`world`).
    #[default]
    Auto,
    /// Fixed to the world; a URDF `floating` joint is then locked, with a warning.
    Fixed,
    /// The root floats with 6 DOF (a joint named `root_joint` when the URDF has none).
    Floating,
}

#[derive(Clone, Debug, Default)]
pub struct LoadOptions {
    pub base: BaseMode,
    pub package_paths: PackagePaths,
    /// Refuse what is otherwise repaired with a warning: an inertia tensor that is not
    /// positive semi-definite, a massless link on a movable joint.
    pub strict: bool,
}

/// A loaded model and what the user should be told about it.
#[derive(Clone, Debug)]
pub struct Loaded {
    pub model: Model,
    pub warnings: Vec<String>,
}

/// Errors name the file, the element (with its line) and what is wrong.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    #[error("{file}: cannot read the URDF: {source}")]
    Io {
        file: String,
        source: std::io::Error,
    },
    #[error("{file}:{line}:{col}: malformed XML: {msg}")]
    Xml {
        file: String,
        line: u32,
        col: u32,
        msg: String,
    },
    #[error("{file}{at}: {what}: {msg}")]
    Invalid {
        file: String,
        at: String,
        what: String,
        msg: String,
    },
}

pub fn load_urdf(path: &Path, opts: &LoadOptions) -> Result<Loaded, ModelError> {
    let text = std::fs::read_to_string(path).map_err(|e| ModelError::Io {
        file: path.display().to_string(),
        source: e,
    })?;
    load_urdf_str(&text, path, opts)
}

/// Load from a string; `path` names the file in messages and anchors relative mesh paths.
pub fn load_urdf_str(text: &str, path: &Path, opts: &LoadOptions) -> Result<Loaded, ModelError> {
    let file = path.display().to_string();
    let doc = roxmltree::Document::parse(text).map_err(|e| {
        let p = e.pos();
        ModelError::Xml {
            file: file.clone(),
            line: p.row,
            col: p.col,
            msg: e.to_string(),
        }
    })?;
    let lines = prevalidate(&doc, &file)?;
    let robot = urdf_rs::read_from_string(&validate::urdf_only(&doc, text)).map_err(|e| {
        ModelError::Invalid {
            file: file.clone(),
            at: String::new(),
            what: "robot".into(),
            msg: format!("urdf-rs could not read it: {e}"),
        }
    })?;
    Builder {
        file,
        dir: path.parent().map(Path::to_path_buf).unwrap_or_default(),
        lines,
        robot: &robot,
        opts,
        warnings: Vec::new(),
        inertias: Vec::new(),
    }
    .build()
}
