//! LaCAM / LaCAM3 / PIBT2 result files (`make_log` in Kei18/lacam3, `Solver::makeLog` in
//! Kei18/pibt2), which Kei18/mapf-visualizer draws: `key=value` lines (`agents=`,
//! `map_file=`, `solver=`, `solved=`, `soc=`, `makespan=`, `starts=`, `goals=`, ...),
//! then `solution=` and one line per time step, `t:(x,y),(x,y),...,` with **x first**
//! and one cell per agent. [`parse`] reads one, [`write`] writes one.
//!
//! Parsing policy: blank lines and CRLF line ends are accepted anywhere, the trailing
//! `,` may be left out, nothing else is guessed. Time lines must come in order from
//! `0:`, every time line must have as many cells as the first (and as `agents=`, if
//! given). `soc=`, `makespan=` and `soc_lb=` become the plan's cost and lower bound
//! claims and `solver=` its solver; a key given twice is refused; `starts=` and
//! `goals=` must be the instance's agents' cells and `map_file=` must name the
//! instance's map file (its file name), so a file for another instance is refused, not
//! checked against this one; other keys are ignored. `solved=0` reads as a limit
//! result ([`Status::Limit`]): its lower bound, and no paths unless time lines follow
//! (with `solved=0` the `solution=` line may be left out). The format names grid cells,
//! so it needs a MovingAI instance.

use super::text::{cell_text, found, lines, need_grid, Cursor};
use super::{assemble, place_of_cell, Place};
use crate::instance::{expected, InputError, InputErrorKind, Instance, Origin};
use crate::plan::file::PlanFile;
use crate::plan::{Algorithm, Claims, Meta, Plan, Status};
use std::fmt::Write as _;

/// The limit a `solved=0` file reads as: the format does not say which limit it was.
const NOT_SOLVED: &str = "a LaCAM file with solved=0";

/// Parses a LaCAM / LaCAM3 / PIBT2 result file; `path` names it in errors.
pub(crate) fn parse(text: &str, path: &str, instance: &Instance) -> Result<PlanFile, InputError> {
    need_grid(path, instance, "LaCAM")?;
    let mut claims = Claims::default();
    let mut meta = Meta::default();
    let mut agents: Option<(usize, u64)> = None;
    let mut all = lines(text);
    let mut last = 0;
    let mut found_solution = false;
    let mut seen: Vec<(String, usize)> = Vec::new();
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
        if let Some((_, first)) = seen.iter().find(|(k, _)| k == key.trim()) {
            return Err(InputError::at(
                path,
                no,
                InputErrorKind::Message(format!(
                    "`{}=` is given twice (first on line {first})",
                    key.trim().escape_debug()
                )),
            ));
        }
        seen.push((key.trim().to_owned(), no));
        match key.trim() {
            "starts" | "goals" => check_cells(path, no, line, key, instance)?,
            "map_file" => check_map_file(path, no, value, instance)?,
            "solution" if value.is_empty() => {
                found_solution = true;
                break;
            }
            "solution" => return Err(InputError::at(path, no, expected("nothing after `solution=`", value))),
            "agents" => agents = Some((no, number("a number of agents")?)),
            "solved" if value == "1" => {}
            "solved" if value == "0" => claims.status = Status::Limit { reason: NOT_SOLVED.to_owned() },
            "solved" => return Err(InputError::at(path, no, expected("`solved=1` or `solved=0`", line))),
            "soc" => claims.sum_of_costs = Some(number("a sum of costs")?),
            "soc_lb" => claims.lower_bound = Some(number("a lower bound on the sum of costs")?),
            "makespan" => claims.makespan = Some(number("a makespan")?),
            "solver" => meta.solver = Some(value.to_owned()),
            _ => {}
        }
    }
    let limit = claims.status != Status::Solved;
    if !found_solution && limit {
        return Ok(assemble(Vec::new(), claims, meta));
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
        c.head(t, &head)?;
        let config = c.places(&instance.graph, false, ",")?;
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
    if steps.is_empty() && limit {
        return Ok(assemble(Vec::new(), claims, meta));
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

/// Checks a `starts=` or `goals=` line against the instance's agents.
fn check_cells(path: &str, no: usize, line: &str, key: &str, instance: &Instance) -> Result<(), InputError> {
    let mut c = Cursor::new(path, no, line);
    c.pos = key.len() + 1;
    let cells = c.cells("a cell `(x,y)`", ",")?;
    let goals = key.trim() == "goals";
    let what = if goals { "goal" } else { "start" };
    if cells.len() != instance.agents.len() {
        return Err(InputError::at(
            path,
            no,
            InputErrorKind::Message(format!(
                "`{}=` names {} {what}s, but the instance has {} agents: the file is for another instance",
                key.trim(),
                cells.len(),
                instance.agents.len()
            )),
        ));
    }
    for (a, (&(x, y), agent)) in cells.iter().zip(&instance.agents).enumerate() {
        let want = if goals { agent.goal } else { agent.start };
        if !matches!(place_of_cell(&instance.graph, x, y), Place::Vertex(v) if v == want) {
            return Err(InputError::at(
                path,
                no,
                InputErrorKind::Message(format!(
                    "`{}=` gives agent {a} the {what} ({x},{y}), which is not the instance's: the file is for another instance",
                    key.trim()
                )),
            ));
        }
    }
    Ok(())
}

/// Checks a `map_file=` value against the instance's map file, by file name.
fn check_map_file(path: &str, no: usize, value: &str, instance: &Instance) -> Result<(), InputError> {
    let name = |p: &std::path::Path| p.file_name().map(|n| n.to_string_lossy().into_owned());
    if let Origin::MovingAi { map, .. } = &instance.origin {
        if name(std::path::Path::new(value)) != name(map) {
            return Err(InputError::at(
                path,
                no,
                // The value is the file's: escaped, so a control character cannot break
                // or forge the message line.
                InputErrorKind::Message(format!(
                    "`map_file={}`, but the instance's map is {}: the file is for another instance",
                    value.escape_debug(),
                    map.display()
                )),
            ));
        }
    }
    Ok(())
}

/// Writes `plan` as a LaCAM result file, with the keys LaCAM3 writes that apply:
/// `agents`, `map_file` (the map's file name), `solver` (the plan's, else `mapf-sat`),
/// `solved`, `soc`, `soc_lb` (the plan's lower bound, unless it bounds the makespan),
/// `makespan`, `comp_time` (milliseconds of encoding and solving, if the plan lists its
/// iterations), `starts`, `goals`, then `solution=` and one line per time step from 0 to
/// the makespan. A plan without paths (a limit result) is written `solved=0` with an
/// empty solution. The caller checks that the instance is a grid.
pub(crate) fn write(plan: &Plan, instance: &Instance) -> String {
    let graph = &instance.graph;
    let mut out = String::new();
    let _ = writeln!(out, "agents={}", instance.agents.len());
    if let Origin::MovingAi { map, .. } = &instance.origin {
        let name = map.file_name().map_or_else(|| map.display().to_string(), |n| n.to_string_lossy().into());
        let _ = writeln!(out, "map_file={name}");
    }
    let solver = plan.meta.solver.as_deref().unwrap_or("mapf-sat").replace(['\n', '\r'], " ");
    let _ = writeln!(out, "solver={solver}");
    let solved = !plan.paths.is_empty();
    let _ = writeln!(out, "solved={}", u8::from(solved));
    if solved {
        let _ = writeln!(out, "soc={}", plan.sum_of_costs());
    }
    if let Some(lb) = plan.claims.lower_bound.filter(|_| plan.claims.algorithm != Some(Algorithm::Makespan)) {
        let _ = writeln!(out, "soc_lb={lb}");
    }
    if solved {
        let _ = writeln!(out, "makespan={}", plan.makespan());
    }
    if !plan.meta.iterations.is_empty() {
        let seconds: f64 = plan.meta.iterations.iter().map(|it| it.encode_seconds + it.solve_seconds).sum();
        let _ = writeln!(out, "comp_time={:.0}", seconds * 1000.0);
    }
    for (key, of) in [("starts", true), ("goals", false)] {
        out.push_str(key);
        out.push('=');
        for a in &instance.agents {
            let _ = write!(out, "{},", cell_text(graph, if of { a.start } else { a.goal }, false));
        }
        out.push('\n');
    }
    out.push_str("solution=\n");
    if solved {
        for t in 0..=plan.makespan() as usize {
            let _ = write!(out, "{t}:");
            for agent in 0..plan.num_agents() {
                let cell =
                    plan.position(agent, t).map_or_else(|| "?".to_owned(), |v| cell_text(graph, v, false));
                let _ = write!(out, "{cell},");
            }
            out.push('\n');
        }
    }
    out
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use crate::plan::Iteration;

    use crate::plan::format::test_grid as grid;

    #[test]
    fn cells_are_x_first_and_claims_are_kept() {
        let inst = grid();
        let v = |x, y| inst.graph.vertex_at(x, y).unwrap();
        let text = "agents=2\nmap_file=m.map\nsolver=planner\nsolved=1\nsoc=5\nmakespan=3\ncheckpoints=-1,\nstarts=(0,0),(0,2),\n\
                    goals=(3,0),(3,2),\nsolution=\n0:(0,0),(0,2),\n1:(1,0),(1,2),\n2:(2,0),(2,2),\n3:(3,0),(2,2),\n";
        let file = parse(text, "r.txt", &inst).unwrap();
        assert_eq!(
            file.plan.paths,
            vec![vec![v(0, 0), v(1, 0), v(2, 0), v(3, 0)], vec![v(0, 2), v(1, 2), v(2, 2)]]
        );
        assert_eq!((file.plan.claims.sum_of_costs, file.plan.claims.makespan), (Some(5), Some(3)));
        assert_eq!(file.plan.meta.solver.as_deref(), Some("planner"));
    }

    #[test]
    fn writes_what_it_reads_and_what_the_visualizer_needs() {
        let inst = grid();
        let v = |x, y| inst.graph.vertex_at(x, y).unwrap();
        let mut plan = Plan::new(vec![
            vec![v(0, 0), v(1, 0), v(2, 0), v(3, 0)],
            vec![v(0, 2), v(1, 2), v(2, 2), v(3, 2)],
        ]);
        plan.claims.lower_bound = Some(6);
        plan.meta.solver = Some("kissat".into());
        plan.meta.iterations.push(Iteration {
            delta: 0,
            mu: 3,
            delta_prime: Some(0),
            variables: 1,
            clauses: 1,
            encode_seconds: 0.004,
            solve_seconds: 0.0015,
            answer: crate::plan::Answer::Sat,
            certified: None,
            certificate: None,
            agents: None,
            calls: None,
            start: None,
        });
        let text = write(&plan, &inst);
        insta::assert_snapshot!(text, @r"
        agents=2
        solver=kissat
        solved=1
        soc=6
        soc_lb=6
        makespan=3
        comp_time=6
        starts=(0,0),(0,2),
        goals=(3,0),(3,2),
        solution=
        0:(0,0),(0,2),
        1:(1,0),(1,2),
        2:(2,0),(2,2),
        3:(3,0),(3,2),
        ");
        let back = parse(&text, "r.txt", &inst).unwrap().plan;
        assert_eq!(back.paths, plan.paths);
        assert_eq!(
            (back.claims.sum_of_costs, back.claims.makespan, back.claims.lower_bound),
            (Some(6), Some(3), Some(6))
        );
        // No plan (a limit result): solved=0, read back as a limit result with its bound.
        let mut limit = Plan::default();
        limit.claims.lower_bound = Some(6);
        let text = write(&limit, &inst);
        assert!(text.contains("solved=0\nsoc_lb=6\n") && text.ends_with("solution=\n"), "{text}");
        let back = parse(&text, "r.txt", &inst).unwrap().plan;
        assert_eq!(back.paths, Vec::<Vec<u32>>::new());
        assert_eq!(back.claims.status, Status::Limit { reason: NOT_SOLVED.into() });
        assert_eq!(back.claims.lower_bound, Some(6));
        // LaCAM's own failures, with --log_short too (no solution= line).
        let short = parse("agents=2\nsolved=0\nsoc_lb=5\n", "r.txt", &inst).unwrap().plan;
        assert_eq!((short.paths.len(), short.claims.lower_bound), (0, Some(5)));
    }

    #[test]
    fn errors_name_line_column_and_what_was_expected() {
        let inst = grid();
        let cases = [
            ("agents=2\nsolved=yes\nsolution=\n", "r.txt:2: expected `solved=1` or `solved=0`, found \"solved=yes\""),
            ("agents=2\nsoc_lb=-3\n", "r.txt:2:8: expected a lower bound on the sum of costs, found \"-3\""),
            ("agents=2\nsoc=x\n", "r.txt:2:5: expected a sum of costs, found \"x\""),
            ("agents=2\n", "r.txt:1: expected a `solution=` line (LaCAM leaves it out with --log_short), found end of file"),
            ("agents=2\nhello\n", "r.txt:2: expected a `key=value` line or `solution=`, found \"hello\""),
            ("agents=2\nsolution=\n", "r.txt:2: expected a time step `0:(x,y),...` after `solution=`, found nothing"),
            ("agents=2\nsolution=\n0:(0,0),\n", "r.txt:3: expected 2 cells, one per agent (`agents=2` on line 1), found 1 cell"),
            ("solution=\n0:(0,0),(0,2),\n1:(1,0),\n", "r.txt:3: expected 2 cells as on line 2, found 1 cell"),
            ("solution=\n0:(0,0),(0,2),\n2:(1,0),(1,2),\n", "r.txt:3:1: expected time step `1:`, found \"2:(1,0),(1,2),\""),
            ("solution=\n0:(0,0) (0,2),\n", "r.txt:2:9: expected `,` after a cell, found \"(0,2),\""),
        ];
        for (text, want) in cases {
            assert_eq!(parse(text, "r.txt", &inst).unwrap_err().to_string(), want, "{text:?}");
        }
    }
}
