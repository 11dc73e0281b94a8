//! Plans: agents' paths over time, their costs, what a plan claims and how it was found.
//!
//! A [`Plan`] holds one path per agent (vertex ids, one per time step from 0 to the
//! agent's arrival, after which it stays put), what the plan claims about itself
//! ([`Claims`]: costs, lower bound, algorithm, eps) and how it was found ([`Meta`]: one
//! [`Iteration`] per formula solved). [`path_cost`] is the cost convention every reader,
//! writer and the validator share.
//!
//! Not here: the files plans travel in ([`format`](mod@format): mapf-sat's JSON and the
//! community's formats; [`read`] and [`write()`] are re-exported for their many callers),
//! and a plan as a file gives it, cut before a position that is not a vertex
//! ([`file`](mod@file)).

pub mod file;
pub mod format;

pub use crate::algorithm::{Algorithm, Eps, ParseEpsError};
use crate::graph::Vertex;
use crate::instance::{InputError, Instance};
use crate::model::Model;
pub use format::{load, read, write, Format, OutputFormat};
use serde::{Deserialize, Serialize};

/// Returns the cost of one path: the last time it is not at its final vertex, plus 1
/// (0 for a path that never leaves its first vertex, and for an empty path).
///
/// This is the sum-of-costs convention of MAPF benchmarks (and of LaCAM, PIBT2,
/// EECBS): waiting at the goal after the last arrival is free, waiting before it is not.
#[must_use]
pub fn path_cost(path: &[Vertex]) -> u64 {
    match path.last() {
        None => 0,
        Some(&end) => path.iter().rposition(|&v| v != end).map_or(0, |i| i as u64 + 1),
    }
}

/// A plan: one path per agent plus what it claims and how it was found.
///
/// # Guarantees
/// [`Plan::new`] and every reader normalise paths: a path ends at the agent's arrival
/// (trailing repeats of its last vertex are dropped), so `path.len() == cost + 1`.
/// The fields are public; code that builds a plan by hand may skip normalising, and
/// every method here still counts costs as [`path_cost`] does.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Plan {
    /// `paths[i][t]` is agent i's vertex at time t, for t up to its arrival.
    pub paths: Vec<Vec<Vertex>>,
    /// What the plan says about its costs and optimality (checked by the validator).
    #[serde(default)]
    pub claims: Claims,
    /// How the plan was found (reported, not checked).
    #[serde(default)]
    pub meta: Meta,
}

/// What a plan claims about itself; `None` claims nothing.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Claims {
    /// Whether the search finished: a plan of a run that stopped at a limit claims only
    /// its lower bound, whatever its algorithm promises.
    #[serde(default)]
    pub status: Status,
    /// The sum of costs the plan claims to have.
    pub sum_of_costs: Option<u64>,
    /// The makespan the plan claims to have.
    pub makespan: Option<u64>,
    /// A proven lower bound on the optimal sum of costs (on the optimal makespan for
    /// [`Algorithm::Makespan`]).
    pub lower_bound: Option<u64>,
    /// Which guarantee the search gives.
    pub algorithm: Option<Algorithm>,
    /// The suboptimality factor of [`Algorithm::Bounded`].
    pub eps: Option<Eps>,
}

/// How the search that wrote a plan file ended.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Status {
    /// It finished: the plan meets its algorithm's guarantee.
    #[default]
    Solved,
    /// It stopped at a limit (`reason`). The file still says what was proved: the lower
    /// bound, and the best plan found if there is one (no paths otherwise).
    Limit {
        /// The limit, as the run reported it.
        reason: String,
    },
}

impl Status {
    /// Returns the word the plan file's `status` key holds: `solved` or `limit`.
    #[must_use]
    pub fn word(&self) -> &'static str {
        match self {
            Status::Solved => "solved",
            Status::Limit { .. } => "limit",
        }
    }
}

/// How a plan was found: reported, never checked.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Meta {
    /// The conflict model the plan was found under.
    #[serde(default, with = "opt_model")]
    pub model: Option<Model>,
    /// The SAT solver (or peer program) that found it.
    pub solver: Option<String>,
    /// One entry per formula solved, in order.
    #[serde(default)]
    pub iterations: Vec<Iteration>,
    /// Under `--certify`: whether the lower bound is certified, i.e. every UNSAT
    /// iteration has a DRAT refutation an independent checker accepted. `None`:
    /// certification was not asked for.
    #[serde(default)]
    pub certified: Option<bool>,
    /// The run's incumbent and proven lower bound as they improved, at most five times a
    /// second after the first plan (a proof is always listed): the cost against time of
    /// an anytime run. Empty when the run does not say.
    #[serde(default)]
    pub bounds: Vec<Bound>,
}

/// The incumbent and the proven lower bound at one moment of the run that wrote a plan.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bound {
    /// Seconds since the search started.
    pub seconds: f64,
    /// The incumbent's objective (the sum of costs; the makespan for
    /// [`Algorithm::Makespan`]), `None` before the first plan.
    pub cost: Option<u64>,
    /// The proven lower bound on the optimal objective.
    pub lower_bound: u64,
}

/// One solved formula F(mu, Delta') of the search.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Iteration {
    /// The cost slack Delta.
    pub delta: u64,
    /// The makespan bound mu.
    pub mu: u64,
    /// The cost bound Delta' given to the formula, `None` if it had none.
    pub delta_prime: Option<u64>,
    /// Variables of the formula.
    pub variables: u64,
    /// Clauses of the formula.
    pub clauses: u64,
    /// Wall-clock seconds spent building and writing the formula.
    pub encode_seconds: f64,
    /// Wall-clock seconds the solver took.
    pub solve_seconds: f64,
    /// The solver's answer.
    pub answer: Answer,
    /// Under `--certify`, for an UNSAT iteration: whether its DRAT refutation was
    /// checked and accepted. Absent otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub certified: Option<bool>,
    /// Under `--certify`, for an UNSAT iteration: how the refutation was checked, or why
    /// it could not be.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub certificate: Option<Certificate>,
    /// The default engine: how many agents the formula's group has.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub agents: Option<u64>,
    /// The default engine: how many solver calls decided this Delta (lazy widening and
    /// lazy conflicts repeat a call on the same solver).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub calls: Option<u64>,
    /// The default engine, on a group's first Delta when a lower bound set it: `parts`
    /// (the sum of a merged group's parts' bounds) or `pairs` (the pairwise bound).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<String>,
}

/// How one UNSAT answer was checked (see `docs/certify.md`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Certificate {
    /// The proof checker, e.g. `rate`; `none` if no check could run.
    pub checker: String,
    /// Size of the proof the solver wrote, in bytes; `None` if it wrote none.
    pub proof_bytes: Option<u64>,
    /// Wall-clock seconds the check took.
    pub check_seconds: f64,
    /// The checker's verdict (`s VERIFIED`, `s NOT VERIFIED`) or why there is none.
    pub verdict: String,
}

/// A SAT solver's definite answer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Answer {
    /// Satisfiable.
    #[serde(rename = "SAT")]
    Sat,
    /// Unsatisfiable.
    #[serde(rename = "UNSAT")]
    Unsat,
}

impl Plan {
    /// Returns the plan with these paths (normalised) and no claims or metadata.
    #[must_use]
    pub fn new(paths: Vec<Vec<Vertex>>) -> Plan {
        let paths = paths
            .into_iter()
            .map(|mut p| {
                if !p.is_empty() {
                    p.truncate(path_cost(&p) as usize + 1);
                }
                p
            })
            .collect();
        Plan { paths, claims: Claims::default(), meta: Meta::default() }
    }

    /// Returns the number of agents (paths).
    #[must_use]
    pub fn num_agents(&self) -> usize {
        self.paths.len()
    }

    /// Returns agent `agent`'s vertex at time `t`: its last vertex once its path has
    /// ended; `None` for an unknown agent or an empty path.
    #[must_use]
    pub fn position(&self, agent: usize, t: usize) -> Option<Vertex> {
        let path = self.paths.get(agent)?;
        path.get(t).or(path.last()).copied()
    }

    /// Returns agent `agent`'s cost ([`path_cost`]), 0 for an unknown agent.
    #[must_use]
    pub fn cost(&self, agent: usize) -> u64 {
        self.paths.get(agent).map_or(0, |p| path_cost(p))
    }

    /// Returns the sum of the agents' costs, computed from the paths.
    #[must_use]
    pub fn sum_of_costs(&self) -> u64 {
        self.paths.iter().map(|p| path_cost(p)).sum()
    }

    /// Returns the makespan: the largest agent cost (the time the last agent arrives).
    #[must_use]
    pub fn makespan(&self) -> u64 {
        self.paths.iter().map(|p| path_cost(p)).max().unwrap_or(0)
    }

    /// Returns the plan as a mapf-sat plan file (`docs/plan.md`): cells `[x, y]` on grid
    /// instances, vertex ids on JSON graphs.
    ///
    /// # Guarantees
    /// `sum_of_costs` and `makespan` are computed from the paths, whatever
    /// [`Plan::claims`] says; the other claims and the metadata are written as they are.
    /// [`Plan::from_json`] reads the text back into an equal plan, except that the two
    /// cost claims are then present. A vertex that is not in the graph (only a plan built
    /// by hand has one) is written as its bare id.
    #[must_use]
    pub fn to_json(&self, instance: &Instance) -> String {
        format::json::write(self, instance)
    }

    /// Reads a mapf-sat plan file for `instance`; `path` names it in errors.
    ///
    /// # Errors
    /// An [`InputError`] with line and column for malformed JSON, a field of the wrong
    /// type, a `start`/`goal` that is not the instance's, or a position that is not a
    /// vertex of the instance (use [`read`] to get such a plan for validation instead).
    pub fn from_json(text: &str, path: &str, instance: &Instance) -> Result<Plan, InputError> {
        let file = format::json::parse(text, path, instance)?;
        match file.off_graph {
            None => Ok(file.plan),
            Some(off) => Err(format::json::off_graph_error(text, path, &off)),
        }
    }
}

/// serde for `Option<Model>` by the model's name.
mod opt_model {
    use crate::model::Model;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(model: &Option<Model>, s: S) -> Result<S::Ok, S::Error> {
        match model {
            Some(m) => s.serialize_some(m.name()),
            None => s.serialize_none(),
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Model>, D::Error> {
        match Option::<String>::deserialize(d)? {
            None => Ok(None),
            Some(name) => Model::from_name(&name).map(Some).ok_or_else(|| {
                serde::de::Error::custom(format!(
                    "unknown model {name:?}, expected \"standard\" or \"pebble\""
                ))
            }),
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn costs_ignore_trailing_goal_waits_only() {
        assert_eq!(path_cost(&[]), 0);
        assert_eq!(path_cost(&[3]), 0);
        assert_eq!(path_cost(&[3, 3, 3]), 0);
        assert_eq!(path_cost(&[3, 4, 4]), 1);
        // Waiting before the last arrival counts.
        assert_eq!(path_cost(&[3, 3, 4, 3, 3]), 3);
        let plan = Plan::new(vec![vec![0, 1, 2, 2, 2], vec![5, 5], vec![7, 6, 7]]);
        assert_eq!(plan.paths, vec![vec![0, 1, 2], vec![5], vec![7, 6, 7]]);
        assert_eq!((plan.sum_of_costs(), plan.makespan()), (4, 2));
        assert_eq!(plan.position(0, 9), Some(2));
        assert_eq!(plan.position(3, 0), None);
    }
}
