//! Screen passes (buffer_a … buffer_d, image): state from frame to frame, reloads,
//! determinism, sharded sequences, and the playground's life and accumulate shaders
//! checked against what they claim.
//!
//! Over 600 lines, and whole: one test binary for the passes, whose cases share the
//! helpers that open a session on a pass shader, run its frames and read its buffers.

mod common;

use common::*;
use rastertoy::session::{Loaded, Session, SessionSpec};
use rastertoy::{Gpu, Mesh, Raster, UserShader};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::Arc;

const COUNTER: &str = "fn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(in.normal, 1.0); }\n\
     fn buffer_a(p: Pass) -> vec4<f32> {\n\
         let prev = load_channel(BUFFER_A, vec2<i32>(p.pixel), ADDRESS_CLAMP);\n\
         return vec4<f32>(prev.x + STEP, prev.x, f32(globals.frame), 0.0);\n\
     }\n";

fn counter(step: &str, extra: &str) -> UserShader {
    shader(&format!("const STEP: f32 = {step};\n{COUNTER}{extra}"))
}

fn pass_session(gpu: &Arc<Gpu>, user: &UserShader, size: (u32, u32)) -> Session {
    let spec = SessionSpec {
        size,
        ..Default::default()
    };
    let loaded = Loaded {
        user: user.clone(),
        mesh: Mesh::load("builtin:cube").unwrap(),
        textures: vec![None; 4],
    };
    Session::from_loaded(gpu.clone(), &spec, loaded).unwrap_or_else(|e| panic!("session: {e}"))
}

fn run_frame(s: &mut Session, f: u32) {
    let frame = s.frame(f, 30.0);
    s.render(&frame).unwrap_or_else(|e| panic!("frame {f}: {e}"));
}

/// Swaps in `user`'s pipelines, as a hot reload does.
fn reload(s: &mut Session, user: &UserShader) {
    let caps = rastertoy::shader::capabilities(s.renderer.gpu().device.features());
    let module = rastertoy::raster::compose(user, caps, Raster::Compute)
        .unwrap_or_else(|d| panic!("{}", rastertoy::Diagnostics(d)));
    let pipelines = s.renderer.pipeline_builder().build(&module).unwrap();
    s.renderer.install_shader(pipelines);
}

fn every_pixel(buffer: &[[f32; 4]], want: [f32; 3], what: &str) {
    assert!(!buffer.is_empty());
    for (i, v) in buffer.iter().enumerate() {
        assert_eq!([v[0], v[1], v[2]], want, "{what}: pixel {i}");
    }
}

/// A buffer that adds 1 to its previous value holds exactly f at frame f (the value the
/// pass reads), and f + 1 after it; on both visibility paths (Vulkan 64-bit, GL 32-bit).
#[test]
fn a_counter_holds_f_at_frame_f() {
    for gpu in [gpu(), gl_gpu()].into_iter().flatten() {
        let mut s = pass_session(&gpu, &counter("1.0", ""), (40, 30));
        for f in 0..6u32 {
            run_frame(&mut s, f);
            let b = s.renderer.read_pass_buffer(0).unwrap();
            assert_eq!(b.len(), 40 * 30);
            every_pixel(
                &b,
                [f as f32 + 1.0, f as f32, f as f32],
                &format!("{} frame {f}", gpu.info.name),
            );
        }
    }
}

/// The passes run in Shadertoy's order and read the latest of every buffer: buffer_b
/// reads what buffer_a wrote this frame, buffer_a reads what buffer_b wrote the frame
/// before, and each reads its own previous value.
#[test]
fn a_pass_reads_the_buffers_before_it_from_this_frame() {
    let src = "fn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(1.0); }\n\
         fn buffer_a(p: Pass) -> vec4<f32> {\n\
             let q = vec2<i32>(p.pixel);\n\
             let a = load_channel(BUFFER_A, q, ADDRESS_CLAMP);\n\
             let b = load_channel(BUFFER_B, q, ADDRESS_CLAMP);\n\
             return vec4<f32>(a.x + 1.0, b.x, 0.0, 0.0);\n\
         }\n\
         fn buffer_b(p: Pass) -> vec4<f32> {\n\
             let q = vec2<i32>(p.pixel);\n\
             let a = load_channel(BUFFER_A, q, ADDRESS_CLAMP);\n\
             let b = load_channel(BUFFER_B, q, ADDRESS_CLAMP);\n\
             return vec4<f32>(a.x, b.x, a.y, 0.0);\n\
         }\n";
    for gpu in [gpu(), gl_gpu()].into_iter().flatten() {
        let mut s = pass_session(&gpu, &shader(src), (24, 16));
        for f in 0..4u32 {
            run_frame(&mut s, f);
            let (n, before) = (f as f32 + 1.0, f as f32);
            let a = s.renderer.read_pass_buffer(0).unwrap();
            let b = s.renderer.read_pass_buffer(1).unwrap();
            let what = format!("{} frame {f}", gpu.info.name);
            // A: its own count, and B's value of the frame before (A's count then)
            every_pixel(&a, [n, before, 0.0], &format!("buffer_a, {what}"));
            // B: A's value of this frame, its own of the frame before, and what A read of it
            every_pixel(&b, [n, before, before], &format!("buffer_b, {what}"));
        }
    }
}

/// The library's sequence run (what `render` drives, in process) replays a stateful
/// shader's frames before and between the requested ones: frames 2 and 5 show the
/// counter after 3 and 6 frames, read back while the next renders; a stop asked for
/// after the first frame ends the run there, and the reset every 4 frames restarts
/// frame 5 from frame 4.
#[test]
fn the_library_runs_a_stateful_sequence_without_a_subprocess() {
    use rastertoy::sequence::Run;
    let Some(gpu) = gpu() else { return };
    let shown = "fn image(p: Pass) -> vec4<f32> {\n\
                     return vec4<f32>(load_channel(BUFFER_A, vec2<i32>(p.pixel), ADDRESS_CLAMP).x / 255.0, 0.0, 0.0, 1.0);\n\
                 }\n";
    let user = counter("1.0", shown);
    let reds = |s: &mut Session, run: &Run, frames: &[u32]| {
        let mut got = Vec::new();
        let report = run.render(s, frames, &mut |k, f, img: image::RgbaImage| {
            assert!(img.pixels().all(|p| p.0[0] == img.get_pixel(0, 0).0[0]), "frame {f}");
            got.push((k, f, img.get_pixel(0, 0).0[0]));
            Ok(())
        });
        assert!(report.failure.is_none(), "{:?}", report.failure);
        (got, report)
    };
    let mut s = pass_session(&gpu, &user, (16, 12));
    let (got, report) = reds(&mut s, &Run::new(30.0), &[2, 5]);
    assert_eq!(got, [(0, 2, 3), (1, 5, 6)]);
    assert_eq!(
        (report.done, report.stopped, report.render_seconds.len()),
        (2, false, 2)
    );

    /// Stops once a frame was handed over.
    struct AfterOne(std::cell::Cell<u32>);
    impl rastertoy::sequence::Hooks for AfterOne {
        fn stop(&self) -> bool {
            self.0.get() > 0
        }
    }
    let hooks = AfterOne(std::cell::Cell::new(0));
    let run = Run {
        fps: 30.0,
        hooks: &hooks,
    };
    let mut s = pass_session(&gpu, &user, (16, 12));
    let mut first = Vec::new();
    let report = run.render(&mut s, &[0, 1, 2], &mut |_, f, _| {
        first.push(f);
        hooks.0.set(hooks.0.get() + 1);
        Ok(())
    });
    // frame 1 was in flight when frame 0 was handed over: it completes, frame 2 does not start
    assert_eq!((first, report.done, report.stopped), (vec![0, 1], 2, true));

    let mut spec_every = pass_session(&gpu, &user, (16, 12));
    spec_every.spec.reset_every = Some(4);
    let (got, _) = reds(&mut spec_every, &Run::new(30.0), &[5]);
    assert_eq!(got, [(0, 5, 2)]);
}

/// A reload with the same passes keeps the buffers; one that adds a pass clears them;
/// a new size clears them too.
#[test]
fn reload_keeps_the_buffers_when_the_layout_is_the_same() {
    let Some(gpu) = gpu() else { return };
    let mut s = pass_session(&gpu, &counter("1.0", ""), (32, 24));
    for f in 0..3 {
        run_frame(&mut s, f);
    }
    reload(&mut s, &counter("10.0", ""));
    run_frame(&mut s, 3);
    let b = s.renderer.read_pass_buffer(0).unwrap();
    every_pixel(&b, [13.0, 3.0, 3.0], "same layout: kept");
    let with_b = counter("10.0", "fn buffer_b(p: Pass) -> vec4<f32> { return vec4<f32>(1.0); }\n");
    reload(&mut s, &with_b);
    run_frame(&mut s, 4);
    every_pixel(
        &s.renderer.read_pass_buffer(0).unwrap(),
        [10.0, 0.0, 4.0],
        "a pass added: cleared",
    );
    run_frame(&mut s, 5);
    every_pixel(
        &s.renderer.read_pass_buffer(0).unwrap(),
        [20.0, 10.0, 5.0],
        "kept again",
    );
    s.renderer.resize(16, 12).unwrap();
    run_frame(&mut s, 6);
    let b = s.renderer.read_pass_buffer(0).unwrap();
    assert_eq!(b.len(), 16 * 12);
    every_pixel(&b, [10.0, 0.0, 6.0], "resized: cleared");
    s.renderer.reset_passes();
    run_frame(&mut s, 7);
    every_pixel(
        &s.renderer.read_pass_buffer(0).unwrap(),
        [10.0, 0.0, 7.0],
        "reset: cleared",
    );
}

/// life.wgsl's seed, ported: the same integer hash.
fn life_seed(x: i32, y: i32, soup: f32) -> bool {
    let glider = (x == 2 && y == 1) || (x == 3 && y == 2) || (y == 3 && (1..=3).contains(&x));
    let mut h = (x as u32).wrapping_mul(73856093) ^ (y as u32).wrapping_mul(19349663);
    h = (h ^ (h >> 16)).wrapping_mul(0x45d9f3b);
    h = (h ^ (h >> 16)).wrapping_mul(0x45d9f3b);
    h ^= h >> 16;
    let block = (14..58).contains(&x) && (14..58).contains(&y);
    glider || (block && ((h & 0xffff) as f32 / 65536.0) < soup)
}

fn life_step(g: &[bool]) -> Vec<bool> {
    let at = |x: i32, y: i32| g[(y.rem_euclid(64) * 64 + x.rem_euclid(64)) as usize];
    (0..64 * 64)
        .map(|i| {
            let (x, y) = (i % 64, i / 64);
            let n = (-1..=1)
                .flat_map(|dy| (-1..=1).map(move |dx| (dx, dy)))
                .filter(|&(dx, dy)| (dx, dy) != (0, 0) && at(x + dx, y + dy))
                .count();
            n == 3 || (at(x, y) && n == 2)
        })
        .collect()
}

/// life.wgsl after frames 0..=4 (the seed, then four generations): every cell of the
/// 64×64 grid equals a CPU Game of Life from the same seed, and the glider has moved one
/// cell right and one down.
#[test]
fn life_glider_moves_one_cell_diagonally_in_four_frames() {
    let Some(gpu) = gpu() else { return };
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("playground/life.wgsl");
    let user = UserShader::load(&path).unwrap();
    let (w, h) = (96u32, 72u32);
    let mut s = pass_session(&gpu, &user, (w, h));
    let mut cpu: Vec<bool> = (0..64 * 64).map(|i| life_seed(i % 64, i / 64, 0.35)).collect();
    let glider0: Vec<(i32, i32)> = (0..64 * 64)
        .filter(|&i| cpu[i as usize] && i % 64 < 8 && i / 64 < 8)
        .map(|i| (i % 64, i / 64))
        .collect();
    assert_eq!(glider0.len(), 5, "the seed has a glider");
    for f in 0..=4u32 {
        run_frame(&mut s, f);
        if f > 0 {
            cpu = life_step(&cpu);
        }
        let b = s.renderer.read_pass_buffer(0).unwrap();
        let gpu_cells: Vec<bool> = (0..64 * 64)
            .map(|i| b[((i / 64) * w as i32 + i % 64) as usize][0] == 1.0)
            .collect();
        let differ = gpu_cells.iter().zip(&cpu).filter(|(a, b)| a != b).count();
        assert_eq!(differ, 0, "generation {f}: {differ} cells differ from the CPU's");
        if f == 4 {
            let glider4: Vec<(i32, i32)> = (0..64 * 64)
                .filter(|&i| gpu_cells[i as usize] && i % 64 < 10 && i / 64 < 10)
                .map(|i| (i % 64, i / 64))
                .collect();
            let moved: Vec<(i32, i32)> = glider0.iter().map(|&(x, y)| (x + 1, y + 1)).collect();
            assert_eq!(glider4, moved, "the glider after four generations");
        }
    }
}

fn rastertoy(args: &[&str]) -> Output {
    rastertoy_root(args, &[])
}

fn ok(o: &Output) -> String {
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(o.status.success(), "{err}");
    err
}

fn fresh(name: &str) -> PathBuf {
    fresh_dir("passes", name)
}

fn frame_bytes(dir: &Path, n: u32) -> Vec<Vec<u8>> {
    (0..n)
        .map(|f| std::fs::read(dir.join(format!("f_{f:02}.png"))).unwrap())
        .collect()
}

/// life.wgsl's frames 0–7 differ from each other, and two runs write the same bytes.
#[test]
fn life_frames_differ_and_two_runs_are_identical() {
    if gpu().is_none() {
        return;
    }
    let runs: Vec<Vec<Vec<u8>>> = ["one", "two"]
        .iter()
        .map(|run| {
            let dir = fresh(&format!("life-{run}"));
            let out = dir.join("f_##.png");
            ok(&rastertoy(&[
                "render",
                "playground/life.wgsl",
                "--size",
                "96x72",
                "--frames",
                "0-7",
                "-o",
                out.to_str().unwrap(),
            ]));
            frame_bytes(&dir, 8)
        })
        .collect();
    assert!(runs[0] == runs[1], "two runs differ");
    let pixels: Vec<image::RgbaImage> = runs[0]
        .iter()
        .map(|b| image::load_from_memory(b).unwrap().to_rgba8())
        .collect();
    for a in 0..8 {
        for b in a + 1..8 {
            assert!(pixels[a] != pixels[b], "frames {a} and {b} are the same picture");
        }
    }
}

/// A sharded sequence of a stateful shader runs the frames before its chunk, so each
/// shard's frames equal the unsharded run's, byte for byte; it says so.
#[test]
fn shards_of_a_stateful_shader_replay_the_frames_before_them() {
    if gpu().is_none() {
        return;
    }
    let whole = fresh("trail-whole");
    let args = |dir: &Path| {
        vec![
            "render".to_string(),
            "playground/trail.wgsl".into(),
            "--size".into(),
            "64x48".into(),
            "--frames".into(),
            "0-8".into(),
            "-o".into(),
            dir.join("f_##.png").to_string_lossy().to_string(),
        ]
    };
    let a = args(&whole);
    ok(&rastertoy(&a.iter().map(String::as_str).collect::<Vec<_>>()));
    let want = frame_bytes(&whole, 9);
    let parts = fresh("trail-shards");
    let mut said = false;
    for k in 1..=3 {
        let mut a = args(&parts);
        a.extend(["--shard".into(), format!("{k}/3")]);
        let err = ok(&rastertoy(&a.iter().map(String::as_str).collect::<Vec<_>>()));
        said |= err.contains("frames before and between the requested ones are run without being written");
    }
    assert!(said, "a shard after the first says it replays");
    assert!(
        frame_bytes(&parts, 9) == want,
        "the shards' frames differ from the whole run's"
    );
}

/// The box filter of `img` by `k`×`k` blocks, per channel, in 0..255 floats.
fn box_filter(img: &image::RgbaImage, k: u32) -> Vec<[f32; 3]> {
    let (w, h) = (img.width() / k, img.height() / k);
    let mut out = vec![[0f32; 3]; (w * h) as usize];
    for y in 0..img.height() {
        for x in 0..img.width() {
            let p = img.get_pixel(x, y).0;
            let o = &mut out[((y / k) * w + x / k) as usize];
            for c in 0..3 {
                o[c] += p[c] as f32 / (k * k) as f32;
            }
        }
    }
    out
}

fn worst(img: &image::RgbaImage, reference: &[[f32; 3]]) -> (f32, f32) {
    let mut worst = 0f32;
    let mut sum = 0f32;
    for (p, r) in img.pixels().zip(reference) {
        let d = (0..3).map(|c| (p.0[c] as f32 - r[c]).abs()).fold(0.0, f32::max);
        worst = worst.max(d);
        sum += d;
    }
    (worst, sum / reference.len() as f32)
}

/// accumulate.wgsl after 64 frames is the 8×8-supersampled picture (rendered at 8× the
/// size, jitter off, box-filtered down) to within a few levels, where one frame alone
/// is far from it at the edges.
#[test]
fn accumulated_frames_converge_to_the_supersampled_picture() {
    if gpu().is_none() {
        return;
    }
    let dir = fresh("accumulate");
    let render = |name: &str, extra: &[&str]| {
        let out = dir.join(name);
        // zoom = 1: without the magnified insets
        let mut a = vec![
            "render",
            "playground/accumulate.wgsl",
            "--set",
            "zoom=1",
            "-o",
            out.to_str().unwrap(),
        ];
        a.extend_from_slice(extra);
        ok(&rastertoy(&a));
        image::open(&out).unwrap().to_rgba8()
    };
    let big = render("ss.png", &["--size", "512x384", "--set", "jitter=0", "--set", "show=1"]);
    let reference = box_filter(&big, 8);
    let accumulated = render("acc.png", &["--size", "64x48", "--frames", "63-63", "--set", "show=0"]);
    let single = render("one.png", &["--size", "64x48", "--set", "show=1"]);
    let (acc_worst, acc_mean) = worst(&accumulated, &reference);
    let (one_worst, one_mean) = worst(&single, &reference);
    eprintln!(
        "accumulated: worst {acc_worst:.1}, mean {acc_mean:.2}; one frame: worst {one_worst:.1}, mean {one_mean:.2}"
    );
    assert!(
        acc_worst <= 6.0 && acc_mean <= 0.6,
        "accumulated: worst {acc_worst}, mean {acc_mean}"
    );
    assert!(
        one_worst > 60.0,
        "one frame is already close ({one_worst}): the test could not fail"
    );
}

/// The passes are refused where they cannot run, with the reason, never drawn wrong.
#[test]
fn passes_are_refused_where_they_cannot_run() {
    if gpu().is_none() {
        return;
    }
    let dir = fresh("refused");
    let out = dir.join("x.png");
    let o = rastertoy(&[
        "render",
        "playground/life.wgsl",
        "--raster",
        "hardware",
        "-o",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(err.contains("run on the compute path only"), "{err}");
    let o = rastertoy(&[
        "render",
        "playground/life.wgsl",
        "--size",
        "300x200",
        "--tile-size",
        "128x128",
        "-o",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "a poster in tiles ran the passes");
    assert!(err.contains("a poster in tiles cannot run them"), "{err}");
    assert!(!out.exists());
}

fn compose_error(src: &str) -> Vec<rastertoy::Diagnostic> {
    let user = UserShader::new("user.wgsl", src);
    rastertoy::raster::compose(&user, Default::default(), Raster::Compute).expect_err("an error")
}

/// fragment() runs inside the resolve, before the passes: reading their inputs there is
/// an error at the function's name in the user's file, which says where to read them.
#[test]
fn fragment_cannot_read_the_pass_inputs() {
    let d = compose_error(
        "fn helper() -> f32 { return load_channel(BUFFER_A, vec2<i32>(0), ADDRESS_CLAMP).x; }\n\
         fn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(helper()); }\n",
    );
    assert_eq!(d.len(), 1, "{}", rastertoy::Diagnostics(d.clone()));
    assert_eq!(d[0].file, "user.wgsl");
    assert_eq!(
        (d[0].start.line, d[0].start.column),
        (2, 4),
        "{}",
        rastertoy::Diagnostics(d.clone())
    );
    assert!(
        d[0].message.contains("`fragment` reads a pass input"),
        "{}",
        d[0].message
    );
    assert!(d[0].notes.iter().any(|n| n.contains("fn image(p: Pass)")));
}

/// A pass with the wrong signature is named with the one it must have.
#[test]
fn a_pass_with_the_wrong_signature_says_which() {
    let d = compose_error(
        "fn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(1.0); }\n\
         fn buffer_b(p: Pass) -> f32 { return 1.0; }\n",
    );
    let all = rastertoy::Diagnostics(d.clone()).to_string();
    assert_eq!(d[0].file, "user.wgsl", "{all}");
    assert_eq!(d[0].start.line, 2, "{all}");
    assert!(
        d[0].message
            .contains("`buffer_b` must be `fn buffer_b(in: Pass) -> vec4<f32>`"),
        "{all}"
    );
}

/// Passes and `// @panels` do not mix: an error at the first pass, in the user's file.
#[test]
fn passes_and_panels_are_an_error_at_the_pass() {
    let d = compose_error(
        "// @panels A | B\n\
         fn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(1.0); }\n\
         fn buffer_c(p: Pass) -> vec4<f32> { return vec4<f32>(1.0); }\n",
    );
    let all = rastertoy::Diagnostics(d.clone()).to_string();
    assert_eq!(d.len(), 1, "{all}");
    assert_eq!(
        (d[0].file.as_str(), d[0].start.line, d[0].start.column),
        ("user.wgsl", 3, 4),
        "{all}"
    );
    assert!(d[0].message.contains("this file draws 2 panels"), "{all}");
}

/// A mesh drawn in parts (past one storage binding) cannot feed scene_at(): refused, with
/// the reason, not drawn with part of the scene missing.
#[test]
fn a_mesh_in_parts_is_refused_with_the_reason() {
    let Some(gpu) = gpu() else { return };
    let mut s = pass_session(&gpu, &counter("1.0", ""), (32, 24));
    let mesh = Mesh::load("builtin:sphere:8").unwrap();
    s.renderer.set_mesh_in_parts(&mesh, 40, 20).unwrap();
    assert!(s.renderer.mesh_parts() > 1);
    let frame = s.frame(0, 30.0);
    let e = s.render(&frame).expect_err("a mesh in parts").to_string();
    assert!(e.contains("fits one storage binding"), "{e}");
}

/// Ctrl-C while a stateful sequence runs the frames before its range: it stops there,
/// says nothing was written, and leaves no file.
#[test]
fn a_stop_during_the_replay_says_nothing_was_written() {
    if gpu().is_none() {
        return;
    }
    let dir = fresh("replay-stop");
    let child = Command::new(env!("CARGO_BIN_EXE_rastertoy"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args([
            "render",
            "playground/trail.wgsl",
            "--size",
            "64x48",
            "--frames",
            "20000-20001",
            // no time limit: a replay estimated past the timeout is refused early
            "--timeout",
            "0",
            "-o",
        ])
        .arg(dir.join("f_#####.png"))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    // SAFETY: signals a child of this test
    unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
    let out = child.wait_with_output().unwrap();
    let said = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{said}");
    assert!(
        said.contains("before the first frame was written: nothing was written"),
        "{said}"
    );
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0, "files were left");
}

/// --reset-every N clears the buffers before frames N, 2N, …: life loops (frame 4 is
/// frame 0 again, byte for byte), and a shard runs only the frames since the last clear.
#[test]
fn reset_every_loops_and_bounds_the_replay() {
    if gpu().is_none() {
        return;
    }
    let whole = fresh("reset-every-whole");
    let args = |dir: &Path, extra: &[&str]| {
        let out = dir.join("f_##.png").to_string_lossy().to_string();
        let mut a: Vec<String> = ["render", "playground/life.wgsl", "--size", "96x72", "--frames", "0-9"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        a.extend(["--reset-every".into(), "4".into(), "-o".into(), out]);
        a.extend(extra.iter().map(|s| s.to_string()));
        a
    };
    let run = |a: Vec<String>| ok(&rastertoy(&a.iter().map(String::as_str).collect::<Vec<_>>()));
    run(args(&whole, &[]));
    let frames = frame_bytes(&whole, 10);
    assert!(
        frames[0] == frames[4] && frames[1] == frames[5] && frames[0] == frames[8],
        "it does not loop"
    );
    assert!(frames[0] != frames[1]);
    let shard = fresh("reset-every-shard");
    let said = run(args(&shard, &["--shard", "3/3"]));
    assert!(
        said.contains("3 frames before and between"),
        "frames 7-9 after a clear at 4: {said}"
    );
    for (f, want) in frames.iter().enumerate().skip(7) {
        let got = std::fs::read(shard.join(format!("f_{f:02}.png"))).unwrap();
        assert!(got == *want, "frame {f} differs from the whole run's");
    }
}

/// A constant that names no channel, filter or address mode is an error at that
/// argument (it read zeros or fell back silently); `check` says so too.
#[test]
fn channel_constants_that_name_nothing_are_errors_at_the_call() {
    let image = |call: &str| {
        format!(
            "fn fragment(in: Fragment) -> vec4<f32> {{ return vec4<f32>(1.0); }}\n\
             fn image(p: Pass) -> vec4<f32> {{\n    return {call};\n}}\n"
        )
    };
    for (call, column, says) in [
        (
            "load_channel(9u, vec2<i32>(p.pixel), ADDRESS_CLAMP)",
            25,
            "9 names no channel",
        ),
        (
            "load_channel(BUFFER_B, vec2<i32>(p.pixel), 2u)",
            55,
            "2 names no address mode",
        ),
        (
            "sample_channel(SCENE_UV, p.uv, 5u, ADDRESS_WRAP)",
            43,
            "5 names no filter",
        ),
        (
            "sample_channel(BUFFER_A, p.uv, FILTER_NEAREST, 3u)",
            59,
            "3 names no address mode",
        ),
    ] {
        let d = compose_error(&image(call));
        assert_eq!(
            (d[0].start.line, d[0].start.column),
            (3, column),
            "{call}: {}",
            d[0].message
        );
        assert!(d[0].message.contains(says), "{call}: {}", d[0].message);
    }
    // every named constant composes
    let ok = image("load_channel(SCENE_UV, vec2<i32>(p.pixel), ADDRESS_WRAP) + sample_channel(BUFFER_D, p.uv, FILTER_BILINEAR, ADDRESS_CLAMP)");
    rastertoy::raster::compose(&UserShader::new("ok.wgsl", ok), Default::default(), Raster::Compute)
        .unwrap_or_else(|d| panic!("{}", rastertoy::Diagnostics(d)));
}
