//! `validate` (the library's independent validator on (row, col) paths) and `encode`
//! (the DIMACS formula of one Delta, as `mapf-encode` writes it).

use crate::instance::{pair, Instance};
use crate::{choice, guard, InputError, ToPyErr};
use mapf_sat::algorithm::Algorithm;
use mapf_sat::distances::Distances;
use mapf_sat::encode::{self as encoder, Params};
use mapf_sat::graph::Shape;
use mapf_sat::plan::file::{OffGraph, OffGraphWhy, PlanFile};
use mapf_sat::plan::Plan;
use mapf_sat::{header, validate as validator};
use pyo3::prelude::*;

/// The validator's verdict on a plan.
#[pyclass(module = "mapf_sat", name = "Validation", frozen)]
pub struct Validation {
    /// Whether the plan is valid.
    #[pyo3(get)]
    valid: bool,
    /// The plan's sum of costs (None when invalid).
    #[pyo3(get)]
    sum_of_costs: Option<u64>,
    /// The plan's makespan (None when invalid).
    #[pyo3(get)]
    makespan: Option<u64>,
    /// The first violation in time order (None when valid); it names cells as
    /// MovingAI's (x,y), that is (col,row).
    #[pyo3(get)]
    error: Option<String>,
}

#[pymethods]
impl Validation {
    fn __bool__(&self) -> bool {
        self.valid
    }

    fn __repr__(&self) -> String {
        match &self.error {
            None => format!(
                "Validation(valid=True, sum_of_costs={}, makespan={})",
                self.sum_of_costs.unwrap_or(0),
                self.makespan.unwrap_or(0)
            ),
            Some(e) => format!("Validation(valid=False, error={e:?})"),
        }
    }
}

/// Checks a plan with the library's validator, which shares no code with the encoder.
/// paths: one sequence of (row, col) per agent, t = 0 to its arrival (waits at the goal
/// afterwards may be given; a Result is accepted too). Returns a Validation: valid,
/// sum_of_costs, makespan, error (the first violation in time order). Raises
/// InputError when paths are not sequences of (row, col) pairs.
#[pyfunction]
#[pyo3(signature = (instance, paths, model = "standard"))]
pub fn validate(
    py: Python<'_>,
    instance: &Instance,
    paths: &Bound<'_, PyAny>,
    model: &str,
) -> PyResult<Validation> {
    guard(|| {
        let model = choice::<mapf_sat::Model>("model", model)?;
        let paths = if paths.hasattr("paths")? && paths.hasattr("status")? {
            paths.getattr("paths")?
        } else {
            paths.clone()
        };
        let mut cells = Vec::new();
        let iter = paths
            .try_iter()
            .map_err(|_| InputError::new_err("paths: expected one sequence of (row, col) per agent"))?;
        for (a, path) in iter.enumerate() {
            let path = path?;
            let steps = path.try_iter().map_err(|_| {
                InputError::new_err(format!("paths[{a}]: expected a sequence of (row, col) pairs"))
            })?;
            cells.push(
                steps
                    .enumerate()
                    .map(|(t, c)| pair(&format!("paths[{a}][{t}]"), &c?))
                    .collect::<PyResult<Vec<_>>>()?,
            );
        }
        let inner = &instance.inner;
        py.detach(|| {
            guard(|| {
                let file = plan_file(inner, &cells);
                Ok(match validator::check_file(inner, &file, model) {
                    Ok(r) => Validation {
                        valid: true,
                        sum_of_costs: Some(r.sum_of_costs),
                        makespan: Some(r.makespan),
                        error: None,
                    },
                    Err(v) => Validation {
                        valid: false,
                        sum_of_costs: None,
                        makespan: None,
                        error: Some(v.to_string()),
                    },
                })
            })
        })
    })
}

/// Returns the plan of (row, col) paths, cut before its first cell that is not a vertex
/// (the earliest, then the lowest agent), as the plan readers do.
fn plan_file(instance: &mapf_sat::Instance, cells: &[Vec<(i64, i64)>]) -> PlanFile {
    let (width, height) = match instance.graph.shape() {
        Shape::Grid { width, height, .. } => (*width, *height),
        Shape::Explicit { .. } => (0, 0),
    };
    let mut off: Option<OffGraph> = None;
    let mut paths = Vec::with_capacity(cells.len());
    for (agent, path) in cells.iter().enumerate() {
        let mut vertices = Vec::with_capacity(path.len());
        for (time, &(row, col)) in path.iter().enumerate() {
            let inside = (0..i64::from(height)).contains(&row) && (0..i64::from(width)).contains(&col);
            let vertex = if inside { instance.graph.vertex_at(col as u32, row as u32) } else { None };
            match vertex {
                Some(v) => vertices.push(v),
                None => {
                    if off.as_ref().map_or(true, |o| time < o.time) {
                        let why = if inside {
                            OffGraphWhy::Blocked
                        } else {
                            OffGraphWhy::Outside { width, height }
                        };
                        off = Some(OffGraph { agent, time, place: format!("({col},{row})"), why });
                    }
                    break;
                }
            }
        }
        paths.push(vertices);
    }
    if let Some(o) = &off {
        for p in &mut paths {
            p.truncate(o.time);
        }
    }
    PlanFile { plan: Plan::new(paths), off_graph: off, line: None }
}

/// Returns the MDD-SAT formula F(mu0 + delta, Delta') as DIMACS text, with the header
/// comments mapf-encode writes (the variable map mapf-decode reads back). Raises
/// ValueError for unknown keyword values or an instance with no plan (an unreachable
/// goal), RuntimeError for a formula above the size limit.
#[pyfunction]
#[pyo3(signature = (instance, delta = 0, algorithm = "optimal", eps = None, model = "standard"))]
pub fn encode(
    py: Python<'_>,
    instance: &Instance,
    delta: u32,
    algorithm: &str,
    eps: Option<f64>,
    model: &str,
) -> PyResult<String> {
    guard(|| {
        let algorithm = choice::<Algorithm>("algorithm", algorithm)?;
        let eps_value = crate::solve::eps_of(algorithm, eps)?;
        let model_value = choice::<mapf_sat::Model>("model", model)?;
        let mut argv = vec![
            "mapf_sat.encode".to_owned(),
            format!("delta={delta}"),
            format!("algorithm={}", algorithm.name()),
        ];
        if algorithm == Algorithm::Bounded {
            argv.push(format!("eps={eps_value}"));
        }
        argv.push(format!("model={}", model_value.name()));
        let inner = &instance.inner;
        py.detach(|| {
            guard(|| {
                let dist = Distances::new(inner).map_err(ToPyErr::to_py)?;
                let params = Params::iteration(model_value, algorithm, eps_value, &dist, delta, None)
                    .map_err(|_| pyo3::exceptions::PyValueError::new_err("delta too large"))?;
                let enc = encoder::encode_at_most(inner, &dist, &params, encoder::DEFAULT_MAX_CLAUSES)
                    .map_err(ToPyErr::to_py)?;
                let comments = header::comments("mapf_sat.encode", &argv, inner, &dist, &enc);
                let mut out = Vec::new();
                enc.cnf.write_dimacs(&comments, &mut out).map_err(|e| crate::os_err("<dimacs>", &e))?;
                String::from_utf8(out).map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))
            })
        })
    })
}
