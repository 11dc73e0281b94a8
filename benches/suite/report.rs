//! Turns the rows into the outputs: `results.csv`, the Markdown tables (rows,
//! configurations, targets, the engines side by side, the hard rows' targets, the
//! ablations, checks) and the three pictures.
//!
//! Cross-checks that make a bug loud: every plan was validated by `mapf-validate` (an
//! invalid one is an `INVALID` row), and across rows of one instance no proven lower
//! bound (a limit row's too) may exceed any plan's cost, and all optimal rows must agree
//! on the cost.

use crate::matrix::{Algo, Config, DEFAULT_JOBS, ENGINES, EPS, HARD, PEERS, SOLVERS, TECHNIQUES};
use crate::run::Outcome;
use crate::svg::{Chart, Scale, Series};
use mapf_sat::batch::{self, csvline, Status};
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write;

/// One row of the matrix and what it measured.
#[derive(Debug, Clone)]
pub struct Record {
    /// `dense`, `large`, `targets`, `ablation`, `hard` or `engine-ablation`.
    pub set: &'static str,
    /// The configuration.
    pub config: Config,
    /// Map name.
    pub map: &'static str,
    /// Scen file stem.
    pub scen: String,
    /// Agents.
    pub k: usize,
    /// The 1-minute load average just before the row ran.
    pub load: f64,
    /// The measurements.
    pub out: Outcome,
}

impl Record {
    /// Returns the row's id: `empty-8-8-random-1 K=24 optimal embedded`, `... embedded jobs-1`
    /// (`--filter` matches it with the set in front).
    pub fn id(&self) -> String {
        format!("{} K={} {}", self.scen, self.k, self.config)
    }

    fn solved(&self) -> bool {
        self.out.solved()
    }

    /// Returns whether the row answered its instance: an anytime row (ours or LaCAM3's)
    /// when it wrote a plan, even at its limit (exit 4 with its best plan); any other row
    /// when it solved it (a bounded or optimal row proved its bound).
    pub fn answered(&self) -> bool {
        self.out.answered(self.config.anytime)
    }

    /// Returns the lower bound the row proved: a solved row's, or the one a limit
    /// result reports (`mapf-drive` exit 4).
    pub fn bound(&self) -> Option<u64> {
        let limit = self.out.ran && self.out.status() == Status::Limit;
        self.out.lower_bound.filter(|_| self.solved() || limit)
    }

    /// Returns the cost of a plan the row found and `mapf-validate` accepted: a solved
    /// row's, or the best plan of a limit result.
    pub fn cost(&self) -> Option<u64> {
        self.out.sum_of_costs.filter(|_| self.bound().is_some())
    }

    /// Returns sum of costs over the row's own lower bound, if it has both.
    pub fn ratio(&self) -> Option<f64> {
        match (self.out.sum_of_costs, self.out.lower_bound) {
            (Some(s), Some(l)) if l > 0 => Some(s as f64 / l as f64),
            _ => None,
        }
    }
}

fn opt<T: ToString>(v: Option<T>) -> String {
    v.map_or(String::new(), |v| v.to_string())
}

/// The CSV's header line.
pub const CSV_HEADER: &str =
    "set,map,scen,k,algorithm,eps,model,solver,cardinality,amo,one_position,jobs,engine,technique,status,\
solved,sum_of_costs,lower_bound,ratio,makespan,wall_seconds,encode_seconds,write_seconds,solve_seconds,\
encode_share,variables,clauses,iterations,peak_mib,load1,runs,message,anytime,peer";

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
    let (anytime_col, peer_col) = (col("anytime").ok(), col("peer").ok());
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

/// Returns `1,234,567`.
pub fn thousands(n: u64) -> String {
    let s = n.to_string();
    let mut out = String::new();
    for (i, ch) in s.chars().enumerate() {
        if i > 0 && (s.len() - i) % 3 == 0 {
            out.push(',');
        }
        out.push(ch);
    }
    out
}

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

/// The product owner's peer figures (2 cores, 60 s limit).
struct Peer {
    what: &'static str,
    scen: &'static str,
    k: usize,
    algo: Algo,
    peer: &'static str,
    kind: Kind,
    figure: f64,
    goal: Option<f64>,
}

#[derive(PartialEq)]
enum Kind {
    Clauses,
    Seconds,
    Cost,
}

fn peers() -> Vec<Peer> {
    let r = "random-32-32-10-random-1";
    let e = "empty-8-8-random-1";
    let p = |what, scen, k, algo, peer, kind, figure, goal| Peer {
        what,
        scen,
        k,
        algo,
        peer,
        kind,
        figure,
        goal,
    };
    vec![
        p("clauses, K=20", r, 20, Algo::Optimal, "MAPF-encodings", Kind::Clauses, 19_093.0, Some(0.8)),
        p("clauses, K=20", r, 20, Algo::Optimal, "reLOC", Kind::Clauses, 65_060.0, None),
        p("clauses, K=30", r, 30, Algo::Optimal, "MAPF-encodings", Kind::Clauses, 28_376.0, Some(0.8)),
        p("clauses, K=30", r, 30, Algo::Optimal, "reLOC", Kind::Clauses, 93_703.0, None),
        p("clauses, K=50", r, 50, Algo::Optimal, "MAPF-encodings", Kind::Clauses, 321_732.0, Some(0.8)),
        p("time, K=50", r, 50, Algo::Optimal, "MAPF-encodings", Kind::Seconds, 1.3, Some(0.43 / 1.3)),
        p("time, K=50", r, 50, Algo::Optimal, "reLOC", Kind::Seconds, 3.6, None),
        p("time, K=60", r, 60, Algo::Optimal, "MAPF-encodings", Kind::Seconds, 26.5, Some(5.0 / 26.5)),
        p("time, K=60 (peer timed out)", r, 60, Algo::Optimal, "reLOC", Kind::Seconds, 60.0, None),
        p("cost, K=60 (optimum)", r, 60, Algo::Optimal, "MAPF-encodings", Kind::Cost, 1338.0, Some(1.0)),
        p("time, K=32 bounded 1.1", e, 32, Algo::Bounded("0.1"), "reLOC eMDD-SAT", Kind::Seconds, 53.0, None),
        p("cost, K=32 bounded 1.1", e, 32, Algo::Bounded("0.1"), "reLOC eMDD-SAT", Kind::Cost, 178.0, None),
    ]
}

/// Returns the targets table: each peer figure beside ours, as a ratio.
pub fn targets_table(records: &[Record]) -> String {
    let mut s = String::from(
        "| figure | peer | peer figure | ours (solver) | ours | ratio | target ratio | met |\n\
         |---|---|---:|---|---:|---:|---:|---|\n",
    );
    for p in peers() {
        let rows: Vec<&Record> = records
            .iter()
            .filter(|r| r.scen == p.scen && r.k == p.k && r.config.algo == p.algo && r.config.default_flags())
            .filter(|r| !matches!(r.set, "ablation" | "engine-ablation" | "lazy-conflicts"))
            .collect();
        // The default --jobs first; other --jobs only for times (the formulas and the
        // plan are the same).
        let mut jobs: Vec<u8> = rows.iter().map(|r| r.config.jobs).collect();
        jobs.sort_by_key(|&j| (j != DEFAULT_JOBS, j));
        jobs.dedup();
        if p.kind != Kind::Seconds {
            jobs.truncate(1);
        }
        // The formulas depend on the engine, not on the solver: one clauses line per engine.
        let mut seen = BTreeSet::new();
        let jobs = &jobs;
        let each = ENGINES
            .iter()
            .flat_map(|e| SOLVERS.iter().flat_map(move |s| jobs.iter().map(move |j| (*e, *s, *j))));
        for (engine, solver, j) in each {
            if p.kind == Kind::Clauses && seen.contains(engine) {
                continue;
            }
            let mine = || {
                rows.iter()
                    .filter(|r| r.config.engine == engine && r.config.solver == solver && r.config.jobs == j)
            };
            let Some(r) = mine().find(|r| r.solved()).copied() else {
                if let Some(r) = mine().next() {
                    let _ = writeln!(
                        s,
                        "| {} | {} | {} | {} | {} | | {} | no |",
                        p.what,
                        p.peer,
                        fig(&p.kind, p.figure),
                        variant(&r.config),
                        r.out.word(),
                        p.goal.map_or(String::new(), |g| format!("<= {g:.2}"))
                    );
                }
                continue;
            };
            seen.insert(engine);
            let ours = match p.kind {
                Kind::Clauses => r.out.clauses.map_or(0.0, |c| c as f64),
                Kind::Seconds => r.out.wall_seconds,
                Kind::Cost => r.out.sum_of_costs.unwrap_or(0) as f64,
            };
            let ratio = ours / p.figure;
            let met =
                p.goal.map_or(
                    String::new(),
                    |g| if ratio <= g + 1e-9 { "yes".into() } else { "**no**".into() },
                );
            let who = match (&p.kind, engine) {
                (Kind::Clauses, "default") => "(any)".to_owned(),
                (Kind::Clauses, engine) => format!("(any) {engine}"),
                _ => variant(&r.config),
            };
            let _ = writeln!(
                s,
                "| {} | {} | {} | {who} | {} | {ratio:.3} | {} | {met} |",
                p.what,
                p.peer,
                fig(&p.kind, p.figure),
                fig(&p.kind, ours),
                p.goal.map_or(String::new(), |g| format!("<= {g:.2}"))
            );
        }
    }
    let shares: Vec<(f64, &Record)> = records
        .iter()
        .filter(|r| r.set != "ablation")
        .filter_map(|r| r.out.encode_share().map(|x| (x, r)))
        .collect();
    for (what, min_wall) in [("every row", 0.0), ("rows over 1 s", 1.0)] {
        let rows: Vec<&(f64, &Record)> =
            shares.iter().filter(|(_, r)| r.out.wall_seconds >= min_wall).collect();
        let over = rows.iter().filter(|(x, _)| *x > 0.10).count();
        if let Some((worst, r)) = rows.iter().max_by(|a, b| a.0.total_cmp(&b.0)) {
            let _ = writeln!(
                s,
                "| encoding + writing share of the work (encode + write + solver), worst of {what} ({}, {:.2} s) | | | | {:.1}% | | <= 10% | {} |",
                r.id(),
                r.out.wall_seconds,
                100.0 * worst,
                if over == 0 { "yes".to_owned() } else { format!("**no** ({over} of {} rows above)", rows.len()) }
            );
        }
    }
    s
}

fn fig(kind: &Kind, v: f64) -> String {
    match kind {
        Kind::Seconds => format!("{v:.2} s"),
        _ => thousands(v.round() as u64),
    }
}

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

/// Returns issue 11's no-regression check (empty unless both engines ran rows of the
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

fn pass(ok: bool) -> &'static str {
    if ok {
        "PASS"
    } else {
        "**FAIL**"
    }
}

/// The rows of [`HARD`] that CBSH2-RTC does not prove in 60 s, with the lower bound it
/// reached (issue 11's table, scen 1).
const CBSH_BOUNDS: [(&str, usize, u64); 4] =
    [("empty-8-8", 32, 174), ("room-32-32-4", 40, 1159), ("maze-32-32-2", 30, 1708), ("den520d", 100, 16649)];

/// Issue 11's time targets for the default engine, optimal, scen 1: map, K, seconds.
const HARD_SECONDS: [(&str, usize, f64); 3] =
    [("random-32-32-20", 50, 10.0), ("random-32-32-10", 100, 10.0), ("warehouse-10-20-10-2-1", 100, 1.0)];

/// Returns issue 11's targets over the `hard` rows (empty without any), each with its
/// target and PASS or FAIL, then the first scen's rows with both engines side by side:
/// time, cost and lower bound, of limit rows too.
pub fn hard_table(records: &[Record]) -> String {
    let rows: Vec<&Record> = records.iter().filter(|r| r.set == "hard").collect();
    if rows.is_empty() {
        return String::new();
    }
    let find = |map: &str, k: usize, scen: usize, algo: Algo, engine: &'static str| {
        let (scen, config) = (format!("{map}-random-{scen}"), Config::new(algo, "embedded").on(engine));
        rows.iter().find(|r| r.scen == scen && r.k == k && r.config == config).copied()
    };
    let count = |scens: std::ops::RangeInclusive<usize>, algo: Algo, engine, within: f64| {
        let found: Vec<&Record> =
            scens.flat_map(|s| HARD.iter().filter_map(move |&(m, k)| find(m, k, s, algo, engine))).collect();
        let ok = found.iter().filter(|r| r.solved() && r.out.wall_seconds <= within).count();
        (ok, format!("{ok} of {}", found.len()))
    };
    let wall = |r: Option<&Record>| match r {
        Some(r) if r.solved() => format!("{:.2} s", r.out.wall_seconds),
        Some(r) => format!("{} {:.1} s", r.out.word(), r.out.wall_seconds),
        None => "not run".to_owned(),
    };
    let mut s =
        String::from("| figure | default engine | classic | target | met |\n|---|---:|---:|---|---|\n");
    let b05 = Algo::Bounded("0.05");
    let counted = [
        ("optimal solved, the 8 rows of scen 1", 1..=1, Algo::Optimal, f64::INFINITY, 8),
        (
            "optimal solved, the 32 rows of scens 2 to 5",
            2..=crate::matrix::HARD_SCENS,
            Algo::Optimal,
            f64::INFINITY,
            24,
        ),
        ("bounded 1.05 solved in <= 2 s, the 8 rows of scen 1", 1..=1, b05, 2.0, 8),
        ("unbounded solved in <= 2 s, the 8 rows of scen 1", 1..=1, Algo::Unbounded, 2.0, 8),
    ];
    for (what, scens, algo, within, target) in counted {
        let (ok, mine) = count(scens.clone(), algo, "default", within);
        let (_, theirs) = count(scens, algo, "classic", within);
        let _ = writeln!(s, "| {what} | {mine} | {theirs} | >= {target} | {} |", pass(ok >= target));
    }
    let (d, c) = (
        find("empty-8-8", 28, 1, Algo::Optimal, "default"),
        find("empty-8-8", 28, 1, Algo::Optimal, "classic"),
    );
    // A classic row at the limit took at least its wall time: the ratio is at most this.
    let ratio = match (d.filter(|d| d.solved()), c) {
        (Some(d), Some(c)) => {
            let x = d.out.wall_seconds / c.out.wall_seconds.max(1e-3);
            let at_most = if c.solved() { "" } else { "< " };
            // Three decimals: 0.12 s against a 60 s limit is 0.002x, not 0.00x.
            (format!("{at_most}{x:.3}x"), x <= 0.2)
        }
        _ => (String::new(), false),
    };
    let _ = writeln!(
        s,
        "| empty-8-8-random-1 K=28 optimal, time default / classic ({} / {}) | {} | 1.00x | <= 0.20x | {} |",
        wall(d),
        wall(c),
        ratio.0,
        pass(ratio.1)
    );
    for (map, k, secs) in HARD_SECONDS {
        let (d, c) = (find(map, k, 1, Algo::Optimal, "default"), find(map, k, 1, Algo::Optimal, "classic"));
        let ok = d.is_some_and(|d| d.solved() && d.out.wall_seconds <= secs);
        let _ = writeln!(
            s,
            "| {map}-random-1 K={k} optimal | {} | {} | <= {secs} s | {} |",
            wall(d),
            wall(c),
            pass(ok)
        );
    }
    // The optimum when solved, else the bound the limit result reports.
    let reached = |r: Option<&Record>| match r {
        Some(r) if r.solved() => (format!("{} (optimum)", opt(r.out.sum_of_costs)), u64::MAX),
        Some(r) => (r.bound().map_or("none".to_owned(), |b| format!("LB {b}")), r.bound().unwrap_or(0)),
        None => ("not run".to_owned(), 0),
    };
    for (map, k, peer) in CBSH_BOUNDS {
        let (d, lb) = reached(find(map, k, 1, Algo::Optimal, "default"));
        let (c, _) = reached(find(map, k, 1, Algo::Optimal, "classic"));
        let _ = writeln!(
            s,
            "| {map}-random-1 K={k} optimal, lower bound reached (CBSH2-RTC: LB {peer}) | {d} | {c} | > {peer} | {} |",
            pass(lb > peer)
        );
    }
    let _ = writeln!(
        s,
        "\nThe rows of scen 1 (issue 11's table): wall time, sum of costs / proven lower bound \
         (a limit row's bound, and its best plan if it found one).\n\n\
         | instance | K | algorithm | default engine | classic |\n|---|---:|---|---|---|"
    );
    let cell = |r: Option<&Record>| {
        let Some(r) = r else { return String::new() };
        let or_dash = |v: Option<u64>| v.map_or("-".to_owned(), |v| v.to_string());
        format!("{}, {} / {}", wall(Some(r)), or_dash(r.cost()), or_dash(r.bound()))
    };
    for (map, k) in HARD {
        for algo in [Algo::Optimal, b05, Algo::Unbounded] {
            if find(map, k, 1, algo, "default").or(find(map, k, 1, algo, "classic")).is_none() {
                continue; // not in this run (--filter)
            }
            let _ = writeln!(
                s,
                "| {map}-random-1 | {k} | {} | {} | {} |",
                algo.label(),
                cell(find(map, k, 1, algo, "default")),
                cell(find(map, k, 1, algo, "classic"))
            );
        }
    }
    s
}

/// Returns the `--jobs` of the default configuration among `configs`: [`DEFAULT_JOBS`],
/// or 1 if no row has it (a CSV from before `--jobs`, when every row ran one at a time).
fn default_jobs<'a>(mut configs: impl Iterator<Item = &'a Config>) -> u8 {
    if configs.any(|c| c.jobs == DEFAULT_JOBS) {
        DEFAULT_JOBS
    } else {
        1
    }
}

/// Returns a configuration without its algorithm: `embedded`, `kissat totalizer`, `embedded jobs-1`.
fn variant(c: &Config) -> String {
    let m = c.mods();
    if m.is_empty() {
        c.solver.to_owned()
    } else {
        format!("{} {m}", c.solver)
    }
}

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
