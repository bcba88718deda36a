//! Hot reload with real file operations: each save pattern editors use, and 200 rapid
//! saves. The pipeline in use afterwards must be built from the last content.

mod common;

use common::*;
use rastertoy::live::watch::{HotReload, Inputs, ReadHook, Reload};
use rastertoy::{DrawOptions, Mesh, Renderer, UserShader};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

fn shader_for(r: u8) -> String {
    format!(
        "// colour {r}\nfn fragment(in: Fragment) -> vec4<f32> {{ return vec4<f32>({:.6}, 0.5, 0.25, 1.0); }}\n",
        r as f32 / 255.0
    )
}

struct Rig {
    dir: PathBuf,
    file: PathBuf,
    renderer: Renderer,
    hot: HotReload,
    mesh: Mesh,
}

fn rig(name: &str) -> Option<Rig> {
    rig_with(name, None)
}

/// A rig whose worker runs `after_read` after each read of the shader.
fn rig_with(name: &str, after_read: Option<ReadHook>) -> Option<Rig> {
    let gpu = gpu()?;
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("hot").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("live.wgsl");
    std::fs::write(&file, shader_for(10)).unwrap();
    let user = UserShader::load(&file).unwrap();
    let mesh = Mesh::load("builtin:cube").unwrap();
    let renderer = session(&gpu, gpu.has_atomics64, &mesh, &user, (16, 16), false).renderer;
    let inputs = Inputs {
        shader: Some(file.clone()),
        after_read,
        ..Default::default()
    };
    let hot = HotReload::start(
        inputs,
        vec![file.clone()],
        renderer.pipeline_builder(),
        naga::valid::Capabilities::default(),
    )
    .unwrap();
    // notify needs a moment to arm its watches
    std::thread::sleep(Duration::from_millis(100));
    Some(Rig {
        dir,
        file,
        renderer,
        hot,
        mesh,
    })
}

impl Rig {
    /// Applies reload events as the window does, until the picture shows red `r` or time
    /// runs out. Every shader installed on the way draws what its text says.
    fn wait_for(&mut self, r: u8, what: &str) {
        let deadline = Instant::now() + patient(Duration::from_secs(10));
        let mut last_error = String::new();
        while Instant::now() < deadline {
            match self.hot.events.recv_timeout(Duration::from_millis(50)) {
                Ok(Reload::Shader { module, pipelines, .. }) => {
                    self.renderer.install_shader(pipelines);
                    let c = &module.composition;
                    let text = &c.files.iter().find(|f| f.name == c.root_user_file()).unwrap().text;
                    let Some(shown) = text
                        .strip_prefix("// colour ")
                        .and_then(|t| t.split_once('\n'))
                        .and_then(|(n, _)| n.parse::<u8>().ok())
                    else {
                        continue;
                    };
                    let frame = rastertoy::frame_for(
                        &self.mesh,
                        rastertoy::CameraSpec::default().resolve(&self.mesh, 1.0),
                        0.0,
                    );
                    self.renderer.render(&frame, &DrawOptions::default()).unwrap();
                    let px = self.renderer.read_rgba().unwrap().get_pixel(8, 8).0;
                    assert_eq!(px[0], shown, "{what}: the pipeline drawn is not the text validated");
                    if shown == r {
                        return;
                    }
                }
                Ok(Reload::ShaderFailed { diagnostics }) => {
                    last_error = rastertoy::shader::diagnostics::render_all(&diagnostics)
                }
                Ok(_) | Err(_) => {}
            }
        }
        panic!("{what}: no reload to colour {r} within 10 s (last error: {last_error})");
    }

    /// No further reload arrives (for saves that must be skipped).
    fn quiet(&mut self, what: &str) {
        let deadline = Instant::now() + Duration::from_millis(600);
        while Instant::now() < deadline {
            if let Ok(e) = self.hot.events.recv_timeout(Duration::from_millis(50)) {
                let kind = match e {
                    Reload::Shader { .. } => "a shader reload",
                    Reload::ShaderFailed { .. } => "a shader error",
                    _ => "an input event",
                };
                panic!("{what}: unexpected {kind}");
            }
        }
    }
}

fn write_atomically(path: &Path, text: &str, tmp_name: &str) {
    let tmp = path.with_file_name(tmp_name);
    std::fs::write(&tmp, text).unwrap();
    std::fs::rename(&tmp, path).unwrap();
}

#[test]
fn plain_write_reloads() {
    let Some(mut r) = rig("plain") else { return };
    std::fs::write(&r.file, shader_for(40)).unwrap();
    r.wait_for(40, "plain write");
}

#[test]
fn truncate_then_write_reloads_without_an_error_for_the_empty_moment() {
    let Some(mut r) = rig("truncate") else { return };
    use std::io::Write;
    let mut f = std::fs::OpenOptions::new()
        .write(true)
        .truncate(true)
        .open(&r.file)
        .unwrap();
    f.flush().unwrap();
    // a reader would see the empty file now
    std::thread::sleep(Duration::from_millis(80));
    f.write_all(shader_for(70).as_bytes()).unwrap();
    drop(f);
    r.wait_for(70, "truncate then write");
}

#[test]
fn rename_over_the_original_reloads() {
    let Some(mut r) = rig("rename") else { return };
    // vim writes "live.wgsl~"-style backups; VS Code writes a temporary file and renames it
    write_atomically(&r.file, &shader_for(90), ".live.wgsl.tmp");
    r.wait_for(90, "rename over");
    write_atomically(&r.file, &shader_for(95), "4913");
    r.wait_for(95, "second rename over");
}

#[test]
fn delete_then_recreate_reloads() {
    let Some(mut r) = rig("delete") else { return };
    std::fs::remove_file(&r.file).unwrap();
    std::thread::sleep(Duration::from_millis(60));
    std::fs::write(&r.file, shader_for(120)).unwrap();
    r.wait_for(120, "delete then recreate");
}

#[test]
fn unchanged_save_is_skipped_and_bad_save_keeps_the_last_good() {
    let Some(mut r) = rig("skip") else { return };
    std::fs::write(&r.file, shader_for(10)).unwrap();
    r.quiet("saving the same content");
    std::fs::write(&r.file, "fn fragment(in: Fragment) -> vec4<f32> { return oops; }\n").unwrap();
    let deadline = Instant::now() + patient(Duration::from_secs(10));
    loop {
        assert!(Instant::now() < deadline, "no error event for a bad save");
        if let Ok(Reload::ShaderFailed { diagnostics }) = r.hot.events.recv_timeout(Duration::from_millis(50)) {
            assert!(
                diagnostics[0].location().ends_with("live.wgsl:1:49"),
                "{}",
                diagnostics[0].location()
            );
            break;
        }
    }
    // the last good pipeline still renders
    let frame = rastertoy::frame_for(&r.mesh, rastertoy::CameraSpec::default().resolve(&r.mesh, 1.0), 0.0);
    r.renderer.render(&frame, &DrawOptions::default()).unwrap();
    assert_eq!(r.renderer.read_rgba().unwrap().get_pixel(8, 8)[0], 10);
    std::fs::write(&r.file, shader_for(200)).unwrap();
    r.wait_for(200, "fixing the file");
}

#[test]
fn two_hundred_rapid_saves_end_on_the_last_content() {
    let Some(mut r) = rig("rapid") else { return };
    for i in 0..200u32 {
        let colour = (i % 200) as u8 + 20;
        match i % 3 {
            0 => std::fs::write(&r.file, shader_for(colour)).unwrap(),
            1 => write_atomically(&r.file, &shader_for(colour), "live.wgsl.swp"),
            _ => {
                std::fs::write(&r.file, "").unwrap();
                std::fs::write(&r.file, shader_for(colour)).unwrap();
            }
        }
        if i % 40 == 0 {
            std::thread::sleep(Duration::from_millis(5));
        }
    }
    let last = (199 % 200) as u8 + 20;
    r.wait_for(last, "200 rapid saves");
    let _ = std::fs::remove_dir_all(&r.dir);
}

/// The worker records as seen exactly the bytes it validated: a save that lands while a
/// reload is under way (here the test hook writes one right after the worker's read) is
/// loaded next, not marked as seen and lost (once 1 in 9 trials, after a 50 MB append).
#[test]
fn a_save_during_a_reload_is_loaded_after_it() {
    use std::sync::atomic::{AtomicBool, Ordering};
    let fired = std::sync::Arc::new(AtomicBool::new(false));
    let flag = fired.clone();
    let hook = ReadHook(std::sync::Arc::new(move |path: &Path| {
        if std::fs::read_to_string(path).is_ok_and(|t| t.starts_with("// colour 80\n"))
            && !flag.swap(true, Ordering::SeqCst)
        {
            std::fs::write(path, shader_for(90)).unwrap();
        }
    }));
    let Some(mut r) = rig_with("race", Some(hook)) else {
        return;
    };
    std::fs::write(&r.file, shader_for(80)).unwrap();
    // the write that raced the reload of 80 is not lost (80 itself may show first, or
    // be superseded); every shader shown draws the text validated
    r.wait_for(90, "the save that raced the reload");
    assert!(fired.load(Ordering::SeqCst), "the hook never ran");
}

#[test]
fn an_edited_include_reloads() {
    let Some(mut r) = rig("include") else { return };
    let lib = r.dir.join("colour.wgsl");
    std::fs::write(&lib, "fn red() -> f32 { return 50.0 / 255.0; }\n").unwrap();
    std::fs::write(&r.file, "// colour 50\n#include \"colour.wgsl\"\nfn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(red(), 0.5, 0.25, 1.0); }\n").unwrap();
    r.wait_for(50, "adding an include");
    // editing only the included file: the root's text (and its marker) stay, so
    // check the pixel through a fresh render after the event
    std::fs::write(&lib, "fn red() -> f32 { return 60.0 / 255.0; }\n").unwrap();
    let deadline = Instant::now() + patient(Duration::from_secs(10));
    loop {
        assert!(Instant::now() < deadline, "editing the include did not reload");
        if let Ok(Reload::Shader { pipelines, .. }) = r.hot.events.recv_timeout(Duration::from_millis(50)) {
            r.renderer.install_shader(pipelines);
            let frame = rastertoy::frame_for(&r.mesh, rastertoy::CameraSpec::default().resolve(&r.mesh, 1.0), 0.0);
            r.renderer.render(&frame, &DrawOptions::default()).unwrap();
            if r.renderer.read_rgba().unwrap().get_pixel(8, 8)[0] == 60 {
                break;
            }
        }
    }
}

/// A reloaded mesh keeps `--normals` (a bug once reloaded it with the file's normals).
#[test]
fn a_reloaded_mesh_keeps_the_normals_option() {
    let Some(gpu) = gpu() else { return };
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("hot").join("normals");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let obj = dir.join("quad.obj");
    // a folded quad whose file normals all point along +x: averaged normals differ
    let quad =
        |lift: f32| format!("v 0 0 0\nv 1 0 0\nv 1 1 {lift}\nv 0 1 0\nvn 1 0 0\nf 1//1 2//1 3//1\nf 1//1 3//1 4//1\n");
    std::fs::write(&obj, quad(0.5)).unwrap();
    let mesh = Mesh::load(obj.to_str().unwrap()).unwrap();
    let renderer = session(&gpu, gpu.has_atomics64, &mesh, &default_shader(), (16, 16), false).renderer;
    let inputs = Inputs {
        mesh: Some(obj.clone()),
        normals: rastertoy::scene::Normals::Angle,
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
    std::fs::write(&obj, quad(0.8)).unwrap();
    let deadline = Instant::now() + patient(Duration::from_secs(10));
    loop {
        assert!(Instant::now() < deadline, "no mesh reload");
        if let Ok(Reload::Mesh { mesh }) = hot.events.recv_timeout(Duration::from_millis(50)) {
            let mut want = Mesh::load(obj.to_str().unwrap()).unwrap();
            assert!(want.normals_from_file, "the file has normals");
            want.recompute_normals(rastertoy::scene::mesh::NormalWeighting::Angle);
            assert!(!mesh.normals_from_file, "the reload kept the file's normals");
            assert_eq!(mesh.normals, want.normals);
            break;
        }
    }
}

/// A texture saved over the watched one is reloaded with the pixels of the save, and a
/// broken save keeps the previous texture with a message.
#[test]
fn a_saved_texture_is_reloaded_and_a_broken_one_is_refused() {
    let Some(gpu) = gpu() else { return };
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("hot").join("texture");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let png = dir.join("t.png");
    let solid = |c: [u8; 4]| image::RgbaImage::from_pixel(4, 2, image::Rgba(c));
    solid([255, 0, 0, 255]).save(&png).unwrap();
    let mesh = Mesh::load("builtin:plane").unwrap();
    let renderer = session(&gpu, gpu.has_atomics64, &mesh, &default_shader(), (16, 16), false).renderer;
    let mut textures: [Option<PathBuf>; 4] = Default::default();
    textures[0] = Some(png.clone());
    let inputs = Inputs {
        textures,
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
    solid([0, 0, 255, 255]).save(&png).unwrap();
    let deadline = Instant::now() + patient(Duration::from_secs(10));
    loop {
        assert!(Instant::now() < deadline, "no texture reload");
        if let Ok(Reload::Texture { slot, data }) = hot.events.recv_timeout(Duration::from_millis(50)) {
            assert_eq!((slot, data.width, data.height), (0, 4, 2));
            assert_eq!(&data.rgba[..4], &[0, 0, 255, 255]);
            break;
        }
    }
    std::fs::write(&png, b"not a png at all").unwrap();
    let deadline = Instant::now() + patient(Duration::from_secs(10));
    loop {
        assert!(Instant::now() < deadline, "no refusal");
        if let Ok(Reload::InputFailed { message }) = hot.events.recv_timeout(Duration::from_millis(50)) {
            assert!(message.contains("keeping the previous tex0"), "{message}");
            break;
        }
    }
}
