//! `rastertoy test`: the render tests of a folder of shaders against their goldens,
//! with bless, report.html, JUnit XML, filters and shards (the library's
//! `rastertoy::testing` does the work).

use rastertoy::process::{Alarm, Watchdog};
use rastertoy::shard::{self, Shard};
use rastertoy::testing::report::{self, Run};
use rastertoy::testing::{suite, Bless, Case, CaseResult, Runner, TolerancePatch, Verdict};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::{Arc, Mutex};

#[derive(clap::Args)]
#[command(
    after_long_help = "Exit status: 0 when every case passes, 1 when any fails, 2 on usage or setup errors \
    (a bad manifest, no adapter).\n\nA case is each *.wgsl file under DIR that defines fn fragment (hidden folders, \
    target/, golden/ and the output folder skipped; #included helpers are not cases), named by its path without \
    .wgsl, rendered with its `// rastertoy:` lines, compared with DIR/golden/<name>.png. DIR/rastertoy-test.toml may \
    add cases (docs/testing.md). RASTERTOY_BLESS=1 or =all blesses as --bless does."
)]
pub struct TestArgs {
    /// The suite's folder
    #[arg(default_value = ".")]
    pub dir: PathBuf,
    /// Where the failure files (<name>.actual.png, .diff.png, .expected.png) and report.html go [default: DIR/.rastertoy-test]
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Write goldens: --bless writes the missing and failing ones, --bless=all rewrites every one
    #[arg(long, value_enum, num_args = 0..=1, require_equals = true, default_missing_value = "failing", value_name = "WHICH")]
    pub bless: Option<Bless>,
    /// Per-channel difference (0-255) that still counts as equal, for every case [default: the case's, else 0]
    #[arg(long, value_name = "N")]
    pub tolerance: Option<u8>,
    /// Pixels allowed past the tolerance, for every case [default: the case's, else 0]
    #[arg(long, value_name = "N")]
    pub max_pixels: Option<u64>,
    /// Judge by FLIP instead: the largest mean FLIP error (0-1), for every case
    #[arg(long, value_name = "E", value_parser = parse_flip)]
    pub flip_mean: Option<f32>,
    /// Judge by FLIP instead: P:E, the largest FLIP error E at percentile P, e.g. 99:0.1
    #[arg(long, value_name = "P:E", value_parser = parse_percentile)]
    pub flip_percentile: Option<(f32, f32)>,
    /// Also write JUnit XML here (one testcase per case)
    #[arg(long, value_name = "FILE")]
    pub junit: Option<PathBuf>,
    /// Run the M-th of N shards (from 1); a case's shard is a hash of its name. Without it,
    /// a Slurm job array (SLURM_ARRAY_TASK_ID, _COUNT, _MIN) or a Kubernetes Indexed Job
    /// (JOB_COMPLETION_INDEX with --shard-count) picks the shard
    #[arg(long, value_name = "M/N", value_parser = Shard::parse)]
    pub shard: Option<Shard>,
    /// The number of shards, with JOB_COMPLETION_INDEX (or to override SLURM_ARRAY_TASK_COUNT)
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    pub shard_count: Option<u32>,
    /// Print the selected case names, one per line, and render nothing
    #[arg(long)]
    pub list: bool,
    /// Run only the cases whose name contains this
    #[arg(long, value_name = "SUBSTRING")]
    pub filter: Option<String>,
    /// With --filter: the name must equal it
    #[arg(long, requires = "filter")]
    pub exact: bool,
    /// Give up on a case that takes this many seconds to render (naming it; the report
    /// and JUnit are still written); 0 for no limit
    #[arg(long, default_value_t = 300.0, value_name = "SECONDS")]
    pub timeout: f64,
}

fn parse_flip(s: &str) -> Result<f32, String> {
    let e: f32 = s.parse().map_err(|_| format!("{s:?} is not a FLIP error"))?;
    if !(0.0..=1.0).contains(&e) {
        return Err("a FLIP error is between 0 and 1".into());
    }
    Ok(e)
}

fn parse_percentile(s: &str) -> Result<(f32, f32), String> {
    let (p, e) = s.split_once(':').ok_or("expected P:E, like 99:0.1")?;
    let p: f32 = p.parse().map_err(|_| format!("{p:?} is not a percentile"))?;
    let e: f32 = e.parse().map_err(|_| format!("{e:?} is not a FLIP error"))?;
    if !(0.0..=100.0).contains(&p) || !(0.0..=1.0).contains(&e) {
        return Err("P is 0..100 and E is 0..1".into());
    }
    Ok((p, e))
}

/// A word as a POSIX shell would need it.
fn shell_word(w: &str) -> String {
    if !w.is_empty() && w.chars().all(|c| c.is_ascii_alphanumeric() || "_./-:=+,@%".contains(c)) {
        w.to_string()
    } else {
        format!("'{}'", w.replace('\'', r"'\''"))
    }
}

fn usage(message: impl std::fmt::Display) -> ExitCode {
    eprintln!("error: {message}");
    ExitCode::from(2)
}

/// The cases to run: the filter, then the shard (said on stderr).
fn select(args: &TestArgs, cases: Vec<Case>) -> Result<(Vec<Case>, String, usize), String> {
    let mut cases: Vec<Case> = match &args.filter {
        Some(f) if args.exact => cases.into_iter().filter(|c| &c.name == f).collect(),
        Some(f) => cases.into_iter().filter(|c| c.name.contains(f.as_str())).collect(),
        None => cases,
    };
    let filtered = cases.len();
    let shard = match args.shard {
        Some(s) => Some((s, "--shard".to_string())),
        None => shard::from_env(|k| std::env::var(k).ok(), args.shard_count).map_err(|e| e.to_string())?,
    };
    let mut selection = String::new();
    if let Some((s, from)) = shard {
        let before = cases.len();
        cases.retain(|c| s.holds(&c.name));
        selection = format!("shard {} (from {from})", s.label());
        eprintln!("{selection}: {} of {before} cases", cases.len());
        if cases.is_empty() && before > 0 {
            // a case's shard is a hash of its name, so that a new case moves no other: with
            // few cases a shard may hold none while the others hold them all, and a job
            // array of correct tasks must not fail for it. Said, so that it is not silent.
            eprintln!(
                "note: shard {} holds none of the {before} cases (a case's shard is a hash of its name); the other \
                 shards hold them all",
                s.label()
            );
        }
    }
    if let Some(f) = &args.filter {
        selection = format!(
            "{selection}{}filter {f:?}",
            if selection.is_empty() { "" } else { ", " }
        );
    }
    Ok((cases, selection, filtered))
}

pub fn test(args: TestArgs) -> ExitCode {
    let dir = args.dir.clone();
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| suite::under(&dir, Path::new(suite::OUT_DIR)));
    let all = match suite::load(&dir, &out) {
        Ok(c) => c,
        Err(e) => return usage(e),
    };
    let total = all.len();
    let orphans = orphan_goldens(&dir, &all);
    let (cases, selection, filtered) = match select(&args, all) {
        Ok(s) => s,
        Err(e) => return usage(e),
    };
    if args.list {
        for c in &cases {
            println!("{}", c.name);
        }
        return ExitCode::SUCCESS;
    }
    if filtered == 0 && args.filter.is_some() && total > 0 {
        return usage(format!(
            "--filter {:?}{} selects none of the {total} cases (--list shows them)",
            args.filter.as_deref().unwrap_or_default(),
            if args.exact { " --exact" } else { "" }
        ));
    }
    if total == 0 {
        return usage(format!(
            "no cases in {}: no *.wgsl file there defines fn fragment, there is no GLSL *.frag, and there is no {} (see rastertoy test --help)",
            dir.display(),
            suite::MANIFEST
        ));
    }
    if !(args.timeout >= 0.0) {
        return usage("--timeout is in seconds, 0 or more");
    }
    if let Err(e) = check_outputs(&dir, &out, args.junit.as_deref(), &cases) {
        return usage(e);
    }
    let bless = match args.bless {
        Some(b) => b,
        None => match Bless::from_env() {
            Ok(b) => b,
            Err(e) => return usage(e),
        },
    };
    let mut runner = match Runner::new(&out) {
        Ok(r) => r,
        Err(e) => return usage(format!("no adapter to render on: {e}")),
    };
    runner.bless = bless;
    runner.overrides = TolerancePatch {
        channel: args.tolerance,
        max_pixels: args.max_pixels,
        flip_mean: args.flip_mean,
        flip_percentile: args.flip_percentile,
    };
    let dir_word = shell_word(&dir.display().to_string());
    runner.bless_command = Box::new(move |c: &Case| {
        format!(
            "rastertoy test {dir_word} --filter {} --exact --bless",
            shell_word(&c.name)
        )
    });
    let adapter = runner.adapter();
    eprintln!(
        "running {} on {} ({}, {})",
        rastertoy::plural(cases.len() as u64, "case"),
        adapter.name,
        adapter.backend,
        adapter.driver
    );
    let start = std::time::Instant::now();
    let results: Arc<Mutex<Vec<CaseResult>>> = Arc::default();
    let finish = {
        let (results, adapter, dir, out, junit, selection) = (
            results.clone(),
            adapter.clone(),
            dir.clone(),
            out.clone(),
            args.junit.clone(),
            selection.clone(),
        );
        move |extra: Option<CaseResult>| -> (usize, usize, bool) {
            let mut list = results.lock().unwrap_or_else(|e| e.into_inner()).clone();
            list.extend(extra);
            let run = Run {
                adapter: &adapter,
                results: &list,
                dir: &dir,
                selection: selection.clone(),
                seconds: start.elapsed().as_secs_f64(),
            };
            let written = write_outputs(&run, &out, junit.as_deref());
            (run.failed(), list.len(), written)
        }
    };
    let finish = Arc::new(finish);
    let current = watchdog(args.timeout, finish.clone());
    let bar = std::io::stderr().is_terminal().then(|| {
        let b = indicatif::ProgressBar::new(cases.len() as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template("{bar:30.cyan/blue} {pos}/{len} {elapsed} {msg}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    });
    for case in &cases {
        current.set((case.name.clone(), case.shader.clone()));
        if let Some(b) = &bar {
            b.set_message(case.name.clone());
        }
        let r = runner.run(case);
        let line = case_line(&r);
        match &bar {
            Some(b) => {
                if r.verdict != Verdict::Passed {
                    b.println(line);
                }
                b.inc(1);
            }
            None => eprintln!("{line}"),
        }
        results.lock().unwrap_or_else(|e| e.into_inner()).push(r);
    }
    current.clear();
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let list = results.lock().unwrap_or_else(|e| e.into_inner()).clone();
    for r in list.iter().filter(|r| r.failed()) {
        eprintln!("\n---- {} ----\n{}", r.name, r.message);
    }
    let (failed, ran, written) = finish(None);
    let blessed = list.iter().filter(|r| matches!(r.verdict, Verdict::Blessed(_))).count();
    let (builds, hits) = runner.cache_counts();
    eprintln!(
        "\n{} passed, {failed} failed{} of {ran} in {:.1} s (shader pipelines built {builds}, reused {hits})",
        ran - failed - blessed,
        if blessed > 0 {
            format!(", {blessed} blessed")
        } else {
            String::new()
        },
        start.elapsed().as_secs_f64()
    );
    if selection.is_empty() && !orphans.is_empty() {
        eprintln!(
            "note: no case has these images of {}/ as its golden (renamed or removed cases?): {}",
            suite::under(&dir, Path::new(suite::GOLDEN_DIR)).display(),
            orphans.join(", ")
        );
    }
    if !written {
        eprintln!("the reports above could not be written: exit status 2");
        return ExitCode::from(2);
    }
    if failed > 0 {
        eprintln!("report: {}", out.join("report.html").display());
        if failed > 1 {
            eprintln!(
                "to bless every failing case: rastertoy test {} --bless",
                shell_word(&dir.display().to_string())
            );
        }
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}

/// The PNGs under the suite's golden folder that no case has as its golden.
fn orphan_goldens(dir: &Path, cases: &[Case]) -> Vec<String> {
    let root = suite::under(dir, Path::new(suite::GOLDEN_DIR));
    let owned: std::collections::BTreeSet<PathBuf> = cases.iter().map(|c| c.golden.clone()).collect();
    let mut found = Vec::new();
    let mut stack = vec![root.clone()];
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else { continue };
        for e in entries.flatten() {
            let p = e.path();
            match e.file_type() {
                Ok(t) if t.is_dir() => stack.push(p),
                Ok(_) if p.extension().is_some_and(|x| x == "png") && !owned.contains(&p) => {
                    found.push(p.strip_prefix(&root).unwrap_or(&p).display().to_string());
                }
                _ => {}
            }
        }
    }
    found.sort();
    found
}

/// One line for a finished case.
fn case_line(r: &CaseResult) -> String {
    let first = r.message.lines().next().unwrap_or_default();
    match r.verdict {
        Verdict::Passed => format!("ok       {} ({:.2} s)", r.name, r.seconds),
        Verdict::Blessed(was) => format!(
            "blessed  {} -> {}{}",
            r.name,
            r.golden.display(),
            if was.is_some() {
                format!(
                    " ({})",
                    report::verdict_word(r.verdict)
                        .trim_start_matches("blessed ")
                        .trim_matches(['(', ')'])
                )
            } else {
                String::new()
            }
        ),
        Verdict::Failed(_) => format!("FAILED   {}: {first}", r.name),
    }
}

/// Where the run will write, checked before it renders: the output folder apart from
/// every golden folder (a passing case deletes, a failing one writes, its
/// `<name>.actual/.diff/.expected.png` there), made and writable, and the reports only
/// where nothing else than an earlier report is.
fn check_outputs(dir: &Path, out: &Path, junit: Option<&Path>, cases: &[Case]) -> Result<(), String> {
    let place = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| std::path::absolute(p).unwrap_or(p.into()));
    let golden = suite::under(dir, Path::new(suite::GOLDEN_DIR));
    let mut roots: Vec<PathBuf> = cases.iter().map(|c| c.golden_root()).collect();
    roots.push(golden);
    roots.sort();
    roots.dedup();
    let o = place(out);
    for g in &roots {
        let g = place(g);
        if o.starts_with(&g) || g.starts_with(&o) {
            return Err(format!(
                "--out {} overlaps the goldens' folder {}: its failure files would replace goldens, and a passing \
                 case would delete them; give an output folder of its own",
                out.display(),
                g.display()
            ));
        }
    }
    std::fs::create_dir_all(out).map_err(|e| format!("cannot make the output folder {}: {e}", out.display()))?;
    report::replaceable(&out.join("report.html"), report::ReportKind::Html).map_err(|e| e.to_string())?;
    if let Some(j) = junit {
        report::replaceable(j, report::ReportKind::Junit).map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// Writes report.html and the JUnit XML; false when one could not be written (said).
fn write_outputs(run: &Run, out: &Path, junit: Option<&Path>) -> bool {
    let mut ok = true;
    if let Err(e) = report::write_html(run, out) {
        eprintln!("error: {e}");
        ok = false;
    }
    if let Some(j) = junit {
        if let Err(e) = report::write_text(j, &report::junit(run)) {
            eprintln!("error: {e}");
            ok = false;
        }
    }
    ok
}

/// Ends the run when one case has rendered for `timeout` seconds (0: never): the case
/// fails with a message that names it, the report and JUnit are written, and the
/// process exits 1 without waiting for the GPU (a driver may be stuck in the shader).
fn watchdog<F>(timeout: f64, finish: Arc<F>) -> Watchdog<(String, PathBuf)>
where
    F: Fn(Option<CaseResult>) -> (usize, usize, bool) + Send + Sync + 'static,
{
    Watchdog::start(timeout, move |alarm: Alarm<'_, (String, PathBuf)>| {
        let Alarm::Timeout((name, shader), took) = alarm else {
            return;
        };
        let message = format!(
            "the case ran past --timeout {timeout} s and was stopped; the cases after it did not run (a software \
             driver can take minutes over a long loop or a large private array: --timeout 0 waits for ever)"
        );
        eprintln!("FAILED   {name}: {message}");
        let r = CaseResult {
            name: name.clone(),
            golden: PathBuf::new(),
            shader: shader.clone(),
            verdict: Verdict::Failed(rastertoy::testing::Failure::Render),
            message,
            tolerance: Default::default(),
            comparison: None,
            expected_file: None,
            actual_file: None,
            diff_file: None,
            bless_command: String::new(),
            seconds: took.as_secs_f64(),
        };
        finish(Some(r));
        rastertoy::process::exit_now(1)
    })
}
