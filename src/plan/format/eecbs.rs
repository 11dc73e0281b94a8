//! EECBS / CBSH2-RTC path files (`--outputPaths`, `CBS::savePaths` in Jiaoyang-Li/EECBS
//! and Jiaoyang-Li/CBSH2-RTC): one line per agent, numbered from 0 in scen order,
//! `Agent 3: (row,col)->(row,col)->...->`. Cells are **row first**; each path runs to the
//! agent's arrival. The file claims no costs. [`parse`] reads one, [`write`] writes one.
//!
//! Parsing policy: blank lines and CRLF line ends are accepted anywhere, the trailing `->`
//! may be left out, nothing else is guessed; agent lines must come in order from
//! `Agent 0:`. A file with no agent line (what [`write`] writes for a limit result) reads
//! as a limit result without a plan ([`Status::Limit`]; the format holds no bound). The
//! format names grid cells, so it needs a MovingAI instance.

use super::assemble;
use super::text::{cell_text, lines, need_grid, Cursor};
use crate::instance::{InputError, Instance};
use crate::plan::file::PlanFile;
use crate::plan::{Claims, Meta, Plan, Status};
use std::fmt::Write as _;

/// The limit an empty file reads as: the format has no way to say more.
const EMPTY: &str = "an EECBS file with no paths";

/// Parses an EECBS / CBSH2-RTC paths file; `path` names it in errors.
pub(crate) fn parse(text: &str, path: &str, instance: &Instance) -> Result<PlanFile, InputError> {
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
        c.head(agent, &head)?;
        let cells = c.places(&instance.graph, true, "->")?;
        if cells.is_empty() {
            return Err(c.error("a cell `(row,col)` (every path has at least its start)"));
        }
        places.push(cells);
    }
    // What the writer writes for a limit result: no agent lines at all.
    let claims = if places.is_empty() {
        Claims { status: Status::Limit { reason: EMPTY.to_owned() }, ..Claims::default() }
    } else {
        Claims::default()
    };
    Ok(assemble(places, claims, Meta::default()))
}

/// Writes `plan` as an EECBS paths file, as `CBS::savePaths` does: `Agent i:` and the
/// cells `(row,col)->` of the agent's path up to its arrival. A plan without paths (a
/// limit result) gives an empty file. The caller checks that the instance is a grid; a
/// vertex that is not in it (only a plan built by hand has one) is written as its bare id.
pub(crate) fn write(plan: &Plan, instance: &Instance) -> String {
    let mut out = String::new();
    for (i, path) in plan.paths.iter().enumerate() {
        let _ = write!(out, "Agent {i}: ");
        for &v in path {
            let _ = write!(out, "{}->", cell_text(&instance.graph, v, true));
        }
        out.push('\n');
    }
    out
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use crate::plan::file::OffGraphWhy;

    use crate::plan::format::test_grid as grid;

    #[test]
    fn cells_are_row_first() {
        let inst = grid();
        let v = |x, y| inst.graph.vertex_at(x, y).unwrap();
        let text =
            "Agent 0: (0,0)->(0,1)->(0,2)->(0,3)->\r\nAgent 1: (2,0)->(2,1)->(2,2)->(2,3)->(2,3)->\n\n";
        let file = parse(text, "p.txt", &inst).unwrap();
        assert_eq!(
            file.plan.paths,
            vec![vec![v(0, 0), v(1, 0), v(2, 0), v(3, 0)], vec![v(0, 2), v(1, 2), v(2, 2), v(3, 2)]]
        );
        assert_eq!(file.plan.claims, Claims::default());
        // Without the trailing arrow, too.
        assert!(parse("Agent 0: (0,0)->(0,1)", "p.txt", &inst).is_ok());
    }

    #[test]
    fn writes_what_it_reads() {
        let inst = grid();
        let v = |x, y| inst.graph.vertex_at(x, y).unwrap();
        let plan = Plan::new(vec![vec![v(0, 0), v(1, 0), v(2, 0), v(3, 0)], vec![v(0, 2), v(0, 2), v(1, 2)]]);
        let text = write(&plan, &inst);
        assert_eq!(text, "Agent 0: (0,0)->(0,1)->(0,2)->(0,3)->\nAgent 1: (2,0)->(2,0)->(2,1)->\n");
        assert_eq!(parse(&text, "p.txt", &inst).unwrap().plan.paths, plan.paths);
        assert_eq!(write(&Plan::default(), &inst), "");
        // An empty file (a limit result) reads back as one.
        let back = parse("\r\n\n", "p.txt", &inst).unwrap().plan;
        assert_eq!((back.paths.len(), back.claims.status), (0, Status::Limit { reason: EMPTY.into() }));
    }

    #[test]
    fn off_graph_cells_are_kept_for_the_validator() {
        let inst = grid();
        let file =
            parse("Agent 0: (0,0)->(1,0)->\nAgent 1: (2,0)->(1,1)->(1,2)->\n", "p.txt", &inst).unwrap();
        let off = file.off_graph.unwrap();
        assert_eq!((off.agent, off.time, off.place.as_str(), off.why), (1, 1, "(1,1)", OffGraphWhy::Blocked));
    }

    #[test]
    fn errors_name_line_column_and_what_was_expected() {
        let inst = grid();
        let cases = [
            ("Agent 1: (0,0)->\n", "p.txt:1:7: expected `Agent 0:`, found \"1: (0,0)->\""),
            ("Agent 0: (0,0)->\nAgent 1 (2,0)->\n", "p.txt:2:7: expected `Agent 1:`, found \"1 (2,0)->\""),
            ("Agent 0: (0,0)->(0;1)->\n", "p.txt:1:17: expected a cell `(row,col)`, found \"(0;1)->\""),
            ("Agent 0: (0,0)-(0,1)\n", "p.txt:1:15: expected `->` after a cell, found \"-(0,1)\""),
            ("Agent 0: \n", "p.txt:1:10: expected a cell `(row,col)` (every path has at least its start), found end of line"),
            ("Agent 0: (0,99999999999999999999)->\n", "p.txt:1:10: expected a cell `(row,col)`, found \"(0,99999999999999999999)->\""),
        ];
        for (text, want) in cases {
            assert_eq!(parse(text, "p.txt", &inst).unwrap_err().to_string(), want, "{text:?}");
        }
    }
}
