//! The plan validator: a verdict on a plan and, if it is invalid, its first violation.
//!
//! It shares no code with the encoder: it never imports `distances`, `mdd` or
//! `encode`, and it does not use [`Graph::neighbors`](crate::graph::Graph::neighbors).
//! Moves are checked against the instance's raw [`Shape`](crate::graph::Shape): on a
//! grid, vertex v is the v-th passable cell of the bitmap in row-major order (recomputed
//! by `board`) and a move must change one coordinate by one; on a JSON graph it must
//! follow a listed edge.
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
//!    [`Algorithm::Makespan`](crate::plan::Algorithm::Makespan)), `optimal` has sum of costs equal to the lower bound,
//!    and `bounded` has sum of costs at most `(1 + eps) * lower_bound`, computed
//!    exactly ([`Eps::allows`]). A limit result (`status` `limit`) claims only its
//!    lower bound, and one that holds no plan is [`Violation::NoPlan`].
//!
//! Agents are numbered from 0 in scen order, cells are `(x,y)` with x the column.
//!
//! Here: the verdict ([`check`], [`check_file`]: a [`Report`] or the first
//! [`Violation`]), and check 3. The others are the submodules': `steps` (1 and 2 up to
//! the collisions), [`collisions`] (vertex, swap and following conflicts; also all of
//! them at once, for the renderer), `claims` (4), and `board`, the graph as the
//! validator rebuilds it.

mod board;
mod claims;
pub mod collisions;
mod steps;
#[cfg(test)]
mod tests;

use crate::instance::Instance;
use crate::model::Model;
use crate::plan::file::{OffGraph, PlanFile};
use crate::plan::{path_cost, Eps, Plan, Status};
use board::Board;
use claims::check_claims;
use std::fmt;
use steps::check_steps;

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
