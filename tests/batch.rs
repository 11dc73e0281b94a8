//! batch: mapf-batch end to end with the real mapf-drive. This file holds what the
//! tests share (the list they run, the runner, the results read back); `batch/runs.rs`
//! has lists, ladders and plans, `batch/resume.rs` resuming after SIGKILL and torn
//! lines, the results file's lock and SIGINT/SIGTERM, `batch/failures.rs` rows that
//! crash, hang or run out of memory, malformed lists and write errors,
//! `batch/shards.rs` shards under GNU parallel and a Slurm job array, `batch/merge.rs`
//! merge.

use crate::util::{bin, fixture};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Output, Stdio};

mod failures;
mod merge;
mod resume;
mod runs;
mod shards;

/// random-32-32-10-random-1 (every K up to 60 solves; K <= 45 in well under a second).
const SCEN: &str = "random-32-32-10-random-1.scen";

/// Writes the list of this module's tests into `dir`: 12 rows in 4 ladders, fast ones.
fn write_list(dir: &Path) -> PathBuf {
    let scen = fixture(SCEN);
    let pocket = fixture("tiny/pocket.scen");
    let text = format!(
        "map,scen,agents,algorithm,eps,args\n\
         ,{s},5:30:5,,,\n\
         ,{s},10:30:10,bounded,0.1,\n\
         ,{s},20,unbounded,,--jobs 1\n\
         ,{p},1:2,,,\n",
        s = scen.display(),
        p = pocket.display()
    );
    let path = dir.join("list.csv");
    std::fs::write(&path, text).unwrap();
    path
}

/// Runs mapf-batch with `args`; returns its output.
fn batch(args: &[&str]) -> Output {
    bin("mapf-batch").args(args).stdin(Stdio::null()).output().expect("run mapf-batch")
}

/// Returns a results file's rows as key -> answer (status, sum of costs, lower bound,
/// makespan, iterations); panics on a duplicate key or a line that is not whole.
fn answers(path: &Path) -> BTreeMap<String, String> {
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.ends_with('\n'), "{}: last line not whole", path.display());
    let rows = mapf_sat::batch::results::parse(&text, &path.display().to_string()).unwrap();
    let mut out = BTreeMap::new();
    for r in rows {
        let o = &r.outcome;
        // An answer may come from the incumbent, whose search races the SAT side: only an
        // optimal row's sum of costs and a row's status and lower bound are the same from
        // run to run (the plan, its makespan and the iterations may differ; bounded and
        // unbounded costs and bounds too).
        let key = r.key.to_string();
        let answer = match o.status().word() {
            "solved" if key.contains(" optimal ") => {
                format!("solved {:?} {:?}", o.sum_of_costs, o.lower_bound)
            }
            "limit" if key.contains(" optimal ") => format!("limit {:?}", o.lower_bound),
            word => word.to_owned(),
        };
        assert!(out.insert(r.key.to_string(), answer).is_none(), "{}: {} twice", path.display(), r.key);
    }
    out
}
