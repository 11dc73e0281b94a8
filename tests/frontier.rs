//! Past the optimal frontier: limits that still write the best plan (by
//! --timeout, SIGTERM and SIGINT, in JSON, tracker and batch rows), --anytime,
//! unbounded's first plan, bounded solving what optimal solves, and instances a simple
//! search proves unsolvable at once. Every plan goes through mapf-validate.

use crate::util::{bin, fixture, run};
use serde_json::Value;
use std::process::Stdio;
use std::time::{Duration, Instant};

const SCEN: &str = "fixtures/random-32-32-10-random-1.scen";
/// Too many agents for the optimal search to finish in a few seconds here, few enough
/// for the constructive planner's first plan to take milliseconds.
const HARD: &str = "150";

fn drive(args: &[&str]) -> (i32, Value, String) {
    let out = run(bin("mapf-drive").args(args), b"");
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    let plan = serde_json::from_slice(&out.stdout).unwrap_or(Value::Null);
    (out.status.code().unwrap_or(-1), plan, stderr)
}

/// Checks with mapf-validate that `plan` is a valid plan of `agents` agents of SCEN and
/// returns its sum of costs.
fn valid(agents: &str, plan: &[u8]) -> u64 {
    let out = run(bin("mapf-validate").args(["--scen", SCEN, "--agents", agents, "-"]), plan);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "mapf-validate: {stdout}");
    let soc = stdout.split("sum of costs ").nth(1).and_then(|s| s.split(',').next());
    soc.and_then(|s| s.trim().parse().ok()).unwrap_or_else(|| panic!("no sum of costs in {stdout}"))
}

fn num(plan: &Value, key: &str) -> u64 {
    plan[key].as_u64().unwrap_or_else(|| panic!("plan has no {key}: {plan}"))
}

/// Checks a limit result: the best plan, valid, its cost at or above its bound.
fn limit_with_plan(plan: &Value, agents: &str) {
    assert_eq!(plan["status"], "limit", "{plan}");
    let text = serde_json::to_vec(plan).expect("json");
    let soc = valid(agents, &text);
    assert_eq!(num(plan, "sum_of_costs"), soc, "{plan}");
    assert!(num(plan, "lower_bound") <= soc, "{plan}");
}

#[test]
fn a_timeout_writes_the_best_plan_with_its_bound() {
    for engine in ["default", "classic"] {
        let args = ["--scen", SCEN, "--agents", HARD, "--timeout", "1", "--engine", engine];
        let (code, plan, stderr) = drive(&args);
        assert_eq!(code, 4, "{engine}: {stderr}");
        limit_with_plan(&plan, HARD);
        assert!(stderr.contains("best plan: sum of costs"), "{stderr}");
    }
}

#[test]
fn the_tracker_row_of_a_limit_carries_solution_and_lower_cost() {
    let (code, _, stderr) =
        drive(&["--scen", SCEN, "--agents", HARD, "--timeout", "1", "--format", "tracker"]);
    assert_eq!(code, 4, "{stderr}");
    let out = run(
        bin("mapf-drive").args([
            "--scen",
            SCEN,
            "--agents",
            HARD,
            "--timeout",
            "1",
            "-q",
            "--format",
            "tracker",
        ]),
        b"",
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let row: Vec<&str> = lines.next().expect("row").split(',').collect();
    let field = |name: &str| {
        let i = header.iter().position(|h| *h == name).unwrap_or_else(|| panic!("no {name} in {header:?}"));
        row[i].parse::<u64>().unwrap_or_else(|_| panic!("{name} is {:?}", row[i]))
    };
    assert!(field("solution_cost") >= field("lower_cost"), "{text}");
    let out = run(bin("mapf-validate").args(["--scen", SCEN, "--agents", HARD, "-"]), text.as_bytes());
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stdout));
}

/// Starts a search that cannot finish soon, sends `signal` after the first plan, and
/// checks that the limit result with that plan is written and the exit code is the signal's.
fn signal_writes_the_best_plan(signal: i32, code: i32) {
    let tmp = tempfile::tempdir().expect("tempdir");
    let plan = tmp.path().join("plan.json");
    let child = bin("mapf-drive")
        .args(["--scen", SCEN, "--agents", HARD, "--timeout", "0", "-o"])
        .arg(&plan)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn");
    std::thread::sleep(Duration::from_millis(1500));
    let pid = i32::try_from(child.id()).expect("pid");
    // SAFETY: sending a signal to our own child.
    unsafe { libc::kill(pid, signal) };
    let t1 = Instant::now();
    let out = child.wait_with_output().expect("wait");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(code), "{stderr}");
    assert!(t1.elapsed() < Duration::from_secs(3), "took {:?} to stop", t1.elapsed());
    let text = std::fs::read(&plan).expect("the limit result was written");
    let result: Value = serde_json::from_slice(&text).expect("json");
    assert!(result["limit"].as_str().is_some_and(|r| r.contains("interrupted")), "{result}");
    limit_with_plan(&result, HARD);
    let left = std::fs::read_dir(tmp.path()).expect("dir").count();
    assert_eq!(left, 1, "temp files beside the plan");
}

#[test]
fn sigterm_writes_the_best_plan_and_exits_143() {
    signal_writes_the_best_plan(libc::SIGTERM, 143);
}

#[test]
fn sigint_writes_the_best_plan_and_exits_130() {
    signal_writes_the_best_plan(libc::SIGINT, 130);
}

#[test]
fn a_memory_limit_writes_the_best_plan_and_exits_4() {
    // The classic loop's formulas grow past 80 MiB within a second or two, after the
    // first plan (milliseconds) and long before --timeout.
    let t0 = Instant::now();
    let args = [
        "--scen",
        SCEN,
        "--agents",
        HARD,
        "--anytime",
        "--engine",
        "classic",
        "--timeout",
        "60",
        "--memory",
        "80",
    ];
    let (code, plan, stderr) = drive(&args);
    assert_eq!(code, 4, "{stderr}");
    assert!(t0.elapsed() < Duration::from_secs(50), "stopped by the timeout: {stderr}");
    assert_eq!(plan["limit"], "memory limit reached (--memory 80 MiB)", "{plan}");
    limit_with_plan(&plan, HARD);
    assert!(stderr.contains("best plan: sum of costs"), "{stderr}");
}

#[test]
fn unbounded_returns_a_first_plan_with_a_bound() {
    let (code, plan, stderr) =
        drive(&["--scen", SCEN, "--agents", "300", "--unbounded", "--timeout", "60", "-q"]);
    assert_eq!(code, 0, "{stderr}");
    assert_eq!(plan["status"], "solved", "{plan}");
    let soc = valid("300", &serde_json::to_vec(&plan).expect("json"));
    assert!(num(&plan, "lower_bound") <= soc);
}

#[test]
fn anytime_improves_until_the_timeout_and_writes_the_best_plan() {
    let (code, plan, stderr) = drive(&["--scen", SCEN, "--agents", HARD, "--anytime", "--timeout", "2"]);
    assert!(code == 0 || code == 4, "{stderr}");
    if code == 4 {
        limit_with_plan(&plan, HARD);
    }
    // The progress lines show the incumbent and the bound as they improve, and the plan
    // written is no worse than the first incumbent.
    let first = stderr
        .lines()
        .find(|l| l.starts_with("incumbent ") && !l.starts_with("incumbent -"))
        .expect("an incumbent line");
    assert!(first.contains("lower bound") && first.contains("gap"), "{first}");
    let first_cost: u64 = first.split_whitespace().nth(1).and_then(|c| c.parse().ok()).expect(first);
    assert!(num(&plan, "sum_of_costs") <= first_cost, "{plan}");
    // The neighbourhood search says what it did: "polish  N neighbourhoods in ... K kept".
    let polish = stderr.lines().find(|l| l.starts_with("polish ")).expect("a polish line");
    let words: Vec<&str> = polish.split_whitespace().collect();
    let (tried, kept): (u64, u64) =
        (words[1].parse().expect(polish), words[words.len() - 2].parse().expect(polish));
    assert!(words[2] == "neighbourhoods" && tried >= kept, "{polish}");
    // The plan file's `bounds` list the same moments, the cost against time: the first
    // plan's cost among them, costs falling and bounds rising as time goes, and the
    // file's own pair last.
    let bounds = plan["bounds"].as_array().expect("a bounds list");
    let pair = |b: &serde_json::Value| {
        (b["seconds"].as_f64().expect("seconds"), b["cost"].as_u64(), num(b, "lower_bound"))
    };
    let pairs: Vec<(f64, Option<u64>, u64)> = bounds.iter().map(pair).collect();
    assert!(pairs.iter().any(|p| p.1 == Some(first_cost)), "{pairs:?}");
    for w in pairs.windows(2) {
        assert!(w[0].0 <= w[1].0 && w[0].2 <= w[1].2, "{pairs:?}");
        assert!(w[0].1.is_none() || w[1].1 <= w[0].1, "{pairs:?}");
    }
    let last = pairs.last().expect("a last pair");
    assert_eq!((last.1, last.2), (Some(num(&plan, "sum_of_costs")), num(&plan, "lower_bound")), "{pairs:?}");
    assert!(last.0 <= 3.0, "{pairs:?}");
}

#[test]
fn anytime_stops_at_a_proven_optimum() {
    let (code, plan, stderr) =
        drive(&["--scen", SCEN, "--agents", "20", "--anytime", "--timeout", "60", "-q"]);
    assert_eq!(code, 0, "{stderr}");
    assert_eq!(num(&plan, "sum_of_costs"), 474, "{plan}");
    assert_eq!(num(&plan, "lower_bound"), 474, "{plan}");
}

#[test]
fn bounded_solves_what_optimal_solves_within_its_factor() {
    // The engine's hard fixtures: rows optimal proves within seconds.
    for (scen, k) in [("empty-8-8-random-1", "24"), (SCEN, "60"), (SCEN, "100")] {
        let scen = if scen.ends_with(".scen") { scen.to_owned() } else { format!("fixtures/{scen}.scen") };
        let (code, optimal, stderr) = drive(&["--scen", &scen, "--agents", k, "-q", "--timeout", "120"]);
        assert_eq!(code, 0, "optimal {scen} {k}: {stderr}");
        let (code, bounded, stderr) =
            drive(&["--scen", &scen, "--agents", k, "-q", "--timeout", "120", "--eps", "0.05"]);
        assert_eq!(code, 0, "bounded {scen} {k}: {stderr}");
        let (opt, soc, lb) =
            (num(&optimal, "sum_of_costs"), num(&bounded, "sum_of_costs"), num(&bounded, "lower_bound"));
        assert!(lb <= opt && opt <= soc, "{scen} {k}: {lb} <= {opt} <= {soc}");
        assert!(soc * 100 <= lb * 105, "{scen} {k}: {soc} over 1.05 x {lb}");
    }
}

#[test]
fn provably_unsolvable_instances_exit_1_at_once() {
    // Two agents swapping on a corridor of two cells; goals in different components.
    let t0 = Instant::now();
    let (code, _, stderr) = drive(&["--graph", "fixtures/tiny/swap.json", "--timeout", "60"]);
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("no plan exists"), "{stderr}");
    let split = fixture("tiny/split.json");
    let (code, _, stderr) = drive(&["--graph", split.to_str().expect("utf-8"), "--timeout", "60"]);
    assert_eq!(code, 1, "{stderr}");
    assert!(t0.elapsed() < Duration::from_secs(10), "took {:?}", t0.elapsed());
}

#[test]
fn a_batch_limit_row_records_the_plans_cost_and_bound() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let results = tmp.path().join("results.csv");
    let out = run(
        bin("mapf-batch")
            .args(["--scen", SCEN, "--agents", &format!("{HARD}:{HARD}:1"), "--timeout", "1", "-o"])
            .arg(&results),
        b"",
    );
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(&results).expect("results");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let row: Vec<&str> = lines.next().expect("row").split(',').collect();
    let field = |name: &str| {
        row[header.iter().position(|h| *h == name).unwrap_or_else(|| panic!("{name}: {header:?}"))]
    };
    assert_eq!(field("status"), "limit", "{text}");
    let (soc, lb): (u64, u64) =
        (field("sum_of_costs").parse().expect(&text), field("lower_bound").parse().expect(&text));
    assert!(lb <= soc, "{text}");
}

/// `--anytime` with bounded or unbounded keeps improving until `--timeout`, and a plan
/// that keeps that algorithm's promise at the limit is solved (exit 0), with its bound.
#[test]
fn anytime_keeps_the_promise_of_bounded_and_unbounded() {
    for (flags, eps) in [(&["--eps", "0.1"][..], Some(0.1)), (&["--unbounded"][..], None)] {
        let args =
            [&["--scen", SCEN, "--agents", HARD, "--timeout", "3", "--anytime", "-q"][..], flags].concat();
        let (code, plan, stderr) = drive(&args);
        assert_eq!(code, 0, "{flags:?}: {stderr}");
        assert_eq!(plan["status"], "solved", "{flags:?}: {plan}");
        let (cost, lower) = (num(&plan, "sum_of_costs"), num(&plan, "lower_bound"));
        assert!(lower <= cost, "{flags:?}: {cost} below {lower}");
        if let Some(eps) = eps {
            assert!(cost as f64 <= (1.0 + eps) * lower as f64, "{flags:?}: {cost} above (1 + {eps}) {lower}");
        }
        assert_eq!(valid(HARD, &serde_json::to_vec(&plan).unwrap()), cost);
    }
}

/// A cap on the SAT side (`--max-delta`, `--solver-timeout`) ends its search, not the
/// improvement: `--anytime` goes on until `--timeout`.
#[test]
fn anytime_improves_until_the_timeout_whatever_caps_the_sat_side() {
    for cap in [&["--max-delta", "0"][..], &["--solver-timeout", "0.2"][..]] {
        let t0 = Instant::now();
        let args =
            [&["--scen", SCEN, "--agents", HARD, "--timeout", "3", "--anytime", "-q"][..], cap].concat();
        let (code, plan, stderr) = drive(&args);
        let took = t0.elapsed();
        assert_eq!(code, 4, "{cap:?}: {stderr}");
        limit_with_plan(&plan, HARD);
        assert!(took >= Duration::from_millis(2800), "{cap:?}: stopped after {took:?}");
    }
}
