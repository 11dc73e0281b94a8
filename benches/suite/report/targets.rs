//! The targets table: each peer figure beside ours, as a ratio, and the encoding share.

use super::{thousands, variant, Record};
use crate::matrix::{Algo, DEFAULT_JOBS, ENGINES, SOLVERS};
use std::collections::BTreeSet;
use std::fmt::Write;

/// The product owner's peer figures (2 cores, 60 s limit).
struct Peer {
    what: &'static str,
    scen: &'static str,
    k: usize,
    algo: Algo,
    peer: &'static str,
    kind: Kind,
    figure: f64,
    goal: Option<f64>,
}

#[derive(PartialEq)]
enum Kind {
    Clauses,
    Seconds,
    Cost,
}

fn peers() -> Vec<Peer> {
    let r = "random-32-32-10-random-1";
    let e = "empty-8-8-random-1";
    let p = |what, scen, k, algo, peer, kind, figure, goal| Peer {
        what,
        scen,
        k,
        algo,
        peer,
        kind,
        figure,
        goal,
    };
    vec![
        p("clauses, K=20", r, 20, Algo::Optimal, "MAPF-encodings", Kind::Clauses, 19_093.0, Some(0.8)),
        p("clauses, K=20", r, 20, Algo::Optimal, "reLOC", Kind::Clauses, 65_060.0, None),
        p("clauses, K=30", r, 30, Algo::Optimal, "MAPF-encodings", Kind::Clauses, 28_376.0, Some(0.8)),
        p("clauses, K=30", r, 30, Algo::Optimal, "reLOC", Kind::Clauses, 93_703.0, None),
        p("clauses, K=50", r, 50, Algo::Optimal, "MAPF-encodings", Kind::Clauses, 321_732.0, Some(0.8)),
        p("time, K=50", r, 50, Algo::Optimal, "MAPF-encodings", Kind::Seconds, 1.3, Some(0.43 / 1.3)),
        p("time, K=50", r, 50, Algo::Optimal, "reLOC", Kind::Seconds, 3.6, None),
        p("time, K=60", r, 60, Algo::Optimal, "MAPF-encodings", Kind::Seconds, 26.5, Some(5.0 / 26.5)),
        p("time, K=60 (peer timed out)", r, 60, Algo::Optimal, "reLOC", Kind::Seconds, 60.0, None),
        p("cost, K=60 (optimum)", r, 60, Algo::Optimal, "MAPF-encodings", Kind::Cost, 1338.0, Some(1.0)),
        p("time, K=32 bounded 1.1", e, 32, Algo::Bounded("0.1"), "reLOC eMDD-SAT", Kind::Seconds, 53.0, None),
        p("cost, K=32 bounded 1.1", e, 32, Algo::Bounded("0.1"), "reLOC eMDD-SAT", Kind::Cost, 178.0, None),
    ]
}

/// Returns the targets table: each peer figure beside ours, as a ratio.
pub fn targets_table(records: &[Record]) -> String {
    let mut s = String::from(
        "| figure | peer | peer figure | ours (solver) | ours | ratio | target ratio | met |\n\
         |---|---|---:|---|---:|---:|---:|---|\n",
    );
    for p in peers() {
        let rows: Vec<&Record> = records
            .iter()
            .filter(|r| r.scen == p.scen && r.k == p.k && r.config.algo == p.algo && r.config.default_flags())
            .filter(|r| !matches!(r.set, "ablation" | "engine-ablation" | "lazy-conflicts"))
            .collect();
        // The default --jobs first; other --jobs only for times (the formulas and the
        // plan are the same).
        let mut jobs: Vec<u8> = rows.iter().map(|r| r.config.jobs).collect();
        jobs.sort_by_key(|&j| (j != DEFAULT_JOBS, j));
        jobs.dedup();
        if p.kind != Kind::Seconds {
            jobs.truncate(1);
        }
        // The formulas depend on the engine, not on the solver: one clauses line per engine.
        let mut seen = BTreeSet::new();
        let jobs = &jobs;
        let each = ENGINES
            .iter()
            .flat_map(|e| SOLVERS.iter().flat_map(move |s| jobs.iter().map(move |j| (*e, *s, *j))));
        for (engine, solver, j) in each {
            if p.kind == Kind::Clauses && seen.contains(engine) {
                continue;
            }
            let mine = || {
                rows.iter()
                    .filter(|r| r.config.engine == engine && r.config.solver == solver && r.config.jobs == j)
            };
            let Some(r) = mine().find(|r| r.solved()).copied() else {
                if let Some(r) = mine().next() {
                    let _ = writeln!(
                        s,
                        "| {} | {} | {} | {} | {} | | {} | no |",
                        p.what,
                        p.peer,
                        fig(&p.kind, p.figure),
                        variant(&r.config),
                        r.out.word(),
                        p.goal.map_or(String::new(), |g| format!("<= {g:.2}"))
                    );
                }
                continue;
            };
            seen.insert(engine);
            let ours = match p.kind {
                Kind::Clauses => r.out.clauses.map_or(0.0, |c| c as f64),
                Kind::Seconds => r.out.wall_seconds,
                Kind::Cost => r.out.sum_of_costs.unwrap_or(0) as f64,
            };
            let ratio = ours / p.figure;
            let met =
                p.goal.map_or(
                    String::new(),
                    |g| if ratio <= g + 1e-9 { "yes".into() } else { "**no**".into() },
                );
            let who = match (&p.kind, engine) {
                (Kind::Clauses, "default") => "(any)".to_owned(),
                (Kind::Clauses, engine) => format!("(any) {engine}"),
                _ => variant(&r.config),
            };
            let _ = writeln!(
                s,
                "| {} | {} | {} | {who} | {} | {ratio:.3} | {} | {met} |",
                p.what,
                p.peer,
                fig(&p.kind, p.figure),
                fig(&p.kind, ours),
                p.goal.map_or(String::new(), |g| format!("<= {g:.2}"))
            );
        }
    }
    let shares: Vec<(f64, &Record)> = records
        .iter()
        .filter(|r| r.set != "ablation")
        .filter_map(|r| r.out.encode_share().map(|x| (x, r)))
        .collect();
    for (what, min_wall) in [("every row", 0.0), ("rows over 1 s", 1.0)] {
        let rows: Vec<&(f64, &Record)> =
            shares.iter().filter(|(_, r)| r.out.wall_seconds >= min_wall).collect();
        let over = rows.iter().filter(|(x, _)| *x > 0.10).count();
        if let Some((worst, r)) = rows.iter().max_by(|a, b| a.0.total_cmp(&b.0)) {
            let _ = writeln!(
                s,
                "| encoding + writing share of the work (encode + write + solver), worst of {what} ({}, {:.2} s) | | | | {:.1}% | | <= 10% | {} |",
                r.id(),
                r.out.wall_seconds,
                100.0 * worst,
                if over == 0 { "yes".to_owned() } else { format!("**no** ({over} of {} rows above)", rows.len()) }
            );
        }
    }
    s
}

fn fig(kind: &Kind, v: f64) -> String {
    match kind {
        Kind::Seconds => format!("{v:.2} s"),
        _ => thousands(v.round() as u64),
    }
}
