//! engine: the default search engine against the brute-force reference, for every
//! technique alone, none, and all of them (the default), on both models and all four
//! algorithms; known optima; answers that do not depend on --jobs.

use crate::reference::{self as r, Tiny};
use mapf_sat::algorithm::{Algorithm, Eps};
use mapf_sat::cardinality::Cardinality;
use mapf_sat::instance::{movingai, Instance};
use mapf_sat::plan::Answer;
use mapf_sat::search::{self, Config, Engine, Guarantee, Outcome, Techniques};
use mapf_sat::{Embedded, Model};

/// Returns a library configuration of the default engine with `techniques`.
pub fn config(algorithm: Algorithm, model: Model, techniques: Techniques) -> Config {
    Config {
        algorithm,
        eps: if algorithm == Algorithm::Bounded { "0.2".parse().expect("eps") } else { Eps::ZERO },
        model,
        // Tiny instances take milliseconds: a run that takes seconds is a bug, reported as one.
        timeout: Some(std::time::Duration::from_secs(60)),
        jobs: 1,
        command: vec!["test".into()],
        engine: Engine::Default,
        techniques,
        ..Config::default()
    }
}

/// No technique, each technique alone, and all of them (the default).
fn technique_sets() -> Vec<(&'static str, Techniques)> {
    let none = Techniques {
        incremental: false,
        independence: false,
        lazy_conflicts: Some(false),
        lazy_widening: false,
        lower_bound: false,
        planner: false,
    };
    vec![
        ("none", none),
        ("incremental", Techniques { incremental: true, ..none }),
        ("independence", Techniques { independence: true, ..none }),
        ("lazy-conflicts", Techniques { lazy_conflicts: Some(true), ..none }),
        ("lazy-widening", Techniques { lazy_widening: true, ..none }),
        ("lower-bound", Techniques { lower_bound: true, ..none }),
        ("planner", Techniques { planner: true, ..none }),
        ("default", Techniques::default()),
    ]
}

/// Loads a reference instance through the library's own readers.
pub fn load_tiny(t: &Tiny) -> Instance {
    match r::to_movingai(t) {
        Some((map, scen)) => movingai::from_text(&map, "tiny.map", &scen, "tiny.scen", None).expect("grid"),
        None => mapf_sat::instance::json::parse(&r::to_json(t), "tiny.json", None).expect("json"),
    }
}

fn lib_model(m: r::Model) -> Model {
    match m {
        r::Model::Standard => Model::Standard,
        r::Model::Pebble => Model::Pebble,
    }
}

/// Checks `outcome`'s plan with the reference's checker and mapf-validate's library.
fn check_plan(t: &Tiny, instance: &Instance, m: r::Model, outcome: &Outcome, what: &str) {
    let plan: Vec<Vec<usize>> =
        outcome.paths.iter().map(|p| p.iter().map(|&v| v as usize).collect()).collect();
    let horizon = plan.iter().map(Vec::len).max().unwrap_or(1);
    let padded: Vec<Vec<usize>> = plan
        .iter()
        .map(|p| {
            let mut p = p.clone();
            p.resize(horizon, *p.last().expect("non-empty path"));
            p
        })
        .collect();
    r::check_plan(t, m, &padded).unwrap_or_else(|e| panic!("{what}: invalid plan: {e}"));
    let file = mapf_sat::Plan::new(outcome.paths.clone());
    mapf_sat::validate::check(instance, &file, lib_model(m))
        .unwrap_or_else(|e| panic!("{what}: mapf-validate: {e}"));
    assert_eq!(r::plan_soc(&plan), outcome.sum_of_costs, "{what}: sum of costs");
}

/// One engine run on a reference instance, checked against the reference's optima.
fn check_run(
    t: &Tiny,
    instance: &Instance,
    m: r::Model,
    algorithm: Algorithm,
    name: &str,
    techniques: Techniques,
    solver: &str,
) {
    let what = format!("{t:?} {m:?} {} {name} {solver}", algorithm.name());
    let (soc, makespan) = (r::optimal_soc(t, m), r::optimal_makespan(t, m));
    let mut config = config(algorithm, lib_model(m), techniques);
    config.solver = solver.into();
    config.cardinality = Some(if t.n % 2 == 0 { Cardinality::Totalizer } else { Cardinality::Seqcounter });
    let dist = mapf_sat::distances::Distances::new(instance).expect("reachable goals");
    if soc.is_none() {
        // No plan exists although every goal is reachable: the engine must not find one;
        // the constructive planner's exhausted search may prove it.
        config.max_delta = Some(4);
        match search::run(instance, &config, &mut Embedded, |_| {}) {
            Err(search::Error::Stopped(p)) => {
                assert!(p.best.is_none(), "{what}: a plan of an unsolvable instance");
            }
            Err(search::Error::Unsolvable(_)) => {}
            other => panic!("{what}: expected a limit, got {:?}", other.map(|o| o.sum_of_costs)),
        }
        return;
    }
    let (opt, opt_makespan) = (soc.unwrap_or(0), makespan.unwrap_or(0));
    let outcome =
        search::run(instance, &config, &mut Embedded, |_| {}).unwrap_or_else(|e| panic!("{what}: {e}"));
    check_plan(t, instance, m, &outcome, &what);
    let (xi0, mu0) = (dist.xi0(), u64::from(dist.mu0()));
    let single = !techniques.independence;
    match algorithm {
        Algorithm::Optimal => {
            assert_eq!((outcome.sum_of_costs, outcome.lower_bound), (opt, opt), "{what}");
            assert_eq!(outcome.guarantee, Guarantee::Optimal);
            if single {
                // One group: every Delta decided is UNSAT below Delta* and SAT at it.
                for it in &outcome.iterations {
                    let sat = xi0 + it.delta >= opt;
                    assert_eq!(it.answer == Answer::Sat, sat, "{what}: Delta {}", it.delta);
                }
                // The last one is SAT at Delta*, or UNSAT just below it when the incumbent
                // already cost the bound it proved.
                let last = outcome
                    .iterations
                    .last()
                    .map(|it| xi0 + it.delta + u64::from(it.answer == Answer::Unsat));
                assert!(last.map_or(true, |l| l == opt), "{what}: {last:?}");
            }
        }
        Algorithm::Bounded => {
            assert!(outcome.lower_bound <= opt, "{what}: lower bound {} above {opt}", outcome.lower_bound);
            assert!(config.eps.allows(outcome.sum_of_costs, outcome.lower_bound), "{what}: cost too high");
            if single {
                for it in outcome.iterations.iter().filter(|it| it.answer == Answer::Unsat) {
                    assert!(xi0 + it.delta < opt, "{what}: UNSAT at Delta {} but optimum {opt}", it.delta);
                }
            }
        }
        Algorithm::Unbounded => {
            assert!(outcome.lower_bound <= opt, "{what}: lower bound {} above {opt}", outcome.lower_bound);
            // The SAT side's window bound, or the incumbent's: proven optimal, or valid.
            match outcome.guarantee {
                Guarantee::AtMost(bound) => {
                    assert!(outcome.sum_of_costs <= bound, "{what}: cost above its guarantee")
                }
                Guarantee::Optimal => assert_eq!(outcome.sum_of_costs, opt, "{what}"),
                Guarantee::Valid => {}
                other => panic!("{what}: {other:?}"),
            }
        }
        Algorithm::Makespan => {
            assert_eq!((outcome.makespan, outcome.lower_bound), (opt_makespan, opt_makespan), "{what}");
            if single {
                for it in &outcome.iterations {
                    let sat = mu0 + it.delta >= opt_makespan;
                    assert_eq!(it.answer == Answer::Sat, sat, "{what}: Delta {}", it.delta);
                }
            }
        }
    }
}

/// How many random instances: `MAPF_SAT_ENGINE_INSTANCES`, 1500 by default.
fn count() -> usize {
    std::env::var("MAPF_SAT_ENGINE_INSTANCES").ok().and_then(|s| s.parse().ok()).unwrap_or(1500)
}

/// Runs every technique set of `sets` with `solver` on `count` random instances from
/// `seed`, both models and all four algorithms; returns how many runs were checked.
fn check_all(seed: u64, count: usize, sets: &[(&'static str, Techniques)], solver: &str) -> usize {
    let mut runs = 0;
    for t in r::random_instances(seed, count) {
        let instance = load_tiny(&t);
        if mapf_sat::distances::Distances::new(&instance).is_err() {
            continue;
        }
        for m in r::MODELS {
            for algorithm in
                [Algorithm::Optimal, Algorithm::Bounded, Algorithm::Unbounded, Algorithm::Makespan]
            {
                for (name, techniques) in sets {
                    check_run(&t, &instance, m, algorithm, name, *techniques, solver);
                    runs += 1;
                }
            }
        }
    }
    runs
}

#[test]
fn every_technique_matches_the_reference_on_random_tiny_instances() {
    let runs = check_all(4242, count(), &technique_sets(), "embedded");
    assert!(runs >= 1000, "only {runs} runs");
}

/// The in-process CaDiCaL kept across calls (solver::cadical::IncrementalCadical) gives
/// the reference's answers too, with every technique and with none.
#[cfg(feature = "cadical")]
#[test]
fn embedded_cadical_matches_the_reference() {
    let sets: Vec<_> =
        technique_sets().into_iter().filter(|(n, _)| *n == "default" || *n == "none").collect();
    assert_eq!(sets.len(), 2);
    assert!(check_all(77, count() / 5, &sets, "embedded-cadical") > 0);
}

/// A hard row of the bench suite (`HARD`, benches/suite/matrix.rs): empty-8-8-random-1
/// K = 28, optimum 154 (the classic loop needs half a minute for it), with `--jobs` 1 and
/// 2: the same plan, cost and bound.
#[test]
fn a_hard_known_optimum_whatever_the_jobs() {
    let map = &crate::util::fixture("empty-8-8.map");
    let scen = &crate::util::fixture("empty-8-8-random-1.scen");
    let instance = movingai::load(Some(map), scen, Some(28)).expect("instance");
    let run = |jobs| {
        let config = Config { jobs, ..config(Algorithm::Optimal, Model::Standard, Techniques::default()) };
        search::run(&instance, &config, &mut Embedded::new(), |_| {}).expect("solved")
    };
    let (one, two) = (run(1), run(2));
    assert_eq!((one.sum_of_costs, one.lower_bound), (154, 154));
    assert_eq!((two.sum_of_costs, two.lower_bound, &two.paths), (154, 154, &one.paths));
}
