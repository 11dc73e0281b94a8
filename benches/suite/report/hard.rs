//! The hard rows' table: their targets with PASS or FAIL, then scen 1's rows with both
//! engines side by side.

use super::{opt, pass, Record};
use crate::matrix::{Algo, Config, HARD};
use std::fmt::Write;

/// The rows of [`HARD`] that CBSH2-RTC does not prove in 60 s, with the lower bound it
/// reached (scen 1).
const CBSH_BOUNDS: [(&str, usize, u64); 4] =
    [("empty-8-8", 32, 174), ("room-32-32-4", 40, 1159), ("maze-32-32-2", 30, 1708), ("den520d", 100, 16649)];

/// The hard rows' time targets for the default engine, optimal, scen 1: map, K, seconds.
const HARD_SECONDS: [(&str, usize, f64); 3] =
    [("random-32-32-20", 50, 10.0), ("random-32-32-10", 100, 10.0), ("warehouse-10-20-10-2-1", 100, 1.0)];

/// Returns the targets over the `hard` rows (empty without any), each with its
/// target and PASS or FAIL, then the first scen's rows with both engines side by side:
/// time, cost and lower bound, of limit rows too.
pub fn hard_table(records: &[Record]) -> String {
    let rows: Vec<&Record> = records.iter().filter(|r| r.set == "hard").collect();
    if rows.is_empty() {
        return String::new();
    }
    let find = |map: &str, k: usize, scen: usize, algo: Algo, engine: &'static str| {
        let (scen, config) = (format!("{map}-random-{scen}"), Config::new(algo, "embedded").on(engine));
        rows.iter().find(|r| r.scen == scen && r.k == k && r.config == config).copied()
    };
    let count = |scens: std::ops::RangeInclusive<usize>, algo: Algo, engine, within: f64| {
        let found: Vec<&Record> =
            scens.flat_map(|s| HARD.iter().filter_map(move |&(m, k)| find(m, k, s, algo, engine))).collect();
        let ok = found.iter().filter(|r| r.solved() && r.out.wall_seconds <= within).count();
        (ok, format!("{ok} of {}", found.len()))
    };
    let wall = |r: Option<&Record>| match r {
        Some(r) if r.solved() => format!("{:.2} s", r.out.wall_seconds),
        Some(r) => format!("{} {:.1} s", r.out.word(), r.out.wall_seconds),
        None => "not run".to_owned(),
    };
    let mut s =
        String::from("| figure | default engine | classic | target | met |\n|---|---:|---:|---|---|\n");
    let b05 = Algo::Bounded("0.05");
    let counted = [
        ("optimal solved, the 8 rows of scen 1", 1..=1, Algo::Optimal, f64::INFINITY, 8),
        (
            "optimal solved, the 32 rows of scens 2 to 5",
            2..=crate::matrix::HARD_SCENS,
            Algo::Optimal,
            f64::INFINITY,
            24,
        ),
        ("bounded 1.05 solved in <= 2 s, the 8 rows of scen 1", 1..=1, b05, 2.0, 8),
        ("unbounded solved in <= 2 s, the 8 rows of scen 1", 1..=1, Algo::Unbounded, 2.0, 8),
    ];
    for (what, scens, algo, within, target) in counted {
        let (ok, mine) = count(scens.clone(), algo, "default", within);
        let (_, theirs) = count(scens, algo, "classic", within);
        let _ = writeln!(s, "| {what} | {mine} | {theirs} | >= {target} | {} |", pass(ok >= target));
    }
    let (d, c) = (
        find("empty-8-8", 28, 1, Algo::Optimal, "default"),
        find("empty-8-8", 28, 1, Algo::Optimal, "classic"),
    );
    // A classic row at the limit took at least its wall time: the ratio is at most this.
    let ratio = match (d.filter(|d| d.solved()), c) {
        (Some(d), Some(c)) => {
            let x = d.out.wall_seconds / c.out.wall_seconds.max(1e-3);
            let at_most = if c.solved() { "" } else { "< " };
            // Three decimals: 0.12 s against a 60 s limit is 0.002x, not 0.00x.
            (format!("{at_most}{x:.3}x"), x <= 0.2)
        }
        _ => (String::new(), false),
    };
    let _ = writeln!(
        s,
        "| empty-8-8-random-1 K=28 optimal, time default / classic ({} / {}) | {} | 1.00x | <= 0.20x | {} |",
        wall(d),
        wall(c),
        ratio.0,
        pass(ratio.1)
    );
    for (map, k, secs) in HARD_SECONDS {
        let (d, c) = (find(map, k, 1, Algo::Optimal, "default"), find(map, k, 1, Algo::Optimal, "classic"));
        let ok = d.is_some_and(|d| d.solved() && d.out.wall_seconds <= secs);
        let _ = writeln!(
            s,
            "| {map}-random-1 K={k} optimal | {} | {} | <= {secs} s | {} |",
            wall(d),
            wall(c),
            pass(ok)
        );
    }
    // The optimum when solved, else the bound the limit result reports.
    let reached = |r: Option<&Record>| match r {
        Some(r) if r.solved() => (format!("{} (optimum)", opt(r.out.sum_of_costs)), u64::MAX),
        Some(r) => (r.bound().map_or("none".to_owned(), |b| format!("LB {b}")), r.bound().unwrap_or(0)),
        None => ("not run".to_owned(), 0),
    };
    for (map, k, peer) in CBSH_BOUNDS {
        let (d, lb) = reached(find(map, k, 1, Algo::Optimal, "default"));
        let (c, _) = reached(find(map, k, 1, Algo::Optimal, "classic"));
        let _ = writeln!(
            s,
            "| {map}-random-1 K={k} optimal, lower bound reached (CBSH2-RTC: LB {peer}) | {d} | {c} | > {peer} | {} |",
            pass(lb > peer)
        );
    }
    let _ = writeln!(
        s,
        "\nThe rows of scen 1: wall time, sum of costs / proven lower bound \
         (a limit row's bound, and its best plan if it found one).\n\n\
         | instance | K | algorithm | default engine | classic |\n|---|---:|---|---|---|"
    );
    let cell = |r: Option<&Record>| {
        let Some(r) = r else { return String::new() };
        let or_dash = |v: Option<u64>| v.map_or("-".to_owned(), |v| v.to_string());
        format!("{}, {} / {}", wall(Some(r)), or_dash(r.cost()), or_dash(r.bound()))
    };
    for (map, k) in HARD {
        for algo in [Algo::Optimal, b05, Algo::Unbounded] {
            if find(map, k, 1, algo, "default").or(find(map, k, 1, algo, "classic")).is_none() {
                continue; // not in this run (--filter)
            }
            let _ = writeln!(
                s,
                "| {map}-random-1 | {k} | {} | {} | {} |",
                algo.label(),
                cell(find(map, k, 1, algo, "default")),
                cell(find(map, k, 1, algo, "classic"))
            );
        }
    }
    s
}
