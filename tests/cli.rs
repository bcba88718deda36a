//! The command line as a user runs it.

mod common;

use common::*;
use rastertoy::raster::cpu::Accumulate;
use rastertoy::{Cull, Mesh};
use std::path::PathBuf;
use std::process::{Command, Output};

fn rastertoy(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rastertoy"))
        .args(args)
        .output()
        .expect("run rastertoy")
}

fn tmp(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

#[test]
fn render_default_writes_a_shaded_sphere() {
    if gpu().is_none() {
        return;
    }
    let out = tmp("default.png");
    let o = rastertoy(&["render", "--size", "160x120", "-o", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = image::open(&out).unwrap().to_rgba8();
    assert_eq!(img.dimensions(), (160, 120));
    let centre = img.get_pixel(80, 60);
    let corner = img.get_pixel(0, 0);
    assert_ne!(centre, corner, "the sphere is missing");
    assert!(centre[0] > centre[2], "the default material is warm: {centre:?}");
}

#[test]
fn invalid_shader_is_reported_at_its_line_and_column() {
    let shader = tmp("broken.wgsl");
    std::fs::write(
        &shader,
        "fn fragment(in: Fragment) -> vec4<f32> {\n    let x: f32 = in.uv;\n    return vec4<f32>(x);\n}\n",
    )
    .unwrap();
    let name = shader.to_str().unwrap();
    for args in [
        vec!["check", name],
        vec!["render", name, "-o", tmp("broken.png").to_str().unwrap()],
    ] {
        let o = rastertoy(&args);
        if args[0] == "render" && gpu().is_none() {
            continue;
        }
        assert_eq!(o.status.code(), Some(1), "{args:?}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains(&format!("{name}:2:9")), "{args:?}: no location in {e}");
        assert!(e.contains("let x: f32 = in.uv;"), "{args:?}: no snippet in {e}");
    }
}

#[test]
fn bad_inputs_give_errors_not_panics() {
    let cases: Vec<Vec<&str>> = vec![
        vec!["render", "--mesh", "/no/such/mesh.obj"],
        vec!["render", "--mesh", "builtin:torus"],
        vec!["render", "--mesh", "builtin:sphere:x"],
        vec!["render", "/no/such/shader.wgsl"],
        vec!["render", "--size", "0x10"],
        vec!["render", "--size", "big"],
        vec!["render", "--eye", "1,2"],
        vec!["render", "--near", "5", "--far", "1"],
        vec!["render", "--frames", "0"],
    ];
    for args in cases {
        let o = rastertoy(&args);
        let e = stderr(&o);
        assert!(!o.status.success(), "{args:?} succeeded");
        assert!(!e.contains("panicked"), "{args:?} panicked: {e}");
        assert!(e.contains("error"), "{args:?}: no error message: {e}");
    }
}

#[test]
fn help_documents_the_defaults() {
    let o = rastertoy(&["render", "--help"]);
    let h = String::from_utf8_lossy(&o.stdout);
    for s in [
        "--mesh",
        "builtin:sphere",
        "800x600",
        "--view",
        "triangle-id",
        "--atomics",
        "--cull",
        "--eye",
        "re-framed",
    ] {
        assert!(h.contains(s), "render --help lacks {s}");
    }
}

#[test]
fn info_names_adapter_and_atomics() {
    if gpu().is_none() {
        return;
    }
    let o = rastertoy(&["info"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(
        s.contains("adapter:") && s.contains("backend:") && s.contains("atomics:"),
        "{s}"
    );
}

/// The acceptance check: --view triangle-id of corpus meshes at 320×240 with an
/// explicit camera matches the CPU reference on ≥ 99.9% of pixels, and
/// --atomics 32 writes the same bytes as --atomics 64.
#[test]
fn triangle_id_images_match_cpu_reference_and_atomics_agree() {
    if gpu().is_none() {
        return;
    }
    let Some(files) = corpus() else { return };
    for f in files {
        let mesh = Mesh::load(f.to_str().unwrap()).unwrap();
        let (c, r) = mesh.bounding_sphere();
        let eye = c + glam::Vec3::new(1.5 * r, 0.8 * r, 2.2 * r);
        let eye_s = format!("{},{},{}", eye.x, eye.y, eye.z);
        let target_s = format!("{},{},{}", c.x, c.y, c.z);
        let stem = f.file_stem().unwrap().to_string_lossy().to_string();
        let mut bytes = Vec::new();
        for atomics in ["64", "32"] {
            let out = tmp(&format!("{stem}-{atomics}.png"));
            let o = rastertoy(&[
                "render",
                "--mesh",
                f.to_str().unwrap(),
                "--size",
                "320x240",
                "--view",
                "triangle-id",
                "--eye",
                &eye_s,
                "--target",
                &target_s,
                "--atomics",
                atomics,
                "-o",
                out.to_str().unwrap(),
            ]);
            assert!(o.status.success(), "{}", stderr(&o));
            bytes.push(std::fs::read(&out).unwrap());
        }
        assert!(
            bytes[0] == bytes[1],
            "{stem}: --atomics 32 and 64 wrote different files"
        );
        let img = image::load_from_memory(&bytes[0]).unwrap().to_rgba8();
        let ids = ids_from_image(&img);
        // the CLI's camera: explicit eye and target, default near/far and fov
        let spec = rastertoy::CameraSpec {
            eye: Some(eye),
            target: Some(c),
            ..Default::default()
        };
        let cam = spec.resolve(&mesh, 320.0 / 240.0);
        let cpu = cpu_reference(&mesh, cam, (320, 240), Cull::None, Accumulate::MinKey).ids();
        let a = agreement(&ids, &cpu);
        eprintln!("{stem}: CLI triangle-id vs CPU reference {a:.5}");
        assert!(a >= 0.999, "{stem}: agreement {a}");
        assert!(covered(&ids) > 5000, "{stem}: too little covered");
    }
}

#[test]
fn frame_sequences_are_numbered() {
    if gpu().is_none() {
        return;
    }
    let pattern = tmp("seq-{frame}.png");
    let o = rastertoy(&[
        "render",
        "--size",
        "32x24",
        "--frames",
        "3",
        "-o",
        pattern.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for i in 0..3 {
        assert!(tmp(&format!("seq-{i:04}.png")).exists(), "frame {i} missing");
    }
}
