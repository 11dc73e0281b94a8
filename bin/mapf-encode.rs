//! # mapf-encode
//!
//! Writes the MDD-SAT formula F(mu, Delta') of one instance and one Delta as DIMACS CNF.

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args = cli::encode::Args::parse();
    cli::signals::install("mapf-encode");
    cli::finish("mapf-encode", cli::encode::run(&args))
}
