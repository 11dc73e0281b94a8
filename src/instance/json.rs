//! The JSON instance format, for arbitrary undirected graphs.
//!
//! ```json
//! { "vertices": 4,
//!   "edges": [[0, 1], [1, 2], [2, 3]],
//!   "agents": [{ "start": 0, "goal": 3 }, { "start": 3, "goal": 1 }] }
//! ```
//!
//! Vertices are `0..vertices`, at most 2^28, and at most 2^20 plus 64 per edge (a
//! vertex costs memory even without edges, so a tiny file must not declare a huge
//! graph); edges are undirected, listed once or twice; self-loops are an error (waiting
//! is always allowed). Unknown fields are an error, so a typo does not silently change
//! the instance. Errors carry line and column; semantic ones also name the JSON path of
//! the value (`agents[2].goal`).

use super::jsonpath::{json_path, locate, Step};
use super::{check_distinct, Agent, InputError, InputErrorKind, Instance, Origin};
use crate::graph::Graph;
use serde::Deserialize;
use std::path::Path;

/// Vertices a graph may have beyond [`VERTICES_PER_EDGE`] per edge.
const MAX_VERTICES_WITHOUT_EDGES: u64 = 1 << 20;
/// Vertices a graph may have per edge (beyond [`MAX_VERTICES_WITHOUT_EDGES`]): enough
/// for a grid converted cell by cell, blocked cells and all.
const VERTICES_PER_EDGE: u64 = 64;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawInstance {
    vertices: u32,
    edges: Vec<(u64, u64)>,
    agents: Vec<RawAgent>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawAgent {
    start: u64,
    goal: u64,
}

/// Reads a JSON instance file, keeping its first `agents` agents (all if `None`).
///
/// # Errors
/// An [`InputError`] naming the file and the defect.
pub fn load(path: &Path, agents: Option<usize>) -> Result<Instance, InputError> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| InputError::file(&name, InputErrorKind::Io(e)))?;
    let mut instance = parse(&text, &name, agents)?;
    instance.origin = Origin::Json { path: path.to_path_buf() };
    Ok(instance)
}

/// Parses a JSON instance from text; `path` names it in errors.
///
/// # Errors
/// An [`InputError`] naming `path` and the defect.
pub fn parse(text: &str, path: &str, agents: Option<usize>) -> Result<Instance, InputError> {
    // A UTF-8 byte-order mark (some Windows editors write one) is not part of the text.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let raw: RawInstance = serde_json::from_str(text).map_err(|e| syntax_error(path, &e))?;
    // Semantic errors name the value's JSON path, and the line and column where it starts.
    let invalid = |steps: &[Step<'_>], message: String| {
        let (line, column) = locate(text, steps).map_or((None, None), |(l, c)| (Some(l), Some(c)));
        let kind = InputErrorKind::Invalid { field: json_path(steps), message };
        InputError { path: path.to_owned(), line, column, kind }
    };
    let n = raw.vertices;
    if n == 0 || n > 1 << 28 {
        return Err(invalid(
            &[Step::Key("vertices")],
            format!("expected between 1 and 2^28 vertices, found {n}"),
        ));
    }
    // The graph takes memory for every vertex, edges or not: a vertex count far beyond
    // what the edges use would make a few bytes of text cost gigabytes.
    let most =
        MAX_VERTICES_WITHOUT_EDGES.saturating_add(VERTICES_PER_EDGE.saturating_mul(raw.edges.len() as u64));
    if u64::from(n) > most {
        return Err(invalid(
            &[Step::Key("vertices")],
            format!(
                "{n} vertices for {} edge{}: expected at most 2^20 vertices plus {VERTICES_PER_EDGE} per edge",
                raw.edges.len(),
                if raw.edges.len() == 1 { "" } else { "s" }
            ),
        ));
    }
    let vertex = |steps: &[Step<'_>], v: u64| -> Result<u32, InputError> {
        if v < u64::from(n) {
            Ok(v as u32)
        } else {
            Err(invalid(steps, format!("vertex {v} out of range 0..{n}")))
        }
    };
    let mut edges = Vec::with_capacity(raw.edges.len());
    for (i, &(u, v)) in raw.edges.iter().enumerate() {
        let edge = [Step::Key("edges"), Step::Index(i)];
        let (u, v) = (
            vertex(&[edge[0], edge[1], Step::Index(0)], u)?,
            vertex(&[edge[0], edge[1], Step::Index(1)], v)?,
        );
        if u == v {
            return Err(invalid(&edge, format!("self-loop at vertex {u} (waiting needs no edge)")));
        }
        edges.push((u, v));
    }
    let k = agents.unwrap_or(raw.agents.len());
    if k > raw.agents.len() {
        return Err(InputError::file(
            path,
            InputErrorKind::TooFewAgents { requested: k, available: raw.agents.len() },
        ));
    }
    if k == 0 {
        return Err(InputError::file(path, InputErrorKind::NoAgents));
    }
    let mut list = Vec::with_capacity(k);
    for (i, a) in raw.agents[..k].iter().enumerate() {
        list.push(Agent {
            start: vertex(&[Step::Key("agents"), Step::Index(i), Step::Key("start")], a.start)?,
            goal: vertex(&[Step::Key("agents"), Step::Index(i), Step::Key("goal")], a.goal)?,
        });
    }
    let graph = Graph::explicit(n, &edges);
    // JSON has no agent lines; name the agent by its index instead.
    check_distinct(path, &graph, &list, |i| i).map_err(|e| match e.kind {
        InputErrorKind::Duplicate { what, at, first_line } => invalid(
            &[Step::Key("agents"), Step::Index(e.line.unwrap_or(0)), Step::Key(what)],
            format!("vertex {at} is also the {what} of agents[{first_line}]"),
        ),
        _ => e,
    })?;
    Ok(Instance { graph, agents: list, origin: Origin::Memory })
}

/// Returns serde_json's message for an error that already carries its line and column:
/// without the " at line L column C" serde_json appends, and with control characters
/// (a newline in an unknown field's name) escaped, so the error stays one line.
/// Returns the [`InputError`] of a serde_json syntax or shape error in file `path`.
pub(crate) fn syntax_error(path: &str, e: &serde_json::Error) -> InputError {
    InputError {
        path: path.to_owned(),
        line: Some(e.line()),
        column: Some(e.column()),
        kind: InputErrorKind::Json(serde_message(e)),
    }
}

pub(crate) fn serde_message(e: &serde_json::Error) -> String {
    let msg = e.to_string();
    let msg = match msg.rfind(" at line ") {
        Some(i) => msg.get(..i).unwrap_or(&msg),
        None => &msg,
    };
    msg.chars().map(|c| if c.is_control() { c.escape_default().to_string() } else { c.to_string() }).collect()
}

/// Returns the instance of a JSON graph given as text (`g.json`), for unit tests.
#[cfg(test)]
#[allow(clippy::unwrap_used)]
pub(crate) fn test_instance(text: &str) -> Instance {
    parse(text, "g.json", None).unwrap()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_a_path_graph() {
        let inst =
            parse(r#"{"vertices":3,"edges":[[0,1],[2,1]],"agents":[{"start":0,"goal":2}]}"#, "g.json", None)
                .unwrap();
        assert_eq!(inst.graph.neighbors(1), &[0, 2]);
        assert_eq!(inst.agents, vec![Agent { start: 0, goal: 2 }]);
    }

    #[test]
    fn reports_syntax_position_and_semantic_path() {
        let e = parse("{\"vertices\":3,\n\"edges\":[[0,1],]}", "g.json", None).unwrap_err();
        assert_eq!(e.line, Some(2));
        let e = parse(r#"{"vertices":3,"edges":[[0,5]],"agents":[]}"#, "g.json", None).unwrap_err();
        assert_eq!(e.to_string(), "g.json:1:27: edges[0][1]: vertex 5 out of range 0..3");
        let e = parse(
            r#"{"vertices":3,"edges":[],"agents":[{"start":0,"goal":1},{"start":2,"goal":1}]}"#,
            "g.json",
            None,
        )
        .unwrap_err();
        assert_eq!(e.to_string(), "g.json:1:75: agents[1].goal: vertex 1 is also the goal of agents[0]");
    }
}
