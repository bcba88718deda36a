//! A suite from its first run to its failures, bless, tolerances, shards, setup errors,
//! shared pipelines and timeouts.

use super::*;

#[test]
fn a_fresh_folder_fails_on_missing_goldens_passes_after_bless_and_fails_with_its_files_after_a_change() {
    if gpu().is_none() {
        return;
    }
    let dir = suite("fresh");
    write(&dir, "red.wgsl", "// rastertoy: --size 48x32\nfn fragment(in: Fragment) -> vec4<f32> {\n    return vec4<f32>(0.8, 0.1, 0.1, 1.0) * max(in.normal.z, 0.2);\n}\n");
    write(&dir, "lights/phong.wgsl", "// rastertoy: --size 40x40 --mesh builtin:cube\n#include \"../common/tint.wgsl\"\nfn fragment(in: Fragment) -> vec4<f32> {\n    return vec4<f32>(tint() * (0.5 + 0.5 * normalize(in.normal)), 1.0);\n}\n");
    write(
        &dir,
        "common/tint.wgsl",
        "fn tint() -> vec3<f32> { return vec3<f32>(1.0, 0.9, 0.7); }\n",
    );
    write(&dir, "uv.wgsl", "// rastertoy: --size 32x32 --mesh builtin:plane\nfn fragment(in: Fragment) -> vec4<f32> {\n    return vec4<f32>(in.uv, 0.0, 1.0);\n}\n");
    // not cases: no fragment(), a hidden folder, target/
    write(
        &dir,
        "notes.wgsl",
        "// fn fragment(in: Fragment) in a comment only\nfn helper() -> f32 { return 1.0; }\n",
    );
    write(&dir, ".hidden/x.wgsl", FLAT);
    write(&dir, "target/y.wgsl", FLAT);

    let list = test_in(&dir, &["--list"]);
    assert_eq!(code(&list), 0, "{}", stderr(&list));
    assert_eq!(stdout(&list), "lights/phong\nred\nuv\n");

    let first = test_in(&dir, &[]);
    assert_eq!(code(&first), 1, "{}", stderr(&first));
    let e = stderr(&first);
    for name in ["red", "lights/phong", "uv"] {
        assert!(
            e.contains(&format!("there is no golden image golden/{name}.png yet")),
            "{e}"
        );
        assert!(
            e.contains(&format!("rastertoy test . --filter {name} --exact --bless")),
            "{e}"
        );
    }

    let bless = test_in(&dir, &["--bless"]);
    assert_eq!(code(&bless), 0, "{}", stderr(&bless));
    for name in ["red", "lights/phong", "uv"] {
        assert!(dir.join(format!("golden/{name}.png")).is_file(), "{name}");
        assert!(
            stderr(&bless).contains(&format!("blessed  {name} -> golden/{name}.png")),
            "{}",
            stderr(&bless)
        );
    }
    let again = test_in(&dir, &[]);
    assert_eq!(code(&again), 0, "{}", stderr(&again));
    assert!(stderr(&again).contains("3 passed, 0 failed of 3"), "{}", stderr(&again));
    assert!(!stderr(&again).contains("no case has"), "{}", stderr(&again));
    // a golden whose case is gone is pointed out, and fails nothing
    std::fs::copy(dir.join("golden/red.png"), dir.join("golden/old-name.png")).unwrap();
    let orphan = test_in(&dir, &[]);
    assert_eq!(code(&orphan), 0, "{}", stderr(&orphan));
    assert!(
        stderr(&orphan).contains("as its golden (renamed or removed cases?): old-name.png"),
        "{}",
        stderr(&orphan)
    );

    // one shader's colour changes, through its include
    write(
        &dir,
        "common/tint.wgsl",
        "fn tint() -> vec3<f32> { return vec3<f32>(1.0, 0.5, 0.7); }\n",
    );
    let changed = test_in(&dir, &["--junit", "junit.xml"]);
    assert_eq!(code(&changed), 1, "{}", stderr(&changed));
    let out = dir.join(".rastertoy-test");
    for kind in ["actual", "diff", "expected"] {
        let f = out.join(format!("lights/phong.{kind}.png"));
        let img = image::open(&f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        assert_eq!(img.width(), 40);
    }
    assert!(
        !out.join("red.actual.png").exists(),
        "a passing case leaves no failure files"
    );
    let report = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(
        report.contains("lights/phong") && report.contains("lights/phong.diff.png"),
        "{report}"
    );
    assert!(report.contains("rastertoy test . --filter lights/phong --exact --bless"));
    assert!(
        report.contains("llvmpipe") || report.contains("adapter <b>"),
        "the report names the adapter"
    );
    assert!(
        !report.contains("<section id=\"red\""),
        "passing cases are not failures"
    );
    let junit = std::fs::read_to_string(dir.join("junit.xml")).unwrap();
    let doc = roxmltree::Document::parse(&junit).expect("JUnit XML parses");
    let suite_node = doc.descendants().find(|n| n.has_tag_name("testsuite")).unwrap();
    assert_eq!(suite_node.attribute("tests"), Some("3"));
    assert_eq!(suite_node.attribute("failures"), Some("1"));
    let cases: Vec<_> = doc.descendants().filter(|n| n.has_tag_name("testcase")).collect();
    assert_eq!(cases.len(), 3);
    let failed: Vec<_> = cases
        .iter()
        .filter(|c| c.children().any(|k| k.has_tag_name("failure")))
        .map(|c| c.attribute("name").unwrap())
        .collect();
    assert_eq!(failed, ["lights/phong"]);
    let message = cases
        .iter()
        .flat_map(|c| c.children())
        .find(|k| k.has_tag_name("failure"))
        .and_then(|f| f.attribute("message"))
        .unwrap();
    assert!(message.contains("differ by more than 0"), "{message}");
    let props: Vec<_> = doc.descendants().filter(|n| n.has_tag_name("property")).collect();
    assert!(props.iter().any(|p| p.attribute("name") == Some("adapter")));
}

#[test]
fn one_step_in_one_channel_passes_at_tolerance_one_and_fails_at_zero() {
    if gpu().is_none() {
        return;
    }
    let dir = suite("one-step");
    write(&dir, "flat.wgsl", FLAT);
    let bless = test_in(&dir, &["--bless"]);
    assert_eq!(code(&bless), 0, "{}", stderr(&bless));
    let golden = image::open(dir.join("golden/flat.png")).unwrap().to_rgba8();
    // the case now renders green 101 instead of 100
    write(
        &dir,
        "rastertoy-test.toml",
        "[[case]]\nname = \"flat\"\nshader = \"flat.wgsl\"\nargs = \"--set g=101\"\n",
    );
    let exact = test_in(&dir, &[]);
    assert_eq!(code(&exact), 1, "{}", stderr(&exact));
    let actual = image::open(dir.join(".rastertoy-test/flat.actual.png"))
        .unwrap()
        .to_rgba8();
    let steps: Vec<i32> = golden
        .pixels()
        .zip(actual.pixels())
        .filter(|(a, b)| a != b)
        .map(|(a, b)| b.0[1] as i32 - a.0[1] as i32)
        .collect();
    assert!(
        !steps.is_empty() && steps.iter().all(|&d| d == 1),
        "one step in green: {steps:?}"
    );
    assert!(
        stderr(&exact).contains("changed by the same amount (+1 in green)"),
        "{}",
        stderr(&exact)
    );
    let loose = test_in(&dir, &["--tolerance", "1"]);
    assert_eq!(code(&loose), 0, "{}", stderr(&loose));
    // a budget of pixels: all the changed ones, or one fewer
    let n = steps.len().to_string();
    let fewer = (steps.len() - 1).to_string();
    assert_eq!(code(&test_in(&dir, &["--max-pixels", &n])), 0);
    assert_eq!(code(&test_in(&dir, &["--max-pixels", &fewer])), 1);
    // FLIP judges when asked: a one-step change is far below a mean of 0.05
    assert_eq!(code(&test_in(&dir, &["--flip-mean", "0.05"])), 0);
    assert_eq!(code(&test_in(&dir, &["--flip-mean", "0"])), 1);

    // per adapter: the tolerance widens only where the name matches
    let adapter = gpu().unwrap().info.name.clone();
    let piece: String = adapter.chars().take(6).collect();
    for (contains, expect) in [(piece.as_str(), 0), ("no-such-adapter", 1)] {
        write(
            &dir,
            "rastertoy-test.toml",
            &format!(
                "[[case]]\nname = \"flat\"\nshader = \"flat.wgsl\"\nargs = [\"--set\", \"g=101\"]\n[[case.adapter]]\ncontains = {contains:?}\ntolerance = 1\n"
            ),
        );
        let o = test_in(&dir, &[]);
        assert_eq!(code(&o), expect, "contains {contains:?} on {adapter}: {}", stderr(&o));
    }
}

#[test]
fn a_camera_moved_by_a_pixel_fails_and_is_named() {
    if gpu().is_none() {
        return;
    }
    let dir = suite("moved");
    write(&dir, "cube.wgsl", "// rastertoy: --size 64x64 --mesh builtin:cube --target 0,0,0 --fov 45\nfn fragment(in: Fragment) -> vec4<f32> {\n    return vec4<f32>(0.5 + 0.5 * normalize(in.normal), 1.0);\n}\n");
    write(
        &dir,
        "rastertoy-test.toml",
        "[[case]]\nname = \"cube\"\nshader = \"cube.wgsl\"\nargs = \"--eye 0.3,0.4,4\"\n",
    );
    assert_eq!(code(&test_in(&dir, &["--bless"])), 0);
    // one pixel at the target's distance: 2 d tan(fov / 2) / 64
    let d = (0.3f32 * 0.3 + 0.4 * 0.4 + 16.0).sqrt();
    let px = 2.0 * d * (22.5f32.to_radians()).tan() / 64.0;
    write(
        &dir,
        "rastertoy-test.toml",
        &format!(
            "[[case]]\nname = \"cube\"\nshader = \"cube.wgsl\"\nargs = \"--eye {},0.4,4 --target {},0,0\"\n",
            0.3 + px,
            px
        ),
    );
    let o = test_in(&dir, &[]);
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    assert!(
        stderr(&o).contains("px in x") && stderr(&o).contains("moved"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn corrupt_goldens_and_other_sizes_are_clear_errors() {
    if gpu().is_none() {
        return;
    }
    let dir = suite("corrupt");
    write(&dir, "flat.wgsl", FLAT);
    std::fs::create_dir_all(dir.join("golden")).unwrap();
    std::fs::write(dir.join("golden/flat.png"), b"\x89PNG\r\n\x1a\n truncated").unwrap();
    let o = test_in(&dir, &[]);
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    assert!(
        stderr(&o).contains("the golden golden/flat.png is not a readable PNG"),
        "{}",
        stderr(&o)
    );
    // the wrong size: the golden is 16x8, the render 32x24
    image::RgbaImage::new(16, 8).save(dir.join("golden/flat.png")).unwrap();
    let o = test_in(&dir, &[]);
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    assert!(
        stderr(&o).contains("the golden is 16x8, the render 32x24"),
        "{}",
        stderr(&o)
    );
    // bless replaces both kinds
    assert_eq!(code(&test_in(&dir, &["--bless"])), 0);
    assert_eq!(code(&test_in(&dir, &[])), 0);
}

#[test]
fn bless_writes_exactly_the_missing_and_failing_goldens_and_all_rewrites_every_one() {
    if gpu().is_none() {
        return;
    }
    let dir = suite("bless");
    for name in ["same", "missing", "changed"] {
        write(&dir, &format!("{name}.wgsl"), FLAT);
    }
    assert_eq!(code(&test_in(&dir, &["--bless"])), 0);
    std::fs::remove_file(dir.join("golden/missing.png")).unwrap();
    write(&dir, "changed.wgsl", &FLAT.replace("100.0 range", "140.0 range"));
    for name in ["same", "changed"] {
        age(&dir.join(format!("golden/{name}.png")));
    }
    let old = mtime(&dir.join("golden/same.png"));
    let o = test_in(&dir, &["--bless"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let said = stderr(&o);
    let blessed: Vec<&str> = said
        .lines()
        .filter(|l| l.starts_with("blessed"))
        .map(|l| l.split_whitespace().nth(1).unwrap())
        .collect();
    assert_eq!(blessed, ["changed", "missing"], "{}", stderr(&o));
    assert_eq!(
        mtime(&dir.join("golden/same.png")),
        old,
        "a passing golden is not rewritten"
    );
    assert_ne!(mtime(&dir.join("golden/changed.png")), old);
    assert!(dir.join("golden/missing.png").is_file());
    for name in ["same", "missing", "changed"] {
        age(&dir.join(format!("golden/{name}.png")));
    }
    let all = test_in(&dir, &["--bless=all"]);
    assert_eq!(code(&all), 0, "{}", stderr(&all));
    for name in ["same", "missing", "changed"] {
        assert_ne!(mtime(&dir.join(format!("golden/{name}.png"))), old, "{name} rewritten");
    }
    // RASTERTOY_BLESS does the same for the command
    std::fs::remove_file(dir.join("golden/same.png")).unwrap();
    let env = rastertoy_in(&dir, &["test"], &[("RASTERTOY_BLESS", "1")]);
    assert_eq!(code(&env), 0, "{}", stderr(&env));
    assert!(dir.join("golden/same.png").is_file());
    let bad = rastertoy_in(&dir, &["test"], &[("RASTERTOY_BLESS", "yes")]);
    assert_eq!(code(&bad), 2, "{}", stderr(&bad));
}

#[test]
fn shards_partition_the_listed_cases_and_a_new_case_moves_no_other() {
    let dir = suite("shards");
    let names: Vec<String> = (0..11).map(|i| format!("g{}/case{i}", i % 3)).collect();
    for n in &names {
        write(&dir, &format!("{n}.wgsl"), FLAT);
    }
    let list = |args: &[&str]| -> Vec<String> {
        let o = test_in(&dir, args);
        assert_eq!(code(&o), 0, "{args:?}: {}", stderr(&o));
        stdout(&o).lines().map(str::to_string).collect()
    };
    let mut all = list(&["--list"]);
    all.sort();
    let mut expected = names.clone();
    expected.sort();
    assert_eq!(all, expected);
    let mut before = Vec::new();
    for n in 1..=5 {
        let shards: Vec<Vec<String>> = (1..=n)
            .map(|m| list(&["--list", "--shard", &format!("{m}/{n}")]))
            .collect();
        let mut union: Vec<String> = shards.concat();
        union.sort();
        assert_eq!(union, expected, "N = {n}: the shards cover every case exactly once");
        before.push(shards);
    }
    write(&dir, "added/new.wgsl", FLAT);
    for n in 1..=5usize {
        for m in 1..=n {
            let now: Vec<String> = list(&["--list", "--shard", &format!("{m}/{n}")])
                .into_iter()
                .filter(|c| c != "added/new")
                .collect();
            assert_eq!(now, before[n - 1][m - 1], "shard {m}/{n} changed when a case was added");
        }
    }
    // job arrays: Slurm's task id from its minimum, Kubernetes' index with --shard-count
    let slurm = rastertoy_in(
        &dir,
        &["test", "--list"],
        &[
            ("SLURM_ARRAY_TASK_ID", "4"),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
            ("SLURM_ARRAY_TASK_MIN", "3"),
        ],
    );
    assert_eq!(stdout(&slurm), stdout(&test_in(&dir, &["--list", "--shard", "2/3"])));
    assert!(
        stderr(&slurm).contains("shard 2/3 (from SLURM_ARRAY_TASK_ID=4"),
        "{}",
        stderr(&slurm)
    );
    let k8s = rastertoy_in(
        &dir,
        &["test", "--list", "--shard-count", "3"],
        &[("JOB_COMPLETION_INDEX", "2")],
    );
    assert_eq!(stdout(&k8s), stdout(&test_in(&dir, &["--list", "--shard", "3/3"])));
    let no_count = rastertoy_in(&dir, &["test", "--list"], &[("JOB_COMPLETION_INDEX", "2")]);
    assert_eq!(code(&no_count), 2, "{}", stderr(&no_count));
    // filters
    assert_eq!(list(&["--list", "--filter", "g1/"]).len(), 4);
    assert_eq!(list(&["--list", "--filter", "g1/case1", "--exact"]), ["g1/case1"]);
}

#[test]
fn setup_errors_exit_2_with_the_place() {
    let dir = suite("setup");
    let o = test_in(&dir, &[]);
    assert_eq!(code(&o), 2, "an empty folder has no cases: {}", stderr(&o));
    assert!(stderr(&o).contains("no cases in ."), "{}", stderr(&o));
    write(&dir, "a.wgsl", FLAT);
    for (manifest, at, says) in [
        (
            "[[case]]\nname = \"x\"\nshader = \"nope.wgsl\"\n",
            "rastertoy-test.toml:3:10",
            "no shader file",
        ),
        (
            "[[case]]\nname = \"x\"\nshader = \"a.wgsl\"\ntolerence = 3\n",
            "rastertoy-test.toml:4:1",
            "unknown field `tolerence`",
        ),
        (
            "[[case]]\nname = \"x\"\nshader = \"a.wgsl\"\ntolerance = 256\n",
            "rastertoy-test.toml:4:13",
            "from 0 to 255",
        ),
        (
            "[[case]]\nname = \"x\"\nshader = \"a.wgsl\"\nargs = \"-o out.png\"\n",
            "rastertoy-test.toml:4:8",
            "unexpected argument '-o'",
        ),
        (
            "[[case]]\nname = \"x\"\nshader = \"a.wgsl\"\n[[case]]\nname = \"x\"\nshader = \"a.wgsl\"\n",
            "rastertoy-test.toml:5:8",
            "a second case named \"x\"",
        ),
        (
            "[[case]]\nname = \"../x\"\nshader = \"a.wgsl\"\n",
            "rastertoy-test.toml:2:8",
            "is not a case name",
        ),
        ("[[case]\nname = 1\n", "rastertoy-test.toml:1:", ""),
    ] {
        write(&dir, "rastertoy-test.toml", manifest);
        let o = test_in(&dir, &[]);
        assert_eq!(code(&o), 2, "{manifest}: {}", stderr(&o));
        assert!(
            stderr(&o).contains(at) && stderr(&o).contains(says),
            "{manifest}: {}",
            stderr(&o)
        );
    }
    std::fs::remove_file(dir.join("rastertoy-test.toml")).unwrap();
    // a filter that selects nothing is a mistake, not a pass
    let none = test_in(&dir, &["--filter", "no-such-case"]);
    assert_eq!(code(&none), 2, "{}", stderr(&none));
    assert!(
        stderr(&none).contains("selects none of the 1 cases"),
        "{}",
        stderr(&none)
    );
    let nan = test_in(&dir, &["--flip-mean", "nan"]);
    assert_eq!(code(&nan), 2, "{}", stderr(&nan));
    let bad_shard = test_in(&dir, &["--shard", "3/2"]);
    assert_eq!(code(&bad_shard), 2, "{}", stderr(&bad_shard));
    let no_adapter = rastertoy_in(&dir, &["test"], &[("WGPU_ADAPTER_NAME", "no-such-adapter-anywhere")]);
    assert_eq!(code(&no_adapter), 2, "{}", stderr(&no_adapter));
    assert!(stderr(&no_adapter).contains("no adapter"), "{}", stderr(&no_adapter));
}

#[test]
fn cases_of_one_shader_share_pipelines_and_equal_separate_renders() {
    if gpu().is_none() {
        return;
    }
    let dir = suite("cache");
    write(&dir, "tex.wgsl", "fn fragment(in: Fragment) -> vec4<f32> {\n    return vec4<f32>(sample_bilinear(tex0, in.uv).rgb * (0.3 + 0.7 * abs(in.normal.z)), 1.0);\n}\n");
    let cases: [(&str, &str); 4] = [
        ("checker", "--mesh builtin:plane --tex0 builtin:checker:4 --size 40x30"),
        ("default-tex", "--mesh builtin:plane --size 40x30"),
        ("cube", "--mesh builtin:cube --eye 2,2,3 --size 36x36"),
        ("sphere-gl", "--mesh builtin:sphere --size 30x40 --atomics 32"),
    ];
    let mut manifest = String::from("discover = false\n");
    std::fs::create_dir_all(dir.join("golden")).unwrap();
    for (name, args) in cases {
        manifest.push_str(&format!(
            "[[case]]\nname = {name:?}\nshader = \"tex.wgsl\"\nargs = {args:?}\n"
        ));
        // the golden comes from a separate `render` process
        let mut argv = vec!["render", "tex.wgsl", "-o"];
        let out = format!("golden/{name}.png");
        argv.push(&out);
        argv.extend(args.split_whitespace());
        let o = rastertoy_in(&dir, &argv, &[]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    write(&dir, "rastertoy-test.toml", &manifest);
    let o = test_in(&dir, &[]);
    assert_eq!(
        code(&o),
        0,
        "one process renders what four render processes did: {}",
        stderr(&o)
    );
    // 3 cases on the 64-bit path share one build; the 32-bit path has its own stages
    assert!(stderr(&o).contains("built 2, reused 2"), "{}", stderr(&o));
}

#[test]
fn a_case_past_its_timeout_is_named_and_the_report_is_written() {
    if gpu().is_none() {
        return;
    }
    let dir = suite("timeout");
    write(&dir, "a-quick.wgsl", FLAT);
    // 60 billion iterations over the image: a minute on this 2-core machine
    write(&dir, "slow.wgsl", "// rastertoy: --size 1024x1024\nfn fragment(in: Fragment) -> vec4<f32> {\n    var x = in.uv.x;\n    for (var i = 0u; i < 60000u; i++) {\n        x = fract(x * 1.0001 + sin(x));\n    }\n    return vec4<f32>(x, x, x, 1.0);\n}\n");
    // the machine timed first: the timeout is four times what the quick case's whole
    // run takes here (a second on a fast machine), so the quick case passes on a slow one
    let t0 = std::time::Instant::now();
    assert_eq!(code(&test_in(&dir, &["--bless", "--filter", "a-quick"])), 0);
    let timeout = (t0.elapsed().as_secs_f64() * 4.0).ceil().max(2.0) as u64;
    let start = std::time::Instant::now();
    let o = test_in(&dir, &["--timeout", &timeout.to_string(), "--junit", "j.xml"]);
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    assert!(
        start.elapsed().as_secs() < 60 + 4 * timeout,
        "took {:?} with --timeout {timeout}",
        start.elapsed()
    );
    assert!(
        stderr(&o).contains(&format!("slow: the case ran past --timeout {timeout} s")),
        "{}",
        stderr(&o)
    );
    assert!(!stderr(&o).contains("a-quick: the case ran past"), "{}", stderr(&o));
    let report = std::fs::read_to_string(dir.join(".rastertoy-test/report.html")).unwrap();
    assert!(report.contains("slow") && report.contains("a-quick"), "{report}");
    let junit = std::fs::read_to_string(dir.join("j.xml")).unwrap();
    let doc = roxmltree::Document::parse(&junit).unwrap();
    assert_eq!(doc.descendants().filter(|n| n.has_tag_name("testcase")).count(), 2);
}
