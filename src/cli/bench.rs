//! `rastertoy bench`: prints what the library's bench measures, scene by scene.

use anyhow::{bail, Context, Result};
use rastertoy::bench::{self, BenchConfig, ClockChoice, SceneResult, Timing};
use rastertoy::{Atomics, Gpu};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;

#[derive(clap::Args)]
pub struct BenchArgs {
    /// Timed frames per scene and path (after 3 warm-up frames)
    #[arg(long, default_value_t = 30)]
    pub frames: usize,
    /// Also write every figure as JSON to this file ('-' for stdout)
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Skip the triangle-count and resolution sweep
    #[arg(long)]
    pub no_sweep: bool,
    /// Skip the hot-reload latency row
    #[arg(long)]
    pub no_reload: bool,
    /// Also time the compute path with each optimisation switched off (same run, ratios)
    #[arg(long)]
    pub ablation: bool,
    /// What the frame times are read from
    #[arg(long, value_enum, default_value = "auto")]
    pub clock: ClockChoice,
    /// Only the scenes whose name contains this
    #[arg(long)]
    pub scene: Option<String>,
    /// Folder of the public test meshes (the Stanford bunny, spot) [default: $RASTERTOY_MESH_CORPUS;
    /// without either, those scenes are skipped]
    #[arg(long)]
    pub corpus: Option<PathBuf>,
    /// Visibility path
    #[arg(long, value_enum, default_value = "auto")]
    pub atomics: Atomics,
}

fn stages(t: &Timing) -> String {
    let s: Vec<String> = t.stages.iter().map(|(n, ms)| format!("{n} {ms:.2}")).collect();
    s.join(", ")
}

fn opt(v: Option<f64>, suffix: &str) -> String {
    v.map_or("-".into(), |v| format!("{v:.2}{suffix}"))
}

fn print_scene(r: &SceneResult) {
    let (c, h) = (&r.compute, r.hardware.as_ref());
    println!(
        "{:<11} {:>9} {:>10} {:>9} | {:>9.2} {:>8.2} {:>7.1} {:>7.1} | {:>9} {:>8} | {:>7} {:>8.2}",
        r.name,
        r.triangles,
        format!("{}x{}", r.size.0, r.size.1),
        "ms",
        c.median(),
        c.p95(),
        r.mtris_per_s(),
        r.mpixels_per_s(),
        opt(h.map(Timing::median), ""),
        opt(h.map(Timing::p95), ""),
        opt(r.ratio(), "x"),
        r.floor_ms
    );
    if c.staged {
        // each stage run alone: what the timestamps of a CPU adapter cannot tell
        let sum: f64 = c.stages.iter().map(|s| s.1).sum();
        println!(
            "{:<11}   compute stages (ms, wall clock, each stage run alone; together {sum:.2}): {}",
            "",
            stages(c)
        );
    } else {
        println!("{:<11}   compute stages (ms): {}", "", stages(c));
    }
    if r.counts.tile_items > 0 {
        println!(
            "{:<11}   tile pass: {} large triangles, {} tile items, {} skipped by hierarchical z; {} triangles deferred by setup",
            "", r.counts.large_triangles, r.counts.tile_items, r.counts.hiz_skipped, r.counts.deferred
        );
    }
    if !c.stages.is_empty() && !c.staged {
        // what the timestamps account for, beside the wall clock
        let sum = |t: &Timing| t.stages.iter().map(|s| s.1).sum::<f64>();
        println!(
            "{:<11}   timestamps: compute {:.2} ms (wall {:.2}, {:.0}% of it){}",
            "",
            sum(c),
            c.wall_median(),
            100.0 * sum(c) / c.wall_median(),
            h.map_or(String::new(), |h| format!(
                ", hardware {:.2} ms (wall {:.2}, {:.0}%); ratio by timestamps {:.2}x",
                sum(h),
                h.wall_median(),
                100.0 * sum(h) / h.wall_median(),
                sum(c) / sum(h)
            ))
        );
    }
    if let Some(h) = h {
        println!("{:<11}   hardware stages (ms): {}", "", stages(h));
    }
    let base = r.ablation.first().map_or(1.0, |a| a.1);
    for (label, ms) in &r.ablation {
        println!(
            "{:<11}   ablation: {label:<15} {ms:>8.2} ms  (all on takes {:.2}x this time)",
            "",
            base / ms
        );
    }
}

/// Whether `--json` may write `path`: nothing is there, or an earlier bench's JSON is
/// (a shader, a golden or anything else is never replaced).
fn check_json_path(path: &Path) -> Result<()> {
    if path.as_os_str() == "-" || std::fs::symlink_metadata(path).is_err() {
        return Ok(());
    }
    let earlier = std::fs::metadata(path).is_ok_and(|m| m.is_file() && m.len() < 64 << 20)
        && std::fs::read(path)
            .ok()
            .and_then(|b| serde_json::from_slice::<serde_json::Value>(&b).ok())
            .is_some_and(|v| {
                v.get("generator").and_then(|g| g.as_str()) == Some("rastertoy bench")
                    || (v.get("scenes").is_some() && v.get("adapter").is_some() && v.get("clock").is_some())
            });
    if !earlier {
        bail!(
            "--json {} exists and is not a rastertoy bench report (rastertoy replaces only its own reports): \
             remove it, or name another file",
            path.display()
        );
    }
    Ok(())
}

pub fn bench(args: BenchArgs) -> Result<ExitCode> {
    let started = std::time::Instant::now();
    if let Some(p) = &args.json {
        check_json_path(p)?;
    }
    let corpus = args
        .corpus
        .clone()
        .or_else(|| std::env::var_os("RASTERTOY_MESH_CORPUS").map(PathBuf::from));
    let wanted = |n: &str| args.scene.as_ref().is_none_or(|s| n.contains(s.as_str()));
    let (scenes, skipped) = bench::catalogue(corpus.as_deref(), wanted)?;
    let gpu = Arc::new(Gpu::new()?);
    let atomics64 = gpu.atomics(args.atomics)?;
    let cfg = BenchConfig {
        atomics: args.atomics,
        frames: args.frames.max(1),
        clock: args.clock.resolve(&gpu),
        profile: args.clock != ClockChoice::Wall,
        ablation: args.ablation,
    };
    println!("adapter:  {}", gpu.summary());
    println!(
        "atomics:  {}",
        if atomics64 {
            "64-bit"
        } else {
            "32-bit (depth pass + id pass)"
        }
    );
    println!(
        "hardware: {}",
        if gpu.has_hardware_path {
            "a wgpu render pipeline with a depth buffer, same fragment()"
        } else {
            "unavailable (no PRIMITIVE_INDEX)"
        }
    );
    for s in &skipped {
        println!("skipped:  {s}");
    }
    println!("frames:   {} timed per scene and path, after 3 warm-up", cfg.frames);
    println!();
    println!(
        "{:<11} {:>9} {:>10} {:>9} | {:>9} {:>8} {:>7} {:>7} | {:>9} {:>8} | {:>7} {:>8}",
        "scene", "triangles", "size", "", "compute", "p95", "Mtri/s", "Mpix/s", "hardware", "p95", "ratio", "floor"
    );
    let mut results = Vec::new();
    for s in &scenes {
        let r = bench::measure_scene(&gpu, &cfg, s)?;
        print_scene(&r);
        results.push(r);
    }
    let mut sweep = Vec::new();
    if !args.no_sweep {
        println!();
        println!("scaling (median of {} frames each, ms)", cfg.frames.min(5));
        println!("{:<28} {:>10} {:>10} {:>8}", "", "compute", "hardware", "ratio");
        for case in bench::sweep_cases()? {
            let r = bench::measure_sweep(&gpu, &cfg, &case)?;
            println!(
                "{:<28} {:>10.2} {:>10} {:>8}",
                r.label,
                r.compute_ms,
                opt(r.hardware_ms, ""),
                opt(r.ratio(), "x")
            );
            sweep.push(r);
        }
    }
    // Hot reload, headless: file write → new pipelines → first frame done.
    let mut reload = Vec::new();
    if !args.no_reload {
        reload = bench::reload_latency(&gpu, args.atomics, 20)?;
        if !reload.is_empty() {
            println!();
            println!(
                "hot reload (headless, {} saves): median {:.1} ms, p95 {:.1} ms from the file write to the first frame done",
                reload.len(),
                bench::percentile(&reload, 50.0),
                bench::percentile(&reload, 95.0)
            );
        }
    }
    let mut reload_ablation = Vec::new();
    if !args.no_reload && args.ablation {
        reload_ablation = bench::reload_ablation(&gpu, args.atomics, 10, 2)?;
        println!();
        println!("hot reload ablation (headless, interleaved rounds): median / p95 ms");
        let base = reload_ablation
            .first()
            .map_or(1.0, |(_, ms)| bench::percentile(ms, 50.0));
        for (label, ms) in &reload_ablation {
            let median = bench::percentile(ms, 50.0);
            println!(
                "  {label:<24} {median:>7.1} / {:>7.1}  (all on takes {:.2}x this time)",
                bench::percentile(ms, 95.0),
                base / median
            );
        }
    }
    println!();
    println!(
        "frame times: {}; the whole bench took {:.0} s",
        cfg.clock.name(),
        started.elapsed().as_secs_f64()
    );
    if let Some(path) = &args.json {
        let doc = bench::json_report(
            &gpu,
            atomics64,
            cfg.clock,
            cfg.frames,
            &results,
            &sweep,
            &reload,
            &reload_ablation,
        );
        let text = serde_json::to_string_pretty(&doc)?;
        if path.as_os_str() == "-" {
            println!("{text}");
        } else {
            rastertoy::input::create_temporary(path, None)
                .and_then(|(tmp, mut file)| {
                    use std::io::Write;
                    file.write_all(text.as_bytes())?;
                    file.sync_all()?;
                    tmp.commit(path)
                })
                .with_context(|| format!("cannot write {}", path.display()))?;
            println!("wrote {}", path.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}
