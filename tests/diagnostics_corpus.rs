//! Diagnostics on the mistakes a user makes while typing: the corpus in
//! tests/fixtures/corpus (made by its generate.py), every predeclared name shadowed,
//! unfinished versions of every playground shader, and inputs too large to parse.

mod common;

use rastertoy::shader::Diagnostic;
use rastertoy::UserShader;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

fn caps() -> naga::valid::Capabilities {
    naga::valid::Capabilities::default()
}

/// What no diagnostic may say: a location in rastertoy's code, a plea to report, an
/// internal name, a Rust `Debug` type or an arena handle.
fn internal_spelling(d: &Diagnostic, source: &str) -> Option<String> {
    if d.file == "<prelude>" || d.file == "<rastertoy>" {
        return Some(format!("primary location in {}", d.file));
    }
    let mut texts = vec![d.message.clone(), d.label.clone()];
    texts.extend(d.notes.iter().cloned());
    texts.extend(d.secondary.iter().map(|l| l.text.clone()));
    for t in &texts {
        for bad in [
            "please report",
            "Vector {",
            "Scalar {",
            "Image {",
            "Atomic(",
            "Handle(",
            "kind: ",
            "width: ",
            "naga::",
            "Some(",
            "<prelude>",
        ] {
            if t.contains(bad) {
                return Some(format!("{bad:?} in {t:?}"));
            }
        }
        // rt_ names of ours (the user's own rt_ names, and the rule itself, may be quoted)
        for (i, _) in t.match_indices("rt_") {
            let word: String = t[i..]
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            if !source.contains(&word) && !t[..i].ends_with("starting with ") {
                return Some(format!("internal name {word:?} in {t:?}"));
            }
        }
        let b = t.as_bytes();
        for (i, _) in t.match_indices('[') {
            let digits = b[i + 1..].iter().take_while(|c| c.is_ascii_digit()).count();
            if digits > 0 && b.get(i + 1 + digits) == Some(&b']') && !source.contains(&t[i..i + digits + 2]) {
                return Some(format!("arena handle in {t:?}"));
            }
        }
    }
    None
}

fn corpus_files() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/corpus");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "wgsl"))
        .collect();
    files.sort();
    files
}

fn compose_file(path: &Path) -> (UserShader, Result<rastertoy::ShadingModule, Vec<Diagnostic>>) {
    let bytes = std::fs::read(path).unwrap();
    let name = path.file_name().unwrap().to_string_lossy().to_string();
    let user = UserShader::from_bytes(&name, &bytes).unwrap();
    let result = rastertoy::compose(&user, caps());
    (user, result)
}

/// Every corpus file: accepted when it should be, else its error at the expected
/// line:col of the user's file, in plain words.
#[test]
fn corpus_diagnostics_are_located_and_plain() {
    let files = corpus_files();
    assert!(files.len() >= 150, "the corpus has {} files", files.len());
    let mut failures = Vec::new();
    for path in &files {
        let (user, result) = compose_file(path);
        let expect = user
            .text
            .lines()
            .next()
            .unwrap_or("")
            .trim_start_matches("// expect: ")
            .to_string();
        match (expect.as_str(), result) {
            ("ok", Ok(_)) => {}
            ("ok", Err(d)) => failures.push(format!("{}: should be accepted, got:\n{}", user.name, d[0].render())),
            (_, Ok(_)) => failures.push(format!("{}: accepted, expected an error at {expect}", user.name)),
            (at, Err(d)) => {
                let got = format!("{}:{}", d[0].start.line, d[0].start.column);
                if d[0].file != user.name || got != at {
                    failures.push(format!(
                        "{}: expected {at}, got {}:{got}\n{}",
                        user.name,
                        d[0].file,
                        d[0].render()
                    ));
                }
                for x in &d {
                    if let Some(bad) = internal_spelling(x, &user.text) {
                        failures.push(format!("{}: {bad}\n{}", user.name, x.render()));
                    }
                }
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} files:\n\n{}",
        failures.len(),
        files.len(),
        failures.join("\n\n")
    );
}

/// Every predeclared name the prelude and rastertoy's stages use, declared again by the
/// user (as WGSL allows), leaves rastertoy's code working.
#[test]
fn every_predeclared_name_our_code_uses_can_be_shadowed() {
    let stages = [
        rastertoy::raster::wgsl::stages(rastertoy::Raster::Compute).code,
        rastertoy::raster::wgsl::stages(rastertoy::Raster::Hardware).code,
        rastertoy::shader::compose::PRELUDE.to_string(),
    ];
    let mut used: Vec<String> = Vec::new();
    for s in &stages {
        let (toks, _) = rastertoy::shader::lex::tokens(s);
        for t in toks {
            let w = t.text(s);
            if rastertoy::shader::predeclared::is_predeclared(w) && !used.iter().any(|u| u == w) {
                used.push(w.to_string());
            }
        }
    }
    assert!(used.len() > 40, "only {} predeclared names found", used.len());
    let mut failures = Vec::new();
    for name in &used {
        // the fragment avoids the name it shadows
        let (ty, ctor) = if matches!(name.as_str(), "vec4" | "f32") {
            ("vec4f", "vec4f")
        } else {
            ("vec4<f32>", "vec4<f32>")
        };
        let mut forms = vec![format!("const {name} = 2;\n")];
        if !matches!(name.as_str(), "i32" | "f32") {
            forms.push(format!("fn {name}(a: i32) -> i32 {{ return a; }}\n"));
        }
        for decl in forms {
            let text = format!("{decl}fn fragment(in: Fragment) -> {ty} {{ return {ctor}(0.5); }}\n");
            let user = UserShader::new("shadow.wgsl", text.clone());
            for raster in [rastertoy::Raster::Compute, rastertoy::Raster::Hardware] {
                let caps = caps() | naga::valid::Capabilities::PRIMITIVE_INDEX;
                if let Err(d) = rastertoy::raster::compose(&user, caps, raster) {
                    failures.push(format!("{raster:?}, {text}{}", d[0].render()));
                }
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// A user's `fn max` and `fn vec4` render, and rastertoy's own `max` still works.
#[test]
fn shadowed_names_render() {
    let Some(gpu) = common::gpu() else { return };
    let src = "fn max(a: f32, b: f32) -> f32 { return 0.25; }\n\
               fn vec4(x: f32) -> vec4f { return vec4f(x, max(x, 1.0), 0.0, 1.0); }\n\
               fn fragment(in: Fragment) -> vec4f { return vec4(1.0); }\n";
    let mesh = rastertoy::Mesh::load("builtin:cube").unwrap();
    let cam = rastertoy::CameraSpec::default().resolve(&mesh, 1.0);
    let out = common::render(
        &gpu,
        gpu.has_atomics64,
        &mesh,
        cam,
        (16, 16),
        Default::default(),
        &common::shader(src),
    );
    assert_eq!(out.image.get_pixel(8, 8).0, [255, 64, 0, 255]);
}

/// Valid corpus files render too (those that are accepted, a sample at small size).
#[test]
fn accepted_corpus_files_render() {
    let Some(gpu) = common::gpu() else { return };
    let mesh = rastertoy::Mesh::load("builtin:cube").unwrap();
    let cam = rastertoy::CameraSpec::default().resolve(&mesh, 1.0);
    let mut rendered = 0;
    for path in corpus_files() {
        let (user, result) = compose_file(&path);
        if result.is_err()
            || !["attr_", "directive_", "shadow_fn_max", "shadow_alias"]
                .iter()
                .any(|p| user.name.starts_with(p))
        {
            continue;
        }
        let out = common::render(&gpu, gpu.has_atomics64, &mesh, cam, (8, 8), Default::default(), &user);
        assert_ne!(out.image.get_pixel(4, 4).0, [0, 0, 0, 0], "{}", user.name);
        rendered += 1;
    }
    assert!(rendered >= 8, "only {rendered} rendered");
}

/// Every playground shader cut off at five points, as a live editor saves it while the
/// user types: no crash, no hang, and every error in the user's file in plain words.
#[test]
fn unfinished_playground_shaders_are_reported_in_the_users_file() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("playground");
    let mut count = 0;
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let path = e.path();
        if path.extension().is_none_or(|x| x != "wgsl" && x != "frag") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        // a GLSL file cut at every tenth of a line, too: naga's GLSL front end has no
        // panic on any of them (guarded, as the WGSL one is)
        let cuts = if path.extension().is_some_and(|x| x == "frag") {
            40
        } else {
            5
        };
        for k in 1..=cuts {
            let mut cut = text.len() * k / (cuts + 1);
            while !text.is_char_boundary(cut) {
                cut -= 1;
            }
            let user = UserShader::new(path.display().to_string(), text[..cut].to_string());
            let t0 = Instant::now();
            let result = rastertoy::compose(&user, caps());
            assert!(
                t0.elapsed() < Duration::from_secs(5),
                "{} cut at {cut}: {:?}",
                user.name,
                t0.elapsed()
            );
            if let Err(d) = result {
                for x in &d {
                    assert!(
                        x.file == user.name,
                        "{} cut at {cut}: primary in {}\n{}",
                        user.name,
                        x.file,
                        x.render()
                    );
                    if let Some(bad) = internal_spelling(x, &user.text) {
                        panic!("{} cut at {cut}: {bad}\n{}", user.name, x.render());
                    }
                }
            }
            count += 1;
        }
    }
    assert!(count >= 50, "{count} variants");
}

/// A 1M-term expression is refused plainly, and quickly.
#[test]
fn a_million_term_expression_is_refused_in_time() {
    let text = format!(
        "const c = {};\nfn fragment(in: Fragment) -> vec4<f32> {{ return vec4<f32>(1.0); }}\n",
        vec!["1"; 1_000_000].join("+")
    );
    assert!(text.len() < rastertoy::shader::MAX_SOURCE_BYTES);
    let user = UserShader::new("huge.wgsl", text);
    let t0 = Instant::now();
    let d = rastertoy::compose(&user, caps()).expect_err("a million terms");
    assert!(t0.elapsed() < Duration::from_secs(5), "took {:?}", t0.elapsed());
    assert_eq!(
        (d[0].file.as_str(), d[0].start.line, d[0].start.column),
        ("huge.wgsl", 1, 1)
    );
    assert!(d[0].message.contains("too long"), "{}", d[0].message);
    // the rendered snippet stays short
    assert!(d[0].render().len() < 2000, "{} bytes", d[0].render().len());
}

/// Many statements that are each short enough add up: a function of 100 000 operators,
/// or as many in module-scope consts, is refused quickly (naga's type inference takes
/// time that grows with the square of a scope's expressions: over 10 s for these).
#[test]
fn large_scopes_are_refused_in_time() {
    let lets: Vec<String> = (0..100)
        .map(|i| format!("    let c{i} = {};", vec!["in.uv.x"; 1000].join("+")))
        .collect();
    let consts: Vec<String> = (0..100)
        .map(|i| format!("const k{i} = {};", vec!["1.0"; 1000].join("+")))
        .collect();
    for (what, text, at) in [
        (
            "function",
            format!(
                "fn fragment(in: Fragment) -> vec4<f32> {{\n{}\n    return vec4<f32>(c0);\n}}\n",
                lets.join("\n")
            ),
            (1, 40),
        ),
        (
            "module scope",
            format!(
                "{}\nfn fragment(in: Fragment) -> vec4<f32> {{ return vec4<f32>(k0); }}\n",
                consts.join("\n")
            ),
            (11, 1),
        ),
    ] {
        let user = UserShader::new("big.wgsl", text);
        let t0 = Instant::now();
        let d = rastertoy::compose(&user, caps()).expect_err(what);
        assert!(t0.elapsed() < Duration::from_secs(5), "{what}: {:?}", t0.elapsed());
        assert_eq!((d[0].start.line, d[0].start.column), at, "{what}: {}", d[0].render());
        assert!(d[0].message.contains("more than 10000 operators"), "{}", d[0].message);
    }
}
