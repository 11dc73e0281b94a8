//! Independence detection (Standley, AAAI 2010) over the engine's groups: every agent
//! starts as a group of its own, planned alone; while two groups' plans collide, one is
//! replanned to avoid the other at the same cost, and if neither can be, the two merge
//! and the merged group is solved from the sum of its parts' bounds. Each group's
//! optimum bounds its agents' share of any plan, so once no plans collide the sum of
//! the groups' optima is the optimum. With `--no-independence` one group of all agents
//! starts at the pairwise bound instead.

use super::bound;
use super::collide::{collisions, Track};
use super::formula::{self, Others};
use super::group::Group;
use super::{Context, Stats, UNBOUNDED_DETOUR};
use crate::algorithm::Algorithm;
use crate::graph::Vertex;
use crate::search::reserve::Reservations;
use crate::search::{costs, Guarantee, Outcome, Partial, Result};
use std::collections::HashSet;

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
pub(super) struct Independence<'a> {
    /// The groups, each with its serial number.
    groups: Vec<(usize, Group<'a>)>,
    serial: usize,
    /// Pairs of groups (serial numbers) that have tried to avoid each other.
    tried: HashSet<(usize, usize)>,
    /// Every group's plan, by vertex (for the replans).
    reserved: Reservations,
}

impl<'a> Independence<'a> {
    /// Returns the search before its first group.
    pub(super) fn new() -> Independence<'a> {
        Independence {
            groups: Vec::new(),
            serial: 0,
            tried: HashSet::new(),
            reserved: Reservations::default(),
        }
    }

    /// Runs independence detection to the end: no two groups' plans collide.
    pub(super) fn run(&mut self, ctx: &Context<'a>) -> Result<()> {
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

    /// Returns the finished search's answer: the groups' plans and the sum of their optima.
    pub(super) fn outcome(&self, ctx: &Context<'_>) -> Outcome {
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
            bounds: Vec::new(),
        }
    }

    fn stats(&self, ctx: &Context<'_>) -> Stats {
        let mut stats = *ctx.stats.borrow();
        stats.groups = self.groups.len();
        stats.largest = self.groups.iter().map(|(_, g)| g.len()).max().unwrap_or(0);
        stats
    }

    /// Returns what the search had proved and found when `reason` stopped it.
    pub(super) fn partial(&self, ctx: &Context<'_>, reason: String) -> Partial {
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
            bounds: Vec::new(),
        }
    }
}

/// The engine's own answers prove no bound a checker could check: they are under
/// assumptions, of formulas that grow lazily, per group (search::run's refutation is
/// what `--certify` checks).
fn unproved() -> crate::search::Proof {
    crate::search::Proof::Missing(
        "the default engine's answers are not refutations a checker can check".into(),
    )
}
