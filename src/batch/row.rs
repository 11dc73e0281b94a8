//! A results row: a [`Key`] and what its run gave, and its one line in a results file.
//!
//! The columns ([`HEADER`]) are the key's eight, then the answer (status, limit reason,
//! sum of costs, lower bound, certified, makespan), then the measurements (wall seconds,
//! iterations, their encode and solve seconds, the last formula's size, peak memory)
//! and a message. docs/batch.md explains each. A line is read back strictly: a field
//! that does not parse is an error naming the file and line, never a guess.

use super::csvline;
use super::task::Key;
use crate::instance::{InputError, InputErrorKind};
use crate::plan::Iteration;

/// How a row's run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Status {
    /// A plan was found (and `mapf-validate` accepted it).
    Solved,
    /// `mapf-drive` proved that no plan exists (exit 1).
    Unsolvable,
    /// A limit was reached first: time, memory, Delta, formula size (exit 4, or killed
    /// at the wall-clock or memory limit). The row may still hold a lower bound.
    Limit,
    /// `mapf-drive` failed: bad input, a solver crash, a signal, unreadable output.
    Error,
    /// `mapf-validate` rejected the plan: a bug, reported loudly.
    Invalid,
}

impl Status {
    /// Every status, in the order of [`Status::word`]'s table.
    pub const ALL: [Status; 5] =
        [Status::Solved, Status::Unsolvable, Status::Limit, Status::Error, Status::Invalid];

    /// Returns the word of the `status` column.
    #[must_use]
    pub fn word(self) -> &'static str {
        match self {
            Status::Solved => "solved",
            Status::Unsolvable => "unsolvable",
            Status::Limit => "limit",
            Status::Error => "error",
            Status::Invalid => "invalid",
        }
    }
}

/// What one run measured.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Outcome {
    /// How it ended (`None` only in [`Outcome::default`]).
    pub status: Option<Status>,
    /// For [`Status::Limit`]: which limit, as `mapf-drive` or `mapf-batch` said it.
    pub limit: String,
    /// The plan's sum of costs.
    pub sum_of_costs: Option<u64>,
    /// The proven lower bound (on the makespan, for the makespan algorithm).
    pub lower_bound: Option<u64>,
    /// Under `--certify`: whether the lower bound is certified.
    pub certified: Option<bool>,
    /// The plan's makespan.
    pub makespan: Option<u64>,
    /// Wall-clock seconds of the `mapf-drive` process.
    pub wall_seconds: f64,
    /// Formulas solved.
    pub iterations: u64,
    /// Their encoding seconds, summed.
    pub encode_seconds: f64,
    /// Their solver seconds, summed.
    pub solve_seconds: f64,
    /// Variables of the last formula.
    pub variables: Option<u64>,
    /// Clauses of the last formula.
    pub clauses: Option<u64>,
    /// Peak resident set of `mapf-drive` and the solvers it waited for, in MiB (the
    /// `peak_mib` column).
    pub peak_mib: f64,
    /// Why it failed, or a note.
    pub message: String,
    /// The iterations themselves, as the plan listed them; empty in a row read back
    /// from a file (only the summary columns are stored).
    pub trace: Vec<Iteration>,
    /// The plan JSON (a plan or a limit result) `mapf-drive` printed, for `--plans` and
    /// tracker rows ([`super::plans`]); `None` if it printed none, and in a row read
    /// back from a file.
    pub plan: Option<String>,
}

impl Outcome {
    /// Returns the outcome's status ([`Status::Error`] for a default outcome).
    #[must_use]
    pub fn status(&self) -> Status {
        self.status.unwrap_or(Status::Error)
    }

    /// Sets the summary columns from the plan's iterations and keeps them.
    pub fn set_trace(&mut self, trace: Vec<Iteration>) {
        self.iterations = trace.len() as u64;
        self.encode_seconds = trace.iter().map(|i| i.encode_seconds).sum();
        self.solve_seconds = trace.iter().map(|i| i.solve_seconds).sum();
        self.variables = trace.last().map(|i| i.variables);
        self.clauses = trace.last().map(|i| i.clauses);
        self.trace = trace;
    }
}

/// One row of a results file.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Which row.
    pub key: Key,
    /// What it gave.
    pub outcome: Outcome,
}

/// The results file's header line.
pub const HEADER: &str = "map,scen,agents,algorithm,eps,model,solver,args,status,limit,sum_of_costs,\
lower_bound,certified,makespan,wall_seconds,iterations,encode_seconds,solve_seconds,variables,clauses,peak_mib,message";

/// How many columns [`HEADER`] has.
const COLUMNS: usize = 22;

fn opt<T: ToString>(v: Option<T>) -> String {
    v.map_or_else(String::new, |v| v.to_string())
}

impl Row {
    /// Returns the row's line, without its line break.
    #[must_use]
    pub fn to_line(&self) -> String {
        let (k, o) = (&self.key, &self.outcome);
        csvline::line(&[
            k.map.clone(),
            k.scen.clone(),
            k.agents.to_string(),
            k.algorithm.clone(),
            k.eps.clone(),
            k.model.clone(),
            k.solver.clone(),
            k.args.clone(),
            o.status().word().to_owned(),
            o.limit.clone(),
            opt(o.sum_of_costs),
            opt(o.lower_bound),
            opt(o.certified),
            opt(o.makespan),
            seconds(o.wall_seconds),
            o.iterations.to_string(),
            seconds(o.encode_seconds),
            seconds(o.solve_seconds),
            opt(o.variables),
            opt(o.clauses),
            format!("{:.1}", o.peak_mib),
            o.message.clone(),
        ])
    }

    /// Reads the row a line written by [`Row::to_line`] holds; `path` and `line` name it
    /// in errors.
    ///
    /// # Errors
    /// An [`InputError`] at the line for a wrong number of fields or a field that does
    /// not parse.
    pub fn parse(text: &str, path: &str, line: usize) -> Result<Row, InputError> {
        let err = |m: String| InputError::at(path, line, InputErrorKind::Message(m));
        let f = csvline::split(text).map_err(|e| err(e.to_string()))?;
        if f.len() != COLUMNS {
            return Err(err(format!("expected {COLUMNS} fields (the header's), found {}", f.len())));
        }
        let get = |i: usize| f.get(i).map_or("", String::as_str);
        let num = |i: usize, name: &str| -> Result<Option<u64>, InputError> {
            match get(i) {
                "" => Ok(None),
                v => v
                    .parse()
                    .map(Some)
                    .map_err(|_| err(format!("{name}: expected a whole number, found {v:?}"))),
            }
        };
        let secs = |i: usize, name: &str| -> Result<f64, InputError> {
            get(i).parse::<f64>().ok().filter(|s| s.is_finite() && *s >= 0.0).ok_or_else(|| {
                err(format!("{name}: expected a non-negative number of seconds, found {:?}", get(i)))
            })
        };
        let status = Status::ALL.into_iter().find(|s| s.word() == get(8)).ok_or_else(|| {
            err(format!("status: expected solved, unsolvable, limit, error or invalid, found {:?}", get(8)))
        })?;
        let certified = match get(12) {
            "" => None,
            "true" => Some(true),
            "false" => Some(false),
            v => return Err(err(format!("certified: expected true, false or nothing, found {v:?}"))),
        };
        let agents =
            num(2, "agents")?.filter(|&k| k > 0).ok_or_else(|| err("agents: expected K >= 1".to_owned()))?;
        let peak_mib =
            get(20).parse::<f64>().ok().filter(|m| m.is_finite() && *m >= 0.0).ok_or_else(|| {
                err(format!("peak_mib: expected a non-negative number, found {:?}", get(20)))
            })?;
        Ok(Row {
            key: Key {
                map: get(0).to_owned(),
                scen: get(1).to_owned(),
                agents: usize::try_from(agents).map_err(|_| err("agents: too large".to_owned()))?,
                algorithm: get(3).to_owned(),
                eps: get(4).to_owned(),
                model: get(5).to_owned(),
                solver: get(6).to_owned(),
                args: get(7).to_owned(),
            },
            outcome: Outcome {
                status: Some(status),
                limit: get(9).to_owned(),
                sum_of_costs: num(10, "sum_of_costs")?,
                lower_bound: num(11, "lower_bound")?,
                certified,
                makespan: num(13, "makespan")?,
                wall_seconds: secs(14, "wall_seconds")?,
                iterations: num(15, "iterations")?.unwrap_or(0),
                encode_seconds: secs(16, "encode_seconds")?,
                solve_seconds: secs(17, "solve_seconds")?,
                variables: num(18, "variables")?,
                clauses: num(19, "clauses")?,
                peak_mib,
                message: get(21).to_owned(),
                trace: Vec::new(),
                plan: None,
            },
        })
    }
}

/// Returns `secs` as the results file writes seconds: three decimals, never `-0.000`
/// (a sum of tiny or negative-zero times rounds to zero, which has no sign).
fn seconds(secs: f64) -> String {
    let text = format!("{secs:.3}");
    match text.strip_prefix('-') {
        Some(rest) if rest.bytes().all(|b| b == b'0' || b == b'.') => rest.to_owned(),
        _ => text,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seconds_are_never_negative_zero() {
        assert_eq!(seconds(-0.0), "0.000");
        assert_eq!(seconds(-0.0001), "0.000");
        assert_eq!(seconds(1.23456), "1.235");
    }

    #[test]
    fn a_line_reads_back_as_its_row() {
        assert_eq!(HEADER.split(',').count(), COLUMNS);
        let row = Row {
            key: Key {
                map: String::new(),
                scen: "a,b.scen".into(),
                agents: 7,
                algorithm: "bounded".into(),
                eps: "0.1".into(),
                model: "standard".into(),
                solver: "kissat --time=9 {}".into(),
                args: "--jobs 1".into(),
            },
            outcome: Outcome {
                status: Some(Status::Limit),
                limit: "time".into(),
                lower_bound: Some(30),
                certified: Some(false),
                wall_seconds: 1.5,
                iterations: 3,
                peak_mib: 2.0,
                message: "said \"no\"".into(),
                ..Outcome::default()
            },
        };
        let line = row.to_line();
        assert_eq!(Row::parse(&line, "r.csv", 2).unwrap(), row);
        let bad = line.replacen("limit", "late", 1);
        assert!(Row::parse(&bad, "r.csv", 9).unwrap_err().to_string().starts_with("r.csv:9: status"));
        assert!(Row::parse("a,b", "r.csv", 3).unwrap_err().to_string().contains("expected 22 fields"));
    }
}
