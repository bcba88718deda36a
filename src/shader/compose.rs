//! Splices the prelude, the user's file and rastertoy's stage code into one WGSL
//! module, validates it with naga, and maps every diagnostic back to the file
//! and line where the text came from.

use super::diagnostics::{Diagnostic, Severity};

/// The prelude every user file is spliced after.
pub const PRELUDE: &str = include_str!("prelude.wgsl");
const TYPES: &str = include_str!("../raster/types.wgsl");
const SHADING_BINDINGS: &str = include_str!("../raster/shading_bindings.wgsl");
const VERTEX_STAGE: &str = include_str!("../raster/vertex.wgsl");
const RESOLVE_STAGE: &str = include_str!("../raster/resolve.wgsl");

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
        let file = self.files.len();
        self.files.push(SourceFile {
            name: name.to_string(),
            text: text.to_string(),
        });
        self.segments.push(Segment {
            start: self.source.len(),
            len: text.len(),
            file,
            file_offset: 0,
        });
        self.source.push_str(text);
        self.source.push('\n');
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
    pub fn diagnostic(
        &self,
        severity: Severity,
        message: &str,
        range: Option<std::ops::Range<usize>>,
    ) -> Diagnostic {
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
            None => Diagnostic::file_level(severity, message, INTERNAL_NAME),
        }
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
            let mut d = Diagnostic::at(
                Severity::Error,
                "the file contains a NUL byte",
                name,
                text,
                i..i + 1,
            );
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
    caps
}

fn parse_errors(c: &Composition, e: &naga::front::wgsl::ParseError) -> Vec<Diagnostic> {
    let mut labels = e.labels();
    let (span, label) = match labels.next() {
        Some((s, l)) => (s.to_range(), l.to_string()),
        None => (None, String::new()),
    };
    let mut d = c.diagnostic(Severity::Error, e.message(), span);
    d.label = label;
    for (s, l) in labels {
        let other = c.diagnostic(Severity::Error, l, s.to_range());
        d.notes.push(format!("{}: {}", other.location(), l));
    }
    d.notes.extend(e.notes().map(str::to_string));
    vec![d]
}

fn validation_errors(
    c: &Composition,
    e: &naga::WithSpan<naga::valid::ValidationError>,
) -> Vec<Diagnostic> {
    let mut message = e.as_inner().to_string();
    let mut source: Option<&dyn std::error::Error> = std::error::Error::source(e.as_inner());
    while let Some(s) = source {
        message.push_str(": ");
        message.push_str(&s.to_string());
        source = s.source();
    }
    let mut spans = e.spans();
    let (range, label) = match spans.next() {
        Some((s, l)) => (s.to_range(), l.clone()),
        None => (None, String::new()),
    };
    let mut d = c.diagnostic(Severity::Error, &message, range);
    d.label = label;
    for (s, l) in spans {
        let other = c.diagnostic(Severity::Error, l, s.to_range());
        d.notes.push(format!("{}: {}", other.location(), l));
    }
    vec![d]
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
    module
        .functions
        .iter()
        .find(|(_, f)| f.name.as_deref() == Some(name))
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
        naga::TypeInner::Matrix {
            columns,
            rows,
            scalar,
        } => {
            format!(
                "mat{}x{}<{}>",
                *columns as u8,
                *rows as u8,
                scalar_name(*scalar)
            )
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
        let got_args: Vec<String> = f
            .arguments
            .iter()
            .map(|a| type_name(module, a.ty))
            .collect();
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
                    args.iter().enumerate().map(|(i, a)| format!("in{}: {a}", if i == 0 { String::new() } else { i.to_string() })).collect::<Vec<_>>().join(", "),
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
pub fn compose(
    user: &UserShader,
    caps: naga::valid::Capabilities,
) -> Result<ShadingModule, Vec<Diagnostic>> {
    let user = user.clone();
    guarded(move || compose_inner(&user, caps))
        .map_err(|m| vec![Diagnostic::file_level(Severity::Error, m, INTERNAL_NAME)])?
}

fn compose_inner(
    user: &UserShader,
    caps: naga::valid::Capabilities,
) -> Result<ShadingModule, Vec<Diagnostic>> {
    // First the prelude and the user's code alone: their errors, and which
    // optional functions the user wrote.
    let mut head = Composition::default();
    head.push_file(PRELUDE_NAME, PRELUDE);
    head.push_file(&user.name, &user.text);
    let module = naga::front::wgsl::parse_str(&head.source).map_err(|e| parse_errors(&head, &e))?;
    let contract = check_contract(&head, &module, user);
    if !contract.is_empty() {
        return Err(contract);
    }
    let mut full = head;
    let mut shims = String::new();
    if function_named(&module, "vertex").is_none() {
        shims.push_str(
            "fn vertex(in: VertexInput) -> VertexOutput { return default_vertex(in); }\n",
        );
    }
    if function_named(&module, "background").is_none() {
        shims.push_str(
            "fn background(pixel: vec2<f32>) -> vec4<f32> { return default_background(pixel); }\n",
        );
    }
    full.push_file(
        INTERNAL_NAME,
        &format!("{shims}{TYPES}{SHADING_BINDINGS}{VERTEX_STAGE}{RESOLVE_STAGE}"),
    );
    let module = naga::front::wgsl::parse_str(&full.source).map_err(|e| parse_errors(&full, &e))?;
    let mut validator = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), caps);
    validator
        .validate(&module)
        .map_err(|e| validation_errors(&full, &e))?;
    Ok(ShadingModule {
        composition: full,
        module,
        warnings: Vec::new(),
    })
}

/// Validates one of rastertoy's own modules (no user code).
pub fn validate_internal(
    name: &str,
    source: &str,
    caps: naga::valid::Capabilities,
) -> Result<(), String> {
    let module = naga::front::wgsl::parse_str(source)
        .map_err(|e| e.emit_to_string_with_path(source, name))?;
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), caps)
        .validate(&module)
        .map_err(|e| e.emit_to_string_with_path(source, name))?;
    Ok(())
}
