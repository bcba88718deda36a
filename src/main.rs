//! The rastertoy command line: parse, then hand over to the subcommand (src/cli/).

#[macro_use]
#[path = "print_macros.rs"]
mod print_macros;

mod cli;

use clap::Parser;
use cli::{Cli, Command};
use std::process::ExitCode;

/// Whether stdout is closed (`>&-`), asked before Rust's runtime opens /dev/null on a
/// closed standard descriptor, which would make `-o -` write its frames into nothing.
#[cfg(target_os = "linux")]
#[used]
#[link_section = ".init_array"]
static ASK_STDOUT: extern "C" fn() = {
    extern "C" fn ask() {
        // SAFETY: F_GETFD only asks whether descriptor 1 is open
        if unsafe { libc::fcntl(1, libc::F_GETFD) } == -1 {
            rastertoy::process::mark_stdout_closed();
        }
    }
    ask
};

fn main() -> ExitCode {
    rastertoy::process::catch_signals();
    cli::quiet_mesa();
    cli::init_logging();
    let args = match cli::with_file_defaults(std::env::args_os().collect()) {
        Ok(a) => a,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let cli = match Cli::try_parse_from(args) {
        Ok(c) => c,
        Err(e) => e.exit(),
    };
    let result = match cli.command {
        Some(Command::Render(a)) => cli::render::render(a),
        Some(Command::Check(a)) => Ok(cli::check::check(a)),
        Some(Command::Inspect(a)) => cli::inspect::inspect(a),
        Some(Command::Info) => cli::info::info(),
        Some(Command::Run(a)) => Ok(cli::run::run(a)),
        None => Ok(cli::run::run(cli.run)),
        Some(Command::Bench(a)) => cli::bench::bench(a),
        Some(Command::Test(a)) => Ok(cli::test::test(a)),
        Some(Command::Import(a)) => Ok(cli::import::import(a)),
        Some(Command::Lsp(a)) => Ok(cli::lsp::lsp(a)),
        Some(Command::Prelude(a)) => Ok(cli::prelude::prelude(a)),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}
