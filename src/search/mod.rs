//! The search: from an instance to a plan and what it proves. This module owns the
//! request ([`Config`]), what a run reports ([`Event`]) and ends with ([`Outcome`],
//! [`Partial`], [`Error`]), and the plan file every front door writes of it
//! ([`plan_file`]); the work is done by two sides that race:
//!
//! - [`sat`], the side that proves: the default engine ([`sat::engine`], `--engine
//!   default`: independence detection over groups of agents, each group on one
//!   incremental solver with lazy widening and lazy conflicts, from a lower bound;
//!   docs/engine.md) or the paper's loop (`--engine classic`: F(mu0 + Delta, Delta') for
//!   Delta = 0, 1, 2, ... until the first SAT, a new formula each, for any solver; the
//!   measured baseline, and what `--export` writes).
//! - [`planner`], the side that finds plans: the constructive planner (LaCAM over PIBT)
//!   and the neighbourhood search that makes its plan cheaper.
//!
//! `race` runs them together on the cores the run has, sharing an
//! [`incumbent::Incumbent`] (the best plan, the best bound, and the rule that stops the
//! run as soon as the pair meets the algorithm's promise). `reserve` is the table of
//! planned positions both sides replan around. Every guarantee is the SAT side's:
//! optimal plans are optimal, bounded ones within (1 + eps) of a proven lower bound,
//! unbounded ones valid with a proven lower bound, makespan ones makespan-optimal; a
//! limit ends the search with the lower bound proved so far and the best plan found
//! ([`Partial`]), never with a wrong bound.

pub mod incumbent;
pub mod planner;
mod race;
mod reserve;
pub mod sat;
mod share;

pub use planner::lns::Polish;
pub use sat::engine::{Stats, Techniques};

use crate::algorithm::{Algorithm, Eps};
use crate::amo::Amo;
use crate::cardinality::Cardinality;
use crate::decode::DecodeError;
use crate::distances::{Distances, Unreachable};
use crate::encode::EncodeError;
use crate::graph::Vertex;
use crate::instance::Instance;
use crate::model::Model;
use crate::plan::{Bound, Claims, Iteration, Meta, Plan, Status};
use crate::solver::{Solve, SolverError};
use std::time::Duration;

/// How to search: the one request every front door builds (`Config { algorithm, eps,
/// timeout, ..Config::default() }`) and hands to [`run`].
#[derive(Debug, Clone)]
pub struct Config {
    /// The algorithm.
    pub algorithm: Algorithm,
    /// eps of the bounded algorithm (ignored by the others).
    pub eps: Eps,
    /// Conflict model.
    pub model: Model,
    /// At-most-one encoding.
    pub amo: Amo,
    /// Whether to write the optional one_position family.
    pub one_position: bool,
    /// Cardinality encoding (`None`: the engine's default, the sequential counter for
    /// the classic loop).
    pub cardinality: Option<Cardinality>,
    /// Which search runs.
    pub engine: Engine,
    /// The default engine's techniques.
    pub techniques: Techniques,
    /// The `--solver` value the default engine makes its solvers from.
    pub solver: String,
    /// Wall-clock limit for the whole search.
    pub timeout: Option<Duration>,
    /// Wall-clock limit for one solver call.
    pub solver_timeout: Option<Duration>,
    /// Largest Delta to try (the default engine: each group's own Delta).
    pub max_delta: Option<u32>,
    /// Largest formula to build ([`crate::encode::check_size`]); the classic loop's only:
    /// the default engine does not apply it.
    pub max_clauses: u64,
    /// How many Deltas to solve at once (1: one at a time). More than one needs a
    /// solver that [`Solve::fork`]s; one that does not is run one at a time. The classic
    /// loop's only: the default engine makes one solver call at a time.
    pub jobs: usize,
    /// The command line, for the formulas' headers.
    pub command: Vec<String>,
    /// The default engine: once it has proved a lower bound L above SIC, also solve the
    /// classic loop's formula at L - 1 with the `solver` of [`run`], whose UNSAT answer
    /// proves L in one formula (what `--certify` checks; docs/certify.md).
    pub refute: bool,
    /// Keep improving the plan until the time limit or a proven optimum, whatever the
    /// algorithm would have stopped at (`--anytime`).
    pub anytime: bool,
    /// The planner's seed: its k-th thread draws its random choices from the stream of
    /// `seed + k` ([`crate::rng`]; `--seed`).
    pub seed: u64,
    /// The run's stop flag: a signal to the process, or this run's own
    /// ([`crate::interrupt::Interrupt::raise`]) stops it as SIGINT would.
    pub interrupt: crate::interrupt::Interrupt,
    /// How a limit's reason names the setting that set it: the command line's flags
    /// (`--timeout 3 s`) or a host's keywords (`timeout=3 s`).
    pub spelling: Spelling,
}

/// How a limit's reason names its setting (see [`Config::spelling`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Spelling {
    /// `--timeout`, `--max-delta`: the command line's.
    #[default]
    Flags,
    /// `timeout=`, `max_delta=`: Python's keywords.
    Keywords,
}

impl Spelling {
    /// Returns the name of the setting `flag` (a flag without its `--`) with its value.
    #[must_use]
    pub fn setting(self, flag: &str, value: impl std::fmt::Display) -> String {
        match self {
            Spelling::Flags => format!("--{flag} {value}"),
            Spelling::Keywords => format!("{}={value}", flag.replace('-', "_")),
        }
    }
}

/// The longest limit a run takes, in seconds (about 31 years): beyond it a deadline could
/// overflow the clock.
pub const MAX_SECONDS: f64 = 1e9;

/// A number of seconds that is no time limit.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum SecondsError {
    /// Negative, or not a number.
    #[error("{0} is not a non-negative number of seconds")]
    Negative(f64),
    /// Above [`MAX_SECONDS`] (infinity included).
    #[error("{0} is more than {MAX_SECONDS:e} seconds (31 years)")]
    TooLarge(f64),
}

/// Returns the time limit of `secs` seconds, `None` for 0 (no limit), as every front door
/// reads one.
///
/// # Errors
/// [`SecondsError`] for a negative, non-numeric or too large number.
pub fn time_limit(secs: f64) -> Result<Option<Duration>, SecondsError> {
    match secs {
        0.0 => Ok(None),
        s if s > MAX_SECONDS => Err(SecondsError::TooLarge(s)),
        s if s > 0.0 => Ok(Some(Duration::from_secs_f64(s))),
        s => Err(SecondsError::Negative(s)),
    }
}

impl Default for Config {
    /// The optimal algorithm in the standard model with the default engine, its
    /// techniques and the embedded solver, no limits, [`default_jobs`] threads.
    fn default() -> Config {
        Config {
            algorithm: Algorithm::Optimal,
            eps: Eps::ZERO,
            model: Model::Standard,
            amo: Amo::default(),
            one_position: false,
            cardinality: None,
            engine: Engine::Default,
            techniques: Techniques::default(),
            solver: crate::solver::DEFAULT_SPEC.to_owned(),
            timeout: None,
            solver_timeout: None,
            max_delta: None,
            max_clauses: crate::encode::DEFAULT_MAX_CLAUSES,
            jobs: default_jobs(),
            command: Vec::new(),
            refute: false,
            anytime: false,
            seed: 0,
            interrupt: crate::interrupt::Interrupt::default(),
            spelling: Spelling::Flags,
        }
    }
}

/// Returns the plan file of a run's result, as every front door writes it: `paths`
/// with the claims (`status`, the proven `lower_bound`, the algorithm and eps of
/// `config`) and the meta (its model, the `solver` by name, the `iterations`).
#[must_use]
pub fn plan_file(
    config: &Config,
    solver: &str,
    paths: Vec<Vec<Vertex>>,
    status: Status,
    lower_bound: u64,
    iterations: &[Iteration],
    bounds: &[Bound],
) -> Plan {
    let mut plan = Plan::new(paths);
    plan.claims = Claims {
        status,
        sum_of_costs: None,
        makespan: None,
        lower_bound: Some(lower_bound),
        algorithm: Some(config.algorithm),
        eps: (config.algorithm == Algorithm::Bounded).then_some(config.eps),
    };
    plan.meta = Meta {
        model: Some(config.model),
        solver: Some(solver.to_owned()),
        iterations: iterations.to_vec(),
        certified: None,
        bounds: bounds.to_vec(),
    };
    plan
}

/// What a successful search found and proved.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// Each agent's path, t = 0 ..= arrival.
    pub paths: Vec<Vec<Vertex>>,
    /// Sum of costs of the paths.
    pub sum_of_costs: u64,
    /// Makespan of the paths.
    pub makespan: u64,
    /// Proven lower bound on the optimum: xi0 + Delta of the SAT iteration on the sum of
    /// costs; for makespan, mu of the SAT iteration on the makespan.
    pub lower_bound: u64,
    /// Guaranteed upper bound on sum_of_costs / optimum for this algorithm.
    pub guarantee: Guarantee,
    /// xi0 and mu0 of the instance.
    pub xi0: u64,
    /// mu0.
    pub mu0: u32,
    /// Every iteration, the last one SAT.
    pub iterations: Vec<Iteration>,
    /// The default engine's counts (`None` for the classic loop).
    pub engine: Option<Stats>,
    /// Which iterations prove the lower bound.
    pub proof: Proof,
    /// The incumbent and the bound as they improved ([`Event::Bounds`], as reported).
    pub bounds: Vec<Bound>,
}

impl Outcome {
    /// Returns the solved plan file ([`plan_file`]).
    #[must_use]
    pub fn plan(&self, config: &Config, solver: &str) -> Plan {
        plan_file(
            config,
            solver,
            self.paths.clone(),
            Status::Solved,
            self.lower_bound,
            &self.iterations,
            &self.bounds,
        )
    }
}

/// Which UNSAT answers prove a lower bound, once their refutations are checked
/// (`--certify`, docs/certify.md).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Proof {
    /// Every UNSAT iteration from this index on: all of them for the classic loop, the
    /// one refutation for the default engine under [`Config::refute`] (none, so an empty
    /// tail, when the bound is SIC's and needs no proof).
    From(usize),
    /// None do, and why.
    Missing(String),
}

/// What the algorithm guarantees about the plan it found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Guarantee {
    /// Sum of costs is optimal.
    Optimal,
    /// Sum of costs <= (1 + eps) * optimum.
    Factor(Eps),
    /// Sum of costs <= this absolute bound (xi0 + K * Delta): uMDD-SAT's window bound.
    AtMost(u64),
    /// Makespan is optimal; nothing is claimed about the sum of costs.
    MakespanOptimal,
    /// A valid plan; nothing is claimed beyond the proven lower bound (a plan of the
    /// constructive planner or the neighbourhood search, for unbounded).
    Valid,
}

/// Returns the default of [`Config::jobs`]: 2, or 1 on a one-core machine. Not more:
/// beyond the optimum every further Delta is wasted work on a larger formula.
#[must_use]
pub fn default_jobs() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get().min(2))
}

/// Returns the sum of costs and makespan of paths that end at their arrival.
#[must_use]
pub fn costs(paths: &[Vec<Vertex>]) -> (u64, u64) {
    let lens = paths.iter().map(|p| p.len().saturating_sub(1) as u64);
    (lens.clone().sum(), lens.max().unwrap_or(0))
}

/// What the search reports while it runs.
#[derive(Debug)]
pub enum Event<'a> {
    /// A formula is built and about to be solved.
    Solving {
        /// Delta.
        delta: u32,
        /// The horizon.
        mu: u32,
        /// Its variables.
        variables: u32,
        /// Its clauses.
        clauses: usize,
    },
    /// An iteration is done.
    Finished(&'a Iteration),
    /// The incumbent or the proven lower bound improved.
    Bounds {
        /// The incumbent's sum of costs (makespan, for makespan), if there is one.
        cost: Option<u64>,
        /// The proven lower bound.
        lower: u64,
        /// Seconds since the search started.
        seconds: f64,
    },
    /// The neighbourhood search is done: what it did.
    Polished(Polish),
}

/// Runs the search on `instance` with the engine of `config`, reporting each step to
/// `progress` (from the search's threads, one at a time). The classic loop solves with
/// `solver`; the default engine makes its solvers from `config.solver`, which must be
/// in process ([`crate::solver::in_process`]): with a solver process, whose calls keep
/// nothing and cost a process and a whole formula each, the default engine is the
/// classic loop (the engine's many small calls measured slower there: docs/engine.md).
/// Beside it the constructive planner and the neighbourhood search keep an incumbent
/// (module `race`), which ends the run early once it meets the algorithm's promise and
/// is the best plan of a limit result.
///
/// # Errors
/// [`Error::Unsolvable`] for an unreachable goal or an exhausted configuration space;
/// [`Error::Stopped`] when a time or Delta limit or a signal stops the search;
/// [`Error::Solver`] for a failed solver call.
pub fn run(
    instance: &Instance,
    config: &Config,
    solver: &mut dyn Solve,
    mut progress: impl FnMut(Event<'_>) + Send,
) -> Result<Outcome> {
    let dist = Distances::new(instance)?;
    race::run(instance, config, &dist, solver, &mut progress)
}

/// Which search runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Engine {
    /// Independence detection, incremental solving, lazy widening and conflicts, and
    /// a lower bound first (docs/engine.md); with a solver process, the classic loop.
    #[default]
    Default,
    /// The paper's loop: one new formula per Delta, for any solver.
    Classic,
}

crate::names::named!(Engine, "engine", [
    Engine::Default => "default",
        "Independence detection, incremental solving, lazy widening and conflicts, and a lower bound first (docs/engine.md); with a solver process, the classic loop",
    Engine::Classic => "classic", "The paper's loop: one new formula per Delta, for any solver",
]);

/// What a search that stopped at a limit had proved and found by then.
#[derive(Debug, Clone)]
pub struct Partial {
    /// The limit, as the search reports it.
    pub reason: String,
    /// The proven lower bound on the optimal sum of costs (on the optimal makespan for
    /// [`Algorithm::Makespan`]): at least xi0 (mu0), more for every Delta answered UNSAT.
    pub lower_bound: u64,
    /// The best plan found, if any, with its sum of costs and makespan.
    pub best: Option<(Vec<Vec<Vertex>>, u64, u64)>,
    /// The iterations answered, in Delta order.
    pub iterations: Vec<Iteration>,
    /// The default engine's counts (`None` for the classic loop).
    pub engine: Option<Stats>,
    /// Which iterations prove the lower bound.
    pub proof: Proof,
    /// The signal (SIGINT, SIGTERM, SIGHUP) that stopped the search, if one did.
    pub signal: Option<i32>,
    /// The incumbent and the bound as they improved ([`Event::Bounds`], as reported).
    pub bounds: Vec<Bound>,
}

impl Partial {
    /// Returns the limit result's plan file ([`plan_file`]): the best plan, or no paths.
    #[must_use]
    pub fn plan(&self, config: &Config, solver: &str) -> Plan {
        let paths = self.best.as_ref().map(|b| b.0.clone()).unwrap_or_default();
        let status = Status::Limit { reason: self.reason.clone() };
        plan_file(config, solver, paths, status, self.lower_bound, &self.iterations, &self.bounds)
    }
}

/// What can end a search without a plan: a limit (inside the search; [`run`] returns
/// it as [`Error::Stopped`], with what was found by then), a signal, an instance
/// without a plan, a solver that gave no trustworthy answer. The messages are the
/// commands' own: the top layer (the crate's `Error`, which the search does not know)
/// takes each variant as its own kind and picks the exit code.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A limit was reached before an answer: time, `--max-delta`, formula size, or the
    /// incumbent that made the rest of the search moot.
    #[error("limit reached: {0}")]
    Limit(String),
    /// The search stopped at a limit; what it had proved and found by then.
    #[error("limit reached: {}; lower bound {} proven", .0.reason, .0.lower_bound)]
    Stopped(Box<Partial>),
    /// SIGINT, SIGTERM or SIGHUP arrived (the signal number).
    #[error("interrupted by {}", crate::interrupt::name(*.0))]
    Interrupted(i32),
    /// The instance provably has no plan (an unreachable goal, an exhausted
    /// configuration space).
    #[error("no plan exists: {0}")]
    Unsolvable(String),
    /// The SAT solver gave no trustworthy answer (or reached its time limit).
    #[error(transparent)]
    Solver(#[from] SolverError),
    /// A model that satisfies its formula but gives no plan.
    #[error("model gives no plan: {0}")]
    Decode(#[from] DecodeError),
    /// A formula the encoder refuses for a reason other than its size (which is a
    /// [`Error::Limit`]).
    #[error(transparent)]
    Encode(EncodeError),
}

impl From<EncodeError> for Error {
    fn from(e: EncodeError) -> Error {
        match e {
            too_large @ EncodeError::TooLarge { .. } => Error::Limit(too_large.to_string()),
            other => Error::Encode(other),
        }
    }
}

impl From<Unreachable> for Error {
    fn from(e: Unreachable) -> Error {
        Error::Unsolvable(e.to_string())
    }
}

/// The search's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;
