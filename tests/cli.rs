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
        vec!["render", "--mesh", "builtin:donut"],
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

#[test]
fn check_json_parses_with_positions() {
    let bad = tmp("json.wgsl");
    std::fs::write(
        &bad,
        "fn fragment(in: Fragment) -> vec4<f32> {\n    let x: f32 = in.uv;\n    return vec4<f32>(x);\n}\n",
    )
    .unwrap();
    let good = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("playground/default.wgsl");
    let o = rastertoy(&[
        "check",
        "--format",
        "json",
        bad.to_str().unwrap(),
        good.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("check --format json prints JSON");
    let list = v.as_array().expect("an array of diagnostics");
    assert_eq!(list.len(), 1, "{v}");
    let d = &list[0];
    assert_eq!(d["file"], bad.to_str().unwrap());
    assert_eq!((d["line"].as_u64(), d["column"].as_u64()), (Some(2), Some(9)));
    assert_eq!(
        (d["end"]["line"].as_u64(), d["end"]["column"].as_u64()),
        (Some(2), Some(10))
    );
    assert_eq!(d["severity"], "error");
    assert!(d["message"].as_str().unwrap().contains("f32"));
    let ok = rastertoy(&["check", good.to_str().unwrap()]);
    assert!(ok.status.success(), "{}", stderr(&ok));
}

#[test]
fn hostile_shader_files_exit_1_with_a_message() {
    let cases: Vec<(&str, Vec<u8>)> = vec![
        (
            "nested.wgsl",
            format!(
                "fn fragment(in: Fragment) -> vec4<f32> {{ let x = {}1.0{}; return vec4<f32>(x); }}",
                "(".repeat(10_000),
                ")".repeat(10_000)
            )
            .into_bytes(),
        ),
        (
            "open.wgsl",
            format!(
                "fn fragment(in: Fragment) -> vec4<f32> {{ let x = {}",
                "(".repeat(10_000)
            )
            .into_bytes(),
        ),
        ("big.wgsl", vec![b' '; 50 << 20]),
        (
            "nul.wgsl",
            b"fn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(1.0); }\0\n".to_vec(),
        ),
        (
            "utf8.wgsl",
            b"fn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(1.0); } // \xc3\x28\n".to_vec(),
        ),
    ];
    for (name, bytes) in cases {
        let p = tmp(name);
        std::fs::write(&p, bytes).unwrap();
        let o = rastertoy(&["check", p.to_str().unwrap()]);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{name}: {e}");
        assert!(e.starts_with("error: ") && !e.contains("panicked"), "{name}: {e}");
        assert!(e.contains(name), "{name}: the message does not name the file: {e}");
        let _ = std::fs::remove_file(&p);
    }
}

#[test]
fn set_and_textures_from_the_command_line() {
    if gpu().is_none() {
        return;
    }
    let shader = tmp("param.wgsl");
    std::fs::write(&shader, "// @param level: f32 = 0.5 range(0, 1)\nfn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(params.level, sample_nearest(tex1, vec2<f32>(0.1, 0.1)).r, 0.0, 1.0); }\n").unwrap();
    let out = tmp("param.png");
    let s = shader.to_str().unwrap();
    let o = rastertoy(&[
        "render",
        s,
        "--size",
        "16x16",
        "--mesh",
        "builtin:cube",
        "--set",
        "level=1",
        "--tex1",
        "builtin:white",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let px = image::open(&out).unwrap().to_rgba8().get_pixel(8, 8).0;
    assert_eq!(&px[..2], &[255, 255], "--set and --tex1 did not arrive: {px:?}");
    for (args, msg) in [
        (vec!["--set", "levl=1"], "this shader has: level"),
        (vec!["--set", "level=2"], "outside range(0, 1)"),
        (vec!["--tex0", "/no/such.png"], "cannot load texture"),
    ] {
        let mut a = vec!["render", s, "--size", "8x8", "-o", out.to_str().unwrap()];
        a.extend(args);
        let o = rastertoy(&a);
        assert_eq!(o.status.code(), Some(1));
        assert!(stderr(&o).contains(msg), "{}", stderr(&o));
    }
}

/// naga's own log lines (its validator logs what it rejects) stay out of the user's
/// terminal, and diagnostics piped to a file carry no colour codes.
#[test]
fn diagnostics_are_plain_when_piped() {
    let shader = tmp("return_vec3.wgsl");
    std::fs::write(
        &shader,
        "fn fragment(in: Fragment) -> vec4<f32> {\n    return in.normal;\n}\n",
    )
    .unwrap();
    let o = rastertoy(&["check", shader.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(!e.contains("naga::"), "naga's log reached stderr: {e}");
    assert!(!e.contains('\x1b'), "colour codes in piped output: {e:?}");
    assert!(e.contains("return_vec3.wgsl:2:12"), "{e}");
    assert!(e.contains("but this `return` gives `vec3<f32>`"), "{e}");
}

/// Mesh errors a learner meets: a missing file says why, another format says which
/// ones are read, and a path from the shader's `// rastertoy:` line says so. No GPU
/// needed: inputs are read before a device opens.
#[test]
fn mesh_errors_say_why_and_where_the_path_came_from() {
    let out = tmp("mesh-errors.png");
    let o = rastertoy(&[
        "render",
        "--mesh",
        "/no/such/folder/cow.obj",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("No such file or directory"), "{}", stderr(&o));
    let ply = tmp("bunny.ply");
    std::fs::write(&ply, "ply\nformat ascii 1.0\nend_header\n").unwrap();
    let o = rastertoy(&["render", "--mesh", ply.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("Wavefront OBJ"), "{}", stderr(&o));
    assert!(!stderr(&o).contains("no triangles"), "{}", stderr(&o));
    let shader = tmp("from-line.wgsl");
    std::fs::write(
        &shader,
        "// a shader\n// rastertoy: --mesh not-here.obj\nfn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(1.0); }\n",
    )
    .unwrap();
    let o = rastertoy(&["render", shader.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(
        e.contains("`not-here.obj` comes from the `// rastertoy:` line") && e.contains("(line 2)"),
        "{e}"
    );
}
