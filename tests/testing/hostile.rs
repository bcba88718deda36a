//! `rastertoy test` on a bad day: an output folder among the goldens, reports that would
//! replace other files or cannot be written, folders that are links out of the suite,
//! shader files no case can be named after, a manifest of 100 000 cases, a thousand
//! shaders' pipelines, a shard that holds nothing.

use super::*;

/// A suite of one case with its golden blessed.
fn blessed(name: &str) -> PathBuf {
    let dir = suite(name);
    write(&dir, "flat.wgsl", FLAT);
    let o = test_in(&dir, &["--bless"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    dir
}

#[test]
fn an_output_folder_among_the_goldens_is_refused() {
    if gpu().is_none() {
        return;
    }
    let dir = blessed("out-in-goldens");
    // another case's golden, named like a failure file
    write(&dir, "golden/other.actual.png", "not really a png");
    for out in ["golden", "golden/sub", "."] {
        let o = test_in(&dir, &["--out", out]);
        assert_eq!(code(&o), 2, "--out {out}: {}", stderr(&o));
        assert!(stderr(&o).contains("overlaps the goldens' folder"), "{}", stderr(&o));
    }
    assert!(dir.join("golden/other.actual.png").is_file());
    assert!(dir.join("golden/flat.png").is_file());
}

#[test]
fn reports_replace_only_reports_and_one_that_cannot_be_written_fails_the_run() {
    if gpu().is_none() {
        return;
    }
    let dir = blessed("reports");
    // --junit naming the shader, or the golden: refused, both kept
    for victim in ["flat.wgsl", "golden/flat.png"] {
        let before = std::fs::read(dir.join(victim)).unwrap();
        let o = test_in(&dir, &["--junit", victim]);
        assert_eq!(code(&o), 2, "{victim}: {}", stderr(&o));
        assert!(stderr(&o).contains("is not a JUnit report"), "{}", stderr(&o));
        assert_eq!(
            std::fs::read(dir.join(victim)).unwrap(),
            before,
            "{victim} was replaced"
        );
    }
    // an earlier run's JUnit is a report: replaced
    let o = test_in(&dir, &["--junit", "junit.xml"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let o = test_in(&dir, &["--junit", "junit.xml"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    // report.html in the output folder that is not a report
    write(&dir, "out/report.html", "<p>my own notes</p>\n");
    let o = test_in(&dir, &["--out", "out"]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(stderr(&o).contains("is not a report.html"), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(dir.join("out/report.html")).unwrap(),
        "<p>my own notes</p>\n"
    );
    // a JUnit that cannot be written (its folder is a file): the run fails, though every case passed
    let o = test_in(&dir, &["--junit", "flat.wgsl/junit.xml"]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(stderr(&o).contains("could not write"), "{}", stderr(&o));
}

#[cfg(unix)]
#[test]
fn folders_that_link_out_of_the_suite_are_never_written_through() {
    if gpu().is_none() {
        return;
    }
    let dir = suite("links");
    let elsewhere = suite("links-elsewhere");
    write(&dir, "lights/flat.wgsl", FLAT);
    std::fs::create_dir_all(dir.join("golden")).unwrap();
    std::os::unix::fs::symlink(&elsewhere, dir.join("golden/lights")).unwrap();
    let o = test_in(&dir, &["--bless"]);
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    assert!(stderr(&o).contains("is a symbolic link"), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_dir(&elsewhere).unwrap().count(),
        0,
        "bless wrote outside the suite"
    );
    // the failure files' folder too
    std::fs::remove_file(dir.join("golden/lights")).unwrap();
    std::fs::create_dir_all(dir.join(".rastertoy-test")).unwrap();
    std::os::unix::fs::symlink(&elsewhere, dir.join(".rastertoy-test/lights")).unwrap();
    let o = test_in(&dir, &[]);
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    assert_eq!(
        std::fs::read_dir(&elsewhere).unwrap().count(),
        0,
        "failure files went outside the suite"
    );
}

#[test]
fn shader_files_no_case_can_be_named_after_are_said() {
    let dir = suite("names");
    write(&dir, "fine.wgsl", FLAT);
    write(&dir, "odd:name.wgsl", FLAT);
    let o = test_in(&dir, &["--list"]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(
        stderr(&o).contains("odd:name.wgsl") && stderr(&o).contains("is not a case name"),
        "{}",
        stderr(&o)
    );
    // named in the manifest, it is a case like any other
    write(
        &dir,
        "rastertoy-test.toml",
        "[[case]]\nname = \"odd\"\nshader = \"odd:name.wgsl\"\n",
    );
    let o = test_in(&dir, &["--list"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert_eq!(stdout(&o).lines().collect::<Vec<_>>(), ["fine", "odd"]);
    #[cfg(unix)]
    {
        use std::os::unix::ffi::OsStrExt;
        let dir = suite("names-bytes");
        for bytes in [&b"a\xff.wgsl"[..], &b"a\xfe.wgsl"[..]] {
            std::fs::write(dir.join(std::ffi::OsStr::from_bytes(bytes)), FLAT).unwrap();
        }
        let o = test_in(&dir, &["--list"]);
        assert_eq!(code(&o), 2, "{}", stderr(&o));
        assert!(stderr(&o).contains("not a UTF-8 file name"), "{}", stderr(&o));
        assert!(!stderr(&o).contains("manifest"), "{}", stderr(&o));
    }
}

/// A manifest of 100 000 cases lists in seconds: each case's place in the file comes
/// from a line index, not a scan of the text before it (quadratic: minutes).
#[test]
fn a_manifest_of_a_hundred_thousand_cases_lists_in_seconds() {
    let dir = suite("big-manifest");
    write(&dir, "flat.wgsl", FLAT);
    let mut m = String::from("discover = false\n");
    for k in 0..100_000 {
        m.push_str(&format!("[[case]]\nname = \"c{k}\"\nshader = \"flat.wgsl\"\n"));
    }
    write(&dir, "rastertoy-test.toml", &m);
    let t = std::time::Instant::now();
    let o = test_in(&dir, &["--list"]);
    let took = t.elapsed();
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert_eq!(stdout(&o).lines().count(), 100_000);
    // linear: a few seconds on a slow machine; the quadratic scan took minutes
    assert!(took < std::time::Duration::from_secs(60), "{took:?}");
}

/// The runner keeps the pipelines of the shaders used last, not of every one: a run of
/// many shaders holds at most its capacity, and a case whose pipelines were dropped
/// renders the same when it comes back.
#[test]
fn the_pipeline_cache_is_bounded() {
    let Some(gpu) = gpu() else { return };
    let dir = suite("cache");
    let mut runner = rastertoy::testing::Runner::with_gpu(gpu, dir.join(".rastertoy-test"));
    runner.set_cache_capacity(2);
    let mut first = None;
    for k in 0..5 {
        let shader = dir.join(format!("s{k}.wgsl"));
        std::fs::write(
            &shader,
            format!("// rastertoy: --size 16x12\nfn fragment(in: Fragment) -> vec4<f32> {{ return vec4<f32>({k}.0 / 8.0, 0.5, 0.5, 1.0); }}\n"),
        )
        .unwrap();
        let case = rastertoy::testing::Case::new(format!("s{k}"), &shader);
        let image = runner.render(&case).unwrap_or_else(|e| panic!("{e}"));
        first.get_or_insert(image);
        assert!(runner.cache_kept() <= 2, "{} kept", runner.cache_kept());
    }
    let (builds, _) = runner.cache_counts();
    assert_eq!(builds, 5);
    let again = runner
        .render(&rastertoy::testing::Case::new("s0", dir.join("s0.wgsl")))
        .unwrap();
    assert_eq!(runner.cache_counts().0, 6, "s0 was dropped and is built again");
    assert_eq!(Some(again), first);
}

/// A shard that holds none of the cases (a case's shard is a hash of its name) says so,
/// and exits 0 only with nothing skipped: its cases are all in the other shards.
#[test]
fn a_shard_that_holds_no_case_says_so() {
    let dir = suite("empty-shard");
    write(&dir, "flat.wgsl", FLAT);
    let listed: Vec<(u32, Output)> = (1..=8)
        .map(|m| (m, test_in(&dir, &["--list", "--shard", &format!("{m}/8")])))
        .collect();
    let holding: Vec<u32> = listed
        .iter()
        .filter(|(_, o)| stdout(o).contains("flat"))
        .map(|(m, _)| *m)
        .collect();
    assert_eq!(holding.len(), 1, "the case is in one shard: {holding:?}");
    for (m, o) in &listed {
        assert_eq!(code(o), 0, "{}", stderr(o));
        if !holding.contains(m) {
            assert!(stderr(o).contains("holds none of the 1 cases"), "{}", stderr(o));
        }
    }
}
