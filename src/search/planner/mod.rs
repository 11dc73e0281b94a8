//! The plan side of a run: a constructive planner for a first plan, far past the SAT
//! side's frontier, and the neighbourhood search that makes it cheaper. Both offer their
//! plans to the run's incumbent (module `race`); neither proves anything.
//!
//! - [`lacam`]: LaCAM's configuration search, with `pibt` as its successor generator,
//!   steered by `space_use` paths that spread agents over the map.
//! - `lns`: the large-neighbourhood search over a complete plan; its repairs are
//!   `sipp` (an agent replanned around everyone else by safe-interval A*) and, for small
//!   neighbourhoods, the SAT engine's group formula solved optimally.

/// "No agent" / "no vertex" / "no node" in the planner's flat tables.
const NONE: u32 = u32::MAX;

pub mod lacam;
pub(crate) mod lns;
mod pibt;
mod sipp;
mod space_use;
