//! Turns the rows into the outputs: `results.csv`, the Markdown tables (rows,
//! configurations, targets, the engines side by side, the hard rows' targets, the
//! ablations, checks) and the three pictures.
//!
//! Cross-checks that make a bug loud: every plan was validated by `mapf-validate` (an
//! invalid one is an `INVALID` row), and across rows of one instance no proven lower
//! bound (a limit row's too) may exceed any plan's cost, and all optimal rows must agree
//! on the cost.
//!
//! This file holds the record of a row and the helpers the tables share;
//! `report/results.rs` writes and reads `results.csv`, and each table and the pictures
//! have a file of their own in `report/`.

use crate::matrix::{Config, DEFAULT_JOBS};
use crate::run::Outcome;
use mapf_sat::batch::Status;

mod ablation;
mod checks;
mod configs;
mod engines;
mod hard;
mod pictures;
mod results;
mod rows;
mod targets;

pub use ablation::{encoding_ablation, engine_ablation, lazy_conflicts};
pub use checks::checks;
pub use configs::configs_table;
pub use engines::engines_table;
pub use hard::hard_table;
pub use pictures::{cactus, costs, success};
pub use results::{csv, from_csv};
pub use rows::{row_line, rows_table, ROWS_HEADER};
pub use targets::targets_table;

/// One row of the matrix and what it measured.
#[derive(Debug, Clone)]
pub struct Record {
    /// `dense`, `large`, `targets`, `ablation`, `hard` or `engine-ablation`.
    pub set: &'static str,
    /// The configuration.
    pub config: Config,
    /// Map name.
    pub map: &'static str,
    /// Scen file stem.
    pub scen: String,
    /// Agents.
    pub k: usize,
    /// The 1-minute load average just before the row ran.
    pub load: f64,
    /// The measurements.
    pub out: Outcome,
}

impl Record {
    /// Returns the row's id: `empty-8-8-random-1 K=24 optimal embedded`, `... embedded jobs-1`
    /// (`--filter` matches it with the set in front).
    pub fn id(&self) -> String {
        format!("{} K={} {}", self.scen, self.k, self.config)
    }

    fn solved(&self) -> bool {
        self.out.solved()
    }

    /// Returns whether the row answered its instance: an anytime row (ours or LaCAM3's)
    /// when it wrote a plan, even at its limit (exit 4 with its best plan); any other row
    /// when it solved it (a bounded or optimal row proved its bound).
    pub fn answered(&self) -> bool {
        self.out.answered(self.config.anytime)
    }

    /// Returns the lower bound the row proved: a solved row's, or the one a limit
    /// result reports (`mapf-drive` exit 4).
    pub fn bound(&self) -> Option<u64> {
        let limit = self.out.ran && self.out.status() == Status::Limit;
        self.out.lower_bound.filter(|_| self.solved() || limit)
    }

    /// Returns the cost of a plan the row found and `mapf-validate` accepted: a solved
    /// row's, or the best plan of a limit result.
    pub fn cost(&self) -> Option<u64> {
        self.out.sum_of_costs.filter(|_| self.bound().is_some())
    }

    /// Returns sum of costs over the row's own lower bound, if it has both.
    pub fn ratio(&self) -> Option<f64> {
        match (self.out.sum_of_costs, self.out.lower_bound) {
            (Some(s), Some(l)) if l > 0 => Some(s as f64 / l as f64),
            _ => None,
        }
    }
}

fn opt<T: ToString>(v: Option<T>) -> String {
    v.map_or(String::new(), |v| v.to_string())
}

/// Returns `1,234,567`.
pub fn thousands(n: u64) -> String {
    let s = n.to_string();
    let mut out = String::new();
    for (i, ch) in s.chars().enumerate() {
        if i > 0 && (s.len() - i) % 3 == 0 {
            out.push(',');
        }
        out.push(ch);
    }
    out
}

fn pass(ok: bool) -> &'static str {
    if ok {
        "PASS"
    } else {
        "**FAIL**"
    }
}

/// Returns the `--jobs` of the default configuration among `configs`: [`DEFAULT_JOBS`],
/// or 1 if no row has it (a CSV from before `--jobs`, when every row ran one at a time).
fn default_jobs<'a>(mut configs: impl Iterator<Item = &'a Config>) -> u8 {
    if configs.any(|c| c.jobs == DEFAULT_JOBS) {
        DEFAULT_JOBS
    } else {
        1
    }
}

/// Returns a configuration without its algorithm: `embedded`, `kissat totalizer`, `embedded jobs-1`.
fn variant(c: &Config) -> String {
    let m = c.mods();
    if m.is_empty() {
        c.solver.to_owned()
    } else {
        format!("{} {m}", c.solver)
    }
}
