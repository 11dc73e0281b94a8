//! The manifest of an export directory: one [`Entry`] per formula file, kept as
//! `manifest.json` (read back and merged by every run) and `manifest.csv` (the same
//! rows, for spreadsheets and benchmark databases). docs/export.md lists the columns.

use super::error::{ExportError, Result};
use super::write_atomic;
use crate::instance::{InputError, InputErrorKind};
use crate::plan;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;

/// The JSON manifest's file name.
pub const JSON: &str = "manifest.json";
/// The CSV manifest's file name.
pub const CSV: &str = "manifest.csv";

/// One exported formula.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Entry {
    /// File name, relative to the export directory.
    pub file: String,
    /// Its status, as the run's solver decided it (and, for a SAT formula, as the
    /// checked model proves it).
    pub status: plan::Answer,
    /// Variables (the p-line's V).
    pub variables: u64,
    /// Clauses (the p-line's C).
    pub clauses: u64,
    /// Wall-clock seconds the solver took in the run, process start to answer.
    pub solve_seconds: f64,
    /// The solver that took them.
    pub solver: String,
    /// The GBD hash of the formula (see [`super::hash`]).
    pub hash: String,
    /// Size of the `.cnf.xz` file in bytes.
    pub bytes: u64,
    /// Map file stem.
    pub map: String,
    /// Scen file stem.
    pub scen: String,
    /// Number of agents.
    pub agents: u64,
    /// Conflict model.
    pub model: String,
    /// Algorithm.
    pub algorithm: String,
    /// eps of the bounded algorithm.
    pub eps: Option<String>,
    /// Delta of the iteration.
    pub delta: u64,
    /// Horizon mu.
    pub mu: u64,
    /// Cost bound Delta', `None` if the formula has none.
    pub delta_prime: Option<u64>,
    /// For an UNSAT formula under `--certify`: whether its DRAT refutation was checked.
    #[serde(default)]
    pub certified: Option<bool>,
}

/// The CSV header: the [`Entry`] fields in order.
const COLUMNS: &[&str] = &[
    "file",
    "status",
    "variables",
    "clauses",
    "solve_seconds",
    "solver",
    "hash",
    "bytes",
    "map",
    "scen",
    "agents",
    "model",
    "algorithm",
    "eps",
    "delta",
    "mu",
    "delta_prime",
    "certified",
];

/// All the entries of an export directory, sorted by file name.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Which program wrote the manifest last.
    #[serde(default)]
    pub generator: String,
    /// How `hash` is defined.
    #[serde(default)]
    pub hash: String,
    /// The entries.
    pub entries: Vec<Entry>,
}

/// What `Manifest::hash` says.
const HASH_DEFINITION: &str =
    "gbd: MD5 of the clause literals and their ending 0s, space-separated, comments and p-line removed";

impl Manifest {
    /// Returns the manifest of `dir`, empty if it has none.
    ///
    /// # Errors
    /// [`ExportError::Io`] if it cannot be read, [`ExportError::Manifest`] if it is not a manifest.
    pub fn read(dir: &Path) -> Result<Manifest> {
        let path = dir.join(JSON);
        let name = path.display().to_string();
        let text = match std::fs::read_to_string(&path) {
            Ok(text) => text,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Manifest::default()),
            Err(e) => return Err(ExportError::io(name, e)),
        };
        serde_json::from_str(&text).map_err(|e| {
            ExportError::Manifest(InputError {
                path: name,
                line: Some(e.line()),
                column: Some(e.column()),
                kind: InputErrorKind::Json(e.to_string()),
            })
        })
    }

    /// Adds `entries`, replacing any with the same file name, and sorts by file name.
    pub fn merge(&mut self, entries: Vec<Entry>) {
        for e in entries {
            match self.entries.iter_mut().find(|old| old.file == e.file) {
                Some(old) => *old = e,
                None => self.entries.push(e),
            }
        }
        self.entries.sort_by(|a, b| a.file.cmp(&b.file));
    }

    /// Writes `manifest.json` and `manifest.csv` into `dir`, each through a temp file.
    ///
    /// # Errors
    /// [`ExportError::Io`] naming the file.
    pub fn write(&mut self, dir: &Path) -> Result<()> {
        self.generator = crate::header::GENERATOR.to_owned();
        self.hash = HASH_DEFINITION.to_owned();
        write_atomic(&dir.join(JSON), self.to_json().as_bytes())?;
        write_atomic(&dir.join(CSV), self.to_csv().as_bytes())
    }

    /// Returns the JSON manifest: one entry per line.
    #[must_use]
    pub fn to_json(&self) -> String {
        let string = |s: &str| serde_json::Value::from(s).to_string();
        let mut out = format!(
            "{{\n  \"generator\": {},\n  \"hash\": {},\n  \"entries\": [",
            string(&self.generator),
            string(&self.hash)
        );
        for (i, e) in self.entries.iter().enumerate() {
            out.push_str(if i == 0 { "\n    " } else { ",\n    " });
            out.push_str(&serde_json::to_string(e).unwrap_or_else(|_| "null".to_owned()));
        }
        out.push_str(if self.entries.is_empty() { "]\n}\n" } else { "\n  ]\n}\n" });
        out
    }

    /// Returns the CSV manifest: a header line, then one line per entry (RFC 4180
    /// quoting where a field needs it; empty fields for `None`).
    #[must_use]
    pub fn to_csv(&self) -> String {
        let mut out = COLUMNS.join(",");
        out.push('\n');
        let opt = |v: Option<u64>| v.map_or_else(String::new, |v| v.to_string());
        for e in &self.entries {
            let status = match e.status {
                plan::Answer::Sat => "SAT",
                plan::Answer::Unsat => "UNSAT",
            };
            let fields = [
                e.file.clone(),
                status.to_owned(),
                e.variables.to_string(),
                e.clauses.to_string(),
                format!("{:.3}", e.solve_seconds),
                e.solver.clone(),
                e.hash.clone(),
                e.bytes.to_string(),
                e.map.clone(),
                e.scen.clone(),
                e.agents.to_string(),
                e.model.clone(),
                e.algorithm.clone(),
                e.eps.clone().unwrap_or_default(),
                e.delta.to_string(),
                e.mu.to_string(),
                opt(e.delta_prime),
                e.certified.map_or_else(String::new, |c| c.to_string()),
            ];
            for (i, f) in fields.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                if f.contains([',', '"', '\n', '\r']) {
                    let _ = write!(out, "\"{}\"", f.replace('"', "\"\""));
                } else {
                    out.push_str(f);
                }
            }
            out.push('\n');
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entry(file: &str, seconds: f64) -> Entry {
        Entry {
            file: file.into(),
            status: plan::Answer::Unsat,
            variables: 3,
            clauses: 4,
            solve_seconds: seconds,
            solver: "kissat --time=60, quoted \"x\"".into(),
            hash: "d41d8cd98f00b204e9800998ecf8427e".into(),
            bytes: 100,
            map: "m".into(),
            scen: "s".into(),
            agents: 2,
            model: "standard".into(),
            algorithm: "optimal".into(),
            eps: None,
            delta: 0,
            mu: 5,
            delta_prime: Some(0),
            certified: Some(true),
        }
    }

    #[test]
    fn merges_by_file_and_round_trips() {
        let mut m = Manifest::default();
        m.merge(vec![entry("b", 1.0), entry("a", 2.0)]);
        m.merge(vec![entry("b", 3.0)]);
        assert_eq!(
            m.entries.iter().map(|e| (e.file.as_str(), e.solve_seconds)).collect::<Vec<_>>(),
            [("a", 2.0), ("b", 3.0)]
        );
        let back: Manifest = serde_json::from_str(&m.to_json()).unwrap();
        assert_eq!(back, m);
        let csv = m.to_csv();
        assert_eq!(csv.lines().next().unwrap().split(',').count(), COLUMNS.len());
        assert_eq!(
            csv.lines().nth(1).unwrap(),
            "a,UNSAT,3,4,2.000,\"kissat --time=60, quoted \"\"x\"\"\",d41d8cd98f00b204e9800998ecf8427e,100,m,s,2,standard,optimal,,0,5,0,true"
        );
    }
}
