//! The binaries' signal handlers: SIGINT, SIGTERM and SIGHUP raise the library's stop
//! flag ([`mapf_sat::interrupt`]) instead of ending the process, so the running work
//! unwinds, removes its temp files and writes what it has (docs/engine.md).
//!
//! One wait cannot unwind: an output written in place (stdout, a device, a FIFO) whose
//! reader stalls or never comes blocks in `write` or `open`, where no flag is read. So a
//! thread watches: once a signal has come and the process is blocked on such an output
//! for [`GRACE`] (or a second signal comes meanwhile), it says what went out and ends
//! the process with the signal's exit code. Blocked there, the process holds no temp
//! file: the search is over, and files are written through temp files that are not in
//! place.

use mapf_sat::{exit, interrupt, output};
use std::sync::atomic::{AtomicI32, AtomicU32, Ordering};
use std::time::{Duration, Instant};

/// How long a signalled process may stay blocked on an output written in place.
pub const GRACE: Duration = Duration::from_secs(3);

/// How often the watcher looks.
const TICK: Duration = Duration::from_millis(20);

/// Signals received, and the last one.
static COUNT: AtomicU32 = AtomicU32::new(0);
static LAST: AtomicI32 = AtomicI32::new(0);

/// Notes the signal and raises the library's flag: atomic stores, async-signal-safe.
extern "C" fn note(signal: libc::c_int) {
    LAST.store(signal, Ordering::SeqCst);
    COUNT.fetch_add(1, Ordering::SeqCst);
    interrupt::raise(signal);
}

/// Makes SIGINT, SIGTERM and SIGHUP set the stop flag instead of ending the process, and
/// starts the watcher that ends `program` when a signal finds it blocked on an output.
pub fn install(program: &'static str) {
    let handler: extern "C" fn(libc::c_int) = note;
    for signal in [libc::SIGINT, libc::SIGTERM, libc::SIGHUP] {
        // SAFETY: the handler only stores to atomics, which is async-signal-safe;
        // the sigaction struct is fully initialised before the call.
        unsafe {
            let mut action: libc::sigaction = std::mem::zeroed();
            action.sa_sigaction = handler as libc::sighandler_t;
            action.sa_flags = libc::SA_RESTART;
            libc::sigemptyset(&mut action.sa_mask);
            libc::sigaction(signal, &action, std::ptr::null_mut());
        }
    }
    let _ = std::thread::Builder::new().name("signals".into()).spawn(move || watch(program));
}

/// Ends the process once a signal has found it blocked on an output for [`GRACE`], or a
/// second signal came while it was.
fn watch(program: &str) {
    let mut first: Option<Instant> = None;
    loop {
        std::thread::sleep(TICK);
        let count = COUNT.load(Ordering::SeqCst);
        if count == 0 {
            continue;
        }
        let since = *first.get_or_insert_with(Instant::now);
        let Some((name, blocked)) = output::in_place() else { continue };
        if count >= 2 || blocked.min(since.elapsed()) >= GRACE {
            let signal = LAST.load(Ordering::SeqCst);
            let what = match output::cut_off() {
                Some((_, bytes)) => format!("{bytes} bytes of the result went out, cut off there"),
                None => "no result written".to_owned(),
            };
            crate::diag!(
                "{program}: interrupted by {} while blocked on {name}: {what}",
                interrupt::name(signal)
            );
            // SAFETY: _exit ends the process at once, without running other threads'
            // destructors (the main thread is blocked in a system call on the output).
            unsafe { libc::_exit(i32::from(exit::signal(signal))) }
        }
    }
}
