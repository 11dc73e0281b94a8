//! The conflict clauses of a group's formula, written per location (a vertex at a time,
//! an edge in a step) as the nodes there become real: vertex conflicts as an
//! at-most-one group (pairwise while small, a ladder above), the goal owner's claim on
//! its goal, swaps (standard model), following (pebble model). With lazy conflicts a
//! location writes nothing until a decoded plan collided there ([`Formula::activate`]).

use super::{edge_key, key, Formula};
use crate::amo::{Amo, PAIRWISE_MAX};
use crate::cnf::Cnf;
use crate::graph::Vertex;
use crate::model::Model;

/// A move of an agent along an edge in one step: (local agent, from node, to node).
type Move = (u32, i32, i32);

/// What is known at a vertex and time: who can be there, and which clauses are written.
#[derive(Default)]
pub(super) struct Place {
    /// Real nodes here: (local agent, variable).
    pub(super) members: Vec<(u32, i32)>,
    /// Whether vertex conflicts (and the goal owner's claim) are written here.
    active: bool,
    /// Members already in the at-most-one group.
    in_amo: usize,
    /// The ladder's "one of the earlier members is here", once the group outgrew pairs.
    ladder: Option<i32>,
    /// Members already given the goal owner's clause.
    in_goal: usize,
    /// Pebble model: whether following out of here (t -> t + 1) is forbidden.
    follow: bool,
    /// "Someone is here", for following.
    occupied: Option<i32>,
    /// Members already implying `occupied`.
    in_occupied: usize,
    /// Members of the next time's place already forbidden to enter.
    entered: usize,
}

/// The moves along an edge in one step.
#[derive(Default)]
pub(super) struct Edge {
    /// Moves from the low end to the high end, and back.
    pub(super) up: Vec<Move>,
    pub(super) down: Vec<Move>,
    active: bool,
    /// Moves already paired (pairwise) or tied to `someone`.
    done_up: usize,
    done_down: usize,
    /// "Someone moves up", once pairs would cost more clauses.
    someone: Option<i32>,
}

/// A collision in a decoded plan, as the location whose clauses rule it out.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(crate) enum Location {
    /// Two agents at v at t (or one at a goal another is parked on).
    Vertex(u32, Vertex),
    /// Two agents swap along {u, v} between t and t + 1.
    Swap(u32, Vertex, Vertex),
    /// Pebble model: an agent enters v at t + 1, occupied at t.
    Follow(u32, Vertex),
}

impl Formula<'_> {
    /// Returns the place (t, v), created with every clause due in eager mode.
    pub(super) fn place(&mut self, t: u32, v: Vertex) -> &mut Place {
        let eager = !self.style.lazy;
        let pebble = self.style.model == Model::Pebble;
        self.places.entry(key(t, v)).or_insert_with(|| Place {
            active: eager,
            follow: eager && pebble,
            ..Place::default()
        })
    }

    pub(super) fn add_move(&mut self, a: usize, t: u32, from: Vertex, to: Vertex, x: i32, y: i32) {
        let active = !self.style.lazy;
        let edge =
            self.edges.entry(edge_key(t, from, to)).or_insert_with(|| Edge { active, ..Edge::default() });
        if from < to {
            edge.up.push((a as u32, x, y));
        } else {
            edge.down.push((a as u32, x, y));
        }
        if self.style.model == Model::Standard {
            self.sync_edge(edge_key(t, from, to));
        }
        if let Some(avoid) = &self.avoid {
            if avoid.moves.contains(&(t, to, from)) {
                let sel = avoid.selector;
                self.cnf.add(&[-sel, -x, -y]);
            }
        }
    }

    /// Writes the vertex conflict clauses and the goal owner's claims of (t, v) that
    /// are due.
    pub(super) fn sync_place(&mut self, t: u32, v: Vertex) {
        let owner = self.owner.get(&v).copied();
        let Some(place) = self.places.get_mut(&key(t, v)) else { return };
        if !place.active {
            return;
        }
        let (amo, cnf) = (self.style.amo, &mut self.cnf);
        while place.in_amo < place.members.len() {
            let x = place.members[place.in_amo].1;
            let earlier = &place.members[..place.in_amo];
            let pairs = match amo {
                Amo::Pairwise => true,
                Amo::Ladder => false,
                Amo::BySize => place.in_amo < PAIRWISE_MAX,
            };
            if place.ladder.is_none() && pairs {
                for &(_, m) in earlier {
                    cnf.add(&[-x, -m]);
                }
            } else if !earlier.is_empty() {
                let before = match place.ladder {
                    Some(y) => y,
                    None => {
                        let y = cnf.fresh();
                        for &(_, m) in earlier {
                            cnf.add(&[-m, y]);
                        }
                        y
                    }
                };
                cnf.add(&[-x, -before]);
                let next = cnf.fresh();
                cnf.add(&[-x, next]);
                cnf.add(&[-before, next]);
                place.ladder = Some(next);
            }
            place.in_amo += 1;
        }
        if let Some(o) = owner {
            let o = o as usize;
            let xi0 = self.agents[o].xi0;
            let mut due = Vec::new();
            while place.in_goal < place.members.len() {
                let (b, x) = place.members[place.in_goal];
                if b as usize != o && t >= xi0 {
                    due.push(x);
                }
                place.in_goal += 1;
            }
            for x in due {
                let c = self.cost(o, t);
                self.cnf.add(&[-x, c]);
            }
        }
        if self.style.model == Model::Pebble {
            self.sync_follow(t, v);
        }
    }

    /// Pebble model: writes the following clauses of the step t -> t + 1 at v that
    /// are due.
    pub(super) fn sync_follow(&mut self, t: u32, v: Vertex) {
        let next: Vec<(u32, i32)> = match self.places.get(&key(t + 1, v)) {
            Some(p) => p.members.clone(),
            None => Vec::new(),
        };
        let Some(place) = self.places.get_mut(&key(t, v)) else { return };
        if !place.follow || place.members.is_empty() {
            return;
        }
        let o = match place.occupied {
            Some(o) => o,
            None => {
                let o = self.cnf.fresh();
                place.occupied = Some(o);
                o
            }
        };
        while place.in_occupied < place.members.len() {
            let (_, x) = place.members[place.in_occupied];
            self.cnf.add(&[-x, o]);
            place.in_occupied += 1;
        }
        let from = place.entered;
        place.entered = next.len();
        for &(b, y) in &next[from..] {
            match self.agents[b as usize].nodes.get(&key(t, v)).filter(|n| n.real) {
                Some(stay) => self.cnf.add(&[-y, -o, stay.var]),
                None => self.cnf.add(&[-y, -o]),
            }
        }
    }

    /// Standard model: writes the swap clauses of an edge that are due.
    fn sync_edge(&mut self, k: u128) {
        let Some(edge) = self.edges.get_mut(&k) else { return };
        if !edge.active || edge.up.is_empty() || edge.down.is_empty() {
            return;
        }
        let cnf = &mut self.cnf;
        let (up, down) = (edge.up.len(), edge.down.len());
        if edge.someone.is_none() && up * down > up + down + 2 {
            edge.someone = Some(cnf.fresh());
            (edge.done_up, edge.done_down) = (0, 0);
        }
        match edge.someone {
            Some(e) => {
                for &(_, x, y) in &edge.up[edge.done_up..] {
                    cnf.add(&[-x, -y, e]);
                }
                for &(_, x, y) in &edge.down[edge.done_down..] {
                    cnf.add(&[-x, -y, -e]);
                }
            }
            None => {
                let pair = |cnf: &mut Cnf, f: &Move, b: &Move| {
                    if f.0 != b.0 {
                        cnf.add(&[-f.1, -f.2, -b.1, -b.2]);
                    }
                };
                for f in &edge.up[edge.done_up..] {
                    for b in &edge.down {
                        pair(cnf, f, b);
                    }
                }
                for b in &edge.down[edge.done_down..] {
                    for f in &edge.up[..edge.done_up] {
                        pair(cnf, f, b);
                    }
                }
            }
        }
        (edge.done_up, edge.done_down) = (up, down);
    }

    /// Writes the clauses of `location` from now on (lazy conflicts).
    pub fn activate(&mut self, location: Location) {
        match location {
            Location::Vertex(t, v) => {
                self.place(t, v).active = true;
                self.sync_place(t, v);
            }
            Location::Swap(t, u, v) => {
                let k = edge_key(t, u, v);
                self.edges.entry(k).or_default().active = true;
                self.sync_edge(k);
            }
            Location::Follow(t, v) => {
                // The follower's own node at (v, t) may be true off its path and excuse
                // the entry ("staying"): the vertex conflict there rules that out.
                self.activate(Location::Vertex(t, v));
                self.place(t, v).follow = true;
                self.sync_follow(t, v);
            }
        }
    }
}
