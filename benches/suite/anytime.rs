//! The anytime report: for every frontier instance with an anytime row, the cost of
//! our first plan, at half the timeout and at the end, beside LaCAM3's first plan and
//! its plan at the end (`lacam3`, `lacam3 anytime`), each with every core and pinned to
//! one; and a picture per instance of cost against time (`anytime-SCEN-KK-CORES.svg`).
//! Our times come from the plan file's `bounds` (the row's `curve`); LaCAM3 says its
//! first plan's time and its end, nothing between.

use crate::matrix::{Algo, Config};
use crate::report::Record;
use crate::run::cost_at;
use crate::svg::{Chart, Scale, Series};
use std::collections::BTreeMap;
use std::fmt::Write;

/// One instance and core count: its rows by role.
#[derive(Default)]
struct Instance<'a> {
    /// `anytime embedded`.
    ours: Option<&'a Record>,
    /// `unbounded embedded`: our one plan as a user asks for one.
    unbounded: Option<&'a Record>,
    /// `lacam3`: its first plan.
    lacam_first: Option<&'a Record>,
    /// `lacam3 anytime`.
    lacam_end: Option<&'a Record>,
}

/// (scen, K, cores) of the frontier rows that ran.
type Key = (String, usize, u8);

fn instances(records: &[Record]) -> BTreeMap<Key, Instance<'_>> {
    let mut out: BTreeMap<Key, Instance> = BTreeMap::new();
    for r in records.iter().filter(|r| crate::frontier::is_frontier(r.set) && r.out.ran) {
        let c = &r.config;
        let i = out.entry((r.scen.clone(), r.k, c.cores)).or_default();
        match (c.peer, c.anytime) {
            (None, true) => i.ours = Some(r),
            // Pinned or not, with the default flags.
            (None, false) if c.algo == Algo::Unbounded && Config { cores: 0, ..*c }.default_flags() => {
                i.unbounded = Some(r)
            }
            (Some("lacam3"), false) => i.lacam_first = Some(r),
            (Some("lacam3"), true) => i.lacam_end = Some(r),
            _ => {}
        }
    }
    out.retain(|_, i| i.ours.is_some());
    out
}

fn cores(c: u8) -> &'static str {
    if c == 1 {
        "1"
    } else {
        "all"
    }
}

/// Returns `cost (s)`, or empty.
fn at(point: Option<(f64, u64)>) -> String {
    point.map_or(String::new(), |(s, c)| format!("{c} ({s:.2} s)"))
}

fn ratio(a: Option<u64>, b: Option<u64>) -> String {
    match (a, b) {
        (Some(a), Some(b)) if b > 0 => format!("{:.3}", a as f64 / b as f64),
        _ => String::new(),
    }
}

/// Returns a row's plan, if it has one: the last point of its curve (ours: from the
/// search's start; a peer's: its own seconds).
fn plan(r: Option<&Record>) -> Option<(f64, u64)> {
    r.filter(|r| r.answered())?.out.curve.last().copied()
}

/// Returns the Markdown table of every instance with an anytime row (empty if none).
pub fn table(records: &[Record], timeout: f64) -> String {
    let all = instances(records);
    if all.is_empty() {
        return String::new();
    }
    let half = timeout / 2.0;
    let mut s = format!(
        "| scen | K | cores | unbounded | first plan | LaCAM3 first plan | first / LaCAM3's | at {half} s | at the end | LaCAM3 at the end | at {half} s / LaCAM3's end | end / LaCAM3's end |\n\
         |---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n"
    );
    for ((scen, k, c), i) in &all {
        let curve = i.ours.map_or(&[][..], |r| &r.out.curve[..]);
        let first = curve.first().copied();
        let mid = cost_at(curve, half);
        let end = plan(i.ours);
        let (lacam_first, lacam_end) = (plan(i.lacam_first), plan(i.lacam_end));
        let _ = writeln!(
            s,
            "| {scen} | {k} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            cores(*c),
            at(plan(i.unbounded)),
            at(first),
            at(lacam_first),
            ratio(first.map(|p| p.1), lacam_first.map(|p| p.1)),
            mid.map_or(String::new(), |c| c.to_string()),
            end.map_or(String::new(), |p| p.1.to_string()),
            lacam_end.map_or(String::new(), |p| p.1.to_string()),
            ratio(mid, lacam_end.map(|p| p.1)),
            ratio(end.map(|p| p.1), lacam_end.map(|p| p.1)),
        );
    }
    s
}

/// Returns the cost-against-time picture of each instance with an anytime row: ours as
/// a step line from its first plan to the end, LaCAM3's from its first plan to its end.
pub fn charts(records: &[Record], timeout: f64) -> Vec<(String, Chart)> {
    let mut out = Vec::new();
    for ((scen, k, c), i) in instances(records) {
        let mut series = Vec::new();
        if let Some(r) = i.ours.filter(|r| !r.out.curve.is_empty()) {
            let mut points = Vec::new();
            for (j, &(s, cost)) in r.out.curve.iter().enumerate() {
                if j > 0 {
                    points.push((s, points.last().map_or(cost as f64, |p: &(f64, f64)| p.1)));
                }
                points.push((s, cost as f64));
            }
            if let Some(end) = plan(Some(r)) {
                points.push((end.0, end.1 as f64));
            }
            series.push(Series { name: "mapf-sat anytime".into(), points });
        }
        let lacam: Vec<(f64, f64)> = [plan(i.lacam_first), plan(i.lacam_end)]
            .into_iter()
            .flatten()
            .map(|(s, c)| (s, c as f64))
            .collect();
        if !lacam.is_empty() {
            series.push(Series { name: "LaCAM3 first plan, end".into(), points: lacam });
        }
        let costs = series.iter().flat_map(|s| s.points.iter().map(|p| p.1));
        let (lo, hi) = costs.fold((f64::MAX, 0.0f64), |(lo, hi), c| (lo.min(c), hi.max(c)));
        if series.is_empty() || hi <= 0.0 {
            continue;
        }
        let pad = ((hi - lo) * 0.05).max(1.0);
        out.push((
            format!("anytime-{scen}-{k}-{}.svg", if c == 1 { "one-core" } else { "all-cores" }),
            Chart {
                title: format!("{scen}, K = {k}, {} cores: sum of costs against time", cores(c)),
                x_label: "seconds (log)".into(),
                y_label: "sum of costs".into(),
                x: Scale::Log(0.01, timeout.max(0.1) * 1.2),
                y: Scale::Linear((lo - pad).max(0.0).floor(), (hi + pad).ceil()),
                series,
                dash_each: true,
            },
        ));
    }
    out
}
