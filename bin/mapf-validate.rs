//! # mapf-validate
//!
//! Checks a plan (mapf-sat JSON, MAPF Tracker CSV, EECBS or LaCAM) against its instance
//! and prints one verdict line per plan: `valid: ...` (exit 0) or `invalid: <first
//! violation>` (exit 1). Bad arguments and unreadable or malformed files exit 2.

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args = cli::validate::Args::parse();
    cli::finish("mapf-validate", cli::validate::run(&args))
}
