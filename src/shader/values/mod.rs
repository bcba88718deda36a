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

use super::passes::{PassSet, PASS_FUNCTIONS};
use naga::{Scalar, ScalarKind};

mod glsl;
mod instrument;
pub use glsl::{instrument_glsl, retarget_glsl};
pub use instrument::{instrument, line_column, Instrumented, SourceMap};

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

    fn scalar(self) -> Scalar {
        match self {
            Kind::F32 => Scalar::F32,
            Kind::I32 => Scalar::I32,
            Kind::U32 => Scalar::U32,
            Kind::Bool => Scalar::BOOL,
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

/// What the helpers of a kind and component count are named after: `f32x3`.
fn helper_key(kind: Kind, n: u32) -> String {
    format!("{}x{n}", kind.name())
}

/// The name of the helper that records a `kind` value of `n` components.
fn helper_name(kind: Kind, n: u32) -> String {
    format!("rt_debug_put_{}", helper_key(kind, n))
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
    fn helpers_cover_every_kind() {
        let s = helpers_wgsl();
        assert!(s.contains("fn rt_debug_put_boolx3(slot: u32, v: vec3<bool>)"));
        assert!(s.contains("fn rt_debug_put_f32x4(slot: u32, v: vec4<f32>)"));
        assert_eq!(s.matches("fn rt_debug_put_").count(), 16);
    }
}
