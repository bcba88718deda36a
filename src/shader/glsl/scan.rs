//! The scan of a GLSL file: its inputs, uniforms, samplers and output, the edits that make
//! it the GLSL 4.50 naga reads, and the map from naga's offsets back to the user's.

use crate::shader::diagnostics::{Diagnostic, Severity};
use crate::shader::lex::{self, Kind, Token};
use crate::shader::source::UserShader;
use std::ops::Range;

use super::web;

/// One declaration at the top level of the file, as the scan found it.
pub(super) struct Global {
    pub(super) name: String,
    pub(super) ty: String,
    /// the declaration's byte range (for diagnostics)
    pub(super) range: Range<usize>,
    pub(super) kind: GlobalKind,
}

#[derive(Clone, Copy, PartialEq)]
pub(super) enum GlobalKind {
    Input,
    Uniform,
    Sampler(usize),
    Output,
}

/// The rewriting of the user's text into naga's GLSL: (range of the user's text, what
/// stands there instead), in order, and what the scan found.
pub(super) struct Rewrite {
    pub(super) edits: Vec<(Range<usize>, String)>,
    pub(super) globals: Vec<Global>,
    pub(super) entry: String,
    pub(super) errors: Vec<Diagnostic>,
    /// a Shadertoy shader: `mainImage` runs as the image pass
    pub(super) shadertoy: bool,
    /// it takes derivatives (dFdx, dFdy, fwidth), which read stand-ins
    pub(super) derivatives: bool,
}

/// Shadertoy's uniforms, which its shaders read without declaring them (private globals
/// that the image pass sets).
const SHADERTOY_UNIFORMS: &str = "vec3 iResolution; float iTime; float iTimeDelta; int iFrame; float iFrameRate; \
     vec4 iMouse; vec4 iDate; float iSampleRate; vec3 iChannelResolution[4]; float iChannelTime[4];\n";

/// Shadertoy's channels, which its shaders read without declaring them.
pub(super) const CHANNELS: [&str; 4] = ["iChannel0", "iChannel1", "iChannel2", "iChannel3"];

const QUALIFIERS: [&str; 10] = [
    "varying",
    "in",
    "uniform",
    "out",
    "flat",
    "smooth",
    "noperspective",
    "highp",
    "mediump",
    "lowp",
];

pub(super) fn scan(user: &UserShader) -> Rewrite {
    let t = &user.text;
    let (toks, _) = lex::glsl_tokens(t);
    let mut r = Rewrite {
        edits: Vec::new(),
        globals: Vec::new(),
        entry: String::new(),
        errors: Vec::new(),
        shadertoy: false,
        derivatives: false,
    };
    let err = |range: Range<usize>, m: String, label: &str| {
        let mut d = Diagnostic::at(Severity::Error, m, &user.name, t, range);
        d.label = label.into();
        d
    };
    // preprocessor lines naga's does not take: #version and #extension (it takes its own)
    for line in line_ranges(t) {
        let s = t[line.clone()].trim_start();
        if s.starts_with("#version") || s.starts_with("#extension") {
            r.edits.push((line.clone(), String::new()));
        }
    }
    let mut depth = 0i32;
    let mut k = 0;
    let mut samplers = 0usize;
    let mut voids: Vec<String> = Vec::new();
    while k < toks.len() {
        let tok = &toks[k];
        // braces and parentheses: a function's parameters (`out vec4 fragColor`) are no
        // global's declaration
        match tok.kind {
            Kind::Punct('{') | Kind::Punct('(') => depth += 1,
            Kind::Punct('}') | Kind::Punct(')') => depth -= 1,
            _ => {}
        }
        if tok.is(t, "gl_FragColor") {
            r.edits.push((tok.range.clone(), "glsl_FragColor".into()));
        }
        // `const in float x`, a parameter naga's front end does not parse: `in float x`
        if tok.is(t, "const") && toks.get(k + 1).is_some_and(|n| n.is(t, "in")) {
            r.edits.push((tok.range.clone(), String::new()));
        }
        if depth != 0 || tok.kind != Kind::Ident {
            k += 1;
            continue;
        }
        let word = tok.text(t);
        if word == "precision" {
            let end = statement_end(&toks, t, k);
            r.edits.push((tok.range.start..end, String::new()));
            k = next_after(&toks, end);
            continue;
        }
        if word == "void"
            && toks.get(k + 1).is_some_and(|n| n.kind == Kind::Ident)
            && toks.get(k + 2).is_some_and(|n| n.punct('('))
        {
            let params_empty = toks.get(k + 3).is_some_and(|n| n.punct(')') || n.is(t, "void"));
            if params_empty {
                voids.push(toks[k + 1].text(t).to_string());
            }
        }
        if word == "attribute" {
            r.errors.push(err(
                tok.range.clone(),
                "`attribute` declares a vertex shader's input; a fragment shader reads `varying` (or `in`) values"
                    .into(),
                "a vertex shader's input",
            ));
        }
        // a declaration: [layout(…)] qualifiers… type name[, name…];
        let start = k;
        let mut q = k;
        let mut layout = None;
        if toks[q].is(t, "layout") && toks.get(q + 1).is_some_and(|n| n.punct('(')) {
            let close = (q..toks.len()).find(|&i| toks[i].punct(')')).unwrap_or(q);
            layout = Some(toks[q].range.start..toks[close].range.end);
            q = close + 1;
        }
        let mut quals = Vec::new();
        while let Some(n) = toks.get(q).filter(|n| QUALIFIERS.iter().any(|w| n.is(t, w))) {
            quals.push(n.clone());
            q += 1;
        }
        let role = quals.iter().find_map(|n| match n.text(t) {
            "varying" | "in" => Some(GlobalKind::Input),
            "uniform" => Some(GlobalKind::Uniform),
            "out" => Some(GlobalKind::Output),
            _ => None,
        });
        let Some(mut role) = role else {
            k += 1;
            continue;
        };
        let (Some(ty), Some(name)) = (toks.get(q), toks.get(q + 1)) else {
            k += 1;
            continue;
        };
        let ty_text = ty.text(t).to_string();
        let end = statement_end(&toks, t, q);
        if ty_text.starts_with("sampler") {
            if ty_text != "sampler2D" {
                r.errors.push(err(
                    ty.range.clone(),
                    format!("`{ty_text}` is not supported: rastertoy's textures are 2D (sampler2D, --tex0 … --tex3)"),
                    "not a 2D texture",
                ));
            } else if samplers == 4 {
                r.errors.push(err(
                    name.range.clone(),
                    "a fifth sampler2D: rastertoy has four textures, --tex0 … --tex3".into(),
                    "a fifth texture",
                ));
            }
            role = GlobalKind::Sampler(samplers);
            samplers += 1;
            // the whole declaration goes: its calls go to the slot's functions
            r.edits.push((toks[start].range.start..end, String::new()));
        } else {
            if let Some(l) = layout {
                r.edits.push((l, String::new()));
            }
            for n in &quals {
                r.edits.push((n.range.clone(), String::new()));
            }
        }
        r.globals.push(Global {
            name: name.text(t).to_string(),
            ty: ty_text,
            range: toks[start].range.start..end,
            kind: role,
        });
        k = next_after(&toks, end);
    }
    // Shadertoy's entry: an image pass over the scene, its channels the slots' samplers
    r.shadertoy = main_image_at(&toks, t).is_some();
    if r.shadertoy {
        for (k, name) in CHANNELS.iter().enumerate() {
            r.globals.push(Global {
                name: name.to_string(),
                ty: "sampler2D".into(),
                range: 0..0,
                kind: GlobalKind::Sampler(k),
            });
        }
    }
    // a file cut off inside a block (an editor's save while the user types): said at
    // its end, before naga reads the main that follows it
    // (the braces of `#if` branches after the first are not counted: one of them is read)
    let inactive = web::inactive_lines(t);
    let active: Vec<&Token> = toks
        .iter()
        .filter(|k| !inactive.iter().any(|r| r.contains(&k.range.start)))
        .collect();
    let mut open = Vec::new();
    for tok in &active {
        if tok.punct('{') {
            open.push(tok.range.clone());
        } else if tok.punct('}') {
            open.pop();
        }
    }
    if let Some(first) = open.first() {
        let line = t[..first.start].matches('\n').count() + 1;
        let end = t.trim_end().len();
        r.errors.push(err(
            end..end,
            format!("the file ends inside the block opened at line {line}: a `}}` is missing"),
            "the file ends here",
        ));
        return r;
    }
    // sampler calls: texture2D(s, uv) / texture(s, uv) → glsl_sample_x(uv), …
    let mut slots: Vec<(String, usize)> = r
        .globals
        .iter()
        .filter_map(|g| match g.kind {
            GlobalKind::Sampler(s) => Some((g.name.clone(), s)),
            _ => None,
        })
        .collect();
    // `#define CH iChannel0`: CH is the channel too (the name defined is left as it is)
    let mut defined = Vec::new();
    for (k, w) in toks.windows(4).enumerate() {
        let ends_line = toks
            .get(k + 4)
            .is_none_or(|n| t[w[3].range.end..n.range.start].contains('\n'));
        if w[0].punct('#') && w[1].is(t, "define") && w[2].kind == Kind::Ident && ends_line {
            if let Some(&(_, slot)) = slots.iter().find(|(n, _)| w[3].is(t, n)) {
                slots.push((w[2].text(t).to_string(), slot));
                defined.push(w[2].range.start);
            }
        }
    }
    web::unsized_arrays(&toks, &mut r.edits);
    for tok in &toks {
        let word = tok.text(t);
        // precision anywhere (a parameter's `lowp vec2`): naga's front end takes it in
        // few places, and it means nothing to a GPU of today
        if ["highp", "mediump", "lowp"].contains(&word) {
            r.edits.push((tok.range.clone(), String::new()));
        }
        // words GLSL ES leaves free and desktop GLSL 4.50 keeps (`vec3 sample = …`)
        if ["buffer", "shared", "sample", "restrict", "readonly", "writeonly"].contains(&word) {
            r.edits.push((tok.range.clone(), format!("glsl_kw_{word}")));
        }
    }
    web::fall_off_returns(&active, t, &mut r.edits);
    web::derivatives(&toks, t, &mut r);
    if r.shadertoy {
        web::discards(&toks, t, &mut r.edits);
    }
    // a sampler as a function's parameter (`vec4 tap(sampler2D s, vec2 uv)`): an int,
    // the slot it stands for, whose reads go to the `_any` stubs
    // (a sampler3D's or samplerCube's too: their reads, with a vec3, read 0)
    let mut params: Vec<String> = Vec::new();
    for (k, tok) in toks.iter().enumerate() {
        let sampler = ["sampler2D", "sampler3D", "samplerCube"].iter().any(|s| tok.is(t, s));
        if !sampler || toks.get(k + 1).is_none_or(|n| n.kind != Kind::Ident) {
            continue;
        }
        let before = toks[..k]
            .iter()
            .rev()
            .find(|p| !["in", "const", "highp", "mediump", "lowp"].iter().any(|q| p.is(t, q)));
        if before.is_some_and(|p| p.punct('(') || p.punct(',')) {
            r.edits.push((tok.range.clone(), "int".into()));
            let name = toks[k + 1].text(t);
            params.push(name.to_string());
            // a parameter named `sampler`, a type's name to naga's front end
            if name == "sampler" {
                for n in toks.iter().filter(|n| n.is(t, "sampler")) {
                    r.edits.push((n.range.clone(), "glsl_sampler_arg".into()));
                }
                params.push("glsl_sampler_arg".into());
            }
        }
    }
    // a function-like macro's parameters (`#define texel(a, p) texelFetch(a, p, 0)`): a
    // texture read of one is of whatever channel the macro is given
    for (k, w) in toks.windows(4).enumerate() {
        if !(w[0].punct('#') && w[1].is(t, "define") && w[2].kind == Kind::Ident && w[3].punct('(')) {
            continue;
        }
        // the parameter list right after the name, as the preprocessor reads it
        if w[2].range.end != w[3].range.start {
            continue;
        }
        for n in toks[k + 4..].iter().take_while(|n| !n.punct(')')) {
            if n.kind == Kind::Ident {
                params.push(n.text(t).to_string());
            }
        }
    }
    web::local_array_sizes(&toks, t, &mut r.edits);
    // sampler calls: texture2D(s, uv) / texture(s, uv) → glsl_sample_x(uv), …; a bias
    // (texture's third argument) and textureGrad's derivatives are dropped
    for (k, w) in toks.windows(4).enumerate() {
        let (f, open, s, comma) = (&w[0], &w[1], &w[2], &w[3]);
        if f.kind != Kind::Ident || !open.punct('(') || !comma.punct(',') {
            continue;
        }
        let slot = match slots.iter().find(|(n, _)| s.is(t, n)) {
            Some(&(_, slot)) => SLOT_NAMES[slot.min(3)],
            None if params.iter().any(|p| s.is(t, p)) => "any",
            None => continue,
        };
        let (stub, kept) = match f.text(t) {
            "texture2D" | "texture" => ("glsl_sample", 1),
            "textureGrad" | "texture2DGradEXT" => ("glsl_sample", 1),
            "texture2DLod" | "textureLod" | "texture2DLodEXT" => ("glsl_lod", 2),
            "texelFetch" => ("glsl_fetch", 2),
            "textureSize" => ("glsl_size", 1),
            _ => continue,
        };
        let arg = match s.text(t) {
            _ if slot != "any" => String::new(),
            "sampler" => "glsl_sampler_arg, ".into(),
            name => format!("{name}, "),
        };
        r.edits
            .push((f.range.start..comma.range.end, format!("{stub}_{slot}({arg}")));
        // the commas between the arguments after the sampler, and the closing parenthesis
        let mut depth = 0;
        let mut commas = Vec::new();
        for n in &toks[k + 4..] {
            match n.kind {
                Kind::Punct('(') | Kind::Punct('[') => depth += 1,
                Kind::Punct(')') | Kind::Punct(']') if depth > 0 => depth -= 1,
                Kind::Punct(')') => {
                    if let Some(c) = commas.get(kept - 1) {
                        r.edits.push((*c..n.range.start, String::new()));
                    }
                    break;
                }
                Kind::Punct(',') if depth == 0 => commas.push(n.range.start),
                _ => {}
            }
        }
    }
    // a channel or sampler passed on (to a function that takes a sampler2D): its slot
    for tok in &toks {
        let Some(&(_, slot)) = slots.iter().find(|(n, _)| tok.is(t, n)) else {
            continue;
        };
        if defined.contains(&tok.range.start) {
            continue;
        }
        if !r
            .edits
            .iter()
            .any(|(e, _)| e.start <= tok.range.start && tok.range.end <= e.end)
        {
            r.edits.push((tok.range.clone(), slot.min(3).to_string()));
        }
    }
    // the entry: main, or the one void function without parameters
    r.entry = if r.shadertoy {
        // a main of the file's own (a binding for another tool) is never called
        for tok in toks.iter().filter(|k| k.is(t, "main")) {
            r.edits.push((tok.range.clone(), "glsl_user_main".into()));
        }
        "mainImage".into()
    } else if voids.iter().any(|v| v == "main") {
        for tok in toks.iter().filter(|k| k.is(t, "main")) {
            r.edits.push((tok.range.clone(), "glsl_user_main".into()));
        }
        "glsl_user_main".into()
    } else if voids.len() == 1 {
        voids[0].clone()
    } else {
        let m = if voids.is_empty() {
            "a GLSL fragment file needs an entry: `void main()` or one `void` function without parameters".to_string()
        } else {
            format!(
                "which function is the entry? There is no `void main()`, and {} `void` functions without parameters ({}): name the one to run `main`",
                voids.len(),
                voids.join(", ")
            )
        };
        r.errors.push(Diagnostic::file_level(Severity::Error, m, &user.name));
        String::new()
    };
    r.edits.sort_by_key(|(range, _)| (range.start, range.end));
    r.edits.dedup_by(|a, b| a.0.start < b.0.end);
    r
}

/// Where `void mainImage(` starts in `toks` (a Shadertoy shader's entry), if it does.
pub(super) fn main_image_at(toks: &[Token], t: &str) -> Option<usize> {
    toks.windows(3)
        .position(|w| w[0].is(t, "void") && w[1].is(t, "mainImage") && w[2].punct('('))
}

/// The texture slots, as the stubs name them (naga's namer adds `_` to a name that ends
/// in a digit).
pub(super) const SLOT_NAMES: [&str; 4] = ["a", "b", "c", "d"];

/// What stands before the user's text in naga's GLSL: the output and the stubs.
fn stubs(shadertoy: bool) -> String {
    let mut s = String::from("#version 450\nvec4 glsl_FragColor;\nbool glsl_discarded;\n");
    s.push_str(&web::stand_ins());
    if shadertoy {
        s.push_str(SHADERTOY_UNIFORMS);
    }
    for n in SLOT_NAMES {
        // the vec3 overloads read a cubemap, which rastertoy has not: they stay, and read 0
        s.push_str(&format!(
            "vec4 glsl_sample_{n}(vec2 uv) {{ return vec4(0.0); }}\n\
             vec4 glsl_lod_{n}(vec2 uv, float lod) {{ return vec4(0.0); }}\n\
             vec4 glsl_fetch_{n}(ivec2 p, int lod) {{ return vec4(0.0); }}\n\
             ivec2 glsl_size_{n}(int lod) {{ return ivec2(0); }}\n\
             vec4 glsl_sample_{n}(vec3 d) {{ return vec4(0.0); }}\n\
             vec4 glsl_lod_{n}(vec3 d, float lod) {{ return vec4(0.0); }}\n"
        ));
    }
    // a sampler passed to a function: the slot's number
    for (f, params, args, ty, zero) in [
        ("sample", "vec2 uv", "uv", "vec4", "vec4(0.0)"),
        ("sample", "vec3 d", "d", "vec4", "vec4(0.0)"),
        ("lod", "vec2 uv, float lod", "uv, lod", "vec4", "vec4(0.0)"),
        ("lod", "vec3 d, float lod", "d, lod", "vec4", "vec4(0.0)"),
        ("fetch", "ivec2 p, int lod", "p, lod", "vec4", "vec4(0.0)"),
        ("size", "int lod", "lod", "ivec2", "ivec2(0)"),
    ] {
        s.push_str(&format!("{ty} glsl_{f}_any(int s, {params}) {{\n"));
        for (k, n) in SLOT_NAMES.iter().enumerate() {
            s.push_str(&format!("    if (s == {k}) return glsl_{f}_{n}({args});\n"));
        }
        s.push_str(&format!("    return {zero};\n}}\n"));
    }
    s
}

fn line_ranges(t: &str) -> Vec<Range<usize>> {
    let mut out = Vec::new();
    let mut start = 0;
    for (i, c) in t.char_indices() {
        if c == '\n' {
            out.push(start..i);
            start = i + 1;
        }
    }
    if start < t.len() {
        out.push(start..t.len());
    }
    out
}

/// The byte after the `;` that ends the statement from token `k`.
fn statement_end(toks: &[Token], _t: &str, k: usize) -> usize {
    toks[k..]
        .iter()
        .find(|n| n.punct(';'))
        .map_or_else(|| toks.last().map_or(0, |n| n.range.end), |n| n.range.end)
}

fn next_after(toks: &[Token], end: usize) -> usize {
    toks.iter().position(|n| n.range.start >= end).unwrap_or(toks.len())
}

/// naga's GLSL text, and a map from its offsets back to the user's.
pub(super) struct Mapped {
    pub(super) text: String,
    /// (offset in `text`, offset in the user's text) where each run of the user's text
    /// starts; before the first, the stubs
    pub(super) runs: Vec<(usize, usize)>,
    pub(super) user_len: usize,
}

impl Mapped {
    pub(super) fn build(user: &str, edits: &[(Range<usize>, String)], entry: &str, shadertoy: bool) -> Mapped {
        let mut text = stubs(shadertoy);
        let mut runs = Vec::new();
        let mut at = 0;
        for (range, with) in edits {
            runs.push((text.len(), at));
            text.push_str(&user[at..range.start]);
            runs.push((text.len(), range.start));
            text.push_str(with);
            at = range.end;
        }
        runs.push((text.len(), at));
        text.push_str(&user[at..]);
        runs.push((text.len(), user.len()));
        text.push_str(&if shadertoy {
            format!("\nvoid main() {{ vec4 c; {entry}(c, vec2(0.0)); }}\n")
        } else {
            format!("\nvoid main() {{ {entry}(); }}\n")
        });
        Mapped {
            text,
            runs,
            user_len: user.len(),
        }
    }

    /// The user's offset of naga's offset `off` (the start of an edit for a place in
    /// it; the end of the file for our own code after it).
    pub(super) fn to_user(&self, off: usize) -> usize {
        match self.runs.iter().rposition(|(o, _)| *o <= off) {
            None => 0,
            Some(i) => {
                let (o, u) = self.runs[i];
                let next_u = self.runs.get(i + 1).map_or(self.user_len, |r| r.1);
                (u + (off - o)).min(next_u.max(u)).min(self.user_len)
            }
        }
    }
}
