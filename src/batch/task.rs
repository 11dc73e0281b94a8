//! One row of a batch: an instance (map, scen, K) and how `mapf-drive` is to search it
//! (algorithm, eps, model, solver, extra flags), and the ladders rows come in.
//!
//! A [`Key`] is what names a row in a results file: the eight columns a list gives,
//! normalised (eps as a decimal, flags separated by single spaces), so the same row
//! has the same key on every machine. A [`Ladder`] is rows that differ only in K, run in
//! increasing K and stopped at the first one not solved (success-rate experiments: more
//! agents on the same map and scen are not easier), unless told to run every rung.

use crate::algorithm::{self, Algorithm, ChoiceError, Eps, ParseEpsError};
use crate::instance::{movingai, InputError, Instance};
use crate::model::Model;
use crate::names::{self, UnknownName};
use std::fmt;
use std::path::{Path, PathBuf};

/// The columns that name a row, as written in lists and results files.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Key {
    /// The map file as the list gives it (empty: the map the scen names).
    pub map: String,
    /// The scen file as the list gives it.
    pub scen: String,
    /// Number of agents: the scen's first K.
    pub agents: usize,
    /// `optimal`, `bounded`, `unbounded` or `makespan`.
    pub algorithm: String,
    /// eps of `bounded` (empty otherwise).
    pub eps: String,
    /// `standard` or `pebble`.
    pub model: String,
    /// `mapf-drive --solver`: a name or a command line.
    pub solver: String,
    /// Extra `mapf-drive` flags, separated by single spaces.
    pub args: String,
}

impl fmt::Display for Key {
    /// `random-1.scen K=20 optimal embedded`, then eps, model, map and flags where given.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} K={} {}", self.scen, self.agents, self.algorithm)?;
        if !self.eps.is_empty() {
            write!(f, " eps {}", self.eps)?;
        }
        if self.model != Model::Standard.name() {
            write!(f, " {}", self.model)?;
        }
        write!(f, " {}", self.solver)?;
        if !self.map.is_empty() {
            write!(f, " map {}", self.map)?;
        }
        if !self.args.is_empty() {
            write!(f, " [{}]", self.args)?;
        }
        Ok(())
    }
}

/// A value of a row that cannot be run; [`super::list::ListError`] says where it is.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum TaskError {
    /// No scen file.
    #[error("no scen file given")]
    NoScen,
    /// A K or ladder that is not `K`, `A:B` or `A:B:STEP` of positive numbers.
    #[error("agents: expected K (a positive number of agents) or a range A:B or A:B:STEP, found {0:?}")]
    Agents(String),
    /// A ladder `A:B` with A above B.
    #[error("agents: range {0:?} goes down: A must not exceed B")]
    Descending(String),
    /// A K above [`MAX_AGENTS`], more than any scen file has rows.
    #[error("agents: {0:?} names more than {MAX_AGENTS} agents")]
    TooMany(String),
    /// An algorithm or model name mapf-drive does not have.
    #[error(transparent)]
    Name(#[from] UnknownName),
    /// An eps that does not parse.
    #[error("eps {value:?}: {error}")]
    Eps {
        /// The eps as given.
        value: String,
        /// Why it does not parse.
        error: ParseEpsError,
    },
    /// An eps for an algorithm other than bounded.
    #[error(transparent)]
    Choice(#[from] ChoiceError),
    /// An extra flag that a column, a mapf-batch flag or the runner sets.
    #[error("extra flags may not set {0}: it has a column (or a mapf-batch flag) of its own")]
    OwnFlag(String),
}

/// What a row says besides K, as written (empty strings take the defaults).
#[derive(Debug, Clone, Default)]
pub struct Spec<'a> {
    /// Map file.
    pub map: &'a str,
    /// Scen file.
    pub scen: &'a str,
    /// Algorithm name.
    pub algorithm: &'a str,
    /// eps.
    pub eps: &'a str,
    /// Model name.
    pub model: &'a str,
    /// Solver.
    pub solver: &'a str,
    /// Extra flags.
    pub args: &'a str,
}

/// One instance and configuration to run: its key and where its files are.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Task {
    /// The row's name.
    pub key: Key,
    /// The map file to pass (`None`: the scen's own).
    pub map_path: Option<PathBuf>,
    /// The scen file to pass.
    pub scen_path: PathBuf,
}

/// The flags `mapf-drive` treats itself: a row's extra flags must not repeat them.
const OWN_FLAGS: &[&str] = &[
    "--map",
    "--scen",
    "--graph",
    "--agents",
    "-k",
    "--algorithm",
    "--eps",
    "--unbounded",
    "--model",
    "--solver",
    "--timeout",
    // Set from mapf-batch's --memory.
    "--memory",
    "-o",
    "--output",
    "--export",
    "--plans",
    // The runner reads mapf-drive's JSON on stdout and passes -q itself.
    "--format",
    "-q",
    "--quiet",
];

impl Task {
    /// Returns the task `spec` names with `agents` agents; relative paths are taken
    /// from `base` (the list's folder).
    ///
    /// # Errors
    /// The [`TaskError`] of the first value that is wrong.
    pub fn new(spec: &Spec<'_>, agents: usize, base: &Path) -> Result<Task, TaskError> {
        if spec.scen.is_empty() {
            return Err(TaskError::NoScen);
        }
        let algorithm = match spec.algorithm {
            "" => None,
            name => Some(names::parse::<Algorithm>(name)?),
        };
        // An eps is read only where it applies; elsewhere `choose` refuses it as given.
        let eps = match spec.eps {
            "" => None,
            e if matches!(algorithm, None | Some(Algorithm::Bounded)) => {
                Some(e.parse::<Eps>().map_err(|error| TaskError::Eps { value: e.to_owned(), error })?)
            }
            _ => Some(Eps::ZERO),
        };
        let (algorithm, eps) = algorithm::choose(algorithm, eps, false)?;
        let eps = if algorithm == Algorithm::Bounded { eps.to_string() } else { String::new() };
        let model = match spec.model {
            "" => Model::Standard,
            name => names::parse::<Model>(name)?,
        };
        let solver = match spec.solver.trim() {
            "" => crate::solver::DEFAULT_SPEC.to_owned(),
            s => s.to_owned(),
        };
        let flags: Vec<&str> = spec.args.split_whitespace().collect();
        if let Some(own) = flags.iter().find(|f| OWN_FLAGS.contains(&f.split('=').next().unwrap_or(f))) {
            return Err(TaskError::OwnFlag((*own).to_owned()));
        }
        if agents == 0 {
            return Err(TaskError::Agents(agents.to_string()));
        }
        let resolve = |p: &str| if Path::new(p).is_absolute() { PathBuf::from(p) } else { base.join(p) };
        Ok(Task {
            key: Key {
                map: spec.map.to_owned(),
                scen: spec.scen.to_owned(),
                agents,
                algorithm: algorithm.name().to_owned(),
                eps,
                model: model.name().to_owned(),
                solver,
                args: flags.join(" "),
            },
            map_path: (!spec.map.is_empty()).then(|| resolve(spec.map)),
            scen_path: resolve(spec.scen),
        })
    }

    /// Returns the instance this task runs on (its scen's first K agents).
    ///
    /// # Errors
    /// An [`InputError`] if the map or scen file does not load.
    pub fn instance(&self) -> Result<Instance, InputError> {
        movingai::load(self.map_path.as_deref(), &self.scen_path, Some(self.key.agents))
    }

    /// Returns the `mapf-drive` arguments of this task besides the limits and output.
    #[must_use]
    pub fn drive_args(&self) -> Vec<String> {
        let k = &self.key;
        let mut a = vec!["--scen".to_owned(), self.scen_path.display().to_string()];
        if let Some(m) = &self.map_path {
            a.extend(["--map".to_owned(), m.display().to_string()]);
        }
        a.extend([
            "--agents".to_owned(),
            k.agents.to_string(),
            "--algorithm".to_owned(),
            k.algorithm.clone(),
        ]);
        if !k.eps.is_empty() {
            a.extend(["--eps".to_owned(), k.eps.clone()]);
        }
        a.extend(["--model".to_owned(), k.model.clone(), "--solver".to_owned(), k.solver.clone()]);
        a.extend(k.args.split_whitespace().map(str::to_owned));
        a
    }

    /// Returns the file stem of this row's plan in `--plans DIR`:
    /// `SCEN.kK.MODEL.ALGORITHM[-epsE].SOLVER[.MAP][.FLAGS]`, each part cleaned to
    /// `[A-Za-z0-9_+.-]`; a part that cleaning changed, or longer than 40 characters,
    /// gets a hash of the original, so different rows never share a file.
    #[must_use]
    pub fn plan_stem(&self) -> String {
        let k = &self.key;
        let stem =
            |p: &str| Path::new(p).file_stem().map_or_else(String::new, |s| s.to_string_lossy().into_owned());
        let mut parts = vec![part(&stem(&k.scen)), format!("k{}", k.agents), part(&k.model)];
        parts.push(if k.eps.is_empty() {
            part(&k.algorithm)
        } else {
            format!("{}-eps{}", part(&k.algorithm), part(&k.eps))
        });
        parts.push(part(&k.solver));
        if !k.map.is_empty() {
            parts.push(part(&stem(&k.map)));
        }
        if !k.args.is_empty() {
            parts.push(part(&k.args));
        }
        parts.join(".")
    }
}

/// Returns `s` cleaned for a file name (see [`Task::plan_stem`]).
fn part(s: &str) -> String {
    let clean: String =
        s.chars().map(|c| if c.is_ascii_alphanumeric() || "_+-.".contains(c) { c } else { '_' }).collect();
    if clean == s && s.len() <= 40 && !s.starts_with('.') {
        return clean;
    }
    let digest = format!("{:x}", <md5::Md5 as md5::Digest>::digest(s.as_bytes()));
    let head: String = clean.trim_start_matches('.').chars().take(24).collect();
    format!("{head}-{}", digest.get(..8).unwrap_or(&digest))
}

/// Rows that differ only in K, in increasing K (see the module documentation).
#[derive(Debug, Clone)]
pub struct Ladder {
    /// Where the rows were given, for messages: `list.csv:4`, or `--scen X`.
    pub origin: String,
    /// The rows, K increasing.
    pub rungs: Vec<Task>,
    /// Run every rung even after one is not solved.
    pub all_rungs: bool,
}

/// The largest K a list or `--agents` may name (MovingAI scens have up to a few thousand
/// rows): a ladder's rungs are made before any scen is read, so `1:1073741824` must not
/// ask for a billion of them.
pub const MAX_AGENTS: usize = 100_000;

/// Returns the agent counts a K field or `--agents` names: `K`, `A:B` (A to B) or
/// `A:B:S` (A to B in steps of S).
///
/// # Errors
/// [`TaskError::Agents`], [`TaskError::Descending`] or [`TaskError::TooMany`].
pub fn agent_counts(text: &str) -> Result<Vec<usize>, TaskError> {
    let bad = || TaskError::Agents(text.to_owned());
    let nums: Vec<usize> = text
        .trim()
        .split(':')
        .map(|p| p.trim().parse::<usize>().ok().filter(|&n| n > 0))
        .collect::<Option<_>>()
        .ok_or_else(bad)?;
    if nums.iter().take(2).any(|&n| n > MAX_AGENTS) {
        return Err(TaskError::TooMany(text.to_owned()));
    }
    match nums.as_slice() {
        [k] => Ok(vec![*k]),
        [a, b] if a <= b => Ok((*a..=*b).collect()),
        [a, b, s] if a <= b => Ok((*a..=*b).step_by(*s).collect()),
        [_, _] | [_, _, _] => Err(TaskError::Descending(text.to_owned())),
        _ => Err(bad()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agent_counts_read_ranges() {
        assert_eq!(agent_counts("20").unwrap(), [20]);
        assert_eq!(agent_counts("10:40:10").unwrap(), [10, 20, 30, 40]);
        assert_eq!(agent_counts("3:5").unwrap(), [3, 4, 5]);
        assert_eq!(agent_counts("10:45:10").unwrap(), [10, 20, 30, 40]);
        assert!(matches!(agent_counts("2:1073741824:2"), Err(TaskError::TooMany(_))));
        assert_eq!(agent_counts("1:100000:99999").unwrap(), [1, 100_000]);
        for bad in ["0", "", "x", "5:3", "1:2:0", "1:2:3:4", "-1"] {
            assert!(agent_counts(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn keys_are_normalised_and_plan_names_distinct() {
        let spec = Spec { scen: "s/a.scen", eps: "0.10", args: " --jobs  1 ", ..Spec::default() };
        let t = Task::new(&spec, 5, Path::new("/l")).unwrap();
        assert_eq!((t.key.algorithm.as_str(), t.key.eps.as_str()), ("bounded", "0.1"));
        assert_eq!(t.key.args, "--jobs 1");
        assert_eq!(t.scen_path, Path::new("/l/s/a.scen"));
        let stem = t.plan_stem();
        assert!(stem.starts_with("a.k5.standard.bounded-eps0.1.embedded.--jobs_1-"), "{stem}");
        let other = Task::new(&Spec { args: "--jobs 2", ..spec.clone() }, 5, Path::new("/l")).unwrap();
        assert_ne!(other.plan_stem(), stem);
        for own in ["--timeout 3", "--format lacam", "--format=tracker", "-q", "--quiet", "-o x"] {
            assert!(Task::new(&Spec { args: own, ..spec.clone() }, 5, Path::new("/")).is_err(), "{own}");
        }
        assert!(Task::new(&Spec { algorithm: "optimal", ..spec }, 5, Path::new("/")).is_err());
    }
}
