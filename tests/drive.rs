//! drive: mapf-drive end to end (known optima with the embedded solver and every
//! preset, the suboptimal algorithms' guarantees, exit codes), and the Unix pipeline
//! mapf-encode | solver | mapf-decode | mapf-validate on real solver processes.

use crate::util::{bin, output, require_solver, run, stderr};
use mapf_sat::algorithm::{Algorithm, Eps};
use mapf_sat::instance::movingai;
use mapf_sat::search::{self, Config};
use mapf_sat::{Embedded, Model};
use serde_json::Value;
use std::process::Stdio;

/// Runs mapf-drive with `args` and returns (exit code, plan JSON, stderr).
fn drive(args: &[&str]) -> (i32, Option<Value>, String) {
    let out = run(bin("mapf-drive").args(args), b"");
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    let plan = serde_json::from_slice(&out.stdout).ok();
    (out.status.code().unwrap_or(-1), plan, stderr)
}

/// Checks `plan` with mapf-validate for the instance `instance` names.
fn validate(instance: &[&str], model: &str, plan: &Value) {
    let text = serde_json::to_vec(plan).expect("json");
    let out = run(bin("mapf-validate").args(instance).args(["--model", model, "-"]), &text);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "mapf-validate {instance:?}: {stdout}");
}

fn num(plan: &Value, key: &str) -> u64 {
    plan[key].as_u64().unwrap_or_else(|| panic!("plan has no {key}: {plan}"))
}

/// (scen, K, model, known optimum, solver): the fixture instances' known optima.
const OPTIMA: &[(&str, usize, &str, u64, &str)] = &[
    ("empty-8-8-random-1", 8, "standard", 45, "embedded"),
    ("empty-8-8-random-1", 16, "standard", 81, "embedded"),
    ("empty-8-8-random-1", 24, "standard", 123, "kissat"),
    ("random-32-32-10-random-1", 10, "standard", 232, "embedded"),
    ("random-32-32-10-random-1", 20, "standard", 474, "embedded"),
    ("random-32-32-10-random-1", 30, "standard", 720, "embedded"),
    ("random-32-32-10-random-1", 40, "standard", 940, "kissat"),
    ("random-32-32-10-random-1", 50, "standard", 1118, "kissat"),
    ("empty-8-8-random-1", 8, "pebble", 46, "embedded"),
    ("empty-8-8-random-1", 16, "pebble", 89, "kissat"),
    ("random-32-32-10-random-1", 10, "pebble", 233, "embedded"),
    ("random-32-32-10-random-1", 20, "pebble", 476, "embedded"),
    ("random-32-32-10-random-1", 30, "pebble", 722, "kissat"),
];

#[test]
fn optimal_costs_equal_the_known_optima() {
    for &(name, k, model, optimum, solver) in OPTIMA {
        if solver != "embedded" && !require_solver(solver) {
            continue;
        }
        let scen = format!("fixtures/{name}.scen");
        let k = k.to_string();
        let instance = ["--scen", scen.as_str(), "--agents", k.as_str()];
        let (code, plan, stderr) =
            drive(&[&instance[..], &["--model", model, "--solver", solver, "-q"]].concat());
        assert_eq!(code, 0, "{name} K={k} {model}: {stderr}");
        let plan = plan.expect("plan");
        assert_eq!(num(&plan, "sum_of_costs"), optimum, "{name} K={k} {model}");
        assert_eq!(num(&plan, "lower_bound"), optimum, "{name} K={k} {model}");
        validate(&instance, model, &plan);
    }
}

#[test]
fn jobs_give_the_plan_of_one_at_a_time() {
    let rows: &[&[&str]] = &[
        &["--scen", "fixtures/tiny/pocket.scen"],
        &["--scen", "fixtures/random-32-32-10-random-1.scen", "--agents", "20"],
        &["--scen", "fixtures/empty-8-8-random-1.scen", "--agents", "16", "--model", "pebble"],
        &["--scen", "fixtures/empty-8-8-random-1.scen", "--agents", "20", "--eps", "0.1"],
        &["--scen", "fixtures/random-32-32-10-random-1.scen", "--agents", "30", "--unbounded"],
        &["--scen", "fixtures/empty-8-8-random-1.scen", "--agents", "16", "--algorithm", "makespan"],
    ];
    for args in rows {
        let plans: Vec<Value> = ["1", "2", "3"]
            .iter()
            .map(|jobs| {
                let (code, plan, stderr) =
                    // The classic loop alone: the planner's plan, cheaper or not, races it.
                    drive(&[args, &["--jobs", jobs, "-q", "--engine", "classic", "--no-planner"][..]].concat());
                assert_eq!(code, 0, "{args:?} --jobs {jobs}: {stderr}");
                plan.expect("plan")
            })
            .collect();
        let deltas = |plan: &Value| -> Vec<(u64, String)> {
            let its = plan["iterations"].as_array().expect("iterations");
            its.iter().map(|it| (num(it, "delta"), it["answer"].as_str().unwrap_or("").to_owned())).collect()
        };
        let one = deltas(&plans[0]);
        let last = one.last().expect("an iteration").0;
        assert_eq!(one.len() as u64, last + 1, "{args:?}: every Delta up to the SAT one: {one:?}");
        assert!(one[..one.len() - 1].iter().all(|(_, a)| a == "UNSAT"), "{args:?}: {one:?}");
        assert_eq!(one.last().map(|(_, a)| a.as_str()), Some("SAT"), "{args:?}: {one:?}");
        for (plan, jobs) in plans.iter().zip(1..) {
            // The same plan, bound and iterations (in Delta order) as one at a time.
            assert_eq!(plan["agents"], plans[0]["agents"], "{args:?} --jobs {jobs}");
            assert_eq!(plan["lower_bound"], plans[0]["lower_bound"], "{args:?} --jobs {jobs}");
            assert_eq!(deltas(plan), one, "{args:?} --jobs {jobs}");
        }
    }
}

/// Returns a library search configuration with the default encodings and two jobs.
pub fn config(algorithm: Algorithm, model: Model, max_delta: Option<u32>) -> Config {
    Config {
        algorithm,
        model,
        max_delta,
        jobs: 2,
        command: vec!["test".into()],
        engine: mapf_sat::search::Engine::Classic,
        ..Config::default()
    }
}

/// A solver that forks and panics: the search must pass the panic on, not wait forever.
struct Panics;

impl mapf_sat::Solve for Panics {
    fn name(&self) -> String {
        "panics".into()
    }

    fn solve(
        &mut self,
        _: &mapf_sat::cnf::Cnf,
        _: &[String],
        _: &mapf_sat::Limits,
    ) -> Result<mapf_sat::Answer, mapf_sat::SolverError> {
        panic!("a solver bug");
    }

    fn fork(&self) -> Option<Box<dyn mapf_sat::Solve + Send>> {
        Some(Box::new(Panics))
    }
}

#[test]
fn a_panicking_worker_panics_the_search() {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let text = std::fs::read_to_string(crate::util::fixture("tiny/pocket.scen")).expect("scen");
        let map = std::fs::read_to_string(crate::util::fixture("tiny/pocket.map")).expect("map");
        let instance = movingai::from_text(&map, "pocket.map", &text, "pocket.scen", None).expect("instance");
        let config = config(Algorithm::Optimal, Model::Standard, None);
        let found = std::panic::catch_unwind(|| search::run(&instance, &config, &mut Panics, |_| {}).is_ok());
        let _ = tx.send(found.is_err());
    });
    let panicked = rx.recv_timeout(std::time::Duration::from_secs(20)).expect("the search hangs");
    assert!(panicked, "the solver's panic was swallowed");
}

#[test]
fn every_preset_finds_the_optimum() {
    let instance = ["--scen", "fixtures/random-32-32-10-random-1.scen", "--agents", "20"];
    for solver in ["kissat", "cadical", "minisat", "picosat", "cryptominisat5", "embedded", "kissat -q {}"] {
        let program = solver.split(' ').next().unwrap_or(solver);
        if program != "embedded" && !require_solver(program) {
            continue;
        }
        for engine in ["classic", "default"] {
            let (code, plan, stderr) =
                drive(&[&instance[..], &["--solver", solver, "--engine", engine, "-q"]].concat());
            assert_eq!(code, 0, "{solver} {engine}: {stderr}");
            let plan = plan.expect("plan");
            assert_eq!(num(&plan, "sum_of_costs"), 474, "{solver} {engine}");
            assert_eq!(num(&plan, "lower_bound"), 474, "{solver} {engine}");
            assert_eq!(plan["solver"], solver, "{solver} {engine}");
            validate(&instance, "standard", &plan);
            let iterations = plan["iterations"].as_array().expect("iterations");
            // The engine's iterations say how many agents they had; the classic loop's do not.
            let engine_ran = iterations.iter().any(|i| i.get("agents").is_some());
            // A solver process gets the classic loop under either engine.
            assert_eq!(engine_ran, engine == "default" && program == "embedded", "{solver} {engine}");
            if !engine_ran {
                // Delta = 0 was UNSAT, Delta = 1 SAT: both answers came from this solver
                // (under the default engine the incumbent may already cost the bound that
                // the UNSAT answer proved, and end the search there).
                let answers: Vec<&str> =
                    iterations.iter().map(|i| i["answer"].as_str().unwrap_or("")).collect();
                let expected: &[&[&str]] =
                    if engine == "classic" { &[&["UNSAT", "SAT"]] } else { &[&["UNSAT", "SAT"], &["UNSAT"]] };
                assert!(expected.contains(&answers.as_slice()), "{solver} {engine}: {answers:?}");
            }
        }
    }
}

#[test]
fn bounded_plans_are_within_the_factor() {
    for (name, k, optimum, eps) in [
        ("random-32-32-10-random-1", "30", 720u64, "0.01"),
        ("empty-8-8-random-1", "16", 81, "0.1"),
        ("empty-8-8-random-1", "24", 123, "0.05"),
    ] {
        let scen = format!("fixtures/{name}.scen");
        let instance = ["--scen", scen.as_str(), "--agents", k];
        let (code, plan, stderr) = drive(&[&instance[..], &["--eps", eps, "-q"]].concat());
        assert_eq!(code, 0, "{name} K={k}: {stderr}");
        let plan = plan.expect("plan");
        let e: Eps = eps.parse().expect("eps");
        let (soc, lb) = (num(&plan, "sum_of_costs"), num(&plan, "lower_bound"));
        assert!(
            lb <= optimum && optimum <= soc,
            "{name} K={k}: lower bound {lb}, optimum {optimum}, cost {soc}"
        );
        assert!(e.allows(soc, optimum), "{name} K={k}: cost {soc} above (1 + {eps}) * {optimum}");
        assert_eq!(plan["algorithm"], "bounded");
        validate(&instance, "standard", &plan);
    }
}

#[test]
fn unbounded_plans_are_valid_with_a_true_lower_bound() {
    for (name, k, optimum) in [("random-32-32-10-random-1", "30", 720u64), ("empty-8-8-random-1", "24", 123)]
    {
        let scen = format!("fixtures/{name}.scen");
        let instance = ["--scen", scen.as_str(), "--agents", k];
        let (code, plan, stderr) = drive(&[&instance[..], &["--unbounded", "-q"]].concat());
        assert_eq!(code, 0, "{name} K={k}: {stderr}");
        let plan = plan.expect("plan");
        assert!(num(&plan, "lower_bound") <= optimum, "{name} K={k}");
        assert!(num(&plan, "sum_of_costs") >= optimum, "{name} K={k}");
        validate(&instance, "standard", &plan);
    }
}

/// `--seed` picks the planner's random choices: any u64 runs to a valid plan, and
/// what is not one is a usage error.
#[test]
fn a_seed_picks_the_planners_choices() {
    let instance = ["--scen", "fixtures/random-32-32-10-random-1.scen", "--agents", "60"];
    for seed in ["7", "18446744073709551615"] {
        let (code, plan, stderr) = drive(&[&instance[..], &["--unbounded", "-q", "--seed", seed]].concat());
        assert_eq!(code, 0, "--seed {seed}: {stderr}");
        validate(&instance, "standard", &plan.expect("plan"));
    }
    let (code, _, stderr) = drive(&[&instance[..], &["--seed=-1"]].concat());
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("invalid value '-1' for '--seed <N>'"), "{stderr}");
}

#[test]
fn makespan_plans_have_the_reference_makespan() {
    use crate::reference as r;
    let mut checked = 0;
    for t in r::random_instances(4242, 120) {
        let Some((map, scen)) = r::to_movingai(&t) else { continue };
        let instance = movingai::from_text(&map, "tiny.map", &scen, "tiny.scen", None).expect("instance");
        for (m, model) in [(r::Model::Standard, Model::Standard), (r::Model::Pebble, Model::Pebble)] {
            let config = config(Algorithm::Makespan, model, Some(12));
            let found = search::run(&instance, &config, &mut Embedded::new(), |_| {});
            match r::optimal_makespan(&t, m) {
                None => assert!(found.is_err(), "{t:?} {m:?}: plan for an unsolvable instance"),
                Some(mk) => {
                    let outcome = found.unwrap_or_else(|e| panic!("{t:?} {m:?}: {e}"));
                    assert_eq!(outcome.makespan, mk, "{t:?} {m:?}");
                    assert_eq!(outcome.lower_bound, mk, "{t:?} {m:?}");
                    let plan: Vec<Vec<usize>> =
                        outcome.paths.iter().map(|p| p.iter().map(|&v| v as usize).collect()).collect();
                    let horizon = plan.iter().map(Vec::len).max().unwrap_or(1);
                    let padded: Vec<Vec<usize>> = plan
                        .into_iter()
                        .map(|mut p| {
                            let last = *p.last().expect("path");
                            p.resize(horizon, last);
                            p
                        })
                        .collect();
                    r::check_plan(&t, m, &padded).unwrap_or_else(|e| panic!("{t:?} {m:?}: {e}"));
                    checked += 1;
                }
            }
        }
    }
    assert!(checked >= 40, "only {checked} makespan runs checked");
    // And once through the binary.
    let instance = ["--scen", "fixtures/tiny/pocket.scen"];
    let (code, plan, stderr) = drive(&[&instance[..], &["--algorithm", "makespan", "-q"]].concat());
    assert_eq!(code, 0, "{stderr}");
    let plan = plan.expect("plan");
    assert_eq!(num(&plan, "makespan"), 5);
    validate(&instance, "standard", &plan);
}

#[test]
fn embedded_solver_needs_nothing_on_path() {
    let out = run(
        bin("mapf-drive").env("PATH", "/nonexistent").args([
            "--scen",
            "fixtures/random-32-32-10-random-1.scen",
            "--agents",
            "10",
        ]),
        b"",
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(stderr.contains("sum of costs 232") && stderr.contains("proven optimal"), "{stderr}");
}

#[test]
fn exit_codes_of_the_search() {
    // A goal nobody can reach: no plan exists.
    let (code, plan, stderr) = drive(&["--graph", "fixtures/bad/unreachable.json"]);
    assert_eq!((code, plan.is_none()), (1, true), "{stderr}");
    // Two agents swapping on one edge: the constructive planner's search runs out of
    // configurations, which proves that no plan exists, before any --max-delta.
    let (code, _, stderr) = drive(&["--graph", "fixtures/tiny/swap.json", "--max-delta", "3", "-q"]);
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("no plan exists"), "{stderr}");
    // --max-delta is a limit, not an answer.
    let scen = "fixtures/random-32-32-10-random-1.scen";
    let (code, _, stderr) =
        drive(&["--scen", scen, "--agents", "20", "--max-delta", "0", "--engine", "classic"]);
    assert_eq!(code, 4, "{stderr}");
    assert!(stderr.contains("limit reached"), "{stderr}");
    // A solver that is not installed.
    let (code, _, stderr) =
        drive(&["--scen", "fixtures/tiny/pocket.scen", "--solver", "no-such-solver-here"]);
    assert_eq!(code, 3, "{stderr}");
    assert!(stderr.contains("not found"), "{stderr}");
}

#[test]
fn a_limit_still_reports_the_proven_lower_bound() {
    // Delta = 0 is UNSAT for these 20 agents and the optimum (474) is at Delta = 1: with
    // --max-delta 0 the search stops at the limit with the bound 474 and, from the
    // constructive planner, a valid best plan. The default engine may also
    // end solved, when the neighbourhood search reaches the bound.
    let scen = "fixtures/random-32-32-10-random-1.scen";
    for (jobs, engine) in [("1", "classic"), ("2", "classic"), ("1", "default"), ("2", "default")] {
        let args =
            ["--scen", scen, "--agents", "20", "--max-delta", "0", "-q", "--jobs", jobs, "--engine", engine];
        let (code, result, stderr) = drive(&args);
        let result = result.expect("a result on stdout");
        if engine == "default" && code == 0 {
            assert_eq!(num(&result, "sum_of_costs"), 474, "{result}");
            continue;
        }
        assert_eq!(code, 4, "{stderr}");
        assert_eq!(result["status"], "limit", "{result}");
        assert!(result["limit"].as_str().is_some_and(|r| r.contains("--max-delta")), "{result}");
        let lower_bound = num(&result, "lower_bound");
        assert!((473..=474).contains(&lower_bound), "{result}");
        assert!(stderr.contains(&format!("lower bound {lower_bound} proven")), "{stderr}");
        assert!(num(&result, "sum_of_costs") >= 474, "{result}");
        validate(&["--scen", scen, "--agents", "20"], "standard", &result);
    }
    // A limit before any plan: no agents, no costs, and mapf-validate says why.
    let args = ["--scen", scen, "--agents", "400", "--timeout", "0.001", "-q"];
    let (code, result, stderr) = drive(&args);
    assert_eq!(code, 4, "{stderr}");
    let result = result.expect("a limit result on stdout");
    if result["agents"] == serde_json::json!([]) {
        assert_eq!((result["sum_of_costs"].is_null(), result["makespan"].is_null()), (true, true));
        let text = serde_json::to_vec(&result).expect("json");
        let out = run(bin("mapf-validate").args(["--scen", scen, "--agents", "400", "-"]), &text);
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert_eq!(out.status.code(), Some(1), "{stdout}");
        assert!(stdout.starts_with("invalid: no plan: the run stopped at a limit"), "{stdout}");
    }
}

#[test]
fn a_timeout_is_named_as_the_timeout_not_the_calls_cap() {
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

/// Runs a shell pipeline from the crate root with the binaries on PATH.
fn sh(script: &str) -> (i32, String, String) {
    let dir = std::path::Path::new(env!("CARGO_BIN_EXE_mapf-drive")).parent().expect("bin dir").to_owned();
    let path = format!("{}:{}", dir.display(), std::env::var("PATH").unwrap_or_default());
    let out = run(
        std::process::Command::new("bash")
            .args(["-o", "pipefail", "-c", script])
            .env("PATH", path)
            .current_dir(crate::util::root()),
        b"",
    );
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn pipeline_with_kissat_and_cadical() {
    let args = "--scen fixtures/random-32-32-10-random-1.scen --agents 20";
    for solver in ["kissat", "cadical -q"] {
        if !require_solver(solver.split(' ').next().unwrap_or(solver)) {
            continue;
        }
        // SAT at the optimum: the pipe ends in a valid plan. `|| [ $? = 10 ]` keeps the
        // solver's SAT exit code from failing the pipe.
        let script = format!(
            "mapf-encode {args} --delta 1 | {{ {solver}; [ $? = 10 ]; }} | mapf-decode {args} --delta 1 | mapf-validate {args} -"
        );
        let (code, stdout, stderr) = sh(&script);
        assert_eq!(code, 0, "{script}: {stdout}{stderr}");
        assert_eq!(stdout.trim(), "valid: 20 agents, sum of costs 474, makespan 53", "{script}");
        // UNSAT below it: mapf-decode says so with exit 1.
        let script = format!(
            "mapf-encode {args} --delta 0 | {{ {solver}; [ $? = 20 ]; }} | mapf-decode {args} --delta 0"
        );
        let (code, _, stderr) = sh(&script);
        assert_eq!(code, 1, "{script}: {stderr}");
        assert!(stderr.contains("UNSATISFIABLE"), "{stderr}");
    }
}

#[test]
fn pipeline_on_files_with_minisat_and_kissat() {
    if !require_solver("minisat") || !require_solver("kissat") {
        return;
    }
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path().display();
    let args = "--scen fixtures/random-32-32-10-random-1.scen --agents 20";
    let script = format!(
        "set -e; mapf-encode {args} --delta 1 -o {d}/f.cnf
         minisat -verb=0 {d}/f.cnf {d}/answer.txt > /dev/null || [ $? = 10 ]
         mapf-decode --cnf {d}/f.cnf {d}/answer.txt -o {d}/plan.json
         mapf-validate {args} {d}/plan.json
         kissat -q {d}/f.cnf > {d}/kissat.txt || [ $? = 10 ]
         mapf-decode --cnf {d}/f.cnf < {d}/kissat.txt | mapf-validate {args} -"
    );
    let (code, stdout, stderr) = sh(&script);
    assert_eq!(code, 0, "{stdout}{stderr}");
    assert_eq!(
        stdout.lines().filter(|l| l.starts_with("valid: 20 agents, sum of costs 474")).count(),
        2,
        "{stdout}"
    );
    // A model of another instance's formula is refused.
    let script = format!("mapf-decode --cnf {d}/f.cnf --scen fixtures/random-32-32-10-random-1.scen --agents 19 {d}/kissat.txt");
    let (code, _, stderr) = sh(&script);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("refusing a model of another formula"), "{stderr}");
}

#[test]
fn decode_refuses_what_does_not_belong() {
    if !require_solver("kissat") {
        return;
    }
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path().display();
    let args = "--scen fixtures/random-32-32-10-random-1.scen --agents 20";
    let (code, _, stderr) = sh(&format!(
        "set -e; mapf-encode {args} --delta 1 -o {d}/f.cnf; mapf-encode {args} --delta 0 -o {d}/g.cnf
         kissat -q {d}/f.cnf > {d}/f.ans || [ $? = 10 ]
         # The same formula minus its last clause, with a p-line that agrees.
         head -n -1 {d}/f.cnf | awk '/^p cnf/ {{ $4 = $4 - 1 }} {{ print }}' > {d}/cut.cnf"
    ));
    assert_eq!(code, 0, "{stderr}");
    // A model of Delta = 1's formula is no model of Delta = 0's.
    let (code, _, stderr) = sh(&format!("mapf-decode --cnf {d}/g.cnf {d}/f.ans"));
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("not a model of"), "{stderr}");
    // A body that disagrees with its header.
    let (code, _, stderr) = sh(&format!("mapf-decode --cnf {d}/cut.cnf {d}/f.ans"));
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("the header's families add up to"), "{stderr}");
    // A truncated formula (p-line and body disagree).
    let (code, _, stderr) =
        sh(&format!("head -c 20000 {d}/f.cnf > {d}/t.cnf; mapf-decode --cnf {d}/t.cnf {d}/f.ans"));
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("t.cnf:"), "{stderr}");
}
