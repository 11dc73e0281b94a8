//! One run with an incumbent: the SAT side (the default engine or the classic loop) on
//! the calling thread, and beside it, on `jobs - 1` threads of their own (at least one),
//! the constructive planner ([`lacam`]) for a first plan and the neighbourhood
//! search ([`planner::lns::improve`]) that makes it cheaper. They share an
//! [`Incumbent`]: the best plan, the best lower bound, and the rule that stops the run.
//!
//! What each algorithm's SAT side solves and when the run stops (docs/engine.md,
//! "The incumbent"):
//!
//! | algorithm | SAT side | stops when |
//! |---|---|---|
//! | optimal | optimal | the SAT side is done, or the incumbent costs the bound |
//! | bounded | optimal | that, or the incumbent is within (1 + eps) of the bound |
//! | unbounded | unbounded | the SAT side is done, or there is an incumbent |
//! | makespan | makespan | the SAT side is done, or the incumbent's makespan is the bound |
//! | `--anytime` | optimal (makespan) | the SAT side is done, or the incumbent costs the bound |
//!
//! So bounded solves whatever optimal solves, as soon; an incumbent that meets the rule
//! is the answer, with the SAT side's bound. `--engine classic`, `--export` and
//! `--certify` keep the SAT side's own loop whole (its formulas and proofs are the
//! point); the incumbent then only serves a limit. A limit or a signal ends the run
//! with the best plan and the best bound ([`Partial`]); an exhausted configuration
//! space proves the instance unsolvable.

use super::incumbent::{Incumbent, Target};
use super::planner::{self, lacam};
use super::sat::{self, engine_of};
use super::{costs, Config, Engine, Event, Guarantee, Outcome, Partial, Proof};
use crate::algorithm::Algorithm;
use crate::distances::Distances;
use crate::instance::Instance;
use crate::plan::{Answer, Iteration};
use crate::search::{Error, Result};
use crate::solver::{Cancel, Solve, SolverError};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;
use std::time::Instant;

/// The least time a met rule's polish gets, in seconds.
const POLISH: f64 = 0.05;

/// Runs `config`'s search on `instance` with its incumbent (see the module docs).
///
/// # Errors
/// As [`super::run`].
pub(super) fn run(
    instance: &Instance,
    config: &Config,
    dist: &Distances,
    solver: &mut dyn Solve,
    progress: &mut (dyn FnMut(Event<'_>) + Send),
) -> Result<Outcome> {
    let started = Instant::now();
    let makespan = config.algorithm == Algorithm::Makespan;
    let base = if makespan { u64::from(dist.mu0()) } else { dist.xi0() };
    let progress = Mutex::new(progress);
    let emit = |event: Event<'_>| {
        if let Ok(mut progress) = progress.lock() {
            (*progress)(event);
        }
    };
    // A line per improvement would flood stderr (the neighbourhood search improves
    // hundreds of times a second): the first incumbent, a proof, and then five a second.
    let last = Mutex::new((None::<f64>, false));
    let notify = |cost: Option<u64>, lower: u64| {
        let seconds = started.elapsed().as_secs_f64();
        let Ok(mut last) = last.lock() else { return };
        let first = cost.is_some() && !last.1;
        let proved = cost.is_some_and(|c| c <= lower);
        if first || proved || last.0.map_or(true, |t| seconds - t >= 0.2) {
            *last = (Some(seconds), last.1 || cost.is_some());
            emit(Event::Bounds { cost, lower, seconds });
        }
    };
    let incumbent = Incumbent::new(makespan, base, target(config), &notify);
    let sat_config = Config { algorithm: sat_algorithm(config), ..config.clone() };
    let classic = engine_of(config) == Engine::Classic;
    // Raised when the helpers must stop; `unsolvable` when the planner proved no plan exists.
    let halt = Cancel::default();
    let unsolvable = AtomicBool::new(false);
    let iterations = Mutex::new(Vec::<Iteration>::new());
    let helpers = if config.techniques.planner { config.jobs.max(2) - 1 } else { 0 };
    // The neighbourhood search needs a sum-of-costs objective; `--engine classic` is
    // the measured baseline and gets it only when asked (`--anytime`).
    let improve = !makespan && (config.anytime || config.engine != Engine::Classic);
    std::thread::scope(|scope| {
        let handles: Vec<_> = (0..helpers)
            .map(|k| {
                let (incumbent, halt, unsolvable) = (&incumbent, &halt, &unsolvable);
                scope.spawn(move || {
                    helper(
                        instance,
                        dist,
                        config,
                        incumbent,
                        halt,
                        unsolvable,
                        started,
                        config.seed.wrapping_add(k as u64),
                        improve && k == 0,
                    )
                })
            })
            .collect();
        let mut forward = |event: Event<'_>| {
            if let Event::Finished(it) = &event {
                if let Ok(mut all) = iterations.lock() {
                    all.push((*it).clone());
                }
                // The classic loop's iterations are the whole instance's: an UNSAT one
                // proves its Delta too small (the engine's are per group and tell it
                // itself, see engine::Context::publish).
                if classic && it.answer == Answer::Unsat {
                    incumbent.raise(base + it.delta + 1);
                }
            }
            emit(event);
        };
        let searched = sat::run(instance, &sat_config, dist, solver, &incumbent, &mut forward);
        // A limit of the SAT side's own (--max-delta, a solver's) leaves the time limit:
        // the helpers' first plan, or their proof that none exists, is still to come.
        if matches!(searched, Err(Error::Stopped(_))) && !incumbent.met() {
            let out_of_time = || config.timeout.is_some_and(|t| started.elapsed() >= t);
            while incumbent.cost().is_none()
                && !handles.iter().all(|h| h.is_finished())
                && !out_of_time()
                && crate::interrupt::pending().is_none()
            {
                std::thread::sleep(std::time::Duration::from_millis(2));
            }
        }
        // Past the SAT side's end, only a met rule's polish (bounded) is left to the helpers.
        if !(incumbent.met() && searched.is_err()) {
            halt.raise();
        }
        let mut failure = None;
        for handle in handles {
            match handle.join() {
                Ok(Ok(())) => {}
                Ok(Err(e)) => failure = failure.or(Some(e)),
                Err(_) => failure = failure.or(Some(Error::Limit("a search thread panicked".into()))),
            }
        }
        if unsolvable.load(Ordering::SeqCst) {
            return Err(Error::Unsolvable(
                "the configuration search visited every reachable configuration".into(),
            ));
        }
        let iterations = iterations.into_inner().unwrap_or_default();
        finish(config, dist, &incumbent, searched, failure, iterations)
    })
}

/// Returns the algorithm the SAT side runs (see the module docs).
fn sat_algorithm(config: &Config) -> Algorithm {
    let classic = config.engine == Engine::Classic || config.refute;
    match config.algorithm {
        Algorithm::Makespan => Algorithm::Makespan,
        Algorithm::Bounded if classic && !config.anytime => Algorithm::Bounded,
        Algorithm::Unbounded if !config.anytime => Algorithm::Unbounded,
        _ => Algorithm::Optimal,
    }
}

/// Returns when the incumbent ends the run.
fn target(config: &Config) -> Target {
    // The paper's loop, the exported formulas and the checked refutations run whole.
    if config.engine == Engine::Classic || config.refute {
        return Target::Never;
    }
    match config.algorithm {
        _ if config.anytime => Target::Proof,
        Algorithm::Optimal | Algorithm::Makespan => Target::Proof,
        Algorithm::Bounded => Target::Factor(config.eps),
        Algorithm::Unbounded => Target::First,
    }
}

/// One helper thread: the constructive planner, then (`improve`) the neighbourhood
/// search, until `halt`, the time limit, a signal or a proven optimum.
#[allow(clippy::too_many_arguments)]
fn helper(
    instance: &Instance,
    dist: &Distances,
    config: &Config,
    incumbent: &Incumbent<'_>,
    halt: &Cancel,
    unsolvable: &AtomicBool,
    started: Instant,
    seed: u64,
    improve: bool,
) -> Result<()> {
    let out_of_time = || config.timeout.is_some_and(|t| started.elapsed() >= t);
    let stop = || halt.is_raised() || out_of_time() || crate::interrupt::pending().is_some();
    match lacam::solve(instance, dist, config.model, seed, &stop) {
        lacam::Found::Plan(paths) => {
            incumbent.offer(&paths);
        }
        lacam::Found::Unsolvable => {
            unsolvable.store(true, Ordering::SeqCst);
            incumbent.cancel().raise();
            return Ok(());
        }
        lacam::Found::Stopped => return Ok(()),
    }
    if !improve {
        return Ok(());
    }
    // Once the rule is met (bounded, unbounded), polish as long again as it took (the
    // replan of every agent always runs once), then end the run.
    let met_at = std::cell::Cell::new(None::<f64>);
    let keep_going = || {
        if stop() || incumbent.proved() {
            return false;
        }
        if !incumbent.met() {
            return true;
        }
        let now = started.elapsed().as_secs_f64();
        let since = *met_at.get().get_or_insert(now);
        met_at.set(Some(since));
        now < since * 2.0 + POLISH
    };
    let improved = planner::lns::improve(instance, dist, config, incumbent, halt, &keep_going, seed);
    if incumbent.met() {
        incumbent.cancel().raise();
    }
    improved
}

/// Returns the run's answer from the SAT side's, the incumbent and what the helpers said.
fn finish(
    config: &Config,
    dist: &Distances,
    incumbent: &Incumbent<'_>,
    searched: Result<Outcome>,
    failure: Option<Error>,
    iterations: Vec<Iteration>,
) -> Result<Outcome> {
    let best = incumbent.best();
    let failure = match (failure, &searched) {
        (Some(e), Ok(_)) => return Err(e),
        (f, _) => f,
    };
    match searched {
        Ok(mut outcome) => {
            // The SAT side's plan, unless the incumbent is cheaper (unbounded's may be).
            if let Some(b) = best
                .filter(|b| b.sum_of_costs < outcome.sum_of_costs && config.algorithm != Algorithm::Makespan)
            {
                (outcome.sum_of_costs, outcome.makespan) = costs(&b.paths);
                outcome.paths = b.paths;
            }
            outcome.lower_bound = outcome.lower_bound.max(incumbent.lower());
            Ok(outcome)
        }
        Err(e) if !incumbent.met() => {
            let mut partial = match e {
                Error::Stopped(partial) => *partial,
                Error::Interrupted(signal) | Error::Solver(SolverError::Interrupted { signal, .. }) => {
                    Partial {
                        reason: format!("interrupted by {}", crate::interrupt::name(signal)),
                        lower_bound: 0,
                        best: None,
                        iterations,
                        engine: None,
                        proof: Proof::Missing("interrupted".into()),
                        signal: Some(signal),
                    }
                }
                e => return Err(e),
            };
            partial.lower_bound = partial.lower_bound.max(incumbent.lower());
            partial.best = best.map(|b| (b.paths, b.sum_of_costs, b.makespan));
            Err(Error::Stopped(Box::new(partial)))
        }
        // The incumbent met the rule and stopped the SAT side: it is the answer.
        Err(e) => {
            if let Some(e) = failure {
                return Err(e);
            }
            let Some(b) = best else { return Err(e) };
            let partial = match e {
                Error::Stopped(partial) => Some(*partial),
                _ => None,
            };
            let lower_bound = incumbent.lower();
            let guarantee = if config.algorithm == Algorithm::Makespan {
                Guarantee::MakespanOptimal
            } else if b.sum_of_costs <= lower_bound {
                Guarantee::Optimal
            } else {
                match config.algorithm {
                    Algorithm::Bounded if !config.anytime => Guarantee::Factor(config.eps),
                    _ => Guarantee::Valid,
                }
            };
            Ok(Outcome {
                sum_of_costs: b.sum_of_costs,
                makespan: b.makespan,
                paths: b.paths,
                lower_bound,
                guarantee,
                xi0: dist.xi0(),
                mu0: dist.mu0(),
                iterations: partial.as_ref().map_or(iterations, |p| p.iterations.clone()),
                engine: partial.as_ref().and_then(|p| p.engine),
                proof: partial.map_or(Proof::Missing("the incumbent's bound".into()), |p| p.proof),
            })
        }
    }
}
