//! Steps 1 and 2 of the validator: one path per agent and none empty, then time step by
//! time step each agent on a vertex, at its start at t=0, moving along an edge or
//! waiting, and the step's first collision ([`super::collisions`]).

use super::board::Board;
use super::collisions::{at_of, collisions};
use super::Violation;
use crate::graph::Vertex;
use crate::instance::Instance;
use crate::model::Model;
use crate::plan::file::OffGraph;
use crate::plan::Plan;
use std::collections::HashMap;
use std::ops::ControlFlow;

/// Checks steps 1 and 2 of the validator's order ([`super`]), for times before `horizon`
/// (all times if `None`; with a horizon, paths may be empty).
pub(super) fn check_steps(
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
