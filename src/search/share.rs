//! A planner thread's share of a core it shares with the SAT side.
//!
//! When the run has fewer cores than busy threads (one core, `--jobs 1`, a CPU quota,
//! a `taskset`), the operating system would split the core evenly, and the proof would
//! get half of it for a plan it may not need. Instead the planner thread keeps its
//! processor time at most a share of the run's wall time: whenever it is above, it
//! sleeps until it is back under, so the SAT side has the core meanwhile. The share is
//! asked anew at every check ([`Share::pace`]): the race sets it by what the run needs
//! from the planner now (a first plan, a better plan, nothing while the SAT side is
//! done); see `race`'s docs for the table.

use std::cell::Cell;
use std::time::{Duration, Instant};

/// How many polls of [`Share::pace`] go by between two reads of the thread's clock (a
/// system call; the planner polls at every expansion).
const POLLS: u32 = 32;

/// The longest sleep between two checks of the thread's stop conditions.
const NAP: Duration = Duration::from_millis(10);

/// A thread's budget of processor time against the run's clock.
pub(super) struct Share<'a> {
    started: Instant,
    /// The share of the wall time since `started` the thread may use now, in (0, 1].
    rule: &'a dyn Fn() -> f64,
    polls: Cell<u32>,
}

impl<'a> Share<'a> {
    /// Returns the budget of a thread of a run that started at `started`.
    pub fn new(started: Instant, rule: &'a dyn Fn() -> f64) -> Share<'a> {
        Share { started, rule, polls: Cell::new(0) }
    }

    /// Sleeps while this thread has used more than its share of the wall time, or
    /// until `stop` says so; every [`POLLS`]-th call looks at the clocks, the others
    /// return at once.
    pub fn pace(&self, stop: &dyn Fn() -> bool) {
        let polls = self.polls.get().wrapping_add(1);
        self.polls.set(polls);
        if polls % POLLS != 0 {
            return;
        }
        loop {
            let share = (self.rule)();
            let Some(used) = thread_time() else { return };
            let allowed = self.started.elapsed().as_secs_f64() * share;
            let over = used.as_secs_f64() - allowed;
            if share >= 1.0 || over <= 0.0 || stop() {
                return;
            }
            // Back under at wall time used / share: sleep until then, a nap at a time.
            std::thread::sleep(NAP.min(Duration::from_secs_f64(over / share)));
        }
    }
}

/// Returns the processor time the calling thread has used, if the system tells.
fn thread_time() -> Option<Duration> {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime only writes the timespec it is given.
    let ok = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) } == 0;
    let secs = u64::try_from(ts.tv_sec).ok()?;
    let nanos = u32::try_from(ts.tv_nsec).ok()?;
    ok.then(|| Duration::new(secs, nanos))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A thread that spins under a quarter's share uses about a quarter of the wall time.
    #[test]
    fn a_busy_thread_keeps_to_its_share() {
        let started = Instant::now();
        let rule = || 0.25;
        let share = Share::new(started, &rule);
        let cpu0 = thread_time().unwrap_or_default();
        let mut x = 0u64;
        while started.elapsed() < Duration::from_millis(400) {
            x = x.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
            share.pace(&|| false);
        }
        std::hint::black_box(x);
        let used = (thread_time().unwrap_or_default() - cpu0).as_secs_f64();
        let wall = started.elapsed().as_secs_f64();
        assert!(used / wall < 0.4, "used {used:.3} s of {wall:.3} s");
        assert!(used / wall > 0.1, "used {used:.3} s of {wall:.3} s");
    }

    /// A full share never sleeps, and a stop ends a sleep at once.
    #[test]
    fn a_full_share_or_a_stop_never_waits() {
        let started = Instant::now() - Duration::from_secs(1);
        let full = || 1.0;
        let share = Share::new(started, &full);
        let t0 = Instant::now();
        for _ in 0..10_000 {
            share.pace(&|| false);
        }
        let tiny = || 1e-9;
        let starved = Share::new(started, &tiny);
        for _ in 0..10_000 {
            starved.pace(&|| true);
        }
        assert!(t0.elapsed() < Duration::from_millis(200), "{:?}", t0.elapsed());
    }
}
