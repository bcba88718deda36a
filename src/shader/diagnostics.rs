//! Diagnostics located in the user's own files, rendered like codespan.

use std::fmt::Write as _;

/// How bad a diagnostic is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Severity {
    Error,
    Warning,
}

impl Severity {
    pub fn as_str(self) -> &'static str {
        match self {
            Severity::Error => "error",
            Severity::Warning => "warning",
        }
    }
}

/// A position in a source file: 1-based line and column (in characters).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Position {
    pub line: usize,
    pub column: usize,
}

/// One message, pointing into one file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    pub severity: Severity,
    pub message: String,
    /// Path as the user named it; `<prelude>` or `<rastertoy>` for our own code.
    pub file: String,
    pub start: Position,
    pub end: Position,
    /// The text of the line at `start`, for the snippet.
    pub line_text: String,
    /// Short text under the caret.
    pub label: String,
    pub notes: Vec<String>,
}

/// Line and column of a byte offset in `text`.
pub fn position(text: &str, offset: usize) -> Position {
    let offset = floor_char_boundary(text, offset.min(text.len()));
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = text[line_start..offset].chars().count() + 1;
    Position { line, column }
}

fn floor_char_boundary(text: &str, mut i: usize) -> usize {
    while i > 0 && !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// The text of the 1-based line `line`.
pub fn line_text(text: &str, line: usize) -> String {
    // control characters would garble a terminal; show them as escapes
    text.lines()
        .nth(line.saturating_sub(1))
        .unwrap_or("")
        .chars()
        .map(|c| {
            if c.is_control() && c != '\t' {
                char::REPLACEMENT_CHARACTER
            } else {
                c
            }
        })
        .collect()
}

impl Diagnostic {
    /// A diagnostic at a byte range of `text`.
    pub fn at(
        severity: Severity,
        message: impl Into<String>,
        file: &str,
        text: &str,
        range: std::ops::Range<usize>,
    ) -> Diagnostic {
        let start = position(text, range.start);
        let end = position(text, range.end.max(range.start));
        Diagnostic {
            severity,
            message: message.into(),
            file: file.to_string(),
            start,
            end,
            line_text: line_text(text, start.line),
            label: String::new(),
            notes: Vec::new(),
        }
    }

    /// A diagnostic about a whole file, with no position in it.
    pub fn file_level(severity: Severity, message: impl Into<String>, file: &str) -> Diagnostic {
        Diagnostic {
            severity,
            message: message.into(),
            file: file.to_string(),
            start: Position { line: 1, column: 1 },
            end: Position { line: 1, column: 1 },
            line_text: String::new(),
            label: String::new(),
            notes: Vec::new(),
        }
    }

    /// `file:line:col`
    pub fn location(&self) -> String {
        format!("{}:{}:{}", self.file, self.start.line, self.start.column)
    }

    /// The codespan-style rendering: header, location, snippet, notes.
    pub fn render(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "{}: {}", self.severity.as_str(), self.message);
        let gutter = self.start.line.to_string().len();
        let pad = " ".repeat(gutter);
        let _ = writeln!(s, "{pad}--> {}", self.location());
        if !self.line_text.is_empty() {
            let _ = writeln!(s, "{pad} |");
            let _ = writeln!(s, "{} | {}", self.start.line, self.line_text);
            let width = if self.end.line == self.start.line && self.end.column > self.start.column {
                self.end.column - self.start.column
            } else {
                1
            };
            let indent: String = self
                .line_text
                .chars()
                .take(self.start.column.saturating_sub(1))
                .map(|c| if c == '\t' { '\t' } else { ' ' })
                .collect();
            let _ = writeln!(s, "{pad} | {indent}{} {}", "^".repeat(width), self.label);
        }
        for note in &self.notes {
            let _ = writeln!(s, "{pad} = note: {note}");
        }
        s
    }
}

/// Renders every diagnostic, errors and warnings alike.
pub fn render_all(diagnostics: &[Diagnostic]) -> String {
    diagnostics
        .iter()
        .map(Diagnostic::render)
        .collect::<Vec<_>>()
        .join("\n")
}

/// Diagnostics as an error: what composing or validating a shader gives back. Kept as
/// data (the window lists them, `check --format json` prints them); `Display` renders
/// them all.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Diagnostics(pub Vec<Diagnostic>);

impl std::fmt::Display for Diagnostics {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(render_all(&self.0).trim_end())
    }
}

impl std::error::Error for Diagnostics {}

impl From<Vec<Diagnostic>> for Diagnostics {
    fn from(v: Vec<Diagnostic>) -> Self {
        Diagnostics(v)
    }
}

impl From<Diagnostic> for Diagnostics {
    fn from(d: Diagnostic) -> Self {
        Diagnostics(vec![d])
    }
}

impl Diagnostic {
    /// The form `check --format json` prints.
    pub fn json(&self) -> serde_json::Value {
        serde_json::json!({
            "file": self.file,
            "line": self.start.line,
            "column": self.start.column,
            "end": { "line": self.end.line, "column": self.end.column },
            "severity": self.severity.as_str(),
            "message": self.message,
            "label": self.label,
            "notes": self.notes,
        })
    }
}
