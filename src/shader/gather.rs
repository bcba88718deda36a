//! The user's files: the root, its `#include`s expanded in place (each file once, cycles
//! and missing files reported at the `#include` line), and the `// @param` lines.

use super::diagnostics::{Diagnostic, Severity};
use super::panels::parse_panels;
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
    pub errors: Vec<Diagnostic>,
}

fn canonical(name: &str) -> PathBuf {
    std::fs::canonicalize(name).unwrap_or_else(|_| PathBuf::from(name))
}

/// The paths of a text's well-formed `#include "path"` lines, as written.
pub fn included_paths(text: &str) -> Vec<&str> {
    text.lines().filter_map(|l| include_target(l)?.ok()).collect()
}

/// `#include "path"` on a line of its own: the path (Err when malformed).
fn include_target(line: &str) -> Option<Result<&str, ()>> {
    let rest = line.trim().strip_prefix("#include")?.trim();
    Some(
        rest.strip_prefix('"')
            .and_then(|r| r.strip_suffix('"'))
            .filter(|p| !p.is_empty())
            .ok_or(()),
    )
}

struct Gather {
    out: Gathered,
    /// canonical paths of the include chain, for cycle detection
    stack: Vec<PathBuf>,
    /// files already spliced
    done: Vec<PathBuf>,
}

/// Gathers `user` and everything it includes.
pub fn gather(user: &UserShader) -> Gathered {
    let mut g = Gather {
        out: Gathered::default(),
        stack: Vec::new(),
        done: vec![canonical(&user.name)],
    };
    g.file(&user.name, &user.text);
    g.out
}

impl Gather {
    fn file(&mut self, name: &str, text: &str) {
        let idx = self.out.files.len();
        self.out.files.push((name.to_string(), text.to_string()));
        parse_annotations(name, text, &mut self.out.params, &mut self.out.errors);
        parse_panels(name, text, &mut self.out.panels, &mut self.out.errors);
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
            match UserShader::load(&path) {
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
