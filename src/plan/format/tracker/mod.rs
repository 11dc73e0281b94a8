//! MAPF Tracker results CSV: one row per MovingAI instance with its best known plan and
//! lower bound, as the MAPF Tracker (the community's leaderboard) lists and accepts them.
//!
//! The header is `map_name,scen_type,type_id,agents,lower_cost,solution_cost,solution_plan`.
//! `map_name` is the map's file name without `.map`; `scen_type` (`even` or `random`) and
//! `type_id` (the scen number) come from the scen file's name, `<map>-<even|random>-<N>.scen`
//! ([`key`] refuses any other name rather than guess); `agents` is K. `lower_cost` is a
//! proven lower bound on the sum of costs and `solution_cost` the plan's sum of costs,
//! either may be empty. `solution_plan` holds one motion string per agent, in scen order,
//! separated by newlines inside one quoted field: `u` `d` `l` `r` `w` per time step, up to
//! the agent's arrival.
//!
//! Conventions: the tracker's current docs put (0,0) at the top left with `d` meaning
//! y + 1, as the `.map` and `.scen` files do; older exports used the flipped one (`d` is
//! y - 1). [`write()`] writes the current one. Reading accepts both: it replays the
//! motions from the scen's starts in each, takes the one that reaches every goal on free
//! cells (the current one if both or neither do) and says which in a note.
//!
//! Parsing policy: the header may order the seven columns freely and add others (they
//! are ignored); blank lines and CRLF are accepted; a motion may carry a run-length count
//! (`5w` is `wwwww`). Only rows for the given instance (same map, scen type, id and agent
//! count) are read into plans; the others are listed in a note. A row holds a plan when
//! its `solution_plan` is not empty, or its `solution_cost` is 0 (then every motion string
//! is empty); any other row (a `lower_cost` alone, what [`write()`] writes for a limit
//! result) reads as a limit result without a plan
//! ([`Status::Limit`](crate::plan::Status::Limit)) with that bound.
//!
//! Here: naming an instance ([`key`]), rows, and writing them. Reading is `read`'s (the
//! CSV: header, rows, line numbers) and `motions`'s (a row's motion strings, in either
//! convention).

mod motions;
pub(super) mod read;
#[cfg(test)]
mod tests;

use super::{instance_error, WriteError};
use crate::graph::Shape;
use crate::instance::{InputError, InputErrorKind, Instance, Origin};
use crate::plan::{Algorithm, Plan};
use std::fmt;

/// The header line [`write()`] writes.
pub const HEADER: &str = "map_name,scen_type,type_id,agents,lower_cost,solution_cost,solution_plan";

/// The columns a tracker file must have, in [`HEADER`] order.
const COLUMNS: [&str; 7] =
    ["map_name", "scen_type", "type_id", "agents", "lower_cost", "solution_cost", "solution_plan"];

/// Which of the MovingAI scen sets an instance is from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ScenType {
    /// `<map>-even-<N>.scen`: agents bucketed by distance.
    Even,
    /// `<map>-random-<N>.scen`: agents at random.
    Random,
}

impl ScenType {
    /// Returns the word the tracker (and the scen file's name) uses.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            ScenType::Even => "even",
            ScenType::Random => "random",
        }
    }

    fn from_name(s: &str) -> Option<ScenType> {
        match s {
            "even" => Some(ScenType::Even),
            "random" => Some(ScenType::Random),
            _ => None,
        }
    }
}

/// What names an instance on the tracker.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Key {
    /// The map's file name without `.map`.
    pub map_name: String,
    /// The scen set.
    pub scen_type: ScenType,
    /// The scen number.
    pub type_id: u64,
    /// The number of agents (the first K of the scen).
    pub agents: usize,
}

impl fmt::Display for Key {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = if self.agents == 1 { "" } else { "s" };
        // Escaped: a quoted map_name may hold a line break, and messages are one line.
        let map = self.map_name.escape_debug();
        write!(f, "{map} {} {}, {} agent{s}", self.scen_type.name(), self.type_id, self.agents)
    }
}

/// One row: an instance, its lower bound and its plan.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Row {
    /// The instance.
    pub key: Key,
    /// A proven lower bound on the optimal sum of costs.
    pub lower_cost: Option<u64>,
    /// The plan, if there is one.
    pub solution: Option<Solution>,
}

/// A row's plan.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Solution {
    /// Its sum of costs.
    pub cost: u64,
    /// One motion string per agent (`u d l r w`, current convention).
    pub motions: Vec<String>,
}

impl Row {
    /// Keeps the better of two results for one instance: the higher lower bound and the
    /// cheaper plan (this row's on a tie). Rows for other instances are left alone.
    pub fn merge(&mut self, other: Row) {
        if other.key != self.key {
            return;
        }
        self.lower_cost = self.lower_cost.max(other.lower_cost);
        match (&self.solution, other.solution) {
            (Some(mine), Some(theirs)) if theirs.cost < mine.cost => self.solution = Some(theirs),
            (None, theirs) => self.solution = theirs,
            _ => {}
        }
    }
}

/// Returns the tracker's name for `instance`.
///
/// # Errors
/// An [`InputError`] naming the scen file if its name is not `<map>-<even|random>-<N>.scen`
/// for the instance's map, or naming the instance if it is not a MovingAI one.
pub fn key(instance: &Instance) -> Result<Key, InputError> {
    let (map, scen) = match (&instance.origin, instance.graph.shape()) {
        (Origin::MovingAi { map, scen }, Shape::Grid { .. }) => (map, scen),
        (_, Shape::Explicit { .. }) => return Err(instance_error(
            instance,
            "the MAPF Tracker lists MovingAI instances, but this one is a JSON graph (give --map and --scen)",
        )),
        _ => {
            return Err(instance_error(
                instance,
                "the MAPF Tracker names instances by their scen file, and this one has none",
            ))
        }
    };
    let file_name =
        |p: &std::path::Path| p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let map_file = file_name(map);
    let map_name = map_file.strip_suffix(".map").unwrap_or(&map_file).to_owned();
    let scen_file = file_name(scen);
    let bad_name = |why: String| {
        InputError::file(
            &scen.display().to_string(),
            InputErrorKind::Message(format!(
                "the MAPF Tracker names instances by scen files called <map>-<even|random>-<N>.scen, {why}"
            )),
        )
    };
    let parts = scen_file.strip_suffix(".scen").and_then(|stem| {
        let (rest, id) = stem.rsplit_once('-')?;
        let (prefix, kind) = rest.rsplit_once('-')?;
        let id = id.parse::<u64>().ok().filter(|_| id.bytes().all(|b| b.is_ascii_digit()))?;
        Some((prefix, ScenType::from_name(kind)?, id))
    });
    let Some((prefix, scen_type, type_id)) = parts else {
        return Err(bad_name(format!("but this one is {scen_file:?}")));
    };
    if prefix != map_name {
        return Err(bad_name(format!(
            "and {scen_file:?} names map {prefix:?}, but the map file is {map_file:?}"
        )));
    }
    Ok(Key { map_name, scen_type, type_id, agents: instance.agents.len() })
}

/// Returns `plan`'s row for `instance`: a limit result (no paths) gives a row with its
/// lower bound and no solution. The lower bound is left out if it bounds the makespan
/// (`--algorithm makespan`): the tracker's `lower_cost` bounds the sum of costs; and if
/// the plan was found under the pebble model: the tracker's model is the standard one,
/// whose optimum a pebble bound does not bound (a pebble plan is a standard plan, so the
/// solution stays).
///
/// # Errors
/// [`WriteError::Input`] as [`key`]; [`WriteError::NotAStep`] for a path that jumps (only
/// a plan built by hand has one), which motions cannot say.
pub fn row(plan: &Plan, instance: &Instance) -> Result<Row, WriteError> {
    let key = key(instance)?;
    let lower_cost = plan.claims.lower_bound.filter(|_| {
        plan.claims.algorithm != Some(Algorithm::Makespan)
            && plan.meta.model != Some(crate::model::Model::Pebble)
    });
    if plan.paths.is_empty() {
        return Ok(Row { key, lower_cost, solution: None });
    }
    let graph = &instance.graph;
    let mut motions = Vec::with_capacity(plan.paths.len());
    for (agent, path) in plan.paths.iter().enumerate() {
        let mut s = String::with_capacity(path.len());
        for (t, pair) in path.windows(2).enumerate() {
            let (Some((x0, y0)), Some((x1, y1))) = (graph.cell(pair[0]), graph.cell(pair[1])) else {
                return Err(not_a_step(instance, agent, t, pair[0], pair[1]));
            };
            s.push(match (i64::from(x1) - i64::from(x0), i64::from(y1) - i64::from(y0)) {
                (0, 0) => 'w',
                (1, 0) => 'r',
                (-1, 0) => 'l',
                (0, 1) => 'd',
                (0, -1) => 'u',
                _ => return Err(not_a_step(instance, agent, t, pair[0], pair[1])),
            });
        }
        motions.push(s);
    }
    Ok(Row { key, lower_cost, solution: Some(Solution { cost: plan.sum_of_costs(), motions }) })
}

fn not_a_step(instance: &Instance, agent: usize, t: usize, from: u32, to: u32) -> WriteError {
    WriteError::NotAStep {
        format: "tracker",
        agent,
        time: t + 1,
        from: instance.vertex_name(from),
        to: instance.vertex_name(to),
    }
}

/// Returns `rows` as a tracker CSV: the [`HEADER`] line, then one line per row (the
/// plan's field quoted, as it holds newlines).
#[must_use]
pub fn write(rows: &[Row]) -> String {
    let mut out = csv::WriterBuilder::new().from_writer(Vec::new());
    // Writing to a Vec cannot fail.
    let _ = out.write_record(COLUMNS);
    for r in rows {
        let opt = |v: Option<u64>| v.map(|v| v.to_string()).unwrap_or_default();
        let (cost, plan) = match &r.solution {
            Some(s) => (Some(s.cost), s.motions.join("\n")),
            None => (None, String::new()),
        };
        let _ = out.write_record([
            r.key.map_name.clone(),
            r.key.scen_type.name().to_owned(),
            r.key.type_id.to_string(),
            r.key.agents.to_string(),
            opt(r.lower_cost),
            opt(cost),
            plan,
        ]);
    }
    let bytes = out.into_inner().unwrap_or_default();
    String::from_utf8(bytes).unwrap_or_default()
}

/// Returns whether `line` is a tracker header: a CSV line with a `map_name` column
/// (anywhere, quoted or not).
pub(super) fn is_header(line: &str) -> bool {
    let mut reader = csv::ReaderBuilder::new().has_headers(false).from_reader(line.as_bytes());
    let mut record = csv::StringRecord::new();
    matches!(reader.read_record(&mut record), Ok(true)) && record.iter().any(|f| f.trim() == "map_name")
}
