//! The MDD-SAT formula F(mu, Delta'): variables for MDD nodes and the clause families
//! over them, built family by family with counts per family.
//!
//! Families (one file each; the same word is the `--stats` key, the DIMACS `c family`
//! line and the heading in docs/encoding.md): `at` (node variables), `endpoints`,
//! `successor`, `one_position`, `vertex_conflict`, `swap_conflict` (standard model),
//! `following` (pebble model), `cost` and `bound` (sum-of-costs algorithms with a
//! cardinality bound). See Surynek, Felner, Stern, Boyarski, IJCAI 2017, section 3.

mod bound;
mod cost;
mod endpoints;
mod following;
mod one_position;
mod shared;
mod successor;
mod swap_conflict;
mod vertex_conflict;

use crate::algorithm::Algorithm;
use crate::amo::Amo;
use crate::cardinality::Cardinality;
use crate::cnf::Cnf;
use crate::distances::Distances;
use crate::graph::{Graph, Vertex};
use crate::instance::Instance;
use crate::mdd::Mdd;
use crate::model::Model;
use shared::Shared;

/// Why a formula is not built.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum EncodeError {
    /// The horizon mu is below some agent's distance: no plan fits.
    #[error("makespan {mu} is below agent {agent}'s distance {distance} (mu0 = {mu0}): no plan fits")]
    HorizonTooShort {
        /// The horizon.
        mu: u32,
        /// The first agent that cannot reach its goal by then.
        agent: usize,
        /// Its shortest path's length.
        distance: u32,
        /// The longest shortest path of all agents.
        mu0: u32,
    },
    /// The horizon mu0 + Delta is above the largest makespan, `u32::MAX`.
    #[error("mu0 + Delta = {mu0} + {delta} is above the largest makespan {}", u32::MAX)]
    HorizonOverflow {
        /// The iteration's Delta.
        delta: u32,
        /// The longest shortest path of all agents.
        mu0: u32,
    },
    /// The formula could have more clauses than the limit ([`clause_estimate`]).
    #[error("the formula for Delta = {delta} would have about {estimate} clauses ({nodes} MDD nodes), above --max-clauses {max}")]
    TooLarge {
        /// The iteration's Delta.
        delta: u32,
        /// The estimated clauses.
        estimate: u64,
        /// The MDD nodes the estimate counts.
        nodes: u64,
        /// The limit.
        max: u64,
    },
}

/// The encoder's result type.
pub type Result<T, E = EncodeError> = std::result::Result<T, E>;

/// Everything that determines the formula besides the instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Params {
    /// Conflict model.
    pub model: Model,
    /// The algorithm whose iteration this is (decides windows and the bound).
    pub algorithm: Algorithm,
    /// Makespan bound mu: the last time step.
    pub mu: u32,
    /// Delta: slack over xi0(a) that cuts each agent's MDD.
    pub delta: u32,
    /// Delta': the bound on the total extra cost, `None` for no cardinality constraint.
    pub delta_prime: Option<u64>,
    /// At-most-one encoding.
    pub amo: Amo,
    /// Whether to write the `one_position` family (redundant: see its module).
    pub one_position: bool,
    /// Cardinality encoding.
    pub cardinality: Cardinality,
}

impl Params {
    /// Returns the parameters of iteration `delta` of `algorithm` (with `eps`: Delta' by
    /// the algorithm) at horizon `mu` (mu0 + Delta when `None`), with the default
    /// encodings: at-most-one by size, no one_position, the sequential counter. Every
    /// front door builds its formula's parameters here; a caller that chooses other
    /// encodings changes them by struct update.
    ///
    /// # Errors
    /// [`EncodeError::HorizonOverflow`] when mu0 + Delta does not fit a `u32`;
    /// [`EncodeError::HorizonTooShort`] for a `mu` below mu0.
    pub fn iteration(
        model: Model,
        algorithm: Algorithm,
        eps: crate::algorithm::Eps,
        dist: &Distances,
        delta: u32,
        mu: Option<u32>,
    ) -> Result<Params> {
        let mu = match mu {
            Some(mu) => mu,
            None => dist
                .mu0()
                .checked_add(delta)
                .ok_or(EncodeError::HorizonOverflow { delta, mu0: dist.mu0() })?,
        };
        if let Some(agent) = (0..dist.agents()).find(|&a| dist.xi0_of(a) > mu) {
            let distance = dist.xi0_of(agent);
            return Err(EncodeError::HorizonTooShort { mu, agent, distance, mu0: dist.mu0() });
        }
        Ok(Params {
            model,
            algorithm,
            mu,
            delta,
            delta_prime: algorithm.delta_prime(delta, dist.xi0(), eps),
            amo: Amo::BySize,
            one_position: false,
            cardinality: Cardinality::Seqcounter,
        })
    }
}

/// A clause family (or the node variables, `At`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Family {
    /// One variable per MDD node: agent a at vertex v at time t.
    At,
    /// Start and goal units.
    Endpoints,
    /// A node implies one of its successors.
    Successor,
    /// At most one position per agent and layer.
    OnePosition,
    /// At most one agent per vertex and time.
    VertexConflict,
    /// No two agents traverse one edge in opposite directions at once.
    SwapConflict,
    /// No agent enters a vertex that was occupied at the previous step.
    Following,
    /// Cost variables: agent off its goal at or after an extra layer.
    Cost,
    /// The cardinality bound over the cost variables.
    Bound,
}

impl Family {
    /// All families in the order they are encoded.
    pub const ALL: [Family; 9] = [
        Family::At,
        Family::Endpoints,
        Family::Successor,
        Family::OnePosition,
        Family::VertexConflict,
        Family::SwapConflict,
        Family::Following,
        Family::Cost,
        Family::Bound,
    ];

    /// Returns the family's one word.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Family::At => "at",
            Family::Endpoints => "endpoints",
            Family::Successor => "successor",
            Family::OnePosition => "one_position",
            Family::VertexConflict => "vertex_conflict",
            Family::SwapConflict => "swap_conflict",
            Family::Following => "following",
            Family::Cost => "cost",
            Family::Bound => "bound",
        }
    }
}

/// Variables and clauses one family added.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FamilyStats {
    /// The family.
    pub family: Family,
    /// First variable it allocated (meaningful when `vars > 0`).
    pub first_var: u32,
    /// Variables it allocated.
    pub vars: u32,
    /// Clauses it added.
    pub clauses: usize,
}

/// The formula of one iteration, with what is needed to read a model back.
#[derive(Debug, Clone)]
pub struct Encoding {
    /// The formula.
    pub cnf: Cnf,
    /// Each agent's MDD.
    pub mdds: Vec<Mdd>,
    /// `first_var[a][t]`: the variable of node 0 of agent a's layer t; node j is `+ j`.
    pub first_var: Vec<Vec<i32>>,
    /// The parameters it was built with.
    pub params: Params,
    /// Whether the cardinality constraint was written (it is dropped when it cannot bind).
    pub bounded: bool,
    /// Cost variables as (agent, time, variable).
    pub cost_vars: Vec<(usize, u32, i32)>,
    /// Per-family counts, in [`Family::ALL`] order, families that add nothing included.
    pub stats: Vec<FamilyStats>,
}

/// Shared view of the MDDs and their variables for the family encoders.
pub(crate) struct Nodes<'a> {
    pub graph: &'a Graph,
    pub mdds: &'a [Mdd],
    pub first_var: &'a [Vec<i32>],
    pub mu: usize,
}

impl Nodes<'_> {
    /// Returns the variable of node `j` of agent `a`'s layer `t`.
    pub fn var(&self, a: usize, t: usize, j: usize) -> i32 {
        self.first_var[a][t] + j as i32
    }

    /// Returns the variable of agent `a` at `v` at `t`, if that node exists.
    pub fn lookup(&self, a: usize, t: usize, v: Vertex) -> Option<i32> {
        self.mdds[a].index(t, v).map(|j| self.var(a, t, j))
    }
}

/// Returns each agent's MDD for `params`.
///
/// # Errors
/// [`EncodeError::HorizonTooShort`] when mu is below some agent's distance.
pub fn build_mdds(instance: &Instance, dist: &Distances, params: &Params) -> Result<Vec<Mdd>> {
    let mut mdds = Vec::with_capacity(instance.agents.len());
    for (a, agent) in instance.agents.iter().enumerate() {
        let window = if params.algorithm.full_windows() {
            params.mu
        } else {
            dist.xi0_of(a).saturating_add(params.delta)
        };
        let mdd = Mdd::build(dist.from_start(a), dist.to_goal(a), agent.goal, window, params.mu);
        if mdd.is_empty() {
            return Err(EncodeError::HorizonTooShort {
                mu: params.mu,
                agent: a,
                distance: dist.xi0_of(a),
                mu0: dist.mu0(),
            });
        }
        mdds.push(mdd);
    }
    settle(instance, params, &mut mdds);
    Ok(mdds)
}

/// Removes from each MDD the nodes no plan within the windows can use because another
/// agent is certainly there: its goal from the end of its window on, and (pebble model)
/// its start at time 1, which it occupied at time 0. Returns the nodes removed. An MDD
/// may become empty: the formula is then unsatisfiable (see `endpoints`).
fn settle(instance: &Instance, params: &Params, mdds: &mut [Mdd]) -> usize {
    let n = instance.graph.num_vertices();
    // Per vertex: the agent whose goal it is and the time it is certainly there from.
    let mut settled: Vec<Option<(usize, u32)>> = vec![None; n];
    let mut left: Vec<Option<usize>> = vec![None; n];
    for (a, (agent, mdd)) in instance.agents.iter().zip(mdds.iter()).enumerate() {
        settled[agent.goal as usize] = Some((a, mdd.window()));
        if params.model == Model::Pebble {
            left[agent.start as usize] = Some(a);
        }
    }
    let mut removed = 0;
    for (b, mdd) in mdds.iter_mut().enumerate() {
        removed += mdd.restrict(&instance.graph, |t, v| {
            let by_goal = settled[v as usize].is_some_and(|(a, from)| a != b && t as u32 >= from);
            let by_start = t == 1 && left[v as usize].is_some_and(|a| a != b);
            by_goal || by_start
        });
    }
    removed
}

/// The default cap on formula size: about 4 GB of memory for clauses and their DIMACS.
pub const DEFAULT_MAX_CLAUSES: u64 = 200_000_000;

/// Returns an estimate of the clauses [`encode_mdds`] writes for `mdds`, from node
/// counts alone (no clause is built): 4 per node (successor, and up to about one each
/// for vertex conflicts, swaps or following, and cost marks; 1.1 to 3.5 were measured
/// on MovingAI instances), 2 more per node with one_position, plus the endpoints and
/// the cardinality encoding's worst case.
#[must_use]
pub fn clause_estimate(mdds: &[Mdd], params: &Params) -> u64 {
    let nodes: u64 = mdds.iter().map(|m| m.num_nodes() as u64).sum();
    estimate(nodes, mdds.len() as u64, params)
}

/// Returns [`clause_estimate`] for `agents` MDDs of `nodes` nodes in all (saturating:
/// an estimate past `u64::MAX` is `u64::MAX`).
fn estimate(nodes: u64, agents: u64, params: &Params) -> u64 {
    let per_node = if params.one_position { 6 } else { 4 };
    let cost_vars = agents.saturating_mul(u64::from(params.delta));
    let card = params.delta_prime.map_or(0, |k| {
        let k = k.min(cost_vars);
        let k1 = k.saturating_add(1);
        (cost_vars.saturating_mul(k).saturating_mul(2).saturating_add(cost_vars))
            .max(agents.saturating_mul(k1).saturating_mul(k1))
    });
    nodes.saturating_mul(per_node).saturating_add(2 * agents).saturating_add(card)
}

/// MDD nodes below which [`check_size_before`] leaves the decision to [`check_size`]
/// (64 MiB of vertex ids: built in well under a second).
const PRE_CHECK_NODES: u64 = 1 << 24;

/// Returns an error when the formula's [`clause_estimate`], counted from the MDDs'
/// sizes before any is built ([`Mdd::count`]), is more than twice `max` and the MDDs
/// would take more than [`PRE_CHECK_NODES`] nodes: a makespan or Delta of billions is
/// refused before its memory is asked for. The count is taken before settling (which
/// removes nodes), so it can only be above the exact estimate; below either threshold
/// the MDDs are built and [`check_size`] decides on the exact numbers.
fn check_size_before(instance: &Instance, dist: &Distances, params: &Params, max: u64) -> Result<()> {
    let mut nodes = 0u64;
    for a in 0..instance.agents.len() {
        let window = if params.algorithm.full_windows() {
            params.mu
        } else {
            dist.xi0_of(a).saturating_add(params.delta)
        };
        let count =
            Mdd::count(dist.from_start(a), dist.to_goal(a), instance.agents[a].goal, window, params.mu);
        nodes = nodes.saturating_add(count.unwrap_or(0));
    }
    let estimate = estimate(nodes, instance.agents.len() as u64, params);
    if nodes > PRE_CHECK_NODES && estimate / 2 > max {
        return Err(EncodeError::TooLarge { delta: params.delta, estimate, nodes, max });
    }
    Ok(())
}

/// Returns an error when [`clause_estimate`] exceeds `max`.
///
/// # Errors
/// [`EncodeError::TooLarge`] with the estimate.
pub fn check_size(mdds: &[Mdd], params: &Params, max: u64) -> Result<()> {
    let estimate = clause_estimate(mdds, params);
    if estimate > max {
        let nodes: u64 = mdds.iter().map(|m| m.num_nodes() as u64).sum();
        return Err(EncodeError::TooLarge { delta: params.delta, estimate, nodes, max });
    }
    Ok(())
}

/// Returns F(mu, Delta') for `instance` under `params`.
///
/// # Guarantees
/// Satisfiable iff a plan exists with makespan <= mu in which every agent stays within
/// its window and (when `delta_prime` is set) the sum of costs is <= xi0 + Delta'.
/// Every variable `1..=cnf.num_vars()` occurs; no clause repeats a variable.
///
/// # Errors
/// As [`build_mdds`].
pub fn encode(instance: &Instance, dist: &Distances, params: &Params) -> Result<Encoding> {
    encode_at_most(instance, dist, params, u64::MAX)
}

/// As [`encode`], but fails before building any clause when the formula could exceed
/// `max_clauses` ([`check_size`]).
///
/// # Errors
/// As [`build_mdds`] and [`check_size`].
pub fn encode_at_most(
    instance: &Instance,
    dist: &Distances,
    params: &Params,
    max_clauses: u64,
) -> Result<Encoding> {
    check_size_before(instance, dist, params, max_clauses)?;
    let mdds = build_mdds(instance, dist, params)?;
    check_size(&mdds, params, max_clauses)?;
    Ok(encode_mdds(instance, dist, params, mdds))
}

/// Returns the formula over given MDDs (see [`encode`]).
#[must_use]
pub fn encode_mdds(instance: &Instance, dist: &Distances, params: &Params, mdds: Vec<Mdd>) -> Encoding {
    let mut cnf = Cnf::new();
    let mut stats = Vec::with_capacity(Family::ALL.len());
    let mut record = |family: Family, cnf: &Cnf, before: (u32, usize)| {
        stats.push(FamilyStats {
            family,
            first_var: before.0 + 1,
            vars: cnf.num_vars() - before.0,
            clauses: cnf.num_clauses() - before.1,
        });
    };
    let mark = |cnf: &Cnf| (cnf.num_vars(), cnf.num_clauses());

    let before = mark(&cnf);
    let first_var: Vec<Vec<i32>> = mdds
        .iter()
        .map(|mdd| (0..mdd.num_layers()).map(|t| cnf.fresh_block(mdd.layer(t).len() as u32)).collect())
        .collect();
    record(Family::At, &cnf, before);

    let nodes = Nodes { graph: &instance.graph, mdds: &mdds, first_var: &first_var, mu: params.mu as usize };
    let before = mark(&cnf);
    endpoints::encode(&nodes, instance, &mut cnf);
    record(Family::Endpoints, &cnf, before);
    let before = mark(&cnf);
    successor::encode(&nodes, &mut cnf);
    record(Family::Successor, &cnf, before);
    let before = mark(&cnf);
    if params.one_position {
        one_position::encode(&nodes, params.amo, &mut cnf);
    }
    record(Family::OnePosition, &cnf, before);
    // Where agents can meet, found once for the three conflict families.
    let shared = Shared::new(&nodes);
    let before = mark(&cnf);
    vertex_conflict::encode(&nodes, &shared, params.amo, &mut cnf);
    record(Family::VertexConflict, &cnf, before);
    let before = mark(&cnf);
    if params.model == Model::Standard {
        swap_conflict::encode(&nodes, &shared, &mut cnf);
    }
    record(Family::SwapConflict, &cnf, before);
    let before = mark(&cnf);
    if params.model == Model::Pebble {
        following::encode(&nodes, &shared, &mut cnf);
    }
    record(Family::Following, &cnf, before);

    // The cost variables exist only to be counted; when the bound cannot bind, neither is written.
    let planned = cost::count(&nodes, dist);
    let bounded = params.delta_prime.is_some_and(|k| k < planned as u64);
    let before = mark(&cnf);
    let cost_vars = if bounded { cost::encode(&nodes, dist, &mut cnf) } else { Vec::new() };
    record(Family::Cost, &cnf, before);
    let before = mark(&cnf);
    if let (true, Some(k)) = (bounded, params.delta_prime) {
        bound::encode(&cost_vars, k, params.cardinality, &mut cnf);
    }
    record(Family::Bound, &cnf, before);

    Encoding { cnf, mdds, first_var, params: *params, bounded, cost_vars, stats }
}

impl Encoding {
    /// Returns the (agent, vertex, time) of an `at` variable, `None` for other variables.
    #[must_use]
    pub fn node_of(&self, var: i32) -> Option<(usize, Vertex, usize)> {
        // Agents' blocks are consecutive (emptied MDDs have none): the last agent whose
        // first variable is <= var.
        let a = self.first_var.iter().rposition(|layers| layers.first().is_some_and(|&f| f <= var))?;
        let layers = &self.first_var[a];
        let t = layers.partition_point(|&f| f <= var).checked_sub(1)?;
        let j = (var - layers[t]) as usize;
        let v = *self.mdds[a].layer(t).get(j)?;
        Some((a, v, t))
    }

    /// Returns a readable name of `var`: `at[a0,(2,1),t3]`, `cost[a1,t4]`, or
    /// `family#k` for the k-th auxiliary variable of a family.
    #[must_use]
    pub fn var_name(&self, instance: &Instance, var: i32) -> String {
        if let Some((a, v, t)) = self.node_of(var) {
            return format!("at[a{a},{},t{t}]", instance.vertex_name(v));
        }
        if let Some(&(a, t, _)) = self.cost_vars.iter().find(|c| c.2 == var) {
            return format!("cost[a{a},t{t}]");
        }
        for s in &self.stats {
            if s.vars > 0 && (s.first_var..s.first_var + s.vars).contains(&(var as u32)) {
                return format!("{}#{}", s.family.name(), var as u32 - s.first_var);
            }
        }
        format!("x{var}")
    }

    /// Returns the counts of `family`.
    #[must_use]
    pub fn family(&self, family: Family) -> FamilyStats {
        self.stats.iter().copied().find(|s| s.family == family).unwrap_or(FamilyStats {
            family,
            first_var: 0,
            vars: 0,
            clauses: 0,
        })
    }
}

/// Returns a table of variables and clauses per family, with a total line.
#[must_use]
pub fn stats_table(enc: &Encoding) -> String {
    let mut out = format!("{:<16} {:>12} {:>12}\n", "family", "vars", "clauses");
    for s in &enc.stats {
        out.push_str(&format!("{:<16} {:>12} {:>12}\n", s.family.name(), s.vars, s.clauses));
    }
    out.push_str(&format!("{:<16} {:>12} {:>12}\n", "total", enc.cnf.num_vars(), enc.cnf.num_clauses()));
    out
}
