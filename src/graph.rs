//! The graph agents move on: vertex ids, neighbours, and the grid cells behind them.
//!
//! A [`Graph`] is an undirected simple graph in compressed adjacency form (sorted
//! neighbour lists). It also keeps the raw shape it was built from ([`Shape`]): the
//! passability bitmap of a grid map or the edge list of a JSON graph. The validator
//! checks moves against that raw shape, not against the adjacency lists the encoder
//! uses. This is the only module that knows how grid cells become vertices.

/// A vertex id: `0..graph.num_vertices()`.
pub type Vertex = u32;

/// What a graph was built from, kept for independent checks and for printing cells.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Shape {
    /// A 4-connected grid; `passable[y * width + x]` tells whether cell (x, y) is free.
    Grid {
        /// Number of columns.
        width: u32,
        /// Number of rows.
        height: u32,
        /// Row-major passability of every cell.
        passable: Vec<bool>,
    },
    /// An arbitrary undirected graph given by its edge list (each edge once, `u < v`).
    Explicit {
        /// The edges, normalised to `u < v`, sorted, without duplicates.
        edges: Vec<(Vertex, Vertex)>,
    },
}

/// An undirected simple graph with sorted adjacency lists.
#[derive(Debug, Clone)]
pub struct Graph {
    offsets: Vec<u32>,
    targets: Vec<Vertex>,
    shape: Shape,
    /// For grids: the (x, y) cell of each vertex.
    cells: Vec<(u32, u32)>,
    /// For grids: the vertex of each cell, row-major, `u32::MAX` for blocked cells.
    cell_vertex: Vec<u32>,
}

impl Graph {
    /// Returns the 4-connected grid graph over the passable cells, numbered row-major.
    ///
    /// `passable.len()` must be `width * height`.
    #[must_use]
    pub fn grid(width: u32, height: u32, passable: Vec<bool>) -> Graph {
        debug_assert_eq!(passable.len(), (width as usize) * (height as usize));
        let mut cell_vertex = vec![u32::MAX; passable.len()];
        let mut cells = Vec::new();
        for (i, &free) in passable.iter().enumerate() {
            if free {
                cell_vertex[i] = cells.len() as u32;
                cells.push(((i % width as usize) as u32, (i / width as usize) as u32));
            }
        }
        let mut offsets = Vec::with_capacity(cells.len() + 1);
        let mut targets = Vec::with_capacity(cells.len() * 4);
        offsets.push(0);
        for &(x, y) in &cells {
            // Sorted by vertex id: up, left, right, down is increasing row-major order.
            let candidates = [
                (y > 0).then(|| (x, y - 1)),
                (x > 0).then(|| (x - 1, y)),
                (x + 1 < width).then_some((x + 1, y)),
                (y + 1 < height).then_some((x, y + 1)),
            ];
            for (cx, cy) in candidates.into_iter().flatten() {
                let id = cell_vertex[(cy * width + cx) as usize];
                if id != u32::MAX {
                    targets.push(id);
                }
            }
            offsets.push(targets.len() as u32);
        }
        Graph { offsets, targets, shape: Shape::Grid { width, height, passable }, cells, cell_vertex }
    }

    /// Returns the graph on `n` vertices with the given undirected edges.
    ///
    /// Edges are normalised (`u < v`), sorted and deduplicated; callers reject self-loops
    /// and out-of-range ends before calling.
    #[must_use]
    pub fn explicit(n: u32, edges: &[(Vertex, Vertex)]) -> Graph {
        let mut norm: Vec<(Vertex, Vertex)> = edges.iter().map(|&(u, v)| (u.min(v), u.max(v))).collect();
        norm.sort_unstable();
        norm.dedup();
        let mut degree = vec![0u32; n as usize];
        for &(u, v) in &norm {
            degree[u as usize] += 1;
            degree[v as usize] += 1;
        }
        let mut offsets = Vec::with_capacity(n as usize + 1);
        offsets.push(0u32);
        for d in &degree {
            offsets.push(offsets[offsets.len() - 1] + d);
        }
        let mut fill = offsets.clone();
        let mut targets = vec![0; norm.len() * 2];
        for &(u, v) in &norm {
            targets[fill[u as usize] as usize] = v;
            fill[u as usize] += 1;
            targets[fill[v as usize] as usize] = u;
            fill[v as usize] += 1;
        }
        for w in offsets.windows(2) {
            targets[w[0] as usize..w[1] as usize].sort_unstable();
        }
        Graph {
            offsets,
            targets,
            shape: Shape::Explicit { edges: norm },
            cells: Vec::new(),
            cell_vertex: Vec::new(),
        }
    }

    /// Returns the number of vertices.
    #[must_use]
    pub fn num_vertices(&self) -> usize {
        self.offsets.len() - 1
    }

    /// Returns the number of undirected edges.
    #[must_use]
    pub fn num_edges(&self) -> usize {
        self.targets.len() / 2
    }

    /// Returns the sorted neighbours of `v`.
    #[must_use]
    pub fn neighbors(&self, v: Vertex) -> &[Vertex] {
        let lo = self.offsets[v as usize] as usize;
        let hi = self.offsets[v as usize + 1] as usize;
        &self.targets[lo..hi]
    }

    /// Returns the shape the graph was built from.
    #[must_use]
    pub fn shape(&self) -> &Shape {
        &self.shape
    }

    /// Returns the (x, y) cell of `v` on a grid graph, `None` on other graphs.
    #[must_use]
    pub fn cell(&self, v: Vertex) -> Option<(u32, u32)> {
        self.cells.get(v as usize).copied()
    }

    /// Returns the vertex of cell (x, y), `None` if the cell is outside or blocked or the
    /// graph is not a grid.
    #[must_use]
    pub fn vertex_at(&self, x: u32, y: u32) -> Option<Vertex> {
        match &self.shape {
            Shape::Grid { width, height, .. } if x < *width && y < *height => {
                let id = self.cell_vertex[(y * width + x) as usize];
                (id != u32::MAX).then_some(id)
            }
            _ => None,
        }
    }

    /// Returns a human-readable name of `v`: `(x,y)` on grids, the id elsewhere.
    #[must_use]
    pub fn vertex_name(&self, v: Vertex) -> String {
        match self.cell(v) {
            Some((x, y)) => format!("({x},{y})"),
            None => v.to_string(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_adjacency_is_sorted_and_skips_blocked_cells() {
        // . . .
        // . @ .
        let g = Graph::grid(3, 2, vec![true, true, true, true, false, true]);
        assert_eq!(g.num_vertices(), 5);
        assert_eq!(g.neighbors(0), &[1, 3]);
        assert_eq!(g.neighbors(1), &[0, 2]);
        assert_eq!(g.neighbors(4), &[2]);
        assert_eq!(g.num_edges(), 4);
        assert_eq!(g.vertex_at(1, 1), None);
        assert_eq!(g.vertex_at(2, 1), Some(4));
        assert_eq!(g.cell(4), Some((2, 1)));
    }

    #[test]
    fn explicit_edges_are_normalised() {
        let g = Graph::explicit(3, &[(1, 0), (0, 1), (2, 1)]);
        assert_eq!(g.num_edges(), 2);
        assert_eq!(g.neighbors(1), &[0, 2]);
        assert_eq!(g.shape(), &Shape::Explicit { edges: vec![(0, 1), (1, 2)] });
    }
}
