//! naga's errors as diagnostics in the user's files: the primary location is the user's
//! (never the prelude's or ours, unless our code really is at fault), the common
//! mistakes get plain messages of their own, every type is spelled as WGSL spells it, and
//! an unknown name gets a "did you mean". Also the entry contract (the hooks'
//! signatures), checked before naga would report it from inside our code.

use super::compose::{Composition, INTERNAL_NAME, PRELUDE_NAME};
use super::diagnostics::{Diagnostic, Label, Severity};
use super::lex;
use super::source::UserShader;
use super::spelling::{did_you_mean, operator, readable};
use naga::valid::{CallError, ExpressionError, FunctionError, ValidationError};
use std::ops::Range;

type Labels = Vec<(Option<Range<usize>>, String)>;

/// Turns located labels into one diagnostic. The primary location is the first label
/// in the user's files, so that our own code is never blamed for the user's mistake.
fn located(
    c: &Composition,
    module: Option<&naga::Module>,
    message: &str,
    labels: Labels,
    notes: Vec<String>,
) -> Diagnostic {
    let primary = labels
        .iter()
        .position(|(r, _)| r.as_ref().is_some_and(|r| c.in_user_file(r.start)))
        .unwrap_or(0);
    let mut message = readable(message, module);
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
            let bare = name.trim_matches('`');
            message = if super::compose::HOOKS.contains(&bare) {
                format!(
                    "{name} is the name of a function rastertoy calls (a hook: {}); define it as that \
                     function, or choose another name",
                    super::compose::hook_signature(bare)
                )
            } else if ours == PRELUDE_NAME {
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
    d.label = readable(&label, module);
    for (k, (r, l)) in labels.iter().enumerate() {
        let l = readable(l, module);
        // naga's labels that only name the function or say "here" add nothing
        if k == primary || l.is_empty() || l == "here" || l == "in this function" {
            continue;
        }
        let other = c.diagnostic(Severity::Error, &l, r.clone());
        if other.file == d.file || !is_ours(&other.file) {
            d.secondary.push(Label::of(&other, &l));
        }
    }
    d.notes.extend(notes.iter().map(|n| readable(n, module)));
    if !unlocated && is_ours(&d.file) {
        d.notes.push(
            "this location is in rastertoy's own code, which your file cannot have caused alone: please report it"
                .into(),
        );
    }
    d
}

fn is_ours(file: &str) -> bool {
    file == PRELUDE_NAME || file == INTERNAL_NAME
}

fn is_user_file(file: &str) -> bool {
    !is_ours(file)
}

/// Every name a user could mean: the identifiers in their files and in the prelude,
/// and WGSL's predeclared names.
fn names_in_scope(c: &Composition) -> Vec<String> {
    let mut names: Vec<String> = super::predeclared::PREDECLARED.iter().map(|s| s.to_string()).collect();
    for f in c.files.iter().filter(|f| f.name != INTERNAL_NAME) {
        let (toks, _) = lex::tokens(&f.text);
        names.extend(
            toks.iter()
                .filter(|t| t.kind == lex::Kind::Ident)
                .map(|t| t.text(&f.text).to_string()),
        );
    }
    names.sort();
    names.dedup();
    names
}

/// The fields of the prelude's `Globals` (what `globals.` reaches).
fn globals_members() -> &'static [String] {
    static MEMBERS: std::sync::OnceLock<Vec<String>> = std::sync::OnceLock::new();
    MEMBERS.get_or_init(|| struct_members(Some("Globals")))
}

/// The fields of every struct of the prelude.
fn prelude_members() -> &'static [String] {
    static MEMBERS: std::sync::OnceLock<Vec<String>> = std::sync::OnceLock::new();
    MEMBERS.get_or_init(|| struct_members(None))
}

/// The field names of the prelude's struct `only`, or of all its structs.
fn struct_members(only: Option<&str>) -> Vec<String> {
    let Ok(m) = naga::front::wgsl::parse_str(super::compose::PRELUDE) else {
        return Vec::new();
    };
    let mut names: Vec<String> = m
        .types
        .iter()
        .filter(|(_, t)| only.is_none() || t.name.as_deref() == only)
        .flat_map(|(_, t)| match &t.inner {
            naga::TypeInner::Struct { members, .. } => members.iter().filter_map(|m| m.name.clone()).collect(),
            _ => Vec::new(),
        })
        .collect();
    names.sort();
    names.dedup();
    names
}

pub(super) fn parse_errors(c: &Composition, e: &naga::front::wgsl::ParseError) -> Vec<Diagnostic> {
    let labels: Labels = e.labels().map(|(s, l)| (s.to_range(), l.to_string())).collect();
    let notes: Vec<String> = e.notes().map(str::to_string).collect();
    let at_end = labels
        .first()
        .and_then(|(r, _)| r.as_ref())
        .is_some_and(|r| r.start >= c.source.trim_end().len());
    let message = e.message().replace("found \"\"", "found the end of the file");
    let mut notes = notes;
    // `normalize` accepts …: the f32 forms only (a learner has no f16, f64 or abstract values to pass)
    if notes.iter().any(|n| n.starts_with("allowed type: ")) {
        let allowed: Vec<String> = notes
            .iter()
            .filter_map(|n| n.strip_prefix("allowed type: "))
            .filter(|t| !t.contains("f16") && !t.contains("f64") && !t.contains("Abstract"))
            .map(|t| format!("`{t}`"))
            .collect();
        notes.retain(|n| {
            !n.starts_with("allowed type: ") && !n.ends_with("accepts the following types for argument #1:")
        });
        notes.retain(|n| !n.contains("accepts the following types"));
        if !allowed.is_empty() {
            notes.push(format!("it takes {}", allowed.join(", ")));
        }
    }
    let mut d = located(c, None, &message, labels, notes);
    if let Some(f) = c.files.iter().find(|f| f.name == d.file && is_user_file(&f.name)) {
        let at = d.range().start;
        d = super::syntax::refine(d, &f.text, at, at_end);
    } else if at_end {
        let root = c.root_user_file().to_string();
        if let Some(f) = c.files.iter().find(|f| f.name == root) {
            let end = f.text.len();
            d = super::syntax::refine(
                Diagnostic::at(Severity::Error, d.message.clone(), &f.name, &f.text, end..end),
                &f.text,
                end,
                true,
            );
        }
    }
    // "wrong number of arguments: expected 3, found 2": name the function, which is under the caret
    if let Some(counts) = d.message.strip_prefix("wrong number of arguments: ") {
        let name: String = d
            .line_text
            .chars()
            .skip(d.start.column.saturating_sub(1))
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        let num = |w: &str| {
            counts
                .split(w)
                .nth(1)
                .and_then(|r| r.split(|c: char| !c.is_ascii_digit()).nth(1))
                .map(str::to_string)
        };
        if let (false, Some(want), Some(got)) = (name.is_empty(), num("expected"), num("found")) {
            d.message = format!("`{name}` takes {want} arguments here, but {got} are given");
        }
    }
    let unknown = [
        "no definition in scope for identifier: `",
        "invalid field accessor `",
        "unknown type: `",
    ];
    if let Some(name) = unknown.iter().find_map(|p| {
        let i = d.message.find(p)?;
        let rest = &d.message[i + p.len()..];
        rest.find('`').map(|j| rest[..j].to_string())
    }) {
        // a field is one of a struct's fields (`globals.` reaches the Globals'), never a
        // type or a function
        let names = if d.message.contains("invalid field accessor") {
            let before: String = d.line_text.chars().take(d.start.column.saturating_sub(1)).collect();
            if before.trim_end().ends_with("globals.") {
                globals_members().to_vec()
            } else {
                prelude_members().to_vec()
            }
        } else {
            names_in_scope(c)
        };
        let globals = globals_members();
        match did_you_mean(&name, names.iter().map(String::as_str)) {
            // a uniform's field used as a name: `material` is `globals.material`
            Some(s) if d.message.starts_with("no definition") && globals.iter().any(|g| g == s) => {
                d.notes.push(format!("did you mean `globals.{s}`?"))
            }
            Some("lights") => d.notes.push(
                "did you mean `lights`? It is an array: `globals.lights[0]`, … (`globals.light_count` of them)".into(),
            ),
            Some(s) => d.notes.push(format!("did you mean `{s}`?")),
            None => {}
        }
    }
    vec![d]
}

/// The type of expression `expr` of function `f`, in WGSL spelling.
pub(super) fn expression_type(
    module: &naga::Module,
    f: &naga::Function,
    expr: naga::Handle<naga::Expression>,
) -> Option<String> {
    let ctx = naga::proc::ResolveContext::with_locals(module, &f.local_variables, &f.arguments);
    let mut typifier = naga::front::Typifier::new();
    typifier.grow(expr, &f.expressions, &ctx).ok()?;
    Some(inner_to_string(module, typifier.get(expr, &module.types)))
}

fn plural(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

/// `name(a: f32, b: f32)`, the signature of function `h`.
fn signature(module: &naga::Module, h: naga::Handle<naga::Function>) -> String {
    let f = &module.functions[h];
    let args: Vec<String> = f
        .arguments
        .iter()
        .map(|a| format!("{}: {}", a.name.as_deref().unwrap_or("_"), ty_to_string(module, a.ty)))
        .collect();
    format!(
        "{}({})",
        readable(f.name.as_deref().unwrap_or("?"), None),
        args.join(", ")
    )
}

/// A plain message for the validation errors learners make most, at the place they
/// would point to: (message, range in the composed source, label).
fn plain(module: &naga::Module, e: &ValidationError) -> Option<(String, Option<Range<usize>>, String)> {
    let ValidationError::Function { handle, name, source } = e else {
        return None;
    };
    let f = &module.functions[*handle];
    let fname = readable(name, None);
    let span = |x: naga::Handle<naga::Expression>| f.expressions.get_span(x).to_range();
    match source {
        FunctionError::InvalidReturnType {
            expression,
            expected_ty,
        } => {
            let expected = expected_ty.map_or("nothing".into(), |t| format!("`{}`", ty_to_string(module, t)));
            Some(match expression {
                Some(x) => {
                    let actual = expression_type(module, f, *x).unwrap_or_else(|| "another type".into());
                    (
                        format!("`{fname}` is declared to return {expected}, but this `return` gives `{actual}`"),
                        span(*x),
                        format!("this is a `{actual}`"),
                    )
                }
                None => {
                    let end = module
                        .functions
                        .get_span(*handle)
                        .to_range()
                        .map(|r| r.end.saturating_sub(1)..r.end);
                    (
                        format!("`{fname}` is declared to return {expected}, but it can end without returning a value"),
                        end,
                        "add `return …;` before this `}`".into(),
                    )
                }
            })
        }
        FunctionError::InvalidCall { function, error } => {
            let callee = readable(module.functions[*function].name.as_deref().unwrap_or("?"), None);
            match error {
                CallError::ArgumentCount { required, seen } => Some((
                    format!(
                        "`{callee}` takes {}, but {} given: `fn {}`",
                        plural(*required, "argument", "arguments"),
                        if *seen == 1 {
                            "1 is".to_string()
                        } else {
                            format!("{seen} are")
                        },
                        signature(module, *function)
                    ),
                    None,
                    "in this call".into(),
                )),
                CallError::ArgumentType {
                    index,
                    required,
                    seen_expression,
                } => {
                    let actual = expression_type(module, f, *seen_expression).unwrap_or_else(|| "another type".into());
                    Some((
                        format!(
                            "argument {} of `{callee}` must be a `{}`, but this is a `{actual}`: `fn {}`",
                            index + 1,
                            ty_to_string(module, *required),
                            signature(module, *function)
                        ),
                        span(*seen_expression),
                        format!("a `{actual}`"),
                    ))
                }
                _ => None,
            }
        }
        FunctionError::Expression {
            handle,
            source:
                ExpressionError::InvalidBinaryOperandTypes {
                    op, lhs_expr, rhs_expr, ..
                },
        } => {
            let (l, r) = (
                expression_type(module, f, *lhs_expr)?,
                expression_type(module, f, *rhs_expr)?,
            );
            let op = operator(&format!("{op:?}")).to_string();
            let range = span(*handle);
            Some((
                format!("`{l} {op} {r}` is not defined for these types"),
                range,
                format!("`{l}` {op} `{r}`"),
            ))
        }
        FunctionError::InvalidIfType(x) => {
            let t = expression_type(module, f, *x).unwrap_or_else(|| "another type".into());
            Some((
                format!("an `if` condition must be a `bool`, but this is a `{t}`"),
                span(*x),
                "compare it: `x > 0.0`".into(),
            ))
        }
        FunctionError::InvalidStorePointer(x) => Some((
            "this cannot be assigned to: it is read-only (a `let`, a uniform such as `globals`, or an argument)".into(),
            span(*x),
            "read-only".into(),
        )),
        FunctionError::Expression {
            handle,
            source: ExpressionError::Compose(naga::valid::ComposeError::ComponentCount { given, expected }),
        } => Some((
            format!("this constructor needs {expected} values (one per field of its type), but {given} were given"),
            span(*handle),
            format!("{given} values"),
        )),
        _ => None,
    }
}

pub(super) fn validation_errors(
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
    // "Function [18] 'fragment' is invalid: …" reads as "in function `fragment`: …"
    if let Some(rest) = message.split_once(" is invalid: ") {
        if rest.0.starts_with("Function [") {
            message = format!("in {}: {}", readable(rest.0, Some(module)).to_lowercase(), rest.1);
        }
    }
    // naga lists spans outermost first (function, then expression): the innermost
    // one in the user's files is where the mistake is
    let mut labels: Labels = e.spans().map(|(s, l)| (s.to_range(), l.clone())).collect();
    labels.reverse();
    if let Some((plain, range, label)) = plain(module, e.as_inner()) {
        message = plain;
        match range {
            Some(r) => labels.insert(0, (Some(r), label)),
            None => {
                if let Some(first) = labels.first_mut() {
                    first.1 = label;
                }
            }
        }
    }
    vec![located(c, Some(module), &message, labels, Vec::new())]
}

pub(super) fn function_named<'m>(
    module: &'m naga::Module,
    name: &str,
) -> Option<(naga::Handle<naga::Function>, &'m naga::Function)> {
    module.functions.iter().find(|(_, f)| f.name.as_deref() == Some(name))
}

/// A readable WGSL spelling of a type (`vec4<f32>`, `Fragment`), never `[35]`.
pub fn ty_to_string(module: &naga::Module, ty: naga::Handle<naga::Type>) -> String {
    let t = &module.types[ty];
    match &t.name {
        Some(n) => readable(n, None),
        None => inner_to_string(module, &t.inner),
    }
}

fn inner_to_string(module: &naga::Module, inner: &naga::TypeInner) -> String {
    use naga::TypeInner as T;
    match inner {
        T::Scalar(s) => scalar_name(*s),
        T::Vector { size, scalar } => format!("vec{}<{}>", *size as u8, scalar_name(*scalar)),
        T::Matrix { columns, rows, scalar } => {
            format!("mat{}x{}<{}>", *columns as u8, *rows as u8, scalar_name(*scalar))
        }
        T::Atomic(s) => format!("atomic<{}>", scalar_name(*s)),
        T::Pointer { base, space } => format!("ptr<{}, {}>", space_name(*space), ty_to_string(module, *base)),
        T::ValuePointer {
            size, scalar, space, ..
        } => {
            let s = scalar_name(*scalar);
            let inner = size.map_or(s.clone(), |n| format!("vec{}<{s}>", n as u8));
            format!("ptr<{}, {inner}>", space_name(*space))
        }
        T::Array { base, size, .. } => match size {
            naga::ArraySize::Constant(n) => format!("array<{}, {n}>", ty_to_string(module, *base)),
            _ => format!("array<{}>", ty_to_string(module, *base)),
        },
        other => readable(&format!("{other:?}"), Some(module))
            .trim_matches('`')
            .to_string(),
    }
}

fn space_name(space: naga::AddressSpace) -> String {
    match space {
        naga::AddressSpace::Storage { .. } => "storage".into(),
        other => format!("{other:?}").to_lowercase(),
    }
}

fn scalar_name(s: naga::Scalar) -> String {
    let k = match s.kind {
        naga::ScalarKind::Float => "f",
        naga::ScalarKind::Sint => "i",
        naga::ScalarKind::Uint => "u",
        naga::ScalarKind::Bool => return "bool".into(),
        naga::ScalarKind::AbstractFloat => return "abstract float".into(),
        naga::ScalarKind::AbstractInt => return "abstract int".into(),
    };
    format!("{k}{}", s.width * 8)
}

/// The name in a function's span (`fn name(…`), for a caret under the name.
pub(super) fn name_range(c: &Composition, span: Option<Range<usize>>) -> Option<Range<usize>> {
    let r = span?;
    let text = c.source.get(r.clone())?;
    let after_fn = text.strip_prefix("fn")?;
    let skip = after_fn.len() - after_fn.trim_start().len();
    let len = after_fn
        .trim_start()
        .chars()
        .take_while(|c| c.is_alphanumeric() || *c == '_')
        .map(char::len_utf8)
        .sum::<usize>();
    let start = r.start + 2 + skip;
    Some(start..start + len)
}

/// Checks the user's entry contract up front, with plain messages.
pub(super) fn check_contract(c: &Composition, module: &naga::Module, user: &UserShader) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    let user_range = |h: naga::Handle<naga::Function>| module.functions.get_span(h).to_range();
    let expect = |name: &str, args: &[&str], ret: &str, out: &mut Vec<Diagnostic>| {
        let Some((h, f)) = function_named(module, name) else {
            return;
        };
        let got_args: Vec<String> = f.arguments.iter().map(|a| ty_to_string(module, a.ty)).collect();
        let got_ret = f
            .result
            .as_ref()
            .map(|r| ty_to_string(module, r.ty))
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
                name_range(c, user_range(h)),
            );
            d.label = "wrong signature".into();
            out.push(d);
        }
    };
    if function_named(module, "fragment").is_none() {
        // a misspelt `fragment` is where the user looks; else the end of the file
        let close = module
            .functions
            .iter()
            .filter_map(|(h, f)| Some((h, readable(f.name.as_deref()?, None))))
            .filter(|(h, _)| c.in_user_file(user_range(*h).map_or(usize::MAX, |r| r.start)))
            .find(|(_, n)| did_you_mean("fragment", [n.as_str()]).is_some());
        let message = "no `fragment` function: a shader file must define `fn fragment(in: Fragment) -> vec4<f32>`";
        let mut d = match close {
            Some((h, n)) => {
                let mut d = c.diagnostic(Severity::Error, message, name_range(c, user_range(h)));
                d.label = format!("did you mean `fragment`, not `{n}`?");
                d
            }
            None => {
                let end = lex::tokens(&user.text)
                    .0
                    .last()
                    .map_or(user.text.len(), |t| t.range.end);
                let end = if user.text[end..].contains('\n') {
                    user.text.len()
                } else {
                    end
                };
                Diagnostic::at(Severity::Error, message, &user.name, &user.text, end..end)
            }
        };
        d.notes
            .push("see docs/shader-api.md, or start from playground/default.wgsl".into());
        out.push(d);
    }
    expect("fragment", &["Fragment"], "vec4<f32>", &mut out);
    expect("vertex", &["VertexInput"], "VertexOutput", &mut out);
    expect("background", &["vec2<f32>"], "vec4<f32>", &mut out);
    for pass in super::passes::PASS_FUNCTIONS {
        expect(pass, &["Pass"], "vec4<f32>", &mut out);
    }
    out
}
