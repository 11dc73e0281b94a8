//! Collisions between agents, one time step at a time: two on one vertex, two swapping
//! vertices, and under [`Model::Pebble`] one entering a vertex occupied the step before.
//! The validator's verdict is the first of them ([`super::check`]); [`conflicts`] lists
//! them all, for a picture of a rejected plan.

use super::board::Board;
use super::Violation;
use crate::graph::Vertex;
use crate::instance::Instance;
use crate::model::Model;
use crate::plan::file::PlanFile;
use std::collections::HashMap;
use std::ops::ControlFlow;

/// A collision between two agents: where, when, and the violation it is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Conflict {
    /// The time step (for a swap or a follow, the time the agents arrive).
    pub time: usize,
    /// The vertices it happens at: one for a vertex conflict or a follow, the two swapped
    /// ones for a swap conflict.
    pub vertices: Vec<Vertex>,
    /// The violation, as [`check`](super::check) would name it if it came first.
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
/// [`check_file`](super::check_file) reports when no other violation comes before it.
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
pub(super) fn at_of(cur: &[Vertex]) -> HashMap<Vertex, usize> {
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
pub(super) fn collisions(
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
