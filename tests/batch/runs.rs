//! Lists and ladders run once and resumed to nothing, plans written in every format,
//! plans folders whose names would collide, and a row's outcome as a tracker row.

use super::{answers, batch, write_list, SCEN};
use crate::util::{self, bin, fixture, output, stderr};
use std::path::Path;
use std::process::Output;
use std::time::Duration;

#[test]
fn a_list_runs_once_and_resumes_to_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let list = write_list(dir.path());
    let out = dir.path().join("r.csv");
    let plans = dir.path().join("plans");
    let args =
        [list.to_str().unwrap(), "-o", out.to_str().unwrap(), "-j", "2", "--plans", plans.to_str().unwrap()];
    let o = batch(&args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let rows = answers(&out);
    assert_eq!(rows.len(), 12, "{rows:#?}");
    assert!(rows.values().all(|a| a.starts_with("solved")), "{rows:#?}");
    let k20 = rows.iter().find(|(k, _)| k.ends_with("K=20 optimal embedded") && k.contains(SCEN)).unwrap();
    assert_eq!(k20.1, "solved Some(474) Some(474)", "{k20:?}");
    // One plan file per row, each valid.
    let files: Vec<_> = std::fs::read_dir(&plans).unwrap().map(|e| e.unwrap().path()).collect();
    assert_eq!(files.len(), 12);
    let prefix = "random-32-32-10-random-1.k20.standard.unbounded.embedded.--jobs_1-";
    let one = files.iter().find(|f| f.file_name().unwrap().to_string_lossy().starts_with(prefix));
    let one = one.unwrap_or_else(|| panic!("no {prefix}* in {files:?}"));
    let v = run_validate(&fixture(SCEN), 20, one);
    assert!(v.status.success(), "{}", String::from_utf8_lossy(&v.stdout));
    // The same command again runs nothing and changes nothing.
    let before = std::fs::read_to_string(&out).unwrap();
    let o = batch(&args);
    assert_eq!(o.status.code(), Some(0));
    assert!(
        stderr(&o).contains("0 rows written") && stderr(&o).contains("12 already there"),
        "{}",
        stderr(&o)
    );
    assert_eq!(std::fs::read_to_string(&out).unwrap(), before);
}

#[test]
fn plans_are_written_in_every_format_and_read_back_valid() {
    let dir = tempfile::tempdir().unwrap();
    let with_plans = |name: &str, scen: &Path, agents: &str, format: &str| {
        let (plans, out) = (dir.path().join(name), dir.path().join(format!("{name}.csv")));
        let o = batch(&[
            "--scen",
            scen.to_str().unwrap(),
            "--agents",
            agents,
            "--plans",
            plans.to_str().unwrap(),
            "--plans-format",
            format,
            "-o",
            out.to_str().unwrap(),
            "-q",
        ]);
        (o, plans, out)
    };
    let scen = fixture(SCEN);
    for (format, ext) in [("json", "json"), ("tracker", "csv"), ("lacam", "txt"), ("eecbs", "txt")] {
        let (o, plans, _) = with_plans(format, &scen, "5:10:5", format);
        assert_eq!(o.status.code(), Some(0), "{format}: {}", stderr(&o));
        for k in [5, 10] {
            let file = plans.join(format!("random-32-32-10-random-1.k{k}.standard.optimal.embedded.{ext}"));
            let v = bin("mapf-validate")
                .arg("--scen")
                .arg(&scen)
                .args(["--agents", &k.to_string(), "--format", format])
                .arg(&file)
                .output()
                .unwrap();
            let verdict = String::from_utf8_lossy(&v.stdout);
            assert!(
                v.status.success() && verdict.contains("valid: "),
                "{format} K={k}: {verdict}{}",
                stderr(&v)
            );
        }
    }
    // A format the instance cannot have is refused before anything runs.
    let (o, plans, out) = with_plans("refused", &fixture("tiny/pocket.scen"), "1", "tracker");
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("the MAPF Tracker names instances by scen files called"), "{}", stderr(&o));
    assert!(!out.exists() && !plans.exists(), "written before the refusal");
}

#[test]
fn a_rows_outcome_gives_its_tracker_row() {
    // The bench suite's --tracker path (benches/suite/run.rs): one row through the runner,
    // then the tracker row of the plan JSON its outcome keeps.
    use mapf_sat::batch::{child, plans, Env, Spec, Task};
    use mapf_sat::plan::format::tracker;
    let env = Env {
        drive: env!("CARGO_BIN_EXE_mapf-drive").into(),
        validate: env!("CARGO_BIN_EXE_mapf-validate").into(),
        timeout: Some(Duration::from_secs(60)),
        memory: None,
        plans: None,
        cancel: Default::default(),
        cpus: None,
    };
    let scen = fixture(SCEN).display().to_string();
    let row = |args: &str| {
        let task = Task::new(&Spec { scen: &scen, args, ..Spec::default() }, 20, Path::new("")).unwrap();
        let outcome = child::run(&env, &task).unwrap();
        tracker::write(&[plans::tracker_row(&task, &outcome).unwrap().expect("a tracker row")])
    };
    let solved = row("");
    let head = format!("{}\nrandom-32-32-10,random,1,20,474,474,\"", tracker::HEADER);
    assert!(solved.starts_with(&head), "{solved}");
    assert_eq!(solved.matches('\n').count(), 21, "the header, then one motion string per agent: {solved}");
    // A limit result: the proven bound, and the best plan found, at or above it.
    let limit = row("--max-delta 0 --engine classic");
    let head = format!("{}\nrandom-32-32-10,random,1,20,474,", tracker::HEADER);
    assert!(limit.starts_with(&head), "{limit}");
    let cost: u64 = limit[head.len()..].split(',').next().unwrap().parse().expect(&limit);
    assert!(cost >= 474, "{limit}");
}

fn run_validate(scen: &Path, k: usize, plan: &Path) -> Output {
    bin("mapf-validate")
        .arg("--scen")
        .arg(scen)
        .args(["--agents", &k.to_string()])
        .arg(plan)
        .output()
        .unwrap()
}

#[test]
fn plans_folder_names_never_collide_and_a_file_is_not_a_folder() {
    let dir = tempfile::tempdir().unwrap();
    for sub in ["a", "b"] {
        std::fs::create_dir(dir.path().join(sub)).unwrap();
        std::fs::copy(crate::util::root().join(util::MAP), dir.path().join(sub).join("empty-8-8.map"))
            .unwrap();
        std::fs::copy(crate::util::root().join(util::SCEN), dir.path().join(sub).join("x.scen")).unwrap();
    }
    let o = output(
        bin("mapf-batch")
            .arg("--scen")
            .arg(dir.path().join("a/x.scen"))
            .arg(dir.path().join("b/x.scen"))
            .args(["-k", "2", "--plans"])
            .arg(dir.path().join("plans"))
            .arg("-o")
            .arg(dir.path().join("r.csv")),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("would both write"), "{}", stderr(&o));
    let file = dir.path().join("file");
    std::fs::write(&file, "").unwrap();
    let o = output(
        bin("mapf-batch")
            .args(["--scen", util::SCEN, "-k", "2", "--plans"])
            .arg(&file)
            .arg("-o")
            .arg(dir.path().join("s.csv")),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("a file, not a folder"), "{}", stderr(&o));
}
