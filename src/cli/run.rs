//! `rastertoy [run]`: the playground window.

use super::SessionArgs;
use rastertoy::live::{RunOptions, WindowError};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct RunArgs {
    #[command(flatten)]
    pub session: SessionArgs,
    /// Write a screenshot of the last frame's rendered pixels here when the window closes
    /// (by Esc, or after --exit-after frames)
    #[arg(long)]
    pub screenshot: Option<PathBuf>,
    /// Close the window after this many complete frames, or sooner once the picture is
    /// still (a window draws only when something changed; for scripts and tests)
    #[arg(long)]
    pub exit_after: Option<u64>,
    /// Start with the overlay hidden (F1 or Tab shows it)
    #[arg(long)]
    pub hide_overlay: bool,
}

pub fn run(args: RunArgs) -> ExitCode {
    // where the screenshot goes, before a window opens
    if let Some(path) = &args.screenshot {
        if let Err(e) = rastertoy::input::check_image_path(path) {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    }
    let opts = RunOptions {
        spec: args.session.spec(),
        screenshot: args.screenshot,
        exit_after: args.exit_after,
        overlay: !args.hide_overlay,
        waker: None,
    };
    let code = match rastertoy::live::run(opts) {
        // closed by Ctrl-C or SIGTERM: the shell's status for that signal
        Ok(()) => rastertoy::process::stop_requested().map_or(0, |s| 128 + s),
        Err(WindowError::Session(e)) => {
            super::report(&e);
            1
        }
        Err(e) => {
            eprintln!("error: {e}");
            1
        }
    };
    // after a window closed, exit() can crash in an exit handler Mesa left behind
    // (seen on lavapipe with X11: signal 11 in __run_exit_handlers)
    rastertoy::process::exit_now(code)
}
