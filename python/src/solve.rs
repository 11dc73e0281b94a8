//! `solve` and its `Result`: the library's search on a worker thread, with the GIL
//! released and the calling thread watching for Ctrl-C.
//!
//! Python's own SIGINT handler keeps the signal: the calling thread wakes every
//! [`POLL`], runs `Python::check_signals` (Python's handler, `KeyboardInterrupt` by
//! default), and when that raises, raises this solve's own stop flag
//! ([`mapf_sat::interrupt::Interrupt`]), which its search, its embedded solver and its
//! solver processes poll; it waits for the worker to unwind and returns the exception.
//! Only that solve stops: a solve on another thread goes on. Process signal dispositions
//! are never changed.

use crate::instance::Instance;
use crate::{choice, guard, panic_err, ToPyErr};
use mapf_sat::algorithm::{Algorithm, Eps};
use mapf_sat::plan::{self, OutputFormat, Plan};
use mapf_sat::search::{self, Config, Error, Guarantee, Outcome, Partial, Spelling, Techniques};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::PathBuf;
use std::sync::mpsc;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// How often the calling thread looks at Python's signals while a solve runs.
const POLL: Duration = Duration::from_millis(50);

/// The worker's stack: the main thread's usual 8 MiB and then some (only touched pages cost).
const STACK: usize = 64 << 20;

/// The outcome of `solve`: a plan and what was proved about it.
#[pyclass(module = "mapf_sat", name = "Result", frozen)]
pub struct SolveResult {
    /// "solved", "limit" or "unsolvable".
    #[pyo3(get)]
    status: &'static str,
    /// Each agent's cells as (row, col), t = 0 up to its arrival.
    #[pyo3(get)]
    paths: Vec<Vec<(u32, u32)>>,
    /// Sum of costs of the paths (None without a plan).
    #[pyo3(get)]
    sum_of_costs: Option<u64>,
    /// Makespan of the paths (None without a plan).
    #[pyo3(get)]
    makespan: Option<u64>,
    /// Proven lower bound on the optimum (sum of costs; makespan for "makespan").
    #[pyo3(get)]
    lower_bound: Option<u64>,
    /// Why a "limit" or "unsolvable" result ended, None for "solved".
    #[pyo3(get)]
    reason: Option<String>,
    /// The algorithm that ran.
    #[pyo3(get)]
    algorithm: &'static str,
    stats: serde_json::Value,
    plan: Option<Plan>,
    instance: Arc<mapf_sat::Instance>,
}

#[pymethods]
impl SolveResult {
    /// Counts and timings: seconds, iterations (one dict per formula solved), solver,
    /// and for solved results xi0, mu0, guarantee; the default engine's counts as engine.
    #[getter]
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.stats)
    }

    /// Returns the plan as mapf-sat JSON, the same as `mapf-drive -o`.
    fn to_json(&self) -> PyResult<String> {
        self.text(OutputFormat::Json)
    }

    /// Writes the plan file: "json" (mapf-sat's), "tracker"
    /// (MAPF Tracker CSV; needs a scen named <map>-<even|random>-<N>.scen), "lacam" or
    /// "eecbs". The file is replaced only once it is complete.
    #[pyo3(signature = (path, format = "json"))]
    fn write(&self, py: Python<'_>, path: PathBuf, format: &str) -> PyResult<()> {
        let format = choice::<OutputFormat>("format", format)?;
        let text = self.text(format)?;
        py.detach(|| {
            guard(|| {
                mapf_sat::output::write_output(Some(&path), |out| out.write_all(text.as_bytes()))
                    .map_err(ToPyErr::to_py)
            })
        })
    }

    fn __repr__(&self) -> String {
        let num = |v: Option<u64>| v.map_or("None".to_owned(), |v| v.to_string());
        format!(
            "Result(status={:?}, sum_of_costs={}, makespan={}, lower_bound={})",
            self.status,
            num(self.sum_of_costs),
            num(self.makespan),
            num(self.lower_bound)
        )
    }
}

impl SolveResult {
    /// Returns the plan file in `format`.
    fn text(&self, format: OutputFormat) -> PyResult<String> {
        let plan = self.plan.as_ref().ok_or_else(|| {
            PyValueError::new_err(format!(
                "an {} result has no plan file: {}",
                self.status,
                self.reason.as_deref().unwrap_or("")
            ))
        })?;
        guard(|| plan::write(plan, &self.instance, format).map_err(ToPyErr::to_py))
    }
}

/// What the worker thread hands back.
struct Searched {
    result: search::Result<Outcome>,
    solver: String,
    seconds: f64,
}

/// Runs the MDD-SAT search and returns a Result. algorithm: "optimal" (sum of costs
/// optimal), "bounded" (within (1 + eps) of the optimum; eps defaults to 0.01),
/// "unbounded" (valid, with a proven lower bound) or "makespan" (makespan optimal).
/// timeout: seconds for the whole search (None: no limit); at the limit the result has
/// status "limit", the proven lower bound and the best plan found, if any. solver: None
/// for the embedded solver, a preset ("kissat", "cadical", ...) or a command line
/// ({} stands for the formula file). model: "standard" or "pebble". anytime: keep
/// improving the plan until the timeout or a proven optimum (mapf-drive --anytime).
/// planner: False runs the SAT search alone, the same answer every run
/// (mapf-drive --no-planner). seed: the planner's random choices (mapf-drive --seed).
///
/// The GIL is released while the search runs; Ctrl-C stops it within a second and
/// raises KeyboardInterrupt. Raises ValueError for unknown keyword values, SolverError
/// when the solver fails.
#[pyfunction]
#[pyo3(signature = (instance, algorithm = "optimal", eps = None, timeout = None, solver = None, model = "standard", *, max_delta = None, anytime = false, planner = true, seed = 0))]
#[allow(clippy::too_many_arguments)]
pub fn solve(
    py: Python<'_>,
    instance: &Instance,
    algorithm: &str,
    eps: Option<f64>,
    timeout: Option<f64>,
    solver: Option<String>,
    model: &str,
    max_delta: Option<u32>,
    anytime: bool,
    planner: bool,
    seed: u64,
) -> PyResult<SolveResult> {
    guard(|| {
        if anytime && !planner {
            return Err(PyValueError::new_err("anytime=True needs the planner (planner=True)"));
        }
        let algorithm = choice::<Algorithm>("algorithm", algorithm)?;
        let eps = eps_of(algorithm, eps)?;
        let model = choice::<mapf_sat::Model>("model", model)?;
        let timeout = match timeout {
            None => None,
            // At least a nanosecond, the clock's step: a smaller one would read as none.
            Some(t) if (1e-9..=search::MAX_SECONDS).contains(&t) => Some(Duration::from_secs_f64(t)),
            Some(t) => {
                return Err(PyValueError::new_err(format!(
                    "timeout={t:e}: expected a number of seconds from 1e-9 to {:e} (31 years), or None",
                    search::MAX_SECONDS
                )))
            }
        };
        let spec = solver.unwrap_or_else(|| mapf_sat::solver::DEFAULT_SPEC.to_owned());
        let config = Config {
            algorithm,
            eps,
            model,
            techniques: Techniques { planner, ..Techniques::default() },
            solver: spec.clone(),
            timeout,
            max_delta,
            command: vec!["mapf_sat.solve".to_owned()],
            anytime,
            seed,
            spelling: Spelling::Keywords,
            ..Config::default()
        };
        let inner = Arc::clone(&instance.inner);
        let interrupt = config.interrupt.clone();
        let request = config.clone();
        let (done, finished) = mpsc::channel();
        let worker = std::thread::Builder::new()
            .name("mapf_sat.solve".into())
            .stack_size(STACK)
            .spawn(move || {
                let searched = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    let started = Instant::now();
                    let mut solver = match mapf_sat::from_spec(&spec) {
                        Ok(s) => s,
                        Err(e) => return Searched { result: Err(e.into()), solver: spec, seconds: 0.0 },
                    };
                    let result = search::run(&inner, &request, solver.as_mut(), |_| {});
                    Searched { result, solver: solver.name(), seconds: started.elapsed().as_secs_f64() }
                }));
                let _ = done.send(());
                searched
            })
            .map_err(PyErr::from)?;
        let mut interrupted = None;
        let mut finished = finished;
        loop {
            // The receiver is not Sync: it goes into the GIL-free closure and comes back.
            let (answer, receiver) = py.detach(move || (finished.recv_timeout(POLL), finished));
            finished = receiver;
            match answer {
                Err(mpsc::RecvTimeoutError::Timeout) => {}
                Ok(()) | Err(mpsc::RecvTimeoutError::Disconnected) => break,
            }
            if interrupted.is_none() {
                if let Err(e) = py.check_signals() {
                    interrupt.raise(libc::SIGINT);
                    interrupted = Some(e);
                }
            }
        }
        let joined = py.detach(|| worker.join());
        if let Some(e) = interrupted {
            return Err(e);
        }
        let searched = match joined {
            Ok(Ok(searched)) => searched,
            Ok(Err(payload)) | Err(payload) => return Err(panic_err(payload.as_ref())),
        };
        guard(|| result(instance, &config, searched))
    })
}

/// Returns the eps of `algorithm`: the given one (or 0.01) for bounded, none otherwise.
pub(crate) fn eps_of(algorithm: Algorithm, eps: Option<f64>) -> PyResult<Eps> {
    let eps = match eps {
        Some(_) if algorithm != Algorithm::Bounded => {
            return Err(PyValueError::new_err(format!(
                "eps applies to algorithm=\"bounded\", not {:?}",
                algorithm.name()
            )))
        }
        Some(x) => Some(Eps::from_f64(x).ok_or_else(|| {
            // Debug keeps 1e300 short where Display would write every digit.
            let why = match format!("{x:?}").parse::<Eps>() {
                Err(mapf_sat::algorithm::ParseEpsError::TooLarge(_)) => {
                    format!("at most {}", u64::MAX)
                }
                _ => "a non-negative number".to_owned(),
            };
            PyValueError::new_err(format!("eps={x:?}: expected {why}"))
        })?),
        None => None,
    };
    // An eps only with bounded, as checked above: the choice cannot fail.
    Ok(mapf_sat::algorithm::choose(Some(algorithm), eps, false).map_or(Eps::ZERO, |(_, eps)| eps))
}

/// Returns the Python result of a finished search.
fn result(instance: &Instance, config: &Config, s: Searched) -> PyResult<SolveResult> {
    let mut stats = serde_json::json!({ "seconds": s.seconds, "solver": s.solver });
    let base = SolveResult {
        status: "solved",
        paths: Vec::new(),
        sum_of_costs: None,
        makespan: None,
        lower_bound: None,
        reason: None,
        algorithm: config.algorithm.name(),
        stats: serde_json::Value::Null,
        plan: None,
        instance: Arc::clone(&instance.inner),
    };
    let (mut res, iterations, engine) = match s.result {
        Ok(o) => {
            stats["xi0"] = o.xi0.into();
            stats["mu0"] = o.mu0.into();
            stats["guarantee"] = guarantee(o.guarantee).into();
            let res = SolveResult {
                paths: cells(instance, &o.paths),
                sum_of_costs: Some(o.sum_of_costs),
                makespan: Some(o.makespan),
                lower_bound: Some(o.lower_bound),
                plan: Some(o.plan(config, &s.solver)),
                ..base
            };
            (res, o.iterations, o.engine)
        }
        Err(Error::Stopped(partial)) => {
            let plan = partial.plan(config, &s.solver);
            let Partial { reason, lower_bound, best, iterations, engine, .. } = *partial;
            let (paths, soc, makespan) = match best {
                Some((paths, soc, makespan)) => (paths, Some(soc), Some(makespan)),
                None => (Vec::new(), None, None),
            };
            let res = SolveResult {
                status: "limit",
                paths: cells(instance, &paths),
                sum_of_costs: soc,
                makespan,
                lower_bound: Some(lower_bound),
                reason: Some(reason),
                plan: Some(plan),
                ..base
            };
            (res, iterations, engine)
        }
        Err(Error::Limit(reason)) => {
            (SolveResult { status: "limit", reason: Some(reason), ..base }, Vec::new(), None)
        }
        Err(Error::Unsolvable(reason)) => {
            (SolveResult { status: "unsolvable", reason: Some(reason), ..base }, Vec::new(), None)
        }
        Err(e) => return Err(e.to_py()),
    };
    stats["iterations"] = serde_json::to_value(&iterations).unwrap_or_default();
    stats["engine"] = match engine {
        Some(e) => serde_json::json!({
            "groups": e.groups, "largest": e.largest, "merges": e.merges, "replans": e.replans,
            "replanned": e.replanned, "pairs": e.pairs, "calls": e.calls,
        }),
        None => serde_json::Value::Null,
    };
    if let Some(reason) = &res.reason {
        stats["reason"] = reason.clone().into();
    }
    res.stats = stats;
    Ok(res)
}

/// Returns the guarantee's words for `stats`.
fn guarantee(g: Guarantee) -> String {
    match g {
        Guarantee::Optimal => "sum of costs optimal".to_owned(),
        Guarantee::Factor(eps) => format!("sum of costs <= {} * optimum", 1.0 + eps.to_f64()),
        Guarantee::AtMost(bound) => format!("sum of costs <= {bound}"),
        Guarantee::MakespanOptimal => "makespan optimal".to_owned(),
        Guarantee::Valid => "valid".to_owned(),
    }
}

/// Returns vertex paths as (row, col) paths.
fn cells(instance: &Instance, paths: &[Vec<u32>]) -> Vec<Vec<(u32, u32)>> {
    paths.iter().map(|p| p.iter().map(|&v| instance.cell(v)).collect()).collect()
}

/// Returns a JSON value as Python objects (dict, list, int, float, str, bool, None).
pub(crate) fn json_to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value;
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Value::Number(n) => match (n.as_u64(), n.as_i64(), n.as_f64()) {
            (Some(u), _, _) => u.into_pyobject(py)?.into_any(),
            (None, Some(i), _) => i.into_pyobject(py)?.into_any(),
            (_, _, f) => f.unwrap_or(f64::NAN).into_pyobject(py)?.into_any(),
        },
        Value::String(s) => s.into_pyobject(py)?.into_any(),
        Value::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(json_to_py(py, item)?)?;
            }
            list.into_any()
        }
        Value::Object(map) => {
            let dict = PyDict::new(py);
            for (k, item) in map {
                dict.set_item(k, json_to_py(py, item)?)?;
            }
            dict.into_any()
        }
    })
}
