//! The rastertoy command line: parse, then hand over to the subcommand (src/cli/).

mod cli;

use clap::Parser;
use cli::{Cli, Command};
use std::process::ExitCode;

fn main() -> ExitCode {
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
        Some(Command::Info) => cli::info::info(),
        Some(Command::Run(a)) => Ok(cli::run::run(a)),
        None => Ok(cli::run::run(cli.run)),
        Some(Command::Bench(a)) => cli::bench::bench(a),
        Some(Command::Test(a)) => Ok(cli::test::test(a)),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}
