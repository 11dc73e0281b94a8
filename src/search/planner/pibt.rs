//! PIBT (Okumura, Machida, Défago and Tamura, "Priority inheritance with backtracking
//! for iterative multi-agent path finding", AIJ 2022) as the configuration search's
//! successor generator: given a configuration, an order and constraints on some agents'
//! next vertices, it completes the next configuration or fails.
//!
//! Agents move in priority order towards their goals, each trying first the next vertex
//! of its space-use path (module `space_use`), then the others by distance (random
//! ties); an agent that needs a vertex another agent holds lends it its priority
//! (inheritance). The swap technique of LaCAM2/3 detects two agents that must pass each
//! other in a corridor, reverses the first one's preference and pulls the other behind
//! it. Under [`Model::Pebble`] an agent may not enter a vertex that is occupied now, so
//! PIBT there never pushes (inheritance relies on following).

use super::NONE;
use crate::graph::{Graph, Vertex};
use crate::model::Model;
use crate::rng::Rng;
use rustc_hash::FxHashMap;

/// PIBT as a successor generator: given a configuration, an order and constraints on
/// some agents' next vertices, completes the next configuration or fails.
pub(super) struct Pibt<'a> {
    graph: &'a Graph,
    dist: Vec<&'a [u32]>,
    goals: Vec<Vertex>,
    pebble: bool,
    swap: bool,
    rng: Rng,
    /// Per vertex: the agent on it now, or NONE.
    now_occupant: Vec<u32>,
    /// Per vertex: the agent reserving it next, or NONE.
    next_occupant: Vec<u32>,
    /// Vertices written in `next_occupant`, to reset them.
    touched: Vec<Vertex>,
    now: Vec<Vertex>,
    next: Vec<Vertex>,
    /// Candidate stack shared by the recursion: (sort key, vertex).
    candidates: Vec<(u64, Vertex)>,
    /// Per agent, the next vertex its space-use path (module `space_use`) takes from a
    /// vertex: tried first.
    pub(super) prefer: Vec<FxHashMap<Vertex, Vertex>>,
}

impl<'a> Pibt<'a> {
    pub(super) fn new(
        graph: &'a Graph,
        dist: Vec<&'a [u32]>,
        goals: Vec<Vertex>,
        model: Model,
        seed: u64,
    ) -> Pibt<'a> {
        let v = graph.num_vertices();
        let n = goals.len();
        Pibt {
            graph,
            dist,
            goals,
            pebble: model == Model::Pebble,
            swap: model == Model::Standard,
            rng: Rng::new(seed),
            now_occupant: vec![NONE; v],
            next_occupant: vec![NONE; v],
            touched: Vec::new(),
            now: vec![NONE; n],
            next: vec![NONE; n],
            candidates: Vec::new(),
            prefer: vec![FxHashMap::default(); n],
        }
    }

    /// Completes the successor of `from` under `constraints` into `out`; false when
    /// the constraints conflict or PIBT cannot place every agent.
    pub(super) fn generate(
        &mut self,
        from: &[Vertex],
        order: &[u32],
        constraints: &[(u32, Vertex)],
        out: &mut [Vertex],
    ) -> bool {
        self.now.copy_from_slice(from);
        self.next.fill(NONE);
        for (a, &v) in from.iter().enumerate() {
            self.now_occupant[v as usize] = a as u32;
        }
        let ok = self.place(order, constraints) && self.transition_is_valid();
        if ok {
            out.copy_from_slice(&self.next);
        }
        for &v in from {
            self.now_occupant[v as usize] = NONE;
        }
        for &v in &self.touched {
            self.next_occupant[v as usize] = NONE;
        }
        self.touched.clear();
        ok
    }

    fn reserve(&mut self, v: Vertex, a: usize) {
        self.next_occupant[v as usize] = a as u32;
        self.next[a] = v;
        self.touched.push(v);
    }

    fn place(&mut self, order: &[u32], constraints: &[(u32, Vertex)]) -> bool {
        for &(a, v) in constraints {
            if self.next_occupant[v as usize] != NONE {
                return false;
            }
            self.reserve(v, a as usize);
        }
        // Constraints are applied all at once, then checked for swaps and (Pebble) entries
        // into occupied vertices, so their order does not matter.
        for &(a, v) in constraints {
            let a = a as usize;
            let j = self.now_occupant[v as usize];
            if j != NONE && j as usize != a && (self.pebble || self.next[j as usize] == self.now[a]) {
                return false;
            }
        }
        for &a in order {
            let a = a as usize;
            if self.next[a] != NONE {
                continue;
            }
            if self.pebble {
                // Staying is always possible there (nobody enters an occupied vertex).
                self.pibt_pebble(a, false);
            } else if !self.pibt(a) {
                return false;
            }
        }
        true
    }

    /// The generator's output checked against the model, independently of how it was
    /// built: one agent per vertex, no swap, and (Pebble) no entry into a vertex occupied now.
    fn transition_is_valid(&self) -> bool {
        for (a, (&from, &to)) in self.now.iter().zip(&self.next).enumerate() {
            if to == NONE || self.next_occupant[to as usize] != a as u32 {
                return false;
            }
            if from == to {
                continue;
            }
            if !self.graph.neighbors(from).contains(&to) {
                return false;
            }
            let j = self.now_occupant[to as usize];
            if j != NONE && (self.pebble || self.next[j as usize] == from) {
                return false;
            }
        }
        true
    }

    /// Plans agent `i`'s next vertex with priority inheritance; false when it had to stay
    /// (its vertex is then reserved for it, which a caller above may have wanted).
    fn pibt(&mut self, i: usize) -> bool {
        let from = self.now[i];
        let base = self.candidates.len();
        let end = self.push_candidates(i, from);
        let mut partner = NONE;
        if self.swap {
            partner = self.swap_partner(i, self.candidates[base].1);
            if partner != NONE {
                self.candidates[base..end].reverse();
            }
        }
        for k in base..end {
            let u = self.candidates[k].1;
            if self.next_occupant[u as usize] != NONE {
                continue;
            }
            let j = self.now_occupant[u as usize];
            let other = j != NONE && j as usize != i;
            if other && (self.pebble || self.next[j as usize] == from) {
                continue;
            }
            self.reserve(u, i);
            if other && self.next[j as usize] == NONE && !self.pibt(j as usize) {
                continue;
            }
            if k == base && partner != NONE {
                self.pull(partner as usize, from);
            }
            self.candidates.truncate(base);
            return true;
        }
        self.reserve(from, i);
        self.candidates.truncate(base);
        false
    }

    /// Sorts agent `i`'s candidates (its neighbours and its own vertex) by distance to its
    /// goal, ties at random, pushed on the candidate stack from `base`; returns the end.
    fn push_candidates(&mut self, i: usize, from: Vertex) -> usize {
        let table = self.dist[i];
        let base = self.candidates.len();
        let preferred = self.prefer[i].get(&from).copied();
        for &u in self.graph.neighbors(from).iter().chain(std::iter::once(&from)) {
            let key = if preferred == Some(u) {
                0
            } else {
                (u64::from(table[u as usize]) << 32) | (self.rng.next_u64() >> 32)
            };
            self.candidates.push((key, u));
        }
        let end = self.candidates.len();
        self.candidates[base..end].sort_unstable_by_key(|c| c.0);
        end
    }

    /// PIBT under Pebble, where nobody may enter a vertex occupied now: an agent whose
    /// preferred vertex is held asks the holder to move away (lending its priority, as
    /// inheritance does) and waits one step for it; `pushed` agents do not count staying
    /// as a choice. Returns whether `i` moved or set its blocker moving.
    fn pibt_pebble(&mut self, i: usize, pushed: bool) -> bool {
        let from = self.now[i];
        let base = self.candidates.len();
        let end = self.push_candidates(i, from);
        // Decided to stay until something better is found, so no request comes back to i.
        self.reserve(from, i);
        let mut result = false;
        for k in base..end {
            let u = self.candidates[k].1;
            if u == from {
                if pushed {
                    continue;
                }
                result = true;
                break;
            }
            if self.next_occupant[u as usize] != NONE {
                continue;
            }
            let j = self.now_occupant[u as usize];
            if j == NONE {
                self.reserve(u, i);
                result = true;
                break;
            }
            if self.next[j as usize] == NONE && self.pibt_pebble(j as usize, true) {
                result = true;
                break;
            }
        }
        self.candidates.truncate(base);
        result
    }

    /// Moves `partner` into `into` (the vertex its swap mate just left) if it is still free.
    fn pull(&mut self, partner: usize, into: Vertex) {
        if self.next[partner] == NONE && self.next_occupant[into as usize] == NONE {
            self.reserve(into, partner);
        }
    }

    /// Returns the agent `i` should swap with (LaCAM2's swap technique), or NONE. Two
    /// cases: the agent on `i`'s preferred vertex must pass `i` in a corridor; or an agent
    /// behind `i` must pass it once `i` has moved ahead (clearing the way).
    fn swap_partner(&self, i: usize, best: Vertex) -> u32 {
        let here = self.now[i];
        let j = self.now_occupant[best as usize];
        if j != NONE
            && j as usize != i
            && self.next[j as usize] == NONE
            && self.swap_required(i, j as usize, here, best)
            && self.swap_possible(best, here)
        {
            return j;
        }
        if best != here {
            for &u in self.graph.neighbors(here) {
                let k = self.now_occupant[u as usize];
                if k != NONE
                    && self.now[k as usize] != best
                    && self.swap_required(k as usize, i, here, best)
                    && self.swap_possible(best, here)
                {
                    return k;
                }
            }
        }
        NONE
    }

    /// Counts the ways forward from `at` when coming from `back`, ignoring dead ends held
    /// by agents already at their goals; returns the count and one of them.
    fn ways_forward(&self, at: Vertex, back: Vertex) -> (usize, Vertex) {
        let mut count = 0;
        let mut way = NONE;
        for &u in self.graph.neighbors(at) {
            if u == back {
                continue;
            }
            let a = self.now_occupant[u as usize];
            if self.graph.neighbors(u).len() == 1 && a != NONE && self.goals[a as usize] == u {
                continue;
            }
            count += 1;
            way = u;
        }
        (count, way)
    }

    /// Whether `pusher` (at `pusher_at`) and `puller` (at `puller_at`, ahead of it) must
    /// exchange places: walking the corridor the pusher is heading down finds no room to
    /// pass before a dead end, and each wants to be where the other is.
    fn swap_required(&self, pusher: usize, puller: usize, pusher_at: Vertex, puller_at: Vertex) -> bool {
        let dp = self.dist[pusher];
        let dl = self.dist[puller];
        let (mut back, mut ahead) = (pusher_at, puller_at);
        // The walk goes strictly down the pusher's distances, so it ends; the bound only
        // guards against a broken table.
        for _ in 0..self.graph.num_vertices() {
            if dp[ahead as usize] >= dp[back as usize] {
                break;
            }
            let (count, way) = self.ways_forward(ahead, back);
            if count >= 2 {
                return false;
            }
            if count == 0 {
                break;
            }
            back = ahead;
            ahead = way;
        }
        dl[back as usize] < dl[ahead as usize]
            && (dp[back as usize] == 0 || dp[ahead as usize] < dp[back as usize])
    }

    /// Whether the puller can back out of the corridor from `puller_at` (away from
    /// `pusher_at`) to a vertex with room to let the pusher by.
    fn swap_possible(&self, pusher_at: Vertex, puller_at: Vertex) -> bool {
        let (mut back, mut ahead) = (pusher_at, puller_at);
        for _ in 0..self.graph.num_vertices() {
            if ahead == pusher_at {
                return false;
            }
            let (count, way) = self.ways_forward(ahead, back);
            if count >= 2 {
                return true;
            }
            if count == 0 {
                return false;
            }
            back = ahead;
            ahead = way;
        }
        false
    }
}
