//! Screen passes in a user's file: which of `buffer_a` … `buffer_d` and `image` it
//! defines, the compute entry points that run them, and the rule that only they read
//! the pass inputs (see src/raster/passes.wgsl and docs/shader-api.md, "Passes").

use super::compose::Composition;
use super::diagnostics::{Diagnostic, Severity};
use super::validate::{function_named, name_range};
use std::collections::HashSet;

/// The pass functions, in the order their ids (0..5) and entry points are numbered.
pub const PASS_FUNCTIONS: [&str; 5] = ["buffer_a", "buffer_b", "buffer_c", "buffer_d", "image"];
/// The id of the image pass.
pub const IMAGE: usize = 4;

/// The passes a shader defines (bit i: `PASS_FUNCTIONS[i]`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct PassSet(pub u8);

impl PassSet {
    pub fn from_functions(functions: &HashSet<String>) -> PassSet {
        PassSet(
            PASS_FUNCTIONS
                .iter()
                .enumerate()
                .filter(|(_, n)| functions.contains(**n))
                .fold(0, |bits, (i, _)| bits | 1 << i),
        )
    }

    pub fn has(self, pass: usize) -> bool {
        self.0 & (1 << pass) != 0
    }

    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// Whether a buffer pass keeps state from frame to frame.
    pub fn keeps_state(self) -> bool {
        self.buffers().next().is_some()
    }

    /// The buffers (0..4) that a pass writes.
    pub fn buffers(self) -> impl Iterator<Item = usize> {
        (0..IMAGE).filter(move |&i| self.has(i))
    }

    /// The passes, as their function names ("buffer_a, image").
    pub fn describe(self) -> String {
        let names: Vec<&str> = (0..PASS_FUNCTIONS.len())
            .filter(|&i| self.has(i))
            .map(|i| PASS_FUNCTIONS[i])
            .collect();
        names.join(", ")
    }
}

/// The entry point of pass `pass`.
pub fn entry_point(pass: usize) -> String {
    format!("rt_pass_{}", PASS_FUNCTIONS[pass])
}

/// The compute entry points of the passes in `set`, one thread a pixel: a buffer pass
/// stores its value in `rt_pass_out`, the image pass writes the output as the resolve
/// does.
pub fn entry_points(set: PassSet) -> String {
    let mut code = String::new();
    for pass in (0..PASS_FUNCTIONS.len()).filter(|&p| set.has(p)) {
        let store = if pass == IMAGE {
            "rt_store(gid.xy, rt_written(image(rt_pass_at(gid))));".to_string()
        } else {
            format!(
                "rt_pass_out[gid.y * rt_params.width + gid.x] = {}(rt_pass_at(gid));",
                PASS_FUNCTIONS[pass]
            )
        };
        code.push_str(&format!(
            "@compute @workgroup_size(RT_BLOCK, RT_BLOCK)\nfn {}(@builtin(global_invocation_id) gid: vec3<u32>) {{\n    \
             if rt_pass_inside(gid) {{\n        {store}\n    }}\n}}\n",
            entry_point(pass)
        ));
    }
    code
}

/// The hooks that run inside the resolve and vertex passes may not read the pass inputs
/// (`load_channel`, `sample_channel`, `scene`): those exist once the resolve is done.
pub(super) fn check_hooks(c: &Composition, module: &naga::Module, info: &naga::valid::ModuleInfo) -> Vec<Diagnostic> {
    let pass_globals: Vec<naga::Handle<naga::GlobalVariable>> = module
        .global_variables
        .iter()
        .filter(|(_, v)| v.binding.as_ref().is_some_and(|b| b.group == 2))
        .map(|(h, _)| h)
        .collect();
    let mut out = Vec::new();
    for hook in ["fragment", "vertex", "background"] {
        let Some((h, _)) = function_named(module, hook) else {
            continue;
        };
        if pass_globals.iter().all(|&g| info[h][g].is_empty()) {
            continue;
        }
        let span = module.functions.get_span(h).to_range();
        let mut d = c.diagnostic(
            Severity::Error,
            &format!(
                "`{hook}` reads a pass input (load_channel, sample_channel or scene), which only the \
                 passes buffer_a … buffer_d and image can read"
            ),
            name_range(c, span),
        );
        d.label = "reads the screen passes' inputs".into();
        d.notes.push(
            "the passes run after the resolve, on the whole screen: read the buffers and the scene in \
             `fn image(p: Pass) -> vec4<f32>` (scene_at(vec2<i32>(p.pixel)).uv gives the mesh's uv there)"
                .into(),
        );
        out.push(d);
    }
    out
}

/// What an argument of `load_channel` or `sample_channel` may be: (its place, what it
/// is, its largest value, the constants that name its values).
const CHANNEL_ARGUMENTS: [(&str, &[(usize, &str, u32, &str)]); 2] = [
    (
        "load_channel",
        &[
            (
                0,
                "channel",
                7,
                "BUFFER_A … BUFFER_D, SCENE_COLOR, SCENE_DEPTH, SCENE_NORMAL or SCENE_UV",
            ),
            (2, "address mode", 1, "ADDRESS_CLAMP or ADDRESS_WRAP"),
        ],
    ),
    (
        "sample_channel",
        &[
            (
                0,
                "channel",
                7,
                "BUFFER_A … BUFFER_D, SCENE_COLOR, SCENE_DEPTH, SCENE_NORMAL or SCENE_UV",
            ),
            (2, "filter", 1, "FILTER_NEAREST or FILTER_BILINEAR"),
            (3, "address mode", 1, "ADDRESS_CLAMP or ADDRESS_WRAP"),
        ],
    ),
];

/// A call of `load_channel` or `sample_channel` with a constant that names no channel,
/// filter or address mode (`7u` where a channel goes, say) would read zeros or fall back
/// at run time: an error at that argument instead. Arguments known only at run time are
/// the shader's to keep in range.
pub(super) fn check_channel_calls(c: &Composition, module: &naga::Module) -> Vec<Diagnostic> {
    let rules: Vec<(naga::Handle<naga::Function>, &str, &[(usize, &str, u32, &str)])> = CHANNEL_ARGUMENTS
        .iter()
        .filter_map(|(name, args)| function_named(module, name).map(|(h, _)| (h, *name, *args)))
        .collect();
    let mut out = Vec::new();
    let functions = module
        .functions
        .iter()
        .map(|(_, f)| f)
        .chain(module.entry_points.iter().map(|e| &e.function));
    for f in functions {
        let mut calls = Vec::new();
        calls_in(&f.body, &mut calls);
        for (callee, arguments) in calls {
            let Some((_, name, args)) = rules.iter().find(|(h, _, _)| *h == callee) else {
                continue;
            };
            for &(at, what, largest, names) in args.iter() {
                let Some(&arg) = arguments.get(at) else { continue };
                let Some(value) = constant_u32(module, f, arg) else {
                    continue;
                };
                if value <= largest {
                    continue;
                }
                let mut d = c.diagnostic(
                    Severity::Error,
                    &format!("{value} names no {what} of `{name}`"),
                    f.expressions.get_span(arg).to_range(),
                );
                d.label = format!("no {what} is {value}");
                d.notes.push(format!("the {what} is one of {names}"));
                out.push(d);
            }
        }
    }
    out
}

/// The calls in `block` and the blocks inside it: (the function called, its arguments).
pub(super) fn calls_in(
    block: &naga::Block,
    out: &mut Vec<(naga::Handle<naga::Function>, Vec<naga::Handle<naga::Expression>>)>,
) {
    super::ir::each_statement(block, &mut |s| {
        if let naga::Statement::Call {
            function, arguments, ..
        } = s
        {
            out.push((*function, arguments.clone()));
        }
    });
}

/// The value of `e` when it is a constant integer (a literal, or a `const`).
fn constant_u32(module: &naga::Module, f: &naga::Function, e: naga::Handle<naga::Expression>) -> Option<u32> {
    let literal = |l: &naga::Literal| match *l {
        naga::Literal::U32(v) => Some(v),
        naga::Literal::I32(v) => u32::try_from(v).ok().or(Some(u32::MAX)),
        naga::Literal::AbstractInt(v) => u32::try_from(v).ok().or(Some(u32::MAX)),
        _ => None,
    };
    match &f.expressions[e] {
        naga::Expression::Literal(l) => literal(l),
        naga::Expression::Constant(h) => match &module.global_expressions[module.constants[*h].init] {
            naga::Expression::Literal(l) => literal(l),
            _ => None,
        },
        _ => None,
    }
}

/// Screen passes read and write the whole screen: a file with `// @panels` cannot have
/// them (the error is at the first pass function).
pub(super) fn check_panels(c: &Composition, module: &naga::Module, panels: &[String], set: PassSet) -> Vec<Diagnostic> {
    if panels.is_empty() || set.is_empty() {
        return Vec::new();
    }
    let first = (0..PASS_FUNCTIONS.len())
        .find(|&p| set.has(p))
        .map_or("image", |p| PASS_FUNCTIONS[p]);
    let span = function_named(module, first).and_then(|(h, _)| module.functions.get_span(h).to_range());
    let mut d = c.diagnostic(
        Severity::Error,
        &format!(
            "`{first}`: screen passes run over the whole screen, and this file draws {} panels (`// @panels`)",
            panels.len()
        ),
        name_range(c, span),
    );
    d.label = "a screen pass".into();
    d.notes
        .push("keep the passes or the `// @panels` line: draw the panels' difference in `image()` instead".into());
    vec![d]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sets_name_their_passes() {
        let f: HashSet<String> = ["image", "buffer_c", "fragment"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        let s = PassSet::from_functions(&f);
        assert!(s.has(2) && s.has(IMAGE) && !s.has(0));
        assert_eq!(s.buffers().collect::<Vec<_>>(), vec![2]);
        assert_eq!(s.describe(), "buffer_c, image");
        assert!(PassSet::default().is_empty());
        assert!(entry_points(s).contains("fn rt_pass_buffer_c("));
        assert!(!entry_points(s).contains("rt_pass_buffer_a"));
    }
}
