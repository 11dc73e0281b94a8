//! exit_codes: the exit-code table (README.md, `mapf_sat::error`) binary by binary.

use crate::util::{bin, output, stderr, MAP, SCEN};
use std::process::Stdio;

/// Each binary, each code it can give that a short run can show. The signals' codes are
/// checked where the signals are: faults (mapf-drive 129, 130, 143), outputs (mapf-encode
/// 129, 130, 143) and batch::resume (mapf-batch 130, 143).
#[test]
fn each_binary_gives_each_code_of_the_table() {
    const I: &[&str] = &["--map", MAP, "--scen", SCEN, "-k", "3"];
    const UNREACHABLE: &[&str] = &["--graph", "fixtures/bad/unreachable.json"];
    const BAD: &[&str] = &["--scen", "fixtures/bad/no-agents.scen"];
    let dir = tempfile::tempdir().unwrap();
    let answer = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p.display().to_string()
    };
    let (unsat, garbage, unknown) = (
        answer("unsat", "s UNSATISFIABLE\n"),
        answer("garbage", "hello\n"),
        answer("unknown", "s UNKNOWN\n"),
    );
    let cases: Vec<(&str, Vec<&str>, i32)> = vec![
        ("mapf-encode", I.to_vec(), 0),
        ("mapf-encode", UNREACHABLE.to_vec(), 1),
        ("mapf-encode", BAD.to_vec(), 2),
        ("mapf-encode", [I, &["--max-clauses", "10"]].concat(), 4),
        ("mapf-drive", I.to_vec(), 0),
        ("mapf-drive", UNREACHABLE.to_vec(), 1),
        ("mapf-drive", BAD.to_vec(), 2),
        ("mapf-drive", [I, &["--solver", "fixtures/fake-solver segv {}", "--no-planner"]].concat(), 3),
        ("mapf-drive", vec!["--graph", "fixtures/tiny/swap.json", "--max-delta", "3"], 1),
        (
            "mapf-drive",
            vec![
                "--scen",
                "fixtures/random-32-32-10-random-1.scen",
                "-k",
                "20",
                "--max-delta",
                "0",
                "--engine",
                "classic",
            ],
            4,
        ),
        ("mapf-decode", [I, &[unsat.as_str()]].concat(), 1),
        ("mapf-decode", [I, &[garbage.as_str()]].concat(), 2),
        ("mapf-decode", [I, &[unknown.as_str()]].concat(), 4),
        ("mapf-validate", [I, &["fixtures/plans/valid/optimal.json"]].concat(), 0),
        ("mapf-validate", [I, &["fixtures/plans/invalid/vertex-conflict.json"]].concat(), 1),
        ("mapf-validate", [I, &["fixtures/plans/malformed/json-syntax.json"]].concat(), 2),
        ("mapf-render", [I, &["fixtures/plans/valid/optimal.json"]].concat(), 0),
        ("mapf-render", [I, &["fixtures/plans/invalid/vertex-conflict.json"]].concat(), 0),
        ("mapf-render", [I, &["fixtures/plans/malformed/json-syntax.json"]].concat(), 2),
        ("mapf-batch", vec!["--scen", SCEN, "-k", "2", "-q", "-o", "/dev/null"], 0),
        ("mapf-batch", vec!["--scen", "fixtures/bad/no-agents.scen", "-k", "2", "-o", "/dev/null"], 2),
    ];
    for (b, args, code) in cases {
        let o = output(bin(b).args(&args).stdout(Stdio::null()));
        assert_eq!(o.status.code(), Some(code), "{b} {args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"), "{b} {args:?}: {}", stderr(&o));
    }
}
