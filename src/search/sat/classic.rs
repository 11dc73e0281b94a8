//! The paper's loop (`--engine classic`): solve F(mu0 + Delta, Delta') for Delta = 0, 1,
//! 2, ... until the first SAT, and say what that proves.
//!
//! Distances are computed once; each iteration cuts new MDDs from them, encodes,
//! solves, and stops at the first satisfiable formula. Every earlier iteration was
//! UNSAT, which proves the optimum is at least xi0 + Delta (any plan of cost
//! xi0 + Delta - 1 or less fits the windows and the bound of iteration Delta - 1).
//! Solver failures and limits end the search with an error, never with a bound.
//!
//! With `jobs` > 1 the loop solves a window of consecutive Deltas at once, one thread
//! each (the encoding of one overlaps the solving of another): the smallest Deltas not
//! answered yet. Every algorithm's formulas are monotone in Delta (a plan of F(Delta)
//! waits one more step at the goals and is a plan of F(Delta + 1): the windows, the
//! horizon and Delta' only grow), so a SAT answer makes every larger Delta moot, and
//! those calls are cancelled. The search ends when every Delta below the smallest SAT
//! one was answered UNSAT, and fails at the smallest failed Delta once every Delta below
//! it was: the same answers, iterations, plan (for a deterministic solver) and errors as
//! one at a time, only sooner. (An UNSAT answer would decide the smaller Deltas too;
//! the window does not use that, so that `--jobs` never turns a failure into a plan.)

use super::limit_or_failure;
use crate::algorithm::Algorithm;
use crate::decode::{self, VarMap};
use crate::distances::Distances;
use crate::encode::{self, Params};
use crate::graph::Vertex;
use crate::header;
use crate::instance::Instance;
use crate::plan::{self, Iteration};
use crate::search::{costs, Config, Event, Guarantee, Outcome, Partial};
use crate::search::{Error, Result};
use crate::solver::{Answer, Cancel, Limits, Solve, SolverError};
use std::collections::{BTreeMap, BTreeSet};
use std::sync::mpsc;
use std::time::Instant;

/// Runs the paper's loop on `instance` with `solver`, reporting each step to `progress`.
///
/// # Errors
/// As [`super::run`].
pub(super) fn run(
    instance: &Instance,
    config: &Config,
    dist: &Distances,
    solver: &mut dyn Solve,
    stop: Cancel,
    progress: &mut dyn FnMut(Event<'_>),
) -> Result<Outcome> {
    let search = Search { instance, config, dist, started: Instant::now(), stop };
    let forks: Option<Vec<_>> =
        if config.jobs > 1 { (0..config.jobs).map(|_| solver.fork()).collect() } else { None };
    let mut ledger = Ledger::default();
    let ended = match forks {
        Some(solvers) => search.window(solvers, &mut ledger, progress),
        None => search.one_at_a_time(solver, &mut ledger, progress),
    };
    ended.map_err(|e| match e {
        Error::Limit(reason) => Error::Stopped(Box::new(search.partial(reason, ledger))),
        e => e,
    })
}

/// Solves the formula of Delta = `delta` of the optimal algorithm (of the makespan one
/// for [`Algorithm::Makespan`]) with `solver`, within what is left of the time limit
/// counted from `started`, and returns its iteration if it is UNSAT: the refutation
/// that proves a lower bound of xi0 + `delta` + 1 (mu0 + `delta` + 1) in one formula.
///
/// # Errors
/// [`Error::Limit`] for a limit or a SAT answer (the bound is then not proved), and
/// the errors of [`run`].
pub(super) fn refute(
    instance: &Instance,
    config: &Config,
    dist: &Distances,
    solver: &mut dyn Solve,
    started: Instant,
    delta: u32,
    progress: &mut dyn FnMut(Event<'_>),
) -> Result<Iteration> {
    let algorithm =
        if config.algorithm == Algorithm::Makespan { Algorithm::Makespan } else { Algorithm::Optimal };
    let config = Config { algorithm, ..config.clone() };
    let search = Search { instance, config: &config, dist, started, stop: Cancel::default() };
    search.may_start(delta)?;
    let solved =
        search.attempt(delta, solver, &Cancel::default(), &mut |delta, mu, variables, clauses| {
            progress(Event::Solving { delta, mu, variables, clauses });
        })?;
    progress(Event::Finished(&solved.iteration));
    match solved.paths {
        None => Ok(solved.iteration),
        Some(_) => Err(Error::Limit(format!(
            "its formula at Delta = {delta} is satisfiable, which contradicts the bound (a bug: please report it)"
        ))),
    }
}

/// What a search has settled so far: every Delta below `lo` is UNSAT, and the
/// iterations answered.
#[derive(Debug, Default)]
struct Ledger {
    lo: u32,
    iterations: Vec<Iteration>,
}

/// One search: the instance, its distances and the clock.
struct Search<'a> {
    instance: &'a Instance,
    config: &'a Config,
    dist: &'a Distances,
    started: Instant,
    /// Raised when the run's incumbent made the rest of the search moot.
    stop: Cancel,
}

/// A solved iteration: its record, and the paths of a SAT one.
struct Solved {
    iteration: Iteration,
    paths: Option<Vec<Vec<Vertex>>>,
}

/// What a worker thread of the window sends back.
enum Message {
    /// Delta's formula is built: (delta, mu, variables, clauses).
    Encoded(u32, u32, u32, usize),
    /// Delta is done, with the worker's solver to reuse.
    Done(u32, Box<Result<Solved>>, Box<dyn Solve + Send>),
    /// Delta's thread panicked (sent by its [`Report`] as it unwinds).
    Panicked(u32),
}

/// A worker's line back to the window; dropped before it said `Done` (a panic), it
/// says [`Message::Panicked`], so the window does not wait for it forever.
struct Report {
    tx: mpsc::Sender<Message>,
    delta: u32,
    done: bool,
}

impl Drop for Report {
    fn drop(&mut self) {
        if !self.done {
            let _ = self.tx.send(Message::Panicked(self.delta));
        }
    }
}

/// The running Deltas and their cancel flags; dropping it cancels them all, so that
/// the scope's join does not wait for work nobody needs.
struct Running(Vec<(u32, Cancel)>);

impl Drop for Running {
    fn drop(&mut self) {
        for (_, cancel) in &self.0 {
            cancel.raise();
        }
    }
}

impl Search<'_> {
    /// The plain loop: Delta = 0, 1, 2, ... one after the other, with `solver` itself.
    fn one_at_a_time(
        &self,
        solver: &mut dyn Solve,
        ledger: &mut Ledger,
        progress: &mut dyn FnMut(Event<'_>),
    ) -> Result<Outcome> {
        for delta in 0u32.. {
            ledger.lo = delta;
            self.may_start(delta)?;
            let solved = self
                .attempt(delta, solver, &self.stop, &mut |delta, mu, variables, clauses| {
                    progress(Event::Solving { delta, mu, variables, clauses });
                })
                .map_err(|e| self.stopped(e))?;
            progress(Event::Finished(&solved.iteration));
            ledger.iterations.push(solved.iteration);
            if let Some(paths) = solved.paths {
                return Ok(self.outcome(delta, paths, std::mem::take(&mut ledger.iterations)));
            }
        }
        Err(Error::Limit("Delta overflowed".into()))
    }

    /// The window: up to one Delta per solver at once, always the smallest ones not
    /// answered yet (see the module docs for why that is sound).
    fn window(
        &self,
        mut idle: Vec<Box<dyn Solve + Send>>,
        ledger: &mut Ledger,
        progress: &mut dyn FnMut(Event<'_>),
    ) -> Result<Outcome> {
        let (tx, rx) = mpsc::channel::<Message>();
        std::thread::scope(|scope| {
            // Every Delta below `ledger.lo` was answered UNSAT; `unsat` holds the UNSAT
            // answers above it; `sat` is the smallest SAT Delta and its paths.
            let mut next = 0u32;
            let mut unsat: BTreeSet<u32> = BTreeSet::new();
            let mut sat: Option<(u32, Vec<Vec<Vertex>>)> = None;
            // Failed Deltas: the smallest ends the search once `lo` reaches it.
            let mut failed: BTreeMap<u32, Error> = BTreeMap::new();
            // Raised on every way out, a panic included, before the scope joins.
            let mut running = Running(Vec::new());
            loop {
                if let Some(signal) = self.config.interrupt.pending() {
                    return Err(Error::Interrupted(signal));
                }
                if self.stop.is_raised() {
                    return Err(self.stopped(Error::Limit(String::new())));
                }
                if let Some((delta, paths)) = sat.take_if(|(d, _)| *d == ledger.lo) {
                    return Ok(self.outcome(delta, paths, std::mem::take(&mut ledger.iterations)));
                }
                if let Some(failure) = failed.first_entry().filter(|f| *f.key() == ledger.lo) {
                    return Err(failure.remove());
                }
                let first_failed = failed.first_key_value().map(|(&d, _)| d);
                let cap = [sat.as_ref().map(|s| s.0), first_failed].into_iter().flatten().min();
                while next < cap.unwrap_or(u32::MAX) && !idle.is_empty() {
                    if let Err(e) = self.may_start(next) {
                        failed.insert(next, e);
                        break;
                    }
                    let (delta, cancel) = (next, Cancel::default());
                    let tx = tx.clone();
                    let Some(mut solver) = idle.pop() else { break };
                    running.0.push((delta, cancel.clone()));
                    let work = cancel.clone();
                    let spawned = std::thread::Builder::new().spawn_scoped(scope, move || {
                        let mut report = Report { tx, delta, done: false };
                        let solved = self.attempt(delta, solver.as_mut(), &work, &mut |d, mu, v, c| {
                            let _ = report.tx.send(Message::Encoded(d, mu, v, c));
                        });
                        report.done = true;
                        let _ = report.tx.send(Message::Done(delta, Box::new(solved), solver));
                    });
                    if let Err(e) = spawned {
                        // No thread to be had (a memory cap): this Delta is not tried.
                        running.0.pop();
                        failed.insert(delta, Error::Limit(format!("no thread for Delta = {delta}: {e}")));
                        break;
                    }
                    next += 1;
                }
                if running.0.is_empty() {
                    // Nothing can run: the failure or limit at `next` is the answer.
                    return Err(failed
                        .pop_first()
                        .map_or_else(|| Error::Limit("Delta overflowed".into()), |f| f.1));
                }
                // `tx` lives here, so this waits for a message; a worker always sends one.
                // It also wakes to see whether the incumbent stopped the search
                // (returning then cancels the running Deltas).
                let message = match rx.recv_timeout(std::time::Duration::from_millis(20)) {
                    Ok(message) => message,
                    Err(mpsc::RecvTimeoutError::Timeout) => continue,
                    Err(mpsc::RecvTimeoutError::Disconnected) => {
                        return Err(Error::Limit("the search's threads hung up".into()))
                    }
                };
                let (delta, solved, solver) = match message {
                    Message::Encoded(delta, mu, variables, clauses) => {
                        progress(Event::Solving { delta, mu, variables, clauses });
                        continue;
                    }
                    // The scope re-raises the panic when it joins the thread.
                    Message::Panicked(delta) => {
                        return Err(Error::Limit(format!("the thread of Delta = {delta} panicked")))
                    }
                    Message::Done(delta, solved, solver) => (delta, *solved, solver),
                };
                idle.push(solver);
                running.0.retain(|(d, _)| *d != delta);
                match solved {
                    Err(Error::Solver(SolverError::Cancelled { .. })) => {}
                    Err(e @ (Error::Interrupted(_) | Error::Solver(SolverError::Interrupted { .. }))) => {
                        return Err(e);
                    }
                    Err(e) => {
                        if sat.as_ref().map_or(true, |s| delta < s.0) {
                            failed.insert(delta, e);
                        }
                    }
                    Ok(solved) => {
                        progress(Event::Finished(&solved.iteration));
                        ledger.iterations.push(solved.iteration);
                        match solved.paths {
                            None => {
                                unsat.insert(delta);
                                while unsat.remove(&ledger.lo) {
                                    ledger.lo += 1;
                                }
                            }
                            Some(paths) => {
                                if sat.as_ref().map_or(true, |s| delta < s.0) {
                                    sat = Some((delta, paths));
                                }
                            }
                        }
                    }
                }
                let cap = sat.as_ref().map_or(u32::MAX, |s| s.0);
                for (d, cancel) in &running.0 {
                    if *d > cap {
                        cancel.raise();
                    }
                }
            }
        })
    }

    /// Returns an error if Delta may not start: `--max-delta`, a signal, or no time left.
    fn may_start(&self, delta: u32) -> Result<()> {
        if self.config.max_delta.is_some_and(|m| delta > m) {
            let max = self.config.spelling.setting("max-delta", delta - 1);
            return Err(Error::Limit(format!("no plan up to {max}")));
        }
        if let Some(signal) = self.config.interrupt.pending() {
            return Err(Error::Interrupted(signal));
        }
        if self.stop.is_raised() {
            return Err(self.stopped(Error::Limit(String::new())));
        }
        Ok(())
    }

    /// Returns `e`, or a limit if the run's incumbent stopped the search (which also
    /// cancels the solver call that `e` may come from).
    fn stopped(&self, e: Error) -> Error {
        if self.stop.is_raised() {
            Error::Limit("the incumbent made the rest of the search moot".into())
        } else {
            e
        }
    }

    /// Builds and solves F(mu0 + delta, Delta'), telling `encoded` the formula's
    /// (delta, mu, variables, clauses) before it is solved.
    fn attempt(
        &self,
        delta: u32,
        solver: &mut dyn Solve,
        cancel: &Cancel,
        encoded: &mut dyn FnMut(u32, u32, u32, usize),
    ) -> Result<Solved> {
        let (config, instance, dist) = (self.config, self.instance, self.dist);
        let cancelled = || Error::Solver(SolverError::Cancelled { solver: solver.name() });
        if cancel.is_raised() {
            return Err(cancelled());
        }
        let t0 = Instant::now();
        let params = Params {
            amo: config.amo,
            one_position: config.one_position,
            cardinality: config.cardinality.unwrap_or_default(),
            ..Params::iteration(config.model, config.algorithm, config.eps, dist, delta, None)?
        };
        let mu = params.mu;
        let enc = encode::encode_at_most(instance, dist, &params, config.max_clauses)?;
        let comments = if solver.reads_comments() {
            header::comments("mapf-drive", &config.command, instance, dist, &enc)
        } else {
            Vec::new()
        };
        let encode_seconds = t0.elapsed().as_secs_f64();
        let remaining = config.timeout.map(|t| t.saturating_sub(self.started.elapsed()));
        if remaining.is_some_and(|r| r.is_zero()) {
            let reason = super::timeout_reached(config, config.timeout.unwrap_or_default());
            return Err(Error::Limit(format!("{reason} before Delta = {delta}")));
        }
        let timeout = match (remaining, config.solver_timeout) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        };
        if cancel.is_raised() {
            return Err(cancelled());
        }
        encoded(delta, mu, enc.cnf.num_vars(), enc.cnf.num_clauses());
        let t1 = Instant::now();
        let limits = Limits { timeout, cancel: cancel.clone(), interrupt: config.interrupt.clone() };
        let answer = solver.solve(&enc.cnf, &comments, &limits);
        let solve_seconds = t1.elapsed().as_secs_f64();
        let answer = answer.map_err(|e| match super::timed_out(config, self.started, &e) {
            Some(Error::Limit(reason)) => Error::Limit(format!("at Delta = {delta}: {reason}")),
            _ => limit_or_failure(e, Some(delta)),
        })?;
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
            agents: None,
            calls: None,
            start: None,
        };
        let paths = match answer {
            Answer::Sat(model) => {
                Some(decode::paths(&VarMap::of(&enc), &instance.graph, &model).map_err(Error::Decode)?)
            }
            Answer::Unsat => None,
        };
        Ok(Solved { iteration, paths })
    }

    /// Returns what the SAT iteration `delta` with `paths` proves, after the
    /// `iterations` that led to it (put in Delta order, ending with it).
    fn outcome(&self, delta: u32, paths: Vec<Vec<Vertex>>, mut iterations: Vec<Iteration>) -> Outcome {
        let (config, xi0) = (self.config, self.dist.xi0());
        // Formulas solved beyond the SAT one (under jobs > 1) prove nothing more.
        iterations.retain(|it| it.delta <= u64::from(delta));
        iterations.sort_by_key(|it| it.delta);
        let (sum_of_costs, makespan) = costs(&paths);
        let guarantee = match config.algorithm {
            Algorithm::Optimal => Guarantee::Optimal,
            Algorithm::Bounded => Guarantee::Factor(config.eps),
            Algorithm::Unbounded => {
                Guarantee::AtMost(xi0 + self.instance.agents.len() as u64 * u64::from(delta))
            }
            Algorithm::Makespan => Guarantee::MakespanOptimal,
        };
        let mu = self.dist.mu0() + delta;
        // For makespan the bound is on the makespan (docs/plan.md): every shorter horizon was UNSAT.
        let lower_bound =
            if config.algorithm == Algorithm::Makespan { u64::from(mu) } else { xi0 + u64::from(delta) };
        Outcome {
            paths,
            sum_of_costs,
            makespan,
            lower_bound,
            guarantee,
            xi0,
            mu0: self.dist.mu0(),
            iterations,
            engine: None,
            proof: crate::search::Proof::From(0),
            bounds: Vec::new(),
        }
    }
}

impl Search<'_> {
    /// Returns what a search stopped by `reason` proved: every Delta below `ledger.lo`
    /// is UNSAT (a SAT answer above it proves nothing before the smaller ones are in).
    fn partial(&self, reason: String, ledger: Ledger) -> Partial {
        let base = if self.config.algorithm == Algorithm::Makespan {
            u64::from(self.dist.mu0())
        } else {
            self.dist.xi0()
        };
        let mut iterations = ledger.iterations;
        iterations.sort_by_key(|it| it.delta);
        Partial {
            reason,
            lower_bound: base + u64::from(ledger.lo),
            best: None,
            iterations,
            engine: None,
            proof: crate::search::Proof::From(0),
            signal: None,
            bounds: Vec::new(),
        }
    }
}
