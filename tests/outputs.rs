//! outputs: what the binaries do with their output files: an input is never the output,
//! new files honour the umask and replaced ones keep their mode, a symlink stays a link,
//! an output that cannot be created fails before the work, mapf-render writes both its
//! files or neither, a stderr that cannot be written does not lose the result, and a
//! signal leaves no temp file.

use crate::util::{bin, leftovers, output, stderr, MAP, SCEN};
use std::os::fd::FromRawFd;
use std::os::unix::fs::PermissionsExt;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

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

/// Writes a valid 3-agent plan of the fixture instance to `dir/plan.json`.
fn plan(dir: &Path) -> PathBuf {
    let path = dir.join("plan.json");
    let o = output(bin("mapf-drive").args(["--map", MAP, "--scen", SCEN, "-k", "3", "-q", "-o"]).arg(&path));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    path
}

#[test]
fn an_input_is_never_the_output() {
    let dir = tempfile::tempdir().unwrap();
    let map = dir.path().join("m.map");
    let scen = dir.path().join("s.scen");
    std::fs::copy(crate::util::root().join(MAP), &map).unwrap();
    std::fs::write(
        &scen,
        std::fs::read_to_string(crate::util::root().join(SCEN)).unwrap().replace("empty-8-8.map", "m.map"),
    )
    .unwrap();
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
fn new_files_honour_the_umask_replaced_ones_keep_their_mode_links_stay() {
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
fn an_output_that_cannot_be_created_fails_before_the_search() {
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
fn render_writes_both_files_or_neither() {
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
fn a_closed_or_full_stderr_still_writes_the_result() {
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
fn encode_stopped_by_a_signal_leaves_no_temp_file() {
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

/// Sends `signal` to the child.
fn kill(child: &std::process::Child, signal: i32) {
    // SAFETY: a signal to our own child.
    unsafe { libc::kill(i32::try_from(child.id()).unwrap(), signal) };
}

/// Waits for `child` for at most `limit`; `None` (the child killed) if it did not end.
fn wait_at_most(child: &mut std::process::Child, limit: Duration) -> Option<std::process::ExitStatus> {
    use wait_timeout::ChildExt;
    let status = child.wait_timeout(limit).unwrap();
    if status.is_none() {
        let _ = child.kill();
        let _ = child.wait();
    }
    status
}

/// A FIFO nobody reads is opened before the search, as a shell redirection would, and a
/// signal ends the wait in its open: exit 143 within the grace, saying so.
#[test]
fn a_signal_ends_a_wait_for_a_fifos_reader() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("plan.fifo");
    let path = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
    // SAFETY: mkfifo reads the path it is given.
    assert_eq!(unsafe { libc::mkfifo(path.as_ptr(), 0o600) }, 0);
    let mut child = bin("mapf-drive")
        .args(["--scen", "fixtures/random-32-32-10-random-1.scen", "--agents", "20", "-o"])
        .arg(&fifo)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(500));
    let sent = Instant::now();
    kill(&child, libc::SIGTERM);
    let status =
        wait_at_most(&mut child, Duration::from_secs(20)).expect("mapf-drive still waits for the FIFO");
    assert!(sent.elapsed() < Duration::from_secs(10), "took {:?}", sent.elapsed());
    assert_eq!(status.code(), Some(143));
    let mut err = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
    assert!(err.contains("interrupted by SIGTERM while blocked on"), "{err}");
    assert!(err.contains("no result written"), "{err}");
}

/// Stdout into a pipe whose reader has stalled: after SIGTERM the process ends within the
/// grace (at once on a second signal), and stderr says how much of the result went out.
#[test]
fn a_signal_ends_a_write_to_a_stalled_reader_and_says_what_went_out() {
    for signals in [1, 2] {
        let mut fds = [0i32; 2];
        // SAFETY: pipe writes two descriptors into the array; F_SETPIPE_SZ shrinks the
        // buffer to a page, so any plan fills it.
        unsafe {
            assert_eq!(libc::pipe(fds.as_mut_ptr()), 0);
            libc::fcntl(fds[1], libc::F_SETPIPE_SZ, 4096);
        }
        // SAFETY: the write end is ours and handed to the child once.
        let stdout = unsafe { Stdio::from_raw_fd(fds[1]) };
        let mut child = bin("mapf-drive")
            .args([
                "--scen",
                "fixtures/random-32-32-10-random-1.scen",
                "--agents",
                "100",
                "--timeout",
                "1",
                "-q",
            ])
            .stdin(Stdio::null())
            .stdout(stdout)
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // The limit result is being written by now, and the pipe is full.
        std::thread::sleep(Duration::from_millis(2500));
        let sent = Instant::now();
        for _ in 0..signals {
            kill(&child, libc::SIGTERM);
            std::thread::sleep(Duration::from_millis(100));
        }
        let status =
            wait_at_most(&mut child, Duration::from_secs(20)).expect("mapf-drive still blocks in write");
        let limit = if signals == 2 { Duration::from_secs(2) } else { Duration::from_secs(10) };
        assert!(sent.elapsed() < limit, "{signals} signal(s): took {:?}", sent.elapsed());
        assert_eq!(status.code(), Some(143));
        let mut err = String::new();
        std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
        assert!(err.contains("interrupted by SIGTERM"), "{err}");
        assert!(err.contains("bytes") && err.contains("cut off"), "{err}");
        assert!(!err.contains("no result written"), "{err}");
        // SAFETY: the read end is ours, closed once.
        unsafe { libc::close(fds[0]) };
    }
}

/// An output in a missing folder is named as given, not by its hidden temp file.
#[test]
fn an_output_in_a_missing_folder_is_named_as_given() {
    let o = output(bin("mapf-drive").args([
        "--map",
        MAP,
        "--scen",
        SCEN,
        "-k",
        "3",
        "-o",
        "/nonexistent/x.json",
    ]));
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(
        err.contains("mapf-drive: error: /nonexistent/x.json: No such file or directory (os error 2)"),
        "{err}"
    );
    assert!(!err.contains(".mapf-sat-"), "{err}");
}
