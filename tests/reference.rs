//! Reference MAPF solver: an exhaustive joint-state search for tiny instances that
//! shares no code with the library (std only), plus a random instance generator, an
//! independent plan checker and writers for the library's input formats. Other test
//! modules compare the SAT encodings against the optima computed here.
//!
//! Semantics (the ones the library must implement):
//! - The graph is undirected; every time step each agent waits or moves along an edge.
//! - [`Model::Standard`]: no two agents on one vertex at one time, no two agents
//!   swapping along an edge in one step. Following and rotations are allowed.
//! - [`Model::Pebble`]: no two agents on one vertex at one time, and an agent may only
//!   move into a vertex that was empty at the previous time step.
//! - An agent's cost is the time it arrives at its goal for the last time (0 if it
//!   starts there and never moves); sum of costs (SoC) sums them, makespan is their max.
//!
//! Searches:
//! - SoC: Dijkstra over joint states, each agent either *active* at a vertex or
//!   *finished* (parked at its goal forever). An active agent at its goal may finish
//!   (cost 0); a time step costs the number of active agents, so each agent is
//!   charged the time it finishes. Both minima agree: a plan gives a search path that
//!   finishes every agent at its cost, and a search path gives a plan in which every
//!   agent costs at most its finishing time (it stays at its goal from then on).
//!   `tests::soc_matches_brute_force_on_small_instances` checks this against plain
//!   enumeration of plans.
//! - Makespan: breadth-first search over joint positions until all agents are at
//!   their goals (from then on everybody waits, which is always legal).
//!
//! This file holds the model; `reference/tiny.rs` the instances, `reference/search.rs`
//! the searches, `reference/check.rs` the plan checker and costs, `reference/random.rs`
//! the generator, `reference/write.rs` the writers, `reference/tests.rs` the tests of
//! the reference itself.

#![allow(dead_code)]

mod check;
mod random;
mod search;
mod tiny;
mod write;

#[cfg(test)]
mod tests;

pub use check::{check_plan, check_step, path_cost, plan_makespan, plan_soc};
pub use random::{random_instances, MAX_JOINT_STATES};
pub use search::{optimal_makespan, optimal_soc, optimal_soc_plan};
pub use tiny::{distances, Tiny};
pub use write::{to_json, to_movingai};

/// The conflict model a plan must respect.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Model {
    /// Vertex and swap conflicts forbidden; following and rotations allowed.
    Standard,
    /// Vertex conflicts forbidden; an agent may only enter a vertex empty one step before.
    Pebble,
}

/// Both models, for tests that loop over them.
pub const MODELS: [Model; 2] = [Model::Standard, Model::Pebble];
