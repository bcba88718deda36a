//! naga's errors as diagnostics in the user's files, and the checks rastertoy makes
//! before naga: the entry contract, and what a compute shader cannot do.

use super::compose::{Composition, INTERNAL_NAME, PRELUDE_NAME};
use super::diagnostics::{Diagnostic, Severity};
use super::source::UserShader;

/// Turns located labels into one diagnostic. The primary location is the first label
/// in the user's files, so that our own code is never blamed for the user's mistake.
fn located(
    c: &Composition,
    message: &str,
    labels: Vec<(Option<std::ops::Range<usize>>, String)>,
    notes: Vec<String>,
) -> Diagnostic {
    let primary = labels
        .iter()
        .position(|(r, _)| r.as_ref().is_some_and(|r| c.in_user_file(r.start)))
        .unwrap_or(0);
    let mut message = message.to_string();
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
            message = if ours == PRELUDE_NAME {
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
    d.label = label;
    for (k, (r, l)) in labels.iter().enumerate() {
        if k != primary {
            let other = c.diagnostic(Severity::Error, l, r.clone());
            d.notes.push(format!("{}: {}", other.location(), l));
        }
    }
    d.notes.extend(notes);
    if !unlocated && (d.file == PRELUDE_NAME || d.file == INTERNAL_NAME) {
        d.notes.push(
            "this location is in rastertoy's own code, which your file cannot have caused alone: please report it"
                .into(),
        );
    }
    d
}

pub(super) fn parse_errors(c: &Composition, e: &naga::front::wgsl::ParseError) -> Vec<Diagnostic> {
    let labels = e.labels().map(|(s, l)| (s.to_range(), l.to_string())).collect();
    vec![located(c, e.message(), labels, e.notes().map(str::to_string).collect())]
}

/// Replaces naga's arena handles (`Type [3]`, `Function [2] 'f'`) with WGSL names.
fn readable(module: &naga::Module, text: &str) -> String {
    let mut text = text.to_string();
    // "Function [18] 'fragment' is invalid: " → "in function `fragment`: "
    while let Some(i) = text.find("Function [") {
        let Some(j) = text[i..].find("] '").map(|j| i + j) else {
            break;
        };
        let Some(k) = text[j + 3..].find('\'').map(|k| j + 3 + k) else {
            break;
        };
        let name = text[j + 3..k].to_string();
        let tail = text[k + 1..]
            .strip_prefix(" is invalid")
            .unwrap_or(&text[k + 1..])
            .to_string();
        text = format!("{}in function `{name}`{tail}", &text[..i]);
    }
    for pat in ["Expression [", "Statement ["] {
        while let Some(i) = text.find(pat) {
            let Some(j) = text[i..].find(']').map(|j| i + j) else {
                break;
            };
            let tail = text[j + 1..].strip_prefix(" is invalid: ").map(str::to_string);
            text = match tail {
                Some(t) => format!("{}{t}", &text[..i]),
                None => format!("{}an expression{}", &text[..i], &text[j + 1..]),
            };
        }
    }
    let mut out = String::new();
    let mut rest = text.as_str();
    while let Some(i) = rest.find('[') {
        let (head, tail) = rest.split_at(i);
        let close = tail.find(']');
        let index = close.and_then(|j| tail[1..j].parse::<usize>().ok());
        let is_type = head.trim_end().ends_with("type") || head.trim_end().ends_with("Type");
        match (index, close) {
            (Some(n), Some(j)) if is_type => {
                let name = module.types.iter().nth(n).map(|(h, _)| ty_to_string(module, h));
                out.push_str(head);
                match name {
                    Some(name) => out.push_str(&format!("`{name}`")),
                    None => out.push_str(&tail[..=j]),
                }
                rest = &tail[j + 1..];
            }
            _ => {
                out.push_str(head);
                out.push('[');
                rest = &tail[1..];
            }
        }
    }
    out.push_str(rest);
    out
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
    // naga lists spans outermost first (function, then expression): the innermost
    // one in the user's files is where the mistake is
    let mut labels: Vec<(Option<std::ops::Range<usize>>, String)> =
        e.spans().map(|(s, l)| (s.to_range(), readable(module, l))).collect();
    labels.reverse();
    for (_, l) in &mut labels {
        if l.starts_with("naga::") {
            *l = "here".into();
        }
    }
    vec![located(c, &readable(module, &message), labels, Vec::new())]
}

pub(super) fn function_named<'m>(
    module: &'m naga::Module,
    name: &str,
) -> Option<(naga::Handle<naga::Function>, &'m naga::Function)> {
    module.functions.iter().find(|(_, f)| f.name.as_deref() == Some(name))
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
        naga::TypeInner::Matrix { columns, rows, scalar } => {
            format!("mat{}x{}<{}>", *columns as u8, *rows as u8, scalar_name(*scalar))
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
pub(super) fn check_contract(c: &Composition, module: &naga::Module, user: &UserShader) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    let user_range = |h: naga::Handle<naga::Function>| module.functions.get_span(h).to_range();
    let expect = |name: &str, args: &[&str], ret: &str, out: &mut Vec<Diagnostic>| {
        let Some((h, f)) = function_named(module, name) else {
            return;
        };
        let got_args: Vec<String> = f.arguments.iter().map(|a| type_name(module, a.ty)).collect();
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
                    args.iter()
                        .enumerate()
                        .map(|(i, a)| format!("in{}: {a}", if i == 0 { String::new() } else { i.to_string() }))
                        .collect::<Vec<_>>()
                        .join(", "),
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

/// Things a fragment shader may do but a compute shader may not, caught with a plain
/// message at the call (naga would only say the entry point is invalid).
pub(super) fn compute_only_checks(c: &Composition) -> Vec<Diagnostic> {
    const IMPLICIT: [&str; 7] = [
        "textureSample(",
        "textureSampleBias(",
        "textureSampleCompare(",
        "dpdx",
        "dpdy",
        "fwidth",
        "discard",
    ];
    let mut out = Vec::new();
    for f in c
        .files
        .iter()
        .filter(|f| f.name != PRELUDE_NAME && f.name != INTERNAL_NAME)
    {
        let mut offset = 0;
        for line in f.text.split_inclusive('\n') {
            let code = line.split("//").next().unwrap_or("");
            for pat in IMPLICIT {
                let Some(i) = code.find(pat) else { continue };
                let before_ok = code[..i]
                    .chars()
                    .last()
                    .is_none_or(|ch| !(ch.is_alphanumeric() || ch == '_'));
                let after = code[i + pat.len()..].chars().next();
                let after_ok = pat.ends_with('(') || after.is_none_or(|ch| !(ch.is_alphanumeric() || ch == '_'));
                if !(before_ok && after_ok) {
                    continue;
                }
                let name = pat.trim_end_matches('(');
                let hint = if name == "discard" {
                    "the resolve pass is a compute shader: return the background colour, or an alpha of 0, instead of `discard`"
                } else {
                    "the resolve pass is a compute shader, which has no implicit derivatives: use \
                     sample_trilinear(t, uv, in.duv_dx, in.duv_dy), textureSampleGrad or textureSampleLevel, \
                     and in.duv_dx / in.duv_dy for derivatives"
                };
                let mut d = Diagnostic::at(
                    Severity::Error,
                    format!("`{name}` is not available in rastertoy shaders"),
                    &f.name,
                    &f.text,
                    offset + i..offset + i + name.len(),
                );
                d.label = "needs a fragment shader".into();
                d.notes.push(hint.into());
                out.push(d);
            }
            offset += line.len();
        }
    }
    out
}
