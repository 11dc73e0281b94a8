//! Runs one row: `mapf-drive` as a child process with its own peak memory, then
//! `mapf-validate` on the plan it wrote, then an estimate of the time the external
//! solver presets spent writing DIMACS (which `mapf-drive` counts as solving).
//!
//! The child is reaped with `wait4`, so its peak resident set is its own and includes
//! the solver processes it waited for (Linux reports the larger of the two). A
//! watchdog kills its process group 15 s after `--timeout` in case it hangs.

use crate::matrix::Config;
use mapf_sat::algorithm::Algorithm;
use mapf_sat::amo::Amo;
use mapf_sat::cardinality::Cardinality;
use mapf_sat::distances::Distances;
use mapf_sat::encode::{self, Params};
use mapf_sat::instance::movingai;
use mapf_sat::Model;
use serde_json::Value;
use std::fs::File;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// What the runner needs to know about this machine.
pub struct Env {
    /// `mapf-drive`.
    pub drive: PathBuf,
    /// `mapf-validate`.
    pub validate: PathBuf,
    /// The MovingAI folder (holds `maps/` and `scen/`).
    pub root: PathBuf,
    /// `--timeout` given to `mapf-drive`, in seconds.
    pub timeout: f64,
    /// Scratch folder for plans, stderr and the write estimate.
    pub scratch: PathBuf,
}

/// How a row ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Status {
    /// A plan was found and `mapf-validate` accepted it.
    Solved,
    /// `mapf-drive` reached its time limit (exit 4).
    Timeout,
    /// Not run: a smaller K of the same ladder was not solved.
    Skipped,
    /// `mapf-validate` rejected the plan: a bug, reported loudly.
    Invalid(String),
    /// Anything else: a crash, a solver failure, a missing file.
    Failed(String),
}

impl Status {
    /// Returns the one word of the CSV's `status` column.
    pub fn word(&self) -> &'static str {
        match self {
            Status::Solved => "solved",
            Status::Timeout => "timeout",
            Status::Skipped => "skipped",
            Status::Invalid(_) => "INVALID",
            Status::Failed(_) => "failed",
        }
    }

    /// Returns the message of an invalid or failed row (empty otherwise).
    pub fn message(&self) -> &str {
        match self {
            Status::Invalid(m) | Status::Failed(m) => m,
            _ => "",
        }
    }
}

/// One solved formula, as `mapf-drive` reported it.
#[derive(Debug, Clone, Default)]
pub struct Iter {
    /// Delta.
    pub delta: u32,
    /// Horizon mu.
    pub mu: u32,
    /// Delta' (`None`: no cost bound).
    pub delta_prime: Option<u64>,
    /// Variables.
    pub vars: u64,
    /// Clauses.
    pub clauses: u64,
    /// Encoding time (MDDs, clauses, header).
    pub encode: f64,
    /// Solver call time (writing the DIMACS file included for external solvers).
    pub solve: f64,
}

/// What one row measured.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// How it ended.
    pub status: Status,
    /// Wall-clock seconds of the `mapf-drive` process.
    pub wall: f64,
    /// Peak resident set of `mapf-drive` and its solver processes, in KiB.
    pub peak_kib: u64,
    /// Claims of the plan.
    pub sum_of_costs: Option<u64>,
    /// Proven lower bound on the optimal sum of costs.
    pub lower_bound: Option<u64>,
    /// Makespan of the plan.
    pub makespan: Option<u64>,
    /// The finished iterations (from the plan, or from stderr when there is no plan).
    pub iters: Vec<Iter>,
    /// Seconds spent writing DIMACS files, measured again in-process (0 for embedded).
    pub write: f64,
    /// Wall seconds of every run of the row (`--repeat`); the fields above are the fastest's.
    pub runs: Vec<f64>,
    /// The encoding share a `results.csv` holds (`--report`): its seconds are rounded to
    /// milliseconds, too coarse to compute the share of a fast row again.
    pub stored_share: Option<f64>,
}

impl Outcome {
    /// Returns a row that was not run.
    pub fn skipped() -> Outcome {
        Outcome {
            status: Status::Skipped,
            wall: 0.0,
            peak_kib: 0,
            sum_of_costs: None,
            lower_bound: None,
            makespan: None,
            iters: Vec::new(),
            write: 0.0,
            runs: Vec::new(),
            stored_share: None,
        }
    }

    /// Returns seconds spent encoding (all iterations).
    pub fn encode(&self) -> f64 {
        self.iters.iter().fold(0.0, |s, i| s + i.encode)
    }

    /// Returns seconds spent in solver calls (all iterations).
    pub fn solve(&self) -> f64 {
        self.iters.iter().fold(0.0, |s, i| s + i.solve)
    }

    /// Returns the share of the work spent building and writing formulas against solving
    /// them, if anything ran: (encode + write) / (encode + write + solver), summed over the
    /// iterations, where the solver's part is `solve - write` (`mapf-drive` times an
    /// external solver's DIMACS writing inside its call). Not over the wall time: under
    /// `--jobs` one Delta's encoding overlaps another's solving, so the iterations' times
    /// add up to more than the wall time.
    /// A row read back from a CSV returns the share the CSV stored.
    pub fn encode_share(&self) -> Option<f64> {
        if let Some(share) = self.stored_share {
            return Some(share);
        }
        let building = self.encode() + self.write;
        let work = self.encode() + self.solve().max(self.write);
        (work > 0.0 && !self.iters.is_empty()).then(|| building / work)
    }
}

/// Returns the path of `scen` (a file stem) in the benchmark folder.
pub fn scen_path(env: &Env, scen: &str) -> PathBuf {
    env.root.join("scen").join(format!("{scen}.scen"))
}

/// Runs `config` on the first `k` agents of `scen` and validates the plan.
pub fn run(env: &Env, config: &Config, scen: &str, k: usize) -> Outcome {
    let mut out = Outcome::skipped();
    let scen_file = scen_path(env, scen);
    if !scen_file.exists() {
        out.status = Status::Failed(format!("no such scen file: {}", scen_file.display()));
        return out;
    }
    let plan = env.scratch.join("plan.json");
    let err_path = env.scratch.join("stderr.txt");
    let _ = std::fs::remove_file(&plan);
    let mut cmd = Command::new(&env.drive);
    cmd.arg("--scen").arg(&scen_file).args(["--agents", &k.to_string()]);
    cmd.args(["--timeout", &env.timeout.to_string()]).arg("-o").arg(&plan);
    cmd.args(config.drive_args());
    let argv: Vec<String> = std::iter::once(env.drive.display().to_string())
        .chain(cmd.get_args().map(|a| a.to_string_lossy().into_owned()))
        .collect();
    let stderr = match File::create(&err_path) {
        Ok(f) => f,
        Err(e) => {
            out.status = Status::Failed(format!("{}: {e}", err_path.display()));
            return out;
        }
    };
    cmd.stdin(Stdio::null()).stdout(Stdio::null()).stderr(stderr).process_group(0);
    let t0 = Instant::now();
    let (code, peak_kib) = match spawn_and_wait(&mut cmd, Duration::from_secs_f64(env.timeout + 15.0)) {
        Ok(r) => r,
        Err(e) => {
            out.status = Status::Failed(format!("running {}: {e}", env.drive.display()));
            return out;
        }
    };
    out.wall = t0.elapsed().as_secs_f64();
    out.runs = vec![out.wall];
    out.peak_kib = peak_kib;
    let err_text = std::fs::read_to_string(&err_path).unwrap_or_default();
    out.iters = err_text.lines().filter_map(progress_line).collect();
    let error_line = err_text.lines().find(|l| l.starts_with("mapf-drive: error:")).unwrap_or("").to_owned();
    out.status = match code {
        Exit::Code(0) => Status::Solved,
        Exit::Code(4) => Status::Timeout,
        Exit::Code(c) => Status::Failed(format!("mapf-drive exit {c}: {error_line}")),
        Exit::Signal(s) => Status::Failed(format!("mapf-drive killed by signal {s}")),
    };
    if out.status == Status::Solved {
        match read_plan(&plan, &mut out) {
            Ok(()) => out.status = validate(env, &scen_file, k, config, &plan),
            Err(e) => out.status = Status::Invalid(format!("plan file: {e}")),
        }
    }
    if config.solver != "embedded" {
        out.write = write_seconds(env, config, &scen_file, k, &out.iters, &argv).unwrap_or(0.0);
    }
    out
}

/// How a child ended.
enum Exit {
    Code(i32),
    Signal(i32),
}

/// Spawns `cmd`, reaps it with `wait4` and returns how it ended and its peak RSS (KiB).
/// Kills its process group after `hard`.
fn spawn_and_wait(cmd: &mut Command, hard: Duration) -> std::io::Result<(Exit, u64)> {
    let child = cmd.spawn()?;
    let pid = child.id() as libc::pid_t;
    let (tx, rx) = mpsc::channel::<()>();
    let dog = std::thread::spawn(move || {
        if let Err(mpsc::RecvTimeoutError::Timeout) = rx.recv_timeout(hard) {
            // SAFETY: plain syscall; the group is the child's own (process_group(0)).
            unsafe {
                libc::kill(-pid, libc::SIGKILL);
            }
        }
    });
    let mut status: libc::c_int = 0;
    // SAFETY: rusage is plain old data; wait4 fills it in.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    loop {
        // SAFETY: pid is our child, status and usage are valid for writes.
        let r = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
        if r == pid {
            break;
        }
        let e = std::io::Error::last_os_error();
        if e.kind() != std::io::ErrorKind::Interrupted {
            let _ = tx.send(());
            return Err(e);
        }
    }
    let _ = tx.send(());
    let _ = dog.join();
    drop(child);
    let exit = if libc::WIFSIGNALED(status) {
        Exit::Signal(libc::WTERMSIG(status))
    } else {
        Exit::Code(libc::WEXITSTATUS(status))
    };
    Ok((exit, u64::try_from(usage.ru_maxrss).unwrap_or(0)))
}

/// Parses one progress line of `mapf-drive`:
/// `delta 0  mu 53  delta' 0  vars 6185  clauses 6958  encode 0.002s  solve 0.005s  UNSAT`.
fn progress_line(line: &str) -> Option<Iter> {
    let t: Vec<&str> = line.split_whitespace().collect();
    if t.len() != 15 || t[0] != "delta" || t[2] != "mu" || t[6] != "vars" || t[12] != "solve" {
        return None;
    }
    Some(Iter {
        delta: t[1].parse().ok()?,
        mu: t[3].parse().ok()?,
        delta_prime: t[5].parse().ok(),
        vars: t[7].parse().ok()?,
        clauses: t[9].parse().ok()?,
        encode: t[11].trim_end_matches('s').parse().ok()?,
        solve: t[13].trim_end_matches('s').parse().ok()?,
    })
}

/// Reads the claims and iterations of a plan file into `out`.
fn read_plan(path: &Path, out: &mut Outcome) -> Result<(), String> {
    let text = std::fs::read_to_string(path).map_err(|e| e.to_string())?;
    let v: Value = serde_json::from_str(&text).map_err(|e| e.to_string())?;
    out.sum_of_costs = v["sum_of_costs"].as_u64();
    out.lower_bound = v["lower_bound"].as_u64();
    out.makespan = v["makespan"].as_u64();
    let iters = v["iterations"].as_array().ok_or("no iterations")?;
    out.iters = iters
        .iter()
        .map(|i| Iter {
            delta: i["delta"].as_u64().unwrap_or(0) as u32,
            mu: i["mu"].as_u64().unwrap_or(0) as u32,
            delta_prime: i["delta_prime"].as_u64(),
            vars: i["variables"].as_u64().unwrap_or(0),
            clauses: i["clauses"].as_u64().unwrap_or(0),
            encode: i["encode_seconds"].as_f64().unwrap_or(0.0),
            solve: i["solve_seconds"].as_f64().unwrap_or(0.0),
        })
        .collect();
    if out.sum_of_costs.is_none() || out.lower_bound.is_none() {
        return Err("no sum_of_costs or lower_bound".into());
    }
    Ok(())
}

/// Runs `mapf-validate` on the plan: [`Status::Solved`] if it says valid.
fn validate(env: &Env, scen: &Path, k: usize, config: &Config, plan: &Path) -> Status {
    let out = Command::new(&env.validate)
        .arg("--scen")
        .arg(scen)
        .args(["--agents", &k.to_string(), "--model", config.model])
        .arg(plan)
        .output();
    match out {
        Ok(o) if o.status.success() => Status::Solved,
        Ok(o) => Status::Invalid(format!(
            "mapf-validate: {}{}",
            String::from_utf8_lossy(&o.stdout).trim(),
            String::from_utf8_lossy(&o.stderr).trim()
        )),
        Err(e) => Status::Invalid(format!("mapf-validate did not run: {e}")),
    }
}

fn parse_enum<T: clap::ValueEnum>(s: &str) -> Result<T, String> {
    T::from_str(s, false)
}

/// Returns the seconds an external preset spent writing the row's DIMACS files: each
/// finished iteration's formula is rebuilt with the library and written, header and
/// all, to a fresh file in the scratch folder (in the system temp folder, as the
/// presets' files are), best of 3.
fn write_seconds(
    env: &Env,
    config: &Config,
    scen: &Path,
    k: usize,
    iters: &[Iter],
    argv: &[String],
) -> Result<f64, String> {
    if iters.is_empty() {
        return Ok(0.0);
    }
    let instance = movingai::load(None, scen, Some(k)).map_err(|e| e.to_string())?;
    let dist = Distances::new(&instance).map_err(|e| e.to_string())?;
    let algorithm = Algorithm::from_name(config.algo.name()).ok_or("algorithm")?;
    let model: Model = parse_enum(config.model)?;
    let amo: Amo = parse_enum(config.amo)?;
    let cardinality: Cardinality = parse_enum(config.cardinality)?;
    let mut total = 0.0;
    for it in iters {
        let params = Params {
            model,
            algorithm,
            mu: it.mu,
            delta: it.delta,
            delta_prime: it.delta_prime,
            amo,
            one_position: config.one_position,
            cardinality,
        };
        let enc = encode::encode(&instance, &dist, &params).map_err(|e| e.to_string())?;
        let comments = mapf_sat::header::comments("mapf-drive", argv, &instance, &dist, &enc);
        // As the presets do: a fresh temp file in the system temp folder. Its removal
        // (on drop) is not timed, as the presets remove theirs after the solver ran.
        // Best of 3: creating a file can wait behind other processes' disk writes, and
        // that wait happens at some other moment than the row's own writes did.
        let mut best = f64::MAX;
        for _ in 0..3 {
            let t0 = Instant::now();
            let mut file = tempfile::Builder::new()
                .prefix("mapf-sat-")
                .suffix(".cnf")
                .tempfile_in(&env.scratch)
                .map_err(|e| e.to_string())?;
            enc.cnf.write_dimacs(&comments, &mut file).map_err(|e| e.to_string())?;
            best = best.min(t0.elapsed().as_secs_f64());
            drop(file);
        }
        total += best;
    }
    Ok(total)
}
