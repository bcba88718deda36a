//! Diagnostics located in the user's own files: our data (the window lists them, `check
//! --format json` prints them), rendered as text by codespan-reporting.

use codespan_reporting::diagnostic as cs;
use codespan_reporting::files::SimpleFiles;
use codespan_reporting::term;
use std::ops::Range;
use std::sync::Arc;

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

/// A second place a diagnostic points to.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Label {
    pub file: String,
    pub start: Position,
    pub text: String,
    range: Range<usize>,
    source: Option<Arc<str>>,
}

impl Label {
    /// A label at `d`'s primary place, saying `text`.
    pub fn of(d: &Diagnostic, text: &str) -> Label {
        Label {
            file: d.file.clone(),
            start: d.start,
            text: text.to_string(),
            range: d.range.clone(),
            source: d.source.clone(),
        }
    }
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
    /// Other places that matter (a previous definition, say).
    pub secondary: Vec<Label>,
    pub notes: Vec<String>,
    /// byte range in the file, and the file's text, for rendering
    range: Range<usize>,
    source: Option<Arc<str>>,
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
        range: Range<usize>,
    ) -> Diagnostic {
        let (a, b) = (
            floor_char_boundary(text, range.start.min(text.len())),
            floor_char_boundary(text, range.end.max(range.start).min(text.len())),
        );
        let start = position(text, a);
        Diagnostic {
            severity,
            message: message.into(),
            file: file.to_string(),
            start,
            end: position(text, b),
            line_text: line_text(text, start.line),
            label: String::new(),
            secondary: Vec::new(),
            notes: Vec::new(),
            range: a..b,
            source: Some(Arc::from(text)),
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
            secondary: Vec::new(),
            notes: Vec::new(),
            range: 0..0,
            source: None,
        }
    }

    /// The byte range of the primary location in its file.
    pub fn range(&self) -> Range<usize> {
        self.range.clone()
    }

    /// `file:line:col`
    pub fn location(&self) -> String {
        format!("{}:{}:{}", self.file, self.start.line, self.start.column)
    }

    /// The text form, without colour (the window, logs, tests).
    pub fn render(&self) -> String {
        let mut out = Vec::new();
        let mut w = term::termcolor::NoColor::new(&mut out);
        self.emit(&mut w);
        String::from_utf8_lossy(&out).to_string()
    }

    /// Writes the text form to `w` (in colour where `w` has it).
    pub fn emit(&self, w: &mut dyn term::termcolor::WriteColor) {
        let config = term::Config {
            chars: term::Chars::ascii(),
            ..Default::default()
        };
        // each file once, its long lines cut to a window around the labels on them
        let mut files = SimpleFiles::new();
        let mut ids: Vec<(String, usize, Vec<(Range<usize>, Range<usize>)>)> = Vec::new();
        let mut all: Vec<(&str, &Option<Arc<str>>, Range<usize>)> =
            vec![(&self.file, &self.source, self.range.clone())];
        all.extend(
            self.secondary
                .iter()
                .map(|l| (l.file.as_str(), &l.source, l.range.clone())),
        );
        for (file, source, _) in &all {
            if let (Some(text), false) = (source, ids.iter().any(|(n, _, _)| n == file)) {
                let ranges: Vec<Range<usize>> = all
                    .iter()
                    .filter(|(f, _, _)| f == file)
                    .map(|(_, _, r)| r.clone())
                    .collect();
                let (view, map) = view(text, &ranges);
                ids.push((file.to_string(), files.add(file.to_string(), view), map));
            }
        }
        let id_of = |file: &str, r: &Range<usize>| {
            ids.iter().find(|(n, _, _)| n == file).map(|(_, id, map)| {
                let mapped = map
                    .iter()
                    .find(|(from, _)| from == r)
                    .map_or(r.clone(), |(_, to)| to.clone());
                (*id, mapped)
            })
        };
        let primary = id_of(&self.file, &self.range);
        let secondary: Vec<(Option<(usize, Range<usize>)>, &Label)> =
            self.secondary.iter().map(|l| (id_of(&l.file, &l.range), l)).collect();
        let mut d = match self.severity {
            Severity::Error => cs::Diagnostic::error(),
            Severity::Warning => cs::Diagnostic::warning(),
        }
        .with_message(&self.message);
        let mut notes = self.notes.clone();
        match primary {
            Some((id, range)) => {
                let mut labels = vec![cs::Label::primary(id, range).with_message(&self.label)];
                for (at, l) in &secondary {
                    match at {
                        Some((id, range)) => {
                            labels.push(cs::Label::secondary(*id, range.clone()).with_message(&l.text))
                        }
                        None => notes.push(format!("{}:{}:{}: {}", l.file, l.start.line, l.start.column, l.text)),
                    }
                }
                d = d.with_labels(labels);
            }
            // no text to show: the file's name leads the notes
            None => notes.insert(0, format!("in {}", self.file)),
        }
        let d = d.with_notes(notes);
        let styles = term::Styles::default();
        if term::emit_to_write_style(&mut term::StylesWriter::new(&mut *w, &styles), &config, &files, &d).is_err() {
            let _ = writeln!(w, "{}: {} ({})", self.severity.as_str(), self.message, self.location());
        }
    }

    /// The form `check --format json` prints.
    pub fn json(&self) -> serde_json::Value {
        let mut notes: Vec<String> = self
            .secondary
            .iter()
            .map(|l| format!("{}:{}:{}: {}", l.file, l.start.line, l.start.column, l.text))
            .collect();
        notes.extend(self.notes.iter().cloned());
        serde_json::json!({
            "file": self.file,
            "line": self.start.line,
            "column": self.start.column,
            "end": { "line": self.end.line, "column": self.end.column },
            "severity": self.severity.as_str(),
            "message": self.message,
            "label": self.label,
            "notes": notes,
        })
    }
}

use std::io::Write as _;

/// The longest source line a snippet shows whole.
const MAX_LINE: usize = 200;

/// `text` with each line longer than [`MAX_LINE`] cut to a window around the `ranges`
/// on it (so that a 2 MB line does not fill the terminal), and where each range now is.
fn view(text: &str, ranges: &[Range<usize>]) -> (String, Vec<(Range<usize>, Range<usize>)>) {
    let mut out = String::with_capacity(text.len().min(1 << 16));
    let mut map: Vec<(Range<usize>, Range<usize>)> = Vec::new();
    let mut at = 0;
    for line in text.split_inclusive('\n') {
        let (start, end) = (at, at + line.len());
        at = end;
        let inside: Vec<&Range<usize>> = ranges.iter().filter(|r| r.start >= start && r.start <= end).collect();
        if line.len() <= MAX_LINE {
            for r in inside {
                let shift = out.len() as isize - start as isize;
                map.push((
                    r.clone(),
                    (r.start as isize + shift) as usize..(r.end.min(end) as isize + shift) as usize,
                ));
            }
            out.push_str(line);
            continue;
        }
        let first = inside.iter().map(|r| r.start).min().unwrap_or(start);
        let mut from = floor(text, first.saturating_sub(60).max(start));
        let to = floor(text, (from + MAX_LINE).min(end));
        if from > start {
            out.push('…');
        } else {
            from = start;
        }
        let shift = out.len() as isize - from as isize;
        for r in inside {
            let s = (r.start as isize + shift) as usize;
            let e = (r.end.clamp(r.start, to) as isize + shift) as usize;
            map.push((r.clone(), s..e));
        }
        out.push_str(text[from..to].trim_end_matches('\n'));
        if to < end {
            out.push('…');
        }
        out.push('\n');
    }
    (out, map)
}

fn floor(text: &str, i: usize) -> usize {
    floor_char_boundary(text, i)
}

/// Renders every diagnostic, errors and warnings alike, without colour.
pub fn render_all(diagnostics: &[Diagnostic]) -> String {
    diagnostics
        .iter()
        .map(Diagnostic::render)
        .collect::<Vec<_>>()
        .join("\n")
}

/// Writes diagnostics to stderr: in colour on a terminal, plain when piped or when
/// `NO_COLOR` is set.
pub fn eprint_all(diagnostics: &[Diagnostic]) {
    use std::io::IsTerminal;
    let colour = std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none_or(|v| v.is_empty());
    let choice = if colour {
        term::termcolor::ColorChoice::Auto
    } else {
        term::termcolor::ColorChoice::Never
    };
    let mut w = term::termcolor::StandardStream::stderr(choice);
    for (k, d) in diagnostics.iter().enumerate() {
        if k > 0 {
            let _ = writeln!(w);
        }
        d.emit(&mut w);
    }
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
