//! `mapf-batch merge`: joins results files (the shards of one list) into one, refusing
//! rows that contradict each other and naming the rows a list expects but no file has.
//!
//! Contradictions, per instance (map, scen, K, model): a plan's sum of costs below a
//! proven lower bound on it; optimal rows that disagree on the optimum; the same for
//! the makespan (the makespan algorithm's lower bound is on the makespan); a plan for an
//! instance another row proved unsolvable. A row given twice with the same answer is
//! kept once; with different answers (two runs of one row) the first file's is kept and
//! a note says so.

use super::error::{BatchError, Result};
use super::results;
use super::row::{Row, Status};
use super::task::{Key, Ladder};
use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The merged rows and what was noticed on the way.
#[derive(Debug, Default)]
pub struct Merged {
    /// The rows: in list order when a list was given (rows it does not name last),
    /// else sorted by key.
    pub rows: Vec<Row>,
    /// Rows given twice, torn lines dropped, rows the list does not name.
    pub notes: Vec<String>,
    /// Rows the list expects and no file has, with the list line that names them.
    pub missing: Vec<String>,
}

/// Returns the rows of `files` (name, rows) merged; `expected` is the list they were
/// run from, if known.
///
/// # Errors
/// The contradictions found (see the module documentation), one sentence each.
pub fn merge(files: Vec<(String, Vec<Row>)>, expected: Option<&[Ladder]>) -> Result<Merged, Vec<String>> {
    let mut merged = Merged::default();
    // One file spelled two ways (`./x.scen`, `x.scen`, `/abs/x.scen`) is one row: every
    // spelling becomes the first one seen, the list's first.
    let mut spellings = Spellings::default();
    for task in expected.into_iter().flatten().flat_map(|l| &l.rungs) {
        spellings.respell(&mut task.key.scen.clone());
        spellings.respell(&mut task.key.map.clone());
    }
    let files: Vec<(String, Vec<Row>)> = files
        .into_iter()
        .map(|(name, mut rows)| {
            for row in &mut rows {
                spellings.respell(&mut row.key.scen);
                spellings.respell(&mut row.key.map);
            }
            (name, rows)
        })
        .collect();
    // Row i of a file is on its line i + 2 (after the header).
    let every: Vec<(Row, String)> = files
        .into_iter()
        .flat_map(|(name, rows)| {
            rows.into_iter().enumerate().map(move |(i, r)| (r, format!("{name}:{}", i + 2)))
        })
        .collect();
    // Every row counts, a key's second row too: two runs of one row can contradict each other.
    let named: Vec<(&Row, &str)> = every.iter().map(|(r, at)| (r, at.as_str())).collect();
    let problems = contradictions(&named);
    if !problems.is_empty() {
        return Err(problems);
    }
    let mut by_key: HashMap<Key, (Row, String)> = HashMap::new();
    for (row, here) in every {
        match by_key.get(&row.key) {
            None => {
                by_key.insert(row.key.clone(), (row, here));
            }
            Some((first, there)) if same_answer(first, &row) => {
                merged.notes.push(format!("{}: given twice ({there}, {here}); kept once", row.key));
            }
            // A solved row is kept over a limit or error row of the same key, whichever
            // file came first: it is the better answer, and no contradiction (checked above).
            Some((first, there))
                if row.outcome.status() == Status::Solved && first.outcome.status() != Status::Solved =>
            {
                merged.notes.push(format!(
                    "{}: given twice with different answers ({there}, {here}); kept {here}'s, the solved one",
                    row.key
                ));
                by_key.insert(row.key.clone(), (row, here));
            }
            Some((_, there)) => merged.notes.push(format!(
                "{}: given twice with different answers ({there}, {here}); kept {there}'s",
                row.key
            )),
        }
    }
    if let Some(ladders) = expected {
        for ladder in ladders {
            for (i, task) in ladder.rungs.iter().enumerate() {
                let Some((row, _)) = by_key.remove(&task.key) else {
                    let after = ladder.rungs.len() - i - 1;
                    let tail = if after > 0 && !ladder.all_rungs {
                        format!(" (and the {after} rung(s) after it)")
                    } else {
                        String::new()
                    };
                    merged.missing.push(format!("{}: {}{tail}", ladder.origin, task.key));
                    if ladder.all_rungs {
                        continue;
                    }
                    break;
                };
                let stop = !ladder.all_rungs && row.outcome.status() != Status::Solved;
                merged.rows.push(row);
                if stop {
                    break;
                }
            }
        }
    }
    let mut rest: Vec<Row> = by_key.into_values().map(|(r, _)| r).collect();
    rest.sort_by(|a, b| a.key.cmp(&b.key));
    if expected.is_some() {
        for r in &rest {
            merged.notes.push(format!("{}: not in the list (kept)", r.key));
        }
    }
    merged.rows.extend(rest);
    Ok(merged)
}

/// Reads the results files at `paths`, merges their rows ([`merge`]) and writes them to
/// `output` (`None`: stdout) as one results file; returns what [`merge`] returns, with a
/// note for each torn last line dropped.
///
/// # Errors
/// [`BatchError::Contradictions`] (nothing is written), a file that cannot be read or is
/// not a results file, or a write error.
pub fn merge_files(paths: &[PathBuf], expected: Option<&[Ladder]>, output: Option<&Path>) -> Result<Merged> {
    let inputs: Vec<&Path> = paths.iter().map(PathBuf::as_path).collect();
    let out = crate::output::Output::open(output, &inputs)?;
    // A batch still running into the output holds its lock: replacing the file would
    // send its next rows to the replaced one.
    let _lock = match output.filter(|p| std::fs::metadata(p).is_ok_and(|m| m.is_file())) {
        Some(p) => {
            let name = p.display().to_string();
            let file = std::fs::File::open(p).map_err(|e| BatchError::io(name.clone(), e))?;
            Some(crate::lock::Lock::try_exclusive(file, p)?.ok_or(BatchError::Locked { path: name })?)
        }
        None => None,
    };
    let mut files = Vec::new();
    let mut notes = Vec::new();
    for path in paths {
        let name = path.display().to_string();
        // An empty file has no header: it is no results file (a shard that never
        // started), not one with no rows.
        if std::fs::metadata(path).is_ok_and(|m| m.is_file() && m.len() == 0) {
            return Err(BatchError::Input(crate::instance::InputError::file(
                &name,
                crate::instance::InputErrorKind::Message(format!(
                    "empty: not a mapf-batch results file (no header line {:?})",
                    super::row::HEADER
                )),
            )));
        }
        let read = results::read(path)?;
        if let Some(bytes) = read.torn {
            notes.push(format!("{name}: dropped a torn last line ({bytes} bytes)"));
        }
        files.push((name, read.rows));
    }
    let mut merged = merge(files, expected).map_err(BatchError::Contradictions)?;
    notes.append(&mut merged.notes);
    merged.notes = notes;
    out.write(|out| out.write_all(results::text(&merged.rows).as_bytes()))?;
    Ok(merged)
}

/// The first spelling seen of each file a key names.
#[derive(Default)]
struct Spellings(HashMap<PathBuf, String>);

impl Spellings {
    /// Replaces `path` by the first spelling seen of the same file (the same canonical
    /// path, or for a file that does not exist, the same path without `.` parts).
    fn respell(&mut self, path: &mut String) {
        if path.is_empty() {
            return;
        }
        let p = Path::new(path.as_str());
        let canonical = std::fs::canonicalize(p).unwrap_or_else(|_| p.components().collect());
        let first = self.0.entry(canonical).or_insert_with(|| path.clone());
        if first != path {
            path.clone_from(first);
        }
    }
}

/// Returns whether two rows give the same answer (status and claims).
fn same_answer(a: &Row, b: &Row) -> bool {
    let (a, b) = (&a.outcome, &b.outcome);
    (a.status, a.sum_of_costs, a.lower_bound, a.makespan)
        == (b.status, b.sum_of_costs, b.lower_bound, b.makespan)
}

/// A row and where it is from, shown as `KEY at FILE:LINE`.
struct Named<'a> {
    row: &'a Row,
    at: &'a str,
}

impl std::ops::Deref for Named<'_> {
    type Target = Row;
    fn deref(&self) -> &Row {
        self.row
    }
}

impl std::fmt::Display for Named<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} at {}", self.row.key, self.at)
    }
}

/// Returns the contradictions among `rows` (each with where it is from, `a.csv:7`), one
/// sentence each naming the rows involved (empty when they agree).
#[must_use]
pub fn contradictions(rows: &[(&Row, &str)]) -> Vec<String> {
    let mut by_instance: BTreeMap<(&str, &str, usize, &str), Vec<Named<'_>>> = BTreeMap::new();
    for &(row, at) in rows {
        let k = &row.key;
        by_instance
            .entry((k.map.as_str(), k.scen.as_str(), k.agents, k.model.as_str()))
            .or_default()
            .push(Named { row, at });
    }
    let mut problems = Vec::new();
    for ((_, scen, agents, _), rs) in by_instance {
        let instance = format!("{scen} K={agents}");
        let planned = |r: &&Named<'_>| matches!(r.outcome.status(), Status::Solved | Status::Limit);
        let makespan_row = |r: &&Named<'_>| r.key.algorithm == "makespan";
        // Sums of costs against the proven bounds on them (every algorithm but makespan's).
        let soc_bound = rs
            .iter()
            .filter(planned)
            .filter(|r| !makespan_row(r))
            .filter_map(|r| r.outcome.lower_bound.map(|b| (b, r)))
            .max_by_key(|x| x.0);
        let soc = rs
            .iter()
            .filter(planned)
            .filter_map(|r| r.outcome.sum_of_costs.map(|c| (c, r)))
            .min_by_key(|x| x.0);
        if let (Some((bound, a)), Some((cost, b))) = (soc_bound, soc) {
            if cost < bound {
                problems.push(format!(
                    "{instance}: sum of costs {cost} ({b}) is below the proven lower bound {bound} ({a})"
                ));
            }
        }
        let span_bound = rs
            .iter()
            .filter(planned)
            .filter(makespan_row)
            .filter_map(|r| r.outcome.lower_bound.map(|b| (b, r)))
            .max_by_key(|x| x.0);
        let span =
            rs.iter().filter(planned).filter_map(|r| r.outcome.makespan.map(|m| (m, r))).min_by_key(|x| x.0);
        if let (Some((bound, a)), Some((m, b))) = (span_bound, span) {
            if m < bound {
                problems.push(format!(
                    "{instance}: makespan {m} ({b}) is below the proven makespan lower bound {bound} ({a})"
                ));
            }
        }
        for (algorithm, what, value) in [
            ("optimal", "optimum", (|r: &Row| r.outcome.sum_of_costs) as fn(&Row) -> Option<u64>),
            ("makespan", "optimal makespan", |r: &Row| r.outcome.makespan),
        ] {
            let optimal: BTreeSet<u64> = rs
                .iter()
                .filter(|r| r.key.algorithm == algorithm && r.outcome.status() == Status::Solved)
                .filter_map(|r| value(r))
                .collect();
            if optimal.len() > 1 {
                let mut line = format!("{instance}: {algorithm} rows disagree on the {what}:");
                for r in
                    rs.iter().filter(|r| r.key.algorithm == algorithm && r.outcome.status() == Status::Solved)
                {
                    let _ = write!(line, " {} ({r});", value(r).unwrap_or_default());
                }
                problems.push(line.trim_end_matches(';').to_owned());
            }
        }
        let unsolvable = rs.iter().find(|r| r.outcome.status() == Status::Unsolvable);
        let plan = rs.iter().find(|r| r.outcome.sum_of_costs.is_some());
        if let (Some(u), Some(p)) = (unsolvable, plan) {
            problems.push(format!("{instance}: {u} says no plan exists, but {p} has one"));
        }
    }
    problems
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::batch::row::Outcome;

    fn row(
        scen: &str,
        k: usize,
        algorithm: &str,
        solver: &str,
        status: Status,
        cost: Option<u64>,
        lb: Option<u64>,
    ) -> Row {
        Row {
            key: Key {
                map: String::new(),
                scen: scen.into(),
                agents: k,
                algorithm: algorithm.into(),
                eps: if algorithm == "bounded" { "0.1".into() } else { String::new() },
                model: "standard".into(),
                solver: solver.into(),
                args: String::new(),
            },
            outcome: Outcome {
                status: Some(status),
                sum_of_costs: cost,
                lower_bound: lb,
                ..Outcome::default()
            },
        }
    }

    #[test]
    fn contradictions_are_refused() {
        let a = row("s", 5, "optimal", "embedded", Status::Solved, Some(50), Some(50));
        let b = row("s", 5, "optimal", "kissat", Status::Solved, Some(51), Some(51));
        let c = row("s", 5, "bounded", "embedded", Status::Solved, Some(49), Some(48));
        let d = row("s", 5, "unbounded", "embedded", Status::Limit, None, Some(52));
        let e = row("s", 6, "optimal", "embedded", Status::Unsolvable, None, None);
        let f = row("s", 6, "unbounded", "embedded", Status::Solved, Some(70), Some(60));
        let two = |x: &Row, y: &Row| contradictions(&[(x, "A:2"), (y, "B:2")]);
        assert!(two(&a, &c).len() == 1, "{:?}", two(&a, &c));
        assert!(two(&a, &b)
            .iter()
            .any(|p| p.contains("disagree on the optimum: 50 (s K=5 optimal embedded at A:2)")));
        assert!(two(&a, &d)[0].contains("below the proven lower bound 52 (s K=5 unbounded embedded at B:2)"));
        assert!(two(&e, &f)[0].contains("says no plan exists"));
        assert!(two(&a, &f).is_empty());
        let files = vec![("A".to_owned(), vec![a.clone()]), ("B".to_owned(), vec![b])];
        assert_eq!(merge(files, None).unwrap_err().len(), 2);
    }

    #[test]
    fn rows_with_one_key_can_contradict_each_other() {
        // Two runs of one optimal row that disagree; and a second run whose cost is below
        // the first's proven bound. Neither is a mere duplicate.
        let a = row("s", 5, "optimal", "embedded", Status::Solved, Some(50), Some(50));
        let b = row("s", 5, "optimal", "embedded", Status::Solved, Some(51), Some(51));
        let problems = merge(vec![("A".into(), vec![a.clone()]), ("B".into(), vec![b])], None).unwrap_err();
        assert!(
            problems.iter().any(|p| p.ends_with("disagree on the optimum: 50 (s K=5 optimal embedded at A:2); 51 (s K=5 optimal embedded at B:2)")),
            "{problems:?}"
        );
        let limit = row("s", 6, "unbounded", "embedded", Status::Limit, None, Some(60));
        let cheap = row("s", 6, "unbounded", "embedded", Status::Solved, Some(59), Some(40));
        let problems = merge(vec![("A".into(), vec![limit, cheap])], None).unwrap_err();
        assert_eq!(problems, ["s K=6: sum of costs 59 (s K=6 unbounded embedded at A:3) is below the proven lower bound 60 (s K=6 unbounded embedded at A:2)"]);
    }

    #[test]
    fn duplicates_are_kept_once() {
        let a = row("s", 5, "optimal", "embedded", Status::Solved, Some(50), Some(50));
        let m = merge(vec![("A".into(), vec![a.clone()]), ("B".into(), vec![a.clone()])], None).unwrap();
        assert_eq!(m.rows, [a]);
        assert!(m.notes[0].contains("given twice"));
    }
}
