//! Whether a shader's picture moves by itself: it reads the time, the frame number, the
//! time step or the date (`globals.time`, `frame`, `delta`, `date`), in its own code or
//! in a function it calls, or its screen passes keep state from frame to frame. A window
//! draws a shader that does not only when something changed (an input, a reload).

use super::passes::{calls_in, PassSet};

/// The members of `Globals` that change from frame to frame by themselves.
const MOVING: [&str; 4] = ["time", "delta", "frame", "date"];

/// Whether `module`'s entry points reach a read of a moving member of `globals`, or
/// `passes` keep state.
pub fn moves_by_itself(module: &naga::Module, passes: PassSet) -> bool {
    if passes.keeps_state() {
        return true;
    }
    let Some((globals, var)) = module
        .global_variables
        .iter()
        .find(|(_, v)| v.name.as_deref() == Some("globals"))
    else {
        return false;
    };
    let moving: Vec<u32> = match &module.types[var.ty].inner {
        naga::TypeInner::Struct { members, .. } => members
            .iter()
            .enumerate()
            .filter(|(_, m)| m.name.as_deref().is_some_and(|n| MOVING.contains(&n)))
            .map(|(i, _)| i as u32)
            .collect(),
        _ => return true,
    };
    // reads `globals` in a moving member, or whole (a copy of the struct)
    let reads = |f: &naga::Function| {
        f.expressions.iter().any(|(_, e)| {
            let is_globals = |e: naga::Handle<naga::Expression>| {
                matches!(f.expressions[e], naga::Expression::GlobalVariable(g) if g == globals)
            };
            match *e {
                naga::Expression::AccessIndex { base, index } => is_globals(base) && moving.contains(&index),
                naga::Expression::Load { pointer } => is_globals(pointer),
                // a dynamic index into the struct cannot be told apart
                naga::Expression::Access { base, .. } => is_globals(base),
                _ => false,
            }
        })
    };
    let mut seen = vec![false; module.functions.len()];
    let mut stack: Vec<&naga::Function> = module.entry_points.iter().map(|e| &e.function).collect();
    while let Some(f) = stack.pop() {
        if reads(f) {
            return true;
        }
        let mut calls = Vec::new();
        calls_in(&f.body, &mut calls);
        for (callee, _) in calls {
            if !std::mem::replace(&mut seen[callee.index()], true) {
                stack.push(&module.functions[callee]);
            }
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use crate::shader::UserShader;

    fn moves(body: &str) -> bool {
        let src = format!("{body}\nfn fragment(in: Fragment) -> vec4<f32> {{ return shade(in); }}\n");
        let user = UserShader::new("m.wgsl", src);
        crate::raster::compose(&user, Default::default(), crate::Raster::Compute)
            .unwrap_or_else(|d| panic!("{}", crate::Diagnostics(d)))
            .moves
    }

    #[test]
    fn a_shader_moves_when_it_reads_the_time_or_keeps_state() {
        assert!(!moves(
            "fn shade(in: Fragment) -> vec4<f32> { return vec4<f32>(in.uv, 0.0, 1.0); }"
        ));
        assert!(!moves(
            "fn shade(in: Fragment) -> vec4<f32> { return vec4<f32>(globals.mouse.xy, 0.0, 1.0); }"
        ));
        assert!(moves(
            "fn shade(in: Fragment) -> vec4<f32> { return vec4<f32>(sin(globals.time)); }"
        ));
        assert!(moves(
            "fn t() -> f32 { return f32(globals.frame); }\nfn shade(in: Fragment) -> vec4<f32> { return vec4<f32>(t()); }"
        ));
        // a vertex() that moves
        assert!(moves(
            "fn shade(in: Fragment) -> vec4<f32> { return vec4<f32>(1.0); }\n\
             fn vertex(in: VertexInput) -> VertexOutput {\n\
                 var out: VertexOutput;\n\
                 out.clip_position = globals.view_proj * vec4<f32>(in.position + vec3<f32>(globals.delta), 1.0);\n\
                 return out;\n\
             }"
        ));
        // a buffer that keeps state; an image pass alone does not
        assert!(moves(
            "fn shade(in: Fragment) -> vec4<f32> { return vec4<f32>(1.0); }\n\
             fn buffer_a(p: Pass) -> vec4<f32> { return load_channel(BUFFER_A, vec2<i32>(p.pixel), ADDRESS_CLAMP) + 0.01; }"
        ));
        assert!(!moves(
            "fn shade(in: Fragment) -> vec4<f32> { return vec4<f32>(1.0); }\n\
             fn image(p: Pass) -> vec4<f32> { return load_channel(SCENE_COLOR, vec2<i32>(p.pixel), ADDRESS_CLAMP); }"
        ));
    }
}
