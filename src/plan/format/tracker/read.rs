//! Reading a MAPF Tracker CSV: the header (columns in any order), the rows for the
//! instance (the others are listed in a note), and line numbers that stay right across
//! CRLF and quoted line breaks. A row's motion strings are `motions`'s to read.

use super::motions::read_motions;
use super::{key, Key, ScenType, COLUMNS, HEADER};
use crate::instance::{expected, InputError, InputErrorKind, Instance};
use crate::plan::format::{assemble, Contents};
use crate::plan::{Claims, Meta, Status};

/// The limit a row without a plan reads as: the format does not say which limit it was.
pub(super) const NO_SOLUTION: &str = "a tracker row with no solution_plan";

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
    let mut lines = Lines::new(text);
    loop {
        match reader.read_record(&mut record) {
            Ok(true) => {}
            Ok(false) => break,
            Err(e) => return Err(csv_error(path, text, &e)),
        }
        let line = record.position().map_or(0, |p| lines.at(p.byte()));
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
    Lines::new(text).at(byte)
}

/// Line numbers of byte positions that only grow, as the records come: each call counts
/// the line breaks since the last one, so a file of n rows costs O(n) in all.
struct Lines<'t> {
    bytes: &'t [u8],
    /// A byte position and the number of `\n` before it.
    seen: (usize, usize),
}

impl<'t> Lines<'t> {
    fn new(text: &'t str) -> Lines<'t> {
        Lines { bytes: text.as_bytes(), seen: (0, 0) }
    }

    /// Returns the line of the record at `byte` (as [`line_at`] says), counting on from
    /// the last call's position when `byte` is past it.
    fn at(&mut self, byte: u64) -> usize {
        let mut start = usize::try_from(byte).unwrap_or(usize::MAX).min(self.bytes.len());
        while self.bytes.get(start).is_some_and(|b| matches!(b, b'\r' | b'\n')) {
            start += 1;
        }
        if start < self.seen.0 {
            self.seen = (0, 0);
        }
        let (from, count) = self.seen;
        let more = self.bytes[from..start].iter().filter(|&&b| b == b'\n').count();
        self.seen = (start, count + more);
        1 + count + more
    }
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
