//! The `qdsega` command line; see `qdsega --help`.

use clap::Parser;

fn main() -> std::process::ExitCode {
    qdsega::cli::main_with(qdsega::cli::Cli::parse())
}
