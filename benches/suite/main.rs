//! # suite
//!
//! The benchmark matrix: runs `mapf-drive` on MovingAI instances for every configuration
//! of a matrix and writes `results.csv`, `summary.md` and SVG pictures (cactus plot,
//! success rate against the bound, sorted sums of costs; one of each per set).
//!
//! ```text
//! cargo bench --bench suite -- [--full | --matrix default|full|ablation|ablation-wide|targets|hard|engine-ablation|lazy-conflicts|frontier]
//!     [--timeout SECS] [--out DIR] [--filter STR]... [--scens N] [--repeat N] [--dry-run] [--no-sizes]
//!     [--tracker FILE] [--cbsh PATH] [--eecbs PATH] [--lacam PATH]
//! cargo bench --bench suite -- --report target/bench/results.csv [--out DIR]
//! ```
//!
//! Each row is one `mapf-drive` child process run by mapf-batch's row runner (`run`
//! calls `mapf_sat::batch::child::run`), reaped with `wait4` so its peak memory is its
//! own, and its plan is checked by `mapf-validate`. `matrix` says which rows
//! exist, `report` turns rows into tables and pictures (`svg`), `sizes` measures formula
//! sizes and encoder throughput in-process, `frontier` makes the frontier matrix's
//! report, `anytime` the anytime rows' cost against time beside LaCAM3's, and `peers` runs
//! the peer solvers of its rows. The Markdown rows table streams to stdout as
//! rows finish; progress goes to stderr. Exit 1 if a plan was invalid or rows contradict
//! each other. See docs/benchmarks.md.

mod anytime;
mod frontier;
mod matrix;
mod peers;
mod report;
mod run;
mod sizes;
mod svg;

use clap::{Parser, ValueEnum};
use mapf_sat::plan::format::tracker;
use matrix::{Config, Ladder};
use report::Record;
use run::{Env, Outcome};
use std::collections::{BTreeMap, HashMap};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

/// Which rows to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum MatrixName {
    /// 15 minutes here (one run, 585 rows): the dense set's first scen, short ladders, the large maps with few agents, the target rows; the embedded ladders with both engines.
    Default,
    /// The paper's sets: dense and large maps, --scens scens per map, every algorithm and solver.
    Full,
    /// The encoding choices and solvers one at a time on the hard rows, and --jobs 1.
    Ablation,
    /// The encoding flags and --jobs 1 on the top rung of each dense ladder, scens 2..=--scens + 1.
    AblationWide,
    /// Only the rows the targets name.
    Targets,
    /// The hard rows, scens 1..=5, optimal, bounded 1.05 and unbounded, the default engine beside --engine classic.
    Hard,
    /// The default engine with each technique off, one at a time, on the hard rows' first scen.
    EngineAblation,
    /// Bounded 1.05 and unbounded with and without lazy conflicts, on the hard rows' scens 1..=3.
    LazyConflicts,
    /// The frontier's largest-K ladders: optimal, bounded 1.05, unbounded and anytime on 11 maps (and the peers given), --timeout 30 by default.
    Frontier,
    /// Twelve crowded rows at their scens' largest K: first plan and anytime, ours and LaCAM3's if given, cost against time; --timeout 30 by default.
    Crowded,
}

/// Runs a benchmark matrix of mapf-drive rows and writes results.csv, summary.md and SVG pictures.
#[derive(Debug, Parser)]
#[command(name = "suite", max_term_width = 100)]
struct Args {
    /// Run the paper's sets (same as --matrix full).
    #[arg(long)]
    full: bool,
    /// The matrix to run.
    #[arg(long, value_enum, default_value_t = MatrixName::Default)]
    matrix: MatrixName,
    /// Per-instance wall-clock limit in seconds (mapf-drive --timeout; the peers' own
    /// limit): 60 by default, 30 with --matrix frontier.
    #[arg(long, value_name = "SECS")]
    timeout: Option<f64>,
    /// Output folder (default: target/bench in the crate).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Keep only rows whose id (" SET SCEN K=K ALGORITHM SOLVER [FLAGS] ", e.g.
    /// " targets random-32-32-10-random-1 K=50 optimal kissat jobs-1 "; FLAGS are those not
    /// the default: `classic` for --engine classic, `no-independence` for that switch,
    /// `jobs-1` for --jobs 1) contains STR; `A|B` keeps rows containing A or B; `!STR`
    /// keeps rows that do not contain it (`!A|B`: neither); repeat the flag to require several.
    #[arg(long, value_name = "STR")]
    filter: Vec<String>,
    /// Scens per map in the full matrix (<map>-random-1 .. -N) and the ablation-wide one.
    #[arg(long, value_name = "N", default_value_t = 5)]
    scens: usize,
    /// MovingAI folder with maps/ and scen/ (default: ../shared/benchmarks/movingai, or $MAPF_SAT_BENCHMARKS).
    #[arg(long, value_name = "DIR")]
    benchmarks: Option<PathBuf>,
    /// Run each row N times and keep the fastest (a row that is not solved is not repeated).
    #[arg(long, value_name = "N", default_value_t = 1)]
    repeat: usize,
    /// List the rows and exit.
    #[arg(long)]
    dry_run: bool,
    /// Skip the formula-size report.
    #[arg(long)]
    no_sizes: bool,
    /// Run nothing: re-make summary.md and the pictures from this results.csv (into --out).
    #[arg(long, value_name = "CSV", conflicts_with_all = ["full", "dry_run", "filter"])]
    report: Option<PathBuf>,
    /// Also write the rows as one MAPF Tracker results CSV (docs/plan.md): per instance the
    /// cheapest plan and the highest lower bound any row found (bounds of standard-model rows
    /// only: the tracker's model is standard, and a pebble bound does not bound it).
    #[arg(long, value_name = "FILE", conflicts_with = "report")]
    tracker: Option<PathBuf>,
    /// The frontier matrix also runs CBSH2-RTC (optimal), this program (its `cbs`), built
    /// outside the repository.
    #[arg(long, value_name = "PATH")]
    cbsh: Option<PathBuf>,
    /// The frontier matrix also runs EECBS with --suboptimality 1.05, this program.
    #[arg(long, value_name = "PATH")]
    eecbs: Option<PathBuf>,
    /// The frontier and crowded matrices also run LaCAM3 (first plan, and anytime to the
    /// limit; single thread on the rows pinned to one core), this program (its `main`).
    #[arg(long, value_name = "PATH")]
    lacam: Option<PathBuf>,
    /// Passed by `cargo bench`. Without it (`cargo test --all-targets` runs benches
    /// without it) the suite does nothing rather than start a 12-minute matrix.
    #[arg(long, hide = true)]
    bench: bool,
}

fn load1() -> f64 {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|s| s.split_whitespace().next().and_then(|x| x.parse().ok()))
        .unwrap_or(f64::NAN)
}

fn first_line(program: &str, args: &[&str]) -> String {
    std::process::Command::new(program)
        .args(args)
        .output()
        .ok()
        .map(|o| String::from_utf8_lossy(&o.stdout).lines().next().unwrap_or("").trim().to_owned())
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| "not found".to_owned())
}

fn write(path: &Path, text: &str) {
    if let Err(e) = std::fs::write(path, text) {
        eprintln!("suite: error: {}: {e}", path.display());
    }
}

/// Runs a row `repeat` times and returns the fastest solved run (or the last run).
fn measure(env: &Env, ladder: &Ladder, k: usize, repeat: usize) -> Outcome {
    let answered = |o: &Outcome| o.answered(ladder.config.anytime);
    let mut best: Option<Outcome> = None;
    let mut runs = Vec::new();
    for _ in 0..repeat {
        let o = run::run(env, &ladder.config, &ladder.scen, k);
        runs.push(o.wall_seconds);
        let better = match &best {
            None => true,
            Some(b) => answered(&o) && (!answered(b) || o.wall_seconds < b.wall_seconds),
        };
        let stop = !answered(&o);
        if better {
            best = Some(o);
        }
        if stop {
            break; // a timeout would only cost the limit again
        }
    }
    let mut best = best.unwrap_or_else(Outcome::skipped);
    best.runs = runs;
    best
}

/// How the rows were measured, for the summary's first lines.
struct RunInfo {
    /// Wall seconds of the whole run.
    elapsed: f64,
    /// 1-minute load average at the start and at the end.
    load: (f64, f64),
}

/// Returns the peers given on the command line, by name.
fn peer_programs(args: &Args) -> BTreeMap<&'static str, PathBuf> {
    let given = [("cbsh2rtc", &args.cbsh), ("eecbs", &args.eecbs), ("lacam3", &args.lacam)];
    given.into_iter().filter_map(|(name, path)| Some((name, path.clone()?))).collect()
}

/// Returns the ladders of `args`' matrix with the rungs `--filter` keeps; a frontier
/// ladder's rungs stop at its scen's number of agents (in `root`).
fn plan(args: &Args, matrix_name: MatrixName, root: &Path) -> Vec<(Ladder, Vec<usize>)> {
    let ladders: Vec<Ladder> = match matrix_name {
        MatrixName::Default => matrix::default_matrix(),
        MatrixName::Full => matrix::full_matrix(args.scens),
        MatrixName::Ablation => matrix::ablation_matrix(),
        MatrixName::AblationWide => matrix::ablation_wide_matrix(args.scens),
        MatrixName::Targets => matrix::target_ladders(),
        MatrixName::Hard => matrix::hard_matrix(),
        MatrixName::EngineAblation => matrix::engine_ablation_matrix(),
        MatrixName::LazyConflicts => matrix::lazy_conflicts_matrix(),
        MatrixName::Crowded => matrix::crowded_matrix(args.lacam.is_some()),
        MatrixName::Frontier => {
            let peers: Vec<&'static str> = peer_programs(args).into_keys().collect();
            let mut ladders = matrix::frontier_matrix(&peers);
            let mut agents: HashMap<String, usize> = HashMap::new();
            for l in &mut ladders {
                let n = *agents.entry(l.scen.clone()).or_insert_with(|| {
                    let path = root.join("scen").join(format!("{}.scen", l.scen));
                    run::scen_rows(&path).map_or(usize::MAX, |rows| rows.len())
                });
                l.ks.retain(|&k| k <= n);
            }
            ladders
        }
    };
    let keep = |id: &str| {
        let padded = format!(" {id} ");
        let any = |f: &str| f.split('|').any(|alt| padded.contains(alt));
        args.filter.iter().all(|f| f.strip_prefix('!').map_or_else(|| any(f), |f| !any(f)))
    };
    ladders
        .into_iter()
        .map(|l| {
            let id = |k: usize| format!("{} {} K={k} {}", l.set, l.scen, l.config);
            let ks: Vec<usize> = l.ks.iter().copied().filter(|&k| keep(&id(k))).collect();
            (l, ks)
        })
        .filter(|(_, ks)| !ks.is_empty())
        .collect()
}

/// Runs the rows of `plan`, streaming the rows table to stdout and rewriting
/// `results.csv` after each ladder; with `--tracker`, keeps the best of each instance in
/// `tracker`.
fn run_plan(
    args: &Args,
    env: &Env,
    plan: &[(Ladder, Vec<usize>)],
    out_dir: &Path,
    tracker: &mut BTreeMap<tracker::Key, tracker::Row>,
) -> (Vec<Record>, RunInfo) {
    let total: usize = plan.iter().map(|(_, ks)| ks.len()).sum();
    let started = Instant::now();
    let load_start = load1();
    println!("{}", report::ROWS_HEADER);
    let mut records: Vec<Record> = Vec::new();
    // A row already measured (same configuration, scen and K) in another set is copied.
    let mut cache: HashMap<(Config, String, usize), Outcome> = HashMap::new();
    let mut done = 0;
    for (ladder, ks) in plan {
        let mut failed = false;
        for &k in ks {
            done += 1;
            let load = load1();
            let key = (ladder.config, ladder.scen.clone(), k);
            let out = match cache.get(&key) {
                _ if failed => Outcome::skipped(),
                Some(o) => o.clone(),
                None => {
                    let o = measure(env, ladder, k, args.repeat.max(1));
                    cache.insert(key, o.clone());
                    if let Some(row) = o.tracker.clone().filter(|_| args.tracker.is_some()) {
                        if let Some(best) = tracker.get_mut(&row.key) {
                            best.merge(row);
                        } else {
                            tracker.insert(row.key.clone(), row);
                        }
                    }
                    o
                }
            };
            let (set, config, map, scen) = (ladder.set, ladder.config, ladder.map, ladder.scen.clone());
            let r = Record { set, config, map, scen, k, load, out };
            if !r.answered() && !ladder.keep_going {
                failed = true;
            }
            let secs = started.elapsed().as_secs_f64();
            eprintln!("[{done}/{total} {secs:.0}s] {}: {} {:.2}s", r.id(), r.out.word(), r.out.wall_seconds);
            if r.out.status() == mapf_sat::batch::Status::Invalid {
                eprintln!("suite: INVALID PLAN: {}: {}", r.id(), r.out.note());
            }
            println!("{}", report::row_line(&r));
            let _ = std::io::stdout().flush();
            records.push(r);
        }
        write(&out_dir.join("results.csv"), &report::csv(&records));
    }
    (records, RunInfo { elapsed: started.elapsed().as_secs_f64(), load: (load_start, load1()) })
}

/// Writes the pictures of each set present; returns their file names.
fn pictures(records: &[Record], timeout: f64, out_dir: &Path) -> Vec<String> {
    let mut files = Vec::new();
    for (file, chart) in
        frontier::charts(records, timeout).into_iter().chain(anytime::charts(records, timeout))
    {
        write(&out_dir.join(&file), &chart.render());
        files.push(file);
    }
    for set in ["dense", "large", "hard"] {
        if !records.iter().any(|r| r.set == set) {
            continue;
        }
        for (name, chart) in [
            ("cactus", report::cactus(records, timeout, set)),
            ("success", report::success(records, set)),
            ("costs", report::costs(records, set)),
        ] {
            let file = format!("{name}-{set}.svg");
            write(&out_dir.join(&file), &chart.render());
            files.push(file);
        }
    }
    files
}

/// Returns the summary's first lines: matrix, machine, load, solvers.
fn info(matrix: &str, records: &[Record], timeout: f64, run: Option<&RunInfo>) -> String {
    let ran: Vec<&Record> = records.iter().filter(|r| r.out.ran).collect();
    let mean_load = ran.iter().map(|r| r.load).sum::<f64>() / ran.len().max(1) as f64;
    let when = match run {
        Some(r) => format!(
            "wall time of the whole run {:.0} s; 1-minute load average {:.1} at the start, {:.1} at the end",
            r.elapsed, r.load.0, r.load.1
        ),
        None => "re-made from a results.csv".to_owned(),
    };
    let commit = first_line("git", &["-C", env!("CARGO_MANIFEST_DIR"), "rev-parse", "--short", "HEAD"]);
    format!(
        "- matrix `{matrix}`, {} rows ({} run), `--timeout {timeout}`; {when}\n\
         - {mean_load:.1} load average on average before a row (other sessions were using the machine); \
         {} cores; commit {commit}\n\
         - solvers: kissat {}, cadical {}, embedded batsat 0.6\n",
        records.len(),
        ran.len(),
        std::thread::available_parallelism().map_or(0, |n| n.get()),
        first_line("kissat", &["--version"]),
        first_line("cadical", &["--version"]),
    )
}

fn main() -> ExitCode {
    let args = Args::parse();
    // The suite is the command-line crate's (bin/); its paths are the project root's.
    let crate_dir = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/.."));
    let root = args
        .benchmarks
        .clone()
        .or_else(|| std::env::var_os("MAPF_SAT_BENCHMARKS").map(PathBuf::from))
        .unwrap_or_else(|| crate_dir.join("../shared/benchmarks/movingai"));
    let out_dir = args.out.clone().unwrap_or_else(|| crate_dir.join("target/bench"));
    let matrix_name = if args.full { MatrixName::Full } else { args.matrix };
    let frontier = matches!(matrix_name, MatrixName::Frontier | MatrixName::Crowded);
    let timeout = args.timeout.unwrap_or(if frontier { 30.0 } else { 60.0 });
    let peers_run_here = match matrix_name {
        MatrixName::Frontier => true,
        MatrixName::Crowded => args.cbsh.is_none() && args.eecbs.is_none(),
        _ => false,
    };
    if !peer_programs(&args).is_empty() && !peers_run_here && args.report.is_none() {
        eprintln!("suite: error: --cbsh, --eecbs and --lacam run with --matrix frontier only (--lacam also with crowded)");
        return ExitCode::from(2);
    }
    let plan = plan(&args, matrix_name, &root);
    if !args.bench && !args.dry_run && args.report.is_none() {
        eprintln!("suite: not started by `cargo bench` (no --bench): nothing run; see docs/benchmarks.md");
        return ExitCode::SUCCESS;
    }
    if args.dry_run {
        for (l, ks) in &plan {
            for k in ks {
                println!("{} {} K={k} {}", l.set, l.scen, l.config);
            }
        }
        eprintln!("{} rows", plan.iter().map(|(_, ks)| ks.len()).sum::<usize>());
        return ExitCode::SUCCESS;
    }
    if let Err(e) = std::fs::create_dir_all(&out_dir) {
        eprintln!("suite: error: {}: {e}", out_dir.display());
        return ExitCode::from(2);
    }
    let (records, run_info, matrix) = if let Some(csv) = &args.report {
        match std::fs::read_to_string(csv).map_err(|e| e.to_string()).and_then(|t| report::from_csv(&t)) {
            Ok(r) => (r, None, format!("from {}", csv.display())),
            Err(e) => {
                eprintln!("suite: error: {}: {e}", csv.display());
                return ExitCode::from(2);
            }
        }
    } else {
        let scratch = match tempfile::Builder::new().prefix("mapf-sat-suite-").tempdir() {
            Ok(d) => d,
            Err(e) => {
                eprintln!("suite: error: temp dir: {e}");
                return ExitCode::from(2);
            }
        };
        let env = Env {
            batch: mapf_sat::batch::Env {
                drive: PathBuf::from(env!("CARGO_BIN_EXE_mapf-drive")),
                validate: PathBuf::from(env!("CARGO_BIN_EXE_mapf-validate")),
                timeout: (timeout > 0.0).then(|| std::time::Duration::from_secs_f64(timeout)),
                memory: None,
                plans: None,
                cancel: Default::default(),
                cpus: None,
            },
            root: root.clone(),
            scratch: scratch.path().to_owned(),
            peers: peer_programs(&args),
        };
        eprintln!(
            "suite: {} rows ({matrix_name:?} matrix), --timeout {} s, instances from {}, output in {}",
            plan.iter().map(|(_, ks)| ks.len()).sum::<usize>(),
            timeout,
            root.display(),
            out_dir.display()
        );
        let mut rows = BTreeMap::new();
        let (records, run_info) = run_plan(&args, &env, &plan, &out_dir, &mut rows);
        if let Some(path) = &args.tracker {
            let rows: Vec<tracker::Row> = rows.into_values().collect();
            let text = tracker::write(&rows);
            match mapf_sat::output::write_output(Some(path), |out| out.write_all(text.as_bytes())) {
                Ok(()) => eprintln!("suite: wrote {} ({} tracker rows)", path.display(), rows.len()),
                Err(e) => eprintln!("suite: error: {e}"),
            }
        }
        (records, Some(run_info), format!("{matrix_name:?}").to_lowercase())
    };
    let files = pictures(&records, timeout, &out_dir);
    // The formula-size report measures the default matrix's instances, not the frontier's.
    let no_sizes = args.no_sizes || frontier;
    let sizes = if no_sizes { String::new() } else { sizes::report(&root) };
    let mut problems = report::checks(&records);
    problems.extend(sizes::check(&records));
    let info = info(&matrix, &records, timeout, run_info.as_ref());
    let targets = report::targets_table(&records);
    let configs = report::configs_table(&records, timeout);
    let section =
        |title: &str, body: String| if body.is_empty() { body } else { format!("## {title}\n\n{body}\n") };
    let engines = section("The engines side by side (no regression)", report::engines_table(&records));
    let hard = section("Hard instances", report::hard_table(&records));
    let ablation = section("Encoding choices", report::encoding_ablation(&records));
    let engine_ablation = section("Engine techniques", report::engine_ablation(&records));
    let lazy = section("Lazy conflicts (bounded and unbounded)", report::lazy_conflicts(&records));
    let mut frontier = frontier::tables(&records, timeout);
    let against = anytime::table(&records, timeout);
    if !against.is_empty() {
        frontier.push_str(&format!("\n### Anytime: cost against time beside LaCAM3's\n\n{against}"));
    }
    if !frontier.is_empty() {
        write(&out_dir.join("frontier.md"), &format!("# Frontier\n\n{info}\n{frontier}"));
    }
    let frontier = section("Frontier", frontier);
    let ablation = format!("{engines}{hard}{ablation}{engine_ablation}{lazy}{frontier}");
    let checks = if problems.is_empty() {
        "All plans valid; no lower bound above a cost; optimal rows agree.\n".to_owned()
    } else {
        problems.iter().map(|p| format!("- **{p}**\n")).collect()
    };
    let pictures: String = files.iter().map(|p| format!("![{p}]({p})\n\n")).collect();
    let pictures =
        if pictures.is_empty() { "(no dense, large or hard rows)\n\n".to_owned() } else { pictures };
    let sizes = if sizes.is_empty() { sizes } else { format!("## Formula sizes\n\n{sizes}\n") };
    let summary = format!(
        "# Benchmark summary\n\n{info}\n## Targets\n\n{targets}\n## Configurations\n\n{configs}\n{ablation}\
         ## Checks\n\n{checks}\n## Pictures\n\n{pictures}{sizes}## Rows\n\n{}",
        report::rows_table(&records)
    );
    write(&out_dir.join("summary.md"), &summary);
    if args.report.is_some() {
        println!("{}", report::rows_table(&records));
    }
    println!("\n{info}\n{targets}\n{configs}\n{ablation}{checks}");
    let frontier_md = records.iter().any(|r| frontier::is_frontier(r.set)).then(|| "frontier.md".to_owned());
    let written: Vec<String> = ["results.csv".to_owned(), "summary.md".to_owned()]
        .into_iter()
        .chain(frontier_md)
        .chain(files)
        .collect();
    eprintln!("suite: wrote {} ({})", out_dir.display(), written.join(", "));
    if problems.is_empty() {
        ExitCode::SUCCESS
    } else {
        for p in &problems {
            eprintln!("suite: error: {p}");
        }
        ExitCode::from(1)
    }
}
