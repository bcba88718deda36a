//! The instrumentation itself: a walk over each user function's statements that adds
//! a call of a recording helper after each named value (see the module above).

use super::{helper_key, Kind, Role, Site, MAX_SITES};
use crate::shader::compose::Composition;
use naga::{Expression, Handle, Literal, Span, Statement, TypeInner};
use std::collections::HashMap;

/// The instrumented module (validated) and its recording sites (slot k is `sites[k]`).
pub struct Instrumented {
    pub module: naga::Module,
    pub sites: Vec<Site>,
}

/// Where a module's spans point: the text they index, and the user's file, line and
/// column (1-based, in characters) of a span.
pub trait SourceMap {
    fn text(&self) -> &str;
    fn place(&self, span: Span) -> (String, usize, usize);
}

/// A composed module's spans, through its composition.
struct Composed<'a>(&'a Composition);

impl SourceMap for Composed<'_> {
    fn text(&self) -> &str {
        &self.0.source
    }

    fn place(&self, span: Span) -> (String, usize, usize) {
        match span.to_range().and_then(|r| self.0.locate(r.start)) {
            Some((file, offset)) => {
                let (line, column) = line_column(&file.text, offset);
                (file.name.clone(), line, column)
            }
            None => (self.0.root_user_file().to_string(), 0, 0),
        }
    }
}

/// The 1-based line and column (in characters) of byte `offset` of `text`.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let mut at = offset.min(text.len());
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

pub(super) fn validate(
    m: &naga::Module,
    caps: naga::valid::Capabilities,
    source: &str,
) -> Result<naga::valid::ModuleInfo, String> {
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), caps)
        .validate(m)
        .map_err(|e| format!("the instrumented module is invalid: {}", e.emit_to_string(source)))
}

/// Instruments the user's functions of `module` (composed as `c`, with the debug stage
/// code and its helpers) and validates the result. `glsl`: the sites a GLSL file's
/// translation recorded already (its calls of the stubs [`instrument_glsl`] added go to
/// the helpers now), whose slots come first.
pub fn instrument(
    module: &naga::Module,
    c: &Composition,
    caps: naga::valid::Capabilities,
    glsl: &[Site],
) -> Result<Instrumented, String> {
    let info = validate(module, caps, &c.source)?;
    let mut helpers = HashMap::new();
    for (h, f) in module.functions.iter() {
        if let Some(key) = f.name.as_deref().and_then(|n| n.strip_prefix("rt_debug_put_")) {
            helpers.insert(key.to_string(), h);
        }
    }
    let last_helper = helpers.values().max().copied().ok_or("the debug helpers are missing")?;
    let mut out = module.clone();
    super::glsl::retarget_glsl(&mut out, &helpers);
    let mut sites = glsl.to_vec();
    let map = Composed(c);
    for (h, f) in module.functions.iter() {
        let span = module.functions.get_span(h);
        let user = span.to_range().is_some_and(|r| c.in_user_file(r.start));
        if !user || f.name.as_deref().is_some_and(|n| n.starts_with("rt_")) {
            continue;
        }
        // a function may call only those before it (naga's validator relies on it)
        if h <= last_helper {
            return Err(format!(
                "the debug helpers were placed after {} in the module",
                f.name.as_deref().unwrap_or("a function")
            ));
        }
        let name = f.name.clone().unwrap_or_default();
        out.functions[h] = Writer::new(
            module,
            &map,
            &info[h],
            &helpers,
            &out.functions[h],
            name,
            span,
            &mut sites,
        )
        .run();
    }
    if sites.len() > MAX_SITES {
        return Err(format!(
            "the shader has {} values to record; the inspector records up to {MAX_SITES}",
            sites.len()
        ));
    }
    validate(&out, caps, &c.source)?;
    Ok(Instrumented { module: out, sites })
}

pub(super) struct Writer<'a> {
    module: &'a naga::Module,
    src: &'a dyn SourceMap,
    info: &'a naga::valid::FunctionInfo,
    helpers: &'a HashMap<String, Handle<naga::Function>>,
    function: naga::Function,
    name: String,
    fn_span: Span,
    sites: &'a mut Vec<Site>,
    /// the slot of `sites[0]`
    pub(super) first_slot: usize,
    /// constants not yet recorded, in the order of their expressions
    pending: Vec<(Handle<Expression>, Pending)>,
    /// what the values recorded now are
    role: Role,
}

/// A constant to record where the source has it.
enum Pending {
    /// a `let` of a constant value
    Let(String),
    /// a `var`'s constant initial value
    Init(Handle<naga::LocalVariable>),
}

/// The first expression a statement brings that the source has at the statement: an
/// Emit's first, else the latest of its operands (a pointer to a variable declared
/// earlier is older than the statement).
fn first_new_expression(stmt: &Statement) -> Option<Handle<Expression>> {
    match stmt {
        Statement::Emit(r) => r.clone().next(),
        Statement::Store { pointer, value } => Some(*pointer.max(value)),
        Statement::Call { arguments, result, .. } => arguments.iter().chain(result.iter()).max().copied(),
        Statement::Return { value } => *value,
        Statement::If { condition, .. } => Some(*condition),
        Statement::Switch { selector, .. } => Some(*selector),
        // a loop's or a block's first (a constant before it is recorded before it, once)
        Statement::Loop { body, .. } | Statement::Block(body) => body.iter().find_map(first_new_expression),
        _ => None,
    }
}

impl<'a> Writer<'a> {
    #[allow(clippy::too_many_arguments)]
    pub(super) fn new(
        module: &'a naga::Module,
        src: &'a dyn SourceMap,
        info: &'a naga::valid::FunctionInfo,
        helpers: &'a HashMap<String, Handle<naga::Function>>,
        function: &naga::Function,
        name: String,
        fn_span: Span,
        sites: &'a mut Vec<Site>,
    ) -> Writer<'a> {
        Writer {
            module,
            src,
            info,
            helpers,
            function: function.clone(),
            name,
            fn_span,
            sites,
            first_slot: 0,
            pending: Vec::new(),
            role: Role::Let,
        }
    }

    /// The function, instrumented.
    pub(super) fn run(mut self) -> naga::Function {
        self.instrument();
        self.function
    }

    fn instrument(&mut self) {
        let mut start = naga::Block::new();
        // the arguments, as the function begins
        for (i, arg) in self.function.arguments.clone().iter().enumerate() {
            let Some(name) = arg.name.clone() else { continue };
            let e = self
                .function
                .expressions
                .append(Expression::FunctionArgument(i as u32), self.fn_span);
            let at = self.find_after(self.fn_span, &name);
            self.role = Role::Argument;
            self.record(&mut start, e, arg.ty, &name, at, 0);
        }
        // the named values that no statement evaluates (constants) and the constant
        // initial values of variables: recorded where the source has them, which is
        // before the first statement that uses a later expression (naga appends
        // expressions in the order of the source)
        let emitted = emitted(&self.function.body);
        let mut pending: Vec<(Handle<Expression>, Pending)> = self
            .function
            .named_expressions
            .iter()
            .filter(|(h, _)| {
                // arguments are recorded above, call results after their call
                let e = &self.function.expressions[**h];
                !emitted.contains(h) && !matches!(e, Expression::CallResult(_) | Expression::FunctionArgument(_))
            })
            .map(|(h, n)| (*h, Pending::Let(n.clone())))
            .collect();
        for (lv, v) in self.function.local_variables.iter() {
            if let Some(init) = v.init {
                pending.push((init, Pending::Init(lv)));
            }
        }
        pending.sort_by_key(|(h, _)| *h);
        self.pending = pending;
        let body = std::mem::take(&mut self.function.body);
        let mut body = self.walk(body);
        start.append(&mut body);
        self.function.body = start;
    }

    /// Records the pending constants the source has before expression `before`.
    fn record_pending(&mut self, block: &mut naga::Block, before: Handle<Expression>) {
        while self.pending.first().is_some_and(|(h, _)| *h < before) {
            let (h, p) = self.pending.remove(0);
            match p {
                Pending::Let(name) => {
                    let span = self.let_span(h, &name);
                    self.role = Role::Let;
                    self.record_expr(block, h, &name, span);
                }
                Pending::Init(lv) => {
                    let var = &self.function.local_variables[lv];
                    let (name, ty) = (var.name.clone().unwrap_or_default(), var.ty);
                    let span = self.function.local_variables.get_span(lv);
                    let ptr = self.function.expressions.append(Expression::LocalVariable(lv), span);
                    let load = self.emit(block, Expression::Load { pointer: ptr }, span);
                    self.role = Role::Var;
                    self.record(block, load, ty, &name, span, 0);
                }
            }
        }
    }

    /// The block with a recording after each named value.
    fn walk(&mut self, block: naga::Block) -> naga::Block {
        let mut out = naga::Block::with_capacity(block.len());
        for (stmt, span) in block.span_into_iter() {
            if let Some(first) = first_new_expression(&stmt) {
                self.record_pending(&mut out, first);
            }
            match stmt {
                Statement::Emit(range) => {
                    out.push(Statement::Emit(range.clone()), span);
                    for h in range {
                        if let Some(name) = self.function.named_expressions.get(&h).cloned() {
                            let at = self.let_span(h, &name);
                            self.role = Role::Let;
                            self.record_expr(&mut out, h, &name, at);
                        }
                    }
                }
                Statement::Store { pointer, value } => {
                    out.push(Statement::Store { pointer, value }, span);
                    // (GLSL copies each argument into a variable of its name first:
                    // the argument is recorded already)
                    let copy = matches!(self.function.expressions[value], Expression::FunctionArgument(_));
                    if let Some((root, name, ty)) = self.stored_root(pointer).filter(|(_, n, _)| !n.is_empty() && !copy)
                    {
                        let load = self.emit(&mut out, Expression::Load { pointer: root }, span);
                        self.role = Role::Var;
                        self.record(&mut out, load, ty, &name, span, 0);
                    }
                }
                Statement::Call {
                    function,
                    arguments,
                    result,
                } => {
                    out.push(
                        Statement::Call {
                            function,
                            arguments,
                            result,
                        },
                        span,
                    );
                    if let Some(r) = result {
                        if let Some(name) = self.function.named_expressions.get(&r).cloned() {
                            let at = self.let_span(r, &name);
                            self.role = Role::Let;
                            self.record_expr(&mut out, r, &name, at);
                        }
                    }
                }
                Statement::Return { value: Some(v) } => {
                    self.role = Role::Return;
                    self.record_expr(&mut out, v, "return", span);
                    out.push(Statement::Return { value: Some(v) }, span);
                }
                Statement::Block(b) => out.push(Statement::Block(self.walk(b)), span),
                Statement::If {
                    condition,
                    accept,
                    reject,
                } => {
                    let (accept, reject) = (self.walk(accept), self.walk(reject));
                    out.push(
                        Statement::If {
                            condition,
                            accept,
                            reject,
                        },
                        span,
                    )
                }
                Statement::Switch { selector, cases } => {
                    let cases = cases
                        .into_iter()
                        .map(|c| naga::SwitchCase {
                            body: self.walk(c.body),
                            ..c
                        })
                        .collect();
                    out.push(Statement::Switch { selector, cases }, span)
                }
                Statement::Loop {
                    body,
                    continuing,
                    break_if,
                } => {
                    let (body, continuing) = (self.walk(body), self.walk(continuing));
                    out.push(
                        Statement::Loop {
                            body,
                            continuing,
                            break_if,
                        },
                        span,
                    )
                }
                other => out.push(other, span),
            }
        }
        out
    }

    /// The variable a store through `e` changes (`v`, `v.x`, `a[i].y`): a local one, or
    /// what a pointer argument points to (GLSL's `out` arguments, `fragColor`), as its
    /// pointer expression, its name and its type.
    fn stored_root(&self, mut e: Handle<Expression>) -> Option<(Handle<Expression>, String, Handle<naga::Type>)> {
        loop {
            match self.function.expressions[e] {
                Expression::LocalVariable(lv) => {
                    let var = &self.function.local_variables[lv];
                    return Some((e, var.name.clone().unwrap_or_default(), var.ty));
                }
                Expression::FunctionArgument(i) => {
                    let arg = self.function.arguments.get(i as usize)?;
                    return match self.module.types[arg.ty].inner {
                        TypeInner::Pointer { base, .. } => Some((e, arg.name.clone().unwrap_or_default(), base)),
                        _ => None,
                    };
                }
                Expression::Access { base, .. } | Expression::AccessIndex { base, .. } => e = base,
                _ => return None,
            }
        }
    }

    /// Appends `expr`, and the statement that evaluates it.
    fn emit(&mut self, block: &mut naga::Block, expr: Expression, span: Span) -> Handle<Expression> {
        let h = self.function.expressions.append(expr, span);
        block.push(Statement::Emit(naga::Range::new_from_bounds(h, h)), span);
        h
    }

    /// Records expression `h` of the original function (its type from the validator).
    fn record_expr(&mut self, block: &mut naga::Block, h: Handle<Expression>, name: &str, span: Span) {
        let ty = match &self.info[h].ty {
            naga::proc::TypeResolution::Handle(t) => Ok(*t),
            naga::proc::TypeResolution::Value(inner) => Err(inner.clone()),
        };
        match ty {
            Ok(t) => self.record(block, h, t, name, span, 0),
            Err(inner) => self.record_inner(block, h, &inner, name, span, 0),
        }
    }

    fn record(
        &mut self,
        block: &mut naga::Block,
        e: Handle<Expression>,
        ty: Handle<naga::Type>,
        name: &str,
        span: Span,
        depth: u32,
    ) {
        let inner = self.module.types[ty].inner.clone();
        self.record_inner(block, e, &inner, name, span, depth)
    }

    /// Records a value of type `inner`: a scalar or vector at once, a struct by its
    /// members, a matrix by its columns, a small array by its elements.
    fn record_inner(
        &mut self,
        block: &mut naga::Block,
        e: Handle<Expression>,
        inner: &TypeInner,
        name: &str,
        span: Span,
        depth: u32,
    ) {
        let (scalar, n) = match *inner {
            TypeInner::Scalar(s) => (s, 1),
            TypeInner::Vector { size, scalar } => (scalar, size as u32),
            TypeInner::Struct { ref members, .. } if depth < 3 => {
                for (i, m) in members.iter().enumerate() {
                    let part = self.emit(
                        block,
                        Expression::AccessIndex {
                            base: e,
                            index: i as u32,
                        },
                        span,
                    );
                    let field = format!("{name}.{}", m.name.as_deref().unwrap_or("?"));
                    self.record(block, part, m.ty, &field, span, depth + 1);
                }
                return;
            }
            TypeInner::Matrix { columns, rows, scalar } => {
                for i in 0..columns as u32 {
                    let col = self.emit(block, Expression::AccessIndex { base: e, index: i }, span);
                    let v = TypeInner::Vector { size: rows, scalar };
                    self.record_inner(block, col, &v, &format!("{name}[{i}]"), span, depth + 1);
                }
                return;
            }
            TypeInner::Array {
                base,
                size: naga::ArraySize::Constant(len),
                ..
            } if depth < 3 && len.get() <= 8 => {
                for i in 0..len.get() {
                    let el = self.emit(block, Expression::AccessIndex { base: e, index: i }, span);
                    self.record(block, el, base, &format!("{name}[{i}]"), span, depth + 1);
                }
                return;
            }
            _ => return,
        };
        let Some(kind) = Kind::of(scalar) else { return };
        let Some(&helper) = self.helpers.get(&helper_key(kind, n)) else {
            return;
        };
        let slot = (self.first_slot + self.sites.len()) as u32;
        let (file, line, column) = self.src.place(span);
        self.sites.push(Site {
            name: name.to_string(),
            function: self.name.clone(),
            file,
            line,
            column,
            kind,
            components: n,
            role: self.role,
        });
        let lit = self
            .function
            .expressions
            .append(Expression::Literal(Literal::U32(slot)), span);
        block.push(
            Statement::Call {
                function: helper,
                arguments: vec![lit, e],
                result: None,
            },
            span,
        );
    }

    /// A `let`'s place: its name before its initialiser, where the source has it on
    /// the same line, else the initialiser.
    fn let_span(&self, h: Handle<Expression>, name: &str) -> Span {
        let span = self.function.expressions.get_span(h);
        let Some(r) = span.to_range() else { return span };
        let src = self.src.text();
        let line_start = src[..r.start.min(src.len())].rfind('\n').map_or(0, |i| i + 1);
        let before = &src[line_start..r.start.min(src.len())];
        match find_word(before, name, true) {
            Some(i) => Span::new((line_start + i) as u32, (line_start + i + name.len()) as u32),
            None => span,
        }
    }

    /// The first `name` after `span`'s start (an argument after its function's name).
    fn find_after(&self, span: Span, name: &str) -> Span {
        let Some(r) = span.to_range() else { return span };
        let src = self.src.text();
        let rest = &src[r.start.min(src.len())..];
        let end = rest.find('{').unwrap_or(rest.len());
        match find_word(&rest[..end], name, false) {
            Some(i) => Span::new((r.start + i) as u32, (r.start + i + name.len()) as u32),
            None => span,
        }
    }
}

/// The byte offset of `word` as a whole word in `text` (the last one, or the first).
fn find_word(text: &str, word: &str, last: bool) -> Option<usize> {
    let ident = |c: char| c.is_alphanumeric() || c == '_';
    let mut found = None;
    for (i, _) in text.match_indices(word) {
        let before = text[..i].chars().next_back().is_some_and(ident);
        let after = text[i + word.len()..].chars().next().is_some_and(ident);
        if !before && !after {
            found = Some(i);
            if !last {
                break;
            }
        }
    }
    found
}

/// Every expression some Emit statement of `block` evaluates.
fn emitted(block: &naga::Block) -> std::collections::HashSet<Handle<Expression>> {
    let mut set = std::collections::HashSet::new();
    crate::shader::ir::each_statement(block, &mut |s| {
        if let Statement::Emit(r) = s {
            set.extend(r.clone());
        }
    });
    set
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_are_found_whole() {
        assert_eq!(find_word("let ab = a;", "a", true), Some(9));
        assert_eq!(find_word("let a = 1", "a", true), Some(4));
        assert_eq!(find_word("fn f(in: Fragment, int: u32)", "in", false), Some(5));
        assert_eq!(find_word("x_in", "in", false), None);
    }
}
