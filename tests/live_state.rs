//! What the window's frames are drawn from, without a window: a pause holds every state
//! (the time, the frame number, the screen passes) and a step moves them one frame; a
//! still picture draws nothing; a change of the camera ends a slow frame at its next
//! chunk; a slow frame's progress is what was measured. The Xvfb side (the CPU an idle
//! window uses, a paused life.wgsl on screen) is in tests/window_state.rs.

mod common;

use common::*;
use glam::Vec2;
use rastertoy::live::frames::Shown;
use rastertoy::live::{overlay, Action, Playground};
use rastertoy::{Session, SessionSpec};
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Ticks as the window does until a whole frame is done (None if none begins within
/// `limit`: the picture is still).
fn next_frame(p: &mut Playground, size: (u32, u32), limit: Duration) -> Option<image::RgbaImage> {
    let deadline = Instant::now() + limit;
    while Instant::now() < deadline {
        if let Some(Shown::Frame) = p.tick(size) {
            return p.last_image.clone();
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    None
}

fn frame(p: &mut Playground, size: (u32, u32)) -> image::RgbaImage {
    next_frame(p, size, Duration::from_secs(120)).expect("a frame within 120 s")
}

fn shader_file(name: &str, text: &str) -> PathBuf {
    shader_in("live_state", name, text)
}

/// Paused from the start, life.wgsl's frames are `render`'s frames 0, 1, 2, … one a
/// step: its screen pass (the grid), the frame number and the time move by a step and
/// by nothing else. Frames asked for in between (a still window redrawn) are the same
/// picture, and the overlay says paused.
#[test]
fn a_pause_holds_every_state_and_a_step_moves_it_one_frame() {
    let spec = SessionSpec {
        shader: Some(playground_file("life.wgsl")),
        size: (96, 72),
        ..Default::default()
    };
    let Some(mut p) = playground(&spec) else { return };
    let gpu = gpu().unwrap();
    let mut headless = Session::open(gpu, &spec).unwrap();
    let want: Vec<image::RgbaImage> = (0..4)
        .map(|i| {
            let f = headless.frame(i, 60.0);
            headless.render_image(&f).unwrap()
        })
        .collect();
    assert_ne!(
        want[1], want[3],
        "life.wgsl does not move in 3 frames: the test shows nothing"
    );
    p.handle(Action::TogglePause);
    assert!(
        overlay::status_lines(&p).iter().any(|l| l.starts_with("paused")),
        "the overlay does not say paused: {:?}",
        overlay::status_lines(&p)
    );
    let first = frame(&mut p, spec.size);
    assert_eq!(first, want[0], "the first frame, paused, is not render's frame 0");
    for (i, w) in want.iter().enumerate().skip(1) {
        // a still paused window draws nothing by itself
        assert!(
            next_frame(&mut p, spec.size, Duration::from_millis(300)).is_none(),
            "a paused life.wgsl drew a frame by itself"
        );
        // asked for (a redraw), a frame shows the state as it is, and moves nothing
        p.request_frame();
        let held = frame(&mut p, spec.size);
        assert_eq!(
            held,
            want[i - 1],
            "a frame drawn while paused moved the grid (step {i})"
        );
        assert_eq!(
            p.frame_number(),
            i as u64,
            "a frame drawn while paused moved globals.frame"
        );
        p.handle(Action::Step(1.0 / 60.0));
        let abandoned = p.flight.abandoned;
        if i == 2 {
            // a key pressed while the step's frame is in flight ends that frame (the
            // shader's keyboard changed): the step is kept for the next
            let _ = p.tick(spec.size);
            assert!(p.flight.progress().is_some(), "the step's frame did not begin");
            p.handle(Action::Key(39, true));
        }
        let stepped = frame(&mut p, spec.size);
        assert_eq!(
            &stepped, w,
            "step {i}: the frame differs from render's frame {i} (one step: one frame of every state)"
        );
        assert_eq!(
            p.flight.abandoned - abandoned,
            u64::from(i == 2),
            "step {i}: frames ended"
        );
    }
    // Space again: the frames run on from there
    p.handle(Action::TogglePause);
    assert!(!overlay::status_lines(&p).iter().any(|l| l.starts_with("paused")));
    let on = frame(&mut p, spec.size);
    let f = headless.frame(4, 60.0);
    assert_eq!(
        on,
        headless.render_image(&f).unwrap(),
        "after the pause, the frames do not run on from it"
    );
}

/// A shader that does not move by itself draws one frame, and then only when something
/// changed (the camera here); one that reads the time draws frame after frame unless
/// paused.
#[test]
fn a_still_picture_draws_nothing_until_something_changes() {
    let still = shader_file(
        "still",
        "fn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(in.normal * 0.5 + 0.5, 1.0); }\n",
    );
    let spec = SessionSpec {
        shader: Some(still),
        size: (64, 48),
        ..Default::default()
    };
    let Some(mut p) = playground(&spec) else { return };
    assert!(!p.session.module.moves, "a shader without time is called moving");
    let before = frame(&mut p, spec.size);
    assert!(p.is_still(spec.size), "the picture is not still after its frame");
    assert!(
        next_frame(&mut p, spec.size, Duration::from_millis(500)).is_none(),
        "a still picture drew a second frame"
    );
    p.handle(Action::Orbit(Vec2::new(30.0, 0.0), 48.0));
    assert!(!p.is_still(spec.size), "a camera move does not call for a frame");
    let moved = frame(&mut p, spec.size);
    assert_ne!(moved, before, "the frame after the camera move shows the old camera");
    assert!(next_frame(&mut p, spec.size, Duration::from_millis(300)).is_none());
    // a new size is a new picture
    assert!(!p.is_still((80, 60)));

    let moving = shader_file(
        "moving",
        "fn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(fract(globals.time), 0.0, 0.0, 1.0); }\n",
    );
    let spec = SessionSpec {
        shader: Some(moving),
        size: (64, 48),
        ..Default::default()
    };
    let Some(mut p) = playground(&spec) else { return };
    assert!(
        p.session.module.moves,
        "a shader that reads globals.time is called still"
    );
    frame(&mut p, spec.size);
    assert!(next_frame(&mut p, spec.size, Duration::from_secs(30)).is_some());
    p.handle(Action::TogglePause);
    // the frame in flight, if any, ends; then nothing
    let _ = next_frame(&mut p, spec.size, Duration::from_millis(300));
    assert!(
        next_frame(&mut p, spec.size, Duration::from_millis(300)).is_none(),
        "a paused moving shader keeps drawing"
    );
}

/// 65 000 sines a pixel: a frame of seconds on lavapipe, shaded in many chunks.
const HEAVY: &str = "fn fragment(in: Fragment) -> vec4<f32> {\n    var s = 0.0;\n    \
    for (var i = 0u; i < 65000u; i++) { s += sin(f32(i) * in.uv.x); }\n    \
    return vec4<f32>(fract(s), in.normal.y * 0.5 + 0.5, 1.0, 1.0);\n}\n";

/// A camera move during a slow frame ends it at the next chunk boundary: it is never
/// shown, the frame after it has the new camera, and its progress, measured in the
/// blocks its chunks shaded, only ever grows, from 0 in each frame, up to the blocks
/// the resolve listed.
#[test]
fn a_camera_move_ends_a_slow_frame_within_one_chunk() {
    let spec = SessionSpec {
        shader: Some(shader_file("heavy", HEAVY)),
        size: (128, 96),
        ..Default::default()
    };
    let Some(mut p) = playground(&spec) else { return };
    let size = spec.size;
    // the first frame, whole, with its progress
    let mut seen: Vec<(u32, u32)> = Vec::new();
    let t0 = Instant::now();
    let first = loop {
        if let Some(Shown::Frame) = p.tick(size) {
            break p.last_image.clone().unwrap();
        }
        if let Some(s) = p.flight.progress().and_then(|g| g.shaded) {
            if seen.last() != Some(&s) {
                seen.push(s);
            }
        }
        assert!(t0.elapsed() < Duration::from_secs(120), "no first frame in 120 s");
        std::thread::sleep(Duration::from_millis(1));
    };
    let took = t0.elapsed();
    eprintln!("a heavy frame: {:.2} s, its progress {seen:?}", took.as_secs_f64());
    assert!(seen.len() >= 3, "the heavy frame was not drawn in chunks: {seen:?}");
    assert!(
        seen.windows(2).all(|w| w[0].0 <= w[1].0 && w[0].1 == w[1].1),
        "{seen:?}"
    );
    let listed = seen[0].1;
    assert!(listed > 0 && listed <= (128 / 8) * (96 / 8), "{listed} blocks listed");
    assert_eq!(seen[0].0, 0, "the first progress is not from 0: {seen:?}");
    assert!(p.flight.progress().is_none());

    // the next frame, moved in the middle of: a frame that ends before a chunk of it is
    // seen done (too fast to be caught) is followed by another move, five at most
    let mut caught = None;
    for _ in 0..5 {
        p.handle(Action::Orbit(Vec2::new(40.0, 0.0), 96.0));
        let done = p.flight.done;
        let t0 = Instant::now();
        while p.flight.done == done {
            let _ = p.tick(size);
            if let Some(s) = p.flight.progress().and_then(|g| g.shaded).filter(|(d, _)| *d > 0) {
                caught = Some(s);
                break;
            }
            assert!(
                t0.elapsed() < Duration::from_secs(120),
                "no frame after a move in 120 s"
            );
            std::thread::sleep(Duration::from_millis(1));
        }
        if caught.is_some() {
            break;
        }
    }
    let at_move = caught.expect("five frames after a move each ended before a chunk of it was seen done");
    let done = p.flight.done;
    assert_eq!(at_move.1, listed);
    p.handle(Action::Orbit(Vec2::new(40.0, 0.0), 96.0));
    let moved = Instant::now();
    let old = p.flight.abandoned;
    while p.flight.abandoned == old {
        assert!(
            p.tick(size).is_none() || p.flight.done == done,
            "the old frame was shown"
        );
        assert!(moved.elapsed() < took * 4, "the frame was not ended");
        std::thread::sleep(Duration::from_millis(1));
    }
    let ended = p.flight.last_abandoned.unwrap().shaded.unwrap();
    eprintln!(
        "moved at {} of {listed} blocks; the frame ended {:.0} ms later at {} blocks",
        at_move.0,
        moved.elapsed().as_secs_f64() * 1e3,
        ended.0
    );
    assert_eq!(p.flight.done, done, "the old frame was completed");
    assert!(ended.0 < listed, "the old frame ran to its end: {ended:?}");
    let after = frame(&mut p, size);
    assert_ne!(after, first, "the frame after the move shows the old camera");
    // what the frame after the move shows is the new camera's picture, drawn whole
    p.request_frame();
    assert_eq!(frame(&mut p, size), after);
}
