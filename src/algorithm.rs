//! The four algorithms of the MDD-SAT family and the bounds each puts on an iteration.
//!
//! Iteration Delta (= 0, 1, 2, ...) solves F(mu0 + Delta, Delta'):
//! - optimal (MDD-SAT): Delta' = Delta; the first SAT is sum-of-costs optimal.
//! - bounded (eMDD-SAT): Delta' = Delta + floor(eps * (xi0 + Delta)); cost <= (1+eps) * optimum.
//! - unbounded (uMDD-SAT): no cardinality constraint, windows still xi0(a) + Delta.
//! - makespan: every window is the whole horizon mu, no cardinality; makespan-optimal.

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// Which member of the MDD-SAT family an iteration belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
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

crate::names::named!(Algorithm, "algorithm", [
    Algorithm::Optimal => "optimal", "MDD-SAT: sum-of-costs optimal",
    Algorithm::Bounded => "bounded", "eMDD-SAT: within a factor (1 + eps) of the optimal sum of costs",
    Algorithm::Unbounded => "unbounded", "uMDD-SAT: no cost bound, MDDs still cut with Delta",
    Algorithm::Makespan => "makespan", "Makespan-optimal: full-horizon MDDs, no cost bound",
]);

impl Algorithm {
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

/// An algorithm, its eps and the unbounded shorthand that do not go together.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum ChoiceError {
    /// An eps for an algorithm other than bounded.
    #[error("eps applies to algorithm bounded, not {0}")]
    EpsWithout(Algorithm),
    /// The unbounded shorthand beside another algorithm.
    #[error("unbounded contradicts algorithm {0}")]
    UnboundedWith(Algorithm),
    /// An eps beside the unbounded shorthand.
    #[error("eps contradicts unbounded")]
    EpsWithUnbounded,
}

/// Returns the algorithm and eps that an algorithm name, an eps and the unbounded
/// shorthand choose, as every front door takes them: nothing is optimal, an eps alone
/// is bounded, bounded without an eps takes [`Eps::default`], `unbounded` alone is
/// unbounded.
///
/// # Errors
/// [`ChoiceError`] when they contradict each other.
pub fn choose(
    algorithm: Option<Algorithm>,
    eps: Option<Eps>,
    unbounded: bool,
) -> Result<(Algorithm, Eps), ChoiceError> {
    match (algorithm, eps, unbounded) {
        (None, None, false) => Ok((Algorithm::Optimal, Eps::ZERO)),
        (None | Some(Algorithm::Bounded), Some(e), false) => Ok((Algorithm::Bounded, e)),
        (Some(Algorithm::Bounded), None, false) => Ok((Algorithm::Bounded, Eps::default())),
        (None | Some(Algorithm::Unbounded), None, true) => Ok((Algorithm::Unbounded, Eps::ZERO)),
        (Some(a), None, false) => Ok((a, Eps::ZERO)),
        (Some(a), Some(_), _) => Err(ChoiceError::EpsWithout(a)),
        (Some(a), None, true) => Err(ChoiceError::UnboundedWith(a)),
        (None, Some(_), true) => Err(ChoiceError::EpsWithUnbounded),
    }
}

/// The decimal eps of a bounded-suboptimal search, kept exactly: `units / 10^scale`,
/// so floor(eps * n) and (1 + eps) * bound have no rounding error.
///
/// Bounds are checked in integers, `cost * 10^scale <= (10^scale + units) * lower_bound`,
/// so eps = 0.15 and a lower bound of 100 allow a cost of 115, which the f64 product
/// `(1.0 + 0.15) * 100.0 = 114.99999999999999` would not.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Eps {
    units: u64,
    scale: u32,
}

/// Decimal places an [`Eps`] may have.
const MAX_EPS_SCALE: u32 = 18;

impl Eps {
    /// Returns eps = `units / 10^scale`, `None` if `scale` exceeds 18.
    #[must_use]
    pub fn new(units: u64, scale: u32) -> Option<Eps> {
        (scale <= MAX_EPS_SCALE).then_some(Eps { units, scale }.reduced())
    }

    /// Returns the eps whose shortest decimal form is that of `x` (`0.1` for `0.1_f64`),
    /// `None` for a negative, non-finite or too precise value.
    #[must_use]
    pub fn from_f64(x: f64) -> Option<Eps> {
        if !x.is_finite() || x < 0.0 {
            return None;
        }
        // Display of f64 is the shortest decimal that reads back as x, never exponential.
        x.to_string().parse().ok()
    }

    /// Returns eps as the nearest f64.
    #[must_use]
    pub fn to_f64(self) -> f64 {
        self.to_string().parse().unwrap_or(f64::NAN)
    }

    /// Returns whether a sum of costs `cost` is within `(1 + eps) * lower_bound`, exactly.
    #[must_use]
    pub fn allows(self, cost: u64, lower_bound: u64) -> bool {
        let scale = 10u128.pow(self.scale);
        // cost * scale < 2^64 * 10^18 always fits; a bound past u128 allows everything.
        (scale + u128::from(self.units))
            .checked_mul(u128::from(lower_bound))
            .map_or(true, |bound| u128::from(cost) * scale <= bound)
    }

    /// Returns the largest cost within `(1 + eps) * lower_bound`: its floor, at most
    /// `u64::MAX`.
    #[must_use]
    pub fn max_cost(self, lower_bound: u64) -> u64 {
        let scale = 10u128.pow(self.scale);
        (scale + u128::from(self.units))
            .checked_mul(u128::from(lower_bound))
            .and_then(|bound| u64::try_from(bound / scale).ok())
            .unwrap_or(u64::MAX)
    }

    fn reduced(mut self) -> Eps {
        while self.scale > 0 && self.units % 10 == 0 {
            self.units /= 10;
            self.scale -= 1;
        }
        self
    }
}

/// An eps that is not a non-negative decimal of at most 18 decimal places and at most
/// `u64::MAX`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ParseEpsError {
    /// Not a decimal, or a negative one.
    #[error(
        "expected a non-negative decimal eps such as 0.1 or 1e-5 (at most 18 decimal places), found {0:?}"
    )]
    Malformed(String),
    /// A decimal too large to keep exactly.
    #[error("eps {0:?} is too large: at most {max}", max = u64::MAX)]
    TooLarge(String),
}

impl FromStr for Eps {
    type Err = ParseEpsError;

    /// Parses `D`, `D.D...` or `.D...`, optionally with an exponent `e-5` / `E+2` (as
    /// plan files and other tools write small eps: `1e-05`), kept exact; no sign.
    fn from_str(s: &str) -> Result<Eps, ParseEpsError> {
        let bad = || ParseEpsError::Malformed(s.to_owned());
        let large = || ParseEpsError::TooLarge(s.to_owned());
        let (mantissa, exp) = match s.split_once(['e', 'E']) {
            Some((m, e)) => (m, e.parse::<i32>().map_err(|_| bad())?),
            None => (s, 0),
        };
        let Eps { mut units, scale } = parse_decimal(mantissa).ok_or_else(bad)?.ok_or_else(large)?;
        let mut scale = i64::from(scale) - i64::from(exp);
        while scale < 0 {
            units = match units.checked_mul(10) {
                Some(u) => u,
                None if units == 0 => 0,
                None => return Err(large()),
            };
            scale += 1;
        }
        let scale = u32::try_from(scale).map_err(|_| bad())?;
        // `10e-1` is 1: trailing zeros go before the scale is bounded.
        let eps = Eps { units, scale }.reduced();
        if eps.scale > MAX_EPS_SCALE {
            return Err(bad());
        }
        Ok(eps)
    }
}

/// Returns the eps a plain decimal `D`, `D.D...` or `.D...` names (trailing zeros of
/// the fraction dropped; the scale not yet bounded): `None` if it is none, `Some(None)`
/// if its digits do not fit a `u64`.
fn parse_decimal(s: &str) -> Option<Option<Eps>> {
    let (int, frac) = s.split_once('.').unwrap_or((s, ""));
    if (int.is_empty() && frac.is_empty()) || !int.bytes().chain(frac.bytes()).all(|b| b.is_ascii_digit()) {
        return None;
    }
    let frac = frac.trim_end_matches('0');
    let scale = u32::try_from(frac.len()).ok()?;
    let digits = format!("{int}{frac}");
    let digits = digits.trim_start_matches('0');
    let units = if digits.is_empty() { Some(0) } else { digits.parse::<u64>().ok() };
    Some(units.map(|units| Eps { units, scale }))
}

impl fmt::Display for Eps {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let scale = 10u64.pow(self.scale);
        let (int, frac) = (self.units / scale, self.units % scale);
        if self.scale == 0 {
            write!(f, "{int}")
        } else {
            let frac = format!("{frac:0width$}", width = self.scale as usize);
            write!(f, "{int}.{}", frac.trim_end_matches('0'))
        }
    }
}

impl Serialize for Eps {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_f64(self.to_f64())
    }
}

impl<'de> Deserialize<'de> for Eps {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Eps, D::Error> {
        struct Visitor;
        impl serde::de::Visitor<'_> for Visitor {
            type Value = Eps;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a non-negative decimal eps such as 0.1")
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<Eps, E> {
                Ok(Eps { units: v, scale: 0 })
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<Eps, E> {
                u64::try_from(v)
                    .map_err(|_| E::custom(format!("eps {v} is negative")))
                    .and_then(|v| self.visit_u64(v))
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<Eps, E> {
                Eps::from_f64(v)
                    .ok_or_else(|| E::custom(format!("expected a non-negative decimal eps, found {v}")))
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Eps, E> {
                v.parse().map_err(E::custom)
            }
        }
        d.deserialize_any(Visitor)
    }
}

impl Eps {
    /// eps = 0.
    pub const ZERO: Eps = Eps { units: 0, scale: 0 };

    /// Returns floor(eps * n).
    #[must_use]
    pub fn floor_times(self, n: u64) -> u64 {
        let product = u128::from(self.units) * u128::from(n) / 10u128.pow(self.scale);
        u64::try_from(product).unwrap_or(u64::MAX)
    }
}

impl Default for Eps {
    /// The bounded algorithm's default, 0.01.
    fn default() -> Eps {
        Eps { units: 1, scale: 2 }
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
        assert_eq!("1e-2".parse::<Eps>().unwrap(), "0.01".parse::<Eps>().unwrap());
        assert_eq!("1e-05".parse::<Eps>().unwrap().to_string(), "0.00001");
        assert_eq!("2.5E+1".parse::<Eps>().unwrap().to_string(), "25");
        assert!("1e-19".parse::<Eps>().is_err() && "1e".parse::<Eps>().is_err());
        assert!("-0.1".parse::<Eps>().is_err());
        assert_eq!(Eps::default().to_string(), "0.01");
        assert!(e.allows(129, 100) && !e.allows(130, 100));
    }

    #[test]
    fn eps_parses_decimals_exactly() {
        let e: Eps = "0.10".parse().unwrap();
        assert_eq!(e, Eps::new(1, 1).unwrap());
        assert_eq!(e.to_string(), "0.1");
        assert_eq!("2".parse::<Eps>().unwrap().to_string(), "2");
        assert_eq!(".25".parse::<Eps>().unwrap().to_string(), "0.25");
        assert_eq!("0".parse::<Eps>().unwrap().to_string(), "0");
        assert_eq!("1e-3".parse::<Eps>().unwrap().to_string(), "0.001");
        for bad in ["", ".", "-0.1", "1e-3x", "e-3", "0.1.2", " 1", "0.0000000000000000001"] {
            assert!(bad.parse::<Eps>().is_err(), "{bad:?}");
        }
        assert_eq!(Eps::from_f64(0.1), Some(e));
        assert_eq!(Eps::from_f64(1e-7).unwrap().to_string(), "0.0000001");
        assert_eq!(Eps::from_f64(-0.5), None);
        assert_eq!(Eps::from_f64(f64::NAN), None);
    }

    #[test]
    fn eps_bounds_are_exact_where_floats_are_not() {
        // In f64, (1.0 + 0.15) * 100.0 is 114.99999999999999, so a float check rejects 115.
        assert!((1.0 + std::hint::black_box(0.15)) * 100.0 < 115.0);
        let e = Eps::from_f64(0.15).unwrap();
        assert!(e.allows(115, 100) && !e.allows(116, 100));
        assert_eq!(e.max_cost(100), 115);
        let e: Eps = "0.1".parse().unwrap();
        assert!(e.allows(11, 10) && !e.allows(12, 10));
        assert_eq!(e.max_cost(16), 17);
        assert!(Eps::new(0, 0).unwrap().allows(5, 5));
        assert_eq!(Eps::new(u64::MAX, 0).unwrap().max_cost(u64::MAX), u64::MAX);
        assert!(Eps::new(u64::MAX, 0).unwrap().allows(u64::MAX, u64::MAX));
        assert!(!Eps::new(u64::MAX, 18).unwrap().allows(u64::MAX, 1));
    }

    #[test]
    fn delta_prime_per_algorithm() {
        let eps: Eps = "0.1".parse().unwrap();
        assert_eq!(Algorithm::Optimal.delta_prime(3, 40, eps), Some(3));
        assert_eq!(Algorithm::Bounded.delta_prime(3, 47, eps), Some(8));
        assert_eq!(Algorithm::Unbounded.delta_prime(3, 40, eps), None);
    }
}
