//! `mapf-drive --export`: the files around the optimum, their names and cleanliness,
//! the manifest and its GBD hashes, the hardness window, merging runs (also runs at
//! the same time into one folder), and the xz files as the system's `xz` reads them.

use crate::util::{bin, fixture, kissat, require_solver, run, stderr, strict_dimacs};
use mapf_sat::export::{hash, write_xz, Entry, Manifest};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// random-32-32-10-random-1 with 20 agents: Delta 0 is UNSAT, Delta 1 SAT (README).
const SCEN: &str = "fixtures/random-32-32-10-random-1.scen";
const D0: &str = "random-32-32-10.random-32-32-10-random-1.k20.standard.optimal.d0.cnf.xz";
const D1: &str = "random-32-32-10.random-32-32-10-random-1.k20.standard.optimal.d1.cnf.xz";

/// Runs mapf-drive with `args`; returns (exit code, stderr).
fn drive(args: &[&str]) -> (i32, String) {
    let out = run(bin("mapf-drive").args(args), b"");
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stderr).into_owned())
}

/// Returns the text of a `.cnf.xz` file as the system's `xz -d` decompresses it.
fn unxz(path: &Path) -> String {
    let out = Command::new("xz").arg("-d").arg("-c").arg(path).output().expect("run xz");
    assert!(out.status.success(), "xz -d {}: {}", path.display(), String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).expect("utf-8")
}

/// A temp folder for one test's exports (`fam`) and plan (`plan.json`).
struct Scratch {
    _dir: tempfile::TempDir,
    out: PathBuf,
    plan: PathBuf,
}

impl Scratch {
    fn new() -> Self {
        let dir = tempfile::tempdir().unwrap();
        let (out, plan) = (dir.path().join("fam"), dir.path().join("plan.json"));
        Scratch { _dir: dir, out, plan }
    }

    /// Runs mapf-drive on the first `k` agents of `scen`, exporting into `out`, with
    /// `extra` flags; returns (exit code, stderr).
    fn export(&self, scen: &str, k: &str, extra: &[&str]) -> (i32, String) {
        let (out, plan) = (self.out.to_str().unwrap(), self.plan.to_str().unwrap());
        drive(&[&["--scen", scen, "--agents", k, "-o", plan, "--export", out], extra].concat())
    }
}

fn files(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn writes_the_two_formulas_around_the_optimum() {
    let scratch = Scratch::new();
    let out = &scratch.out;
    let (code, err) = scratch.export(SCEN, "20", &[]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("exported 2 formula(s)"), "{err}");
    assert_eq!(files(out), ["DESCRIPTION.md", "manifest.csv", "manifest.json", D0, D1]);

    let manifest = Manifest::read(out).unwrap();
    let statuses: Vec<(&str, &str)> = manifest
        .entries
        .iter()
        .map(|e| (e.file.as_str(), if e.status == mapf_sat::plan::Answer::Sat { "SAT" } else { "UNSAT" }))
        .collect();
    assert_eq!(statuses, [(D0, "UNSAT"), (D1, "SAT")]);
    let have_xz = require_solver("xz");
    for e in &manifest.entries {
        assert_eq!(
            (e.map.as_str(), e.agents, e.model.as_str(), e.algorithm.as_str()),
            ("random-32-32-10", 20, "standard", "optimal")
        );
        assert_eq!(e.solver, "embedded");
        assert_eq!(e.bytes, std::fs::metadata(out.join(&e.file)).unwrap().len());
        if !have_xz {
            continue;
        }
        let text = unxz(&out.join(&e.file));
        // Competition-clean: comments first, exact p-line, no repeats; generator and
        // command line in the first comment lines.
        let clauses = strict_dimacs(&text);
        let mut lines = text.lines();
        assert!(lines.next().unwrap().starts_with("c mapf-sat "), "{text:.200}");
        let command = lines.next().unwrap();
        assert!(command.starts_with("c command ") && command.contains("--export"), "{command}");
        assert!(clauses.iter().all(|c| c.iter().all(|l| !c.contains(&-l))), "tautology in {}", e.file);
        assert_eq!(clauses.len() as u64, e.clauses);
        assert!(text.contains(&format!("\np cnf {} {}\n", e.variables, e.clauses)));
        assert!(text.contains(&format!("c param delta {}\n", e.delta)));
        // The manifest's hash is GBD's hash of the file.
        assert_eq!(hash::of_dimacs(text.as_bytes()).unwrap(), e.hash, "{}", e.file);
        // And the status is what a second solver says.
        if require_solver("kissat") {
            let sat = kissat(text.as_bytes()).is_some();
            assert_eq!(sat, e.status == mapf_sat::plan::Answer::Sat, "{}", e.file);
        }
    }
    // unxz is the same program under its other name; it must read the files too.
    if have_xz && require_solver("unxz") {
        let out = Command::new("unxz").arg("-c").arg(out.join(D1)).output().unwrap();
        assert!(out.status.success() && out.stdout.starts_with(b"c mapf-sat "));
    }

    let csv = std::fs::read_to_string(out.join("manifest.csv")).unwrap();
    let mut rows = csv.lines();
    assert_eq!(
        rows.next().unwrap().split(',').take(7).collect::<Vec<_>>(),
        ["file", "status", "variables", "clauses", "solve_seconds", "solver", "hash"]
    );
    assert!(rows.next().unwrap().starts_with(&format!("{D0},UNSAT,")));
    let description = std::fs::read_to_string(out.join("DESCRIPTION.md")).unwrap();
    for needle in ["2 formulas (1 SAT, 1 UNSAT)", "random-32-32-10", "MDD-SAT", "| solve time |", D1] {
        assert!(description.contains(needle), "{needle} not in\n{description}");
    }
}

#[test]
fn two_jobs_export_the_formulas_of_one() {
    // K = 50: optimum at Delta 5, so Deltas 4 and 5 bracket it; under --jobs 2 their
    // answers come in any order, and speculative Deltas are solved beside them.
    let manifests: Vec<Vec<(String, bool, String)>> = ["1", "2"]
        .iter()
        .map(|jobs| {
            let scratch = Scratch::new();
            let (code, err) = scratch.export(SCEN, "50", &["--jobs", jobs]);
            assert_eq!(code, 0, "--jobs {jobs}: {err}");
            let manifest = Manifest::read(&scratch.out).unwrap();
            let sat = |e: &Entry| e.status == mapf_sat::plan::Answer::Sat;
            manifest.entries.iter().map(|e| (e.file.clone(), sat(e), e.hash.clone())).collect()
        })
        .collect();
    assert_eq!(manifests[0].len(), 2, "{:?}", manifests[0]);
    assert!(manifests[0][0].0.ends_with(".d4.cnf.xz") && !manifests[0][0].1, "{:?}", manifests[0]);
    assert!(manifests[0][1].0.ends_with(".d5.cnf.xz") && manifests[0][1].1, "{:?}", manifests[0]);
    assert_eq!(manifests[0], manifests[1]);
}

#[test]
fn export_all_and_the_hardness_window() {
    let scratch = Scratch::new();

    // No formula takes an hour: the window leaves everything out, and says so.
    let (code, err) = scratch.export(SCEN, "20", &["--export-min-seconds", "3600"]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("exported 0 formula(s)") && err.contains("outside the hardness window"), "{err}");
    assert!(err.contains(D0) && err.contains(D1), "{err}");
    assert!(Manifest::read(&scratch.out).unwrap().entries.is_empty());

    let (code, err) = scratch.export(SCEN, "20", &["--export-all", "--export-xz-level", "0"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(Manifest::read(&scratch.out).unwrap().entries.len(), 2, "{err}");

    let (code, err) = scratch.export(SCEN, "20", &["--export-min-seconds", "5", "--export-max-seconds", "1"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("is above --export-max-seconds"), "{err}");
    let (code, err) = scratch.export(SCEN, "20", &["--export-xz-level", "10"]);
    assert_eq!(code, 2, "{err}");
    let (code, err) = drive(&["--scen", SCEN, "--agents", "20", "--export-all"]);
    assert_eq!(code, 2, "--export-all needs --export: {err}");
}

#[test]
fn runs_merge_into_one_manifest() {
    let scratch = Scratch::new();
    for (scen, k) in [(SCEN, "20"), ("fixtures/pillar-4-3.scen", "2"), (SCEN, "20")] {
        let (code, err) = scratch.export(scen, k, &[]);
        assert_eq!(code, 0, "{err}");
    }
    let manifest = Manifest::read(&scratch.out).unwrap();
    let maps: std::collections::BTreeSet<&str> = manifest.entries.iter().map(|e| e.map.as_str()).collect();
    assert_eq!(maps.into_iter().collect::<Vec<_>>(), ["pillar-4-3", "random-32-32-10"]);
    // The repeated run replaced its entries instead of adding them twice.
    assert_eq!(manifest.entries.iter().filter(|e| e.map == "random-32-32-10").count(), 2);
    let mut names: Vec<&str> = manifest.entries.iter().map(|e| e.file.as_str()).collect();
    names.dedup();
    assert_eq!(names.len(), manifest.entries.len());
    let description = std::fs::read_to_string(scratch.out.join("DESCRIPTION.md")).unwrap();
    assert!(description.contains("pillar-4-3, random-32-32-10"), "{description}");
}

#[test]
fn xz_files_are_renamed_into_place_only_when_complete() {
    let dir = tempfile::tempdir().unwrap();
    let mut cnf = mapf_sat::Cnf::new();
    let (a, b) = (cnf.fresh(), cnf.fresh());
    cnf.add(&[a, -b]);
    cnf.add(&[b]);
    let path = dir.path().join("f.cnf.xz");
    let bytes = write_xz(&path, &cnf, &["hello".into()], 6).unwrap();
    assert_eq!(bytes, std::fs::metadata(&path).unwrap().len());
    assert_eq!(files(dir.path()), ["f.cnf.xz"], "no temp file left");
    if require_solver("xz") {
        assert_eq!(unxz(&path), "c hello\np cnf 2 2\n1 -2 0\n2 0\n");
    }
    let missing = dir.path().join("no-such-dir").join("g.cnf.xz");
    assert!(write_xz(&missing, &cnf, &[], 1).is_err());
    assert_eq!(files(dir.path()), ["f.cnf.xz"]);
}

#[test]
fn the_hash_ignores_comments_and_layout_but_not_clauses() {
    let a = "c one\np cnf 3 2\n1 -2 0\n3 -1 0\n";
    let b = "c two\nc lines\np cnf 3 2\n  1  -2\n0 3\t-1 0";
    let c = "p cnf 3 2\n3 -1 0\n1 -2 0\n";
    let h = |t: &str| hash::of_dimacs(t.as_bytes()).unwrap();
    assert_eq!(h(a), h(b));
    assert_ne!(h(a), h(c));
    let cnf = mapf_sat::cnf::parse_dimacs(a, "a.cnf").unwrap();
    assert_eq!(hash::of_cnf(&cnf), h(a));
}

#[test]
fn a_search_stopped_at_a_limit_still_exports_its_last_unsat_formula() {
    let scratch = Scratch::new();
    let (code, err) = scratch.export(SCEN, "20", &["--max-delta", "0"]);
    assert_eq!(code, 4, "{err}");
    let manifest = Manifest::read(&scratch.out).unwrap();
    assert_eq!(manifest.entries.len(), 1);
    assert_eq!(
        (manifest.entries[0].file.as_str(), manifest.entries[0].status),
        (D0, mapf_sat::plan::Answer::Unsat)
    );
}

#[test]
fn help_lists_the_export_and_certify_flags() {
    let out = run(bin("mapf-drive").arg("--help"), b"");
    // Words, not lines: the help wraps at the terminal's width.
    let help = String::from_utf8_lossy(&out.stdout).split_whitespace().collect::<Vec<_>>().join(" ");
    for flag in [
        "--export <DIR>",
        "--export-all",
        "--export-min-seconds <SECS>",
        "--export-max-seconds <SECS>",
        "--export-xz-level <N>",
        "--certify",
        "--certify-checker <CHECKER>",
        "--certify-timeout <SECS>",
        "5 plan written",
    ] {
        assert!(help.contains(flag), "{flag} missing from --help:\n{help}");
    }
}

#[test]
fn output_to_a_fifo_or_device_writes_into_it_instead_of_replacing_it() {
    // -o /dev/null used to rename a temp file over the device (as root, that replaces
    // /dev/null with a regular file). A FIFO stands in for the device here.
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("out.fifo");
    let made = Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(made.success());
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
    };
    let (code, err) = drive(&["--scen", SCEN, "--agents", "20", "-q", "-o", fifo.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let plan = reader.join().unwrap();
    assert!(plan.contains("\"sum_of_costs\": 474"), "{plan}");
    use std::os::unix::fs::FileTypeExt;
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo(), "the FIFO is still a FIFO");
    assert_eq!(files(dir.path()), ["out.fifo"], "no temp file left beside it");
}

#[test]
fn two_exports_into_one_folder_lose_no_manifest_entry() {
    let dir = tempfile::tempdir().unwrap();
    let fam = dir.path().join("fam");
    std::fs::create_dir(&fam).unwrap();
    let scen = fixture("random-32-32-10-random-1.scen").display().to_string();
    let export = |k: &str| {
        bin("mapf-drive")
            .args(["--scen", &scen, "--agents", k, "-q", "--export"])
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

#[test]
fn an_interrupted_export_says_what_it_kept() {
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
    // mapf-drive's limit result: what the run proved, and its best plan if any.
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
