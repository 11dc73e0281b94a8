//! `mapf-decode`: its flags, the formula read or rebuilt, the answer checked and the plan written.

use crate::args::{InstanceArgs, IterationArgs, OutputArgs, PlanFormatArgs};
use crate::error::{Error, Result};
use clap::Parser;
use mapf_sat::decode;
use mapf_sat::decode::VarMap;
use mapf_sat::exit;
use mapf_sat::instance::{json, movingai, InputError, InputErrorKind, Instance};
use mapf_sat::plan::{self, Claims, Meta, Plan};
use mapf_sat::solver::{check, output};
use mapf_sat::{cnf, header, Model};
use std::io::Read;
use std::path::{Path, PathBuf};

/// Read a SAT solver's answer to a formula written by mapf-encode and write the plan.
///
/// The formula is either a file written by mapf-encode (--cnf: its header names the
/// instance and maps variables back to agents, vertices and times; --map/--scen/--graph,
/// if given, must match its fingerprint) or rebuilt in memory from the same instance and
/// iteration flags mapf-encode was given, so a pure pipe works:
/// `mapf-encode ARGS | kissat | mapf-decode ARGS`.
///
/// The answer is the solver's stdout in the competition format (s and v lines, as
/// kissat, cadical, picosat and cryptominisat5 print it) or a minisat result file
/// (SAT then literals / UNSAT / INDET); the format is detected. The model is checked
/// against every clause of the formula before a plan is written.
///
/// Exit codes: 0 plan written, 1 the solver said UNSATISFIABLE (no plan within the
/// formula's bounds), 2 usage/input/I-O error, a formula header that does not fit its
/// instance, or a model that does not fit the formula, 4 the solver gave no answer
/// (UNKNOWN / INDET) or the formula is above --max-clauses, 129/130/143 interrupted by
/// SIGHUP/SIGINT/SIGTERM.
#[derive(Parser, Debug)]
#[command(name = "mapf-decode", version, about, long_about, max_term_width = 100)]
pub struct Args {
    /// The formula (DIMACS written by mapf-encode); without it the formula is rebuilt
    /// from the instance and iteration flags.
    #[arg(long, value_name = "FILE")]
    cnf: Option<PathBuf>,
    /// The solver's answer (default: stdin).
    #[arg(value_name = "ANSWER", default_value = "-")]
    answer: PathBuf,
    #[command(flatten)]
    iteration: IterationArgs,
    #[command(flatten)]
    output: OutputArgs,
    #[command(flatten)]
    format: PlanFormatArgs,
}

fn read(path: &Path) -> Result<String> {
    let name = path.display().to_string();
    let mut text = String::new();
    if path.as_os_str() == "-" {
        std::io::stdin().read_to_string(&mut text).map_err(|e| Error::io("<stdin>", e))?;
    } else {
        text = std::fs::read_to_string(path).map_err(|e| Error::io(name, e))?;
    }
    Ok(text)
}

/// Returns the instance the header names, looking its paths up as written and then
/// relative to the formula's folder.
fn instance_of(h: &header::Header, cnf_path: &Path) -> Result<Instance> {
    let base = cnf_path.parent().unwrap_or(Path::new("."));
    let locate = |p: &str| {
        let p = PathBuf::from(p);
        if p.exists() || p.is_absolute() {
            p
        } else {
            base.join(p)
        }
    };
    let k = Some(h.agents);
    match (&h.graph, &h.scen) {
        (Some(g), _) => Ok(json::load(&locate(g), k)?),
        (None, Some(s)) => Ok(movingai::load(h.map.as_deref().map(locate).as_deref(), &locate(s), k)?),
        (None, None) => Err(Error::Usage(format!(
            "{}: the header names no instance file; give --scen/--map or --graph",
            cnf_path.display()
        ))),
    }
}

/// The formula to decode against: its clauses, variable map, model and instance.
struct Formula {
    name: String,
    cnf: mapf_sat::Cnf,
    var_map: VarMap,
    model: Option<Model>,
    instance: Instance,
}

/// Reads the formula from `--cnf`, checking that a given instance is the header's.
fn from_file(path: &Path, args: &InstanceArgs) -> Result<Formula> {
    let name = path.display().to_string();
    let text = read(path)?;
    let h = header::parse(&text, &name)?;
    let cnf = cnf::parse_dimacs(&text, &name)?;
    if h.family_totals != (u64::from(cnf.num_vars()), cnf.num_clauses() as u64) {
        let (v, c) = h.family_totals;
        return Err(Error::Input(InputError::file(
            &name,
            InputErrorKind::Message(format!(
                "the header's families add up to {v} variables and {c} clauses, the body has {} and {}: not the formula mapf-encode wrote",
                cnf.num_vars(),
                cnf.num_clauses()
            )),
        )));
    }
    let given = args.scen.is_some() || args.graph.is_some();
    let instance = if given { args.load()? } else { instance_of(&h, path)? };
    h.check(&name, instance.graph.num_vertices())?;
    if instance.fingerprint() != h.fingerprint {
        return Err(Error::Usage(format!(
            "{name} was written for instance {}, but this instance is {}: refusing a model of another formula",
            h.fingerprint,
            instance.fingerprint()
        )));
    }
    Ok(Formula {
        name,
        cnf,
        var_map: h.var_map.clone(),
        model: h.param("model").and_then(Model::from_name),
        instance,
    })
}

/// Rebuilds the formula mapf-encode writes for these flags.
fn rebuilt(args: &Args) -> Result<Formula> {
    let instance = args.iteration.instance.load()?;
    let (_, enc) = args.iteration.encode(&instance)?;
    let var_map = VarMap::of(&enc);
    Ok(Formula {
        name: "the rebuilt formula".into(),
        cnf: enc.cnf,
        var_map,
        model: Some(args.iteration.formula.model.model),
        instance,
    })
}

/// Runs `mapf-decode`; returns the exit code (1: the solver said UNSAT).
///
/// # Errors
/// Whatever stopped it ([`Error`]); nothing is written then.
pub fn run(args: &Args) -> Result<u8> {
    let f = match &args.cnf {
        Some(path) => from_file(path, &args.iteration.instance)?,
        None => rebuilt(args)?,
    };
    plan::format::writable(&f.instance, args.format.format)?;
    let mut inputs = f.instance.files();
    inputs.extend(args.cnf.as_deref());
    inputs.push(&args.answer);
    let output = args.output.open(&inputs)?;
    let answer_name =
        if args.answer.as_os_str() == "-" { "<stdin>".to_owned() } else { args.answer.display().to_string() };
    let answer_text = read(&args.answer)?;
    let bad_answer = |m: String| Error::Input(InputError::file(&answer_name, InputErrorKind::Message(m)));
    let is_minisat =
        answer_text.split_whitespace().next().is_some_and(|w| matches!(w, "SAT" | "UNSAT" | "INDET"));
    let parsed = if is_minisat {
        output::parse_minisat_result(&answer_text)
    } else {
        output::parse_competition(&answer_text)
    };
    let literals = match parsed.map_err(|e| bad_answer(e.to_string()))? {
        output::Outcome::Sat(lits) => lits,
        output::Outcome::Unsat => {
            crate::diag!("mapf-decode: UNSATISFIABLE: no plan within this formula's bounds");
            return Ok(exit::NO);
        }
        output::Outcome::Unknown(said) => {
            return Err(Error::Limit(format!("the solver gave no answer ({said})")))
        }
    };
    let model =
        check::model(&f.cnf, &literals).map_err(|e| bad_answer(format!("not a model of {}: {e}", f.name)))?;
    // The model is this run's input: one that gives no plan is a bad answer file (2),
    // not a solver that failed under mapf-sat's watch (3).
    let paths = decode::paths(&f.var_map, &f.instance.graph, &model)
        .map_err(|e| bad_answer(format!("the model gives no plan: {e}")))?;
    let mut plan = Plan::new(paths);
    plan.claims = Claims {
        sum_of_costs: Some(plan.sum_of_costs()),
        makespan: Some(plan.makespan()),
        ..Claims::default()
    };
    plan.meta = Meta { model: f.model, ..Meta::default() };
    let text = plan::write(&plan, &f.instance, args.format.format)?;
    output.write(|out| out.write_all(text.as_bytes()))?;
    Ok(exit::OK)
}
