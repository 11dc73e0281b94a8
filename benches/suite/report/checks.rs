//! The consistency checks across rows.

use super::Record;
use crate::matrix::Algo;
use mapf_sat::batch::Status;
use std::collections::{BTreeMap, BTreeSet};

/// Returns the consistency problems across rows (empty when all is well). Peer rows are
/// left out: their plans are not validated, and their costs and bounds are theirs.
pub fn checks(records: &[Record]) -> Vec<String> {
    let mut problems = Vec::new();
    let records: Vec<&Record> = records.iter().filter(|r| r.config.peer.is_none()).collect();
    for r in &records {
        if r.out.status() == Status::Invalid {
            problems.push(format!("INVALID plan: {}: {}", r.id(), r.out.note()));
        }
    }
    // Limit rows too: the bound a limit result reports must not exceed the optimum either.
    let mut by_instance: BTreeMap<(&str, usize, &str), Vec<&Record>> = BTreeMap::new();
    for r in records.iter().copied().filter(|r| r.bound().is_some()) {
        by_instance.entry((r.scen.as_str(), r.k, r.config.model)).or_default().push(r);
    }
    for ((scen, k, _), rs) in by_instance {
        let max_lb = rs.iter().filter_map(|r| r.bound().map(|l| (l, r))).max_by_key(|x| x.0);
        let min_soc = rs.iter().filter_map(|r| r.cost().map(|s| (s, r))).min_by_key(|x| x.0);
        if let (Some((lb, a)), Some((soc, b))) = (max_lb, min_soc) {
            if lb > soc {
                problems.push(format!(
                    "{scen} K={k}: lower bound {lb} ({}) exceeds the cost {soc} of a plan ({})",
                    a.config, b.config
                ));
            }
        }
        let optimal: BTreeSet<u64> = rs
            .iter()
            .filter(|r| r.solved() && r.config.algo == Algo::Optimal)
            .filter_map(|r| r.out.sum_of_costs)
            .collect();
        if optimal.len() > 1 {
            problems.push(format!("{scen} K={k}: optimal rows disagree on the optimum: {optimal:?}"));
        }
    }
    problems
}
