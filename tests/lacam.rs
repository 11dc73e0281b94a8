//! lacam: the constructive planner (LaCAM with PIBT). Every plan goes through the
//! independent validator; Unsolvable answers are checked against the exhaustive reference
//! solver where it can run, and on instances known to be impossible.

use crate::engine::load_tiny;
use crate::reference::{self as r, MODELS};
use crate::util::fixture;
use mapf_sat::distances::Distances;
use mapf_sat::instance::{movingai, Origin};
use mapf_sat::search::planner::lacam::{solve, Found};
use mapf_sat::{Agent, Graph, Instance, Model, Plan};
use std::time::{Duration, Instant};

fn lib_model(m: r::Model) -> Model {
    match m {
        r::Model::Standard => Model::Standard,
        r::Model::Pebble => Model::Pebble,
    }
}

/// Runs the planner with a generous limit; a run that hits it is a bug.
fn run(instance: &Instance, model: Model, seed: u64) -> Found {
    let dist = Distances::new(instance).expect("goals reachable");
    let deadline = Instant::now() + Duration::from_secs(30);
    let found = solve(instance, &dist, model, seed, &|| Instant::now() > deadline);
    assert_ne!(found, Found::Stopped, "the planner hit its 30 s limit");
    found
}

/// Asserts that `found` is a plan the validator accepts, with a sum of costs >= xi0.
fn assert_valid(instance: &Instance, model: Model, found: Found, what: &str) {
    let Found::Plan(paths) = found else { panic!("{what}: no plan: {found:?}") };
    assert_eq!(paths.len(), instance.agents.len(), "{what}");
    for (p, a) in paths.iter().zip(&instance.agents) {
        assert_eq!(p.first(), Some(&a.start), "{what}: path starts elsewhere");
        assert_eq!(p.last(), Some(&a.goal), "{what}: path ends elsewhere");
        assert!(p.len() == 1 || p[p.len() - 2] != a.goal, "{what}: trailing goal steps kept");
    }
    let report = mapf_sat::validate::check(instance, &Plan::new(paths), model)
        .unwrap_or_else(|v| panic!("{what}: invalid plan: {v}"));
    let xi0 = Distances::new(instance).expect("reachable").xi0();
    assert!(report.sum_of_costs >= xi0, "{what}: cost {} below xi0 {xi0}", report.sum_of_costs);
}

fn memory(graph: Graph, agents: &[(u32, u32)]) -> Instance {
    Instance {
        graph,
        agents: agents.iter().map(|&(start, goal)| Agent { start, goal }).collect(),
        origin: Origin::Memory,
    }
}

/// A small seeded generator, independent of the planner's.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }

    /// `k` distinct values below `n`, in random order.
    fn distinct(&mut self, n: usize, k: usize) -> Vec<u32> {
        let mut all: Vec<u32> = (0..n as u32).collect();
        for i in 0..k {
            let j = i + self.below(n - i);
            all.swap(i, j);
        }
        all.truncate(k);
        all
    }
}

/// A random grid with some obstacles and `k` agents whose starts and goals are distinct
/// cells of one component (so every goal is reachable); `None` when that component is
/// smaller than `k`.
fn random_grid(rng: &mut Rng, width: u32, height: u32, blocked_percent: usize, k: usize) -> Option<Instance> {
    let passable: Vec<bool> = (0..width * height).map(|_| rng.below(100) >= blocked_percent).collect();
    let graph = Graph::grid(width, height, passable);
    let n = graph.num_vertices();
    if n == 0 {
        return None;
    }
    let root = rng.below(n) as u32;
    let d = mapf_sat::distances::bfs(&graph, root);
    let component: Vec<u32> =
        (0..n as u32).filter(|&v| d[v as usize] != mapf_sat::distances::UNREACHABLE).collect();
    if component.len() < k {
        return None;
    }
    let starts = rng.distinct(component.len(), k);
    let goals = rng.distinct(component.len(), k);
    let agents: Vec<(u32, u32)> =
        starts.iter().zip(&goals).map(|(&s, &g)| (component[s as usize], component[g as usize])).collect();
    Some(memory(graph, &agents))
}

#[test]
fn fixtures_are_solved_with_valid_plans_on_both_models() {
    for (scen, ks) in [
        ("empty-8-8-random-1.scen", &[1, 8, 16, 32][..]),
        ("pillar-4-3.scen", &[1, 2][..]),
        ("random-32-32-10-random-1.scen", &[1, 50, 200, 400][..]),
    ] {
        for &k in ks {
            let instance = movingai::load(None, &fixture(scen), Some(k)).expect("fixture");
            for model in [Model::Standard, Model::Pebble] {
                for seed in 0..2 {
                    let found = run(&instance, model, seed);
                    assert_valid(&instance, model, found, &format!("{scen} K={k} {model:?} seed {seed}"));
                }
            }
        }
    }
}

#[test]
fn answers_agree_with_the_exhaustive_reference() {
    let mut unsolvable = 0;
    for (i, t) in r::random_instances(17, 300).iter().enumerate() {
        let instance = load_tiny(t);
        if Distances::new(&instance).is_err() {
            continue;
        }
        for m in MODELS {
            let model = lib_model(m);
            let found = run(&instance, model, i as u64);
            let what = format!("reference instance {i} {model:?}: {t:?}");
            match r::optimal_makespan(t, m) {
                Some(_) => assert_valid(&instance, model, found, &what),
                None => {
                    assert_eq!(found, Found::Unsolvable, "{what}");
                    unsolvable += 1;
                }
            }
        }
    }
    // The sample must exercise the proof of unsolvability too.
    assert!(unsolvable > 0);
}

#[test]
fn random_grids_give_valid_plans_on_both_models() {
    let mut rng = Rng(2026);
    let (mut solved, mut unsolvable) = (0, 0);
    while solved < 120 {
        let (w, h) = (3 + rng.below(10) as u32, 3 + rng.below(10) as u32);
        let k = 1 + rng.below(((w * h) / 3) as usize);
        let blocked = rng.below(25);
        let Some(instance) = random_grid(&mut rng, w, h, blocked, k) else { continue };
        for model in [Model::Standard, Model::Pebble] {
            let what = format!("{w}x{h} grid, {k} agents, {model:?}: {:?}", instance.agents);
            match run(&instance, model, rng.next()) {
                // Narrow random grids can be impossible; whether such proofs are right is
                // checked against the reference above, here they must stay rare.
                Found::Unsolvable => unsolvable += 1,
                found => assert_valid(&instance, model, found, &what),
            }
        }
        solved += 1;
    }
    assert!(unsolvable <= 24, "{unsolvable} of 240 runs unsolvable");
}

#[test]
fn swapping_in_a_two_cell_corridor_is_unsolvable() {
    let corridor = memory(Graph::grid(2, 1, vec![true, true]), &[(0, 1), (1, 0)]);
    for model in [Model::Standard, Model::Pebble] {
        let started = Instant::now();
        assert_eq!(run(&corridor, model, 0), Found::Unsolvable, "{model:?}");
        assert!(started.elapsed() < Duration::from_secs(1));
    }
}

#[test]
fn reordering_three_agents_on_a_path_is_unsolvable() {
    let path = || Graph::explicit(3, &[(0, 1), (1, 2)]);
    for agents in [[(0, 2), (1, 1), (2, 0)], [(0, 1), (1, 0), (2, 2)], [(0, 1), (1, 2), (2, 0)]] {
        let instance = memory(path(), &agents);
        for model in [Model::Standard, Model::Pebble] {
            assert_eq!(run(&instance, model, 3), Found::Unsolvable, "{agents:?} {model:?}");
        }
    }
}

#[test]
fn crowded_empty_grids_are_solved() {
    let mut rng = Rng(8);
    for (side, k) in [(8, 40), (8, 48), (8, 56), (16, 180), (32, 500)] {
        for _ in 0..3 {
            let Some(instance) = random_grid(&mut rng, side, side, 0, k) else { unreachable!("empty grid") };
            for model in [Model::Standard, Model::Pebble] {
                let found = run(&instance, model, rng.next());
                assert_valid(&instance, model, found, &format!("{side}x{side} K={k} {model:?}"));
            }
        }
    }
}

#[test]
fn corner_cases_single_agents_and_agents_at_their_goals() {
    let grid = || Graph::grid(3, 3, vec![true; 9]);
    // Everyone at its goal already: one-vertex paths, no search.
    let resting = memory(grid(), &[(0, 0), (4, 4)]);
    assert_eq!(run(&resting, Model::Standard, 0), Found::Plan(vec![vec![0], vec![4]]));
    // One agent.
    let single = memory(grid(), &[(0, 8)]);
    for model in [Model::Standard, Model::Pebble] {
        let found = run(&single, model, 0);
        assert_valid(&single, model, found.clone(), "single");
        let Found::Plan(paths) = found else { unreachable!() };
        assert_eq!(paths[0].len(), 5, "a lone agent takes a shortest path");
    }
    // An agent resting on the way of another must step aside and come back.
    let blocker = memory(Graph::explicit(4, &[(0, 1), (1, 2), (1, 3)]), &[(0, 2), (1, 1)]);
    for model in [Model::Standard, Model::Pebble] {
        let found = run(&blocker, model, 0);
        assert_valid(&blocker, model, found, &format!("blocker {model:?}"));
    }
}

#[test]
fn stop_is_obeyed_and_seeds_reproduce() {
    let instance =
        movingai::load(None, &fixture("random-32-32-10-random-1.scen"), Some(200)).expect("fixture");
    let dist = Distances::new(&instance).expect("reachable");
    assert_eq!(solve(&instance, &dist, Model::Standard, 0, &|| true), Found::Stopped);
    let a = solve(&instance, &dist, Model::Standard, 5, &|| false);
    let b = solve(&instance, &dist, Model::Standard, 5, &|| false);
    assert_eq!(a, b);
}

#[test]
fn anytime_plans_on_random_crowded_grids_are_valid_and_above_their_bound() {
    // The whole incumbent loop (first plan, the replan of every agent by safe-interval
    // A*, neighbourhood and formula repairs) on grids crowded enough that replans
    // fail and wait: every plan it returns or stops with is valid and costs at least
    // the bound proved beside it.
    let mut rng = Rng(2027);
    let mut runs = 0;
    while runs < 40 {
        let (w, h) = (4 + rng.below(8) as u32, 4 + rng.below(8) as u32);
        let k = 2 + rng.below(((w * h) / 3) as usize);
        let blocked = rng.below(20);
        let Some(instance) = random_grid(&mut rng, w, h, blocked, k) else { continue };
        let model = if runs % 2 == 0 { Model::Standard } else { Model::Pebble };
        let config = mapf_sat::search::Config {
            anytime: true,
            timeout: Some(Duration::from_millis(300)),
            jobs: 2,
            ..crate::engine::config(mapf_sat::algorithm::Algorithm::Optimal, model, Default::default())
        };
        let what = format!("{w}x{h} grid, {k} agents, {model:?}: {:?}", instance.agents);
        let (paths, cost, lower) =
            match mapf_sat::search::run(&instance, &config, &mut mapf_sat::Embedded::new(), |_| {}) {
                Ok(o) => (o.paths, o.sum_of_costs, o.lower_bound),
                Err(mapf_sat::search::Error::Stopped(p)) => match p.best {
                    Some((paths, cost, _)) => (paths, cost, p.lower_bound),
                    None => continue,
                },
                Err(mapf_sat::search::Error::Unsolvable(_)) => continue,
                Err(e) => panic!("{what}: {e}"),
            };
        let report = mapf_sat::validate::check(&instance, &Plan::new(paths), model)
            .unwrap_or_else(|v| panic!("{what}: invalid plan: {v}"));
        assert_eq!(report.sum_of_costs, cost, "{what}");
        assert!(cost >= lower, "{what}: cost {cost} below its bound {lower}");
        runs += 1;
    }
}
