//! One run with an incumbent: the SAT side (the default engine or the classic loop) on
//! the calling thread, and beside it, on threads of their own, the constructive planner
//! ([`lacam`]) for a first plan and the neighbourhood search ([`planner::lns::improve`])
//! that makes it cheaper. They share an [`Incumbent`]: the best plan, the best lower
//! bound, and the rule that stops the run.
//!
//! The run keeps at most its cores busy ([`planners`]): the SAT side one, the planner the
//! rest; with none left, one planner thread shares the SAT side's core within a share
//! that follows what the run needs from it ([`planner_share`], module `share`).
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

use super::incumbent::{Best, Incumbent, Target};
use super::planner::lns::Polish;
use super::planner::{self, lacam};
use super::sat::{self, engine_of};
use super::share::Share;
use super::{costs, Config, Engine, Event, Guarantee, Outcome, Partial, Proof};
use crate::algorithm::Algorithm;
use crate::distances::Distances;
use crate::instance::Instance;
use crate::plan::{Answer, Bound, Iteration};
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
    // The plan file lists the same (`bounds`).
    let last = Mutex::new((None::<f64>, false));
    let history = Mutex::new(Vec::<Bound>::new());
    let notify = |cost: Option<u64>, lower: u64| {
        let seconds = started.elapsed().as_secs_f64();
        let Ok(mut last) = last.lock() else { return };
        let first = cost.is_some() && !last.1;
        let proved = cost.is_some_and(|c| c <= lower);
        if first || proved || last.0.map_or(true, |t| seconds - t >= 0.2) {
            *last = (Some(seconds), last.1 || cost.is_some());
            if let Ok(mut history) = history.lock() {
                history.push(Bound { seconds, cost, lower_bound: lower });
            }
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
    let available = std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get);
    let (helpers, shared) = planners(config, classic, available);
    // A planner that shares the SAT side's core keeps to a share of it (module `share`),
    // asked anew as the run goes: what the run needs from the planner now.
    let sat_done = AtomicBool::new(false);
    let target = target(config);
    let rule = || {
        if sat_done.load(Ordering::Relaxed) {
            1.0
        } else {
            planner_share(target, config.anytime, incumbent.cost().is_some())
        }
    };
    let rule: Option<&(dyn Fn() -> f64 + Sync)> = if shared { Some(&rule) } else { None };
    // The neighbourhood search needs a sum-of-costs objective; `--engine classic` is
    // the measured baseline and gets it only when asked (`--anytime`).
    let improve = !makespan && (config.anytime || config.engine != Engine::Classic);
    std::thread::scope(|scope| {
        // A helper that cannot get a thread (a memory cap) is done without: the SAT side
        // runs alone.
        let handles: Vec<_> = (0..helpers)
            .filter_map(|k| {
                let (incumbent, halt, unsolvable) = (&incumbent, &halt, &unsolvable);
                let builder = std::thread::Builder::new().name(format!("planner-{k}"));
                let spawned = builder.spawn_scoped(scope, move || {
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
                        rule,
                    )
                });
                spawned.ok()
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
        sat_done.store(true, Ordering::Relaxed);
        // A limit of the SAT side's own (--max-delta, a solver's) leaves the time limit:
        // the helpers' first plan, or their proof that none exists, is still to come.
        // Under `--anytime` they go on improving it until `--timeout` (or a proof).
        if matches!(searched, Err(Error::Stopped(_))) && !incumbent.met() {
            let out_of_time = || config.timeout.is_some_and(|t| started.elapsed() >= t);
            let improving = config.anytime && config.timeout.is_some();
            while (incumbent.cost().is_none() || (improving && !incumbent.proved()))
                && !handles.iter().all(|h| h.is_finished())
                && !out_of_time()
                && config.interrupt.pending().is_none()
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
                Ok(Ok(polish)) => polish.into_iter().for_each(|p| emit(Event::Polished(p))),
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
        let mut answer = finish(config, dist, &incumbent, searched, failure, iterations);
        let objective = |sum_of_costs: u64, span: u64| if makespan { span } else { sum_of_costs };
        let (slot, cost, lower_bound) = match &mut answer {
            Ok(o) => (&mut o.bounds, Some(objective(o.sum_of_costs, o.makespan)), o.lower_bound),
            Err(Error::Stopped(p)) => {
                (&mut p.bounds, p.best.as_ref().map(|b| objective(b.1, b.2)), p.lower_bound)
            }
            Err(_) => return answer,
        };
        *slot = std::mem::take(&mut *history.lock().unwrap_or_else(std::sync::PoisonError::into_inner));
        // The list ends with the answer's own pair (the SAT side's proof is not the
        // incumbent's; the last improvements may have come within the throttle).
        if slot.last().map_or(true, |b| (b.cost, b.lower_bound) != (cost, lower_bound)) {
            slot.push(Bound { seconds: started.elapsed().as_secs_f64(), cost, lower_bound });
        }
        answer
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

/// Returns how many planner threads run beside the SAT side, and whether the one there
/// is shares a core with it: the run keeps at most its cores busy, the fewer of `--jobs`
/// and the `available` processors it may run on (its CPU affinity and cgroup quota, as
/// `available_parallelism` reads them); the SAT side keeps one busy (the classic loop:
/// one per Delta it solves at once).
fn planners(config: &Config, classic: bool, available: usize) -> (usize, bool) {
    if !config.techniques.planner {
        return (0, false);
    }
    let cores = config.jobs.clamp(1, available.max(1));
    let sat = if classic { config.jobs.max(1) } else { 1 };
    match cores.saturating_sub(sat) {
        0 => (1, true),
        free => (free, false),
    }
}

/// Returns the share of the core a planner thread that shares it with the SAT side may
/// use, by what the run needs from it (docs/engine.md, "What runs in parallel"): a first
/// plan is the answer of unbounded and most of bounded's, and the best plan of a limit
/// result; after it, a cheaper plan ends a bounded run sooner, while an optimal run is
/// decided by the proof.
fn planner_share(target: Target, anytime: bool, planned: bool) -> f64 {
    match (target, planned) {
        _ if anytime => 0.5,
        (Target::First, false) => 0.9,
        (Target::First, true) | (Target::Factor(_), false) => 0.5,
        (Target::Factor(_), true) => 0.2,
        (Target::Proof, false) => 0.1,
        (Target::Proof, true) => 0.02,
        (Target::Never, false) => 0.05,
        (Target::Never, true) => 0.01,
    }
}

/// One helper thread: the constructive planner, then (`improve`) the neighbourhood
/// search, until `halt`, the time limit, a signal or a proven optimum; under `rule`,
/// within its share of a core it shares with the SAT side.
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
    rule: Option<&(dyn Fn() -> f64 + Sync)>,
) -> Result<Option<Polish>> {
    let out_of_time = || config.timeout.is_some_and(|t| started.elapsed() >= t);
    let stopped = || halt.is_raised() || out_of_time() || config.interrupt.pending().is_some();
    let share = rule.map(|rule| Share::new(started, rule));
    let stop = || {
        if let Some(share) = &share {
            share.pace(&stopped);
        }
        stopped()
    };
    match lacam::solve(instance, dist, config.model, seed, &stop) {
        lacam::Found::Plan(paths) => {
            incumbent.offer(&paths);
        }
        lacam::Found::Unsolvable => {
            unsolvable.store(true, Ordering::SeqCst);
            incumbent.cancel().raise();
            return Ok(None);
        }
        lacam::Found::Stopped => return Ok(None),
    }
    if !improve {
        return Ok(None);
    }
    // Once the rule is met (bounded, unbounded), polish as long again as it took (the
    // replan of every agent included: it stops between two agents), then end the run.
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
    improved.map(Some)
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
                        bounds: Vec::new(),
                    }
                }
                e => return Err(e),
            };
            partial.lower_bound = partial.lower_bound.max(incumbent.lower());
            // `--anytime` improved past what bounded or unbounded promise: a plan that
            // keeps the promise at the limit is that algorithm's answer.
            match best {
                Some(b) if partial.signal.is_none() && kept(config, &b, partial.lower_bound) => {
                    let lower = partial.lower_bound;
                    Ok(answer(config, dist, b, lower, Some(partial), Vec::new()))
                }
                best => {
                    partial.best = best.map(|b| (b.paths, b.sum_of_costs, b.makespan));
                    Err(Error::Stopped(Box::new(partial)))
                }
            }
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
            Ok(answer(config, dist, b, incumbent.lower(), partial, iterations))
        }
    }
}

/// Returns whether `best` keeps `config`'s promise against `lower`: an `--anytime` run of
/// bounded within (1 + eps) of it, of unbounded any plan (the others promise a proof).
fn kept(config: &Config, best: &Best, lower: u64) -> bool {
    config.anytime
        && match config.algorithm {
            Algorithm::Bounded => best.sum_of_costs <= config.eps.max_cost(lower),
            Algorithm::Unbounded => true,
            Algorithm::Optimal | Algorithm::Makespan => false,
        }
}

/// Returns the run's answer when the incumbent `b` is it, with the bound `lower_bound`
/// and what the SAT side had when it stopped (`partial`; else `iterations`).
fn answer(
    config: &Config,
    dist: &Distances,
    b: Best,
    lower_bound: u64,
    partial: Option<Partial>,
    iterations: Vec<Iteration>,
) -> Outcome {
    let guarantee = if config.algorithm == Algorithm::Makespan {
        Guarantee::MakespanOptimal
    } else if b.sum_of_costs <= lower_bound {
        Guarantee::Optimal
    } else {
        match config.algorithm {
            Algorithm::Bounded => Guarantee::Factor(config.eps),
            _ => Guarantee::Valid,
        }
    };
    Outcome {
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
        bounds: Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::search::Techniques;

    #[test]
    fn the_run_keeps_at_most_its_cores_busy() {
        let jobs = |jobs| Config { jobs, ..Config::default() };
        // One core (or --jobs 1): one planner thread, sharing it.
        assert_eq!(planners(&jobs(2), false, 1), (1, true));
        assert_eq!(planners(&jobs(1), false, 8), (1, true));
        // Two: a planner thread on a core of its own; N: N - 1 of them.
        assert_eq!(planners(&jobs(2), false, 2), (1, false));
        assert_eq!(planners(&jobs(4), false, 8), (3, false));
        assert_eq!(planners(&jobs(4), false, 2), (1, false));
        // The classic loop keeps one core busy per Delta it solves at once.
        assert_eq!(planners(&jobs(2), true, 2), (1, true));
        assert_eq!(planners(&jobs(2), true, 4), (1, true));
        assert_eq!(planners(&jobs(3), true, 8), (1, true));
        // No planner, no thread.
        let alone = Config { techniques: Techniques { planner: false, ..Techniques::default() }, ..jobs(1) };
        assert_eq!(planners(&alone, false, 1), (0, false));
    }

    #[test]
    fn a_shared_planner_gets_what_the_run_needs_from_it() {
        let eps = crate::algorithm::Eps::default();
        // A proof needs the core: the planner gets little, and less once it has a plan.
        assert!(planner_share(Target::Proof, false, false) <= 0.1);
        assert!(planner_share(Target::Proof, false, true) <= 0.02);
        // Unbounded's answer is the first plan; bounded's mostly.
        assert!(planner_share(Target::First, false, false) >= 0.9);
        assert!(planner_share(Target::Factor(eps), false, false) >= 0.5);
        assert!(
            planner_share(Target::Factor(eps), false, true)
                < planner_share(Target::Factor(eps), false, false)
        );
        // --anytime asks for improvement and a proof alike.
        assert_eq!(planner_share(Target::Proof, true, true), 0.5);
    }
}
