//! Output files: the one discipline every binary and `mapf-batch` writes results by.
//!
//! An [`Output`] is opened before any long work starts ([`Output::open`]), so a path
//! that cannot be created fails at once, not after an hour of search. For a file it
//! then holds a temporary file beside the target (in the target's folder, so the final
//! rename is atomic), and the result is written there and renamed over the target only
//! when complete ([`Output::write`]); dropped uncommitted (an error, SIGINT, SIGTERM,
//! SIGHUP: see [`crate::interrupt`]), it removes the temporary file.
//!
//! # Guarantees
//! - A new file gets the mode `0666` less the umask, like any file a shell redirection
//!   makes; a file being replaced keeps its mode.
//! - A symlink is written through: its target is replaced, the link stays.
//! - A path that exists and is not a regular file (`/dev/null`, a FIFO, a terminal) is
//!   opened at once and written to directly; renaming over it would replace the device
//!   with a file. A FIFO's open waits for a reader, before the work starts.
//! - An output that is one of the run's inputs (the same device and inode, whatever the
//!   spelling) is refused before anything is written.
//! - `None` or `-` is stdout; a broken pipe there is the caller's to treat as success
//!   (the binaries exit 0).

use crate::interrupt::Guarded;
use std::io::{self, BufWriter, Write};
use std::os::unix::fs::{MetadataExt, PermissionsExt};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// The output being written in place (stdout, a device, a FIFO) or opened in place, if
/// one is: its name, since when, and the bytes that have gone out. Only such an output
/// can block without end (a reader that stalls, a FIFO nobody opens), and a half-written
/// one cannot be taken back: the binaries read this to end a blocked process after a
/// signal and to say what went out ([`in_place`], [`cut_off`]).
static IN_PLACE: Mutex<Option<InPlace>> = Mutex::new(None);

#[derive(Debug, Clone)]
struct InPlace {
    name: String,
    since: Instant,
    sent: u64,
    /// Whether the write went through to its end.
    done: bool,
}

/// Returns the output now being opened or written in place, and how long that has taken.
#[must_use]
pub fn in_place() -> Option<(String, Duration)> {
    let state = IN_PLACE.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    state.as_ref().filter(|s| !s.done).map(|s| (s.name.clone(), s.since.elapsed()))
}

/// Returns the output written in place whose write began and did not end, with the bytes
/// that went out before it stopped (a cut-off result), if there is one.
#[must_use]
pub fn cut_off() -> Option<(String, u64)> {
    let state = IN_PLACE.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    state.as_ref().filter(|s| !s.done && s.sent > 0).map(|s| (s.name.clone(), s.sent))
}

/// Notes that `name` is being opened or written in place from now on.
fn begin(name: &str) {
    let mut state = IN_PLACE.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    *state = Some(InPlace { name: name.to_owned(), since: Instant::now(), sent: 0, done: false });
}

/// Notes that the open or write in place went through.
fn end() {
    let mut state = IN_PLACE.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    if let Some(s) = state.as_mut() {
        s.done = true;
    }
}

/// A writer in place that counts the bytes that went out.
struct Counted<W>(W);

impl<W: Write> Write for Counted<W> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let n = self.0.write(buf)?;
        let mut state = IN_PLACE.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        if let Some(s) = state.as_mut() {
            s.sent += n as u64;
        }
        Ok(n)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.0.flush()
    }
}

/// Why an output cannot be opened or written. The top layer maps `Io` to its I/O error
/// (exit 2, a broken pipe on stdout to success) and `Refused` to a usage error (exit 2).
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// Creating, writing or renaming failed.
    #[error("{path}: {source}")]
    Io {
        /// The output, or `<stdout>`.
        path: String,
        /// The cause.
        source: io::Error,
    },
    /// An output that is one of the inputs, or two outputs that are one file.
    #[error("{0}")]
    Refused(String),
}

impl OutputError {
    fn io(path: impl Into<String>, source: io::Error) -> OutputError {
        OutputError::Io { path: path.into(), source }
    }
}

/// The output module's result type.
pub type Result<T, E = OutputError> = std::result::Result<T, E>;

/// Where a result goes, opened and checked before the work that makes it.
#[derive(Debug)]
pub struct Output {
    kind: Kind,
}

#[derive(Debug)]
enum Kind {
    Stdout,
    /// An existing file that is not a regular file, opened for writing in place.
    Direct {
        file: std::fs::File,
        name: String,
    },
    /// A regular file (or a new one): a temporary file beside `target`.
    File {
        tmp: tempfile::NamedTempFile,
        target: PathBuf,
        name: String,
        mode: Option<u32>,
    },
}

/// Returns the path `path` names once its symlinks are followed (the link's target, or
/// `path` itself); a dangling link gives the file the link would create.
fn resolve(path: &Path) -> PathBuf {
    let mut p = path.to_path_buf();
    // A loop of links fails to open later with its own error (ELOOP).
    for _ in 0..40 {
        match std::fs::read_link(&p) {
            Ok(to) if to.is_absolute() => p = to,
            Ok(to) => p = p.parent().map_or_else(|| to.clone(), |d| d.join(&to)),
            Err(_) => break,
        }
    }
    p
}

/// Returns the system's error under the temp file crate's, which names the hidden temp
/// file (`.mapf-sat-XXXX.tmp`) and hides the errno: the message then names the path given,
/// and Python can pick its `OSError` subclass.
fn system_error(e: io::Error) -> io::Error {
    if e.raw_os_error().is_some() {
        return e;
    }
    // "No such file or directory (os error 2) at path ..."
    let text = e.to_string();
    let code = text.split_once("(os error ").and_then(|(_, rest)| rest.split(')').next()?.parse().ok());
    match code {
        Some(code) => io::Error::from_raw_os_error(code),
        None => io::Error::from(e.kind()),
    }
}

/// Returns whether `a` and `b` are the same file (device and inode).
fn same_file(a: &std::fs::Metadata, b: &std::fs::Metadata) -> bool {
    a.dev() == b.dev() && a.ino() == b.ino()
}

/// Returns the folder a file at `path` lives in (`.` for a bare name).
fn folder(path: &Path) -> &Path {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

impl Output {
    /// Returns the output `path` names (stdout for `None` or `-`), checked now: a file's
    /// temporary file is created beside it, and an output that is one of `inputs` is
    /// refused.
    ///
    /// # Errors
    /// [`OutputError::Refused`] when the output is one of `inputs`, or two outputs are one file
    /// ([`Output::open_all`]); [`OutputError::Io`] naming the path if its temporary file cannot
    /// be created (a missing folder, no permission).
    pub fn open(path: Option<&Path>, inputs: &[&Path]) -> Result<Output> {
        let Some(path) = path.filter(|p| p.as_os_str() != "-") else {
            return Ok(Output { kind: Kind::Stdout });
        };
        let name = path.display().to_string();
        let existing = std::fs::metadata(path).ok();
        if let Some(meta) = &existing {
            for input in inputs.iter().filter(|i| i.as_os_str() != "-") {
                if std::fs::metadata(input).is_ok_and(|m| same_file(&m, meta)) {
                    return Err(OutputError::Refused(format!(
                        "refusing to write {name}: it is the input {}",
                        input.display()
                    )));
                }
            }
        }
        match existing {
            // Opened now, as a shell redirection would (a FIFO waits for its reader here,
            // before the work, where a signal still ends the wait: see the binaries).
            Some(meta) if !meta.is_file() => {
                begin(&name);
                let file = std::fs::OpenOptions::new()
                    .write(true)
                    .open(path)
                    .map_err(|e| OutputError::io(name.clone(), e))?;
                end();
                Ok(Output { kind: Kind::Direct { file, name } })
            }
            _ => {
                let target = resolve(path);
                let tmp = tempfile::Builder::new()
                    .prefix(".mapf-sat-")
                    .suffix(".tmp")
                    // The kernel applies the umask to this mode, as for any new file.
                    .permissions(std::fs::Permissions::from_mode(0o666))
                    .tempfile_in(folder(&target))
                    .map_err(|e| OutputError::io(name.clone(), system_error(e)))?;
                let mode = existing.map(|m| m.permissions().mode() & 0o7777);
                Ok(Output { kind: Kind::File { tmp, target, name, mode } })
            }
        }
    }

    /// Returns the outputs `paths` name, each opened as [`Output::open`] does.
    ///
    /// # Errors
    /// As [`Output::open`], and [`OutputError::Refused`] when two of them are the same file.
    pub fn open_all(paths: &[(&str, &Path)], inputs: &[&Path]) -> Result<Vec<Output>> {
        for (i, (flag, p)) in paths.iter().enumerate() {
            for (other, q) in &paths[..i] {
                let same = resolve(p) == resolve(q)
                    || std::fs::metadata(p)
                        .ok()
                        .zip(std::fs::metadata(q).ok())
                        .is_some_and(|(a, b)| same_file(&a, &b) && a.is_file());
                if same {
                    return Err(OutputError::Refused(format!(
                        "{other} and {flag} name the same file {}",
                        p.display()
                    )));
                }
            }
        }
        paths.iter().map(|(_, p)| Output::open(Some(p), inputs)).collect()
    }

    /// Returns the name the output goes by in messages (`<stdout>` for stdout).
    #[must_use]
    pub fn name(&self) -> &str {
        match &self.kind {
            Kind::Stdout => "<stdout>",
            Kind::Direct { name, .. } | Kind::File { name, .. } => name,
        }
    }

    /// Returns whether the output is a file written through a temporary file.
    #[must_use]
    pub fn is_file(&self) -> bool {
        matches!(self.kind, Kind::File { .. })
    }

    /// Writes the result through `write` and, for a file, renames it into place.
    ///
    /// # Errors
    /// [`OutputError::Io`] naming the output; a file is then left as it was.
    pub fn write(self, write: impl FnOnce(&mut dyn Write) -> io::Result<()>) -> Result<()> {
        self.stage(write)?.commit()
    }

    /// Writes the result through `write` without putting a file in place yet: the
    /// returned [`Staged`] does that ([`Staged::commit`]), or dropped, removes it.
    /// Stdout and devices are written now.
    ///
    /// # Errors
    /// [`OutputError::Io`] naming the output.
    pub fn stage(self, write: impl FnOnce(&mut dyn Write) -> io::Result<()>) -> Result<Staged> {
        match self.kind {
            Kind::Stdout => {
                begin("<stdout>");
                let stdout = io::stdout();
                let mut out = BufWriter::with_capacity(1 << 16, Guarded(Counted(stdout.lock())));
                write(&mut out).and_then(|()| out.flush()).map_err(|e| OutputError::io("<stdout>", e))?;
                end();
                Ok(Staged(None))
            }
            Kind::Direct { file, name } => {
                begin(&name);
                let mut out = BufWriter::with_capacity(1 << 16, Guarded(Counted(file)));
                write(&mut out).and_then(|()| out.flush()).map_err(|e| OutputError::io(name, e))?;
                end();
                Ok(Staged(None))
            }
            Kind::File { mut tmp, target, name, mode } => {
                {
                    let mut out = BufWriter::with_capacity(1 << 16, Guarded(tmp.as_file_mut()));
                    write(&mut out)
                        .and_then(|()| out.flush())
                        .map_err(|e| OutputError::io(name.clone(), e))?;
                }
                if let Some(mode) = mode {
                    tmp.as_file()
                        .set_permissions(std::fs::Permissions::from_mode(mode))
                        .map_err(|e| OutputError::io(name.clone(), e))?;
                }
                Ok(Staged(Some((tmp, target, name))))
            }
        }
    }
}

/// A file written whole to its temporary file, not yet in place: [`Staged::commit`]
/// renames it over its target; dropped uncommitted, it leaves nothing.
#[derive(Debug)]
pub struct Staged(Option<(tempfile::NamedTempFile, PathBuf, String)>);

impl Staged {
    /// Renames the file into place (nothing to do for stdout or a device).
    ///
    /// # Errors
    /// [`OutputError::Io`] naming the output if the rename fails (the temporary file is
    /// removed).
    pub fn commit(self) -> Result<()> {
        if let Some((tmp, target, name)) = self.0 {
            tmp.persist(&target).map_err(|e| OutputError::io(name, e.error))?;
        }
        Ok(())
    }
}

/// Writes output to `path` (stdout when `None` or `-`) through `write`, as
/// [`Output::open`] then [`Output::write`] do, for outputs made in a moment (no long
/// work between the check and the write) and with no inputs to protect.
///
/// # Errors
/// As [`Output::open`] and [`Output::write`].
pub fn write_output(path: Option<&Path>, write: impl FnOnce(&mut dyn Write) -> io::Result<()>) -> Result<()> {
    Output::open(path, &[])?.write(write)
}

/// Writes each of `outputs` (opened by [`Output::open`]) with its bytes, all of the
/// files or none: stdout and devices first, then every file to its temporary file, and
/// the files are renamed into place only when all of them are written.
///
/// # Errors
/// [`OutputError::Io`] naming the first output that fails; no file is left then.
pub fn write_all(outputs: Vec<(Output, &[u8])>) -> Result<()> {
    let (files, others): (Vec<_>, Vec<_>) = outputs.into_iter().partition(|(o, _)| o.is_file());
    for (output, bytes) in others {
        output.write(|out| out.write_all(bytes))?;
    }
    let mut staged = Vec::new();
    for (output, bytes) in files {
        staged.push(output.stage(|out| out.write_all(bytes))?);
    }
    // Renames within their own folders: once the temp files exist, these do not fail
    // unless a folder goes away meanwhile.
    for file in staged {
        file.commit()?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn a_symlink_is_written_through_and_the_mode_of_a_replaced_file_kept() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("real.json");
        std::fs::write(&target, "old").unwrap();
        std::fs::set_permissions(&target, std::fs::Permissions::from_mode(0o664)).unwrap();
        let link = dir.path().join("link.json");
        std::os::unix::fs::symlink("real.json", &link).unwrap();
        write_output(Some(&link), |out| out.write_all(b"new")).unwrap();
        assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "new");
        assert_eq!(std::fs::metadata(&target).unwrap().permissions().mode() & 0o777, 0o664);
    }

    #[test]
    fn an_input_is_refused_as_output_and_a_missing_folder_fails_at_open() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("in.scen");
        std::fs::write(&input, "x").unwrap();
        let spelled = dir.path().join(".").join("in.scen");
        let e = Output::open(Some(&spelled), &[&input]).unwrap_err();
        assert!(e.to_string().contains("it is the input"), "{e}");
        assert_eq!(std::fs::read_to_string(&input).unwrap(), "x");
        let e = Output::open(Some(&dir.path().join("nodir/x.json")), &[]).unwrap_err();
        assert!(e.to_string().starts_with(&format!("{}/nodir/x.json: ", dir.path().display())), "{e}");
    }

    #[test]
    fn a_dropped_output_leaves_no_temporary_file() {
        let dir = tempfile::tempdir().unwrap();
        let out = Output::open(Some(&dir.path().join("x.json")), &[]).unwrap();
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        drop(out);
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }
}
