//! The text one GLSL pass is read from: its Common file first (a Shadertoy shader's
//! code shared by every pass), then its own file, each with its `#include`s spliced in
//! place, and the map that takes an offset of that text back to a file and an offset in
//! it, so that every diagnostic names the user's own file, line and column.

use crate::shader::diagnostics::{Diagnostic, Severity};
use crate::shader::gather::{gather_after, Gathered};
use crate::shader::source::UserShader;

/// A run of a file's text in the joined text.
struct Piece {
    at: usize,
    file: usize,
    start: usize,
    len: usize,
}

/// The joined text of a pass, as a shader of the root's name, and its map.
pub(super) struct Joined {
    pub(super) user: UserShader,
    /// (name, text) of every file read, the root first
    pub(super) files: Vec<(String, String)>,
    pieces: Vec<Piece>,
}

impl Joined {
    /// `user` and its includes, after `common` and its includes (when there is one).
    pub(super) fn read(user: &UserShader, common: Option<&UserShader>) -> Result<Joined, Vec<Diagnostic>> {
        let mut j = Joined {
            user: UserShader {
                text: String::new(),
                ..user.clone()
            },
            files: Vec::new(),
            pieces: Vec::new(),
        };
        let mut errors = Vec::new();
        let mut done = Vec::new();
        if let Some(c) = common {
            let g = crate::shader::gather::gather(c);
            done = g.files.iter().map(|(n, _)| n.clone()).collect();
            j.push(g, &mut errors);
        }
        let g = gather_after(user, &done);
        j.push(g, &mut errors);
        // the root's name first, as diagnostics and the watch want it
        if let Some(i) = j.files.iter().position(|(n, _)| *n == user.name) {
            let root = j.files.remove(i);
            j.files.insert(0, root);
            for p in &mut j.pieces {
                p.file = match p.file {
                    f if f == i => 0,
                    f if f < i => f + 1,
                    f => f,
                };
            }
        }
        if errors.is_empty() {
            Ok(j)
        } else {
            Err(errors)
        }
    }

    fn push(&mut self, g: Gathered, errors: &mut Vec<Diagnostic>) {
        let base = self.files.len();
        for (file, range) in g.chunks {
            let text = &g.files[file].1[range.clone()];
            self.pieces.push(Piece {
                at: self.user.text.len(),
                file: base + file,
                start: range.start,
                len: range.len(),
            });
            self.user.text.push_str(text);
            // a file that ends without a line break ends its line all the same
            if !text.is_empty() && !text.ends_with('\n') {
                self.user.text.push('\n');
            }
        }
        self.files.extend(g.files);
        errors.extend(g.errors);
    }

    /// The file and offset in it of joined offset `off`.
    pub(super) fn locate(&self, off: usize) -> (usize, usize) {
        match self.pieces.iter().rposition(|p| p.at <= off) {
            None => (0, 0),
            Some(i) => {
                let p = &self.pieces[i];
                (p.file, p.start + (off - p.at).min(p.len))
            }
        }
    }

    /// `d`, said of the joined text, at its place in the user's file.
    pub(super) fn relocate(&self, d: Diagnostic) -> Diagnostic {
        if d.file != self.user.name {
            return d;
        }
        if d.line_text.is_empty() && d.range() == (0..0) && d.start.line == 1 {
            let mut out = Diagnostic::file_level(d.severity, d.message.clone(), &self.files[0].0);
            out.notes = d.notes;
            out.label = d.label;
            return out;
        }
        let r = d.range();
        let (file, start) = self.locate(r.start);
        let (end_file, end) = self.locate(r.end);
        let end = if end_file == file { end.max(start) } else { start };
        let (name, text) = &self.files[file];
        let mut out = Diagnostic::at(d.severity, d.message.clone(), name, text, start..end);
        out.label = d.label;
        out.notes = d.notes;
        out.secondary = d.secondary;
        out
    }

    /// A file-level error about the root file.
    pub(super) fn error(&self, m: String) -> Diagnostic {
        Diagnostic::file_level(Severity::Error, m, &self.user.name)
    }
}
