//! A real X display for the window tests: a private Xvfb, screenshots with xwd, the app
//! as a child process with its log, and keys and sizes through xdotool.
#![allow(dead_code)]

use std::io::Read;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

pub fn ci() -> bool {
    std::env::var("CI").is_ok_and(|v| v == "true")
}

/// An X display the tests use: $DISPLAY, or a private Xvfb they start (see `display`).
pub struct Display {
    pub name: String,
    xvfb: Option<Child>,
}

impl Drop for Display {
    fn drop(&mut self) {
        if let Some(x) = &mut self.xvfb {
            // SIGTERM lets Xvfb remove its socket and lock file; SIGKILL would leave them
            let _ = Command::new("kill").args(["-TERM", &x.id().to_string()]).status();
            let deadline = Instant::now() + crate::common::patient(Duration::from_secs(5));
            while x.try_wait().ok().flatten().is_none() && Instant::now() < deadline {
                std::thread::sleep(Duration::from_millis(20));
            }
            let _ = x.kill();
            let _ = x.wait();
        }
    }
}

/// $DISPLAY, or a private Xvfb on a free display number (Xvfb picks it with
/// -displayfd and writes it once it accepts connections). Skips without one outside CI.
pub fn display() -> Option<Display> {
    if let Ok(d) = std::env::var("DISPLAY") {
        if !d.is_empty() && std::env::var("RASTERTOY_TEST_OWN_XVFB").is_err() {
            return Some(Display { name: d, xvfb: None });
        }
    }
    private_display(1024, 768)
}

/// [`private_display`], once a screenshot of it works (skips, outside CI, without xwd).
pub fn grabbable_display(w: u32, h: u32) -> Option<Display> {
    let d = private_display(w, h)?;
    grab(&d.name)?;
    Some(d)
}

/// A private Xvfb with a `w`×`h` screen, whatever $DISPLAY is: for tests that send keys
/// or need a large screen. Skips without Xvfb outside CI.
pub fn private_display(w: u32, h: u32) -> Option<Display> {
    let screen = format!("{w}x{h}x24");
    let child = Command::new("Xvfb")
        // -noreset: an X server resets when its last client leaves, and a client that
        // connects during the reset is refused ("Failed to open connection to X
        // server"): tests that open one window after another saw it
        .args([
            "-displayfd",
            "1",
            "-screen",
            "0",
            &screen,
            "-nolisten",
            "tcp",
            "-noreset",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn();
    let mut child = match child {
        Ok(c) => c,
        Err(e) => {
            if ci() {
                panic!("CI=true and Xvfb cannot start: {e} (apt-get install xvfb)");
            }
            super::common::skip(&format!("no Xvfb ({e})"));
            return None;
        }
    };
    let mut line = String::new();
    let mut out = std::io::BufReader::new(child.stdout.take().expect("piped"));
    let _ = std::io::BufRead::read_line(&mut out, &mut line);
    let n: u32 = line
        .trim()
        .parse()
        .unwrap_or_else(|_| panic!("Xvfb did not report a display ({line:?})"));
    Some(Display {
        name: format!(":{n}"),
        xvfb: Some(child),
    })
}

/// Runs xdotool on `display` on the rastertoy window; false when xdotool is missing
/// (outside CI).
pub fn xdotool(display: &str, args: &[&str]) -> bool {
    let mut all = vec!["search", "--sync", "--name", "rastertoy"];
    all.extend_from_slice(args);
    match Command::new("xdotool").args(&all).env("DISPLAY", display).output() {
        Ok(o) => {
            assert!(
                o.status.success(),
                "xdotool {all:?}: {}",
                String::from_utf8_lossy(&o.stderr)
            );
            true
        }
        Err(e) if ci() => panic!("CI=true and xdotool is missing: {e} (apt-get install xdotool)"),
        Err(e) => {
            super::common::skip(&format!("no xdotool ({e})"));
            false
        }
    }
}

/// Presses `key` in the rastertoy window (focused first: Xvfb has no window manager).
pub fn key(display: &str, key: &str) -> bool {
    xdotool(display, &["windowfocus", "--sync", "key", key])
}

/// A private XDG_RUNTIME_DIR (mode 0700) for the processes the tests start, so that
/// the window system's libraries do not complain that none is set.
pub fn runtime_dir() -> PathBuf {
    use std::os::unix::fs::PermissionsExt;
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("xdg-runtime");
    std::fs::create_dir_all(&dir).unwrap();
    let _ = std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700));
    dir
}

pub fn tmp(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("window");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

pub fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_rastertoy")
}

/// The X display's root window as RGB rows, read with xwd.
pub fn grab(display: &str) -> Option<image::RgbImage> {
    let out = Command::new("xwd")
        .args(["-root", "-silent", "-display", display])
        .output();
    let out = match out {
        Ok(o) if o.status.success() => o.stdout,
        Ok(o) => panic!("xwd failed: {}", String::from_utf8_lossy(&o.stderr)),
        Err(e) => {
            if ci() {
                panic!("CI=true and xwd is missing: {e} (apt-get install x11-apps)");
            }
            super::common::skip(&format!("no xwd ({e})"));
            return None;
        }
    };
    let word = |i: usize| u32::from_be_bytes(out[4 * i..4 * i + 4].try_into().unwrap()) as usize;
    let (header, width, height, bpp, bpl, ncolors) = (word(0), word(4), word(5), word(11), word(12), word(19));
    assert_eq!(bpp, 32, "expected a 24-bit Xvfb screen with 32-bit pixels");
    let base = header + ncolors * 12;
    let mut img = image::RgbImage::new(width as u32, height as u32);
    for y in 0..height {
        for x in 0..width {
            let p = base + y * bpl + 4 * x;
            img.put_pixel(x as u32, y as u32, image::Rgb([out[p + 2], out[p + 1], out[p]]));
        }
    }
    Some(img)
}

/// One of a process's threads, from /proc.
#[derive(Debug)]
pub struct Thread {
    pub tid: String,
    pub name: String,
    pub nice: i64,
    /// CPU seconds used so far
    pub cpu: f64,
}

pub struct App {
    pub child: Child,
    stderr: Arc<Mutex<String>>,
}

impl Drop for App {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl App {
    pub fn start(display: &str, args: &[&str]) -> App {
        App::start_in(display, args, None, &[])
    }

    /// [`App::start`] in folder `cwd`, with more environment.
    pub fn start_in(display: &str, args: &[&str], cwd: Option<&std::path::Path>, env: &[(&str, &str)]) -> App {
        let mut cmd = Command::new(bin());
        cmd.args(args)
            .env("DISPLAY", display)
            .env_remove("WAYLAND_DISPLAY")
            .env("XDG_RUNTIME_DIR", runtime_dir())
            .envs(env.iter().copied());
        if let Some(d) = cwd {
            cmd.current_dir(d);
        }
        let mut child = cmd.stderr(Stdio::piped()).stdout(Stdio::null()).spawn().unwrap();
        let stderr = Arc::new(Mutex::new(String::new()));
        let sink = stderr.clone();
        let mut pipe = child.stderr.take().unwrap();
        std::thread::spawn(move || {
            let mut buf = [0u8; 4096];
            while let Ok(n) = pipe.read(&mut buf) {
                if n == 0 {
                    break;
                }
                sink.lock().unwrap().push_str(&String::from_utf8_lossy(&buf[..n]));
            }
        });
        App { child, stderr }
    }

    pub fn log(&self) -> String {
        self.stderr.lock().unwrap().clone()
    }

    /// Waits up to `limit` for the process to end; how long it took.
    pub fn wait_exit(&mut self, limit: Duration) -> Option<Duration> {
        let t0 = Instant::now();
        while t0.elapsed() < limit {
            if self.child.try_wait().unwrap().is_some() {
                return Some(t0.elapsed());
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        None
    }

    /// The CPU time the process has used so far (all its threads), in seconds.
    pub fn cpu_seconds(&self) -> f64 {
        self.threads_of(&format!("/proc/{}/stat", self.child.id()))
            .first()
            .map_or(0.0, |t| t.cpu)
    }

    /// The process's threads now: their names, nice values and CPU time.
    pub fn threads(&self) -> Vec<Thread> {
        let dir = format!("/proc/{}/task", self.child.id());
        let mut out = Vec::new();
        for e in std::fs::read_dir(&dir).into_iter().flatten().flatten() {
            out.extend(self.threads_of(&format!("{}/stat", e.path().display())));
        }
        out
    }

    /// The thread (or process) a /proc stat file describes, if it is still there.
    fn threads_of(&self, stat: &str) -> Vec<Thread> {
        let Ok(text) = std::fs::read_to_string(stat) else {
            return vec![];
        };
        let (Some(open), Some(close)) = (text.find('('), text.rfind(')')) else {
            return vec![];
        };
        let name = text[open + 1..close].to_string();
        // after the name: the state is field 3; utime 14, stime 15, nice 19
        let f: Vec<&str> = text[close + 1..].split_whitespace().collect();
        let num = |i: usize| f.get(i - 3).and_then(|v| v.parse::<i64>().ok()).unwrap_or(0);
        // SAFETY: sysconf reads a constant of the system
        let tick = unsafe { libc::sysconf(libc::_SC_CLK_TCK) }.max(1) as f64;
        vec![Thread {
            tid: text[..open].trim().to_string(),
            name,
            nice: num(19),
            cpu: (num(14) + num(15)) as f64 / tick,
        }]
    }

    /// The process's resident memory, in MiB.
    pub fn rss_mib(&self) -> f64 {
        let status = std::fs::read_to_string(format!("/proc/{}/status", self.child.id())).unwrap_or_default();
        status
            .lines()
            .find_map(|l| l.strip_prefix("VmRSS:"))
            .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
            .map_or(0.0, |kb| kb / 1024.0)
    }
}

/// Polls the X display until `pred` holds for the pixel at (x, y).
pub fn wait_pixel(d: &str, x: u32, y: u32, what: &str, app: &App, pred: impl Fn([u8; 3]) -> bool) -> image::RgbImage {
    wait_pixel_for(d, x, y, what, app, Duration::from_secs(30), pred)
}

/// Polls the X display for up to `limit` until `pred` holds for the pixel at (x, y).
pub fn wait_pixel_for(
    d: &str,
    x: u32,
    y: u32,
    what: &str,
    app: &App,
    limit: Duration,
    pred: impl Fn([u8; 3]) -> bool,
) -> image::RgbImage {
    // a limit for this machine's speed
    let limit = crate::common::patient(limit);
    let deadline = Instant::now() + limit;
    loop {
        let img = grab(d).expect("xwd");
        let p = img.get_pixel(x, y).0;
        if pred(p) {
            return img;
        }
        assert!(
            Instant::now() < deadline,
            "{what}: pixel ({x},{y}) is {p:?} after {limit:?}; app said: {}",
            app.log()
        );
        std::thread::sleep(Duration::from_millis(100));
    }
}

/// `rastertoy render ARGS -o OUT` (without panel names: the window's screenshot has none,
/// the overlay draws them), read back.
pub fn headless(args: &[&str], out: &std::path::Path) -> image::RgbaImage {
    let mut a = vec!["render", "--no-labels"];
    a.extend_from_slice(args);
    a.extend(["-o", out.to_str().unwrap()]);
    let o = Command::new(bin()).args(&a).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    image::open(out).unwrap().to_rgba8()
}
