//! `mapf-encode`: its flags and the formula written.

use crate::args::{IterationArgs, OutputArgs};
use crate::error::Result;
use clap::Parser;
use mapf_sat::encode;
use mapf_sat::exit;
use mapf_sat::header;

/// Write the MDD-SAT formula F(mu, Delta') of a MAPF instance as DIMACS CNF.
///
/// The formula is satisfiable iff a plan exists with makespan <= mu in which each agent
/// a stays within xi0(a) + Delta steps and (with a cardinality bound) the sum of costs
/// is at most xi0 + Delta'. The header comments record the instance fingerprint, every
/// parameter and the variable map that mapf-decode reads back.
///
/// Exit codes: 0 written, 1 no plan exists (a goal is unreachable), 2 usage, input or
/// I/O error, 4 above --max-clauses, 129/130/143 interrupted by SIGHUP/SIGINT/SIGTERM (no
/// output file is left).
#[derive(Parser, Debug)]
#[command(name = "mapf-encode", version, about, long_about, max_term_width = 100)]
pub struct Args {
    #[command(flatten)]
    iteration: IterationArgs,
    #[command(flatten)]
    output: OutputArgs,
    /// Print variables and clauses per clause family to stderr.
    #[arg(long)]
    stats: bool,
}

/// Runs `mapf-encode`; returns the exit code.
///
/// # Errors
/// Whatever stopped it ([`crate::Error`]); nothing is written then.
pub fn run(args: &Args) -> Result<u8> {
    args.iteration.formula.algorithm()?;
    let instance = args.iteration.instance.load()?;
    let output = args.output.open(&instance.files())?;
    let (dist, enc) = args.iteration.encode(&instance)?;
    let argv: Vec<String> = std::env::args().collect();
    let comments = header::comments("mapf-encode", &argv, &instance, &dist, &enc);
    output.write(|out| enc.cnf.write_dimacs(&comments, out))?;
    if args.stats {
        crate::diag_inline!("{}", encode::stats_table(&enc));
    }
    Ok(exit::OK)
}
