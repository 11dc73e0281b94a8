//! batch: mapf-batch end to end with the real mapf-drive: lists and ladders, resuming
//! after SIGKILL and torn lines, the results file's lock, write errors, malformed lists,
//! rows that crash, hang or run out of memory, shards under GNU parallel and a Slurm job
//! array, merge; and two `mapf-drive --export` runs into one folder.

use crate::util::{bin, fixture, require_tool};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// random-32-32-10-random-1 (every K up to 60 solves; K <= 45 in well under a second).
const SCEN: &str = "random-32-32-10-random-1.scen";

/// Writes the list of this module's tests into `dir`: 12 rows in 4 ladders, fast ones.
fn write_list(dir: &Path) -> PathBuf {
    let scen = fixture(SCEN);
    let pocket = fixture("tiny/pocket.scen");
    let text = format!(
        "map,scen,agents,algorithm,eps,args\n\
         ,{s},5:30:5,,,\n\
         ,{s},10:30:10,bounded,0.1,\n\
         ,{s},20,unbounded,,--jobs 1\n\
         ,{p},1:2,,,\n",
        s = scen.display(),
        p = pocket.display()
    );
    let path = dir.join("list.csv");
    std::fs::write(&path, text).unwrap();
    path
}

/// Runs mapf-batch with `args`; returns its output.
fn batch(args: &[&str]) -> Output {
    bin("mapf-batch").args(args).stdin(Stdio::null()).output().expect("run mapf-batch")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Returns a results file's rows as key -> answer (status, sum of costs, lower bound,
/// makespan, iterations); panics on a duplicate key or a line that is not whole.
fn answers(path: &Path) -> BTreeMap<String, String> {
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.ends_with('\n'), "{}: last line not whole", path.display());
    let rows = mapf_sat::batch::results::parse(&text, &path.display().to_string()).unwrap();
    let mut out = BTreeMap::new();
    for r in rows {
        let o = &r.outcome;
        // Since issue 17 an answer may come from the incumbent, whose search races the SAT
        // side: only an optimal row's sum of costs and a row's status and lower bound are
        // the same from run to run (the plan, its makespan and the iterations may differ;
        // bounded and unbounded costs and bounds too).
        let key = r.key.to_string();
        let answer = match o.status().word() {
            "solved" if key.contains(" optimal ") => {
                format!("solved {:?} {:?}", o.sum_of_costs, o.lower_bound)
            }
            "limit" if key.contains(" optimal ") => format!("limit {:?}", o.lower_bound),
            word => word.to_owned(),
        };
        assert!(out.insert(r.key.to_string(), answer).is_none(), "{}: {} twice", path.display(), r.key);
    }
    out
}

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
    // A limit result: the proven bound, and the best plan found (issue 17), at or above it.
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
fn sigkill_mid_batch_then_the_same_command_gives_every_row_once() {
    let dir = tempfile::tempdir().unwrap();
    let list = write_list(dir.path());
    let whole = dir.path().join("whole.csv");
    let o = batch(&[list.to_str().unwrap(), "-o", whole.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));

    let out = dir.path().join("r.csv");
    let args = [list.to_str().unwrap(), "-o", out.to_str().unwrap(), "-q"];
    let mut child = bin("mapf-batch").args(args).stdin(Stdio::null()).spawn().unwrap();
    let t0 = Instant::now();
    // Kill it once a few rows are in, mid-batch.
    loop {
        let lines = std::fs::read_to_string(&out).map(|t| t.lines().count()).unwrap_or(0);
        if lines >= 5 {
            break;
        }
        assert!(t0.elapsed() < Duration::from_secs(30), "no rows appeared");
        std::thread::sleep(Duration::from_millis(5));
    }
    // SAFETY: a signal to our own child.
    unsafe { libc::kill(i32::try_from(child.id()).unwrap(), libc::SIGKILL) };
    child.wait().unwrap();
    let partial = std::fs::read_to_string(&out).unwrap();
    let n = partial.lines().count() - 1;
    assert!(n < 12, "the batch finished before it was killed ({n} rows)");
    // A run killed mid-write leaves a torn last line: it is dropped, never read. The tear
    // is simulated (a SIGKILL that lands inside the one write of a row cannot be timed from
    // here): the partial row a killed writer would leave is appended by hand.
    std::fs::write(&out, format!("{partial},{},40,optimal,,standard,emb", fixture(SCEN).display())).unwrap();
    let o = batch(&args[..3]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).contains("dropped a torn last line"), "{}", stderr(&o));
    assert!(stderr(&o).contains(&format!("{} rows written", 12 - n)), "{}", stderr(&o));
    assert_eq!(answers(&out), answers(&whole));
}

#[test]
fn a_second_batch_on_the_same_file_is_refused_and_sigint_or_sigterm_keeps_the_rows() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r.csv");
    let scen = fixture(SCEN);
    // K = 20 solves at once; K = 120 runs into its 3-second limit (in the paper's loop;
    // K = 60 was sometimes solved in time on a fast machine).
    let args = [
        "--scen",
        scen.to_str().unwrap(),
        "--agents",
        "20:120:100",
        "--timeout",
        "3",
        "--args",
        "--engine classic",
        "-o",
        out.to_str().unwrap(),
    ];
    let first = bin("mapf-batch").args(args).stdin(Stdio::null()).stderr(Stdio::piped()).spawn().unwrap();
    let t0 = Instant::now();
    while std::fs::read_to_string(&out).map_or(0, |t| t.lines().count()) < 2 {
        assert!(t0.elapsed() < Duration::from_secs(20), "first row never came");
        std::thread::sleep(Duration::from_millis(10));
    }
    let second = batch(&args);
    assert_eq!(second.status.code(), Some(2), "{}", stderr(&second));
    assert!(stderr(&second).contains("in use by another mapf-batch run (locked)"), "{}", stderr(&second));
    // SIGINT stops the first cleanly: exit 130, the K = 20 row kept, K = 120 dropped.
    // SAFETY: a signal to our own child.
    unsafe { libc::kill(i32::try_from(first.id()).unwrap(), libc::SIGINT) };
    let o = first.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    assert!(stderr(&o).contains("interrupted by SIGINT"), "{}", stderr(&o));
    let rows = answers(&out);
    assert_eq!(rows.len(), 1, "{rows:#?}");
    // SIGTERM the same way (the same handler and code path as SIGINT): exit 143, the K = 120
    // row in flight dropped, the row written kept.
    let term = bin("mapf-batch").args(args).stdin(Stdio::null()).stderr(Stdio::piped()).spawn().unwrap();
    std::thread::sleep(Duration::from_millis(1000));
    // SAFETY: a signal to our own child.
    unsafe { libc::kill(i32::try_from(term.id()).unwrap(), libc::SIGTERM) };
    let o = term.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(143), "{}", stderr(&o));
    assert!(stderr(&o).contains("interrupted by SIGTERM"), "{}", stderr(&o));
    assert_eq!(answers(&out), rows);
    // Then the lock is free again and the rest runs.
    let o = batch(&args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let rows = answers(&out);
    let large = rows.iter().find(|(key, _)| key.contains("K=120")).map(|(_, row)| row);
    assert!(large.is_some_and(|row| row.starts_with("limit Some(")), "{rows:#?}");
}

#[test]
fn crashes_hangs_and_memory_blow_ups_are_rows() {
    let dir = tempfile::tempdir().unwrap();
    let scen = fixture(SCEN);
    let list = dir.path().join("list.csv");
    std::fs::write(
        &list,
        format!(
            // The default engine plans K = 5 without a solver call: the crash needs the classic loop.
            "scen,agents,solver,args\n{s},20,,\n{s},5,fixtures/fake-solver segv {{}},--engine classic\n{h},2,,\n",
            s = scen.display(),
            h = fixture("tiny/hang.scen").display()
        ),
    )
    .unwrap();
    let out = dir.path().join("r.csv");
    let t0 = Instant::now();
    let o = bin("mapf-batch")
        .args([
            list.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "-j",
            "4",
            "--timeout",
            "1",
            "--memory",
            "150",
        ])
        .args(["--drive", fixture("fake-drive").to_str().unwrap()])
        .env("REAL_MAPF_DRIVE", env!("CARGO_BIN_EXE_mapf-drive"))
        .stdin(Stdio::null())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let elapsed = t0.elapsed();
    assert!(elapsed < Duration::from_secs(14), "took {elapsed:?}");
    let text = std::fs::read_to_string(&out).unwrap();
    let rows = mapf_sat::batch::results::parse(&text, "r.csv").unwrap();
    let find = |k: usize| rows.iter().find(|r| r.key.agents == k).unwrap();
    assert_eq!(find(20).outcome.status().word(), "solved");
    let crash = &find(5).outcome;
    assert_eq!((crash.status().word(), crash.message.contains("signal 11")), ("error", true), "{crash:?}");
    let hang = &find(2).outcome;
    assert_eq!((hang.status().word(), hang.limit.as_str()), ("limit", "time"), "{hang:?}");
    assert!(hang.wall_seconds >= 7.0, "killed before --timeout + 5 s: {hang:?}");
    // K = 60 needs more than 100 MiB of address space in the classic loop (the default
    // engine's formulas are smaller), K = 20 much less.
    let out = dir.path().join("m.csv");
    let scen = scen.to_str().unwrap();
    let o = batch(&[
        "--scen",
        scen,
        "--agents",
        "20:60:40",
        "--all-rungs",
        "--args",
        "--engine classic",
        "--memory",
        "100",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = std::fs::read_to_string(&out).unwrap();
    let rows = mapf_sat::batch::results::parse(&text, "m.csv").unwrap();
    assert_eq!(rows[0].outcome.status().word(), "solved", "{rows:?}");
    let memory = &rows[1].outcome;
    assert_eq!((memory.status().word(), memory.limit.as_str()), ("limit", "memory"), "{memory:?}");
    // Which allocation fails varies (the heap's, a new thread's signal stack): the row
    // says the limit and quotes it.
    assert!(memory.message.starts_with("out of memory at --memory 100 MiB: "), "{memory:?}");
}

#[test]
fn a_malformed_list_is_refused_before_anything_runs() {
    let dir = tempfile::tempdir().unwrap();
    let scen = fixture(SCEN);
    let cases = [
        (format!("scen,agents,colour\n{},5,red\n", scen.display()), "list.csv:1: unknown column \"colour\""),
        (format!("scen,agents\n{s},5\n{s},5x\n", s = scen.display()), "list.csv:3: agents: expected K"),
        (
            format!("scen,agents\n{},5\nno-such.scen,5\n", scen.display()),
            "list.csv:3: cannot use this instance",
        ),
        (format!("scen,agents\n{},999\n", scen.display()), "list.csv:2: K = 999, but"),
        // The runner reads mapf-drive's JSON and passes -q: a row may not change either.
        (
            format!("scen,agents,args\n{},5,--format lacam\n", scen.display()),
            "list.csv:2: extra flags may not set --format",
        ),
        (format!("scen,agents,args\n{},5,-q\n", scen.display()), "list.csv:2: extra flags may not set -q"),
        // mapf-batch's --memory sets the child's.
        (
            format!("scen,agents,args\n{},5,--memory 64\n", scen.display()),
            "list.csv:2: extra flags may not set --memory",
        ),
    ];
    for (text, want) in cases {
        let list = dir.path().join("list.csv");
        std::fs::write(&list, text).unwrap();
        let out = dir.path().join("r.csv");
        let o = batch(&[list.to_str().unwrap(), "-o", out.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{want}: {}", stderr(&o));
        assert!(stderr(&o).contains(want), "{want}: {}", stderr(&o));
        assert!(!out.exists(), "{want}: a results file was written");
    }
}

#[test]
fn a_write_error_is_clear_and_keeps_the_rows_written() {
    let dir = tempfile::tempdir().unwrap();
    let list = write_list(dir.path());
    let o = batch(&[list.to_str().unwrap(), "-o", "/dev/full"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("mapf-batch: error: /dev/full: No space left on device"), "{}", stderr(&o));

    // A small tmpfs that fills up after a few rows.
    let mnt = dir.path().join("small");
    std::fs::create_dir(&mnt).unwrap();
    let mounted =
        Command::new("mount").args(["-t", "tmpfs", "-o", "size=8k"]).arg("tmpfs").arg(&mnt).output();
    if !mounted.as_ref().is_ok_and(|m| m.status.success()) {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "cannot mount a tmpfs (needs root): {mounted:?}"
        );
        eprintln!("note: cannot mount a tmpfs (needs root); the disk-full test skipped");
        return;
    }
    struct Unmount(PathBuf);
    impl Drop for Unmount {
        fn drop(&mut self) {
            let _ = Command::new("umount").arg(&self.0).status();
        }
    }
    let _unmount = Unmount(mnt.clone());
    // One of the two pages taken, so the results file gets one page: about 20 rows.
    std::fs::write(mnt.join("filler"), vec![b'x'; 4096]).unwrap();
    let big = dir.path().join("big.csv");
    let scen = fixture("tiny/pocket.scen");
    let mut text = String::from("scen,agents,algorithm,solver\n");
    for solver in ["embedded", "kissat", "cadical", "minisat", "embedded --x", "a", "b", "c"] {
        for algorithm in ["optimal", "unbounded", "makespan"] {
            text.push_str(&format!("{},1:2,{algorithm},{solver}\n", scen.display()));
        }
    }
    std::fs::write(&big, text).unwrap();
    let out = mnt.join("r.csv");
    let o = batch(&[big.to_str().unwrap(), "-o", out.to_str().unwrap(), "--all-rungs"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains(&format!("{}: No space left on device", out.display())), "{}", stderr(&o));
    let kept = answers(&out);
    assert!(kept.len() >= 5 && kept.len() < 48, "{} rows kept", kept.len());
}

/// The shards' files merged equal the unsharded run's, and merge names missing rows.
fn check_merge(dir: &Path, list: &Path, shards: &[PathBuf]) {
    let whole = dir.join("whole.csv");
    let o = batch(&[list.to_str().unwrap(), "-o", whole.to_str().unwrap(), "-q"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let merged = dir.join("all.csv");
    let mut args: Vec<&str> = vec!["merge", "--list", list.to_str().unwrap(), "-o", merged.to_str().unwrap()];
    args.extend(shards.iter().map(|s| s.to_str().unwrap()));
    let o = batch(&args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(answers(&merged), answers(&whole));
    // Without the last shard, its rows are named missing (exit 1).
    let o = batch(&args[..args.len() - 1]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("missing: ") && stderr(&o).contains("list.csv:"), "{}", stderr(&o));
}

#[test]
fn three_shards_under_gnu_parallel_merge_into_the_unsharded_rows() {
    if !require_tool("parallel") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let list = write_list(dir.path());
    let o = Command::new("parallel")
        .args(["--will-cite", "--halt", "now,fail=1"])
        .arg(format!(
            "{} {} --shard {{}}/3 -o {}/shard-{{}}.csv -q",
            env!("CARGO_BIN_EXE_mapf-batch"),
            list.display(),
            dir.path().display()
        ))
        .args([":::", "1", "2", "3"])
        .stdin(Stdio::null())
        .output()
        .unwrap();
    assert!(o.status.success(), "parallel: {}", stderr(&o));
    let shards: Vec<PathBuf> = (1..=3).map(|i| dir.path().join(format!("shard-{i}.csv"))).collect();
    let sizes: Vec<usize> = shards.iter().map(|s| answers(s).len()).collect();
    assert!(sizes.iter().all(|&n| n > 0), "{sizes:?}");
    check_merge(dir.path(), &list, &shards);
}

#[test]
fn a_slurm_job_array_runs_the_shards_and_a_dependent_job_merges_them() {
    // scripts/test.sh starts a one-node Slurm (scripts/slurm-local.sh) and sets
    // MAPF_SAT_SLURM=1; elsewhere the test needs a running Slurm of its own.
    if std::env::var("MAPF_SAT_SLURM").as_deref() != Ok("1") {
        assert!(std::env::var("CI").as_deref() != Ok("true"), "no Slurm: scripts/test.sh starts one");
        eprintln!("note: MAPF_SAT_SLURM is not 1 (no Slurm started by scripts/test.sh); test skipped");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let list = write_list(dir.path());
    let d = dir.path().display();
    let batch_bin = env!("CARGO_BIN_EXE_mapf-batch");
    let sbatch = |args: &[String]| {
        let o = Command::new("sbatch").arg("--parsable").args(args).output().unwrap();
        assert!(o.status.success(), "sbatch: {}", stderr(&o));
        String::from_utf8_lossy(&o.stdout).trim().to_owned()
    };
    let array = sbatch(&[
        "--array=1-3".into(),
        format!("--output={d}/task-%a.log"),
        format!(
            "--wrap={batch_bin} {} --shard $SLURM_ARRAY_TASK_ID/3 -o {d}/shard-$SLURM_ARRAY_TASK_ID.csv",
            list.display()
        ),
    ]);
    let merged = dir.path().join("slurm-all.csv");
    let merge_job = sbatch(&[
        format!("--dependency=afterok:{array}"),
        format!("--output={d}/merge.log"),
        format!(
            "--wrap={batch_bin} merge --list {} -o {} {d}/shard-1.csv {d}/shard-2.csv {d}/shard-3.csv",
            list.display(),
            merged.display()
        ),
    ]);
    let t0 = Instant::now();
    loop {
        let q = Command::new("squeue").args(["-h", "-j", &format!("{array},{merge_job}")]).output().unwrap();
        if q.status.success() && q.stdout.is_empty() {
            break;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "Slurm jobs still queued: {}",
            String::from_utf8_lossy(&q.stdout)
        );
        std::thread::sleep(Duration::from_millis(500));
    }
    let log = std::fs::read_to_string(dir.path().join("merge.log")).unwrap_or_default();
    assert!(merged.exists(), "the merge job wrote nothing: {log}");
    assert!(log.contains("12 rows, 0 missing"), "{log}");
    let shards: Vec<PathBuf> = (1..=3).map(|i| dir.path().join(format!("shard-{i}.csv"))).collect();
    check_merge(dir.path(), &list, &shards);
    let whole = dir.path().join("whole.csv");
    assert_eq!(answers(&merged), answers(&whole));
}

#[test]
fn merge_refuses_contradictions() {
    let dir = tempfile::tempdir().unwrap();
    let header = mapf_sat::batch::row::HEADER;
    let row = |solver: &str, cost: u64| {
        format!(",s.scen,5,optimal,,standard,{solver},,solved,,{cost},{cost},,9,0.1,1,0.0,0.0,1,1,3.0,\n")
    };
    let a = dir.path().join("a.csv");
    let b = dir.path().join("b.csv");
    std::fs::write(&a, format!("{header}\n{}", row("embedded", 50))).unwrap();
    std::fs::write(&b, format!("{header}\n{}", row("kissat", 51))).unwrap();
    let out = dir.path().join("all.csv");
    let o = batch(&["merge", a.to_str().unwrap(), b.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("optimal rows disagree on the optimum: 50"), "{}", stderr(&o));
    assert!(stderr(&o).contains("is below the proven lower bound 51"), "{}", stderr(&o));
    assert!(!out.exists());
    // Two runs of the same row (same key) that disagree are refused too, not taken for a
    // duplicate of which the first is kept.
    std::fs::write(&b, format!("{header}\n{}", row("embedded", 51))).unwrap();
    let o = batch(&["merge", a.to_str().unwrap(), b.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let at = |f: &Path| format!("s.scen K=5 optimal embedded at {}:2", f.display());
    assert!(
        stderr(&o).contains(&format!(
            "optimal rows disagree on the optimum: 50 ({}); 51 ({})",
            at(&a),
            at(&b)
        )),
        "{}",
        stderr(&o)
    );
    assert!(!out.exists());
    // A malformed row is named with its file and line.
    std::fs::write(&b, format!("{header}\n{}", row("kissat", 50).replace("solved", "done"))).unwrap();
    let o = batch(&["merge", a.to_str().unwrap(), b.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("b.csv:2: status: expected solved"), "{}", stderr(&o));
}

#[test]
fn two_exports_into_one_folder_lose_no_manifest_entry() {
    let dir = tempfile::tempdir().unwrap();
    let fam = dir.path().join("fam");
    std::fs::create_dir(&fam).unwrap();
    let export = |k: &str| {
        bin("mapf-drive")
            .args(["--scen", &fixture(SCEN).display().to_string(), "--agents", k, "-q", "--export"])
            .arg(&fam)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    // While someone holds the folder's lock, a run waits for it before merging.
    let folder = std::fs::File::open(&fam).unwrap();
    // SAFETY: flock on a descriptor we own.
    assert_eq!(unsafe { libc::flock(std::os::unix::io::AsRawFd::as_raw_fd(&folder), libc::LOCK_EX) }, 0);
    let waiting = export("20");
    std::thread::sleep(Duration::from_millis(1500));
    assert!(!fam.join("manifest.json").exists(), "merged without the lock");
    drop(folder);
    let o = waiting.wait_with_output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains(&format!("mapf-drive: waiting for {}'s lock", fam.display())),
        "{}",
        stderr(&o)
    );
    // Runs at the same time: every run's entries are in the manifest.
    let runs: Vec<_> = ["5", "10", "15", "25"].into_iter().map(export).collect();
    for r in runs {
        let o = r.wait_with_output().unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let manifest = mapf_sat::export::Manifest::read(&fam).unwrap();
    let mut ks: Vec<u64> = manifest.entries.iter().map(|e| e.agents).collect();
    ks.sort_unstable();
    ks.dedup();
    assert_eq!(ks, [5, 10, 15, 20, 25], "{:?}", manifest.entries.iter().map(|e| &e.file).collect::<Vec<_>>());
}
