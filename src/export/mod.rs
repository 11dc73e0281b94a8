//! # Benchmark families: the formulas around each optimum, as competition files
//!
//! [`Exporter`] sits between the Delta loop and the solver (it is a [`Solve`] that
//! forwards every call) and keeps the formulas that matter for SAT benchmarking: the
//! last UNSAT iteration and the first SAT one, the two that bracket the optimum, or
//! every iteration with [`Options::all`]. Each is written with its header
//! ([`crate::header::comments`], generator and command line first) by
//! [`Cnf::write_dimacs`], so it is competition-clean: comments only before an exact
//! p-line, no repeated literal, no tautology. Files are xz-compressed
//! (`NAME.cnf.xz`, liblzma through the `xz2` crate), written to a temp file in the
//! export directory and renamed when complete.
//!
//! [`Exporter::finish`] merges the run's entries into the directory's manifest
//! (`manifest.json`, `manifest.csv`: file, status, size, solve seconds with the run's
//! solver, [GBD hash](hash)) and rewrites the family description `DESCRIPTION.md`
//! ([`describe`]), so a list of instances is one `mapf-drive --export DIR` per instance
//! (docs/export.md). The merge holds the folder's lock ([`crate::lock`]), so runs into
//! one folder at the same time lose no entry: a second one waits for the first.
//!
//! Under `mapf-drive --jobs` the answers come in any order, from the exporter's forks
//! too: it holds the UNSAT formula of the largest Delta and the SAT one of the smallest
//! until [`Exporter::finish`], which writes the SAT one only if it is the search's
//! answer; so the files are those of one at a time, with [`Options::all`] too.
//!
//! What it does not do: it never changes a formula or an answer, and a formula whose
//! status is unknown (the solver timed out) is not exported.

pub mod describe;
mod error;
pub mod hash;
pub mod manifest;

pub use error::{ExportError, Result};
pub use manifest::{Entry, Manifest};

use crate::algorithm::{Algorithm, Eps};
use crate::cnf::Cnf;
use crate::header;
use crate::instance::{Instance, Origin};
use crate::plan;
use crate::search::Config;
use crate::solver::{fork_wrapped, Answer, Answered, Inner, Limits, Solve};
use std::io::{self, BufWriter, Write};
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::sync::{mpsc, Arc, Mutex};
use std::thread;
use std::time::Instant;

/// The default xz preset: level 1 compresses MDD-SAT formulas to about 17% in about a
/// second per 16 MB; level 6 gains a third more and takes 30 times longer.
pub const DEFAULT_XZ_LEVEL: u32 = 1;

/// What to export and where.
#[derive(Debug, Clone)]
pub struct Options {
    /// The export directory (created if missing).
    pub dir: PathBuf,
    /// Export every iteration, not only the last UNSAT and the first SAT one.
    pub all: bool,
    /// Keep only formulas the solver needed at least this many seconds for.
    pub min_seconds: Option<f64>,
    /// Keep only formulas the solver needed at most this many seconds for.
    pub max_seconds: Option<f64>,
    /// xz preset, 0..=9.
    pub xz_level: u32,
}

/// What names a family's files: the instance and the search parameters that shape
/// every formula.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Family {
    /// The map's file stem (for a JSON graph, the graph's).
    pub map: String,
    /// The scen's file stem (`graph` for a JSON graph).
    pub scen: String,
    /// Number of agents.
    pub agents: usize,
    /// Conflict model name.
    pub model: String,
    /// Algorithm name.
    pub algorithm: String,
    /// eps of the bounded algorithm.
    pub eps: Option<Eps>,
    /// Non-default encoding choices, as name suffixes (`totalizer`, `ladder`, `one-position`).
    pub variant: Vec<String>,
}

impl Family {
    /// Returns the family of `instance` searched with `config`.
    #[must_use]
    pub fn new(instance: &Instance, config: &Config) -> Family {
        let stem = |p: &Path| p.file_stem().map_or_else(String::new, |s| s.to_string_lossy().into_owned());
        let (map, scen) = match &instance.origin {
            Origin::MovingAi { map, scen } => (stem(map), stem(scen)),
            Origin::Json { path } => (stem(path), "graph".to_owned()),
            Origin::Memory => ("memory".to_owned(), "memory".to_owned()),
        };
        let mut variant = Vec::new();
        let cardinality = config.cardinality.unwrap_or_default();
        if cardinality != crate::cardinality::Cardinality::default() {
            variant.push(cardinality.name().to_owned());
        }
        if config.amo != crate::amo::Amo::BySize {
            variant.push(config.amo.name().to_owned());
        }
        if config.one_position {
            variant.push("one-position".to_owned());
        }
        Family {
            map,
            scen,
            agents: instance.agents.len(),
            model: config.model.name().to_owned(),
            algorithm: config.algorithm.name().to_owned(),
            eps: (config.algorithm == Algorithm::Bounded).then_some(config.eps),
            variant,
        }
    }

    /// Returns the file name of iteration `delta`:
    /// `MAP.SCEN.kK.MODEL.ALGORITHM[-epsE][.VARIANT...].dDELTA.cnf.xz`, with every
    /// character outside `[A-Za-z0-9_+-]` of a part replaced by `_`.
    #[must_use]
    pub fn file_name(&self, delta: u64) -> String {
        let clean = |s: &str| -> String {
            s.chars().map(|c| if c.is_ascii_alphanumeric() || "_+-".contains(c) { c } else { '_' }).collect()
        };
        let algorithm = match self.eps {
            // An eps prints as a decimal: digits and one point.
            Some(eps) => format!("{}-eps{eps}", clean(&self.algorithm)),
            None => clean(&self.algorithm),
        };
        let mut parts =
            vec![clean(&self.map), clean(&self.scen), format!("k{}", self.agents), clean(&self.model)];
        parts.push(algorithm);
        parts.extend(self.variant.iter().map(|v| clean(v)));
        parts.push(format!("d{delta}"));
        format!("{}.cnf.xz", parts.join("."))
    }
}

/// A formula held back until the search is over: whether it is the last UNSAT or the
/// first SAT one is known only then (under `--jobs`, answers come in any order).
struct Held {
    delta: u64,
    cnf: Cnf,
    comments: Vec<String>,
    seconds: f64,
}

/// One formula for the writer thread.
struct Job {
    cnf: Cnf,
    comments: Vec<String>,
    path: PathBuf,
    level: u32,
    entry: Entry,
}

/// The writer thread: it compresses and writes formulas while the search goes on, so
/// that the loop's solve times do not include the export.
struct Writer {
    jobs: mpsc::Sender<Job>,
    done: thread::JoinHandle<(Vec<Entry>, Option<ExportError>)>,
}

impl Writer {
    fn start() -> io::Result<Writer> {
        let (jobs, queue) = mpsc::channel::<Job>();
        let done = thread::Builder::new().name("export".into()).spawn(move || {
            let mut entries = Vec::new();
            for mut job in queue {
                match write_xz(&job.path, &job.cnf, &job.comments, job.level) {
                    Ok(bytes) => {
                        job.entry.bytes = bytes;
                        job.entry.hash = hash::of_cnf(&job.cnf);
                        entries.push(job.entry);
                    }
                    // The first failure ends the export; the rest of the queue is dropped.
                    Err(e) => return (entries, Some(ExportError::io(job.path.display().to_string(), e))),
                }
            }
            (entries, None)
        })?;
        Ok(Writer { jobs, done })
    }

    /// Waits for every queued formula; returns the entries written and the first error.
    fn join(self) -> (Vec<Entry>, Option<ExportError>) {
        drop(self.jobs);
        self.done.join().unwrap_or_else(|_| {
            (
                Vec::new(),
                Some(ExportError::io("export", io::Error::other("the export writer thread panicked"))),
            )
        })
    }
}

/// A [`Solve`] that forwards every call to `inner` and exports the formulas around
/// the optimum (see the module documentation). With no [`Options`] it only forwards.
/// It forks ([`Solve::fork`]) when `inner` does: the forks export into the same state.
pub struct Exporter<I> {
    inner: I,
    state: Option<Arc<State>>,
}

/// What an exporter and its forks share.
struct State {
    options: Options,
    family: Family,
    /// The solver's name, for the manifest.
    solver: String,
    pending: Mutex<Pending>,
}

/// What the answers so far left to do.
struct Pending {
    /// The UNSAT formula of the largest Delta (without `--export-all`).
    last_unsat: Option<Held>,
    /// The SAT formula of the smallest Delta.
    first_sat: Option<Held>,
    writer: Option<Writer>,
    /// Formulas left out by the hardness window: (file, seconds).
    skipped: Vec<(String, f64)>,
}

/// What [`Exporter::finish`] did.
#[derive(Debug, Clone)]
pub struct Summary {
    /// The entries written by this run.
    pub written: Vec<Entry>,
    /// Formulas left out by the hardness window: (file, seconds).
    pub skipped: Vec<(String, f64)>,
    /// Entries in the directory's manifest after the merge.
    pub total: usize,
    /// The export directory.
    pub dir: PathBuf,
}

impl Summary {
    /// Returns the one-line report: what was written where.
    #[must_use]
    pub fn line(&self) -> String {
        let mut line = format!(
            "exported {} formula(s) to {} (manifest: {} entries)",
            self.written.len(),
            self.dir.display(),
            self.total
        );
        if !self.skipped.is_empty() {
            let what: Vec<String> = self.skipped.iter().map(|(f, s)| format!("{f} {s:.3}s")).collect();
            line.push_str(&format!("; outside the hardness window: {}", what.join(", ")));
        }
        line
    }
}

impl<I: Inner> Exporter<I> {
    /// Returns an exporter of `family`'s formulas in front of `inner`; `None` exports
    /// nothing.
    ///
    /// # Errors
    /// [`ExportError::Io`] if the directory cannot be created; [`ExportError::Options`] for an xz
    /// level above 9 or an empty hardness window.
    pub fn new(inner: I, options: Option<Options>, family: Family) -> Result<Exporter<I>> {
        if let Some(options) = &options {
            if options.xz_level > 9 {
                return Err(ExportError::Options(format!(
                    "--export-xz-level must be 0..=9, not {}",
                    options.xz_level
                )));
            }
            if let (Some(lo), Some(hi)) = (options.min_seconds, options.max_seconds) {
                if lo > hi {
                    return Err(ExportError::Options(format!(
                        "--export-min-seconds {lo} is above --export-max-seconds {hi}: nothing could be exported"
                    )));
                }
            }
            std::fs::create_dir_all(&options.dir)
                .map_err(|e| ExportError::io(options.dir.display().to_string(), e))?;
        }
        let solver = inner.solver().name();
        let state = match options {
            None => None,
            Some(options) => {
                let writer = Writer::start().map_err(|e| ExportError::io("the export writer thread", e))?;
                let pending =
                    Pending { last_unsat: None, first_sat: None, writer: Some(writer), skipped: Vec::new() };
                Some(Arc::new(State { options, family, solver, pending: Mutex::new(pending) }))
            }
        };
        Ok(Exporter { inner, state })
    }

    /// Waits for the formulas to be written, merges this run's entries into the
    /// manifest, rewrites the description, and returns what was exported (`None` if
    /// nothing was asked for); `found` is the Delta of the search's SAT answer (`None`
    /// if it failed) and `certified(delta)` tells whether iteration Delta's refutation
    /// was checked. `on_wait(dir)` is called once if another run holds the folder's lock
    /// (this one then waits for it).
    ///
    /// The held formulas are written here: the last UNSAT one also when the search
    /// stopped at a limit (its status is known), the first SAT one only if it is the
    /// search's answer (under `--jobs` a speculative SAT above a failed Delta is not:
    /// one at a time would never have solved it).
    ///
    /// # Errors
    /// The first error writing a formula (the manifest then keeps the entries written
    /// before it), or [`ExportError::Io`] / [`ExportError::Manifest`] for the manifest.
    pub fn finish(
        self,
        found: Option<u64>,
        certified: impl Fn(u64) -> Option<bool>,
        on_wait: impl FnOnce(&Path),
    ) -> Result<Option<Summary>> {
        let Some(state) = self.state else { return Ok(None) };
        let dir = state.options.dir.clone();
        let mut pending = state.pending.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        let pending = &mut *pending;
        if let Some(h) = pending.last_unsat.take() {
            state.export(pending, h, plan::Answer::Unsat);
        }
        if let Some(h) = pending.first_sat.take().filter(|h| Some(h.delta) == found) {
            state.export(pending, h, plan::Answer::Sat);
        }
        let (mut entries, error) = match pending.writer.take() {
            Some(w) => w.join(),
            None => (Vec::new(), None),
        };
        for e in &mut entries {
            if e.status == plan::Answer::Unsat {
                e.certified = certified(e.delta);
            }
        }
        // Another run may be merging into the same folder: read, merge and write under
        // the folder's lock, so neither loses the other's entries.
        let folder = std::fs::File::open(&dir).map_err(|e| ExportError::io(dir.display().to_string(), e))?;
        let _lock = crate::lock::Lock::wait(folder, &dir, || on_wait(&dir))?;
        let mut manifest = Manifest::read(&dir)?;
        manifest.merge(entries.clone());
        manifest.write(&dir)?;
        let description = describe::render(&manifest);
        write_atomic(&dir.join(describe::FILE), description.as_bytes())?;
        if let Some(e) = error {
            return Err(e);
        }
        let skipped = std::mem::take(&mut pending.skipped);
        Ok(Some(Summary { written: entries, skipped, total: manifest.entries.len(), dir }))
    }
}

impl State {
    /// Queues one formula with its known status for writing, or notes that the
    /// hardness window leaves it out.
    fn export(&self, pending: &mut Pending, held: Held, status: plan::Answer) {
        let Held { delta, cnf, comments, seconds } = held;
        let (options, Some(writer)) = (&self.options, &pending.writer) else { return };
        let num = |name: &str| header::param(&comments, name).and_then(|v| v.parse::<u64>().ok());
        let file = self.family.file_name(delta);
        let wanted = options.min_seconds.map_or(true, |lo| seconds >= lo)
            && options.max_seconds.map_or(true, |hi| seconds <= hi);
        if !wanted {
            pending.skipped.push((file, seconds));
            return;
        }
        let entry = Entry {
            file: file.clone(),
            status,
            variables: u64::from(cnf.num_vars()),
            clauses: cnf.num_clauses() as u64,
            solve_seconds: seconds,
            solver: self.solver.clone(),
            hash: String::new(),
            bytes: 0,
            map: self.family.map.clone(),
            scen: self.family.scen.clone(),
            agents: self.family.agents as u64,
            model: self.family.model.clone(),
            algorithm: self.family.algorithm.clone(),
            eps: self.family.eps.map(|e| e.to_string()),
            delta,
            mu: num("mu").unwrap_or_default(),
            delta_prime: num("delta_prime"),
            certified: None,
        };
        let path = options.dir.join(&file);
        // A send fails only if the writer stopped at an error, which `finish` reports.
        let _ = writer.jobs.send(Job { cnf, comments, path, level: options.xz_level, entry });
    }

    /// Takes an answer: exports an UNSAT one at once under `--export-all` (every UNSAT
    /// Delta is below the optimum), else holds it if it may be the last UNSAT or the
    /// first SAT formula; a SAT one always waits for [`Exporter::finish`], which writes it
    /// only if it is the search's answer (under `--jobs`, a larger Delta's SAT can come
    /// first, and one at a time would not have solved it).
    fn answered(&self, cnf: &Cnf, comments: &[String], answer: &Answer, seconds: f64) {
        let delta = header::param(comments, "delta").and_then(|v| v.parse::<u64>().ok()).unwrap_or_default();
        let mut pending = self.pending.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        let pending = &mut *pending;
        let held = |delta| Held { delta, cnf: cnf.clone(), comments: comments.to_vec(), seconds };
        match answer {
            Answer::Unsat if self.options.all => self.export(pending, held(delta), plan::Answer::Unsat),
            Answer::Unsat => {
                if pending.last_unsat.as_ref().map_or(true, |h| delta > h.delta) {
                    pending.last_unsat = Some(held(delta));
                }
            }
            Answer::Sat(_) => {
                if pending.first_sat.as_ref().map_or(true, |h| delta < h.delta) {
                    pending.first_sat = Some(held(delta));
                }
            }
        }
    }
}

impl<I: Inner> Exporter<I> {
    /// Solves with the inner solver (with a proof path if given) and takes the answer.
    fn forward(&mut self, cnf: &Cnf, comments: &[String], limits: &Limits, proof: Option<&Path>) -> Answered {
        let t0 = Instant::now();
        let inner = self.inner.solver_mut();
        let answer = match proof {
            Some(proof) => inner.solve_proving(cnf, comments, limits, proof)?,
            None => inner.solve(cnf, comments, limits)?,
        };
        if let Some(state) = &self.state {
            state.answered(cnf, comments, &answer, t0.elapsed().as_secs_f64());
        }
        Ok(answer)
    }
}

impl<I: Inner> Solve for Exporter<I> {
    fn name(&self) -> String {
        self.inner.solver().name()
    }

    fn solve(&mut self, cnf: &Cnf, comments: &[String], limits: &Limits) -> Answered {
        self.forward(cnf, comments, limits, None)
    }

    fn writes_proofs(&self) -> bool {
        self.inner.solver().writes_proofs()
    }

    fn solve_proving(&mut self, cnf: &Cnf, comments: &[String], limits: &Limits, proof: &Path) -> Answered {
        self.forward(cnf, comments, limits, Some(proof))
    }

    fn fork(&self) -> Option<Box<dyn Solve + Send>> {
        let wrap = self.state.as_ref().map(|state| {
            |inner| Box::new(Exporter { inner, state: Some(Arc::clone(state)) }) as Box<dyn Solve + Send>
        });
        fork_wrapped(self.inner.solver(), wrap)
    }
}

/// Writes `cnf` with `comments` xz-compressed (preset `level`) to `path` through a
/// temp file beside it, renamed into place when complete; returns the file's size.
///
/// # Errors
/// Any I/O or compression error; no file is left at `path` then.
pub fn write_xz(path: &Path, cnf: &Cnf, comments: &[String], level: u32) -> io::Result<u64> {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let mut tmp = tempfile::Builder::new().prefix(".mapf-sat-").suffix(".tmp").tempfile_in(dir)?;
    {
        let mut out = BufWriter::with_capacity(1 << 16, xz2::write::XzEncoder::new(tmp.as_file_mut(), level));
        cnf.write_dimacs(comments, &mut out)?;
        out.into_inner().map_err(io::IntoInnerError::into_error)?.finish()?;
    }
    tmp.as_file().sync_all()?;
    tmp.as_file().set_permissions(std::fs::Permissions::from_mode(0o644))?;
    let bytes = tmp.as_file().metadata()?.len();
    tmp.persist(path).map_err(|e| e.error)?;
    Ok(bytes)
}

/// Writes `bytes` to `path` through a temp file beside it, renamed when complete.
///
/// # Errors
/// [`ExportError::Io`] naming `path`.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let name = path.display().to_string();
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let fail = |e: io::Error| ExportError::io(name.clone(), e);
    let mut tmp =
        tempfile::Builder::new().prefix(".mapf-sat-").suffix(".tmp").tempfile_in(dir).map_err(fail)?;
    tmp.write_all(bytes).map_err(fail)?;
    tmp.as_file().set_permissions(std::fs::Permissions::from_mode(0o644)).map_err(fail)?;
    tmp.persist(path).map_err(|e| fail(e.error))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_names_carry_the_parameters() {
        let mut f = Family {
            map: "random-32-32-10".into(),
            scen: "random-32-32-10-random-1".into(),
            agents: 20,
            model: "standard".into(),
            algorithm: "optimal".into(),
            eps: None,
            variant: vec![],
        };
        assert_eq!(f.file_name(1), "random-32-32-10.random-32-32-10-random-1.k20.standard.optimal.d1.cnf.xz");
        f.algorithm = "bounded".into();
        f.eps = Some("0.1".parse().unwrap());
        f.variant = vec!["totalizer".into()];
        f.map = "my map".into();
        assert_eq!(
            f.file_name(0),
            "my_map.random-32-32-10-random-1.k20.standard.bounded-eps0.1.totalizer.d0.cnf.xz"
        );
    }
}
