//! solver tests: every preset and the embedded solver on real small formulas (SAT
//! and UNSAT, models re-checked here), time limits with the child gone afterwards,
//! command lines, one fake solver per failure kind, no temp file left behind, and the
//! captured outputs in `fixtures/solver-output/` (re-capture with its `capture.sh`).
//!
//! A test whose solver is missing fails when `CI=true` and is skipped with a note
//! otherwise (see `util::require_solver`).

use crate::util::require_solver;
use cli::Error;
use mapf_sat::exit;
use mapf_sat::solver::output::{self, Outcome, OutputError};
use mapf_sat::solver::{check, Answer, Embedded, Exit, External, Limits, Preset, Solve, SolverError};
use mapf_sat::Cnf;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

// ---- helpers -------------------------------------------------------------------

/// PHP(p, p-1): p pigeons in p-1 holes, unsatisfiable.
fn php(p: u32) -> Cnf {
    let h = p - 1;
    let mut cnf = Cnf::new();
    let first = cnf.fresh_block(p * h);
    let var = |i: u32, j: u32| first + (i * h + j) as i32;
    for i in 0..p {
        cnf.add(&(0..h).map(|j| var(i, j)).collect::<Vec<_>>());
    }
    for j in 0..h {
        for a in 0..p {
            for b in a + 1..p {
                cnf.add(&[-var(a, j), -var(b, j)]);
            }
        }
    }
    cnf
}

/// x1 or x2, x1 implies x3, not both x2 and x3 (three models).
fn tiny() -> Cnf {
    let mut cnf = Cnf::new();
    let (a, b, c) = (cnf.fresh(), cnf.fresh(), cnf.fresh());
    cnf.add(&[a, b]);
    cnf.add(&[-a, c]);
    cnf.add(&[-b, -c]);
    cnf
}

/// Random 3-SAT with a planted model: `vars` variables, `clauses` clauses each
/// satisfied by the hidden assignment (so the formula is satisfiable).
fn planted(vars: u32, clauses: usize, mut seed: u64) -> Cnf {
    let mut next = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    let mut cnf = Cnf::new();
    cnf.fresh_block(vars);
    let hidden: Vec<bool> = (0..=vars).map(|_| next() % 2 == 0).collect();
    while cnf.num_clauses() < clauses {
        let mut clause: Vec<i32> = Vec::new();
        while clause.len() < 3 {
            let v = (next() % u64::from(vars)) as i32 + 1;
            if clause.iter().all(|l| l.abs() != v) {
                clause.push(if next() % 2 == 0 { v } else { -v });
            }
        }
        if clause.iter().any(|&l| hidden[l.unsigned_abs() as usize] == (l > 0)) {
            cnf.add(&clause);
        }
    }
    cnf
}

/// Reads a DIMACS file of `fixtures/solver-output/inputs/`.
fn read_dimacs(path: &Path) -> Cnf {
    let text = std::fs::read_to_string(path).unwrap();
    mapf_sat::cnf::parse_dimacs(&text, &path.display().to_string()).unwrap()
}

/// Asserts `answer` is a model of `cnf`, checked here without the library's checker.
fn assert_model(cnf: &Cnf, answer: &Answer) {
    let Answer::Sat(model) = answer else { panic!("expected SAT, got {answer:?}") };
    assert_eq!(model.len(), cnf.num_vars() as usize + 1);
    for (i, clause) in cnf.clauses().enumerate() {
        assert!(
            clause.iter().any(|&l| model[l.unsigned_abs() as usize] == (l > 0)),
            "clause {i} {clause:?} is false"
        );
    }
}

/// Asserts `dir` holds no file (the solver's temp files are gone).
fn assert_empty(dir: &Path) {
    let left: Vec<PathBuf> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
    assert!(left.is_empty(), "temp files left behind: {left:?}");
}

/// Returns whether process `pid` is gone (or a zombie nobody has reaped yet: the
/// orphans of a killed wrapper are reparented to PID 1), waiting up to 3 s.
fn gone(pid: u32) -> bool {
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(3) {
        match std::fs::read_to_string(format!("/proc/{pid}/stat")) {
            Err(_) => return true,
            Ok(stat) if stat.rsplit(')').next().is_some_and(|s| s.trim_start().starts_with('Z')) => {
                return true
            }
            Ok(_) => std::thread::sleep(Duration::from_millis(50)),
        }
    }
    false
}

/// Writes an executable shell script `name` in `dir` and returns its path.
fn script(dir: &Path, name: &str, body: &str) -> String {
    use std::os::unix::fs::PermissionsExt;
    let path = dir.join(name);
    std::fs::write(&path, format!("#!/bin/sh\n{body}\n")).unwrap();
    std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).unwrap();
    path.to_str().unwrap().to_string()
}

fn limit(secs: f64) -> Limits {
    Limits::timeout(Some(Duration::from_secs_f64(secs)))
}

// ---- every preset, and the embedded solver ----------------------------------------

/// Runs the same tests on each preset: SAT with checked models, UNSAT, its own time
/// limit through a command line (the measured "no answer" convention), and no temp
/// file left in the directory it was given.
macro_rules! preset_tests {
    ($($module:ident: $name:literal, own limit $own:literal;)*) => {$(
        mod $module {
            use super::*;

            #[test]
            fn sat_models_check() {
                if !require_solver($name) {
                    return;
                }
                let dir = tempfile::tempdir().unwrap();
                let mut solver = External::preset($name).unwrap().temp_dir(dir.path());
                assert_eq!(solver.name(), $name);
                for cnf in [tiny(), planted(150, 500, 7), planted(400, 1200, 11)] {
                    let answer = solver.solve(&cnf, &["mapf-sat test".into()], &Limits::default()).unwrap();
                    assert_model(&cnf, &answer);
                }
                assert_empty(dir.path());
            }

            #[test]
            fn unsat() {
                if !require_solver($name) {
                    return;
                }
                let dir = tempfile::tempdir().unwrap();
                let mut solver = External::preset($name).unwrap().temp_dir(dir.path());
                for p in [3, 6] {
                    assert_eq!(solver.solve(&php(p), &[], &Limits::default()).unwrap(), Answer::Unsat);
                }
                assert_empty(dir.path());
            }

            #[test]
            fn own_time_limit_is_unknown_not_unsat() {
                if !require_solver($name) {
                    return;
                }
                let dir = tempfile::tempdir().unwrap();
                let line = concat!($name, " ", $own);
                let mut solver = External::command(line).unwrap().temp_dir(dir.path());
                let e = solver.solve(&php(13), &[], &limit(30.0)).unwrap_err();
                assert!(matches!(e, SolverError::Unknown { .. }), "{line}: {e}");
                assert!(e.is_limit());
                assert_eq!(Error::from(e).exit_code(), exit::LIMIT);
                assert_empty(dir.path());
            }
        }
    )*};
}

preset_tests! {
    kissat: "kissat", own limit "--time=1";
    cadical: "cadical", own limit "-t 1";
    minisat: "minisat", own limit "-cpu-lim=1";
    picosat: "picosat", own limit "-L 1";
    cryptominisat5: "cryptominisat5", own limit "--maxtime=1";
}

/// glucose is not packaged here: this runs only where it is installed, even on CI.
#[test]
fn glucose_where_installed() {
    if !Preset::get("glucose").unwrap().installed() {
        assert!(matches!(External::preset("glucose"), Err(SolverError::NotFound { .. })));
        eprintln!("note: glucose is not installed; only its NotFound is tested");
        return;
    }
    let mut solver = External::preset("glucose").unwrap();
    assert_model(&tiny(), &solver.solve(&tiny(), &[], &Limits::default()).unwrap());
    assert_eq!(solver.solve(&php(5), &[], &Limits::default()).unwrap(), Answer::Unsat);
}

#[test]
fn embedded_sat_and_unsat() {
    let mut solver = mapf_sat::from_spec("embedded").unwrap();
    assert_eq!(solver.name(), "embedded");
    for cnf in [tiny(), planted(150, 500, 7), planted(400, 1200, 11)] {
        assert_model(&cnf, &solver.solve(&cnf, &[], &Limits::default()).unwrap());
    }
    for p in [3, 6] {
        assert_eq!(solver.solve(&php(p), &[], &Limits::default()).unwrap(), Answer::Unsat);
    }
    assert_model(&Cnf::new(), &solver.solve(&Cnf::new(), &[], &Limits::default()).unwrap());
}

#[test]
fn embedded_timeout_is_a_limit() {
    let start = Instant::now();
    let e = Embedded::new().solve(&php(12), &[], &limit(0.3)).unwrap_err();
    assert!(matches!(e, SolverError::Timeout { .. }), "{e}");
    assert!(start.elapsed() < Duration::from_secs(3), "took {:?}", start.elapsed());
    assert_eq!(Error::from(e).exit_code(), exit::LIMIT);
}

#[test]
fn embedded_cancel_stops_the_call() {
    let limits = Limits::default();
    let cancel = limits.cancel.clone();
    let start = Instant::now();
    let raiser = std::thread::spawn(move || {
        std::thread::sleep(Duration::from_millis(200));
        cancel.raise();
    });
    let e = Embedded::new().solve(&php(12), &[], &limits).unwrap_err();
    raiser.join().expect("raiser");
    assert!(matches!(e, SolverError::Cancelled { .. }), "{e}");
    assert!(start.elapsed() < Duration::from_secs(2), "took {:?}", start.elapsed());
}

// ---- time limits, kill, clean-up -----------------------------------------------------

#[test]
fn kissat_wall_clock_timeout_is_not_unsat() {
    if !require_solver("kissat") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let mut solver = External::preset("kissat").unwrap().temp_dir(dir.path());
    let start = Instant::now();
    let e = solver.solve(&php(13), &[], &limit(1.0)).unwrap_err();
    assert!(matches!(e, SolverError::Timeout { .. } | SolverError::Unknown { .. }), "{e}");
    assert!(start.elapsed() < Duration::from_secs(1) + mapf_sat::solver::TERM_GRACE + Duration::from_secs(2));
    assert_eq!(Error::from(e).exit_code(), exit::LIMIT);
    assert_empty(dir.path());
}

#[test]
fn timed_out_child_is_gone() {
    if !require_solver("kissat") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let pid_file = dir.path().join("pid");
    let wrap =
        script(dir.path(), "wrap.sh", &format!("echo $$ > {}\nexec kissat -q \"$1\"", pid_file.display()));
    let work = tempfile::tempdir().unwrap();
    let mut solver = External::command(&format!("{wrap} {{}}")).unwrap().temp_dir(work.path());
    let e = solver.solve(&php(13), &[], &limit(1.0)).unwrap_err();
    assert!(matches!(e, SolverError::Timeout { .. }), "{e}");
    let pid: u32 = std::fs::read_to_string(&pid_file).unwrap().trim().parse().unwrap();
    assert!(!Path::new(&format!("/proc/{pid}")).exists(), "solver process {pid} still exists");
    assert_empty(work.path());
}

#[test]
fn timeout_kills_the_whole_process_group() {
    if !require_solver("kissat") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let pid_file = dir.path().join("pid");
    // The shell stays the leader; kissat runs as its child in the same group.
    let body = format!("kissat -q \"$1\" &\necho $! > {}\nwait", pid_file.display());
    let wrap = script(dir.path(), "wrap.sh", &body);
    let work = tempfile::tempdir().unwrap();
    let mut solver = External::command(&format!("{wrap} {{}}")).unwrap().temp_dir(work.path());
    let e = solver.solve(&php(13), &[], &limit(1.0)).unwrap_err();
    assert!(matches!(e, SolverError::Timeout { .. }), "{e}");
    let pid: u32 = std::fs::read_to_string(&pid_file).unwrap().trim().parse().unwrap();
    assert!(gone(pid), "kissat {pid}, a grandchild, survived the kill");
    assert_empty(work.path());
}

// ---- command lines ---------------------------------------------------------------

#[test]
fn command_line_via_stdin_and_via_file() {
    if !require_solver("kissat") {
        return;
    }
    for line in ["kissat -q", "kissat -q {}"] {
        let dir = tempfile::tempdir().unwrap();
        let mut solver = External::command(line).unwrap().temp_dir(dir.path());
        assert_eq!(solver.name(), line);
        let cnf = planted(300, 1000, 3);
        assert_model(&cnf, &solver.solve(&cnf, &[], &Limits::default()).unwrap());
        assert_eq!(solver.solve(&php(5), &[], &Limits::default()).unwrap(), Answer::Unsat);
        assert_empty(dir.path());
    }
}

#[test]
fn big_formula_through_stdin() {
    if !require_solver("kissat") {
        return;
    }
    // ~2 MB of DIMACS, far beyond a pipe's buffer, and easy: every clause has a
    // positive literal, so the all-true assignment (kissat's first phase) satisfies it.
    let mut cnf = Cnf::new();
    cnf.fresh_block(20_000);
    for i in 0..150_000i64 {
        let lit = |x: i64| (x % 20_000 + 1) as i32;
        let (v, a, b) = (lit(i), lit(i * 7919), lit(i * 104_729));
        if a != v && b != v && a != b {
            cnf.add(&[v, -a, -b]);
        }
    }
    let mut solver = mapf_sat::from_spec("kissat -q").unwrap();
    assert_model(&cnf, &solver.solve(&cnf, &[], &limit(60.0)).unwrap());
}

#[test]
fn header_comments_reach_the_solver() {
    if !require_solver("kissat") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let seen = dir.path().join("seen.cnf");
    let wrap = script(dir.path(), "wrap.sh", &format!("cp \"$1\" {}\nexec kissat -q \"$1\"", seen.display()));
    let mut solver = External::command(&format!("{wrap} {{}}")).unwrap();
    let comments = vec!["mapf-sat 0.1".to_string(), String::new(), "agents 2".to_string()];
    solver.solve(&tiny(), &comments, &Limits::default()).unwrap();
    let text = std::fs::read_to_string(&seen).unwrap();
    assert!(text.starts_with("c mapf-sat 0.1\nc\nc agents 2\np cnf 3 3\n"), "{text}");
}

#[test]
fn chatty_solver_does_not_deadlock() {
    if !require_solver("kissat") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    // 4 MB on stderr and 1 MB of c lines on stdout before reading the formula.
    let body = "head -c 4000000 /dev/zero | tr '\\0' x >&2\nyes c | head -n 500000\nexec kissat -q";
    let wrap = script(dir.path(), "chatty.sh", body);
    let mut solver = External::command(&wrap).unwrap();
    let cnf = planted(5_000, 30_000, 9);
    assert_model(&cnf, &solver.solve(&cnf, &[], &limit(60.0)).unwrap());
}

/// The default engine runs only these in process; every other spec is a solver process,
/// which gets the classic loop.
#[test]
fn in_process_names_the_embedded_solvers() {
    for spec in ["embedded", " embedded ", "embedded-cadical"] {
        assert!(mapf_sat::solver::in_process(spec), "{spec}");
    }
    for spec in ["kissat", "cadical", "embedded --x", "sh fixtures/x.sh {}", ""] {
        assert!(!mapf_sat::solver::in_process(spec), "{spec}");
    }
}

#[test]
fn spec_errors() {
    assert!(matches!(mapf_sat::from_spec("  "), Err(SolverError::EmptySpec)));
    let e = mapf_sat::from_spec("no-such-solver-mapf-sat --flag").err().unwrap();
    assert!(matches!(&e, SolverError::NotFound { program } if program == "no-such-solver-mapf-sat"), "{e}");
    assert_eq!(Error::from(e).exit_code(), exit::SOLVER);
}

// ---- fake solvers: one per failure --------------------------------------------------

/// Runs the fake solver `body` (a shell script, generic conventions) on `cnf` and
/// returns its error; the temp dir it was given must be empty afterwards.
fn fake(body: &str, cnf: &Cnf) -> SolverError {
    let bin = tempfile::tempdir().unwrap();
    let work = tempfile::tempdir().unwrap();
    let path = script(bin.path(), "fake.sh", body);
    let mut solver = External::command(&format!("{path} {{}}")).unwrap().temp_dir(work.path());
    let e = solver.solve(cnf, &[], &limit(20.0)).unwrap_err();
    assert_empty(work.path());
    e
}

#[test]
fn crash_by_signal() {
    let e = fake("echo 'c starting'\nkill -SEGV $$", &tiny());
    assert!(matches!(e, SolverError::Crashed { exit: Exit::Signal(11), .. }), "{e}");
    assert!(e.to_string().contains("SIGSEGV"), "{e}");
    assert_eq!(Error::from(e).exit_code(), exit::SOLVER);
}

#[test]
fn odd_exit_code_shows_stderr() {
    let e = fake("echo 'fake: error: cannot parse' >&2\nexit 1", &tiny());
    let SolverError::Crashed { exit: Exit::Code(1), stderr_tail, .. } = &e else { panic!("{e}") };
    assert_eq!(stderr_tail, "fake: error: cannot parse");
    assert!(e.to_string().contains("cannot parse"), "{e}");
}

#[test]
fn no_status_line() {
    let e = fake("echo 'f.cnf:2: expected number'\nexit 0", &tiny());
    let SolverError::NoStatusLine { stdout_tail, .. } = &e else { panic!("{e}") };
    assert_eq!(stdout_tail, "f.cnf:2: expected number");
}

#[test]
fn garbage() {
    let e = fake("echo 's SATISFIABLE'\necho 'v 1 x 0'\nexit 10", &tiny());
    assert!(matches!(&e, SolverError::Garbage { place, .. } if place == "stdout line 2"), "{e}");
    let e = fake("echo 's SATISFIABLE'\necho 'v 1 -2 9 0'\nexit 10", &tiny());
    assert!(matches!(&e, SolverError::Garbage { place, .. } if place == "model"), "{e}");
}

#[test]
fn exit_code_must_agree_with_the_status_line() {
    let e = fake("echo 's UNSATISFIABLE'\nexit 10", &tiny());
    assert!(matches!(e, SolverError::ExitMismatch { exit: Exit::Code(10), .. }), "{e}");
    let e = fake("echo 's SATISFIABLE'\necho 'v 1 -2 3 0'\nexit 20", &tiny());
    assert!(matches!(e, SolverError::ExitMismatch { exit: Exit::Code(20), .. }), "{e}");
}

#[test]
fn incomplete_models() {
    // Cut off before the terminating 0.
    let e = fake("echo 's SATISFIABLE'\necho 'v 1 -2'\nexit 10", &tiny());
    assert!(matches!(e, SolverError::IncompleteModel { .. }), "{e}");
    // No value for variable 3, which occurs in a clause.
    let e = fake("echo 's SATISFIABLE'\necho 'v 1 -2 0'\nexit 10", &tiny());
    assert!(matches!(e, SolverError::IncompleteModel { .. }), "{e}");
}

#[test]
fn wrong_model() {
    let e = fake("echo 's SATISFIABLE'\necho 'v -1 -2 -3 0'\nexit 10", &tiny());
    assert!(matches!(e, SolverError::WrongModel { clause_index: 0, .. }), "{e}");
    assert_eq!(Error::from(e).exit_code(), exit::SOLVER);
}

#[test]
fn fake_that_answers_right_is_believed() {
    let bin = tempfile::tempdir().unwrap();
    let path = script(bin.path(), "fake.sh", "echo 's SATISFIABLE'\necho 'v -1 2 -3 0'\nexit 0");
    let mut solver = External::command(&path).unwrap();
    assert_eq!(
        solver.solve(&tiny(), &[], &Limits::default()).unwrap(),
        Answer::Sat(vec![false, false, true, false])
    );
}

#[test]
fn unsat_without_reading_the_formula_is_not_believed() {
    let bin = tempfile::tempdir().unwrap();
    let path = script(bin.path(), "fake.sh", "echo 's UNSATISFIABLE'\nexit 20");
    let mut solver = External::command(&path).unwrap();
    // ~2 MB: far more than a pipe holds, so the write fails once the fake has exited.
    let e = solver.solve(&planted(20_000, 150_000, 5), &[], &limit(20.0)).unwrap_err();
    assert!(matches!(e, SolverError::Io { .. }), "{e}");
}

// ---- captured outputs -----------------------------------------------------------

/// Every row of `fixtures/solver-output/index.tsv` parses to what it says, and its
/// exit code is what that solver's preset expects.
#[test]
fn captured_outputs_parse() {
    let root = crate::util::fixture("solver-output");
    let index = std::fs::read_to_string(root.join("index.tsv")).unwrap();
    let mut rows = 0;
    for row in index.lines().skip(1) {
        let cols: Vec<&str> = row.split('\t').collect();
        let [file, input, code, expect, _command] = cols[..] else { panic!("bad row {row}") };
        let code: i32 = code.parse().unwrap();
        let minisat = file.starts_with("minisat-result");
        let solver = file.split('-').next().unwrap();
        let preset = Preset::get(solver).unwrap_or_else(|| panic!("no preset for {file}"));
        let path = root.join(file);
        if expect == "no-file" {
            assert!(!path.exists(), "{file}");
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let parsed =
            if minisat { output::parse_minisat_result(&text) } else { output::parse_competition(&text) };
        match expect {
            "sat" => {
                let Ok(Outcome::Sat(lits)) = &parsed else { panic!("{file}: {parsed:?}") };
                let cnf = read_dimacs(&root.join("inputs").join(input));
                let model = check::model(&cnf, lits).unwrap_or_else(|e| panic!("{file}: {e}"));
                assert_model(&cnf, &Answer::Sat(model));
                assert_eq!(code, 10, "{file}");
            }
            "unsat" => {
                assert_eq!(parsed, Ok(Outcome::Unsat), "{file}");
                assert_eq!(code, 20, "{file}");
            }
            "unknown" => {
                assert!(matches!(parsed, Ok(Outcome::Unknown(_))), "{file}: {parsed:?}");
                assert_eq!(code, preset.unknown_exit, "{file}");
            }
            "no-status" => {
                assert_eq!(parsed, Err(OutputError::NoStatusLine), "{file}");
                assert!(code != 10 && code != 20, "{file}");
            }
            "killed" => {
                // cadical prints its `c UNKNOWN` result block on SIGTERM too; a live run
                // never gets that far (death by signal is an error first).
                let said_unknown = parsed == Ok(Outcome::Unknown("c UNKNOWN".into()));
                assert!(parsed == Err(OutputError::NoStatusLine) || said_unknown, "{file}: {parsed:?}");
                assert_eq!(code, 143, "{file}: SIGTERM as a shell reports it");
            }
            "incomplete" => {
                assert!(matches!(parsed, Err(OutputError::IncompleteModel { .. })), "{file}: {parsed:?}");
            }
            _ => panic!("{file}: unknown expectation {expect}"),
        }
        rows += 1;
    }
    assert!(rows >= 25, "only {rows} fixtures");
}

#[test]
fn captured_cadical_unknown_is_c_line_with_exit_0() {
    let root = crate::util::fixture("solver-output");
    let text = std::fs::read_to_string(root.join("cadical-unknown-exit0.txt")).unwrap();
    assert_eq!(text, "c UNKNOWN\n");
    assert_eq!(output::parse_competition(&text), Ok(Outcome::Unknown("c UNKNOWN".into())));
}
