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

/// Scene values that make no picture are refused with the valid range, by every
/// command (they share one check): a field of view of 0 or 180°, the eye on the target,
/// an up along the view, a far plane at infinity, a NaN time, a size past the adapter.
#[test]
fn scene_values_that_make_no_picture_are_refused() {
    if gpu().is_none() {
        return;
    }
    let out = tmp("refused.png");
    let _ = std::fs::remove_file(&out);
    for (args, says) in [
        (&["--fov", "0"][..], "between 0 and 180"),
        (&["--fov", "180"], "between 0 and 180"),
        (&["--fov", "NaN"], "between 0 and 180"),
        (&["--eye", "1,2,3", "--target", "1,2,3"], "the same point"),
        (
            &["--eye", "0,0,5", "--target", "0,0,0", "--up", "0,0,1"],
            "parallel to the view direction",
        ),
        (&["--far", "inf"], "both finite"),
        (&["--near", "10", "--far", "1"], "0 < near < far"),
        (&["--time", "nan"], "finite number of seconds"),
        // past one render: a poster in tiles, of one panel only
        (&["--size", "8194x4096", "--visibility", "both"], "draws one panel"),
    ] {
        let mut a = vec!["render", "-o", out.to_str().unwrap()];
        a.extend_from_slice(args);
        let o = rastertoy(&a);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("Validation Error"), "{args:?}: {}", stderr(&o));
        assert!(!out.exists(), "{args:?} wrote an image");
    }
}

/// Inputs that are not regular files, or too large, are refused by name, at once and
/// without reading them whole: a device as a shader, an include, a mesh; a FIFO with no
/// writer; random bytes as a JPEG; an image wider than the largest texture.
#[test]
fn inputs_that_are_not_files_or_too_large_are_refused_quickly() {
    let out = tmp("inputs.png");
    let out = out.to_str().unwrap();
    let include = tmp("include-zero.wgsl");
    std::fs::write(
        &include,
        "fn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(1.0); }\n#include \"/dev/zero\"\n",
    )
    .unwrap();
    let fifo = tmp("no-writer.wgsl");
    let _ = std::fs::remove_file(&fifo);
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let noise = tmp("noise.jpg");
    std::fs::write(
        &noise,
        (0..200_000u32)
            .map(|i| (i.wrapping_mul(2654435761) >> 24) as u8)
            .collect::<Vec<_>>(),
    )
    .unwrap();
    let wide = tmp("wide.png");
    image::GrayImage::new(16385, 1).save(&wide).unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["check", "/dev/zero"], "not a regular file (a device)"),
        (vec!["check", include.to_str().unwrap()], "cannot include /dev/zero"),
        (vec!["check", fifo.to_str().unwrap()], "not a regular file (a FIFO)"),
        (
            vec!["render", "--mesh", "/dev/zero", "-o", out],
            "not a regular file (a device)",
        ),
        (
            vec!["render", "--tex0", noise.to_str().unwrap(), "-o", out],
            "cannot load texture",
        ),
        (
            vec!["render", "--tex0", wide.to_str().unwrap(), "-o", out],
            "up to 16384×16384",
        ),
    ];
    for (args, says) in cases {
        let t0 = std::time::Instant::now();
        let o = rastertoy(&args);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"), "{args:?}: {}", stderr(&o));
        assert!(
            t0.elapsed() < std::time::Duration::from_secs(20),
            "{args:?} took {:?}",
            t0.elapsed()
        );
    }
}

/// A `// rastertoy:` line may set the scene only: a shared shader file cannot choose
/// where `render` writes, or make it write many files (docs/shader-api.md).
#[test]
fn a_shader_files_default_arguments_cannot_write_anywhere() {
    let victim = tmp("precious.txt");
    std::fs::write(&victim, "precious").unwrap();
    for line in [
        format!("-o {}", victim.display()),
        format!("--output={}", victim.display()),
        "--frames 1000".to_string(),
        format!("--screenshot {}", victim.display()),
        format!("{}", victim.display()),
    ] {
        let shader = tmp("hostile.wgsl");
        std::fs::write(
            &shader,
            format!("// rastertoy: --mesh builtin:cube {line}\nfn fragment(in: Fragment) -> vec4<f32> {{ return vec4<f32>(1.0); }}\n"),
        )
        .unwrap();
        let o = rastertoy(&[
            "render",
            shader.to_str().unwrap(),
            "-o",
            tmp("hostile.png").to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(2), "{line}: {}", stderr(&o));
        assert!(stderr(&o).contains("may set the scene only"), "{line}: {}", stderr(&o));
        assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious", "{line}");
    }
}

/// Output files: a format rastertoy cannot write is refused before the existing file is
/// touched; a .jpg is written as JPEG; a missing folder is named; a failed write leaves
/// neither a partial file nor a temporary one.
#[test]
fn outputs_never_clobber_or_leave_partial_files() {
    let dir = tmp("outputs");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let keep = dir.join("keep.bmp");
    std::fs::write(&keep, "precious").unwrap();
    let o = rastertoy(&["render", "-o", keep.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("the output's extension says what to write: .png or .jpg"),
        "{}",
        stderr(&o)
    );
    assert_eq!(std::fs::read_to_string(&keep).unwrap(), "precious");
    // the window's --screenshot too, before any window opens
    let o = rastertoy(&["run", "--screenshot", keep.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("not .bmp"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&keep).unwrap(), "precious");
    let o = rastertoy(&["render", "-o", dir.join("no/such/folder/x.png").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("does not exist"), "{}", stderr(&o));
    if gpu().is_none() {
        return;
    }
    let jpg = dir.join("shot.jpg");
    std::fs::write(&jpg, "precious").unwrap();
    let o = rastertoy(&["render", "--size", "64x48", "-o", jpg.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = image::open(&jpg).expect("a JPEG");
    assert_eq!((img.width(), img.height()), (64, 48));
    // the name is a folder: the write fails, the folder stays, no temporary file is left
    let taken = dir.join("taken.png");
    std::fs::create_dir_all(taken.join("inside")).unwrap();
    let o = rastertoy(&["render", "--size", "64x48", "-o", taken.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(taken.join("inside").is_dir());
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect();
    assert!(left.is_empty(), "temporary files left: {left:?}");
}

/// `check` refuses what `render` would: a bad value or a writing option in a
/// `// rastertoy:` line, and `// @param`s past the 64 KiB of a uniform binding (at the
/// declaration that overflows). No GPU needed.
#[test]
fn check_refuses_what_render_would() {
    let body = "fn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(1.0); }\n";
    let many: String = (0..4100).map(|i| format!("// @param p{i}: vec4f = 1\n")).collect();
    for (name, text, says) in [
        (
            "bad-value.wgsl",
            format!("// rastertoy: --fov abc\n{body}"),
            "bad-value.wgsl:1: the `// rastertoy:` line: invalid value 'abc'",
        ),
        (
            "writes.wgsl",
            format!("// x\n// rastertoy: --output x.png\n{body}"),
            "writes.wgsl:2: a `// rastertoy:` line may set the scene only",
        ),
        ("many-params.wgsl", format!("{many}{body}"), "`p4096` does not fit"),
    ] {
        let f = tmp(name);
        std::fs::write(&f, text).unwrap();
        let o = rastertoy(&["check", f.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(1), "{name}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{name}: {}", stderr(&o));
    }
    let o = rastertoy(&["check", tmp("many-params.wgsl").to_str().unwrap()]);
    assert!(stderr(&o).contains("many-params.wgsl:4097:1"), "{}", stderr(&o));
}

/// A shader that takes minutes (lavapipe compiles this private array for over 5
/// minutes) says it is still at it, and `--timeout` ends `render` with the stage named
/// and status 124.
#[test]
fn render_says_what_takes_long_and_times_out() {
    if gpu().is_none() {
        return;
    }
    let slow = tmp("slow-compile.wgsl");
    std::fs::write(
        &slow,
        "var<private> big: array<vec4<f32>, 1024>;\n\
         fn fragment(in: Fragment) -> vec4<f32> { big[u32(in.pixel.x)] = vec4<f32>(1.0); return big[u32(in.pixel.y)]; }\n",
    )
    .unwrap();
    let t0 = std::time::Instant::now();
    let o = rastertoy(&[
        "render",
        slow.to_str().unwrap(),
        "--size",
        "8x8",
        "--timeout",
        "6",
        "-o",
        tmp("slow.png").to_str().unwrap(),
    ]);
    let took = t0.elapsed();
    assert_eq!(o.status.code(), Some(124), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("still rendering frame 0"), "{e}");
    assert!(e.contains("--timeout 6 s ran out while rendering frame 0"), "{e}");
    assert!(took < std::time::Duration::from_secs(15), "took {took:?}");
}

/// lavapipe ends every loop after 65535 iterations (Mesa's gallivm loop limiter): a
/// loop with a literal bound past it gets a warning from `check`, and from `render` on
/// that driver, where the sum of a million ones is exactly 65535.
#[test]
fn loops_past_the_software_drivers_limit_are_warned_of() {
    let f = tmp("long-loop.wgsl");
    std::fs::write(
        &f,
        "fn fragment(in: Fragment) -> vec4<f32> {\n    var s = 0.0;\n    \
         for (var i = 0u; i < 1000000u; i++) { s += 1.0; }\n    return vec4<f32>(s / 1000000.0, 0.0, 0.0, 1.0);\n}\n",
    )
    .unwrap();
    let o = rastertoy(&["check", f.to_str().unwrap()]);
    assert!(o.status.success());
    assert!(
        stderr(&o).contains("long-loop.wgsl:3:26") && stderr(&o).contains("after 65535 iterations"),
        "{}",
        stderr(&o)
    );
    let Some(g) = gpu() else { return };
    if !g.info.name.contains("llvmpipe") {
        return;
    }
    let out = tmp("long-loop.png");
    let o = rastertoy(&[
        "render",
        f.to_str().unwrap(),
        "--size",
        "8x8",
        "--mesh",
        "builtin:plane",
        "--eye",
        "0,2,0.01",
        "--target",
        "0,0,0",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("after 65535 iterations"), "{}", stderr(&o));
    let px = image::open(&out).unwrap().to_rgba8().get_pixel(4, 4).0;
    assert_eq!(
        px[0],
        (65535.0f64 / 1e6 * 255.0).round() as u8,
        "the loop ran other than 65535 times: {px:?}"
    );
}

/// A chain of nested calls: drivers copy every call into its caller, so 3000 of them
/// grew lavapipe past 7 GB. rastertoy refuses it at the source, which a run under a
/// 4 GB address-space limit proves (setrlimit through the shell's ulimit, in a child);
/// a chain of 200 still renders under the same limit.
#[test]
fn a_chain_of_nested_calls_is_refused_before_it_eats_the_memory() {
    let chain = |n: usize| {
        let mut s: String = (0..n)
            .map(|i| format!("fn g{i}(x: f32) -> f32 {{ return g{}(x * 1.0001) + 1.0; }}\n", i + 1))
            .collect();
        s.push_str(&format!("fn g{n}(x: f32) -> f32 {{ return x; }}\n"));
        s.push_str(&format!(
            "fn fragment(in: Fragment) -> vec4<f32> {{ return vec4<f32>(g0(in.uv.x) / {n}.0); }}\n"
        ));
        let f = tmp(&format!("chain-{n}.wgsl"));
        std::fs::write(&f, s).unwrap();
        f
    };
    let limited = |args: &str| {
        Command::new("sh")
            .arg("-c")
            .arg(format!(
                "ulimit -v 4000000 && exec {} {args}",
                env!("CARGO_BIN_EXE_rastertoy")
            ))
            .output()
            .unwrap()
    };
    let long = chain(3000);
    let o = limited(&format!("check {}", long.display()));
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("too large for a GPU driver to compile"),
        "{}",
        stderr(&o)
    );
    assert!(stderr(&o).contains("chain of 3001 nested calls"), "{}", stderr(&o));
    if gpu().is_none() {
        return;
    }
    let out = tmp("chain.png");
    let t0 = std::time::Instant::now();
    let o = limited(&format!("render {} --size 8x8 -o {}", long.display(), out.display()));
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("too large for a GPU driver to compile"),
        "{}",
        stderr(&o)
    );
    assert!(t0.elapsed() < std::time::Duration::from_secs(20));
    let short = chain(200);
    let o = limited(&format!("render {} --size 8x8 -o {}", short.display(), out.display()));
    assert!(o.status.success(), "{}", stderr(&o));
}

/// A mesh past the GPU memory rastertoy may use (`RASTERTOY_GPU_MEMORY_MB`, or half the
/// machine's free memory on a CPU adapter) is refused before anything is built, with the
/// memory it needs; a mesh past one storage binding is not refused (it is drawn in parts).
#[test]
fn a_mesh_past_the_memory_budget_is_refused_with_what_it_needs() {
    if gpu().is_none() {
        return;
    }
    let out = tmp("budget.png");
    let with_budget = |mb: &str| {
        Command::new(env!("CARGO_BIN_EXE_rastertoy"))
            .args([
                "render",
                "--mesh",
                "builtin:sphere:400",
                "--size",
                "32x32",
                "-o",
                out.to_str().unwrap(),
            ])
            .env("RASTERTOY_GPU_MEMORY_MB", mb)
            .output()
            .unwrap()
    };
    let o = with_budget("10");
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("MiB of GPU memory") && e.contains("10 MiB (RASTERTOY_GPU_MEMORY_MB)"),
        "{e}"
    );
    // the same mesh within the budget renders
    let o = with_budget("100");
    assert!(o.status.success(), "{}", stderr(&o));
}

/// The built-ins' caps in --help are what renders: each largest N renders (meshes past
/// a binding in parts) and N + 1 is refused with the range.
#[test]
fn every_builtins_largest_size_renders_and_one_more_is_refused() {
    if gpu().is_none() {
        return;
    }
    let out = tmp("largest.png");
    for (name, max) in [("sphere", 4096), ("plane", 2048), ("torus", 2048), ("icosphere", 8)] {
        let mesh = format!("builtin:{name}:{max}");
        let o = rastertoy(&[
            "render",
            "--mesh",
            &mesh,
            "--size",
            "32x24",
            "-o",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{mesh}: {}", stderr(&o));
        let past = format!("builtin:{name}:{}", max + 1);
        let o = rastertoy(&[
            "render",
            "--mesh",
            &past,
            "--size",
            "32x24",
            "-o",
            out.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(1), "{past}: {}", stderr(&o));
        assert!(stderr(&o).contains(&format!("1..={max}")), "{past}: {}", stderr(&o));
    }
}
