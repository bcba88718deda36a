//! docs/shader-api.md names every field and function of the prelude.

#[test]
fn shader_api_doc_covers_the_prelude() {
    let doc = include_str!("../docs/shader-api.md");
    let prelude = rastertoy::shader::compose::PRELUDE;
    let module = naga::front::wgsl::parse_str(prelude).unwrap();
    let mut missing = Vec::new();
    for (_, ty) in module.types.iter() {
        let (Some(name), naga::TypeInner::Struct { members, .. }) = (&ty.name, &ty.inner) else {
            continue;
        };
        for m in members {
            let field = m.name.clone().unwrap_or_default();
            if field.starts_with('_') {
                continue;
            }
            if !doc.contains(&format!("`{field}")) {
                missing.push(format!("{name}.{field}"));
            }
        }
    }
    for (_, f) in module.functions.iter() {
        let name = f.name.clone().unwrap_or_default();
        if !doc.contains(&format!("`{name}(")) {
            missing.push(format!("fn {name}"));
        }
    }
    for (_, g) in module.global_variables.iter() {
        let name = g.name.clone().unwrap_or_default();
        if !doc.contains(&format!("`{name}`")) {
            missing.push(format!("var {name}"));
        }
    }
    assert!(missing.is_empty(), "docs/shader-api.md does not mention: {missing:?}");
}
