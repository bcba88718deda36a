//! The limits a shader is held to before naga or a driver would suffer from it: statement
//! sizes and nesting (naga's parser recurses), the `// @param` bytes (one uniform
//! binding), the size a module comes to with its calls inlined (drivers inline every
//! call), the prelude's constructors' field counts, and loops past the software
//! driver's iteration limit (a warning). Each is an error at the user's line.

use super::compose::{error_at, Composition, MAX_NESTING, MAX_OPERATORS, MAX_SCOPE_OPERATORS, MAX_STATEMENT_TOKENS};
use super::diagnostics::{Diagnostic, Severity};
use super::gather::Gathered;
use super::lex::{self, Kind, Token};
use super::params::ParamLayout;

/// Checks a file's statements: operator chains, size and bracket nesting.
pub(super) fn check_sizes(name: &str, text: &str, toks: &[Token], errors: &mut Vec<Diagnostic>) {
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

/// The prelude's structs a shader builds itself, with their fields: a call with another
/// number of values gets this plain message (naga's is about abstract numbers).
const PRELUDE_CONSTRUCTORS: &[(&str, &str, usize)] = &[
    ("Material", "ka, kd, ks (vec4<f32>) and shininess (f32)", 4),
    ("Light", "position and intensity (vec4<f32>)", 2),
];

pub(super) fn check_prelude_constructors(name: &str, text: &str, t: &[Token], errors: &mut Vec<Diagnostic>) {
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
pub(super) fn params_overflow(g: &Gathered, params: &ParamLayout) -> Option<Diagnostic> {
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
pub(super) fn long_loops(name: &str, text: &str) -> Vec<Diagnostic> {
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
pub const MAX_INLINED_EXPRESSIONS: u64 = 2_500_000;

/// The functions a block calls, with their repeats.
fn calls_in(block: &naga::Block, out: &mut Vec<naga::Handle<naga::Function>>) {
    super::ir::each_statement(block, &mut |s| {
        if let naga::Statement::Call { function, .. } = s {
            out.push(*function);
        }
    });
}

/// Refuses a module whose functions, each with its calls inlined, come to more than
/// [`MAX_INLINED_EXPRESSIONS`], at the function that grows the most.
pub(super) fn check_inlined_size(full: &Composition, module: &naga::Module) -> Option<Diagnostic> {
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
