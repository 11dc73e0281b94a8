//! Avoidance queries: a group replanned around the other groups' plans (independence
//! detection) or a neighbourhood re-solved around everyone else's (the planner's SAT
//! repair). The others' positions are selected from the run's reservations near the
//! group's agents ([`Avoid::select`]); the clauses that keep the group off them hold
//! under one selector, assumed for the query and retired after it.

use super::{key, Formula};
use crate::graph::Vertex;
use crate::model::Model;
use crate::search::reserve::Reservations;
use rustc_hash::FxHashMap as FastMap;

/// Which groups a replan avoids.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Others {
    /// Every group but this one.
    AllBut(usize),
    /// This group only.
    Only(usize),
}

impl Others {
    fn includes(self, owner: usize) -> bool {
        match self {
            Others::AllBut(g) => owner != g,
            Others::Only(g) => owner == g,
        }
    }
}

/// Other groups' plans that a query must avoid (independence detection).
pub(crate) struct Avoid {
    /// The query's selector: the clauses hold only when it is assumed.
    pub(super) selector: i32,
    /// Per vertex, the times the other agents are there (before they park).
    pub(super) times: FastMap<Vertex, Vec<u32>>,
    /// (t, v) the other agents enter (were elsewhere at t - 1).
    pub(super) entered: rustc_hash::FxHashSet<u64>,
    /// Each other agent's goal and the time it arrives for good.
    pub(super) parked: FastMap<Vertex, u32>,
    /// The other agents' moves: (t, from, to), between t and t + 1.
    pub(super) moves: rustc_hash::FxHashSet<(u32, Vertex, Vertex)>,
}

impl Avoid {
    /// Returns the positions of the `others` owners at the vertices `near` (and their
    /// moves into them) in `reserved`, as the table a query of `selector` reads.
    pub fn select(
        reserved: &Reservations,
        others: Others,
        near: &rustc_hash::FxHashSet<Vertex>,
        selector: i32,
    ) -> Avoid {
        let mut avoid = Avoid::new(selector);
        for &v in near {
            for (t, _, from) in reserved.visits(v).filter(|&(_, owner, _)| others.includes(owner)) {
                avoid.occupy(t, v, from);
            }
            if let Some((t, _)) = reserved.parked(v).filter(|&(_, owner)| others.includes(owner)) {
                avoid.park(v, t);
            }
        }
        avoid
    }

    /// Returns an empty table for the query of `selector`.
    pub fn new(selector: i32) -> Avoid {
        Avoid {
            selector,
            times: FastMap::default(),
            entered: Default::default(),
            parked: FastMap::default(),
            moves: Default::default(),
        }
    }

    /// Records another agent at `v` at `t`, moved in from `from`.
    pub fn occupy(&mut self, t: u32, v: Vertex, from: Option<Vertex>) {
        self.times.entry(v).or_default().push(t);
        if let Some(u) = from {
            self.entered.insert(key(t, v));
            self.moves.insert((t - 1, u, v));
        }
    }

    /// Records another agent parked at `v` from `t` on.
    pub fn park(&mut self, v: Vertex, t: u32) {
        self.parked.insert(v, t);
    }

    /// Returns whether another agent is at `v` at `t` (on its way, or parked).
    pub fn holds(&self, t: u32, v: Vertex) -> bool {
        self.times.get(&v).is_some_and(|ts| ts.contains(&t))
            || self.parked.get(&v).is_some_and(|&from| t >= from)
    }

    /// Returns whether another agent moves into `v` at `t`.
    pub fn entered(&self, t: u32, v: Vertex) -> bool {
        self.entered.contains(&key(t, v))
    }

    /// Returns whether another agent moves from `from` to `to` between `t` and `t + 1`.
    pub fn moved(&self, t: u32, from: Vertex, to: Vertex) -> bool {
        self.moves.contains(&(t, from, to))
    }

    /// Returns the times another agent is at `v` on its way (not parked).
    pub fn times_at(&self, v: Vertex) -> &[u32] {
        self.times.get(&v).map_or(&[], Vec::as_slice)
    }
}

impl Formula<'_> {
    /// Starts a query that must avoid the others' plans in `avoid` (each agent staying
    /// at its goal after its path); its clauses hold under the table's selector, which
    /// [`Formula::assumptions`] assumes until [`Formula::end_avoid`].
    pub fn begin_avoid(&mut self, avoid: Avoid) {
        let selector = avoid.selector;
        // Existing nodes and moves; later ones are checked as they become real.
        let mut forbidden = Vec::new();
        let pebble = self.style.model == Model::Pebble;
        for ag in &self.agents {
            for (&k, n) in ag.nodes.iter().filter(|(_, n)| n.real) {
                let (t, v) = ((k >> 32) as u32, (k & 0xffff_ffff) as Vertex);
                if avoid.holds(t, v)
                    || (pebble && t > 0 && avoid.holds(t - 1, v))
                    || (pebble && avoid.entered.contains(&key(t + 1, v)))
                {
                    forbidden.push(n.var);
                }
            }
        }
        for x in forbidden {
            self.cnf.add(&[-selector, -x]);
        }
        let mut swaps = Vec::new();
        for (&k, edge) in &self.edges {
            let t = (k >> 64) as u32;
            let (lo, hi) = (((k >> 32) & 0xffff_ffff) as Vertex, (k & 0xffff_ffff) as Vertex);
            for &(_, x, y) in &edge.up {
                if avoid.moves.contains(&(t, hi, lo)) {
                    swaps.push((x, y));
                }
            }
            for &(_, x, y) in &edge.down {
                if avoid.moves.contains(&(t, lo, hi)) {
                    swaps.push((x, y));
                }
            }
        }
        for (x, y) in swaps {
            self.cnf.add(&[-selector, -x, -y]);
        }
        // An agent of ours parked on its goal blocks whoever passes later.
        let mut parked = Vec::new();
        for (a, ag) in self.agents.iter().enumerate() {
            for &t in avoid.times.get(&ag.goal).into_iter().flatten().filter(|&&t| t >= ag.xi0) {
                parked.push((a, t));
            }
        }
        for (a, t) in parked {
            let c = self.cost(a, t);
            self.cnf.add(&[-selector, c]);
        }
        self.avoid = Some(avoid);
    }

    /// Ends the avoidance query: its clauses are retired for good.
    pub fn end_avoid(&mut self) {
        if let Some(avoid) = self.avoid.take() {
            self.cnf.add(&[-avoid.selector]);
        }
    }
}
