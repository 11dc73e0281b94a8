//! # Batch runs: many instances, each in its own `mapf-drive` process
//!
//! The library side of `mapf-batch` (docs/batch.md). An instance list ([`list`]) or
//! flags ([`Source`]) give [`Ladder`]s of [`Task`]s; [`run`] runs them `jobs` rows at a
//! time, each task a `mapf-drive` child with its own time and memory limit ([`child`]),
//! so one instance's crash, hang or memory blow-up becomes its row's status and the
//! batch goes on; each finished row is appended whole to a locked results file
//! ([`results`], one [`Row`] per line) and flushed, so a batch killed at any moment
//! loses only the rows in flight, and the same command again runs only what is missing
//! ([`run_into`]).
//! [`plans`] writes each plan into `--plans DIR` in any plan format and makes a row's
//! MAPF Tracker row. [`list::shard`] splits a list the same way on every machine, and
//! [`merge`] joins the shards' files, refusing contradictions and naming missing rows.
//!
//! The bench suite runs its rows through [`child::run`] too: there is one row runner.

pub mod child;
pub mod csvline;
mod error;
pub mod list;
pub mod merge;
pub mod plans;
pub mod results;
pub mod row;
pub mod task;

pub use child::Env;
pub use error::{BatchError, Result};
pub use list::{ListError, ListErrorKind, Source};
pub use plans::Plans;
pub use row::{Outcome, Row, Status};
pub use task::{Key, Ladder, Spec, Task, TaskError};

use std::collections::HashMap;
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;

/// How a batch runs.
#[derive(Debug, Clone)]
pub struct Options {
    /// What each row's run needs.
    pub env: Env,
    /// Rows run at once: ladders, each running its rungs one after the other, or for a
    /// ladder with `all_rungs` its rungs themselves (they do not wait for each other).
    pub jobs: usize,
}

/// What a run did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Summary {
    /// Rows run and written.
    pub ran: usize,
    /// Rows already done (not run again).
    pub kept: usize,
    /// Rungs not run because an earlier rung of their ladder was not solved.
    pub not_run: usize,
    /// Rows written with [`Status::Invalid`].
    pub invalid: usize,
}

impl Summary {
    /// Returns the closing line: what was run and written into `file`.
    #[must_use]
    pub fn line(&self, file: &str) -> String {
        let mut line = format!("{} rows written to {file}", self.ran);
        if self.kept > 0 {
            line.push_str(&format!(", {} already there", self.kept));
        }
        if self.not_run > 0 {
            line.push_str(&format!(
                ", {} rung(s) not run after an unsolved rung of their ladder",
                self.not_run
            ));
        }
        if self.invalid > 0 {
            line.push_str(&format!("; {} INVALID plan(s)", self.invalid));
        }
        line
    }
}

/// Returns a row's progress line: `random-1.scen K=20 optimal embedded: solved 0.12 s,
/// sum of costs 474, lower bound 474`.
#[must_use]
pub fn progress_line(row: &Row) -> String {
    let o = &row.outcome;
    let mut line = format!("{}: {} {:.2} s", row.key, o.status().word(), o.wall_seconds);
    if let Some(c) = o.sum_of_costs {
        line.push_str(&format!(", sum of costs {c}"));
    }
    if let Some(b) = o.lower_bound {
        line.push_str(&format!(", lower bound {b}"));
    }
    if !o.limit.is_empty() {
        line.push_str(&format!(" ({})", o.limit));
    } else if !o.message.is_empty() {
        line.push_str(&format!(": {}", o.message));
    }
    line
}

/// Returns the default memory limit of a batch running `jobs` rows at once: the
/// machine's physical memory shared out, `None` if it cannot be read.
#[must_use]
pub fn default_memory(jobs: usize) -> Option<u64> {
    // SAFETY: sysconf has no preconditions.
    let (pages, size) = unsafe { (libc::sysconf(libc::_SC_PHYS_PAGES), libc::sysconf(libc::_SC_PAGESIZE)) };
    let total = u64::try_from(pages).ok()?.checked_mul(u64::try_from(size).ok()?)?;
    (total > 0).then(|| total / jobs.max(1) as u64)
}

/// Returns the path of the program `name` beside the running one, or `name` (looked
/// up on PATH) if there is none.
#[must_use]
pub fn sibling(name: &str) -> std::path::PathBuf {
    std::env::current_exe()
        .ok()
        .and_then(|exe| exe.parent().map(|d| d.join(name)))
        .filter(|p| p.is_file())
        .unwrap_or_else(|| name.into())
}

/// What [`run_into`] reports as it goes.
#[derive(Debug)]
pub enum Event<'a> {
    /// The results file was opened: `kept` of the rows to run are already in it, and a
    /// torn last line of this many bytes was dropped.
    Opened {
        /// Rows of this batch already in the file.
        kept: usize,
        /// Rows this batch may run (at most; ladders can stop early).
        to_run: usize,
        /// Bytes of a torn last line that were dropped.
        torn: Option<usize>,
    },
    /// A row finished and was written.
    Row {
        /// Rows finished so far in this run.
        done: usize,
        /// The row.
        row: &'a Row,
    },
}

/// Runs `ladders` into the results file `path`: checks that the plans folder can take
/// their plans ([`Plans::prepare`]), opens the file under its lock, skips the rows it
/// already has, appends the others as they finish.
///
/// # Errors
/// As [`Plans::prepare`] (before anything is opened), [`BatchError::Locked`], a
/// malformed results file, a write error (the rows written before it are kept), or as
/// [`run`].
pub fn run_into(
    path: &Path,
    ladders: &[Ladder],
    options: &Options,
    mut report: impl FnMut(Event<'_>) + Send,
) -> Result<Summary> {
    if let Some(plans) = &options.env.plans {
        plans.prepare(ladders)?;
    }
    child::check_drive(&options.env, ladders)?;
    let (mut file, resumed) = results::Results::open(path)?;
    let done: HashMap<Key, Status> = resumed.rows.into_iter().map(|r| (r.key, r.outcome.status())).collect();
    let all: Vec<&Key> = ladders.iter().flat_map(|l| l.rungs.iter().map(|t| &t.key)).collect();
    let kept = all.iter().filter(|k| done.contains_key(**k)).count();
    report(Event::Opened { kept, to_run: all.len() - kept, torn: resumed.torn });
    let mut finished = 0;
    run(ladders, &done, options, |row| {
        file.append(row)?;
        finished += 1;
        report(Event::Row { done: finished, row });
        Ok(())
    })
}

/// Returns the units of work of `ladders`, which `jobs` threads take one at a time: a
/// ladder's rungs, in order and stopped at the first one not solved, or each rung alone
/// for a ladder with `all_rungs`.
fn units(ladders: &[Ladder]) -> Vec<(&Ladder, &[Task])> {
    ladders
        .iter()
        .flat_map(|l| {
            let size = if l.all_rungs { 1 } else { l.rungs.len().max(1) };
            l.rungs.chunks(size).map(move |rungs| (l, rungs))
        })
        .collect()
}

/// Runs `ladders`, `options.jobs` rows at a time ([`Options::jobs`]), and hands each
/// finished row to `on_row` (one at a time); a rung whose key is in `done` is not run, its
/// status standing in.
///
/// # Errors
/// The first error of `on_row` (the running children are then killed and their rows
/// dropped), [`BatchError::Interrupted`] on SIGINT/SIGTERM, or a `mapf-drive` that cannot
/// be started.
pub fn run(
    ladders: &[Ladder],
    done: &HashMap<Key, Status>,
    options: &Options,
    on_row: impl FnMut(&Row) -> Result<()> + Send,
) -> Result<Summary> {
    let units = units(ladders);
    let next = AtomicUsize::new(0);
    let stop = AtomicBool::new(false);
    let shared = Mutex::new((on_row, Summary::default(), None::<BatchError>));
    let fail = |e: BatchError| {
        stop.store(true, Ordering::SeqCst);
        options.env.cancel.raise();
        let mut g = shared.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        g.2.get_or_insert(e);
    };
    std::thread::scope(|s| {
        for k in 0..options.jobs.max(1) {
            // Fewer workers than asked when the system has no more threads to give.
            let spawned = std::thread::Builder::new().spawn_scoped(s, || {
                while let Some(&(ladder, rungs)) = units.get(next.fetch_add(1, Ordering::SeqCst)) {
                    for (j, task) in rungs.iter().enumerate() {
                        if stop.load(Ordering::SeqCst) {
                            return;
                        }
                        let status = match done.get(&task.key) {
                            Some(&status) => {
                                shared.lock().unwrap_or_else(std::sync::PoisonError::into_inner).1.kept += 1;
                                status
                            }
                            None => match child::run(&options.env, task) {
                                // Cancelled because the batch is stopping: not a result.
                                Ok(_) if stop.load(Ordering::SeqCst) => return,
                                Ok(outcome) => {
                                    let row = Row { key: task.key.clone(), outcome };
                                    let mut guard =
                                        shared.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
                                    let g = &mut *guard;
                                    if let Err(e) = (g.0)(&row) {
                                        drop(guard);
                                        return fail(e);
                                    }
                                    g.1.ran += 1;
                                    g.1.invalid += usize::from(row.outcome.status() == Status::Invalid);
                                    row.outcome.status()
                                }
                                Err(e) => return fail(e),
                            },
                        };
                        if !ladder.all_rungs && status != Status::Solved {
                            let rest = rungs.len() - j - 1;
                            shared.lock().unwrap_or_else(std::sync::PoisonError::into_inner).1.not_run +=
                                rest;
                            break;
                        }
                    }
                }
            });
            if let Err(e) = spawned {
                // Not one worker: the batch cannot run.
                if k == 0 {
                    fail(BatchError::io("a worker thread", e));
                }
                break;
            }
        }
    });
    let (_, summary, error) = shared.into_inner().unwrap_or_else(std::sync::PoisonError::into_inner);
    match error {
        Some(e) => Err(e),
        None => Ok(summary),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    fn ladder(ks: &[usize], all_rungs: bool) -> Ladder {
        let spec = Spec { scen: "s.scen", ..Spec::default() };
        let rungs = ks.iter().map(|&k| Task::new(&spec, k, &PathBuf::new())).collect::<Result<_, _>>();
        Ladder { origin: String::new(), rungs: rungs.unwrap(), all_rungs }
    }

    #[test]
    fn all_rungs_ladders_run_rung_by_rung_in_parallel() {
        let ladders = [ladder(&[1, 2, 3], false), ladder(&[4, 5], true), ladder(&[], true)];
        let units: Vec<Vec<usize>> =
            units(&ladders).iter().map(|(_, r)| r.iter().map(|t| t.key.agents).collect()).collect();
        assert_eq!(units, [vec![1, 2, 3], vec![4], vec![5]]);
    }
}
