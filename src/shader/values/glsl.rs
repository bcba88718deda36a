//! A GLSL file's values: its module (naga's GLSL front end's, before it is written as
//! WGSL) gets recording stubs and the calls of them; in the composed module the calls go
//! to the helpers (see the module above).

use super::instrument::{validate, SourceMap, Writer};
use super::{helper_key, Kind, Site};
use naga::{Expression, Handle, Span, Statement, TypeInner};
use std::collections::HashMap;

/// The name of the stub of `key` that [`instrument_glsl`] adds to a GLSL translation.
fn stub_name(prefix: &str, key: &str) -> String {
    // not ending in a digit, which naga's WGSL writer would follow with `_`
    format!("{prefix}rtdebug_{key}_stub")
}

/// The calls of a GLSL translation's recording stubs (`glsl_…rtdebug_f32x3`) made calls
/// of the helpers of the same key.
pub fn retarget_glsl(module: &mut naga::Module, helpers: &HashMap<String, Handle<naga::Function>>) {
    let mut map = HashMap::new();
    for (h, f) in module.functions.iter() {
        let key = f
            .name
            .as_deref()
            .filter(|n| n.starts_with("glsl_"))
            .and_then(|n| n.split_once("rtdebug_"))
            .and_then(|(_, k)| k.strip_suffix("_stub"));
        if let Some(&helper) = key.and_then(|k| helpers.get(k)) {
            map.insert(h, helper);
        }
    }
    if map.is_empty() {
        return;
    }
    let remap = |h: Handle<naga::Function>| map.get(&h).copied().unwrap_or(h);
    for (_, f) in module.functions.iter_mut() {
        remap_calls(&mut f.body, &remap);
    }
}

/// Every call in `block` made to `remap(function)`.
fn remap_calls(block: &mut naga::Block, remap: &dyn Fn(Handle<naga::Function>) -> Handle<naga::Function>) {
    crate::shader::ir::each_statement_mut(block, &mut |s| {
        if let Statement::Call { function, .. } = s {
            *function = remap(*function);
        }
    });
}

/// Instruments a GLSL file's module (naga's GLSL front end's, before it is written as
/// WGSL): recording stubs, one per kind and component count, are put first in its
/// functions (a function may call only those before it), and the functions whose span
/// `is_user` call them after each named value. Their slots start at `first_slot`;
/// `names[i]` is function i's name in the GLSL. The stubs keep their names through the
/// WGSL, where [`instrument`] sends their calls to the helpers.
pub fn instrument_glsl(
    module: &mut naga::Module,
    caps: naga::valid::Capabilities,
    map: &dyn SourceMap,
    is_user: &dyn Fn(Span) -> bool,
    names: &[String],
    prefix: &str,
    first_slot: usize,
) -> Result<Vec<Site>, String> {
    let u32_ty = module.types.insert(
        naga::Type {
            name: None,
            inner: TypeInner::Scalar(naga::Scalar::U32),
        },
        Span::UNDEFINED,
    );
    let mut stubs = Vec::new();
    for kind in [Kind::F32, Kind::I32, Kind::U32, Kind::Bool] {
        let scalar = kind.scalar();
        for n in 1..=4u32 {
            let inner = match n {
                1 => TypeInner::Scalar(scalar),
                2 => TypeInner::Vector {
                    size: naga::VectorSize::Bi,
                    scalar,
                },
                3 => TypeInner::Vector {
                    size: naga::VectorSize::Tri,
                    scalar,
                },
                _ => TypeInner::Vector {
                    size: naga::VectorSize::Quad,
                    scalar,
                },
            };
            let ty = module.types.insert(naga::Type { name: None, inner }, Span::UNDEFINED);
            let arg = |name: &str, ty| naga::FunctionArgument {
                name: Some(name.into()),
                ty,
                binding: None,
            };
            let mut f = naga::Function {
                name: Some(stub_name(prefix, &helper_key(kind, n))),
                ..Default::default()
            };
            f.arguments = vec![arg("slot", u32_ty), arg("v", ty)];
            f.body.push(Statement::Return { value: None }, Span::UNDEFINED);
            stubs.push((helper_key(kind, n), f));
        }
    }
    // the stubs first, then the module's functions, their calls renumbered
    let old = std::mem::take(&mut module.functions);
    let mut helpers = HashMap::new();
    for (key, f) in stubs {
        helpers.insert(key, module.functions.append(f, Span::UNDEFINED));
    }
    let mut spans = Vec::new();
    let mut new_of = Vec::new();
    for (h, f) in old.iter() {
        spans.push(old.get_span(h));
        new_of.push(module.functions.append(f.clone(), old.get_span(h)));
    }
    let moved = |h: Handle<naga::Function>| new_of[h.index()];
    let remap_function = |f: &mut naga::Function| {
        remap_calls(&mut f.body, &moved);
        for (_, e) in f.expressions.iter_mut() {
            if let Expression::CallResult(c) = e {
                *c = moved(*c);
            }
        }
    };
    for &h in &new_of {
        remap_function(&mut module.functions[h]);
    }
    for ep in module.entry_points.iter_mut() {
        remap_function(&mut ep.function);
    }
    let info = validate(module, caps, map.text())?;
    let original = module.clone();
    let mut sites: Vec<Site> = Vec::new();
    for (i, span) in spans.into_iter().enumerate() {
        if !is_user(span) {
            continue;
        }
        let h = new_of[i];
        let name = names.get(i).cloned().unwrap_or_default();
        let mut w = Writer::new(
            &original,
            map,
            &info[h],
            &helpers,
            &original.functions[h],
            name,
            span,
            &mut sites,
        );
        w.first_slot = first_slot;
        module.functions[h] = w.run();
    }
    Ok(sites)
}
