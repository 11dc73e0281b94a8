//! The validator's unit tests: valid plans, each violation by name, which comes first,
//! off-graph positions, the conflicts listing, claims, and JSON graphs.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use super::collisions::conflicts;
use super::{check, check_file};
use crate::graph::Vertex;
use crate::instance::{json, movingai, Instance};
use crate::model::Model;
use crate::plan::file::PlanFile;
use crate::plan::{Algorithm, Claims, Plan, Status};

/// . . . .
/// . @ . .
/// . . . .
const MAP: &str = "type octile\nheight 3\nwidth 4\nmap\n....\n.@..\n....\n";

type Cell = (u32, u32);

fn grid(agents: &[(Cell, Cell)]) -> Instance {
    let mut scen = String::from("version 1\n");
    for ((sx, sy), (gx, gy)) in agents {
        scen.push_str(&format!("0\tm.map\t4\t3\t{sx}\t{sy}\t{gx}\t{gy}\t0\n"));
    }
    movingai::from_text(MAP, "m.map", &scen, "s.scen", None).unwrap()
}

fn plan(inst: &Instance, cells: &[&[Cell]]) -> Plan {
    let v = |&(x, y): &Cell| inst.graph.vertex_at(x, y).unwrap();
    Plan::new(cells.iter().map(|p| p.iter().map(v).collect()).collect())
}

fn verdict(inst: &Instance, p: &Plan, model: Model) -> String {
    match check(inst, p, model) {
        Ok(r) => format!("valid: {r}"),
        Err(v) => format!("invalid: {v}"),
    }
}

#[test]
fn a_plan_with_waits_and_goal_stays_is_valid() {
    let inst = grid(&[((0, 0), (3, 0)), ((0, 2), (0, 1))]);
    let p = plan(&inst, &[&[(0, 0), (1, 0), (2, 0), (3, 0)], &[(0, 2), (0, 2), (0, 1), (0, 1)]]);
    assert_eq!(verdict(&inst, &p, Model::Pebble), "valid: 2 agents, sum of costs 5, makespan 3");
}

#[test]
fn following_is_valid_in_standard_and_invalid_in_pebble() {
    // Agent 1 follows agent 0 along the top row.
    let inst = grid(&[((1, 0), (3, 0)), ((0, 0), (2, 0))]);
    let p = plan(&inst, &[&[(1, 0), (2, 0), (3, 0)], &[(0, 0), (1, 0), (2, 0)]]);
    assert_eq!(verdict(&inst, &p, Model::Standard), "valid: 2 agents, sum of costs 4, makespan 2");
    assert_eq!(
        verdict(&inst, &p, Model::Pebble),
        "invalid: following: agent 1 enters (1,0) at t=1, which agent 0 occupied at t=0"
    );
}

#[test]
fn rotations_are_standard_only() {
    // Four agents rotate around the 2x2 block at the right end.
    let inst = grid(&[((2, 0), (3, 0)), ((3, 0), (3, 1)), ((3, 1), (2, 1)), ((2, 1), (2, 0))]);
    let p = plan(&inst, &[&[(2, 0), (3, 0)], &[(3, 0), (3, 1)], &[(3, 1), (2, 1)], &[(2, 1), (2, 0)]]);
    assert_eq!(verdict(&inst, &p, Model::Standard), "valid: 4 agents, sum of costs 4, makespan 1");
    assert!(verdict(&inst, &p, Model::Pebble).starts_with("invalid: following: agent 0 enters (3,0) at t=1"));
}

#[test]
fn each_violation_is_named() {
    let two = grid(&[((0, 0), (2, 0)), ((2, 0), (0, 0))]);
    let cases: [(Plan, &str); 8] = [
        (
            plan(&two, &[&[(0, 0), (1, 0), (2, 0)]]),
            "agent count: the plan has 1 path(s), but the instance has 2 agent(s)",
        ),
        (Plan::new(vec![vec![], vec![2]]), "empty path: agent 0 has no position at t=0"),
        (
            plan(&two, &[&[(1, 0), (2, 0)], &[(2, 0), (1, 0), (0, 0)]]),
            "wrong start: agent 0 is at (1,0) at t=0, but its start is (0,0)",
        ),
        (
            plan(&two, &[&[(0, 0), (2, 0)], &[(2, 0), (2, 1), (1, 2)]]),
            "non-adjacent move: agent 0 moves from (0,0) at t=0 to (2,0) at t=1",
        ),
        (
            plan(&two, &[&[(0, 0), (1, 0), (2, 0)], &[(2, 0), (1, 0), (0, 0)]]),
            "vertex conflict: agents 0 and 1 both at (1,0) at t=1",
        ),
        (
            plan(&two, &[&[(0, 0), (1, 0), (2, 0)], &[(2, 0), (2, 0), (1, 0), (0, 0)]]),
            "swap conflict: agents 0 and 1 swap (1,0) and (2,0) between t=1 and t=2",
        ),
        (
            plan(&two, &[&[(0, 0), (1, 0), (2, 0)], &[(2, 0), (2, 1), (2, 2)]]),
            "wrong goal: agent 1 ends at (2,2) at t=2, but its goal is (0,0)",
        ),
        (
            Plan::new(vec![vec![0, 99], vec![2]]),
            "no such vertex: agent 0 is at vertex 99 at t=1, but the graph has vertices 0..11",
        ),
    ];
    for (p, want) in cases {
        assert_eq!(check(&two, &p, Model::Standard).unwrap_err().to_string(), want);
    }
}

#[test]
fn the_earliest_violation_wins() {
    // Both agents miss their goals (checked at the end) and meet at (3,1) at t=4: the
    // conflict comes first; a jump by agent 1 at t=1 comes before both.
    let inst = grid(&[((0, 0), (3, 0)), ((0, 2), (3, 2))]);
    let p =
        plan(&inst, &[&[(0, 0), (1, 0), (2, 0), (3, 0), (3, 1)], &[(0, 2), (1, 2), (2, 2), (3, 2), (3, 1)]]);
    assert_eq!(
        check(&inst, &p, Model::Standard).unwrap_err().to_string(),
        "vertex conflict: agents 0 and 1 both at (3,1) at t=4"
    );
    let p = plan(&inst, &[&[(0, 0), (1, 0), (2, 0), (3, 0), (3, 1)], &[(0, 2), (2, 2), (3, 2), (3, 1)]]);
    assert_eq!(
        check(&inst, &p, Model::Standard).unwrap_err().to_string(),
        "non-adjacent move: agent 1 moves from (0,2) at t=0 to (2,2) at t=1"
    );
}

#[test]
fn off_graph_positions_wait_for_earlier_violations() {
    let inst = grid(&[((0, 0), (2, 0)), ((2, 0), (0, 0))]);
    let cases = [
        (
            r#"{"agents":[{"path":[[0,0],[1,0],[1,1]]},{"path":[[2,0],[2,1],[1,1]]}]}"#,
            "blocked cell: agent 0 is at (1,1) at t=2, a blocked cell",
        ),
        (
            r#"{"agents":[{"path":[[0,0],[1,0],[1,1]]},{"path":[[2,0],[1,0]]}]}"#,
            "vertex conflict: agents 0 and 1 both at (1,0) at t=1",
        ),
    ];
    for (text, want) in cases {
        let file =
            crate::plan::read(text, "p.json", &inst, crate::plan::Format::Json).unwrap().only().unwrap();
        assert_eq!(check_file(&inst, &file, Model::Standard).unwrap_err().to_string(), want, "{text}");
    }
}

#[test]
fn conflicts_lists_every_collision_in_time_order() {
    // Agents 0 and 1 meet at (1,0) at t=1 and go back; agents 2 and 3 swap on the
    // bottom row between t=1 and t=2.
    let inst = grid(&[((0, 0), (0, 0)), ((2, 0), (3, 0)), ((0, 2), (1, 2)), ((1, 2), (0, 2))]);
    let p = plan(
        &inst,
        &[
            &[(0, 0), (1, 0), (0, 0)],
            &[(2, 0), (1, 0), (2, 0), (3, 0)],
            &[(0, 2), (0, 2), (1, 2)],
            &[(1, 2), (1, 2), (0, 2)],
        ],
    );
    let file = PlanFile { plan: p, off_graph: None, line: None };
    let found: Vec<(usize, Vec<Vertex>, String)> = conflicts(&inst, &file, Model::Standard)
        .into_iter()
        .map(|c| (c.time, c.vertices, c.violation.to_string()))
        .collect();
    let v = |x, y| inst.graph.vertex_at(x, y).unwrap();
    assert_eq!(
        found,
        [
            (1, vec![v(1, 0)], "vertex conflict: agents 0 and 1 both at (1,0) at t=1".to_owned()),
            (
                2,
                vec![v(0, 2), v(1, 2)],
                "swap conflict: agents 2 and 3 swap (0,2) and (1,2) between t=1 and t=2".to_owned()
            ),
        ]
    );
    // The first is check's verdict.
    assert_eq!(check_file(&inst, &file, Model::Standard).unwrap_err().to_string(), found[0].2);
    // Three on one vertex: two conflicts, each with the first; and agent 3 follows agent
    // 0 into (2,0), which only pebble forbids.
    let inst = grid(&[((2, 0), (2, 1)), ((3, 1), (3, 2)), ((2, 2), (1, 2)), ((3, 0), (2, 0))]);
    let p = plan(&inst, &[&[(2, 0), (2, 1)], &[(3, 1), (2, 1)], &[(2, 2), (2, 1)], &[(3, 0), (2, 0)]]);
    let file = PlanFile { plan: p, off_graph: None, line: None };
    let said = |model| -> Vec<String> {
        conflicts(&inst, &file, model).iter().map(|c| c.violation.to_string()).collect()
    };
    let both = [
        "vertex conflict: agents 0 and 1 both at (2,1) at t=1",
        "vertex conflict: agents 0 and 2 both at (2,1) at t=1",
    ];
    assert_eq!(said(Model::Standard), both);
    assert_eq!(said(Model::Pebble)[..2], both);
    assert_eq!(
        said(Model::Pebble)[2],
        "following: agent 3 enters (2,0) at t=1, which agent 0 occupied at t=0"
    );
}

#[test]
fn claims_are_checked_after_the_paths() {
    let inst = grid(&[((0, 0), (3, 0)), ((0, 2), (3, 2))]);
    let mut p = plan(&inst, &[&[(0, 0), (1, 0), (2, 0), (3, 0)], &[(0, 2), (0, 2), (1, 2), (2, 2), (3, 2)]]);
    let claims = |soc, makespan, lb, algorithm, eps: Option<&str>| Claims {
        sum_of_costs: soc,
        makespan,
        lower_bound: lb,
        algorithm,
        eps: eps.map(|e| e.parse().unwrap()),
        ..Claims::default()
    };
    let cases = [
        (claims(Some(7), Some(4), Some(6), Some(Algorithm::Bounded), Some("0.2")), "valid: 2 agents, sum of costs 7, makespan 4"),
        (claims(None, None, Some(7), Some(Algorithm::Optimal), None), "valid: 2 agents, sum of costs 7, makespan 4"),
        (claims(None, None, Some(4), Some(Algorithm::Makespan), None), "valid: 2 agents, sum of costs 7, makespan 4"),
        (claims(Some(6), None, None, None, None), "invalid: wrong sum of costs: the plan claims 6, but its paths cost 7"),
        (claims(None, Some(3), None, None, None), "invalid: wrong makespan: the plan claims 3, but its last agent arrives at t=4"),
        (claims(None, None, Some(8), Some(Algorithm::Unbounded), None), "invalid: lower bound above cost: the plan claims lower_bound 8, but its sum of costs is 7"),
        (claims(None, None, Some(5), Some(Algorithm::Makespan), None), "invalid: lower bound above cost: the plan claims lower_bound 5, but its makespan is 4"),
        (claims(None, None, Some(6), Some(Algorithm::Optimal), None), "invalid: not optimal: algorithm optimal claims sum of costs = lower_bound 6, but the sum of costs is 7"),
        (claims(None, None, Some(6), Some(Algorithm::Bounded), Some("0.1")), "invalid: bound violated: algorithm bounded with eps 0.1 and lower_bound 6 allows a sum of costs of at most 6, but it is 7"),
    ];
    for (c, want) in cases {
        p.claims = c;
        assert_eq!(verdict(&inst, &p, Model::Standard), want);
    }
    // A limit result claims only its lower bound, and one without a plan is no plan.
    let limit = Status::Limit { reason: "time".into() };
    p.claims =
        Claims { status: limit.clone(), ..claims(None, None, Some(6), Some(Algorithm::Optimal), None) };
    assert_eq!(verdict(&inst, &p, Model::Standard), "valid: 2 agents, sum of costs 7, makespan 4");
    p.claims.lower_bound = Some(8);
    assert!(verdict(&inst, &p, Model::Standard).starts_with("invalid: lower bound above cost"));
    p.paths.clear();
    assert_eq!(
        verdict(&inst, &p, Model::Standard),
        "invalid: no plan: the run stopped at a limit (time) before it found one"
    );
}

#[test]
fn json_graphs_move_along_listed_edges() {
    let inst =
        json::test_instance(r#"{"vertices":4,"edges":[[0,1],[1,2],[2,3]],"agents":[{"start":0,"goal":3}]}"#);
    assert_eq!(
        verdict(&inst, &Plan::new(vec![vec![0, 1, 2, 3]]), Model::Standard),
        "valid: 1 agent, sum of costs 3, makespan 3"
    );
    assert_eq!(
        verdict(&inst, &Plan::new(vec![vec![0, 1, 3]]), Model::Standard),
        "invalid: non-adjacent move: agent 0 moves from 1 at t=1 to 3 at t=2"
    );
    assert_eq!(
        verdict(&inst, &Plan::new(vec![vec![0, 7]]), Model::Standard),
        "invalid: no such vertex: agent 0 is at vertex 7 at t=1, but the graph has vertices 0..4"
    );
}
