//! The WGSL around naga's translation: the `// @param` lines, the texture slots' bodies,
//! and the `fragment()` that sets the file's globals from the scene and calls its entry.

use super::channels::{self, Channel};
use super::scan::{GlobalKind, Rewrite, SLOT_NAMES};
use super::Names;
use crate::shader::diagnostics::{Diagnostic, Severity};
use crate::shader::source::UserShader;

/// An interpolated attribute a GLSL input may name, and the names that mean it.
const INPUTS: &[(&str, &[&str])] = &[
    (
        "in.uv",
        &[
            "uv",
            "texcoord",
            "texCoord",
            "TexCoord",
            "vUv",
            "v_uv",
            "vTexCoord",
            "v_texcoord",
            "fragTexCoord",
        ],
    ),
    (
        "in.normal",
        &["norm", "normal", "Normal", "vNormal", "v_normal", "fragNormal", "n"],
    ),
    (
        "in.world_position",
        &[
            "position",
            "pos",
            "worldPos",
            "world_position",
            "vPosition",
            "v_position",
            "fragPos",
            "FragPos",
            "vWorldPos",
        ],
    ),
    (
        "in.color",
        &["color", "colour", "vColor", "v_color", "fragColor_in", "vertexColor"],
    ),
];

/// A scene value a GLSL uniform may name, and the names that mean it. `lightDir` points
/// from the first light to the point shaded, as in the notes' `dot(-lightDir, norm)`.
const SCENE: &[(&str, &[&str])] = &[
    (
        "normalize(in.world_position - globals.lights[0].position.xyz)",
        &["lightDir", "lightDirection", "u_lightDir", "light_dir"],
    ),
    (
        "globals.lights[0].position.xyz",
        &["lightPos", "lightPosition", "u_lightPos", "light_pos"],
    ),
    (
        "globals.lights[0].intensity.rgb",
        &["lightColor", "lightColour", "u_lightColor", "light_color"],
    ),
    (
        "globals.eye.xyz",
        &["cameraPos", "eyePos", "viewPos", "u_cameraPos", "camera_position"],
    ),
    ("globals.time", &["time", "u_time", "iTime", "uTime"]),
    (
        "globals.resolution",
        &["resolution", "u_resolution", "uResolution", "iResolution"],
    ),
    ("globals.mouse", &["mouse", "u_mouse", "uMouse", "iMouse"]),
    ("f32(globals.frame)", &["frame", "u_frame", "iFrame"]),
];

/// GLSL's type names, as WGSL spells them (for parameters and their assignment).
fn wgsl_type(glsl: &str) -> Option<&'static str> {
    Some(match glsl {
        "float" => "f32",
        "int" => "i32",
        "uint" => "u32",
        "bool" => "u32",
        "vec2" => "vec2f",
        "vec3" => "vec3f",
        "vec4" => "vec4f",
        _ => return None,
    })
}

/// A Shadertoy pass: which one (0..5, as `PASS_FUNCTIONS`), the prefix of its WGSL
/// names, its file (for the notes) and its channels.
pub(super) struct Pass {
    pub(super) id: usize,
    pub(super) prefix: String,
    pub(super) file: String,
    pub(super) channels: [Channel; 4],
}

/// The WGSL around naga's: the `// @param` lines (the user's and those of the other
/// uniforms) before, and the stubs' bodies and `fragment()` (or the pass) after.
pub(super) fn adapter(
    user: &UserShader,
    r: &Rewrite,
    names: &Names,
    pass: Option<&Pass>,
) -> Result<(String, String, Vec<String>), Vec<Diagnostic>> {
    let t = &user.text;
    let wgsl_name = |n: &str| names.globals.iter().find(|(o, _)| o == n).map(|(_, w)| w.clone());
    let mut head = String::new();
    let mut notes = Vec::new();
    let mut errors = Vec::new();
    // the user's own @param lines, as they are
    let declared: Vec<String> = t
        .lines()
        .filter_map(|l| l.trim().strip_prefix("// @param").map(str::trim).map(str::to_string))
        .collect();
    for d in &declared {
        head.push_str(&format!("// @param {d}\n"));
    }
    let mut body = String::from("    glsl_frag = in;\n");
    for g in &r.globals {
        let Some(w) = wgsl_name(&g.name) else { continue };
        let d = |m: String, label: &str| {
            let mut d = Diagnostic::at(Severity::Error, m, &user.name, t, g.range.clone());
            d.label = label.into();
            d
        };
        match g.kind {
            GlobalKind::Input => match INPUTS.iter().find(|(_, ns)| ns.contains(&g.name.as_str())) {
                Some((what, _)) => body.push_str(&format!("    {w} = {};\n", fit(what, &g.ty))),
                None => {
                    let all: Vec<&str> = INPUTS.iter().flat_map(|(_, ns)| ns.iter().copied()).collect();
                    let mut e = d(
                        format!("`{}` names none of the values rastertoy interpolates", g.name),
                        "an input",
                    );
                    if let Some(s) = crate::shader::spelling::did_you_mean(&g.name, all.iter().copied()) {
                        e.notes.push(format!("did you mean `{s}`?"));
                    }
                    e.notes.push(
                        "the inputs: uv (texcoord, vUv, …), norm (normal, vNormal, …), position (worldPos, fragPos, …), color (vColor, …)".into(),
                    );
                    errors.push(e);
                }
            },
            GlobalKind::Uniform => match SCENE.iter().find(|(_, ns)| ns.contains(&g.name.as_str())) {
                Some((what, _)) => body.push_str(&format!("    {w} = {};\n", fit(what, &g.ty))),
                None => {
                    let Some(ty) = wgsl_type(&g.ty) else {
                        errors.push(d(
                            format!(
                                "a uniform `{}` of type {} cannot be a parameter (floats, ints and vec2–vec4 can)",
                                g.name, g.ty
                            ),
                            "not a parameter type",
                        ));
                        continue;
                    };
                    if !declared
                        .iter()
                        .any(|p| p.split(':').next().map(str::trim) == Some(g.name.as_str()))
                    {
                        head.push_str(&format!("// @param {}: {ty} = 0\n", g.name));
                        let all: Vec<&str> = SCENE.iter().flat_map(|(_, ns)| ns.iter().copied()).collect();
                        let mut note = format!(
                            "uniform `{}` is a parameter (0; a slider in the window, --set {}=… headless)",
                            g.name, g.name
                        );
                        if let Some(s) = crate::shader::spelling::did_you_mean(&g.name, all.iter().copied()) {
                            note.push_str(&format!("; did you mean `{s}`, which the scene gives?"));
                        }
                        notes.push(note);
                    }
                    let value = if g.ty == "bool" {
                        format!("params.{} != 0u", g.name)
                    } else {
                        format!("params.{}", g.name)
                    };
                    body.push_str(&format!("    {w} = {value};\n"));
                }
            },
            GlobalKind::Sampler(_) | GlobalKind::Output => {}
        }
    }
    if !errors.is_empty() {
        return Err(errors);
    }
    let entry = names
        .functions
        .iter()
        .rev()
        .find(|(o, _)| *o == r.entry)
        .map_or(r.entry.clone(), |(_, w)| w.clone());
    let output = r
        .globals
        .iter()
        .find(|g| g.kind == GlobalKind::Output)
        .and_then(|g| wgsl_name(&g.name))
        .or_else(|| wgsl_name("glsl_FragColor"))
        .unwrap_or_default();
    if let Some(pass) = pass {
        let (tail, more) = shadertoy(user, names, &body, &entry, pass);
        notes.extend(more);
        return Ok((head, tail, notes));
    }
    body.push_str(&format!("    {entry}();\n    return {output};\n"));
    let mut tail = String::from("\nvar<private> glsl_frag: Fragment;\n");
    for (slot, n) in SLOT_NAMES.iter().enumerate() {
        tail.push_str(&format!(
            "fn glsl_sample_{n}(uv: vec2<f32>) -> vec4<f32> {{ var f = glsl_frag; f.uv = uv; return sample_filtered(tex{slot}, f); }}\n\
             fn glsl_lod_{n}(uv: vec2<f32>, lod: f32) -> vec4<f32> {{ return textureSampleLevel(tex{slot}, trilinear_sampler, uv, lod); }}\n\
             fn glsl_fetch_{n}(p: vec2<i32>, lod: i32) -> vec4<f32> {{ return textureLoad(tex{slot}, p, lod); }}\n\
             fn glsl_size_{n}(lod: i32) -> vec2<i32> {{ return vec2<i32>(textureDimensions(tex{slot}, lod)); }}\n"
        ));
    }
    tail.push_str(&format!("fn fragment(in: Fragment) -> vec4<f32> {{\n{body}}}\n"));
    Ok((head, tail, notes))
}

/// A Shadertoy pass's WGSL after naga's: `buffer_a` … `image` (the pass `pass`) sets
/// Shadertoy's uniforms (the parameters' assignments in `body` too) and calls
/// `mainImage` with `fragCoord` from the bottom left; each channel's reads go where its
/// wiring says (a channel nobody wired reads its default, and a note says so).
fn shadertoy(user: &UserShader, names: &Names, body: &str, entry: &str, pass: &Pass) -> (String, Vec<String>) {
    let wgsl_name = |n: &str| names.globals.iter().find(|(o, _)| o == n).map(|(_, w)| w.clone());
    let function = crate::shader::passes::PASS_FUNCTIONS[pass.id];
    let mut image = format!("fn {function}(p: Pass) -> vec4<f32> {{\n");
    // the parameters (the Fragment is not there in a screen pass)
    image.extend(
        body.lines()
            .filter(|l| !l.contains("glsl_frag"))
            .map(|l| format!("{l}\n")),
    );
    let h = "globals.resolution.y";
    let m = "globals.mouse";
    let resolutions: Vec<String> = pass.channels.iter().map(channels::resolution).collect();
    for (name, value) in [
        ("iResolution", "vec3<f32>(globals.resolution, 1.0)".to_string()),
        ("iTime", "globals.time".into()),
        ("iTimeDelta", "globals.delta".into()),
        ("iFrame", "i32(globals.frame)".into()),
        (
            "iFrameRate",
            "select(60.0, 1.0 / globals.delta, globals.delta > 0.0)".into(),
        ),
        // y from the bottom; the signs of z and w (held, clicked) kept; 0 before a click
        (
            "iMouse",
            format!(
                "vec4<f32>({m}.x, select(0.0, {h} - {m}.y, any({m}.xy != vec2<f32>(0.0))), {m}.z, \
                 select(0.0, sign({m}.w) * ({h} - abs({m}.w)), {m}.w != 0.0))"
            ),
        ),
        ("iDate", "globals.date".into()),
        ("iSampleRate", "44100.0".into()),
        (
            "iChannelResolution",
            format!("array<vec3<f32>, 4>({})", resolutions.join(", ")),
        ),
        (
            "iChannelTime",
            "array<f32, 4>(globals.time, globals.time, globals.time, globals.time)".into(),
        ),
    ] {
        if let Some(w) = wgsl_name(name) {
            image.push_str(&format!("    {w} = {value};\n"));
        }
    }
    // the picture is opaque, as Shadertoy shows it; a buffer keeps all four values
    let result = if pass.id == crate::shader::passes::IMAGE {
        "vec4<f32>(color.rgb, 1.0)"
    } else {
        "color"
    };
    image.push_str("    var color = vec4<f32>(0.0, 0.0, 0.0, 1.0);\n");
    let discarded = wgsl_name("glsl_discarded");
    if let Some(d) = &discarded {
        image.push_str(&format!("    {d} = false;\n"));
    }
    image.push_str(&format!(
        "    {entry}(&color, vec2<f32>(p.pixel.x, {h} - p.pixel.y));\n"
    ));
    // a discarded pixel keeps its buffer's value (the image's is black)
    if let Some(d) = &discarded {
        let kept = match pass.id {
            crate::shader::passes::IMAGE => "vec4<f32>(0.0, 0.0, 0.0, 1.0)".to_string(),
            b => format!(
                "load_channel({}, vec2<i32>(p.pixel), ADDRESS_CLAMP)",
                ["BUFFER_A", "BUFFER_B", "BUFFER_C", "BUFFER_D"][b]
            ),
        };
        image.push_str(&format!("    if {d} {{\n        return {kept};\n    }}\n"));
    }
    image.push_str(&format!("    return {result};\n}}\n"));
    let mut tail = format!("\n{image}");
    let mut notes = Vec::new();
    let (toks, _) = crate::shader::lex::glsl_tokens(&user.text);
    for (k, n) in SLOT_NAMES.iter().enumerate() {
        let c = &pass.channels[k];
        tail.push_str(&channels::stubs(c, &pass.prefix, n));
        let channel = format!("iChannel{k}");
        if !c.wired && toks.iter().any(|t| t.is(&user.text, &channel)) {
            let what = if k == 0 { "the scene's colour" } else { "0 (black)" };
            notes.push(format!(
                "{channel} reads {what}, as nothing wires it: a `// rastertoy: --channel{k} …` line in {} wires it \
                 (buffer_a … buffer_d, tex0 … tex3, keyboard, scene)",
                pass.file
            ));
        }
    }
    (tail, notes)
}

/// `value` (of rastertoy's type) as the GLSL declaration's type `ty` wants it: a vec3
/// of the colour is its rgb, a vec3 iResolution has 1 for its z, as Shadertoy's.
fn fit(value: &str, ty: &str) -> String {
    match (value, ty) {
        ("in.color", "vec3") => "in.color.rgb".into(),
        ("globals.mouse", "vec3") => "globals.mouse.xyz".into(),
        ("globals.mouse", "vec2") => "globals.mouse.xy".into(),
        ("globals.resolution", "vec3") => "vec3<f32>(globals.resolution, 1.0)".into(),
        ("f32(globals.frame)", "int") => "i32(globals.frame)".into(),
        ("f32(globals.frame)", "uint") => "globals.frame".into(),
        _ => value.to_string(),
    }
}
