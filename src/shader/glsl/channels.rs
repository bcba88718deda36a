//! Shadertoy's channels, `iChannel0` … `iChannel3` of a pass, and what each one reads:
//! the scene's colour, a buffer, a texture slot, the keyboard or nothing. A pass file
//! wires them in its `// rastertoy:` lines (`--channel0 buffer_a`,
//! `--channel1 tex0,nearest,repeat`); the WGSL stubs that stand for the reads of each
//! channel are written here, in Shadertoy's coordinates (uv and texel rows from the
//! bottom).

use crate::shader::diagnostics::{Diagnostic, Severity};

/// What a channel reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    /// the scene's colour, as the resolve drew it
    Scene,
    /// buffer 0..4 (Buffer A … D)
    Buffer(usize),
    /// texture slot 0..4 (`--tex0` … `--tex3`)
    Texture(usize),
    /// Shadertoy's keyboard texture: 256×3, rows down, pressed, toggled
    Keyboard,
    /// nothing: reads 0
    Black,
}

/// A channel's filter, as Shadertoy names them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Filter {
    Nearest,
    Linear,
    Mipmap,
}

/// One channel's wiring.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Channel {
    pub source: Source,
    pub filter: Filter,
    pub repeat: bool,
    /// uv (0, 0) at the image's bottom left, as Shadertoy's textures (their `vflip`)
    pub flip: bool,
    /// whether a `// rastertoy:` line wired it (else it reads the default)
    pub wired: bool,
}

impl Channel {
    pub fn new(source: Source) -> Channel {
        Channel {
            source,
            filter: Filter::Linear,
            repeat: false,
            flip: true,
            wired: true,
        }
    }

    /// What an unwired channel reads: the scene for iChannel0, nothing for the others.
    pub fn unwired(k: usize) -> Channel {
        Channel {
            wired: false,
            ..Channel::new(if k == 0 { Source::Scene } else { Source::Black })
        }
    }

    /// The wiring as a `// rastertoy:` line writes it (`tex0,nearest,repeat`).
    pub fn spec(&self) -> String {
        let mut s = match self.source {
            Source::Scene => "scene".to_string(),
            Source::Buffer(b) => format!("buffer_{}", ["a", "b", "c", "d"][b]),
            Source::Texture(t) => format!("tex{t}"),
            Source::Keyboard => "keyboard".into(),
            Source::Black => "black".into(),
        };
        if matches!(self.source, Source::Buffer(_) | Source::Texture(_) | Source::Scene) {
            match self.filter {
                Filter::Nearest => s.push_str(",nearest"),
                Filter::Mipmap => s.push_str(",mipmap"),
                Filter::Linear => {}
            }
            if self.repeat {
                s.push_str(",repeat");
            }
        }
        if matches!(self.source, Source::Texture(_)) && !self.flip {
            s.push_str(",noflip");
        }
        s
    }
}

/// The words a channel's wiring may hold, for the errors.
const SYNTAX: &str = "scene, buffer_a … buffer_d, tex0 … tex3, keyboard or black, then optionally \
                      nearest, linear or mipmap, clamp or repeat, and noflip (a texture's rows top down)";

/// Parses one wiring (`buffer_a`, `tex1,nearest,repeat`).
pub fn parse(value: &str) -> Result<Channel, String> {
    let mut words = value.split(',').map(str::trim);
    let first = words.next().unwrap_or_default();
    let source = match first {
        "scene" => Source::Scene,
        "keyboard" => Source::Keyboard,
        "black" | "none" => Source::Black,
        w => {
            if let Some(b) = w
                .strip_prefix("buffer_")
                .and_then(|l| ["a", "b", "c", "d"].iter().position(|x| *x == l))
            {
                Source::Buffer(b)
            } else if let Some(t) = w
                .strip_prefix("tex")
                .and_then(|n| n.parse::<usize>().ok())
                .filter(|t| *t < 4)
            {
                Source::Texture(t)
            } else {
                return Err(format!("`{w}` is no channel source: a channel reads {SYNTAX}"));
            }
        }
    };
    let mut c = Channel::new(source);
    for w in words {
        match w {
            "nearest" => c.filter = Filter::Nearest,
            "linear" => c.filter = Filter::Linear,
            "mipmap" => c.filter = Filter::Mipmap,
            "clamp" => c.repeat = false,
            "repeat" => c.repeat = true,
            "noflip" => c.flip = false,
            "flip" => c.flip = true,
            _ => return Err(format!("`{w}` is no channel option: a channel reads {SYNTAX}")),
        }
    }
    Ok(c)
}

/// The `--channelN` words of a `// rastertoy:` line: an option and its value (or
/// `--channelN=value`) as (N, value), the other words left.
pub fn split_words(words: &[String]) -> (Vec<(usize, String)>, Vec<String>) {
    let (mut channels, mut rest) = (Vec::new(), Vec::new());
    let mut i = 0;
    while i < words.len() {
        let w = &words[i];
        let (opt, inline) = match w.split_once('=') {
            Some((o, v)) => (o, Some(v.to_string())),
            None => (w.as_str(), None),
        };
        let n = opt
            .strip_prefix("--channel")
            .and_then(|n| n.parse::<usize>().ok())
            .filter(|n| *n < 4);
        match (n, inline) {
            (Some(n), Some(v)) => {
                channels.push((n, v));
                i += 1;
            }
            (Some(n), None) => {
                channels.push((n, words.get(i + 1).cloned().unwrap_or_default()));
                i += 2;
            }
            (None, _) => {
                rest.push(w.clone());
                i += 1;
            }
        }
    }
    (channels, rest)
}

/// The four channels of a pass file of `text` (named `name`), from its `// rastertoy:`
/// lines; an unwired channel reads its default.
pub fn wiring(name: &str, text: &str) -> Result<[Channel; 4], Vec<Diagnostic>> {
    let mut out: [Channel; 4] = std::array::from_fn(Channel::unwired);
    let mut errors = Vec::new();
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        let start = offset;
        offset += line.len();
        let Some(rest) = line.trim_start().strip_prefix("// rastertoy:") else {
            continue;
        };
        let words: Vec<String> = rest.split_whitespace().map(str::to_string).collect();
        for (n, value) in split_words(&words).0 {
            match parse(&value) {
                Ok(c) => out[n] = c,
                Err(m) => {
                    let range = start..start + line.trim_end().len();
                    let mut d = Diagnostic::at(Severity::Error, format!("iChannel{n}: {m}"), name, text, range);
                    d.label = "in this line".into();
                    errors.push(d);
                }
            }
        }
    }
    if errors.is_empty() {
        Ok(out)
    } else {
        Err(errors)
    }
}

/// Shadertoy's uv (rows from the bottom) as the screen's, or as a texture's.
fn flipped(c: &Channel, uv: &str) -> String {
    if c.flip {
        format!("vec2<f32>({uv}.x, 1.0 - {uv}.y)")
    } else {
        uv.to_string()
    }
}

/// The WGSL bodies of the four stubs that stand for channel `c`'s reads
/// (`{prefix}sample_{n}`, `lod`, `fetch`, `size`).
pub fn stubs(c: &Channel, prefix: &str, n: &str) -> String {
    let sig = |f: &str| match f {
        "sample" => format!("fn {prefix}sample_{n}(uv: vec2<f32>) -> vec4<f32>"),
        "lod" => format!("fn {prefix}lod_{n}(uv: vec2<f32>, lod: f32) -> vec4<f32>"),
        "fetch" => format!("fn {prefix}fetch_{n}(p: vec2<i32>, lod: i32) -> vec4<f32>"),
        _ => format!("fn {prefix}size_{n}(lod: i32) -> vec2<i32>"),
    };
    let address = if c.repeat { "ADDRESS_WRAP" } else { "ADDRESS_CLAMP" };
    let filter = if c.filter == Filter::Nearest {
        "FILTER_NEAREST"
    } else {
        "FILTER_BILINEAR"
    };
    let (sample, lod, fetch, size) = match c.source {
        Source::Scene | Source::Buffer(_) => {
            let ch = match c.source {
                Source::Buffer(b) => ["BUFFER_A", "BUFFER_B", "BUFFER_C", "BUFFER_D"][b],
                _ => "SCENE_COLOR",
            };
            let s = format!("sample_channel({ch}, vec2<f32>(uv.x, 1.0 - uv.y), {filter}, {address})");
            (
                s.clone(),
                // a screen channel has one level
                s,
                format!("load_channel({ch}, vec2<i32>(p.x, i32(globals.resolution.y) - 1 - p.y), {address})"),
                "vec2<i32>(globals.resolution)".to_string(),
            )
        }
        Source::Texture(t) => {
            let uv = flipped(c, "uv");
            let repeat = c.repeat;
            let sample = match c.filter {
                Filter::Nearest => format!("glsl_tex_nearest(tex{t}, {uv}, {repeat})"),
                _ => format!("glsl_tex_linear(tex{t}, {uv}, {repeat})"),
            };
            let lod = match c.filter {
                Filter::Mipmap => format!("textureSampleLevel(tex{t}, trilinear_sampler, {uv}, lod)"),
                _ => sample.clone(),
            };
            let row = if c.flip {
                format!("i32(textureDimensions(tex{t}, lod).y) - 1 - p.y")
            } else {
                "p.y".into()
            };
            (
                sample,
                lod,
                format!("textureLoad(tex{t}, vec2<i32>(p.x, {row}), lod)"),
                format!("vec2<i32>(textureDimensions(tex{t}, lod))"),
            )
        }
        // Shadertoy's rows: 0 down, 1 pressed since the last frame, 2 toggled
        Source::Keyboard => (
            "glsl_key(vec2<i32>(floor(uv * vec2<f32>(256.0, 3.0))))".into(),
            "glsl_key(vec2<i32>(floor(uv * vec2<f32>(256.0, 3.0))))".into(),
            "glsl_key(p)".into(),
            "vec2<i32>(256, 3)".into(),
        ),
        Source::Black => (
            "vec4<f32>(0.0)".into(),
            "vec4<f32>(0.0)".into(),
            "vec4<f32>(0.0)".into(),
            "vec2<i32>(0)".into(),
        ),
    };
    format!(
        "{} {{ return {sample}; }}\n{} {{ return {lod}; }}\n{} {{ return {fetch}; }}\n{} {{ return {size}; }}\n",
        sig("sample"),
        sig("lod"),
        sig("fetch"),
        sig("size")
    )
}

/// `iChannelResolution[k]` of channel `c`.
pub fn resolution(c: &Channel) -> String {
    match c.source {
        Source::Scene | Source::Buffer(_) => "vec3<f32>(globals.resolution, 1.0)".into(),
        Source::Texture(t) => format!("vec3<f32>(globals.texture_size[{t}].xy, 1.0)"),
        Source::Keyboard => "vec3<f32>(256.0, 3.0, 1.0)".into(),
        Source::Black => "vec3<f32>(0.0)".into(),
    }
}

/// The helpers the stubs call, once a shader.
pub const HELPERS: &str = "fn glsl_tex_texel(t: texture_2d<f32>, xy: vec2<i32>, repeat: bool) -> vec4<f32> {
    let size = vec2<i32>(textureDimensions(t, 0));
    let wrapped = ((xy % size) + size) % size;
    return textureLoad(t, select(clamp(xy, vec2<i32>(0), size - vec2<i32>(1)), wrapped, repeat), 0);
}
fn glsl_tex_nearest(t: texture_2d<f32>, uv: vec2<f32>, repeat: bool) -> vec4<f32> {
    return glsl_tex_texel(t, vec2<i32>(floor(uv * vec2<f32>(textureDimensions(t, 0)))), repeat);
}
fn glsl_tex_linear(t: texture_2d<f32>, uv: vec2<f32>, repeat: bool) -> vec4<f32> {
    let p = uv * vec2<f32>(textureDimensions(t, 0)) - 0.5;
    let i = vec2<i32>(floor(p));
    let f = p - floor(p);
    let a = mix(glsl_tex_texel(t, i, repeat), glsl_tex_texel(t, i + vec2<i32>(1, 0), repeat), f.x);
    let b = mix(glsl_tex_texel(t, i + vec2<i32>(0, 1), repeat), glsl_tex_texel(t, i + vec2<i32>(1, 1), repeat), f.x);
    return mix(a, b, f.y);
}
fn glsl_key(p: vec2<i32>) -> vec4<f32> {
    let on = p.x >= 0 && p.x < 256 && p.y >= 0 && p.y < 3 && rt_key_bit(u32(p.y), u32(p.x));
    return vec4<f32>(select(0.0, 1.0, on), 0.0, 0.0, 0.0);
}
";
