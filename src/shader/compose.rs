//! Splices rastertoy's stage code, the prelude and the user's file (with its includes)
//! into one WGSL module, validates it with naga, and keeps a source map so that every
//! diagnostic points at the file and line where its text came from.
//!
//! The order is: directives (ours, then the user's, hoisted from their files), the
//! prelude, rastertoy's code (the `// @param` struct, default hooks, the stages), and the
//! user's files last, so that an unfinished file (a missing `}` or `;`, an open comment)
//! ends the module inside the user's file. Before naga, a token scan of the user's
//! files checks what naga would report badly or not survive (huge statements, reserved
//! names, fragment-shader calls), blanks entry attributes on the hooks, and renames the
//! user's declarations of WGSL's predeclared names (`fn max`), which would otherwise
//! hide the built-ins from rastertoy's own code too.
//!
//! Over 600 lines, and whole: the composition and its source map are one data
//! structure built in one pass; the token scan (lex.rs), the includes (gather.rs), the
//! passes (passes.rs) and the messages (validate.rs, syntax.rs) are files of their own.

use super::diagnostics::{Diagnostic, Severity};
use super::gather::{gather, Gathered};
use super::guard::{check_spirv, guarded};
use super::lex::{self, Kind, Token};
use super::limits::{check_inlined_size, check_prelude_constructors, check_sizes, long_loops, params_overflow};
use super::params::ParamLayout;
use super::passes::{check_hooks, entry_points, PassSet};
use super::predeclared::is_predeclared;
use super::source::UserShader;
use super::validate::{check_contract, parse_errors, validation_errors};
use std::collections::HashSet;
use std::ops::Range;
use std::time::Duration;

/// The prelude every user file is spliced after.
pub const PRELUDE: &str = include_str!("prelude.wgsl");

/// The name diagnostics give the prelude.
pub const PRELUDE_NAME: &str = "<prelude>";
/// The name diagnostics give rastertoy's own stage code.
pub const INTERNAL_NAME: &str = "<rastertoy>";
/// What a user's declaration of a predeclared name becomes in the composed module.
pub const SHADOW_PREFIX: &str = "rt_shadow_";
/// The most binary operators one statement may have: naga parses and lowers an operator
/// chain recursively (a chain of hundreds of thousands of terms overflows any stack) and
/// in time that grows with its square (10 000 terms take half a second; a 4 MiB file of
/// 1 000-term statements, about 5 s).
pub const MAX_OPERATORS: usize = 1_000;
/// The most binary operators one function body, or the module scope, may have in all:
/// naga's type inference takes time that grows with the square of a function's (or the
/// module scope's) expression count (100 000 terms in one function take over 10 s).
pub const MAX_SCOPE_OPERATORS: usize = 10_000;
/// The most tokens one statement may have (a lookup table of 100 000 entries is fine).
pub const MAX_STATEMENT_TOKENS: usize = 400_000;
/// The deepest nesting of brackets accepted, for the same reason.
pub const MAX_NESTING: usize = 256;
/// How long composing and validating may take before it is called off.
pub const TIME_BUDGET: Duration = Duration::from_secs(10);

/// rastertoy's own code that follows the user's in a composed module.
#[derive(Clone, Debug, Default)]
pub struct Stages {
    /// directives that must open the module (`enable primitive_index;`)
    pub directives: String,
    /// the entry points and everything they need
    pub code: String,
    /// whether the screen passes the user defines get entry points (the compute path)
    pub pass_entries: bool,
    /// the inspector's debug render: each pass gets a debug entry point too, and a GLSL
    /// file's translation records its values (shader/values.rs)
    pub debug: bool,
}

/// One file that went into a composition.
#[derive(Clone, Debug)]
pub struct SourceFile {
    pub name: String,
    pub text: String,
}

/// A piece of the composed source: `len` bytes at `start`, from `file_len` bytes at
/// `file_offset` of a file (equal lengths for copied text; a renamed or blanked token
/// maps each of its bytes to the token's).
#[derive(Clone, Debug)]
struct Segment {
    start: usize,
    len: usize,
    file: usize,
    file_offset: usize,
    file_len: usize,
}

/// A composed source with its source map.
#[derive(Clone, Debug, Default)]
pub struct Composition {
    pub source: String,
    pub files: Vec<SourceFile>,
    segments: Vec<Segment>,
}

impl Composition {
    /// Appends a whole file, and a line break.
    pub fn push_file(&mut self, name: &str, text: &str) {
        let file = self.add_file(name, text);
        self.push_range(file, 0..text.len());
        self.source.push('\n');
    }

    /// Adds a file to the list without composing it (its text arrives in ranges).
    pub fn add_file(&mut self, name: &str, text: &str) -> usize {
        self.files.push(SourceFile {
            name: name.to_string(),
            text: text.to_string(),
        });
        self.files.len() - 1
    }

    /// Appends `range` of file `file` as it is.
    pub fn push_range(&mut self, file: usize, range: Range<usize>) {
        let text = self.files[file].text[range.clone()].to_string();
        self.push_mapped(file, range, &text);
    }

    /// Appends `text` in place of `range` of file `file`.
    fn push_mapped(&mut self, file: usize, range: Range<usize>, text: &str) {
        self.segments.push(Segment {
            start: self.source.len(),
            len: text.len(),
            file,
            file_offset: range.start,
            file_len: range.len(),
        });
        self.source.push_str(text);
    }

    /// Appends `range` of file `file`, with `edits` (sorted, inside the range, not
    /// overlapping) put in place of their ranges.
    fn push_edited(&mut self, file: usize, range: Range<usize>, edits: &[(Range<usize>, String)]) {
        let mut at = range.start;
        for (r, text) in edits
            .iter()
            .filter(|(r, _)| r.start >= range.start && r.end <= range.end)
        {
            self.push_range(file, at..r.start);
            self.push_mapped(file, r.clone(), text);
            at = r.end;
        }
        self.push_range(file, at..range.end);
    }

    /// Whether composed byte `offset` lies in one of the user's files.
    pub fn in_user_file(&self, offset: usize) -> bool {
        self.locate(offset).is_some_and(|(f, _)| is_user_file(&f.name))
    }

    /// The file and file offset that composed byte `offset` came from.
    pub fn locate(&self, offset: usize) -> Option<(&SourceFile, usize)> {
        let seg = self
            .segments
            .iter()
            .rev()
            .find(|s| offset >= s.start && offset <= s.start + s.len)?;
        let inside = (offset - seg.start).min(seg.file_len);
        Some((&self.files[seg.file], seg.file_offset + inside))
    }

    /// A diagnostic at a composed byte range.
    pub fn diagnostic(&self, severity: Severity, message: &str, range: Option<Range<usize>>) -> Diagnostic {
        let located = range.as_ref().and_then(|r| {
            let (file, start) = self.locate(r.start)?;
            let end = self
                .locate(r.end)
                .filter(|(f, _)| f.name == file.name)
                .map_or(start, |(_, e)| e.max(start));
            Some((file, start..end))
        });
        match located {
            Some((file, r)) => Diagnostic::at(severity, message, &file.name, &file.text, r),
            // naga gave no position: the whole of the user's file
            None => {
                let root = self.root_user_file();
                let text = self.files.iter().find(|f| f.name == root).map_or("", |f| &f.text);
                Diagnostic::at(severity, message, root, text, 0..0)
            }
        }
    }

    /// The user's files (the root and its includes), as paths to watch.
    pub fn user_files(&self) -> Vec<std::path::PathBuf> {
        self.files
            .iter()
            .filter(|f| is_user_file(&f.name))
            .map(|f| std::path::PathBuf::from(&f.name))
            .collect()
    }

    /// The composition of `root`'s translation to WGSL, made to name the GLSL `files`
    /// (the root first) as the user's: they are what is watched and shown, and the
    /// translation is rastertoy's.
    fn stand_for(&mut self, root: &str, files: &[(String, String)]) {
        for f in self.files.iter_mut().filter(|f| f.name == root) {
            f.name = TRANSLATION_NAME.into();
        }
        for (name, text) in files {
            self.add_file(name, text);
        }
    }

    /// The user's own (first) file.
    pub fn root_user_file(&self) -> &str {
        self.files
            .iter()
            .map(|f| f.name.as_str())
            .find(|n| is_user_file(n))
            .unwrap_or(INTERNAL_NAME)
    }
}

pub(super) fn is_user_file(name: &str) -> bool {
    name != PRELUDE_NAME && name != INTERNAL_NAME && name != TRANSLATION_NAME
}

/// The name, in a composition, of the WGSL that a GLSL file was translated to.
pub const TRANSLATION_NAME: &str = "<translated GLSL>";

/// A composed and validated shading module (vertex and resolve entry points).
#[derive(Clone, Debug)]
pub struct ShadingModule {
    pub composition: Composition,
    pub module: naga::Module,
    /// The `// @param` declarations and their uniform layout.
    pub params: ParamLayout,
    /// The `// @panels` names (empty: one panel).
    pub panels: Vec<String>,
    /// The vertex normals of each panel (`// @panel-normals`; empty: the mesh's own).
    pub panel_normals: Vec<crate::scene::Normals>,
    /// The screen passes the file defines (`buffer_a` … `buffer_d`, `image`).
    pub passes: PassSet,
    pub warnings: Vec<Diagnostic>,
    /// Whether the picture moves by itself (it reads the time, the frame, the time step
    /// or the date, or its passes keep state): see [`super::motion`].
    pub moves: bool,
    /// the recording sites of a GLSL file's translation, for the inspector's debug
    /// render (shader/values); empty otherwise
    pub debug_sites: Vec<super::values::Site>,
}

/// naga capabilities that match the device features wgpu will enable.
pub fn capabilities(features: wgpu::Features) -> naga::valid::Capabilities {
    let mut caps = naga::valid::Capabilities::default();
    if features.contains(wgpu::Features::SHADER_INT64) {
        caps |= naga::valid::Capabilities::SHADER_INT64;
    }
    if features.contains(wgpu::Features::SHADER_INT64_ATOMIC_MIN_MAX) {
        caps |= naga::valid::Capabilities::SHADER_INT64_ATOMIC_MIN_MAX;
    }
    if features.contains(wgpu::Features::PRIMITIVE_INDEX) {
        caps |= naga::valid::Capabilities::PRIMITIVE_INDEX;
    }
    caps
}

/// Composes and validates a user shader with `stages`. Errors and warnings come back
/// located in the user's files; an error in our own code is named as such.
pub fn compose(
    user: &UserShader,
    caps: naga::valid::Capabilities,
    stages: &Stages,
) -> Result<ShadingModule, Vec<Diagnostic>> {
    if !super::glsl::is_glsl(user) {
        return compose_wgsl(user, caps, stages);
    }
    // a GLSL fragment file: translated to WGSL (its errors at the user's GLSL), then
    // composed as any shader; what the composer says of the translation is not the
    // user's to read line by line
    let u = user.clone();
    let debug = stages.debug;
    let t = guarded(TIME_BUDGET, move || super::glsl::translate(&u, caps, debug)).map_err(|m| {
        vec![Diagnostic::file_level(
            Severity::Error,
            m.replace("WGSL", "GLSL"),
            &user.name,
        )]
    })??;
    log::debug!("{}, translated to WGSL:\n{}", user.name, t.wgsl);
    let wgsl = UserShader {
        text: t.wgsl,
        ..user.clone()
    };
    let mut m = compose_wgsl(&wgsl, caps, stages)
        .map_err(|d| d.iter().map(|d| super::glsl::untranslated(user, d)).collect::<Vec<_>>())?;
    m.warnings = m.warnings.iter().map(|d| super::glsl::untranslated(user, d)).collect();
    m.composition.stand_for(&user.name, &t.files);
    m.debug_sites = t.sites;
    m.warnings.extend(
        t.notes
            .into_iter()
            .map(|n| Diagnostic::file_level(Severity::Warning, n, &user.name)),
    );
    Ok(m)
}

/// [`compose`] for a WGSL file.
fn compose_wgsl(
    user: &UserShader,
    caps: naga::valid::Capabilities,
    stages: &Stages,
) -> Result<ShadingModule, Vec<Diagnostic>> {
    let (u, stages) = (user.clone(), stages.clone());
    guarded(TIME_BUDGET, move || compose_inner(&u, caps, &stages)).map_err(|m| {
        let mut d = Diagnostic::at(Severity::Error, m, &user.name, &user.text, 0..0);
        d.notes.push(format!(
            "{} bytes; a shader file may have up to {} bytes",
            user.text.len(),
            super::MAX_SOURCE_BYTES
        ));
        vec![d]
    })?
}

/// What the token scan of the user's files found.
#[derive(Default)]
struct Scan {
    errors: Vec<Diagnostic>,
    /// per file: the text to put in place of byte ranges in the composed module
    edits: Vec<Vec<(Range<usize>, String)>>,
    /// (file, range) of the directives to hoist
    directives: Vec<(usize, Range<usize>)>,
    /// module-scope functions the user declared
    functions: HashSet<String>,
}

/// Names of the hooks, whose entry attributes rastertoy accepts and drops.
pub(super) const HOOKS: [&str; 3] = ["fragment", "vertex", "background"];

/// A hook's signature, as docs/shader-api.md gives it.
pub(super) fn hook_signature(hook: &str) -> &'static str {
    match hook {
        "fragment" => "fn fragment(in: Fragment) -> vec4<f32>",
        "vertex" => "fn vertex(in: VertexInput) -> VertexOutput",
        _ => "fn background(pixel: vec2<f32>) -> vec4<f32>",
    }
}
/// Calls a compute shader cannot make (they need a fragment shader's derivatives).
const IMPLICIT: [&str; 13] = [
    "textureSample",
    "textureSampleBias",
    "textureSampleCompare",
    "dpdx",
    "dpdy",
    "dpdxCoarse",
    "dpdyCoarse",
    "dpdxFine",
    "dpdyFine",
    "fwidth",
    "fwidthCoarse",
    "fwidthFine",
    "discard",
];

pub(super) fn error_at(name: &str, text: &str, range: Range<usize>, message: String, label: &str) -> Diagnostic {
    let mut d = Diagnostic::at(Severity::Error, message, name, text, range);
    d.label = label.into();
    d
}

/// The token scan: errors, edits and what the user declared.
fn scan(g: &Gathered) -> Scan {
    let mut s = Scan::default();
    let toks: Vec<(Vec<Token>, Option<usize>)> = g.files.iter().map(|(_, t)| lex::tokens(t)).collect();
    let decls: Vec<Vec<lex::Declaration>> = g
        .files
        .iter()
        .zip(&toks)
        .map(|((_, text), (t, _))| lex::declarations(text, t))
        .collect();
    let shadowed: HashSet<&str> = decls
        .iter()
        .flatten()
        .map(|d| d.name.as_str())
        .filter(|n| is_predeclared(n))
        .collect();
    for (f, ((name, text), (t, open_comment))) in g.files.iter().zip(&toks).enumerate() {
        let mut edits: Vec<(Range<usize>, String)> = Vec::new();
        if let Some(at) = open_comment {
            s.errors.push(error_at(
                name,
                text,
                *at..*at + 2,
                "this comment is never closed: `*/` is missing".into(),
                "opened here",
            ));
        }
        check_sizes(name, text, t, &mut s.errors);
        if !decls[f].iter().any(|d| d.name == "Material" || d.name == "Light") {
            check_prelude_constructors(name, text, t, &mut s.errors);
        }
        for r in lex::leading_directives(text, t) {
            edits.push((r.clone(), " ".repeat(r.len())));
            s.directives.push((f, r));
        }
        for d in &decls[f] {
            if d.name.starts_with("rt_") || d.name.starts_with("Rt") {
                s.errors.push(error_at(
                    name,
                    text,
                    d.range.clone(),
                    format!(
                        "`{}`: names starting with rt_ or Rt are reserved for rastertoy; choose another name",
                        d.name
                    ),
                    "reserved name",
                ));
            }
            if d.keyword == "var"
                && lex::attributes_before(t, d.token)
                    .iter()
                    .any(|a| text[a.clone()].starts_with("@group") || text[a.clone()].starts_with("@binding"))
            {
                let mut e = error_at(
                    name,
                    text,
                    d.range.clone(),
                    format!("`{}`: a shader file cannot bind resources of its own", d.name),
                    "a @group/@binding variable",
                );
                e.notes.push(
                    "rastertoy binds the resources: use `// @param name: f32 = 1.0` for values you set, \
                     and tex0..tex3 (--tex0 FILE) for textures (docs/shader-api.md)"
                        .into(),
                );
                s.errors.push(e);
            }
            if d.keyword == "fn" {
                s.functions.insert(d.name.clone());
                if HOOKS.contains(&d.name.as_str()) {
                    // @fragment fn fragment(…): the hooks are ordinary functions here
                    for a in lex::attributes_before(t, d.token) {
                        let attr = text[a.clone()].trim_start_matches('@');
                        if ["fragment", "vertex", "compute", "workgroup_size"]
                            .iter()
                            .any(|e| attr.starts_with(e))
                        {
                            edits.push((a.clone(), " ".repeat(a.len())));
                        }
                    }
                }
            }
        }
        for (k, tok) in t.iter().enumerate() {
            if tok.kind != Kind::Ident {
                continue;
            }
            let word = tok.text(text);
            if shadowed.contains(word) {
                edits.push((tok.range.clone(), format!("{SHADOW_PREFIX}{word}")));
            } else if IMPLICIT.contains(&word) && !(k > 0 && t[k - 1].punct('.')) {
                let mut d = error_at(
                    name,
                    text,
                    tok.range.clone(),
                    format!("`{word}` is not available in rastertoy shaders"),
                    "needs a fragment shader",
                );
                d.notes.push(if word == "discard" {
                    "the resolve pass is a compute shader: return the background's colour instead, \
                     `return background(in.pixel);`"
                        .into()
                } else {
                    "the resolve pass is a compute shader, which has no implicit derivatives: use \
                     sample_trilinear(t, uv, in.duv_dx, in.duv_dy), textureSampleGrad or textureSampleLevel, \
                     and in.duv_dx / in.duv_dy for derivatives"
                        .into()
                });
                s.errors.push(d);
            }
        }
        edits.sort_by_key(|(r, _)| r.start);
        s.edits.push(edits);
    }
    s
}

fn compose_inner(
    user: &UserShader,
    caps: naga::valid::Capabilities,
    stages: &Stages,
) -> Result<ShadingModule, Vec<Diagnostic>> {
    let g = gather(user);
    let scan = scan(&g);
    let mut errors = g.errors.clone();
    errors.extend(scan.errors.iter().cloned());
    if !errors.is_empty() {
        return Err(errors);
    }
    let params = ParamLayout::new(g.params.clone());
    if let Some(d) = params_overflow(&g, &params) {
        return Err(vec![d]);
    }
    let mut internal = params.wgsl();
    if !scan.functions.contains("vertex") {
        internal.push_str("fn vertex(in: VertexInput) -> VertexOutput { return default_vertex(in); }\n");
    }
    if !scan.functions.contains("background") {
        internal.push_str("fn background(pixel: vec2<f32>) -> vec4<f32> { return default_background(pixel); }\n");
    }
    internal.push_str(&stages.code);
    let passes = PassSet::from_functions(&scan.functions);
    if stages.pass_entries {
        internal.push_str(&entry_points(passes));
    }
    if stages.debug {
        internal.push_str(&super::values::pass_entries(passes));
    }
    let full = assemble(&g, &scan, stages, Some(&internal));
    let module = match naga::front::wgsl::parse_str(&full.source) {
        Ok(m) => m,
        Err(e) => {
            let d = parse_errors(&full, &e);
            // an error that lands in our code is most likely a hook the user wrote with
            // the wrong signature: check the contract on the user's code alone
            if d.iter().any(|d| !is_user_file(&d.file)) {
                let probe = assemble(&g, &scan, stages, Some(&params.wgsl()));
                if let Ok(m) = naga::front::wgsl::parse_str(&probe.source) {
                    let contract = check_contract(&probe, &m, user);
                    if !contract.is_empty() {
                        return Err(contract);
                    }
                }
            }
            return Err(d);
        }
    };
    let mut contract = check_contract(&full, &module, user);
    contract.extend(super::passes::check_panels(&full, &module, &g.panels, passes));
    if !contract.is_empty() {
        return Err(contract);
    }
    let mut validator = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), caps);
    let info = validator
        .validate(&module)
        .map_err(|e| validation_errors(&full, &module, &e))?;
    let mut hooks = check_hooks(&full, &module, &info);
    hooks.extend(super::passes::check_channel_calls(&full, &module));
    if !hooks.is_empty() {
        return Err(hooks);
    }
    if let Some(d) = check_inlined_size(&full, &module) {
        return Err(vec![d]);
    }
    check_spirv(&full, &module, &info)?;
    let moves = super::motion::moves_by_itself(&module, passes);
    Ok(ShadingModule {
        moves,
        debug_sites: Vec::new(),
        composition: full,
        module,
        params,
        panels: g.panels.clone(),
        panel_normals: g.panel_normals.normals.clone(),
        passes,
        warnings: g
            .files
            .iter()
            .filter(|(n, _)| is_user_file(n))
            .flat_map(|(n, t)| long_loops(n, t))
            .collect(),
    })
}

/// The composed source: directives, the prelude, `internal` and the user's files.
fn assemble(g: &Gathered, scan: &Scan, stages: &Stages, internal: Option<&str>) -> Composition {
    let mut c = Composition::default();
    if !stages.directives.is_empty() {
        // enable directives must precede every declaration
        c.push_file(INTERNAL_NAME, &stages.directives);
    }
    let files: Vec<usize> = g.files.iter().map(|(n, t)| c.add_file(n, t)).collect();
    for (f, r) in &scan.directives {
        c.push_range(files[*f], r.clone());
        c.source.push('\n');
    }
    c.push_file(PRELUDE_NAME, PRELUDE);
    if let Some(code) = internal {
        c.push_file(INTERNAL_NAME, code);
    }
    for (f, r) in &g.chunks {
        c.push_edited(files[*f], r.clone(), &scan.edits[*f]);
    }
    c
}

/// One of rastertoy's own modules failed naga (a bug of ours: tests catch it).
#[derive(Debug, thiserror::Error)]
#[error("rastertoy's built-in module {name} is invalid:\n{report}")]
pub struct InternalShaderError {
    pub name: String,
    /// naga's report, rendered against the module's source
    pub report: String,
}

/// Parses and validates one of rastertoy's own modules (no user code).
pub fn validate_internal(
    name: &str,
    source: &str,
    caps: naga::valid::Capabilities,
) -> Result<naga::Module, InternalShaderError> {
    let err = |report: String| InternalShaderError {
        name: name.to_string(),
        report,
    };
    let module = naga::front::wgsl::parse_str(source).map_err(|e| err(e.emit_to_string_with_path(source, name)))?;
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), caps)
        .validate(&module)
        .map_err(|e| err(e.emit_to_string_with_path(source, name)))?;
    Ok(module)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// "please report" is kept for the one case it is true: rastertoy's own code is broken
    /// (here, stage code with a type error), whatever the user's file holds.
    #[test]
    fn a_fault_in_our_own_code_is_named_as_ours() {
        let user = UserShader::default_shader();
        let broken = Stages {
            directives: String::new(),
            code: "fn rt_broken() -> f32 { return vec2<f32>(1.0); }\n".into(),
            pass_entries: false,
            debug: false,
        };
        let d = compose(&user, naga::valid::Capabilities::default(), &broken).expect_err("broken stages");
        assert_eq!(d[0].file, INTERNAL_NAME, "{}", d[0].render());
        assert!(
            d[0].notes.iter().any(|n| n.contains("please report")),
            "{}",
            d[0].render()
        );
        assert!(compose(&user, naga::valid::Capabilities::default(), &Stages::default()).is_ok());
    }

    /// The source map sends renamed and blanked text back to the user's bytes.
    #[test]
    fn edits_map_back_to_the_file() {
        let mut c = Composition::default();
        let f = c.add_file("u.wgsl", "fn max() {}");
        c.push_edited(f, 0..11, &[(3..6, "rt_shadow_max".into())]);
        assert_eq!(c.source, "fn rt_shadow_max() {}");
        let at = |o| c.locate(o).map(|(_, x)| x);
        assert_eq!(at(0), Some(0));
        assert_eq!(at(3), Some(3));
        assert_eq!(at(10), Some(6), "inside the renamed token: its end");
        assert_eq!(at(16), Some(6), "after the renamed token: the next byte");
        assert_eq!(at(18), Some(8));
    }
}
