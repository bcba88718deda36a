//! GLSL fragment files in the lecture notes' style: each one draws, byte for byte, what
//! its WGSL twin draws (the inputs, the scene's uniforms, parameters, textures, both
//! GLSL spellings), and its mistakes are reported at the user's GLSL line and column.

mod common;

use common::*;
use rastertoy::shader::Diagnostic;
use rastertoy::{Session, SessionSpec, UserShader};
use std::path::PathBuf;

fn file(name: &str, text: &str) -> PathBuf {
    // a folder of its own per file: the tests run side by side
    static N: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let k = N.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
    let dir = fresh_dir("glsl", &format!("{k}"));
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// `shader` rendered as `render` would, with the scene `spec` sets.
fn image(shader: &PathBuf, spec: &SessionSpec) -> image::RgbaImage {
    let gpu = gpu().unwrap();
    let spec = SessionSpec {
        shader: Some(shader.clone()),
        ..spec.clone()
    };
    let mut s = Session::open(gpu, &spec).unwrap_or_else(|e| panic!("{}: {e}", shader.display()));
    let f = s.frame(3, 30.0);
    s.render_image(&f).unwrap()
}

fn scene() -> SessionSpec {
    SessionSpec {
        size: (64, 48),
        mesh: "builtin:sphere:24".into(),
        textures: [Some("builtin:uv-grid".into()), None, None, None],
        ..Default::default()
    }
}

fn errors(name: &str, text: &str) -> Vec<Diagnostic> {
    let caps = naga::valid::Capabilities::all();
    match rastertoy::compose(&UserShader::new(name, text), caps) {
        Ok(_) => panic!("{name} compiled"),
        Err(d) => d,
    }
}

fn assert_twins(glsl: &str, wgsl: &str, spec: &SessionSpec) {
    let (g, w) = (file("twin.frag", glsl), file("twin.wgsl", wgsl));
    let (a, b) = (image(&g, spec), image(&w, spec));
    if a != b {
        save_failure("glsl-twin", &a);
        save_failure("wgsl-twin", &b);
    }
    assert!(a == b, "the GLSL file and its WGSL twin differ:\n{glsl}");
    let lit = a
        .pixels()
        .filter(|p| p.0[..3] != b.pixels().next().unwrap().0[..3])
        .count();
    assert!(lit > 100, "a blank picture: {glsl}");
}

/// The notes' diffuse shader (playground/diffuse.frag, its bug fixed) is the texture
/// times Lambert's cosine of `lightDir`, the direction from the first light.
#[test]
fn the_notes_diffuse_shader_draws_what_its_wgsl_twin_draws() {
    if gpu().is_none() {
        return;
    }
    let glsl = std::fs::read_to_string(playground_file("diffuse.frag")).unwrap();
    let wgsl = "fn fragment(in: Fragment) -> vec4<f32> {\n\
                let light_dir = normalize(in.world_position - globals.lights[0].position.xyz);\n\
                var kd = sample_filtered(tex0, in).rgb;\n\
                kd *= clamp(dot(-light_dir, in.normal), 0.0, 1.0);\n\
                return vec4<f32>(kd, 1.0);\n}\n";
    assert_twins(&glsl, wgsl, &scene());
    // on the notes' own mesh and texture, when the corpus is here
    let Some(corpus) = std::env::var_os("RASTERTOY_MESH_CORPUS").map(PathBuf::from) else {
        skip("the notes' shader on spot: RASTERTOY_MESH_CORPUS is not set");
        return;
    };
    let spot = SessionSpec {
        size: (96, 72),
        mesh: corpus.join("spot/spot_triangulated.obj").display().to_string(),
        textures: [
            Some(corpus.join("spot/spot_texture.png").display().to_string()),
            None,
            None,
            None,
        ],
        ..Default::default()
    };
    assert_twins(&glsl, wgsl, &spot);
}

/// As the notes print it, `kd = texture2D(myTexture, uv);` assigns a vec4 to a vec3: the
/// error is at that line and column, in a student's words.
#[test]
fn the_notes_example_as_printed_fails_at_its_line() {
    let ours = std::fs::read_to_string(playground_file("diffuse.frag")).unwrap();
    let printed = ours
        .replace("kd = texture2D(myTexture, uv).rgb;", "kd = texture2D(myTexture, uv);")
        .replace("kd *= clamp(", "kd = clamp(");
    let line = printed
        .lines()
        .position(|l| l.trim_start().starts_with("kd = texture2D(myTexture, uv);"))
        .unwrap()
        + 1;
    let column = printed.lines().nth(line - 1).unwrap().find("texture2D").unwrap() + 1;
    let d = errors("diffuse.frag", &printed);
    assert_eq!(
        (d[0].start.line, d[0].start.column),
        (line, column),
        "{}",
        d[0].render()
    );
    assert!(
        d[0].message.contains("a vec4 is assigned to a vec3"),
        "{}",
        d[0].message
    );
    assert!(d[0].notes.iter().any(|n| n.contains(".rgb")), "{:?}", d[0].notes);
    assert!(
        !d[0].render().contains("glsl_"),
        "generated names shown: {}",
        d[0].render()
    );
    // the notes' file itself, where it is beside the corpus: line 9
    let notes = std::env::var_os("RASTERTOY_MESH_CORPUS")
        .map(|c| PathBuf::from(c).join("../notes/diffuse_example.frag"))
        .filter(|p| p.is_file());
    let Some(notes) = notes else {
        skip("the notes' own file: not beside $RASTERTOY_MESH_CORPUS");
        return;
    };
    let text = std::fs::read_to_string(&notes).unwrap();
    let d = errors("diffuse_example.frag", &text);
    assert_eq!(d[0].start.line, 9, "{}", d[0].render());
    assert!(
        d[0].message.contains("a vec4 is assigned to a vec3"),
        "{}",
        d[0].message
    );
}

/// Every input and scene uniform a GLSL file may name, in GLSL 1's spelling (`varying`,
/// `gl_FragColor`, `texture2D`) and GLSL 3's (`in`, `out vec4`, `texture`, `void main`),
/// against the WGSL that reads the same values.
#[test]
fn inputs_and_uniforms_map_to_the_scene() {
    if gpu().is_none() {
        return;
    }
    let spec = SessionSpec { time: 1.25, ..scene() };
    for (decls, expr, wgsl) in [
        ("varying vec2 uv;", "vec4(uv, 0.0, 1.0)", "vec4<f32>(in.uv, 0.0, 1.0)"),
        (
            "varying vec2 texCoord;",
            "vec4(texCoord, 0.0, 1.0)",
            "vec4<f32>(in.uv, 0.0, 1.0)",
        ),
        (
            "varying vec3 norm;",
            "vec4(norm * 0.5 + 0.5, 1.0)",
            "vec4<f32>(in.normal * 0.5 + 0.5, 1.0)",
        ),
        (
            "varying vec3 worldPos;",
            "vec4(fract(worldPos), 1.0)",
            "vec4<f32>(fract(in.world_position), 1.0)",
        ),
        ("varying vec4 color;", "color", "in.color"),
        (
            "varying vec3 vColor;",
            "vec4(vColor, 1.0)",
            "vec4<f32>(in.color.xyz, 1.0)",
        ),
        (
            "uniform float time;",
            "vec4(fract(time), 0.5, 0.2, 1.0)",
            "vec4<f32>(fract(globals.time), 0.5, 0.2, 1.0)",
        ),
        (
            "uniform vec2 resolution;",
            "vec4(resolution / 100.0, 0.0, 1.0)",
            "vec4<f32>(globals.resolution / 100.0, 0.0, 1.0)",
        ),
        (
            "uniform vec3 iResolution;",
            "vec4(iResolution / 100.0, 1.0)",
            "vec4<f32>(vec3<f32>(globals.resolution, 1.0) / 100.0, 1.0)",
        ),
        (
            "uniform vec4 mouse;",
            "vec4(mouse.xy, 0.5, 1.0)",
            "vec4<f32>(globals.mouse.xy, 0.5, 1.0)",
        ),
        (
            "uniform vec3 lightPos; varying vec3 worldPos;",
            "vec4(normalize(lightPos - worldPos), 1.0)",
            "vec4<f32>(normalize(globals.lights[0].position.xyz - in.world_position), 1.0)",
        ),
        (
            "uniform vec3 lightColor;",
            "vec4(lightColor / 30.0, 1.0)",
            "vec4<f32>(globals.lights[0].intensity.rgb / 30.0, 1.0)",
        ),
        (
            "uniform vec3 cameraPos; varying vec3 worldPos;",
            "vec4(fract(cameraPos - worldPos), 1.0)",
            "vec4<f32>(fract(globals.eye.xyz - in.world_position), 1.0)",
        ),
        (
            "uniform int frame;",
            "vec4(float(frame) / 4.0, 0.0, 0.0, 1.0)",
            "vec4<f32>(f32(globals.frame) / 4.0, 0.0, 0.0, 1.0)",
        ),
        (
            "uniform sampler2D tex; varying vec2 uv;",
            "texture2D(tex, uv * 2.0)",
            "fragment_sample(in.uv * 2.0)",
        ),
    ] {
        let glsl = format!("{decls}\nvoid main() {{\n    gl_FragColor = {expr};\n}}\n");
        let wgsl = format!(
            "fn fragment_sample(uv: vec2<f32>) -> vec4<f32> {{ var f = rt_frag; f.uv = uv; return sample_filtered(tex0, f); }}\n\
             var<private> rt_frag: Fragment;\n\
             fn fragment(in: Fragment) -> vec4<f32> {{ rt_frag = in; return {wgsl}; }}\n"
        );
        assert_twins(&glsl, &wgsl.replace("rt_frag", "twin_frag"), &spec);
    }
    // GLSL 3: in, out, texture(), and main
    let glsl3 = "#version 330 core\nprecision highp float;\nin vec2 uv;\nuniform sampler2D myTexture;\nlayout(location = 0) out vec4 fragColor;\nvoid main() {\n    fragColor = texture(myTexture, uv) * 0.5;\n}\n";
    let wgsl3 = "fn fragment(in: Fragment) -> vec4<f32> { return sample_filtered(tex0, in) * 0.5; }\n";
    assert_twins(glsl3, wgsl3, &spec);
}

/// A uniform that names nothing of the scene is a parameter: 0 unless a `// @param`
/// line gives it a default, `--set` sets it, and check says so in a note.
#[test]
fn other_uniforms_are_parameters() {
    if gpu().is_none() {
        return;
    }
    let glsl = "// @param gain: f32 = 0.25\nuniform float gain;\nuniform int u_mode;\nvoid main() {\n    gl_FragColor = vec4(gain, float(u_mode) / 4.0, 0.5, 1.0);\n}\n";
    let wgsl = "fn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(0.25, 0.0, 0.5, 1.0); }\n";
    assert_twins(glsl, wgsl, &scene());
    let set = SessionSpec {
        sets: vec!["gain=0.75".into(), "u_mode=2".into()],
        ..scene()
    };
    let g = file("params.frag", glsl);
    let w = file(
        "params.wgsl",
        "fn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(0.75, 0.5, 0.5, 1.0); }\n",
    );
    assert_eq!(image(&g, &set), image(&w, &scene()), "--set did not reach the uniforms");
    let m = rastertoy::compose(&UserShader::new("params.frag", glsl), naga::valid::Capabilities::all()).unwrap();
    assert!(
        m.warnings
            .iter()
            .any(|w| w.message.contains("uniform `u_mode` is a parameter")),
        "{:?}",
        m.warnings.iter().map(|w| &w.message).collect::<Vec<_>>()
    );
    assert!(
        !m.warnings.iter().any(|w| w.message.contains("`gain`")),
        "gain has its own @param line"
    );
}

/// Mistakes in GLSL files are reported at the user's line and column, never in the
/// translation: an undeclared name, an input rastertoy does not interpolate (with a
/// did-you-mean), a file without an entry, a vertex shader's `attribute`.
#[test]
fn glsl_errors_are_at_the_users_lines() {
    let at = |d: &Diagnostic| (d.file.clone(), d.start.line, d.start.column);
    let d = errors(
        "typo.frag",
        "varying vec2 uv;\nvoid main() {\n    vec3 c = vec3(uv, 0.0);\n    gl_FragColor = vec4(colour, 1.0);\n}\n",
    );
    assert_eq!(at(&d[0]), ("typo.frag".into(), 4, 25), "{}", d[0].render());
    assert!(!d[0].render().contains("glsl_"), "{}", d[0].render());
    let d = errors(
        "input.frag",
        "varying vec2 uvv;\nvoid main() { gl_FragColor = vec4(uvv, 0.0, 1.0); }\n",
    );
    assert_eq!(at(&d[0]), ("input.frag".into(), 1, 1), "{}", d[0].render());
    assert!(
        d[0].notes.iter().any(|n| n.contains("did you mean `uv`")),
        "{:?}",
        d[0].notes
    );
    let d = errors("none.frag", "float f(float x) { return x; }\n");
    assert!(d[0].message.contains("needs an entry"), "{}", d[0].message);
    let d = errors(
        "vertex.frag",
        "attribute vec3 position;\nvoid main() { gl_FragColor = vec4(1.0); }\n",
    );
    assert_eq!(at(&d[0]), ("vertex.frag".into(), 1, 1), "{}", d[0].render());
    assert!(d[0].message.contains("vertex shader"), "{}", d[0].message);
    // a texture read that fits no 2D texture is said to be so, not in the translation's
    // names (a cubemap's, with a vec3, reads 0 with a note: tests/shadertoy.rs)
    let d = errors(
        "ivec.frag",
        "void mainImage(out vec4 c, in vec2 f) {\n    c = texture(iChannel1, 1.0);\n}\n",
    );
    assert_eq!(d[0].start.line, 2, "{}", d[0].render());
    assert!(
        d[0].message.contains("does not fit a 2D texture") && !d[0].render().contains("glsl_"),
        "{}",
        d[0].render()
    );
    // a file cut off inside a block: said at its end, with where the block opens
    let d = errors(
        "cut.frag",
        "varying vec2 uv;\nvoid main() {\n    gl_FragColor = vec4(uv, 0.0, 1.0);\n",
    );
    assert!(d[0].message.contains("opened at line 2"), "{}", d[0].message);
    assert_eq!(d[0].start.line, 3, "{}", d[0].render());
}

/// A Shadertoy shader (`mainImage`) is the image pass over the scene, with Shadertoy's
/// conventions: `fragCoord` from the bottom left, iResolution, iTime, iTimeDelta,
/// iFrame, iFrameRate, iDate, iMouse (0 headless), iChannel0 the scene's colour with its
/// rows upside down as Shadertoy's are; each against its WGSL twin (an `image()` over
/// the default shader's scene), byte for byte.
#[test]
fn a_shadertoy_shader_is_the_image_pass_over_the_scene() {
    if gpu().is_none() {
        return;
    }
    let spec = SessionSpec { time: 2.5, ..scene() };
    let default = UserShader::default_shader().text;
    for (glsl, wgsl) in [
        (
            "fragColor = vec4(fragCoord / iResolution.xy, fract(iTime), 1.0);",
            "return vec4<f32>(p.pixel.x / globals.resolution.x, (globals.resolution.y - p.pixel.y) / globals.resolution.y, fract(globals.time), 1.0);",
        ),
        (
            "fragColor = texelFetch(iChannel0, ivec2(fragCoord), 0) * 0.5 + vec4(0.0, 0.0, 0.5, 0.5);",
            "return load_channel(SCENE_COLOR, vec2<i32>(p.pixel), ADDRESS_CLAMP) * 0.5 + vec4<f32>(0.0, 0.0, 0.5, 0.5);",
        ),
        (
            "fragColor = vec4(float(iFrame) / 4.0, iTimeDelta * 10.0 + fragCoord.y / iResolution.y * 0.25, iFrameRate / 100.0, 1.0) + iMouse + vec4(0.0, 0.0, 0.0, iDate.x / 4000.0);",
            "return vec4<f32>(f32(globals.frame) / 4.0, globals.delta * 10.0 + (globals.resolution.y - p.pixel.y) / globals.resolution.y * 0.25, select(60.0, 1.0 / globals.delta, globals.delta > 0.0) / 100.0, 1.0) + vec4<f32>(0.0, 0.0, 0.0, globals.date.x / 4000.0);",
        ),
    ] {
        let toy = format!("void mainImage(out vec4 fragColor, in vec2 fragCoord)\n{{\n    {glsl}\n}}\n");
        let twin = format!("{default}\nfn image(p: Pass) -> vec4<f32> {{ {wgsl} }}\n");
        assert_twins(&toy, &twin, &spec);
    }
    // `const in` parameters (naga's front end takes `in` alone)
    let const_in = "vec4 shade(const in vec2 f) { return vec4(f / iResolution.xy, 0.0, 1.0); }\n\
                    void mainImage(out vec4 c, in vec2 f) { c = shade(f); }\n";
    let twin_const = format!(
        "{default}\nfn image(p: Pass) -> vec4<f32> {{ return vec4<f32>(p.pixel.x / globals.resolution.x, (globals.resolution.y - p.pixel.y) / globals.resolution.y, 0.0, 1.0); }}\n"
    );
    assert_twins(const_in, &twin_const, &spec);
    // a main of the file's own (shaders kept for other tools carry one) is not called
    let own_main = "void mainImage(out vec4 c, in vec2 f) { c = vec4(f / iResolution.xy, 0.0, 1.0); }\n\
                    out vec4 fragColor; void main() { mainImage(fragColor, gl_FragCoord.xy); }\n";
    let twin = format!(
        "{default}\nfn image(p: Pass) -> vec4<f32> {{ return vec4<f32>(p.pixel.x / globals.resolution.x, (globals.resolution.y - p.pixel.y) / globals.resolution.y, 0.0, 1.0); }}\n"
    );
    assert_twins(own_main, &twin, &spec);
    // the scene shows through iChannel0: the image is not the scene's alone
    let glsl = "void mainImage(out vec4 c, in vec2 f) { c = texture(iChannel0, f / iResolution.xy).bgra; }\n";
    let (a, b) = (
        image(&file("swap.frag", glsl), &spec),
        image(
            &file(
                "plain.frag",
                "void mainImage(out vec4 c, in vec2 f) { c = texture(iChannel0, f / iResolution.xy); }\n",
            ),
            &spec,
        ),
    );
    let swapped = a
        .pixels()
        .zip(b.pixels())
        .filter(|(x, y)| x.0[0] == y.0[2] && x.0[2] == y.0[0])
        .count();
    assert!(
        swapped as f64 > 0.95 * (64 * 48) as f64,
        "{swapped} of the pixels are the scene's, channels swapped"
    );
    // an error is at the user's line; a channel nothing feeds is said to read 0
    let d = errors(
        "toy.frag",
        "void mainImage(out vec4 fragColor, in vec2 fragCoord)\n{\n    fragColor = vec4(fragCord, 0.0, 1.0);\n}\n",
    );
    assert_eq!((d[0].start.line, d[0].start.column), (3, 22), "{}", d[0].render());
    let m = rastertoy::compose(
        &UserShader::new(
            "one.frag",
            "void mainImage(out vec4 c, in vec2 f) { c = texture(iChannel1, f); }\n",
        ),
        naga::valid::Capabilities::all(),
    )
    .unwrap();
    assert!(
        m.warnings.iter().any(|w| w.message.contains("iChannel1 reads 0")),
        "{:?}",
        m.warnings.iter().map(|w| &w.message).collect::<Vec<_>>()
    );
}
