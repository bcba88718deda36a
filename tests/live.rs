//! The playground's logic without a window: what it draws against `render`'s session,
//! its actions, its reloads and the hardware path's pipeline state. The Xvfb tests in
//! window.rs cover the winit shell on top.

mod common;

use common::*;
use glam::Vec2;
use rastertoy::live::frames::Shown;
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

/// The window's first frame is `render`'s picture, byte for byte, for the options that
/// change how a frame is drawn (panels, views, culling, the painter, depth bits, each
/// panel's normals).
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
        // each panel its own normals (// @panel-normals)
        SessionSpec {
            shader: Some(playground_file("normals.wgsl")),
            mesh: "builtin:cut-cube".into(),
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
    p.handle(Action::Reset);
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
    let deadline = Instant::now() + patient(Duration::from_secs(60));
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
    let spec = cube16(&file);
    let Some(mut p) = playground(&spec) else { return };
    let good = frame(&mut p, (16, 16));
    std::thread::sleep(Duration::from_millis(150));
    std::fs::write(&file, "fn fragment(in: Fragment) -> vec4<f32> { return nope; }\n").unwrap();
    let deadline = Instant::now() + patient(Duration::from_secs(20));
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
    wait_for_red(&mut p, deadline, "the fix never showed");
    assert!(p.errors.is_empty(), "the error stayed after the fix");
}

/// `file` on the cube at 16×16.
fn cube16(file: &std::path::Path) -> SessionSpec {
    SessionSpec {
        shader: Some(file.to_path_buf()),
        size: (16, 16),
        mesh: "builtin:cube".into(),
        ..Default::default()
    }
}

/// Draws frames, applying reloads, until the middle pixel is full red (a fixed shader).
fn wait_for_red(p: &mut Playground, deadline: Instant, what: &str) {
    while frame(p, (16, 16)).get_pixel(8, 8)[0] != 255 {
        assert!(Instant::now() < deadline, "{what}");
        std::thread::sleep(Duration::from_millis(20));
        p.apply_reloads();
    }
}

/// A shader that does not compile at start opens the playground on the default shader
/// with its errors (here in an included file), and the fix of that file shows as after
/// any bad save; a shader file that is not there is still an error.
#[test]
fn a_broken_shader_at_start_opens_on_the_default_and_waits_for_the_fix() {
    let dir = tmp("broken-start");
    let file = dir.join("live.wgsl");
    let include = dir.join("colour.wgsl");
    std::fs::write(
        &file,
        "#include \"colour.wgsl\"\nfn fragment(in: Fragment) -> vec4<f32> { return colour(); }\n",
    )
    .unwrap();
    std::fs::write(&include, "fn colour() -> vec4<f32> { return nope; }\n").unwrap();
    let spec = cube16(&file);
    let Some(mut p) = playground(&spec) else { return };
    assert!(
        p.errors
            .first()
            .is_some_and(|e| e.location().ends_with("colour.wgsl:1:35")),
        "{:?}",
        p.errors.iter().map(|e| e.location()).collect::<Vec<_>>()
    );
    assert!(p.showing_default(), "the default shader is not said to be shown");
    let default = render(&SessionSpec {
        shader: None,
        ..spec.clone()
    });
    assert_eq!(frame(&mut p, (16, 16)), default, "not the default shader's picture");
    std::thread::sleep(Duration::from_millis(150));
    std::fs::write(
        &include,
        "fn colour() -> vec4<f32> { return vec4<f32>(1.0, 0.0, 0.0, 1.0); }\n",
    )
    .unwrap();
    let deadline = Instant::now() + patient(Duration::from_secs(60));
    wait_for_red(&mut p, deadline, "the fix of the included file never showed");
    assert!(p.errors.is_empty(), "the error stayed after the fix");
    assert!(!p.showing_default());
    let missing = SessionSpec {
        shader: Some(dir.join("missing.wgsl")),
        ..spec
    };
    let opts = rastertoy::live::RunOptions {
        spec: missing,
        ..Default::default()
    };
    assert!(
        Playground::new(gpu().unwrap(), opts).is_err(),
        "a missing shader file opened"
    );
}

/// Ticks the playground as the window does until a whole frame is done; that frame (a
/// new one, though the picture is still).
fn tick_frame(p: &mut Playground, size: (u32, u32)) -> image::RgbaImage {
    p.request_frame();
    let deadline = Instant::now() + patient(Duration::from_secs(60));
    loop {
        if let Some(Shown::Frame) = p.tick(size) {
            return p.last_image.clone().expect("a frame");
        }
        assert!(Instant::now() < deadline, "no frame within 60 s: {:?}", p.message);
        std::thread::sleep(Duration::from_millis(1));
    }
}

/// The window draws a frame in steps, each one submission (the visibility, the covered
/// tiles in chunks that begin at 4 tiles and double, each panel's copy): the frames are
/// `render`'s, byte for byte.
#[test]
fn frames_drawn_in_steps_are_the_frames_drawn_whole() {
    let base = SessionSpec {
        shader: Some(playground_file("blinn_phong.wgsl")),
        size: (200, 150),
        ..Default::default()
    };
    let cases = [
        ("compute", SessionSpec { ..base.clone() }),
        (
            "side by side",
            SessionSpec {
                visibility: VisibilityChoice::Both,
                ..base.clone()
            },
        ),
        (
            "a debug view",
            SessionSpec {
                view: rastertoy::View::Barycentric,
                ..base.clone()
            },
        ),
        (
            "hardware",
            SessionSpec {
                raster: Raster::Hardware,
                ..base.clone()
            },
        ),
    ];
    for (name, spec) in cases {
        let Some(mut p) = playground(&spec) else { return };
        if spec.raster == Raster::Hardware && !p.gpu().has_hardware_path {
            continue;
        }
        p.handle(Action::TogglePause);
        let want = render(&spec);
        // the hardware path is built off the frame thread: frames until it is in use
        let deadline = Instant::now() + Duration::from_secs(30);
        let got = loop {
            let img = tick_frame(&mut p, spec.size);
            if spec.raster != Raster::Hardware || p.hardware == HardwareState::Ready || Instant::now() > deadline {
                break tick_frame(&mut p, spec.size);
            }
            drop(img);
        };
        if got != want {
            let path = save_failure(&format!("steps-{}", name.replace(' ', "-")), &got);
            panic!("{name}: the frame drawn in steps differs from render's ({path})");
        }
    }
}

/// A lost device (a GPU reset; here wgpu's destroy) is replaced: a new device, the
/// shader in use rebuilt, and the same picture.
#[test]
fn a_lost_device_is_replaced_and_the_last_good_shader_shows_again() {
    if gpu().is_none() {
        return;
    }
    let dir = tmp("lost");
    let file = dir.join("live.wgsl");
    std::fs::write(
        &file,
        "fn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(0.2, 0.6, 1.0, 1.0); }\n",
    )
    .unwrap();
    let spec = SessionSpec {
        shader: Some(file.clone()),
        size: (64, 48),
        ..Default::default()
    };
    // a device of its own: the tests' shared one must survive
    let own = std::sync::Arc::new(rastertoy::Gpu::new().unwrap());
    let opts = RunOptions {
        spec: spec.clone(),
        ..Default::default()
    };
    let mut p = Playground::new(own, opts).unwrap();
    p.handle(Action::TogglePause);
    let before = tick_frame(&mut p, spec.size);
    assert_eq!(before.get_pixel(32, 24).0, [51, 153, 255, 255]);
    p.gpu().device.destroy();
    let deadline = Instant::now() + patient(Duration::from_secs(10));
    while !p.is_lost() {
        assert!(
            Instant::now() < deadline,
            "destroy did not report a lost device: {:?}",
            p.message
        );
        p.request_frame();
        let _ = p.tick(spec.size);
        std::thread::sleep(Duration::from_millis(5));
    }
    let mut p = p.recover().unwrap();
    assert!(
        p.message.as_ref().is_some_and(|(m, _)| m.contains("lost")),
        "{:?}",
        p.message
    );
    assert_eq!(tick_frame(&mut p, spec.size), before);
}

/// A new shader whose frames take seconds is called slow, and the user can go back to
/// the one before (and forward again), or keep it.
#[test]
fn a_slow_new_shader_can_be_undone_or_kept() {
    let dir = tmp("slow");
    let file = dir.join("live.wgsl");
    std::fs::write(
        &file,
        "fn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(1.0, 0.0, 0.0, 1.0); }\n",
    )
    .unwrap();
    let spec = SessionSpec {
        shader: Some(file.clone()),
        size: (128, 96),
        ..Default::default()
    };
    let Some(mut p) = playground(&spec) else { return };
    p.handle(Action::TogglePause);
    let red = tick_frame(&mut p, spec.size);
    assert!(!p.can_revert());
    std::thread::sleep(Duration::from_millis(150));
    // seconds a frame on lavapipe, at this size. lavapipe stops any loop after 65535
    // iterations, so the weight is in the body: 32 sines an iteration
    let terms: Vec<String> = (0..32)
        .map(|k| format!("sin(x * {:.2})", 1.0 + k as f32 * 0.01))
        .collect();
    std::fs::write(
        &file,
        format!(
            "fn fragment(in: Fragment) -> vec4<f32> {{\n    var s = 0.0;\n    \
             for (var i = 0u; i < 60000u; i++) {{ let x = f32(i) * in.uv.x; s += {}; }}\n    \
             return vec4<f32>(fract(s), 0.0, 1.0, 1.0);\n}}\n",
            terms.join(" + ")
        ),
    )
    .unwrap();
    let deadline = Instant::now() + patient(Duration::from_secs(60));
    while p.slow_frames().is_none() {
        assert!(Instant::now() < deadline, "the slow shader was never called slow");
        p.request_frame();
        let _ = p.tick(spec.size);
        std::thread::sleep(Duration::from_millis(5));
    }
    assert_eq!(p.generation(), 1);
    assert!(p.can_revert());
    // back: the frame in flight ends at its next chunk, and the red picture returns
    let t0 = Instant::now();
    p.handle(Action::RevertShader);
    assert_eq!(tick_frame(&mut p, spec.size), red);
    eprintln!(
        "going back showed the last shader in {:.0} ms",
        t0.elapsed().as_secs_f64() * 1e3
    );
    assert!(p.slow_frames().is_none());
    // forward again, and keep it: no more warning
    p.handle(Action::RevertShader);
    assert_eq!(p.generation(), 3);
    p.handle(Action::KeepShader);
    assert!(p.slow_frames().is_none());
}

/// The overlay's "lights follow": beside the camera, a sphere looks the same after a half
/// turn round it (the lights turned too); fixed in the world, the half turn shows its
/// unlit side. A window opened with `--light-space world` starts so.
#[test]
fn lights_follow_the_camera_or_stay_in_the_world() {
    let spec = SessionSpec {
        size: (96, 72),
        ..Default::default()
    };
    let Some(mut p) = playground(&spec) else { return };
    let mean = |img: &image::RgbaImage| img.pixels().map(|q| q.0[0] as f64).sum::<f64>() / img.pixels().len() as f64;
    let before = mean(&frame(&mut p, spec.size));
    // a drag of one view height turns the camera by half a turn
    p.handle(Action::Orbit(Vec2::new(72.0, 0.0), 72.0));
    let camera = mean(&frame(&mut p, spec.size));
    p.controls.light_space = rastertoy::LightSpace::World;
    let world = mean(&frame(&mut p, spec.size));
    assert!(
        (camera - before).abs() < 2.0,
        "lights beside the camera: {camera} after the turn, {before} before"
    );
    assert!(
        world < 0.7 * before,
        "lights in the world: {world} from behind, {before} in front"
    );
    let world_spec = SessionSpec {
        light_space: rastertoy::LightSpace::World,
        ..spec.clone()
    };
    let Some(q) = playground(&world_spec) else { return };
    assert_eq!(q.controls.light_space, rastertoy::LightSpace::World);
}
