//! The command line as a user runs it: renders and their outputs (render.rs), the errors a
//! bad input gets (errors.rs), and the limits that keep a shader file from elsewhere from
//! writing files or eating the machine (limits.rs).

#[path = "../common/mod.rs"]
mod common;
mod errors;
mod inspect;
mod limits;
mod render;

use common::*;
use rastertoy::raster::cpu::Accumulate;
use rastertoy::{Cull, Mesh};
use std::path::PathBuf;
use std::process::{Command, Output};

fn rastertoy(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rastertoy"))
        .args(args)
        .output()
        .expect("run rastertoy")
}

fn tmp(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}
