//! The tracker's unit tests: keys from file names, rows written and read back in both
//! conventions, skipped rows, errors with their lines, and garbled input.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use super::read::{parse, NO_SOLUTION};
use super::{key, row, write, HEADER};
use crate::instance::{movingai, Instance, Origin};
use crate::plan::format::garble;
use crate::plan::{Plan, Status};
use std::path::PathBuf;

/// The 4x3 test grid with one wall, loaded as if from `m-random-3.scen`.
fn inst() -> Instance {
    let mut i = crate::plan::format::test_grid();
    i.origin =
        Origin::MovingAi { map: PathBuf::from("maps/m.map"), scen: PathBuf::from("scen/m-random-3.scen") };
    i
}

fn plan(i: &Instance) -> Plan {
    let v = |x, y| i.graph.vertex_at(x, y).unwrap();
    // Agent 1 goes round the wall's bottom: right, up is not needed; a wait too.
    Plan::new(vec![
        vec![v(0, 0), v(1, 0), v(2, 0), v(3, 0)],
        vec![v(0, 2), v(0, 2), v(1, 2), v(2, 2), v(3, 2)],
    ])
}

#[test]
fn keys_come_from_the_file_names() {
    let i = inst();
    assert_eq!(key(&i).unwrap().to_string(), "m random 3, 2 agents");
    let named = |map: &str, scen: &str| {
        let mut i = inst();
        i.origin = Origin::MovingAi { map: map.into(), scen: scen.into() };
        key(&i).map(|k| k.to_string()).map_err(|e| e.to_string())
    };
    assert_eq!(named("den520d.map", "x/den520d-even-12.scen"), Ok("den520d even 12, 2 agents".into()));
    assert_eq!(
        named("pillar-4-3.map", "fixtures/pillar-4-3.scen"),
        Err("fixtures/pillar-4-3.scen: the MAPF Tracker names instances by scen files called <map>-<even|random>-<N>.scen, but this one is \"pillar-4-3.scen\"".into())
    );
    assert_eq!(
        named("a.map", "b-random-1.scen"),
        Err("b-random-1.scen: the MAPF Tracker names instances by scen files called <map>-<even|random>-<N>.scen, and \"b-random-1.scen\" names map \"b\", but the map file is \"a.map\"".into())
    );
    assert!(named("m.map", "m-random-x.scen").is_err());
    assert!(named("m.map", "m-random-+1.scen").is_err());
    assert!(named("m.map", "m-odd-1.scen").is_err());
    let g = crate::instance::json::test_instance(
        r#"{"vertices":2,"edges":[[0,1]],"agents":[{"start":0,"goal":1}]}"#,
    );
    assert!(key(&g).unwrap_err().to_string().contains("JSON graph"));
}

#[test]
fn writes_one_quoted_motion_string_per_agent_and_reads_it_back() {
    let i = inst();
    let mut p = plan(&i);
    p.claims.lower_bound = Some(7);
    let text = write(&[row(&p, &i).unwrap()]);
    insta::assert_snapshot!(text, @r#"
    map_name,scen_type,type_id,agents,lower_cost,solution_cost,solution_plan
    m,random,3,2,7,7,"rrr
    wrrr"
    "#);
    let contents = parse(&text, "t.csv", &i).unwrap();
    assert_eq!(contents.plans.len(), 1);
    let back = &contents.plans[0];
    assert_eq!(back.plan.paths, p.paths);
    assert_eq!(
        (back.plan.claims.sum_of_costs, back.plan.claims.lower_bound, back.line),
        (Some(7), Some(7), Some(2))
    );
    assert_eq!(contents.notes, ["t.csv:2: no u or d moves: both conventions read the same"]);
}

#[test]
fn either_convention_is_read_and_named() {
    // Agent 0 from (0,0) to (0,2) passes (0,1): d d in the current convention, u u in the flipped one.
    let i = movingai::from_text(
        "type octile\nheight 3\nwidth 2\nmap\n..\n..\n..\n",
        "m.map",
        "version 1\n0\tm.map\t2\t3\t0\t0\t0\t2\t2\n",
        "s.scen",
        None,
    )
    .unwrap();
    let i = Instance { origin: Origin::MovingAi { map: "m.map".into(), scen: "m-even-1.scen".into() }, ..i };
    let v = |x, y| i.graph.vertex_at(x, y).unwrap();
    let down = vec![vec![v(0, 0), v(0, 1), v(0, 2)]];
    for (motions, note) in [
        ("dd", "motions read in the current convention ((0,0) top left, d is y+1)"),
        (
            "uu",
            "motions read in the flipped convention of older exports (d is y-1): only it reaches every goal",
        ),
        ("2d", "motions read in the current convention ((0,0) top left, d is y+1)"),
    ] {
        let text = format!("{HEADER}\nm,even,1,1,,2,{motions}\n");
        let c = parse(&text, "t.csv", &i).unwrap();
        assert_eq!(c.plans[0].plan.paths, down, "{motions}");
        assert_eq!(c.notes, [format!("t.csv:2: {note}")]);
    }
    let c = parse(&format!("{HEADER}\nm,even,1,1,,2,rr\n"), "t.csv", &i).unwrap();
    assert_eq!(
        c.notes,
        ["t.csv:2: neither convention reaches every goal; motions read in the current one (d is y+1)"]
    );
    assert!(c.plans[0].off_graph.is_some());
}

#[test]
fn rows_for_other_instances_are_skipped_and_bounds_alone_are_limit_results() {
    let i = inst();
    let text = format!(
        "{HEADER}\nm,random,3,5,,,\nm,random,3,2,7,,\nother,random,3,2,,7,\"rrr\nwrrr\"\nm,random,3,2,,7,\"rrr\r\nwrrr\r\n\"\n"
    );
    let c = parse(&text, "t.csv", &i).unwrap();
    assert_eq!(c.plans.len(), 2);
    // The bound alone: a limit result without a plan, as mapf-drive's JSON says one.
    let bound = &c.plans[0].plan;
    assert_eq!((c.plans[0].line, bound.paths.len(), bound.claims.lower_bound), (Some(3), 0, Some(7)));
    assert_eq!(bound.claims.status, Status::Limit { reason: NO_SOLUTION.into() });
    assert_eq!(c.plans[1].line, Some(6));
    assert_eq!(c.plans[1].plan.paths, plan(&i).paths);
    assert_eq!(c.plans[1].plan.claims.status, Status::Solved);
    assert_eq!(
        c.notes,
        [
            "t.csv:6: no u or d moves: both conventions read the same",
            "t.csv: skipped 2 row(s) for other instances (line 2, 4)",
        ]
    );
}

#[test]
fn another_number_of_motion_strings_is_a_plan_with_that_many_agents() {
    let i = inst();
    let c = parse(&format!("{HEADER}\nm,random,3,2,,7,rrr\n"), "t.csv", &i).unwrap();
    assert_eq!(c.plans[0].plan.paths.len(), 1);
    assert!(c.notes[0].ends_with("1 motion string(s) for 2 agent(s)"), "{:?}", c.notes);
    let c = parse(&format!("{HEADER}\nm,random,3,2,,7,\"rrr\nw\nw\"\n"), "t.csv", &i).unwrap();
    assert_eq!(c.plans[0].plan.paths.len(), 3);
}

#[test]
fn errors_name_the_line_and_what_was_expected() {
    let i = inst();
    let cases = [
        ("map,scen_type\n", "t.csv:1: expected a MAPF Tracker header `map_name,scen_type,type_id,agents,lower_cost,solution_cost,solution_plan` (missing: map_name, type_id, agents, lower_cost, solution_cost, solution_plan), found \"map,scen_type\""),
        ("{HEADER}\nm,rand,3,2,,,\n", "t.csv:2: scen_type: expected `even` or `random`, found \"rand\""),
        ("{HEADER}\nm,random,x,2,,,\n", "t.csv:2: type_id: expected a scen number, found \"x\""),
        ("{HEADER}\nm,random,3,,,,\n", "t.csv:2: agents: expected a number of agents, found nothing"),
        ("{HEADER}\nm,random,3,2,-1,,\n", "t.csv:2: lower_cost: expected a lower bound on the sum of costs, or nothing, found \"-1\""),
        ("{HEADER}\nm,random,3,2,,7\n", "t.csv:2: expected 7 comma-separated fields as in the header, found 6"),
        ("{HEADER}\nm,random,3,2,,7,\"rrr\n", "t.csv:2: a quoted field that is never closed (an odd number of `\"`)"),
        ("map_name,{HEADER}\nm,m,random,3,2,,7,rrr\n", "t.csv:1: the header names the column `map_name` twice"),
        ("{HEADER}\nm,random,3,2,,7,\"rrr\nwrxr\"\n", "t.csv:3: solution_plan: agent 1: expected motions u, d, l, r or w, each with an optional count (`5w`), found \"xr\""),
        ("{HEADER}\nm,random,3,2,,7,\"rrr\nw0r\"\n", "t.csv:3: solution_plan: agent 1: expected motions u, d, l, r or w, each with an optional count (`5w`), found \"0r\""),
        ("{HEADER}\nm,random,3,2,,7,\"99999999999999999999w\n\"\n", "t.csv:2: solution_plan: agent 0: expected motions u, d, l, r or w, each with an optional count (`5w`), found \"99999999999999999999w\""),
        ("{HEADER}\nm,random,3,2,,7,\"16777216w\n\"\n", "t.csv:2: the plan has more than 16777216 positions in all; mapf-sat reads at most that"),
        ("{HEADER}\nm,random,4,2,9,,\n", "t.csv: no row is for m random 3, 2 agents: it has rows for m random 4, 2 agents (line 2)"),
        ("{HEADER}\n", "t.csv: no row is for m random 3, 2 agents: the file has no rows"),
    ];
    for (text, want) in cases {
        let text = text.replace("{HEADER}", HEADER);
        assert_eq!(parse(&text, "t.csv", &i).unwrap_err().to_string(), want, "{text:?}");
    }
}

#[test]
fn crlf_files_name_the_same_lines() {
    let i = inst();
    let lf = format!("{HEADER}\nm,random,3,5,,,\nm,random,3,2,7,7,\"rrr\nwrrr\"\nm,rand,4,2,,,\n");
    let crlf = lf.replace('\n', "\r\n");
    for text in [&lf, &crlf] {
        let e = parse(text, "t.csv", &i).unwrap_err().to_string();
        assert_eq!(e, "t.csv:5: scen_type: expected `even` or `random`, found \"rand\"", "{text:?}");
        let good = text.replace("rand,", "random,");
        let c = parse(&good, "t.csv", &i).unwrap();
        assert_eq!(c.plans[0].line, Some(3), "{text:?}");
        assert_eq!(c.notes.last().unwrap(), "t.csv: skipped 2 row(s) for other instances (line 2, 5)");
        let e = parse(&text.replace(",,,\r\n", ",,\r\n").replace(",,,\n", ",,\n"), "t.csv", &i);
        assert!(e.unwrap_err().to_string().starts_with("t.csv:2: expected 7 comma-separated"), "{text:?}");
    }
}

#[test]
fn merge_keeps_the_best_bound_and_plan() {
    let i = inst();
    let mut a = row(&plan(&i), &i).unwrap();
    let mut b = a.clone();
    b.lower_cost = Some(6);
    b.solution = None;
    a.merge(b.clone());
    assert_eq!((a.lower_cost, a.solution.as_ref().map(|s| s.cost)), (Some(6), Some(7)));
    b.merge(a.clone());
    assert_eq!(b, a);
}

#[test]
fn limit_results_are_rows_with_a_bound_and_no_plan() {
    let i = inst();
    let mut p = Plan::default();
    p.claims.lower_bound = Some(6);
    let text = write(&[row(&p, &i).unwrap()]);
    assert_eq!(text, format!("{HEADER}\nm,random,3,2,6,,\n"));
    let back = parse(&text, "t.csv", &i).unwrap().only().unwrap().plan;
    assert_eq!((back.paths.len(), back.claims.lower_bound), (0, Some(6)));
    assert!(matches!(back.claims.status, Status::Limit { .. }));
    p.claims.algorithm = Some(crate::plan::Algorithm::Makespan);
    assert_eq!(row(&p, &i).unwrap().lower_cost, None);
    // A pebble bound does not bound the standard optimum the tracker lists.
    p.claims.algorithm = Some(crate::plan::Algorithm::Optimal);
    p.meta.model = Some(crate::model::Model::Pebble);
    assert_eq!(row(&p, &i).unwrap().lower_cost, None);
}

#[test]
fn never_panics_on_cut_or_garbled_input() {
    let i = inst();
    let text = format!("{HEADER}\nm,random,3,2,7,7,\"rrr\nwrrr\"\nm,random,3,5,,,\n");
    garble(&text, &mut 11, 3000, b",\"\n\r 0123456789udlrwx\xc3", |s| {
        let _ = parse(s, "t", &i);
    });
}
