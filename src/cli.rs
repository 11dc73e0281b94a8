//! Command-line argument groups the binaries share (`#[command(flatten)]`), and the
//! glue every binary's `main` uses: load the instance, report an error, pick an exit code.

use crate::algorithm::{Algorithm, Eps};
use crate::amo::Amo;
use crate::cardinality::Cardinality;
use crate::distances::Distances;
use crate::encode::Params;
use crate::error::{exit, Error, Result};
use crate::instance::{json, movingai, Instance};
use crate::interrupt::Guarded;
use crate::model::Model;
use crate::plan::{Contents, Format, OutputFormat};
use clap::Args;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Where the instance comes from: a MovingAI map + scen, or a JSON graph.
#[derive(Debug, Clone, Args)]
pub struct InstanceArgs {
    /// MovingAI .map file (default: the map the scen names, looked up next to the scen
    /// file and in ../maps/).
    #[arg(long, value_name = "FILE", conflicts_with = "graph")]
    pub map: Option<PathBuf>,
    /// MovingAI .scen file; its first --agents rows are the agents.
    #[arg(long, value_name = "FILE")]
    pub scen: Option<PathBuf>,
    /// JSON graph instance ({"vertices", "edges", "agents"}) instead of a map and scen.
    #[arg(long, value_name = "FILE", conflicts_with = "scen")]
    pub graph: Option<PathBuf>,
    /// Number of agents: the first K of the file (default: all).
    #[arg(long, short = 'k', value_name = "K")]
    pub agents: Option<usize>,
}

impl InstanceArgs {
    /// Returns the instance these arguments name.
    ///
    /// # Errors
    /// [`Error::Input`] for a missing or malformed file.
    pub fn load(&self) -> Result<Instance> {
        Ok(match (&self.graph, &self.scen) {
            (Some(g), _) => json::load(g, self.agents)?,
            (None, Some(s)) => movingai::load(self.map.as_deref(), s, self.agents)?,
            (None, None) => return Err(Error::Usage("give --scen (MovingAI) or --graph (JSON)".into())),
        })
    }
}

/// The conflict model flag.
#[derive(Debug, Clone, Copy, Args)]
pub struct ModelArgs {
    /// Conflict model: standard forbids vertex and swap conflicts (the benchmark model);
    /// pebble forbids vertex conflicts and following.
    #[arg(long, value_enum, default_value_t = Model::Standard)]
    pub model: Model,
}

/// Prints `PROGRAM: error: MESSAGE` for a failed run and returns its exit code; a broken
/// pipe on stdout is success.
#[must_use]
pub fn finish(program: &str, result: Result<u8>) -> ExitCode {
    match result {
        Ok(code) => ExitCode::from(code),
        Err(e) if e.is_broken_pipe() => ExitCode::from(exit::OK),
        // Whatever failed after SIGINT/SIGTERM failed because of it (a guarded write,
        // a killed solver): report the signal.
        Err(_) if crate::interrupt::pending().is_some() => {
            let signal = crate::interrupt::pending().unwrap_or(libc::SIGTERM);
            eprintln!("{program}: interrupted by {}; nothing written", crate::interrupt::name(signal));
            ExitCode::from(Error::Interrupted(signal).exit_code())
        }
        Err(e) => {
            eprintln!("{program}: error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}

/// The choice of algorithm and encodings that shapes every formula.
#[derive(Debug, Clone, Args)]
pub struct FormulaArgs {
    /// Algorithm: optimal (MDD-SAT), bounded (eMDD-SAT, needs --eps or takes 0.01),
    /// unbounded (uMDD-SAT) or makespan (full-horizon MDDs, makespan-optimal).
    #[arg(long, value_enum, value_name = "ALGORITHM")]
    pub algorithm: Option<Algorithm>,
    /// Suboptimality factor of the bounded algorithm (implies --algorithm bounded): the
    /// plan costs at most (1 + EPS) times the optimum.
    #[arg(long, value_name = "EPS")]
    pub eps: Option<Eps>,
    /// Shorthand for --algorithm unbounded.
    #[arg(long, conflicts_with = "eps")]
    pub unbounded: bool,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub model: ModelArgs,
    /// At-most-one encoding for one_position and vertex_conflict groups.
    #[arg(long, value_enum, default_value_t = Amo::BySize)]
    pub amo: Amo,
    /// Also write the one_position family (at most one vertex per agent and time). It is
    /// implied: every other constraint holds for the one path mapf-decode follows.
    #[arg(long)]
    pub one_position: bool,
    /// Cardinality encoding of the cost bound [default: seqcounter, the paper's, for
    /// mapf-encode, --engine classic and solver processes; the default engine's choice is
    /// in docs/engine.md].
    #[arg(long, value_enum)]
    pub cardinality: Option<Cardinality>,
    /// Refuse, before building it, a formula that could have more clauses than this
    /// (the default needs about 4 GB).
    #[arg(long, value_name = "N", default_value_t = crate::encode::DEFAULT_MAX_CLAUSES)]
    pub max_clauses: u64,
}

impl FormulaArgs {
    /// Returns the algorithm and eps these flags select.
    ///
    /// # Errors
    /// [`Error::Usage`] when the flags contradict each other.
    pub fn algorithm(&self) -> Result<(Algorithm, Eps)> {
        match (self.algorithm, self.eps, self.unbounded) {
            (None, None, false) => Ok((Algorithm::Optimal, Eps::ZERO)),
            (None | Some(Algorithm::Bounded), Some(e), false) => Ok((Algorithm::Bounded, e)),
            (Some(Algorithm::Bounded), None, false) => Ok((Algorithm::Bounded, Eps::default())),
            (None | Some(Algorithm::Unbounded), None, true) => Ok((Algorithm::Unbounded, Eps::ZERO)),
            (Some(a), None, false) => Ok((a, Eps::ZERO)),
            (Some(a), Some(_), _) => {
                Err(Error::Usage(format!("--eps applies to --algorithm bounded, not {}", a.name())))
            }
            (Some(a), None, true) => {
                Err(Error::Usage(format!("--unbounded contradicts --algorithm {}", a.name())))
            }
            (None, Some(_), true) => Err(Error::Usage("--eps contradicts --unbounded".into())),
        }
    }
}

/// Where a binary's result goes.
#[derive(Debug, Clone, Args)]
pub struct OutputArgs {
    /// Output file (default: stdout). Written to a temporary file beside it and renamed
    /// when complete.
    #[arg(long, short = 'o', value_name = "FILE")]
    pub output: Option<PathBuf>,
}

impl OutputArgs {
    /// Writes the result through `write` ([`write_output`]).
    ///
    /// # Errors
    /// As [`write_output`].
    pub fn write(&self, write: impl FnOnce(&mut dyn Write) -> io::Result<()>) -> Result<()> {
        write_output(self.output.as_deref(), write)
    }
}

/// The plan file a binary reads, and its format (docs/plan.md).
#[derive(Debug, Clone, Args)]
pub struct PlanFileArgs {
    /// Plan file format: auto detects json (`{`), tracker (a CSV header with a map_name
    /// column), eecbs (`Agent 0: ...`) and lacam (`key=value` lines) by the first
    /// non-blank line.
    #[arg(long, value_enum, default_value_t = Format::Auto)]
    pub format: Format,
    /// The plan file; `-` reads stdin.
    #[arg(value_name = "PLAN", default_value = "-")]
    pub plan: PathBuf,
}

impl PlanFileArgs {
    /// Returns what the plan file holds for `instance` ([`crate::plan::load`]).
    ///
    /// # Errors
    /// [`Error::Input`] if it cannot be read, is malformed, or (a tracker CSV) has no row
    /// for the instance.
    pub fn load(&self, instance: &Instance) -> Result<Contents> {
        Ok(crate::plan::load(&self.plan, instance, self.format)?)
    }
}

/// The plan file format a binary writes (docs/plan.md).
#[derive(Debug, Clone, Copy, Args)]
pub struct PlanFormatArgs {
    /// Plan file format: json (mapf-sat's, with every claim and iteration), tracker (MAPF
    /// Tracker results CSV; needs a scen named `<map>-<even|random>-<N>.scen`), lacam (LaCAM
    /// result file, opens in Kei18's mapf-visualizer) or eecbs (EECBS --outputPaths).
    #[arg(long, value_enum, default_value_t = OutputFormat::Json)]
    pub format: OutputFormat,
}

/// One formula's iteration: Delta and the horizon.
#[derive(Debug, Clone, Args)]
pub struct IterationArgs {
    /// Delta: extra steps over each agent's shortest path (the iteration number).
    #[arg(long, short = 'd', default_value_t = 0, value_name = "D")]
    pub delta: u32,
    /// Makespan bound mu (default: mu0 + Delta).
    #[arg(long, value_name = "MU")]
    pub makespan: Option<u32>,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub formula: FormulaArgs,
}

impl IterationArgs {
    /// Returns the encoder parameters these flags select for an instance with `dist`.
    ///
    /// # Errors
    /// [`Error::Usage`] for contradicting flags or a makespan below mu0.
    pub fn params(&self, dist: &Distances) -> Result<Params> {
        let (algorithm, eps) = self.formula.algorithm()?;
        let mu = self.makespan.unwrap_or(dist.mu0() + self.delta);
        if mu < dist.mu0() {
            return Err(Error::Usage(format!("--makespan {mu} is below mu0 = {}: no plan fits", dist.mu0())));
        }
        Ok(Params {
            model: self.formula.model.model,
            algorithm,
            mu,
            delta: self.delta,
            delta_prime: algorithm.delta_prime(self.delta, dist.xi0(), eps),
            amo: self.formula.amo,
            one_position: self.formula.one_position,
            cardinality: self.formula.cardinality.unwrap_or_default(),
        })
    }
}

/// Writes output to `path` (stdout when `None` or `-`) through `write`.
///
/// A file is written to a temporary file beside it and renamed into place only when
/// `write` succeeded, so an interrupted or failed run never leaves a truncated file
/// that looks valid. A path that exists and is not a regular file (`/dev/null`, a
/// FIFO, a terminal) is written to directly: renaming over it would replace the
/// device with a file.
///
/// # Errors
/// [`Error::Io`] naming the file (or `<stdout>`).
pub fn write_output(path: Option<&Path>, write: impl FnOnce(&mut dyn Write) -> io::Result<()>) -> Result<()> {
    match path.filter(|p| p.as_os_str() != "-") {
        None => {
            let stdout = io::stdout();
            let mut out = BufWriter::with_capacity(1 << 16, Guarded(stdout.lock()));
            write(&mut out).and_then(|()| out.flush()).map_err(|e| Error::io("<stdout>", e))
        }
        Some(p) if std::fs::metadata(p).is_ok_and(|m| !m.is_file()) => {
            let name = p.display().to_string();
            let file =
                std::fs::OpenOptions::new().write(true).open(p).map_err(|e| Error::io(name.clone(), e))?;
            let mut out = BufWriter::with_capacity(1 << 16, file);
            write(&mut out).and_then(|()| out.flush()).map_err(|e| Error::io(name, e))
        }
        Some(p) => Staged::write(p, write)?.commit(),
    }
}

/// Returns whether [`write_output`] writes `path` through a temporary file: a regular
/// file, or one that does not exist yet (not stdout, `-`, a device or a FIFO).
fn is_file_output(path: Option<&Path>) -> bool {
    path.is_some_and(|p| p.as_os_str() != "-" && !std::fs::metadata(p).is_ok_and(|m| !m.is_file()))
}

/// Writes several outputs as [`write_output`] does, all of the files or none: each file
/// is written to its temporary file first, and they are renamed into place only when all
/// of them are written. Outputs that are not files (stdout, a device) are written after.
///
/// # Errors
/// [`Error::Io`] naming the first output that fails; if it is a file, no file is left.
pub fn write_outputs(outputs: &[(Option<&Path>, &[u8])]) -> Result<()> {
    let mut staged = Vec::new();
    for &(path, bytes) in outputs {
        if let Some(p) = path.filter(|_| is_file_output(path)) {
            staged.push(Staged::write(p, |out| out.write_all(bytes))?);
        }
    }
    // Renames within their own folders: once the temp files exist, these do not fail
    // unless a folder goes away meanwhile.
    for file in staged {
        file.commit()?;
    }
    for &(path, bytes) in outputs.iter().filter(|(path, _)| !is_file_output(*path)) {
        write_output(path, |out| out.write_all(bytes))?;
    }
    Ok(())
}

/// A file written whole to a temporary file beside it, not yet in place:
/// [`Staged::commit`] renames it over its path; dropped uncommitted, it leaves nothing.
pub struct Staged {
    tmp: tempfile::NamedTempFile,
    path: PathBuf,
}

impl Staged {
    /// Returns `path`'s contents written through `write` to a temporary file beside it.
    ///
    /// # Errors
    /// [`Error::Io`] naming `path` if the temporary file cannot be made or written.
    pub fn write(path: &Path, write: impl FnOnce(&mut dyn Write) -> io::Result<()>) -> Result<Staged> {
        let name = path.display().to_string();
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        let mut tmp = tempfile::Builder::new()
            .prefix(".mapf-sat-")
            .tempfile_in(dir)
            .map_err(|e| Error::io(name.clone(), e))?;
        {
            let mut out = BufWriter::with_capacity(1 << 16, Guarded(tmp.as_file_mut()));
            write(&mut out).and_then(|()| out.flush()).map_err(|e| Error::io(name, e))?;
        }
        Ok(Staged { tmp, path: path.to_owned() })
    }

    /// Renames the file into place.
    ///
    /// # Errors
    /// [`Error::Io`] naming the path if the rename fails (the temporary file is removed).
    pub fn commit(self) -> Result<()> {
        let name = self.path.display().to_string();
        self.tmp.persist(&self.path).map_err(|e| Error::io(name, e.error))?;
        Ok(())
    }
}

/// `--export`: keep the formulas around the optimum as benchmark files (docs/export.md).
#[derive(Debug, Clone, Args)]
pub struct ExportArgs {
    /// Write the last UNSAT and the first SAT formula as DIR/NAME.cnf.xz, whose name
    /// carries map, scen, K, model, algorithm and Delta, and merge them into
    /// DIR/manifest.json, DIR/manifest.csv and DIR/DESCRIPTION.md.
    #[arg(long, value_name = "DIR", help_heading = "Benchmark export")]
    pub export: Option<PathBuf>,
    /// With --export: write every iteration's formula, not only the two around the optimum.
    #[arg(long, requires = "export", help_heading = "Benchmark export")]
    pub export_all: bool,
    /// With --export: keep only formulas the solver needed at least SECS for.
    #[arg(long, value_name = "SECS", requires = "export", help_heading = "Benchmark export")]
    pub export_min_seconds: Option<f64>,
    /// With --export: keep only formulas the solver needed at most SECS for.
    #[arg(long, value_name = "SECS", requires = "export", help_heading = "Benchmark export")]
    pub export_max_seconds: Option<f64>,
    /// With --export: xz preset, 0 (fastest) to 9 (smallest).
    #[arg(long, value_name = "N", default_value_t = crate::export::DEFAULT_XZ_LEVEL,
          requires = "export", help_heading = "Benchmark export")]
    pub export_xz_level: u32,
}

impl ExportArgs {
    /// Returns the export options, or `None` without `--export`.
    ///
    /// # Errors
    /// [`Error::Usage`] for a negative or non-finite number of seconds.
    pub fn options(&self) -> Result<Option<crate::export::Options>> {
        let Some(dir) = &self.export else { return Ok(None) };
        for (flag, v) in [
            ("--export-min-seconds", self.export_min_seconds),
            ("--export-max-seconds", self.export_max_seconds),
        ] {
            if v.is_some_and(|s| !s.is_finite() || s < 0.0) {
                return Err(Error::Usage(format!("{flag} must be a non-negative number of seconds")));
            }
        }
        Ok(Some(crate::export::Options {
            dir: dir.clone(),
            all: self.export_all,
            min_seconds: self.export_min_seconds,
            max_seconds: self.export_max_seconds,
            xz_level: self.export_xz_level,
        }))
    }
}

/// `--certify`: check every UNSAT answer's DRAT refutation (docs/certify.md).
#[derive(Debug, Clone, Args)]
pub struct CertifyArgs {
    /// Ask the solver for a DRAT proof of every UNSAT answer and check it with an
    /// independent checker; the plan says per iteration whether it was certified, and the
    /// lower bound is certified only if all were. Needs a solver that writes proofs
    /// (kissat, cadical, a command line with {proof}, or embedded-cadical in a build with
    /// --features cadical). Exit code 5 if not certified.
    #[arg(long, help_heading = "Certified bounds")]
    pub certify: bool,
    /// With --certify: the proof checker, rate (cargo install rate) or drat-trim.
    #[arg(long, value_name = "CHECKER", default_value = crate::certify::checker::DEFAULT,
          requires = "certify", help_heading = "Certified bounds")]
    pub certify_checker: String,
    /// With --certify: wall-clock limit for one proof check, in seconds (0: none).
    #[arg(
        long,
        value_name = "SECS",
        default_value_t = 0.0,
        requires = "certify",
        help_heading = "Certified bounds"
    )]
    pub certify_timeout: f64,
}

impl CertifyArgs {
    /// Returns the certify options, or `None` without `--certify`.
    ///
    /// # Errors
    /// [`Error::Checker`] if the checker is unknown or not installed, [`Error::Usage`]
    /// for a bad timeout.
    pub fn options(&self) -> Result<Option<crate::certify::Options>> {
        if !self.certify {
            return Ok(None);
        }
        let timeout = match self.certify_timeout {
            0.0 => None,
            s if s.is_finite() && s > 0.0 => Some(std::time::Duration::from_secs_f64(s)),
            s => {
                return Err(Error::Usage(format!(
                    "--certify-timeout must be a non-negative number of seconds, not {s}"
                )))
            }
        };
        let checker = crate::certify::Checker::new(&self.certify_checker)?;
        Ok(Some(crate::certify::Options { checker, timeout, temp_dir: None }))
    }
}
