//! A URDF's mesh files: where they are (`package://NAME/rest` resolved against package folders,
//! plain and `file://` paths against the URDF's folder) and, for STL and OBJ, their vertices.
//! The viewer draws STL, OBJ, glTF/GLB (and DAE where it can) from the file's bytes; `wbc init`
//! reads a mesh-only foot's vertices to find its sole.

use nalgebra::Vector3;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Why a mesh's vertices could not be read.
#[derive(Debug, Error)]
pub enum MeshError {
    /// A URDF mesh filename that no search folder holds.
    #[error("mesh {filename} not found (give --package-path)")]
    NotFound {
        /// The filename as the URDF states it.
        filename: String,
    },
    /// The file is missing or is not a valid mesh of its format.
    #[error("cannot read mesh {path}: {reason}")]
    Read {
        /// The mesh file.
        path: String,
        /// What went wrong.
        reason: String,
    },
    /// A format whose vertices are not read here (DAE, glTF): only STL and OBJ are.
    #[error("mesh {path}: the vertices of `.{extension}` files are not read (STL and OBJ are)")]
    Format {
        /// The mesh file.
        path: String,
        /// Its extension.
        extension: String,
    },
}

/// The vertices of an STL (binary or ASCII, `stl_io`) or Wavefront OBJ (`tobj`, every object
/// of the file) mesh, in the file's coordinates and units.
pub fn mesh_vertices(path: &Path) -> Result<Vec<Vector3<f64>>, MeshError> {
    let read = |reason: String| MeshError::Read {
        path: path.display().to_string(),
        reason,
    };
    let extension = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    match extension.as_str() {
        "stl" => {
            let mut file = std::fs::File::open(path).map_err(|e| read(e.to_string()))?;
            let mesh = stl_io::read_stl(&mut file).map_err(|e| read(e.to_string()))?;
            Ok(mesh
                .vertices
                .iter()
                .map(|v| Vector3::new(v.0[0] as f64, v.0[1] as f64, v.0[2] as f64))
                .collect())
        }
        "obj" => {
            let (models, _materials) = tobj::load_obj(path, &tobj::LoadOptions::default())
                .map_err(|e| read(e.to_string()))?;
            Ok(models
                .iter()
                .flat_map(|m| m.mesh.positions.chunks_exact(3))
                .map(|p| Vector3::new(p[0] as f64, p[1] as f64, p[2] as f64))
                .collect())
        }
        _ => Err(MeshError::Format {
            path: path.display().to_string(),
            extension,
        }),
    }
}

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

    #[test]
    fn stl_and_obj_vertices_are_read_and_other_formats_refused() {
        let dir = std::env::temp_dir().join(format!("wbc-mesh-vertices-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let stl = dir.join("tri.stl");
        std::fs::write(
            &stl,
            "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n\
             vertex 0 2 -3\nendloop\nendfacet\nendsolid t\n",
        )
        .unwrap();
        let obj = dir.join("tri.obj");
        std::fs::write(&obj, "v 0 0 0\nv 1 0 0\nv 0 2 -3\nf 1 2 3\n").unwrap();
        for path in [&stl, &obj] {
            let v = mesh_vertices(path).unwrap();
            assert_eq!(v.len(), 3, "{}", path.display());
            assert!(v.contains(&Vector3::new(0.0, 2.0, -3.0)));
        }
        let dae = dir.join("foot.dae");
        std::fs::write(&dae, "<COLLADA/>").unwrap();
        assert!(matches!(
            mesh_vertices(&dae),
            Err(MeshError::Format { extension, .. }) if extension == "dae"
        ));
        assert!(matches!(
            mesh_vertices(&dir.join("missing.stl")),
            Err(MeshError::Read { .. })
        ));
        std::fs::write(dir.join("junk.obj"), "f 7 8 9\n").unwrap();
        assert!(mesh_vertices(&dir.join("junk.obj")).is_err());
    }
}
