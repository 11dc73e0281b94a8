//! # mapf-batch
//!
//! Runs a list of instances, each in its own `mapf-drive` process with its own limits,
//! into one resumable results CSV; `mapf-batch merge` joins the files of shards.

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args = cli::batch::Cli::parse();
    cli::signals::install("mapf-batch");
    cli::finish("mapf-batch", cli::batch::run(&args))
}
