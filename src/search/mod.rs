//! The Delta loop: solve F(mu0 + Delta, Delta') for Delta = 0, 1, 2, ... until the first
//! SAT, and say what that proves.
//!
//! Distances are computed once; each iteration cuts new MDDs from them, encodes,
//! solves, and stops at the first satisfiable formula. Every earlier iteration was
//! UNSAT, which proves the optimum is at least xi0 + Delta (any plan of cost
//! xi0 + Delta - 1 or less fits the windows and the bound of iteration Delta - 1).
//! Solver failures and limits end the search with an error, never with a bound.

pub mod progress;

use crate::algorithm::{Algorithm, Eps};
use crate::amo::Amo;
use crate::cardinality::Cardinality;
use crate::decode::{self, VarMap};
use crate::distances::Distances;
use crate::encode::{self, Encoding, Params};
use crate::error::{Error, Result};
use crate::graph::Vertex;
use crate::header;
use crate::instance::Instance;
use crate::model::Model;
use crate::plan::{self, Iteration};
use crate::solver::{Answer, Limits, Solve, SolverError};
use std::time::{Duration, Instant};

/// How to search.
#[derive(Debug, Clone)]
pub struct Config {
    /// The algorithm.
    pub algorithm: Algorithm,
    /// eps of the bounded algorithm (ignored by the others).
    pub eps: Eps,
    /// Conflict model.
    pub model: Model,
    /// At-most-one encoding.
    pub amo: Amo,
    /// Whether to write the optional one_position family.
    pub one_position: bool,
    /// Cardinality encoding.
    pub cardinality: Cardinality,
    /// Wall-clock limit for the whole search.
    pub timeout: Option<Duration>,
    /// Wall-clock limit for one solver call.
    pub solver_timeout: Option<Duration>,
    /// Largest Delta to try.
    pub max_delta: Option<u32>,
    /// Largest formula to build ([`encode::check_size`]).
    pub max_clauses: u64,
    /// The command line, for the formulas' headers.
    pub command: Vec<String>,
}

/// What a successful search found and proved.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// Each agent's path, t = 0 ..= arrival.
    pub paths: Vec<Vec<Vertex>>,
    /// Sum of costs of the paths.
    pub sum_of_costs: u64,
    /// Makespan of the paths.
    pub makespan: u64,
    /// Proven lower bound on the optimum: xi0 + Delta of the SAT iteration on the sum of
    /// costs; for makespan, mu of the SAT iteration on the makespan.
    pub lower_bound: u64,
    /// Guaranteed upper bound on sum_of_costs / optimum for this algorithm.
    pub guarantee: Guarantee,
    /// xi0 and mu0 of the instance.
    pub xi0: u64,
    /// mu0.
    pub mu0: u32,
    /// Every iteration, the last one SAT.
    pub iterations: Vec<Iteration>,
}

/// What the algorithm guarantees about the plan it found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Guarantee {
    /// Sum of costs is optimal.
    Optimal,
    /// Sum of costs <= (1 + eps) * optimum.
    Factor(Eps),
    /// Sum of costs <= this absolute bound (xi0 + K * Delta): uMDD-SAT's window bound.
    AtMost(u64),
    /// Makespan is optimal; nothing is claimed about the sum of costs.
    MakespanOptimal,
}

/// Returns the sum of costs and makespan of paths that end at their arrival.
#[must_use]
pub fn costs(paths: &[Vec<Vertex>]) -> (u64, u64) {
    let lens = paths.iter().map(|p| p.len().saturating_sub(1) as u64);
    (lens.clone().sum(), lens.max().unwrap_or(0))
}

/// What the search reports while it runs.
#[derive(Debug)]
pub enum Event<'a> {
    /// A formula is built and about to be solved.
    Solving {
        /// Delta.
        delta: u32,
        /// The horizon.
        mu: u32,
        /// The formula.
        encoding: &'a Encoding,
    },
    /// An iteration is done.
    Finished(&'a Iteration),
}

/// Runs the Delta loop on `instance` with `solver`, reporting each step to `progress`.
///
/// # Errors
/// [`Error::Unsolvable`] for an unreachable goal; [`Error::Limit`] when a time or Delta
/// limit is reached; [`Error::Solver`] for a failed solver call.
pub fn run(
    instance: &Instance,
    config: &Config,
    solver: &mut dyn Solve,
    mut progress: impl FnMut(Event<'_>),
) -> Result<Outcome> {
    let started = Instant::now();
    let dist = Distances::new(instance)?;
    let (xi0, mu0) = (dist.xi0(), dist.mu0());
    let mut iterations = Vec::new();
    for delta in 0u32.. {
        if config.max_delta.is_some_and(|m| delta > m) {
            return Err(Error::Limit(format!("no plan up to --max-delta {}", delta - 1)));
        }
        if let Some(signal) = crate::interrupt::pending() {
            return Err(Error::Interrupted(signal));
        }
        let t0 = Instant::now();
        let mu = mu0 + delta;
        let params = Params {
            model: config.model,
            algorithm: config.algorithm,
            mu,
            delta,
            delta_prime: config.algorithm.delta_prime(delta, xi0, config.eps),
            amo: config.amo,
            one_position: config.one_position,
            cardinality: config.cardinality,
        };
        let enc = encode::encode_at_most(instance, &dist, &params, config.max_clauses)?;
        let comments = if solver.reads_comments() {
            header::comments("mapf-drive", &config.command, instance, &dist, &enc)
        } else {
            Vec::new()
        };
        let encode_seconds = t0.elapsed().as_secs_f64();
        let remaining = config.timeout.map(|t| t.saturating_sub(started.elapsed()));
        if remaining.is_some_and(|r| r.is_zero()) {
            return Err(Error::Limit(format!("time limit reached before Delta = {delta}")));
        }
        let limit = match (remaining, config.solver_timeout) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        };
        progress(Event::Solving { delta, mu, encoding: &enc });
        let t1 = Instant::now();
        let answer = solver.solve(&enc.cnf, &comments, &Limits { timeout: limit });
        let solve_seconds = t1.elapsed().as_secs_f64();
        let answer = answer.map_err(|e| limit_or_failure(e, delta))?;
        let iteration = Iteration {
            delta: u64::from(delta),
            mu: u64::from(mu),
            delta_prime: params.delta_prime,
            variables: u64::from(enc.cnf.num_vars()),
            clauses: enc.cnf.num_clauses() as u64,
            encode_seconds,
            solve_seconds,
            answer: if matches!(answer, Answer::Sat(_)) { plan::Answer::Sat } else { plan::Answer::Unsat },
            certified: None,
            certificate: None,
        };
        progress(Event::Finished(&iteration));
        iterations.push(iteration);
        if let Answer::Sat(model) = answer {
            let paths = decode::paths(&VarMap::of(&enc), &instance.graph, &model).map_err(Error::Decode)?;
            let (sum_of_costs, makespan) = costs(&paths);
            let guarantee = match config.algorithm {
                Algorithm::Optimal => Guarantee::Optimal,
                Algorithm::Bounded => Guarantee::Factor(config.eps),
                Algorithm::Unbounded => {
                    Guarantee::AtMost(xi0 + instance.agents.len() as u64 * u64::from(delta))
                }
                Algorithm::Makespan => Guarantee::MakespanOptimal,
            };
            // For makespan the bound is on the makespan (docs/plan.md): every shorter horizon was UNSAT.
            let lower_bound =
                if config.algorithm == Algorithm::Makespan { u64::from(mu) } else { xi0 + u64::from(delta) };
            return Ok(Outcome {
                paths,
                sum_of_costs,
                makespan,
                lower_bound,
                guarantee,
                xi0,
                mu0,
                iterations,
            });
        }
    }
    Err(Error::Limit("Delta overflowed".into()))
}

fn limit_or_failure(e: SolverError, delta: u32) -> Error {
    if e.is_limit() {
        Error::Limit(format!("at Delta = {delta}: {e}"))
    } else {
        Error::Solver(e)
    }
}
