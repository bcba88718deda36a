//! A real window under Xvfb on lavapipe: its pixels against a headless render, and the
//! edit-save loop as a user sees it (screenshots of the X display).
//!
//! Over 600 lines, and whole: each test starts one window on a display of its own, and
//! they share the helpers of tests/x11; the faults (slow builds, huge windows) are in
//! tests/faults.rs.

mod common;
mod x11;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};
use x11::{bin, ci, display, grab, headless, tmp, wait_pixel, wait_pixel_for, App, Display};

/// The window's own screenshot of its rendered pixels equals a headless render.
#[test]
fn window_shows_the_headless_pixels() {
    if common::gpu().is_none() {
        return;
    }
    let Some(d) = display() else { return };
    let shot = tmp("window-shot.png");
    let _ = std::fs::remove_file(&shot);
    let o = Command::new(bin())
        .args([
            "run",
            "--size",
            "320x240",
            "--exit-after",
            "6",
            "--screenshot",
            shot.to_str().unwrap(),
            "--mesh",
            "builtin:sphere:20",
            "--time",
            "1.5",
        ])
        .env("DISPLAY", &d.name)
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "the window failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let window = image::open(&shot).unwrap().to_rgba8();
    let reference = headless(
        &["--size", "320x240", "--mesh", "builtin:sphere:20"],
        &tmp("headless.png"),
    );
    assert_eq!(window.dimensions(), reference.dimensions());
    let same = window.as_raw() == reference.as_raw();
    assert!(
        same,
        "the window's pixels differ from the headless render ({} vs {})",
        shot.display(),
        tmp("headless.png").display()
    );
}

/// The acceptance walk-through: open the default shader, change a colour and save (the
/// screen shows it), save a syntax error (the error names the line, the picture stays),
/// fix it (the error clears).
#[test]
fn edit_save_loop_on_a_real_display() {
    if common::gpu().is_none() {
        return;
    }
    let Some(d) = display() else { return };
    if grab(&d.name).is_none() {
        return;
    }
    let file = tmp("live.wgsl");
    std::fs::write(&file, include_str!("../playground/default.wgsl")).unwrap();
    let app = App::start(
        &d.name,
        &[
            "run",
            file.to_str().unwrap(),
            "--size",
            "320x240",
            "--hide-overlay",
            "--mesh",
            "builtin:sphere:24",
        ],
    );
    // the first frame: the window at the top-left of the screen shows the headless render
    let reference = headless(
        &[
            file.to_str().unwrap(),
            "--size",
            "320x240",
            "--mesh",
            "builtin:sphere:24",
        ],
        &tmp("ref.png"),
    );
    let centre = reference.get_pixel(160, 120).0;
    wait_pixel(&d.name, 160, 120, "first frame", &app, |p| {
        p == [centre[0], centre[1], centre[2]]
    });
    // a slow first frame (its pipelines compiling) shows its progress: wait for it whole
    let deadline = Instant::now() + common::patient(Duration::from_secs(10));
    loop {
        let screen = grab(&d.name).expect("xwd");
        let mut diff = 0;
        for y in 0..240 {
            for x in 0..320 {
                let r = reference.get_pixel(x, y).0;
                if screen.get_pixel(x, y).0 != [r[0], r[1], r[2]] {
                    diff += 1;
                }
            }
        }
        if diff == 0 {
            break;
        }
        assert!(
            Instant::now() < deadline,
            "{diff} pixels of the X screenshot differ from the headless render"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    // change the colour and save
    let src = include_str!("../playground/default.wgsl");
    let red = src.replace("return vec4<f32>(color, 1.0);", "return vec4<f32>(1.0, 0.0, 0.0, 1.0);");
    assert_ne!(red, src, "default.wgsl changed: update this test");
    std::fs::write(&file, &red).unwrap();
    wait_pixel(&d.name, 160, 120, "after the save", &app, |p| p == [255, 0, 0]);
    // a syntax error: the message names the line, and the picture stays
    let broken = red.replace("let m = globals.material;", "let m = globals.material");
    std::fs::write(&file, &broken).unwrap();
    // the missing `;` is reported at the end of its own line
    let line = broken
        .lines()
        .position(|l| l.contains("let m = globals.material"))
        .unwrap()
        + 1;
    let deadline = Instant::now() + common::patient(Duration::from_secs(20));
    while !app.log().contains(&format!("live.wgsl:{line}:")) {
        assert!(Instant::now() < deadline, "no located error; app said: {}", app.log());
        std::thread::sleep(Duration::from_millis(100));
    }
    std::thread::sleep(Duration::from_millis(300));
    let shot = grab(&d.name).unwrap();
    let _ = shot.save(tmp("error-overlay.png"));
    // (the error panel sits at the bottom left; above it the sphere is still red)
    assert_eq!(
        shot.get_pixel(160, 60).0,
        [255, 0, 0],
        "the picture changed after a bad save"
    );
    // fix it: the error clears and the new colour shows
    std::fs::write(
        &file,
        red.replace("vec4<f32>(1.0, 0.0, 0.0, 1.0)", "vec4<f32>(0.0, 1.0, 0.0, 1.0)"),
    )
    .unwrap();
    wait_pixel(&d.name, 160, 120, "after the fix", &app, |p| p == [0, 255, 0]);
    assert!(app.log().contains("shader fixed"), "{}", app.log());
    // resizing re-renders at the new size and does not crash
    let resize = Command::new("xdotool")
        .args(["search", "--name", "rastertoy", "windowsize", "%@", "200", "400"])
        .env("DISPLAY", &d.name)
        .status();
    match resize {
        Ok(s) if s.success() => {
            // the sphere is re-framed to nothing new: the camera stays, so the centre of the
            // taller window is still the green sphere, now at (100, 200)
            wait_pixel(&d.name, 100, 200, "after a resize", &app, |p| p == [0, 255, 0]);
        }
        _ if ci() => panic!("CI=true and xdotool cannot resize the window (apt-get install xdotool)"),
        _ => eprintln!("skipping the resize check: no xdotool"),
    }
    let mut child = app;
    assert!(
        child.child.try_wait().unwrap().is_none(),
        "the app exited: {}",
        child.log()
    );
    let _ = &mut child;
}

/// Every playground shader opens in the window with one command (its own defaults), and
/// the window shows what `render` writes.
#[test]
fn every_playground_shader_opens_in_the_window() {
    if common::gpu().is_none() {
        return;
    }
    let Some(d) = display() else { return };
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut shaders: Vec<PathBuf> = std::fs::read_dir(root.join("playground"))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "wgsl"))
        .collect();
    shaders.sort();
    assert!(shaders.len() >= 10);
    for s in shaders {
        let rel = s.strip_prefix(root).unwrap().to_str().unwrap().to_string();
        let name = s.file_stem().unwrap().to_string_lossy().to_string();
        let text = std::fs::read_to_string(&s).unwrap();
        if text.contains("globals.time") || text.contains("--orbit") {
            // the window's time is the clock's (and --orbit turns the camera with it): it
            // opens and draws, without a twin
            assert_window_opens(&d, &rel, &name);
        } else if text.contains("\nfn buffer_") {
            // the screenshot after three frames is frame 2: its state after frames 0 and 1
            assert_window_matches(&d, &rel, &[], &["--frames", "2-2"], &name);
        } else {
            assert_window_matches_render(&d, &rel, &[], &name);
        }
    }
}

/// Opens `shader` in the window for three frames and checks that it drew something
/// (a screenshot that is not one colour).
fn assert_window_opens(d: &Display, shader: &str, name: &str) {
    let img = window_screenshot(d, shader, &[], name);
    let first = *img.get_pixel(0, 0);
    assert!(
        img.pixels().any(|p| *p != first),
        "{shader}: the window shows one colour"
    );
}

/// The window's picture of `shader` with `extra` options, at 160×120 after 3 frames
/// with the overlay hidden.
fn window_screenshot(d: &Display, shader: &str, extra: &[&str], name: &str) -> image::RgbaImage {
    let shot = tmp(&format!("window-{name}.png"));
    let mut window_args = vec![
        shader,
        "--size",
        "160x120",
        "--exit-after",
        "3",
        "--hide-overlay",
        "--screenshot",
        shot.to_str().unwrap(),
    ];
    window_args.extend_from_slice(extra);
    let o = Command::new(bin())
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(&window_args)
        .env("DISPLAY", &d.name)
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{shader} {extra:?} did not open: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    image::open(&shot).unwrap().to_rgba8()
}

/// Opens `shader` with `extra` options in the window (3 frames, overlay hidden) and
/// checks its screenshot against `render` with the same options, byte for byte. The
/// shaders used read neither the time nor the date, which differ between frames.
fn assert_window_matches_render(d: &Display, shader: &str, extra: &[&str], name: &str) {
    assert_window_matches(d, shader, extra, &[], name)
}

/// [`assert_window_matches_render`], with `render_only` given to `render` alone.
fn assert_window_matches(d: &Display, shader: &str, extra: &[&str], render_only: &[&str], name: &str) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = tmp(&format!("render-{name}.png"));
    let window = window_screenshot(d, shader, extra, name);
    let mut render_args = vec![
        "render",
        shader,
        "--size",
        "160x120",
        "--no-labels",
        "-o",
        out.to_str().unwrap(),
    ];
    render_args.extend_from_slice(extra);
    render_args.extend_from_slice(render_only);
    let o = Command::new(bin())
        .current_dir(root)
        .args(&render_args)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{shader} {extra:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let headless = image::open(&out).unwrap().to_rgba8();
    assert!(
        window == headless,
        "{shader} {extra:?}: the window and render differ ({} vs {})",
        tmp(&format!("window-{name}.png")).display(),
        out.display()
    );
}

/// The window honours the options `render` takes (a bug once dropped --visibility and
/// --depth-bits in the window), and flips to the GPU's own rasterizer.
#[test]
fn window_options_match_render() {
    if common::gpu().is_none() {
        return;
    }
    let Some(d) = display() else { return };
    let cases: [(&str, &[&str]); 4] = [
        ("playground/zbuffer.wgsl", &["--visibility", "painter"]),
        (
            "playground/zbuffer.wgsl",
            &[
                "--visibility",
                "zbuffer",
                "--depth-bits",
                "6",
                "--mesh",
                "builtin:interpenetrating",
            ],
        ),
        ("playground/default.wgsl", &["--raster", "hardware"]),
        ("playground/normals.wgsl", &["--view", "normal", "--cull", "back"]),
    ];
    for (k, (shader, extra)) in cases.iter().enumerate() {
        assert_window_matches_render(&d, shader, extra, &format!("options-{k}"));
    }
}

/// The documented keys work after a widget of the overlay was clicked: egui would take
/// Tab for its focus and Space for the focused widget. Tab and F1 toggle the overlay,
/// Space pauses, S and F12 write screenshots (named after the shader, in the current
/// folder, the whole path said).
#[test]
fn the_documented_keys_work_after_a_widget_was_clicked() {
    if common::gpu().is_none() {
        return;
    }
    let Some(d) = x11::grabbable_display(800, 600) else {
        return;
    };
    let dir = tmp("keys");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("green.wgsl");
    std::fs::write(
        &file,
        "fn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(0.0, 1.0, 0.0, 1.0); }\n\
         fn background(pixel: vec2<f32>) -> vec4<f32> { return vec4<f32>(0.0, 1.0, 0.0, 1.0); }\n",
    )
    .unwrap();
    let args = ["run", file.to_str().unwrap(), "--size", "640x480"];
    let app = App::start_in(&d.name, &args, Some(&dir), &[("RUST_LOG", "rastertoy=debug")]);
    let green = |p: [u8; 3]| p == [0, 255, 0];
    // the overlay starts as a closed title bar at the top left, over (100, 25)
    wait_pixel(&d.name, 400, 300, "the first frame", &app, green);
    wait_pixel(&d.name, 100, 25, "the overlay's title bar", &app, |p| !green(p));
    let click = |x: &str, y: &str| {
        assert!(x11::xdotool(
            &d.name,
            &[
                "windowfocus",
                "--sync",
                "mousemove",
                "--window",
                "%1",
                x,
                y,
                "click",
                "1"
            ]
        ));
        std::thread::sleep(Duration::from_millis(400));
    };
    // open it (its arrow), then open the view choice: a widget has the focus
    click("25", "25");
    wait_pixel(&d.name, 150, 56, "the opened overlay", &app, |p| !green(p));
    click("60", "78");
    x11::key(&d.name, "Tab");
    wait_pixel(&d.name, 100, 25, "the overlay hidden by Tab", &app, green);
    x11::key(&d.name, "F1");
    wait_pixel(&d.name, 100, 25, "the overlay back by F1", &app, |p| !green(p));
    click("60", "78");
    // four screenshots within a second or two: four files (they overwrote each other)
    for k in ["space", "s", "s", "s", "F12"] {
        x11::key(&d.name, k);
    }
    let deadline = Instant::now() + Duration::from_secs(60);
    while app.log().matches("screenshot written to").count() < 4 {
        assert!(
            Instant::now() < deadline,
            "four screenshots were not written: {}",
            app.log()
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    let log = app.log();
    for k in [
        "Named(Space)",
        "Character(\"s\")",
        "Named(F12)",
        "Named(Tab)",
        "Named(F1)",
    ] {
        assert!(log.contains(&format!("key {k} handled")), "{k}: {log}");
    }
    let shots: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("green-") && n.ends_with(".png"))
        .collect();
    assert_eq!(shots.len(), 4, "{shots:?}");
    let full = std::fs::canonicalize(dir.join(&shots[0])).unwrap();
    assert!(
        log.contains(&full.display().to_string()) || log.contains(&dir.join(&shots[0]).display().to_string()),
        "{log}"
    );
}

/// The window refuses what `render` refuses, with the same message (one check).
#[test]
fn the_window_refuses_the_scene_values_render_refuses() {
    if common::gpu().is_none() {
        return;
    }
    let Some(d) = display() else { return };
    for (args, says) in [
        (&["--fov", "0"][..], "between 0 and 180"),
        (&["--near", "10", "--far", "1"], "0 < near < far"),
        (&["--eye", "0,0,0", "--target", "0,0,0"], "the same point"),
    ] {
        let mut a = vec!["run", "--exit-after", "1"];
        a.extend_from_slice(args);
        let mut app = App::start(&d.name, &a);
        let took = app.wait_exit(Duration::from_secs(30));
        assert!(took.is_some(), "{args:?}: the window did not end");
        assert!(app.log().contains(says), "{args:?}: {}", app.log());
    }
}

/// A resize clears the screen passes' buffers: a buffer that counts the frames shows a
/// count past 200, then, after the window is resized, a count that started again; R
/// clears them as well. A hot reload with the same passes keeps them, one that adds a
/// pass clears them.
#[test]
fn pass_buffers_clear_on_resize_and_r_and_survive_a_reload() {
    if common::gpu().is_none() {
        return;
    }
    let dir = tmp("pass-resize");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("count.wgsl");
    // green, with the frames counted in buffer A as red (n/255, to 255), blue `mark`/255,
    // and `extra` after it
    let count = |mark: u32, extra: &str| {
        format!(
            "fn fragment(in: Fragment) -> vec4<f32> {{ return vec4<f32>(0.0, 0.0, 1.0, 1.0); }}\n\
             fn buffer_a(p: Pass) -> vec4<f32> {{\n    \
                 return load_channel(BUFFER_A, vec2<i32>(p.pixel), ADDRESS_CLAMP) + vec4<f32>(1.0);\n}}\n\
             fn image(p: Pass) -> vec4<f32> {{\n    \
                 let n = load_channel(BUFFER_A, vec2<i32>(p.pixel), ADDRESS_CLAMP).x;\n    \
                 return vec4<f32>(min(n, 255.0) / 255.0, 1.0, {mark}.0 / 255.0, 1.0);\n}}\n{extra}"
        )
    };
    std::fs::write(&file, count(0, "")).unwrap();
    let Some(d) = x11::grabbable_display(800, 600) else {
        return;
    };
    let args = ["run", file.to_str().unwrap(), "--size", "320x240"];
    let app = App::start_in(&d.name, &args, Some(&dir), &[]);
    let counted = |p: [u8; 3]| p[1] == 255 && p[2] <= 2 && p[0] >= 200;
    wait_pixel_for(
        &d.name,
        100,
        100,
        "200 frames counted",
        &app,
        Duration::from_secs(120),
        counted,
    );
    assert!(
        x11::xdotool(
            &d.name,
            &["search", "--name", "rastertoy", "windowsize", "%@", "400", "300"]
        ),
        "xdotool cannot resize the window"
    );
    let again = |p: [u8; 3]| p[1] == 255 && p[2] <= 2 && p[0] < 150;
    wait_pixel(
        &d.name,
        100,
        100,
        "the count started again after the resize",
        &app,
        again,
    );
    // R clears them too
    wait_pixel_for(
        &d.name,
        100,
        100,
        "200 frames counted again",
        &app,
        Duration::from_secs(120),
        counted,
    );
    assert!(x11::key(&d.name, "r"));
    wait_pixel(&d.name, 100, 100, "the count started again after R", &app, again);
    // a reload with the same passes keeps the count; one that adds a pass clears it
    wait_pixel_for(
        &d.name,
        100,
        100,
        "200 frames counted after R",
        &app,
        Duration::from_secs(120),
        counted,
    );
    std::fs::write(&file, count(1, "")).unwrap();
    wait_pixel(&d.name, 100, 100, "the reload kept the count", &app, |p| {
        p[2] == 1 && p[0] >= 200
    });
    let with_b = "fn buffer_b(p: Pass) -> vec4<f32> { return vec4<f32>(1.0); }\n";
    std::fs::write(&file, count(2, with_b)).unwrap();
    wait_pixel(&d.name, 100, 100, "a new pass cleared the count", &app, |p| {
        p[2] == 2 && p[0] < 150
    });
}

/// A Shadertoy shader in the window: `mainImage` draws over the scene, and a save of it
/// shows as any shader's does.
#[test]
fn a_shadertoy_file_runs_in_the_window_and_reloads() {
    if common::gpu().is_none() {
        return;
    }
    let Some(d) = display() else { return };
    let dir = tmp("shadertoy");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("toy.frag");
    let toy = |rgb: &str| {
        format!("void mainImage(out vec4 fragColor, in vec2 fragCoord) {{ fragColor = vec4({rgb}, 1.0); }}\n")
    };
    std::fs::write(&file, toy("1.0, 0.0, 0.0")).unwrap();
    let app = App::start(
        &d.name,
        &["run", file.to_str().unwrap(), "--size", "320x240", "--hide-overlay"],
    );
    wait_pixel(&d.name, 10, 10, "the Shadertoy shader", &app, |p| p == [255, 0, 0]);
    std::fs::write(&file, toy("0.0, 0.0, 1.0")).unwrap();
    wait_pixel(&d.name, 10, 10, "the saved Shadertoy shader", &app, |p| {
        p == [0, 0, 255]
    });
}

/// A folder of Shadertoy passes in the window (`rastertoy run DIR`): the image shows
/// Buffer A, and a save of buffer_a.frag, a file beside the image's, shows at once.
#[test]
fn a_folder_of_passes_runs_in_the_window_and_reloads_its_buffers() {
    if common::gpu().is_none() {
        return;
    }
    let Some(d) = display() else { return };
    let dir = tmp("shadertoy-folder");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("image.frag"),
        "// rastertoy: --channel0 buffer_a\nvoid mainImage(out vec4 c, in vec2 f) { c = texture(iChannel0, f / iResolution.xy); }\n",
    )
    .unwrap();
    let buffer = |rgb: &str| format!("void mainImage(out vec4 c, in vec2 f) {{ c = vec4({rgb}, 1.0); }}\n");
    std::fs::write(dir.join("buffer_a.frag"), buffer("0.0, 1.0, 0.0")).unwrap();
    let app = App::start(
        &d.name,
        &["run", dir.to_str().unwrap(), "--size", "320x240", "--hide-overlay"],
    );
    wait_pixel(&d.name, 10, 10, "buffer A through the image", &app, |p| {
        p == [0, 255, 0]
    });
    std::fs::write(dir.join("buffer_a.frag"), buffer("1.0, 0.0, 1.0")).unwrap();
    wait_pixel(&d.name, 10, 10, "the saved buffer A", &app, |p| p == [255, 0, 255]);
}

/// Ctrl+click opens the inspector on a real display: the terminal and the overlay show
/// the pixel's history and the shader's values; a save records them again with the new
/// shader, and Ctrl+→ steps to the next pixel.
#[test]
fn the_inspector_shows_the_history_and_the_values() {
    if common::gpu().is_none() {
        return;
    }
    let Some(d) = x11::grabbable_display(800, 600) else {
        return;
    };
    let dir = tmp("inspector");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("inspected.wgsl");
    let shader = |k: &str| {
        format!(
            "// rastertoy: --mesh builtin:plane\nfn fragment(in: Fragment) -> vec4<f32> {{\n    \
             let shade = in.uv.x * {k};\n    return vec4<f32>(shade, 0.2, 0.2, 1.0);\n}}\n"
        )
    };
    std::fs::write(&file, shader("0.5")).unwrap();
    let args = ["run", file.to_str().unwrap(), "--size", "320x240", "--hide-overlay"];
    let app = App::start_in(&d.name, &args, Some(&dir), &[]);
    let before = wait_pixel(&d.name, 160, 120, "the plane", &app, |p| p[1] > 40 && p[1] < 60);
    let wait_log = |what: &str, pred: &dyn Fn(&str) -> bool| {
        let deadline = Instant::now() + common::patient(Duration::from_secs(30));
        while !pred(&app.log()) {
            assert!(Instant::now() < deadline, "{what}; the app said: {}", app.log());
            std::thread::sleep(Duration::from_millis(100));
        }
    };
    let ctrl = |then: &[&str]| {
        let mut a = vec![
            "windowfocus",
            "--sync",
            "mousemove",
            "160",
            "120",
            "keydown",
            "Control_L",
            "sleep",
            "0.3",
        ];
        a.extend_from_slice(then);
        a.extend_from_slice(&["sleep", "0.3", "keyup", "Control_L"]);
        x11::xdotool(&d.name, &a)
    };
    if !ctrl(&["click", "1"]) {
        return;
    }
    wait_log("the inspector printed no values", &|l| l.contains("shade = "));
    let log = app.log();
    assert!(log.contains("pixel (160, 120)"), "{log}");
    assert!(
        log.contains("z-buffer: 1 fragment passed the coverage test here"),
        "{log}"
    );
    assert!(log.contains("visible: the nearest"), "{log}");
    // the overlay's inspector covers the picture's top right, in the frame after
    let deadline = Instant::now() + common::patient(Duration::from_secs(30));
    loop {
        let shown = grab(&d.name).unwrap();
        let changed = (200..310)
            .filter(|&x| shown.get_pixel(x, 60) != before.get_pixel(x, 60))
            .count();
        if changed > 50 {
            break;
        }
        assert!(
            Instant::now() < deadline,
            "the inspector window is not on the screen ({changed} pixels changed)"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    let shade = |l: &str| -> Vec<f64> {
        l.lines()
            .filter_map(|line| line.split("shade = ").nth(1))
            .filter_map(|v| v.split_whitespace().next()?.parse().ok())
            .collect()
    };
    let first = shade(&app.log())[0];
    // a save: the inspector records the new shader's values at the same pixel
    std::fs::write(&file, shader("0.25")).unwrap();
    wait_log("no values after the save", &|l| shade(l).len() >= 2);
    let again = shade(&app.log())[1];
    assert!((again - first / 2.0).abs() < 1e-5, "{first} then {again}");
    // the next pixel
    ctrl(&["key", "Right"]);
    wait_log("Ctrl+Right did not step", &|l| l.contains("pixel (161, 120)"));
}
