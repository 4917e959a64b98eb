//! Reads a fish's body surface from a mesh file (`[fish] mesh`): STL, binary or ASCII (`.stl`), or
//! Wavefront OBJ (`.obj`, every object's faces, polygons split into triangles), into the triangle
//! surface [`swimmer::mesh_body::MeshBody`] checks and bends. Vertices at identical positions are
//! merged (an STL file repeats them per triangle; an OBJ file's objects list their own).

use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::error::{CaseError, Result};
use swimmer::mesh_body::{MeshBody, TriangleMesh};

/// The bodies built from mesh files so far, by file, length (m) and segments: the cases of one sweep
/// share one body instead of reading and checking the same file once per entry.
#[derive(Default)]
pub struct MeshBodies {
    built: Vec<((PathBuf, u64, usize), Arc<MeshBody>)>,
}

impl MeshBodies {
    /// The body of the mesh in `path` at length `length` (m) with `segments` midline segments,
    /// built on first use.
    pub fn body(&mut self, path: &Path, length: f64, segments: usize) -> Result<Arc<MeshBody>> {
        let key = (path.to_path_buf(), length.to_bits(), segments);
        if let Some((_, body)) = self.built.iter().find(|(k, _)| *k == key) {
            return Ok(Arc::clone(body));
        }
        let body = Arc::new(MeshBody::new(&read_mesh(path)?, length, segments)?);
        self.built.push((key, Arc::clone(&body)));
        Ok(body)
    }
}

/// SHA-256 (hex) of the mesh file at `path`, or a text naming why it cannot be read: what a case's
/// or a sweep's hash holds of its mesh, so that moving the file (with its case) keeps the hash.
pub fn file_sha256(path: &Path) -> String {
    match std::fs::read(path) {
        Ok(bytes) => Sha256::digest(&bytes)
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect(),
        Err(e) => format!("unreadable {}: {e}", path.display()),
    }
}

/// The mesh in `path`, by its extension (`.stl` or `.obj`, any case); errors name `fish.mesh`.
pub fn read_mesh(path: &Path) -> Result<TriangleMesh> {
    let field = "fish.mesh";
    let fail = |what: String| CaseError::invalid(field, format!("{}: {what}", path.display()));
    let extension = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let file = std::fs::File::open(path).map_err(|e| fail(format!("cannot open: {e}")))?;
    let mut reader = std::io::BufReader::new(file);
    match extension.as_deref() {
        Some("stl") => {
            let mesh = stl_io::read_stl(&mut reader)
                .map_err(|e| fail(format!("not a readable STL file: {e}")))?;
            Ok(TriangleMesh {
                vertices: mesh.vertices.iter().map(|v| v.0.map(f64::from)).collect(),
                triangles: mesh.faces.iter().map(|f| f.vertices).collect(),
            })
        }
        Some("obj") => {
            let options = tobj::LoadOptions {
                single_index: false,
                triangulate: true,
                ignore_points: true,
                ignore_lines: true,
            };
            let (models, _) = tobj::load_obj_buf(&mut reader, &options, |_| {
                Err(tobj::LoadError::OpenFileFailed)
            })
            .map_err(|e| fail(format!("not a readable OBJ file: {e}")))?;
            let mut mesh = TriangleMesh::default();
            let mut index = std::collections::HashMap::new();
            for m in &models {
                let own: Vec<usize> = m
                    .mesh
                    .positions
                    .chunks_exact(3)
                    .map(|p| {
                        // + 0.0 makes −0 the same vertex as 0.
                        let v = [p[0], p[1], p[2]].map(|x| f64::from(x) + 0.0);
                        *index.entry(v.map(f64::to_bits)).or_insert_with(|| {
                            mesh.vertices.push(v);
                            mesh.vertices.len() - 1
                        })
                    })
                    .collect();
                for t in m.mesh.indices.chunks_exact(3) {
                    let corner = |k: usize| own.get(t[k] as usize).copied();
                    match (corner(0), corner(1), corner(2)) {
                        (Some(a), Some(b), Some(c)) => mesh.triangles.push([a, b, c]),
                        _ => {
                            return Err(fail(
                                "a face names a vertex the file does not have".into(),
                            ));
                        }
                    }
                }
            }
            Ok(mesh)
        }
        _ => Err(fail(
            "expected a .stl (binary or ASCII) or .obj file".to_string(),
        )),
    }
}

/// Writes `mesh` (metres) to `path` as a binary STL file, each facet with its outward normal.
pub fn write_stl(path: &Path, mesh: &TriangleMesh) -> Result<()> {
    let fail = |e: std::io::Error| {
        CaseError::invalid("--out", format!("{}: cannot write: {e}", path.display()))
    };
    let facets: Vec<stl_io::Triangle> = mesh
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| mesh.vertices[i]);
            let (u, v) = (
                [0, 1, 2].map(|d| b[d] - a[d]),
                [0, 1, 2].map(|d| c[d] - a[d]),
            );
            let n = [
                u[1] * v[2] - u[2] * v[1],
                u[2] * v[0] - u[0] * v[2],
                u[0] * v[1] - u[1] * v[0],
            ];
            let m = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2])
                .sqrt()
                .max(f64::MIN_POSITIVE);
            stl_io::Triangle {
                normal: stl_io::Normal::new(n.map(|x| (x / m) as f32)),
                vertices: [a, b, c].map(|p| stl_io::Vertex::new(p.map(|x| x as f32))),
            }
        })
        .collect();
    let mut file = std::fs::File::create(path).map_err(fail)?;
    stl_io::write_stl(&mut file, facets.iter()).map_err(fail)
}

#[cfg(test)]
mod tests {
    use super::*;
    use swimmer::section::StraightBody;

    fn fish() -> TriangleMesh {
        TriangleMesh::of_sections(&StraightBody::carangiform(0.02), 60, 24)
    }

    fn scratch(name: &str) -> std::path::PathBuf {
        let dir =
            std::env::temp_dir().join(format!("burstcoast-mesh-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn the_same_surface_in_stl_and_obj_reads_to_the_same_body() {
        let dir = scratch("formats");
        let mesh = fish();
        let stl = dir.join("fish.STL");
        write_stl(&stl, &mesh).unwrap();
        // The OBJ in two objects, with the file's single-precision vertices, faces 1-based.
        let mut obj = String::from("# test fish\no front\n");
        for v in &mesh.vertices {
            let v = v.map(|x| f64::from(x as f32));
            obj += &format!("v {} {} {}\n", v[0], v[1], v[2]);
        }
        let half = mesh.triangles.len() / 2;
        for (k, t) in mesh.triangles.iter().enumerate() {
            if k == half {
                obj += "o back\n";
            }
            obj += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
        }
        std::fs::write(dir.join("fish.obj"), obj).unwrap();
        let (a, b) = (
            read_mesh(&stl).unwrap(),
            read_mesh(&dir.join("fish.obj")).unwrap(),
        );
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!(a.triangles.len(), mesh.triangles.len());
        assert_eq!(
            (a.vertices.len(), b.vertices.len()),
            (mesh.vertices.len(), mesh.vertices.len())
        );
        let (ba, bb) = (
            MeshBody::new(&a, 0.02, 32).unwrap(),
            MeshBody::new(&b, 0.02, 32).unwrap(),
        );
        assert!((ba.volume() - bb.volume()).abs() <= 1e-15 * ba.volume());
        for p in [
            [0.01, 0.0005, 0.0003],
            [0.019, 0.0, 0.0],
            [0.003, -0.0004, 0.0],
        ] {
            assert!((ba.distance(p[0], p[1], p[2]) - bb.distance(p[0], p[1], p[2])).abs() < 1e-15);
        }
    }

    #[test]
    fn unreadable_or_unknown_mesh_files_are_refused_naming_the_field() {
        let dir = scratch("bad");
        std::fs::write(dir.join("fish.stl"), "solid nothing here\nendsolid\n").unwrap();
        std::fs::write(dir.join("fish.ply"), "ply\n").unwrap();
        let cases = [
            (dir.join("fish.ply"), "expected a .stl"),
            (dir.join("missing.obj"), "cannot open"),
        ];
        for (path, says) in cases {
            let e = read_mesh(&path).unwrap_err().to_string();
            assert!(e.starts_with("fish.mesh:") && e.contains(says), "{e}");
        }
        // An empty surface reads, and the body refuses it by name.
        let empty = read_mesh(&dir.join("fish.stl"));
        std::fs::remove_dir_all(&dir).unwrap();
        if let Ok(m) = empty {
            let e = MeshBody::new(&m, 0.02, 16).unwrap_err().to_string();
            assert!(e.starts_with("fish.mesh:"), "{e}");
        }
    }

    #[test]
    fn one_file_at_one_length_and_segments_is_built_once() {
        let dir = scratch("shared");
        let path = dir.join("fish.stl");
        write_stl(&path, &fish()).unwrap();
        let mut bodies = MeshBodies::default();
        let first = bodies.body(&path, 0.02, 16).unwrap();
        let again = bodies.body(&path, 0.02, 16).unwrap();
        let longer = bodies.body(&path, 0.03, 16).unwrap();
        let finer = bodies.body(&path, 0.02, 32).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        assert!(Arc::ptr_eq(&first, &again));
        assert!(!Arc::ptr_eq(&first, &longer) && !Arc::ptr_eq(&first, &finer));
        assert_eq!((longer.length(), finer.sections().len()), (0.03, 33));
    }
}
