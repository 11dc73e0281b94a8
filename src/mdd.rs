//! One agent's multi-valued decision diagram (MDD): the time-expanded graph of the
//! places it can be at each time step and still finish within its window.
//!
//! For horizon mu and window L (L = xi0(a) + Delta for the sum-of-costs algorithms,
//! L = mu for makespan), node (v, t) exists iff d(s, v) <= t and t + d(v, g) <= L;
//! layers past L hold only the goal, since agents stay at their goals. Every node then
//! has a successor and (for t > 0) a predecessor, so no further pruning is needed.
//! The MDD owns no SAT variables; `encode` numbers its nodes.

use crate::graph::{Graph, Vertex};

/// The MDD of one agent: sorted vertex lists for layers `0..=mu`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Mdd {
    goal: Vertex,
    window: u32,
    layers: Vec<Vec<Vertex>>,
}

impl Mdd {
    /// Returns the MDD for horizon `mu` and window `window` (clamped to `mu`), given the
    /// agent's distances from its start and to its goal.
    ///
    /// The MDD is empty (no layers) when `window` is below the agent's distance, i.e.
    /// no path fits.
    #[must_use]
    pub fn build(from_start: &[u32], to_goal: &[u32], goal: Vertex, window: u32, mu: u32) -> Mdd {
        let window = window.min(mu);
        if from_start[goal as usize] > window {
            return Mdd { goal, window, layers: Vec::new() };
        }
        // Each vertex on a start-goal walk of length <= window joins the layers
        // d(s, v) ..= window - d(v, g) below the window; going through the vertices in
        // id order keeps every layer sorted, in time linear in the nodes. The spans are
        // gathered first so that each layer is allocated once at its size.
        let spans: Vec<(Vertex, u32, u32)> = from_start
            .iter()
            .zip(to_goal)
            .enumerate()
            .filter(|&(_, (&ds, &dg))| {
                ds != u32::MAX && dg != u32::MAX && u64::from(ds) + u64::from(dg) <= u64::from(window)
            })
            .map(|(v, (&ds, &dg))| (v as Vertex, ds, (window - dg + 1).min(window)))
            .collect();
        // sizes[t]: the layer size change at t (a difference array over the spans).
        let mut sizes = vec![0i64; window as usize + 1];
        for &(_, start, end) in &spans {
            sizes[start as usize] += 1;
            sizes[end as usize] -= 1;
        }
        let mut size = 0;
        let mut layers: Vec<Vec<Vertex>> = (0..=mu)
            .map(|t| {
                if t >= window {
                    return vec![goal];
                }
                size += sizes[t as usize];
                Vec::with_capacity(size as usize)
            })
            .collect();
        for &(v, start, end) in &spans {
            for layer in &mut layers[start as usize..end as usize] {
                layer.push(v);
            }
        }
        Mdd { goal, window, layers }
    }

    /// Returns the number of nodes [`Mdd::build`] would make for these arguments, in
    /// time linear in the vertices and without building it (`None`: the MDD would be
    /// empty), so a formula too large to build is refused before its memory is asked for.
    #[must_use]
    pub fn count(from_start: &[u32], to_goal: &[u32], goal: Vertex, window: u32, mu: u32) -> Option<u64> {
        let window = window.min(mu);
        if from_start.get(goal as usize).map_or(true, |&d| d > window) {
            return None;
        }
        let below: u64 = from_start
            .iter()
            .zip(to_goal)
            .filter(|&(&ds, &dg)| {
                ds != u32::MAX && dg != u32::MAX && u64::from(ds) + u64::from(dg) <= u64::from(window)
            })
            .map(|(&ds, &dg)| u64::from((window - dg + 1).min(window).saturating_sub(ds)))
            .sum();
        Some(below + u64::from(mu - window) + 1)
    }

    /// Returns whether no path fits the window (the formula is then unsatisfiable).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.layers.is_empty()
    }

    /// Removes the nodes `(v, t)` for which `blocked(t, v)` holds, then every node left
    /// without a successor (below the horizon) or a predecessor (above layer 0). Returns
    /// the number of nodes removed; the MDD may become empty.
    pub fn restrict(&mut self, graph: &Graph, blocked: impl Fn(usize, Vertex) -> bool) -> usize {
        let before = self.num_nodes();
        for (t, layer) in self.layers.iter_mut().enumerate() {
            layer.retain(|&v| !blocked(t, v));
        }
        // Every node still has its successor and predecessor when none was blocked.
        if self.num_nodes() == before {
            return 0;
        }
        // `marked[u]`: u is in the layer being linked to (a scratch array over the
        // vertices: a lookup per candidate instead of a binary search).
        let mut marked = vec![false; graph.num_vertices()];
        let mut keep_linked = |now: &mut Vec<Vertex>, to: &[Vertex]| {
            for &u in to {
                marked[u as usize] = true;
            }
            now.retain(|&v| marked[v as usize] || graph.neighbors(v).iter().any(|&u| marked[u as usize]));
            for &u in to {
                marked[u as usize] = false;
            }
        };
        // Backward then forward reaches the fixpoint: a node dropped going forward had no
        // surviving predecessor, so no survivor depended on it as its only successor.
        for t in (0..self.layers.len().saturating_sub(1)).rev() {
            let (now, next) = self.layers.split_at_mut(t + 1);
            keep_linked(&mut now[t], &next[0]);
        }
        for t in 1..self.layers.len() {
            let (prev, now) = self.layers.split_at_mut(t);
            keep_linked(&mut now[0], &prev[t - 1]);
        }
        if self.layers.iter().any(Vec::is_empty) {
            self.layers.clear();
        }
        before - self.num_nodes()
    }

    /// Returns the goal vertex.
    #[must_use]
    pub fn goal(&self) -> Vertex {
        self.goal
    }

    /// Returns the window L: from layer L on, the agent is at its goal.
    #[must_use]
    pub fn window(&self) -> u32 {
        self.window
    }

    /// Returns the number of layers (mu + 1, or 0 for an empty MDD).
    #[must_use]
    pub fn num_layers(&self) -> usize {
        self.layers.len()
    }

    /// Returns layer `t`'s vertices, sorted (none past the last layer or in an empty MDD).
    #[must_use]
    pub fn layer(&self, t: usize) -> &[Vertex] {
        self.layers.get(t).map_or(&[], Vec::as_slice)
    }

    /// Returns the index of `v` in layer `t`, if the node exists.
    #[must_use]
    pub fn index(&self, t: usize, v: Vertex) -> Option<usize> {
        self.layers.get(t)?.binary_search(&v).ok()
    }

    /// Returns the number of nodes in all layers.
    #[must_use]
    pub fn num_nodes(&self) -> usize {
        self.layers.iter().map(Vec::len).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::distances::bfs;

    #[test]
    fn path_graph_layers_follow_the_window() {
        // 0 - 1 - 2 - 3, start 0, goal 2, window 3 (one step of slack), mu 4.
        let g = Graph::explicit(4, &[(0, 1), (1, 2), (2, 3)]);
        let mdd = Mdd::build(&bfs(&g, 0), &bfs(&g, 2), 2, 3, 4);
        assert_eq!(mdd.layer(0), &[0]);
        assert_eq!(mdd.layer(1), &[0, 1]);
        assert_eq!(mdd.layer(2), &[1, 2]);
        assert_eq!(mdd.layer(3), &[2]);
        assert_eq!(mdd.layer(4), &[2]);
    }

    #[test]
    fn restrict_drops_dead_ends_both_ways() {
        // 0 - 1 - 2 and 1 - 3: start 0, goal 2, window 3. Blocking (2, 2) leaves the
        // walks that wait once before the last step.
        let g = Graph::explicit(4, &[(0, 1), (1, 2), (1, 3)]);
        let mut mdd = Mdd::build(&bfs(&g, 0), &bfs(&g, 2), 2, 3, 3);
        assert_eq!(mdd.layer(2), &[1, 2]);
        let removed = mdd.restrict(&g, |t, v| t == 2 && v == 2);
        assert_eq!(removed, 1);
        assert_eq!(mdd.layer(1), &[0, 1]);
        assert_eq!(mdd.layer(2), &[1]);
        // Blocking the goal at the horizon empties the MDD.
        assert!(mdd.restrict(&g, |t, v| t == 3 && v == 2) > 0);
        assert!(mdd.is_empty());
    }

    #[test]
    fn too_small_window_gives_an_empty_mdd() {
        let g = Graph::explicit(3, &[(0, 1), (1, 2)]);
        assert!(Mdd::build(&bfs(&g, 0), &bfs(&g, 2), 2, 1, 5).is_empty());
    }
}
