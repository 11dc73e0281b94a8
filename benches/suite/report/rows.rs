//! The rows table: one line per row, streamed to stdout as rows finish and written at the
//! end of the summary.

use super::{opt, thousands, Record};
use mapf_sat::batch::Status;

/// The header of the rows table.
pub const ROWS_HEADER: &str = "| instance | K | configuration | status | SoC | LB | SoC/LB | makespan | wall s | enc+write % of work | vars | clauses | iters | peak MiB |\n|---|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|";

/// Returns one line of the rows table.
pub fn row_line(r: &Record) -> String {
    let o = &r.out;
    let status = match o.status() {
        _ if !o.ran => o.word().to_owned(),
        Status::Invalid => format!("**INVALID: {}**", o.note().replace('|', "/")),
        s @ (Status::Error | Status::Unsolvable) => format!("{}: {}", s.word(), o.note().replace('|', "/")),
        s => s.word().to_owned(),
    };
    let ratio = r.ratio().map_or(String::new(), |x| format!("{x:.3}"));
    let ran = o.ran;
    format!(
        "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
        r.scen,
        r.k,
        r.config,
        status,
        opt(o.sum_of_costs),
        opt(o.lower_bound),
        ratio,
        opt(o.makespan),
        if ran { format!("{:.2}", o.wall_seconds) } else { String::new() },
        o.encode_share().map_or(String::new(), |x| format!("{:.1}", 100.0 * x)),
        o.variables.map_or(String::new(), thousands),
        o.clauses.map_or(String::new(), thousands),
        if ran { o.iterations.to_string() } else { String::new() },
        if ran { format!("{:.0}", o.peak_mib) } else { String::new() },
    )
}

/// Returns the rows table.
pub fn rows_table(records: &[Record]) -> String {
    let mut s = format!("{ROWS_HEADER}\n");
    for r in records {
        s.push_str(&row_line(r));
        s.push('\n');
    }
    s
}
