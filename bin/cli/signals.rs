//! The binaries' signal handlers: SIGINT, SIGTERM and SIGHUP raise the library's stop
//! flag ([`mapf_sat::interrupt`]) instead of ending the process, so the running work
//! unwinds, removes its temp files and writes what it has (docs/engine.md).

/// Stores the signal in the library's flag: an atomic store, which is async-signal-safe.
extern "C" fn note(signal: libc::c_int) {
    mapf_sat::interrupt::raise(signal);
}

/// Makes SIGINT, SIGTERM and SIGHUP set the stop flag instead of ending the process.
pub fn install() {
    let handler: extern "C" fn(libc::c_int) = note;
    for signal in [libc::SIGINT, libc::SIGTERM, libc::SIGHUP] {
        // SAFETY: the handler only stores to an atomic, which is async-signal-safe;
        // the sigaction struct is fully initialised before the call.
        unsafe {
            let mut action: libc::sigaction = std::mem::zeroed();
            action.sa_sigaction = handler as libc::sighandler_t;
            action.sa_flags = libc::SA_RESTART;
            libc::sigemptyset(&mut action.sa_mask);
            libc::sigaction(signal, &action, std::ptr::null_mut());
        }
    }
}
