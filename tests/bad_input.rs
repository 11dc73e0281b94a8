//! bad_input: every malformed instance, and every misuse of the plan formats and
//! pictures, gets one line naming file, line and defect, a non-zero exit, no panic and no
//! output file. Numbers too large for a flag are refused before any work, a corrupt
//! formula header is named at its line, an empty results file is refused, and a
//! byte-order mark is no defect.

use crate::util::{bin, fixture, output, run, stderr, MAP, SCEN};
use std::process::Stdio;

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

#[test]
fn a_huge_timeout_is_refused_not_a_panic() {
    for flag in ["--timeout", "--solver-timeout"] {
        let o = output(bin("mapf-drive").args(["--map", MAP, "--scen", SCEN, "-k", "3", flag, "1e20"]));
        assert_eq!(o.status.code(), Some(2), "{flag}: {}", stderr(&o));
        assert!(
            stderr(&o).contains(&format!("{flag} 100000000000000000000 is more than 1e9 seconds")),
            "{}",
            stderr(&o)
        );
    }
    let o = output(bin("mapf-drive").args([
        "--map",
        MAP,
        "--scen",
        SCEN,
        "-k",
        "3",
        "--certify",
        "--certify-timeout",
        "1e20",
    ]));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--certify-timeout 100000000000000000000 is more than"), "{}", stderr(&o));
    let dir = tempfile::tempdir().unwrap();
    let o = output(
        bin("mapf-batch")
            .args(["--scen", SCEN, "--agents", "2", "--timeout", "1e20", "-o"])
            .arg(dir.path().join("r.csv")),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--timeout 100000000000000000000 is more than"), "{}", stderr(&o));
}

/// A negative number is the flag's value, refused by the flag's own check (not taken
/// for an unknown flag), and an eps too large to keep is said to be too large.
#[test]
fn negative_and_huge_numbers_get_the_flags_own_message() {
    for (args, said) in [
        (&["--timeout", "-1"][..], "--timeout must be a non-negative number of seconds, not -1"),
        (
            &["--solver-timeout", "-2"][..],
            "--solver-timeout must be a non-negative number of seconds, not -2",
        ),
        (&["--memory", "-5"][..], "invalid value '-5' for '--memory <MIB>'"),
        (&["--eps", "1e300"][..], "eps \"1e300\" is too large"),
        (&["--eps", "123456789012345678901"][..], "is too large"),
    ] {
        let o = output(bin("mapf-drive").args(["--map", MAP, "--scen", SCEN, "-k", "3"]).args(args));
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(said), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("unexpected argument"), "{args:?}: {}", stderr(&o));
    }
    let dir = tempfile::tempdir().unwrap();
    let o = output(
        bin("mapf-batch")
            .args(["--scen", SCEN, "--agents", "2", "--memory", "-5", "-o"])
            .arg(dir.path().join("r.csv")),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("invalid value '-5' for '--memory <MIB>'"), "{}", stderr(&o));
}

/// A control character in a LaCAM file's `map_file=` is escaped in the message, which
/// stays one line.
#[test]
fn a_control_character_in_a_lacam_map_file_is_escaped() {
    let dir = tempfile::tempdir().unwrap();
    let plan = dir.path().join("plan.txt");
    std::fs::write(&plan, "agents=3\nmap_file=x\u{0}\nfake\u{1b}[2J.map\nsolution=\n").unwrap();
    let o = output(bin("mapf-validate").args(["--map", MAP, "--scen", SCEN, "-k", "3"]).arg(&plan));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("map_file=x\\0"), "{err:?}");
    assert!(!err.contains('\u{0}') && !err.contains('\u{1b}'), "{err:?}");
}

#[test]
fn a_huge_makespan_or_delta_is_refused_before_allocation() {
    for b in ["mapf-encode", "mapf-decode"] {
        let o = output(bin(b).args(["--map", MAP, "--scen", SCEN, "-k", "3", "--makespan", "4294967295"]));
        assert_eq!(o.status.code(), Some(4), "{b}: {}", stderr(&o));
        assert!(stderr(&o).contains("above --max-clauses"), "{b}: {}", stderr(&o));
        let o = output(bin(b).args(["--map", MAP, "--scen", SCEN, "-k", "3", "--delta", "4294967295"]));
        assert_eq!(o.status.code(), Some(2), "{b}: {}", stderr(&o));
        assert!(stderr(&o).contains("--delta 4294967295 is too large"), "{b}: {}", stderr(&o));
    }
    // Delta alone, under an explicit makespan: every window is the whole horizon.
    let o = output(bin("mapf-encode").args([
        "--map",
        MAP,
        "--scen",
        SCEN,
        "-k",
        "3",
        "--makespan",
        "100000",
        "--delta",
        "4294967295",
    ]));
    assert_eq!(o.status.code(), Some(4), "{}", stderr(&o));
}

#[test]
fn a_corrupt_header_is_bad_input_at_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let cnf = dir.path().join("f.cnf");
    let o = output(bin("mapf-encode").args(["--map", MAP, "--scen", SCEN, "-k", "2", "-o"]).arg(&cnf));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = std::fs::read_to_string(&cnf).unwrap();
    let ans = dir.path().join("ans");
    std::fs::write(&ans, "s UNSATISFIABLE\n").unwrap();
    let decode = |text: &str| {
        let bad = dir.path().join("bad.cnf");
        std::fs::write(&bad, text).unwrap();
        output(bin("mapf-decode").arg("--cnf").arg(&bad).arg(&ans))
    };
    // Vertex 99999 in the first layer line.
    let (no, first) = text.lines().enumerate().find(|(_, l)| l.starts_with("c layer 0 0 ")).unwrap();
    let mut words: Vec<&str> = first.split(' ').collect();
    *words.last_mut().unwrap() = "99999";
    let o = decode(&text.replacen(first, &words.join(" "), 1));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains(&format!("bad.cnf:{}: layer 0 of agent 0 names vertex 99999", no + 1)),
        "{}",
        stderr(&o)
    );
    // Agent 1's last layer line removed.
    let last = text.lines().rfind(|l| l.starts_with("c layer 1 ")).unwrap();
    let o = decode(&text.replacen(&format!("{last}\n"), "", 1));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("layer lines are missing"), "{}", stderr(&o));
    // Every layer line of agent 0 removed: the header is cut, not the model.
    let cut: String =
        text.lines().filter(|l| !l.starts_with("c layer 0 ")).map(|l| format!("{l}\n")).collect();
    let o = decode(&cut);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("bad.cnf:"), "{}", stderr(&o));
    assert!(stderr(&o).contains("agent 0 has no layer lines"), "{}", stderr(&o));
}

#[test]
fn an_empty_file_is_no_results_file_and_a_bom_is_accepted_everywhere() {
    let dir = tempfile::tempdir().unwrap();
    let empty = dir.path().join("empty.csv");
    std::fs::write(&empty, "").unwrap();
    let o = output(bin("mapf-batch").arg("merge").arg(&empty));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("empty: not a mapf-batch results file"), "{}", stderr(&o));
    let bom = |from: &str, name: &str| {
        let p = dir.path().join(name);
        let mut bytes = "\u{feff}".as_bytes().to_vec();
        bytes.extend(std::fs::read(crate::util::root().join(from)).unwrap());
        std::fs::write(&p, bytes).unwrap();
        p
    };
    let map = bom(MAP, "empty-8-8.map");
    let scen = bom(SCEN, "s.scen");
    let o = output(
        bin("mapf-encode")
            .arg("--map")
            .arg(&map)
            .arg("--scen")
            .arg(&scen)
            .args(["-k", "2"])
            .stdout(Stdio::null()),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let graph = bom("fixtures/square-graph.json", "g.json");
    let o = output(bin("mapf-encode").arg("--graph").arg(&graph).stdout(Stdio::null()));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let list = dir.path().join("l.csv");
    std::fs::write(
        &list,
        format!("\u{feff}map,scen,agents\n,{},2\n", fixture("empty-8-8-random-1.scen").display()),
    )
    .unwrap();
    let o = output(bin("mapf-batch").arg(&list).args(["-q", "-o"]).arg(dir.path().join("r.csv")));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}
