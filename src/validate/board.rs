//! The instance's graph as the validator sees it, rebuilt from the raw [`Shape`] so that
//! the validator shares nothing with the encoder: on a grid, vertex v is the v-th
//! passable cell of the bitmap in row-major order and a move changes one coordinate by
//! one; on a JSON graph a move follows a listed edge.

use crate::graph::{Shape, Vertex};
use crate::instance::Instance;
use crate::plan::file::OffGraphWhy;
use std::collections::HashSet;

/// The instance's graph as the validator sees it: rebuilt from the raw shape.
pub(super) enum Board {
    /// `cells[v]` is the (x, y) of vertex v.
    Grid { cells: Vec<(u32, u32)> },
    /// Edges normalised to `u < v`.
    Explicit { vertices: usize, edges: HashSet<(Vertex, Vertex)> },
}

impl Board {
    pub(super) fn new(instance: &Instance) -> Board {
        match instance.graph.shape() {
            Shape::Grid { width, passable, .. } => {
                let w = (*width).max(1) as usize;
                let cells = passable
                    .iter()
                    .enumerate()
                    .filter(|(_, &free)| free)
                    .map(|(i, _)| ((i % w) as u32, (i / w) as u32))
                    .collect();
                Board::Grid { cells }
            }
            Shape::Explicit { edges } => Board::Explicit {
                vertices: instance.graph.num_vertices(),
                edges: edges.iter().map(|&(u, v)| (u.min(v), u.max(v))).collect(),
            },
        }
    }

    pub(super) fn on_graph(&self, v: Vertex) -> Result<(), OffGraphWhy> {
        let vertices = match self {
            Board::Grid { cells, .. } => cells.len(),
            Board::Explicit { vertices, .. } => *vertices,
        };
        if (v as usize) < vertices {
            Ok(())
        } else {
            Err(OffGraphWhy::NoSuchVertex { vertices })
        }
    }

    pub(super) fn adjacent(&self, u: Vertex, v: Vertex) -> bool {
        match self {
            Board::Grid { cells, .. } => match (cells.get(u as usize), cells.get(v as usize)) {
                (Some(&(ux, uy)), Some(&(vx, vy))) => ux.abs_diff(vx) + uy.abs_diff(vy) == 1,
                _ => false,
            },
            Board::Explicit { edges, .. } => edges.contains(&(u.min(v), u.max(v))),
        }
    }

    /// Returns `(x,y)` on grids, the id otherwise (and for ids beyond the grid's cells).
    pub(super) fn name(&self, v: Vertex) -> String {
        match self {
            Board::Grid { cells } => match cells.get(v as usize) {
                Some((x, y)) => format!("({x},{y})"),
                None => v.to_string(),
            },
            Board::Explicit { .. } => v.to_string(),
        }
    }
}
