//! `rastertoy test` as a user runs it on a folder of their own shaders: missing goldens,
//! bless, failures with their files, tolerances, manifests, shards, JUnit (suites.rs);
//! and the outputs and inputs of a bad day: reports that would replace other files, an
//! output folder among the goldens, links out of the suite, names no case can have,
//! manifests of 100 000 cases, caches of many shaders (hostile.rs).

#[path = "../common/mod.rs"]
mod common;
mod hostile;
mod suites;

use common::*;
use std::path::{Path, PathBuf};
use std::process::Output;

fn test_in(dir: &Path, args: &[&str]) -> Output {
    let mut all = vec!["test"];
    all.extend_from_slice(args);
    rastertoy_in(dir, &all, &[])
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).to_string()
}

/// A fresh, empty folder for one test.
fn suite(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("testing").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn write(dir: &Path, rel: &str, text: &str) {
    let p = dir.join(rel);
    std::fs::create_dir_all(p.parent().unwrap()).unwrap();
    std::fs::write(p, text).unwrap();
}

/// A flat colour shader: green is `params.g` / 255 exactly, so `--set g=N` writes N.
const FLAT: &str = "// rastertoy: --size 32x24 --mesh builtin:cube\n// @param g: f32 = 100.0 range(0, 255)\n\
    fn fragment(in: Fragment) -> vec4<f32> {\n    return vec4<f32>(0.2, params.g / 255.0, 0.6, 1.0);\n}\n";

fn code(o: &Output) -> i32 {
    o.status.code().unwrap_or(-1)
}

fn mtime(p: &Path) -> std::time::SystemTime {
    std::fs::metadata(p).unwrap().modified().unwrap()
}

fn age(p: &Path) {
    let old = std::time::SystemTime::UNIX_EPOCH + std::time::Duration::from_secs(1_000_000_000);
    std::fs::File::options()
        .write(true)
        .open(p)
        .unwrap()
        .set_modified(old)
        .unwrap();
}
