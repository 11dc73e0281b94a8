//! # mapf-sat: multi-agent path finding as SAT
//!
//! An [`Instance`] (a [`Graph`] and its agents, read from MovingAI `.map`/`.scen` files
//! or a JSON graph) gets BFS distances; for a makespan bound mu and a cost slack Delta
//! each agent gets an MDD; the encoder turns the MDDs into the MDD-SAT formula
//! F(mu, Delta'), written as DIMACS with exact counts and a header that maps variables
//! back to (agent, vertex, time). A solver process (or the embedded solver) decides it,
//! the decoder turns a model into a plan, and the validator checks plans with code that
//! shares nothing with the encoder. [`plan`] reads and writes plans in mapf-sat's JSON
//! and the community's formats, and [`render`] draws them (SVG, animated SVG, PNG).
//! [`batch`] runs many instances, each in its own `mapf-drive` process, into one
//! resumable results file, and [`lock`] is the file lock that keeps concurrent runs (two
//! batches on one results file, two `--export`s into one folder) from losing rows.
#![deny(missing_docs)]
#![deny(clippy::unwrap_used, clippy::expect_used)]

pub mod algorithm;
pub mod amo;
pub mod batch;
pub mod cardinality;
pub mod certify;
pub mod cnf;
pub mod decode;
pub mod distances;
pub mod encode;
pub mod exit;
pub mod export;
pub mod graph;
pub mod header;
pub mod instance;
pub mod interrupt;
pub mod lock;
pub mod mdd;
pub mod model;
pub mod names;
pub mod output;
pub mod plan;
pub mod render;
pub mod rng;
pub mod search;
pub mod solver;
pub mod validate;

pub use cnf::Cnf;
pub use graph::{Graph, Vertex};
pub use instance::{Agent, InputError, Instance};
pub use model::Model;
pub use plan::Plan;
pub use solver::{from_spec, Answer, Embedded, External, Limits, Solve, SolverError};
pub use validate::Violation;
