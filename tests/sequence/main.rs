//! `render` sequences as a user runs them: ranges, names, shards, resuming, interrupted
//! and killed runs, GIF, APNG, video, raw frames, and posters in tiles (runs.rs); and on a
//! bad day: job arrays that are not 0..N-1, a writer that stops, a replay past its
//! timeout, a file-size limit, signals, long names, times that overflow (bad_days.rs).

mod bad_days;
#[path = "../common/mod.rs"]
mod common;
mod runs;

use common::*;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

fn fresh(name: &str) -> PathBuf {
    fresh_dir("sequence", name)
}

/// A shader that changes with time, so every frame differs.
fn moving(dir: &Path) -> String {
    let p = dir.join("moving.wgsl");
    std::fs::write(
        &p,
        "fn fragment(in: Fragment) -> vec4<f32> {\n    let s = 0.5 + 0.5 * sin(globals.time * 3.0 + in.uv.x * 6.0);\n    return vec4<f32>(s, in.uv.y, 1.0 - s, 1.0);\n}\n",
    )
    .unwrap();
    p.to_string_lossy().to_string()
}

fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().to_string())
        .collect();
    v.sort();
    v
}

/// Every PNG under its final name decodes whole.
fn all_complete(dir: &Path) -> usize {
    let mut n = 0;
    for f in files(dir) {
        if f.ends_with(".png") && !f.starts_with('.') {
            image::open(dir.join(&f)).unwrap_or_else(|e| panic!("{f} is not a complete PNG: {e}"));
            n += 1;
        }
    }
    n
}

fn wait_for_frames(dir: &Path, at_least: usize, child: &mut std::process::Child) {
    let start = std::time::Instant::now();
    while files(dir)
        .iter()
        .filter(|f| f.ends_with(".png") && !f.starts_with('.'))
        .count()
        < at_least
    {
        assert!(start.elapsed().as_secs() < 60, "no frames appeared");
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before it was stopped"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

/// `frames` of `shader` at 12 fps and 48×36 into `out`.
fn twelve(shader: &str, out: &str, frames: &str) -> Output {
    let o = render_cmd(shader).size("48x36").frames(frames).fps("12").out(out).run();
    assert!(o.status.success(), "{}", stderr(&o));
    o
}
