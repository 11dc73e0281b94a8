//! formats: every plan format `mapf-drive --format` and `mapf-decode --format` write, read
//! back by `mapf-validate` (auto-detected) into the same paths, on real plans.

use crate::util::{bin, require_solver, run};
use mapf_sat::instance::movingai;
use mapf_sat::plan::format::tracker;
use mapf_sat::plan::{self, Format, OutputFormat, Plan, Status};
use std::path::Path;

/// The instances: (scen, K).
const INSTANCES: &[(&str, &str)] =
    &[("fixtures/random-32-32-10-random-1.scen", "20"), ("fixtures/empty-8-8-random-1.scen", "16")];

const FORMATS: &[(&str, OutputFormat)] = &[
    ("json", OutputFormat::Json),
    ("tracker", OutputFormat::Tracker),
    ("lacam", OutputFormat::Lacam),
    ("eecbs", OutputFormat::Eecbs),
];

fn root() -> &'static Path {
    crate::util::root()
}

/// Runs `mapf-validate` on `file` for the instance and returns (exit code, stdout, stderr).
fn validate(scen: &str, k: &str, file: &Path) -> (i32, String, String) {
    let out = run(bin("mapf-validate").args(["--scen", scen, "--agents", k]).arg(file), b"");
    let text = |b: &[u8]| String::from_utf8_lossy(b).into_owned();
    (out.status.code().unwrap_or(-1), text(&out.stdout), text(&out.stderr))
}

/// Returns the paths of the one plan in `file`, read as `format` (or detected).
fn paths(scen: &str, k: &str, file: &Path, format: Format) -> Vec<Vec<u32>> {
    let inst = movingai::load(None, &root().join(scen), Some(k.parse().unwrap())).unwrap();
    let contents = plan::load(file, &inst, format).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    contents.only().unwrap().plan.paths
}

#[test]
fn drive_writes_every_format_and_validate_reads_each_back() {
    let dir = tempfile::tempdir().unwrap();
    for &(scen, k) in INSTANCES {
        let json = dir.path().join("plan.json");
        let out = run(
            // The SAT side alone: the planner could prove a different optimal plan first.
            bin("mapf-drive")
                .args(["--scen", scen, "--agents", k, "--jobs", "1", "--no-planner", "-q", "-o"])
                .arg(&json),
            b"",
        );
        assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
        let (_, verdict, _) = validate(scen, k, &json);
        assert!(verdict.starts_with("valid: "), "{verdict}");
        let want = paths(scen, k, &json, Format::Json);
        for &(name, format) in &FORMATS[1..] {
            // The library writer on the real plan, then the binary's own output.
            let inst = movingai::load(None, &root().join(scen), Some(k.parse().unwrap())).unwrap();
            let plan = plan::load(&json, &inst, Format::Json).unwrap().only().unwrap().plan;
            let written = dir.path().join(format!("lib.{name}"));
            std::fs::write(&written, plan::write(&plan, &inst, format).unwrap()).unwrap();
            assert_eq!(paths(scen, k, &written, Format::Auto), want, "{scen} {name}: library round trip");
            let file = dir.path().join(format!("plan.{name}"));
            let out = run(
                bin("mapf-drive")
                    .args([
                        "--scen",
                        scen,
                        "--agents",
                        k,
                        "--jobs",
                        "1",
                        "--no-planner",
                        "-q",
                        "--format",
                        name,
                        "-o",
                    ])
                    .arg(&file),
                b"",
            );
            assert_eq!(out.status.code(), Some(0), "{name}: {}", String::from_utf8_lossy(&out.stderr));
            assert_eq!(
                paths(scen, k, &file, Format::Auto),
                want,
                "{scen} {name}: mapf-drive --format {name}"
            );
            let (code, stdout, stderr) = validate(scen, k, &file);
            assert_eq!(code, 0, "{name}: {stdout}{stderr}");
            // The same verdict as the JSON's (a tracker row's names its line).
            let stdout = stdout.split_once(": valid").map_or(stdout.clone(), |(_, v)| format!("valid{v}"));
            assert_eq!(stdout, verdict, "{scen} {name}");
        }
    }
}

#[test]
fn decode_writes_every_format_from_one_answer() {
    if !require_solver("kissat") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let (scen, k) = INSTANCES[0];
    let flags = ["--scen", scen, "--agents", k, "--delta", "1"];
    let cnf = run(bin("mapf-encode").args(flags), b"");
    assert_eq!(cnf.status.code(), Some(0));
    let answer = run(std::process::Command::new("kissat").arg("-q"), &cnf.stdout);
    assert_eq!(answer.status.code(), Some(10), "kissat: SAT expected");
    let mut want = None;
    for &(name, _) in FORMATS {
        let file = dir.path().join(format!("plan.{name}"));
        let out =
            run(bin("mapf-decode").args(flags).args(["--format", name, "-o"]).arg(&file), &answer.stdout);
        assert_eq!(out.status.code(), Some(0), "{name}: {}", String::from_utf8_lossy(&out.stderr));
        let (code, stdout, stderr) = validate(scen, k, &file);
        assert_eq!(code, 0, "{name}: {stdout}{stderr}");
        let got = paths(scen, k, &file, Format::Auto);
        assert_eq!(want.get_or_insert_with(|| got.clone()), &got, "mapf-decode --format {name}");
    }
}

#[test]
fn a_plan_without_paths_is_each_formats_no_plan() {
    // What mapf-drive writes when it reaches a limit before a plan: the lower bound only.
    let inst = movingai::load(None, &root().join(INSTANCES[0].0), Some(20)).unwrap();
    let mut p = Plan::default();
    p.claims.status = Status::Limit { reason: "time".into() };
    p.claims.lower_bound = Some(470);
    let row = plan::write(&p, &inst, OutputFormat::Tracker).unwrap();
    assert_eq!(row, format!("{}\nrandom-32-32-10,random,1,20,470,,\n", tracker::HEADER));
    let back = plan::read(&row, "t.csv", &inst, Format::Auto).unwrap().only().unwrap().plan;
    assert_eq!((back.paths.len(), back.claims.lower_bound), (0, Some(470)));
    let lacam = plan::write(&p, &inst, OutputFormat::Lacam).unwrap();
    assert!(lacam.contains("\nsolved=0\n") && lacam.contains("\nsoc_lb=470\n"), "{lacam}");
    assert_eq!(plan::write(&p, &inst, OutputFormat::Eecbs).unwrap(), "");
}

#[test]
fn a_limit_result_is_each_formats_no_plan_with_its_bound() {
    // Delta 0 is UNSAT and Delta 1 is not tried: no plan, a proven lower bound of xi0 + 1.
    let (scen, k) = INSTANCES[0];
    let drive = |format: &str| {
        let out = run(
            bin("mapf-drive").args([
                "--scen",
                scen,
                "--agents",
                k,
                "--max-delta",
                "0",
                // No constructive planner: no incumbent, so the limit has no plan.
                "--no-planner",
                "-q",
                "--format",
                format,
            ]),
            b"",
        );
        assert_eq!(out.status.code(), Some(4), "{format}: {}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8(out.stdout).unwrap()
    };
    assert_eq!(drive("tracker"), format!("{}\nrandom-32-32-10,random,1,20,474,,\n", tracker::HEADER));
    let lacam = drive("lacam");
    assert!(
        lacam.contains("\nsolved=0\n") && lacam.contains("\nsoc_lb=474\n") && lacam.ends_with("solution=\n"),
        "{lacam}"
    );
    assert_eq!(drive("eecbs"), "");
    assert!(drive("json").starts_with("{\n  \"status\": \"limit\",\n"));
    // Read back, every format gives the JSON's verdict: no plan (exit 1), with the bound
    // where the format holds one.
    let dir = tempfile::tempdir().unwrap();
    let inst = movingai::load(None, &root().join(scen), Some(20)).unwrap();
    for &(name, format) in FORMATS {
        let file = dir.path().join(format!("limit.{name}"));
        std::fs::write(&file, drive(name)).unwrap();
        let out =
            run(bin("mapf-validate").args(["--scen", scen, "--agents", k, "--format", name]).arg(&file), b"");
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert_eq!(out.status.code(), Some(1), "{name}: {stdout}{}", String::from_utf8_lossy(&out.stderr));
        let verdict =
            stdout.split_once(": invalid").map_or(stdout.to_string(), |(_, v)| format!("invalid{v}"));
        assert!(verdict.starts_with("invalid: no plan: the run stopped at a limit ("), "{name}: {stdout}");
        let back = plan::load(&file, &inst, format.into()).unwrap().only().unwrap().plan;
        assert!(back.paths.is_empty() && matches!(back.claims.status, Status::Limit { .. }), "{name}");
        let bound = if name == "eecbs" { None } else { Some(474) };
        assert_eq!(back.claims.lower_bound, bound, "{name}");
    }
}

#[test]
fn formats_the_instance_cannot_have_are_refused_before_the_search() {
    let dir = tempfile::tempdir().unwrap();
    let out_file = dir.path().join("plan.out");
    let cases: &[(&[&str], &str)] = &[
        (
            &["--scen", "fixtures/pillar-4-3.scen", "--format", "tracker"],
            "mapf-drive: error: fixtures/pillar-4-3.scen: the MAPF Tracker names instances by scen files called <map>-<even|random>-<N>.scen, but this one is \"pillar-4-3.scen\"\n",
        ),
        (
            &["--graph", "fixtures/square-graph.json", "--format", "lacam"],
            "mapf-drive: error: fixtures/square-graph.json: LaCAM plan files name grid cells, but the instance is a JSON graph (write --format json)\n",
        ),
        (
            &["--graph", "fixtures/square-graph.json", "--format", "tracker"],
            "mapf-drive: error: fixtures/square-graph.json: the MAPF Tracker lists MovingAI instances, but this one is a JSON graph (give --map and --scen)\n",
        ),
    ];
    for (args, want) in cases {
        let out = run(bin("mapf-drive").args(*args).arg("-o").arg(&out_file), b"");
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert_eq!(String::from_utf8_lossy(&out.stderr), *want);
        // Refused before the search: no progress line, no file.
        assert!(!out_file.exists());
    }
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0, "temp files left behind");
}

#[test]
fn a_tracker_file_without_a_row_for_the_instance_says_what_it_has() {
    let (code, _, stderr) =
        validate("fixtures/empty-8-8-random-1.scen", "5", &root().join("fixtures/plans/valid/tracker.csv"));
    assert_eq!(code, 2);
    let file = root().join("fixtures/plans/valid/tracker.csv");
    assert_eq!(
        stderr,
        format!(
            "mapf-validate: error: {}: no row is for empty-8-8 random 1, 5 agents: it has rows for random-32-32-10 random 1, 20 agents (line 2), empty-8-8 random 1, 3 agents (line 3)\n",
            file.display()
        )
    );
}
