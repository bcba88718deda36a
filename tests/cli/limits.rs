//! What a shader file may not do: write through its `// rastertoy:` lines, loop past the
//! software driver's limit unwarned, nest calls until the memory goes, or load a mesh past
//! the memory budget.

use super::*;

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
        // check says the same, with the same status (it gave 1)
        let o = rastertoy(&["check", shader.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "check, {line}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("may set the scene only"),
            "check, {line}: {}",
            stderr(&o)
        );
        assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious", "{line}");
    }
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
    assert!(t0.elapsed() < patient(std::time::Duration::from_secs(20)));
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

/// A texture that would take more memory to decode than an address-space limit leaves
/// is refused with what it needs, not an abort in the allocator.
#[test]
fn a_texture_past_the_address_space_limit_is_refused() {
    let dir = tmp("texture-ulimit");
    std::fs::create_dir_all(&dir).unwrap();
    let png = dir.join("huge.png");
    // 12000×12000 of one colour: a small file, 550 MiB decoded, more with its mip chain
    let img = image::RgbaImage::from_pixel(12000, 12000, image::Rgba([9, 99, 199, 255]));
    img.save(&png).unwrap();
    drop(img);
    let o = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -v 2500000 && exec {} render --tex0 {} -o {}",
            env!("CARGO_BIN_EXE_rastertoy"),
            png.display(),
            dir.join("x.png").display()
        ))
        .output()
        .unwrap();
    let said = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{said}");
    assert!(said.contains("huge.png") && said.contains("ulimit -v"), "{said}");
    assert!(
        !said.contains("memory allocation") && !said.contains("panicked"),
        "{said}"
    );
}

/// `bench --json` never replaces a file that is not a bench report (checked before it
/// benches anything).
#[test]
fn bench_json_never_replaces_another_file() {
    let dir = tmp("bench-json");
    std::fs::create_dir_all(&dir).unwrap();
    let victim = dir.join("my.wgsl");
    std::fs::write(
        &victim,
        "fn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(1.0); }\n",
    )
    .unwrap();
    let o = rastertoy(&["bench", "--json", victim.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("is not a rastertoy bench report"), "{}", stderr(&o));
    assert!(std::fs::read_to_string(&victim).unwrap().starts_with("fn fragment"));
}
