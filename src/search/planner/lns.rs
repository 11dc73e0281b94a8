//! Neighbourhood repair: the large-neighbourhood search that makes a complete plan
//! cheaper (MAPF-LNS, Li, Chen, Harabor, Stuckey and Koenig, IJCAI 2021), with a repair
//! of its own: besides replanning a neighbourhood's agents one by one by safe-interval
//! A* around everyone else ([`super::sipp`]; prioritized planning, the fast repair), a
//! small neighbourhood
//! is re-solved *optimally* around everyone else's paths by the engine's group formula
//! (the same query independence detection's replans ask, [`Group::replan_avoiding`]),
//! its cost bound lowered until UNSAT: the best repair there is.
//!
//! Neighbourhoods are chosen as MAPF-LNS does, by adaptive weights over three rules: an
//! agent with a large delay and the agents in its way, the agents around an
//! intersection, and agents at random. Which repair a step uses follows their recent
//! gains per second (the formula's MDDs are cheap on a 64x64 room map and long on a
//! 256x256 one). A repair is kept only if it is cheaper; every kept plan goes to the
//! incumbent. The search starts by replanning every agent ([`Lns::restart`]).

use super::sipp;
use crate::algorithm::Algorithm;
use crate::distances::Distances;
use crate::graph::Vertex;
use crate::instance::Instance;
use crate::model::Model;
use crate::plan::path_cost;
use crate::rng::Rng;
use crate::search::incumbent::Incumbent;
use crate::search::reserve::Reservations;
use crate::search::sat::engine::formula::{self, Others};
use crate::search::sat::engine::group::Group;
use crate::search::sat::engine::Context;
use crate::search::{Config, Error, Result};
use crate::solver::{Cancel, SolverError};
use std::time::{Duration, Instant};

/// Agents in a neighbourhood replanned by A*.
const PP_SIZE: usize = 8;
/// Agents in a neighbourhood re-solved by the formula.
const SAT_SIZE: usize = 3;
/// The widest cost window over the neighbourhood's distances a formula repair takes on
/// (a wider one makes large MDDs for little gain; A* repairs it first).
const SAT_ROOM: u64 = 24;
/// One formula repair's solver calls end after this long (it then keeps what it has).
const SAT_CALL: Duration = Duration::from_millis(250);
/// Nodes one A* replan may expand before it gives up (long waits on a large map would
/// otherwise fill the time-expanded graph).
const ASTAR_NODES: usize = 200_000;
/// The same for the replan of every agent ([`Lns::restart`]), where one agent's
/// failure costs the whole replan.
const RESTART_NODES: usize = 400_000;
/// How many orders the replan of every agent tries (one try of 1000 agents on
/// warehouse-20-40-10-2-1 takes about 0.1 s; the ninth succeeded there).
const RESTARTS: usize = 40;
/// How long the replan of every agent goes on trying orders, the last try included (the
/// neighbourhoods then take over). On crowded maps every order may fail: at 1000 agents
/// on ten such rows none succeeded, after 0.1 to 8.7 s; on warehouse-20-40-10-2-1 and
/// den520d it makes the plan 10% and 8% cheaper within 2.4 s.
const RESTART_TIME: Duration = Duration::from_secs(3);
/// How often the search hands a cheaper plan to the incumbent.
const PUBLISH: Duration = Duration::from_millis(50);
/// How fast the neighbourhood rules' weights follow their recent gains.
const REACTION: f64 = 0.1;

/// Improves `incumbent`'s plan while `keep_going` says so; `halt` ends its solver calls.
/// Returns how many neighbourhoods it tried and kept, in how long.
///
/// # Errors
/// A solver that cannot be made or fails (not a limit: a repair that runs out of time
/// keeps what it has).
pub fn improve(
    instance: &Instance,
    dist: &Distances,
    config: &Config,
    incumbent: &Incumbent<'_>,
    halt: &Cancel,
    keep_going: &dyn Fn() -> bool,
    seed: u64,
) -> Result<Polish> {
    let began = Instant::now();
    let Some(best) = incumbent.best() else { return Ok(Polish::default()) };
    let solver =
        if crate::solver::in_process(&config.solver) { config.solver.clone() } else { "embedded".into() };
    let sub = Config {
        algorithm: Algorithm::Optimal,
        timeout: None,
        solver_timeout: Some(SAT_CALL),
        max_delta: None,
        solver,
        ..config.clone()
    };
    let excess = formula::Excess::new(instance.agents.len());
    let ctx = Context::quiet(instance, dist, &excess, &sub, halt.clone());
    let mut lns = Lns::new(&ctx, best.paths, seed);
    // Prioritized planning of every agent at once often beats the constructive plan
    // by far where the map is not crowded (MAPF-LNS2 starts from it).
    if keep_going() && lns.restart(keep_going) {
        incumbent.offer(&lns.paths);
    }
    // A kept repair is published at most every [`PUBLISH`], at once if it meets the stop
    // rule, and at the end, whatever ends it: a copy of the whole plan per kept step
    // would grow with the plan.
    let (mut published, mut unpublished) = (Instant::now(), false);
    let mut stepped = Ok(());
    let mut kept = 0;
    while keep_going() {
        // The atomic cost first: a copy of the plan only when another thread's is cheaper.
        if incumbent.cost().is_some_and(|c| c < lns.cost) {
            if let Some(better) = incumbent.best().filter(|b| b.sum_of_costs < lns.cost) {
                lns.adopt(better.paths);
                unpublished = false;
            }
        }
        match lns.step() {
            Ok(better) => {
                unpublished |= better;
                kept += u64::from(better);
            }
            Err(e) => {
                stepped = Err(e);
                break;
            }
        }
        if unpublished && (published.elapsed() >= PUBLISH || incumbent.meets(lns.cost)) {
            incumbent.offer(&lns.paths);
            (published, unpublished) = (Instant::now(), false);
        }
    }
    if unpublished {
        incumbent.offer(&lns.paths);
    }
    stepped.map(|()| Polish { neighbourhoods: lns.steps, kept, seconds: began.elapsed().as_secs_f64() })
}

/// What a neighbourhood search did (its `improve`): the `polish` line of a run.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Polish {
    /// Neighbourhoods tried.
    pub neighbourhoods: u64,
    /// Neighbourhoods whose repair was kept (cheaper).
    pub kept: u64,
    /// Seconds it ran, the replan of every agent included.
    pub seconds: f64,
}

/// The neighbourhood rules.
#[derive(Debug, Clone, Copy)]
enum Rule {
    /// A delayed agent and the agents in its way.
    Blocked,
    /// The agents around an intersection.
    Intersection,
    /// Agents at random.
    Random,
}

const RULES: [Rule; 3] = [Rule::Blocked, Rule::Intersection, Rule::Random];

/// The search's state: the plan, its reservations (owner: agent index) and the rules.
struct Lns<'c, 'a> {
    ctx: &'c Context<'a>,
    paths: Vec<Vec<Vertex>>,
    cost: u64,
    reserved: Reservations,
    rng: Rng,
    weights: [f64; 3],
    /// Vertices of degree three or more.
    crossings: Vec<Vertex>,
    /// Agents the blocked rule picked lately (it moves on to others).
    tabu: rustc_hash::FxHashSet<usize>,
    steps: u64,
    /// Each repair's recent gain per second (A*, formula), which sets how often the
    /// formula repair runs.
    rates: [f64; 2],
    /// Whether formula repairs are possible (the solver can be made) and worth trying.
    sat: bool,
}

impl<'c, 'a> Lns<'c, 'a> {
    fn new(ctx: &'c Context<'a>, paths: Vec<Vec<Vertex>>, seed: u64) -> Lns<'c, 'a> {
        let graph = &ctx.instance.graph;
        let crossings =
            (0..graph.num_vertices() as Vertex).filter(|&v| graph.neighbors(v).len() >= 3).collect();
        let mut lns = Lns {
            ctx,
            paths: Vec::new(),
            cost: 0,
            reserved: Reservations::default(),
            rng: Rng::new(seed),
            weights: [1.0; 3],
            crossings,
            tabu: Default::default(),
            steps: 0,
            rates: [0.0; 2],
            sat: ctx.instance.agents.len() >= 2,
        };
        lns.adopt(paths);
        lns
    }

    /// Makes `paths` the plan.
    fn adopt(&mut self, paths: Vec<Vec<Vertex>>) {
        self.reserved = Reservations::default();
        for (a, path) in paths.iter().enumerate() {
            self.reserved.add(a, std::slice::from_ref(path));
        }
        self.cost = paths.iter().map(|p| path_cost(p)).sum();
        self.paths = paths;
    }

    /// Replans every agent by A*, in order of distance, shortest first; returns whether
    /// the plan became cheaper. Shortest first, because an agent planned early parks
    /// early: the longer paths planned later bend around it, usually at no cost on an
    /// open map, where longest first makes the short ones wait at their goals for the
    /// long ones to pass (Berlin_1_256, 300 agents: 0.1% above the bound against 9.8%).
    /// An agent that finds no path moves to the front of the order for the next try
    /// (up to [`RESTARTS`] tries within [`RESTART_TIME`], while `keep_going` says so; both
    /// are asked before each agent, so a shared core's pacing holds within a try).
    fn restart(&mut self, keep_going: &dyn Fn() -> bool) -> bool {
        let dist = self.ctx.dist;
        let mut agents: Vec<usize> = (0..self.paths.len()).collect();
        agents.sort_by_key(|&a| dist.xi0_of(a));
        let old = self.cost;
        for &a in &agents {
            self.reserved.remove(a, std::slice::from_ref(&self.paths[a]));
        }
        let mut found = Err(0);
        let began = Instant::now();
        // The budget holds within a try too: one try of 1000 agents on lak303d took 8.7 s,
        // and on crowded maps every try fails.
        let out_of_time = || !keep_going() || began.elapsed() >= RESTART_TIME;
        for _ in 0..RESTARTS {
            found = self.by_astar_in_order(&agents, old, RESTART_NODES, &out_of_time);
            match found {
                Err(i) if i < agents.len() && !out_of_time() => {
                    let a = agents.remove(i);
                    agents.insert(0, a);
                }
                _ => break,
            }
        }
        match found.ok() {
            Some(new) => {
                for (&a, path) in agents.iter().zip(new) {
                    self.reserved.add(a, std::slice::from_ref(&path));
                    self.paths[a] = path;
                }
                self.cost = self.paths.iter().map(|p| path_cost(p)).sum();
                true
            }
            None => {
                for &a in &agents {
                    self.reserved.add(a, std::slice::from_ref(&self.paths[a]));
                }
                false
            }
        }
    }

    /// Tries one neighbourhood; returns whether the plan became cheaper.
    fn step(&mut self) -> Result<bool> {
        self.steps += 1;
        let n = self.paths.len();
        let by_formula = self.sat && self.rng.unit() < self.formula_share();
        let size = if by_formula { SAT_SIZE } else { PP_SIZE }.min(n);
        let rule = self.pick_rule();
        let agents = self.neighbourhood(RULES[rule], size);
        if agents.is_empty() {
            return Ok(false);
        }
        let old: u64 = agents.iter().map(|&a| path_cost(&self.paths[a])).sum();
        for &a in &agents {
            self.reserved.remove(a, std::slice::from_ref(&self.paths[a]));
        }
        let began = Instant::now();
        let repaired = if by_formula && agents.len() >= 2 {
            self.by_formula(&agents, old)?
        } else {
            self.by_astar(&agents, old)
        };
        let seconds = began.elapsed().as_secs_f64().max(1e-6);
        let gain = match repaired {
            Some(new) => {
                let cost: u64 = new.iter().map(|p| path_cost(p)).sum();
                for (&a, path) in agents.iter().zip(new) {
                    self.reserved.add(a, std::slice::from_ref(&path));
                    self.paths[a] = path;
                }
                self.cost = self.cost - old + cost;
                old - cost
            }
            None => {
                for &a in &agents {
                    self.reserved.add(a, std::slice::from_ref(&self.paths[a]));
                }
                0
            }
        };
        let w = &mut self.weights[rule];
        *w = (1.0 - REACTION) * *w + REACTION * (gain as f64 / agents.len() as f64);
        *w = w.max(0.01);
        let r = &mut self.rates[usize::from(by_formula)];
        *r = (1.0 - REACTION) * *r + REACTION * (gain as f64 / seconds);
        Ok(gain > 0)
    }

    /// Returns the share of steps the formula repair gets: as its gain per second
    /// compares with A*'s, within [1/32, 3/4]. Measured: on room-64-64-8 (500 agents)
    /// it gains as fast as A*, on den520d (1000 agents) a hundred times slower, its
    /// MDDs being long there.
    fn formula_share(&self) -> f64 {
        let [astar, formula] = self.rates;
        if astar + formula <= 0.0 {
            return 1.0 / 8.0;
        }
        (formula / (astar + formula)).clamp(1.0 / 32.0, 0.75)
    }

    fn pick_rule(&mut self) -> usize {
        let total: f64 = self.weights.iter().sum();
        let mut r = self.rng.unit() * total;
        for (i, w) in self.weights.iter().enumerate() {
            if r < *w {
                return i;
            }
            r -= w;
        }
        RULES.len() - 1
    }

    /// Returns up to `size` agents chosen by `rule`.
    fn neighbourhood(&mut self, rule: Rule, size: usize) -> Vec<usize> {
        let n = self.paths.len();
        let mut chosen: Vec<usize> = Vec::with_capacity(size);
        let add = |a: usize, chosen: &mut Vec<usize>| {
            if chosen.len() < size && !chosen.contains(&a) {
                chosen.push(a);
            }
        };
        match rule {
            Rule::Blocked => {
                let dist = self.ctx.dist;
                let delay = |a: usize| path_cost(&self.paths[a]).saturating_sub(u64::from(dist.xi0_of(a)));
                let pick = (0..n)
                    .filter(|a| !self.tabu.contains(a) && delay(*a) > 0)
                    .max_by_key(|&a| (delay(a), self.rng.below(1024)));
                let Some(a) = pick else {
                    self.tabu.clear();
                    return self.neighbourhood(Rule::Random, size);
                };
                self.tabu.insert(a);
                if self.tabu.len() * 2 > n {
                    self.tabu.clear();
                }
                add(a, &mut chosen);
                // The agents on a shortest path of `a`, at about the times `a` would pass.
                let (dg, graph) = (dist.to_goal(a), &self.ctx.instance.graph);
                let mut v = self.ctx.instance.agents[a].start;
                let mut t = 0u32;
                while chosen.len() < size {
                    for s in [t, t + 1] {
                        if let Some(b) = self.reserved.at(s, v).filter(|&b| b != a) {
                            add(b, &mut chosen);
                        }
                    }
                    let next: Vec<Vertex> = graph
                        .neighbors(v)
                        .iter()
                        .copied()
                        .filter(|&u| dg[u as usize] < dg[v as usize])
                        .collect();
                    if next.is_empty() {
                        break;
                    }
                    v = next[self.rng.below(next.len())];
                    t += 1;
                }
            }
            Rule::Intersection => {
                if self.crossings.is_empty() {
                    return self.neighbourhood(Rule::Random, size);
                }
                let v = self.crossings[self.rng.below(self.crossings.len())];
                // Agents that pass the crossing or its neighbours, at random times of theirs.
                let graph = &self.ctx.instance.graph;
                let mut near: Vec<Vertex> = vec![v];
                near.extend_from_slice(graph.neighbors(v));
                let mut visitors: Vec<usize> = near.iter().flat_map(|&u| self.reserved.visitors(u)).collect();
                visitors.sort_unstable();
                visitors.dedup();
                self.rng.shuffle(&mut visitors);
                for b in visitors {
                    add(b, &mut chosen);
                }
            }
            Rule::Random => {}
        }
        while chosen.len() < size.min(n) {
            let a = self.rng.below(n);
            add(a, &mut chosen);
        }
        chosen
    }

    /// Replans `agents` one by one in random order, each by A* around the rest, for a
    /// total below `old`; `None` (and the reservations as before) if that fails.
    fn by_astar(&mut self, agents: &[usize], old: u64) -> Option<Vec<Vec<Vertex>>> {
        let mut shuffled = agents.to_vec();
        self.rng.shuffle(&mut shuffled);
        let new = self.by_astar_in_order(&shuffled, old, ASTAR_NODES, &|| false).ok()?;
        let mut by_agent: Vec<(usize, Vec<Vertex>)> = shuffled.into_iter().zip(new).collect();
        by_agent.sort_by_key(|(a, _)| agents.iter().position(|b| b == a));
        Some(by_agent.into_iter().map(|(_, p)| p).collect())
    }

    /// [`Lns::by_astar`] in the order of `agents`, each A* within `nodes`; the paths in
    /// that order, or the index of the agent that found none (`usize::MAX` when
    /// `give_up` said so before an agent).
    fn by_astar_in_order(
        &mut self,
        agents: &[usize],
        old: u64,
        nodes: usize,
        give_up: &dyn Fn() -> bool,
    ) -> std::result::Result<Vec<Vec<Vertex>>, usize> {
        let dist = self.ctx.dist;
        let mut left = old.checked_sub(1).ok_or(usize::MAX)?;
        let mut floor: u64 = agents.iter().map(|&a| u64::from(dist.xi0_of(a))).sum();
        let mut new: Vec<Option<Vec<Vertex>>> = vec![None; agents.len()];
        for (i, &a) in agents.iter().enumerate() {
            floor -= u64::from(dist.xi0_of(a));
            let given_up = give_up();
            let found = if given_up {
                None
            } else {
                left.checked_sub(floor).and_then(|cap| self.astar(a, cap, nodes))
            };
            let Some(path) = found else {
                for (j, path) in new.iter().enumerate() {
                    if let Some(path) = path {
                        self.reserved.remove(agents[j], std::slice::from_ref(path));
                    }
                }
                return Err(if given_up { usize::MAX } else { i });
            };
            left -= path_cost(&path);
            self.reserved.add(a, std::slice::from_ref(&path));
            new[i] = Some(path);
        }
        // The caller adds the kept paths again.
        for (j, path) in new.iter().enumerate() {
            if let Some(path) = path {
                self.reserved.remove(agents[j], std::slice::from_ref(path));
            }
        }
        new.into_iter().collect::<Option<_>>().ok_or(usize::MAX)
    }

    /// Returns agent `a`'s cheapest path of cost at most `cap` around every reserved
    /// path ([`sipp::path`]), within `nodes` states.
    fn astar(&self, a: usize, cap: u64, nodes: usize) -> Option<Vec<Vertex>> {
        let (instance, dist) = (self.ctx.instance, self.ctx.dist);
        let agent = instance.agents[a];
        let cap = u32::try_from(cap).unwrap_or(u32::MAX);
        // Someone parked at the goal for good: no path ends there.
        if self.reserved.last_at(agent.goal).1 || cap < dist.xi0_of(a) {
            return None;
        }
        let query = sipp::Query {
            start: agent.start,
            goal: agent.goal,
            to_goal: dist.to_goal(a),
            cap,
            pebble: self.ctx.config.model == Model::Pebble,
            nodes,
        };
        sipp::path(&instance.graph, &self.reserved, &query)
    }

    /// Re-solves `agents` together by the group formula around the rest, lowering the
    /// cost bound below `old` until UNSAT or out of time; returns the cheapest plan found.
    fn by_formula(&mut self, agents: &[usize], old: u64) -> Result<Option<Vec<Vec<Vertex>>>> {
        let ctx = self.ctx;
        let mut group = Group::new(ctx, agents)?;
        let mut best = None;
        let mut below = old;
        while let Some(room) = below.checked_sub(1).and_then(|b| b.checked_sub(group.xi0)) {
            if room > SAT_ROOM {
                // Too wide for a formula: A* repairs such neighbourhoods.
                return Ok(best.or_else(|| self.by_astar(agents, old)));
            }
            let room = u32::try_from(room).unwrap_or(u32::MAX);
            match group.replan_avoiding(ctx, &self.reserved, Others::AllBut(usize::MAX), room) {
                Ok(true) => {
                    let plan = group.plan.clone().unwrap_or_default();
                    below = plan.iter().map(|p| path_cost(p)).sum();
                    best = Some(plan);
                }
                Ok(false) => break,
                Err(Error::Limit(_)) => break,
                Err(Error::Solver(e)) if e.is_limit() || matches!(e, SolverError::Cancelled { .. }) => break,
                Err(e) => return Err(e),
            }
        }
        Ok(best)
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::instance::json::test_instance;

    #[test]
    fn the_replan_of_every_agent_stops_within_a_try_when_told() {
        // A 4-cycle, where agent 0 goes from 0 to 1 the long way round, and an edge apart.
        let inst = test_instance(
            r#"{"vertices":6,"edges":[[0,1],[1,2],[2,3],[3,0],[4,5]],
                "agents":[{"start":0,"goal":1},{"start":4,"goal":5}]}"#,
        );
        let paths = vec![vec![0, 3, 2, 1], vec![4, 5]];
        let dist = Distances::new(&inst).unwrap();
        let (config, excess) = (Config::default(), formula::Excess::new(2));
        let ctx = Context::quiet(&inst, &dist, &excess, &config, Cancel::default());
        // Going on, the shortest path replaces the detour.
        let mut lns = Lns::new(&ctx, paths.clone(), 1);
        assert!(lns.restart(&|| true));
        assert_eq!(lns.paths, vec![vec![0, 1], vec![4, 5]]);
        // Told to stop after the first agent of the try: the plan and its reservations as
        // they were (a try of 1000 agents on lak303d took 8.7 s past its budget).
        let mut lns = Lns::new(&ctx, paths.clone(), 1);
        let calls = std::cell::Cell::new(0);
        let once = || {
            calls.set(calls.get() + 1);
            calls.get() == 1
        };
        assert!(!lns.restart(&once));
        assert_eq!(lns.paths, paths);
        assert_eq!((lns.reserved.at(1, 3), lns.reserved.at(1, 5)), (Some(0), Some(1)));
    }
}
