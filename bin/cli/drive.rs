//! `mapf-drive`: its flags, the request they make, and the run from the instance to the
//! written plan (the search itself is the library's, [`mapf_sat::search::run`]).

use crate::args::{
    choice, seconds, CertifyArgs, ExportArgs, FormulaArgs, InstanceArgs, OutputArgs, PlanFormatArgs,
};
use crate::error::{Error, Result};
use crate::progress;
use clap::Parser;
use mapf_sat::certify::{self, Certifier};
use mapf_sat::exit;
use mapf_sat::export::{Exporter, Family, Summary};
use mapf_sat::interrupt;
use mapf_sat::plan::{self, Iteration};
use mapf_sat::search::{self, Config, Engine, Event, Guarantee, Outcome, Partial, Proof, Techniques};
use mapf_sat::solver::{self, Solve};

/// Find a plan for a MAPF instance with the MDD-SAT family and a SAT solver.
///
/// The default engine (with the embedded solvers; solver processes get the classic loop)
/// plans groups of agents, merges two when their plans collide,
/// and solves each group's F(mu0 + Delta, Delta') on one incremental solver, adding
/// clauses (wider MDDs, the conflicts its plans had) instead of building new formulas,
/// from a lower bound up; its Deltas are per group (docs/engine.md). --engine classic
/// is the paper's loop: Delta = 0, 1, 2, ..., one new formula each, until the first SAT.
/// optimal (MDD-SAT) proves the plan sum-of-costs optimal; bounded (eMDD-SAT, --eps)
/// within (1 + eps) of the optimum; unbounded (uMDD-SAT) gives a valid plan and a proven
/// lower bound; makespan proves the makespan optimal. Every model is checked against the
/// formula before it is believed, and a solver that crashes, times out or prints garbage
/// is reported as such, never as UNSAT.
///
/// Progress (one line per iteration) goes to stderr, the plan to stdout or -o: JSON, or
/// with --format a MAPF Tracker row, a LaCAM result file or EECBS paths (docs/plan.md).
///
/// --export DIR keeps the formulas around the optimum (the last UNSAT and the first SAT)
/// as competition-clean .cnf.xz benchmark files with a manifest and a family description
/// (docs/export.md); it uses the classic loop. --certify checks DRAT refutations with an
/// independent checker and says in the plan whether the lower bound is certified: of
/// every UNSAT answer in the classic loop (so with every solver process), of one classic
/// formula at the bound minus one after the default engine (with --solver
/// embedded-cadical; docs/certify.md).
///
/// Beside the SAT search, a constructive planner (LaCAM) finds a first plan and a
/// neighbourhood search makes it cheaper; the run stops as soon as that plan meets the
/// algorithm's promise against the proven bound (bounded: within (1 + eps); unbounded:
/// the first plan), and --anytime keeps improving it until --timeout or a proof.
///
/// Exit codes: 0 plan found, 1 no plan exists, 2 usage/input/I-O error, 3 solver
/// failed, 4 limit reached (--timeout, --memory, --solver-timeout, --max-delta, --max-clauses; the
/// output is then a limit result: "status": "limit", the proven lower bound and the best
/// plan found, if any), 5 plan written but its lower bound not certified (--certify),
/// 129/130/143 interrupted by SIGHUP/SIGINT/SIGTERM (the solver is killed and the limit
/// result is written as for a limit; a second signal stops that write).
#[derive(Parser, Debug)]
#[command(name = "mapf-drive", version, about, long_about, max_term_width = 100)]
pub struct Args {
    #[command(flatten)]
    instance: InstanceArgs,
    #[command(flatten)]
    formula: FormulaArgs,
    /// SAT solver: embedded (built in, the default), a preset (kissat, cadical, minisat,
    /// picosat, cryptominisat5, glucose) or a command line, where {} stands for the
    /// formula file (without {} the formula goes to the command's stdin).
    #[arg(long, value_name = "SOLVER", default_value = solver::DEFAULT_SPEC)]
    solver: String,
    /// Wall-clock limit for the whole search, in seconds (0: none).
    #[arg(allow_negative_numbers = true, long, value_name = "SECS", default_value_t = 300.0)]
    timeout: f64,
    /// Wall-clock limit for one solver call, in seconds (default: what is left of --timeout).
    #[arg(allow_negative_numbers = true, long, value_name = "SECS")]
    solver_timeout: Option<f64>,
    /// Resident-memory limit of this process, in MiB (0: none): past it the run stops as
    /// at --timeout and writes the limit result with the best plan found (checked every
    /// 10 ms on Linux; a solver process's memory is its own).
    #[arg(allow_negative_numbers = true, long, value_name = "MIB", default_value_t = 0)]
    memory: u64,
    /// Largest Delta to try before giving up (the default engine: in any one group).
    #[arg(allow_negative_numbers = true, long, value_name = "D")]
    max_delta: Option<u32>,
    /// Cores to keep busy (1 to 64; at most the processors the run may use, its CPU
    /// affinity and quota) [default: 2, or 1 on a one-core machine]. The SAT side keeps
    /// one (the classic loop: it solves N Deltas at once, a thread, solver process and
    /// formula each, the smallest ones not answered yet, so the answers are those of one
    /// at a time, sooner), the planner the rest; with none left, one planner thread shares
    /// a core within a budget that leaves the proof most of it (docs/engine.md).
    #[arg(allow_negative_numbers = true, long, short = 'j', value_name = "N", value_parser = clap::value_parser!(u16).range(1..=64))]
    jobs: Option<u16>,
    /// The search: default (independence detection, incremental solving, lazy widening,
    /// lazy conflicts for bounded, a lower bound first; docs/engine.md) or classic (the paper's loop,
    /// a new formula per Delta; --export and solver processes always use it: the default
    /// engine needs an embedded solver). The default engine shapes its formulas with
    /// --model, --amo and --cardinality, not --one-position or --max-clauses.
    #[arg(long, value_parser = choice::<Engine>(), default_value_t = Engine::Default, help_heading = "Engine")]
    engine: Engine,
    /// Default engine: a fresh solver for every call instead of one per group.
    #[arg(long, help_heading = "Engine")]
    no_incremental: bool,
    /// Default engine: one group of all agents instead of independence detection.
    #[arg(long, help_heading = "Engine")]
    no_independence: bool,
    /// Default engine: every conflict clause from the start, for every algorithm (the
    /// default but for bounded, which adds them only where a plan collided).
    #[arg(long, help_heading = "Engine")]
    no_lazy_conflicts: bool,
    /// Default engine: conflict clauses only where a plan collided, for every algorithm.
    #[arg(long, help_heading = "Engine", conflicts_with = "no_lazy_conflicts")]
    lazy_conflicts: bool,
    /// Default engine: every agent's MDD as wide as Delta instead of widened on demand.
    #[arg(long, help_heading = "Engine")]
    no_lazy_widening: bool,
    /// Default engine: start at Delta = 0 instead of at a lower bound.
    #[arg(long, help_heading = "Engine")]
    no_lower_bound: bool,
    /// Either engine: no constructive planner or neighbourhood search beside the SAT
    /// search, so no incumbent: the SAT search alone decides, and a limit result has no
    /// plan (answers are then the same from run to run; docs/engine.md#the-incumbent).
    #[arg(long, help_heading = "Engine", conflicts_with = "anytime")]
    no_planner: bool,
    #[command(flatten)]
    output: OutputArgs,
    #[command(flatten)]
    format: PlanFormatArgs,
    /// Keep improving the plan until --timeout or a proven optimum, whatever the
    /// algorithm would stop at: the constructive planner's first plan, made cheaper by
    /// neighbourhood search (A* and optimal SAT repairs), against the lower bound the SAT
    /// search keeps raising; writes the best plan with its proven lower bound (a limit
    /// result, exit 4, when the optimum is not proven in time; with --eps or --unbounded,
    /// a plan that keeps that algorithm's promise is solved, exit 0).
    #[arg(long)]
    anytime: bool,
    /// Seed of the constructive planner's and the neighbourhood search's random choices
    /// (planner thread k draws from seed + k).
    #[arg(allow_negative_numbers = true, long, value_name = "N", default_value_t = 0)]
    seed: u64,
    /// No progress lines on stderr.
    #[arg(long, short = 'q')]
    quiet: bool,
    #[command(flatten)]
    export: ExportArgs,
    #[command(flatten)]
    certify: CertifyArgs,
}

impl Args {
    /// Returns the search request these flags make.
    ///
    /// # Errors
    /// [`Error::Usage`] for contradicting flags or a bad number of seconds.
    pub fn config(&self) -> Result<Config> {
        let (algorithm, eps) = self.formula.algorithm()?;
        Ok(Config {
            algorithm,
            eps,
            model: self.formula.model.model,
            amo: self.formula.amo,
            one_position: self.formula.one_position,
            cardinality: self.formula.cardinality,
            timeout: seconds("--timeout", self.timeout)?,
            solver_timeout: match self.solver_timeout {
                Some(s) => seconds("--solver-timeout", s)?,
                None => None,
            },
            max_delta: self.max_delta,
            max_clauses: self.formula.max_clauses,
            jobs: self.jobs.map_or_else(search::default_jobs, usize::from),
            command: std::env::args().collect(),
            // The exported benchmark formulas are the paper's loop's.
            engine: if self.export.export.is_some() { Engine::Classic } else { self.engine },
            techniques: Techniques {
                incremental: !self.no_incremental,
                independence: !self.no_independence,
                lazy_conflicts: match (self.lazy_conflicts, self.no_lazy_conflicts) {
                    (true, _) => Some(true),
                    (_, true) => Some(false),
                    _ => None,
                },
                lazy_widening: !self.no_lazy_widening,
                lower_bound: !self.no_lower_bound,
                planner: !self.no_planner,
            },
            solver: self.solver.clone(),
            refute: self.certify.certify,
            anytime: self.anytime,
            seed: self.seed,
            ..Config::default()
        })
    }
}

/// Runs `mapf-drive`: the search on the instance with the solver (behind `--export`'s
/// exporter and `--certify`'s certifier, which only forward without their flags), then
/// the plan (or the limit result) written; returns the exit code.
///
/// # Errors
/// Whatever stopped the run ([`Error`]); a limit result is written first.
pub fn run(args: &Args) -> Result<u8> {
    let config = args.config()?;
    let instance = args.instance.load()?;
    plan::format::writable(&instance, args.format.format)?;
    // Checked now, not after the search: a path that cannot be written fails at once.
    let output = args.output.open(&instance.files())?;
    let mut solver = solver::from_spec(&args.solver)?;
    let family = Family::new(&instance, &config);
    let mut exporter = Exporter::new(solver.as_mut(), args.export.options()?, family)?;
    let mut certifier = Certifier::new(&mut exporter as &mut dyn Solve, args.certify.options()?)
        .map_err(|e| Error::io("proof temp directory", e))?;
    if args.certify.certify && !certifier.solver_writes_proofs() {
        crate::diag!(
            "mapf-drive: warning: --certify: solver `{}` writes no DRAT proof, so this run will not be certified (use --solver kissat or cadical)",
            args.solver
        );
    }
    if args.memory > 0 {
        interrupt::watch_memory(args.memory.saturating_mul(1 << 20));
    }
    let searched = search(&instance, &config, &mut certifier, args.quiet);
    let searched = memory_is_a_limit(searched, args.memory);
    let records = certifier.into_records();
    let found = searched.as_ref().ok().and_then(|o| o.iterations.last()).map(|it| it.delta);
    let exported = exporter.finish(
        found,
        |delta| records.iter().find(|r| r.delta == delta).map(|r| r.certified),
        |dir| {
            crate::diag!(
                "mapf-drive: waiting for {}'s lock: another run is merging into its manifest",
                dir.display()
            )
        },
    );
    let solver_name = solver.name();
    let write = |plan: plan::Plan| -> Result<()> {
        let text = plan::write(&plan, &instance, args.format.format)?;
        Ok(output.write(|out| out.write_all(text.as_bytes()))?)
    };
    let certify = args.certify.certify;
    let mut outcome = match searched {
        Ok(outcome) => outcome,
        // A limit still reports what was proved (and the best plan, if any), then exits 4.
        Err(search::Error::Stopped(mut partial)) => {
            // A signal stopped the search: what it found is still written (a second
            // signal stops that), and the exit code is still the signal's.
            interrupt::clear();
            let certified = certify.then(|| certify_bound(&records, &partial.proof, &mut partial.iterations));
            let exported = exported?;
            let mut plan = partial.plan(&config, &solver_name);
            plan.meta.certified = certified;
            write(plan)?;
            if !args.quiet {
                crate::diag!("{}", best_line(&partial));
            }
            exported_before(partial.signal, exported.as_ref());
            return Err(Error::Stopped(partial));
        }
        Err(e) => {
            exported_before(interrupt::pending(), exported.as_ref().ok().and_then(Option::as_ref));
            return Err(e.into());
        }
    };
    let exported = exported?;
    let certified = certify.then(|| certify_bound(&records, &outcome.proof, &mut outcome.iterations));
    let mut plan = outcome.plan(&config, &solver_name);
    plan.meta.certified = certified;
    write(plan)?;
    if !args.quiet {
        crate::diag!("{}", summary(&outcome));
        if let Some(stats) = &outcome.engine {
            crate::diag!("engine: {stats}");
        }
        if let Some(s) = &exported {
            crate::diag!("{}", s.line());
        }
    }
    match certified {
        Some(false) => {
            crate::diag!("mapf-drive: lower bound {} NOT certified:", outcome.lower_bound);
            if let Proof::Missing(why) = &outcome.proof {
                crate::diag!("  {why}");
            }
            for line in certify::failures(&outcome.iterations) {
                crate::diag!("  {line}");
            }
            return Ok(exit::NOT_CERTIFIED);
        }
        Some(true) if !args.quiet => {
            let from = proof_from(&outcome.proof, outcome.iterations.len()).unwrap_or_default();
            crate::diag!("{}", certify::certified_line(&outcome.iterations[from..], outcome.lower_bound))
        }
        _ => {}
    }
    Ok(exit::OK)
}

/// Runs the search, with a progress line per decided Delta and improved bound on stderr
/// unless `quiet`.
fn search(
    instance: &mapf_sat::Instance,
    config: &Config,
    solver: &mut dyn Solve,
    quiet: bool,
) -> search::Result<Outcome> {
    let mut ticker = None;
    let searched = search::run(instance, config, solver, |event| match event {
        _ if quiet => {}
        Event::Solving { delta, mu, clauses, .. } => {
            let label = format!("delta {delta:>3}  mu {mu:>4}  clauses {clauses:>10}");
            ticker = Some(progress::Ticker::start(label));
        }
        Event::Finished(it) => {
            ticker = None;
            crate::diag!("{}", progress::line(it));
        }
        Event::Bounds { cost, lower, seconds } => {
            crate::diag!("{}", progress::bounds_line(cost, lower, seconds))
        }
        Event::Polished(polish) => crate::diag!("{}", progress::polish_line(&polish)),
    });
    drop(ticker);
    searched
}

/// Says which exported formulas are whole files in the manifest when a signal stopped
/// the run: their answers were known before it.
fn exported_before(signal: Option<i32>, exported: Option<&Summary>) {
    if let (Some(signal), Some(s)) = (signal, exported) {
        if !s.written.is_empty() {
            crate::diag!("mapf-drive: interrupted by {}: {}", interrupt::name(signal), s.line());
        }
    }
}

/// Returns `searched` with a stop by the memory watch (`--memory mib`) as a limit, not
/// a signal: exit 4, and the limit result names the flag.
fn memory_is_a_limit(searched: search::Result<Outcome>, mib: u64) -> search::Result<Outcome> {
    use mapf_sat::interrupt::MEMORY;
    let reason = || format!("memory limit reached (--memory {mib} MiB)");
    match searched {
        Err(search::Error::Stopped(mut partial)) if partial.signal == Some(MEMORY) => {
            interrupt::clear();
            partial.signal = None;
            partial.reason = reason();
            Err(search::Error::Stopped(partial))
        }
        Err(
            search::Error::Interrupted(MEMORY)
            | search::Error::Solver(mapf_sat::SolverError::Interrupted { signal: MEMORY, .. }),
        ) => {
            interrupt::clear();
            Err(search::Error::Limit(reason()))
        }
        other => other,
    }
}

/// Returns the line of a limit result's best plan: its cost, the bound and the gap.
fn best_line(partial: &Partial) -> String {
    match &partial.best {
        Some((_, soc, makespan)) => format!(
            "best plan: sum of costs {soc}, makespan {makespan}, lower bound {}, gap {}",
            partial.lower_bound,
            progress::gap(*soc, partial.lower_bound)
        ),
        None => format!("no plan found; lower bound {}", partial.lower_bound),
    }
}

/// Returns the one-line result: cost, what was proven, and the guarantee.
fn summary(o: &Outcome) -> String {
    let (soc, lb) = (o.sum_of_costs, o.lower_bound);
    let ratio = if lb == 0 { 1.0 } else { soc as f64 / lb as f64 };
    let what = match o.guarantee {
        Guarantee::Optimal => "proven optimal".to_owned(),
        Guarantee::Factor(eps) => {
            format!("ratio to lower bound {ratio:.4}, guaranteed <= {:.4}", 1.0 + eps.to_f64())
        }
        Guarantee::AtMost(bound) => {
            format!("ratio to lower bound {ratio:.4}, guaranteed sum of costs <= {bound}")
        }
        Guarantee::MakespanOptimal => "makespan proven optimal".to_owned(),
        Guarantee::Valid => format!("ratio to lower bound {ratio:.4}"),
    };
    let bound = match o.guarantee {
        Guarantee::MakespanOptimal => format!("makespan lower bound {lb}"),
        _ => format!("lower bound {lb}"),
    };
    format!(
        "sum of costs {soc}, makespan {}, {bound} ({what}), {} iterations",
        o.makespan,
        o.iterations.len()
    )
}

/// Copies the certifier's `records` into the iterations `proof` names and returns
/// whether they certify the lower bound (never, when `proof` names none that could).
fn certify_bound(records: &[certify::Record], proof: &Proof, iterations: &mut [Iteration]) -> bool {
    match proof_from(proof, iterations.len()) {
        Some(from) => certify::apply(records, &mut iterations[from..]),
        None => false,
    }
}

/// Returns the index of the first of `len` iterations that `proof` names, if it names any.
fn proof_from(proof: &Proof, len: usize) -> Option<usize> {
    match proof {
        Proof::From(from) => Some((*from).min(len)),
        Proof::Missing(_) => None,
    }
}
