//! The incumbent: the best plan any part of a run has found so far and the best lower
//! bound any part has proved, shared by the run's threads (the SAT search on one, the
//! constructive planner and the neighbourhood search on the other), and the rule that
//! says when the pair is good enough to stop.
//!
//! Both numbers only improve: a plan replaces the incumbent only if it is cheaper, a
//! bound only if it is higher (every bound proved at any moment stays a bound). When
//! the rule is met the incumbent says so in [`Incumbent::met`]; a proof raises its
//! [`Cancel`] at once, which ends the SAT search's solver calls, while a factor or a
//! first plan leaves that to the thread that polishes the plan (the SAT search keeps
//! raising the bound meanwhile).

use crate::graph::Vertex;
use crate::solver::Cancel;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Mutex;

/// A complete plan and its costs.
#[derive(Debug, Clone)]
pub struct Best {
    /// Each agent's path, t = 0 ..= its last arrival.
    pub paths: Vec<Vec<Vertex>>,
    /// Its sum of costs.
    pub sum_of_costs: u64,
    /// Its makespan.
    pub makespan: u64,
}

/// When the incumbent and the bound are good enough to end the run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Target {
    /// The incumbent's cost equals the bound: it is proved optimal.
    Proof,
    /// The incumbent costs at most (1 + eps) times the bound, as [`crate::algorithm::Eps::max_cost`] rounds.
    Factor(crate::algorithm::Eps),
    /// Any incumbent will do.
    First,
    /// Never: only the SAT search's own end stops the run.
    Never,
}

/// What the run's threads share.
pub struct Incumbent<'a> {
    /// Whether the objective is the makespan (else the sum of costs).
    makespan: bool,
    target: Target,
    best: Mutex<Option<Best>>,
    /// The incumbent's objective (`u64::MAX`: none yet).
    cost: AtomicU64,
    lower: AtomicU64,
    met: AtomicBool,
    cancel: Cancel,
    /// Told (incumbent's objective, bound) whenever either improves.
    notify: &'a (dyn Fn(Option<u64>, u64) + Sync),
}

impl<'a> Incumbent<'a> {
    /// Returns an empty incumbent with the bound `lower` for the objective (the
    /// makespan if `makespan`, else the sum of costs), which stops at `target` and
    /// tells `notify` of every improvement.
    pub fn new(
        makespan: bool,
        lower: u64,
        target: Target,
        notify: &'a (dyn Fn(Option<u64>, u64) + Sync),
    ) -> Incumbent<'a> {
        Incumbent {
            makespan,
            target,
            best: Mutex::new(None),
            cost: AtomicU64::new(u64::MAX),
            lower: AtomicU64::new(lower),
            met: AtomicBool::new(false),
            cancel: Cancel::default(),
            notify,
        }
    }

    /// Offers a complete, valid plan; returns whether it became the incumbent (it is
    /// cheaper than the one held).
    pub fn offer(&self, paths: &[Vec<Vertex>]) -> bool {
        let (sum_of_costs, makespan) = super::costs(paths);
        let cost = if self.makespan { makespan } else { sum_of_costs };
        {
            let Ok(mut best) = self.best.lock() else { return false };
            if best.as_ref().is_some_and(|b| self.objective(b) <= cost) {
                return false;
            }
            *best = Some(Best { paths: paths.to_vec(), sum_of_costs, makespan });
            self.cost.store(cost, Ordering::SeqCst);
        }
        self.changed();
        true
    }

    /// Raises the proven lower bound to `lower` if that is higher.
    pub fn raise(&self, lower: u64) {
        if self.lower.fetch_max(lower, Ordering::SeqCst) < lower {
            self.changed();
        }
    }

    fn objective(&self, best: &Best) -> u64 {
        if self.makespan {
            best.makespan
        } else {
            best.sum_of_costs
        }
    }

    /// Returns the incumbent's objective, if there is one.
    pub fn cost(&self) -> Option<u64> {
        Some(self.cost.load(Ordering::SeqCst)).filter(|&c| c != u64::MAX)
    }

    /// Returns the proven lower bound.
    pub fn lower(&self) -> u64 {
        self.lower.load(Ordering::SeqCst)
    }

    /// Returns whether the stop rule was met.
    pub fn met(&self) -> bool {
        self.met.load(Ordering::SeqCst)
    }

    /// Returns whether the incumbent is proved optimal (its cost is the bound).
    pub fn proved(&self) -> bool {
        self.cost().is_some_and(|c| c <= self.lower())
    }

    /// Returns whether a plan of objective `cost` would meet the stop rule, with the
    /// bound proved now.
    pub fn meets(&self, cost: u64) -> bool {
        let lower = self.lower();
        match self.target {
            Target::Proof => cost <= lower,
            Target::Factor(eps) => cost <= eps.max_cost(lower),
            Target::First => true,
            Target::Never => false,
        }
    }

    /// Returns whether a met rule waits for the polishing thread to end the run (a
    /// factor or a first plan; see the module docs).
    pub fn polished(&self) -> bool {
        matches!(self.target, Target::Factor(_) | Target::First)
    }

    /// Returns the flag raised when the stop rule is met (the SAT search's calls hold it).
    pub fn cancel(&self) -> Cancel {
        self.cancel.clone()
    }

    /// Returns a copy of the incumbent.
    pub fn best(&self) -> Option<Best> {
        self.best.lock().ok().and_then(|b| b.clone())
    }

    fn changed(&self) {
        let (cost, lower) = (self.cost(), self.lower());
        (self.notify)(cost, lower);
        let met = cost.is_some_and(|c| self.meets(c));
        let first = met && !self.met.swap(true, Ordering::SeqCst);
        let proof = met && cost.is_some_and(|c| c <= lower);
        if proof || (first && !self.polished()) {
            self.cancel.raise();
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn a_plan_meets_the_rule_by_the_bound_proved_now() {
        let quiet = |_: Option<u64>, _: u64| {};
        let eps: crate::algorithm::Eps = "0.1".parse().unwrap();
        let factor = Incumbent::new(false, 100, Target::Factor(eps), &quiet);
        assert!(factor.meets(110) && !factor.meets(111));
        factor.raise(110);
        assert!(factor.meets(121) && !factor.meets(122));
        let proof = Incumbent::new(false, 100, Target::Proof, &quiet);
        assert!(proof.meets(100) && !proof.meets(101));
        assert!(Incumbent::new(false, 0, Target::First, &quiet).meets(u64::MAX));
        assert!(!Incumbent::new(false, 0, Target::Never, &quiet).meets(0));
    }
}
