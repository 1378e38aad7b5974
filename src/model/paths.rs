//! Resolving mesh URIs (`package://`, `file://`, relative paths) without a ROS installation.

use std::path::{Path, PathBuf};

/// Directories searched for `package://NAME/rest`, in order: each `--package-path DIR`, then
/// each entry of `ROS_PACKAGE_PATH`. `NAME/rest` is looked for as `DIR/NAME/rest`, and as
/// `DIR/rest` when DIR itself is the package (its last component is NAME).
#[derive(Clone, Debug, Default)]
pub struct PackagePaths {
    pub dirs: Vec<PathBuf>,
}

impl PackagePaths {
    /// `explicit` first, then `ROS_PACKAGE_PATH` (colon separated), as ROS tools do.
    pub fn new(explicit: &[PathBuf]) -> Self {
        let mut dirs: Vec<PathBuf> = explicit.to_vec();
        if let Some(env) = std::env::var_os("ROS_PACKAGE_PATH") {
            dirs.extend(std::env::split_paths(&env).filter(|p| !p.as_os_str().is_empty()));
        }
        Self { dirs }
    }

    /// Resolve a mesh URI as written in a URDF at `urdf_dir`. `None`: no such file.
    pub fn resolve(&self, uri: &str, urdf_dir: &Path) -> Option<PathBuf> {
        if let Some(rest) = uri.strip_prefix("package://") {
            let (pkg, tail) = rest.split_once('/').unwrap_or((rest, ""));
            for d in &self.dirs {
                let c = d.join(pkg).join(tail);
                if c.is_file() {
                    return Some(c);
                }
                if d.file_name().is_some_and(|n| n == pkg) {
                    let c = d.join(tail);
                    if c.is_file() {
                        return Some(c);
                    }
                }
            }
            None
        } else if let Some(rest) = uri.strip_prefix("file://") {
            let p = PathBuf::from(rest);
            p.is_file().then_some(p)
        } else {
            let p = Path::new(uri);
            let c = if p.is_absolute() {
                p.to_path_buf()
            } else {
                urdf_dir.join(p)
            };
            c.is_file().then_some(c)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn package_uri_resolves_under_dir_and_as_the_package_itself() {
        let tmp = std::env::temp_dir().join(format!("soft_skin_paths_{}", std::process::id()));
        let pkg = tmp.join("my_robot");
        std::fs::create_dir_all(pkg.join("meshes")).unwrap();
        std::fs::write(pkg.join("meshes/a.stl"), b"solid").unwrap();
        let by_parent = PackagePaths {
            dirs: vec![tmp.clone()],
        };
        let by_self = PackagePaths {
            dirs: vec![pkg.clone()],
        };
        let uri = "package://my_robot/meshes/a.stl";
        assert_eq!(
            by_parent.resolve(uri, Path::new("/")),
            Some(pkg.join("meshes/a.stl"))
        );
        assert_eq!(
            by_self.resolve(uri, Path::new("/")),
            Some(pkg.join("meshes/a.stl"))
        );
        assert_eq!(
            by_parent.resolve("package://other/a.stl", Path::new("/")),
            None
        );
        assert_eq!(
            by_parent.resolve("meshes/a.stl", &pkg),
            Some(pkg.join("meshes/a.stl"))
        );
        std::fs::remove_dir_all(&tmp).ok();
    }
}
