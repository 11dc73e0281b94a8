//! The engines side by side: the default engine against the classic loop on the rows both
//! ran.

use super::{pass, Record};
use crate::matrix::Config;
use std::collections::BTreeMap;
use std::fmt::Write;

/// Returns the no-regression check (empty unless both engines ran rows of the
/// dense or large sets): each row the default engine and the classic loop both have,
/// the rows each solved, the rows only the classic loop solved (a regression), and the
/// geometric mean of the time ratio over the rows both solved where either took 0.1 s or
/// more (below that, process start-up dominates).
pub fn engines_table(records: &[Record]) -> String {
    // Each engine's own default cardinality only: a row and its twin differ in the engine.
    let of = |engine: &'static str| {
        records.iter().filter(move |r| {
            matches!(r.set, "dense" | "large") && r.config.engine == engine && r.config.on(engine) == r.config
        })
    };
    let classic: BTreeMap<(&str, &str, usize, Config), &Record> =
        of("classic").map(|r| ((r.set, r.scen.as_str(), r.k, r.config.on("default")), r)).collect();
    let pairs: Vec<(&Record, &Record)> = of("default")
        .filter_map(|r| classic.get(&(r.set, r.scen.as_str(), r.k, r.config)).map(|c| (r, *c)))
        .collect();
    if pairs.is_empty() {
        return String::new();
    }
    let solved = |pick: fn(&(&Record, &Record)) -> bool| pairs.iter().filter(|p| pick(p)).count();
    let lost: Vec<String> =
        pairs.iter().filter(|(d, c)| c.solved() && !d.solved()).map(|(d, _)| d.id()).collect();
    let timed: Vec<f64> = pairs
        .iter()
        .filter(|(d, c)| d.solved() && c.solved() && d.out.wall_seconds.max(c.out.wall_seconds) >= 0.1)
        .map(|(d, c)| (d.out.wall_seconds / c.out.wall_seconds.max(1e-3)).ln())
        .collect();
    let mut s =
        String::from("| figure | default engine | classic | target | met |\n|---|---:|---:|---|---|\n");
    let _ = writeln!(
        s,
        "| rows solved (of {} both have) | {} | {} | every row classic solves | {} |",
        pairs.len(),
        solved(|(d, _)| d.solved()),
        solved(|(_, c)| c.solved()),
        pass(lost.is_empty())
    );
    if !lost.is_empty() {
        let _ = writeln!(s, "| solved by classic only | {} | | none | |", lost.join(", "));
    }
    let (geo, met) = if timed.is_empty() {
        ("no such rows".to_owned(), "")
    } else {
        let geo = (timed.iter().sum::<f64>() / timed.len() as f64).exp();
        (format!("{geo:.2}x"), pass(geo <= 1.0 + 1e-9))
    };
    let _ = writeln!(
        s,
        "| geomean wall time default / classic, {} rows both solved, either >= 0.1 s | {geo} | 1.00x | <= 1.00x | {met} |",
        timed.len()
    );
    s
}
