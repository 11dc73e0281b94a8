//! Rows that crash, hang or run out of memory are rows; a malformed list is refused
//! before anything runs; a write error is clear and keeps the rows written; a drive
//! that is not mapf-drive proves nothing.

use super::{answers, batch, write_list, SCEN};
use crate::util::{self, bin, fixture, output, stderr};
use std::os::unix::fs::PermissionsExt;
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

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

#[test]
fn a_drive_that_is_not_mapf_drive_proves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let r = dir.path().join("r.csv");
    // /bin/false is refused before any row runs: it does not take mapf-drive's flags.
    let o = output(
        bin("mapf-batch").args(["--scen", util::SCEN, "-k", "2", "--drive", "/bin/false", "-o"]).arg(&r),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("/bin/false refuses"), "{}", stderr(&o));
    // A drive that takes the flags but exits 1 without mapf-drive's 'no plan exists'.
    let fake = dir.path().join("drive");
    std::fs::write(
        &fake,
        "#!/bin/sh\ncase \" $* \" in *\" --help \"*) exit 0;; esac\necho oops >&2\nexit 1\n",
    )
    .unwrap();
    std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).unwrap();
    let o = output(
        bin("mapf-batch").args(["--scen", util::SCEN, "-k", "2", "--drive"]).arg(&fake).arg("-o").arg(&r),
    );
    let text = std::fs::read_to_string(&r).unwrap();
    assert!(!text.contains("unsolvable"), "{text}");
    assert!(text.contains(",error,"), "{text}\n{}", stderr(&o));
    // An unknown flag in the args is refused before anything runs.
    let t = dir.path().join("t.csv");
    let o =
        output(bin("mapf-batch").args(["--scen", util::SCEN, "-k", "2", "--args", "--bogus", "-o"]).arg(&t));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("refuses \"--bogus\""), "{}", stderr(&o));
    assert!(!t.exists());
    let o = output(
        bin("mapf-batch")
            .args(["--scen", util::SCEN, "--agents", "2", "--drive", "/nonexistent", "-o"])
            .arg(dir.path().join("s.csv")),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("cannot run mapf-drive /nonexistent: no such program"), "{}", stderr(&o));
}

/// Rows that die at the memory cap leave no formula files in TMPDIR: each row's temp
/// files go to a folder of its own, removed after the row.
#[test]
fn rows_killed_at_the_memory_cap_leave_no_temp_files() {
    if !crate::util::require_solver("kissat") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let tmp = dir.path().join("tmp");
    std::fs::create_dir(&tmp).unwrap();
    let list = dir.path().join("list.csv");
    // The benchmarks' empty-16-16 where they are (beside the project), else the 8x8.
    let m = crate::util::root().join("../shared/benchmarks/movingai");
    let (map, scen) = (m.join("maps/empty-16-16.map"), m.join("scen/empty-16-16-random-1.scen"));
    let (map, scen, ks) = if scen.exists() {
        (map, scen, "10:50:10")
    } else {
        (fixture("empty-8-8.map"), fixture("empty-8-8-random-1.scen"), "8:32:8")
    };
    std::fs::write(
        &list,
        format!(
            "map,scen,agents,algorithm,eps,solver\n{},{},{ks},unbounded,,kissat\n",
            map.display(),
            scen.display()
        ),
    )
    .unwrap();
    let out = dir.path().join("r.csv");
    let o = bin("mapf-batch")
        .arg(&list)
        .args(["--timeout", "5", "--memory", "20", "--all-rungs", "-o"])
        .arg(&out)
        .env("TMPDIR", &tmp)
        .stdin(Stdio::null())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let left: Vec<_> = std::fs::read_dir(&tmp).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert!(left.is_empty(), "left in TMPDIR: {left:?}");
}

/// An out-of-memory row is a memory limit whatever the child prints after the
/// allocator's line (a backtrace under RUST_BACKTRACE=1), and a cap too small for
/// mapf-drive to start is refused before anything runs.
#[test]
fn out_of_memory_is_a_memory_limit_and_a_cap_too_small_to_start_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let scen = fixture(SCEN);
    let out = dir.path().join("r.csv");
    let o = bin("mapf-batch")
        .args(["--scen", scen.to_str().unwrap(), "--agents", "60", "--args", "--engine classic --no-planner"])
        .args(["--timeout", "60", "--memory", "100", "-o"])
        .arg(&out)
        .env("RUST_BACKTRACE", "1")
        .stdin(Stdio::null())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let rows = mapf_sat::batch::results::parse(&std::fs::read_to_string(&out).unwrap(), "r.csv").unwrap();
    let row = &rows[0].outcome;
    assert_eq!((row.status().word(), row.limit.as_str()), ("limit", "memory"), "{row:?}");
    let o = bin("mapf-batch")
        .args(["--scen", scen.to_str().unwrap(), "--agents", "5", "--memory", "1", "-o"])
        .arg(dir.path().join("r1.csv"))
        .stdin(Stdio::null())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--memory 1 MiB is too small"), "{}", stderr(&o));
    assert!(!dir.path().join("r1.csv").exists());
}
