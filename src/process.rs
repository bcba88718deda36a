//! What a command does to its own process: the signals that ask it to stop, what it
//! leaves behind when it ends at once (temporary files, child processes such as
//! ffmpeg), ending it, and a watchdog over its stages so that one that hangs (a driver
//! stuck in a shader, an encoder that stopped reading) is named and ended.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicI32, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// The signal that asked this process to stop (0: none).
static STOP: AtomicI32 = AtomicI32::new(0);

/// The signal that asked this process to stop (SIGINT, SIGTERM), if one did.
pub fn stop_requested() -> Option<i32> {
    Some(STOP.load(Ordering::SeqCst)).filter(|&s| s != 0)
}

extern "C" fn on_signal(sig: libc::c_int) {
    if STOP.swap(sig, Ordering::SeqCst) != 0 {
        // the second time: at once (files under their final names are complete)
        // SAFETY: _exit is async-signal-safe
        unsafe { libc::_exit(128 + sig) }
    }
}

/// Ctrl-C and SIGTERM ask the work to stop where it can (after the frame in flight, between
/// a poster's pieces: [`stop_requested`]); a second one ends the process at once. A file
/// past `ulimit -f` is an error of the write (EFBIG) instead of SIGXFSZ, which would kill
/// the process without a word and leave its temporary file.
pub fn catch_signals() {
    #[cfg(unix)]
    // SAFETY: the handler only stores to an atomic, or ends the process
    unsafe {
        libc::signal(libc::SIGINT, on_signal as *const () as libc::sighandler_t);
        libc::signal(libc::SIGTERM, on_signal as *const () as libc::sighandler_t);
        libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
    }
}

/// Whether stdout was closed when the process began ([`mark_stdout_closed`]).
static STDOUT_CLOSED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// The calling thread's id (its name in /proc/self/task).
pub fn thread_id() -> i64 {
    // SAFETY: gettid has no arguments and cannot fail
    unsafe { libc::syscall(libc::SYS_gettid) }
}

/// The ids of this process's threads now.
pub fn thread_ids() -> Vec<i64> {
    std::fs::read_dir("/proc/self/task")
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| e.file_name().to_str()?.parse().ok())
        .collect()
}

/// Puts thread `tid` of this process at the lowest CPU priority (nice 19): work that goes
/// on after nobody waits for it (a compile a newer save replaced, which a driver cannot
/// stop) then takes only the CPU nothing else wants. Threads it starts afterwards inherit
/// the priority; it cannot be raised again.
pub fn lowest_priority(tid: i64) {
    // SAFETY: a plain syscall; a failure (the thread has ended) leaves everything as it was
    let ok = unsafe { libc::setpriority(libc::PRIO_PROCESS, tid as libc::id_t, 19) == 0 };
    if !ok {
        log::debug!(
            "cannot lower thread {tid}'s priority: {}",
            std::io::Error::last_os_error()
        );
    }
}

/// Records that stdout was closed when the process began (`>&-`). Rust's runtime opens
/// /dev/null on a closed standard descriptor before `main`, so the binary asks from a
/// constructor that runs before it (src/main.rs).
pub fn mark_stdout_closed() {
    STDOUT_CLOSED.store(true, Ordering::SeqCst);
}

/// Whether stdout was closed when the process began: what is written there goes nowhere.
pub fn stdout_closed() -> bool {
    STDOUT_CLOSED.load(Ordering::SeqCst)
}

/// What a process ending at once must not leave: temporary files not yet renamed into
/// place, and child processes (ffmpeg in its own process group).
struct Leftovers {
    files: Vec<PathBuf>,
    children: Vec<u32>,
}

static LEFTOVERS: Mutex<Leftovers> = Mutex::new(Leftovers {
    files: Vec::new(),
    children: Vec::new(),
});

fn leftovers() -> std::sync::MutexGuard<'static, Leftovers> {
    LEFTOVERS.lock().unwrap_or_else(|e| e.into_inner())
}

/// A temporary file, removed when dropped unless [`Temporary::commit`] renamed it into
/// place, and by [`exit_now`] when the process ends first.
#[derive(Debug)]
pub struct Temporary {
    path: PathBuf,
    done: bool,
}

impl Temporary {
    /// Takes care of `path`, a temporary file just made.
    pub fn new(path: PathBuf) -> Temporary {
        leftovers().files.push(path.clone());
        Temporary { path, done: false }
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Renames the file to `to`; on failure it is removed.
    pub fn commit(mut self, to: &Path) -> std::io::Result<()> {
        let renamed = std::fs::rename(&self.path, to);
        if renamed.is_ok() {
            self.done = true;
            forget_file(&self.path);
        }
        renamed
    }
}

impl Temporary {
    /// Gives the file the name `to` only if no file has it (a link, then the temporary
    /// name removed): an [`std::io::ErrorKind::AlreadyExists`] error otherwise, and the
    /// file is removed. Where links cannot be made, a rename after a check.
    pub fn commit_new(mut self, to: &Path) -> std::io::Result<()> {
        match std::fs::hard_link(&self.path, to) {
            Ok(()) => {
                let _ = std::fs::remove_file(&self.path);
                self.done = true;
                forget_file(&self.path);
                Ok(())
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => Err(e),
            Err(_) if to.symlink_metadata().is_ok() => Err(std::io::ErrorKind::AlreadyExists.into()),
            Err(_) => self.commit(to),
        }
    }
}

fn forget_file(path: &Path) {
    leftovers().files.retain(|f| f != path);
}

impl Drop for Temporary {
    fn drop(&mut self) {
        if !self.done {
            let _ = std::fs::remove_file(&self.path);
            forget_file(&self.path);
        }
    }
}

/// Kills child `pid` if the process ends at once ([`exit_now`]), until [`forget_child`].
pub fn register_child(pid: u32) {
    leftovers().children.push(pid);
}

pub fn forget_child(pid: u32) {
    leftovers().children.retain(|&c| c != pid);
}

/// Flushes stdout and stderr, kills the child processes and removes the temporary files
/// this process registered, and ends it at once with `code`: without C exit handlers
/// (Mesa's window-system code can leave one of an unloaded library behind, and exit()
/// then crashes in it) and without waiting for the GPU (a driver may be stuck in a
/// shader; its teardown would wait for the work in flight).
pub fn exit_now(code: i32) -> ! {
    use std::io::Write;
    // a thread stuck while holding the lock must not keep the process from ending
    if let Ok(l) = LEFTOVERS.try_lock().or_else(|_| {
        std::thread::sleep(Duration::from_millis(50));
        LEFTOVERS.try_lock()
    }) {
        for &pid in &l.children {
            // SAFETY: signals a child this process started
            unsafe { libc::kill(pid as i32, libc::SIGKILL) };
        }
        for f in &l.files {
            let _ = std::fs::remove_file(f);
        }
    }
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

    fn lock(&self) -> std::sync::MutexGuard<'_, Option<(T, Instant)>> {
        self.current.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// A new stage begins now.
    pub fn set(&self, stage: T) {
        *self.lock() = Some((stage, Instant::now()));
    }

    /// The stage in progress goes on, described as `stage` now (its time runs on).
    pub fn update(&self, stage: T) {
        let mut s = self.lock();
        let since = s.as_ref().map_or_else(Instant::now, |(_, t)| *t);
        *s = Some((stage, since));
    }

    /// No stage is in progress.
    pub fn clear(&self) {
        *self.lock() = None;
    }
}
