//! The live loop under the faults of a bad day, in a real window under Xvfb, as a user
//! hits them: a shader that takes minutes to compile, one that takes seconds a frame, a
//! folder deleted and made again, a mesh too large, a window larger than a render
//! target, a storm of saves. Each test has an Xvfb of its own (keys go to its window).

mod common;
mod x11;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
use x11::{grab, key, private_display, wait_pixel, wait_pixel_for, xdotool, App, Display};

const RED: &str = "fn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(1.0, 0.0, 0.0, 1.0); }\n";
const GREEN: &str = "fn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(0.0, 1.0, 0.0, 1.0); }\n";
/// lavapipe takes minutes to compile this (a 331 s render at 8×8, before rastertoy
/// warmed shaders up on a device of their own)
const SLOW_COMPILE: &str = "var<private> big: array<vec4<f32>, 1024>;\n\
    fn fragment(in: Fragment) -> vec4<f32> { big[u32(in.pixel.x)] = vec4<f32>(1.0); return big[u32(in.pixel.y)]; }\n";

/// Seconds a frame on lavapipe: 65 000 sines a pixel (lavapipe stops any loop after
/// 65 535 iterations, so a longer one would not be heavier).
fn heavy(k: u32) -> String {
    format!(
        "fn fragment(in: Fragment) -> vec4<f32> {{\n    var s = 0.0;\n    \
         for (var i = 0u; i < 65000u; i++) {{ s += sin(f32(i) * in.uv.x + {k}.0); }}\n    \
         return vec4<f32>(fract(s), 0.0, 1.0, 1.0);\n}}\n"
    )
}

fn dir(name: &str) -> PathBuf {
    let d = x11::tmp(&format!("faults-{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The window on `shader` (320×240, overlay hidden, a sphere in the middle).
fn open(d: &Display, shader: &Path, extra: &[&str]) -> App {
    let mut args = vec!["run", shader.to_str().unwrap(), "--size", "320x240", "--hide-overlay"];
    if !extra.contains(&"--mesh") {
        args.extend_from_slice(&["--mesh", "builtin:sphere:24"]);
    }
    args.extend_from_slice(extra);
    App::start(&d.name, &args)
}

/// One fault test at a time: each measures times and memory of a window under load,
/// which two of them side by side on a 2-core machine would distort.
fn serial() -> std::sync::MutexGuard<'static, ()> {
    static ONE: std::sync::Mutex<()> = std::sync::Mutex::new(());
    ONE.lock().unwrap_or_else(|e| e.into_inner())
}

fn setup(name: &str) -> Option<(Display, PathBuf)> {
    common::gpu()?;
    let d = x11::grabbable_display(640, 480)?;
    Some((d, dir(name)))
}

/// Esc ends the process within 1 s, whatever the GPU is doing.
fn esc_quits(d: &Display, app: &mut App, when: &str) {
    if !key(&d.name, "Escape") {
        return;
    }
    let t = app.wait_exit(common::patient(Duration::from_secs(1)));
    assert!(
        t.is_some(),
        "{when}: Esc did not end the process within {:?}; app said: {}",
        common::patient(Duration::from_secs(1)),
        app.log()
    );
    eprintln!(
        "{when}: Esc ended the process in {:.0} ms",
        t.unwrap().as_secs_f64() * 1e3
    );
}

#[test]
fn a_shader_that_takes_minutes_to_compile_never_holds_the_window() {
    let _one = serial();
    let Some((d, dir)) = setup("slow-compile") else { return };
    let file = dir.join("live.wgsl");
    std::fs::write(&file, RED).unwrap();
    let mut app = open(&d, &file, &[]);
    wait_pixel(&d.name, 160, 120, "the first shader", &app, |p| p == [255, 0, 0]);
    std::fs::write(&file, SLOW_COMPILE).unwrap();
    let saved = Instant::now();
    std::thread::sleep(Duration::from_secs(1));
    // the last good picture stays while the slow one builds
    assert_eq!(grab(&d.name).unwrap().get_pixel(160, 120).0, [255, 0, 0]);
    std::fs::write(&file, GREEN).unwrap();
    wait_pixel_for(
        &d.name,
        160,
        120,
        "the good save after the slow one",
        &app,
        Duration::from_secs(10),
        |p| p == [0, 255, 0],
    );
    eprintln!(
        "the good save showed {:.1} s after the slow one",
        saved.elapsed().as_secs_f64()
    );
    assert!(saved.elapsed() < common::patient(Duration::from_secs(10)));
    // the slow compile goes on (a driver's compile cannot be stopped), at the lowest
    // priority: the threads busy for it (the window is still) take only the CPU nothing
    // else wants
    let before = app.threads();
    std::thread::sleep(Duration::from_secs(1));
    let busy: Vec<_> = app
        .threads()
        .into_iter()
        .filter(|t| {
            let was = before.iter().find(|b| b.tid == t.tid).map_or(0.0, |b| b.cpu);
            t.cpu - was > 0.3
        })
        .collect();
    eprintln!("threads busy in the second after the good save: {busy:?}");
    assert!(!busy.is_empty(), "nothing is compiling: {:?}", app.threads());
    assert!(
        busy.iter().all(|t| t.nice == 19),
        "a replaced build runs above the lowest priority: {busy:?}"
    );
    // the slow compile is still running on its own device: Esc does not wait for it
    esc_quits(&d, &mut app, "with a compile still running");

    // and Esc while the slow one is building, with nothing after it
    std::fs::write(&file, RED).unwrap();
    let mut app = open(&d, &file, &[]);
    wait_pixel(&d.name, 160, 120, "the first shader", &app, |p| p == [255, 0, 0]);
    std::fs::write(&file, SLOW_COMPILE).unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    esc_quits(&d, &mut app, "while the slow shader builds");
}

#[test]
fn a_shader_that_takes_seconds_a_frame_never_holds_the_window() {
    let _one = serial();
    let Some((d, dir)) = setup("heavy") else { return };
    let file = dir.join("live.wgsl");
    std::fs::write(&file, RED).unwrap();
    let mut app = open(&d, &file, &[]);
    wait_pixel(&d.name, 160, 120, "the first shader", &app, |p| p == [255, 0, 0]);
    std::fs::write(&file, heavy(0)).unwrap();
    let saved = Instant::now();
    std::thread::sleep(Duration::from_secs(1));
    std::fs::write(&file, GREEN).unwrap();
    wait_pixel_for(
        &d.name,
        160,
        120,
        "the good save after the heavy one",
        &app,
        Duration::from_secs(10),
        |p| p == [0, 255, 0],
    );
    eprintln!(
        "the good save showed {:.1} s after the heavy one",
        saved.elapsed().as_secs_f64()
    );
    // a heavy frame in progress: Esc does not wait for it
    std::fs::write(&file, heavy(1)).unwrap();
    std::thread::sleep(Duration::from_secs(3));
    assert!(app.child.try_wait().unwrap().is_none(), "the app exited: {}", app.log());
    esc_quits(&d, &mut app, "in the middle of a heavy frame");
}

#[test]
fn the_watch_survives_its_folder_being_deleted_and_made_again() {
    let _one = serial();
    let Some((d, dir)) = setup("folder") else { return };
    let shaders = dir.join("shaders");
    std::fs::create_dir_all(&shaders).unwrap();
    let file = shaders.join("live.wgsl");
    std::fs::write(&file, RED).unwrap();
    let app = open(&d, &file, &[]);
    wait_pixel(&d.name, 160, 120, "the first shader", &app, |p| p == [255, 0, 0]);
    // what `git checkout` or a regenerated folder does
    std::fs::remove_dir_all(&shaders).unwrap();
    std::thread::sleep(Duration::from_millis(300));
    std::fs::create_dir_all(&shaders).unwrap();
    std::fs::write(&file, GREEN).unwrap();
    wait_pixel_for(
        &d.name,
        160,
        120,
        "a save in the new folder",
        &app,
        Duration::from_secs(10),
        |p| p == [0, 255, 0],
    );
    assert!(app.log().contains("watching it again"), "{}", app.log());
    // and again: the second folder is watched as the first was
    std::fs::remove_dir_all(&shaders).unwrap();
    std::fs::create_dir_all(&shaders).unwrap();
    std::fs::write(&file, RED).unwrap();
    wait_pixel_for(
        &d.name,
        160,
        120,
        "a save in the third folder",
        &app,
        Duration::from_secs(10),
        |p| p == [255, 0, 0],
    );
    // the file replaced by a symlink to a file elsewhere: edits of the target show
    let elsewhere = dir.join("elsewhere");
    std::fs::create_dir_all(&elsewhere).unwrap();
    let target = elsewhere.join("real.wgsl");
    std::fs::write(&target, GREEN).unwrap();
    std::fs::remove_file(&file).unwrap();
    std::os::unix::fs::symlink(&target, &file).unwrap();
    wait_pixel_for(&d.name, 160, 120, "the symlink", &app, Duration::from_secs(10), |p| {
        p == [0, 255, 0]
    });
    std::thread::sleep(Duration::from_millis(500));
    std::fs::write(&target, RED).unwrap();
    wait_pixel_for(
        &d.name,
        160,
        120,
        "an edit of the symlink's target",
        &app,
        Duration::from_secs(10),
        |p| p == [255, 0, 0],
    );
    assert!(app.log().contains("is a symlink"), "{}", app.log());
}

#[test]
fn a_mesh_past_the_limits_keeps_the_old_one_and_says_why() {
    let _one = serial();
    let Some((d, dir)) = setup("mesh") else { return };
    let file = dir.join("live.wgsl");
    std::fs::write(&file, GREEN).unwrap();
    let obj = dir.join("quad.obj");
    std::fs::write(&obj, "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nf 1 2 3\nf 1 3 4\n").unwrap();
    // a budget of 100 MiB of GPU memory for meshes, which 12 million triangles pass
    let args = [
        "run",
        file.to_str().unwrap(),
        "--size",
        "320x240",
        "--hide-overlay",
        "--mesh",
        obj.to_str().unwrap(),
    ];
    let app = x11::App::start_in(&d.name, &args, None, &[("RASTERTOY_GPU_MEMORY_MB", "100")]);
    wait_pixel(&d.name, 160, 120, "the quad", &app, |p| p == [0, 255, 0]);
    std::thread::sleep(Duration::from_millis(500));
    let before = app.rss_mib();
    // 12 million triangles: 192 MB of GPU memory, past the budget
    let mut big = String::from("v 0 0 0\nv 1 0 0\nv 0 1 0\n");
    big.push_str(&"f 1 2 3\n".repeat(12_000_000));
    std::fs::write(&obj, &big).unwrap();
    drop(big);
    let deadline = Instant::now() + Duration::from_secs(30);
    while !app.log().contains("keeping the previous mesh") {
        assert!(Instant::now() < deadline, "no refusal; app said: {}", app.log());
        std::thread::sleep(Duration::from_millis(100));
    }
    let log = app.log();
    assert!(log.contains("12000000 triangles"), "{log}");
    assert!(!log.contains("mesh reloaded"), "{log}");
    std::thread::sleep(Duration::from_secs(2));
    assert_eq!(
        grab(&d.name).unwrap().get_pixel(160, 120).0,
        [0, 255, 0],
        "the old mesh went"
    );
    let after = app.rss_mib();
    eprintln!("resident memory: {before:.0} MiB before the save, {after:.0} MiB after the refusal");
    assert!(after - before < 64.0, "memory grew from {before:.0} to {after:.0} MiB");
    assert!(!app.log().contains("render failed"), "{}", app.log());
}

#[test]
fn a_window_larger_than_a_render_target_renders_scaled_and_stays_flat() {
    let _one = serial();
    common::gpu();
    let Some(d) = private_display(5120, 5120) else { return };
    let dir = dir("huge");
    let file = dir.join("live.wgsl");
    // the time in red: a new frame is a new colour
    std::fs::write(
        &file,
        "fn fragment(in: Fragment) -> vec4<f32> { return vec4<f32>(fract(globals.time * 0.37), 1.0, 0.0, 1.0); }\n",
    )
    .unwrap();
    // the frames' own log says when each is done: the test waits on frames, not seconds
    let mut args = vec!["run", file.to_str().unwrap(), "--size", "320x240", "--hide-overlay"];
    args.extend_from_slice(&["--mesh", "builtin:sphere:24"]);
    let app = App::start_in(&d.name, &args, None, &[("RUST_LOG", "rastertoy::live::frames=trace")]);
    wait_pixel(&d.name, 160, 120, "the first frame", &app, |p| p[1] == 255);
    if !xdotool(&d.name, &["windowsize", "--sync", "%@", "5000", "5000"]) {
        return;
    }
    let deadline = Instant::now() + Duration::from_secs(120);
    while !app.log().contains("scaling it to the window") {
        assert!(Instant::now() < deadline, "no word of scaling; app said: {}", app.log());
        std::thread::sleep(Duration::from_millis(200));
    }
    let done = |app: &App| app.log().matches("frame done in").count();
    // two frames at the new size: the read-back buffers (64 MiB each) become resident
    // as the first frames use them, a step, not growth; they also time the machine
    let (from, t0) = (done(&app), Instant::now());
    while done(&app) < from + 2 {
        assert!(
            t0.elapsed() < Duration::from_secs(300),
            "no two frames at 5000×5000 in 300 s; app said: {}",
            app.log()
        );
        std::thread::sleep(Duration::from_millis(250));
    }
    let each = t0.elapsed() / 2;
    // then frames keep coming, on a machine of any speed: three more, within ten times
    // what each took (and a minute); the resident memory is sampled as they come
    let (from, t1) = (done(&app), Instant::now());
    let limit = (each * 30).max(Duration::from_secs(60));
    let before = grab(&d.name).unwrap().get_pixel(2500, 2500).0;
    let mut rss = Vec::new();
    while done(&app) < from + 3 {
        assert!(
            t1.elapsed() < limit,
            "frames stopped coming: {} in {limit:?}, where each of the first two at 5000×5000 took {each:?}; app said: {}",
            done(&app) - from,
            app.log()
        );
        rss.push(app.rss_mib());
        std::thread::sleep(Duration::from_millis(250));
    }
    let after = grab(&d.name).unwrap().get_pixel(2500, 2500).0;
    // a frame's buffers come and go (64 MiB each at 4096×4096): compare the floors of
    // the first and the last third of the samples, not two samples
    let third = (rss.len() / 3).max(1);
    let floor = |m: &[f64]| m.iter().copied().fold(f64::MAX, f64::min);
    let (start, end) = (floor(&rss[..third]), floor(&rss[rss.len() - third..]));
    eprintln!(
        "5000×5000: two frames in {:?}, three more in {:?}; resident memory floor {start:.0} → {end:.0} MiB",
        each * 2,
        t1.elapsed()
    );
    assert_ne!(
        before[0], after[0],
        "three frames later the screen shows the same frame"
    );
    assert!(
        end - start < 64.0,
        "memory grew from {start:.0} to {end:.0} MiB: {rss:?}"
    );
    assert!(!app.log().contains("render failed"), "{}", app.log());
}

#[test]
fn a_thousand_mixed_saves_end_on_the_last_content_without_an_empty_file_error() {
    let _one = serial();
    let Some((d, dir)) = setup("storm") else { return };
    let file = dir.join("live.wgsl");
    std::fs::write(&file, RED).unwrap();
    let app = open(&d, &file, &[]);
    wait_pixel(&d.name, 160, 120, "the first shader", &app, |p| p == [255, 0, 0]);
    let colour = |i: usize| {
        format!(
            "fn fragment(in: Fragment) -> vec4<f32> {{ return vec4<f32>({:.4}, 0.0, 1.0, 1.0); }}\n",
            (i % 200) as f32 / 255.0
        )
    };
    let t0 = Instant::now();
    for i in 0..1000 {
        let text = if i == 999 { GREEN.to_string() } else { colour(i) };
        match i % 3 {
            // an editor that writes in place
            0 => std::fs::write(&file, &text).unwrap(),
            // one that truncates, then writes
            1 => {
                use std::io::Write;
                let mut f = std::fs::File::create(&file).unwrap();
                std::thread::sleep(Duration::from_millis(1));
                f.write_all(text.as_bytes()).unwrap();
            }
            // one that writes a temporary file and renames it over
            _ => {
                let tmp = dir.join(".live.wgsl.tmp");
                std::fs::write(&tmp, &text).unwrap();
                std::fs::rename(&tmp, &file).unwrap();
            }
        }
    }
    eprintln!("1000 saves in {:.2} s", t0.elapsed().as_secs_f64());
    wait_pixel_for(&d.name, 160, 120, "the last save", &app, Duration::from_secs(10), |p| {
        p == [0, 255, 0]
    });
    std::thread::sleep(Duration::from_millis(500));
    let log = app.log();
    assert!(!log.contains("is empty"), "{log}");
    assert!(!log.contains("error"), "{log}");
}
