//! `Instance`: a grid and its agents, from MovingAI files or from Python values.
//!
//! Cells are (row, col) in Python, as numpy indexes them: row = MovingAI's y, col = x,
//! (0, 0) the top-left cell. Grids are lists of MovingAI row strings ('.', 'G', 'S'
//! free, anything else blocked) or 2-D arrays (numpy or nested lists) whose true
//! entries are obstacles, POGEMA's convention.

use crate::{guard, input_err, InputError};
use mapf_sat::graph::{Graph, Shape, Vertex};
use mapf_sat::instance::{movingai, Agent, Origin};
use pyo3::prelude::*;
use pyo3::types::{PyString, PyTuple};
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

/// Largest grid side, as for MovingAI maps.
const MAX_SIDE: usize = 1 << 16;

/// A MAPF instance on a 4-connected grid: obstacles, and each agent's start and goal.
#[pyclass(module = "mapf_sat", name = "Instance", frozen)]
pub struct Instance {
    pub(crate) inner: Arc<mapf_sat::Instance>,
}

#[pymethods]
impl Instance {
    /// grid: a list of str (MovingAI map rows: '.', 'G', 'S' free, anything else
    /// blocked) or a 2-D array of bool (numpy or nested lists), True = obstacle.
    /// starts, goals: sequences of (row, col), one per agent.
    ///
    /// Raises InputError (a ValueError) for a ragged or empty grid, a start or goal
    /// outside the grid or on an obstacle, two agents sharing a start or a goal.
    #[new]
    fn new(
        grid: &Bound<'_, PyAny>,
        starts: &Bound<'_, PyAny>,
        goals: &Bound<'_, PyAny>,
    ) -> PyResult<Instance> {
        guard(|| {
            let (height, width, passable) = grid_cells(grid)?;
            let starts = cells("starts", starts)?;
            let goals = cells("goals", goals)?;
            guard(|| {
                let instance = build(height, width, passable, &starts, &goals)?;
                Ok(Instance { inner: Arc::new(instance) })
            })
        })
    }

    /// Reads a MovingAI .map and the first `agents` rows of a .scen (None: all). With
    /// map=None the map the scen names is looked up beside the scen and in ../maps/.
    ///
    /// Raises OSError (FileNotFoundError, ...) naming an unreadable file, InputError
    /// with `file:line:` for a malformed one.
    #[staticmethod]
    #[pyo3(signature = (map, scen, agents = None))]
    fn from_movingai(
        py: Python<'_>,
        map: Option<PathBuf>,
        scen: PathBuf,
        agents: Option<usize>,
    ) -> PyResult<Instance> {
        guard(|| {
            let loaded =
                py.detach(|| guard(|| movingai::load(map.as_deref(), &scen, agents).map_err(input_err)))?;
            Ok(Instance { inner: Arc::new(loaded) })
        })
    }

    /// Number of agents.
    #[getter]
    fn num_agents(&self) -> usize {
        self.inner.agents.len()
    }

    /// Number of rows.
    #[getter]
    fn height(&self) -> u32 {
        self.size().0
    }

    /// Number of columns.
    #[getter]
    fn width(&self) -> u32 {
        self.size().1
    }

    /// Each agent's start, as (row, col).
    #[getter]
    fn starts(&self) -> Vec<(u32, u32)> {
        self.inner.agents.iter().map(|a| self.cell(a.start)).collect()
    }

    /// Each agent's goal, as (row, col).
    #[getter]
    fn goals(&self) -> Vec<(u32, u32)> {
        self.inner.agents.iter().map(|a| self.cell(a.goal)).collect()
    }

    /// The grid as MovingAI rows: '.' free, '@' obstacle.
    #[getter]
    fn grid(&self) -> Vec<String> {
        let (height, width) = self.size();
        let passable = match self.inner.graph.shape() {
            Shape::Grid { passable, .. } => passable.as_slice(),
            Shape::Explicit { .. } => &[],
        };
        (0..height as usize)
            .map(|r| {
                (0..width as usize)
                    .map(|c| if passable.get(r * width as usize + c) == Some(&true) { '.' } else { '@' })
                    .collect()
            })
            .collect()
    }

    fn __repr__(&self) -> String {
        let (height, width) = self.size();
        format!("Instance(height={height}, width={width}, num_agents={})", self.num_agents())
    }
}

impl Instance {
    /// Returns (height, width).
    fn size(&self) -> (u32, u32) {
        match self.inner.graph.shape() {
            Shape::Grid { width, height, .. } => (*height, *width),
            Shape::Explicit { .. } => (0, 0),
        }
    }

    /// Returns a vertex's (row, col).
    pub(crate) fn cell(&self, v: Vertex) -> (u32, u32) {
        self.inner.graph.cell(v).map_or((0, 0), |(x, y)| (y, x))
    }
}

/// Returns a grid's height, width and row-major passability. Sizes are checked before
/// cells are read, and a numpy array is read from its buffer (one byte a cell), not as
/// Python objects.
fn grid_cells(grid: &Bound<'_, PyAny>) -> PyResult<(usize, usize, Vec<bool>)> {
    if grid.is_instance_of::<PyString>() {
        return Err(InputError::new_err("grid: expected a list of row strings or a 2-D array, found a str"));
    }
    if grid.hasattr("ndim")? && grid.hasattr("shape")? && grid.hasattr("astype")? {
        return array_cells(grid);
    }
    let mut passable = Vec::new();
    let mut width = None;
    let mut height = 0;
    let iter = grid
        .try_iter()
        .map_err(|_| InputError::new_err("grid: expected a list of row strings or a 2-D array"))?;
    for (r, row) in iter.enumerate() {
        let row = row?;
        if r >= MAX_SIDE {
            return Err(InputError::new_err(format!(
                "grid has more than {MAX_SIDE} rows: at most {MAX_SIDE} per side"
            )));
        }
        let found = match row.downcast::<PyString>() {
            Ok(s) => {
                let text = s.to_cow()?;
                side(r, text.chars().count())?;
                passable.extend(text.chars().map(|ch| matches!(ch, '.' | 'G' | 'S')));
                text.chars().count()
            }
            Err(_) => {
                let items = row.try_iter().map_err(|_| {
                    InputError::new_err(format!("grid row {r}: expected a str or a sequence of bools"))
                })?;
                if let Ok(n) = row.len() {
                    side(r, n)?;
                }
                let before = passable.len();
                for (c, item) in items.enumerate() {
                    side(r, c + 1)?;
                    passable.push(!obstacle(&item?).ok_or_else(|| {
                        InputError::new_err(format!(
                            "grid[{r}][{c}]: expected a bool (True = obstacle) or a number"
                        ))
                    })?);
                }
                passable.len() - before
            }
        };
        match width {
            None if found == 0 => return Err(InputError::new_err("grid row 0 is empty")),
            None => width = Some(found),
            Some(w) if w != found => {
                return Err(InputError::new_err(format!("grid row {r} has {found} cells, but row 0 has {w}")))
            }
            Some(_) => {}
        }
        height += 1;
    }
    let Some(width) = width else { return Err(InputError::new_err("grid has no rows")) };
    Ok((height, width, passable))
}

/// Refuses a row of more than [`MAX_SIDE`] cells before it is read on.
fn side(row: usize, cells: usize) -> PyResult<()> {
    if cells > MAX_SIDE {
        return Err(InputError::new_err(format!(
            "grid row {row} has more than {MAX_SIDE} cells: at most {MAX_SIDE} per side"
        )));
    }
    Ok(())
}

/// Returns a 2-D array's height, width and passability, checking its shape first and
/// reading its cells as bytes (`astype(bool).tobytes()`, row-major).
fn array_cells(grid: &Bound<'_, PyAny>) -> PyResult<(usize, usize, Vec<bool>)> {
    let ndim: usize = grid.getattr("ndim")?.extract()?;
    if ndim != 2 {
        return Err(InputError::new_err(format!("grid: expected a 2-D array, found {ndim} dimensions")));
    }
    let (height, width): (usize, usize) = grid.getattr("shape")?.extract()?;
    if height == 0 {
        return Err(InputError::new_err("grid has no rows"));
    }
    if width == 0 {
        return Err(InputError::new_err("grid row 0 is empty"));
    }
    if width > MAX_SIDE || height > MAX_SIDE {
        return Err(InputError::new_err(format!(
            "grid of {height}x{width} cells: at most {MAX_SIDE} per side"
        )));
    }
    let cells = grid
        .call_method1("astype", ("bool",))
        .and_then(|b| b.call_method1("tobytes", ("C",)))
        .map_err(|e| InputError::new_err(format!("grid: expected an array of bools or numbers ({e})")))?;
    let bytes = cells
        .downcast::<pyo3::types::PyBytes>()
        .map_err(|_| InputError::new_err("grid: tobytes() gave no bytes"))?
        .as_bytes();
    if bytes.len() != height * width {
        return Err(InputError::new_err(format!(
            "grid: {} cells read, expected {height}x{width}",
            bytes.len()
        )));
    }
    Ok((height, width, bytes.iter().map(|&b| b == 0).collect()))
}

/// Returns whether a grid entry is an obstacle: a bool, or a number other than 0.
fn obstacle(item: &Bound<'_, PyAny>) -> Option<bool> {
    if let Ok(b) = item.extract::<bool>() {
        return Some(b);
    }
    if let Ok(i) = item.extract::<i64>() {
        return Some(i != 0);
    }
    item.extract::<f64>().ok().map(|f| f != 0.0)
}

/// Returns a sequence of (row, col) pairs; `what` names it in errors.
pub(crate) fn cells(what: &str, seq: &Bound<'_, PyAny>) -> PyResult<Vec<(i64, i64)>> {
    let seq = tolist(seq)?;
    let iter = seq
        .try_iter()
        .map_err(|_| InputError::new_err(format!("{what}: expected a sequence of (row, col) pairs")))?;
    iter.enumerate().map(|(i, item)| pair(&format!("{what}[{i}]"), &item?)).collect()
}

/// Returns one (row, col) pair.
pub(crate) fn pair(what: &str, item: &Bound<'_, PyAny>) -> PyResult<(i64, i64)> {
    let item = tolist(item)?;
    let bad = || InputError::new_err(format!("{what}: expected a (row, col) pair of ints"));
    if item.is_instance_of::<PyString>() {
        return Err(bad());
    }
    let values: Vec<i64> = match item.downcast::<PyTuple>() {
        Ok(t) => t.iter().map(|v| v.extract::<i64>()).collect::<PyResult<_>>().map_err(|_| bad())?,
        Err(_) => item
            .try_iter()
            .map_err(|_| bad())?
            .map(|v| v.and_then(|v| v.extract::<i64>()))
            .collect::<PyResult<_>>()
            .map_err(|_| bad())?,
    };
    match values[..] {
        [row, col] => Ok((row, col)),
        _ => Err(bad()),
    }
}

/// Returns `obj.tolist()` for numpy arrays, `obj` for everything else.
fn tolist<'py>(obj: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    if obj.hasattr("ndim")? && obj.hasattr("tolist")? {
        obj.call_method0("tolist")
    } else {
        Ok(obj.clone())
    }
}

/// Returns the instance of a grid and its agents' cells.
fn build(
    height: usize,
    width: usize,
    passable: Vec<bool>,
    starts: &[(i64, i64)],
    goals: &[(i64, i64)],
) -> PyResult<mapf_sat::Instance> {
    if starts.len() != goals.len() {
        return Err(InputError::new_err(format!("{} starts but {} goals", starts.len(), goals.len())));
    }
    if starts.is_empty() {
        return Err(InputError::new_err("no agents: starts and goals are empty"));
    }
    // Both sides are at most 2^16 (checked by grid_cells).
    let graph = Graph::grid(width as u32, height as u32, passable);
    let vertex = |what: &str, i: usize, (row, col): (i64, i64)| -> PyResult<Vertex> {
        let at = format!("{what}[{i}] = ({row}, {col})");
        if row < 0 || col < 0 || row as usize >= height || col as usize >= width {
            return Err(InputError::new_err(format!(
                "{at} is outside the grid of {height} rows and {width} columns"
            )));
        }
        graph
            .vertex_at(col as u32, row as u32)
            .ok_or_else(|| InputError::new_err(format!("{at} is an obstacle")))
    };
    let mut agents = Vec::with_capacity(starts.len());
    let mut seen: [HashMap<Vertex, usize>; 2] = [HashMap::new(), HashMap::new()];
    for (i, (&s, &g)) in starts.iter().zip(goals).enumerate() {
        let agent = Agent { start: vertex("starts", i, s)?, goal: vertex("goals", i, g)? };
        for (k, (what, v, cell)) in
            [("starts", agent.start, s), ("goals", agent.goal, g)].into_iter().enumerate()
        {
            if let Some(first) = seen[k].insert(v, i) {
                return Err(InputError::new_err(format!(
                    "{what}[{i}] = ({}, {}) is also {what}[{first}]",
                    cell.0, cell.1
                )));
            }
        }
        agents.push(agent);
    }
    Ok(mapf_sat::Instance { graph, agents, origin: Origin::Memory })
}
