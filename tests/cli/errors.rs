//! Bad input gets a clear error at its place, never a panic: shaders, meshes, scene values,
//! files that are not files, `check` and its JSON.

use super::*;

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
        e.contains("`--mesh not-here.obj` comes from the `// rastertoy:` line") && e.contains("(line 2)"),
        "{e}"
    );
}

/// What a `// rastertoy:` line sets wrong is said to come from that line, by `render`
/// and by `check` (which used to say "ok"): a missing mesh, a mistyped built-in, the eye
/// on the target. An option the command line gives again is not blamed on the line.
#[test]
fn scene_errors_from_a_shader_line_say_so() {
    let out = tmp("line-scene.png");
    for (line, says, blamed) in [
        (
            "--mesh not-here.obj",
            "not-here.obj",
            "`--mesh not-here.obj` comes from",
        ),
        (
            "--mesh builtin:spott",
            "unknown built-in mesh \"spott\"",
            "`--mesh builtin:spott` comes from",
        ),
        (
            "--eye 0,0,3 --target 0,0,3",
            "the same point",
            "`--eye 0,0,3 --target 0,0,3` come from",
        ),
    ] {
        let shader = tmp("line-scene.wgsl");
        std::fs::write(
            &shader,
            format!("// a shader\n// rastertoy: {line}\nfn fragment(in: Fragment) -> vec4<f32> {{ return vec4<f32>(1.0); }}\n"),
        )
        .unwrap();
        let o = rastertoy(&["render", shader.to_str().unwrap(), "-o", out.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(1), "{line}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(
            e.contains(says) && e.contains(blamed) && e.contains("(line 2)"),
            "{line}: {e}"
        );
        let o = rastertoy(&["check", shader.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(1), "check, {line}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(
            e.contains(says) && e.contains("line-scene.wgsl:2: the `// rastertoy:` line"),
            "check, {line}: {e}"
        );
    }
    // the command line's own --eye is the one used, and the error is not the line's
    let o = rastertoy(&[
        "render",
        tmp("line-scene.wgsl").to_str().unwrap(),
        "--eye",
        "0,0,3",
        "-o",
        out.to_str().unwrap(),
    ]);
    let e = stderr(&o);
    assert!(
        e.contains("the same point") && e.contains("`--target 0,0,3` comes from"),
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
            t0.elapsed() < patient(std::time::Duration::from_secs(20)),
            "{args:?} took {:?}",
            t0.elapsed()
        );
    }
}

/// `check` refuses what `render` would: a bad value or a writing option in a
/// `// rastertoy:` line, and `// @param`s past the 64 KiB of a uniform binding (at the
/// declaration that overflows). No GPU needed.
#[test]
fn check_refuses_what_render_would() {
    let body = "fn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(1.0); }\n";
    let many: String = (0..4100).map(|i| format!("// @param p{i}: vec4f = 1\n")).collect();
    // a refused line is a usage error (2), as render and run say; a shader error is 1
    for (name, text, says, status) in [
        (
            "bad-value.wgsl",
            format!("// rastertoy: --fov abc\n{body}"),
            "bad-value.wgsl:1: the `// rastertoy:` line: invalid value 'abc'",
            2,
        ),
        (
            "writes.wgsl",
            format!("// x\n// rastertoy: --output x.png\n{body}"),
            "writes.wgsl:2: a `// rastertoy:` line may set the scene only",
            2,
        ),
        ("many-params.wgsl", format!("{many}{body}"), "`p4096` does not fit", 1),
    ] {
        let f = tmp(name);
        std::fs::write(&f, text).unwrap();
        let o = rastertoy(&["check", f.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(status), "{name}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{name}: {}", stderr(&o));
    }
    let o = rastertoy(&["check", tmp("many-params.wgsl").to_str().unwrap()]);
    assert!(stderr(&o).contains("many-params.wgsl:4097:1"), "{}", stderr(&o));
}
