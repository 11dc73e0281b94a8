//! MAPF instances: a graph plus agents with start and goal vertices.
//!
//! Two sources: MovingAI `.map` + `.scen` files ([`movingai`]) and a small JSON
//! format for arbitrary undirected graphs ([`json`]). Both check what the encoder
//! relies on (starts and goals free, pairwise distinct) and report defects as
//! [`InputError`]s with file and line. Nothing here knows about time or SAT.

mod error;
pub mod json;
pub(crate) mod jsonpath;
pub mod movingai;

pub use error::{expected, InputError, InputErrorKind};

use crate::graph::{Graph, Vertex};
use std::collections::HashMap;
use std::path::PathBuf;

/// One agent: where it starts and where it must end.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Agent {
    /// Start vertex.
    pub start: Vertex,
    /// Goal vertex.
    pub goal: Vertex,
}

/// Where an instance was read from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Origin {
    /// A MovingAI map and the first agents of a scen.
    MovingAi {
        /// The `.map` file.
        map: PathBuf,
        /// The `.scen` file.
        scen: PathBuf,
    },
    /// A JSON graph instance.
    Json {
        /// The `.json` file.
        path: PathBuf,
    },
    /// Built in memory (tests, generators).
    Memory,
}

/// A MAPF instance: agents on a graph.
#[derive(Debug, Clone)]
pub struct Instance {
    /// The graph agents move on.
    pub graph: Graph,
    /// The agents, in file order.
    pub agents: Vec<Agent>,
    /// Where it came from.
    pub origin: Origin,
}

impl Instance {
    /// Returns the files the instance was read from (none for one built in memory).
    #[must_use]
    pub fn files(&self) -> Vec<&std::path::Path> {
        match &self.origin {
            Origin::MovingAi { map, scen } => vec![map.as_path(), scen.as_path()],
            Origin::Json { path } => vec![path.as_path()],
            Origin::Memory => Vec::new(),
        }
    }

    /// Returns a 16-hex-digit fingerprint of the graph and the agents (FNV-1a, 64 bit).
    ///
    /// Equal graphs with equal agents have equal fingerprints whatever file they came
    /// from; decoders use it to refuse a model of another instance.
    #[must_use]
    pub fn fingerprint(&self) -> String {
        let mut h = Fnv::new();
        let n = self.graph.num_vertices() as u32;
        h.word(n);
        for v in 0..n {
            let nb = self.graph.neighbors(v);
            h.word(nb.len() as u32);
            for &u in nb {
                h.word(u);
            }
        }
        h.word(self.agents.len() as u32);
        for a in &self.agents {
            h.word(a.start);
            h.word(a.goal);
        }
        format!("{:016x}", h.0)
    }

    /// Returns a vertex's name for messages: `(x,y)` on grids, the id elsewhere.
    #[must_use]
    pub fn vertex_name(&self, v: Vertex) -> String {
        self.graph.vertex_name(v)
    }
}

/// FNV-1a over little-endian words: tiny, stable across platforms and releases.
struct Fnv(u64);

impl Fnv {
    fn new() -> Fnv {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
    fn word(&mut self, w: u32) {
        for b in w.to_le_bytes() {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
}

/// Checks that starts and goals are pairwise distinct; `line_of(i)` gives agent i's line.
///
/// Costs O(agents), not O(vertices): a JSON graph may declare far more vertices than
/// its text holds.
pub(crate) fn check_distinct(
    path: &str,
    graph: &Graph,
    agents: &[Agent],
    line_of: impl Fn(usize) -> usize,
) -> Result<(), InputError> {
    let mut start_of = HashMap::with_capacity(agents.len());
    let mut goal_of = HashMap::with_capacity(agents.len());
    for (i, a) in agents.iter().enumerate() {
        for (what, v, seen) in [("start", a.start, &mut start_of), ("goal", a.goal, &mut goal_of)] {
            if let Some(&first) = seen.get(&v) {
                return Err(InputError::at(
                    path,
                    line_of(i),
                    InputErrorKind::Duplicate { what, at: graph.vertex_name(v), first_line: line_of(first) },
                ));
            }
            seen.insert(v, i);
        }
    }
    Ok(())
}
