//! GLSL fragment files in the style of the lecture notes (`varying vec2 uv; uniform
//! sampler2D myTexture; … gl_FragColor = …`, or GLSL 3/4's `in`/`out`/`texture`) run as the
//! mesh's fragment stage.
//!
//! The file is rewritten, token by token, into the GLSL 4.50 naga's front end reads: the
//! qualifiers of its inputs, uniforms and output are blanked (they become private
//! globals, so every byte after keeps its offset), `gl_FragColor` is renamed, sampler
//! calls go to stubs, and a `main` that calls the file's entry follows it. naga parses and
//! validates that, so every mistake is reported at the user's line and column (the few
//! edits that change lengths are in a source map). The module is then renamed (every
//! global, function and type by its index, so nothing can clash with the prelude), its
//! entry point dropped, and written as WGSL; rastertoy's `fragment()` sets the globals
//! from the interpolated attributes, the scene and the `// @param` values, and calls the
//! entry. Inputs match by name (`uv`, `norm`, …), uniforms by name (`lightDir`, `time`,
//! …); any other uniform becomes a parameter.

use super::diagnostics::{Diagnostic, Severity};
use super::lex::{self, Kind};
use super::source::UserShader;
use scan::{Mapped, SLOT_NAMES};

mod adapter;
mod scan;

/// File extensions of GLSL fragment files.
const EXTENSIONS: [&str; 3] = ["frag", "glsl", "fs"];

/// Whether `user` is a GLSL fragment file: by its extension, or, for a file of another
/// name, by its text (a `void` function or `gl_FragColor`, and no WGSL `fn`).
pub fn is_glsl(user: &UserShader) -> bool {
    let ext = std::path::Path::new(&user.name)
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    if EXTENSIONS.contains(&ext.as_str()) {
        return true;
    }
    let (toks, _) = lex::tokens(&user.text);
    let t = &user.text;
    let wgsl = toks.iter().any(|k| k.is(t, "fn"));
    let glsl = toks
        .windows(3)
        .any(|w| w[0].is(t, "void") && w[1].kind == Kind::Ident && w[2].punct('('))
        || toks.iter().any(|k| k.is(t, "gl_FragColor"));
    glsl && !wgsl
}

/// What a translation gave: WGSL for the composer, and what to tell the user.
pub struct Translated {
    pub wgsl: String,
    pub notes: Vec<String>,
}

/// The file translated to WGSL that the composer takes, or the errors at the user's
/// lines.
pub fn translate(user: &UserShader, caps: naga::valid::Capabilities) -> Result<Translated, Vec<Diagnostic>> {
    let t = &user.text;
    let r = scan::scan(user);
    if !r.errors.is_empty() {
        return Err(r.errors);
    }
    let mapped = Mapped::build(t, &r.edits, &r.entry, r.shadertoy);
    let at = |span: naga::Span, m: String, label: String| {
        let range = span.to_range().unwrap_or(0..0);
        let (s, e) = (mapped.to_user(range.start), mapped.to_user(range.end));
        let mut d = Diagnostic::at(Severity::Error, m, &user.name, t, s..e.max(s));
        d.label = label;
        d
    };
    let mut frontend = naga::front::glsl::Frontend::default();
    let options = naga::front::glsl::Options::from(naga::ShaderStage::Fragment);
    let mut module = frontend.parse(&options, &mapped.text).map_err(|errors| {
        errors
            .errors
            .iter()
            .map(|e| at(e.meta, plain_glsl(&e.kind.to_string()), String::new()))
            .collect::<Vec<_>>()
    })?;
    let mut validator = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), caps);
    if let Err(e) = validator.validate(&module) {
        // the narrowest place it names (an expression, rather than its function)
        let (span, label) = e
            .spans()
            .filter(|(s, _)| s.to_range().is_some_and(|r| !r.is_empty()))
            .min_by_key(|(s, _)| s.to_range().map_or(usize::MAX, |r| r.len()))
            .map_or((naga::Span::default(), String::new()), |(s, l)| (*s, l.to_string()));
        let (span, message, label) = match plain_validation(&module, e.as_inner()) {
            Some(m) => m,
            None => (
                span,
                crate::shader::spelling::readable(&error_chain(e.as_inner()), Some(&module)),
                crate::shader::spelling::readable(&label, Some(&module)),
            ),
        };
        let mut d = at(span, message, label);
        if d.message.starts_with("a vec4 is assigned to a vec3") {
            d.notes
                .push("a vec4 is four values (r, g, b, a): `.rgb` is its colour as a vec3".into());
        }
        return Err(vec![d]);
    }
    let names = rename(&mut module);
    module.entry_points.clear();
    let info = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), caps)
        .validate(&module)
        .map_err(|e| vec![internal(user, &error_chain(e.as_inner()))])?;
    let mut wgsl = naga::back::wgsl::write_string(&module, &info, naga::back::wgsl::WriterFlags::empty())
        .map_err(|e| vec![internal(user, &e.to_string())])?;
    for n in SLOT_NAMES {
        for stub in ["glsl_sample", "glsl_lod", "glsl_fetch", "glsl_size"] {
            remove_function(&mut wgsl, &format!("{stub}_{n}"));
        }
    }
    adapter::adapter(user, &r, &names).map(|(head, tail, notes)| Translated {
        wgsl: format!("{head}{wgsl}{tail}"),
        notes,
    })
}

/// What the composer said of the translated WGSL, for the user's GLSL file: the message,
/// at no line (the line is of the translation).
pub fn untranslated(user: &UserShader, d: &Diagnostic) -> Diagnostic {
    let mut out = Diagnostic::file_level(d.severity, d.message.clone(), &user.name);
    out.notes = d.notes.clone();
    out
}

fn internal(user: &UserShader, m: &str) -> Diagnostic {
    Diagnostic::file_level(
        Severity::Error,
        format!("rastertoy could not translate this GLSL file to WGSL ({m}); this is a bug in rastertoy"),
        &user.name,
    )
}

/// The validation errors learners make most, in GLSL's words, at the place they would
/// point to: (place, message, label).
fn plain_validation(module: &naga::Module, e: &naga::valid::ValidationError) -> Option<(naga::Span, String, String)> {
    use naga::valid::{FunctionError, ValidationError};
    let ValidationError::Function { handle, source, .. } = e else {
        return None;
    };
    let f = &module.functions[*handle];
    match source {
        FunctionError::InvalidStoreTypes { pointer, value } => {
            // the value assigned, not the variable's declaration
            let span = f.expressions.get_span(*value);
            let value = glsl_type_name(&crate::shader::validate::expression_type(module, f, *value)?);
            let pointer = crate::shader::validate::expression_type(module, f, *pointer)?;
            let target = pointer
                .strip_prefix("ptr<")
                .and_then(|p| p.strip_suffix('>'))
                .and_then(|p| p.split_once(", ").map(|(_, t)| t.to_string()))
                .unwrap_or(pointer);
            let target = glsl_type_name(&target);
            Some((
                span,
                format!("a {value} is assigned to a {target}: the two types must be the same"),
                format!("a {value}, where a {target} is wanted"),
            ))
        }
        _ => None,
    }
}

/// A WGSL type as GLSL spells it (`vec4<f32>` is a vec4, `f32` a float).
fn glsl_type_name(wgsl: &str) -> String {
    let w = wgsl.trim_matches('`');
    match w {
        "f32" => "float".into(),
        "i32" => "int".into(),
        "u32" => "uint".into(),
        _ => w
            .replace("vec2<f32>", "vec2")
            .replace("vec3<f32>", "vec3")
            .replace("vec4<f32>", "vec4")
            .replace("<i32>", "i")
            .replace("<u32>", "u"),
    }
}

/// naga's error and its sources, as one line.
fn error_chain(e: &dyn std::error::Error) -> String {
    let mut m = e.to_string();
    let mut s = e.source();
    while let Some(x) = s {
        m.push_str(": ");
        m.push_str(&x.to_string());
        s = x.source();
    }
    m
}

/// naga's GLSL messages in a student's words, where they are cryptic.
fn plain_glsl(m: &str) -> String {
    if let Some(rest) = m.strip_prefix("Unknown variable: ") {
        return format!("`{rest}` is not declared");
    }
    if m.contains("glsl_FragColor") {
        return m.replace("glsl_FragColor", "gl_FragColor");
    }
    // a texture read whose arguments fit none of the slot's functions
    if ["glsl_sample_", "glsl_lod_", "glsl_fetch_", "glsl_size_"]
        .iter()
        .any(|s| m.contains(s))
    {
        return "this texture read does not fit a 2D texture: texture() and texture2D() take a vec2 \
                (a vec3 direction reads a cubemap, which rastertoy does not have), texelFetch() an ivec2 \
                and a level"
            .into();
    }
    m.replace("glsl_user_main", "main")
}

/// The WGSL names of the module's globals, functions and types, which are renamed by
/// their index so that none can clash with rastertoy's prelude: the user's name → the
/// name in the WGSL.
pub(super) struct Names {
    pub(super) globals: Vec<(String, String)>,
    pub(super) functions: Vec<(String, String)>,
}

fn rename(module: &mut naga::Module) -> Names {
    let mut names = Names {
        globals: Vec::new(),
        functions: Vec::new(),
    };
    for (h, g) in module.global_variables.iter_mut() {
        let new = format!("glsl_g{}_v", h.index());
        if let Some(old) = g.name.replace(new.clone()) {
            names.globals.push((old, new));
        }
    }
    for (h, f) in module.functions.iter_mut() {
        let old = f.name.clone().unwrap_or_default();
        let new = if old.starts_with("glsl_") && SLOT_NAMES.iter().any(|n| old.ends_with(&format!("_{n}"))) {
            old.clone()
        } else {
            format!("glsl_f{}_v", h.index())
        };
        f.name = Some(new.clone());
        names.functions.push((old, new));
    }
    let types: Vec<_> = module.types.iter().map(|(h, _)| h).collect();
    for h in types {
        let ty = &module.types[h];
        if ty.name.is_some() {
            let mut ty = ty.clone();
            ty.name = Some(format!("glsl_t{}_v", h.index()));
            module.types.replace(h, ty);
        }
    }
    names
}

/// Takes `fn NAME(…) … { … }` out of naga's WGSL (a stub whose body rastertoy gives).
fn remove_function(wgsl: &mut String, name: &str) {
    let Some(start) = wgsl.find(&format!("fn {name}(")) else {
        return;
    };
    if let Some(end) = wgsl[start..].find("\n}\n") {
        wgsl.replace_range(start..start + end + 3, "");
    }
}
