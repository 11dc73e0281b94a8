//! Resuming: after SIGKILL and a torn last line, the same command gives every row once;
//! the results file's lock refuses a second run, and SIGINT or SIGTERM keeps the rows
//! written.

use super::{answers, batch, write_list, SCEN};
use crate::util::{bin, fixture, stderr};
use std::process::Stdio;
use std::time::{Duration, Instant};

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
