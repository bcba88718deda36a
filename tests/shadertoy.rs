//! Shadertoy shaders of several passes: a folder of image.frag, buffer_a.frag …
//! common.frag; the channels wired in `// rastertoy:` lines (buffers with feedback,
//! texture slots with their filter, wrap and flip, the keyboard, the scene, black);
//! samplers passed to functions; `#include`; errors in the file they are in; `rastertoy
//! import` of a Shadertoy JSON export; and the folder on the command line. Each against
//! a WGSL twin or a value computed here.
//!
//! Over 600 lines, and whole: one binary for Shadertoy folders, whose cases share the
//! helpers that write a folder of passes, open it, and read its picture and its errors.

mod common;

use common::*;
use rastertoy::shader::Diagnostic;
use rastertoy::{Session, SessionSpec, UserShader};
use std::path::{Path, PathBuf};

/// A folder of the tests' own holding `files` (name, text).
fn folder(name: &str, files: &[(&str, &str)]) -> PathBuf {
    let dir = fresh_dir("shadertoy", name);
    for (f, t) in files {
        std::fs::write(dir.join(f), t).unwrap();
    }
    dir
}

fn spec(shader: &Path) -> SessionSpec {
    SessionSpec {
        shader: Some(rastertoy::shader::glsl::project::shader_path(shader)),
        size: (48, 36),
        mesh: "builtin:sphere:16".into(),
        textures: [
            Some("builtin:uv-grid".into()),
            Some("builtin:checker".into()),
            None,
            None,
        ],
        ..Default::default()
    }
}

fn open(shader: &Path) -> Session {
    Session::open(gpu().unwrap(), &spec(shader)).unwrap_or_else(|e| panic!("{}: {e}", shader.display()))
}

/// The picture of frame `f` after frames 0..f, as `render` draws it.
fn picture(s: &mut Session, f: u32) -> image::RgbaImage {
    for k in 0..f {
        let frame = s.frame(k, 30.0);
        s.render(&frame).unwrap();
    }
    let frame = s.frame(f, 30.0);
    s.render_image(&frame).unwrap()
}

fn errors(dir: &Path) -> Vec<Diagnostic> {
    let image = rastertoy::shader::glsl::project::shader_path(dir);
    let user = UserShader::load(&image).unwrap();
    match rastertoy::compose(&user, naga::valid::Capabilities::all()) {
        Ok(_) => panic!("{} compiled", dir.display()),
        Err(d) => d,
    }
}

const COUNTER: &str = "// rastertoy: --channel0 buffer_a,nearest\n\
     void mainImage(out vec4 c, in vec2 f) {\n\
         c = texelFetch(iChannel0, ivec2(f), 0) + vec4(1.0, 0.0, 0.0, 0.0);\n\
     }\n";

/// Buffer A reads its own previous frame (feedback): it counts the frames. Buffer B
/// reads A of this frame, A reads B of the frame before, as Shadertoy's passes do; the
/// image shows both; Common's function and `#define` reach every pass.
#[test]
fn buffers_feed_back_and_read_each_other_in_shadertoys_order() {
    if gpu().is_none() {
        return;
    }
    let dir = folder(
        "feedback",
        &[
            ("common.glsl", "#define SCALE 255.0\nfloat level(float n) { return n / SCALE; }\n"),
            ("buffer_a.frag", COUNTER),
            (
                "buffer_b.frag",
                "// rastertoy: --channel0 buffer_a,nearest --channel1 buffer_b,nearest\n\
                 void mainImage(out vec4 c, in vec2 f) {\n\
                     c = vec4(texelFetch(iChannel0, ivec2(f), 0).x, texelFetch(iChannel1, ivec2(f), 0).x, 0.0, 0.0);\n\
                 }\n",
            ),
            (
                "image.frag",
                "// rastertoy: --channel0 buffer_a --channel1 buffer_b\n\
                 void mainImage(out vec4 c, in vec2 f) {\n\
                     vec2 uv = f / iResolution.xy;\n\
                     c = vec4(level(texture(iChannel0, uv).x), level(texture(iChannel1, uv).x), level(texture(iChannel1, uv).y), 1.0);\n\
                 }\n",
            ),
        ],
    );
    let mut s = open(&dir);
    for f in 0..4u32 {
        let frame = s.frame(f, 30.0);
        let img = s.render_image(&frame).unwrap();
        let a = s.renderer.read_pass_buffer(0).unwrap();
        let b = s.renderer.read_pass_buffer(1).unwrap();
        let n = f as f32 + 1.0;
        assert!(a.iter().all(|v| v[0] == n), "frame {f}: buffer A {:?}", a[0]);
        assert!(
            b.iter().all(|v| v[0] == n && v[1] == n - 1.0),
            "frame {f}: buffer B {:?}",
            b[0]
        );
        let p = img.get_pixel(10, 10).0;
        assert_eq!(&p[..3], &[f as u8 + 1, f as u8 + 1, f as u8], "frame {f}: the image");
    }
}

/// A texture slot as a channel, with Shadertoy's flip (uv and texel rows from the
/// bottom of the picture) or without it, nearest or bilinear, clamped or repeated; the
/// keyboard (Shadertoy's 256×3: down, pressed, toggled); the scene; and a channel
/// nothing wires reads black with a note.
#[test]
fn channels_read_what_they_are_wired_to() {
    if gpu().is_none() {
        return;
    }
    let default = UserShader::default_shader().text;
    // uv and texel rows of a flipped texture go up from the picture's bottom
    let twin = |glsl: &str, wgsl: &str| {
        let g = folder("twin-glsl", &[("image.frag", glsl)]);
        let w = folder(
            "twin-wgsl",
            &[(
                "twin.wgsl",
                &format!("{default}\nfn image(p: Pass) -> vec4<f32> {{ {wgsl} }}\n"),
            )],
        );
        let a = picture(&mut open(&g), 0);
        let b = picture(&mut open(&w.join("twin.wgsl")), 0);
        if a != b {
            save_failure("shadertoy-twin", &a);
        }
        assert!(a == b, "the Shadertoy pass and its WGSL twin differ:\n{glsl}");
    };
    let h = "globals.resolution.y";
    twin(
        "// rastertoy: --channel1 tex0,nearest\nvoid mainImage(out vec4 c, in vec2 f) { c = texelFetch(iChannel1, ivec2(f * 3.0), 0); }\n",
        &format!("let q = vec2<i32>(vec2<f32>(p.pixel.x, {h} - p.pixel.y) * 3.0); return textureLoad(tex0, vec2<i32>(q.x, i32(textureDimensions(tex0).y) - 1 - q.y), 0);"),
    );
    twin(
        "// rastertoy: --channel2 tex1,nearest,repeat\nvoid mainImage(out vec4 c, in vec2 f) { c = texture(iChannel2, f / iResolution.xy * 3.0); }\n",
        &format!("let uv = vec2<f32>(p.pixel.x, {h} - p.pixel.y) / globals.resolution * 3.0; return sample_nearest(tex1, vec2<f32>(uv.x, 1.0 - uv.y));"),
    );
    twin(
        "// rastertoy: --channel0 tex0,noflip\nvoid mainImage(out vec4 c, in vec2 f) { c = texture(iChannel0, f / iResolution.xy * 0.5 + 0.25); }\n",
        &format!("let uv = vec2<f32>(p.pixel.x, {h} - p.pixel.y) / globals.resolution * 0.5 + 0.25; return sample_bilinear(tex0, uv);"),
    );
    twin(
        "// rastertoy: --channel3 scene\nvoid mainImage(out vec4 c, in vec2 f) { c = texture(iChannel3, f / iResolution.xy).gbra; }\n",
        &format!("let uv = vec2<f32>(p.pixel.x, {h} - p.pixel.y) / globals.resolution; return sample_channel(SCENE_COLOR, vec2<f32>(uv.x, 1.0 - uv.y), FILTER_BILINEAR, ADDRESS_CLAMP).gbra;"),
    );
    twin(
        "// rastertoy: --channel1 tex1\nvoid mainImage(out vec4 c, in vec2 f) { c = vec4(vec2(textureSize(iChannel1, 0)) / 1024.0, iChannelResolution[1].y / 1024.0, 1.0); }\n",
        "return vec4<f32>(vec2<f32>(textureDimensions(tex1)) / 1024.0, globals.texture_size[1].y / 1024.0, 1.0);",
    );
    // the keyboard: key 32 (space) down, 65 (A) toggled
    let keys = folder(
        "keys",
        &[(
            "image.frag",
            "// rastertoy: --channel0 keyboard\nvoid mainImage(out vec4 c, in vec2 f) {\n\
             c = vec4(texelFetch(iChannel0, ivec2(32, 0), 0).x, texture(iChannel0, vec2(65.5 / 256.0, 2.5 / 3.0)).x,\n\
                      texelFetch(iChannel0, ivec2(33, 0), 0).x, 1.0);\n}\n",
        )],
    );
    let mut s = open(&keys);
    let mut frame = s.frame(0, 30.0);
    let up = s.render_image(&frame).unwrap().get_pixel(5, 5).0;
    assert_eq!(up, [0, 0, 0, 255], "every key is up headless");
    frame.keys[32 / 32] |= 1 << (32 % 32);
    frame.keys[2 * 8 + 65 / 32] |= 1 << (65 % 32);
    let down = s.render_image(&frame).unwrap().get_pixel(5, 5).0;
    assert_eq!(down, [255, 255, 0, 255], "space down, A toggled");
    // a channel nothing wires reads black, and a note says so
    let m = rastertoy::compose(
        &UserShader::new(
            "one.frag",
            "// rastertoy: --channel0 buffer_a\nvoid mainImage(out vec4 c, in vec2 f) { c = texture(iChannel0, f) + texture(iChannel2, f); }\n",
        ),
        naga::valid::Capabilities::all(),
    )
    .unwrap();
    let notes: Vec<&str> = m.warnings.iter().map(|w| w.message.as_str()).collect();
    assert!(
        notes.iter().any(|n| n.contains("iChannel2 reads 0 (black)")),
        "{notes:?}"
    );
    assert!(!notes.iter().any(|n| n.contains("iChannel0")), "{notes:?}");
}

/// A sampler passed to a function, texture()'s bias, textureGrad's derivatives and a
/// cubemap's read (0, with a note) are what shaders from the web do.
#[test]
fn samplers_passed_to_functions_and_biased_reads() {
    if gpu().is_none() {
        return;
    }
    let default = UserShader::default_shader().text;
    let g = folder(
        "sampler-param",
        &[(
            "image.frag",
            "// rastertoy: --channel1 tex0,nearest\n\
             vec4 tap(sampler2D s, vec2 uv) { return texture(s, uv, -16.0); }\n\
             vec4 twice(in sampler2D s, vec2 uv) { return 0.5 * (tap(s, uv) + textureGrad(s, uv, vec2(0.0), vec2(0.0))); }\n\
             void mainImage(out vec4 c, in vec2 f) { c = twice(iChannel1, f / iResolution.xy) + texture(iChannel2, vec3(f, 1.0)); }\n",
        )],
    );
    let w = folder(
        "sampler-param-wgsl",
        &[(
            "twin.wgsl",
            &format!(
                "{default}\nfn image(p: Pass) -> vec4<f32> {{ let uv = vec2<f32>(p.pixel.x, globals.resolution.y - p.pixel.y) / globals.resolution; \
                 let t = sample_nearest(tex0, vec2<f32>(uv.x, 1.0 - uv.y)); return 0.5 * (t + t); }}\n"
            ),
        )],
    );
    assert_eq!(picture(&mut open(&g), 0), picture(&mut open(&w.join("twin.wgsl")), 0));
    let m = rastertoy::compose(
        &UserShader::load(&g.join("image.frag")).unwrap(),
        naga::valid::Capabilities::all(),
    )
    .unwrap();
    assert!(
        m.warnings.iter().any(|w| w.message.contains("cubemap")),
        "{:?}",
        m.warnings.iter().map(|w| &w.message).collect::<Vec<_>>()
    );
}

/// An error is reported in the file it is in: a buffer's, Common's, an included file's,
/// a wiring line's; a buffer file without `mainImage` is said to need one.
#[test]
fn errors_are_in_the_pass_file_they_are_in() {
    let at = |d: &Diagnostic| {
        (
            Path::new(&d.file).file_name().unwrap().to_string_lossy().to_string(),
            d.start.line,
            d.start.column,
        )
    };
    let image = "void mainImage(out vec4 c, in vec2 f) { c = vec4(1.0); }\n";
    let d = errors(&folder(
        "err-buffer",
        &[
            ("image.frag", image),
            (
                "buffer_a.frag",
                "void mainImage(out vec4 c, in vec2 f) {\n    c = vec4(iTime.x);\n}\n",
            ),
        ],
    ));
    assert_eq!(at(&d[0]), ("buffer_a.frag".into(), 2, 19), "{}", d[0].render());
    let d = errors(&folder(
        "err-common",
        &[
            ("image.frag", image),
            ("common.frag", "// shared\nfloat half(float x) { return x * 0.5 }\n"),
        ],
    ));
    assert_eq!(at(&d[0]).0, "common.frag", "{}", d[0].render());
    assert_eq!(at(&d[0]).1, 2, "{}", d[0].render());
    let d = errors(&folder(
        "err-include",
        &[
            (
                "image.frag",
                "#include \"lib/noise.glsl\"\nvoid mainImage(out vec4 c, in vec2 f) { c = vec4(noise(f)); }\n",
            ),
            ("lib", ""),
        ],
    ));
    assert!(d[0].message.contains("cannot include"), "{}", d[0].render());
    let dir = folder(
        "err-included",
        &[(
            "image.frag",
            "#include <noise.glsl>\nvoid mainImage(out vec4 c, in vec2 f) { c = vec4(noise(f)); }\n",
        )],
    );
    std::fs::write(
        dir.join("noise.glsl"),
        "\n\nfloat noise(vec2 p) { return fract(sin(dot(p, vec2(12.9, 78.2))) * 43758.5) }\n",
    )
    .unwrap();
    let d = errors(&dir);
    assert_eq!(at(&d[0]).0, "noise.glsl", "{}", d[0].render());
    assert_eq!(at(&d[0]).1, 3, "{}", d[0].render());
    let d = errors(&folder(
        "err-wiring",
        &[(
            "image.frag",
            "// rastertoy: --channel0 buffer_e\nvoid mainImage(out vec4 c, in vec2 f) { c = vec4(1.0); }\n",
        )],
    ));
    assert_eq!(at(&d[0]), ("image.frag".into(), 1, 1), "{}", d[0].render());
    assert!(d[0].message.contains("buffer_e"), "{}", d[0].message);
    let d = errors(&folder(
        "err-no-main",
        &[("image.frag", image), ("buffer_c.frag", "float f() { return 1.0; }\n")],
    ));
    assert!(d[0].message.contains("needs `void mainImage"), "{}", d[0].render());
    assert!(d.iter().all(|d| !d.render().contains("glsl_")));
}

/// An include reads the included file once, also when Common includes it too, as
/// Grimoire-style folders do (`#include <common.glsl>`).
#[test]
fn an_include_of_common_reads_it_once() {
    if gpu().is_none() {
        return;
    }
    let dir = folder(
        "include-common",
        &[
            ("common.glsl", "vec3 tint() { return vec3(0.2, 0.4, 0.8); }\n"),
            (
                "image.glsl",
                "#include <common.glsl>\nvoid mainImage(out vec4 c, in vec2 f) { c = vec4(tint(), 1.0); }\n",
            ),
        ],
    );
    let p = picture(&mut open(&dir), 0).get_pixel(3, 3).0;
    assert_eq!(p, [51, 102, 204, 255]);
}

/// A Shadertoy API export: `import` writes one file a pass with its wiring and says what
/// it could not map; the folder renders as imported (on the command line too), and
/// equals the same passes written by hand.
#[test]
fn an_imported_export_runs_as_imported() {
    if gpu().is_none() {
        return;
    }
    let json = serde_json::json!({"Shader": {
    "ver": "0.1",
    "info": {"id": "tstABC", "name": "Counter", "username": "tests"},
    "renderpass": [
        {"type": "image", "name": "Image", "code": "void mainImage(out vec4 c, in vec2 f) { c = vec4(texture(iChannel0, f / iResolution.xy).x / 255.0, 0.4, 0.0, 1.0); }",
         "inputs": [{"id": "XsXGR8", "channel": 0, "ctype": "buffer", "src": "/media/previz/buffer01.png",
                     "sampler": {"filter": "nearest", "wrap": "clamp", "vflip": "true"}}],
         "outputs": [{"id": "4sf3Rr", "channel": 0}]},
        {"type": "buffer", "name": "Buffer B", "code": "void mainImage(out vec4 c, in vec2 f) { c = texelFetch(iChannel0, ivec2(f), 0) + STEP; }",
         "inputs": [{"id": "XsXGR8", "channel": 0, "ctype": "buffer", "sampler": {"filter": "linear", "wrap": "repeat", "vflip": true}},
                    {"id": 17, "channel": 1, "ctype": "webcam", "src": "/presets/webcam.png"}],
         "outputs": [{"id": "XsXGR8", "channel": 0}]},
        {"type": "common", "name": "Common", "code": "#define STEP vec4(1.0, 0.0, 0.0, 0.0)", "inputs": [], "outputs": []},
        {"type": "sound", "name": "Sound", "code": "vec2 mainSound(int s, float t) { return vec2(0.0); }", "inputs": [], "outputs": []}
    ]}});
    let root = fresh_dir("shadertoy", "import");
    let file = root.join("export.json");
    std::fs::write(&file, json.to_string()).unwrap();
    let out = rastertoy_in(&root, &["import", "export.json", "counter"], &[]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let said = String::from_utf8_lossy(&out.stdout).to_string();
    let dir = root.join("counter");
    let read = |f: &str| std::fs::read_to_string(dir.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
    assert!(
        read("image.frag").contains("// rastertoy: --channel0 buffer_b,nearest\n"),
        "{}",
        read("image.frag")
    );
    assert!(
        read("buffer_b.frag").contains("--channel0 buffer_b,repeat --channel1 scene"),
        "{}",
        read("buffer_b.frag")
    );
    assert!(read("common.frag").contains("#define STEP"));
    for unmapped in ["webcam", "sound pass"] {
        assert!(
            said.contains(unmapped) && read("IMPORT.md").contains(unmapped),
            "{unmapped}: {said}"
        );
    }
    // it runs as imported: frame 3 of the counter is 4
    let mut s = open(&dir);
    let p = picture(&mut s, 3).get_pixel(7, 7).0;
    assert_eq!(p, [4, 102, 0, 255], "the imported counter at frame 3");
    // and from the command line, the folder as the shader
    let png = root.join("counter.png");
    let r = rastertoy_in(
        &root,
        &[
            "render",
            "counter",
            "--size",
            "48x36",
            "--frames",
            "3-3",
            "-o",
            png.to_str().unwrap(),
        ],
        &[],
    );
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert_eq!(image::open(&png).unwrap().to_rgba8().get_pixel(7, 7).0, p);
    let c = rastertoy_in(&root, &["check", "counter"], &[]);
    assert!(c.status.success(), "{}", String::from_utf8_lossy(&c.stderr));
    // a second import into the same folder is refused: nothing is lost
    let again = rastertoy_in(&root, &["import", "export.json", "counter"], &[]);
    assert!(!again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("--force"));
    // an export that is not one is an error that says so
    std::fs::write(root.join("bad.json"), "{\"Shader\": {\"info\": {}}}").unwrap();
    let bad = rastertoy_in(&root, &["import", "bad.json", "bad"], &[]);
    assert!(!bad.status.success() && String::from_utf8_lossy(&bad.stderr).contains("renderpass"));
    assert!(!root.join("bad").exists(), "a failed import wrote a folder");
}

/// What shaders from the web do that naga's GLSL front end or a compute pass does not
/// take as it is: unsized constant arrays, a channel behind a `#define`, derivatives
/// (stand-ins and a note), `discard` (the pixel keeps its value), the same constant and
/// naga helper (`inverse`) in two passes.
#[test]
fn constructs_from_the_web() {
    if gpu().is_none() {
        return;
    }
    let px = |dir: &Path, f: u32| picture(&mut open(dir), f).get_pixel(30, 20).0;
    let dir = folder(
        "web-arrays",
        &[(
            "image.frag",
            "const int levels[] = int[](10, 20, 30);\n\
             const float[] more = float[](0.2, 0.4);\n\
             void mainImage(out vec4 c, in vec2 f) { c = vec4(float(levels[2]) / 255.0, more[1], 0.0, 1.0); }\n",
        )],
    );
    assert_eq!(px(&dir, 0), [30, 102, 0, 255]);
    // block comments that do not nest (`/* a //* b */`), a desktop keyword as a name,
    // precision in a parameter
    let dir = folder(
        "web-words",
        &[(
            "image.frag",
            "/* float unused() { //* }\n*/\n\
             float half(lowp float x) { float sample = x * 0.5; return sample; }\n\
             void mainImage(out vec4 c, in vec2 f) { c = vec4(half(0.8), 0.0, 0.0, 1.0); }\n",
        )],
    );
    assert_eq!(px(&dir, 0), [102, 0, 0, 255]);
    // isnan, isinf and outerProduct, which naga's WGSL writer has not
    let dir = folder(
        "web-nan",
        &[(
            "image.frag",
            "void mainImage(out vec4 c, in vec2 f) {\n\
                 float z = f.x - f.x;\n\
                 float n = z / z;\n\
                 mat2 m = outerProduct(vec2(1.0, 2.0), vec2(0.1, 0.2));\n\
                 c = vec4(isnan(n) ? 1.0 : 0.0, isinf(1.0 / z) ? 1.0 : 0.0, m[1][1], any(isnan(vec2(n, 1.0))) ? 1.0 : 0.0);\n\
             }\n",
        )],
    );
    assert_eq!(px(&dir, 0), [255, 255, 102, 255]);
    // GLSL's dot and normalize of floats
    let dir = folder(
        "web-scalars",
        &[(
            "image.frag",
            "void mainImage(out vec4 c, in vec2 f) { c = vec4(dot(0.5, 0.8), normalize(-3.0) + 1.0, dot(vec2(0.5), vec2(0.4)), 1.0); }\n",
        )],
    );
    assert_eq!(px(&dir, 0), [102, 0, 102, 255]);
    // a constant's initializer keeps the built-ins, which naga evaluates there
    let dir = folder(
        "web-const-normalize",
        &[(
            "image.frag",
            "const vec3 light = normalize(vec3(0.0, 3.0, 4.0));\n\
             const float d = dot(light, vec3(0.0, 1.0, 0.0));\n\
             void mainImage(out vec4 c, in vec2 f) { c = vec4(light.y, d, light.z, 1.0); }\n",
        )],
    );
    assert_eq!(px(&dir, 0), [153, 153, 204, 255]);
    let m = rastertoy::compose(
        &UserShader::new(
            "dot.frag",
            "void mainImage(out vec4 c, in vec2 f) { c = vec4(dot(vec3(f, 1.0), vec3(0.1))); }\n",
        ),
        naga::valid::Capabilities::all(),
    )
    .unwrap();
    assert!(
        m.warnings.is_empty(),
        "a dot of vec3s is no cubemap's read: {:?}",
        m.warnings
    );
    // a channel behind a #define reads what the channel reads
    let direct = folder(
        "web-define-direct",
        &[(
            "image.frag",
            "// rastertoy: --channel1 tex0,nearest\nvoid mainImage(out vec4 c, in vec2 f) { c = texelFetch(iChannel1, ivec2(f), 0); }\n",
        )],
    );
    let aliased = folder(
        "web-define-alias",
        &[(
            "image.frag",
            "// rastertoy: --channel1 tex0,nearest\n#define CH iChannel1\nvoid mainImage(out vec4 c, in vec2 f) { c = texelFetch(CH, ivec2(f), 0); }\n",
        )],
    );
    assert_eq!(picture(&mut open(&direct), 0), picture(&mut open(&aliased), 0));
    // a parameter named `sampler`, a read in a function-like macro, a local constant as
    // an array's size: the same picture again
    let others = folder(
        "web-define-others",
        &[(
            "image.frag",
            "// rastertoy: --channel1 tex0,nearest
             #define texel(a, p) texelFetch(a, p, 0)
             vec4 load(sampler2D sampler, ivec2 p) { return texelFetch(sampler, p, 0); }
             void mainImage(out vec4 c, in vec2 f) {
                 const int N = 2;
                 vec4 taps[N];
                 taps[0] = load(iChannel1, ivec2(f));
                 taps[1] = texel(iChannel1, ivec2(f));
                 c = 0.5 * (taps[0] + taps[1]);
             }
",
        )],
    );
    assert_eq!(picture(&mut open(&direct), 0), picture(&mut open(&others), 0));
    // derivatives: dFdx 0, fwidth 0.0001, and a note
    let text = "void mainImage(out vec4 c, in vec2 f) { c = vec4(fwidth(f.x) * 10000.0, dFdx(f.y) + 0.4, dFdy(vec2(f)).x, 1.0); }\n";
    let dir = folder("web-derivatives", &[("image.frag", text)]);
    assert_eq!(px(&dir, 0), [255, 102, 0, 255]);
    let m = rastertoy::compose(&UserShader::new("d.frag", text), naga::valid::Capabilities::all()).unwrap();
    assert!(m.warnings.iter().any(|w| w.message.contains("fwidth")));
    // discard: the buffer keeps its value from frame 0 on, the image is black where it discards
    let dir = folder(
        "web-discard",
        &[
            (
                "buffer_a.frag",
                "void mainImage(out vec4 c, in vec2 f) { if (iFrame > 0) discard; c = vec4(7.0, 0.0, 0.0, 1.0); }\n",
            ),
            (
                "image.frag",
                "// rastertoy: --channel0 buffer_a\nvoid mainImage(out vec4 c, in vec2 f) {\n\
                 if (f.x < 24.0) { discard; }\n\
                 c = vec4(texelFetch(iChannel0, ivec2(f), 0).x / 255.0, 1.0, 1.0, 1.0);\n}\n",
            ),
        ],
    );
    let img = picture(&mut open(&dir), 3);
    assert_eq!(
        img.get_pixel(30, 20).0,
        [7, 255, 255, 255],
        "buffer A kept frame 0's value"
    );
    assert_eq!(img.get_pixel(5, 20).0, [0, 0, 0, 255], "the image where it discards");
    // a function that can end without a return (WebGL runs it), and braces in #if branches
    let dir = folder(
        "web-fall-off",
        &[(
            "image.frag",
            "#define FAST 1\n\
             vec3 first(vec3 p) { for (int i = 0; i < 4; i++) { if (p.x > 0.0) return p * 0.002; p += 1.0; } }\n\
             float pick(float x) {\n\
             #if FAST\n\
                 if (x > 0.0) {\n\
             #else\n\
                 if (x < 0.0) {\n\
             #endif\n\
                     return x;\n\
                 }\n\
                 return 0.0;\n\
             }\n\
             void mainImage(out vec4 c, in vec2 f) { c = vec4(first(vec3(f, 0.0)).xy, pick(0.4), 1.0); }\n",
        )],
    );
    let p = px(&dir, 0);
    assert_eq!(p[2..], [102, 255], "{p:?}");
    // the same constant, and naga's helper for inverse(), in two passes
    let pass = "const float speed = 0.25;\n\
                void mainImage(out vec4 c, in vec2 f) { mat2 m = inverse(mat2(2.0, 0.0, 0.0, 4.0)); c = vec4(m[0][0] * speed, m[1][1], 0.0, 1.0); }\n";
    let dir = folder("web-twice", &[("buffer_a.frag", pass), ("image.frag", pass)]);
    assert_eq!(px(&dir, 0), [32, 64, 0, 255]);
}

/// A folder whose Common defines mainImage in a macro the image file names is a
/// Shadertoy shader all the same.
#[test]
fn the_entry_may_come_from_common() {
    if gpu().is_none() {
        return;
    }
    let dir = folder(
        "entry-in-common",
        &[
            (
                "common.frag",
                "#define IMAGE void mainImage(out vec4 c, in vec2 f) { c = vec4(0.2, 0.4, 0.8, 1.0); }\n",
            ),
            ("image.frag", "IMAGE\n"),
        ],
    );
    assert_eq!(picture(&mut open(&dir), 0).get_pixel(3, 3).0, [51, 102, 204, 255]);
}

/// `rastertoy test` takes a folder of passes as one case, named by its image file; its
/// buffers and Common are not cases of their own.
#[test]
fn a_folder_of_passes_is_one_test_case() {
    if gpu().is_none() {
        return;
    }
    let root = fresh_dir("shadertoy", "suite");
    let toy = root.join("toy");
    std::fs::create_dir_all(&toy).unwrap();
    std::fs::write(toy.join("buffer_a.frag"), COUNTER).unwrap();
    std::fs::write(toy.join("common.frag"), "float unused() { return 0.0; }\n").unwrap();
    std::fs::write(
        toy.join("image.frag"),
        "// rastertoy: --channel0 buffer_a\nvoid mainImage(out vec4 c, in vec2 f) { c = vec4(texture(iChannel0, f / iResolution.xy).x / 255.0); }\n",
    )
    .unwrap();
    let out = rastertoy_in(&root, &["test", ".", "--bless"], &[]);
    let said = String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{said}");
    assert!(said.contains("toy/image"), "{said}");
    assert!(!said.contains("toy/buffer_a") && !said.contains("toy/common"), "{said}");
}
