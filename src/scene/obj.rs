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
    let parse = |b: &[u8]| tobj::load_obj_buf(&mut &b[..], &opts, |_| Err(tobj::LoadError::OpenFileFailed));
    let (models, _) = parse(bytes).map_err(|e| MeshError::Load {
        path: name.clone(),
        message: match error_line(bytes, e, |b| parse(b).err()) {
            Some((line, text)) => format!("line {line}: {e}: `{text}`"),
            None => e.to_string(),
        },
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

/// The line at which `error` (tobj's, which names none) first happens, and its text
/// (80 characters at most): the shortest prefix of whole lines that `parse` refuses with
/// the same error, found by bisection, so that the line is the one tobj's own rules
/// refuse. None if no prefix gives that error.
fn error_line(
    bytes: &[u8],
    error: tobj::LoadError,
    parse: impl Fn(&[u8]) -> Option<tobj::LoadError>,
) -> Option<(usize, String)> {
    let ends: Vec<usize> = bytes
        .iter()
        .enumerate()
        .filter(|(_, b)| **b == b'\n')
        .map(|(i, _)| i + 1)
        .chain((bytes.last() != Some(&b'\n')).then_some(bytes.len()))
        .collect();
    let fails = |lines: usize| parse(&bytes[..ends[lines - 1]]) == Some(error);
    let (mut lo, mut hi) = (1, ends.len());
    if hi == 0 || !fails(hi) {
        return None;
    }
    // the first line count that fails: lines lo..hi hold it
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if fails(mid) {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    let start = if lo == 1 { 0 } else { ends[lo - 2] };
    let text = String::from_utf8_lossy(&bytes[start..ends[lo - 1]]);
    let text = text.trim();
    let cut: String = text.chars().take(80).collect();
    Some((
        lo,
        if cut.len() < text.len() {
            format!("{cut}…")
        } else {
            cut
        },
    ))
}

#[cfg(test)]
mod tests {
    #[test]
    fn triangles_are_counted_as_a_fan_would_make_them() {
        let obj = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\n  f 1/1 2/2 3/3 4/4\nfo 1 2 3\nf\t1 2 3 # c\n";
        assert_eq!(super::count_triangles(obj), 1 + 2 + 1);
    }

    /// tobj's errors name no line: the message gives the line it refused, and its text.
    #[test]
    fn load_errors_name_their_line() {
        let good = "# a square\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";
        for (bad, line, text) in [
            ("v 1 oops 0\n", 6, "`v 1 oops 0`"),
            ("vn 0 1\n", 6, "`vn 0 1`"),
            ("vt x 0\n", 6, "`vt x 0`"),
            ("f 1 2 x\n", 6, "`f 1 2 x`"),
        ] {
            let obj = format!("{good}{bad}f 1 2 3\n");
            let e = super::load_obj_bytes("m.obj", obj.as_bytes()).unwrap_err().to_string();
            assert!(e.contains(&format!("line {line}:")) && e.contains(text), "{bad:?}: {e}");
        }
        // the last line, without its newline
        let e = super::load_obj_bytes("m.obj", format!("{good}f 1 2 3\nv 1 2").as_bytes())
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 7:") && e.contains("`v 1 2`"), "{e}");
    }
}
