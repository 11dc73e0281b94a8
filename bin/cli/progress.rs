//! Progress on stderr: one line per iteration, and a live line while the solver runs
//! when stderr is a terminal.

use mapf_sat::plan::{Answer, Iteration};
use mapf_sat::search::Polish;
use std::io::{IsTerminal, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// Returns the progress line of a finished iteration.
#[must_use]
pub fn line(it: &Iteration) -> String {
    let dp = it.delta_prime.map_or("-".to_owned(), |k| k.to_string());
    let answer = match it.answer {
        Answer::Sat => "SAT",
        Answer::Unsat => "UNSAT",
    };
    let line = format!(
        "delta {:>3}  mu {:>4}  delta' {:>4}  vars {:>9}  clauses {:>10}  encode {:>7.3}s  solve {:>8.3}s  {answer}",
        it.delta, it.mu, dp, it.variables, it.clauses, it.encode_seconds, it.solve_seconds
    );
    match (it.agents, it.calls) {
        (Some(agents), Some(calls)) => format!("{line}  agents {agents:>3}  calls {calls:>3}"),
        _ => line,
    }
}

/// Returns the line of an improved incumbent or bound: its cost, the bound, the gap
/// (cost / bound - 1) and when.
#[must_use]
pub fn bounds_line(cost: Option<u64>, lower: u64, seconds: f64) -> String {
    match cost {
        Some(cost) => {
            format!("incumbent {cost}  lower bound {lower}  gap {}  at {seconds:.3}s", gap(cost, lower))
        }
        None => format!("incumbent -  lower bound {lower}  at {seconds:.3}s"),
    }
}

/// Returns the neighbourhood search's line: how many neighbourhoods it tried, how fast,
/// and how many of their repairs it kept.
#[must_use]
pub fn polish_line(polish: &Polish) -> String {
    let Polish { neighbourhoods, kept, seconds } = *polish;
    let rate = if seconds > 0.0 { neighbourhoods as f64 / seconds } else { 0.0 };
    format!("polish  {neighbourhoods} neighbourhoods in {seconds:.3}s ({rate:.0}/s), {kept} kept")
}

/// Returns cost / lower - 1 as a percentage ("-" for a zero bound).
#[must_use]
pub fn gap(cost: u64, lower: u64) -> String {
    if lower == 0 {
        return "-".into();
    }
    format!("{:.2}%", (cost as f64 / lower as f64 - 1.0) * 100.0)
}

/// A live "solving..." line that ticks until dropped; a no-op unless stderr is a terminal.
pub struct Ticker {
    stop: Arc<AtomicBool>,
    handle: Option<JoinHandle<()>>,
}

impl Ticker {
    /// Starts ticking with `label` if stderr is a terminal.
    #[must_use]
    pub fn start(label: String) -> Ticker {
        let stop = Arc::new(AtomicBool::new(false));
        let handle = std::io::stderr().is_terminal().then(|| {
            let stop = Arc::clone(&stop);
            std::thread::spawn(move || {
                let t0 = Instant::now();
                while !stop.load(Ordering::Relaxed) {
                    crate::diag_inline!("\r{label}  solving {:.1}s ", t0.elapsed().as_secs_f64());
                    let _ = std::io::stderr().flush();
                    std::thread::sleep(Duration::from_millis(200));
                }
                crate::diag_inline!("\r\x1b[2K");
            })
        });
        Ticker { stop, handle }
    }
}

impl Drop for Ticker {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}
