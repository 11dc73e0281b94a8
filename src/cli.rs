//! Command-line argument groups the binaries share (`#[command(flatten)]`), and the
//! glue every binary's `main` uses: load the instance, report an error, pick an exit code.

use crate::error::{exit, Error, Result};
use crate::instance::{json, movingai, Instance};
use crate::model::Model;
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

/// Where the instance comes from: a MovingAI map + scen, or a JSON graph.
#[derive(Debug, Clone, Args)]
pub struct InstanceArgs {
    /// MovingAI .map file (default: the map the scen names, looked up next to the scen
    /// file and in ../maps/).
    #[arg(long, value_name = "FILE", conflicts_with = "graph")]
    pub map: Option<PathBuf>,
    /// MovingAI .scen file; its first --agents rows are the agents.
    #[arg(long, value_name = "FILE", required_unless_present = "graph")]
    pub scen: Option<PathBuf>,
    /// JSON graph instance ({"vertices", "edges", "agents"}) instead of a map and scen.
    #[arg(long, value_name = "FILE", conflicts_with = "scen")]
    pub graph: Option<PathBuf>,
    /// Number of agents: the first K of the file (default: all).
    #[arg(long, short = 'k', value_name = "K")]
    pub agents: Option<usize>,
}

impl InstanceArgs {
    /// Returns the instance these arguments name.
    ///
    /// # Errors
    /// [`Error::Input`] for a missing or malformed file.
    pub fn load(&self) -> Result<Instance> {
        Ok(match (&self.graph, &self.scen) {
            (Some(g), _) => json::load(g, self.agents)?,
            (None, Some(s)) => movingai::load(self.map.as_deref(), s, self.agents)?,
            (None, None) => return Err(Error::Usage("give --scen (MovingAI) or --graph (JSON)".into())),
        })
    }
}

/// The conflict model flag.
#[derive(Debug, Clone, Copy, Args)]
pub struct ModelArgs {
    /// Conflict model: standard forbids vertex and swap conflicts (the benchmark model);
    /// pebble forbids vertex conflicts and following.
    #[arg(long, value_enum, default_value_t = Model::Standard)]
    pub model: Model,
}

/// Prints `PROGRAM: error: MESSAGE` for a failed run and returns its exit code; a broken
/// pipe on stdout is success.
#[must_use]
pub fn finish(program: &str, result: Result<u8>) -> ExitCode {
    match result {
        Ok(code) => ExitCode::from(code),
        Err(e) if e.is_broken_pipe() => ExitCode::from(exit::OK),
        Err(e) => {
            eprintln!("{program}: error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}
