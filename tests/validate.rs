//! validate tests: `mapf-validate` on the plan fixtures, good, bad and malformed.
//!
//! `fixtures/plans/{valid,invalid,malformed}/` hold one small file per case, named for
//! what it shows; every file there runs here and its verdict lands in a snapshot, so a
//! new fixture is a new row in a reviewed table. The instance comes from the name:
//! `graph-*` uses `fixtures/square-graph.json`, `blocked-cell*` the pillar map, the rest
//! the first 3 agents of `empty-8-8-random-1.scen`.

use crate::util::{bin, output, stderr, MAP, SCEN};
use mapf_sat::instance::movingai;
use mapf_sat::plan::{Algorithm, Plan};
use std::io::Write;
use std::path::Path;
use std::process::{Command, Stdio};

const EMPTY: &[&str] =
    &["--map", "fixtures/empty-8-8.map", "--scen", "fixtures/empty-8-8-random-1.scen", "--agents", "3"];

/// The outcome of one run: exit code, stdout, stderr.
struct Run {
    code: i32,
    stdout: String,
    stderr: String,
}

impl Run {
    /// The one line a verdict or an error is, whichever stream it went to.
    fn message(&self) -> String {
        format!("{}{}", self.stdout, self.stderr).trim_end().to_owned()
    }
}

/// Runs `mapf-validate` in the crate root with `args`, feeding `stdin`.
fn validate(args: &[&str], stdin: &str) -> Run {
    let mut child = Command::new(env!("CARGO_BIN_EXE_mapf-validate"))
        .args(args)
        .current_dir(crate::util::root())
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(stdin.as_bytes()).unwrap();
    let out = child.wait_with_output().unwrap();
    Run {
        code: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8(out.stdout).unwrap(),
        stderr: String::from_utf8(out.stderr).unwrap(),
    }
}

/// The instance arguments a fixture is meant for (see the module comment).
fn instance_for(name: &str) -> &'static [&'static str] {
    if name.starts_with("graph") {
        &["--graph", "fixtures/square-graph.json"]
    } else if name.starts_with("blocked-cell") {
        &["--scen", "fixtures/pillar-4-3.scen"]
    } else {
        EMPTY
    }
}

/// Runs every fixture of `fixtures/plans/<dir>/`, checks its exit code and returns the
/// table `file: message`.
fn table(dir: &str, code: i32) -> String {
    let root = crate::util::fixture("plans").join(dir);
    let mut names: Vec<String> =
        std::fs::read_dir(root).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    names.sort();
    let mut out = String::new();
    for name in names {
        let file = format!("fixtures/plans/{dir}/{name}");
        let mut args = instance_for(&name).to_vec();
        args.push(&file);
        let run = validate(&args, "");
        assert_eq!(run.code, code, "{file}: {}", run.message());
        out.push_str(&format!("{name}: {}\n", run.message()));
    }
    out
}

#[test]
fn valid_plans_exit_0() {
    insta::assert_snapshot!("valid", table("valid", 0));
}

/// Each bad plan and the violation it must be reported for (`valid` under standard).
const VIOLATIONS: &[(&str, &str)] = &[
    ("agent-count.json", "agent count"),
    ("blocked-cell.json", "blocked cell"),
    ("bound-violated.json", "bound violated"),
    ("eecbs-vertex-conflict.txt", "vertex conflict"),
    ("following.json", "valid"),
    ("graph-no-such-vertex.json", "no such vertex"),
    ("graph-not-an-edge.json", "non-adjacent move"),
    ("lacam-not-solved.txt", "no plan"),
    ("lacam-swap-conflict.txt", "swap conflict"),
    ("lacam-wrong-soc.txt", "wrong sum of costs"),
    ("lower-bound-above-cost.json", "lower bound above cost"),
    ("non-adjacent-move.json", "non-adjacent move"),
    ("not-optimal.json", "not optimal"),
    ("outside-map.json", "outside the map"),
    ("swap-conflict.json", "swap conflict"),
    ("tracker-agent-count.csv", "agent count"),
    ("tracker-bound-only.csv", "no plan"),
    ("tracker-vertex-conflict.csv", "vertex conflict"),
    ("vertex-conflict.json", "vertex conflict"),
    ("wrong-goal.json", "wrong goal"),
    ("wrong-makespan.json", "wrong makespan"),
    ("wrong-start.json", "wrong start"),
    ("wrong-sum-of-costs.json", "wrong sum of costs"),
];

#[test]
fn each_bad_plan_exits_1_naming_its_violation() {
    let root = crate::util::fixture("plans/invalid");
    let mut names: Vec<String> =
        std::fs::read_dir(root).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    names.sort();
    assert_eq!(names, VIOLATIONS.iter().map(|(n, _)| n.to_string()).collect::<Vec<_>>());
    let mut out = String::new();
    for &(name, kind) in VIOLATIONS {
        let file = format!("fixtures/plans/invalid/{name}");
        let run = validate(&[instance_for(name), &[&file]].concat(), "");
        let want =
            if kind == "valid" { (0, "valid: ".to_owned()) } else { (1, format!("invalid: {kind}: ")) };
        assert_eq!(run.code, want.0, "{name}: {}", run.message());
        // A tracker file's verdicts name the row: `FILE:LINE: invalid: ...`.
        let verdict = run.stdout.strip_prefix(&format!("{file}:2: ")).unwrap_or(&run.stdout);
        assert!(verdict.starts_with(&want.1), "{name}: {}", run.message());
        out.push_str(&format!("{name}: {}\n", run.message()));
    }
    insta::assert_snapshot!("invalid", out);
}

#[test]
fn malformed_plans_exit_2_with_file_and_line() {
    let out = table("malformed", 2);
    for line in out.lines() {
        let (name, message) = line.split_once(": ").unwrap();
        let prefix = format!("mapf-validate: error: fixtures/plans/malformed/{name}:");
        assert!(message.starts_with(&prefix), "{line}");
        let rest = &message[prefix.len()..];
        assert!(rest.starts_with(|c: char| c.is_ascii_digit()), "no line number: {line}");
    }
    insta::assert_snapshot!("malformed", out);
}

#[test]
fn following_is_valid_in_standard_and_invalid_in_pebble() {
    let plan = "fixtures/plans/invalid/following.json";
    let standard = validate(&[EMPTY, &["--model", "standard", plan]].concat(), "");
    assert_eq!(
        (standard.code, standard.stdout.as_str()),
        (0, "valid: 3 agents, sum of costs 17, makespan 7\n")
    );
    let pebble = validate(&[EMPTY, &["--model", "pebble", plan]].concat(), "");
    assert_eq!(
        (pebble.code, pebble.stdout.as_str()),
        (1, "invalid: following: agent 0 enters (1,6) at t=2, which agent 2 occupied at t=1\n")
    );
    // The optimal plan has no following at all.
    let optimal =
        validate(&[EMPTY, &["--model", "pebble", "fixtures/plans/valid/optimal.json"]].concat(), "");
    assert_eq!((optimal.code, optimal.stderr.as_str()), (0, ""));
}

#[test]
fn peer_formats_are_detected_and_can_be_forced() {
    for (file, format) in
        [("fixtures/plans/valid/eecbs.txt", "eecbs"), ("fixtures/plans/valid/lacam.txt", "lacam")]
    {
        let auto = validate(&[EMPTY, &[file]].concat(), "");
        let forced = validate(&[EMPTY, &["--format", format, file]].concat(), "");
        assert_eq!((auto.code, forced.code), (0, 0), "{file}");
        assert_eq!(auto.stdout, forced.stdout);
    }
    // The wrong reader fails at the first line it cannot read.
    let wrong = validate(&[EMPTY, &["--format", "eecbs", "fixtures/plans/valid/lacam.txt"]].concat(), "");
    assert_eq!(wrong.code, 2);
    assert_eq!(
        wrong.stderr,
        "mapf-validate: error: fixtures/plans/valid/lacam.txt:1:1: expected `Agent 0:`, found \"agents=3\"\n"
    );
    let wrong = validate(&[EMPTY, &["--format", "json", "fixtures/plans/valid/eecbs.txt"]].concat(), "");
    assert_eq!(wrong.code, 2);
    assert!(
        wrong.stderr.starts_with("mapf-validate: error: fixtures/plans/valid/eecbs.txt:1:1: "),
        "{}",
        wrong.stderr
    );
}

#[test]
fn plans_come_from_stdin() {
    let text = std::fs::read_to_string(crate::util::fixture("plans/valid/eecbs.txt")).unwrap();
    let run = validate(&[EMPTY, &["-"]].concat(), &text);
    assert_eq!((run.code, run.stdout.as_str()), (0, "valid: 3 agents, sum of costs 16, makespan 6\n"));
    // PLAN defaults to stdin; errors name it.
    let run = validate(EMPTY, "Agent 0: (4,1)->(4,9\n");
    assert_eq!(run.code, 2);
    assert_eq!(
        run.stderr,
        "mapf-validate: error: <stdin>:1:17: expected a cell `(row,col)`, found \"(4,9\"\n"
    );
}

#[test]
fn input_errors_exit_2() {
    let run = validate(&[EMPTY, &["fixtures/plans/no-such-plan.json"]].concat(), "");
    assert_eq!(run.code, 2);
    assert!(
        run.stderr.starts_with("mapf-validate: error: fixtures/plans/no-such-plan.json: cannot read: "),
        "{}",
        run.stderr
    );
    let run = validate(&["--map", "fixtures/empty-8-8.map", "fixtures/plans/valid/optimal.json"], "");
    assert_eq!(run.code, 2, "{}", run.stderr);
    let run = validate(&["--graph", "fixtures/square-graph.json", "fixtures/plans/valid/eecbs.txt"], "");
    assert_eq!(
        (run.code, run.stderr.as_str()),
        (
            2,
            "mapf-validate: error: fixtures/plans/valid/eecbs.txt: EECBS plan files name grid cells, but the instance is a JSON graph (give --map and --scen)\n"
        )
    );
}

#[test]
fn a_pebble_claim_checked_as_standard_gets_a_note() {
    let text = std::fs::read_to_string(crate::util::fixture("plans/valid/optimal.json"))
        .unwrap()
        .replace("\"standard\"", "\"pebble\"");
    let run = validate(EMPTY, &text);
    assert_eq!(run.code, 0);
    assert_eq!(
        run.stderr,
        "mapf-validate: note: the plan says model pebble; checking only the standard rules (give --model pebble)\n"
    );
    assert_eq!(validate(&[EMPTY, &["--model", "pebble"]].concat(), &text).stderr, "");
}

#[test]
fn plans_written_by_the_library_validate() {
    let root = crate::util::root();
    let inst = movingai::load(
        Some(&root.join("fixtures/empty-8-8.map")),
        &root.join("fixtures/empty-8-8-random-1.scen"),
        Some(3),
    )
    .unwrap();
    let v = |x, y| inst.graph.vertex_at(x, y).unwrap();
    // The optimal plan of valid/optimal.json, with a needless wait for agent 1 and goal repeats.
    let mut plan = Plan::new(vec![
        vec![v(1, 4), v(2, 4), v(3, 4), v(4, 4), v(4, 5), v(4, 6), v(4, 7), v(4, 7)],
        vec![v(1, 0), v(1, 0), v(2, 0), v(3, 0), v(3, 1), v(3, 2)],
        vec![v(1, 6), v(2, 6), v(3, 6), v(4, 6), v(5, 6), v(6, 6), v(6, 7)],
    ]);
    plan.claims.lower_bound = Some(16);
    plan.claims.algorithm = Some(Algorithm::Bounded);
    plan.claims.eps = Some("0.0625".parse().unwrap());
    let run = validate(EMPTY, &plan.to_json(&inst));
    assert_eq!((run.code, run.stdout.as_str()), (0, "valid: 3 agents, sum of costs 17, makespan 6\n"));
    // 17 is exactly (1 + 0.0625) * 16; one less eps and it is over.
    plan.claims.eps = Some("0.0624".parse().unwrap());
    let run = validate(EMPTY, &plan.to_json(&inst));
    assert_eq!(run.code, 1, "{}", run.stdout);
    assert!(run.stdout.starts_with("invalid: bound violated: "), "{}", run.stdout);
}

#[test]
fn a_closed_stdout_keeps_the_verdict() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_mapf-validate"))
        .args([EMPTY, &["fixtures/plans/invalid/vertex-conflict.json"]].concat())
        .current_dir(crate::util::root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(1), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn help() {
    let run = validate(&["--help"], "");
    assert_eq!(run.code, 0);
    insta::assert_snapshot!("help", run.stdout);
}

#[test]
fn without_k_the_plan_says_how_many_agents() {
    let o = output(bin("mapf-validate").args([
        "--map",
        MAP,
        "--scen",
        SCEN,
        "fixtures/plans/valid/optimal.json",
    ]));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        String::from_utf8_lossy(&o.stdout).starts_with("valid: 3 agents"),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    let o =
        output(bin("mapf-render").args(["--map", MAP, "--scen", SCEN, "fixtures/plans/valid/optimal.json"]));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(!stderr(&o).contains("invalid"), "{}", stderr(&o));
    // Given -k, the count is checked as before.
    let o = output(bin("mapf-validate").args([
        "--map",
        MAP,
        "--scen",
        SCEN,
        "-k",
        "4",
        "fixtures/plans/valid/optimal.json",
    ]));
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
}

#[test]
fn tracker_agent_count_is_invalid_and_lenient_reads_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let header = "map_name,scen_type,type_id,agents,lower_cost,solution_cost,solution_plan";
    let write = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let validate =
        |plan: &Path| output(bin("mapf-validate").args(["--map", MAP, "--scen", SCEN, "-k", "3"]).arg(plan));
    let two = write("two.csv", &format!("{header}\nempty-8-8,random,1,3,16,16,\"rrrddd\nrrdd\"\n"));
    let o = validate(&two);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("invalid: agent count"),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    let unclosed = write("u.csv", &format!("{header}\nempty-8-8,random,1,3,16,16,\"rrrddd\nrrdd\nrrr\n"));
    assert_eq!(validate(&unclosed).status.code(), Some(2));
    let twice = write("t.csv", &format!("map_name,{header}\nx,empty-8-8,random,1,3,16,16,w\n"));
    let o = validate(&twice);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("names the column `map_name` twice"), "{}", stderr(&o));
    // LaCAM: a key twice, and starts/goals/map_file of another instance.
    let lacam = std::fs::read_to_string(crate::util::fixture("plans/valid/lacam.txt")).unwrap();
    let soc = lacam.lines().find(|l| l.starts_with("soc=")).unwrap();
    let o = validate(&write("l1.txt", &lacam.replacen(soc, &format!("{soc}\n{soc}"), 1)));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("`soc=` is given twice"), "{}", stderr(&o));
    let o = validate(&write("l2.txt", &lacam.replacen("map_file=", "map_file=other-", 1)));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("the file is for another instance"), "{}", stderr(&o));
    let starts = lacam.lines().find(|l| l.starts_with("starts=")).unwrap();
    let o = validate(&write("l3.txt", &lacam.replacen(starts, "starts=(0,0),(0,1),(0,2),", 1)));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("the file is for another instance"), "{}", stderr(&o));
}
