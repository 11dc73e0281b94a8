//! The three pictures of a set: the cactus plot, the success rate against the
//! suboptimality bound, and the sorted costs over the best lower bound.

use super::{default_jobs, variant, Record};
use crate::matrix::{Algo, Config, ENGINES, EPS, SOLVERS};
use crate::svg::{Chart, Scale, Series};
use std::collections::{BTreeMap, BTreeSet};

/// Returns the best proven lower bound of each instance (of solved and limit rows).
fn best_bounds(records: &[Record]) -> BTreeMap<(String, usize), u64> {
    let mut best: BTreeMap<(String, usize), u64> = BTreeMap::new();
    for r in records {
        if let Some(lb) = r.bound() {
            let e = best.entry((r.scen.clone(), r.k)).or_insert(0);
            *e = (*e).max(lb);
        }
    }
    best
}

/// The configurations of the pictures: rows of `set`, by configuration.
fn plotted<'a>(records: &'a [Record], set: &str) -> BTreeMap<Config, Vec<&'a Record>> {
    let mut groups: BTreeMap<Config, Vec<&Record>> = BTreeMap::new();
    for r in records.iter().filter(|r| r.set == set) {
        groups.entry(r.config).or_default().push(r);
    }
    groups
}

/// Returns the cactus plot of `set`: each configuration's solved runtimes, sorted.
pub fn cactus(records: &[Record], timeout: f64, set: &str) -> Chart {
    let groups = plotted(records, set);
    let mut most = 1;
    let series = groups
        .iter()
        .map(|(config, rs)| {
            let mut t: Vec<f64> = rs.iter().filter(|r| r.solved()).map(|r| r.out.wall_seconds).collect();
            t.sort_by(f64::total_cmp);
            most = most.max(t.len());
            Series {
                name: format!("{config} ({}/{})", t.len(), rs.len()),
                points: t.iter().enumerate().map(|(i, &t)| ((i + 1) as f64, t)).collect(),
            }
        })
        .collect();
    Chart {
        title: format!("Cactus plot: {set} instances solved within a time"),
        x_label: "instances solved".into(),
        y_label: "wall seconds (log)".into(),
        x: Scale::Linear(0.0, most.max(5) as f64),
        y: Scale::Log(0.01, timeout.max(0.1)),
        series,
        dash_each: false,
    }
}

/// Returns the success rate on `set` against the suboptimality bound, from unbounded
/// and 1.1 down to 1.0, one line per solver and engine (default flags and `--jobs`).
pub fn success(records: &[Record], set: &str) -> Chart {
    let mut algos = vec![Algo::Unbounded];
    algos.extend(EPS.iter().rev().map(|e| Algo::Bounded(e)));
    algos.push(Algo::Optimal);
    let labels: Vec<String> = algos
        .iter()
        .map(|a| match a {
            Algo::Unbounded => "unbounded".to_owned(),
            Algo::Optimal => "1.0".to_owned(),
            a => a.label().trim_start_matches("bounded ").to_owned(),
        })
        .collect();
    let groups = plotted(records, set);
    let jobs = default_jobs(groups.keys());
    let mut series = Vec::new();
    for (solver, engine) in SOLVERS.iter().flat_map(|s| ENGINES.iter().map(move |e| (*s, *e))) {
        let mut points = Vec::new();
        let config = |algo: Algo| Config { jobs, ..Config::new(algo, solver).on(engine) };
        for (i, algo) in algos.iter().enumerate() {
            if let Some(rs) = groups.get(&config(*algo)) {
                let ok = rs.iter().filter(|r| r.solved()).count();
                points.push((i as f64, 100.0 * ok as f64 / rs.len() as f64));
            }
        }
        if !points.is_empty() {
            series.push(Series { name: variant(&config(Algo::Optimal)), points });
        }
    }
    // Zoom in on the range the rates span, in steps of 10 percentage points.
    let lowest = series.iter().flat_map(|s| s.points.iter().map(|p| p.1)).fold(100.0, f64::min);
    let low = (((lowest - 5.0) / 10.0).floor() * 10.0).max(0.0);
    Chart {
        title: format!("Success rate against the suboptimality bound ({set} set)"),
        x_label: "suboptimality bound (1 + eps)".into(),
        y_label: "instances solved (%)".into(),
        x: Scale::Categories(labels),
        y: Scale::Linear(low, 100.0),
        series,
        dash_each: true,
    }
}

/// Returns the sorted sums of costs of each suboptimal configuration over the best proven
/// lower bound, on the instances of `set` that every plotted configuration solved.
pub fn costs(records: &[Record], set: &str) -> Chart {
    let best = best_bounds(records);
    let groups: BTreeMap<Config, Vec<&Record>> =
        plotted(records, set).into_iter().filter(|(c, _)| c.algo != Algo::Optimal).collect();
    let solved_by = |rs: &Vec<&Record>| -> BTreeSet<(String, usize)> {
        rs.iter().filter(|r| r.solved()).map(|r| (r.scen.clone(), r.k)).collect()
    };
    let common = groups
        .values()
        .map(solved_by)
        .reduce(|a, b| a.intersection(&b).cloned().collect())
        .unwrap_or_default();
    let mut top: f64 = 1.02;
    let series = groups
        .iter()
        .map(|(config, rs)| {
            let mut v: Vec<f64> = rs
                .iter()
                .filter(|r| r.solved() && common.contains(&(r.scen.clone(), r.k)))
                .filter_map(|r| {
                    let lb = *best.get(&(r.scen.clone(), r.k))?;
                    Some(if lb == 0 { 1.0 } else { r.out.sum_of_costs? as f64 / lb as f64 })
                })
                .collect();
            v.sort_by(f64::total_cmp);
            top = top.max(v.last().copied().unwrap_or(1.0));
            Series {
                name: config.to_string(),
                points: v.iter().enumerate().map(|(i, &x)| ((i + 1) as f64, x)).collect(),
            }
        })
        .collect();
    Chart {
        title: format!(
            "Sorted sums of costs / best lower bound ({} {set} instances all solved)",
            common.len()
        ),
        x_label: "instances (sorted by ratio)".into(),
        y_label: "sum of costs / best lower bound".into(),
        x: Scale::Linear(0.0, common.len().max(5) as f64),
        y: Scale::Linear(1.0, (top * 100.0).ceil() / 100.0),
        series,
        dash_each: false,
    }
}
