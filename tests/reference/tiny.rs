//! Tiny instances: vertices, undirected edges and agents, built from edge lists or grid
//! rows and checked well formed; their neighbour lists and single-agent distances.

use std::collections::VecDeque;

/// A grid cell `(x, y)`: column, row; (0, 0) is the top-left corner.
pub type Cell = (usize, usize);

/// A tiny MAPF instance: vertices `0..n`, undirected edges, agent `i` goes from
/// `starts[i]` to `goals[i]`.
#[derive(Clone, Debug)]
pub struct Tiny {
    /// Number of vertices.
    pub n: usize,
    /// Undirected edges, each listed once.
    pub edges: Vec<(usize, usize)>,
    /// Start vertex per agent (pairwise distinct).
    pub starts: Vec<usize>,
    /// Goal vertex per agent (pairwise distinct).
    pub goals: Vec<usize>,
    /// For grid instances: width, height and row-major passability. Vertices are the
    /// passable cells numbered row-major and `edges` is their 4-connected adjacency.
    pub grid: Option<(usize, usize, Vec<bool>)>,
}

impl Tiny {
    /// A graph instance from edges and `(start, goal)` per agent.
    pub fn graph(n: usize, edges: &[(usize, usize)], agents: &[(usize, usize)]) -> Tiny {
        let t = Tiny {
            n,
            edges: edges.to_vec(),
            starts: agents.iter().map(|a| a.0).collect(),
            goals: agents.iter().map(|a| a.1).collect(),
            grid: None,
        };
        check_tiny(&t);
        t
    }

    /// A grid instance from rows of `.` (passable) and `@` (blocked) and
    /// `((start_x, start_y), (goal_x, goal_y))` per agent, x the column, y the row.
    pub fn from_rows(rows: &[&str], agents: &[(Cell, Cell)]) -> Tiny {
        let height = rows.len();
        let width = rows.first().map_or(0, |r| r.len());
        let mut passable = Vec::new();
        for row in rows {
            assert_eq!(row.len(), width, "ragged grid row {row:?}");
            assert!(row.chars().all(|c| c == '.' || c == '@'), "grid row {row:?} is not `.` and `@`");
            passable.extend(row.chars().map(|c| c == '.'));
        }
        let mut t = grid_tiny(width, height, passable);
        for &(s, g) in agents {
            t.starts.push(t.vertex_at(s.0, s.1).expect("start on a blocked cell"));
            t.goals.push(t.vertex_at(g.0, g.1).expect("goal on a blocked cell"));
        }
        check_tiny(&t);
        t
    }

    /// Number of agents.
    pub fn agents(&self) -> usize {
        self.starts.len()
    }

    /// For grid instances, the vertex at column `x`, row `y` (`None` if blocked or outside).
    pub fn vertex_at(&self, x: usize, y: usize) -> Option<usize> {
        let (w, h, passable) = self.grid.as_ref()?;
        if x >= *w || y >= *h || !passable[y * w + x] {
            return None;
        }
        Some(passable[..y * w + x].iter().filter(|&&p| p).count())
    }

    /// For grid instances, the cell `(x, y)` of vertex `v`.
    pub fn cell_of(&self, v: usize) -> Option<Cell> {
        let (w, _, passable) = self.grid.as_ref()?;
        let index = passable.iter().enumerate().filter(|(_, &p)| p).nth(v)?.0;
        Some((index % w, index / w))
    }
}

/// A grid instance without agents: vertices are the passable cells in row-major
/// order, edges join horizontally or vertically adjacent passable cells.
pub(super) fn grid_tiny(width: usize, height: usize, passable: Vec<bool>) -> Tiny {
    assert_eq!(passable.len(), width * height);
    let mut id = vec![usize::MAX; width * height];
    let mut n = 0;
    for (cell, &p) in passable.iter().enumerate() {
        if p {
            id[cell] = n;
            n += 1;
        }
    }
    let mut edges = Vec::new();
    for y in 0..height {
        for x in 0..width {
            let c = y * width + x;
            if !passable[c] {
                continue;
            }
            if x + 1 < width && passable[c + 1] {
                edges.push((id[c], id[c + 1]));
            }
            if y + 1 < height && passable[c + width] {
                edges.push((id[c], id[c + width]));
            }
        }
    }
    Tiny { n, edges, starts: Vec::new(), goals: Vec::new(), grid: Some((width, height, passable)) }
}

/// Panics unless the instance is well formed: vertices in range, no self-loops,
/// one goal per start, starts distinct, goals distinct.
pub(super) fn check_tiny(t: &Tiny) {
    for &(u, v) in &t.edges {
        assert!(u < t.n && v < t.n, "edge ({u}, {v}) out of range 0..{}", t.n);
        assert_ne!(u, v, "self-loop at {u}");
    }
    assert_eq!(t.starts.len(), t.goals.len(), "one goal per start");
    for list in [&t.starts, &t.goals] {
        for (i, &v) in list.iter().enumerate() {
            assert!(v < t.n, "vertex {v} out of range 0..{}", t.n);
            assert!(!list[..i].contains(&v), "vertex {v} used twice in {list:?}");
        }
    }
}

/// Sorted, deduplicated neighbour lists.
pub(super) fn neighbours(t: &Tiny) -> Vec<Vec<usize>> {
    let mut adj = vec![Vec::new(); t.n];
    for &(u, v) in &t.edges {
        adj[u].push(v);
        adj[v].push(u);
    }
    for list in &mut adj {
        list.sort_unstable();
        list.dedup();
    }
    adj
}

/// Single-agent shortest-path distances from `from` (`None` if unreachable).
pub fn distances(t: &Tiny, from: usize) -> Vec<Option<u64>> {
    let adj = neighbours(t);
    let mut dist = vec![None; t.n];
    dist[from] = Some(0);
    let mut queue = VecDeque::from([from]);
    while let Some(u) = queue.pop_front() {
        for &v in &adj[u] {
            if dist[v].is_none() {
                dist[v] = Some(dist[u].unwrap() + 1);
                queue.push_back(v);
            }
        }
    }
    dist
}
