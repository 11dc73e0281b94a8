//! The flag groups the binaries share (`#[command(flatten)]`): where the instance comes
//! from, the formula's choices, the output, the plan file, and the value parsers of
//! choices and seconds. A field's doc comment is its `--help` text.

use crate::error::{Error, Result};
use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use clap::Args;
use mapf_sat::algorithm::{Algorithm, Eps};
use mapf_sat::amo::Amo;
use mapf_sat::cardinality::Cardinality;
use mapf_sat::distances::Distances;
use mapf_sat::encode::{Encoding, Params};
use mapf_sat::instance::{json, movingai, Instance};
use mapf_sat::model::Model;
use mapf_sat::names::Named;
use mapf_sat::output::Output;
use mapf_sat::plan::format::Contents;
use mapf_sat::plan::{Format, OutputFormat};
use mapf_sat::search;
use std::path::{Path, PathBuf};

/// Returns the value parser of a choice flag: the names of the library's table
/// ([`mapf_sat::names`]), listed with their help lines in `--help`.
#[must_use]
pub fn choice<T: Named + Clone + Send + Sync>() -> impl TypedValueParser<Value = T> {
    let values = T::CHOICES.iter().map(|&(_, name, help)| PossibleValue::new(name).help(help));
    PossibleValuesParser::new(values).try_map(|name| mapf_sat::names::parse::<T>(&name))
}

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
    #[arg(allow_negative_numbers = true, long, short = 'k', value_name = "K")]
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
    #[arg(long, value_parser = choice::<Model>(), default_value_t = Model::Standard)]
    pub model: Model,
}

/// Returns the limit `secs` of `flag` gives: `None` for 0 (no limit).
///
/// # Errors
/// [`Error::Usage`] for a negative, non-finite or too large number (above
/// [`search::MAX_SECONDS`]).
pub fn seconds(flag: &str, secs: f64) -> Result<Option<std::time::Duration>> {
    use search::{SecondsError, MAX_SECONDS};
    search::time_limit(secs).map_err(|e| {
        Error::Usage(match e {
            SecondsError::TooLarge(s) if s.is_finite() => {
                format!("{flag} {s} is more than {MAX_SECONDS:e} seconds (31 years); give 0 for no limit")
            }
            SecondsError::TooLarge(s) | SecondsError::Negative(s) => {
                format!("{flag} must be a non-negative number of seconds, not {s}")
            }
        })
    })
}

/// The choice of algorithm and encodings that shapes every formula.
#[derive(Debug, Clone, Args)]
pub struct FormulaArgs {
    /// Algorithm: optimal (MDD-SAT), bounded (eMDD-SAT, needs --eps or takes 0.01),
    /// unbounded (uMDD-SAT) or makespan (full-horizon MDDs, makespan-optimal).
    #[arg(long, value_parser = choice::<Algorithm>(), value_name = "ALGORITHM")]
    pub algorithm: Option<Algorithm>,
    /// Suboptimality factor of the bounded algorithm (implies --algorithm bounded): the
    /// plan costs at most (1 + EPS) times the optimum.
    #[arg(allow_negative_numbers = true, long, value_name = "EPS")]
    pub eps: Option<Eps>,
    /// Shorthand for --algorithm unbounded.
    #[arg(long, conflicts_with = "eps")]
    pub unbounded: bool,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub model: ModelArgs,
    /// At-most-one encoding for one_position and vertex_conflict groups.
    #[arg(long, value_parser = choice::<Amo>(), default_value_t = Amo::BySize)]
    pub amo: Amo,
    /// Also write the one_position family (at most one vertex per agent and time). It is
    /// implied: every other constraint holds for the one path mapf-decode follows.
    #[arg(long)]
    pub one_position: bool,
    /// Cardinality encoding of the cost bound [default: seqcounter, the paper's, for
    /// mapf-encode, --engine classic and solver processes; the default engine's choice is
    /// in docs/engine.md].
    #[arg(long, value_parser = choice::<Cardinality>())]
    pub cardinality: Option<Cardinality>,
    /// Refuse, before building it, a formula that could have more clauses than this
    /// (the default needs about 4 GB).
    #[arg(allow_negative_numbers = true, long, value_name = "N", default_value_t = mapf_sat::encode::DEFAULT_MAX_CLAUSES)]
    pub max_clauses: u64,
}

impl FormulaArgs {
    /// Returns the algorithm and eps these flags select.
    ///
    /// # Errors
    /// [`Error::Usage`] when the flags contradict each other.
    pub fn algorithm(&self) -> Result<(Algorithm, Eps)> {
        use mapf_sat::algorithm::ChoiceError;
        mapf_sat::algorithm::choose(self.algorithm, self.eps, self.unbounded).map_err(|e| {
            Error::Usage(match e {
                ChoiceError::EpsWithout(a) => format!("--eps applies to --algorithm bounded, not {a}"),
                ChoiceError::UnboundedWith(a) => format!("--unbounded contradicts --algorithm {a}"),
                ChoiceError::EpsWithUnbounded => "--eps contradicts --unbounded".into(),
            })
        })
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
    /// Returns the output, opened and checked now, before the work that makes it
    /// ([`Output::open`]): refused if it is one of `inputs`.
    ///
    /// # Errors
    /// As [`Output::open`].
    pub fn open(&self, inputs: &[&Path]) -> Result<Output> {
        Ok(Output::open(self.output.as_deref(), inputs)?)
    }
}

/// The plan file a binary reads, and its format (docs/plan.md).
#[derive(Debug, Clone, Args)]
pub struct PlanFileArgs {
    /// Plan file format: auto detects json (`{`), tracker (a CSV header with a map_name
    /// column), eecbs (`Agent 0: ...`) and lacam (`key=value` lines) by the first
    /// non-blank line.
    #[arg(long, value_parser = choice::<Format>(), default_value_t = Format::Auto)]
    pub format: Format,
    /// The plan file; `-` reads stdin.
    #[arg(value_name = "PLAN", default_value = "-")]
    pub plan: PathBuf,
}

impl PlanFileArgs {
    /// Returns what the plan file holds for `instance` ([`mapf_sat::plan::load`]).
    ///
    /// # Errors
    /// [`Error::Input`] if it cannot be read, is malformed, or (a tracker CSV) has no row
    /// for the instance.
    pub fn load(&self, instance: &Instance) -> Result<Contents> {
        Ok(mapf_sat::plan::load(&self.plan, instance, self.format)?)
    }

    /// Returns the instance `instance` names and what the plan file holds for it.
    /// Without `--agents` the instance has as many agents as the plan has paths (the
    /// scen's first N), so a 5-agent plan on a 10-row scen is checked as the 5-agent
    /// instance it was made for; a plan with no path or more paths than the scen has
    /// rows is read against every agent (and its verdict names the count).
    ///
    /// # Errors
    /// As [`InstanceArgs::load`] and [`PlanFileArgs::load`].
    pub fn load_with(&self, instance: &InstanceArgs) -> Result<(Instance, Contents)> {
        let every = instance.load()?;
        let (name, text) = mapf_sat::plan::format::load_text(&self.plan)?;
        let contents = mapf_sat::plan::read(&text, &name, &every, self.format)?;
        let counts: Vec<usize> = contents.plans.iter().map(|f| f.plan.paths.len()).collect();
        let fewer = match counts.as_slice() {
            [n, rest @ ..] if instance.agents.is_none() && rest.iter().all(|m| m == n) => Some(*n),
            _ => None,
        };
        if let Some(n) = fewer.filter(|&n| n > 0 && n < every.agents.len()) {
            let first_n = InstanceArgs { agents: Some(n), ..instance.clone() };
            let inst = first_n.load()?;
            if let Ok(c) = mapf_sat::plan::read(&text, &name, &inst, self.format) {
                return Ok((inst, c));
            }
        }
        Ok((every, contents))
    }
}

/// The plan file format a binary writes (docs/plan.md).
#[derive(Debug, Clone, Copy, Args)]
pub struct PlanFormatArgs {
    /// Plan file format: json (mapf-sat's, with every claim and iteration), tracker (MAPF
    /// Tracker results CSV; needs a scen named `<map>-<even|random>-<N>.scen`), lacam (LaCAM
    /// result file, opens in Kei18's mapf-visualizer) or eecbs (EECBS --outputPaths).
    #[arg(long, value_parser = choice::<OutputFormat>(), default_value_t = OutputFormat::Json)]
    pub format: OutputFormat,
}

/// One formula: the instance, the iteration (Delta and the horizon) and the choices
/// that shape it, as mapf-encode writes it and mapf-decode rebuilds it.
#[derive(Debug, Clone, Args)]
pub struct IterationArgs {
    #[command(flatten)]
    #[allow(missing_docs)]
    pub instance: InstanceArgs,
    /// Delta: extra steps over each agent's shortest path (the iteration number).
    #[arg(allow_negative_numbers = true, long, short = 'd', default_value_t = 0, value_name = "D")]
    pub delta: u32,
    /// Makespan bound mu (default: mu0 + Delta).
    #[arg(allow_negative_numbers = true, long, value_name = "MU")]
    pub makespan: Option<u32>,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub formula: FormulaArgs,
}

impl IterationArgs {
    /// Returns the distances of `instance` (the one these flags name) and the formula
    /// these flags select for it.
    ///
    /// # Errors
    /// As [`IterationArgs::params`]; [`Error::Unsolvable`] for an unreachable goal,
    /// [`Error::Limit`] above `--max-clauses`.
    pub fn encode(&self, instance: &Instance) -> Result<(Distances, Encoding)> {
        let dist = Distances::new(instance)?;
        let params = self.params(&dist)?;
        let enc = mapf_sat::encode::encode_at_most(instance, &dist, &params, self.formula.max_clauses)?;
        Ok((dist, enc))
    }

    /// Returns the encoder parameters these flags select for an instance with `dist`.
    ///
    /// # Errors
    /// [`Error::Usage`] for contradicting flags or a makespan below mu0.
    pub fn params(&self, dist: &Distances) -> Result<Params> {
        use mapf_sat::encode::EncodeError;
        let (algorithm, eps) = self.formula.algorithm()?;
        let model = self.formula.model.model;
        let params = Params::iteration(model, algorithm, eps, dist, self.delta, self.makespan).map_err(|e| {
            Error::Usage(match e {
                EncodeError::HorizonOverflow { delta, mu0 } => format!(
                    "--delta {delta} is too large: mu0 + Delta = {mu0} + {delta} is above the largest makespan {}",
                    u32::MAX
                ),
                EncodeError::HorizonTooShort { mu, mu0, .. } => {
                    format!("--makespan {mu} is below mu0 = {mu0}: no plan fits")
                }
                other => other.to_string(),
            })
        })?;
        Ok(Params {
            amo: self.formula.amo,
            one_position: self.formula.one_position,
            cardinality: self.formula.cardinality.unwrap_or_default(),
            ..params
        })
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
    #[arg(
        allow_negative_numbers = true,
        long,
        value_name = "SECS",
        requires = "export",
        help_heading = "Benchmark export"
    )]
    pub export_min_seconds: Option<f64>,
    /// With --export: keep only formulas the solver needed at most SECS for.
    #[arg(
        allow_negative_numbers = true,
        long,
        value_name = "SECS",
        requires = "export",
        help_heading = "Benchmark export"
    )]
    pub export_max_seconds: Option<f64>,
    /// With --export: xz preset, 0 (fastest) to 9 (smallest).
    #[arg(allow_negative_numbers = true, long, value_name = "N", default_value_t = mapf_sat::export::DEFAULT_XZ_LEVEL,
          requires = "export", help_heading = "Benchmark export")]
    pub export_xz_level: u32,
}

impl ExportArgs {
    /// Returns the export options, or `None` without `--export`.
    ///
    /// # Errors
    /// [`Error::Usage`] for a negative or non-finite number of seconds.
    pub fn options(&self) -> Result<Option<mapf_sat::export::Options>> {
        let Some(dir) = &self.export else { return Ok(None) };
        for (flag, v) in [
            ("--export-min-seconds", self.export_min_seconds),
            ("--export-max-seconds", self.export_max_seconds),
        ] {
            if v.is_some_and(|s| !s.is_finite() || s < 0.0) {
                return Err(Error::Usage(format!("{flag} must be a non-negative number of seconds")));
            }
        }
        Ok(Some(mapf_sat::export::Options {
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
    #[arg(long, value_name = "CHECKER", default_value = mapf_sat::certify::checker::DEFAULT,
          requires = "certify", help_heading = "Certified bounds")]
    pub certify_checker: String,
    /// With --certify: wall-clock limit for one proof check, in seconds (0: none).
    #[arg(
        allow_negative_numbers = true,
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
    pub fn options(&self) -> Result<Option<mapf_sat::certify::Options>> {
        if !self.certify {
            return Ok(None);
        }
        let timeout = seconds("--certify-timeout", self.certify_timeout)?;
        let checker = mapf_sat::certify::Checker::new(&self.certify_checker)?;
        Ok(Some(mapf_sat::certify::Options { checker, timeout, temp_dir: None }))
    }
}
