//! # endpoints: start and goal units
//!
//! at(a, s_a, 0) and at(a, g_a, mu) for every agent: 2 unit clauses per agent
//! (1 when mu = 0, where both are the same literal). An agent whose MDD was emptied
//! (other agents settled on every path it had) makes the formula unsatisfiable: one
//! fresh variable x and the units x and -x.

use super::Nodes;
use crate::cnf::Cnf;
use crate::instance::Instance;

pub(super) fn encode(nodes: &Nodes<'_>, instance: &Instance, cnf: &mut Cnf) {
    for (a, agent) in instance.agents.iter().enumerate() {
        if nodes.mdds[a].is_empty() {
            let x = cnf.fresh();
            cnf.add(&[x]);
            cnf.add(&[-x]);
            continue;
        }
        let start = nodes.lookup(a, 0, agent.start);
        let goal = nodes.lookup(a, nodes.mu, agent.goal);
        debug_assert!(start.is_some() && goal.is_some(), "a non-empty MDD holds its endpoints");
        if let Some(s) = start {
            cnf.add(&[s]);
        }
        if let Some(g) = goal.filter(|&g| Some(g) != start) {
            cnf.add(&[g]);
        }
    }
}
