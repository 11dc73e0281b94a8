//! Reading plans back out of models: which vertex each agent occupies at each time.
//!
//! A [`VarMap`] says which variable stands for which (agent, vertex, time); it comes
//! from an [`Encoding`] or from a CNF's header comments. [`paths`] follows each agent
//! from its start through true successor nodes, so a model with extra true node
//! variables still yields one path per agent; `mapf-validate` checks the result.

use crate::encode::Encoding;
use crate::graph::{Graph, Vertex};

/// The node variables of a formula: per agent, per layer, the first variable and the
/// layer's vertices (node j is `first + j`).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct VarMap {
    /// `layers[a][t] = (first variable, sorted vertices)`.
    pub layers: Vec<Vec<(i32, Vec<Vertex>)>>,
}

impl VarMap {
    /// Returns the variable map of an encoding.
    #[must_use]
    pub fn of(enc: &Encoding) -> VarMap {
        let layers = enc
            .mdds
            .iter()
            .zip(&enc.first_var)
            .map(|(mdd, firsts)| {
                firsts.iter().enumerate().map(|(t, &f)| (f, mdd.layer(t).to_vec())).collect()
            })
            .collect();
        VarMap { layers }
    }

    /// Returns the highest node variable, 0 if none.
    #[must_use]
    pub fn max_var(&self) -> i32 {
        self.layers
            .iter()
            .flatten()
            .map(|(f, vs)| f.saturating_add((vs.len() as i32).saturating_sub(1)))
            .max()
            .unwrap_or(0)
    }
}

/// Why a model yields no plan.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum DecodeError {
    /// No node of the agent's first layer is true.
    #[error("agent {agent} is nowhere at time 0 in the model")]
    NoStart {
        /// The agent.
        agent: usize,
    },
    /// A layer names a vertex the graph does not have (a header for another graph).
    #[error("agent {agent}'s layer {time} names vertex {vertex}, which the graph does not have")]
    UnknownVertex {
        /// The agent.
        agent: usize,
        /// The layer.
        time: usize,
        /// The vertex.
        vertex: Vertex,
    },
    /// A true node has no true successor.
    #[error("agent {agent} is at vertex {vertex} at time {time} but at no successor at time {next}", next = time + 1)]
    Stuck {
        /// The agent.
        agent: usize,
        /// Its vertex.
        vertex: Vertex,
        /// The time.
        time: usize,
    },
}

/// Returns each agent's path (vertex at t = 0..=arrival, trailing goal waits trimmed)
/// read from `model` (`model[v]` = variable v; missing variables are false).
///
/// # Errors
/// [`DecodeError`] when the model does not give every agent a walk through its MDD
/// (a model that satisfies the formula always does).
pub fn paths(map: &VarMap, graph: &Graph, model: &[bool]) -> Result<Vec<Vec<Vertex>>, DecodeError> {
    let value = |v: i32| model.get(v as usize).copied().unwrap_or(false);
    let n = graph.num_vertices();
    for (agent, layers) in map.layers.iter().enumerate() {
        for (time, (_, vs)) in layers.iter().enumerate() {
            if let Some(&vertex) = vs.iter().find(|&&v| v as usize >= n) {
                return Err(DecodeError::UnknownVertex { agent, time, vertex });
            }
        }
    }
    let mut out = Vec::with_capacity(map.layers.len());
    for (agent, layers) in map.layers.iter().enumerate() {
        let Some((first, vs)) = layers.first() else {
            return Err(DecodeError::NoStart { agent });
        };
        let mut at = (0..vs.len())
            .find(|&j| value(first + j as i32))
            .map(|j| vs[j])
            .ok_or(DecodeError::NoStart { agent })?;
        let mut path = vec![at];
        for (t, (first, vs)) in layers.iter().enumerate().skip(1) {
            let next = vs.iter().enumerate().find(|&(j, &u)| {
                value(first + j as i32) && (u == at || graph.neighbors(at).binary_search(&u).is_ok())
            });
            match next {
                Some((_, &u)) => at = u,
                None => return Err(DecodeError::Stuck { agent, vertex: at, time: t - 1 }),
            }
            path.push(at);
        }
        let goal = *path.last().unwrap_or(&at);
        while path.len() > 1 && path[path.len() - 2] == goal {
            path.pop();
        }
        out.push(path);
    }
    Ok(out)
}
