//! glTF files from elsewhere: URIs that reach outside the model's folder, accessors the
//! crate's readers would panic on, node cycles and hierarchies 20 000 deep, instancing
//! past the memory budget, lying GLB headers, versions and channels, uv sets, and
//! vertices no picture can hold. Each is an error that names the file and says why.

use super::*;
use serde_json::{json, Value};

/// A fresh folder of its own under the tests' temporary folder.
fn folder(name: &str) -> PathBuf {
    fresh_dir("gltf-hostile", name)
}

/// One triangle: positions (3 × VEC3 float, 36 bytes), uvs (3 × VEC2 float, 24 bytes),
/// indices (3 × u16, 6 bytes, padded to 8).
fn triangle_bin() -> Vec<u8> {
    let mut b = Vec::new();
    for p in [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] {
        b.extend(p.iter().flat_map(|f| f.to_le_bytes()));
    }
    for t in [[0.0f32, 0.0], [1.0, 0.0], [0.0, 1.0]] {
        b.extend(t.iter().flat_map(|f| f.to_le_bytes()));
    }
    for i in [0u16, 1, 2, 0] {
        b.extend(i.to_le_bytes());
    }
    b
}

/// The triangle's glTF, its buffer at `uri`: accessor 0 POSITION (view 0), 1 TEXCOORD
/// (view 1), 2 indices (view 2).
fn triangle_doc(uri: &str) -> Value {
    json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 2}]}],
        "buffers": [{"uri": uri, "byteLength": 68}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 36},
            {"buffer": 0, "byteOffset": 36, "byteLength": 24},
            {"buffer": 0, "byteOffset": 60, "byteLength": 8}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
             "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0]},
            {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"},
            {"bufferView": 2, "componentType": 5123, "count": 3, "type": "SCALAR"}
        ]
    })
}

/// The triangle with its buffer inline.
fn inline_doc() -> Value {
    triangle_doc(&format!(
        "data:application/octet-stream;base64,{}",
        base64(&triangle_bin())
    ))
}

fn write(dir: &Path, name: &str, doc: &Value) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, serde_json::to_vec(doc).unwrap()).unwrap();
    p
}

/// What loading `path` says, on a thread with a small stack: Ok(triangles), Err(the
/// message), or a panic named as one.
fn load(path: &Path) -> Result<usize, String> {
    let p = path.to_string_lossy().to_string();
    let t = std::thread::Builder::new()
        .stack_size(1 << 20)
        .spawn(move || Mesh::load(&p).map(|m| m.triangle_count()).map_err(|e| e.to_string()))
        .unwrap();
    match t.join() {
        Ok(r) => r,
        Err(_) => Err(format!("PANICKED loading {}", path.display())),
    }
}

fn load_err(path: &Path) -> String {
    match load(path) {
        Ok(n) => panic!("{} loaded ({n} triangles) and should not have", path.display()),
        Err(e) => {
            assert!(!e.contains("PANICKED"), "{e}");
            e
        }
    }
}

#[test]
fn files_outside_the_models_folder_are_never_read() {
    let root = folder("outside");
    let models = root.join("models");
    std::fs::create_dir_all(models.join("sub")).unwrap();
    // a valid buffer above the model's folder, and one below it
    std::fs::write(root.join("secret.bin"), triangle_bin()).unwrap();
    std::fs::write(models.join("sub/ok.bin"), triangle_bin()).unwrap();
    let inside = write(&models, "inside.gltf", &triangle_doc("sub/ok.bin"));
    assert_eq!(load(&inside), Ok(1), "a buffer in a folder below is read");
    let escaped = write(&models, "escaped.gltf", &triangle_doc("sub%2Fok.bin"));
    assert_eq!(load(&escaped), Ok(1), "%XX escapes decode");
    #[cfg(unix)]
    std::os::unix::fs::symlink(root.join("secret.bin"), models.join("link.bin")).unwrap();
    let secret = root.join("secret.bin").display().to_string();
    for (k, uri) in [
        "../secret.bin",
        "%2E%2E/secret.bin",
        "sub/../../secret.bin",
        "/etc/passwd",
        "file:///etc/passwd",
        &secret,
        "link.bin",
    ]
    .iter()
    .enumerate()
    {
        let path = write(&models, &format!("bad{k}.gltf"), &triangle_doc(uri));
        let e = load_err(&path);
        assert!(e.contains(&format!("bad{k}.gltf")), "{uri}: {e}");
        assert!(e.contains("outside the model's folder"), "{uri}: {e}");
        assert!(!e.contains("root:"), "{uri}: the error quotes the file: {e}");
    }
    // an image URI too
    let mut doc = inline_doc();
    doc["materials"] = json!([{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]);
    doc["textures"] = json!([{"source": 0}]);
    doc["images"] = json!([{"uri": "../secret.png"}]);
    doc["meshes"][0]["primitives"][0]["material"] = json!(0);
    let e = load_err(&write(&models, "image.gltf", &doc));
    assert!(e.contains("image 0") && e.contains("outside the model's folder"), "{e}");
}

#[test]
fn accessors_the_readers_cannot_read_are_errors_not_panics() {
    let dir = folder("accessors");
    let cases: [(&str, &dyn Fn(&mut Value), &str); 6] = [
        (
            "stride",
            &|d| d["bufferViews"][0]["byteStride"] = json!(4),
            "byteStride of 4",
        ),
        (
            "float-indices",
            &|d| d["accessors"][2]["componentType"] = json!(5126),
            "index accessor",
        ),
        (
            "byte-uv",
            &|d| d["accessors"][1]["componentType"] = json!(5120),
            "TEXCOORD accessor",
        ),
        (
            "byte-colour",
            &|d| {
                d["meshes"][0]["primitives"][0]["attributes"]["COLOR_0"] = json!(3);
                d["accessors"]
                    .as_array_mut()
                    .unwrap()
                    .push(json!({"bufferView": 1, "componentType": 5120, "count": 3, "type": "VEC4"}));
            },
            "COLOR accessor",
        ),
        (
            "short-positions",
            &|d| d["accessors"][0]["componentType"] = json!(5123),
            "POSITION accessor",
        ),
        (
            "past-the-view",
            &|d| d["accessors"][0]["byteOffset"] = json!(24),
            "does not fit",
        ),
    ];
    for (name, change, says) in cases {
        let mut doc = inline_doc();
        change(&mut doc);
        let e = load_err(&write(&dir, &format!("{name}.gltf"), &doc));
        assert!(e.contains(&format!("{name}.gltf")) && e.contains(says), "{name}: {e}");
    }
}

#[test]
fn node_cycles_and_deep_hierarchies_never_overflow_the_stack() {
    let dir = folder("nodes");
    let mut cycle = inline_doc();
    cycle["nodes"] = json!([{"mesh": 0, "children": [1]}, {"children": [0]}]);
    let e = load_err(&write(&dir, "cycle.gltf", &cycle));
    assert!(e.contains("cycle") && e.contains("reached twice"), "{e}");
    let mut two_parents = inline_doc();
    two_parents["scenes"] = json!([{"nodes": [0, 1]}]);
    two_parents["nodes"] = json!([{"children": [2]}, {"children": [2]}, {"mesh": 0}]);
    let e = load_err(&write(&dir, "parents.gltf", &two_parents));
    assert!(e.contains("node 2 is reached twice"), "{e}");
    // 20 000 nodes, each the child of the one before, the last with the triangle: on a
    // 1 MiB stack, a recursive walk overflows it
    let mut deep = inline_doc();
    let n = 20_000;
    let nodes: Vec<Value> = (0..n)
        .map(|i| {
            if i + 1 < n {
                json!({"children": [i + 1], "translation": [0.0, 0.0, 0.0]})
            } else {
                json!({"mesh": 0})
            }
        })
        .collect();
    deep["nodes"] = Value::Array(nodes);
    assert_eq!(load(&write(&dir, "deep.gltf", &deep)), Ok(1));
}

#[test]
fn instances_are_counted_before_they_are_copied() {
    let dir = folder("instances");
    // 30 000 vertices (10 000 triangles) drawn by 1 000 nodes: 10 million triangles
    let verts = 30_000usize;
    let mut bin = Vec::new();
    for k in 0..verts {
        let p = [(k % 3 == 1) as u8 as f32, (k % 3 == 2) as u8 as f32, 0.0f32];
        bin.extend(p.iter().flat_map(|f| f.to_le_bytes()));
    }
    let mut doc = json!({
        "asset": {"version": "2.0"},
        "scenes": [{"nodes": (0..1000).collect::<Vec<_>>()}],
        "nodes": (0..1000).map(|i| json!({"mesh": 0, "translation": [i as f32 * 0.001, 0.0, 0.0]})).collect::<Vec<_>>(),
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "buffers": [{"uri": "many.bin", "byteLength": bin.len()}],
        "bufferViews": [{"buffer": 0, "byteLength": bin.len()}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": verts, "type": "VEC3",
                       "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0]}]
    });
    doc["scene"] = json!(0);
    std::fs::write(dir.join("many.bin"), &bin).unwrap();
    let model = write(&dir, "many.gltf", &doc);
    // under an address-space limit, as a batch scheduler sets it
    let o = std::process::Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -v 3000000 && exec {} render --mesh {} -o {}",
            env!("CARGO_BIN_EXE_rastertoy"),
            model.display(),
            dir.join("many.png").display()
        ))
        .output()
        .unwrap();
    let said = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{said}");
    assert!(
        said.contains("many.gltf") && said.contains("10000000 triangles") && said.contains("ulimit -v"),
        "{said}"
    );
    assert!(!said.contains("panicked"), "{said}");
}

#[test]
fn an_address_space_limit_is_an_error_not_an_abort() {
    let dir = folder("ulimit");
    // 16 million triangles: their upload does not fit what ulimit -v leaves
    let o = std::process::Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -v 2500000 && exec {} render --mesh builtin:sphere:4000 -o {}",
            env!("CARGO_BIN_EXE_rastertoy"),
            dir.join("big.png").display()
        ))
        .output()
        .unwrap();
    let said = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{said}");
    assert!(said.contains("ulimit -v") && said.contains("MiB"), "{said}");
    assert!(
        !said.contains("panicked") && !said.contains("memory allocation"),
        "{said}"
    );
}

#[test]
fn headers_versions_and_channels_as_the_files_have_them() {
    let dir = folder("headers");
    // a .glb whose header says fewer bytes than the file has
    let json_chunk = {
        let mut j = serde_json::to_vec(&inline_doc()).unwrap();
        while j.len() % 4 != 0 {
            j.push(b' ');
        }
        j
    };
    let mut glb = b"glTF".to_vec();
    glb.extend(2u32.to_le_bytes());
    glb.extend(((12 + 8 + json_chunk.len()) as u32).to_le_bytes());
    glb.extend((json_chunk.len() as u32).to_le_bytes());
    glb.extend(0x4E4F_534Au32.to_le_bytes());
    glb.extend(&json_chunk);
    let good = dir.join("good.glb");
    std::fs::write(&good, &glb).unwrap();
    assert_eq!(load(&good), Ok(1));
    glb.extend(b"trailing bytes");
    let long = dir.join("long.glb");
    std::fs::write(&long, &glb).unwrap();
    let e = load_err(&long);
    assert!(e.contains("long.glb") && e.contains("GLB header says"), "{e}");
    // asset version 3.0
    let mut v3 = inline_doc();
    v3["asset"]["version"] = json!("3.0");
    let e = load_err(&write(&dir, "v3.gltf", &v3));
    assert!(e.contains("\"3.0\"") && e.contains("glTF 2.0"), "{e}");
    // an animation channel without a node (the spec allows it): the file still loads
    let mut animated = inline_doc();
    animated["animations"] = json!([{
        "channels": [{"sampler": 0, "target": {"path": "translation"}}],
        "samplers": [{"input": 0, "output": 0}]
    }]);
    let path = write(&dir, "animated.gltf", &animated);
    let mesh = Mesh::load(path.to_str().unwrap()).unwrap_or_else(|e| panic!("{e}"));
    assert!(
        mesh.notes.iter().any(|n| n.contains("animations are not played")),
        "{:?}",
        mesh.notes
    );
    // skins and morph targets: drawn at rest, and said once
    let mut skinned = inline_doc();
    skinned["nodes"] = json!([{"mesh": 0, "skin": 0}, {}]);
    skinned["skins"] = json!([{"joints": [1]}]);
    skinned["meshes"][0]["primitives"][0]["targets"] = json!([{"POSITION": 0}]);
    let path = write(&dir, "skinned.gltf", &skinned);
    let mesh = Mesh::load(path.to_str().unwrap()).unwrap_or_else(|e| panic!("{e}"));
    let notes = mesh.notes.join("\n");
    assert!(
        notes.contains("skins are not applied") && notes.contains("morph targets are not applied"),
        "{notes}"
    );
    let o = rastertoy(&[
        "render",
        "--mesh",
        path.to_str().unwrap(),
        "-o",
        dir.join("s.png").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stderr(&o).matches("skins are not applied").count(), 1, "{}", stderr(&o));
}

#[test]
fn the_texture_reads_the_uv_set_it_asks_for() {
    let dir = folder("uvsets");
    // TEXCOORD_0 all zero, TEXCOORD_1 the triangle's uvs (view 1)
    let mut bin = triangle_bin();
    bin.extend([0u8; 24]);
    let mut doc = triangle_doc(&format!("data:application/octet-stream;base64,{}", base64(&bin)));
    doc["buffers"][0]["byteLength"] = json!(bin.len());
    doc["bufferViews"]
        .as_array_mut()
        .unwrap()
        .push(json!({"buffer": 0, "byteOffset": 68, "byteLength": 24}));
    doc["accessors"]
        .as_array_mut()
        .unwrap()
        .push(json!({"bufferView": 3, "componentType": 5126, "count": 3, "type": "VEC2"}));
    let prim = &mut doc["meshes"][0]["primitives"][0];
    prim["attributes"] = json!({"POSITION": 0, "TEXCOORD_0": 3, "TEXCOORD_1": 1});
    prim["material"] = json!(0);
    doc["materials"] = json!([{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0, "texCoord": 1}}}]);
    doc["textures"] = json!([{"source": 0}]);
    let mut png = Vec::new();
    image::RgbaImage::from_pixel(2, 2, image::Rgba([10, 200, 30, 255]))
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .unwrap();
    doc["images"] = json!([{"uri": format!("data:image/png;base64,{}", base64(&png))}]);
    let path = write(&dir, "uv1.gltf", &doc);
    let mesh = Mesh::load(path.to_str().unwrap()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(mesh.uvs[1], glam::Vec2::new(1.0, 0.0), "the texture's TEXCOORD_1");
    // a texCoord the primitive does not have: TEXCOORD_0, said
    doc["meshes"][0]["primitives"][0]["attributes"] = json!({"POSITION": 0, "TEXCOORD_0": 1});
    doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["texCoord"] = json!(2);
    let path = write(&dir, "uv2.gltf", &doc);
    let mesh = Mesh::load(path.to_str().unwrap()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(mesh.uvs[1], glam::Vec2::new(1.0, 0.0));
    assert!(mesh.notes.iter().any(|n| n.contains("TEXCOORD_2")), "{:?}", mesh.notes);
}

#[test]
fn vertices_no_picture_can_hold_name_the_mesh_and_its_bounds() {
    let dir = folder("coordinates");
    let nan = dir.join("nan.obj");
    std::fs::write(&nan, "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let e = load_err(&nan);
    assert!(
        e.contains("nan.obj") && e.contains("vertex 0") && e.contains("finite"),
        "{e}"
    );
    let far = dir.join("far.obj");
    std::fs::write(&far, "v 3e38 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let e = load_err(&far);
    assert!(e.contains("far.obj") && e.contains("its bounds run from"), "{e}");
    let o = rastertoy(&[
        "render",
        "--mesh",
        far.to_str().unwrap(),
        "-o",
        dir.join("x.png").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("its bounds run from") && !stderr(&o).contains("--eye"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn check_validates_a_mesh_file() {
    let dir = folder("check");
    let good = write(&dir, "good.gltf", &inline_doc());
    for args in [
        vec!["check", good.to_str().unwrap()],
        vec!["check", "--mesh", good.to_str().unwrap()],
    ] {
        let o = rastertoy(&args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(out.contains("good.gltf: ok, 1 triangle and 3 vertices"), "{out}");
    }
    let mut bad = inline_doc();
    bad["bufferViews"][0]["byteStride"] = json!(4);
    let bad = write(&dir, "bad.gltf", &bad);
    let o = rastertoy(&["check", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("bad.gltf") && stderr(&o).contains("byteStride"),
        "{}",
        stderr(&o)
    );
}
