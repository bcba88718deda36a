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

use super::diagnostics::{Diagnostic, Severity};
use super::gather::{gather, Gathered};
use super::lex::{self, Kind, Token};
use super::params::ParamLayout;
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

    /// The user's own (first) file.
    pub fn root_user_file(&self) -> &str {
        self.files
            .iter()
            .map(|f| f.name.as_str())
            .find(|n| is_user_file(n))
            .unwrap_or(INTERNAL_NAME)
    }
}

fn is_user_file(name: &str) -> bool {
    name != PRELUDE_NAME && name != INTERNAL_NAME
}

/// A composed and validated shading module (vertex and resolve entry points).
#[derive(Clone, Debug)]
pub struct ShadingModule {
    pub composition: Composition,
    pub module: naga::Module,
    /// The `// @param` declarations and their uniform layout.
    pub params: ParamLayout,
    /// The `// @panels` names (empty: one panel).
    pub panels: Vec<String>,
    pub warnings: Vec<Diagnostic>,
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

/// Runs `f` on a thread with a large stack, turning a panic into an error and giving up
/// after `budget`, so that hostile input (deep nesting, huge files) can neither take the
/// program down nor hold it. A thread given up on runs on to its end, unwatched.
fn guarded<T: Send + 'static>(budget: Duration, f: impl FnOnce() -> T + Send + 'static) -> Result<T, String> {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::Builder::new()
        .name("shader-parse".into())
        .stack_size(256 << 20)
        .spawn(move || {
            let _ = tx.send(std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)));
        })
        .map_err(|e| format!("cannot start the parser thread: {e}"))?;
    match rx.recv_timeout(budget) {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(p)) => {
            let what = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(format!("the WGSL parser failed on this input: {what}"))
        }
        Err(std::sync::mpsc::RecvTimeoutError::Timeout) => Err(format!(
            "validating this file took longer than {} s: it is too large or too complex for the live loop",
            budget.as_secs()
        )),
        Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => Err("the WGSL parser stopped".into()),
    }
}

/// Composes and validates a user shader with `stages`. Errors and warnings come back
/// located in the user's files; an error in our own code is named as such.
pub fn compose(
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
const HOOKS: [&str; 3] = ["fragment", "vertex", "background"];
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

fn error_at(name: &str, text: &str, range: Range<usize>, message: String, label: &str) -> Diagnostic {
    let mut d = Diagnostic::at(Severity::Error, message, name, text, range);
    d.label = label.into();
    d
}

/// Checks a file's statements: operator chains, size and bracket nesting.
fn check_sizes(name: &str, text: &str, toks: &[Token], errors: &mut Vec<Diagnostic>) {
    let mut start = 0usize;
    let mut operators = 0usize;
    let mut depth: Vec<usize> = Vec::new();
    // operators in the function body (or the module scope) so far, and where it starts
    let (mut braces, mut scope_ops, mut scope_start, mut module_ops) = (0usize, 0usize, 0usize, 0usize);
    for (k, t) in toks.iter().enumerate() {
        match t.kind {
            Kind::Punct(';') | Kind::Punct('{') | Kind::Punct('}') => {
                start = k + 1;
                operators = 0;
                if t.punct('{') {
                    if braces == 0 {
                        (scope_ops, scope_start) = (0, k);
                    }
                    braces += 1;
                } else if t.punct('}') {
                    braces = braces.saturating_sub(1);
                }
            }
            Kind::Punct('(') | Kind::Punct('[') => {
                depth.push(k);
                if depth.len() > MAX_NESTING {
                    errors.push(error_at(
                        name,
                        text,
                        t.range.clone(),
                        format!(
                            "brackets nest more than {MAX_NESTING} deep here; rastertoy accepts at most {MAX_NESTING}"
                        ),
                        "too deep",
                    ));
                    return;
                }
            }
            Kind::Punct(')') | Kind::Punct(']') => {
                depth.pop();
            }
            // a binary operator: after an operand (a unary `-`, `*` or `&` follows `(`, `,` or `=`)
            Kind::Punct('+' | '-' | '*' | '/' | '%' | '&' | '|' | '^')
                if k > 0
                    && matches!(
                        toks[k - 1].kind,
                        Kind::Ident | Kind::Number | Kind::Punct(')') | Kind::Punct(']')
                    ) =>
            {
                operators += 1;
                if braces == 0 {
                    module_ops += 1;
                } else {
                    scope_ops += 1;
                }
                if scope_ops > MAX_SCOPE_OPERATORS || module_ops > MAX_SCOPE_OPERATORS {
                    let (at, what) = if braces == 0 {
                        (toks[start].range.clone(), "the module scope (consts and initialisers)")
                    } else {
                        (toks[scope_start].range.clone(), "this function")
                    };
                    let mut d = error_at(
                        name,
                        text,
                        at,
                        format!(
                            "{what} has more than {MAX_SCOPE_OPERATORS} operators, more than rastertoy validates in time"
                        ),
                        "too large",
                    );
                    d.notes
                        .push("split the work into several functions, or compute tables outside the shader".into());
                    errors.push(d);
                    return;
                }
            }
            _ => {}
        }
        if operators > MAX_OPERATORS || k + 1 - start > MAX_STATEMENT_TOKENS {
            let end = toks[start..]
                .iter()
                .position(|t| t.punct(';') || t.punct('{') || t.punct('}'))
                .map_or(toks.len(), |n| start + n);
            let count = |p: &dyn Fn(usize) -> bool| (start..end).filter(|&j| p(j)).count();
            let ops = count(&|j| {
                matches!(toks[j].kind, Kind::Punct('+' | '-' | '*' | '/' | '%' | '&' | '|' | '^'))
                    && j > 0
                    && matches!(
                        toks[j - 1].kind,
                        Kind::Ident | Kind::Number | Kind::Punct(')') | Kind::Punct(']')
                    )
            });
            let message = if operators > MAX_OPERATORS {
                format!(
                    "this statement is too long: {} terms in a chain of {ops} operators, and rastertoy accepts at most {MAX_OPERATORS} operators in one",
                    ops + 1
                )
            } else {
                format!("this statement is too long: {} tokens, and rastertoy accepts at most {MAX_STATEMENT_TOKENS} in one", end - start)
            };
            let mut d = error_at(
                name,
                text,
                toks[start].range.clone(),
                message,
                "the statement starts here",
            );
            d.notes
                .push("split it into several statements (a long sum into partial sums, say)".into());
            errors.push(d);
            return;
        }
    }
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
    let contract = check_contract(&full, &module, user);
    if !contract.is_empty() {
        return Err(contract);
    }
    let mut validator = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), caps);
    validator
        .validate(&module)
        .map_err(|e| validation_errors(&full, &module, &e))?;
    if let Some(d) = check_inlined_size(&full, &module) {
        return Err(vec![d]);
    }
    Ok(ShadingModule {
        composition: full,
        module,
        params,
        panels: g.panels.clone(),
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

    /// Validation past its budget is called off with a plain error, not waited for.
    #[test]
    fn the_time_budget_ends_a_slow_validation() {
        let t0 = std::time::Instant::now();
        let r = guarded(Duration::from_millis(50), || std::thread::sleep(Duration::from_secs(3)));
        assert!(t0.elapsed() < Duration::from_secs(1));
        assert!(r.unwrap_err().contains("took longer than"));
        let r = guarded(Duration::from_secs(5), || panic!("boom"));
        assert!(r.unwrap_err().contains("boom"));
    }

    /// "please report" is kept for the one case it is true: rastertoy's own code is broken
    /// (here, stage code with a type error), whatever the user's file holds.
    #[test]
    fn a_fault_in_our_own_code_is_named_as_ours() {
        let user = UserShader::default_shader();
        let broken = Stages {
            directives: String::new(),
            code: "fn rt_broken() -> f32 { return vec2<f32>(1.0); }\n".into(),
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

/// The prelude's structs a shader builds itself, with their fields: a call with another
/// number of values gets this plain message (naga's is about abstract numbers).
const PRELUDE_CONSTRUCTORS: &[(&str, &str, usize)] = &[
    ("Material", "ka, kd, ks (vec4<f32>) and shininess (f32)", 4),
    ("Light", "position and intensity (vec4<f32>)", 2),
];

fn check_prelude_constructors(name: &str, text: &str, t: &[Token], errors: &mut Vec<Diagnostic>) {
    for (i, tok) in t.iter().enumerate() {
        let Some(&(ty, fields, want)) = PRELUDE_CONSTRUCTORS.iter().find(|c| c.0 == tok.text(text)) else {
            continue;
        };
        if t.get(i + 1).map(|n| &n.kind) != Some(&lex::Kind::Punct('(')) {
            continue;
        }
        // the values: top-level commas up to the matching `)` (a trailing comma allowed)
        let (mut depth, mut commas, mut trailing, mut any, mut closed) = (0usize, 0usize, false, false, false);
        for n in &t[i + 1..] {
            match n.kind {
                lex::Kind::Punct('(') | lex::Kind::Punct('[') => {
                    depth += 1;
                    if depth == 1 {
                        continue;
                    }
                }
                lex::Kind::Punct(')') | lex::Kind::Punct(']') => {
                    depth -= 1;
                    if depth == 0 {
                        closed = true;
                        break;
                    }
                }
                lex::Kind::Punct(',') if depth == 1 => {
                    commas += 1;
                    trailing = true;
                    continue;
                }
                _ => {}
            }
            any = true;
            trailing = false;
        }
        if !closed {
            continue;
        }
        let given = match (any, trailing) {
            (false, _) => 0,
            (true, true) => commas,
            (true, false) => commas + 1,
        };
        if given != want && given != 0 {
            errors.push(error_at(
                name,
                text,
                tok.range.clone(),
                format!("`{ty}(…)` takes {want} values, {fields}, not {given}"),
                "this constructor",
            ));
        }
    }
}

/// The most bytes of `// @param` values: a uniform binding holds 64 KiB on every
/// adapter WebGPU allows (its default limit).
pub const MAX_PARAMS_BYTES: u32 = 64 << 10;

/// The first `// @param` past [`MAX_PARAMS_BYTES`], as an error at its line.
fn params_overflow(g: &Gathered, params: &ParamLayout) -> Option<Diagnostic> {
    let p = params
        .params
        .iter()
        .find(|p| p.offset + p.ty.layout().1 > MAX_PARAMS_BYTES)?;
    let message = format!(
        "`{}` does not fit: the // @param values are limited to {MAX_PARAMS_BYTES} bytes (a uniform binding), \
         and this one would end at byte {}",
        p.name,
        p.offset + p.ty.layout().1
    );
    let (file, line) = p.declared_at.rsplit_once(':')?;
    let line: usize = line.parse().ok()?;
    let (name, text) = g.files.iter().find(|(n, _)| n == file)?;
    let start: usize = text.split_inclusive('\n').take(line - 1).map(str::len).sum();
    let len = text[start..].find('\n').unwrap_or(text.len() - start);
    let mut d = Diagnostic::at(Severity::Error, message, name, text, start..start + len);
    d.label = "past the limit".into();
    Some(d)
}

/// Mesa's software driver (lavapipe, llvmpipe) ends every loop after this many
/// iterations, silently (gallivm's loop limiter, `LP_MAX_TGSI_LOOP_ITERATIONS`).
pub const SOFTWARE_LOOP_LIMIT: u64 = 65535;

/// Warnings for `for` loops whose literal bound (`i < 100000u`) is past
/// [`SOFTWARE_LOOP_LIMIT`].
fn long_loops(name: &str, text: &str) -> Vec<Diagnostic> {
    let (t, _) = lex::tokens(text);
    let mut out = Vec::new();
    for (i, tok) in t.iter().enumerate() {
        if tok.kind != lex::Kind::Ident || tok.text(text) != "for" {
            continue;
        }
        // the header's tokens, up to the `{`
        let header: Vec<&Token> = t[i + 1..]
            .iter()
            .take_while(|n| n.kind != lex::Kind::Punct('{'))
            .take(64)
            .collect();
        for w in header.windows(2) {
            let is_less = matches!(w[0].kind, lex::Kind::Punct('<'));
            if !is_less || w[1].kind != lex::Kind::Number {
                continue;
            }
            let digits: String = w[1].text(text).chars().take_while(|c| c.is_ascii_digit()).collect();
            let Ok(bound) = digits.parse::<u64>() else { continue };
            if bound > SOFTWARE_LOOP_LIMIT {
                let mut d = Diagnostic::at(
                    Severity::Warning,
                    format!(
                        "this loop may run {bound} times: Mesa's software driver (lavapipe, llvmpipe) ends every \
                         loop after {SOFTWARE_LOOP_LIMIT} iterations without a word, so the rest would not run there"
                    ),
                    name,
                    text,
                    w[1].range.clone(),
                );
                d.label = "past 65535".into();
                out.push(d);
            }
        }
    }
    out
}

/// The most expressions a module may come to with every call inlined into every
/// function, as GPU drivers compile it (Mesa inlines all calls): a chain of 3000
/// calls, each function inlining the rest, grew lavapipe past 7 GB; 1000 took 1.1 GB.
pub const MAX_INLINED_EXPRESSIONS: u64 = 1_000_000;

/// The functions a block calls, with their repeats.
fn calls_in(block: &naga::Block, out: &mut Vec<naga::Handle<naga::Function>>) {
    use naga::Statement as S;
    for s in block.iter() {
        match s {
            S::Call { function, .. } => out.push(*function),
            S::Block(b) => calls_in(b, out),
            S::If { accept, reject, .. } => {
                calls_in(accept, out);
                calls_in(reject, out);
            }
            S::Switch { cases, .. } => cases.iter().for_each(|c| calls_in(&c.body, out)),
            S::Loop { body, continuing, .. } => {
                calls_in(body, out);
                calls_in(continuing, out);
            }
            _ => {}
        }
    }
}

/// Refuses a module whose functions, each with its calls inlined, come to more than
/// [`MAX_INLINED_EXPRESSIONS`], at the function that grows the most.
fn check_inlined_size(full: &Composition, module: &naga::Module) -> Option<Diagnostic> {
    // WGSL has no recursion: callees come before their callers in the arena
    let mut size: Vec<u64> = Vec::with_capacity(module.functions.len());
    let mut depth: Vec<u32> = Vec::with_capacity(module.functions.len());
    for (_, f) in module.functions.iter() {
        let mut callees = Vec::new();
        calls_in(&f.body, &mut callees);
        let mut s = f.expressions.len() as u64;
        let mut d = 0;
        for c in callees {
            s = s.saturating_add(size.get(c.index()).copied().unwrap_or(0));
            d = d.max(depth.get(c.index()).copied().unwrap_or(0) + 1);
        }
        size.push(s);
        depth.push(d);
    }
    let total: u64 = size.iter().fold(0u64, |a, &b| a.saturating_add(b));
    log::debug!("the module inlined comes to {total} expressions");
    if total <= MAX_INLINED_EXPRESSIONS {
        return None;
    }
    // the user's function with the deepest chain of calls below it
    let (handle, f) = module
        .functions
        .iter()
        .filter(|(h, _)| full.in_user_file(module.functions.get_span(*h).to_range().map_or(0, |r| r.start)))
        .max_by_key(|(h, _)| (depth[h.index()], size[h.index()]))?;
    let name = f.name.clone().unwrap_or_default();
    let message = format!(
        "this shader is too large for a GPU driver to compile: with every call copied into its caller, as \
         drivers compile shaders, its functions come to {total} expressions, over the limit of \
         {MAX_INLINED_EXPRESSIONS}; `{name}` starts a chain of {} nested calls. Fewer, flatter functions (a loop \
         instead of a chain of calls) keep it small",
        depth[handle.index()]
    );
    let span = module.functions.get_span(handle).to_range();
    let mut d = full.diagnostic(Severity::Error, &message, span);
    d.label = "the deepest chain starts here".into();
    Some(d)
}
