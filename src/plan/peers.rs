//! Plan files written by other MAPF solvers, for comparing and cross-checking.
//!
//! - **EECBS / CBSH2-RTC** `--outputPaths` (`CBS::savePaths` in Jiaoyang-Li/EECBS and
//!   Jiaoyang-Li/CBSH2-RTC): one line per agent, numbered from 0 in scen order,
//!   `Agent 3: (row,col)->(row,col)->...->`. Cells are **row first**; each path runs to
//!   the agent's arrival. The file claims no costs.
//! - **LaCAM / LaCAM3 / PIBT2** result files (`make_log` in Kei18/lacam3,
//!   `Solver::makeLog` in Kei18/pibt2): `key=value` lines (`agents=`, `solved=`, `soc=`,
//!   `makespan=`, ...), then `solution=` and one line per time step,
//!   `t:(x,y),(x,y),...,` with **x first** and one cell per agent. `soc=` and
//!   `makespan=` become the plan's cost claims.
//!
//! Parsing policy: blank lines and CRLF line ends are accepted anywhere; the trailing
//! `->` (EECBS) or `,` (LaCAM) may be left out; nothing else is guessed. Agent lines
//! must come in order from `Agent 0:`, time lines in order from `0:`, every time line
//! must have as many cells as the first (and as `agents=`, if given), and `solved=0`
//! is an error (the file holds no plan). Keys other than `agents`, `solved`, `soc`,
//! `makespan` and `solver` are ignored. Both formats name grid cells, so they need a
//! MovingAI instance.

use super::{assemble, place_of_cell, Claims, Meta, Place, PlanFile};
use crate::graph::Shape;
use crate::instance::{expected, InputError, InputErrorKind, Instance};

/// Parses an EECBS / CBSH2-RTC paths file; `path` names it in errors.
pub(crate) fn parse_eecbs(text: &str, path: &str, instance: &Instance) -> Result<PlanFile, InputError> {
    need_grid(path, instance, "EECBS")?;
    let mut places = Vec::new();
    for (no, line) in lines(text) {
        if line.trim().is_empty() {
            continue;
        }
        let mut c = Cursor::new(path, no, line);
        let agent = places.len();
        let head = format!("`Agent {agent}:`");
        if !c.eat("Agent") || c.ws() == 0 {
            return Err(c.error(&head));
        }
        let at = c.pos;
        if c.number(&head)? != agent as u64 || !c.eat(":") {
            c.pos = at;
            return Err(c.error(&head));
        }
        let mut cells = Vec::new();
        loop {
            c.ws();
            if c.at_end() {
                break;
            }
            let (row, col) = c.cell("a cell `(row,col)`")?;
            cells.push(place_of_cell(&instance.graph, col, row));
            c.ws();
            if !c.eat("->") && !c.at_end() {
                return Err(c.error("`->` after a cell"));
            }
        }
        if cells.is_empty() {
            return Err(c.error("a cell `(row,col)` (every path has at least its start)"));
        }
        places.push(cells);
    }
    if places.is_empty() {
        return Err(InputError::at(path, 1, expected("a line `Agent 0: (row,col)->...`", "")));
    }
    Ok(assemble(places, Claims::default(), Meta::default()))
}

/// Parses a LaCAM / LaCAM3 / PIBT2 result file; `path` names it in errors.
pub(crate) fn parse_lacam(text: &str, path: &str, instance: &Instance) -> Result<PlanFile, InputError> {
    need_grid(path, instance, "LaCAM")?;
    let mut claims = Claims::default();
    let mut meta = Meta::default();
    let mut agents: Option<(usize, u64)> = None;
    let mut all = lines(text);
    let mut last = 0;
    let mut found_solution = false;
    for (no, line) in all.by_ref() {
        last = no;
        if line.trim().is_empty() {
            continue;
        }
        let Some((key, value)) = line.split_once('=') else {
            return Err(InputError::at(path, no, expected("a `key=value` line or `solution=`", line)));
        };
        let value = value.trim();
        let number = |what: &str| -> Result<u64, InputError> {
            value.parse::<u64>().map_err(|_| {
                let column = key.chars().count() + 2;
                InputError {
                    path: path.to_owned(),
                    line: Some(no),
                    column: Some(column),
                    kind: expected(what, value),
                }
            })
        };
        match key.trim() {
            "solution" if value.is_empty() => {
                found_solution = true;
                break;
            }
            "solution" => return Err(InputError::at(path, no, expected("nothing after `solution=`", value))),
            "agents" => agents = Some((no, number("a number of agents")?)),
            "solved" if value == "1" => {}
            "solved" => {
                return Err(InputError::at(
                    path,
                    no,
                    expected("`solved=1` (the file holds no plan otherwise)", line),
                ))
            }
            "soc" => claims.sum_of_costs = Some(number("a sum of costs")?),
            "makespan" => claims.makespan = Some(number("a makespan")?),
            "solver" => meta.solver = Some(value.to_owned()),
            _ => {}
        }
    }
    if !found_solution {
        return Err(InputError::at(
            path,
            last.max(1),
            found("a `solution=` line (LaCAM leaves it out with --log_short)", "end of file".into()),
        ));
    }
    let mut steps: Vec<Vec<Place>> = Vec::new();
    let mut width: Option<(usize, usize)> = None;
    for (no, line) in all {
        last = no;
        if line.trim().is_empty() {
            continue;
        }
        let mut c = Cursor::new(path, no, line);
        let t = steps.len();
        let head = format!("time step `{t}:`");
        let at = c.pos;
        if c.number(&head)? != t as u64 || !c.eat(":") {
            c.pos = at;
            return Err(c.error(&head));
        }
        let mut config = Vec::new();
        loop {
            c.ws();
            if c.at_end() {
                break;
            }
            let (x, y) = c.cell("a cell `(x,y)`")?;
            config.push(place_of_cell(&instance.graph, x, y));
            c.ws();
            if !c.eat(",") && !c.at_end() {
                return Err(c.error("`,` after a cell"));
            }
        }
        let mismatch = match (width, agents) {
            (Some((w, first)), _) if w != config.len() => Some(format!("{w} cells as on line {first}")),
            (None, Some((a_line, a))) if a != config.len() as u64 => {
                Some(format!("{a} cells, one per agent (`agents={a}` on line {a_line})"))
            }
            (None, _) if config.is_empty() => Some("one cell per agent".to_owned()),
            _ => None,
        };
        if let Some(want) = mismatch {
            let n = config.len();
            return Err(InputError::at(
                path,
                no,
                found(&want, format!("{n} cell{}", if n == 1 { "" } else { "s" })),
            ));
        }
        width.get_or_insert((config.len(), no));
        steps.push(config);
    }
    if steps.is_empty() {
        return Err(InputError::at(
            path,
            last.max(1),
            expected("a time step `0:(x,y),...` after `solution=`", ""),
        ));
    }
    let k = width.map_or(0, |(w, _)| w);
    let mut places: Vec<Vec<Place>> = (0..k).map(|_| Vec::with_capacity(steps.len())).collect();
    for config in steps {
        for (path, place) in places.iter_mut().zip(config) {
            path.push(place);
        }
    }
    Ok(assemble(places, claims, meta))
}

/// An [`InputErrorKind::Expected`] whose `found` is a description, not a quote.
fn found(expected: &str, found: String) -> InputErrorKind {
    InputErrorKind::Expected { expected: expected.to_owned(), found }
}

fn need_grid(path: &str, instance: &Instance, format: &str) -> Result<(), InputError> {
    match instance.graph.shape() {
        Shape::Grid { .. } => Ok(()),
        Shape::Explicit { .. } => Err(InputError::file(
            path,
            InputErrorKind::Message(format!(
                "{format} plan files name grid cells, but the instance is a JSON graph (give --map and --scen)"
            )),
        )),
    }
}

/// Numbered lines without their CR.
fn lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines().enumerate().map(|(i, l)| (i + 1, l.strip_suffix('\r').unwrap_or(l)))
}

/// A position in one line, for parsing with columns in errors.
struct Cursor<'a> {
    path: &'a str,
    no: usize,
    line: &'a str,
    pos: usize,
}

impl<'a> Cursor<'a> {
    fn new(path: &'a str, no: usize, line: &'a str) -> Cursor<'a> {
        Cursor { path, no, line, pos: 0 }
    }

    fn rest(&self) -> &'a str {
        self.line.get(self.pos..).unwrap_or("")
    }

    fn at_end(&self) -> bool {
        self.rest().is_empty()
    }

    fn eat(&mut self, s: &str) -> bool {
        let ok = self.rest().starts_with(s);
        if ok {
            self.pos += s.len();
        }
        ok
    }

    /// Skips spaces and tabs; returns how many.
    fn ws(&mut self) -> usize {
        let n = self.rest().len() - self.rest().trim_start_matches([' ', '\t']).len();
        self.pos += n;
        n
    }

    fn number(&mut self, what: &str) -> Result<u64, InputError> {
        self.ws();
        let digits = self.rest().len() - self.rest().trim_start_matches(|c: char| c.is_ascii_digit()).len();
        let n = self.rest().get(..digits).and_then(|d| d.parse().ok()).ok_or_else(|| self.error(what))?;
        self.pos += digits;
        Ok(n)
    }

    /// Parses `(a,b)`.
    fn cell(&mut self, what: &str) -> Result<(u64, u64), InputError> {
        let start = self.pos;
        let parsed = (|| {
            if !self.eat("(") {
                return None;
            }
            let a = self.number(what).ok()?;
            self.ws();
            if !self.eat(",") {
                return None;
            }
            let b = self.number(what).ok()?;
            self.ws();
            self.eat(")").then_some((a, b))
        })();
        parsed.ok_or_else(|| {
            self.pos = start;
            self.error(what)
        })
    }

    fn error(&self, what: &str) -> InputError {
        let column = self.line.get(..self.pos).map_or(1, |s| s.chars().count() + 1);
        let kind =
            if self.at_end() { found(what, "end of line".into()) } else { expected(what, self.rest()) };
        InputError { path: self.path.to_owned(), line: Some(self.no), column: Some(column), kind }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use crate::instance::json as graph_json;
    use crate::plan::OffGraphWhy;

    use crate::plan::test_grid as grid;

    #[test]
    fn eecbs_cells_are_row_first() {
        let inst = grid();
        let v = |x, y| inst.graph.vertex_at(x, y).unwrap();
        let text =
            "Agent 0: (0,0)->(0,1)->(0,2)->(0,3)->\r\nAgent 1: (2,0)->(2,1)->(2,2)->(2,3)->(2,3)->\n\n";
        let file = parse_eecbs(text, "p.txt", &inst).unwrap();
        assert_eq!(
            file.plan.paths,
            vec![vec![v(0, 0), v(1, 0), v(2, 0), v(3, 0)], vec![v(0, 2), v(1, 2), v(2, 2), v(3, 2)]]
        );
        assert_eq!(file.plan.claims, Claims::default());
        // Without the trailing arrow, too.
        assert!(parse_eecbs("Agent 0: (0,0)->(0,1)", "p.txt", &inst).is_ok());
    }

    #[test]
    fn lacam_cells_are_x_first_and_claims_are_kept() {
        let inst = grid();
        let v = |x, y| inst.graph.vertex_at(x, y).unwrap();
        let text = "agents=2\nmap_file=m.map\nsolver=planner\nsolved=1\nsoc=5\nmakespan=3\ncheckpoints=-1,\nstarts=(0,0),(0,2),\n\
                    goals=(3,0),(3,2),\nsolution=\n0:(0,0),(0,2),\n1:(1,0),(1,2),\n2:(2,0),(2,2),\n3:(3,0),(2,2),\n";
        let file = parse_lacam(text, "r.txt", &inst).unwrap();
        assert_eq!(
            file.plan.paths,
            vec![vec![v(0, 0), v(1, 0), v(2, 0), v(3, 0)], vec![v(0, 2), v(1, 2), v(2, 2)]]
        );
        assert_eq!((file.plan.claims.sum_of_costs, file.plan.claims.makespan), (Some(5), Some(3)));
        assert_eq!(file.plan.meta.solver.as_deref(), Some("planner"));
    }

    #[test]
    fn off_graph_cells_are_kept_for_the_validator() {
        let inst = grid();
        let file =
            parse_eecbs("Agent 0: (0,0)->(1,0)->\nAgent 1: (2,0)->(1,1)->(1,2)->\n", "p.txt", &inst).unwrap();
        let off = file.off_graph.unwrap();
        assert_eq!((off.agent, off.time, off.place.as_str(), off.why), (1, 1, "(1,1)", OffGraphWhy::Blocked));
    }

    #[test]
    fn errors_name_line_column_and_what_was_expected() {
        let inst = grid();
        let eecbs = [
            ("Agent 1: (0,0)->\n", "p.txt:1:7: expected `Agent 0:`, found \"1: (0,0)->\""),
            ("Agent 0: (0,0)->\nAgent 1 (2,0)->\n", "p.txt:2:7: expected `Agent 1:`, found \"1 (2,0)->\""),
            ("Agent 0: (0,0)->(0;1)->\n", "p.txt:1:17: expected a cell `(row,col)`, found \"(0;1)->\""),
            ("Agent 0: (0,0)-(0,1)\n", "p.txt:1:15: expected `->` after a cell, found \"-(0,1)\""),
            ("Agent 0: \n", "p.txt:1:10: expected a cell `(row,col)` (every path has at least its start), found end of line"),
            ("Agent 0: (0,99999999999999999999)->\n", "p.txt:1:10: expected a cell `(row,col)`, found \"(0,99999999999999999999)->\""),
            ("\n\n", "p.txt:1: expected a line `Agent 0: (row,col)->...`, found nothing"),
        ];
        for (text, want) in eecbs {
            assert_eq!(parse_eecbs(text, "p.txt", &inst).unwrap_err().to_string(), want, "{text:?}");
        }
        let lacam = [
            ("agents=2\nsolved=0\nsolution=\n", "r.txt:2: expected `solved=1` (the file holds no plan otherwise), found \"solved=0\""),
            ("agents=2\nsoc=x\n", "r.txt:2:5: expected a sum of costs, found \"x\""),
            ("agents=2\n", "r.txt:1: expected a `solution=` line (LaCAM leaves it out with --log_short), found end of file"),
            ("agents=2\nhello\n", "r.txt:2: expected a `key=value` line or `solution=`, found \"hello\""),
            ("agents=2\nsolution=\n", "r.txt:2: expected a time step `0:(x,y),...` after `solution=`, found nothing"),
            ("agents=2\nsolution=\n0:(0,0),\n", "r.txt:3: expected 2 cells, one per agent (`agents=2` on line 1), found 1 cell"),
            ("solution=\n0:(0,0),(0,2),\n1:(1,0),\n", "r.txt:3: expected 2 cells as on line 2, found 1 cell"),
            ("solution=\n0:(0,0),(0,2),\n2:(1,0),(1,2),\n", "r.txt:3:1: expected time step `1:`, found \"2:(1,0),(1,2),\""),
            ("solution=\n0:(0,0) (0,2),\n", "r.txt:2:9: expected `,` after a cell, found \"(0,2),\""),
        ];
        for (text, want) in lacam {
            assert_eq!(parse_lacam(text, "r.txt", &inst).unwrap_err().to_string(), want, "{text:?}");
        }
    }

    #[test]
    fn peer_formats_need_a_grid() {
        let inst = graph_json::parse(
            r#"{"vertices":2,"edges":[[0,1]],"agents":[{"start":0,"goal":1}]}"#,
            "g.json",
            None,
        )
        .unwrap();
        let e = parse_eecbs("Agent 0: (0,0)->\n", "p.txt", &inst).unwrap_err();
        assert_eq!(
            e.to_string(),
            "p.txt: EECBS plan files name grid cells, but the instance is a JSON graph (give --map and --scen)"
        );
    }

    #[test]
    fn never_panics_on_cut_or_garbled_input() {
        let inst = grid();
        let texts = [
            "Agent 0: (0,0)->(0,1)->(0,2)->(0,3)->\nAgent 1: (2,0)->(2,1)->\n",
            "agents=2\nsolved=1\nsoc=5\nsolution=\n0:(0,0),(0,2),\n1:(1,0),(1,2),\n",
        ];
        let mut seed = 7u32;
        for text in texts {
            for end in 0..=text.len() {
                let _ = parse_eecbs(&text[..end], "p", &inst);
                let _ = parse_lacam(&text[..end], "p", &inst);
            }
            let mut bytes = text.as_bytes().to_vec();
            for _ in 0..2000 {
                seed = seed.wrapping_mul(1_103_515_245).wrapping_add(12345);
                let i = (seed >> 8) as usize % bytes.len();
                bytes[i] = b"(),:->=\n 0123456789Ax\xc3"[(seed >> 20) as usize % 22];
                let s = String::from_utf8_lossy(&bytes);
                let _ = parse_eecbs(&s, "p", &inst);
                let _ = parse_lacam(&s, "p", &inst);
            }
        }
    }
}
