//! The `wbc` binary: parses the command line and runs it ([`wbc::cli::run`]).

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    match wbc::cli::run(wbc::cli::Args::parse()) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
