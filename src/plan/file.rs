//! A plan as a file gives it: the plan up to the file's first position that is not a
//! vertex of the instance, and that position.
//!
//! Reading does not validate, it only maps cells to vertices and keeps what the file
//! claims; [`crate::validate`] judges. A position that is not a vertex (a blocked cell, a
//! cell outside the map, an unknown vertex id) is not a read error but a violation: a
//! [`PlanFile`] keeps the plan up to the first such position and names it as an
//! [`OffGraph`], so the validator can still report violations in time order. The readers
//! that build one are [`super::format`]'s.

use super::Plan;
use std::fmt;

/// A position in a plan file that is not a vertex of the instance.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OffGraph {
    /// The agent, from 0 in scen order.
    pub agent: usize,
    /// The time step.
    pub time: usize,
    /// The position as the file names it: `(x,y)` or a vertex id.
    pub place: String,
    /// Why it is not a vertex.
    pub why: OffGraphWhy,
}

/// Why a position is not a vertex of the instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OffGraphWhy {
    /// A blocked cell of the map.
    Blocked,
    /// A cell outside the map.
    Outside {
        /// Map width.
        width: u32,
        /// Map height.
        height: u32,
    },
    /// A vertex id beyond the graph's vertices.
    NoSuchVertex {
        /// The graph's number of vertices.
        vertices: usize,
    },
}

impl fmt::Display for OffGraph {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let OffGraph { agent, time, place, why } = self;
        match why {
            OffGraphWhy::Blocked => write!(f, "blocked cell: agent {agent} is at {place} at t={time}, a blocked cell"),
            OffGraphWhy::Outside { width, height } => {
                write!(f, "outside the map: agent {agent} is at {place} at t={time}, outside the {width}x{height} map")
            }
            OffGraphWhy::NoSuchVertex { vertices } => write!(
                f,
                "no such vertex: agent {agent} is at vertex {place} at t={time}, but the graph has vertices 0..{vertices}"
            ),
        }
    }
}

/// One plan of a plan file, cut before its first position off the graph.
///
/// # Guarantees
/// With `off_graph` `None`, `plan` is the whole plan as the file gives it. With
/// `Some(off)`, every path of `plan` has at most `off.time` positions, all of them as the
/// file gives them, and `off` is the off-graph position with the smallest time (then the
/// smallest agent).
#[derive(Debug, Clone, PartialEq)]
pub struct PlanFile {
    /// The plan (cut as above).
    pub plan: Plan,
    /// The first position that is not a vertex of the instance.
    pub off_graph: Option<OffGraph>,
    /// Where the plan starts in a file that can hold several (a tracker CSV's row line).
    pub line: Option<usize>,
}
