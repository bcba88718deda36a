//! Splices the prelude, the user's file and rastertoy's stage code into one WGSL
//! module, validates it with naga, and maps every diagnostic back to the file
//! and line where the text came from.

use super::diagnostics::{Diagnostic, Severity};
use super::params::{parse_annotations, Param, ParamLayout};

/// The prelude every user file is spliced after.
pub const PRELUDE: &str = include_str!("prelude.wgsl");
const TYPES: &str = include_str!("../raster/types.wgsl");
const SHADING_BINDINGS: &str = include_str!("../raster/shading_bindings.wgsl");
const VERTEX_STAGE: &str = include_str!("../raster/vertex.wgsl");
const FRAGMENT_INPUT: &str = include_str!("../raster/fragment_input.wgsl");
const RESOLVE_STAGE: &str = include_str!("../raster/resolve.wgsl");
const HARDWARE_BINDINGS: &str = include_str!("../raster/hardware_bindings.wgsl");
const HARDWARE_STAGE: &str = include_str!("../raster/hardware.wgsl");

/// Which passes a composition is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stages {
    /// the compute path: vertex and resolve passes
    Compute,
    /// the hardware reference path: a render pipeline (needs primitive_index)
    Hardware,
}

/// The name diagnostics give the prelude.
pub const PRELUDE_NAME: &str = "<prelude>";
/// The name diagnostics give rastertoy's own stage code.
pub const INTERNAL_NAME: &str = "<rastertoy>";
/// The largest user source accepted, in bytes.
pub const MAX_SOURCE_BYTES: usize = 4 << 20;

/// One file that went into a composition.
#[derive(Clone, Debug)]
pub struct SourceFile {
    pub name: String,
    pub text: String,
}

#[derive(Clone, Debug)]
struct Segment {
    start: usize,
    len: usize,
    file: usize,
    file_offset: usize,
}

/// A composed source with its source map.
#[derive(Clone, Debug, Default)]
pub struct Composition {
    pub source: String,
    pub files: Vec<SourceFile>,
    segments: Vec<Segment>,
}

impl Composition {
    /// Appends a whole file.
    pub fn push_file(&mut self, name: &str, text: &str) {
        let file = self.add_file(name, text);
        self.push_range(file, 0..text.len());
    }

    /// Adds a file to the list without composing it (its text arrives in ranges).
    pub fn add_file(&mut self, name: &str, text: &str) -> usize {
        self.files.push(SourceFile {
            name: name.to_string(),
            text: text.to_string(),
        });
        self.files.len() - 1
    }

    /// Appends `range` of file `file`.
    pub fn push_range(&mut self, file: usize, range: std::ops::Range<usize>) {
        let text = &self.files[file].text[range.clone()];
        self.segments.push(Segment {
            start: self.source.len(),
            len: text.len(),
            file,
            file_offset: range.start,
        });
        let owned = text.to_string();
        self.source.push_str(&owned);
        self.source.push('\n');
    }

    /// Whether composed byte range `range` lies in one of the user's files.
    pub fn in_user_file(&self, offset: usize) -> bool {
        self.locate(offset)
            .is_some_and(|(f, _)| f.name != PRELUDE_NAME && f.name != INTERNAL_NAME)
    }

    /// The file and file offset that composed byte `offset` came from.
    pub fn locate(&self, offset: usize) -> Option<(&SourceFile, usize)> {
        let seg = self
            .segments
            .iter()
            .find(|s| offset >= s.start && offset <= s.start + s.len)?;
        Some((&self.files[seg.file], seg.file_offset + offset - seg.start))
    }

    /// A diagnostic at a composed byte range.
    pub fn diagnostic(&self, severity: Severity, message: &str, range: Option<std::ops::Range<usize>>) -> Diagnostic {
        let located = range.as_ref().and_then(|r| {
            let (file, start) = self.locate(r.start)?;
            let end = self
                .locate(r.end)
                .filter(|(f, _)| f.name == file.name)
                .map_or(start, |(_, e)| e);
            Some((file, start..end))
        });
        match located {
            Some((file, r)) => Diagnostic::at(severity, message, &file.name, &file.text, r),
            // naga gave no position: the whole of the user's file
            None => Diagnostic::file_level(severity, message, self.root_user_file()),
        }
    }

    /// The user's own (first) file.
    pub fn root_user_file(&self) -> &str {
        self.files
            .iter()
            .map(|f| f.name.as_str())
            .find(|n| *n != PRELUDE_NAME && *n != INTERNAL_NAME)
            .unwrap_or(INTERNAL_NAME)
    }
}

/// A user's shader file as read from disk.
#[derive(Clone, Debug)]
pub struct UserShader {
    /// The path as the user gave it (diagnostics print it as is).
    pub name: String,
    pub text: String,
}

/// The default shader, embedded so that rastertoy runs with no files at all.
pub const DEFAULT_SHADER: &str = include_str!("../../playground/default.wgsl");

impl UserShader {
    /// The embedded default (`playground/default.wgsl`).
    pub fn default_shader() -> UserShader {
        UserShader {
            name: "playground/default.wgsl".to_string(),
            text: DEFAULT_SHADER.to_string(),
        }
    }

    /// Reads a file; refuses what is too large, not UTF-8, or holds NUL bytes.
    pub fn load(path: &std::path::Path) -> Result<UserShader, Diagnostic> {
        let name = path.display().to_string();
        let err = |m: String| Diagnostic::file_level(Severity::Error, m, &name);
        let meta = std::fs::metadata(path).map_err(|e| err(format!("cannot read {name}: {e}")))?;
        if meta.len() > MAX_SOURCE_BYTES as u64 {
            return Err(err(format!(
                "{name} is {} bytes; shader files are limited to {} bytes",
                meta.len(),
                MAX_SOURCE_BYTES
            )));
        }
        let bytes = std::fs::read(path).map_err(|e| err(format!("cannot read {name}: {e}")))?;
        UserShader::from_bytes(&name, &bytes)
    }

    /// Checks and wraps raw bytes.
    pub fn from_bytes(name: &str, bytes: &[u8]) -> Result<UserShader, Diagnostic> {
        if bytes.len() > MAX_SOURCE_BYTES {
            return Err(Diagnostic::file_level(
                Severity::Error,
                format!(
                    "{name} is {} bytes; shader files are limited to {MAX_SOURCE_BYTES} bytes",
                    bytes.len()
                ),
                name,
            ));
        }
        let text = match std::str::from_utf8(bytes) {
            Ok(t) => t,
            Err(e) => {
                let valid = &bytes[..e.valid_up_to()];
                let text = String::from_utf8_lossy(valid);
                let mut d = Diagnostic::at(
                    Severity::Error,
                    "the file is not valid UTF-8",
                    name,
                    &text,
                    text.len()..text.len(),
                );
                d.label = format!("invalid byte 0x{:02x} here", bytes[e.valid_up_to()]);
                return Err(d);
            }
        };
        if let Some(i) = text.find('\0') {
            let mut d = Diagnostic::at(Severity::Error, "the file contains a NUL byte", name, text, i..i + 1);
            d.label = "NUL".into();
            return Err(d);
        }
        Ok(UserShader {
            name: name.to_string(),
            text: text.to_string(),
        })
    }
}

/// A composed and validated shading module (vertex and resolve entry points).
#[derive(Clone, Debug)]
pub struct ShadingModule {
    pub composition: Composition,
    pub module: naga::Module,
    /// The `// @param` declarations and their uniform layout.
    pub params: ParamLayout,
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

/// Turns located labels into one diagnostic. The primary location is the first label
/// in the user's files, so that our own code is never blamed for the user's mistake.
fn located(
    c: &Composition,
    message: &str,
    labels: Vec<(Option<std::ops::Range<usize>>, String)>,
    notes: Vec<String>,
) -> Diagnostic {
    let primary = labels
        .iter()
        .position(|(r, _)| r.as_ref().is_some_and(|r| c.in_user_file(r.start)))
        .unwrap_or(0);
    let mut message = message.to_string();
    // a clash with a name of ours: say so plainly
    if message.starts_with("redefinition of") {
        if let Some((r, _)) = labels
            .iter()
            .find(|(r, _)| r.as_ref().is_some_and(|r| !c.in_user_file(r.start)))
        {
            let ours = c
                .locate(r.as_ref().map_or(0, |r| r.start))
                .map(|(f, _)| f.name.clone())
                .unwrap_or_default();
            let name = message.trim_start_matches("redefinition of ").to_string();
            message = if ours == PRELUDE_NAME {
                format!(
                    "{name} is already defined by the rastertoy prelude (see docs/shader-api.md); choose another name"
                )
            } else {
                format!(
                    "{name} is reserved by rastertoy (names starting with rt_ / Rt are reserved); choose another name"
                )
            };
        }
    }
    if notes.iter().any(|n| n.contains("recursion limit")) {
        message = "the code nests too deeply for the WGSL parser (its recursion limit)".into();
    }
    let (range, label) = labels.get(primary).cloned().unwrap_or((None, String::new()));
    let unlocated = range.is_none();
    let mut d = c.diagnostic(Severity::Error, &message, range);
    d.label = label;
    for (k, (r, l)) in labels.iter().enumerate() {
        if k != primary {
            let other = c.diagnostic(Severity::Error, l, r.clone());
            d.notes.push(format!("{}: {}", other.location(), l));
        }
    }
    d.notes.extend(notes);
    if !unlocated && (d.file == PRELUDE_NAME || d.file == INTERNAL_NAME) {
        d.notes.push(
            "this location is in rastertoy's own code, which your file cannot have caused alone: please report it"
                .into(),
        );
    }
    d
}

fn parse_errors(c: &Composition, e: &naga::front::wgsl::ParseError) -> Vec<Diagnostic> {
    let labels = e.labels().map(|(s, l)| (s.to_range(), l.to_string())).collect();
    vec![located(c, e.message(), labels, e.notes().map(str::to_string).collect())]
}

/// Replaces naga's arena handles (`Type [3]`, `Function [2] 'f'`) with WGSL names.
fn readable(module: &naga::Module, text: &str) -> String {
    let mut text = text.to_string();
    // "Function [18] 'fragment' is invalid: " → "in function `fragment`: "
    while let Some(i) = text.find("Function [") {
        let Some(j) = text[i..].find("] '").map(|j| i + j) else {
            break;
        };
        let Some(k) = text[j + 3..].find('\'').map(|k| j + 3 + k) else {
            break;
        };
        let name = text[j + 3..k].to_string();
        let tail = text[k + 1..]
            .strip_prefix(" is invalid")
            .unwrap_or(&text[k + 1..])
            .to_string();
        text = format!("{}in function `{name}`{tail}", &text[..i]);
    }
    for pat in ["Expression [", "Statement ["] {
        while let Some(i) = text.find(pat) {
            let Some(j) = text[i..].find(']').map(|j| i + j) else {
                break;
            };
            let tail = text[j + 1..].strip_prefix(" is invalid: ").map(str::to_string);
            text = match tail {
                Some(t) => format!("{}{t}", &text[..i]),
                None => format!("{}an expression{}", &text[..i], &text[j + 1..]),
            };
        }
    }
    let mut out = String::new();
    let mut rest = text.as_str();
    while let Some(i) = rest.find('[') {
        let (head, tail) = rest.split_at(i);
        let close = tail.find(']');
        let index = close.and_then(|j| tail[1..j].parse::<usize>().ok());
        let is_type = head.trim_end().ends_with("type") || head.trim_end().ends_with("Type");
        match (index, close) {
            (Some(n), Some(j)) if is_type => {
                let name = module.types.iter().nth(n).map(|(h, _)| ty_to_string(module, h));
                out.push_str(head);
                match name {
                    Some(name) => out.push_str(&format!("`{name}`")),
                    None => out.push_str(&tail[..=j]),
                }
                rest = &tail[j + 1..];
            }
            _ => {
                out.push_str(head);
                out.push('[');
                rest = &tail[1..];
            }
        }
    }
    out.push_str(rest);
    out
}

fn validation_errors(
    c: &Composition,
    module: &naga::Module,
    e: &naga::WithSpan<naga::valid::ValidationError>,
) -> Vec<Diagnostic> {
    let mut message = e.as_inner().to_string();
    let mut source: Option<&dyn std::error::Error> = std::error::Error::source(e.as_inner());
    while let Some(s) = source {
        message.push_str(": ");
        message.push_str(&s.to_string());
        source = s.source();
    }
    // naga lists spans outermost first (function, then expression): the innermost
    // one in the user's files is where the mistake is
    let mut labels: Vec<(Option<std::ops::Range<usize>>, String)> =
        e.spans().map(|(s, l)| (s.to_range(), readable(module, l))).collect();
    labels.reverse();
    for (_, l) in &mut labels {
        if l.starts_with("naga::") {
            *l = "here".into();
        }
    }
    vec![located(c, &readable(module, &message), labels, Vec::new())]
}

/// Runs `f` on a thread with a large stack, turning a panic into an error, so that
/// hostile input (deep nesting, huge files) cannot take the program down.
pub fn guarded<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> Result<T, String> {
    let handle = std::thread::Builder::new()
        .name("shader-parse".into())
        .stack_size(256 << 20)
        .spawn(move || std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)))
        .map_err(|e| format!("cannot start the parser thread: {e}"))?;
    match handle.join() {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(p)) | Err(p) => {
            let what = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(format!("the WGSL parser failed on this input: {what}"))
        }
    }
}

fn function_named<'m>(
    module: &'m naga::Module,
    name: &str,
) -> Option<(naga::Handle<naga::Function>, &'m naga::Function)> {
    module.functions.iter().find(|(_, f)| f.name.as_deref() == Some(name))
}

fn type_name(module: &naga::Module, ty: naga::Handle<naga::Type>) -> String {
    ty_to_string(module, ty)
}

/// A readable WGSL spelling of a type (`vec4<f32>`, `Fragment`), never `[35]`.
pub fn ty_to_string(module: &naga::Module, ty: naga::Handle<naga::Type>) -> String {
    let t = &module.types[ty];
    if let Some(n) = &t.name {
        return n.clone();
    }
    match &t.inner {
        naga::TypeInner::Scalar(s) => scalar_name(*s),
        naga::TypeInner::Vector { size, scalar } => {
            format!("vec{}<{}>", *size as u8, scalar_name(*scalar))
        }
        naga::TypeInner::Matrix { columns, rows, scalar } => {
            format!("mat{}x{}<{}>", *columns as u8, *rows as u8, scalar_name(*scalar))
        }
        naga::TypeInner::Array { base, size, .. } => match size {
            naga::ArraySize::Constant(n) => format!("array<{}, {n}>", ty_to_string(module, *base)),
            _ => format!("array<{}>", ty_to_string(module, *base)),
        },
        other => format!("{other:?}"),
    }
}

fn scalar_name(s: naga::Scalar) -> String {
    let k = match s.kind {
        naga::ScalarKind::Float => "f",
        naga::ScalarKind::Sint => "i",
        naga::ScalarKind::Uint => "u",
        naga::ScalarKind::Bool => return "bool".into(),
        _ => return format!("{s:?}"),
    };
    format!("{k}{}", s.width * 8)
}

/// Checks the user's entry contract up front, with plain messages.
fn check_contract(c: &Composition, module: &naga::Module, user: &UserShader) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    let user_range = |h: naga::Handle<naga::Function>| module.functions.get_span(h).to_range();
    let expect = |name: &str, args: &[&str], ret: &str, out: &mut Vec<Diagnostic>| {
        let Some((h, f)) = function_named(module, name) else {
            return;
        };
        let got_args: Vec<String> = f.arguments.iter().map(|a| type_name(module, a.ty)).collect();
        let got_ret = f
            .result
            .as_ref()
            .map(|r| type_name(module, r.ty))
            .unwrap_or_else(|| "nothing".into());
        if got_args != args || got_ret != ret {
            let mut d = c.diagnostic(
                Severity::Error,
                &format!(
                    "`{name}` must be `fn {name}({}) -> {ret}`, but it takes ({}) and returns {got_ret}",
                    args.iter()
                        .enumerate()
                        .map(|(i, a)| format!("in{}: {a}", if i == 0 { String::new() } else { i.to_string() }))
                        .collect::<Vec<_>>()
                        .join(", "),
                    got_args.join(", ")
                ),
                user_range(h),
            );
            d.label = "wrong signature".into();
            out.push(d);
        }
    };
    if function_named(module, "fragment").is_none() {
        let mut d = Diagnostic::file_level(
            Severity::Error,
            "no `fragment` function: a shader file must define `fn fragment(in: Fragment) -> vec4<f32>`",
            &user.name,
        );
        d.line_text.clear();
        out.push(d);
    }
    expect("fragment", &["Fragment"], "vec4<f32>", &mut out);
    expect("vertex", &["VertexInput"], "VertexOutput", &mut out);
    expect("background", &["vec2<f32>"], "vec4<f32>", &mut out);
    out
}

/// Composes and validates a user shader. Errors and warnings come back located
/// in the user's file; an error in our own code is named as such.
pub fn compose(user: &UserShader, caps: naga::valid::Capabilities) -> Result<ShadingModule, Vec<Diagnostic>> {
    compose_for(user, caps, Stages::Compute)
}

/// As [`compose`], for the given passes.
pub fn compose_for(
    user: &UserShader,
    caps: naga::valid::Capabilities,
    stages: Stages,
) -> Result<ShadingModule, Vec<Diagnostic>> {
    let user = user.clone();
    guarded(move || compose_inner(&user, caps, stages))
        .map_err(|m| vec![Diagnostic::file_level(Severity::Error, m, INTERNAL_NAME)])?
}

/// How deep `#include`s may nest.
const MAX_INCLUDE_DEPTH: usize = 32;

struct Gather<'a> {
    composition: &'a mut Composition,
    /// canonical paths of the include chain, for cycle detection
    stack: Vec<std::path::PathBuf>,
    /// files already spliced (each file is included once)
    done: Vec<std::path::PathBuf>,
    errors: Vec<Diagnostic>,
    params: Vec<Param>,
}

fn canonical(name: &str) -> std::path::PathBuf {
    std::fs::canonicalize(name).unwrap_or_else(|_| std::path::PathBuf::from(name))
}

/// `#include "path"` on a line of its own: the path, and where the quotes are.
fn include_target(line: &str) -> Option<Result<&str, ()>> {
    let t = line.trim();
    let rest = t.strip_prefix("#include")?;
    let rest = rest.trim();
    Some(
        rest.strip_prefix('"')
            .and_then(|r| r.strip_suffix('"'))
            .filter(|p| !p.is_empty())
            .ok_or(()),
    )
}

impl Gather<'_> {
    /// Splices file `name` (whose text is `text`), expanding its includes in place.
    fn file(&mut self, name: &str, text: &str) {
        let idx = self.composition.add_file(name, text);
        parse_annotations(name, text, &mut self.params, &mut self.errors);
        self.stack.push(canonical(name));
        let mut offset = 0;
        let mut chunk_start = 0;
        for line in text.split_inclusive('\n') {
            let line_start = offset;
            offset += line.len();
            let Some(target) = include_target(line) else { continue };
            let span = line_start + (line.len() - line.trim_start().len())..line_start + line.trim_end().len();
            let error = |m: String| {
                let mut d = Diagnostic::at(Severity::Error, m, name, text, span.clone());
                d.label = "in this #include".into();
                d
            };
            self.composition.push_range(idx, chunk_start..line_start);
            chunk_start = offset;
            let Ok(rel) = target else {
                self.errors
                    .push(error("expected #include \"relative/path.wgsl\"".into()));
                continue;
            };
            let base = std::path::Path::new(name).parent().unwrap_or(std::path::Path::new(""));
            let path = base.join(rel);
            let path_name = path.display().to_string();
            let key = canonical(&path_name);
            if let Some(i) = self.stack.iter().position(|p| *p == key) {
                let mut chain: Vec<String> = self.stack[i..].iter().map(|p| p.display().to_string()).collect();
                chain.push(key.display().to_string());
                self.errors
                    .push(error(format!("#include cycle: {}", chain.join(" → "))));
                continue;
            }
            if self.done.contains(&key) {
                continue;
            }
            if self.stack.len() >= MAX_INCLUDE_DEPTH {
                self.errors
                    .push(error(format!("#includes nest deeper than {MAX_INCLUDE_DEPTH}")));
                continue;
            }
            match UserShader::load(&path) {
                Ok(inc) => {
                    self.done.push(key);
                    self.file(&path_name, &inc.text);
                }
                Err(mut d) => {
                    let mut e = error(format!("cannot include {path_name}: {}", d.message));
                    e.notes.append(&mut d.notes);
                    self.errors.push(e);
                }
            }
        }
        self.composition.push_range(idx, chunk_start..text.len());
        self.stack.pop();
    }
}

/// Things a fragment shader may do but a compute shader may not, caught with a plain
/// message at the call (naga would only say the entry point is invalid).
fn compute_only_checks(c: &Composition) -> Vec<Diagnostic> {
    const IMPLICIT: [&str; 7] = [
        "textureSample(",
        "textureSampleBias(",
        "textureSampleCompare(",
        "dpdx",
        "dpdy",
        "fwidth",
        "discard",
    ];
    let mut out = Vec::new();
    for f in c
        .files
        .iter()
        .filter(|f| f.name != PRELUDE_NAME && f.name != INTERNAL_NAME)
    {
        let mut offset = 0;
        for line in f.text.split_inclusive('\n') {
            let code = line.split("//").next().unwrap_or("");
            for pat in IMPLICIT {
                let Some(i) = code.find(pat) else { continue };
                let before_ok = code[..i]
                    .chars()
                    .last()
                    .is_none_or(|ch| !(ch.is_alphanumeric() || ch == '_'));
                let after = code[i + pat.len()..].chars().next();
                let after_ok = pat.ends_with('(') || after.is_none_or(|ch| !(ch.is_alphanumeric() || ch == '_'));
                if !(before_ok && after_ok) {
                    continue;
                }
                let name = pat.trim_end_matches('(');
                let hint = if name == "discard" {
                    "the resolve pass is a compute shader: return the background colour, or an alpha of 0, instead of `discard`"
                } else {
                    "the resolve pass is a compute shader, which has no implicit derivatives: use \
                     sample_trilinear(t, uv, in.duv_dx, in.duv_dy), textureSampleGrad or textureSampleLevel, \
                     and in.duv_dx / in.duv_dy for derivatives"
                };
                let mut d = Diagnostic::at(
                    Severity::Error,
                    format!("`{name}` is not available in rastertoy shaders"),
                    &f.name,
                    &f.text,
                    offset + i..offset + i + name.len(),
                );
                d.label = "needs a fragment shader".into();
                d.notes.push(hint.into());
                out.push(d);
            }
            offset += line.len();
        }
    }
    out
}

fn compose_inner(
    user: &UserShader,
    caps: naga::valid::Capabilities,
    stages: Stages,
) -> Result<ShadingModule, Vec<Diagnostic>> {
    // First the prelude and the user's files alone: their errors, and which
    // optional functions the user wrote.
    let mut head = Composition::default();
    if stages == Stages::Hardware {
        // enable directives must precede every declaration
        head.push_file(INTERNAL_NAME, "enable primitive_index;");
    }
    head.push_file(PRELUDE_NAME, PRELUDE);
    let mut g = Gather {
        composition: &mut head,
        stack: Vec::new(),
        done: vec![canonical(&user.name)],
        errors: Vec::new(),
        params: Vec::new(),
    };
    g.file(&user.name, &user.text);
    let (mut errors, params) = (g.errors, g.params);
    errors.extend(compute_only_checks(g.composition));
    if !errors.is_empty() {
        return Err(errors);
    }
    let params = ParamLayout::new(params);
    let mut probe = head.clone();
    probe.push_file(INTERNAL_NAME, &params.wgsl());
    let module = naga::front::wgsl::parse_str(&probe.source).map_err(|e| parse_errors(&probe, &e))?;
    let contract = check_contract(&probe, &module, user);
    if !contract.is_empty() {
        return Err(contract);
    }
    let mut full = head;
    let mut internal = params.wgsl();
    if function_named(&module, "vertex").is_none() {
        internal.push_str("fn vertex(in: VertexInput) -> VertexOutput { return default_vertex(in); }\n");
    }
    if function_named(&module, "background").is_none() {
        internal.push_str("fn background(pixel: vec2<f32>) -> vec4<f32> { return default_background(pixel); }\n");
    }
    internal.push_str(&match stages {
        Stages::Compute => format!("{TYPES}{SHADING_BINDINGS}{VERTEX_STAGE}{FRAGMENT_INPUT}{RESOLVE_STAGE}"),
        Stages::Hardware => format!("{TYPES}{HARDWARE_BINDINGS}{FRAGMENT_INPUT}{HARDWARE_STAGE}"),
    });
    full.push_file(INTERNAL_NAME, &internal);
    let module = naga::front::wgsl::parse_str(&full.source).map_err(|e| parse_errors(&full, &e))?;
    let mut validator = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), caps);
    validator
        .validate(&module)
        .map_err(|e| validation_errors(&full, &module, &e))?;
    Ok(ShadingModule {
        composition: full,
        module,
        params,
        warnings: Vec::new(),
    })
}

/// Validates one of rastertoy's own modules (no user code).
pub fn validate_internal(name: &str, source: &str, caps: naga::valid::Capabilities) -> Result<(), String> {
    let module = naga::front::wgsl::parse_str(source).map_err(|e| e.emit_to_string_with_path(source, name))?;
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), caps)
        .validate(&module)
        .map_err(|e| e.emit_to_string_with_path(source, name))?;
    Ok(())
}
