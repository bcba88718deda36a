//! The window's state under Xvfb, as a user sees it and as /proc measures it: an idle
//! window (a still picture, or a moving one paused) uses almost no CPU and still ends
//! on SIGTERM, a paused life.wgsl stays as it is until → steps it, and a shader broken at
//! start opens the window, which shows the fix; the shader's keyboard follows the keys,
//! and life.wgsl's cells are painted under the pointer. The logic behind it is in
//! tests/live_state.rs and tests/live.rs.

mod common;
mod x11;

use std::path::Path;
use std::time::{Duration, Instant};
use x11::{grab, headless, key, private_display, tmp, wait_pixel, App, Display};

/// The most of one core an idle window may use.
const IDLE_SHARE: f64 = 0.05;

/// The share of one core the app used over `span`.
fn cpu_share(app: &App, span: Duration) -> f64 {
    let (c0, t0) = (app.cpu_seconds(), Instant::now());
    std::thread::sleep(span);
    (app.cpu_seconds() - c0) / t0.elapsed().as_secs_f64()
}

/// The app, left alone for 10 s, uses under IDLE_SHARE of a core.
fn assert_idle(app: &App, what: &str) {
    let share = cpu_share(app, Duration::from_secs(10));
    eprintln!("{what}: {:.1}% of a core", share * 100.0);
    assert!(
        share < IDLE_SHARE,
        "{what}: the window used {:.1}% of a core; app said: {}",
        share * 100.0,
        app.log()
    );
}

fn setup(w: u32, h: u32) -> Option<Display> {
    common::gpu()?;
    let d = private_display(w, h)?;
    grab(&d.name)?;
    Some(d)
}

/// The default shader (it does not read the time) in a 640×480 window with the overlay
/// shown draws its picture and then sleeps: under 5% of a core over 10 s. A shader
/// that reads the time keeps the CPU busy until Space pauses it, then sleeps as well.
#[test]
fn an_idle_window_uses_almost_no_cpu() {
    let Some(d) = setup(800, 600) else { return };
    let app = App::start(&d.name, &["run", "--size", "640x480"]);
    wait_pixel(&d.name, 320, 240, "the default picture", &app, |p| p[0] > 100);
    // the start's messages go after 6 s (the overlay redraws until then)
    std::thread::sleep(Duration::from_secs(7));
    assert_idle(&app, "the default shader, idle");
    // asleep, it still hears SIGTERM, and ends as a shell expects (128 + 15)
    let mut app = app;
    // SAFETY: a signal to the child this test started
    unsafe { libc::kill(app.child.id() as i32, libc::SIGTERM) };
    let t = app.wait_exit(common::patient(Duration::from_secs(5)));
    assert!(t.is_some(), "SIGTERM did not end an idle window in 5 s");
    let status = app.child.wait().unwrap();
    assert_eq!(status.code(), Some(143), "{status:?}; app said: {}", app.log());
    drop(app);

    let file = common::shader_in(
        "window",
        "state-moving",
        "fn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(0.5 + 0.5 * sin(globals.time), 0.8, 0.2, 1.0); }\n",
    );
    let app = App::start(&d.name, &["run", file.to_str().unwrap(), "--size", "640x480"]);
    wait_pixel(&d.name, 320, 240, "the moving shader", &app, |p| p[1] > 150);
    std::thread::sleep(Duration::from_secs(7));
    let running = cpu_share(&app, Duration::from_secs(3));
    eprintln!("a shader of the time, running: {:.1}% of a core", running * 100.0);
    // the measure can tell: frame after frame keeps a core busy
    assert!(running > 0.3, "a moving shader used {:.1}% of a core", running * 100.0);
    if !key(&d.name, "space") {
        return;
    }
    std::thread::sleep(Duration::from_secs(1));
    assert_idle(&app, "a shader of the time, paused");
}

/// life.wgsl, paused: two screenshots 2 s apart are the same picture; → moves it one
/// step (a new picture that then stays); Space lets it run again.
#[test]
fn a_paused_life_stays_until_a_step() {
    let Some(d) = setup(400, 300) else { return };
    let life = common::playground_file("life.wgsl");
    let app = App::start(
        &d.name,
        &["run", life.to_str().unwrap(), "--size", "320x240", "--hide-overlay"],
    );
    wait_pixel(&d.name, 160, 120, "life", &app, |p| p != [0, 0, 0]);
    std::thread::sleep(Duration::from_secs(2));
    if !key(&d.name, "space") {
        return;
    }
    std::thread::sleep(Duration::from_millis(500));
    let a = grab(&d.name).unwrap();
    std::thread::sleep(Duration::from_secs(2));
    let b = grab(&d.name).unwrap();
    let differ = |x: &image::RgbImage, y: &image::RgbImage| x.pixels().zip(y.pixels()).filter(|(p, q)| p != q).count();
    if differ(&a, &b) > 0 {
        a.save(x11::tmp("paused-life-a.png")).unwrap();
        b.save(x11::tmp("paused-life-b.png")).unwrap();
    }
    assert_eq!(
        differ(&a, &b),
        0,
        "a paused life.wgsl changed (paused-life-a/b.png); app said: {}",
        app.log()
    );
    key(&d.name, "Right");
    let t0 = Instant::now();
    let stepped = loop {
        let c = grab(&d.name).unwrap();
        if differ(&b, &c) > 0 {
            break c;
        }
        assert!(
            t0.elapsed() < common::patient(Duration::from_secs(30)),
            "→ did not step life.wgsl"
        );
        std::thread::sleep(Duration::from_millis(100));
    };
    eprintln!("one step changed {} pixels", differ(&b, &stepped));
    std::thread::sleep(Duration::from_millis(500));
    let settled = grab(&d.name).unwrap();
    std::thread::sleep(Duration::from_secs(2));
    assert_eq!(
        differ(&settled, &grab(&d.name).unwrap()),
        0,
        "after one step, life.wgsl kept moving"
    );
    key(&d.name, "space");
    let t0 = Instant::now();
    while differ(&settled, &grab(&d.name).unwrap()) == 0 {
        assert!(
            t0.elapsed() < common::patient(Duration::from_secs(30)),
            "Space did not let life.wgsl run again"
        );
        std::thread::sleep(Duration::from_millis(200));
    }
}

/// A shader with an error at start: the window opens on the default shader (the error
/// said in the terminal and shown), and the save that fixes it shows on screen.
#[test]
fn a_window_opens_on_a_broken_shader_and_shows_the_fix() {
    let Some(d) = setup(800, 600) else { return };
    let file = common::shader_in(
        "window",
        "broken-start",
        "fn fragment(in: Fragment) -> vec4<f32> {\n    return vec4<f32>(0.0, 1.0, 0.0, 1.0) * nope;\n}\n",
    );
    let app = App::start(&d.name, &["run", file.to_str().unwrap(), "--size", "640x480"]);
    // the default shader's lit sphere, above the error box (a broken start used to exit
    // at once, with status 1)
    wait_pixel(&d.name, 320, 200, "the default shader", &app, |p| p[0] > 100);
    let log = app.log();
    assert!(log.contains("live.wgsl:2:44"), "the error was not said: {log}");
    assert!(log.contains("showing the default shader"), "{log}");
    // another error, saved as sed -i does (a new file renamed over the old, which the
    // watch sees as several events), and then the same text again: said once
    let broken = "fn fragment(in: Fragment) -> vec4<f32> {\n    return vec4<f32>(0.0, 1.0, 0.0, 1.0) * nope2;\n}\n";
    let tmp = file.with_file_name("sedAbC123");
    std::fs::write(&tmp, broken).unwrap();
    std::fs::rename(&tmp, &file).unwrap();
    let t0 = Instant::now();
    while !app.log().contains("`nope2`") {
        assert!(
            t0.elapsed() < common::patient(Duration::from_secs(30)),
            "no error for nope2: {}",
            app.log()
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    std::fs::write(&file, broken).unwrap();
    std::thread::sleep(common::patient(Duration::from_secs(2)));
    let said = app.log().matches("identifier: `nope2`").count();
    assert_eq!(said, 1, "one save's error was said {said} times: {}", app.log());
    std::fs::write(
        &file,
        "fn fragment(in: Fragment) -> vec4<f32> {\n    return vec4<f32>(0.0, 1.0, 0.0, 1.0);\n}\n",
    )
    .unwrap();
    wait_pixel(&d.name, 320, 200, "the fixed shader", &app, |p| p == [0, 255, 0]);
    assert!(app.log().contains("shader fixed"), "{}", app.log());
}

/// A bad save of a still shader shows its error box at once: a still window draws
/// nothing, but a reload's result is news the overlay presents (it was printed in the
/// terminal and not shown until some input came).
#[test]
fn a_bad_save_shows_its_error_in_a_still_window() {
    let Some(d) = setup(800, 600) else { return };
    let red = "fn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(1.0, 0.0, 0.0, 1.0); }\n";
    let file = common::shader_in("window", "still-error", red);
    let app = App::start(&d.name, &["run", file.to_str().unwrap(), "--size", "640x480"]);
    wait_pixel(&d.name, 320, 240, "the red sphere", &app, |p| p == [255, 0, 0]);
    // the lower left, where the error box comes: the background's grey-blue now
    let before = grab(&d.name).unwrap().get_pixel(30, 440).0;
    std::thread::sleep(Duration::from_secs(1));
    std::fs::write(&file, "fn fragment(in: Fragment) -> vec4<f32> { return nope; }\n").unwrap();
    let t0 = Instant::now();
    while !app.log().contains("`nope`") {
        assert!(
            t0.elapsed() < common::patient(Duration::from_secs(30)),
            "no error: {}",
            app.log()
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    wait_pixel(&d.name, 30, 440, "the error box", &app, |p| p != before);
    // the last good picture stays
    assert_eq!(grab(&d.name).unwrap().get_pixel(320, 200).0, [255, 0, 0]);
}

/// The shader's keyboard under a real display: a held key is down, a press toggles, and
/// letting go puts it up again (xdotool sends the keys). Headless, every key is up.
#[test]
fn the_shaders_keyboard_follows_the_keys() {
    if common::gpu().is_none() {
        return;
    }
    let dir = tmp("keyboard");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("keys.wgsl");
    // red while A (65) is held, blue once T (84) toggled, green otherwise
    let colour = "fn keyed() -> vec4<f32> {\n    if key_down(65u) { return vec4<f32>(1.0, 0.0, 0.0, 1.0); }\n    \
                  if key_toggled(84u) { return vec4<f32>(0.0, 0.0, 1.0, 1.0); }\n    return vec4<f32>(0.0, 1.0, 0.0, 1.0);\n}\n\
                  fn fragment(in: Fragment) -> vec4<f32> { return keyed(); }\n\
                  fn background(pixel: vec2<f32>) -> vec4<f32> { return keyed(); }\n";
    std::fs::write(&file, colour).unwrap();
    let still = headless(&[file.to_str().unwrap(), "--size", "64x48"], &dir.join("headless.png"));
    assert_eq!(still.get_pixel(32, 24).0, [0, 255, 0, 255], "headless: every key up");
    let Some(d) = x11::grabbable_display(800, 600) else {
        return;
    };
    let args = ["run", file.to_str().unwrap(), "--size", "640x480"];
    let app = App::start_in(&d.name, &args, Some(&dir), &[]);
    let is = |c: [u8; 3]| move |p: [u8; 3]| p == c;
    wait_pixel(
        &d.name,
        400,
        300,
        "the first frame, every key up",
        &app,
        is([0, 255, 0]),
    );
    assert!(x11::xdotool(&d.name, &["windowfocus", "--sync", "keydown", "a"]));
    wait_pixel(&d.name, 400, 300, "A held down", &app, is([255, 0, 0]));
    assert!(x11::xdotool(&d.name, &["windowfocus", "--sync", "keyup", "a"]));
    wait_pixel(&d.name, 400, 300, "A let go", &app, is([0, 255, 0]));
    x11::key(&d.name, "t");
    wait_pixel(&d.name, 400, 300, "T toggled on", &app, is([0, 0, 255]));
    x11::key(&d.name, "t");
    wait_pixel(&d.name, 400, 300, "T toggled off", &app, is([0, 255, 0]));
}

/// life.wgsl paints live cells where Shift + drag touches the mesh: scene_at() gives the
/// uv under the pointer, and the cells there turn yellow (with no soup, none were).
#[test]
fn life_paints_cells_under_the_pointer() {
    if common::gpu().is_none() {
        return;
    }
    let Some(d) = x11::grabbable_display(800, 600) else {
        return;
    };
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let args = [
        "run",
        "playground/life.wgsl",
        "--size",
        "640x480",
        "--hide-overlay",
        "--set",
        "soup=0",
    ];
    let app = App::start_in(&d.name, &args, Some(root), &[]);
    // the torus's near side, below the hole
    let (x, y) = (320u32, 420u32);
    let yellow = |img: &image::RgbImage| {
        (x - 40..x + 40)
            .flat_map(|px| (y - 25..y + 25).map(move |py| (px, py)))
            .filter(|&(px, py)| {
                let p = img.get_pixel(px, py).0;
                p[0] > 120 && p[1] > 90 && p[2] < 90
            })
            .count()
    };
    // the mesh is drawn (its lit grey-blue), with no live cells near the pointer
    let before = wait_pixel(&d.name, x, y, "the torus under the pointer", &app, |p| p[2] > 40);
    assert_eq!(yellow(&before), 0, "live cells before any painting");
    let (xs, ys, x2) = (x.to_string(), y.to_string(), (x + 20).to_string());
    assert!(x11::xdotool(
        &d.name,
        &[
            "mousemove",
            &xs,
            &ys,
            "keydown",
            "shift",
            "mousedown",
            "1",
            "mousemove",
            &x2,
            &ys
        ]
    ));
    let deadline = Instant::now() + Duration::from_secs(30);
    let mut painted = 0;
    while Instant::now() < deadline && painted < 20 {
        painted = yellow(&grab(&d.name).unwrap());
        std::thread::sleep(Duration::from_millis(100));
    }
    assert!(x11::xdotool(&d.name, &["mouseup", "1", "keyup", "shift"]));
    assert!(
        painted >= 20,
        "{painted} yellow pixels near the pointer while painting; app said: {}",
        app.log()
    );
    // the camera stayed: the drag did not orbit (the hole is still at the centre)
    let after = grab(&d.name).unwrap();
    assert!(
        after.get_pixel(320, 240).0[2] < 60,
        "the camera moved: {:?}",
        after.get_pixel(320, 240).0
    );
}
