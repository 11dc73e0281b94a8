//! encode: the formulas, pinned by snapshots and checked against known optima and the
//! independent reference solver.

use crate::util::{bin, fixture, kissat, output, require_solver, run, stderr, strict_dimacs, MAP, SCEN};
use mapf_sat::algorithm::{Algorithm, Eps};
use mapf_sat::amo::Amo;
use mapf_sat::cardinality::Cardinality;
use mapf_sat::distances::Distances;
use mapf_sat::encode::{self, Encoding, Family, Params};
use mapf_sat::instance::{movingai, Instance};
use mapf_sat::Model;
use std::process::Stdio;

/// Runs mapf-encode with `args` and returns its DIMACS, with argv[0] made stable.
fn encode_cli(args: &[&str]) -> String {
    let out = run(bin("mapf-encode").args(args), b"");
    assert!(out.status.success(), "mapf-encode {args:?}: {}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).expect("utf-8");
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    let cmd = lines.iter_mut().find(|l| l.starts_with("c command ")).expect("command line");
    let rest = cmd.splitn(4, ' ').nth(3).unwrap_or("").to_owned();
    *cmd = format!("c command mapf-encode {rest}");
    let text = lines.join("\n") + "\n";
    strict_dimacs(&text);
    text
}

#[test]
fn snapshots_grid_every_model_and_algorithm() {
    for model in ["standard", "pebble"] {
        for (alg, extra) in [
            ("optimal", &[][..]),
            ("bounded", &["--eps", "0.2"][..]),
            ("unbounded", &["--unbounded"][..]),
            ("makespan", &["--algorithm", "makespan"][..]),
            ("optimal-one-position", &["--one-position"][..]),
        ] {
            let mut args = vec!["--scen", "fixtures/tiny/pocket.scen", "--delta", "2", "--model", model];
            args.extend_from_slice(extra);
            insta::assert_snapshot!(format!("pocket-{model}-{alg}"), encode_cli(&args));
        }
    }
}

#[test]
fn snapshots_three_agents_on_a_ring() {
    for model in ["standard", "pebble"] {
        let args = ["--scen", "fixtures/tiny/ring.scen", "--delta", "1", "--model", model];
        insta::assert_snapshot!(format!("ring-{model}-optimal"), encode_cli(&args));
    }
}

#[test]
fn snapshots_json_graph() {
    for model in ["standard", "pebble"] {
        let args = ["--graph", "fixtures/tiny/triangle.json", "--delta", "1", "--model", model];
        insta::assert_snapshot!(format!("triangle-{model}-optimal"), encode_cli(&args));
    }
}

/// Renders the clauses of one family with readable literals, e.g. `-at[a0,(1,0),t1] | cost[a0,t3]`.
fn render_family(instance: &Instance, enc: &Encoding, family: Family) -> String {
    let start: usize = enc.stats.iter().take_while(|s| s.family != family).map(|s| s.clauses).sum();
    let count = enc.family(family).clauses;
    let name = |l: i32| {
        let n = enc.var_name(instance, l.abs());
        if l < 0 {
            format!("-{n}")
        } else {
            n
        }
    };
    enc.cnf
        .clauses()
        .skip(start)
        .take(count)
        .map(|c| c.iter().map(|&l| name(l)).collect::<Vec<_>>().join(" | ") + "\n")
        .collect()
}

fn params(model: Model, algorithm: Algorithm, mu: u32, delta: u32, delta_prime: Option<u64>) -> Params {
    Params {
        model,
        algorithm,
        mu,
        delta,
        delta_prime,
        amo: Amo::BySize,
        one_position: false,
        cardinality: Cardinality::Seqcounter,
    }
}

#[test]
fn snapshots_each_family_readable() {
    let instance = movingai::load(None, &fixture("tiny/ring.scen"), None).expect("ring");
    let dist = Distances::new(&instance).expect("distances");
    for model in [Model::Standard, Model::Pebble] {
        let p =
            Params { one_position: true, ..params(model, Algorithm::Optimal, dist.mu0() + 1, 1, Some(1)) };
        let enc = encode::encode(&instance, &dist, &p).expect("encode");
        for family in Family::ALL {
            if family == Family::At {
                continue;
            }
            let text = render_family(&instance, &enc, family);
            if text.is_empty() {
                continue;
            }
            insta::assert_snapshot!(format!("family-{}-{}", family.name(), model.name()), text);
        }
    }
}

/// Known optima of public MovingAI instances (first K scen rows), from two peer solvers.
const KNOWN_OPTIMA: &[(&str, usize, Model, u64)] = &[
    ("empty-8-8-random-1", 8, Model::Standard, 45),
    ("empty-8-8-random-1", 16, Model::Standard, 81),
    ("empty-8-8-random-1", 24, Model::Standard, 123),
    ("random-32-32-10-random-1", 10, Model::Standard, 232),
    ("random-32-32-10-random-1", 20, Model::Standard, 474),
    ("random-32-32-10-random-1", 30, Model::Standard, 720),
    ("random-32-32-10-random-1", 40, Model::Standard, 940),
    ("random-32-32-10-random-1", 50, Model::Standard, 1118),
    ("empty-8-8-random-1", 8, Model::Pebble, 46),
    ("empty-8-8-random-1", 16, Model::Pebble, 89),
    ("random-32-32-10-random-1", 10, Model::Pebble, 233),
    ("random-32-32-10-random-1", 20, Model::Pebble, 476),
    ("random-32-32-10-random-1", 30, Model::Pebble, 722),
];

fn dimacs(enc: &Encoding) -> Vec<u8> {
    let mut out = Vec::new();
    enc.cnf.write_dimacs(&[], &mut out).expect("write");
    out
}

#[test]
fn known_optima_are_sat_at_delta_star_and_unsat_below() {
    if !require_solver("kissat") {
        return;
    }
    for &(name, k, model, optimum) in KNOWN_OPTIMA {
        let instance = movingai::load(None, &fixture(&format!("{name}.scen")), Some(k)).expect("instance");
        let dist = Distances::new(&instance).expect("distances");
        let star = u32::try_from(optimum - dist.xi0()).expect("Delta*");
        for (delta, sat) in [(star.checked_sub(1), false), (Some(star), true)] {
            let Some(delta) = delta else { continue };
            let p = params(model, Algorithm::Optimal, dist.mu0() + delta, delta, Some(u64::from(delta)));
            let enc = encode::encode(&instance, &dist, &p).expect("encode");
            let model_found = kissat(&dimacs(&enc));
            assert_eq!(
                model_found.is_some(),
                sat,
                "{name} K={k} {} Delta={delta} (Delta*={star})",
                model.name()
            );
            if let Some(m) = model_found {
                assert_eq!(enc.cnf.first_falsified(&m), None, "kissat's model violates a clause");
            }
        }
    }
}

#[test]
fn eps_bound_and_dropped_counter() {
    let instance =
        movingai::load(None, &fixture("random-32-32-10-random-1.scen"), Some(10)).expect("instance");
    let dist = Distances::new(&instance).expect("distances");
    let eps: Eps = "0.05".parse().expect("eps");
    // Delta' = 1 + floor(0.05 * (232 + 1)) = 12 exceeds the 10 cost variables of Delta = 1: no counter.
    let dp = Algorithm::Bounded.delta_prime(1, dist.xi0(), eps);
    assert_eq!(dp, Some(12));
    let enc =
        encode::encode(&instance, &dist, &params(Model::Standard, Algorithm::Bounded, dist.mu0() + 1, 1, dp))
            .expect("encode");
    assert!(!enc.bounded);
    assert_eq!(enc.family(Family::Cost).clauses, 0);
    assert_eq!(enc.family(Family::Bound).clauses, 0);
}

#[test]
fn eps_reads_the_same_on_the_command_line_as_in_plans() {
    let o = output(
        bin("mapf-encode")
            .args(["--map", MAP, "--scen", SCEN, "-k", "2", "--eps", "1e-5"])
            .stdout(Stdio::piped()),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("c param algorithm bounded"));
}

#[test]
fn output_file_is_complete_and_stats_go_to_stderr() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("f.cnf");
    let out = run(
        bin("mapf-encode")
            .args(["--scen", "fixtures/tiny/pocket.scen", "--delta", "2", "--stats", "-o"])
            .arg(&path),
        b"",
    );
    assert!(out.status.success());
    assert!(out.stdout.is_empty());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("successor") && stderr.contains("total"), "{stderr}");
    strict_dimacs(&std::fs::read_to_string(&path).expect("read"));
    assert_eq!(std::fs::read_dir(dir.path()).expect("dir").count(), 1, "a temp file was left behind");
}

/// Loads a reference instance into the library through its text formats (grids as
/// MovingAI files, other graphs as JSON), so the parsers are part of what is checked.
fn load_tiny(t: &crate::reference::Tiny) -> Instance {
    match crate::reference::to_movingai(t) {
        Some((map, scen)) => movingai::from_text(&map, "tiny.map", &scen, "tiny.scen", None).expect("grid"),
        None => {
            mapf_sat::instance::json::parse(&crate::reference::to_json(t), "tiny.json", None).expect("json")
        }
    }
}

fn lib_model(m: crate::reference::Model) -> Model {
    match m {
        crate::reference::Model::Standard => Model::Standard,
        crate::reference::Model::Pebble => Model::Pebble,
    }
}

/// Solves F for `p`; returns the decoded plan when SAT.
fn solve(instance: &Instance, dist: &Distances, p: &Params) -> Option<Vec<Vec<usize>>> {
    let enc = encode::encode(instance, dist, p).expect("encode");
    let model = kissat(&dimacs(&enc))?;
    assert_eq!(enc.cnf.first_falsified(&model), None, "model violates a clause");
    let paths = mapf_sat::decode::paths(&mapf_sat::decode::VarMap::of(&enc), &instance.graph, &model)
        .expect("decode");
    Some(paths.into_iter().map(|p| p.into_iter().map(|v| v as usize).collect()).collect())
}

/// Pads paths to a common horizon (agents wait at their goals), as the reference's checker expects.
fn padded(mut plan: Vec<Vec<usize>>) -> Vec<Vec<usize>> {
    let horizon = plan.iter().map(Vec::len).max().unwrap_or(1);
    for path in &mut plan {
        let last = *path.last().expect("non-empty path");
        path.resize(horizon, last);
    }
    plan
}

#[test]
fn random_tiny_instances_match_the_reference() {
    use crate::reference as r;
    if !require_solver("kissat") {
        return;
    }
    let mut checked = 0;
    for (i, t) in r::random_instances(2017, 220).into_iter().enumerate() {
        let instance = load_tiny(&t);
        // Every other instance also gets the optional one_position family, every third
        // the totalizer.
        let params = |model, algorithm, mu, delta, dp| Params {
            one_position: i % 2 == 1,
            cardinality: if i % 3 == 0 { Cardinality::Totalizer } else { Cardinality::Seqcounter },
            ..params(model, algorithm, mu, delta, dp)
        };
        for m in r::MODELS {
            let model = lib_model(m);
            let Ok(dist) = Distances::new(&instance) else {
                assert_eq!(r::optimal_soc(&t, m), None, "library says unreachable, reference solves it");
                continue;
            };
            let (xi0, mu0) = (dist.xi0(), dist.mu0());
            let Some(opt) = r::optimal_soc(&t, m) else {
                // Unsolvable although every goal is reachable: no Delta may be SAT.
                for delta in 0..3 {
                    let p = params(model, Algorithm::Optimal, mu0 + delta, delta, Some(u64::from(delta)));
                    assert!(solve(&instance, &dist, &p).is_none(), "{t:?} {m:?}: SAT but unsolvable");
                }
                continue;
            };
            checked += 1;
            let star = u32::try_from(opt - xi0).expect("Delta*");
            // optimal: SAT at Delta*, UNSAT at Delta* - 1, and the plan costs the optimum.
            let p = params(model, Algorithm::Optimal, mu0 + star, star, Some(u64::from(star)));
            let plan =
                padded(solve(&instance, &dist, &p).unwrap_or_else(|| panic!("{t:?} {m:?}: UNSAT at Delta*")));
            r::check_plan(&t, m, &plan).unwrap_or_else(|e| panic!("{t:?} {m:?}: invalid plan: {e}"));
            assert_eq!(r::plan_soc(&plan), opt, "{t:?} {m:?}");
            if star > 0 {
                let d = star - 1;
                let p = params(model, Algorithm::Optimal, mu0 + d, d, Some(u64::from(d)));
                assert!(solve(&instance, &dist, &p).is_none(), "{t:?} {m:?}: SAT below Delta*");
            }
            // unbounded: the first SAT Delta is at most Delta*, its plan valid.
            let first = (0..=star)
                .find_map(|d| solve(&instance, &dist, &params(model, Algorithm::Unbounded, mu0 + d, d, None)))
                .unwrap_or_else(|| panic!("{t:?} {m:?}: unbounded UNSAT up to Delta*"));
            r::check_plan(&t, m, &padded(first))
                .unwrap_or_else(|e| panic!("{t:?} {m:?}: unbounded plan: {e}"));
            // bounded, eps = 0.5: the first SAT plan costs at most 1.5 * optimum.
            let eps: Eps = "0.5".parse().expect("eps");
            let plan = (0..=star)
                .find_map(|d| {
                    let dp = Algorithm::Bounded.delta_prime(d, xi0, eps);
                    solve(&instance, &dist, &params(model, Algorithm::Bounded, mu0 + d, d, dp))
                })
                .map(padded)
                .unwrap_or_else(|| panic!("{t:?} {m:?}: bounded UNSAT up to Delta*"));
            r::check_plan(&t, m, &plan).unwrap_or_else(|e| panic!("{t:?} {m:?}: bounded plan: {e}"));
            assert!(eps.allows(r::plan_soc(&plan), opt), "{t:?} {m:?}: bounded plan too costly");
            // makespan: SAT at the optimal makespan, UNSAT one below.
            let mk = u32::try_from(r::optimal_makespan(&t, m).expect("solvable")).expect("makespan");
            let p = params(model, Algorithm::Makespan, mk, mk - mu0, None);
            let plan =
                padded(solve(&instance, &dist, &p).unwrap_or_else(|| panic!("{t:?} {m:?}: makespan UNSAT")));
            r::check_plan(&t, m, &plan).unwrap_or_else(|e| panic!("{t:?} {m:?}: makespan plan: {e}"));
            assert_eq!(r::plan_makespan(&plan), u64::from(mk), "{t:?} {m:?}");
            if mk > mu0 {
                let p = params(model, Algorithm::Makespan, mk - 1, mk - 1 - mu0, None);
                assert!(solve(&instance, &dist, &p).is_none(), "{t:?} {m:?}: SAT below the optimal makespan");
            }
        }
    }
    assert!(checked >= 250, "only {checked} solvable (instance, model) pairs checked");
}
