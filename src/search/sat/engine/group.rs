//! One group of agents solved on its own: its formula, its solver, and the Delta loop
//! over them. A Delta is decided by a few solver calls on the same solver: a model
//! whose agents escaped their width widens them (lazy widening), one whose plan has
//! collisions activates their locations (lazy conflicts), and the call is repeated
//! until the model is a plan or the formula is UNSAT, which no widening or conflict
//! can change (each is a relaxation of the next). A group of one agent has no formula
//! until it takes in another group: its plans come from [`super::single`].

use super::collide::{collisions, Track};
use super::formula::{band, Formula, Location};
use super::formula::{Avoid, Others};
use super::single;
use super::{Context, Query};
use crate::algorithm::Algorithm;
use crate::graph::Vertex;
use crate::plan::{self, Iteration};
use crate::search::reserve::Reservations;
use crate::search::{Error, Result};
use crate::solver::incremental::{solve, Incremental, Verdict};
use crate::solver::SolverError;
use std::time::Instant;

/// A group: its agents (instance indices, in formula order), formula and solver, what
/// is proved about it and its plan.
pub(crate) struct Group<'a> {
    /// The agents (instance indices), in formula order.
    agents: Vec<usize>,
    /// The formula and its solver, made when the group first needs them.
    sat: Option<Sat<'a>>,
    /// Every Delta below is ruled out (UNSAT, or by a lower bound): the group's
    /// objective is at least `base() + delta`.
    pub delta: u32,
    /// The group's plan, in formula order, once it has one.
    pub plan: Option<Vec<Vec<Vertex>>>,
    /// The Delta of the plan, and the window every agent kept to.
    pub solved_at: u32,
    /// A lower bound on the objective inherited from the group's parts.
    pub floor: u64,
    /// Unbounded: the widest window a replan gave the plan (beyond `solved_at`).
    pub window: u32,
    /// The lower bound the next Delta starts from, for its record.
    pub start: Option<&'static str>,
    /// Bounded: whether the last tight query was UNSAT (the next one is loose).
    tight_failed: bool,
    /// Sum of the agents' distances.
    pub xi0: u64,
    /// Their maximum.
    pub mu0: u32,
}

/// A group's formula and the solver that keeps what it learned about it.
struct Sat<'a> {
    formula: Formula<'a>,
    solver: Box<dyn Incremental>,
}

/// What one decision of a Delta cost.
pub(super) struct Work {
    calls: u64,
    encode: f64,
    solve: f64,
}

impl<'a> Group<'a> {
    /// Returns the group of `agents` (instance indices); its formula and solver (from
    /// `ctx`) are made now for two or more agents, when first needed for one.
    ///
    /// # Errors
    /// A solver that cannot be made.
    pub fn new(ctx: &Context<'a>, agents: &[usize]) -> Result<Group<'a>> {
        let mut group = Group {
            agents: agents.to_vec(),
            sat: None,
            delta: 0,
            plan: None,
            solved_at: 0,
            floor: 0,
            window: 0,
            start: None,
            tight_failed: false,
            xi0: 0,
            mu0: 0,
        };
        if agents.len() > 1 {
            group.sat(ctx)?;
        }
        group.measure(ctx);
        Ok(group)
    }

    /// Returns the group's formula and solver, made if it has none yet.
    fn sat(&mut self, ctx: &Context<'a>) -> Result<&mut Sat<'a>> {
        if self.sat.is_none() {
            let formula = Formula::new(ctx.instance, ctx.dist, ctx.excess, ctx.style(), &self.agents);
            self.sat = Some(Sat { formula, solver: ctx.solver()? });
        }
        self.sat.as_mut().ok_or_else(|| Error::Limit("no formula".into()))
    }

    fn measure(&mut self, ctx: &Context<'_>) {
        self.xi0 = self.agents.iter().map(|&a| u64::from(ctx.dist.xi0_of(a))).sum();
        self.mu0 = self.agents.iter().map(|&a| ctx.dist.xi0_of(a)).max().unwrap_or(0);
    }

    /// Returns the agents (instance indices) in formula order.
    pub fn agents(&self) -> &[usize] {
        &self.agents
    }

    /// Returns the number of agents.
    pub fn len(&self) -> usize {
        self.agents.len()
    }

    /// Returns whether the group is one agent planned without a formula.
    fn single(&self) -> bool {
        self.agents.len() == 1 && self.sat.is_none()
    }

    /// Returns the proven lower bound on the group's objective (sum of costs; makespan
    /// for [`Algorithm::Makespan`]): the smallest value its Deltas do not rule out
    /// (xi0 + Delta, mu0 + Delta), or what its parts proved, if more.
    pub fn proven(&self, algorithm: Algorithm) -> u64 {
        (self.base(algorithm) + u64::from(self.delta)).max(self.floor)
    }

    /// Returns what Delta = 0 stands for: xi0, or mu0 for makespan.
    pub fn base(&self, algorithm: Algorithm) -> u64 {
        if algorithm == Algorithm::Makespan {
            u64::from(self.mu0)
        } else {
            self.xi0
        }
    }

    /// Takes `other`'s agents into this group (its solver keeps what it learned; the
    /// other's is dropped). The caller sets the merged group's Delta and floor.
    ///
    /// # Errors
    /// A solver that cannot be made.
    pub fn absorb(&mut self, ctx: &Context<'a>, other: Group<'_>) -> Result<()> {
        self.sat(ctx)?.formula.add_agents(&other.agents);
        self.agents.extend_from_slice(&other.agents);
        self.measure(ctx);
        self.plan = None;
        self.window = 0;
        Ok(())
    }

    /// Writes the conflict clauses of `locations` (lazy conflicts) into the formula.
    ///
    /// # Errors
    /// A solver that cannot be made.
    pub fn activate(&mut self, ctx: &Context<'a>, locations: &[Location]) -> Result<()> {
        let sat = self.sat(ctx)?;
        for &location in locations {
            sat.formula.activate(location);
        }
        Ok(())
    }

    /// Returns the slack the group's query at Delta `delta` allows: every Delta below
    /// is ruled out, so the objective is at least base + `delta`. Optimal asks for a
    /// plan of cost xi0 + Delta; bounded for one within (1 + eps) of that, with any
    /// agent free to take all the slack (UNSAT then proves more than one Delta);
    /// unbounded for one whose agents each keep to Delta (uMDD-SAT's windows); makespan
    /// for one within mu0 + Delta, or within the run's `horizon`.
    fn slack(&self, ctx: &Context<'_>, delta: u32, spare: Option<&dyn Fn(u64) -> u64>) -> u32 {
        match (ctx.config.algorithm, spare) {
            (Algorithm::Bounded, Some(spare)) => {
                let extra = spare(self.xi0 + u64::from(delta));
                delta.saturating_add(u32::try_from(extra).unwrap_or(u32::MAX))
            }
            _ => delta,
        }
    }

    /// Returns each agent's window (extra steps over its distance) and the sum of costs
    /// bound of the query at Delta `delta`.
    fn query(
        &self,
        ctx: &Context<'_>,
        delta: u32,
        spare: Option<&dyn Fn(u64) -> u64>,
    ) -> (Vec<u32>, Option<u64>) {
        match ctx.config.algorithm {
            Algorithm::Makespan => self.room(ctx, self.mu0 + delta),
            _ => self.room(ctx, self.slack(ctx, delta, spare)),
        }
    }

    /// Returns each agent's window and the sum of costs bound of a replan with `room`:
    /// slack over xi0 for the sum-of-costs algorithms (each agent's window, and the
    /// bound of optimal and bounded), the horizon for makespan.
    fn room(&self, ctx: &Context<'_>, room: u32) -> (Vec<u32>, Option<u64>) {
        let algorithm = ctx.config.algorithm;
        let caps = self
            .agents
            .iter()
            .map(|&a| {
                if algorithm == Algorithm::Makespan {
                    room.saturating_sub(ctx.dist.xi0_of(a))
                } else {
                    room
                }
            })
            .collect();
        let counted = matches!(algorithm, Algorithm::Optimal | Algorithm::Bounded);
        (caps, counted.then_some(u64::from(room)))
    }

    /// Returns the plan's cost: its sum of costs, or its makespan for makespan; the
    /// lower bound of a group not planned yet.
    pub fn cost(&self, algorithm: Algorithm) -> u64 {
        let Some(plan) = &self.plan else { return self.proven(algorithm) };
        let each = plan.iter().map(|p| crate::plan::path_cost(p));
        if algorithm == Algorithm::Makespan {
            each.max().unwrap_or(0)
        } else {
            each.sum()
        }
    }

    /// Runs the Delta loop from `self.delta` until the first SAT, which becomes the
    /// plan; each decided Delta is reported to `ctx`. Bounded: each Delta is asked for
    /// a plan at the bound first, and after that failed, for one that costs up to
    /// `spare(lower bound)` more (what the run's (1 + eps) bound leaves the group).
    ///
    /// # Errors
    /// Limits and solver failures.
    pub fn solve(&mut self, ctx: &Context<'a>, spare: &dyn Fn(u64) -> u64) -> Result<()> {
        // One agent alone: its shortest path (Delta 0 is SAT for every algorithm).
        if self.single() && self.delta == 0 {
            self.plan = single::plan(ctx, self.agents[0], 0, None).map(|p| vec![p]);
            self.solved_at = 0;
            return Ok(());
        }
        loop {
            ctx.may_start(self.delta)?;
            let delta = self.delta;
            // Bounded: the tight query first (a plan at the bound is the best answer),
            // the loose one after it failed.
            let loose = (ctx.config.algorithm == Algorithm::Bounded && self.tight_failed).then_some(spare);
            let (caps, bound) = self.query(ctx, delta, loose);
            let (found, work) = self.decide(ctx, &caps, bound)?;
            self.report(ctx, delta, bound, &caps, found.is_some(), &work);
            match found {
                Some(paths) => {
                    self.plan = Some(paths);
                    self.solved_at = delta;
                    return Ok(());
                }
                // No plan within the slack: the objective is above base + slack.
                None => {
                    self.delta = self.slack(ctx, delta, loose) + 1;
                    self.tight_failed = loose.is_none();
                    ctx.publish_group(self.proven(ctx.config.algorithm));
                }
            }
        }
    }

    /// Looks for a plan of the same bounds as the group's own that avoids `others`'
    /// paths; on success it becomes the group's plan.
    ///
    /// # Errors
    /// Limits and solver failures.
    pub fn replan_avoiding(
        &mut self,
        ctx: &Context<'a>,
        reserved: &Reservations,
        others: Others,
        room: u32,
    ) -> Result<bool> {
        let (caps, bound) = self.room(ctx, room);
        let found = if self.single() {
            let near = band(ctx.excess.of(ctx.dist, self.agents[0]), caps[0]);
            let avoid = Avoid::select(reserved, others, &near, 0);
            single::plan(ctx, self.agents[0], caps[0], Some(&avoid)).map(|p| vec![p])
        } else {
            let sat = self.sat(ctx)?;
            let selector = sat.formula.selector();
            let avoid = Avoid::select(reserved, others, &sat.formula.band(&caps), selector);
            sat.formula.begin_avoid(avoid);
            let found = self.decide(ctx, &caps, bound);
            if let Some(sat) = &mut self.sat {
                sat.formula.end_avoid();
            }
            found?.0
        };
        ctx.count(Query::Avoid, found.is_some());
        Ok(match found {
            Some(paths) => {
                self.plan = Some(paths);
                true
            }
            None => false,
        })
    }

    /// Decides the group's formula within `caps` and `bound`: repeats solver calls,
    /// widening and activating as the models ask, until a plan or UNSAT.
    fn decide(
        &mut self,
        ctx: &Context<'a>,
        caps: &[u32],
        bound: Option<u64>,
    ) -> Result<(Option<Vec<Vec<Vertex>>>, Work)> {
        let mut work = Work { calls: 0, encode: 0.0, solve: 0.0 };
        let Sat { formula, solver } = self.sat(ctx)?;
        loop {
            let t0 = Instant::now();
            if !ctx.config.techniques.lazy_widening {
                for (a, &cap) in caps.iter().enumerate() {
                    formula.widen(a, cap);
                }
            }
            let assumptions = formula.assumptions(&|a| caps[a], bound);
            work.encode += t0.elapsed().as_secs_f64();
            let t1 = Instant::now();
            let limits = ctx.limits()?;
            let verdict = solve(solver.as_mut(), &formula.cnf, &assumptions, &limits);
            work.solve += t1.elapsed().as_secs_f64();
            work.calls += 1;
            ctx.stats.borrow_mut().calls += 1;
            let values = match verdict.map_err(|e| ctx.failure(e))? {
                Verdict::Unsat { .. } => return Ok((None, work)),
                Verdict::Sat(values) => values,
            };
            let t2 = Instant::now();
            let decoded = formula.decode(&values);
            let escaped: Vec<bool> = {
                let mut e = vec![false; formula.len()];
                for &(a, _) in &decoded.escapes {
                    e[a] = true;
                }
                e
            };
            let tracks: Vec<Track<'_>> = decoded
                .paths
                .iter()
                .zip(&escaped)
                .map(|(path, &gone)| Track { path, parks: !gone })
                .collect();
            let found = collisions(&tracks, ctx.config.model, false, &|_, _| true);
            if decoded.escapes.is_empty() && found.is_empty() {
                work.encode += t2.elapsed().as_secs_f64();
                return Ok((Some(decoded.paths), work));
            }
            let before = formula.cnf.num_clauses();
            for &(a, level) in &decoded.escapes {
                formula.widen(a, level.min(caps[a]));
            }
            for c in &found {
                formula.activate(c.location);
            }
            // Each round must rule the model out, or the loop would not end.
            if formula.cnf.num_clauses() == before {
                return Err(Error::Solver(SolverError::WrongModel {
                    solver: format!(
                        "{} (the engine's model is no plan and adds no clause: a bug)",
                        solver.name()
                    ),
                    clause_index: 0,
                }));
            }
            work.encode += t2.elapsed().as_secs_f64();
        }
    }

    fn report(
        &mut self,
        ctx: &Context<'_>,
        delta: u32,
        bound: Option<u64>,
        caps: &[u32],
        sat: bool,
        work: &Work,
    ) {
        let mu = self.agents.iter().zip(caps).map(|(&a, &cap)| ctx.dist.xi0_of(a) + cap).max().unwrap_or(0);
        let (variables, clauses) =
            self.sat.as_ref().map_or((0, 0), |s| (s.formula.cnf.num_vars(), s.formula.cnf.num_clauses()));
        let iteration = Iteration {
            delta: u64::from(delta),
            mu: u64::from(mu),
            delta_prime: bound,
            variables: u64::from(variables),
            clauses: clauses as u64,
            encode_seconds: work.encode,
            solve_seconds: work.solve,
            answer: if sat { plan::Answer::Sat } else { plan::Answer::Unsat },
            certified: None,
            certificate: None,
            agents: Some(self.agents.len() as u64),
            calls: Some(work.calls),
            start: self.start.map(str::to_owned),
        };
        self.start = None;
        ctx.finished(iteration);
    }
}
