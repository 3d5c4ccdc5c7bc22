//! Where a URDF's mesh files are: `package://NAME/rest` resolved against package folders, plain
//! and `file://` paths against the URDF's folder. The viewer draws STL, OBJ, glTF/GLB (and DAE
//! where it can) from the file's bytes, logged once with the static scene.

use std::path::{Path, PathBuf};

/// The folders a recording looks in for mesh files.
#[derive(Clone, Debug, Default)]
pub struct MeshSearch {
    /// The URDF's folder: relative paths resolve from it, and `package://NAME/…` is also tried
    /// in it and in each of its ancestors (as `ANCESTOR/NAME/…`, and as `ANCESTOR/…` when the
    /// ancestor is the package `NAME` itself).
    pub urdf_dir: Option<PathBuf>,
    /// Package folders (`--package-path DIR`, then the entries of `ROS_PACKAGE_PATH`): each is a
    /// folder holding packages, or a package itself.
    pub package_paths: Vec<PathBuf>,
}

impl MeshSearch {
    /// The search of a URDF in `urdf_dir` with the given package folders, followed by those of
    /// the `ROS_PACKAGE_PATH` environment variable.
    pub fn new(urdf_dir: Option<PathBuf>, mut package_paths: Vec<PathBuf>) -> MeshSearch {
        if let Some(ros) = std::env::var_os("ROS_PACKAGE_PATH") {
            package_paths.extend(std::env::split_paths(&ros));
        }
        MeshSearch {
            urdf_dir,
            package_paths,
        }
    }

    /// The file a URDF mesh `filename` names, if it exists.
    pub fn resolve(&self, filename: &str) -> Option<PathBuf> {
        let exists = |p: PathBuf| p.is_file().then_some(p);
        if let Some(rest) = filename.strip_prefix("package://") {
            let (package, inner) = rest.split_once('/')?;
            let mut roots: Vec<&Path> = self.package_paths.iter().map(PathBuf::as_path).collect();
            if let Some(dir) = &self.urdf_dir {
                roots.extend(dir.ancestors());
            }
            return roots.into_iter().find_map(|root| {
                let named = root.file_name().is_some_and(|n| n == package);
                exists(root.join(package).join(inner))
                    .or_else(|| named.then(|| exists(root.join(inner))).flatten())
            });
        }
        let path = Path::new(filename.strip_prefix("file://").unwrap_or(filename));
        if path.is_absolute() {
            return exists(path.to_path_buf());
        }
        self.urdf_dir.as_ref().and_then(|d| exists(d.join(path)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn package_relative_and_absolute_paths_resolve() {
        let root = std::env::temp_dir().join(format!("wbc-meshes-{}", std::process::id()));
        let pkg = root.join("share").join("my_robot");
        std::fs::create_dir_all(pkg.join("meshes")).unwrap();
        std::fs::create_dir_all(pkg.join("urdf")).unwrap();
        let mesh = pkg.join("meshes").join("foot.stl");
        std::fs::write(&mesh, b"solid x\nendsolid x\n").unwrap();
        // Beside the URDF: the URDF's ancestors include the package folder itself.
        let beside = MeshSearch {
            urdf_dir: Some(pkg.join("urdf")),
            package_paths: vec![],
        };
        assert_eq!(
            beside.resolve("package://my_robot/meshes/foot.stl"),
            Some(mesh.clone())
        );
        assert_eq!(
            beside.resolve("../meshes/foot.stl"),
            Some(pkg.join("urdf/../meshes/foot.stl"))
        );
        // A package folder given explicitly.
        let explicit = MeshSearch {
            urdf_dir: None,
            package_paths: vec![root.join("share")],
        };
        assert_eq!(
            explicit.resolve("package://my_robot/meshes/foot.stl"),
            Some(mesh.clone())
        );
        assert_eq!(
            explicit.resolve(&format!("file://{}", mesh.display())),
            Some(mesh)
        );
        assert_eq!(explicit.resolve("package://my_robot/meshes/nope.stl"), None);
        assert_eq!(explicit.resolve("package://other/meshes/foot.stl"), None);
    }
}
