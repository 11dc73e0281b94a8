//! The ablations' tables: the encoding choices, the default engine's techniques, and lazy
//! conflicts on and off.

use super::{default_jobs, thousands, variant, Record};
use crate::matrix::{Algo, Config};
use std::fmt::Write;

/// Returns the encoding ablation's tables (empty without `ablation` rows): per solver and
/// flags and hard row, the wall time and its ratio to the default (the paper's loop,
/// embedded solver, default flags and `--jobs`, same algorithm), then the clauses of the
/// last formula.
pub fn encoding_ablation(records: &[Record]) -> String {
    let rows: Vec<&Record> = records.iter().filter(|r| r.set == "ablation").collect();
    if rows.is_empty() {
        return String::new();
    }
    // --jobs 1 in a CSV from before --jobs.
    let jobs = default_jobs(rows.iter().map(|r| &r.config));
    let default = Config { jobs, ..Config::new(Algo::Optimal, "embedded").on("classic") };
    let (time, size) = ablation_tables(&rows, &default, 1.0);
    format!(
        "Wall seconds of the whole search (ratio to the default, `{}`: the paper's loop, embedded solver, \
         `--cardinality seqcounter --amo by-size`, no `--one-position`, `--jobs {jobs}`):\n\n{time}\n\
         Clauses of the last formula:\n\n{size}",
        variant(&default)
    )
}

/// Returns the engine ablation's table (empty without `engine-ablation` rows): per
/// technique switched off and hard row, the wall time and its ratio to the default
/// engine with every technique on. (Not the clauses: the default engine's last formula
/// is one group's, the size of no whole search.)
pub fn engine_ablation(records: &[Record]) -> String {
    let rows: Vec<&Record> = records.iter().filter(|r| r.set == "engine-ablation").collect();
    if rows.is_empty() {
        return String::new();
    }
    let default = Config::new(Algo::Optimal, "embedded");
    // 0.1 s, not 1 s: the default engine takes less than a second on most of these rows.
    let (time, _) = ablation_tables(&rows, &default, 0.1);
    format!(
        "Wall seconds of the whole search with one technique of the default engine switched (off, \
         or for lazy conflicts, which optimal runs without, on; ratio to `{}`, the default; optimal):\n\n{time}",
        variant(&default)
    )
}

/// Returns the lazy-conflicts matrix's tables (empty without its rows): per algorithm,
/// `--lazy-conflicts` and `--no-lazy-conflicts`, wall seconds and ratios to lazy.
pub fn lazy_conflicts(records: &[Record]) -> String {
    let mut out = String::new();
    for algo in [Algo::Bounded("0.05"), Algo::Unbounded] {
        let rows: Vec<&Record> =
            records.iter().filter(|r| r.set == "lazy-conflicts" && r.config.algo == algo).collect();
        if rows.is_empty() {
            continue;
        }
        let lazy = Config { technique: Some("lazy-conflicts"), ..Config::new(algo, "embedded") };
        let (time, _) = ablation_tables(&rows, &lazy, 0.1);
        let _ = write!(
            out,
            "Wall seconds, {}, with and without lazy conflicts (ratio to `{}`):\n\n{time}\n",
            algo.label(),
            variant(&lazy)
        );
    }
    out
}

/// Returns the tables of an ablation's `rows` against `default`: wall times with their
/// ratios (the geometric mean over the rows `default` solved in `min` seconds or more),
/// and the clauses of each last formula; a line per variant, a column per row.
fn ablation_tables(rows: &[&Record], default: &Config, min: f64) -> (String, String) {
    let mut columns: Vec<(String, usize, Algo)> = Vec::new();
    let mut variants: Vec<String> = Vec::new();
    for r in rows {
        let col = (r.scen.clone(), r.k, r.config.algo);
        if !columns.contains(&col) {
            columns.push(col);
        }
        let v = variant(&r.config);
        if !variants.contains(&v) {
            variants.push(v);
        }
    }
    let default = variant(default);
    let find = |v: &str, c: &(String, usize, Algo)| {
        rows.iter()
            .find(|r| variant(&r.config) == v && r.scen == c.0 && r.k == c.1 && r.config.algo == c.2)
            .copied()
    };
    let (mut head, mut sep) = (String::new(), String::new());
    for (scen, k, algo) in &columns {
        let _ = write!(head, " {scen} K={k} {} |", algo.label());
        sep.push_str("---:|");
    }
    let mut time = format!(
        "| variant | solved | total s | geomean ratio (default >= {min} s) |{head}\n|---|---:|---:|---:|{sep}\n"
    );
    let mut size = format!("| variant |{head}\n|---|{sep}\n");
    for v in &variants {
        // Rows the default solved in at least `min` s, where process start-up does not dominate.
        let (mut total, mut logs, mut n, mut solved, mut ran) = (0.0, 0.0, 0, 0, 0);
        for (r, c) in columns.iter().filter_map(|c| find(v, c).map(|r| (r, c))) {
            total += r.out.wall_seconds;
            ran += 1;
            if r.solved() {
                solved += 1;
                if let Some(b) = find(&default, c).filter(|b| b.solved() && b.out.wall_seconds >= min) {
                    logs += (r.out.wall_seconds / b.out.wall_seconds).ln();
                    n += 1;
                }
            }
        }
        let geo = if n > 0 { format!("{:.2}x over {n}", (logs / f64::from(n)).exp()) } else { String::new() };
        let _ = write!(time, "| {v} | {solved} of {ran} | {total:.1} | {geo} |");
        let _ = write!(size, "| {v} |");
        for c in &columns {
            let base = find(&default, c).filter(|b| b.solved()).map(|b| b.out.wall_seconds);
            let cell = match find(v, c) {
                Some(r) if r.solved() => match base {
                    Some(b) if b > 0.0 && *v != default => {
                        format!("{:.2} s ({:.2}x)", r.out.wall_seconds, r.out.wall_seconds / b)
                    }
                    _ => format!("{:.2} s", r.out.wall_seconds),
                },
                Some(r) => r.out.word().to_owned(),
                None => String::new(),
            };
            let _ = write!(time, " {cell} |");
            let clauses = find(v, c).and_then(|r| r.out.clauses.map(thousands)).unwrap_or_default();
            let _ = write!(size, " {clauses} |");
        }
        time.push('\n');
        size.push('\n');
    }
    (time, size)
}
