//! The user's files: the root, its `#include`s expanded in place (each file once, cycles
//! and missing files reported at the `#include` line), and the `// @param` lines.

use super::diagnostics::{Diagnostic, Severity};
use super::panels::{parse_panel_normals, parse_panels, PanelNormals};
use super::params::{parse_annotations, Param};
use super::source::UserShader;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// How deep `#include`s may nest.
const MAX_INCLUDE_DEPTH: usize = 32;

/// The user's files, and the order their text goes into the module.
#[derive(Default)]
pub struct Gathered {
    /// (name, text), the root first
    pub files: Vec<(String, String)>,
    /// (file, byte range): the text in module order, includes spliced in place of
    /// their `#include` lines
    pub chunks: Vec<(usize, Range<usize>)>,
    pub params: Vec<Param>,
    /// the `// @panels` names (empty: one panel)
    pub panels: Vec<String>,
    /// the `// @panel-normals` (empty: the mesh's own in every panel)
    pub panel_normals: PanelNormals,
    pub errors: Vec<Diagnostic>,
}

fn canonical(name: &str) -> PathBuf {
    std::fs::canonicalize(name).unwrap_or_else(|_| PathBuf::from(name))
}

/// The paths of a text's well-formed `#include "path"` lines, as written.
pub fn included_paths(text: &str) -> Vec<&str> {
    text.lines().filter_map(|l| include_target(l)?.ok()).collect()
}

/// `#include "path"` (or `<path>`, as GLSL tools write it) on a line of its own: the path
/// (Err when malformed).
pub fn include_target(line: &str) -> Option<Result<&str, ()>> {
    let rest = line.trim().strip_prefix("#include")?.trim();
    let quoted = |open: char, close: char| rest.strip_prefix(open).and_then(|r| r.strip_suffix(close));
    Some(
        quoted('"', '"')
            .or_else(|| quoted('<', '>'))
            .filter(|p| !p.is_empty())
            .ok_or(()),
    )
}

struct Gather {
    out: Gathered,
    /// the folders includes may read (canonical): the root file's, and `--include-dir`s
    roots: Vec<PathBuf>,
    /// canonical paths of the include chain, for cycle detection
    stack: Vec<PathBuf>,
    /// files already spliced
    done: Vec<PathBuf>,
    /// an editor's unsaved buffers, by canonical path
    unsaved: std::sync::Arc<Vec<(PathBuf, String)>>,
}

/// Gathers `user` and everything it includes.
pub fn gather(user: &UserShader) -> Gathered {
    gather_after(user, &[])
}

/// [`gather`], with the files `done` already read elsewhere (a Shadertoy shader's Common
/// pass, which every pass reads first): an `#include` of one of them reads nothing.
pub fn gather_after(user: &UserShader, done: &[String]) -> Gathered {
    let folder = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| normalized(p));
    let root_dir = Path::new(&user.name).parent().unwrap_or(Path::new(""));
    let root_dir = if root_dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        root_dir
    };
    let mut roots = vec![folder(root_dir)];
    roots.extend(user.include_dirs.iter().map(|d| folder(d)));
    let mut g = Gather {
        out: Gathered::default(),
        roots,
        stack: Vec::new(),
        done: std::iter::once(user.name.as_str())
            .chain(done.iter().map(String::as_str))
            .map(canonical)
            .collect(),
        unsaved: user.unsaved.clone(),
    };
    g.file(&user.name, &user.text);
    if let Some(d) = g.out.panel_normals.check(g.out.panels.len()) {
        g.out.errors.push(d);
    }
    g.out
}

/// The `#import` a shader may carry for wgsl-analyzer: rastertoy reads nothing for it.
pub const PRELUDE_IMPORT: &str = "rastertoy::prelude";

/// File extensions of shader sources: what an `#include` may read (a diagnostic quotes
/// the lines of what it reads).
pub const SOURCE_EXTENSIONS: &[&str] = &["wgsl", "wgsli", "glsl", "frag", "vert", "inc"];

/// `path` with `.` and `..` taken out, for a file that does not exist (yet).
fn normalized(path: &Path) -> PathBuf {
    let absolute = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    let mut out = PathBuf::new();
    for c in absolute.components() {
        match c {
            std::path::Component::ParentDir => {
                out.pop();
            }
            std::path::Component::CurDir => {}
            c => out.push(c),
        }
    }
    out
}

impl Gather {
    /// Whether an `#include` may read `path`: a shader source inside the root file's
    /// folder tree or an `--include-dir`'s (links followed), never another file.
    fn allowed(&self, path: &Path) -> Result<(), String> {
        let real = std::fs::canonicalize(path).unwrap_or_else(|_| normalized(path));
        if !self.roots.iter().any(|r| real.starts_with(r)) {
            return Err(format!(
                "it is outside the shader's folder {} (an #include reads files in the shader's folder and \
                 below; --include-dir DIR lets it read another folder)",
                self.roots[0].display()
            ));
        }
        let source = real
            .extension()
            .is_some_and(|e| SOURCE_EXTENSIONS.iter().any(|x| e.eq_ignore_ascii_case(x)));
        if !source {
            return Err(format!(
                "it is not a shader source (an #include reads a file ending in {})",
                SOURCE_EXTENSIONS
                    .iter()
                    .map(|e| format!(".{e}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
        Ok(())
    }

    fn file(&mut self, name: &str, text: &str) {
        let idx = self.out.files.len();
        self.out.files.push((name.to_string(), text.to_string()));
        parse_annotations(name, text, &mut self.out.params, &mut self.out.errors);
        parse_panels(name, text, &mut self.out.panels, &mut self.out.errors);
        parse_panel_normals(name, text, &mut self.out.panel_normals, &mut self.out.errors);
        self.stack.push(canonical(name));
        let mut offset = 0;
        let mut chunk_start = 0;
        for line in text.split_inclusive('\n') {
            let line_start = offset;
            offset += line.len();
            let span = line_start + (line.len() - line.trim_start().len())..line_start + line.trim_end().len();
            if let Some(what) = line.trim().strip_prefix("#import") {
                // `#import rastertoy::prelude` is for wgsl-analyzer (its customImports):
                // the prelude is always there, so the line reads nothing
                self.out.chunks.push((idx, chunk_start..line_start));
                chunk_start = offset;
                if what.trim() != PRELUDE_IMPORT {
                    let mut d = Diagnostic::at(
                        Severity::Error,
                        format!("#import{what}: rastertoy reads `#include \"file.wgsl\"`"),
                        name,
                        text,
                        span,
                    );
                    d.label = "in this #import".into();
                    d.notes.push(format!(
                        "`#import {PRELUDE_IMPORT}` is the one #import it takes (and ignores): the line that tells \
                         wgsl-analyzer where the prelude is (docs/editors.md)"
                    ));
                    self.out.errors.push(d);
                }
                continue;
            }
            let Some(target) = include_target(line) else { continue };
            let error = |m: String| {
                let mut d = Diagnostic::at(Severity::Error, m, name, text, span.clone());
                d.label = "in this #include".into();
                d
            };
            self.out.chunks.push((idx, chunk_start..line_start));
            chunk_start = offset;
            let Ok(rel) = target else {
                self.out
                    .errors
                    .push(error("expected #include \"relative/path.wgsl\"".into()));
                continue;
            };
            let base = Path::new(name).parent().unwrap_or(Path::new(""));
            let path = base.join(rel);
            let path_name = path.display().to_string();
            if let Err(why) = self.allowed(&path) {
                self.out.errors.push(error(format!("cannot include {rel}: {why}")));
                continue;
            }
            let key = canonical(&path_name);
            if let Some(i) = self.stack.iter().position(|p| *p == key) {
                let mut chain: Vec<String> = self.stack[i..].iter().map(|p| p.display().to_string()).collect();
                chain.push(key.display().to_string());
                self.out
                    .errors
                    .push(error(format!("#include cycle: {}", chain.join(" → "))));
                continue;
            }
            if self.done.contains(&key) {
                continue;
            }
            if self.stack.len() >= MAX_INCLUDE_DEPTH {
                self.out
                    .errors
                    .push(error(format!("#includes nest deeper than {MAX_INCLUDE_DEPTH}")));
                continue;
            }
            let unsaved = self.unsaved.iter().find(|(p, _)| *p == key).map(|(_, t)| t.clone());
            let read = match unsaved {
                Some(text) => Ok(UserShader::new(path_name.clone(), text)),
                None => UserShader::load(&path),
            };
            match read {
                Ok(inc) => {
                    self.done.push(key);
                    self.file(&path_name, &inc.text);
                }
                Err(mut d) => {
                    let mut e = error(format!("cannot include {path_name}: {}", d.message));
                    e.notes.append(&mut d.notes);
                    self.out.errors.push(e);
                }
            }
        }
        self.out.chunks.push((idx, chunk_start..text.len()));
        self.stack.pop();
    }
}
