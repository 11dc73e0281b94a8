//! Reading what a solver printed: the competition `s`/`v` format on stdout, and the
//! result file minisat writes. Both are pure functions on text, so saved outputs read
//! the same as live ones (`mapf-decode` uses them on files).
//!
//! Parsing policy, strict because a misread answer is worse than an error:
//! - Competition format: every non-empty line starts with `c`, `s ` or `v`
//!   (`v` alone is an empty value line). Exactly one `s` line, one of `SATISFIABLE`,
//!   `UNSATISFIABLE`, `UNKNOWN` or `INDETERMINATE`. `v` lines only with SATISFIABLE
//!   (before or after it), their literals ended by a single `0` with nothing after
//!   it. With no `s` line the output has no answer, whatever else it holds (picosat
//!   prints its parse errors on stdout and exits 0), except that a line that is
//!   exactly `c UNKNOWN` means unknown: that is what cadical 1.5.3 prints, exit 0,
//!   when its own time limit hits.
//! - Minisat result file: `SAT` then the literals ended by `0`, or `UNSAT`, or
//!   `INDET`. An empty file is what a killed minisat leaves behind: no status.
//!
//! This module does not know the formula: whether the literals name every variable,
//! and satisfy every clause, is [`super::check`]'s job.

/// What a solver's output says.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Outcome {
    /// Satisfiable, with the model's literals as printed (without the final `0`).
    Sat(Vec<i32>),
    /// Unsatisfiable.
    Unsat,
    /// The solver gave up; the text is what it said (`s UNKNOWN`, `c UNKNOWN`, ...).
    Unknown(String),
}

/// Why an output could not be read as an answer.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum OutputError {
    /// No status line (or an empty minisat result file).
    #[error("no status line")]
    NoStatusLine,
    /// A line that breaks the format.
    #[error("line {line_no}: {reason}: `{line}`")]
    Garbage {
        /// 1-based line number.
        line_no: usize,
        /// The line, cut to 100 characters.
        line: String,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// SATISFIABLE, but the model is missing or cut off.
    #[error("{reason}")]
    IncompleteModel {
        /// What is missing.
        reason: &'static str,
    },
}

/// Collects `v` literals and notices where they end.
#[derive(Default)]
struct Values {
    lits: Vec<i32>,
    lines: usize,
    ended: bool,
}

impl Values {
    /// Adds the whitespace-separated literals of `text`.
    fn add(&mut self, text: &str) -> Result<(), &'static str> {
        self.lines += 1;
        for token in text.split_ascii_whitespace() {
            let lit: i32 = token.parse().map_err(|_| "not a literal")?;
            if self.ended {
                return Err("value after the terminating 0");
            }
            if lit == 0 {
                self.ended = true;
            } else {
                self.lits.push(lit);
            }
        }
        Ok(())
    }

    /// Returns the model, if it was given in full.
    fn finish(self) -> Result<Vec<i32>, OutputError> {
        match (self.lines, self.ended) {
            (0, _) => Err(OutputError::IncompleteModel { reason: "no model (no v lines)" }),
            (_, false) => Err(OutputError::IncompleteModel { reason: "model cut off (no terminating 0)" }),
            (_, true) => Ok(self.lits),
        }
    }
}

fn garbage(line_no: usize, line: &str, reason: &'static str) -> OutputError {
    OutputError::Garbage { line_no, line: line.chars().take(100).collect(), reason }
}

/// Returns the answer in a solver's stdout in the SAT competition format.
///
/// # Errors
/// [`OutputError::NoStatusLine`] without an `s` line (and no `c UNKNOWN`),
/// [`OutputError::Garbage`] for a second `s` line, or a line outside the format in an
/// output that has an `s` line,
/// [`OutputError::IncompleteModel`] for SATISFIABLE without a `0`-terminated model.
pub fn parse_competition(text: &str) -> Result<Outcome, OutputError> {
    #[derive(Clone, Copy, PartialEq)]
    enum Status {
        Sat,
        Unsat,
        Unknown,
    }
    let mut status: Option<(Status, &str)> = None;
    let mut values = Values::default();
    let mut first_v_line = 0;
    let mut c_unknown = false;
    // The first line outside the format; reported only if there is a status line.
    let mut stray: Option<OutputError> = None;
    for (i, raw) in text.split('\n').enumerate() {
        let line_no = i + 1;
        let line = raw.strip_suffix('\r').unwrap_or(raw);
        if line.is_empty() {
            continue;
        }
        if line.starts_with('c') {
            c_unknown |= line.trim_end() == "c UNKNOWN";
        } else if let Some(rest) = line.strip_prefix("s ") {
            let word = rest.trim();
            let s = match word {
                "SATISFIABLE" => Status::Sat,
                "UNSATISFIABLE" => Status::Unsat,
                "UNKNOWN" | "INDETERMINATE" => Status::Unknown,
                _ => return Err(garbage(line_no, line, "unknown status")),
            };
            if status.is_some() {
                return Err(garbage(line_no, line, "second status line"));
            }
            status = Some((s, word));
        } else if let Some(rest) = line.strip_prefix('v') {
            if !(rest.is_empty() || rest.starts_with(' ')) {
                stray.get_or_insert_with(|| garbage(line_no, line, "not a c, s or v line"));
                continue;
            }
            if first_v_line == 0 {
                first_v_line = line_no;
            }
            if let Err(reason) = values.add(rest) {
                stray.get_or_insert_with(|| garbage(line_no, line, reason));
            }
        } else {
            stray.get_or_insert_with(|| garbage(line_no, line, "not a c, s or v line"));
        }
    }
    let clean = stray.is_none();
    if let (Some(e), Some(_)) = (stray, status) {
        return Err(e);
    }
    match status {
        Some((Status::Sat, _)) => values.finish().map(Outcome::Sat),
        Some((_, _)) if values.lines > 0 => {
            let line = text.split('\n').nth(first_v_line - 1).unwrap_or_default();
            Err(garbage(first_v_line, line, "v line without SATISFIABLE"))
        }
        Some((Status::Unsat, _)) => Ok(Outcome::Unsat),
        Some((Status::Unknown, word)) => Ok(Outcome::Unknown(format!("s {word}"))),
        None if c_unknown && clean && values.lines == 0 => Ok(Outcome::Unknown("c UNKNOWN".into())),
        None => Err(OutputError::NoStatusLine),
    }
}

/// Returns the answer in a minisat result file (`minisat IN OUT` writes `OUT`).
///
/// # Errors
/// [`OutputError::NoStatusLine`] for an empty file, [`OutputError::Garbage`] for an
/// unknown first line or a bad literal, [`OutputError::IncompleteModel`] for `SAT`
/// without a `0`-terminated model.
pub fn parse_minisat_result(text: &str) -> Result<Outcome, OutputError> {
    let mut lines = text.split('\n').enumerate().map(|(i, l)| (i + 1, l.strip_suffix('\r').unwrap_or(l)));
    let Some((line_no, first)) = lines.by_ref().find(|(_, l)| !l.trim().is_empty()) else {
        return Err(OutputError::NoStatusLine);
    };
    let rest: Vec<(usize, &str)> = lines.filter(|(_, l)| !l.trim().is_empty()).collect();
    match first.trim() {
        "SAT" => {
            let mut values = Values::default();
            for (line_no, line) in rest {
                values.add(line).map_err(|reason| garbage(line_no, line, reason))?;
            }
            values.finish().map(Outcome::Sat)
        }
        "UNSAT" | "INDET" if !rest.is_empty() => Err(garbage(rest[0].0, rest[0].1, "text after the status")),
        "UNSAT" => Ok(Outcome::Unsat),
        "INDET" => Ok(Outcome::Unknown("INDET".into())),
        _ => Err(garbage(line_no, first, "expected SAT, UNSAT or INDET")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn competition_multi_line_model() {
        let text = "c hi\ns SATISFIABLE\nv 1 -2\nv 3\nv -4 0\n";
        assert_eq!(parse_competition(text), Ok(Outcome::Sat(vec![1, -2, 3, -4])));
    }

    #[test]
    fn competition_rejects() {
        assert_eq!(parse_competition("c only\n"), Err(OutputError::NoStatusLine));
        assert_eq!(parse_competition("c UNKNOWN\n"), Ok(Outcome::Unknown("c UNKNOWN".into())));
        assert!(matches!(
            parse_competition("s SATISFIABLE\nv 1 -2\n"),
            Err(OutputError::IncompleteModel { .. })
        ));
        assert!(matches!(parse_competition("s SATISFIABLE\n"), Err(OutputError::IncompleteModel { .. })));
        assert!(matches!(
            parse_competition("s SATISFIABLE\nv 1 x 0\n"),
            Err(OutputError::Garbage { line_no: 2, .. })
        ));
        assert!(matches!(parse_competition("s SATISFIABLE\nv 1 0 2\n"), Err(OutputError::Garbage { .. })));
        assert!(matches!(parse_competition("s MAYBE\n"), Err(OutputError::Garbage { .. })));
        assert!(matches!(parse_competition("hello\ns UNSATISFIABLE\n"), Err(OutputError::Garbage { .. })));
        assert_eq!(parse_competition("f.cnf:2: expected number\n"), Err(OutputError::NoStatusLine));
        assert!(matches!(
            parse_competition("s UNSATISFIABLE\ns UNSATISFIABLE\n"),
            Err(OutputError::Garbage { line_no: 2, .. })
        ));
        assert!(matches!(
            parse_competition("s UNSATISFIABLE\nv 1 0\n"),
            Err(OutputError::Garbage { line_no: 2, .. })
        ));
    }

    #[test]
    fn minisat_result() {
        assert_eq!(parse_minisat_result("SAT\n1 -2 0\n"), Ok(Outcome::Sat(vec![1, -2])));
        assert_eq!(parse_minisat_result("UNSAT\n"), Ok(Outcome::Unsat));
        assert_eq!(parse_minisat_result("INDET\n"), Ok(Outcome::Unknown("INDET".into())));
        assert_eq!(parse_minisat_result(""), Err(OutputError::NoStatusLine));
        assert!(matches!(parse_minisat_result("SAT\n1 -2\n"), Err(OutputError::IncompleteModel { .. })));
        assert!(matches!(parse_minisat_result("s SATISFIABLE\n"), Err(OutputError::Garbage { .. })));
    }
}
