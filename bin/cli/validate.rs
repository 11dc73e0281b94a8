//! `mapf-validate`: its flags and the verdicts printed.

use crate::args::{InstanceArgs, ModelArgs, PlanFileArgs};
use crate::error::{Error, Result};
use clap::Parser;
use mapf_sat::exit;
use mapf_sat::validate;
use mapf_sat::Model;
use std::io::Write;

/// Check a MAPF plan against its instance: exit 0 if valid, 1 if invalid (naming the
/// first violation in time order), 2 on a usage or input error. A MAPF Tracker CSV gets
/// one verdict per row for this instance (`FILE:LINE: valid: ...`); notes on stderr say
/// how each row was read and which rows were for other instances.
#[derive(Debug, Parser)]
#[command(name = "mapf-validate", version)]
pub struct Args {
    #[command(flatten)]
    instance: InstanceArgs,
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    plan: PlanFileArgs,
}

/// Runs `mapf-validate`; returns the exit code (1: a plan is invalid).
///
/// # Errors
/// A usage, input or I/O error ([`Error`]).
pub fn run(args: &Args) -> Result<u8> {
    let (instance, contents) = args.plan.load_with(&args.instance)?;
    for note in &contents.notes {
        crate::diag!("mapf-validate: note: {note}");
    }
    let model = args.model.model;
    let mut lines = String::new();
    let mut code = exit::OK;
    for file in &contents.plans {
        // Pebble plans are standard plans too; only the weaker check deserves a word.
        if file.plan.meta.model == Some(Model::Pebble) && model == Model::Standard {
            crate::diag!("mapf-validate: note: the plan says model pebble; checking only the standard rules (give --model pebble)");
        }
        if let Some(line) = file.line {
            lines.push_str(&format!("{}:{line}: ", contents.path));
        }
        match validate::check_file(&instance, file, model) {
            Ok(report) => lines.push_str(&format!("valid: {report}\n")),
            Err(violation) => {
                lines.push_str(&format!("invalid: {violation}\n"));
                code = exit::NO;
            }
        }
    }
    // The exit code is the verdict: a reader that closed stdout early must not turn
    // "invalid" into 0, so a broken pipe here keeps the code (other errors exit 2).
    match std::io::stdout().lock().write_all(lines.as_bytes()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(Error::io("<stdout>", e)),
        _ => Ok(code),
    }
}
