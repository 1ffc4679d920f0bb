//! Resolving mesh URIs (`package://pkg/…`, `file://…`, relative paths) without ROS.
//!
//! urdf-rs's helper shells out to `rospack` and panics without ROS, so climb resolves URIs
//! itself: a `package://NAME/rest` is looked for as `DIR/NAME/rest` and, when `DIR` is itself
//! named `NAME`, as `DIR/rest`, for `DIR` in: the URDF's folder and each of its ancestors,
//! every entry of `ROS_PACKAGE_PATH`, and every `--package-path`.

use std::path::{Path, PathBuf};

/// Where to look for `package://` resources.
#[derive(Clone, Debug, Default)]
pub struct ResourcePaths {
    /// Extra package roots (`--package-path`), searched after the URDF's folder and its
    /// ancestors and after `ROS_PACKAGE_PATH`.
    pub package_paths: Vec<PathBuf>,
    /// Whether to read `ROS_PACKAGE_PATH` (default: yes, set by [`ResourcePaths::new`]).
    pub use_ros_package_path: bool,
}

impl ResourcePaths {
    /// Search the URDF's folder, its ancestors, `ROS_PACKAGE_PATH` and `package_paths`.
    pub fn new(package_paths: Vec<PathBuf>) -> Self {
        ResourcePaths {
            package_paths,
            use_ros_package_path: true,
        }
    }
}

/// Resolves a mesh URI relative to the URDF at `urdf_dir`.
///
/// Returns the file when found, or every path tried (for the error message).
pub fn resolve_resource(
    uri: &str,
    urdf_dir: &Path,
    paths: &ResourcePaths,
) -> Result<PathBuf, Vec<PathBuf>> {
    let mut tried = Vec::new();
    if let Some(rest) = uri.strip_prefix("package://") {
        let (pkg, rel) = rest.split_once('/').unwrap_or((rest, ""));
        // From the URDF's folder made absolute, so that a relative path (`./robot.urdf`, or
        // `robot.urdf` whose folder is "") still walks up through its real ancestors.
        let absolute = if urdf_dir.is_absolute() {
            urdf_dir.to_path_buf()
        } else {
            std::env::current_dir()
                .map(|d| d.join(urdf_dir))
                .unwrap_or_else(|_| urdf_dir.to_path_buf())
        };
        let mut roots: Vec<PathBuf> = absolute.ancestors().map(Path::to_path_buf).collect();
        if paths.use_ros_package_path {
            if let Some(rpp) = std::env::var_os("ROS_PACKAGE_PATH") {
                roots.extend(std::env::split_paths(&rpp));
            }
        }
        roots.extend(paths.package_paths.iter().cloned());
        for root in roots {
            let mut cands = vec![root.join(pkg).join(rel)];
            if root.file_name().map(|n| n == pkg).unwrap_or(false) {
                cands.push(root.join(rel));
            }
            for cand in cands {
                if cand.is_file() {
                    return Ok(cand);
                }
                if !tried.contains(&cand) {
                    tried.push(cand);
                }
            }
        }
        return Err(tried);
    }
    let p = uri.strip_prefix("file://").unwrap_or(uri);
    let cand = if Path::new(p).is_absolute() {
        PathBuf::from(p)
    } else {
        urdf_dir.join(p)
    };
    if cand.is_file() {
        Ok(cand)
    } else {
        tried.push(cand);
        Err(tried)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_package_in_an_ancestor_and_in_the_package_itself() {
        let tmp = std::env::temp_dir().join(format!("climb-paths-{}", std::process::id()));
        let pkg = tmp.join("ws/my_robot_description");
        std::fs::create_dir_all(pkg.join("meshes")).unwrap();
        std::fs::create_dir_all(pkg.join("urdf")).unwrap();
        std::fs::write(pkg.join("meshes/a.stl"), b"solid").unwrap();
        let paths = ResourcePaths {
            package_paths: vec![],
            use_ros_package_path: false,
        };
        let got = resolve_resource(
            "package://my_robot_description/meshes/a.stl",
            &pkg.join("urdf"),
            &paths,
        )
        .unwrap();
        assert_eq!(got, pkg.join("meshes/a.stl"));
        let rel = resolve_resource("../meshes/a.stl", &pkg.join("urdf"), &paths).unwrap();
        assert!(rel.is_file());
        let err = resolve_resource("package://nope/x.stl", &pkg.join("urdf"), &paths).unwrap_err();
        assert!(err.len() >= 4, "{err:?}");
        std::fs::remove_dir_all(&tmp).ok();
    }
}
