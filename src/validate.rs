//! The plan validator: a verdict on a plan and, if it is invalid, its first violation.
//!
//! It shares no code with the encoder: it never imports `distances`, `mdd` or
//! `encode`, and it does not use [`Graph::neighbors`](crate::graph::Graph::neighbors).
//! Moves are checked against the instance's raw [`Shape`]: on a grid, vertex v is the
//! v-th passable cell of the bitmap in row-major order (recomputed here) and a move
//! must change one coordinate by one; on a JSON graph it must follow a listed edge.
//!
//! What is checked, in this order (the first failure is the verdict):
//! 1. the plan has one path per agent, and no path is empty;
//! 2. time step by time step, from t=0 to the makespan (an agent whose path has ended
//!    stays at its last vertex): every agent is on a vertex of the graph, at its start
//!    at t=0, and moved along an edge or waited; then no two agents share a vertex
//!    (vertex conflict); then no two agents swap vertices (swap conflict); then, under
//!    [`Model::Pebble`] only, no agent enters a vertex another agent occupied at the
//!    step before (following);
//! 3. every path ends at its agent's goal;
//! 4. the claims: the sum of costs and the makespan match the paths, the lower bound
//!    is at most the sum of costs (at most the makespan for
//!    [`Algorithm::Makespan`]), `optimal` has sum of costs equal to the lower bound,
//!    and `bounded` has sum of costs at most `(1 + eps) * lower_bound`, computed
//!    exactly ([`Eps::allows`]). A limit result (`status` `limit`) claims only its
//!    lower bound, and one that holds no plan is [`Violation::NoPlan`].
//!
//! Agents are numbered from 0 in scen order, cells are `(x,y)` with x the column.

use crate::graph::{Shape, Vertex};
use crate::instance::Instance;
use crate::model::Model;
use crate::plan::file::{OffGraph, OffGraphWhy, PlanFile};
use crate::plan::{path_cost, Algorithm, Eps, Plan, Status};
use std::collections::{HashMap, HashSet};
use std::fmt;
use std::ops::ControlFlow;

/// What a valid plan achieves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Report {
    /// Number of agents.
    pub agents: usize,
    /// Sum of the agents' costs.
    pub sum_of_costs: u64,
    /// The last arrival time.
    pub makespan: u64,
}

impl fmt::Display for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = if self.agents == 1 { "" } else { "s" };
        write!(f, "{} agent{s}, sum of costs {}, makespan {}", self.agents, self.sum_of_costs, self.makespan)
    }
}

/// The first thing wrong with a plan. `Display` is `kind: details`, naming agents,
/// time and cells.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum Violation {
    /// A limit result (`"status": "limit"`) that holds no plan.
    #[error("no plan: the run stopped at a limit ({reason}) before it found one")]
    NoPlan {
        /// The limit.
        reason: String,
    },
    /// The plan has a different number of paths than the instance has agents.
    #[error("agent count: the plan has {found} path(s), but the instance has {expected} agent(s)")]
    AgentCount {
        /// Agents of the instance.
        expected: usize,
        /// Paths of the plan.
        found: usize,
    },
    /// A path without even a t=0 position.
    #[error("empty path: agent {agent} has no position at t=0")]
    EmptyPath {
        /// The agent.
        agent: usize,
    },
    /// A position that is not a vertex: blocked, outside the map, or an unknown id.
    #[error("{0}")]
    OffGraph(OffGraph),
    /// An agent not at its start at t=0.
    #[error("wrong start: agent {agent} is at {found} at t=0, but its start is {start}")]
    Start {
        /// The agent.
        agent: usize,
        /// Where the plan has it.
        found: String,
        /// Its start.
        start: String,
    },
    /// A step between two different vertices that are not adjacent.
    #[error("non-adjacent move: agent {agent} moves from {from} at t={} to {to} at t={time}", .time.saturating_sub(1))]
    Move {
        /// The agent.
        agent: usize,
        /// The time it arrives at `to`.
        time: usize,
        /// Where it was at `time - 1`.
        from: String,
        /// Where it is at `time`.
        to: String,
    },
    /// Two agents on one vertex at once.
    #[error("vertex conflict: agents {first} and {second} both at {at} at t={time}")]
    VertexConflict {
        /// The lower-numbered agent.
        first: usize,
        /// The other agent.
        second: usize,
        /// The shared vertex.
        at: String,
        /// The time.
        time: usize,
    },
    /// Two agents traversing one edge in opposite directions at once.
    #[error("swap conflict: agents {first} and {second} swap {a} and {b} between t={} and t={time}", .time.saturating_sub(1))]
    SwapConflict {
        /// The agent that moves from `a` to `b`.
        first: usize,
        /// The agent that moves from `b` to `a`.
        second: usize,
        /// `first`'s vertex at `time - 1`.
        a: String,
        /// `second`'s vertex at `time - 1`.
        b: String,
        /// The time both arrive.
        time: usize,
    },
    /// Pebble model: an agent entering a vertex that was occupied at the step before.
    #[error("following: agent {follower} enters {at} at t={time}, which agent {leader} occupied at t={}", .time.saturating_sub(1))]
    Following {
        /// The agent that enters.
        follower: usize,
        /// The agent that was there.
        leader: usize,
        /// The vertex.
        at: String,
        /// The time `follower` arrives.
        time: usize,
    },
    /// A path that does not end at its agent's goal.
    #[error("wrong goal: agent {agent} ends at {found} at t={time}, but its goal is {goal}")]
    Goal {
        /// The agent.
        agent: usize,
        /// Where its path ends.
        found: String,
        /// When it gets there.
        time: usize,
        /// Its goal.
        goal: String,
    },
    /// A claimed sum of costs that the paths do not have.
    #[error("wrong sum of costs: the plan claims {claimed}, but its paths cost {actual}")]
    SumOfCosts {
        /// What the plan says.
        claimed: u64,
        /// What the paths cost.
        actual: u64,
    },
    /// A claimed makespan that the paths do not have.
    #[error("wrong makespan: the plan claims {claimed}, but its last agent arrives at t={actual}")]
    Makespan {
        /// What the plan says.
        claimed: u64,
        /// The last arrival.
        actual: u64,
    },
    /// A lower bound above what the plan achieves: the bound is wrong.
    #[error("lower bound above cost: the plan claims lower_bound {lower_bound}, but its {what} is {cost}")]
    LowerBound {
        /// The claimed lower bound.
        lower_bound: u64,
        /// `sum of costs` or `makespan`.
        what: &'static str,
        /// The plan's sum of costs or makespan.
        cost: u64,
    },
    /// An `optimal` plan whose sum of costs is above its lower bound.
    #[error("not optimal: algorithm optimal claims sum of costs = lower_bound {lower_bound}, but the sum of costs is {sum_of_costs}")]
    NotOptimal {
        /// The claimed lower bound.
        lower_bound: u64,
        /// The plan's sum of costs.
        sum_of_costs: u64,
    },
    /// A `bounded` plan above `(1 + eps) * lower_bound`.
    #[error("bound violated: algorithm bounded with eps {eps} and lower_bound {lower_bound} allows a sum of costs of at most {max}, but it is {sum_of_costs}")]
    Bound {
        /// The claimed eps.
        eps: Eps,
        /// The claimed lower bound.
        lower_bound: u64,
        /// `floor((1 + eps) * lower_bound)`.
        max: u64,
        /// The plan's sum of costs.
        sum_of_costs: u64,
    },
}

/// Returns what `plan` achieves on `instance` under `model`, or its first violation.
///
/// # Errors
/// The first [`Violation`] in the order of the module documentation.
pub fn check(instance: &Instance, plan: &Plan, model: Model) -> Result<Report, Violation> {
    if let Status::Limit { reason } = &plan.claims.status {
        if plan.paths.is_empty() && !instance.agents.is_empty() {
            return Err(Violation::NoPlan { reason: reason.clone() });
        }
    }
    let board = Board::new(instance);
    check_steps(&board, instance, plan, model, None)?;
    for (agent, (path, a)) in plan.paths.iter().zip(&instance.agents).enumerate() {
        if let Some(&end) = path.last() {
            if end != a.goal {
                return Err(Violation::Goal {
                    agent,
                    found: board.name(end),
                    time: path_cost(path) as usize,
                    goal: board.name(a.goal),
                });
            }
        }
    }
    check_claims(plan)?;
    Ok(Report { agents: plan.num_agents(), sum_of_costs: plan.sum_of_costs(), makespan: plan.makespan() })
}

/// Returns what a plan file achieves, or its first violation; a position off the
/// graph is reported unless an earlier time step already has a violation.
///
/// # Errors
/// The first [`Violation`], as for [`check`].
pub fn check_file(instance: &Instance, file: &PlanFile, model: Model) -> Result<Report, Violation> {
    match &file.off_graph {
        None => check(instance, &file.plan, model),
        Some(off) => {
            check_steps(&Board::new(instance), instance, &file.plan, model, Some(off.time))?;
            Err(Violation::OffGraph(off.clone()))
        }
    }
}

/// Checks steps 1 and 2 of the module documentation, for times before `horizon`
/// (all times if `None`; with a horizon, paths may be empty).
fn check_steps(
    board: &Board,
    instance: &Instance,
    plan: &Plan,
    model: Model,
    horizon: Option<usize>,
) -> Result<(), Violation> {
    let k = instance.agents.len();
    if plan.paths.len() != k {
        return Err(Violation::AgentCount { expected: k, found: plan.paths.len() });
    }
    // A file cut at t=0 has only empty paths, and nothing to check before the cut.
    if horizon != Some(0) {
        if let Some(agent) = plan.paths.iter().position(Vec::is_empty) {
            return Err(Violation::EmptyPath { agent });
        }
    }
    let steps = plan.paths.iter().map(Vec::len).max().unwrap_or(0);
    let steps = horizon.map_or(steps, |h| steps.min(h));
    let mut prev: Vec<Vertex> = Vec::with_capacity(k);
    let mut prev_at: HashMap<Vertex, usize> = HashMap::with_capacity(k);
    for time in 0..steps {
        // No path is empty here (checked above whenever `steps > 0`): the 0 is never used.
        let cur: Vec<Vertex> =
            plan.paths.iter().map(|p| p.get(time).or(p.last()).copied().unwrap_or(0)).collect();
        for (agent, (&v, a)) in cur.iter().zip(&instance.agents).enumerate() {
            board
                .on_graph(v)
                .map_err(|why| Violation::OffGraph(OffGraph { agent, time, place: board.name(v), why }))?;
            match prev.get(agent) {
                None if v != a.start => {
                    return Err(Violation::Start { agent, found: board.name(v), start: board.name(a.start) });
                }
                Some(&u) if u != v && !board.adjacent(u, v) => {
                    return Err(Violation::Move { agent, time, from: board.name(u), to: board.name(v) });
                }
                _ => {}
            }
        }
        let mut first = None;
        let _ = collisions(board, &cur, &prev, &prev_at, time, model, &mut |c| {
            first = Some(c.violation);
            ControlFlow::Break(())
        });
        if let Some(violation) = first {
            return Err(violation);
        }
        prev_at = at_of(&cur);
        prev = cur;
    }
    Ok(())
}

/// A collision between two agents: where, when, and the violation it is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Conflict {
    /// The time step (for a swap or a follow, the time the agents arrive).
    pub time: usize,
    /// The vertices it happens at: one for a vertex conflict or a follow, the two swapped
    /// ones for a swap conflict.
    pub vertices: Vec<Vertex>,
    /// The violation, as [`check`] would name it if it came first.
    pub violation: Violation,
}

/// Returns every collision in a plan file, in time order (within a time step: vertex
/// conflicts, then swap conflicts, then, under [`Model::Pebble`], following), not only
/// the first: a picture of a rejected plan marks them all.
///
/// # Guarantees
/// Times run up to the makespan, or up to the file's first position off the graph (after
/// it the paths are cut). An agent with an empty path is left out. Three agents on one
/// vertex are two conflicts, each with the first of them. The first conflict is the one
/// [`check_file`] reports when no other violation comes before it.
#[must_use]
pub fn conflicts(instance: &Instance, file: &PlanFile, model: Model) -> Vec<Conflict> {
    let board = Board::new(instance);
    let plan = &file.plan;
    let steps = plan.paths.iter().map(Vec::len).max().unwrap_or(0);
    let steps = file.off_graph.as_ref().map_or(steps, |off| steps.min(off.time));
    let mut found = Vec::new();
    let mut prev: Vec<Vertex> = Vec::new();
    let mut prev_at: HashMap<Vertex, usize> = HashMap::new();
    for time in 0..steps {
        let cur: Vec<Vertex> =
            plan.paths.iter().map(|p| p.get(time).or(p.last()).copied().unwrap_or(NOWHERE)).collect();
        let _ = collisions(&board, &cur, &prev, &prev_at, time, model, &mut |c| {
            found.push(c);
            ControlFlow::Continue(())
        });
        prev_at = at_of(&cur);
        prev = cur;
    }
    found
}

/// The place of an agent without a position (an empty path): never a vertex.
const NOWHERE: Vertex = Vertex::MAX;

/// Returns which agent is at each vertex (the first one, if several are).
fn at_of(cur: &[Vertex]) -> HashMap<Vertex, usize> {
    let mut at = HashMap::with_capacity(cur.len());
    for (agent, &v) in cur.iter().enumerate().filter(|(_, &v)| v != NOWHERE) {
        at.entry(v).or_insert(agent);
    }
    at
}

/// Calls `found` with each collision at `time` between the positions `cur` and those of
/// the step before, `prev` (empty at t=0), whose occupants are `prev_at`: vertex
/// conflicts, then swaps, then (pebble) following, each in agent order; stops when
/// `found` breaks.
fn collisions(
    board: &Board,
    cur: &[Vertex],
    prev: &[Vertex],
    prev_at: &HashMap<Vertex, usize>,
    time: usize,
    model: Model,
    found: &mut dyn FnMut(Conflict) -> ControlFlow<()>,
) -> ControlFlow<()> {
    let mut at: HashMap<Vertex, usize> = HashMap::with_capacity(cur.len());
    for (agent, &v) in cur.iter().enumerate().filter(|(_, &v)| v != NOWHERE) {
        match at.get(&v) {
            Some(&first) => found(Conflict {
                time,
                vertices: vec![v],
                violation: Violation::VertexConflict { first, second: agent, at: board.name(v), time },
            })?,
            None => {
                at.insert(v, agent);
            }
        }
    }
    let moves =
        cur.iter().zip(prev).enumerate().filter(|(_, (v, u))| v != u && **v != NOWHERE && **u != NOWHERE);
    for (agent, (&v, &u)) in moves.clone() {
        match prev_at.get(&v) {
            // Each swap once, from the lower-numbered agent's side.
            Some(&other) if agent < other && cur.get(other) == Some(&u) => {
                found(Conflict {
                    time,
                    vertices: vec![u, v],
                    violation: Violation::SwapConflict {
                        first: agent,
                        second: other,
                        a: board.name(u),
                        b: board.name(v),
                        time,
                    },
                })?;
            }
            _ => {}
        }
    }
    if model == Model::Pebble {
        for (agent, (&v, _)) in moves {
            if let Some(&leader) = prev_at.get(&v) {
                found(Conflict {
                    time,
                    vertices: vec![v],
                    violation: Violation::Following { follower: agent, leader, at: board.name(v), time },
                })?;
            }
        }
    }
    ControlFlow::Continue(())
}

/// Checks step 4 of the module documentation.
fn check_claims(plan: &Plan) -> Result<(), Violation> {
    let soc = plan.sum_of_costs();
    let makespan = plan.makespan();
    let c = &plan.claims;
    if let Some(claimed) = c.sum_of_costs.filter(|&s| s != soc) {
        return Err(Violation::SumOfCosts { claimed, actual: soc });
    }
    if let Some(claimed) = c.makespan.filter(|&m| m != makespan) {
        return Err(Violation::Makespan { claimed, actual: makespan });
    }
    let Some(lower_bound) = c.lower_bound else { return Ok(()) };
    let (what, cost) = match c.algorithm {
        Some(Algorithm::Makespan) => ("makespan", makespan),
        _ => ("sum of costs", soc),
    };
    if lower_bound > cost {
        return Err(Violation::LowerBound { lower_bound, what, cost });
    }
    // A run stopped at a limit claims only its lower bound.
    if c.status != Status::Solved {
        return Ok(());
    }
    match (c.algorithm, c.eps) {
        (Some(Algorithm::Optimal), _) if soc != lower_bound => {
            Err(Violation::NotOptimal { lower_bound, sum_of_costs: soc })
        }
        (Some(Algorithm::Bounded), Some(eps)) if !eps.allows(soc, lower_bound) => {
            Err(Violation::Bound { eps, lower_bound, max: eps.max_cost(lower_bound), sum_of_costs: soc })
        }
        _ => Ok(()),
    }
}

/// The instance's graph as the validator sees it: rebuilt from the raw shape.
enum Board {
    /// `cells[v]` is the (x, y) of vertex v.
    Grid { cells: Vec<(u32, u32)> },
    /// Edges normalised to `u < v`.
    Explicit { vertices: usize, edges: HashSet<(Vertex, Vertex)> },
}

impl Board {
    fn new(instance: &Instance) -> Board {
        match instance.graph.shape() {
            Shape::Grid { width, passable, .. } => {
                let w = (*width).max(1) as usize;
                let cells = passable
                    .iter()
                    .enumerate()
                    .filter(|(_, &free)| free)
                    .map(|(i, _)| ((i % w) as u32, (i / w) as u32))
                    .collect();
                Board::Grid { cells }
            }
            Shape::Explicit { edges } => Board::Explicit {
                vertices: instance.graph.num_vertices(),
                edges: edges.iter().map(|&(u, v)| (u.min(v), u.max(v))).collect(),
            },
        }
    }

    fn on_graph(&self, v: Vertex) -> Result<(), OffGraphWhy> {
        let vertices = match self {
            Board::Grid { cells, .. } => cells.len(),
            Board::Explicit { vertices, .. } => *vertices,
        };
        if (v as usize) < vertices {
            Ok(())
        } else {
            Err(OffGraphWhy::NoSuchVertex { vertices })
        }
    }

    fn adjacent(&self, u: Vertex, v: Vertex) -> bool {
        match self {
            Board::Grid { cells, .. } => match (cells.get(u as usize), cells.get(v as usize)) {
                (Some(&(ux, uy)), Some(&(vx, vy))) => ux.abs_diff(vx) + uy.abs_diff(vy) == 1,
                _ => false,
            },
            Board::Explicit { edges, .. } => edges.contains(&(u.min(v), u.max(v))),
        }
    }

    /// Returns `(x,y)` on grids, the id otherwise (and for ids beyond the grid's cells).
    fn name(&self, v: Vertex) -> String {
        match self {
            Board::Grid { cells } => match cells.get(v as usize) {
                Some((x, y)) => format!("({x},{y})"),
                None => v.to_string(),
            },
            Board::Explicit { .. } => v.to_string(),
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use crate::instance::{json, movingai};
    use crate::plan::Claims;

    /// . . . .
    /// . @ . .
    /// . . . .
    const MAP: &str = "type octile\nheight 3\nwidth 4\nmap\n....\n.@..\n....\n";

    type Cell = (u32, u32);

    fn grid(agents: &[(Cell, Cell)]) -> Instance {
        let mut scen = String::from("version 1\n");
        for ((sx, sy), (gx, gy)) in agents {
            scen.push_str(&format!("0\tm.map\t4\t3\t{sx}\t{sy}\t{gx}\t{gy}\t0\n"));
        }
        movingai::from_text(MAP, "m.map", &scen, "s.scen", None).unwrap()
    }

    fn plan(inst: &Instance, cells: &[&[Cell]]) -> Plan {
        let v = |&(x, y): &Cell| inst.graph.vertex_at(x, y).unwrap();
        Plan::new(cells.iter().map(|p| p.iter().map(v).collect()).collect())
    }

    fn verdict(inst: &Instance, p: &Plan, model: Model) -> String {
        match check(inst, p, model) {
            Ok(r) => format!("valid: {r}"),
            Err(v) => format!("invalid: {v}"),
        }
    }

    #[test]
    fn a_plan_with_waits_and_goal_stays_is_valid() {
        let inst = grid(&[((0, 0), (3, 0)), ((0, 2), (0, 1))]);
        let p = plan(&inst, &[&[(0, 0), (1, 0), (2, 0), (3, 0)], &[(0, 2), (0, 2), (0, 1), (0, 1)]]);
        assert_eq!(verdict(&inst, &p, Model::Pebble), "valid: 2 agents, sum of costs 5, makespan 3");
    }

    #[test]
    fn following_is_valid_in_standard_and_invalid_in_pebble() {
        // Agent 1 follows agent 0 along the top row.
        let inst = grid(&[((1, 0), (3, 0)), ((0, 0), (2, 0))]);
        let p = plan(&inst, &[&[(1, 0), (2, 0), (3, 0)], &[(0, 0), (1, 0), (2, 0)]]);
        assert_eq!(verdict(&inst, &p, Model::Standard), "valid: 2 agents, sum of costs 4, makespan 2");
        assert_eq!(
            verdict(&inst, &p, Model::Pebble),
            "invalid: following: agent 1 enters (1,0) at t=1, which agent 0 occupied at t=0"
        );
    }

    #[test]
    fn rotations_are_standard_only() {
        // Four agents rotate around the 2x2 block at the right end.
        let inst = grid(&[((2, 0), (3, 0)), ((3, 0), (3, 1)), ((3, 1), (2, 1)), ((2, 1), (2, 0))]);
        let p = plan(&inst, &[&[(2, 0), (3, 0)], &[(3, 0), (3, 1)], &[(3, 1), (2, 1)], &[(2, 1), (2, 0)]]);
        assert_eq!(verdict(&inst, &p, Model::Standard), "valid: 4 agents, sum of costs 4, makespan 1");
        assert!(
            verdict(&inst, &p, Model::Pebble).starts_with("invalid: following: agent 0 enters (3,0) at t=1")
        );
    }

    #[test]
    fn each_violation_is_named() {
        let two = grid(&[((0, 0), (2, 0)), ((2, 0), (0, 0))]);
        let cases: [(Plan, &str); 8] = [
            (
                plan(&two, &[&[(0, 0), (1, 0), (2, 0)]]),
                "agent count: the plan has 1 path(s), but the instance has 2 agent(s)",
            ),
            (Plan::new(vec![vec![], vec![2]]), "empty path: agent 0 has no position at t=0"),
            (
                plan(&two, &[&[(1, 0), (2, 0)], &[(2, 0), (1, 0), (0, 0)]]),
                "wrong start: agent 0 is at (1,0) at t=0, but its start is (0,0)",
            ),
            (
                plan(&two, &[&[(0, 0), (2, 0)], &[(2, 0), (2, 1), (1, 2)]]),
                "non-adjacent move: agent 0 moves from (0,0) at t=0 to (2,0) at t=1",
            ),
            (
                plan(&two, &[&[(0, 0), (1, 0), (2, 0)], &[(2, 0), (1, 0), (0, 0)]]),
                "vertex conflict: agents 0 and 1 both at (1,0) at t=1",
            ),
            (
                plan(&two, &[&[(0, 0), (1, 0), (2, 0)], &[(2, 0), (2, 0), (1, 0), (0, 0)]]),
                "swap conflict: agents 0 and 1 swap (1,0) and (2,0) between t=1 and t=2",
            ),
            (
                plan(&two, &[&[(0, 0), (1, 0), (2, 0)], &[(2, 0), (2, 1), (2, 2)]]),
                "wrong goal: agent 1 ends at (2,2) at t=2, but its goal is (0,0)",
            ),
            (
                Plan::new(vec![vec![0, 99], vec![2]]),
                "no such vertex: agent 0 is at vertex 99 at t=1, but the graph has vertices 0..11",
            ),
        ];
        for (p, want) in cases {
            assert_eq!(check(&two, &p, Model::Standard).unwrap_err().to_string(), want);
        }
    }

    #[test]
    fn the_earliest_violation_wins() {
        // Both agents miss their goals (checked at the end) and meet at (3,1) at t=4: the
        // conflict comes first; a jump by agent 1 at t=1 comes before both.
        let inst = grid(&[((0, 0), (3, 0)), ((0, 2), (3, 2))]);
        let p = plan(
            &inst,
            &[&[(0, 0), (1, 0), (2, 0), (3, 0), (3, 1)], &[(0, 2), (1, 2), (2, 2), (3, 2), (3, 1)]],
        );
        assert_eq!(
            check(&inst, &p, Model::Standard).unwrap_err().to_string(),
            "vertex conflict: agents 0 and 1 both at (3,1) at t=4"
        );
        let p = plan(&inst, &[&[(0, 0), (1, 0), (2, 0), (3, 0), (3, 1)], &[(0, 2), (2, 2), (3, 2), (3, 1)]]);
        assert_eq!(
            check(&inst, &p, Model::Standard).unwrap_err().to_string(),
            "non-adjacent move: agent 1 moves from (0,2) at t=0 to (2,2) at t=1"
        );
    }

    #[test]
    fn off_graph_positions_wait_for_earlier_violations() {
        let inst = grid(&[((0, 0), (2, 0)), ((2, 0), (0, 0))]);
        let cases = [
            (
                r#"{"agents":[{"path":[[0,0],[1,0],[1,1]]},{"path":[[2,0],[2,1],[1,1]]}]}"#,
                "blocked cell: agent 0 is at (1,1) at t=2, a blocked cell",
            ),
            (
                r#"{"agents":[{"path":[[0,0],[1,0],[1,1]]},{"path":[[2,0],[1,0]]}]}"#,
                "vertex conflict: agents 0 and 1 both at (1,0) at t=1",
            ),
        ];
        for (text, want) in cases {
            let file =
                crate::plan::read(text, "p.json", &inst, crate::plan::Format::Json).unwrap().only().unwrap();
            assert_eq!(check_file(&inst, &file, Model::Standard).unwrap_err().to_string(), want, "{text}");
        }
    }

    #[test]
    fn conflicts_lists_every_collision_in_time_order() {
        // Agents 0 and 1 meet at (1,0) at t=1 and go back; agents 2 and 3 swap on the
        // bottom row between t=1 and t=2.
        let inst = grid(&[((0, 0), (0, 0)), ((2, 0), (3, 0)), ((0, 2), (1, 2)), ((1, 2), (0, 2))]);
        let p = plan(
            &inst,
            &[
                &[(0, 0), (1, 0), (0, 0)],
                &[(2, 0), (1, 0), (2, 0), (3, 0)],
                &[(0, 2), (0, 2), (1, 2)],
                &[(1, 2), (1, 2), (0, 2)],
            ],
        );
        let file = PlanFile { plan: p, off_graph: None, line: None };
        let found: Vec<(usize, Vec<Vertex>, String)> = conflicts(&inst, &file, Model::Standard)
            .into_iter()
            .map(|c| (c.time, c.vertices, c.violation.to_string()))
            .collect();
        let v = |x, y| inst.graph.vertex_at(x, y).unwrap();
        assert_eq!(
            found,
            [
                (1, vec![v(1, 0)], "vertex conflict: agents 0 and 1 both at (1,0) at t=1".to_owned()),
                (
                    2,
                    vec![v(0, 2), v(1, 2)],
                    "swap conflict: agents 2 and 3 swap (0,2) and (1,2) between t=1 and t=2".to_owned()
                ),
            ]
        );
        // The first is check's verdict.
        assert_eq!(check_file(&inst, &file, Model::Standard).unwrap_err().to_string(), found[0].2);
        // Three on one vertex: two conflicts, each with the first; and agent 3 follows agent
        // 0 into (2,0), which only pebble forbids.
        let inst = grid(&[((2, 0), (2, 1)), ((3, 1), (3, 2)), ((2, 2), (1, 2)), ((3, 0), (2, 0))]);
        let p = plan(&inst, &[&[(2, 0), (2, 1)], &[(3, 1), (2, 1)], &[(2, 2), (2, 1)], &[(3, 0), (2, 0)]]);
        let file = PlanFile { plan: p, off_graph: None, line: None };
        let said = |model| -> Vec<String> {
            conflicts(&inst, &file, model).iter().map(|c| c.violation.to_string()).collect()
        };
        let both = [
            "vertex conflict: agents 0 and 1 both at (2,1) at t=1",
            "vertex conflict: agents 0 and 2 both at (2,1) at t=1",
        ];
        assert_eq!(said(Model::Standard), both);
        assert_eq!(said(Model::Pebble)[..2], both);
        assert_eq!(
            said(Model::Pebble)[2],
            "following: agent 3 enters (2,0) at t=1, which agent 0 occupied at t=0"
        );
    }

    #[test]
    fn claims_are_checked_after_the_paths() {
        let inst = grid(&[((0, 0), (3, 0)), ((0, 2), (3, 2))]);
        let mut p =
            plan(&inst, &[&[(0, 0), (1, 0), (2, 0), (3, 0)], &[(0, 2), (0, 2), (1, 2), (2, 2), (3, 2)]]);
        let claims = |soc, makespan, lb, algorithm, eps: Option<&str>| Claims {
            sum_of_costs: soc,
            makespan,
            lower_bound: lb,
            algorithm,
            eps: eps.map(|e| e.parse().unwrap()),
            ..Claims::default()
        };
        let cases = [
            (claims(Some(7), Some(4), Some(6), Some(Algorithm::Bounded), Some("0.2")), "valid: 2 agents, sum of costs 7, makespan 4"),
            (claims(None, None, Some(7), Some(Algorithm::Optimal), None), "valid: 2 agents, sum of costs 7, makespan 4"),
            (claims(None, None, Some(4), Some(Algorithm::Makespan), None), "valid: 2 agents, sum of costs 7, makespan 4"),
            (claims(Some(6), None, None, None, None), "invalid: wrong sum of costs: the plan claims 6, but its paths cost 7"),
            (claims(None, Some(3), None, None, None), "invalid: wrong makespan: the plan claims 3, but its last agent arrives at t=4"),
            (claims(None, None, Some(8), Some(Algorithm::Unbounded), None), "invalid: lower bound above cost: the plan claims lower_bound 8, but its sum of costs is 7"),
            (claims(None, None, Some(5), Some(Algorithm::Makespan), None), "invalid: lower bound above cost: the plan claims lower_bound 5, but its makespan is 4"),
            (claims(None, None, Some(6), Some(Algorithm::Optimal), None), "invalid: not optimal: algorithm optimal claims sum of costs = lower_bound 6, but the sum of costs is 7"),
            (claims(None, None, Some(6), Some(Algorithm::Bounded), Some("0.1")), "invalid: bound violated: algorithm bounded with eps 0.1 and lower_bound 6 allows a sum of costs of at most 6, but it is 7"),
        ];
        for (c, want) in cases {
            p.claims = c;
            assert_eq!(verdict(&inst, &p, Model::Standard), want);
        }
        // A limit result claims only its lower bound, and one without a plan is no plan.
        let limit = Status::Limit { reason: "time".into() };
        p.claims =
            Claims { status: limit.clone(), ..claims(None, None, Some(6), Some(Algorithm::Optimal), None) };
        assert_eq!(verdict(&inst, &p, Model::Standard), "valid: 2 agents, sum of costs 7, makespan 4");
        p.claims.lower_bound = Some(8);
        assert!(verdict(&inst, &p, Model::Standard).starts_with("invalid: lower bound above cost"));
        p.paths.clear();
        assert_eq!(
            verdict(&inst, &p, Model::Standard),
            "invalid: no plan: the run stopped at a limit (time) before it found one"
        );
    }

    #[test]
    fn json_graphs_move_along_listed_edges() {
        let inst = json::test_instance(
            r#"{"vertices":4,"edges":[[0,1],[1,2],[2,3]],"agents":[{"start":0,"goal":3}]}"#,
        );
        assert_eq!(
            verdict(&inst, &Plan::new(vec![vec![0, 1, 2, 3]]), Model::Standard),
            "valid: 1 agent, sum of costs 3, makespan 3"
        );
        assert_eq!(
            verdict(&inst, &Plan::new(vec![vec![0, 1, 3]]), Model::Standard),
            "invalid: non-adjacent move: agent 0 moves from 1 at t=1 to 3 at t=2"
        );
        assert_eq!(
            verdict(&inst, &Plan::new(vec![vec![0, 7]]), Model::Standard),
            "invalid: no such vertex: agent 0 is at vertex 7 at t=1, but the graph has vertices 0..4"
        );
    }
}
