//! The plan file formats, side by side: which there are ([`Format`] to read,
//! [`OutputFormat`] to write), telling them apart ([`Format::detect`]), and [`read`] and
//! [`write()`], which hand a file to its format's module: [`json`] mapf-sat's own plan
//! format (`docs/plan.md`), [`tracker`] the MAPF Tracker's results CSV, `lacam` the
//! result files of LaCAM / LaCAM3 / PIBT2 (which Kei18's mapf-visualizer draws), `eecbs`
//! the path files of EECBS / CBSH2-RTC; `text` is the line parsing the last two share.
//!
//! Also what every reader shares: mapping a file's cells and vertex ids to places and
//! assembling them into a [`PlanFile`], cut before the first position off the graph.
//! Not here: the plan itself ([`crate::plan`]) and its validation ([`crate::validate`]).

mod eecbs;
pub mod json;
mod lacam;
mod text;
pub mod tracker;

use super::file::{OffGraph, OffGraphWhy, PlanFile};
use super::{Claims, Meta, Plan};
use crate::graph::{Graph, Shape, Vertex};
use crate::instance::{InputError, InputErrorKind, Instance};
use std::path::Path;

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

crate::names::named!(Format, "plan format", [
    Format::Auto => "auto",
        "Detect from the first non-blank line: `{` is json, a CSV header with a `map_name` column is tracker, `Agent ` is eecbs, `key=value` is lacam",
    Format::Json => "json", "mapf-sat's plan JSON (`docs/plan.md`)",
    Format::Tracker => "tracker", "MAPF Tracker results CSV: the rows for the given instance",
    Format::Eecbs => "eecbs", "EECBS / CBSH2-RTC `--outputPaths` files: `Agent i: (row,col)->...`",
    Format::Lacam => "lacam", "LaCAM / LaCAM3 / PIBT2 result files: `key=value` lines, then `solution=`",
]);

crate::names::named!(OutputFormat, "plan format", [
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
        OutputFormat::Json => json::write(plan, instance),
        OutputFormat::Tracker => tracker::write(&[tracker::row(plan, instance)?]),
        OutputFormat::Lacam => lacam::write(plan, instance),
        OutputFormat::Eecbs => eecbs::write(plan, instance),
    })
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
        Format::Tracker => tracker::read::parse(text, path, instance),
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

/// Calls `read` with every prefix of `text` (cut at a character boundary), then with
/// `rounds` garbled copies, each one more byte from `alphabet` than the last, picked by a
/// small LCG that advances `seed`: what the readers' never-panics tests feed them.
#[cfg(test)]
pub(crate) fn garble(text: &str, seed: &mut u32, rounds: usize, alphabet: &[u8], mut read: impl FnMut(&str)) {
    for end in 0..=text.len() {
        if text.is_char_boundary(end) {
            read(&text[..end]);
        }
    }
    let mut bytes = text.as_bytes().to_vec();
    for _ in 0..rounds {
        *seed = seed.wrapping_mul(1_103_515_245).wrapping_add(12345);
        let i = (*seed >> 8) as usize % bytes.len();
        bytes[i] = alphabet[(*seed >> 20) as usize % alphabet.len()];
        read(&String::from_utf8_lossy(&bytes));
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use crate::plan::{Algorithm, Status};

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
