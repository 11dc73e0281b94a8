//! The plan checker and the costs of a plan, written independently of the searches.

use super::tiny::Tiny;
use super::Model;

/// Checks that `plan` (per agent, its vertex at times `0..=T`, one common `T`) solves
/// `t` under `m`; the error says what is wrong first.
pub fn check_plan(t: &Tiny, m: Model, plan: &[Vec<usize>]) -> Result<(), String> {
    let k = t.agents();
    if plan.len() != k {
        return Err(format!("{} paths for {k} agents", plan.len()));
    }
    let len = plan.first().map_or(1, Vec::len);
    for (i, path) in plan.iter().enumerate() {
        if path.len() != len || len == 0 {
            return Err(format!("agent {i}: path of {} positions, expected {len}", path.len()));
        }
        if path[0] != t.starts[i] || path[len - 1] != t.goals[i] {
            return Err(format!("agent {i}: path {path:?} is not from {} to {}", t.starts[i], t.goals[i]));
        }
    }
    let at = |time: usize| -> Vec<usize> { plan.iter().map(|p| p[time]).collect() };
    for time in 1..len {
        check_step(t, m, &at(time - 1), &at(time)).map_err(|e| format!("time {time}: {e}"))?;
    }
    Ok(())
}

/// Checks one joint time step: agents at `before` (distinct vertices) are at `after`
/// one step later.
pub fn check_step(t: &Tiny, m: Model, before: &[usize], after: &[usize]) -> Result<(), String> {
    let k = before.len();
    let is_edge = |u: usize, v: usize| t.edges.iter().any(|&(a, b)| (a, b) == (u, v) || (a, b) == (v, u));
    for i in 0..k {
        let (u, v) = (before[i], after[i]);
        if v >= t.n || (u != v && !is_edge(u, v)) {
            return Err(format!("agent {i}: {u} -> {v} is not a move"));
        }
    }
    for i in 0..k {
        if let Some(j) = (i + 1..k).find(|&j| after[j] == after[i]) {
            return Err(format!("agents {i} and {j} both at {}", after[i]));
        }
    }
    for i in 0..k {
        let (u, v) = (before[i], after[i]);
        if u == v {
            continue;
        }
        if m == Model::Standard {
            if let Some(j) = (0..k).find(|&j| before[j] == v && after[j] == u) {
                return Err(format!("agents {i} and {j} swap over {u}-{v}"));
            }
        }
        if m == Model::Pebble && before.contains(&v) {
            return Err(format!("agent {i} enters {v}, occupied one step before"));
        }
    }
    Ok(())
}

/// Cost of one path ending at its goal: the time of its last arrival there.
pub fn path_cost(path: &[usize]) -> u64 {
    let goal = *path.last().expect("a non-empty path");
    let mut arrival = path.len() - 1;
    while arrival > 0 && path[arrival - 1] == goal {
        arrival -= 1;
    }
    arrival as u64
}

/// Sum of costs of a plan whose paths end at their goals.
pub fn plan_soc(plan: &[Vec<usize>]) -> u64 {
    plan.iter().map(|p| path_cost(p)).sum()
}

/// Makespan of a plan whose paths end at their goals.
pub fn plan_makespan(plan: &[Vec<usize>]) -> u64 {
    plan.iter().map(|p| path_cost(p)).max().unwrap_or(0)
}
