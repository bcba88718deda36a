//! Diagnostics point at the user's file, line and column; golden text for a few.
//! `RASTERTOY_UPDATE_GOLDEN=1 cargo test --release --test diagnostics` rewrites the goldens.

use rastertoy::shader::diagnostics::render_all;
use rastertoy::shader::Diagnostic;
use rastertoy::{compose, UserShader};
use std::path::Path;

fn diagnose(name: &str, text: &str) -> Vec<Diagnostic> {
    match compose(&UserShader::new(name, text), naga::valid::Capabilities::default()) {
        Ok(_) => panic!("{name} should not compose"),
        Err(d) => d,
    }
}

fn diagnose_file(path: &str) -> Vec<Diagnostic> {
    let user = UserShader::load(Path::new(path)).unwrap();
    match compose(&user, naga::valid::Capabilities::default()) {
        Ok(_) => panic!("{path} should not compose"),
        Err(d) => d,
    }
}

fn golden(name: &str, actual: &str) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden/diagnostics")
        .join(format!("{name}.txt"));
    if std::env::var("RASTERTOY_UPDATE_GOLDEN").is_ok_and(|v| v == "1") {
        std::fs::write(&path, actual).unwrap();
        return;
    }
    let want = std::fs::read_to_string(&path)
        .unwrap_or_else(|_| panic!("no golden {}; run with RASTERTOY_UPDATE_GOLDEN=1", path.display()));
    assert_eq!(
        actual, want,
        "diagnostic text changed (RASTERTOY_UPDATE_GOLDEN=1 to accept)"
    );
}

fn at(d: &Diagnostic) -> (String, usize, usize) {
    (d.file.clone(), d.start.line, d.start.column)
}

/// The acceptance example: a typo at line 12, column 9 of playground/default.wgsl.
#[test]
fn typo_in_default_shader_is_located() {
    let text = include_str!("../playground/default.wgsl");
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    assert!(
        lines[11].len() > 9,
        "line 12 of default.wgsl is too short for this test"
    );
    for typo in ['@', '#', '$'] {
        let mut l = lines[11].clone();
        l.replace_range(8..9, &typo.to_string());
        let saved = std::mem::replace(&mut lines[11], l);
        let d = diagnose("playground/default.wgsl", &lines.join("\n"));
        assert_eq!(
            at(&d[0]),
            ("playground/default.wgsl".into(), 12, 9),
            "typo {typo:?}: {}",
            render_all(&d)
        );
        lines[11] = saved;
    }
    // an unknown identifier is reported where it stands
    let bad = text.replace("globals.ambient.rgb;", "globals.ambiant.rgb;");
    let d = diagnose("playground/default.wgsl", &bad);
    let col = lines[11].find("ambient").unwrap() + 1;
    assert_eq!(
        at(&d[0]),
        ("playground/default.wgsl".into(), 12, col),
        "{}",
        render_all(&d)
    );
}

#[test]
fn type_error_golden() {
    let d = diagnose(
        "shaders/type.wgsl",
        "fn fragment(in: Fragment) -> vec4<f32> {\n    let x: f32 = in.uv;\n    return vec4<f32>(x);\n}\n",
    );
    assert_eq!(at(&d[0]), ("shaders/type.wgsl".into(), 2, 9));
    assert!(
        d[0].message.contains("vec2<f32>"),
        "type names must be readable: {}",
        d[0].message
    );
    golden("type_error", &render_all(&d));
}

#[test]
fn error_in_included_file_is_reported_there() {
    let d = diagnose_file("tests/fixtures/shaders/broken_include.wgsl");
    assert_eq!(
        at(&d[0]),
        ("tests/fixtures/shaders/lib/broken.wgsl".into(), 4, 9),
        "{}",
        render_all(&d)
    );
    golden("included_error", &render_all(&d));
}

#[test]
fn includes_compose() {
    let user = UserShader::load(Path::new("tests/fixtures/shaders/uses_include.wgsl")).unwrap();
    let m = compose(&user, naga::valid::Capabilities::default()).unwrap_or_else(|d| panic!("{}", render_all(&d)));
    let names: Vec<&str> = m.composition.files.iter().map(|f| f.name.as_str()).collect();
    assert!(names.contains(&"tests/fixtures/shaders/lib/helpers.wgsl"), "{names:?}");
}

#[test]
fn include_cycles_are_detected() {
    let d = diagnose_file("tests/fixtures/shaders/cycle_a.wgsl");
    assert!(d[0].message.contains("#include cycle"), "{}", render_all(&d));
    assert_eq!(d[0].start.line, 1);
}

#[test]
fn missing_include_is_located() {
    let d = diagnose(
        "shaders/m.wgsl",
        "\n#include \"no/such/file.wgsl\"\nfn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(1.0); }\n",
    );
    assert_eq!(at(&d[0]), ("shaders/m.wgsl".into(), 2, 1));
    assert!(d[0].message.contains("cannot include"));
}

#[test]
fn prelude_clash_is_plain_and_blames_the_user() {
    let d = diagnose(
        "clash.wgsl",
        "fn lambert(a: f32) -> f32 { return a; }\nfn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(1.0); }\n",
    );
    assert_eq!(at(&d[0]), ("clash.wgsl".into(), 1, 4));
    assert!(
        d[0].message.contains("already defined by the rastertoy prelude"),
        "{}",
        d[0].message
    );
    let d = diagnose(
        "clash.wgsl",
        "var<private> rt_params: f32;\nfn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(1.0); }\n",
    );
    assert_eq!(at(&d[0]).0, "clash.wgsl");
    assert!(d[0].message.contains("reserved"), "{}", d[0].message);
}

/// Hints that misled (issue 28): a field of `globals` is suggested among the fields,
/// not a type; WGSL's own `saturate` works on vectors (the prelude's f32-only one hid
/// it); a constant named like a hook is told it is a hook's name, not a reserved one.
#[test]
fn hints_name_what_is_meant() {
    let d = diagnose(
        "light.wgsl",
        "fn fragment(in: Fragment) -> vec4<f32> {\n    let l = globals.light.direction;\n    return vec4<f32>(l, 1.0);\n}\n",
    );
    assert_eq!(at(&d[0]), ("light.wgsl".into(), 2, 21));
    assert!(
        d[0].notes
            .iter()
            .any(|n| n.contains("`lights`") && n.contains("globals.lights[0]")),
        "{:?}",
        d[0].notes
    );
    assert!(!d[0].notes.iter().any(|n| n.contains("`Light`")), "{:?}", d[0].notes);
    let ok = compose(
        &UserShader::new(
            "sat.wgsl",
            "fn fragment(in: Fragment) -> vec4<f32> {\n    return vec4<f32>(saturate(in.normal), saturate(0.5));\n}\n",
        ),
        naga::valid::Capabilities::default(),
    );
    assert!(ok.is_ok(), "{}", ok.err().map(|d| render_all(&d)).unwrap_or_default());
    let d = diagnose(
        "bg.wgsl",
        "const background = vec4<f32>(0.1, 0.2, 0.3, 1.0);\nfn fragment(in: Fragment) -> vec4<f32> {\n    return background;\n}\n",
    );
    assert_eq!(at(&d[0]), ("bg.wgsl".into(), 1, 7));
    assert!(
        d[0].message.contains("a hook") && d[0].message.contains("fn background(pixel: vec2<f32>) -> vec4<f32>"),
        "{}",
        d[0].message
    );
    assert!(!d[0].message.contains("rt_"), "{}", d[0].message);
}

#[test]
fn entry_contract_is_checked_up_front() {
    let d = diagnose(
        "e.wgsl",
        "fn frag(in: Fragment) -> vec4<f32> { return vec4<f32>(1.0); }\n",
    );
    assert!(d[0].message.contains("no `fragment` function"), "{}", d[0].message);
    let d = diagnose(
        "e.wgsl",
        "fn fragment(in: Fragment) -> vec3<f32> { return vec3<f32>(1.0); }\n",
    );
    assert!(
        d[0].message
            .contains("must be `fn fragment(in: Fragment) -> vec4<f32>`"),
        "{}",
        d[0].message
    );
    assert_eq!(at(&d[0]), ("e.wgsl".into(), 1, 4));
    let d = diagnose("e.wgsl", "fn vertex(p: vec3<f32>) -> vec4<f32> { return vec4<f32>(p, 1.0); }\nfn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(1.0); }\n");
    assert!(d[0].message.contains("`vertex` must be"), "{}", d[0].message);
    golden(
        "wrong_signature",
        &render_all(&diagnose(
            "e.wgsl",
            "fn fragment(in: Fragment) -> vec3<f32> { return vec3<f32>(1.0); }\n",
        )),
    );
}

#[test]
fn implicit_derivatives_get_a_plain_message() {
    let d = diagnose(
        "d.wgsl",
        "fn fragment(in: Fragment) -> vec4<f32> {\n    return textureSample(tex0, trilinear_sampler, in.uv);\n}\n",
    );
    assert_eq!(at(&d[0]), ("d.wgsl".into(), 2, 12));
    assert!(d[0].notes.iter().any(|n| n.contains("sample_trilinear")));
    // a comment mentioning it is fine
    compose(
        &UserShader::new(
            "ok.wgsl",
            "// no textureSample( here\nfn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(1.0); }\n",
        ),
        naga::valid::Capabilities::default(),
    )
    .unwrap();
}

#[test]
fn validation_errors_are_readable_and_located() {
    let d = diagnose("v.wgsl", "fn fragment(in: Fragment) -> vec4<f32> {\n    var a: array<f32, 4>;\n    let i = 5;\n    return vec4<f32>(a[i]);\n}\n");
    assert_eq!(at(&d[0]), ("v.wgsl".into(), 4, 22), "{}", render_all(&d));
    assert!(!d[0].message.contains("Function ["), "{}", d[0].message);
}

#[test]
fn param_errors_are_located() {
    let d = diagnose("p.wgsl", "// @param gloss: f32 = 500 range(1, 256)\nfn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(params.gloss); }\n");
    assert_eq!(at(&d[0]), ("p.wgsl".into(), 1, 1));
    assert!(d[0].message.contains("outside range"));
}

#[test]
fn hostile_inputs_give_errors() {
    let nested = format!(
        "fn fragment(in: Fragment) -> vec4<f32> {{ let x = {}1.0{}; return vec4<f32>(x); }}",
        "(".repeat(10_000),
        ")".repeat(10_000)
    );
    let d = diagnose("nested.wgsl", &nested);
    assert_eq!(d[0].file, "nested.wgsl");
    let unbalanced = format!(
        "fn fragment(in: Fragment) -> vec4<f32> {{ let x = {}",
        "(".repeat(10_000)
    );
    assert!(!diagnose("open.wgsl", &unbalanced).is_empty());
    let big = vec![b'/'; 50 << 20];
    assert!(UserShader::from_bytes("big.wgsl", &big)
        .unwrap_err()
        .message
        .contains("limited to"));
    let nul = UserShader::from_bytes("nul.wgsl", b"fn fragment() {\0}").unwrap_err();
    assert_eq!((nul.start.line, nul.start.column), (1, 16));
    let utf = UserShader::from_bytes("utf.wgsl", b"// ok\n// \xff\n").unwrap_err();
    assert!(utf.message.contains("UTF-8"));
    assert_eq!(utf.start.line, 2);
}

/// An `#include` reads shader sources in the shader's folder and below, and in the
/// folders `--include-dir` names; anything else (an absolute path, a `..` out of the
/// folder, a link out of it, a file that is not a shader source) is refused at the
/// `#include` line, and no line of it is quoted.
#[test]
fn includes_stay_in_the_shader_folder() {
    let root = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("includes-confined");
    let _ = std::fs::remove_dir_all(&root);
    let (shaders, lib) = (root.join("shaders"), root.join("lib"));
    std::fs::create_dir_all(shaders.join("sub")).unwrap();
    std::fs::create_dir_all(&lib).unwrap();
    let helper = "fn helper() -> f32 { return 0.5; }\n";
    std::fs::write(shaders.join("sub/inside.wgsl"), helper).unwrap();
    std::fs::write(lib.join("outside.wgsl"), helper).unwrap();
    std::fs::write(shaders.join("notes.txt"), "secret words, not wgsl\n").unwrap();
    #[cfg(unix)]
    std::os::unix::fs::symlink(lib.join("outside.wgsl"), shaders.join("link.wgsl")).unwrap();
    let body = "fn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(helper()); }\n";
    let shader = |include: &str| {
        let p = shaders.join("s.wgsl");
        std::fs::write(&p, format!("#include \"{include}\"\n{body}")).unwrap();
        UserShader::load(&p).unwrap()
    };
    let caps = naga::valid::Capabilities::default;
    assert!(compose(&shader("sub/inside.wgsl"), caps()).is_ok(), "a folder below");
    for (include, says) in [
        ("/etc/passwd", "outside the shader's folder"),
        ("../lib/outside.wgsl", "outside the shader's folder"),
        ("link.wgsl", "outside the shader's folder"),
        ("notes.txt", "not a shader source"),
    ] {
        let d = compose(&shader(include), caps()).expect_err(include);
        let text = render_all(&d);
        assert_eq!(d[0].start.line, 1, "{include}: {text}");
        assert!(d[0].message.contains(says), "{include}: {text}");
        assert!(
            !text.contains("root:") && !text.contains("secret words"),
            "{include} is quoted: {text}"
        );
    }
    // --include-dir lets it read the other folder
    let mut user = shader("../lib/outside.wgsl");
    user.include_dirs = vec![lib.clone()];
    compose(&user, caps()).unwrap_or_else(|d| panic!("{}", render_all(&d)));
    // and check says so on the command line
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_rastertoy"))
        .args(["check", shaders.join("s.wgsl").to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_rastertoy"))
        .args([
            "check",
            "--include-dir",
            lib.to_str().unwrap(),
            shaders.join("s.wgsl").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}
