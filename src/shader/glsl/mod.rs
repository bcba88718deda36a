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
use super::passes;
use super::source::UserShader;
use scan::{Mapped, SLOT_NAMES};

mod adapter;
pub mod channels;
pub mod import;
mod joined;
pub mod project;
mod scan;
mod web;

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
    let (toks, _) = lex::glsl_tokens(&user.text);
    let t = &user.text;
    let wgsl = toks.iter().any(|k| k.is(t, "fn"));
    let glsl = toks
        .windows(3)
        .any(|w| w[0].is(t, "void") && w[1].kind == Kind::Ident && w[2].punct('('))
        || toks.iter().any(|k| k.is(t, "gl_FragColor"));
    glsl && !wgsl
}

/// What a translation gave: WGSL for the composer, what to tell the user, and the
/// GLSL files read (the root first).
pub struct Translated {
    pub wgsl: String,
    pub notes: Vec<String>,
    pub files: Vec<(String, String)>,
    /// the inspector's recording sites, where the translation was for its debug render
    pub sites: Vec<crate::shader::values::Site>,
}

/// The file translated to WGSL that the composer takes, or the errors at the user's
/// lines. A Shadertoy image file named `image` brings the buffers and Common of its
/// folder (see [`project`]).
///
/// `debug`: the translation records its named values for the inspector's debug render
/// (shader/values), its sites in `sites`.
pub fn translate(
    user: &UserShader,
    caps: naga::valid::Capabilities,
    debug: bool,
) -> Result<Translated, Vec<Diagnostic>> {
    let entry = |text: &str| scan::main_image_at(&lex::glsl_tokens(text).0, text).is_some();
    // the folder's other passes (none unless the file is named `image`); its Common may
    // define the entry (in a macro the image file names)
    let parts = project::parts(user);
    let common_entry = || {
        parts
            .as_ref()
            .ok()
            .and_then(|p| p.common.as_ref())
            .is_some_and(|c| entry(&c.text))
    };
    if !entry(&user.text) && !common_entry() {
        let t = translate_one(user, None, None, caps, debug.then_some(0))?;
        return Ok(Translated {
            wgsl: format!("{}{}{}", t.head, t.wgsl, t.tail),
            notes: t.notes,
            files: t.files,
            sites: t.sites,
        });
    }
    let parts = parts?;
    let passes = parts
        .buffers
        .iter()
        .enumerate()
        .filter_map(|(b, u)| u.as_ref().map(|u| (b, u)))
        .chain(std::iter::once((passes::IMAGE, user)));
    let (mut head, mut body) = (String::new(), String::new());
    let mut out = Translated {
        wgsl: String::new(),
        notes: Vec::new(),
        files: Vec::new(),
        sites: Vec::new(),
    };
    for (id, u) in passes {
        let pass = adapter::Pass {
            id,
            prefix: format!("glsl_{}", ["a", "b", "c", "d", "i"][id]),
            file: u.name.clone(),
            channels: channels::wiring(&u.name, &u.text)?,
        };
        let t = translate_one(
            u,
            parts.common.as_ref(),
            Some(&pass),
            caps,
            debug.then_some(out.sites.len()),
        )?;
        out.sites.extend(t.sites.iter().cloned());
        // a parameter that two passes declare is one parameter
        for line in t.head.lines() {
            let name = |l: &str| l.split(':').next().map(str::trim).map(str::to_string);
            if !head.lines().any(|h| name(h) == name(line)) {
                head.push_str(line);
                head.push('\n');
            }
        }
        body.push_str(&t.wgsl);
        body.push_str(&t.tail);
        out.notes.extend(t.notes);
        for f in t.files {
            if !out.files.iter().any(|(n, _)| *n == f.0) {
                out.files.push(f);
            }
        }
    }
    // the scene under the passes: the default shader's
    out.wgsl = format!(
        "{head}{body}\n{}\n{}",
        channels::HELPERS,
        UserShader::default_shader().text
    );
    Ok(out)
}

/// One file translated: the `// @param` lines, naga's WGSL, what follows it, the notes
/// and the files read.
struct One {
    head: String,
    wgsl: String,
    tail: String,
    notes: Vec<String>,
    files: Vec<(String, String)>,
    sites: Vec<crate::shader::values::Site>,
}

/// A GLSL module's spans (into `mapped`'s text) in the user's files.
struct GlslMap<'a> {
    mapped: &'a Mapped,
    joined: &'a joined::Joined,
}

impl crate::shader::values::SourceMap for GlslMap<'_> {
    fn text(&self) -> &str {
        &self.mapped.text
    }

    fn place(&self, span: naga::Span) -> (String, usize, usize) {
        let at = span.to_range().map_or(0, |r| self.mapped.to_user(r.start));
        let (file, offset) = self.joined.locate(at);
        let (name, text) = &self.joined.files[file];
        let (line, column) = crate::shader::values::line_column(text, offset);
        (name.clone(), line, column)
    }
}

/// `user` translated, after `common`: as the mesh's fragment stage (`pass` None) or as
/// the Shadertoy pass `pass`.
fn translate_one(
    user: &UserShader,
    common: Option<&UserShader>,
    pass: Option<&adapter::Pass>,
    caps: naga::valid::Capabilities,
    debug: Option<usize>,
) -> Result<One, Vec<Diagnostic>> {
    let joined = joined::Joined::read(user, common)?;
    let relocate = |d: Vec<Diagnostic>| d.into_iter().map(|d| joined.relocate(d)).collect::<Vec<_>>();
    let user = &joined.user;
    let t = &user.text;
    let r = scan::scan(user);
    if pass.is_some_and(|p| p.id != passes::IMAGE) && !r.shadertoy {
        return Err(vec![joined.error(
            "a buffer pass is a Shadertoy pass: it needs `void mainImage(out vec4 fragColor, in vec2 fragCoord)`"
                .into(),
        )]);
    }
    if !r.errors.is_empty() {
        return Err(relocate(r.errors));
    }
    let mapped = Mapped::build(t, &r.edits, &r.entry, r.shadertoy);
    let at = |span: naga::Span, m: String, label: String| {
        // naga's front end gives some errors without a place: the file's, then
        let Some(range) = span.to_range() else {
            if m.contains("not been processed yet") || m.contains("not visited by") {
                let mut d = joined.error(
                    "naga's GLSL front end could not translate this file: it put an expression out of order".into(),
                );
                d.notes.push(format!(
                    "a bug of naga's, not of the shader (about 1% of public Shadertoy shaders meet it); naga said: {m}"
                ));
                return d;
            }
            return joined.error(m);
        };
        let (s, e) = (mapped.to_user(range.start), mapped.to_user(range.end));
        let mut d = Diagnostic::at(Severity::Error, m, &user.name, t, s..e.max(s));
        d.label = label;
        joined.relocate(d)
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
    let prefix = pass.map_or("glsl_", |p| p.prefix.as_str());
    let cubemap = cube_read(&module);
    let names = rename(&mut module, prefix);
    module.entry_points.clear();
    // the inspector's debug render: the user's functions record their values
    let mut sites = Vec::new();
    if let Some(first_slot) = debug {
        let first_user = mapped.runs.first().map_or(0, |r| r.0);
        let is_user = |span: naga::Span| span.to_range().is_some_and(|r| r.start >= first_user);
        let glsl_names: Vec<String> = names.functions.iter().map(|(old, _)| old.clone()).collect();
        let map = GlslMap {
            mapped: &mapped,
            joined: &joined,
        };
        sites =
            crate::shader::values::instrument_glsl(&mut module, caps, &map, &is_user, &glsl_names, prefix, first_slot)
                .map_err(|e| vec![internal(user, &e)])?;
    }
    let info = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), caps)
        .validate(&module)
        .map_err(|e| vec![internal(user, &error_chain(e.as_inner()))])?;
    let mut wgsl = naga::back::wgsl::write_string(&module, &info, naga::back::wgsl::WriterFlags::empty())
        .map_err(|e| vec![internal(user, &e.to_string())])?;
    for n in SLOT_NAMES {
        for stub in ["sample", "lod", "fetch", "size"] {
            remove_function(&mut wgsl, &format!("{prefix}{stub}_{n}"));
        }
    }
    // naga's own helpers (`_naga_inverse_3x3_f32`), once a pass
    let wgsl = wgsl.replace("_naga_", &format!("{prefix}naga_"));
    let (head, tail, mut notes) = adapter::adapter(user, &r, &names, pass).map_err(relocate)?;
    if r.derivatives {
        notes.push(
            "dFdx, dFdy and fwidth need a fragment shader's neighbouring pixels, which a compute pass has not: \
             dFdx and dFdy give 0 and fwidth 0.0001, so what they would smooth has hard edges"
                .into(),
        );
    }
    if cubemap {
        notes.push(
            "a texture read with a vec3 direction (a cubemap's) reads 0 (black): rastertoy's textures are 2D".into(),
        );
    }
    Ok(One {
        head,
        wgsl,
        tail,
        notes,
        files: joined.files.clone(),
        sites,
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
                (or a vec3 direction, a cubemap's, which reads 0 here), texelFetch() an ivec2 and a level"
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

fn rename(module: &mut naga::Module, prefix: &str) -> Names {
    let mut names = Names {
        globals: Vec::new(),
        functions: Vec::new(),
    };
    for (h, g) in module.global_variables.iter_mut() {
        let new = format!("{prefix}g{}_v", h.index());
        if let Some(old) = g.name.replace(new.clone()) {
            names.globals.push((old, new));
        }
    }
    let types = &module.types;
    for (h, f) in module.functions.iter_mut() {
        let old = f.name.clone().unwrap_or_default();
        let stub = ["glsl_sample_", "glsl_lod_", "glsl_fetch_", "glsl_size_"]
            .iter()
            .any(|s| old.strip_prefix(s).is_some_and(|n| SLOT_NAMES.contains(&n)));
        // the vec3 overloads of a slot's reads: a cubemap's, which keep their body (0)
        let cube = f.arguments.first().is_some_and(|a| {
            matches!(
                types[a.ty].inner,
                naga::TypeInner::Vector {
                    size: naga::VectorSize::Tri,
                    ..
                }
            )
        });
        let new = if stub && cube {
            format!("{prefix}cube{}_v", h.index())
        } else if stub {
            format!("{prefix}{}", &old["glsl_".len()..])
        } else {
            format!("{prefix}f{}_v", h.index())
        };
        f.name = Some(new.clone());
        names.functions.push((old, new));
    }
    for (h, c) in module.constants.iter_mut() {
        if c.name.is_some() {
            c.name = Some(format!("{prefix}c{}_v", h.index()));
        }
    }
    for (h, o) in module.overrides.iter_mut() {
        if o.name.is_some() {
            o.name = Some(format!("{prefix}o{}_v", h.index()));
        }
    }
    let types: Vec<_> = module.types.iter().map(|(h, _)| h).collect();
    for h in types {
        let ty = &module.types[h];
        if ty.name.is_some() {
            let mut ty = ty.clone();
            ty.name = Some(format!("{prefix}t{}_v", h.index()));
            module.types.replace(h, ty);
        }
    }
    names
}

/// Whether the user's functions read a texture with a vec3 direction (a cubemap's):
/// call one of the stubs' vec3 overloads (before the module is renamed).
fn cube_read(module: &naga::Module) -> bool {
    let vec3_first =
        |f: &naga::Function| {
            f.arguments.iter().find(|a| {
            !matches!(module.types[a.ty].inner, naga::TypeInner::Scalar(s) if s.kind == naga::ScalarKind::Sint)
        }).is_some_and(|a| {
            matches!(
                module.types[a.ty].inner,
                naga::TypeInner::Vector { size: naga::VectorSize::Tri, .. }
            )
        })
        };
    let ours = |f: &naga::Function| f.name.as_deref().is_some_and(|n| n.starts_with("glsl_"));
    let read = |f: &naga::Function| {
        f.name
            .as_deref()
            .is_some_and(|n| n.starts_with("glsl_sample_") || n.starts_with("glsl_lod_"))
    };
    let cubes: Vec<naga::Handle<naga::Function>> = module
        .functions
        .iter()
        .filter(|(_, f)| read(f) && vec3_first(f))
        .map(|(h, _)| h)
        .collect();
    module.functions.iter().map(|(_, f)| f).filter(|f| !ours(f)).any(|f| {
        let mut calls = Vec::new();
        crate::shader::passes::calls_in(&f.body, &mut calls);
        calls.iter().any(|(c, _)| cubes.contains(c))
    })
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
