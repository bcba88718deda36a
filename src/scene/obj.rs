//! OBJ files through tobj: faces in file order, polygons fan-triangulated, (position,
//! uv, normal) triples unified into GPU vertices.

use super::mesh::{Mesh, MeshError};
use glam::{Vec2, Vec3, Vec4};
use std::path::Path;

/// Formats that are not OBJ, with what rastertoy says of them.
const OTHER_FORMATS: &[&str] = &["ply", "stl", "fbx", "dae", "3ds", "usd", "usdz", "blend"];

pub(super) fn load_obj(path: &Path) -> Result<Mesh, MeshError> {
    let name = path.display().to_string();
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    if OTHER_FORMATS.contains(&ext.as_str()) {
        return Err(MeshError::Load {
            path: name,
            message: format!(
                "rastertoy reads Wavefront OBJ (.obj) and glTF 2.0 (.gltf, .glb) files and its built-in \
                 meshes, not .{ext}: export or convert it (Blender and MeshLab both can)"
            ),
        });
    }
    // through the guarded reader: a regular file, capped; the operating system's
    // reason when it cannot be read (tobj's error says only "open file failed")
    let bytes = crate::input::read_capped(path, "mesh", crate::input::MAX_MESH_BYTES).map_err(|e| MeshError::Load {
        path: name.clone(),
        message: e.to_string(),
    })?;
    load_obj_bytes(&name, &bytes)
}

/// An OBJ file's mesh from its bytes (`name` for messages).
pub fn load_obj_bytes(name: &str, bytes: &[u8]) -> Result<Mesh, MeshError> {
    let name = name.to_string();
    let opts = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
    };
    // materials are not used: none is read
    let (models, _) =
        tobj::load_obj_buf(&mut &bytes[..], &opts, |_| Err(tobj::LoadError::OpenFileFailed)).map_err(|e| {
            MeshError::Load {
                path: name.clone(),
                message: e.to_string(),
            }
        })?;
    // Unify (position, uv, normal) triples into GPU vertices, in file order.
    let mut mesh = Mesh::default();
    let mut position_of: Vec<u32> = Vec::new();
    let mut map = std::collections::HashMap::new();
    let mut base_p = 0u32;
    let has_uv = models
        .iter()
        .all(|m| !m.mesh.texcoord_indices.is_empty() || m.mesh.indices.is_empty());
    let has_n = models
        .iter()
        .all(|m| !m.mesh.normal_indices.is_empty() || m.mesh.indices.is_empty());
    let mut all_positions = Vec::new();
    for m in &models {
        let tm = &m.mesh;
        let count = tm.positions.len() / 3;
        for face in 0..tm.indices.len() / 3 {
            let mut tri = [0u32; 3];
            for k in 0..3 {
                let j = face * 3 + k;
                let p = tm.indices[j];
                if p as usize >= count {
                    return Err(MeshError::BadIndex {
                        path: name,
                        face,
                        index: p,
                        count,
                    });
                }
                let t = if has_uv {
                    tm.texcoord_indices.get(j).copied()
                } else {
                    None
                };
                let n = if has_n { tm.normal_indices.get(j).copied() } else { None };
                let key = (
                    base_p + p,
                    t.map(|t| (m.name.clone(), t)),
                    n.map(|n| (m.name.clone(), n)),
                );
                let next = mesh.positions.len() as u32;
                let v = *map.entry(key).or_insert_with(|| {
                    let pi = p as usize;
                    mesh.positions.push(Vec3::new(
                        tm.positions[3 * pi],
                        tm.positions[3 * pi + 1],
                        tm.positions[3 * pi + 2],
                    ));
                    let uv = t
                        .and_then(|t| tm.texcoords.get(2 * t as usize..2 * t as usize + 2))
                        // OBJ's v runs up from the bottom of the image; rastertoy's
                        // uv (0, 0) is the image's first row, its top
                        .map_or(Vec2::ZERO, |s| Vec2::new(s[0], 1.0 - s[1]));
                    mesh.uvs.push(uv);
                    let nn = n
                        .and_then(|n| tm.normals.get(3 * n as usize..3 * n as usize + 3))
                        .map_or(Vec3::ZERO, |s| Vec3::new(s[0], s[1], s[2]));
                    mesh.normals.push(nn);
                    let col = tm
                        .vertex_color
                        .get(3 * pi..3 * pi + 3)
                        .map_or(Vec4::ONE, |s| Vec4::new(s[0], s[1], s[2], 1.0));
                    mesh.colors.push(col);
                    position_of.push(base_p + p);
                    next
                });
                tri[k] = v;
            }
            mesh.indices.push(tri);
        }
        for i in 0..count {
            all_positions.push(i);
        }
        base_p += count as u32;
    }
    if mesh.indices.is_empty() {
        return Err(MeshError::Empty { path: name });
    }
    mesh.has_uv = has_uv;
    if has_n && mesh.normals.iter().all(|n| n.length_squared() > 0.0) {
        mesh.normals = mesh.normals.iter().map(|n| n.normalize()).collect();
        mesh.normals_from_file = true;
    } else {
        mesh.average_face_normals(&position_of);
    }
    Ok(mesh)
}

/// The triangles the faces of an OBJ file make (a polygon of n corners is n − 2), counted
/// without loading anything else: a reload too large for the device is refused before
/// its mesh is built.
pub fn count_triangles(bytes: &[u8]) -> u64 {
    bytes
        .split(|&b| b == b'\n')
        .filter_map(|line| {
            let line = line.trim_ascii_start();
            let rest = line.strip_prefix(b"f")?;
            rest.first().is_some_and(|b| b.is_ascii_whitespace()).then_some(rest)
        })
        .map(|rest| {
            // a comment ends the line
            let rest = rest.split(|&b| b == b'#').next().unwrap_or_default();
            let corners = rest
                .split(|b| b.is_ascii_whitespace())
                .filter(|t| !t.is_empty())
                .count() as u64;
            corners.saturating_sub(2)
        })
        .sum()
}

#[cfg(test)]
mod tests {
    #[test]
    fn triangles_are_counted_as_a_fan_would_make_them() {
        let obj = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\n  f 1/1 2/2 3/3 4/4\nfo 1 2 3\nf\t1 2 3 # c\n";
        assert_eq!(super::count_triangles(obj), 1 + 2 + 1);
    }
}
