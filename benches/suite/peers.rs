//! Runs a peer solver (CBSH2-RTC, EECBS, LaCAM3, built outside the repository and given
//! by path on the command line) on one row, and reads its own output into the row's
//! [`batch::Outcome`]: solved, wall seconds, its sum of costs and lower bound, and its
//! peak memory (`wait4`). Nothing is validated: the peers' plans are not ours, and
//! their cost and bound are recorded as they print them.
//!
//! - CBSH2-RTC, EECBS: `-m MAP -a SCEN -k K -t SECS -s 0 -o STATS` (EECBS also
//!   `--suboptimality 1+eps`); the last line of the stats CSV holds `runtime` (their
//!   own seconds), `solution cost` (-1: time limit, -2: no solution) and `min f value`
//!   (the proven lower bound).
//! - LaCAM3: `-m MAP -i SCEN -N K -t SECS -o RESULT -l -v 0`, with `--no-multi-thread`
//!   when the row is pinned to one core (its default threads otherwise, as a user with
//!   the cores runs it) and `--no-star` for the first plan only; the result file's
//!   `solved`, `soc`, `soc_lb` and `comp_time` (milliseconds). Its `-t` takes whole
//!   seconds: the limit is rounded up. Its checkpoints count the sum of loss, not the
//!   sum of costs, so its cost against time is its plan at the end alone.

use crate::matrix::{Algo, Config};
use mapf_sat::batch::{self, Status};
use std::collections::BTreeMap;
use std::os::unix::process::CommandExt;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// How long after its own time limit a peer is killed.
const KILL_GRACE: Duration = Duration::from_secs(5);

/// What one peer process did.
struct Ran {
    /// Exit code; `None`: killed at the limit, or ended by a signal.
    code: Option<i32>,
    /// Wall seconds from spawn to reap.
    wall: f64,
    /// Peak resident set (`ru_maxrss`), MiB.
    peak_mib: f64,
}

/// Runs `program` in its own process group, silenced (pinned to core 0 if `one_core`),
/// killing the group `limit` after the start, and reaps it with `wait4` for its peak
/// memory.
fn spawn(program: &Path, args: &[String], limit: Option<Duration>, one_core: bool) -> Result<Ran, String> {
    let t0 = Instant::now();
    let mut command = Command::new(program);
    command.args(args).stdin(Stdio::null()).stdout(Stdio::null()).stderr(Stdio::null()).process_group(0);
    if one_core {
        // SAFETY: an all-zero cpu_set_t is the empty set; CPU_SET writes within it;
        // sched_setaffinity is async-signal-safe and reads the set it is given.
        unsafe {
            let mut set: libc::cpu_set_t = std::mem::zeroed();
            libc::CPU_SET(0, &mut set);
            command.pre_exec(move || {
                match libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set) {
                    0 => Ok(()),
                    _ => Err(std::io::Error::last_os_error()),
                }
            });
        }
    }
    let child = command.spawn().map_err(|e| format!("cannot run {}: {e}", program.display()))?;
    let pid = libc::pid_t::try_from(child.id()).map_err(|e| e.to_string())?;
    let mut killed = false;
    loop {
        let mut status = 0;
        // SAFETY: plain FFI on our own child; `usage` is written by the call.
        let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
        let got = unsafe { libc::wait4(pid, &mut status, libc::WNOHANG, &mut usage) };
        if got == pid {
            let code = (!killed && libc::WIFEXITED(status)).then(|| libc::WEXITSTATUS(status));
            let wall = t0.elapsed().as_secs_f64();
            return Ok(Ran { code, wall, peak_mib: usage.ru_maxrss as f64 / 1024.0 });
        }
        if got < 0 {
            return Err(format!("wait4: {}", std::io::Error::last_os_error()));
        }
        if !killed && limit.is_some_and(|l| t0.elapsed() > l) {
            // SAFETY: signals our child's own process group.
            unsafe { libc::kill(-pid, libc::SIGKILL) };
            killed = true;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Returns the `key=value` lines of LaCAM3's result file.
fn key_values(text: &str) -> BTreeMap<&str, &str> {
    text.lines().filter_map(|l| l.split_once('=')).collect()
}

/// Returns the columns of the last row of a CBSH2-RTC or EECBS stats CSV, by header name.
fn stats_row(text: &str) -> BTreeMap<String, String> {
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header: Vec<String> = lines.next().unwrap_or("").split(',').map(|h| h.trim().to_owned()).collect();
    let last = lines.next_back().unwrap_or("");
    header.into_iter().zip(last.split(',').map(|v| v.trim().to_owned())).collect()
}

/// Runs peer `config.peer` at `program` on the first `k` agents of `scen_file`, whose map
/// is `map_file`, within `timeout`, its output file in `scratch`; returns what it reported.
pub fn run(
    scratch: &Path,
    timeout: Option<std::time::Duration>,
    config: &Config,
    program: &Path,
    map_file: &Path,
    scen_file: &Path,
    k: usize,
) -> batch::Outcome {
    let failed = |message: String| batch::Outcome {
        status: Some(Status::Error),
        message,
        ..batch::Outcome::default()
    };
    let out_file = scratch.join(format!("peer-{}-{k}.out", std::process::id()));
    let _ = std::fs::remove_file(&out_file);
    let secs = timeout.map_or(3600.0, |t| t.as_secs_f64());
    let (map, scen, out, k) = (
        map_file.display().to_string(),
        scen_file.display().to_string(),
        out_file.display().to_string(),
        k.to_string(),
    );
    let lacam = config.peer == Some("lacam3");
    let args: Vec<String> = if lacam {
        let t = secs.ceil().max(1.0).to_string();
        let mut a: Vec<String> = ["-m", &map, "-i", &scen, "-N", &k, "-t", &t, "-o", &out, "-l", "-v", "0"]
            .map(str::to_owned)
            .into();
        if config.cores == 1 {
            a.push("--no-multi-thread".to_owned());
        }
        if !config.anytime {
            a.push("--no-star".to_owned());
        }
        a
    } else {
        let t = secs.to_string();
        let mut a: Vec<String> =
            ["-m", &map, "-a", &scen, "-k", &k, "-t", &t, "-s", "0", "-o", &out].map(str::to_owned).into();
        if let Algo::Bounded(e) = config.algo {
            let w = 1.0 + e.parse::<f64>().unwrap_or(0.0);
            a.push(format!("--suboptimality={w}"));
        }
        a
    };
    let limit = Duration::from_secs_f64(if lacam { secs.ceil().max(1.0) } else { secs }) + KILL_GRACE;
    let ran = match spawn(program, &args, Some(limit), config.cores == 1) {
        Ok(r) => r,
        Err(e) => return failed(e),
    };
    let text = std::fs::read_to_string(&out_file).unwrap_or_default();
    let _ = std::fs::remove_file(&out_file);
    let mut o =
        batch::Outcome { wall_seconds: ran.wall, peak_mib: ran.peak_mib, ..batch::Outcome::default() };
    let Some(code) = ran.code else {
        o.status = Some(Status::Limit);
        o.limit = "time".to_owned();
        o.message = format!("killed {} s after its time limit, or by a signal", KILL_GRACE.as_secs());
        return o;
    };
    let (solved, cost, bound, own_seconds) = if lacam {
        let kv = key_values(&text);
        let int = |key: &str| kv.get(key).and_then(|v| v.parse::<u64>().ok());
        let ms = kv.get("comp_time").and_then(|v| v.parse::<f64>().ok());
        (kv.get("solved") == Some(&"1"), int("soc"), int("soc_lb"), ms.map(|ms| ms / 1000.0))
    } else {
        let row = stats_row(&text);
        let num = |key: &str| row.get(key).and_then(|v| v.parse::<f64>().ok());
        let cost = num("solution cost");
        let bound = num("min f value").filter(|b| *b >= 0.0).map(|b| b.ceil() as u64);
        (cost.is_some_and(|c| c >= 0.0), cost.filter(|c| *c >= 0.0).map(|c| c as u64), bound, num("runtime"))
    };
    if text.is_empty() {
        o.status = Some(Status::Error);
        o.message = format!("exit {code}, no output file");
        return o;
    }
    o.solve_seconds = own_seconds.unwrap_or(0.0);
    o.lower_bound = bound;
    if solved {
        o.status = Some(Status::Solved);
        o.sum_of_costs = cost;
    } else {
        o.status = Some(Status::Limit);
        o.limit = "time".to_owned();
        o.message = format!("no plan (exit {code})");
    }
    o
}
