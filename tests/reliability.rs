//! reliability: issue 18's edges, one test per item: huge numbers, output files (inputs,
//! umask, modes, symlinks, missing folders, both-or-none), a stderr that cannot be
//! written, SIGHUP, and the batch's drive and merge.

use crate::util::{bin, fixture};
use std::os::unix::fs::PermissionsExt;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const MAP: &str = "fixtures/empty-8-8.map";
const SCEN: &str = "fixtures/empty-8-8-random-1.scen";

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn output(cmd: &mut Command) -> Output {
    cmd.stdin(Stdio::null()).output().expect("run")
}

/// Runs `cmd` with `umask` as its umask.
fn with_umask(cmd: &mut Command, umask: u32) -> Output {
    // SAFETY: umask(2) is async-signal-safe; nothing else runs between fork and exec.
    unsafe {
        cmd.pre_exec(move || {
            libc::umask(umask as libc::mode_t);
            Ok(())
        });
    }
    output(cmd)
}

fn mode(path: &Path) -> u32 {
    std::fs::metadata(path).unwrap().permissions().mode() & 0o777
}

/// Returns the names in `dir` that start with `.mapf-sat-` (temp files left behind).
fn leftovers(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(".mapf-sat-") || n.starts_with("mapf-sat-"))
        .collect()
}

/// Writes a valid 3-agent plan of the fixture instance to `dir/plan.json`.
fn plan(dir: &Path) -> PathBuf {
    let path = dir.join("plan.json");
    let o = output(bin("mapf-drive").args(["--map", MAP, "--scen", SCEN, "-k", "3", "-q", "-o"]).arg(&path));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    path
}

#[test]
fn r1_a_huge_timeout_is_refused_not_a_panic() {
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

#[test]
fn r2_merge_refuses_an_output_a_running_batch_holds() {
    let dir = tempfile::tempdir().unwrap();
    let header = mapf_sat::batch::row::HEADER;
    let a = dir.path().join("a.csv");
    std::fs::write(&a, format!("{header}\n")).unwrap();
    let held = dir.path().join("held.csv");
    std::fs::write(&held, format!("{header}\n")).unwrap();
    let file = std::fs::File::open(&held).unwrap();
    let _lock = mapf_sat::lock::Lock::try_exclusive(file, &held).unwrap().unwrap();
    let o = output(bin("mapf-batch").arg("merge").arg(&a).arg("-o").arg(&held));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("in use by another mapf-batch run (locked)"), "{}", stderr(&o));
}

#[test]
fn r20_a_timeout_is_named_as_the_timeout_not_the_calls_cap() {
    // Both engines, no planner (its incumbent could end the run first).
    for engine in ["default", "classic"] {
        let args = [
            "--scen",
            "fixtures/random-32-32-10-random-1.scen",
            "-k",
            "150",
            "--timeout",
            "1",
            "--no-planner",
        ];
        let o = output(bin("mapf-drive").args(args).args(["--engine", engine]).stdout(Stdio::null()));
        assert_eq!(o.status.code(), Some(4), "{}", stderr(&o));
        assert!(stderr(&o).contains("time limit reached (--timeout 1 s)"), "{engine}: {}", stderr(&o));
    }
}

#[test]
fn r3_a_closed_or_full_stderr_still_writes_the_result() {
    let dir = tempfile::tempdir().unwrap();
    let full = || std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap();
    let p = dir.path().join("p.json");
    let o = output(
        bin("mapf-drive").args(["--map", MAP, "--scen", SCEN, "-k", "3", "-o"]).arg(&p).stderr(full()),
    );
    assert_eq!(o.status.code(), Some(0));
    assert!(std::fs::read_to_string(&p).unwrap().contains("\"solved\""));
    // A closed pipe: stderr's reader is gone before the first line.
    let mut fds = [0; 2];
    // SAFETY: pipe(2) fills both descriptors, which the OwnedFds then own.
    let (reader, writer) = unsafe {
        assert_eq!(libc::pipe(fds.as_mut_ptr()), 0);
        use std::os::fd::FromRawFd;
        (std::os::fd::OwnedFd::from_raw_fd(fds[0]), std::os::fd::OwnedFd::from_raw_fd(fds[1]))
    };
    drop(reader);
    let q = dir.path().join("q.json");
    let o = output(
        bin("mapf-drive").args(["--map", MAP, "--scen", SCEN, "-k", "3", "-o"]).arg(&q).stderr(writer),
    );
    assert_eq!(o.status.code(), Some(0));
    assert!(q.exists());
    let o =
        output(bin("mapf-validate").args(["--map", MAP, "--scen", SCEN, "-k", "3"]).arg(&p).stderr(full()));
    assert_eq!(o.status.code(), Some(0));
    let r = dir.path().join("r.csv");
    let o = output(bin("mapf-batch").args(["--scen", SCEN, "--agents", "2:3", "-o"]).arg(&r).stderr(full()));
    assert_eq!(o.status.code(), Some(0));
    assert_eq!(std::fs::read_to_string(&r).unwrap().lines().count(), 3, "header and both rows");
}

#[test]
fn r4_a_huge_makespan_or_delta_is_refused_before_allocation() {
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
fn r5_an_input_is_never_the_output() {
    let dir = tempfile::tempdir().unwrap();
    let map = dir.path().join("m.map");
    let scen = dir.path().join("s.scen");
    std::fs::copy(MAP, &map).unwrap();
    std::fs::write(&scen, std::fs::read_to_string(SCEN).unwrap().replace("empty-8-8.map", "m.map")).unwrap();
    let scen_text = std::fs::read(&scen).unwrap();
    let base = |b: &str| {
        let mut c = bin(b);
        c.arg("--map").arg(&map).arg("--scen").arg(&scen).args(["-k", "3"]);
        c
    };
    let o = output(base("mapf-drive").arg("-o").arg(dir.path().join(".").join("s.scen")));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("it is the input"), "{}", stderr(&o));
    assert_eq!(std::fs::read(&scen).unwrap(), scen_text);
    let o = output(base("mapf-encode").arg("-o").arg(&map));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let p = dir.path().join("p.json");
    assert_eq!(output(base("mapf-drive").arg("-o").arg(&p)).status.code(), Some(0));
    let plan_text = std::fs::read(&p).unwrap();
    let o = output(base("mapf-render").arg(&p).arg("-o").arg(&p));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(std::fs::read(&p).unwrap(), plan_text);
    let ans = dir.path().join("ans");
    std::fs::write(&ans, "s UNSATISFIABLE\n").unwrap();
    let o = output(base("mapf-decode").arg(&ans).arg("-o").arg(&ans));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&ans).unwrap(), "s UNSATISFIABLE\n");
}

#[test]
fn r6_r7_new_files_honour_the_umask_replaced_ones_keep_their_mode_links_stay() {
    let dir = tempfile::tempdir().unwrap();
    let p = plan(dir.path());
    let drive = |out: &Path, umask: u32| {
        let o = with_umask(
            bin("mapf-drive").args(["--map", MAP, "--scen", SCEN, "-k", "3", "-q", "-o"]).arg(out),
            umask,
        );
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    };
    let new = dir.path().join("new.json");
    drive(&new, 0o002);
    assert_eq!(mode(&new), 0o664);
    std::fs::set_permissions(&new, std::fs::Permissions::from_mode(0o640)).unwrap();
    drive(&new, 0o077);
    assert_eq!(mode(&new), 0o640, "a replaced file keeps its mode");
    let cnf = dir.path().join("f.cnf");
    let o =
        with_umask(bin("mapf-encode").args(["--map", MAP, "--scen", SCEN, "-k", "3", "-o"]).arg(&cnf), 0o022);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(mode(&cnf), 0o644);
    let (svg, png) = (dir.path().join("p.svg"), dir.path().join("p.png"));
    let o = with_umask(
        bin("mapf-render")
            .args(["--map", MAP, "--scen", SCEN, "-k", "3"])
            .arg(&p)
            .arg("-o")
            .arg(&svg)
            .arg("--png")
            .arg(&png),
        0o022,
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!((mode(&svg), mode(&png)), (0o644, 0o644));
    // Through a symlink: the target is replaced, the link stays.
    let real = dir.path().join("real.json");
    std::fs::write(&real, "old").unwrap();
    let link = dir.path().join("link.json");
    std::os::unix::fs::symlink("real.json", &link).unwrap();
    drive(&link, 0o022);
    assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
    assert!(std::fs::read_to_string(&real).unwrap().contains("\"solved\""));
    assert!(leftovers(dir.path()).is_empty(), "{:?}", leftovers(dir.path()));
}

#[test]
fn r8_an_output_that_cannot_be_created_fails_before_the_search() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("nodir/x.json");
    let o = output(bin("mapf-drive").args(["--map", MAP, "--scen", SCEN, "-k", "3", "-o"]).arg(&bad));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).starts_with(&format!("mapf-drive: error: {}: ", bad.display())), "{}", stderr(&o));
    assert!(!stderr(&o).contains("delta"), "the search ran first: {}", stderr(&o));
    let o = output(bin("mapf-encode").args(["--map", MAP, "--scen", SCEN, "-k", "3", "-o"]).arg(&bad));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains(&bad.display().to_string()), "{}", stderr(&o));
}

#[test]
fn r11_sighup_is_a_clean_stop_that_leaves_no_temp_file() {
    let dir = tempfile::tempdir().unwrap();
    let tmp = dir.path().join("tmp");
    std::fs::create_dir(&tmp).unwrap();
    let pidfile = dir.path().join("pid");
    let plan = dir.path().join("plan.json");
    let child = bin("mapf-drive")
        .args(["--scen", "fixtures/tiny/pocket.scen", "--solver", "fixtures/fake-solver hang {}", "-o"])
        .arg(&plan)
        .env("TMPDIR", &tmp)
        .env("FAKE_SOLVER_PIDFILE", &pidfile)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while !pidfile.exists() || std::fs::read_to_string(&pidfile).unwrap().trim().is_empty() {
        assert!(t0.elapsed() < Duration::from_secs(20), "the fake solver never started");
        std::thread::sleep(Duration::from_millis(20));
    }
    // SAFETY: a signal to our own child.
    unsafe { libc::kill(i32::try_from(child.id()).unwrap(), libc::SIGHUP) };
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(129), "{}", stderr(&o));
    assert!(stderr(&o).contains("interrupted by SIGHUP"), "{}", stderr(&o));
    // mapf-drive writes its limit result on a signal (issue 17): whole, or not at all.
    if plan.exists() {
        let text = std::fs::read_to_string(&plan).unwrap();
        assert!(text.contains("\"status\": \"limit\"") && text.contains("interrupted by SIGHUP"), "{text}");
    }
    assert!(leftovers(dir.path()).is_empty(), "{:?}", leftovers(dir.path()));
    assert_eq!(std::fs::read_dir(&tmp).unwrap().count(), 0, "the solver's formula was left");
}

#[test]
fn r16_render_writes_both_files_or_neither() {
    let dir = tempfile::tempdir().unwrap();
    let p = plan(dir.path());
    let x = dir.path().join("x");
    let render = || {
        let mut c = bin("mapf-render");
        c.args(["--map", MAP, "--scen", SCEN, "-k", "3"]).arg(&p);
        c
    };
    let o = output(render().arg("-o").arg(&x).arg("--png").arg(&x));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--png and -o name the same file"), "{}", stderr(&o));
    assert!(!x.exists());
    let svg = dir.path().join("at.svg");
    let o = output(render().arg("--png").arg("/dev/full").arg("-o").arg(&svg));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(!svg.exists(), "the SVG was left though the PNG failed");
    assert!(leftovers(dir.path()).is_empty(), "{:?}", leftovers(dir.path()));
}

#[test]
fn r18_a_drive_that_is_not_mapf_drive_proves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let r = dir.path().join("r.csv");
    // /bin/false is refused before any row runs: it does not take mapf-drive's flags.
    let o =
        output(bin("mapf-batch").args(["--scen", SCEN, "-k", "2", "--drive", "/bin/false", "-o"]).arg(&r));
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
    let o =
        output(bin("mapf-batch").args(["--scen", SCEN, "-k", "2", "--drive"]).arg(&fake).arg("-o").arg(&r));
    let text = std::fs::read_to_string(&r).unwrap();
    assert!(!text.contains("unsolvable"), "{text}");
    assert!(text.contains(",error,"), "{text}\n{}", stderr(&o));
    // An unknown flag in the args is refused before anything runs.
    let t = dir.path().join("t.csv");
    let o = output(bin("mapf-batch").args(["--scen", SCEN, "-k", "2", "--args", "--bogus", "-o"]).arg(&t));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("refuses \"--bogus\""), "{}", stderr(&o));
    assert!(!t.exists());
    let o = output(
        bin("mapf-batch")
            .args(["--scen", SCEN, "--agents", "2", "--drive", "/nonexistent", "-o"])
            .arg(dir.path().join("s.csv")),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("cannot run mapf-drive /nonexistent: no such program"), "{}", stderr(&o));
}

#[test]
fn r9_r20_merge_knows_one_file_by_any_spelling_and_keeps_the_solved_row() {
    let dir = tempfile::tempdir().unwrap();
    let header = mapf_sat::batch::row::HEADER;
    let scen = fixture("empty-8-8-random-1.scen");
    let row = |scen: &str, status: &str, cost: &str| {
        format!(",{scen},5,optimal,,standard,embedded,,{status},,{cost},{cost},,9,0.1,1,0.0,0.0,1,1,3.0,\n")
    };
    let a = dir.path().join("a.csv");
    let b = dir.path().join("b.csv");
    let abs = scen.display().to_string();
    let dotted = format!("{}/./{}", scen.parent().unwrap().display(), "empty-8-8-random-1.scen");
    std::fs::write(&a, format!("{header}\n{}", row(&abs, "solved", "50"))).unwrap();
    std::fs::write(&b, format!("{header}\n{}", row(&dotted, "solved", "51"))).unwrap();
    let o = output(bin("mapf-batch").arg("merge").arg(&a).arg(&b));
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("optimal rows disagree on the optimum"), "{}", stderr(&o));
    // A limit row first, the solved one later: the solved one is kept.
    let limit = format!(",{abs},5,optimal,,standard,embedded,,limit,time,,40,,,0.1,1,0.0,0.0,1,1,3.0,\n");
    std::fs::write(&a, format!("{header}\n{limit}")).unwrap();
    let out = dir.path().join("all.csv");
    let o = output(bin("mapf-batch").arg("merge").arg(&a).arg(&b).arg("-o").arg(&out));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let merged = std::fs::read_to_string(&out).unwrap();
    assert!(merged.contains(",solved,"), "{merged}");
    assert_eq!(merged.lines().count(), 2, "{merged}");
}

#[test]
fn r14_a_corrupt_header_is_bad_input_at_its_line() {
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
}

#[test]
fn r15_an_interrupted_export_says_what_it_kept() {
    let dir = tempfile::tempdir().unwrap();
    let pidfile = dir.path().join("pid");
    let export = dir.path().join("export");
    let child = bin("mapf-drive")
        .args([
            "--scen",
            "fixtures/tiny/pocket.scen",
            "--solver",
            "fixtures/fake-solver plan {}",
            "-j",
            "1",
            "--export",
        ])
        .arg(&export)
        .env("FAKE_SOLVER_PIDFILE", &pidfile)
        .env("FAKE_SOLVER_PLAN", "0=unsat")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while std::fs::read_to_string(&pidfile).map_or(0, |t| t.lines().count()) < 2 {
        assert!(t0.elapsed() < Duration::from_secs(20), "the second solver call never started");
        std::thread::sleep(Duration::from_millis(20));
    }
    // SAFETY: a signal to our own child.
    unsafe { libc::kill(i32::try_from(child.id()).unwrap(), libc::SIGINT) };
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    // mapf-drive's limit result (issue 17): what the run proved, and its best plan if any.
    let result: serde_json::Value = serde_json::from_slice(&o.stdout).expect("a limit result");
    assert_eq!(result["status"], "limit", "{result}");
    let kept = std::fs::read_dir(&export)
        .unwrap()
        .filter(|e| e.as_ref().unwrap().path().to_string_lossy().ends_with(".cnf.xz"))
        .count();
    assert!(
        stderr(&o).contains(&format!("interrupted by SIGINT: exported {kept} formula(s)")),
        "{}",
        stderr(&o)
    );
    assert!(!stderr(&o).contains("nothing written"), "{}", stderr(&o));
}

/// The exit-code table (README.md, `mapf_sat::error`): each binary, each code it can
/// give that a short run can show. Signals: r11 here (129), tests/faults.rs (130, 143)
/// and tests/batch.rs (mapf-batch 130, 143).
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

#[test]
fn r19_without_k_the_plan_says_how_many_agents() {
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
fn r10_r20_plans_folder_names_never_collide_and_a_file_is_not_a_folder() {
    let dir = tempfile::tempdir().unwrap();
    for sub in ["a", "b"] {
        std::fs::create_dir(dir.path().join(sub)).unwrap();
        std::fs::copy(MAP, dir.path().join(sub).join("empty-8-8.map")).unwrap();
        std::fs::copy(SCEN, dir.path().join(sub).join("x.scen")).unwrap();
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
            .args(["--scen", SCEN, "-k", "2", "--plans"])
            .arg(&file)
            .arg("-o")
            .arg(dir.path().join("s.csv")),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("a file, not a folder"), "{}", stderr(&o));
}

#[test]
fn r20_an_empty_file_is_no_results_file_and_a_bom_is_accepted_everywhere() {
    let dir = tempfile::tempdir().unwrap();
    let empty = dir.path().join("empty.csv");
    std::fs::write(&empty, "").unwrap();
    let o = output(bin("mapf-batch").arg("merge").arg(&empty));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("empty: not a mapf-batch results file"), "{}", stderr(&o));
    let bom = |from: &str, name: &str| {
        let p = dir.path().join(name);
        let mut bytes = "\u{feff}".as_bytes().to_vec();
        bytes.extend(std::fs::read(from).unwrap());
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

#[test]
fn r12_r13_tracker_agent_count_is_invalid_and_lenient_reads_are_refused() {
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
    let lacam = std::fs::read_to_string("fixtures/plans/valid/lacam.txt").unwrap();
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

#[test]
fn r20_eps_reads_the_same_on_the_command_line_as_in_plans() {
    let o = output(
        bin("mapf-encode")
            .args(["--map", MAP, "--scen", SCEN, "-k", "2", "--eps", "1e-5"])
            .stdout(Stdio::piped()),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("c param algorithm bounded"));
}

#[test]
fn r11_encode_stopped_by_a_signal_leaves_no_temp_file() {
    for (signal, code) in [(libc::SIGHUP, 129), (libc::SIGTERM, 143), (libc::SIGINT, 130)] {
        let dir = tempfile::tempdir().unwrap();
        let cnf = dir.path().join("f.cnf");
        // A formula of about 150 MB: a second or so of work after the output is opened.
        let child = bin("mapf-encode")
            .args(["--scen", "fixtures/random-32-32-10-random-1.scen", "-k", "60", "--delta", "30", "-o"])
            .arg(&cnf)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let t0 = Instant::now();
        while leftovers(dir.path()).is_empty() {
            assert!(t0.elapsed() < Duration::from_secs(20), "the temp file never appeared");
            std::thread::sleep(Duration::from_millis(2));
        }
        // SAFETY: a signal to our own child.
        unsafe { libc::kill(i32::try_from(child.id()).unwrap(), signal) };
        let o = child.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(code), "{}", stderr(&o));
        assert!(!cnf.exists(), "a formula was written");
        assert!(leftovers(dir.path()).is_empty(), "{:?}", leftovers(dir.path()));
    }
}
