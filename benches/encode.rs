//! Encoder and DIMACS writer throughput on large instances: prints a Markdown table.
//!
//! `cargo bench --bench encode` (instances from ../shared/benchmarks/movingai, or the
//! folder in MAPF_SAT_BENCHMARKS). Each row: distances + MDDs + clauses, then writing
//! the DIMACS text to memory, best of 3 runs.

use mapf_sat::algorithm::{Algorithm, Eps};
use mapf_sat::distances::Distances;
use mapf_sat::encode::{self, Params};
use mapf_sat::instance::movingai;
use mapf_sat::Model;
use std::path::PathBuf;
use std::time::Instant;

fn main() {
    let root = std::env::var_os("MAPF_SAT_BENCHMARKS").map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/benchmarks/movingai"),
        PathBuf::from,
    );
    let rows: &[(&str, usize, u32)] = &[
        ("random-32-32-10-random-1", 50, 5),
        ("den520d-random-1", 100, 0),
        ("den520d-random-1", 100, 4),
        ("brc202d-random-1", 100, 2),
    ];
    println!("| instance | K | Delta | vars | clauses | encode s | write s | MB | MB/s | Mclauses/s |");
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for &(name, k, delta) in rows {
        let scen = root.join("scen").join(format!("{name}.scen"));
        let instance = match movingai::load(None, &scen, Some(k)) {
            Ok(i) => i,
            Err(e) => {
                eprintln!("skipping {name}: {e}");
                continue;
            }
        };
        let (mut best_enc, mut best_write, mut last) = (f64::MAX, f64::MAX, None);
        for _ in 0..3 {
            let t0 = Instant::now();
            let dist = Distances::new(&instance).expect("distances");
            let params =
                Params::iteration(Model::Standard, Algorithm::Optimal, Eps::ZERO, &dist, delta, None)
                    .expect("a horizon that fits");
            let enc = encode::encode(&instance, &dist, &params).expect("encode");
            let t1 = Instant::now();
            let mut out = Vec::with_capacity(1 << 20);
            enc.cnf.write_dimacs(&[], &mut out).expect("write");
            let t2 = Instant::now();
            best_enc = best_enc.min((t1 - t0).as_secs_f64());
            best_write = best_write.min((t2 - t1).as_secs_f64());
            last = Some((enc.cnf.num_vars(), enc.cnf.num_clauses(), out.len()));
        }
        let (vars, clauses, bytes) = last.expect("ran");
        let mb = bytes as f64 / 1e6;
        println!(
            "| {name} | {k} | {delta} | {vars} | {clauses} | {best_enc:.3} | {best_write:.3} | {mb:.1} | {:.0} | {:.1} |",
            mb / best_write,
            clauses as f64 / best_write / 1e6
        );
    }
}
