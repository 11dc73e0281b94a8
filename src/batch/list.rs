//! Instance lists: the CSV a user gives (`map,scen,agents` and optional
//! `algorithm,eps,model,solver,args` columns, with a header), the ladders flags give,
//! the checks that refuse a bad list before anything runs, and the shard split.
//!
//! Policy: the header names the columns, in any order; an unknown or repeated column,
//! a missing `scen` or `agents` column, a row with another number of fields, a bad K,
//! a bad algorithm, eps or model, a missing or malformed map or scen file, a K above the
//! scen's rows and a row given twice are each refused with the list's file and line.
//! Blank lines and lines starting with `#` are skipped. A K field may be a range
//! (`10:100:10`): that row is a ladder. Relative paths are taken from the list's folder.

use super::csvline::{self, SplitError};
use super::task::{agent_counts, Key, Ladder, Spec, Task, TaskError};
use crate::instance::{movingai, InputError};
use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};

/// The columns a list may have, required ones first.
const COLUMNS: [&str; 8] = ["map", "scen", "agents", "algorithm", "eps", "model", "solver", "args"];

/// A list (or the flags standing in for one) that cannot be run, and where.
///
/// Displays as `list.csv:3: what was expected`, or `--scen a.scen: ...` for flags.
#[derive(Debug, thiserror::Error)]
pub struct ListError {
    /// The list file, or the flag that gave the rows (`--scen a.scen`).
    pub file: String,
    /// The list's line (from 1), when the defect has one.
    pub line: Option<usize>,
    /// What is wrong.
    #[source]
    pub kind: ListErrorKind,
}

impl fmt::Display for ListError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(line) => write!(f, "{}:{line}: {}", self.file, self.kind),
            None => write!(f, "{}: {}", self.file, self.kind),
        }
    }
}

/// The defects of a list (see the module documentation).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ListErrorKind {
    /// The list file cannot be read.
    #[error("cannot read: {0}")]
    Io(#[source] std::io::Error),
    /// No header line.
    #[error("empty list: expected a header line such as map,scen,agents")]
    Empty,
    /// A line that does not split into fields.
    #[error(transparent)]
    Split(#[from] SplitError),
    /// A header column that is not one of the list's.
    #[error("unknown column {0:?}: expected map, scen, agents, algorithm, eps, model, solver, args")]
    UnknownColumn(String),
    /// A header column given twice.
    #[error("column {0:?} appears twice")]
    RepeatedColumn(String),
    /// A required column missing from the header.
    #[error("no {0:?} column: a list needs at least scen and agents (and map, optional)")]
    MissingColumn(&'static str),
    /// A row with another number of fields than the header.
    #[error("expected {expected} fields (the header's), found {found}")]
    Fields {
        /// The header's fields.
        expected: usize,
        /// The row's.
        found: usize,
    },
    /// A value of the row that cannot be run.
    #[error(transparent)]
    Task(#[from] TaskError),
    /// The row's map or scen file is missing or malformed.
    #[error("cannot use this instance: {0}")]
    Instance(#[source] Box<InputError>),
    /// A K above the scen's agents.
    #[error("K = {agents}, but {scen} has only {available} agents")]
    TooManyAgents {
        /// The largest K asked for.
        agents: usize,
        /// The scen file.
        scen: String,
        /// Its agents.
        available: usize,
    },
    /// A row given before.
    #[error("{key} was given before, {}", .first.map_or_else(|| "by an earlier flag".to_owned(), |l| format!("on line {l}")))]
    Repeated {
        /// The row.
        key: String,
        /// The list line that gave it first (`None`: a flag).
        first: Option<usize>,
    },
}

/// Where a batch's rows come from.
#[derive(Debug, Clone)]
pub enum Source<'a> {
    /// An instance list file.
    List(&'a Path),
    /// `--scen FILES... --agents K` and the flags every ladder shares; paths as given.
    Flags {
        /// The scen files: one ladder each.
        scens: &'a [String],
        /// K, or a ladder `A:B[:STEP]`.
        agents: &'a str,
        /// The rest of each row (its `scen` is ignored).
        spec: Spec<'a>,
    },
}

/// Returns the ladders `source` gives, checked.
///
/// # Errors
/// A [`ListError`] naming the list file and line (or the flag) of the first defect.
pub fn ladders(source: &Source<'_>, all_rungs: bool) -> Result<Vec<Ladder>, ListError> {
    match source {
        Source::List(path) => load(path, all_rungs),
        Source::Flags { scens, agents, spec } => from_flags(scens, agents, spec, all_rungs),
    }
}

/// Returns the ladders of the list file at `path`, checked.
///
/// # Errors
/// [`ListErrorKind::Io`] if it cannot be read, or as [`parse`].
pub fn load(path: &Path, all_rungs: bool) -> Result<Vec<Ladder>, ListError> {
    let text = std::fs::read_to_string(path).map_err(|e| ListError {
        file: path.display().to_string(),
        line: None,
        kind: ListErrorKind::Io(e),
    })?;
    parse(&text, path, all_rungs)
}

/// Returns the ladders of the list `text` (read from `path`), checked.
///
/// # Errors
/// A [`ListError`] at the list's line for the first defect (see the module
/// documentation).
pub fn parse(text: &str, path: &Path, all_rungs: bool) -> Result<Vec<Ladder>, ListError> {
    // A UTF-8 byte-order mark (some Windows editors write one) is not part of the text.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let name = path.display().to_string();
    let base = path.parent().map_or_else(PathBuf::new, Path::to_path_buf);
    let at = |line: usize| {
        let name = name.clone();
        move |kind: ListErrorKind| ListError { file: name, line: Some(line), kind }
    };
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l)).filter(|(_, l)| {
        let t = l.trim();
        !t.is_empty() && !t.starts_with('#')
    });
    let Some((header_line, header)) = lines.next() else {
        return Err(ListError { file: name, line: None, kind: ListErrorKind::Empty });
    };
    let header = csvline::split(header).map_err(|e| at(header_line)(e.into()))?;
    let mut index = [None; COLUMNS.len()];
    for (i, h) in header.iter().enumerate() {
        let h = h.trim();
        let Some(c) = COLUMNS.iter().position(|c| *c == h) else {
            return Err(at(header_line)(ListErrorKind::UnknownColumn(h.to_owned())));
        };
        if index[c].replace(i).is_some() {
            return Err(at(header_line)(ListErrorKind::RepeatedColumn(h.to_owned())));
        }
    }
    for required in ["scen", "agents"] {
        if COLUMNS.iter().zip(&index).any(|(c, i)| *c == required && i.is_none()) {
            return Err(at(header_line)(ListErrorKind::MissingColumn(required)));
        }
    }
    let mut ladders = Vec::new();
    let mut checker = Checker::default();
    for (line, text) in lines {
        let fields = csvline::split(text).map_err(|e| at(line)(e.into()))?;
        if fields.len() != header.len() {
            return Err(at(line)(ListErrorKind::Fields { expected: header.len(), found: fields.len() }));
        }
        let get =
            |c: usize| index.get(c).copied().flatten().and_then(|i| fields.get(i)).map_or("", |f| f.trim());
        let spec = Spec {
            map: get(0),
            scen: get(1),
            algorithm: get(3),
            eps: get(4),
            model: get(5),
            solver: get(6),
            args: get(7),
        };
        let origin = format!("{name}:{line}");
        let ladder = ladder(&spec, get(2), &base, origin, all_rungs).map_err(at(line))?;
        checker.check(&ladder, Some(line)).map_err(at(line))?;
        ladders.push(ladder);
    }
    Ok(ladders)
}

/// Returns the ladders of `--scen FILES... --agents SPEC` and the other flags (the
/// same for every scen), checked; paths are taken as given.
///
/// # Errors
/// A [`ListError`] naming the `--scen` file whose ladder is wrong.
pub fn from_flags(
    scens: &[String],
    agents: &str,
    spec: &Spec<'_>,
    all_rungs: bool,
) -> Result<Vec<Ladder>, ListError> {
    let mut checker = Checker::default();
    let mut out = Vec::new();
    for scen in scens {
        let origin = format!("--scen {scen}");
        let at = |kind| ListError { file: origin.clone(), line: None, kind };
        let ladder = ladder(&Spec { scen, ..spec.clone() }, agents, Path::new(""), origin.clone(), all_rungs)
            .map_err(at)?;
        checker.check(&ladder, None).map_err(at)?;
        out.push(ladder);
    }
    Ok(out)
}

fn ladder(
    spec: &Spec<'_>,
    agents: &str,
    base: &Path,
    origin: String,
    all_rungs: bool,
) -> Result<Ladder, ListErrorKind> {
    let ks = agent_counts(agents)?;
    // A scen that cannot be read fails the check on its first rung: the other rungs (up
    // to MAX_AGENTS of them, each with its paths) are not made for it.
    if let Some(&k) = ks.first() {
        let first = Task::new(spec, k, base)?;
        if std::fs::metadata(&first.scen_path).is_err() {
            return Ok(Ladder { origin, rungs: vec![first], all_rungs });
        }
    }
    let rungs = ks.iter().map(|&k| Task::new(spec, k, base)).collect::<Result<Vec<_>, _>>()?;
    Ok(Ladder { origin, rungs, all_rungs })
}

/// What the checks have seen: each instance's number of agents, each key's line.
#[derive(Default)]
struct Checker {
    agents: HashMap<(Option<PathBuf>, PathBuf), usize>,
    keys: HashMap<Key, Option<usize>>,
}

impl Checker {
    /// Checks that `ladder`'s files load and have enough agents, and that no rung was
    /// given before; `line` is the list line giving it (`None`: flags).
    fn check(&mut self, ladder: &Ladder, line: Option<usize>) -> Result<(), ListErrorKind> {
        let (Some(first), Some(top)) =
            (ladder.rungs.first(), ladder.rungs.iter().map(|t| t.key.agents).max())
        else {
            return Ok(());
        };
        let files = (first.map_path.clone(), first.scen_path.clone());
        let available = match self.agents.get(&files) {
            Some(&n) => n,
            None => {
                let instance = movingai::load(files.0.as_deref(), &files.1, None)
                    .map_err(|e| ListErrorKind::Instance(Box::new(e)))?;
                self.agents.insert(files.clone(), instance.agents.len());
                instance.agents.len()
            }
        };
        if top > available {
            return Err(ListErrorKind::TooManyAgents {
                agents: top,
                scen: files.1.display().to_string(),
                available,
            });
        }
        for t in &ladder.rungs {
            if let Some(first) = self.keys.insert(t.key.clone(), line) {
                return Err(ListErrorKind::Repeated { key: t.key.to_string(), first });
            }
        }
        Ok(())
    }
}

/// Returns the ladders of shard `index` of `count` (1-based): every `count`-th ladder
/// from the `index`-th, so the split depends only on the list and is the same on
/// every machine.
#[must_use]
pub fn shard(ladders: Vec<Ladder>, index: usize, count: usize) -> Vec<Ladder> {
    ladders
        .into_iter()
        .enumerate()
        .filter(|(i, _)| count == 0 || i % count + 1 == index)
        .map(|(_, l)| l)
        .collect()
}

/// Parses `I/N` (1 <= I <= N).
///
/// # Errors
/// A sentence saying what was expected.
pub fn parse_shard(text: &str) -> Result<(usize, usize), String> {
    let bad = || format!("expected I/N with 1 <= I <= N (e.g. 2/3), found {text:?}");
    let (i, n) = text.split_once('/').ok_or_else(bad)?;
    let (i, n) =
        (i.trim().parse::<usize>().map_err(|_| bad())?, n.trim().parse::<usize>().map_err(|_| bad())?);
    if i == 0 || i > n {
        return Err(bad());
    }
    Ok((i, n))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fixtures() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures")
    }

    #[test]
    fn reads_columns_in_any_order_and_ranges() {
        let text =
            "# a comment\nagents,scen,algorithm\n2,tiny/pocket.scen,\n1:2,tiny/pocket.scen,unbounded\n\n";
        let ladders = parse(text, &fixtures().join("list.csv"), false).unwrap();
        assert_eq!(ladders.len(), 2);
        assert_eq!(ladders[1].rungs.len(), 2);
        assert_eq!(ladders[1].origin, format!("{}:4", fixtures().join("list.csv").display()));
        assert_eq!(ladders[1].rungs[0].key.algorithm, "unbounded");
    }

    #[test]
    fn refuses_bad_lists_naming_the_line() {
        let list = fixtures().join("l.csv");
        let cases = [
            ("scen,agents,colour\n", ":1: unknown column \"colour\""),
            ("scen\n", ":1: no \"agents\" column"),
            ("scen,agents\ntiny/pocket.scen,0\n", ":2: agents: expected K"),
            ("scen,agents\ntiny/pocket.scen,2,3\n", ":2: expected 2 fields"),
            ("scen,agents\ntiny/pocket.scen,1\nnope.scen,1\n", ":3: cannot use this instance"),
            ("scen,agents\ntiny/pocket.scen,99\n", ":2: K = 99, but"),
            (
                "scen,agents\ntiny/pocket.scen,1:2\ntiny/pocket.scen,2\n",
                ":3: tiny/pocket.scen K=2 optimal embedded was given before, on line 2",
            ),
        ];
        for (text, want) in cases {
            let e = parse(text, &list, false).unwrap_err().to_string();
            assert!(e.contains(want), "{text:?}: {e}");
        }
    }

    #[test]
    fn errors_are_typed_with_the_file_and_line() {
        let list = fixtures().join("l.csv");
        let e = parse("scen,agents\ntiny/pocket.scen,1\n\nnope.scen,1\n", &list, false).unwrap_err();
        assert_eq!((e.file.as_str(), e.line), (list.to_str().unwrap(), Some(4)));
        assert!(matches!(e.kind, ListErrorKind::Instance(_)), "{e:?}");
        let e = parse("scen,agents\ntiny/pocket.scen,5:1\n", &list, false).unwrap_err();
        assert!(matches!(e.kind, ListErrorKind::Task(TaskError::Descending(_))), "{e:?}");
        // Flags: the --scen file stands for the list, with no line; a missing file is an
        // instance that cannot be used, not a usage error.
        let spec = Spec::default();
        let e = from_flags(&["nope.scen".into()], "3", &spec, false).unwrap_err();
        assert_eq!((e.file.as_str(), e.line), ("--scen nope.scen", None));
        assert!(matches!(e.kind, ListErrorKind::Instance(_)), "{e:?}");
        assert!(e.to_string().starts_with("--scen nope.scen: cannot use this instance: nope.scen: "), "{e}");
        let e = load(&fixtures().join("no-such-list.csv"), false).unwrap_err();
        assert!(matches!(e.kind, ListErrorKind::Io(_)) && e.line.is_none(), "{e:?}");
    }

    #[test]
    fn shards_split_the_list_round_robin() {
        assert_eq!(parse_shard("2/3"), Ok((2, 3)));
        assert!(parse_shard("0/3").is_err() && parse_shard("4/3").is_err() && parse_shard("3").is_err());
    }
}
