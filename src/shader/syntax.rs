//! Where a syntax error really is. naga reports a parse error at the token where it
//! gave up, which is often not where the mistake is: after a line that ends with `.` or
//! `+`, at the `}` after a missing `;`, at the next `fn` after a block left open, or
//! at the name after a GLSL type. These rules move the caret (and the words) to the
//! place a person would point to, from the tokens of the user's file.

use super::diagnostics::{Diagnostic, Severity};
use super::lex::{self, Kind, Token};

/// Keywords that only start declarations at module scope.
const MODULE_KEYWORDS: [&str; 4] = ["fn", "struct", "alias", "override"];

/// Words from other shading languages, and what WGSL says instead.
const FOREIGN: [(&str, &str); 16] = [
    ("#", "rastertoy reads `#include \"file.wgsl\"`; other preprocessor lines are not WGSL (for `#define PI 3.14`, write `const PI = 3.14;`)"),
    ("in", "a `for` loop in WGSL reads `for (var i = 0; i < n; i++) { … }`"),
    ("float", "WGSL's float is `f32`: `let x: f32 = …;` or `var x: f32 = …;`"),
    ("int", "WGSL's integer is `i32`: `var i: i32 = 0;`"),
    ("uint", "WGSL's unsigned integer is `u32`"),
    ("double", "WGSL has no double: use `f32`"),
    ("vec2", "declare vectors with `let v: vec2<f32> = …;` (or `var`)"),
    ("vec3", "declare vectors with `let v: vec3<f32> = …;` (or `var`)"),
    ("vec4", "declare vectors with `let v: vec4<f32> = …;` (or `var`)"),
    ("mat4", "declare matrices with `let m: mat4x4<f32> = …;`"),
    ("elif", "WGSL writes `else if`"),
    ("elseif", "WGSL writes `else if`"),
    ("function", "WGSL declares functions with `fn name(a: f32) -> f32 { … }`"),
    ("uniform", "a shader file declares its uniforms with `// @param name: f32 = 1.0` (see docs/shader-api.md)"),
    ("void", "a WGSL function that returns nothing has no `->` at all: `fn name() { … }`"),
    ("bool", "declare it with `let b: bool = …;`"),
];

/// A token that cannot end an expression: whatever follows belongs to it.
fn dangling(t: &Token) -> bool {
    matches!(
        t.kind,
        Kind::Punct('.')
            | Kind::Punct('+')
            | Kind::Punct('-')
            | Kind::Punct('*')
            | Kind::Punct('/')
            | Kind::Punct('%')
            | Kind::Punct('&')
            | Kind::Punct('|')
            | Kind::Punct('^')
            | Kind::Punct('=')
            | Kind::Punct(',')
            | Kind::Punct('(')
            | Kind::Punct('<')
            | Kind::Punct('!')
    )
}

fn token_at(toks: &[Token], offset: usize) -> Option<usize> {
    toks.iter().position(|t| t.range.start >= offset)
}

fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count()
}

/// The braces still open at `offset`: their ranges, outermost first.
fn open_braces(toks: &[Token], offset: usize) -> Vec<std::ops::Range<usize>> {
    let mut open = Vec::new();
    for t in toks.iter().take_while(|t| t.range.start < offset) {
        if t.punct('{') {
            open.push(t.range.clone());
        } else if t.punct('}') {
            open.pop();
        }
    }
    open
}

fn moved(d: &Diagnostic, text: &str, range: std::ops::Range<usize>, message: String, label: &str) -> Diagnostic {
    let mut e = Diagnostic::at(Severity::Error, message, &d.file, text, range);
    e.label = label.into();
    e.notes = d.notes.clone();
    e
}

/// `d` (a parse error at `offset` of `text`, naga's words in `d.message`), moved to
/// the mistake when a rule knows better; `at_end` when naga met the end of the module.
pub(super) fn refine(d: Diagnostic, text: &str, offset: usize, at_end: bool) -> Diagnostic {
    let (toks, _) = lex::tokens(text);
    let naga = d.message.clone();
    let with_naga = |mut e: Diagnostic| {
        if !e.notes.contains(&naga) {
            e.notes.insert(0, naga.clone());
        }
        e
    };
    // the end of the file inside a block: the innermost block left open
    let open = open_braces(&toks, if at_end { text.len() } else { offset });
    if at_end {
        if let Some(brace) = open.last() {
            return with_naga(moved(
                &d,
                text,
                brace.clone(),
                "the file ends before this `{` is closed".into(),
                "never closed: is a `}` missing?",
            ));
        }
        let end = toks.last().map_or(0, |t| t.range.end);
        let mut e = moved(&d, text, end..end, naga.clone(), "the file ends here");
        e.notes = d.notes.clone();
        return e;
    }
    let Some(k) = token_at(&toks, offset) else { return d };
    let here = &toks[k];
    let prev = k.checked_sub(1).map(|p| &toks[p]);
    // a declaration keyword inside a block: the block before it was left open
    let keyword = |t: &Token| t.kind == Kind::Ident && MODULE_KEYWORDS.contains(&t.text(text));
    if let Some(brace) = open.last() {
        if keyword(here) || prev.is_some_and(keyword) {
            return with_naga(moved(
                &d,
                text,
                brace.clone(),
                "this `{` is not closed before the next declaration".into(),
                "never closed: is a `}` missing?",
            ));
        }
    }
    // another language's word where a declaration should start
    if naga.starts_with("expected global item") {
        if let Some((_, hint)) = FOREIGN.iter().find(|(w, _)| *w == here.text(text)) {
            let mut e = with_naga(moved(
                &d,
                text,
                here.range.clone(),
                format!("`{}` cannot start a declaration in WGSL", here.text(text)),
                "not WGSL",
            ));
            e.notes.push(hint.to_string());
            return e;
        }
    }
    // the token before starts the statement and is another language's word
    if naga.starts_with("expected assignment or increment/decrement") {
        if let Some(p) = prev.filter(|p| p.kind == Kind::Ident) {
            let word = p.text(text);
            let starts = k
                .checked_sub(2)
                .is_none_or(|q| toks[q].punct(';') || toks[q].punct('{') || toks[q].punct('}') || toks[q].punct('('));
            if starts {
                let hint = FOREIGN.iter().find(|(w, _)| *w == word).map(|(_, h)| h.to_string());
                let mut e = with_naga(moved(
                    &d,
                    text,
                    p.range.clone(),
                    format!("a statement cannot start with `{word} {}`", here.text(text)),
                    "not a WGSL statement",
                ));
                if let Some(h) = hint {
                    e.notes.push(h);
                }
                return e;
            }
        }
    }
    // the line before the error's ends unfinished
    let line = line_of(text, here.range.start);
    let first = (0..=k)
        .rev()
        .take_while(|&j| line_of(text, toks[j].range.start) == line)
        .last()
        .unwrap_or(k);
    let before_line = first.checked_sub(1).map(|p| &toks[p]);
    if let Some(p) = before_line.filter(|p| first < k && p.kind != Kind::Ident && p.kind != Kind::Number) {
        if dangling(p) {
            let what = p.text(text);
            return with_naga(moved(
                &d,
                text,
                p.range.clone(),
                format!("this line ends with `{what}`: something is missing after it"),
                "unfinished",
            ));
        }
    }
    // the error starts a line, and the line before ends unfinished
    if let Some(p) = prev.filter(|p| line_of(text, p.range.end) < line_of(text, here.range.start)) {
        if dangling(p) {
            let what = p.text(text);
            return with_naga(moved(
                &d,
                text,
                p.range.clone(),
                format!("this line ends with `{what}`: something is missing after it"),
                "unfinished",
            ));
        }
        if naga.starts_with("expected `;`") {
            let end = p.range.end;
            return with_naga(moved(
                &d,
                text,
                end..end,
                "expected `;` at the end of this line".into(),
                "`;` here",
            ));
        }
    }
    d
}
