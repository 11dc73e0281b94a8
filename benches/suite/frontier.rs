//! The frontier report: for each map and configuration of the frontier sets,
//! the largest K its ladder answered, with the time and cost/LB there; the rows with
//! their gap; one table per set with every configuration side by side (the peers'
//! too); and two pictures per scen, K against wall time and K against the gap.

use crate::report::Record;
use crate::svg::{Chart, Scale, Series};
use std::collections::BTreeMap;
use std::fmt::Write;

/// Returns whether `set` is one of the frontier's.
pub fn is_frontier(set: &str) -> bool {
    set.starts_with("frontier")
}

/// Returns the gap of a row in percent: (cost - LB) / LB.
fn gap(r: &Record) -> Option<f64> {
    r.ratio().map(|x| 100.0 * (x - 1.0))
}

fn cell(v: Option<String>) -> String {
    v.unwrap_or_default()
}

/// A scen's ladders: each configuration's name and rows, in the order they ran.
type ByConfig<'a> = Vec<(String, Vec<&'a Record>)>;

/// The frontier rows by set and scen.
type Ladders<'a> = BTreeMap<(&'static str, String), ByConfig<'a>>;

fn ladders(records: &[Record]) -> Ladders<'_> {
    let mut out: Ladders = BTreeMap::new();
    for r in records.iter().filter(|r| is_frontier(r.set)) {
        let configs = out.entry((r.set, r.scen.clone())).or_default();
        let name = r.config.to_string();
        match configs.iter_mut().find(|(c, _)| *c == name) {
            Some((_, rows)) => rows.push(r),
            None => configs.push((name, vec![r])),
        }
    }
    out
}

/// Returns the rung of the largest K a ladder answered.
fn top<'a>(rows: &[&'a Record]) -> Option<&'a Record> {
    rows.iter().filter(|r| r.answered()).max_by_key(|r| r.k).copied()
}

/// Returns `K (gap x%, t s)` for the largest K answered, or `-`.
fn summary(rows: &[&Record]) -> String {
    top(rows).map_or("-".to_owned(), |r| {
        let gap = gap(r).map_or(String::new(), |g| format!("gap {g:.2}%, "));
        format!("{} ({gap}{:.1} s)", r.k, r.out.wall_seconds)
    })
}

/// Returns the frontier's Markdown: per set, the side-by-side table of the largest K
/// each configuration answered; the ladders' summary; every row.
pub fn tables(records: &[Record], timeout: f64) -> String {
    let ladders = ladders(records);
    if ladders.is_empty() {
        return String::new();
    }
    let mut s = String::new();
    let sets: Vec<&'static str> = {
        let mut v: Vec<_> = ladders.keys().map(|(set, _)| *set).collect();
        v.dedup();
        v
    };
    for set in sets {
        let mine: Vec<(&String, &ByConfig)> =
            ladders.iter().filter(|((s, _), _)| *s == set).map(|((_, scen), c)| (scen, c)).collect();
        let mut names: Vec<&String> = Vec::new();
        for (_, configs) in &mine {
            for (c, _) in configs.iter() {
                if !names.contains(&c) {
                    names.push(c);
                }
            }
        }
        let _ = writeln!(
            s,
            "### {set}: largest K answered (--timeout {timeout} per row)\n\n| scen | {} |\n|---|{}",
            names.iter().map(|n| n.as_str()).collect::<Vec<_>>().join(" | "),
            "---|".repeat(names.len())
        );
        for (scen, configs) in &mine {
            let cells: Vec<String> = names
                .iter()
                .map(|n| {
                    configs.iter().find(|(c, _)| c == *n).map_or(String::new(), |(_, rows)| summary(rows))
                })
                .collect();
            let _ = writeln!(s, "| {scen} | {} |", cells.join(" | "));
        }
        s.push('\n');
    }
    s.push_str(
        "### Ladders\n\n| set | scen | configuration | largest K | wall s | SoC | LB | gap % | first K not answered | why |\n\
         |---|---|---|---:|---:|---:|---:|---:|---:|---|\n",
    );
    for ((set, scen), configs) in &ladders {
        for (name, rows) in configs {
            let t = top(rows);
            let miss = rows.iter().find(|r| r.out.ran && !r.answered());
            let _ = writeln!(
                s,
                "| {set} | {scen} | {name} | {} | {} | {} | {} | {} | {} | {} |",
                cell(t.map(|r| r.k.to_string())),
                cell(t.map(|r| format!("{:.2}", r.out.wall_seconds))),
                cell(t.and_then(|r| r.out.sum_of_costs).map(|c| c.to_string())),
                cell(t.and_then(|r| r.out.lower_bound).map(|c| c.to_string())),
                cell(t.and_then(gap).map(|g| format!("{g:.2}"))),
                cell(miss.map(|r| r.k.to_string())),
                cell(miss.map(|r| format!("{} {}", r.out.word(), r.out.note()).trim().replace('|', "/"))),
            );
        }
    }
    s.push_str(
        "\n### Rows\n\n| set | scen | configuration | K | status | answered | wall s | own s | SoC | LB | gap % | peak MiB |\n\
         |---|---|---|---:|---|---|---:|---:|---:|---:|---:|---:|\n",
    );
    for ((set, scen), configs) in &ladders {
        for (name, rows) in configs {
            for r in rows.iter().filter(|r| r.out.ran) {
                let own = r.config.peer.is_some().then(|| format!("{:.2}", r.out.solve_seconds));
                let _ = writeln!(
                    s,
                    "| {set} | {scen} | {name} | {} | {} | {} | {:.2} | {} | {} | {} | {} | {:.0} |",
                    r.k,
                    r.out.word(),
                    if r.answered() { "yes" } else { "no" },
                    r.out.wall_seconds,
                    cell(own),
                    cell(r.out.sum_of_costs.map(|c| c.to_string())),
                    cell(r.out.lower_bound.map(|c| c.to_string())),
                    cell(gap(r).map(|g| format!("{g:.2}"))),
                    r.out.peak_mib,
                );
            }
        }
    }
    s
}

/// Returns the pictures of each frontier scen: `frontier-time-SCEN.svg` (K against wall
/// seconds of the answered rows, log scale) and `frontier-gap-SCEN.svg` (K against the
/// gap of the answered rows that have a bound), one line per configuration.
pub fn charts(records: &[Record], timeout: f64) -> Vec<(String, Chart)> {
    let mut out = Vec::new();
    // The crowded set's ladders have one rung each: nothing to draw against K.
    for ((_, scen), configs) in
        ladders(records).into_iter().filter(|((set, _), _)| *set != "frontier-crowded")
    {
        let answered = |rows: &Vec<&Record>, y: &dyn Fn(&Record) -> Option<f64>| -> Vec<(f64, f64)> {
            rows.iter().filter(|r| r.answered()).filter_map(|r| Some((r.k as f64, y(r)?))).collect()
        };
        let series = |y: &dyn Fn(&Record) -> Option<f64>| -> Vec<Series> {
            configs
                .iter()
                .map(|(name, rows)| Series { name: name.clone(), points: answered(rows, y) })
                .filter(|s| !s.points.is_empty())
                .collect()
        };
        let times = series(&|r| Some(r.out.wall_seconds));
        let gaps = series(&gap);
        let most = configs.iter().flat_map(|(_, rows)| rows.iter().map(|r| r.k)).max().unwrap_or(10);
        let x = Scale::Linear(0.0, most.max(10) as f64);
        let top_gap = gaps.iter().flat_map(|s| s.points.iter().map(|p| p.1)).fold(1.0, f64::max);
        out.push((
            format!("frontier-time-{scen}.svg"),
            Chart {
                title: format!("{scen}: wall time of each K answered"),
                x_label: "agents K".into(),
                y_label: "wall seconds (log)".into(),
                x: x.clone(),
                y: Scale::Log(0.01, timeout.max(0.1) * 1.2),
                series: times,
                dash_each: true,
            },
        ));
        out.push((
            format!("frontier-gap-{scen}.svg"),
            Chart {
                title: format!("{scen}: gap (cost - LB) / LB of each K answered"),
                x_label: "agents K".into(),
                y_label: "gap (%)".into(),
                x,
                y: Scale::Linear(0.0, (top_gap * 1.1).ceil()),
                series: gaps,
                dash_each: true,
            },
        ));
    }
    out
}
