//! Input errors: what was wrong with an instance file, and where.

use std::fmt;

/// A malformed or inconsistent input file, with the place it was found.
///
/// Displays as `PATH:LINE: message` (or `PATH:LINE:COLUMN:` / `PATH:`), the form
/// compilers and SAT solvers use, so editors can jump to the spot.
#[derive(Debug, thiserror::Error)]
pub struct InputError {
    /// The file, as the user named it.
    pub path: String,
    /// 1-based line, when the defect has one.
    pub line: Option<usize>,
    /// 1-based column, when it helps.
    pub column: Option<usize>,
    /// What was wrong.
    #[source]
    pub kind: InputErrorKind,
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.path)?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
            if let Some(col) = self.column {
                write!(f, ":{col}")?;
            }
        }
        write!(f, ": {}", self.kind)
    }
}

/// The defects an instance file can have.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum InputErrorKind {
    /// The file could not be read.
    #[error("cannot read: {0}")]
    Io(#[from] std::io::Error),
    /// A token or line is not what the format requires here.
    #[error("expected {expected}, found {found}")]
    Expected {
        /// What the format requires.
        expected: String,
        /// What the file has (quoted, shortened).
        found: String,
    },
    /// A map row whose length differs from the header's width.
    #[error("map row has {found} cells, expected {expected} (the header's width)")]
    RaggedRow {
        /// The header's width.
        expected: u32,
        /// The row's length.
        found: usize,
    },
    /// A map character that is neither passable (`.` `G` `S`) nor blocked (`@` `O` `T` `W`).
    #[error("unknown map character {0:?}: expected one of . G S (passable) or @ O T W (blocked)")]
    BadCell(char),
    /// The file ended before the map's rows did.
    #[error("the map has {found} rows, expected {expected} (the header's height)")]
    MissingRows {
        /// The header's height.
        expected: u32,
        /// Rows present.
        found: usize,
    },
    /// A start or goal outside the grid.
    #[error("{what} ({x},{y}) is outside the {width}x{height} map")]
    Outside {
        /// `start` or `goal`.
        what: &'static str,
        /// Column.
        x: u64,
        /// Row.
        y: u64,
        /// Map width.
        width: u32,
        /// Map height.
        height: u32,
    },
    /// A start or goal on a blocked cell.
    #[error("{what} {at} is a blocked cell")]
    Blocked {
        /// `start` or `goal`.
        what: &'static str,
        /// The cell or vertex.
        at: String,
    },
    /// Two agents share a start or a goal.
    #[error("{what} {at} is also the {what} of the agent on line {first_line}")]
    Duplicate {
        /// `start` or `goal`.
        what: &'static str,
        /// The cell or vertex.
        at: String,
        /// Where the first agent with it was given.
        first_line: usize,
    },
    /// More agents requested than the file has.
    #[error("--agents {requested} asks for more agents than the {available} the file has")]
    TooFewAgents {
        /// `--agents`.
        requested: usize,
        /// Agents in the file.
        available: usize,
    },
    /// A scen row whose map size disagrees with the map.
    #[error("scen row is for a {scen_width}x{scen_height} map, but the map is {width}x{height}")]
    MapSize {
        /// Width in the scen.
        scen_width: u64,
        /// Height in the scen.
        scen_height: u64,
        /// The map's width.
        width: u32,
        /// The map's height.
        height: u32,
    },
    /// The map named in a scen could not be found.
    #[error("map {name:?} named in the scen not found (looked for {tried}); pass --map")]
    MapNotFound {
        /// The scen's map field.
        name: String,
        /// The places looked at.
        tried: String,
    },
    /// A scen's rows name different maps.
    #[error("scen row names map {found:?}, but earlier rows name {expected:?}")]
    MapName {
        /// The first row's map.
        expected: String,
        /// This row's map.
        found: String,
    },
    /// Malformed JSON, or JSON of the wrong shape.
    #[error("{0}")]
    Json(String),
    /// A JSON graph that is well-formed but inconsistent.
    #[error("{field}: {message}")]
    Invalid {
        /// JSON path of the offending value, e.g. `agents[2].goal`.
        field: String,
        /// What is wrong with it.
        message: String,
    },
    /// An instance with no agents.
    #[error("the instance has no agents")]
    NoAgents,
    /// Any other defect, said in words (for formats with few error kinds).
    #[error("{0}")]
    Message(String),
}

impl InputError {
    /// Returns an error at `path:line`.
    pub fn at(path: &str, line: usize, kind: InputErrorKind) -> InputError {
        InputError { path: path.to_owned(), line: Some(line), column: None, kind }
    }

    /// Returns an error about the whole file `path`.
    pub fn file(path: &str, kind: InputErrorKind) -> InputError {
        InputError { path: path.to_owned(), line: None, column: None, kind }
    }
}

/// Returns an [`InputErrorKind::Expected`], quoting and shortening what was found.
pub fn expected(what: &str, found: &str) -> InputErrorKind {
    let shown: String = found.chars().take(40).collect();
    let found = if found.is_empty() {
        "nothing".to_owned()
    } else if shown.len() < found.len() {
        format!("{shown:?}...")
    } else {
        format!("{shown:?}")
    };
    InputErrorKind::Expected { expected: what.to_owned(), found }
}
