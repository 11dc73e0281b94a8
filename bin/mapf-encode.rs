//! # mapf-encode
//!
//! Writes the MDD-SAT formula F(mu, Delta') of one instance and one Delta as DIMACS CNF.

use clap::Parser;
use mapf_sat::cli::{self, FormulaArgs, InstanceArgs};
use mapf_sat::distances::Distances;
use mapf_sat::encode::{self, Params};
use mapf_sat::error::{exit, Error, Result};
use mapf_sat::header;
use std::path::PathBuf;
use std::process::ExitCode;

/// Write the MDD-SAT formula F(mu, Delta') of a MAPF instance as DIMACS CNF.
///
/// The formula is satisfiable iff a plan exists with makespan <= mu in which each agent
/// a stays within xi0(a) + Delta steps and (with a cardinality bound) the sum of costs
/// is at most xi0 + Delta'. The header comments record the instance fingerprint, every
/// parameter and the variable map that mapf-decode reads back.
///
/// Exit codes: 0 written, 1 no plan exists (a goal is unreachable), 2 usage, input or
/// I/O error.
#[derive(Parser, Debug)]
#[command(name = "mapf-encode", version, about, long_about, max_term_width = 100)]
struct Args {
    #[command(flatten)]
    instance: InstanceArgs,
    /// Delta: extra steps over each agent's shortest path (the iteration number).
    #[arg(long, short = 'd', default_value_t = 0, value_name = "D")]
    delta: u32,
    /// Makespan bound mu (default: mu0 + Delta).
    #[arg(long, value_name = "MU")]
    makespan: Option<u32>,
    #[command(flatten)]
    formula: FormulaArgs,
    /// Output file (default: stdout). Written to a temporary file and renamed when complete.
    #[arg(long, short = 'o', value_name = "FILE")]
    output: Option<PathBuf>,
    /// Print variables and clauses per clause family to stderr.
    #[arg(long)]
    stats: bool,
}

fn run(args: &Args) -> Result<u8> {
    let (algorithm, eps) = args.formula.algorithm()?;
    let instance = args.instance.load()?;
    let dist = Distances::new(&instance)?;
    let mu = args.makespan.unwrap_or(dist.mu0() + args.delta);
    if mu < dist.mu0() {
        return Err(Error::Usage(format!("--makespan {mu} is below mu0 = {}: no plan fits", dist.mu0())));
    }
    let params = Params {
        model: args.formula.model.model,
        algorithm,
        mu,
        delta: args.delta,
        delta_prime: algorithm.delta_prime(args.delta, dist.xi0(), eps),
        amo: args.formula.amo,
        one_position: args.formula.one_position,
        cardinality: args.formula.cardinality,
    };
    let enc = encode::encode(&instance, &dist, &params)?;
    let argv: Vec<String> = std::env::args().collect();
    let comments = header::comments("mapf-encode", &argv, &instance, &dist, &enc);
    cli::write_output(args.output.as_deref(), |out| enc.cnf.write_dimacs(&comments, out))?;
    if args.stats {
        eprint!("{}", encode::stats_table(&enc));
    }
    Ok(exit::OK)
}

fn main() -> ExitCode {
    let args = Args::parse();
    cli::finish("mapf-encode", run(&args))
}
