//! The four algorithms of the MDD-SAT family and the bounds each puts on an iteration.
//!
//! Iteration Delta (= 0, 1, 2, ...) solves F(mu0 + Delta, Delta'):
//! - optimal (MDD-SAT): Delta' = Delta; the first SAT is sum-of-costs optimal.
//! - bounded (eMDD-SAT): Delta' = Delta + floor(eps * (xi0 + Delta)); cost <= (1+eps) * optimum.
//! - unbounded (uMDD-SAT): no cardinality constraint, windows still xi0(a) + Delta.
//! - makespan: every window is the whole horizon mu, no cardinality; makespan-optimal.

use std::fmt;
use std::str::FromStr;

/// Which member of the MDD-SAT family an iteration belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, clap::ValueEnum)]
pub enum Algorithm {
    /// MDD-SAT: sum-of-costs optimal.
    #[default]
    Optimal,
    /// eMDD-SAT: within a factor (1 + eps) of the optimal sum of costs.
    Bounded,
    /// uMDD-SAT: no cost bound, MDDs still cut with Delta.
    Unbounded,
    /// Makespan-optimal: full-horizon MDDs, no cost bound.
    Makespan,
}

impl Algorithm {
    /// Returns the name used on the command line and in files.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::Optimal => "optimal",
            Algorithm::Bounded => "bounded",
            Algorithm::Unbounded => "unbounded",
            Algorithm::Makespan => "makespan",
        }
    }

    /// Parses a name written by [`Algorithm::name`].
    #[must_use]
    pub fn from_name(name: &str) -> Option<Algorithm> {
        [Algorithm::Optimal, Algorithm::Bounded, Algorithm::Unbounded, Algorithm::Makespan]
            .into_iter()
            .find(|a| a.name() == name)
    }

    /// Returns the cost bound Delta' of iteration `delta`, `None` when the algorithm has
    /// no cardinality constraint. `xi0` is the sum of the agents' distances.
    #[must_use]
    pub fn delta_prime(self, delta: u32, xi0: u64, eps: Eps) -> Option<u64> {
        match self {
            Algorithm::Optimal => Some(u64::from(delta)),
            Algorithm::Bounded => Some(u64::from(delta) + eps.floor_times(xi0 + u64::from(delta))),
            Algorithm::Unbounded | Algorithm::Makespan => None,
        }
    }

    /// Returns whether agents' windows span the whole horizon (makespan) rather than
    /// xi0(a) + Delta.
    #[must_use]
    pub fn full_windows(self) -> bool {
        self == Algorithm::Makespan
    }
}

/// A suboptimality factor eps >= 0, kept as an exact decimal fraction so that
/// floor(eps * n) has no rounding error (0.29 * 100 is 29, not 28.999...).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Eps {
    num: u64,
    den: u64,
}

impl Eps {
    /// eps = 0.
    pub const ZERO: Eps = Eps { num: 0, den: 1 };

    /// Returns floor(eps * n).
    #[must_use]
    pub fn floor_times(self, n: u64) -> u64 {
        ((u128::from(self.num) * u128::from(n)) / u128::from(self.den)) as u64
    }

    /// Returns whether `cost <= (1 + eps) * bound`, exactly.
    #[must_use]
    pub fn within(self, cost: u64, bound: u64) -> bool {
        u128::from(cost) * u128::from(self.den) <= u128::from(bound) * u128::from(self.den + self.num)
    }

    /// Returns eps as a float, for printing ratios.
    #[must_use]
    pub fn as_f64(self) -> f64 {
        self.num as f64 / self.den as f64
    }
}

impl Default for Eps {
    fn default() -> Eps {
        Eps { num: 1, den: 100 }
    }
}

impl FromStr for Eps {
    type Err = String;

    /// Parses a plain decimal such as `0.01`, `1`, `.5` (at most 9 decimals, at most 1000).
    fn from_str(s: &str) -> Result<Eps, String> {
        let bad = || format!("expected a decimal number like 0.01, found {s:?}");
        let (int, frac) = s.split_once('.').unwrap_or((s, ""));
        if (int.is_empty() && frac.is_empty())
            || !int.bytes().all(|b| b.is_ascii_digit())
            || !frac.bytes().all(|b| b.is_ascii_digit())
            || frac.len() > 9
            || int.len() > 4
        {
            return Err(bad());
        }
        let den = 10u64.pow(frac.len() as u32);
        let int: u64 = if int.is_empty() { 0 } else { int.parse().map_err(|_| bad())? };
        let frac: u64 = if frac.is_empty() { 0 } else { frac.parse().map_err(|_| bad())? };
        if int > 1000 {
            return Err(format!("eps {s} is above 1000"));
        }
        Ok(Eps { num: int * den + frac, den })
    }
}

impl fmt::Display for Eps {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let int = self.num / self.den;
        let mut frac = self.num % self.den;
        if frac == 0 {
            return write!(f, "{int}");
        }
        let mut digits = self.den.trailing_zeros_decimal();
        while frac % 10 == 0 {
            frac /= 10;
            digits -= 1;
        }
        write!(f, "{int}.{frac:0width$}", width = digits as usize)
    }
}

trait DecimalZeros {
    fn trailing_zeros_decimal(self) -> u32;
}

impl DecimalZeros for u64 {
    fn trailing_zeros_decimal(mut self) -> u32 {
        let mut n = 0;
        while self >= 10 && self % 10 == 0 {
            self /= 10;
            n += 1;
        }
        n
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eps_is_exact() {
        let e: Eps = "0.29".parse().unwrap();
        assert_eq!(e.floor_times(100), 29);
        assert_eq!(e.to_string(), "0.29");
        assert_eq!("0.050".parse::<Eps>().unwrap().to_string(), "0.05");
        assert_eq!("2".parse::<Eps>().unwrap().to_string(), "2");
        assert!("1e-2".parse::<Eps>().is_err());
        assert!("-0.1".parse::<Eps>().is_err());
        assert!(e.within(129, 100) && !e.within(130, 100));
    }

    #[test]
    fn delta_prime_per_algorithm() {
        let eps: Eps = "0.1".parse().unwrap();
        assert_eq!(Algorithm::Optimal.delta_prime(3, 40, eps), Some(3));
        assert_eq!(Algorithm::Bounded.delta_prime(3, 47, eps), Some(8));
        assert_eq!(Algorithm::Unbounded.delta_prime(3, 40, eps), None);
    }
}
