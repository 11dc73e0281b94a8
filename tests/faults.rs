//! faults: mapf-drive against a fake solver that fails in every way a real one can
//! (fixtures/fake-solver), and against SIGINT, SIGTERM and SIGHUP. Each case must be
//! reported as what it is (never as UNSAT), a hang must be killed within the limit + 1 s,
//! and no solver process and no temp file may survive.

use crate::util::{bin, leftovers, stderr};
use std::path::Path;
use std::process::{Output, Stdio};
use std::time::{Duration, Instant};

const LIMIT: f64 = 2.0;

/// Returns whether a live (non-zombie) process is left in process group `pgid`. A
/// zombie counts as gone: it runs nothing, and whether one lingers depends on this
/// machine's init reaping orphans, not on mapf-drive.
fn group_alive(pgid: i32) -> bool {
    // Let the kernel deliver the last SIGKILL before looking.
    std::thread::sleep(Duration::from_millis(100));
    let Ok(procs) = std::fs::read_dir("/proc") else { return false };
    procs.filter_map(Result::ok).any(|p| {
        let Ok(stat) = std::fs::read_to_string(p.path().join("stat")) else { return false };
        // pid (comm) state ppid pgrp ...; comm may hold spaces, so split after the last ')'.
        let Some((_, rest)) = stat.rsplit_once(')') else { return false };
        let fields: Vec<&str> = rest.split_whitespace().collect();
        fields.len() > 2 && fields[0] != "Z" && fields[2] == pgid.to_string()
    })
}

/// Returns the process groups of the fakes that ran (one line each).
fn read_pids(path: &Path) -> Vec<i32> {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    text.lines().filter_map(|l| l.trim().parse().ok()).collect()
}

/// Runs mapf-drive on the pocket fixture with `solver`, TMPDIR in a fresh folder;
/// returns the output, the elapsed time and the fakes' process groups.
fn drive(solver: &str, envs: &[(&str, &str)]) -> (Output, Duration, Vec<i32>) {
    drive_on(&["--scen", "fixtures/tiny/pocket.scen"], solver, envs)
}

/// [`drive`] on the instance that `instance` flags name.
fn drive_on(instance: &[&str], solver: &str, envs: &[(&str, &str)]) -> (Output, Duration, Vec<i32>) {
    let tmp = tempfile::tempdir().expect("tempdir");
    let pidfile = tmp.path().join("pid");
    let solver_tmp = tmp.path().join("tmp");
    std::fs::create_dir(&solver_tmp).expect("tmp");
    let mut cmd = bin("mapf-drive");
    cmd.args(instance)
        // The fake reads Delta from the header of the paper's formulas.
        .args(["--solver", solver, "--solver-timeout", &LIMIT.to_string(), "-q", "--engine", "classic"])
        .env("TMPDIR", &solver_tmp)
        .env("FAKE_SOLVER_PIDFILE", &pidfile);
    for (k, v) in envs {
        cmd.env(k, v);
    }
    let t0 = Instant::now();
    let out = cmd.stdin(Stdio::null()).output().expect("run mapf-drive");
    let elapsed = t0.elapsed();
    let leftovers: Vec<_> = std::fs::read_dir(&solver_tmp).expect("tmp").collect();
    assert!(leftovers.is_empty(), "{solver}: temp files left: {leftovers:?}");
    (out, elapsed, read_pids(&pidfile))
}

#[test]
fn every_fault_is_reported_as_itself() {
    // (mode, exit code, words the message must contain)
    let cases: &[(&str, i32, &str)] = &[
        ("segv", 3, "signal 11"),
        ("hang", 4, "time limit"),
        ("sleep", 4, "time limit"),
        ("garbage", 3, "garbage"),
        ("sat-no-v", 3, "without a complete model"),
        ("wrong-model", 3, "wrong model"),
        ("truncated-v", 3, "complete model"),
        ("exit15", 3, "exit code 15"),
        ("exit143", 3, "exit code 143"),
        ("close-stdout", 3, "no status line"),
        ("flood", 4, "without an answer"),
    ];
    for &(mode, code, words) in cases {
        let (out, elapsed, pgids) = drive(&format!("fixtures/fake-solver {mode} {{}}"), &[]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(code), "{mode}: {stderr}");
        assert!(stderr.contains(words), "{mode}: expected {words:?} in {stderr}");
        assert!(!stderr.contains("UNSAT"), "{mode} reported as UNSAT: {stderr}");
        if code == 4 {
            // A limit writes what was proved, and the best plan the constructive planner
            // found beside the solver, never one from the faulty solver.
            let result: serde_json::Value = serde_json::from_slice(&out.stdout).expect("limit result JSON");
            assert_eq!(result["status"], "limit", "{mode}: {result}");
            assert!(result["lower_bound"].is_u64(), "{mode}: {result}");
            if result["agents"] != serde_json::json!([]) {
                let text = serde_json::to_vec(&result).expect("json");
                let v = crate::util::run(
                    bin("mapf-validate").args(["--scen", "fixtures/tiny/pocket.scen", "-"]),
                    &text,
                );
                assert_eq!(v.status.code(), Some(0), "{mode}: {}", String::from_utf8_lossy(&v.stdout));
            }
        } else {
            assert!(out.stdout.is_empty(), "{mode}: a plan was written");
        }
        assert!(elapsed.as_secs_f64() < LIMIT + 1.5, "{mode} took {elapsed:?}");
        assert!(!pgids.is_empty(), "{mode}: the fake never ran");
        for pgid in pgids {
            assert!(!group_alive(pgid), "{mode}: solver processes survive in group {pgid}");
        }
    }
}

/// Runs the search with two jobs and the fake's per-Delta `plan` (`DELTA=ACTION ...`,
/// fixtures/fake-solver): every Delta it leaves out hangs and must be cancelled
/// (killed) once a smaller SAT Delta makes it moot, leaving the answer of a search one
/// at a time.
fn cancelled_speculation(instance: &[&str], plan: &str, cost: u64, lower_bound: u64) {
    let solver = "fixtures/fake-solver plan {}";
    let envs = [("FAKE_SOLVER_PLAN", plan)];
    let (out, elapsed, pgids) = drive_on(&[instance, &["--jobs", "2"]].concat(), solver, &envs);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    let plan: serde_json::Value = serde_json::from_slice(&out.stdout).expect("plan JSON");
    assert_eq!(plan["sum_of_costs"], cost, "{plan}");
    assert_eq!(plan["lower_bound"], lower_bound, "{plan}");
    assert!(elapsed.as_secs_f64() < LIMIT, "cancelling took {elapsed:?}");
    assert!(pgids.len() >= 2, "no speculative call ran: {pgids:?}");
    for pgid in pgids {
        assert!(!group_alive(pgid), "solver processes survive in group {pgid}");
    }
}

#[test]
fn a_sat_delta_cancels_the_larger_one() {
    // Delta* = 0 here: Delta 1 runs beside it and hangs.
    let instance = ["--scen", "fixtures/random-32-32-10-random-1.scen", "--agents", "3"];
    cancelled_speculation(&instance, "0=real", 76, 76);
}

#[test]
fn a_failure_is_not_excused_by_a_larger_unsat() {
    // Delta 0 crashes after Delta 1 said UNSAT: one at a time the search fails at Delta 0,
    // and so it must with two jobs, whatever order the answers come in (Delta 1's UNSAT
    // would decide Delta 0, but --jobs must not turn a failure into a plan). Then Delta
    // 1 crashes after Delta 2 said UNSAT.
    for plan in ["0=0.3+segv 1=unsat", "0=unsat 1=0.3+segv 2=unsat"] {
        for jobs in ["1", "2"] {
            let envs = [("FAKE_SOLVER_PLAN", plan)];
            let instance = ["--scen", "fixtures/tiny/pocket.scen", "--jobs", jobs];
            let (out, _, pgids) = drive_on(&instance, "fixtures/fake-solver plan {}", &envs);
            let stderr = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(3), "{plan} --jobs {jobs}: {stderr}");
            assert!(stderr.contains("signal 11"), "{plan} --jobs {jobs}: {stderr}");
            for pgid in pgids {
                assert!(!group_alive(pgid), "solver processes survive in group {pgid}");
            }
        }
    }
}

/// Starts mapf-drive with a hanging fake, sends `signal` once the fake runs, and
/// checks the exit code, the clean-up and that the limit result was written.
fn interrupt_with(signal: i32, code: i32) {
    let tmp = tempfile::tempdir().expect("tempdir");
    let pidfile = tmp.path().join("pid");
    let solver_tmp = tmp.path().join("tmp");
    std::fs::create_dir(&solver_tmp).expect("tmp");
    let plan = tmp.path().join("plan.json");
    let child = bin("mapf-drive")
        .args(["--scen", "fixtures/tiny/pocket.scen", "--solver", "fixtures/fake-solver hang {}", "-o"])
        .arg(&plan)
        .env("TMPDIR", &solver_tmp)
        .env("FAKE_SOLVER_PIDFILE", &pidfile)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn");
    let t0 = Instant::now();
    while read_pids(&pidfile).is_empty() {
        assert!(t0.elapsed() < Duration::from_secs(20), "the fake solver never started");
        std::thread::sleep(Duration::from_millis(20));
    }
    let pid = i32::try_from(child.id()).expect("pid");
    // SAFETY: sending a signal to our own child.
    unsafe { libc::kill(pid, signal) };
    let t1 = Instant::now();
    let out = child.wait_with_output().expect("wait");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(code), "{stderr}");
    assert!(stderr.contains("interrupted"), "{stderr}");
    assert!(t1.elapsed() < Duration::from_secs(3), "took {:?} to stop", t1.elapsed());
    for pgid in read_pids(&pidfile) {
        assert!(!group_alive(pgid), "a solver survived the interrupt");
    }
    // The limit result is written: the best plan the constructive planner found.
    let result: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&plan).expect("the limit result")).expect("json");
    assert_eq!(result["status"], "limit", "{result}");
    assert!(result["limit"].as_str().is_some_and(|r| r.contains("interrupted")), "{result}");
    let left: Vec<_> =
        std::fs::read_dir(tmp.path()).expect("dir").map(|e| e.expect("entry").file_name()).collect();
    assert_eq!(left.len(), 3, "leftovers beside the plan: {left:?}"); // pid, tmp, plan.json
    assert_eq!(std::fs::read_dir(&solver_tmp).expect("tmp").count(), 0, "temp files left");
}

#[test]
fn sigint_stops_the_solver_and_exits_130() {
    interrupt_with(libc::SIGINT, 130);
}

#[test]
fn sigterm_stops_the_solver_and_exits_143() {
    interrupt_with(libc::SIGTERM, 143);
}

#[test]
fn sigint_stops_the_embedded_solver() {
    // Searches the embedded solver needs many seconds for, in both engines (the default
    // one without the techniques that make this instance easy); SIGINT must end each at once.
    // (No planner: its incumbent proves this optimum within a second.)
    let engines: [&[&str]; 2] = [
        &["--engine", "classic", "--no-planner"],
        &[
            "--no-independence",
            "--no-lazy-widening",
            "--no-lower-bound",
            "--no-lazy-conflicts",
            "--no-planner",
        ],
    ];
    for engine in engines {
        let child = bin("mapf-drive")
            .args(["--scen", "fixtures/random-32-32-10-random-1.scen", "--agents", "100"])
            .args(engine)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("spawn");
        std::thread::sleep(Duration::from_millis(1500));
        let pid = i32::try_from(child.id()).expect("pid");
        // SAFETY: sending a signal to our own child.
        unsafe { libc::kill(pid, libc::SIGINT) };
        let t1 = Instant::now();
        let out = child.wait_with_output().expect("wait");
        assert_eq!(out.status.code(), Some(130), "{engine:?}: {}", String::from_utf8_lossy(&out.stderr));
        // What is written is the whole limit result, with the best plan found.
        let result: serde_json::Value = serde_json::from_slice(&out.stdout).expect("a limit result");
        assert_eq!(result["status"], "limit", "{engine:?}: {result}");
        assert!(t1.elapsed() < Duration::from_secs(2), "{engine:?}: took {:?}", t1.elapsed());
    }
}

#[test]
fn sighup_is_a_clean_stop_that_leaves_no_temp_file() {
    let dir = tempfile::tempdir().unwrap();
    let tmp = dir.path().join("tmp");
    std::fs::create_dir(&tmp).unwrap();
    let pidfile = dir.path().join("pid");
    let plan = dir.path().join("plan.json");
    let child = bin("mapf-drive")
        .args(["--scen", "fixtures/tiny/pocket.scen", "--solver", "fixtures/fake-solver hang {}", "-o"])
        .arg(&plan)
        .env("TMPDIR", &tmp)
        .env("FAKE_SOLVER_PIDFILE", &pidfile)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while !pidfile.exists() || std::fs::read_to_string(&pidfile).unwrap().trim().is_empty() {
        assert!(t0.elapsed() < Duration::from_secs(20), "the fake solver never started");
        std::thread::sleep(Duration::from_millis(20));
    }
    // SAFETY: a signal to our own child.
    unsafe { libc::kill(i32::try_from(child.id()).unwrap(), libc::SIGHUP) };
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(129), "{}", stderr(&o));
    assert!(stderr(&o).contains("interrupted by SIGHUP"), "{}", stderr(&o));
    // mapf-drive writes its limit result on a signal: whole, or not at all.
    if plan.exists() {
        let text = std::fs::read_to_string(&plan).unwrap();
        assert!(text.contains("\"status\": \"limit\"") && text.contains("interrupted by SIGHUP"), "{text}");
    }
    assert!(leftovers(dir.path()).is_empty(), "{:?}", leftovers(dir.path()));
    assert_eq!(std::fs::read_dir(&tmp).unwrap().count(), 0, "the solver's formula was left");
}
