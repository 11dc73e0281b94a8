//! Step 4 of the validator: what the plan claims (its costs, its lower bound, the
//! guarantee of its algorithm) against what its paths achieve.

use super::Violation;
use crate::plan::{Algorithm, Plan, Status};

/// Checks step 4 of the validator's order ([`super`]).
pub(super) fn check_claims(plan: &Plan) -> Result<(), Violation> {
    let soc = plan.sum_of_costs();
    let makespan = plan.makespan();
    let c = &plan.claims;
    if let Some(claimed) = c.sum_of_costs.filter(|&s| s != soc) {
        return Err(Violation::SumOfCosts { claimed, actual: soc });
    }
    if let Some(claimed) = c.makespan.filter(|&m| m != makespan) {
        return Err(Violation::Makespan { claimed, actual: makespan });
    }
    let Some(lower_bound) = c.lower_bound else { return Ok(()) };
    let (what, cost) = match c.algorithm {
        Some(Algorithm::Makespan) => ("makespan", makespan),
        _ => ("sum of costs", soc),
    };
    if lower_bound > cost {
        return Err(Violation::LowerBound { lower_bound, what, cost });
    }
    // A run stopped at a limit claims only its lower bound.
    if c.status != Status::Solved {
        return Ok(());
    }
    match (c.algorithm, c.eps) {
        (Some(Algorithm::Optimal), _) if soc != lower_bound => {
            Err(Violation::NotOptimal { lower_bound, sum_of_costs: soc })
        }
        (Some(Algorithm::Bounded), Some(eps)) if !eps.allows(soc, lower_bound) => {
            Err(Violation::Bound { eps, lower_bound, max: eps.max_cost(lower_bound), sum_of_costs: soc })
        }
        _ => Ok(()),
    }
}
