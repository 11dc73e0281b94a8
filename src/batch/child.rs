//! Runs one row: `mapf-drive` as a child process with its own time and memory limit,
//! through the one process runner (`solver::process`), then `mapf-validate` on
//! the plan it printed, and turns what happened into an [`Outcome`].
//!
//! The child gets `--timeout T -q` and prints its plan JSON on stdout (read whole,
//! never a temp file); the runner kills its process group [`KILL_GRACE`] after T in case
//! it does not stop by itself, and its address space is capped at the memory limit
//! (`RLIMIT_AS`; its solver processes inherit the cap one by one). Whatever the child
//! does (exits, crashes, hangs, runs out of memory) becomes a row; only a signal to
//! `mapf-batch` itself, or a `mapf-drive` or `mapf-validate` that cannot be started,
//! is an error of the call.

use super::error::{BatchError, Result};
use super::plans::Plans;
use super::row::{Outcome, Status};
use super::task::Task;
use crate::exit;
use crate::interrupt::Interrupt;
use crate::plan::Iteration;
use crate::solver::process::{self, Input, Job};
use crate::solver::{Cancel, Exit, SolverError};
use serde::Deserialize;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// How long after its `--timeout` a `mapf-drive` that has not stopped is killed.
pub const KILL_GRACE: Duration = Duration::from_secs(5);

/// What every row's run shares.
#[derive(Debug, Clone)]
pub struct Env {
    /// The `mapf-drive` to run.
    pub drive: PathBuf,
    /// The `mapf-validate` that checks its plans.
    pub validate: PathBuf,
    /// `mapf-drive --timeout` (`None`: no limit).
    pub timeout: Option<Duration>,
    /// Address-space limit of each `mapf-drive`, in bytes (`None`: none).
    pub memory: Option<u64>,
    /// Where and how to write each plan (`None`: nowhere).
    pub plans: Option<Plans>,
    /// Kills every running child when raised (a write error stops the batch).
    pub cancel: Cancel,
    /// The processors each `mapf-drive` may run on (`None`: all of this process's); the
    /// benchmark suite pins its one-core rows with it.
    pub cpus: Option<Vec<usize>>,
}

/// The parts of `mapf-drive`'s plan JSON a row needs (other fields are ignored).
#[derive(Deserialize)]
struct Report {
    #[serde(default)]
    status: Option<String>,
    #[serde(default)]
    limit: Option<String>,
    #[serde(default)]
    agents: Vec<serde::de::IgnoredAny>,
    #[serde(default)]
    sum_of_costs: Option<u64>,
    #[serde(default)]
    lower_bound: Option<u64>,
    #[serde(default)]
    makespan: Option<u64>,
    #[serde(default)]
    certified: Option<bool>,
    #[serde(default)]
    iterations: Vec<Iteration>,
}

/// Checks, before any row runs, that `env`'s `mapf-drive` can be started and takes
/// every ladder's extra flags (the list's `args` column): it is run once per distinct
/// flags as `mapf-drive FLAGS --help`, which parses the flags and exits 0 without
/// running anything.
///
/// # Errors
/// [`BatchError::Usage`] naming the ladder and `mapf-drive`'s complaint, or that it cannot be
/// run at all.
pub fn check_drive(env: &Env, ladders: &[super::task::Ladder]) -> Result<()> {
    let drive = env.drive.display().to_string();
    let mut seen = std::collections::HashSet::new();
    let cancel = Cancel::default();
    for ladder in ladders {
        let Some(task) = ladder.rungs.first() else { continue };
        if !seen.insert(task.key.args.as_str()) {
            continue;
        }
        let mut args: Vec<std::ffi::OsString> = task.key.args.split_whitespace().map(Into::into).collect();
        args.push("--help".into());
        let finished = process::run(&Job {
            solver: &drive,
            program: &drive,
            args,
            stdin: None,
            timeout: Some(Duration::from_secs(20)),
            cancel: &cancel,
            interrupt: &Interrupt::default(),
            memory: None,
            env: Vec::new(),
            cpus: None,
        });
        if let Some(signal) = crate::interrupt::pending() {
            return Err(BatchError::Interrupted(signal));
        }
        match finished {
            Err(SolverError::NotFound { .. }) => {
                return Err(BatchError::Usage(format!(
                    "cannot run mapf-drive {drive}: no such program (give --drive FILE)"
                )))
            }
            Err(e) => return Err(BatchError::Usage(format!("cannot run mapf-drive {drive}: {e}"))),
            Ok(f) if f.exit == Some(Exit::Code(0)) => {}
            Ok(f) => {
                let flags = if task.key.args.is_empty() { "no extra flags" } else { task.key.args.as_str() };
                return Err(BatchError::Usage(format!(
                    "{}: {drive} refuses {flags:?}: {}",
                    ladder.origin,
                    last_line(&f.stderr_tail)
                )));
            }
        }
    }
    check_memory(env, &drive, &cancel)
}

/// Checks that `drive` starts at all under the memory cap (every row would die at it).
///
/// # Errors
/// [`BatchError::Usage`] naming the cap, and [`BatchError::Interrupted`].
fn check_memory(env: &Env, drive: &str, cancel: &Cancel) -> Result<()> {
    let Some(memory) = env.memory else { return Ok(()) };
    let finished = process::run(&Job {
        solver: drive,
        program: drive,
        args: vec!["--help".into()],
        stdin: None,
        timeout: Some(Duration::from_secs(20)),
        cancel,
        interrupt: &Interrupt::default(),
        memory: Some(memory),
        env: Vec::new(),
        cpus: None,
    });
    if let Some(signal) = crate::interrupt::pending() {
        return Err(BatchError::Interrupted(signal));
    }
    let why = match finished {
        Ok(f) if f.exit == Some(Exit::Code(0)) => return Ok(()),
        Ok(f) => match f.exit {
            Some(exit) => format!("{exit}: {}", last_line(&f.stderr_tail)),
            None => "it did not finish".to_owned(),
        },
        Err(e) => e.to_string(),
    };
    Err(BatchError::Usage(format!(
        "--memory {} MiB is too small: {drive} cannot start under it ({why})",
        memory >> 20
    )))
}

/// Returns the line of a stderr tail that says the process ran out of memory, if one
/// does: the allocator's own (`memory allocation of N bytes failed`, also when two
/// threads' messages interleave), a solver's or the system's.
fn out_of_memory(tail: &str) -> Option<&str> {
    const SAID: [&str; 5] =
        ["memory allocation", "allocation of", "Cannot allocate memory", "out of memory", "bad_alloc"];
    tail.lines().find(|l| SAID.iter().any(|w| l.contains(w)))
}

/// Returns the outcome of `task` run under `env`.
///
/// # Errors
/// [`BatchError::Interrupted`] if SIGINT/SIGTERM arrived (the child was killed and its row
/// is not written); [`BatchError::Usage`] if `mapf-drive` or `mapf-validate` cannot be
/// started at all.
pub fn run(env: &Env, task: &Task) -> Result<Outcome> {
    let mut args = task.drive_args();
    let secs = env.timeout.map_or(0.0, |t| t.as_secs_f64());
    args.extend(["--timeout".to_owned(), secs.to_string(), "-q".to_owned()]);
    // mapf-drive stops itself at 90% of the cap, writing its best plan (it watches its
    // resident memory); the address-space cap is the backstop for what it cannot see
    // coming, and alone on small caps, where threads' reserved space exceeds the 10%.
    if let Some(m) = env.memory {
        args.extend(["--memory".to_owned(), ((m / 10 * 9) >> 20).max(1).to_string()]);
    }
    let drive = env.drive.display().to_string();
    // The row's temp files (its solvers' formulas) go to a folder of its own, removed
    // with whatever a child killed at its memory cap could not remove itself.
    let scratch = tempfile::Builder::new()
        .prefix("mapf-batch-")
        .tempdir()
        .map_err(|e| BatchError::io(std::env::temp_dir().display().to_string(), e))?;
    let t0 = Instant::now();
    let finished = process::run(&Job {
        solver: &drive,
        program: &drive,
        args: args.iter().map(Into::into).collect(),
        stdin: None,
        timeout: env.timeout.map(|t| t + KILL_GRACE),
        cancel: &env.cancel,
        interrupt: &Interrupt::default(),
        memory: env.memory,
        env: vec![("TMPDIR", scratch.path().as_os_str().to_owned())],
        cpus: env.cpus.as_deref(),
    });
    drop(scratch);
    let wall = t0.elapsed().as_secs_f64();
    if let Some(signal) = crate::interrupt::pending() {
        return Err(BatchError::Interrupted(signal));
    }
    let finished = match finished {
        Ok(f) => f,
        Err(SolverError::NotFound { .. }) => {
            return Err(BatchError::Usage(format!(
                "cannot run mapf-drive {drive}: no such program (give --drive FILE)"
            )))
        }
        Err(e) => return Ok(failed(Status::Error, format!("running mapf-drive: {e}"), wall)),
    };
    let error_line = finished
        .stderr_tail
        .lines()
        .find_map(|l| l.strip_prefix("mapf-drive: error: "))
        .unwrap_or("")
        .to_owned();
    let report: Option<std::result::Result<Report, String>> = (!finished.stdout.trim().is_empty())
        .then(|| serde_json::from_str::<Report>(&finished.stdout).map_err(|e| e.to_string()));
    let memory_out = env.memory.and_then(|_| out_of_memory(&finished.stderr_tail));
    let mut out = match (finished.exit, &report) {
        (None, _) => {
            let mut o = failed(
                Status::Limit,
                format!("killed {} s after --timeout {secs}", KILL_GRACE.as_secs()),
                wall,
            );
            o.limit = "time".to_owned();
            o
        }
        (Some(Exit::Code(c)), Some(Err(e))) if c == i32::from(exit::OK) || c == i32::from(exit::LIMIT) => {
            failed(Status::Error, format!("mapf-drive exit {c}, but its plan JSON does not parse: {e}"), wall)
        }
        (Some(Exit::Code(c)), _) if c == i32::from(exit::OK) || c == i32::from(exit::NOT_CERTIFIED) => {
            match &report {
                Some(Ok(r)) if r.sum_of_costs.is_some() => {
                    Outcome { status: Some(Status::Solved), ..Outcome::default() }
                }
                _ => failed(Status::Error, format!("mapf-drive exit {c} without a plan on stdout"), wall),
            }
        }
        // Only mapf-drive's own "no plan exists" is a proof; any other exit 1 (a
        // --drive that is not mapf-drive, /bin/false) is an error.
        (Some(Exit::Code(c)), _) if c == i32::from(exit::NO) && error_line.starts_with("no plan exists") => {
            failed(Status::Unsolvable, error_line.clone(), wall)
        }
        (Some(Exit::Code(c)), _) if c == i32::from(exit::LIMIT) => {
            let mut o = failed(Status::Limit, String::new(), wall);
            o.limit = match &report {
                Some(Ok(Report { limit: Some(reason), .. })) => reason.clone(),
                _ => error_line.trim_start_matches("limit reached: ").to_owned(),
            };
            o
        }
        (Some(_), _) if memory_out.is_some() => {
            let mib = env.memory.unwrap_or(0) / (1 << 20);
            let said = memory_out.unwrap_or_default().trim();
            let mut o = failed(Status::Limit, format!("out of memory at --memory {mib} MiB: {said}"), wall);
            o.limit = "memory".to_owned();
            o
        }
        (Some(exit), _) => {
            let why =
                if error_line.is_empty() { last_line(&finished.stderr_tail) } else { error_line.clone() };
            failed(Status::Error, format!("mapf-drive {exit}: {why}"), wall)
        }
    };
    out.wall_seconds = wall;
    out.peak_mib = finished.peak_kib as f64 / 1024.0;
    if let Some(Ok(r)) = report {
        if r.status.as_deref().is_some_and(|s| s != "solved" && s != "limit") {
            out.message = format!("unexpected plan status {:?}", r.status.unwrap_or_default());
        }
        out.sum_of_costs = r.sum_of_costs;
        out.lower_bound = r.lower_bound;
        out.makespan = r.makespan;
        out.certified = r.certified;
        out.set_trace(r.iterations);
        if !r.agents.is_empty() {
            check_plan(env, task, &finished.stdout, &mut out)?;
        }
        out.plan = Some(finished.stdout);
    }
    Ok(out)
}

/// Returns an outcome of `status` with `message`.
fn failed(status: Status, message: String, wall: f64) -> Outcome {
    Outcome { status: Some(status), message, wall_seconds: wall, ..Outcome::default() }
}

/// Returns what a stderr tail says went wrong: its first `error:` line (clap's usage
/// errors end with a line of advice), else its last non-blank line.
fn last_line(tail: &str) -> String {
    let mut lines = tail.lines().map(str::trim);
    let error = lines.clone().find(|l| l.starts_with("error:"));
    error.or_else(|| lines.rfind(|l| !l.is_empty())).unwrap_or("no message").to_owned()
}

/// Validates the plan `json` with `mapf-validate` (an invalid one turns the row into
/// [`Status::Invalid`]) and writes it into the plans folder.
fn check_plan(env: &Env, task: &Task, json: &str, out: &mut Outcome) -> Result<()> {
    let mut args = vec!["--scen".to_owned(), task.scen_path.display().to_string()];
    if let Some(m) = &task.map_path {
        args.extend(["--map".to_owned(), m.display().to_string()]);
    }
    args.extend([
        "--agents".to_owned(),
        task.key.agents.to_string(),
        "--model".to_owned(),
        task.key.model.clone(),
    ]);
    args.push("-".to_owned());
    let validate = env.validate.display().to_string();
    let checked = process::run(&Job {
        solver: &validate,
        program: &validate,
        args: args.iter().map(Into::into).collect(),
        stdin: Some(Input::Bytes(json.as_bytes())),
        timeout: None,
        cancel: &env.cancel,
        interrupt: &Interrupt::default(),
        memory: None,
        env: Vec::new(),
        cpus: None,
    });
    if let Some(signal) = crate::interrupt::pending() {
        return Err(BatchError::Interrupted(signal));
    }
    match checked {
        Ok(f) if f.exit == Some(Exit::Code(0)) => {}
        Ok(f) => {
            out.status = Some(Status::Invalid);
            out.message =
                format!("mapf-validate: {} {}", f.stdout.trim(), f.stderr_tail.trim()).trim_end().to_owned();
        }
        Err(e) => return Err(BatchError::Usage(format!("cannot run mapf-validate: {e}"))),
    }
    if let Some(plans) = &env.plans {
        plans.write(task, json)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::last_line;

    #[test]
    fn a_failure_is_named_by_its_error_line() {
        let clap = "error: the argument '--quiet' cannot be used multiple times\n\nUsage: mapf-drive [OPTIONS]\n\nFor more information, try '--help'.\n";
        assert_eq!(last_line(clap), "error: the argument '--quiet' cannot be used multiple times");
        assert_eq!(
            last_line("thread 'main' panicked\nnote: run with RUST_BACKTRACE=1\n\n"),
            "note: run with RUST_BACKTRACE=1"
        );
        assert_eq!(last_line(""), "no message");
    }
}
