//! Every variant a lesson's `// Try:` lines name (`--option value`, `param = value`)
//! changes the picture: a Try line that shows nothing new is a lesson that misleads.
//!
//! The lines are read as a student reads them: items are separated by `;` or a new line
//! (a line indented deeper continues the one above), text in parentheses is commentary,
//! `--depth-bits 8, 11` and `--filter nearest | bicubic` are one variant per value, and
//! an item that is a command (`rastertoy …`, `render it: …`) is left to its own test.

use super::*;

/// The options a Try line may vary (what a `// rastertoy:` line may set).
fn known(option: &str) -> bool {
    rastertoy::args::FILE_OPTIONS.contains(&option)
}

/// The `// Try:` block of a file: its items, each a line with its deeper-indented
/// continuations joined, the parenthesised commentary and backticks taken out.
fn try_items(text: &str) -> Vec<String> {
    let mut lines = Vec::new();
    let mut inside = false;
    for line in text.lines() {
        let Some(rest) = line.strip_prefix("//") else {
            inside = false;
            continue;
        };
        if let Some(first) = rest.trim_start().strip_prefix("Try:") {
            inside = true;
            lines.push((0, first.trim().to_string()));
            continue;
        }
        if !inside || rest.trim().is_empty() {
            inside = false;
            continue;
        }
        let indent = rest.len() - rest.trim_start().len();
        lines.push((indent, rest.trim().to_string()));
    }
    // the items' own indent is the first continuation's (7 after "// Try:  ")
    let base = lines.iter().skip(1).map(|l| l.0).min().unwrap_or(0);
    let mut joined: Vec<String> = Vec::new();
    for (k, (indent, l)) in lines.into_iter().enumerate() {
        match joined.last_mut() {
            Some(last) if k > 0 && indent > base => {
                last.push(' ');
                last.push_str(&l);
            }
            _ => joined.push(l),
        }
    }
    let mut text = joined.join("\n");
    // parentheses (nested, across lines) are commentary
    let mut out = String::new();
    let mut depth = 0;
    for c in text.drain(..) {
        match c {
            '(' => depth += 1,
            ')' if depth > 0 => depth -= 1,
            '`' => {}
            c if depth == 0 => out.push(c),
            '\n' => out.push('\n'),
            _ => {}
        }
    }
    out.split(['\n', ';'])
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .collect()
}

fn is_number(s: &str) -> bool {
    s.parse::<f64>().is_ok()
}

/// The variants of one item: each a list of command-line arguments. Err: an option the
/// Try line names that no shader file may set.
fn item_variants(item: &str, params: &[String]) -> Result<Vec<Vec<String>>, String> {
    if item.contains("rastertoy") || item.contains("render") || item.contains("--pixel") || item.contains("--frames") {
        return Ok(Vec::new());
    }
    let words: Vec<&str> = item.split_whitespace().collect();
    let clean = |w: &str| w.trim_end_matches([',', ':', '.']).trim_matches('"').to_string();
    // groups of (key, values): a key seen again starts a new group
    let mut groups: Vec<Vec<(String, Vec<String>)>> = vec![Vec::new()];
    let mut push = |key: String, values: Vec<String>| {
        if groups.last().unwrap().iter().any(|(k, _)| *k == key) {
            groups.push(Vec::new());
        }
        groups.last_mut().unwrap().push((key, values));
    };
    let mut i = 0;
    while i < words.len() {
        let w = words[i];
        if w.starts_with("--") && w.len() > 2 && i + 1 < words.len() {
            let option = clean(w);
            if !known(&option) {
                return Err(format!("{option} is not an option of a scene"));
            }
            let mut values = vec![clean(words[i + 1])];
            let mut j = i + 1;
            // `8, 11` (numbers after a comma) and `a | b | c` are more values
            loop {
                if words[j].ends_with(',') && j + 1 < words.len() && is_number(&clean(words[j + 1])) {
                    j += 1;
                } else if words.get(j + 1) == Some(&"|") && j + 2 < words.len() {
                    j += 2;
                } else {
                    break;
                }
                values.push(clean(words[j]));
            }
            push(option, values);
            i = j + 1;
            continue;
        }
        let name = clean(w);
        if params.contains(&name) {
            // `show = 1` or `spread 0`
            let value = match (words.get(i + 1), words.get(i + 2)) {
                (Some(&"="), Some(v)) if is_number(&clean(v)) => Some((clean(v), 3)),
                (Some(v), _) if is_number(&clean(v)) => Some((clean(v), 2)),
                _ => None,
            };
            if let Some((v, used)) = value {
                push(format!("--set {name}"), vec![format!("{name}={v}")]);
                i += used;
                continue;
            }
        }
        i += 1;
    }
    // each group: one variant per combination of its values
    let mut out = Vec::new();
    for g in groups.into_iter().filter(|g| !g.is_empty()) {
        let mut combos: Vec<Vec<String>> = vec![Vec::new()];
        for (key, values) in g {
            let flag = key.split(' ').next().unwrap().to_string();
            let mut next = Vec::new();
            for c in &combos {
                for v in &values {
                    let mut c = c.clone();
                    c.extend([flag.clone(), v.clone()]);
                    next.push(c);
                }
            }
            combos = next;
        }
        out.extend(combos);
    }
    Ok(out)
}

/// The lessons: each file of playground/ (and the folders' image pass), with the names
/// of its parameters.
fn lessons() -> Vec<(String, String, Vec<String>)> {
    use rastertoy::shader::params::parse_annotations;
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("playground");
    let mut out = Vec::new();
    let mut entries: Vec<PathBuf> = std::fs::read_dir(&root).unwrap().map(|e| e.unwrap().path()).collect();
    entries.sort();
    for e in entries {
        let (shader, sources): (String, Vec<PathBuf>) = if e.is_dir() && e.join("image.frag").exists() {
            let mut files: Vec<PathBuf> = std::fs::read_dir(&e).unwrap().map(|f| f.unwrap().path()).collect();
            files.sort();
            (
                format!("playground/{}", e.file_name().unwrap().to_string_lossy()),
                files,
            )
        } else if e.extension().is_some_and(|x| x == "wgsl" || x == "frag") {
            (
                format!("playground/{}", e.file_name().unwrap().to_string_lossy()),
                vec![e.clone()],
            )
        } else {
            continue;
        };
        let mut text = String::new();
        let mut params = Vec::new();
        for s in &sources {
            let t = std::fs::read_to_string(s).unwrap();
            parse_annotations(&s.to_string_lossy(), &t, &mut params, &mut Vec::new());
            text.push_str(&t);
            text.push('\n');
        }
        out.push((shader, text, params.into_iter().map(|p| p.name).collect()));
    }
    out
}

#[test]
fn try_lines_are_read_as_a_student_reads_them() {
    let text = "// Try:  --depth-bits 8, 11: finer (blue is 62%, 46%); show = 1\n\
                //       gap = 0.003 with --depth-bits 12, 14: they fight\n\
                //       spot:\n\
                //         --mesh \"$X/spot.obj\" --eye 1,2,3\n\
                //       --filter nearest | bicubic (bilinear is the default); `spread` 0 for none\n\
                //       rastertoy render x.wgsl --frames 0-9 -o a.gif\n\
                //\n";
    let params = vec!["show".to_string(), "gap".to_string(), "spread".to_string()];
    let all: Vec<Vec<String>> = try_items(text)
        .iter()
        .flat_map(|i| item_variants(i, &params).unwrap())
        .collect();
    let want: Vec<Vec<&str>> = vec![
        vec!["--depth-bits", "8"],
        vec!["--depth-bits", "11"],
        vec!["--set", "show=1"],
        vec!["--set", "gap=0.003", "--depth-bits", "12"],
        vec!["--set", "gap=0.003", "--depth-bits", "14"],
        vec!["--mesh", "$X/spot.obj", "--eye", "1,2,3"],
        vec!["--filter", "nearest"],
        vec!["--filter", "bicubic"],
        vec!["--set", "spread=0"],
    ];
    assert_eq!(all, want);
    assert!(item_variants("--frobnicate 3", &params).is_err());
}

/// Each lesson's Try variants, rendered against the lesson as it opens: every one must
/// change the picture (a lesson with screen passes is looked at after nine frames).
#[test]
fn every_try_line_changes_the_picture() {
    if common::gpu().is_none() {
        return;
    }
    let corpus = std::env::var("RASTERTOY_MESH_CORPUS").ok();
    let (mut checked, mut skipped, mut still) = (0, Vec::new(), Vec::new());
    for (shader, text, params) in lessons() {
        let stateful = text.contains("fn buffer_") || text.contains("--channel") || text.contains("mainImage");
        let frames: &[&str] = if stateful { &["--frames", "8-8"] } else { &[] };
        let stem = shader.trim_start_matches("playground/").replace(['.', '/'], "-");
        let default = render(&format!("try-{stem}-default"), &shader, frames).into_raw();
        for item in try_items(&text) {
            let variants = item_variants(&item, &params).unwrap_or_else(|e| panic!("{shader}: {e} in {item:?}"));
            for (k, v) in variants.into_iter().enumerate() {
                let mut args: Vec<String> = v.clone();
                if args.iter().any(|a| a.contains("$RASTERTOY_MESH_CORPUS")) {
                    let Some(c) = &corpus else {
                        skipped.push(format!("{shader}: {v:?} (RASTERTOY_MESH_CORPUS is not set)"));
                        continue;
                    };
                    args = args.iter().map(|a| a.replace("$RASTERTOY_MESH_CORPUS", c)).collect();
                }
                let mut all: Vec<&str> = args.iter().map(String::as_str).collect();
                all.extend_from_slice(frames);
                let name = format!("try-{stem}-{checked}-{k}");
                if render(&name, &shader, &all).into_raw() == default {
                    still.push(format!("{shader}: {}", v.join(" ")));
                }
                checked += 1;
            }
        }
    }
    eprintln!("{checked} Try variants rendered; skipped: {skipped:?}");
    assert!(checked >= 50, "only {checked} Try variants found");
    assert!(
        still.is_empty(),
        "Try variants that change nothing:\n{}",
        still.join("\n")
    );
}
