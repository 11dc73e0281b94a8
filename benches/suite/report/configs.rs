//! The configurations table: per set and configuration, rows solved, PAR2, median time,
//! the largest encoding share and peak memory.

use super::Record;
use std::collections::BTreeMap;
use std::fmt::Write;

/// Returns the per-configuration table of each set.
pub fn configs_table(records: &[Record], timeout: f64) -> String {
    let mut groups: BTreeMap<(&str, String), Vec<&Record>> = BTreeMap::new();
    for r in records {
        groups.entry((r.set, r.config.to_string())).or_default().push(r);
    }
    let mut s = String::from(
        "| set | configuration | rows | solved | success | PAR2 s | median s (solved) | max enc+write % of work | max peak MiB |\n\
         |---|---|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for ((set, label), rs) in &groups {
        let solved: Vec<&&Record> = rs.iter().filter(|r| r.solved()).collect();
        let mut times: Vec<f64> = solved.iter().map(|r| r.out.wall_seconds).collect();
        times.sort_by(f64::total_cmp);
        let median = times.get(times.len() / 2).map_or(String::new(), |t| format!("{t:.2}"));
        // PAR2: mean time, an unsolved row counting twice the limit.
        let par2 =
            rs.iter().map(|r| if r.solved() { r.out.wall_seconds } else { 2.0 * timeout }).sum::<f64>()
                / rs.len() as f64;
        let share = rs.iter().filter_map(|r| r.out.encode_share()).fold(0.0, f64::max);
        let peak = rs.iter().map(|r| r.out.peak_mib).fold(0.0, f64::max);
        let _ = writeln!(
            s,
            "| {set} | {label} | {} | {} | {:.0}% | {par2:.1} | {median} | {:.1} | {peak:.0} |",
            rs.len(),
            solved.len(),
            100.0 * solved.len() as f64 / rs.len() as f64,
            100.0 * share
        );
    }
    s
}
