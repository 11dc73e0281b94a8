//! The results file: opened under an exclusive lock, read back for resuming, appended to
//! one whole row at a time.
//!
//! # Guarantees
//! - Each row is one `write` of its whole line, then `fsync`; a write that fails (disk
//!   full) is cut back to the last whole row, so the file never holds half a row that a
//!   later read could take for a result.
//! - A file whose last line has no line break (the run was killed mid-write) has that
//!   torn line dropped when it is opened again; every other line must be a whole row.
//! - While one run holds the file, a second `open` refuses with [`BatchError::Locked`]
//!   instead of writing between its rows. The lock goes with the process, SIGKILL
//!   included.
//! - An output that is not a regular file (`/dev/stdout`, a FIFO, `/dev/full`) is only
//!   written to: no lock, no resume.

use super::error::{BatchError, Result};
use super::row::{Row, HEADER};
use crate::instance::{InputError, InputErrorKind};
use crate::lock::Lock;
use std::fs::{File, OpenOptions};
use std::io::{Read, Write};
use std::path::Path;

/// An open results file.
pub struct Results {
    file: Sink,
    name: String,
    /// Bytes of whole rows in the file.
    len: u64,
}

enum Sink {
    Locked(Lock),
    Stream(File),
}

/// What opening found in the file.
pub struct Resumed {
    /// The rows already there.
    pub rows: Vec<Row>,
    /// Bytes of a torn last line that were dropped.
    pub torn: Option<usize>,
}

impl Results {
    /// Opens (or creates) the results file at `path`, locked, and returns the rows it
    /// already holds.
    ///
    /// # Errors
    /// [`BatchError::Locked`] if another run holds it, [`BatchError::Input`] for a file that
    /// is not a results file or a line that is not a row, [`BatchError::Io`] otherwise.
    pub fn open(path: &Path) -> Result<(Results, Resumed)> {
        let name = path.display().to_string();
        let io = |e| BatchError::io(name.clone(), e);
        if std::fs::metadata(path).is_ok_and(|m| !m.is_file()) {
            let file = OpenOptions::new().write(true).open(path).map_err(io)?;
            let mut results = Results { file: Sink::Stream(file), name, len: 0 };
            results.write_line(HEADER)?;
            return Ok((results, Resumed { rows: Vec::new(), torn: None }));
        }
        let file = OpenOptions::new().read(true).append(true).create(true).open(path).map_err(io)?;
        let lock =
            Lock::try_exclusive(file, path)?.ok_or_else(|| BatchError::Locked { path: name.clone() })?;
        let mut text = Vec::new();
        lock.file().read_to_end(&mut text).map_err(io)?;
        let torn = cut_torn(&mut text);
        if torn.is_some() {
            lock.file().set_len(text.len() as u64).and_then(|()| lock.file().sync_data()).map_err(io)?;
        }
        let text = utf8(text, &name)?;
        let rows = parse(&text, &name)?;
        let mut results = Results { file: Sink::Locked(lock), name, len: text.len() as u64 };
        if text.is_empty() {
            results.write_line(HEADER)?;
        }
        Ok((results, Resumed { rows, torn }))
    }

    /// Appends `row` as one whole line and flushes it to disk.
    ///
    /// # Errors
    /// [`BatchError::Io`] naming the file; the rows written before are kept whole.
    pub fn append(&mut self, row: &Row) -> Result<()> {
        self.write_line(&row.to_line())
    }

    fn write_line(&mut self, line: &str) -> Result<()> {
        let bytes = format!("{line}\n");
        let (mut file, durable) = match &self.file {
            Sink::Locked(lock) => (lock.file(), true),
            Sink::Stream(file) => (file, false),
        };
        let written =
            file.write_all(bytes.as_bytes()).and_then(|()| if durable { file.sync_data() } else { Ok(()) });
        if let Err(e) = written {
            if let Sink::Locked(lock) = &self.file {
                // Cut a partly written line back off; if even that fails, the next
                // open drops it as a torn line.
                let _ = lock.file().set_len(self.len);
            }
            return Err(BatchError::io(self.name.clone(), e));
        }
        self.len += bytes.len() as u64;
        Ok(())
    }
}

/// Returns the text of a results file holding `rows`.
#[must_use]
pub fn text(rows: &[Row]) -> String {
    let mut out = format!("{HEADER}\n");
    for r in rows {
        out.push_str(&r.to_line());
        out.push('\n');
    }
    out
}

/// Returns the rows of a results file's text (the header first); `name` names it.
///
/// # Errors
/// [`BatchError::Input`] at the line for a wrong header or a line that is not a row.
pub fn parse(text: &str, name: &str) -> Result<Vec<Row>> {
    // A UTF-8 byte-order mark (some Windows editors write one) is not part of the text.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = text.lines().enumerate();
    match lines.next() {
        None => return Ok(Vec::new()),
        Some((_, h)) if h.trim_end_matches('\r') == HEADER => {}
        Some((_, h)) => {
            let shown: String = h.chars().take(60).collect();
            return Err(BatchError::Input(InputError::at(
                name,
                1,
                InputErrorKind::Message(format!(
                    "not a mapf-batch results file: expected the header {HEADER:?}, found {shown:?}"
                )),
            )));
        }
    }
    Ok(lines.map(|(i, l)| Row::parse(l, name, i + 1)).collect::<Result<Vec<_>, _>>()?)
}

/// Returns the rows of the results file at `path` and the bytes of a torn last line
/// (not read as a row).
///
/// # Errors
/// As [`parse`], and [`BatchError::Io`] if it cannot be read.
pub fn read(path: &Path) -> Result<Resumed> {
    let name = path.display().to_string();
    let mut bytes = std::fs::read(path).map_err(|e| BatchError::io(name.clone(), e))?;
    let torn = cut_torn(&mut bytes);
    Ok(Resumed { rows: parse(&utf8(bytes, &name)?, &name)?, torn })
}

/// Cuts a last line without its line break off `text`; returns how many bytes it had.
fn cut_torn(text: &mut Vec<u8>) -> Option<usize> {
    let keep = text.iter().rposition(|&b| b == b'\n').map_or(0, |end| end + 1);
    let dropped = text.len() - keep;
    text.truncate(keep);
    (dropped > 0).then_some(dropped)
}

fn utf8(bytes: Vec<u8>, name: &str) -> Result<String> {
    String::from_utf8(bytes).map_err(|_| {
        BatchError::Input(InputError::file(name, InputErrorKind::Message("not UTF-8 text".into())))
    })
}
