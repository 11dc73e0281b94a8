//! `results.csv`: the rows written out, and read back for `--report`.

use super::{opt, Record};
use crate::matrix::{Algo, Config, ENGINES, EPS, PEERS, SOLVERS, TECHNIQUES};
use crate::run::Outcome;
use mapf_sat::batch::{self, csvline, Status};

/// The CSV's header line.
pub const CSV_HEADER: &str =
    "set,map,scen,k,algorithm,eps,model,solver,cardinality,amo,one_position,jobs,engine,technique,status,\
solved,sum_of_costs,lower_bound,ratio,makespan,wall_seconds,encode_seconds,write_seconds,solve_seconds,\
encode_share,variables,clauses,iterations,peak_mib,load1,runs,message,anytime,peer,cores,curve";

/// Returns `results.csv`.
pub fn csv(records: &[Record]) -> String {
    let mut s = String::from(CSV_HEADER);
    s.push('\n');
    for r in records {
        let o = &r.out;
        let c = &r.config;
        let ratio = r.ratio().map_or(String::new(), |x| format!("{x:.4}"));
        let fields = [
            r.set.to_owned(),
            r.map.to_owned(),
            r.scen.clone(),
            r.k.to_string(),
            c.algo.name().to_owned(),
            match c.algo {
                Algo::Bounded(e) => e.to_owned(),
                _ => String::new(),
            },
            c.model.to_owned(),
            c.solver.to_owned(),
            c.cardinality.unwrap_or("").to_owned(),
            c.amo.to_owned(),
            c.one_position.to_string(),
            c.jobs.to_string(),
            c.engine.to_owned(),
            c.technique.unwrap_or("").to_owned(),
            o.word().to_owned(),
            r.solved().to_string(),
            opt(o.sum_of_costs),
            opt(o.lower_bound),
            ratio,
            opt(o.makespan),
            format!("{:.3}", o.wall_seconds),
            format!("{:.3}", o.encode_seconds),
            format!("{:.3}", o.write),
            format!("{:.3}", o.solve_seconds),
            o.encode_share().map_or(String::new(), |x| format!("{x:.4}")),
            opt(o.variables),
            opt(o.clauses),
            o.iterations.to_string(),
            format!("{:.1}", o.peak_mib),
            format!("{:.2}", r.load),
            o.runs.iter().map(|w| format!("{w:.3}")).collect::<Vec<_>>().join(";"),
            o.note().to_owned(),
            c.anytime.to_string(),
            c.peer.unwrap_or("").to_owned(),
            c.cores.to_string(),
            o.curve.iter().map(|(s, c)| format!("{s:.3}:{c}")).collect::<Vec<_>>().join(";"),
        ];
        s.push_str(&csvline::line(&fields));
        s.push('\n');
    }
    s
}

/// Returns a `&'static str` equal to `s`: one of `known`, or a leaked copy.
fn intern(s: &str, known: &[&'static str]) -> &'static str {
    known.iter().copied().find(|k| *k == s).unwrap_or_else(|| Box::leak(s.to_owned().into_boxed_str()))
}

/// Reads the records of a `results.csv` back, for `--report`. Per-iteration times are
/// not in the file: each record gets as many iterations as it had, the first holding
/// the total encode and solve seconds and the last the formula's size. A file without
/// a `jobs` column is from before `--jobs`, when every row solved one Delta at a time:
/// its rows get `--jobs 1`. A file without an `engine` column is from before the
/// default engine, measured with the paper's loop: its rows get `--engine classic` (and
/// no technique switched off). An empty `cardinality` passed none. The encoding share is
/// read as stored, not computed from the rounded seconds, except in those old files,
/// which stored another definition.
pub fn from_csv(text: &str) -> Result<Vec<Record>, String> {
    let mut lines = text.lines();
    let header: Vec<String> = csvline::split(lines.next().ok_or("empty file")?).map_err(|e| e.to_string())?;
    let col = |name: &str| header.iter().position(|h| h == name).ok_or(format!("no column {name}"));
    let jobs_col = col("jobs").ok();
    let engine_col = col("engine").ok();
    let technique_col = col("technique").ok();
    let (anytime_col, peer_col, cores_col) = (col("anytime").ok(), col("peer").ok(), col("cores").ok());
    let curve_col = col("curve").ok();
    // Before `--jobs` the stored share was (encode + write) / wall: compute those again.
    let share_col = jobs_col.and(col("encode_share").ok());
    let names = [
        "set",
        "map",
        "scen",
        "k",
        "algorithm",
        "eps",
        "model",
        "solver",
        "cardinality",
        "amo",
        "one_position",
        "status",
        "sum_of_costs",
        "lower_bound",
        "makespan",
        "wall_seconds",
        "encode_seconds",
        "write_seconds",
        "solve_seconds",
        "variables",
        "clauses",
        "iterations",
        "peak_mib",
        "load1",
        "runs",
        "message",
    ];
    let idx: Vec<usize> = names.iter().map(|n| col(n)).collect::<Result<_, _>>()?;
    let mut out = Vec::new();
    for (n, line) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let f = csvline::split(line).map_err(|e| format!("line {}: {e}", n + 2))?;
        let get = |i: usize| f.get(idx[i]).map_or("", String::as_str);
        let optional = |c: Option<usize>| c.and_then(|c| f.get(c)).map(String::as_str);
        let num = |i: usize| get(i).parse::<f64>().unwrap_or(0.0);
        let int = |i: usize| get(i).parse::<u64>().ok();
        let jobs = match jobs_col {
            Some(j) => {
                let j = f.get(j).map_or("", String::as_str);
                j.parse().map_err(|_| format!("line {}: bad jobs {j}", n + 2))?
            }
            None => 1,
        };
        let algo = match get(4) {
            "optimal" => Algo::Optimal,
            "bounded" => Algo::Bounded(intern(get(5), &EPS)),
            "unbounded" => Algo::Unbounded,
            a => return Err(format!("line {}: unknown algorithm {a}", n + 2)),
        };
        let config = Config {
            algo,
            solver: intern(get(7), &SOLVERS),
            cardinality: Some(get(8))
                .filter(|c| !c.is_empty())
                .map(|c| intern(c, &["seqcounter", "totalizer"])),
            amo: intern(get(9), &["by-size", "pairwise", "ladder"]),
            one_position: get(10) == "true",
            jobs,
            model: intern(get(6), &["standard", "pebble"]),
            engine: intern(optional(engine_col).unwrap_or("classic"), &ENGINES),
            technique: optional(technique_col).filter(|t| !t.is_empty()).map(|t| intern(t, &TECHNIQUES)),
            anytime: optional(anytime_col) == Some("true"),
            peer: optional(peer_col).filter(|p| !p.is_empty()).map(|p| intern(p, &PEERS)),
            cores: optional(cores_col).and_then(|c| c.parse().ok()).unwrap_or(0),
        };
        // mapf-batch's words, and those of files written before the suite used them.
        let status = match get(11) {
            "skipped" => None,
            "timeout" => Some(Status::Limit),
            "INVALID" => Some(Status::Invalid),
            "failed" => Some(Status::Error),
            word => Some(
                Status::ALL
                    .into_iter()
                    .find(|s| s.word() == word)
                    .ok_or_else(|| format!("line {}: unknown status {word:?}", n + 2))?,
            ),
        };
        let row = batch::Outcome {
            status,
            sum_of_costs: int(12),
            lower_bound: int(13),
            makespan: int(14),
            wall_seconds: num(15),
            iterations: int(21).unwrap_or(0),
            encode_seconds: num(16),
            solve_seconds: num(18),
            variables: int(19),
            clauses: int(20),
            peak_mib: num(22),
            message: get(25).to_owned(),
            ..batch::Outcome::default()
        };
        let o = Outcome {
            ran: status.is_some(),
            row,
            write: num(17),
            runs: get(24).split(';').filter_map(|w| w.parse().ok()).collect(),
            stored_share: share_col.and_then(|c| f.get(c)).and_then(|x| x.parse().ok()),
            tracker: None,
            curve: optional(curve_col)
                .unwrap_or("")
                .split(';')
                .filter_map(|p| {
                    let (s, c) = p.split_once(':')?;
                    Some((s.parse().ok()?, c.parse().ok()?))
                })
                .collect(),
        };
        out.push(Record {
            set: intern(
                get(0),
                &[
                    "dense",
                    "large",
                    "targets",
                    "ablation",
                    "hard",
                    "engine-ablation",
                    "lazy-conflicts",
                    "frontier-bounded",
                    "frontier-unbounded",
                    "frontier-crowded",
                ],
            ),
            config,
            map: intern(get(1), &[]),
            scen: get(2).to_owned(),
            k: get(3).parse().map_err(|_| format!("line {}: bad k", n + 2))?,
            load: num(23),
            out: o,
        });
    }
    Ok(out)
}
