//! Splices the prelude, the user's file (with its includes) and rastertoy's stage code
//! into one WGSL module, validates it with naga, and keeps a source map so that every
//! diagnostic points at the file and line where its text came from. The stage code
//! belongs to the rasterizer (`raster::wgsl::stages`); this module knows only that it
//! follows the user's code.

use super::diagnostics::{Diagnostic, Severity};
use super::params::{parse_annotations, Param, ParamLayout};
use super::source::UserShader;
use super::validate::{check_contract, compute_only_checks, function_named, parse_errors, validation_errors};

/// The prelude every user file is spliced after.
pub const PRELUDE: &str = include_str!("prelude.wgsl");

/// The name diagnostics give the prelude.
pub const PRELUDE_NAME: &str = "<prelude>";
/// The name diagnostics give rastertoy's own stage code.
pub const INTERNAL_NAME: &str = "<rastertoy>";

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

    /// The user's files (the root and its includes), as paths to watch.
    pub fn user_files(&self) -> Vec<std::path::PathBuf> {
        self.files
            .iter()
            .filter(|f| f.name != PRELUDE_NAME && f.name != INTERNAL_NAME)
            .map(|f| std::path::PathBuf::from(&f.name))
            .collect()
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

/// Runs `f` on a thread with a large stack, turning a panic into an error, so that
/// hostile input (deep nesting, huge files) cannot take the program down.
fn guarded<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> Result<T, String> {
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

/// Composes and validates a user shader before `stages`. Errors and warnings come back
/// located in the user's files; an error in our own code is named as such.
pub fn compose(
    user: &UserShader,
    caps: naga::valid::Capabilities,
    stages: &Stages,
) -> Result<ShadingModule, Vec<Diagnostic>> {
    let (user, stages) = (user.clone(), stages.clone());
    guarded(move || compose_inner(&user, caps, &stages))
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

fn compose_inner(
    user: &UserShader,
    caps: naga::valid::Capabilities,
    stages: &Stages,
) -> Result<ShadingModule, Vec<Diagnostic>> {
    // First the prelude and the user's files alone: their errors, and which
    // optional functions the user wrote.
    let mut head = Composition::default();
    if !stages.directives.is_empty() {
        // enable directives must precede every declaration
        head.push_file(INTERNAL_NAME, &stages.directives);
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
    internal.push_str(&stages.code);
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
