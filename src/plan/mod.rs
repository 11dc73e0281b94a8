//! Plans: agents' paths over time, their costs, and the files they travel in.
//!
//! A [`Plan`] holds one path per agent (vertex ids, one per time step from 0 to the
//! agent's arrival, after which it stays put), what the plan claims about itself
//! ([`Claims`]: costs, lower bound, algorithm, eps) and how it was found ([`Meta`]).
//! One module per file format reads it and writes it: [`json`] mapf-sat's own plan format
//! (`docs/plan.md`), [`tracker`] the MAPF Tracker's results CSV, `lacam` the result files
//! of LaCAM / LaCAM3 / PIBT2 (which Kei18's mapf-visualizer draws), `eecbs` the path
//! files of EECBS / CBSH2-RTC. [`read`] picks the reader ([`Format`]) and [`write()`] the
//! writer ([`OutputFormat`]).
//!
//! Reading does not validate, it only maps cells to vertices and keeps what the file
//! claims; [`crate::validate`] judges. A position that is not a vertex of the instance
//! (a blocked cell, a cell outside the map, an unknown vertex id) is not a read error
//! but a violation: a [`PlanFile`] keeps the plan up to the first such position and
//! names it as an [`OffGraph`], so the validator can still report violations in time
//! order.

mod eecbs;
pub mod json;
mod lacam;
mod text;
pub mod tracker;

pub use crate::algorithm::{Algorithm, Eps, ParseEpsError};
use crate::graph::{Graph, Shape, Vertex};
use crate::instance::{InputError, InputErrorKind, Instance};
use crate::model::Model;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::Path;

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
        json::write(self, instance)
    }

    /// Reads a mapf-sat plan file for `instance`; `path` names it in errors.
    ///
    /// # Errors
    /// An [`InputError`] with line and column for malformed JSON, a field of the wrong
    /// type, a `start`/`goal` that is not the instance's, or a position that is not a
    /// vertex of the instance (use [`read`] to get such a plan for validation instead).
    pub fn from_json(text: &str, path: &str, instance: &Instance) -> Result<Plan, InputError> {
        let file = json::parse(text, path, instance)?;
        match file.off_graph {
            None => Ok(file.plan),
            Some(off) => Err(json::off_graph_error(text, path, &off)),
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

/// The plan file formats [`read`] understands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Format {
    /// Detect from the first non-blank line: `{` is json, a CSV header with a
    /// `map_name` column is tracker, `Agent ` is eecbs, `key=value` is lacam.
    #[default]
    Auto,
    /// mapf-sat's plan JSON (`docs/plan.md`).
    Json,
    /// MAPF Tracker results CSV: the rows for the given instance.
    Tracker,
    /// EECBS / CBSH2-RTC `--outputPaths` files: `Agent i: (row,col)->...`.
    Eecbs,
    /// LaCAM / LaCAM3 / PIBT2 result files: `key=value` lines, then `solution=`.
    Lacam,
}

crate::named!(Format, "plan format", [
    Format::Auto => "auto",
        "Detect from the first non-blank line: `{` is json, a CSV header with a `map_name` column is tracker, `Agent ` is eecbs, `key=value` is lacam",
    Format::Json => "json", "mapf-sat's plan JSON (`docs/plan.md`)",
    Format::Tracker => "tracker", "MAPF Tracker results CSV: the rows for the given instance",
    Format::Eecbs => "eecbs", "EECBS / CBSH2-RTC `--outputPaths` files: `Agent i: (row,col)->...`",
    Format::Lacam => "lacam", "LaCAM / LaCAM3 / PIBT2 result files: `key=value` lines, then `solution=`",
]);

crate::named!(OutputFormat, "plan format", [
    OutputFormat::Json => "json", "mapf-sat's plan JSON (`docs/plan.md`), with every claim and iteration",
    OutputFormat::Tracker => "tracker", "MAPF Tracker results CSV: a header and the instance's row",
    OutputFormat::Lacam => "lacam", "LaCAM result file, which Kei18's mapf-visualizer opens",
    OutputFormat::Eecbs => "eecbs", "EECBS / CBSH2-RTC `--outputPaths` file",
]);

impl Format {
    /// Returns the format of `text` by its first non-blank line, `None` if it is none of
    /// the known ones.
    #[must_use]
    pub fn detect(text: &str) -> Option<Format> {
        let first = text.lines().map(str::trim).find(|l| !l.is_empty())?;
        if first.starts_with('{') {
            Some(Format::Json)
        } else if tracker::is_header(first) {
            Some(Format::Tracker)
        } else if first.starts_with("Agent ") {
            Some(Format::Eecbs)
        } else if first.contains('=') {
            Some(Format::Lacam)
        } else {
            None
        }
    }
}

/// The plan file formats [`write()`] writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum OutputFormat {
    /// mapf-sat's plan JSON (`docs/plan.md`), with every claim and iteration.
    #[default]
    Json,
    /// MAPF Tracker results CSV: a header and the instance's row.
    Tracker,
    /// LaCAM result file, which Kei18's mapf-visualizer opens.
    Lacam,
    /// EECBS / CBSH2-RTC `--outputPaths` file.
    Eecbs,
}

impl OutputFormat {
    /// Returns the file extension of the format's files: `json`, `csv` (tracker), `txt`
    /// (lacam, eecbs).
    #[must_use]
    pub fn extension(self) -> &'static str {
        match self {
            OutputFormat::Json => "json",
            OutputFormat::Tracker => "csv",
            OutputFormat::Lacam | OutputFormat::Eecbs => "txt",
        }
    }
}

impl From<OutputFormat> for Format {
    fn from(f: OutputFormat) -> Format {
        match f {
            OutputFormat::Json => Format::Json,
            OutputFormat::Tracker => Format::Tracker,
            OutputFormat::Lacam => Format::Lacam,
            OutputFormat::Eecbs => Format::Eecbs,
        }
    }
}

/// Why a plan cannot be written in a format.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum WriteError {
    /// The instance is not what the format names: a JSON graph for a format of grid
    /// cells, or (tracker) a scen file not named `<map>-<even|random>-<N>.scen`.
    #[error(transparent)]
    Input(#[from] InputError),
    /// A path that jumps, which a format of motions cannot say (only a plan built by
    /// hand has one).
    #[error("{format} plans are motions, but agent {agent} moves from {from} at t={} to {to} at t={time}, not one step", .time.saturating_sub(1))]
    NotAStep {
        /// The format.
        format: &'static str,
        /// The agent.
        agent: usize,
        /// The time it arrives at `to`.
        time: usize,
        /// Where it was before.
        from: String,
        /// Where it is at `time`.
        to: String,
    },
}

/// Returns whether plans for `instance` can be written as `format`, before any are made
/// (a binary checks this before it searches).
///
/// # Errors
/// [`WriteError::Input`] if the format names grid cells (tracker, lacam, eecbs) and the
/// instance is a JSON graph, or (tracker) the scen file's name is not
/// `<map>-<even|random>-<N>.scen` ([`tracker::key`]).
pub fn writable(instance: &Instance, format: OutputFormat) -> Result<(), WriteError> {
    let name = match format {
        OutputFormat::Json => return Ok(()),
        OutputFormat::Tracker => {
            tracker::key(instance)?;
            return Ok(());
        }
        OutputFormat::Lacam => "LaCAM",
        OutputFormat::Eecbs => "EECBS",
    };
    match instance.graph.shape() {
        Shape::Grid { .. } => Ok(()),
        Shape::Explicit { .. } => Err(WriteError::Input(instance_error(
            instance,
            &format!(
                "{name} plan files name grid cells, but the instance is a JSON graph (write --format json)"
            ),
        ))),
    }
}

/// Returns an error about `instance` as a whole, naming its file.
pub(crate) fn instance_error(instance: &Instance, message: &str) -> InputError {
    let path = match &instance.origin {
        crate::instance::Origin::Json { path } => path.display().to_string(),
        crate::instance::Origin::MovingAi { scen, .. } => scen.display().to_string(),
        crate::instance::Origin::Memory => "<instance>".to_owned(),
    };
    InputError::file(&path, InputErrorKind::Message(message.to_owned()))
}

/// Returns `plan` for `instance` as a file of `format` (`docs/plan.md`).
///
/// # Guarantees
/// [`read`] with the same instance reads the text back into the same paths. A plan with
/// no paths (a limit result) is written as the format's "no plan": a tracker row with the
/// lower bound only, a LaCAM file with `solved=0`, an empty EECBS file.
///
/// # Errors
/// As [`writable`]; [`WriteError::NotAStep`] as [`tracker::row`].
pub fn write(plan: &Plan, instance: &Instance, format: OutputFormat) -> Result<String, WriteError> {
    writable(instance, format)?;
    Ok(match format {
        OutputFormat::Json => plan.to_json(instance),
        OutputFormat::Tracker => tracker::write(&[tracker::row(plan, instance)?]),
        OutputFormat::Lacam => lacam::write(plan, instance),
        OutputFormat::Eecbs => eecbs::write(plan, instance),
    })
}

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

/// What a plan file holds for an instance: one plan, or (a tracker CSV) one per row for
/// the instance, and what the reader wants its user to know.
#[derive(Debug, Clone, PartialEq)]
pub struct Contents {
    /// The file, as errors and notes name it.
    pub path: String,
    /// The plans, in file order; never empty when [`read`] returns them.
    pub plans: Vec<PlanFile>,
    /// Notes for the user: how a tracker row was read, which rows were skipped.
    pub notes: Vec<String>,
}

impl Contents {
    /// Returns the file's one plan.
    ///
    /// # Errors
    /// An [`InputError`] naming the file and the plans' lines if it holds several.
    pub fn only(mut self) -> Result<PlanFile, InputError> {
        if self.plans.len() == 1 {
            if let Some(file) = self.plans.pop() {
                return Ok(file);
            }
        }
        let lines: Vec<String> = self.plans.iter().filter_map(|p| p.line).map(|l| l.to_string()).collect();
        Err(InputError::file(
            &self.path,
            InputErrorKind::Message(format!(
                "{} plans are for this instance (lines {}); expected one",
                self.plans.len(),
                lines.join(", ")
            )),
        ))
    }

    fn one(path: &str, file: PlanFile) -> Contents {
        Contents { path: path.to_owned(), plans: vec![file], notes: Vec::new() }
    }
}

/// Reads a plan file of the given format (detected for [`Format::Auto`]) for
/// `instance`; `path` names it in errors.
///
/// # Errors
/// An [`InputError`] naming the file, line and what was expected; for a tracker CSV, also
/// if no row of it is for `instance`.
pub fn read(text: &str, path: &str, instance: &Instance, format: Format) -> Result<Contents, InputError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let format = match format {
        Format::Auto if text.trim().is_empty() => {
            return Err(InputError::file(
                path,
                InputErrorKind::Message(
                    "the file is empty, so its format cannot be detected (an EECBS file of a run that stopped at a limit is empty: give --format eecbs)".into(),
                ),
            ))
        }
        Format::Auto => Format::detect(text).ok_or_else(|| {
            let (no, line) = text.lines().enumerate().find(|(_, l)| !l.trim().is_empty()).unwrap_or((0, ""));
            InputError::at(
                path,
                no + 1,
                crate::instance::expected(
                    "a plan: mapf-sat JSON (`{`), a MAPF Tracker CSV (a header with `map_name`), EECBS paths (`Agent 0: ...`) or a LaCAM result (`key=value`)",
                    line,
                ),
            )
        })?,
        f => f,
    };
    match format {
        Format::Json | Format::Auto => json::parse(text, path, instance).map(|f| Contents::one(path, f)),
        Format::Tracker => tracker::parse(text, path, instance),
        Format::Eecbs => eecbs::parse(text, path, instance).map(|f| Contents::one(path, f)),
        Format::Lacam => lacam::parse(text, path, instance).map(|f| Contents::one(path, f)),
    }
}

/// Reads the plan file at `path` (`-` for stdin), as [`read`] does.
///
/// # Errors
/// An [`InputError`] if the file cannot be read or is malformed.
pub fn load(path: &Path, instance: &Instance, format: Format) -> Result<Contents, InputError> {
    let (name, text) = load_text(path)?;
    read(&text, &name, instance, format)
}

/// Returns the name messages give a plan file (`<stdin>` for `-`) and its text, for
/// [`read`] (stdin can be read once: a caller that reads the plan twice keeps the text).
///
/// # Errors
/// An [`InputError`] naming the file if it cannot be read.
pub fn load_text(path: &Path) -> Result<(String, String), InputError> {
    Ok(if path.as_os_str() == "-" {
        let mut text = String::new();
        std::io::Read::read_to_string(&mut std::io::stdin(), &mut text)
            .map_err(|e| InputError::file("<stdin>", InputErrorKind::Io(e)))?;
        ("<stdin>".to_owned(), text)
    } else {
        let name = path.display().to_string();
        let text =
            std::fs::read_to_string(path).map_err(|e| InputError::file(&name, InputErrorKind::Io(e)))?;
        (name, text)
    })
}

/// A position as a reader found it.
#[derive(Debug, Clone)]
pub(crate) enum Place {
    Vertex(Vertex),
    Off(String, OffGraphWhy),
}

/// Returns the place of grid cell (x, y); on a non-grid graph, that no cell exists.
pub(crate) fn place_of_cell(graph: &Graph, x: u64, y: u64) -> Place {
    let name = format!("({x},{y})");
    match graph.shape() {
        Shape::Grid { width, height, .. } => {
            if x >= u64::from(*width) || y >= u64::from(*height) {
                return Place::Off(name, OffGraphWhy::Outside { width: *width, height: *height });
            }
            match graph.vertex_at(x as u32, y as u32) {
                Some(v) => Place::Vertex(v),
                None => Place::Off(name, OffGraphWhy::Blocked),
            }
        }
        Shape::Explicit { .. } => {
            Place::Off(name, OffGraphWhy::NoSuchVertex { vertices: graph.num_vertices() })
        }
    }
}

/// Returns the place of vertex id `id`.
pub(crate) fn place_of_id(graph: &Graph, id: u64) -> Place {
    match u32::try_from(id) {
        Ok(v) if (v as usize) < graph.num_vertices() => Place::Vertex(v),
        _ => Place::Off(id.to_string(), OffGraphWhy::NoSuchVertex { vertices: graph.num_vertices() }),
    }
}

/// Builds a [`PlanFile`] from per-agent places, cutting the plan before the first
/// off-graph place.
pub(crate) fn assemble(places: Vec<Vec<Place>>, claims: Claims, meta: Meta) -> PlanFile {
    let first_off = places
        .iter()
        .enumerate()
        .filter_map(|(agent, path)| path.iter().position(|p| matches!(p, Place::Off(..))).map(|t| (t, agent)))
        .min();
    let cut = first_off.map_or(usize::MAX, |(t, _)| t);
    let mut off_graph = None;
    let mut paths = Vec::with_capacity(places.len());
    for (agent, path) in places.into_iter().enumerate() {
        let mut vertices = Vec::with_capacity(path.len().min(cut));
        for (time, place) in path.into_iter().enumerate() {
            match place {
                Place::Vertex(v) if time < cut => vertices.push(v),
                Place::Off(place, why) if first_off == Some((time, agent)) => {
                    off_graph = Some(OffGraph { agent, time, place, why });
                }
                _ => {}
            }
        }
        paths.push(vertices);
    }
    let mut plan = Plan::new(paths);
    plan.claims = claims;
    plan.meta = meta;
    PlanFile { plan, off_graph, line: None }
}

/// The 4x3 grid with one wall and two agents that the readers' unit tests share.
#[cfg(test)]
#[allow(clippy::unwrap_used)]
pub(crate) fn test_grid() -> Instance {
    const MAP: &str = "type octile\nheight 3\nwidth 4\nmap\n....\n.@..\n....\n";
    const SCEN: &str = "version 1\n0\tm.map\t4\t3\t0\t0\t3\t0\t3\n0\tm.map\t4\t3\t0\t2\t3\t2\t3\n";
    crate::instance::movingai::from_text(MAP, "m.map", SCEN, "s.scen", None).unwrap()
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

    #[test]
    fn eps_parses_decimals_exactly() {
        let e: Eps = "0.10".parse().unwrap();
        assert_eq!(e, Eps::new(1, 1).unwrap());
        assert_eq!(e.to_string(), "0.1");
        assert_eq!("2".parse::<Eps>().unwrap().to_string(), "2");
        assert_eq!(".25".parse::<Eps>().unwrap().to_string(), "0.25");
        assert_eq!("0".parse::<Eps>().unwrap().to_string(), "0");
        assert_eq!("1e-3".parse::<Eps>().unwrap().to_string(), "0.001");
        for bad in ["", ".", "-0.1", "1e-3x", "e-3", "0.1.2", " 1", "0.0000000000000000001"] {
            assert!(bad.parse::<Eps>().is_err(), "{bad:?}");
        }
        assert_eq!(Eps::from_f64(0.1), Some(e));
        assert_eq!(Eps::from_f64(1e-7).unwrap().to_string(), "0.0000001");
        assert_eq!(Eps::from_f64(-0.5), None);
        assert_eq!(Eps::from_f64(f64::NAN), None);
    }

    #[test]
    fn eps_bounds_are_exact_where_floats_are_not() {
        // In f64, (1.0 + 0.15) * 100.0 is 114.99999999999999, so a float check rejects 115.
        assert!((1.0 + std::hint::black_box(0.15)) * 100.0 < 115.0);
        let e = Eps::from_f64(0.15).unwrap();
        assert!(e.allows(115, 100) && !e.allows(116, 100));
        assert_eq!(e.max_cost(100), 115);
        let e: Eps = "0.1".parse().unwrap();
        assert!(e.allows(11, 10) && !e.allows(12, 10));
        assert_eq!(e.max_cost(16), 17);
        assert!(Eps::new(0, 0).unwrap().allows(5, 5));
        assert_eq!(Eps::new(u64::MAX, 0).unwrap().max_cost(u64::MAX), u64::MAX);
        assert!(Eps::new(u64::MAX, 0).unwrap().allows(u64::MAX, u64::MAX));
        assert!(!Eps::new(u64::MAX, 18).unwrap().allows(u64::MAX, 1));
    }

    #[test]
    fn detects_formats_by_first_line() {
        assert_eq!(Format::detect("\n  {\"agents\": []}"), Some(Format::Json));
        assert_eq!(Format::detect("Agent 0: (1,1)->\n"), Some(Format::Eecbs));
        assert_eq!(Format::detect("agents=2\nsolution=\n"), Some(Format::Lacam));
        assert_eq!(Format::detect(&format!("{}\n", tracker::HEADER)), Some(Format::Tracker));
        // The tracker's columns in any order, quoted or not.
        assert_eq!(Format::detect("agents,\"map_name\",solution_plan\n"), Some(Format::Tracker));
        assert_eq!(Format::detect("\"map_name\",\"scen_type\"\r\n"), Some(Format::Tracker));
        assert_eq!(Format::detect("map_names,x\n"), None);
        assert_eq!(Format::detect("hello\n"), None);
        assert_eq!(Format::detect(""), None);
    }

    #[test]
    fn every_reader_reads_a_limit_result_as_one() {
        // What each writer writes for a limit result reads back with no paths, the limit
        // status and the bound (where the format holds one), so the verdict is the same.
        let inst = test_grid();
        let mut i = inst.clone();
        i.origin = crate::instance::Origin::MovingAi { map: "m.map".into(), scen: "m-even-1.scen".into() };
        let claims = Claims {
            status: Status::Limit { reason: "time".into() },
            lower_bound: Some(6),
            algorithm: Some(Algorithm::Optimal),
            ..Claims::default()
        };
        let limit = Plan { claims, ..Plan::default() };
        for format in [OutputFormat::Json, OutputFormat::Tracker, OutputFormat::Lacam, OutputFormat::Eecbs] {
            let text = write(&limit, &i, format).unwrap();
            let back = read(&text, "p", &i, format.into()).unwrap().only().unwrap().plan;
            assert!(back.paths.is_empty(), "{format:?}");
            assert!(matches!(back.claims.status, Status::Limit { .. }), "{format:?}");
            let bound = if format == OutputFormat::Eecbs { None } else { Some(6) };
            assert_eq!(back.claims.lower_bound, bound, "{format:?}");
        }
        let e = read("\n", "p.txt", &inst, Format::Auto).unwrap_err().to_string();
        assert!(e.starts_with("p.txt: the file is empty") && e.contains("--format eecbs"), "{e}");
    }

    #[test]
    fn assemble_cuts_before_the_first_off_graph_place() {
        let places = vec![
            vec![Place::Vertex(0), Place::Vertex(1), Place::Off("(9,9)".into(), OffGraphWhy::Blocked)],
            vec![Place::Vertex(5), Place::Off("(8,8)".into(), OffGraphWhy::Blocked), Place::Vertex(6)],
        ];
        let file = assemble(places, Claims::default(), Meta::default());
        assert_eq!(file.plan.paths, vec![vec![0], vec![5]]);
        let off = file.off_graph.unwrap();
        assert_eq!((off.agent, off.time, off.place.as_str()), (1, 1, "(8,8)"));
    }
}
