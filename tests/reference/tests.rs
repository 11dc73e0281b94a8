//! Tests of the reference itself: known optima of hand-made instances, the plan
//! checker, the writers, the generator, and the searches against brute force.

use super::tiny::check_tiny;
use super::*;

/// Asserts SoC and makespan optima under `m`, and that the plan is valid and optimal.
fn expect(t: &Tiny, m: Model, soc: Option<u64>, makespan: Option<u64>) {
    assert_eq!(optimal_soc(t, m), soc, "SoC under {m:?} of {t:?}");
    assert_eq!(optimal_makespan(t, m), makespan, "makespan under {m:?} of {t:?}");
    let plan = optimal_soc_plan(t, m);
    assert_eq!(plan.is_some(), soc.is_some());
    if let Some(plan) = plan {
        check_plan(t, m, &plan).unwrap();
        assert_eq!(Some(plan_soc(&plan)), soc, "{plan:?}");
    }
}

#[test]
fn swap_on_an_edge_is_unsolvable() {
    let t = Tiny::graph(2, &[(0, 1)], &[(0, 1), (1, 0)]);
    for m in MODELS {
        expect(&t, m, None, None);
    }
}

#[test]
fn unreachable_goal_is_unsolvable() {
    let t = Tiny::graph(4, &[(0, 1), (2, 3)], &[(0, 2), (3, 3)]);
    for m in MODELS {
        expect(&t, m, None, None);
    }
}

#[test]
fn agents_already_home_cost_nothing() {
    let t = Tiny::graph(3, &[(0, 1), (1, 2)], &[(0, 0), (2, 2)]);
    for m in MODELS {
        expect(&t, m, Some(0), Some(0));
        assert_eq!(optimal_soc_plan(&t, m).unwrap(), vec![vec![0], vec![2]]);
    }
}

/// Path 0-1-2 with pocket 3 at 1; agents swap ends 0 and 2.
/// Standard: one agent ducks 1, 3, 1 (4 moves), the other waits one step while the
/// ducker leaves 1 (it can't pass straight through: that would swap). 4 + 3 = 7;
/// the ducker's 4 moves bound the makespan.
/// Pebble: the ducker D enters 3 at t3 >= 2; the other enters 1 at >= t3 + 1 and
/// leaves at >= t3 + 2; D re-enters 1 at >= t3 + 3 and is home at >= t3 + 4 >= 6,
/// the other at >= t3 + 2 >= 4: SoC 10, makespan 6.
#[test]
fn swap_through_a_side_pocket() {
    let t = Tiny::graph(4, &[(0, 1), (1, 2), (1, 3)], &[(0, 2), (2, 0)]);
    expect(&t, Model::Standard, Some(7), Some(4));
    expect(&t, Model::Pebble, Some(10), Some(6));
}

/// Triangle, everybody one step clockwise: a rotation. Pebble: no vertex is ever
/// empty, so nobody can move.
#[test]
fn rotation_on_a_triangle() {
    let t = Tiny::graph(3, &[(0, 1), (1, 2), (2, 0)], &[(0, 1), (1, 2), (2, 0)]);
    expect(&t, Model::Standard, Some(3), Some(1));
    expect(&t, Model::Pebble, None, None);
}

/// 4-cycle, three agents one step forward into the free vertex. Pebble must
/// move them one after the other: 1 + 2 + 3.
#[test]
fn train_on_a_square() {
    let t = Tiny::graph(4, &[(0, 1), (1, 2), (2, 3), (3, 0)], &[(0, 1), (1, 2), (2, 3)]);
    expect(&t, Model::Standard, Some(3), Some(1));
    expect(&t, Model::Pebble, Some(6), Some(3));
}

/// Path 0-1-2: a 0->1 follows b 1->2.
#[test]
fn following_on_a_line() {
    let t = Tiny::graph(3, &[(0, 1), (1, 2)], &[(0, 1), (1, 2)]);
    expect(&t, Model::Standard, Some(2), Some(1));
    expect(&t, Model::Pebble, Some(3), Some(2));
}

/// Corridor 0-1-2-3 with pocket 4 at 2. b starts on its goal 2 and must step into
/// the pocket to let a (0 -> 3) pass, so b costs its return time, not 0.
/// Standard: a at 2 at t2; b leaves at t2 (a follows) and returns at t3 (b follows
/// a): 3 + 3. Pebble: b may re-enter 2 only one step after a left it at t3: 3 + 4.
#[test]
fn agent_leaves_its_goal_to_let_another_pass() {
    let t = Tiny::graph(5, &[(0, 1), (1, 2), (2, 3), (2, 4)], &[(0, 3), (2, 2)]);
    expect(&t, Model::Standard, Some(6), Some(3));
    expect(&t, Model::Pebble, Some(7), Some(4));
    let plan = optimal_soc_plan(&t, Model::Standard).unwrap();
    assert_eq!(plan[1][3], 2);
    assert_ne!(plan[1][2], 2, "b is out of a's way at t2: {plan:?}");
}

/// Path 0-1-2-3, a: 1 -> 2, b: 0 -> 3: b would have to pass a on a path.
#[test]
fn agents_cannot_pass_on_a_path() {
    let t = Tiny::graph(4, &[(0, 1), (1, 2), (2, 3)], &[(1, 2), (0, 3)]);
    for m in MODELS {
        expect(&t, m, None, None);
    }
}

/// Star with centre 0 and leaves 1, 2, 3: a: 1 -> 0, b: 2 -> 3 crosses a's goal.
/// a can't arrive for good before b has passed (b is at 0 at t >= 1).
/// Standard: b 0 at t1, 3 at t2; a follows into 0 at t2: 2 + 2.
/// Pebble: a may enter 0 only at t3, after it was empty at t2: 3 + 2.
#[test]
fn crossing_anothers_goal() {
    let t = Tiny::graph(4, &[(0, 1), (0, 2), (0, 3)], &[(1, 0), (2, 3)]);
    expect(&t, Model::Standard, Some(4), Some(2));
    expect(&t, Model::Pebble, Some(5), Some(3));
}

#[test]
fn path_cost_is_the_last_arrival() {
    assert_eq!(path_cost(&[4]), 0);
    assert_eq!(path_cost(&[4, 4, 4]), 0);
    assert_eq!(path_cost(&[4, 5, 4, 4]), 2);
    assert_eq!(path_cost(&[1, 4, 5, 4]), 3);
    assert_eq!(plan_soc(&[vec![1, 4, 5, 4], vec![2, 2, 2, 2]]), 3);
    assert_eq!(plan_makespan(&[vec![1, 4, 4, 4], vec![3, 2, 0, 0]]), 2);
}

#[test]
fn checker_rejects_each_conflict() {
    let line = Tiny::graph(3, &[(0, 1), (1, 2)], &[(0, 1), (1, 2)]);
    let follow = [vec![0, 1], vec![1, 2]];
    assert!(check_plan(&line, Model::Standard, &follow).is_ok());
    assert!(check_plan(&line, Model::Pebble, &follow).unwrap_err().contains("occupied"));
    let swap = Tiny::graph(3, &[(0, 1), (1, 2)], &[(0, 1), (1, 0)]);
    assert!(check_plan(&swap, Model::Standard, &[vec![0, 1], vec![1, 0]]).unwrap_err().contains("swap"));
    let meet = Tiny::graph(3, &[(0, 1), (1, 2)], &[(0, 1), (2, 2)]);
    let collide = [vec![0, 1, 1], vec![2, 1, 2]];
    assert!(check_plan(&meet, Model::Standard, &collide).unwrap_err().contains("both at 1"));
    assert!(check_plan(&meet, Model::Standard, &[vec![0, 2], vec![2, 2]]).is_err(), "jump");
    assert!(check_plan(&meet, Model::Standard, &[vec![0, 0], vec![2, 2]]).is_err(), "not at goal");
    assert!(check_plan(&meet, Model::Standard, &[vec![0, 1], vec![2]]).is_err(), "ragged");
}

#[test]
fn grid_numbering_edges_and_writers() {
    // . . @
    // . . .
    let t = Tiny::from_rows(&["..@", "..."], &[((0, 0), (2, 1)), ((1, 1), (0, 0))]);
    assert_eq!(t.n, 5);
    assert_eq!(t.edges, vec![(0, 1), (0, 2), (1, 3), (2, 3), (3, 4)]);
    assert_eq!((t.starts.clone(), t.goals.clone()), (vec![0, 3], vec![4, 0]));
    assert_eq!(t.cell_of(4), Some((2, 1)));
    assert_eq!(t.vertex_at(2, 0), None);
    let (map, scen) = to_movingai(&t).unwrap();
    assert_eq!(map, "type octile\nheight 2\nwidth 3\nmap\n..@\n...\n");
    assert_eq!(scen, "version 1\n0\ttiny.map\t3\t2\t0\t0\t2\t1\t0\n0\ttiny.map\t3\t2\t1\t1\t0\t0\t0\n");
    assert_eq!(
        to_json(&t),
        r#"{"vertices":5,"edges":[[0,1],[0,2],[1,3],[2,3],[3,4]],"agents":[{"start":0,"goal":4},{"start":3,"goal":0}]}"#
    );
    assert_eq!(to_movingai(&Tiny::graph(2, &[(0, 1)], &[(0, 1)])), None);
}

#[test]
fn random_instances_are_deterministic_and_well_formed() {
    let a: Vec<String> = random_instances(7, 300).iter().map(to_json).collect();
    let b: Vec<String> = random_instances(7, 300).iter().map(to_json).collect();
    assert_eq!(a, b);
    assert_ne!(a, random_instances(8, 300).iter().map(to_json).collect::<Vec<_>>());
    let list = random_instances(7, 300);
    for t in &list {
        check_tiny(t);
        let k = t.agents();
        assert!((2..=4).contains(&k) && t.n > k);
        assert!((t.n + 1).pow(k as u32) <= MAX_JOINT_STATES);
        if let Some((w, h, passable)) = &t.grid {
            assert!((2..=4).contains(w) && (2..=4).contains(h));
            // Edges are exactly the pairs of passable cells at Manhattan distance 1.
            let cells: Vec<(usize, usize)> = (0..t.n).map(|v| t.cell_of(v).unwrap()).collect();
            assert_eq!(cells.len(), passable.iter().filter(|&&p| p).count());
            let mut expected = Vec::new();
            for u in 0..t.n {
                for v in u + 1..t.n {
                    let (a, b) = (cells[u], cells[v]);
                    if a.0.abs_diff(b.0) + a.1.abs_diff(b.1) == 1 {
                        expected.push((u, v));
                    }
                }
            }
            let mut edges = t.edges.clone();
            edges.sort_unstable();
            assert_eq!(edges, expected);
        } else {
            assert!((4..=8).contains(&t.n));
        }
    }
    // The mix has every kind of instance.
    assert!(list.iter().any(|t| t.grid.is_some()) && list.iter().any(|t| t.grid.is_none()));
    for k in 2..=4 {
        assert!(list.iter().any(|t| t.agents() == k), "no instance with {k} agents");
    }
}

/// Brute force straight from the definitions, sharing nothing with the searches:
/// the cheapest SoC (by [`plan_soc`]) over all plans of exactly `horizon` steps
/// accepted by [`check_step`], among those costing at most `limit`. Depth-first
/// over joint trajectories, pruned by a lower bound on each agent's final arrival.
fn brute_force_soc(t: &Tiny, m: Model, horizon: usize, limit: u64) -> Option<u64> {
    let dist: Vec<Vec<Option<u64>>> = (0..t.n).map(|v| distances(t, v)).collect();
    let mut plan: Vec<Vec<usize>> = t.starts.iter().map(|&s| vec![s]).collect();
    let mut best = None;
    brute_force_dfs(t, m, horizon, limit, &dist, &mut plan, &mut best);
    best
}

fn brute_force_dfs(
    t: &Tiny,
    m: Model,
    horizon: usize,
    limit: u64,
    dist: &[Vec<Option<u64>>],
    plan: &mut Vec<Vec<usize>>,
    best: &mut Option<u64>,
) {
    let now = plan[0].len() - 1;
    // An agent at its goal costs at least its last arrival so far, any other one
    // at least now plus its distance to the goal.
    let mut bound = 0;
    for (i, path) in plan.iter().enumerate() {
        let here = *path.last().unwrap();
        bound += if here == t.goals[i] {
            path_cost(path)
        } else {
            match dist[here][t.goals[i]] {
                Some(d) if now as u64 + d <= horizon as u64 => now as u64 + d,
                _ => return,
            }
        };
    }
    if bound > best.map_or(limit, |b| b.min(limit)) {
        return;
    }
    if now == horizon {
        // All agents are at their goals here (the bound said so).
        check_plan(t, m, plan).unwrap();
        *best = Some(plan_soc(plan));
        return;
    }
    let before: Vec<usize> = plan.iter().map(|p| *p.last().unwrap()).collect();
    // Every combination of "wait or any neighbour" per agent, filtered by check_step.
    let options: Vec<Vec<usize>> = before
        .iter()
        .map(|&u| {
            (0..t.n).filter(|&v| v == u || t.edges.contains(&(u, v)) || t.edges.contains(&(v, u))).collect()
        })
        .collect();
    let mut choice = vec![0; before.len()];
    loop {
        let after: Vec<usize> = choice.iter().zip(&options).map(|(&c, o)| o[c]).collect();
        if check_step(t, m, &before, &after).is_ok() {
            for (path, &v) in plan.iter_mut().zip(&after) {
                path.push(v);
            }
            brute_force_dfs(t, m, horizon, limit, dist, plan, best);
            for path in plan.iter_mut() {
                path.pop();
            }
        }
        // Next combination, like an odometer.
        let mut i = 0;
        while i < choice.len() && choice[i] + 1 == options[i].len() {
            choice[i] = 0;
            i += 1;
        }
        if i == choice.len() {
            break;
        }
        choice[i] += 1;
    }
}

/// On small random instances the Dijkstra optimum is exactly the brute-force
/// optimum: a plan of that cost exists and none cheaper. Plans costing `S` have a
/// makespan of at most `S`, so searching horizon `S` (longer plans padded by
/// waiting at the goals) covers them all.
#[test]
fn soc_matches_brute_force_on_small_instances() {
    let mut checked = 0;
    for t in random_instances(99, 400).into_iter().filter(|t| t.agents() <= 3 && t.n <= 6) {
        for m in MODELS {
            let Some(soc) = optimal_soc(&t, m) else { continue };
            if soc > 9 {
                continue;
            }
            assert_eq!(brute_force_soc(&t, m, soc as usize, soc), Some(soc), "{m:?} {t:?}");
            let makespan = optimal_makespan(&t, m).unwrap() as usize;
            if makespan > 0 {
                assert_eq!(brute_force_soc(&t, m, makespan - 1, u64::MAX), None, "{m:?} {t:?}");
            }
            checked += 1;
        }
    }
    eprintln!("reference: {checked} optima checked by brute force");
    assert!(checked > 100, "{checked}");
}

/// The consistency properties of the optima on random instances.
#[test]
fn optima_are_consistent_on_random_instances() {
    let (mut unsolvable, mut pebble_only_harder, mut pebble_unsolvable) = (0, 0, 0);
    for t in random_instances(2024, 200) {
        let lower: Option<Vec<u64>> =
            (0..t.agents()).map(|i| distances(&t, t.starts[i])[t.goals[i]]).collect();
        let mut socs = Vec::new();
        for m in MODELS {
            let soc = optimal_soc(&t, m);
            let makespan = optimal_makespan(&t, m);
            let plan = optimal_soc_plan(&t, m);
            socs.push(soc);
            assert_eq!(soc.is_some(), makespan.is_some(), "{m:?} {t:?}");
            assert_eq!(soc.is_some(), plan.is_some(), "{m:?} {t:?}");
            let (Some(soc), Some(makespan), Some(plan)) = (soc, makespan, plan) else {
                continue;
            };
            check_plan(&t, m, &plan).unwrap_or_else(|e| panic!("{m:?} {t:?} {plan:?}: {e}"));
            assert_eq!(plan_soc(&plan), soc, "{m:?} {t:?} {plan:?}");
            assert_eq!(plan_makespan(&plan), plan[0].len() as u64 - 1, "horizon is the plan's makespan");
            assert!(makespan <= plan_makespan(&plan), "{m:?} {t:?}");
            let lower = lower.as_ref().expect("solvable implies every goal reachable");
            assert!(soc >= lower.iter().sum::<u64>(), "{m:?} {t:?}");
            assert!(makespan >= *lower.iter().max().unwrap(), "{m:?} {t:?}");
        }
        // Pebble forbids more than standard.
        match (socs[0], socs[1]) {
            (None, None) => unsolvable += 1,
            (Some(_), None) => pebble_unsolvable += 1,
            (Some(s), Some(p)) => {
                assert!(p >= s, "{t:?}");
                pebble_only_harder += usize::from(p > s);
            }
            (None, Some(_)) => panic!("pebble solvable but standard not: {t:?}"),
        }
    }
    assert!(unsolvable > 0 && pebble_only_harder > 0, "{unsolvable} {pebble_only_harder}");
    eprintln!(
        "reference: {unsolvable} unsolvable, {pebble_unsolvable} pebble-only unsolvable, \
         {pebble_only_harder} costlier in pebble"
    );
}
