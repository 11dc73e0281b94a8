//! Each solver's conventions, as measured on the solvers the project installs
//! (`scripts/install-solvers.sh`), and [`External`], which runs a preset or any
//! command line under them. `docs/solvers.md` has the same table with the measured
//! outputs; `fixtures/solver-output/` has the captures.
//!
//! What every preset shares: the formula goes in as a temp file named on the command
//! line; SIGTERM kills them all (signal 15, which a shell reports as 143); exit 10
//! must come with SATISFIABLE and 20 with UNSATISFIABLE. What differs: where the
//! answer is ([`Output`]), the exit code that goes with "no answer"
//! ([`Preset::unknown_exit`]), and each one's own time-limit flag. mapf-sat enforces
//! [`super::Limits`] itself on the wall clock; the own flags are listed for command
//! lines such as `--solver "kissat --time=60"`.

use super::output::{parse_competition, parse_minisat_result, Outcome};
use super::process::{self, Job};
use super::{checked, Answer, Answered, Exit, Limits, Solve, SolverError};
use crate::cnf::Cnf;
use std::ffi::{OsStr, OsString};
use std::path::{Path, PathBuf};

/// Where a solver puts its answer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Output {
    /// `s` and `v` lines on stdout (SAT competition format).
    Competition,
    /// A result file named as the last argument: `SAT` + literals, `UNSAT`, `INDET`
    /// (minisat; nothing on stdout is parsed).
    MinisatResult,
}

/// One solver's conventions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Preset {
    /// The `--solver` name, which is also the program name.
    pub name: &'static str,
    /// Arguments before the formula path.
    pub args: &'static [&'static str],
    /// Where the answer is.
    pub output: Output,
    /// The exit code that goes with "no answer" (its own limit reached).
    pub unknown_exit: i32,
    /// What it prints when its own limit is reached.
    pub unknown_says: &'static str,
    /// Its own time-limit flag (not used by mapf-sat; for command lines).
    pub own_time_limit: &'static str,
    /// The version the conventions were measured on.
    pub measured_on: &'static str,
    /// Whether a path after the formula's gets a DRAT proof of unsatisfiability
    /// (binary DRAT for a file; kissat 4.0.4 and cadical 1.5.3, measured).
    pub drat: bool,
}

/// Every preset; `--solver NAME` takes one of these names.
pub const PRESETS: &[Preset] = &[
    Preset {
        name: "kissat",
        args: &["-q"],
        output: Output::Competition,
        unknown_exit: 0,
        unknown_says: "s UNKNOWN",
        own_time_limit: "--time=SECONDS",
        measured_on: "kissat 4.0.4",
        drat: true,
    },
    Preset {
        name: "cadical",
        args: &["-q"],
        output: Output::Competition,
        unknown_exit: 0,
        unknown_says: "c UNKNOWN (no s line)",
        own_time_limit: "-t SECONDS",
        measured_on: "cadical 1.5.3 (Debian 1.5.3-2; --version prints sc2021)",
        drat: true,
    },
    Preset {
        name: "minisat",
        args: &["-verb=0"],
        output: Output::MinisatResult,
        unknown_exit: 0,
        unknown_says: "INDET in the result file",
        own_time_limit: "-cpu-lim=SECONDS (CPU time)",
        measured_on: "minisat 2.2.1 (Debian 1:2.2.1-5)",
        drat: false,
    },
    Preset {
        name: "picosat",
        args: &[],
        output: Output::Competition,
        unknown_exit: 0,
        unknown_says: "s UNKNOWN",
        own_time_limit: "-L SECONDS",
        measured_on: "picosat 965 (Debian 965-2)",
        drat: false,
    },
    Preset {
        name: "cryptominisat5",
        args: &["--verb=0"],
        output: Output::Competition,
        unknown_exit: 15,
        unknown_says: "s INDETERMINATE",
        own_time_limit: "--maxtime=SECONDS",
        measured_on: "cryptominisat 5.11.4 (Debian 5.11.4+dfsg1-2)",
        drat: false,
    },
    Preset {
        name: "glucose",
        args: &["-verb=0", "-model"],
        output: Output::Competition,
        unknown_exit: 0,
        unknown_says: "s INDETERMINATE",
        own_time_limit: "-cpu-lim=SECONDS (CPU time)",
        measured_on: "not measured (not packaged here); read from glucose 4.2.1's simp/Main.cc",
        drat: false,
    },
];

impl Preset {
    /// Returns the preset called `name`.
    #[must_use]
    pub fn get(name: &str) -> Option<&'static Preset> {
        PRESETS.iter().find(|p| p.name == name)
    }

    /// Returns whether the preset's program is on PATH.
    #[must_use]
    pub fn installed(&self) -> bool {
        process::on_path(self.name)
    }
}

/// A solver run as a child process: a preset, or a command line.
#[derive(Debug, Clone)]
pub struct External {
    name: String,
    program: String,
    /// Arguments; `{}` inside one stands for the formula's path.
    args: Vec<String>,
    /// Whether the formula goes through a temp file (else stdin).
    via_file: bool,
    output: Output,
    /// `Some(code)`: a preset's strict conventions; `None`: a command line of
    /// unknown conventions (exit 0 is also accepted with any status line).
    unknown_exit: Option<i32>,
    temp_dir: Option<PathBuf>,
    /// Where a DRAT proof path goes, if the solver writes proofs.
    proof: ProofArg,
}

/// How a solver gets its proof path.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum ProofArg {
    /// It writes no proofs.
    None,
    /// Right after the formula's path (kissat, cadical).
    AfterFormula,
    /// Wherever `{proof}` stands in the command line.
    Placeholder,
}

/// The stand-in for the proof file's path in a command line.
const PROOF: &str = "{proof}";

impl External {
    /// Returns the preset called `name` (see [`PRESETS`]).
    ///
    /// # Errors
    /// [`SolverError::NotFound`] if there is no such preset or its program is not
    /// installed.
    pub fn preset(name: &str) -> Result<External, SolverError> {
        let preset = Preset::get(name).filter(|p| p.installed());
        let Some(preset) = preset else {
            return Err(SolverError::NotFound { program: name.to_string() });
        };
        let mut args: Vec<String> = preset.args.iter().map(|a| (*a).to_string()).collect();
        args.push("{}".into());
        Ok(External {
            name: preset.name.to_string(),
            program: preset.name.to_string(),
            args,
            via_file: true,
            output: preset.output,
            unknown_exit: Some(preset.unknown_exit),
            temp_dir: None,
            proof: if preset.drat { ProofArg::AfterFormula } else { ProofArg::None },
        })
    }

    /// Returns a solver that runs `line`, split on whitespace. `{}` in an argument
    /// stands for the formula's path; without one the formula goes to stdin. A program
    /// whose file name is a preset's name gets that preset's conventions (for minisat,
    /// the formula path, if not given, and the result file are appended); any other
    /// program must print `s`/`v` lines, and may exit 0, 10 or 20. `{proof}` in an
    /// argument stands for a DRAT proof file (see [`Solve::solve_proving`]); kissat and
    /// cadical command lines with a bare `{}` get it after the formula's path.
    ///
    /// # Errors
    /// [`SolverError::EmptySpec`] for a blank line, [`SolverError::NotFound`] if the
    /// program is not installed.
    pub fn command(line: &str) -> Result<External, SolverError> {
        let mut words = line.split_whitespace().map(str::to_string);
        let Some(program) = words.next() else {
            return Err(SolverError::EmptySpec);
        };
        if !process::on_path(&program) {
            return Err(SolverError::NotFound { program });
        }
        let mut args: Vec<String> = words.collect();
        let base = Path::new(&program).file_name().and_then(OsStr::to_str).unwrap_or_default();
        let preset = Preset::get(base);
        let output = preset.map_or(Output::Competition, |p| p.output);
        let mut via_file = args.iter().any(|a| a.contains("{}"));
        if output == Output::MinisatResult && !via_file {
            args.push("{}".into());
            via_file = true;
        }
        let proof = if args.iter().any(|a| a.contains(PROOF)) {
            ProofArg::Placeholder
        } else if preset.is_some_and(|p| p.drat) && args.iter().any(|a| a == "{}") {
            ProofArg::AfterFormula
        } else {
            ProofArg::None
        };
        Ok(External {
            name: line.split_whitespace().collect::<Vec<_>>().join(" "),
            program,
            args,
            via_file,
            output,
            unknown_exit: preset.map(|p| p.unknown_exit),
            temp_dir: None,
            proof,
        })
    }

    /// Returns the solver with its temp files (formula, result file) in `dir`
    /// instead of the system's temp directory.
    #[must_use]
    pub fn temp_dir(mut self, dir: impl Into<PathBuf>) -> External {
        self.temp_dir = Some(dir.into());
        self
    }

    fn io(&self, what: &str) -> impl FnOnce(std::io::Error) -> SolverError + '_ {
        let what = what.to_string();
        move |source| SolverError::Io { solver: self.name.clone(), what, source }
    }

    /// Turns how the run ended into an answer, under this solver's conventions.
    fn interpret(
        &self,
        cnf: &Cnf,
        finished: process::Finished,
        result_file: Option<String>,
        limits: &Limits,
    ) -> Answered {
        let solver = self.name.clone();
        let stderr_tail = finished.stderr_tail;
        let Some(exit) = finished.exit else {
            return Err(limits.stopped(solver));
        };
        let code = match exit {
            Exit::Code(code) if [10, 20, self.unknown_exit.unwrap_or(0)].contains(&code) => code,
            _ => return Err(SolverError::Crashed { solver, exit, stderr_tail }),
        };
        let (outcome, place) = match (self.output, result_file) {
            (Output::MinisatResult, Some(text)) => (parse_minisat_result(&text), "result file"),
            _ => (parse_competition(&finished.stdout), "stdout"),
        };
        let outcome = outcome
            .map_err(|e| SolverError::output(&solver, place, exit, &finished.stdout, stderr_tail, e))?;
        let minisat = self.output == Output::MinisatResult;
        let (wanted, said) = match &outcome {
            Outcome::Sat(_) => (10, if minisat { "SAT" } else { "s SATISFIABLE" }.to_string()),
            Outcome::Unsat => (20, if minisat { "UNSAT" } else { "s UNSATISFIABLE" }.to_string()),
            Outcome::Unknown(said) => (self.unknown_exit.unwrap_or(0), said.clone()),
        };
        if code != wanted && !(self.unknown_exit.is_none() && code == 0) {
            return Err(SolverError::ExitMismatch { solver, said, exit });
        }
        if let Outcome::Unknown(said) = outcome {
            return Err(SolverError::Unknown { solver, said });
        }
        match (outcome, finished.stdin_error) {
            // A model is checked against the clauses, however much of them it read.
            (Outcome::Sat(literals), _) => checked(&solver, cnf, &literals),
            (_, Some(source)) => {
                let what = "said UNSATISFIABLE but stopped reading its stdin before the end of the formula";
                Err(SolverError::Io { solver, what: what.into(), source })
            }
            (_, None) => Ok(Answer::Unsat),
        }
    }
}

/// Returns `arg` with every `{}` replaced by `path`.
fn substitute(arg: &str, path: Option<&Path>) -> OsString {
    let Some(path) = path else {
        return arg.into();
    };
    let mut out = OsString::new();
    for (i, piece) in arg.split("{}").enumerate() {
        if i > 0 {
            out.push(path.as_os_str());
        }
        out.push(piece);
    }
    out
}

impl Solve for External {
    fn name(&self) -> String {
        self.name.clone()
    }

    fn solve(&mut self, cnf: &Cnf, comments: &[String], limits: &Limits) -> Answered {
        self.run(cnf, comments, limits, None)
    }

    fn writes_proofs(&self) -> bool {
        self.proof != ProofArg::None
    }

    fn solve_proving(&mut self, cnf: &Cnf, comments: &[String], limits: &Limits, proof: &Path) -> Answered {
        self.run(cnf, comments, limits, Some(proof))
    }

    fn fork(&self) -> Option<Box<dyn Solve + Send>> {
        Some(Box::new(self.clone()))
    }
}

impl External {
    /// Runs the solver on `cnf`, with `proof` as its proof file if given (a command
    /// line with `{proof}` otherwise gets a temp file that is removed).
    fn run(&mut self, cnf: &Cnf, comments: &[String], limits: &Limits, proof: Option<&Path>) -> Answered {
        let dir = self.temp_dir.clone().unwrap_or_else(std::env::temp_dir);
        let temp =
            |suffix: &str| tempfile::Builder::new().prefix("mapf-sat-").suffix(suffix).tempfile_in(&dir);
        // Both temp files are deleted when these handles drop, on every return path.
        let formula = if self.via_file {
            let mut file = temp(".cnf").map_err(self.io("creating the formula file"))?;
            cnf.write_dimacs(comments, &mut file).map_err(self.io("writing the formula file"))?;
            Some(file)
        } else {
            None
        };
        let result = match self.output {
            Output::MinisatResult => Some(temp(".result").map_err(self.io("creating the result file"))?),
            Output::Competition => None,
        };
        let scratch = match (proof, self.proof) {
            (None, ProofArg::Placeholder) => Some(temp(".drat").map_err(self.io("creating the proof file"))?),
            _ => None,
        };
        let proof = proof.or(scratch.as_ref().map(tempfile::NamedTempFile::path));
        let formula_path = formula.as_ref().map(tempfile::NamedTempFile::path);
        let mut args: Vec<OsString> = Vec::with_capacity(self.args.len() + 2);
        for a in &self.args {
            match (proof, self.proof) {
                (Some(p), ProofArg::Placeholder) if a.contains(PROOF) => {
                    let a = a.replace(PROOF, &p.to_string_lossy());
                    args.push(substitute(&a, formula_path));
                }
                (Some(p), ProofArg::AfterFormula) if a == "{}" => {
                    args.push(substitute(a, formula_path));
                    args.push(p.into());
                }
                _ => args.push(substitute(a, formula_path)),
            }
        }
        if let Some(result) = &result {
            args.push(result.path().into());
        }
        let finished = process::run(&Job {
            solver: &self.name,
            program: &self.program,
            args,
            stdin: (!self.via_file).then_some(process::Input::Formula(cnf, comments)),
            timeout: limits.timeout,
            cancel: &limits.cancel,
            interrupt: &limits.interrupt,
            memory: None,
            env: Vec::new(),
            cpus: None,
        })?;
        let result_text = match &result {
            Some(file) => Some(
                std::fs::read(file.path())
                    .map(|bytes| String::from_utf8_lossy(&bytes).into_owned())
                    .map_err(self.io("reading the result file"))?,
            ),
            None => None,
        };
        self.interpret(cnf, finished, result_text, limits)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn substitutes_the_formula_path() {
        let p = Path::new("/tmp/f.cnf");
        assert_eq!(substitute("{}", Some(p)), OsString::from("/tmp/f.cnf"));
        assert_eq!(substitute("--in={}", Some(p)), OsString::from("--in=/tmp/f.cnf"));
        assert_eq!(substitute("-q", None), OsString::from("-q"));
    }

    #[test]
    fn names_are_programs() {
        for p in PRESETS {
            assert_eq!(Preset::get(p.name), Some(p));
        }
    }
}
