//! `mapf-batch`: its flags, the list or the flags' ladders, the run into the results file, and `merge`.

use crate::error::{Error, Result};
use clap::{Args, Parser, Subcommand};
use mapf_sat::batch::{self, list, merge, Env, Event, Ladder, Options, Plans, Source, Spec};
use mapf_sat::exit;
use mapf_sat::plan::OutputFormat;
use std::path::{Path, PathBuf};

/// Run many MAPF instances, each in its own mapf-drive process, into one results CSV.
///
/// The instances come from a list (a CSV with the columns map, scen, agents and optional
/// algorithm, eps, model, solver, args; agents may be a range A:B:STEP, a ladder) or
/// from --scen FILES... --agents A:B:STEP. A ladder stops at its first rung that is not
/// solved unless --all-rungs. Each row is a mapf-drive child with --timeout and a memory
/// limit of its own, so a crash, hang or memory blow-up is that row's status and the
/// batch goes on; each plan is checked by mapf-validate.
///
/// Every finished row is appended whole to -o FILE and flushed, under a lock: run the
/// same command again after a crash or Ctrl-C and only the missing rows run. --shard I/N
/// runs every N-th ladder from the I-th, the same split on every machine (GNU parallel,
/// Slurm job arrays: docs/batch.md); `mapf-batch merge` joins the shards' files.
///
/// Exit codes: 0 every row written, 1 a plan was invalid (merge: rows contradict each
/// other, nothing written, or rows are missing), 2 usage/input/I-O error (a malformed
/// list is refused before anything runs), 129/130/143 interrupted by
/// SIGHUP/SIGINT/SIGTERM (the rows in flight are dropped; the rest are kept).
#[derive(Parser, Debug)]
#[command(name = "mapf-batch", version, about, long_about, max_term_width = 100)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    run: RunArgs,
}

/// The subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Join results files (one per shard) into one; refuse rows that contradict each
    /// other (a cost below a proven lower bound, optimal rows that disagree) and, given
    /// the list, name every row that is missing.
    Merge(MergeArgs),
}

/// Where the rows come from, besides a list file.
#[derive(Args, Debug)]
pub struct SourceArgs {
    /// MovingAI .scen files: one ladder each, with --agents (instead of a list).
    #[arg(long, value_name = "FILES", num_args = 1.., conflicts_with = "list", requires = "agents")]
    scen: Vec<String>,
    /// With --scen: K, or the ladder A:B (every K) or A:B:STEP.
    #[arg(allow_negative_numbers = true, long, short = 'k', value_name = "K", requires = "scen")]
    agents: Option<String>,
    /// With --scen: the .map file (default: the map each scen names).
    #[arg(long, value_name = "FILE", requires = "scen")]
    map: Option<String>,
    /// With --scen: optimal, bounded, unbounded or makespan [default: optimal].
    #[arg(long, value_name = "ALGORITHM", requires = "scen")]
    algorithm: Option<String>,
    /// With --scen: eps of the bounded algorithm.
    #[arg(allow_negative_numbers = true, long, value_name = "EPS", requires = "scen")]
    eps: Option<String>,
    /// With --scen: standard or pebble [default: standard].
    #[arg(long, value_name = "MODEL", requires = "scen")]
    model: Option<String>,
    /// With --scen: mapf-drive --solver, a name or a command line [default: embedded].
    #[arg(long, value_name = "SOLVER", requires = "scen")]
    solver: Option<String>,
    /// With --scen: more mapf-drive flags, e.g. "--jobs 1 --cardinality totalizer" (a
    /// list's args column).
    #[arg(long, value_name = "FLAGS", requires = "scen", allow_hyphen_values = true)]
    args: Option<String>,
    /// Run every rung of a ladder, not only up to the first one that is not solved.
    #[arg(long)]
    all_rungs: bool,
}

impl SourceArgs {
    /// Returns the ladders of `list`, or of the flags.
    fn ladders(&self, list: Option<&Path>) -> Result<Vec<Ladder>> {
        fn s(v: &Option<String>) -> &str {
            v.as_deref().unwrap_or("")
        }
        let source = match (list, self.agents.as_deref()) {
            (Some(path), _) => Source::List(path),
            (None, Some(agents)) => Source::Flags {
                scens: &self.scen,
                agents,
                spec: Spec {
                    map: s(&self.map),
                    scen: "",
                    algorithm: s(&self.algorithm),
                    eps: s(&self.eps),
                    model: s(&self.model),
                    solver: s(&self.solver),
                    args: s(&self.args),
                },
            },
            (None, None) => {
                return Err(Error::Usage("give an instance list or --scen FILES... --agents K".into()))
            }
        };
        Ok(list::ladders(&source, self.all_rungs)?)
    }
}

/// The flags of a run.
#[derive(Args, Debug)]
pub struct RunArgs {
    /// The instance list (CSV with a header; docs/batch.md).
    #[arg(value_name = "LIST")]
    list: Option<PathBuf>,
    #[command(flatten)]
    source: SourceArgs,
    /// The results CSV (required): created, or resumed (its rows are not run again).
    #[arg(long, short = 'o', value_name = "FILE")]
    output: Option<PathBuf>,
    /// Rows run at once: ladders, or with --all-rungs their rungs too; each row is a
    /// mapf-drive process (which solves two Deltas at once by default: see its --jobs).
    #[arg(allow_negative_numbers = true, long, short = 'j', value_name = "N", default_value_t = 1,
          value_parser = clap::value_parser!(u16).range(1..=256))]
    jobs: u16,
    /// Wall-clock limit of each row, in seconds (mapf-drive --timeout; 0: none); a row
    /// that does not stop by itself is killed 5 s later.
    #[arg(allow_negative_numbers = true, long, value_name = "SECS", default_value_t = 300.0)]
    timeout: f64,
    /// Address-space limit of each row's mapf-drive (and of each solver process it
    /// starts), in MiB (0: none) [default: physical memory / --jobs].
    #[arg(allow_negative_numbers = true, long, value_name = "MIB")]
    memory: Option<u64>,
    /// Run only shard I of N: every N-th ladder from the I-th (1 <= I <= N).
    #[arg(allow_negative_numbers = true, long, value_name = "I/N", value_parser = list::parse_shard)]
    shard: Option<(usize, usize)>,
    /// Also write each plan (solved, or the best one found at a limit) into DIR, as
    /// DIR/NAME.json (or .csv, .txt: see --plans-format).
    #[arg(long, value_name = "DIR")]
    plans: Option<PathBuf>,
    /// With --plans: the plans' format, as mapf-drive --format writes it: json, tracker
    /// (needs scen files named `<map>-<even|random>-<N>.scen`), lacam or eecbs; checked for
    /// every instance before anything runs.
    #[arg(long, value_parser = crate::args::choice::<OutputFormat>(), value_name = "FORMAT", default_value_t = OutputFormat::Json, requires = "plans")]
    plans_format: OutputFormat,
    /// The mapf-drive to run [default: the one beside mapf-batch, else mapf-drive on
    /// PATH]; mapf-validate is looked up the same way.
    #[arg(long, value_name = "FILE")]
    drive: Option<PathBuf>,
    /// No progress lines on stderr.
    #[arg(long, short = 'q')]
    quiet: bool,
}

/// The flags of `merge`.
#[derive(Args, Debug)]
pub struct MergeArgs {
    /// The results files to join.
    #[arg(value_name = "FILES", required = true)]
    files: Vec<PathBuf>,
    /// The merged results CSV (default: stdout).
    #[arg(long, short = 'o', value_name = "FILE")]
    output: Option<PathBuf>,
    /// The list the files were run from: name every row it expects that no file has.
    #[arg(long, value_name = "LIST")]
    list: Option<PathBuf>,
    #[command(flatten)]
    source: SourceArgs,
}

fn run_list(args: &RunArgs) -> Result<u8> {
    // Not `required` in clap, which would refuse `mapf-batch merge` too (derive types
    // cannot leave out a required argument that a subcommand negates).
    let output =
        args.output.as_deref().ok_or_else(|| Error::Usage("give the results file: -o FILE".into()))?;
    let mut ladders = args.source.ladders(args.list.as_deref())?;
    if let Some((i, n)) = args.shard {
        ladders = list::shard(ladders, i, n);
    }
    let timeout = crate::args::seconds("--timeout", args.timeout)?;
    let jobs = usize::from(args.jobs);
    let memory = match args.memory {
        Some(0) => None,
        Some(mib) => Some(mib.saturating_mul(1 << 20)),
        None => batch::default_memory(jobs),
    };
    let drive = args.drive.clone().unwrap_or_else(|| batch::sibling("mapf-drive"));
    let validate = batch::sibling("mapf-validate");
    let plans = args.plans.clone().map(|dir| Plans { dir, format: args.plans_format });
    let env = Env { drive, validate, timeout, memory, plans, cancel: Default::default(), cpus: None };
    let name = output.display().to_string();
    let quiet = args.quiet;
    let summary = batch::run_into(output, &ladders, &Options { env, jobs }, |event| match event {
        _ if quiet => {}
        Event::Opened { kept, to_run, torn } => {
            if let Some(bytes) = torn {
                crate::diag!("mapf-batch: {name}: dropped a torn last line ({bytes} bytes) left by a run that was killed");
            }
            crate::diag!("mapf-batch: up to {to_run} rows to run into {name} ({kept} already there)");
        }
        Event::Row { done, row } => crate::diag!("[{done}] {}", batch::progress_line(row)),
    });
    let summary = match summary.map_err(Error::from) {
        Err(Error::Interrupted(signal)) => {
            crate::diag!(
                "mapf-batch: interrupted by {}: the rows written are kept in {name}, the ones in flight dropped; run the same command again to go on",
                mapf_sat::interrupt::name(signal)
            );
            return Ok(Error::Interrupted(signal).exit_code());
        }
        s => s?,
    };
    if !quiet {
        crate::diag!("mapf-batch: {}", summary.line(&name));
    }
    Ok(if summary.invalid > 0 { exit::NO } else { exit::OK })
}

fn merge(args: &MergeArgs) -> Result<u8> {
    let expected = match (&args.list, args.source.scen.is_empty()) {
        (None, true) => None,
        (list, _) => Some(args.source.ladders(list.as_deref())?),
    };
    let merged = merge::merge_files(&args.files, expected.as_deref(), args.output.as_deref())?;
    for note in &merged.notes {
        crate::diag!("mapf-batch merge: note: {note}");
    }
    for m in &merged.missing {
        crate::diag!("mapf-batch merge: missing: {m}");
    }
    crate::diag!("mapf-batch merge: {} rows, {} missing", merged.rows.len(), merged.missing.len());
    Ok(if merged.missing.is_empty() { exit::OK } else { exit::NO })
}

/// Runs `mapf-batch` or `mapf-batch merge`; returns the exit code.
///
/// # Errors
/// Whatever stopped it ([`Error`]); the rows written are kept.
pub fn run(cli: &Cli) -> Result<u8> {
    match &cli.command {
        Some(Command::Merge(args)) => merge(args),
        None => run_list(&cli.run),
    }
}
