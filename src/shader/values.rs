//! The values of the user's shader at one pixel: the composed module, instrumented in
//! naga's IR for the inspector's debug render alone (the normal frame's module is never
//! touched, so it costs nothing).
//!
//! Every function of the user's files gets a call of a recording helper after each
//! named value is computed: each `let` (after the statement that evaluates it), each
//! `var` after each assignment (a store to any part of it records the whole variable),
//! the arguments at the function's start, a `var`'s constant initial value there too,
//! and the value each `return` gives back. A helper writes nothing unless the debug entry
//! point switched recording on (`rt_debug_area`, raster/debug.wgsl), so only the probed
//! pixel and the three vertices of its triangle record. Each recording site keeps its
//! count, its first value and its last: a loop's first and last iterations and how many
//! times it ran.

use super::compose::Composition;
use super::passes::{PassSet, PASS_FUNCTIONS};
use naga::{Expression, Handle, Literal, Scalar, ScalarKind, Span, Statement, TypeInner};

/// The words of the debug buffer's header (raster/debug.wgsl).
pub const HEADER_WORDS: usize = 16;
/// The words a recording site keeps per area: count, components, first[4], last[4].
pub const SLOT_WORDS: usize = 10;
/// Header words: the pixel, the part's triangle, its three vertices, the site count, and
/// fragment()'s returned colour (four words from `RETURNED`).
pub const H_X: usize = 0;
pub const H_Y: usize = 1;
pub const H_TRIANGLE: usize = 2;
pub const H_VERTICES: usize = 3;
pub const H_SLOTS: usize = 6;
pub const H_RETURNED: usize = 8;
/// The areas: fragment() at the pixel, then vertex() at each of the triangle's vertices,
/// then each screen pass (buffer_a … buffer_d, image) at the pixel.
pub const AREAS: usize = 4 + PASS_FUNCTIONS.len();
/// The area of screen pass `p`.
pub fn pass_area(p: usize) -> usize {
    4 + p
}
/// At most this many recording sites (each name in each function, struct members apart).
pub const MAX_SITES: usize = 4096;

/// The scalar kinds a value can be recorded as.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    F32,
    I32,
    U32,
    Bool,
}

impl Kind {
    fn of(s: Scalar) -> Option<Kind> {
        match (s.kind, s.width) {
            (ScalarKind::Float, 4) => Some(Kind::F32),
            (ScalarKind::Sint, 4) => Some(Kind::I32),
            (ScalarKind::Uint, 4) => Some(Kind::U32),
            (ScalarKind::Bool, _) => Some(Kind::Bool),
            _ => None,
        }
    }

    fn name(self) -> &'static str {
        match self {
            Kind::F32 => "f32",
            Kind::I32 => "i32",
            Kind::U32 => "u32",
            Kind::Bool => "bool",
        }
    }

    fn value(self, bits: u32) -> f64 {
        match self {
            Kind::F32 => f32::from_bits(bits) as f64,
            Kind::I32 => bits as i32 as f64,
            Kind::U32 => bits as f64,
            Kind::Bool => f64::from(u8::from(bits != 0)),
        }
    }
}

/// The name of the helper that records a `kind` value of `n` components.
fn helper_name(kind: Kind, n: u32) -> String {
    format!("rt_debug_put_{}x{n}", kind.name())
}

/// The recording helpers, one per kind and component count: WGSL that the debug stage
/// code holds before its entry points (so that naga places them before the user's
/// functions, which may then call them).
pub fn helpers_wgsl() -> String {
    let mut s = String::new();
    for kind in [Kind::F32, Kind::I32, Kind::U32, Kind::Bool] {
        for n in 1..=4u32 {
            let ty = match (kind, n) {
                (k, 1) => k.name().to_string(),
                (k, n) => format!("vec{n}<{}>", k.name()),
            };
            let bits = match (kind, n) {
                (Kind::Bool, 1) => "select(0u, 1u, v)".to_string(),
                (Kind::Bool, n) => format!("select(vec{n}<u32>(0u), vec{n}<u32>(1u), v)"),
                (Kind::U32, _) => "v".to_string(),
                (_, 1) => "bitcast<u32>(v)".to_string(),
                (_, n) => format!("bitcast<vec{n}<u32>>(v)"),
            };
            let wide = match n {
                1 => format!("vec4<u32>({bits}, 0u, 0u, 0u)"),
                2 => format!("vec4<u32>({bits}, 0u, 0u)"),
                3 => format!("vec4<u32>({bits}, 0u)"),
                _ => bits,
            };
            s.push_str(&format!(
                "fn {}(slot: u32, v: {ty}) {{\n    rt_debug_put(slot, {wide}, {n}u);\n}}\n",
                helper_name(kind, n)
            ));
        }
    }
    s
}

/// The debug entry point of pass `p`: its function at the probed pixel, recording.
pub fn pass_entry(p: usize) -> String {
    format!("rt_debug_pass_{}", PASS_FUNCTIONS[p])
}

/// The debug entry points of the passes in `set` (raster/debug.wgsl's fragment one's
/// twins): the pass's function at the pixel (rt_debug[0], rt_debug[1]), recording into
/// its area.
pub fn pass_entries(set: PassSet) -> String {
    let mut code = String::new();
    for p in (0..PASS_FUNCTIONS.len()).filter(|&p| set.has(p)) {
        code.push_str(&format!(
            "@compute @workgroup_size(1)\nfn {}() {{\n    \
             let gid = vec3<u32>(rt_debug[0], rt_debug[1], 0u);\n    \
             rt_debug_area = {}u;\n    _ = {}(rt_pass_at(gid));\n    rt_debug_area = 0u;\n}}\n",
            pass_entry(p),
            pass_area(p) + 1,
            PASS_FUNCTIONS[p]
        ));
    }
    code
}

/// Where a recorded value comes from.
#[derive(Clone, Debug, PartialEq)]
pub struct Site {
    /// `a`, `in.uv`, `m[1]`, `return`
    pub name: String,
    /// the user's function it is in
    pub function: String,
    pub file: String,
    /// 1-based, in the file's characters
    pub line: usize,
    pub column: usize,
    pub kind: Kind,
    pub components: u32,
    pub role: Role,
}

/// What a recorded name is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// an argument, as the function begins
    Argument,
    /// a `let`
    Let,
    /// a `var`, after its declaration or an assignment
    Var,
    /// what a `return` gives back
    Return,
}

impl Role {
    pub fn name(self) -> &'static str {
        match self {
            Role::Argument => "argument",
            Role::Let => "let",
            Role::Var => "var",
            Role::Return => "return",
        }
    }
}

/// The instrumented module and its recording sites (slot k is `sites[k]`).
pub struct Instrumented {
    pub module: naga::Module,
    pub info: naga::valid::ModuleInfo,
    pub sites: Vec<Site>,
}

/// Instruments the user's functions of `module` (composed as `c`, with the debug stage
/// code and its helpers) and validates the result.
pub fn instrument(
    module: &naga::Module,
    c: &Composition,
    caps: naga::valid::Capabilities,
) -> Result<Instrumented, String> {
    let validate = |m: &naga::Module| {
        naga::valid::Validator::new(naga::valid::ValidationFlags::all(), caps)
            .validate(m)
            .map_err(|e| format!("the instrumented module is invalid: {}", e.emit_to_string(&c.source)))
    };
    let info = validate(module)?;
    let mut helpers = std::collections::HashMap::new();
    for (h, f) in module.functions.iter() {
        if let Some(n) = f.name.as_deref().filter(|n| n.starts_with("rt_debug_put_")) {
            helpers.insert(n.to_string(), h);
        }
    }
    let last_helper = helpers.values().max().copied().ok_or("the debug helpers are missing")?;
    let mut out = module.clone();
    let mut sites = Vec::new();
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
        let mut w = Writer {
            module,
            c,
            info: &info[h],
            helpers: &helpers,
            function: out.functions[h].clone(),
            name: f.name.clone().unwrap_or_default(),
            fn_span: span,
            sites: &mut sites,
            pending: Vec::new(),
            role: Role::Let,
        };
        w.instrument();
        out.functions[h] = w.function;
    }
    if sites.len() > MAX_SITES {
        return Err(format!(
            "the shader has {} values to record; the inspector records up to {MAX_SITES}",
            sites.len()
        ));
    }
    let info = validate(&out)?;
    Ok(Instrumented {
        module: out,
        info,
        sites,
    })
}

struct Writer<'a> {
    module: &'a naga::Module,
    c: &'a Composition,
    info: &'a naga::valid::FunctionInfo,
    helpers: &'a std::collections::HashMap<String, Handle<naga::Function>>,
    function: naga::Function,
    name: String,
    fn_span: Span,
    sites: &'a mut Vec<Site>,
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

impl Writer<'_> {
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
                    if let Some(lv) = self.local_root(pointer) {
                        let var = &self.function.local_variables[lv];
                        let (name, ty) = (var.name.clone().unwrap_or_default(), var.ty);
                        let ptr = self.function.expressions.append(Expression::LocalVariable(lv), span);
                        let load = self.emit(&mut out, Expression::Load { pointer: ptr }, span);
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

    /// The local variable a pointer expression reaches into (`v`, `v.x`, `a[i].y`).
    fn local_root(&self, mut e: Handle<Expression>) -> Option<Handle<naga::LocalVariable>> {
        loop {
            match self.function.expressions[e] {
                Expression::LocalVariable(lv) => return Some(lv),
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
        let Some(&helper) = self.helpers.get(&helper_name(kind, n)) else {
            return;
        };
        let slot = self.sites.len() as u32;
        let (file, line, column) = self.place(span);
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
        let src = &self.c.source;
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
        let src = &self.c.source;
        let rest = &src[r.start.min(src.len())..];
        let end = rest.find('{').unwrap_or(rest.len());
        match find_word(&rest[..end], name, false) {
            Some(i) => Span::new((r.start + i) as u32, (r.start + i + name.len()) as u32),
            None => span,
        }
    }

    /// The user's file, line and column of a composed span.
    fn place(&self, span: Span) -> (String, usize, usize) {
        let Some((file, offset)) = span.to_range().and_then(|r| self.c.locate(r.start)) else {
            return (self.c.root_user_file().to_string(), 0, 0);
        };
        let before = &file.text[..offset.min(file.text.len())];
        let line = before.matches('\n').count() + 1;
        let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        (file.name.clone(), line, column)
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
    fn visit(b: &naga::Block, set: &mut std::collections::HashSet<Handle<Expression>>) {
        for s in b.iter() {
            match s {
                Statement::Emit(r) => set.extend(r.clone()),
                Statement::Block(b) => visit(b, set),
                Statement::If { accept, reject, .. } => {
                    visit(accept, set);
                    visit(reject, set);
                }
                Statement::Switch { cases, .. } => cases.iter().for_each(|c| visit(&c.body, set)),
                Statement::Loop { body, continuing, .. } => {
                    visit(body, set);
                    visit(continuing, set);
                }
                _ => {}
            }
        }
    }
    visit(block, &mut set);
    set
}

/// One recording site's values in one area: how often it ran, its first and last value.
#[derive(Clone, Debug, PartialEq)]
pub struct Recorded {
    pub site: usize,
    pub count: u32,
    pub first: Vec<f64>,
    pub last: Vec<f64>,
}

/// The sites of `area` that ran, from the debug buffer's words.
pub fn decode(sites: &[Site], words: &[u32], area: usize) -> Vec<Recorded> {
    let mut out = Vec::new();
    for (k, s) in sites.iter().enumerate() {
        let o = HEADER_WORDS + (area * sites.len() + k) * SLOT_WORDS;
        let Some(w) = words.get(o..o + SLOT_WORDS) else { break };
        if w[0] == 0 {
            continue;
        }
        let n = s.components as usize;
        out.push(Recorded {
            site: k,
            count: w[0],
            first: w[2..2 + n].iter().map(|&b| s.kind.value(b)).collect(),
            last: w[6..6 + n].iter().map(|&b| s.kind.value(b)).collect(),
        });
    }
    out
}

/// A recorded component as the shader's type prints it: f32 at its shortest (0.41234502,
/// not the f64 it was widened to), integers whole, bools as 0 or 1.
pub fn shortest(kind: Kind, v: f64) -> f64 {
    match kind {
        Kind::F32 => format!("{}", v as f32).parse().unwrap_or(v),
        _ => v,
    }
}

/// A value as text: `0.5` or `(0.5, 1, 0)`; bools as true/false.
pub fn text(kind: Kind, v: &[f64]) -> String {
    let one = |x: f64| match kind {
        Kind::Bool => (x != 0.0).to_string(),
        Kind::F32 => format!("{}", x as f32),
        _ => format!("{x}"),
    };
    match v {
        [x] => one(*x),
        _ => format!("({})", v.iter().map(|x| one(*x)).collect::<Vec<_>>().join(", ")),
    }
}

/// A value as JSON: a number, or a list of numbers.
fn json_value(kind: Kind, v: &[f64]) -> serde_json::Value {
    let n = |x: f64| serde_json::json!(shortest(kind, x));
    match v {
        [x] => n(*x),
        _ => serde_json::Value::Array(v.iter().map(|x| n(*x)).collect()),
    }
}

/// One recorded value as `inspect --json` lists it: name, file, line, column, value
/// (the last), and where it ran more than once, its first value and its count.
pub fn json(site: &Site, r: &Recorded, stage: &str, vertex: Option<usize>) -> serde_json::Value {
    let mut v = serde_json::json!({
        "name": site.name,
        "file": site.file,
        "line": site.line,
        "column": site.column,
        "value": json_value(site.kind, &r.last),
        "function": site.function,
        "stage": stage,
        "kind": site.role.name(),
        "count": r.count,
    });
    if r.count > 1 {
        v["first"] = json_value(site.kind, &r.first);
    }
    if let Some(k) = vertex {
        v["vertex"] = serde_json::json!(k);
    }
    v
}

/// The words of a debug buffer for `sites`.
pub fn buffer_words(sites: usize) -> usize {
    HEADER_WORDS + AREAS * sites.max(1) * SLOT_WORDS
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

    #[test]
    fn helpers_cover_every_kind() {
        let s = helpers_wgsl();
        assert!(s.contains("fn rt_debug_put_boolx3(slot: u32, v: vec3<bool>)"));
        assert!(s.contains("fn rt_debug_put_f32x4(slot: u32, v: vec4<f32>)"));
        assert_eq!(s.matches("fn rt_debug_put_").count(), 16);
    }
}
