//! What a command does to its own process: end it at once, and watch its stages so
//! that one that hangs (a driver stuck in a shader) is named and ended.

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Flushes stdout and stderr and ends the process at once with `code`: without C exit
/// handlers (Mesa's window-system code can leave one of an unloaded library behind,
/// and exit() then crashes in it) and without waiting for the GPU (a driver may be
/// stuck in a shader; its teardown would wait for the work in flight).
pub fn exit_now(code: i32) -> ! {
    use std::io::Write;
    let _ = std::io::stdout().flush();
    let _ = std::io::stderr().flush();
    // SAFETY: _exit takes any status and never returns; nothing after it runs
    unsafe { libc::_exit(code) }
}

/// What a [`Watchdog`] reports about the stage in progress.
pub enum Alarm<'a, T> {
    /// the stage has run this long (every 5 s, once it has run 3 s)
    Still(&'a T, Duration),
    /// the stage has run past the timeout; the watchdog stops after this call, which
    /// normally ends the process
    Timeout(&'a T, Duration),
}

/// Watches the stage a command is in (set with [`Watchdog::set`]) on a thread of its own.
pub struct Watchdog<T> {
    current: Arc<Mutex<Option<(T, Instant)>>>,
}

impl<T: Clone + Send + 'static> Watchdog<T> {
    /// Starts watching: `alarm` hears of a stage that is slow, and of one that has run
    /// `timeout` seconds (0: never).
    pub fn start(timeout: f64, alarm: impl Fn(Alarm<'_, T>) + Send + 'static) -> Watchdog<T> {
        let current: Arc<Mutex<Option<(T, Instant)>>> = Arc::new(Mutex::new(None));
        let watched = current.clone();
        std::thread::spawn(move || {
            let mut said = Instant::now();
            loop {
                std::thread::sleep(Duration::from_millis(200));
                let Some((stage, since)) = watched.lock().unwrap_or_else(|e| e.into_inner()).clone() else {
                    continue;
                };
                let t = since.elapsed();
                if timeout > 0.0 && t.as_secs_f64() > timeout {
                    alarm(Alarm::Timeout(&stage, t));
                    return;
                }
                if t > Duration::from_secs(3) && said.elapsed() > Duration::from_secs(5) {
                    alarm(Alarm::Still(&stage, t));
                    said = Instant::now();
                }
            }
        });
        Watchdog { current }
    }

    /// A new stage begins now.
    pub fn set(&self, stage: T) {
        *self.current.lock().unwrap_or_else(|e| e.into_inner()) = Some((stage, Instant::now()));
    }

    /// No stage is in progress.
    pub fn clear(&self) {
        *self.current.lock().unwrap_or_else(|e| e.into_inner()) = None;
    }
}
