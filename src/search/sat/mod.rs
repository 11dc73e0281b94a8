//! The SAT side of a run: the default engine ([`engine`]) or the paper's loop
//! (`classic`), which proves lower bounds and finds plans with formulas, and the one
//! refutation `--certify` checks after the engine. What the two share: the words of a
//! limit and of a solver call that ran out of time.

pub(crate) mod classic;
pub mod engine;

use super::incumbent::Incumbent;
use super::{Config, Engine, Error, Event, Outcome, Proof, Result};
use crate::algorithm::Algorithm;
use crate::distances::Distances;
use crate::instance::Instance;
use crate::plan::Iteration;
use crate::solver::{Solve, SolverError};
use std::time::Duration;

/// Runs the engine of `config` alone (the SAT side of the race), with `incumbent`
/// sharing its bounds and stopping it.
pub(super) fn run(
    instance: &Instance,
    config: &Config,
    dist: &Distances,
    solver: &mut dyn Solve,
    incumbent: &Incumbent<'_>,
    progress: &mut dyn FnMut(Event<'_>),
) -> Result<Outcome> {
    match engine_of(config) {
        Engine::Classic => classic::run(instance, config, dist, solver, incumbent.cancel(), progress),
        Engine::Default if config.refute => {
            let started = std::time::Instant::now();
            let mut outcome = engine::run(instance, dist, config, Some(incumbent), progress)?;
            outcome.proof = refute(
                instance,
                config,
                dist,
                solver,
                started,
                outcome.lower_bound,
                &mut outcome.iterations,
                progress,
            )?;
            Ok(outcome)
        }
        Engine::Default => engine::run(instance, dist, config, Some(incumbent), progress),
    }
}

/// Returns the engine that runs: the classic loop for a solver process.
pub(super) fn engine_of(config: &Config) -> Engine {
    match config.engine {
        Engine::Default if !crate::solver::in_process(&config.solver) => Engine::Classic,
        e => e,
    }
}

/// Solves the classic loop's formula at the bound `lower_bound` minus one and appends
/// its iteration to `iterations`: an UNSAT answer proves the bound in one formula (any
/// plan that costs less fits its windows and cost bound, as in [`classic`]'s docs).
/// A SAT answer would contradict the engine's proof and is an error; a limit leaves the
/// bound unproved, with the reason.
#[allow(clippy::too_many_arguments)]
fn refute(
    instance: &Instance,
    config: &Config,
    dist: &Distances,
    solver: &mut dyn Solve,
    started: std::time::Instant,
    lower_bound: u64,
    iterations: &mut Vec<Iteration>,
    progress: &mut dyn FnMut(Event<'_>),
) -> Result<Proof> {
    let base = if config.algorithm == Algorithm::Makespan { u64::from(dist.mu0()) } else { dist.xi0() };
    let from = iterations.len();
    let Some(delta) = lower_bound.checked_sub(base + 1) else { return Ok(Proof::From(from)) };
    let delta = u32::try_from(delta).map_err(|_| Error::Limit("Delta overflowed".into()))?;
    match classic::refute(instance, config, dist, solver, started, delta, progress) {
        Ok(iteration) => {
            iterations.push(iteration);
            Ok(Proof::From(from))
        }
        Err(Error::Limit(reason)) => {
            Ok(Proof::Missing(format!("no refutation of a cost below {lower_bound}: {reason}")))
        }
        Err(e) => Err(e),
    }
}

/// Returns the limit a solver call's time limit `e` stands for when it was what was left
/// of `--timeout` (the run's clock started at `started`): the message names `--timeout`,
/// not the call's own cap.
pub(crate) fn timed_out(config: &Config, started: std::time::Instant, e: &SolverError) -> Option<Error> {
    let t = config.timeout?;
    // The call's cap ends a moment before the run's clock says so.
    let reached = started.elapsed() + Duration::from_millis(50) >= t;
    (e.is_limit() && reached).then(|| Error::Limit(timeout_reached(config, t)))
}

/// Returns the reason of a run stopped by its time limit `t`, named as `config` spells it.
pub(crate) fn timeout_reached(config: &Config, t: Duration) -> String {
    format!("time limit reached ({} s)", config.spelling.setting("timeout", t.as_secs_f64()))
}

/// Returns a solver error as a limit (with the Delta it happened at, if one) or a failure.
pub(crate) fn limit_or_failure(e: SolverError, delta: Option<u32>) -> Error {
    match (e.is_limit(), delta) {
        (true, Some(delta)) => Error::Limit(format!("at Delta = {delta}: {e}")),
        (true, None) => Error::Limit(e.to_string()),
        (false, _) => Error::Solver(e),
    }
}
