//! The search engine (`mapf-drive --engine default`): the guarantees of the paper's
//! loop, reached by other means. See docs/engine.md.
//!
//! - **Independence detection** (Standley, AAAI 2010): each agent starts as a group of
//!   its own; while two groups' plans collide, one is replanned to avoid the other at
//!   the same cost, and if neither can be, the two merge and the merged group is
//!   solved. Each group's optimum is a lower bound on its agents' share of any plan, so
//!   once no plans collide the sum of the groups' optima is the optimum.
//! - **Incremental solving**: a group keeps one solver for its whole life (Deltas,
//!   widening, conflicts, merges); its formula (`formula.rs`) only grows.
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
mod counter;
mod formula;
mod group;
mod repair;
mod reserve;
mod single;
mod sipp;

pub(super) use repair::improve;

use super::incumbent::Incumbent;
use super::{costs, limit_or_failure, Config, Event, Guarantee, Outcome, Partial};
use crate::algorithm::Algorithm;
use crate::cardinality::Cardinality;
use crate::distances::Distances;
use crate::graph::Vertex;
use crate::instance::Instance;
use crate::plan::Iteration;
use crate::search::{Error, Result};
use crate::solver::incremental::Incremental;
use crate::solver::{Cancel, Limits, SolverError};
use collide::{collisions, Track};
use formula::Style;
use group::Group;
use reserve::{Others, Reservations};
use std::cell::{Cell, RefCell};
use std::collections::HashSet;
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
pub(super) struct Context<'a> {
    instance: &'a Instance,
    dist: &'a Distances,
    excess: &'a formula::Excess,
    config: &'a Config,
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
    fn quiet(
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
            return Err(Error::Limit(format!("no plan up to --max-delta {max}")));
        }
        if let Some(signal) = crate::interrupt::pending() {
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
            return Err(Error::Limit(super::timeout_reached(self.config.timeout.unwrap_or_default())));
        }
        let timeout = match (remaining, self.config.solver_timeout) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        };
        Ok(Limits { timeout, cancel: self.cancel.clone() })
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
    let mut search = Independence {
        groups: Vec::new(),
        serial: 0,
        tried: HashSet::new(),
        reserved: Reservations::default(),
    };
    match search.run(&ctx) {
        Ok(()) => Ok(search.outcome(&ctx)),
        Err(Error::Limit(reason)) => Err(Error::Stopped(Box::new(search.partial(&ctx, reason)))),
        Err(e) => Err(e),
    }
}

/// Which lower bound a group's search starts from (a decided Delta's `start`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Start {
    /// The sum of its parts' bounds (a merged group).
    Parts,
    /// The pairwise bound ([`bound::pairwise`]).
    Pairs,
}

impl Start {
    fn name(self) -> &'static str {
        match self {
            Start::Parts => "parts",
            Start::Pairs => "pairs",
        }
    }
}

/// Raises `group`'s Delta (or, for uMDD-SAT, whose Deltas are windows, its floor) to a
/// lower bound `bound` on its objective found by `method`.
fn start_at(ctx: &Context<'_>, group: &mut Group<'_>, bound: u64, method: Start) {
    let algorithm = ctx.config.algorithm;
    group.floor = group.floor.max(bound);
    if algorithm != Algorithm::Unbounded {
        let delta = u32::try_from(bound.saturating_sub(group.base(algorithm))).unwrap_or(u32::MAX);
        if delta > group.delta {
            group.delta = delta;
            group.start = Some(method.name());
        }
    }
}

/// The groups and what independence detection has tried.
struct Independence<'a> {
    /// The groups, each with its serial number.
    groups: Vec<(usize, Group<'a>)>,
    serial: usize,
    /// Pairs of groups (serial numbers) that have tried to avoid each other.
    tried: HashSet<(usize, usize)>,
    /// Every group's plan, by vertex (for the replans).
    reserved: Reservations,
}

impl<'a> Independence<'a> {
    fn run(&mut self, ctx: &Context<'a>) -> Result<()> {
        let n = ctx.instance.agents.len();
        if !ctx.config.techniques.independence {
            let all: Vec<usize> = (0..n).collect();
            let mut group = Group::new(ctx, &all)?;
            if ctx.config.techniques.lower_bound {
                start_at(ctx, &mut group, bound::pairwise(ctx, &all)?, Start::Pairs);
                ctx.publish(group.proven(ctx.config.algorithm));
            }
            self.push(group);
            let eps = ctx.config.eps;
            return self.groups[0].1.solve(ctx, &|lb| eps.max_cost(lb) - lb);
        }
        // All groups first, so that a limit on the way still counts every agent's distance.
        for a in 0..n {
            let group = Group::new(ctx, &[a])?;
            self.push(group);
        }
        // Each agent's shortest path, around the paths planned before it if it can be
        // (fewer collisions to resolve later; any shortest path otherwise).
        for g in 0..n {
            // With many agents this loop alone takes seconds: the incumbent may end it.
            ctx.may_start(0)?;
            self.groups[g].1.solve(ctx, &|_| 0)?;
            let serial = self.groups[g].0;
            self.reserved.add(serial, self.groups[g].1.plan.as_deref().unwrap_or_default());
            if g > 0 && self.collides(ctx, g) {
                self.avoid(ctx, g, Others::AllBut(serial))?;
            }
        }
        loop {
            ctx.may_start(0)?;
            ctx.publish(self.bound(ctx));
            let Some((i, j)) = self.first_collision(ctx) else { return Ok(()) };
            let (si, sj) = (self.groups[i].0, self.groups[j].0);
            // The smaller group is cheaper to replan: around every other group first
            // (then it collides with nobody), then around the one it collided with.
            let (small, large) =
                if self.groups[i].1.len() <= self.groups[j].1.len() { (i, j) } else { (j, i) };
            let (ss, sl) = (self.groups[small].0, self.groups[large].0);
            if self.tried.insert((si.min(sj), si.max(sj)))
                && (self.avoid(ctx, small, Others::AllBut(ss))?
                    || self.avoid(ctx, small, Others::Only(sl))?
                    || self.avoid(ctx, large, Others::Only(ss))?)
            {
                continue;
            }
            self.merge(ctx, i, j)?;
        }
    }

    fn push(&mut self, group: Group<'a>) {
        self.serial += 1;
        self.groups.push((self.serial, group));
    }

    /// Returns whether group `g`'s plan collides with another group's.
    fn collides(&self, ctx: &Context<'_>, g: usize) -> bool {
        let mut mine = Vec::new();
        let mut tracks = Vec::new();
        for (h, (_, group)) in self.groups.iter().enumerate() {
            for path in group.plan.iter().flatten() {
                mine.push(h == g);
                tracks.push(Track { path, parks: true });
            }
        }
        !collisions(&tracks, ctx.config.model, true, &|a, b| mine[a] != mine[b]).is_empty()
    }

    /// Returns the two groups of the earliest collision between different groups' plans.
    fn first_collision(&self, ctx: &Context<'_>) -> Option<(usize, usize)> {
        let mut owner = Vec::new();
        let mut tracks = Vec::new();
        for (g, (_, group)) in self.groups.iter().enumerate() {
            for path in group.plan.iter().flatten() {
                owner.push(g);
                tracks.push(Track { path, parks: true });
            }
        }
        let found = collisions(&tracks, ctx.config.model, true, &|a, b| owner[a] != owner[b]);
        found.first().map(|c| (owner[c.agents.0], owner[c.agents.1]))
    }

    /// Replans group `i` to avoid the plans of the `others` groups at the same bounds;
    /// a new plan replaces the group's reservations.
    fn avoid(&mut self, ctx: &Context<'a>, i: usize, others: Others) -> Result<bool> {
        let algorithm = ctx.config.algorithm;
        let group = &self.groups[i].1;
        // The room a replan has: the optimum's slack (optimal); the plan's own slack,
        // then that and what the bound leaves over the whole plan (bounded); the
        // window, then a wider one (unbounded); the run's horizon (makespan).
        let own =
            u32::try_from(group.cost(algorithm).saturating_sub(group.base(algorithm))).unwrap_or(u32::MAX);
        let rooms: Vec<u32> = match algorithm {
            Algorithm::Optimal => vec![group.solved_at],
            Algorithm::Bounded => {
                // A formula's query widens with its room: at most the group's own share.
                let share = if group.len() == 1 {
                    u64::MAX
                } else {
                    ctx.config.eps.max_cost(group.cost(algorithm)) - group.cost(algorithm)
                };
                let spare = u32::try_from(self.spare(ctx).min(share)).unwrap_or(u32::MAX);
                if spare > 0 {
                    vec![own, own.saturating_add(spare)]
                } else {
                    vec![own]
                }
            }
            // A single agent's search finds its cheapest detour whatever the window; a
            // formula would widen with it.
            Algorithm::Unbounded if group.len() == 1 => {
                vec![group.solved_at, group.solved_at + UNBOUNDED_DETOUR]
            }
            Algorithm::Unbounded => vec![group.solved_at],
            Algorithm::Makespan => vec![u32::try_from(self.bound(ctx)).unwrap_or(u32::MAX)],
        };
        for room in rooms {
            let (serial, group) = &mut self.groups[i];
            let old = group.plan.clone().unwrap_or_default();
            if group.replan_avoiding(ctx, &self.reserved, others, room)? {
                if algorithm == Algorithm::Unbounded {
                    group.window = group.window.max(room);
                }
                self.reserved.remove(*serial, &old);
                self.reserved.add(*serial, group.plan.as_deref().unwrap_or_default());
                return Ok(true);
            }
        }
        Ok(false)
    }

    /// Bounded: returns how much more the plan may cost, over all groups, and still be
    /// within (1 + eps) of the proven lower bound.
    fn spare(&self, ctx: &Context<'_>) -> u64 {
        let allowed = ctx.config.eps.max_cost(self.bound(ctx));
        let cost: u64 = self.groups.iter().map(|(_, g)| g.cost(Algorithm::Bounded)).sum();
        allowed.saturating_sub(cost)
    }

    /// Merges groups `i` and `j` and solves the merged group, starting from the bound
    /// their parts prove (a merged group's optimum is at least the sum of its parts'
    /// optima: each part's plan within it is a plan of the part alone).
    fn merge(&mut self, ctx: &Context<'a>, i: usize, j: usize) -> Result<()> {
        let (sx, x) = self.groups.remove(i.max(j));
        let (sy, y) = self.groups.remove(i.min(j));
        self.reserved.remove(sx, x.plan.as_deref().unwrap_or_default());
        self.reserved.remove(sy, y.plan.as_deref().unwrap_or_default());
        let (mut a, b) = if x.len() >= y.len() { (x, y) } else { (y, x) };
        let algorithm = ctx.config.algorithm;
        let parts = match algorithm {
            Algorithm::Makespan => a.proven(algorithm).max(b.proven(algorithm)),
            _ => a.proven(algorithm) + b.proven(algorithm),
        };
        // uMDD-SAT's windows: a plan of the merged group within window w gives each part
        // one, so every window below both parts' is UNSAT.
        let window = a.delta.max(b.delta);
        // Where the parts' plans collide, the merged formula needs the conflict clauses
        // at once (lazy conflicts would only find them after a first call).
        let known: Vec<formula::Location> = {
            let (pa, pb) = (a.plan.as_deref().unwrap_or_default(), b.plan.as_deref().unwrap_or_default());
            let tracks: Vec<Track<'_>> =
                pa.iter().chain(pb).map(|path| Track { path, parks: true }).collect();
            let split = pa.len();
            collisions(&tracks, ctx.config.model, false, &|x, y| (x < split) != (y < split))
                .into_iter()
                .map(|c| c.location)
                .collect()
        };
        a.absorb(ctx, b)?;
        a.activate(ctx, &known)?;
        a.delta = 0;
        a.floor = parts;
        // The lower bound: start where the parts' bounds put the merged group.
        if ctx.config.techniques.lower_bound {
            match algorithm {
                Algorithm::Unbounded => a.delta = window,
                _ => start_at(ctx, &mut a, parts, Start::Parts),
            }
        }
        ctx.stats.borrow_mut().merges += 1;
        // Bounded: the merged group may cost what the (1 + eps) bound leaves after the
        // other groups' plans.
        let eps = ctx.config.eps;
        let (rest_bound, rest_cost) =
            (self.bound(ctx), self.groups.iter().map(|(_, g)| g.cost(algorithm)).sum::<u64>());
        // At most the group's own share, though: a wider query widens the formula more.
        let spare = |lb: u64| {
            let left = eps.max_cost(lb + rest_bound).saturating_sub(lb + rest_cost);
            left.min(eps.max_cost(lb) - lb)
        };
        // Kept even if solving fails, so that a limit still counts what it proved.
        ctx.rest.set(rest_bound);
        ctx.publish_group(a.proven(algorithm));
        let solved = a.solve(ctx, &spare);
        self.push(a);
        if let Some((serial, group)) = self.groups.last() {
            self.reserved.add(*serial, group.plan.as_deref().unwrap_or_default());
        }
        solved
    }

    /// Returns the lower bound proved on the objective: the groups' bounds summed
    /// (their maximum for makespan).
    fn bound(&self, ctx: &Context<'_>) -> u64 {
        let algorithm = ctx.config.algorithm;
        let each = self.groups.iter().map(|(_, g)| g.proven(algorithm));
        match algorithm {
            Algorithm::Makespan => each.max().unwrap_or(0),
            _ => each.sum(),
        }
    }

    fn paths(&self, ctx: &Context<'_>) -> Option<Vec<Vec<Vertex>>> {
        let mut paths = vec![Vec::new(); ctx.instance.agents.len()];
        for (_, group) in &self.groups {
            let plan = group.plan.as_ref()?;
            for (&a, path) in group.agents().iter().zip(plan) {
                paths[a] = path.clone();
            }
        }
        Some(paths)
    }

    fn outcome(&self, ctx: &Context<'_>) -> Outcome {
        let config = ctx.config;
        let paths = self.paths(ctx).unwrap_or_default();
        let (sum_of_costs, makespan) = costs(&paths);
        let k = |g: &Group<'_>| g.len() as u64 * u64::from(g.solved_at.max(g.window));
        let guarantee = match config.algorithm {
            Algorithm::Optimal => Guarantee::Optimal,
            Algorithm::Bounded => Guarantee::Factor(config.eps),
            Algorithm::Unbounded => Guarantee::AtMost(self.groups.iter().map(|(_, g)| g.xi0 + k(g)).sum()),
            Algorithm::Makespan => Guarantee::MakespanOptimal,
        };
        Outcome {
            paths,
            sum_of_costs,
            makespan,
            lower_bound: self.bound(ctx),
            guarantee,
            xi0: ctx.dist.xi0(),
            mu0: ctx.dist.mu0(),
            iterations: ctx.iterations.borrow().clone(),
            engine: Some(self.stats(ctx)),
            proof: unproved(),
        }
    }

    fn stats(&self, ctx: &Context<'_>) -> Stats {
        let mut stats = *ctx.stats.borrow();
        stats.groups = self.groups.len();
        stats.largest = self.groups.iter().map(|(_, g)| g.len()).max().unwrap_or(0);
        stats
    }

    fn partial(&self, ctx: &Context<'_>, reason: String) -> Partial {
        // Before every agent is in a group (a limit while the pairs are bounded), the
        // groups' bounds alone may be below the shortest paths'.
        let floor = match ctx.config.algorithm {
            Algorithm::Makespan => u64::from(ctx.dist.mu0()),
            _ => ctx.dist.xi0(),
        };
        Partial {
            reason,
            lower_bound: self.bound(ctx).max(floor),
            best: None,
            iterations: ctx.iterations.borrow().clone(),
            engine: Some(self.stats(ctx)),
            proof: unproved(),
            signal: None,
        }
    }
}

/// The engine's own answers prove no bound a checker could check: they are under
/// assumptions, of formulas that grow lazily, per group (search::run's refutation is
/// what `--certify` checks).
fn unproved() -> super::Proof {
    super::Proof::Missing("the default engine's answers are not refutations a checker can check".into())
}
