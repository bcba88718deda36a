//! glTF 2.0 meshes as a user's files: the built-in cube written as .gltf (JSON with a
//! base64 buffer) and as .glb gives the triangle ids of the same cube as OBJ; node
//! transforms move it; the base-colour texture becomes tex0 (samples.rs); and files from
//! elsewhere that reach outside their folder, lie about their layout or never end are
//! errors that say why, never a panic (hostile.rs).

#[path = "../common/mod.rs"]
mod common;
mod hostile;
mod samples;

use common::*;
use rastertoy::Mesh;
use std::path::{Path, PathBuf};
use std::process::Output;

fn rastertoy(args: &[&str]) -> Output {
    rastertoy_root(args, &[])
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

fn dir() -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("gltf");
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn base64(bytes: &[u8]) -> String {
    const T: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::new();
    for c in bytes.chunks(3) {
        let n = (c[0] as u32) << 16 | (*c.get(1).unwrap_or(&0) as u32) << 8 | *c.get(2).unwrap_or(&0) as u32;
        for k in 0..4 {
            if k <= c.len() {
                s.push(T[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

/// The cube's vertex data and indices as one little-endian buffer, and the glTF JSON
/// that describes it (`uri`: the buffer's URI, or None for a .glb's BIN chunk;
/// `node`: the node's extra JSON, e.g. a translation; `extra`: more top-level JSON).
fn cube_gltf(uri: Option<&str>, node: &str, extra: &str, mode: u32) -> (String, Vec<u8>) {
    let cube = Mesh::load("builtin:cube").unwrap();
    let n = cube.positions.len();
    let mut bin = Vec::new();
    for p in &cube.positions {
        bin.extend(p.to_array().iter().flat_map(|f| f.to_le_bytes()));
    }
    for v in &cube.normals {
        bin.extend(v.to_array().iter().flat_map(|f| f.to_le_bytes()));
    }
    for t in &cube.uvs {
        bin.extend(t.to_array().iter().flat_map(|f| f.to_le_bytes()));
    }
    for i in cube.indices.iter().flatten() {
        bin.extend(i.to_le_bytes());
    }
    let (lo, hi) = cube
        .positions
        .iter()
        .fold(([f32::MAX; 3], [f32::MIN; 3]), |(lo, hi), p| {
            (
                [lo[0].min(p.x), lo[1].min(p.y), lo[2].min(p.z)],
                [hi[0].max(p.x), hi[1].max(p.y), hi[2].max(p.z)],
            )
        });
    let t = cube.indices.len() * 3;
    let buffer = match uri {
        Some(u) => format!(r#"{{"uri":"{u}","byteLength":{}}}"#, bin.len()),
        None => format!(r#"{{"byteLength":{}}}"#, bin.len()),
    };
    let json = format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],
"nodes":[{{"mesh":0{node}}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0,"NORMAL":1,"TEXCOORD_0":2}},"indices":3,"mode":{mode}}}]}}],
"buffers":[{buffer}],
"bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":{p}}},{{"buffer":0,"byteOffset":{p},"byteLength":{p}}},
{{"buffer":0,"byteOffset":{p2},"byteLength":{uvl}}},{{"buffer":0,"byteOffset":{io},"byteLength":{il}}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":{n},"type":"VEC3","min":{lo:?},"max":{hi:?}}},
{{"bufferView":1,"componentType":5126,"count":{n},"type":"VEC3"}},
{{"bufferView":2,"componentType":5126,"count":{n},"type":"VEC2"}},
{{"bufferView":3,"componentType":5125,"count":{t},"type":"SCALAR"}}]{extra}}}"#,
        p = n * 12,
        p2 = n * 24,
        uvl = n * 8,
        io = n * 32,
        il = t * 4,
    );
    (json, bin)
}

fn write_gltf(name: &str, node: &str, extra: &str, mode: u32) -> PathBuf {
    let (_, bin) = cube_gltf(None, node, extra, mode);
    let uri = format!("data:application/octet-stream;base64,{}", base64(&bin));
    let (json, _) = cube_gltf(Some(&uri), node, extra, mode);
    let p = dir().join(name);
    std::fs::write(&p, json).unwrap();
    p
}

fn write_glb(name: &str) -> PathBuf {
    let (json, mut bin) = cube_gltf(None, "", "", 4);
    let mut json = json.into_bytes();
    while json.len() % 4 != 0 {
        json.push(b' ');
    }
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut glb = Vec::new();
    glb.extend(b"glTF");
    glb.extend(2u32.to_le_bytes());
    glb.extend((total as u32).to_le_bytes());
    glb.extend((json.len() as u32).to_le_bytes());
    glb.extend(0x4E4F_534Au32.to_le_bytes());
    glb.extend(&json);
    glb.extend((bin.len() as u32).to_le_bytes());
    glb.extend(0x004E_4942u32.to_le_bytes());
    glb.extend(&bin);
    let p = dir().join(name);
    std::fs::write(&p, glb).unwrap();
    p
}

fn write_obj(name: &str) -> PathBuf {
    let cube = Mesh::load("builtin:cube").unwrap();
    let mut s = String::new();
    for p in &cube.positions {
        s.push_str(&format!("v {} {} {}\n", p.x, p.y, p.z));
    }
    for t in &cube.uvs {
        // OBJ's v runs up from the bottom
        s.push_str(&format!("vt {} {}\n", t.x, 1.0 - t.y));
    }
    for n in &cube.normals {
        s.push_str(&format!("vn {} {} {}\n", n.x, n.y, n.z));
    }
    for t in &cube.indices {
        let [a, b, c] = t.map(|i| i + 1);
        s.push_str(&format!("f {a}/{a}/{a} {b}/{b}/{b} {c}/{c}/{c}\n"));
    }
    let p = dir().join(name);
    std::fs::write(&p, s).unwrap();
    p
}

fn render(mesh: &Path, view: &str, out: &str, extra: &[&str]) -> image::RgbaImage {
    let out = dir().join(out);
    let mut args = vec![
        "render",
        "--mesh",
        mesh.to_str().unwrap(),
        "--view",
        view,
        "--size",
        "96x72",
        "--eye",
        "2.2,1.7,3",
        "--target",
        "0,0,0",
        "-o",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let o = rastertoy(&args);
    assert!(o.status.success(), "{}: {}", mesh.display(), stderr(&o));
    image::open(&out).unwrap().to_rgba8()
}
