//! The one table of names for the library's choices (algorithm, model, encodings, plan
//! formats, engine): each choice's word, as the command line, files, the results CSV and
//! Python write it, and a line saying what it is.
//!
//! A choice type lists its table once ([`Named::CHOICES`]); the crate's `named!` macro
//! derives `Display` and `FromStr` from it, so every front door parses and prints the
//! same words (the command line builds its `--help` lists from the same table, Python
//! its `ValueError`s).

/// A closed set of choices, each with one name.
pub trait Named: Copy + PartialEq + 'static {
    /// What the choices are called in messages ("algorithm").
    const WHAT: &'static str;
    /// Every choice in the order help lists them: the choice, its name, a line on what it is.
    const CHOICES: &'static [(Self, &'static str, &'static str)];
}

/// Returns the name of `choice` in its table.
#[must_use]
pub fn name_of<T: Named>(choice: T) -> &'static str {
    T::CHOICES.iter().find(|(c, _, _)| *c == choice).map_or("", |(_, name, _)| name)
}

/// Returns the choice of `T` called `name`, if any.
#[must_use]
pub fn choice_of<T: Named>(name: &str) -> Option<T> {
    T::CHOICES.iter().find(|(_, n, _)| *n == name).map(|(c, _, _)| *c)
}

/// Returns every name of `T`, in table order.
#[must_use]
pub fn names<T: Named>() -> Vec<&'static str> {
    T::CHOICES.iter().map(|(_, name, _)| *name).collect()
}

/// A name that is none of the choices.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown {what} {given:?}: expected {}", expected(names))]
pub struct UnknownName {
    /// What the choices are called.
    pub what: &'static str,
    /// The name given.
    pub given: String,
    /// The names there are.
    pub names: Vec<&'static str>,
}

/// Returns `a, b or c`.
fn expected(names: &[&str]) -> String {
    match names {
        [] => String::new(),
        [one] => (*one).to_owned(),
        [rest @ .., last] => format!("{} or {last}", rest.join(", ")),
    }
}

/// Returns the choice of `T` called `name`.
///
/// # Errors
/// [`UnknownName`] naming the choices there are.
pub fn parse<T: Named>(name: &str) -> Result<T, UnknownName> {
    choice_of(name).ok_or_else(|| UnknownName { what: T::WHAT, given: name.to_owned(), names: names::<T>() })
}

/// Implements [`Named`] from a table of `choice => "name", "what it is"` rows, with the
/// methods `name` and `from_name` and the `Display` and `FromStr` that print and parse
/// those names.
macro_rules! named {
    ($ty:ty, $what:literal, [$($choice:expr => $name:literal, $help:literal),+ $(,)?]) => {
        impl $crate::names::Named for $ty {
            const WHAT: &'static str = $what;
            const CHOICES: &'static [(Self, &'static str, &'static str)] = &[$(($choice, $name, $help)),+];
        }

        impl $ty {
            /// Returns the name used on the command line, in files and in Python
            /// ([`crate::names`]).
            #[must_use]
            pub fn name(self) -> &'static str {
                $crate::names::name_of(self)
            }

            /// Returns the choice called `name` ([`crate::names`]), if any.
            #[must_use]
            pub fn from_name(name: &str) -> Option<Self> {
                $crate::names::choice_of(name)
            }
        }

        impl ::std::fmt::Display for $ty {
            fn fmt(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {
                f.write_str(self.name())
            }
        }

        impl ::std::str::FromStr for $ty {
            type Err = $crate::names::UnknownName;

            fn from_str(name: &str) -> Result<Self, Self::Err> {
                $crate::names::parse(name)
            }
        }
    };
}

pub(crate) use named;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algorithm::Algorithm;
    use crate::model::Model;

    #[test]
    fn names_parse_back_to_their_choice() {
        for &(choice, name, _) in <Algorithm as Named>::CHOICES {
            assert_eq!(name.parse::<Algorithm>(), Ok(choice));
            assert_eq!(choice.to_string(), name);
        }
        assert_eq!(Model::Pebble.name(), "pebble");
    }

    #[test]
    fn an_unknown_name_lists_the_choices() {
        let e = "fast".parse::<Algorithm>().unwrap_err();
        assert_eq!(
            e.to_string(),
            "unknown algorithm \"fast\": expected optimal, bounded, unbounded or makespan"
        );
    }
}
