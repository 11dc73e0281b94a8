//! bad_input: every malformed instance, and every misuse of the plan formats and
//! pictures, gets one line naming file, line and defect, a non-zero exit, no panic and no
//! output file.

use crate::util::{bin, run};

/// (arguments after the binary, expected exit code); messages are snapshotted.
const CASES: &[(&[&str], i32)] = &[
    (&["--map", "fixtures/bad/ragged-row.map", "--scen", "fixtures/bad/two-agents.scen"], 2),
    (&["--map", "fixtures/bad/bad-cell.map", "--scen", "fixtures/bad/two-agents.scen"], 2),
    (&["--map", "fixtures/bad/missing-rows.map", "--scen", "fixtures/bad/two-agents.scen"], 2),
    (&["--map", "fixtures/bad/bad-height.map", "--scen", "fixtures/bad/two-agents.scen"], 2),
    (&["--map", "fixtures/bad/missing-map-line.map", "--scen", "fixtures/bad/two-agents.scen"], 2),
    (&["--map", "fixtures/bad/extra-row.map", "--scen", "fixtures/bad/two-agents.scen"], 2),
    (&["--map", "fixtures/bad/no-such.map", "--scen", "fixtures/bad/two-agents.scen"], 2),
    (&["--scen", "fixtures/bad/no-version.scen"], 2),
    (&["--scen", "fixtures/bad/eight-fields.scen"], 2),
    (&["--scen", "fixtures/bad/bad-number.scen"], 2),
    (&["--scen", "fixtures/bad/start-blocked.scen"], 2),
    (&["--scen", "fixtures/bad/goal-outside.scen"], 2),
    (&["--scen", "fixtures/bad/duplicate-start.scen"], 2),
    (&["--scen", "fixtures/bad/duplicate-goal.scen"], 2),
    (&["--scen", "fixtures/bad/map-size.scen"], 2),
    (&["--scen", "fixtures/bad/no-agents.scen"], 2),
    (&["--scen", "fixtures/bad/map-not-found.scen"], 2),
    (&["--scen", "fixtures/bad/mixed-maps.scen"], 2),
    (&["--scen", "fixtures/bad/two-agents.scen", "--agents", "3"], 2),
    (&["--scen", "fixtures/bad/two-agents.scen", "--agents", "0"], 2),
    (&["--scen", "fixtures/bad/two-agents.scen", "--agents", "-1"], 2),
    (&["--scen", "fixtures/bad/two-agents.scen", "--eps", "1e-2x"], 2),
    (&["--scen", "fixtures/bad/two-agents.scen", "--eps", "0.1", "--unbounded"], 2),
    (&["--scen", "fixtures/bad/two-agents.scen", "--algorithm", "makespan", "--eps", "0.1"], 2),
    (&["--scen", "fixtures/bad/two-agents.scen", "--makespan", "2"], 2),
    (&["--scen", "fixtures/bad/two-agents.scen", "--model", "chess"], 2),
    (&["--graph", "fixtures/bad/syntax.json"], 2),
    (&["--graph", "fixtures/bad/unknown-field.json"], 2),
    (&["--graph", "fixtures/bad/vertex-range.json"], 2),
    (&["--graph", "fixtures/bad/self-loop.json"], 2),
    (&["--graph", "fixtures/bad/duplicate-goal.json"], 2),
    (&["--graph", "fixtures/bad/unreachable.json"], 1),
    (&["--scen", "fixtures/random-32-32-10-random-1.scen", "--agents", "20", "--max-clauses", "1000"], 4),
    (&["--graph", "fixtures/bad/syntax.json", "--scen", "fixtures/bad/two-agents.scen"], 2),
];

#[test]
fn each_bad_input_names_its_defect() {
    let dir = tempfile::tempdir().expect("tempdir");
    let target = dir.path().join("out.cnf");
    let mut report = String::new();
    for (args, code) in CASES {
        let out = run(bin("mapf-encode").args(*args).arg("-o").arg(&target), b"");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(*code), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
        assert!(!target.exists(), "{args:?} left an output file");
        // clap's usage errors span several lines; the first one says it all.
        let first = stderr.lines().next().unwrap_or("");
        report.push_str(&format!("{}\n  {first}\n", args.join(" ")));
    }
    assert_eq!(std::fs::read_dir(dir.path()).expect("dir").count(), 0, "temp files left behind");
    insta::assert_snapshot!("bad-input-messages", report);
}

const EMPTY: &[&str] =
    &["--map", "fixtures/empty-8-8.map", "--scen", "fixtures/empty-8-8-random-1.scen", "--agents", "3"];
const OPTIMAL: &str = "fixtures/plans/valid/optimal.json";

/// The plan formats and pictures: (binary, arguments, expected exit code); messages are
/// snapshotted. (Malformed plan files themselves are `fixtures/plans/malformed/`, in
/// tests/validate.rs.)
const PLAN_CASES: &[(&str, &[&[&str]], i32)] = &[
    ("mapf-drive", &[&["--scen", "fixtures/bad/two-agents.scen", "--format", "tracker"]], 2),
    ("mapf-drive", &[&["--graph", "fixtures/square-graph.json", "--format", "eecbs"]], 2),
    ("mapf-drive", &[&["--scen", "fixtures/bad/two-agents.scen", "--format", "svg"]], 2),
    (
        "mapf-decode",
        &[&[
            "--scen",
            "fixtures/bad/two-agents.scen",
            "--format",
            "tracker",
            "fixtures/solver-output/kissat-sat.txt",
        ]],
        2,
    ),
    (
        "mapf-validate",
        &[&["--scen", "fixtures/pillar-4-3.scen", "--format", "tracker", "fixtures/plans/valid/tracker.csv"]],
        2,
    ),
    ("mapf-render", &[EMPTY, &["fixtures/plans/malformed/tracker-bad-motion.csv"]], 2),
    ("mapf-render", &[EMPTY, &["fixtures/bad/tracker-two-rows.csv"]], 2),
    ("mapf-render", &[&["--scen", "fixtures/bad/two-agents.scen", "fixtures/plans/valid/tracker.csv"]], 2),
    ("mapf-render", &[EMPTY, &["fixtures/plans/no-such-plan.json"]], 2),
    ("mapf-render", &[EMPTY, &["--time", "-1", OPTIMAL]], 2),
    ("mapf-render", &[EMPTY, &["--time", "3", "--animate", OPTIMAL]], 2),
    ("mapf-render", &[EMPTY, &["--animate", "--step-seconds", "0", OPTIMAL]], 2),
    ("mapf-render", &[EMPTY, &["--step-seconds", "1", OPTIMAL]], 2),
];

#[test]
fn each_misuse_of_formats_and_pictures_names_its_defect() {
    let dir = tempfile::tempdir().expect("tempdir");
    let target = dir.path().join("out");
    let png = dir.path().join("out.png");
    let mut report = String::new();
    for (name, parts, code) in PLAN_CASES {
        let args = parts.concat();
        let mut cmd = bin(name);
        cmd.args(&args);
        if *name != "mapf-validate" {
            cmd.arg("-o").arg(&target);
        }
        if *name == "mapf-render" && !args.contains(&"--png") {
            cmd.arg("--png").arg(&png);
        }
        let out = run(&mut cmd, b"");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(*code), "{name} {args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
        assert!(!target.exists() && !png.exists(), "{name} {args:?} left an output file");
        assert!(out.stdout.is_empty(), "{name} {args:?} wrote to stdout");
        // Notes may come first; the error is the line that says so (clap's: the first line).
        let line = stderr.lines().find(|l| l.contains("error")).unwrap_or("");
        report.push_str(&format!("{name} {}\n  {line}\n", args.join(" ")));
    }
    assert_eq!(std::fs::read_dir(dir.path()).expect("dir").count(), 0, "temp files left behind");
    insta::assert_snapshot!("plan-format-and-picture-messages", report);
}
