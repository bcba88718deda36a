//! A glTF file checked before the `gltf` crate's readers touch it: a .glb's header and
//! chunks, the asset version, every file URI inside the model's folder, the node
//! hierarchy a tree (walked without recursion), and every accessor a triangle mesh reads
//! of a type and a layout that fit its buffer (the crate's readers panic on a stride
//! shorter than an element, or on a component type they do not expect).

use ::gltf::accessor::{DataType, Dimensions};
use std::path::{Path, PathBuf};

/// A .glb's JSON chunk and BIN chunk, or a .gltf's JSON.
#[derive(Debug)]
pub(super) struct Parts<'a> {
    pub json: &'a [u8],
    pub bin: Option<&'a [u8]>,
}

/// Splits `bytes` into the JSON and the binary chunk (a .glb), or takes them as the
/// JSON of a .gltf.
pub(super) fn split(bytes: &[u8]) -> Result<Parts<'_>, String> {
    if !bytes.starts_with(b"glTF") {
        return Ok(Parts { json: bytes, bin: None });
    }
    let word = |at: usize| -> Option<u32> { Some(u32::from_le_bytes(bytes.get(at..at + 4)?.try_into().ok()?)) };
    let (Some(version), Some(length)) = (word(4), word(8)) else {
        return Err("its GLB header is cut short".into());
    };
    if version != 2 {
        return Err(format!(
            "it is GLB version {version}; rastertoy reads glTF 2.0 (GLB version 2)"
        ));
    }
    if length as usize != bytes.len() {
        return Err(format!(
            "its GLB header says {length} bytes and the file has {}: it is cut short or has bytes past its end",
            bytes.len()
        ));
    }
    let mut at = 12usize;
    let mut chunks = Vec::new();
    while at < bytes.len() {
        let (Some(len), Some(kind)) = (word(at), word(at + 4)) else {
            return Err(format!("its GLB chunk at byte {at} is cut short"));
        };
        let start = at + 8;
        let end = start
            .checked_add(len as usize)
            .filter(|&e| e <= bytes.len())
            .ok_or_else(|| format!("its GLB chunk at byte {at} says {len} bytes, past the end of the file"))?;
        chunks.push((kind, &bytes[start..end]));
        at = end;
    }
    const JSON: u32 = 0x4E4F_534A;
    const BIN: u32 = 0x004E_4942;
    match chunks.as_slice() {
        [(JSON, json)] => Ok(Parts { json, bin: None }),
        [(JSON, json), (BIN, bin), ..] => Ok(Parts { json, bin: Some(bin) }),
        _ => Err("its GLB chunks are not a JSON chunk, then an optional BIN chunk".into()),
    }
}

/// What the JSON says beside the document: the asset version must be 2.x; animations
/// are dropped before the crate reads it (rastertoy draws the rest pose, and an animation
/// channel without a `node`, which the spec allows, is one the crate cannot read).
pub(super) fn prepare_json(json: &[u8]) -> Result<(serde_json::Value, Vec<String>), String> {
    let mut value: serde_json::Value =
        serde_json::from_slice(json).map_err(|e| format!("not a readable glTF 2.0 file: its JSON: {e}"))?;
    let object = value
        .as_object_mut()
        .ok_or("not a readable glTF 2.0 file: its JSON is not an object")?;
    let version = object
        .get("asset")
        .and_then(|a| a.get("version"))
        .and_then(|v| v.as_str())
        .ok_or("not a readable glTF 2.0 file: it has no asset.version")?;
    let major = version.split('.').next().unwrap_or_default();
    if major != "2" {
        return Err(format!(
            "its asset version is {version:?}; rastertoy reads glTF 2.0 (2.x)"
        ));
    }
    let mut dropped = Vec::new();
    if object
        .remove("animations")
        .is_some_and(|a| a.as_array().is_some_and(|a| !a.is_empty()))
    {
        dropped.push("animations".to_string());
    }
    Ok((value, dropped))
}

/// The file a relative URI names, inside `base` (the model's folder) or below: a
/// scheme (`file:`, `http:`), an absolute path or a `..` that leaves the folder is
/// refused, its `%XX` escapes decoded first; a symlink that leads outside is refused too.
pub(super) fn local_file(base: &Path, uri: &str, what: &str) -> Result<PathBuf, String> {
    let outside = |why: &str| {
        Err(format!(
            "{what} names a file outside the model's folder ({why}): a glTF file may read only files in its own \
             folder and below"
        ))
    };
    let decoded = percent_decoded(uri);
    // a scheme (`file:`, `http:`) or a drive (`C:`): letters before a colon, no slash
    let scheme = decoded
        .split_once(':')
        .is_some_and(|(s, _)| !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || "+-.".contains(c)));
    if scheme {
        return outside("a URI with a scheme, not a relative path");
    }
    let rel = Path::new(&decoded);
    if rel.is_absolute() || decoded.starts_with(['/', '\\']) || decoded.contains('\0') {
        return outside("an absolute path");
    }
    if rel
        .components()
        .any(|c| matches!(c, std::path::Component::ParentDir | std::path::Component::Prefix(_)))
    {
        return outside("a path through ..");
    }
    let path = base.join(rel);
    // a symlink inside the folder may point anywhere: where it leads must be inside too
    if let (Ok(real), Ok(root)) = (std::fs::canonicalize(&path), std::fs::canonicalize(base)) {
        if !real.starts_with(&root) {
            return outside("a link that leads out of it");
        }
    }
    Ok(path)
}

/// A relative URI's path, its %XX escapes decoded.
pub(super) fn percent_decoded(uri: &str) -> String {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = |b: u8| (b as char).to_digit(16);
        match (
            bytes[i],
            bytes.get(i + 1).copied().and_then(hex),
            bytes.get(i + 2).copied().and_then(hex),
        ) {
            (b'%', Some(h), Some(l)) => {
                out.push((h * 16 + l) as u8);
                i += 3;
            }
            (b, _, _) => {
                out.push(b);
                i += 1;
            }
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// The nodes of `scene` with their world transforms, parents before children, walked
/// without recursion (a hierarchy 20 000 deep is a loop, not a stack overflow). A node
/// reached twice is refused: a cycle, or a node with two parents, neither of which a
/// glTF node tree may have.
pub(super) fn scene_nodes<'a>(
    scene: &::gltf::Scene<'a>,
    node_count: usize,
) -> Result<Vec<(::gltf::Node<'a>, glam::Mat4)>, String> {
    let mut seen = vec![false; node_count];
    let mut out = Vec::new();
    let mut stack: Vec<(::gltf::Node<'a>, glam::Mat4)> = scene.nodes().map(|n| (n, glam::Mat4::IDENTITY)).collect();
    stack.reverse();
    while let Some((node, parent)) = stack.pop() {
        let k = node.index();
        if std::mem::replace(&mut seen[k], true) {
            return Err(format!(
                "node {k} is reached twice from the scene: the node hierarchy has a cycle, or a node with two \
                 parents (a glTF node tree may have neither)"
            ));
        }
        let world = parent * glam::Mat4::from_cols_array_2d(&node.transform().matrix());
        let mut children: Vec<_> = node.children().map(|c| (c, world)).collect();
        children.reverse();
        stack.extend(children);
        out.push((node, world));
    }
    Ok(out)
}

/// The component types and shapes a mesh attribute may have (glTF 2.0 §3.7.2.1).
pub(super) fn allowed(what: &str) -> &'static [(DataType, &'static [Dimensions], bool)] {
    use DataType::*;
    use Dimensions::*;
    match what {
        "POSITION" | "NORMAL" => &[(F32, &[Vec3], false)],
        "TEXCOORD" => &[(F32, &[Vec2], false), (U8, &[Vec2], true), (U16, &[Vec2], true)],
        "COLOR" => &[
            (F32, &[Vec3, Vec4], false),
            (U8, &[Vec3, Vec4], true),
            (U16, &[Vec3, Vec4], true),
        ],
        // indices
        _ => &[(U8, &[Scalar], false), (U16, &[Scalar], false), (U32, &[Scalar], false)],
    }
}

fn type_name(t: DataType) -> &'static str {
    match t {
        DataType::I8 => "BYTE",
        DataType::U8 => "UNSIGNED_BYTE",
        DataType::I16 => "SHORT",
        DataType::U16 => "UNSIGNED_SHORT",
        DataType::U32 => "UNSIGNED_INT",
        DataType::F32 => "FLOAT",
    }
}

/// Checks the accessor `acc` (a mesh's `what`: POSITION, NORMAL, TEXCOORD, COLOR or
/// indices) against what the readers can read: its component type and shape, a
/// buffer view (no sparse accessor), a stride no shorter than an element and a multiple
/// of its component, and every element inside the view and the view inside its buffer
/// (of `buffer_len(index)` bytes).
pub(super) fn check_accessor(
    acc: &::gltf::Accessor,
    what: &str,
    buffer_len: impl Fn(usize) -> usize,
) -> Result<(), String> {
    let name = if what == "indices" {
        "index".to_string()
    } else {
        what.to_string()
    };
    let (t, dims) = (acc.data_type(), acc.dimensions());
    let ok = allowed(what)
        .iter()
        .any(|(ty, shapes, normalized)| *ty == t && shapes.contains(&dims) && (!*normalized || acc.normalized()));
    if !ok {
        let want: Vec<String> = allowed(what)
            .iter()
            .map(|(ty, shapes, normalized)| {
                let shapes: Vec<String> = shapes.iter().map(|s| format!("{s:?}").to_uppercase()).collect();
                format!(
                    "{} {}{}",
                    shapes.join("/"),
                    type_name(*ty),
                    if *normalized { " normalized" } else { "" }
                )
            })
            .collect();
        return Err(format!(
            "its {name} accessor ({}) is {:?} {}{}; glTF allows {}",
            acc.index(),
            dims,
            type_name(t),
            if acc.normalized() { " normalized" } else { "" },
            want.join(", ")
        ));
    }
    if acc.sparse().is_some() {
        return Err("it uses a sparse accessor, which rastertoy does not read".into());
    }
    let Some(view) = acc.view() else {
        return Err(format!("its {name} accessor ({}) has no buffer view", acc.index()));
    };
    let element = acc.size();
    let component = t.size();
    let stride = view.stride().unwrap_or(element);
    if stride < element {
        return Err(format!(
            "its {name} accessor ({}) has a byteStride of {stride} in buffer view {}, shorter than one element \
             ({element} bytes)",
            acc.index(),
            view.index()
        ));
    }
    if stride % component != 0 || acc.offset() % component != 0 {
        return Err(format!(
            "its {name} accessor ({}) is not aligned to its {component}-byte components in buffer view {}",
            acc.index(),
            view.index()
        ));
    }
    let buffer = view.buffer().index();
    let view_end = view.offset().checked_add(view.length());
    if view_end.is_none_or(|e| e > buffer_len(buffer)) {
        return Err(format!(
            "its buffer view {} runs past the end of buffer {buffer}",
            view.index()
        ));
    }
    if acc.count() > 0 {
        let end = (acc.count() - 1)
            .checked_mul(stride)
            .and_then(|b| b.checked_add(acc.offset()))
            .and_then(|b| b.checked_add(element));
        if end.is_none_or(|e| e > view.length()) {
            return Err(format!(
                "its {name} accessor does not fit the buffer it points into ({} elements of {stride} bytes from \
                 byte {} of a {}-byte view)",
                acc.count(),
                acc.offset(),
                view.length()
            ));
        }
    }
    Ok(())
}

/// The vertices and triangles a primitive adds, counted before anything is read.
pub(super) fn primitive_size(prim: &::gltf::Primitive) -> (u64, u64) {
    use ::gltf::mesh::Mode;
    let vertices = prim.get(&::gltf::Semantic::Positions).map_or(0, |a| a.count()) as u64;
    let order = prim.indices().map_or(vertices, |a| a.count() as u64);
    let triangles = match prim.mode() {
        Mode::TriangleStrip | Mode::TriangleFan => order.saturating_sub(2),
        _ => order / 3,
    };
    (vertices, triangles)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uris_stay_in_the_models_folder() {
        let base = Path::new("models");
        assert_eq!(local_file(base, "a%20b/c.bin", "x"), Ok(base.join("a b/c.bin")));
        for bad in [
            "../x.bin",
            "%2E%2E/x.bin",
            "sub/../../x.bin",
            "/etc/passwd",
            "%2Fetc/passwd",
            "file:///etc/passwd",
            "http://example.com/x.bin",
            "C:/x.bin",
        ] {
            let e = local_file(base, bad, "buffer 0").unwrap_err();
            assert!(e.contains("outside the model's folder"), "{bad}: {e}");
        }
    }

    #[test]
    fn glb_headers_are_checked() {
        let mut glb = b"glTF".to_vec();
        glb.extend(2u32.to_le_bytes());
        glb.extend(40u32.to_le_bytes());
        glb.extend(4u32.to_le_bytes());
        glb.extend(0x4E4F_534Au32.to_le_bytes());
        glb.extend(b"{}  ");
        assert!(split(&glb).unwrap_err().contains("says 40 bytes and the file has 24"));
        glb[8..12].copy_from_slice(&24u32.to_le_bytes());
        assert_eq!(split(&glb).unwrap().json, b"{}  ");
        glb[4..8].copy_from_slice(&3u32.to_le_bytes());
        assert!(split(&glb).unwrap_err().contains("GLB version 3"));
    }

    #[test]
    fn versions_other_than_2_are_refused_and_animations_dropped() {
        let e = prepare_json(br#"{"asset":{"version":"3.0"}}"#).unwrap_err();
        assert!(e.contains("\"3.0\""), "{e}");
        let (v, dropped) =
            prepare_json(br#"{"asset":{"version":"2.0"},"animations":[{"channels":[{"sampler":0,"target":{"path":"weights"}}],"samplers":[]}]}"#)
                .unwrap();
        assert!(v.get("animations").is_none());
        assert_eq!(dropped, ["animations"]);
    }
}
