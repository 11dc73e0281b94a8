//! Runs one row through mapf-batch's row runner ([`mapf_sat::batch::child::run`]:
//! `mapf-drive` as a child process with its own peak memory, then `mapf-validate` on its
//! plan), then estimates the time the external solver presets spent writing DIMACS
//! (which `mapf-drive` counts as solving).

use crate::matrix::Config;
use mapf_sat::algorithm::Algorithm;
use mapf_sat::amo::Amo;
use mapf_sat::batch::{self, Spec, Task};
use mapf_sat::cardinality::Cardinality;
use mapf_sat::distances::Distances;
use mapf_sat::encode::{self, Params};
use mapf_sat::instance::movingai;
use mapf_sat::plan::format::tracker;
use mapf_sat::plan::Iteration;
use mapf_sat::Model;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What the runner needs to know about this machine.
pub struct Env {
    /// mapf-batch's row runner: `mapf-drive`, `mapf-validate`, `--timeout`, no memory limit.
    pub batch: batch::Env,
    /// The MovingAI folder (holds `maps/` and `scen/`).
    pub root: PathBuf,
    /// Scratch folder for the write estimate and the peers' output files.
    pub scratch: PathBuf,
    /// The peer solvers' programs given on the command line, by name (`cbsh2rtc`, ...).
    pub peers: BTreeMap<&'static str, PathBuf>,
}

/// What one row measured: mapf-batch's [`batch::Outcome`] (status, costs, times, the
/// iterations and the plan JSON; read through `Deref`), and the columns only the suite has.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// What mapf-batch's row runner measured.
    pub row: batch::Outcome,
    /// Whether the row ran (`false`: skipped, a smaller K of the same ladder was not
    /// solved).
    pub ran: bool,
    /// Seconds spent writing DIMACS files, measured again in-process (0 for embedded).
    pub write: f64,
    /// Wall seconds of every run of the row (`--repeat`); the fields above are the fastest's.
    pub runs: Vec<f64>,
    /// The encoding share a `results.csv` holds (`--report`): its seconds are rounded to
    /// milliseconds, too coarse to compute the share of a fast row again.
    pub stored_share: Option<f64>,
    /// The row's MAPF Tracker row (`--tracker`), from the plan JSON mapf-batch's runner
    /// kept: its plan or limit result (`None`: it printed none).
    pub tracker: Option<tracker::Row>,
    /// The plan's cost against time, as (seconds, sum of costs), cheaper each: ours from
    /// the plan file's `bounds`; a peer's as far as it says (LaCAM3: its plan at the end).
    pub curve: Vec<(f64, u64)>,
}

impl std::ops::Deref for Outcome {
    type Target = batch::Outcome;

    fn deref(&self) -> &batch::Outcome {
        &self.row
    }
}

impl Outcome {
    /// Returns a row that was not run.
    pub fn skipped() -> Outcome {
        Outcome {
            row: batch::Outcome::default(),
            ran: false,
            write: 0.0,
            runs: Vec::new(),
            stored_share: None,
            tracker: None,
            curve: Vec::new(),
        }
    }

    /// Returns a row that failed before `mapf-drive` ran, saying why.
    fn failed(message: String) -> Outcome {
        let row = batch::Outcome { status: Some(batch::Status::Error), message, ..batch::Outcome::default() };
        Outcome { row, ran: true, ..Outcome::skipped() }
    }

    /// Returns whether the row found a plan that `mapf-validate` accepted.
    pub fn solved(&self) -> bool {
        self.ran && self.status() == batch::Status::Solved
    }

    /// Returns whether the row wrote a plan: solved, or a limit result carrying its best
    /// plan (validated by the runner; `mapf-drive --anytime` at its timeout). A row read
    /// back from a CSV has no plan JSON: its cost says.
    pub fn has_plan(&self) -> bool {
        let limit_plan = self.status() == batch::Status::Limit
            && self.sum_of_costs.is_some()
            && self.tracker.as_ref().map_or(self.plan.is_none(), |t| t.solution.is_some());
        self.solved() || (self.ran && limit_plan)
    }

    /// Returns whether the row answered its instance: for an anytime row, whether it
    /// wrote a plan ([`Outcome::has_plan`]); for any other, whether it solved it.
    pub fn answered(&self, anytime: bool) -> bool {
        if anytime {
            self.has_plan()
        } else {
            self.solved()
        }
    }

    /// Returns the word of the CSV's `status` column: mapf-batch's, or `skipped`.
    pub fn word(&self) -> &'static str {
        if self.ran {
            self.status().word()
        } else {
            "skipped"
        }
    }

    /// Returns why a row that was not solved ended: its message, else its limit.
    pub fn note(&self) -> &str {
        match self.status() {
            batch::Status::Solved => "",
            _ if self.message.is_empty() => &self.limit,
            _ => &self.message,
        }
    }

    /// Returns the Delta of the last formula solved. A row read back from a
    /// `results.csv` keeps only the count of its formulas, one per Delta from 0.
    pub fn last_delta(&self) -> Option<u64> {
        match self.trace.last() {
            Some(it) => Some(it.delta),
            None => self.iterations.checked_sub(1),
        }
    }

    /// Returns the share of the work spent building and writing formulas against solving
    /// them, if anything ran: (encode + write) / (encode + write + solver), summed over the
    /// iterations, where the solver's part is `solve - write` (`mapf-drive` times an
    /// external solver's DIMACS writing inside its call). Not over the wall time: under
    /// `--jobs` one Delta's encoding overlaps another's solving, so the iterations' times
    /// add up to more than the wall time.
    /// A row read back from a CSV returns the share the CSV stored.
    pub fn encode_share(&self) -> Option<f64> {
        if let Some(share) = self.stored_share {
            return Some(share);
        }
        let building = self.encode_seconds + self.write;
        let work = self.encode_seconds + self.solve_seconds.max(self.write);
        (work > 0.0 && self.iterations > 0).then(|| building / work)
    }
}

/// Returns the path of `scen` (a file stem) in the benchmark folder.
pub fn scen_path(env: &Env, scen: &str) -> PathBuf {
    env.root.join("scen").join(format!("{scen}.scen"))
}

/// Returns the rows of the scen file at `path`.
pub fn scen_rows(path: &Path) -> Result<Vec<movingai::ScenRow>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    movingai::parse_scen(&text, &path.display().to_string()).map_err(|e| e.to_string())
}

/// Runs `config` on the first `k` agents of `scen` and validates the plan.
pub fn run(env: &Env, config: &Config, scen: &str, k: usize) -> Outcome {
    let scen_file = scen_path(env, scen);
    if !scen_file.exists() {
        return Outcome::failed(format!("no such scen file: {}", scen_file.display()));
    }
    if let Some(peer) = config.peer {
        let Some(program) = env.peers.get(peer) else {
            return Outcome::failed(format!("no program given for peer {peer}"));
        };
        let map_file = match scen_rows(&scen_file) {
            Ok(rows) => env.root.join("maps").join(rows.first().map_or("", |r| r.map.as_str())),
            Err(e) => return Outcome::failed(e),
        };
        let row =
            crate::peers::run(&env.scratch, env.batch.timeout, config, program, &map_file, &scen_file, k);
        let curve = match (row.sum_of_costs, row.status()) {
            // Its own seconds where it says them (LaCAM3's first plan: its comp_time).
            (Some(cost), batch::Status::Solved) => {
                vec![(if row.solve_seconds > 0.0 { row.solve_seconds } else { row.wall_seconds }, cost)]
            }
            _ => Vec::new(),
        };
        return Outcome { runs: vec![row.wall_seconds], row, ran: true, curve, ..Outcome::skipped() };
    }
    let (scen_name, eps, args) =
        (scen_file.display().to_string(), config.eps(), config.extra_args().join(" "));
    let spec = Spec {
        scen: &scen_name,
        algorithm: config.algo.name(),
        eps: &eps,
        model: config.model,
        solver: config.solver,
        args: &args,
        ..Spec::default()
    };
    let task = match Task::new(&spec, k, Path::new("")) {
        Ok(task) => task,
        Err(e) => return Outcome::failed(e.to_string()),
    };
    let pinned = batch::Env { cpus: (config.cores == 1).then(|| vec![0]), ..env.batch.clone() };
    let row = match batch::child::run(&pinned, &task) {
        Ok(row) => row,
        Err(e) => return Outcome::failed(e.to_string()),
    };
    let tracker = batch::plans::tracker_row(&task, &row).unwrap_or_else(|e| {
        eprintln!("suite: no tracker row for {}: {e}", task.key);
        None
    });
    let write = if config.solver == "embedded" {
        0.0
    } else {
        let argv: Vec<String> =
            std::iter::once(env.batch.drive.display().to_string()).chain(task.drive_args()).collect();
        write_seconds(env, config, &scen_file, k, &row.trace, &argv).unwrap_or(0.0)
    };
    let curve = row.plan.as_deref().map_or_else(Vec::new, curve);
    Outcome { runs: vec![row.wall_seconds], row, ran: true, write, stored_share: None, tracker, curve }
}

/// Returns the cost against time a plan file's `bounds` list: each cheaper plan's
/// (seconds, cost).
fn curve(plan_json: &str) -> Vec<(f64, u64)> {
    let bounds = serde_json::from_str::<serde_json::Value>(plan_json)
        .and_then(|mut plan| serde_json::from_value::<Vec<mapf_sat::plan::Bound>>(plan["bounds"].take()))
        .unwrap_or_default();
    let mut out: Vec<(f64, u64)> = Vec::new();
    for (s, c) in bounds.iter().filter_map(|b| Some((b.seconds, b.cost?))) {
        if out.last().map_or(true, |l| c < l.1) {
            out.push((s, c));
        }
    }
    out
}

/// Returns the cost of `curve` at `seconds`: its last plan by then.
pub fn cost_at(curve: &[(f64, u64)], seconds: f64) -> Option<u64> {
    curve.iter().take_while(|p| p.0 <= seconds).last().map(|p| p.1)
}

fn parse_enum<T: mapf_sat::names::Named>(s: &str) -> Result<T, String> {
    mapf_sat::names::parse(s).map_err(|e| e.to_string())
}

/// Returns the seconds an external preset spent writing the row's DIMACS files: each
/// finished iteration's formula is rebuilt with the library and written, header and
/// all, to a fresh file in the scratch folder (in the system temp folder, as the
/// presets' files are), best of 3.
fn write_seconds(
    env: &Env,
    config: &Config,
    scen: &Path,
    k: usize,
    iters: &[Iteration],
    argv: &[String],
) -> Result<f64, String> {
    if iters.is_empty() {
        return Ok(0.0);
    }
    let instance = movingai::load(None, scen, Some(k)).map_err(|e| e.to_string())?;
    let dist = Distances::new(&instance).map_err(|e| e.to_string())?;
    let algorithm = Algorithm::from_name(config.algo.name()).ok_or("algorithm")?;
    let model: Model = parse_enum(config.model)?;
    let amo: Amo = parse_enum(config.amo)?;
    // Unset: the default engine's own choice (docs/engine.md); classic rows name theirs.
    let cardinality: Cardinality = config.cardinality.map_or(Ok(Cardinality::Totalizer), parse_enum)?;
    let mut total = 0.0;
    for it in iters {
        let params = Params {
            model,
            algorithm,
            mu: u32::try_from(it.mu).map_err(|e| e.to_string())?,
            delta: u32::try_from(it.delta).map_err(|e| e.to_string())?,
            delta_prime: it.delta_prime,
            amo,
            one_position: config.one_position,
            cardinality,
        };
        let enc = encode::encode(&instance, &dist, &params).map_err(|e| e.to_string())?;
        let comments = mapf_sat::header::comments("mapf-drive", argv, &instance, &dist, &enc);
        // As the presets do: a fresh temp file in the system temp folder. Its removal
        // (on drop) is not timed, as the presets remove theirs after the solver ran.
        // Best of 3: creating a file can wait behind other processes' disk writes, and
        // that wait happens at some other moment than the row's own writes did.
        let mut best = f64::MAX;
        for _ in 0..3 {
            let t0 = Instant::now();
            let mut file = tempfile::Builder::new()
                .prefix("mapf-sat-")
                .suffix(".cnf")
                .tempfile_in(&env.scratch)
                .map_err(|e| e.to_string())?;
            enc.cnf.write_dimacs(&comments, &mut file).map_err(|e| e.to_string())?;
            best = best.min(t0.elapsed().as_secs_f64());
            drop(file);
        }
        total += best;
    }
    Ok(total)
}
