//! Running one parser test: regressions first, then the generated inputs, each under
//! `catch_unwind`, timed, its memory counted, with a watchdog for hangs.

use super::mutate::{mutate, splitmix, Rng};
use super::{memory, regressions, Target};
use super::{DEFAULT_INPUTS, HANG, MAX_FAILURES, MEMORY, PARSERS, SLOW};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;
use std::sync::{mpsc, Arc, Mutex};
use std::time::{Duration, Instant};

/// The input a worker is on, for the watchdog and the allocator's last words.
#[derive(Default)]
pub(super) struct Current {
    pub(super) target: &'static str,
    pub(super) ext: &'static str,
    pub(super) label: String,
    pub(super) input: String,
    pub(super) started: Option<Instant>,
}

/// A broken property, and the input that broke it.
struct Failure {
    label: String,
    what: String,
    input: String,
}

pub(super) fn run(target: Target) {
    let total = env_number("MAPF_SAT_FUZZ_INPUTS").map_or(DEFAULT_INPUTS, |n| n as usize);
    let budget = total.div_ceil(PARSERS);
    let base = match std::env::var("MAPF_SAT_FUZZ_SEED").as_deref() {
        Ok("random") => std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(1, |d| d.as_nanos() as u64),
        _ => env_number("MAPF_SAT_FUZZ_SEED").unwrap_or(0x6d61_7066_2d73_6174),
    };
    let only = env_number("MAPF_SAT_FUZZ_CASE");
    let (name, ext) = (target.name, target.ext);
    let current = Arc::new(Mutex::new(Current { target: name, ext, ..Current::default() }));
    let (tx, rx) = mpsc::channel();
    let shared = Arc::clone(&current);
    let clock = Instant::now();
    std::thread::Builder::new()
        .name(format!("fuzz-{name}"))
        .spawn(move || {
            memory::watch(Arc::clone(&shared));
            let _ = tx.send(work(&target, &shared, base, budget, only));
        })
        .expect("spawn fuzz worker");
    let (inputs, stats, failures) = loop {
        match rx.recv_timeout(Duration::from_millis(100)) {
            Ok(done) => break done,
            Err(mpsc::RecvTimeoutError::Timeout) => {
                let cur = current.lock().unwrap_or_else(|p| p.into_inner());
                if cur.started.is_some_and(|s| s.elapsed() > HANG) {
                    let f = Failure {
                        label: cur.label.clone(),
                        what: format!("hang: still running after {HANG:?}"),
                        input: cur.input.clone(),
                    };
                    drop(cur);
                    panic!("{}", report(name, ext, base, &[f]));
                }
            }
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                let cur = current.lock().unwrap_or_else(|p| p.into_inner());
                panic!("fuzz {name}: the worker died outside catch_unwind, after {}", cur.label);
            }
        }
    };
    eprintln!(
        "fuzz {name}: {inputs} inputs in {:.2?}, {} accepted, {} kinds of answer (base seed {base:#x})",
        clock.elapsed(),
        stats.accepted,
        stats.kinds.len()
    );
    assert!(failures.is_empty(), "{}", report(name, ext, base, &failures));
}

/// Runs the regression inputs, then `budget` generated ones (or only case `only`);
/// returns how many ran, what they said and what failed.
fn work(
    target: &Target,
    current: &Mutex<Current>,
    base: u64,
    budget: usize,
    only: Option<u64>,
) -> (usize, Stats, Vec<Failure>) {
    let mut failures = Vec::new();
    let mut stats = Stats::default();
    let mut ran = 0;
    let regressions = regressions(&format!("{}-", target.name));
    let mut corpus = target.seeds.clone();
    corpus.extend(regressions.iter().map(|(_, text)| text.clone()));
    let salt = target
        .name
        .bytes()
        .fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3));
    let cases =
        (0..budget as u64).map(|i| splitmix(&mut (base ^ salt ^ i.wrapping_mul(0x9e37_79b9_7f4a_7c15))));
    let generated = only.map_or_else(|| cases.collect::<Vec<_>>(), |c| vec![c]).into_iter().map(|case| {
        let input = mutate(&mut Rng::new(case), &corpus);
        (format!("case {case:#018x}"), input)
    });
    let inputs = regressions.iter().map(|(file, text)| (format!("fixtures/fuzz/{file}"), text.clone()));
    for (label, input) in inputs.chain(generated) {
        if failures.len() >= MAX_FAILURES {
            break;
        }
        {
            let mut cur = current.lock().unwrap_or_else(|p| p.into_inner());
            cur.label.clone_from(&label);
            cur.input.clone_from(&input);
            cur.started = Some(Instant::now());
        }
        let clock = Instant::now();
        let before = memory::start(input.len());
        let outcome = catch_unwind(AssertUnwindSafe(|| (target.check)(&input)));
        let used = memory::stop(before);
        let took = clock.elapsed();
        current.lock().unwrap_or_else(|p| p.into_inner()).started = None;
        ran += 1;
        if let Ok(Ok(said)) = &outcome {
            stats.note(said);
        }
        let what = match outcome {
            Err(payload) => Some(format!("panic: {}", panic_message(&*payload))),
            Ok(Err(broken)) => Some(broken),
            Ok(Ok(_)) if took > SLOW => Some(format!("slow: took {took:.2?}")),
            Ok(Ok(_)) if used > MEMORY + 64 * input.len() => {
                Some(format!("memory: allocated {} MiB at once", used >> 20))
            }
            Ok(Ok(_)) => None,
        };
        if let Some(what) = what {
            failures.push(Failure { label, what, input });
        }
    }
    (ran, stats, failures)
}

/// How many inputs each parser accepted, and how many kinds of answer it gave (numbers
/// and quoted text aside): a rough measure of how deep the mutations reach.
#[derive(Default)]
struct Stats {
    accepted: usize,
    kinds: std::collections::HashSet<String>,
}

impl Stats {
    fn note(&mut self, said: &str) {
        if said.starts_with("ok") {
            self.accepted += 1;
        }
        let mut kind = String::new();
        let mut quoted = false;
        for c in said.chars().take(200) {
            match c {
                '"' => quoted = !quoted,
                _ if quoted => {}
                '0'..='9' => {
                    if !kind.ends_with('#') {
                        kind.push('#');
                    }
                }
                c => kind.push(c),
            }
        }
        self.kinds.insert(kind);
    }
}

/// Saves each failing input under target/fuzz-failures/ and describes them.
fn report(name: &str, ext: &str, base: u64, failures: &[Failure]) -> String {
    let mut out = format!("fuzz {name}: {} failing input(s) (base seed {base:#x})\n", failures.len());
    for f in failures {
        let saved = save(name, ext, &f.label, &f.input);
        let shown: String = f.input.chars().take(300).collect();
        out.push_str(&format!(
            "- {}: {}\n  saved to {}\n  input: {shown:?}\n",
            f.label,
            f.what,
            saved.display()
        ));
        if let Some(case) = f.label.strip_prefix("case ") {
            out.push_str(&format!(
                "  again: MAPF_SAT_FUZZ_CASE={case} cargo test --test tests fuzz::{name}\n"
            ));
        }
    }
    out
}

/// Writes a failing input to target/fuzz-failures/ and returns where.
pub(super) fn save(name: &str, ext: &str, label: &str, input: &str) -> PathBuf {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map_or_else(|| crate::util::root().join("target"), PathBuf::from);
    let dir = target.join("fuzz-failures");
    let stem: String =
        label.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' { c } else { '_' }).collect();
    let path = dir.join(format!("{name}-{stem}.{ext}"));
    if let Err(e) = std::fs::create_dir_all(&dir).and_then(|()| std::fs::write(&path, input)) {
        eprintln!("fuzz {name}: cannot save {}: {e}", path.display());
    }
    path
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| (*s).to_owned())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "(no message)".into())
}

fn env_number(var: &str) -> Option<u64> {
    let v = std::env::var(var).ok()?;
    let v = v.trim().replace('_', "");
    let parsed = match v.strip_prefix("0x") {
        Some(hex) => u64::from_str_radix(hex, 16),
        None => v.parse(),
    };
    Some(parsed.unwrap_or_else(|_| panic!("{var}={v:?} is not a number")))
}
