//! The cube as .gltf, .glb and OBJ; transforms, textures, what is not supported, hot reload.

use super::*;

#[test]
fn the_gltf_and_glb_cube_has_the_obj_cubes_triangle_ids() {
    if gpu().is_none() {
        return;
    }
    let obj = render(&write_obj("cube.obj"), "triangle-id", "obj-ids.png", &[]);
    let gltf = render(&write_gltf("cube.gltf", "", "", 4), "triangle-id", "gltf-ids.png", &[]);
    let glb = render(&write_glb("cube.glb"), "triangle-id", "glb-ids.png", &[]);
    let ids = ids_from_image(&obj);
    assert!(covered(&ids) > 1000, "the cube is on screen");
    assert_eq!(ids_from_image(&gltf), ids, "the .gltf's ids are the OBJ's");
    assert_eq!(ids_from_image(&glb), ids, "the .glb's ids are the OBJ's");
    // and the same normals and uvs reach the shader
    for view in ["normal", "uv"] {
        let a = render(&write_obj("cube.obj"), view, "obj-v.png", &[]);
        let b = render(&write_gltf("cube.gltf", "", "", 4), view, "gltf-v.png", &[]);
        assert_eq!(a, b, "--view {view}");
    }
}

#[test]
fn a_node_transform_moves_the_mesh() {
    if gpu().is_none() {
        return;
    }
    let plain = ids_from_image(&render(
        &write_gltf("still.gltf", "", "", 4),
        "triangle-id",
        "still.png",
        &[],
    ));
    let moved = ids_from_image(&render(
        &write_gltf("moved.gltf", r#","translation":[0.8,0,0]"#, "", 4),
        "triangle-id",
        "moved.png",
        &[],
    ));
    let centre_x = |ids: &[Option<u32>]| {
        let xs: Vec<f64> = ids
            .iter()
            .enumerate()
            .filter(|(_, id)| id.is_some())
            .map(|(i, _)| (i % 96) as f64)
            .collect();
        xs.iter().sum::<f64>() / xs.len() as f64
    };
    assert!(
        centre_x(&moved) > centre_x(&plain) + 5.0,
        "{} {}",
        centre_x(&moved),
        centre_x(&plain)
    );
    // a mirroring scale keeps the faces' winding: culling back faces still draws the cube
    let mirrored = ids_from_image(&render(
        &write_gltf("mirrored.gltf", r#","scale":[-1,1,1]"#, "", 4),
        "triangle-id",
        "mirrored.png",
        &["--cull", "back"],
    ));
    assert!(covered(&mirrored) > 1000, "mirrored faces were culled");
}

#[test]
fn the_base_colour_texture_is_tex0_unless_one_is_given() {
    if gpu().is_none() {
        return;
    }
    // a 2×2 red texture, as a PNG data URI
    let mut png = Vec::new();
    image::RgbaImage::from_pixel(2, 2, image::Rgba([230, 20, 10, 255]))
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .unwrap();
    let extra = format!(
        r#","materials":[{{"pbrMetallicRoughness":{{"baseColorTexture":{{"index":0}}}}}}],"textures":[{{"source":0}}],"images":[{{"uri":"data:image/png;base64,{}"}}]"#,
        base64(&png)
    );
    let path = write_gltf("textured.gltf", "", &extra, 4);
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace(r#""mode":4"#, r#""mode":4,"material":0"#);
    std::fs::write(&path, text).unwrap();
    let shader = dir().join("tex0.wgsl");
    std::fs::write(
        &shader,
        "fn fragment(in: Fragment) -> vec4<f32> {\n    return sample_nearest(tex0, in.uv);\n}\n",
    )
    .unwrap();
    let s = shader.to_str().unwrap();
    let img = render(&path, "shaded", "textured.png", &[s]);
    assert_eq!(img.get_pixel(48, 36).0, [230, 20, 10, 255], "the glTF's texture");
    let img = render(&path, "shaded", "given.png", &[s, "--tex0", "builtin:white"]);
    assert_eq!(img.get_pixel(48, 36).0, [255, 255, 255, 255], "--tex0 wins");
}

#[test]
fn what_is_not_supported_is_an_error_naming_the_file() {
    let lines = write_gltf("lines.gltf", "", "", 1);
    let o = rastertoy(&[
        "render",
        "--mesh",
        lines.to_str().unwrap(),
        "-o",
        dir().join("x.png").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("lines.gltf") && stderr(&o).contains("not points or lines"),
        "{}",
        stderr(&o)
    );
    let draco = write_gltf(
        "draco.gltf",
        "",
        r#","extensionsUsed":["KHR_draco_mesh_compression"],"extensionsRequired":["KHR_draco_mesh_compression"]"#,
        4,
    );
    let o = rastertoy(&[
        "render",
        "--mesh",
        draco.to_str().unwrap(),
        "-o",
        dir().join("x.png").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("draco.gltf") && stderr(&o).contains("Draco"),
        "{}",
        stderr(&o)
    );
    let broken = dir().join("broken.glb");
    std::fs::write(&broken, b"glTF\x02\x00\x00\x00garbage").unwrap();
    let o = rastertoy(&[
        "render",
        "--mesh",
        broken.to_str().unwrap(),
        "-o",
        dir().join("x.png").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("broken.glb") && stderr(&o).contains("not a readable glTF"),
        "{}",
        stderr(&o)
    );
    // an index accessor past the end of its buffer view: refused, not drawn unindexed
    let short = write_gltf("short.gltf", "", "", 4);
    let text = std::fs::read_to_string(&short).unwrap();
    let count = Mesh::load("builtin:cube").unwrap().indices.len() * 3;
    let text = text.replace(
        &format!(r#""componentType":5125,"count":{count}"#),
        r#""componentType":5125,"count":100000"#,
    );
    std::fs::write(&short, text).unwrap();
    let o = rastertoy(&[
        "render",
        "--mesh",
        short.to_str().unwrap(),
        "-o",
        dir().join("x.png").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("short.gltf") && stderr(&o).contains("index accessor does not fit"),
        "{}",
        stderr(&o)
    );
    // a sparse accessor
    let sparse = write_gltf("sparse.gltf", "", "", 4);
    let text = std::fs::read_to_string(&sparse).unwrap().replacen(
        r#""type":"VEC3","min""#,
        r#""type":"VEC3","sparse":{"count":1,"indices":{"bufferView":3,"componentType":5125},"values":{"bufferView":1}},"min""#,
        1,
    );
    std::fs::write(&sparse, text).unwrap();
    let o = rastertoy(&[
        "render",
        "--mesh",
        sparse.to_str().unwrap(),
        "-o",
        dir().join("x.png").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("sparse.gltf") && stderr(&o).contains("sparse accessor"),
        "{}",
        stderr(&o)
    );
}

/// The window's hot reload watches a glTF's .bin too: saving new vertex data reloads the
/// mesh, with the new positions.
#[test]
fn saving_the_bin_reloads_the_gltf() {
    use rastertoy::live::watch::{HotReload, Inputs, Reload};
    use std::time::{Duration, Instant};
    let Some(gpu) = gpu() else { return };
    let d = dir().join("hot");
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let (json, bin) = cube_gltf(Some("cube.bin"), "", "", 4);
    let gltf = d.join("cube.gltf");
    std::fs::write(&gltf, json).unwrap();
    std::fs::write(d.join("cube.bin"), &bin).unwrap();
    let mesh = Mesh::load(gltf.to_str().unwrap()).unwrap();
    assert!(
        mesh.sources.iter().any(|s| s.ends_with("cube.bin")),
        "{:?}",
        mesh.sources
    );
    let renderer = session(&gpu, gpu.has_atomics64, &mesh, &default_shader(), (16, 16), false).renderer;
    let inputs = Inputs {
        mesh: Some(gltf.clone()),
        mesh_sources: mesh.sources.clone(),
        ..Default::default()
    };
    let hot = HotReload::start(
        inputs,
        vec![],
        renderer.pipeline_builder(),
        naga::valid::Capabilities::default(),
    )
    .unwrap();
    std::thread::sleep(Duration::from_millis(100));
    // every position moved by +1 in x: the first float of each 12-byte position
    let mut moved = bin.clone();
    for v in 0..mesh.positions.len() {
        let at = v * 12;
        let x = f32::from_le_bytes(moved[at..at + 4].try_into().unwrap()) + 1.0;
        moved[at..at + 4].copy_from_slice(&x.to_le_bytes());
    }
    std::fs::write(d.join("cube.bin"), &moved).unwrap();
    let deadline = Instant::now() + crate::common::patient(Duration::from_secs(10));
    loop {
        assert!(Instant::now() < deadline, "no mesh reload after the .bin was saved");
        match hot.events.recv_timeout(Duration::from_millis(50)) {
            Ok(Reload::Mesh { mesh: reloaded }) => {
                assert_eq!(reloaded.positions[0].x, mesh.positions[0].x + 1.0);
                break;
            }
            Ok(Reload::InputFailed { message }) => panic!("{message}"),
            _ => {}
        }
    }
}
