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

/// It names every public function, constant, struct and field of the screen passes' API
/// (src/raster/passes.wgsl, composed after the prelude on both paths).
#[test]
fn shader_api_doc_covers_the_passes() {
    let doc = include_str!("../docs/shader-api.md");
    let api = include_str!("../src/raster/passes.wgsl");
    let mut missing = Vec::new();
    let mut in_struct = false;
    for line in api.lines().map(str::trim) {
        if line.starts_with("//") {
            continue;
        }
        let word = |prefix: &str| {
            line.strip_prefix(prefix).map(|r| {
                r.split(|c: char| !(c.is_alphanumeric() || c == '_'))
                    .next()
                    .unwrap_or("")
                    .to_string()
            })
        };
        if let Some(name) = word("fn ").filter(|n| !n.starts_with("rt_")) {
            if !doc.contains(&format!("`{name}(")) {
                missing.push(format!("fn {name}"));
            }
        } else if let Some(name) = word("const ") {
            if !doc.contains(&format!("`{name}`")) {
                missing.push(format!("const {name}"));
            }
        } else if let Some(name) = word("struct ") {
            in_struct = true;
            if !doc.contains(&format!("`{name}")) {
                missing.push(format!("struct {name}"));
            }
        } else if line.starts_with('}') {
            in_struct = false;
        } else if in_struct {
            let field = line.split(':').next().unwrap_or("").trim();
            if !field.is_empty() && !doc.contains(&format!("`{field}`")) {
                missing.push(format!("field {field}"));
            }
        }
    }
    assert!(missing.is_empty(), "docs/shader-api.md does not mention: {missing:?}");
}

/// A user's clone has only the repository: the README, docs/ and the playground link
/// and point only inside it (or to the web).
#[test]
fn docs_point_only_inside_the_repository() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = vec![root.join("README.md"), root.join("playground/README.md")];
    for dir in ["docs", "playground"] {
        for e in std::fs::read_dir(root.join(dir)).unwrap().flatten() {
            let p = e.path();
            if p.extension().is_some_and(|x| x == "md" || x == "wgsl") {
                files.push(p);
            }
        }
    }
    let mut bad = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        let name = f.strip_prefix(root).unwrap().display().to_string();
        if text.contains("../shared") || text.contains("shared/meshes") || text.contains("DESIGN.md") {
            bad.push(format!("{name}: names a path outside the repository"));
        }
        // markdown links and images: ](target)
        for (i, _) in text.match_indices("](") {
            let rest = &text[i + 2..];
            let Some(end) = rest.find(')') else { continue };
            let target = rest[..end].split('#').next().unwrap_or("");
            if target.is_empty() || target.starts_with("http://") || target.starts_with("https://") {
                continue;
            }
            let path = f.parent().unwrap().join(target);
            match path.canonicalize() {
                Ok(p) if p.starts_with(root.canonicalize().unwrap()) => {}
                Ok(_) => bad.push(format!("{name}: {target} is outside the repository")),
                Err(_) => bad.push(format!("{name}: {target} does not exist")),
            }
        }
    }
    assert!(bad.is_empty(), "{bad:#?}");
}
