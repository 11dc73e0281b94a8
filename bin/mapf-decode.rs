//! # mapf-decode
//!
//! Turns a SAT solver's answer to a mapf-sat formula into a plan.

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args = cli::decode::Args::parse();
    cli::signals::install("mapf-decode");
    cli::finish("mapf-decode", cli::decode::run(&args))
}
