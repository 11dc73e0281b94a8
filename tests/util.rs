//! Shared test helpers: fixture paths, the binaries, and real SAT solvers on PATH.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

/// Returns the project's root, the folder of fixtures/: the tests are the command-line
/// crate's (bin/), so the test process starts in bin/, and every path the tests use in
/// process goes through here (the binaries they run start in the root, [`bin`]).
pub fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("bin/ is a folder of the root")
}

/// Returns the path of a file under fixtures/.
pub fn fixture(rel: &str) -> PathBuf {
    root().join("fixtures").join(rel)
}

/// Returns a command for one of the crate's binaries, run from the crate root (so
/// relative fixture paths in headers and messages are stable).
pub fn bin(name: &str) -> Command {
    let path = match name {
        "mapf-encode" => env!("CARGO_BIN_EXE_mapf-encode"),
        "mapf-drive" => env!("CARGO_BIN_EXE_mapf-drive"),
        "mapf-decode" => env!("CARGO_BIN_EXE_mapf-decode"),
        "mapf-validate" => env!("CARGO_BIN_EXE_mapf-validate"),
        "mapf-render" => env!("CARGO_BIN_EXE_mapf-render"),
        "mapf-batch" => env!("CARGO_BIN_EXE_mapf-batch"),
        other => panic!("unknown binary {other}"),
    };
    let mut cmd = Command::new(path);
    cmd.current_dir(root());
    cmd
}

/// Runs `cmd` with `stdin` and returns its output.
pub fn run(cmd: &mut Command, stdin: &[u8]) -> Output {
    use std::io::Write;
    let mut child =
        cmd.stdin(Stdio::piped()).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("spawn");
    let mut input = child.stdin.take().expect("stdin");
    let data = stdin.to_vec();
    let writer = std::thread::spawn(move || {
        let _ = input.write_all(&data);
    });
    let out = child.wait_with_output().expect("wait");
    writer.join().expect("stdin writer");
    out
}

/// The small grid instance many tests share: the empty 8x8 map, with [`SCEN`].
pub const MAP: &str = "fixtures/empty-8-8.map";
/// The first random scen of [`MAP`].
pub const SCEN: &str = "fixtures/empty-8-8-random-1.scen";

/// Runs `cmd` with stdin from /dev/null and returns its output (stdout and stderr
/// captured unless `cmd` sets them).
pub fn output(cmd: &mut Command) -> Output {
    cmd.stdin(Stdio::null()).output().expect("run")
}

/// Returns a process's stderr as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Returns the names in `dir` that start with `.mapf-sat-` or `mapf-sat-` (temp files
/// left behind).
pub fn leftovers(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(".mapf-sat-") || n.starts_with("mapf-sat-"))
        .collect()
}

/// Returns whether `solver` is on PATH. Under CI=true a missing solver fails the test
/// (CI installs every solver); elsewhere the caller may skip, and a note is printed.
pub fn require_solver(solver: &str) -> bool {
    require_tool(solver)
}

/// Returns whether the program `tool` (a solver, the browser, GNU parallel) is on PATH;
/// under CI=true a missing one fails the test (scripts/install-solvers.sh installs
/// every one), elsewhere the caller may skip and a note is printed.
pub fn require_tool(tool: &str) -> bool {
    let found = std::env::var_os("PATH")
        .is_some_and(|paths| std::env::split_paths(&paths).any(|d| d.join(tool).is_file()));
    if !found {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "{tool} is not installed; run scripts/install-solvers.sh"
        );
        eprintln!("note: {tool} not installed, test skipped (run scripts/install-solvers.sh)");
    }
    found
}

/// Solves DIMACS text with kissat; returns Some(model) (index = variable) or None for UNSAT.
pub fn kissat(dimacs: &[u8]) -> Option<Vec<bool>> {
    let out = run(Command::new("kissat").arg("-q"), dimacs);
    let text = String::from_utf8_lossy(&out.stdout);
    match out.status.code() {
        Some(20) => {
            assert!(text.lines().any(|l| l == "s UNSATISFIABLE"), "kissat exit 20 without s-line: {text}");
            None
        }
        Some(10) => {
            assert!(text.lines().any(|l| l == "s SATISFIABLE"), "kissat exit 10 without s-line: {text}");
            let mut model = vec![false];
            for lit in text.lines().filter_map(|l| l.strip_prefix("v ")).flat_map(str::split_whitespace) {
                let lit: i64 = lit.parse().expect("v-line literal");
                if lit != 0 {
                    let v = lit.unsigned_abs() as usize;
                    if model.len() <= v {
                        model.resize(v + 1, false);
                    }
                    model[v] = lit > 0;
                }
            }
            Some(model)
        }
        other => panic!("kissat failed ({other:?}): {text}\n{}", String::from_utf8_lossy(&out.stderr)),
    }
}

/// Checks DIMACS text is competition-clean and returns its clauses: comments only
/// before an exact p-line, one clause per line ended by 0, every variable 1..=V used,
/// no repeated variable in a clause.
pub fn strict_dimacs(text: &str) -> Vec<Vec<i32>> {
    let mut lines = text.lines();
    let mut p = None;
    for line in lines.by_ref() {
        if line.starts_with("p ") {
            p = Some(line);
            break;
        }
        assert!(line == "c" || line.starts_with("c "), "non-comment before p-line: {line:?}");
    }
    let p = p.expect("p-line");
    let f: Vec<&str> = p.split(' ').collect();
    assert_eq!(f.len(), 4, "p-line {p:?}");
    assert_eq!(f[1], "cnf");
    let vars: usize = f[2].parse().expect("V");
    let count: usize = f[3].parse().expect("C");
    let mut used = vec![false; vars + 1];
    let mut clauses = Vec::new();
    for line in lines {
        assert!(!line.starts_with('c'), "comment after p-line: {line:?}");
        let lits: Vec<i32> = line.split(' ').map(|x| x.parse().expect("literal")).collect();
        assert_eq!(lits.last(), Some(&0), "clause not ended by 0: {line:?}");
        let body = &lits[..lits.len() - 1];
        assert!(!body.is_empty(), "empty clause");
        for (i, l) in body.iter().enumerate() {
            assert!(*l != 0 && l.unsigned_abs() as usize <= vars, "literal {l} out of range");
            assert!(body[..i].iter().all(|m| m.abs() != l.abs()), "repeated variable in {line:?}");
            used[l.unsigned_abs() as usize] = true;
        }
        clauses.push(body.to_vec());
    }
    assert_eq!(clauses.len(), count, "p-line clause count");
    assert!(used[1..].iter().all(|&u| u), "some variable in 1..={vars} is unused");
    clauses
}
