//! The one code path for child processes (SAT solvers, proof checkers, `mapf-batch`'s
//! `mapf-drive` and `mapf-validate` runs): spawn, feed, drain, limit, kill, reap.
//!
//! The child runs in its own process group. Its stdout is read whole and its stderr
//! kept as a tail, each on its own thread, and its input (a formula, or bytes) is
//! written on a third, so a chatty or slow child cannot deadlock the call. A fourth
//! thread reaps the leader with `wait4`, which also gives its peak resident set (the
//! larger of its own and that of the descendants it waited for). The call waits on the
//! wall clock, polling for SIGINT/SIGTERM ([`crate::interrupt`]) and the job's cancel
//! flag; at the limit, on a signal or a cancel the whole group gets SIGTERM, then
//! SIGKILL after [`TERM_GRACE`]. Whichever way the call ends, the leader is reaped and
//! the rest of its group killed before it returns (a guard does this on early returns
//! too). On Linux the child also gets SIGTERM if the calling thread dies first
//! (`PR_SET_PDEATHSIG`), so a killed `mapf-drive` leaves no solver running. A memory
//! limit is the child's address-space limit (`RLIMIT_AS`, set between fork and exec),
//! which its own children inherit one by one. With one, the child also gets
//! `MALLOC_ARENA_MAX=2` unless the environment sets it: glibc reserves 64 MiB of address
//! space per thread's malloc arena, so a two-thread `mapf-drive` using 22 MiB failed a
//! 100 MiB cap about one run in three.
//!
//! Not handled: a grandchild that leaves the group (`setsid`) and keeps the pipes open
//! makes the readers wait for it.

use super::{Cancel, Exit, SolverError};
use crate::cnf::Cnf;
use crate::interrupt::Interrupt;
use std::ffi::OsString;
use std::io::{self, Read};
use std::os::unix::process::CommandExt;
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::thread;
use std::time::{Duration, Instant};

/// How long a timed-out solver gets between SIGTERM and SIGKILL.
pub const TERM_GRACE: Duration = Duration::from_secs(1);

/// How often a wait looks for a pending SIGINT/SIGTERM.
const POLL: Duration = Duration::from_millis(50);

/// How much of stderr is kept: at most this many bytes...
const TAIL_BYTES: usize = 4096;
/// ...and this many lines.
const TAIL_LINES: usize = 20;

/// One solver run.
pub(crate) struct Job<'a> {
    /// The solver's name, for errors.
    pub solver: &'a str,
    /// The program to run.
    pub program: &'a str,
    /// Its arguments.
    pub args: Vec<OsString>,
    /// What to write to its stdin; `None` gives the child an empty stdin.
    pub stdin: Option<Input<'a>>,
    /// The wall-clock limit.
    pub timeout: Option<Duration>,
    /// Kills the run when raised, like a signal does.
    pub cancel: &'a Cancel,
    /// The run's stop flag: a signal, or the run's own, kills it too.
    pub interrupt: &'a Interrupt,
    /// The child's address-space limit in bytes (`RLIMIT_AS`); `None`: none.
    pub memory: Option<u64>,
    /// Environment variables the child gets beside the inherited ones.
    pub env: Vec<(&'static str, OsString)>,
    /// The processors the child may run on (its CPU affinity); `None`: the parent's.
    pub cpus: Option<&'a [usize]>,
}

/// What a child reads on its stdin.
#[derive(Clone, Copy)]
pub(crate) enum Input<'a> {
    /// A formula, written as DIMACS with its header comments.
    Formula(&'a Cnf, &'a [String]),
    /// These bytes.
    Bytes(&'a [u8]),
}

/// How a run ended.
pub(crate) struct Finished {
    /// The exit status, or `None` if the time limit was reached and the group killed.
    pub exit: Option<Exit>,
    /// Everything the child printed on stdout.
    pub stdout: String,
    /// The last lines of its stderr.
    pub stderr_tail: String,
    /// Writing the formula to stdin failed (e.g. the child exited before reading it).
    pub stdin_error: Option<io::Error>,
    /// The peak resident set of the child (or of a descendant it waited for), in KiB.
    pub peak_kib: u64,
}

/// The spawned child's process group; dropping it unreaped kills the group (the
/// reaper thread then reaps the leader).
struct Group {
    pgid: libc::pid_t,
    reaped: bool,
}

/// How the leader ended, as `wait4` reports it.
struct Reaped {
    exit: Exit,
    peak_kib: u64,
}

impl Group {
    /// Sends `signal` to every process in the group; a group that is gone is fine.
    fn signal(&self, signal: libc::c_int) {
        // SAFETY: kill(2) has no memory effects; a negative pid names the group that
        // `process_group(0)` made with the leader's pid.
        unsafe {
            libc::kill(-self.pgid, signal);
        }
    }

    /// Waits for the reaper's report, killing the group at `timeout`, when
    /// SIGINT/SIGTERM arrives (see [`crate::interrupt`]) or when `cancel` is raised;
    /// `None` if it was killed.
    fn wait(
        &mut self,
        reaper: &mpsc::Receiver<io::Result<Reaped>>,
        timeout: Option<Duration>,
        cancel: &Cancel,
        interrupt: &Interrupt,
    ) -> io::Result<(Option<Exit>, u64)> {
        let gone = || io::Error::other("the reaper thread stopped");
        let deadline = timeout.and_then(|t| Instant::now().checked_add(t));
        let (finished, reaped) = loop {
            let slice = match deadline {
                Some(at) => at.saturating_duration_since(Instant::now()).min(POLL),
                None => POLL,
            };
            match reaper.recv_timeout(slice) {
                Ok(reaped) => break (true, reaped?),
                Err(mpsc::RecvTimeoutError::Disconnected) => return Err(gone()),
                Err(mpsc::RecvTimeoutError::Timeout) => {}
            }
            if interrupt.pending().is_some()
                || cancel.is_raised()
                || deadline.is_some_and(|at| Instant::now() >= at)
            {
                self.signal(libc::SIGTERM);
                let reaped = match reaper.recv_timeout(TERM_GRACE) {
                    Ok(reaped) => reaped?,
                    Err(_) => {
                        self.signal(libc::SIGKILL);
                        reaper.recv().map_err(|_| gone())??
                    }
                };
                break (false, reaped);
            }
        };
        self.reaped = true;
        // Anything the leader left running in its group goes too. The group id stays
        // reserved while any member lives, so this reaches only our processes.
        self.signal(libc::SIGKILL);
        Ok((finished.then_some(reaped.exit), reaped.peak_kib))
    }
}

impl Drop for Group {
    fn drop(&mut self) {
        if !self.reaped {
            self.signal(libc::SIGKILL);
        }
    }
}

/// Blocks until `pid` (our child) ends and reaps it; returns how it ended and its peak
/// resident set.
fn reap(pid: libc::pid_t) -> io::Result<Reaped> {
    let mut status: libc::c_int = 0;
    // SAFETY: rusage is plain old data, which wait4 fills in.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    loop {
        // SAFETY: pid is our unreaped child; status and usage are valid for writes.
        let r = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
        if r == pid {
            break;
        }
        let e = io::Error::last_os_error();
        if e.kind() != io::ErrorKind::Interrupted {
            return Err(e);
        }
    }
    let exit = if libc::WIFSIGNALED(status) {
        Exit::Signal(libc::WTERMSIG(status))
    } else {
        Exit::Code(libc::WEXITSTATUS(status))
    };
    Ok(Reaped { exit, peak_kib: u64::try_from(usage.ru_maxrss).unwrap_or(0) })
}

/// Runs `job` to its end and returns what it printed and how it ended.
///
/// # Errors
/// [`SolverError::NotFound`] or [`SolverError::Spawn`] if the program cannot start,
/// [`SolverError::Io`] if waiting for it or reading its output fails.
pub(crate) fn run(job: &Job<'_>) -> Result<Finished, SolverError> {
    let mut command = Command::new(job.program);
    command
        .args(&job.args)
        .stdin(if job.stdin.is_some() { Stdio::piped() } else { Stdio::null() })
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .process_group(0);
    if job.memory.is_some() {
        if std::env::var_os("MALLOC_ARENA_MAX").is_none() {
            command.env("MALLOC_ARENA_MAX", "2");
        }
        // A capped child that runs out of memory says so in one line; a backtrace after
        // it would push that line out of the kept tail.
        command.env("RUST_BACKTRACE", "0");
    }
    command.envs(job.env.iter().map(|(k, v)| (k, v)));
    #[cfg(target_os = "linux")]
    {
        // SAFETY: getpid has no preconditions; the closure runs between fork and exec
        // and calls only async-signal-safe functions (prctl, getppid, setrlimit, _exit).
        let memory = job.memory.map(|bytes| libc::rlimit { rlim_cur: bytes, rlim_max: bytes });
        let cpus = job.cpus.map(cpu_set);
        unsafe {
            let parent = libc::getpid();
            command.pre_exec(move || {
                if libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM) != 0 {
                    return Err(io::Error::last_os_error());
                }
                if libc::getppid() != parent {
                    libc::_exit(1);
                }
                if let Some(limit) = &memory {
                    if libc::setrlimit(libc::RLIMIT_AS, limit) != 0 {
                        return Err(io::Error::last_os_error());
                    }
                }
                if let Some(set) = &cpus {
                    if libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), set) != 0 {
                        return Err(io::Error::last_os_error());
                    }
                }
                Ok(())
            });
        }
    }
    let mut child = command.spawn().map_err(|source| match source.kind() {
        io::ErrorKind::NotFound => SolverError::NotFound { program: job.program.to_string() },
        _ => SolverError::Spawn { program: job.program.to_string(), source },
    })?;
    let io_error = |what: &'static str| {
        move |source| SolverError::Io { solver: job.solver.to_string(), what: what.to_string(), source }
    };
    let stdin = child.stdin.take();
    let stdout = child.stdout.take();
    let stderr = child.stderr.take();
    let Ok(pgid) = libc::pid_t::try_from(child.id()) else {
        let _ = child.kill();
        let _ = child.wait();
        return Err(io_error("process id")(io::Error::other("pid out of range")));
    };
    // The reaper owns the leader from here on: `Child` is not waited for again.
    drop(child);
    let group = Group { pgid, reaped: false };

    thread::scope(|s| {
        // A thread that cannot be had (a memory cap) fails the run; `group` kills the
        // child when it goes out of scope.
        let spawn_error = io_error("starting a thread");
        let (report, reaper) = mpsc::channel();
        thread::Builder::new()
            .spawn_scoped(s, move || {
                let _ = report.send(reap(pgid));
            })
            .map_err(spawn_error)?;
        let writer = match (job.stdin, stdin) {
            (Some(Input::Formula(cnf, comments)), Some(mut pipe)) => Some(
                thread::Builder::new()
                    .spawn_scoped(s, move || cnf.write_dimacs(comments, &mut pipe))
                    .map_err(io_error("starting a thread"))?,
            ),
            (Some(Input::Bytes(bytes)), Some(mut pipe)) => Some(
                thread::Builder::new()
                    .spawn_scoped(s, move || io::Write::write_all(&mut pipe, bytes))
                    .map_err(io_error("starting a thread"))?,
            ),
            _ => None,
        };
        let out = thread::Builder::new()
            .spawn_scoped(s, move || {
                let mut bytes = Vec::new();
                match stdout {
                    Some(mut pipe) => pipe.read_to_end(&mut bytes).map(|_| bytes),
                    None => Ok(bytes),
                }
            })
            .map_err(io_error("starting a thread"))?;
        let err = thread::Builder::new()
            .spawn_scoped(s, move || stderr.map(tail).unwrap_or_default())
            .map_err(io_error("starting a thread"))?;

        // `group` is dropped at the end of this closure, before the scope joins the
        // threads, so an early return still kills the child and unblocks the readers.
        let mut group = group;
        let (exit, peak_kib) = group
            .wait(&reaper, job.timeout, job.cancel, job.interrupt)
            .map_err(io_error("waiting for the process"))?;
        let stdout = match out.join() {
            Ok(read) => read.map_err(io_error("reading the solver's stdout"))?,
            Err(_) => {
                return Err(io_error("reading the solver's stdout")(io::Error::other("reader panicked")))
            }
        };
        let stderr_tail = err.join().unwrap_or_default();
        let stdin_error = match writer.map(thread::ScopedJoinHandle::join) {
            None | Some(Ok(Ok(()))) => None,
            Some(Ok(Err(e))) => Some(e),
            Some(Err(_)) => Some(io::Error::other("writer panicked")),
        };
        Ok(Finished {
            exit,
            stdout: String::from_utf8_lossy(&stdout).into_owned(),
            stderr_tail,
            stdin_error,
            peak_kib,
        })
    })
}

/// Returns the CPU set of the processors `cpus`.
#[cfg(target_os = "linux")]
fn cpu_set(cpus: &[usize]) -> libc::cpu_set_t {
    // SAFETY: an all-zero cpu_set_t is the empty set; CPU_SET writes within it.
    unsafe {
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        for &cpu in cpus {
            libc::CPU_SET(cpu, &mut set);
        }
        set
    }
}

/// Returns the last [`TAIL_LINES`] lines (at most [`TAIL_BYTES`] bytes) of `reader`,
/// reading it to its end.
fn tail(mut reader: impl Read) -> String {
    let mut kept = Vec::new();
    let mut cut = false;
    let mut buf = [0u8; 8192];
    loop {
        match reader.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => {
                kept.extend_from_slice(buf.get(..n).unwrap_or_default());
                if kept.len() > 2 * TAIL_BYTES {
                    kept.drain(..kept.len() - TAIL_BYTES);
                    cut = true;
                }
            }
            Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
            Err(_) => break,
        }
    }
    if kept.len() > TAIL_BYTES {
        kept.drain(..kept.len() - TAIL_BYTES);
        cut = true;
    }
    let text = String::from_utf8_lossy(&kept);
    let lines: Vec<&str> = text.trim_end().lines().collect();
    let skip = lines.len().saturating_sub(TAIL_LINES);
    let mut out = if cut || skip > 0 { String::from("...\n") } else { String::new() };
    out.push_str(&lines.get(skip..).unwrap_or_default().join("\n"));
    out
}

/// Returns whether `program` (a path, or a name looked up on PATH) is an executable file.
pub(crate) fn on_path(program: &str) -> bool {
    use std::os::unix::fs::PermissionsExt;
    use std::path::Path;
    let executable =
        |p: &Path| p.metadata().is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0);
    if program.contains('/') {
        return executable(Path::new(program));
    }
    std::env::var_os("PATH")
        .is_some_and(|paths| std::env::split_paths(&paths).any(|d| executable(&d.join(program))))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tail_keeps_the_last_lines() {
        let text: String = (1..=30).map(|i| format!("line {i}\n")).collect();
        let t = tail(text.as_bytes());
        assert!(t.starts_with("...\nline 11\n"), "{t}");
        assert!(t.ends_with("line 30"));
        assert_eq!(tail(&b"one\ntwo\n"[..]), "one\ntwo");
    }
}
