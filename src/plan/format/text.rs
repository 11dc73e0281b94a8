//! Line-oriented parsing that the text plan readers share (`eecbs`, `lacam`): numbered
//! lines without their CR, a [`Cursor`] over one line (numbers, a numbered head `N:`,
//! cells, a line of cells as places) whose errors name line, column and what was
//! expected, and the check that a format naming grid cells has a grid.

use super::{place_of_cell, Place};
use crate::graph::{Graph, Shape, Vertex};
use crate::instance::{expected, InputError, InputErrorKind, Instance};

/// An [`InputErrorKind::Expected`] whose `found` is a description, not a quote.
pub(super) fn found(expected: &str, found: String) -> InputErrorKind {
    InputErrorKind::Expected { expected: expected.to_owned(), found }
}

pub(super) fn need_grid(path: &str, instance: &Instance, format: &str) -> Result<(), InputError> {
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

/// Returns grid vertex `v` as `(x,y)`, or `(row,col)` if `row_first`; its bare id if it
/// is not a cell of `graph`.
pub(super) fn cell_text(graph: &Graph, v: Vertex, row_first: bool) -> String {
    match graph.cell(v) {
        Some((x, y)) if row_first => format!("({y},{x})"),
        Some((x, y)) => format!("({x},{y})"),
        None => v.to_string(),
    }
}

/// Numbered lines without their CR.
pub(super) fn lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines().enumerate().map(|(i, l)| (i + 1, l.strip_suffix('\r').unwrap_or(l)))
}

/// A position in one line, for parsing with columns in errors.
pub(super) struct Cursor<'a> {
    path: &'a str,
    no: usize,
    line: &'a str,
    /// Byte offset of the next character.
    pub(super) pos: usize,
}

impl<'a> Cursor<'a> {
    pub(super) fn new(path: &'a str, no: usize, line: &'a str) -> Cursor<'a> {
        Cursor { path, no, line, pos: 0 }
    }

    pub(super) fn rest(&self) -> &'a str {
        self.line.get(self.pos..).unwrap_or("")
    }

    pub(super) fn at_end(&self) -> bool {
        self.rest().is_empty()
    }

    pub(super) fn eat(&mut self, s: &str) -> bool {
        let ok = self.rest().starts_with(s);
        if ok {
            self.pos += s.len();
        }
        ok
    }

    /// Skips spaces and tabs; returns how many.
    pub(super) fn ws(&mut self) -> usize {
        let n = self.rest().len() - self.rest().trim_start_matches([' ', '\t']).len();
        self.pos += n;
        n
    }

    pub(super) fn number(&mut self, what: &str) -> Result<u64, InputError> {
        self.ws();
        let digits = self.rest().len() - self.rest().trim_start_matches(|c: char| c.is_ascii_digit()).len();
        let n = self.rest().get(..digits).and_then(|d| d.parse().ok()).ok_or_else(|| self.error(what))?;
        self.pos += digits;
        Ok(n)
    }

    /// Parses the head `N:` of a numbered line, where N must be `index` (the agent, the time
    /// step: lines come in order); `what` names the head in errors.
    pub(super) fn head(&mut self, index: usize, what: &str) -> Result<(), InputError> {
        let at = self.pos;
        if self.number(what)? != index as u64 || !self.eat(":") {
            self.pos = at;
            return Err(self.error(what));
        }
        Ok(())
    }

    /// Parses `(a,b)`.
    pub(super) fn cell(&mut self, what: &str) -> Result<(u64, u64), InputError> {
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

    /// Parses the rest of the line as cells `(a,b)`, each followed by `separator` (the
    /// last one may leave it out); `what` names a cell in errors.
    pub(super) fn cells(&mut self, what: &str, separator: &str) -> Result<Vec<(u64, u64)>, InputError> {
        let mut cells = Vec::new();
        loop {
            self.ws();
            if self.at_end() {
                return Ok(cells);
            }
            cells.push(self.cell(what)?);
            self.ws();
            if !self.eat(separator) && !self.at_end() {
                return Err(self.error(&format!("`{separator}` after a cell")));
            }
        }
    }

    /// Parses the rest of the line as cells of `graph`, as [`Cursor::cells`] does, and
    /// returns their places: cells are `(row,col)` if `row_first`, else `(x,y)`.
    pub(super) fn places(
        &mut self,
        graph: &Graph,
        row_first: bool,
        separator: &str,
    ) -> Result<Vec<Place>, InputError> {
        let what = if row_first { "a cell `(row,col)`" } else { "a cell `(x,y)`" };
        let cells = self.cells(what, separator)?;
        let xy = |(a, b)| if row_first { (b, a) } else { (a, b) };
        Ok(cells.into_iter().map(xy).map(|(x, y)| place_of_cell(graph, x, y)).collect())
    }

    pub(super) fn error(&self, what: &str) -> InputError {
        let column = self.line.get(..self.pos).map_or(1, |s| s.chars().count() + 1);
        let kind =
            if self.at_end() { found(what, "end of line".into()) } else { expected(what, self.rest()) };
        InputError { path: self.path.to_owned(), line: Some(self.no), column: Some(column), kind }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use crate::instance::json as graph_json;
    use crate::plan::format::{eecbs, garble, lacam, test_grid as grid};

    #[test]
    fn grid_formats_need_a_grid() {
        let inst =
            graph_json::test_instance(r#"{"vertices":2,"edges":[[0,1]],"agents":[{"start":0,"goal":1}]}"#);
        let e = eecbs::parse("Agent 0: (0,0)->\n", "p.txt", &inst).unwrap_err();
        assert_eq!(
            e.to_string(),
            "p.txt: EECBS plan files name grid cells, but the instance is a JSON graph (give --map and --scen)"
        );
    }

    #[test]
    fn line_readers_never_panic_on_cut_or_garbled_input() {
        let inst = grid();
        let texts = [
            "Agent 0: (0,0)->(0,1)->(0,2)->(0,3)->\nAgent 1: (2,0)->(2,1)->\n",
            "agents=2\nsolved=1\nsoc=5\nsolution=\n0:(0,0),(0,2),\n1:(1,0),(1,2),\n",
        ];
        // One seed runs on from the first text to the second.
        let mut seed = 7u32;
        for text in texts {
            garble(text, &mut seed, 2000, b"(),:->=\n 0123456789Ax\xc3", |s| {
                let _ = eecbs::parse(s, "p", &inst);
                let _ = lacam::parse(s, "p", &inst);
            });
        }
    }
}
