//! A row's plan beyond its results columns: the plan JSON `mapf-drive` printed (kept in
//! the [`Outcome`]), read back into a [`Plan`] on the row's instance, written into
//! `--plans DIR` in any plan format ([`Plans`]), or made the instance's MAPF Tracker row
//! ([`tracker_row`], which the bench suite's `--tracker` collects).
//!
//! What it does not do: check the plan (`child` has `mapf-validate` do that before a plan
//! is written), or keep plans of rows read back from a results file (only their columns
//! are stored).

use super::error::{BatchError, Result};
use super::row::Outcome;
use super::task::{Ladder, Task};
use crate::instance::Instance;
use crate::plan::format::{self, tracker};
use crate::plan::{self, Format, OutputFormat, Plan};
use std::collections::BTreeSet;
use std::path::PathBuf;

/// Where and how `--plans DIR` writes each plan.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Plans {
    /// The folder (created by [`Plans::prepare`]).
    pub dir: PathBuf,
    /// The format, as `mapf-drive --format` writes it.
    pub format: OutputFormat,
}

impl Plans {
    /// Creates the folder and checks that every instance of `ladders` can be written in
    /// the format ([`format::writable`]: a tracker file needs scen files named
    /// `<map>-<even|random>-<N>.scen`), so a batch is refused before anything runs.
    ///
    /// # Errors
    /// [`BatchError::PlanWrite`] naming the first scen file the format cannot name,
    /// [`BatchError::Input`] if its instance does not load, [`BatchError::Io`] for the folder.
    pub fn prepare(&self, ladders: &[Ladder]) -> Result<()> {
        let mut seen = BTreeSet::new();
        // Two rows must never write one file: same-named scens in two folders would.
        let mut files: std::collections::HashMap<PathBuf, &Task> = std::collections::HashMap::new();
        for task in ladders.iter().flat_map(|l| &l.rungs) {
            if self.format != OutputFormat::Json && seen.insert((&task.map_path, &task.scen_path)) {
                format::writable(&task.instance()?, self.format)?;
            }
            if let Some(other) = files.insert(self.path(task), task) {
                if other.key != task.key {
                    return Err(BatchError::Usage(format!(
                        "--plans: the rows {} and {} would both write {}: give their scen files distinct names",
                        other.key,
                        task.key,
                        self.path(task).display()
                    )));
                }
            }
        }
        if std::fs::metadata(&self.dir).is_ok_and(|m| !m.is_dir()) {
            return Err(BatchError::Usage(format!("--plans {}: a file, not a folder", self.dir.display())));
        }
        std::fs::create_dir_all(&self.dir).map_err(|e| BatchError::io(self.dir.display().to_string(), e))
    }

    /// Returns the file `task`'s plan is written to: `DIR/STEM.EXT` ([`Task::plan_stem`],
    /// [`OutputFormat::extension`]).
    #[must_use]
    pub fn path(&self, task: &Task) -> PathBuf {
        self.dir.join(format!("{}.{}", task.plan_stem(), self.format.extension()))
    }

    /// Writes `task`'s plan, the JSON `mapf-drive` printed, into the folder in the format
    /// (a temp file renamed when complete).
    ///
    /// # Errors
    /// As [`read`] and [`plan::write`], or [`BatchError::Io`].
    pub fn write(&self, task: &Task, json: &str) -> Result<()> {
        let text = match self.format {
            OutputFormat::Json => json.to_owned(),
            format => {
                let (instance, plan) = read(task, json)?;
                plan::write(&plan, &instance, format)?
            }
        };
        Ok(crate::output::write_output(Some(&self.path(task)), |out| out.write_all(text.as_bytes()))?)
    }
}

/// Returns `task`'s instance and the plan (or limit result) in `json`, the plan JSON
/// its `mapf-drive` printed.
///
/// # Errors
/// [`BatchError::Input`] if the instance does not load or the JSON is not a plan for it.
pub fn read(task: &Task, json: &str) -> Result<(Instance, Plan)> {
    let instance = task.instance()?;
    let file = plan::read(json, "<mapf-drive>", &instance, Format::Json)?.only()?;
    Ok((instance, file.plan))
}

/// Returns the MAPF Tracker row of `task`'s outcome: its plan with its sum of costs and
/// lower bound, or a limit result's lower bound alone ([`tracker::row`]); `None` if the
/// run printed no plan JSON (it failed, or the row was read back from a file).
///
/// # Errors
/// As [`read`], and [`BatchError::PlanWrite`] if the scen file's name is not one the tracker
/// knows (`<map>-<even|random>-<N>.scen`).
pub fn tracker_row(task: &Task, outcome: &Outcome) -> Result<Option<tracker::Row>> {
    let Some(json) = &outcome.plan else { return Ok(None) };
    let (instance, plan) = read(task, json)?;
    Ok(Some(tracker::row(&plan, &instance)?))
}
