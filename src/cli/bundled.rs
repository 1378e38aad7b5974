//! The models bundled in the binary (`urdf/`), as bodies built in memory: the benchmarks,
//! charts and the demo use them without writing a file.

use crate::flesh::coating::CoatingFile;
use crate::sim::scene::BodySpec;
use std::path::Path;

/// A bundled URDF: the path it is known by (in messages) and its text.
pub type Bundled = (&'static str, &'static str);

pub const BLOCK: Bundled = ("urdf/block.urdf", include_str!("../../urdf/block.urdf"));
pub const SKITTLE: Bundled = ("urdf/skittle.urdf", include_str!("../../urdf/skittle.urdf"));
pub const PANDA: Bundled = ("urdf/panda.urdf", include_str!("../../urdf/panda.urdf"));
pub const PANDA_SRDF: Bundled = ("urdf/panda.srdf", include_str!("../../urdf/panda.srdf"));
pub const PANDA_COATING: Bundled = (
    "urdf/panda.coating.toml",
    include_str!("../../urdf/panda.coating.toml"),
);
pub const PANDA_DEMO: Bundled = (
    "urdf/panda_demo.scene.toml",
    include_str!("../../urdf/panda_demo.scene.toml"),
);

/// A body named `name` of the bundled model `model`, with a scene's defaults.
pub fn body(name: &str, model: Bundled) -> BodySpec {
    BodySpec {
        urdf_text: Some(model.1.into()),
        ..BodySpec::new(name, model.0)
    }
}

/// A bundled coating file.
pub fn coating(c: Bundled) -> Result<CoatingFile, crate::flesh::coating::CoatError> {
    CoatingFile::parse(c.1, Path::new(c.0))
}
