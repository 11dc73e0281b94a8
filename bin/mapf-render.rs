//! # mapf-render
//!
//! Draws a plan on its instance: an SVG of the whole plan, of one time step or animated,
//! and a PNG of it.

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args = cli::render::Args::parse();
    cli::signals::install("mapf-render");
    cli::finish("mapf-render", cli::render::run(&args))
}
