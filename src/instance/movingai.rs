//! MovingAI grid benchmarks: `.map` files and the agents of `.scen` files.
//!
//! Parsing policy (see the MovingAI MAPF benchmark pages): a map is the header lines
//! `type T`, `height H`, `width W`, `map`, then H rows of W characters, where `.` `G` `S`
//! are passable and `@` `O` `T` `W` are blocked; any other character is an error. A scen
//! is `version 1` then one agent per line with 9 tab-separated fields
//! `bucket map width height start_x start_y goal_x goal_y length`, x the column and y
//! the row, (0,0) top-left. The 9th field is an octile distance and is ignored: MAPF
//! costs come from 4-connected BFS. CRLF line ends and trailing blank lines are accepted.

use super::{check_distinct, expected, Agent, InputError, InputErrorKind, Instance, Origin};
use crate::graph::{Graph, Vertex};
use std::path::{Path, PathBuf};

/// A parsed map: its size and passability.
#[derive(Debug, Clone)]
pub struct GridMap {
    /// Columns.
    pub width: u32,
    /// Rows.
    pub height: u32,
    /// Row-major passability.
    pub passable: Vec<bool>,
}

/// One scen row.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ScenRow {
    /// 1-based line in the scen file.
    pub line: usize,
    /// The map file the row names.
    pub map: String,
    /// Map width the row states.
    pub width: u64,
    /// Map height the row states.
    pub height: u64,
    /// Start cell (x, y).
    pub start: (u64, u64),
    /// Goal cell (x, y).
    pub goal: (u64, u64),
}

/// Reads a `.map` file and the first `agents` rows of a `.scen` (all rows if `None`)
/// into an instance. Without `map`, the map the scen names is looked up next to the
/// scen, then in a sibling `maps/` folder (the MovingAI download layout).
///
/// # Errors
/// An [`InputError`] naming the file and line of the first defect.
pub fn load(map: Option<&Path>, scen: &Path, agents: Option<usize>) -> Result<Instance, InputError> {
    let scen_name = scen.display().to_string();
    let scen_text = read(scen)?;
    let rows = parse_scen(&scen_text, &scen_name)?;
    let map_path = match map {
        Some(m) => m.to_path_buf(),
        None => find_map(scen, &scen_name, &rows)?,
    };
    let map_name = map_path.display().to_string();
    let grid = parse_map(&read(&map_path)?, &map_name)?;
    let mut instance = build(&grid, &rows, agents, &scen_name)?;
    instance.origin = Origin::MovingAi { map: map_path, scen: scen.to_path_buf() };
    Ok(instance)
}

fn read(path: &Path) -> Result<String, InputError> {
    std::fs::read_to_string(path)
        .map_err(|e| InputError::file(&path.display().to_string(), InputErrorKind::Io(e)))
}

fn find_map(scen: &Path, scen_name: &str, rows: &[ScenRow]) -> Result<PathBuf, InputError> {
    let Some(first) = rows.first() else {
        return Err(InputError::file(scen_name, InputErrorKind::NoAgents));
    };
    let dir = scen.parent().unwrap_or(Path::new("."));
    let candidates = [dir.join(&first.map), dir.join("..").join("maps").join(&first.map)];
    if let Some(found) = candidates.iter().find(|p| p.is_file()) {
        return Ok(found.clone());
    }
    let tried = candidates.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ");
    Err(InputError::at(scen_name, first.line, InputErrorKind::MapNotFound { name: first.map.clone(), tried }))
}

/// Parses the text of a `.map` file; `path` names it in errors.
///
/// # Errors
/// An [`InputError`] at the first malformed line.
pub fn parse_map(text: &str, path: &str) -> Result<GridMap, InputError> {
    // A UTF-8 byte-order mark (some Windows editors write one) is not part of the text.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.strip_suffix('\r').unwrap_or(l)));
    let mut header = |key: &str| -> Result<(usize, String), InputError> {
        let (no, line) = lines.next().ok_or_else(|| {
            InputError::at(path, text.lines().count() + 1, expected(&format!("`{key}` header line"), ""))
        })?;
        let mut words = line.split_whitespace();
        if words.next() != Some(key) {
            return Err(InputError::at(path, no, expected(&format!("`{key}` header line"), line)));
        }
        let value: Vec<&str> = words.collect();
        Ok((no, value.join(" ")))
    };
    let (no, kind) = header("type")?;
    if kind.is_empty() {
        return Err(InputError::at(path, no, expected("a map type after `type`", "")));
    }
    let (no, h) = header("height")?;
    let height = parse_dim(&h, path, no, "height")?;
    let (no, w) = header("width")?;
    let width = parse_dim(&w, path, no, "width")?;
    let (no, rest) = header("map")?;
    if !rest.is_empty() {
        return Err(InputError::at(path, no, expected("nothing after `map`", &rest)));
    }
    let cells = (width as usize).checked_mul(height as usize).filter(|&c| c <= 1 << 30).ok_or_else(|| {
        InputError::at(path, no, expected("a map of at most 2^30 cells", &format!("{width}x{height}")))
    })?;
    // The rows are in the text: reserve no more than it can hold, whatever the header says.
    let mut passable = Vec::with_capacity(cells.min(text.len()));
    let mut rows = 0usize;
    for (no, line) in lines.by_ref() {
        if rows == height as usize {
            if line.trim().is_empty() {
                continue;
            }
            return Err(InputError::at(
                path,
                no,
                expected(&format!("end of file after {height} map rows"), line),
            ));
        }
        let found = line.chars().count();
        if found != width as usize {
            return Err(InputError::at(path, no, InputErrorKind::RaggedRow { expected: width, found }));
        }
        for (col, ch) in line.chars().enumerate() {
            let free = match ch {
                '.' | 'G' | 'S' => true,
                '@' | 'O' | 'T' | 'W' => false,
                other => {
                    return Err(InputError {
                        path: path.to_owned(),
                        line: Some(no),
                        column: Some(col + 1),
                        kind: InputErrorKind::BadCell(other),
                    })
                }
            };
            passable.push(free);
        }
        rows += 1;
    }
    if rows < height as usize {
        let end = text.lines().count();
        return Err(InputError::at(path, end, InputErrorKind::MissingRows { expected: height, found: rows }));
    }
    Ok(GridMap { width, height, passable })
}

fn parse_dim(value: &str, path: &str, line: usize, what: &str) -> Result<u32, InputError> {
    value
        .parse::<u32>()
        .ok()
        .filter(|&d| d > 0 && d <= 1 << 16)
        .ok_or_else(|| InputError::at(path, line, expected(&format!("a {what} between 1 and 65536"), value)))
}

/// Parses the text of a `.scen` file into its agent rows; `path` names it in errors.
///
/// # Errors
/// An [`InputError`] at the first malformed line.
pub fn parse_scen(text: &str, path: &str) -> Result<Vec<ScenRow>, InputError> {
    // A UTF-8 byte-order mark (some Windows editors write one) is not part of the text.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.strip_suffix('\r').unwrap_or(l)));
    match lines.next() {
        Some((_, l))
            if l.split_whitespace().collect::<Vec<_>>() == ["version", "1"]
                || l.split_whitespace().collect::<Vec<_>>() == ["version", "1.0"] => {}
        Some((no, l)) => return Err(InputError::at(path, no, expected("`version 1`", l))),
        None => return Err(InputError::at(path, 1, expected("`version 1`", ""))),
    }
    let mut rows = Vec::new();
    for (no, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split('\t').collect();
        if fields.len() != 9 {
            let kind = InputErrorKind::Expected {
                expected: "9 tab-separated fields".into(),
                found: fields.len().to_string(),
            };
            return Err(InputError::at(path, no, kind));
        }
        let num = |i: usize, what: &str| -> Result<u64, InputError> {
            let f = fields[i].trim();
            f.parse::<u64>().map_err(|_| InputError {
                path: path.to_owned(),
                line: Some(no),
                column: Some(fields[..i].iter().map(|s| s.len() + 1).sum::<usize>() + 1),
                kind: expected(&format!("a non-negative integer {what} (field {})", i + 1), f),
            })
        };
        num(0, "bucket")?;
        let map = fields[1].trim().to_owned();
        if map.is_empty() {
            return Err(InputError::at(path, no, expected("a map file name (field 2)", "")));
        }
        let row = ScenRow {
            line: no,
            map,
            width: num(2, "map width")?,
            height: num(3, "map height")?,
            start: (num(4, "start x")?, num(5, "start y")?),
            goal: (num(6, "goal x")?, num(7, "goal y")?),
        };
        let len = fields[8].trim();
        if len.parse::<f64>().map_or(true, |d| !d.is_finite() || d < 0.0) {
            return Err(InputError::at(path, no, expected("a non-negative distance (field 9)", len)));
        }
        if let Some(first) = rows.first().map(|r: &ScenRow| &r.map) {
            if *first != row.map {
                return Err(InputError::at(
                    path,
                    no,
                    InputErrorKind::MapName { expected: first.clone(), found: row.map },
                ));
            }
        }
        rows.push(row);
    }
    if rows.is_empty() {
        return Err(InputError::file(path, InputErrorKind::NoAgents));
    }
    Ok(rows)
}

/// Builds the instance of the first `agents` scen rows on `map`.
///
/// # Errors
/// An [`InputError`] at the scen line of the first bad agent.
pub fn build(
    map: &GridMap,
    rows: &[ScenRow],
    agents: Option<usize>,
    scen_path: &str,
) -> Result<Instance, InputError> {
    let k = agents.unwrap_or(rows.len());
    if k > rows.len() {
        return Err(InputError::file(
            scen_path,
            InputErrorKind::TooFewAgents { requested: k, available: rows.len() },
        ));
    }
    if k == 0 {
        return Err(InputError::file(scen_path, InputErrorKind::NoAgents));
    }
    let graph = Graph::grid(map.width, map.height, map.passable.clone());
    let mut list = Vec::with_capacity(k);
    for row in &rows[..k] {
        if (row.width, row.height) != (u64::from(map.width), u64::from(map.height)) {
            return Err(InputError::at(
                scen_path,
                row.line,
                InputErrorKind::MapSize {
                    scen_width: row.width,
                    scen_height: row.height,
                    width: map.width,
                    height: map.height,
                },
            ));
        }
        let cell = |what: &'static str, (x, y): (u64, u64)| -> Result<Vertex, InputError> {
            if x >= u64::from(map.width) || y >= u64::from(map.height) {
                return Err(InputError::at(
                    scen_path,
                    row.line,
                    InputErrorKind::Outside { what, x, y, width: map.width, height: map.height },
                ));
            }
            graph.vertex_at(x as u32, y as u32).ok_or_else(|| {
                InputError::at(
                    scen_path,
                    row.line,
                    InputErrorKind::Blocked { what, at: format!("({x},{y})") },
                )
            })
        };
        list.push(Agent { start: cell("start", row.start)?, goal: cell("goal", row.goal)? });
    }
    check_distinct(scen_path, &graph, &list, |i| rows[i].line)?;
    Ok(Instance { graph, agents: list, origin: Origin::Memory })
}

/// Parses a map and a scen given as text (tests, fuzzing): the first `agents` rows.
///
/// # Errors
/// An [`InputError`] naming `map_path` or `scen_path`.
pub fn from_text(
    map_text: &str,
    map_path: &str,
    scen_text: &str,
    scen_path: &str,
    agents: Option<usize>,
) -> Result<Instance, InputError> {
    let grid = parse_map(map_text, map_path)?;
    let rows = parse_scen(scen_text, scen_path)?;
    build(&grid, &rows, agents, scen_path)
}

#[cfg(test)]
mod tests {
    use super::*;

    const MAP: &str = "type octile\nheight 2\nwidth 3\nmap\n..@\nG.S\n";

    #[test]
    fn parses_map_cells() {
        let m = parse_map(MAP, "m.map").unwrap();
        assert_eq!((m.width, m.height), (3, 2));
        assert_eq!(m.passable, vec![true, true, false, true, true, true]);
    }

    #[test]
    fn ragged_row_names_line() {
        let e = parse_map("type octile\nheight 2\nwidth 3\nmap\n...\n..\n", "m.map").unwrap_err();
        assert_eq!(e.to_string(), "m.map:6: map row has 2 cells, expected 3 (the header's width)");
    }

    #[test]
    fn blocked_start_names_scen_line() {
        let scen = "version 1\n0\tm.map\t3\t2\t2\t0\t0\t0\t2\n";
        let e = from_text(MAP, "m.map", scen, "s.scen", None).unwrap_err();
        assert_eq!(e.to_string(), "s.scen:2: start (2,0) is a blocked cell");
    }
}
