//! # mapf-drive
//!
//! Runs the whole MDD-SAT search on one instance with one SAT solver and writes the plan
//! (the flags and the run: `cli::drive`).

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args = cli::drive::Args::parse();
    cli::signals::install("mapf-drive");
    cli::finish("mapf-drive", cli::drive::run(&args))
}
