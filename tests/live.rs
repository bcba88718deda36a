//! The playground's logic without a window: what it draws against `render`'s session,
//! its actions, its reloads and the hardware path's pipeline state. The Xvfb tests in
//! window.rs cover the winit shell on top.

mod common;

use common::*;
use glam::Vec2;
use rastertoy::live::playground::HardwareState;
use rastertoy::live::{Action, Playground, RunOptions};
use rastertoy::raster::Raster;
use rastertoy::{Session, SessionSpec, VisibilityChoice};
use std::path::PathBuf;
use std::time::{Duration, Instant};

fn tmp(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("live").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn playground(spec: &SessionSpec) -> Option<Playground> {
    let gpu = gpu()?;
    let opts = RunOptions {
        spec: spec.clone(),
        ..Default::default()
    };
    Some(Playground::new(gpu, opts).unwrap_or_else(|e| panic!("{e}")))
}

/// One frame of the playground, paused at the start time, read back.
fn frame(p: &mut Playground, size: (u32, u32)) -> image::RgbaImage {
    p.draw(size, 0.0).unwrap();
    p.session.renderer.read_rgba().unwrap()
}

fn render(spec: &SessionSpec) -> image::RgbaImage {
    let gpu = gpu().unwrap();
    let mut s = Session::open(gpu, spec).unwrap();
    let f = s.frame(0, 30.0);
    s.render_image(&f).unwrap()
}

fn playground_file(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("playground").join(name)
}

/// The window's first frame is `render`'s picture, byte for byte, for the options that
/// change how a frame is drawn (panels, views, culling, the painter, depth bits).
#[test]
fn the_playground_draws_what_render_writes() {
    let base = SessionSpec {
        size: (120, 90),
        ..Default::default()
    };
    let specs = [
        base.clone(),
        SessionSpec {
            shader: Some(playground_file("zbuffer.wgsl")),
            mesh: "builtin:cyclic".into(),
            camera: rastertoy::CameraSpec {
                eye: Some(glam::Vec3::new(0.0, 0.0, 4.0)),
                target: Some(glam::Vec3::ZERO),
                ..Default::default()
            },
            visibility: VisibilityChoice::Both,
            ..base.clone()
        },
        SessionSpec {
            view: rastertoy::View::Normal,
            cull: rastertoy::Cull::Back,
            mesh: "builtin:torus:24".into(),
            ..base.clone()
        },
        SessionSpec {
            visibility: VisibilityChoice::Painter,
            depth_bits: 8,
            mesh: "builtin:interpenetrating".into(),
            ..base.clone()
        },
    ];
    for spec in &specs {
        let Some(mut p) = playground(spec) else { return };
        let window = frame(&mut p, spec.size);
        let headless = render(spec);
        let (n, first) = differences(window.as_raw(), headless.as_raw());
        assert_eq!(n, 0, "{spec:?}: {n} bytes differ, first {first:?}");
    }
}

/// The camera actions move the picture, and R brings back the very first one; the
/// overlay toggle changes no pixel (the overlay is drawn by the shell, on top).
#[test]
fn actions_move_the_camera_and_reset_it() {
    let spec = SessionSpec {
        size: (96, 72),
        mesh: "builtin:icosphere:2".into(),
        ..Default::default()
    };
    let Some(mut p) = playground(&spec) else { return };
    let first = frame(&mut p, spec.size);
    p.handle(Action::ToggleOverlay);
    assert_eq!(
        frame(&mut p, spec.size),
        first,
        "the overlay toggle changed the picture"
    );
    for a in [
        Action::Orbit(Vec2::new(20.0, 5.0), 72.0),
        Action::Pan(Vec2::new(4.0, 0.0), 72.0),
        Action::Zoom(2.0),
    ] {
        p.handle(a);
        assert_ne!(frame(&mut p, spec.size), first, "{a:?} did not move the picture");
    }
    p.handle(Action::ResetCamera);
    assert_eq!(frame(&mut p, spec.size), first, "R did not restore the first picture");
}

/// ←/→ step the time only while paused.
#[test]
fn stepping_the_time_needs_a_pause() {
    let dir = tmp("time");
    let file = dir.join("time.wgsl");
    std::fs::write(
        &file,
        "fn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(fract(globals.time), 0.0, 0.0, 1.0); }\n",
    )
    .unwrap();
    let spec = SessionSpec {
        shader: Some(file),
        size: (16, 16),
        mesh: "builtin:cube".into(),
        ..Default::default()
    };
    let Some(mut p) = playground(&spec) else { return };
    let red = |p: &mut Playground| frame(p, (16, 16)).get_pixel(8, 8)[0];
    assert_eq!(red(&mut p), 0);
    p.handle(Action::Step(0.5));
    assert_eq!(red(&mut p), 0, "a step while running");
    p.handle(Action::TogglePause);
    p.handle(Action::Step(0.5));
    assert_eq!(red(&mut p), 128, "a step while paused");
}

/// Switching to the hardware path builds its pipelines on the reload worker: the frames
/// in between are the compute path's, and then the hardware path's picture shows.
#[test]
fn the_hardware_path_is_built_off_the_frame_thread() {
    let Some(gpu) = gpu() else { return };
    if !gpu.has_hardware_path {
        assert!(std::env::var("CI").is_err(), "CI=true: lavapipe has PRIMITIVE_INDEX");
        return;
    }
    let spec = SessionSpec {
        size: (96, 72),
        ..Default::default()
    };
    let Some(mut p) = playground(&spec) else { return };
    let compute = frame(&mut p, spec.size);
    p.controls.raster = Raster::Hardware;
    let deadline = Instant::now() + Duration::from_secs(60);
    let mut saw_building = false;
    while p.hardware != HardwareState::Ready {
        assert!(
            Instant::now() < deadline,
            "the hardware path was never built: {:?}",
            p.hardware
        );
        let img = frame(&mut p, spec.size);
        if p.hardware == HardwareState::Building {
            saw_building = true;
            assert_eq!(img, compute, "a frame while building is not the compute path's");
        }
        std::thread::sleep(Duration::from_millis(20));
        p.apply_reloads();
    }
    assert!(saw_building, "the build was not asynchronous");
    let hardware = frame(&mut p, spec.size);
    let want = render(&SessionSpec {
        raster: Raster::Hardware,
        ..spec.clone()
    });
    assert_eq!(
        hardware, want,
        "the hardware frame differs from render --raster hardware"
    );
}

/// A bad save keeps the last good picture and lists the error; the fix clears it.
#[test]
fn a_bad_save_keeps_the_last_good_picture() {
    let dir = tmp("save");
    let file = dir.join("live.wgsl");
    let colour =
        |r: f32| format!("fn fragment(in: Fragment) -> vec4<f32> {{ return vec4<f32>({r:.4}, 0.0, 0.0, 1.0); }}\n");
    std::fs::write(&file, colour(0.2)).unwrap();
    let spec = SessionSpec {
        shader: Some(file.clone()),
        size: (16, 16),
        mesh: "builtin:cube".into(),
        ..Default::default()
    };
    let Some(mut p) = playground(&spec) else { return };
    let good = frame(&mut p, (16, 16));
    std::thread::sleep(Duration::from_millis(150));
    std::fs::write(&file, "fn fragment(in: Fragment) -> vec4<f32> { return nope; }\n").unwrap();
    let deadline = Instant::now() + Duration::from_secs(20);
    while p.errors.is_empty() {
        assert!(Instant::now() < deadline, "no error for a bad save");
        std::thread::sleep(Duration::from_millis(20));
        p.apply_reloads();
    }
    assert!(
        p.errors[0].location().ends_with("live.wgsl:1:49"),
        "{}",
        p.errors[0].location()
    );
    assert_eq!(frame(&mut p, (16, 16)), good, "the picture changed after a bad save");
    std::fs::write(&file, colour(1.0)).unwrap();
    while frame(&mut p, (16, 16)).get_pixel(8, 8)[0] != 255 {
        assert!(Instant::now() < deadline, "the fix never showed");
        std::thread::sleep(Duration::from_millis(20));
        p.apply_reloads();
    }
    assert!(p.errors.is_empty(), "the error stayed after the fix");
}
