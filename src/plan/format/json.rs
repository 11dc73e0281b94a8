//! mapf-sat's plan JSON: reading and writing (the schema is in `docs/plan.md`).
//!
//! ```json
//! { "agents": [{"start": [1,4], "goal": [4,7], "path": [[1,4],[2,4],[3,4]]}],
//!   "sum_of_costs": 2, "makespan": 2, "lower_bound": 2, "algorithm": "optimal",
//!   "eps": null, "model": "standard", "solver": "cadical", "iterations": [] }
//! ```
//!
//! Parsing policy: positions are `[x, y]` cells (x the column) on grid instances and
//! vertex ids on JSON graphs; the other kind is an error. `start` and `goal` may be left
//! out, but if given must be the instance's. A path must have at least its t=0
//! position; trailing repeats of its last position are dropped. Unknown fields are an
//! error, so a misspelt claim is not silently left unchecked. `algorithm` `optimal` and
//! `bounded` need `lower_bound`, and `bounded` needs `eps`. Syntax and type errors carry
//! serde_json's line and column; the other errors name the JSON path of the value
//! (`agents[1].path[3]`) and the line and column where it starts.

use super::{assemble, place_of_cell, place_of_id, Place};
use crate::graph::{Shape, Vertex};
use crate::instance::json::syntax_error;
use crate::instance::jsonpath::{json_path, locate, Step};
use crate::instance::{InputError, InputErrorKind, Instance};
use crate::model::Model;
use crate::plan::file::{OffGraph, PlanFile};
use crate::plan::{Algorithm, Bound, Claims, Eps, Iteration, Meta, Plan, Status};
use serde::Deserialize;
use std::fmt::{self, Write as _};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPlan {
    #[serde(default)]
    status: Option<RawStatus>,
    #[serde(default)]
    limit: Option<String>,
    agents: Vec<RawAgent>,
    #[serde(default)]
    sum_of_costs: Option<u64>,
    #[serde(default)]
    makespan: Option<u64>,
    #[serde(default)]
    lower_bound: Option<u64>,
    #[serde(default)]
    algorithm: Option<Algorithm>,
    #[serde(default)]
    eps: Option<Eps>,
    #[serde(default, with = "crate::plan::opt_model")]
    model: Option<Model>,
    #[serde(default)]
    solver: Option<String>,
    #[serde(default)]
    iterations: Option<Vec<Iteration>>,
    #[serde(default)]
    certified: Option<bool>,
    #[serde(default)]
    bounds: Option<Vec<Bound>>,
}

#[derive(Deserialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
enum RawStatus {
    Solved,
    Limit,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawAgent {
    #[serde(default)]
    start: Option<RawPos>,
    #[serde(default)]
    goal: Option<RawPos>,
    path: Vec<RawPos>,
}

/// A position as written: a cell `[x, y]` or a vertex id.
#[derive(Debug, Clone, Copy)]
enum RawPos {
    Cell(u64, u64),
    Id(u64),
}

impl<'de> Deserialize<'de> for RawPos {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<RawPos, D::Error> {
        struct Visitor;
        impl<'de> serde::de::Visitor<'de> for Visitor {
            type Value = RawPos;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a cell [x, y] or a vertex id")
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<RawPos, E> {
                Ok(RawPos::Id(v))
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<RawPos, A::Error> {
                use serde::de::Error;
                let x = seq.next_element::<u64>()?.ok_or_else(|| A::Error::invalid_length(0, &self))?;
                let y = seq.next_element::<u64>()?.ok_or_else(|| A::Error::invalid_length(1, &self))?;
                if seq.next_element::<serde::de::IgnoredAny>()?.is_some() {
                    return Err(A::Error::invalid_length(3, &self));
                }
                Ok(RawPos::Cell(x, y))
            }
        }
        d.deserialize_any(Visitor)
    }
}

/// Parses a plan file; `path` names it in errors.
pub(crate) fn parse(text: &str, path: &str, instance: &Instance) -> Result<PlanFile, InputError> {
    let raw: RawPlan = serde_json::from_str(text).map_err(|e| syntax_error(path, &e))?;
    let invalid = |steps: &[Step<'_>], message: String| {
        let (line, column) = locate(text, steps).map_or((None, None), |(l, c)| (Some(l), Some(c)));
        InputError {
            path: path.to_owned(),
            line,
            column,
            kind: InputErrorKind::Invalid { field: json_path(steps), message },
        }
    };
    let graph = &instance.graph;
    let grid = matches!(graph.shape(), Shape::Grid { .. });
    let place = |steps: &[Step<'_>], pos: RawPos| -> Result<Place, InputError> {
        match (pos, grid) {
            (RawPos::Cell(x, y), true) => Ok(place_of_cell(graph, x, y)),
            (RawPos::Id(id), false) => Ok(place_of_id(graph, id)),
            (RawPos::Id(id), true) => Err(invalid(
                steps,
                format!("expected a cell [x, y] (the instance is a grid map), found vertex id {id}"),
            )),
            (RawPos::Cell(x, y), false) => Err(invalid(
                steps,
                format!("expected a vertex id (the instance is a JSON graph), found cell [{x}, {y}]"),
            )),
        }
    };
    let mut places = Vec::with_capacity(raw.agents.len());
    for (i, agent) in raw.agents.iter().enumerate() {
        let expected = instance.agents.get(i);
        for (key, given, want) in [
            ("start", agent.start, expected.map(|a| a.start)),
            ("goal", agent.goal, expected.map(|a| a.goal)),
        ] {
            let (Some(given), Some(want)) = (given, want) else { continue };
            let steps = [Step::Key("agents"), Step::Index(i), Step::Key(key)];
            match place(&steps, given)? {
                Place::Vertex(v) if v == want => {}
                p => {
                    let name = match p {
                        Place::Vertex(v) => instance.vertex_name(v),
                        Place::Off(name, _) => name,
                    };
                    return Err(invalid(
                        &steps,
                        format!(
                            "{name} is not the {key} of agent {i}, which is {}",
                            instance.vertex_name(want)
                        ),
                    ));
                }
            }
        }
        if agent.path.is_empty() {
            let steps = [Step::Key("agents"), Step::Index(i), Step::Key("path")];
            return Err(invalid(&steps, "expected at least one position (the agent's start at t=0)".into()));
        }
        let mut path = Vec::with_capacity(agent.path.len());
        for (t, &pos) in agent.path.iter().enumerate() {
            path.push(place(&[Step::Key("agents"), Step::Index(i), Step::Key("path"), Step::Index(t)], pos)?);
        }
        places.push(path);
    }
    let status = match (raw.status, raw.limit) {
        (None | Some(RawStatus::Solved), None) => Status::Solved,
        (Some(RawStatus::Limit), reason) => Status::Limit { reason: reason.unwrap_or_default() },
        (_, Some(_)) => {
            return Err(invalid(&[Step::Key("limit")], "a limit reason needs \"status\": \"limit\"".into()))
        }
    };
    let claims = Claims {
        status,
        sum_of_costs: raw.sum_of_costs,
        makespan: raw.makespan,
        lower_bound: raw.lower_bound,
        algorithm: raw.algorithm,
        eps: raw.eps,
    };
    if let Some(algorithm @ (Algorithm::Optimal | Algorithm::Bounded)) = claims.algorithm {
        if claims.lower_bound.is_none() {
            return Err(invalid(
                &[Step::Key("algorithm")],
                format!("algorithm {} needs a lower_bound to check it against", algorithm.name()),
            ));
        }
        if algorithm == Algorithm::Bounded && claims.eps.is_none() {
            return Err(invalid(&[Step::Key("algorithm")], "algorithm bounded needs an eps".into()));
        }
    }
    let meta = Meta {
        model: raw.model,
        solver: raw.solver,
        iterations: raw.iterations.unwrap_or_default(),
        certified: raw.certified,
        bounds: raw.bounds.unwrap_or_default(),
    };
    Ok(assemble(places, claims, meta))
}

/// Returns the error [`Plan::from_json`] gives for a position off the graph.
pub(crate) fn off_graph_error(text: &str, path: &str, off: &OffGraph) -> InputError {
    let steps = [Step::Key("agents"), Step::Index(off.agent), Step::Key("path"), Step::Index(off.time)];
    let (line, column) = locate(text, &steps).map_or((None, None), |(l, c)| (Some(l), Some(c)));
    InputError {
        path: path.to_owned(),
        line,
        column,
        kind: InputErrorKind::Invalid { field: json_path(&steps), message: off.to_string() },
    }
}

/// Writes `plan` as a plan file: one agent per line, one iteration per line.
pub(crate) fn write(plan: &Plan, instance: &Instance) -> String {
    let pos = |v: Vertex| match instance.graph.cell(v) {
        Some((x, y)) => format!("[{x},{y}]"),
        None => v.to_string(),
    };
    let opt = |v: Option<u64>| v.map_or_else(|| "null".to_owned(), |v| v.to_string());
    let string =
        |s: Option<&str>| s.map_or_else(|| "null".to_owned(), |s| serde_json::Value::from(s).to_string());
    let c = &plan.claims;
    let mut out = format!("{{\n  \"status\": \"{}\",\n", c.status.word());
    if let Status::Limit { reason } = &c.status {
        let _ = writeln!(out, "  \"limit\": {},", string(Some(reason)));
    }
    out.push_str("  \"agents\": [");
    for (i, path) in plan.paths.iter().enumerate() {
        out.push_str(if i == 0 { "\n    " } else { ",\n    " });
        let agent = instance.agents.get(i);
        let _ = write!(
            out,
            "{{\"start\": {}, \"goal\": {}, \"path\": [",
            agent.map_or_else(|| "null".to_owned(), |a| pos(a.start)),
            agent.map_or_else(|| "null".to_owned(), |a| pos(a.goal)),
        );
        for (t, &v) in path.iter().enumerate() {
            if t > 0 {
                out.push(',');
            }
            out.push_str(&pos(v));
        }
        out.push_str("]}");
    }
    out.push_str(if plan.paths.is_empty() { "],\n" } else { "\n  ],\n" });
    let m = &plan.meta;
    // A limit result without a plan has no costs.
    let planned = c.status == Status::Solved || !plan.paths.is_empty() || instance.agents.is_empty();
    let _ = writeln!(out, "  \"sum_of_costs\": {},", opt(planned.then(|| plan.sum_of_costs())));
    let _ = writeln!(out, "  \"makespan\": {},", opt(planned.then(|| plan.makespan())));
    let _ = writeln!(out, "  \"lower_bound\": {},", opt(c.lower_bound));
    let _ = writeln!(out, "  \"algorithm\": {},", string(c.algorithm.map(Algorithm::name)));
    let _ = writeln!(out, "  \"eps\": {},", c.eps.map_or_else(|| "null".to_owned(), |e| e.to_string()));
    let _ = writeln!(out, "  \"model\": {},", string(m.model.map(Model::name)));
    let _ = writeln!(out, "  \"solver\": {},", string(m.solver.as_deref()));
    if let Some(certified) = m.certified {
        let _ = writeln!(out, "  \"certified\": {certified},");
    }
    out.push_str("  \"iterations\": [");
    for (i, it) in m.iterations.iter().enumerate() {
        out.push_str(if i == 0 { "\n    " } else { ",\n    " });
        out.push_str(&serde_json::to_string(it).unwrap_or_else(|_| "null".to_owned()));
    }
    out.push_str(if m.iterations.is_empty() { "]" } else { "\n  ]" });
    // One bound per line, after the iterations: a long anytime run lists thousands.
    if !m.bounds.is_empty() {
        out.push_str(",\n  \"bounds\": [");
        for (i, b) in m.bounds.iter().enumerate() {
            out.push_str(if i == 0 { "\n    " } else { ",\n    " });
            let _ = write!(
                out,
                "{{\"seconds\": {:.3}, \"cost\": {}, \"lower_bound\": {}}}",
                b.seconds,
                opt(b.cost),
                b.lower_bound
            );
        }
        out.push_str("\n  ]");
    }
    out.push_str("\n}\n");
    out
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use crate::instance::json as graph_json;
    use crate::plan::file::OffGraphWhy;
    use crate::plan::Answer;

    use crate::plan::format::{garble, test_grid as grid};

    #[test]
    fn round_trips_through_text() {
        let inst = grid();
        let v = |x, y| inst.graph.vertex_at(x, y).unwrap();
        let mut plan = Plan::new(vec![
            vec![v(0, 0), v(1, 0), v(2, 0), v(3, 0)],
            vec![v(0, 2), v(1, 2), v(2, 2), v(3, 2), v(3, 2)],
        ]);
        plan.claims.lower_bound = Some(6);
        plan.claims.algorithm = Some(Algorithm::Bounded);
        plan.claims.eps = Some("0.1".parse().unwrap());
        plan.meta.model = Some(Model::Pebble);
        plan.meta.solver = Some("cadical \"1.9\"".into());
        plan.meta.iterations.push(Iteration {
            delta: 0,
            mu: 3,
            delta_prime: None,
            variables: 10,
            clauses: 20,
            encode_seconds: 0.25,
            solve_seconds: 1.5,
            answer: Answer::Sat,
            certified: None,
            certificate: None,
            agents: None,
            calls: None,
            start: None,
        });
        plan.meta.bounds = vec![
            Bound { seconds: 0.5, cost: None, lower_bound: 5 },
            Bound { seconds: 1.25, cost: Some(6), lower_bound: 6 },
        ];
        let text = plan.to_json(&inst);
        insta::assert_snapshot!(text, @r#"
        {
          "status": "solved",
          "agents": [
            {"start": [0,0], "goal": [3,0], "path": [[0,0],[1,0],[2,0],[3,0]]},
            {"start": [0,2], "goal": [3,2], "path": [[0,2],[1,2],[2,2],[3,2]]}
          ],
          "sum_of_costs": 6,
          "makespan": 3,
          "lower_bound": 6,
          "algorithm": "bounded",
          "eps": 0.1,
          "model": "pebble",
          "solver": "cadical \"1.9\"",
          "iterations": [
            {"delta":0,"mu":3,"delta_prime":null,"variables":10,"clauses":20,"encode_seconds":0.25,"solve_seconds":1.5,"answer":"SAT"}
          ],
          "bounds": [
            {"seconds": 0.500, "cost": null, "lower_bound": 5},
            {"seconds": 1.250, "cost": 6, "lower_bound": 6}
          ]
        }
        "#);
        let back = Plan::from_json(&text, "p.json", &inst).unwrap();
        plan.claims.sum_of_costs = Some(6);
        plan.claims.makespan = Some(3);
        assert_eq!(back, plan);
    }

    #[test]
    fn limit_results_round_trip_with_or_without_a_plan() {
        let inst = grid();
        let mut plan = Plan::new(Vec::new());
        plan.claims.status = Status::Limit { reason: "time limit \"60 s\"".into() };
        plan.claims.lower_bound = Some(6);
        plan.claims.algorithm = Some(Algorithm::Optimal);
        let text = plan.to_json(&inst);
        assert!(text.starts_with("{\n  \"status\": \"limit\",\n  \"limit\": \"time limit \\\"60 s\\\"\",\n  \"agents\": [],\n  \"sum_of_costs\": null,\n  \"makespan\": null,\n  \"lower_bound\": 6,"), "{text}");
        assert_eq!(Plan::from_json(&text, "p.json", &inst).unwrap(), plan);
        plan.paths = vec![vec![0, 1, 2, 3], vec![6, 7, 8, 9]];
        let back = Plan::from_json(&plan.to_json(&inst), "p.json", &inst).unwrap();
        assert_eq!(
            (back.paths, back.claims.status, back.claims.sum_of_costs),
            (plan.paths, plan.claims.status, Some(6))
        );
        let e = Plan::from_json(r#"{"limit": "x", "agents": []}"#, "p.json", &inst).unwrap_err();
        assert_eq!(e.to_string(), "p.json:1:11: limit: a limit reason needs \"status\": \"limit\"");
    }

    #[test]
    fn graph_plans_use_vertex_ids() {
        let inst = graph_json::test_instance(
            r#"{"vertices":3,"edges":[[0,1],[1,2]],"agents":[{"start":0,"goal":2}]}"#,
        );
        let plan = Plan::new(vec![vec![0, 1, 2]]);
        let text = plan.to_json(&inst);
        assert!(text.contains(r#"{"start": 0, "goal": 2, "path": [0,1,2]}"#), "{text}");
        assert_eq!(Plan::from_json(&text, "p.json", &inst).unwrap().paths, plan.paths);
        let e = Plan::from_json(r#"{"agents":[{"path":[[0,0]]}]}"#, "p.json", &inst).unwrap_err();
        assert_eq!(
            e.to_string(),
            "p.json:1:21: agents[0].path[0]: expected a vertex id (the instance is a JSON graph), found cell [0, 0]"
        );
    }

    #[test]
    fn errors_name_line_column_and_field() {
        let inst = grid();
        let cases = [
            ("{\"agents\": [\n  {\"path\": [[0,0], [1]]}]}", "p.json:2:22: invalid length 1, expected a cell [x, y] or a vertex id"),
            ("{\"agents\": [], \"sum_of_cost\": 3}", "p.json:1:28: unknown field `sum_of_cost`, expected one of `status`, `limit`, `agents`, `sum_of_costs`, `makespan`, `lower_bound`, `algorithm`, `eps`, `model`, `solver`, `iterations`, `certified`, `bounds`"),
            ("{\"agents\": [\n {\"path\": []}]}", "p.json:2:11: agents[0].path: expected at least one position (the agent's start at t=0)"),
            ("{\"agents\": [\n {\"start\": [0,1], \"path\": [[0,0]]}]}", "p.json:2:12: agents[0].start: (0,1) is not the start of agent 0, which is (0,0)"),
            ("{\"agents\": [{\"path\": [3]}]}", "p.json:1:23: agents[0].path[0]: expected a cell [x, y] (the instance is a grid map), found vertex id 3"),
            ("{\"agents\": [], \"algorithm\": \"optimal\"}", "p.json:1:29: algorithm: algorithm optimal needs a lower_bound to check it against"),
            ("{\"agents\": [], \"algorithm\": \"bounded\", \"lower_bound\": 3}", "p.json:1:29: algorithm: algorithm bounded needs an eps"),
            ("{\"agents\": [], \"eps\": -1}", "p.json:1:24: eps -1 is negative"),
            ("{\"agents\": [], \"model\": \"fast\"}", "p.json:1:31: unknown model \"fast\", expected \"standard\" or \"pebble\""),
            ("{\"agents\": [{\"path\": [[0,0],[1,1]]}]}", "p.json:1:29: agents[0].path[1]: blocked cell: agent 0 is at (1,1) at t=1, a blocked cell"),
        ];
        for (text, want) in cases {
            let e = Plan::from_json(text, "p.json", &inst).unwrap_err();
            assert_eq!(e.to_string(), want, "{text}");
        }
    }

    #[test]
    fn reading_keeps_off_graph_positions_for_the_validator() {
        let inst = grid();
        let file =
            parse(r#"{"agents":[{"path":[[0,0],[0,1],[0,5]]},{"path":[[0,2]]}]}"#, "p.json", &inst).unwrap();
        let off = file.off_graph.unwrap();
        assert_eq!((off.agent, off.time), (0, 2));
        assert_eq!(off.why, OffGraphWhy::Outside { width: 4, height: 3 });
        assert_eq!(file.plan.paths.len(), 2);
    }

    #[test]
    fn never_panics_on_cut_or_garbled_input() {
        let inst = grid();
        let text = r#"{"agents": [{"start": [0,0], "goal": [3,0], "path": [[0,0],[1,0],[2,0],[3,0]]}], "eps": 0.5, "iterations": []}"#;
        garble(text, &mut 12345, 2000, b"[]{},:\"0123456789-.e \\", |s| {
            let _ = parse(s, "p.json", &inst);
        });
    }
}
