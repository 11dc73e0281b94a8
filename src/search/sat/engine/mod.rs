//! The search engine (`mapf-drive --engine default`): the guarantees of the paper's
//! loop, reached by other means. See docs/engine.md.
//!
//! - **Independence detection** (Standley, AAAI 2010; `independence.rs`): each agent
//!   starts as a group of its own; while two groups' plans collide, one is replanned to
//!   avoid the other at the same cost, and if neither can be, the two merge and the
//!   merged group is solved. Each group's optimum is a lower bound on its agents' share of any plan, so
//!   once no plans collide the sum of the groups' optima is the optimum.
//! - **Incremental solving**: a group keeps one solver for its whole life (Deltas,
//!   widening, conflicts, merges); its formula (`formula/`) only grows.
//! - **Lazy widening** and **lazy conflicts**: a group's agents start at the shortest
//!   paths and only the agents whose models want more room get it, and (bounded, by
//!   default) conflict clauses are written only where a model's plan collided
//!   (`group.rs`).
//! - **A lower bound before the first formula** (`bound.rs`): merged groups start at
//!   the sum of their parts' bounds, and with one group of all agents
//!   (`--no-independence`) pairs of agents whose shortest paths may collide add their
//!   pairwise cost.

mod bound;
mod collide;
pub(crate) mod formula;
pub(crate) mod group;
mod independence;
mod single;

use super::limit_or_failure;
use crate::algorithm::Algorithm;
use crate::cardinality::Cardinality;
use crate::distances::Distances;
use crate::instance::Instance;
use crate::plan::Iteration;
use crate::search::incumbent::Incumbent;
use crate::search::{Config, Event, Outcome};
use crate::search::{Error, Result};
use crate::solver::incremental::Incremental;
use crate::solver::{Cancel, Limits, SolverError};
use formula::Style;
use independence::Independence;
use std::cell::{Cell, RefCell};
use std::time::Instant;

/// How many steps more than its window a single agent may take around other groups
/// (uMDD-SAT: the plan's guarantee grows with its windows).
const UNBOUNDED_DETOUR: u32 = 16;

/// A hash map with a fast hash for the engine's integer keys.
type FastMap<K, V> = rustc_hash::FxHashMap<K, V>;

/// Which of the engine's techniques are on (each has a flag, for ablations).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Techniques {
    /// One solver per group across calls (off: a fresh solver per call).
    pub incremental: bool,
    /// Independence detection (off: one group of all agents).
    pub independence: bool,
    /// Conflict clauses only where a plan collided (`Some(false)`: all of them from the
    /// start). `None` chooses by algorithm: lazy for bounded, all at once for the others,
    /// as the suite measured them faster (docs/engine.md).
    pub lazy_conflicts: Option<bool>,
    /// Agents widened only when their model wants it (off: every agent at Delta).
    pub lazy_widening: bool,
    /// A lower bound before the first formula (off: Delta starts at 0).
    pub lower_bound: bool,
    /// The constructive planner and the neighbourhood search beside the SAT side, with
    /// either engine ([`crate::search::incumbent`]; off: no incumbent, the SAT side alone,
    /// whose answers are the same from run to run).
    pub planner: bool,
}

impl Default for Techniques {
    fn default() -> Techniques {
        Techniques {
            incremental: true,
            independence: true,
            lazy_conflicts: None,
            lazy_widening: true,
            lower_bound: true,
            planner: true,
        }
    }
}

/// Kinds of solver queries the engine counts besides Deltas.
#[derive(Debug, Clone, Copy)]
enum Query {
    /// A replan that avoids another group (independence detection).
    Avoid,
}

/// Where a run reports its decided Deltas.
type Progress<'a> = RefCell<&'a mut dyn FnMut(Event<'_>)>;

/// What every part of one engine run shares.
pub(crate) struct Context<'a> {
    pub(crate) instance: &'a Instance,
    pub(crate) dist: &'a Distances,
    excess: &'a formula::Excess,
    pub(crate) config: &'a Config,
    started: Instant,
    cancel: Cancel,
    /// Where decided Deltas are reported (none for the pairs of the lower bound).
    progress: Option<Progress<'a>>,
    iterations: RefCell<Vec<Iteration>>,
    stats: RefCell<Stats>,
    /// The pairs' optima the lower bound has found.
    pairs: RefCell<bound::PairCache>,
    /// The run's incumbent, told every lower bound the groups prove, and whose cancel
    /// flag ends the run once the rest of it is moot.
    incumbent: Option<&'a Incumbent<'a>>,
    /// The bound of every group but the one being solved (see [`Context::publish_group`]).
    rest: Cell<u64>,
}

/// What an engine run did, for its summary line.
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
pub struct Stats {
    /// Groups at the end.
    pub groups: usize,
    /// Agents of the largest group.
    pub largest: usize,
    /// Merges of two groups.
    pub merges: u64,
    /// Replans that had to avoid another group's plan, and how many found one.
    pub replans: u64,
    /// Of which found a plan.
    pub replanned: u64,
    /// Pairs of agents the lower bound solved (their shortest paths may collide).
    pub pairs: u64,
    /// Solver calls, all groups and pairs together.
    pub calls: u64,
}

impl std::fmt::Display for Stats {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} group(s), the largest of {} agent(s); {} merge(s); {} of {} replan(s) found a plan around another group; {} pair(s) bounded; {} solver call(s)",
            self.groups, self.largest, self.merges, self.replanned, self.replans, self.pairs, self.calls
        )
    }
}

impl<'a> Context<'a> {
    /// Returns a context that starts now, reports nothing and tells no incumbent; its
    /// solver calls end when `cancel` is raised.
    pub(crate) fn quiet(
        instance: &'a Instance,
        dist: &'a Distances,
        excess: &'a formula::Excess,
        config: &'a Config,
        cancel: Cancel,
    ) -> Context<'a> {
        Context {
            instance,
            dist,
            excess,
            config,
            started: Instant::now(),
            cancel,
            progress: None,
            iterations: RefCell::default(),
            stats: RefCell::default(),
            pairs: RefCell::default(),
            incumbent: None,
            rest: Cell::new(0),
        }
    }

    /// Returns a context with another configuration that reports nothing, on this one's
    /// clock and cancel flag.
    fn sub<'b>(&'b self, config: &'b Config) -> Context<'b> {
        Context {
            started: self.started,
            ..Context::quiet(self.instance, self.dist, self.excess, config, self.cancel.clone())
        }
    }

    /// Tells the incumbent that the whole run's objective is at least `total`.
    fn publish(&self, total: u64) {
        if let Some(incumbent) = self.incumbent {
            incumbent.raise(total);
        }
    }

    /// Tells the incumbent that the group being solved has proved `proven`: with the
    /// other groups' bounds ([`Context::rest`]) a bound on the whole run's objective.
    fn publish_group(&self, proven: u64) {
        let rest = self.rest.get();
        self.publish(if self.config.algorithm == Algorithm::Makespan {
            rest.max(proven)
        } else {
            rest + proven
        });
    }

    /// Returns whether the run's time limit has passed.
    fn out_of_time(&self) -> bool {
        self.config.timeout.is_some_and(|t| self.started.elapsed() >= t)
    }

    fn style(&self) -> Style {
        let c = self.config;
        Style {
            model: c.model,
            lazy: self.config.techniques.lazy_conflicts.unwrap_or(c.algorithm == Algorithm::Bounded),
            amo: c.amo,
            cardinality: c.cardinality.unwrap_or(Cardinality::Totalizer),
            counted: matches!(c.algorithm, Algorithm::Optimal | Algorithm::Bounded),
        }
    }

    fn solver(&self) -> Result<Box<dyn Incremental>> {
        let spec = self.config.solver.as_str();
        let made = if self.config.techniques.incremental {
            crate::solver::incremental::incremental(spec)
        } else {
            crate::solver::from_spec(spec)
                .map(|s| Box::new(crate::solver::incremental::Replay::new(s)) as Box<dyn Incremental>)
        };
        made.map_err(Error::Solver)
    }

    /// Returns an error if Delta may not start: `--max-delta`, a signal.
    fn may_start(&self, delta: u32) -> Result<()> {
        if let Some(max) = self.config.max_delta.filter(|&m| delta > m) {
            return Err(Error::Limit(format!(
                "no plan up to {}",
                self.config.spelling.setting("max-delta", max)
            )));
        }
        if let Some(signal) = self.config.interrupt.pending() {
            return Err(Error::Interrupted(signal));
        }
        if self.cancel.is_raised() {
            return Err(Error::Limit("the incumbent made the rest of the search moot".into()));
        }
        Ok(())
    }

    /// Returns the limits of the next solver call: what is left of `--timeout`, capped
    /// by `--solver-timeout`.
    fn limits(&self) -> Result<Limits> {
        let remaining = self.config.timeout.map(|t| t.saturating_sub(self.started.elapsed()));
        if remaining.is_some_and(|r| r.is_zero()) {
            return Err(Error::Limit(super::timeout_reached(
                self.config,
                self.config.timeout.unwrap_or_default(),
            )));
        }
        let timeout = match (remaining, self.config.solver_timeout) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        };
        Ok(Limits { timeout, cancel: self.cancel.clone(), interrupt: self.config.interrupt.clone() })
    }

    fn failure(&self, e: SolverError) -> Error {
        if self.cancel.is_raised() {
            return Error::Limit("the incumbent made the rest of the search moot".into());
        }
        super::timed_out(self.config, self.started, &e).unwrap_or_else(|| limit_or_failure(e, None))
    }

    fn finished(&self, iteration: Iteration) {
        if let Some(progress) = &self.progress {
            (progress.borrow_mut())(Event::Finished(&iteration));
            self.iterations.borrow_mut().push(iteration);
        }
    }

    fn count(&self, query: Query, found: bool) {
        let mut stats = self.stats.borrow_mut();
        match query {
            Query::Avoid => {
                stats.replans += 1;
                stats.replanned += u64::from(found);
            }
        }
    }
}

/// Runs the engine on `instance`.
///
/// # Errors
/// [`Error::Stopped`] at a limit (with the lower bound proved so far), solver failures,
/// an interrupt.
pub(super) fn run(
    instance: &Instance,
    dist: &Distances,
    config: &Config,
    incumbent: Option<&Incumbent<'_>>,
    progress: &mut dyn FnMut(Event<'_>),
) -> Result<Outcome> {
    let excess = formula::Excess::new(instance.agents.len());
    let cancel = incumbent.map(Incumbent::cancel).unwrap_or_default();
    let ctx = Context {
        progress: Some(RefCell::new(progress)),
        incumbent,
        ..Context::quiet(instance, dist, &excess, config, cancel)
    };
    let mut search = Independence::new();
    match search.run(&ctx) {
        Ok(()) => Ok(search.outcome(&ctx)),
        Err(Error::Limit(reason)) => Err(Error::Stopped(Box::new(search.partial(&ctx, reason)))),
        Err(e) => Err(e),
    }
}
