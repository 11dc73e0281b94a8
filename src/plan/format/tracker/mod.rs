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
//! y - 1). [`write()`] writes the current one. `parse` accepts both: it replays the
//! motions from the scen's starts in each, takes the one that reaches every goal on free
//! cells (the current one if both or neither do) and says which in a note.
//!
//! Parsing policy: the header may order the seven columns freely and add others (they
//! are ignored); blank lines and CRLF are accepted; a motion may carry a run-length count
//! (`5w` is `wwwww`). Only rows for the given instance (same map, scen type, id and agent
//! count) are read into plans; the others are listed in a note. A row holds a plan when
//! its `solution_plan` is not empty, or its `solution_cost` is 0 (then every motion string
//! is empty); any other row (a `lower_cost` alone, what [`write()`] writes for a limit
//! result) reads as a limit result without a plan ([`Status::Limit`]) with that bound.

use super::{assemble, instance_error, place_of_cell, Contents, Place, WriteError};
use crate::graph::Shape;
use crate::instance::{expected, InputError, InputErrorKind, Instance, Origin};
use crate::plan::file::{OffGraphWhy, PlanFile};
use crate::plan::{Algorithm, Claims, Meta, Plan, Status};
use std::fmt;

/// The limit a row without a plan reads as: the format does not say which limit it was.
const NO_SOLUTION: &str = "a tracker row with no solution_plan";

/// The header line [`write()`] writes.
pub const HEADER: &str = "map_name,scen_type,type_id,agents,lower_cost,solution_cost,solution_plan";

/// The columns a tracker file must have, in [`HEADER`] order.
const COLUMNS: [&str; 7] =
    ["map_name", "scen_type", "type_id", "agents", "lower_cost", "solution_cost", "solution_plan"];

/// Longest plan [`parse`] reads, in positions over all agents (a run-length count could
/// otherwise ask for any amount of memory).
const MAX_POSITIONS: usize = 1 << 24;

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

/// The two readings of `u` and `d`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Convention {
    /// (0,0) top left, `d` is y + 1: the tracker's current docs, the `.map` files.
    Current,
    /// `d` is y - 1: older exports.
    Flipped,
}

/// Parses a tracker CSV for `instance`: one plan per row for it; `path` names the file in
/// errors and notes.
pub(crate) fn parse(text: &str, path: &str, instance: &Instance) -> Result<Contents, InputError> {
    let want = key(instance)?;
    let mut reader = csv::ReaderBuilder::new().from_reader(text.as_bytes());
    let header = reader.headers().map_err(|e| csv_error(path, text, &e))?.clone();
    let find = |name: &str| header.iter().position(|h| h.trim() == name);
    let columns: Vec<Option<usize>> = COLUMNS.iter().map(|c| find(c)).collect();
    let missing: Vec<&str> =
        COLUMNS.iter().zip(&columns).filter(|(_, c)| c.is_none()).map(|(n, _)| *n).collect();
    if !missing.is_empty() {
        let first = text.lines().find(|l| !l.trim().is_empty()).unwrap_or("");
        return Err(InputError::at(
            path,
            1,
            expected(&format!("a MAPF Tracker header `{HEADER}` (missing: {})", missing.join(", ")), first),
        ));
    }
    for name in COLUMNS {
        if header.iter().filter(|h| h.trim() == name).count() > 1 {
            return Err(InputError::at(
                path,
                1,
                InputErrorKind::Message(format!("the header names the column `{name}` twice")),
            ));
        }
    }
    // A quote that is never closed runs to the end of the file, which the csv reader
    // takes as one last field: refuse it at the line it opens on.
    if text.matches('"').count() % 2 == 1 {
        let at = text.rfind('"').map_or(0, |i| line_at(text, i as u64));
        return Err(InputError::at(
            path,
            at,
            InputErrorKind::Message("a quoted field that is never closed (an odd number of `\"`)".into()),
        ));
    }
    let col: Vec<usize> = columns.into_iter().flatten().collect();
    let mut contents = Contents { path: path.to_owned(), plans: Vec::new(), notes: Vec::new() };
    let mut others: Vec<(usize, String)> = Vec::new();
    let mut record = csv::StringRecord::new();
    loop {
        match reader.read_record(&mut record) {
            Ok(true) => {}
            Ok(false) => break,
            Err(e) => return Err(csv_error(path, text, &e)),
        }
        let line = record.position().map_or(0, |p| line_at(text, p.byte()));
        let field = |i: usize| record.get(col[i]).unwrap_or("").trim();
        let invalid = |i: usize, message: String| InputError {
            path: path.to_owned(),
            line: Some(line),
            column: None,
            kind: InputErrorKind::Invalid { field: COLUMNS[i].to_owned(), message },
        };
        let number = |i: usize, what: &str| -> Result<Option<u64>, InputError> {
            let s = field(i);
            if s.is_empty() {
                return Ok(None);
            }
            s.parse::<u64>().map(Some).map_err(|_| invalid(i, expected(what, s).to_string()))
        };
        let scen_type = ScenType::from_name(field(1))
            .ok_or_else(|| invalid(1, expected("`even` or `random`", field(1)).to_string()))?;
        let type_id = number(2, "a scen number")?
            .ok_or_else(|| invalid(2, expected("a scen number", "").to_string()))?;
        let agents = number(3, "a number of agents")?
            .ok_or_else(|| invalid(3, expected("a number of agents", "").to_string()))?;
        let lower_cost = number(4, "a lower bound on the sum of costs, or nothing")?;
        let solution_cost = number(5, "a sum of costs, or nothing")?;
        let key = Key {
            map_name: field(0).to_owned(),
            scen_type,
            type_id,
            agents: usize::try_from(agents).unwrap_or(usize::MAX),
        };
        if key != want {
            others.push((line, key.to_string()));
            continue;
        }
        let plan_text = record.get(col[6]).unwrap_or("");
        if plan_text.trim().is_empty() && solution_cost != Some(0) {
            // A proven bound without a plan: a limit result, as mapf-drive's JSON says it.
            let status = Status::Limit { reason: NO_SOLUTION.to_owned() };
            let claims =
                Claims { status, sum_of_costs: solution_cost, lower_bound: lower_cost, ..Claims::default() };
            let mut file = assemble(Vec::new(), claims, Meta::default());
            file.line = Some(line);
            contents.plans.push(file);
            continue;
        }
        // The plan field's first line: the record's, plus the newlines of the fields before it.
        let first_line =
            line + (0..col[6]).filter_map(|i| record.get(i)).map(|f| f.matches('\n').count()).sum::<usize>();
        let (file, note) = read_motions(plan_text, path, first_line, instance)?;
        let mut file = file;
        file.plan.claims =
            Claims { sum_of_costs: solution_cost, lower_bound: lower_cost, ..Claims::default() };
        file.line = Some(line);
        contents.notes.push(format!("{path}:{line}: {note}"));
        contents.plans.push(file);
    }
    if !others.is_empty() {
        let lines: Vec<usize> = others.iter().map(|(l, _)| *l).collect();
        contents.notes.push(format!(
            "{path}: skipped {} row(s) for other instances (line {})",
            others.len(),
            list(&lines)
        ));
    }
    if contents.plans.is_empty() {
        let why = if others.is_empty() {
            "the file has no rows".to_owned()
        } else {
            let shown: Vec<String> = others.iter().take(3).map(|(l, k)| format!("{k} (line {l})")).collect();
            let more = if others.len() > 3 { ", ..." } else { "" };
            format!("it has rows for {}{more}", shown.join(", "))
        };
        return Err(InputError::file(path, InputErrorKind::Message(format!("no row is for {want}: {why}"))));
    }
    Ok(contents)
}

/// Returns `lines` as `2, 5, 7`, the first ten of them.
fn list(lines: &[usize]) -> String {
    let shown: Vec<String> = lines.iter().take(10).map(usize::to_string).collect();
    let more = if lines.len() > 10 { ", ..." } else { "" };
    format!("{}{more}", shown.join(", "))
}

/// Returns the line (from 1) of the record the csv crate places at byte `byte` of `text`.
/// After a CRLF the crate's position is the LF, and its own line count is one too low: the
/// line is the one of the first byte from there that is not a line break.
fn line_at(text: &str, byte: u64) -> usize {
    let bytes = text.as_bytes();
    let mut start = usize::try_from(byte).unwrap_or(usize::MAX).min(bytes.len());
    while bytes.get(start).is_some_and(|b| matches!(b, b'\r' | b'\n')) {
        start += 1;
    }
    1 + bytes.get(..start).map_or(0, |before| before.iter().filter(|&&b| b == b'\n').count())
}

fn csv_error(path: &str, text: &str, e: &csv::Error) -> InputError {
    let line = e.position().map(|p| line_at(text, p.byte()));
    let message = match e.kind() {
        csv::ErrorKind::UnequalLengths { expected_len, len, .. } => {
            format!("expected {expected_len} comma-separated fields as in the header, found {len}")
        }
        _ => format!("not a CSV file: {e}"),
    };
    InputError { path: path.to_owned(), line, column: None, kind: InputErrorKind::Message(message) }
}

/// Reads one row's motion strings (the `solution_plan` field, starting on line
/// `first_line`) into a plan; returns it with a note on the convention it took.
fn read_motions(
    text: &str,
    path: &str,
    first_line: usize,
    instance: &Instance,
) -> Result<(PlanFile, String), InputError> {
    let k = instance.agents.len();
    let mut strings: Vec<&str> = text.split('\n').map(|l| l.strip_suffix('\r').unwrap_or(l)).collect();
    if strings.len() == k + 1 && strings.last().is_some_and(|l| l.trim().is_empty()) {
        strings.pop();
    }
    // Another number of motion strings than agents is a plan with the wrong number of
    // agents (mapf-validate's `invalid: agent count`, exit 1, as in every other format),
    // not a file that cannot be read: the strings are read for the agents there are.
    let count_note =
        (strings.len() != k).then(|| format!("{} motion string(s) for {k} agent(s)", strings.len()));
    let mut motions = Vec::with_capacity(k);
    let mut total = 0usize;
    for (agent, s) in strings.iter().enumerate() {
        let steps = parse_motions(s.trim()).map_err(|found| InputError {
            path: path.to_owned(),
            line: Some(first_line + agent),
            column: None,
            kind: InputErrorKind::Invalid {
                field: "solution_plan".into(),
                message: format!(
                    "agent {agent}: {}",
                    expected("motions u, d, l, r or w, each with an optional count (`5w`)", &found)
                ),
            },
        })?;
        total = total.saturating_add(steps.iter().map(|&(n, _)| n).fold(1usize, usize::saturating_add));
        if total > MAX_POSITIONS {
            return Err(InputError::at(
                path,
                first_line + agent,
                InputErrorKind::Message(format!(
                    "the plan has more than {MAX_POSITIONS} positions in all; mapf-sat reads at most that"
                )),
            ));
        }
        motions.push(steps);
    }
    let extra = motions.len().saturating_sub(k);
    let current = replay(&motions, instance, Convention::Current);
    let flipped = replay(&motions, instance, Convention::Flipped);
    if let Some(note) = count_note {
        // An agent the instance does not have has no start to replay its motions from.
        let mut places = current;
        places.extend((0..extra).map(|_| Vec::new()));
        return Ok((assemble(places, Claims::default(), Meta::default()), note));
    }
    let fits = |places: &[Vec<Place>]| {
        places.iter().zip(&instance.agents).all(|(p, a)| {
            p.iter().all(|x| matches!(x, Place::Vertex(_)))
                && matches!(p.last(), Some(Place::Vertex(v)) if *v == a.goal)
        })
    };
    let has_vertical = motions.iter().flatten().any(|&(_, c)| c == 'u' || c == 'd');
    let (places, note) = match (fits(&current), fits(&flipped)) {
        (true, _) if !has_vertical => (current, "no u or d moves: both conventions read the same".to_owned()),
        (true, false) => (current, "motions read in the current convention ((0,0) top left, d is y+1)".to_owned()),
        (true, true) => (
            current,
            "motions read in the current convention ((0,0) top left, d is y+1); the flipped one reaches every goal too".to_owned(),
        ),
        (false, true) => (
            flipped,
            "motions read in the flipped convention of older exports (d is y-1): only it reaches every goal".to_owned(),
        ),
        (false, false) => (current, "neither convention reaches every goal; motions read in the current one (d is y+1)".to_owned()),
    };
    Ok((assemble(places, Claims::default(), Meta::default()), note))
}

/// Parses one motion string into (count, letter) runs; `Err` holds the rest from the
/// first token that is not a motion.
fn parse_motions(s: &str) -> Result<Vec<(usize, char)>, String> {
    let mut runs = Vec::new();
    let mut rest = s;
    while !rest.is_empty() {
        let digits = rest.len() - rest.trim_start_matches(|c: char| c.is_ascii_digit()).len();
        let (count, after) = rest.split_at(digits);
        let n = if count.is_empty() { Some(1) } else { count.parse::<usize>().ok().filter(|&n| n > 0) };
        let letter = after.chars().next().filter(|c| matches!(c, 'u' | 'd' | 'l' | 'r' | 'w'));
        let (Some(n), Some(letter)) = (n, letter) else { return Err(rest.to_owned()) };
        runs.push((n, letter));
        rest = &after[1..];
    }
    Ok(runs)
}

/// Replays motion runs from the agents' starts; each path stops at its first position
/// off the graph (the rest cannot matter: the plan is cut there).
fn replay(motions: &[Vec<(usize, char)>], instance: &Instance, convention: Convention) -> Vec<Vec<Place>> {
    let graph = &instance.graph;
    let (width, height) = match graph.shape() {
        Shape::Grid { width, height, .. } => (*width, *height),
        Shape::Explicit { .. } => (0, 0),
    };
    let down = if convention == Convention::Current { 1 } else { -1 };
    motions
        .iter()
        .zip(&instance.agents)
        .map(|(runs, agent)| {
            let (x, y) = graph.cell(agent.start).unwrap_or_default();
            let (mut x, mut y) = (i64::from(x), i64::from(y));
            let mut path = vec![Place::Vertex(agent.start)];
            'runs: for &(n, letter) in runs {
                let (dx, dy) = match letter {
                    'u' => (0, -down),
                    'd' => (0, down),
                    'l' => (-1, 0),
                    'r' => (1, 0),
                    _ => (0, 0),
                };
                for _ in 0..n {
                    x += dx;
                    y += dy;
                    let place = match (u64::try_from(x), u64::try_from(y)) {
                        (Ok(cx), Ok(cy)) => place_of_cell(graph, cx, cy),
                        _ => Place::Off(format!("({x},{y})"), OffGraphWhy::Outside { width, height }),
                    };
                    let off = matches!(place, Place::Off(..));
                    path.push(place);
                    if off {
                        break 'runs;
                    }
                }
            }
            path
        })
        .collect()
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use crate::instance::movingai;
    use std::path::PathBuf;

    /// The 4x3 test grid with one wall, loaded as if from `m-random-3.scen`.
    fn inst() -> Instance {
        let mut i = crate::plan::format::test_grid();
        i.origin = Origin::MovingAi {
            map: PathBuf::from("maps/m.map"),
            scen: PathBuf::from("scen/m-random-3.scen"),
        };
        i
    }

    fn plan(i: &Instance) -> Plan {
        let v = |x, y| i.graph.vertex_at(x, y).unwrap();
        // Agent 1 goes round the wall's bottom: right, up is not needed; a wait too.
        Plan::new(vec![
            vec![v(0, 0), v(1, 0), v(2, 0), v(3, 0)],
            vec![v(0, 2), v(0, 2), v(1, 2), v(2, 2), v(3, 2)],
        ])
    }

    #[test]
    fn keys_come_from_the_file_names() {
        let i = inst();
        assert_eq!(key(&i).unwrap().to_string(), "m random 3, 2 agents");
        let named = |map: &str, scen: &str| {
            let mut i = inst();
            i.origin = Origin::MovingAi { map: map.into(), scen: scen.into() };
            key(&i).map(|k| k.to_string()).map_err(|e| e.to_string())
        };
        assert_eq!(named("den520d.map", "x/den520d-even-12.scen"), Ok("den520d even 12, 2 agents".into()));
        assert_eq!(
            named("pillar-4-3.map", "fixtures/pillar-4-3.scen"),
            Err("fixtures/pillar-4-3.scen: the MAPF Tracker names instances by scen files called <map>-<even|random>-<N>.scen, but this one is \"pillar-4-3.scen\"".into())
        );
        assert_eq!(
            named("a.map", "b-random-1.scen"),
            Err("b-random-1.scen: the MAPF Tracker names instances by scen files called <map>-<even|random>-<N>.scen, and \"b-random-1.scen\" names map \"b\", but the map file is \"a.map\"".into())
        );
        assert!(named("m.map", "m-random-x.scen").is_err());
        assert!(named("m.map", "m-random-+1.scen").is_err());
        assert!(named("m.map", "m-odd-1.scen").is_err());
        let g = crate::instance::json::test_instance(
            r#"{"vertices":2,"edges":[[0,1]],"agents":[{"start":0,"goal":1}]}"#,
        );
        assert!(key(&g).unwrap_err().to_string().contains("JSON graph"));
    }

    #[test]
    fn writes_one_quoted_motion_string_per_agent_and_reads_it_back() {
        let i = inst();
        let mut p = plan(&i);
        p.claims.lower_bound = Some(7);
        let text = write(&[row(&p, &i).unwrap()]);
        insta::assert_snapshot!(text, @r#"
        map_name,scen_type,type_id,agents,lower_cost,solution_cost,solution_plan
        m,random,3,2,7,7,"rrr
        wrrr"
        "#);
        let contents = parse(&text, "t.csv", &i).unwrap();
        assert_eq!(contents.plans.len(), 1);
        let back = &contents.plans[0];
        assert_eq!(back.plan.paths, p.paths);
        assert_eq!(
            (back.plan.claims.sum_of_costs, back.plan.claims.lower_bound, back.line),
            (Some(7), Some(7), Some(2))
        );
        assert_eq!(contents.notes, ["t.csv:2: no u or d moves: both conventions read the same"]);
    }

    #[test]
    fn either_convention_is_read_and_named() {
        // Agent 0 from (0,0) to (0,2) passes (0,1): d d in the current convention, u u in the flipped one.
        let i = movingai::from_text(
            "type octile\nheight 3\nwidth 2\nmap\n..\n..\n..\n",
            "m.map",
            "version 1\n0\tm.map\t2\t3\t0\t0\t0\t2\t2\n",
            "s.scen",
            None,
        )
        .unwrap();
        let i =
            Instance { origin: Origin::MovingAi { map: "m.map".into(), scen: "m-even-1.scen".into() }, ..i };
        let v = |x, y| i.graph.vertex_at(x, y).unwrap();
        let down = vec![vec![v(0, 0), v(0, 1), v(0, 2)]];
        for (motions, note) in [
            ("dd", "motions read in the current convention ((0,0) top left, d is y+1)"),
            ("uu", "motions read in the flipped convention of older exports (d is y-1): only it reaches every goal"),
            ("2d", "motions read in the current convention ((0,0) top left, d is y+1)"),
        ] {
            let text = format!("{HEADER}\nm,even,1,1,,2,{motions}\n");
            let c = parse(&text, "t.csv", &i).unwrap();
            assert_eq!(c.plans[0].plan.paths, down, "{motions}");
            assert_eq!(c.notes, [format!("t.csv:2: {note}")]);
        }
        let c = parse(&format!("{HEADER}\nm,even,1,1,,2,rr\n"), "t.csv", &i).unwrap();
        assert_eq!(
            c.notes,
            ["t.csv:2: neither convention reaches every goal; motions read in the current one (d is y+1)"]
        );
        assert!(c.plans[0].off_graph.is_some());
    }

    #[test]
    fn rows_for_other_instances_are_skipped_and_bounds_alone_are_limit_results() {
        let i = inst();
        let text = format!(
            "{HEADER}\nm,random,3,5,,,\nm,random,3,2,7,,\nother,random,3,2,,7,\"rrr\nwrrr\"\nm,random,3,2,,7,\"rrr\r\nwrrr\r\n\"\n"
        );
        let c = parse(&text, "t.csv", &i).unwrap();
        assert_eq!(c.plans.len(), 2);
        // The bound alone: a limit result without a plan, as mapf-drive's JSON says one.
        let bound = &c.plans[0].plan;
        assert_eq!((c.plans[0].line, bound.paths.len(), bound.claims.lower_bound), (Some(3), 0, Some(7)));
        assert_eq!(bound.claims.status, Status::Limit { reason: NO_SOLUTION.into() });
        assert_eq!(c.plans[1].line, Some(6));
        assert_eq!(c.plans[1].plan.paths, plan(&i).paths);
        assert_eq!(c.plans[1].plan.claims.status, Status::Solved);
        assert_eq!(
            c.notes,
            [
                "t.csv:6: no u or d moves: both conventions read the same",
                "t.csv: skipped 2 row(s) for other instances (line 2, 4)",
            ]
        );
    }

    #[test]
    fn another_number_of_motion_strings_is_a_plan_with_that_many_agents() {
        let i = inst();
        let c = parse(&format!("{HEADER}\nm,random,3,2,,7,rrr\n"), "t.csv", &i).unwrap();
        assert_eq!(c.plans[0].plan.paths.len(), 1);
        assert!(c.notes[0].ends_with("1 motion string(s) for 2 agent(s)"), "{:?}", c.notes);
        let c = parse(&format!("{HEADER}\nm,random,3,2,,7,\"rrr\nw\nw\"\n"), "t.csv", &i).unwrap();
        assert_eq!(c.plans[0].plan.paths.len(), 3);
    }

    #[test]
    fn errors_name_the_line_and_what_was_expected() {
        let i = inst();
        let cases = [
            ("map,scen_type\n", "t.csv:1: expected a MAPF Tracker header `map_name,scen_type,type_id,agents,lower_cost,solution_cost,solution_plan` (missing: map_name, type_id, agents, lower_cost, solution_cost, solution_plan), found \"map,scen_type\""),
            ("{HEADER}\nm,rand,3,2,,,\n", "t.csv:2: scen_type: expected `even` or `random`, found \"rand\""),
            ("{HEADER}\nm,random,x,2,,,\n", "t.csv:2: type_id: expected a scen number, found \"x\""),
            ("{HEADER}\nm,random,3,,,,\n", "t.csv:2: agents: expected a number of agents, found nothing"),
            ("{HEADER}\nm,random,3,2,-1,,\n", "t.csv:2: lower_cost: expected a lower bound on the sum of costs, or nothing, found \"-1\""),
            ("{HEADER}\nm,random,3,2,,7\n", "t.csv:2: expected 7 comma-separated fields as in the header, found 6"),
            ("{HEADER}\nm,random,3,2,,7,\"rrr\n", "t.csv:2: a quoted field that is never closed (an odd number of `\"`)"),
            ("map_name,{HEADER}\nm,m,random,3,2,,7,rrr\n", "t.csv:1: the header names the column `map_name` twice"),
            ("{HEADER}\nm,random,3,2,,7,\"rrr\nwrxr\"\n", "t.csv:3: solution_plan: agent 1: expected motions u, d, l, r or w, each with an optional count (`5w`), found \"xr\""),
            ("{HEADER}\nm,random,3,2,,7,\"rrr\nw0r\"\n", "t.csv:3: solution_plan: agent 1: expected motions u, d, l, r or w, each with an optional count (`5w`), found \"0r\""),
            ("{HEADER}\nm,random,3,2,,7,\"99999999999999999999w\n\"\n", "t.csv:2: solution_plan: agent 0: expected motions u, d, l, r or w, each with an optional count (`5w`), found \"99999999999999999999w\""),
            ("{HEADER}\nm,random,3,2,,7,\"16777216w\n\"\n", "t.csv:2: the plan has more than 16777216 positions in all; mapf-sat reads at most that"),
            ("{HEADER}\nm,random,4,2,9,,\n", "t.csv: no row is for m random 3, 2 agents: it has rows for m random 4, 2 agents (line 2)"),
            ("{HEADER}\n", "t.csv: no row is for m random 3, 2 agents: the file has no rows"),
        ];
        for (text, want) in cases {
            let text = text.replace("{HEADER}", HEADER);
            assert_eq!(parse(&text, "t.csv", &i).unwrap_err().to_string(), want, "{text:?}");
        }
    }

    #[test]
    fn crlf_files_name_the_same_lines() {
        let i = inst();
        let lf = format!("{HEADER}\nm,random,3,5,,,\nm,random,3,2,7,7,\"rrr\nwrrr\"\nm,rand,4,2,,,\n");
        let crlf = lf.replace('\n', "\r\n");
        for text in [&lf, &crlf] {
            let e = parse(text, "t.csv", &i).unwrap_err().to_string();
            assert_eq!(e, "t.csv:5: scen_type: expected `even` or `random`, found \"rand\"", "{text:?}");
            let good = text.replace("rand,", "random,");
            let c = parse(&good, "t.csv", &i).unwrap();
            assert_eq!(c.plans[0].line, Some(3), "{text:?}");
            assert_eq!(c.notes.last().unwrap(), "t.csv: skipped 2 row(s) for other instances (line 2, 5)");
            let e = parse(&text.replace(",,,\r\n", ",,\r\n").replace(",,,\n", ",,\n"), "t.csv", &i);
            assert!(
                e.unwrap_err().to_string().starts_with("t.csv:2: expected 7 comma-separated"),
                "{text:?}"
            );
        }
    }

    #[test]
    fn merge_keeps_the_best_bound_and_plan() {
        let i = inst();
        let mut a = row(&plan(&i), &i).unwrap();
        let mut b = a.clone();
        b.lower_cost = Some(6);
        b.solution = None;
        a.merge(b.clone());
        assert_eq!((a.lower_cost, a.solution.as_ref().map(|s| s.cost)), (Some(6), Some(7)));
        b.merge(a.clone());
        assert_eq!(b, a);
    }

    #[test]
    fn limit_results_are_rows_with_a_bound_and_no_plan() {
        let i = inst();
        let mut p = Plan::default();
        p.claims.lower_bound = Some(6);
        let text = write(&[row(&p, &i).unwrap()]);
        assert_eq!(text, format!("{HEADER}\nm,random,3,2,6,,\n"));
        let back = parse(&text, "t.csv", &i).unwrap().only().unwrap().plan;
        assert_eq!((back.paths.len(), back.claims.lower_bound), (0, Some(6)));
        assert!(matches!(back.claims.status, Status::Limit { .. }));
        p.claims.algorithm = Some(crate::plan::Algorithm::Makespan);
        assert_eq!(row(&p, &i).unwrap().lower_cost, None);
        // A pebble bound does not bound the standard optimum the tracker lists.
        p.claims.algorithm = Some(crate::plan::Algorithm::Optimal);
        p.meta.model = Some(crate::model::Model::Pebble);
        assert_eq!(row(&p, &i).unwrap().lower_cost, None);
    }

    #[test]
    fn never_panics_on_cut_or_garbled_input() {
        let i = inst();
        let text = format!("{HEADER}\nm,random,3,2,7,7,\"rrr\nwrrr\"\nm,random,3,5,,,\n");
        for end in 0..=text.len() {
            if text.is_char_boundary(end) {
                let _ = parse(&text[..end], "t", &i);
            }
        }
        let mut bytes = text.as_bytes().to_vec();
        let mut seed = 11u32;
        for _ in 0..3000 {
            seed = seed.wrapping_mul(1_103_515_245).wrapping_add(12345);
            let k = (seed >> 8) as usize % bytes.len();
            bytes[k] = b",\"\n\r 0123456789udlrwx\xc3"[(seed >> 20) as usize % 22];
            let _ = parse(&String::from_utf8_lossy(&bytes), "t", &i);
        }
    }
}
